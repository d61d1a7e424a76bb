//! Input files as spreadsheets write them, through the command line on studies/simulate_em6.toml
//! with a `[signal]` of source csv and studies/paper.toml: a European export (`;` between cells,
//! decimal commas) reads as the plain file, unit suffixes in the header are converted and stated,
//! and unit slips the values betray (a record in g under a m/s² header, an exposure of hours
//! written as seconds) warn, naming the file, the key and the likely slip.

mod common;

use common::*;
use std::path::{Path, PathBuf};

const QUIET: &[&str] = &["--quiet", "--no-plots"];

/// studies/simulate_em6.toml driven by the record `csv`, written as `floor.csv` beside it.
fn record_study(dir: &Path, csv: &str, extra: &str) -> PathBuf {
    std::fs::write(dir.join("floor.csv"), csv).unwrap();
    let text = study_text(
        "simulate_em6.toml",
        &[
            (
                "[signal]\nsource = \"spectrum\"\nspectrum = \"EM6\"\nduration_s = 60.0\nsample_rate_hz = 500.0",
                &format!("[signal]\nsource = \"csv\"\npath = \"floor.csv\"\n{extra}"),
            ),
            ("preroll_s = 10.0", "preroll_s = \"auto\""),
        ],
    );
    write_study(dir, "record.toml", &text)
}

/// (time s, acceleration m/s²) of a 400 Hz, 12 s two-sine floor.
fn samples() -> Vec<(f64, f64)> {
    (0..4800)
        .map(|i| {
            let t = i as f64 / 400.0;
            let a = (std::f64::consts::TAU * 4.0 * t).sin() + 0.5 * (std::f64::consts::TAU * 11.0 * t).sin();
            (t, a)
        })
        .collect()
}

fn plain_csv() -> String {
    let mut s = String::from("time_s,acceleration_m_s2\n");
    for (t, a) in samples() {
        s.push_str(&format!("{t:.6},{a:.9}\n"));
    }
    s
}

/// The signal_notes of the first case and the seat responses of every case.
fn results(out: &Path) -> (String, Vec<f64>) {
    let summary = frame(&out.join("summary.parquet"));
    let notes = summary
        .column("signal_notes")
        .unwrap()
        .str()
        .unwrap()
        .get(0)
        .unwrap()
        .to_owned();
    let signals = frame(&out.join("signals.parquet"));
    let seat: Vec<f64> = signals
        .column("seat_acceleration_m_s2")
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    (notes, seat)
}

fn run_record(dir: &Path, csv: &str, extra: &str, out: &str) -> (std::process::Output, PathBuf) {
    let study = record_study(dir, csv, extra);
    let out = dir.join(out);
    (run(&study, &out, QUIET), out)
}

/// Item 1: a European Excel export (`"time_s";"acceleration_m_s2"`, `0,0025;0,148`, CRLF) reads as
/// the plain file, stated in signal_notes; marks that cannot be told apart are refused.
#[test]
fn a_semicolon_file_with_decimal_commas_reads_as_the_plain_file() {
    let dir = tempfile::tempdir().unwrap();
    let (o, plain_out) = run_record(dir.path(), &plain_csv(), "", "plain");
    assert_exit(&o, 0, "plain record");
    let mut european = String::from("\"time_s\";\"acceleration_m_s2\"\r\n");
    for (t, a) in samples() {
        european.push_str(&format!("{t:.6};{a:.9}\r\n").replace('.', ","));
    }
    let (o, eu_out) = run_record(dir.path(), &european, "", "european");
    assert_exit(&o, 0, "European record");
    let (plain_notes, plain_seat) = results(&plain_out);
    let (eu_notes, eu_seat) = results(&eu_out);
    assert_eq!(plain_seat, eu_seat, "the same numbers, the same responses");
    assert!(!plain_notes.contains("delimiter"), "{plain_notes}");
    assert!(
        eu_notes.contains("floor.csv: delimiter ';' and decimal comma detected; read as ';'-separated cells"),
        "{eu_notes}"
    );

    // Thousands separators beside decimal commas: refused, naming file, line, column and marks.
    let mixed = european.replacen("0,002500;", "0.002500;", 1);
    let (o, _) = run_record(dir.path(), &mixed, "", "mixed");
    assert_exit(&o, 1, "mixed decimal marks");
    let err = String::from_utf8_lossy(&o.stderr);
    for w in [
        "record.toml",
        "signal.path",
        "floor.csv",
        "line 3, column 1 (\"time_s\"): \"0.002500\" has a decimal point, but line 2 writes a decimal comma",
    ] {
        assert!(err.contains(w), "wanted {w:?} in: {err}");
    }
    // A header with both separators, and decimal commas in a comma file.
    let both = european.replacen("\"time_s\";\"acceleration_m_s2\"", "time_s;acceleration,m_s2", 1);
    let (o, _) = run_record(dir.path(), &both, "", "both");
    assert_exit(&o, 1, "both separators");
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("line 1: the header \"time_s;acceleration,m_s2\" holds both ';' and ','"),
        "{}",
        shown(&o)
    );
    let comma = european
        .replace(';', ",")
        .replacen("\"time_s\",\"acceleration_m_s2\"", "time_s,acceleration_m_s2", 1);
    let (o, _) = run_record(dir.path(), &comma, "", "comma");
    assert_exit(&o, 1, "decimal commas in a comma file");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("line 2: has 4 cells but the header names 2 columns"),
        "{}",
        shown(&o)
    );
}

/// Item 2: `time_ms` and `acceleration_g` (found without any key) are converted into s and m/s²,
/// stated in signal_notes; the same record as the plain file. A unit seatopt does not convert is
/// refused, naming it.
#[test]
fn unit_suffixes_in_the_header_are_converted_and_stated() {
    let dir = tempfile::tempdir().unwrap();
    let (o, plain_out) = run_record(dir.path(), &plain_csv(), "", "plain");
    assert_exit(&o, 0, "plain record");
    let mut in_g = String::from("time_ms,acceleration_g\n");
    for (i, (_, a)) in samples().into_iter().enumerate() {
        in_g.push_str(&format!("{},{:.12}\n", i as f64 * 2.5, a / 9.80665));
    }
    let (o, g_out) = run_record(dir.path(), &in_g, "", "g");
    assert_exit(&o, 0, "a record in ms and g");
    let (notes, seat) = results(&g_out);
    let (_, plain_seat) = results(&plain_out);
    assert!(notes.contains("samples at 400 Hz"), "{notes}");
    assert!(
        notes.contains("column \"time_ms\" read in ms: multiplied by 0.001 into s"),
        "{notes}"
    );
    assert!(
        notes.contains("column \"acceleration_g\" read in g: multiplied by 9.80665 into m/s²"),
        "{notes}"
    );
    let worst = seat
        .iter()
        .zip(&plain_seat)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "seat responses differ by {worst} m/s²");

    // Named by the keys: mm/s² under another stem.
    let mut in_mm = String::from("t_s,az_mm_s2\n");
    for (t, a) in samples() {
        in_mm.push_str(&format!("{t:.6},{:.9}\n", a * 1000.0));
    }
    let (o, mm_out) = run_record(
        dir.path(),
        &in_mm,
        "time_column = \"t_s\"\nacceleration_column = \"az_mm_s2\"",
        "mm",
    );
    assert_exit(&o, 0, "a record in mm/s²");
    let (notes, _) = results(&mm_out);
    assert!(
        notes.contains("column \"az_mm_s2\" read in mm/s²: multiplied by 0.001 into m/s²"),
        "{notes}"
    );

    let feet = in_mm.replacen("az_mm_s2", "az_ft_s2", 1);
    let (o, _) = run_record(
        dir.path(),
        &feet,
        "time_column = \"t_s\"\nacceleration_column = \"az_ft_s2\"",
        "ft",
    );
    assert_exit(&o, 1, "a record in ft/s²");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(
            "floor.csv: line 1: the acceleration column \"az_ft_s2\" is in ft_s2, a unit seatopt does not convert"
        ),
        "{err}"
    );
}

/// Item 3: a record in g under a m/s² header (1 g offset, or a peak below 0.05 m/s²) and an
/// exposure of 8 "s" warn in check and run, naming the file, the key and the slip.
#[test]
fn unit_slips_of_a_record_and_of_an_exposure_warn() {
    let dir = tempfile::tempdir().unwrap();
    let mut gravity = String::from("time_s,acceleration_m_s2\n");
    let mut small = gravity.clone();
    for (t, a) in samples() {
        gravity.push_str(&format!("{t:.6},{:.9}\n", 1.0 + 0.05 * a));
        small.push_str(&format!("{t:.6},{:.9}\n", 0.02 * a));
    }
    for (csv, wanted) in [
        (&gravity, "a record in g with gravity's 1 g offset?"),
        (
            &small,
            "implausibly small for a vehicle floor (below 0.05 m/s²): a record in g?",
        ),
    ] {
        // A fixed amplitude: the "auto" one of so small a floor lies below the foam's table.
        let study = record_study(dir.path(), csv, "");
        let text = std::fs::read_to_string(&study).unwrap();
        let fixed = "strain_amplitude = 0.05";
        std::fs::write(
            &study,
            text.replacen("\nstrain_amplitude = \"auto\"", &format!("\n{fixed}"), 1),
        )
        .unwrap();
        let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
        assert_exit(&o, 0, "check of a record in g");
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            out.contains("warning: ")
                && out.contains("key `signal.path`: ")
                && out.contains("floor.csv: the column \"acceleration_m_s2\" is read in m/s²"),
            "{out}"
        );
        assert!(out.contains(wanted), "wanted {wanted:?} in: {out}");
        let out = dir.path().join("g");
        let o = run(&study, &out, &["--no-plots"]);
        assert_exit(&o, 0, "run of a record in g");
        assert!(String::from_utf8_lossy(&o.stderr).contains(wanted), "{}", shown(&o));
        let (notes, _) = results(&out);
        assert!(notes.contains("warning: ") && notes.contains(wanted), "{notes}");
        // With "auto", the amplitude of so small a floor is refused: the slip goes with the error.
        std::fs::write(&study, text).unwrap();
        let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
        assert_exit(&o, 1, "check of a record in g at the auto amplitude");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("outside the dynamic table") && err.contains("note: ") && err.contains(wanted),
            "{err}"
        );
    }

    let text = study_text("paper.toml", &[("duration_s = 28800.0", "duration_s = 8.0")]);
    let study = write_study(dir.path(), "hours.toml", &text);
    let line = text.lines().position(|l| l == "duration_s = 8.0").unwrap() + 1;
    let expected = format!(
        "hours.toml:{line}: key `excitation.duration_s`: 8 s is implausibly short for a daily exposure (at most 24 s): hours? (8 h = 28800 s)"
    );
    let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
    assert_exit(&o, 0, "check of an exposure in hours");
    assert!(String::from_utf8_lossy(&o.stdout).contains(&expected), "{}", shown(&o));
    let o = run(&study, &dir.path().join("hours"), &["--no-plots"]);
    assert_exit(&o, 0, "run of an exposure in hours");
    assert!(String::from_utf8_lossy(&o.stderr).contains(&expected), "{}", shown(&o));
}
