//! Pareto studies: a resumed search ends bit-identical to an uninterrupted one (through the CLI,
//! the path users run); a checkpoint of another study version is refused; the archive's
//! hypervolume never falls.

mod common;

use polars::prelude::*;
use std::path::Path;
use std::process::Command;

/// studies/pareto.toml made small: 24 occupants, 8 candidates per generation, 5 generations.
fn small_text() -> String {
    common::shipped_study("pareto.toml")
        .replace("size = 200", "size = 24")
        .replace("population = 40", "population = 8")
        .replace("generations = 25", "generations = 5")
}

fn seatopt(args: &[&str], stop_after: Option<&str>) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_seatopt"));
    c.args(args);
    if let Some(s) = stop_after {
        c.env("SEATOPT_STOP_AFTER_GENERATION", s);
    }
    c.output().unwrap()
}

fn frame(path: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(path).unwrap()).finish().unwrap()
}

#[test]
fn cli_resume_after_an_interruption_gives_the_same_front_and_refuses_a_changed_study() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("pareto.toml");
    std::fs::write(&study, small_text()).unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let s = study.to_str().unwrap();

    let o = seatopt(&["run", s, "--out", a.to_str().unwrap(), "--quiet"], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let o = seatopt(&["run", s, "--out", b.to_str().unwrap(), "--quiet"], Some("2"));
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    assert!(b.join("checkpoint.json").exists());
    assert!(!b.join("front.parquet").exists());

    // A changed study file is refused, with the reason.
    let changed = dir.path().join("changed.toml");
    std::fs::write(&changed, small_text().replace("seed = 2014", "seed = 7")).unwrap();
    let o = seatopt(
        &[
            "run",
            changed.to_str().unwrap(),
            "--out",
            b.to_str().unwrap(),
            "--resume",
            "--quiet",
        ],
        None,
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("different version"));

    let o = seatopt(&["run", s, "--out", b.to_str().unwrap(), "--resume", "--quiet"], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for name in ["front.parquet", "archive.parquet", "generations.parquet"] {
        assert!(
            frame(&a.join(name)).equals_missing(&frame(&b.join(name))),
            "{name} differs"
        );
    }
    // The archive's hypervolume never falls.
    let generations = frame(&a.join("generations.parquet"));
    let hv: Vec<f64> = generations
        .column("archive_hypervolume")
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert_eq!(hv.len(), 5);
    assert!(hv.iter().all(|v| v.is_finite()), "{hv:?}");
    assert!(hv.windows(2).all(|w| w[1] >= w[0] - 1e-12), "{hv:?}");
    let front = frame(&a.join("front.parquet"));
    for col in [
        "thickness_m",
        "peak_apparent_mass_kg_p95",
        "seat_value_mean",
        "foam_mass_kg",
        "rank",
        "crowding_distance",
    ] {
        assert!(front.column(col).is_ok(), "front.parquet lacks {col}");
    }
}

/// A committed front holds each design once: no two rows share every design variable, and the
/// copies the last population held add up to at most its size.
#[test]
fn committed_fronts_hold_each_design_once() {
    let mut checked = 0;
    for name in ["pareto", "pareto_pothole", "pareto_suspension"] {
        let path = common::root().join("results").join(name).join("front.parquet");
        let df = frame(&path);
        let variables: Vec<&str> = seatopt::study::design::VARIABLES
            .iter()
            .copied()
            .filter(|v| df.column(v).is_ok())
            .collect();
        let rows: Vec<Vec<u64>> = (0..df.height())
            .map(|i| {
                variables
                    .iter()
                    .map(|v| {
                        let c = df.column(v).unwrap().f64().unwrap();
                        c.get(i).map_or(u64::MAX, f64::to_bits)
                    })
                    .collect()
            })
            .collect();
        for i in 0..rows.len() {
            for j in 0..i {
                assert_ne!(rows[i], rows[j], "{name}: rows {j} and {i} are one design");
            }
        }
        let copies: u64 = df
            .column("copies")
            .unwrap()
            .u32()
            .unwrap()
            .into_no_null_iter()
            .map(u64::from)
            .sum();
        let study = std::fs::read_to_string(common::root().join("studies").join(format!("{name}.toml"))).unwrap();
        let population: u64 = study
            .lines()
            .find_map(|l| l.trim().strip_prefix("population = "))
            .and_then(|v| v.split_whitespace().next())
            .map_or(40, |v| v.parse().unwrap());
        assert!(
            copies >= rows.len() as u64 && copies <= population,
            "{name}: {copies} copies"
        );
        checked += 1;
    }
    assert_eq!(checked, 3);
}
