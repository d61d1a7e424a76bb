//! `[suspension]` through the command line on the shipped studies: the time histories of
//! studies/suspension_pothole.toml against its own summary (impacts counted from the end-stop
//! force, the largest travel, the stops reached only past the stroke), the frequency-domain curves
//! as the product T = T_s·T_c, a stiff suspension as the plate on the floor, the suspension's design
//! variables and objectives in monte-carlo and pareto, and bad input named by file, key and rule.

mod common;

use common::*;
use polars::prelude::*;

const QUIET: &[&str] = &["--quiet", "--no-plots"];

fn f64s(df: &DataFrame, column: &str) -> Vec<f64> {
    let c = df
        .column(column)
        .unwrap_or_else(|e| panic!("{column}: {e}"))
        .cast(&DataType::Float64)
        .unwrap();
    let c = c.f64().unwrap();
    (0..c.len()).map(|i| c.get(i).unwrap_or(f64::NAN)).collect()
}

fn strs(df: &DataFrame, column: &str) -> Vec<String> {
    let c = df.column(column).unwrap().str().unwrap();
    (0..c.len()).map(|i| c.get(i).unwrap_or("").to_owned()).collect()
}

/// studies/suspension_pothole.toml: every shock drives the seat onto a stop. From signals.parquet
/// alone, per case: the onsets of a non-zero end-stop force are the summary's impacts, the samples
/// on a stop times Δt its end_stop_s, the largest |z| its max_suspension_travel_m (exact: the same
/// numbers folded twice), the stop force is non-zero only past the stroke to the stop (37.5 mm,
/// mid-travel of 75 mm) and pushes the plate back toward the ride position; the friction and
/// dampers dissipated energy.
#[test]
fn pothole_suspension_histories_agree_with_their_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = run(&root().join("studies/suspension_pothole.toml"), &out, QUIET);
    assert_exit(&o, 0, "studies/suspension_pothole.toml");
    let summary = frame(&out.join("summary.parquet"));
    let signals = frame(&out.join("signals.parquet"));
    let cases = strs(&summary, "case");
    assert_eq!(cases.len(), 2);
    let (case, z, force, time) = (
        strs(&signals, "case"),
        f64s(&signals, "suspension_travel_m"),
        f64s(&signals, "end_stop_force_n"),
        f64s(&signals, "time_s"),
    );
    let dt = time[1] - time[0];
    let impacts = f64s(&summary, "end_stop_impacts");
    let on_stop_s = f64s(&summary, "end_stop_s");
    let max_travel = f64s(&summary, "max_suspension_travel_m");
    let max_force = f64s(&summary, "max_end_stop_force_n");
    let dissipated = f64s(&summary, "suspension_dissipated_j");
    let compression = f64s(&summary, "compression_clearance_m");
    for (k, name) in cases.iter().enumerate() {
        assert!((compression[k] - 0.0375).abs() < 1e-12, "{name}: mid-travel of 75 mm");
        let rows: Vec<usize> = (0..case.len()).filter(|&i| &case[i] == name).collect();
        let (mut onsets, mut on, mut was_on, mut big, mut peak) = (0u32, 0u32, false, 0f64, 0f64);
        for &i in &rows {
            let touching = force[i] != 0.0;
            if touching {
                on += 1;
                onsets += u32::from(!was_on);
                peak = peak.max(force[i].abs());
                assert!(
                    z[i].abs() > 0.0375,
                    "{name} row {i}: stop force {} at z = {}",
                    force[i],
                    z[i]
                );
                assert!(
                    force[i] * z[i] < 0.0,
                    "{name} row {i}: the stop pushes back toward mid-travel"
                );
            }
            was_on = touching;
            big = big.max(z[i].abs());
        }
        assert!(onsets >= 6, "{name}: {onsets} impacts; the shocks must reach the stops");
        assert_eq!(onsets as f64, impacts[k], "{name}");
        assert!((on as f64 * dt - on_stop_s[k]).abs() < 1e-9, "{name}");
        assert_eq!(big, max_travel[k], "{name}");
        assert_eq!(peak, max_force[k], "{name}");
        assert!(dissipated[k] > 0.0, "{name}");
    }
}

/// An evaluate study with a suspension: each curves row's transmissibility is the product of its
/// factors T_s·T_c (to 1e-12), the suspension's columns are there, and the summary names the
/// method (friction linearised under EM6). A study without one keeps its columns (paper.toml),
/// and a suspension of 10¹² N/m gives the plate-on-floor curve (1e-6).
#[test]
fn evaluate_curves_are_the_product_of_their_factors() {
    let dir = tempfile::tempdir().unwrap();
    let suspension = "\n[suspension]\nstiffness_n_per_m = 20000.0\ndamping_n_s_per_m = 1200.0\ntravel_m = \
                      0.1\nend_stop_stiffness_n_per_m = 400000.0\nfriction_n = 30.0\n";
    let base = study_text("iso_inputs.toml", &[]);
    let study = write_study(dir.path(), "suspended.toml", &format!("{base}{suspension}"));
    let o = run(&study, &dir.path().join("s"), QUIET);
    assert_exit(&o, 0, "iso_inputs.toml with a [suspension]");
    let curves = frame(&dir.path().join("s/curves.parquet"));
    let (t_re, t_im) = (
        f64s(&curves, "transmissibility_re"),
        f64s(&curves, "transmissibility_im"),
    );
    let (s_re, s_im) = (
        f64s(&curves, "suspension_transmissibility_re"),
        f64s(&curves, "suspension_transmissibility_im"),
    );
    let (c_re, c_im) = (
        f64s(&curves, "cushion_transmissibility_re"),
        f64s(&curves, "cushion_transmissibility_im"),
    );
    for i in 0..curves.height() {
        let (re, im) = (
            s_re[i] * c_re[i] - s_im[i] * c_im[i],
            s_re[i] * c_im[i] + s_im[i] * c_re[i],
        );
        let scale = (t_re[i].hypot(t_im[i])).max(1e-300);
        assert!(
            (re - t_re[i]).hypot(im - t_im[i]) <= 1e-12 * scale,
            "row {i}: T_s·T_c = {re}+{im}i, T = {}+{}i",
            t_re[i],
            t_im[i]
        );
    }
    let summary = frame(&dir.path().join("s/summary.parquet"));
    let methods = strs(&summary, "suspension_method");
    assert!(methods.iter().any(|m| m == "statistical linearisation"), "{methods:?}");

    let plain = run(&root().join("studies/paper.toml"), &dir.path().join("p"), QUIET);
    assert_exit(&plain, 0, "paper.toml");
    let names: Vec<String> = frame(&dir.path().join("p/curves.parquet"))
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    let names = names.join(",");
    assert!(!names.contains("suspension"), "{names}");

    let stiff = "\n[suspension]\nstiffness_n_per_m = 1e12\ndamping_n_s_per_m = 0.0\ntravel_m = 0.1\n\
                 end_stop_stiffness_n_per_m = 0.0\n";
    let base = study_text("paper.toml", &[]);
    let study = write_study(dir.path(), "stiff.toml", &format!("{base}{stiff}"));
    let o = run(&study, &dir.path().join("k"), QUIET);
    assert_exit(&o, 0, "paper.toml on a stiff suspension");
    let (a, b) = (
        frame(&dir.path().join("p/curves.parquet")),
        frame(&dir.path().join("k/curves.parquet")),
    );
    for column in ["transmissibility_abs", "apparent_mass_abs_kg"] {
        for (x, y) in f64s(&a, column).iter().zip(f64s(&b, column)) {
            assert!((x - y).abs() <= 1e-6 * x.abs(), "{column}: {x} vs {y}");
        }
    }
}

/// The suspension's design variables and objectives in a population (a small copy of
/// studies/suspension_exposure.toml): one column per variable in designs.parquet, designs that
/// differ by their damping and stroke, whole impact counts per sample, and a pareto search over
/// stiffness and damping whose share objective is a count of occupants over the population.
#[test]
fn suspension_design_variables_and_objectives_reach_the_tables() {
    let dir = tempfile::tempdir().unwrap();
    let text = study_text(
        "suspension_exposure.toml",
        &[("size = 300", "size = 12"), ("duration_s = 20.0", "duration_s = 8.0")],
    );
    let study = write_study(dir.path(), "mc.toml", &text);
    let o = run(&study, &dir.path().join("mc"), QUIET);
    assert_exit(&o, 0, "suspension_exposure.toml, 12 occupants");
    let designs = frame(&dir.path().join("mc/designs.parquet"));
    assert_eq!(designs.height(), 6);
    let damping = f64s(&designs, "suspension_damping_n_s_per_m");
    let travel = f64s(&designs, "suspension_travel_m");
    assert_eq!(damping, vec![600.0, 600.0, 1200.0, 1200.0, 2400.0, 2400.0]);
    assert_eq!(travel, vec![0.05, 0.075, 0.05, 0.075, 0.05, 0.075]);
    assert!(
        f64s(&designs, "suspension_stiffness_n_per_m")
            .iter()
            .all(|&k| k == 20000.0)
    );
    let travel_p95 = f64s(&designs, "max_suspension_travel_m_p95");
    assert!(
        travel_p95[0] > travel_p95[4],
        "more damping, less travel: {travel_p95:?}"
    );
    let samples = frame(&dir.path().join("mc/samples.parquet"));
    for v in f64s(&samples, "end_stop_impacts") {
        assert!(v.is_nan() || (v >= 0.0 && v.fract() == 0.0), "{v}");
    }

    let text = study_text(
        "pareto_suspension.toml",
        &[
            ("size = 40", "size = 8"),
            ("population = 20", "population = 8"),
            ("generations = 10", "generations = 2"),
        ],
    );
    let study = write_study(dir.path(), "pareto.toml", &text);
    let o = run(&study, &dir.path().join("pareto"), QUIET);
    assert_exit(&o, 0, "pareto_suspension.toml, 8 × 8 × 2");
    let front = frame(&dir.path().join("pareto/front.parquet"));
    assert!(front.height() >= 1);
    for share in f64s(&front, "end_stop_impacts_share_positive") {
        assert!((0.0..=1.0).contains(&share) && (share * 8.0).fract() == 0.0, "{share}");
    }
    for (k, (lo, hi)) in [
        ("suspension_stiffness_n_per_m", (10000.0, 40000.0)),
        ("suspension_damping_n_s_per_m", (300.0, 3000.0)),
    ] {
        for v in f64s(&front, k) {
            assert!((lo..=hi).contains(&v), "{k} = {v}");
        }
    }
}

/// Bad suspensions are refused at load, naming the file, the key and the rule.
#[test]
fn bad_suspensions_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let paper = study_text("paper.toml", &[]);
    let good = "[suspension]\nstiffness_n_per_m = 20000.0\ndamping_n_s_per_m = 1200.0\ntravel_m = 0.1\n";
    for (base, extra, wanted) in [
        (&paper, good.to_owned(), vec!["end_stop_stiffness_n_per_m"]),
        (
            &paper,
            format!("{good}end_stop_stiffness_n_per_m = 1e5\nstiffness_n_per_m_typo = 1.0\n"),
            vec!["stiffness_n_per_m_typo"],
        ),
        (
            &paper,
            "[suspension]\nstiffness_n_per_m = -5.0\ndamping_n_s_per_m = 1200.0\ntravel_m = 0.1\n\
             end_stop_stiffness_n_per_m = 1e5\n"
                .to_owned(),
            vec!["suspension.stiffness_n_per_m"],
        ),
    ] {
        let study = write_study(dir.path(), "seat.toml", &format!("{base}\n{extra}"));
        let o = run(&study, &dir.path().join("out"), QUIET);
        assert_exit(&o, 1, &format!("{extra:?}"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains("seat.toml"), "the error must name the study file: {err}");
        for w in wanted {
            assert!(err.contains(w), "wanted {w:?} in: {err}");
        }
    }
    // A suspension design variable or objective without a [suspension].
    let text = study_text(
        "doe.toml",
        &[("[design]", "[design]\nsuspension_damping_n_s_per_m = [600.0, 900.0]")],
    );
    let study = write_study(dir.path(), "doe.toml", &text);
    let o = run(&study, &dir.path().join("out"), QUIET);
    assert_exit(&o, 1, "suspension design variable without a [suspension]");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("design.suspension_damping_n_s_per_m") && err.contains("needs a [suspension]"),
        "{err}"
    );
    let text = study_text(
        "pareto_pothole.toml",
        &[("quantity = \"foam_mass_kg\"", "quantity = \"end_stop_impacts\"")],
    );
    let study = write_study(dir.path(), "pareto.toml", &text);
    let o = run(&study, &dir.path().join("out"), QUIET);
    assert_exit(&o, 1, "suspension objective without a [suspension]");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("objective[1].quantity") && err.contains("[suspension]"),
        "{err}"
    );
}

/// `[[case]] suspension = false` puts that case's plate on the floor: in the pothole study, a
/// nonlinear cushion case without the suspension gives the numbers of the same case in the study
/// with its `[suspension]` table removed (an independent load of the rigid-plate model), while the
/// suspended cases keep theirs; without a `[suspension]` the key is refused.
#[test]
fn a_case_can_leave_the_suspension_out() {
    let dir = tempfile::tempdir().unwrap();
    let text = shipped_study("suspension_pothole.toml");
    let off = format!("{text}\n[[case]]\nname = \"on the floor\"\nsuspension = false\n");
    let study = write_study(dir.path(), "off.toml", &off);
    assert_exit(
        &run(&study, &dir.path().join("off"), &["--quiet", "--no-plots"]),
        0,
        "a case without the suspension",
    );
    let (head, rest) = text.split_once("[suspension]").unwrap();
    let (_, tail) = rest.split_once("[signal]").unwrap();
    let floor = format!("{head}[signal]{tail}");
    let study = write_study(dir.path(), "floor.toml", &floor);
    assert_exit(
        &run(&study, &dir.path().join("floor"), &["--quiet", "--no-plots"]),
        0,
        "no [suspension]",
    );
    let both = frame(&dir.path().join("off/summary.parquet"));
    let alone = frame(&dir.path().join("floor/summary.parquet"));
    let names = strs(&both, "case");
    assert_eq!(names.last().map(String::as_str), Some("on the floor"));
    let nonlinear = strs(&alone, "case")
        .iter()
        .position(|c| c == "foam cushion, nonlinear")
        .unwrap();
    for column in [
        "seat_vdv_m_s1_75",
        "seat_weighted_rms_ms2",
        "max_cushion_strain",
        "strain_amplitude",
    ] {
        let (a, b) = (f64s(&both, column), f64s(&alone, column));
        assert_eq!(a[a.len() - 1], b[nonlinear], "{column}");
    }
    // The suspended cases: their committed numbers.
    let committed = frame(&root().join("results/suspension_pothole/summary.parquet"));
    assert_eq!(
        f64s(&both, "seat_vdv_m_s1_75")[..2],
        f64s(&committed, "seat_vdv_m_s1_75")[..],
        "the suspended cases"
    );
    let impacts = both
        .column("end_stop_impacts")
        .unwrap()
        .cast(&DataType::Float64)
        .unwrap();
    assert!(
        impacts.f64().unwrap().get(2).is_none(),
        "no end-stop impacts without a suspension"
    );

    let refused = format!("{floor}\n[[case]]\nname = \"x\"\nsuspension = false\n");
    let study = write_study(dir.path(), "refused.toml", &refused);
    let o = run(&study, &dir.path().join("refused"), &["--quiet"]);
    assert_exit(&o, 1, "suspension = false without a [suspension]");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("case[2].suspension") && err.contains("needs a [suspension]"),
        "{err}"
    );
}
