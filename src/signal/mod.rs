//! Floor acceleration time histories: measured records and synthetic test signals.
//!
//! A [`Signal`] is a uniformly sampled vertical floor (seat-base) acceleration, m/s², with the
//! facts a reader of the results needs about how it was made ([`Signal::notes`]):
//! - [`record`]: a measured record from a CSV file (`time_s`, `acceleration_m_s2`), checked for
//!   uniform sampling, its mean and its drift below the weighting's band removed;
//! - [`multisine`]: a seeded random-phase multisine with the power spectral density of a seat-test
//!   or road spectrum (Shinozuka & Deodatis, Appl. Mech. Rev. 44 (1991) 191–204), periodic in its
//!   duration, whose mean square equals the spectrum's over the band line by line;
//! - [`shock`]: a train of half-sine shocks (potholes, kerbs), alone or on top of a multisine.
//!
//! Synthetic signals are periodic in their duration, so a simulation may run a pre-roll over the
//! signal's own tail and report the periodic steady state; records are simulated from rest.

pub mod multisine;
pub mod record;
pub mod shock;

use thiserror::Error;

/// Errors of signal sources; each names the value and the rule (and, for records, the line).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SignalError {
    #[error("{0}")]
    Record(String),
    #[error("{name} must be {rule}, got {value}")]
    Invalid {
        name: &'static str,
        rule: &'static str,
        value: f64,
    },
    #[error("{0}")]
    Synthesis(String),
}

/// A uniformly sampled floor acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// Short description for tables ("EM6 multisine, 120 s", the record's file name, ...).
    pub label: String,
    pub sample_rate_hz: f64,
    pub acceleration_m_s2: Vec<f64>,
    /// Periodic in its duration (synthetic): the steady state is reached by a pre-roll over the
    /// signal's own tail. A record is not.
    pub periodic: bool,
    /// What was done to the signal (mean removed, drift filtered, lines kept, ...).
    pub notes: Vec<String>,
}

impl Signal {
    /// Duration, s (samples / rate).
    pub fn duration_s(&self) -> f64 {
        self.acceleration_m_s2.len() as f64 / self.sample_rate_hz
    }

    /// Sampling interval, s.
    pub fn dt_s(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }

    /// Root mean square, m/s².
    pub fn rms_m_s2(&self) -> f64 {
        let n = self.acceleration_m_s2.len().max(1) as f64;
        (self.acceleration_m_s2.iter().map(|a| a * a).sum::<f64>() / n).sqrt()
    }
}

/// The most samples a signal may have: 5·10⁷ (nearly 14 h at 1 kHz). Each stored history is
/// 400 MB at that length, and a study keeps several (floor, weighted, seat), so a rate or a
/// duration slipped by a unit is refused rather than let exhaust the memory.
pub const MAX_SAMPLES: f64 = 5e7;

/// Number of samples of `duration_s` at `sample_rate_hz`, both checked (> 0, finite, at least 16
/// samples, at most [`MAX_SAMPLES`]).
pub fn sample_count(duration_s: f64, sample_rate_hz: f64) -> Result<usize, SignalError> {
    for (name, value) in [("duration_s", duration_s), ("sample_rate_hz", sample_rate_hz)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(SignalError::Invalid {
                name,
                rule: "a finite number > 0",
                value,
            });
        }
    }
    let n = (duration_s * sample_rate_hz).round();
    if !(16.0..=MAX_SAMPLES).contains(&n) {
        return Err(SignalError::Invalid {
            name: "duration_s",
            rule: "long enough for 16 samples and at most 5*10^7 samples (nearly 14 h at 1 kHz) at sample_rate_hz",
            value: duration_s,
        });
    }
    Ok(n as usize)
}

/// Remove the mean of `x` in place; returns it.
pub fn remove_mean(x: &mut [f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    x.iter_mut().for_each(|v| *v -= mean);
    mean
}
