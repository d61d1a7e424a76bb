//! `seatopt fit-body`, `seatopt fit-foam` and identification studies on the shipped data, and on
//! broken data files.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn seatopt(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_seatopt")).args(args).output().unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn fit_body_on_the_shipped_data_recovers_the_generating_body() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("occupant.toml");
    let data = root().join("studies/data/body_apparent_mass.csv");
    let (ok, stdout, stderr) = seatopt(&["fit-body", data.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("std. error") && stdout.contains("Correlation"),
        "{stdout}"
    );
    // The block parses as TOML and carries two raw branches near the generating 5.0 and 10.5 Hz.
    let block: toml::Value = toml::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let branches = block["occupant"]["branch"].as_array().unwrap();
    assert_eq!(branches.len(), 2);
    let f = |b: &toml::Value| {
        let (m, k) = (
            b["mass_kg"].as_float().unwrap(),
            b["stiffness_n_per_m"].as_float().unwrap(),
        );
        (k / m).sqrt() / (2.0 * std::f64::consts::PI)
    };
    let mut fs = [f(&branches[0]), f(&branches[1])];
    fs.sort_by(f64::total_cmp);
    assert!((fs[0] - 5.0).abs() < 0.15 && (fs[1] - 10.5).abs() < 0.32, "{fs:?}");
}

#[test]
fn fit_foam_on_the_shipped_data_writes_rows_and_curves() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dynamic.toml");
    let data = root().join("studies/data/foam_dynamic.csv");
    let (ok, _, stderr) = seatopt(&["fit-foam", data.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let rows: toml::Value = toml::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(rows["foam"]["dynamic"].as_array().unwrap().len(), 9);
    assert!(dir.path().join("foam_fit_curves.parquet").exists());
}

#[test]
fn identification_studies_run_and_write_their_files() {
    let dir = tempfile::tempdir().unwrap();
    for (study, files) in [
        (
            "identify_body.toml",
            ["fit.toml", "report.txt", "curves.parquet", "parameters.parquet"],
        ),
        (
            "identify_foam.toml",
            ["dynamic.toml", "report.txt", "curves.parquet", "constants.parquet"],
        ),
    ] {
        let out = dir.path().join(study);
        let path = root().join("studies").join(study);
        let (ok, _, stderr) = seatopt(&["run", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        assert!(ok, "{study}: {stderr}");
        for f in files {
            assert!(out.join(f).exists(), "{study}: {f}");
        }
    }
}

#[test]
fn bad_data_is_an_error_naming_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "unsorted.csv",
            "frequency_hz,magnitude_kg,phase_deg\n1.0,60,0\n3.0,70,-10\n2.0,65,-5\n",
            ":4:",
        ),
        (
            "negative.csv",
            "frequency_hz,magnitude_kg,phase_deg\n1.0,60,0\n2.0,-65,-5\n",
            ":3:",
        ),
        ("missing.csv", "frequency_hz,magnitude_kg\n1.0,60\n2.0,65\n", ":1:"),
    ];
    for (name, text, line) in cases {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let (ok, _, stderr) = seatopt(&["fit-body", p.to_str().unwrap()]);
        assert!(!ok);
        assert!(stderr.contains(name) && stderr.contains(line), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

/// With `--static-curve`, fit-foam takes k from the curve's tangent and fits the continuation law
/// to the fitted rows: the report gives each parameter with its standard error, and the commented
/// `[foam.continuation]` block in the rows' file parses once uncommented. `--c1-pa` beside it is a
/// usage error.
#[test]
fn fit_foam_with_a_static_curve_fits_the_continuation() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dynamic.toml");
    let data = root().join("studies/data/foam_dynamic.csv");
    let curve = root().join("studies/foams/pu40.toml");
    let args = [
        "fit-foam",
        data.to_str().unwrap(),
        "--static-curve",
        curve.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let (ok, stdout, stderr) = seatopt(&args);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("Continuation outside the fitted rows"), "{stdout}");
    assert!(
        stdout.contains("pre-strain exponent beta") && stdout.contains(" ± "),
        "{stdout}"
    );
    assert!(stdout.contains("Kraus critical amplitude"), "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("# [foam.continuation]"), "{text}");
    let uncommented: String = text
        .lines()
        .map(|l| {
            let block = ["# [foam.continuation]", "# k = ", "# c1 = ", "# excess = "];
            if block.iter().any(|b| l.starts_with(b)) {
                &l[2..]
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let v: toml::Value = toml::from_str(&uncommented).unwrap();
    let k = &v["foam"]["continuation"]["k"];
    let beta = k["pre_strain_exponent"].as_float().unwrap();
    assert!(beta.is_finite(), "{k}");
    assert!(k.get("kraus_critical_amplitude").is_some(), "{k}");

    let (ok, _, stderr) = seatopt(&[
        "fit-foam",
        data.to_str().unwrap(),
        "--static-curve",
        curve.to_str().unwrap(),
        "--c1-pa",
        "100",
    ]);
    assert!(
        !ok && stderr.contains("--static-curve") && stderr.contains("give one of them"),
        "{stderr}"
    );
}
