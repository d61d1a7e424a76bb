//! Plots and the report of a results folder: reads what `seatopt run` wrote (the Parquet files and
//! the study embedded in their metadata) and writes `figures/*.svg|png`, `report.html` and
//! `report.md` beside them. `seatopt run` calls it at the end (unless `--no-plots`), and
//! `seatopt plot DIR` calls it on demand, so both give the same pictures.

use super::explore::{Curve, CurvesView, DesignEntry, DesignsView, Field, Histograms, ParetoView, Point, View};
use super::parquet::OutputError;
use super::plot::{
    self, Band, BandChart, BarChart, BarGroup, ColourBy, Heatmap, LineChart, Marker, ScatterMatrix, Series,
};
use super::report::Report;
use crate::study::evaluate::EvaluateSpec;
use crate::study::identify::IdentifySpec;
use crate::study::montecarlo::MonteCarloSpec;
use crate::study::objectives::Objective;
use crate::study::objectives::column_label;
use crate::study::pareto::ParetoSpec;
use crate::study::sensitivity::SensitivitySpec;
use crate::study::{Study, StudyKind};
use polars::prelude::*;
use std::path::{Path, PathBuf};

/// Provenance of a run, written by `seatopt run` as `run.json` and shown in the report.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct RunRecord {
    pub finished_utc: String,
    pub run_seconds: f64,
    pub threads: usize,
    pub seatopt_version: String,
}

impl RunRecord {
    /// A record of a run that took `run_seconds` and ends now.
    pub fn now(run_seconds: f64) -> Self {
        Self {
            finished_utc: utc_now(),
            run_seconds,
            threads: rayon::current_num_threads(),
            seatopt_version: env!("CARGO_PKG_VERSION").to_owned(),
        }
    }
}

/// Current UTC time as `YYYY-MM-DD HH:MM:SS UTC` (civil-from-days, H. Hinnant's algorithm).
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC",
        rem / 3600,
        (rem % 3600) / 60,
        rem % 60
    )
}

fn err(path: &Path, e: impl std::fmt::Display) -> OutputError {
    OutputError::Io {
        path: path.to_owned(),
        reason: e.to_string(),
    }
}

fn read(path: &Path) -> Result<DataFrame, OutputError> {
    let file = std::fs::File::open(path).map_err(|e| err(path, e))?;
    ParquetReader::new(file).finish().map_err(|e| err(path, e))
}

/// Samples kept per design for the histograms: every k-th sample of a design, k chosen so that
/// at most this many remain (a 4.5 M-sample folder plots in the memory of a small one).
const HISTOGRAM_SAMPLES_PER_DESIGN: u64 = 20_000;
/// Samples kept over all designs together: a DOE of many designs keeps fewer per design (never
/// fewer than [`HISTOGRAM_SAMPLES_MIN_PER_DESIGN`]).
const HISTOGRAM_SAMPLES_TOTAL: u64 = 2_000_000;
const HISTOGRAM_SAMPLES_MIN_PER_DESIGN: u64 = 1_000;
/// Bins of the report's on-demand histograms.
const EXPLORE_HISTOGRAM_BINS: usize = 40;
/// Rows of samples.parquet read at a time.
const SAMPLE_SLICE_ROWS: usize = 1 << 18;

/// The designs the monte-carlo figures show: every design up to four; else the two with the
/// lowest and the two with the highest p95 peak apparent mass (from designs.parquet; NaN last).
fn shown_designs<'a>(spec: &'a MonteCarloSpec, designs: &DataFrame) -> Vec<&'a crate::study::design::Design> {
    if spec.designs.len() <= 4 {
        return spec.designs.iter().collect();
    }
    let p95 = f64s(designs, "peak_apparent_mass_kg_p95");
    let mut order: Vec<usize> = (0..spec.designs.len())
        .filter(|&i| p95.get(i).is_some_and(|v| v.is_finite()))
        .collect();
    if order.len() < 4 {
        return spec.designs.iter().take(4).collect();
    }
    order.sort_by(|&a, &b| p95[a].total_cmp(&p95[b]));
    let picked = [order[0], order[1], order[order.len() - 2], order[order.len() - 1]];
    picked.iter().map(|&i| &spec.designs[i]).collect()
}

/// Samples kept per design when `designs` designs are read together.
fn samples_per_design(designs: usize) -> u64 {
    (HISTOGRAM_SAMPLES_TOTAL / designs.max(1) as u64)
        .clamp(HISTOGRAM_SAMPLES_MIN_PER_DESIGN, HISTOGRAM_SAMPLES_PER_DESIGN)
}

/// `columns` of samples.parquet for each design of `wanted` (per design, per column, the finite
/// values), every k-th sample of a design kept (k = ⌈samples / per_design⌉, the design's sample
/// count from `counts`), read [`SAMPLE_SLICE_ROWS`] rows and these columns at a time.
fn thinned_samples(
    path: &Path,
    columns: &[&str],
    wanted: &[u64],
    counts: &[u64],
    per_design: u64,
) -> Result<Vec<Vec<Vec<f64>>>, OutputError> {
    let open = || std::fs::File::open(path).map_err(|e| err(path, e));
    let rows = ParquetReader::new(open()?).num_rows().map_err(|e| err(path, e))?;
    let stride: Vec<u64> = wanted
        .iter()
        .map(|&id| {
            let n = counts.get(id as usize).copied().unwrap_or(0);
            n.div_ceil(per_design.max(1)).max(1)
        })
        .collect();
    let slot: std::collections::HashMap<u64, usize> = wanted.iter().enumerate().map(|(w, &id)| (id, w)).collect();
    let mut seen = vec![0u64; wanted.len()];
    let mut out = vec![vec![Vec::new(); columns.len()]; wanted.len()];
    let mut names: Vec<String> = vec!["design_id".to_owned()];
    names.extend(columns.iter().map(|c| c.to_string()));
    for start in (0..rows).step_by(SAMPLE_SLICE_ROWS) {
        let slice = ParquetReader::new(open()?)
            .with_columns(Some(names.clone()))
            .with_slice(Some((start, SAMPLE_SLICE_ROWS)))
            .finish()
            .map_err(|e| err(path, e))?;
        let ids = slice
            .column("design_id")
            .and_then(|c| c.u64().cloned())
            .map_err(|e| err(path, e))?;
        let values: Vec<Vec<f64>> = columns.iter().map(|c| f64s(&slice, c)).collect();
        for (i, id) in ids.iter().enumerate() {
            let Some(&w) = id.and_then(|id| slot.get(&id)) else {
                continue;
            };
            seen[w] += 1;
            if !(seen[w] - 1).is_multiple_of(stride[w]) {
                continue;
            }
            for (k, v) in values.iter().enumerate() {
                if let Some(x) = v.get(i).copied().filter(|x| x.is_finite()) {
                    out[w][k].push(x);
                }
            }
        }
    }
    Ok(out)
}

/// A text as (line number, line) rows, for the report's file listings.
fn numbered_lines(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .enumerate()
        .map(|(i, l)| vec![(i + 1).to_string(), l.to_owned()])
        .collect()
}

fn f64s(df: &DataFrame, name: &str) -> Vec<f64> {
    df.column(name)
        .ok()
        .and_then(|c| c.cast(&DataType::Float64).ok())
        .map(|c| {
            c.f64()
                .map(|a| a.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
                .unwrap_or_default()
        })
        .unwrap_or_default()
}

fn strs(df: &DataFrame, name: &str) -> Vec<String> {
    df.column(name)
        .ok()
        .and_then(|c| c.cast(&DataType::String).ok())
        .map(|c| {
            c.str()
                .map(|a| a.iter().map(|v| v.unwrap_or("").to_owned()).collect())
                .unwrap_or_default()
        })
        .unwrap_or_default()
}

/// A table's `foam` column when the foam is a design choice there (two names or more), else
/// empty: a report shows the foam only where it tells designs apart.
fn varying_foams(df: &DataFrame) -> Vec<String> {
    let foams = strs(df, "foam");
    if foams.iter().any(|f| Some(f) != foams.first()) {
        foams
    } else {
        Vec::new()
    }
}

/// The study a results folder was made from (embedded in its Parquet metadata).
pub fn study_of(dir: &Path) -> Result<Study, OutputError> {
    use polars::prelude::SerReader as _;
    let first = [
        "summary.parquet",
        "designs.parquet",
        "front.parquet",
        "sobol.parquet",
        "curves.parquet",
        "seat_test.parquet",
    ]
    .iter()
    .map(|n| dir.join(n))
    .find(|p| p.exists())
    .ok_or_else(|| {
        err(
            dir,
            "no seatopt results here (summary, designs, front, sobol, curves or seat_test .parquet)",
        )
    })?;
    let file = std::fs::File::open(&first).map_err(|e| err(&first, e))?;
    let mut reader = ParquetReader::new(file);
    let md = reader.get_metadata().map_err(|e| err(&first, e))?.clone();
    let get = |k: &str| {
        md.key_value_metadata()
            .as_ref()
            .and_then(|kv| kv.iter().find(|x| x.key == k).and_then(|x| x.value.clone()))
    };
    let text = get("seatopt.study_toml").ok_or_else(|| err(&first, "no seatopt study metadata"))?;
    let path = get("seatopt.study_path").unwrap_or_else(|| "study.toml".to_owned());
    let includes =
        crate::study::include::from_metadata(get("seatopt.study_includes").as_deref()).map_err(|e| err(&first, e))?;
    let inputs = crate::study::inputs::InputFile::from_metadata(get("seatopt.study_inputs").as_deref())
        .map_err(|e| err(&first, e))?;
    Study::from_results(dir, Path::new(&path), &text, &includes, &inputs).map_err(|e| err(&first, e))
}

fn fmt(v: f64) -> String {
    if v.is_nan() {
        "–".to_owned()
    } else if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:.4e}")
    } else {
        format!("{v:.4}")
    }
}

/// Write the figures and the report of the results in `dir`; returns the files written.
pub fn write_all(dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let study = study_of(dir)?;
    let fig = dir.join("figures");
    let mut report = Report::new(format!("seatopt study \"{}\"", study.name));
    if !study.description.is_empty() {
        report.paragraph(study.description.clone());
    }
    let run: RunRecord = std::fs::read_to_string(dir.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    let mut provenance = vec![
        ("study", study.name.clone()),
        ("kind", study.kind.as_str().to_owned()),
        ("study file", study.source.path.display().to_string()),
        ("study SHA-256", study.source.sha256.clone()),
        ("seatopt version", env!("CARGO_PKG_VERSION").to_owned()),
        ("seed", study.seed.to_string()),
        (
            "finished",
            if run.finished_utc.is_empty() {
                "–".to_owned()
            } else {
                run.finished_utc.clone()
            },
        ),
        (
            "run time",
            if run.run_seconds > 0.0 {
                format!("{:.2} s on {} threads", run.run_seconds, run.threads)
            } else {
                "–".to_owned()
            },
        ),
    ];
    for inc in &study.source.includes {
        provenance.push((
            "included file",
            format!("[{}] from {} (SHA-256 {})", inc.section, inc.from, &inc.sha256[..12]),
        ));
    }
    report.key_values("Provenance", &provenance);
    let mut figures: Vec<(String, Vec<PathBuf>)> = Vec::new();
    let plot_err = |e: plot::PlotError| err(&fig, e);
    match &study.kind {
        StudyKind::Evaluate(spec) => evaluate(&study, spec, dir, &fig, &mut report, &mut figures).map_err(plot_err)?,
        StudyKind::MonteCarlo(spec) => monte_carlo(&study, spec, dir, &fig, &mut report, &mut figures)?,
        StudyKind::Pareto(spec) => pareto(&study, spec, dir, &fig, &mut report, &mut figures)?,
        StudyKind::Sensitivity(spec) => sensitivity(spec, dir, &fig, &mut report, &mut figures)?,
        StudyKind::Identify(spec) => identify(spec, dir, &fig, &mut report, &mut figures)?,
        StudyKind::Simulate(_) => simulate(&study, dir, &fig, &mut report, &mut figures)?,
        StudyKind::SeatTest(_) => seat_test(dir, &fig, &mut report, &mut figures)?,
    }
    let mut written = Vec::new();
    for (heading, paths) in &figures {
        report.figure(heading, paths).map_err(|e| err(&fig, e))?;
        written.extend(paths.iter().cloned());
    }
    report.table("Study file", &["line", "text"], &numbered_lines(&study.source.text));
    for inc in &study.source.includes {
        report.table(
            &format!("Included file {} ([{}])", inc.from, inc.section),
            &["line", "text"],
            &numbered_lines(&inc.text),
        );
    }
    let files = report.write(dir, Path::new("figures")).map_err(|e| err(dir, e))?;
    written.push(files.html);
    written.push(files.markdown);
    Ok(written)
}

type Figures = Vec<(String, Vec<PathBuf>)>;

/// A chart's curves as an interactive view with one toggle per case; `y_label` names the
/// quantity when the chart's own axis title is short.
fn curves_view(chart: &LineChart, y_label: &str) -> View {
    View::Curves(CurvesView {
        title: chart.title.clone(),
        x_label: chart.x_label.clone(),
        y_label: y_label.to_owned(),
        log_x: chart.log_x,
        log_y: chart.log_y,
        series: chart
            .series
            .iter()
            .map(|s| Curve {
                name: s.name.clone(),
                x: s.x.clone(),
                y: s.y.clone(),
            })
            .collect(),
    })
}

fn evaluate(
    study: &Study,
    spec: &EvaluateSpec,
    dir: &Path,
    fig: &Path,
    report: &mut Report,
    figures: &mut Figures,
) -> Result<(), plot::PlotError> {
    let curves = read(&dir.join("curves.parquet")).map_err(|e| plot::PlotError::Draw {
        path: dir.join("curves.parquet"),
        message: e.to_string(),
    })?;
    let summary = read(&dir.join("summary.parquet")).map_err(|e| plot::PlotError::Draw {
        path: dir.join("summary.parquet"),
        message: e.to_string(),
    })?;
    let cases = strs(&summary, "case");
    let (case_col, f) = (strs(&curves, "case"), f64s(&curves, "frequency_hz"));
    let (m_abs, m_ph, t_abs) = (
        f64s(&curves, "apparent_mass_abs_kg"),
        f64s(&curves, "apparent_mass_phase_deg"),
        f64s(&curves, "transmissibility_abs"),
    );
    let pick = |name: &str, v: &[f64]| -> (Vec<f64>, Vec<f64>) {
        let idx: Vec<usize> = (0..case_col.len()).filter(|&i| case_col[i] == name).collect();
        (idx.iter().map(|&i| f[i]).collect(), idx.iter().map(|&i| v[i]).collect())
    };
    let log_x = study.spacing == crate::seat::Spacing::Log;
    let (peak_m, peak_f) = (
        f64s(&summary, "peak_apparent_mass_kg"),
        f64s(&summary, "peak_frequency_hz"),
    );
    let mut top = LineChart {
        title: format!("Apparent mass at the seat plate — {}", study.name),
        x_label: "frequency (Hz)".into(),
        y_label: "|M| (kg)".into(),
        log_x,
        ..Default::default()
    };
    let mut bottom = LineChart {
        x_label: "frequency (Hz)".into(),
        y_label: "phase of M (deg)".into(),
        log_x,
        ..Default::default()
    };
    let mut trans = LineChart {
        title: format!("Transmissibility plate → cushion top — {}", study.name),
        x_label: "frequency (Hz)".into(),
        y_label: "|T|".into(),
        log_x,
        ..Default::default()
    };
    for (k, c) in cases.iter().enumerate() {
        let (x, y) = pick(c, &m_abs);
        top.series.push(Series { name: c.clone(), x, y });
        let (x, y) = pick(c, &m_ph);
        bottom.series.push(Series { name: c.clone(), x, y });
        // Label a peak unless it sits on top of one already labelled (close cushion cases).
        let crowded = top.markers.iter().any(|m| {
            !m.label.is_empty() && (m.x - peak_f[k]).abs() < 0.5 && (m.y - peak_m[k]).abs() < 0.08 * peak_m[k]
        });
        top.markers.push(Marker {
            x: peak_f[k],
            y: peak_m[k],
            label: if crowded {
                String::new()
            } else {
                format!("{:.1} kg @ {:.2} Hz", peak_m[k], peak_f[k])
            },
        });
        let (x, y) = pick(c, &t_abs);
        trans.series.push(Series { name: c.clone(), x, y });
    }
    report.explore(
        "Apparent mass, case by case (switch cases on and off)",
        &curves_view(&top, "apparent mass |M| (kg)"),
    );
    report.explore(
        "Transmissibility, case by case",
        &curves_view(&trans, "transmissibility |T| (-)"),
    );
    figures.push((
        "Apparent mass |M| and phase".into(),
        plot::stacked_line_chart(&fig.join("apparent_mass"), &top, &bottom)?,
    ));
    figures.push((
        "Transmissibility |T|".into(),
        plot::line_chart(&fig.join("transmissibility"), &trans)?,
    ));

    // Foam moduli at each cushion case's operating point.
    let (k, a, b, c1, c2) = (
        f64s(&summary, "k_pa"),
        f64s(&summary, "alpha"),
        f64s(&summary, "b_s_alpha"),
        f64s(&summary, "c1_pa"),
        f64s(&summary, "c2_pa_s_alpha"),
    );
    let grid: Vec<f64> = study.grid.frequency_hz().to_vec();
    let mut storage = LineChart {
        title: "Foam dynamic modulus at each operating point".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "G' (kPa)".into(),
        log_x: true,
        ..Default::default()
    };
    let mut loss = LineChart {
        x_label: "frequency (Hz)".into(),
        y_label: "G'' (kPa)".into(),
        log_x: true,
        ..Default::default()
    };
    for (i, c) in cases.iter().enumerate() {
        let Ok(law) = crate::foam::FractionalZener::new(k[i], a[i], b[i], c1[i], c2[i]) else {
            continue;
        };
        let g: Vec<_> = grid
            .iter()
            .map(|&f| law.modulus_pa(2.0 * std::f64::consts::PI * f.max(1e-3)))
            .collect();
        storage.series.push(Series {
            name: c.clone(),
            x: grid.clone(),
            y: g.iter().map(|z| z.re / 1e3).collect(),
        });
        loss.series.push(Series {
            name: c.clone(),
            x: grid.clone(),
            y: g.iter().map(|z| z.im / 1e3).collect(),
        });
    }
    if !storage.series.is_empty() {
        figures.push((
            "Foam storage and loss moduli".into(),
            plot::stacked_line_chart(&fig.join("foam_moduli"), &storage, &loss)?,
        ));
    }

    // ISO: weighting, input PSD, weighted floor and seat spectra.
    let resolved = crate::study::evaluate::resolve(study, spec).unwrap_or_default();
    let with_ex: Vec<_> = resolved.iter().filter(|r| r.case.excitation.is_some()).collect();
    if !with_ex.is_empty() {
        let band: Vec<f64> = (0..=300).map(|i| 0.5 * (160.0f64).powf(i as f64 / 300.0)).collect();
        let mut weighting = LineChart {
            title: "Frequency weightings used (ISO 2631-1 / ISO 8041-1)".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "weighting factor |W|".into(),
            log_x: true,
            log_y: true,
            ..Default::default()
        };
        let mut psd = LineChart {
            title: "Floor acceleration PSD".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "G ((m/s²)²/Hz)".into(),
            log_x: true,
            log_y: true,
            ..Default::default()
        };
        let mut weighted = LineChart {
            title: "Weighted acceleration spectra: floor G·W² and seat G·W²·|T|²".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "weighted PSD ((m/s²)²/Hz)".into(),
            log_x: true,
            log_y: true,
            ..Default::default()
        };
        let mut seen_w = Vec::new();
        let mut seen_e = Vec::new();
        for r in &with_ex {
            let e = r.case.excitation.as_ref().expect("filtered");
            if !seen_w.contains(&e.weighting) {
                seen_w.push(e.weighting);
                weighting.series.push(Series {
                    name: e.weighting.to_string(),
                    x: band.clone(),
                    y: band.iter().map(|&f| e.weighting.factor(f)).collect(),
                });
            }
            if !seen_e.contains(&e.label) {
                seen_e.push(e.label.clone());
                psd.series.push(Series {
                    name: e.label.clone(),
                    x: band.clone(),
                    y: band.iter().map(|&f| e.spectrum.psd(f)).collect(),
                });
                weighted.series.push(Series {
                    name: format!("floor, {}", e.label),
                    x: band.clone(),
                    y: band
                        .iter()
                        .map(|&f| e.spectrum.psd(f) * e.weighting.factor_sq(f))
                        .collect(),
                });
            }
            if r.system.cushion().is_some() {
                weighted.series.push(Series {
                    name: format!("seat, {}", r.case.name),
                    x: band.clone(),
                    y: band
                        .iter()
                        .map(|&f| {
                            e.spectrum.psd(f)
                                * e.weighting.factor_sq(f)
                                * r.system.transmissibility(2.0 * std::f64::consts::PI * f).norm_sqr()
                        })
                        .collect(),
                });
            }
        }
        figures.push((
            "Weighting curves".into(),
            plot::line_chart(&fig.join("weighting"), &weighting)?,
        ));
        figures.push(("Input spectra".into(), plot::line_chart(&fig.join("input_psd"), &psd)?));
        figures.push((
            "Weighted floor and seat spectra".into(),
            plot::line_chart(&fig.join("weighted_spectra"), &weighted)?,
        ));
    }

    let mut headers = vec![
        "case",
        "peak |M| (kg)",
        "at (Hz)",
        "peak |T|",
        "at (Hz)",
        "pre-strain",
        "amplitude",
        "deflection (mm)",
    ];
    let has_iso = summary.column("seat_value").is_ok();
    if has_iso {
        headers.extend([
            "excitation",
            "floor a_w (m/s²)",
            "seat a_w (m/s²)",
            "SEAT (%)",
            "comfort",
        ]);
    }
    let (pt, ptf, e0, ea, defl) = (
        f64s(&summary, "peak_transmissibility"),
        f64s(&summary, "peak_transmissibility_frequency_hz"),
        f64s(&summary, "pre_strain"),
        f64s(&summary, "strain_amplitude"),
        f64s(&summary, "static_deflection_m"),
    );
    let (ex, fw, sw, sv, cf) = (
        strs(&summary, "excitation"),
        f64s(&summary, "floor_weighted_rms_ms2"),
        f64s(&summary, "seat_weighted_rms_ms2"),
        f64s(&summary, "seat_value_percent"),
        strs(&summary, "comfort"),
    );
    let rows: Vec<Vec<String>> = (0..cases.len())
        .map(|i| {
            let mut r = vec![
                cases[i].clone(),
                fmt(peak_m[i]),
                fmt(peak_f[i]),
                fmt(pt[i]),
                fmt(ptf[i]),
                fmt(e0[i]),
                fmt(ea[i]),
                fmt(defl[i] * 1e3),
            ];
            if has_iso {
                r.extend([ex[i].clone(), fmt(fw[i]), fmt(sw[i]), fmt(sv[i]), cf[i].clone()]);
            }
            r
        })
        .collect();
    report.table("Summary (summary.parquet)", &headers, &rows);
    foam_table_note(report, &summary, &cases);
    Ok(())
}

/// A paragraph naming the cases whose operating point left the foam's table (the
/// `operating_point_extrapolated` and `operating_point_clamped` columns of an evaluate or simulate
/// summary; folders written before them have neither and get no paragraph).
fn foam_table_note(report: &mut Report, summary: &DataFrame, cases: &[String]) {
    let (x, c) = (
        strs(summary, "operating_point_extrapolated"),
        strs(summary, "operating_point_clamped"),
    );
    let mut lines = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        if let Some(why) = x.get(i).filter(|w| !w.is_empty()) {
            lines.push(format!(
                "\"{case}\": outside the foam's dynamic table, constants continued by the continuation law ({why})"
            ));
        }
        if let Some(why) = c.get(i).filter(|w| !w.is_empty()) {
            lines.push(format!(
                "\"{case}\": outside the foam's dynamic table, constants clamped to its edge ({why})"
            ));
        }
    }
    if !lines.is_empty() {
        report.paragraph(format!("Not on measured foam data: {}.", lines.join("; ")));
    }
}

fn monte_carlo(
    study: &Study,
    spec: &MonteCarloSpec,
    dir: &Path,
    fig: &Path,
    report: &mut Report,
    figures: &mut Figures,
) -> Result<(), OutputError> {
    use crate::study::sample::{DesignContext, Scratch, Status, evaluate_sample};
    let designs = read(&dir.join("designs.parquet"))?;
    let pe = |e: plot::PlotError| err(fig, e);
    // The designs the figures show: all of them up to four, else the two best and the two worst
    // by the p95 peak |M|, said in the report (every design is in the table below and in
    // designs.parquet).
    let shown = shown_designs(spec, &designs);
    if shown.len() < spec.designs.len() {
        let names: Vec<&str> = shown.iter().map(|d| d.name.as_str()).collect();
        report.paragraph(format!(
            "The figures show {} of the {} designs: the two with the lowest and the two with the highest p95 peak \
             apparent mass ({}). Every design's statistics are in the table below and in designs.parquet.",
            shown.len(),
            spec.designs.len(),
            names.join(", ")
        ));
    }
    // Population band of |M|: the first 200 occupants of each shown design, re-evaluated.
    // A design's label names the variables the designs differ by (all of the cushion's when
    // there is one design), so that the legends tell the designs apart.
    use crate::study::design::DesignVariable;
    let varying: Vec<DesignVariable> = DesignVariable::ALL
        .into_iter()
        .filter(|v| {
            let first = spec.designs.first().and_then(|d| d.column_value(*v));
            spec.designs.iter().any(|d| d.column_value(*v) != first)
        })
        .collect();
    let first_foam = spec.designs.first().and_then(|d| d.foam.as_ref());
    let foams_vary = spec.designs.iter().any(|d| d.foam.as_ref() != first_foam);
    let labelled = if varying.is_empty() && !foams_vary {
        vec![
            DesignVariable::Thickness,
            DesignVariable::Density,
            DesignVariable::ContactArea,
        ]
    } else {
        varying
    };
    let design_label = |d: &crate::study::design::Design| {
        let short = crate::number::Short;
        let parts: Vec<String> = labelled
            .iter()
            .filter_map(|v| d.column_value(*v).map(|x| (v, x)))
            .map(|(v, x)| match v {
                DesignVariable::Thickness => format!("h {} mm", short(x * 1e3)),
                DesignVariable::Density => format!("ρ {} kg/m³", short(x)),
                DesignVariable::ContactArea => format!("S {} m²", short(x)),
                DesignVariable::PlateMass => format!("plate {} kg", short(x)),
                DesignVariable::ExcitationRms => format!("{} m/s²", short(x)),
                DesignVariable::SuspensionStiffness => format!("k {} N/m", short(x)),
                DesignVariable::SuspensionDamping => format!("c {} N·s/m", short(x)),
                DesignVariable::SuspensionTravel => format!("travel {} mm", short(x * 1e3)),
            })
            .collect();
        let foam = d.foam.as_ref().filter(|_| foams_vary).map(|f| f.name.clone());
        let parts: Vec<String> = foam.into_iter().chain(parts).collect();
        format!("{}: {}", d.name, parts.join(", "))
    };
    let mut bands = Vec::new();
    let grid = study.grid.frequency_hz().to_vec();
    for d in &shown {
        let Ok(ctx) = DesignContext::new(study, &spec.setup, d, spec.designs.len() != 1) else {
            continue;
        };
        let mut scratch = Scratch::new(&ctx);
        let mut curves: Vec<Vec<f64>> = Vec::new();
        for i in 0..spec.setup.population.size.min(200) {
            let r = evaluate_sample(&ctx, i, &mut scratch);
            if r.status != Status::Failed && r.objectives.peak_apparent_mass_kg.is_finite() {
                let c = &scratch.curve;
                curves.push((0..c.len()).map(|j| c.apparent_mass_abs_kg(j)).collect());
            }
        }
        if curves.is_empty() {
            continue;
        }
        let q = |p: f64| -> Vec<f64> {
            (0..grid.len())
                .map(|j| {
                    let mut v: Vec<f64> = curves.iter().map(|c| c[j]).collect();
                    v.sort_by(f64::total_cmp);
                    v[((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1]
                })
                .collect()
        };
        bands.push(Band {
            name: design_label(d),
            x: grid.clone(),
            median: q(0.5),
            lo: q(0.05),
            hi: q(0.95),
        });
    }
    let n_shown = spec.setup.population.size.min(200);
    figures.push((
        format!("Population band of |M| (first {n_shown} occupants per design)"),
        plot::band_chart(
            &fig.join("population_band"),
            &BandChart {
                title: format!("Apparent mass over the population — {}", study.name),
                x_label: "frequency (Hz)".into(),
                y_label: "|M| (kg)".into(),
                log_x: study.spacing == crate::seat::Spacing::Log,
                log_y: false,
                band_label: "5th–95th percentile".into(),
                groups: bands,
            },
        )
        .map_err(pe)?,
    ));
    // Histograms of objectives from samples.parquet, thinned to a bounded number of samples per
    // design and read a slice at a time (memory flat in the sample count).
    // With a [signal], the time histories' dose, peaks and contact beside the frequency domain's.
    let objectives: Vec<(&str, &str)> = [
        Objective::PeakApparentMass,
        Objective::PeakFrequency,
        Objective::SeatValue,
    ]
    .into_iter()
    .chain(TIME_REPORTED.into_iter().filter(|o| {
        // A quantity that is 0 for every occupant (no lift-off, no bottoming) has no distribution.
        f64s(&designs, &format!("{}_max", o.column()))
            .iter()
            .any(|v| *v != 0.0 && v.is_finite())
    }))
    .map(|o| (o.column(), o.label()))
    .collect();
    // Every design is read (for the report's selector), the figures use the shown ones.
    let wanted: Vec<u64> = spec.designs.iter().map(|d| d.id).collect();
    let counts = designs
        .column("samples")
        .ok()
        .and_then(|c| c.u64().ok().cloned())
        .map(|c| c.iter().map(|v| v.unwrap_or(0)).collect::<Vec<_>>())
        .unwrap_or_default();
    // The objectives of the selector: those designs.parquet has statistics of.
    let explored: Vec<Objective> = Objective::ALL
        .into_iter()
        .filter(|o| designs.column(&format!("{}_p95", o.column())).is_ok())
        .collect();
    let mut read_columns: Vec<&str> = objectives.iter().map(|(o, _)| *o).collect();
    for o in &explored {
        if !read_columns.contains(&o.column()) {
            read_columns.push(o.column());
        }
    }
    if let Ok(values) = thinned_samples(
        &dir.join("samples.parquet"),
        &read_columns,
        &wanted,
        &counts,
        samples_per_design(wanted.len()),
    ) {
        let at = |column: &str| read_columns.iter().position(|c| *c == column).unwrap_or(0);
        let entries = spec
            .designs
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let stat = |o: &Objective, s: &str| {
                    f64s(&designs, &format!("{}_{s}", o.column()))
                        .get(i)
                        .copied()
                        .unwrap_or(f64::NAN)
                };
                DesignEntry {
                    name: d.name.clone(),
                    label: design_label(d),
                    p50: explored.iter().map(|o| stat(o, "p50")).collect(),
                    p95: explored.iter().map(|o| stat(o, "p95")).collect(),
                }
            })
            .collect();
        let histograms = explored
            .iter()
            .map(|o| {
                let per_design: Vec<Vec<f64>> = values.iter().map(|v| v[at(o.column())].clone()).collect();
                Histograms::binned(o.column(), o.label(), &per_design, EXPLORE_HISTOGRAM_BINS)
            })
            .collect();
        report.explore(
            "Designs: choose which to show (histograms from samples.parquet)",
            &View::Designs(DesignsView {
                designs: entries,
                objectives: histograms,
            }),
        );
        for (k, (obj, label)) in objectives.into_iter().enumerate() {
            let groups: Vec<(String, Vec<f64>)> = shown
                .iter()
                .filter_map(|d| wanted.iter().position(|&id| id == d.id))
                .map(|w| (design_label(&spec.designs[w]), values[w][k].clone()))
                .filter(|(_, x): &(String, Vec<f64>)| !x.is_empty())
                .collect();
            if groups.is_empty() {
                continue;
            }
            figures.push((
                format!("Distribution of {label}"),
                plot::histogram(
                    &fig.join(format!("hist_{obj}")),
                    &format!("{label} over the population"),
                    label,
                    &groups,
                    40,
                )
                .map_err(pe)?,
            ));
        }
    }
    // Design statistics table.
    let names = strs(&designs, "design");
    let foams = varying_foams(&designs);
    let mut headers: Vec<String> = vec!["design".into()];
    if !foams.is_empty() {
        headers.push("foam".into());
    }
    headers.extend([
        "thickness (mm)".into(),
        "density (kg/m³)".into(),
        "area (m²)".into(),
        "feasible %".into(),
        "clamped %".into(),
        "outside table %".into(),
    ]);
    let reported: Vec<&str> = [
        Objective::PeakApparentMass,
        Objective::PeakFrequency,
        Objective::SeatValue,
    ]
    .into_iter()
    .chain(
        TIME_REPORTED
            .into_iter()
            .filter(|o| designs.column(&format!("{}_p95", o.column())).is_ok()),
    )
    .map(Objective::column)
    .collect();
    for o in &reported {
        headers.push(column_label(&format!("{o}_p50")));
        headers.push(column_label(&format!("{o}_p95")));
    }
    let col = |n: &str| f64s(&designs, n);
    let (th, rho, area, share) = (
        col("thickness_m"),
        col("density_kg_per_m3"),
        col("contact_area_m2"),
        col("feasible_share"),
    );
    // Folders written before samples were flagged have no clamped_share: "–".
    let clamped = col("clamped_share");
    let extrapolated = col("extrapolated_share");
    let stats: Vec<Vec<f64>> = reported
        .iter()
        .flat_map(|o| [col(&format!("{o}_p50")), col(&format!("{o}_p95"))])
        .collect();
    const TABLE_DESIGNS: usize = 500;
    let rows: Vec<Vec<String>> = (0..names.len().min(TABLE_DESIGNS))
        .map(|i| {
            let mut r = vec![names[i].clone()];
            r.extend(foams.get(i).cloned());
            r.extend([
                fmt(th[i] * 1e3),
                fmt(rho[i]),
                fmt(area[i]),
                fmt(100.0 * share[i]),
                fmt(100.0 * clamped.get(i).copied().unwrap_or(f64::NAN)),
                fmt(100.0 * extrapolated.get(i).copied().unwrap_or(f64::NAN)),
            ]);
            r.extend(stats.iter().map(|s| fmt(s[i])));
            r
        })
        .collect();
    let heading = if names.len() > TABLE_DESIGNS {
        format!(
            "Design statistics (designs.parquet; the first {TABLE_DESIGNS} of {} designs)",
            names.len()
        )
    } else {
        "Design statistics (designs.parquet)".to_owned()
    };
    report.table(&heading, &headers, &rows);
    let outside: Vec<&str> = (0..names.len())
        .filter(|&i| extrapolated.get(i).is_some_and(|s| *s > 0.05))
        .map(|i| names[i].as_str())
        .collect();
    if !outside.is_empty() {
        report.paragraph(format!(
            "{} of {} designs have more than 5 % of their occupants outside the foam's dynamic table ({}): their constants come from the continuation law (static-curve tangent and Kraus amplitude law), not from measured rows. Bound this with [constraints] max_extrapolated_share.",
            outside.len(),
            names.len(),
            outside.iter().take(8).copied().collect::<Vec<_>>().join(", ")
        ));
    }
    Ok(())
}

fn pareto(
    study: &Study,
    spec: &ParetoSpec,
    dir: &Path,
    fig: &Path,
    report: &mut Report,
    figures: &mut Figures,
) -> Result<(), OutputError> {
    let front = read(&dir.join("front.parquet"))?;
    let gens = read(&dir.join("generations.parquet"))?;
    let pe = |e: plot::PlotError| err(fig, e);
    let names: Vec<String> = spec.objectives.iter().map(|o| o.name()).collect();
    let cols: Vec<Vec<f64>> = names.iter().map(|n| f64s(&front, n)).collect();
    let n = cols.first().map(Vec::len).unwrap_or(0);
    let points: Vec<Vec<f64>> = (0..n).map(|i| cols.iter().map(|c| c[i]).collect()).collect();
    figures.push((
        "Pareto front (pairwise projections)".into(),
        plot::scatter_matrix(
            &fig.join("front"),
            &ScatterMatrix {
                title: format!("Robust Pareto front — {}", study.name),
                labels: names.iter().map(|n| column_label(n)).collect(),
                points,
                colour_by: Some(ColourBy {
                    label: "thickness (mm)".into(),
                    values: f64s(&front, "thickness_m").iter().map(|t| t * 1e3).collect(),
                }),
            },
        )
        .map_err(pe)?,
    ));
    let g = f64s(&gens, "generation");
    figures.push((
        "Hypervolume per generation".into(),
        plot::line_chart(
            &fig.join("hypervolume"),
            &LineChart {
                title: "Hypervolume per generation".into(),
                x_label: "generation".into(),
                y_label: "hypervolume (objective units)".into(),
                series: vec![
                    Series {
                        name: "population front".into(),
                        x: g.clone(),
                        y: f64s(&gens, "hypervolume"),
                    },
                    Series {
                        name: "archive".into(),
                        x: g,
                        y: f64s(&gens, "archive_hypervolume"),
                    },
                ],
                ..Default::default()
            },
        )
        .map_err(pe)?,
    ));
    let front_foams = varying_foams(&front);
    let mut headers: Vec<String> = if front_foams.is_empty() {
        vec![]
    } else {
        vec!["foam".to_owned()]
    };
    headers.extend([
        "thickness (mm)".to_owned(),
        "density (kg/m³)".into(),
        "area (m²)".into(),
        "plate (kg)".into(),
    ]);
    headers.extend(names.iter().map(|n| column_label(n)));
    headers.push("feasible %".into());
    headers.push("clamped %".into());
    headers.push("outside table %".into());
    // Fronts written before these shares were recorded have neither: "–".
    let (clamped, extrapolated) = (f64s(&front, "clamped_share"), f64s(&front, "extrapolated_share"));
    let percent = |v: &[f64], i: usize| fmt(100.0 * v.get(i).copied().unwrap_or(f64::NAN));
    let (th, rho, area, plate, share) = (
        f64s(&front, "thickness_m"),
        f64s(&front, "density_kg_per_m3"),
        f64s(&front, "contact_area_m2"),
        f64s(&front, "plate_mass_kg"),
        f64s(&front, "feasible_share"),
    );
    let ids: Vec<u64> = front
        .column("design_id")
        .ok()
        .and_then(|c| c.u64().ok().cloned())
        .map(|c| c.iter().map(|v| v.unwrap_or(0)).collect())
        .unwrap_or_else(|| (0..n as u64).collect());
    let mut fields = vec![
        (
            "thickness_mm",
            "thickness (mm)",
            th.iter().map(|t| t * 1e3).collect::<Vec<f64>>(),
        ),
        ("density_kg_per_m3", "density (kg/m³)", rho.clone()),
        ("contact_area_m2", "contact area (m²)", area.clone()),
        ("plate_mass_kg", "plate mass (kg)", plate.clone()),
    ];
    for (name, c) in names.iter().zip(&cols) {
        fields.push((name.as_str(), "", c.clone()));
    }
    fields.push((
        "feasible_percent",
        "feasible %",
        share.iter().map(|s| 100.0 * s).collect(),
    ));
    if extrapolated.len() == n {
        fields.push((
            "outside_table_percent",
            "outside foam table %",
            extrapolated.iter().map(|s| 100.0 * s).collect(),
        ));
    }
    // Variables the search held fixed carry no information: left out of the view.
    fields.retain(|(_, _, v)| v.iter().any(|x| x.is_finite() && Some(x) != v.first()) || v.len() < 2);
    if n > 0 && fields.len() >= 2 {
        let first_objective = fields
            .iter()
            .position(|f| f.0 == names.first().map_or("", String::as_str))
            .unwrap_or(0);
        let second = fields
            .iter()
            .position(|f| names.get(1).is_some_and(|n| f.0 == n.as_str()))
            .unwrap_or(if first_objective == 0 {
                1.min(fields.len() - 1)
            } else {
                0
            });
        report.explore(
            "Explore the front: hover, brush, pin",
            &View::Pareto(ParetoView {
                fields: fields
                    .iter()
                    .map(|(key, label, _)| Field {
                        key: key.to_string(),
                        label: if label.is_empty() {
                            column_label(key)
                        } else {
                            label.to_string()
                        },
                    })
                    .collect(),
                points: (0..n)
                    .map(|i| Point {
                        id: format!("design {}", ids[i]),
                        values: fields.iter().map(|f| f.2[i]).collect(),
                    })
                    .collect(),
                x: first_objective,
                y: second,
            }),
        );
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| cols[0][a].total_cmp(&cols[0][b]));
    let rows: Vec<Vec<String>> = order
        .iter()
        .map(|&i| {
            let mut r: Vec<String> = front_foams.get(i).cloned().into_iter().collect();
            r.extend([fmt(th[i] * 1e3), fmt(rho[i]), fmt(area[i]), fmt(plate[i])]);
            r.extend(cols.iter().map(|c| fmt(c[i])));
            r.push(fmt(100.0 * share[i]));
            r.push(percent(&clamped, i));
            r.push(percent(&extrapolated, i));
            r
        })
        .collect();
    report.table("Front (front.parquet), sorted by the first objective", &headers, &rows);
    let outside = extrapolated.iter().filter(|s| **s > 0.05).count();
    if outside > 0 {
        report.paragraph(format!(
            "{outside} of {n} front designs have more than 5 % of their occupants outside the foam's dynamic table: their constants come from the continuation law (static-curve tangent and Kraus amplitude law), not from measured rows. Bound this with [constraints] max_extrapolated_share."
        ));
    }
    Ok(())
}

fn sensitivity(
    spec: &SensitivitySpec,
    dir: &Path,
    fig: &Path,
    report: &mut Report,
    figures: &mut Figures,
) -> Result<(), OutputError> {
    let sobol = read(&dir.join("sobol.parquet"))?;
    let pe = |e: plot::PlotError| err(fig, e);
    let (input, output) = (strs(&sobol, "input"), strs(&sobol, "output"));
    let (s1, s1lo, s1hi, st, stlo, sthi) = (
        f64s(&sobol, "s1"),
        f64s(&sobol, "s1_lo"),
        f64s(&sobol, "s1_hi"),
        f64s(&sobol, "st"),
        f64s(&sobol, "st_lo"),
        f64s(&sobol, "st_hi"),
    );
    let names = &spec.names;
    for obj in ["peak_apparent_mass_kg", "peak_frequency_hz", "seat_value"] {
        let idx: Vec<usize> = (0..input.len()).filter(|&i| output[i] == obj).collect();
        if idx.is_empty() {
            continue;
        }
        let pick = |v: &[f64]| idx.iter().map(|&i| v[i]).collect::<Vec<_>>();
        figures.push((
            format!("Sobol indices of {obj}"),
            plot::bar_chart_with_errors(
                &fig.join(format!("sobol_{obj}")),
                &BarChart {
                    title: format!("Sobol indices of {obj} (95 % bootstrap intervals)"),
                    x_label: "input".into(),
                    y_label: "index".into(),
                    categories: idx.iter().map(|&i| input[i].clone()).collect(),
                    groups: vec![
                        BarGroup {
                            name: "S1 (first order)".into(),
                            values: pick(&s1),
                            lo: pick(&s1lo),
                            hi: pick(&s1hi),
                        },
                        BarGroup {
                            name: "ST (total)".into(),
                            values: pick(&st),
                            lo: pick(&stlo),
                            hi: pick(&sthi),
                        },
                    ],
                },
            )
            .map_err(pe)?,
        ));
    }
    if let Ok(spec_df) = read(&dir.join("sobol_spectrum.parquet")) {
        let (f, inp, stv) = (
            f64s(&spec_df, "frequency_hz"),
            strs(&spec_df, "input"),
            f64s(&spec_df, "st"),
        );
        let mut freqs: Vec<f64> = f.clone();
        freqs.dedup();
        let values: Vec<Vec<f64>> = names
            .iter()
            .map(|n| (0..f.len()).filter(|&i| inp[i] == *n).map(|i| stv[i]).collect())
            .collect();
        figures.push((
            "Total Sobol index of |M| per frequency".into(),
            plot::heatmap(
                &fig.join("sobol_spectrum"),
                &Heatmap {
                    title: "Which input drives which part of the |M| spectrum (ST)".into(),
                    x_label: "frequency (Hz)".into(),
                    y_label: "input".into(),
                    log_x: true,
                    x: freqs,
                    row_labels: names.clone(),
                    values,
                    colour_label: "ST".into(),
                    value_range: Some((0.0, 1.0)),
                },
            )
            .map_err(pe)?,
        ));
    }
    let rows: Vec<Vec<String>> = (0..input.len())
        .map(|i| {
            vec![
                output[i].clone(),
                input[i].clone(),
                fmt(s1[i]),
                format!("[{}, {}]", fmt(s1lo[i]), fmt(s1hi[i])),
                fmt(st[i]),
                format!("[{}, {}]", fmt(stlo[i]), fmt(sthi[i])),
            ]
        })
        .collect();
    report.table(
        "Sobol table (sobol.parquet)",
        &["output", "input", "S1", "S1 95 %", "ST", "ST 95 %"],
        &rows,
    );
    let outside = f64s(&sobol, "rows_outside_table").first().copied().unwrap_or(0.0);
    let clamped = f64s(&sobol, "rows_clamped").first().copied().unwrap_or(0.0);
    if outside > 0.0 || clamped > 0.0 {
        report.paragraph(format!(
            "{outside} of {} Saltelli rows had their operating point outside the foam's dynamic table (constants continued by the continuation law) and {clamped} were clamped to its edge: the indices rest on the continuation there, not on measured rows.",
            spec.rows()
        ));
    }
    Ok(())
}

fn identify(
    spec: &IdentifySpec,
    dir: &Path,
    fig: &Path,
    report: &mut Report,
    figures: &mut Figures,
) -> Result<(), OutputError> {
    let pe = |e: plot::PlotError| err(fig, e);
    let curves = read(&dir.join("curves.parquet"))?;
    if matches!(spec, IdentifySpec::Body { .. }) {
        let f = f64s(&curves, "frequency_hz");
        let s = |name: &str, col: &str| Series {
            name: name.into(),
            x: f.clone(),
            y: f64s(&curves, col),
        };
        let top = LineChart {
            title: "Body apparent mass: measured vs fitted".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "|H| (kg)".into(),
            series: vec![
                s("measured", "measured_magnitude_kg"),
                s("fitted", "fitted_magnitude_kg"),
            ],
            ..Default::default()
        };
        let bottom = LineChart {
            x_label: "frequency (Hz)".into(),
            y_label: "phase of H (deg)".into(),
            series: vec![s("measured", "measured_phase_deg"), s("fitted", "fitted_phase_deg")],
            ..Default::default()
        };
        figures.push((
            "Measured vs fitted apparent mass".into(),
            plot::stacked_line_chart(&fig.join("body_fit"), &top, &bottom).map_err(pe)?,
        ));
        if let Ok(p) = read(&dir.join("parameters.parquet")) {
            let (n, v, se) = (strs(&p, "parameter"), f64s(&p, "value"), f64s(&p, "standard_error"));
            let rows: Vec<Vec<String>> = (0..n.len())
                .map(|i| vec![n[i].clone(), fmt(v[i]), fmt(se[i])])
                .collect();
            report.table(
                "Fitted parameters (parameters.parquet)",
                &["parameter", "value", "standard error"],
                &rows,
            );
        }
    } else {
        let (e0, ea, f) = (
            f64s(&curves, "pre_strain"),
            f64s(&curves, "strain_amplitude"),
            f64s(&curves, "frequency_hz"),
        );
        let mut levels: Vec<f64> = e0.clone();
        levels.sort_by(f64::total_cmp);
        levels.dedup();
        for (col_m, col_f, what) in [
            ("storage_measured_pa", "storage_fitted_pa", "storage"),
            ("loss_measured_pa", "loss_fitted_pa", "loss"),
        ] {
            let (m, fit) = (f64s(&curves, col_m), f64s(&curves, col_f));
            for &lvl in &levels {
                let mut amps: Vec<f64> = (0..e0.len()).filter(|&i| e0[i] == lvl).map(|i| ea[i]).collect();
                amps.sort_by(f64::total_cmp);
                amps.dedup();
                let mut chart = LineChart {
                    title: format!("Foam {what} modulus at pre-strain {lvl}: measured vs fitted"),
                    x_label: "frequency (Hz)".into(),
                    y_label: format!("{} (kPa)", if what == "storage" { "G'" } else { "G''" }),
                    log_x: true,
                    ..Default::default()
                };
                for &a in &amps {
                    let idx: Vec<usize> = (0..e0.len()).filter(|&i| e0[i] == lvl && ea[i] == a).collect();
                    chart.series.push(Series {
                        name: format!("amplitude {a}, measured"),
                        x: idx.iter().map(|&i| f[i]).collect(),
                        y: idx.iter().map(|&i| m[i] / 1e3).collect(),
                    });
                    chart.series.push(Series {
                        name: format!("amplitude {a}, fitted"),
                        x: idx.iter().map(|&i| f[i]).collect(),
                        y: idx.iter().map(|&i| fit[i] / 1e3).collect(),
                    });
                }
                figures.push((
                    format!("{what} modulus, pre-strain {lvl}"),
                    plot::line_chart(&fig.join(format!("foam_{what}_{lvl}")), &chart).map_err(pe)?,
                ));
            }
        }
    }
    if let Ok(text) = std::fs::read_to_string(dir.join("report.txt")) {
        report.table(
            "Fit report (report.txt)",
            &["report"],
            &text.lines().map(|l| vec![l.to_owned()]).collect::<Vec<_>>(),
        );
    }
    Ok(())
}

/// Thin a time history to at most about `max_points` for drawing, keeping each bucket's minimum
/// and maximum in time order (so shocks and peaks survive).
fn envelope(t: &[f64], y: &[f64], max_points: usize) -> (Vec<f64>, Vec<f64>) {
    let bucket = (t.len() / (max_points / 2).max(1)).max(1);
    if bucket <= 2 {
        return (t.to_vec(), y.to_vec());
    }
    let (mut tx, mut ty) = (Vec::new(), Vec::new());
    for start in (0..t.len()).step_by(bucket) {
        let end = (start + bucket).min(t.len());
        let (mut lo, mut hi) = (start, start);
        for i in start..end {
            if y[i] < y[lo] {
                lo = i;
            }
            if y[i] > y[hi] {
                hi = i;
            }
        }
        for i in if lo <= hi { [lo, hi] } else { [hi, lo] } {
            tx.push(t[i]);
            ty.push(y[i]);
        }
    }
    (tx, ty)
}

fn simulate(
    study: &Study,
    dir: &Path,
    fig: &Path,
    report: &mut Report,
    figures: &mut Figures,
) -> Result<(), OutputError> {
    let signals = read(&dir.join("signals.parquet"))?;
    let summary = read(&dir.join("summary.parquet"))?;
    let plot_err = |e: plot::PlotError| err(fig, e);
    let cases = strs(&summary, "case");
    let case_col = strs(&signals, "case");
    let t = f64s(&signals, "time_s");
    let columns = [
        "floor_acceleration_m_s2",
        "seat_acceleration_m_s2",
        "floor_weighted_m_s2",
        "seat_weighted_m_s2",
        "seat_running_rms_ms2",
        "cushion_strain",
    ];
    let data: Vec<Vec<f64>> = columns.iter().map(|c| f64s(&signals, c)).collect();
    let rows_of = |name: &str| -> Vec<usize> { (0..case_col.len()).filter(|&i| case_col[i] == name).collect() };
    let pick = |idx: &[usize], v: &[f64]| -> (Vec<f64>, Vec<f64>) {
        (idx.iter().map(|&i| t[i]).collect(), idx.iter().map(|&i| v[i]).collect())
    };
    let chart = |title: String, y_label: &str| LineChart {
        title,
        x_label: "time (s)".into(),
        y_label: y_label.into(),
        ..Default::default()
    };
    // The worst second: around the largest weighted seat acceleration of any case.
    let seat_w = &data[3];
    let worst = (0..seat_w.len())
        .filter(|&i| seat_w[i].is_finite())
        .max_by(|&a, &b| seat_w[a].abs().total_cmp(&seat_w[b].abs()));
    let centre = worst.map_or(0.0, |i| t[i]);
    let (z0, z1) = ((centre - 0.5).max(0.0), (centre - 0.5).max(0.0) + 1.0);
    let mut full = chart(
        format!("Floor and seat acceleration — {}", study.name),
        "acceleration (m/s²)",
    );
    let mut zoom = chart(
        format!("The worst second ({z0:.2}–{z1:.2} s, around the largest weighted seat acceleration)"),
        "acceleration (m/s²)",
    );
    let mut running = chart(
        format!(
            "Running r.m.s. of the weighted seat acceleration (linear, τ = 1 s) — {}",
            study.name
        ),
        "a_w running r.m.s. (m/s²)",
    );
    let mut strain = chart(format!("Cushion strain ε0 + ε — {}", study.name), "strain");
    let cushion = bools(&summary, "cushion");
    // The rigid seat's acceleration is the floor's: one series stands for both.
    let floor_name = if cushion.iter().any(|c| !c) {
        "floor (= rigid seat)"
    } else {
        "floor"
    };
    let first = cases.first().map(|c| rows_of(c)).unwrap_or_default();
    let (x, y) = pick(&first, &data[0]);
    let (ex, ey) = envelope(&x, &y, 4000);
    full.series.push(Series {
        name: floor_name.into(),
        x: ex,
        y: ey,
    });
    let in_zoom = |idx: &[usize]| -> Vec<usize> { idx.iter().copied().filter(|&i| t[i] >= z0 && t[i] <= z1).collect() };
    let (x, y) = pick(&in_zoom(&first), &data[0]);
    zoom.series.push(Series {
        name: floor_name.into(),
        x,
        y,
    });
    for (k, c) in cases.iter().enumerate() {
        let idx = rows_of(c);
        if cushion.get(k).copied().unwrap_or(false) {
            let (x, y) = pick(&idx, &data[1]);
            let (ex, ey) = envelope(&x, &y, 4000);
            full.series.push(Series {
                name: c.clone(),
                x: ex,
                y: ey,
            });
            let (x, y) = pick(&in_zoom(&idx), &data[1]);
            zoom.series.push(Series { name: c.clone(), x, y });
        }
        let (x, y) = pick(&idx, &data[4]);
        let (ex, ey) = envelope(&x, &y, 4000);
        running.series.push(Series {
            name: c.clone(),
            x: ex,
            y: ey,
        });
        if cushion.get(k).copied().unwrap_or(false) {
            let (x, y) = pick(&idx, &data[5]);
            let (ex, ey) = envelope(&x, &y, 4000);
            strain.series.push(Series {
                name: c.clone(),
                x: ex,
                y: ey,
            });
        }
    }
    report.explore(
        "Running r.m.s., case by case (switch cases on and off)",
        &curves_view(&running, "a_w running r.m.s. (m/s²)"),
    );
    if !strain.series.is_empty() {
        report.explore(
            "Cushion strain, case by case",
            &curves_view(&strain, "cushion strain (-)"),
        );
    }
    figures.push((
        "Floor and seat acceleration".into(),
        plot::line_chart(&fig.join("time_history"), &full).map_err(plot_err)?,
    ));
    figures.push((
        "The worst second".into(),
        plot::line_chart(&fig.join("worst_second"), &zoom).map_err(plot_err)?,
    ));
    figures.push((
        "Running r.m.s. (MTVV is its maximum)".into(),
        plot::line_chart(&fig.join("running_rms"), &running).map_err(plot_err)?,
    ));
    if !strain.series.is_empty() {
        figures.push((
            "Cushion strain (bottoming at the static curve's last point)".into(),
            plot::line_chart(&fig.join("cushion_strain"), &strain).map_err(plot_err)?,
        ));
    }
    let get = |name: &str| f64s(&summary, name);
    let cols = [
        ("seat a_w (m/s²)", get("seat_weighted_rms_ms2")),
        ("SEAT", get("seat_value")),
        (
            "frequency-domain SEAT (the spectrum alone)",
            get("frequency_domain_seat_value"),
        ),
        ("seat VDV (m/s^1.75)", get("seat_vdv_m_s1_75")),
        ("VDV-SEAT", get("vdv_seat_value")),
        ("seat MTVV (m/s²)", get("seat_mtvv_ms2")),
        ("crest factor", get("seat_crest_factor")),
        ("MTVV/a_w", get("mtvv_ratio")),
        ("VDV/(a_w T^¼)", get("vdv_ratio")),
        ("max strain", get("max_cushion_strain")),
        ("lift-off, or tension of the linear law (s)", get("lift_off_s")),
        ("bottoming (s)", get("bottoming_s")),
    ];
    let models = strs(&summary, "foam_model");
    let flags = bools(&summary, "additional_methods_required");
    let mut headers = vec!["case", "cushion law"];
    headers.extend(cols.iter().map(|(h, _)| *h));
    headers.push("§6.3.3 additional methods");
    let rows: Vec<Vec<String>> = cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut row = vec![
                c.clone(),
                if models[i].is_empty() {
                    "rigid".into()
                } else {
                    models[i].clone()
                },
            ];
            row.extend(cols.iter().map(|(_, v)| fmt(v[i])));
            row.push(
                if flags.get(i).copied().unwrap_or(false) {
                    "required"
                } else {
                    "–"
                }
                .into(),
            );
            row
        })
        .collect();
    report.table("ISO 2631-1 metrics from the time histories", &headers, &rows);
    foam_table_note(report, &summary, &strs(&summary, "case"));
    let notes = strs(&summary, "signal_notes");
    if let Some(n) = notes.first() {
        report.paragraph(format!("Signal: {}. {}", strs(&summary, "signal")[0], n));
    }
    Ok(())
}

/// The seat test: the verdict table, each person's runs, and the damping test's sweep with its
/// resonance.
fn seat_test(dir: &Path, fig: &Path, report: &mut Report, figures: &mut Figures) -> Result<(), OutputError> {
    let summary = read(&dir.join("seat_test.parquet"))?;
    let persons = strs(&summary, "person");
    let checks = strs(&summary, "check");
    let values = f64s(&summary, "value");
    let limits = f64s(&summary, "limit");
    let verdicts = strs(&summary, "verdict");
    let reasons = strs(&summary, "verdict_reason");
    let masses = f64s(&summary, "mass_kg");
    let resonance = f64s(&summary, "resonance_frequency_hz");
    let deviation = f64s(&summary, "max_run_deviation");
    let rows: Vec<Vec<String>> = (0..persons.len())
        .map(|i| {
            let what = if checks[i] == super::seat_test::CHECK_DAMPING {
                format!("transmissibility at resonance {} Hz", fmt(resonance[i]))
            } else {
                format!("SEAT (runs within {:.1} % of their mean)", deviation[i] * 100.0)
            };
            vec![
                persons[i].clone(),
                fmt(masses[i]),
                what,
                fmt(values[i]),
                if limits[i].is_nan() {
                    "none stated".into()
                } else {
                    fmt(limits[i])
                },
                if reasons[i].is_empty() {
                    verdicts[i].clone()
                } else {
                    format!("{}: {}", verdicts[i], reasons[i])
                },
            ]
        })
        .collect();
    report.table(
        "ISO 10326-1 checks and verdicts (limits as the study states them)",
        &["person", "mass (kg)", "check", "value", "limit", "verdict"],
        &rows,
    );
    let runs = read(&dir.join("seat_test_runs.parquet"))?;
    let run_persons = strs(&runs, "person");
    let run_no = f64s(&runs, "run");
    let a_ws = f64s(&runs, "seat_weighted_rms_ms2");
    let a_wp = f64s(&runs, "floor_weighted_rms_ms2");
    let seat = f64s(&runs, "seat_value");
    let rows: Vec<Vec<String>> = (0..run_persons.len())
        .map(|i| {
            vec![
                run_persons[i].clone(),
                format!("{}", run_no[i] as u64 + 1),
                fmt(a_ws[i]),
                fmt(a_wp[i]),
                fmt(seat[i]),
            ]
        })
        .collect();
    report.table(
        "Runs (ISO 10326-1 §10.2: each a differently seeded input)",
        &["person", "run", "a_wS (m/s²)", "a_wP (m/s²)", "SEAT of the run"],
        &rows,
    );
    let sweep_path = dir.join("damping_sweep.parquet");
    if !sweep_path.exists() {
        report.paragraph("No damping test: the seat has no [suspension].");
        return Ok(());
    }
    let sweep = read(&sweep_path)?;
    let mut chart = LineChart {
        title: "Damping test: inert mass on the seat, sinusoidal input (ISO 10326-1 §10.3)".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "transmissibility a_S / a_P (-)".into(),
        series: vec![Series {
            name: String::new(),
            x: f64s(&sweep, "frequency_hz"),
            y: f64s(&sweep, "transmissibility"),
        }],
        ..Default::default()
    };
    if let Some(i) = checks.iter().position(|c| c == super::seat_test::CHECK_DAMPING)
        && verdicts[i] != "invalid"
    {
        chart.markers.push(Marker {
            x: resonance[i],
            y: values[i],
            label: format!("f_r {:.3} Hz, T {:.3}", resonance[i], values[i]),
        });
    }
    figures.push((
        "Damping test".into(),
        plot::line_chart(&fig.join("damping_test"), &chart).map_err(|e| err(fig, e))?,
    ));
    Ok(())
}

/// The time-domain objectives a population study's report shows beside the frequency domain's
/// (when designs.parquet has them: the study has a `[signal]`).
const TIME_REPORTED: [Objective; 6] = [
    Objective::SeatVdv,
    Objective::SeatMtvv,
    Objective::SeatCrestFactor,
    Objective::MaxCushionStrain,
    Objective::LiftOff,
    Objective::Bottoming,
];

fn bools(df: &DataFrame, name: &str) -> Vec<bool> {
    df.column(name)
        .ok()
        .and_then(|c| c.bool().ok().map(|a| a.iter().map(|v| v.unwrap_or(false)).collect()))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The histograms read at most HISTOGRAM_SAMPLES_PER_DESIGN samples per design, every k-th
    /// in file order, slice by slice (the slices do not disturb the count).
    #[test]
    fn histogram_samples_are_thinned_per_design_across_slices() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("samples.parquet");
        let n_per_design = 3 * SAMPLE_SLICE_ROWS as u64 / 2; // more than a slice, in two designs
        let ids: Vec<u64> = (0..2 * n_per_design).map(|i| i % 2).collect();
        let values: Vec<f64> = (0..2 * n_per_design).map(|i| i as f64).collect();
        let mut df = DataFrame::new(
            ids.len(),
            vec![
                Column::new("design_id".into(), ids),
                Column::new("seat_value".into(), values),
            ],
        )
        .unwrap();
        crate::output::parquet::write_parquet_atomic(&path, &mut df, &[]).unwrap();
        let got = thinned_samples(
            &path,
            &["seat_value"],
            &[1],
            &[n_per_design, n_per_design],
            HISTOGRAM_SAMPLES_PER_DESIGN,
        )
        .unwrap();
        let kept = &got[0][0];
        let stride = n_per_design.div_ceil(HISTOGRAM_SAMPLES_PER_DESIGN);
        assert!(kept.len() as u64 <= HISTOGRAM_SAMPLES_PER_DESIGN, "{}", kept.len());
        assert_eq!(kept.len() as u64, n_per_design.div_ceil(stride));
        // Design 1's samples are the odd rows; every stride-th of them is kept.
        for (j, v) in kept.iter().enumerate() {
            assert_eq!(*v, (2 * (j as u64 * stride) + 1) as f64);
        }
    }
}
