//! A measured floor record as the `[excitation]` (`spectrum = "record"`), through the command line
//! on the shipped study files with their `[excitation]` replaced by a record written to a temp
//! dir: its Welch PSD drives the ISO metrics and the "auto" amplitude of evaluate, monte-carlo and
//! pareto studies; its a_w from the PSD and from the time history are set side by side in `check`,
//! on the terminal and in summary.parquet; a spectrum that does not cover the band is warned about.

mod common;

use common::*;
use std::path::{Path, PathBuf};

const QUIET: &[&str] = &["--quiet", "--no-plots"];
const SHIPPED_EXCITATION: &str = "[excitation]\nspectrum = \"EM6\"\nweighting = \"Wk\"";

/// A 60 s floor record at 200 Hz: 60 sines from 1 to 20 Hz with fixed pseudo-random phases, plus
/// an offset and a slow drift that the detrending removes.
fn write_record(dir: &Path) -> PathBuf {
    let (fs, n) = (200.0, 12_000);
    let mut text = String::from("time_s,acceleration_m_s2\n");
    for i in 0..n {
        let t = i as f64 / fs;
        let mut a = 0.3 + 0.01 * t;
        for k in 0..60 {
            let f = 1.0 + 19.0 * k as f64 / 59.0;
            let phase = (k * k) as f64 * 0.7;
            a += 0.12 * (2.0 * std::f64::consts::PI * f * t + phase).sin();
        }
        text.push_str(&format!("{t:.5},{a:.9}\n"));
    }
    let path = dir.join("floor_record.csv");
    std::fs::write(&path, text).unwrap();
    path
}

fn record_excitation(record: &Path, extra: &str) -> String {
    format!(
        "[excitation]\nspectrum = \"record\"\npath = \"{}\"\nweighting = \"Wk\"{extra}",
        record.display()
    )
}

fn check(study: &Path) -> std::process::Output {
    bin().args(["check", study.to_str().unwrap()]).output().unwrap()
}

fn f64_column(df: &polars::prelude::DataFrame, name: &str) -> Vec<Option<f64>> {
    let c = df.column(name).unwrap().f64().unwrap();
    (0..c.len()).map(|i| c.get(i)).collect()
}

/// studies/paper.toml under a record: every case gets ISO metrics from the record's Welch PSD, a
/// cushion case solves its "auto" amplitude on it, and the record's two a_w (from the PSD over
/// 0.5–80 Hz and from the time history) agree to 0.5 % and are reported side by side.
#[test]
fn evaluate_study_runs_on_a_record_and_reports_both_weighted_rms() {
    let dir = tempfile::tempdir().unwrap();
    let record = write_record(dir.path());
    let text = study_text(
        "paper.toml",
        &[
            (
                "[excitation]\nspectrum = \"EM6\"\nweighting = \"Wk\"\nduration_s = 28800.0",
                // Relative to the study file, which is written beside it.
                &record_excitation(Path::new(record.file_name().unwrap()), "\nduration_s = 28800.0"),
            ),
            ("strain_amplitude = 0.02", "strain_amplitude = \"auto\""),
        ],
    );
    let study = write_study(dir.path(), "paper_record.toml", &text);

    let c = check(&study);
    assert_exit(&c, 0, "check");
    let checked = String::from_utf8_lossy(&c.stdout);
    assert!(
        checked.contains("record ") && checked.contains("Welch PSD (hann window, 10 s segments, overlap 0.5"),
        "{checked}"
    );
    assert!(checked.contains("from the time history"), "{checked}");
    assert!(
        !checked.contains("warning:"),
        "a 60 s record at 200 Hz covers 0.5-80 Hz: {checked}"
    );

    let out = dir.path().join("out");
    let o = run(&study, &out, QUIET);
    assert_exit(&o, 0, "run");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("from the time history") && stdout.contains("ratio"),
        "{stdout}"
    );

    let s = frame(&out.join("summary.parquet"));
    let floor = f64_column(&s, "floor_weighted_rms_ms2");
    let freq = f64_column(&s, "record_weighted_rms_frequency_ms2");
    let time = f64_column(&s, "record_weighted_rms_time_ms2");
    let ratio = f64_column(&s, "record_weighted_rms_ratio");
    for i in 0..s.height() {
        let (fl, fr, ti, ra) = (floor[i].unwrap(), freq[i].unwrap(), time[i].unwrap(), ratio[i].unwrap());
        assert!(
            (fl - fr).abs() < 1e-9 * fr,
            "floor a_w {fl} is the record's a_w from its PSD {fr}"
        );
        assert!((ra - fr / ti).abs() < 1e-12, "{ra}");
        assert!((ra - 1.0).abs() < 0.005, "PSD a_w {fr} vs time a_w {ti}");
    }
    for column in ["seat_value", "seat_weighted_rms_ms2"] {
        assert!(f64_column(&s, column).iter().all(Option::is_some), "{column}");
    }
    // The "auto" case took its amplitude from the record's PSD.
    let amplitude = f64_column(&s, "strain_amplitude");
    assert!(
        amplitude.iter().flatten().any(|&a| a > 0.0 && a < 0.02),
        "{amplitude:?}"
    );
    // The record is one of the study's inputs, stored with the results.
    assert!(out.join("inputs").join("floor_record.csv").is_file());
}

/// studies/population.toml (shrunk) and studies/pareto.toml (shrunk) run under a record, their
/// seat values and "auto" amplitudes on its PSD, and name the record's two a_w on the terminal.
#[test]
fn population_and_pareto_studies_run_on_a_record() {
    let dir = tempfile::tempdir().unwrap();
    let record = write_record(dir.path());
    let excitation = record_excitation(&record, "\nwelch_segment_s = 8.0\nwelch_overlap = 0.25");
    let cases = [
        (
            "population.toml",
            vec![(SHIPPED_EXCITATION, excitation.as_str()), ("size = 2000", "size = 40")],
            "designs.parquet",
        ),
        (
            "pareto.toml",
            vec![
                (SHIPPED_EXCITATION, excitation.as_str()),
                ("size = 200", "size = 12"),
                ("population = 40", "population = 8"),
                ("generations = 25", "generations = 2"),
            ],
            "front.parquet",
        ),
    ];
    for (name, replacements, table) in cases {
        let study = write_study(dir.path(), name, &study_text(name, &replacements));
        let c = check(&study);
        assert_exit(&c, 0, &format!("check {name}"));
        let checked = String::from_utf8_lossy(&c.stdout);
        assert!(checked.contains("8 s segments, overlap 0.25"), "{name}: {checked}");
        let out = dir.path().join(name.trim_end_matches(".toml"));
        let o = run(&study, &out, QUIET);
        assert_exit(&o, 0, &format!("run {name}"));
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(stdout.contains("from the time history"), "{name}: {stdout}");
        let df = frame(&out.join(table));
        assert!(df.height() > 0, "{name}");
    }
}

/// A `spectrum = "csv"` table of 1–50 Hz and a record PSD with 1 Hz bins do not cover 0.5–80 Hz:
/// `check` warns, naming the file, the range covered and the band.
#[test]
fn a_spectrum_that_does_not_cover_the_band_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("narrow.csv");
    std::fs::write(&table, "frequency_hz,psd_m2_s4_per_hz\n1.0,0.1\n10.0,0.2\n50.0,0.05\n").unwrap();
    let record = write_record(dir.path());
    let cases = [
        (
            format!("[excitation]\nspectrum = \"csv\"\npath = \"{}\"", table.display()),
            "narrow.csv covers 1-50 Hz, but the integration band is 0.5-80 Hz: the spectrum is zero in 0.5-1 Hz and \
             50-80 Hz",
        ),
        (
            record_excitation(&record, "\nwelch_segment_s = 1.0"),
            "floor_record.csv covers 1-100 Hz, but the integration band is 0.5-80 Hz: the spectrum is zero in 0.5-1 Hz",
        ),
    ];
    for (excitation, expected) in cases {
        let text = study_text("population.toml", &[(SHIPPED_EXCITATION, &excitation)]);
        let study = write_study(dir.path(), "narrow.toml", &text);
        let c = check(&study);
        assert_exit(&c, 0, "check");
        let checked = String::from_utf8_lossy(&c.stdout);
        let warning = checked
            .lines()
            .find(|l| l.starts_with("warning:") && l.contains("key `excitation.path`"))
            .unwrap_or_else(|| panic!("no coverage warning: {checked}"));
        assert!(warning.contains(expected), "{warning}");
        assert!(
            warning.contains("narrow.toml:"),
            "the warning names the study's line: {warning}"
        );
    }
}

/// Welch keys that break their rule, or that have no meaning for the spectrum, are errors naming
/// the key.
#[test]
fn welch_keys_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let record = write_record(dir.path());
    let cases = [
        (
            record_excitation(&record, "\nwelch_segment_s = 90.0"),
            "excitation.welch_segment_s",
            "longer than the record",
        ),
        (
            record_excitation(&record, "\nwelch_overlap = 1.0"),
            "excitation.welch_overlap",
            "below 1",
        ),
        (
            record_excitation(&record, "\nwelch_window = \"kaiser\""),
            "excitation.welch_window",
            "hann",
        ),
        (
            "[excitation]\nspectrum = \"EM6\"\nwelch_window = \"hann\"".to_owned(),
            "excitation.welch_window",
            "no meaning",
        ),
        (
            "[excitation]\nspectrum = \"record\"".to_owned(),
            "excitation.path",
            "time_s",
        ),
    ];
    for (excitation, key, rule) in cases {
        let text = study_text("population.toml", &[(SHIPPED_EXCITATION, &excitation)]);
        let study = write_study(dir.path(), "bad.toml", &text);
        let c = check(&study);
        assert_exit(&c, 1, &excitation);
        let err = String::from_utf8_lossy(&c.stderr);
        assert!(err.contains(key) && err.contains(rule), "{excitation}: {err}");
    }
}
