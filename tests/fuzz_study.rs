//! Property test: mutated copies of every shipped study file (wrong types, out-of-range and
//! non-finite values, huge numbers, missing and unknown keys) never panic the loader or the
//! checker; every failure is a clean error that names the file.

use proptest::prelude::*;
use seatopt::study::Study;
use std::path::{Path, PathBuf};

fn studies() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("studies");
    let mut v: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension().is_some_and(|x| x == "toml")).then(|| {
                (
                    p.file_name().unwrap().to_string_lossy().into_owned(),
                    std::fs::read_to_string(&p).unwrap(),
                )
            })
        })
        .collect();
    v.sort();
    v
}

/// Replacement values a careless or hostile edit could put after `key =`.
const VALUES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "-1.0",
    "0",
    "0.0",
    "1e308",
    "-1e308",
    "1e-320",
    "9223372036854775807",
    "-9223372036854775808",
    "\"auto\"",
    "\"\"",
    "\"x\"",
    "true",
    "[]",
    "[1.0]",
    "[[1.0]]",
    "{}",
    "{ distribution = \"normal\" }",
    "{ min = 1.0, max = 0.5 }",
    "2.5",
    "100000000",
];

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the value of the n-th `key = value` line.
    Value(usize, usize),
    /// Delete the n-th `key = value` line.
    Delete(usize),
    /// Insert an unknown key after the n-th line.
    Unknown(usize),
    /// Duplicate the n-th line.
    Duplicate(usize),
    /// Multiply the n-th plain numeric value by a factor (a plausible edit that often still loads).
    Scale(usize, f64),
}

fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    for m in mutations {
        let assignments: Vec<usize> = (0..lines.len())
            .filter(|&i| {
                let l = lines[i].trim_start();
                !l.starts_with('#') && !l.starts_with('[') && l.contains('=')
            })
            .collect();
        if assignments.is_empty() {
            break;
        }
        match *m {
            Mutation::Value(n, v) => {
                let i = assignments[n % assignments.len()];
                let key = lines[i].split('=').next().unwrap().to_owned();
                lines[i] = format!("{key}= {}", VALUES[v % VALUES.len()]);
            }
            Mutation::Delete(n) => {
                lines.remove(assignments[n % assignments.len()]);
            }
            Mutation::Unknown(n) => {
                let i = assignments[n % assignments.len()];
                lines.insert(i + 1, "surprise_key = 1.0".to_owned());
            }
            Mutation::Scale(n, factor) => {
                let i = assignments[n % assignments.len()];
                let (key, value) = lines[i].split_once('=').unwrap();
                let number = value.split('#').next().unwrap().trim();
                if let Ok(v) = number.parse::<f64>() {
                    lines[i] = format!("{key}= {:?}", v * factor);
                }
            }
            Mutation::Duplicate(n) => {
                let i = assignments[n % assignments.len()];
                let l = lines[i].clone();
                lines.insert(i + 1, l);
            }
        }
    }
    lines.join("\n")
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), any::<usize>()).prop_map(|(n, v)| Mutation::Value(n, v)),
        1 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::Unknown),
        1 => any::<usize>().prop_map(Mutation::Duplicate),
        6 => (any::<usize>(), 0.3f64..3.0).prop_map(|(n, f)| Mutation::Scale(n, f)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_studies_load_or_fail_cleanly(which in any::<usize>(), mutations in prop::collection::vec(mutation(), 1..4)) {
        let all = studies();
        let (name, text) = &all[which % all.len()];
        let mutated = mutate(text, &mutations);
        let path = Path::new("studies").join(name);
        let outcome = std::panic::catch_unwind(|| match Study::from_toml(&path, &mutated) {
            Ok(study) => {
                // A study that loads must also evaluate without panicking: every evaluate case, and
                // the first samples of the first designs of a monte-carlo study.
                use seatopt::study::{StudyKind, sample};
                match &study.kind {
                    StudyKind::Evaluate(spec) => {
                        let _ = seatopt::study::evaluate::run(&study, spec);
                    }
                    StudyKind::MonteCarlo(spec) => {
                        for d in spec.designs.iter().take(2) {
                            if let Ok(ctx) = sample::DesignContext::new(&study, &spec.setup, d, spec.designs.len() != 1) {
                                let mut scratch = sample::Scratch::new(&ctx);
                                for i in 0..3 {
                                    let _ = sample::evaluate_sample(&ctx, i, &mut scratch);
                                }
                            }
                        }
                    }
                    _ => {}
                }
                Ok(())
            }
            Err(e) => Err(e.to_string()),
        });
        prop_assert!(outcome.is_ok(), "panic on {name} with {mutations:?}");
        if let Ok(Err(message)) = outcome {
            prop_assert!(message.starts_with(&format!("studies/{name}")), "{message}");
        }
    }
}
