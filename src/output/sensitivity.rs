//! Tables of a sensitivity study: `sobol.parquet` (one row per input × objective) and
//! `sobol_spectrum.parquet` (one row per input × frequency of |M|). `s1_conf` and `st_conf` are
//! half-widths of the bootstrap intervals (`*_lo`, `*_hi` give the intervals themselves).

use super::montecarlo::metadata;
use super::parquet::{OutputError, write_parquet_atomic};
use crate::algo::sobol::Indices;
use crate::study::Study;
use crate::study::objectives::Objective;
use crate::study::sensitivity::{SensitivityResult, SensitivitySpec};
use polars::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn index_columns(rows: &[&Indices], cols: &mut Vec<Column>) {
    let f = |g: &dyn Fn(&Indices) -> f64| rows.iter().map(|i| g(i)).collect::<Vec<f64>>();
    cols.push(Column::new("s1".into(), f(&|i| i.s1)));
    cols.push(Column::new(
        "s1_conf".into(),
        f(&|i| 0.5 * (i.s1_conf.hi - i.s1_conf.lo)),
    ));
    cols.push(Column::new("s1_lo".into(), f(&|i| i.s1_conf.lo)));
    cols.push(Column::new("s1_hi".into(), f(&|i| i.s1_conf.hi)));
    cols.push(Column::new("st".into(), f(&|i| i.st)));
    cols.push(Column::new(
        "st_conf".into(),
        f(&|i| 0.5 * (i.st_conf.hi - i.st_conf.lo)),
    ));
    cols.push(Column::new("st_lo".into(), f(&|i| i.st_conf.lo)));
    cols.push(Column::new("st_hi".into(), f(&|i| i.st_conf.hi)));
}

/// `sobol.parquet`'s table.
pub fn sobol_frame(spec: &SensitivitySpec, r: &SensitivityResult) -> PolarsResult<DataFrame> {
    let names = &spec.names;
    let (mut input, mut output, mut missing, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // A sensitivity study has no [signal]: the time-domain objectives are not measured.
    for objective in Objective::measured(false) {
        for (k, name) in names.iter().enumerate() {
            input.push(name.clone());
            output.push(objective.column().to_owned());
            missing.push(r.missing[objective] as u64);
            idx.push(&r.objectives[objective][k]);
        }
    }
    let n = input.len();
    let mut cols = vec![Column::new("input".into(), input), Column::new("output".into(), output)];
    index_columns(&idx, &mut cols);
    cols.push(Column::new("rows_without_output".into(), missing));
    cols.push(Column::new(
        "rows_outside_table".into(),
        vec![r.rows_outside_table as u64; n],
    ));
    cols.push(Column::new("rows_clamped".into(), vec![r.rows_clamped as u64; n]));
    DataFrame::new(n, cols)
}

/// `sobol_spectrum.parquet`'s table.
pub fn spectrum_frame(spec: &SensitivitySpec, r: &SensitivityResult) -> PolarsResult<DataFrame> {
    let names = &spec.names;
    let (mut freq, mut input, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for (j, f) in r.frequency_hz.iter().enumerate() {
        for (k, name) in names.iter().enumerate() {
            freq.push(*f);
            input.push(name.clone());
            idx.push(&r.spectrum[j][k]);
        }
    }
    let n = freq.len();
    let mut cols = vec![
        Column::new("frequency_hz".into(), freq),
        Column::new("input".into(), input),
        Column::new("output".into(), vec!["apparent_mass_abs_kg"; n]),
    ];
    index_columns(&idx, &mut cols);
    DataFrame::new(n, cols)
}

/// Write both tables.
pub fn write(
    study: &Study,
    spec: &SensitivitySpec,
    r: &SensitivityResult,
    dir: &Path,
) -> Result<Vec<PathBuf>, OutputError> {
    let meta = metadata(study);
    let mut out = Vec::new();
    for (name, df) in [
        ("sobol.parquet", sobol_frame(spec, r)),
        ("sobol_spectrum.parquet", spectrum_frame(spec, r)),
    ] {
        let path = dir.join(name);
        let mut df = df.map_err(|e| OutputError::Table {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        write_parquet_atomic(&path, &mut df, &meta)?;
        out.push(path);
    }
    Ok(out)
}

/// The Sobol table of the main objectives as text.
pub fn summary_text(spec: &SensitivitySpec, r: &SensitivityResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} evaluations ({} base samples × ({} inputs + 2)); {:.0} % bootstrap intervals",
        r.rows,
        spec.base_samples,
        spec.names.len(),
        100.0 * spec.confidence
    );
    if spec.setup.population.cholesky.is_some() {
        s.push_str("note: [population.correlation] is ignored (Sobol' indices assume independent inputs)\n");
    }
    if r.rows_outside_table > 0 || r.rows_clamped > 0 {
        let _ = writeln!(
            s,
            "foam table: {} of {} rows ({:.1} %) outside it, constants continued by the continuation law; {} clamped to its edge",
            r.rows_outside_table,
            r.rows,
            100.0 * r.rows_outside_table as f64 / r.rows.max(1) as f64,
            r.rows_clamped
        );
    }
    for objective in [
        Objective::PeakApparentMass,
        Objective::PeakFrequency,
        Objective::SeatValue,
    ] {
        let _ = writeln!(s, "{}:", objective.column());
        let (missing, dropped) = (r.missing[objective], r.dropped_groups[objective]);
        let defined = r.objectives[objective].iter().any(|i| !i.s1.is_nan());
        if missing == r.rows {
            let _ = writeln!(
                s,
                "  no row has a value (an ISO objective needs an [excitation]): indices undefined"
            );
            continue;
        }
        if missing > 0 && !defined {
            let _ = writeln!(
                s,
                "  {missing} rows without a value in {dropped} of {} base-sample groups: too few groups left, indices undefined",
                spec.base_samples
            );
            continue;
        }
        if missing > 0 {
            let _ = writeln!(
                s,
                "  {missing} rows without a value: {dropped} of {} base-sample groups dropped, indices from the {} left",
                spec.base_samples,
                spec.base_samples - dropped
            );
        }
        for (k, name) in spec.names.iter().enumerate() {
            let i = &r.objectives[objective][k];
            let _ = writeln!(
                s,
                "  {name:<26} S1 {:>6.3} ± {:.3}   ST {:>6.3} ± {:.3}",
                i.s1,
                0.5 * (i.s1_conf.hi - i.s1_conf.lo),
                i.st,
                0.5 * (i.st_conf.hi - i.st_conf.lo)
            );
        }
    }
    s
}
