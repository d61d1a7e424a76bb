//! The checkpoint of a long run: one envelope for every kind.
//!
//! ```text
//! { "schema_version": 3, "kind": "monte-carlo", "study_sha256": "…", "shard": null | {index, count},
//!   "inputs": [{ "key": "signal.path", "file": "data/rec.csv", "sha256": "…" }, …],
//!   "next_unit": 17, "state": { …the kind's own state… } }
//! ```
//!
//! A checkpoint is written only after every byte it names is on disk (the executor syncs the
//! kind's stream first), and is itself written through [`crate::output::atomic::write_atomic`]
//! synced, so after a kill at any instant the checkpoint on disk describes bytes that exist.
//! Floating-point state goes through [`crate::algo::exact`] where it can be non-finite, so every
//! value reads back bit for bit. A checkpoint is refused, with the reason, when its schema, study
//! (SHA-256 of the study file's text and of every file it reads) or shard differs from the run
//! being resumed; when the study's text is the same, the message names the input file that
//! changed (`inputs` keeps each one's SHA-256).

use super::{ExecError, Shard};
use crate::output::atomic::{Durability, write_atomic};
use crate::study::Study;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the envelope and of every kind's state; a checkpoint of another version is refused
/// (the run starts again without `--resume`). Version 3: twelve objectives per sample (the five
/// time-domain ones added). Version 4: a sensitivity row carries its position against the foam
/// table, a design summary its count of samples outside the table. Version 5: fifteen objectives
/// (the time-domain seat a_w, A(8) and the daily VDV added), a design summary its counts of
/// samples above the Directive 2002/44/EC values. Version 6: eighteen objectives (the bottoming
/// time added beside the suspension's two). Version 7: a design names its foam (the foam as a
/// design choice).
pub const SCHEMA_VERSION: u32 = 7;

/// What a checkpoint file holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Envelope<S> {
    pub schema_version: u32,
    /// The study kind (`monte-carlo`, `sensitivity`, `pareto`).
    pub kind: String,
    /// SHA-256 of the study file's text and of every file it reads.
    pub study_sha256: String,
    /// Each file the study reads (included files and data files), with its SHA-256.
    #[serde(default)]
    pub inputs: Vec<InputHash>,
    pub shard: Option<Shard>,
    /// The first unit of work (block, chunk, generation) not yet in `state`.
    pub next_unit: u64,
    /// The kind's own state after `next_unit` units.
    pub state: S,
}

/// One file a study reads, as a checkpoint remembers it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputHash {
    /// The study key that names it (`foam.from`, `signal.path`, `population.subjects`, ...).
    pub key: String,
    /// The file, as the study's folder resolves it.
    pub file: String,
    pub sha256: String,
}

impl InputHash {
    /// The included and data files of `study`.
    pub fn of(study: &Study) -> Vec<InputHash> {
        let includes = study.source.includes.iter().map(|i| InputHash {
            key: format!("{}.from", i.section),
            file: i.path.display().to_string(),
            sha256: i.sha256.clone(),
        });
        let inputs = study.source.inputs.iter().map(|i| InputHash {
            key: i.key.clone(),
            file: i.path.display().to_string(),
            sha256: i.sha256.clone(),
        });
        includes.chain(inputs).collect()
    }
}

/// Why a checkpoint cannot be resumed from.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointProblem {
    #[error("cannot read it: {0}")]
    Unreadable(std::io::Error),
    #[error("it is not a valid checkpoint: {0}")]
    Invalid(serde_json::Error),
    #[error("it has schema version {found}, this seatopt writes {SCHEMA_VERSION}; run without --resume to start again")]
    Schema { found: u32 },
    #[error("it belongs to a {found} study, not a {expected} one")]
    Kind { found: String, expected: &'static str },
    #[error(
        "it was written for a different version of {study} (study SHA-256 {found} there, {now} now); run without --resume to start again"
    )]
    DifferentStudy { study: String, found: String, now: String },
    #[error(
        "{file} (`{key}`) changed since the interrupted run (SHA-256 {found} then, {now} now); restore it, or run \
         without --resume to start again"
    )]
    ChangedInput {
        file: String,
        key: String,
        found: String,
        now: String,
    },
    #[error("it belongs to shard {found}, not {expected}")]
    OtherShard { found: String, expected: String },
    #[error("it names unit {next_unit}, outside this run's units {first}..{end}")]
    OutOfRange { next_unit: u64, first: u64, end: u64 },
}

fn shard_text(shard: Option<Shard>) -> String {
    shard.map_or_else(|| "none (a single process)".to_owned(), |s| s.to_string())
}

/// Read the checkpoint at `path`; `Ok(None)` when there is none.
pub fn read<S: DeserializeOwned>(
    path: &Path,
    study: &Study,
    shard: Option<Shard>,
    units: std::ops::Range<u64>,
) -> Result<Option<Envelope<S>>, ExecError> {
    let refuse = |problem| ExecError::Checkpoint {
        path: path.to_owned(),
        problem,
    };
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(refuse(CheckpointProblem::Unreadable(e))),
    };
    // The version first, so that an older checkpoint is named as such rather than as invalid.
    #[derive(Deserialize)]
    struct Version {
        schema_version: Option<u32>,
    }
    let version: Version = serde_json::from_slice(&bytes).map_err(|e| refuse(CheckpointProblem::Invalid(e)))?;
    let found = version.schema_version.unwrap_or(1);
    if found != SCHEMA_VERSION {
        return Err(refuse(CheckpointProblem::Schema { found }));
    }
    let envelope: Envelope<S> = serde_json::from_slice(&bytes).map_err(|e| refuse(CheckpointProblem::Invalid(e)))?;
    let expected = study.kind.as_str();
    if envelope.kind != expected {
        return Err(refuse(CheckpointProblem::Kind {
            found: envelope.kind,
            expected,
        }));
    }
    if envelope.study_sha256 != study.source.sha256 {
        let short = |s: &str| s.chars().take(12).collect::<String>();
        for now in InputHash::of(study) {
            match envelope.inputs.iter().find(|i| i.key == now.key) {
                Some(then) if then.sha256 != now.sha256 => {
                    return Err(refuse(CheckpointProblem::ChangedInput {
                        file: now.file,
                        key: now.key,
                        found: short(&then.sha256),
                        now: short(&now.sha256),
                    }));
                }
                _ => {}
            }
        }
        return Err(refuse(CheckpointProblem::DifferentStudy {
            study: study.source.path.display().to_string(),
            found: envelope.study_sha256.chars().take(12).collect(),
            now: study.source.sha256.chars().take(12).collect(),
        }));
    }
    if envelope.shard != shard {
        return Err(refuse(CheckpointProblem::OtherShard {
            found: shard_text(envelope.shard),
            expected: shard_text(shard),
        }));
    }
    if !(units.start..=units.end).contains(&envelope.next_unit) {
        return Err(refuse(CheckpointProblem::OutOfRange {
            next_unit: envelope.next_unit,
            first: units.start,
            end: units.end,
        }));
    }
    Ok(Some(envelope))
}

/// The envelope as the bytes [`write()`] stores.
pub fn encode<S: Serialize>(envelope: &Envelope<S>) -> Result<Vec<u8>, ExecError> {
    serde_json::to_vec(envelope).map_err(|e| ExecError::Encode {
        what: "checkpoint",
        reason: e.to_string(),
    })
}

/// Store encoded checkpoint bytes at `path`, on disk before returning.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), ExecError> {
    Ok(write_atomic(path, bytes, Durability::Synced)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exec::engine::Job;
    use crate::exec::montecarlo::{MonteCarloJob, MonteCarloState};
    use crate::study::StudyKind;

    fn doe() -> Study {
        Study::from_toml(Path::new("studies/doe.toml"), include_str!("../../studies/doe.toml")).unwrap()
    }

    fn envelope(study: &Study, state: MonteCarloState, shard: Option<Shard>) -> Envelope<MonteCarloState> {
        Envelope {
            schema_version: SCHEMA_VERSION,
            kind: study.kind.as_str().to_owned(),
            study_sha256: study.source.sha256.clone(),
            inputs: InputHash::of(study),
            shard,
            next_unit: 3,
            state,
        }
    }

    /// The state of a multi-design study before its later designs start holds ±∞ (min and max of
    /// no samples) and NaN: it must read back exactly (a JSON `null` did not).
    #[test]
    fn designs_not_started_yet_read_back_exactly() {
        let study = doe();
        let StudyKind::MonteCarlo(spec) = &study.kind else {
            panic!("a monte-carlo study")
        };
        assert!(spec.designs.len() > 1);
        let dir = tempfile::tempdir().unwrap();
        let job = MonteCarloJob::new(&study, spec, dir.path(), None);
        let state = job.fresh(0).unwrap();
        let path = dir.path().join("checkpoint.json");
        write(&path, &encode(&envelope(&study, state.clone(), None)).unwrap()).unwrap();
        let back: Envelope<MonteCarloState> = read(&path, &study, None, 0..job.units()).unwrap().unwrap();
        assert_eq!(format!("{:?}", back.state), format!("{state:?}"));
        assert_eq!(back.next_unit, 3);
        // No checkpoint at all is not an error: there is nothing to resume.
        assert!(
            read::<MonteCarloState>(&dir.path().join("none.json"), &study, None, 0..9)
                .unwrap()
                .is_none()
        );
    }

    #[test]
    fn a_checkpoint_of_another_study_shard_schema_or_range_is_refused_with_the_reason() {
        let study = doe();
        let StudyKind::MonteCarlo(spec) = &study.kind else {
            panic!("a monte-carlo study")
        };
        let dir = tempfile::tempdir().unwrap();
        let job = MonteCarloJob::new(&study, spec, dir.path(), None);
        let state = job.fresh(0).unwrap();
        let path = dir.path().join("checkpoint.json");
        let refused = |e: Envelope<MonteCarloState>, shard: Option<Shard>, units: std::ops::Range<u64>| {
            write(&path, &encode(&e).unwrap()).unwrap();
            read::<MonteCarloState>(&path, &study, shard, units)
                .unwrap_err()
                .to_string()
        };
        let mut other = envelope(&study, state.clone(), None);
        other.study_sha256 = "0".repeat(64);
        assert!(refused(other, None, 0..9).contains("different version"));
        let sharded = envelope(&study, state.clone(), Some(Shard { index: 1, count: 4 }));
        let e = refused(sharded, None, 0..9);
        assert!(e.contains("shard 1/4"), "{e}");
        let mut old = envelope(&study, state.clone(), None);
        old.schema_version = 1;
        assert!(refused(old, None, 0..9).contains("schema version 1"));
        assert!(refused(envelope(&study, state, None), None, 5..9).contains("outside"));
        std::fs::write(&path, "{\"schema_version\": 2, \"kind\": ").unwrap();
        let e = read::<MonteCarloState>(&path, &study, None, 0..9)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not a valid checkpoint") && e.contains("checkpoint.json"),
            "{e}"
        );
    }
}
