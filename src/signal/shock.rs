//! A train of half-sine shocks: a pothole or a kerb every `period_s`.
//!
//! ```text
//!     a(t) = peak · sin(π (t − t_k) / pulse)   for t_k ≤ t < t_k + pulse,   0 otherwise
//!     t_k  = (k + ½) · period − pulse/2         (each pulse centred in its period)
//! ```
//!
//! A floor that ends where it started has zero mean acceleration, so the train's mean,
//! peak · (2/π) · pulse/period, is removed (the notes say by how much): the train is periodic in
//! its period and, over a whole number of periods, in its duration.

use super::{Signal, SignalError, remove_mean, sample_count};
use crate::number::Short;

/// The shock train's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSineTrain {
    pub peak_ms2: f64,
    pub pulse_s: f64,
    pub period_s: f64,
    pub duration_s: f64,
    pub sample_rate_hz: f64,
}

impl HalfSineTrain {
    /// Checks: finite, peak ≠ 0, 0 < pulse ≤ period ≤ duration, a pulse at least 4 samples long.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let f = |v: f64| v.is_finite() && v > 0.0;
        if !(self.peak_ms2.is_finite() && self.peak_ms2 != 0.0) {
            return Err((
                "peak_ms2",
                format!("must be a finite number other than 0, got {}", self.peak_ms2),
            ));
        }
        if !f(self.pulse_s) {
            return Err(("pulse_s", format!("must be a finite number > 0, got {}", self.pulse_s)));
        }
        if !(f(self.period_s) && self.period_s >= self.pulse_s) {
            return Err((
                "period_s",
                format!("must be at least pulse_s ({} s), got {}", self.pulse_s, self.period_s),
            ));
        }
        if !(f(self.duration_s) && self.duration_s >= self.period_s) {
            return Err((
                "duration_s",
                format!(
                    "must be at least period_s ({} s), got {}",
                    self.period_s, self.duration_s
                ),
            ));
        }
        if !(f(self.sample_rate_hz) && self.pulse_s * self.sample_rate_hz >= 4.0) {
            return Err((
                "sample_rate_hz",
                format!(
                    "must give at least 4 samples per pulse of {} s, got {} Hz",
                    self.pulse_s, self.sample_rate_hz
                ),
            ));
        }
        Ok(())
    }

    /// The train as a signal (mean removed).
    pub fn signal(&self, label: &str) -> Result<Signal, SignalError> {
        self.check()
            .map_err(|(key, why)| SignalError::Synthesis(format!("{key} {why}")))?;
        let n = sample_count(self.duration_s, self.sample_rate_hz)?;
        let mut a: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / self.sample_rate_hz;
                let into = (t + self.pulse_s / 2.0 - self.period_s / 2.0).rem_euclid(self.period_s);
                if into < self.pulse_s {
                    self.peak_ms2 * (std::f64::consts::PI * into / self.pulse_s).sin()
                } else {
                    0.0
                }
            })
            .collect();
        let mean = remove_mean(&mut a);
        let periods = self.duration_s / self.period_s;
        let mut notes = vec![format!(
            "half-sine shocks of {} m/s² lasting {} s every {} s; their mean {} m/s² removed",
            Short(self.peak_ms2),
            Short(self.pulse_s),
            Short(self.period_s),
            Short(mean)
        )];
        if (periods - periods.round()).abs() > 1e-9 {
            notes.push(format!(
                "duration {} s is not a whole number of periods ({periods:.3}): the train is not periodic in it",
                self.duration_s
            ));
        }
        Ok(Signal {
            label: label.to_owned(),
            sample_rate_hz: self.sample_rate_hz,
            acceleration_m_s2: a,
            periodic: true,
            notes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn pulses_have_their_peak_and_the_train_zero_mean() {
        let train = HalfSineTrain {
            peak_ms2: 10.0,
            pulse_s: 0.05,
            period_s: 2.0,
            duration_s: 10.0,
            sample_rate_hz: 1000.0,
        };
        let s = train.signal("pothole").unwrap();
        let mean = 10.0 * 2.0 / std::f64::consts::PI * 0.05 / 2.0;
        let max = s.acceleration_m_s2.iter().cloned().fold(f64::MIN, f64::max);
        assert_relative_eq!(max, 10.0 - mean, max_relative = 1e-3);
        assert!(s.acceleration_m_s2.iter().sum::<f64>().abs() < 1e-9);
        // Five pulses, each centred in its period (the first at 1 s).
        let peaks = s
            .acceleration_m_s2
            .windows(3)
            .filter(|w| w[1] > w[0] && w[1] >= w[2] && w[1] > 5.0)
            .count();
        assert_eq!(peaks, 5);
        assert!(s.acceleration_m_s2[1000] > 9.0);
    }

    #[test]
    fn bad_settings_name_their_key() {
        let mut train = HalfSineTrain {
            peak_ms2: 10.0,
            pulse_s: 0.05,
            period_s: 0.01,
            duration_s: 10.0,
            sample_rate_hz: 1000.0,
        };
        assert_eq!(train.check().unwrap_err().0, "period_s");
        train.period_s = 2.0;
        train.sample_rate_hz = 50.0;
        assert_eq!(train.check().unwrap_err().0, "sample_rate_hz");
    }
}
