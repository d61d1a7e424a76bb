//! `kind = "seat-test"` through the CLI: the ISO 10326-1 test of `studies/suspension_em6.toml`
//! (SEAT of two test persons over three seeded runs, the damping test with a 75 kg inert mass),
//! its verdicts against the study's limits, the linear case against the frequency domain, and
//! the errors of a badly written test.

mod common;

use common::*;
use polars::prelude::*;

fn f64_col(df: &DataFrame, name: &str) -> Vec<f64> {
    df.column(name)
        .unwrap_or_else(|_| panic!("no column {name}"))
        .cast(&DataType::Float64)
        .unwrap()
        .f64()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect()
}

fn str_col(df: &DataFrame, name: &str) -> Vec<String> {
    df.column(name)
        .unwrap_or_else(|_| panic!("no column {name}"))
        .str()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or("").to_owned())
        .collect()
}

/// The shipped seat test, shortened (20 s runs, 19 sweep frequencies) unless `full`.
fn seat_test_text(full: bool, extra: &[(&str, &str)]) -> String {
    let mut replacements: Vec<(&str, &str)> = if full {
        Vec::new()
    } else {
        vec![
            ("duration_s = 60.0", "duration_s = 20.0"),
            ("preroll_s = 10.0", "preroll_s = 5.0"),
            ("damping_points = 46", "damping_points = 19"),
        ]
    };
    replacements.extend_from_slice(extra);
    study_text("suspension_em6.toml", &replacements)
}

/// The shipped study, run in full: the committed results again, value for value; SEAT is the
/// ratio of the runs' means, the verdicts follow the limits, the runs agree to ±5 %, and the
/// damping test finds its resonance inside the sweep.
#[test]
fn shipped_seat_test_reproduces_its_results_and_its_verdicts_follow_from_its_runs() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path(), "suspension_em6.toml", &seat_test_text(true, &[]));
    let out = dir.path().join("out");
    let o = run(&study, &out, &["--no-plots"]);
    assert_exit(&o, 0, "seat test");
    let stdout = String::from_utf8_lossy(&o.stdout);
    for expected in [
        "light person (54 kg): SEAT",
        "heavy person (100 kg): SEAT",
        "damping test (inert mass 75 kg",
    ] {
        assert!(stdout.contains(expected), "{expected}: {stdout}");
    }
    let committed = root().join("results/suspension_em6");
    for table in ["seat_test.parquet", "seat_test_runs.parquet", "damping_sweep.parquet"] {
        let (a, b) = (frame(&out.join(table)), frame(&committed.join(table)));
        assert!(
            a.equals_missing(&b),
            "{table} differs from the committed one:\n{a}\n{b}"
        );
    }
    let summary = frame(&out.join("seat_test.parquet"));
    let runs = frame(&out.join("seat_test_runs.parquet"));
    assert_eq!(summary.height(), 3, "two persons and the damping test");
    let (persons, checks, verdicts) = (
        str_col(&summary, "person"),
        str_col(&summary, "check"),
        str_col(&summary, "verdict"),
    );
    assert_eq!(checks, ["seat", "seat", "damping"]);
    let (values, limits) = (f64_col(&summary, "value"), f64_col(&summary, "limit"));
    let (run_person, a_ws, a_wp) = (
        str_col(&runs, "person"),
        f64_col(&runs, "seat_weighted_rms_ms2"),
        f64_col(&runs, "floor_weighted_rms_ms2"),
    );
    for i in 0..2 {
        // SEAT = mean(a_wS) / mean(a_wP) over the person's three runs (ISO 10326-1 §10.2).
        let mine: Vec<usize> = (0..run_person.len()).filter(|&r| run_person[r] == persons[i]).collect();
        assert_eq!(mine.len(), 3, "{}", persons[i]);
        let mean = |v: &[f64]| mine.iter().map(|&r| v[r]).sum::<f64>() / 3.0;
        let (s, p) = (mean(&a_ws), mean(&a_wp));
        assert!(
            (values[i] - s / p).abs() <= 1e-12,
            "{}: {} vs {}",
            persons[i],
            values[i],
            s / p
        );
        let spread = mine
            .iter()
            .flat_map(|&r| [a_ws[r] / s - 1.0, a_wp[r] / p - 1.0])
            .fold(0.0_f64, |m, d| m.max(d.abs()));
        assert!(
            (f64_col(&summary, "max_run_deviation")[i] - spread).abs() < 1e-12,
            "{}",
            persons[i]
        );
        assert!(spread <= 0.05, "{}: runs spread {spread}", persons[i]);
        let expected = if values[i] <= limits[i] { "pass" } else { "fail" };
        assert_eq!(verdicts[i], expected, "{}", persons[i]);
    }
    // The light person rides a stiffer seat for their mass: the higher SEAT (as measured seats do).
    assert!(values[0] > values[1], "{values:?}");
    let sweep = frame(&out.join("damping_sweep.parquet"));
    let (f, t) = (f64_col(&sweep, "frequency_hz"), f64_col(&sweep, "transmissibility"));
    let peak = t.iter().copied().fold(f64::MIN, f64::max);
    assert_eq!(
        values[2], peak,
        "the damping row is the sweep's largest transmissibility"
    );
    let f_r = f64_col(&summary, "resonance_frequency_hz")[2];
    assert!(f_r > f[0] && f_r < f[f.len() - 1], "{f_r}");
    assert!(f.windows(2).all(|w| w[0] < w[1]), "ascending frequencies");
    assert_eq!(verdicts[2], if peak <= limits[2] { "pass" } else { "fail" });
    // The check command describes the same test.
    let check = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
    assert_exit(&check, 0, "check");
    let text = String::from_utf8_lossy(&check.stdout);
    assert!(
        text.contains("3 runs of 60.000 s at 500 Hz") && text.contains("inert mass 75 kg"),
        "{text}"
    );
}

/// Without friction and stops, with the linear foam law and a fixed strain amplitude, the seat
/// test's time domain is a linear system: each person's SEAT agrees with the frequency-domain
/// SEAT of Eq. 13 under the EM6 spectrum (to 1 %), and the damping test's transmissibility with
/// |T_s·T_c| of an evaluate study of the 75 kg mass on the same seat (to 1 %: Newmark's and the
/// foam mode series' error), an independent path through the complex kernel.
#[test]
fn linear_seat_test_agrees_with_the_frequency_domain() {
    let dir = tempfile::tempdir().unwrap();
    let linear = [
        ("friction_n = 30.0", "friction_n = 0.0"),
        (
            "end_stop_stiffness_n_per_m = 400000.0",
            "end_stop_stiffness_n_per_m = 0.0",
        ),
        ("foam_model = \"nonlinear\"", "foam_model = \"linear\""),
        ("strain_amplitude = \"auto\"", "strain_amplitude = 0.02"),
        ("damping_points = 19", "damping_points = 10"),
        ("damping_min_hz = 0.5", "damping_min_hz = 1.0"),
        ("damping_max_hz = 5.0", "damping_max_hz = 3.25"),
    ];
    let study = write_study(dir.path(), "linear.toml", &seat_test_text(false, &linear));
    let out = dir.path().join("out");
    assert_exit(&run(&study, &out, &["--no-plots"]), 0, "linear seat test");
    let summary = frame(&out.join("seat_test.parquet"));
    let (seat, fd) = (
        f64_col(&summary, "value"),
        f64_col(&summary, "frequency_domain_seat_value"),
    );
    for i in 0..2 {
        assert!(
            (seat[i] / fd[i] - 1.0).abs() < 0.01,
            "person {i}: SEAT {} vs {}",
            seat[i],
            fd[i]
        );
    }
    // The inert mass as an occupant of an evaluate study: all of it on the seat, no branches.
    std::fs::write(
        dir.path().join("mass.toml"),
        "[occupant]\nbody_mass_kg = 75.0\nseat_load_fraction = 1.0\nframe_mass_kg = 75.0\n",
    )
    .unwrap();
    let text = std::fs::read_to_string(&study).unwrap();
    let (head, _) = text.split_once("[[person]]").unwrap();
    let evaluate = head.replace("kind = \"seat-test\"", "kind = \"evaluate\"").replace(
        "[suspension]",
        "[occupant]\nfrom = \"mass.toml\"\n\n[frequency]\nmin_hz = 1.0\nmax_hz = 3.25\npoints = 10\n\n[suspension]",
    );
    let eval_study = write_study(dir.path(), "mass.toml.study.toml", &evaluate);
    let eval_out = dir.path().join("eval");
    assert_exit(&run(&eval_study, &eval_out, &["--no-plots"]), 0, "evaluate of the mass");
    let curves = frame(&eval_out.join("curves.parquet"));
    let (fq, tq) = (
        f64_col(&curves, "frequency_hz"),
        f64_col(&curves, "transmissibility_abs"),
    );
    let sweep = frame(&out.join("damping_sweep.parquet"));
    let refined: Vec<bool> = sweep
        .column("refined")
        .unwrap()
        .bool()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or(false))
        .collect();
    let (fs, ts) = (f64_col(&sweep, "frequency_hz"), f64_col(&sweep, "transmissibility"));
    let even: Vec<usize> = (0..fs.len()).filter(|&i| !refined[i]).collect();
    assert_eq!(even.len(), fq.len());
    for (j, &i) in even.iter().enumerate() {
        assert!((fs[i] - fq[j]).abs() < 1e-9, "{} vs {}", fs[i], fq[j]);
        assert!(
            (ts[i] / tq[j] - 1.0).abs() < 0.01,
            "{} Hz: time domain {} vs |T_s T_c| {}",
            fs[i],
            ts[i],
            tq[j]
        );
    }
}

/// The study's limits decide: a max_seat between the two persons' SEAT fails the light one and
/// passes the heavy one; without limits the verdict says none was stated; a sweep that ends below
/// the resonance gives an invalid damping test with its reason, not a resonance.
#[test]
fn limits_decide_the_verdicts_and_a_sweep_short_of_the_resonance_is_invalid() {
    let dir = tempfile::tempdir().unwrap();
    let run_with = |name: &str, extra: &[(&str, &str)]| -> DataFrame {
        let study = write_study(dir.path(), name, &seat_test_text(false, extra));
        let out = dir.path().join(name.trim_end_matches(".toml"));
        let o = run(&study, &out, &["--no-plots"]);
        assert_exit(&o, 0, name);
        frame(&out.join("seat_test.parquet"))
    };
    let base = run_with("base.toml", &[]);
    let seat = f64_col(&base, "value");
    let between = format!("max_seat = {:.4}", 0.5 * (seat[0] + seat[1]));
    let judged = run_with("between.toml", &[("max_seat = 0.9", &between)]);
    assert_eq!(str_col(&judged, "verdict")[..2], ["fail", "pass"]);
    let unlimited = run_with(
        "unlimited.toml",
        &[("max_seat = 0.9", ""), ("max_damping_transmissibility = 2.0", "")],
    );
    assert_eq!(str_col(&unlimited, "verdict"), ["no limit", "no limit", "no limit"]);
    assert!(f64_col(&unlimited, "limit").iter().all(|l| l.is_nan()), "null limits");
    let short = run_with("short.toml", &[("damping_max_hz = 5.0", "damping_max_hz = 1.2")]);
    assert_eq!(str_col(&short, "verdict")[2], "invalid");
    let reason = &str_col(&short, "verdict_reason")[2];
    assert!(
        reason.contains("outside") && reason.contains("damping_max_hz"),
        "{reason}"
    );
}

/// A badly written seat test is refused before anything runs, naming the file, key and rule.
#[test]
fn bad_seat_tests_are_refused_with_the_file_key_and_rule() {
    let dir = tempfile::tempdir().unwrap();
    type Edit<'a> = (&'a str, &'a str);
    let cases: Vec<(&str, Vec<Edit>, &str)> = vec![
        (
            "unknown input",
            vec![("input = \"EM6\"", "input = \"EM10\"")],
            "key `seat_test.input`: unknown input \"EM10\"",
        ),
        (
            "two persons of one name",
            vec![("name = \"heavy person\"", "name = \"light person\"")],
            "key `person[1].name`: \"light person\" names an earlier person too",
        ),
        (
            "an occupant",
            vec![(
                "[[person]]\nname = \"light person\"",
                "[occupant]\nbody_mass_kg = 70.0\nseat_load_fraction = 0.8\n\n[[person]]\nname = \"light person\"",
            )],
            "key `occupant`: has no meaning in a seat test",
        ),
        (
            "no damping displacement",
            vec![("damping_displacement_m = 0.015     # this example's choice: ±15 mm", "")],
            "key `seat_test.damping_displacement_m`: is required with a [suspension]",
        ),
        (
            "negative limit",
            vec![("max_seat = 0.9", "max_seat = -0.9")],
            "key `seat_test.max_seat`",
        ),
    ];
    for (what, edits, expected) in cases {
        let study = write_study(dir.path(), "bad.toml", &seat_test_text(false, &edits));
        let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{what}: accepted");
        assert!(err.contains("bad.toml") && err.contains(expected), "{what}: {err}");
    }
    // No test persons.
    let text = seat_test_text(false, &[]);
    let (head, tail) = text.split_once("[[person]]").unwrap();
    let tail = tail.split_once("[simulation]").unwrap().1;
    let study = write_study(dir.path(), "bad.toml", &format!("{head}[simulation]{tail}"));
    let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("key `person`: a seat test needs its test persons"),
        "{err}"
    );
    // A record is one run: a simulation replays it exactly.
    std::fs::write(
        dir.path().join("r.csv"),
        (0..2000)
            .map(|i| format!("{},{}\n", i as f64 / 500.0, (i as f64 * 0.1).sin()))
            .fold("time_s,acceleration_m_s2\n".to_owned(), |a, l| a + &l),
    )
    .unwrap();
    let text = seat_test_text(
        false,
        &[
            ("input = \"EM6\"", "input = \"signal\""),
            ("duration_s = 20.0\n", ""),
            ("sample_rate_hz = 500.0\n", ""),
        ],
    ) + "\n[signal]\nsource = \"csv\"\npath = \"r.csv\"\n";
    let study = write_study(dir.path(), "bad.toml", &text);
    let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("key `seat_test.runs`: a measured record is one run"),
        "{err}"
    );
    // Damping keys without a suspension.
    let text = seat_test_text(false, &[]);
    let (head, tail) = text.split_once("[suspension]").unwrap();
    let tail = tail.split_once("[[person]]").unwrap().1;
    let study = write_study(dir.path(), "bad.toml", &format!("{head}[[person]]{tail}"));
    let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("key `seat_test.damping_mass_kg`: belongs to the damping test"),
        "{err}"
    );
}
