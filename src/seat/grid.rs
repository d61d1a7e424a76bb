//! The frequency grid every curve is evaluated on.
//!
//! f in Hz from f_min to f_max, linear (f_i = f_min + (f_max − f_min)·i/(n − 1)) or logarithmic
//! (f_i = f_min·(f_max/f_min)^(i/(n − 1))), with ω = 2π f (rad/s) and ω² precomputed for the batch
//! kernel.

use super::SeatError;
use std::f64::consts::PI;

/// Grid spacing of a frequency grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    Linear,
    Log,
}

/// A frequency grid with ω and ω² precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyGrid {
    frequency_hz: Vec<f64>,
    pub(super) omega_rad_s: Vec<f64>,
    pub(super) omega_sq: Vec<f64>,
}

impl FrequencyGrid {
    /// `points` ≥ 2 frequencies from `min_hz` to `max_hz` inclusive (0 ≤ min < max; log needs min > 0).
    pub fn new(min_hz: f64, max_hz: f64, points: usize, spacing: Spacing) -> Result<Self, SeatError> {
        if !(min_hz.is_finite() && min_hz >= 0.0) {
            return Err(SeatError::Negative {
                name: "min_hz",
                value: min_hz,
            });
        }
        if !(max_hz.is_finite() && max_hz > min_hz) {
            return Err(SeatError::NotPositive {
                name: "max_hz - min_hz",
                value: max_hz - min_hz,
            });
        }
        if points < 2 {
            return Err(SeatError::NotPositive {
                name: "points - 1",
                value: points as f64 - 1.0,
            });
        }
        let n = (points - 1) as f64;
        let frequency_hz: Vec<f64> = match spacing {
            Spacing::Linear => (0..points).map(|i| min_hz + (max_hz - min_hz) * i as f64 / n).collect(),
            Spacing::Log => {
                if min_hz <= 0.0 {
                    return Err(SeatError::NotPositive {
                        name: "min_hz (log spacing)",
                        value: min_hz,
                    });
                }
                let ratio = (max_hz / min_hz).ln();
                (0..points).map(|i| min_hz * (ratio * i as f64 / n).exp()).collect()
            }
        };
        Ok(Self::from_frequencies(frequency_hz))
    }

    /// A grid from given frequencies (Hz, ascending, ≥ 0; not checked beyond debug builds).
    pub fn from_frequencies(frequency_hz: Vec<f64>) -> Self {
        debug_assert!(frequency_hz.windows(2).all(|w| w[1] > w[0]));
        let omega_rad_s: Vec<f64> = frequency_hz.iter().map(|f| 2.0 * PI * f).collect();
        let omega_sq = omega_rad_s.iter().map(|w| w * w).collect();
        Self {
            frequency_hz,
            omega_rad_s,
            omega_sq,
        }
    }

    pub fn frequency_hz(&self) -> &[f64] {
        &self.frequency_hz
    }
    pub fn omega_rad_s(&self) -> &[f64] {
        &self.omega_rad_s
    }
    pub fn len(&self) -> usize {
        self.frequency_hz.len()
    }
    pub fn is_empty(&self) -> bool {
        self.frequency_hz.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_grids_are_rejected() {
        assert!(FrequencyGrid::new(0.0, 10.0, 5, Spacing::Log).is_err());
        assert!(FrequencyGrid::new(5.0, 1.0, 5, Spacing::Linear).is_err());
        assert!(FrequencyGrid::new(1.0, 5.0, 1, Spacing::Linear).is_err());
    }
}
