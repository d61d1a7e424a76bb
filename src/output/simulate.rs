//! Tables of a simulate study: `signals.parquet` (one row per case and sample), `summary.parquet`
//! (one row per case), and the terminal summary. A case whose fixed strain amplitude is more than
//! 2× off its simulated r.m.s. strain is flagged in both (`amplitude_mismatch`, a warning line).

use super::evaluate::provenance;
use super::parquet::{OutputError, write_parquet_atomic};
use crate::study::Study;
use crate::study::simulate::{AMPLITUDE_MISMATCH_FACTOR, SimulateCaseResult, SimulateResult, SimulateSpec};
use polars::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn table_error(path: &Path, e: PolarsError) -> OutputError {
    OutputError::Table {
        path: path.to_owned(),
        reason: e.to_string(),
    }
}

/// The time histories: `case`, `time_s`, `floor_acceleration_m_s2`, `seat_acceleration_m_s2`,
/// `floor_weighted_m_s2`, `seat_weighted_m_s2`, `seat_running_rms_ms2`, `cushion_strain` (null on
/// the rigid seat), `in_contact`.
pub fn signals_frame(spec: &SimulateSpec, result: &SimulateResult) -> PolarsResult<DataFrame> {
    let n = spec.signal.acceleration_m_s2.len();
    let rows = n * result.cases.len();
    let mut case = Vec::with_capacity(rows);
    let mut time = Vec::with_capacity(rows);
    let (mut floor, mut seat, mut floor_w, mut seat_w, mut running, mut strain, mut contact) = (
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
        Vec::with_capacity(rows),
    );
    let dt = spec.signal.dt_s();
    for c in &result.cases {
        let cushion = c.resolved.system.cushion().is_some();
        for i in 0..n {
            case.push(c.resolved.case.name.as_str());
            time.push(i as f64 * dt);
            floor.push(spec.signal.acceleration_m_s2[i]);
            seat.push(c.seat_acceleration_m_s2[i]);
            floor_w.push(c.floor_weighted_m_s2[i]);
            seat_w.push(c.seat_weighted_m_s2[i]);
            running.push(c.seat_running_rms_ms2[i]);
            strain.push(cushion.then_some(c.cushion_strain[i]));
            contact.push(c.in_contact[i]);
        }
    }
    DataFrame::new(
        rows,
        vec![
            Column::new("case".into(), case),
            Column::new("time_s".into(), time),
            Column::new("floor_acceleration_m_s2".into(), floor),
            Column::new("seat_acceleration_m_s2".into(), seat),
            Column::new("floor_weighted_m_s2".into(), floor_w),
            Column::new("seat_weighted_m_s2".into(), seat_w),
            Column::new("seat_running_rms_ms2".into(), running),
            Column::new("cushion_strain".into(), strain),
            Column::new("in_contact".into(), contact),
        ]
        .into_iter()
        .chain(suspension_signals(result, n))
        .collect(),
    )
}

/// The plate's columns of the time histories in a study with a `[suspension]` (null for a case
/// without one): `suspension_travel_m`, `plate_acceleration_m_s2`, `end_stop_force_n`.
fn suspension_signals(result: &SimulateResult, n: usize) -> Vec<Column> {
    if result.cases.iter().all(|c| c.suspension.is_none()) {
        return Vec::new();
    }
    type Pick = fn(&crate::study::simulate::SuspensionTrack) -> &[f64];
    let picks: [(&str, Pick); 3] = [
        ("suspension_travel_m", |t| &t.travel_m),
        ("plate_acceleration_m_s2", |t| &t.plate_acceleration_m_s2),
        ("end_stop_force_n", |t| &t.end_stop_force_n),
    ];
    picks
        .iter()
        .map(|(name, pick)| {
            let values: Vec<Option<f64>> = result
                .cases
                .iter()
                .flat_map(|c| (0..n).map(move |i| c.suspension.as_ref().map(|t| pick(t)[i])))
                .collect();
            Column::new((*name).into(), values)
        })
        .collect()
}

/// One row per case: the metrics of the contract, then how it was simulated and the
/// operating point (the columns of an evaluate summary).
pub fn summary_frame(spec: &SimulateSpec, result: &SimulateResult) -> PolarsResult<DataFrame> {
    let cases = &result.cases;
    let n = cases.len();
    let f =
        |g: &dyn Fn(&crate::study::simulate::SimulateCaseResult) -> f64| -> Vec<f64> { cases.iter().map(g).collect() };
    let cushion_f = |g: &dyn Fn(&crate::study::simulate::SimulateCaseResult) -> f64| -> Vec<Option<f64>> {
        cases
            .iter()
            .map(|c| c.resolved.system.cushion().is_some().then(|| g(c)))
            .collect()
    };
    let ops: Vec<_> = cases.iter().map(|c| c.resolved.operating_point.as_ref()).collect();
    let op = |g: &dyn Fn(&crate::seat::CushionOperatingPoint) -> f64| -> Vec<Option<f64>> {
        ops.iter().map(|o| o.map(g)).collect()
    };
    let cushions: Vec<_> = cases.iter().map(|c| c.resolved.system.cushion()).collect();
    let duration = spec.signal.duration_s();
    let cols = vec![
        Column::new(
            "case".into(),
            cases.iter().map(|c| c.resolved.case.name.as_str()).collect::<Vec<_>>(),
        ),
        Column::new(
            "cushion".into(),
            cushions.iter().map(|c| c.is_some()).collect::<Vec<_>>(),
        ),
        Column::new(
            "foam".into(),
            cases.iter().map(|c| c.resolved.foam.clone()).collect::<Vec<_>>(),
        ),
        Column::new("duration_s".into(), vec![duration; n]),
        Column::new("sample_rate_hz".into(), vec![spec.signal.sample_rate_hz; n]),
        Column::new("floor_weighted_rms_ms2".into(), f(&|c| c.floor.weighted_rms_ms2)),
        Column::new("seat_weighted_rms_ms2".into(), f(&|c| c.seat.weighted_rms_ms2)),
        Column::new("seat_value".into(), f(&|c| c.seat_value())),
        Column::new("floor_vdv_m_s1_75".into(), f(&|c| c.floor.vdv_m_s1_75)),
        Column::new("seat_vdv_m_s1_75".into(), f(&|c| c.seat.vdv_m_s1_75)),
        Column::new("vdv_seat_value".into(), f(&|c| c.vdv_seat_value())),
        Column::new("floor_mtvv_ms2".into(), f(&|c| c.floor.mtvv_ms2)),
        Column::new("seat_mtvv_ms2".into(), f(&|c| c.seat.mtvv_ms2)),
        Column::new("floor_crest_factor".into(), f(&|c| c.floor.crest_factor)),
        Column::new("seat_crest_factor".into(), f(&|c| c.seat.crest_factor)),
        Column::new("mtvv_ratio".into(), f(&|c| c.seat.mtvv_ratio)),
        Column::new("vdv_ratio".into(), f(&|c| c.seat.vdv_ratio)),
        Column::new(
            "additional_methods_required".into(),
            cases
                .iter()
                .map(|c| c.seat.additional_methods_required || c.floor.additional_methods_required)
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "max_cushion_strain".into(),
            cushion_f(&|c| c.contact.max_cushion_strain),
        ),
        Column::new("lift_off_s".into(), cushion_f(&|c| c.contact.lift_off_s)),
        Column::new("bottoming_s".into(), cushion_f(&|c| c.contact.bottoming_s)),
        Column::new(
            "lift_off_events".into(),
            cases
                .iter()
                .map(|c| c.resolved.system.cushion().map(|_| c.contact.lift_off_events))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "bottoming_events".into(),
            cases
                .iter()
                .map(|c| c.resolved.system.cushion().map(|_| c.contact.bottoming_events))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "foam_model".into(),
            cases
                .iter()
                .map(|c| c.resolved.system.cushion().map(|_| c.foam_model.as_str()))
                .collect::<Vec<_>>(),
        ),
        Column::new("signal".into(), vec![spec.signal.label.as_str(); n]),
        Column::new("weighting".into(), vec![spec.weighting.to_string(); n]),
        Column::new("preroll_s".into(), vec![spec.preroll_s; n]),
        Column::new("time_step_s".into(), f(&|c| c.time_step_s)),
        Column::new("floor_unweighted_rms_ms2".into(), vec![spec.signal.rms_m_s2(); n]),
        Column::new(
            "frequency_domain_seat_value".into(),
            cases
                .iter()
                .map(|c| c.frequency_domain.as_ref().map(|m| m.value.seat))
                .collect::<Vec<_>>(),
        ),
        Column::new("pre_strain".into(), op(&|o| o.pre_strain)),
        Column::new("strain_amplitude".into(), op(&|o| o.strain_amplitude)),
        Column::new("simulated_rms_strain".into(), cushion_f(&|c| c.simulated_rms_strain)),
        Column::new(
            "amplitude_mismatch".into(),
            cases.iter().map(|c| c.amplitude_mismatch()).collect::<Vec<_>>(),
        ),
        Column::new("static_deflection_m".into(), op(&|o| o.static_deflection_m)),
        Column::new("seat_stress_pa".into(), op(&|o| o.seat_stress_pa)),
        Column::new(
            "thickness_m".into(),
            cushions.iter().map(|c| c.map(|c| c.thickness_m())).collect::<Vec<_>>(),
        ),
        Column::new(
            "contact_area_m2".into(),
            cushions
                .iter()
                .map(|c| c.map(|c| c.contact_area_m2()))
                .collect::<Vec<_>>(),
        ),
        Column::new("density_kg_per_m3".into(), op(&|o| o.density_kg_per_m3)),
        Column::new("plate_mass_kg".into(), f(&|c| c.resolved.system.plate_mass_kg())),
        Column::new("k_pa".into(), op(&|o| o.constants.k_pa())),
        Column::new("alpha".into(), op(&|o| o.constants.alpha())),
        Column::new("b_s_alpha".into(), op(&|o| o.constants.b_s_alpha())),
        Column::new("c1_pa".into(), op(&|o| o.constants.c1_pa())),
        Column::new("c2_pa_s_alpha".into(), op(&|o| o.constants.c2_pa_s_alpha())),
        Column::new(
            "operating_point_clamped".into(),
            ops.iter()
                .map(|o| o.and_then(|o| o.clamped.map(|c| c.to_string())))
                .collect::<Vec<Option<String>>>(),
        ),
        Column::new(
            "operating_point_extrapolated".into(),
            ops.iter()
                .map(|o| o.and_then(|o| o.extrapolated.map(|c| c.to_string())))
                .collect::<Vec<Option<String>>>(),
        ),
        Column::new("signal_notes".into(), vec![spec.signal.notes.join("; "); n]),
    ];
    let mut cols = cols;
    cols.extend(super::evaluate::exposure_columns(
        &cases.iter().map(|c| c.exposure.as_ref()).collect::<Vec<_>>(),
    ));
    if cases.iter().any(|c| c.suspension.is_some()) {
        let track = |g: &dyn Fn(&crate::study::simulate::SuspensionTrack) -> f64| -> Vec<Option<f64>> {
            cases.iter().map(|c| c.suspension.as_ref().map(g)).collect()
        };
        cols.extend([
            Column::new(
                "max_suspension_travel_m".into(),
                track(&|t| t.summary.max_suspension_travel_m),
            ),
            Column::new(
                "end_stop_impacts".into(),
                cases
                    .iter()
                    .map(|c| c.suspension.as_ref().map(|t| t.summary.end_stop_impacts))
                    .collect::<Vec<_>>(),
            ),
            Column::new(
                "max_end_stop_force_n".into(),
                track(&|t| t.summary.max_end_stop_force_n),
            ),
            Column::new("end_stop_s".into(), track(&|t| t.summary.end_stop_s)),
            Column::new("suspension_dissipated_j".into(), track(&|t| t.dissipated_j)),
            Column::new(
                "extension_clearance_m".into(),
                cases
                    .iter()
                    .map(|c| c.resolved.suspension.map(|l| l.clearances.extension_m))
                    .collect::<Vec<_>>(),
            ),
            Column::new(
                "compression_clearance_m".into(),
                cases
                    .iter()
                    .map(|c| c.resolved.suspension.map(|l| l.clearances.compression_m))
                    .collect::<Vec<_>>(),
            ),
        ]);
    }
    DataFrame::new(n, cols)
}

/// Write `signals.parquet` and `summary.parquet` into `dir`; returns the paths written.
pub fn write(
    study: &Study,
    spec: &SimulateSpec,
    result: &SimulateResult,
    dir: &Path,
) -> Result<Vec<PathBuf>, OutputError> {
    let meta = provenance(study);
    let signals = dir.join("signals.parquet");
    let mut df = signals_frame(spec, result).map_err(|e| table_error(&signals, e))?;
    write_parquet_atomic(&signals, &mut df, &meta)?;
    let summary = dir.join("summary.parquet");
    let mut df = summary_frame(spec, result).map_err(|e| table_error(&summary, e))?;
    write_parquet_atomic(&summary, &mut df, &meta)?;
    Ok(vec![signals, summary])
}

/// A short human summary of each case.
pub fn summary_text(spec: &SimulateSpec, result: &SimulateResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "signal: {} ({:.1} s at {} Hz, pre-roll {} s, weighting {})",
        spec.signal.label,
        spec.signal.duration_s(),
        spec.signal.sample_rate_hz,
        spec.preroll_s,
        spec.weighting
    );
    for c in &result.cases {
        let _ = write!(
            s,
            "{}: a_w seat {:.4} m/s², SEAT {:.3}, VDV seat {:.3} m/s^1.75 (VDV-SEAT {:.3}), MTVV {:.4} m/s², crest {:.2}",
            c.resolved.case.name,
            c.seat.weighted_rms_ms2,
            c.seat_value(),
            c.seat.vdv_m_s1_75,
            c.vdv_seat_value(),
            c.seat.mtvv_ms2,
            c.seat.crest_factor
        );
        if let Some(fd) = &c.frequency_domain {
            let _ = write!(s, "; frequency-domain SEAT {:.3}", fd.value.seat);
        }
        if c.resolved.system.cushion().is_some() {
            // The linear law carries tension: its "lift-off" is the time it pulls the occupant down.
            let separation = match c.foam_model {
                crate::seat::FoamModel::Linear => "in tension (the linear law pulls where a cushion lets go)",
                crate::seat::FoamModel::Nonlinear => "lift-off",
            };
            let _ = write!(
                s,
                "; {} cushion, max strain {:.3}, {separation} {:.3} s, bottoming {:.3} s",
                c.foam_model.as_str(),
                c.contact.max_cushion_strain,
                c.contact.lift_off_s,
                c.contact.bottoming_s
            );
        }
        if let Some(t) = &c.suspension {
            let _ = write!(
                s,
                "; suspension: largest travel {:.1} mm, {} end-stop impacts ({:.3} s on a stop, peak force {:.0} N)",
                t.summary.max_suspension_travel_m * 1e3,
                t.summary.end_stop_impacts,
                t.summary.end_stop_s,
                t.summary.max_end_stop_force_n
            );
        }
        if c.seat.additional_methods_required {
            let _ = write!(s, " — ISO 2631-1 §6.3.3: additional methods (VDV, MTVV) required");
        }
        if let Some(why) = c
            .resolved
            .operating_point
            .as_ref()
            .and_then(|o| o.extrapolated.as_ref())
        {
            let _ = write!(s, " — outside the foam table, constants continued: {why}");
        }
        s.push('\n');
        if let Some(day) = &c.exposure {
            let _ = writeln!(s, "{}: daily exposure: {}", c.resolved.case.name, day.describe());
        }
        if let Some(line) = amplitude_mismatch_line(c) {
            let _ = writeln!(s, "{line}");
        }
    }
    s
}

/// The terminal's line for a case whose fixed strain amplitude is more than
/// [`AMPLITUDE_MISMATCH_FACTOR`] off the simulated r.m.s. strain (`amplitude_mismatch`).
pub fn amplitude_mismatch_line(c: &SimulateCaseResult) -> Option<String> {
    if c.amplitude_mismatch() != Some(true) {
        return None;
    }
    let a = c.fixed_strain_amplitude()?;
    let ratio = a / c.simulated_rms_strain;
    let how = if ratio >= 1.0 {
        format!("{ratio:.1}× the")
    } else {
        format!("1/{:.1} of the", 1.0 / ratio)
    };
    Some(format!(
        "warning: case \"{}\": strain_amplitude = {a} is {how} simulated r.m.s. strain {:.4} (more than {}× off): \
         its foam constants are those of an amplitude the cushion does not reach; strain_amplitude = \"auto\" takes \
         them at the amplitude of the response to this signal",
        c.resolved.case.name, c.simulated_rms_strain, AMPLITUDE_MISMATCH_FACTOR
    ))
}

/// What `seatopt check` prints for a simulate study.
pub fn check_text(study: &Study, spec: &SimulateSpec) -> Result<String, crate::study::StudyError> {
    let mut s = format!(
        "study \"{}\" (simulate) from {}: OK\n",
        study.name,
        study.source.path.display()
    );
    let _ = writeln!(
        s,
        "signal {}: {} samples, {:.3} s at {} Hz, r.m.s. {:.4} m/s², {}; pre-roll {} s; weighting {}; steps ≤ {} s",
        spec.signal.label,
        spec.signal.acceleration_m_s2.len(),
        spec.signal.duration_s(),
        spec.signal.sample_rate_hz,
        spec.signal.rms_m_s2(),
        if spec.signal.periodic {
            "periodic"
        } else {
            "a record (zero state)"
        },
        spec.preroll_s,
        spec.weighting,
        spec.max_step_s
    );
    for note in &spec.signal.notes {
        let _ = writeln!(s, "  {note}");
    }
    for c in &spec.cases {
        let resolved = crate::study::evaluate::resolve_case_on(study, &c.case, Some(&spec.lines))?;
        match &resolved.operating_point {
            None => {
                let _ = writeln!(s, "case \"{}\": rigid seat", c.case.name);
            }
            Some(op) => {
                let amplitude = match c.case.cushion.map(|d| d.strain_amplitude) {
                    Some(crate::study::Amplitude::Auto) => {
                        format!(
                            "{:.4} (auto: r.m.s. strain of the linear response to the signal)",
                            op.strain_amplitude
                        )
                    }
                    _ => format!("{} (fixed)", op.strain_amplitude),
                };
                let _ = writeln!(
                    s,
                    "case \"{}\": {} cushion, pre-strain {:.4}, strain amplitude {amplitude}, seat stress {:.1} Pa, \
                     static deflection {:.2} mm",
                    c.case.name,
                    c.foam_model.as_str(),
                    op.pre_strain,
                    op.seat_stress_pa,
                    op.static_deflection_m * 1e3
                );
            }
        }
    }
    Ok(s)
}
