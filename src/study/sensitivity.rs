//! `kind = "sensitivity"`: which inputs drive which objective — Sobol' first-order and total
//! indices over design variables and occupant traits together.
//!
//! Inputs: every design variable given a range `{ min, max }` in `[design]` (uniform over it) and
//! every random input of `[population]` (its own distribution, by inverse CDF), or the subset named
//! in `[sensitivity] inputs`; the others stay at their value or their median. A Saltelli design of
//! N base samples on a scrambled Sobol' sequence gives N·(k + 2) evaluations ([`crate::algo::sobol`]);
//! S1 uses Saltelli et al. (2010), ST Jansen (1999), both with percentile-bootstrap intervals.
//!
//! Outputs: every per-sample objective of [`super::montecarlo::OBJECTIVES`], and |M| at every
//! frequency of the study grid (which input drives which part of the spectrum).
//!
//! Sobol' indices assume independent inputs: a `[population.correlation]` is ignored here (and
//! said so in the summary). A row whose operating point cannot be derived has no objectives; the
//! indices of an output with any such row are reported as NaN with the count, so use
//! `outside_table = "clamp"` (flagged) for wide input ranges.

use super::design::{Design, VARIABLES};
use super::montecarlo::{DesignContext, OBJECTIVES, Scratch, Status, evaluate_occupant};
use super::population::OccupantSample;
use crate::algo::sobol::{Indices, SaltelliDesign, analyse_vector};
use super::spec::{RawDesign, RawSensitivity, RawVariable};
use super::{Checker, KeyPath, Study, StudyError};
use rayon::prelude::*;

/// One input of the analysis.
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    /// Design variable `VARIABLES[index]`, uniform over [min, max].
    Design { index: usize, min: f64, max: f64 },
    /// Population input `Population::inputs()[index]`.
    Occupant { index: usize },
}

/// The checked analysis settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivitySpec {
    pub names: Vec<String>,
    pub inputs: Vec<Input>,
    /// Baseline design values (VARIABLES order; excitation NaN when not set).
    pub baseline: [f64; 5],
    pub base_samples: usize,
    pub bootstrap: usize,
    pub confidence: f64,
}

/// The result: indices per scalar objective and per frequency of |M|.
#[derive(Debug, Clone)]
pub struct SensitivityResult {
    /// `[objective][input]`.
    pub objectives: Vec<Vec<Indices>>,
    /// `[frequency][input]`.
    pub spectrum: Vec<Vec<Indices>>,
    pub frequency_hz: Vec<f64>,
    /// Rows without objectives (per objective).
    pub missing: Vec<usize>,
    pub rows: usize,
}

/// One design row's outputs: the objectives ([`OBJECTIVES`] order) and |M| on the study grid.
pub type RowOutputs = (Vec<f64>, Vec<f64>);

/// Rows of the study's Saltelli design: N (k + 2).
pub fn row_count(study: &Study) -> Result<usize, String> {
    let spec = study.sensitivity.as_ref().ok_or("not a sensitivity study")?;
    Ok(spec.base_samples * (spec.inputs.len() + 2))
}

/// Outputs of design rows `range`, in row order: per row the objectives ([`OBJECTIVES`] order) and
/// |M| on the study grid (NaN where a row has none). Evaluated in parallel; the values depend only
/// on the study and the row index.
pub fn evaluate_rows(study: &Study, range: std::ops::Range<usize>) -> Result<Vec<RowOutputs>, String> {
    let spec = study.sensitivity.as_ref().ok_or("not a sensitivity study")?;
    let mc = study.monte_carlo.as_ref().ok_or("the study has no population")?;
    let k = spec.inputs.len();
    let design = SaltelliDesign::new(k, spec.base_samples, study.seed).map_err(|e| e.to_string())?;
    let population_inputs = mc.population.inputs();
    let grid_len = study.grid.len();
    Ok(range
        .into_par_iter()
        .map(|r| {
            let u = design.row(r);
            let mut values = spec.baseline;
            let mut occ: Vec<f64> = population_inputs.iter().map(|d| d.median()).collect();
            for (input, &ui) in spec.inputs.iter().zip(&u) {
                match input {
                    Input::Design { index, min, max } => values[*index] = min + (max - min) * ui,
                    Input::Occupant { index } => occ[*index] = population_inputs[*index].inverse_cdf(ui),
                }
            }
            let d = Design {
                id: r as u64,
                name: format!("row {r}"),
                thickness_m: values[0],
                density_kg_per_m3: values[1],
                contact_area_m2: values[2],
                plate_mass_kg: values[3],
                excitation_rms_ms2: (!values[4].is_nan()).then_some(values[4]),
            };
            let occupant = OccupantSample {
                body_mass_kg: occ[0],
                seat_load_fraction: occ[1],
                branches: occ[2..].chunks(3).map(|c| (c[0], c[1], c[2])).collect(),
            };
            let nan = (vec![f64::NAN; OBJECTIVES.len()], vec![f64::NAN; grid_len]);
            let Ok(ctx) = DesignContext::new(study, &d) else {
                return nan;
            };
            let mut scratch = Scratch::new(&ctx);
            let row = evaluate_occupant(&ctx, r as u64, occupant, &mut scratch);
            if row.status == Status::Failed || !row.objectives[0].is_finite() {
                return (row.objectives.to_vec(), vec![f64::NAN; grid_len]);
            }
            let c = &scratch.curve;
            let m_abs = (0..c.len()).map(|i| c.apparent_mass_abs_kg(i)).collect();
            (row.objectives.to_vec(), m_abs)
        })
        .collect())
}

/// Run the analysis; `progress` gets the number of rows done per chunk.
pub fn run(study: &Study, progress: &dyn Fn(u64)) -> Result<SensitivityResult, String> {
    let n_rows = row_count(study)?;
    let chunk = 1024;
    let mut scalar: Vec<Vec<f64>> = Vec::with_capacity(n_rows);
    let mut spectrum: Vec<Vec<f64>> = Vec::with_capacity(n_rows);
    let mut start = 0;
    while start < n_rows {
        let end = (start + chunk).min(n_rows);
        let rows = evaluate_rows(study, start..end)?;
        for (s, m) in rows {
            scalar.push(s);
            spectrum.push(m);
        }
        progress((end - start) as u64);
        start = end;
    }
    analyse(study, scalar, spectrum)
}

/// Sobol' indices from every row's outputs (as [`evaluate_rows`] gives them, all rows in order).
pub fn analyse(
    study: &Study,
    mut scalar: Vec<Vec<f64>>,
    mut spectrum: Vec<Vec<f64>>,
) -> Result<SensitivityResult, String> {
    let spec = study.sensitivity.as_ref().ok_or("not a sensitivity study")?;
    let k = spec.inputs.len();
    let design = SaltelliDesign::new(k, spec.base_samples, study.seed).map_err(|e| e.to_string())?;
    let n_rows = design.rows();
    if scalar.len() != n_rows || spectrum.len() != n_rows {
        return Err(format!("expected {n_rows} rows of outputs, got {}", scalar.len()));
    }
    let missing: Vec<usize> = (0..OBJECTIVES.len())
        .map(|j| scalar.iter().filter(|r| !r[j].is_finite()).count())
        .collect();
    // Components with missing rows get NaN indices (analyse_vector would reject NaN): zero them
    // out and overwrite their indices afterwards.
    let clean = |rows: &mut Vec<Vec<f64>>| -> Vec<bool> {
        let m = rows.first().map(Vec::len).unwrap_or(0);
        let bad: Vec<bool> = (0..m).map(|j| rows.iter().any(|r| !r[j].is_finite())).collect();
        for r in rows.iter_mut() {
            for (j, b) in bad.iter().enumerate() {
                if *b {
                    r[j] = 0.0;
                }
            }
        }
        bad
    };
    let nan_indices = Indices {
        s1: f64::NAN,
        s1_conf: crate::algo::sobol::ConfidenceInterval {
            lo: f64::NAN,
            hi: f64::NAN,
        },
        st: f64::NAN,
        st_conf: crate::algo::sobol::ConfidenceInterval {
            lo: f64::NAN,
            hi: f64::NAN,
        },
    };
    let bad_scalar = clean(&mut scalar);
    let bad_spectrum = clean(&mut spectrum);
    let seed = study.seed ^ 0x5345_4e53; // "SENS": bootstrap stream apart from the design's
    let mut objectives =
        analyse_vector(&design, &scalar, spec.bootstrap, spec.confidence, seed).map_err(|e| e.to_string())?;
    let mut spec_idx =
        analyse_vector(&design, &spectrum, spec.bootstrap, spec.confidence, seed).map_err(|e| e.to_string())?;
    for (j, b) in bad_scalar.iter().enumerate() {
        if *b {
            objectives[j] = vec![nan_indices; k];
        }
    }
    for (j, b) in bad_spectrum.iter().enumerate() {
        if *b {
            spec_idx[j] = vec![nan_indices; k];
        }
    }
    Ok(SensitivityResult {
        objectives,
        spectrum: spec_idx,
        frequency_hz: study.grid.frequency_hz().to_vec(),
        missing,
        rows: n_rows,
    })
}

impl Checker<'_> {
    /// Check `[sensitivity]` and the ranges of `[design]`.
    pub(crate) fn sensitivity(
        &self,
        raw: Option<&RawSensitivity>,
        design: Option<&RawDesign>,
        baseline: [Option<f64>; 5],
        population: &super::population::Population,
    ) -> Result<SensitivitySpec, StudyError> {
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
        let mut base = [f64::NAN; 5];
        let mut candidates: Vec<(String, Input)> = Vec::new();
        let raws = design.map(|d| {
            [
                d.thickness_m.clone(),
                d.density_kg_per_m3.clone(),
                d.contact_area_m2.clone(),
                d.plate_mass_kg.clone(),
                d.excitation_rms_ms2.clone(),
            ]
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
        for j in 0..5 {
            let key = dk.key(VARIABLES[j]);
            match raws.as_ref().and_then(|r| r[j].clone()) {
                None => base[j] = baseline[j].unwrap_or(f64::NAN),
                Some(RawVariable::Value(x)) => base[j] = self.positive(&key, x)?,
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
                    base[j] = 0.5 * (rg.min + rg.max);
                    candidates.push((
                        VARIABLES[j].to_owned(),
                        Input::Design {
                            index: j,
                            min: rg.min,
                            max: rg.max,
                        },
                    ));
                }
            }
            if j < 4 && base[j].is_nan() {
                return Err(self.error(
                    &root.key("seat").key(VARIABLES[j]),
                    "is required (or give design a range)",
                ));
            }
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
            names,
            inputs,
            baseline: base,
            base_samples: base_samples as usize,
            bootstrap: bootstrap as usize,
            confidence,
        })
    }
}
