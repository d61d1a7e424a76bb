//! The fractional Zener foam law in the time domain, without memory: a spring plus a finite set
//! of Maxwell modes (a generalised Maxwell solid) that reproduces the law over a frequency band,
//! and an exact fixed-step update of the mode stresses for a time integrator.
//!
//! # The law as a spectrum of modes
//!
//! ```text
//!     G(s) = k + (C1 + C2 s^α)/(1 + b s^α),   τ = b^(1/α),   ΔG = C2/b − C1 ≥ 0
//!     (C1 + C2 s^α)/(1 + b s^α) = C1 + ΔG ∫ h(u) sτe^u/(1 + sτe^u) du                (Cole–Cole)
//!     h(u) = sin(απ) / (2π (cosh(αu) + cos(απ))),   h ≥ 0,   ∫ h du = 1
//! ```
//!
//! Discretised on the uniform grid u_j = jΔ (the trapezoid rule on the whole line):
//!
//! ```text
//!     G(s) ≈ spring + Σ_j g_j sτ_j/(1 + sτ_j),   g_j = ΔG h(u_j) Δ ≥ 0,   τ_j = τ e^(u_j)
//! ```
//!
//! - Spacing. The integrand is analytic in the strip |Im u| < d, d = min(π/2, π(1−α)/α) (poles
//!   of the mode kernel at Im u = ±π/2, of h at ±π(1−α)/α), so the rule's error falls like
//!   exp(−2πd/Δ). Δ = 2πd/ln(10⁵), at most 1: 0.857 for α ≤ 2/3, 0.43 at α = 0.8, 0.19 at
//!   α = 0.9 (the distribution narrows as α → 1, width ~ π(1 − α)).
//! - Span, from the band [ω_min, ω_max] ([`ModeBand`], default 0.5–80 Hz). Candidates cover
//!   τ_j ∈ [10⁻¹²/ω_max, 10¹²/ω_min]; the mass of h beyond the slow end goes into the spring
//!   (exact tail of h's distribution function). Then the slowest modes are lumped into the
//!   spring (error ≤ g_j/|1 + iω_min τ_j| at any band frequency) and the fastest dropped (error
//!   ≤ g_j ω_max τ_j/|1 + iω_max τ_j|) while each end's summed bound stays within
//!   10⁻⁴·G'(ω_min) ≤ 10⁻⁴·|G(ω)|. Lumping fast modes into the spring instead would be wrong (they
//!   are relaxed in the band). The time step plays no part: modes with τ_j ≪ Δt stay, the update
//!   handles them exactly (E_j → 0, r_j → g_j τ_j/Δt).
//! - Admissible by construction: every g_j ≥ 0 and spring ≥ k + C1, so G'' ≥ 0 at every
//!   frequency and the dissipation of each mode is non-negative.
//!
//! # The step
//!
//! Each mode carries an internal stress q_j with q_j' + q_j/τ_j = g_j ε'. For strain linear on
//! each step of length Δt the exact update is
//!
//! ```text
//!     q_j ← E_j q_j + r_j (ε_{n+1} − ε_n),   E_j = exp(−Δt/τ_j),   r_j = g_j τ_j (1 − E_j)/Δt
//!     σ_{n+1} = spring·ε_{n+1} + Σ q_j = K·ε_{n+1} + H
//!     K = spring + Σ r_j                    (instant stiffness, dσ_{n+1}/dε_{n+1})
//!     H = Σ E_j q_j − (Σ r_j)·ε_n           (history, fixed by the committed state)
//! ```
//!
//! so the stress at the end of a step is linear in the new strain ([`ModeStepper`]): a Newmark
//! step with Newton iterations evaluates `trial_stress_pa(ε)` = K ε + H at no cost (H is
//! computed once, by the previous `commit`) and commits once. Δt may change between steps; the
//! state (q_j, ε_n) is physical.
//!
//! Units: moduli, weights, stresses in Pa; τ_j, Δt in s; strain dimensionless; α, b, C2 as in
//! [`FractionalZener`] (b in s^α, C2 in Pa·s^α).
//!
//! # Accuracy and size (measured by the tests)
//!
//! |G*| and loss angle against [`FractionalZener::modulus_pa`] at 200 log-spaced frequencies in
//! 0.5–80 Hz; per α over 16 laws (b ∈ {10⁻³, 0.02, 0.2, 1} s^α; (k, C1, ΔG) = (40, 16, 214) kPa
//! as the paper's, (0, 0, 16) kPa, (40, 16, 0.16) kPa, (0, 1, 1600) kPa); modes for the
//! paper-like law (k 40 kPa, C1 16 kPa, b 0.02, ΔG 214 kPa) and the range over the 16:
//!
//! ```text
//!     α     Δ       modes (paper-like, range)   max |G*| rel. error   max phase error
//!     0.1   0.857   18   (0–23)                 8.9e-5                9.9e-5 rad
//!     0.2   0.857   20   (0–27)                 8.8e-5                9.1e-5 rad
//!     0.3   0.857   21   (0–29)                 9.2e-5                8.3e-5 rad
//!     0.4   0.857   20   (0–28)                 7.8e-5                9.3e-5 rad
//!     0.5   0.857   19   (0–27)                 6.9e-5                8.0e-5 rad
//!     0.6   0.857   17   (0–26)                 8.2e-5                9.2e-5 rad
//!     0.7   0.735   18   (3–27)                 9.1e-5                9.7e-5 rad
//!     0.8   0.429   28   (6–44)                 8.4e-5                1.2e-4 rad
//!     0.9   0.191   57   (10–93)                9.2e-5                1.1e-4 rad
//! ```
//!
//! The paper's law itself (k 40000, α 0.4, b 0.02, C1 16000, C2 4603) has 20 modes. The error is
//! the trimming budget's (about 10⁻⁴); the tests hold |G*| to 10⁻³ and the phase to 2·10⁻⁴ rad
//! (0.011°), also over 0.05–500 Hz and 2–20 Hz bands. Zero modes: a law whose whole spectrum
//! lies outside the band (e.g. ΔG tiny or τ far off) is a spring there. Mode counts grow like
//! 1/(1 − α) beyond α = 0.9 (0.95: up to ~190).
//!
//! In time, for t in 1/(2π·80) … 1/(2π·0.5) s (the band's times): relaxation G(t) = k + C1 +
//! ΔG E_α(−t^α/b) within 1.3e-4 (its relaxing part ΔG E_α within 4.3e-4 of itself, or of
//! 0.05·G(0+) where it is smaller), creep J(t) = 1/A + (b/B − 1/A) E_α(−(A/B) t^α),
//! A = k + C1, B = k b + C2, within 8.2e-5 (its creeping part within 4.2e-4). Outside those
//! times the series is not meant to be accurate: the lumped slow modes do not relax, the
//! dropped fast ones are missing from the initial response (G(0+) of the series is below
//! k + C2/b).
//!
//! Cost: one pass over three f64 arrays (decay, gain, q; structure of arrays padded to 4) per
//! `commit`: about 30 ns/step for the paper law's 20 modes, 80 ns for 57 modes (Intel Xeon
//! @ 2.00 GHz, shared, x86-64 baseline SSE2, best of 10 × 2·10⁶ steps).
//!
//! # References
//!
//! - The derivation (Cole–Cole spectrum of the fractional Zener law, spacing, trimming) is
//!   seatopt's own; the spectral form of the Mittag-Leffler relaxation is classical
//!   (Gorenflo & Mainardi).
//! - Test oracle, Mittag-Leffler function: R. Garrappa, SIAM J. Numer. Anal. 53 (2015)
//!   1350–1369; the golden values here are computed independently with mpmath
//!   (tests/data/gen_mittag_leffler.py).

use super::FractionalZener;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The frequency band over which a [`ModeSeries`] must reproduce its law, Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeBand {
    pub min_hz: f64,
    pub max_hz: f64,
}

impl ModeBand {
    /// The whole-body vibration band of ISO 2631-1 (0.5–80 Hz), the default.
    pub const WHOLE_BODY: ModeBand = ModeBand {
        min_hz: 0.5,
        max_hz: 80.0,
    };
}

impl Default for ModeBand {
    fn default() -> Self {
        Self::WHOLE_BODY
    }
}

/// One Maxwell mode: a spring of `weight_pa` in series with a dashpot, relaxation time `tau_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    pub weight_pa: f64,
    pub tau_s: f64,
}

/// Target of the discretisation error: the grid spacing is 2π·d/ln(1/DISCRETISATION), d the
/// half-width of the strip of analyticity of the Cole–Cole integrand (trapezoid rule on the line).
const DISCRETISATION: f64 = 1e-5;
/// Largest grid spacing in ln τ (the kernel's own width limits the spacing for small α).
const MAX_STEP: f64 = 1.0;
/// Error budget of each trimmed end (slow modes lumped, fast modes dropped), relative to G'(ω_min).
const TRIM: f64 = 1e-4;
/// Candidate modes span ln τ from ln(CANDIDATE/ω_max) to ln(1/(CANDIDATE·ω_min)).
const CANDIDATE: f64 = 1e-12;
/// Modes are processed in groups of LANES (padding modes have zero weight and gain).
const LANES: usize = 4;

/// Cole–Cole density of ln(τ_j/τ): h(u) = sin(απ) / (2π (cosh(αu) + cos(απ))), ∫ h du = 1.
fn cole_cole_density(alpha: f64, u: f64) -> f64 {
    let c = (alpha * u).cosh();
    if !c.is_finite() {
        return 0.0;
    }
    (alpha * PI).sin() / (2.0 * PI * (c + (alpha * PI).cos()))
}

/// ∫_u^∞ h(v) dv = 1/2 − atan(tan(απ/2) tanh(αu/2)) / (απ).
fn cole_cole_upper_tail(alpha: f64, u: f64) -> f64 {
    (0.5 - ((alpha * PI / 2.0).tan() * (alpha * u / 2.0).tanh()).atan() / (alpha * PI)).max(0.0)
}

/// Grid spacing in u = ln(τ_j/τ) for exponent α: the integrand h(u)·K(ωτe^u) is analytic in the
/// strip |Im u| < d, d = min(π/2, π(1−α)/α) (poles of K at Im u = ±π/2, of h at ±π(1−α)/α), and
/// the trapezoid rule's error falls as exp(−2πd/Δ).
pub fn grid_step(alpha: f64) -> f64 {
    let d = (PI / 2.0).min(PI * (1.0 - alpha) / alpha);
    (2.0 * PI * d / (1.0 / DISCRETISATION).ln()).min(MAX_STEP)
}

/// The fractional Zener law as a spring plus Maxwell modes.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeSeries {
    spring_pa: f64,
    modes: Vec<Mode>,
    band: ModeBand,
}

impl ModeSeries {
    /// The mode series of `law`, accurate over `band`.
    ///
    /// # Panics
    /// If the band is not 0 < min_hz < max_hz, both finite.
    pub fn new(law: &FractionalZener, band: ModeBand) -> ModeSeries {
        assert!(
            band.min_hz > 0.0 && band.max_hz > band.min_hz && band.max_hz.is_finite(),
            "mode band must satisfy 0 < min_hz < max_hz < inf, got {band:?}"
        );
        let alpha = law.alpha();
        let b = law.b_s_alpha();
        let equilibrium = law.k_pa() + law.c1_pa();
        // ΔG ≥ 0 up to the rounding slack the admissibility check allows.
        let delta_g = (law.c2_pa_s_alpha() / b - law.c1_pa()).max(0.0);
        if delta_g == 0.0 {
            return ModeSeries {
                spring_pa: equilibrium,
                modes: Vec::new(),
                band,
            };
        }
        let ln_tau = b.ln() / alpha;
        let w_lo = 2.0 * PI * band.min_hz;
        let w_hi = 2.0 * PI * band.max_hz;
        let step = grid_step(alpha);
        // Candidate nodes u_j = jΔ (relative to ln τ) inside the candidate span.
        let ln_lo = (CANDIDATE / w_hi).ln() - ln_tau;
        let ln_hi = (1.0 / (CANDIDATE * w_lo)).ln() - ln_tau;
        let j_lo = (ln_lo / step).ceil() as i64;
        let j_hi = (ln_hi / step).floor() as i64;
        let mut spring = equilibrium;
        // Slow tail beyond the candidates: its whole mass acts as a spring in the band.
        spring += delta_g * cole_cole_upper_tail(alpha, (j_hi as f64 + 0.5) * step);
        let mut modes: Vec<Mode> = (j_lo..=j_hi)
            .map(|j| {
                let u = j as f64 * step;
                Mode {
                    weight_pa: delta_g * cole_cole_density(alpha, u) * step,
                    tau_s: (ln_tau + u).exp(),
                }
            })
            .filter(|m| m.weight_pa > 0.0)
            .collect();
        // Trim the ends while the bound of the error they cause stays in budget. Lumping mode j
        // into the spring errs by g_j/|1 + iωτ_j| ≤ g_j/|1 + iω_min τ_j|; dropping it errs by
        // g_j ωτ_j/|1 + iωτ_j| ≤ the same at ω_max. |G(ω)| ≥ G'(ω) ≥ G'(ω_min) in the band.
        let budget = TRIM * law.storage_pa(w_lo);
        let mut spent = 0.0;
        while let Some(m) = modes.last() {
            let x = w_lo * m.tau_s;
            let e = m.weight_pa / (1.0 + x * x).sqrt();
            if spent + e > budget {
                break;
            }
            spent += e;
            spring += m.weight_pa;
            modes.pop();
        }
        let mut spent = 0.0;
        let mut drop = 0;
        for m in &modes {
            let x = w_hi * m.tau_s;
            let e = m.weight_pa * x / (1.0 + x * x).sqrt();
            if spent + e > budget {
                break;
            }
            spent += e;
            drop += 1;
        }
        modes.drain(..drop);
        ModeSeries {
            spring_pa: spring,
            modes,
            band,
        }
    }

    /// The equilibrium spring, Pa: k + C1 + the slow modes lumped into it.
    pub fn spring_pa(&self) -> f64 {
        self.spring_pa
    }

    /// The Maxwell modes, fastest first.
    pub fn modes(&self) -> &[Mode] {
        &self.modes
    }

    /// The band the series was built for.
    pub fn band(&self) -> ModeBand {
        self.band
    }

    /// Complex modulus of the series, Pa: spring + Σ g_j iωτ_j/(1 + iωτ_j).
    pub fn modulus_pa(&self, omega_rad_s: f64) -> Complex64 {
        let mut g = Complex64::new(self.spring_pa, 0.0);
        for m in &self.modes {
            let x = omega_rad_s * m.tau_s;
            // ix/(1 + ix) = (x² + ix)/(1 + x²)
            let d = m.weight_pa / (1.0 + x * x);
            g += Complex64::new(d * x * x, d * x);
        }
        g
    }

    /// Relaxation modulus of the series, Pa: the stress at time t ≥ 0 after a unit strain step
    /// at t = 0, spring + Σ g_j e^(−t/τ_j).
    pub fn relaxation_pa(&self, t_s: f64) -> f64 {
        self.spring_pa
            + self
                .modes
                .iter()
                .map(|m| m.weight_pa * (-t_s / m.tau_s).exp())
                .sum::<f64>()
    }

    /// A stepper for the fixed step `dt_s` (> 0), at rest with zero strain.
    ///
    /// # Panics
    /// If `dt_s` is not a finite number > 0.
    pub fn stepper(&self, dt_s: f64) -> ModeStepper {
        let n = self.modes.len();
        let padded = n.div_ceil(LANES) * LANES;
        let mut weight = vec![0.0; padded];
        let mut tau = vec![1.0; padded];
        for (i, m) in self.modes.iter().enumerate() {
            weight[i] = m.weight_pa;
            tau[i] = m.tau_s;
        }
        let mut s = ModeStepper {
            dt_s: f64::NAN,
            spring_pa: self.spring_pa,
            modes: n,
            weight,
            tau,
            decay: vec![0.0; padded],
            gain: vec![0.0; padded],
            q: vec![0.0; padded],
            strain: 0.0,
            gain_sum: 0.0,
            internal_sum: 0.0,
            decayed_sum: 0.0,
        };
        s.set_dt(dt_s);
        s
    }
}

/// The mode loop of [`ModeStepper::commit`]: q_j ← E_j q_j + r_j Δε, returning Σ E_j q_j (the
/// decayed part of the next step's history). Separate slices as arguments tell the compiler they
/// do not alias; the lane-wise loops on fixed-size chunks become vector operations. Each chunk is
/// computed into a local array and stored whole: written lane by lane into `q`, the compiler kept
/// the vector form in some builds and split it into scalar loads and stores in others (the same
/// source, 8 % of a population's time in time).
#[inline]
#[allow(clippy::needless_range_loop)]
fn advance(q: &mut [[f64; LANES]], decay: &[[f64; LANES]], gain: &[[f64; LANES]], de: f64) -> f64 {
    let mut acc = [0.0; LANES];
    for ((q, e), r) in q.iter_mut().zip(decay).zip(gain) {
        let old = *q;
        let next: [f64; LANES] = std::array::from_fn(|l| e[l] * old[l] + r[l] * de);
        *q = next;
        for l in 0..LANES {
            acc[l] += e[l] * next[l];
        }
    }
    acc.iter().sum()
}

/// Exact update of the mode series for strain piecewise linear in time, on steps of Δt:
///
/// ```text
///     q_j ← E_j q_j + r_j (ε_{n+1} − ε_n),   E_j = exp(−Δt/τ_j),   r_j = g_j τ_j (1 − E_j)/Δt
///     σ_{n+1} = spring ε_{n+1} + Σ q_j = instant ε_{n+1} + history
///     instant = spring + Σ r_j,   history = Σ E_j q_j − (Σ r_j) ε_n
/// ```
///
/// The stepper owns the committed state (q_j, ε_n). `history_pa` is computed once per step (at
/// the previous commit), so a Newton iteration can evaluate trial stresses at no cost and
/// `commit` once. Δt may be changed between steps ([`ModeStepper::set_dt`]): the state is the
/// physical internal stresses, independent of the step. Nothing allocates after construction.
#[derive(Debug, Clone)]
pub struct ModeStepper {
    dt_s: f64,
    spring_pa: f64,
    /// Number of real modes; the arrays below are padded to a multiple of LANES.
    modes: usize,
    weight: Vec<f64>,
    tau: Vec<f64>,
    decay: Vec<f64>,
    gain: Vec<f64>,
    q: Vec<f64>,
    strain: f64,
    gain_sum: f64,
    /// Σ q_j of the committed state.
    internal_sum: f64,
    /// Σ E_j q_j for the pending step.
    decayed_sum: f64,
}

impl ModeStepper {
    /// The step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Changes the step for the following steps (the state is kept).
    ///
    /// # Panics
    /// If `dt_s` is not a finite number > 0.
    pub fn set_dt(&mut self, dt_s: f64) {
        assert!(
            dt_s.is_finite() && dt_s > 0.0,
            "time step must be finite and > 0, got {dt_s}"
        );
        self.dt_s = dt_s;
        let mut gain_sum = 0.0;
        let mut decayed = 0.0;
        for i in 0..self.q.len() {
            let x = dt_s / self.tau[i];
            let e = (-x).exp();
            // τ(1 − e^(−x))/Δt = −expm1(−x)/x, accurate for x → 0
            let r = if x < 1e-300 { 1.0 } else { -(-x).exp_m1() / x };
            self.decay[i] = if i < self.modes { e } else { 0.0 };
            self.gain[i] = self.weight[i] * r;
            gain_sum += self.gain[i];
            decayed += self.decay[i] * self.q[i];
        }
        self.gain_sum = gain_sum;
        self.decayed_sum = decayed;
    }

    /// dσ_{n+1}/dε_{n+1}, Pa: spring + Σ r_j.
    pub fn instant_stiffness_pa(&self) -> f64 {
        self.spring_pa + self.gain_sum
    }

    /// The part of σ_{n+1} fixed by the committed state, Pa: Σ E_j q_j − (Σ r_j) ε_n.
    pub fn history_pa(&self) -> f64 {
        self.decayed_sum - self.gain_sum * self.strain
    }

    /// Stress at the end of the pending step if the strain there is `strain_next`, Pa; nothing
    /// is committed.
    pub fn trial_stress_pa(&self, strain_next: f64) -> f64 {
        self.instant_stiffness_pa() * strain_next + self.history_pa()
    }

    /// The committed strain ε_n.
    pub fn strain(&self) -> f64 {
        self.strain
    }

    /// The committed stress, Pa: spring ε_n + Σ q_j.
    pub fn stress_pa(&self) -> f64 {
        self.spring_pa * self.strain + self.internal_sum
    }

    /// The committed internal (mode) stresses q_j, Pa, fastest mode first.
    pub fn internal_stresses_pa(&self) -> &[f64] {
        &self.q[..self.modes]
    }

    /// Ends the pending step at strain `strain_next` and returns the stress there, Pa.
    pub fn commit(&mut self, strain_next: f64) -> f64 {
        let de = strain_next - self.strain;
        // Σ q_j after the step is known beforehand: Σ (E_j q_j + r_j Δε) = decayed + R Δε. Only
        // Σ E_j q_j for the next step needs the loop.
        self.internal_sum = self.decayed_sum + self.gain_sum * de;
        self.strain = strain_next;
        self.decayed_sum = advance(
            self.q.as_chunks_mut::<LANES>().0,
            self.decay.as_chunks::<LANES>().0,
            self.gain.as_chunks::<LANES>().0,
            de,
        );
        self.stress_pa()
    }

    /// Ends the pending step at the strain that makes the stress `stress_next` (stress control)
    /// and returns that strain.
    pub fn commit_stress(&mut self, stress_next: f64) -> f64 {
        let strain = (stress_next - self.history_pa()) / self.instant_stiffness_pa();
        self.commit(strain);
        strain
    }

    /// Back to rest at zero strain.
    pub fn reset(&mut self) {
        self.relax_at(0.0);
    }

    /// Fully relaxed at `strain` (held for ever): q_j = 0, stress = spring·strain.
    pub fn relax_at(&mut self, strain: f64) {
        self.q.fill(0.0);
        self.strain = strain;
        self.internal_sum = 0.0;
        self.decayed_sum = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALPHAS: [f64; 9] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];

    fn law(k: f64, alpha: f64, b: f64, c1: f64, c2: f64) -> FractionalZener {
        FractionalZener::new(k, alpha, b, c1, c2).unwrap()
    }

    /// The representative law of seatopt's model.md §4 (ε0 0.5, amplitude 0.1).
    fn paper() -> FractionalZener {
        law(40_000.0, 0.4, 0.02, 16_000.0, 4603.0)
    }

    /// Laws of exponent α: b ∈ {1e-3, 0.02, 0.2, 1} s^α times constant sets (k, C1, ΔG) from the
    /// paper's, a pure fractional element (k = C1 = 0), a nearly elastic foam and a strong one.
    fn laws(alpha: f64) -> Vec<FractionalZener> {
        let mut v = vec![];
        for b in [1e-3, 0.02, 0.2, 1.0] {
            for (k, c1, dg) in [
                (40e3, 16e3, 214e3),
                (0.0, 0.0, 16e3),
                (40e3, 16e3, 160.0),
                (0.0, 1e3, 1.6e6),
            ] {
                v.push(law(k, alpha, b, c1, b * (c1 + dg)));
            }
        }
        v
    }

    fn log_space(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
        (0..n).map(move |i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
    }

    /// (max relative |G*| error, max phase error in rad) at 200 log-spaced frequencies of `band`.
    fn band_error(law: &FractionalZener, s: &ModeSeries, band: ModeBand) -> (f64, f64) {
        let mut e_mag: f64 = 0.0;
        let mut e_ph: f64 = 0.0;
        for f in log_space(band.min_hz, band.max_hz, 200) {
            let w = 2.0 * PI * f;
            let g = law.modulus_pa(w);
            let h = s.modulus_pa(w);
            e_mag = e_mag.max((h.norm() / g.norm() - 1.0).abs());
            e_ph = e_ph.max((h.arg() - g.arg()).abs());
        }
        (e_mag, e_ph)
    }

    /// |G*| within 1e-3 (the requirement; measured ≤ 1e-4) and the loss angle within 2e-4 rad
    /// (0.011°; measured ≤ 1.2e-4 rad) over 0.5–80 Hz, for α = 0.1 … 0.9 and 16 laws each plus
    /// the paper's. Prints the accuracy table of the module docs (`-- --nocapture`).
    #[test]
    fn modulus_matches_the_law_over_the_band() {
        let band = ModeBand::default();
        let (mag, ph) = band_error(&paper(), &ModeSeries::new(&paper(), band), band);
        assert!(mag <= 1e-3 && ph <= 2e-4, "paper law: {mag:e} {ph:e}");
        for alpha in ALPHAS {
            let (mut worst_mag, mut worst_ph, mut min_n, mut max_n) = (0.0f64, 0.0f64, usize::MAX, 0);
            for l in laws(alpha) {
                let s = ModeSeries::new(&l, band);
                let (mag, ph) = band_error(&l, &s, band);
                assert!(mag <= 1e-3, "α {alpha} {l:?}: |G*| error {mag:e}");
                assert!(ph <= 2e-4, "α {alpha} {l:?}: phase error {ph:e} rad");
                worst_mag = worst_mag.max(mag);
                worst_ph = worst_ph.max(ph);
                min_n = min_n.min(s.modes().len());
                max_n = max_n.max(s.modes().len());
            }
            let p = law(40e3, alpha, 0.02, 16e3, 0.02 * (16e3 + 214e3));
            println!(
                "α {alpha}: Δln τ {:.3}, modes {} (paper-like) {min_n}..{max_n} (all), |G*| {worst_mag:.1e}, phase {worst_ph:.1e} rad",
                grid_step(alpha),
                ModeSeries::new(&p, band).modes().len()
            );
        }
    }

    /// A band other than the default is honoured to the same accuracy.
    #[test]
    fn other_bands_are_honoured() {
        for band in [
            ModeBand {
                min_hz: 0.05,
                max_hz: 500.0,
            },
            ModeBand {
                min_hz: 2.0,
                max_hz: 20.0,
            },
        ] {
            for alpha in [0.2, 0.5, 0.9] {
                for l in laws(alpha) {
                    let (mag, ph) = band_error(&l, &ModeSeries::new(&l, band), band);
                    assert!(mag <= 1e-3 && ph <= 2e-4, "{band:?} α {alpha}: {mag:e} {ph:e}");
                }
            }
        }
    }

    /// Admissible by construction: every weight ≥ 0 and finite, spring ≥ k + C1, relaxation times
    /// increasing; the count stays modest (≤ 100 for α ≤ 0.9).
    #[test]
    fn weights_are_admissible() {
        for alpha in ALPHAS.into_iter().chain([0.01, 0.97]) {
            for l in laws(alpha) {
                let s = ModeSeries::new(&l, ModeBand::default());
                assert!(s.spring_pa() >= l.k_pa() + l.c1_pa());
                assert!(s.modes().iter().all(|m| m.weight_pa >= 0.0 && m.weight_pa.is_finite()));
                assert!(s.modes().windows(2).all(|w| w[0].tau_s < w[1].tau_s));
                if alpha <= 0.9 {
                    assert!(s.modes().len() <= 100, "α {alpha}: {} modes", s.modes().len());
                }
                // The static and instantaneous limits bracket the law's.
                let g_inf = l.k_pa() + l.c2_pa_s_alpha() / l.b_s_alpha();
                let total = s.spring_pa() + s.modes().iter().map(|m| m.weight_pa).sum::<f64>();
                assert!(total <= g_inf * (1.0 + 1e-3), "α {alpha}: {total} > {g_inf}");
            }
        }
        // An elastic foam (C2 = b·C1) has no modes.
        let s = ModeSeries::new(&law(1.0, 0.4, 0.02, 1000.0, 20.0), ModeBand::default());
        assert!(s.modes().is_empty());
        assert_eq!(s.spring_pa(), 1001.0);
    }

    #[test]
    #[should_panic(expected = "mode band")]
    fn a_reversed_band_is_refused() {
        let _ = ModeSeries::new(
            &paper(),
            ModeBand {
                min_hz: 80.0,
                max_hz: 0.5,
            },
        );
    }

    #[test]
    fn the_paper_law_has_few_modes() {
        let s = ModeSeries::new(&paper(), ModeBand::default());
        assert!((10..=30).contains(&s.modes().len()), "{}", s.modes().len());
    }

    // ---- time domain ---------------------------------------------------------------------------

    /// z_i of the golden table: 10^(−2 + i/10).
    fn golden_z(i: usize) -> f64 {
        10f64.powf(-2.0 + i as f64 / 10.0)
    }

    fn golden(alpha: f64) -> &'static [f64; 51] {
        &ML_GOLDEN.iter().find(|(a, _)| (a - alpha).abs() < 1e-9).unwrap().1
    }

    /// The times the band is expected to resolve: 1/(2π·80) … 1/(2π·0.5) s.
    fn band_times() -> (f64, f64) {
        let b = ModeBand::default();
        (1.0 / (2.0 * PI * b.max_hz), 1.0 / (2.0 * PI * b.min_hz))
    }

    /// Steps `s` from its state through the (increasing) target times with geometrically
    /// growing steps (ratio `grow`) starting at `dt0`, landing exactly on each target; `drive`
    /// commits one step given the stepper. Returns the value `drive` reports at each target.
    fn march(
        s: &mut ModeStepper,
        t0: f64,
        dt0: f64,
        grow: f64,
        targets: &[f64],
        mut drive: impl FnMut(&mut ModeStepper) -> f64,
    ) -> Vec<f64> {
        let mut t = t0;
        let mut dt = dt0;
        let mut out = vec![];
        for &target in targets {
            loop {
                let last = t + dt >= target * (1.0 - 1e-12);
                let h = if last { target - t } else { dt };
                if h > 0.0 {
                    s.set_dt(h);
                    let v = drive(s);
                    t += h;
                    if last {
                        out.push(v);
                    }
                } else {
                    out.push(drive_value_unchanged(s));
                }
                dt *= grow;
                if last {
                    break;
                }
            }
        }
        out
    }

    fn drive_value_unchanged(s: &ModeStepper) -> f64 {
        s.stress_pa()
    }

    /// (t, golden E_α) pairs for the relaxation (z = t^α/b) or creep (z = (A/B) t^α) oracle, at
    /// the golden grid points whose t lies in the band's times.
    fn oracle_points(l: &FractionalZener, creep: bool) -> Vec<(f64, f64)> {
        let (lo, hi) = band_times();
        let a = l.k_pa() + l.c1_pa();
        let bb = l.k_pa() * l.b_s_alpha() + l.c2_pa_s_alpha();
        let scale = if creep { bb / a } else { l.b_s_alpha() };
        let e = golden(l.alpha());
        (0..51)
            .map(|i| ((golden_z(i) * scale).powf(1.0 / l.alpha()), e[i]))
            .filter(|&(t, _)| t >= lo && t <= hi)
            .collect()
    }

    /// Laws for the time-domain oracles: the paper's and, per α, three b with its constants.
    fn time_laws() -> Vec<FractionalZener> {
        let mut v = vec![paper()];
        for alpha in ALPHAS {
            for b in [0.02, 0.2, 1.0] {
                v.push(law(40e3, alpha, b, 16e3, b * (16e3 + 214e3)));
                v.push(law(0.0, alpha, b, 0.0, b * 16e3));
            }
        }
        v
    }

    /// Relaxation G(t) = k + C1 + ΔG·E_α(−t^α/b) against the golden E_α (ML_GOLDEN: mpmath,
    /// series/Talbot vs spectral integral agreeing to 1e-12), for t in 1/(2π·80) … 1/(2π·0.5) s.
    /// Tolerances: G(t) relative 2e-4; the relaxing part ΔG·E_α alone relative 2e-3 of itself
    /// or 1e-4 of G(0+) = k + C2/b, whichever is larger (it is small at late times where the
    /// lumped slow modes err by g_j·t/τ_j). Both the series' exact step response and the stepper
    /// (a 1e-9 s ramp, then geometric steps) are checked.
    #[test]
    fn relaxation_matches_mittag_leffler() {
        let mut worst = (0.0f64, 0.0f64);
        let mut points = 0;
        for l in time_laws() {
            let s = ModeSeries::new(&l, ModeBand::default());
            let dg = l.c2_pa_s_alpha() / l.b_s_alpha() - l.c1_pa();
            let g_eq = l.k_pa() + l.c1_pa();
            let g0 = g_eq + dg;
            let pts = oracle_points(&l, false);
            let targets: Vec<f64> = pts.iter().map(|p| p.0).collect();
            let mut st = s.stepper(1e-9);
            st.commit(1.0);
            let stepped = march(&mut st, 1e-9, 1e-6, 1.05, &targets, |st| st.commit(1.0));
            for (&(t, e), &stepped) in pts.iter().zip(&stepped) {
                let exact = g_eq + dg * e;
                // The ramp over [0, 1e-9] s delays the response by 0.5e-9 s: negligible.
                for got in [s.relaxation_pa(t), stepped] {
                    let rel = (got / exact - 1.0).abs();
                    let part = (got - g_eq - dg * e).abs() / (dg * e).max(0.05 * g0);
                    assert!(rel <= 2e-4, "{l:?} t {t}: G {got} vs {exact} ({rel:e})");
                    assert!(part <= 2e-3, "{l:?} t {t}: relaxing part off by {part:e}");
                    worst = (worst.0.max(rel), worst.1.max(part));
                }
                points += 1;
            }
        }
        assert!(points > 100, "{points} oracle points");
        println!(
            "relaxation: {points} points, worst G(t) {:.1e}, relaxing part {:.1e}",
            worst.0, worst.1
        );
    }

    /// Creep under a held unit stress, strain from the stepper under stress control, against
    /// J(t) = 1/A + (b/B − 1/A)·E_α(−(A/B) t^α), A = k + C1, B = k·b + C2 (Laplace check: J(s) =
    /// (1 + b s^α)/(s (A + B s^α)) = 1/(s G(s))). Golden E_α as for relaxation; t in
    /// 1/(2π·80) … 1/(2π·0.5) s; steps from 1e-9 s growing by 0.2 % (the strain is not
    /// piecewise linear, so the step matters here). Tolerance: J relative 3e-4, the creeping part
    /// J(t) − b/B relative 2e-3 of itself or 1e-4 of J(∞) = 1/A.
    #[test]
    fn creep_matches_mittag_leffler() {
        let mut worst = (0.0f64, 0.0f64);
        let mut points = 0;
        for l in time_laws().into_iter().filter(|l| l.k_pa() + l.c1_pa() > 0.0) {
            let s = ModeSeries::new(&l, ModeBand::default());
            let a = l.k_pa() + l.c1_pa();
            let bb = l.k_pa() * l.b_s_alpha() + l.c2_pa_s_alpha();
            let j0 = l.b_s_alpha() / bb;
            let pts = oracle_points(&l, true);
            let targets: Vec<f64> = pts.iter().map(|p| p.0).collect();
            let mut st = s.stepper(1e-9);
            st.commit_stress(1.0);
            let strains = march(&mut st, 1e-9, 1e-9, 1.002, &targets, |st| st.commit_stress(1.0));
            for (&(t, e), &got) in pts.iter().zip(&strains) {
                let exact = 1.0 / a + (j0 - 1.0 / a) * e;
                let rel = (got / exact - 1.0).abs();
                let part = ((got - j0) - (exact - j0)).abs() / (exact - j0).max(0.05 / a);
                assert!(rel <= 3e-4, "{l:?} t {t}: J {got} vs {exact} ({rel:e})");
                assert!(part <= 2e-3, "{l:?} t {t}: creeping part off by {part:e}");
                worst = (worst.0.max(rel), worst.1.max(part));
                points += 1;
            }
        }
        assert!(points > 50, "{points} oracle points");
        println!(
            "creep: {points} points, worst J(t) {:.1e}, creeping part {:.1e}",
            worst.0, worst.1
        );
    }

    /// The update is exact for piecewise-linear strain: a ramp to 1 over T then a hold gives
    /// spring ε + Σ g_j (τ_j/T)(1 − e^(−T/τ_j)) e^(−(t−T)/τ_j), whatever the steps.
    #[test]
    fn the_update_is_exact_for_piecewise_linear_strain() {
        let s = ModeSeries::new(&paper(), ModeBand::default());
        let ramp = 0.01;
        let exact = |t: f64| {
            let (e, dur) = if t <= ramp { (t / ramp, t) } else { (1.0, ramp) };
            s.spring_pa() * e
                + s.modes()
                    .iter()
                    .map(|m| {
                        let x = dur / m.tau_s;
                        m.weight_pa * m.tau_s / ramp * (-(-x).exp_m1()) * (-(t - dur) / m.tau_s).exp()
                    })
                    .sum::<f64>()
        };
        for n_ramp in [1usize, 3, 10] {
            let dt = ramp / n_ramp as f64;
            let mut st = s.stepper(dt);
            let mut t = 0.0;
            for i in 1..=n_ramp {
                t = dt * i as f64;
                let trial = st.trial_stress_pa(t / ramp);
                let got = st.commit(t / ramp);
                assert!((trial - got).abs() <= 1e-12 * got.abs(), "trial {trial} vs {got}");
                assert!((got / exact(t) - 1.0).abs() < 1e-12, "n {n_ramp} t {t}");
            }
            // then hold with uneven steps
            for h in [1e-4, 0.05, 0.3, 2.0] {
                st.set_dt(h);
                t += h;
                let got = st.commit(1.0);
                assert!((got / exact(t) - 1.0).abs() < 1e-12, "n {n_ramp} t {t}");
            }
        }
    }

    /// The trial stress is the committed one and is linear in the trial strain with slope
    /// instant_stiffness; trials change nothing.
    #[test]
    fn trial_stress_is_linear_and_commits_consistently() {
        let s = ModeSeries::new(&paper(), ModeBand::default());
        let mut st = s.stepper(1e-3);
        for n in 0..200 {
            let eps = (0.1 * n as f64).sin() * 0.01;
            let h = st.history_pa();
            let k = st.instant_stiffness_pa();
            for trial in [-0.02, 0.0, 0.013] {
                let sigma = st.trial_stress_pa(trial);
                assert!((sigma - (k * trial + h)).abs() <= 1e-9 * (1.0 + sigma.abs()));
            }
            assert_eq!(st.history_pa(), h, "a trial changed the state");
            let want = st.trial_stress_pa(eps);
            let got = st.commit(eps);
            assert!((got - want).abs() <= 1e-9 * (1.0 + got.abs()), "{got} vs {want}");
            assert_eq!(st.strain(), eps);
        }
        // The instantaneous stiffness lies between G(0) and the series' G(∞).
        let total = s.spring_pa() + s.modes().iter().map(|m| m.weight_pa).sum::<f64>();
        assert!(st.instant_stiffness_pa() > s.spring_pa() && st.instant_stiffness_pa() < total);
        assert_eq!(st.internal_stresses_pa().len(), s.modes().len());
        st.reset();
        assert_eq!((st.strain(), st.stress_pa(), st.history_pa()), (0.0, 0.0, 0.0));
        st.relax_at(0.5);
        assert_eq!(st.stress_pa(), 0.5 * s.spring_pa());
        assert_eq!(st.trial_stress_pa(0.5), 0.5 * s.spring_pa());
    }

    /// A steady harmonic strain through the stepper reproduces the series' modulus (the update
    /// is exact up to the linear interpolation of the sine between samples: about (ωΔt)²/24).
    #[test]
    fn harmonic_steady_state_matches_the_modulus() {
        let s = ModeSeries::new(&paper(), ModeBand::default());
        let f = 10.0;
        let dt = 1.0 / (f * 2000.0);
        let mut st = s.stepper(dt);
        let n_period = 2000;
        // pre-roll 20 time constants of the slowest retained mode, then one period of Fourier sums
        let slowest = s.modes().last().unwrap().tau_s;
        let periods = ((20.0 * slowest * f).ceil() as usize).max(5);
        let (mut re, mut im) = (0.0, 0.0);
        for n in 1..=(periods + 1) * n_period {
            let t = n as f64 * dt;
            let w = 2.0 * PI * f;
            let sigma = st.commit((w * t).sin());
            if n > periods * n_period {
                re += sigma * (w * t).sin();
                im += sigma * (w * t).cos();
            }
        }
        let got = Complex64::new(re, im) * (2.0 / n_period as f64);
        let want = s.modulus_pa(2.0 * PI * f);
        assert!((got - want).norm() / want.norm() < 1e-5, "{got} vs {want}");
    }

    // Generated by tests/data/gen_mittag_leffler.py (mpmath; power series or Talbot inversion
    // cross-checked against the spectral integral to 30 digits); do not edit by hand.
    /// E_α(−z) at z_i = 10^(−2 + i/10), i = 0..50, per α (tests/data/gen_mittag_leffler.py).
    const ML_GOLDEN: [(f64, [f64; 51]); 9] = [
        (
            0.1,
            [
                0.9895964392973549,
                0.9869373884573232,
                0.9836098109547154,
                0.9794519720652181,
                0.9742666013471767,
                0.967815110720525,
                0.9598120464921944,
                0.9499206085594113,
                0.9377505367604108,
                0.9228602477365718,
                0.9047657422574316,
                0.8829593305205291,
                0.8569413336735932,
                0.8262671412844284,
                0.790609770392094,
                0.74983396510775,
                0.7040720869351852,
                0.6537859211520186,
                0.599794786342992,
                0.5432523566546027,
                0.4855644643110821,
                0.42825628228967155,
                0.3728137906906204,
                0.32053359459283987,
                0.2724122210748646,
                0.22909248864999868,
                0.1908671558502618,
                0.15772629031435223,
                0.12942870303602538,
                0.10557897001668456,
                0.08569695701065469,
                0.06927307008232025,
                0.05580756170502932,
                0.04483540270919337,
                0.03593967427454648,
                0.02875669197193427,
                0.022975694049259924,
                0.018335305884338668,
                0.014618363158560532,
                0.011646144198009205,
                0.009272657231311859,
                0.007379342783316088,
                0.005870362121898445,
                0.004668524525357495,
                0.003711837393903492,
                0.002950627068494258,
                0.0023451625288230284,
                0.0018637106358694842,
                0.0014809548349000896,
                0.0011767158235705074,
                0.0009349205536058907,
            ],
        ),
        (
            0.2,
            [
                0.9892203533018735,
                0.9864651565574544,
                0.9830172572329725,
                0.9787090788661611,
                0.9733362384756392,
                0.9666515737511938,
                0.9583594316104402,
                0.9481110985785545,
                0.9355027501394892,
                0.9200779212130273,
                0.901337188591267,
                0.8787583373313983,
                0.8518304243155971,
                0.8201043311175807,
                0.7832599693721357,
                0.7411857582035662,
                0.6940594921455009,
                0.6424127535786247,
                0.5871567688620623,
                0.529550130337989,
                0.47110068893348295,
                0.41341322003194697,
                0.35801367682812046,
                0.3061902513729219,
                0.2588855605243533,
                0.2166560723489165,
                0.1796938609989366,
                0.14789121938745148,
                0.12092437130308864,
                0.09833648984793174,
                0.07960784136843507,
                0.06420819644688676,
                0.051631752088715156,
                0.041417466165225465,
                0.03315853355676595,
                0.026504507153027764,
                0.021158889852793083,
                0.01687426222080843,
                0.013446340944622095,
                0.010707844082066192,
                0.008522668341121947,
                0.006780635242978322,
                0.005392906009498587,
                0.004288071860931533,
                0.003408875617846095,
                0.0027094965321919832,
                0.0021533224705798755,
                0.0017111349335163853,
                0.0013596384836821324,
                0.0010802742759385255,
                0.0008582659648585999,
            ],
        ),
        (
            0.3,
            [
                0.9889684616572032,
                0.9861478431676747,
                0.9826174875599313,
                0.9782053731469791,
                0.9727015202262417,
                0.9658517375112531,
                0.9573515823529937,
                0.946841428860532,
                0.9339040600838849,
                0.9180668713602906,
                0.8988115365027226,
                0.875594681943097,
                0.847883395876241,
                0.815208703846639,
                0.7772377150883715,
                0.7338602894104556,
                0.685278728265183,
                0.6320805779499665,
                0.575268716827433,
                0.5162246507408481,
                0.45659440832969067,
                0.39811025373020037,
                0.342386393949854,
                0.2907394319085958,
                0.24407596945504212,
                0.20286443166567383,
                0.16717994263449268,
                0.13679356100387224,
                0.11127485565442452,
                0.09008509917955132,
                0.07264972907277209,
                0.05840787689674022,
                0.04684198456545011,
                0.03749243304588928,
                0.02996203498770401,
                0.023914318152918897,
                0.01906843137972292,
                0.015192550295513215,
                0.012096937742994338,
                0.009627312805457753,
                0.007658856222286642,
                0.006090979417731053,
                0.004842868317433221,
                0.003849751316193135,
                0.0030598122887639163,
                0.0024316606311954674,
                0.001932272230972767,
                0.0015353226090526564,
                0.001219843064053953,
                0.0009691406689442422,
                0.0007699324649525777,
            ],
        ),
        (
            0.4,
            [
                0.9888358614890354,
                0.9859795209199105,
                0.9824034193274098,
                0.9779325227980286,
                0.9723528500557536,
                0.9654048719828701,
                0.956777010110186,
                0.9461001069453571,
                0.9329442791317895,
                0.9168202768368335,
                0.8971883230422223,
                0.8734782526859621,
                0.84512528958205,
                0.8116254039913157,
                0.7726120272188522,
                0.7279510134244429,
                0.6778426544258063,
                0.6229092794830325,
                0.5642381393542582,
                0.5033482614726541,
                0.4420633596852235,
                0.38230180221703924,
                0.3258292474577103,
                0.2740407681227112,
                0.2278312324418521,
                0.18757739598580891,
                0.15321338075186153,
                0.12435608391774106,
                0.10043656623531015,
                0.08080904000782584,
                0.06482716921104466,
                0.051889737139026455,
                0.04146303656107882,
                0.0330878948367512,
                0.026377704237354693,
                0.021011864580362888,
                0.016727389025708292,
                0.01331024630126803,
                0.010587254621360865,
                0.008418887854022112,
                0.006693098153168055,
                0.005320124751745057,
                0.004228195454976432,
                0.003360004225252798,
                0.0026698463830450653,
                0.0021213015188578173,
                0.0016853671349850385,
                0.001338960029075761,
                0.00106371582596486,
                0.0008450291026958486,
                0.0006712869760409519,
            ],
        ),
        (
            0.5,
            [
                0.9888154610463425,
                0.9859515487666081,
                0.9823646205160408,
                0.9778780858268599,
                0.9722756278330607,
                0.9652942200040563,
                0.9566170720017971,
                0.9458673223020019,
                0.9326038358158896,
                0.9163212048049029,
                0.8964569799691267,
                0.8724101714477585,
                0.8435758755795059,
                0.8094009407341426,
                0.7694639663559457,
                0.7235784384776155,
                0.6719094222562503,
                0.6150821689173794,
                0.5542482879997893,
                0.49106884463131,
                0.427583576155807,
                0.36596756730349694,
                0.3082242792909168,
                0.2559025842463918,
                0.20992614944796512,
                0.17057771832597265,
                0.13761510833103405,
                0.11045193596683246,
                0.08833485078499717,
                0.07047728549813594,
                0.05614099274382259,
                0.04467510672604065,
                0.03552751612232315,
                0.028241081008101722,
                0.022443035045607813,
                0.01783233388854205,
                0.01416733492073734,
                0.01125482272369167,
                0.008940679685505989,
                0.007102163318627433,
                0.005641613782989433,
                0.004481375790563682,
                0.003559724759409798,
                0.002827610653904048,
                0.0022460613890645845,
                0.0017841151956659964,
                0.0014171756888538133,
                0.001125703973805625,
                0.0008941791071869475,
                0.000710272040946069,
                0.0005641893014533876,
            ],
        ),
        (
            0.6,
            [
                0.9888984176814336,
                0.9860530858220327,
                0.9824878984324378,
                0.9780261620368645,
                0.9724509336501913,
                0.9654976518898584,
                0.9568464880698371,
                0.9461151494758806,
                0.9328533938377397,
                0.9165412603821632,
                0.8965940059690093,
                0.8723778976335166,
                0.8432421414796477,
                0.8085728310211662,
                0.7678739754789266,
                0.72087706549415,
                0.6676726991784933,
                0.6088446775722217,
                0.5455703425579361,
                0.47963722650038165,
                0.4133273409431063,
                0.34914976659908153,
                0.2894615994436621,
                0.2360836582752139,
                0.19004496967403575,
                0.15154396357296404,
                0.12011304499569665,
                0.09488623843648393,
                0.07485439068854792,
                0.059040802601157336,
                0.04658965442680428,
                0.036792141609307445,
                0.029079325673093775,
                0.02300195190899769,
                0.01820796437446304,
                0.014422214884086017,
                0.011429671166159458,
                0.009062071428892161,
                0.007187515638184003,
                0.005702409739422824,
                0.004525242713132812,
                0.003591774121976658,
                0.0028513030072135266,
                0.002263766261681424,
                0.0017974750209423602,
                0.001427343619628965,
                0.0011335003173904073,
                0.0009001950431459946,
                0.0007149390186349395,
                0.0005678259566657051,
                0.000450995811962307,
            ],
        ),
        (
            0.7,
            [
                0.9890745773501166,
                0.9862716171982913,
                0.9827579186205855,
                0.9783581048352468,
                0.9728563190718221,
                0.96598849925572,
                0.9574341418353857,
                0.946808177730776,
                0.9336540798409841,
                0.917440048952127,
                0.8975611269313868,
                0.8733513554860337,
                0.8441115030303531,
                0.8091590410230899,
                0.7679071686474912,
                0.7199773929659713,
                0.6653435577258737,
                0.6044923857884572,
                0.5385662910363741,
                0.4694326717557448,
                0.3996119781155994,
                0.3320135250984213,
                0.2694891574577598,
                0.2143113810944532,
                0.1677623160932337,
                0.13000740796657348,
                0.10029626744197193,
                0.07736295200035546,
                0.059822883404455116,
                0.04642933935025153,
                0.03617326554230916,
                0.02828246130571884,
                0.022180257690688557,
                0.017438645958224402,
                0.01373893922787268,
                0.010842141191819973,
                0.008567523933313972,
                0.006777315139215339,
                0.005365724791671103,
                0.0042510123375908634,
                0.003369687416305994,
                0.002672220801867776,
                0.0021198370691528357,
                0.0016820920958147178,
                0.0013350272667503273,
                0.0010597525011351078,
                0.0008413515743929861,
                0.0006680319625327739,
                0.0005304617154603405,
                0.00042125037272964686,
                0.0003345414571740996,
            ],
        ),
        (
            0.8,
            [
                0.9893329015447038,
                0.9865934742350175,
                0.9831578322957254,
                0.9788532672658268,
                0.973466676363579,
                0.9667365377432242,
                0.9583441398950141,
                0.9479045633926371,
                0.9349583646873079,
                0.918965595055423,
                0.8993047682144851,
                0.8752807054992335,
                0.8461467886263089,
                0.8111487896917093,
                0.7695985041962833,
                0.7209846615324192,
                0.665124026386051,
                0.6023446150079393,
                0.5336733530286238,
                0.4609732314857738,
                0.38694857861897686,
                0.31493156216805673,
                0.24840702905910866,
                0.19034318347063547,
                0.1425406919563245,
                0.10529118376349189,
                0.07753316137627475,
                0.05742034949606253,
                0.04297930131770156,
                0.032546622921987824,
                0.024902819761976534,
                0.019214331159096622,
                0.014922018971705411,
                0.011646688167279349,
                0.009125318892436292,
                0.007171063201340727,
                0.0056483236720337535,
                0.0044569222910396614,
                0.0035217625232043543,
                0.0027858849944145977,
                0.0022056788685091105,
                0.0017475018803787018,
                0.0013852458620579042,
                0.001098552653544301,
                0.0008714873731231471,
                0.0006915396472319322,
                0.000548864054064289,
                0.00043569763500973634,
                0.00034591012756381953,
                0.00027465473842094076,
                0.00021809575522748381,
            ],
        ),
        (
            0.9,
            [
                0.9896618680353658,
                0.9870043307978802,
                0.98366988767527,
                0.9794897493806904,
                0.9742551424167759,
                0.9677090632466477,
                0.9595370631619087,
                0.9493574305510428,
                0.936711532880283,
                0.9210556989724055,
                0.9017569424498594,
                0.8780961230255849,
                0.8492838381245592,
                0.8144963190512909,
                0.7729404602691119,
                0.7239578761501443,
                0.6671757440681604,
                0.6027043032945324,
                0.5313637213073862,
                0.4548942333669815,
                0.3760660214246419,
                0.2985743553369542,
                0.2266135108596302,
                0.16411184511142798,
                0.11379519898179116,
                0.07645352143903421,
                0.05083304844047906,
                0.03429708652399693,
                0.0239018037412389,
                0.017259379513631205,
                0.0128206060511021,
                0.009709550786990435,
                0.0074485341069783365,
                0.005764498338096933,
                0.004489193768149873,
                0.0035120837317229804,
                0.0027570805630458876,
                0.0021700188621298403,
                0.0017113705332184076,
                0.0013517445994333627,
                0.001068972418287089,
                0.0008461468242204916,
                0.0006702617662058144,
                0.0005312444592520458,
                0.00042125239769517583,
                0.0003341539990570357,
                0.00026513953364663763,
                0.00021042632447030476,
                0.00016703330037598024,
                0.0001326072886908979,
                0.00010528835943209589,
            ],
        ),
    ];
}
