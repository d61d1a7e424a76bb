//! `mpirun -n N seatopt run` (cargo feature `mpi`, Open MPI's `mpirun` on PATH): the shipped
//! monte-carlo, sensitivity and pareto studies and a time-domain population give the bytes of a
//! single-process run for N = 1, 2 and 3. A run stopped part way (SIGTERM on rank 0, as Slurm's
//! `scancel` sends it; Ctrl-C to mpirun, which SIGKILLs the ranks a second after passing it on;
//! a worker rank killed) leaves a checkpoint, and `--resume` with another number of ranks
//! finishes it to the same bytes.
//!
//! Run with `cargo test --release --features mpi --test mpi` (`.ci/run` does, after installing
//! Debian's openmpi-bin and libopenmpi-dev).
#![cfg(feature = "mpi")]

mod common;

use common::*;
use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn mpirun(n: usize) -> Command {
    let mut c = Command::new("mpirun");
    c.args([
        "--allow-run-as-root",
        "--oversubscribe",
        "--bind-to",
        "none",
        "-n",
        &n.to_string(),
    ]);
    c.arg(env!("CARGO_BIN_EXE_seatopt"));
    c
}

/// `mpirun -n N seatopt run STUDY --out OUT --quiet --no-plots EXTRA…`, not started yet.
fn mpi_run_command(n: usize, study: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = mpirun(n);
    c.args([
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-plots",
    ])
    .args(extra);
    c
}

fn mpi_run(n: usize, study: &Path, out: &Path, extra: &[&str]) -> Output {
    mpi_run_command(n, study, out, extra).output().unwrap()
}

#[test]
fn every_rank_count_gives_the_bytes_of_one_process() {
    let dir = tempfile::tempdir().unwrap();
    let doe = write_study(
        dir.path(),
        "doe.toml",
        &study_text("doe.toml", &[("size = 300", "size = 60")]),
    );
    let sobol = write_study(
        dir.path(),
        "sobol.toml",
        &study_text("sensitivity.toml", &[("base_samples = 1024", "base_samples = 256")]),
    );
    let search = write_study(
        dir.path(),
        "search.toml",
        &study_text(
            "pareto.toml",
            &[("size = 200", "size = 60"), ("generations = 25", "generations = 6")],
        ),
    );
    // Time-domain samples (suspension, exposure): few long units, cut into pieces between ranks.
    let day = write_study(
        dir.path(),
        "day.toml",
        &study_text("suspension_exposure.toml", &[("size = 300", "size = 30")]),
    );
    for (study, files) in [
        (&doe, &["samples.parquet", "designs.parquet"][..]),
        (&day, &["samples.parquet", "designs.parquet"][..]),
        (&sobol, &["sobol.parquet", "sobol_spectrum.parquet"][..]),
        (
            &search,
            &["front.parquet", "archive.parquet", "generations.parquet"][..],
        ),
    ] {
        let one = dir.path().join("one");
        let _ = std::fs::remove_dir_all(&one);
        assert_exit(&run(study, &one, &["--quiet", "--no-plots"]), 0, "one process");
        for n in [1, 2, 3] {
            let out = dir.path().join(format!("n{n}"));
            let _ = std::fs::remove_dir_all(&out);
            let o = mpi_run(n, study, &out, &[]);
            assert_exit(&o, 0, &format!("mpirun -n {n}"));
            assert_same_bytes(&one, &out, files, &format!("{} on {n} ranks", study.display()));
        }
    }
}

/// Time-domain samples, slow enough to be stopped part way: 6 designs of 150 occupants in
/// blocks of 25 (36 units, so that rank 0 folds and checkpoints as they come), and the results of
/// one process (`one/`).
fn day_study(dir: &Path, size: usize) -> std::path::PathBuf {
    let study = write_study(
        dir,
        "day.toml",
        &(study_text("suspension_exposure.toml", &[("size = 300", &format!("size = {size}"))])
            + "\n[monte_carlo]\nblock_size = 25\n"),
    );
    assert_exit(
        &run(&study, &dir.join("one"), &["--quiet", "--no-plots"]),
        0,
        "one process",
    );
    study
}

/// Wait (at most 60 s) for the first checkpoint in `out`.
fn wait_for_checkpoint(out: &Path) {
    let t0 = Instant::now();
    let checkpoint = out.join("checkpoint.json");
    while !checkpoint.exists() && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(checkpoint.exists(), "no checkpoint within 60 s");
}

/// mpirun's ranks (its child processes) in start order: rank 0 first.
fn ranks_of(mpirun: &std::process::Child) -> Vec<String> {
    let pids = String::from_utf8(
        Command::new("pgrep")
            .args(["-P", &mpirun.id().to_string()])
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    pids.lines().map(|l| l.trim().to_owned()).collect()
}

/// `--resume` of `out` on `n` ranks gives the bytes of one process, and once more does nothing.
fn resume_gives_the_bytes_of_one_process(study: &Path, dir: &Path, out: &Path, n: usize, what: &str) {
    let files = &["samples.parquet", "designs.parquet"];
    let o = mpi_run(n, study, out, &["--resume"]);
    assert_exit(&o, 0, &format!("resume on {n} ranks"));
    assert_same_bytes(&dir.join("one"), out, files, what);
    // And --resume once more does nothing (requeue-safe).
    let o = mpi_run(n, study, out, &["--resume"]);
    assert_exit(&o, 0, "resume of a finished run");
    assert_same_bytes(&dir.join("one"), out, files, &format!("{what}, resumed twice"));
}

#[test]
fn ctrl_c_to_mpirun_checkpoints_within_its_kill_timeout_and_resumes_to_the_same_bytes() {
    use std::os::unix::process::CommandExt;
    let dir = tempfile::tempdir().unwrap();
    let study = day_study(dir.path(), 150);
    let out = dir.path().join("mpi");
    // mpirun as a terminal's foreground job: a process group of its own, which Ctrl-C signals
    // as a whole (the ranks are in groups of their own: mpirun passes the stop on, as SIGTERM,
    // and SIGKILLs them a second later).
    let child = mpi_run_command(2, &study, &out, &[])
        .process_group(0)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_checkpoint(&out);
    let group = format!("-{}", child.id());
    assert!(
        Command::new("kill")
            .args(["-INT", "--", &group])
            .status()
            .unwrap()
            .success()
    );
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned() + &String::from_utf8_lossy(&o.stdout);
    // Rank 0's clean stop (exit 130): the message it prints right after its checkpoint.
    // (Open MPI's mpirun itself exits 0 after a Ctrl-C, whatever its ranks returned.)
    assert!(
        stderr.contains("interrupted:") && stderr.contains("checkpointed in"),
        "rank 0 did not stop cleanly before mpirun's SIGKILL:\n{stderr}"
    );
    assert!(!out.join("designs.parquet").exists(), "stopped before the end");
    resume_gives_the_bytes_of_one_process(&study, dir.path(), &out, 3, "Ctrl-C on 2 ranks, resumed on 3");
}

#[test]
fn a_killed_rank_leaves_a_checkpoint_that_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let study = day_study(dir.path(), 150);
    let out = dir.path().join("mpi");
    let child = mpi_run_command(3, &study, &out, &[])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_checkpoint(&out);
    let ranks = ranks_of(&child);
    assert_eq!(ranks.len(), 3, "mpirun's ranks: {ranks:?}");
    assert!(
        Command::new("kill")
            .args(["-KILL", &ranks[1]])
            .status()
            .unwrap()
            .success()
    );
    let o = child.wait_with_output().unwrap();
    assert!(!o.status.success(), "a job with a killed rank must fail");
    assert!(!out.join("designs.parquet").exists(), "stopped before the end");
    resume_gives_the_bytes_of_one_process(&study, dir.path(), &out, 2, "rank 1 of 3 killed, resumed on 2");
}

#[test]
fn a_run_stopped_on_rank_0_resumes_on_another_rank_count_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let study = day_study(dir.path(), 150);
    let out = dir.path().join("mpi");
    let mut child = mpi_run_command(3, &study, &out, &[]).spawn().unwrap();
    // Rank 0 is the seatopt process whose parent is mpirun and that writes the folder's lock;
    // SIGTERM it once its first checkpoint is there (as Slurm's scancel does).
    wait_for_checkpoint(&out);
    let checkpoint = out.join("checkpoint.json");
    let rank0 = ranks_of(&child).first().expect("mpirun's ranks").clone();
    assert!(Command::new("kill").args(["-TERM", &rank0]).status().unwrap().success());
    let _ = child.wait();
    assert!(checkpoint.exists(), "the checkpoint must stay after the stop");
    assert!(!out.join("designs.parquet").exists(), "stopped before the end");
    resume_gives_the_bytes_of_one_process(&study, dir.path(), &out, 2, "stopped on 3, resumed on 2");
}

#[test]
fn a_pareto_search_stopped_in_a_generation_resumes_on_another_rank_count_to_the_same_bytes() {
    // Time-domain candidates (shocks, nonlinear cushion), slow enough that the stop comes in the
    // middle of a generation: rank 0 gives that generation up and checkpoints the one before.
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(
        dir.path(),
        "shocks.toml",
        &study_text(
            "pareto_pothole.toml",
            &[
                ("size = 48", "size = 16"),
                ("population = 20", "population = 8"),
                ("generations = 10", "generations = 16"),
            ],
        ),
    );
    let one = dir.path().join("one");
    assert_exit(&run(&study, &one, &["--quiet", "--no-plots"]), 0, "one process");
    let out = dir.path().join("mpi");
    let mut child = mpi_run_command(2, &study, &out, &[]).spawn().unwrap();
    wait_for_checkpoint(&out);
    let rank0 = ranks_of(&child).first().expect("mpirun's ranks").clone();
    assert!(Command::new("kill").args(["-TERM", &rank0]).status().unwrap().success());
    let _ = child.wait();
    assert!(
        out.join("checkpoint.json").exists(),
        "the checkpoint must stay after the stop"
    );
    assert!(!out.join("front.parquet").exists(), "stopped before the end");
    let files = &["front.parquet", "archive.parquet", "generations.parquet"];
    let o = mpi_run(3, &study, &out, &["--resume"]);
    assert_exit(&o, 0, "resume on 3 ranks");
    assert_same_bytes(&one, &out, files, "pareto stopped on 2 ranks, resumed on 3");
}
