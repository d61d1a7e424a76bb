//! The `seatopt` command line: parses arguments, calls [`seatopt::app`], and exits with its status.

use anyhow::{Context, Result};
use clap::builder::TypedValueParser as _;
use clap::{Parser, Subcommand};
use seatopt::app::{self, AppError};
use seatopt::exec::{RunOptions, TerminalProgress};
use seatopt::output::export::ExportFormat;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "seatopt",
    version,
    about = "Seat-cushion design against whole-body vibration"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a study and write its results (Parquet) under results/<study name>/ or --out.
    Run {
        /// The study file (TOML).
        study: PathBuf,
        /// Output folder (default: results/<study name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Continue an interrupted run from the checkpoint in the output folder; with nothing to
        /// continue, start fresh; on a finished run, do nothing (safe in a requeued batch job).
        #[arg(long)]
        resume: bool,
        /// Evaluate only shard I of N (monte-carlo and sensitivity studies), e.g. --shard 2/8;
        /// combine with `merge`.
        #[arg(long, value_parser = seatopt::exec::Shard::parse)]
        shard: Option<seatopt::exec::Shard>,
        /// Do not write figures and report.html / report.md.
        #[arg(long)]
        no_plots: bool,
        /// Run even when the output folder holds another study's results: every file an earlier
        /// seatopt run wrote there is removed first.
        #[arg(long)]
        force: bool,
    },
    /// Write the figures (SVG + PNG) and report.html / report.md of a results folder.
    Plot {
        /// A folder written by `seatopt run`.
        dir: PathBuf,
        /// No file list.
        #[arg(long)]
        quiet: bool,
    },
    /// Combine the shards of a sharded monte-carlo run (DIR/samples/part-I-of-N.parquet) into
    /// DIR/designs.parquet.
    Merge {
        /// The output folder the shards wrote into.
        dir: PathBuf,
        /// No file list.
        #[arg(long)]
        quiet: bool,
    },
    /// Export every table of a results folder for spreadsheets: one Excel workbook (a sheet per
    /// table and a `study` sheet with the provenance) or a folder of CSV files.
    Export {
        /// A folder written by `seatopt run`.
        dir: PathBuf,
        /// csv (a folder of <table>.csv, study.toml, provenance.txt) or xlsx (one workbook).
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(["csv", "xlsx"])
            .map(|s| s.parse::<ExportFormat>().expect("one of the possible values")))]
        format: ExportFormat,
        /// The workbook or CSV folder (default: DIR/export.xlsx or DIR/export-csv/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No file list.
        #[arg(long)]
        quiet: bool,
    },
    /// Compare results folders of one kind: their cases or designs side by side, with deltas
    /// against the first folder, in compare.parquet, report.html and report.md.
    Compare {
        /// Two or more folders written by `seatopt run`, all of one study kind.
        #[arg(required = true, num_args = 2..)]
        dirs: Vec<PathBuf>,
        /// Output folder (default: compare/ beside the first folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Pair an item of a later folder with one of the first folder by label: LATER=FIRST
        /// (a renamed case); repeatable.
        #[arg(long = "match", value_name = "LATER=FIRST")]
        aliases: Vec<seatopt::output::compare::LabelAlias>,
        /// No file list.
        #[arg(long)]
        quiet: bool,
    },
    /// Validate a study and print the resolved operating point of every case, without running it.
    Check {
        /// The study file (TOML).
        study: PathBuf,
    },
    /// Fit a body model (frame mass + N branches, paper Eq. 1) to measured apparent mass.
    FitBody {
        /// CSV with columns frequency_hz, magnitude_kg, phase_deg.
        data: PathBuf,
        /// Number of spring-damper-mass branches.
        #[arg(long, default_value_t = 2)]
        branches: usize,
        /// Write the [occupant] TOML block here (default: print it).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Fit fractional Zener constants (paper Eqs. 4-6) per operating point to measured moduli.
    FitFoam {
        /// CSV with columns pre_strain, strain_amplitude, frequency_hz, storage_pa, loss_pa.
        data: PathBuf,
        /// Objective weighting: per-component, relative or absolute (the paper's Eq. 6).
        #[arg(long, default_value = "per-component")]
        weighting: String,
        /// The fixed C1 (Pa) that splits G(0) = k + C1 (not identifiable at one operating point;
        /// default 0).
        #[arg(long)]
        c1_pa: Option<f64>,
        /// A foam library or study file whose `[foam] static_curve` gives k (its tangent at each
        /// pre-strain) and the continuation law outside the fitted rows; instead of --c1-pa.
        #[arg(long)]
        static_curve: Option<PathBuf>,
        /// Write the [[foam.dynamic]] rows here, and foam_fit_curves.parquet beside them.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print an ISO 2631 / ISO 8041 frequency weighting (Wk, Wb, Wd, Wc, We, Wj, Wf, Wm): factor
    /// and phase, by default at the one-third-octave centres 0.1-400 Hz.
    Weighting {
        /// The weighting's name, e.g. Wk.
        name: String,
        /// Comma-separated frequencies in Hz instead of the band centres.
        #[arg(long, value_delimiter = ',')]
        freq: Option<Vec<f64>>,
        /// Print CSV (frequency_hz,factor,phase_deg).
        #[arg(long)]
        csv: bool,
    },
}

/// Exit statuses: 0 ok, 1 error, 2 samples failed, 130 interrupted (Ctrl-C), 64 usage error.
fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let usage = e.use_stderr();
            let _ = e.print();
            return ExitCode::from(if usage { seatopt::exec::EXIT_USAGE } else { 0 });
        }
    };
    // Under mpirun or srun (feature `mpi`): rank 0 runs the command, the other ranks evaluate
    // the units it hands out (seatopt::exec::cluster).
    #[cfg(feature = "mpi")]
    let cluster = seatopt::exec::cluster::launched_by_mpi()
        .then(seatopt::exec::cluster::Cluster::init)
        .flatten();
    #[cfg(feature = "mpi")]
    if let Some(c) = cluster.as_ref().filter(|c| c.size() > 1) {
        if let Some(threads) = seatopt::exec::cluster::threads_per_rank() {
            let _ = rayon::ThreadPoolBuilder::new().num_threads(threads).build_global();
        }
        if c.rank() > 0 {
            let Command::Run { study, .. } = &cli.command else {
                return ExitCode::SUCCESS; // only `run` has units to hand out
            };
            return match seatopt::exec::cluster::serve_study(c, study) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error (MPI rank {}): {e}", c.rank());
                    ExitCode::from(1)
                }
            };
        }
        seatopt::exec::engine::set_remote(Box::new(c.coordinator()));
    }
    let outcome = run(cli);
    // However the command ended, the workers are let go (once).
    #[cfg(feature = "mpi")]
    seatopt::exec::engine::stop_remote();
    match outcome {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("error: {e:#}");
            let code = e
                .chain()
                .find_map(|c| c.downcast_ref::<AppError>())
                .map_or(1, AppError::exit_code);
            ExitCode::from(code)
        }
    }
}

fn run(cli: Cli) -> Result<u8> {
    match cli.command {
        Command::Run {
            study,
            out,
            quiet,
            resume,
            shard,
            no_plots,
            force,
        } => {
            // Ctrl-C from the first moment: one pressed while the study and its checkpoint load
            // stops the run before its first unit (exit 130, the checkpoint as it was), instead
            // of killing the process.
            seatopt::exec::interrupt::install();
            let options = RunOptions {
                out,
                quiet,
                resume,
                shard,
                no_plots,
                force,
                keep_signal_handlers: false,
                resume_hint: None,
            };
            let mut progress = TerminalProgress::new(quiet);
            app::run_study(&study, &options, &mut progress).with_context(|| format!("study {} failed", study.display()))
        }
        Command::Plot { dir, quiet } => {
            app::plot_results(&dir, quiet).with_context(|| format!("plot {} failed", dir.display()))
        }
        Command::Merge { dir, quiet } => {
            let mut progress = TerminalProgress::new(quiet);
            app::merge_shards(&dir, quiet, &mut progress).with_context(|| format!("merge {} failed", dir.display()))
        }
        Command::Export {
            dir,
            format,
            out,
            quiet,
        } => app::export_results(&dir, format, out.as_deref(), quiet)
            .with_context(|| format!("export {} failed", dir.display())),
        Command::Compare {
            dirs,
            out,
            aliases,
            quiet,
        } => app::compare_results(&dirs, out.as_deref(), &aliases, quiet)
            .with_context(|| format!("compare {} failed", dirs[0].display())),
        Command::Check { study } => {
            print!("{}", app::check_study(&study)?);
            Ok(0)
        }
        Command::FitBody { data, branches, out } => {
            print!("{}", app::fit_body_command(&data, branches, out.as_deref())?);
            Ok(0)
        }
        Command::FitFoam {
            data,
            weighting,
            c1_pa,
            static_curve,
            out,
        } => {
            print!(
                "{}",
                app::fit_foam_command(&data, &weighting, c1_pa, static_curve.as_deref(), out.as_deref())?
            );
            Ok(0)
        }
        Command::Weighting { name, freq, csv } => {
            print!("{}", app::weighting_table(&name, freq.as_deref(), csv)?);
            Ok(0)
        }
    }
}

/// mimalloc instead of the system allocator: population studies allocate and free small strings
/// and vectors on every thread, and glibc's allocator made the threads wait on each other (two
/// threads ran the Monte Carlo path 1.6× faster than one with it, 1.9× with mimalloc).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
