//! Welch's power spectral density of a sampled record: the one-sided PSD a measured floor record
//! gives as an `[excitation]` (`spectrum = "record"`).
//!
//! The record x_n (n = 0..N−1, rate fs) is cut into K segments of L samples that start every
//! D = L − round(overlap·L) samples (trailing samples that fill no whole segment are left out).
//! Each segment is multiplied by the window w_n and transformed, X_k = Σ_n w_n x_{s+n} e^{−2πikn/L},
//! and the segments' periodograms are averaged:
//!
//! ```text
//!     P_k = c_k / (fs · Σ_n w_n²) · (1/K) Σ_segments |X_k|²      [(m/s²)²/Hz],   f_k = k fs / L
//!     c_0 = 1, c_k = 2 for 0 < k < L/2, c_{L/2} = 1 (L even)       (one-sided: the power of −f_k folded on f_k)
//! ```
//!
//! k = 0 … ⌊L/2⌋, resolution Δf = fs/L. No segment is detrended: the record is already detrended
//! as a whole (mean and linear trend, then the drift filter of a `[signal]` record), so a segment's
//! own mean is part of its power. By Parseval, Σ_k P_k Δf is the window-weighted mean square of
//! the segments, (1/K) Σ_segments Σ_n w_n² x_{s+n}² / Σ_n w_n², which for a stationary record is
//! its mean square; with the rectangular window and segments that tile the record (no overlap) it
//! is exactly (1/N) Σ x_n². The windows are the periodic ("DFT-even") forms:
//!
//! ```text
//!     hann:        w_n = 0.5 − 0.5 cos(2πn/L)
//!     hamming:     w_n = 0.54 − 0.46 cos(2πn/L)
//!     rectangular: w_n = 1
//! ```
//!
//! This is the estimator of `scipy.signal.welch(x, fs, window, nperseg=L, noverlap=L−D,
//! detrend=False, scaling="density")`, which the golden test reproduces. Reference: P. D. Welch,
//! "The use of fast Fourier transform for the estimation of power spectra", IEEE Trans. Audio
//! Electroacoust. AU-15 (1967) 70–73; F. J. Harris, Proc. IEEE 66 (1978) 51–83 for the windows.

use num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// Default segment length, s: 0.1 Hz resolution (shortened to the record's length).
pub const DEFAULT_SEGMENT_S: f64 = 10.0;
/// Default overlap of consecutive segments, as a fraction of the segment.
pub const DEFAULT_OVERLAP: f64 = 0.5;
/// The fewest samples a segment may have.
pub const MIN_SEGMENT_SAMPLES: usize = 16;

/// A Welch estimate's settings that break a rule, with the offending value.
#[derive(Debug, Error, PartialEq)]
pub enum WelchError {
    /// An unknown window name.
    #[error("unknown window \"{name}\"; expected \"hann\", \"hamming\" or \"rectangular\"")]
    UnknownWindow { name: String },
    /// A segment longer than the record.
    #[error("a segment of {segment_samples} samples is longer than the record's {record_samples}")]
    SegmentTooLong {
        segment_samples: usize,
        record_samples: usize,
    },
    /// A segment of fewer than [`MIN_SEGMENT_SAMPLES`] samples.
    #[error("a segment of {segment_samples} samples is too short (at least {MIN_SEGMENT_SAMPLES})")]
    SegmentTooShort { segment_samples: usize },
    /// An overlap outside [0, 1).
    #[error("overlap must be at least 0 and below 1, got {overlap}")]
    InvalidOverlap { overlap: f64 },
    /// A sample rate that is not a finite number > 0.
    #[error("sample rate must be a finite number > 0 Hz, got {sample_rate_hz}")]
    InvalidSampleRate { sample_rate_hz: f64 },
}

/// The window applied to each segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WelchWindow {
    Hann,
    Hamming,
    Rectangular,
}

impl WelchWindow {
    /// The study-file name.
    pub fn name(self) -> &'static str {
        match self {
            WelchWindow::Hann => "hann",
            WelchWindow::Hamming => "hamming",
            WelchWindow::Rectangular => "rectangular",
        }
    }

    /// The periodic window of `len` samples.
    pub fn samples(self, len: usize) -> Vec<f64> {
        let phase = |n: usize| (2.0 * PI * n as f64 / len as f64).cos();
        (0..len)
            .map(|n| match self {
                WelchWindow::Hann => 0.5 - 0.5 * phase(n),
                WelchWindow::Hamming => 0.54 - 0.46 * phase(n),
                WelchWindow::Rectangular => 1.0,
            })
            .collect()
    }
}

impl fmt::Display for WelchWindow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for WelchWindow {
    type Err = WelchError;

    fn from_str(text: &str) -> Result<Self, WelchError> {
        match text.trim().to_ascii_lowercase().as_str() {
            "hann" | "hanning" => Ok(WelchWindow::Hann),
            "hamming" => Ok(WelchWindow::Hamming),
            "rectangular" | "boxcar" => Ok(WelchWindow::Rectangular),
            _ => Err(WelchError::UnknownWindow { name: text.to_owned() }),
        }
    }
}

/// A Welch PSD: bins k = 0 … ⌊L/2⌋ at f_k = k·Δf.
#[derive(Debug, Clone, PartialEq)]
pub struct WelchPsd {
    pub window: WelchWindow,
    /// Segment length L, samples.
    pub segment_samples: usize,
    /// Samples shared by consecutive segments, L − D.
    pub overlap_samples: usize,
    /// Number of segments averaged, K.
    pub segments: usize,
    pub sample_rate_hz: f64,
    /// Bin frequencies, Hz, from 0.
    pub frequencies_hz: Vec<f64>,
    /// One-sided PSD, (m/s²)²/Hz.
    pub psd_m2_s4_per_hz: Vec<f64>,
}

impl WelchPsd {
    /// Resolution Δf = fs / L, Hz.
    pub fn resolution_hz(&self) -> f64 {
        self.sample_rate_hz / self.segment_samples as f64
    }

    /// Segment length L / fs, s.
    pub fn segment_s(&self) -> f64 {
        self.segment_samples as f64 / self.sample_rate_hz
    }

    /// Σ_k P_k Δf over every bin, (m/s²)²: the mean square the estimate holds (Parseval).
    pub fn mean_square(&self) -> f64 {
        self.psd_m2_s4_per_hz.iter().sum::<f64>() * self.resolution_hz()
    }
}

/// Welch's PSD of `samples` (see the module docs); `overlap` in [0, 1).
pub fn welch(
    samples: &[f64],
    sample_rate_hz: f64,
    window: WelchWindow,
    segment_samples: usize,
    overlap: f64,
) -> Result<WelchPsd, WelchError> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(WelchError::InvalidSampleRate { sample_rate_hz });
    }
    if !(overlap.is_finite() && (0.0..1.0).contains(&overlap)) {
        return Err(WelchError::InvalidOverlap { overlap });
    }
    let l = segment_samples;
    if l < MIN_SEGMENT_SAMPLES {
        return Err(WelchError::SegmentTooShort { segment_samples: l });
    }
    if l > samples.len() {
        return Err(WelchError::SegmentTooLong {
            segment_samples: l,
            record_samples: samples.len(),
        });
    }
    let overlap_samples = ((overlap * l as f64).round() as usize).min(l - 1);
    let step = l - overlap_samples;
    let segments = (samples.len() - l) / step + 1;
    let w = window.samples(l);
    let w_sq: f64 = w.iter().map(|v| v * v).sum();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(l);
    let bins = l / 2 + 1;
    let mut acc = vec![0.0; bins];
    let mut buf = vec![Complex64::new(0.0, 0.0); l];
    for s in 0..segments {
        let seg = &samples[s * step..s * step + l];
        for ((b, &x), &wn) in buf.iter_mut().zip(seg).zip(&w) {
            *b = Complex64::new(x * wn, 0.0);
        }
        fft.process(&mut buf);
        for (a, b) in acc.iter_mut().zip(&buf) {
            *a += b.norm_sqr();
        }
    }
    let scale = 1.0 / (sample_rate_hz * w_sq * segments as f64);
    let psd_m2_s4_per_hz = acc
        .iter()
        .enumerate()
        .map(|(k, &a)| {
            let one_sided = if k == 0 || (l.is_multiple_of(2) && k == l / 2) {
                1.0
            } else {
                2.0
            };
            one_sided * a * scale
        })
        .collect();
    Ok(WelchPsd {
        window,
        segment_samples: l,
        overlap_samples,
        segments,
        sample_rate_hz,
        frequencies_hz: (0..bins).map(|k| k as f64 * sample_rate_hz / l as f64).collect(),
        psd_m2_s4_per_hz,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A deterministic broadband signal: a linear congruential generator's uniform numbers.
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
            })
            .collect()
    }

    fn mean_square(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64
    }

    #[test]
    fn parseval_is_exact_for_tiling_rectangular_segments() {
        let x = noise(4096, 3);
        for (l, n) in [(4096, 4096), (512, 4096), (1000, 4000), (999, 3996)] {
            let p = welch(&x[..n], 200.0, WelchWindow::Rectangular, l, 0.0).unwrap();
            assert_relative_eq!(p.mean_square(), mean_square(&x[..n]), max_relative = 1e-12);
        }
    }

    #[test]
    fn parseval_holds_for_hann_segments_of_a_stationary_record() {
        // Σ P Δf is the window-weighted mean square of the segments: for stationary noise of
        // 200 000 samples in 780 segments it is the record's mean square to well within 1 %.
        let x = noise(200_000, 11);
        for window in [WelchWindow::Hann, WelchWindow::Hamming] {
            let p = welch(&x, 200.0, window, 512, 0.5).unwrap();
            assert_relative_eq!(p.mean_square(), mean_square(&x), max_relative = 0.01);
        }
    }

    #[test]
    fn a_sine_puts_its_mean_square_at_its_frequency() {
        // 10 Hz on a bin (L = 2000 at 200 Hz: Δf = 0.1 Hz), amplitude 2: mean square 2.
        let fs = 200.0;
        let x: Vec<f64> = (0..20_000)
            .map(|n| 2.0 * (2.0 * PI * 10.0 * n as f64 / fs).sin())
            .collect();
        let p = welch(&x, fs, WelchWindow::Hann, 2000, 0.5).unwrap();
        assert_eq!(p.segments, 19);
        assert_relative_eq!(p.resolution_hz(), 0.1, max_relative = 1e-12);
        assert_relative_eq!(p.mean_square(), 2.0, max_relative = 1e-9);
        let peak = (0..p.psd_m2_s4_per_hz.len())
            .max_by(|&a, &b| p.psd_m2_s4_per_hz[a].total_cmp(&p.psd_m2_s4_per_hz[b]))
            .unwrap();
        assert_relative_eq!(p.frequencies_hz[peak], 10.0, max_relative = 1e-12);
    }

    #[test]
    fn settings_are_checked() {
        let x = noise(100, 1);
        assert!(matches!(
            welch(&x, 200.0, WelchWindow::Hann, 101, 0.5),
            Err(WelchError::SegmentTooLong { .. })
        ));
        assert!(matches!(
            welch(&x, 200.0, WelchWindow::Hann, 8, 0.5),
            Err(WelchError::SegmentTooShort { .. })
        ));
        assert!(matches!(
            welch(&x, 200.0, WelchWindow::Hann, 50, 1.0),
            Err(WelchError::InvalidOverlap { .. })
        ));
        assert_eq!("Hann".parse::<WelchWindow>().unwrap(), WelchWindow::Hann);
        assert!("kaiser".parse::<WelchWindow>().is_err());
    }

    /// Golden: `tests/data/welch/golden_scipy.csv`, written by `tests/data/welch/make_golden.py`
    /// with scipy.signal.welch on the signal the script generates (and stores beside it, so that
    /// this test needs no Python). Tolerance: 1e-9 relative on every bin above 1e-12 of the peak
    /// (both sides compute the same sums in double precision; FFT round-off is ~1e-13).
    #[test]
    fn matches_scipy_signal_welch() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/welch");
        let read = |name: &str| -> Vec<Vec<f64>> {
            std::fs::read_to_string(dir.join(name))
                .unwrap()
                .lines()
                .filter(|l| !l.starts_with('#'))
                .skip(1)
                .map(|l| l.split(',').map(|c| c.trim().parse().unwrap()).collect())
                .collect()
        };
        let signal: Vec<f64> = read("signal.csv").into_iter().map(|r| r[1]).collect();
        let golden = read("golden_scipy.csv");
        // Columns: window, segment, overlap samples, frequency, psd (window 0 hann, 1 hamming, 2 rectangular).
        for (code, window) in [WelchWindow::Hann, WelchWindow::Hamming, WelchWindow::Rectangular]
            .into_iter()
            .enumerate()
        {
            for &(l, ov) in &[(1000usize, 500usize), (512, 128), (777, 0)] {
                let rows: Vec<&Vec<f64>> = golden
                    .iter()
                    .filter(|r| r[0] as usize == code && r[1] as usize == l && r[2] as usize == ov)
                    .collect();
                assert!(!rows.is_empty(), "{window} {l} {ov}: no golden rows");
                let p = welch(&signal, 200.0, window, l, ov as f64 / l as f64).unwrap();
                assert_eq!(p.overlap_samples, ov);
                assert_eq!(p.psd_m2_s4_per_hz.len(), rows.len());
                let peak = rows.iter().map(|r| r[4]).fold(0.0, f64::max);
                for (k, r) in rows.iter().enumerate() {
                    assert_relative_eq!(p.frequencies_hz[k], r[3], max_relative = 1e-12);
                    if r[4] > 1e-12 * peak {
                        assert_relative_eq!(p.psd_m2_s4_per_hz[k], r[4], max_relative = 1e-9);
                    }
                }
            }
        }
    }
}
