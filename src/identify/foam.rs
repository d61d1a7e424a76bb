//! Fitting fractional Zener constants to a foam's measured complex modulus (Hou 2014, Eqs. 4–7).
//!
//! ```text
//!     G(ω) = k + (C1 + C2 w)/(1 + b w),  w = (iω)^α = ω^α e^{iαπ/2}
//!          = A + E w/(1 + b w),           A = k + C1 = G(0),   E = C2 − b·C1 ≥ 0
//! ```
//!
//! Per operating point (pre-strain, strain amplitude) the objective is the paper's Eq. 6,
//! Σn |G(ωn) − Gm(ωn)|² ([`FoamWeighting::Absolute`], scaled by the group's RMS |Gm| — a constant that
//! changes no minimiser), Σn |G − Gm|²/|Gm|² ([`FoamWeighting::Relative`]), or — the default —
//! Σn [(G' − G'm)/G'm]² + [(G'' − G''m)/G''m]² ([`FoamWeighting::PerComponent`]). The residual vector
//! stacks real (storage) and imaginary (loss) parts. Why the default is not the paper's: G'' is
//! only about a tenth of G', so under the first two weightings the storage data outvote the loss
//! data; with 2 % relative noise on both, the loss modulus then comes out up to about 6 % off the
//! truth (worst over 30 noise seeds × 9 operating points: relative 5.8 %, absolute 6.3 %), against
//! at most 1.5 % with per-component weighting; storage is within 1.3 % under all three.
//!
//! **Coordinates.** The data fix A, E, b and α and nothing else (k and C1 enter only through
//! A = k + C1, and C2 only through E once C1 is chosen). The fit searches θ = (u, v, a, z) with
//! α = 1/(1 + e^{−u}), b = e^v, A = e^a, E = e^z, so every point of θ-space is admissible
//! (0 < α < 1, b > 0, G(0) > 0, C2 ≥ b·C1) and every admissible foam with A, E > 0 is reachable.
//! Analytic Jacobian, D = 1 + b w:
//!
//! ```text
//!     ∂G/∂a = A,   ∂G/∂z = E w/D,   ∂G/∂v = −b E w²/D²,   ∂G/∂u = α(1 − α) · E w (ln ω + iπ/2)/D²
//! ```
//!
//! **Fixing the split** ([`FoamFix`], recorded per group as [`FoamFixed`]): with a static curve,
//! k = its tangent dσ/dε at the group's pre-strain ([`StaticCurve::tangent_pa`]); the tangent is
//! clamped to at most A = G(0) — the fitted zero-frequency modulus, which lies below the lowest
//! measured storage modulus since G' rises with frequency — so that C1 = A − k ≥ 0; a clamped group
//! has C1 = 0 and says so. Without a static curve, C1 = the given value (default 0), clamped to at
//! most A so that k = A − C1 ≥ 0. Then C2 = b·C1 + E. The fitted G is the same for every split.
//!
//! **Starts**: a seeded Latin hypercube over α ∈ [0.05, 0.95], b ∈ [1e-4, 1] s^α (log), A ∈ [0.3,
//! 0.99] × the storage modulus at the lowest frequency, G(∞) = A + E/b ∈ [1.05, 20] (log) × the
//! largest storage modulus; each group gets its own random stream (seed, group index).
//! Local solver: argmin Gauss–Newton with the Levenberg–Marquardt safeguard (see *Solvers* in [`super`]).

use super::data::{FoamData, FoamGroup};
use super::lsq::{self, LeastSquares};
use super::{IdentifyError, toml_float};
use crate::foam::{FractionalZener, StaticCurve};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt::{self, Write as _};

/// Number of fitted parameters per operating point (α, b, A, E).
pub const FOAM_PARAMETERS: usize = 4;

/// Smallest b kept (s^α): a fit that runs to b → 0 is set to this; b·|iω|^α < 2e-7 at 30 Hz.
pub const B_FLOOR_S_ALPHA: f64 = 1e-9;
/// α is kept in [ALPHA_MARGIN, 1 − ALPHA_MARGIN].
pub const ALPHA_MARGIN: f64 = 1e-6;

/// Weighting of the Eq. 6 objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FoamWeighting {
    /// Σ|G − Gm|², the paper's Eq. 6.
    Absolute,
    /// Σ|G − Gm|²/|Gm|².
    Relative,
    /// Σ[(G' − G'm)/G'm]² + [(G'' − G''m)/G''m]²: storage and loss each relative to itself, the
    /// least-squares objective for independent relative errors on G' and G'' (needs G''m > 0).
    #[default]
    PerComponent,
}

impl fmt::Display for FoamWeighting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FoamWeighting::Absolute => "absolute",
            FoamWeighting::Relative => "relative",
            FoamWeighting::PerComponent => "per-component",
        })
    }
}

/// How to split the identifiable A = k + C1 into k and C1.
#[derive(Debug, Clone, PartialEq)]
pub enum FoamFix {
    /// k = the static curve's tangent at each group's pre-strain (clamped so that C1 ≥ 0).
    KFromStaticCurve(StaticCurve),
    /// C1 = this value in Pa (≥ 0; clamped so that k ≥ 0).
    C1(f64),
}

impl Default for FoamFix {
    fn default() -> Self {
        FoamFix::C1(0.0)
    }
}

/// Options of [`fit_foam`].
#[derive(Debug, Clone, PartialEq)]
pub struct FoamFitOptions {
    pub weighting: FoamWeighting,
    pub fix: FoamFix,
    /// Starts per operating point (≥ 1).
    pub starts: usize,
    pub seed: u64,
    /// Iteration budget of each local solve.
    pub max_iterations: u64,
}

impl Default for FoamFitOptions {
    fn default() -> Self {
        Self {
            weighting: FoamWeighting::default(),
            fix: FoamFix::default(),
            starts: 24,
            seed: 2014,
            max_iterations: 200,
        }
    }
}

/// What was fixed at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FoamFixed {
    /// k from the static curve: its tangent there, and whether it had to be clamped to G(0).
    KFromStaticCurve { tangent_pa: f64, clamped: bool },
    /// C1 fixed: the value asked for, and whether it had to be clamped to G(0).
    C1 { requested_pa: f64, clamped: bool },
}

impl fmt::Display for FoamFixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            FoamFixed::KFromStaticCurve {
                tangent_pa,
                clamped: false,
            } => {
                write!(
                    f,
                    "k fixed to the static-curve tangent {} Pa",
                    toml_float(tangent_pa, 9)
                )
            }
            FoamFixed::KFromStaticCurve {
                tangent_pa,
                clamped: true,
            } => write!(
                f,
                "k fixed to the static-curve tangent {} Pa, clamped to G(0) so that C1 = 0",
                toml_float(tangent_pa, 9)
            ),
            FoamFixed::C1 {
                requested_pa,
                clamped: false,
            } => write!(f, "C1 fixed to {requested_pa} Pa"),
            FoamFixed::C1 {
                requested_pa,
                clamped: true,
            } => {
                write!(f, "C1 fixed to {requested_pa} Pa, clamped to G(0) so that k = 0")
            }
        }
    }
}

/// Standard errors of the identifiable quantities at one operating point (NaN when the Jacobian is
/// rank-deficient).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoamStandardErrors {
    pub alpha: f64,
    pub b_s_alpha: f64,
    /// Of G(0) = k + C1.
    pub static_modulus_pa: f64,
    /// Of E = C2 − b·C1.
    pub excess_pa_s_alpha: f64,
}

/// The fit at one operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct FoamGroupFit {
    pub pre_strain: f64,
    pub strain_amplitude: f64,
    /// The fitted constants (admissible by construction; checked by [`FractionalZener::new`]).
    pub constants: FractionalZener,
    /// How A = k + C1 was split.
    pub fixed: FoamFixed,
    /// Standard errors of α, b, G(0) and E.
    pub standard_errors: FoamStandardErrors,
    /// RMS of (G'fit − G'm)/G'm and of (G''fit − G''m)/G''m over the measured frequencies.
    pub storage_rms_relative: f64,
    pub loss_rms_relative: f64,
    /// Starts run and starts within 1e-6 (relative) of the best cost.
    pub starts: usize,
    pub starts_at_best: usize,
    pub warnings: Vec<String>,
    pub frequency_hz: Vec<f64>,
    pub storage_measured_pa: Vec<f64>,
    pub loss_measured_pa: Vec<f64>,
}

/// Measured and fitted moduli at the measured frequencies of one operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct FoamCurve {
    pub pre_strain: f64,
    pub strain_amplitude: f64,
    pub frequency_hz: Vec<f64>,
    pub storage_measured_pa: Vec<f64>,
    pub storage_fitted_pa: Vec<f64>,
    pub loss_measured_pa: Vec<f64>,
    pub loss_fitted_pa: Vec<f64>,
}

/// The result of [`fit_foam`]: one fit per operating point, sorted by (pre-strain, amplitude).
#[derive(Debug, Clone, PartialEq)]
pub struct FoamFit {
    pub source: String,
    pub weighting: FoamWeighting,
    pub groups: Vec<FoamGroupFit>,
    /// The continuation law outside the fitted rows ([`crate::foam::continuation`]), fitted to
    /// them with the static curve; `Err` says why it could not be (no static curve, rows that do
    /// not form a full grid).
    pub continuation: Result<super::ContinuationFit, String>,
}

/// Fit fractional Zener constants at every operating point of `data`.
pub fn fit_foam(data: &FoamData, options: &FoamFitOptions) -> Result<FoamFit, IdentifyError> {
    if options.starts == 0 {
        return Err(IdentifyError::InvalidOption {
            name: "starts",
            rule: "must be >= 1",
            value: 0.0,
        });
    }
    if options.max_iterations == 0 {
        return Err(IdentifyError::InvalidOption {
            name: "max_iterations",
            rule: "must be >= 1",
            value: 0.0,
        });
    }
    match options.fix {
        FoamFix::C1(c1) if !(c1.is_finite() && c1 >= 0.0) => {
            return Err(IdentifyError::InvalidOption {
                name: "fix C1",
                rule: "must be a finite number >= 0 Pa",
                value: c1,
            });
        }
        _ => {}
    }
    let groups = data.groups();
    // Check every group before fitting any, so a bad file fails fast.
    for g in &groups {
        if g.frequency_hz.len() < FOAM_PARAMETERS {
            return Err(IdentifyError::TooFewPoints {
                file: data.source().to_string(),
                line: *g.lines.last().expect("groups are never empty"),
                what: format!("operating point {}", g.label()),
                points: g.frequency_hz.len(),
                parameters: FOAM_PARAMETERS,
            });
        }
        let non_positive_loss = g.loss_pa.iter().position(|&l| l <= 0.0);
        if let (FoamWeighting::PerComponent, Some(i)) = (options.weighting, non_positive_loss) {
            return Err(IdentifyError::InvalidValue {
                file: data.source().to_string(),
                line: g.lines[i],
                column: "loss_pa",
                rule: "> 0 with per-component weighting (use absolute or relative weighting)",
                value: g.loss_pa[i],
            });
        }
        let curve_without_tangent = match &options.fix {
            FoamFix::KFromStaticCurve(curve) if curve.tangent_pa(g.pre_strain).is_none() => Some(curve),
            _ => None,
        };
        if let Some(curve) = curve_without_tangent {
            let s = curve.strain();
            return Err(IdentifyError::PreStrainOutsideCurve {
                file: data.source().to_string(),
                line: g.lines[0],
                pre_strain: g.pre_strain,
                min: s[0],
                max: s[s.len() - 1],
            });
        }
    }
    let fits = groups
        .par_iter()
        .enumerate()
        .map(|(i, g)| fit_group(data.source(), g, i as u64, options))
        .collect::<Result<Vec<_>, _>>()?;
    let continuation = match &options.fix {
        FoamFix::KFromStaticCurve(curve) => crate::foam::OperatingTable::new(
            fits.iter()
                .map(|g| crate::foam::TableRow {
                    pre_strain: g.pre_strain,
                    strain_amplitude: g.strain_amplitude,
                    constants: g.constants,
                })
                .collect(),
        )
        .map(|table| super::fit_continuation(&table, curve))
        .map_err(|e| format!("the fitted rows are no table to continue: {e}")),
        FoamFix::C1(_) => Err(
            "the pre-strain law needs the foam's static curve (fit with fix = \"static-curve\" in an identify-foam study); a study using these rows fits the law from them with its own static curve"
                .to_owned(),
        ),
    };
    Ok(FoamFit {
        source: data.source().to_string(),
        weighting: options.weighting,
        groups: fits,
        continuation,
    })
}

/// Residuals of one operating point.
struct FoamProblem {
    omega: Vec<f64>,
    measured: Vec<Complex64>,
    /// 1/scale of each point's real and imaginary residual.
    inv_scale: Vec<(f64, f64)>,
}

/// θ = (u, v, a, z) → (α, b, A, E).
fn unpack(theta: &DVector<f64>) -> (f64, f64, f64, f64) {
    (
        1.0 / (1.0 + (-theta[0]).exp()),
        theta[1].exp(),
        theta[2].exp(),
        theta[3].exp(),
    )
}

impl LeastSquares for FoamProblem {
    fn residuals(&self, theta: &DVector<f64>) -> DVector<f64> {
        let (alpha, b, a, e) = unpack(theta);
        let mut r = DVector::zeros(2 * self.omega.len());
        for (i, (&w, gm)) in self.omega.iter().zip(&self.measured).enumerate() {
            let p = FractionalZener::fractional_power(alpha, w);
            let d = a + e * p / (1.0 + b * p) - gm;
            r[2 * i] = d.re * self.inv_scale[i].0;
            r[2 * i + 1] = d.im * self.inv_scale[i].1;
        }
        r
    }

    fn jacobian(&self, theta: &DVector<f64>) -> DMatrix<f64> {
        let (alpha, b, a, e) = unpack(theta);
        let mut j = DMatrix::zeros(2 * self.omega.len(), FOAM_PARAMETERS);
        for (i, &w) in self.omega.iter().enumerate() {
            let p = FractionalZener::fractional_power(alpha, w);
            let d = 1.0 + b * p;
            let d2 = d * d;
            let cols = [
                alpha * (1.0 - alpha) * e * p * Complex64::new(w.ln(), FRAC_PI_2) / d2,
                -b * e * p * p / d2,
                Complex64::new(a, 0.0),
                e * p / d,
            ];
            for (k, c) in cols.iter().enumerate() {
                j[(2 * i, k)] = c.re * self.inv_scale[i].0;
                j[(2 * i + 1, k)] = c.im * self.inv_scale[i].1;
            }
        }
        j
    }
}

impl FoamProblem {
    /// The residuals of group `g` under `weighting`.
    fn new(g: &FoamGroup, weighting: FoamWeighting) -> Self {
        let measured: Vec<Complex64> = g
            .storage_pa
            .iter()
            .zip(&g.loss_pa)
            .map(|(&s, &l)| Complex64::new(s, l))
            .collect();
        let inv_scale = match weighting {
            FoamWeighting::Absolute => {
                let rms = (measured.iter().map(|m| m.norm_sqr()).sum::<f64>() / measured.len() as f64).sqrt();
                vec![(1.0 / rms, 1.0 / rms); measured.len()]
            }
            FoamWeighting::Relative => measured.iter().map(|m| (1.0 / m.norm(), 1.0 / m.norm())).collect(),
            FoamWeighting::PerComponent => measured.iter().map(|m| (1.0 / m.re, 1.0 / m.im)).collect(),
        };
        Self {
            omega: g.frequency_hz.iter().map(|f| 2.0 * PI * f).collect(),
            measured,
            inv_scale,
        }
    }
}

/// θ of a law (inverse of [`unpack`]); needs E = C2 − b·C1 > 0.
#[cfg(test)]
fn theta_of(c: &FractionalZener) -> DVector<f64> {
    let alpha = c.alpha();
    DVector::from_vec(vec![
        (alpha / (1.0 - alpha)).ln(),
        c.b_s_alpha().ln(),
        (c.k_pa() + c.c1_pa()).ln(),
        (c.c2_pa_s_alpha() - c.b_s_alpha() * c.c1_pa()).ln(),
    ])
}

fn fit_group(source: &str, g: &FoamGroup, index: u64, o: &FoamFitOptions) -> Result<FoamGroupFit, IdentifyError> {
    let problem = FoamProblem::new(g, o.weighting);

    let g_first = g.storage_pa[0];
    let g_max = g.storage_pa.iter().copied().fold(f64::MIN, f64::max);
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    rng.set_stream(index);
    let starts: Vec<DVector<f64>> = lsq::latin_hypercube(o.starts, FOAM_PARAMETERS, &mut rng)
        .into_iter()
        .map(|u| {
            let alpha: f64 = 0.05 + 0.9 * u[0];
            let b = (1e-4f64.ln() + u[1] * (1.0f64 / 1e-4).ln()).exp();
            let a = (0.3 + 0.69 * u[2]) * g_first;
            let g_inf = g_max * (1.05f64.ln() + u[3] * (20.0f64 / 1.05).ln()).exp();
            let e = b * (g_inf - a);
            DVector::from_vec(vec![(alpha / (1.0 - alpha)).ln(), b.ln(), a.ln(), e.ln()])
        })
        .collect();
    let solutions: Vec<Option<lsq::LocalSolution>> = starts
        .par_iter()
        .map(|s| lsq::solve(&problem, s, o.max_iterations).filter(|sol| sol.theta.iter().all(|v| v.is_finite())))
        .collect();
    let best = solutions
        .iter()
        .flatten()
        .min_by(|a, b| a.ssr.total_cmp(&b.ssr))
        .ok_or_else(|| IdentifyError::FitFailed {
            what: format!("{source}: operating point {}", g.label()),
            reason: format!("none of the {} starts reached a finite residual", starts.len()),
        })?;
    let starts_at_best = solutions
        .iter()
        .flatten()
        .filter(|s| s.ssr <= best.ssr * (1.0 + 1e-6) + 1e-300)
        .count();
    let theta = &best.theta;
    let (alpha_fit, b_fit, a, e) = unpack(theta);
    // The open bounds 0 < α < 1 and b > 0 are reached only in the limit (θ → ∞), where the data
    // no longer change the fit; pull such a limit back inside by an amount that changes no modulus
    // measurably and say so.
    let alpha = alpha_fit.clamp(ALPHA_MARGIN, 1.0 - ALPHA_MARGIN);
    let b = b_fit.max(B_FLOOR_S_ALPHA);

    let (k, c1, fixed) = match &o.fix {
        FoamFix::KFromStaticCurve(curve) => {
            let tangent = curve.tangent_pa(g.pre_strain).expect("checked before fitting");
            let k = tangent.min(a);
            (
                k,
                a - k,
                FoamFixed::KFromStaticCurve {
                    tangent_pa: tangent,
                    clamped: tangent > a,
                },
            )
        }
        &FoamFix::C1(requested) => {
            let c1 = requested.min(a);
            (
                a - c1,
                c1,
                FoamFixed::C1 {
                    requested_pa: requested,
                    clamped: requested > a,
                },
            )
        }
    };
    let constants = FractionalZener::new(k, alpha, b, c1, b * c1 + e).map_err(|err| IdentifyError::FitFailed {
        what: format!("{source}: operating point {}", g.label()),
        reason: format!("the optimum is not admissible: {err}"),
    })?;

    // At the b floor the b column of J vanishes; the other errors are then conditional on b.
    let b_at_floor = b_fit < 1e3 * B_FLOOR_S_ALPHA;
    let columns: Vec<usize> = if b_at_floor { vec![0, 2, 3] } else { vec![0, 1, 2, 3] };
    let cov = lsq::covariance(&problem.jacobian(theta).select_columns(&columns), best.ssr);
    let se = |k: usize, dvalue: f64| {
        cov.as_ref()
            .zip(columns.iter().position(|&c| c == k))
            .map_or(f64::NAN, |(c, i)| dvalue.abs() * c[(i, i)].max(0.0).sqrt())
    };
    let standard_errors = FoamStandardErrors {
        alpha: se(0, alpha * (1.0 - alpha)),
        b_s_alpha: se(1, b),
        static_modulus_pa: se(2, a),
        excess_pa_s_alpha: se(3, e),
    };

    let fitted: Vec<Complex64> = problem.omega.iter().map(|&w| constants.modulus_pa(w)).collect();
    let rms_rel = |part: fn(&Complex64) -> f64, measured: &[f64]| {
        (fitted
            .iter()
            .zip(measured)
            .map(|(f, m)| ((part(f) - m) / m).powi(2))
            .sum::<f64>()
            / measured.len() as f64)
            .sqrt()
    };
    let storage_rms_relative = rms_rel(|c| c.re, &g.storage_pa);
    let loss_rms_relative = rms_rel(|c| c.im, &g.loss_pa);

    let mut warnings = Vec::new();
    if cov.is_none() {
        warnings.push("the Jacobian is rank-deficient at the optimum: standard errors are not available".to_string());
    }
    for (name, value, s) in [
        ("alpha", alpha, standard_errors.alpha),
        ("b_s_alpha", b, standard_errors.b_s_alpha),
        ("G(0) = k + C1", a, standard_errors.static_modulus_pa),
        ("C2 - b*C1", e, standard_errors.excess_pa_s_alpha),
    ] {
        let rel = s / value;
        if rel > super::body::MAX_RELATIVE_SE {
            warnings.push(format!(
                "{name} is poorly determined: relative standard error {:.0} %",
                100.0 * rel
            ));
        }
    }
    if !(1e-3..=1.0 - 1e-3).contains(&alpha) {
        warnings.push(format!("alpha = {alpha:.6} is at a bound of (0, 1)"));
    }
    if b_at_floor {
        warnings.push(format!(
            "b_s_alpha = {b:.3e} is at its lower bound: the data show no high-frequency plateau, the law is in effect \
             G = G(0) + (C2 - b*C1)(i w)^alpha, b is not determined and the other errors are conditional on it"
        ));
    }
    match fixed {
        FoamFixed::KFromStaticCurve {
            clamped: true,
            tangent_pa,
        } => warnings.push(format!(
            "the static-curve tangent {tangent_pa:.1} Pa exceeds the fitted G(0) = {a:.1} Pa: k clamped to G(0), C1 = 0"
        )),
        FoamFixed::C1 {
            clamped: true,
            requested_pa,
        } => warnings.push(format!(
            "the requested C1 {requested_pa:.1} Pa exceeds the fitted G(0) = {a:.1} Pa: C1 clamped to G(0), k = 0"
        )),
        _ => {}
    }
    if o.starts > 1 && starts_at_best == 1 {
        warnings.push(format!(
            "only 1 of {} starts reached the best optimum (use more starts)",
            o.starts
        ));
    }

    Ok(FoamGroupFit {
        pre_strain: g.pre_strain,
        strain_amplitude: g.strain_amplitude,
        constants,
        fixed,
        standard_errors,
        storage_rms_relative,
        loss_rms_relative,
        starts: o.starts,
        starts_at_best,
        warnings,
        frequency_hz: g.frequency_hz.clone(),
        storage_measured_pa: g.storage_pa.clone(),
        loss_measured_pa: g.loss_pa.clone(),
    })
}

/// A constant for TOML: 9 significant digits unless rounding would break admissibility.
fn constants_for_toml(c: &FractionalZener) -> [String; 5] {
    let values = [c.k_pa(), c.alpha(), c.b_s_alpha(), c.c1_pa(), c.c2_pa_s_alpha()];
    let rounded = values.map(|v| toml_float(v, 9));
    let parsed: Vec<f64> = rounded.iter().map(|s| s.parse().unwrap_or(f64::NAN)).collect();
    if FractionalZener::new(parsed[0], parsed[1], parsed[2], parsed[3], parsed[4]).is_ok() {
        rounded
    } else {
        values.map(|v| format!("{v:?}"))
    }
}

impl FoamFit {
    /// `[[foam.dynamic]]` rows for a study file, one per operating point.
    pub fn to_toml(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# Fractional Zener constants fitted by seatopt::identify from {} (weighting {}).",
            self.source, self.weighting
        );
        let _ = writeln!(
            s,
            "# Only k + C1, k*b + C2, b and alpha are determined by the data; the split is noted per row."
        );
        for g in &self.groups {
            let [k, alpha, b, c1, c2] = constants_for_toml(&g.constants);
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "[[foam.dynamic]]                   # {}; RMS rel. residual storage {:.2} %, loss {:.2} %",
                g.fixed,
                100.0 * g.storage_rms_relative,
                100.0 * g.loss_rms_relative
            );
            let _ = writeln!(s, "pre_strain = {:?}", g.pre_strain);
            let _ = writeln!(s, "strain_amplitude = {:?}", g.strain_amplitude);
            let _ = writeln!(s, "k_pa = {k}");
            let _ = writeln!(s, "alpha = {alpha}");
            let _ = writeln!(s, "b_s_alpha = {b}");
            let _ = writeln!(s, "c1_pa = {c1}");
            let _ = writeln!(s, "c2_pa_s_alpha = {c2}");
        }
        if let Ok(c) = &self.continuation {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "# The continuation law outside these rows, as a study fits it from them at load (uncomment to pin it):"
            );
            let _ = writeln!(s, "# [foam.continuation]");
            for m in &c.moduli {
                let mut line = format!("pre_strain_exponent = {:.6}", m.law.pre_strain_exponent);
                if let crate::foam::AmplitudeLaw::Kraus(k) = m.law.amplitude {
                    line.push_str(&format!(
                        ", kraus_critical_amplitude = {:.6}, kraus_exponent = {:.6}, kraus_plateau_ratio = {:.6}",
                        k.critical_amplitude, k.exponent, k.plateau_ratio
                    ));
                }
                let _ = writeln!(s, "# {} = {{ {line} }}", m.name);
            }
        }
        s
    }

    /// Measured and fitted storage and loss moduli at the measured frequencies, per operating point.
    pub fn curves(&self) -> Vec<FoamCurve> {
        self.groups
            .iter()
            .map(|g| {
                let fitted: Vec<Complex64> = g
                    .frequency_hz
                    .iter()
                    .map(|f| g.constants.modulus_pa(2.0 * PI * f))
                    .collect();
                FoamCurve {
                    pre_strain: g.pre_strain,
                    strain_amplitude: g.strain_amplitude,
                    frequency_hz: g.frequency_hz.clone(),
                    storage_measured_pa: g.storage_measured_pa.clone(),
                    storage_fitted_pa: fitted.iter().map(|c| c.re).collect(),
                    loss_measured_pa: g.loss_measured_pa.clone(),
                    loss_fitted_pa: fitted.iter().map(|c| c.im).collect(),
                }
            })
            .collect()
    }

    /// A plain-text report: constants, residuals, what was fixed, standard errors, warnings.
    pub fn report(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Foam fit of {}: {} operating point(s), weighting {}",
            self.source,
            self.groups.len(),
            self.weighting
        );
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:>10} {:>9} {:>11} {:>7} {:>9} {:>11} {:>12} {:>11} {:>9} {:>8} {:>6}",
            "pre_strain",
            "amplitude",
            "k_pa",
            "alpha",
            "b_s_alpha",
            "c1_pa",
            "c2_pa_s_alpha",
            "G(0)_pa",
            "storage%",
            "loss%",
            "starts"
        );
        for g in &self.groups {
            let c = &g.constants;
            let _ = writeln!(
                s,
                "{:>10} {:>9} {:>11.1} {:>7.4} {:>9.5} {:>11.1} {:>12.2} {:>11.1} {:>9.3} {:>8.3} {:>3}/{:<2}",
                g.pre_strain,
                g.strain_amplitude,
                c.k_pa(),
                c.alpha(),
                c.b_s_alpha(),
                c.c1_pa(),
                c.c2_pa_s_alpha(),
                c.k_pa() + c.c1_pa(),
                100.0 * g.storage_rms_relative,
                100.0 * g.loss_rms_relative,
                g.starts_at_best,
                g.starts
            );
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "Identifiable quantities ± standard error (k and C1 are not separately determined):"
        );
        for g in &self.groups {
            let (c, e) = (&g.constants, &g.standard_errors);
            let _ = writeln!(
                s,
                "  ({}, {}): alpha {:.4} ± {:.4}, b {:.5} ± {:.5} s^alpha, G(0) {:.1} ± {:.1} Pa, C2 - b*C1 {:.2} ± {:.2} Pa·s^alpha; {}",
                g.pre_strain,
                g.strain_amplitude,
                c.alpha(),
                e.alpha,
                c.b_s_alpha(),
                e.b_s_alpha,
                c.k_pa() + c.c1_pa(),
                e.static_modulus_pa,
                c.c2_pa_s_alpha() - c.b_s_alpha() * c.c1_pa(),
                e.excess_pa_s_alpha,
                g.fixed
            );
        }
        let warnings: Vec<String> = self
            .groups
            .iter()
            .flat_map(|g| {
                g.warnings
                    .iter()
                    .map(move |w| format!("({}, {}): {w}", g.pre_strain, g.strain_amplitude))
            })
            .collect();
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "Continuation outside the fitted rows (see seatopt's README, \"The foam outside its table\"):"
        );
        match &self.continuation {
            Err(why) => {
                let _ = writeln!(s, "  not fitted: {why}");
            }
            Ok(c) => {
                for line in c.report_lines() {
                    let _ = writeln!(s, "  {line}");
                }
            }
        }
        let _ = writeln!(s);
        if warnings.is_empty() {
            let _ = writeln!(s, "Warnings: none");
        } else {
            let _ = writeln!(s, "Warnings:");
            for w in warnings {
                let _ = writeln!(s, "  - {w}");
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::DATA_DIR;
    use crate::identify::data::FoamRecord;
    use approx::assert_relative_eq;
    use rand::Rng;

    fn normal(rng: &mut impl Rng) -> f64 {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random();
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }

    /// model.md §4 table: (pre-strain, amplitude, k kPa, C1 kPa, C2 Pa·s^α), α 0.40, b 0.020.
    const TABLE: [(f64, f64, f64, f64, f64); 9] = [
        (0.3, 0.02, 30.0, 12.0, 3600.0),
        (0.3, 0.06, 25.0, 11.0, 3300.0),
        (0.3, 0.10, 22.0, 10.0, 3100.0),
        (0.4, 0.02, 38.0, 14.0, 4200.0),
        (0.4, 0.06, 32.0, 13.0, 3900.0),
        (0.4, 0.10, 28.0, 12.0, 3700.0),
        (0.5, 0.02, 52.0, 18.0, 5200.0),
        (0.5, 0.06, 45.0, 17.0, 4900.0),
        (0.5, 0.10, 40.0, 16.0, 4603.0),
    ];

    fn true_law(pre_strain: f64, amplitude: f64) -> FractionalZener {
        let &(_, _, k, c1, c2) = TABLE
            .iter()
            .find(|r| r.0 == pre_strain && r.1 == amplitude)
            .expect("a table point");
        FractionalZener::new(k * 1e3, 0.4, 0.02, c1 * 1e3, c2).unwrap()
    }

    /// model.md §4 static curve.
    fn static_curve() -> StaticCurve {
        StaticCurve::new(
            vec![0.0, 0.05, 0.10, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80],
            vec![
                0.0, 1500.0, 2300.0, 3000.0, 3600.0, 4300.0, 5500.0, 8000.0, 13000.0, 26000.0,
            ],
        )
        .unwrap()
    }

    /// 25 log-spaced frequencies 1–30 Hz per table point, 2 % multiplicative noise on G' and G''.
    fn synthetic(noise: f64, seed: u64) -> FoamData {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut records = Vec::new();
        for &(e, a, ..) in &TABLE {
            let law = true_law(e, a);
            for i in 0..25 {
                let f = 30f64.powf(i as f64 / 24.0);
                let g = law.modulus_pa(2.0 * PI * f);
                records.push(FoamRecord {
                    pre_strain: e,
                    strain_amplitude: a,
                    frequency_hz: f,
                    storage_pa: g.re * (1.0 + noise * normal(&mut rng)),
                    loss_pa: g.im * (1.0 + noise * normal(&mut rng)),
                });
            }
        }
        FoamData::new(records).unwrap()
    }

    /// RMS relative error of the fitted storage and loss moduli against the noise-free truth.
    fn error_against_truth(g: &FoamGroupFit) -> (f64, f64) {
        let truth = true_law(g.pre_strain, g.strain_amplitude);
        let (mut s, mut l) = (0.0, 0.0);
        for &f in &g.frequency_hz {
            let (gt, gf) = (truth.modulus_pa(2.0 * PI * f), g.constants.modulus_pa(2.0 * PI * f));
            s += ((gf.re - gt.re) / gt.re).powi(2);
            l += ((gf.im - gt.im) / gt.im).powi(2);
        }
        let n = g.frequency_hz.len() as f64;
        ((s / n).sqrt(), (l / n).sqrt())
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let data = synthetic(0.02, 1);
        let g = &data.groups()[4];
        let problem = FoamProblem::new(g, FoamWeighting::PerComponent);
        let theta = DVector::from_vec(vec![-0.3, -3.5, 10.8, 8.3]);
        let j = problem.jacobian(&theta);
        for k in 0..4 {
            let h = 1e-6;
            let (mut tp, mut tm) = (theta.clone(), theta.clone());
            tp[k] += h;
            tm[k] -= h;
            let fd = (problem.residuals(&tp) - problem.residuals(&tm)) / (2.0 * h);
            for i in 0..fd.len() {
                assert!(
                    (fd[i] - j[(i, k)]).abs() < 1e-7 * (1.0 + fd[i].abs()),
                    "{i},{k}: {} vs {}",
                    fd[i],
                    j[(i, k)]
                );
            }
        }
    }

    /// Nine operating points with 2 % noise on G' and G'' (default, per-component weighting): the
    /// fitted G' and G'' are within 2 % RMS of the noise-free truth at every point and within 3 %
    /// RMS of the noisy data, every set of constants is admissible, and C1 = 0 (the default fix) is
    /// reported and applied. Two noise seeds.
    #[test]
    fn recovers_moduli_from_noisy_data_with_c1_fixed() {
        for seed in [11, 12] {
            let data = synthetic(0.02, seed);
            let fit = fit_foam(&data, &FoamFitOptions::default()).unwrap();
            assert_eq!(fit.weighting, FoamWeighting::PerComponent);
            assert_eq!(fit.groups.len(), 9);
            assert_global(&fit, &data);
            for g in &fit.groups {
                let (s, l) = error_against_truth(g);
                assert!(
                    s < 0.02 && l < 0.02,
                    "{} {}: storage {s}, loss {l}",
                    g.pre_strain,
                    g.strain_amplitude
                );
                assert!(
                    g.storage_rms_relative < 0.03 && g.loss_rms_relative < 0.03,
                    "{}",
                    fit.report()
                );
                let c = g.constants;
                assert!(FractionalZener::new(c.k_pa(), c.alpha(), c.b_s_alpha(), c.c1_pa(), c.c2_pa_s_alpha()).is_ok());
                assert_eq!(
                    g.fixed,
                    FoamFixed::C1 {
                        requested_pa: 0.0,
                        clamped: false
                    }
                );
                assert_eq!(c.c1_pa(), 0.0);
                // The identifiable G(0) = k + C1, an extrapolation to 0 Hz from 1 Hz, is recovered
                // (worst seen over 30 noise seeds × 9 points: 2.9 %).
                let t = true_law(g.pre_strain, g.strain_amplitude);
                assert_relative_eq!(c.k_pa() + c.c1_pa(), t.k_pa() + t.c1_pa(), max_relative = 0.04);
            }
        }
    }

    /// The multi-start optimum is at least as good as a local solve started at the true constants
    /// (so the starts do find the global optimum, not just a good fit).
    fn assert_global(fit: &FoamFit, data: &FoamData) {
        for (g, group) in fit.groups.iter().zip(data.groups()) {
            let problem = FoamProblem::new(&group, fit.weighting);
            let truth = theta_of(&true_law(g.pre_strain, g.strain_amplitude));
            let from_truth = lsq::solve(&problem, &truth, 200).unwrap().ssr;
            let found = problem.residuals(&theta_of(&g.constants)).norm_squared();
            assert!(
                found <= from_truth * (1.0 + 1e-6),
                "{}: {found} > {from_truth}",
                group.label()
            );
        }
    }

    /// The paper's absolute Eq. 6 and the |Gm|-relative weighting let the large storage modulus
    /// outvote the loss modulus (G'' ≈ G'/10). With 2 % noise on both parts their optimum — which
    /// the starts do find, checked against a solve started at the truth — recovers G' within 1 %
    /// but G'' only within about 6 % (measured for this seed, worst operating point: absolute
    /// 6.1 %, relative 5.6 %). Held to storage 2 %, loss 8 %; the default per-component weighting is
    /// the one that meets 2 % for both.
    #[test]
    fn absolute_and_relative_weightings_find_their_optimum() {
        let data = synthetic(0.02, 11);
        for weighting in [FoamWeighting::Absolute, FoamWeighting::Relative] {
            let options = FoamFitOptions {
                weighting,
                ..FoamFitOptions::default()
            };
            let fit = fit_foam(&data, &options).unwrap();
            assert_global(&fit, &data);
            for g in &fit.groups {
                let (s, l) = error_against_truth(g);
                assert!(
                    s < 0.02 && l < 0.08,
                    "{weighting}: {} {}: storage {s}, loss {l}",
                    g.pre_strain,
                    g.strain_amplitude
                );
                let c = g.constants;
                assert!(FractionalZener::new(c.k_pa(), c.alpha(), c.b_s_alpha(), c.c1_pa(), c.c2_pa_s_alpha()).is_ok());
            }
        }
    }

    /// With the static curve, k is its tangent at each pre-strain (model.md §4 curve: 6500 Pa at
    /// 0.3, 9500 Pa at 0.4 and 18 500 Pa at 0.5, breakpoint means), C1 = G(0) − k ≥ 0.
    #[test]
    fn k_from_static_curve_tangent_is_reported_and_applied() {
        let data = synthetic(0.02, 12);
        let options = FoamFitOptions {
            fix: FoamFix::KFromStaticCurve(static_curve()),
            ..FoamFitOptions::default()
        };
        let fit = fit_foam(&data, &options).unwrap();
        let c1_zero = fit_foam(&data, &FoamFitOptions::default()).unwrap();
        for (g, g0) in fit.groups.iter().zip(&c1_zero.groups) {
            let tangent = match g.pre_strain {
                0.3 => 6500.0,
                0.4 => 9500.0,
                _ => 18_500.0,
            };
            match g.fixed {
                FoamFixed::KFromStaticCurve { tangent_pa, clamped } => {
                    assert_relative_eq!(tangent_pa, tangent, max_relative = 1e-12);
                    assert!(!clamped);
                }
                other => panic!("{other:?}"),
            }
            assert_relative_eq!(g.constants.k_pa(), tangent, max_relative = 1e-12);
            assert!(g.constants.c1_pa() > 0.0);
            // The split changes no modulus.
            for &f in &g.frequency_hz {
                let (a, b) = (
                    g.constants.modulus_pa(2.0 * PI * f),
                    g0.constants.modulus_pa(2.0 * PI * f),
                );
                assert_relative_eq!(a.re, b.re, max_relative = 1e-9);
                assert_relative_eq!(a.im, b.im, max_relative = 1e-9);
            }
            let (s, l) = error_against_truth(g);
            assert!(s < 0.02 && l < 0.02);
        }
        assert!(
            fit.report().contains("k fixed to the static-curve tangent 6500.0 Pa"),
            "{}",
            fit.report()
        );
    }

    #[test]
    fn too_steep_tangent_and_too_large_c1_are_clamped_and_flagged() {
        let data = synthetic(0.0, 1);
        let steep = StaticCurve::new(vec![0.0, 1.0], vec![0.0, 1.0e6]).unwrap();
        let fit = fit_foam(
            &data,
            &FoamFitOptions {
                fix: FoamFix::KFromStaticCurve(steep),
                starts: 8,
                ..FoamFitOptions::default()
            },
        )
        .unwrap();
        for g in &fit.groups {
            assert_eq!(
                g.fixed,
                FoamFixed::KFromStaticCurve {
                    tangent_pa: 1.0e6,
                    clamped: true
                }
            );
            assert_eq!(g.constants.c1_pa(), 0.0);
            assert!(g.warnings.iter().any(|w| w.contains("clamped")), "{:?}", g.warnings);
        }
        let fit = fit_foam(
            &data,
            &FoamFitOptions {
                fix: FoamFix::C1(1.0e6),
                starts: 8,
                ..FoamFitOptions::default()
            },
        )
        .unwrap();
        assert!(
            fit.groups
                .iter()
                .all(|g| g.constants.k_pa() == 0.0 && matches!(g.fixed, FoamFixed::C1 { clamped: true, .. }))
        );
        // Noise-free data is fitted to rounding.
        assert!(
            fit.groups
                .iter()
                .all(|g| g.storage_rms_relative < 1e-8 && g.loss_rms_relative < 1e-8)
        );
    }

    #[test]
    fn bad_inputs_name_file_and_line() {
        let head = "pre_strain,strain_amplitude,frequency_hz,storage_pa,loss_pa\n";
        let text = format!("{head}0.3,0.02,1,40000,3000\n0.3,0.02,2,41000,3100\n0.3,0.02,4,42000,3300\n");
        let data = FoamData::from_csv_str("few.csv", &text).unwrap();
        let e = fit_foam(&data, &FoamFitOptions::default()).unwrap_err().to_string();
        assert!(
            e.starts_with("few.csv:4: operating point pre_strain 0.3, strain_amplitude 0.02 has 3 frequency points, fewer than the 4"),
            "{e}"
        );
        let text = format!("{text}0.3,0.02,8,43000,3500\n");
        let data = FoamData::from_csv_str("ok.csv", &text).unwrap();
        let short = StaticCurve::new(vec![0.0, 0.2], vec![0.0, 3000.0]).unwrap();
        let e = fit_foam(
            &data,
            &FoamFitOptions {
                fix: FoamFix::KFromStaticCurve(short),
                ..FoamFitOptions::default()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("ok.csv:2: pre_strain 0.3 is outside the static curve"),
            "{e}"
        );
        let e = fit_foam(
            &data,
            &FoamFitOptions {
                fix: FoamFix::C1(-1.0),
                ..FoamFitOptions::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("fix C1"), "{e}");
    }

    #[test]
    fn toml_rows_and_curves() {
        let data = synthetic(0.02, 5);
        let fit = fit_foam(&data, &FoamFitOptions::default()).unwrap();
        let toml = fit.to_toml();
        assert_eq!(toml.matches("[[foam.dynamic]]").count(), 9, "{toml}");
        for key in [
            "pre_strain",
            "strain_amplitude",
            "k_pa",
            "alpha",
            "b_s_alpha",
            "c1_pa",
            "c2_pa_s_alpha",
        ] {
            assert_eq!(toml.matches(&format!("\n{key} = ")).count(), 9, "{key}");
        }
        // It is TOML, and every row reads back as admissible constants equal to the fit within
        // the rounding.
        let table: toml::Table = toml.parse().unwrap();
        let rows = table["foam"]["dynamic"].as_array().unwrap();
        assert_eq!(rows.len(), 9);
        for (row, g) in rows.iter().zip(&fit.groups) {
            let get = |key: &str| -> f64 { row[key].as_float().unwrap() };
            let back = FractionalZener::new(
                get("k_pa"),
                get("alpha"),
                get("b_s_alpha"),
                get("c1_pa"),
                get("c2_pa_s_alpha"),
            )
            .unwrap();
            assert_relative_eq!(back.alpha(), g.constants.alpha(), max_relative = 1e-8);
            assert_eq!(get("pre_strain"), g.pre_strain);
        }
        let curves = fit.curves();
        assert_eq!(curves.len(), 9);
        let c = &curves[0];
        assert_eq!(c.frequency_hz.len(), 25);
        assert_eq!(c.storage_measured_pa, fit.groups[0].storage_measured_pa);
        assert_relative_eq!(
            c.storage_fitted_pa[0],
            fit.groups[0].constants.storage_pa(2.0 * PI * c.frequency_hz[0]),
            max_relative = 1e-14
        );
        assert!(c.loss_fitted_pa.iter().all(|&l| l > 0.0));
    }

    #[test]
    fn results_do_not_depend_on_thread_count() {
        let data = synthetic(0.02, 6);
        let options = FoamFitOptions {
            starts: 6,
            ..FoamFitOptions::default()
        };
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| fit_foam(&data, &options).unwrap())
        };
        // Debug text, not PartialEq: undetermined standard errors are NaN.
        assert_eq!(format!("{:?}", run(1)), format!("{:?}", run(2)));
    }

    /// The shipped synthetic file (studies/data/foam_dynamic.csv from make_synthetic.py, model.md §4 table)
    /// parses, has the nine operating points, and fits to within 2 % RMS of the true moduli.
    #[test]
    fn shipped_foam_csv_parses_and_fits() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(DATA_DIR)
            .join("foam_dynamic.csv");
        let data = FoamData::from_csv_file(&path).unwrap();
        let fit = fit_foam(
            &data,
            &FoamFitOptions {
                fix: FoamFix::KFromStaticCurve(static_curve()),
                ..FoamFitOptions::default()
            },
        )
        .unwrap();
        assert_eq!(fit.groups.len(), 9);
        for g in &fit.groups {
            let (s, l) = error_against_truth(g);
            assert!(s < 0.02 && l < 0.02, "{} {}: {s} {l}", g.pre_strain, g.strain_amplitude);
        }
    }
}
