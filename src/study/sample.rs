//! One (design, occupant) sample, as every population study evaluates it: monte-carlo designs,
//! pareto candidates and sensitivity rows alike.
//!
//! Per sample:
//! 1. the occupant is drawn from (study seed, sample index) ([`super::population`]); its body's
//!    resonances are softened for the design's excitation magnitude when `[population.softening]`
//!    is given;
//! 2. the operating point is derived, never typed in: seat stress σ0 = λ·m·g / S, pre-strain on the
//!    design's (density-scaled) static curve, foam constants interpolated at (pre-strain,
//!    amplitude), the amplitude given or `"auto"` ([`super::amplitude`]);
//! 3. M(ω) and T(ω) on the study's (coarse) frequency grid by the batch kernel, peaks refined by
//!    Brent's method on the exact Eq. 13 to 1e-5 Hz, so a 256-point grid suffices;
//! 4. under an excitation: a_wS and SEAT on the excitation's own quadrature grid (with amplitude
//!    `"auto"`, from the amplitude iteration's last pass over its nodes);
//! 5. under a `[signal]` (monte-carlo and pareto studies): the sample simulated in time with the
//!    cushion law of `[simulation]` ([`crate::seat::Simulator`], the same code as a simulate study),
//!    its seat acceleration weighted and measured: VDV, MTVV, crest factor, the largest cushion
//!    strain and the time lifted off. Each worker keeps one record's buffers (memory is flat in
//!    the population size), and nothing of the history is written, only these metrics.
//!
//! Every design variable reaches both families of objectives: `excitation_rms_ms2` rescales the
//! `[excitation]` (over its band) and the `[signal]` (over its record) to that unweighted r.m.s.
//! ([`design_signal`]). Under a `[signal]`, `strain_amplitude = "auto"` is the r.m.s. strain of the
//! response to the design's signal itself, from its periodogram lines
//! ([`super::amplitude::SignalLines`]), not of a different `[excitation]`; the frequency-domain
//! objectives are then those of the cushion at that amplitude.
//!
//! The objectives of a sample are [`Objectives`]. Constraints (`[constraints]`) mark a sample
//! `infeasible` with the reason; a numerical failure (non-convergent amplitude, invalid body) marks
//! it `failed`. Each reason has a machine-readable code ([`ReasonCode`], the `reason_code` column)
//! beside its text, and a sample whose operating point was clamped to the foam table's edge
//! (`outside_table = "clamp"`) says so in `clamped`, whatever its status; one whose constants
//! were continued outside the table (`outside_table = "extrapolate"`, the default) says so in
//! `extrapolated`, with its normalised distance from the table in `table_distance`. Statistics per
//! design ([`DesignSummary`]) run over every sample that has objectives (feasible or not), with
//! the feasible, clamped and extrapolated shares beside them. `[constraints]
//! max_extrapolated_share` and `max_clamped_share` bound those shares per design
//! ([`Constraints::share_violation`]): a pareto search counts the excess as a violation, a
//! monte-carlo study flags the design.
//!
//! [`PopulationSetup`] is what the three population kinds share: the population, the constraints,
//! how pre-strain and amplitude are set, and the block size. Every draw depends only on (seed,
//! index), and blocks are reduced in index order, so results are bit-identical for any thread
//! count, order or sharding.

use super::amplitude::{self, AmplitudeScratch, SignalLines};
use super::design::Design;
use super::objectives::{Objectives, PerObjective};
use super::population::{OccupantSample, Population};
use super::{Amplitude, Excitation, PreStrain, RunError, Study};
use crate::algo::stats::ObjectiveStats;
use crate::foam::Foam;
use crate::seat::{Curve, CurveKernel, Cushion, CushionInputs, Response, SeatSystem, resolve_operating_point};
use rayon::prelude::*;

/// Limits on derived quantities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Constraints {
    pub max_pre_strain: Option<f64>,
    pub max_static_deflection_m: Option<f64>,
    pub max_strain_amplitude: Option<f64>,
    /// Per design: at most this share of samples outside the foam table (continued).
    pub max_extrapolated_share: Option<f64>,
    /// Per design: at most this share of samples clamped to the foam table's edge.
    pub max_clamped_share: Option<f64>,
    /// Per sample: at most this daily exposure A(8), m/s² (`[exposure]`).
    pub max_a8_ms2: Option<f64>,
    /// Per sample: at most this daily VDV, m/s^1.75 (`[exposure]` and a `[signal]`).
    pub max_daily_vdv_m_s1_75: Option<f64>,
    /// Per sample, in time (a `[signal]`): at most this cushion strain ε0 + ε (a bottoming margin).
    pub max_cushion_strain: Option<f64>,
    /// Per sample, in time: at most this long lifted off the cushion, s.
    pub max_lift_off_s: Option<f64>,
    /// Per sample, in time: at most this long bottomed out, s.
    pub max_bottoming_s: Option<f64>,
}

/// A bound on a statistic of a per-sample objective over a design's occupants
/// (`[[constraints.bound]]`, e.g. p95 seat VDV ≤ 4 m/s^1.75): a monte-carlo design that breaks it is
/// flagged, a pareto candidate counts the relative excess as a violation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StatisticBound {
    pub objective: super::objectives::Objective,
    pub statistic: super::objectives::Statistic,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl StatisticBound {
    /// The bound's name, e.g. `seat_vdv_m_s1_75_p95 <= 4`.
    pub fn describe(&self) -> String {
        let name = format!("{}_{}", self.objective.column(), self.statistic);
        match (self.min, self.max) {
            (Some(lo), Some(hi)) => format!("{lo} <= {name} <= {hi}"),
            (Some(lo), None) => format!("{name} >= {lo}"),
            (None, Some(hi)) => format!("{name} <= {hi}"),
            (None, None) => name,
        }
    }

    /// The design's value of the statistic.
    pub fn value(&self, summary: &DesignSummary) -> f64 {
        self.statistic.of(&summary.stats[self.objective])
    }

    /// How far the design lies outside the bound, relative to the bound's magnitude (0 inside;
    /// 1 for a value that cannot be computed).
    pub fn violation(&self, summary: &DesignSummary) -> f64 {
        let v = self.value(summary);
        if !v.is_finite() {
            return 1.0;
        }
        let rel = |excess: f64, bound: f64| excess.max(0.0) / bound.abs().max(1e-12);
        self.max.map_or(0.0, |hi| rel(v - hi, hi)) + self.min.map_or(0.0, |lo| rel(lo - v, lo))
    }
}

impl Constraints {
    /// How far a design's shares exceed `max_extrapolated_share` and `max_clamped_share` (0 when
    /// within both, or when neither is set).
    pub fn share_violation(&self, summary: &DesignSummary) -> f64 {
        let excess = |limit: Option<f64>, share: f64| limit.map_or(0.0, |m| (share - m).max(0.0));
        excess(self.max_extrapolated_share, summary.extrapolated_share())
            + excess(self.max_clamped_share, summary.clamped_share())
    }

    /// Add the limits on what a sample's day and time histories show (`max_a8_ms2`,
    /// `max_daily_vdv_m_s1_75`, `max_cushion_strain`, `max_lift_off_s`, `max_bottoming_s`) it
    /// breaks to `broken` and `codes`; an unknown value (NaN) breaks none.
    pub fn measured_broken(&self, obj: &Objectives, broken: &mut Vec<String>, codes: &mut Reasons) {
        if let Some(m) = self.max_a8_ms2.filter(|m| obj.a8_ms2 > *m) {
            broken.push(format!("A(8) {:.4} m/s² > max_a8_ms2 {m}", obj.a8_ms2));
            codes.insert(ReasonCode::A8AboveMax);
        }
        if let Some(m) = self.max_daily_vdv_m_s1_75.filter(|m| obj.daily_vdv_m_s1_75 > *m) {
            broken.push(format!(
                "daily VDV {:.3} m/s^1.75 > max_daily_vdv_m_s1_75 {m}",
                obj.daily_vdv_m_s1_75
            ));
            codes.insert(ReasonCode::DailyVdvAboveMax);
        }
        for (limit, value, what, key, code) in [
            (
                self.max_cushion_strain,
                obj.max_cushion_strain,
                "largest cushion strain",
                "max_cushion_strain",
                ReasonCode::CushionStrainAboveMax,
            ),
            (
                self.max_lift_off_s,
                obj.lift_off_s,
                "lift-off",
                "max_lift_off_s",
                ReasonCode::LiftOffAboveMax,
            ),
            (
                self.max_bottoming_s,
                obj.bottoming_s,
                "bottoming",
                "max_bottoming_s",
                ReasonCode::BottomingAboveMax,
            ),
        ] {
            if let Some(m) = limit.filter(|m| value > *m) {
                let unit = if key.ends_with("_s") { " s" } else { "" };
                broken.push(format!("{what} {value:.4}{unit} > {key} {m}"));
                codes.insert(code);
            }
        }
    }

    /// The share limits a design breaks, in words (empty when it meets them).
    pub fn share_limits_broken(&self, summary: &DesignSummary) -> Vec<String> {
        let mut out = Vec::new();
        for (key, limit, share) in [
            (
                "max_extrapolated_share",
                self.max_extrapolated_share,
                summary.extrapolated_share(),
            ),
            ("max_clamped_share", self.max_clamped_share, summary.clamped_share()),
        ] {
            if let Some(m) = limit.filter(|m| share > *m) {
                out.push(format!("{key} {m}: {:.1} %", 100.0 * share));
            }
        }
        out
    }
}

/// What monte-carlo, pareto and sensitivity studies share: who sits on the seat and how each
/// sample's operating point is set.
#[derive(Debug, Clone, PartialEq)]
pub struct PopulationSetup {
    pub population: Population,
    pub constraints: Constraints,
    pub pre_strain: PreStrain,
    pub strain_amplitude: Amplitude,
    /// Samples per block (the unit of parallel work, of statistics and of checkpoints).
    pub block_size: u64,
    /// The `[signal]` every sample is also simulated under, if any.
    pub time_domain: Option<super::simulate::TimeDomainSetup>,
    /// `[[constraints.bound]]`: bounds on statistics of per-sample objectives per design.
    pub bounds: Vec<StatisticBound>,
}

impl PopulationSetup {
    /// How far a design breaks its per-design limits: the share limits' excess plus each bound's
    /// relative excess (0 when it meets them all).
    pub fn design_violation(&self, summary: &DesignSummary) -> f64 {
        self.constraints.share_violation(summary) + self.bounds.iter().map(|b| b.violation(summary)).sum::<f64>()
    }

    /// The per-design limits a design breaks, in words (empty when it meets them).
    pub fn design_limits_broken(&self, summary: &DesignSummary) -> Vec<String> {
        let mut out = self.constraints.share_limits_broken(summary);
        for b in &self.bounds {
            if b.violation(summary) > 0.0 {
                out.push(format!("{} ({:.4})", b.describe(), b.value(summary)));
            }
        }
        out
    }

    /// Whether the study states any per-design limit (then designs carry `design_limits_broken`).
    pub fn has_design_limits(&self) -> bool {
        self.constraints.max_extrapolated_share.is_some()
            || self.constraints.max_clamped_share.is_some()
            || !self.bounds.is_empty()
    }
}

/// Outcome class of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Status {
    Ok,
    Infeasible,
    Failed,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Infeasible => "infeasible",
            Status::Failed => "failed",
        }
    }
}

/// Why a sample is not plainly feasible, for programs (the `reason_code` column; `reason` holds
/// the text with the numbers). Several constraints may be broken at once: [`Reasons`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReasonCode {
    /// The occupant's drawn traits make no valid body (e.g. mass fractions summing past 1).
    BodyInvalid,
    /// The seat stress lies outside the (density-scaled) static curve: the cushion bottoms out.
    StressOutsideCurve,
    /// The operating point lies outside the dynamic table and `outside_table = "error"`.
    OutsideTable,
    /// The foam data give no admissible constants at the operating point.
    FoamInvalid,
    /// The strain amplitude iteration (`strain_amplitude = "auto"`) did not converge.
    AmplitudeNotConverged,
    /// The cushion or the seat system could not be built from the resolved constants.
    SystemInvalid,
    /// The time-domain simulation of the sample failed.
    TimeDomainFailed,
    /// The frequency response has non-finite values.
    NonFiniteResponse,
    /// `[constraints] max_pre_strain` is exceeded.
    PreStrainAboveMax,
    /// `[constraints] max_static_deflection_m` is exceeded.
    StaticDeflectionAboveMax,
    /// `[constraints] max_strain_amplitude` is exceeded.
    StrainAmplitudeAboveMax,
    /// The suspension cannot carry the sample: the seat rests on an end stop, or its
    /// linearisation failed.
    SuspensionInvalid,
    /// `[constraints] max_a8_ms2` is exceeded (daily exposure A(8)).
    A8AboveMax,
    /// `[constraints] max_daily_vdv_m_s1_75` is exceeded.
    DailyVdvAboveMax,
    /// `[constraints] max_cushion_strain` is exceeded (in time).
    CushionStrainAboveMax,
    /// `[constraints] max_lift_off_s` is exceeded.
    LiftOffAboveMax,
    /// `[constraints] max_bottoming_s` is exceeded.
    BottomingAboveMax,
}

impl ReasonCode {
    /// Every code, in the order [`Reasons`] lists them.
    pub const ALL: [ReasonCode; 17] = [
        ReasonCode::BodyInvalid,
        ReasonCode::StressOutsideCurve,
        ReasonCode::OutsideTable,
        ReasonCode::FoamInvalid,
        ReasonCode::AmplitudeNotConverged,
        ReasonCode::SystemInvalid,
        ReasonCode::TimeDomainFailed,
        ReasonCode::NonFiniteResponse,
        ReasonCode::PreStrainAboveMax,
        ReasonCode::StaticDeflectionAboveMax,
        ReasonCode::StrainAmplitudeAboveMax,
        ReasonCode::SuspensionInvalid,
        ReasonCode::A8AboveMax,
        ReasonCode::DailyVdvAboveMax,
        ReasonCode::CushionStrainAboveMax,
        ReasonCode::LiftOffAboveMax,
        ReasonCode::BottomingAboveMax,
    ];

    /// The name written in `reason_code`.
    pub fn as_str(self) -> &'static str {
        match self {
            ReasonCode::BodyInvalid => "body_invalid",
            ReasonCode::StressOutsideCurve => "stress_outside_curve",
            ReasonCode::OutsideTable => "outside_table",
            ReasonCode::FoamInvalid => "foam_invalid",
            ReasonCode::AmplitudeNotConverged => "amplitude_not_converged",
            ReasonCode::SystemInvalid => "system_invalid",
            ReasonCode::TimeDomainFailed => "time_domain_failed",
            ReasonCode::NonFiniteResponse => "non_finite_response",
            ReasonCode::PreStrainAboveMax => "pre_strain_above_max",
            ReasonCode::StaticDeflectionAboveMax => "static_deflection_above_max",
            ReasonCode::StrainAmplitudeAboveMax => "strain_amplitude_above_max",
            ReasonCode::SuspensionInvalid => "suspension_invalid",
            ReasonCode::A8AboveMax => "a8_above_max",
            ReasonCode::DailyVdvAboveMax => "daily_vdv_above_max",
            ReasonCode::CushionStrainAboveMax => "cushion_strain_above_max",
            ReasonCode::LiftOffAboveMax => "lift_off_above_max",
            ReasonCode::BottomingAboveMax => "bottoming_above_max",
        }
    }

    /// A short phrase for people (summaries' "most common problem").
    pub fn phrase(self) -> &'static str {
        match self {
            ReasonCode::BodyInvalid => "invalid body (drawn traits)",
            ReasonCode::StressOutsideCurve => "seat stress beyond the static curve",
            ReasonCode::OutsideTable => "operating point outside the dynamic table",
            ReasonCode::FoamInvalid => "no admissible foam constants",
            ReasonCode::AmplitudeNotConverged => "strain amplitude did not converge",
            ReasonCode::SystemInvalid => "invalid cushion or seat system",
            ReasonCode::TimeDomainFailed => "time-domain simulation failed",
            ReasonCode::NonFiniteResponse => "non-finite response",
            ReasonCode::PreStrainAboveMax => "pre-strain above max_pre_strain",
            ReasonCode::StaticDeflectionAboveMax => "static deflection above max_static_deflection_m",
            ReasonCode::StrainAmplitudeAboveMax => "strain amplitude above max_strain_amplitude",
            ReasonCode::SuspensionInvalid => "suspension cannot carry the seat",
            ReasonCode::A8AboveMax => "daily exposure A(8) above max_a8_ms2",
            ReasonCode::DailyVdvAboveMax => "daily VDV above max_daily_vdv_m_s1_75",
            ReasonCode::CushionStrainAboveMax => "cushion strain above max_cushion_strain",
            ReasonCode::LiftOffAboveMax => "lift-off above max_lift_off_s",
            ReasonCode::BottomingAboveMax => "bottoming above max_bottoming_s",
        }
    }

    /// The code of a foam error met while resolving the operating point.
    pub fn of_foam(e: &crate::foam::FoamError) -> Self {
        use crate::foam::FoamError;
        match e {
            FoamError::StressOutsideCurve { .. } => ReasonCode::StressOutsideCurve,
            FoamError::OutsideTable { .. } => ReasonCode::OutsideTable,
            _ => ReasonCode::FoamInvalid,
        }
    }
}

/// The reason codes of one sample (none for a plain feasible one): a set, written as the names
/// joined by `+` in [`ReasonCode::ALL`]'s order (`pre_strain_above_max+static_deflection_above_max`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Reasons(u32);

impl Reasons {
    pub fn of(code: ReasonCode) -> Self {
        let mut r = Reasons::default();
        r.insert(code);
        r
    }
    pub fn insert(&mut self, code: ReasonCode) {
        self.0 |= 1 << (code as u32);
    }
    pub fn contains(self, code: ReasonCode) -> bool {
        self.0 & (1 << (code as u32)) != 0
    }
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// The `reason_code` text; `None` for no reason.
    pub fn column_text(self) -> Option<String> {
        (!self.is_empty()).then(|| {
            ReasonCode::ALL
                .iter()
                .filter(|c| self.contains(**c))
                .map(|c| c.as_str())
                .collect::<Vec<_>>()
                .join("+")
        })
    }
    /// The codes' phrases joined by " and " (whole phrases, never cut).
    pub fn phrase(self) -> String {
        ReasonCode::ALL
            .iter()
            .filter(|c| self.contains(**c))
            .map(|c| c.phrase())
            .collect::<Vec<_>>()
            .join(" and ")
    }
    /// Parses [`Reasons::column_text`] (unknown names are ignored).
    pub fn parse(text: &str) -> Self {
        let mut r = Reasons::default();
        for name in text.split('+') {
            if let Some(c) = ReasonCode::ALL.iter().find(|c| c.as_str() == name) {
                r.insert(*c);
            }
        }
        r
    }
}

/// The derived operating point of a sample (NaN where it could not be derived).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SampleOperatingPoint {
    pub seat_stress_pa: f64,
    pub pre_strain: f64,
    pub strain_amplitude: f64,
    pub amplitude_iterations: u32,
    pub k_pa: f64,
    pub alpha: f64,
    pub b_s_alpha: f64,
    pub c1_pa: f64,
    pub c2_pa_s_alpha: f64,
}

impl Default for SampleOperatingPoint {
    fn default() -> Self {
        Self {
            seat_stress_pa: f64::NAN,
            pre_strain: f64::NAN,
            strain_amplitude: f64::NAN,
            amplitude_iterations: 0,
            k_pa: f64::NAN,
            alpha: f64::NAN,
            b_s_alpha: f64::NAN,
            c1_pa: f64::NAN,
            c2_pa_s_alpha: f64::NAN,
        }
    }
}

/// One evaluated (design, occupant) pair (serde: sent between the processes of an MPI run, in a
/// binary encoding that keeps every f64 bit, NaN included).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SampleRow {
    pub design_id: u64,
    pub sample_id: u64,
    pub occupant: OccupantSample,
    /// Factor applied to the drawn branch frequencies (softening; 1 without).
    pub frequency_factor: f64,
    pub operating_point: SampleOperatingPoint,
    /// NaN where not computed.
    pub objectives: Objectives,
    pub status: Status,
    pub reason: Option<String>,
    /// Machine-readable codes of `reason` (empty for a plain feasible sample; a feasible clamped
    /// one has none either: `clamped` says it).
    pub reason_code: Reasons,
    /// The operating point was clamped to the dynamic table's edge (`outside_table = "clamp"`).
    pub clamped: bool,
    /// The operating point was outside the dynamic table and its constants were continued
    /// (`outside_table = "extrapolate"`).
    pub extrapolated: bool,
    /// Normalised distance of the operating point from the table (0 inside, 1 = one table width;
    /// NaN where the operating point was not resolved).
    pub table_distance: f64,
}

/// Statistics of one design.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DesignSummary {
    pub design: Design,
    pub samples: u64,
    pub feasible: u64,
    pub failed: u64,
    /// Samples whose operating point was clamped to the table's edge (absent from checkpoints
    /// written before it was counted).
    #[serde(default)]
    pub clamped: u64,
    /// Samples whose operating point was outside the table, constants continued (absent from
    /// checkpoints written before it was counted).
    #[serde(default)]
    pub extrapolated: u64,
    /// Samples with a daily exposure, and those above each Directive 2002/44/EC value (absent
    /// from checkpoints written before it was counted).
    #[serde(default)]
    pub exposure: super::exposure::ExposureCounts,
    /// Streaming statistics of every objective.
    pub stats: PerObjective<ObjectiveStats>,
    /// The most frequent reason of infeasible or failed samples, with its count.
    pub top_reason: Option<(String, u64)>,
}

impl DesignSummary {
    pub fn new(design: Design) -> Self {
        Self {
            design,
            samples: 0,
            feasible: 0,
            failed: 0,
            clamped: 0,
            extrapolated: 0,
            exposure: Default::default(),
            stats: PerObjective::default(),
            top_reason: None,
        }
    }

    pub fn feasible_share(&self) -> f64 {
        if self.samples == 0 {
            f64::NAN
        } else {
            self.feasible as f64 / self.samples as f64
        }
    }

    /// Share of samples whose operating point was clamped to the table's edge: their foam
    /// constants are the edge's, not measured ones.
    pub fn clamped_share(&self) -> f64 {
        if self.samples == 0 {
            f64::NAN
        } else {
            self.clamped as f64 / self.samples as f64
        }
    }

    /// Share of samples whose operating point was outside the table: their foam constants come
    /// from the continuation law, not from measured rows.
    pub fn extrapolated_share(&self) -> f64 {
        if self.samples == 0 {
            f64::NAN
        } else {
            self.extrapolated as f64 / self.samples as f64
        }
    }

    /// Shares of the samples with a daily exposure above the Directive 2002/44/EC A(8) action and
    /// limit values and the VDV action and limit values
    /// ([`super::exposure::SHARE_COLUMNS`]'s order; NaN where no sample has the quantity).
    pub fn exposure_shares(&self) -> [f64; 4] {
        self.exposure.shares()
    }
}

/// A design with what every one of its samples shares: the (rescaled) excitation and the
/// softening factor.
#[derive(Debug, Clone)]
pub struct DesignContext<'a> {
    pub study: &'a Study,
    pub foam: &'a Foam,
    pub setup: &'a PopulationSetup,
    /// Whether occupants come from the population drawn once for every design (studies of many
    /// designs), rather than drawn per sample (the same values; a cache, not a different law).
    pub shared_draws: bool,
    pub design: Design,
    pub excitation: Option<Excitation>,
    /// The design's suspension (the study's `[suspension]` with the design's stiffness, damping and
    /// travel), if any.
    pub suspension: Option<crate::seat::Suspension>,
    pub frequency_factor: f64,
    /// The `[signal]` this design's samples are simulated under: the study's, rescaled to
    /// `excitation_rms_ms2` when the design sets it ([`design_signal`]).
    pub signal: Option<crate::signal::Signal>,
    /// The lines of [`DesignContext::signal`] that `strain_amplitude = "auto"` is solved on.
    pub signal_lines: Option<SignalLines>,
    /// Start of every sample's amplitude iteration (`"auto"`): the converged amplitude of the
    /// population's median occupant on this design, NaN when there is none. It changes the path
    /// of the iteration, not its answer beyond the tolerance, and it depends on the design alone,
    /// so results stay identical for any thread count, order or sharding.
    pub amplitude_start: f64,
    /// Scratch buffers of finished pieces of [`evaluate_block`], for the next pieces (a scratch
    /// costs a `powf` per grid point and per excitation node to set up, and a block is split into
    /// many pieces).
    scratches: ScratchPool,
}

/// Spare [`Scratch`]es of one design (a clone starts empty).
#[derive(Default)]
struct ScratchPool(std::sync::Mutex<Vec<Scratch>>);

impl Clone for ScratchPool {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl std::fmt::Debug for ScratchPool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ScratchPool")
    }
}

/// A scratch taken from a design's pool, given back when dropped.
struct Pooled<'p> {
    scratch: Option<Scratch>,
    pool: &'p ScratchPool,
}

impl Drop for Pooled<'_> {
    fn drop(&mut self) {
        if let (Some(s), Ok(mut pool)) = (self.scratch.take(), self.pool.0.lock()) {
            pool.push(s);
        }
    }
}

impl<'a> DesignContext<'a> {
    /// Prepare `design` of `study` for samples of `setup` (the study's population); `shared_draws`
    /// as [`DesignContext::shared_draws`] says.
    pub fn new(
        study: &'a Study,
        setup: &'a PopulationSetup,
        design: &Design,
        shared_draws: bool,
    ) -> Result<Self, RunError> {
        let foam = match &design.foam {
            Some(f) if !study.foams.is_empty() => study.foams.get(f.index).ok_or(RunError::NoFoam)?,
            _ => study.foam.as_ref().ok_or(RunError::NoFoam)?,
        };
        let excitation = match (&study.excitation, design.excitation_rms_ms2) {
            (Some(e), Some(a)) => Some(e.rescaled_to_unweighted_rms(a).map_err(|source| RunError::Rescale {
                design: design.name.clone(),
                source,
            })?),
            (e, _) => e.clone(),
        };
        let frequency_factor = match (&setup.population.softening, &excitation) {
            (Some(s), Some(e)) => s.factor(e.unweighted_rms_m_per_s2()),
            _ => 1.0,
        };
        let signal = setup
            .time_domain
            .as_ref()
            .map(|td| design_signal(&td.signal, design))
            .transpose()?;
        let signal_lines = match (setup.strain_amplitude, &setup.time_domain, &signal) {
            (Amplitude::Auto, Some(td), Some(s)) => Some(SignalLines::new(s, td.settings.weighting)),
            _ => None,
        };
        let suspension = study
            .suspension
            .as_ref()
            .map(|s| design.suspension(s))
            .transpose()
            .map_err(|source| RunError::Suspension {
                design: design.name.clone(),
                source,
            })?;
        let mut ctx = Self {
            study,
            foam,
            setup,
            shared_draws,
            design: design.clone(),
            excitation,
            suspension,
            frequency_factor,
            signal,
            signal_lines,
            amplitude_start: f64::NAN,
            scratches: ScratchPool::default(),
        };
        if setup.strain_amplitude == Amplitude::Auto && (ctx.excitation.is_some() || ctx.signal_lines.is_some()) {
            let median = setup.population.median();
            let mut scratch = Scratch::new(&ctx);
            let row = evaluate_occupant(&ctx, 0, median, &mut scratch);
            if row.operating_point.strain_amplitude > 0.0 {
                ctx.amplitude_start = row.operating_point.strain_amplitude;
            }
        }
        Ok(ctx)
    }
}

/// The study's `[signal]` as `design` sees it: rescaled to the design's `excitation_rms_ms2` (its
/// unweighted r.m.s. over the whole record), else as it is. Every time-domain objective then
/// scales with the level as the frequency-domain ones do (exactly, for the linear cushion at a
/// fixed amplitude).
pub fn design_signal(signal: &crate::signal::Signal, design: &Design) -> Result<crate::signal::Signal, RunError> {
    let Some(target) = design.excitation_rms_ms2 else {
        return Ok(signal.clone());
    };
    let rms = signal.rms_m_s2();
    if !(rms.is_finite() && rms > 0.0) {
        return Err(RunError::SignalRescale {
            design: design.name.clone(),
            target,
            rms_m_s2: rms,
        });
    }
    let factor = target / rms;
    let mut scaled = signal.clone();
    scaled.acceleration_m_s2.iter_mut().for_each(|a| *a *= factor);
    scaled.label = format!("{} at {target} m/s² r.m.s.", signal.label);
    scaled.notes.push(format!(
        "scaled by {factor:.6} to the design's excitation_rms_ms2 = {target} m/s² r.m.s."
    ));
    Ok(scaled)
}

/// Per-worker buffers.
pub struct Scratch {
    kernel: CurveKernel,
    /// M and T of the last evaluated sample on the study grid (left empty by a scratch from
    /// [`Scratch::without_curve`]).
    pub curve: Curve,
    keep_curve: bool,
    nodes: Option<AmplitudeScratch>,
    /// The amplitude iteration's buffers on the signal's lines (`"auto"` under a `[signal]`).
    lines: Option<AmplitudeScratch>,
    /// Buffers of the simulation in time, when the study has a `[signal]`.
    time: Option<TimeScratch>,
}

/// One worker's buffers for simulating a sample in time.
struct TimeScratch {
    weighting: crate::iso2631::time::PreparedWeighting,
    seat: Vec<f64>,
    weighted: Vec<f64>,
    spectrum: Vec<num_complex::Complex64>,
}

impl Scratch {
    /// Scratch that keeps each evaluated sample's curve in [`Scratch::curve`].
    pub fn new(ctx: &DesignContext) -> Self {
        Self {
            kernel: CurveKernel::new(ctx.study.grid.clone()),
            curve: Curve::default(),
            keep_curve: true,
            nodes: ctx.excitation.as_ref().map(AmplitudeScratch::new),
            lines: ctx.signal_lines.as_ref().map(AmplitudeScratch::new),
            time: ctx.setup.time_domain.as_ref().and_then(|td| {
                let s = ctx.signal.as_ref().unwrap_or(&td.signal);
                // Checked at load: a signal has samples and a rate the weighting accepts.
                crate::iso2631::time::PreparedWeighting::new(
                    s.acceleration_m_s2.len(),
                    s.sample_rate_hz,
                    td.settings.weighting,
                    s.periodic,
                )
                .ok()
                .map(|weighting| TimeScratch {
                    weighting,
                    seat: Vec::with_capacity(s.acceleration_m_s2.len()),
                    weighted: Vec::new(),
                    spectrum: Vec::new(),
                })
            }),
        }
    }

    /// Scratch for callers that need the objectives only: the grid pass computes |M|² and |T|²
    /// and no curve ([`CurveKernel::magnitudes_sq`]); the objectives are the same bits.
    pub fn without_curve(ctx: &DesignContext) -> Self {
        Self {
            keep_curve: false,
            ..Self::new(ctx)
        }
    }
}

/// Evaluate one occupant on one design.
pub fn evaluate_sample(ctx: &DesignContext, sample_id: u64, scratch: &mut Scratch) -> SampleRow {
    // Studies with many designs (DOE, Pareto) see the same occupants on every design: draw them once.
    let population = &ctx.setup.population;
    let occupant = if ctx.shared_draws {
        population.sample_shared(ctx.study.seed, sample_id)
    } else {
        population.sample(ctx.study.seed, sample_id)
    };
    evaluate_occupant(ctx, sample_id, occupant, scratch)
}

/// Evaluate a given occupant on one design (the curve on the study grid is left in
/// [`Scratch::curve`]), stage by stage: the body, the operating point (`operating_point_stage`),
/// the suspension's mount, the frequency response (`frequency_stage`), the time response
/// (`simulate_in_time`) and the constraints (`constraint_stage`). A stage that fails ends the
/// sample with its status and reason.
pub fn evaluate_occupant(
    ctx: &DesignContext,
    sample_id: u64,
    occupant: OccupantSample,
    scratch: &mut Scratch,
) -> SampleRow {
    let mut row = SampleRow {
        design_id: ctx.design.id,
        sample_id,
        occupant,
        frequency_factor: ctx.frequency_factor,
        operating_point: SampleOperatingPoint::default(),
        objectives: Objectives::NAN,
        status: Status::Ok,
        reason: None,
        reason_code: Reasons::default(),
        clamped: false,
        extrapolated: false,
        table_distance: f64::NAN,
    };
    let body = match row.occupant.body(ctx.frequency_factor) {
        Ok(b) => b,
        Err(why) => return row.fail(Status::Failed, ReasonCode::BodyInvalid, format!("body: {why}")),
    };
    let mount = match &ctx.suspension {
        None => None,
        Some(s) => match amplitude::Mount::new(s, ctx.design.plate_mass_kg, &body) {
            Ok(m) => Some(m),
            Err(e) => {
                return row.fail(
                    Status::Infeasible,
                    ReasonCode::SuspensionInvalid,
                    format!("suspension: {e}"),
                );
            }
        },
    };
    let resolved = match operating_point_stage(ctx, &body, mount.as_ref(), scratch, &mut row) {
        Ok(r) => r,
        Err((status, code, why)) => return row.fail(status, code, why),
    };
    let cop = &resolved.operating_point;
    let cushion = match Cushion::new(ctx.design.thickness_m, ctx.design.contact_area_m2, cop.constants) {
        Ok(c) => c,
        Err(e) => return row.fail(Status::Failed, ReasonCode::SystemInvalid, format!("cushion: {e}")),
    };
    let system = match SeatSystem::new(body, ctx.design.plate_mass_kg, Some(cushion)) {
        Ok(s) => s,
        Err(e) => return row.fail(Status::Failed, ReasonCode::SystemInvalid, format!("seat: {e}")),
    };
    let (mut obj, system) = match frequency_stage(ctx, system, &resolved, mount.as_ref(), scratch) {
        Ok(o) => o,
        Err((code, why)) => return row.fail(Status::Failed, code, why),
    };
    if let (Some(td), Some(ts)) = (&ctx.setup.time_domain, &mut scratch.time)
        && let Err(why) = simulate_in_time(ctx, td, ts, system.body(), &cushion, cop, mount.as_ref(), &mut obj)
    {
        row.objectives = obj;
        return row.fail(
            Status::Failed,
            ReasonCode::TimeDomainFailed,
            format!("time domain: {why}"),
        );
    }
    super::exposure::apply(ctx, &system, &mut obj);
    row.objectives = obj;
    let response_finite = [
        obj.peak_apparent_mass_kg,
        obj.peak_frequency_hz,
        obj.peak_transmissibility,
        obj.peak_transmissibility_frequency_hz,
    ]
    .iter()
    .all(|v| v.is_finite());
    if !response_finite {
        return row.fail(
            Status::Failed,
            ReasonCode::NonFiniteResponse,
            "non-finite response".to_owned(),
        );
    }
    constraint_stage(ctx, cop, row)
}

/// The operating point, as the amplitude iteration (or the table) gives it.
struct ResolvedPoint {
    operating_point: crate::seat::CushionOperatingPoint,
    /// a_wS of the excitation from the amplitude iteration's last pass, when it ran on the
    /// excitation.
    seat_from_amplitude: Option<f64>,
    /// The suspension linearised with the returned cushion (amplitude iteration on a mount).
    suspension: Option<super::suspension::Linearised>,
}

/// Stage 1: the seat stress, pre-strain and foam constants of the sample (amplitude given, or
/// `"auto"` solved), written into `row`'s operating point and table position.
fn operating_point_stage(
    ctx: &DesignContext,
    body: &crate::body::ParallelBody,
    mount: Option<&amplitude::Mount>,
    scratch: &mut Scratch,
    row: &mut SampleRow,
) -> Result<ResolvedPoint, (Status, ReasonCode, String)> {
    let d = &ctx.design;
    let load = row.occupant.seat_load_n();
    row.operating_point.seat_stress_pa = load / d.contact_area_m2;
    let inputs = CushionInputs {
        thickness_m: d.thickness_m,
        contact_area_m2: d.contact_area_m2,
        density_kg_per_m3: d.density_kg_per_m3,
        pre_strain: match ctx.setup.pre_strain {
            PreStrain::Auto => None,
            PreStrain::Given(e) => Some(e),
        },
        strain_amplitude: match ctx.setup.strain_amplitude {
            Amplitude::Given(a) => a,
            Amplitude::Auto => ctx.amplitude_start,
        },
    };
    let resolved = match auto_amplitude_input(ctx, scratch) {
        Some((input, nodes, same_as_excitation)) => amplitude::solve(
            ctx.foam,
            load,
            &inputs,
            ctx.study.outside_table,
            body,
            input,
            nodes,
            mount,
        )
        .map(|s| {
            row.operating_point.amplitude_iterations = s.iterations as u32;
            ResolvedPoint {
                operating_point: s.operating_point,
                seat_from_amplitude: same_as_excitation.then_some(s.seat_weighted_rms_m_per_s2),
                suspension: s.suspension,
            }
        })
        .map_err(|e| match e {
            amplitude::AmplitudeError::Foam(f) => (Status::Infeasible, ReasonCode::of_foam(&f), f.to_string()),
            amplitude::AmplitudeError::Suspension(why) => (
                Status::Failed,
                ReasonCode::SuspensionInvalid,
                format!("suspension: {why}"),
            ),
            other => (Status::Failed, ReasonCode::AmplitudeNotConverged, other.to_string()),
        }),
        _ => resolve_operating_point(ctx.foam, load, &inputs, ctx.study.outside_table)
            .map(|o| ResolvedPoint {
                operating_point: o,
                seat_from_amplitude: None,
                suspension: None,
            })
            .map_err(|e| (Status::Infeasible, ReasonCode::of_foam(&e), e.to_string())),
    };
    let resolved = match resolved {
        Ok(x) => x,
        Err(e) => {
            // The pre-strain may still be known (e.g. amplitude outside the table).
            if let Ok(strain) = ctx
                .foam
                .pre_strain(row.operating_point.seat_stress_pa, d.density_kg_per_m3)
            {
                row.operating_point.pre_strain = strain;
                row.objectives.static_deflection_m = strain * d.thickness_m;
            }
            return Err(e);
        }
    };
    let cop = &resolved.operating_point;
    row.clamped = cop.clamped.is_some();
    row.extrapolated = cop.extrapolated.is_some();
    let table = ctx.foam.table();
    row.table_distance = crate::foam::continuation::table_distance(
        cop.pre_strain,
        cop.strain_amplitude,
        table.pre_strains(),
        table.amplitudes(),
    );
    let k = &cop.constants;
    row.operating_point = SampleOperatingPoint {
        seat_stress_pa: cop.seat_stress_pa,
        pre_strain: cop.pre_strain,
        strain_amplitude: cop.strain_amplitude,
        amplitude_iterations: row.operating_point.amplitude_iterations,
        k_pa: k.k_pa(),
        alpha: k.alpha(),
        b_s_alpha: k.b_s_alpha(),
        c1_pa: k.c1_pa(),
        c2_pa_s_alpha: k.c2_pa_s_alpha(),
    };
    Ok(resolved)
}

/// Stage 2: the frequency response on the study grid (peaks of M and T refined) and, under an
/// excitation, a_wS and SEAT. On a mount the suspension is linearised under the input the
/// amplitude was solved on (else the excitation, else its linear part) for the curve, and under
/// the excitation itself for a_wS. Returns the objectives and the system (on its linearised
/// suspension).
fn frequency_stage(
    ctx: &DesignContext,
    system: SeatSystem<crate::body::ParallelBody>,
    resolved: &ResolvedPoint,
    mount: Option<&amplitude::Mount>,
    scratch: &mut Scratch,
) -> Result<(Objectives, SeatSystem<crate::body::ParallelBody>), (ReasonCode, String)> {
    let cushion = *system.cushion().expect("a population sample has a cushion");
    let suspension_failed = |e: amplitude::AmplitudeError| (ReasonCode::SuspensionInvalid, e.to_string());
    // a_wS under the excitation (on a mount, with the suspension linearised under it).
    let mut seat = None;
    let mut lin = resolved.suspension;
    if let (Some(ex), Some(nodes)) = (&ctx.excitation, &mut scratch.nodes) {
        seat = Some(match (resolved.seat_from_amplitude, mount) {
            (Some(s), _) => s,
            (None, None) => amplitude::strain_and_seat(system.body(), &cushion, ex, nodes).1,
            (None, Some(m)) => {
                let (_, s, l) = amplitude::mounted_strain_and_seat(system.body(), Some(&cushion), m, ex, nodes)
                    .map_err(suspension_failed)?;
                lin = lin.or(Some(l));
                s
            }
        });
    }
    let system = match mount {
        None => system,
        Some(m) => {
            let eq = lin.map_or(m.suspension.linear_part(), |l| l.equivalent);
            system.with_suspension(Some(eq))
        }
    };
    let response = match system.suspension() {
        None if !scratch.keep_curve => {
            let (m_sq, t_sq) = scratch
                .kernel
                .magnitudes_sq(system.body(), system.plate_mass_kg(), &cushion);
            Response::locate_sq(&system, &ctx.study.grid, m_sq, t_sq)
        }
        Some(s) if !scratch.keep_curve => {
            let (m_sq, t_sq) =
                scratch
                    .kernel
                    .suspended_magnitudes_sq(system.body(), system.plate_mass_kg(), &cushion, s);
            Response::locate_sq(&system, &ctx.study.grid, m_sq, t_sq)
        }
        _ => {
            scratch.kernel.evaluate(
                system.body(),
                system.plate_mass_kg(),
                system.cushion(),
                &mut scratch.curve,
            );
            if let Some(s) = system.suspension() {
                scratch.kernel.suspend(s, &mut scratch.curve);
            }
            Response::locate(&system, &ctx.study.grid, &scratch.curve)
        }
    };
    let obj = Objectives {
        peak_apparent_mass_kg: response.apparent_mass.value,
        peak_frequency_hz: response.apparent_mass.frequency_hz,
        peak_transmissibility: response.transmissibility.value,
        peak_transmissibility_frequency_hz: response.transmissibility.frequency_hz,
        seat_weighted_rms_ms2: seat.unwrap_or(f64::NAN),
        seat_value: match (&ctx.excitation, seat) {
            (Some(ex), Some(s)) => s / ex.floor_weighted_rms_m_per_s2(),
            _ => f64::NAN,
        },
        static_deflection_m: resolved.operating_point.static_deflection_m,
        ..Objectives::NAN
    };
    Ok((obj, system))
}

/// Last stage: `[constraints]` on the operating point; where the foam table was left is noted
/// after them (and kept in `clamped` / `extrapolated`).
fn constraint_stage(ctx: &DesignContext, cop: &crate::seat::CushionOperatingPoint, mut row: SampleRow) -> SampleRow {
    let c = &ctx.setup.constraints;
    let mut broken = Vec::new();
    let mut codes = Reasons::default();
    if let Some(m) = c.max_pre_strain.filter(|m| cop.pre_strain > *m) {
        broken.push(format!("pre_strain {:.4} > max_pre_strain {m}", cop.pre_strain));
        codes.insert(ReasonCode::PreStrainAboveMax);
    }
    if let Some(m) = c.max_static_deflection_m.filter(|m| cop.static_deflection_m > *m) {
        broken.push(format!(
            "static deflection {:.4} m > max_static_deflection_m {m}",
            cop.static_deflection_m
        ));
        codes.insert(ReasonCode::StaticDeflectionAboveMax);
    }
    if let Some(m) = c.max_strain_amplitude.filter(|m| cop.strain_amplitude > *m) {
        broken.push(format!(
            "strain amplitude {:.4} > max_strain_amplitude {m}",
            cop.strain_amplitude
        ));
        codes.insert(ReasonCode::StrainAmplitudeAboveMax);
    }
    c.measured_broken(&row.objectives, &mut broken, &mut codes);
    if let Some(why) = &cop.clamped {
        broken.push(format!("clamped: {why}"));
    }
    if let Some(why) = &cop.extrapolated {
        broken.push(format!("extrapolated: {why}"));
    }
    if !codes.is_empty() {
        row.status = Status::Infeasible;
        row.reason = Some(broken.join("; "));
        row.reason_code = codes;
        return row;
    }
    row.reason = broken.pop();
    row
}

impl SampleRow {
    /// The row ended by a stage: its status, one reason code and the reason's text.
    fn fail(mut self, status: Status, code: ReasonCode, why: String) -> SampleRow {
        self.status = status;
        self.reason = Some(why);
        self.reason_code = Reasons::of(code);
        self
    }
}

/// What `strain_amplitude = "auto"` is solved on, with its buffers: the design's signal lines under
/// a `[signal]`, else its excitation (`true`: the excitation, whose a_wS the last pass gives);
/// `None` for a fixed amplitude.
fn auto_amplitude_input<'c, 's>(
    ctx: &'c DesignContext,
    scratch: &'s mut Scratch,
) -> Option<(&'c dyn amplitude::StrainInput, &'s mut AmplitudeScratch, bool)> {
    if ctx.setup.strain_amplitude != Amplitude::Auto {
        return None;
    }
    match (
        &ctx.signal_lines,
        &mut scratch.lines,
        &ctx.excitation,
        &mut scratch.nodes,
    ) {
        (Some(lines), Some(buffers), _, _) => Some((lines, buffers, false)),
        (None, _, Some(ex), Some(buffers)) => Some((ex, buffers, true)),
        _ => None,
    }
}

/// Simulate one sample in time under the study's signal and set its time-domain objectives (on a
/// mount, the plate rides the suspension: its end-stop impacts and largest travel too).
#[allow(clippy::too_many_arguments)] // the stage's inputs, each a different piece of the sample
fn simulate_in_time(
    ctx: &DesignContext,
    td: &super::simulate::TimeDomainSetup,
    ts: &mut TimeScratch,
    body: &crate::body::ParallelBody,
    cushion: &Cushion,
    op: &crate::seat::CushionOperatingPoint,
    mount: Option<&amplitude::Mount>,
    obj: &mut Objectives,
) -> Result<(), String> {
    use crate::seat::{ContactFold, Simulator, SuspensionFold, TransientCushion, TransientSuspension, run_signal};
    let signal = ctx.signal.as_ref().unwrap_or(&td.signal);
    let rate = signal.sample_rate_hz;
    let factor = ctx
        .foam
        .density_factor(op.density_kg_per_m3)
        .map_err(|e| e.to_string())?;
    let curve = crate::foam::SmoothCurve::new(ctx.foam.static_curve(), factor);
    let transient = TransientCushion::new(cushion, op, td.settings.foam_model, curve, td.settings.mode_band);
    let end_strain = transient.end_strain;
    let suspension = mount
        .map(|m| TransientSuspension::new(m.suspension.clone(), m.plate_mass_kg, m.clearances))
        .transpose()
        .map_err(|e| format!("suspension: {e}"))?;
    let suspended = suspension.is_some();
    let mut sim = Simulator::with_suspension(body, Some(transient), suspension, rate, td.settings.substeps(rate));
    // The states are folded as they come (no record of them is kept): the seat acceleration for the
    // weighting, the contact and the stops.
    let dt_s = 1.0 / rate;
    let mut contact = ContactFold::new(dt_s, end_strain);
    let mut stops = SuspensionFold::new(dt_s);
    ts.seat.clear();
    run_signal(&mut sim, &signal.acceleration_m_s2, td.preroll_samples(), |s| {
        ts.seat.push(s.seat_acceleration_m_s2);
        contact.push(&s);
        if suspended {
            stops.push(&s);
        }
    });
    ts.weighting
        .apply(&ts.seat, &mut ts.spectrum, &mut ts.weighted)
        .map_err(|e| e.to_string())?;
    let m = crate::iso2631::time::metrics(&ts.weighted, rate).map_err(|e| e.to_string())?;
    let contact = contact.finish();
    obj.seat_weighted_rms_time_ms2 = m.weighted_rms_ms2;
    obj.seat_vdv_m_s1_75 = m.vdv_m_s1_75;
    obj.seat_mtvv_ms2 = m.mtvv_ms2;
    obj.seat_crest_factor = m.crest_factor;
    obj.max_cushion_strain = contact.max_cushion_strain;
    obj.lift_off_s = contact.lift_off_s;
    obj.bottoming_s = contact.bottoming_s;
    if suspended {
        let stops = stops.finish();
        obj.end_stop_impacts = stops.end_stop_impacts as f64;
        obj.max_suspension_travel_m = stops.max_suspension_travel_m;
    }
    Ok(())
}

/// Evaluate samples `range` of one design in parallel, in index order.
pub fn evaluate_block(ctx: &DesignContext, range: std::ops::Range<u64>) -> Vec<SampleRow> {
    range
        .into_par_iter()
        .map_init(
            || {
                let spare = ctx.scratches.0.lock().ok().and_then(|mut pool| pool.pop());
                Pooled {
                    scratch: Some(spare.unwrap_or_else(|| Scratch::without_curve(ctx))),
                    pool: &ctx.scratches,
                }
            },
            |pooled, i| evaluate_sample(ctx, i, pooled.scratch.as_mut().expect("held until dropped")),
        )
        .collect()
}

/// Fold a block into a design's statistics.
pub fn accumulate(
    summary: &mut DesignSummary,
    rows: &[SampleRow],
    reasons: &mut std::collections::BTreeMap<String, u64>,
) {
    for r in rows {
        summary.samples += 1;
        match r.status {
            Status::Ok => summary.feasible += 1,
            Status::Failed => summary.failed += 1,
            Status::Infeasible => {}
        }
        summary.clamped += u64::from(r.clamped);
        summary.extrapolated += u64::from(r.extrapolated);
        summary.exposure.count(&r.objectives);
        if r.status != Status::Ok
            && let Some(why) = &r.reason
        {
            // Group by the rule, not the number: the reason codes, or for samples read from
            // files without codes, the text up to its first number.
            let key: String = if r.reason_code.is_empty() {
                why.split(|c: char| c.is_ascii_digit())
                    .next()
                    .unwrap_or(why)
                    .trim()
                    .to_owned()
            } else {
                r.reason_code.phrase()
            };
            *reasons.entry(key).or_default() += 1;
        }
    }
    let mut scratch = crate::algo::stats::BucketScratch::default();
    for (objective, s) in summary.stats.iter_mut() {
        s.push_all(rows.iter().map(|r| r.objectives.get(objective)), &mut scratch);
    }
    summary.top_reason = reasons.iter().max_by_key(|(_, n)| **n).map(|(k, n)| (k.clone(), *n));
}

impl super::Checker<'_> {
    /// Check what a population study shares (`[population]`, `[seat]`'s operating-point rules,
    /// `[constraints]`, `[monte_carlo] block_size`); also gives the baseline design of `[seat]`.
    pub(crate) fn population_setup(
        &self,
        raw: &super::spec::RawStudy,
        foam: Option<&Foam>,
        excitation: Option<&Excitation>,
    ) -> Result<(PopulationSetup, super::design::Baseline), super::StudyError> {
        use super::KeyPath;
        use super::spec::AutoOr;
        let root = KeyPath::root();
        let Some(pop) = &raw.population else {
            return Err(self.error(
                &root.key("population"),
                "a monte-carlo study needs a [population] table",
            ));
        };
        let population = self.population(pop, &root.key("population"))?;
        let Some(foam) = foam else {
            return Err(self.error(&root.key("foam"), "a monte-carlo study needs a [foam] table"));
        };
        let Some(seat) = &raw.seat else {
            return Err(self.error(
                &root.key("seat"),
                "a monte-carlo study needs a [seat] table (the baseline design)",
            ));
        };
        let sk = root.key("seat");
        let base = super::design::Baseline {
            thickness_m: seat.thickness_m,
            density_kg_per_m3: seat.density_kg_per_m3.unwrap_or(foam.reference_density_kg_per_m3()),
            contact_area_m2: seat.contact_area_m2,
            plate_mass_kg: seat.plate_mass_kg,
            suspension_stiffness_n_per_m: None,
            suspension_damping_n_s_per_m: None,
            suspension_travel_m: None,
            foams: super::design::FoamChoices::single(foam),
        };
        if population.softening.is_some() && excitation.is_none() {
            return Err(self.error(
                &root.key("population").key("softening"),
                "softens the body with the excitation magnitude, so the study needs an [excitation]",
            ));
        }
        let pre_strain = match seat.pre_strain {
            AutoOr::Auto => PreStrain::Auto,
            AutoOr::Value(v) if v.is_finite() && (0.0..1.0).contains(&v) => PreStrain::Given(v),
            AutoOr::Value(v) => {
                return Err(self.error(&sk.key("pre_strain"), format!("must be in [0, 1) or \"auto\", got {v}")));
            }
        };
        let strain_amplitude = match seat.strain_amplitude {
            None => return Err(self.error(&sk.key("strain_amplitude"), "is required (a number or \"auto\")")),
            Some(AutoOr::Value(v)) => Amplitude::Given(self.positive(&sk.key("strain_amplitude"), v)?),
            Some(AutoOr::Auto) if excitation.is_none() && raw.signal.is_none() => {
                return Err(self.error(
                    &sk.key("strain_amplitude"),
                    "\"auto\" is the r.m.s. strain under the excitation (or the [signal]), so the study needs an \
                     [excitation] or a [signal]",
                ));
            }
            Some(AutoOr::Auto) => Amplitude::Auto,
        };
        let ck = root.key("constraints");
        let rc = raw.constraints.clone().unwrap_or_default();
        let constraints = Constraints {
            max_pre_strain: rc
                .max_pre_strain
                .map(|v| self.positive(&ck.key("max_pre_strain"), v))
                .transpose()?,
            max_static_deflection_m: rc
                .max_static_deflection_m
                .map(|v| self.positive(&ck.key("max_static_deflection_m"), v))
                .transpose()?,
            max_strain_amplitude: rc
                .max_strain_amplitude
                .map(|v| self.positive(&ck.key("max_strain_amplitude"), v))
                .transpose()?,
            max_extrapolated_share: rc
                .max_extrapolated_share
                .map(|v| self.share(&ck.key("max_extrapolated_share"), v))
                .transpose()?,
            max_clamped_share: rc
                .max_clamped_share
                .map(|v| self.share(&ck.key("max_clamped_share"), v))
                .transpose()?,
            max_a8_ms2: rc
                .max_a8_ms2
                .map(|v| self.positive(&ck.key("max_a8_ms2"), v))
                .transpose()?,
            max_daily_vdv_m_s1_75: rc
                .max_daily_vdv_m_s1_75
                .map(|v| self.positive(&ck.key("max_daily_vdv_m_s1_75"), v))
                .transpose()?,
            max_cushion_strain: self.time_limit(raw, &ck, "max_cushion_strain", rc.max_cushion_strain)?,
            max_lift_off_s: self.time_limit(raw, &ck, "max_lift_off_s", rc.max_lift_off_s)?,
            max_bottoming_s: self.time_limit(raw, &ck, "max_bottoming_s", rc.max_bottoming_s)?,
        };
        let bounds = rc
            .bound
            .iter()
            .enumerate()
            .map(|(i, b)| self.bound(raw, &ck.key("bound").index(i), b))
            .collect::<Result<Vec<_>, _>>()?;
        let mk = root.key("monte_carlo");
        let rm = raw.monte_carlo.clone().unwrap_or_default();
        let block_size = rm.block_size.unwrap_or(4096);
        if !(1..=10_000_000).contains(&block_size) {
            return Err(self.error(
                &mk.key("block_size"),
                format!("must be between 1 and 10^7, got {block_size}"),
            ));
        }
        let setup = PopulationSetup {
            population,
            constraints,
            pre_strain,
            strain_amplitude,
            block_size: block_size as u64,
            time_domain: None,
            bounds,
        };
        Ok((setup, base))
    }

    /// A per-sample limit on what the time histories show: positive, and the study needs a
    /// `[signal]` to simulate them.
    fn time_limit(
        &self,
        raw: &super::spec::RawStudy,
        at: &super::KeyPath,
        key: &str,
        value: Option<f64>,
    ) -> Result<Option<f64>, super::StudyError> {
        let Some(v) = value else {
            return Ok(None);
        };
        if raw.signal.is_none() {
            return Err(self.error(
                &at.key(key),
                "bounds what the time histories show, so the study needs a [signal] (every occupant is then simulated in \
                 time)",
            ));
        }
        let v = self.non_negative(&at.key(key), v)?;
        Ok(Some(v))
    }

    /// One `[[constraints.bound]]`, checked against what the study measures.
    fn bound(
        &self,
        raw: &super::spec::RawStudy,
        at: &super::KeyPath,
        b: &super::spec::RawBound,
    ) -> Result<StatisticBound, super::StudyError> {
        use super::objectives::{OBJECTIVE_COLUMNS, Objective, Statistic};
        let objective = Objective::from_column(b.quantity.trim()).ok_or_else(|| {
            self.error(
                &at.key("quantity"),
                format!(
                    "unknown quantity \"{}\"; expected one of {}",
                    b.quantity,
                    OBJECTIVE_COLUMNS.join(", ")
                ),
            )
        })?;
        let needs = if objective.is_time_domain() && raw.signal.is_none() {
            Some("is measured in time under a [signal], and the study has none")
        } else if objective.is_suspension() && raw.suspension.is_none() {
            Some("is the seat suspension's, and the study has no [suspension]")
        } else if matches!(objective, Objective::A8 | Objective::DailyVdv) && raw.exposure.is_none() {
            Some("is the daily exposure of [exposure], and the study has none")
        } else {
            None
        };
        if let Some(why) = needs {
            return Err(self.error(&at.key("quantity"), format!("\"{}\" {why}", b.quantity)));
        }
        let name = b.statistic.as_deref().unwrap_or("mean");
        let statistic = Statistic::parse(name).ok_or_else(|| {
            let known: Vec<&str> = Statistic::ALL.iter().map(|s| s.as_str()).collect();
            self.error(
                &at.key("statistic"),
                format!("unknown statistic \"{name}\"; expected one of {}", known.join(", ")),
            )
        })?;
        let finite = |key: &str, v: Option<f64>| -> Result<Option<f64>, super::StudyError> {
            match v {
                Some(x) if !x.is_finite() => Err(self.error(&at.key(key), format!("must be a finite number, got {x}"))),
                other => Ok(other),
            }
        };
        let (min, max) = (finite("min", b.min)?, finite("max", b.max)?);
        match (min, max) {
            (None, None) => {
                return Err(self.error(at, "needs max, min or both (in the quantity's unit)"));
            }
            (Some(lo), Some(hi)) if lo > hi => {
                return Err(self.error(&at.key("max"), format!("must be at least min ({lo}), got {hi}")));
            }
            _ => {}
        }
        Ok(StatisticBound {
            objective,
            statistic,
            min,
            max,
        })
    }
}
