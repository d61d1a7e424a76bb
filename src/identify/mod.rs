//! Identification: fitting body and foam parameters to measurements (Hou 2014, §2 and §3.2).
//!
//! Two procedures, each a multi-start nonlinear least-squares fit whose result carries its own
//! diagnostics and can be written back as a study-file block.
//!
//! # Body: apparent mass → frame mass + N branches ([`fit_body`])
//!
//! Model (paper Eq. 1, [`crate::body::ParallelBody`]):
//!
//! ```text
//!     H(ω) = m0 + Σp mp (kp + iω cp) / (kp − mp ω² + iω cp)                                  [kg]
//! ```
//!
//! Objective (paper §2: amplitude and phase together, here as real and imaginary parts):
//!
//! ```text
//!     S(θ) = Σn |H(θ, ωn) − Hm(ωn)|² / Ĥ0²
//! ```
//!
//! where Hm = |Hm| e^{i·phase} is the measurement and Ĥ0 = |Hm| at the lowest measured frequency
//! (the data's estimate of the static mass H(0)); dividing by it makes the residual the
//! dimensionless H/H(0) of model.md §1 without letting the fit move its own normaliser. The static
//! mass is itself a fitted parameter. Parameters are searched in unconstrained coordinates that keep
//! every mass, frequency and damping ratio positive:
//! θ = (ln S, then per branch qp, ln fp, ln ζp) with S = H(0) = m0 + Σ mp, m0 = S / (1 + Σ e^{qj}),
//! mp = m0 e^{qp}; kp = mp (2π fp)², cp = 2 ζp √(kp mp).
//!
//! # Foam: complex modulus → fractional Zener constants ([`fit_foam`])
//!
//! Model (paper Eq. 4, [`crate::foam::FractionalZener`]): G(ω) = k + (C1 + C2 (iω)^α)/(1 + b (iω)^α).
//! For each measured operating point (pre-strain, strain amplitude) the fit minimises the paper's
//! Eq. 6 objective Σ|G − Gm|², or a weighted form of it ([`FoamWeighting`]: relative Σ|G − Gm|²/|Gm|²,
//! or — the default — storage and loss each relative to itself), under 0 < α < 1, b > 0, C1 ≥ 0,
//! k ≥ 0, C2 ≥ b·C1.
//!
//! At one operating point the data determine only A = k + C1 (= G(0)), B = k·b + C2, b and α
//! (G = (A + B w)/(1 + b w), w = (iω)^α). The fit therefore searches exactly these four, in
//! coordinates that make every admissible set reachable and nothing else: α = logistic(u),
//! b = e^v, A = e^a, B = b·A + E with E = e^z (so B ≥ b·A, which is C2 ≥ b·C1 for every split of
//! A; E = C2 − b·C1 is the admissibility excess). The split
//! of A into k and C1 is then fixed as the options say ([`FoamFix`]) and recorded in the result
//! ([`FoamFixed`]): either k = the static curve's tangent at the pre-strain (clamped to A so that
//! C1 ≥ 0) or C1 = a given value (default 0, clamped to A so that k ≥ 0). The split changes no
//! fitted modulus: G is the same for every split.
//!
//! # Solvers
//!
//! Each start is solved by argmin's Gauss–Newton ([`argmin::solver::gaussnewton::GaussNewton`]) on
//! the stacked real and imaginary residuals with analytic Jacobians. Plain Gauss–Newton has no step
//! control; when it fails (a singular JᵀJ, a non-finite point, no convergence in the iteration
//! budget, ending above its best point, or stopping where the gradient is not zero) the start is
//! finished by a small Levenberg–Marquardt solver (Marquardt diagonal scaling, Nielsen's damping
//! update; Madsen, Nielsen & Tingleff, "Methods for non-linear least squares problems", DTU 2004)
//! from the best point Gauss–Newton evaluated. Starts
//! run in parallel (rayon); each start's initial point depends only on the seed and its index, and
//! the best start is chosen by cost with ties to the lower index, so results do not depend on the
//! number of threads.
//!
//! # Reading the reports
//!
//! - *RMS residual*: body — root mean square of the normalised residual (H − Hm)/Ĥ0 over real and
//!   imaginary parts; 0.01 means the fit is within about 1 % of the static mass. Foam — RMS of
//!   (G'fit − G'm)/G'm and of (G''fit − G''m)/G''m at the measured frequencies, per operating point.
//! - *Standard errors* (body): from the covariance s² (JᵀJ)⁻¹ at the optimum, s² = SSR/(m − p), m
//!   residuals and p parameters, carried to natural units by the delta method. They assume
//!   independent residuals of equal variance; with measured (correlated) data read them as a lower
//!   bound. Foam: the same for the identifiable α, b, G(0) = k + C1 and E = C2 − b·C1 (k and C1
//!   separately have none: one of them is fixed).
//! - *Correlation matrix* (body): of (m0, m1, f1, ζ1, …); |r| near 1 means two parameters trade off
//!   and the data cannot separate them.
//! - *Starts*: how many starts reached the best cost (within 1e-6); 1 of many means the optimum may
//!   not be the global one.
//! - *Warnings*: a relative standard error above 25 %, a correlation above 0.98 in magnitude, a
//!   parameter at a bound (frame mass → 0, b → 0), a branch outside the measured band, only one
//!   start at the best cost, a clamped foam split. A fit with warnings is still
//!   the least-squares optimum; the warnings say which numbers not to trust.
//!
//! # Data files
//!
//! CSV, read by [`data`]: see [`BodyData::from_csv_file`] and [`FoamData::from_csv_file`]. Errors
//! name the file and the 1-based line (the header is line 1).

pub mod body;
pub mod continuation;
pub mod data;
pub mod foam;
mod lsq;

pub use body::{BodyCurve, BodyFit, BodyFitOptions, FittedBranch, ParameterEstimate, fit_body};
pub use continuation::{ContinuationFit, Estimate, KrausFit, ModulusFit, fit_continuation};
pub use data::{BodyData, FoamData, FoamGroup, FoamRecord};
pub use foam::{
    FoamCurve, FoamFit, FoamFitOptions, FoamFix, FoamFixed, FoamGroupFit, FoamStandardErrors, FoamWeighting, fit_foam,
};

use thiserror::Error;

/// Where the shipped identification data (synthetic, see `make_synthetic.py` there) live, relative to
/// `CARGO_MANIFEST_DIR`.
/// The only place the path is written; tests and studies read the shipped CSVs through it.
pub const DATA_DIR: &str = "studies/data";

/// A data file that cannot be used, or a fit that cannot be made. Data errors name the file (or
/// `<in-memory …>` for data built from vectors) and the 1-based line, the header being line 1.
#[derive(Debug, Error)]
pub enum IdentifyError {
    /// The file cannot be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// The file's separator or decimal mark cannot be told.
    #[error("{file}: {source}")]
    Dialect {
        file: String,
        source: Box<crate::csv_text::DialectError>,
    },
    /// Nothing in the file, not even a header.
    #[error("{file}:{line}: empty file: expected a header line naming the columns {expected}")]
    EmptyFile {
        file: String,
        line: usize,
        expected: String,
    },
    /// A header but no data rows.
    #[error("{file}:{line}: no data rows after the header")]
    NoData { file: String, line: usize },
    /// A required column is not in the header.
    #[error("{file}:{line}: missing column `{column}` (the header has: {found})")]
    MissingColumn {
        file: String,
        line: usize,
        column: &'static str,
        found: String,
    },
    /// The same column name twice in the header.
    #[error("{file}:{line}: column `{column}` appears twice in the header")]
    DuplicateColumn { file: String, line: usize, column: String },
    /// A row with a different number of fields from the header.
    #[error("{file}:{line}: {found} fields, but the header has {expected}")]
    FieldCount {
        file: String,
        line: usize,
        expected: usize,
        found: usize,
    },
    /// Columns of different lengths in data built from vectors.
    #[error("{file}: column `{column}` has {found} values but frequency_hz has {expected}")]
    LengthMismatch {
        file: String,
        column: &'static str,
        expected: usize,
        found: usize,
    },
    /// A field that is not a number.
    #[error("{file}:{line}: column `{column}`: `{text}` is not a number")]
    NotNumeric {
        file: String,
        line: usize,
        column: &'static str,
        text: String,
    },
    /// A number that breaks a rule of its column (finite, positive, inside a range).
    #[error("{file}:{line}: column `{column}` must be {rule}, got {value}")]
    InvalidValue {
        file: String,
        line: usize,
        column: &'static str,
        rule: &'static str,
        value: f64,
    },
    /// An apparent-mass magnitude below zero.
    #[error("{file}:{line}: magnitude_kg must be >= 0, got {value} (give the sign in phase_deg)")]
    NegativeMagnitude { file: String, line: usize, value: f64 },
    /// Frequencies out of order (within a foam operating point, for foam data).
    #[error(
        "{file}:{line}: frequencies must be strictly increasing{context}: {frequency_hz} Hz follows {previous_hz} Hz on line {previous_line}"
    )]
    UnsortedFrequency {
        file: String,
        line: usize,
        context: String,
        frequency_hz: f64,
        previous_hz: f64,
        previous_line: usize,
    },
    /// The same frequency twice (within a foam operating point, for foam data).
    #[error("{file}:{line}: duplicate frequency {frequency_hz} Hz{context}, already on line {previous_line}")]
    DuplicateFrequency {
        file: String,
        line: usize,
        context: String,
        frequency_hz: f64,
        previous_line: usize,
    },
    /// Fewer frequency points than fitted parameters; `line` is the last line of the data concerned.
    #[error("{file}:{line}: {what} has {points} frequency points, fewer than the {parameters} parameters to fit")]
    TooFewPoints {
        file: String,
        line: usize,
        what: String,
        points: usize,
        parameters: usize,
    },
    /// A foam pre-strain at which the given static curve has no tangent.
    #[error(
        "{file}:{line}: pre_strain {pre_strain} is outside the static curve ({min} .. {max}), so k cannot be taken from its tangent"
    )]
    PreStrainOutsideCurve {
        file: String,
        line: usize,
        pre_strain: f64,
        min: f64,
        max: f64,
    },
    /// Fit options that cannot work.
    #[error("fit options: {name} {rule}, got {value}")]
    InvalidOption {
        name: &'static str,
        rule: &'static str,
        value: f64,
    },
    /// Every start failed, or the optimum is not a valid model.
    #[error("{what}: fit failed: {reason}")]
    FitFailed { what: String, reason: String },
}

/// 1-based line of data row `index` (0-based) for data built from vectors: as if written to a CSV
/// with its header on line 1.
pub(crate) fn vector_line(index: usize) -> usize {
    index + 2
}

/// `x` with `digits` significant digits, written so that TOML reads it as a float.
pub(crate) fn toml_float(x: f64, digits: usize) -> String {
    let rounded: f64 = format!("{:.*e}", digits.saturating_sub(1), x).parse().unwrap_or(x);
    format!("{rounded:?}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_float_always_reads_as_float() {
        assert_eq!(toml_float(8.0, 7), "8.0");
        assert_eq!(toml_float(41452.31234, 7), "41452.31");
        assert_eq!(toml_float(0.000123456789, 4), "0.0001235");
    }

    #[test]
    fn data_errors_name_file_and_line() {
        let e = IdentifyError::NegativeMagnitude {
            file: "a.csv".into(),
            line: 7,
            value: -1.0,
        };
        assert!(e.to_string().starts_with("a.csv:7: "), "{e}");
    }
}
