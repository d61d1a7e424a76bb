//! The pareto job: units are NSGA-II generations, each needing the one before (so they are not
//! pipelined; the candidates of a generation, and each candidate's occupants, run in parallel
//! inside it); the whole search state is the checkpoint, there is no stream.

use super::ExecError;
use super::engine::{Finished, Job, NoStream};
use crate::output;
use crate::study::Study;
use crate::study::pareto::{self, ParetoSpec, ParetoState};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A candidate as a task for another process: its id, then its genes (little-endian f64 bits).
pub fn encode_candidate(id: u64, x: &[f64]) -> Vec<u8> {
    let mut out = id.to_le_bytes().to_vec();
    for v in x {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// [`encode_candidate`]'s bytes back.
pub fn decode_candidate(bytes: &[u8]) -> Result<(u64, Vec<f64>), String> {
    if bytes.len() < 8 || !(bytes.len() - 8).is_multiple_of(8) {
        return Err(format!("{} bytes are not a candidate", bytes.len()));
    }
    let id = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes"));
    let x = bytes[8..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    Ok((id, x))
}

/// A candidate's evaluation for the process that asked: the violation, then the objectives.
pub fn encode_evaluation(e: &crate::algo::nsga2::Evaluation) -> Vec<u8> {
    std::iter::once(e.violation)
        .chain(e.objectives.iter().copied())
        .flat_map(f64::to_le_bytes)
        .collect()
}

/// [`encode_evaluation`]'s bytes back.
pub fn decode_evaluation(bytes: &[u8]) -> Result<crate::algo::nsga2::Evaluation, String> {
    if bytes.is_empty() || !bytes.len().is_multiple_of(8) {
        return Err(format!("{} bytes are not an evaluation", bytes.len()));
    }
    let v: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    Ok(crate::algo::nsga2::Evaluation {
        violation: v[0],
        objectives: v[1..].to_vec(),
    })
}

/// A pareto study as a job.
pub struct ParetoJob<'a> {
    study: &'a Study,
    spec: &'a ParetoSpec,
    dir: PathBuf,
}

impl<'a> ParetoJob<'a> {
    pub fn new(study: &'a Study, spec: &'a ParetoSpec, dir: &Path) -> Self {
        ParetoJob {
            study,
            spec,
            dir: dir.to_owned(),
        }
    }
}

impl Job for ParetoJob<'_> {
    type State = ParetoState;
    type Evaluated = ();
    type Stream = NoStream;
    const PIPELINED: bool = false;
    const HANDS_OUT_TASKS: bool = true;

    fn unit_label(&self) -> &'static str {
        "generations"
    }

    fn units(&self) -> u64 {
        self.spec.generations as u64
    }

    fn weight(&self, _unit: u64) -> u64 {
        1
    }

    fn fresh(&self, _first_unit: u64) -> Result<ParetoState, ExecError> {
        Ok(pareto::start(self.study, self.spec)?)
    }

    fn open_stream(&self, _resumed: Option<&ParetoState>) -> Result<Option<NoStream>, ExecError> {
        Ok(None)
    }

    /// A generation's work needs the state: it is done in [`Job::fold`].
    fn evaluate(&self, _unit: u64) -> Result<(), ExecError> {
        Ok(())
    }

    fn fold(&self, state: &mut ParetoState, _unit: u64, _: ()) -> Result<Option<std::convert::Infallible>, ExecError> {
        let (study, spec) = (self.study, self.spec);
        // With remote workers a generation can be given up half way (an MPI launcher's SIGTERM):
        // the state before it is what the checkpoint then holds.
        let before = super::engine::remote().map(|_| state.clone());
        let mut interrupted = false;
        let stepped = pareto::step(state, |base_id, xs| {
            super::engine::map_tasks(
                xs.len(),
                |i| encode_candidate(base_id + i as u64, &xs[i]),
                |i| pareto::evaluate_candidate(study, spec, base_id + i as u64, &xs[i]).evaluation,
                decode_evaluation,
            )
            .map_err(|e| {
                interrupted = matches!(e, ExecError::Interrupted);
                crate::study::RunError::Elsewhere(e.to_string())
            })
        });
        match (stepped, before) {
            (Err(_), Some(before)) if interrupted => {
                *state = before;
                Err(ExecError::Interrupted)
            }
            (stepped, _) => {
                stepped?;
                Ok(None)
            }
        }
    }

    fn finish(
        &self,
        state: ParetoState,
        _: Option<NoStream>,
        _: Range<u64>,
        _: &(dyn Fn(u64) + Sync),
    ) -> Result<Finished, ExecError> {
        let (front, archive) = output::pareto::members(self.study, self.spec, &state);
        let written = output::pareto::write(self.study, self.spec, &state, &front, &archive, &self.dir)?;
        Ok(Finished {
            written,
            summary: output::pareto::summary_text(self.spec, &state, &front),
            ..Finished::default()
        })
    }
}
