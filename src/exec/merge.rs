//! `seatopt merge DIR`: the shards of a sharded run joined into what a single process writes.
//!
//! - monte-carlo: `DIR/samples/part-I-of-N.parquet` (each carrying the study in its metadata) are
//!   read in shard order and their samples pushed into the statistics in the single-process order,
//!   giving the same designs.parquet;
//! - sensitivity: `DIR/rows/part-I-of-N.{bin,json}` are concatenated into every row of the design
//!   and analysed as one run.
//!
//! Every part 0..N-1 of one N and one study must be there. A merge whose samples failed reports it
//! as a run does (exit status 2).

use super::engine::Finished;
use super::sensitivity::{ShardRecord, finish_indices};
use super::{ExecError, Outcome, Report};
use crate::output::{self, OutputError};
use crate::study::inputs::InputFile;
use crate::study::sensitivity::RowOutputs;
use crate::study::{Study, StudyKind};
use std::path::{Path, PathBuf};

/// Merge the shards in `dir`.
pub fn merge_shards(dir: &Path) -> Result<Report, ExecError> {
    let finished = if dir.join("rows").is_dir() && !dir.join("samples").is_dir() {
        merge_sensitivity(dir)?
    } else {
        merge_monte_carlo(dir)?
    };
    let mut report = Report::new(Outcome::Finished);
    report.finished = finished;
    Ok(report)
}

fn refuse(path: &Path, reason: impl Into<String>) -> ExecError {
    ExecError::Merge {
        path: path.to_owned(),
        reason: reason.into(),
    }
}

/// `(I, N)` of a file named `part-I-of-N.EXT`.
fn part_of(name: &str, ext: &str) -> Option<(u64, u64)> {
    let (i, n) = name.strip_prefix("part-")?.strip_suffix(ext)?.split_once("-of-")?;
    Some((i.parse().ok()?, n.parse().ok()?))
}

/// The parts `part-I-of-N.EXT` of `folder`, in shard order, when they are every part of one N.
fn complete_parts(folder: &Path, ext: &str) -> Result<Vec<PathBuf>, ExecError> {
    let entries =
        std::fs::read_dir(folder).map_err(|e| refuse(folder, format!("{e} (expected the parts of a sharded run)")))?;
    let mut found: Vec<(u64, u64, PathBuf)> = entries
        .flatten()
        .filter_map(|e| {
            let (i, n) = part_of(&e.file_name().to_string_lossy(), ext)?;
            Some((i, n, e.path()))
        })
        .collect();
    found.sort();
    let Some(&(_, n, _)) = found.first() else {
        return Err(refuse(folder, format!("no part-I-of-N{ext} files")));
    };
    if found.iter().any(|(_, m, _)| *m != n)
        || found.len() as u64 != n
        || found.iter().enumerate().any(|(k, (i, _, _))| *i != k as u64)
    {
        let have: Vec<String> = found.iter().map(|(i, m, _)| format!("{i}-of-{m}")).collect();
        return Err(refuse(
            folder,
            format!(
                "incomplete or mixed shards (found {}); every part 0..N-1 of one N is needed",
                have.join(", ")
            ),
        ));
    }
    Ok(found.into_iter().map(|(_, _, p)| p).collect())
}

fn merge_monte_carlo(dir: &Path) -> Result<Finished, ExecError> {
    let parts = complete_parts(&dir.join("samples"), ".parquet")?;
    // The study travels in every part's metadata; all parts must agree.
    let lookup =
        |metadata: &[(String, String)], k: &str| metadata.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
    let mut first: Option<Vec<(String, String)>> = None;
    for p in &parts {
        let metadata = output::parquet::key_value_metadata(p)?;
        let (Some(sha), Some(_)) = (
            lookup(&metadata, "seatopt.study_sha256"),
            lookup(&metadata, "seatopt.study_toml"),
        ) else {
            return Err(refuse(p, "no seatopt study metadata"));
        };
        match &first {
            None => first = Some(metadata),
            Some(f) if lookup(f, "seatopt.study_sha256").as_deref() != Some(sha.as_str()) => {
                return Err(refuse(p, "written for another study (SHA-256 differs)"));
            }
            Some(_) => {}
        }
    }
    let first = first.expect("at least one part");
    let get = |k: &str| lookup(&first, k);
    let text = get("seatopt.study_toml").unwrap_or_default();
    let path = get("seatopt.study_path").unwrap_or_else(|| "study.toml".to_owned());
    let includes = crate::study::include::from_metadata(get("seatopt.study_includes").as_deref())
        .map_err(|e| refuse(&parts[0], e))?;
    let inputs = InputFile::from_metadata(get("seatopt.study_inputs").as_deref()).map_err(|e| refuse(&parts[0], e))?;
    let study = Study::from_results(dir, Path::new(&path), &text, &includes, &inputs)?;
    let StudyKind::MonteCarlo(spec) = &study.kind else {
        return Err(refuse(
            &parts[0],
            format!("written by a {} study, not a monte-carlo one", study.kind.as_str()),
        ));
    };
    let result =
        output::montecarlo::summaries_from_samples(spec, crate::study::objectives::Measured::of(&study), &parts)?;
    let designs = output::montecarlo::write_designs(&study, &spec.setup, &result, dir)?;
    Ok(Finished {
        written: vec![designs],
        summary: output::montecarlo::summary_text(&result, &spec.setup),
        failed: result.designs.iter().map(|d| d.failed).sum(),
        failure_note: Some("samples failed (status \"failed\" in the shards' samples)".to_owned()),
        shard_note: Some(format!("merged {} shards", parts.len())),
    })
}

fn merge_sensitivity(dir: &Path) -> Result<Finished, ExecError> {
    let records = complete_parts(&dir.join("rows"), ".json")?;
    let mut metas: Vec<(ShardRecord, PathBuf)> = Vec::new();
    for p in records {
        let text = std::fs::read_to_string(&p).map_err(|e| OutputError::io(&p, e))?;
        let record: ShardRecord = serde_json::from_str(&text).map_err(|e| refuse(&p, e.to_string()))?;
        metas.push((record, p.with_extension("bin")));
    }
    if metas.iter().any(|(m, _)| m.study_sha256 != metas[0].0.study_sha256) {
        return Err(refuse(
            &dir.join("rows"),
            "parts written for different studies (SHA-256 differs)",
        ));
    }
    let first = &metas[0].0;
    let study = Study::from_results(
        dir,
        Path::new(&first.study_path),
        &first.study_toml,
        &first.includes,
        &first.inputs,
    )?;
    let StudyKind::Sensitivity(spec) = &study.kind else {
        return Err(refuse(
            &metas[0].1,
            format!("written by a {} study, not a sensitivity one", study.kind.as_str()),
        ));
    };
    let mut rows = Vec::with_capacity(spec.rows());
    for (_, bin) in &metas {
        let bytes = std::fs::read(bin).map_err(|e| OutputError::io(bin, e))?;
        rows.extend(
            RowOutputs::decode_all(&bytes, study.grid.len())
                .ok_or_else(|| refuse(bin, "not a whole number of rows"))?,
        );
    }
    let result = crate::study::sensitivity::analyse(&study, spec, rows)?;
    let mut finished = finish_indices(&study, spec, &result, dir)?;
    finished.shard_note = Some(format!("merged {} shards", metas.len()));
    Ok(finished)
}
