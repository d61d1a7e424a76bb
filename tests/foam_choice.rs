//! The foam as a design choice (`[design] foam = [...]`, `[[design.point]] foam`, `[[case]] foam`)
//! through the CLI on the shipped study and on variants of the shipped ones: every kind that has
//! designs (monte-carlo factorial, LHS and list, pareto, sensitivity) and every kind that has cases
//! (evaluate, simulate). Each result of a two-foam study is checked against an independent run of
//! a one-foam study (the foam as `[foam]`, the way results were computed before foams could be a
//! choice), so a foam reaches the cushion it names.

mod common;

use common::*;
use polars::prelude::*;
use std::path::Path;

const PU40: &str = "PU 40 (representative)";
const HR55: &str = "HR 55 (constructed)";

fn strings(df: &DataFrame, name: &str) -> Vec<Option<String>> {
    df.column(name)
        .unwrap_or_else(|e| panic!("column {name}: {e}"))
        .str()
        .unwrap()
        .iter()
        .map(|v| v.map(str::to_owned))
        .collect()
}

fn numbers(df: &DataFrame, name: &str) -> Vec<f64> {
    df.column(name)
        .unwrap_or_else(|e| panic!("column {name}: {e}"))
        .cast(&DataType::Float64)
        .unwrap()
        .f64()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect()
}

fn run_ok(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let study = write_study(dir, &format!("{name}.toml"), text);
    let out = dir.join(name);
    let o = run(&study, &out, &[]);
    assert_exit(&o, 0, name);
    out
}

/// The shipped two-foam factorial: six designs, the foam varying slowest, each at its own
/// reference density, and each foam's three designs the numbers of a one-foam study of that foam
/// (same population draws: the same seed), to the last bit.
#[test]
fn shipped_factorial_over_two_foams_equals_one_study_per_foam() {
    let dir = tempfile::tempdir().unwrap();
    let both = run_ok(dir.path(), "both", &shipped_study("foam_choice.toml"));
    let designs = frame(&both.join("designs.parquet"));
    let foams: Vec<String> = strings(&designs, "foam").into_iter().map(Option::unwrap).collect();
    assert_eq!(foams, [PU40, PU40, PU40, HR55, HR55, HR55]);
    assert_eq!(
        numbers(&designs, "density_kg_per_m3"),
        [40.0, 40.0, 40.0, 55.0, 55.0, 55.0]
    );
    assert_eq!(numbers(&designs, "thickness_m"), [0.07, 0.10, 0.13, 0.07, 0.10, 0.13]);
    // Every sample names its design's foam.
    let samples = frame(&both.join("samples.parquet"));
    let ids = numbers(&samples, "design_id");
    for (id, foam) in ids.iter().zip(strings(&samples, "foam")) {
        assert_eq!(foam.as_deref(), Some(foams[*id as usize].as_str()));
    }
    for (k, file) in ["pu40", "hr55"].into_iter().enumerate() {
        // The one-foam study: its foam as [foam], no foam in [design].
        let raw = std::fs::read_to_string(root().join("studies/foam_choice.toml")).unwrap();
        let choice = "foam = [\"foams/pu40.toml\", \"foams/hr55.toml\"]\n";
        assert!(raw.contains(choice));
        let one = raw
            .replace(choice, "")
            .replace("[seat]", &format!("[foam]\nfrom = \"foams/{file}.toml\"\n\n[seat]"));
        let one = absolute_library_paths(&one);
        let out = run_ok(dir.path(), file, &one);
        let single = frame(&out.join("designs.parquet"));
        assert_eq!(single.height(), 3);
        for column in [
            "peak_apparent_mass_kg_p95",
            "seat_value_p50",
            "feasible_share",
            "static_deflection_m_p50",
        ] {
            let (a, b) = (numbers(&designs, column), numbers(&single, column));
            assert_eq!(&a[3 * k..3 * k + 3], &b[..], "{file}: {column}");
        }
    }
    // The terminal names the foam of each design, the report too.
    let report = std::fs::read_to_string(both.join("report.md")).unwrap();
    assert!(report.contains("| design | foam |"), "{report}");
    assert!(report.contains(HR55));
}

/// LHS strata the foam like any variable (each foam in half the designs); a list of points names
/// each point's foam by its path (or name), and a name that is none of the study's is refused
/// with the file, key and rule.
#[test]
fn lhs_strata_and_list_points_choose_foams() {
    let dir = tempfile::tempdir().unwrap();
    let lhs = study_text(
        "foam_choice.toml",
        &[
            ("doe = \"factorial\"", "doe = \"lhs\"\nsamples = 8"),
            (
                "thickness_m = [0.07, 0.10, 0.13]",
                "thickness_m = { min = 0.07, max = 0.13 }",
            ),
            ("size = 500", "size = 50"),
        ],
    );
    let out = run_ok(dir.path(), "lhs", &lhs);
    let designs = frame(&out.join("designs.parquet"));
    let foams = strings(&designs, "foam");
    let hr = foams.iter().filter(|f| f.as_deref() == Some(HR55)).count();
    assert_eq!((foams.len(), hr), (8, 4), "{foams:?}");
    for (f, rho) in foams.iter().zip(numbers(&designs, "density_kg_per_m3")) {
        assert_eq!(rho, if f.as_deref() == Some(HR55) { 55.0 } else { 40.0 });
    }

    let list = study_text(
        "foam_choice.toml",
        &[
            ("doe = \"factorial\"", "doe = \"list\""),
            ("thickness_m = [0.07, 0.10, 0.13]", ""),
            ("size = 500", "size = 50"),
        ],
    ) + "\n[[design.point]]\nname = \"hr thin\"\nfoam = \"foams/hr55.toml\"\nthickness_m = 0.08\n\n\
         [[design.point]]\nname = \"pu by name\"\nfoam = \"PU 40 (representative)\"\n";
    let list = absolute_library_paths(&list);
    let out = run_ok(dir.path(), "list", &list);
    let designs = frame(&out.join("designs.parquet"));
    assert_eq!(
        strings(&designs, "foam"),
        [Some(HR55.to_owned()), Some(PU40.to_owned())]
    );

    let unknown = list.replace("foam = \"PU 40 (representative)\"", "foam = \"foams/hr65.toml\"");
    let path = write_study(dir.path(), "unknown.toml", &unknown);
    let o = run(&path, &dir.path().join("unknown"), &[]);
    assert_exit(&o, 1, "unknown foam");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("unknown.toml") && e.contains("design.point[1].foam"), "{e}");
    assert!(e.contains("none of the study's foams"), "{e}");
    let missing = list.replace("foam = \"PU 40 (representative)\"\n", "");
    let path = write_study(dir.path(), "missing.toml", &missing);
    let o = run(&path, &dir.path().join("missing"), &[]);
    assert_exit(&o, 1, "a point without a foam");
    assert!(String::from_utf8_lossy(&o.stderr).contains("design.point[1].foam"));
}

/// The foam is a categorical gene of NSGA-II: the search explores both foams (its evaluations
/// hold both), the front names its members' foams, and each member's density is a real gene
/// beside it.
#[test]
fn pareto_searches_the_foam_as_a_categorical_gene() {
    let dir = tempfile::tempdir().unwrap();
    let text = study_text(
        "pareto.toml",
        &[
            ("size = 200", "size = 40"),
            ("population = 40", "population = 16"),
            ("generations = 25", "generations = 4"),
            (
                "plate_mass_kg = { min = 5.0, max = 12.0 }",
                "plate_mass_kg = { min = 5.0, max = 12.0 }\nfoam = [\"foams/pu40.toml\", \"foams/hr55.toml\"]",
            ),
        ],
    );
    let out = run_ok(dir.path(), "search", &absolute_library_paths(&text));
    let front = frame(&out.join("front.parquet"));
    assert!(front.height() > 0);
    for f in strings(&front, "foam") {
        assert!(matches!(f.as_deref(), Some(PU40) | Some(HR55)), "{f:?}");
    }
    let archive = frame(&out.join("archive.parquet"));
    let seen: std::collections::BTreeSet<String> = strings(&archive, "foam").into_iter().flatten().collect();
    assert_eq!(seen.len(), 2, "the archive holds designs of both foams: {seen:?}");
    let rho = numbers(&front, "density_kg_per_m3");
    assert!(rho.iter().all(|r| (30.0..=50.0).contains(r)), "{rho:?}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let front_foams: std::collections::BTreeSet<String> = strings(&front, "foam").into_iter().flatten().collect();
    // The report's front table shows the foam where it tells the members apart.
    assert_eq!(
        report.contains("| foam | thickness (mm) |"),
        front_foams.len() > 1,
        "{report}"
    );
}

/// Sensitivity takes the foam as a discrete input: a row named `foam` with indices, and the
/// first-order index of the foam on the peak apparent mass is clearly above zero (HR 55 is 30 %
/// stiffer throughout, so the foam moves the resonance).
#[test]
fn sensitivity_takes_the_foam_as_a_discrete_input() {
    let dir = tempfile::tempdir().unwrap();
    let text = study_text(
        "sensitivity.toml",
        &[
            (
                "[design]",
                "[design]\nfoam = [\"foams/pu40.toml\", \"foams/hr55.toml\"]",
            ),
            (
                "base_samples = 1024",
                "base_samples = 128\ninputs = [\"foam\", \"thickness_m\", \"body_mass_kg\"]",
            ),
            ("bootstrap = 200", "bootstrap = 20"),
        ],
    );
    let text = absolute_library_paths(&text);
    let out = run_ok(dir.path(), "sobol", &text);
    let sobol = frame(&out.join("sobol.parquet"));
    let (input, output) = (strings(&sobol, "input"), strings(&sobol, "output"));
    let (s1, st) = (numbers(&sobol, "s1"), numbers(&sobol, "st"));
    let row = (0..sobol.height())
        .find(|&i| input[i].as_deref() == Some("foam") && output[i].as_deref() == Some("peak_apparent_mass_kg"))
        .expect("a foam row for the peak apparent mass");
    eprintln!("foam on peak |M|: S1 {} ST {}", s1[row], st[row]);
    assert!(s1[row] > 0.05 && st[row] > 0.05, "S1 {} ST {}", s1[row], st[row]);
}

/// `[[case]] foam` gives one case its own foam in evaluate and simulate studies: the case's row
/// names the foam and carries the numbers of a study whose `[foam]` is that foam; a rigid case
/// with a foam is refused.
#[test]
fn a_case_may_have_its_own_foam() {
    let dir = tempfile::tempdir().unwrap();
    let hr = format!("{}/studies/foams/hr55.toml", root().display());
    let two = shipped_study("paper.toml")
        + &format!("\n[[case]]\nname = \"HR 55 cushion\"\nstrain_amplitude = 0.06\nfoam = {{ from = \"{hr}\" }}\n");
    let two = two.replace("outside_table = \"error\"", "outside_table = \"extrapolate\"");
    let out = run_ok(dir.path(), "cases", &two);
    let summary = frame(&out.join("summary.parquet"));
    let foams = strings(&summary, "foam");
    assert_eq!(foams[0], None, "the rigid seat has no foam");
    assert_eq!(foams[2].as_deref(), Some(PU40));
    assert_eq!(foams[4].as_deref(), Some(HR55));
    assert_eq!(numbers(&summary, "density_kg_per_m3")[4], 55.0);
    // The same case in a study of HR 55 alone.
    let alone = shipped_study("paper.toml")
        .replace("foams/pu40.toml", "foams/hr55.toml")
        .replace("outside_table = \"error\"", "outside_table = \"extrapolate\"");
    let out = run_ok(dir.path(), "alone", &alone);
    let single = frame(&out.join("summary.parquet"));
    for column in ["peak_apparent_mass_kg", "peak_frequency_hz", "pre_strain", "seat_value"] {
        assert_eq!(numbers(&summary, column)[4], numbers(&single, column)[2], "{column}");
    }
    // PU 40's cases did not change.
    let base = run_ok(dir.path(), "base", &shipped_study("paper.toml"));
    let base = frame(&base.join("summary.parquet"));
    assert_eq!(
        numbers(&summary, "peak_apparent_mass_kg")[..4],
        numbers(&base, "peak_apparent_mass_kg")[..]
    );

    // Simulate: the case's cushion is simulated in the foam it names.
    let sim = shipped_study("simulate_em6.toml");
    let sim_text = sim.clone() + &format!("\n[[case]]\nname = \"HR 55\"\nfoam = \"{hr}\"\n");
    let out = run_ok(dir.path(), "sim", &sim_text);
    let summary = frame(&out.join("summary.parquet"));
    let foams = strings(&summary, "foam");
    assert_eq!(foams.last().unwrap().as_deref(), Some(HR55));
    let vdv = numbers(&summary, "seat_vdv_m_s1_75");
    let n = vdv.len();
    assert!(
        vdv[n - 1].is_finite() && vdv[..n - 1].iter().all(|v| (v - vdv[n - 1]).abs() > 1e-9),
        "{vdv:?}"
    );

    // A rigid case with a foam has no meaning.
    let rigid = shipped_study("paper.toml").replace(
        "name = \"rigid seat\"\ncushion = false",
        &format!("name = \"rigid seat\"\ncushion = false\nfoam = \"{hr}\""),
    );
    let path = write_study(dir.path(), "rigid.toml", &rigid);
    let o = run(&path, &dir.path().join("rigid"), &[]);
    assert_exit(&o, 1, "a rigid case with a foam");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("case[0].foam") && e.contains("cushion = false"), "{e}");
}

/// A bad value inside a foam a `[design] foam` list includes is reported at its line in that
/// foam's file; two foams of one name are refused (the tables tell foams apart by name).
#[test]
fn bad_foam_choices_are_named_in_their_file() {
    let dir = tempfile::tempdir().unwrap();
    let bad = std::fs::read_to_string(root().join("studies/foams/hr55.toml"))
        .unwrap()
        .replacen("alpha = 0.35", "alpha = 1.35", 1);
    std::fs::create_dir_all(dir.path().join("foams")).unwrap();
    std::fs::write(dir.path().join("foams/bad.toml"), &bad).unwrap();
    let line = bad.lines().position(|l| l == "alpha = 1.35").unwrap() + 1;
    let text = shipped_study("foam_choice.toml").replace(
        &format!("\"{}/studies/foams/hr55.toml\"", root().display()),
        "\"foams/bad.toml\"",
    );
    let path = write_study(dir.path(), "bad.toml", &text);
    let o = run(&path, &dir.path().join("bad"), &[]);
    assert_exit(&o, 1, "an inadmissible foam choice");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains(&format!("bad.toml:{line}")), "line {line}: {e}");
    assert!(e.contains("design.foam[1].dynamic[0].alpha"), "{e}");

    let twice = shipped_study("foam_choice.toml").replace("foams/hr55.toml", "foams/pu40.toml");
    let path = write_study(dir.path(), "twice.toml", &twice);
    let o = run(&path, &dir.path().join("twice"), &[]);
    assert_exit(&o, 1, "one foam twice");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("design.foam[1]") && e.contains("a second time"), "{e}");
}
