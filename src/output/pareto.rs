//! Tables of a pareto study: `front.parquet` (the final population's first front, with rank and
//! crowding distance), `archive.parquet` (every non-dominated design found during the search) and
//! `generations.parquet` (hypervolume and feasibility per generation). Objectives are reported with
//! their own sign (a maximised objective is not negated), named `<quantity>_<statistic>`. A design
//! the last population holds several times is one row of the front (`copies` says how many).

use super::montecarlo::metadata;
use super::parquet::{OutputError, write_parquet_atomic};
use crate::algo::hypervolume::crowding_distance;
use crate::algo::nsga2::{Individual, constrained_fronts, distinct_designs};
use crate::study::Study;
use crate::study::design::DesignVariable;
use crate::study::pareto::{Candidate, ParetoSpec, ParetoState, evaluate_candidate};
use polars::prelude::*;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A front or archive member, re-evaluated for its full statistics.
pub struct Member {
    pub candidate: Candidate,
    pub rank: u64,
    pub crowding: f64,
    /// How many members of the last population carry this design (front only; 1 in the archive).
    pub copies: u32,
}

/// The final front (rank 1 of the last population) and the archive, re-evaluated on the population.
pub fn members(study: &Study, spec: &ParetoSpec, state: &ParetoState) -> (Vec<Member>, Vec<Member>) {
    let evaluate = |designs: &[(u64, &[f64])]| -> Result<Vec<Candidate>, std::convert::Infallible> {
        Ok(designs
            .par_iter()
            .map(|(id, x)| evaluate_candidate(study, spec, *id, x))
            .collect())
    };
    match members_with(state, &evaluate) {
        Ok(members) => members,
        Err(never) => match never {},
    }
}

/// What evaluates designs for [`members_with`]: each `(id, genes)` to its candidate, in order.
pub type Evaluator<'f, E> = dyn Fn(&[(u64, &[f64])]) -> Result<Vec<Candidate>, E> + 'f;

/// [`members`], the designs evaluated by `evaluate` (each `(id, genes)` to its candidate, in order:
/// on this process's threads, or across MPI ranks).
pub fn members_with<E>(state: &ParetoState, evaluate: &Evaluator<'_, E>) -> Result<(Vec<Member>, Vec<Member>), E> {
    let pop = state.optimiser.population();
    let fronts = constrained_fronts(pop);
    // Each design once: copies in the population are one design on the front (its crowding
    // distance among the distinct designs), their number in `copies`.
    let distinct = distinct_designs(pop, fronts.first().map_or(&[][..], |f| f.as_slice()));
    let first: Vec<usize> = distinct.iter().map(|(i, _)| *i).collect();
    let objs: Vec<Vec<f64>> = pop.iter().map(|p| p.objectives.clone()).collect();
    let crowd = crowding_distance(&objs, &first);
    // Every member evaluated in one call (so that ranks share the whole set), the front first.
    let archive = state.optimiser.archive();
    let designs: Vec<(u64, &[f64])> = distinct
        .iter()
        .enumerate()
        .map(|(id, &(i, _))| (id as u64, pop[i].design.as_slice()))
        .chain(
            archive
                .iter()
                .enumerate()
                .map(|(id, ind): (usize, &Individual)| (id as u64, ind.design.as_slice())),
        )
        .collect();
    let mut candidates = evaluate(&designs)?.into_iter();
    let front = distinct
        .iter()
        .zip(crowd)
        .map(|(&(_, copies), c)| Member {
            candidate: candidates.next().expect("a candidate per design"),
            rank: 1,
            crowding: c,
            copies: copies as u32,
        })
        .collect();
    let archive = candidates
        .map(|candidate| Member {
            candidate,
            rank: 1,
            crowding: f64::NAN,
            copies: 1,
        })
        .collect();
    Ok((front, archive))
}

fn members_frame(
    spec: &ParetoSpec,
    members: &[Member],
    with_crowding: bool,
    exposure: bool,
) -> PolarsResult<DataFrame> {
    let n = members.len();
    let mut cols = vec![Column::new(
        "design_id".into(),
        members.iter().map(|m| m.candidate.design.id).collect::<Vec<_>>(),
    )];
    let suspended = members
        .iter()
        .any(|m| m.candidate.design.suspension_stiffness_n_per_m.is_some());
    for variable in DesignVariable::columns(suspended) {
        cols.push(Column::new(
            variable.column().into(),
            members
                .iter()
                .map(|m| m.candidate.design.column_value(variable))
                .collect::<Vec<_>>(),
        ));
    }
    if members.iter().all(|m| m.candidate.design.foam.is_some()) {
        cols.push(Column::new(
            "foam".into(),
            members
                .iter()
                .map(|m| m.candidate.design.foam.as_ref().map(|f| f.name.clone()))
                .collect::<Vec<_>>(),
        ));
    }
    for (k, o) in spec.objectives.iter().enumerate() {
        cols.push(Column::new(
            o.name().into(),
            members.iter().map(|m| m.candidate.objectives[k]).collect::<Vec<_>>(),
        ));
    }
    cols.push(Column::new(
        "feasible_share".into(),
        members
            .iter()
            .map(|m| m.candidate.summary.feasible_share())
            .collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "clamped_share".into(),
        members
            .iter()
            .map(|m| m.candidate.summary.clamped_share())
            .collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "extrapolated_share".into(),
        members
            .iter()
            .map(|m| m.candidate.summary.extrapolated_share())
            .collect::<Vec<_>>(),
    ));
    cols.push(Column::new(
        "violation".into(),
        members
            .iter()
            .map(|m| m.candidate.evaluation.violation)
            .collect::<Vec<_>>(),
    ));
    if exposure {
        cols.extend(super::montecarlo::exposure_share_columns(
            members.iter().map(|m| &m.candidate.summary),
        ));
    }
    if with_crowding {
        cols.push(Column::new(
            "rank".into(),
            members.iter().map(|m| m.rank).collect::<Vec<_>>(),
        ));
        cols.push(Column::new(
            "crowding_distance".into(),
            members.iter().map(|m| m.crowding).collect::<Vec<_>>(),
        ));
        cols.push(Column::new(
            "copies".into(),
            members.iter().map(|m| m.copies).collect::<Vec<_>>(),
        ));
    }
    DataFrame::new(n, cols)
}

fn generations_frame(state: &ParetoState) -> PolarsResult<DataFrame> {
    let g = &state.generations;
    DataFrame::new(
        g.len(),
        vec![
            Column::new("generation".into(), g.iter().map(|r| r.generation).collect::<Vec<_>>()),
            Column::new(
                "evaluations".into(),
                g.iter().map(|r| r.evaluations).collect::<Vec<_>>(),
            ),
            Column::new(
                "hypervolume".into(),
                g.iter().map(|r| r.hypervolume).collect::<Vec<_>>(),
            ),
            Column::new(
                "archive_hypervolume".into(),
                g.iter().map(|r| r.archive_hypervolume).collect::<Vec<_>>(),
            ),
            Column::new(
                "feasible_share".into(),
                g.iter().map(|r| r.feasible_share).collect::<Vec<_>>(),
            ),
            Column::new("front_size".into(), g.iter().map(|r| r.front_size).collect::<Vec<_>>()),
        ],
    )
}

/// Write the three tables; returns their paths.
pub fn write(
    study: &Study,
    spec: &ParetoSpec,
    state: &ParetoState,
    front: &[Member],
    archive: &[Member],
    dir: &Path,
) -> Result<Vec<PathBuf>, OutputError> {
    let mut meta = metadata(study);
    if let Some(r) = &state.reference_point {
        meta.push(("seatopt.hypervolume_reference_searched_sign".into(), format!("{r:?}")));
    }
    let table = |path: &Path, e: PolarsError| OutputError::Table {
        path: path.to_owned(),
        reason: e.to_string(),
    };
    let mut out = Vec::new();
    for (name, df) in [
        (
            "front.parquet",
            members_frame(spec, front, true, study.exposure.is_some()),
        ),
        (
            "archive.parquet",
            members_frame(spec, archive, false, study.exposure.is_some()),
        ),
        ("generations.parquet", generations_frame(state)),
    ] {
        let path = dir.join(name);
        let mut df = df.map_err(|e| table(&path, e))?;
        write_parquet_atomic(&path, &mut df, &meta)?;
        out.push(path);
    }
    Ok(out)
}

/// The front as text, sorted by the first objective.
/// The width of a terminal table's foam column: the longest foam name when the foam is a design
/// choice (`varies`), else 0 (no column).
pub fn foam_column_width<'a>(varies: bool, designs: impl Iterator<Item = &'a crate::study::design::Design>) -> usize {
    if !varies {
        return 0;
    }
    designs
        .filter_map(|d| d.foam.as_ref().map(|f| f.name.chars().count()))
        .max()
        .unwrap_or(0)
        .max(4)
}

pub fn summary_text(spec: &ParetoSpec, state: &ParetoState, front: &[Member]) -> String {
    let mut s = String::new();
    let last = state.generations.last();
    let _ = writeln!(
        s,
        "{} generations, {} designs evaluated, hypervolume {:.6}, {} designs on the front ({} in the archive)",
        state.optimiser.generation(),
        state.optimiser.evaluations(),
        last.map(|g| g.hypervolume).unwrap_or(f64::NAN),
        front.len(),
        state.optimiser.archive().len()
    );
    let mut order: Vec<&Member> = front.iter().collect();
    order.sort_by(|a, b| a.candidate.objectives[0].total_cmp(&b.candidate.objectives[0]));
    let _ = write!(
        s,
        "{:>4} {:>9} {:>8} {:>8} {:>8}",
        "id", "thick mm", "ρ kg/m³", "area m²", "plate kg"
    );
    let suspended = front
        .iter()
        .any(|m| m.candidate.design.suspension_stiffness_n_per_m.is_some());
    if suspended {
        let _ = write!(s, " {:>9} {:>9} {:>9}", "k N/m", "c N·s/m", "travel mm");
    }
    let foam_width = foam_column_width(spec.foams.varies(), front.iter().map(|m| &m.candidate.design));
    if foam_width > 0 {
        let _ = write!(s, " {:<foam_width$}", "foam");
    }
    for o in &spec.objectives {
        let _ = write!(s, " {:>26}", o.name());
    }
    let _ = writeln!(s, " {:>7} {:>8} {:>8}", "feas %", "clamp %", "extrap %");
    for m in order.iter().take(15) {
        let d = &m.candidate.design;
        let _ = write!(
            s,
            "{:>4} {:>9.1} {:>8.1} {:>8.4} {:>8.2}",
            d.id,
            d.thickness_m * 1e3,
            d.density_kg_per_m3,
            d.contact_area_m2,
            d.plate_mass_kg
        );
        if suspended {
            let _ = write!(
                s,
                " {:>9.0} {:>9.0} {:>9.0}",
                d.value(DesignVariable::SuspensionStiffness),
                d.value(DesignVariable::SuspensionDamping),
                d.value(DesignVariable::SuspensionTravel) * 1e3
            );
        }
        if foam_width > 0 {
            let _ = write!(s, " {:<foam_width$}", d.foam.as_ref().map_or("", |f| f.name.as_str()));
        }
        for v in &m.candidate.objectives {
            let _ = write!(s, " {v:>26.4}");
        }
        let summary = &m.candidate.summary;
        let _ = writeln!(
            s,
            " {:>7.1} {:>8.1} {:>8.1}",
            100.0 * summary.feasible_share(),
            100.0 * summary.clamped_share(),
            100.0 * summary.extrapolated_share()
        );
    }
    if order.len() > 15 {
        let _ = writeln!(s, "... {} more in front.parquet", order.len() - 15);
    }
    let outside = front
        .iter()
        .filter(|m| m.candidate.summary.extrapolated_share() > 0.05)
        .count();
    if outside > 0 {
        let _ = writeln!(
            s,
            "{outside} of {} front designs have more than 5 % of their occupants outside the foam table (constants continued; extrapolated_share in front.parquet; bound it with [constraints] max_extrapolated_share)",
            front.len()
        );
    }
    s
}
