//! Overnight-proofing: kill -9 at random points of a monte-carlo and a pareto run, resume, and get
//! exactly the uninterrupted result with no truncated file at any kill point; Ctrl-C stops at a
//! checkpoint; shards run as separate processes merge into the single-process result.

mod common;

use common::{assert_no_truncated_parquet, bin, delays, frame, shipped_study};
use polars::prelude::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// studies/population.toml with `size` occupants in blocks of `block`.
fn population(size: u64, block: u64) -> String {
    shipped_study("population.toml")
        .replace("size = 2000", &format!("size = {size}"))
        .replace(
            "[constraints]",
            &format!("[monte_carlo]\nblock_size = {block}\n\n[constraints]"),
        )
}

fn run(study: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    bin()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .args(extra)
        .output()
        .unwrap()
}

/// Start a run, kill -9 it after `delay`, return whether it had already finished.
fn kill_after(study: &Path, out: &Path, delay: Duration, resume: bool) -> bool {
    let mut c = bin();
    c.args([
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    if resume {
        c.arg("--resume");
    }
    let mut child = c.stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    let t0 = Instant::now();
    while t0.elapsed() < delay {
        if let Some(status) = child.try_wait().unwrap() {
            // A run that ends on its own must succeed, whatever state the last kill left.
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                use std::io::Read as _;
                let _ = e.read_to_string(&mut err);
            }
            assert!(status.success(), "a run (resume = {resume}) failed after a kill: {err}");
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = child.kill(); // SIGKILL
    let status = child.wait().unwrap();
    status.success()
}

/// Kill, resume (or restart when nothing was checkpointed yet), repeat, until the run finishes.
fn interrupt_repeatedly(study: &Path, out: &Path, checkpoint: &str, delays_ms: &[u64]) {
    let mut finished = false;
    for &d in delays_ms {
        let resume = out.join(checkpoint).exists();
        finished = kill_after(study, out, Duration::from_millis(d), resume);
        assert_no_truncated_parquet(out);
        if finished {
            break;
        }
    }
    if !finished {
        let resume = out.join(checkpoint).exists();
        let extra: &[&str] = if resume { &["--resume"] } else { &[] };
        let o = run(study, out, extra);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
}

#[test]
fn monte_carlo_killed_and_resumed_equals_an_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("population.toml");
    std::fs::write(&study, population(12_000, 400)).unwrap();
    let straight = dir.path().join("straight");
    let o = run(&study, &straight, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let killed = dir.path().join("killed");
    interrupt_repeatedly(&study, &killed, "checkpoint.json", &delays(7, 6, 60, 400));
    for f in ["samples.parquet", "designs.parquet"] {
        assert!(
            frame(&straight.join(f)).equals_missing(&frame(&killed.join(f))),
            "{f} differs"
        );
    }
    // Byte for byte: the resumed file is assembled from the same parts in the same order.
    assert_eq!(
        std::fs::read(straight.join("samples.parquet")).unwrap(),
        std::fs::read(killed.join("samples.parquet")).unwrap(),
        "samples.parquet bytes differ"
    );
    assert!(!killed.join("checkpoint.json").exists());
    assert!(!killed.join(".samples.parquet.partial").exists());
}

#[test]
fn pareto_killed_and_resumed_equals_an_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("pareto.toml");
    let text = shipped_study("pareto.toml")
        .replace("size = 200", "size = 40")
        .replace("population = 40", "population = 12")
        .replace("generations = 25", "generations = 12");
    std::fs::write(&study, text).unwrap();
    let straight = dir.path().join("straight");
    let o = run(&study, &straight, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let killed = dir.path().join("killed");
    interrupt_repeatedly(&study, &killed, "checkpoint.json", &delays(11, 6, 40, 300));
    for f in ["front.parquet", "archive.parquet", "generations.parquet"] {
        assert!(
            frame(&straight.join(f)).equals_missing(&frame(&killed.join(f))),
            "{f} differs"
        );
    }
}

#[test]
fn ctrl_c_stops_at_a_checkpoint_and_resume_finishes_identically() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("population.toml");
    std::fs::write(&study, population(30_000, 300)).unwrap();
    let out = dir.path().join("out");
    let child = bin()
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the first checkpoint, then interrupt.
    let t0 = Instant::now();
    while !out.join("checkpoint.json").exists() && t0.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    if o.status.success() {
        // The run finished before the signal arrived: nothing to resume (the machine was fast).
        return;
    }
    assert_eq!(o.status.code(), Some(130), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    assert!(out.join("checkpoint.json").exists());
    let o = run(&study, &out, &["--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let straight = dir.path().join("straight");
    assert!(run(&study, &straight, &[]).status.success());
    assert!(frame(&straight.join("samples.parquet")).equals_missing(&frame(&out.join("samples.parquet"))));
    assert!(frame(&straight.join("designs.parquet")).equals_missing(&frame(&out.join("designs.parquet"))));
}

#[test]
fn four_shards_in_four_processes_merge_into_the_single_process_result() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("doe.toml");
    let text = shipped_study("doe.toml")
        .replace("size = 300", "size = 90")
        .replace("[constraints]", "[monte_carlo]\nblock_size = 32\n\n[constraints]");
    std::fs::write(&study, text).unwrap();
    let single = dir.path().join("single");
    assert!(run(&study, &single, &[]).status.success());
    let sharded = dir.path().join("sharded");
    let children: Vec<_> = (0..4)
        .map(|i| {
            bin()
                .args([
                    "run",
                    study.to_str().unwrap(),
                    "--out",
                    sharded.to_str().unwrap(),
                    "--quiet",
                ])
                .args(["--shard", &format!("{i}/4")])
                .stdout(Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    // Merging three of four shards is refused.
    std::fs::rename(
        sharded.join("samples/part-3-of-4.parquet"),
        dir.path().join("held-back.parquet"),
    )
    .unwrap();
    let o = bin().args(["merge", sharded.to_str().unwrap()]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("incomplete"));
    std::fs::rename(
        dir.path().join("held-back.parquet"),
        sharded.join("samples/part-3-of-4.parquet"),
    )
    .unwrap();
    let o = bin()
        .args(["merge", sharded.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(frame(&single.join("designs.parquet")).equals_missing(&frame(&sharded.join("designs.parquet"))));
    // The parts, read in order, are the single run's samples.
    let mut parts: Vec<DataFrame> = (0..4)
        .map(|i| frame(&sharded.join(format!("samples/part-{i}-of-4.parquet"))))
        .collect();
    let mut all = parts.remove(0);
    for p in parts {
        all.vstack_mut(&p).unwrap();
    }
    assert!(frame(&single.join("samples.parquet")).equals_missing(&all));
}

fn small_sensitivity(dir: &Path) -> PathBuf {
    let study = dir.join("sensitivity.toml");
    let text = shipped_study("sensitivity.toml")
        .replace("base_samples = 1024", "base_samples = 512")
        .replace("bootstrap = 200", "bootstrap = 40");
    std::fs::write(&study, text).unwrap();
    study
}

#[test]
fn sensitivity_shards_merge_and_a_killed_run_resumes_to_the_same_indices() {
    let dir = tempfile::tempdir().unwrap();
    let study = small_sensitivity(dir.path());
    let single = dir.path().join("single");
    assert!(run(&study, &single, &["--no-plots"]).status.success());
    // 512 × 14 rows = 7 chunks of 1024, over 3 shards in 3 processes.
    let sharded = dir.path().join("sharded");
    let children: Vec<_> = (0..3)
        .map(|i| {
            bin()
                .args([
                    "run",
                    study.to_str().unwrap(),
                    "--out",
                    sharded.to_str().unwrap(),
                    "--quiet",
                ])
                .args(["--shard", &format!("{i}/3")])
                .stdout(Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    let o = bin()
        .args(["merge", sharded.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["sobol.parquet", "sobol_spectrum.parquet"] {
        assert!(
            frame(&single.join(f)).equals_missing(&frame(&sharded.join(f))),
            "merged {f} differs"
        );
    }
    let killed = dir.path().join("killed");
    interrupt_repeatedly(&study, &killed, "checkpoint.json", &delays(5, 5, 30, 250));
    for f in ["sobol.parquet", "sobol_spectrum.parquet"] {
        assert!(
            frame(&single.join(f)).equals_missing(&frame(&killed.join(f))),
            "resumed {f} differs"
        );
    }
}
