//! Monte-carlo studies: reproducibility (threads, seeds), statistics against a recomputation from
//! samples.parquet, and agreement of single samples with evaluate runs.

mod common;

use polars::prelude::*;
use seatopt::algo::stats::RELATIVE_ACCURACY;
use seatopt::exec::{RunOptions, Silent, run_study};
use seatopt::study::objectives::{Objective, Objectives};
use seatopt::study::population::OccupantSample;
use seatopt::study::{Study, StudyKind};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(name: &str) -> String {
    common::inlined_study(name)
}

/// studies/population.toml cut to `size` occupants in blocks of 64 (several blocks, several threads).
fn small_population(size: u64) -> String {
    read("population.toml")
        .replace("size = 2000", &format!("size = {size}"))
        .replace("[constraints]", "[monte_carlo]\nblock_size = 64\n\n[constraints]")
}

fn load(text: &str) -> Study {
    Study::from_toml(&root().join("studies/test.toml"), text).unwrap()
}

/// One row of samples.parquet, as the tests compare it.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    occupant: OccupantSample,
    /// The softening factor (branch frequencies in samples.parquet already carry it).
    frequency_factor: f64,
    objectives: Objectives,
    pre_strain: f64,
    strain_amplitude: f64,
    k_pa: f64,
    status: String,
    reason: Option<String>,
}

/// The tables a monte-carlo run wrote.
struct Tables {
    rows: Vec<Row>,
    designs: DataFrame,
}

fn read_parquet(path: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(path).unwrap()).finish().unwrap()
}

fn f64s(df: &DataFrame, name: &str) -> Vec<f64> {
    let c = df.column(name).unwrap().f64().unwrap();
    (0..c.len()).map(|i| c.get(i).unwrap_or(f64::NAN)).collect()
}

/// Run the study text through the library entry point of `seatopt run` (the executor), on a pool
/// of `threads`, into a temporary folder; read back what it wrote.
fn run_with_threads(text: &str, threads: usize) -> Tables {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("study.toml");
    std::fs::write(&study, text).unwrap();
    let out = dir.path().join("out");
    let options = RunOptions {
        out: Some(out.clone()),
        quiet: true,
        no_plots: true,
        ..RunOptions::default()
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let report = pool.install(|| run_study(&study, &options, &mut Silent)).unwrap();
    assert_eq!(report.outcome, seatopt::exec::Outcome::Finished);
    let samples = read_parquet(&out.join("samples.parquet"));
    let branches = (1..)
        .take_while(|b| samples.column(&format!("branch{b}_mass_fraction")).is_ok())
        .count();
    let col = |n: &str| f64s(&samples, n);
    let (mass, load, factor) = (col("body_mass_kg"), col("seat_load_fraction"), col("frequency_factor"));
    // These studies have no [signal], [exposure] or [suspension]: the columns of those objectives
    // are not written (NaN here).
    let objectives: Vec<Vec<f64>> = Objective::ALL
        .iter()
        .map(|o| {
            if !Objective::measured(false).any(|m| m == *o) {
                assert!(
                    samples.column(o.column()).is_err(),
                    "{} written without a signal",
                    o.column()
                );
                vec![f64::NAN; samples.height()]
            } else {
                col(o.column())
            }
        })
        .collect();
    let branch: Vec<[Vec<f64>; 3]> = (1..=branches)
        .map(|b| {
            [
                col(&format!("branch{b}_mass_fraction")),
                col(&format!("branch{b}_frequency_hz")),
                col(&format!("branch{b}_damping_ratio")),
            ]
        })
        .collect();
    let status = samples.column("status").unwrap().str().unwrap().clone();
    let reason = samples.column("reason").unwrap().str().unwrap().clone();
    let (pre, amp, k) = (col("pre_strain"), col("strain_amplitude"), col("k_pa"));
    let rows = (0..samples.height())
        .map(|i| Row {
            occupant: OccupantSample {
                body_mass_kg: mass[i],
                seat_load_fraction: load[i],
                branches: branch.iter().map(|b| (b[0][i], b[1][i] / factor[i], b[2][i])).collect(),
            },
            frequency_factor: factor[i],
            objectives: Objectives::from_array(std::array::from_fn(|j| objectives[j][i])),
            pre_strain: pre[i],
            strain_amplitude: amp[i],
            k_pa: k[i],
            status: status.get(i).unwrap().to_owned(),
            reason: reason.get(i).map(str::to_owned),
        })
        .collect();
    Tables {
        rows,
        designs: read_parquet(&out.join("designs.parquet")),
    }
}

/// Rows compared bit for bit (Debug prints NaN and every digit of a float).
fn fingerprint(rows: &[Row]) -> Vec<String> {
    rows.iter().map(|r| format!("{r:?}")).collect()
}

/// One statistic column of designs.parquet.
fn design_stat(designs: &DataFrame, objective: Objective, statistic: &str) -> Vec<f64> {
    f64s(designs, &format!("{}_{statistic}", objective.column()))
}

#[test]
fn samples_are_identical_for_one_and_two_threads_and_across_runs() {
    let text = small_population(300);
    let one = run_with_threads(&text, 1);
    let two = run_with_threads(&text, 2);
    let again = run_with_threads(&text, 2);
    assert_eq!(one.rows.len(), 300);
    assert_eq!(fingerprint(&one.rows), fingerprint(&two.rows));
    assert_eq!(fingerprint(&two.rows), fingerprint(&again.rows));
    assert!(one.designs.equals_missing(&two.designs));
    // A different seed gives a different population.
    let three = run_with_threads(&text.replace("seed = 2014", "seed = 2015"), 2);
    assert_ne!(fingerprint(&one.rows), fingerprint(&three.rows));
}

/// The grid pass that keeps no curve (the one Monte Carlo runs use) gives the objectives of the
/// one that does, bit for bit, for bodies of one to five branches (five takes the general path).
#[test]
fn objectives_without_the_curve_equal_those_with_it() {
    use seatopt::study::sample::{DesignContext, Scratch, evaluate_sample};
    let base = small_population(40);
    let extra = |p: usize| {
        format!(
            "[[population.branch]]\nmass_fraction = {{ distribution = \"uniform\", min = 0.01, max = 0.02 }}\n\
             frequency_hz = {{ distribution = \"uniform\", min = {lo}, max = {hi} }}\n\
             damping_ratio = {{ distribution = \"uniform\", min = 0.2, max = 0.4 }}\n\n",
            lo = 14.0 + 2.0 * p as f64,
            hi = 15.0 + 2.0 * p as f64
        )
    };
    for branches in 1..=5usize {
        let mut text = base.clone();
        if branches == 1 {
            // Drop the second branch (the correlation names only branch 1).
            let (head, rest) = text.split_once("[[population.branch]]").unwrap();
            let (first, rest) = rest.split_once("[[population.branch]]").unwrap();
            let (_, tail) = rest.split_once("[population.correlation]").unwrap();
            text = format!("{head}[[population.branch]]{first}[population.correlation]{tail}");
        }
        for p in 2..branches {
            text = text.replace(
                "[population.correlation]",
                &format!("{}[population.correlation]", extra(p)),
            );
        }
        let study = load(&text);
        let StudyKind::MonteCarlo(spec) = &study.kind else {
            panic!("a monte-carlo study")
        };
        assert_eq!(spec.setup.population.branches.len(), branches);
        let ctx = DesignContext::new(&study, &spec.setup, &spec.designs[0], false).unwrap();
        let (mut with, mut without) = (Scratch::new(&ctx), Scratch::without_curve(&ctx));
        for i in 0..40 {
            let a = evaluate_sample(&ctx, i, &mut with);
            let b = evaluate_sample(&ctx, i, &mut without);
            assert!(
                a.objectives.peak_apparent_mass_kg.is_finite(),
                "{branches} branches, sample {i}: {a:?}"
            );
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{branches} branches, sample {i}");
        }
    }
}

fn seatopt(args: &[&str], threads: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_seatopt"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap()
}

#[test]
fn samples_parquet_is_identical_for_one_and_two_threads_and_statistics_match_it() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("population.toml");
    std::fs::write(&study, small_population(400)).unwrap();
    let mut frames = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("out{threads}"));
        let o = seatopt(
            &[
                "run",
                study.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            threads,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        frames.push((
            read_parquet(&out.join("samples.parquet")),
            read_parquet(&out.join("designs.parquet")),
        ));
    }
    let (samples, designs) = &frames[0];
    assert_eq!(samples.height(), 400);
    assert!(
        samples.equals_missing(&frames[1].0),
        "samples differ between 1 and 2 threads"
    );
    assert!(designs.equals_missing(&frames[1].1));

    // Recompute every statistic of designs.parquet from samples.parquet.
    for name in Objective::measured(false).map(Objective::column) {
        let mut v: Vec<f64> = samples
            .column(name)
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .filter(|x| x.is_finite())
            .collect();
        if v.is_empty() {
            continue;
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        v.sort_by(f64::total_cmp);
        let get = |stat: &str| {
            designs
                .column(&format!("{name}_{stat}"))
                .unwrap()
                .f64()
                .unwrap()
                .get(0)
                .unwrap()
        };
        assert!(
            (get("mean") - mean).abs() <= 1e-12 * mean.abs().max(1e-300),
            "{name} mean"
        );
        assert!((get("sd") - sd).abs() <= 1e-9 * sd.max(1e-300), "{name} sd");
        assert_eq!(get("max"), v[v.len() - 1], "{name} max");
        for (label, p) in [("p5", 0.05), ("p50", 0.5), ("p95", 0.95)] {
            let rank = ((p * n).ceil() as usize).clamp(1, v.len());
            let exact = v[rank - 1];
            assert!(
                (get(label) - exact).abs() <= RELATIVE_ACCURACY * exact.abs(),
                "{name} {label}: {} vs {exact}",
                get(label)
            );
        }
    }
    let statuses = samples.column("status").unwrap().str().unwrap();
    let feasible = (0..statuses.len()).filter(|&i| statuses.get(i) == Some("ok")).count() as f64;
    let share = designs.column("feasible_share").unwrap().f64().unwrap().get(0).unwrap();
    assert!((share - feasible / 400.0).abs() < 1e-15);
}

/// An evaluate study with exactly one sample's occupant and design.
fn evaluate_text_for(study_text: &str, row: &Row, amplitude: f64) -> String {
    let o = &row.occupant;
    let ms = o.seated_mass_kg();
    let mut branches = String::new();
    for &(phi, f, z) in &o.branches {
        branches.push_str(&format!(
            "[[occupant.branch]]\nmass_kg = {:e}\nfrequency_hz = {:e}\ndamping_ratio = {:e}\n\n",
            phi * ms,
            f * row.frequency_factor,
            z
        ));
    }
    let foam = format!(
        "[foam]{}",
        study_text
            .split("[foam]")
            .nth(1)
            .unwrap()
            .split("[seat]")
            .next()
            .unwrap()
    );
    let frequency = format!(
        "[frequency]{}",
        study_text
            .split("[frequency]")
            .nth(1)
            .unwrap()
            .split("[population]")
            .next()
            .unwrap()
    );
    let excitation = format!(
        "[excitation]{}",
        study_text
            .split("[excitation]")
            .nth(1)
            .unwrap()
            .split("[foam]")
            .next()
            .unwrap()
    );
    format!(
        "[study]\nname = \"one\"\nkind = \"evaluate\"\n\n{frequency}\n[occupant]\nbody_mass_kg = {:e}\nseat_load_fraction = {:e}\nframe_mass_kg = {:e}\n\n{branches}{excitation}\n{foam}\n[seat]\nthickness_m = 0.100\ncontact_area_m2 = 0.111\nplate_mass_kg = 8.1\npre_strain = \"auto\"\nstrain_amplitude = {amplitude:e}\n",
        o.body_mass_kg,
        o.seat_load_fraction,
        o.frame_mass_kg(),
    )
}

#[test]
fn objectives_of_a_sample_equal_an_evaluate_run_of_that_occupant() {
    let text = small_population(40);
    let rows = run_with_threads(&text, 2).rows;
    let mut checked = 0;
    for row in rows.iter().filter(|r| r.status == "ok").take(5) {
        let eval_text = evaluate_text_for(&text, row, row.strain_amplitude);
        let eval = Study::from_toml(Path::new("one.toml"), &eval_text).unwrap();
        let StudyKind::Evaluate(spec) = &eval.kind else {
            panic!("an evaluate study")
        };
        let result = seatopt::study::evaluate::run(&eval, spec).unwrap();
        let c = &result.cases[0];
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let o = &row.objectives;
        assert!(rel(c.response.apparent_mass.value, o.peak_apparent_mass_kg) < 1e-9);
        assert!((c.response.apparent_mass.frequency_hz - o.peak_frequency_hz).abs() < 1e-5);
        assert!(rel(c.response.transmissibility.value, o.peak_transmissibility) < 1e-9);
        let iso = c.iso.as_ref().unwrap();
        assert!(rel(iso.value.seat_weighted_rms_m_per_s2, o.seat_weighted_rms_ms2) < 1e-9);
        assert!(rel(iso.value.seat, o.seat_value) < 1e-9);
        let op = c.resolved.operating_point.as_ref().unwrap();
        assert!(rel(op.pre_strain, row.pre_strain) < 1e-12);
        assert!(rel(op.constants.k_pa(), row.k_pa) < 1e-12);
        checked += 1;
    }
    assert_eq!(checked, 5);
}

#[test]
fn a_population_of_one_fixed_body_reproduces_the_paper_evaluate_result() {
    let paper = read("paper.toml");
    let paper_study = Study::from_toml(&root().join("studies/paper.toml"), &paper).unwrap();
    let StudyKind::Evaluate(spec) = &paper_study.kind else {
        panic!("an evaluate study")
    };
    let evaluated = seatopt::study::evaluate::run(&paper_study, spec).unwrap();
    let cushion = evaluated
        .cases
        .iter()
        .find(|c| c.resolved.case.name == "foam cushion, amplitude 0.10")
        .unwrap();
    // The paper's body as a "population" of fixed inputs (mass fractions of the 62.25 kg seated mass).
    let head = paper
        .split("[occupant]")
        .next()
        .unwrap()
        .replace("kind = \"evaluate\"", "kind = \"monte-carlo\"");
    let rest = paper.split("[foam]").nth(1).unwrap().split("[[case]]").next().unwrap();
    let rest = rest.replace("[seat]", "[monte_carlo]\nblock_size = 2\n\n[seat]");
    let text = format!(
        "{head}[population]\nsize = 3\nbody_mass_kg = 75.0\nseat_load_fraction = 0.83\n\n\
         [[population.branch]]\nmass_fraction = {}\nfrequency_hz = 5.0\ndamping_ratio = 0.40\n\n\
         [[population.branch]]\nmass_fraction = {}\nfrequency_hz = 10.5\ndamping_ratio = 0.35\n\n[foam]{rest}",
        42.0 / 62.25,
        12.25 / 62.25
    );
    let Tables { rows, designs } = run_with_threads(&text, 2);
    assert_eq!(rows.len(), 3);
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    for r in &rows {
        assert_eq!(r.status, "ok", "{:?}", r.reason);
        assert!(rel(r.objectives.peak_apparent_mass_kg, cushion.response.apparent_mass.value) < 1e-9);
        assert!((r.objectives.peak_frequency_hz - cushion.response.apparent_mass.frequency_hz).abs() < 1e-5);
        let iso = cushion.iso.as_ref().unwrap();
        assert!(rel(r.objectives.seat_value, iso.value.seat) < 1e-9);
    }
    // Every statistic of a constant sample is that constant (sd 0).
    let mean = design_stat(&designs, Objective::PeakApparentMass, "mean")[0];
    assert!(rel(mean, cushion.response.apparent_mass.value) < 1e-9);
    assert!(design_stat(&designs, Objective::PeakApparentMass, "sd")[0].abs() < 1e-9);
}

#[test]
fn density_exponent_zero_makes_density_irrelevant() {
    let text = read("doe.toml")
        .replace("size = 300", "size = 30")
        .replace("density_exponent = 2.0", "density_exponent = 0.0");
    // Every statistic column of designs.parquet, per design.
    let stats_of = |designs: &DataFrame| -> Vec<Vec<u64>> {
        let columns: Vec<Vec<f64>> = Objective::measured(false)
            .flat_map(|o| ["mean", "sd", "p5", "p50", "p95", "max"].map(|s| design_stat(designs, o, s)))
            .collect();
        (0..designs.height())
            .map(|i| columns.iter().map(|c| c[i].to_bits()).collect())
            .collect()
    };
    let designs = run_with_threads(&text, 2).designs;
    assert_eq!(designs.height(), 27);
    let (h, s) = (f64s(&designs, "thickness_m"), f64s(&designs, "contact_area_m2"));
    let stats = stats_of(&designs);
    for a in 0..27 {
        for b in 0..27 {
            if h[a] == h[b] && s[a] == s[b] {
                assert_eq!(stats[a], stats[b], "designs {a} and {b}");
            }
        }
    }
    // And with n = 2 density matters.
    let stats = stats_of(&run_with_threads(&read("doe.toml").replace("size = 300", "size = 30"), 2).designs);
    assert_ne!(stats[0], stats[3]);
}

#[test]
fn population_errors_name_file_key_and_rule() {
    let cases = [
        ("size = 2000", "size = 0", "population.size", "between 1"),
        (
            "body_mass_kg = { distribution = \"normal\", mean = 77.0, sd = 13.0, min = 45.0, max = 130.0 }",
            "body_mass_kg = { distribution = \"gamma\", mean = 77.0 }",
            "population.body_mass_kg.distribution",
            "unknown distribution",
        ),
        (
            "body_mass_kg = { distribution = \"normal\", mean = 77.0, sd = 13.0, min = 45.0, max = 130.0 }",
            "body_mass_kg = { distribution = \"normal\", mean = 77.0 }",
            "population.body_mass_kg.sd",
            "required",
        ),
        (
            "matrix = [[1.0, -0.3], [-0.3, 1.0]]",
            "matrix = [[1.0, -1.3], [-1.3, 1.0]]",
            "population.correlation.matrix",
            "[-1, 1]",
        ),
        (
            "inputs = [\"body_mass_kg\", \"branch1_frequency_hz\"]",
            "inputs = [\"body_mass_kg\", \"branch7_frequency_hz\"]",
            "population.correlation.inputs",
            "not a random input",
        ),
        (
            "max_pre_strain = 0.55",
            "max_pre_strain = -0.55",
            "constraints.max_pre_strain",
            "> 0",
        ),
    ];
    for (from, to, key, rule) in cases {
        let text = read("population.toml");
        assert!(text.contains(from), "{from}");
        let err = Study::from_toml(Path::new("population.toml"), &text.replacen(from, to, 1))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("population.toml:") && err.contains(key) && err.contains(rule),
            "{err}"
        );
    }
}

#[test]
fn a_subject_panel_is_resampled_by_bootstrap() {
    let text = read("population_subjects.toml").replace("size = 2000", "size = 800");
    let study = Study::from_toml(&root().join("studies/population_subjects.toml"), &text).unwrap();
    let StudyKind::MonteCarlo(spec) = &study.kind else {
        panic!("a monte-carlo study")
    };
    let panel = spec.setup.population.subjects.clone().unwrap();
    assert_eq!(panel.len(), 16);
    let data = root().join("studies/data/subjects.csv");
    let text_here = text.replace("data/subjects.csv", data.to_str().unwrap());
    let rows = run_with_threads(&text_here, 2).rows;
    let mut seen = vec![0usize; panel.len()];
    for r in &rows {
        let k = panel
            .iter()
            .position(|s| *s == r.occupant)
            .expect("every occupant is a subject of the panel");
        seen[k] += 1;
    }
    // Uniform with replacement: 800 draws over 16 subjects, 50 expected each; all appear.
    assert!(seen.iter().all(|&n| (20..=85).contains(&n)), "{seen:?}");
    let again = run_with_threads(&text_here, 1).rows;
    assert_eq!(fingerprint(&rows), fingerprint(&again));
    // A broken panel names the file, the line and the column.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("subjects.csv"),
        "body_mass_kg,seat_load_fraction,branch1_mass_fraction,branch1_frequency_hz,branch1_damping_ratio\n70,0.8,0.7,5.0,0.4\n80,0.8,0.7,-5.0,0.4\n",
    )
    .unwrap();
    let broken = text.replace("data/subjects.csv", "subjects.csv");
    let err = Study::from_toml(&dir.path().join("s.toml"), &broken)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("subjects.csv:3") && err.contains("branch1_frequency_hz"),
        "{err}"
    );
}
