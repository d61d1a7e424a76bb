//! The study executor through the command line users run: Ctrl-C (SIGINT) and kill -9 at varied
//! points of a multi-design DOE, a sensitivity and a pareto study, then `--resume`, give files
//! byte-identical to an uninterrupted run; `--resume` is idempotent (nothing to resume → a fresh
//! run; a finished run → "already complete", nothing touched), so a (re)queued Slurm task may
//! always pass it; 1 vs 2 threads and 1 vs N shards agree; a sensitivity study with failed rows
//! keeps finite indices; exit codes (0 ok, 1 error, 2 samples failed, 64 usage, 130 interrupted);
//! `check` names the kind and what it will evaluate.
//!
//! Every study is a shipped file of `studies/` shrunk by text replacement (each replaced text must
//! be present, see [`common::study_text`]) so that each test takes a few seconds. Interruption
//! points are fractions of the uninterrupted run's measured wall time, so they land in the same
//! part of the work on a fast or a loaded machine.

mod common;

use common::*;
use polars::prelude::*;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

/// Exit codes of the contract.
const EXIT_FAILED_SAMPLES: i32 = 2;
const EXIT_USAGE: i32 = 64;
const EXIT_INTERRUPTED: i32 = 130;

/// No process of these tests may take longer than this (a hung run fails the test, not the suite).
const LIMIT: Duration = Duration::from_secs(120);

const QUIET: &[&str] = &["--quiet", "--no-plots"];

/// The branch-2 mass fraction of the shipped population ...
const BRANCH2_FRACTION: &str =
    "mass_fraction = { distribution = \"normal\", mean = 0.20, sd = 0.03, min = 0.12, max = 0.26 }";
/// ... widened so that with branch 1 (up to 0.72) the fractions can sum past 1: such an occupant's
/// body is invalid (frame mass < 0) and its sample has status "failed".
const BRANCH2_FRACTION_OVERFLOWING: &str =
    "mass_fraction = { distribution = \"normal\", mean = 0.20, sd = 0.06, min = 0.12, max = 0.40 }";

/// A study's population with branch 2's mass fraction widened ([`BRANCH2_FRACTION_OVERFLOWING`]):
/// the library's branches, widened, appended to the study (an array beside `from` replaces the
/// library's whole array).
fn overflowing(text: String) -> String {
    let library = ["adults.toml", "adults_independent.toml"]
        .into_iter()
        .find(|f| text.contains(&format!("/populations/{f}\"")))
        .expect("a study with a shipped population");
    let population = std::fs::read_to_string(root().join("studies/populations").join(library)).unwrap();
    let start = population.find("[[population.branch]]").expect("branches");
    let end = population.find("[population.correlation]").unwrap_or(population.len());
    let branches = &population[start..end];
    assert!(branches.contains(BRANCH2_FRACTION), "the shipped population changed");
    format!(
        "{text}\n# The library's branches, branch 2 widened (they replace the library's array):\n{}",
        branches.replace(BRANCH2_FRACTION, BRANCH2_FRACTION_OVERFLOWING)
    )
}

/// studies/doe.toml with `size` occupants in blocks of `block`, over all 27 designs (3 × 3 × 3).
fn doe27(size: u64, block: u64) -> String {
    study_text(
        "doe.toml",
        &[
            ("size = 300", &format!("size = {size}")),
            (
                "[constraints]",
                &format!("[monte_carlo]\nblock_size = {block}\n\n[constraints]"),
            ),
        ],
    )
}

/// studies/doe.toml over its 3 thicknesses only (density and contact area at one level), with
/// `size` occupants in blocks of `block`: three designs of equal cost, one after the other, so a
/// fraction of the run's wall time says which design is being evaluated.
fn doe3(size: u64, block: u64) -> String {
    let text = doe27(size, block);
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("density_kg_per_m3 = { min = 32.0, max = 48.0, levels = 3 }")
            || line.starts_with("contact_area_m2 = { min = 0.09, max = 0.15, levels = 3 }")
        {
            out.push_str(&line.replace("levels = 3", "levels = 1"));
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    assert_eq!(out.matches("levels = 1").count(), 2, "doe.toml's [design] changed");
    out
}

/// studies/sensitivity.toml with `base` base samples and a short bootstrap.
fn sensitivity(base: u64) -> String {
    study_text(
        "sensitivity.toml",
        &[
            ("base_samples = 1024", &format!("base_samples = {base}")),
            ("bootstrap = 200", "bootstrap = 10"),
        ],
    )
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

const MC_FILES: &[&str] = &["samples.parquet", "designs.parquet"];
const SOBOL_FILES: &[&str] = &["sobol.parquet", "sobol_spectrum.parquet"];
const PARETO_FILES: &[&str] = &["front.parquet", "archive.parquet", "generations.parquet"];

/// An uninterrupted run (must exit 0) and its wall time.
fn straight(study: &Path, out: &Path) -> Duration {
    let t0 = Instant::now();
    let o = run(study, out, QUIET);
    assert_exit(&o, 0, "uninterrupted run");
    t0.elapsed()
}

/// studies/sensitivity.toml sized for this host: base samples doubled from `base` until the
/// uninterrupted run's rows (written to `reference`) take at least `at_least`, so that
/// interruptions land while it evaluates rows whatever the host's speed (a signal during the
/// indices that follow the rows no longer stops it, and the first checkpoint comes a second into
/// them); at most 16 × `base`. The rows' time is when the run says "rows done" on stderr.
/// Returns the study and that time.
fn sensitivity_taking(dir: &Path, base: u64, at_least: Duration, reference: &Path) -> (PathBuf, Duration) {
    use std::io::BufRead as _;
    let mut n = base;
    loop {
        let study = write_study(dir, "sensitivity.toml", &sensitivity(n));
        if reference.exists() {
            std::fs::remove_dir_all(reference).unwrap();
        }
        let t0 = Instant::now();
        let mut child = spawn(&study, reference, &["--no-plots"]);
        let stderr = std::io::BufReader::new(child.stderr.take().unwrap());
        let mut rows = None;
        for line in stderr.lines() {
            if line.unwrap().starts_with("rows done") {
                rows = Some(t0.elapsed());
            }
        }
        let o = wait_with_limit(child, LIMIT);
        assert_exit(&o, 0, "uninterrupted run");
        let rows = rows.expect("the run says when its rows are done");
        if rows >= at_least || n >= 16 * base {
            return (study, rows);
        }
        n *= 2;
    }
}

/// Ctrl-C a run `pause` after its start, then `--resume` and Ctrl-C it again `pause` after that
/// start, and so on until a resumed run finishes before its signal (at most `max` interruptions,
/// then a last `--resume`). Every interruption must exit 130 with a message on stderr that holds
/// every one of `words` (at least `--resume`), leave `checkpoint.json`, and not have written
/// `result` (the file a finished run writes). With `pause` a fraction f of the uninterrupted run's
/// time, the interruptions land about f apart all through the work, the first one within its
/// first f. Should the first run finish before its signal (the reference was timed on a slower
/// start), it is run again afresh with the pause halved, down to 10 ms.
/// Returns how many runs were interrupted.
fn ctrl_c_chain(study: &Path, out: &Path, pause: Duration, max: usize, words: &[&str], result: &str) -> usize {
    let resume = ["--quiet", "--no-plots", "--resume"];
    let mut pause = pause;
    for k in 0..max {
        let child = spawn(study, out, if k == 0 { QUIET } else { &resume });
        std::thread::sleep(pause);
        sigint(&child);
        let mut o = wait_with_limit(child, LIMIT);
        if k > 0 && o.status.code() == Some(0) {
            return k; // this resumed part finished before its signal: nothing left
        }
        // The first run finished before its Ctrl-C: the timed reference run was slower than this
        // one (a cold start, a busy host). Start afresh with the signal sooner, a few times.
        while k == 0 && o.status.code() == Some(0) && pause > Duration::from_millis(10) {
            pause /= 2;
            let _ = std::fs::remove_dir_all(out);
            let child = spawn(study, out, QUIET);
            std::thread::sleep(pause);
            sigint(&child);
            o = wait_with_limit(child, LIMIT);
        }
        let what = format!("Ctrl-C number {} ({pause:?} after the start)", k + 1);
        assert_exit(&o, EXIT_INTERRUPTED, &what);
        let err = String::from_utf8_lossy(&o.stderr);
        for w in words {
            assert!(err.contains(w), "{what}: the message must contain {w:?}: {err}");
        }
        assert!(out.join("checkpoint.json").exists(), "{what}: no checkpoint.json");
        assert!(!out.join(result).exists(), "{what}: an interrupted run wrote {result}");
    }
    assert_exit(&run(study, out, &resume), 0, "the last --resume");
    max
}

/// `run --out OUT EXTRA` killed with SIGKILL after `delay`; `Some(output)` when it ended by itself
/// first, in which case it must have succeeded (whatever state an earlier kill left).
fn kill_after(study: &Path, out: &Path, delay: Duration, extra: &[&str]) -> Option<Output> {
    let mut child = spawn(study, out, extra);
    let t0 = Instant::now();
    while t0.elapsed() < delay {
        if child.try_wait().unwrap().is_some() {
            let o = child.wait_with_output().unwrap();
            assert_exit(&o, 0, &format!("a run ({extra:?}) that ended by itself after a kill"));
            return Some(o);
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let _ = child.kill(); // SIGKILL
    let _ = child.wait().unwrap();
    None
}

/// kill -9 a run of `study` `after` its first checkpoint appears (polling for `checkpoint.json`,
/// which must not exist yet); the kill lands after a checkpoint whatever the host's speed, since
/// the executor checkpoints by wall time (at most once a second). Returns false when the run
/// finished by itself (exit 0) before the kill.
fn kill_after_checkpoint(study: &Path, out: &Path, after: Duration, extra: &[&str]) -> bool {
    let checkpoint = out.join("checkpoint.json");
    assert!(!checkpoint.exists(), "a checkpoint is already there");
    let mut child = spawn(study, out, extra);
    let t0 = Instant::now();
    let mut since = None;
    while since.is_none_or(|s: Instant| s.elapsed() < after) {
        if child.try_wait().unwrap().is_some() {
            let o = child.wait_with_output().unwrap();
            assert_exit(&o, 0, "a run that ended before it was killed");
            return false;
        }
        assert!(t0.elapsed() < LIMIT, "no checkpoint within {LIMIT:?}");
        if since.is_none() && checkpoint.exists() {
            since = Some(Instant::now());
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let _ = child.kill(); // SIGKILL
    let _ = child.wait().unwrap();
    true
}

/// kill -9 `study` at pseudo-random points (`delays_ms`), each following run with `--resume`, until
/// it finishes by itself (or a last `--resume` after the delays run out); no Parquet file may ever
/// be truncated. Returns how many runs started with a checkpoint to continue from.
fn kill_repeatedly(study: &Path, out: &Path, delays_ms: &[u64]) -> usize {
    let resume = ["--quiet", "--no-plots", "--resume"];
    let mut continued = 0;
    for &ms in delays_ms {
        assert_no_truncated_parquet(out);
        continued += usize::from(out.join("checkpoint.json").exists());
        if kill_after(study, out, Duration::from_millis(ms), &resume).is_some() {
            return continued;
        }
    }
    assert_no_truncated_parquet(out);
    continued += usize::from(out.join("checkpoint.json").exists());
    assert_exit(&run(study, out, &resume), 0, "the last --resume after kill -9");
    continued
}

// ---------------------------------------------------------------------------------------------
// Exit codes and `check`
// ---------------------------------------------------------------------------------------------

#[test]
fn usage_errors_exit_64_help_exits_0_and_errors_exit_1() {
    let doe = root().join("studies/doe.toml");
    let doe = doe.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    for (args, what) in [
        (vec!["run", doe, "--out", out, "--no-such-flag"], "an unknown flag"),
        (vec!["run", doe, "--out", out, "--shard", "5/2"], "--shard 5/2"),
        (vec!["run", doe, "--out", out, "--shard", "two"], "--shard two"),
        (vec!["run"], "run without its study"),
        (vec!["merge"], "merge without its folder"),
        (vec!["no-such-command"], "an unknown command"),
    ] {
        let o = bin().args(&args).output().unwrap();
        assert_exit(&o, EXIT_USAGE, what);
        assert!(!o.stderr.is_empty(), "{what}: no message");
    }
    assert!(!Path::new(out).exists(), "a usage error must not start a run");
    for args in [vec!["--help"], vec!["run", "--help"], vec!["merge", "--help"]] {
        let o = bin().args(&args).output().unwrap();
        assert_exit(&o, 0, &format!("{args:?}"));
        assert!(String::from_utf8_lossy(&o.stdout).contains("Usage"), "{}", shown(&o));
    }
    // An error that is not about the command line: a study file that does not exist.
    let o = bin()
        .args(["run", dir.path().join("missing.toml").to_str().unwrap()])
        .output()
        .unwrap();
    assert_exit(&o, 1, "a missing study file");
}

#[test]
fn check_names_the_kind_and_what_it_will_evaluate() {
    let check = |name: &str| {
        let o = bin()
            .args(["check", &format!("studies/{name}")])
            .current_dir(root())
            .output()
            .unwrap();
        assert_exit(&o, 0, &format!("check {name}"));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let s = check("pareto.toml");
    assert!(s.contains("(pareto)"), "check pareto.toml must name the kind: {s}");
    assert!(
        !s.contains("0 designs"),
        "check pareto.toml says it evaluates nothing: {s}"
    );
    let s = check("sensitivity.toml");
    assert!(
        s.contains("(sensitivity)"),
        "check sensitivity.toml must name the kind: {s}"
    );
    // 1024 base samples × (12 inputs + 2) Saltelli rows.
    assert!(
        ["14336", "14 336", "14,336"].iter().any(|n| s.contains(n)),
        "check sensitivity.toml must say it evaluates 14336 rows: {s}"
    );
    assert!(!s.contains("0 designs"), "{s}");
    let s = check("doe.toml");
    assert!(s.contains("(monte-carlo)") && s.contains("27 designs"), "{s}");
}

// ---------------------------------------------------------------------------------------------
// --resume is idempotent
// ---------------------------------------------------------------------------------------------

/// `--resume` into an empty folder runs the study from the start, says so on stderr, and gives the
/// plain run's bytes; for every executor kind and for a shard.
#[test]
fn resume_with_nothing_to_resume_runs_fresh_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, String, &[&str], &[&str]); 4] = [
        ("doe", doe27(16, 8), MC_FILES, &[]),
        ("sensitivity", sensitivity(64), SOBOL_FILES, &[]),
        ("pareto", pareto(16, 8, 3), PARETO_FILES, &[]),
        (
            "doe_shard",
            doe27(16, 8),
            &["samples/part-1-of-3.parquet"],
            &["--shard", "1/3"],
        ),
    ];
    for (name, text, files, shard) in cases {
        let study = write_study(dir.path(), &format!("{name}.toml"), &text);
        let plain = dir.path().join(format!("{name}-plain"));
        let fresh = dir.path().join(format!("{name}-fresh"));
        let o = run(&study, &plain, &[&["--no-plots"], shard].concat());
        assert_exit(&o, 0, &format!("{name}: plain run"));
        // Not --quiet: the note is for the log of a batch job.
        let o = run(&study, &fresh, &[&["--no-plots", "--resume"], shard].concat());
        assert_exit(&o, 0, &format!("{name}: --resume with nothing to resume"));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("nothing to resume"),
            "{name}: stderr must say there was nothing to resume: {}",
            shown(&o)
        );
        assert_same_bytes(&plain, &fresh, files, name);
        assert!(
            !fresh.join("checkpoint.json").exists(),
            "{name}: checkpoint left behind"
        );
    }
}

/// `--resume` on a finished run exits 0, says "already complete", and leaves every file in the
/// folder as it was (same set, bytes and modification times): for a DOE with its figures and
/// report, a sensitivity, a pareto and a finished shard (a Slurm task requeued after it finished).
#[test]
fn resume_on_a_finished_run_says_already_complete_and_touches_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, String, &[&str]); 4] = [
        ("doe", doe27(16, 8), &[]), // with figures, report.html and run.json
        ("sensitivity", sensitivity(64), &["--no-plots"]),
        ("pareto", pareto(16, 8, 3), &["--no-plots"]),
        ("doe_shard", doe27(16, 8), &["--shard", "2/3"]),
    ];
    for (name, text, extra) in cases {
        let study = write_study(dir.path(), &format!("{name}.toml"), &text);
        let out = dir.path().join(name);
        let o = run(&study, &out, extra);
        assert_exit(&o, 0, &format!("{name}: first run"));
        let before = snapshot(&out);
        // A shard writes its one part; the others their tables (and the DOE its figures).
        let least = if name == "doe_shard" { 1 } else { 2 };
        assert!(before.len() >= least, "{name}: the run wrote {} files", before.len());
        std::thread::sleep(Duration::from_millis(20)); // a rewrite would show in the mtimes
        let o = run(&study, &out, &[extra, &["--resume"]].concat());
        assert_exit(&o, 0, &format!("{name}: --resume on a finished run"));
        assert!(
            shown(&o).contains("already complete"),
            "{name}: must say the run is already complete: {}",
            shown(&o)
        );
        assert_untouched(&before, &snapshot(&out), name);
    }
}

/// A checkpoint of a multi-design DOE interrupted in its first design is refused when the study
/// file has changed since (exit 1, "different version"), and the changed file is not run.
#[test]
fn a_checkpoint_of_another_version_of_the_study_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let text = doe3(3000, 16);
    let study = write_study(dir.path(), "doe.toml", &text);
    let t = straight(&study, &dir.path().join("straight"));
    let out = dir.path().join("out");
    let child = spawn(&study, &out, QUIET);
    std::thread::sleep(t.mul_f64(0.2)); // inside the first of three designs
    sigint(&child);
    let o = wait_with_limit(child, LIMIT);
    assert_exit(&o, EXIT_INTERRUPTED, "Ctrl-C in the first design");
    assert!(out.join("checkpoint.json").exists());
    let checkpoint = std::fs::read(out.join("checkpoint.json")).unwrap();
    std::fs::write(&study, text.replace("seed = 2014", "seed = 7")).unwrap();
    let o = run(&study, &out, &["--quiet", "--no-plots", "--resume"]);
    assert_exit(&o, 1, "--resume with a changed study");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("different version"),
        "the refusal must say why: {}",
        shown(&o)
    );
    assert!(!out.join("designs.parquet").exists(), "the changed study must not run");
    assert_eq!(
        std::fs::read(out.join("checkpoint.json")).unwrap(),
        checkpoint,
        "a refused checkpoint must stay as it was"
    );
}

// ---------------------------------------------------------------------------------------------
// Interrupted and resumed: the uninterrupted bytes
// ---------------------------------------------------------------------------------------------

/// Ctrl-C a three-design DOE every 15 % of its run time, resuming after each: the first
/// interruption lands in its first design, later ones in the second (both before the last design
/// starts) and in the last; samples.parquet and designs.parquet are the uninterrupted run's bytes.
#[test]
fn doe_ctrl_c_before_and_after_the_last_design_starts_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path(), "doe.toml", &doe3(4000, 32));
    let reference = dir.path().join("straight");
    let t = straight(&study, &reference);
    let out = dir.path().join("out");
    let interrupted = ctrl_c_chain(&study, &out, t.mul_f64(0.15), 20, &["--resume"], "designs.parquet");
    // Spaced at most a third of the run apart (even were the resumed runs twice as fast), at least
    // one of them fell in the last design.
    assert!(
        interrupted >= 3,
        "only {interrupted} interruptions landed in a run of {t:?}"
    );
    assert_same_bytes(&reference, &out, MC_FILES, "resumed after Ctrl-C");
    assert!(!out.join("checkpoint.json").exists(), "checkpoint left behind");
}

/// kill -9 a 27-design DOE at pseudo-random points, the first time before its first checkpoint
/// exists; every following run passes `--resume` (as a requeued batch job does), which must start
/// afresh when there is no checkpoint. No Parquet file is ever truncated, and the end result is the
/// uninterrupted run's bytes.
#[test]
fn doe_killed_at_random_points_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path(), "doe.toml", &doe27(1000, 16));
    let reference = dir.path().join("straight");
    let t = straight(&study, &reference);
    let out = dir.path().join("killed");
    // Killed before the first checkpoint (shorter and shorter, should the executor checkpoint
    // early); the folder may hold a partly written samples file.
    let early = [250, 60, 15, 2].into_iter().find(|&ms| {
        let _ = std::fs::remove_dir_all(&out);
        assert!(
            kill_after(&study, &out, Duration::from_millis(ms), QUIET).is_none(),
            "the run finished within {ms} ms"
        );
        !out.join("checkpoint.json").exists()
    });
    assert!(early.is_some(), "every early kill left a checkpoint");
    // Then once just after a checkpoint (the resumed run starts afresh, as there is none yet) ...
    let _ = std::fs::remove_dir_all(&out);
    let resume = ["--quiet", "--no-plots", "--resume"];
    assert!(
        kill_after_checkpoint(&study, &out, Duration::from_millis(37), &resume),
        "the run ({t:?} uninterrupted) finished before its first checkpoint"
    );
    // ... and at pseudo-random points from there on.
    let span = t.as_millis() as u64;
    let continued = kill_repeatedly(&study, &out, &delays(7, 8, span / 4, span * 3 / 5));
    assert!(continued >= 1, "no kill landed after a checkpoint (run of {t:?})");
    assert_same_bytes(&reference, &out, MC_FILES, "resumed after kill -9");
    assert!(!out.join("checkpoint.json").exists(), "checkpoint left behind");
}

/// Ctrl-C a sensitivity run every 20 % of its rows' time, resuming after each: every table it
/// writes is the uninterrupted run's bytes.
#[test]
fn sensitivity_ctrl_c_then_resume_gives_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("straight");
    let (study, t) = sensitivity_taking(dir.path(), 512, Duration::from_secs(1), &reference);
    let out = dir.path().join("out");
    let interrupted = ctrl_c_chain(&study, &out, t.mul_f64(0.2), 12, &["--resume"], "sobol.parquet");
    assert!(
        interrupted >= 2,
        "only {interrupted} interruptions landed in a run of {t:?}"
    );
    assert_same_bytes(&reference, &out, SOBOL_FILES, "resumed after Ctrl-C");
    assert!(!out.join("checkpoint.json").exists(), "checkpoint left behind");
}

/// kill -9 a sensitivity run at pseudo-random points, resuming: every table it writes is the
/// uninterrupted run's bytes, and no Parquet file is ever truncated.
#[test]
fn sensitivity_killed_at_random_points_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    // Rows long enough (3 s or more) that kills land after the first checkpoint, which comes at
    // most once a second.
    let reference = dir.path().join("straight");
    let (study, t) = sensitivity_taking(dir.path(), 2048, Duration::from_secs(3), &reference);
    let out = dir.path().join("killed");
    let span = t.as_millis() as u64;
    // The first run starts fresh (no --resume), so that this test is about kill -9 alone; it is
    // killed after its first checkpoint, whatever the host's speed.
    assert!(
        kill_after_checkpoint(&study, &out, Duration::from_millis(span / 10), QUIET),
        "the run ({t:?} uninterrupted) finished before its first checkpoint"
    );
    let continued = kill_repeatedly(&study, &out, &delays(5, 6, span / 4, span * 3 / 5));
    assert!(continued >= 1, "no kill landed after a checkpoint (run of {t:?})");
    assert_same_bytes(&reference, &out, SOBOL_FILES, "resumed after kill -9");
    assert!(!out.join("checkpoint.json").exists(), "checkpoint left behind");
}

/// Ctrl-C a pareto search every 25 % of its run time, resuming after each: every interruption
/// exits 130 with a checkpoint message and no front written, and the search ends with the
/// uninterrupted front, archive and generation tables, byte for byte.
#[test]
fn pareto_ctrl_c_then_resume_gives_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path(), "pareto.toml", &pareto(100, 16, 48));
    let reference = dir.path().join("straight");
    let t = straight(&study, &reference);
    let out = dir.path().join("out");
    let interrupted = ctrl_c_chain(
        &study,
        &out,
        t.mul_f64(0.25),
        12,
        &["checkpoint", "--resume"],
        "front.parquet",
    );
    assert!(
        interrupted >= 2,
        "only {interrupted} interruptions landed in a run of {t:?}"
    );
    assert_same_bytes(&reference, &out, PARETO_FILES, "pareto resumed after Ctrl-C");
    assert!(!out.join("checkpoint.json").exists(), "checkpoint left behind");
}

// ---------------------------------------------------------------------------------------------
// Threads and shards
// ---------------------------------------------------------------------------------------------

/// RAYON_NUM_THREADS=1 and =2 write the same bytes: a 27-design DOE, a sensitivity, a pareto.
#[test]
fn one_and_two_threads_write_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, String, &[&str]); 3] = [
        ("doe", doe27(40, 8), MC_FILES),
        ("sensitivity", sensitivity(128), SOBOL_FILES),
        ("pareto", pareto(24, 8, 4), PARETO_FILES),
    ];
    for (name, text, files) in cases {
        let study = write_study(dir.path(), &format!("{name}.toml"), &text);
        let outs: Vec<PathBuf> = ["1", "2"]
            .iter()
            .map(|n| {
                let out = dir.path().join(format!("{name}-{n}"));
                let o = run_env(&study, &out, QUIET, &[("RAYON_NUM_THREADS", n)]);
                assert_exit(&o, 0, &format!("{name} on {n} threads"));
                out
            })
            .collect();
        assert_same_bytes(&outs[0], &outs[1], files, &format!("{name}: 1 vs 2 threads"));
    }
}

/// Run shards 0..n of a study one after the other (each on one thread), then `merge`.
fn shards_then_merge(study: &Path, out: &Path, n: u64) -> Output {
    for i in 0..n {
        let o = run_env(
            study,
            out,
            &["--quiet", "--shard", &format!("{i}/{n}")],
            &[("RAYON_NUM_THREADS", "1")],
        );
        assert_exit(&o, 0, &format!("shard {i}/{n}"));
    }
    bin()
        .args(["merge", out.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap()
}

/// `--shard I/N` for every I, then `merge`, equals the single-process run (the frames; the Slurm
/// test compares designs.parquet's bytes): a 27-design DOE of 81 blocks over 4 shards and a
/// sensitivity of 4 chunks over 3 shards (neither divides evenly).
#[test]
fn shards_merge_into_the_single_process_result() {
    let dir = tempfile::tempdir().unwrap();
    let doe = write_study(dir.path(), "doe.toml", &doe27(40, 16));
    let single = dir.path().join("doe-single");
    straight(&doe, &single);
    let sharded = dir.path().join("doe-sharded");
    assert_exit(&shards_then_merge(&doe, &sharded, 4), 0, "merge of the DOE shards");
    assert!(
        frame(&single.join("designs.parquet")).equals_missing(&frame(&sharded.join("designs.parquet"))),
        "merged designs.parquet differs from the single run's"
    );
    let sens = write_study(dir.path(), "sensitivity.toml", &sensitivity(256));
    let single = dir.path().join("sens-single");
    straight(&sens, &single);
    let sharded = dir.path().join("sens-sharded");
    assert_exit(
        &shards_then_merge(&sens, &sharded, 3),
        0,
        "merge of the sensitivity shards",
    );
    for f in SOBOL_FILES {
        assert!(
            frame(&single.join(f)).equals_missing(&frame(&sharded.join(f))),
            "merged {f} differs from the single run's"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Failed samples
// ---------------------------------------------------------------------------------------------

/// A DOE whose occupants' branch mass fractions can sum past 1 has failed samples: `run` exits 2,
/// and so does `merge` of the same study's shards (whose designs.parquet equals the single run's).
#[test]
fn merge_of_shards_with_failed_samples_exits_2_like_run() {
    let dir = tempfile::tempdir().unwrap();
    let text = overflowing(doe27(120, 16));
    let study = write_study(dir.path(), "doe_failing.toml", &text);
    let single = dir.path().join("single");
    let o = run(&study, &single, QUIET);
    assert_exit(&o, EXIT_FAILED_SAMPLES, "run of a study with failed samples");
    let failed: u64 = frame(&single.join("designs.parquet"))
        .column("failed")
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .sum();
    assert!(failed > 0, "the study was meant to have failed samples");
    let sharded = dir.path().join("sharded");
    for i in 0..2 {
        let o = run(&study, &sharded, &["--quiet", "--shard", &format!("{i}/2")]);
        assert!(
            matches!(o.status.code(), Some(0) | Some(EXIT_FAILED_SAMPLES)),
            "shard {i}/2: {}",
            shown(&o)
        );
    }
    let o = bin()
        .args(["merge", sharded.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert_exit(&o, EXIT_FAILED_SAMPLES, "merge of shards with failed samples");
    assert!(
        frame(&single.join("designs.parquet")).equals_missing(&frame(&sharded.join("designs.parquet"))),
        "merged designs.parquet differs from the single run's"
    );
}

/// A sensitivity study whose occupants can have branch mass fractions summing past 1 (built from
/// studies/sensitivity.toml by widening branch 2's mass fraction, see
/// [`BRANCH2_FRACTION_OVERFLOWING`]): some Saltelli rows fail. The base-sample groups that hold a
/// failed row are dropped and the indices come from the others: every S1 and ST of sobol.parquet is
/// finite, `rows_without_output` counts the failed rows (> 0) for every output they affect, the
/// summary says how many groups were dropped, and the run exits 2.
#[test]
fn sensitivity_with_failed_rows_drops_their_groups_and_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let text = overflowing(sensitivity(256));
    let study = write_study(dir.path(), "sensitivity_failed_rows.toml", &text);
    let out = dir.path().join("out");
    let o = run(&study, &out, &["--no-plots"]);
    assert_exit(&o, EXIT_FAILED_SAMPLES, "sensitivity with failed rows");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("dropped"),
        "the summary must say how many groups were dropped: {stdout}"
    );
    let sobol = frame(&out.join("sobol.parquet"));
    assert_eq!(sobol.height(), 12 * 7, "one row per input × output");
    let rows_total = 256 * (12 + 2);
    let col = |name: &str| -> Vec<f64> {
        let c = sobol.column(name).unwrap().cast(&DataType::Float64).unwrap();
        let c = c.f64().unwrap();
        (0..c.len()).map(|i| c.get(i).unwrap_or(f64::NAN)).collect()
    };
    let output = sobol.column("output").unwrap().str().unwrap();
    let missing = col("rows_without_output");
    let (s1, st) = (col("s1"), col("st"));
    for r in 0..sobol.height() {
        let name = output.get(r).unwrap();
        // An invalid body leaves a row without any output, so every output is affected.
        assert!(
            missing[r] > 0.0 && missing[r] < rows_total as f64 / 2.0,
            "{name}: rows_without_output = {}",
            missing[r]
        );
        assert!(
            s1[r].is_finite() && st[r].is_finite(),
            "{name} / {}: S1 {} ST {} (expected finite: most groups remain)",
            sobol.column("input").unwrap().str().unwrap().get(r).unwrap(),
            s1[r],
            st[r]
        );
    }
}
