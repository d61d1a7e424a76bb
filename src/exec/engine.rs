//! The loop every long run goes through: units of work, checkpoints, Ctrl-C, resume.
//!
//! A kind describes its run as a [`Job`]: a number of units (monte-carlo blocks, sensitivity
//! chunks, pareto generations), how to evaluate one, how to fold an evaluated unit into its state
//! (and what to append to its output stream), and how to finish. [`drive`] then:
//! 1. takes this process's units (all, or its shard's contiguous slice);
//! 2. starts from the checkpoint (`--resume`), or fresh;
//! 3. evaluates unit k + 1 on the rayon pool while, beside it in the same pool (`rayon::join`),
//!    unit k is folded and encoded (for a job whose units are independent; a pareto generation
//!    needs the one before, so it runs one after the other);
//! 4. hands what is to be stored to an I/O thread, which appends it to the stream and, when a
//!    checkpoint comes with it, syncs the stream before it writes the checkpoint (so a checkpoint
//!    never names bytes that are not on disk); a checkpoint is taken at most every
//!    [`CHECKPOINT_INTERVAL`] and after the last unit evaluated when the run is interrupted;
//! 5. stops after the unit in flight when Ctrl-C was pressed (exit 130, nothing computed lost),
//!    otherwise finishes the job and removes the checkpoint.
//!
//! The compute threads never wait for the bookkeeping, and the process never runs more busy
//! threads than the pool has. Since a unit's result depends only on the study and the unit's index,
//! and units are folded in order, the outputs are bit-identical for any thread count, any kill
//! point and any sharding.

use super::checkpoint::{self, Envelope};
use super::progress::thousands;
use super::{ExecError, Observer, Outcome, Report, Shard, interrupt};
use crate::study::Study;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The longest a kill -9 can cost (the time since the last checkpoint), and the shortest time
/// between checkpoints.
pub const CHECKPOINT_INTERVAL: Duration = Duration::from_secs(1);

/// Where a job's output goes between checkpoints (samples.parquet as it grows, a sensitivity run's
/// rows).
pub trait Stream: Send {
    /// What one unit appends.
    type Part: Send;
    fn append(&mut self, part: Self::Part) -> Result<(), ExecError>;
    /// Put everything appended so far on disk.
    fn sync(&mut self) -> Result<(), ExecError>;
}

/// The stream of a job that keeps its whole state in the checkpoint (pareto).
pub enum NoStream {}

impl Stream for NoStream {
    type Part = std::convert::Infallible;
    fn append(&mut self, part: Self::Part) -> Result<(), ExecError> {
        match part {}
    }
    fn sync(&mut self) -> Result<(), ExecError> {
        match *self {}
    }
}

/// What a finished job wrote and reports.
#[derive(Debug, Clone, Default)]
pub struct Finished {
    pub written: Vec<PathBuf>,
    /// The text printed on stdout (the designs' statistics, the front, the indices).
    pub summary: String,
    /// Samples (or rows) that failed; a run with failures exits with status 2.
    pub failed: u64,
    /// What the failures mean, for the warning.
    pub failure_note: Option<String>,
    /// A line for a shard that finished (how to merge).
    pub shard_note: Option<String>,
}

/// One kind of long run, as [`drive`] runs it.
pub trait Job: Sync {
    /// Everything needed to continue after a unit (besides the units' stream).
    type State: Serialize + DeserializeOwned + Send;
    /// An evaluated unit, before it is folded.
    type Evaluated: Send;
    type Stream: Stream;

    /// Whether unit k + 1 can be evaluated before unit k is folded (units are independent).
    const PIPELINED: bool;
    /// Whether an evaluated unit can travel between processes ([`Job::encode_evaluated`]).
    const TRAVELS: bool = false;
    /// Whether the job hands work to remote workers itself ([`map_tasks`]; a pareto generation's
    /// candidates), so that [`drive`] keeps them.
    const HANDS_OUT_TASKS: bool = false;

    /// What progress counts (`samples`, `rows`, `generations`).
    fn unit_label(&self) -> &'static str;
    /// Units of the whole study (a shard runs a contiguous slice of them).
    fn units(&self) -> u64;
    /// What one unit counts in progress (samples of a block, rows of a chunk, 1 generation).
    fn weight(&self, unit: u64) -> u64;
    /// The state before `first_unit`, the first unit of this process.
    fn fresh(&self, first_unit: u64) -> Result<Self::State, ExecError>;
    /// The stream, new or (when `resumed` is given) continued from the checkpoint's state.
    fn open_stream(&self, resumed: Option<&Self::State>) -> Result<Option<Self::Stream>, ExecError>;
    /// Evaluate unit `unit` (in parallel inside; independent of the state when PIPELINED).
    fn evaluate(&self, unit: u64) -> Result<Self::Evaluated, ExecError>;
    /// Fold an evaluated unit into the state; returns what to append to the stream. A fold that
    /// hands out work itself ([`map_tasks`]) and is interrupted returns
    /// [`ExecError::Interrupted`] with the state as it was before.
    fn fold(
        &self,
        state: &mut Self::State,
        unit: u64,
        evaluated: Self::Evaluated,
    ) -> Result<Option<<Self::Stream as Stream>::Part>, ExecError>;
    /// Write the results of units `units` (all of this process's), calling `progress` with the
    /// steps of [`Job::finishing_work`] done.
    fn finish(
        &self,
        state: Self::State,
        stream: Option<Self::Stream>,
        units: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Finished, ExecError>;
    /// Steps of work [`Job::finish`] does after the last unit, when it does enough to deserve a
    /// progress bar of its own (0: none), and what they are.
    fn finishing_work(&self, _units: &Range<u64>) -> (u64, &'static str) {
        (0, "")
    }
    /// A line for the person waiting while [`Job::finish`] works after the last unit, when that
    /// takes long enough to look like a hang (the bar has gone by then).
    fn finishing_note(&self, _units: &Range<u64>) -> Option<String> {
        None
    }
    /// Remove what only a resume would need, once the checkpoint is gone (a kill before that
    /// still finds what the checkpoint names).
    fn clean_up(&self) {}
    /// An evaluated unit as bytes for another process (a rank of an MPI run, [`Remote`]), every
    /// f64 bit kept; `None`: the job's units are evaluated where they are folded.
    fn encode_evaluated(&self, _evaluated: &Self::Evaluated) -> Option<Result<Vec<u8>, ExecError>> {
        None
    }
    /// [`Job::encode_evaluated`]'s bytes back (`None` likewise).
    fn decode_evaluated(&self, _bytes: &[u8]) -> Option<Result<Self::Evaluated, ExecError>> {
        None
    }
    /// Whether a unit can be cut into pieces of its items (samples, rows: what [`Job::weight`]
    /// counts), evaluated in different processes and joined ([`Job::evaluate_piece`],
    /// [`Job::join_pieces`]), so that a study of few long units still keeps many ranks busy.
    const CUTS: bool = false;
    /// Items `items` (of `0..weight(unit)`) of unit `unit`, evaluated alone: the unit's pieces,
    /// joined in order, are its evaluation bit for bit. A job that does not cut is asked for whole
    /// units only.
    fn evaluate_piece(&self, unit: u64, items: Range<u64>) -> Result<Self::Evaluated, ExecError> {
        debug_assert_eq!(items, 0..self.weight(unit), "a job that does not cut gets whole units");
        self.evaluate(unit)
    }
    /// A unit's evaluated pieces, in order, as the unit's evaluation.
    fn join_pieces(&self, mut pieces: Vec<Self::Evaluated>) -> Self::Evaluated {
        assert_eq!(pieces.len(), 1, "a job that does not cut has one piece per unit");
        pieces.pop().expect("one piece")
    }
}

/// Items `items` of unit `unit`: what a remote worker is asked to evaluate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Piece {
    pub unit: u64,
    pub items: Range<u64>,
}

/// What went between this process and its remote workers during a run (for the line an MPI run
/// prints at its end, and the benches).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Traffic {
    /// Messages sent to the workers (pieces, tasks, stops) and their bytes.
    pub messages_out: u64,
    pub bytes_out: u64,
    /// Results that came back and their bytes.
    pub messages_in: u64,
    pub bytes_in: u64,
    /// Seconds this process spent sending and receiving messages (the probes that found
    /// nothing, while it waited, not counted).
    pub seconds_in_mpi: f64,
}

/// A unit another process returned: evaluated and encoded, or why it failed there.
#[derive(Debug)]
pub struct Returned {
    pub worker: usize,
    /// The unit (or task) it belongs to.
    pub unit: u64,
    /// Its piece's first item (0 for a whole unit or a task).
    pub first_item: u64,
    pub result: Result<Vec<u8>, String>,
}

/// Processes that evaluate units for this one: the other ranks of an MPI run
/// (`exec::cluster`, feature `mpi`). This process hands out units, folds every unit in order,
/// writes and checkpoints; since a unit's result depends only on the study and its index, the
/// outputs are those of one process, byte for byte, whoever evaluated each unit.
pub trait Remote: Send + Sync {
    /// How many workers there are.
    fn workers(&self) -> usize;
    /// Ask `worker` to evaluate `piece`.
    fn send(&self, worker: usize, piece: &Piece) -> Result<(), ExecError>;
    /// Ask `worker` to do task `task` described by `payload` (a pareto candidate); it comes back
    /// through [`Remote::try_receive`] with `unit` = `task`.
    fn send_task(&self, worker: usize, task: u64, payload: &[u8]) -> Result<(), ExecError>;
    /// A unit any worker returned, if one is there (does not wait).
    fn try_receive(&self) -> Result<Option<Returned>, ExecError>;
    /// Tell every worker that no unit follows (they finish the one they have and exit).
    fn stop(&self);
    /// What went to and came from the workers so far.
    fn traffic(&self) -> Traffic;
}

/// The remote workers of this process, once set ([`set_remote`]).
static REMOTE: std::sync::OnceLock<Box<dyn Remote>> = std::sync::OnceLock::new();

/// Make `remote` evaluate units of the jobs this process drives (once per process: an MPI world
/// is set up once).
pub fn set_remote(remote: Box<dyn Remote>) {
    let _ = REMOTE.set(remote);
}

/// The remote workers of this process, if any and not stopped (for jobs that hand out tasks of
/// their own, [`map_tasks`]).
pub fn remote() -> Option<&'static dyn Remote> {
    REMOTE.get().map(|r| &**r).filter(|r| r.workers() > 0)
}

/// `here(i)` for every i in 0..n, in order: on this process's threads, or with remote workers
/// (each task described by `payload(i)`, its result decoded by `decode`), this process taking
/// the next free task whenever none has come back.
pub fn map_tasks<T: Send>(
    n: usize,
    payload: impl Fn(usize) -> Vec<u8>,
    here: impl Fn(usize) -> T + Sync + Send,
    decode: impl Fn(&[u8]) -> Result<T, String>,
) -> Result<Vec<T>, ExecError> {
    use rayon::prelude::*;
    let Some(remote) = remote() else {
        return Ok((0..n).into_par_iter().map(here).collect());
    };
    let mut out: Vec<Option<T>> = (0..n).map(|_| None).collect();
    let mut held = vec![0usize; remote.workers()];
    let mut next = 0usize;
    // Tasks end together (a generation waits for its last one), so a worker holds two, not
    // three: a task queued behind others at the end is time the rest wait.
    let mut done = 0usize;
    while done < n {
        // An MPI launcher kills the ranks soon after its SIGTERM: this generation is given up
        // (the caller keeps its state as it was before) rather than finished.
        if interrupt::requested() {
            return Err(ExecError::Interrupted);
        }
        for (worker, h) in held.iter_mut().enumerate() {
            while *h < TASKS_PER_WORKER && next < n {
                remote.send_task(worker, next as u64, &payload(next))?;
                *h += 1;
                next += 1;
            }
        }
        // Every task that is back, then (the workers filled up again above on the next round)
        // one task here, or a short sleep when none is left.
        let mut received = false;
        while let Some(r) = remote.try_receive()? {
            received = true;
            held[r.worker] -= 1;
            let i = r.unit as usize;
            let value = r
                .result
                .and_then(|bytes| decode(&bytes))
                .map_err(|reason| ExecError::Remote { unit: r.unit, reason })?;
            if out[i].replace(value).is_none() {
                done += 1;
            }
        }
        if received {
            continue;
        }
        if next < n {
            out[next] = Some(here(next));
            next += 1;
            done += 1;
        } else {
            std::thread::sleep(POLL);
        }
    }
    Ok(out.into_iter().map(|v| v.expect("every task done")).collect())
}

/// Tell the remote workers, if any, that no unit follows (at the end of a command, however it
/// ended; a remote that was stopped already ignores it).
pub fn stop_remote() {
    if let Some(r) = REMOTE.get() {
        r.stop();
    }
}

/// Pieces each worker holds at once (one evaluating, two waiting), so that no worker idles
/// while rank 0 evaluates a piece of its own before it hands out the next.
const UNITS_PER_WORKER: usize = 3;

/// Tasks each worker holds at once in [`map_tasks`].
const TASKS_PER_WORKER: usize = 2;

/// How long [`UnitSource`] sleeps between looks for a returned unit when it has nothing to
/// evaluate itself.
const POLL: Duration = Duration::from_micros(200);

/// The time one piece of a unit should take on a process's threads (jobs that cut their units,
/// [`Job::CUTS`]): long enough that a message per piece costs nothing, short enough that many
/// ranks share even one long unit and that rank 0 notices a stop within it.
const PIECE_SECONDS: f64 = 0.1;

/// Items of the first pieces, before this process has timed one.
const FIRST_PIECE_ITEMS: u64 = 16;

/// A piece that is back, not yet joined into its unit.
enum Got<E> {
    /// Evaluated in this process.
    Here(E),
    /// Evaluated by a worker, still encoded.
    Away(Vec<u8>),
}

/// The pieces of one unit that are back.
struct UnitPieces<E> {
    /// By first item.
    pieces: std::collections::BTreeMap<u64, Got<E>>,
    items: u64,
}

impl<E> Default for UnitPieces<E> {
    fn default() -> Self {
        UnitPieces {
            pieces: Default::default(),
            items: 0,
        }
    }
}

/// Where [`drive`] gets its evaluated units, in order: here, or with remote workers. Units are
/// cut into pieces (when the job cuts them) of about [`PIECE_SECONDS`] each, as timed on this
/// process, and handed out dynamically: a worker gets a piece whenever it returns one, so
/// uneven units balance. While a piece of the unit wanted next is out, this process evaluates
/// the next piece nobody has rather than wait. Since a unit's pieces joined are the unit, bit for
/// bit, how a unit was cut and who evaluated which piece never shows in the results.
struct UnitSource<'a, J: Job> {
    job: &'a J,
    remote: Option<&'a dyn Remote>,
    end: u64,
    /// The next piece nobody has: its unit and first item.
    cursor: (u64, u64),
    held: Vec<usize>,
    /// The pieces out, by unit and first item: their end.
    out: std::collections::BTreeMap<(u64, u64), u64>,
    back: std::collections::BTreeMap<u64, UnitPieces<J::Evaluated>>,
    /// Seconds per item on this process's threads, as last timed.
    seconds_per_item: Option<f64>,
    /// Pieces evaluated here and away.
    pieces_here: u64,
    pieces_away: u64,
}

impl<'a, J: Job> UnitSource<'a, J> {
    fn new(job: &'a J, remote: Option<&'a dyn Remote>, start: u64, end: u64) -> Self {
        let workers = remote.map_or(0, |r| r.workers());
        UnitSource {
            job,
            remote,
            end,
            cursor: (start, 0),
            held: vec![0; workers],
            out: Default::default(),
            back: Default::default(),
            seconds_per_item: None,
            pieces_here: 0,
            pieces_away: 0,
        }
    }

    /// The next piece nobody has, taken (`None`: every piece is out).
    fn cut(&mut self) -> Option<Piece> {
        let (unit, first) = self.cursor;
        if unit >= self.end {
            return None;
        }
        let weight = self.job.weight(unit);
        let size = if J::CUTS {
            let wanted = self.seconds_per_item.map_or(FIRST_PIECE_ITEMS, |s| {
                (PIECE_SECONDS / s.max(1e-12)).clamp(1.0, 1e12) as u64
            });
            wanted.max(1).min(weight - first)
        } else {
            weight
        };
        let last = first + size;
        self.cursor = if last >= weight { (unit + 1, 0) } else { (unit, last) };
        Some(Piece {
            unit,
            items: first..last,
        })
    }

    /// Evaluate `piece` on this process's threads and keep it.
    fn evaluate_here(&mut self, piece: Piece) -> Result<(), ExecError> {
        let started = Instant::now();
        let evaluated = self.job.evaluate_piece(piece.unit, piece.items.clone())?;
        let n = piece.items.end - piece.items.start;
        if n > 0 {
            self.seconds_per_item = Some(started.elapsed().as_secs_f64() / n as f64);
        }
        self.pieces_here += 1;
        self.keep(piece.unit, piece.items.start, n, Got::Here(evaluated));
        Ok(())
    }

    fn keep(&mut self, unit: u64, first_item: u64, items: u64, got: Got<J::Evaluated>) {
        let entry = self.back.entry(unit).or_default();
        entry.items += items;
        entry.pieces.insert(first_item, got);
    }

    /// Whether every piece of `unit` is back.
    fn complete(&self, unit: u64) -> bool {
        self.cursor.0 > unit
            && self
                .back
                .get(&unit)
                .is_some_and(|p| !p.pieces.is_empty() && p.items == self.job.weight(unit))
    }

    /// Unit `unit`'s pieces joined.
    fn take(&mut self, unit: u64) -> Result<J::Evaluated, ExecError> {
        let started = Instant::now();
        let back = self.back.remove(&unit).expect("a complete unit");
        let mut pieces = Vec::with_capacity(back.pieces.len());
        for got in back.pieces.into_values() {
            pieces.push(match got {
                Got::Here(e) => e,
                Got::Away(bytes) => self.job.decode_evaluated(&bytes).unwrap_or(Err(ExecError::Remote {
                    unit,
                    reason: "this job's units cannot travel between processes".to_owned(),
                }))?,
            });
        }
        let joined = match pieces.len() {
            1 => pieces.pop().expect("one piece"),
            _ => self.job.join_pieces(pieces),
        };
        note_joining(started.elapsed());
        Ok(joined)
    }

    /// Unit `unit` evaluated (units are asked for in increasing order); with remote workers,
    /// [`ExecError::Interrupted`] as soon as a stop is asked for (an MPI launcher kills the
    /// ranks soon after its SIGTERM: the units folded so far are checkpointed, the one wanted is
    /// given up).
    fn get(&mut self, unit: u64) -> Result<J::Evaluated, ExecError> {
        let Some(remote) = self.remote else {
            return self.job.evaluate(unit);
        };
        if self.cursor.0 < unit {
            self.cursor = (unit, 0);
        }
        loop {
            if self.complete(unit) {
                return self.take(unit);
            }
            if interrupt::requested() {
                return Err(ExecError::Interrupted);
            }
            // Every piece that is back first (one look per piece would leave workers idle while
            // this process evaluates), then the workers filled up again.
            while let Some(r) = remote.try_receive()? {
                self.held[r.worker] -= 1;
                self.pieces_away += 1;
                let bytes = r.result.map_err(|reason| ExecError::Remote { unit: r.unit, reason })?;
                let end = self
                    .out
                    .remove(&(r.unit, r.first_item))
                    .ok_or_else(|| ExecError::Remote {
                        unit: r.unit,
                        reason: format!("a piece from item {} was never handed out", r.first_item),
                    })?;
                self.keep(r.unit, r.first_item, end - r.first_item, Got::Away(bytes));
            }
            if self.complete(unit) {
                continue;
            }
            for worker in 0..self.held.len() {
                while self.held[worker] < UNITS_PER_WORKER {
                    let Some(piece) = self.cut() else { break };
                    remote.send(worker, &piece)?;
                    self.out.insert((piece.unit, piece.items.start), piece.items.end);
                    self.held[worker] += 1;
                }
            }
            // Every worker is full: the next piece nobody has is evaluated here (of the unit
            // wanted, or a later one while the wanted one's last pieces are out).
            match self.cut() {
                Some(piece) => self.evaluate_here(piece)?,
                None => std::thread::sleep(POLL),
            }
        }
    }

    /// Collect the pieces still out (their results are dropped: a resume evaluates them again)
    /// and stop the workers.
    fn finish(&mut self) {
        if let Some(remote) = self.remote {
            while self.held.iter().any(|h| *h > 0) {
                match remote.try_receive() {
                    Ok(Some(r)) => self.held[r.worker] -= 1,
                    Ok(None) => std::thread::sleep(POLL),
                    Err(_) => break,
                }
            }
            remote.stop();
        }
    }
}

/// Evaluate the pieces `link` hands this process (a worker rank of an MPI run) until told to
/// stop: each evaluated, encoded and returned.
pub fn serve<J: Job>(job: &J, link: &dyn WorkerLink) -> Result<(), ExecError> {
    // SEATOPT_MPI_TRACE: where a worker's time went, on stderr at the end (for the benches).
    let trace = std::env::var_os("SEATOPT_MPI_TRACE").is_some();
    let (mut waiting, mut working) = (Duration::ZERO, Duration::ZERO);
    loop {
        let t0 = Instant::now();
        let Some(piece) = link.next_piece()? else { break };
        waiting += t0.elapsed();
        let t1 = Instant::now();
        let result = job
            .evaluate_piece(piece.unit, piece.items.clone())
            .and_then(|e| {
                job.encode_evaluated(&e).unwrap_or(Err(ExecError::Remote {
                    unit: piece.unit,
                    reason: "this job's units cannot travel between processes".to_owned(),
                }))
            })
            .map_err(|e| e.to_string());
        link.give(piece.unit, piece.items.start, result)?;
        working += t1.elapsed();
    }
    if trace {
        eprintln!("worker: waiting {waiting:?}, working and sending {working:?}");
    }
    Ok(())
}

/// Do the tasks `link` hands this process (a worker rank of a pareto search over MPI) with `task`,
/// until told to stop.
pub fn serve_tasks(link: &dyn WorkerLink, task: impl Fn(&[u8]) -> Result<Vec<u8>, String>) -> Result<(), ExecError> {
    // SEATOPT_MPI_TRACE: where a worker's time went, on stderr at the end (for the benches).
    let trace = std::env::var_os("SEATOPT_MPI_TRACE").is_some();
    let (mut waiting, mut working, mut giving) = (Duration::ZERO, Duration::ZERO, Duration::ZERO);
    loop {
        let t0 = Instant::now();
        let work = link.next()?;
        waiting += t0.elapsed();
        match work {
            Work::Stop => {
                if trace {
                    eprintln!("worker: waiting {waiting:?}, working {working:?}, giving {giving:?}");
                }
                return Ok(());
            }
            Work::Task(id, payload) => {
                let t1 = Instant::now();
                let result = task(&payload);
                working += t1.elapsed();
                let t2 = Instant::now();
                link.give(id, 0, result)?;
                giving += t2.elapsed();
            }
            Work::Piece(piece) => {
                link.give(
                    piece.unit,
                    piece.items.start,
                    Err("this job has no units to hand out".to_owned()),
                )?;
            }
        }
    }
}

/// What a worker is given.
pub enum Work {
    Piece(Piece),
    Task(u64, Vec<u8>),
    Stop,
}

/// A worker's side of [`Remote`].
pub trait WorkerLink {
    /// The next piece of work.
    fn next(&self) -> Result<Work, ExecError>;
    /// The next piece of a unit to evaluate; `None`: stop.
    fn next_piece(&self) -> Result<Option<Piece>, ExecError> {
        match self.next()? {
            Work::Piece(p) => Ok(Some(p)),
            Work::Stop => Ok(None),
            Work::Task(id, _) => Err(ExecError::Remote {
                unit: id,
                reason: "a task was sent to a worker of a job with units".to_owned(),
            }),
        }
    }
    /// Return an evaluated piece (its unit and first item), or why it failed.
    fn give(&self, unit: u64, first_item: u64, result: Result<Vec<u8>, String>) -> Result<(), ExecError>;
}

/// Where and how [`drive`] runs a job.
pub struct Run<'a> {
    pub study: &'a Study,
    pub dir: &'a Path,
    pub shard: Option<Shard>,
    pub resume: bool,
    /// How the caller continues an interrupted run (`--resume`, or `resume=True` from Python).
    pub resume_hint: &'static str,
    /// The file whose presence, written for this study, means the run is complete.
    pub completion: PathBuf,
    pub observer: &'a mut dyn Observer,
}

impl Run<'_> {
    /// The checkpoint file of this run (one per shard).
    pub fn checkpoint_path(&self) -> PathBuf {
        self.dir.join(match self.shard {
            None => super::CHECKPOINT.to_owned(),
            Some(s) => format!("checkpoint-{}-of-{}.json", s.index, s.count),
        })
    }
}

/// Units a test may stop after, as if interrupted (`SEATOPT_STOP_AFTER_UNITS`, or for pareto runs
/// `SEATOPT_STOP_AFTER_GENERATION`).
fn stop_after_units() -> Option<u64> {
    ["SEATOPT_STOP_AFTER_UNITS", "SEATOPT_STOP_AFTER_GENERATION"]
        .iter()
        .find_map(|k| std::env::var(k).ok()?.parse().ok())
}

/// What every checkpoint of a run says besides its state.
struct Header<'a> {
    kind: &'static str,
    study_sha256: &'a str,
    inputs: Vec<checkpoint::InputHash>,
    shard: Option<Shard>,
}

impl Header<'_> {
    /// The checkpoint of `state` after the units before `next_unit`.
    fn encode<S: Serialize>(&self, state: &S, next_unit: u64) -> Result<Vec<u8>, ExecError> {
        checkpoint::encode(&Envelope {
            schema_version: checkpoint::SCHEMA_VERSION,
            kind: self.kind.to_owned(),
            study_sha256: self.study_sha256.to_owned(),
            inputs: self.inputs.clone(),
            shard: self.shard,
            next_unit,
            state,
        })
    }
}

/// What the compute side hands the I/O thread.
struct Stored<P> {
    part: Option<P>,
    checkpoint: Option<Vec<u8>>,
}

/// Nanoseconds this process spent joining and decoding what remote workers returned.
static JOINING_NS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Count `time` spent joining what remote workers returned (for the line at the end of an MPI
/// run).
pub fn note_joining(time: Duration) {
    JOINING_NS.fetch_add(time.as_nanos() as u64, std::sync::atomic::Ordering::Relaxed);
}

/// The line an MPI run prints at its end: how the work went round and what it cost rank 0.
fn traffic_line<J: Job>(workers: usize, t: &Traffic, source: &UnitSource<'_, J>) -> String {
    let mut line = format!("MPI: {} ranks", workers + 1);
    if source.pieces_here + source.pieces_away > 0 {
        line += &format!(
            "; {} pieces evaluated by rank 0, {} by the others",
            thousands(source.pieces_here),
            thousands(source.pieces_away)
        );
    }
    let per = |amount: f64, n: u64| if n == 0 { 0.0 } else { amount / n as f64 };
    let messages = t.messages_out + t.messages_in;
    let joining_s = JOINING_NS.load(std::sync::atomic::Ordering::Relaxed) as f64 * 1e-9;
    line += &format!(
        "; {} messages out ({:.0} bytes each), {} back ({:.0} bytes each); rank 0 spent {:.1} ms sending and \
         receiving them ({:.1} µs per message) and {:.1} ms decoding and joining what came back ({:.1} µs per \
         message back)",
        thousands(t.messages_out),
        per(t.bytes_out as f64, t.messages_out),
        thousands(t.messages_in),
        per(t.bytes_in as f64, t.messages_in),
        t.seconds_in_mpi * 1e3,
        per(t.seconds_in_mpi * 1e6, messages),
        joining_s * 1e3,
        per(joining_s * 1e6, t.messages_in),
    );
    line
}

/// Run `job` as the module doc says.
pub fn drive<J: Job>(job: &J, run: Run<'_>) -> Result<Report, ExecError> {
    let total_units = job.units();
    let range = run.shard.map_or(0..total_units, |s| s.range(total_units));
    let checkpoint_path = run.checkpoint_path();
    let header = Header {
        kind: run.study.kind.as_str(),
        study_sha256: &run.study.source.sha256,
        inputs: checkpoint::InputHash::of(run.study),
        shard: run.shard,
    };
    let resumed = if run.resume {
        checkpoint::read::<J::State>(&checkpoint_path, run.study, run.shard, range.clone())?
    } else {
        None
    };
    if run.resume && resumed.is_none() {
        if let Some(report) = super::already_complete(&run.completion, run.study, run.observer) {
            return Ok(report);
        }
        run.observer.notice(&format!(
            "nothing to resume in {} (no checkpoint, no finished run): starting fresh",
            run.dir.display()
        ));
    }
    let is_resumed = resumed.is_some();
    let weight_of = |r: Range<u64>| r.map(|u| job.weight(u)).sum::<u64>();
    let total_weight = weight_of(range.clone());
    let (mut state, mut next_unit) = match resumed {
        Some(e) => {
            run.observer.notice(&format!(
                "resuming from {}: {} of {} {} done",
                checkpoint_path.display(),
                thousands(weight_of(range.start..e.next_unit)),
                thousands(total_weight),
                job.unit_label()
            ));
            (e.state, e.next_unit)
        }
        None => (job.fresh(range.start)?, range.start),
    };
    let stream = job.open_stream(is_resumed.then_some(&state))?;
    run.observer
        .start(total_weight, weight_of(range.start..next_unit), job.unit_label());
    let started = Instant::now();
    let first_unit_here = next_unit;
    let stop_after = stop_after_units();
    let mut stopped = false;
    let mut last_checkpoint = Instant::now();
    let observer = &mut *run.observer;
    // Remote workers take units of jobs whose units are independent and can travel; the others
    // (a pareto generation needs the one before) run here, and the workers are let go.
    let remote = REMOTE.get().map(|r| &**r);
    let distributed = remote.filter(|r| r.workers() > 0 && J::PIPELINED && J::TRAVELS);
    if let Some(r) = remote
        && distributed.is_none()
        && !J::HANDS_OUT_TASKS
    {
        if r.workers() > 0 {
            observer.notice(&format!(
                "this study kind runs in one process: the {} other MPI ranks are not used",
                r.workers()
            ));
        }
        r.stop();
    }
    let mut source = UnitSource::new(job, distributed, next_unit, range.end);
    let stream = std::thread::scope(|scope| -> Result<Option<J::Stream>, ExecError> {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Stored<<J::Stream as Stream>::Part>>(2);
        let checkpoint_path = &checkpoint_path;
        let io = scope.spawn(move || -> Result<Option<J::Stream>, ExecError> {
            let mut stream = stream;
            for stored in rx {
                if let (Some(part), Some(stream)) = (stored.part, &mut stream) {
                    stream.append(part)?;
                    // To disk now, while the pool computes, so that neither a checkpoint nor the
                    // end of the run waits for many parts at once.
                    stream.sync()?;
                }
                if let Some(bytes) = &stored.checkpoint {
                    if let Some(stream) = &mut stream {
                        stream.sync()?;
                    }
                    checkpoint::write(checkpoint_path, bytes)?;
                }
            }
            Ok(stream)
        });
        // Fold an evaluated unit and encode what is to be stored.
        let book = |state: &mut J::State,
                    (unit, evaluated): (u64, J::Evaluated),
                    checkpoint_due: bool|
         -> Result<Stored<<J::Stream as Stream>::Part>, ExecError> {
            let part = job.fold(state, unit, evaluated)?;
            let checkpoint = match checkpoint_due {
                true => Some(header.encode(&*state, unit + 1)?),
                false => None,
            };
            Ok(Stored { part, checkpoint })
        };
        let mut outcome = Ok(());
        let mut abandoned = false;
        let mut in_flight: Option<(u64, J::Evaluated)> = None;
        while next_unit < range.end {
            if interrupt::requested() || stop_after.is_some_and(|n| next_unit - first_unit_here >= n) {
                stopped = true;
                break;
            }
            let unit = next_unit;
            let stored = if J::PIPELINED {
                let previous = in_flight.take();
                let due = previous.is_some() && last_checkpoint.elapsed() >= CHECKPOINT_INTERVAL;
                let (evaluated, stored) = rayon::join(
                    || source.get(unit),
                    || previous.map(|p| book(&mut state, p, due)).transpose(),
                );
                match (evaluated, stored) {
                    (Ok(e), Ok(s)) => {
                        in_flight = Some((unit, e));
                        if due {
                            last_checkpoint = Instant::now();
                        }
                        s
                    }
                    (Err(ExecError::Interrupted), Ok(s)) => {
                        // The unit before is folded; the one wanted is given up.
                        if let Some(stored) = s {
                            let _ = tx.send(stored);
                        }
                        stopped = true;
                        abandoned = true;
                        break;
                    }
                    (Err(e), _) | (_, Err(e)) => {
                        outcome = Err(e);
                        break;
                    }
                }
            } else {
                let due = last_checkpoint.elapsed() >= CHECKPOINT_INTERVAL;
                match source.get(unit).and_then(|e| book(&mut state, (unit, e), due)) {
                    Ok(s) => {
                        if due {
                            last_checkpoint = Instant::now();
                        }
                        Some(s)
                    }
                    Err(ExecError::Interrupted) => {
                        // The job left its state as before the unit (Job::fold).
                        stopped = true;
                        abandoned = true;
                        break;
                    }
                    Err(e) => {
                        outcome = Err(e);
                        break;
                    }
                }
            };
            if let Some(stored) = stored
                && tx.send(stored).is_err()
            {
                break; // the I/O thread failed: its error is reported below
            }
            next_unit += 1;
            observer.advance(job.weight(unit));
        }
        // The unit still in flight (also after an interrupt: nothing computed is lost). A
        // checkpoint only when the run stops early: a finishing run writes its results next (and a
        // run killed while finishing resumes from the checkpoint before). It is written before
        // the pieces still out are collected, since an MPI launcher kills the ranks soon after its
        // SIGTERM.
        if let Some(last) = in_flight.take()
            && outcome.is_ok()
        {
            match book(&mut state, last, stopped) {
                Ok(stored) => {
                    let _ = tx.send(stored);
                }
                Err(e) => outcome = Err(e),
            }
        } else if stopped && outcome.is_ok() && (!J::PIPELINED || abandoned) && next_unit > first_unit_here {
            // Units run one after the other (or up to the one given up) were folded already:
            // checkpoint what they hold.
            let _ = tx.send(Stored {
                part: None,
                checkpoint: Some(header.encode(&state, next_unit)?),
            });
        }
        drop(tx);
        let stream = io.join().map_err(|_| ExecError::IoThread)?;
        outcome.and(stream)
    });
    // The pieces still out are collected and the workers stopped; after an interrupt only once
    // the user has been told that the checkpoint is there, since an MPI launcher kills the ranks
    // soon after its SIGTERM.
    let stream = match stream {
        Ok(stream) if stopped => stream,
        stream => {
            source.finish();
            stream?
        }
    };
    let traffic = |observer: &mut dyn Observer, source: &UnitSource<'_, J>| {
        if let Some(r) = remote.filter(|r| r.workers() > 0)
            && (distributed.is_some() || J::HANDS_OUT_TASKS)
        {
            observer.status(&traffic_line(r.workers(), &r.traffic(), source));
        }
    };
    if stopped {
        observer.finish(false);
        let text = if next_unit > first_unit_here || is_resumed {
            format!(
                "interrupted: {} of {} {} done and checkpointed in {}; continue with {}",
                thousands(weight_of(range.start..next_unit)),
                thousands(total_weight),
                job.unit_label(),
                checkpoint_path.display(),
                run.resume_hint
            )
        } else {
            format!(
                "interrupted before the first unit of work finished: nothing to checkpoint; run again ({} starts \
                 fresh)",
                run.resume_hint
            )
        };
        observer.notice(&text);
        source.finish();
        traffic(observer, &source);
        let mut report = Report::new(Outcome::Interrupted);
        report.units_done = weight_of(first_unit_here..next_unit);
        report.seconds = started.elapsed().as_secs_f64();
        return Ok(report);
    }
    observer.finish(true);
    traffic(observer, &source);
    if let Some(note) = job.finishing_note(&range) {
        observer.status(&note);
    }
    let (work, what) = job.finishing_work(&range);
    let tick: super::progress::Tick = if work > 0 {
        observer.phase(work, what)
    } else {
        Box::new(|_| {})
    };
    let finished = job.finish(state, stream, range.clone(), &*tick);
    if work > 0 {
        observer.end_phase();
    }
    if let Err(ExecError::Interrupted) = finished {
        // Stopped while the results were being computed across MPI ranks (a pareto search's
        // final evaluations): the checkpoint of the last units stays for --resume.
        observer.notice(&format!(
            "interrupted while the results were being written: {} is kept; continue with {}",
            checkpoint_path.display(),
            run.resume_hint
        ));
        let mut report = Report::new(Outcome::Interrupted);
        report.units_done = weight_of(first_unit_here..range.end);
        report.seconds = started.elapsed().as_secs_f64();
        return Ok(report);
    }
    let finished = finished?;
    let _ = std::fs::remove_file(&checkpoint_path);
    job.clean_up();
    let mut report = Report::new(Outcome::Finished);
    report.units_done = weight_of(first_unit_here..range.end);
    report.unit = job.unit_label();
    report.seconds = started.elapsed().as_secs_f64();
    report.finished = finished;
    Ok(report)
}
