//! `mpirun -n N seatopt run` (cargo feature `mpi`, Open MPI's `mpirun` on PATH): the shipped
//! monte-carlo, sensitivity and pareto studies give the bytes of a single-process run for N = 1,
//! 2 and 3;
//! a run stopped by SIGTERM on rank 0 (as Slurm's `scancel` sends it) leaves a checkpoint, and
//! `--resume` with another number of ranks finishes it to the same bytes.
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
    for (study, files) in [
        (&doe, &["samples.parquet", "designs.parquet"][..]),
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

#[test]
fn a_run_stopped_on_rank_0_resumes_on_another_rank_count_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    // Time-domain samples, slow enough to be stopped part way: 6 designs of 150 occupants in
    // blocks of 25 (36 units, so that rank 0 folds and checkpoints as they come).
    let study = write_study(
        dir.path(),
        "day.toml",
        &(study_text("suspension_exposure.toml", &[("size = 300", "size = 150")])
            + "\n[monte_carlo]\nblock_size = 25\n"),
    );
    let one = dir.path().join("one");
    assert_exit(&run(&study, &one, &["--quiet", "--no-plots"]), 0, "one process");
    let out = dir.path().join("mpi");
    let mut child = mpi_run_command(3, &study, &out, &[]).spawn().unwrap();
    // Rank 0 is the seatopt process whose parent is mpirun and that writes the folder's lock;
    // SIGTERM it once its first checkpoint is there.
    let t0 = Instant::now();
    let checkpoint = out.join("checkpoint.json");
    while !checkpoint.exists() && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(checkpoint.exists(), "no checkpoint within 60 s");
    let pids = String::from_utf8(
        Command::new("pgrep")
            .args(["-P", &child.id().to_string()])
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    // The ranks in start order: rank 0 first.
    let rank0 = pids.lines().next().expect("mpirun's ranks").trim().to_owned();
    assert!(Command::new("kill").args(["-TERM", &rank0]).status().unwrap().success());
    let _ = child.wait();
    assert!(checkpoint.exists(), "the checkpoint must stay after the stop");
    assert!(!out.join("designs.parquet").exists(), "stopped before the end");
    // Resume on 2 ranks.
    let o = mpi_run(2, &study, &out, &["--resume"]);
    assert_exit(&o, 0, "resume on 2 ranks");
    assert_same_bytes(
        &one,
        &out,
        &["samples.parquet", "designs.parquet"],
        "stopped on 3, resumed on 2",
    );
    // And --resume once more does nothing (requeue-safe).
    let o = mpi_run(2, &study, &out, &["--resume"]);
    assert_exit(&o, 0, "resume of a finished run");
    assert_same_bytes(&one, &out, &["samples.parquet", "designs.parquet"], "resumed twice");
}
