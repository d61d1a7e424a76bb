//! `kind = "simulate"` through the command line users run: the shipped studies (EM6 multisine and
//! potholes), a CSV record, the contract columns of signals.parquet and summary.parquet, the
//! time-domain SEAT against the frequency-domain SEAT of studies/paper.toml, and bad input, each a
//! clear error naming the file, key and rule (never a panic).

mod common;

use common::*;
use polars::prelude::*;
use std::path::Path;

const QUIET: &[&str] = &["--quiet", "--no-plots"];

fn f64_at(df: &DataFrame, column: &str, row: usize) -> f64 {
    df.column(column).unwrap().f64().unwrap().get(row).unwrap()
}

fn row_of(df: &DataFrame, case: &str) -> usize {
    let names = df.column("case").unwrap().str().unwrap();
    (0..df.height())
        .find(|&i| names.get(i) == Some(case))
        .unwrap_or_else(|| panic!("no case {case:?}"))
}

fn run_ok(study: &Path, out: &Path) {
    let o = run(study, out, QUIET);
    assert_exit(&o, 0, &format!("run {}", study.display()));
}

/// The linear cushion's SEAT from the time histories of studies/simulate_em6.toml agrees with the
/// frequency-domain SEAT (Eq. 13, Gauss–Legendre over 0.5–80 Hz) of studies/paper.toml's case at
/// the same amplitude (the one simulate_em6 reaches, "auto") to 1 % (the issue's tolerance); the
/// rigid seat's is 1.
#[test]
fn em6_time_domain_seat_agrees_with_the_frequency_domain_seat_of_paper_toml() {
    let dir = tempfile::tempdir().unwrap();
    let (sim, paper) = (dir.path().join("sim"), dir.path().join("paper"));
    run_ok(&root().join("studies/simulate_em6.toml"), &sim);
    let s = frame(&sim.join("summary.parquet"));
    let amplitude = f64_at(&s, "strain_amplitude", row_of(&s, "foam cushion, linear"));
    let text = study_text(
        "paper.toml",
        &[(
            "name = \"foam cushion, amplitude 0.10\"\nstrain_amplitude = 0.10",
            &format!("name = \"foam cushion, amplitude 0.10\"\nstrain_amplitude = {amplitude:?}"),
        )],
    );
    run_ok(&write_study(dir.path(), "paper.toml", &text), &paper);
    let p = frame(&paper.join("summary.parquet"));
    let frequency = f64_at(&p, "seat_value", row_of(&p, "foam cushion, amplitude 0.10"));
    let linear = f64_at(&s, "seat_value", row_of(&s, "foam cushion, linear"));
    assert!(
        (linear / frequency - 1.0).abs() < 0.01,
        "time-domain SEAT {linear} vs frequency-domain {frequency}"
    );
    // The summary's own frequency-domain column is paper.toml's number.
    let own = f64_at(&s, "frequency_domain_seat_value", row_of(&s, "foam cushion, linear"));
    assert!((own / frequency - 1.0).abs() < 1e-9, "{own} vs {frequency}");
    let rigid = row_of(&s, "rigid seat");
    assert!((f64_at(&s, "seat_value", rigid) - 1.0).abs() < 1e-12);
    // The EM6 multisine has the EM6 floor a_w of paper.toml (1.640 m/s²) to 0.5 %.
    let floor = f64_at(&s, "floor_weighted_rms_ms2", rigid);
    let floor_fd = f64_at(&p, "floor_weighted_rms_ms2", row_of(&p, "rigid seat"));
    assert!((floor / floor_fd - 1.0).abs() < 5e-3, "{floor} vs {floor_fd}");
}

/// signals.parquet and summary.parquet carry every column the issue names, with their types:
/// one row per case and sample, cushion_strain null on the rigid seat.
#[test]
fn tables_carry_the_contract_columns() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run_ok(&root().join("studies/simulate_em6.toml"), &out);
    let signals = frame(&out.join("signals.parquet"));
    for c in [
        "time_s",
        "floor_acceleration_m_s2",
        "seat_acceleration_m_s2",
        "floor_weighted_m_s2",
        "seat_weighted_m_s2",
        "seat_running_rms_ms2",
        "cushion_strain",
    ] {
        assert_eq!(signals.column(c).unwrap().dtype(), &DataType::Float64, "{c}");
    }
    assert_eq!(signals.column("in_contact").unwrap().dtype(), &DataType::Boolean);
    assert!(signals.column("case").is_ok());
    assert_eq!(signals.height(), 3 * 60 * 500, "3 cases × 60 s × 500 Hz");
    let cases = signals.column("case").unwrap().str().unwrap();
    let strain = signals.column("cushion_strain").unwrap().f64().unwrap();
    let rigid: Vec<usize> = (0..signals.height())
        .filter(|&i| cases.get(i) == Some("rigid seat"))
        .collect();
    assert_eq!(rigid.len(), 60 * 500);
    assert!(
        rigid.iter().all(|&i| strain.get(i).is_none()),
        "cushion_strain must be null on the rigid seat"
    );
    assert_eq!(strain.null_count(), rigid.len());
    let summary = frame(&out.join("summary.parquet"));
    for c in [
        "case",
        "cushion",
        "duration_s",
        "sample_rate_hz",
        "floor_weighted_rms_ms2",
        "seat_weighted_rms_ms2",
        "seat_value",
        "floor_vdv_m_s1_75",
        "seat_vdv_m_s1_75",
        "vdv_seat_value",
        "floor_mtvv_ms2",
        "seat_mtvv_ms2",
        "floor_crest_factor",
        "seat_crest_factor",
        "mtvv_ratio",
        "vdv_ratio",
        "additional_methods_required",
        "max_cushion_strain",
        "lift_off_s",
        "bottoming_s",
        "pre_strain",
        "strain_amplitude",
        "static_deflection_m",
        "seat_stress_pa",
        "thickness_m",
        "contact_area_m2",
        "density_kg_per_m3",
        "plate_mass_kg",
        "k_pa",
        "alpha",
        "b_s_alpha",
        "c1_pa",
        "c2_pa_s_alpha",
        "preroll_s",
    ] {
        assert!(summary.column(c).is_ok(), "summary.parquet lacks {c}");
    }
    assert_eq!(summary.height(), 3);
    let r = row_of(&summary, "foam cushion, nonlinear");
    assert_eq!(f64_at(&summary, "preroll_s", r), 10.0, "the pre-roll is stated");
    assert_eq!(f64_at(&summary, "duration_s", r), 60.0);
}

/// The pothole study: shocks make the crest factor exceed 9 and the §6.3.3 flag is set; the
/// occupant lifts off the nonlinear cushion; VDV-SEAT and SEAT differ (why VDV is asked for).
#[test]
fn potholes_flag_the_additional_methods_and_lift_the_occupant_off() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run_ok(&root().join("studies/pothole.toml"), &out);
    let s = frame(&out.join("summary.parquet"));
    let flags = s.column("additional_methods_required").unwrap().bool().unwrap();
    assert!((0..flags.len()).all(|i| flags.get(i) == Some(true)));
    let rigid = row_of(&s, "rigid seat");
    assert!(f64_at(&s, "floor_crest_factor", rigid) > 9.0);
    let nl = row_of(&s, "foam cushion, nonlinear");
    assert!(f64_at(&s, "lift_off_s", nl) > 0.0, "no lift-off under 5 g potholes");
    let (seat, vdv_seat) = (f64_at(&s, "seat_value", nl), f64_at(&s, "vdv_seat_value", nl));
    assert!((seat - vdv_seat).abs() > 0.02, "SEAT {seat} and VDV-SEAT {vdv_seat}");
}

/// A shock that drives the strain past the static curve's last point is a flagged result, with
/// every value finite: bottoming_s > 0, exit 0.
#[test]
fn a_shock_past_the_static_curve_is_flagged_as_bottoming() {
    let dir = tempfile::tempdir().unwrap();
    // The "auto" amplitude of 25 g shocks (0.116) is beyond the table's 0.10: clamped and flagged.
    let text = study_text(
        "pothole.toml",
        &[
            ("peak_ms2 = 50.0", "peak_ms2 = 250.0"),
            ("outside_table = \"error\"", "outside_table = \"clamp\""),
        ],
    );
    let study = write_study(dir.path(), "hard.toml", &text);
    let out = dir.path().join("out");
    run_ok(&study, &out);
    let s = frame(&out.join("summary.parquet"));
    let nl = row_of(&s, "foam cushion, nonlinear");
    assert!(f64_at(&s, "bottoming_s", nl) > 0.0);
    assert!(f64_at(&s, "max_cushion_strain", nl) >= 0.8);
    let signals = frame(&out.join("signals.parquet"));
    for c in ["seat_acceleration_m_s2", "seat_weighted_m_s2"] {
        let v = signals.column(c).unwrap().f64().unwrap();
        assert!(
            (0..v.len()).all(|i| v.get(i).is_some_and(f64::is_finite)),
            "{c} has a non-finite value"
        );
    }
}

/// A tiny simulate study around a CSV record (`path` relative to the study file).
fn record_study(dir: &Path, csv: &str, extra: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("floor.csv"), csv).unwrap();
    let base = study_text(
        "simulate_em6.toml",
        &[(
            "[signal]\nsource = \"spectrum\"\nspectrum = \"EM6\"\nduration_s = 60.0\nsample_rate_hz = 500.0",
            &format!("[signal]\nsource = \"csv\"\npath = \"floor.csv\"\n{extra}"),
        )],
    );
    let base = base.replace("preroll_s = 10.0", "preroll_s = \"auto\"");
    write_study(dir, "record.toml", &base)
}

fn sine_csv(rate: f64, seconds: f64) -> String {
    let mut s = String::from("time_s,acceleration_m_s2\n");
    for i in 0..(rate * seconds) as usize {
        let t = i as f64 / rate;
        let a = (std::f64::consts::TAU * 4.0 * t).sin() + 0.5 * (std::f64::consts::TAU * 11.0 * t).sin();
        s.push_str(&format!("{t:.6},{a:.9}\n"));
    }
    s
}

/// A measured record runs from rest (pre-roll 0, stated), with its conditioning in the notes.
#[test]
fn a_csv_record_runs_from_rest_and_says_how_it_was_conditioned() {
    let dir = tempfile::tempdir().unwrap();
    let study = record_study(dir.path(), &sine_csv(400.0, 12.0), "");
    let out = dir.path().join("out");
    run_ok(&study, &out);
    let s = frame(&out.join("summary.parquet"));
    assert_eq!(f64_at(&s, "preroll_s", 0), 0.0);
    assert_eq!(f64_at(&s, "sample_rate_hz", 0), 400.0);
    let notes = s
        .column("signal_notes")
        .unwrap()
        .str()
        .unwrap()
        .get(0)
        .unwrap()
        .to_owned();
    assert!(
        notes.contains("mean") && notes.contains("drift") && notes.contains("zero state"),
        "{notes}"
    );
}

/// Bad records and keys: each a clear error (exit 1) naming the file, the key and the rule, and
/// the line of the record where it breaks; never a panic.
#[test]
fn bad_signals_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let good = sine_csv(400.0, 2.0);
    let cases: Vec<(String, &str, Vec<&str>)> = vec![
        (String::new(), "", vec!["floor.csv", "empty", "signal.path"]),
        (
            "time_s\n0.0\n0.0025\n".into(),
            "",
            vec!["floor.csv", "\"acceleration_m_s2\"", "acceleration_column"],
        ),
        (good.replace("0.100000,", "0.090000,"), "", vec!["line 42", "not after"]),
        (
            good.replace("0.100000,", "0.101000,"),
            "",
            vec!["line 42", "uniformly sampled"],
        ),
        (
            good.replace("0.100000,", "0.100000,NaN,"),
            "",
            vec!["line 42", "finite"],
        ),
        (sine_csv(50.0, 4.0), "", vec!["50", "160 Hz or more"]),
        (
            good.clone(),
            "duration_s = 5.0",
            vec!["signal.duration_s", "no meaning with source = \"csv\""],
        ),
        (good.clone(), "peak_ms2 = 5.0", vec!["signal.peak_ms2", "no meaning"]),
        (good.clone(), "colour = \"red\"", vec!["colour"]),
    ];
    for (csv, extra, wanted) in cases {
        let study = record_study(dir.path(), &csv, extra);
        let o = run(&study, &dir.path().join("out"), QUIET);
        assert_exit(&o, 1, &format!("bad record {wanted:?}"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains("record.toml"), "the error must name the study file: {err}");
        for w in wanted {
            assert!(err.contains(w), "wanted {w:?} in: {err}");
        }
    }
    // A pre-roll asked of a record, and a cushion law on the rigid seat.
    let study = record_study(dir.path(), &good, "");
    let text = std::fs::read_to_string(&study).unwrap();
    for (from, to, wanted) in [
        ("preroll_s = \"auto\"", "preroll_s = 5.0", "simulation.preroll_s"),
        (
            "name = \"rigid seat\"\ncushion = false",
            "name = \"rigid seat\"\ncushion = false\nfoam_model = \"linear\"",
            "case[0].foam_model",
        ),
        (
            "foam_model = \"nonlinear\"",
            "foam_model = \"elastic\"",
            "simulation.foam_model",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        std::fs::write(&study, text.replace(from, to)).unwrap();
        let o = run(&study, &dir.path().join("out"), QUIET);
        assert_exit(&o, 1, wanted);
        assert!(String::from_utf8_lossy(&o.stderr).contains(wanted), "{}", shown(&o));
    }
}

/// One and two threads write the same bytes (cases run in parallel).
#[test]
fn one_and_two_threads_write_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let study = root().join("studies/pothole.toml");
    let (a, b) = (dir.path().join("one"), dir.path().join("two"));
    assert_exit(
        &run_env(&study, &a, QUIET, &[("RAYON_NUM_THREADS", "1")]),
        0,
        "1 thread",
    );
    assert_exit(
        &run_env(&study, &b, QUIET, &[("RAYON_NUM_THREADS", "2")]),
        0,
        "2 threads",
    );
    assert_same_bytes(&a, &b, &["signals.parquet", "summary.parquet"], "1 vs 2 threads");
}

/// `seatopt check` names the kind, the signal and each case's operating point.
#[test]
fn check_describes_the_signal_and_the_cases() {
    let o = bin()
        .args(["check", root().join("studies/pothole.toml").to_str().unwrap()])
        .output()
        .unwrap();
    assert_exit(&o, 0, "check");
    let text = String::from_utf8_lossy(&o.stdout);
    for w in [
        "(simulate)",
        "half-sine",
        "periodic",
        "pre-roll 10 s",
        "nonlinear cushion, pre-strain",
    ] {
        assert!(text.contains(w), "wanted {w:?} in: {text}");
    }
}

/// A shock train every population sample is simulated under (appended to a shrunk study).
const POTHOLE_SIGNAL: &str = r#"
[signal]
source = "half-sine"
peak_ms2 = 50.0
pulse_s = 0.040
period_s = 2.0
duration_s = 6.0
sample_rate_hz = 400.0
base = { spectrum = "road", road_class = "C", speed_m_per_s = 20.0, band_max_hz = 20.0, rms_ms2 = 0.8 }

[simulation]
preroll_s = 2.0
max_step_s = 0.0025
"#;

/// A monte-carlo study with a `[signal]`: every sample has its time-domain objectives (finite for
/// the feasible ones), designs.parquet their statistics, and 1 and 2 threads write the same bytes;
/// without a `[signal]` the columns are not written at all.
#[test]
fn monte_carlo_samples_are_simulated_in_time_under_a_signal() {
    let dir = tempfile::tempdir().unwrap();
    let text = study_text("population.toml", &[("size = 2000", "size = 40")]) + POTHOLE_SIGNAL;
    let study = write_study(dir.path(), "population_pothole.toml", &text);
    let (a, b) = (dir.path().join("one"), dir.path().join("two"));
    assert_exit(
        &run_env(&study, &a, QUIET, &[("RAYON_NUM_THREADS", "1")]),
        0,
        "1 thread",
    );
    assert_exit(
        &run_env(&study, &b, QUIET, &[("RAYON_NUM_THREADS", "2")]),
        0,
        "2 threads",
    );
    assert_same_bytes(&a, &b, &["samples.parquet", "designs.parquet"], "1 vs 2 threads");
    let samples = frame(&a.join("samples.parquet"));
    let status = samples.column("status").unwrap().str().unwrap();
    for c in [
        "seat_vdv_m_s1_75",
        "seat_mtvv_ms2",
        "seat_crest_factor",
        "max_cushion_strain",
        "lift_off_s",
    ] {
        let v = samples.column(c).unwrap().f64().unwrap();
        let ok: Vec<f64> = (0..v.len())
            .filter(|&i| status.get(i) == Some("ok"))
            .map(|i| v.get(i).unwrap())
            .collect();
        assert!(!ok.is_empty() && ok.iter().all(|x| x.is_finite()), "{c}: {ok:?}");
    }
    let vdv = samples.column("seat_vdv_m_s1_75").unwrap().f64().unwrap();
    assert!(
        (0..vdv.len()).filter_map(|i| vdv.get(i)).all(|x| x > 0.1),
        "implausible VDV"
    );
    let designs = frame(&a.join("designs.parquet"));
    for c in ["seat_vdv_m_s1_75_p95", "lift_off_s_mean", "max_cushion_strain_max"] {
        assert!(designs.column(c).is_ok(), "designs.parquet lacks {c}");
    }
    // The same study without the signal has no time-domain columns.
    let plain = write_study(
        dir.path(),
        "population.toml",
        &study_text("population.toml", &[("size = 2000", "size = 40")]),
    );
    let c = dir.path().join("plain");
    assert_exit(&run(&plain, &c, QUIET), 0, "without a signal");
    assert!(frame(&c.join("samples.parquet")).column("seat_vdv_m_s1_75").is_err());
    assert!(
        frame(&c.join("designs.parquet"))
            .column("seat_vdv_m_s1_75_p95")
            .is_err()
    );
}

/// A pareto search on a time-domain objective (p95 seat VDV, the shipped pareto_pothole study
/// shrunk) finds a front whose objective is finite; a time-domain objective without a `[signal]`
/// is refused at load.
#[test]
fn pareto_minimises_a_time_domain_objective() {
    let dir = tempfile::tempdir().unwrap();
    let text = study_text(
        "pareto_pothole.toml",
        &[
            ("size = 48", "size = 12"),
            ("population = 20\ngenerations = 10", "population = 8\ngenerations = 2"),
            ("duration_s = 20.0", "duration_s = 10.0"),
        ],
    );
    let study = write_study(dir.path(), "pp.toml", &text);
    let out = dir.path().join("out");
    assert_exit(&run(&study, &out, QUIET), 0, "pareto on VDV");
    let front = frame(&out.join("front.parquet"));
    let v = front.column("seat_vdv_m_s1_75_p95").unwrap().f64().unwrap();
    assert!(!v.is_empty() && (0..v.len()).all(|i| v.get(i).is_some_and(|x| x.is_finite() && x > 0.0)));
    let start = text.find("\n[signal]").unwrap();
    let end = text[start..].find("\n# ").map_or(text.len(), |e| start + e);
    let no_signal = text[..start].to_owned() + &text[end..];
    let no_signal = no_signal
        .replace("[simulation]\nfoam_model = \"nonlinear\"", "")
        .replace("preroll_s = 5.0\n", "");
    let study = write_study(dir.path(), "no_signal.toml", &no_signal);
    let o = run(&study, &dir.path().join("refused"), QUIET);
    assert_exit(&o, 1, "a VDV objective without a signal");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("objective[0].quantity"),
        "{}",
        shown(&o)
    );
}
