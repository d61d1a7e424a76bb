//! The study file as written: TOML tables deserialised strictly (unknown keys are errors), before
//! any physical check. [`super::Study::from_toml`] turns this into checked values.
//!
//! Every key carries its unit in its name. See the README's study-file reference for defaults.

use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};
use std::fmt;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStudy {
    pub study: RawHeader,
    #[serde(default)]
    pub frequency: RawFrequency,
    pub occupant: Option<RawOccupant>,
    pub foam: Option<RawFoam>,
    pub seat: Option<RawSeat>,
    pub suspension: Option<RawSuspension>,
    pub excitation: Option<RawExcitation>,
    #[serde(default)]
    pub case: Vec<RawCase>,
    pub population: Option<RawPopulation>,
    pub design: Option<RawDesign>,
    pub constraints: Option<RawConstraints>,
    pub monte_carlo: Option<RawMonteCarlo>,
    #[serde(default)]
    pub objective: Vec<RawObjective>,
    pub pareto: Option<RawPareto>,
    pub sensitivity: Option<RawSensitivity>,
    pub identify: Option<RawIdentify>,
    pub signal: Option<RawSignal>,
    pub simulation: Option<RawSimulation>,
    pub exposure: Option<RawExposure>,
    /// `[[person]]`: the test persons of a seat test.
    #[serde(default)]
    pub person: Vec<RawPerson>,
    /// `[seat_test]`: the laboratory test's input, runs, damping test and limits.
    pub seat_test: Option<RawSeatTest>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawHeader {
    pub name: String,
    pub kind: String,
    #[serde(default)]
    pub description: String,
    /// Seed of every random draw of the study (populations, DOE, searches).
    pub seed: Option<i64>,
}

/// `[frequency]`: the grid the curves are written on (and the coarse grid of the peak search).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFrequency {
    #[serde(default = "default_min_hz")]
    pub min_hz: f64,
    #[serde(default = "default_max_hz")]
    pub max_hz: f64,
    #[serde(default = "default_points")]
    pub points: i64,
    #[serde(default)]
    pub spacing: RawSpacing,
}

impl Default for RawFrequency {
    fn default() -> Self {
        Self {
            min_hz: default_min_hz(),
            max_hz: default_max_hz(),
            points: default_points(),
            spacing: RawSpacing::Linear,
        }
    }
}

fn default_min_hz() -> f64 {
    0.5
}
fn default_max_hz() -> f64 {
    20.0
}
fn default_points() -> i64 {
    400
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RawSpacing {
    #[default]
    Linear,
    Log,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOccupant {
    pub body_mass_kg: f64,
    pub seat_load_fraction: f64,
    #[serde(default)]
    pub frame_mass_kg: f64,
    #[serde(default)]
    pub branch: Vec<RawBranch>,
}

/// `[[person]]` of a seat test: a name and the keys of `[occupant]` (or `from` an occupant file,
/// resolved before this is read).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPerson {
    pub name: String,
    pub body_mass_kg: f64,
    pub seat_load_fraction: f64,
    #[serde(default)]
    pub frame_mass_kg: f64,
    #[serde(default)]
    pub branch: Vec<RawBranch>,
}

impl RawPerson {
    /// The person's body, as `[occupant]` would give it.
    pub fn occupant(&self) -> RawOccupant {
        RawOccupant {
            body_mass_kg: self.body_mass_kg,
            seat_load_fraction: self.seat_load_fraction,
            frame_mass_kg: self.frame_mass_kg,
            branch: self.branch.clone(),
        }
    }
}

/// `[seat_test]`: the ISO 10326-1 laboratory test of a seat.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSeatTest {
    /// An input class of the application standards (`"EM6"`, `"IT2"`, `"AG1"`, …), `"excitation"` (the study's `[excitation]`) or
    /// `"signal"` (the study's `[signal]`: a spectrum, a record or a shock train).
    pub input: Option<String>,
    /// Length and rate of each synthesised run (input = a class or "excitation").
    pub duration_s: Option<f64>,
    pub sample_rate_hz: Option<f64>,
    /// Runs per person (default 3, each a differently seeded multisine).
    pub runs: Option<i64>,
    /// Acceptance limits the study states (none is invented).
    pub max_seat: Option<f64>,
    pub max_damping_transmissibility: Option<f64>,
    /// The damping test (§10.3): the inert mass, its sinusoidal input and the sweep.
    pub damping_mass_kg: Option<f64>,
    pub damping_displacement_m: Option<f64>,
    pub damping_min_hz: Option<f64>,
    pub damping_max_hz: Option<f64>,
    pub damping_points: Option<i64>,
}

/// `[[occupant.branch]]`: raw (stiffness, damping) or modal (frequency, damping ratio) form.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBranch {
    pub mass_kg: f64,
    pub stiffness_n_per_m: Option<f64>,
    pub damping_n_s_per_m: Option<f64>,
    pub frequency_hz: Option<f64>,
    pub damping_ratio: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFoam {
    #[serde(default)]
    pub name: String,
    pub density_kg_per_m3: f64,
    #[serde(default = "default_density_exponent")]
    pub density_exponent: f64,
    #[serde(default)]
    pub outside_table: RawOutsideTable,
    pub static_curve: RawStaticCurve,
    #[serde(default)]
    pub dynamic: Vec<RawDynamic>,
    /// The continuation law outside the table; fitted to the rows when absent.
    pub continuation: Option<RawContinuation>,
}

/// `[foam.continuation]`: the law of each modulus outside the table (model in
/// `crate::foam::continuation`); a modulus left out is fitted to the rows.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawContinuation {
    pub k: Option<RawModulusLaw>,
    pub c1: Option<RawModulusLaw>,
    pub excess: Option<RawModulusLaw>,
}

/// One modulus's continuation: the pre-strain exponent β and, optionally, a Kraus shape (all
/// three `kraus_*` keys, or none: then the amplitude is held at the table's edge).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawModulusLaw {
    pub pre_strain_exponent: f64,
    pub kraus_critical_amplitude: Option<f64>,
    pub kraus_exponent: Option<f64>,
    pub kraus_plateau_ratio: Option<f64>,
}

fn default_density_exponent() -> f64 {
    crate::foam::DEFAULT_DENSITY_EXPONENT
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RawOutsideTable {
    #[default]
    Extrapolate,
    Error,
    Clamp,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStaticCurve {
    pub strain: Vec<f64>,
    pub stress_pa: Vec<f64>,
}

/// `[[foam.dynamic]]`: fractional Zener constants at one operating point.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDynamic {
    pub pre_strain: f64,
    pub strain_amplitude: f64,
    pub k_pa: f64,
    pub alpha: f64,
    pub b_s_alpha: f64,
    pub c1_pa: f64,
    pub c2_pa_s_alpha: f64,
}

/// `[seat]`: the baseline design every case starts from.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSeat {
    pub thickness_m: Option<f64>,
    pub contact_area_m2: Option<f64>,
    pub plate_mass_kg: f64,
    #[serde(default)]
    pub pre_strain: AutoOr,
    pub strain_amplitude: Option<AutoOr>,
    pub density_kg_per_m3: Option<f64>,
}

/// `[suspension]`: the seat suspension below the plate (any kind with a `[seat]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSuspension {
    pub stiffness_n_per_m: f64,
    #[serde(default)]
    pub damping_n_s_per_m: f64,
    pub travel_m: f64,
    #[serde(default)]
    pub ride_position: RawRidePosition,
    #[serde(default)]
    pub end_stop_stiffness_n_per_m: Option<f64>,
    #[serde(default)]
    pub end_stop_damping_n_s_per_m: f64,
    #[serde(default)]
    pub friction_n: f64,
    pub damper: Option<RawDamper>,
}

/// `ride_position`: `"mid-travel"` or `{ preload_n = … }`.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(untagged)]
pub enum RawRidePosition {
    #[default]
    #[serde(skip)]
    MidTravel,
    Name(String),
    Preload {
        preload_n: f64,
    },
}

/// `damper = { velocity_m_s = [..], force_n = [..] }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDamper {
    pub velocity_m_s: Vec<f64>,
    pub force_n: Vec<f64>,
}

/// `[[case]]`: a named variant of `[seat]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCase {
    pub name: String,
    #[serde(default = "yes")]
    pub cushion: bool,
    pub thickness_m: Option<f64>,
    pub contact_area_m2: Option<f64>,
    pub plate_mass_kg: Option<f64>,
    pub pre_strain: Option<AutoOr>,
    pub strain_amplitude: Option<AutoOr>,
    pub density_kg_per_m3: Option<f64>,
    /// Replaces the study's `[excitation]` for this case.
    pub excitation: Option<RawExcitation>,
    /// Replaces `[simulation] foam_model` for this case (simulate studies).
    pub foam_model: Option<String>,
    /// Replaces the study's `[foam]` for this case (a foam file's path, or a table with `from`;
    /// resolved by [`super::include`]).
    pub foam: Option<RawFoam>,
    /// `false`: this case's plate sits on the floor, without the study's `[suspension]`.
    pub suspension: Option<bool>,
}

fn yes() -> bool {
    true
}

/// `[excitation]`: the floor vibration and how it is weighted (see [`super::excitation`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawExcitation {
    /// "flat" | "EM1".."EM9" | "IT1".."IT4" | "AG1".."AG3" | "road" | "csv" | "record".
    pub spectrum: String,
    /// A label for tables (default: derived from the spectrum).
    pub name: Option<String>,
    pub min_hz: Option<f64>,
    pub max_hz: Option<f64>,
    pub psd_m2_s4_per_hz: Option<f64>,
    pub road_class: Option<String>,
    pub speed_m_per_s: Option<f64>,
    pub path: Option<String>,
    #[serde(default = "default_weighting")]
    pub weighting: String,
    pub rms_ms2: Option<f64>,
    pub rms_kind: Option<RawRmsKind>,
    pub duration_s: Option<f64>,
    pub band_min_hz: Option<f64>,
    pub band_max_hz: Option<f64>,
    /// Gauss–Legendre panels per decade of the integration grid.
    pub panels_per_decade: Option<i64>,
    /// `spectrum = "record"`: the window of Welch's estimate ("hann", "hamming", "rectangular").
    pub welch_window: Option<String>,
    /// `spectrum = "record"`: Welch segment length, s.
    pub welch_segment_s: Option<f64>,
    /// `spectrum = "record"`: overlap of consecutive segments, in [0, 1).
    pub welch_overlap: Option<f64>,
}

fn default_weighting() -> String {
    "Wk".to_owned()
}

/// What `rms_ms2` scales: the plain or the weighted r.m.s. over the integration band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RawRmsKind {
    Unweighted,
    Weighted,
}

/// A number, or the string `"auto"` (derive it).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum AutoOr {
    #[default]
    Auto,
    Value(f64),
}

impl<'de> Deserialize<'de> for AutoOr {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = AutoOr;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or the string \"auto\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<AutoOr, E> {
                Ok(AutoOr::Value(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<AutoOr, E> {
                Ok(AutoOr::Value(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<AutoOr, E> {
                Ok(AutoOr::Value(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<AutoOr, E> {
                if v == "auto" {
                    Ok(AutoOr::Auto)
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(v), &self))
                }
            }
        }
        deserializer.deserialize_any(V)
    }
}

/// A population input: a number (fixed) or `{ distribution = "normal" | "lognormal" | "uniform" |
/// "percentiles", ... }`.
#[derive(Debug, Clone, PartialEq)]
pub enum RawDist {
    Value(f64),
    Table(RawDistTable),
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDistTable {
    pub distribution: String,
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub percent: Option<Vec<f64>>,
    pub value: Option<Vec<f64>>,
}

impl<'de> Deserialize<'de> for RawDist {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawDist;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a table { distribution = \"normal\", mean = .., sd = .. }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawDist, E> {
                Ok(RawDist::Value(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawDist, E> {
                Ok(RawDist::Value(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawDist, E> {
                Ok(RawDist::Value(v as f64))
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<RawDist, A::Error> {
                RawDistTable::deserialize(de::value::MapAccessDeserializer::new(map)).map(RawDist::Table)
            }
        }
        deserializer.deserialize_any(V)
    }
}

/// `[population]`: the occupants a design is judged for.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPopulation {
    pub size: i64,
    /// A CSV of measured subjects, resampled by bootstrap instead of the distributions.
    pub subjects: Option<String>,
    pub body_mass_kg: Option<RawDist>,
    pub seat_load_fraction: Option<RawDist>,
    #[serde(default)]
    pub branch: Vec<RawPopulationBranch>,
    pub correlation: Option<RawCorrelation>,
    pub softening: Option<RawSoftening>,
}

/// `[[population.branch]]`: one body branch in modal form; the mass as a fraction of the seated mass.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPopulationBranch {
    pub mass_fraction: RawDist,
    pub frequency_hz: RawDist,
    pub damping_ratio: RawDist,
}

/// `[population.correlation]`: a Gaussian copula over named inputs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCorrelation {
    pub inputs: Vec<String>,
    pub matrix: Vec<Vec<f64>>,
}

/// `[population.softening]`: body resonances scale as (a / reference_rms_ms2)^exponent.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSoftening {
    #[serde(default = "default_softening_reference")]
    pub reference_rms_ms2: f64,
    #[serde(default = "default_softening_exponent")]
    pub exponent: f64,
}

fn default_softening_reference() -> f64 {
    1.0
}
/// ln(4/6) / ln(2.0/0.25): Fairley & Griffin's 6 → 4 Hz for 0.25 → 2.0 m/s².
pub fn default_softening_exponent() -> f64 {
    (4.0f64 / 6.0).ln() / 8.0f64.ln()
}

/// A design variable: a number (fixed), a list of values, or `{ min, max, levels }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum RawVariable {
    Value(f64),
    List(Vec<f64>),
    Range(RawRange),
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRange {
    pub min: f64,
    pub max: f64,
    pub levels: Option<i64>,
}

/// `[design]`: the design space and how it is sampled.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDesign {
    /// "factorial" (default) | "lhs" | "list".
    pub doe: Option<String>,
    /// Number of Latin-hypercube designs.
    pub samples: Option<i64>,
    pub thickness_m: Option<RawVariable>,
    pub density_kg_per_m3: Option<RawVariable>,
    pub contact_area_m2: Option<RawVariable>,
    pub plate_mass_kg: Option<RawVariable>,
    pub excitation_rms_ms2: Option<RawVariable>,
    pub suspension_stiffness_n_per_m: Option<RawVariable>,
    pub suspension_damping_n_s_per_m: Option<RawVariable>,
    pub suspension_travel_m: Option<RawVariable>,
    /// Foams to choose from (each a foam file's path, or a table with `from`; resolved into the
    /// files' `[foam]` tables by [`super::include`]).
    pub foam: Option<Vec<RawFoam>>,
    #[serde(default)]
    pub point: Vec<RawDesignPoint>,
}

/// `[[design.point]]`: one explicit design (missing keys come from `[seat]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDesignPoint {
    pub name: Option<String>,
    pub thickness_m: Option<f64>,
    pub density_kg_per_m3: Option<f64>,
    pub contact_area_m2: Option<f64>,
    pub plate_mass_kg: Option<f64>,
    pub excitation_rms_ms2: Option<f64>,
    pub suspension_stiffness_n_per_m: Option<f64>,
    pub suspension_damping_n_s_per_m: Option<f64>,
    pub suspension_travel_m: Option<f64>,
    /// One of `[design] foam`'s (its path as written there, or the foam's name).
    pub foam: Option<String>,
}

/// `[constraints]`: limits on derived quantities; a sample that breaks one is infeasible.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConstraints {
    pub max_pre_strain: Option<f64>,
    pub max_static_deflection_m: Option<f64>,
    pub max_strain_amplitude: Option<f64>,
    /// Pareto studies: a design is feasible when at least this share of the population is.
    pub min_feasible_share: Option<f64>,
    /// Per design: at most this share of the population outside the foam's table.
    pub max_extrapolated_share: Option<f64>,
    /// Per design: at most this share of the population clamped to the foam table's edge.
    pub max_clamped_share: Option<f64>,
    /// Per sample: at most this A(8), m/s² (needs `[exposure]`).
    pub max_a8_ms2: Option<f64>,
    /// Per sample: at most this daily VDV, m/s^1.75 (needs `[exposure]` and a `[signal]`).
    pub max_daily_vdv_m_s1_75: Option<f64>,
    /// Per sample, in time (needs a `[signal]`): at most this cushion strain ε0 + ε.
    pub max_cushion_strain: Option<f64>,
    /// Per sample, in time: at most this long lifted off the cushion, s.
    pub max_lift_off_s: Option<f64>,
    /// Per sample, in time: at most this long bottomed out, s.
    pub max_bottoming_s: Option<f64>,
    /// `[[constraints.bound]]`: per design, bounds on a statistic of a per-sample objective.
    #[serde(default)]
    pub bound: Vec<RawBound>,
}

/// `[[constraints.bound]]`: `quantity` (a per-sample objective), `statistic` (default "mean"),
/// and `max`, `min` or both, in the quantity's unit.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBound {
    pub quantity: String,
    pub statistic: Option<String>,
    pub max: Option<f64>,
    pub min: Option<f64>,
}

/// `[monte_carlo]`: evaluation settings.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMonteCarlo {
    /// Samples per block (the unit of parallel work, of Parquet row groups and of checkpoints).
    pub block_size: Option<i64>,
    /// Write samples.parquet (default true).
    pub write_samples: Option<bool>,
}

/// `[[objective]]`: a robust objective of a Pareto search.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObjective {
    /// A per-sample objective (e.g. "peak_apparent_mass_kg") or "foam_mass_kg".
    pub quantity: String,
    /// "mean" (default) | "sd" | "p5" | "p50" | "p95" | "max" | "min".
    pub statistic: Option<String>,
    /// "minimise" (default) | "maximise".
    pub sense: Option<String>,
}

/// `[pareto]`: NSGA-II settings.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPareto {
    pub population: Option<i64>,
    pub generations: Option<i64>,
    pub reference_point: Option<Vec<f64>>,
    pub crossover_probability: Option<f64>,
    pub eta_crossover: Option<f64>,
    pub eta_mutation: Option<f64>,
}

/// `[sensitivity]`: Sobol indices by Saltelli sampling.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSensitivity {
    /// Base samples N (a power of two is best); N·(k + 2) evaluations.
    pub base_samples: Option<i64>,
    /// Bootstrap resamples for the confidence intervals.
    pub bootstrap: Option<i64>,
    /// Confidence level of the intervals.
    pub confidence: Option<f64>,
    /// Inputs: design variables with a range in `[design]` and population inputs, by name;
    /// default: every one that varies.
    pub inputs: Option<Vec<String>>,
}

/// `[identify]`: a lab data set and how to fit it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawIdentify {
    /// The CSV file, relative to the study file.
    pub data: String,
    /// identify-body: number of branches (default 2).
    pub branches: Option<i64>,
    /// Starts of the multi-start search.
    pub starts: Option<i64>,
    /// Iteration budget of each local solve.
    pub max_iterations: Option<i64>,
    /// identify-body: range of the starting branch frequencies, Hz.
    pub start_frequency_min_hz: Option<f64>,
    pub start_frequency_max_hz: Option<f64>,
    /// identify-foam: "per-component" (default) | "relative" | "absolute".
    pub weighting: Option<String>,
    /// identify-foam: "c1" (default; C1 = c1_pa) | "static-curve" (k = tangent of static_curve).
    pub fix: Option<String>,
    pub c1_pa: Option<f64>,
    pub static_curve: Option<RawStaticCurve>,
}

/// `[signal]`: the floor acceleration of a simulate study (see [`super::simulate`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSignal {
    /// "csv" | "spectrum" | "half-sine".
    pub source: String,
    /// A label for tables (default: derived from the source).
    pub name: Option<String>,
    /// csv: the record, relative to the study file; spectrum = "csv": the PSD table.
    pub path: Option<String>,
    pub time_column: Option<String>,
    pub acceleration_column: Option<String>,
    /// Record length of a synthetic signal, s.
    pub duration_s: Option<f64>,
    pub sample_rate_hz: Option<f64>,
    // source = "spectrum": the keys of [excitation].
    pub spectrum: Option<String>,
    pub min_hz: Option<f64>,
    pub max_hz: Option<f64>,
    pub psd_m2_s4_per_hz: Option<f64>,
    pub road_class: Option<String>,
    pub speed_m_per_s: Option<f64>,
    pub rms_ms2: Option<f64>,
    pub rms_kind: Option<RawRmsKind>,
    pub band_min_hz: Option<f64>,
    pub band_max_hz: Option<f64>,
    pub panels_per_decade: Option<i64>,
    // source = "half-sine".
    pub peak_ms2: Option<f64>,
    pub pulse_s: Option<f64>,
    pub period_s: Option<f64>,
    /// A spectrum the shocks are added to (the keys of `[excitation]`).
    pub base: Option<RawExcitation>,
}

/// `[simulation]`: how a simulate study integrates in time.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSimulation {
    /// "linear" | "nonlinear" (default).
    pub foam_model: Option<String>,
    /// Frequency weighting of the metrics (default "Wk").
    pub weighting: Option<String>,
    /// Pre-roll over a periodic signal's own tail, s, or "auto" (10 s for synthetic signals; records
    /// always start from rest).
    pub preroll_s: Option<AutoOr>,
    /// Largest integration step, s (default 0.0005): each sample interval is split into equal
    /// substeps no longer than this.
    pub max_step_s: Option<f64>,
    /// The band over which the foam's mode series matches its fractional law (default 0.5–80 Hz).
    pub modes_min_hz: Option<f64>,
    pub modes_max_hz: Option<f64>,
}

/// `[exposure]`: the daily exposure of the seat's occupant (ISO 2631-1, Directive 2002/44/EC):
/// `hours_per_day` on the seat, or `[[exposure.task]]` rows.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawExposure {
    /// Hours a day on the seat (the study's own vibration), without tasks.
    pub hours_per_day: Option<f64>,
    #[serde(default)]
    pub task: Vec<RawExposureTask>,
}

/// `[[exposure.task]]`: one task of the day: the seat's own vibration, or a measured one.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawExposureTask {
    pub name: String,
    pub hours: f64,
    /// A measured a_w, m/s² (without it the task is the seat under the study's vibration).
    pub weighted_rms_ms2: Option<f64>,
    /// A measured VDV, m/s^1.75, over `vdv_period_s`.
    pub vdv_m_s1_75: Option<f64>,
    pub vdv_period_s: Option<f64>,
    /// The task's own floor input through this seat (frequency domain: its a_w, no VDV).
    pub excitation: Option<RawExcitation>,
    /// Not supported (a task's own time record): refused with a message naming it.
    pub signal: Option<toml::Value>,
}
