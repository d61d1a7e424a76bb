//! The commands of the `seatopt` binary, as library functions (the binary only parses arguments).

use crate::output;
use crate::study::{Study, StudyError, StudyKind, evaluate};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use thiserror::Error;

/// Why a command failed.
#[derive(Debug, Error)]
pub enum AppError {
    #[error(transparent)]
    Study(#[from] StudyError),
    #[error(transparent)]
    Output(#[from] output::OutputError),
    #[error(transparent)]
    Iso(#[from] crate::iso2631::IsoError),
    #[error("--freq: {0}")]
    Frequency(String),
    #[error("{0}")]
    Run(String),
    #[error(transparent)]
    Identify(#[from] crate::identify::IdentifyError),
}

/// Default output folder of a study: `results/<study name>/`.
pub fn default_output_dir(study: &Study) -> PathBuf {
    Path::new("results").join(&study.name)
}

/// `seatopt check STUDY`: validate and describe the resolved cases.
pub fn check_study(path: &Path) -> Result<String, AppError> {
    let study = Study::load(path)?;
    match study.kind {
        StudyKind::Evaluate => {
            let resolved = evaluate::resolve(&study)?;
            Ok(output::evaluate::check_text(&study, &resolved))
        }
        StudyKind::MonteCarlo | StudyKind::Pareto | StudyKind::Sensitivity => Ok(monte_carlo_check_text(&study)),
        StudyKind::IdentifyBody | StudyKind::IdentifyFoam => Ok(format!(
            "study \"{}\" ({}) from {}: OK\n{:?}\n",
            study.name,
            study.kind.as_str(),
            study.source.path.display(),
            study.identify.as_ref().expect("an identification study has its spec")
        )),
    }
}

/// `seatopt run STUDY [--out DIR]`: run, write the results, print a summary.
pub fn run_study(path: &Path, out: Option<&Path>, quiet: bool) -> Result<ExitCode, AppError> {
    run_study_with(
        path,
        &RunOptions {
            out: out.map(Path::to_owned),
            quiet,
            resume: false,
            shard: None,
            no_plots: false,
        },
    )
}

/// Options of `seatopt run`.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output folder (default `results/<study name>/`).
    pub out: Option<PathBuf>,
    /// No progress bar, no file list.
    pub quiet: bool,
    /// Continue from the checkpoint in the output folder.
    pub resume: bool,
    /// `(I, N)`: evaluate only shard I of N (monte-carlo studies).
    pub shard: Option<(u64, u64)>,
    /// Skip the figures and the report.
    pub no_plots: bool,
}

/// `seatopt run STUDY [--out DIR] [--quiet] [--resume] [--shard I/N] [--no-plots]`: run, then
/// (unless `--no-plots` or a shard) write `run.json`, the figures and the report.
pub fn run_study_with(path: &Path, options: &RunOptions) -> Result<ExitCode, AppError> {
    let started = Instant::now();
    let code = run_study_inner(path, options)?;
    let finished = code == ExitCode::SUCCESS || code == ExitCode::from(2);
    if finished && options.shard.is_none() && !options.no_plots {
        let study = Study::load(path)?;
        let dir = options.out.clone().unwrap_or_else(|| default_output_dir(&study));
        let record = output::figures::RunRecord::now(started.elapsed().as_secs_f64());
        let text = serde_json::to_string_pretty(&record).map_err(|e| AppError::Run(e.to_string()))?;
        output::parquet::write_text_atomic(&dir.join("run.json"), &text)?;
        let written = output::figures::write_all(&dir)?;
        if !options.quiet {
            let n = written
                .iter()
                .filter(|p| p.extension().is_some_and(|e| e == "svg"))
                .count();
            println!(
                "wrote {n} figures (SVG + PNG) and {}",
                dir.join("report.html").display()
            );
        }
    }
    Ok(code)
}

/// `seatopt plot RESULTS_DIR`: the figures and report of a results folder, again.
pub fn plot_results(dir: &Path, quiet: bool) -> Result<ExitCode, AppError> {
    let written = output::figures::write_all(dir)?;
    if !quiet {
        for p in written {
            println!("wrote {}", p.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn run_study_inner(path: &Path, options: &RunOptions) -> Result<ExitCode, AppError> {
    let (out, quiet) = (options.out.as_deref(), options.quiet);
    if options.shard.is_some() {
        let study = Study::load(path)?;
        if !matches!(study.kind, StudyKind::MonteCarlo | StudyKind::Sensitivity) {
            return Err(AppError::Run(format!(
                "--shard: only monte-carlo and sensitivity studies are sharded (this one is \"{}\")",
                study.kind.as_str()
            )));
        }
    }
    let started = Instant::now();
    let study = Study::load(path)?;
    let dir = out.map(Path::to_owned).unwrap_or_else(|| default_output_dir(&study));
    if let Some(w) = output::evaluate::seated_mass_warning(&study) {
        eprintln!("warning: {w}");
    }
    match study.kind {
        StudyKind::Evaluate => {
            let result = evaluate::run(&study)?;
            let written = output::evaluate::write(&study, &result, &dir)?;
            print!("{}", output::evaluate::summary_text(&result));
            if !quiet {
                for p in written {
                    println!("wrote {}", p.display());
                }
                println!("done in {:.2} s", started.elapsed().as_secs_f64());
            }
        }
        StudyKind::MonteCarlo => return run_monte_carlo(&study, &dir, options, started),
        StudyKind::Pareto => return run_pareto(&study, &dir, options, started),
        StudyKind::IdentifyBody | StudyKind::IdentifyFoam => {
            let meta = output::montecarlo::metadata(&study);
            let written = match study.identify.as_ref().expect("an identification study has its spec") {
                crate::study::identify::IdentifySpec::Body { data, options } => {
                    let d = crate::identify::BodyData::from_csv_file(data)?;
                    let fit = crate::identify::fit_body(&d, options)?;
                    print!("{}", fit.report());
                    output::identify::write_body(&fit, &d, &dir, &meta)?
                }
                crate::study::identify::IdentifySpec::Foam { data, options } => {
                    let d = crate::identify::FoamData::from_csv_file(data)?;
                    let fit = crate::identify::fit_foam(&d, options)?;
                    print!("{}", fit.report());
                    output::identify::write_foam(&fit, &dir, &meta)?
                }
            };
            if !quiet {
                for p in written {
                    println!("wrote {}", p.display());
                }
                println!("done in {:.2} s", started.elapsed().as_secs_f64());
            }
        }
        StudyKind::Sensitivity => return run_sensitivity(&study, &dir, options, started),
    }
    Ok(ExitCode::SUCCESS)
}

/// `seatopt weighting NAME [--freq F1,F2,..] [--csv]`: the weighting's factor and phase, by default
/// at the exact one-third-octave centres 10^(n/10) Hz from 0.1 to 400 Hz.
pub fn weighting_table(name: &str, frequencies_hz: Option<&[f64]>, csv: bool) -> Result<String, AppError> {
    use crate::iso2631::{Weighting, third_octave_centres_hz};
    use std::fmt::Write as _;
    let w: Weighting = name.parse()?;
    let freqs = match frequencies_hz {
        Some(f) => {
            if let Some(bad) = f.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(AppError::Frequency(format!(
                    "every frequency must be a finite number > 0 Hz, got {bad}"
                )));
            }
            f.to_vec()
        }
        None => third_octave_centres_hz(0.1, 400.0),
    };
    let mut s = String::new();
    if csv {
        s.push_str("frequency_hz,factor,phase_deg\n");
        for f in freqs {
            let _ = writeln!(s, "{f},{},{}", w.factor(f), w.phase_deg(f));
        }
    } else {
        let _ = writeln!(s, "weighting {w} (ISO 8041-1:2017 analogue filter product)");
        let _ = writeln!(s, "{:>12} {:>10} {:>10}", "frequency_hz", "factor", "phase_deg");
        for f in freqs {
            let _ = writeln!(s, "{:>12.4} {:>10.4} {:>10.2}", f, w.factor(f), w.phase_deg(f));
        }
    }
    Ok(s)
}

/// A progress bar on stderr with rate and ETA; hidden when stderr is not a terminal or `quiet`.
fn progress_bar(total: u64, quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} samples  {per_sec}  ETA {eta}",
        )
        .expect("a valid template"),
    );
    bar
}

/// Set by Ctrl-C (SIGINT): long runs stop at their next checkpoint.
static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn install_interrupt_handler() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, std::sync::atomic::Ordering::SeqCst));
    });
}

fn interrupted() -> bool {
    INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst)
}

/// Exit code of a run stopped by Ctrl-C (128 + SIGINT, the shell convention).
pub const EXIT_INTERRUPTED: u8 = 130;

/// Checkpoint and samples file names of a (possibly sharded) monte-carlo run.
fn monte_carlo_paths(dir: &Path, shard: Option<(u64, u64)>) -> (PathBuf, PathBuf) {
    match shard {
        None => (dir.join(CHECKPOINT), dir.join("samples.parquet")),
        Some((i, n)) => (
            dir.join(format!("checkpoint-{i}-of-{n}.json")),
            dir.join("samples").join(format!("part-{i}-of-{n}.parquet")),
        ),
    }
}

fn run_monte_carlo(study: &Study, dir: &Path, options: &RunOptions, started: Instant) -> Result<ExitCode, AppError> {
    use crate::study::montecarlo::{self, DesignContext, MonteCarloProgress};
    install_interrupt_handler();
    let quiet = options.quiet;
    let spec = study.monte_carlo.as_ref().expect("a monte-carlo study has its spec");
    let blocks = montecarlo::blocks(spec);
    let range = match options.shard {
        None => 0..blocks.len() as u64,
        Some((i, n)) => montecarlo::shard_range(blocks.len() as u64, i, n),
    };
    let (checkpoint, samples_path) = monte_carlo_paths(dir, options.shard);
    let checkpoint = &checkpoint;
    let mut progress = if options.resume {
        let text = std::fs::read_to_string(checkpoint)
            .map_err(|e| AppError::Run(format!("--resume: cannot read {}: {e}", checkpoint.display())))?;
        let p: MonteCarloProgress = serde_json::from_str(&text).map_err(|e| {
            AppError::Run(format!(
                "--resume: {} is not a valid checkpoint: {e}",
                checkpoint.display()
            ))
        })?;
        if p.study_sha256 != study.source.sha256 {
            return Err(AppError::Run(format!(
                "--resume: {} was written for a different version of {}; run without --resume to start again",
                checkpoint.display(),
                study.source.path.display()
            )));
        }
        if p.shard != options.shard {
            return Err(AppError::Run(format!(
                "--resume: {} belongs to shard {:?}, not {:?}",
                checkpoint.display(),
                p.shard,
                options.shard
            )));
        }
        p
    } else {
        MonteCarloProgress::new(study, options.shard, range.start)
    };
    let samples_in = |r: std::ops::Range<u64>| -> u64 {
        blocks[r.start as usize..r.end as usize]
            .iter()
            .map(|b| b.end - b.start)
            .sum()
    };
    let total = samples_in(range.clone());
    let bar = progress_bar(total, quiet);
    bar.set_position(samples_in(range.start..progress.next_block.max(range.start)));
    let meta = output::montecarlo::metadata(study);
    let meta = &meta;
    let branches = spec.population.branches.len();
    let mut context: Option<(usize, DesignContext)> = None;
    // Block k + 1 is evaluated on the rayon pool while, beside it in the same pool (rayon::join),
    // block k is folded into the statistics and encoded as its part of samples.parquet (and, when
    // one is due, the checkpoint); an I/O thread then appends the part to the file and, when a
    // checkpoint comes with it, flushes the file to disk before writing the checkpoint (so a
    // checkpoint never names bytes that are not on disk). The compute threads never wait for the
    // bookkeeping, and the process never runs more busy threads than the pool has. A checkpoint is
    // written at most every CHECKPOINT_INTERVAL, and after the last block evaluated when the run is
    // interrupted (a run that finishes writes its results instead): a run killed outright loses at
    // most that much work, and a study of many designs does not serialise its statistics after
    // every block.
    struct Stored {
        part: Option<output::montecarlo::EncodedPart>,
        checkpoint_text: Option<String>,
    }
    const CHECKPOINT_INTERVAL: std::time::Duration = std::time::Duration::from_secs(1);
    let mut last_checkpoint = Instant::now();
    let mut stopped = false;
    let mut samples: Option<output::montecarlo::SamplesFile> = None;
    let mut next_block = progress.next_block;
    let resumed_parts = progress.sample_parts.clone();
    std::thread::scope(|scope| -> Result<(), AppError> {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Stored>(2);
        let samples_path = &samples_path;
        let io = scope.spawn(move || -> Result<Option<output::montecarlo::SamplesFile>, AppError> {
            // samples.parquet grows part by part: after the parts stored before a resume, each new
            // part as soon as it is encoded.
            let mut samples = match spec.write_samples {
                true if options.resume => Some(
                    output::montecarlo::SamplesFile::resume(samples_path, &resumed_parts)
                        .map_err(|e| AppError::Run(format!("--resume: {e}")))?,
                ),
                true => Some(output::montecarlo::SamplesFile::create(samples_path)?),
                false => None,
            };
            for stored in rx {
                if let (Some(part), Some(samples)) = (stored.part, &mut samples) {
                    samples.append(part)?;
                    // To disk now, while the pool computes, so that neither a checkpoint nor the
                    // end of the run waits for many parts at once.
                    samples.sync()?;
                }
                if let Some(text) = &stored.checkpoint_text {
                    if let Some(samples) = &mut samples {
                        samples.sync()?;
                    }
                    output::parquet::write_text_atomic(checkpoint, text)?;
                }
            }
            Ok(samples)
        });
        // Fold an evaluated block into `progress` and encode what is to be stored.
        let book = |progress: &mut MonteCarloProgress,
                    (block, rows): (montecarlo::Block, Vec<montecarlo::SampleRow>),
                    checkpoint_due: bool|
         -> Result<Stored, AppError> {
            montecarlo::accumulate(
                &mut progress.summaries[block.design],
                &rows,
                &mut progress.reasons[block.design],
            );
            progress.next_block = block.index + 1;
            let part = if spec.write_samples {
                let part = output::montecarlo::encode_part(&spec.designs[block.design], &rows, branches, meta)
                    .map_err(|e| AppError::Run(format!("{}: block {}: {e}", samples_path.display(), block.index)))?;
                progress.sample_parts.push(part.bytes.len() as u64);
                Some(part)
            } else {
                None
            };
            let checkpoint_text = checkpoint_due
                .then(|| serde_json::to_string(&*progress).map_err(|e| AppError::Run(format!("checkpoint: {e}"))))
                .transpose()?;
            Ok(Stored { part, checkpoint_text })
        };
        let mut outcome = Ok(());
        let mut evaluated: Option<(montecarlo::Block, Vec<montecarlo::SampleRow>)> = None;
        while next_block < range.end {
            if interrupted() {
                stopped = true;
                break;
            }
            let block = blocks[next_block as usize];
            if context.as_ref().is_none_or(|(d, _)| *d != block.design) {
                match DesignContext::new(study, &spec.designs[block.design]) {
                    Ok(ctx) => context = Some((block.design, ctx)),
                    Err(e) => {
                        outcome = Err(AppError::Run(e));
                        break;
                    }
                }
            }
            let ctx = &context.as_ref().expect("set above").1;
            let previous = evaluated.take();
            let checkpoint_due = previous.is_some() && last_checkpoint.elapsed() >= CHECKPOINT_INTERVAL;
            if checkpoint_due {
                last_checkpoint = Instant::now();
            }
            let (rows, stored) = rayon::join(
                || montecarlo::evaluate_block(ctx, block.start..block.end),
                || previous.map(|p| book(&mut progress, p, checkpoint_due)).transpose(),
            );
            let stored = match stored {
                Ok(s) => s,
                Err(e) => {
                    outcome = Err(e);
                    break;
                }
            };
            if let Some(stored) = stored
                && tx.send(stored).is_err()
            {
                break; // the I/O thread failed: its error is reported below
            }
            evaluated = Some((block, rows));
            next_block += 1;
            bar.inc(block.end - block.start);
        }
        // The last evaluated block (also after an interrupt: nothing computed is lost).
        if let Some(last) = evaluated.take()
            && outcome.is_ok()
        {
            // A checkpoint only when the run stops early: at the end the file is finished next
            // (a run killed while finishing resumes from the checkpoint before).
            match book(&mut progress, last, stopped) {
                Ok(stored) => {
                    let _ = tx.send(stored);
                }
                Err(e) => outcome = Err(e),
            }
        }
        drop(tx);
        let written = io.join().map_err(|_| AppError::Run("the I/O thread panicked".into()))?;
        samples = outcome.and(written)?;
        Ok(())
    })?;
    if stopped {
        bar.abandon();
        eprintln!(
            "interrupted: {} of {} blocks done and checkpointed in {}; continue with --resume",
            progress.next_block - range.start,
            range.end - range.start,
            checkpoint.display()
        );
        return Ok(ExitCode::from(EXIT_INTERRUPTED));
    }
    bar.finish_and_clear();
    let mut written = Vec::new();
    if let Some(samples) = samples {
        samples.finish()?;
        written.push(samples_path.clone());
    }
    let result = montecarlo::MonteCarloResult {
        designs: progress.summaries.clone(),
    };
    if options.shard.is_none() {
        written.push(output::montecarlo::write_designs(study, &result, dir)?);
        print!("{}", output::montecarlo::summary_text(&result));
    } else if !quiet {
        println!(
            "shard done: {total} samples; combine the shards with `seatopt merge {}`",
            dir.display()
        );
    }
    let _ = std::fs::remove_file(checkpoint);
    let elapsed = started.elapsed().as_secs_f64();
    if !quiet {
        for p in &written {
            println!("wrote {}", p.display());
        }
        println!(
            "done in {elapsed:.2} s ({:.0} samples/s on {} threads)",
            total as f64 / elapsed,
            rayon::current_num_threads()
        );
    }
    let failed: u64 = result.designs.iter().map(|d| d.failed).sum();
    if failed > 0 {
        eprintln!("warning: {failed} samples failed (status \"failed\" in samples.parquet)");
        return Ok(ExitCode::from(2));
    }
    Ok(ExitCode::SUCCESS)
}

/// `seatopt merge DIR`: combine `DIR/samples/part-I-of-N.parquet` of a sharded monte-carlo run
/// into `DIR/designs.parquet`, recomputing the statistics in the single-process order.
pub fn merge_shards(dir: &Path, quiet: bool) -> Result<ExitCode, AppError> {
    if dir.join("rows").is_dir() && !dir.join("samples").is_dir() {
        return merge_sensitivity(dir, quiet);
    }
    let samples = dir.join("samples");
    let mut found: Vec<(u64, u64, PathBuf)> = Vec::new();
    let entries = std::fs::read_dir(&samples).map_err(|e| {
        AppError::Run(format!(
            "{}: {e} (expected the parts of a sharded run)",
            samples.display()
        ))
    })?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let parsed = name
            .strip_prefix("part-")
            .and_then(|r| r.strip_suffix(".parquet"))
            .and_then(|r| r.split_once("-of-"))
            .and_then(|(i, n)| Some((i.parse::<u64>().ok()?, n.parse::<u64>().ok()?)));
        if let Some((i, n)) = parsed {
            found.push((i, n, e.path()));
        }
    }
    found.sort();
    let Some(&(_, n, _)) = found.first() else {
        return Err(AppError::Run(format!(
            "{}: no part-I-of-N.parquet files",
            samples.display()
        )));
    };
    if found.iter().any(|(_, m, _)| *m != n)
        || found.len() as u64 != n
        || found.iter().enumerate().any(|(k, (i, _, _))| *i != k as u64)
    {
        let have: Vec<String> = found.iter().map(|(i, m, _)| format!("{i}-of-{m}")).collect();
        return Err(AppError::Run(format!(
            "{}: incomplete or mixed shards (found {}); every part 0..N-1 of one N is needed",
            samples.display(),
            have.join(", ")
        )));
    }
    // The study travels in every part's metadata; all parts must agree.
    let mut study_text: Option<(String, String, String)> = None;
    for (_, _, p) in &found {
        let file = std::fs::File::open(p).map_err(|e| AppError::Run(format!("{}: {e}", p.display())))?;
        use polars::prelude::SerReader as _;
        let mut reader = polars::prelude::ParquetReader::new(file);
        let md = reader
            .get_metadata()
            .map_err(|e| AppError::Run(format!("{}: {e}", p.display())))?
            .clone();
        let get = |k: &str| {
            md.key_value_metadata()
                .as_ref()
                .and_then(|kv| kv.iter().find(|x| x.key == k).and_then(|x| x.value.clone()))
        };
        let (Some(sha), Some(text)) = (get("seatopt.study_sha256"), get("seatopt.study_toml")) else {
            return Err(AppError::Run(format!("{}: no seatopt study metadata", p.display())));
        };
        let path = get("seatopt.study_path").unwrap_or_else(|| "study.toml".to_owned());
        match &study_text {
            None => study_text = Some((sha, text, path)),
            Some((s, _, _)) if *s != sha => {
                return Err(AppError::Run(format!(
                    "{}: written for another study (SHA-256 differs)",
                    p.display()
                )));
            }
            _ => {}
        }
    }
    let (_, text, path) = study_text.expect("at least one part");
    let study = Study::from_toml(Path::new(&path), &text)?;
    let parts: Vec<PathBuf> = found.into_iter().map(|(_, _, p)| p).collect();
    let result = output::montecarlo::summaries_from_samples(&study, &parts)?;
    let written = output::montecarlo::write_designs(&study, &result, dir)?;
    print!("{}", output::montecarlo::summary_text(&result));
    if !quiet {
        println!("merged {} shards; wrote {}", parts.len(), written.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// What `seatopt check` prints for a monte-carlo study.
fn monte_carlo_check_text(study: &Study) -> String {
    use crate::study::montecarlo::{DesignContext, Scratch, evaluate_sample};
    use std::fmt::Write as _;
    let spec = study.monte_carlo.as_ref().expect("a monte-carlo study has its spec");
    let mut s = String::new();
    let _ = writeln!(
        s,
        "study \"{}\" (monte-carlo) from {}: OK\n{} designs × {} occupants = {} samples, seed {}, blocks of {}",
        study.name,
        study.source.path.display(),
        spec.designs.len(),
        spec.population.size,
        spec.designs.len() as u64 * spec.population.size,
        study.seed,
        spec.block_size
    );
    let m = spec.population.median();
    let _ = writeln!(
        s,
        "median occupant: {:.1} kg, seat-load fraction {:.3}, seated mass {:.2} kg, frame {:.2} kg",
        m.body_mass_kg,
        m.seat_load_fraction,
        m.seated_mass_kg(),
        m.frame_mass_kg()
    );
    for (p, b) in m.branches.iter().enumerate() {
        let _ = writeln!(
            s,
            "  branch {}: mass fraction {:.3}, {:.2} Hz, damping ratio {:.3}",
            p + 1,
            b.0,
            b.1,
            b.2
        );
    }
    if let Some(e) = &study.excitation {
        let _ = writeln!(
            s,
            "excitation {}: weighting {}, band {}-{} Hz, floor a_w {:.4} m/s²",
            e.label,
            e.weighting,
            e.band_hz.0,
            e.band_hz.1,
            e.floor_weighted_rms_m_per_s2()
        );
    }
    let _ = writeln!(s, "operating point of sample 0 on each design (first 10):");
    for d in spec.designs.iter().take(10) {
        match DesignContext::new(study, d) {
            Ok(ctx) => {
                let mut scratch = Scratch::new(&ctx);
                let r = evaluate_sample(&ctx, 0, &mut scratch);
                let o = &r.operating_point;
                let _ = writeln!(
                    s,
                    "  {}: h {} m, rho {} kg/m³, S {} m², plate {} kg -> pre-strain {:.4}, amplitude {:.4}, deflection {:.1} mm, k {:.0} Pa, alpha {:.3} [{}{}]",
                    d.name,
                    d.thickness_m,
                    d.density_kg_per_m3,
                    d.contact_area_m2,
                    d.plate_mass_kg,
                    o.pre_strain,
                    o.strain_amplitude,
                    r.objectives[6] * 1e3,
                    o.k_pa,
                    o.alpha,
                    r.status.as_str(),
                    r.reason.as_deref().map(|w| format!(": {w}")).unwrap_or_default()
                );
            }
            Err(e) => {
                let _ = writeln!(s, "  {}: {e}", d.name);
            }
        }
    }
    s
}

/// Name of the checkpoint file in a study's output folder.
pub const CHECKPOINT: &str = "checkpoint.json";

/// Load a pareto checkpoint, refusing one that belongs to another version of the study file.
pub fn load_pareto_checkpoint(study: &Study, dir: &Path) -> Result<crate::study::pareto::ParetoState, AppError> {
    let path = dir.join(CHECKPOINT);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| AppError::Run(format!("--resume: cannot read {}: {e}", path.display())))?;
    let state: crate::study::pareto::ParetoState = serde_json::from_str(&text)
        .map_err(|e| AppError::Run(format!("--resume: {} is not a valid checkpoint: {e}", path.display())))?;
    if state.study_sha256 != study.source.sha256 {
        return Err(AppError::Run(format!(
            "--resume: {} was written for a different version of {} (study SHA-256 {} there, {} now); \
             run without --resume to start again",
            path.display(),
            study.source.path.display(),
            &state.study_sha256[..12.min(state.study_sha256.len())],
            &study.source.sha256[..12]
        )));
    }
    Ok(state)
}

/// Save a pareto checkpoint atomically.
pub fn save_pareto_checkpoint(state: &crate::study::pareto::ParetoState, dir: &Path) -> Result<(), AppError> {
    let text = serde_json::to_string(state).map_err(|e| AppError::Run(format!("checkpoint: {e}")))?;
    output::parquet::write_text_atomic(&dir.join(CHECKPOINT), &text)?;
    Ok(())
}

fn run_pareto(study: &Study, dir: &Path, options: &RunOptions, started: Instant) -> Result<ExitCode, AppError> {
    use crate::study::pareto;
    let spec = study.pareto.as_ref().expect("a pareto study has its search");
    let mut state = if options.resume {
        let s = load_pareto_checkpoint(study, dir)?;
        if !options.quiet {
            eprintln!("resuming after generation {}", s.optimiser.generation());
        }
        s
    } else {
        pareto::start(study).map_err(AppError::Run)?
    };
    let bar = progress_bar(spec.generations as u64, options.quiet);
    bar.set_position(state.optimiser.generation().min(spec.generations) as u64);
    // A test hook: stop after this many generations as if interrupted (the checkpoint stays).
    let stop_after: Option<usize> = std::env::var("SEATOPT_STOP_AFTER_GENERATION")
        .ok()
        .and_then(|v| v.parse().ok());
    while state.optimiser.generation() < spec.generations {
        pareto::step(study, &mut state).map_err(AppError::Run)?;
        save_pareto_checkpoint(&state, dir)?;
        bar.set_position(state.optimiser.generation() as u64);
        if interrupted() {
            bar.abandon();
            eprintln!(
                "interrupted after generation {} (checkpointed in {}); continue with --resume",
                state.optimiser.generation(),
                dir.join(CHECKPOINT).display()
            );
            return Ok(ExitCode::from(EXIT_INTERRUPTED));
        }
        if stop_after == Some(state.optimiser.generation()) {
            bar.abandon();
            return Err(AppError::Run(format!(
                "stopped after generation {} (SEATOPT_STOP_AFTER_GENERATION); continue with --resume",
                state.optimiser.generation()
            )));
        }
    }
    bar.finish_and_clear();
    let (front, archive) = output::pareto::members(study, &state);
    let _ = std::fs::remove_file(dir.join(CHECKPOINT));
    let written = output::pareto::write(study, &state, &front, &archive, dir)?;
    print!("{}", output::pareto::summary_text(study, &state, &front));
    if !options.quiet {
        for p in &written {
            println!("wrote {}", p.display());
        }
        println!("done in {:.2} s", started.elapsed().as_secs_f64());
    }
    Ok(ExitCode::SUCCESS)
}

/// `seatopt fit-body DATA.csv [--branches N] [--out FILE.toml]`: the report (and the TOML block,
/// written to `out` or appended to the report).
pub fn fit_body_command(data: &Path, branches: usize, out: Option<&Path>) -> Result<String, AppError> {
    let d = crate::identify::BodyData::from_csv_file(data)?;
    let options = crate::identify::BodyFitOptions {
        branches,
        ..Default::default()
    };
    let fit = crate::identify::fit_body(&d, &options)?;
    let mut text = fit.report();
    match out {
        Some(p) => {
            output::parquet::write_text_atomic(p, &fit.to_toml())?;
            text.push_str(&format!("wrote {}\n", p.display()));
        }
        None => {
            text.push('\n');
            text.push_str(&fit.to_toml());
        }
    }
    Ok(text)
}

/// `seatopt fit-foam DATA.csv [--weighting W] [--c1-pa C1] [--out FILE.toml]`.
pub fn fit_foam_command(data: &Path, weighting: &str, c1_pa: f64, out: Option<&Path>) -> Result<String, AppError> {
    use crate::identify::{FoamFitOptions, FoamFix, FoamWeighting};
    let weighting = match weighting {
        "per-component" => FoamWeighting::PerComponent,
        "relative" => FoamWeighting::Relative,
        "absolute" => FoamWeighting::Absolute,
        other => {
            return Err(AppError::Run(format!(
                "--weighting: unknown weighting \"{other}\"; expected per-component, relative or absolute"
            )));
        }
    };
    if !(c1_pa.is_finite() && c1_pa >= 0.0) {
        return Err(AppError::Run(format!(
            "--c1-pa: must be a finite number >= 0, got {c1_pa}"
        )));
    }
    let d = crate::identify::FoamData::from_csv_file(data)?;
    let options = FoamFitOptions {
        weighting,
        fix: FoamFix::C1(c1_pa),
        ..Default::default()
    };
    let fit = crate::identify::fit_foam(&d, &options)?;
    let mut text = fit.report();
    match out {
        Some(p) => {
            output::parquet::write_text_atomic(p, &fit.to_toml())?;
            let dir = p
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            let curves = dir.join("foam_fit_curves.parquet");
            output::identify::write_foam_curves(&fit, &curves, &[])?;
            text.push_str(&format!("wrote {}\nwrote {}\n", p.display(), curves.display()));
        }
        None => {
            text.push('\n');
            text.push_str(&fit.to_toml());
        }
    }
    Ok(text)
}

/// Rows of a sensitivity run per chunk (the unit of parallel work and of checkpoints).
const SENSITIVITY_CHUNK: usize = 1024;

/// Checkpoint of a sensitivity run: the chunks done (their outputs are in part files).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct SensitivityProgress {
    study_sha256: String,
    shard: Option<(u64, u64)>,
    next_chunk: u64,
}

/// What a sensitivity shard writes beside its rows, so that `merge` can rebuild the study.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct SensitivityShard {
    study_sha256: String,
    study_path: String,
    study_toml: String,
    shard: (u64, u64),
    first_chunk: u64,
    end_chunk: u64,
}

fn encode_rows(rows: &[crate::study::sensitivity::RowOutputs]) -> Vec<u8> {
    let mut out = Vec::new();
    for (a, b) in rows {
        for v in a.iter().chain(b) {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

fn decode_rows(
    bytes: &[u8],
    width: (usize, usize),
    path: &Path,
) -> Result<Vec<crate::study::sensitivity::RowOutputs>, AppError> {
    let per_row = (width.0 + width.1) * 8;
    if per_row == 0 || !bytes.len().is_multiple_of(per_row) {
        return Err(AppError::Run(format!("{}: not a whole number of rows", path.display())));
    }
    Ok(bytes
        .chunks(per_row)
        .map(|row| {
            let v: Vec<f64> = row
                .chunks(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect();
            (v[..width.0].to_vec(), v[width.0..].to_vec())
        })
        .collect())
}

fn run_sensitivity(study: &Study, dir: &Path, options: &RunOptions, started: Instant) -> Result<ExitCode, AppError> {
    use crate::study::montecarlo::OBJECTIVES;
    use crate::study::sensitivity;
    install_interrupt_handler();
    let rows = sensitivity::row_count(study).map_err(AppError::Run)?;
    let chunks = rows.div_ceil(SENSITIVITY_CHUNK) as u64;
    let range = match options.shard {
        None => 0..chunks,
        Some((i, n)) => crate::study::montecarlo::shard_range(chunks, i, n),
    };
    let suffix = options.shard.map(|(i, n)| format!("-{i}-of-{n}")).unwrap_or_default();
    let checkpoint = dir.join(format!("checkpoint{suffix}.json"));
    let parts_dir = dir.join(format!(".sobol.parts{suffix}"));
    let width = (OBJECTIVES.len(), study.grid.len());
    let mut progress = if options.resume {
        let text = std::fs::read_to_string(&checkpoint)
            .map_err(|e| AppError::Run(format!("--resume: cannot read {}: {e}", checkpoint.display())))?;
        let p: SensitivityProgress = serde_json::from_str(&text).map_err(|e| {
            AppError::Run(format!(
                "--resume: {} is not a valid checkpoint: {e}",
                checkpoint.display()
            ))
        })?;
        if p.study_sha256 != study.source.sha256 || p.shard != options.shard {
            return Err(AppError::Run(format!(
                "--resume: {} was written for a different version of {} or another shard; run without --resume",
                checkpoint.display(),
                study.source.path.display()
            )));
        }
        p
    } else {
        let _ = std::fs::remove_dir_all(&parts_dir);
        SensitivityProgress {
            study_sha256: study.source.sha256.clone(),
            shard: options.shard,
            next_chunk: range.start,
        }
    };
    let chunk_rows = |c: u64| (c as usize * SENSITIVITY_CHUNK)..((c as usize + 1) * SENSITIVITY_CHUNK).min(rows);
    let total: usize = range.clone().map(|c| chunk_rows(c).len()).sum();
    let bar = progress_bar(total as u64, options.quiet);
    bar.set_position(
        (range.start..progress.next_chunk)
            .map(|c| chunk_rows(c).len() as u64)
            .sum(),
    );
    let part = |c: u64| parts_dir.join(format!("chunk-{c:06}.bin"));
    while progress.next_chunk < range.end {
        if interrupted() {
            bar.abandon();
            eprintln!(
                "interrupted after {} of {} chunks (checkpointed in {}); continue with --resume",
                progress.next_chunk - range.start,
                range.end - range.start,
                checkpoint.display()
            );
            return Ok(ExitCode::from(EXIT_INTERRUPTED));
        }
        let c = progress.next_chunk;
        let out = sensitivity::evaluate_rows(study, chunk_rows(c)).map_err(AppError::Run)?;
        output::parquet::write_bytes_atomic(&part(c), &encode_rows(&out), false)?;
        progress.next_chunk += 1;
        let text = serde_json::to_string(&progress).map_err(|e| AppError::Run(e.to_string()))?;
        output::parquet::write_text_atomic(&checkpoint, &text)?;
        bar.inc(chunk_rows(c).len() as u64);
    }
    bar.finish_and_clear();
    let mut all = Vec::new();
    for c in range.clone() {
        let bytes = std::fs::read(part(c)).map_err(|e| output::OutputError::io(&part(c), e))?;
        all.extend(decode_rows(&bytes, width, &part(c))?);
    }
    if let Some((i, n)) = options.shard {
        let rows_dir = dir.join("rows");
        output::parquet::write_bytes_atomic(
            &rows_dir.join(format!("part-{i}-of-{n}.bin")),
            &encode_rows(&all),
            false,
        )?;
        let meta = SensitivityShard {
            study_sha256: study.source.sha256.clone(),
            study_path: study.source.path.display().to_string(),
            study_toml: study.source.text.clone(),
            shard: (i, n),
            first_chunk: range.start,
            end_chunk: range.end,
        };
        let text = serde_json::to_string_pretty(&meta).map_err(|e| AppError::Run(e.to_string()))?;
        output::parquet::write_text_atomic(&rows_dir.join(format!("part-{i}-of-{n}.json")), &text)?;
        let _ = std::fs::remove_file(&checkpoint);
        let _ = std::fs::remove_dir_all(&parts_dir);
        if !options.quiet {
            println!(
                "shard done: {total} rows; combine the shards with `seatopt merge {}`",
                dir.display()
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let (scalar, spectrum): (Vec<_>, Vec<_>) = all.into_iter().unzip();
    let result = sensitivity::analyse(study, scalar, spectrum).map_err(AppError::Run)?;
    let written = output::sensitivity::write(study, &result, dir)?;
    let _ = std::fs::remove_file(&checkpoint);
    let _ = std::fs::remove_dir_all(&parts_dir);
    print!("{}", output::sensitivity::summary_text(study, &result));
    if !options.quiet {
        for p in written {
            println!("wrote {}", p.display());
        }
        println!("done in {:.2} s", started.elapsed().as_secs_f64());
    }
    Ok(ExitCode::SUCCESS)
}

/// `seatopt merge DIR` for a sharded sensitivity run: DIR/rows/part-I-of-N.{bin,json}.
fn merge_sensitivity(dir: &Path, quiet: bool) -> Result<ExitCode, AppError> {
    use crate::study::montecarlo::OBJECTIVES;
    let rows_dir = dir.join("rows");
    let mut metas: Vec<(SensitivityShard, PathBuf)> = Vec::new();
    for e in std::fs::read_dir(&rows_dir)
        .map_err(|e| output::OutputError::io(&rows_dir, e))?
        .flatten()
    {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "json") {
            let text = std::fs::read_to_string(&p).map_err(|e| output::OutputError::io(&p, e))?;
            let m: SensitivityShard =
                serde_json::from_str(&text).map_err(|e| AppError::Run(format!("{}: {e}", p.display())))?;
            metas.push((m, p.with_extension("bin")));
        }
    }
    metas.sort_by_key(|(m, _)| m.shard.0);
    let n = metas.first().map(|(m, _)| m.shard.1).unwrap_or(0);
    let complete = n > 0
        && metas.len() as u64 == n
        && metas.iter().enumerate().all(|(k, (m, _))| m.shard == (k as u64, n))
        && metas.iter().all(|(m, _)| m.study_sha256 == metas[0].0.study_sha256);
    if !complete {
        let have: Vec<String> = metas
            .iter()
            .map(|(m, _)| format!("{}-of-{}", m.shard.0, m.shard.1))
            .collect();
        return Err(AppError::Run(format!(
            "{}: incomplete or mixed shards (found {}); every part 0..N-1 of one N and one study is needed",
            rows_dir.display(),
            have.join(", ")
        )));
    }
    let study = Study::from_toml(Path::new(&metas[0].0.study_path), &metas[0].0.study_toml)?;
    let width = (OBJECTIVES.len(), study.grid.len());
    let mut all = Vec::new();
    for (_, bin) in &metas {
        let bytes = std::fs::read(bin).map_err(|e| output::OutputError::io(bin, e))?;
        all.extend(decode_rows(&bytes, width, bin)?);
    }
    let (scalar, spectrum): (Vec<_>, Vec<_>) = all.into_iter().unzip();
    let result = crate::study::sensitivity::analyse(&study, scalar, spectrum).map_err(AppError::Run)?;
    let written = output::sensitivity::write(&study, &result, dir)?;
    print!("{}", output::sensitivity::summary_text(&study, &result));
    if !quiet {
        println!(
            "merged {n} shards; wrote {}",
            written
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(ExitCode::SUCCESS)
}
