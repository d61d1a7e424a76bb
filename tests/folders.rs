//! A results folder through the command line users run: every input is part of the study (a
//! resume after a data file changed is refused, naming the file), the folder stands on its own
//! (moved, it still plots and exports, and its export runs the study again), one folder holds one
//! study (another study is refused unless `--force`, which replaces the earlier results cleanly; a
//! rerun leaves no file of the earlier run), and one run at a time writes it (a second one refuses
//! at once, naming the first one's pid).
//!
//! Every study is a shipped file of `studies/` shrunk by text replacement (see
//! [`common::study_text`]).

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const QUIET: &[&str] = &["--quiet", "--no-plots"];
const EXIT_INTERRUPTED: i32 = 130;

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// studies/population_subjects.toml for 400 occupants in blocks of 100, with the subject table
/// copied beside it (`data/subjects.csv`, as the study names it).
fn subjects_study(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir.join("data")).unwrap();
    std::fs::copy(root().join("studies/data/subjects.csv"), dir.join("data/subjects.csv")).unwrap();
    let text = study_text(
        "population_subjects.toml",
        &[
            ("size = 2000", "size = 400"),
            ("[constraints]", "[monte_carlo]\nblock_size = 100\n\n[constraints]"),
        ],
    );
    write_study(dir, "subjects.toml", &text)
}

/// studies/simulate_em6.toml under a 4 s CSV record `floor.csv` beside the study.
fn record_study(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let mut csv = String::from("time_s,acceleration_m_s2\n");
    for i in 0..1600 {
        let t = i as f64 / 400.0;
        let a = (std::f64::consts::TAU * 4.0 * t).sin() + 0.5 * (std::f64::consts::TAU * 11.0 * t).sin();
        csv.push_str(&format!("{t:.6},{a:.9}\n"));
    }
    std::fs::write(dir.join("floor.csv"), csv).unwrap();
    let text = study_text(
        "simulate_em6.toml",
        &[(
            "[signal]\nsource = \"spectrum\"\nspectrum = \"EM6\"\nduration_s = 60.0\nsample_rate_hz = 500.0",
            "[signal]\nsource = \"csv\"\npath = \"floor.csv\"\n",
        )],
    )
    .replace("preroll_s = 10.0", "preroll_s = \"auto\"");
    write_study(dir, "record.toml", &text)
}

/// studies/pareto.toml with `occupants` occupants, `population` candidates, `generations` steps.
fn pareto(occupants: u64, population: u64, generations: u64) -> String {
    study_text(
        "pareto.toml",
        &[
            ("size = 200", &format!("size = {occupants}")),
            ("population = 40", &format!("population = {population}")),
            ("generations = 25", &format!("generations = {generations}")),
        ],
    )
}

/// A monte-carlo run over a subject table is interrupted, the table changes, and `--resume` is
/// refused (exit 1) naming the table and its key; the checkpoint stays. Put back, the table
/// resumes.
#[test]
fn a_resume_after_an_input_changed_is_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let study = subjects_study(dir.path());
    let out = dir.path().join("out");
    let o = run_env(&study, &out, QUIET, &[("SEATOPT_STOP_AFTER_UNITS", "1")]);
    assert_exit(&o, EXIT_INTERRUPTED, "a run stopped after its first block");
    assert!(out.join("checkpoint.json").exists());
    let table = dir.path().join("data/subjects.csv");
    let original = std::fs::read_to_string(&table).unwrap();
    let last = original.lines().last().unwrap().to_owned();
    std::fs::write(&table, format!("{original}{last}\n")).unwrap();
    let o = run(&study, &out, &["--quiet", "--no-plots", "--resume"]);
    assert_exit(&o, 1, "--resume after the subject table changed");
    let err = stderr(&o);
    assert!(
        err.contains("subjects.csv") && err.contains("population.subjects") && err.contains("changed"),
        "the refusal must name the changed file: {err}"
    );
    assert!(!out.join("designs.parquet").exists(), "the changed study must not run");
    assert!(out.join("checkpoint.json").exists(), "a refused checkpoint stays");
    std::fs::write(&table, &original).unwrap();
    let o = run(&study, &out, &["--quiet", "--no-plots", "--resume"]);
    assert_exit(&o, 0, "--resume with the table put back");
    assert!(out.join("designs.parquet").exists());
    assert_eq!(
        std::fs::read_to_string(out.join("inputs/data/subjects.csv")).unwrap(),
        original,
        "the table is stored with the results"
    );
}

/// A simulate run under a CSV record: the record is stored under `inputs/`; the folder, moved
/// away and with the study's own folder gone, plots and exports from another working directory;
/// the CSV export carries the record beside `study.toml`, so it runs the study again to the same
/// summary.
#[test]
fn a_moved_results_folder_plots_and_exports_and_its_export_runs_again() {
    let dir = tempfile::tempdir().unwrap();
    let work = dir.path().join("work");
    let study = record_study(&work);
    let out = work.join("out");
    let o = run(&study, &out, QUIET);
    assert_exit(&o, 0, "the record study");
    let record = std::fs::read_to_string(work.join("floor.csv")).unwrap();
    assert_eq!(std::fs::read_to_string(out.join("inputs/floor.csv")).unwrap(), record);
    let moved = dir.path().join("elsewhere/moved");
    std::fs::create_dir_all(moved.parent().unwrap()).unwrap();
    std::fs::rename(&out, &moved).unwrap();
    std::fs::remove_dir_all(&work).unwrap();
    let cwd = dir.path().join("cwd");
    std::fs::create_dir_all(&cwd).unwrap();

    let o = bin()
        .current_dir(&cwd)
        .args(["plot", moved.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert_exit(&o, 0, "plot of a moved folder");
    assert!(moved.join("report.html").exists());

    let o = bin()
        .current_dir(&cwd)
        .args(["export", moved.to_str().unwrap(), "--format", "csv", "--quiet"])
        .output()
        .unwrap();
    assert_exit(&o, 0, "export of a moved folder");
    let export = moved.join("export-csv");
    assert_eq!(std::fs::read_to_string(export.join("floor.csv")).unwrap(), record);
    let provenance = std::fs::read_to_string(export.join("provenance.txt")).unwrap();
    assert!(provenance.contains("signal.path"), "{provenance}");

    let again = dir.path().join("again");
    let o = run(&export.join("study.toml"), &again, QUIET);
    assert_exit(&o, 0, "the exported study");
    let (a, b) = (
        frame(&moved.join("summary.parquet")),
        frame(&again.join("summary.parquet")),
    );
    for column in ["seat_value", "seat_vdv_m_s1_75"] {
        let (x, y) = (a.column(column).unwrap(), b.column(column).unwrap());
        assert_eq!(x, y, "{column} of the exported study's run");
    }
}

/// paper.toml into a folder that holds a pareto run is refused (exit 1) naming both studies, and
/// the folder is left as it was; with `--force` the pareto files go (tables, figures, report) and
/// only the paper study's files, and the user's own file, remain.
#[test]
fn another_study_into_a_used_folder_is_refused_and_force_replaces_it_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path(), "pareto.toml", &pareto(20, 8, 2));
    let out = dir.path().join("out");
    let o = run(&study, &out, &["--quiet"]);
    assert_exit(&o, 0, "the pareto run");
    assert!(out.join("front.parquet").exists() && out.join("figures").exists());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let before = snapshot(&out);

    let paper = root().join("studies/paper.toml");
    let o = run(&paper, &out, &["--quiet"]);
    assert_exit(&o, 1, "paper.toml into a pareto folder");
    let err = stderr(&o);
    assert!(
        err.contains("\"pareto\"") && err.contains("\"paper\"") && err.contains("--force"),
        "the refusal must name both studies and --force: {err}"
    );
    assert_untouched(&before, &snapshot(&out), "a refused run");

    let o = run(&paper, &out, &["--quiet", "--force"]);
    assert_exit(&o, 0, "paper.toml with --force");
    for gone in [
        "front.parquet",
        "archive.parquet",
        "generations.parquet",
        "figures/front.svg",
    ] {
        assert!(!out.join(gone).exists(), "{gone} of the pareto run is left");
    }
    assert!(out.join("summary.parquet").exists() && out.join("report.html").exists());
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    let manifest = std::fs::read_to_string(out.join(".seatopt-run.json")).unwrap();
    assert!(
        manifest.contains("\"paper\"") && manifest.contains("summary.parquet"),
        "{manifest}"
    );
    let o = bin()
        .args(["export", out.to_str().unwrap(), "--format", "csv", "--quiet"])
        .output()
        .unwrap();
    assert_exit(&o, 0, "export");
    let provenance = std::fs::read_to_string(out.join("export-csv/provenance.txt")).unwrap();
    assert!(provenance.contains("kind: evaluate"), "{provenance}");
    assert!(!out.join("export-csv/front.csv").exists());
}

/// A rerun of the same study without `--resume` leaves no file of the earlier run (its figures
/// and report, with --no-plots now), keeps the user's files, and takes over the lock file a killed
/// run left behind.
#[test]
fn a_rerun_of_the_same_study_leaves_no_file_of_the_earlier_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let paper = root().join("studies/paper.toml");
    let o = run(&paper, &out, &["--quiet"]);
    assert_exit(&o, 0, "the first run");
    assert!(out.join("report.html").exists() && out.join("figures").exists());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join(".seatopt.lock"), "999999999").unwrap(); // a killed run's
    let o = run(&paper, &out, QUIET);
    assert_exit(&o, 0, "the rerun");
    assert!(out.join("summary.parquet").exists());
    for gone in ["report.html", "report.md", "run.json", "figures"] {
        assert!(!out.join(gone).exists(), "{gone} of the earlier run is left");
    }
    assert!(out.join("notes.txt").exists());
    assert!(!out.join(".seatopt.lock").exists(), "the lock goes with its run");
}

/// A second run into a folder a run is writing refuses at once (exit 1) with the first one's pid;
/// the first one carries on.
#[test]
fn a_second_concurrent_run_refuses_at_once_naming_the_first() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path(), "pareto.toml", &pareto(60, 16, 100_000));
    let out = dir.path().join("out");
    let child = spawn(&study, &out, QUIET);
    let pid = child.id();
    let lock = out.join(".seatopt.lock");
    let t0 = Instant::now();
    while std::fs::read_to_string(&lock).map_or(true, |t| t.trim().is_empty()) {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the first run never took its lock"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let t1 = Instant::now();
    let o = run(&study, &out, QUIET);
    let took = t1.elapsed();
    sigint(&child);
    let first = wait_with_limit(child, Duration::from_secs(120));
    assert_exit(&o, 1, "a second run into the same folder");
    let err = stderr(&o);
    assert!(
        err.contains(&format!("another seatopt run (pid {pid}) is writing")),
        "the refusal must name the first run's pid {pid}: {err}"
    );
    assert!(
        err.contains(out.to_str().unwrap()),
        "the refusal must name the folder: {err}"
    );
    assert!(
        took < Duration::from_secs(10),
        "the refusal must come at once, took {took:?}"
    );
    assert_exit(&first, EXIT_INTERRUPTED, "the first run, stopped by Ctrl-C");
    assert!(!lock.exists(), "the first run's lock goes with it");
}

/// `--out` naming a file says so (exit 1) and leaves the file alone.
#[test]
fn out_naming_a_file_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("results.txt");
    std::fs::write(&file, "not a folder").unwrap();
    let o = run(&root().join("studies/paper.toml"), &file, QUIET);
    assert_exit(&o, 1, "--out naming a file");
    let err = stderr(&o);
    assert!(err.contains("results.txt") && err.contains("not a folder"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
}

/// A monte-carlo run whose samples file cannot be written (a full disk: the partial file is
/// `/dev/full`) fails before any checkpoint, removes the unfinished partial file and says so.
#[cfg(target_os = "linux")]
#[test]
fn a_run_that_fails_on_a_full_disk_says_what_it_left() {
    let dir = tempfile::tempdir().unwrap();
    let study = subjects_study(dir.path());
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let partial = out.join(".samples.parquet.partial");
    std::os::unix::fs::symlink("/dev/full", &partial).unwrap();
    let o = run(&study, &out, QUIET);
    assert_exit(&o, 1, "a run on a full disk");
    let err = stderr(&o);
    assert!(
        err.contains(".samples.parquet.partial") && err.contains("was removed") && err.contains("no checkpoint"),
        "the message must say what was left: {err}"
    );
    assert!(
        std::fs::symlink_metadata(&partial).is_err(),
        "the partial file is removed"
    );
    assert!(!out.join("checkpoint.json").exists());
}
