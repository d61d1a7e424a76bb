//! The monte-carlo (and DOE) job: units are [`Block`]s of samples, design after design; the
//! stream is samples.parquet (or, for a shard, `samples/part-I-of-N.parquet`), grown part by part
//! ([`SamplesFile`]); the state is every design's streaming statistics and the parts' sizes.

use super::engine::{Finished, Job, Stream};
use super::{ExecError, Shard};
use crate::output::montecarlo::{EncodedPart, SamplesFile, encode_part};
use crate::output::{self, OutputError};
use crate::study::Study;
use crate::study::montecarlo::{Block, MonteCarloResult, MonteCarloSpec, blocks};
use crate::study::sample::{DesignContext, DesignSummary, SampleRow, accumulate, evaluate_block};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// What a monte-carlo checkpoint holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloState {
    /// Every design's statistics so far (designs not started yet are empty).
    pub summaries: Vec<DesignSummary>,
    /// Per design: reasons of infeasible or failed samples, with their counts.
    pub reasons: Vec<BTreeMap<String, u64>>,
    /// Bytes of every part of the samples file, in order ([`SamplesFile::resume`]).
    pub sample_parts: Vec<u64>,
}

/// A monte-carlo study as a job.
pub struct MonteCarloJob<'a> {
    study: &'a Study,
    spec: &'a MonteCarloSpec,
    blocks: Vec<Block>,
    dir: PathBuf,
    shard: Option<Shard>,
    samples_path: PathBuf,
    metadata: Vec<(String, String)>,
    /// The design of the blocks being evaluated (a context solves the median occupant's
    /// amplitude once; blocks of one design follow each other).
    context: Mutex<Option<(usize, Arc<DesignContext<'a>>)>>,
}

impl<'a> MonteCarloJob<'a> {
    pub fn new(study: &'a Study, spec: &'a MonteCarloSpec, dir: &Path, shard: Option<Shard>) -> Self {
        let samples_path = match shard {
            None => dir.join("samples.parquet"),
            Some(s) => dir
                .join("samples")
                .join(format!("part-{}-of-{}.parquet", s.index, s.count)),
        };
        MonteCarloJob {
            study,
            spec,
            blocks: blocks(spec),
            dir: dir.to_owned(),
            shard,
            samples_path,
            metadata: output::montecarlo::metadata(study),
            context: Mutex::new(None),
        }
    }

    /// The file whose presence means the run is complete: designs.parquet, or a shard's part.
    pub fn completion_path(&self) -> PathBuf {
        match self.shard {
            None => self.dir.join("designs.parquet"),
            Some(_) => self.samples_path.clone(),
        }
    }

    fn context(&self, design: usize) -> Result<Arc<DesignContext<'a>>, ExecError> {
        let mut slot = self.context.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((d, ctx)) = slot.as_ref()
            && *d == design
        {
            return Ok(ctx.clone());
        }
        let shared = self.spec.designs.len() != 1;
        let ctx = Arc::new(DesignContext::new(
            self.study,
            &self.spec.setup,
            &self.spec.designs[design],
            shared,
        )?);
        *slot = Some((design, ctx.clone()));
        Ok(ctx)
    }
}

impl Stream for SamplesFile {
    type Part = EncodedPart;
    fn append(&mut self, part: EncodedPart) -> Result<(), ExecError> {
        Ok(SamplesFile::append(self, part)?)
    }
    fn sync(&mut self) -> Result<(), ExecError> {
        Ok(SamplesFile::sync(self)?)
    }
}

impl Job for MonteCarloJob<'_> {
    type State = MonteCarloState;
    type Evaluated = Vec<SampleRow>;
    type Stream = SamplesFile;
    const PIPELINED: bool = true;
    const TRAVELS: bool = cfg!(feature = "mpi");

    #[cfg(feature = "mpi")]
    fn encode_evaluated(&self, rows: &Vec<SampleRow>) -> Option<Result<Vec<u8>, ExecError>> {
        Some(bincode::serialize(rows).map_err(|e| ExecError::Encode {
            what: "evaluated samples",
            reason: e.to_string(),
        }))
    }

    #[cfg(feature = "mpi")]
    fn decode_evaluated(&self, bytes: &[u8]) -> Option<Result<Vec<SampleRow>, ExecError>> {
        Some(bincode::deserialize(bytes).map_err(|e| ExecError::Remote {
            unit: 0,
            reason: format!("evaluated samples do not decode: {e}"),
        }))
    }

    fn unit_label(&self) -> &'static str {
        "samples"
    }

    fn units(&self) -> u64 {
        self.blocks.len() as u64
    }

    fn weight(&self, unit: u64) -> u64 {
        let b = self.blocks[unit as usize];
        b.end - b.start
    }

    fn fresh(&self, _first_unit: u64) -> Result<MonteCarloState, ExecError> {
        Ok(MonteCarloState {
            summaries: self.spec.designs.iter().cloned().map(DesignSummary::new).collect(),
            reasons: vec![BTreeMap::new(); self.spec.designs.len()],
            sample_parts: Vec::new(),
        })
    }

    fn open_stream(&self, resumed: Option<&MonteCarloState>) -> Result<Option<SamplesFile>, ExecError> {
        if !self.spec.write_samples {
            return Ok(None);
        }
        Ok(Some(match resumed {
            Some(state) => {
                SamplesFile::resume(&self.samples_path, &state.sample_parts).map_err(|e| ExecError::Stream {
                    path: self.samples_path.clone(),
                    reason: e.to_string(),
                })?
            }
            None => SamplesFile::create(&self.samples_path)?,
        }))
    }

    fn evaluate(&self, unit: u64) -> Result<Vec<SampleRow>, ExecError> {
        let block = self.blocks[unit as usize];
        self.evaluate_piece(unit, 0..block.end - block.start)
    }

    /// Sample i is drawn from (seed, i) and evaluated alone, so a block's samples can be cut
    /// anywhere.
    const CUTS: bool = true;

    fn evaluate_piece(&self, unit: u64, items: Range<u64>) -> Result<Vec<SampleRow>, ExecError> {
        let block = self.blocks[unit as usize];
        let ctx = self.context(block.design)?;
        Ok(evaluate_block(&ctx, block.start + items.start..block.start + items.end))
    }

    fn join_pieces(&self, pieces: Vec<Vec<SampleRow>>) -> Vec<SampleRow> {
        pieces.concat()
    }

    fn fold(
        &self,
        state: &mut MonteCarloState,
        unit: u64,
        rows: Vec<SampleRow>,
    ) -> Result<Option<EncodedPart>, ExecError> {
        let block = self.blocks[unit as usize];
        accumulate(
            &mut state.summaries[block.design],
            &rows,
            &mut state.reasons[block.design],
        );
        if !self.spec.write_samples {
            return Ok(None);
        }
        let branches = self.spec.setup.population.branches.len();
        let part = encode_part(
            &self.spec.designs[block.design],
            &rows,
            branches,
            crate::study::objectives::Measured::of(self.study),
            &self.metadata,
        )
        .map_err(|reason| OutputError::Table {
            path: self.samples_path.clone(),
            reason: format!("block {}: {reason}", block.index),
        })?;
        state.sample_parts.push(part.bytes.len() as u64);
        Ok(Some(part))
    }

    fn finish(
        &self,
        state: MonteCarloState,
        samples: Option<SamplesFile>,
        units: Range<u64>,
        _: &(dyn Fn(u64) + Sync),
    ) -> Result<Finished, ExecError> {
        let mut finished = Finished::default();
        if let Some(samples) = samples {
            samples.finish()?;
            finished.written.push(self.samples_path.clone());
        }
        let result = MonteCarloResult {
            designs: state.summaries,
        };
        match self.shard {
            None => {
                finished.written.push(output::montecarlo::write_designs(
                    self.study,
                    &self.spec.setup,
                    &result,
                    &self.dir,
                )?);
                finished.summary = output::montecarlo::summary_text(&result, &self.spec.setup);
            }
            Some(_) => {
                let samples: u64 = units.map(|u| self.weight(u)).sum();
                finished.shard_note = Some(format!(
                    "shard done: {samples} samples; combine the shards with `seatopt merge {}`",
                    self.dir.display()
                ));
            }
        }
        finished.failed = result.designs.iter().map(|d| d.failed).sum();
        finished.failure_note = Some("samples failed (status \"failed\" in samples.parquet)".to_owned());
        Ok(finished)
    }
}
