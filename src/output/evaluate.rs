//! Tables of an evaluate study: `curves.parquet` (one row per case and frequency) and
//! `summary.parquet` (one row per case), and the terminal summary.

use super::parquet::{OutputError, write_parquet_atomic};
use crate::study::Study;
use crate::study::evaluate::EvaluateResult;
use polars::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn table_error(path: &Path, e: PolarsError) -> OutputError {
    OutputError::Table {
        path: path.to_owned(),
        reason: e.to_string(),
    }
}

/// Provenance written into every Parquet file's key-value metadata: the study's text and, as
/// `seatopt.study_includes`, a JSON list of the files its `from` keys included (section, `from`,
/// path, SHA-256 and text) and, as `seatopt.study_inputs`, one of the data files it read (key,
/// `from`, path, SHA-256 and the copy under `inputs/`), so that the folder rebuilds its study
/// ([`Study::from_results`]).
pub fn provenance(study: &Study) -> Vec<(String, String)> {
    let includes = serde_json::to_string(&study.source.includes).expect("strings and paths serialise");
    let inputs = serde_json::to_string(&study.source.inputs).expect("strings and paths serialise");
    vec![
        ("seatopt.version".into(), env!("CARGO_PKG_VERSION").into()),
        ("seatopt.study_name".into(), study.name.clone()),
        ("seatopt.study_kind".into(), study.kind.as_str().into()),
        ("seatopt.study_sha256".into(), study.source.sha256.clone()),
        ("seatopt.study_path".into(), study.source.path.display().to_string()),
        ("seatopt.study_toml".into(), study.source.text.clone()),
        ("seatopt.study_includes".into(), includes),
        ("seatopt.study_inputs".into(), inputs),
    ]
}

/// The curves table: columns `case`, `frequency_hz`, `apparent_mass_re_kg`, `apparent_mass_im_kg`,
/// `apparent_mass_abs_kg`, `apparent_mass_phase_deg`, `transmissibility_abs`,
/// `transmissibility_phase_deg`, plus `transmissibility_re`, `transmissibility_im`; on a
/// `[suspension]` the apparent mass is the floor's and the transmissibility floor → cushion top,
/// with the factors `suspension_transmissibility_*` (floor → plate, T_s) and
/// `cushion_transmissibility_*` (plate → cushion top, T_c) beside them (abs, phase_deg, re, im);
/// studies without a suspension have neither (T_s = 1, T_c = T).
pub fn curves_frame(result: &EvaluateResult) -> PolarsResult<DataFrame> {
    let n: usize = result.cases.iter().map(|c| c.curve.len()).sum();
    let mut case = Vec::with_capacity(n);
    let mut freq = Vec::with_capacity(n);
    let (mut m_re, mut m_im, mut m_abs, mut m_ph) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let (mut t_re, mut t_im, mut t_abs, mut t_ph) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    // The factors T_s and T_c only in studies with a [suspension] (the others keep their columns).
    let suspended = result.cases.iter().any(|c| c.resolved.suspension.is_some());
    let mut parts: [Vec<f64>; 8] = Default::default();
    for c in &result.cases {
        let cv = &c.curve;
        for i in 0..cv.len() {
            for (j, v) in [cv.suspension_transmissibility(i), cv.cushion_transmissibility(i)]
                .into_iter()
                .enumerate()
            {
                parts[4 * j].push(v.norm());
                parts[4 * j + 1].push(v.im.atan2(v.re).to_degrees());
                parts[4 * j + 2].push(v.re);
                parts[4 * j + 3].push(v.im);
            }
            case.push(c.resolved.case.name.as_str());
            freq.push(result.frequency_hz[i]);
            m_re.push(cv.apparent_mass_re_kg[i]);
            m_im.push(cv.apparent_mass_im_kg[i]);
            m_abs.push(cv.apparent_mass_abs_kg(i));
            m_ph.push(cv.apparent_mass_im_kg[i].atan2(cv.apparent_mass_re_kg[i]).to_degrees());
            t_re.push(cv.transmissibility_re[i]);
            t_im.push(cv.transmissibility_im[i]);
            t_abs.push(cv.transmissibility_abs(i));
            t_ph.push(cv.transmissibility_im[i].atan2(cv.transmissibility_re[i]).to_degrees());
        }
    }
    DataFrame::new(
        n,
        vec![
            Column::new("case".into(), case),
            Column::new("frequency_hz".into(), freq),
            Column::new("apparent_mass_re_kg".into(), m_re),
            Column::new("apparent_mass_im_kg".into(), m_im),
            Column::new("apparent_mass_abs_kg".into(), m_abs),
            Column::new("apparent_mass_phase_deg".into(), m_ph),
            Column::new("transmissibility_abs".into(), t_abs),
            Column::new("transmissibility_phase_deg".into(), t_ph),
            Column::new("transmissibility_re".into(), t_re),
            Column::new("transmissibility_im".into(), t_im),
        ]
        .into_iter()
        .chain(
            ["suspension_transmissibility", "cushion_transmissibility"]
                .iter()
                .flat_map(|p| ["abs", "phase_deg", "re", "im"].map(|q| format!("{p}_{q}")))
                .zip(parts)
                .filter(|_| suspended)
                .map(|(name, v)| Column::new(name.into(), v)),
        )
        .collect(),
    )
}

/// The summary table, one row per case (see the README for every column).
pub fn summary_frame(result: &EvaluateResult) -> PolarsResult<DataFrame> {
    let n = result.cases.len();
    let ops: Vec<_> = result
        .cases
        .iter()
        .map(|c| c.resolved.operating_point.as_ref())
        .collect();
    let opt = |f: &dyn Fn(&crate::seat::CushionOperatingPoint) -> f64| -> Vec<Option<f64>> {
        ops.iter().map(|o| o.map(f)).collect()
    };
    let cushion: Vec<Option<&crate::seat::Cushion>> =
        result.cases.iter().map(|c| c.resolved.system.cushion()).collect();
    let cols = vec![
        Column::new(
            "case".into(),
            result
                .cases
                .iter()
                .map(|c| c.resolved.case.name.as_str())
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "cushion".into(),
            cushion.iter().map(|c| c.is_some()).collect::<Vec<_>>(),
        ),
        Column::new(
            "foam".into(),
            result.cases.iter().map(|c| c.resolved.foam.clone()).collect::<Vec<_>>(),
        ),
        Column::new(
            "peak_apparent_mass_kg".into(),
            result
                .cases
                .iter()
                .map(|c| c.response.apparent_mass.value)
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "peak_frequency_hz".into(),
            result
                .cases
                .iter()
                .map(|c| c.response.apparent_mass.frequency_hz)
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "peak_transmissibility".into(),
            result
                .cases
                .iter()
                .map(|c| c.response.transmissibility.value)
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "peak_transmissibility_frequency_hz".into(),
            result
                .cases
                .iter()
                .map(|c| {
                    c.resolved
                        .system
                        .cushion()
                        .map(|_| c.response.transmissibility.frequency_hz)
                })
                .collect::<Vec<_>>(),
        ),
        Column::new("pre_strain".into(), opt(&|o| o.pre_strain)),
        Column::new("strain_amplitude".into(), opt(&|o| o.strain_amplitude)),
        Column::new("static_deflection_m".into(), opt(&|o| o.static_deflection_m)),
        Column::new("seat_stress_pa".into(), opt(&|o| o.seat_stress_pa)),
        Column::new(
            "thickness_m".into(),
            cushion.iter().map(|c| c.map(|c| c.thickness_m())).collect::<Vec<_>>(),
        ),
        Column::new(
            "contact_area_m2".into(),
            cushion
                .iter()
                .map(|c| c.map(|c| c.contact_area_m2()))
                .collect::<Vec<_>>(),
        ),
        Column::new("density_kg_per_m3".into(), opt(&|o| o.density_kg_per_m3)),
        Column::new(
            "plate_mass_kg".into(),
            result
                .cases
                .iter()
                .map(|c| c.resolved.system.plate_mass_kg())
                .collect::<Vec<_>>(),
        ),
        Column::new("k_pa".into(), opt(&|o| o.constants.k_pa())),
        Column::new("alpha".into(), opt(&|o| o.constants.alpha())),
        Column::new("b_s_alpha".into(), opt(&|o| o.constants.b_s_alpha())),
        Column::new("c1_pa".into(), opt(&|o| o.constants.c1_pa())),
        Column::new("c2_pa_s_alpha".into(), opt(&|o| o.constants.c2_pa_s_alpha())),
        Column::new(
            "peak_at_grid_edge".into(),
            result
                .cases
                .iter()
                .map(|c| c.response.apparent_mass.at_grid_edge)
                .collect::<Vec<_>>(),
        ),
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
    ];
    let mut cols = cols;
    let iso = |f: &dyn Fn(&crate::study::ExcitationMetrics) -> f64| -> Vec<Option<f64>> {
        result.cases.iter().map(|c| c.iso.as_ref().map(f)).collect()
    };
    cols.extend([
        Column::new(
            "excitation".into(),
            result
                .cases
                .iter()
                .map(|c| c.resolved.case.excitation.as_ref().map(|e| e.label.clone()))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "weighting".into(),
            result
                .cases
                .iter()
                .map(|c| c.resolved.case.excitation.as_ref().map(|e| e.weighting.to_string()))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "floor_weighted_rms_ms2".into(),
            iso(&|m| m.value.floor_weighted_rms_m_per_s2),
        ),
        Column::new(
            "seat_weighted_rms_ms2".into(),
            iso(&|m| m.value.seat_weighted_rms_m_per_s2),
        ),
        Column::new("seat_value".into(), iso(&|m| m.value.seat)),
        Column::new("seat_value_percent".into(), iso(&|m| m.value.seat_percent())),
        Column::new(
            "comfort".into(),
            result
                .cases
                .iter()
                .map(|c| c.iso.as_ref().map(|m| m.comfort.clone()))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "vdv_m_s1_75".into(),
            result
                .cases
                .iter()
                .map(|c| c.iso.as_ref().and_then(|m| m.vdv_m_per_s1_75))
                .collect::<Vec<_>>(),
        ),
    ]);
    // A measured record as the excitation: its a_w from the Welch PSD and from the time history.
    let records: Vec<Option<&crate::study::excitation::RecordSpectrum>> = result
        .cases
        .iter()
        .map(|c| c.resolved.case.excitation.as_ref().and_then(|e| e.record.as_ref()))
        .collect();
    if records.iter().any(Option::is_some) {
        let record = |f: &dyn Fn(&crate::study::excitation::RecordSpectrum) -> f64| -> Vec<Option<f64>> {
            records.iter().map(|r| r.map(f)).collect()
        };
        cols.extend([
            Column::new(
                "record_weighted_rms_frequency_ms2".into(),
                record(&|r| r.weighted_rms_frequency_ms2),
            ),
            Column::new(
                "record_weighted_rms_time_ms2".into(),
                record(&|r| r.weighted_rms_time_ms2),
            ),
            Column::new("record_weighted_rms_ratio".into(), record(&|r| r.ratio())),
            Column::new("record_psd_resolution_hz".into(), record(&|r| r.resolution_hz)),
        ]);
    }
    // On a [suspension]: the spring and damper each case rides on, as the frequency domain used them.
    let lin: Vec<Option<&crate::study::suspension::Linearised>> =
        result.cases.iter().map(|c| c.resolved.suspension.as_ref()).collect();
    if lin.iter().any(Option::is_some) {
        let of = |f: &dyn Fn(&crate::study::suspension::Linearised) -> f64| -> Vec<Option<f64>> {
            lin.iter().map(|l| l.map(f)).collect()
        };
        let peak_ts: Vec<Option<f64>> = result
            .cases
            .iter()
            .map(|c| {
                c.resolved
                    .suspension
                    .map(|_| peak_suspension_transmissibility(&c.curve))
            })
            .collect();
        cols.extend([
            Column::new(
                "suspension_method".into(),
                lin.iter().map(|l| l.map(|l| l.method())).collect::<Vec<_>>(),
            ),
            Column::new(
                "suspension_equivalent_stiffness_n_per_m".into(),
                of(&|l| l.equivalent.stiffness_n_per_m),
            ),
            Column::new(
                "suspension_equivalent_damping_n_s_per_m".into(),
                of(&|l| l.equivalent.damping_n_s_per_m),
            ),
            Column::new("rms_suspension_travel_m".into(), of(&|l| l.rms_travel_m)),
            Column::new("rms_suspension_velocity_m_s".into(), of(&|l| l.rms_velocity_m_s)),
            Column::new("extension_clearance_m".into(), of(&|l| l.clearances.extension_m)),
            Column::new("compression_clearance_m".into(), of(&|l| l.clearances.compression_m)),
            Column::new("peak_suspension_transmissibility_grid".into(), peak_ts),
        ]);
    }
    cols.extend(exposure_columns(
        &result.cases.iter().map(|c| c.exposure.as_ref()).collect::<Vec<_>>(),
    ));
    DataFrame::new(n, cols)
}

/// The daily exposure columns of an evaluate or simulate summary (none when the study has no
/// `[exposure]`): `a8_ms2`, `daily_vdv_m_s1_75`, and whether each is above the Directive
/// 2002/44/EC action and limit values (`above_action_a8`, `above_limit_a8`, `above_action_vdv`,
/// `above_limit_vdv`); null where the quantity is missing, and `exposure_note` says why.
pub fn exposure_columns(cases: &[Option<&crate::study::exposure::CaseExposure>]) -> Vec<Column> {
    use crate::iso2631::exposure::DailyExposure;
    if cases.iter().all(Option::is_none) {
        return Vec::new();
    }
    let f = |g: &dyn Fn(&DailyExposure) -> Option<f64>| -> Vec<Option<f64>> {
        cases.iter().map(|d| d.and_then(|c| g(&c.day))).collect()
    };
    let b = |g: &dyn Fn(&DailyExposure) -> Option<bool>| -> Vec<Option<bool>> {
        cases.iter().map(|d| d.and_then(|c| g(&c.day))).collect()
    };
    vec![
        Column::new("a8_ms2".into(), f(&|d| d.a8_ms2)),
        Column::new("daily_vdv_m_s1_75".into(), f(&|d| d.daily_vdv_m_s1_75)),
        Column::new("above_action_a8".into(), b(&|d| d.above_action_a8)),
        Column::new("above_limit_a8".into(), b(&|d| d.above_limit_a8)),
        Column::new("above_action_vdv".into(), b(&|d| d.above_action_vdv)),
        Column::new("above_limit_vdv".into(), b(&|d| d.above_limit_vdv)),
        Column::new(
            "exposure_note".into(),
            cases
                .iter()
                .map(|d| d.and_then(|c| c.note.clone()))
                .collect::<Vec<Option<String>>>(),
        ),
    ]
}

/// The largest |T_s| over a curve's grid points (NaN for an empty curve).
fn peak_suspension_transmissibility(curve: &crate::seat::Curve) -> f64 {
    (0..curve.len())
        .map(|i| curve.suspension_transmissibility(i).norm())
        .fold(f64::NAN, f64::max)
}

/// Write `curves.parquet` and `summary.parquet` into `dir`; returns the paths written.
pub fn write(study: &Study, result: &EvaluateResult, dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let meta = provenance(study);
    let curves = dir.join("curves.parquet");
    let mut df = curves_frame(result).map_err(|e| table_error(&curves, e))?;
    write_parquet_atomic(&curves, &mut df, &meta)?;
    let summary = dir.join("summary.parquet");
    let mut df = summary_frame(result).map_err(|e| table_error(&summary, e))?;
    write_parquet_atomic(&summary, &mut df, &meta)?;
    Ok(vec![curves, summary])
}

/// A short human summary of each case.
pub fn summary_text(result: &EvaluateResult) -> String {
    let mut s = String::new();
    for c in &result.cases {
        let r = &c.response;
        let _ = write!(
            s,
            "{:<28} peak |M| {:7.2} kg at {:6.3} Hz",
            c.resolved.case.name, r.apparent_mass.value, r.apparent_mass.frequency_hz
        );
        match &c.resolved.operating_point {
            Some(op) => {
                let _ = write!(
                    s,
                    "   peak |T| {:5.3} at {:6.3} Hz   pre-strain {:.4}   amplitude {:.3}   deflection {:.1} mm",
                    r.transmissibility.value,
                    r.transmissibility.frequency_hz,
                    op.pre_strain,
                    op.strain_amplitude,
                    op.static_deflection_m * 1e3
                );
                if let Some(why) = &op.clamped {
                    let _ = write!(s, "   [clamped: {why}]");
                }
                if let Some(why) = &op.extrapolated {
                    let _ = write!(s, "   [outside the foam table: {why}]");
                }
            }
            None if c.resolved.suspension.is_some() => s.push_str("   rigid seat on the suspension (T = T_s)"),
            None => s.push_str("   rigid seat (|T| = 1)"),
        }
        if r.apparent_mass.at_grid_edge {
            s.push_str("   [peak at the edge of the frequency grid]");
        }
        if let (Some(m), Some(e)) = (&c.iso, &c.resolved.case.excitation) {
            let _ = write!(
                s,
                "\n{:<28} {} ({}): floor a_w {:.3} m/s², seat a_w {:.3} m/s², SEAT {:.1} %, {}",
                "",
                e.label,
                e.weighting,
                m.value.floor_weighted_rms_m_per_s2,
                m.value.seat_weighted_rms_m_per_s2,
                m.value.seat_percent(),
                m.comfort
            );
            if let Some(v) = m.vdv_m_per_s1_75 {
                let _ = write!(s, ", eVDV {v:.2} m/s^1.75");
            }
        }
        if let Some(l) = &c.resolved.suspension {
            let peak_ts = peak_suspension_transmissibility(&c.curve);
            let _ = write!(
                s,
                "\n{:<28} suspension ({}): k {:.0} N/m, c {:.0} N·s/m, |T_s| up to {:.3} on the grid, \
                 stroke to the stops {:.1} mm up / {:.1} mm down",
                "",
                l.method(),
                l.equivalent.stiffness_n_per_m,
                l.equivalent.damping_n_s_per_m,
                peak_ts,
                l.clearances.extension_m * 1e3,
                l.clearances.compression_m * 1e3,
            );
            if l.rms_travel_m.is_finite() {
                let _ = write!(
                    s,
                    ", r.m.s. travel {:.1} mm, velocity {:.3} m/s",
                    l.rms_travel_m * 1e3,
                    l.rms_velocity_m_s
                );
            }
        }
        if let Some(day) = &c.exposure {
            let _ = write!(s, "\n{:<28} daily exposure: {}", "", day.describe());
        }
        s.push('\n');
    }
    for line in record_lines(result.cases.iter().map(|c| c.resolved.case.excitation.as_ref())) {
        let _ = writeln!(s, "{line}");
    }
    s
}

/// The record line of every distinct measured-record excitation among `excitations`, in order.
pub fn record_lines<'a>(excitations: impl Iterator<Item = Option<&'a crate::study::Excitation>>) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for line in excitations.flatten().filter_map(|e| e.record_line()) {
        if !lines.contains(&line) {
            lines.push(line);
        }
    }
    lines
}

/// What `seatopt check` prints: the study and the resolved operating point of every case.
pub fn check_text(study: &Study, resolved: &[crate::study::evaluate::ResolvedCase]) -> String {
    let mut s = String::new();
    let Some(o) = &study.occupant else {
        return s;
    };
    let _ = writeln!(
        s,
        "study \"{}\" ({}) from {}: OK",
        study.name,
        study.kind.as_str(),
        study.source.path.display()
    );
    let g = study.grid.frequency_hz();
    let _ = writeln!(
        s,
        "frequency grid: {} points, {} .. {} Hz ({:?})",
        g.len(),
        g[0],
        g[g.len() - 1],
        study.spacing
    );
    let _ = writeln!(
        s,
        "occupant: {} kg, seat-load fraction {} -> seat load {:.2} N; body H(0) = {:.3} kg with {} branch(es)",
        o.body_mass_kg,
        o.seat_load_fraction,
        o.seat_load_n(),
        crate::body::BodyModel::static_mass_kg(&o.body),
        o.body.branches().len()
    );
    if let Some(w) = seated_mass_warning(study) {
        let _ = writeln!(s, "warning: {w}");
    }
    for r in resolved {
        let _ = writeln!(s, "case \"{}\": plate {} kg", r.case.name, r.system.plate_mass_kg());
        match (&r.operating_point, r.system.cushion()) {
            (Some(op), Some(c)) => {
                let k = &op.constants;
                let _ = writeln!(
                    s,
                    "  cushion {} m thick, contact area {} m², density {} kg/m³\n  \
                     seat stress {:.1} Pa -> pre-strain {:.5} ({}), strain amplitude {}, static deflection {:.2} mm\n  \
                     foam constants: k = {:.1} Pa, alpha = {:.4}, b = {:.5} s^alpha, C1 = {:.1} Pa, C2 = {:.2} Pa·s^alpha",
                    c.thickness_m(),
                    c.contact_area_m2(),
                    op.density_kg_per_m3,
                    op.seat_stress_pa,
                    op.pre_strain,
                    if op.pre_strain_auto {
                        "auto, from the seat load"
                    } else {
                        "given"
                    },
                    op.strain_amplitude,
                    op.static_deflection_m * 1e3,
                    k.k_pa(),
                    k.alpha(),
                    k.b_s_alpha(),
                    k.c1_pa(),
                    k.c2_pa_s_alpha()
                );
                if let Some(why) = &op.clamped {
                    let _ = writeln!(s, "  CLAMPED outside the foam table: {why}");
                }
                if let Some(why) = &op.extrapolated {
                    let _ = writeln!(
                        s,
                        "  OUTSIDE the foam table, constants continued by the foam's continuation law: {why}"
                    );
                }
            }
            _ => {
                let _ = writeln!(s, "  rigid seat (no cushion)");
            }
        }
        if let Some(e) = &r.case.excitation {
            let _ = writeln!(
                s,
                "  excitation {}: weighting {}, band {}-{} Hz ({} quadrature nodes), floor a_w {:.4} m/s²",
                e.label,
                e.weighting,
                e.band_hz.0,
                e.band_hz.1,
                e.nodes_hz().len(),
                e.floor_weighted_rms_m_per_s2()
            );
            if let Some(line) = e.record_line() {
                let _ = writeln!(s, "  {line}");
            }
        }
    }
    s
}

/// A note when the body's static mass H(0) differs by more than 2 % from the seat load
/// (seat-load fraction × body mass): the pre-strain then follows the seat load, not H(0).
pub fn seated_mass_warning(study: &Study) -> Option<String> {
    let o = study.occupant.as_ref()?;
    let h0 = crate::body::BodyModel::static_mass_kg(&o.body);
    let seated = o.seat_load_fraction * o.body_mass_kg;
    ((h0 - seated).abs() > 0.02 * seated).then(|| {
        format!(
            "the body's static mass H(0) = {h0:.2} kg differs from seat_load_fraction × body_mass_kg = {seated:.2} kg; \
             the pre-strain follows the seat load"
        )
    })
}
