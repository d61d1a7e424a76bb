//! Sensitivity studies: structural zeros (an input an output cannot depend on gets ST = 0 exactly),
//! the Parquet tables and their columns.

mod common;

use polars::prelude::*;
use seatopt::exec::sensitivity::CHUNK_ROWS;
use seatopt::study::objectives::Objective;
use seatopt::study::sensitivity::{analyse, evaluate_rows};
use seatopt::study::{Study, StudyKind};
use std::path::PathBuf;

fn small_text() -> String {
    common::shipped_study("sensitivity.toml")
        .replace("base_samples = 1024", "base_samples = 128")
        .replace("bootstrap = 200", "bootstrap = 50")
}

#[test]
fn static_deflection_does_not_depend_on_body_dynamics_or_plate_mass() {
    let study = Study::from_toml(&PathBuf::from("sensitivity.toml"), &small_text()).unwrap();
    let StudyKind::Sensitivity(spec) = &study.kind else {
        panic!("a sensitivity study")
    };
    // The rows in the executor's chunks (any split gives the same rows: each depends on its index).
    let mut rows = Vec::new();
    for start in (0..spec.rows()).step_by(CHUNK_ROWS) {
        rows.extend(evaluate_rows(&study, spec, start..(start + CHUNK_ROWS).min(spec.rows())).unwrap());
    }
    let r = analyse(&study, spec, rows).unwrap();
    let names = &spec.names;
    let deflection = Objective::StaticDeflection;
    for (k, name) in names.iter().enumerate() {
        let i = &r.objectives[deflection][k];
        let structural_zero = name.starts_with("branch") || name == "plate_mass_kg";
        if structural_zero {
            // f(A_B^(i)) equals f(A) bit for bit, so the Jansen sum is exactly zero.
            assert_eq!(i.st, 0.0, "{name}");
        } else {
            assert!(i.st > 0.0, "{name}: {}", i.st);
        }
    }
    // Static deflection = pre-strain × thickness: thickness and the seat load matter most.
    let st = |n: &str| r.objectives[deflection][names.iter().position(|x| x == n).unwrap()].st;
    assert!(st("thickness_m") > 0.05 && st("body_mass_kg") > 0.05);
    // Every objective's first-order indices are consistent with its total indices.
    for (obj, indices) in r.objectives.iter() {
        for (k, name) in names.iter().enumerate() {
            let i = &indices[k];
            if i.s1.is_finite() {
                assert!(i.s1 <= i.st + 0.1, "{obj:?} / {name}: S1 {} > ST {}", i.s1, i.st);
            }
        }
    }
}

#[test]
fn cli_writes_the_sobol_tables() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("sensitivity.toml");
    std::fs::write(&study, small_text()).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_seatopt"))
        .args([
            "run",
            study.to_str().unwrap(),
            "--out",
            dir.path().to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |n: &str| {
        ParquetReader::new(std::fs::File::open(dir.path().join(n)).unwrap())
            .finish()
            .unwrap()
    };
    let sobol = read("sobol.parquet");
    for c in ["input", "output", "s1", "s1_conf", "st", "st_conf"] {
        assert!(sobol.column(c).is_ok(), "sobol.parquet lacks {c}");
    }
    // A sensitivity study has no [signal]: the time-domain objectives are not outputs.
    assert_eq!(sobol.height(), 12 * Objective::measured(false).count());
    let spectrum = read("sobol_spectrum.parquet");
    assert_eq!(spectrum.height(), 12 * 256);
}
