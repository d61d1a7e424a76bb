//! `[exposure]` through the command line: the daily exposure A(8) and daily VDV (ISO 2631-1,
//! Directive 2002/44/EC) of studies/exposure.toml's occupants checked against the formulae applied
//! by hand to each sample's own a_w and VDV, the per-design shares above the Directive's values,
//! the frequency-domain case (A(8) only, the daily VDV null with a note), evaluate and simulate
//! summaries, and bad input named by file, key and rule.

mod common;

use common::*;
use polars::prelude::*;

const QUIET: &[&str] = &["--quiet", "--no-plots"];

fn f64s(df: &DataFrame, column: &str) -> Vec<Option<f64>> {
    let c = df
        .column(column)
        .unwrap_or_else(|e| panic!("{column}: {e}"))
        .f64()
        .unwrap();
    (0..c.len()).map(|i| c.get(i)).collect()
}

fn strs(df: &DataFrame, column: &str) -> Vec<Option<String>> {
    let c = df.column(column).unwrap().str().unwrap();
    (0..c.len()).map(|i| c.get(i).map(str::to_owned)).collect()
}

/// studies/exposure.toml: 5 h on the seat (time domain, 6 s record) and a measured forklift task
/// of 1.5 h (a_w 0.9 m/s², VDV 6.0 m/s^1.75 over 600 s). For each feasible occupant, by hand:
/// A(8) = √((a_w² · 5 + 0.81 · 1.5) / 8) and daily VDV = (VDV_6s⁴ · 18000 / 6 + 6⁴ · 5400 / 600)^¼,
/// to 1e-9 relative; designs.parquet's shares are the counts of those above 0.5 / 1.15 m/s² and
/// 9.1 / 21 m/s^1.75 over the samples that have them.
#[test]
fn exposure_study_gives_each_occupant_a8_and_daily_vdv_by_the_formulae() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = run(&root().join("studies/exposure.toml"), &out, QUIET);
    assert_exit(&o, 0, "studies/exposure.toml");
    let samples = frame(&out.join("samples.parquet"));
    let status = strs(&samples, "status");
    let a_w = f64s(&samples, "seat_weighted_rms_time_ms2");
    let vdv = f64s(&samples, "seat_vdv_m_s1_75");
    let a8 = f64s(&samples, "a8_ms2");
    let day_vdv = f64s(&samples, "daily_vdv_m_s1_75");
    let mut checked = 0;
    let (mut known, mut above) = (0u32, [0u32; 4]);
    for i in 0..samples.height() {
        let (Some(a), Some(v), Some(x), Some(d)) = (a_w[i], vdv[i], a8[i], day_vdv[i]) else {
            continue;
        };
        if !(a.is_finite() && v.is_finite()) {
            continue;
        }
        let want_a8 = ((a * a * 5.0 + 0.81 * 1.5) / 8.0).sqrt();
        let want_vdv = (v.powi(4) * (5.0 * 3600.0 / 6.0) + 6f64.powi(4) * (1.5 * 3600.0 / 600.0)).powf(0.25);
        assert!((x - want_a8).abs() <= 1e-9 * want_a8, "row {i}: A(8) {x} vs {want_a8}");
        assert!(
            (d - want_vdv).abs() <= 1e-9 * want_vdv,
            "row {i}: VDV {d} vs {want_vdv}"
        );
        if status[i].as_deref() == Some("ok") {
            checked += 1;
        }
        known += 1;
        above[0] += u32::from(x > 0.5);
        above[1] += u32::from(x > 1.15);
        above[2] += u32::from(d > 9.1);
        above[3] += u32::from(d > 21.0);
    }
    assert!(checked >= 10, "only {checked} feasible samples with an exposure");
    // Above the limit value (max_a8_ms2 = 1.15) a sample is infeasible, with its code.
    let codes = strs(&samples, "reason_code");
    for i in 0..samples.height() {
        if a8[i].is_some_and(|x| x > 1.15) {
            assert!(codes[i].as_deref().unwrap_or("").contains("a8_above_max"), "row {i}");
        }
    }
    let designs = frame(&out.join("designs.parquet"));
    assert_eq!(designs.height(), 1);
    for (k, c) in [
        "share_above_action_a8",
        "share_above_limit_a8",
        "share_above_action_vdv",
        "share_above_limit_vdv",
    ]
    .iter()
    .enumerate()
    {
        let share = f64s(&designs, c)[0].unwrap_or_else(|| panic!("{c} is null"));
        let want = f64::from(above[k]) / f64::from(known);
        assert!((share - want).abs() < 1e-12, "{c}: {share} vs {want}");
    }
    for c in ["a8_ms2_p95", "daily_vdv_m_s1_75_p95"] {
        assert!(designs.column(c).is_ok(), "designs.parquet lacks {c}");
    }
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(!text.contains("panicked"));
}

/// Without a `[signal]` a population has A(8) = a_w·√(T/8 h) of the frequency-domain seat a_w
/// (8 h: A(8) = a_w, to 1e-12), and its daily VDV is null, its shares above the VDV values too;
/// a VDV constraint or objective is refused. Without `[exposure]` no exposure column is written.
#[test]
fn frequency_domain_population_has_a8_and_a_null_daily_vdv() {
    let dir = tempfile::tempdir().unwrap();
    let base = study_text("population.toml", &[("size = 2000", "size = 12")]);
    let study = write_study(
        dir.path(),
        "day.toml",
        &(base.clone() + "\n[exposure]\nhours_per_day = 2.0\n"),
    );
    let out = dir.path().join("out");
    assert_exit(&run(&study, &out, QUIET), 0, "population with [exposure]");
    let samples = frame(&out.join("samples.parquet"));
    let a_w = f64s(&samples, "seat_weighted_rms_ms2");
    let a8 = f64s(&samples, "a8_ms2");
    let mut n = 0;
    for i in 0..samples.height() {
        if let (Some(a), Some(x)) = (a_w[i], a8[i])
            && a.is_finite()
        {
            // 2 h: √(2/8) = 0.5.
            assert!((x - 0.5 * a).abs() <= 1e-12 * a, "row {i}: {x} vs {}", 0.5 * a);
            n += 1;
        }
    }
    assert!(n >= 6, "{n}");
    assert!(f64s(&samples, "daily_vdv_m_s1_75").iter().all(Option::is_none));
    let designs = frame(&out.join("designs.parquet"));
    assert!(f64s(&designs, "share_above_action_a8")[0].is_some());
    assert!(f64s(&designs, "share_above_action_vdv")[0].is_none());
    // The note beside the null.
    let meta = std::fs::read(out.join("samples.parquet")).unwrap();
    let note = b"daily VDV not computed: the study has no [signal]";
    assert!(
        meta.windows(note.len()).any(|w| w == note),
        "no note in samples.parquet"
    );

    let bad = write_study(
        dir.path(),
        "bad.toml",
        &(base.replace(
            "max_pre_strain = 0.55",
            "max_pre_strain = 0.55\nmax_daily_vdv_m_s1_75 = 21.0",
        ) + "\n[exposure]\nhours_per_day = 8.0\n"),
    );
    let o = run(&bad, &dir.path().join("bad"), QUIET);
    assert_exit(&o, 1, "a VDV constraint without a signal");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("constraints.max_daily_vdv_m_s1_75"),
        "{err}"
    );

    let plain = write_study(
        dir.path(),
        "plain.toml",
        &study_text("population.toml", &[("size = 2000", "size = 4")]),
    );
    let p = dir.path().join("plain");
    assert_exit(&run(&plain, &p, QUIET), 0, "without [exposure]");
    let s = frame(&p.join("samples.parquet"));
    assert!(s.column("a8_ms2").is_err() && s.column("daily_vdv_m_s1_75").is_err());
    assert!(
        frame(&p.join("designs.parquet"))
            .column("share_above_action_a8")
            .is_err()
    );
}

/// evaluate (studies/paper.toml, 4 h a day): A(8) = seat a_w · √(4/8) per case, no daily VDV in
/// the frequency domain (null, and exposure_note says why), the terminal says it; simulate
/// (studies/pothole.toml shortened to 6 s, 8 h a day): A(8) = the record's a_w, daily VDV =
/// VDV · (28800 / 6)^¼.
#[test]
fn evaluate_and_simulate_summaries_carry_the_day() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(
        dir.path(),
        "paper_day.toml",
        &(shipped_study("paper.toml") + "\n[exposure]\nhours_per_day = 4.0\n"),
    );
    let out = dir.path().join("eval");
    let o = run(&study, &out, &["--no-plots"]);
    assert_exit(&o, 0, "evaluate with [exposure]");
    assert!(String::from_utf8_lossy(&o.stdout).contains("daily exposure: A(8)"));
    let s = frame(&out.join("summary.parquet"));
    let a_w = f64s(&s, "seat_weighted_rms_ms2");
    let a8 = f64s(&s, "a8_ms2");
    for i in 0..s.height() {
        let (a, x) = (a_w[i].unwrap(), a8[i].unwrap());
        assert!((x - a * 0.5f64.sqrt()).abs() <= 1e-12 * a, "case {i}: {x} vs {a}");
    }
    assert!(f64s(&s, "daily_vdv_m_s1_75").iter().all(Option::is_none));
    let notes = strs(&s, "exposure_note");
    assert!(
        notes
            .iter()
            .all(|n| n.as_deref().is_some_and(|n| n.contains("daily VDV not computed")))
    );

    let study = write_study(
        dir.path(),
        "pothole_day.toml",
        &(study_text("pothole.toml", &[("duration_s = 60.0", "duration_s = 6.0")])
            + "\n[exposure]\nhours_per_day = 8.0\n"),
    );
    let out = dir.path().join("sim");
    assert_exit(&run(&study, &out, QUIET), 0, "simulate with [exposure]");
    let s = frame(&out.join("summary.parquet"));
    let a8 = f64s(&s, "a8_ms2");
    let vdv = f64s(&s, "daily_vdv_m_s1_75");
    let seat_a_w = f64s(&s, "seat_weighted_rms_ms2");
    let seat_vdv = f64s(&s, "seat_vdv_m_s1_75");
    for i in 0..s.height() {
        let (a, v) = (seat_a_w[i].unwrap(), seat_vdv[i].unwrap());
        assert!((a8[i].unwrap() - a).abs() <= 1e-12 * a, "case {i}");
        let want = v * (28800.0f64 / 6.0).powf(0.25);
        assert!(
            (vdv[i].unwrap() - want).abs() <= 1e-9 * want,
            "case {i}: {:?} vs {want}",
            vdv[i]
        );
    }
}

/// Bad days are errors naming the file, the key and the rule: 0 h, 480 h (minutes meant), both
/// hours_per_day and tasks, tasks adding up past 24 h, a day of measured tasks only.
#[test]
fn bad_days_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let base = shipped_study("paper.toml");
    for (extra, wanted) in [
        (
            "[exposure]\nhours_per_day = 0.0\n",
            vec!["exposure.hours_per_day", "> 0"],
        ),
        (
            "[exposure]\nhours_per_day = 480.0\n",
            vec!["exposure.hours_per_day", "at most 24", "minutes?"],
        ),
        (
            "[exposure]\nhours_per_day = 8.0\n[[exposure.task]]\nname = \"a\"\nhours = 1.0\n",
            vec!["exposure.hours_per_day", "not both"],
        ),
        (
            "[[exposure.task]]\nname = \"a\"\nhours = 20.0\n[[exposure.task]]\nname = \"b\"\nhours = 6.0\n",
            vec!["exposure.task[1].hours", "more than a day"],
        ),
        (
            "[[exposure.task]]\nname = \"a\"\nhours = 2.0\nweighted_rms_ms2 = 0.5\n",
            vec!["exposure.task", "at least one task on the seat"],
        ),
        ("[exposure]\nhours_per_day = 8.0\ncolour = 1\n", vec!["colour"]),
    ] {
        let study = write_study(dir.path(), "day.toml", &format!("{base}\n{extra}"));
        let o = run(&study, &dir.path().join("out"), QUIET);
        assert_exit(&o, 1, &format!("{extra:?}"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains("day.toml"), "the error must name the study file: {err}");
        for w in wanted {
            assert!(err.contains(w), "wanted {w:?} in: {err}");
        }
    }
}

/// A task with its own floor input (`[[exposure.task]] excitation`): the seat under that input, in
/// the frequency domain. Checked against independent runs of the same seat under each input alone
/// (the study's `[excitation]` replaced), by hand: A(8) = √((a_w,EM6² · 5 + a_w,EM3² · 2) / 8) to
/// 1e-9 relative, in an evaluate study (per case) and a monte-carlo study (per sample, at a fixed
/// amplitude so that the operating point does not depend on the input). The daily VDV stays null
/// with a note naming the task; a task both measured and with an input is refused.
#[test]
fn a_task_with_its_own_input_is_the_seat_under_that_input() {
    let dir = tempfile::tempdir().unwrap();
    let day = "\n[[exposure.task]]\nname = \"highway\"\nhours = 5.0\n\n[[exposure.task]]\nname = \"site\"\nhours = 2.0\n\
               excitation = { spectrum = \"EM3\", weighting = \"Wk\" }\n";
    let hand = |em6: f64, em3: f64| ((em6 * em6 * 5.0 + em3 * em3 * 2.0) / 8.0).sqrt();

    // Evaluate: every cushion case of the paper study.
    let paper = shipped_study("paper.toml");
    let both = write_study(dir.path(), "day.toml", &format!("{paper}{day}"));
    let o = run(&both, &dir.path().join("day"), QUIET);
    assert_exit(&o, 0, "evaluate with a task of its own input");
    let em3_alone = paper.replace("spectrum = \"EM6\"", "spectrum = \"EM3\"");
    let em3 = write_study(dir.path(), "em3.toml", &em3_alone);
    assert_exit(&run(&em3, &dir.path().join("em3"), QUIET), 0, "EM3 alone");
    let summary = frame(&dir.path().join("day/summary.parquet"));
    let alone = frame(&dir.path().join("em3/summary.parquet"));
    let (a_em6, a_em3) = (
        f64s(&summary, "seat_weighted_rms_ms2"),
        f64s(&alone, "seat_weighted_rms_ms2"),
    );
    let a8 = f64s(&summary, "a8_ms2");
    for i in 0..a8.len() {
        let expected = hand(a_em6[i].unwrap(), a_em3[i].unwrap());
        assert!(
            (a8[i].unwrap() - expected).abs() <= 1e-9 * expected,
            "case {i}: A(8) {:?} vs {expected}",
            a8[i]
        );
    }
    assert!(a_em3[1].unwrap() != a_em6[1].unwrap(), "the two inputs must differ");
    let notes = strs(&summary, "exposure_note");
    assert!(
        notes.iter().all(|n| n.as_deref().is_some_and(|n| n.contains("VDV"))),
        "{notes:?}"
    );
    let check = bin().args(["check", both.to_str().unwrap()]).output().unwrap();
    let out = String::from_utf8_lossy(&check.stdout);
    assert!(
        out.contains("working day: highway 5 h (seat), site 2 h (seat under EM3)"),
        "{out}"
    );

    // Monte-carlo: each occupant.
    let fixed = study_text(
        "population.toml",
        &[
            ("strain_amplitude = \"auto\"", "strain_amplitude = 0.02"),
            ("size = 2000", "size = 40"),
        ],
    );
    let both = write_study(dir.path(), "pop_day.toml", &format!("{fixed}{day}"));
    assert_exit(
        &run(&both, &dir.path().join("pop_day"), QUIET),
        0,
        "monte-carlo with a task of its own input",
    );
    let em3 = write_study(
        dir.path(),
        "pop_em3.toml",
        &fixed.replace("spectrum = \"EM6\"", "spectrum = \"EM3\""),
    );
    assert_exit(&run(&em3, &dir.path().join("pop_em3"), QUIET), 0, "EM3 alone");
    let samples = frame(&dir.path().join("pop_day/samples.parquet"));
    let alone = frame(&dir.path().join("pop_em3/samples.parquet"));
    let (a_em6, a_em3, a8) = (
        f64s(&samples, "seat_weighted_rms_ms2"),
        f64s(&alone, "seat_weighted_rms_ms2"),
        f64s(&samples, "a8_ms2"),
    );
    let mut checked = 0;
    for i in 0..a8.len() {
        if let (Some(x), Some(y), Some(a)) = (a_em6[i], a_em3[i], a8[i])
            && x.is_finite()
        {
            let expected = hand(x, y);
            assert!((a - expected).abs() <= 1e-9 * expected, "sample {i}: {a} vs {expected}");
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} samples checked");

    // Measured and with an input at once: refused.
    let bad = day.replace("excitation = {", "weighted_rms_ms2 = 0.4\nexcitation = {");
    let study = write_study(dir.path(), "bad_day.toml", &format!("{paper}{bad}"));
    let o = run(&study, &dir.path().join("bad_day"), QUIET);
    assert_exit(&o, 1, "a task measured and with an input");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("exposure.task[1].excitation") && err.contains("not both"),
        "{err}"
    );
}
