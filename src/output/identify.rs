//! Files of an identification: the study-ready TOML block, the text report, and Parquet tables of
//! measured versus fitted curves and of the fitted parameters.
//!
//! Body: `fit.toml`, `report.txt`, `curves.parquet` (frequency_hz, measured_magnitude_kg,
//! measured_phase_deg, fitted_magnitude_kg, fitted_phase_deg), `parameters.parquet` (parameter,
//! value, standard_error, relative_standard_error).
//! Foam: `dynamic.toml`, `report.txt`, `curves.parquet` (pre_strain, strain_amplitude,
//! frequency_hz, storage_measured_pa, storage_fitted_pa, loss_measured_pa, loss_fitted_pa),
//! `constants.parquet` (one row per operating point: the constants, their residuals, what was fixed),
//! and with a static curve `continuation.parquet` (modulus, parameter, value, standard_error: the
//! continuation law outside the fitted rows, [`crate::identify::continuation`]).

use super::parquet::{OutputError, write_parquet_atomic, write_text_atomic};
use crate::identify::{BodyData, BodyFit, FoamFit, FoamFixed};
use polars::prelude::*;
use std::path::{Path, PathBuf};

fn table(path: &Path, e: PolarsError) -> OutputError {
    OutputError::Table {
        path: path.to_owned(),
        reason: e.to_string(),
    }
}

/// Write the files of a body fit into `dir`.
pub fn write_body(
    fit: &BodyFit,
    data: &BodyData,
    dir: &Path,
    meta: &[(String, String)],
) -> Result<Vec<PathBuf>, OutputError> {
    let mut out = Vec::new();
    let toml = dir.join("fit.toml");
    write_text_atomic(&toml, &fit.to_toml())?;
    out.push(toml);
    let report = dir.join("report.txt");
    write_text_atomic(&report, &fit.report())?;
    out.push(report);

    let curve = fit.fitted_curve(data.frequency_hz());
    let path = dir.join("curves.parquet");
    let n = data.len();
    let mut df = DataFrame::new(
        n,
        vec![
            Column::new("frequency_hz".into(), data.frequency_hz().to_vec()),
            Column::new("measured_magnitude_kg".into(), data.magnitude_kg().to_vec()),
            Column::new("measured_phase_deg".into(), data.phase_deg().to_vec()),
            Column::new("fitted_magnitude_kg".into(), curve.magnitude_kg),
            Column::new("fitted_phase_deg".into(), curve.phase_deg),
        ],
    )
    .map_err(|e| table(&path, e))?;
    write_parquet_atomic(&path, &mut df, meta)?;
    out.push(path);

    let mut names = vec!["static_mass_kg".to_owned(), "frame_mass_kg".to_owned()];
    let mut est = vec![fit.static_mass_kg, fit.frame_mass_kg];
    for (p, b) in fit.branches.iter().enumerate() {
        for (name, e) in [
            ("mass_kg", b.mass_kg),
            ("stiffness_n_per_m", b.stiffness_n_per_m),
            ("damping_n_s_per_m", b.damping_n_s_per_m),
            ("frequency_hz", b.frequency_hz),
            ("damping_ratio", b.damping_ratio),
        ] {
            names.push(format!("branch{}_{name}", p + 1));
            est.push(e);
        }
    }
    let path = dir.join("parameters.parquet");
    let mut df = DataFrame::new(
        names.len(),
        vec![
            Column::new("parameter".into(), names),
            Column::new("value".into(), est.iter().map(|e| e.value).collect::<Vec<_>>()),
            Column::new(
                "standard_error".into(),
                est.iter().map(|e| e.standard_error).collect::<Vec<_>>(),
            ),
            Column::new(
                "relative_standard_error".into(),
                est.iter().map(|e| e.relative_standard_error()).collect::<Vec<_>>(),
            ),
        ],
    )
    .map_err(|e| table(&path, e))?;
    write_parquet_atomic(&path, &mut df, meta)?;
    out.push(path);
    Ok(out)
}

/// Write the files of a foam fit into `dir`.
pub fn write_foam(fit: &FoamFit, dir: &Path, meta: &[(String, String)]) -> Result<Vec<PathBuf>, OutputError> {
    let mut out = Vec::new();
    let toml = dir.join("dynamic.toml");
    write_text_atomic(&toml, &fit.to_toml())?;
    out.push(toml);
    let report = dir.join("report.txt");
    write_text_atomic(&report, &fit.report())?;
    out.push(report);

    let path = dir.join("curves.parquet");
    write_foam_curves(fit, &path, meta)?;
    out.push(path);
    write_foam_constants(fit, &dir.join("constants.parquet"), meta)?;
    out.push(dir.join("constants.parquet"));
    if let Ok(c) = &fit.continuation {
        let path = dir.join("continuation.parquet");
        write_continuation(c, &path, meta)?;
        out.push(path);
    }
    Ok(out)
}

/// The fitted continuation law: one row per (modulus, parameter) with its standard error.
pub fn write_continuation(
    fit: &crate::identify::ContinuationFit,
    path: &Path,
    meta: &[(String, String)],
) -> Result<(), OutputError> {
    let rows = fit.parameters();
    let n = rows.len();
    let mut df = DataFrame::new(
        n,
        vec![
            Column::new("modulus".into(), rows.iter().map(|r| r.0).collect::<Vec<_>>()),
            Column::new("parameter".into(), rows.iter().map(|r| r.1).collect::<Vec<_>>()),
            Column::new("value".into(), rows.iter().map(|r| r.2.value).collect::<Vec<_>>()),
            Column::new(
                "standard_error".into(),
                rows.iter().map(|r| r.2.standard_error).collect::<Vec<Option<f64>>>(),
            ),
        ],
    )
    .map_err(|e| table(path, e))?;
    write_parquet_atomic(path, &mut df, meta)
}

/// Measured versus fitted storage and loss moduli of every operating point.
pub fn write_foam_curves(fit: &FoamFit, path: &Path, meta: &[(String, String)]) -> Result<(), OutputError> {
    let curves = fit.curves();
    let (mut e, mut a, mut f) = (Vec::<f64>::new(), Vec::<f64>::new(), Vec::<f64>::new());
    let (mut sm, mut sf, mut lm, mut lf) = (
        Vec::<f64>::new(),
        Vec::<f64>::new(),
        Vec::<f64>::new(),
        Vec::<f64>::new(),
    );
    for c in &curves {
        let n = c.frequency_hz.len();
        e.extend(std::iter::repeat_n(c.pre_strain, n));
        a.extend(std::iter::repeat_n(c.strain_amplitude, n));
        f.extend_from_slice(&c.frequency_hz);
        sm.extend_from_slice(&c.storage_measured_pa);
        sf.extend_from_slice(&c.storage_fitted_pa);
        lm.extend_from_slice(&c.loss_measured_pa);
        lf.extend_from_slice(&c.loss_fitted_pa);
    }
    let n = f.len();
    let mut df = DataFrame::new(
        n,
        vec![
            Column::new("pre_strain".into(), e),
            Column::new("strain_amplitude".into(), a),
            Column::new("frequency_hz".into(), f),
            Column::new("storage_measured_pa".into(), sm),
            Column::new("storage_fitted_pa".into(), sf),
            Column::new("loss_measured_pa".into(), lm),
            Column::new("loss_fitted_pa".into(), lf),
        ],
    )
    .map_err(|e| table(path, e))?;
    write_parquet_atomic(path, &mut df, meta)
}

/// The fitted constants, residuals and the fixed quantity of every operating point.
pub fn write_foam_constants(fit: &FoamFit, path: &Path, meta: &[(String, String)]) -> Result<(), OutputError> {
    let g = &fit.groups;
    let col = |name: &str, v: Vec<f64>| Column::new(name.into(), v);
    let mut df = DataFrame::new(
        g.len(),
        vec![
            col("pre_strain", g.iter().map(|x| x.pre_strain).collect()),
            col("strain_amplitude", g.iter().map(|x| x.strain_amplitude).collect()),
            col("k_pa", g.iter().map(|x| x.constants.k_pa()).collect()),
            col("alpha", g.iter().map(|x| x.constants.alpha()).collect()),
            col("b_s_alpha", g.iter().map(|x| x.constants.b_s_alpha()).collect()),
            col("c1_pa", g.iter().map(|x| x.constants.c1_pa()).collect()),
            col("c2_pa_s_alpha", g.iter().map(|x| x.constants.c2_pa_s_alpha()).collect()),
            col("alpha_se", g.iter().map(|x| x.standard_errors.alpha).collect()),
            col("b_s_alpha_se", g.iter().map(|x| x.standard_errors.b_s_alpha).collect()),
            col(
                "storage_rms_relative",
                g.iter().map(|x| x.storage_rms_relative).collect(),
            ),
            col("loss_rms_relative", g.iter().map(|x| x.loss_rms_relative).collect()),
            Column::new(
                "fixed".into(),
                g.iter()
                    .map(|x| match x.fixed {
                        FoamFixed::KFromStaticCurve { clamped, .. } => {
                            format!("k from static curve{}", if clamped { " (clamped)" } else { "" })
                        }
                        FoamFixed::C1 { requested_pa, clamped } => {
                            format!("C1 = {requested_pa} Pa{}", if clamped { " (clamped)" } else { "" })
                        }
                    })
                    .collect::<Vec<_>>(),
            ),
        ],
    )
    .map_err(|e| table(path, e))?;
    write_parquet_atomic(path, &mut df, meta)
}
