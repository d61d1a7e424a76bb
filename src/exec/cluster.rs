//! One study on many processes through MPI (cargo feature `mpi`): `mpirun -n N seatopt run
//! STUDY` or `srun seatopt run STUDY`.
//!
//! Rank 0 runs the study as one process would ([`super::engine::drive`]: the folder, the
//! checkpoints, the progress, folding every unit in order and writing the results); ranks 1…N−1
//! are workers. Rank 0 hands each worker units (monte-carlo blocks, Saltelli chunks) one ahead of
//! the one it evaluates and a new one whenever it returns one, so uneven units balance; it
//! evaluates units itself whenever every worker is full. Each process evaluates a unit on all its
//! threads. A unit's result depends only on the study and the unit's index, so the results are
//! the bytes of a single-process run for any N, and a checkpoint (written by rank 0 alone) resumes
//! with any number of ranks.
//!
//! Units are cut into pieces of their samples or rows (about 0.1 s of work each, as rank 0 times
//! them; [`super::engine::Job::CUTS`]), so that a study of a few long units still keeps every rank
//! busy; a unit's pieces joined are the unit, bit for bit.
//!
//! Messages (rank 0 → worker): tag [`TAG_UNIT`] with the piece (its unit, first item and end
//! item: 3 × 8 bytes, little-endian), or tag [`TAG_STOP`]. Worker → rank 0: tag [`TAG_RESULT`],
//! the unit's index, the piece's first item, one status byte (1: evaluated, 0: failed) and the
//! encoded piece ([`super::engine::Job::encode_evaluated`]) or the error's text.
//!
//! Signals: Slurm sends SIGTERM to every rank (then SIGKILL after its `KillWait`); Open MPI's
//! `mpirun`, on Ctrl-C or SIGTERM, sends the ranks SIGCONT, SIGTERM and one second
//! (`odls_base_sigkill_timeout`) later SIGKILL. Workers note and ignore the signals (rank 0
//! decides); rank 0 gives up the unit it is waiting for at once, checkpoints the units folded
//! before it, then collects the pieces still out and stops the workers (exit 130), well inside
//! that second. A rank that dies ends the job (MPI's default); the last checkpoint, written
//! atomically at most a second before, stays, and `--resume` continues from it.
//!
//! A pareto search's generations depend on each other: rank 0 runs NSGA-II and hands out the
//! pieces of each generation's candidates as tasks (tag [`TAG_TASK`]: the candidate's id, a range
//! of its occupants and its genes; back: those occupants' rows, every bit), evaluating pieces
//! itself meanwhile, and folds each candidate's rows in order.

use super::ExecError;
use super::engine::{Piece, Remote, Returned, Traffic, Work, WorkerLink};
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// A piece of a unit to evaluate.
pub const TAG_UNIT: i32 = 1;
/// No more units.
pub const TAG_STOP: i32 = 2;
/// An evaluated unit, or its failure.
pub const TAG_RESULT: i32 = 3;
/// A task: its id (8 bytes, little-endian) and its description (a piece of a pareto candidate).
pub const TAG_TASK: i32 = 4;

/// Threads of this rank's pool: the cores of the node shared among its ranks
/// (`OMPI_COMM_WORLD_LOCAL_SIZE`, `MPI_LOCALNRANKS` or `SLURM_NTASKS_PER_NODE`), unless
/// `RAYON_NUM_THREADS` says otherwise.
pub fn threads_per_rank() -> Option<usize> {
    if std::env::var_os("RAYON_NUM_THREADS").is_some() {
        return None;
    }
    let local: usize = ["OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS", "SLURM_NTASKS_PER_NODE"]
        .iter()
        .find_map(|k| std::env::var(k).ok()?.parse().ok())?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    Some((cores / local.max(1)).max(1))
}

/// The MPI world of this process (MPI is finalised when it is dropped).
pub struct Cluster {
    universe: Universe,
    world: SimpleCommunicator,
}

/// Whether this process was started by an MPI launcher (Open MPI's `mpirun`, MPICH's Hydra, or
/// Slurm's `srun` with PMI), so that MPI is initialised only then.
pub fn launched_by_mpi() -> bool {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "SLURM_STEP_NUM_TASKS"]
        .iter()
        .any(|k| std::env::var_os(k).is_some())
}

impl Cluster {
    /// Initialise MPI (calls come from one thread at a time: the one folding units).
    pub fn init() -> Option<Cluster> {
        let (universe, _level) = mpi::initialize_with_threading(mpi::Threading::Serialized)?;
        let world = universe.world();
        Some(Cluster { universe, world })
    }

    pub fn rank(&self) -> i32 {
        self.world.rank()
    }

    pub fn size(&self) -> i32 {
        self.world.size()
    }

    /// Rank 0's side: the other ranks as workers (it starts the thread that receives their
    /// results).
    pub fn coordinator(&self) -> Coordinator {
        let shared = std::sync::Arc::new(Shared {
            // MPI_COMM_WORLD itself (a duplicate would be another communicator than the
            // workers'): a second handle to it, which frees nothing when dropped.
            world: Mutex::new(World(self.universe.world())),
            counters: Default::default(),
            closing: Default::default(),
        });
        let (tx, rx) = std::sync::mpsc::channel();
        let listener = {
            let shared = shared.clone();
            std::thread::Builder::new()
                .name("seatopt-mpi-listener".to_owned())
                .spawn(move || shared.listen(tx))
                .ok()
        };
        Coordinator {
            shared,
            workers: (self.size() - 1).max(0) as usize,
            stopped: Default::default(),
            inbox: Mutex::new(rx),
            listener: Mutex::new(listener),
        }
    }

    /// A worker's side (ranks ≥ 1).
    pub fn worker(&self) -> Worker<'_> {
        Worker { world: &self.world }
    }
}

/// The communicator, used by one thread at a time (MPI initialised as `Serialized`).
struct World(SimpleCommunicator);

// SAFETY: MPI was initialised with MPI_THREAD_SERIALIZED and every call of rank 0's threads (the
// one folding units, the listener) goes through the mutex around this value, so no two threads
// call MPI at once.
unsafe impl Send for World {}

/// Rank 0: [`Remote`] over the other ranks. A thread of its own receives what the workers send
/// back as soon as it arrives, also while rank 0's compute threads evaluate a piece: a large result
/// goes by rendezvous, and its sender would otherwise wait for rank 0's next look instead of
/// evaluating its next piece.
pub struct Coordinator {
    shared: std::sync::Arc<Shared>,
    workers: usize,
    /// Whether the workers were told to stop (once: a later stop does nothing).
    stopped: std::sync::atomic::AtomicBool,
    /// What the listener received.
    inbox: Mutex<std::sync::mpsc::Receiver<Result<Returned, ExecError>>>,
    listener: Mutex<Option<std::thread::JoinHandle<()>>>,
}

/// What rank 0's threads share: the communicator (one MPI call at a time), the counts, and
/// whether the listener is to stop.
struct Shared {
    world: Mutex<World>,
    counters: Counters,
    closing: std::sync::atomic::AtomicBool,
}

/// How long the listener sleeps when nothing has come back.
const LISTEN_POLL: std::time::Duration = std::time::Duration::from_micros(100);

/// [`Traffic`] as it is counted.
#[derive(Default)]
struct Counters {
    messages_out: AtomicU64,
    bytes_out: AtomicU64,
    messages_in: AtomicU64,
    bytes_in: AtomicU64,
    nanoseconds_in_mpi: AtomicU64,
}

impl Shared {
    fn lock(&self) -> std::sync::MutexGuard<'_, World> {
        self.world.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Send `message` to `worker` with `tag`, counted.
    fn post(&self, worker: usize, message: &[u8], tag: i32) {
        let started = std::time::Instant::now();
        let world = self.lock();
        world.0.process_at_rank(worker as i32 + 1).send_with_tag(message, tag);
        drop(world);
        let c = &self.counters;
        c.messages_out.fetch_add(1, Ordering::Relaxed);
        c.bytes_out.fetch_add(message.len() as u64, Ordering::Relaxed);
        c.nanoseconds_in_mpi
            .fetch_add(started.elapsed().as_nanos() as u64, Ordering::Relaxed);
    }

    /// The listener's loop: every result that comes back, into `inbox`, until closing.
    fn listen(&self, inbox: std::sync::mpsc::Sender<Result<Returned, ExecError>>) {
        while !self.closing.load(Ordering::Acquire) {
            match self.receive() {
                Ok(Some(r)) => {
                    if inbox.send(Ok(r)).is_err() {
                        return;
                    }
                }
                Ok(None) => std::thread::sleep(LISTEN_POLL),
                Err(e) => {
                    let _ = inbox.send(Err(e));
                    return;
                }
            }
        }
    }

    /// A result any worker sent, if one is there (does not wait).
    fn receive(&self) -> Result<Option<Returned>, ExecError> {
        let started = std::time::Instant::now();
        let world = self.lock();
        // A probe, not a blocking receive: MPI libraries spin in one, taking a core from the
        // threads of this rank (the listener sleeps between probes).
        let probed = world.0.any_process().immediate_matched_probe_with_tag(TAG_RESULT);
        let received = probed.map(|(message, status)| {
            let mut bytes = vec![0u8; status.count(u8::equivalent_datatype()) as usize];
            let status = message.matched_receive_into(&mut bytes[..]);
            (bytes, status.source_rank())
        });
        drop(world);
        let c = &self.counters;
        // Only probes that found a message count: an empty probe is the wait of an idle rank 0.
        let Some((bytes, source)) = received else {
            return Ok(None);
        };
        c.nanoseconds_in_mpi
            .fetch_add(started.elapsed().as_nanos() as u64, Ordering::Relaxed);
        c.messages_in.fetch_add(1, Ordering::Relaxed);
        c.bytes_in.fetch_add(bytes.len() as u64, Ordering::Relaxed);
        if bytes.len() < 17 {
            return Err(ExecError::Remote {
                unit: 0,
                reason: format!("rank {source} sent {} bytes, not a piece", bytes.len()),
            });
        }
        let word = |i: usize| u64::from_le_bytes(bytes[8 * i..8 * i + 8].try_into().expect("8 bytes"));
        let (unit, first_item) = (word(0), word(1));
        let result = match bytes[16] {
            1 => Ok(bytes[17..].to_vec()),
            _ => Err(String::from_utf8_lossy(&bytes[17..]).into_owned()),
        };
        Ok(Some(Returned {
            worker: (source - 1) as usize,
            unit,
            first_item,
            result,
        }))
    }
}

impl Remote for Coordinator {
    fn workers(&self) -> usize {
        self.workers
    }

    fn send(&self, worker: usize, piece: &Piece) -> Result<(), ExecError> {
        let message: Vec<u8> = [piece.unit, piece.items.start, piece.items.end]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        self.shared.post(worker, &message, TAG_UNIT);
        Ok(())
    }

    fn send_task(&self, worker: usize, task: u64, payload: &[u8]) -> Result<(), ExecError> {
        let mut message = task.to_le_bytes().to_vec();
        message.extend_from_slice(payload);
        self.shared.post(worker, &message, TAG_TASK);
        Ok(())
    }

    fn try_receive(&self) -> Result<Option<Returned>, ExecError> {
        use std::sync::mpsc::TryRecvError;
        let inbox = self.inbox.lock().unwrap_or_else(|p| p.into_inner());
        match inbox.try_recv() {
            Ok(returned) => returned.map(Some),
            Err(TryRecvError::Empty) => Ok(None),
            Err(TryRecvError::Disconnected) => Err(ExecError::Remote {
                unit: 0,
                reason: "rank 0's listener for the workers' results has stopped".to_owned(),
            }),
        }
    }

    /// Tell every worker to stop, then stop the listener (before MPI is finalised).
    fn stop(&self) {
        if self.stopped.swap(true, Ordering::SeqCst) {
            return;
        }
        for worker in 0..self.workers {
            self.shared.post(worker, &[0u8], TAG_STOP);
        }
        self.shared.closing.store(true, Ordering::Release);
        if let Some(listener) = self.listener.lock().unwrap_or_else(|p| p.into_inner()).take() {
            let _ = listener.join();
        }
    }

    fn traffic(&self) -> Traffic {
        let c = &self.shared.counters;
        Traffic {
            messages_out: c.messages_out.load(Ordering::Relaxed),
            bytes_out: c.bytes_out.load(Ordering::Relaxed),
            messages_in: c.messages_in.load(Ordering::Relaxed),
            bytes_in: c.bytes_in.load(Ordering::Relaxed),
            seconds_in_mpi: c.nanoseconds_in_mpi.load(Ordering::Relaxed) as f64 * 1e-9,
        }
    }
}

/// A worker rank: [`WorkerLink`] to rank 0.
pub struct Worker<'a> {
    world: &'a SimpleCommunicator,
}

impl WorkerLink for Worker<'_> {
    fn next(&self) -> Result<Work, ExecError> {
        let (bytes, status) = self.world.process_at_rank(0).receive_vec::<u8>();
        match status.tag() {
            TAG_STOP => Ok(Work::Stop),
            TAG_UNIT if bytes.len() == 24 => {
                let word = |i: usize| u64::from_le_bytes(bytes[8 * i..8 * i + 8].try_into().expect("8 bytes"));
                Ok(Work::Piece(Piece {
                    unit: word(0),
                    items: word(1)..word(2),
                }))
            }
            TAG_TASK if bytes.len() >= 8 => Ok(Work::Task(
                u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")),
                bytes[8..].to_vec(),
            )),
            tag => Err(ExecError::Remote {
                unit: 0,
                reason: format!("rank 0 sent tag {tag} with {} bytes", bytes.len()),
            }),
        }
    }

    fn give(&self, unit: u64, first_item: u64, result: Result<Vec<u8>, String>) -> Result<(), ExecError> {
        let mut message = unit.to_le_bytes().to_vec();
        message.extend_from_slice(&first_item.to_le_bytes());
        match result {
            Ok(bytes) => {
                message.push(1);
                message.extend_from_slice(&bytes);
            }
            Err(why) => {
                message.push(0);
                message.extend_from_slice(why.as_bytes());
            }
        }
        self.world.process_at_rank(0).send_with_tag(&message[..], TAG_RESULT);
        Ok(())
    }
}

/// A worker rank's whole run of `study_path`: load the study, build its job as rank 0 does, and
/// evaluate the units rank 0 hands out until it says stop (kinds without travelling units wait
/// for that stop alone).
pub fn serve_study(cluster: &Cluster, study_path: &std::path::Path) -> Result<(), ExecError> {
    use crate::study::{Study, StudyKind};
    // Signals are rank 0's to act on: noted here, never acted on (the handler only sets a flag).
    super::interrupt::install();
    let worker = cluster.worker();
    let study = match Study::load(study_path) {
        Ok(s) => s,
        Err(e) => {
            // Rank 0 reports the same error; wait for its stop so that the job ends cleanly.
            while worker.next_piece()?.is_some() {}
            return Err(e.into());
        }
    };
    let dir = std::path::Path::new(".");
    match &study.kind {
        StudyKind::MonteCarlo(spec) => {
            super::engine::serve(&super::montecarlo::MonteCarloJob::new(&study, spec, dir, None), &worker)
        }
        StudyKind::Sensitivity(spec) => super::engine::serve(
            &super::sensitivity::SensitivityJob::new(&study, spec, dir, None),
            &worker,
        ),
        StudyKind::Pareto(spec) => {
            let contexts = crate::study::pareto::CandidateContexts::default();
            super::engine::serve_tasks(&worker, |payload| {
                let (id, occupants, x) = super::pareto::decode_piece(payload)?;
                super::pareto::encode_rows(&crate::study::pareto::candidate_rows(
                    &study, spec, &contexts, id, &x, occupants,
                ))
            })
        }
        _ => {
            while worker.next_piece()?.is_some() {}
            Ok(())
        }
    }
}
