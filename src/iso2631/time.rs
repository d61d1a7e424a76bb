//! ISO 2631-1 evaluation of acceleration time histories: frequency weighting in time, weighted
//! r.m.s., running r.m.s. (linear and exponential), MTVV, VDV, crest factor and the ratios that
//! decide whether the basic method suffices.
//!
//! # What is computed (SI units: m/s², s, Hz)
//!
//! ```text
//!     a_w(t)   = weighted acceleration: x(t) filtered by the analogue weighting H(i2πf)   [m/s²]
//!     a_w      = sqrt( (1/T) Σ a_w(t_n)² Δt )            = sqrt(mean a_w²)               [m/s²]
//!     VDV      = ( Σ a_w(t_n)⁴ Δt )^(1/4)                (no division by T)              [m/s^1.75]
//!     a_lin(t) = sqrt( (1/τ) ∫_{t−τ}^{t} a_w² ds )       linear running r.m.s.            [m/s²]
//!     a_exp(t) = sqrt( (1/τ) ∫_{−∞}^{t} a_w² e^{(s−t)/τ} ds )  exponential running r.m.s.  [m/s²]
//!     MTVV     = max_t a_lin(t), τ = 1 s                                                  [m/s²]
//!     CF       = max|a_w(t_n)| / a_w                     crest factor                     [-]
//!     MTVV/a_w,  VDV/(a_w T^¼)                           ratios of ISO 2631-1 §6.3.3      [-]
//! ```
//!
//! with Δt = 1/fs and T = N Δt. Sources: ISO 2631-1:1997 §6.1 (Formula 1, a_w), §6.2.1 (crest
//! factor), §6.3.1 (running r.m.s. and MTVV, Formulae 2–4; MTVV uses the linear integration with
//! τ = 1 s), §6.3.2 (VDV, Formula 5), §6.3.3 (Formulae 9–10: the ratio limits 1.5 and 1.75); ISO
//! 8041-1:2017 for the running-r.m.s. definitions and its decay check values (to 10 % of the steady
//! value in 0.99 ± 0.05 s linear, 4.61 ± 0.25 s exponential, τ = 1 s). Everything below the weighting
//! works on any sampled signal "treated as already weighted".
//!
//! # One integration rule for every metric
//!
//! The sampled signal stands for the piecewise-constant function a(s) = a_n on (t_n − Δt, t_n]
//! ("each sample covers the interval that ends at it"). All integrals are exact for that function,
//! i.e. rectangle sums Σ a_n² Δt and Σ a_n⁴ Δt. Hence: a constant signal has a_w, a_lin (after τ),
//! a_exp (asymptotically) and MTVV all equal to its value, and a_w² equals the mean of a_lin² over a
//! periodic record.
//!
//! - **Linear running r.m.s.**: a window of L = max(1, round(τ fs)) samples, a_lin(t_n)² =
//!   Σ_{j=n−L+1}^{n} a_j² / L (exactly (1/τ)∫ when τ fs is an integer). **Before t = τ the integral
//!   starts at 0** (the signal is taken as zero before the record, the zero-state convention) and is
//!   still divided by L, so a_lin ramps up during the first τ. The window sums are differences of
//!   double-double (error-free-transformation) prefix sums, so they stay accurate to ~1e-16 of the
//!   window's own energy on multi-million-sample records and return to exactly 0 (clamped at ≥ 0)
//!   when the signal stops.
//! - **Exponential running r.m.s.**: the exact recursive solution for piecewise-constant a²:
//!   E_n = e^{−Δt/τ} E_{n−1} + (1 − e^{−Δt/τ}) a_n², E_{−1} = 0, a_exp = sqrt(E). A constant a²
//!   converges to a² and a stopped signal decays exactly as e^{−t/τ} in E.
//!
//! # The weighting in time ([`weight`], [`weight_periodic`])
//!
//! The weighting is the exact analogue response H(i2πf) of [`Weighting::response`] (ISO 8041-1
//! Formulae 1–5), applied in the frequency domain:
//!
//! - X = real FFT of the record zero-padded to length M; Y_k = H(f_k) X_k for the bins
//!   f_k = k fs/M, 0 ≤ k ≤ M/2, with Y_0 = H(0) X_0 = 0 and the Nyquist bin multiplied by
//!   Re H(fs/2) (real, the mean of H(fs/2) and H(−fs/2) = conj H(fs/2)); negative frequencies are the
//!   conjugates (H(−f) = conj H(f)), so the output is real. The real FFT is a half-length complex
//!   FFT (rustfft) with the usual even/odd split.
//! - **Padding (zero state).** Circular filtering wraps the response to the end of the record onto
//!   its start. The weighting's impulse response decays like e^{−σ t}, σ the smallest |Re p| of its
//!   poles (Wk, Wb, Wc, Wd, We, Wj: the 0.4 Hz, Q = 1/√2 band-limiting high pass, σ = 1.777 s⁻¹;
//!   Wm 0.794 Hz: 3.53 s⁻¹; Wf 0.08 Hz: 0.355 s⁻¹). [`padding_samples`] pads by
//!   P = ceil(30/σ · fs) samples (the tail is below e^{−30} ≈ 1e-13 of its start: 16.9 s for Wk, 84 s
//!   for Wf), independently of N, and M is the next even 2^a 3^b 5^c 7^d ≥ N + P. This is a stated
//!   length rather than "pad by N": for records longer than 17 s it halves the FFT size, and the
//!   exponential tail it leaves is below 1e-13. What wraps instead is the slow ~1/n tail of the
//!   band-limited impulse response (next item): measured against 20× longer padding on white
//!   noise with a shock at the end, 3.7e-7 of the output peak for Wk at 1 kHz, 2.1e-6 at 200 Hz,
//!   1.2e-13 for Wf at 160 Hz (test `padding_is_long_enough_for_zero_state`). If exactly "pad by
//!   at least N" is wanted, change one line in [`weight`] (`n.saturating_add(padding.max(n))`).
//! - **Band-limited, hence very slightly non-causal.** Multiplying the bins by H is the ideal
//!   band-limited realisation of the analogue filter: exact for sampled sinusoids (a zero-state
//!   sine after its start transient has |H(f)| to ≤ 2e-14 at 200–4000 Hz), but H(fs/2) ≠ 0, so the
//!   discrete impulse response has a small ~|H(fs/2)|/(π n) tail on both sides of n = 0 and an
//!   abrupt feature (the end of the record, a shock onset) gets a pre-echo of that order. For Wk,
//!   |H(100 Hz)| = 0.089 (fs = 200 Hz), |H(500 Hz)| = 1.0e-3 (1 kHz), 1.6e-5 at 2 kHz (4 kHz). A
//!   multisine's zero-state response 4 s before the record's end differs from the steady state by
//!   2.5e-6 (200 Hz), 8e-7 (500 Hz), 6e-8 (1 kHz), 3e-10 (4 kHz) of its r.m.s.
//! - **The record is zero before t = 0**: a record that starts at a non-zero value, or has a mean,
//!   starts with a step, and the 0.4 Hz high pass rings for seconds (the true zero-state analogue
//!   response). Remove the mean and drift and taper, or pre-roll, measured records
//!   (timedomain.md §5); for periodic synthetic records use [`weight_periodic`], the steady state.
//! - **Sample rate.** fs < [`MIN_SAMPLE_RATE_HZ`] = 160 Hz is an error: the Nyquist frequency must
//!   reach 80 Hz, the top of ISO 2631-1's frequency range (0.5–80 Hz for health and comfort). No upsampling is
//!   done: resample first.
//!   Above it the FFT method has no discretisation error in the band (unlike bilinear IIR filters,
//!   which need ≥ 2 kHz for 1 %): a multisine on FFT bins through [`weight_periodic`] reproduces
//!   √(Σ |H(f_k)|² A_k²/2) to ≤ 6e-15 relative at 200, 500, 1000 and 4000 Hz (Wk, Wd, Wb).
//! - **Against an independent implementation** (scipy.signal.lsim of the analogue Wk sections in
//!   zero state at 32 kHz, tests/data/gen_time_metrics.py; sines plus a half-sine shock train at
//!   1 kHz, 20 s): a_w 2.0e-5, VDV 1.3e-5, MTVV 4.7e-5, crest factor 5.1e-5 relative; waveform
//!   2.8e-4 of its peak (at the half-sine kinks, whose content above 500 Hz the 1 kHz record
//!   aliases).
//!
//! Cost: two complex FFTs of size M/2, M/2 + 1 evaluations of H and O(M) splitting. For 600 000
//! Wk samples at 1 kHz (M = 617 400): about 110 ms on one core of an Intel Xeon @ 2.00 GHz with the
//! machine loaded (load average 5 on 2 cores), of which ~20 ms is evaluating H; each FFT alone is
//! ~10 ms. [`metrics`] on the same record: ~35 ms.
//!
//! # Errors
//!
//! Every function checks its input and returns a [`TimeError`] instead of panicking: an empty
//! signal, a non-finite sample (naming the first bad index), a sample rate that is not finite and
//! positive, a rate below 160 Hz for the weighting, a time constant that is not finite and positive,
//! a padded length above [`MAX_PADDED_SAMPLES`] (absurd sample rates), and (for [`metrics`]) an
//! identically zero signal, whose ratios are undefined.

use super::weighting::Weighting;
use num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::PI;
use std::sync::Arc;

/// Lowest sample rate [`weight`] and [`weight_periodic`] accept, Hz: the Nyquist frequency must reach
/// 80 Hz, the upper limit of ISO 2631-1's frequency range.
pub const MIN_SAMPLE_RATE_HZ: f64 = 160.0;

/// Time constant of the running r.m.s. for MTVV, s (ISO 2631-1:1997 §6.3.1).
pub const MTVV_TAU_S: f64 = 1.0;

/// ISO 2631-1:1997 §6.3.3 Formula 9: the additional methods are advised above MTVV/a_w = 1.5.
pub const MTVV_RATIO_LIMIT: f64 = 1.5;

/// ISO 2631-1:1997 §6.3.3 Formula 10: the additional methods are advised above VDV/(a_w T^¼) = 1.75.
pub const VDV_RATIO_LIMIT: f64 = 1.75;

/// ISO 2631-1:1997 §6.2.1: the basic method is normally sufficient for crest factors ≤ 9.
pub const CREST_FACTOR_LIMIT: f64 = 9.0;

/// Largest padded FFT length [`weight`] accepts (2^31 samples, 32 GiB of complex buffer): a guard
/// against absurd sample rates, far above any real record.
pub const MAX_PADDED_SAMPLES: usize = 1 << 31;

/// Number of slowest-pole time constants the zero-state padding covers (tail below e^−30).
const PADDING_TIME_CONSTANTS: f64 = 30.0;

/// An input the time-domain functions cannot evaluate; each variant carries the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimeError {
    /// The signal has no samples.
    #[error("the acceleration signal is empty: at least one sample is needed")]
    EmptySignal,
    /// A sample that is NaN or infinite (the first one found).
    #[error("sample {index} is not a finite number (got {value}); every sample must be finite m/s²")]
    NonFiniteSample { index: usize, value: f64 },
    /// A sample rate that is not a finite number > 0.
    #[error("sample rate must be a finite number > 0 Hz, got {sample_rate_hz}")]
    InvalidSampleRate { sample_rate_hz: f64 },
    /// A sample rate too low for the weighting.
    #[error(
        "sample rate {sample_rate_hz} Hz is below {minimum_hz} Hz: the Nyquist frequency must reach \
         80 Hz, the top of ISO 2631-1's band; resample the record to at least {minimum_hz} Hz first"
    )]
    SampleRateTooLow { sample_rate_hz: f64, minimum_hz: f64 },
    /// A running-r.m.s. time constant that is not a finite number > 0.
    #[error("running r.m.s. time constant must be a finite number > 0 s, got {tau_s}")]
    InvalidTimeConstant { tau_s: f64 },
    /// A record whose zero-padded length exceeds [`MAX_PADDED_SAMPLES`] (e.g. an absurd sample rate).
    #[error("record plus zero-state padding is {padded_samples} samples, above the limit of {maximum}")]
    TooLong { padded_samples: usize, maximum: usize },
    /// A signal that is zero everywhere: a_w = 0 and the crest factor and ratios are undefined.
    #[error("the weighted signal is zero everywhere: crest factor and ratios are undefined")]
    ZeroSignal,
}

/// Result alias of this module.
pub type TimeResult<T> = std::result::Result<T, TimeError>;

/// ISO 2631-1 basic and additional evaluation values of one weighted record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeMetrics {
    /// Record duration T = N / fs, s.
    pub duration_s: f64,
    /// Weighted r.m.s. a_w = sqrt(mean a_w²), m/s² (ISO 2631-1 §6.1 Formula 1).
    pub weighted_rms_ms2: f64,
    /// Vibration dose value (Σ a_w⁴ Δt)^¼, m/s^1.75, not divided by T (§6.3.2 Formula 5).
    pub vdv_m_s1_75: f64,
    /// Maximum transient vibration value: max of the linear running r.m.s. with τ = 1 s, m/s²
    /// (§6.3.1 Formula 4). The window starts at 0 before t = 1 s, so a record shorter than 1 s has
    /// MTVV < a_w.
    pub mtvv_ms2: f64,
    /// Crest factor max|a_w| / a_w (§6.2.1), over the samples.
    pub crest_factor: f64,
    /// MTVV / a_w (§6.3.3 Formula 9).
    pub mtvv_ratio: f64,
    /// VDV / (a_w T^¼) (§6.3.3 Formula 10).
    pub vdv_ratio: f64,
    /// True when any of: `mtvv_ratio` > 1.5 (§6.3.3 Formula 9), `vdv_ratio` > 1.75 (§6.3.3
    /// Formula 10), or `crest_factor` > 9 (§6.2.1: the basic method is normally sufficient only for
    /// crest factors ≤ 9). ISO 2631-1 then advises reporting MTVV or VDV besides a_w.
    pub additional_methods_required: bool,
}

// ---------------------------------------------------------------------------------------------
// Input checks
// ---------------------------------------------------------------------------------------------

fn check_samples(samples: &[f64]) -> TimeResult<()> {
    if samples.is_empty() {
        return Err(TimeError::EmptySignal);
    }
    match samples.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(TimeError::NonFiniteSample {
            index,
            value: samples[index],
        }),
        None => Ok(()),
    }
}

fn check_rate(sample_rate_hz: f64) -> TimeResult<()> {
    if sample_rate_hz.is_finite() && sample_rate_hz > 0.0 {
        Ok(())
    } else {
        Err(TimeError::InvalidSampleRate { sample_rate_hz })
    }
}

fn check_weighting_rate(sample_rate_hz: f64) -> TimeResult<()> {
    check_rate(sample_rate_hz)?;
    if sample_rate_hz < MIN_SAMPLE_RATE_HZ {
        return Err(TimeError::SampleRateTooLow {
            sample_rate_hz,
            minimum_hz: MIN_SAMPLE_RATE_HZ,
        });
    }
    Ok(())
}

fn check_tau(tau_s: f64) -> TimeResult<()> {
    if tau_s.is_finite() && tau_s > 0.0 {
        Ok(())
    } else {
        Err(TimeError::InvalidTimeConstant { tau_s })
    }
}

// ---------------------------------------------------------------------------------------------
// Weighting
// ---------------------------------------------------------------------------------------------

/// Decay rate (s⁻¹) of the slower pole of 1 + s/(Qω) + (s/ω)², ω = 2π·corner; ∞ for an infinite
/// corner (no pole).
fn section_decay_rate(corner_hz: f64, q: f64) -> f64 {
    if !corner_hz.is_finite() {
        return f64::INFINITY;
    }
    let w = 2.0 * PI * corner_hz;
    let half_bandwidth = 1.0 / (2.0 * q);
    if q > 0.5 {
        w * half_bandwidth // complex pair, real part −ω/(2Q)
    } else {
        // Two real poles: the slower one, written to avoid cancellation.
        let disc = (half_bandwidth * half_bandwidth - 1.0).max(0.0).sqrt();
        w / (half_bandwidth + disc)
    }
}

/// Slowest pole decay rate of the weighting's impulse response, s⁻¹.
pub fn slowest_decay_rate_per_s(weighting: Weighting) -> f64 {
    let p = weighting.parameters();
    let mut rate = section_decay_rate(p.f1_hz, p.q1)
        .min(section_decay_rate(p.f2_hz, p.q2))
        .min(section_decay_rate(p.f4_hz, p.q4));
    if p.f5_hz.is_finite() && p.f6_hz.is_finite() {
        rate = rate.min(section_decay_rate(p.f6_hz, p.q6));
    }
    rate
}

/// Zero padding (samples) that [`weight`] appends: 30 time constants of the slowest pole,
/// ceil(30 fs / σ), independent of the record length (16 877 samples for Wk at 1 kHz).
pub fn padding_samples(sample_rate_hz: f64, weighting: Weighting) -> usize {
    (PADDING_TIME_CONSTANTS * sample_rate_hz / slowest_decay_rate_per_s(weighting)).ceil() as usize
}

/// Smallest even 2^a 3^b 5^c 7^d ≥ `target` (a ≥ 1), a size rustfft handles quickly.
fn next_fast_even_size(target: usize) -> usize {
    let target = target.max(2);
    let mut best = usize::MAX;
    let mut p7 = 1usize;
    while p7 < best {
        let mut p5 = p7;
        while p5 < best {
            let mut p3 = p5;
            while p3 < best {
                let mut n = p3 * 2;
                while n < target {
                    n *= 2;
                }
                best = best.min(n);
                p3 = p3.saturating_mul(3);
            }
            p5 = p5.saturating_mul(5);
        }
        p7 = p7.saturating_mul(7);
    }
    best
}

/// Applies the exact analogue weighting to a record in **zero state** (the signal is zero before the
/// first sample and the filter at rest), by FFT with zero padding; returns a_w(t_n), m/s², the same
/// length as the input. See the module docs for the padding and its accuracy.
///
/// Errors: empty signal, non-finite sample (first bad index), sample rate not finite or < 160 Hz.
pub fn weight(samples_m_s2: &[f64], sample_rate_hz: f64, weighting: Weighting) -> TimeResult<Vec<f64>> {
    check_samples(samples_m_s2)?;
    let mut out = Vec::with_capacity(samples_m_s2.len());
    PreparedWeighting::new(samples_m_s2.len(), sample_rate_hz, weighting, false)?.apply(
        samples_m_s2,
        &mut Vec::new(),
        &mut out,
    )?;
    Ok(out)
}

/// Given Z = FFT_{M/2}(x_even + i x_odd) of a real sequence x of even length M, replaces it in place
/// by Z' = FFT_{M/2}(y_even + i y_odd) where Y_k = H_k X_k is the filtered real spectrum
/// (H_0 → 0, the Nyquist bin multiplied by Re H_{M/2}). `response(k)` is H at bin k, 0 < k ≤ M/2.
fn filter_packed_spectrum(z: &mut [Complex64], m: usize, response: impl Fn(usize) -> Complex64) {
    let k_half = z.len();
    let i = Complex64::new(0.0, 1.0);
    // k = 0 pairs with k = K (Z_K = Z_0): X_0 = Re Z0 + Im Z0, X_K = Re Z0 − Im Z0, both real.
    let x_nyq = z[0].re - z[0].im;
    let y0 = 0.0; // H(0) = 0
    let y_nyq = response(k_half).re * x_nyq;
    z[0] = Complex64::new(0.5 * (y0 + y_nyq), 0.5 * (y0 - y_nyq));
    for k in 1..=k_half / 2 {
        let j = k_half - k;
        let angle = -2.0 * PI * k as f64 / m as f64;
        let w = Complex64::new(angle.cos(), angle.sin()); // W^k = e^{−2πik/M}
        let (zk, zj) = (z[k], z[j]);
        // Forward split: X_k = E + W^k O, X_j = conj(E − W^k O).
        let e = 0.5 * (zk + zj.conj());
        let o = -0.5 * i * (zk - zj.conj());
        let xk = e + w * o;
        let xj = (e - w * o).conj();
        let yk = response(k) * xk;
        let yj = if j == k { yk } else { response(j) * xj };
        // Inverse split: E = (Y_k + conj Y_j)/2, O = (Y_k − conj Y_j) conj(W^k)/2,
        // Z_k = E + iO, Z_j = conj(E) + i conj(O).
        let e = 0.5 * (yk + yj.conj());
        let o = 0.5 * (yk - yj.conj()) * w.conj();
        z[k] = e + i * o;
        if j != k {
            z[j] = e.conj() + i * o.conj();
        }
    }
}

/// Applies the exact analogue weighting **circularly**: the record is taken as one period of a
/// periodic signal and the steady-state response is returned (no transient, no padding). Exact for
/// periodic records whose lines fall on the bins k fs/N, e.g. random-phase multisines on
/// f_k = k/T. Any length N ≥ 1 (the FFT is a complex one of size N; the Nyquist bin of an even N is
/// multiplied by Re H(fs/2)).
///
/// Errors: as [`weight`].
pub fn weight_periodic(samples_m_s2: &[f64], sample_rate_hz: f64, weighting: Weighting) -> TimeResult<Vec<f64>> {
    check_samples(samples_m_s2)?;
    let mut out = Vec::with_capacity(samples_m_s2.len());
    PreparedWeighting::new(samples_m_s2.len(), sample_rate_hz, weighting, true)?.apply(
        samples_m_s2,
        &mut Vec::new(),
        &mut out,
    )?;
    Ok(out)
}

/// The weighting of many records of one length and rate, prepared once: FFT plans and the
/// response at every bin (a population study weights every sample's seat acceleration).
/// [`weight`] and [`weight_periodic`] are this, prepared for one record.
pub struct PreparedWeighting {
    n: usize,
    periodic: bool,
    /// FFT length (n when periodic; the padded even length M otherwise).
    m: usize,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    /// H at bins 0..=m/2 (periodic) or 0..=M/2 (zero state).
    response: Vec<Complex64>,
}

impl std::fmt::Debug for PreparedWeighting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "PreparedWeighting {{ n: {}, periodic: {}, m: {} }}",
            self.n, self.periodic, self.m
        )
    }
}

impl PreparedWeighting {
    /// Prepare `weighting` for records of `n` samples at `sample_rate_hz`.
    pub fn new(n: usize, sample_rate_hz: f64, weighting: Weighting, periodic: bool) -> TimeResult<Self> {
        if n == 0 {
            return Err(TimeError::EmptySignal);
        }
        check_weighting_rate(sample_rate_hz)?;
        let mut planner = FftPlanner::<f64>::new();
        if periodic {
            let response = (0..=n / 2)
                .map(|k| weighting.response(k as f64 * sample_rate_hz / n as f64))
                .collect();
            return Ok(PreparedWeighting {
                n,
                periodic,
                m: n,
                forward: planner.plan_fft_forward(n),
                inverse: planner.plan_fft_inverse(n),
                response,
            });
        }
        let padded = n.saturating_add(padding_samples(sample_rate_hz, weighting));
        if padded > MAX_PADDED_SAMPLES {
            return Err(TimeError::TooLong {
                padded_samples: padded,
                maximum: MAX_PADDED_SAMPLES,
            });
        }
        let m = next_fast_even_size(padded);
        let response = (0..=m / 2)
            .map(|k| weighting.response(k as f64 * sample_rate_hz / m as f64))
            .collect();
        Ok(PreparedWeighting {
            n,
            periodic,
            m,
            forward: planner.plan_fft_forward(m / 2),
            inverse: planner.plan_fft_inverse(m / 2),
            response,
        })
    }

    /// Weight `samples_m_s2` (exactly n of them) into `out`, using `buffer` as workspace: the
    /// spectrum and, after it, the FFTs' scratch (kept between calls, so that weighting one record
    /// after another allocates nothing once `buffer` and `out` have grown).
    pub fn apply(&self, samples_m_s2: &[f64], buffer: &mut Vec<Complex64>, out: &mut Vec<f64>) -> TimeResult<()> {
        check_samples(samples_m_s2)?;
        assert_eq!(samples_m_s2.len(), self.n, "prepared for {} samples", self.n);
        out.clear();
        buffer.clear();
        let zero = Complex64::new(0.0, 0.0);
        let scratch_len = self
            .forward
            .get_inplace_scratch_len()
            .max(self.inverse.get_inplace_scratch_len());
        if self.periodic {
            let n = self.n;
            buffer.extend(samples_m_s2.iter().map(|&x| Complex64::new(x, 0.0)));
            buffer.resize(n + scratch_len, zero);
            let (spectrum, scratch) = buffer.split_at_mut(n);
            self.forward.process_with_scratch(spectrum, scratch);
            spectrum[0] = zero;
            for k in 1..=n / 2 {
                let h = self.response[k];
                if 2 * k == n {
                    spectrum[k] *= h.re;
                } else {
                    spectrum[k] *= h;
                    spectrum[n - k] *= h.conj();
                }
            }
            self.inverse.process_with_scratch(spectrum, scratch);
            let scale = 1.0 / n as f64;
            out.extend(spectrum.iter().map(|c| c.re * scale));
            return Ok(());
        }
        let k_half = self.m / 2;
        buffer.resize(k_half + scratch_len, zero);
        let (spectrum, scratch) = buffer.split_at_mut(k_half);
        for (j, pair) in samples_m_s2.chunks(2).enumerate() {
            spectrum[j] = Complex64::new(pair[0], pair.get(1).copied().unwrap_or(0.0));
        }
        self.forward.process_with_scratch(spectrum, scratch);
        filter_packed_spectrum(spectrum, self.m, |k| self.response[k]);
        self.inverse.process_with_scratch(spectrum, scratch);
        let scale = 1.0 / k_half as f64;
        for c in spectrum.iter().take(self.n.div_ceil(2)) {
            out.push(c.re * scale);
            out.push(c.im * scale);
        }
        out.truncate(self.n);
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Metrics
// ---------------------------------------------------------------------------------------------

/// Error-free sum s + x = (hi, lo) (Knuth's TwoSum).
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// A double-double accumulator: hi + lo carries about 32 significant digits.
#[derive(Clone, Copy, Default)]
struct DoubleDouble {
    hi: f64,
    lo: f64,
}

impl DoubleDouble {
    #[inline]
    fn add(&mut self, x: f64) {
        let (s, e) = two_sum(self.hi, x);
        let (hi, lo) = two_sum(s, e + self.lo);
        self.hi = hi;
        self.lo = lo;
    }

    /// self − other rounded to f64.
    #[inline]
    fn minus(self, other: DoubleDouble) -> f64 {
        (self.hi - other.hi) + (self.lo - other.lo)
    }

    fn value(self) -> f64 {
        self.hi + self.lo
    }
}

/// Linear running r.m.s. a_lin(t_n) = sqrt(Σ_{j=n−L+1}^{n} a_j² / L), L = max(1, round(τ fs)) samples
/// (ISO 2631-1 §6.3.1 Formula 2 with the rectangle rule; the sum starts at sample 0 before t = τ,
/// still divided by L). m/s², one value per sample.
///
/// Errors: empty signal, non-finite sample, sample rate or τ not finite and positive.
pub fn running_rms_linear(weighted: &[f64], sample_rate_hz: f64, tau_s: f64) -> TimeResult<Vec<f64>> {
    check_samples(weighted)?;
    check_rate(sample_rate_hz)?;
    check_tau(tau_s)?;
    let window = ((tau_s * sample_rate_hz).round() as usize).max(1);
    let inv = 1.0 / window as f64;
    // Leading and trailing prefix sums perform the same additions in the same order, so the trailing
    // one equals the leading one's value L samples earlier exactly.
    let mut lead = DoubleDouble::default();
    let mut trail = DoubleDouble::default();
    let mut out = Vec::with_capacity(weighted.len());
    for (n, &a) in weighted.iter().enumerate() {
        lead.add(a * a);
        if n >= window {
            let old = weighted[n - window];
            trail.add(old * old);
        }
        out.push((lead.minus(trail).max(0.0) * inv).sqrt());
    }
    Ok(out)
}

/// Exponential running r.m.s. a_exp(t_n) = sqrt(E_n), E_n = e^{−Δt/τ} E_{n−1} + (1 − e^{−Δt/τ}) a_n²,
/// E_{−1} = 0: the exact value of (1/τ)∫_{−∞}^{t} a² e^{(s−t)/τ} ds for a² piecewise constant
/// (a_n² on (t_n − Δt, t_n]) and zero before the record (ISO 2631-1 §6.3.1 Formula 3). m/s².
///
/// Errors: as [`running_rms_linear`].
pub fn running_rms_exponential(weighted: &[f64], sample_rate_hz: f64, tau_s: f64) -> TimeResult<Vec<f64>> {
    check_samples(weighted)?;
    check_rate(sample_rate_hz)?;
    check_tau(tau_s)?;
    let x = -1.0 / (sample_rate_hz * tau_s);
    let decay = x.exp();
    let gain = -x.exp_m1(); // 1 − e^{−Δt/τ} without cancellation
    let mut e = 0.0f64;
    Ok(weighted
        .iter()
        .map(|&a| {
            e = decay * e + gain * a * a;
            e.sqrt()
        })
        .collect())
}

/// ISO 2631-1 metrics of a signal that is already weighted (see [`TimeMetrics`] for each field and
/// the module docs for the integration rule). MTVV uses the linear running r.m.s. with τ = 1 s.
///
/// Errors: empty signal, non-finite sample, sample rate not finite and positive, and
/// [`TimeError::ZeroSignal`] when every sample is 0.
pub fn metrics(weighted: &[f64], sample_rate_hz: f64) -> TimeResult<TimeMetrics> {
    check_samples(weighted)?;
    check_rate(sample_rate_hz)?;
    let dt = 1.0 / sample_rate_hz;
    let duration_s = weighted.len() as f64 * dt;
    // One pass for every sum. The linear running r.m.s. of MTVV is `running_rms_linear`'s: its
    // leading prefix sum is `sum2` (the same additions in the same order) and its trailing one is
    // the leading one's value `window` samples earlier, kept in a ring; the largest mean square is
    // taken and rooted once (√ is monotone and correctly rounded, so √max = max √: the same bits).
    let window = ((MTVV_TAU_S * sample_rate_hz).round() as usize).max(1);
    let inv_window = 1.0 / window as f64;
    let mut ring = vec![DoubleDouble::default(); window.min(weighted.len())];
    let mut sum2 = DoubleDouble::default();
    let mut sum4 = DoubleDouble::default();
    let mut peak = 0.0f64;
    let mut max_mean_square = 0.0f64;
    let mut slot = 0usize; // n mod window
    for (n, &a) in weighted.iter().enumerate() {
        let a2 = a * a;
        sum2.add(a2);
        sum4.add(a2 * a2);
        peak = peak.max(a.abs());
        let trail = if n >= window {
            ring[slot]
        } else {
            DoubleDouble::default()
        };
        ring[slot] = sum2;
        slot += 1;
        if slot == ring.len() {
            slot = 0;
        }
        max_mean_square = max_mean_square.max(sum2.minus(trail).max(0.0) * inv_window);
    }
    if peak == 0.0 {
        return Err(TimeError::ZeroSignal);
    }
    let weighted_rms_ms2 = (sum2.value() / weighted.len() as f64).sqrt();
    let vdv_m_s1_75 = (sum4.value() * dt).sqrt().sqrt();
    let mtvv_ms2 = max_mean_square.sqrt();
    let crest_factor = peak / weighted_rms_ms2;
    let mtvv_ratio = mtvv_ms2 / weighted_rms_ms2;
    let vdv_ratio = vdv_m_s1_75 / (weighted_rms_ms2 * duration_s.sqrt().sqrt());
    Ok(TimeMetrics {
        duration_s,
        weighted_rms_ms2,
        vdv_m_s1_75,
        mtvv_ms2,
        crest_factor,
        mtvv_ratio,
        vdv_ratio,
        additional_methods_required: mtvv_ratio > MTVV_RATIO_LIMIT
            || vdv_ratio > VDV_RATIO_LIMIT
            || crest_factor > CREST_FACTOR_LIMIT,
    })
}

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;

    fn rms(x: &[f64]) -> f64 {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Exact one-third-octave band centre 10^(n/10) Hz.
    fn centre(n: i32) -> f64 {
        10f64.powf(f64::from(n) / 10.0)
    }

    /// Tiny deterministic Gaussian source: xorshift64* + Box–Muller (test only).
    struct Gauss {
        state: u64,
        spare: Option<f64>,
    }

    impl Gauss {
        fn new(seed: u64) -> Self {
            Gauss {
                state: seed | 1,
                spare: None,
            }
        }
        fn uniform(&mut self) -> f64 {
            self.state ^= self.state >> 12;
            self.state ^= self.state << 25;
            self.state ^= self.state >> 27;
            let r = self.state.wrapping_mul(0x2545_F491_4F6C_DD1D);
            ((r >> 11) as f64 + 0.5) / (1u64 << 53) as f64 // (0, 1)
        }
        fn next(&mut self) -> f64 {
            if let Some(s) = self.spare.take() {
                return s;
            }
            let (u1, u2) = (self.uniform(), self.uniform());
            let r = (-2.0 * u1.ln()).sqrt();
            let (s, c) = (2.0 * PI * u2).sin_cos();
            self.spare = Some(r * s);
            r * c
        }
    }

    /// Reference real-FFT filtering by a full complex FFT of the padded record (checks the packed
    /// even/odd split of `weight`).
    fn weight_full_complex(x: &[f64], fs: f64, w: Weighting, m: usize) -> Vec<f64> {
        let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        buf.resize(m, Complex64::new(0.0, 0.0));
        let mut planner = FftPlanner::<f64>::new();
        planner.plan_fft_forward(m).process(&mut buf);
        buf[0] = Complex64::new(0.0, 0.0);
        for k in 1..=m / 2 {
            let h = w.response(k as f64 * fs / m as f64);
            if 2 * k == m {
                buf[k] *= h.re;
            } else {
                buf[k] *= h;
                buf[m - k] *= h.conj();
            }
        }
        planner.plan_fft_inverse(m).process(&mut buf);
        buf.iter().take(x.len()).map(|c| c.re / m as f64).collect()
    }

    #[test]
    fn packed_real_fft_matches_full_complex_fft() {
        // Source: identity of the even/odd real-FFT split; tolerance 1e-12 of the peak (round-off).
        let fs = 500.0;
        let mut g = Gauss::new(7);
        for n in [1usize, 2, 3, 101, 1000] {
            let x: Vec<f64> = (0..n).map(|_| g.next()).collect();
            let got = weight(&x, fs, Weighting::Wk).unwrap();
            let m = next_fast_even_size(n + padding_samples(fs, Weighting::Wk));
            let want = weight_full_complex(&x, fs, Weighting::Wk, m);
            let peak = want.iter().fold(0.0f64, |p, v| p.max(v.abs()));
            for (a, b) in got.iter().zip(&want) {
                assert!((a - b).abs() <= 1e-12 * peak.max(1e-300), "n = {n}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn fast_sizes_are_even_smooth_and_minimal() {
        assert_eq!(next_fast_even_size(0), 2);
        assert_eq!(next_fast_even_size(3), 4);
        assert_eq!(next_fast_even_size(11), 12);
        assert_eq!(next_fast_even_size(1_200_000), 1_200_000);
        let even_smooth = |c: usize| {
            let mut r = c;
            for p in [2, 3, 5, 7] {
                while r.is_multiple_of(p) {
                    r /= p;
                }
            }
            r == 1 && c.is_multiple_of(2)
        };
        for t in [17usize, 997, 65_537, 616_877] {
            let m = next_fast_even_size(t);
            assert!(m >= t && even_smooth(m));
            assert!(!(t..m).any(even_smooth), "{t}: {m} is not the smallest");
        }
    }

    #[test]
    fn padding_follows_the_slowest_pole() {
        // Wk: 0.4 Hz, Q = 1/√2 high pass, σ = 2π·0.4/√2 = 1.7772 s⁻¹ → 30/σ = 16.88 s.
        let sigma = 2.0 * PI * 0.4 / 2f64.sqrt();
        assert!(rel(slowest_decay_rate_per_s(Weighting::Wk), sigma) < 1e-12);
        assert_eq!(
            padding_samples(1000.0, Weighting::Wk),
            (30.0 * 1000.0 / sigma).ceil() as usize
        );
        // Wf: 0.08 Hz high pass is its slowest pole.
        assert!(rel(slowest_decay_rate_per_s(Weighting::Wf), 2.0 * PI * 0.08 / 2f64.sqrt()) < 1e-12);
        // Wm: Q4 = 0.5 (double real pole at 5.684 Hz) is faster than its 0.794 Hz high pass.
        assert!(
            rel(
                slowest_decay_rate_per_s(Weighting::Wm),
                2.0 * PI * 10f64.powf(-0.1) / 2f64.sqrt()
            ) < 1e-12
        );
    }

    #[test]
    fn padding_is_long_enough_for_zero_state() {
        // Source: zero-state definition. A 3 s record (shorter than the ring-down) and a 60 s
        // record with an abrupt shock near the end, vs the same records followed by 20× their
        // length of zeros (whose wrap is negligible). White noise has content up to Nyquist, where the
        // band-limited impulse response has its slow ~1/n tail: measured 3.7e-7 (Wk, 1 kHz), 2.1e-6
        // (Wk, 200 Hz), 1.2e-13 (Wf, 160 Hz) of the peak. Tolerance 1e-5 of the output peak.
        let mut g = Gauss::new(11);
        for (w, fs, n) in [
            (Weighting::Wk, 1000.0, 3000usize),
            (Weighting::Wk, 200.0, 12_000),
            (Weighting::Wf, 160.0, 2000),
        ] {
            let mut x: Vec<f64> = (0..n).map(|_| g.next()).collect();
            x[n - 5] += 30.0;
            let got = weight(&x, fs, w).unwrap();
            let mut long = x.clone();
            long.resize(21 * n + 2 * padding_samples(fs, w), 0.0);
            let want = weight(&long, fs, w).unwrap();
            let peak = want.iter().fold(0.0f64, |p, v| p.max(v.abs()));
            let err = got.iter().zip(&want).fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
            eprintln!("padding check {w} fs {fs}: wrap error {:e} of peak", err / peak);
            assert!(err <= 1e-5 * peak, "{w} fs {fs}: wrap error {err:e} of peak {peak}");
        }
    }

    /// Seeded multisine on the bins of an N-sample record: returns (signal, expected weighted r.m.s.)
    /// with lines k = 3, 10, 27, 64, … up to just under 80 Hz.
    fn multisine(fs: f64, n: usize, w: Weighting) -> (Vec<f64>, f64) {
        let df = fs / n as f64;
        let mut g = Gauss::new(3);
        let mut lines = Vec::new();
        let mut f = 0.5;
        while f < 80.0 {
            let k = (f / df).round().max(1.0) as usize;
            let amp = 0.5 + g.uniform();
            let phase = 2.0 * PI * g.uniform();
            lines.push((k, amp, phase));
            f *= 1.5;
        }
        let x = (0..n)
            .map(|i| {
                lines
                    .iter()
                    .map(|&(k, a, p)| a * (2.0 * PI * (k * i % n) as f64 / n as f64 + p).cos())
                    .sum::<f64>()
            })
            .collect();
        let expected = lines
            .iter()
            .map(|&(k, a, _)| w.factor_sq(k as f64 * df) * a * a / 2.0)
            .sum::<f64>()
            .sqrt();
        (x, expected)
    }

    #[test]
    fn periodic_multisine_matches_the_analogue_response() {
        // Source: Parseval with the exact analogue |H| (weighting.rs, ISO 8041-1 Formulae 1–5).
        // Tolerance 1e-6 relative (brief); measured ≤ 1e-12.
        for fs in [200.0, 500.0, 1000.0, 4000.0] {
            let n = (fs * 8.0) as usize; // 8 s, Δf = 0.125 Hz
            for w in [Weighting::Wk, Weighting::Wd, Weighting::Wb] {
                let (x, expected) = multisine(fs, n, w);
                let y = weight_periodic(&x, fs, w).unwrap();
                let e = rel(rms(&y), expected);
                assert!(e < 1e-6, "{w} at {fs} Hz: {e:e}");
                eprintln!("periodic multisine {w} fs {fs}: {e:e}");
                assert!(e < 1e-11, "{w} at {fs} Hz: {e:e} (regression bound)");
            }
        }
    }

    #[test]
    fn zero_state_multisine_reaches_the_steady_state() {
        // Source: zero state → steady state after the transient (slowest pole e^{−1.78 t}). Two
        // periods of a 16 s multisine: the second period of `weight` equals `weight_periodic` of
        // one period. Tolerance: 1 % of the r.m.s. (brief); regression bound 2e-5 of the r.m.s. (measured
        // 2.5e-6 at 200 Hz, 6e-8 at 1 kHz, 3e-10 at 4 kHz: the band-limited filter's pre-echo of the
        // record's end, 4 s later).
        for fs in [200.0, 500.0, 1000.0, 4000.0] {
            let n = (fs * 16.0) as usize;
            let (one, _) = multisine(fs, n, Weighting::Wk);
            let steady = weight_periodic(&one, fs, Weighting::Wk).unwrap();
            let two: Vec<f64> = one.iter().chain(&one).copied().collect();
            let y = weight(&two, fs, Weighting::Wk).unwrap();
            // Compare the middle of the second period (away from the end-of-record pre-echo).
            let (lo, hi) = (n + n / 4, n + 3 * n / 4);
            let err = (lo..hi).fold(0.0f64, |e, i| e.max((y[i] - steady[i - n]).abs()));
            let r = rms(&steady);
            assert!(err < 0.01 * r, "fs {fs}: {err:e}");
            eprintln!("zero-state multisine fs {fs}: max error {:e} of r.m.s.", err / r);
            assert!(err < 2e-5 * r, "fs {fs}: {err:e} vs r.m.s. {r} (regression bound)");
            let e_rms = rel(rms(&y[lo..hi]), rms(&steady[lo - n..hi - n]));
            assert!(e_rms < 1e-8, "fs {fs}: r.m.s. {e_rms:e}");
        }
    }

    /// Amplitude of a sinusoid of frequency f in y[lo..hi], by a least-squares fit of
    /// a cos + b sin (exact for a pure sinusoid, whatever the number of cycles).
    fn fitted_amplitude(y: &[f64], fs: f64, f: f64, lo: usize, hi: usize) -> f64 {
        let (mut cc, mut ss, mut cs, mut yc, mut ys) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (i, &v) in y.iter().enumerate().take(hi).skip(lo) {
            let (s, c) = (2.0 * PI * f * i as f64 / fs).sin_cos();
            cc += c * c;
            ss += s * s;
            cs += c * s;
            yc += v * c;
            ys += v * s;
        }
        let det = cc * ss - cs * cs;
        let a = (yc * ss - ys * cs) / det;
        let b = (ys * cc - yc * cs) / det;
        a.hypot(b)
    }

    #[test]
    fn iso_8041_1_annex_b_check_values_through_sinusoids() {
        // Source: ISO 8041-1:2017 Annex B (docs/model.md §5), 4 significant figures, at exact band
        // centres 10^(n/10) Hz.
        // (a) periodic sine with an integer number of cycles through weight_periodic: |H| to 1e-9,
        //     and the printed value to 5e-4 (print rounding).
        // (b) zero-state weight of a 60 s sine, amplitude fitted over 12 s .. 50 s: printed value within
        //     0.5 % (brief), |H| within 1e-9 (measured ≤ 6.3e-11 at 200 Hz, ≤ 2.2e-12 at 1 kHz).
        let cases = [
            (Weighting::Wk, 0, 0.4825),
            (Weighting::Wk, 6, 0.9648),
            (Weighting::Wk, 8, 1.054),
            (Weighting::Wk, 12, 0.7743),
            (Weighting::Wb, 0, 0.3853),
            (Weighting::Wd, 4, 0.7733),
        ];
        for fs in [200.0, 1000.0] {
            for &(w, band, printed) in &cases {
                let f = centre(band);
                // (a) record length chosen so that f sits on a bin: 100 cycles.
                let n = (100.0 * fs / f).round() as usize;
                let f_bin = 100.0 * fs / n as f64;
                let x: Vec<f64> = (0..n).map(|i| (2.0 * PI * 100.0 * i as f64 / n as f64).sin()).collect();
                let y = weight_periodic(&x, fs, w).unwrap();
                let gain = rms(&y) / rms(&x);
                assert!(
                    rel(gain, w.factor(f_bin)) < 1e-9,
                    "{w} {f} Hz at {fs}: {gain} vs {}",
                    w.factor(f_bin)
                );
                assert!(
                    rel(gain, printed) < 5e-4 + rel(f_bin, f) * 2.0,
                    "{w} {f} Hz: {gain} vs {printed}"
                );
                // (b) zero state.
                let x: Vec<f64> = (0..(60.0 * fs) as usize)
                    .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
                    .collect();
                let y = weight(&x, fs, w).unwrap();
                let gain = fitted_amplitude(&y, fs, f, (12.0 * fs) as usize, (50.0 * fs) as usize);
                eprintln!(
                    "annex B {w} {f:.3} Hz fs {fs}: zero-state gain vs |H| {:e}, vs printed {:e}",
                    rel(gain, w.factor(f)),
                    rel(gain, printed)
                );
                assert!(
                    rel(gain, printed) < 0.005,
                    "{w} {f} Hz zero state at {fs}: {gain} vs {printed}"
                );
                assert!(
                    rel(gain, w.factor(f)) < 1e-9,
                    "{w} {f} Hz: {gain} vs |H| {}",
                    w.factor(f)
                );
            }
        }
    }

    #[test]
    fn zero_state_sine_amplitude_after_the_transient() {
        // Source: exact analogue |H| (weighting.rs). Sine of 7.3 Hz (not on a bin) for 40 s at each
        // rate; the amplitude fitted over 15 s .. 25 s equals |H(f)|·A within 1 % (brief), regression 1e-4.
        for fs in [200.0, 500.0, 1000.0, 4000.0] {
            let f = 7.3;
            let x: Vec<f64> = (0..(40.0 * fs) as usize)
                .map(|i| 2.0 * (2.0 * PI * f * i as f64 / fs).sin())
                .collect();
            let y = weight(&x, fs, Weighting::Wk).unwrap();
            // Amplitude by a least-squares sinusoid fit over 15 s .. 25 s.
            let amp = fitted_amplitude(&y, fs, f, (15.0 * fs) as usize, (25.0 * fs) as usize);
            let want = 2.0 * Weighting::Wk.factor(f);
            assert!(rel(amp, want) < 0.01, "fs {fs}: {amp} vs {want}");
            eprintln!("zero-state 7.3 Hz sine fs {fs}: amplitude error {:e}", rel(amp, want));
            assert!(rel(amp, want) < 1e-6, "fs {fs}: {amp} vs {want} (regression bound)");
        }
    }

    #[test]
    fn sine_closed_forms() {
        // Source: closed forms (timedomain.md §4): a sine has crest factor √2 and
        // VDV/(a_w T^¼) = (3/2)^¼ = 1.1067; MTVV of a stationary sine = its r.m.s. (whole cycles per
        // 1 s window). Signal treated as already weighted. Tolerance 1e-9 (exact for whole cycles,
        // sampled with a sample on the peak).
        let fs = 1000.0;
        let x: Vec<f64> = (0..30_000)
            .map(|i| 3.0 * (2.0 * PI * 5.0 * i as f64 / fs).sin())
            .collect();
        let m = metrics(&x, fs).unwrap();
        assert!(rel(m.weighted_rms_ms2, 3.0 / 2f64.sqrt()) < 1e-12);
        assert!(rel(m.crest_factor, 2f64.sqrt()) < 1e-9);
        assert!(rel(m.vdv_ratio, 1.5f64.powf(0.25)) < 1e-9);
        assert!((m.vdv_ratio - 1.1067).abs() < 5e-5);
        assert!(rel(m.mtvv_ms2, 3.0 / 2f64.sqrt()) < 1e-9);
        assert!(rel(m.mtvv_ratio, 1.0) < 1e-9);
        assert!(rel(m.duration_s, 30.0) < 1e-15);
        assert!(!m.additional_methods_required);
        // Running r.m.s. after the first second is flat at the r.m.s.
        let lin = running_rms_linear(&x, fs, 1.0).unwrap();
        assert!(lin[1000..].iter().all(|&v| rel(v, 3.0 / 2f64.sqrt()) < 1e-9));
        // A non-commensurate sine (3.3 Hz): MTVV within the window ripple, ≤ 1/(2π f τ) = 4.8 %.
        let x: Vec<f64> = (0..30_000).map(|i| (2.0 * PI * 3.3 * i as f64 / fs).sin()).collect();
        let m = metrics(&x, fs).unwrap();
        assert!(m.mtvv_ratio >= 1.0 && m.mtvv_ratio < 1.0 + 1.0 / (2.0 * PI * 3.3));
    }

    #[test]
    fn gaussian_noise_vdv_ratio() {
        // Source: closed form VDV/(a_w T^¼) → 3^¼ = 1.3161 for a Gaussian signal (timedomain.md
        // §4; the ratio is (kurtosis)^¼). Statistical tolerance: for N = 2·10⁶ iid samples the sample
        // kurtosis has s.d. √(24/N) = 3.5e-3, so the ratio has s.d. 1.316·3.5e-3/12 = 3.8e-4;
        // tolerance 2e-3 (> 5 s.d.). The seed makes the test deterministic.
        let mut g = Gauss::new(0x05EA_70F7);
        let x: Vec<f64> = (0..2_000_000).map(|_| 0.7 * g.next()).collect();
        let m = metrics(&x, 1000.0).unwrap();
        assert!((m.vdv_ratio - 3f64.powf(0.25)).abs() < 2e-3, "{}", m.vdv_ratio);
        assert!(rel(m.weighted_rms_ms2, 0.7) < 3e-3);
        // White noise, 1 s window of 1000 samples: MTVV/a_w ~ 1 + a few·√(2/1000).
        assert!(m.mtvv_ratio > 1.0 && m.mtvv_ratio < 1.3, "{}", m.mtvv_ratio);
    }

    /// Time after the stop at which the running r.m.s. first falls below 10 % of its steady value,
    /// interpolated linearly between samples.
    fn decay_time_to_10_percent(r: &[f64], stop: usize, steady: f64, fs: f64) -> f64 {
        let target = 0.1 * steady;
        let i = (stop..r.len()).find(|&i| r[i] < target).unwrap();
        let frac = (r[i - 1] - target) / (r[i - 1] - r[i]);
        ((i - 1) as f64 + frac - (stop - 1) as f64) / fs
    }

    #[test]
    fn running_rms_decay_iso_8041_1() {
        // Source: ISO 8041-1 running r.m.s. decay to 10 % of the steady value (timedomain.md §4):
        // 0.99 ± 0.05 s linear (τ = 1 s), 4.61 ± 0.25 s exponential (τ = 1 s). Closed forms:
        // sqrt(1 − t/τ) = 0.1 → 0.99 s; sqrt(e^{−t/τ}) = 0.1 → 2 ln 10 = 4.605 s (checked to 2 ms).
        let fs = 1000.0;
        let stop = 60_000;
        let mut x: Vec<f64> = (0..stop)
            .map(|i| 1.5 * (2.0 * PI * 20.0 * i as f64 / fs).sin())
            .collect();
        x.resize(stop + 10_000, 0.0);
        let steady = 1.5 / 2f64.sqrt();
        let lin = running_rms_linear(&x, fs, 1.0).unwrap();
        let exp = running_rms_exponential(&x, fs, 1.0).unwrap();
        assert!(rel(lin[stop - 1], steady) < 1e-9);
        assert!(rel(exp[stop - 1], steady) < 2e-3); // ripple of a 20 Hz sine through τ = 1 s
        let t_lin = decay_time_to_10_percent(&lin, stop, steady, fs);
        let t_exp = decay_time_to_10_percent(&exp, stop, steady, fs);
        assert!((t_lin - 0.99).abs() <= 0.05, "linear {t_lin}");
        assert!((t_exp - 4.61).abs() <= 0.25, "exponential {t_exp}");
        assert!((t_lin - 0.99).abs() < 2e-3, "linear {t_lin}");
        assert!((t_exp - 2.0 * 10f64.ln()).abs() < 2e-3, "exponential {t_exp}");
        // After τ the linear window is empty: exactly zero, not round-off.
        assert!(lin[stop + 1000..].iter().all(|&v| v == 0.0));
    }

    #[test]
    fn running_rms_of_a_constant_and_its_ramp_up() {
        // Source: definitions (module docs): window starting at 0 before τ; exact exponential update.
        let fs = 400.0;
        let x = vec![2.0; 2000];
        let lin = running_rms_linear(&x, fs, 0.5).unwrap(); // L = 200
        assert!(rel(lin[99], 2.0 * (100.0f64 / 200.0).sqrt()) < 1e-14);
        assert!(lin[199..].iter().all(|&v| rel(v, 2.0) < 1e-14));
        let exp = running_rms_exponential(&x, fs, 0.5).unwrap();
        // E_n = 4 (1 − e^{−(n+1)Δt/τ}).
        for n in [0usize, 10, 199, 1999] {
            let want = (4.0 * -(-((n + 1) as f64) / (fs * 0.5)).exp_m1()).sqrt();
            assert!(rel(exp[n], want) < 1e-12, "{n}: {} vs {want}", exp[n]);
        }
    }

    #[test]
    fn metrics_mtvv_is_the_largest_linear_running_rms_bit_for_bit() {
        // Source: the definition (MTVV = max of the linear running r.m.s., τ = 1 s): `metrics`
        // folds it in its one pass; it must give running_rms_linear's largest value exactly, for
        // records shorter than, equal to and longer than the window, a shock and a quiet tail.
        let fs = 400.0; // window L = 400 samples
        let mut rng = Gauss::new(11);
        for n in [1usize, 7, 399, 400, 401, 1200, 5000] {
            let mut x: Vec<f64> = (0..n).map(|_| rng.next()).collect();
            if n > 100 {
                x[n / 3] = 40.0;
                x[n - n / 4..].iter_mut().for_each(|v| *v *= 1e-6);
            }
            let want = running_rms_linear(&x, fs, MTVV_TAU_S)
                .unwrap()
                .into_iter()
                .fold(0.0, f64::max);
            let m = metrics(&x, fs).unwrap();
            assert_eq!(
                m.mtvv_ms2.to_bits(),
                want.to_bits(),
                "n = {n}: {} vs {want}",
                m.mtvv_ms2
            );
        }
    }

    #[test]
    fn long_record_running_rms_keeps_precision() {
        // Source: double-double prefix sums. 4·10⁶ samples of amplitude 100 followed by a 1e-3
        // amplitude tail: the window over the tail must see 1e-3, not cancellation error
        // (f64 prefix sums would leave ~4e4·1e-16·4e6 ≈ 2e-5 ≫ 1e-6 of absolute error in a_lin²).
        let fs = 1000.0;
        let mut x = vec![100.0; 4_000_000];
        x.extend(std::iter::repeat_n(1e-3, 5000));
        let lin = running_rms_linear(&x, fs, 1.0).unwrap();
        assert!(rel(*lin.last().unwrap(), 1e-3) < 1e-9, "{}", lin.last().unwrap());
    }

    #[test]
    fn shocks_trigger_the_additional_methods() {
        // Source: ISO 2631-1:1997 §6.2.1 (crest factor ≤ 9) and §6.3.3 (ratios 1.5 / 1.75).
        let fs = 1000.0;
        let mut x: Vec<f64> = (0..60_000)
            .map(|i| 0.1 * (2.0 * PI * 4.0 * i as f64 / fs).sin())
            .collect();
        for i in 0..50 {
            x[30_000 + i] += 5.0 * (PI * i as f64 / 50.0).sin();
        }
        let m = metrics(&x, fs).unwrap();
        assert!(
            m.crest_factor > 9.0 && m.mtvv_ratio > 1.5 && m.vdv_ratio > 1.75,
            "{m:?}"
        );
        assert!(m.additional_methods_required);
    }

    fn golden_signal(n: usize, fs: f64) -> Vec<f64> {
        // The formula of tests/data/gen_time_metrics.py, sampled at t = n / fs.
        (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                let fade = if t < 0.5 {
                    0.5 * (1.0 - (PI * t / 0.5).cos())
                } else {
                    1.0
                };
                let tone = 0.6 * (2.0 * PI * 1.7 * t).sin()
                    + 0.9 * (2.0 * PI * 4.3 * t).sin()
                    + 0.4 * (2.0 * PI * 11.9 * t).sin()
                    + 0.25 * (2.0 * PI * 37.0 * t).sin();
                let mut x = fade * tone;
                for k in 0..5 {
                    let t0 = 2.5 + 4.0 * k as f64;
                    if t >= t0 && t <= t0 + 0.05 {
                        x += 8.0 * (PI * (t - t0) / 0.05).sin();
                    }
                }
                x
            })
            .collect()
    }

    fn golden_csv(text: &str) -> Vec<(String, f64)> {
        text.lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .filter_map(|l| {
                let (a, b) = l.split_once(',')?;
                Some((a.trim().to_string(), b.trim().parse().ok()?))
            })
            .collect()
    }

    #[test]
    fn golden_metrics_from_independent_scipy_lsim() {
        // Source: tests/data/gen_time_metrics.py — Wk built from the ISO 8041-1 formulae as four
        // analogue sections, applied in zero state by scipy.signal.lsim at 32 kHz (a different
        // method: time stepping of the ODEs on a 32× finer grid), metrics with the same rectangle
        // rule. Expected differences: lsim's first-order hold at 32 kHz (≤ 2e-5 at 80 Hz) and the
        // half-sine kinks' content above 500 Hz aliased in the 1 kHz record. Tolerances: scalars
        // 3e-4 relative (measured ≤ 5.1e-5: crest factor 5.1e-5, MTVV 4.7e-5, a_w 2.0e-5, VDV 1.3e-5);
        // waveform 1e-3 of its peak (measured 2.8e-4, at the shock kinks).
        let fs = 1000.0;
        let x = golden_signal(20_000, fs);
        let y = weight(&x, fs, Weighting::Wk).unwrap();
        let m = metrics(&y, fs).unwrap();
        let golden = golden_csv(include_str!("../../tests/data/time_metrics_golden.csv"));
        assert_eq!(golden.len(), 7);
        for (name, want) in golden {
            let got = match name.as_str() {
                "duration_s" => m.duration_s,
                "weighted_rms_ms2" => m.weighted_rms_ms2,
                "vdv_m_s1_75" => m.vdv_m_s1_75,
                "mtvv_ms2" => m.mtvv_ms2,
                "crest_factor" => m.crest_factor,
                "mtvv_ratio" => m.mtvv_ratio,
                "vdv_ratio" => m.vdv_ratio,
                other => panic!("unknown golden field {other}"),
            };
            eprintln!("golden {name}: rust {got} scipy {want} rel {:e}", rel(got, want));
            assert!(
                rel(got, want) < 3e-4,
                "{name}: rust {got} vs scipy {want} ({:e})",
                rel(got, want)
            );
        }
        let wave = golden_csv(include_str!("../../tests/data/time_metrics_waveform.csv"));
        assert_eq!(wave.len(), 2000);
        let peak = wave.iter().fold(0.0f64, |p, (_, v)| p.max(v.abs()));
        let mut worst = 0.0f64;
        for (index, want) in &wave {
            let i: usize = index.parse().unwrap();
            worst = worst.max((y[i] - want).abs());
        }
        eprintln!("golden waveform: worst {:e} of peak", worst / peak);
        assert!(worst < 1e-3 * peak, "waveform: worst {worst:e} of peak {peak}");
    }

    #[test]
    fn bad_input_is_an_error_never_a_panic() {
        // Source: the module's contract (brief): empty, NaN/inf (first bad index), 50 Hz, bad τ.
        let w = Weighting::Wk;
        assert_eq!(weight(&[], 1000.0, w), Err(TimeError::EmptySignal));
        assert_eq!(weight_periodic(&[], 1000.0, w), Err(TimeError::EmptySignal));
        let mut x = vec![0.0; 10];
        x[3] = f64::NAN;
        x[7] = f64::INFINITY;
        match weight(&x, 1000.0, w) {
            Err(TimeError::NonFiniteSample { index: 3, value }) => assert!(value.is_nan()),
            other => panic!("{other:?}"),
        }
        x[3] = 0.0;
        assert_eq!(
            metrics(&x, 1000.0),
            Err(TimeError::NonFiniteSample {
                index: 7,
                value: f64::INFINITY
            })
        );
        let err = weight(&[1.0; 100], 50.0, w).unwrap_err();
        assert_eq!(
            err,
            TimeError::SampleRateTooLow {
                sample_rate_hz: 50.0,
                minimum_hz: 160.0
            }
        );
        let text = err.to_string();
        assert!(
            text.contains("50 Hz") && text.contains("160 Hz") && text.contains("80 Hz"),
            "{text}"
        );
        assert!(weight(&[1.0; 100], 160.0, w).is_ok());
        assert!(matches!(
            weight(&[1.0; 100], 159.9, w),
            Err(TimeError::SampleRateTooLow { .. })
        ));
        for fs in [f64::NAN, 0.0, -1000.0, f64::INFINITY] {
            assert!(
                matches!(weight(&[1.0], fs, w), Err(TimeError::InvalidSampleRate { .. })),
                "{fs}"
            );
            assert!(
                matches!(metrics(&[1.0], fs), Err(TimeError::InvalidSampleRate { .. })),
                "{fs}"
            );
        }
        assert_eq!(metrics(&[0.0; 5], 1000.0), Err(TimeError::ZeroSignal));
        assert!(matches!(weight(&[1.0], 1e300, w), Err(TimeError::TooLong { .. })));
        assert_eq!(metrics(&[], 1000.0), Err(TimeError::EmptySignal));
        for tau in [0.0, -1.0, f64::NAN] {
            assert!(matches!(
                running_rms_linear(&[1.0], 1000.0, tau),
                Err(TimeError::InvalidTimeConstant { .. })
            ));
            assert!(matches!(
                running_rms_exponential(&[1.0], 1000.0, tau),
                Err(TimeError::InvalidTimeConstant { .. })
            ));
        }
        assert_eq!(running_rms_linear(&[], 1000.0, 1.0), Err(TimeError::EmptySignal));
        // A single sample and a tiny τ still work.
        assert_eq!(weight(&[1.0], 1000.0, w).unwrap().len(), 1);
        assert_eq!(running_rms_linear(&[2.0, 2.0], 1000.0, 1e-9).unwrap(), vec![2.0, 2.0]);
        let m = metrics(&[2.0], 1000.0).unwrap();
        assert!(m.weighted_rms_ms2 == 2.0 && m.crest_factor == 1.0);
    }
}
