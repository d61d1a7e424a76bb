//! `kind = "monte-carlo"`: every design × every occupant of the population, in parallel, with
//! robust statistics per design.
//!
//! Per (design, occupant) sample:
//! 1. the occupant is drawn from (study seed, sample index) ([`super::population`]); its body's
//!    resonances are softened for the design's excitation magnitude when `[population.softening]`
//!    is given;
//! 2. the operating point is derived, never typed in: seat stress σ0 = λ·m·g / S, pre-strain on the
//!    design's (density-scaled) static curve, foam constants interpolated at (pre-strain,
//!    amplitude), the amplitude given or `"auto"` ([`super::amplitude`]);
//! 3. M(ω) and T(ω) on the study's (coarse) frequency grid by the batch kernel, peaks refined by
//!    Brent's method on the exact Eq. 13 to 1e-5 Hz, so a 256-point grid suffices;
//! 4. under an excitation: a_wS and SEAT on the excitation's own quadrature grid (with amplitude
//!    `"auto"`, from the amplitude iteration's last pass over its nodes).
//!
//! Objectives per sample: [`OBJECTIVES`]. Constraints (`[constraints]`) mark a sample
//! `infeasible` with the reason; a numerical failure (non-convergent amplitude, invalid body) marks
//! it `failed`. Statistics per design run over every sample that has objectives (feasible or not),
//! with the feasible share beside them.
//!
//! Work is split into blocks of `block_size` samples; a block is evaluated in parallel (rayon) and
//! handed, in order, to a [`SampleSink`] and to the statistics. Since every draw depends only on
//! (seed, index) and blocks are reduced in index order, results are bit-identical for any thread
//! count, and memory is bounded by a few blocks, whatever the sample count.

use super::amplitude::{self, AmplitudeScratch};
use super::design::Design;
use super::population::{OccupantSample, Population};
use crate::algo::stats::ObjectiveStats;
use super::{Amplitude, Excitation, PreStrain, Study};
use crate::foam::Foam;
use crate::seat::{Curve, CurveKernel, Cushion, CushionInputs, Response, SeatSystem, resolve_operating_point};
use rayon::prelude::*;

/// Objectives of every sample, in column order.
pub const OBJECTIVES: [&str; 7] = [
    "peak_apparent_mass_kg",
    "peak_frequency_hz",
    "peak_transmissibility",
    "peak_transmissibility_frequency_hz",
    "seat_weighted_rms_ms2",
    "seat_value",
    "static_deflection_m",
];

/// Limits on derived quantities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Constraints {
    pub max_pre_strain: Option<f64>,
    pub max_static_deflection_m: Option<f64>,
    pub max_strain_amplitude: Option<f64>,
}

/// The monte-carlo part of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloSpec {
    pub population: Population,
    pub designs: Vec<Design>,
    pub constraints: Constraints,
    pub pre_strain: PreStrain,
    pub strain_amplitude: Amplitude,
    pub block_size: u64,
    pub write_samples: bool,
}

/// Outcome class of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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

/// The derived operating point of a sample (NaN where it could not be derived).
#[derive(Debug, Clone, Copy, PartialEq)]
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

/// One evaluated (design, occupant) pair.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRow {
    pub design_id: u64,
    pub sample_id: u64,
    pub occupant: OccupantSample,
    /// Factor applied to the drawn branch frequencies (softening; 1 without).
    pub frequency_factor: f64,
    pub operating_point: SampleOperatingPoint,
    /// In [`OBJECTIVES`] order; NaN when not computed.
    pub objectives: [f64; 7],
    pub status: Status,
    pub reason: Option<String>,
}

/// Receives evaluated blocks in sample order (Parquet writer, progress, ...).
pub trait SampleSink {
    fn block(&mut self, design: &Design, rows: &[SampleRow]) -> Result<(), String>;
}

/// A sink that keeps nothing.
pub struct NoSink;
impl SampleSink for NoSink {
    fn block(&mut self, _: &Design, _: &[SampleRow]) -> Result<(), String> {
        Ok(())
    }
}

/// Statistics of one design.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DesignSummary {
    pub design: Design,
    pub samples: u64,
    pub feasible: u64,
    pub failed: u64,
    /// In [`OBJECTIVES`] order.
    pub stats: Vec<ObjectiveStats>,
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
            stats: vec![ObjectiveStats::default(); OBJECTIVES.len()],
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
}

/// A design with what every one of its samples shares: the (rescaled) excitation and the
/// softening factor.
#[derive(Debug, Clone)]
pub struct DesignContext<'a> {
    pub study: &'a Study,
    pub foam: &'a Foam,
    pub spec: &'a MonteCarloSpec,
    pub design: Design,
    pub excitation: Option<Excitation>,
    pub frequency_factor: f64,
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
    /// Prepare a design of `study` (which must be a monte-carlo study with a foam).
    pub fn new(study: &'a Study, design: &Design) -> Result<Self, String> {
        let spec = study.monte_carlo.as_ref().ok_or("not a monte-carlo study")?;
        let foam = study.foam.as_ref().ok_or("the study has no foam")?;
        let excitation = match (&study.excitation, design.excitation_rms_ms2) {
            (Some(e), Some(a)) => Some(e.rescaled_to_unweighted_rms(a).map_err(|e| e.to_string())?),
            (e, _) => e.clone(),
        };
        let frequency_factor = match (&spec.population.softening, &excitation) {
            (Some(s), Some(e)) => s.factor(e.unweighted_rms_m_per_s2()),
            _ => 1.0,
        };
        let mut ctx = Self {
            study,
            foam,
            spec,
            design: design.clone(),
            excitation,
            frequency_factor,
            amplitude_start: f64::NAN,
            scratches: ScratchPool::default(),
        };
        if let (Amplitude::Auto, Some(_)) = (spec.strain_amplitude, &ctx.excitation) {
            let median = spec.population.median();
            let mut scratch = Scratch::new(&ctx);
            let row = evaluate_occupant(&ctx, 0, median, &mut scratch);
            if row.operating_point.strain_amplitude > 0.0 {
                ctx.amplitude_start = row.operating_point.strain_amplitude;
            }
        }
        Ok(ctx)
    }
}

/// Per-worker buffers.
pub struct Scratch {
    kernel: CurveKernel,
    /// M and T of the last evaluated sample on the study grid (left empty by a scratch from
    /// [`Scratch::without_curve`]).
    pub curve: Curve,
    keep_curve: bool,
    nodes: Option<AmplitudeScratch>,
}

impl Scratch {
    /// Scratch that keeps each evaluated sample's curve in [`Scratch::curve`].
    pub fn new(ctx: &DesignContext) -> Self {
        Self {
            kernel: CurveKernel::new(ctx.study.grid.clone()),
            curve: Curve::default(),
            keep_curve: true,
            nodes: ctx.excitation.as_ref().map(AmplitudeScratch::new),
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
    let population = &ctx.spec.population;
    let occupant = if ctx.spec.designs.len() == 1 {
        population.sample(ctx.study.seed, sample_id)
    } else {
        population.sample_shared(ctx.study.seed, sample_id)
    };
    evaluate_occupant(ctx, sample_id, occupant, scratch)
}

/// Evaluate a given occupant on one design (the curve on the study grid is left in
/// [`Scratch::curve`]).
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
        objectives: [f64::NAN; 7],
        status: Status::Ok,
        reason: None,
    };
    let fail = |mut row: SampleRow, status: Status, why: String| {
        row.status = status;
        row.reason = Some(why);
        row
    };
    let body = match row.occupant.body(ctx.frequency_factor) {
        Ok(b) => b,
        Err(why) => return fail(row, Status::Failed, format!("body: {why}")),
    };
    let d = &ctx.design;
    let load = row.occupant.seat_load_n();
    let op = &mut row.operating_point;
    op.seat_stress_pa = load / d.contact_area_m2;
    let inputs = CushionInputs {
        thickness_m: d.thickness_m,
        contact_area_m2: d.contact_area_m2,
        density_kg_per_m3: d.density_kg_per_m3,
        pre_strain: match ctx.spec.pre_strain {
            PreStrain::Auto => None,
            PreStrain::Given(e) => Some(e),
        },
        strain_amplitude: match ctx.spec.strain_amplitude {
            Amplitude::Given(a) => a,
            Amplitude::Auto => ctx.amplitude_start,
        },
    };
    let resolved = match (ctx.spec.strain_amplitude, &ctx.excitation, &mut scratch.nodes) {
        (Amplitude::Auto, Some(ex), Some(nodes)) => {
            amplitude::solve(ctx.foam, load, &inputs, ctx.study.outside_table, &body, ex, nodes)
                .map(|s| {
                    (
                        s.operating_point,
                        s.iterations as u32,
                        Some(s.seat_weighted_rms_m_per_s2),
                    )
                })
                .map_err(|e| match e {
                    amplitude::AmplitudeError::Foam(f) => (Status::Infeasible, f.to_string()),
                    other => (Status::Failed, other.to_string()),
                })
        }
        _ => resolve_operating_point(ctx.foam, load, &inputs, ctx.study.outside_table)
            .map(|o| (o, 0, None))
            .map_err(|e| (Status::Infeasible, e.to_string())),
    };
    let (cop, iterations, seat_from_amplitude) = match resolved {
        Ok(x) => x,
        Err((status, why)) => {
            // The pre-strain may still be known (e.g. amplitude outside the table).
            if let Ok(e) = ctx.foam.pre_strain(op.seat_stress_pa, d.density_kg_per_m3) {
                op.pre_strain = e;
                row.objectives[6] = e * d.thickness_m;
            }
            return fail(row, status, why);
        }
    };
    let k = &cop.constants;
    *op = SampleOperatingPoint {
        seat_stress_pa: cop.seat_stress_pa,
        pre_strain: cop.pre_strain,
        strain_amplitude: cop.strain_amplitude,
        amplitude_iterations: iterations,
        k_pa: k.k_pa(),
        alpha: k.alpha(),
        b_s_alpha: k.b_s_alpha(),
        c1_pa: k.c1_pa(),
        c2_pa_s_alpha: k.c2_pa_s_alpha(),
    };
    let cushion = match Cushion::new(d.thickness_m, d.contact_area_m2, cop.constants) {
        Ok(c) => c,
        Err(e) => return fail(row, Status::Failed, format!("cushion: {e}")),
    };
    let system = match SeatSystem::new(body, d.plate_mass_kg, Some(cushion)) {
        Ok(s) => s,
        Err(e) => return fail(row, Status::Failed, format!("seat: {e}")),
    };
    let response = match system.cushion() {
        Some(cushion) if !scratch.keep_curve => {
            let (m_sq, t_sq) = scratch
                .kernel
                .magnitudes_sq(system.body(), system.plate_mass_kg(), cushion);
            Response::locate_sq(&system, &ctx.study.grid, m_sq, t_sq)
        }
        _ => {
            scratch.kernel.evaluate(
                system.body(),
                system.plate_mass_kg(),
                system.cushion(),
                &mut scratch.curve,
            );
            Response::locate(&system, &ctx.study.grid, &scratch.curve)
        }
    };
    let mut obj = [
        response.apparent_mass.value,
        response.apparent_mass.frequency_hz,
        response.transmissibility.value,
        response.transmissibility.frequency_hz,
        f64::NAN,
        f64::NAN,
        cop.static_deflection_m,
    ];
    if let (Some(ex), Some(nodes)) = (&ctx.excitation, &mut scratch.nodes) {
        // The amplitude iteration's last pass over the nodes was this very cushion's.
        let seat = match (seat_from_amplitude, system.cushion()) {
            (Some(seat), _) => seat,
            (None, Some(cushion)) => amplitude::strain_and_seat(system.body(), cushion, ex, nodes).1,
            (None, None) => ex.floor_weighted_rms_m_per_s2(),
        };
        obj[4] = seat;
        obj[5] = seat / ex.floor_weighted_rms_m_per_s2();
    }
    row.objectives = obj;
    if obj.iter().take(4).any(|v| !v.is_finite()) {
        return fail(row, Status::Failed, "non-finite response".to_owned());
    }
    let c = &ctx.spec.constraints;
    let mut broken = Vec::new();
    if let Some(m) = c.max_pre_strain.filter(|m| cop.pre_strain > *m) {
        broken.push(format!("pre_strain {:.4} > max_pre_strain {m}", cop.pre_strain));
    }
    if let Some(m) = c.max_static_deflection_m.filter(|m| cop.static_deflection_m > *m) {
        broken.push(format!(
            "static deflection {:.4} m > max_static_deflection_m {m}",
            cop.static_deflection_m
        ));
    }
    if let Some(m) = c.max_strain_amplitude.filter(|m| cop.strain_amplitude > *m) {
        broken.push(format!(
            "strain amplitude {:.4} > max_strain_amplitude {m}",
            cop.strain_amplitude
        ));
    }
    if !broken.is_empty() {
        return fail(row, Status::Infeasible, broken.join("; "));
    }
    // A feasible sample notes where the table was left (an infeasible one names its constraints).
    if let Some(why) = &cop.clamped {
        row.reason = Some(format!("clamped: {why}"));
    }
    row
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
        if r.status != Status::Ok
            && let Some(why) = &r.reason
        {
            // Group by the rule, not the number: cut at the first digit.
            let key: String = why
                .split(|c: char| c.is_ascii_digit())
                .next()
                .unwrap_or(why)
                .trim()
                .to_owned();
            *reasons.entry(key).or_default() += 1;
        }
    }
    let mut scratch = crate::algo::stats::BucketScratch::default();
    for (k, s) in summary.stats.iter_mut().enumerate() {
        s.push_all(rows.iter().map(|r| r.objectives[k]), &mut scratch);
    }
    summary.top_reason = reasons.iter().max_by_key(|(_, n)| **n).map(|(k, n)| (k.clone(), *n));
}

/// One unit of work: samples `start..end` of design `design` (index into the study's designs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Block {
    /// Position in the study's global block order (design-major).
    pub index: u64,
    pub design: usize,
    pub start: u64,
    pub end: u64,
}

/// Every block of a study, in the order a single process evaluates them.
pub fn blocks(spec: &MonteCarloSpec) -> Vec<Block> {
    let mut out = Vec::new();
    for design in 0..spec.designs.len() {
        let mut start = 0;
        while start < spec.population.size {
            let end = (start + spec.block_size).min(spec.population.size);
            out.push(Block {
                index: out.len() as u64,
                design,
                start,
                end,
            });
            start = end;
        }
    }
    out
}

/// The contiguous slice of `total` blocks that shard `shard` of `shards` evaluates: shards in
/// order cover every block once, so their outputs concatenate to the single-process order.
pub fn shard_range(total: u64, shard: u64, shards: u64) -> std::ops::Range<u64> {
    (total * shard / shards)..(total * (shard + 1) / shards)
}

/// Everything needed to continue a monte-carlo run after its last completed block.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MonteCarloProgress {
    /// SHA-256 of the study file this progress belongs to.
    pub study_sha256: String,
    /// `(shard, shards)` of a sharded run.
    pub shard: Option<(u64, u64)>,
    /// The next block to evaluate (global index).
    pub next_block: u64,
    /// Statistics so far, one per design.
    pub summaries: Vec<DesignSummary>,
    /// Counts of infeasible/failed reasons so far, one map per design.
    pub reasons: Vec<std::collections::BTreeMap<String, u64>>,
    /// Bytes of each block's part of samples.parquet so far, in order (what `--resume` continues
    /// the file after; empty when samples are not written).
    pub sample_parts: Vec<u64>,
}

impl MonteCarloProgress {
    /// The state before the first block of `range`.
    pub fn new(study: &Study, shard: Option<(u64, u64)>, first_block: u64) -> Self {
        let spec = study.monte_carlo.as_ref().expect("a monte-carlo study");
        Self {
            study_sha256: study.source.sha256.clone(),
            shard,
            next_block: first_block,
            summaries: spec.designs.iter().cloned().map(DesignSummary::new).collect(),
            reasons: vec![Default::default(); spec.designs.len()],
            sample_parts: Vec::new(),
        }
    }
}

/// The result of a monte-carlo study.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloResult {
    pub designs: Vec<DesignSummary>,
}

/// Run every design × the population; `progress` is called with the number of samples done in
/// each block.
pub fn run(study: &Study, sink: &mut dyn SampleSink, progress: &dyn Fn(u64)) -> Result<MonteCarloResult, String> {
    let spec = study.monte_carlo.as_ref().ok_or("not a monte-carlo study")?;
    let mut out = Vec::with_capacity(spec.designs.len());
    for design in &spec.designs {
        let ctx = DesignContext::new(study, design)?;
        let mut summary = DesignSummary::new(design.clone());
        let mut reasons = std::collections::BTreeMap::new();
        let mut start = 0;
        while start < spec.population.size {
            let end = (start + spec.block_size).min(spec.population.size);
            let rows = evaluate_block(&ctx, start..end);
            accumulate(&mut summary, &rows, &mut reasons);
            sink.block(design, &rows)?;
            progress(end - start);
            start = end;
        }
        out.push(summary);
    }
    Ok(MonteCarloResult { designs: out })
}

impl super::Checker<'_> {
    /// Check the monte-carlo tables of a study.
    pub(crate) fn monte_carlo(
        &self,
        raw: &super::spec::RawStudy,
        foam: Option<&Foam>,
        excitation: Option<&Excitation>,
        seed: u64,
        with_designs: bool,
    ) -> Result<MonteCarloSpec, super::StudyError> {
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
        };
        let designs = if with_designs {
            self.designs(raw.design.as_ref(), &base, seed, excitation.is_some())?
        } else {
            Vec::new()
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
            Some(AutoOr::Auto) if excitation.is_none() => {
                return Err(self.error(
                    &sk.key("strain_amplitude"),
                    "\"auto\" is the r.m.s. strain under the excitation, so the study needs an [excitation]",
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
        };
        let mk = root.key("monte_carlo");
        let rm = raw.monte_carlo.clone().unwrap_or_default();
        let block_size = rm.block_size.unwrap_or(4096);
        if !(1..=10_000_000).contains(&block_size) {
            return Err(self.error(
                &mk.key("block_size"),
                format!("must be between 1 and 10^7, got {block_size}"),
            ));
        }
        Ok(MonteCarloSpec {
            population,
            designs,
            constraints,
            pre_strain,
            strain_amplitude,
            block_size: block_size as u64,
            write_samples: rm.write_samples.unwrap_or(true),
        })
    }
}
