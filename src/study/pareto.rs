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

use super::design::{Baseline, Design, VARIABLES};
use super::montecarlo::{self, DesignContext, DesignSummary, OBJECTIVES};
use crate::algo::nsga2::{Evaluation, Nsga2, Nsga2Config, ProblemDims, Variable};
use super::spec::{RawDesign, RawObjective, RawPareto, RawVariable};
use super::{Checker, KeyPath, Study, StudyError};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A design variable of the search.
#[derive(Debug, Clone, PartialEq)]
pub enum SearchVariable {
    Fixed(f64),
    Real { min: f64, max: f64 },
    Choice(Vec<f64>),
}

/// What an objective measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// Index into [`OBJECTIVES`].
    Sample(usize),
    /// ρ·h·S, kg.
    FoamMass,
}

/// A robust objective.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    pub quantity: Quantity,
    pub statistic: String,
    pub maximise: bool,
}

impl Objective {
    /// Column name, e.g. `peak_apparent_mass_kg_p95`, `foam_mass_kg`.
    pub fn name(&self) -> String {
        match self.quantity {
            Quantity::Sample(i) => format!("{}_{}", OBJECTIVES[i], self.statistic),
            Quantity::FoamMass => "foam_mass_kg".to_owned(),
        }
    }

    /// Its value for a design (signed as reported, not as searched).
    pub fn value(&self, design: &Design, summary: &DesignSummary) -> f64 {
        match self.quantity {
            Quantity::FoamMass => design.density_kg_per_m3 * design.thickness_m * design.contact_area_m2,
            Quantity::Sample(i) => statistic(&summary.stats[i], &self.statistic),
        }
    }
}

/// The named statistic of a streaming summary.
pub fn statistic(s: &crate::algo::stats::ObjectiveStats, name: &str) -> f64 {
    match name {
        "mean" => s.mean(),
        "sd" => s.sd(),
        "min" => s.min(),
        "max" => s.max(),
        "p5" => s.quantile(0.05),
        "p50" => s.quantile(0.5),
        "p95" => s.quantile(0.95),
        _ => f64::NAN,
    }
}

/// Statistics an objective may use.
pub const STATISTICS: [&str; 7] = ["mean", "sd", "p5", "p50", "p95", "max", "min"];

/// The checked search settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoSpec {
    pub variables: [SearchVariable; 5],
    pub objectives: Vec<Objective>,
    pub min_feasible_share: f64,
    pub generations: usize,
    pub config: Nsga2Config,
    pub reference_point: Option<Vec<f64>>,
}

impl ParetoSpec {
    /// NSGA-II's variables (fixed ones are not searched).
    pub fn dims(&self) -> ProblemDims {
        let variables = self
            .variables
            .iter()
            .filter_map(|v| match v {
                SearchVariable::Fixed(_) => None,
                SearchVariable::Real { min, max } => Some(Variable::Real { lo: *min, hi: *max }),
                SearchVariable::Choice(xs) => Some(Variable::Categorical { n: xs.len() }),
            })
            .collect();
        ProblemDims {
            variables,
            objectives: self.objectives.len(),
        }
    }

    /// The design coded by an NSGA-II vector.
    pub fn design(&self, id: u64, x: &[f64]) -> Design {
        let mut it = x.iter();
        let v: Vec<f64> = self
            .variables
            .iter()
            .map(|var| match var {
                SearchVariable::Fixed(v) => *v,
                SearchVariable::Real { .. } => *it.next().expect("one value per searched variable"),
                SearchVariable::Choice(xs) => {
                    let k = *it.next().expect("one value per searched variable") as usize;
                    xs[k.min(xs.len() - 1)]
                }
            })
            .collect();
        Design {
            id,
            name: format!("candidate {id}"),
            thickness_m: v[0],
            density_kg_per_m3: v[1],
            contact_area_m2: v[2],
            plate_mass_kg: v[3],
            excitation_rms_ms2: (!v[4].is_nan()).then_some(v[4]),
        }
    }
}

/// What is checkpointed after every generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParetoState {
    /// SHA-256 of the study file the state belongs to.
    pub study_sha256: String,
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
    pub feasible_share: f64,
    pub front_size: u64,
    /// Hypervolume of the population's feasible first front.
    pub hypervolume: f64,
    /// Hypervolume of the archive (every feasible non-dominated design so far; never decreases).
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
    let mc = study.monte_carlo.as_ref().expect("a pareto study has its population");
    let mut summary = DesignSummary::new(design.clone());
    let m = spec.objectives.len();
    let evaluation = match DesignContext::new(study, &design) {
        Err(_) => Evaluation::failed(m),
        Ok(ctx) => {
            let mut reasons = std::collections::BTreeMap::new();
            let mut start = 0;
            while start < mc.population.size {
                let end = (start + mc.block_size).min(mc.population.size);
                let rows = montecarlo::evaluate_block(&ctx, start..end);
                montecarlo::accumulate(&mut summary, &rows, &mut reasons);
                start = end;
            }
            let values: Vec<f64> = spec.objectives.iter().map(|o| o.value(&design, &summary)).collect();
            if values.iter().any(|v| !v.is_finite()) {
                Evaluation::failed(m)
            } else {
                let searched = spec
                    .objectives
                    .iter()
                    .zip(&values)
                    .map(|(o, v)| if o.maximise { -v } else { *v })
                    .collect();
                Evaluation {
                    objectives: searched,
                    violation: (spec.min_feasible_share - summary.feasible_share()).max(0.0),
                }
            }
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

/// A fresh search state.
pub fn start(study: &Study) -> Result<ParetoState, String> {
    let spec = study.pareto.as_ref().ok_or("not a pareto study")?;
    let optimiser = Nsga2::new(spec.config.clone(), spec.dims(), study.seed).map_err(|e| e.to_string())?;
    Ok(ParetoState {
        study_sha256: study.source.sha256.clone(),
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

/// Run one generation: ask, evaluate every candidate (samples in parallel), tell, record.
pub fn step(study: &Study, state: &mut ParetoState) -> Result<(), String> {
    let spec = study.pareto.as_ref().ok_or("not a pareto study")?;
    let xs = state.optimiser.ask();
    let base_id = state.optimiser.evaluations() as u64;
    // Candidates in parallel, and each candidate's samples in parallel (rayon nests).
    let evaluations: Vec<Evaluation> = xs
        .par_iter()
        .enumerate()
        .map(|(i, x)| evaluate_candidate(study, spec, base_id + i as u64, x).evaluation)
        .collect();
    state.optimiser.tell(evaluations).map_err(|e| e.to_string())?;
    let pop = state.optimiser.population();
    let feasible: Vec<Vec<f64>> = pop
        .iter()
        .filter(|p| p.is_feasible())
        .map(|p| p.objectives.clone())
        .collect();
    if state.reference_point.is_none() {
        state.reference_point = default_reference(&feasible, spec.objectives.len());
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
        let fallback = [
            base.thickness_m,
            Some(base.density_kg_per_m3),
            base.contact_area_m2,
            Some(base.plate_mass_kg),
            None,
        ];
        let raws = [
            &design.thickness_m,
            &design.density_kg_per_m3,
            &design.contact_area_m2,
            &design.plate_mass_kg,
            &design.excitation_rms_ms2,
        ];
        let mut vars = Vec::new();
        for j in 0..5 {
            let key = at.key(VARIABLES[j]);
            let check = |x: f64| {
                if j == 0 || j == 3 {
                    self.non_negative(&key, x)
                } else {
                    self.positive(&key, x)
                }
            };
            vars.push(match raws[j] {
                None => match fallback[j] {
                    Some(v) => SearchVariable::Fixed(v),
                    None if j == 4 => SearchVariable::Fixed(f64::NAN),
                    None => {
                        return Err(self.error(
                            &root.key("seat").key(VARIABLES[j]),
                            format!("is required (or give design.{} a range)", VARIABLES[j]),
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
            });
        }
        if vars.iter().all(|v| matches!(v, SearchVariable::Fixed(_))) {
            return Err(self.error(
                &at,
                "a pareto study needs at least one variable with a range or a list of choices",
            ));
        }
        let ok = root.key("objective");
        if objectives.len() < 2 {
            return Err(self.error(&ok, "a pareto study needs at least two [[objective]] tables"));
        }
        let mut objs = Vec::new();
        for (i, o) in objectives.iter().enumerate() {
            let k = ok.index(i);
            let quantity = if o.quantity == "foam_mass_kg" {
                Quantity::FoamMass
            } else {
                match OBJECTIVES.iter().position(|n| *n == o.quantity) {
                    Some(p) => Quantity::Sample(p),
                    None => {
                        return Err(self.error(
                            &k.key("quantity"),
                            format!(
                                "unknown quantity \"{}\"; expected one of {} or foam_mass_kg",
                                o.quantity,
                                OBJECTIVES.join(", ")
                            ),
                        ));
                    }
                }
            };
            let statistic = o.statistic.clone().unwrap_or_else(|| "mean".to_owned());
            if !STATISTICS.contains(&statistic.as_str()) {
                return Err(self.error(
                    &k.key("statistic"),
                    format!(
                        "unknown statistic \"{statistic}\"; expected one of {}",
                        STATISTICS.join(", ")
                    ),
                ));
            }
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
            objs.push(Objective {
                quantity,
                statistic,
                maximise,
            });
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
            variables: vars.try_into().expect("five variables"),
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
