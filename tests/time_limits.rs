//! Limits on what the time histories show (`[constraints] max_cushion_strain`, `max_lift_off_s`,
//! `max_bottoming_s`) and bounds on a design's statistics (`[[constraints.bound]]`), through the
//! CLI on shrunk copies of the shipped time-domain population studies: an infeasible sample keeps
//! its values and names the limit it broke, a design that breaks a bound says so, and a pareto
//! front keeps to its bound.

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

fn str_col(df: &DataFrame, name: &str) -> Vec<Option<String>> {
    df.column(name)
        .unwrap_or_else(|_| panic!("no column {name}"))
        .str()
        .unwrap()
        .iter()
        .map(|v| v.map(str::to_owned))
        .collect()
}

/// `studies/suspension_exposure.toml` with 24 occupants and 8 s records, `constraints` added to
/// its `[constraints]` table.
fn suspension_exposure(constraints: &str) -> String {
    study_text(
        "suspension_exposure.toml",
        &[
            ("size = 300", "size = 24"),
            ("duration_s = 20.0", "duration_s = 8.0"),
            (
                "max_a8_ms2 = 1.15                  # per occupant: the Directive's exposure limit value",
                &format!("max_a8_ms2 = 1.15\n{constraints}"),
            ),
        ],
    )
}

fn run_frames(dir: &std::path::Path, name: &str, text: &str) -> (DataFrame, DataFrame) {
    let study = write_study(dir, name, text);
    let out = dir.join(name.trim_end_matches(".toml"));
    let o = run(&study, &out, &["--no-plots"]);
    assert_exit(&o, 0, name);
    (frame(&out.join("samples.parquet")), frame(&out.join("designs.parquet")))
}

/// `studies/exposure.toml` (24 occupants on the cushion under a shock record) with 12 g shocks,
/// so that the occupants lift off and bottom out, and `constraints` in place of its A(8) limit.
fn hard_shocks(constraints: &str) -> String {
    study_text(
        "exposure.toml",
        &[
            ("peak_ms2 = 8.0", "peak_ms2 = 120.0"),
            (
                "max_a8_ms2 = 1.15                  # per occupant: the Directive's limit value",
                constraints,
            ),
        ],
    )
}

/// Each time limit set at the population's median makes the samples above it infeasible, with
/// their values kept and the limit named in `reason` and `reason_code`; those at or below it
/// keep their status.
#[test]
fn time_limits_make_samples_infeasible_and_keep_their_values() {
    let dir = tempfile::tempdir().unwrap();
    let (free, _) = run_frames(dir.path(), "free.toml", &hard_shocks(""));
    let median = |col: &str| {
        let mut v: Vec<f64> = f64_col(&free, col).into_iter().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let free_status = str_col(&free, "status");
    for (key, column, code) in [
        ("max_cushion_strain", "max_cushion_strain", "cushion_strain_above_max"),
        ("max_lift_off_s", "lift_off_s", "lift_off_above_max"),
        ("max_bottoming_s", "bottoming_s", "bottoming_above_max"),
    ] {
        let values = f64_col(&free, column);
        let limit = median(column);
        let (limited, _) = run_frames(
            dir.path(),
            &format!("{key}.toml"),
            &hard_shocks(&format!("{key} = {limit}")),
        );
        let (status, codes, reasons) = (
            str_col(&limited, "status"),
            str_col(&limited, "reason_code"),
            str_col(&limited, "reason"),
        );
        let kept = f64_col(&limited, column);
        let mut above = 0;
        for i in 0..values.len() {
            assert_eq!(
                kept[i].to_bits(),
                values[i].to_bits(),
                "{key} row {i}: the value is kept"
            );
            if values[i] > limit {
                above += 1;
                assert_eq!(status[i].as_deref(), Some("infeasible"), "{key} row {i}");
                assert!(
                    codes[i].as_deref().unwrap_or("").contains(code),
                    "{key} row {i}: {:?}",
                    codes[i]
                );
                assert!(
                    reasons[i].as_deref().unwrap_or("").contains(key),
                    "{key} row {i}: {:?}",
                    reasons[i]
                );
            } else {
                assert_eq!(status[i], free_status[i], "{key} row {i}: below the limit");
            }
        }
        // A limit that bites nowhere would not test anything.
        assert!(above > 0, "{key} = {limit}: no sample above it");
    }
}

/// A bound on the p95 seat VDV between the designs' values flags exactly the designs above it in
/// `design_limits_broken`; a pareto search with a bound on its own objective keeps its front
/// inside it.
#[test]
fn statistic_bounds_flag_designs_and_bound_the_front() {
    let dir = tempfile::tempdir().unwrap();
    let (_, designs) = run_frames(dir.path(), "free.toml", &suspension_exposure(""));
    assert!(
        designs.column("design_limits_broken").is_err(),
        "no column without a per-design limit"
    );
    let p95 = f64_col(&designs, "seat_vdv_m_s1_75_p95");
    let mut sorted = p95.clone();
    sorted.sort_by(f64::total_cmp);
    let bound = 0.5 * (sorted[2] + sorted[3]);
    let (_, bounded) = run_frames(
        dir.path(),
        "bounded.toml",
        &suspension_exposure(&format!(
            "\n[[constraints.bound]]\nquantity = \"seat_vdv_m_s1_75\"\nstatistic = \"p95\"\nmax = {bound}\n"
        )),
    );
    let broken = str_col(&bounded, "design_limits_broken");
    for (i, v) in p95.iter().enumerate() {
        match &broken[i] {
            Some(text) => {
                assert!(*v > bound, "design {i}: {v} <= {bound} but {text}");
                assert!(text.contains("seat_vdv_m_s1_75_p95 <= "), "{text}");
            }
            None => assert!(*v <= bound, "design {i}: {v} > {bound} unflagged"),
        }
    }
    // Pareto: the shipped pothole search, smaller, its VDV objective bounded below the
    // unbounded front's largest value.
    let shrink = [
        ("size = 48", "size = 12"),
        ("population = 20", "population = 8"),
        ("generations = 10", "generations = 4"),
        ("duration_s = 20.0", "duration_s = 6.0"),
        ("preroll_s = 5.0", "preroll_s = 2.0"),
    ];
    let free = write_study(dir.path(), "front.toml", &study_text("pareto_pothole.toml", &shrink));
    let out = dir.path().join("front");
    assert_exit(&run(&free, &out, &["--no-plots"]), 0, "free front");
    let vdv = f64_col(&frame(&out.join("front.parquet")), "seat_vdv_m_s1_75_p95");
    let (lo, hi) = vdv
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    assert!(hi > lo, "a front with a spread: {vdv:?}");
    let limit = 0.5 * (lo + hi);
    let mut with = shrink.to_vec();
    let bound = format!(
        "min_feasible_share = 0.95\n\n[[constraints.bound]]\nquantity = \"seat_vdv_m_s1_75\"\nstatistic = \"p95\"\nmax = {limit}\n"
    );
    with.push((
        "min_feasible_share = 0.95          # a design must suit at least 95 % of the occupants",
        &bound,
    ));
    let bounded = write_study(
        dir.path(),
        "bounded_front.toml",
        &study_text("pareto_pothole.toml", &with),
    );
    let out = dir.path().join("bounded_front");
    assert_exit(&run(&bounded, &out, &["--no-plots"]), 0, "bounded front");
    let vdv = f64_col(&frame(&out.join("front.parquet")), "seat_vdv_m_s1_75_p95");
    assert!(!vdv.is_empty());
    assert!(vdv.iter().all(|v| *v <= limit), "front {vdv:?} beyond {limit}");
}

/// Limits that cannot apply are refused with the file, key and rule.
#[test]
fn limits_the_study_cannot_measure_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let population = shipped_study("population.toml");
    for (what, text, expected) in [
        (
            "lift-off without a signal",
            population.replace("[constraints]", "[constraints]\nmax_lift_off_s = 0.1"),
            "key `constraints.max_lift_off_s`: bounds what the time histories show, so the study needs a [signal]",
        ),
        (
            "a time-domain bound without a signal",
            population.clone() + "\n[[constraints.bound]]\nquantity = \"seat_vdv_m_s1_75\"\nmax = 3.0\n",
            "key `constraints.bound[0].quantity`: \"seat_vdv_m_s1_75\" is measured in time",
        ),
        (
            "an unknown quantity",
            population.clone() + "\n[[constraints.bound]]\nquantity = \"seat_vdv\"\nmax = 3.0\n",
            "key `constraints.bound[0].quantity`: unknown quantity \"seat_vdv\"",
        ),
        (
            "an unknown statistic",
            population.clone() + "\n[[constraints.bound]]\nquantity = \"seat_value\"\nstatistic = \"p99\"\nmax = 3.0\n",
            "key `constraints.bound[0].statistic`: unknown statistic \"p99\"",
        ),
        (
            "no max or min",
            population.clone() + "\n[[constraints.bound]]\nquantity = \"seat_value\"\n",
            "key `constraints.bound[0]`: needs max, min or both",
        ),
        (
            "min above max",
            population.clone() + "\n[[constraints.bound]]\nquantity = \"seat_value\"\nmin = 2.0\nmax = 1.0\n",
            "key `constraints.bound[0].max`: must be at least min (2)",
        ),
        (
            "a negative time limit",
            suspension_exposure("max_bottoming_s = -1.0"),
            "key `constraints.max_bottoming_s`",
        ),
    ] {
        let study = write_study(dir.path(), "bad.toml", &text);
        let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{what}: accepted");
        assert!(err.contains("bad.toml") && err.contains(expected), "{what}: {err}");
    }
}
