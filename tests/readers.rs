//! Every Parquet file seatopt writes opens in polars and computes there, declares plain UTF-8
//! string columns to Arrow readers and carries the study in its Arrow schema's metadata.
//!
//! The files are the committed results of every shipped study (one folder per study kind) and a
//! fresh run of an evaluate and a Monte Carlo study (samples.parquet is written part by part). The
//! same files are opened with pyarrow compute, pandas and DuckDB by
//! `tests/readers/check_readers.py`, which `.ci/run` runs; this suite stays Python-free.

mod common;

use common::*;
use polars::prelude::*;
use polars_arrow::datatypes::ArrowDataType;
use seatopt::output::parquet::{key_value_metadata, stored_arrow_schema};
use std::path::{Path, PathBuf};

fn parquet_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "parquet") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// Opens `path` as users do and checks what Arrow readers will see; returns its string columns.
fn check_file(path: &Path) -> Vec<String> {
    let shown = path.display();
    let kv = key_value_metadata(path).unwrap();
    let kind = kv.iter().find(|(k, _)| k == "seatopt.study_kind");
    assert!(
        kind.is_some(),
        "{shown}: no seatopt.study_kind in the key-value metadata"
    );

    let stored = stored_arrow_schema(path)
        .unwrap()
        .unwrap_or_else(|| panic!("{shown}: no ARROW:schema"));
    let (schema, custom) = (stored.schema, stored.metadata);
    for field in schema.iter_values() {
        assert!(
            !matches!(field.dtype, ArrowDataType::Utf8View | ArrowDataType::BinaryView),
            "{shown}: column {} is declared {:?} to Arrow readers",
            field.name,
            field.dtype
        );
    }
    for key in ["seatopt.study_kind", "seatopt.study_sha256", "seatopt.version"] {
        let in_footer = kv.iter().find(|(k, _)| k == key).map(|(_, v)| v);
        assert!(in_footer.is_some(), "{shown}: no {key} in the key-value metadata");
        assert_eq!(custom.get(key), in_footer, "{shown}: {key} of the Arrow schema");
    }

    let df = frame(path);
    assert_eq!(df.width(), schema.len(), "{shown}: polars reads every declared column");
    let strings: Vec<String> = df
        .columns()
        .iter()
        .filter(|c| c.dtype() == &DataType::String)
        .map(|c| c.name().to_string())
        .collect();
    let declared_strings = schema.iter_values().filter(|f| f.dtype == ArrowDataType::Utf8).count();
    assert_eq!(strings.len(), declared_strings, "{shown}: string columns");
    for name in &strings {
        let column = df.column(name).unwrap().str().unwrap().clone();
        let Some(first) = column.iter().flatten().next().map(str::to_owned) else {
            continue;
        };
        let kept = df.filter(&column.equal(first.as_str())).unwrap();
        assert!(kept.height() >= 1, "{shown}: filter {name} == {first:?} kept nothing");
    }
    if df.width() > 0 {
        let names: Vec<PlSmallStr> = df.get_column_names_owned();
        let sorted = df.sort(names, SortMultipleOptions::default()).unwrap();
        assert_eq!(sorted.height(), df.height(), "{shown}: sort keeps every row");
    }
    strings
}

#[test]
fn committed_results_of_every_study_kind_read_everywhere() {
    let files = parquet_files(&root().join("results"));
    assert!(files.len() >= 20, "committed results: {} Parquet files", files.len());
    let mut kinds = std::collections::BTreeSet::new();
    let mut strings = 0;
    for path in &files {
        strings += check_file(path).len();
        let kv = key_value_metadata(path).unwrap();
        kinds.insert(kv.into_iter().find(|(k, _)| k == "seatopt.study_kind").unwrap().1);
    }
    // Every kind a study can be, so every table writer is covered.
    for kind in [
        "evaluate",
        "monte-carlo",
        "pareto",
        "sensitivity",
        "simulate",
        "identify-body",
        "identify-foam",
    ] {
        assert!(kinds.contains(kind), "no committed results of kind {kind}: {kinds:?}");
    }
    assert!(
        strings > 0,
        "the committed results have string columns (status, reason, case, ...)"
    );
}

#[test]
fn fresh_runs_write_plain_strings_and_schema_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let paper = root().join("studies/paper.toml");
    let o = run(&paper, &dir.path().join("paper"), &[]);
    assert_exit(&o, 0, "paper study");
    let population = write_study(
        dir.path(),
        "pop.toml",
        &study_text("population.toml", &[("size = 2000", "size = 300")]),
    );
    let o = run(&population, &dir.path().join("population"), &[]);
    assert_exit(&o, 0, "population study");
    let files = parquet_files(dir.path());
    assert!(
        files.iter().any(|f| f.ends_with("samples.parquet")),
        "a samples.parquet among {files:?}"
    );
    for path in &files {
        check_file(path);
    }
}
