//! The sensitivity job: units are chunks of [`CHUNK_ROWS`] rows of the Saltelli design; the stream
//! is a file of the rows' outputs (little-endian f64s, [`RowOutputs::encode`]), `.sobol.rows.partial`
//! in the output folder, which a resume cuts back to the size its checkpoint names; the indices
//! are computed when every row is in.
//!
//! A shard writes its rows as `rows/part-I-of-N.bin` with a `rows/part-I-of-N.json` beside them
//! (the study and the shard), which [`super::merge`] joins into the single-process indices.

use super::engine::{Finished, Job, Stream};
use super::{ExecError, Shard};
use crate::output::atomic::{Durability, write_atomic};
use crate::output::{self, OutputError};
use crate::study::Study;
use crate::study::sensitivity::{self, RowOutputs, SensitivityResult, SensitivitySpec};
use serde::{Deserialize, Serialize};
use std::io::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Rows per chunk (the unit of parallel work and of checkpoints).
pub const CHUNK_ROWS: usize = 1024;

/// What a sensitivity checkpoint holds: the bytes of rows stored so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensitivityState {
    pub row_bytes: u64,
}

/// What a sensitivity shard writes beside its rows, so that `merge` can rebuild the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardRecord {
    pub study_sha256: String,
    pub study_path: String,
    pub study_toml: String,
    /// The files the study included (absent in records written before includes existed).
    #[serde(default)]
    pub includes: Vec<crate::study::include::IncludedSource>,
    /// The data files the study read, stored under the folder's `inputs/` (absent in records
    /// written before inputs were stored).
    #[serde(default)]
    pub inputs: Vec<crate::study::inputs::InputFile>,
    pub shard: (u64, u64),
    pub first_chunk: u64,
    pub end_chunk: u64,
}

/// The rows file of a running sensitivity study.
pub struct RowsFile {
    path: PathBuf,
    file: std::fs::File,
}

impl Stream for RowsFile {
    type Part = Vec<u8>;
    fn append(&mut self, part: Vec<u8>) -> Result<(), ExecError> {
        self.file.write_all(&part).map_err(|e| OutputError::io(&self.path, e))?;
        Ok(())
    }
    fn sync(&mut self) -> Result<(), ExecError> {
        self.file.sync_data().map_err(|e| OutputError::io(&self.path, e))?;
        Ok(())
    }
}

/// A sensitivity study as a job.
pub struct SensitivityJob<'a> {
    study: &'a Study,
    spec: &'a SensitivitySpec,
    dir: PathBuf,
    shard: Option<Shard>,
    rows_path: PathBuf,
}

impl<'a> SensitivityJob<'a> {
    pub fn new(study: &'a Study, spec: &'a SensitivitySpec, dir: &Path, shard: Option<Shard>) -> Self {
        let suffix = shard
            .map(|s| format!("-{}-of-{}", s.index, s.count))
            .unwrap_or_default();
        SensitivityJob {
            study,
            spec,
            dir: dir.to_owned(),
            shard,
            rows_path: dir.join(format!(".sobol.rows{suffix}.partial")),
        }
    }

    fn shard_files(&self, s: Shard) -> (PathBuf, PathBuf) {
        let rows_dir = self.dir.join("rows");
        (
            rows_dir.join(format!("part-{}-of-{}.bin", s.index, s.count)),
            rows_dir.join(format!("part-{}-of-{}.json", s.index, s.count)),
        )
    }

    /// The file whose presence means the run is complete: sobol.parquet, or a shard's record.
    pub fn completion_path(&self) -> PathBuf {
        match self.shard {
            None => self.dir.join("sobol.parquet"),
            Some(s) => self.shard_files(s).1,
        }
    }

    fn chunk_rows(&self, chunk: u64) -> Range<usize> {
        let rows = self.spec.rows();
        (chunk as usize * CHUNK_ROWS)..((chunk as usize + 1) * CHUNK_ROWS).min(rows)
    }
}

impl Job for SensitivityJob<'_> {
    type State = SensitivityState;
    type Evaluated = Vec<RowOutputs>;
    type Stream = RowsFile;
    const PIPELINED: bool = true;
    const TRAVELS: bool = true;

    fn encode_evaluated(&self, rows: &Vec<RowOutputs>) -> Option<Result<Vec<u8>, ExecError>> {
        let mut out = Vec::with_capacity(rows.len() * RowOutputs::width(self.study.grid.len()) * 8);
        for r in rows {
            r.encode(&mut out);
        }
        Some(Ok(out))
    }

    fn decode_evaluated(&self, bytes: &[u8]) -> Option<Result<Vec<RowOutputs>, ExecError>> {
        Some(
            RowOutputs::decode_all(bytes, self.study.grid.len()).ok_or_else(|| ExecError::Remote {
                unit: 0,
                reason: format!("{} bytes are not whole rows", bytes.len()),
            }),
        )
    }

    fn unit_label(&self) -> &'static str {
        "rows"
    }

    fn units(&self) -> u64 {
        self.spec.rows().div_ceil(CHUNK_ROWS) as u64
    }

    fn weight(&self, unit: u64) -> u64 {
        self.chunk_rows(unit).len() as u64
    }

    fn fresh(&self, _first_unit: u64) -> Result<SensitivityState, ExecError> {
        Ok(SensitivityState { row_bytes: 0 })
    }

    fn open_stream(&self, resumed: Option<&SensitivityState>) -> Result<Option<RowsFile>, ExecError> {
        let path = &self.rows_path;
        std::fs::create_dir_all(&self.dir).map_err(|e| OutputError::io(&self.dir, e))?;
        let file = match resumed {
            None => std::fs::File::create(path).map_err(|e| OutputError::io(path, e))?,
            Some(state) => {
                let file = std::fs::OpenOptions::new()
                    .read(true)
                    .write(true)
                    .open(path)
                    .map_err(|e| ExecError::Stream {
                        path: path.clone(),
                        reason: format!("the rows the checkpoint names are missing: {e}"),
                    })?;
                let len = file.metadata().map_err(|e| OutputError::io(path, e))?.len();
                if len < state.row_bytes {
                    return Err(ExecError::Stream {
                        path: path.clone(),
                        reason: format!(
                            "{len} bytes, but the checkpoint names {}; run without --resume",
                            state.row_bytes
                        ),
                    });
                }
                // Rows stored after the checkpoint are evaluated again.
                file.set_len(state.row_bytes).map_err(|e| OutputError::io(path, e))?;
                let mut file = file;
                std::io::Seek::seek(&mut file, std::io::SeekFrom::End(0)).map_err(|e| OutputError::io(path, e))?;
                file
            }
        };
        Ok(Some(RowsFile {
            path: path.clone(),
            file,
        }))
    }

    fn evaluate(&self, unit: u64) -> Result<Vec<RowOutputs>, ExecError> {
        Ok(sensitivity::evaluate_rows(
            self.study,
            self.spec,
            self.chunk_rows(unit),
        )?)
    }

    /// Every row of the Saltelli matrices is evaluated alone, so a chunk can be cut anywhere.
    const CUTS: bool = true;

    fn evaluate_piece(&self, unit: u64, items: Range<u64>) -> Result<Vec<RowOutputs>, ExecError> {
        let first = self.chunk_rows(unit).start;
        Ok(sensitivity::evaluate_rows(
            self.study,
            self.spec,
            first + items.start as usize..first + items.end as usize,
        )?)
    }

    fn join_pieces(&self, pieces: Vec<Vec<RowOutputs>>) -> Vec<RowOutputs> {
        pieces.concat()
    }

    fn fold(
        &self,
        state: &mut SensitivityState,
        _unit: u64,
        rows: Vec<RowOutputs>,
    ) -> Result<Option<Vec<u8>>, ExecError> {
        let mut bytes = Vec::with_capacity(rows.len() * RowOutputs::width(self.study.grid.len()) * 8);
        for r in &rows {
            r.encode(&mut bytes);
        }
        state.row_bytes += bytes.len() as u64;
        Ok(Some(bytes))
    }

    fn finish(
        &self,
        _: SensitivityState,
        rows: Option<RowsFile>,
        units: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Finished, ExecError> {
        drop(rows);
        let bytes = std::fs::read(&self.rows_path).map_err(|e| OutputError::io(&self.rows_path, e))?;
        let mut finished = Finished::default();
        match self.shard {
            Some(s) => {
                let (bin, json) = self.shard_files(s);
                write_atomic(&bin, &bytes, Durability::Synced)?;
                let record = ShardRecord {
                    study_sha256: self.study.source.sha256.clone(),
                    study_path: self.study.source.path.display().to_string(),
                    study_toml: self.study.source.text.clone(),
                    includes: self.study.source.includes.clone(),
                    inputs: self.study.source.inputs.clone(),
                    shard: (s.index, s.count),
                    first_chunk: units.start,
                    end_chunk: units.end,
                };
                let text = serde_json::to_string_pretty(&record).map_err(|e| ExecError::Encode {
                    what: "shard record",
                    reason: e.to_string(),
                })?;
                write_atomic(&json, text.as_bytes(), Durability::Synced)?;
                let rows: u64 = units.map(|u| self.weight(u)).sum();
                finished.shard_note = Some(format!(
                    "shard done: {rows} rows; combine the shards with `seatopt merge {}`",
                    self.dir.display()
                ));
                // Rows without an output are counted when the shards are merged.
            }
            None => {
                let rows = RowOutputs::decode_all(&bytes, self.study.grid.len()).ok_or_else(|| ExecError::Stream {
                    path: self.rows_path.clone(),
                    reason: "not a whole number of rows".to_owned(),
                })?;
                let result = sensitivity::analyse_observed(self.study, self.spec, rows, progress)?;
                finished = finish_indices(self.study, self.spec, &result, &self.dir)?;
            }
        }
        Ok(finished)
    }

    fn finishing_work(&self, _units: &Range<u64>) -> (u64, &'static str) {
        match self.shard {
            Some(_) => (0, ""),
            None => (
                sensitivity::bootstrap_work(self.study, self.spec),
                "bootstrap of the Sobol' indices",
            ),
        }
    }

    fn finishing_note(&self, _units: &Range<u64>) -> Option<String> {
        // A shard only stores its rows; the indices come at `merge`.
        self.shard.is_none().then(|| {
            format!(
                "rows done; Sobol' indices of {} inputs with {} bootstrap resamples for the {:.0} % intervals ...",
                self.spec.inputs.len(),
                self.spec.bootstrap,
                100.0 * self.spec.confidence
            )
        })
    }

    fn clean_up(&self) {
        let _ = std::fs::remove_file(&self.rows_path);
    }
}

/// Write the indices of a whole study (a run, or merged shards) and say what they rest on.
pub fn finish_indices(
    study: &Study,
    spec: &SensitivitySpec,
    result: &SensitivityResult,
    dir: &Path,
) -> Result<Finished, ExecError> {
    Ok(Finished {
        written: output::sensitivity::write(study, spec, result, dir)?,
        summary: output::sensitivity::summary_text(spec, result),
        failed: result.rows_without_output() as u64,
        failure_note: Some(
            "rows had no output (their base-sample groups were dropped from the indices; see rows_without_output in \
             sobol.parquet)"
                .to_owned(),
        ),
        shard_note: None,
    })
}
