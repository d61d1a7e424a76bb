//! The explorable report, driven the way a person uses it: headless Chromium through the DevTools
//! protocol (`tests/devtools`), with real mouse events at the pixels where the elements are drawn.
//!
//! Each test copies a committed results folder, runs `seatopt plot` on the copy (so the report is
//! the one this build writes), opens its `report.html` and checks what the page shows against the
//! Parquet files, read here with polars:
//! - pareto: hovering a point shows its design and objective values (those of front.parquet);
//!   clicking pins it into the comparison table, clicking again unpins; a drawn rectangle selects
//!   the points inside it and dims the others in both the scatter and the parallel coordinates;
//!   changing an axis moves the points;
//! - monte-carlo DOE: every design is in the selector, the default is the two best and two worst by
//!   p95 peak apparent mass (designs.parquet), ticking a design draws its histogram;
//! - sensitivity: clicking a column header sorts the Sobol' table;
//! - evaluate: switching a case off hides its curve in every chart.
//!
//! Needs Debian's `chromium` (`.ci/run` installs it). Without it the tests say so loudly, and
//! fail when `SEATOPT_REQUIRE_BROWSER=1` (as `.ci/run` sets).

mod devtools;

use devtools::Browser;
use polars::prelude::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn browser_program() -> Option<&'static str> {
    let found = ["chromium", "chromium-browser", "google-chrome"].into_iter().find(|b| {
        Command::new(b)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    });
    if found.is_none() {
        let msg = "CHROMIUM NOT FOUND: the explorable report was NOT driven in a browser (apt-get install chromium)";
        assert!(std::env::var("SEATOPT_REQUIRE_BROWSER").is_err(), "{msg}");
        eprintln!("\n######## {msg} ########\n");
    }
    found
}

/// A copy of `results/<name>` (its Parquet files, run record and the input files stored under
/// `inputs/`) with figures and report written by this build's `seatopt plot`.
fn replotted(name: &str, into: &Path) -> PathBuf {
    fn copy_tree(from: &Path, to: &Path) {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                copy_tree(&p, &to.join(e.file_name()));
            } else {
                std::fs::copy(&p, to.join(e.file_name())).unwrap();
            }
        }
    }
    let dir = into.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let source = root().join("results").join(name);
    for e in std::fs::read_dir(&source).unwrap().flatten() {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "parquet" || x == "json") {
            std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
        }
    }
    if source.join("inputs").is_dir() {
        copy_tree(&source.join("inputs"), &dir.join("inputs"));
    }
    let o = Command::new(env!("CARGO_BIN_EXE_seatopt"))
        .args(["plot", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir
}

fn open(program: &str, dir: &Path) -> Browser {
    let url = format!("file://{}", dir.join("report.html").display());
    let mut b = Browser::launch(program, dir, &url, 1280, 1000).unwrap();
    b.wait_for(
        "document.body.getAttribute('data-explorer') === 'ready'",
        Duration::from_secs(10),
    )
    .unwrap();
    let errors = b
        .eval("Array.from(document.querySelectorAll('[data-error]')).map(e => e.getAttribute('data-error'))")
        .unwrap();
    assert_eq!(errors, serde_json::json!([]), "views that failed to draw");
    b
}

fn num(b: &mut Browser, js: &str) -> f64 {
    b.eval(js)
        .unwrap()
        .as_f64()
        .unwrap_or_else(|| panic!("{js} is not a number"))
}

fn text(b: &mut Browser, js: &str) -> String {
    b.eval(js).unwrap().as_str().unwrap_or_default().to_owned()
}

fn frame(path: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(path).unwrap()).finish().unwrap()
}

fn f64_column(df: &DataFrame, name: &str) -> Vec<f64> {
    let c = df.column(name).unwrap().cast(&DataType::Float64).unwrap();
    c.f64().unwrap().iter().map(|v| v.unwrap_or(f64::NAN)).collect()
}

/// The number after `label: ` in a tooltip's lines.
fn value_after(tooltip: &str, label: &str) -> f64 {
    let at = tooltip
        .find(&format!("{label}: "))
        .unwrap_or_else(|| panic!("no `{label}` in the tooltip {tooltip:?}"));
    let rest = &tooltip[at + label.len() + 2..];
    let end = rest.find('\n').unwrap_or(rest.len());
    rest[..end].trim().parse().unwrap()
}

#[test]
fn pareto_front_hover_pin_brush_and_axes() {
    let Some(program) = browser_program() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let dir = replotted("pareto", tmp.path());
    let front = frame(&dir.join("front.parquet"));
    let ids = f64_column(&front, "design_id");
    let p95 = f64_column(&front, "peak_apparent_mass_kg_p95");
    let mut b = open(program, &dir);

    let points = num(&mut b, "document.querySelectorAll('svg.scatter circle.pt').length") as usize;
    assert_eq!(points, front.height(), "one point per design of the front");
    let lines = num(
        &mut b,
        "document.querySelectorAll('svg.parallel polyline.pc-line').length",
    ) as usize;
    assert_eq!(lines, front.height(), "one line per design in the parallel coordinates");

    // Hover: the tooltip names the design and its p95 |M| as front.parquet has it. The point is
    // one that no other is drawn over (the topmost element at its centre).
    let top_index = |b: &mut Browser, skip: i64| -> i64 {
        num(
            b,
            &format!(
                "Array.from(document.querySelectorAll('svg.scatter circle.pt')).findIndex((c, i) => {{ \
                 if (i === {skip}) return false; c.scrollIntoView({{block: 'center'}}); \
                 const r = c.getBoundingClientRect(); \
                 return document.elementFromPoint((r.left + r.right) / 2, (r.top + r.bottom) / 2) === c; }})"
            ),
        ) as i64
    };
    let i0 = top_index(&mut b, -1);
    assert!(i0 >= 0, "every point is covered by another");
    let first = format!("svg.scatter circle.pt[data-i=\"{i0}\"]");
    let first = first.as_str();
    let (x, y) = b.centre_of(first).unwrap();
    b.hover(x, y).unwrap();
    b.wait_for(
        "(() => { const t = document.querySelector('.seatopt-tooltip'); return t && !t.hidden; })()",
        Duration::from_secs(5),
    )
    .unwrap();
    let tip = text(
        &mut b,
        "Array.from(document.querySelector('.seatopt-tooltip').children).map(e => e.textContent).join('\\n')",
    );
    let design = text(
        &mut b,
        &format!("document.querySelector('{first}').getAttribute('data-design')"),
    );
    assert!(tip.starts_with(&design), "tooltip {tip:?} does not name {design}");
    let id: f64 = design.trim_start_matches("design ").parse().unwrap();
    let row = ids
        .iter()
        .position(|&v| v == id)
        .expect("the hovered design is on the front");
    let shown = value_after(&tip, "p95 peak apparent mass (kg)");
    assert!(
        (shown - p95[row]).abs() <= 5e-4 * p95[row].abs(),
        "tooltip shows {shown}, front.parquet has {}",
        p95[row]
    );
    // Leaving the point hides the tooltip.
    b.hover(5.0, 5.0).unwrap();
    assert_eq!(
        b.eval("document.querySelector('.seatopt-tooltip').hidden").unwrap(),
        serde_json::json!(true)
    );

    // Click pins, a second design adds a row, clicking the first again unpins it.
    let pinned_ids =
        "Array.from(document.querySelectorAll('table.pinned tbody tr:not(.empty)')).map(r => r.cells[0].textContent)";
    b.click(x, y).unwrap();
    assert_eq!(b.eval(pinned_ids).unwrap(), serde_json::json!([design]));
    let i1 = top_index(&mut b, i0);
    let other = format!("svg.scatter circle.pt[data-i=\"{i1}\"]");
    let other = other.as_str();
    let other_design = text(
        &mut b,
        &format!("document.querySelector('{other}').getAttribute('data-design')"),
    );
    let (x1, y1) = b.centre_of(other).unwrap();
    b.click(x1, y1).unwrap();
    assert_eq!(b.eval(pinned_ids).unwrap(), serde_json::json!([design, other_design]));
    assert_eq!(
        num(
            &mut b,
            "document.querySelectorAll('svg.parallel polyline.pc-line.pinned').length"
        ),
        2.0
    );
    let (x, y) = b.centre_of(first).unwrap();
    b.click(x, y).unwrap();
    assert_eq!(b.eval(pinned_ids).unwrap(), serde_json::json!([other_design]));

    // Brush: a rectangle over the left half of the plot area selects the points inside it.
    let area = b
        .eval(
            "(() => { const r = document.querySelector('svg.scatter rect.plot-area').getBoundingClientRect(); \
             return [r.left, r.top, r.right, r.bottom]; })()",
        )
        .unwrap();
    let a: Vec<f64> = area.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let (left, top, right, bottom) = (a[0], a[1], a[2], a[3]);
    let mid = (left + right) / 2.0;
    b.drag(left + 2.0, top + 2.0, mid, bottom - 2.0).unwrap();
    let inside = num(
        &mut b,
        &format!(
            "Array.from(document.querySelectorAll('svg.scatter circle.pt')).filter(c => {{ \
             const r = c.getBoundingClientRect(); return (r.left + r.right) / 2 <= {mid}; }}).length"
        ),
    ) as usize;
    assert!(
        inside > 0 && inside < points,
        "{inside} of {points} points left of the middle"
    );
    let count = text(&mut b, "document.querySelector('.selection-count').textContent");
    assert_eq!(count, format!("{inside} of {points} designs selected"));
    let dimmed = num(
        &mut b,
        "document.querySelectorAll('svg.scatter circle.pt.dimmed').length",
    ) as usize;
    assert_eq!(dimmed, points - inside);
    let dimmed_lines = num(
        &mut b,
        "document.querySelectorAll('svg.parallel polyline.pc-line.dimmed').length",
    ) as usize;
    assert_eq!(dimmed_lines, points - inside);
    // The clear button shows every design again.
    let (cx, cy) = b.centre_of("button.clear-selection").unwrap();
    b.click(cx, cy).unwrap();
    assert_eq!(
        text(&mut b, "document.querySelector('.selection-count').textContent"),
        format!("all {points} designs")
    );

    // Another field on the x axis moves the points.
    let before = text(&mut b, &format!("document.querySelector('{other}').getAttribute('cx')"));
    b.eval(
        "(() => { const s = document.querySelector('select.axis-x'); s.value = '0'; \
         s.dispatchEvent(new Event('change')); })()",
    )
    .unwrap();
    let after = text(&mut b, &format!("document.querySelector('{other}').getAttribute('cx')"));
    assert_ne!(before, after, "changing the x axis did not move the point");
    let x_title = text(
        &mut b,
        "document.querySelector('svg.scatter text.axis-title').textContent",
    );
    assert_eq!(x_title, "thickness (mm)");
}

#[test]
fn every_design_of_a_doe_is_selectable_and_draws_its_histogram() {
    let Some(program) = browser_program() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let dir = replotted("doe", tmp.path());
    let designs = frame(&dir.join("designs.parquet"));
    let p95 = f64_column(&designs, "peak_apparent_mass_kg_p95");
    let names: Vec<String> = designs
        .column("design")
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|v| v.unwrap().to_owned())
        .collect();
    assert!(names.len() > 4, "the DOE has more designs than the default shows");
    let mut order: Vec<usize> = (0..p95.len()).filter(|&i| p95[i].is_finite()).collect();
    order.sort_by(|&a, &b| p95[a].total_cmp(&p95[b]));
    let mut expected: Vec<String> = [0, 1, order.len() - 2, order.len() - 1]
        .iter()
        .map(|&k| names[order[k]].clone())
        .collect();
    expected.sort();

    let mut b = open(program, &dir);
    let boxes = num(&mut b, "document.querySelectorAll('input.design-toggle').length") as usize;
    assert_eq!(boxes, names.len(), "every design is in the selector");
    let checked = |b: &mut Browser| -> Vec<String> {
        let v = b
            .eval(
                "Array.from(document.querySelectorAll('input.design-toggle')).filter(i => i.checked)\
                 .map(i => i.getAttribute('data-design'))",
            )
            .unwrap();
        let mut v: Vec<String> = v
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(
        checked(&mut b),
        expected,
        "the default is the two best and two worst by p95 |M|"
    );
    let note = text(&mut b, "document.querySelector('.explore .note').textContent");
    assert!(
        note.contains(&format!("Showing 4 of {} designs", names.len())) && note.contains("lowest"),
        "{note}"
    );
    assert_eq!(
        num(
            &mut b,
            "document.querySelectorAll('svg.histogram polyline.hist').length"
        ),
        4.0
    );

    // Tick a design that is not shown: its histogram appears.
    let extra = names.iter().find(|n| !expected.contains(n)).unwrap().clone();
    let (x, y) = b
        .centre_of(&format!("input.design-toggle[data-design=\"{extra}\"]"))
        .unwrap();
    b.click(x, y).unwrap();
    assert_eq!(
        num(
            &mut b,
            "document.querySelectorAll('svg.histogram polyline.hist').length"
        ),
        5.0
    );
    assert_eq!(
        num(
            &mut b,
            &format!("document.querySelectorAll('svg.histogram polyline.hist[data-design=\"{extra}\"]').length")
        ),
        1.0
    );
    let note = text(&mut b, "document.querySelector('.explore .note').textContent");
    assert!(note.contains(&format!("Showing 5 of {}", names.len())), "{note}");
    // "none" empties the chart, "best and worst" restores the default.
    let (x, y) = b.centre_of("button.none").unwrap();
    b.click(x, y).unwrap();
    assert_eq!(
        num(
            &mut b,
            "document.querySelectorAll('svg.histogram polyline.hist').length"
        ),
        0.0
    );
    let (x, y) = b.centre_of("button.best-worst").unwrap();
    b.click(x, y).unwrap();
    assert_eq!(checked(&mut b), expected);
}

#[test]
fn sensitivity_indices_sort_by_a_click_on_the_header() {
    let Some(program) = browser_program() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let dir = replotted("sensitivity", tmp.path());
    let mut b = open(program, &dir);
    // The Sobol' table: the first data table after its heading; sort by its first numeric column.
    let table = "Array.from(document.querySelectorAll('section')).find(s => s.querySelector('h2') && \
                 s.querySelector('h2').textContent.startsWith('Sobol table')).querySelector('table.data')";
    let column = num(
        &mut b,
        &format!("Array.from({table}.querySelectorAll('thead th')).findIndex(th => th.classList.contains('num'))"),
    );
    assert!(column >= 0.0, "the Sobol table has a numeric column");
    let values = |b: &mut Browser| -> Vec<f64> {
        let v = b
            .eval(&format!(
                "Array.from({table}.tBodies[0].rows).map(r => parseFloat(r.cells[{column}].textContent))"
            ))
            .unwrap();
        v.as_array().unwrap().iter().filter_map(|x| x.as_f64()).collect()
    };
    let original = values(&mut b);
    assert!(original.len() >= 3, "{original:?}");
    let mut ascending = original.clone();
    ascending.sort_by(f64::total_cmp);
    assert_ne!(
        original, ascending,
        "the table must not already be sorted for this test to mean anything"
    );
    let header = format!("{table}.querySelectorAll('thead th')[{column}]");
    let (x, y) = b.centre_of_element(&header).unwrap();
    b.click(x, y).unwrap();
    assert_eq!(values(&mut b), ascending);
    b.click(x, y).unwrap();
    let mut descending = ascending.clone();
    descending.reverse();
    assert_eq!(values(&mut b), descending);
    assert_eq!(
        text(&mut b, &format!("{header}.getAttribute('aria-sort')")),
        "descending"
    );
}

#[test]
fn evaluate_cases_switch_on_and_off_in_every_chart() {
    let Some(program) = browser_program() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let dir = replotted("paper", tmp.path());
    let summary = frame(&dir.join("summary.parquet"));
    let cases: Vec<String> = summary
        .column("case")
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|v| v.unwrap().to_owned())
        .collect();
    let mut b = open(program, &dir);
    let charts = num(&mut b, "document.querySelectorAll('.explore svg.explore-chart').length") as usize;
    assert!(charts >= 2, "|M| and |T| views");
    assert_eq!(
        num(&mut b, "document.querySelectorAll('.explore polyline.series').length") as usize,
        charts * cases.len(),
        "one curve per case per chart"
    );
    let case = &cases[0];
    let visible = format!(
        "Array.from(document.querySelectorAll('.explore polyline.series')).filter(p => \
         p.getAttribute('data-case') === {case:?} && getComputedStyle(p).display !== 'none').length"
    );
    assert_eq!(num(&mut b, &visible) as usize, charts);
    let (x, y) = b.centre_of(&format!("input.case-toggle[data-case={case:?}]")).unwrap();
    b.click(x, y).unwrap();
    assert_eq!(num(&mut b, &visible), 0.0, "{case} still drawn after switching it off");
    let unchecked = format!(
        "Array.from(document.querySelectorAll('input.case-toggle')).filter(i => \
         i.getAttribute('data-case') === {case:?} && !i.checked).length"
    );
    assert_eq!(num(&mut b, &unchecked) as usize, charts, "every chart's toggle follows");
    b.click(x, y).unwrap();
    assert_eq!(num(&mut b, &visible) as usize, charts);
}

/// Every committed report: its script runs, every view draws (no `data-error`), and the page has
/// as many drawn views as JSON blocks.
#[test]
fn every_committed_report_draws_its_views() {
    let Some(program) = browser_program() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let mut folders: Vec<PathBuf> = std::fs::read_dir(root().join("results"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("report.html").exists())
        .collect();
    folders.sort();
    assert!(folders.len() >= 10, "{folders:?}");
    for folder in folders {
        let name = folder.file_name().unwrap().to_str().unwrap().to_owned();
        let dir = replotted(&name, tmp.path());
        let mut b = open(program, &dir);
        let blocks = num(&mut b, "document.querySelectorAll('script.seatopt-view').length");
        let drawn = num(&mut b, "document.querySelectorAll('.explore[data-ready]').length");
        assert_eq!(drawn, blocks, "{name}: {drawn} of {blocks} views drawn");
        let sortable = num(&mut b, "document.querySelectorAll('table.data th.sortable').length");
        assert!(sortable > 0.0, "{name}: no sortable table");
    }
}
