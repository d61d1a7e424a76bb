//! A seeded random-phase multisine with a given acceleration PSD.
//!
//! ```text
//!     x(t) = Σ_k √(2 G(f_k) Δf) cos(2π f_k t + φ_k),   f_k = k/T inside the band,  Δf = 1/T
//! ```
//!
//! with φ_k independent and uniform on [0, 2π) from a ChaCha8 stream of the study's seed
//! (Shinozuka & Deodatis, Appl. Mech. Rev. 44 (1991) 191–204). The signal is periodic in T; its mean
//! square is Σ G(f_k) Δf, the rectangle rule of ∫ G df over the band on the lines f_k, so for a
//! smooth spectrum and T of a minute or more it equals the spectrum's r.m.s. to well under 0.1 %.
//! The sum is evaluated exactly by one inverse FFT of length N = T·fs (lines at or above the
//! Nyquist frequency fs/2 are left out, and the notes say so).

use super::{Signal, SignalError, sample_count};
use crate::iso2631::Spectrum;
use crate::number::Short;
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::FftPlanner;

/// A multisine of `duration_s` at `sample_rate_hz` with the PSD of `spectrum` on the lines inside
/// `band_hz` (Hz), phases from `seed`.
pub fn multisine(
    label: &str,
    spectrum: &Spectrum,
    band_hz: (f64, f64),
    duration_s: f64,
    sample_rate_hz: f64,
    seed: u64,
) -> Result<Signal, SignalError> {
    let n = sample_count(duration_s, sample_rate_hz)?;
    let period_s = n as f64 / sample_rate_hz;
    let df = 1.0 / period_s;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut bins = vec![Complex64::new(0.0, 0.0); n];
    let nyquist = n.div_ceil(2); // lines k < n/2 (k = n/2 is the real Nyquist bin: left out)
    let (mut lines, mut dropped) = (0usize, 0usize);
    let k_min = (band_hz.0 / df).ceil().max(1.0) as usize;
    let k_max = (band_hz.1 / df).floor() as usize;
    for k in k_min..=k_max {
        // One phase per line of the band, drawn whether or not the line is kept, so that the
        // phases of a line do not depend on the sampling rate.
        let phase = rng.random::<f64>() * std::f64::consts::TAU;
        if k >= nyquist || 2 * k == n {
            dropped += 1;
            continue;
        }
        let amplitude = (2.0 * spectrum.psd(k as f64 * df) * df).sqrt();
        let half = Complex64::from_polar(amplitude / 2.0, phase);
        bins[k] = half;
        bins[n - k] = half.conj();
        lines += 1;
    }
    if lines == 0 {
        return Err(SignalError::Synthesis(format!(
            "no line of a {period_s} s multisine (spacing {df} Hz) falls in the band {}–{} Hz below the Nyquist \
             frequency {} Hz",
            band_hz.0,
            band_hz.1,
            sample_rate_hz / 2.0
        )));
    }
    FftPlanner::<f64>::new().plan_fft_inverse(n).process(&mut bins);
    let acceleration_m_s2: Vec<f64> = bins.iter().map(|c| c.re).collect();
    let mut notes = vec![format!(
        "random-phase multisine: {lines} lines {} Hz apart in {}–{} Hz, phases seeded by {seed}, periodic in \
         {} s",
        Short(df),
        Short(band_hz.0),
        Short(band_hz.1),
        Short(period_s)
    )];
    if dropped > 0 {
        notes.push(format!(
            "{dropped} lines at or above the Nyquist frequency {} Hz left out",
            sample_rate_hz / 2.0
        ));
    }
    Ok(Signal {
        label: label.to_owned(),
        sample_rate_hz,
        acceleration_m_s2,
        periodic: true,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iso2631::SeatTestClass;
    use approx::assert_relative_eq;

    #[test]
    fn mean_square_is_the_line_sum_of_the_psd_and_close_to_its_integral() {
        let spectrum = Spectrum::seat_test(SeatTestClass::Em6);
        let s = multisine("EM6", &spectrum, (0.5, 80.0), 120.0, 1000.0, 2014).unwrap();
        assert_eq!(s.acceleration_m_s2.len(), 120_000);
        let df = 1.0 / 120.0;
        let lines: f64 = (60..=9600).map(|k| spectrum.psd(k as f64 * df) * df).sum();
        assert_relative_eq!(s.rms_m_s2().powi(2), lines, max_relative = 1e-10);
        // The spectrum's own r.m.s. over the band (Gauss–Legendre, independent of the lines).
        let exact = crate::iso2631::unweighted_rms_in_band(&spectrum, 0.5, 80.0).unwrap();
        assert_relative_eq!(s.rms_m_s2(), exact, max_relative = 1e-3);
    }

    #[test]
    fn is_reproducible_and_the_seed_changes_it() {
        let spectrum = Spectrum::seat_test(SeatTestClass::Em6);
        let a = multisine("a", &spectrum, (0.5, 80.0), 20.0, 500.0, 1).unwrap();
        let b = multisine("b", &spectrum, (0.5, 80.0), 20.0, 500.0, 1).unwrap();
        let c = multisine("c", &spectrum, (0.5, 80.0), 20.0, 500.0, 2).unwrap();
        assert_eq!(a.acceleration_m_s2, b.acceleration_m_s2);
        assert_ne!(a.acceleration_m_s2, c.acceleration_m_s2);
    }

    #[test]
    fn lines_above_nyquist_are_dropped_and_said() {
        let spectrum = Spectrum::flat(0.5, 80.0, 0.01).unwrap();
        let s = multisine("flat", &spectrum, (0.5, 80.0), 10.0, 100.0, 3).unwrap();
        assert!(s.notes.iter().any(|n| n.contains("Nyquist")), "{:?}", s.notes);
    }
}
