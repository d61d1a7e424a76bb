//! The strain amplitude a cushion actually reaches, and design variables that reach every
//! objective, through the command line on the shipped study files: the simulate studies take their
//! foam constants at the r.m.s. strain of their own simulated response (`strain_amplitude =
//! "auto"` on the signal's lines), a fixed amplitude far from it is flagged in summary.parquet and
//! on the terminal, population samples under a `[signal]` take the amplitude of that signal, the
//! excitation level scales the time-domain objectives, and a design variable that cannot reach the
//! time domain is refused at `check`.

mod common;

use common::*;
use polars::prelude::*;
use std::path::Path;

const QUIET: &[&str] = &["--quiet", "--no-plots"];

fn row_of(df: &DataFrame, case: &str) -> usize {
    let names = df.column("case").unwrap().str().unwrap();
    (0..df.height())
        .find(|&i| names.get(i) == Some(case))
        .unwrap_or_else(|| panic!("no case {case:?}"))
}

fn f64_at(df: &DataFrame, column: &str, row: usize) -> Option<f64> {
    df.column(column).unwrap().f64().unwrap().get(row)
}

fn bool_at(df: &DataFrame, column: &str, row: usize) -> Option<bool> {
    df.column(column).unwrap().bool().unwrap().get(row)
}

fn run_ok(study: &Path, out: &Path, extra: &[&str]) -> String {
    let o = run(study, out, extra);
    assert_exit(&o, 0, &format!("run {}", study.display()));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// studies/simulate_em6.toml and studies/pothole.toml: every cushion case takes its constants at
/// the r.m.s. strain of its own simulated response ("auto" on the signal's lines): the linear
/// cases to 0.5 %, the nonlinear ones well inside the 2× of the flag; nothing is flagged, and the
/// rigid seat has no strain.
#[test]
fn shipped_simulate_studies_take_their_constants_at_the_amplitude_they_reach() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["simulate_em6", "pothole"] {
        let out = dir.path().join(name);
        let text = run_ok(&root().join(format!("studies/{name}.toml")), &out, QUIET);
        assert!(
            !text.contains("strain_amplitude ="),
            "{name}: no amplitude warning expected: {text}"
        );
        let s = frame(&out.join("summary.parquet"));
        let rigid = row_of(&s, "rigid seat");
        assert_eq!(f64_at(&s, "simulated_rms_strain", rigid), None);
        assert_eq!(bool_at(&s, "amplitude_mismatch", rigid), None);
        for (case, tolerance) in [("foam cushion, linear", 5e-3), ("foam cushion, nonlinear", 0.5)] {
            let r = row_of(&s, case);
            let used = f64_at(&s, "strain_amplitude", r).unwrap();
            let reached = f64_at(&s, "simulated_rms_strain", r).unwrap();
            assert!(
                (used / reached - 1.0).abs() < tolerance,
                "{name} {case}: amplitude {used} vs simulated r.m.s. strain {reached}"
            );
            assert_eq!(bool_at(&s, "amplitude_mismatch", r), Some(false), "{name} {case}");
        }
    }
}

/// The EM6 study with its former fixed amplitude 0.10 (about 9× the 0.0115 the cushion reaches):
/// both cushion rows have `amplitude_mismatch`, the terminal says so per case, and `check` states
/// the amplitude as fixed.
#[test]
fn a_fixed_amplitude_far_from_the_simulated_strain_is_flagged() {
    let dir = tempfile::tempdir().unwrap();
    let text = study_text(
        "simulate_em6.toml",
        &[
            ("strain_amplitude = \"auto\"", "strain_amplitude = 0.10 #"),
            ("duration_s = 60.0", "duration_s = 20.0"),
        ],
    );
    let study = write_study(dir.path(), "fixed.toml", &text);
    let out = dir.path().join("out");
    let terminal = run_ok(&study, &out, QUIET);
    let s = frame(&out.join("summary.parquet"));
    for case in ["foam cushion, linear", "foam cushion, nonlinear"] {
        let r = row_of(&s, case);
        assert_eq!(bool_at(&s, "amplitude_mismatch", r), Some(true), "{case}");
        let reached = f64_at(&s, "simulated_rms_strain", r).unwrap();
        assert!(reached > 0.005 && reached < 0.05, "{case}: {reached}");
        let line = format!("warning: case \"{case}\": strain_amplitude = 0.1 is ");
        assert!(terminal.contains(&line), "wanted {line:?} in: {terminal}");
    }
    assert!(terminal.contains("strain_amplitude = \"auto\""), "{terminal}");
    assert_eq!(bool_at(&s, "amplitude_mismatch", row_of(&s, "rigid seat")), None);
    // Every former column is still there beside the new ones.
    for c in [
        "strain_amplitude",
        "operating_point_clamped",
        "signal_notes",
        "frequency_domain_seat_value",
    ] {
        assert!(s.column(c).is_ok(), "summary.parquet lacks {c}");
    }
    let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
    assert_exit(&o, 0, "check");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("strain amplitude 0.1 (fixed)"), "{text}");
    let o = bin()
        .args(["check", root().join("studies/simulate_em6.toml").to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("(auto: r.m.s. strain of the linear response to the signal)"),
        "{text}"
    );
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

fn column(df: &DataFrame, name: &str) -> Vec<f64> {
    let c = df.column(name).unwrap().f64().unwrap();
    (0..c.len()).filter_map(|i| c.get(i)).collect()
}

/// studies/population.toml ("auto" under EM6) with a pothole [signal] added: every sample's
/// amplitude is now that of its response to the shocks on the road, not to the EM6 [excitation]
/// (several times larger), while the EM6 SEAT stays in the table.
#[test]
fn population_samples_under_a_signal_take_the_amplitude_of_the_signal() {
    let dir = tempfile::tempdir().unwrap();
    let plain = study_text("population.toml", &[("size = 2000", "size = 24")]);
    let with_signal = plain.clone() + POTHOLE_SIGNAL;
    let (a, b) = (dir.path().join("em6"), dir.path().join("signal"));
    run_ok(&write_study(dir.path(), "em6.toml", &plain), &a, QUIET);
    run_ok(&write_study(dir.path(), "signal.toml", &with_signal), &b, QUIET);
    let (em6, signal) = (frame(&a.join("samples.parquet")), frame(&b.join("samples.parquet")));
    let (x, y) = (column(&em6, "strain_amplitude"), column(&signal, "strain_amplitude"));
    assert_eq!(x.len(), y.len());
    for (e, s) in x.iter().zip(&y) {
        assert!(s / e > 1.5, "amplitude under the signal {s} vs under EM6 {e}");
    }
    assert!(column(&signal, "seat_value").iter().all(|v| v.is_finite()));
}

/// studies/excitation.toml (EM6 at 0.5, 1.0 and 2.0 m/s²) with an EM6 [signal], the linear cushion
/// and a fixed amplitude (no softening): the seat VDV, MTVV and a_wS means scale with the level
/// exactly (the issue's 4.08 vs 3.82 m/s^1.75 at 0.5 and 2.0 was the signal left unscaled); as
/// shipped ("auto", softening), the VDV still grows about as the level.
#[test]
fn the_excitation_design_variable_scales_the_time_domain_objectives() {
    let dir = tempfile::tempdir().unwrap();
    let signal = r#"
[signal]
source = "spectrum"
spectrum = "EM6"
duration_s = 8.0
sample_rate_hz = 200.0

[simulation]
foam_model = "linear"
preroll_s = 4.0
max_step_s = 0.005
"#;
    let linear = study_text(
        "excitation.toml",
        &[
            ("size = 1000", "size = 16"),
            ("strain_amplitude = \"auto\"", "strain_amplitude = 0.02"),
            ("[population.softening]", "[population.unused]"),
        ],
    )
    .replace("[population.unused]\nreference_rms_ms2 = 1.0\nexponent = -0.195\n", "")
        + signal;
    let out = dir.path().join("linear");
    run_ok(&write_study(dir.path(), "linear.toml", &linear), &out, QUIET);
    let d = frame(&out.join("designs.parquet"));
    let levels = column(&d, "excitation_rms_ms2");
    assert_eq!(levels, vec![0.5, 1.0, 2.0]);
    for q in [
        "seat_vdv_m_s1_75_mean",
        "seat_mtvv_ms2_mean",
        "seat_weighted_rms_ms2_mean",
    ] {
        let v = column(&d, q);
        assert!((v[2] / v[0] - 4.0).abs() < 1e-9, "{q}: {v:?}");
        assert!((v[1] / v[0] - 2.0).abs() < 1e-9, "{q}: {v:?}");
    }
    let shipped = study_text("excitation.toml", &[("size = 1000", "size = 16")]) + signal;
    let out = dir.path().join("shipped");
    run_ok(&write_study(dir.path(), "shipped.toml", &shipped), &out, QUIET);
    let v = column(&frame(&out.join("designs.parquet")), "seat_vdv_m_s1_75_mean");
    assert!(v[2] / v[0] > 3.0 && v[2] / v[0] < 5.0, "VDV means {v:?}");
}

/// A plate mass that varies under a [signal] reaches no time-domain objective: `check` refuses
/// the study, naming the variable and why (studies/pareto.toml searches it).
#[test]
fn check_refuses_a_design_variable_that_cannot_reach_the_time_domain() {
    let dir = tempfile::tempdir().unwrap();
    let text = shipped_study("pareto.toml") + POTHOLE_SIGNAL;
    let study = write_study(dir.path(), "pareto_signal.toml", &text);
    let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
    assert_exit(&o, 1, "check");
    let err = String::from_utf8_lossy(&o.stderr);
    for w in [
        "pareto_signal.toml",
        "design.plate_mass_kg",
        "reaches no time-domain objective",
        "moves with the floor",
    ] {
        assert!(err.contains(w), "wanted {w:?} in: {err}");
    }
    // The shipped studies with a signal keep the plate mass fixed and pass.
    for name in ["pareto_pothole.toml", "pothole.toml", "simulate_em6.toml"] {
        let o = bin()
            .args(["check", root().join("studies").join(name).to_str().unwrap()])
            .output()
            .unwrap();
        assert_exit(&o, 0, name);
    }
}
