//! Fitting the parallel seated-body model (Hou 2014, Eq. 1) to a measured apparent mass.
//!
//! ```text
//!     H(ω) = m0 + Σp mp Bp(ω),   Bp = (1 + 2iζp rp) / (1 − rp² + 2iζp rp),   rp = ω / (2π fp)
//! ```
//!
//! (the modal form of mp (kp + iωcp)/(kp − mp ω² + iωcp), kp = mp (2π fp)², cp = 2ζp √(kp mp)).
//!
//! Residuals: real and imaginary parts of (H(θ, ωn) − Hm(ωn)) / Ĥ0, Ĥ0 = |Hm| at the lowest
//! measured frequency. Coordinates θ = (ln S, then per branch qp, ln fp, ln ζp), S = m0 + Σ mp,
//! m0 = S / (1 + Σ e^{qj}), mp = m0 e^{qp}: every mass, frequency and damping ratio stays positive
//! and the static mass S is a parameter of its own. Analytic Jacobian:
//!
//! ```text
//!     ∂H/∂ln S = H,   ∂H/∂qj = mj Bj − (mj/S) H,
//!     ∂H/∂ln fj = −mj rj · 2rj (1 + iζj rj)/Dj²,   ∂H/∂ln ζj = −mj ζj · 2i rj³/Dj²,   Dj = 1 − rj² + 2iζj rj
//! ```
//!
//! Starts: branch frequencies spread over `start_frequency_range_hz` (default 2–15 Hz) — start 0
//! evenly in log frequency, the others a seeded Latin hypercube in (log f, ζ ∈ [0.1, 0.6]) —, masses
//! split 15 % frame / 85 % equally over the branches, S = Ĥ0. The branches are reported in
//! increasing frequency.

use super::data::BodyData;
use super::lsq::{self, Finisher, LeastSquares};
use super::{IdentifyError, toml_float};
use crate::body::{Branch, ParallelBody};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::fmt::Write as _;

/// Relative standard error above which a parameter is flagged as poorly determined.
pub const MAX_RELATIVE_SE: f64 = 0.25;
/// Correlation magnitude above which a parameter pair is flagged as not separable.
pub const MAX_CORRELATION: f64 = 0.98;

/// Options of [`fit_body`].
#[derive(Debug, Clone, PartialEq)]
pub struct BodyFitOptions {
    /// Number of spring–damper–mass branches N (≥ 1); the paper's 3-DOF model has 2.
    pub branches: usize,
    /// Number of starts (≥ 1).
    pub starts: usize,
    /// Range the starting branch frequencies are spread over, Hz.
    pub start_frequency_range_hz: (f64, f64),
    /// Seed of the Latin hypercube of starts.
    pub seed: u64,
    /// Iteration budget of each local solve (Gauss–Newton; the LM safeguard gets twice as many).
    pub max_iterations: u64,
}

impl Default for BodyFitOptions {
    fn default() -> Self {
        Self {
            branches: 2,
            starts: 16,
            start_frequency_range_hz: (2.0, 15.0),
            seed: 2014,
            max_iterations: 200,
        }
    }
}

/// A fitted value with its standard error (NaN when the covariance is not available).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterEstimate {
    pub value: f64,
    pub standard_error: f64,
}

impl ParameterEstimate {
    /// |SE / value|.
    pub fn relative_standard_error(&self) -> f64 {
        (self.standard_error / self.value).abs()
    }
}

/// One fitted branch, raw and modal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FittedBranch {
    pub mass_kg: ParameterEstimate,
    pub stiffness_n_per_m: ParameterEstimate,
    pub damping_n_s_per_m: ParameterEstimate,
    pub frequency_hz: ParameterEstimate,
    pub damping_ratio: ParameterEstimate,
}

/// Magnitude and phase of an apparent mass at given frequencies.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyCurve {
    pub frequency_hz: Vec<f64>,
    pub magnitude_kg: Vec<f64>,
    pub phase_deg: Vec<f64>,
}

/// The result of [`fit_body`].
#[derive(Debug, Clone, PartialEq)]
pub struct BodyFit {
    /// Source of the data (file path).
    pub source: String,
    /// Number of frequency points fitted.
    pub points: usize,
    /// Frequency range of the data, Hz.
    pub frequency_range_hz: (f64, f64),
    /// Static mass H(0) = m0 + Σ mp.
    pub static_mass_kg: ParameterEstimate,
    /// Frame mass m0.
    pub frame_mass_kg: ParameterEstimate,
    /// Branches in increasing frequency.
    pub branches: Vec<FittedBranch>,
    /// Ĥ0 = |Hm| at the lowest frequency, the residual normaliser.
    pub normaliser_kg: f64,
    /// RMS of the normalised residual (H − Hm)/Ĥ0 over real and imaginary parts.
    pub rms_residual: f64,
    /// Names of the rows/columns of [`BodyFit::correlation`]: frame_mass_kg, branch1.mass_kg,
    /// branch1.frequency_hz, branch1.damping_ratio, branch2.…
    pub correlation_names: Vec<String>,
    /// Correlation matrix of those parameters; `None` when the Jacobian is rank-deficient.
    pub correlation: Option<Vec<Vec<f64>>>,
    /// Poorly determined parameters and other cautions (empty when all is well).
    pub warnings: Vec<String>,
    /// Starts run, starts that ended within 1e-6 (relative) of the best cost, starts that failed.
    pub starts: usize,
    pub starts_at_best: usize,
    pub starts_failed: usize,
    /// Starts finished by Gauss–Newton and by the Levenberg–Marquardt safeguard.
    pub finished_by_gauss_newton: usize,
    pub finished_by_levenberg_marquardt: usize,
}

/// Fit frame mass + `options.branches` branches to the measured apparent mass.
pub fn fit_body(data: &BodyData, options: &BodyFitOptions) -> Result<BodyFit, IdentifyError> {
    check_options(options)?;
    let n_branches = options.branches;
    let n_params = 1 + 3 * n_branches;
    if data.len() < n_params {
        return Err(IdentifyError::TooFewPoints {
            file: data.source().to_string(),
            line: *data.lines().last().expect("data is never empty"),
            what: format!("the apparent mass ({n_branches}-branch fit)"),
            points: data.len(),
            parameters: n_params,
        });
    }
    let measured = data.apparent_mass_kg();
    let normaliser_kg = measured[0].norm();
    if normaliser_kg.is_nan() || normaliser_kg <= 0.0 {
        return Err(IdentifyError::FitFailed {
            what: data.source().to_string(),
            reason: "the magnitude at the lowest frequency is 0, so the static mass cannot be estimated".into(),
        });
    }
    let problem = BodyProblem {
        omega: data.frequency_hz().iter().map(|f| 2.0 * PI * f).collect(),
        measured,
        normaliser_kg,
        n_branches,
    };

    let starts = start_points(normaliser_kg, options);
    let solutions: Vec<Option<lsq::LocalSolution>> = starts
        .par_iter()
        .map(|s| lsq::solve(&problem, s, options.max_iterations).filter(|sol| sol.theta.iter().all(|v| v.is_finite())))
        .collect();
    let best = solutions
        .iter()
        .flatten()
        .min_by(|a, b| a.ssr.total_cmp(&b.ssr))
        .ok_or_else(|| IdentifyError::FitFailed {
            what: data.source().to_string(),
            reason: format!("none of the {} starts reached a finite residual", starts.len()),
        })?;
    let starts_at_best = solutions
        .iter()
        .flatten()
        .filter(|s| s.ssr <= best.ssr * (1.0 + 1e-6) + 1e-300)
        .count();
    let count = |f: Finisher| solutions.iter().flatten().filter(|s| s.finisher == f).count();

    let theta = &best.theta;
    let m_resid = 2 * data.len();
    let covariance = lsq::covariance(&problem.jacobian(theta), best.ssr);
    let p = Unpacked::new(theta, n_branches);
    // Report branches in increasing frequency.
    let mut order: Vec<usize> = (0..n_branches).collect();
    order.sort_by(|&a, &b| p.f[a].total_cmp(&p.f[b]));

    let estimate = |q: &Quantity| ParameterEstimate {
        value: q.value,
        standard_error: covariance
            .as_ref()
            .map_or(f64::NAN, |c| (q.gradient.dot(&(c * &q.gradient))).max(0.0).sqrt()),
    };
    let static_q = p.static_mass();
    let frame_q = p.frame_mass();
    let mut primary = vec![frame_q.clone()];
    let mut primary_names = vec!["frame_mass_kg".to_string()];
    let mut branches = Vec::with_capacity(n_branches);
    for (rank, &b) in order.iter().enumerate() {
        let (m, f, z) = (p.branch_mass(b), p.frequency(b), p.damping_ratio(b));
        branches.push(FittedBranch {
            mass_kg: estimate(&m),
            stiffness_n_per_m: estimate(&p.stiffness(b)),
            damping_n_s_per_m: estimate(&p.damping(b)),
            frequency_hz: estimate(&f),
            damping_ratio: estimate(&z),
        });
        for (name, q) in [("mass_kg", m), ("frequency_hz", f), ("damping_ratio", z)] {
            primary_names.push(format!("branch{}.{name}", rank + 1));
            primary.push(q);
        }
    }
    let correlation = covariance.as_ref().map(|c| {
        let cov = DMatrix::from_fn(primary.len(), primary.len(), |i, j| {
            primary[i].gradient.dot(&(c * &primary[j].gradient))
        });
        (0..primary.len())
            .map(|i| {
                (0..primary.len())
                    .map(|j| cov[(i, j)] / (cov[(i, i)] * cov[(j, j)]).sqrt())
                    .collect()
            })
            .collect::<Vec<Vec<f64>>>()
    });

    let mut fit = BodyFit {
        source: data.source().to_string(),
        points: data.len(),
        frequency_range_hz: (data.frequency_hz()[0], *data.frequency_hz().last().expect("non-empty")),
        static_mass_kg: estimate(&static_q),
        frame_mass_kg: estimate(&frame_q),
        branches,
        normaliser_kg,
        rms_residual: (best.ssr / m_resid as f64).sqrt(),
        correlation_names: primary_names,
        correlation,
        warnings: Vec::new(),
        starts: starts.len(),
        starts_at_best,
        starts_failed: solutions.iter().filter(|s| s.is_none()).count(),
        finished_by_gauss_newton: count(Finisher::GaussNewton),
        finished_by_levenberg_marquardt: count(Finisher::LevenbergMarquardt),
    };
    fit.warnings = warnings(&fit, &primary);
    if let Some(hint) = phase_sign_hint(data.phase_deg()) {
        fit.warnings.push(hint);
    }
    fit.body().map_err(|e| IdentifyError::FitFailed {
        what: fit.source.clone(),
        reason: format!("the optimum is not a valid body: {e}"),
    })?;
    Ok(fit)
}

fn check_options(o: &BodyFitOptions) -> Result<(), IdentifyError> {
    let bad = |name, rule, value| Err(IdentifyError::InvalidOption { name, rule, value });
    if o.branches == 0 {
        return bad("branches", "must be >= 1", 0.0);
    }
    if o.starts == 0 {
        return bad("starts", "must be >= 1", 0.0);
    }
    if o.max_iterations == 0 {
        return bad("max_iterations", "must be >= 1", 0.0);
    }
    let (lo, hi) = o.start_frequency_range_hz;
    if !(lo.is_finite() && lo > 0.0) {
        return bad("start_frequency_range_hz.0", "must be a finite number > 0", lo);
    }
    if !(hi.is_finite() && hi >= lo) {
        return bad("start_frequency_range_hz.1", "must be finite and >= the lower end", hi);
    }
    Ok(())
}

/// Initial θ of every start.
fn start_points(normaliser_kg: f64, o: &BodyFitOptions) -> Vec<DVector<f64>> {
    let n = o.branches;
    let (lo, hi) = o.start_frequency_range_hz;
    let (ln_lo, ln_span) = (lo.ln(), (hi / lo).ln());
    // 15 % of the static mass on the frame, the rest shared equally: qp = ln(mp/m0).
    let q0 = (0.85 / (0.15 * n as f64)).ln();
    let make = |freqs: &mut Vec<f64>, zetas: &[f64]| {
        freqs.sort_by(f64::total_cmp);
        let mut t = vec![normaliser_kg.ln()];
        for (f, z) in freqs.iter().zip(zetas) {
            t.extend([q0, f.ln(), z.ln()]);
        }
        DVector::from_vec(t)
    };
    let mut starts = Vec::with_capacity(o.starts);
    let mut spread: Vec<f64> = (0..n)
        .map(|p| (ln_lo + ln_span * (p as f64 + 0.5) / n as f64).exp())
        .collect();
    starts.push(make(&mut spread, &vec![0.3; n]));
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    for u in lsq::latin_hypercube(o.starts - 1, 2 * n, &mut rng) {
        let mut freqs: Vec<f64> = u[..n].iter().map(|v| (ln_lo + ln_span * v).exp()).collect();
        let zetas: Vec<f64> = u[n..].iter().map(|v| 0.1 + 0.5 * v).collect();
        starts.push(make(&mut freqs, &zetas));
    }
    starts
}

/// Residuals of the body fit.
struct BodyProblem {
    omega: Vec<f64>,
    measured: Vec<Complex64>,
    normaliser_kg: f64,
    n_branches: usize,
}

/// θ unpacked into physical values.
struct Unpacked {
    s: f64,
    m0: f64,
    m: Vec<f64>,
    f: Vec<f64>,
    zeta: Vec<f64>,
    n: usize,
}

/// A derived quantity with its gradient with respect to θ.
#[derive(Debug, Clone)]
struct Quantity {
    value: f64,
    gradient: DVector<f64>,
}

impl Unpacked {
    fn new(theta: &DVector<f64>, n: usize) -> Self {
        let s = theta[0].exp();
        let e: Vec<f64> = (0..n).map(|p| theta[1 + 3 * p].exp()).collect();
        let m0 = s / (1.0 + e.iter().sum::<f64>());
        Self {
            s,
            m0,
            m: e.iter().map(|e| m0 * e).collect(),
            f: (0..n).map(|p| theta[2 + 3 * p].exp()).collect(),
            zeta: (0..n).map(|p| theta[3 + 3 * p].exp()).collect(),
            n,
        }
    }

    fn dim(&self) -> usize {
        1 + 3 * self.n
    }

    /// Gradient of ln m0 (branch = None) or ln mp with respect to θ.
    fn ln_mass_gradient(&self, branch: Option<usize>) -> DVector<f64> {
        let mut g = DVector::zeros(self.dim());
        g[0] = 1.0;
        for j in 0..self.n {
            g[1 + 3 * j] = -self.m[j] / self.s;
        }
        if let Some(p) = branch {
            g[1 + 3 * p] += 1.0;
        }
        g
    }

    fn quantity(value: f64, ln_gradient: DVector<f64>) -> Quantity {
        Quantity {
            value,
            gradient: ln_gradient * value,
        }
    }

    fn static_mass(&self) -> Quantity {
        let mut g = DVector::zeros(self.dim());
        g[0] = 1.0;
        Self::quantity(self.s, g)
    }
    fn frame_mass(&self) -> Quantity {
        Self::quantity(self.m0, self.ln_mass_gradient(None))
    }
    fn branch_mass(&self, p: usize) -> Quantity {
        Self::quantity(self.m[p], self.ln_mass_gradient(Some(p)))
    }
    fn frequency(&self, p: usize) -> Quantity {
        let mut g = DVector::zeros(self.dim());
        g[2 + 3 * p] = 1.0;
        Self::quantity(self.f[p], g)
    }
    fn damping_ratio(&self, p: usize) -> Quantity {
        let mut g = DVector::zeros(self.dim());
        g[3 + 3 * p] = 1.0;
        Self::quantity(self.zeta[p], g)
    }
    /// k = m (2π f)².
    fn stiffness(&self, p: usize) -> Quantity {
        let mut g = self.ln_mass_gradient(Some(p));
        g[2 + 3 * p] += 2.0;
        Self::quantity(self.m[p] * (2.0 * PI * self.f[p]).powi(2), g)
    }
    /// c = 2 ζ √(k m) = 2 ζ m (2π f).
    fn damping(&self, p: usize) -> Quantity {
        let mut g = self.ln_mass_gradient(Some(p));
        g[2 + 3 * p] += 1.0;
        g[3 + 3 * p] += 1.0;
        Self::quantity(2.0 * self.zeta[p] * self.m[p] * 2.0 * PI * self.f[p], g)
    }
}

/// Bp = (1 + 2iζr)/(1 − r² + 2iζr) and its denominator.
#[inline]
fn branch_factor(r: f64, zeta: f64) -> (Complex64, Complex64) {
    let den = Complex64::new(1.0 - r * r, 2.0 * zeta * r);
    (Complex64::new(1.0, 2.0 * zeta * r) / den, den)
}

impl LeastSquares for BodyProblem {
    fn residuals(&self, theta: &DVector<f64>) -> DVector<f64> {
        let p = Unpacked::new(theta, self.n_branches);
        let mut r = DVector::zeros(2 * self.omega.len());
        for (i, (&w, hm)) in self.omega.iter().zip(&self.measured).enumerate() {
            let mut h = Complex64::new(p.m0, 0.0);
            for b in 0..p.n {
                h += p.m[b] * branch_factor(w / (2.0 * PI * p.f[b]), p.zeta[b]).0;
            }
            let d = (h - hm) / self.normaliser_kg;
            r[2 * i] = d.re;
            r[2 * i + 1] = d.im;
        }
        r
    }

    fn jacobian(&self, theta: &DVector<f64>) -> DMatrix<f64> {
        let p = Unpacked::new(theta, self.n_branches);
        let mut j = DMatrix::zeros(2 * self.omega.len(), p.dim());
        let mut cols = vec![Complex64::new(0.0, 0.0); p.dim()];
        for (i, &w) in self.omega.iter().enumerate() {
            let mut h = Complex64::new(p.m0, 0.0);
            let mut terms = Vec::with_capacity(p.n);
            for b in 0..p.n {
                let r = w / (2.0 * PI * p.f[b]);
                let (bf, den) = branch_factor(r, p.zeta[b]);
                h += p.m[b] * bf;
                terms.push((r, bf, den));
            }
            cols[0] = h;
            for (b, &(r, bf, den)) in terms.iter().enumerate() {
                let (m, z) = (p.m[b], p.zeta[b]);
                let den2 = den * den;
                cols[1 + 3 * b] = m * bf - h * (m / p.s);
                cols[2 + 3 * b] = -m * r * 2.0 * r * Complex64::new(1.0, z * r) / den2;
                cols[3 + 3 * b] = -m * z * Complex64::new(0.0, 2.0 * r * r * r) / den2;
            }
            for (k, c) in cols.iter().enumerate() {
                j[(2 * i, k)] = c.re / self.normaliser_kg;
                j[(2 * i + 1, k)] = c.im / self.normaliser_kg;
            }
        }
        j
    }
}

/// A hint when the measured phases look sign-flipped. seatopt's convention: H = F/a with
/// e^{iωt} time dependence, so a damped body's apparent mass lags its acceleration and its phase
/// is ≤ 0 (about −10° to −60° around and above the first resonance). Data mostly above +5° were
/// probably written with the opposite sign (e^{−iωt}, or a/F instead of F/a).
pub fn phase_sign_hint(phase_deg: &[f64]) -> Option<String> {
    let meaningful: Vec<f64> = phase_deg.iter().copied().filter(|p| p.abs() > 5.0).collect();
    let positive = meaningful.iter().filter(|p| **p > 0.0).count();
    (meaningful.len() >= 3 && 2 * positive > meaningful.len()).then(|| {
        format!(
            "{positive} of {} phases beyond ±5° are positive: seatopt's phase_deg is the phase of H = F/a (e^{{iωt}}), \
             which lags (≤ 0) for a damped body; if the data use the opposite sign, negate phase_deg",
            meaningful.len()
        )
    })
}

fn warnings(fit: &BodyFit, primary: &[Quantity]) -> Vec<String> {
    let mut w = Vec::new();
    match &fit.correlation {
        None => w.push(
            "the Jacobian is rank-deficient at the optimum: standard errors and correlations are not available, \
             some parameters are not determined by the data (try fewer branches)"
                .to_string(),
        ),
        Some(corr) => {
            let mut named = vec![("static_mass_kg".to_string(), fit.static_mass_kg)];
            named.push(("frame_mass_kg".to_string(), fit.frame_mass_kg));
            for (i, b) in fit.branches.iter().enumerate() {
                for (name, e) in [
                    ("mass_kg", b.mass_kg),
                    ("frequency_hz", b.frequency_hz),
                    ("damping_ratio", b.damping_ratio),
                ] {
                    named.push((format!("branch{}.{name}", i + 1), e));
                }
            }
            for (name, e) in named {
                let rel = e.relative_standard_error();
                if rel > MAX_RELATIVE_SE {
                    w.push(format!(
                        "{name} is poorly determined: relative standard error {:.0} % (> {:.0} %)",
                        100.0 * rel,
                        100.0 * MAX_RELATIVE_SE
                    ));
                }
            }
            let names = &fit.correlation_names;
            for i in 0..primary.len() {
                for j in 0..i {
                    if corr[i][j].abs() > MAX_CORRELATION {
                        w.push(format!(
                            "{} and {} are not separable: correlation {:+.3} (|r| > {MAX_CORRELATION})",
                            names[j], names[i], corr[i][j]
                        ));
                    }
                }
            }
        }
    }
    let s = fit.static_mass_kg.value;
    if fit.frame_mass_kg.value < 1e-3 * s {
        w.push(format!(
            "frame_mass_kg {:.3e} is at its lower bound 0: the data want no frame mass",
            fit.frame_mass_kg.value
        ));
    }
    let (f_lo, f_hi) = fit.frequency_range_hz;
    for (i, b) in fit.branches.iter().enumerate() {
        let f = b.frequency_hz.value;
        if f < f_lo || f > f_hi {
            w.push(format!(
                "branch{} frequency {f:.3} Hz is outside the measured range {f_lo}–{f_hi} Hz",
                i + 1
            ));
        }
        if b.mass_kg.value < 1e-3 * s {
            w.push(format!(
                "branch{} mass {:.3e} kg is at its lower bound 0",
                i + 1,
                b.mass_kg.value
            ));
        }
    }
    for pair in fit.branches.windows(2) {
        if pair[1].frequency_hz.value < 1.05 * pair[0].frequency_hz.value {
            w.push(format!(
                "two branches have nearly the same frequency ({:.3} and {:.3} Hz): the data may hold fewer branches",
                pair[0].frequency_hz.value, pair[1].frequency_hz.value
            ));
        }
    }
    if fit.starts > 1 && fit.starts_at_best == 1 {
        w.push(format!(
            "only 1 of {} starts reached the best optimum: the result may not be the global one (use more starts)",
            fit.starts
        ));
    }
    w
}

impl BodyFit {
    /// The fitted body as a model.
    pub fn body(&self) -> Result<ParallelBody, crate::body::BodyError> {
        let branches = self
            .branches
            .iter()
            .map(|b| Branch::raw(b.mass_kg.value, b.stiffness_n_per_m.value, b.damping_n_s_per_m.value))
            .collect::<Result<Vec<_>, _>>()?;
        ParallelBody::new(self.frame_mass_kg.value, branches)
    }

    /// |H| (kg) and phase of H (degrees, in (−180, 180]) of the fitted model (Eq. 1, raw form) at
    /// `frequency_hz`.
    pub fn fitted_curve(&self, frequency_hz: &[f64]) -> BodyCurve {
        let h: Vec<Complex64> = frequency_hz
            .iter()
            .map(|f| {
                let w = 2.0 * PI * f;
                self.branches
                    .iter()
                    .fold(Complex64::new(self.frame_mass_kg.value, 0.0), |h, b| {
                        let (m, k, c) = (b.mass_kg.value, b.stiffness_n_per_m.value, b.damping_n_s_per_m.value);
                        h + m * Complex64::new(k, w * c) / Complex64::new(k - m * w * w, w * c)
                    })
            })
            .collect();
        BodyCurve {
            frequency_hz: frequency_hz.to_vec(),
            magnitude_kg: h.iter().map(|h| h.norm()).collect(),
            phase_deg: h.iter().map(|h| h.arg().to_degrees()).collect(),
        }
    }

    /// An `[occupant]` block in raw form for a study file. `body_mass_kg` and `seat_load_fraction`
    /// are left as comments: the fit gives only their product, the static mass.
    pub fn to_toml(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# Fitted by seatopt::identify from {} ({} points, {:.2}–{:.2} Hz, RMS normalised residual {:.4}).",
            self.source, self.points, self.frequency_range_hz.0, self.frequency_range_hz.1, self.rms_residual
        );
        let _ = writeln!(
            s,
            "# Static mass H(0) = {} ± {:.3} kg: choose body_mass_kg and seat_load_fraction with this product.",
            toml_float(self.static_mass_kg.value, 6),
            self.static_mass_kg.standard_error
        );
        let _ = writeln!(s, "[occupant]");
        let _ = writeln!(s, "# body_mass_kg = …");
        let _ = writeln!(s, "# seat_load_fraction = …");
        let _ = writeln!(s, "frame_mass_kg = {}", toml_float(self.frame_mass_kg.value, 7));
        for (i, b) in self.branches.iter().enumerate() {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "[[occupant.branch]]                # branch {}: frequency_hz = {}, damping_ratio = {} (modal form)",
                i + 1,
                toml_float(b.frequency_hz.value, 5),
                toml_float(b.damping_ratio.value, 4)
            );
            let _ = writeln!(s, "mass_kg = {}", toml_float(b.mass_kg.value, 7));
            let _ = writeln!(s, "stiffness_n_per_m = {}", toml_float(b.stiffness_n_per_m.value, 7));
            let _ = writeln!(s, "damping_n_s_per_m = {}", toml_float(b.damping_n_s_per_m.value, 7));
        }
        s
    }

    /// A plain-text report: parameters ± SE, correlation matrix, residual, warnings.
    pub fn report(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Body fit of {}: {} points, {:.2}–{:.2} Hz, frame mass + {} branch(es)",
            self.source,
            self.points,
            self.frequency_range_hz.0,
            self.frequency_range_hz.1,
            self.branches.len()
        );
        let _ = writeln!(
            s,
            "Starts: {} run, {} reached the best cost, {} failed; finished by Gauss-Newton {}, by Levenberg-Marquardt {}",
            self.starts,
            self.starts_at_best,
            self.starts_failed,
            self.finished_by_gauss_newton,
            self.finished_by_levenberg_marquardt
        );
        let _ = writeln!(
            s,
            "RMS normalised residual (H - Hm)/H0: {:.5} (H0 estimate {:.3} kg)",
            self.rms_residual, self.normaliser_kg
        );
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<28} {:>14} {:>12} {:>8}",
            "parameter", "value", "std. error", "rel."
        );
        let row = |s: &mut String, name: &str, e: &ParameterEstimate| {
            let _ = writeln!(
                s,
                "{:<28} {:>14.6} {:>12.4} {:>7.2}%",
                name,
                e.value,
                e.standard_error,
                100.0 * e.relative_standard_error()
            );
        };
        row(&mut s, "static_mass_kg", &self.static_mass_kg);
        row(&mut s, "frame_mass_kg", &self.frame_mass_kg);
        for (i, b) in self.branches.iter().enumerate() {
            for (name, e) in [
                ("mass_kg", &b.mass_kg),
                ("frequency_hz", &b.frequency_hz),
                ("damping_ratio", &b.damping_ratio),
                ("stiffness_n_per_m", &b.stiffness_n_per_m),
                ("damping_n_s_per_m", &b.damping_n_s_per_m),
            ] {
                row(&mut s, &format!("branch{}.{name}", i + 1), e);
            }
        }
        let _ = writeln!(s);
        match &self.correlation {
            None => {
                let _ = writeln!(s, "Correlation matrix: not available (rank-deficient Jacobian)");
            }
            Some(c) => {
                let _ = writeln!(s, "Correlation matrix:");
                for (i, name) in self.correlation_names.iter().enumerate() {
                    let _ = write!(s, "  {name:<24}");
                    for v in &c[i][..=i] {
                        let _ = write!(s, " {v:>+6.3}");
                    }
                    let _ = writeln!(s);
                }
            }
        }
        let _ = writeln!(s);
        if self.warnings.is_empty() {
            let _ = writeln!(s, "Warnings: none");
        } else {
            let _ = writeln!(s, "Warnings:");
            for w in &self.warnings {
                let _ = writeln!(s, "  - {w}");
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::BodyModel;
    use crate::identify::DATA_DIR;
    use approx::assert_relative_eq;
    use rand::Rng;

    /// Standard normal draw (Box–Muller), to keep rand_distr out of the dependencies.
    pub(crate) fn normal(rng: &mut impl Rng) -> f64 {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random();
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }

    /// model.md §4: m0 8.0 kg; branch 1 42.0 kg, 5.0 Hz, ζ 0.40; branch 2 12.25 kg, 10.5 Hz, ζ 0.35.
    fn representative_body() -> ParallelBody {
        ParallelBody::new(
            8.0,
            vec![
                Branch::modal(42.0, 5.0, 0.40).unwrap(),
                Branch::modal(12.25, 10.5, 0.35).unwrap(),
            ],
        )
        .unwrap()
    }

    fn sample(body: &impl BodyModel, freqs: &[f64], noise: f64, seed: u64) -> BodyData {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let h: Vec<Complex64> = freqs
            .iter()
            .map(|f| {
                let h = body.apparent_mass_kg(2.0 * PI * f);
                Complex64::from_polar(
                    h.norm() * (1.0 + noise * normal(&mut rng)),
                    h.arg() + noise * normal(&mut rng),
                )
            })
            .collect();
        BodyData::from_apparent_mass(freqs.to_vec(), &h).unwrap()
    }

    fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let data = sample(&representative_body(), &linspace(0.5, 20.0, 15), 0.02, 1);
        let problem = BodyProblem {
            omega: data.frequency_hz().iter().map(|f| 2.0 * PI * f).collect(),
            measured: data.apparent_mass_kg(),
            normaliser_kg: 60.0,
            n_branches: 2,
        };
        let theta = DVector::from_vec(vec![4.1, 1.2, 1.6, -0.9, 0.3, 2.3, -1.1]);
        let j = problem.jacobian(&theta);
        for k in 0..theta.len() {
            let h = 1e-6;
            let mut tp = theta.clone();
            tp[k] += h;
            let mut tm = theta.clone();
            tm[k] -= h;
            let fd = (problem.residuals(&tp) - problem.residuals(&tm)) / (2.0 * h);
            for i in 0..fd.len() {
                assert!(
                    (fd[i] - j[(i, k)]).abs() < 1e-7,
                    "d r{i}/d theta{k}: {} vs {}",
                    fd[i],
                    j[(i, k)]
                );
            }
        }
    }

    /// Recovery of the model.md §4 body from 60 points 0.5–20 Hz with 2 % multiplicative noise on
    /// |H| and 0.02 rad on the phase. Tolerances of the task: frequencies 3 %, static mass 1 %,
    /// damping ratios 15 %. Five noise seeds, so one lucky draw cannot pass the test. (Over a sweep
    /// of 40 other seeds the worst errors were: static mass 1.04 % — its standard error is about
    /// 0.4 %, so 1 % is a 2.5σ bound —, f1 1.5 %, f2 2.4 %, ζ1 7.0 %, ζ2 7.4 %.)
    #[test]
    fn recovers_two_branch_body_from_noisy_data() {
        let truth = representative_body();
        let freqs = linspace(0.5, 20.0, 60);
        for seed in 1..=5 {
            let data = sample(&truth, &freqs, 0.02, seed);
            let fit = fit_body(&data, &BodyFitOptions::default()).unwrap();
            let b = &fit.branches;
            assert_relative_eq!(fit.static_mass_kg.value, 62.25, max_relative = 0.01);
            assert_relative_eq!(b[0].frequency_hz.value, 5.0, max_relative = 0.03);
            assert_relative_eq!(b[1].frequency_hz.value, 10.5, max_relative = 0.03);
            assert_relative_eq!(b[0].damping_ratio.value, 0.40, max_relative = 0.15);
            assert_relative_eq!(b[1].damping_ratio.value, 0.35, max_relative = 0.15);
            // The residual is at the noise level (2 % of |H| ≤ |H0|), not above it.
            assert!(fit.rms_residual < 0.02, "seed {seed}: rms {}", fit.rms_residual);
            // Standard errors are finite and the truth is within 4 SE of the estimate.
            let f1 = b[0].frequency_hz;
            assert!(f1.standard_error.is_finite() && f1.standard_error > 0.0);
            assert!((f1.value - 5.0).abs() < 4.0 * f1.standard_error, "seed {seed}: {f1:?}");
            assert!(fit.starts_at_best >= 2, "seed {seed}: {}", fit.report());
        }
    }

    /// Fairley & Griffin (1989) mean normalised apparent mass: one branch, fn = 5.0 Hz, ζ = 0.475
    /// (model.md §1). The split is ours (not published in model.md): frame mass 12 % and branch
    /// mass 88 % of the static mass, curve normalised by its 0.5 Hz magnitude. Noise-free samples
    /// 0.5–20 Hz: the one-branch fit returns fn and ζ within 1 %.
    #[test]
    fn fairley_griffin_mean_curve_one_branch() {
        let body = ParallelBody::new(0.12, vec![Branch::modal(0.88, 5.0, 0.475).unwrap()]).unwrap();
        let freqs = linspace(0.5, 20.0, 80);
        let h0 = body.apparent_mass_kg(2.0 * PI * 0.5).norm();
        let h: Vec<Complex64> = freqs.iter().map(|f| body.apparent_mass_kg(2.0 * PI * f) / h0).collect();
        let data = BodyData::from_apparent_mass(freqs, &h).unwrap();
        let options = BodyFitOptions {
            branches: 1,
            ..BodyFitOptions::default()
        };
        let fit = fit_body(&data, &options).unwrap();
        let b = fit.branches[0];
        assert_relative_eq!(b.frequency_hz.value, 5.0, max_relative = 0.01);
        assert_relative_eq!(b.damping_ratio.value, 0.475, max_relative = 0.01);
        assert_relative_eq!(fit.static_mass_kg.value, 1.0 / h0, max_relative = 1e-6);
        assert!(fit.rms_residual < 1e-8, "{}", fit.rms_residual);
    }

    #[test]
    fn too_few_points_names_file_and_last_line() {
        let data = sample(&representative_body(), &[1.0, 2.0, 4.0, 6.0, 9.0, 12.0], 0.0, 1);
        let e = fit_body(&data, &BodyFitOptions::default()).unwrap_err().to_string();
        assert!(
            e.starts_with(
                "<in-memory body data>:7: the apparent mass (2-branch fit) has 6 frequency points, fewer than the 7"
            ),
            "{e}"
        );
        assert_eq!(phase_sign_hint(&[0.0, -3.0, -8.0, -20.0, -40.0]), None);
        let hint = phase_sign_hint(&[0.0, 3.0, 8.0, 20.0, 40.0]).expect("sign-flipped phases are noticed");
        assert!(hint.contains("negate phase_deg"), "{hint}");
        let text = "frequency_hz,magnitude_kg,phase_deg\n1,60,0\n2,61,-3\n3,64,-8\n";
        let data = BodyData::from_csv_str("few.csv", text).unwrap();
        let e = fit_body(&data, &BodyFitOptions::default()).unwrap_err().to_string();
        assert!(e.starts_with("few.csv:4: "), "{e}");
        let e = fit_body(
            &data,
            &BodyFitOptions {
                branches: 0,
                ..BodyFitOptions::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("branches must be >= 1"), "{e}");
    }

    #[test]
    fn results_do_not_depend_on_thread_count() {
        let data = sample(&representative_body(), &linspace(0.5, 20.0, 40), 0.02, 9);
        let options = BodyFitOptions {
            starts: 6,
            ..BodyFitOptions::default()
        };
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| fit_body(&data, &options).unwrap());
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| fit_body(&data, &options).unwrap());
        assert_eq!(one, two);
    }

    #[test]
    fn curve_toml_and_report_agree_with_the_fit() {
        let truth = representative_body();
        let freqs = linspace(0.5, 20.0, 60);
        let data = sample(&truth, &freqs, 0.02, 3);
        let fit = fit_body(&data, &BodyFitOptions::default()).unwrap();
        let curve = fit.fitted_curve(&[0.0, 5.0]);
        let model = fit.body().unwrap().apparent_mass_kg(2.0 * PI * 5.0);
        assert_relative_eq!(curve.magnitude_kg[1], model.norm(), max_relative = 1e-12);
        assert_relative_eq!(curve.phase_deg[1], model.arg().to_degrees(), max_relative = 1e-12);
        assert_relative_eq!(curve.magnitude_kg[0], fit.static_mass_kg.value, max_relative = 1e-9);
        let true5 = truth.apparent_mass_kg(2.0 * PI * 5.0);
        assert_relative_eq!(curve.magnitude_kg[1], true5.norm(), max_relative = 0.03);
        let toml = fit.to_toml();
        assert!(toml.contains("[occupant]\n"), "{toml}");
        // It is TOML, and reads back as the fitted body to the 7 digits written.
        let table: toml::Table = toml.parse().unwrap();
        let occupant = table["occupant"].as_table().unwrap();
        let frame = occupant["frame_mass_kg"].as_float().unwrap();
        assert_relative_eq!(frame, fit.frame_mass_kg.value, max_relative = 1e-6);
        let rows = occupant["branch"].as_array().unwrap();
        assert_eq!(rows.len(), 2);
        let back = ParallelBody::new(
            frame,
            rows.iter()
                .map(|r| {
                    let f = |k: &str| r[k].as_float().unwrap();
                    Branch::raw(f("mass_kg"), f("stiffness_n_per_m"), f("damping_n_s_per_m")).unwrap()
                })
                .collect(),
        )
        .unwrap();
        let fitted = fit.body().unwrap();
        for f in [1.0, 5.0, 12.0] {
            let (a, b) = (
                back.apparent_mass_kg(2.0 * PI * f),
                fitted.apparent_mass_kg(2.0 * PI * f),
            );
            assert_relative_eq!(a.norm(), b.norm(), max_relative = 1e-5);
        }
        assert_eq!(toml.matches("[[occupant.branch]]").count(), 2, "{toml}");
        assert!(toml.contains("frame_mass_kg = "), "{toml}");
        for key in ["mass_kg = ", "stiffness_n_per_m = ", "damping_n_s_per_m = "] {
            assert_eq!(toml.matches(&format!("\n{key}")).count(), 2, "{key}: {toml}");
        }
        let report = fit.report();
        for needle in [
            "branch2.damping_ratio",
            "Correlation matrix:",
            "RMS normalised residual",
        ] {
            assert!(report.contains(needle), "{needle}: {report}");
        }
        // The correlation matrix is symmetric with a unit diagonal.
        let c = fit.correlation.as_ref().unwrap();
        for (i, row) in c.iter().enumerate() {
            assert_relative_eq!(row[i], 1.0, max_relative = 1e-12);
            for (j, v) in row.iter().enumerate() {
                assert_relative_eq!(*v, c[j][i], epsilon = 1e-12);
            }
        }
    }

    /// Three branches fitted to two-branch data: the extra branch is not determined and the fit
    /// says so.
    #[test]
    fn over_parameterised_fit_is_flagged() {
        let data = sample(&representative_body(), &linspace(0.5, 20.0, 60), 0.02, 4);
        let options = BodyFitOptions {
            branches: 3,
            starts: 8,
            ..BodyFitOptions::default()
        };
        let fit = fit_body(&data, &options).unwrap();
        assert!(!fit.warnings.is_empty(), "{}", fit.report());
    }

    /// The shipped synthetic file (studies/data/body_apparent_mass.csv, from make_synthetic.py with the
    /// model.md §4 body) parses and fits back to its true constants.
    #[test]
    fn shipped_body_csv_parses_and_fits() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(DATA_DIR)
            .join("body_apparent_mass.csv");
        let data = BodyData::from_csv_file(&path).unwrap();
        assert!(data.len() >= 50);
        let fit = fit_body(&data, &BodyFitOptions::default()).unwrap();
        let b = &fit.branches;
        assert_relative_eq!(fit.static_mass_kg.value, 62.25, max_relative = 0.01);
        assert_relative_eq!(b[0].frequency_hz.value, 5.0, max_relative = 0.03);
        assert_relative_eq!(b[1].frequency_hz.value, 10.5, max_relative = 0.03);
        assert_relative_eq!(b[0].damping_ratio.value, 0.40, max_relative = 0.15);
        assert_relative_eq!(b[1].damping_ratio.value, 0.35, max_relative = 0.15);
    }
}
