//! `kind = "sensitivity"`: which inputs drive which objective — Sobol' first-order and total
//! indices over design variables and occupant traits together.
//!
//! Inputs: every design variable given a range `{ min, max }` in `[design]` (uniform over it) and
//! every random input of `[population]` (its own distribution, by inverse CDF), or the subset named
//! in `[sensitivity] inputs`; the others stay at their value or their median. A Saltelli design of
//! N base samples on a scrambled Sobol' sequence gives N·(k + 2) evaluations ([`crate::algo::sobol`]);
//! S1 uses Saltelli et al. (2010), ST Jansen (1999), both with percentile-bootstrap intervals.
//!
//! Outputs: every per-sample objective of [`super::objectives::Objectives`], and |M| at every
//! frequency of the study grid (which input drives which part of the spectrum).
//!
//! Sobol' indices assume independent inputs: a `[population.correlation]` is ignored here (and
//! said so in the summary).
//!
//! **Rows without an output.** A row whose operating point cannot be derived, or whose body is
//! invalid (branch mass fractions summing past 1), has no objectives. The estimators need every
//! row of a base sample's group (A_j, the k rows A_B^(i)_j, B_j), so for each output the groups
//! with such a row are dropped and the indices are estimated from the N' groups that remain
//! (counted in `rows_without_output`, the dropped groups stated in the summary). That is an
//! estimate over the part of the input space where the model has an answer: biased where the
//! failures depend on the inputs, which is why a run with such rows exits with status 2. With
//! fewer than half the groups left (or fewer than 2), the output's indices are NaN.

use super::design::{Design, DesignVariable, PerVariable};
use super::objectives::{OBJECTIVE_COUNT, Objectives, PerObjective};
use super::population::OccupantSample;
use super::sample::{DesignContext, PopulationSetup, Scratch, Status, evaluate_occupant};
use super::spec::{RawDesign, RawSensitivity, RawVariable};
use super::{Checker, KeyPath, RunError, Study, StudyError};
use crate::algo::sobol::{ConfidenceInterval, Indices, SaltelliDesign, analyse_groups_observed};
use rayon::prelude::*;

/// One input of the analysis.
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    /// A design variable, uniform over [min, max].
    Design {
        variable: DesignVariable,
        min: f64,
        max: f64,
    },
    /// Population input `Population::inputs()[index]`.
    Occupant { index: usize },
    /// The foam (`[design] foam`): a discrete input, each foam an equal share of [0, 1).
    Foam,
}

/// The checked analysis settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivitySpec {
    /// Population, constraints, operating-point rules (occupant traits not analysed stay at their
    /// median).
    pub setup: PopulationSetup,
    pub names: Vec<String>,
    pub inputs: Vec<Input>,
    /// Baseline design values (excitation NaN when not set).
    pub baseline: PerVariable<f64>,
    /// The foams of the designs (an input when there are two or more).
    pub foams: super::design::FoamChoices,
    pub base_samples: usize,
    pub bootstrap: usize,
    pub confidence: f64,
}

impl SensitivitySpec {
    /// Rows of the Saltelli design: N (k + 2).
    pub fn rows(&self) -> usize {
        self.base_samples * (self.inputs.len() + 2)
    }
}

/// The result: indices per scalar objective and per frequency of |M|.
#[derive(Debug, Clone)]
pub struct SensitivityResult {
    /// `[objective][input]`.
    pub objectives: PerObjective<Vec<Indices>>,
    /// `[frequency][input]`.
    pub spectrum: Vec<Vec<Indices>>,
    pub frequency_hz: Vec<f64>,
    /// Rows without a value, per objective.
    pub missing: PerObjective<usize>,
    /// Base-sample groups dropped, per objective (see the module doc).
    pub dropped_groups: PerObjective<usize>,
    /// Rows without a response (no |M| curve: the body was invalid, the operating point could not
    /// be derived, or the response was not finite).
    pub spectrum_missing: usize,
    /// Rows whose operating point was outside the foam's table, constants continued.
    pub rows_outside_table: usize,
    /// Rows whose operating point was clamped to the foam table's edge.
    pub rows_clamped: usize,
    pub rows: usize,
}

impl SensitivityResult {
    /// Rows whose model had no answer (a run with any exits with status 2). Objectives that no row
    /// has by design (the ISO ones without an excitation) are not counted.
    pub fn rows_without_output(&self) -> usize {
        self.spectrum_missing
    }
}

/// One design row's outputs: the objectives and |M| on the study grid (NaN where a row has none).
#[derive(Debug, Clone, PartialEq)]
pub struct RowOutputs {
    pub objectives: Objectives,
    pub apparent_mass_abs_kg: Vec<f64>,
    /// Where the row's operating point lay against the foam's table.
    pub table: TablePosition,
}

/// Where a row's operating point lay against the foam's dynamic table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TablePosition {
    /// Inside (or no operating point was resolved).
    Inside,
    /// Outside, constants continued by the foam's continuation law.
    Extrapolated,
    /// Outside, constants clamped to the edge.
    Clamped,
}

impl TablePosition {
    fn code(self) -> f64 {
        match self {
            TablePosition::Inside => 0.0,
            TablePosition::Extrapolated => 1.0,
            TablePosition::Clamped => 2.0,
        }
    }
    fn of_code(v: f64) -> Self {
        match v {
            1.0 => TablePosition::Extrapolated,
            2.0 => TablePosition::Clamped,
            _ => TablePosition::Inside,
        }
    }
}

impl RowOutputs {
    /// Values per row in the part files: the objectives, the table position, then |M|.
    pub fn width(grid_len: usize) -> usize {
        OBJECTIVE_COUNT + 1 + grid_len
    }

    /// Little-endian f64s: the objectives in column order, the table position, then |M|.
    pub fn encode(&self, out: &mut Vec<u8>) {
        let table = [self.table.code()];
        for v in self
            .objectives
            .to_array()
            .iter()
            .chain(&table)
            .chain(&self.apparent_mass_abs_kg)
        {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }

    /// Rows from [`RowOutputs::encode`]d bytes; `None` when they are not whole rows.
    pub fn decode_all(bytes: &[u8], grid_len: usize) -> Option<Vec<RowOutputs>> {
        let per_row = Self::width(grid_len) * 8;
        if !bytes.len().is_multiple_of(per_row) {
            return None;
        }
        let rows = bytes
            .chunks_exact(per_row)
            .map(|row| {
                let v: Vec<f64> = row
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                    .collect();
                RowOutputs {
                    objectives: Objectives::from_array(v[..OBJECTIVE_COUNT].try_into().expect("the objectives")),
                    table: TablePosition::of_code(v[OBJECTIVE_COUNT]),
                    apparent_mass_abs_kg: v[OBJECTIVE_COUNT + 1..].to_vec(),
                }
            })
            .collect();
        Some(rows)
    }
}

/// Outputs of design rows `range`, in row order. Evaluated in parallel; the values depend only on
/// the study and the row index.
pub fn evaluate_rows(
    study: &Study,
    spec: &SensitivitySpec,
    range: std::ops::Range<usize>,
) -> Result<Vec<RowOutputs>, RunError> {
    let k = spec.inputs.len();
    let design = SaltelliDesign::new(k, spec.base_samples, study.seed)?;
    let population_inputs = spec.setup.population.inputs();
    let grid_len = study.grid.len();
    Ok(range
        .into_par_iter()
        .map(|r| {
            let u = design.row(r);
            let mut values = spec.baseline.clone();
            let mut occ: Vec<f64> = population_inputs.iter().map(|d| d.median()).collect();
            let mut foam = 0;
            for (input, &ui) in spec.inputs.iter().zip(&u) {
                match input {
                    Input::Design { variable, min, max } => *values.get_mut(*variable) = min + (max - min) * ui,
                    Input::Occupant { index } => occ[*index] = population_inputs[*index].inverse_cdf(ui),
                    Input::Foam => foam = spec.foams.index_of_unit(ui),
                }
            }
            let d = spec
                .foams
                .apply(Design::from_values(r as u64, format!("row {r}"), &values), foam);
            let occupant = OccupantSample {
                body_mass_kg: occ[0],
                seat_load_fraction: occ[1],
                branches: occ[2..].chunks(3).map(|c| (c[0], c[1], c[2])).collect(),
            };
            let nan = RowOutputs {
                objectives: Objectives::NAN,
                apparent_mass_abs_kg: vec![f64::NAN; grid_len],
                table: TablePosition::Inside,
            };
            let Ok(ctx) = DesignContext::new(study, &spec.setup, &d, true) else {
                return nan;
            };
            let mut scratch = Scratch::new(&ctx);
            let row = evaluate_occupant(&ctx, r as u64, occupant, &mut scratch);
            let table = match (row.extrapolated, row.clamped) {
                (true, _) => TablePosition::Extrapolated,
                (_, true) => TablePosition::Clamped,
                _ => TablePosition::Inside,
            };
            if row.status == Status::Failed || !row.objectives.peak_apparent_mass_kg.is_finite() {
                return RowOutputs {
                    objectives: row.objectives,
                    apparent_mass_abs_kg: vec![f64::NAN; grid_len],
                    table,
                };
            }
            let c = &scratch.curve;
            RowOutputs {
                objectives: row.objectives,
                apparent_mass_abs_kg: (0..c.len()).map(|i| c.apparent_mass_abs_kg(i)).collect(),
                table,
            }
        })
        .collect())
}

/// Indices of every component of `outputs` (one row per design row, in order; components in
/// columns), each from the base-sample groups where it has a value in every row. Returns the
/// indices per component and the groups dropped per component. `progress` hears of every
/// component's resamples (skipped components count as done).
fn indices_over_complete_groups(
    k: usize,
    n_base: usize,
    outputs: &[Vec<f64>],
    spec: &SensitivitySpec,
    seed: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<Vec<Indices>>, Vec<usize>), RunError> {
    let stride = k + 2;
    let m = outputs.first().map(Vec::len).unwrap_or(0);
    let nan = Indices {
        s1: f64::NAN,
        s1_conf: ConfidenceInterval {
            lo: f64::NAN,
            hi: f64::NAN,
        },
        st: f64::NAN,
        st_conf: ConfidenceInterval {
            lo: f64::NAN,
            hi: f64::NAN,
        },
    };
    // Components that lack a value in the same groups are analysed together.
    let mut by_gaps: std::collections::BTreeMap<Vec<usize>, Vec<usize>> = Default::default();
    for c in 0..m {
        let gaps: Vec<usize> = (0..n_base)
            .filter(|&j| outputs[j * stride..(j + 1) * stride].iter().any(|r| !r[c].is_finite()))
            .collect();
        by_gaps.entry(gaps).or_default().push(c);
    }
    let mut indices = vec![Vec::new(); m];
    let mut dropped = vec![0; m];
    for (gaps, comps) in by_gaps {
        let kept: Vec<usize> = (0..n_base).filter(|j| gaps.binary_search(j).is_err()).collect();
        for &c in &comps {
            dropped[c] = gaps.len();
        }
        if kept.len() < 2 || 2 * kept.len() < n_base {
            for &c in &comps {
                indices[c] = vec![nan; k];
            }
            progress((comps.len() * spec.bootstrap) as u64);
            continue;
        }
        let rows: Vec<Vec<f64>> = kept
            .iter()
            .flat_map(|&j| outputs[j * stride..(j + 1) * stride].iter())
            .map(|r| comps.iter().map(|&c| r[c]).collect())
            .collect();
        let result = analyse_groups_observed(k, &rows, spec.bootstrap, spec.confidence, seed, progress)?;
        for (&c, idx) in comps.iter().zip(result) {
            indices[c] = idx;
        }
    }
    Ok((indices, dropped))
}

/// Sobol' indices from every row's outputs (as [`evaluate_rows`] gives them, all rows in order).
pub fn analyse(study: &Study, spec: &SensitivitySpec, rows: Vec<RowOutputs>) -> Result<SensitivityResult, RunError> {
    analyse_observed(study, spec, rows, &|_| {})
}

/// The bootstrap work of [`analyse_observed`], in the units its `progress` counts: every objective
/// and every frequency of the |M| spectrum, once per resample.
pub fn bootstrap_work(study: &Study, spec: &SensitivitySpec) -> u64 {
    ((crate::study::objectives::OBJECTIVE_COUNT + study.grid.len()) * spec.bootstrap) as u64
}

/// [`analyse`], telling `progress` (from any thread) how much of [`bootstrap_work`] is done.
pub fn analyse_observed(
    study: &Study,
    spec: &SensitivitySpec,
    rows: Vec<RowOutputs>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<SensitivityResult, RunError> {
    let k = spec.inputs.len();
    let n_rows = spec.rows();
    if rows.len() != n_rows {
        return Err(RunError::RowCount {
            expected: n_rows,
            got: rows.len(),
        });
    }
    let missing = PerObjective::from_fn(|o| rows.iter().filter(|r| !r.objectives.get(o).is_finite()).count());
    let spectrum_missing = rows
        .iter()
        .filter(|r| r.apparent_mass_abs_kg.iter().any(|v| !v.is_finite()))
        .count();
    let rows_outside_table = rows.iter().filter(|r| r.table == TablePosition::Extrapolated).count();
    let rows_clamped = rows.iter().filter(|r| r.table == TablePosition::Clamped).count();
    let seed = study.seed ^ 0x5345_4e53; // "SENS": bootstrap stream apart from the design's
    let (scalar, spectrum): (Vec<Vec<f64>>, Vec<Vec<f64>>) = rows
        .into_iter()
        .map(|r| (r.objectives.to_array().to_vec(), r.apparent_mass_abs_kg))
        .unzip();
    let (scalar_idx, scalar_dropped) =
        indices_over_complete_groups(k, spec.base_samples, &scalar, spec, seed, progress)?;
    let (spectrum, _) = indices_over_complete_groups(k, spec.base_samples, &spectrum, spec, seed, progress)?;
    let mut scalar_idx = scalar_idx.into_iter();
    let objectives = PerObjective::from_fn(|_| scalar_idx.next().expect("one per objective"));
    Ok(SensitivityResult {
        objectives,
        spectrum,
        frequency_hz: study.grid.frequency_hz().to_vec(),
        missing,
        dropped_groups: PerObjective::from_fn(|o| scalar_dropped[o.index()]),
        spectrum_missing,
        rows_outside_table,
        rows_clamped,
        rows: n_rows,
    })
}

impl Checker<'_> {
    /// Check `[sensitivity]` and the ranges of `[design]`.
    pub(crate) fn sensitivity(
        &self,
        raw: Option<&RawSensitivity>,
        design: Option<&RawDesign>,
        baseline: &super::design::Baseline,
        setup: PopulationSetup,
    ) -> Result<SensitivitySpec, StudyError> {
        let population = &setup.population;
        let baseline_foams = baseline.foams.clone();
        let baseline = PerVariable {
            thickness_m: baseline.thickness_m,
            density_kg_per_m3: Some(baseline.density_kg_per_m3),
            contact_area_m2: baseline.contact_area_m2,
            plate_mass_kg: Some(baseline.plate_mass_kg),
            excitation_rms_ms2: None,
            suspension_stiffness_n_per_m: baseline.suspension_stiffness_n_per_m,
            suspension_damping_n_s_per_m: baseline.suspension_damping_n_s_per_m,
            suspension_travel_m: baseline.suspension_travel_m,
        };
        let root = KeyPath::root();
        let sk = root.key("sensitivity");
        if population.subjects.is_some() {
            return Err(self.error(
                &root.key("population").key("subjects"),
                "a sensitivity study varies inputs over distributions; give them instead of a subjects file",
            ));
        }
        let dk = root.key("design");
        let r = raw.cloned().unwrap_or_default();
        let mut base = PerVariable::from_fn(|_| f64::NAN);
        let mut candidates: Vec<(String, Input)> = Vec::new();
        let raws = design.map(|d| PerVariable {
            thickness_m: d.thickness_m.clone(),
            density_kg_per_m3: d.density_kg_per_m3.clone(),
            contact_area_m2: d.contact_area_m2.clone(),
            plate_mass_kg: d.plate_mass_kg.clone(),
            excitation_rms_ms2: d.excitation_rms_ms2.clone(),
            suspension_stiffness_n_per_m: d.suspension_stiffness_n_per_m.clone(),
            suspension_damping_n_s_per_m: d.suspension_damping_n_s_per_m.clone(),
            suspension_travel_m: d.suspension_travel_m.clone(),
        });
        if let Some(d) = design {
            for (key, set) in [
                ("doe", d.doe.is_some()),
                ("samples", d.samples.is_some()),
                ("point", !d.point.is_empty()),
            ] {
                if set {
                    return Err(self.error(&dk.key(key), "has no meaning in a sensitivity study"));
                }
            }
        }
        for variable in DesignVariable::ALL {
            let name = variable.column();
            let key = dk.key(name);
            let value = base.get_mut(variable);
            let given = raws.as_ref().and_then(|r| r.get(variable).clone());
            if variable.is_suspension() && given.is_some() && baseline.get(variable).is_none() {
                return Err(self.needs_suspension(&key));
            }
            match given {
                None => *value = baseline.get(variable).unwrap_or(f64::NAN),
                Some(RawVariable::Value(x)) => *value = self.positive(&key, x)?,
                Some(RawVariable::List(_)) => {
                    return Err(self.error(
                        &key,
                        "a sensitivity input is a range { min, max } (uniform), not a list",
                    ));
                }
                Some(RawVariable::Range(rg)) => {
                    self.positive(&key, rg.min)?;
                    self.positive(&key, rg.max)?;
                    if rg.max <= rg.min {
                        return Err(self.error(&key, format!("max must be above min ({}), got {}", rg.min, rg.max)));
                    }
                    *value = 0.5 * (rg.min + rg.max);
                    candidates.push((
                        name.to_owned(),
                        Input::Design {
                            variable,
                            min: rg.min,
                            max: rg.max,
                        },
                    ));
                }
            }
            if variable != DesignVariable::ExcitationRms && !variable.is_suspension() && value.is_nan() {
                return Err(self.error(&root.key("seat").key(name), "is required (or give design a range)"));
            }
        }
        if baseline_foams.varies() {
            candidates.push(("foam".to_owned(), Input::Foam));
        }
        for (index, (name, d)) in population
            .input_names()
            .into_iter()
            .zip(population.inputs())
            .enumerate()
        {
            if d.is_random() {
                candidates.push((name, Input::Occupant { index }));
            }
        }
        let chosen: Vec<(String, Input)> = match &r.inputs {
            None => candidates,
            Some(names) => {
                let mut v = Vec::new();
                for n in names {
                    match candidates.iter().find(|(c, _)| c == n) {
                        Some(c) if !v.iter().any(|(x, _): &(String, Input)| x == n) => v.push(c.clone()),
                        Some(_) => return Err(self.error(&sk.key("inputs"), format!("\"{n}\" is named twice"))),
                        None => {
                            let known: Vec<String> = candidates.iter().map(|(c, _)| format!("\"{c}\"")).collect();
                            return Err(self.error(
                                &sk.key("inputs"),
                                format!("\"{n}\" is not a varying input; varying inputs: {}", known.join(", ")),
                            ));
                        }
                    }
                }
                v
            }
        };
        if chosen.len() < 2 {
            return Err(self.error(
                &sk,
                "needs at least two varying inputs (design ranges or random population inputs)",
            ));
        }
        let base_samples = r.base_samples.unwrap_or(1024);
        if !(16..=1 << 22).contains(&base_samples) {
            return Err(self.error(
                &sk.key("base_samples"),
                format!("must be between 16 and 2^22, got {base_samples}"),
            ));
        }
        let bootstrap = r.bootstrap.unwrap_or(200);
        if !(2..=100_000).contains(&bootstrap) {
            return Err(self.error(
                &sk.key("bootstrap"),
                format!("must be between 2 and 100000, got {bootstrap}"),
            ));
        }
        let confidence = r.confidence.unwrap_or(0.95);
        if !(confidence > 0.0 && confidence < 1.0) {
            return Err(self.error(&sk.key("confidence"), format!("must be in (0, 1), got {confidence}")));
        }
        let (names, inputs) = chosen.into_iter().unzip();
        Ok(SensitivitySpec {
            setup,
            names,
            inputs,
            baseline: base,
            foams: baseline_foams,
            base_samples: base_samples as usize,
            bootstrap: bootstrap as usize,
            confidence,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::sobol::analyse_vector;
    use crate::study::StudyKind;
    use crate::study::objectives::Objective;

    fn small() -> Study {
        let text = include_str!("../../studies/sensitivity.toml")
            .replace("base_samples = 1024", "base_samples = 32")
            .replace("bootstrap = 200", "bootstrap = 20");
        Study::from_toml(std::path::Path::new("studies/sensitivity.toml"), &text).unwrap()
    }

    fn spec(study: &Study) -> &SensitivitySpec {
        match &study.kind {
            StudyKind::Sensitivity(s) => s,
            _ => panic!("a sensitivity study"),
        }
    }

    /// Without failed rows the indices are those of the whole design (what the study wrote before
    /// rows could be dropped, bit for bit); with a few failed rows their groups are dropped and the
    /// indices stay finite and near; with most groups failed they are NaN.
    #[test]
    fn failed_rows_drop_their_groups_only() {
        let study = small();
        let spec = spec(&study);
        let rows = evaluate_rows(&study, spec, 0..spec.rows()).unwrap();
        assert!(rows.iter().all(|r| r.objectives.peak_apparent_mass_kg.is_finite()));
        let full = analyse(&study, spec, rows.clone()).unwrap();
        let design = SaltelliDesign::new(spec.inputs.len(), spec.base_samples, study.seed).unwrap();
        let scalar: Vec<Vec<f64>> = rows.iter().map(|r| vec![r.objectives.peak_apparent_mass_kg]).collect();
        let seed = study.seed ^ 0x5345_4e53;
        let whole = analyse_vector(&design, &scalar, spec.bootstrap, spec.confidence, seed).unwrap();
        assert_eq!(
            format!("{:?}", full.objectives[Objective::PeakApparentMass]),
            format!("{:?}", whole[0])
        );
        assert_eq!(full.dropped_groups[Objective::PeakApparentMass], 0);

        // Two rows of two groups fail (as an invalid body does: no objectives, no curve).
        let stride = spec.inputs.len() + 2;
        let mut failed = rows.clone();
        for r in [2 * stride + 1, 5 * stride + stride - 1] {
            failed[r] = RowOutputs {
                objectives: Objectives::NAN,
                apparent_mass_abs_kg: vec![f64::NAN; study.grid.len()],
                table: TablePosition::Inside,
            };
        }
        let some = analyse(&study, spec, failed.clone()).unwrap();
        assert_eq!(some.missing[Objective::PeakApparentMass], 2);
        assert_eq!(some.dropped_groups[Objective::PeakApparentMass], 2);
        assert_eq!(some.rows_without_output(), 2);
        for (k, (a, b)) in some.objectives[Objective::PeakApparentMass]
            .iter()
            .zip(&full.objectives[Objective::PeakApparentMass])
            .enumerate()
        {
            assert!(a.s1.is_finite() && a.st.is_finite(), "input {k}: {a:?}");
            assert!(
                (a.st - b.st).abs() < 0.2,
                "input {k}: ST {} against {} with every group",
                a.st,
                b.st
            );
        }
        for (a, b) in some.spectrum.iter().flatten().zip(full.spectrum.iter().flatten()) {
            assert_eq!(a.st.is_finite(), b.st.is_finite());
        }

        // With most groups failed there is too little left: NaN, not a number from a handful.
        for j in 0..20 {
            failed[j * stride].objectives = Objectives::NAN;
        }
        let most = analyse(&study, spec, failed).unwrap();
        assert!(
            most.objectives[Objective::PeakApparentMass]
                .iter()
                .all(|i| i.s1.is_nan())
        );
    }
}
