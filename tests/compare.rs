//! `seatopt compare` on committed results folders of one kind: compare.parquet's values and deltas
//! recomputed from the folders' own Parquet tables with polars, the report and figure, and the
//! refusal of folders of different kinds.

mod common;

use common::{assert_exit, bin, frame, root, shown};
use polars::prelude::*;
use std::path::{Path, PathBuf};

fn compare(dirs: &[&Path], out: &Path) -> std::process::Output {
    let mut c = bin();
    c.arg("compare");
    for d in dirs {
        c.arg(d);
    }
    c.args(["--out", out.to_str().unwrap()]).output().unwrap()
}

fn values(df: &DataFrame, column: &str) -> Vec<Option<f64>> {
    let c = df.column(column).unwrap().cast(&DataType::Float64).unwrap();
    c.f64().unwrap().iter().collect()
}

fn texts(df: &DataFrame, column: &str) -> Vec<String> {
    let c = df.column(column).unwrap().cast(&DataType::String).unwrap();
    c.str().unwrap().iter().map(|v| v.unwrap_or("").to_owned()).collect()
}

/// How the test labels a row of each kind's table and picks the reference row of the first folder.
struct Case {
    a: &'static str,
    b: &'static str,
    table: &'static str,
    /// The label of row `r` of a folder's table.
    label: fn(&DataFrame, usize) -> String,
    /// Whether equal labels pair rows for the deltas (else designs pair by their variables).
    by_label: bool,
    figure: &'static str,
}

fn check_case(case: &Case) {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (root().join("results").join(case.a), root().join("results").join(case.b));
    let out = tmp.path().join("cmp");
    let o = compare(&[&a, &b], &out);
    assert_exit(&o, 0, &format!("compare {} {}", case.a, case.b));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for f in ["compare.parquet", "report.html", "report.md", case.figure] {
        let p = out.join(f);
        assert!(p.is_file(), "{} missing; {}", p.display(), shown(&o));
        assert!(stdout.contains(&format!("wrote {}", p.display())), "{}", shown(&o));
    }
    let cmp = frame(&out.join("compare.parquet"));
    let tables: Vec<(PathBuf, DataFrame)> = [&a, &b]
        .iter()
        .map(|d| ((*d).clone(), frame(&d.join(case.table))))
        .collect();
    let rows: usize = tables.iter().map(|(_, t)| t.height()).sum();
    assert_eq!(cmp.height(), rows, "{}: one row per item", case.a);
    let first = &tables[0].1;
    let first_labels: Vec<String> = (0..first.height()).map(|r| (case.label)(first, r)).collect();
    let folder = texts(&cmp, "folder");
    let item = texts(&cmp, "item");
    let mut row = 0;
    let mut deltas_checked = 0;
    for (dir, t) in &tables {
        for r in 0..t.height() {
            let label = (case.label)(t, r);
            assert_eq!(folder[row], dir.display().to_string(), "row {row}: folder");
            assert_eq!(item[row], label, "row {row}: item");
            let reference = if case.by_label {
                first_labels.iter().position(|l| *l == label).unwrap_or(0)
            } else {
                nearest_design(&tables[0].1, t, r, &tables)
            };
            for (name, column) in t.get_column_names().iter().zip(t.columns()) {
                if !column.dtype().is_primitive_numeric() {
                    continue;
                }
                let name = name.as_str();
                let own = values(t, name)[r];
                assert_eq!(
                    values(&cmp, name)[row].map(f64::to_bits),
                    own.map(f64::to_bits),
                    "row {row} `{name}`: the folder's value"
                );
                let expected = first
                    .column(name)
                    .ok()
                    .and_then(|_| values(first, name)[reference])
                    .and_then(|rv| Some(own? - rv));
                let got = values(&cmp, &format!("{name}_delta"))[row];
                assert_eq!(
                    got.map(f64::to_bits),
                    expected.map(f64::to_bits),
                    "{}: row {row} ({label}) `{name}_delta`: {got:?} vs {expected:?}",
                    case.a
                );
                deltas_checked += usize::from(expected.is_some());
            }
            row += 1;
        }
    }
    assert!(
        deltas_checked > rows,
        "{}: only {deltas_checked} deltas had values",
        case.a
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<svg"), "the report inlines its figure");
}

/// The row of `first` whose design variables are nearest those of row `r` of `t`, each variable
/// scaled by its range over every folder's rows (recomputed here from the tables).
fn nearest_design(first: &DataFrame, t: &DataFrame, r: usize, tables: &[(PathBuf, DataFrame)]) -> usize {
    let variables: Vec<&str> = seatopt::study::design::VARIABLES
        .iter()
        .copied()
        .filter(|v| tables.iter().all(|(_, df)| df.column(v).is_ok()))
        .collect();
    let mut best = (0, f64::INFINITY);
    for rb in 0..first.height() {
        let mut d2 = 0.0;
        for v in &variables {
            let all: Vec<f64> = tables.iter().flat_map(|(_, df)| values(df, v)).flatten().collect();
            let range = all.iter().copied().fold(f64::MIN, f64::max) - all.iter().copied().fold(f64::MAX, f64::min);
            if let (Some(a), Some(b)) = (values(t, v)[r], values(first, v)[rb])
                && range > 0.0
            {
                d2 += ((a - b) / range).powi(2);
            }
        }
        if d2 < best.1 {
            best = (rb, d2);
        }
    }
    best.0
}

/// Designs pair by their values, not their numbers: the DOE against itself pairs every design with
/// itself ("exact design", distance 0, every delta 0), and `--match` pairs a renamed case.
#[test]
fn designs_pair_by_their_values_and_renamed_cases_by_match() {
    let tmp = tempfile::tempdir().unwrap();
    let doe = root().join("results/doe");
    let o = compare(&[&doe, &doe], &tmp.path().join("doe"));
    assert_exit(&o, 0, "doe vs doe");
    let cmp = frame(&tmp.path().join("doe/compare.parquet"));
    let (how, reference, item) = (
        texts(&cmp, "match"),
        texts(&cmp, "delta_reference"),
        texts(&cmp, "item"),
    );
    let n = cmp.height() / 2;
    assert_eq!(n, 27);
    for r in n..2 * n {
        assert_eq!(how[r], "exact design", "row {r}");
        assert!(
            reference[r].ends_with(&format!("| {}", item[r])),
            "row {r}: {}",
            reference[r]
        );
        assert_eq!(values(&cmp, "match_distance")[r], Some(0.0));
        assert_eq!(values(&cmp, "peak_apparent_mass_kg_p95_delta")[r], Some(0.0));
    }
    assert!(how[..n].iter().all(|h| h == "itself"));
    // A renamed case: iso_inputs' "rigid seat, EM6" against paper's "rigid seat".
    let (paper, iso) = (root().join("results/paper"), root().join("results/iso_inputs"));
    let out = tmp.path().join("renamed");
    let o = bin()
        .args([
            "compare",
            paper.to_str().unwrap(),
            iso.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--match", "rigid seat, EM6=rigid seat"])
        .output()
        .unwrap();
    assert_exit(&o, 0, "compare --match");
    let cmp = frame(&out.join("compare.parquet"));
    let (how, reference, item) = (
        texts(&cmp, "match"),
        texts(&cmp, "delta_reference"),
        texts(&cmp, "item"),
    );
    let r = item.iter().position(|i| i == "rigid seat, EM6").unwrap();
    assert_eq!(how[r], "label");
    assert!(reference[r].ends_with("| rigid seat"), "{}", reference[r]);
    let other = item.iter().position(|i| i == "foam cushion, EM6").unwrap();
    assert_eq!(how[other], "first row");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("paired with") && report.contains("rigid seat (label)"),
        "the report names the pairing"
    );
    // A malformed pairing is a usage error naming the rule.
    let o = bin()
        .args([
            "compare",
            paper.to_str().unwrap(),
            iso.to_str().unwrap(),
            "--match",
            "rigid seat",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("LATER=FIRST"),
        "{}",
        shown(&o)
    );
}

fn column_text(df: &DataFrame, column: &str, r: usize) -> String {
    texts(df, column)[r].clone()
}

#[test]
fn evaluate_folders_side_by_side() {
    check_case(&Case {
        a: "paper",
        b: "iso_inputs",
        table: "summary.parquet",
        label: |df, r| column_text(df, "case", r),
        by_label: true,
        figure: "figures/apparent_mass.svg",
    });
}

#[test]
fn monte_carlo_folders_side_by_side() {
    check_case(&Case {
        a: "population",
        b: "doe",
        table: "designs.parquet",
        label: |df, r| column_text(df, "design", r),
        by_label: false,
        figure: "figures/statistics.svg",
    });
}

#[test]
fn pareto_folders_side_by_side() {
    check_case(&Case {
        a: "pareto",
        b: "pareto_pothole",
        table: "front.parquet",
        label: |df, r| format!("design {}", column_text(df, "design_id", r)),
        by_label: false,
        figure: "figures/fronts.svg",
    });
}

#[test]
fn the_same_case_in_the_first_folder_is_the_reference() {
    // paper vs paper: every delta of every numeric column is exactly zero (or null).
    let tmp = tempfile::tempdir().unwrap();
    let paper = root().join("results/paper");
    let o = compare(&[&paper, &paper], &tmp.path().join("same"));
    assert_exit(&o, 0, "paper vs paper");
    let cmp = frame(&tmp.path().join("same/compare.parquet"));
    let mut seen = 0;
    for c in cmp.get_column_names() {
        if c.ends_with("_delta") {
            for v in values(&cmp, c).into_iter().flatten() {
                assert_eq!(v, 0.0, "{c}");
                seen += 1;
            }
        }
    }
    assert!(seen > 20, "{seen} deltas");
}

#[test]
fn folders_of_different_kinds_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("mixed");
    let (paper, population) = (root().join("results/paper"), root().join("results/population"));
    let o = compare(&[&paper, &population], &out);
    assert_exit(&o, 1, "evaluate vs monte-carlo");
    let err = String::from_utf8_lossy(&o.stderr);
    for needle in ["results/paper", "evaluate", "results/population", "monte-carlo"] {
        assert!(err.contains(needle), "the refusal names {needle}: {}", shown(&o));
    }
    assert!(!out.exists(), "nothing written for a refused comparison");
    // One folder is a usage error.
    let o = bin().args(["compare", paper.to_str().unwrap()]).output().unwrap();
    assert_exit(&o, 64, "a single folder");
}

/// Two pareto folders of one search space are compared by the hypervolume of their fronts
/// against one reference point (each objective's worst front value plus a tenth of its range):
/// recomputed here in two dimensions by summing the dominated rectangles.
#[test]
fn pareto_fronts_compare_by_a_common_reference_hypervolume() {
    let tmp = tempfile::tempdir().unwrap();
    let text = common::study_text(
        "pareto_pothole.toml",
        &[
            ("size = 48", "size = 8"),
            ("population = 20", "population = 8"),
            ("generations = 10", "generations = 2"),
            ("duration_s = 20.0", "duration_s = 5.0"),
            ("preroll_s = 5.0", "preroll_s = 1.0"),
        ],
    );
    let study = common::write_study(tmp.path(), "short.toml", &text);
    let short = tmp.path().join("short");
    assert_exit(
        &common::run(&study, &short, &["--no-plots", "--quiet"]),
        0,
        "short search",
    );
    let full = root().join("results/pareto_pothole");
    let out = tmp.path().join("cmp");
    assert_exit(&compare(&[&full, &short], &out), 0, "compare fronts");
    let objectives = ["seat_vdv_m_s1_75_p95", "foam_mass_kg"];
    let fronts: Vec<Vec<(f64, f64)>> = [&full, &short]
        .iter()
        .map(|d| {
            let f = frame(&d.join("front.parquet"));
            let violation = values(&f, "violation");
            let (x, y) = (values(&f, objectives[0]), values(&f, objectives[1]));
            (0..f.height())
                .filter(|&r| violation[r].is_none_or(|v| v <= 0.0))
                .map(|r| (x[r].unwrap(), y[r].unwrap()))
                .collect()
        })
        .collect();
    let all: Vec<(f64, f64)> = fronts.iter().flatten().copied().collect();
    let reference = |k: usize| {
        let v: Vec<f64> = all.iter().map(|p| if k == 0 { p.0 } else { p.1 }).collect();
        let (lo, hi) = (
            v.iter().copied().fold(f64::MAX, f64::min),
            v.iter().copied().fold(f64::MIN, f64::max),
        );
        hi + 0.1 * (hi - lo)
    };
    let (rx, ry) = (reference(0), reference(1));
    // The staircase of a front (both objectives minimised): sweep in the first objective, the
    // area between each point and the next under the best second objective so far.
    let hv = |points: &[(f64, f64)]| {
        let mut p = points.to_vec();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut xs: Vec<f64> = p.iter().map(|q| q.0).collect();
        xs.push(rx);
        let (mut area, mut best_y) = (0.0, ry);
        for i in 0..p.len() {
            best_y = best_y.min(p[i].1);
            area += (xs[i + 1] - xs[i]) * (ry - best_y);
        }
        area
    };
    let expected = [hv(&fronts[0]), hv(&fronts[1])];
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("common-reference hypervolume"), "{report}");
    for (dir, h) in [&full, &short].iter().zip(expected) {
        let line = report
            .lines()
            .find(|l| {
                // Markdown escapes the underscores of a path.
                let shown = dir.display().to_string().replace('_', "\\_");
                l.starts_with(&format!("| {shown} |")) && l.matches('|').count() == 4
            })
            .unwrap_or_else(|| panic!("no hypervolume row for {}: {report}", dir.display()));
        let cell: f64 = line.split('|').nth(2).unwrap().trim().parse().unwrap();
        assert!((cell / h - 1.0).abs() < 1e-3, "{}: {cell} vs {h}", dir.display());
    }
}
