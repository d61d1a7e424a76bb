//! The pareto job: units are NSGA-II generations, each needing the one before (so they are not
//! pipelined; the candidates of a generation, and each candidate's occupants, run in parallel
//! inside it); the whole search state is the checkpoint, there is no stream. Over MPI, a
//! generation's candidates × pieces of their occupants are the tasks handed out.

use super::ExecError;
use super::engine::{Finished, Job, NoStream};
use crate::output;
use crate::study::Study;
use crate::study::pareto::{self, ParetoSpec, ParetoState};
#[cfg(feature = "mpi")]
use crate::study::sample::SampleRow;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Pieces each rank gets per generation (at least): a generation's candidates are cut into pieces
/// of their occupants so that, also with more ranks than candidates, every rank has work and the
/// last pieces of a generation, which the others wait for, are short next to the whole.
#[cfg(feature = "mpi")]
const PIECES_PER_RANK: usize = 16;

/// A piece of a candidate as a task for another process: the candidate's id, its occupants (first
/// and end), then its genes (little-endian f64 bits).
pub fn encode_piece(id: u64, occupants: &Range<u64>, x: &[f64]) -> Vec<u8> {
    [id, occupants.start, occupants.end]
        .into_iter()
        .flat_map(u64::to_le_bytes)
        .chain(x.iter().flat_map(|v| v.to_le_bytes()))
        .collect()
}

/// [`encode_piece`]'s bytes back.
pub fn decode_piece(bytes: &[u8]) -> Result<(u64, Range<u64>, Vec<f64>), String> {
    if bytes.len() < 24 || !bytes.len().is_multiple_of(8) {
        return Err(format!("{} bytes are not a piece of a candidate", bytes.len()));
    }
    let words: Vec<u64> = bytes
        .chunks_exact(8)
        .map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    let x = words[3..].iter().map(|w| f64::from_bits(*w)).collect();
    Ok((words[0], words[1]..words[2], x))
}

/// A piece's rows for the process that asked: 1 and the rows, every f64 bit kept, or 0 (the
/// design could not be set up).
#[cfg(feature = "mpi")]
pub fn encode_rows(rows: &Option<Vec<SampleRow>>) -> Result<Vec<u8>, String> {
    match rows {
        None => Ok(vec![0]),
        Some(rows) => {
            let mut out = vec![1];
            bincode::serialize_into(&mut out, rows).map_err(|e| format!("cannot encode the rows: {e}"))?;
            Ok(out)
        }
    }
}

/// [`encode_rows`]'s bytes back.
#[cfg(feature = "mpi")]
pub fn decode_rows(bytes: &[u8]) -> Result<Option<Vec<SampleRow>>, String> {
    match bytes.split_first() {
        Some((0, _)) => Ok(None),
        Some((1, rows)) => bincode::deserialize(rows)
            .map(Some)
            .map_err(|e| format!("rows do not decode: {e}")),
        _ => Err(format!("{} bytes are not a piece's rows", bytes.len())),
    }
}

/// The occupants `0..n` cut into `k` contiguous pieces of `piece` occupants (the last one the
/// rest).
#[cfg(feature = "mpi")]
fn occupant_pieces(n: u64, piece: u64, k: u64) -> Vec<Range<u64>> {
    (0..k).map(|j| (j * piece).min(n)..((j + 1) * piece).min(n)).collect()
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

impl ParetoJob<'_> {
    /// A generation's candidates `xs` (ids from `base_id`) on this rank and `workers` others:
    /// each candidate's occupants cut into pieces ([`PIECES_PER_RANK`]), handed out dynamically,
    /// and each candidate's pieces folded in order here, so that its evaluation is the one of a
    /// single process, bit for bit.
    #[cfg(feature = "mpi")]
    fn evaluate_across_ranks(
        &self,
        workers: usize,
        designs: &[(u64, &[f64])],
    ) -> Result<Vec<pareto::Candidate>, ExecError> {
        use rayon::prelude::*;
        let (study, spec) = (self.study, self.spec);
        let n = spec.setup.population.size;
        let wanted = (PIECES_PER_RANK * (workers + 1))
            .div_ceil(designs.len().max(1))
            .clamp(1, n.max(1) as usize) as u64;
        // Pieces of whole rounds of this rank's threads (the ranks are taken to be alike), so
        // that no thread idles at the end of a piece.
        let threads = rayon::current_num_threads().max(1) as u64;
        let piece_len = (n.div_ceil(wanted).div_ceil(threads) * threads).max(1);
        let k = n.div_ceil(piece_len).max(1) as usize;
        let cuts = occupant_pieces(n, piece_len, k as u64);
        let piece = |t: usize| (t / k, &cuts[t % k]);
        let contexts = pareto::CandidateContexts::default();
        // Pieces evaluated here, or the bytes of pieces evaluated elsewhere: decoded below, on
        // every thread, not one by one as they arrive.
        enum Rows {
            Here(Option<Vec<SampleRow>>),
            Away(Vec<u8>),
        }
        let rows = super::engine::map_tasks(
            designs.len() * k,
            |t| {
                let (c, occupants) = piece(t);
                encode_piece(designs[c].0, occupants, designs[c].1)
            },
            |t| {
                let (c, occupants) = piece(t);
                let (id, x) = designs[c];
                Rows::Here(pareto::candidate_rows(study, spec, &contexts, id, x, occupants.clone()))
            },
            |bytes| Ok(Rows::Away(bytes.to_vec())),
        )?;
        let started = std::time::Instant::now();
        let candidates = rows
            .into_par_iter()
            .chunks(k)
            .enumerate()
            .map(|(c, pieces)| {
                let pieces = pieces
                    .into_iter()
                    .map(|r| match r {
                        Rows::Here(rows) => Ok(rows),
                        Rows::Away(bytes) => decode_rows(&bytes),
                    })
                    .collect::<Result<Vec<_>, String>>()
                    .map_err(|reason| ExecError::Remote {
                        unit: designs[c].0,
                        reason,
                    })?;
                Ok(pareto::candidate_from_rows(
                    spec,
                    designs[c].0,
                    designs[c].1,
                    pieces.iter().map(|r| r.as_deref()),
                ))
            })
            .collect();
        super::engine::note_joining(started.elapsed());
        candidates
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
            let evaluated = match super::engine::remote() {
                #[cfg(feature = "mpi")]
                Some(remote) => {
                    let designs: Vec<(u64, &[f64])> = xs
                        .iter()
                        .enumerate()
                        .map(|(i, x)| (base_id + i as u64, x.as_slice()))
                        .collect();
                    self.evaluate_across_ranks(remote.workers(), &designs)
                        .map(|c| c.into_iter().map(|c| c.evaluation).collect())
                }
                _ => {
                    use rayon::prelude::*;
                    Ok(xs
                        .par_iter()
                        .enumerate()
                        .map(|(i, x)| pareto::evaluate_candidate(study, spec, base_id + i as u64, x).evaluation)
                        .collect())
                }
            };
            evaluated.map_err(|e| {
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
        // The front's and the archive's designs are evaluated once more for their statistics:
        // across the ranks too.
        let (front, archive) = match super::engine::remote() {
            #[cfg(feature = "mpi")]
            Some(remote) => {
                let evaluate = |designs: &[(u64, &[f64])]| self.evaluate_across_ranks(remote.workers(), designs);
                output::pareto::members_with(&state, &evaluate)?
            }
            _ => output::pareto::members(self.study, self.spec, &state),
        };
        let written = output::pareto::write(self.study, self.spec, &state, &front, &archive, &self.dir)?;
        Ok(Finished {
            written,
            summary: output::pareto::summary_text(self.spec, &state, &front),
            ..Finished::default()
        })
    }
}
