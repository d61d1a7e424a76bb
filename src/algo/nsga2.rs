//! NSGA-II, the elitist non-dominated sorting genetic algorithm, driven step by step.
//!
//! K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective genetic
//! algorithm: NSGA-II", IEEE Trans. Evol. Comput. 6(2) (2002) 182–197. All objectives are
//! minimised.
//!
//! One generation, population size N:
//!
//! ```text
//!     parents  P_t   (N, ranked by constraint-domination fronts, crowding distance within a front)
//!     Q_t  = mutate(crossover(binary tournaments on (rank ↑, crowding ↓)))     N offspring
//!     R_t  = P_t ∪ Q_t                                                          2N
//!     P_t+1 = best whole fronts of R_t, the last front cut by crowding distance  N
//! ```
//!
//! Constraint-domination (Deb 2002, §V; Deb 2000): with violation v ≥ 0 (0 = feasible), a
//! constraint-dominates b iff a is feasible and b is not; or both are infeasible and v_a < v_b; or
//! both are feasible and a Pareto-dominates b.
//!
//! Variation operators, per variable kind ([`Variable`]):
//! - real, bounds [lo, hi]: simulated binary crossover (SBX; Deb & Agrawal, Complex Systems 9,
//!   1995) in its bounded form, with distribution index η_c, applied to each variable with
//!   probability ½ when a pair is crossed (probability p_c); children are swapped with probability
//!   ½. Polynomial mutation (Deb & Goyal 1996, bounded form) with index η_m, each variable with
//!   probability p_m (default 1/number of variables);
//! - integer, [lo, hi]: the same SBX and polynomial mutation on the relaxed interval
//!   [lo − ½, hi + ½], rounded to the nearest integer and clamped. A mutation that rounds back to
//!   the parent's value moves it one step instead (up or down at random, inwards at a bound), so a
//!   mutation always changes an integer variable;
//! - categorical, n categories (unordered): crossover swaps the two parents' categories with
//!   probability ½ (uniform crossover); mutation replaces the category by a uniformly drawn
//!   different one.
//!
//! Designs are `Vec<f64>` in variable order: reals as they are, integers and categorical indices
//! (0 … n − 1) as exact integral values.
//!
//! Driving it: [`Nsga2::ask`] returns the designs to evaluate (the initial random population first,
//! then offspring), the caller evaluates them (in parallel if it likes) and hands the results back
//! in the same order with [`Nsga2::tell`]. The whole state, random generator included (ChaCha12),
//! is serde-serialisable between any two calls, so a checkpointed run resumes bit for bit. Every
//! `f64` of the state is written exactly whatever the format (as a shortest round-trip decimal
//! string in JSON or TOML: plain serde_json's float parser may be one ulp off, which would change the
//! resumed run). Results never depend on how the caller schedules the evaluations. [`Nsga2::run`]
//! is the convenience loop that evaluates with rayon.
//!
//! Alongside the population the optimiser keeps an archive of every feasible design it has
//! evaluated that no other evaluated design Pareto-dominates (identical designs once). Its size is
//! not bounded: on a continuous front it grows by up to N per generation.
//!
//! Differences from the 2002 paper, none of which changes the algorithm's character: tournament
//! ranks and crowding distances are computed on the selected population P_t+1 itself (the paper
//! reuses those of R_t, which differ only on the cut front); ties in crowding distance are broken by
//! position, and tournament ties by a coin flip.

use super::exact::ExactF64;
use super::hypervolume::{HypervolumeError, crowding_distance, dominates, hypervolume, non_dominated_sort_by};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Largest integer bound: every integer up to 2⁵³ is exact in an `f64`.
const MAX_EXACT_INTEGER: i64 = 1 << 53;

/// One decision variable.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Variable {
    /// A real number in [lo, hi], lo < hi.
    Real { lo: f64, hi: f64 },
    /// An integer in [lo, hi], lo < hi, |lo|, |hi| ≤ 2⁵³.
    Integer { lo: i64, hi: i64 },
    /// One of n ≥ 2 unordered categories, coded 0 … n − 1.
    Categorical { n: usize },
}

/// The shape of a problem: its variables and its number of objectives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProblemDims {
    pub variables: Vec<Variable>,
    pub objectives: usize,
}

/// Algorithm settings. [`Default`]: N = 100, p_c = 0.9, η_c = 15, p_m = 1/number of variables,
/// η_m = 20 (Deb 2002 used η_c = η_m = 20; η_c = 15 is the common later choice).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga2Config {
    /// Population size N: even, ≥ 4.
    pub population_size: usize,
    /// Probability that a parent pair is crossed, in [0, 1].
    pub crossover_probability: f64,
    /// SBX distribution index η_c ≥ 0 (larger: children closer to the parents).
    pub eta_crossover: f64,
    /// Per-variable mutation probability in [0, 1]; `None`: 1/number of variables.
    pub mutation_probability: Option<f64>,
    /// Polynomial-mutation distribution index η_m ≥ 0.
    pub eta_mutation: f64,
    /// Reference point for the hypervolume recorded each generation (one coordinate per objective);
    /// `None`: no hypervolume is recorded.
    pub reference_point: Option<Vec<f64>>,
}

impl Default for Nsga2Config {
    fn default() -> Self {
        Nsga2Config {
            population_size: 100,
            crossover_probability: 0.9,
            eta_crossover: 15.0,
            mutation_probability: None,
            eta_mutation: 20.0,
            reference_point: None,
        }
    }
}

/// The caller's evaluation of one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Objective values (minimised), finite.
    pub objectives: Vec<f64>,
    /// Total constraint violation ≥ 0, finite; 0 means feasible.
    pub violation: f64,
}

impl Evaluation {
    /// A design with no constraints violated.
    pub fn feasible(objectives: Vec<f64>) -> Self {
        Evaluation {
            objectives,
            violation: 0.0,
        }
    }

    /// A design whose evaluation failed (e.g. the model did not converge): zero objectives and the
    /// largest finite violation, so it ranks below every evaluated design and never enters the
    /// archive.
    pub fn failed(objectives: usize) -> Self {
        Evaluation {
            objectives: vec![0.0; objectives],
            violation: f64::MAX,
        }
    }
}

/// An evaluated design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Individual {
    pub design: Vec<f64>,
    pub objectives: Vec<f64>,
    pub violation: f64,
}

impl Individual {
    /// No constraint violated.
    pub fn is_feasible(&self) -> bool {
        self.violation <= 0.0
    }
}

/// What one generation left behind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationRecord {
    /// 1 for the initial population, then 2, 3, …
    pub generation: usize,
    /// Evaluations so far.
    pub evaluations: usize,
    /// Feasible members of the population.
    pub feasible: usize,
    /// Size of the population's feasible non-dominated front.
    pub front_size: usize,
    /// Size of the archive.
    pub archive_size: usize,
    /// Hypervolume of the front at the configured reference point.
    pub front_hypervolume: Option<f64>,
    /// Hypervolume of the archive at the configured reference point.
    pub archive_hypervolume: Option<f64>,
}

/// Why a configuration, a problem or a told batch is rejected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Nsga2Error {
    /// The population size is odd or below 4.
    #[error("population_size must be an even number >= 4, got {0}")]
    PopulationSize(usize),
    /// A probability outside [0, 1].
    #[error("{name} must be in [0, 1], got {value}")]
    Probability { name: &'static str, value: f64 },
    /// A distribution index that is negative or not finite.
    #[error("{name} must be a finite number >= 0, got {value}")]
    DistributionIndex { name: &'static str, value: f64 },
    /// The problem has no variables.
    #[error("the problem needs at least one variable")]
    NoVariables,
    /// The problem has no objectives.
    #[error("the problem needs at least one objective")]
    NoObjectives,
    /// A variable's bounds or category count break a rule.
    #[error("variable {index}: {rule}")]
    InvalidVariable { index: usize, rule: String },
    /// The reference point has the wrong number of coordinates.
    #[error("the reference point has {got} coordinates, the problem has {expected} objectives")]
    ReferenceDimension { expected: usize, got: usize },
    /// A reference-point coordinate is NaN or infinite.
    #[error("reference point coordinate {index} is not finite: {value}")]
    ReferenceNotFinite { index: usize, value: f64 },
    /// `tell` without designs pending from `ask`.
    #[error("tell was called with no designs asked for")]
    NothingAsked,
    /// The batch has a different length than the designs asked for.
    #[error("{expected} designs were asked for, {got} evaluations were told")]
    EvaluationCount { expected: usize, got: usize },
    /// An evaluation has the wrong number of objectives.
    #[error("evaluation {index} has {got} objectives, the problem has {expected}")]
    ObjectiveCount { index: usize, expected: usize, got: usize },
    /// An objective is NaN or infinite (report a failed run with `Evaluation::failed`).
    #[error("evaluation {index}: objective {objective} is not finite: {value}")]
    NonFiniteObjective { index: usize, objective: usize, value: f64 },
    /// A violation that is negative, NaN or infinite.
    #[error("evaluation {index}: the violation must be a finite number >= 0, got {value}")]
    InvalidViolation { index: usize, value: f64 },
}

/// Deb's constraint-domination: feasible beats infeasible, the lower violation wins among
/// infeasible designs, Pareto dominance decides among feasible ones.
pub fn constraint_dominates(a: &Individual, b: &Individual) -> bool {
    match (a.is_feasible(), b.is_feasible()) {
        (true, false) => true,
        (false, true) => false,
        (false, false) => a.violation < b.violation,
        (true, true) => dominates(&a.objectives, &b.objectives),
    }
}

/// The distinct designs among `members` (indices into `pop`): for each design vector (compared
/// bit for bit), the index of its first occurrence and how many of `members` carry it, in order
/// of first occurrence. A population holds copies of a design (a crossover of two equal parents,
/// a choice gene that cannot move); a front counts each design once.
pub fn distinct_designs(pop: &[Individual], members: &[usize]) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::with_capacity(members.len());
    let same = |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    for &i in members {
        match out.iter_mut().find(|(j, _)| same(&pop[*j].design, &pop[i].design)) {
            Some((_, copies)) => *copies += 1,
            None => out.push((i, 1)),
        }
    }
    out
}

/// Fronts of `pop` under constraint-domination, best first.
pub fn constrained_fronts(pop: &[Individual]) -> Vec<Vec<usize>> {
    non_dominated_sort_by(pop.len(), |a, b| constraint_dominates(&pop[a], &pop[b]))
}

/// Crowding distances of `front` (indices into `pop`), in the order of `front`.
fn front_crowding(pop: &[Individual], front: &[usize]) -> Vec<f64> {
    // crowding_distance indexes a slice of objective vectors; build the front's own.
    let objs: Vec<Vec<f64>> = front.iter().map(|&i| pop[i].objectives.clone()).collect();
    let local: Vec<usize> = (0..front.len()).collect();
    crowding_distance(&objs, &local)
}

/// The NSGA-II optimiser state. Serialise it between any two calls to checkpoint a run.
///
/// The serialised form writes every `f64` exactly in any serde format:
/// as its shortest round-trip decimal string in human-readable formats (JSON, TOML), natively in
/// binary ones. Deserialising checks the state's consistency (settings, variable kinds, vector
/// lengths) like [`Nsga2::new`] does.
#[derive(Debug, Clone, PartialEq)]
pub struct Nsga2 {
    config: Nsga2Config,
    dims: ProblemDims,
    mutation_probability: f64,
    rng: ChaCha12Rng,
    generation: usize,
    evaluations: usize,
    population: Vec<Individual>,
    pending: Option<Vec<Vec<f64>>>,
    archive: Vec<Individual>,
    history: Vec<GenerationRecord>,
}

impl Nsga2 {
    /// A checked optimiser for a problem of shape `dims`; `seed` fixes every random draw.
    pub fn new(config: Nsga2Config, dims: ProblemDims, seed: u64) -> Result<Self, Nsga2Error> {
        let n = config.population_size;
        if n < 4 || !n.is_multiple_of(2) {
            return Err(Nsga2Error::PopulationSize(n));
        }
        let probability = |name: &'static str, value: f64| {
            if (0.0..=1.0).contains(&value) {
                Ok(value)
            } else {
                Err(Nsga2Error::Probability { name, value })
            }
        };
        probability("crossover_probability", config.crossover_probability)?;
        for (name, value) in [
            ("eta_crossover", config.eta_crossover),
            ("eta_mutation", config.eta_mutation),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Nsga2Error::DistributionIndex { name, value });
            }
        }
        if dims.variables.is_empty() {
            return Err(Nsga2Error::NoVariables);
        }
        if dims.objectives == 0 {
            return Err(Nsga2Error::NoObjectives);
        }
        for (index, v) in dims.variables.iter().enumerate() {
            let rule = match *v {
                Variable::Real { lo, hi } if !(lo < hi && (hi - lo).is_finite()) => Some(format!(
                    "real bounds must be finite with lo < hi and a finite width, got [{lo}, {hi}]"
                )),
                Variable::Integer { lo, hi } if !(lo < hi && lo >= -MAX_EXACT_INTEGER && hi <= MAX_EXACT_INTEGER) => {
                    Some(format!(
                        "integer bounds must have lo < hi and |bound| <= 2^53, got [{lo}, {hi}]"
                    ))
                }
                Variable::Categorical { n } if n < 2 => Some(format!("needs at least 2 categories, got {n}")),
                _ => None,
            };
            if let Some(rule) = rule {
                return Err(Nsga2Error::InvalidVariable { index, rule });
            }
        }
        let mutation_probability = probability(
            "mutation_probability",
            config.mutation_probability.unwrap_or(1.0 / dims.variables.len() as f64),
        )?;
        if let Some(r) = &config.reference_point {
            if r.len() != dims.objectives {
                return Err(Nsga2Error::ReferenceDimension {
                    expected: dims.objectives,
                    got: r.len(),
                });
            }
            if let Some((index, &value)) = r.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Nsga2Error::ReferenceNotFinite { index, value });
            }
        }
        Ok(Nsga2 {
            config,
            dims,
            mutation_probability,
            rng: ChaCha12Rng::seed_from_u64(seed),
            generation: 0,
            evaluations: 0,
            population: Vec::new(),
            pending: None,
            archive: Vec::new(),
            history: Vec::new(),
        })
    }

    /// The designs to evaluate next: the random initial population first, then N offspring per
    /// generation. Asking again before [`Nsga2::tell`] returns the same designs.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        if let Some(p) = &self.pending {
            return p.clone();
        }
        let designs = if self.population.is_empty() {
            (0..self.config.population_size).map(|_| self.random_design()).collect()
        } else {
            self.offspring()
        };
        self.pending = Some(designs.clone());
        designs
    }

    /// The evaluations of the designs last asked for, in the same order. Completes a generation:
    /// environmental selection, archive update, history record. On an error nothing changes and
    /// the designs stay pending.
    pub fn tell(&mut self, evaluations: Vec<Evaluation>) -> Result<(), Nsga2Error> {
        let Some(pending) = &self.pending else {
            return Err(Nsga2Error::NothingAsked);
        };
        if evaluations.len() != pending.len() {
            return Err(Nsga2Error::EvaluationCount {
                expected: pending.len(),
                got: evaluations.len(),
            });
        }
        for (index, e) in evaluations.iter().enumerate() {
            if e.objectives.len() != self.dims.objectives {
                return Err(Nsga2Error::ObjectiveCount {
                    index,
                    expected: self.dims.objectives,
                    got: e.objectives.len(),
                });
            }
            if let Some((objective, &value)) = e.objectives.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Nsga2Error::NonFiniteObjective {
                    index,
                    objective,
                    value,
                });
            }
            if !(e.violation.is_finite() && e.violation >= 0.0) {
                return Err(Nsga2Error::InvalidViolation {
                    index,
                    value: e.violation,
                });
            }
        }
        let designs = self.pending.take().unwrap_or_default();
        let new: Vec<Individual> = designs
            .into_iter()
            .zip(evaluations)
            .map(|(design, e)| Individual {
                design,
                objectives: e.objectives,
                violation: e.violation,
            })
            .collect();
        self.evaluations += new.len();
        self.update_archive(&new);
        if self.population.is_empty() {
            self.population = new;
        } else {
            let mut combined = std::mem::take(&mut self.population);
            combined.extend(new);
            self.population = self.environmental_selection(combined);
        }
        self.generation += 1;
        self.record();
        Ok(())
    }

    /// Evaluates `generations` further generations with `problem`, in parallel (rayon). The first
    /// generation of a fresh optimiser is the random initial population, so `run(f, 250)` on a new
    /// optimiser costs 250 N evaluations. The result does not depend on the number of threads.
    pub fn run<F>(&mut self, problem: F, generations: usize) -> Result<(), Nsga2Error>
    where
        F: Fn(&[f64]) -> Evaluation + Sync,
    {
        for _ in 0..generations {
            let designs = self.ask();
            let evaluations: Vec<Evaluation> = designs.par_iter().map(|d| problem(d)).collect();
            self.tell(evaluations)?;
        }
        Ok(())
    }

    /// Generations completed (told).
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// Evaluations told so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// The settings.
    pub fn config(&self) -> &Nsga2Config {
        &self.config
    }

    /// The problem's shape.
    pub fn dims(&self) -> &ProblemDims {
        &self.dims
    }

    /// The current population (empty before the first tell).
    pub fn population(&self) -> &[Individual] {
        &self.population
    }

    /// Designs asked for and not yet told.
    pub fn pending(&self) -> Option<&[Vec<f64>]> {
        self.pending.as_deref()
    }

    /// The population's feasible non-dominated designs, each once (empty while no member is
    /// feasible).
    pub fn front(&self) -> Vec<&Individual> {
        let fronts = constrained_fronts(&self.population);
        match fronts.first() {
            Some(f) => distinct_designs(&self.population, f)
                .into_iter()
                .map(|(i, _)| &self.population[i])
                .filter(|i| i.is_feasible())
                .collect(),
            None => Vec::new(),
        }
    }

    /// Every feasible design evaluated so far that no other evaluated design Pareto-dominates,
    /// each design once, in the order found.
    pub fn archive(&self) -> &[Individual] {
        &self.archive
    }

    /// One record per completed generation.
    pub fn history(&self) -> &[GenerationRecord] {
        &self.history
    }

    /// Hypervolume of the current front at `reference`.
    pub fn front_hypervolume(&self, reference: &[f64]) -> Result<f64, HypervolumeError> {
        let objs: Vec<Vec<f64>> = self.front().iter().map(|i| i.objectives.clone()).collect();
        hypervolume(&objs, reference)
    }

    /// Hypervolume of the archive at `reference`.
    pub fn archive_hypervolume(&self, reference: &[f64]) -> Result<f64, HypervolumeError> {
        let objs: Vec<Vec<f64>> = self.archive.iter().map(|i| i.objectives.clone()).collect();
        hypervolume(&objs, reference)
    }

    fn random_design(&mut self) -> Vec<f64> {
        let rng = &mut self.rng;
        self.dims
            .variables
            .iter()
            .map(|v| match *v {
                Variable::Real { lo, hi } => lo + (hi - lo) * rng.random::<f64>(),
                Variable::Integer { lo, hi } => rng.random_range(lo..=hi) as f64,
                Variable::Categorical { n } => rng.random_range(0..n) as f64,
            })
            .collect()
    }

    fn offspring(&mut self) -> Vec<Vec<f64>> {
        let n = self.population.len();
        let mut rank = vec![0usize; n];
        let mut crowding = vec![0.0; n];
        for (r, front) in constrained_fronts(&self.population).iter().enumerate() {
            for (&i, d) in front.iter().zip(front_crowding(&self.population, front)) {
                rank[i] = r;
                crowding[i] = d;
            }
        }
        let mut children = Vec::with_capacity(self.config.population_size);
        while children.len() < self.config.population_size {
            let p1 = self.tournament(&rank, &crowding);
            let p2 = self.tournament(&rank, &crowding);
            let (mut c1, mut c2) = self.crossover(p1, p2);
            self.mutate(&mut c1);
            self.mutate(&mut c2);
            children.push(c1);
            children.push(c2);
        }
        children
    }

    /// Binary tournament between two distinct members: lower rank, then larger crowding distance,
    /// then a coin flip.
    fn tournament(&mut self, rank: &[usize], crowding: &[f64]) -> usize {
        let n = rank.len();
        let a = self.rng.random_range(0..n);
        let mut b = self.rng.random_range(0..n - 1);
        if b >= a {
            b += 1;
        }
        match rank[a].cmp(&rank[b]) {
            std::cmp::Ordering::Less => a,
            std::cmp::Ordering::Greater => b,
            std::cmp::Ordering::Equal => {
                if crowding[a] > crowding[b] {
                    a
                } else if crowding[b] > crowding[a] {
                    b
                } else if self.rng.random_bool(0.5) {
                    a
                } else {
                    b
                }
            }
        }
    }

    fn crossover(&mut self, p1: usize, p2: usize) -> (Vec<f64>, Vec<f64>) {
        let mut c1 = self.population[p1].design.clone();
        let mut c2 = self.population[p2].design.clone();
        if self.rng.random::<f64>() >= self.config.crossover_probability {
            return (c1, c2);
        }
        let eta = self.config.eta_crossover;
        for (v, var) in self.dims.variables.iter().enumerate() {
            if !self.rng.random_bool(0.5) {
                continue;
            }
            match *var {
                Variable::Real { lo, hi } => {
                    (c1[v], c2[v]) = sbx(&mut self.rng, c1[v], c2[v], lo, hi, eta);
                }
                Variable::Integer { lo, hi } => {
                    let (a, b) = sbx(&mut self.rng, c1[v], c2[v], lo as f64 - 0.5, hi as f64 + 0.5, eta);
                    c1[v] = round_into(a, lo, hi);
                    c2[v] = round_into(b, lo, hi);
                }
                Variable::Categorical { .. } => {
                    (c1[v], c2[v]) = (c2[v], c1[v]);
                }
            }
        }
        (c1, c2)
    }

    fn mutate(&mut self, x: &mut [f64]) {
        let eta = self.config.eta_mutation;
        for (v, var) in self.dims.variables.iter().enumerate() {
            if self.rng.random::<f64>() >= self.mutation_probability {
                continue;
            }
            x[v] = match *var {
                Variable::Real { lo, hi } => polynomial_mutation(&mut self.rng, x[v], lo, hi, eta),
                Variable::Integer { lo, hi } => mutate_integer(&mut self.rng, x[v], lo, hi, eta),
                Variable::Categorical { n } => {
                    let current = x[v] as usize;
                    let other = self.rng.random_range(0..n - 1);
                    (if other >= current { other + 1 } else { other }) as f64
                }
            };
        }
    }

    /// P_t+1 from R_t: whole fronts while they fit, then the most widely spaced members of the
    /// front that does not (crowding distance descending, position breaking ties).
    fn environmental_selection(&self, combined: Vec<Individual>) -> Vec<Individual> {
        let n = self.config.population_size;
        let mut chosen: Vec<usize> = Vec::with_capacity(n);
        for front in constrained_fronts(&combined) {
            if chosen.len() + front.len() <= n {
                chosen.extend(&front);
            } else {
                let d = front_crowding(&combined, &front);
                let mut order: Vec<usize> = (0..front.len()).collect();
                order.sort_by(|&a, &b| d[b].total_cmp(&d[a]).then(a.cmp(&b)));
                chosen.extend(order.iter().take(n - chosen.len()).map(|&w| front[w]));
            }
            if chosen.len() == n {
                break;
            }
        }
        let mut slots: Vec<Option<Individual>> = combined.into_iter().map(Some).collect();
        chosen.iter().filter_map(|&i| slots[i].take()).collect()
    }

    fn update_archive(&mut self, new: &[Individual]) {
        for ind in new.iter().filter(|i| i.is_feasible()) {
            let known_or_beaten = self
                .archive
                .iter()
                .any(|a| dominates(&a.objectives, &ind.objectives) || a.design == ind.design);
            if known_or_beaten {
                continue;
            }
            self.archive.retain(|a| !dominates(&ind.objectives, &a.objectives));
            self.archive.push(ind.clone());
        }
    }

    fn record(&mut self) {
        let front = self.front();
        let (front_hypervolume, archive_hypervolume) = match &self.config.reference_point {
            Some(r) => {
                let objs: Vec<Vec<f64>> = front.iter().map(|i| i.objectives.clone()).collect();
                let arch: Vec<Vec<f64>> = self.archive.iter().map(|i| i.objectives.clone()).collect();
                // Objectives are checked finite in tell and the reference point in new.
                (
                    Some(hypervolume(&objs, r).expect("checked objectives and reference point")),
                    Some(hypervolume(&arch, r).expect("checked objectives and reference point")),
                )
            }
            None => (None, None),
        };
        let record = GenerationRecord {
            generation: self.generation,
            evaluations: self.evaluations,
            feasible: self.population.iter().filter(|i| i.is_feasible()).count(),
            front_size: front.len(),
            archive_size: self.archive.len(),
            front_hypervolume,
            archive_hypervolume,
        };
        self.history.push(record);
    }
}

fn exact(v: &[f64]) -> Vec<ExactF64> {
    v.iter().map(|&x| ExactF64(x)).collect()
}

fn plain(v: Vec<ExactF64>) -> Vec<f64> {
    v.into_iter().map(|x| x.0).collect()
}

/// The serialised form of [`Nsga2`]: the same fields with every `f64` as [`ExactF64`].
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Checkpoint {
    population_size: usize,
    crossover_probability: ExactF64,
    eta_crossover: ExactF64,
    configured_mutation_probability: Option<ExactF64>,
    eta_mutation: ExactF64,
    reference_point: Option<Vec<ExactF64>>,
    variables: Vec<CheckpointVariable>,
    objectives: usize,
    mutation_probability: ExactF64,
    rng: ChaCha12Rng,
    generation: usize,
    evaluations: usize,
    population: Vec<CheckpointIndividual>,
    pending: Option<Vec<Vec<ExactF64>>>,
    archive: Vec<CheckpointIndividual>,
    history: Vec<CheckpointRecord>,
}

#[derive(Serialize, Deserialize)]
enum CheckpointVariable {
    Real { lo: ExactF64, hi: ExactF64 },
    Integer { lo: i64, hi: i64 },
    Categorical { n: usize },
}

#[derive(Serialize, Deserialize)]
struct CheckpointIndividual {
    design: Vec<ExactF64>,
    objectives: Vec<ExactF64>,
    violation: ExactF64,
}

#[derive(Serialize, Deserialize)]
struct CheckpointRecord {
    generation: usize,
    evaluations: usize,
    feasible: usize,
    front_size: usize,
    archive_size: usize,
    front_hypervolume: Option<ExactF64>,
    archive_hypervolume: Option<ExactF64>,
}

impl From<&Individual> for CheckpointIndividual {
    fn from(i: &Individual) -> Self {
        CheckpointIndividual {
            design: exact(&i.design),
            objectives: exact(&i.objectives),
            violation: ExactF64(i.violation),
        }
    }
}

impl From<CheckpointIndividual> for Individual {
    fn from(i: CheckpointIndividual) -> Self {
        Individual {
            design: plain(i.design),
            objectives: plain(i.objectives),
            violation: i.violation.0,
        }
    }
}

impl Serialize for Nsga2 {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let c = &self.config;
        Checkpoint {
            population_size: c.population_size,
            crossover_probability: ExactF64(c.crossover_probability),
            eta_crossover: ExactF64(c.eta_crossover),
            configured_mutation_probability: c.mutation_probability.map(ExactF64),
            eta_mutation: ExactF64(c.eta_mutation),
            reference_point: c.reference_point.as_deref().map(exact),
            variables: self
                .dims
                .variables
                .iter()
                .map(|v| match *v {
                    Variable::Real { lo, hi } => CheckpointVariable::Real {
                        lo: ExactF64(lo),
                        hi: ExactF64(hi),
                    },
                    Variable::Integer { lo, hi } => CheckpointVariable::Integer { lo, hi },
                    Variable::Categorical { n } => CheckpointVariable::Categorical { n },
                })
                .collect(),
            objectives: self.dims.objectives,
            mutation_probability: ExactF64(self.mutation_probability),
            rng: self.rng.clone(),
            generation: self.generation,
            evaluations: self.evaluations,
            population: self.population.iter().map(Into::into).collect(),
            pending: self.pending.as_ref().map(|p| p.iter().map(|d| exact(d)).collect()),
            archive: self.archive.iter().map(Into::into).collect(),
            history: self
                .history
                .iter()
                .map(|r| CheckpointRecord {
                    generation: r.generation,
                    evaluations: r.evaluations,
                    feasible: r.feasible,
                    front_size: r.front_size,
                    archive_size: r.archive_size,
                    front_hypervolume: r.front_hypervolume.map(ExactF64),
                    archive_hypervolume: r.archive_hypervolume.map(ExactF64),
                })
                .collect(),
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Nsga2 {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let c = Checkpoint::deserialize(deserializer)?;
        let config = Nsga2Config {
            population_size: c.population_size,
            crossover_probability: c.crossover_probability.0,
            eta_crossover: c.eta_crossover.0,
            mutation_probability: c.configured_mutation_probability.map(|x| x.0),
            eta_mutation: c.eta_mutation.0,
            reference_point: c.reference_point.map(plain),
        };
        let dims = ProblemDims {
            variables: c
                .variables
                .into_iter()
                .map(|v| match v {
                    CheckpointVariable::Real { lo, hi } => Variable::Real { lo: lo.0, hi: hi.0 },
                    CheckpointVariable::Integer { lo, hi } => Variable::Integer { lo, hi },
                    CheckpointVariable::Categorical { n } => Variable::Categorical { n },
                })
                .collect(),
            objectives: c.objectives,
        };
        // The same checks as a fresh optimiser, then the state's own consistency.
        let fresh = Nsga2::new(config, dims, 0).map_err(|e| D::Error::custom(format!("checkpoint: {e}")))?;
        let (n_var, n_obj) = (fresh.dims.variables.len(), fresh.dims.objectives);
        let population: Vec<Individual> = c.population.into_iter().map(Into::into).collect();
        let archive: Vec<Individual> = c.archive.into_iter().map(Into::into).collect();
        let pending: Option<Vec<Vec<f64>>> = c.pending.map(|p| p.into_iter().map(plain).collect());
        let bad_individual = population
            .iter()
            .chain(&archive)
            .any(|i| i.design.len() != n_var || i.objectives.len() != n_obj);
        let bad_pending = pending.iter().flatten().any(|d| d.len() != n_var);
        let p = c.mutation_probability.0;
        if bad_individual || bad_pending || population.len() > fresh.config.population_size || !(0.0..=1.0).contains(&p)
        {
            return Err(D::Error::custom(
                "checkpoint: the population, archive or pending designs do not fit the problem",
            ));
        }
        Ok(Nsga2 {
            mutation_probability: p,
            rng: c.rng,
            generation: c.generation,
            evaluations: c.evaluations,
            population,
            pending,
            archive,
            history: c
                .history
                .into_iter()
                .map(|r| GenerationRecord {
                    generation: r.generation,
                    evaluations: r.evaluations,
                    feasible: r.feasible,
                    front_size: r.front_size,
                    archive_size: r.archive_size,
                    front_hypervolume: r.front_hypervolume.map(|x| x.0),
                    archive_hypervolume: r.archive_hypervolume.map(|x| x.0),
                })
                .collect(),
            ..fresh
        })
    }
}

/// Bounded SBX on one variable: two children of parents `x1`, `x2` within [lo, hi].
fn sbx(rng: &mut ChaCha12Rng, x1: f64, x2: f64, lo: f64, hi: f64, eta: f64) -> (f64, f64) {
    if (x1 - x2).abs() <= 1e-14 * (hi - lo) {
        return (x1, x2);
    }
    let (y1, y2) = if x1 < x2 { (x1, x2) } else { (x2, x1) };
    let u: f64 = rng.random();
    let exponent = 1.0 / (eta + 1.0);
    // Spread factor β_q for a child whose side of the parents leaves room `beta` (in units of
    // half the parents' distance): the SBX density truncated to the feasible interval.
    let spread = |beta: f64| {
        let alpha = 2.0 - beta.powf(-(eta + 1.0));
        if u <= 1.0 / alpha {
            (u * alpha).powf(exponent)
        } else {
            (1.0 / (2.0 - u * alpha)).powf(exponent)
        }
    };
    let gap = y2 - y1;
    let c1 = 0.5 * ((y1 + y2) - spread(1.0 + 2.0 * (y1 - lo) / gap) * gap);
    let c2 = 0.5 * ((y1 + y2) + spread(1.0 + 2.0 * (hi - y2) / gap) * gap);
    let (c1, c2) = (c1.clamp(lo, hi), c2.clamp(lo, hi));
    if rng.random_bool(0.5) { (c2, c1) } else { (c1, c2) }
}

/// Bounded polynomial mutation of `y` in [lo, hi].
fn polynomial_mutation(rng: &mut ChaCha12Rng, y: f64, lo: f64, hi: f64, eta: f64) -> f64 {
    let range = hi - lo;
    let d1 = (y - lo) / range;
    let d2 = (hi - y) / range;
    let u: f64 = rng.random();
    let exponent = 1.0 / (eta + 1.0);
    let dq = if u < 0.5 {
        let val = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0);
        val.powf(exponent) - 1.0
    } else {
        let val = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0);
        1.0 - val.powf(exponent)
    };
    (y + dq * range).clamp(lo, hi)
}

/// Polynomial mutation on the relaxed interval, rounded; one step if that changes nothing.
fn mutate_integer(rng: &mut ChaCha12Rng, y: f64, lo: i64, hi: i64, eta: f64) -> f64 {
    let m = round_into(
        polynomial_mutation(rng, y, lo as f64 - 0.5, hi as f64 + 0.5, eta),
        lo,
        hi,
    );
    if m != y {
        return m;
    }
    let up = if y <= lo as f64 {
        true
    } else if y >= hi as f64 {
        false
    } else {
        rng.random_bool(0.5)
    };
    if up { y + 1.0 } else { y - 1.0 }
}

fn round_into(x: f64, lo: i64, hi: i64) -> f64 {
    x.round().clamp(lo as f64, hi as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distinct_designs_counts_copies_once_in_first_order() {
        let ind = |design: Vec<f64>| Individual {
            design,
            objectives: vec![0.0],
            violation: 0.0,
        };
        let pop = vec![
            ind(vec![1.0, 2.0]),
            ind(vec![3.0, 4.0]),
            ind(vec![1.0, 2.0]),
            ind(vec![1.0, 2.0 + 1e-15]),
            ind(vec![3.0, 4.0]),
        ];
        assert_eq!(distinct_designs(&pop, &[0, 1, 2, 3, 4]), vec![(0, 2), (1, 2), (3, 1)]);
        // Only the members asked about: the copy outside them is not counted.
        assert_eq!(distinct_designs(&pop, &[4, 2]), vec![(4, 1), (2, 1)]);
        assert!(distinct_designs(&pop, &[]).is_empty());
    }
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Zdt {
        One,
        Two,
        Three,
    }

    /// Zitzler, Deb, Thiele, "Comparison of multiobjective evolutionary algorithms: empirical
    /// results", Evol. Comput. 8(2), 2000: x ∈ [0, 1]ⁿ, f1 = x1, g = 1 + 9 Σ_{i≥2} xᵢ/(n − 1).
    fn zdt(which: Zdt, x: &[f64]) -> Evaluation {
        let f1 = x[0];
        let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
        let h = match which {
            Zdt::One => 1.0 - (f1 / g).sqrt(),
            Zdt::Two => 1.0 - (f1 / g).powi(2),
            Zdt::Three => 1.0 - (f1 / g).sqrt() - f1 / g * (10.0 * PI * f1).sin(),
        };
        Evaluation::feasible(vec![f1, g * h])
    }

    /// Hypervolume of the analytic front (g = 1) at (1.1, 1.1), from 200 001 points on it
    /// (for ZDT3 the dominated parts of the curve drop out of the hypervolume by themselves).
    fn true_front_hv(which: Zdt) -> f64 {
        let m = 200_000;
        let pts: Vec<Vec<f64>> = (0..=m)
            .map(|i| {
                let x: Vec<f64> = [i as f64 / m as f64, 0.0].to_vec();
                zdt(which, &x).objectives
            })
            .collect();
        hypervolume(&pts, &[1.1, 1.1]).unwrap()
    }

    fn zdt_dims(n: usize) -> ProblemDims {
        ProblemDims {
            variables: vec![Variable::Real { lo: 0.0, hi: 1.0 }; n],
            objectives: 2,
        }
    }

    #[test]
    fn true_front_hypervolumes_match_model_md() {
        // model.md §6: ZDT1 0.876667, ZDT2 0.543333, ZDT3 1.331762. The sampled staircase is
        // below the curve by at most ~1/(2 · 200 000) · (f2 range), hence 1e-5.
        assert_abs_diff_eq!(true_front_hv(Zdt::One), 0.876_667, epsilon = 1e-5);
        assert_abs_diff_eq!(true_front_hv(Zdt::Two), 0.543_333, epsilon = 1e-5);
        assert_abs_diff_eq!(true_front_hv(Zdt::Three), 1.331_762, epsilon = 1e-5);
    }

    /// ZDT1–3, 30 variables, N = 100, 250 generations (25 000 evaluations), 3 seeds each. The
    /// archive (every non-dominated design found) must reach 99 % of the true front's hypervolume
    /// at (1.1, 1.1). The population's front alone is 100 points, and 100 points cannot cover a
    /// front: evenly spaced on ZDT2 they already miss about 0.9 % (≈ ½ · Δf1 · Δf2 summed over the
    /// gaps = 0.005 of 0.543), so for the front we require 98 %.
    #[test]
    fn zdt_reaches_99_percent_of_true_hypervolume() {
        let cases: Vec<(Zdt, u64)> = [Zdt::One, Zdt::Two, Zdt::Three]
            .iter()
            .flat_map(|&z| [1u64, 2, 3].map(|s| (z, s)))
            .collect();
        let results: Vec<(Zdt, u64, f64, f64)> = cases
            .par_iter()
            .map(|&(which, seed)| {
                let config = Nsga2Config {
                    reference_point: Some(vec![1.1, 1.1]),
                    ..Nsga2Config::default()
                };
                let mut opt = Nsga2::new(config, zdt_dims(30), seed).unwrap();
                opt.run(|x| zdt(which, x), 250).unwrap();
                assert_eq!(opt.evaluations(), 25_000);
                let last = opt.history().last().unwrap().clone();
                let truth = true_front_hv(which);
                (
                    which,
                    seed,
                    last.front_hypervolume.unwrap() / truth,
                    last.archive_hypervolume.unwrap() / truth,
                )
            })
            .collect();
        for &(which, seed, front, archive) in &results {
            eprintln!("{which:?} seed {seed}: HV ratio front {front:.5}, archive {archive:.5}");
        }
        for &(which, seed, front, archive) in &results {
            assert!(archive >= 0.99, "{which:?} seed {seed}: archive HV ratio {archive}");
            assert!(front >= 0.98, "{which:?} seed {seed}: front HV ratio {front}");
        }
    }

    /// Deb's CONSTR (Deb 2001, "Multi-objective optimization using evolutionary algorithms",
    /// §14): min f1 = x1, f2 = (1 + x2)/x1, x1 ∈ [0.1, 1], x2 ∈ [0, 5], subject to
    /// g1 = x2 + 9 x1 − 6 ≥ 0, g2 = −x2 + 9 x1 − 1 ≥ 0. The unconstrained front is f2 = 1/f1 on
    /// [0.1, 1]; the constrained one is f2 = (7 − 9 f1)/f1 on [7/18, 2/3] and 1/f1 on [2/3, 1].
    fn constr(x: &[f64]) -> Evaluation {
        let g1 = x[1] + 9.0 * x[0] - 6.0;
        let g2 = -x[1] + 9.0 * x[0] - 1.0;
        Evaluation {
            objectives: vec![x[0], (1.0 + x[1]) / x[0]],
            violation: (-g1).max(0.0) + (-g2).max(0.0),
        }
    }

    fn constr_front(f1: f64) -> f64 {
        if f1 < 2.0 / 3.0 {
            (7.0 - 9.0 * f1) / f1
        } else {
            1.0 / f1
        }
    }

    fn constr_dims() -> ProblemDims {
        ProblemDims {
            variables: vec![Variable::Real { lo: 0.1, hi: 1.0 }, Variable::Real { lo: 0.0, hi: 5.0 }],
            objectives: 2,
        }
    }

    #[test]
    fn constraint_domination_finds_the_constrained_front() {
        let config = Nsga2Config {
            population_size: 60,
            ..Nsga2Config::default()
        };
        let mut opt = Nsga2::new(config.clone(), constr_dims(), 4).unwrap();
        opt.run(constr, 100).unwrap();
        let front = opt.front();
        let first = constrained_fronts(opt.population())[0].clone();
        assert_eq!(first.len(), 60, "the whole population reaches the feasible front");
        // front() holds each of its designs once.
        assert_eq!(front.len(), distinct_designs(opt.population(), &first).len());
        let mut worst: f64 = 0.0;
        let mut close = 0;
        for ind in &front {
            assert!(ind.is_feasible());
            let (f1, f2) = (ind.objectives[0], ind.objectives[1]);
            assert!(f1 >= 7.0 / 18.0 - 1e-9, "feasible f1 ≥ 7/18, got {f1}");
            // Feasible points lie on or above the constrained front; converged ones on it.
            assert!(f2 >= constr_front(f1) - 1e-9);
            let excess = f2 / constr_front(f1) - 1.0;
            worst = worst.max(excess);
            if excess <= 0.03 {
                close += 1;
            }
        }
        // Hypervolume against the analytic constrained front (dense sampling) at (1.1, 10).
        let truth: Vec<Vec<f64>> = (0..=100_000)
            .map(|i| {
                let f1 = 7.0 / 18.0 + (1.0 - 7.0 / 18.0) * i as f64 / 100_000.0;
                vec![f1, constr_front(f1)]
            })
            .collect();
        let truth = hypervolume(&truth, &[1.1, 10.0]).unwrap();
        let front_ratio = opt.front_hypervolume(&[1.1, 10.0]).unwrap() / truth;
        let archive_ratio = opt.archive_hypervolume(&[1.1, 10.0]).unwrap() / truth;
        eprintln!(
            "CONSTR: {close}/60 within 3 % of the front (worst {worst:.4}), HV ratio front {front_ratio:.5}, archive \
             {archive_ratio:.5}"
        );
        // Seeds 1–8 give 45–55 of 60 (the steep branch on g1 = 0 converges last); require 2/3.
        assert!(
            close >= 40,
            "{close} of 60 front points within 3 % of the analytic front"
        );
        assert!(front_ratio >= 0.98 && archive_ratio >= 0.99);
        let f1s: Vec<f64> = front.iter().map(|i| i.objectives[0]).collect();
        assert!(f1s.iter().cloned().fold(f64::INFINITY, f64::min) < 0.40);
        assert!(f1s.iter().cloned().fold(0.0, f64::max) > 0.99);
        assert!(opt.archive().iter().all(|i| i.is_feasible()));

        // The same problem with the constraints ignored reaches into the infeasible region
        // (f1 < 7/18 on f2 = 1/f1): the constraint handling is what keeps the front feasible.
        let mut blind = Nsga2::new(config, constr_dims(), 4).unwrap();
        blind.run(|x| Evaluation::feasible(constr(x).objectives), 100).unwrap();
        let infeasible = blind
            .front()
            .iter()
            .filter(|i| constr(&i.design).violation > 0.0)
            .count();
        assert!(
            infeasible > 20,
            "only {infeasible} infeasible points without constraints"
        );
    }

    #[test]
    fn constraint_domination_rule() {
        let ind = |objectives: Vec<f64>, violation: f64| Individual {
            design: vec![],
            objectives,
            violation,
        };
        let feasible_bad = ind(vec![10.0, 10.0], 0.0);
        let infeasible_good = ind(vec![0.0, 0.0], 0.5);
        let infeasible_worse = ind(vec![-1.0, -1.0], 2.0);
        assert!(constraint_dominates(&feasible_bad, &infeasible_good));
        assert!(!constraint_dominates(&infeasible_good, &feasible_bad));
        assert!(constraint_dominates(&infeasible_good, &infeasible_worse));
        assert!(!constraint_dominates(&infeasible_worse, &infeasible_good));
        let pop = vec![
            infeasible_worse,
            infeasible_good,
            feasible_bad,
            ind(vec![11.0, 9.0], 0.0),
        ];
        assert_eq!(constrained_fronts(&pop), vec![vec![2, 3], vec![1], vec![0]]);
    }

    /// Mixed variables: x ∈ [0, 1] real, n ∈ [0, 20] integer, c one of 4 categories with costs
    /// w = (3, 0, 2, 5). f1 = x + |n − 13| + w_c, f2 = 1 − x + |n − 13| + w_c. The front is n = 13,
    /// c = 1, x ∈ [0, 1] (f1 + f2 = 1); every other (n, c) is dominated.
    fn mixed(x: &[f64]) -> Evaluation {
        let w = [3.0, 0.0, 2.0, 5.0];
        let penalty = (x[1] - 13.0).abs() + w[x[2] as usize];
        Evaluation::feasible(vec![x[0] + penalty, 1.0 - x[0] + penalty])
    }

    fn mixed_dims() -> ProblemDims {
        ProblemDims {
            variables: vec![
                Variable::Real { lo: 0.0, hi: 1.0 },
                Variable::Integer { lo: 0, hi: 20 },
                Variable::Categorical { n: 4 },
            ],
            objectives: 2,
        }
    }

    #[test]
    fn integer_and_categorical_variables() {
        let config = Nsga2Config {
            population_size: 40,
            ..Nsga2Config::default()
        };
        let mut opt = Nsga2::new(config, mixed_dims(), 9).unwrap();
        opt.run(mixed, 60).unwrap();
        for ind in opt.population() {
            assert_eq!(ind.design[1].fract(), 0.0);
            assert!((0.0..=20.0).contains(&ind.design[1]));
            assert!([0.0, 1.0, 2.0, 3.0].contains(&ind.design[2]));
        }
        let front = opt.front();
        let first = constrained_fronts(opt.population())[0].clone();
        assert_eq!(first.len(), 40);
        assert_eq!(front.len(), distinct_designs(opt.population(), &first).len());
        for ind in &front {
            assert_eq!((ind.design[1], ind.design[2]), (13.0, 1.0), "{:?}", ind.design);
            assert_abs_diff_eq!(ind.objectives[0] + ind.objectives[1], 1.0, epsilon = 1e-12);
        }
        let f1s: Vec<f64> = front.iter().map(|i| i.objectives[0]).collect();
        assert!(f1s.iter().cloned().fold(1.0, f64::min) < 0.02);
        assert!(f1s.iter().cloned().fold(0.0, f64::max) > 0.98);
        // Archive: non-dominated, feasible, no design twice.
        let arch = opt.archive();
        for (i, a) in arch.iter().enumerate() {
            for b in &arch[i + 1..] {
                assert!(a.design != b.design);
                assert!(!dominates(&a.objectives, &b.objectives) && !dominates(&b.objectives, &a.objectives));
            }
        }
    }

    /// A purely discrete problem has many duplicate offspring: the archive keeps each design once.
    #[test]
    fn archive_deduplicates_designs() {
        let dims = ProblemDims {
            variables: vec![Variable::Integer { lo: 0, hi: 5 }, Variable::Categorical { n: 3 }],
            objectives: 2,
        };
        let config = Nsga2Config {
            population_size: 20,
            ..Nsga2Config::default()
        };
        let mut opt = Nsga2::new(config, dims, 2).unwrap();
        // Front: c = 0, n = 0..=5 with f = (n, 5 − n); c = 1, 2 add a penalty.
        opt.run(|x| Evaluation::feasible(vec![x[0] + x[1], 5.0 - x[0] + x[1]]), 30)
            .unwrap();
        let mut designs: Vec<Vec<f64>> = opt.archive().iter().map(|i| i.design.clone()).collect();
        designs.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let expected: Vec<Vec<f64>> = (0..=5).map(|n| vec![n as f64, 0.0]).collect();
        assert_eq!(designs, expected);
    }

    fn bits(inds: &[Individual]) -> Vec<Vec<u64>> {
        inds.iter()
            .map(|i| {
                i.design
                    .iter()
                    .chain(&i.objectives)
                    .chain(std::iter::once(&i.violation))
                    .map(|x| x.to_bits())
                    .collect()
            })
            .collect()
    }

    /// Interrupt a run at a random generation (once after a tell, once with designs pending),
    /// serialise to JSON, restore, continue: the final population, archive and history equal the
    /// uninterrupted run's bit for bit.
    #[test]
    fn checkpoint_resume_is_bit_identical() {
        let mut pick = ChaCha12Rng::seed_from_u64(2024);
        for (dims, problem) in [
            (
                zdt_dims(10),
                (|x: &[f64]| zdt(Zdt::Three, x)) as fn(&[f64]) -> Evaluation,
            ),
            (mixed_dims(), mixed),
            (constr_dims(), constr),
        ] {
            let total = 40;
            let config = Nsga2Config {
                population_size: 24,
                reference_point: Some(vec![1.1, 20.0]),
                ..Nsga2Config::default()
            };
            let mut straight = Nsga2::new(config.clone(), dims.clone(), 77).unwrap();
            straight.run(problem, total).unwrap();

            let stop_after_tell = pick.random_range(1..total / 2);
            let stop_pending = pick.random_range(total / 2..total);
            let mut opt = Nsga2::new(config, dims, 77).unwrap();
            opt.run(problem, stop_after_tell).unwrap();
            let json = serde_json::to_string(&opt).unwrap();
            drop(opt);
            let mut opt: Nsga2 = serde_json::from_str(&json).unwrap();
            opt.run(problem, stop_pending - stop_after_tell).unwrap();
            let asked = opt.ask();
            let json = serde_json::to_string(&opt).unwrap();
            let mut opt: Nsga2 = serde_json::from_str(&json).unwrap();
            assert_eq!(opt.pending().unwrap(), asked.as_slice());
            opt.run(problem, total - stop_pending).unwrap();

            assert_eq!(opt.generation(), total);
            assert_eq!(bits(opt.population()), bits(straight.population()));
            assert_eq!(bits(opt.archive()), bits(straight.archive()));
            assert_eq!(opt.history(), straight.history());
            assert_eq!(opt, straight, "whole state, RNG included");
        }
    }

    /// A checkpoint is checked when read: it must fit its own settings and problem.
    #[test]
    fn inconsistent_checkpoints_are_rejected() {
        let config = Nsga2Config {
            population_size: 8,
            ..Nsga2Config::default()
        };
        let mut opt = Nsga2::new(config, zdt_dims(3), 1).unwrap();
        opt.run(|x| zdt(Zdt::One, x), 2).unwrap();
        let json = serde_json::to_string(&opt).unwrap();
        // Numbers are written as exact decimal strings.
        assert!(json.contains("\"eta_crossover\":\"15.0\""), "{}", &json[..200]);
        let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
        value["population_size"] = 7.into();
        let err = serde_json::from_value::<Nsga2>(value).unwrap_err().to_string();
        assert!(err.contains("population_size must be an even number"), "{err}");
        let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
        value["population"][3]["design"].as_array_mut().unwrap().pop();
        let err = serde_json::from_value::<Nsga2>(value).unwrap_err().to_string();
        assert!(err.contains("do not fit the problem"), "{err}");
        // Plain numbers are accepted too.
        let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
        value["eta_mutation"] = 20.0.into();
        assert_eq!(serde_json::from_value::<Nsga2>(value).unwrap(), opt);
    }

    /// The caller's scheduling does not matter: run() on 1 and 2 threads and a sequential
    /// ask/tell loop give the same state.
    #[test]
    fn independent_of_thread_count() {
        let config = Nsga2Config {
            population_size: 20,
            ..Nsga2Config::default()
        };
        let go = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut opt = Nsga2::new(config.clone(), zdt_dims(5), 5).unwrap();
                opt.run(|x| zdt(Zdt::One, x), 15).unwrap();
                opt
            })
        };
        let one = go(1);
        let two = go(2);
        let mut manual = Nsga2::new(config.clone(), zdt_dims(5), 5).unwrap();
        for _ in 0..15 {
            let designs = manual.ask();
            let evals = designs.iter().rev().map(|d| zdt(Zdt::One, d)).collect::<Vec<_>>();
            manual.tell(evals.into_iter().rev().collect()).unwrap();
        }
        assert_eq!(one, two);
        assert_eq!(one, manual);
    }

    #[test]
    fn rejects_bad_settings_and_batches() {
        let dims = zdt_dims(3);
        let with = |f: fn(&mut Nsga2Config)| {
            let mut c = Nsga2Config::default();
            f(&mut c);
            Nsga2::new(c, zdt_dims(3), 0).unwrap_err()
        };
        assert_eq!(with(|c| c.population_size = 7), Nsga2Error::PopulationSize(7));
        assert_eq!(with(|c| c.population_size = 2), Nsga2Error::PopulationSize(2));
        assert!(matches!(
            with(|c| c.crossover_probability = 1.5),
            Nsga2Error::Probability {
                name: "crossover_probability",
                ..
            }
        ));
        assert!(matches!(
            with(|c| c.mutation_probability = Some(-0.1)),
            Nsga2Error::Probability {
                name: "mutation_probability",
                ..
            }
        ));
        assert!(matches!(
            with(|c| c.eta_mutation = f64::NAN),
            Nsga2Error::DistributionIndex {
                name: "eta_mutation",
                ..
            }
        ));
        assert_eq!(
            with(|c| c.reference_point = Some(vec![1.0])),
            Nsga2Error::ReferenceDimension { expected: 2, got: 1 }
        );
        let bad_var = |v: Variable| {
            let d = ProblemDims {
                variables: vec![Variable::Real { lo: 0.0, hi: 1.0 }, v],
                objectives: 1,
            };
            Nsga2::new(Nsga2Config::default(), d, 0).unwrap_err()
        };
        for v in [
            Variable::Real { lo: 1.0, hi: 1.0 },
            Variable::Real {
                lo: 0.0,
                hi: f64::INFINITY,
            },
            Variable::Integer { lo: 3, hi: 2 },
            Variable::Integer { lo: i64::MIN, hi: 0 },
            Variable::Real {
                lo: -f64::MAX,
                hi: f64::MAX,
            },
            Variable::Categorical { n: 1 },
        ] {
            assert!(
                matches!(bad_var(v), Nsga2Error::InvalidVariable { index: 1, .. }),
                "{v:?}"
            );
        }

        let mut opt = Nsga2::new(Nsga2Config::default(), dims, 0).unwrap();
        assert_eq!(opt.tell(vec![]), Err(Nsga2Error::NothingAsked));
        let designs = opt.ask();
        assert_eq!(opt.ask(), designs, "asking twice gives the same designs");
        let good: Vec<Evaluation> = designs.iter().map(|d| zdt(Zdt::One, d)).collect();
        assert_eq!(
            opt.tell(good[1..].to_vec()),
            Err(Nsga2Error::EvaluationCount { expected: 100, got: 99 })
        );
        let mut bad = good.clone();
        bad[3].objectives[1] = f64::NAN;
        assert!(matches!(
            opt.tell(bad),
            Err(Nsga2Error::NonFiniteObjective {
                index: 3,
                objective: 1,
                ..
            })
        ));
        let mut bad = good.clone();
        bad[4].violation = -1.0;
        assert!(matches!(
            opt.tell(bad),
            Err(Nsga2Error::InvalidViolation { index: 4, .. })
        ));
        let mut bad = good.clone();
        bad[5].objectives.pop();
        assert!(matches!(
            opt.tell(bad),
            Err(Nsga2Error::ObjectiveCount { index: 5, .. })
        ));
        // After the rejected batches the same designs are still pending and a good batch works.
        assert_eq!(opt.pending().unwrap(), designs.as_slice());
        opt.tell(good).unwrap();
        assert_eq!(opt.generation(), 1);
    }

    /// Failed evaluations rank below everything and never reach the archive.
    #[test]
    fn failed_evaluations_sink() {
        let config = Nsga2Config {
            population_size: 20,
            ..Nsga2Config::default()
        };
        let mut opt = Nsga2::new(config, zdt_dims(4), 1).unwrap();
        // Designs with x2 > 0.5 "crash".
        opt.run(
            |x| {
                if x[1] > 0.5 {
                    Evaluation::failed(2)
                } else {
                    zdt(Zdt::One, x)
                }
            },
            20,
        )
        .unwrap();
        assert!(opt.population().iter().all(|i| i.is_feasible()));
        assert!(opt.archive().iter().all(|i| i.design[1] <= 0.5));
    }

    proptest! {
        /// SBX and polynomial mutation stay in bounds for any parents and indices.
        #[test]
        fn real_operators_stay_in_bounds(
            seed in any::<u64>(), lo in -10.0f64..10.0, width in 1e-6f64..100.0,
            a in 0.0f64..=1.0, b in 0.0f64..=1.0, eta in 0.0f64..50.0,
        ) {
            let mut rng = ChaCha12Rng::seed_from_u64(seed);
            let hi = lo + width;
            let (x1, x2) = (lo + a * width, lo + b * width);
            let (c1, c2) = sbx(&mut rng, x1, x2, lo, hi, eta);
            prop_assert!((lo..=hi).contains(&c1) && (lo..=hi).contains(&c2));
            let m = polynomial_mutation(&mut rng, x1, lo, hi, eta);
            prop_assert!((lo..=hi).contains(&m));
        }

        /// Integer mutation always changes the value and stays an in-range integer.
        #[test]
        fn integer_mutation_always_moves(seed in any::<u64>(), lo in -50i64..50, span in 1i64..40, at in 0.0f64..=1.0) {
            let mut rng = ChaCha12Rng::seed_from_u64(seed);
            let hi = lo + span;
            let y = (lo as f64 + at * span as f64).round();
            let m = mutate_integer(&mut rng, y, lo, hi, 20.0);
            prop_assert!(m != y);
            prop_assert_eq!(m.fract(), 0.0);
            prop_assert!(m >= lo as f64 && m <= hi as f64);
        }

        /// Every design asked for respects its variables' kinds and bounds.
        #[test]
        fn asked_designs_are_valid(seed in any::<u64>()) {
            let dims = ProblemDims {
                variables: vec![
                    Variable::Real { lo: -2.0, hi: 3.0 },
                    Variable::Integer { lo: -3, hi: 4 },
                    Variable::Categorical { n: 3 },
                    Variable::Integer { lo: 0, hi: 1 },
                ],
                objectives: 2,
            };
            let config = Nsga2Config { population_size: 8, mutation_probability: Some(0.5), ..Nsga2Config::default() };
            let mut opt = Nsga2::new(config, dims, seed).unwrap();
            for _ in 0..5 {
                let designs = opt.ask();
                for d in &designs {
                    prop_assert!((-2.0..=3.0).contains(&d[0]));
                    prop_assert!(d[1].fract() == 0.0 && (-3.0..=4.0).contains(&d[1]));
                    prop_assert!([0.0, 1.0, 2.0].contains(&d[2]));
                    prop_assert!(d[3] == 0.0 || d[3] == 1.0);
                }
                let evals = designs.iter().map(|d| Evaluation::feasible(vec![d[0] + d[1], d[2] - d[3]])).collect();
                opt.tell(evals).unwrap();
            }
        }
    }
}
