//! Tables of a seat test: `seat_test.parquet` (one row per person and check, with its verdict),
//! `seat_test_runs.parquet` (one row per person and run), `damping_sweep.parquet` (one row per
//! frequency of the damping test), and the terminal summary.

use super::evaluate::provenance;
use super::parquet::{OutputError, write_parquet_atomic};
use crate::study::Study;
use crate::study::seat_test::{DampingResult, PersonResult, SeatTestResult, SeatTestSpec, Verdict, outside_table_note};
use polars::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn table_error(path: &Path, e: PolarsError) -> OutputError {
    OutputError::Table {
        path: path.to_owned(),
        reason: e.to_string(),
    }
}

/// The check names of `seat_test.parquet`'s `check` column.
pub const CHECK_SEAT: &str = "seat";
pub const CHECK_DAMPING: &str = "damping";

/// The person column's entry of the damping test's row.
pub fn inert_mass_name(mass_kg: f64) -> String {
    format!("inert mass {} kg", crate::number::Short(mass_kg))
}

/// One row per person (`check = "seat"`) and one for the damping test (`check = "damping"`):
/// `person`, `check`, `value` (SEAT, or the transmissibility at resonance), `limit` (null: none
/// stated), `verdict` ("pass", "fail", "no limit", "invalid") and `verdict_reason`, the mass, the
/// run means and their spread, and the suspension's travel and impacts.
pub fn summary_frame(study: &Study, spec: &SeatTestSpec, result: &SeatTestResult) -> PolarsResult<DataFrame> {
    struct Row {
        person: String,
        check: &'static str,
        value: f64,
        limit: Option<f64>,
        verdict: Verdict,
        mass_kg: f64,
        runs: Option<u32>,
        a_ws: Option<f64>,
        a_wp: Option<f64>,
        deviation: Option<f64>,
        vdv_s: Option<f64>,
        vdv_p: Option<f64>,
        vdv_seat: Option<f64>,
        fd_seat: Option<f64>,
        pre_strain: Option<f64>,
        resonance_hz: Option<f64>,
        displacement_m: Option<f64>,
        travel_m: Option<f64>,
        impacts: Option<u64>,
        outside_table: Option<String>,
    }
    let suspended = study.suspension.is_some();
    let mut rows: Vec<Row> = spec
        .persons
        .iter()
        .zip(&result.persons)
        .map(|(p, r)| Row {
            person: p.name.clone(),
            check: CHECK_SEAT,
            value: r.seat_value(),
            limit: spec.limits.max_seat,
            verdict: r.verdict.clone(),
            mass_kg: p.occupant.body_mass_kg,
            runs: Some(r.runs.len() as u32),
            a_ws: Some(r.seat_weighted_rms_ms2),
            a_wp: Some(r.floor_weighted_rms_ms2),
            deviation: Some(r.max_run_deviation),
            vdv_s: Some(r.seat_vdv_m_s1_75),
            vdv_p: Some(r.floor_vdv_m_s1_75),
            vdv_seat: Some(r.vdv_seat_value()),
            fd_seat: frequency_domain_seat(r),
            pre_strain: r.runs[0].resolved.operating_point.as_ref().map(|o| o.pre_strain),
            resonance_hz: None,
            displacement_m: None,
            travel_m: suspended.then(|| max_travel(r)),
            impacts: suspended.then(|| impacts(r)),
            outside_table: r.runs.iter().find_map(outside_table_note),
        })
        .collect();
    if let (Some(test), Some(d)) = (&spec.damping, &result.damping) {
        rows.push(Row {
            person: inert_mass_name(test.mass_kg),
            check: CHECK_DAMPING,
            value: d.transmissibility,
            limit: spec.limits.max_damping_transmissibility,
            verdict: d.verdict.clone(),
            mass_kg: test.mass_kg,
            runs: None,
            a_ws: None,
            a_wp: None,
            deviation: None,
            vdv_s: None,
            vdv_p: None,
            vdv_seat: None,
            fd_seat: None,
            pre_strain: None,
            resonance_hz: Some(d.resonance_hz),
            displacement_m: Some(test.displacement_m),
            travel_m: Some(d.points.iter().map(|p| p.max_suspension_travel_m).fold(0.0, f64::max)),
            impacts: Some(d.points.iter().map(|p| p.end_stop_impacts).sum()),
            outside_table: d
                .points
                .iter()
                .min_by(|a, b| {
                    (a.frequency_hz - d.resonance_hz)
                        .abs()
                        .total_cmp(&(b.frequency_hz - d.resonance_hz).abs())
                })
                .and_then(|p| p.outside_table.clone()),
        });
    }
    let n = rows.len();
    let col_f =
        |name: &str, g: &dyn Fn(&Row) -> Option<f64>| Column::new(name.into(), rows.iter().map(g).collect::<Vec<_>>());
    let mut cols = vec![
        Column::new(
            "person".into(),
            rows.iter().map(|r| r.person.as_str()).collect::<Vec<_>>(),
        ),
        Column::new("check".into(), rows.iter().map(|r| r.check).collect::<Vec<_>>()),
        Column::new("value".into(), rows.iter().map(|r| r.value).collect::<Vec<_>>()),
        col_f("limit", &|r| r.limit),
        Column::new(
            "verdict".into(),
            rows.iter().map(|r| r.verdict.as_str()).collect::<Vec<_>>(),
        ),
        Column::new(
            "verdict_reason".into(),
            rows.iter().map(|r| r.verdict.reason()).collect::<Vec<_>>(),
        ),
        Column::new("mass_kg".into(), rows.iter().map(|r| r.mass_kg).collect::<Vec<_>>()),
        Column::new("input".into(), vec![spec.input_label.as_str(); n]),
        Column::new("runs".into(), rows.iter().map(|r| r.runs).collect::<Vec<_>>()),
        col_f("seat_weighted_rms_ms2", &|r| r.a_ws),
        col_f("floor_weighted_rms_ms2", &|r| r.a_wp),
        col_f("max_run_deviation", &|r| r.deviation),
        Column::new(
            "runs_within_tolerance".into(),
            rows.iter()
                .map(|r| r.deviation.map(|d| d <= crate::study::seat_test::RUN_TOLERANCE))
                .collect::<Vec<_>>(),
        ),
        col_f("seat_vdv_m_s1_75", &|r| r.vdv_s),
        col_f("floor_vdv_m_s1_75", &|r| r.vdv_p),
        col_f("vdv_seat_value", &|r| r.vdv_seat),
        col_f("frequency_domain_seat_value", &|r| r.fd_seat),
        col_f("pre_strain", &|r| r.pre_strain),
        col_f("resonance_frequency_hz", &|r| r.resonance_hz),
        col_f("damping_displacement_m", &|r| r.displacement_m),
        Column::new(
            "outside_foam_table".into(),
            rows.iter().map(|r| r.outside_table.as_deref()).collect::<Vec<_>>(),
        ),
    ];
    if suspended {
        cols.push(col_f("max_suspension_travel_m", &|r| r.travel_m));
        cols.push(Column::new(
            "end_stop_impacts".into(),
            rows.iter().map(|r| r.impacts).collect::<Vec<_>>(),
        ));
    }
    if study.exposure.is_some() {
        let mut days: Vec<Option<&crate::study::exposure::CaseExposure>> =
            result.persons.iter().map(|p| p.exposure.as_ref()).collect();
        days.resize(n, None);
        cols.extend(super::evaluate::exposure_columns(&days));
    }
    DataFrame::new(n, cols)
}

fn frequency_domain_seat(r: &PersonResult) -> Option<f64> {
    let values: Option<Vec<f64>> = r
        .runs
        .iter()
        .map(|c| c.frequency_domain.as_ref().map(|m| m.value.seat))
        .collect();
    values.map(|v| v.iter().sum::<f64>() / v.len() as f64)
}

fn max_travel(r: &PersonResult) -> f64 {
    r.runs
        .iter()
        .filter_map(|c| c.suspension.as_ref())
        .map(|t| t.summary.max_suspension_travel_m)
        .fold(0.0, f64::max)
}

fn impacts(r: &PersonResult) -> u64 {
    r.runs
        .iter()
        .filter_map(|c| c.suspension.as_ref())
        .map(|t| t.summary.end_stop_impacts)
        .sum()
}

/// One row per person and run: `person`, `run`, `seed` (null for a record), a_wS, a_wP, the run's
/// SEAT, VDVs, its deviation from the person's means, and the suspension's travel and impacts.
pub fn runs_frame(study: &Study, spec: &SeatTestSpec, result: &SeatTestResult) -> PolarsResult<DataFrame> {
    let mut person = Vec::new();
    let mut run = Vec::new();
    let mut seed = Vec::new();
    let (mut a_ws, mut a_wp, mut seat, mut vdv_s, mut vdv_p, mut dev_s, mut dev_p, mut travel, mut hits) = (
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
        Vec::new(),
    );
    for (p, r) in spec.persons.iter().zip(&result.persons) {
        for (i, c) in r.runs.iter().enumerate() {
            person.push(p.name.as_str());
            run.push(i as u32);
            seed.push(spec.run_seeds[i]);
            a_ws.push(c.seat.weighted_rms_ms2);
            a_wp.push(c.floor.weighted_rms_ms2);
            seat.push(c.seat_value());
            vdv_s.push(c.seat.vdv_m_s1_75);
            vdv_p.push(c.floor.vdv_m_s1_75);
            dev_s.push(c.seat.weighted_rms_ms2 / r.seat_weighted_rms_ms2 - 1.0);
            dev_p.push(c.floor.weighted_rms_ms2 / r.floor_weighted_rms_ms2 - 1.0);
            travel.push(c.suspension.as_ref().map(|t| t.summary.max_suspension_travel_m));
            hits.push(c.suspension.as_ref().map(|t| t.summary.end_stop_impacts));
        }
    }
    let n = person.len();
    let mut cols = vec![
        Column::new("person".into(), person),
        Column::new("run".into(), run),
        Column::new("seed".into(), seed),
        Column::new("seat_weighted_rms_ms2".into(), a_ws),
        Column::new("floor_weighted_rms_ms2".into(), a_wp),
        Column::new("seat_value".into(), seat),
        Column::new("seat_vdv_m_s1_75".into(), vdv_s),
        Column::new("floor_vdv_m_s1_75".into(), vdv_p),
        Column::new("seat_deviation_from_mean".into(), dev_s),
        Column::new("floor_deviation_from_mean".into(), dev_p),
    ];
    if study.suspension.is_some() {
        cols.push(Column::new("max_suspension_travel_m".into(), travel));
        cols.push(Column::new("end_stop_impacts".into(), hits));
    }
    DataFrame::new(n, cols)
}

/// One row per frequency of the damping test: `frequency_hz`, `transmissibility`, the two
/// first-harmonic amplitudes, travel, impacts and `refined` (a point of the search around the
/// resonance).
pub fn damping_frame(d: &DampingResult) -> PolarsResult<DataFrame> {
    let p = &d.points;
    DataFrame::new(
        p.len(),
        vec![
            Column::new(
                "frequency_hz".into(),
                p.iter().map(|x| x.frequency_hz).collect::<Vec<_>>(),
            ),
            Column::new(
                "transmissibility".into(),
                p.iter().map(|x| x.transmissibility).collect::<Vec<_>>(),
            ),
            Column::new(
                "floor_amplitude_ms2".into(),
                p.iter().map(|x| x.floor_amplitude_ms2).collect::<Vec<_>>(),
            ),
            Column::new(
                "seat_amplitude_ms2".into(),
                p.iter().map(|x| x.seat_amplitude_ms2).collect::<Vec<_>>(),
            ),
            Column::new(
                "max_suspension_travel_m".into(),
                p.iter().map(|x| x.max_suspension_travel_m).collect::<Vec<_>>(),
            ),
            Column::new(
                "end_stop_impacts".into(),
                p.iter().map(|x| x.end_stop_impacts).collect::<Vec<_>>(),
            ),
            Column::new("refined".into(), p.iter().map(|x| x.refined).collect::<Vec<_>>()),
            Column::new(
                "outside_foam_table".into(),
                p.iter().map(|x| x.outside_table.as_deref()).collect::<Vec<_>>(),
            ),
        ],
    )
}

/// Write the seat test's tables into `dir`; returns the paths written.
pub fn write(
    study: &Study,
    spec: &SeatTestSpec,
    result: &SeatTestResult,
    dir: &Path,
) -> Result<Vec<PathBuf>, OutputError> {
    let meta = provenance(study);
    let mut written = Vec::new();
    let runs = dir.join("seat_test_runs.parquet");
    let mut df = runs_frame(study, spec, result).map_err(|e| table_error(&runs, e))?;
    write_parquet_atomic(&runs, &mut df, &meta)?;
    written.push(runs);
    if let Some(d) = &result.damping {
        let sweep = dir.join("damping_sweep.parquet");
        let mut df = damping_frame(d).map_err(|e| table_error(&sweep, e))?;
        write_parquet_atomic(&sweep, &mut df, &meta)?;
        written.push(sweep);
    }
    // Last: its presence marks a finished run.
    let summary = dir.join("seat_test.parquet");
    let mut df = summary_frame(study, spec, result).map_err(|e| table_error(&summary, e))?;
    write_parquet_atomic(&summary, &mut df, &meta)?;
    written.push(summary);
    Ok(written)
}

fn verdict_text(v: &Verdict, limit: Option<f64>) -> String {
    match (v, limit) {
        (Verdict::Invalid(why), _) => format!("INVALID: {why}"),
        (Verdict::NoLimit, _) => "no limit stated".to_owned(),
        (v, Some(l)) => format!("{} (limit {l})", v.as_str().to_uppercase()),
        (v, None) => v.as_str().to_owned(),
    }
}

/// The terminal's summary: one line per person and one for the damping test, each with its verdict.
pub fn summary_text(study: &Study, spec: &SeatTestSpec, result: &SeatTestResult) -> String {
    let mut s = String::new();
    let first = &spec.runs[0];
    let _ = writeln!(
        s,
        "input: {} ({} run{} of {:.1} s at {} Hz each, weighting {}; ISO 10326-1 §10.2)",
        spec.input_label,
        spec.runs.len(),
        if spec.runs.len() == 1 { "" } else { "s" },
        first.signal.duration_s(),
        first.signal.sample_rate_hz,
        first.weighting
    );
    for (p, r) in spec.persons.iter().zip(&result.persons) {
        let _ = write!(
            s,
            "{} ({} kg): SEAT {:.3} = a_wS {:.4} / a_wP {:.4} m/s² (runs within {:.1} % of their mean), VDV-SEAT {:.3}",
            p.name,
            crate::number::Short(p.occupant.body_mass_kg),
            r.seat_value(),
            r.seat_weighted_rms_ms2,
            r.floor_weighted_rms_ms2,
            r.max_run_deviation * 100.0,
            r.vdv_seat_value()
        );
        if let Some(fd) = frequency_domain_seat(r) {
            let _ = write!(s, ", frequency-domain SEAT {fd:.3}");
        }
        if study.suspension.is_some() {
            let _ = write!(
                s,
                "; largest travel {:.1} mm, {} end-stop impacts",
                max_travel(r) * 1e3,
                impacts(r)
            );
        }
        let _ = writeln!(s, " — {}", verdict_text(&r.verdict, spec.limits.max_seat));
        if let Some(why) = r.runs.iter().find_map(outside_table_note) {
            let _ = writeln!(s, "{}: not on measured foam data: cushion constants {why}", p.name);
        }
        if let Some(day) = &r.exposure {
            let _ = writeln!(s, "{}: daily exposure: {}", p.name, day.describe());
        }
    }
    if let (Some(test), Some(d)) = (&spec.damping, &result.damping) {
        let _ = writeln!(
            s,
            "damping test ({}, sine ±{} mm, {}–{} Hz): resonance {:.3} Hz, transmissibility {:.3} — {}",
            inert_mass_name(test.mass_kg),
            crate::number::Short(test.displacement_m * 1e3),
            crate::number::Short(test.frequencies_hz[0]),
            crate::number::Short(test.frequencies_hz[test.frequencies_hz.len() - 1]),
            d.resonance_hz,
            d.transmissibility,
            verdict_text(&d.verdict, spec.limits.max_damping_transmissibility)
        );
        let outside = d.points.iter().filter(|p| p.outside_table.is_some()).count();
        if outside > 0 {
            let _ = writeln!(
                s,
                "damping test: {outside} of {} frequencies use cushion constants off the foam's measured table \
                 (the column outside_foam_table of damping_sweep.parquet says which and why)",
                d.points.len()
            );
        }
    } else {
        let _ = writeln!(s, "no damping test: the seat has no [suspension]");
    }
    s
}

/// What `seatopt check` prints for a seat test.
pub fn check_text(study: &Study, spec: &SeatTestSpec) -> Result<String, crate::study::StudyError> {
    let mut s = format!(
        "study \"{}\" (seat-test) from {}: OK\n",
        study.name,
        study.source.path.display()
    );
    let first = &spec.runs[0];
    let _ = writeln!(
        s,
        "input {}: {} run{} of {:.3} s at {} Hz (r.m.s. {:.4} m/s²), weighting {}",
        spec.input_label,
        spec.runs.len(),
        if spec.runs.len() == 1 { "" } else { "s" },
        first.signal.duration_s(),
        first.signal.sample_rate_hz,
        first.signal.rms_m_s2(),
        first.weighting
    );
    for p in &spec.persons {
        let _ = writeln!(
            s,
            "person \"{}\": {} kg, {} on the seat",
            p.name,
            crate::number::Short(p.occupant.body_mass_kg),
            crate::number::Short(p.occupant.seat_load_fraction)
        );
    }
    let limit = |v: Option<f64>| v.map_or("none stated".to_owned(), |l| l.to_string());
    let _ = writeln!(
        s,
        "limits: max_seat {}, max_damping_transmissibility {}",
        limit(spec.limits.max_seat),
        limit(spec.limits.max_damping_transmissibility)
    );
    match &spec.damping {
        Some(d) => {
            let _ = writeln!(
                s,
                "damping test: {}, sine ±{} m, {} frequencies {}–{} Hz",
                inert_mass_name(d.mass_kg),
                d.displacement_m,
                d.frequencies_hz.len(),
                d.frequencies_hz[0],
                d.frequencies_hz[d.frequencies_hz.len() - 1]
            );
        }
        None => {
            let _ = writeln!(s, "no damping test: the seat has no [suspension]");
        }
    }
    Ok(s)
}
