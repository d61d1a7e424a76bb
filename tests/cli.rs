//! CLI tests: the real `seatopt` binary on the shipped study files and on broken copies of them.

mod common;

use polars::prelude::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn seatopt(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_seatopt"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("binary runs")
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn paper_text() -> String {
    common::inlined_study("paper.toml")
}

fn read(path: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(path).unwrap()).finish().unwrap()
}

fn col_f64(df: &DataFrame, name: &str) -> Vec<f64> {
    df.column(name).unwrap().f64().unwrap().into_no_null_iter().collect()
}

#[test]
fn run_paper_study_writes_curves_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = seatopt(
        &[
            "run",
            repo().join("studies/paper.toml").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        dir.path(),
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "stdout {stdout}\nstderr {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("rigid seat") && stdout.contains("peak |M|"), "{stdout}");

    let curves = read(&out.join("curves.parquet"));
    for c in [
        "case",
        "frequency_hz",
        "apparent_mass_re_kg",
        "apparent_mass_im_kg",
        "apparent_mass_abs_kg",
        "apparent_mass_phase_deg",
        "transmissibility_abs",
        "transmissibility_phase_deg",
    ] {
        assert!(curves.column(c).is_ok(), "curves.parquet lacks {c}");
    }
    assert_eq!(curves.height(), 4 * 400);

    let summary = read(&out.join("summary.parquet"));
    for c in [
        "case",
        "peak_apparent_mass_kg",
        "peak_frequency_hz",
        "peak_transmissibility",
        "peak_transmissibility_frequency_hz",
        "pre_strain",
        "strain_amplitude",
        "static_deflection_m",
    ] {
        assert!(summary.column(c).is_ok(), "summary.parquet lacks {c}");
    }
    let case = summary.column("case").unwrap().str().unwrap();
    let names: Vec<&str> = (0..case.len()).map(|i| case.get(i).unwrap()).collect();
    assert_eq!(
        names,
        [
            "rigid seat",
            "foam cushion, amplitude 0.02",
            "foam cushion, amplitude 0.06",
            "foam cushion, amplitude 0.10"
        ]
    );
    let peak = col_f64(&summary, "peak_apparent_mass_kg");
    let freq = col_f64(&summary, "peak_frequency_hz");
    // Hou (2014): with the cushion the peak apparent mass is about twice the rigid-seat peak, at a
    // slightly lower frequency; model.md §4 expects ~97 kg near 4.3 Hz and ~180 kg near 3.9 Hz.
    assert!(
        (peak[0] - 97.0).abs() < 3.0 && (freq[0] - 4.3).abs() < 0.15,
        "rigid {} kg at {} Hz",
        peak[0],
        freq[0]
    );
    assert!(
        (peak[3] - 180.0).abs() < 8.0 && (freq[3] - 3.9).abs() < 0.15,
        "cushion {} kg at {} Hz",
        peak[3],
        freq[3]
    );
    for i in 1..4 {
        let ratio = peak[i] / peak[0];
        assert!((1.6..2.4).contains(&ratio), "case {i}: ratio {ratio}");
        assert!(
            freq[i] < freq[0] && freq[i] > 0.85 * freq[0],
            "case {i}: {} Hz vs rigid {} Hz",
            freq[i],
            freq[0]
        );
    }
    // Pre-strain derived from the seat load: 0.83 · 75 kg · g / 0.111 m² on the static curve ≈ 0.50.
    let pre = summary.column("pre_strain").unwrap().f64().unwrap();
    assert!(pre.get(0).is_none());
    assert!((pre.get(3).unwrap() - 0.5).abs() < 1e-3);
    let deflection = summary
        .column("static_deflection_m")
        .unwrap()
        .f64()
        .unwrap()
        .get(3)
        .unwrap();
    assert!((deflection - 0.05).abs() < 1e-4);
}

#[test]
fn default_output_folder_is_results_study_name() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), paper_text()).unwrap();
    let o = seatopt(&["run", "s.toml", "--quiet"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("results/paper/summary.parquet").exists());
    assert!(dir.path().join("results/paper/curves.parquet").exists());
}

#[test]
fn check_prints_resolved_operating_points() {
    let o = seatopt(&["check", "studies/paper.toml"], &repo());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(s.contains("pre-strain 0.49997 (auto, from the seat load)"), "{s}");
    assert!(s.contains("static deflection 50.00 mm"), "{s}");
    assert!(s.contains("k = 39996.8 Pa"), "{s}");
    assert!(s.contains("rigid seat (no cushion)"), "{s}");
}

/// A broken copy of the paper study; `expect` are fragments the error message must contain.
fn assert_refused(name: &str, text: &str, expect: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    for cmd in ["check", "run"] {
        let o = seatopt(&[cmd, file.to_str().unwrap()], dir.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{name}: {cmd} should fail");
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(
            err.contains(&format!("{name}.toml")),
            "{name}: message must name the file: {err}"
        );
        for e in expect {
            assert!(err.contains(e), "{name}: message must contain {e:?}: {err}");
        }
        assert!(!dir.path().join("results").exists(), "{name}: nothing may be written");
    }
}

#[test]
fn unknown_key_is_refused() {
    // Both as one file and as shipped (foam and occupant from the library): the study is then
    // read merged with its includes, and the error still points at the study's own line.
    for t in [paper_text(), common::shipped_study("paper.toml")] {
        let t = t.replace("plate_mass_kg = 8.1", "plate_mass_kg = 8.1\nplate_mass_lb = 17.9");
        let line = t.lines().position(|l| l == "plate_mass_lb = 17.9").unwrap() + 1;
        assert_refused(
            "unknown_key",
            &t,
            &[
                "unknown key `plate_mass_lb`; did you mean `plate_mass_kg`?",
                "seat.plate_mass_lb",
                &format!("unknown_key.toml:{line}:"),
            ],
        );
    }
}

#[test]
fn wrong_unit_type_is_refused() {
    let t = paper_text().replace("thickness_m = 0.100", "thickness_m = \"100 mm\"");
    assert_refused(
        "wrong_type",
        &t,
        &["seat.thickness_m", "invalid type: string \"100 mm\""],
    );
}

#[test]
fn non_monotone_static_curve_is_refused() {
    let t = paper_text().replace("0.60, 0.70, 0.80]", "0.60, 0.55, 0.80]");
    assert_refused(
        "non_monotone",
        &t,
        &["foam.static_curve", "strain must be strictly increasing"],
    );
}

#[test]
fn alpha_above_one_is_refused() {
    let t = paper_text().replacen("alpha = 0.40", "alpha = 1.2", 1);
    assert_refused("alpha", &t, &["foam.dynamic[0].alpha", "0 < alpha < 1", "alpha = 1.2"]);
}

#[test]
fn negative_mass_is_refused() {
    let t = paper_text().replacen("mass_kg = 42.0", "mass_kg = -42.0", 1);
    assert_refused(
        "negative_mass",
        &t,
        &["occupant.branch[0].mass_kg", "must be a finite number > 0, got -42"],
    );
}

/// The shipped foam's table covers the pre-strains the static curve reaches, so these tests leave
/// it on the amplitude axis: one case at strain amplitude 0.5.
fn paper_text_beyond_the_table() -> String {
    let t = paper_text().replace(
        "name = \"foam cushion, amplitude 0.02\"\nstrain_amplitude = 0.02",
        "name = \"foam cushion, amplitude 0.02\"\nstrain_amplitude = 0.5",
    );
    assert!(t.contains("strain_amplitude = 0.5"));
    t
}

#[test]
fn operating_point_outside_the_table_is_refused_under_error_policy() {
    assert_refused(
        "outside",
        &paper_text_beyond_the_table(),
        &[
            "strain_amplitude 0.5 is outside the dynamic table",
            "outside_table = \"extrapolate\"",
            "\"clamp\"",
        ],
    );
}

#[test]
fn clamp_policy_flags_the_case() {
    let dir = tempfile::tempdir().unwrap();
    let t = paper_text_beyond_the_table().replace("outside_table = \"error\"", "outside_table = \"clamp\"");
    std::fs::write(dir.path().join("c.toml"), t).unwrap();
    let o = seatopt(&["run", "c.toml", "--out", "o"], dir.path());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(s.contains("clamped: strain_amplitude 0.5"), "{s}");
    let summary = read(&dir.path().join("o/summary.parquet"));
    let flags = summary.column("operating_point_clamped").unwrap().str().unwrap();
    assert!(
        flags.get(0).is_none()
            && flags
                .get(1)
                .unwrap()
                .contains("strain_amplitude 0.5 clamped to table edge")
    );
}

/// Without an `outside_table` key the constants are continued (the default of every kind): the
/// case runs, says so in the terminal and in `operating_point_extrapolated`, and its foam is
/// softer than at the edge (Kraus: softening with amplitude) but not frozen there.
#[test]
fn extrapolation_is_the_default_and_is_flagged() {
    let dir = tempfile::tempdir().unwrap();
    let t = paper_text_beyond_the_table().replace("outside_table = \"error\"\n", "");
    assert!(!t.contains("outside_table"));
    std::fs::write(dir.path().join("x.toml"), &t).unwrap();
    let o = seatopt(&["run", "x.toml", "--out", "x"], dir.path());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        s.contains("outside the foam table: strain_amplitude 0.5 continued from table edge"),
        "{s}"
    );
    let x = read(&dir.path().join("x/summary.parquet"));
    let flags = x.column("operating_point_extrapolated").unwrap().str().unwrap();
    assert!(
        flags.get(0).is_none() && flags.get(1).unwrap().contains("distance"),
        "{flags:?}"
    );
    assert!(flags.get(2).is_none() && flags.get(3).is_none());
    // Case 1 at amplitude 0.5, case 3 at 0.10 (same pre-strain): softer beyond the table.
    let k = x.column("k_pa").unwrap().f64().unwrap();
    let (beyond, inside) = (k.get(1).unwrap(), k.get(3).unwrap());
    assert!(beyond.is_finite() && beyond < inside, "{beyond} vs {inside}");
}

#[test]
fn misspelt_table_and_duplicate_key_are_named() {
    let t = paper_text()
        .replace("[occupant]\n", "[occupants]\n")
        .replace("[[occupant.branch]]", "[[occupants.branch]]");
    assert_refused(
        "misspelt_table",
        &t,
        &["unknown table [occupants]; did you mean [occupant]?"],
    );
    let t = paper_text().replacen("plate_mass_kg = 8.1", "plate_mass_kg = 8.1\nplate_mass_kg = 9.0", 1);
    assert_refused("duplicate_key", &t, &["duplicate key `plate_mass_kg`"]);
}

#[test]
fn incomplete_raw_branch_says_what_is_missing() {
    let t = paper_text().replacen(
        "frequency_hz = 5.0\ndamping_ratio = 0.40",
        "stiffness_n_per_m = 41452.3",
        1,
    );
    assert_ne!(t, paper_text(), "the paper occupant's first branch changed");
    assert_refused(
        "raw_branch",
        &t,
        &[
            "occupant.branch[0]",
            "raw form: damping_n_s_per_m (N·s/m, ≥ 0) is missing",
        ],
    );
}

/// A `[[case]]` density slip (400 for 40 kg/m³) makes the computed pre-strain fall outside the
/// foam's table: the error names the density the case gives, not the `pre_strain` it never set
/// (nor the contact area it takes from `[seat]`), and the density's unit-slip warning goes with it.
#[test]
fn a_density_slip_is_blamed_on_the_density_not_the_pre_strain() {
    let dir = tempfile::tempdir().unwrap();
    let case = "name = \"foam cushion, amplitude 0.02\"\nstrain_amplitude = 0.02\n";
    let text = common::study_text("paper.toml", &[(case, &format!("{case}density_kg_per_m3 = 400.0\n"))]);
    let study = common::write_study(dir.path(), "density.toml", &text);
    let line = text.lines().position(|l| l == "density_kg_per_m3 = 400.0").unwrap() + 1;
    let o = seatopt(&["check", study.to_str().unwrap()], dir.path());
    common::assert_exit(&o, 1, "check of a density slip");
    let err = String::from_utf8_lossy(&o.stderr);
    let first = err.lines().next().unwrap();
    assert!(
        first.starts_with(&format!(
            "error: {}:{line}: key `case[1].density_kg_per_m3`: case \"foam cushion, amplitude 0.02\": \
             density_kg_per_m3 = 400 kg/m³ (the foam's own is 40 kg/m³)",
            study.display()
        )),
        "{err}"
    );
    assert!(
        first.contains("pre_strain 0.001833 is outside the dynamic table"),
        "{err}"
    );
    assert!(!err.contains("key `case[1].pre_strain`"), "{err}");
    assert!(
        err.contains(&format!(
            "note: {}:{line}: key `case[1].density_kg_per_m3`: 400 kg/m³ is implausible",
            study.display()
        )),
        "{err}"
    );

    // A density slip the other way scales the static curve below the seat stress: the density too.
    let text = common::study_text("paper.toml", &[(case, &format!("{case}density_kg_per_m3 = 1.0\n"))]);
    let study = common::write_study(dir.path(), "light.toml", &text);
    let o = seatopt(&["check", study.to_str().unwrap()], dir.path());
    common::assert_exit(&o, 1, "check of a light density slip");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(
            "key `case[1].density_kg_per_m3`: case \"foam cushion, amplitude 0.02\": density_kg_per_m3 = 1 kg/m³"
        ) && err.contains("stress 5500 Pa is outside the static curve (0 .. 16.25 Pa)"),
        "{err}"
    );

    // The same density in [seat]: blamed there, for every case that takes it.
    let text = common::study_text(
        "paper.toml",
        &[(
            "plate_mass_kg = 8.1\n",
            "plate_mass_kg = 8.1\ndensity_kg_per_m3 = 400.0\n",
        )],
    );
    let study = common::write_study(dir.path(), "seat.toml", &text);
    let o = seatopt(&["check", study.to_str().unwrap()], dir.path());
    common::assert_exit(&o, 1, "check of a [seat] density slip");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("key `seat.density_kg_per_m3`: case \"foam cushion"),
        "{err}"
    );

    // The foam's own density with too small a contact area: the contact area is the cause.
    let text = common::study_text(
        "paper.toml",
        &[(
            case,
            "name = \"foam cushion, amplitude 0.02\"\nstrain_amplitude = 0.02\ncontact_area_m2 = 0.01\n",
        )],
    );
    let study = common::write_study(dir.path(), "area.toml", &text);
    let o = seatopt(&["check", study.to_str().unwrap()], dir.path());
    common::assert_exit(&o, 1, "check of a small contact area");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("key `case[1].contact_area_m2`: case \"foam cushion, amplitude 0.02\": seat load"),
        "{err}"
    );
}
