//! Flags a program can read and values a person mistyped, through the CLI on the shipped studies:
//! `reason_code` and `clamped` per sample, `clamped` / `clamped_share` per design (and in the
//! summary), plausibility warnings naming the key and the likely unit slip, refusal of impossible
//! values, and `check`'s trial of the first occupants.

mod common;

use common::*;

const CODES: [&str; 11] = [
    "body_invalid",
    "stress_outside_curve",
    "outside_table",
    "foam_invalid",
    "amplitude_not_converged",
    "system_invalid",
    "time_domain_failed",
    "non_finite_response",
    "pre_strain_above_max",
    "static_deflection_above_max",
    "strain_amplitude_above_max",
];

/// The shipped foam's table before it was widened: model.md §4 (pre-strain 0.3–0.5, amplitude
/// 0.02–0.10) and the constructed rows at 0.005, so that the population's heavier occupants
/// leave it.
const NARROW_TABLE: &str = r#"dynamic = [
    { pre_strain = 0.3, strain_amplitude = 0.005, k_pa = 32000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 12500.0, c2_pa_s_alpha = 3750.0 },
    { pre_strain = 0.4, strain_amplitude = 0.005, k_pa = 40500.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 14500.0, c2_pa_s_alpha = 4350.0 },
    { pre_strain = 0.5, strain_amplitude = 0.005, k_pa = 55000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 18500.0, c2_pa_s_alpha = 5350.0 },
    { pre_strain = 0.3, strain_amplitude = 0.02, k_pa = 30000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 12000.0, c2_pa_s_alpha = 3600.0 },
    { pre_strain = 0.3, strain_amplitude = 0.06, k_pa = 25000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 11000.0, c2_pa_s_alpha = 3300.0 },
    { pre_strain = 0.3, strain_amplitude = 0.10, k_pa = 22000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 10000.0, c2_pa_s_alpha = 3100.0 },
    { pre_strain = 0.4, strain_amplitude = 0.02, k_pa = 38000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 14000.0, c2_pa_s_alpha = 4200.0 },
    { pre_strain = 0.4, strain_amplitude = 0.06, k_pa = 32000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 13000.0, c2_pa_s_alpha = 3900.0 },
    { pre_strain = 0.4, strain_amplitude = 0.10, k_pa = 28000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 12000.0, c2_pa_s_alpha = 3700.0 },
    { pre_strain = 0.5, strain_amplitude = 0.02, k_pa = 52000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 18000.0, c2_pa_s_alpha = 5200.0 },
    { pre_strain = 0.5, strain_amplitude = 0.06, k_pa = 45000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 17000.0, c2_pa_s_alpha = 4900.0 },
    { pre_strain = 0.5, strain_amplitude = 0.10, k_pa = 40000.0, alpha = 0.40, b_s_alpha = 0.020, c1_pa = 16000.0, c2_pa_s_alpha = 4603.0 },
]"#;

/// `studies/<name>` with the narrow table, `policy` (a whole `outside_table = ..` line, or "")
/// and `extra` replacements.
fn narrow_study(name: &str, policy: &str, extra: &[(&str, &str)]) -> String {
    let foam = format!("foams/pu40.toml\"\n{policy}\n{NARROW_TABLE}");
    let mut replacements = vec![("foams/pu40.toml\"", foam.as_str())];
    replacements.extend_from_slice(extra);
    study_text(name, &replacements)
}

#[test]
fn samples_carry_reason_codes_and_clamped_flags_and_designs_their_share() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(
        dir.path(),
        "p.toml",
        &narrow_study(
            "population.toml",
            "outside_table = \"clamp\"",
            &[("size = 2000", "size = 600")],
        ),
    );
    let out = dir.path().join("out");
    let o = run(&study, &out, &["--no-plots"]);
    assert_exit(&o, 0, "population run");
    let samples = frame(&out.join("samples.parquet"));
    let status = samples.column("status").unwrap().str().unwrap().clone();
    let reason = samples.column("reason").unwrap().str().unwrap().clone();
    let code = samples.column("reason_code").unwrap().str().unwrap().clone();
    let clamped = samples.column("clamped").unwrap().bool().unwrap().clone();
    let pre_strain = samples.column("pre_strain").unwrap().f64().unwrap().clone();
    let (mut infeasible_clamped, mut n_clamped) = (0, 0);
    for i in 0..samples.height() {
        let (st, why, c, cl) = (
            status.get(i).unwrap(),
            reason.get(i),
            code.get(i),
            clamped.get(i).unwrap(),
        );
        match st {
            "ok" => assert_eq!(c, None, "row {i}: a feasible sample has no reason code"),
            _ => {
                let c = c.unwrap_or_else(|| panic!("row {i}: {st} without a reason_code ({why:?})"));
                for part in c.split('+') {
                    assert!(CODES.contains(&part), "row {i}: unknown code {part}");
                }
            }
        }
        // The population study's table ends at pre-strain 0.5 and clamps beyond: the flag is
        // the operating point's, whatever the status, and the text says it too.
        let beyond = pre_strain.get(i).unwrap() > 0.5;
        if st != "failed" {
            assert!(cl || !beyond, "row {i}: pre-strain beyond the table but not clamped");
        }
        if cl {
            n_clamped += 1;
            assert!(why.is_some_and(|w| w.contains("clamped:")), "row {i}: {why:?}");
            if st == "infeasible" {
                infeasible_clamped += 1;
            }
        }
        if c.is_some_and(|c| c.contains("pre_strain_above_max")) {
            assert!(why.unwrap().contains("> max_pre_strain"), "row {i}: {why:?}");
        }
    }
    assert!(
        n_clamped > 0 && infeasible_clamped > 0,
        "the population has clamped samples, some infeasible"
    );

    let designs = frame(&out.join("designs.parquet"));
    let count = designs.column("clamped").unwrap().u64().unwrap().get(0).unwrap();
    let share = designs.column("clamped_share").unwrap().f64().unwrap().get(0).unwrap();
    assert_eq!(count, n_clamped as u64);
    assert!((share - n_clamped as f64 / samples.height() as f64).abs() < 1e-15);
    let top = designs
        .column("top_reason")
        .unwrap()
        .str()
        .unwrap()
        .get(0)
        .unwrap()
        .to_owned();
    assert!(
        top.starts_with("pre-strain above max_pre_strain ("),
        "whole phrases, not cut at a number: {top}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(&format!("clamped to the foam table's edge: {n_clamped} of 600 samples")),
        "{stdout}"
    );
}

/// Under the default policy the same occupants are continued, not clamped: `extrapolated` marks
/// exactly the samples past the table (pre-strain outside 0.3–0.5), `table_distance` is 0 inside
/// and the distance past the edge over the axis's span (0.2) outside, the design counts them in `extrapolated_share`, and the
/// summary says so. Their constants are stiffer than the clamped edge's (densification).
#[test]
fn extrapolated_samples_are_flagged_with_their_distance() {
    let dir = tempfile::tempdir().unwrap();
    let text = narrow_study("population.toml", "", &[("size = 2000", "size = 400")]);
    assert!(!text.contains("outside_table"));
    let study = write_study(dir.path(), "x.toml", &text);
    let o = run(&study, &dir.path().join("x"), &["--no-plots"]);
    assert_exit(&o, 0, "population run, extrapolated");
    let clamp = write_study(
        dir.path(),
        "c.toml",
        &narrow_study(
            "population.toml",
            "outside_table = \"clamp\"",
            &[("size = 2000", "size = 400")],
        ),
    );
    assert_exit(
        &run(&clamp, &dir.path().join("c"), &["--no-plots"]),
        0,
        "population run, clamped",
    );
    let x = frame(&dir.path().join("x/samples.parquet"));
    let c = frame(&dir.path().join("c/samples.parquet"));
    let f = |df: &polars::prelude::DataFrame, name: &str| -> Vec<Option<f64>> {
        df.column(name).unwrap().f64().unwrap().iter().collect()
    };
    let flag = x.column("extrapolated").unwrap().bool().unwrap().clone();
    let (pre, distance, k_x, k_c) = (
        f(&x, "pre_strain"),
        f(&x, "table_distance"),
        f(&x, "k_pa"),
        f(&c, "k_pa"),
    );
    let status = x.column("status").unwrap().str().unwrap().clone();
    let mut n = 0u64;
    for i in 0..x.height() {
        let Some(e) = pre[i] else { continue };
        if status.get(i) == Some("failed") || !e.is_finite() {
            continue;
        }
        let beyond = !(0.3..=0.5).contains(&e);
        assert_eq!(flag.get(i), Some(beyond), "row {i}: pre-strain {e}");
        let d = distance[i].unwrap();
        if beyond {
            n += 1;
            let past = if e > 0.5 { e - 0.5 } else { 0.3 - e };
            assert!((d - past / 0.2).abs() < 1e-12, "row {i}: distance {d} at {e}");
            if e > 0.5 {
                assert!(
                    k_x[i].unwrap() > k_c[i].unwrap(),
                    "row {i}: continued k not above the edge's"
                );
            }
        } else {
            assert_eq!(d, 0.0, "row {i}");
            // The same law inside; the "auto" amplitude iteration starts from the design's median
            // occupant, whose converged amplitude differs by its tolerance (1e-6) between policies.
            let (a, b) = (k_x[i].unwrap(), k_c[i].unwrap());
            assert!(
                (a - b).abs() <= 1e-5 * b,
                "row {i}: inside the table both policies agree: {a} vs {b}"
            );
        }
    }
    assert!(n > 0, "the population has samples past the table");
    let designs = frame(&dir.path().join("x/designs.parquet"));
    let count = designs.column("extrapolated").unwrap().u64().unwrap().get(0).unwrap();
    let share = designs
        .column("extrapolated_share")
        .unwrap()
        .f64()
        .unwrap()
        .get(0)
        .unwrap();
    assert_eq!(count, n);
    assert!((share - n as f64 / 400.0).abs() < 1e-15);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(&format!("outside the foam table: {n} of 400 samples")),
        "{stdout}"
    );
}

/// `[constraints] max_extrapolated_share` keeps a pareto front to designs the data support: on the
/// narrow table the unbounded front has members with more than 30 % of the occupants outside it,
/// the bounded one none; a monte-carlo design that breaks a bound is named in the summary.
#[test]
fn max_extrapolated_share_bounds_the_front() {
    let dir = tempfile::tempdir().unwrap();
    let front_shares = |name: &str, bound: &str| -> Vec<f64> {
        let text = narrow_study(
            "pareto.toml",
            "",
            &[
                (
                    "min_feasible_share = 0.95",
                    &format!("min_feasible_share = 0.95\n{bound}"),
                ),
                ("size = 200", "size = 60"),
            ],
        );
        let study = write_study(dir.path(), &format!("{name}.toml"), &text);
        let o = run(&study, &dir.path().join(name), &["--no-plots"]);
        assert_exit(&o, 0, name);
        frame(&dir.path().join(name).join("front.parquet"))
            .column("extrapolated_share")
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect()
    };
    let free = front_shares("free", "");
    assert!(free.iter().any(|s| *s > 0.3), "{free:?}");
    let bounded = front_shares("bounded", "max_extrapolated_share = 0.3");
    assert!(!bounded.is_empty() && bounded.iter().all(|s| *s <= 0.3), "{bounded:?}");

    let text = narrow_study(
        "population.toml",
        "",
        &[
            ("size = 2000", "size = 200"),
            (
                "max_pre_strain = 0.55",
                "max_pre_strain = 0.55\nmax_extrapolated_share = 0.01",
            ),
        ],
    );
    let study = write_study(dir.path(), "m.toml", &text);
    let o = run(&study, &dir.path().join("m"), &["--no-plots"]);
    assert_exit(&o, 0, "monte-carlo with a share bound");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("breaks max_extrapolated_share 0.01"), "{stdout}");
}

#[test]
fn unit_slips_warn_and_impossible_values_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    // 0.8 m: a thick seat is implausible but possible: a warning in check and run.
    let text = study_text(
        "population.toml",
        &[
            ("size = 2000", "size = 50"),
            ("thickness_m = 0.100", "thickness_m = 0.8"),
        ],
    );
    let study = write_study(dir.path(), "thick.toml", &text);
    let line = text.lines().position(|l| l == "thickness_m = 0.8").unwrap() + 1;
    let expected = format!("thick.toml:{line}: key `seat.thickness_m`: 0.8 m is implausible for a cushion thickness");
    let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
    assert_exit(&o, 0, "check of a thick seat");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("warning: ") && out.contains(&expected) && out.contains("in mm?"),
        "{out}"
    );
    let o = run(&study, &dir.path().join("thick"), &["--no-plots"]);
    assert_exit(&o, 0, "run of a thick seat");
    assert!(String::from_utf8_lossy(&o.stderr).contains(&expected), "{}", shown(&o));

    // 80 m: thickness typed in mm. Refused, naming the slip, before anything runs.
    let text = study_text("population.toml", &[("thickness_m = 0.100", "thickness_m = 80")]);
    let study = write_study(dir.path(), "mm.toml", &text);
    for cmd in ["check", "run"] {
        let o = bin()
            .args([cmd, study.to_str().unwrap()])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(!o.status.success(), "{cmd}: {}", shown(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("key `seat.thickness_m`: 80 m is not a cushion thickness any seat can have")
                && err.contains("in mm?"),
            "{cmd}: {err}"
        );
    }
    assert!(
        !dir.path().join("results").exists(),
        "nothing written for a refused study"
    );

    // A static curve in kPa: a warning on the included foam's key.
    let foam = std::fs::read_to_string(root().join("studies/foams/pu40.toml"))
        .unwrap()
        .replace(
            "stress_pa = [0.0, 1500.0, 2300.0, 3000.0, 3600.0, 4300.0, 5500.0, 8000.0, 13000.0, 26000.0]",
            "stress_pa = [0.0, 1.5, 2.3, 3.0, 3.6, 4.3, 5.5, 8.0, 13.0, 26.0]",
        );
    std::fs::write(dir.path().join("kpa.toml"), &foam).unwrap();
    let text = shipped_study("paper.toml").replace(
        &format!("from = \"{}/foams/pu40.toml\"", root().join("studies").display()),
        "from = \"kpa.toml\"",
    );
    let study = write_study(dir.path(), "kpa_study.toml", &text);
    let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
    let all = shown(&o);
    assert!(
        all.contains("kpa.toml:") && all.contains("key `foam.static_curve.stress_pa`") && all.contains("kPa"),
        "{all}"
    );
}

#[test]
fn check_reports_what_the_first_occupants_would_meet() {
    let o = bin()
        .args(["check", "studies/population.toml"])
        .current_dir(root())
        .output()
        .unwrap();
    assert_exit(&o, 0, "check population");
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out
        .lines()
        .find(|l| l.trim_start().starts_with("design 0:") && l.contains("feasible,"))
        .unwrap_or_else(|| panic!("no trial line: {out}"));
    assert!(out.contains("trial of the first 200 occupants"), "{out}");
    // "design 0: F feasible, I infeasible, X failed, C clamped ..." adds up to 200.
    let numbers: Vec<u64> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(numbers[1] + numbers[2] + numbers[3], 200, "{line}");
    // The same split as a run of those 200 occupants.
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(
        dir.path(),
        "p.toml",
        &study_text("population.toml", &[("size = 2000", "size = 200")]),
    );
    let r = run(&study, &dir.path().join("out"), &["--no-plots", "--quiet"]);
    assert_exit(&r, 0, "run of 200");
    let designs = frame(&dir.path().join("out/designs.parquet"));
    let feasible = designs.column("feasible").unwrap().u64().unwrap().get(0).unwrap();
    assert_eq!(numbers[1], feasible, "{line}");
}

/// The committed results of every shipped population study rest on the foam's table: no design of
/// a monte-carlo study and no member of a pareto front has more than 5 % of its occupants outside
/// it (continued or clamped), and at most 5 % of a sensitivity study's rows.
#[test]
fn committed_population_results_rest_on_the_foam_table() {
    let results = root().join("results");
    let mut checked = 0;
    for entry in std::fs::read_dir(&results).unwrap() {
        let dir = entry.unwrap().path();
        for table in ["designs.parquet", "front.parquet"] {
            let path = dir.join(table);
            if !path.exists() {
                continue;
            }
            let df = frame(&path);
            for column in ["extrapolated_share", "clamped_share"] {
                let shares = df
                    .column(column)
                    .unwrap_or_else(|_| panic!("{}: no {column}", path.display()));
                for (i, s) in shares.f64().unwrap().into_no_null_iter().enumerate() {
                    assert!(s <= 0.05, "{} row {i}: {column} {s}", path.display());
                }
            }
            checked += 1;
        }
        let sobol = dir.join("sobol.parquet");
        if sobol.exists() {
            let df = frame(&sobol);
            let rows = |c: &str| df.column(c).unwrap().u64().unwrap().get(0).unwrap();
            let outside = rows("rows_outside_table") + rows("rows_clamped");
            // studies/sensitivity.toml: 1024 base samples × (12 inputs + 2) rows.
            assert!(
                outside * 20 <= 1024 * 14,
                "{}: {outside} rows outside the table",
                sobol.display()
            );
            checked += 1;
        }
    }
    assert!(
        checked >= 7,
        "every shipped population study's table was found ({checked})"
    );
}
