//! Running a study: the one loop that the CLI, the tests and the library share.
//!
//! [`run_study`] loads a study file and runs it into a results folder, whatever its kind:
//! - `evaluate` and the identification kinds are short: run, write, done;
//! - `monte-carlo` (and DOE), `sensitivity` and `pareto` are long: each is a [`engine::Job`] of
//!   units of work (blocks of samples, chunks of Saltelli rows, generations) that
//!   [`engine::drive`] runs with sharding (`--shard I/N`), the evaluate-while-writing pipeline,
//!   checkpoints at most once a second, Ctrl-C (stop at the next unit, exit 130) and an idempotent
//!   `--resume` (no checkpoint and no finished output: start fresh; finished: nothing to do;
//!   otherwise continue, bit-identical to an uninterrupted run).
//!
//! Progress and notices go to an [`Observer`] (the CLI's draws a progress bar on a terminal); the
//! caller gets a [`Report`] (what was written, the summary text, the [`Outcome`]) and maps it to
//! an exit status ([`Report::exit_code`]). [`merge`] combines the shards of a sharded run.
//!
//! Rooms: [`engine`] (the loop and the [`engine::Job`] trait), [`checkpoint`] (the envelope),
//! [`interrupt`] (Ctrl-C), [`progress`] (the terminal observer), and one file per long kind
//! ([`montecarlo`], [`sensitivity`], [`pareto`]) with its job.

pub mod checkpoint;
#[cfg(feature = "mpi")]
pub mod cluster;
pub mod engine;
pub mod folder;
pub mod interrupt;
pub mod merge;
pub mod montecarlo;
pub mod pareto;
pub mod progress;
pub mod sensitivity;

pub use engine::Finished;
pub use progress::{Observer, Silent, TerminalProgress};

use crate::output::{self, OutputError};
use crate::study::{RunError, Study, StudyError, StudyKind};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Name of the checkpoint file of an unsharded run in its output folder.
pub const CHECKPOINT: &str = "checkpoint.json";

/// Exit status of a run stopped by Ctrl-C (128 + SIGINT, the shell convention).
pub const EXIT_INTERRUPTED: u8 = 130;
/// Exit status of a run that finished with failed samples (or rows without an output).
pub const EXIT_SAMPLES_FAILED: u8 = 2;
/// Exit status of a command-line usage error (BSD's EX_USAGE).
pub const EXIT_USAGE: u8 = 64;

/// Shard `index` of `count` (`--shard I/N`): a contiguous slice of the study's units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// `I/N` with 0 ≤ I < N.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let (i, n) = text.split_once('/').ok_or("expected I/N, e.g. 0/4")?;
        let index: u64 = i
            .trim()
            .parse()
            .map_err(|_| format!("shard index {i:?} is not a whole number"))?;
        let count: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("shard count {n:?} is not a whole number"))?;
        if count == 0 || index >= count {
            return Err(format!("need 0 <= I < N, got {index}/{count}"));
        }
        Ok(Shard { index, count })
    }

    /// The units of `total` that this shard runs: shards in order cover every unit once, so their
    /// outputs concatenate to the single-process order.
    pub fn range(self, total: u64) -> std::ops::Range<u64> {
        (total * self.index / self.count)..(total * (self.index + 1) / self.count)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Options of `seatopt run`.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output folder (default `results/<study name>/`).
    pub out: Option<PathBuf>,
    /// No file list, no timing line (the observer decides about progress).
    pub quiet: bool,
    /// Continue from the checkpoint in the output folder (idempotent: see the module doc).
    pub resume: bool,
    /// Run only this shard (monte-carlo and sensitivity studies).
    pub shard: Option<Shard>,
    /// Skip the figures and the report.
    pub no_plots: bool,
    /// Run even when the output folder holds another study's results: every file of the earlier
    /// run is removed first ([`folder::clean`]).
    pub force: bool,
    /// Leave SIGINT to the embedding program (the Python module), which calls
    /// [`interrupt::request`] itself; `seatopt run` installs its own handler.
    pub keep_signal_handlers: bool,
    /// How the caller continues an interrupted run, for the message (default `--resume`; the
    /// Python module says `resume=True`).
    pub resume_hint: Option<&'static str>,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Every unit was evaluated and the results written.
    Finished,
    /// Stopped by Ctrl-C after a checkpoint.
    Interrupted,
    /// `--resume` found the finished results of this very study: nothing was touched.
    AlreadyComplete,
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct Report {
    pub outcome: Outcome,
    /// The results of the job (files, summary text, failures).
    pub finished: Finished,
    /// Work done by this process (samples, rows or generations), for the rate.
    pub units_done: u64,
    /// What [`Report::units_done`] counts.
    pub unit: &'static str,
    /// Seconds this process spent on the run.
    pub seconds: f64,
}

impl Report {
    fn new(outcome: Outcome) -> Self {
        Report {
            outcome,
            finished: Finished::default(),
            units_done: 0,
            unit: "",
            seconds: 0.0,
        }
    }

    /// The exit status: 0 ok (or already complete), 2 samples failed, 130 interrupted.
    pub fn exit_code(&self) -> u8 {
        match self.outcome {
            Outcome::Interrupted => EXIT_INTERRUPTED,
            Outcome::Finished if self.finished.failed > 0 => EXIT_SAMPLES_FAILED,
            Outcome::Finished | Outcome::AlreadyComplete => 0,
        }
    }
}

/// Why a run or a merge failed.
#[derive(Debug, thiserror::Error)]
pub enum ExecError {
    #[error(transparent)]
    Study(#[from] StudyError),
    /// A unit given up because the run was asked to stop in the middle of it (an MPI run, whose
    /// launcher kills the ranks soon after its SIGTERM); the job's state is as before the unit.
    #[error("interrupted in the middle of a unit of work")]
    Interrupted,
    /// A unit evaluated in another process (an MPI rank) failed there, or could not come back.
    #[error("unit {unit} on another MPI rank: {reason}")]
    Remote { unit: u64, reason: String },
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Identify(#[from] crate::identify::IdentifyError),
    /// `--resume` cannot use the checkpoint.
    #[error("--resume: {}: {problem}", path.display())]
    Checkpoint {
        path: PathBuf,
        problem: checkpoint::CheckpointProblem,
    },
    /// A stream file cannot be continued from its checkpoint.
    #[error("--resume: {}: {reason}", path.display())]
    Stream { path: PathBuf, reason: String },
    /// A command-line option that the study cannot take (a usage error).
    #[error("{option}: {reason}")]
    Usage { option: &'static str, reason: String },
    /// The shards of a folder cannot be merged.
    #[error("{}: {reason}", path.display())]
    Merge { path: PathBuf, reason: String },
    /// A value that could not be encoded.
    #[error("cannot encode the {what}: {reason}")]
    Encode { what: &'static str, reason: String },
    #[error("the I/O thread panicked")]
    IoThread,
    /// Another process holds the output folder's lock.
    #[error("another seatopt run ({}) is writing {}", pid.map_or_else(|| "pid unknown".to_owned(), |p| format!("pid {p}")), dir.display())]
    Locked { dir: PathBuf, pid: Option<u32> },
    /// The output folder holds the results of another study (`found` and `study` name each as
    /// `"name" (kind)`).
    #[error(
        "{} holds the results of study {found}, not of study {study}; choose another --out, or pass --force to \
         remove the earlier results first",
        dir.display()
    )]
    OtherStudy { dir: PathBuf, found: String, study: String },
    /// `--out` names something that is not a folder.
    #[error("--out {}: is a file, not a folder; a run writes a results folder", path.display())]
    NotAFolder { path: PathBuf },
    /// A run that failed, with what it left in its folder.
    #[error("{error}; {note}")]
    Left { error: Box<ExecError>, note: String },
}

impl ExecError {
    /// Whether this is a command-line usage error (exit status [`EXIT_USAGE`]).
    pub fn is_usage(&self) -> bool {
        match self {
            ExecError::Usage { .. } => true,
            ExecError::Left { error, .. } => error.is_usage(),
            _ => false,
        }
    }
}

/// Default output folder of a study: `results/<study name>/`.
pub fn default_output_dir(study: &Study) -> PathBuf {
    Path::new("results").join(&study.name)
}

/// `Some(report)` when `completion` holds this very study's finished results: said to the
/// observer, and nothing is touched (`--resume` on a finished run).
fn already_complete(completion: &Path, study: &Study, observer: &mut dyn Observer) -> Option<Report> {
    completed_for(completion, study).then(|| {
        observer.notice(&format!(
            "already complete: {} was written for this study; nothing to do",
            completion.display()
        ));
        Report::new(Outcome::AlreadyComplete)
    })
}

/// Whether `path` exists and was written for `study` (its Parquet metadata or, for a JSON shard
/// record, its `study_sha256` names the study's SHA-256).
pub fn completed_for(path: &Path, study: &Study) -> bool {
    let sha = match path.extension().and_then(|e| e.to_str()) {
        Some("parquet") => output::parquet::study_sha256_of(path),
        Some("json") => std::fs::read(path).ok().and_then(|b| {
            serde_json::from_slice::<serde_json::Value>(&b)
                .ok()?
                .get("study_sha256")?
                .as_str()
                .map(str::to_owned)
        }),
        _ => None,
    };
    sha.as_deref() == Some(study.source.sha256.as_str())
}

/// Run the study file `path` as `seatopt run` does: load it, run its kind, write its results and
/// (unless `no_plots` or a shard) `run.json`, the figures and the report.
pub fn run_study(path: &Path, options: &RunOptions, observer: &mut dyn Observer) -> Result<Report, ExecError> {
    let started = Instant::now();
    let study = Study::load(path)?;
    let dir = options.out.clone().unwrap_or_else(|| default_output_dir(&study));
    if let Some(shard) = options.shard
        && !matches!(study.kind, StudyKind::MonteCarlo(_) | StudyKind::Sensitivity(_))
    {
        return Err(ExecError::Usage {
            option: "--shard",
            reason: format!(
                "only monte-carlo and sensitivity studies are sharded (this one is \"{}\"; asked for {shard})",
                study.kind.as_str()
            ),
        });
    }
    if options.force && options.shard.is_some() {
        return Err(ExecError::Usage {
            option: "--force",
            reason: "cannot be used with --shard (each shard would remove the others' parts); empty the folder first, \
                     or choose another --out"
                .to_owned(),
        });
    }
    if dir.exists() && !dir.is_dir() {
        return Err(ExecError::NotAFolder { path: dir });
    }
    // The folders this run creates (the results folder and any missing parent, `results/`).
    let created: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
        .map(Path::to_owned)
        .collect();
    let lock = folder::FolderLock::take(&dir, &folder::lock_name(options.shard))?;
    // A run that fails leaves no folder it created and wrote no result in.
    let undo = |lock: folder::FolderLock, e: ExecError| {
        drop(lock);
        if !created.is_empty() {
            folder::remove_if_only_bookkeeping(&dir);
            for parent in &created[1..] {
                let _ = std::fs::remove_dir(parent);
            }
        }
        e
    };
    let kept = match prepare_folder(&study, &dir, options, observer) {
        Ok(kept) => kept,
        Err(e) => return Err(undo(lock, e)),
    };
    if let Some(w) = output::evaluate::seated_mass_warning(&study) {
        observer.notice(&format!("warning: {w}"));
    }
    for w in &study.warnings {
        observer.notice(&format!("warning: {w}"));
    }
    if !options.keep_signal_handlers {
        interrupt::install();
    }
    let result = run_kind(&study, &dir, options, observer, started);
    let mut report = match result {
        Ok(r) => r,
        Err(e) => {
            let e = left_behind(e, &study, &dir, options);
            if options.shard.is_none() {
                let files = folder::files_below(&dir)
                    .into_iter()
                    .filter(|f| !kept.contains(f))
                    .collect();
                // Best effort: the error being reported matters more than the manifest.
                let _ = folder::write_manifest(&dir, &folder::manifest_of(&study, "failed", files));
            }
            return Err(undo(lock, e));
        }
    };
    // The population kinds' summaries do not name their excitation: a measured record's two a_w
    // follow them (evaluate's summary has them per case).
    if !matches!(study.kind, StudyKind::Evaluate(_)) {
        for line in output::evaluate::record_lines(std::iter::once(study.excitation.as_ref())) {
            report.finished.summary.push_str(&line);
            report.finished.summary.push('\n');
        }
    }
    if report.outcome != Outcome::AlreadyComplete && options.shard.is_none() {
        let status = match report.outcome {
            Outcome::Interrupted => "interrupted",
            _ => "finished",
        };
        let files = folder::files_below(&dir)
            .into_iter()
            .filter(|f| !kept.contains(f))
            .collect();
        folder::write_manifest(&dir, &folder::manifest_of(&study, status, files))?;
    }
    drop(lock);
    Ok(report)
}

/// Run `study`'s kind into `dir`, then (finished, unsharded, with plots) write `run.json`, the
/// figures and the report.
fn run_kind(
    study: &Study,
    dir: &Path,
    options: &RunOptions,
    observer: &mut dyn Observer,
    started: Instant,
) -> Result<Report, ExecError> {
    let mut report = match &study.kind {
        StudyKind::Evaluate(spec) => short_run(study, dir, options, observer, "summary.parquet", |dir| {
            let result = crate::study::evaluate::run(study, spec)?;
            Ok(Finished {
                written: output::evaluate::write(study, &result, dir)?,
                summary: output::evaluate::summary_text(&result),
                ..Finished::default()
            })
        })?,
        StudyKind::Simulate(spec) => short_run(study, dir, options, observer, "summary.parquet", |dir| {
            let result = crate::study::simulate::run(study, spec)?;
            Ok(Finished {
                written: output::simulate::write(study, spec, &result, dir)?,
                summary: output::simulate::summary_text(spec, &result),
                ..Finished::default()
            })
        })?,
        StudyKind::SeatTest(spec) => short_run(study, dir, options, observer, "seat_test.parquet", |dir| {
            let result = crate::study::seat_test::run(study, spec)?;
            Ok(Finished {
                written: output::seat_test::write(study, spec, &result, dir)?,
                summary: output::seat_test::summary_text(study, spec, &result),
                ..Finished::default()
            })
        })?,
        StudyKind::Identify(spec) => short_run(study, dir, options, observer, "curves.parquet", |dir| {
            identify(study, spec, dir)
        })?,
        StudyKind::MonteCarlo(spec) => {
            let job = montecarlo::MonteCarloJob::new(study, spec, dir, options.shard);
            let completion = job.completion_path();
            engine::drive(&job, run(study, dir, options, completion, observer))?
        }
        StudyKind::Sensitivity(spec) => {
            let job = sensitivity::SensitivityJob::new(study, spec, dir, options.shard);
            let completion = job.completion_path();
            engine::drive(&job, run(study, dir, options, completion, observer))?
        }
        StudyKind::Pareto(spec) => {
            let job = pareto::ParetoJob::new(study, spec, dir);
            let completion = dir.join("front.parquet");
            engine::drive(&job, run(study, dir, options, completion, observer))?
        }
    };
    if report.outcome == Outcome::Finished && options.shard.is_none() && !options.no_plots {
        let record = output::figures::RunRecord::now(started.elapsed().as_secs_f64());
        let text = serde_json::to_string_pretty(&record).map_err(|e| ExecError::Encode {
            what: "run record",
            reason: e.to_string(),
        })?;
        output::parquet::write_text_atomic(&dir.join("run.json"), &text)?;
        let figures = output::figures::write_all(dir)?;
        report.finished.written.extend(figures);
    }
    Ok(report)
}

/// Make `dir` ready for a run of `study`: refuse another study's results (unless `--force`),
/// remove those of an earlier run (another study's with `--force`; this study's unless
/// `--resume`; never for a shard, whose folder its sibling shards share), write the manifest and
/// store the inputs. Returns the files of the folder that are not the run's (kept out of its
/// manifest).
fn prepare_folder(
    study: &Study,
    dir: &Path,
    options: &RunOptions,
    observer: &mut dyn Observer,
) -> Result<std::collections::BTreeSet<String>, ExecError> {
    let owner = folder::owner(dir);
    let mut cleaned = false;
    if let Some(owner) = &owner {
        let same = owner.study == study.name && owner.kind == study.kind.as_str();
        if !same && !options.force {
            return Err(ExecError::OtherStudy {
                dir: dir.to_owned(),
                found: format!("\"{}\" ({})", owner.study, owner.kind),
                study: format!("\"{}\" ({})", study.name, study.kind.as_str()),
            });
        }
        if (!same || !options.resume) && options.shard.is_none() {
            let removed = folder::clean(dir, owner)?;
            cleaned = true;
            if !same && removed > 0 {
                observer.notice(&format!(
                    "--force: removed {removed} files of study \"{}\" from {}",
                    owner.study,
                    dir.display()
                ));
            }
        }
    }
    let listed: std::collections::BTreeSet<String> = owner
        .as_ref()
        .and_then(|o| o.manifest.as_ref())
        .map(|m| m.files.iter().cloned().collect())
        .unwrap_or_default();
    let kept = folder::files_below(dir)
        .into_iter()
        .filter(|f| !listed.contains(f) && !folder::written_by_seatopt(f))
        .collect();
    // A resumed run keeps the manifest it finds until it ends; a finished one is not touched.
    if cleaned || folder::manifest(dir).is_none() {
        folder::write_manifest(dir, &folder::manifest_of(study, "running", Vec::new()))?;
    }
    folder::store_inputs(dir, study)?;
    Ok(kept)
}

/// `e`, with what the failed run left in `dir`: an unfinished samples file is removed unless a
/// checkpoint continues it (then `--resume` does).
fn left_behind(e: ExecError, study: &Study, dir: &Path, options: &RunOptions) -> ExecError {
    if !matches!(
        study.kind,
        StudyKind::MonteCarlo(_) | StudyKind::Sensitivity(_) | StudyKind::Pareto(_)
    ) {
        return e;
    }
    let checkpoint = dir.join(match options.shard {
        None => CHECKPOINT.to_owned(),
        Some(s) => format!("checkpoint-{}-of-{}.json", s.index, s.count),
    });
    let partials: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .chain(std::fs::read_dir(dir.join("samples")).into_iter().flatten())
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            // This run's own: a shard's carry its `I-of-N`, an unsharded run's none.
            p.file_name().is_some_and(|n| {
                let n = n.to_string_lossy();
                n.ends_with(".partial")
                    && match options.shard {
                        Some(s) => n.contains(&format!("{}-of-{}", s.index, s.count)),
                        None => !n.contains("-of-"),
                    }
            })
        })
        .collect();
    if matches!(
        e,
        ExecError::Checkpoint { .. } | ExecError::Stream { .. } | ExecError::Usage { .. }
    ) || partials.is_empty() && !checkpoint.exists()
    {
        return e;
    }
    let note = if checkpoint.exists() {
        format!(
            "the checkpoint {} is kept, with what it names: `seatopt run --resume` continues from it",
            checkpoint.display()
        )
    } else {
        let mut gone = Vec::new();
        for p in &partials {
            if std::fs::remove_file(p).is_ok() {
                gone.push(p.display().to_string());
            }
        }
        format!(
            "no checkpoint had been written, so the unfinished {} was removed; run again to start over",
            gone.join(", ")
        )
    };
    ExecError::Left {
        error: Box::new(e),
        note,
    }
}

fn run<'a>(
    study: &'a Study,
    dir: &'a Path,
    options: &RunOptions,
    completion: PathBuf,
    observer: &'a mut dyn Observer,
) -> engine::Run<'a> {
    engine::Run {
        study,
        dir,
        shard: options.shard,
        resume: options.resume,
        resume_hint: options.resume_hint.unwrap_or("--resume"),
        completion,
        observer,
    }
}

/// A kind without checkpoints: `--resume` on its finished results does nothing, otherwise it runs.
fn short_run(
    study: &Study,
    dir: &Path,
    options: &RunOptions,
    observer: &mut dyn Observer,
    completion: &str,
    body: impl FnOnce(&Path) -> Result<Finished, ExecError>,
) -> Result<Report, ExecError> {
    if options.resume
        && let Some(report) = already_complete(&dir.join(completion), study, observer)
    {
        return Ok(report);
    }
    let started = Instant::now();
    let mut report = Report::new(Outcome::Finished);
    report.finished = body(dir)?;
    report.seconds = started.elapsed().as_secs_f64();
    Ok(report)
}

fn identify(study: &Study, spec: &crate::study::identify::IdentifySpec, dir: &Path) -> Result<Finished, ExecError> {
    use crate::study::identify::IdentifySpec;
    let meta = output::montecarlo::metadata(study);
    Ok(match spec {
        IdentifySpec::Body { data, options } => {
            let d = match study.source.input("identify.data") {
                Some(input) => crate::identify::BodyData::from_csv_str(&data.display().to_string(), &input.text)?,
                None => crate::identify::BodyData::from_csv_file(data)?,
            };
            let fit = crate::identify::fit_body(&d, options)?;
            Finished {
                summary: fit.report(),
                written: output::identify::write_body(&fit, &d, dir, &meta)?,
                ..Finished::default()
            }
        }
        IdentifySpec::Foam { data, options } => {
            let d = match study.source.input("identify.data") {
                Some(input) => crate::identify::FoamData::from_csv_str(&data.display().to_string(), &input.text)?,
                None => crate::identify::FoamData::from_csv_file(data)?,
            };
            let fit = crate::identify::fit_foam(&d, options)?;
            Finished {
                summary: fit.report(),
                written: output::identify::write_foam(&fit, dir, &meta)?,
                ..Finished::default()
            }
        }
    })
}
