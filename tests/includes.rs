//! Foam, occupant and population libraries (`from = "foams/pu40.toml"`): the shipped studies mean
//! what they meant as single files, errors name the included file and its line, and a results
//! folder carries the included files so that it rebuilds its study without them.

mod common;

use common::*;
use seatopt::study::Study;
use std::path::Path;

fn shipped_with_includes() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root().join("studies"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter(|p| std::fs::read_to_string(p).unwrap().contains("\nfrom = \""))
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn shipped_studies_use_the_libraries_and_mean_what_one_file_would() {
    let names = shipped_with_includes();
    // Every study with a foam, an occupant or a drawn population takes it from the library.
    for expected in [
        "paper.toml",
        "population.toml",
        "pareto.toml",
        "sensitivity.toml",
        "simulate_em6.toml",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "{expected} uses no library file: {names:?}"
        );
    }
    for name in &names {
        let path = root().join("studies").join(name);
        let included = Study::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!included.source.includes.is_empty(), "{name}");
        let inlined = Study::from_toml(&path, &inlined_study(name)).unwrap_or_else(|e| panic!("{name} inlined: {e}"));
        assert!(inlined.source.includes.is_empty());
        // Everything but the provenance is the same study. Compared as Debug text: a study holds
        // NaN for "not set" (an excitation level without a design variable), and NaN != NaN.
        let mut same = inlined.clone();
        same.source = included.source.clone();
        let (a, b) = (format!("{same:?}"), format!("{included:?}"));
        if a != b {
            // The texts are long: show where they part.
            let at = a
                .bytes()
                .zip(b.bytes())
                .position(|(x, y)| x != y)
                .unwrap_or(a.len().min(b.len()));
            let around = |t: &str| {
                t.get(at.saturating_sub(120)..(at + 120).min(t.len()))
                    .unwrap_or("")
                    .to_owned()
            };
            panic!(
                "{name}: the study with its includes differs from its inlined text:\n  inlined: ...{}...\n  included: ...{}...",
                around(&a),
                around(&b)
            );
        }
        assert_ne!(
            inlined.source.sha256, included.source.sha256,
            "the hash covers the included files"
        );
    }
}

/// A study in `dir` including `foam.toml` (written with `foam`) beside `extra` keys.
fn foam_study(dir: &Path, foam: &str, extra: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("foam.toml"), foam).unwrap();
    let text = shipped_study("paper.toml").replace(
        &format!("from = \"{}/foams/pu40.toml\"", root().join("studies").display()),
        &format!("from = \"foam.toml\"{extra}"),
    );
    assert!(text.contains("from = \"foam.toml\""));
    write_study(dir, "s.toml", &text)
}

fn check(study: &Path) -> (bool, String) {
    let o = bin().args(["check", study.to_str().unwrap()]).output().unwrap();
    (o.status.success(), shown(&o))
}

#[test]
fn errors_name_the_included_file_and_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let pu40 = std::fs::read_to_string(root().join("studies/foams/pu40.toml")).unwrap();
    let line_of = |text: &str, needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;

    // A rule broken in the included file: reported there.
    let bad = pu40.replacen("density_kg_per_m3 = 40.0", "density_kg_per_m3 = -40.0", 1);
    let study = foam_study(dir.path(), &bad, "");
    let (ok, out) = check(&study);
    assert!(!ok, "{out}");
    let at = format!(
        "foam.toml:{}: key `foam.density_kg_per_m3`",
        line_of(&bad, "density_kg_per_m3")
    );
    assert!(out.contains(&at), "expected {at:?} in {out}");

    // An unknown key in the included file: a syntax error there.
    let bad = pu40.replacen("density_exponent = 2.0", "density_exponent = 2.0\ndensty = 1.0", 1);
    let study = foam_study(dir.path(), &bad, "");
    let (ok, out) = check(&study);
    assert!(!ok, "{out}");
    let at = format!("foam.toml:{}", line_of(&bad, "densty"));
    assert!(out.contains(&at) && out.contains("densty"), "expected {at:?} in {out}");

    // A bad override beside `from`: reported in the study, at its line.
    let study = foam_study(dir.path(), &pu40, "\ndensity_kg_per_m3 = 0.0");
    let (ok, out) = check(&study);
    assert!(!ok, "{out}");
    let text = std::fs::read_to_string(&study).unwrap();
    let at = format!(
        "s.toml:{}: key `foam.density_kg_per_m3`",
        line_of(&text, "density_kg_per_m3 = 0.0")
    );
    assert!(out.contains(&at), "expected {at:?} in {out}");

    // A missing file: the study's `from` line.
    std::fs::remove_file(dir.path().join("foam.toml")).unwrap();
    let (ok, out) = check(&study);
    assert!(!ok, "{out}");
    let at = format!(
        "s.toml:{}: key `foam.from`: cannot read",
        line_of(&text, "from = \"foam.toml\"")
    );
    assert!(out.contains(&at), "expected {at:?} in {out}");

    // An override that is fine changes the study.
    let study = foam_study(dir.path(), &pu40, "\ndensity_kg_per_m3 = 45.0");
    let (ok, out) = check(&study);
    assert!(ok, "{out}");
    let s = Study::load(&study).unwrap();
    let plain = Study::load(foam_study(dir.path(), &pu40, "")).unwrap();
    assert_ne!(s.foam, plain.foam, "the override took effect");
}

#[test]
fn results_carry_the_included_files_and_rebuild_without_them() {
    let dir = tempfile::tempdir().unwrap();
    let pu40 = std::fs::read_to_string(root().join("studies/foams/pu40.toml")).unwrap();
    let study = foam_study(dir.path(), &pu40, "");
    let out = dir.path().join("out");
    let o = run(&study, &out, &["--quiet"]);
    assert_exit(&o, 0, "paper study with a local foam file");
    let kv = seatopt::output::parquet::key_value_metadata(&out.join("summary.parquet")).unwrap();
    let get = |k: &str| kv.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
    let includes: Vec<seatopt::study::include::IncludedSource> =
        serde_json::from_str(&get("seatopt.study_includes").expect("seatopt.study_includes")).unwrap();
    let sections: Vec<&str> = includes.iter().map(|i| i.section.as_str()).collect();
    assert_eq!(sections, ["foam", "occupant"]);
    assert_eq!(includes[0].from, "foam.toml");
    assert_eq!(includes[0].text, pu40);
    assert_eq!(includes[0].sha256, seatopt::study::include::sha256_hex(&pu40));
    let loaded = Study::load(&study).unwrap();
    assert_eq!(
        get("seatopt.study_sha256").as_deref(),
        Some(loaded.source.sha256.as_str())
    );

    // The foam file changes: the folder's report still rebuilds the study it was run with ...
    std::fs::write(
        dir.path().join("foam.toml"),
        pu40.replace("density_kg_per_m3 = 40.0", "density_kg_per_m3 = 48.0"),
    )
    .unwrap();
    let o = bin().args(["plot", out.to_str().unwrap()]).output().unwrap();
    assert_exit(&o, 0, "plot after the library changed");
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        report.contains("Included file foam.toml"),
        "the report lists the included file"
    );
    // ... and the changed file is a changed study: a rerun does not take the old results as its own.
    let changed = Study::load(&study).unwrap();
    assert_ne!(changed.source.sha256, loaded.source.sha256);
}

/// A field missing from a section that includes a file is the study's problem: the error names
/// the study's section, not a key of the included file that happens to start the table.
#[test]
fn a_missing_field_beside_from_is_reported_in_the_study() {
    let dir = tempfile::tempdir().unwrap();
    let text = shipped_study("population.toml").replace("size = 2000\n", "");
    let study = write_study(dir.path(), "nosize.toml", &text);
    let (ok, out) = check(&study);
    assert!(!ok, "{out}");
    let line = text.lines().position(|l| l == "[population]").unwrap() + 1;
    assert!(
        out.contains(&format!("nosize.toml:{line}: key `population`: missing field `size`")),
        "{out}"
    );
}

/// An empty table's missing field is that table's (the error's position is its header), not the
/// document's: `key ``` named nothing.
#[test]
fn a_missing_field_of_an_empty_table_names_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "[study]\nname = \"x\"\nkind = \"evaluate\"\n\n[occupant]\nfrom = \"{}/occupants/paper.toml\"\n\n[seat]\n\n[[case]]\nname = \"rigid seat\"\ncushion = false\n",
        root().join("studies").display()
    );
    let study = write_study(dir.path(), "empty_seat.toml", &text);
    let (ok, out) = check(&study);
    assert!(!ok, "{out}");
    assert!(
        out.contains("empty_seat.toml:8: key `seat`: missing field `plate_mass_kg`"),
        "{out}"
    );
}
