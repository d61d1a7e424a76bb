//! `kind = "pareto"`: a robust multi-objective search over the design space with NSGA-II
//! ([`crate::algo::nsga2`]).
//!
//! Every candidate design is evaluated on the whole `[population]` (the same occupants for every
//! design of every generation: common random numbers, since a sample depends only on (study seed,
//! index)), and each `[[objective]]` is a statistic of a per-sample quantity over that population
//! (e.g. the p95 of the peak apparent mass, the mean SEAT), or the design's foam mass
//! ρ·h·S (kg). Objectives to maximise are negated inside the search and reported with their sign.
//!
//! Design variables: a `{ min, max }` range is a real variable, a list of values a categorical one
//! (e.g. densities of the foam grades on offer), a number is fixed. Constraints: the per-sample
//! `[constraints]` make samples infeasible; a design is feasible when its feasible share is at
//! least `min_feasible_share` (default 1), and its violation is the shortfall, which NSGA-II's
//! constraint-domination ranks.
//!
//! The hypervolume of the current front (feasible designs) is recorded every generation against
//! `reference_point`, or, when none is given, against a point fixed after the first generation:
//! the worst feasible value of each objective plus 10 % of its range. The whole search state is
//! checkpointed after every generation, so a resumed search ends with the same front.

use super::design::{Baseline, Design, DesignVariable, PerVariable};
use super::objectives::{OBJECTIVE_COLUMNS, Objective, Statistic};
use super::sample::{self, DesignContext, DesignSummary, PopulationSetup};
use super::spec::{RawDesign, RawObjective, RawPareto, RawVariable};
use super::{Checker, KeyPath, RunError, Study, StudyError};
use crate::algo::nsga2::{Evaluation, Nsga2, Nsga2Config, ProblemDims, Variable};
use serde::{Deserialize, Serialize};

/// A design variable of the search.
#[derive(Debug, Clone, PartialEq)]
pub enum SearchVariable {
    Fixed(f64),
    Real { min: f64, max: f64 },
    Choice(Vec<f64>),
}

/// What a search objective measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// A statistic of a per-sample objective over the population.
    Sample(Objective, Statistic),
    /// ρ·h·S, kg (a property of the design).
    FoamMass,
}

/// A robust objective of the search.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchObjective {
    pub quantity: Quantity,
    pub maximise: bool,
}

impl SearchObjective {
    /// Column name, e.g. `peak_apparent_mass_kg_p95`, `foam_mass_kg`.
    pub fn name(&self) -> String {
        match self.quantity {
            Quantity::Sample(o, s) => format!("{}_{s}", o.column()),
            Quantity::FoamMass => "foam_mass_kg".to_owned(),
        }
    }

    /// Its value for a design (signed as reported, not as searched).
    pub fn value(&self, design: &Design, summary: &DesignSummary) -> f64 {
        match self.quantity {
            Quantity::FoamMass => design.density_kg_per_m3 * design.thickness_m * design.contact_area_m2,
            Quantity::Sample(o, s) => s.of(&summary.stats[o]),
        }
    }
}

/// The checked search settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoSpec {
    /// Population, constraints, operating-point rules, block size.
    pub setup: PopulationSetup,
    pub variables: PerVariable<SearchVariable>,
    /// The foams of the designs: with two or more, one more categorical gene (the last).
    pub foams: super::design::FoamChoices,
    pub objectives: Vec<SearchObjective>,
    pub min_feasible_share: f64,
    pub generations: usize,
    pub config: Nsga2Config,
    pub reference_point: Option<Vec<f64>>,
}

impl ParetoSpec {
    /// NSGA-II's variables (fixed ones are not searched).
    pub fn dims(&self) -> ProblemDims {
        let mut variables: Vec<Variable> = self
            .variables
            .iter()
            .filter_map(|(_, v)| match v {
                SearchVariable::Fixed(_) => None,
                SearchVariable::Real { min, max } => Some(Variable::Real { lo: *min, hi: *max }),
                SearchVariable::Choice(xs) => Some(Variable::Categorical { n: xs.len() }),
            })
            .collect();
        if self.foams.varies() {
            variables.push(Variable::Categorical { n: self.foams.len() });
        }
        ProblemDims {
            variables,
            objectives: self.objectives.len(),
        }
    }

    /// The centre of the search space (each range's midpoint, each list's first value): what
    /// `seatopt check` tries before a search.
    pub fn centre_design(&self) -> Design {
        let x: Vec<f64> = self
            .variables
            .iter()
            .filter_map(|(_, v)| match v {
                SearchVariable::Fixed(_) => None,
                SearchVariable::Real { min, max } => Some(0.5 * (min + max)),
                SearchVariable::Choice(_) => Some(0.0),
            })
            .chain(self.foams.varies().then_some(0.0))
            .collect();
        let mut d = self.design(0, &x);
        d.name = "centre of the search space".to_owned();
        d
    }

    /// The design coded by an NSGA-II vector.
    pub fn design(&self, id: u64, x: &[f64]) -> Design {
        let mut it = x.iter();
        let values = PerVariable::from_fn(|variable| match self.variables.get(variable) {
            SearchVariable::Fixed(v) => *v,
            SearchVariable::Real { .. } => *it.next().expect("one value per searched variable"),
            SearchVariable::Choice(xs) => {
                let k = *it.next().expect("one value per searched variable") as usize;
                xs[k.min(xs.len() - 1)]
            }
        });
        let foam = if self.foams.varies() {
            *it.next().expect("the foam's gene") as usize
        } else {
            0
        };
        self.foams
            .apply(Design::from_values(id, format!("candidate {id}"), &values), foam)
    }
}

/// What is checkpointed after every generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParetoState {
    pub optimiser: Nsga2,
    /// The hypervolume reference (searched sign: every objective minimised).
    pub reference_point: Option<Vec<f64>>,
    /// Per generation: (generation, evaluations, feasible share of the population, hypervolume).
    pub generations: Vec<GenerationRow>,
}

/// One row of `generations.parquet`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationRow {
    pub generation: u64,
    pub evaluations: u64,
    #[serde(with = "crate::algo::exact")]
    pub feasible_share: f64,
    pub front_size: u64,
    /// Hypervolume of the population's feasible first front (NaN without a reference point).
    #[serde(with = "crate::algo::exact")]
    pub hypervolume: f64,
    /// Hypervolume of the archive (every feasible non-dominated design so far; never decreases).
    #[serde(with = "crate::algo::exact")]
    pub archive_hypervolume: f64,
}

/// A design's evaluation in a search.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub design: Design,
    pub summary: DesignSummary,
    /// Reported (signed) objective values.
    pub objectives: Vec<f64>,
    pub evaluation: Evaluation,
}

/// Evaluate one candidate on the population.
pub fn evaluate_candidate(study: &Study, spec: &ParetoSpec, id: u64, x: &[f64]) -> Candidate {
    let design = spec.design(id, x);
    let setup = &spec.setup;
    let mut summary = DesignSummary::new(design.clone());
    let evaluation = match DesignContext::new(study, setup, &design, true) {
        Err(_) => Evaluation::failed(spec.objectives.len()),
        Ok(ctx) => {
            let mut reasons = std::collections::BTreeMap::new();
            let mut start = 0;
            while start < setup.population.size {
                let end = (start + setup.block_size).min(setup.population.size);
                let rows = sample::evaluate_block(&ctx, start..end);
                sample::accumulate(&mut summary, &rows, &mut reasons);
                start = end;
            }
            spec.evaluation_of(&design, &summary)
        }
    };
    let objectives = spec.objectives.iter().map(|o| o.value(&design, &summary)).collect();
    Candidate {
        design,
        summary,
        objectives,
        evaluation,
    }
}

/// The set-up of the candidates whose pieces a process evaluated last (a candidate's pieces
/// mostly follow each other on one process), so that a candidate cut into pieces is set up once
/// per process rather than once per piece.
#[derive(Default)]
pub struct CandidateContexts<'a> {
    /// By candidate id and genes (ids alone repeat: the front's and the archive's members are
    /// numbered from 0 each).
    recent: std::sync::Mutex<std::collections::VecDeque<RecentContext<'a>>>,
}

type RecentContext<'a> = ((u64, Vec<u64>), Option<std::sync::Arc<DesignContext<'a>>>);

/// Candidates whose set-up [`CandidateContexts`] keeps.
const RECENT_CANDIDATES: usize = 4;

/// Occupants `occupants` of a candidate's population, evaluated alone (a piece of the candidate
/// for another MPI rank); `None` when the design cannot be set up (the candidate fails). The
/// pieces' rows in order are the rows [`evaluate_candidate`] folds.
pub fn candidate_rows<'a>(
    study: &'a Study,
    spec: &'a ParetoSpec,
    contexts: &CandidateContexts<'a>,
    id: u64,
    x: &[f64],
    occupants: std::ops::Range<u64>,
) -> Option<Vec<sample::SampleRow>> {
    let key = (id, x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>());
    let known = {
        let recent = contexts.recent.lock().unwrap_or_else(|p| p.into_inner());
        recent.iter().find(|(k, _)| *k == key).map(|(_, ctx)| ctx.clone())
    };
    let ctx = match known {
        Some(ctx) => ctx,
        None => {
            let design = spec.design(id, x);
            let ctx = DesignContext::new(study, &spec.setup, &design, true)
                .ok()
                .map(std::sync::Arc::new);
            let mut recent = contexts.recent.lock().unwrap_or_else(|p| p.into_inner());
            if recent.len() == RECENT_CANDIDATES {
                recent.pop_front();
            }
            recent.push_back((key, ctx.clone()));
            ctx
        }
    };
    let ctx = ctx?;
    Some(sample::evaluate_block(&ctx, occupants))
}

/// A candidate from its pieces' rows in order ([`candidate_rows`]; `None` for a piece whose
/// design could not be set up): the candidate [`evaluate_candidate`] gives, bit for bit.
pub fn candidate_from_rows<'r>(
    spec: &ParetoSpec,
    id: u64,
    x: &[f64],
    pieces: impl IntoIterator<Item = Option<&'r [sample::SampleRow]>>,
) -> Candidate {
    let design = spec.design(id, x);
    let mut summary = DesignSummary::new(design.clone());
    let mut reasons = std::collections::BTreeMap::new();
    let mut failed = false;
    for rows in pieces {
        match rows {
            Some(rows) => sample::accumulate(&mut summary, rows, &mut reasons),
            None => failed = true,
        }
    }
    let evaluation = if failed {
        summary = DesignSummary::new(design.clone());
        Evaluation::failed(spec.objectives.len())
    } else {
        spec.evaluation_of(&design, &summary)
    };
    let objectives = spec.objectives.iter().map(|o| o.value(&design, &summary)).collect();
    Candidate {
        design,
        summary,
        objectives,
        evaluation,
    }
}

impl ParetoSpec {
    /// What NSGA-II searches on from a design's statistics: the objectives (maximised ones
    /// negated) and the violation of the constraints (failed when a value is not finite).
    fn evaluation_of(&self, design: &Design, summary: &DesignSummary) -> Evaluation {
        let values: Vec<f64> = self.objectives.iter().map(|o| o.value(design, summary)).collect();
        if values.iter().any(|v| !v.is_finite()) {
            return Evaluation::failed(self.objectives.len());
        }
        Evaluation {
            objectives: self
                .objectives
                .iter()
                .zip(&values)
                .map(|(o, v)| if o.maximise { -v } else { *v })
                .collect(),
            violation: (self.min_feasible_share - summary.feasible_share()).max(0.0)
                + self.setup.design_violation(summary),
        }
    }
}

/// A fresh search state.
pub fn start(study: &Study, spec: &ParetoSpec) -> Result<ParetoState, RunError> {
    let optimiser = Nsga2::new(spec.config.clone(), spec.dims(), study.seed)?;
    Ok(ParetoState {
        optimiser,
        reference_point: spec.reference_point.as_ref().map(|r| {
            r.iter()
                .zip(&spec.objectives)
                .map(|(v, o)| if o.maximise { -v } else { *v })
                .collect()
        }),
        generations: Vec::new(),
    })
}

/// The default reference point from a set of (searched-sign) feasible objective vectors.
fn default_reference(points: &[Vec<f64>], m: usize) -> Option<Vec<f64>> {
    if points.is_empty() {
        return None;
    }
    Some(
        (0..m)
            .map(|j| {
                let lo = points.iter().map(|p| p[j]).fold(f64::INFINITY, f64::min);
                let hi = points.iter().map(|p| p[j]).fold(f64::NEG_INFINITY, f64::max);
                hi + 0.1 * (hi - lo).max(1e-9 * hi.abs().max(1.0))
            })
            .collect(),
    )
}

/// Run one generation: ask, evaluate every candidate (`xs`, ids from `base_id`) with `evaluate`,
/// tell, record. `evaluate` returns what [`evaluate_candidate`] gives for each, in order: on this
/// process's threads or on other processes ([`crate::exec::engine::map_tasks`]).
pub fn step(
    state: &mut ParetoState,
    evaluate: impl FnOnce(u64, &[Vec<f64>]) -> Result<Vec<Evaluation>, RunError>,
) -> Result<(), RunError> {
    let spec_objectives = state.optimiser.dims().objectives;
    let xs = state.optimiser.ask();
    let base_id = state.optimiser.evaluations() as u64;
    let evaluations = evaluate(base_id, &xs)?;
    state.optimiser.tell(evaluations)?;
    let pop = state.optimiser.population();
    let feasible: Vec<Vec<f64>> = pop
        .iter()
        .filter(|p| p.is_feasible())
        .map(|p| p.objectives.clone())
        .collect();
    if state.reference_point.is_none() {
        state.reference_point = default_reference(&feasible, spec_objectives);
    }
    let front: Vec<Vec<f64>> = state
        .optimiser
        .front()
        .into_iter()
        .filter(|p| p.is_feasible())
        .map(|p| p.objectives.clone())
        .collect();
    let archive: Vec<Vec<f64>> = state
        .optimiser
        .archive()
        .iter()
        .filter(|p| p.is_feasible())
        .map(|p| p.objectives.clone())
        .collect();
    let hv = |points: &[Vec<f64>]| match &state.reference_point {
        Some(r) => crate::algo::hypervolume::hypervolume(points, r).unwrap_or(f64::NAN),
        None => f64::NAN,
    };
    let (hypervolume, archive_hypervolume) = (hv(&front), hv(&archive));
    state.generations.push(GenerationRow {
        generation: state.optimiser.generation() as u64,
        evaluations: state.optimiser.evaluations() as u64,
        feasible_share: feasible.len() as f64 / pop.len().max(1) as f64,
        front_size: front.len() as u64,
        hypervolume,
        archive_hypervolume,
    });
    Ok(())
}

impl Checker<'_> {
    /// Check the pareto tables.
    pub(crate) fn pareto(
        &self,
        design: Option<&RawDesign>,
        objectives: &[RawObjective],
        raw: Option<&RawPareto>,
        base: &Baseline,
        min_feasible_share: Option<f64>,
        setup: PopulationSetup,
    ) -> Result<ParetoSpec, StudyError> {
        let root = KeyPath::root();
        let at = root.key("design");
        let Some(design) = design else {
            return Err(self.error(
                &at,
                "a pareto study needs a [design] table with the variables to search",
            ));
        };
        for (key, set) in [("doe", design.doe.is_some()), ("samples", design.samples.is_some())] {
            if set {
                return Err(self.error(
                    &at.key(key),
                    "has no meaning in a pareto study (NSGA-II chooses the designs)",
                ));
            }
        }
        if !design.point.is_empty() {
            return Err(self.error(&at.key("point"), "has no meaning in a pareto study"));
        }
        let fallback = PerVariable {
            thickness_m: base.thickness_m,
            density_kg_per_m3: Some(base.density_kg_per_m3),
            contact_area_m2: base.contact_area_m2,
            plate_mass_kg: Some(base.plate_mass_kg),
            excitation_rms_ms2: None,
            suspension_stiffness_n_per_m: base.suspension_stiffness_n_per_m,
            suspension_damping_n_s_per_m: base.suspension_damping_n_s_per_m,
            suspension_travel_m: base.suspension_travel_m,
        };
        let raws = PerVariable {
            thickness_m: &design.thickness_m,
            density_kg_per_m3: &design.density_kg_per_m3,
            contact_area_m2: &design.contact_area_m2,
            plate_mass_kg: &design.plate_mass_kg,
            excitation_rms_ms2: &design.excitation_rms_ms2,
            suspension_stiffness_n_per_m: &design.suspension_stiffness_n_per_m,
            suspension_damping_n_s_per_m: &design.suspension_damping_n_s_per_m,
            suspension_travel_m: &design.suspension_travel_m,
        };
        let mut vars = PerVariable::from_fn(|_| SearchVariable::Fixed(f64::NAN));
        for variable in DesignVariable::ALL {
            let name = variable.column();
            let key = at.key(name);
            let check = |x: f64| match variable {
                // A cushion may be absent (h = 0) and a plate massless.
                DesignVariable::Thickness | DesignVariable::PlateMass | DesignVariable::SuspensionDamping => {
                    self.non_negative(&key, x)
                }
                _ => self.positive(&key, x),
            };
            if variable.is_suspension() && raws.get(variable).is_some() && fallback.get(variable).is_none() {
                return Err(self.needs_suspension(&key));
            }
            *vars.get_mut(variable) = match raws.get(variable) {
                None => match fallback.get(variable) {
                    Some(v) => SearchVariable::Fixed(*v),
                    None if variable == DesignVariable::ExcitationRms || variable.is_suspension() => {
                        SearchVariable::Fixed(f64::NAN)
                    }
                    None => {
                        return Err(self.error(
                            &root.key("seat").key(name),
                            format!("is required (or give design.{name} a range)"),
                        ));
                    }
                },
                Some(RawVariable::Value(x)) => SearchVariable::Fixed(check(*x)?),
                Some(RawVariable::List(xs)) => {
                    if xs.len() < 2 {
                        return Err(self.error(&key, "a list of choices needs at least two values"));
                    }
                    SearchVariable::Choice(xs.iter().map(|&x| check(x)).collect::<Result<_, _>>()?)
                }
                Some(RawVariable::Range(r)) => {
                    if r.levels.is_some() {
                        return Err(self.error(&key.key("levels"), "has no meaning in a pareto study"));
                    }
                    check(r.min)?;
                    check(r.max)?;
                    if r.max <= r.min {
                        return Err(self.error(&key, format!("max must be above min ({}), got {}", r.min, r.max)));
                    }
                    SearchVariable::Real { min: r.min, max: r.max }
                }
            };
        }
        if vars.iter().all(|(_, v)| matches!(v, SearchVariable::Fixed(_))) && !base.foams.varies() {
            return Err(self.error(
                &at,
                "a pareto study needs at least one variable with a range or a list of choices",
            ));
        }
        let ok = root.key("objective");
        if objectives.len() < 2 {
            return Err(self.error(&ok, "a pareto study needs at least two [[objective]] tables"));
        }
        let has_suspension = base.suspension_stiffness_n_per_m.is_some();
        let mut objs = Vec::new();
        for (i, o) in objectives.iter().enumerate() {
            let k = ok.index(i);
            let objective = if o.quantity == "foam_mass_kg" {
                None
            } else {
                match Objective::from_column(&o.quantity) {
                    Some(objective) if objective.is_time_domain() && setup.time_domain.is_none() => {
                        return Err(self.error(
                            &k.key("quantity"),
                            format!(
                                "\"{}\" is measured in time under a [signal], and the study has none",
                                o.quantity
                            ),
                        ));
                    }
                    Some(objective) if objective.is_suspension() && !has_suspension => {
                        return Err(self.error(
                            &k.key("quantity"),
                            format!(
                                "\"{}\" is the seat suspension's, and the study has no [suspension]",
                                o.quantity
                            ),
                        ));
                    }
                    Some(objective) => Some(objective),
                    None => {
                        return Err(self.error(
                            &k.key("quantity"),
                            format!(
                                "unknown quantity \"{}\"; expected one of {} or foam_mass_kg",
                                o.quantity,
                                OBJECTIVE_COLUMNS.join(", ")
                            ),
                        ));
                    }
                }
            };
            let name = o.statistic.as_deref().unwrap_or("mean");
            let Some(statistic) = Statistic::parse(name) else {
                let known: Vec<&str> = Statistic::ALL.iter().map(|s| s.as_str()).collect();
                return Err(self.error(
                    &k.key("statistic"),
                    format!("unknown statistic \"{name}\"; expected one of {}", known.join(", ")),
                ));
            };
            let quantity = match objective {
                Some(objective) => Quantity::Sample(objective, statistic),
                None => Quantity::FoamMass,
            };
            if quantity == Quantity::FoamMass && o.statistic.is_some() {
                return Err(self.error(
                    &k.key("statistic"),
                    "foam_mass_kg is a property of the design, not a statistic",
                ));
            }
            let maximise = match o.sense.as_deref().unwrap_or("minimise") {
                "minimise" | "minimize" => false,
                "maximise" | "maximize" => true,
                other => {
                    return Err(self.error(
                        &k.key("sense"),
                        format!("must be \"minimise\" or \"maximise\", got \"{other}\""),
                    ));
                }
            };
            objs.push(SearchObjective { quantity, maximise });
        }
        let pk = root.key("pareto");
        let rp = raw.cloned().unwrap_or_default();
        let population = rp.population.unwrap_or(40);
        if !(4..=100_000).contains(&population) || population % 2 != 0 {
            return Err(self.error(
                &pk.key("population"),
                format!("must be an even number from 4 to 100000, got {population}"),
            ));
        }
        let generations = rp.generations.unwrap_or(25);
        if !(1..=1_000_000).contains(&generations) {
            return Err(self.error(
                &pk.key("generations"),
                format!("must be between 1 and 10^6, got {generations}"),
            ));
        }
        if let Some(r) = &rp.reference_point
            && (r.len() != objs.len() || r.iter().any(|v| !v.is_finite()))
        {
            return Err(self.error(
                &pk.key("reference_point"),
                format!("needs one finite value per objective ({})", objs.len()),
            ));
        }
        let mut config = Nsga2Config {
            population_size: population as usize,
            ..Nsga2Config::default()
        };
        if let Some(p) = rp.crossover_probability {
            if !(0.0..=1.0).contains(&p) {
                return Err(self.error(&pk.key("crossover_probability"), format!("must be in [0, 1], got {p}")));
            }
            config.crossover_probability = p;
        }
        if let Some(e) = rp.eta_crossover {
            config.eta_crossover = self.non_negative(&pk.key("eta_crossover"), e)?;
        }
        if let Some(e) = rp.eta_mutation {
            config.eta_mutation = self.non_negative(&pk.key("eta_mutation"), e)?;
        }
        let share = min_feasible_share.unwrap_or(1.0);
        if !(0.0..=1.0).contains(&share) {
            return Err(self.error(
                &root.key("constraints").key("min_feasible_share"),
                format!("must be in [0, 1], got {share}"),
            ));
        }
        Ok(ParetoSpec {
            setup,
            variables: vars,
            foams: base.foams.clone(),
            objectives: objs,
            min_feasible_share: share,
            generations: generations as usize,
            config,
            reference_point: rp.reference_point,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_reference_lies_beyond_every_point() {
        let pts = vec![vec![1.0, 5.0], vec![2.0, 3.0], vec![4.0, 1.0]];
        let r = default_reference(&pts, 2).unwrap();
        assert!((r[0] - 4.3).abs() < 1e-12 && (r[1] - 5.4).abs() < 1e-12);
        assert!(default_reference(&[], 2).is_none());
    }
}
