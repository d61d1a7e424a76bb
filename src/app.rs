//! The commands of the `seatopt` binary, as library functions: each parses nothing and decides
//! nothing beyond mapping a command to the library ([`crate::exec`] runs studies, [`crate::output`]
//! writes and prints) and the outcome to an exit status.

use crate::exec::{self, ExecError, Observer, Report, RunOptions};
use crate::output;
use crate::study::Study;
use std::path::Path;
use thiserror::Error;

/// Why a command failed.
#[derive(Debug, Error)]
pub enum AppError {
    #[error(transparent)]
    Exec(#[from] ExecError),
    #[error(transparent)]
    Study(#[from] crate::study::StudyError),
    #[error(transparent)]
    Output(#[from] output::OutputError),
    #[error(transparent)]
    Iso(#[from] crate::iso2631::IsoError),
    #[error(transparent)]
    Identify(#[from] crate::identify::IdentifyError),
    #[error(transparent)]
    Export(#[from] output::export::ExportError),
    #[error(transparent)]
    Compare(#[from] output::compare::CompareError),
    /// A command-line value the command cannot take.
    #[error("{option}: {reason}")]
    Usage { option: &'static str, reason: String },
}

impl AppError {
    /// The exit status: [`exec::EXIT_USAGE`] for usage errors, 1 for every other failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            AppError::Usage { .. } => exec::EXIT_USAGE,
            AppError::Exec(e) if e.is_usage() => exec::EXIT_USAGE,
            _ => 1,
        }
    }
}

/// `seatopt check STUDY`: validate and describe what the study will evaluate.
pub fn check_study(path: &Path) -> Result<String, AppError> {
    let study = Study::load(path)?;
    Ok(output::check::check_text(&study)?)
}

/// `seatopt run STUDY [--out DIR] [--quiet] [--resume] [--shard I/N] [--no-plots] [--force]`: run, print
/// the summary and (unless quiet) the files written; returns the exit status.
pub fn run_study(path: &Path, options: &RunOptions, observer: &mut dyn Observer) -> Result<u8, AppError> {
    let report = exec::run_study(path, options, observer)?;
    print_report(&report, options.quiet, observer);
    Ok(report.exit_code())
}

/// `seatopt merge DIR`: combine the shards of a sharded run; returns the exit status.
pub fn merge_shards(dir: &Path, quiet: bool, observer: &mut dyn Observer) -> Result<u8, AppError> {
    let report = exec::merge::merge_shards(dir)?;
    print_report(&report, quiet, observer);
    Ok(report.exit_code())
}

/// What every run and merge prints: the summary on stdout; unless quiet, the files and the time.
fn print_report(report: &Report, quiet: bool, observer: &mut dyn Observer) {
    let f = &report.finished;
    print!("{}", f.summary);
    if !quiet {
        if let Some(note) = &f.shard_note {
            println!("{note}");
        }
        for p in &f.written {
            println!("wrote {}", p.display());
        }
        if report.outcome == exec::Outcome::Finished && report.seconds > 0.0 {
            if report.units_done > 0 {
                println!(
                    "done in {:.2} s ({} {}/s on {} threads)",
                    report.seconds,
                    exec::progress::rounded_rate(report.units_done as f64 / report.seconds),
                    report.unit,
                    rayon::current_num_threads()
                );
            } else {
                println!("done in {:.2} s", report.seconds);
            }
        }
    }
    if f.failed > 0 {
        let note = f.failure_note.as_deref().unwrap_or("samples failed");
        observer.notice(&format!("warning: {} {note}", f.failed));
    }
}

/// `seatopt plot RESULTS_DIR`: the figures and report of a results folder, again.
pub fn plot_results(dir: &Path, quiet: bool) -> Result<u8, AppError> {
    let written = output::figures::write_all(dir)?;
    if !quiet {
        for p in written {
            println!("wrote {}", p.display());
        }
    }
    Ok(0)
}

/// `seatopt export DIR --format csv|xlsx [--out PATH]`: every table of a results folder as CSV
/// files or one workbook; prints the files written unless quiet.
pub fn export_results(
    dir: &Path,
    format: output::export::ExportFormat,
    out: Option<&Path>,
    quiet: bool,
) -> Result<u8, AppError> {
    let options = output::export::ExportOptions {
        out: out.map(Path::to_owned),
        ..output::export::ExportOptions::new(format)
    };
    let exported = output::export::export_results(dir, &options)?;
    if !quiet {
        for p in &exported.written {
            println!("wrote {}", p.display());
        }
    }
    Ok(0)
}

/// `seatopt compare DIR_A DIR_B [...] [--out DIR]`: the items of results folders of one kind side
/// by side; prints the files written unless quiet.
pub fn compare_results(
    dirs: &[std::path::PathBuf],
    out: Option<&Path>,
    aliases: &[output::compare::LabelAlias],
    quiet: bool,
) -> Result<u8, AppError> {
    let compared = output::compare::compare_results(dirs, out, aliases)?;
    if !quiet {
        for p in &compared.written {
            println!("wrote {}", p.display());
        }
    }
    Ok(0)
}

/// `seatopt weighting NAME [--freq F1,F2,..] [--csv]`.
pub fn weighting_table(name: &str, frequencies_hz: Option<&[f64]>, csv: bool) -> Result<String, AppError> {
    let w: crate::iso2631::Weighting = name.parse()?;
    if let Some(bad) = frequencies_hz
        .into_iter()
        .flatten()
        .find(|v| !(v.is_finite() && **v > 0.0))
    {
        return Err(AppError::Usage {
            option: "--freq",
            reason: format!("every frequency must be a finite number > 0 Hz, got {bad}"),
        });
    }
    Ok(output::tables::weighting_table(w, frequencies_hz, csv))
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

/// The `[foam] static_curve` of a foam library or study file, for `fit-foam --static-curve`.
fn static_curve_of(path: &Path) -> Result<crate::foam::StaticCurve, AppError> {
    let bad = |reason: String| AppError::Usage {
        option: "--static-curve",
        reason: format!("{}: {reason}", path.display()),
    };
    let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
    let value: toml::Value = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let curve = value
        .get("foam")
        .and_then(|f| f.get("static_curve"))
        .ok_or_else(|| bad("has no [foam] static_curve".to_owned()))?;
    let numbers = |key: &str| -> Result<Vec<f64>, AppError> {
        curve
            .get(key)
            .and_then(|v| v.as_array())
            .ok_or_else(|| bad(format!("key `foam.static_curve.{key}`: needs an array of numbers")))?
            .iter()
            .map(|v| {
                v.as_float()
                    .or_else(|| v.as_integer().map(|i| i as f64))
                    .ok_or_else(|| bad(format!("key `foam.static_curve.{key}`: {v} is not a number")))
            })
            .collect()
    };
    crate::foam::StaticCurve::new(numbers("strain")?, numbers("stress_pa")?)
        .map_err(|e| bad(format!("key `foam.static_curve`: {e}")))
}

/// `seatopt fit-foam DATA.csv [--weighting W] [--c1-pa C1 | --static-curve FOAM.toml] [--out FILE.toml]`.
pub fn fit_foam_command(
    data: &Path,
    weighting: &str,
    c1_pa: Option<f64>,
    static_curve: Option<&Path>,
    out: Option<&Path>,
) -> Result<String, AppError> {
    use crate::identify::{FoamFitOptions, FoamFix, FoamWeighting};
    let weighting = match weighting {
        "per-component" => FoamWeighting::PerComponent,
        "relative" => FoamWeighting::Relative,
        "absolute" => FoamWeighting::Absolute,
        other => {
            return Err(AppError::Usage {
                option: "--weighting",
                reason: format!("unknown weighting \"{other}\"; expected per-component, relative or absolute"),
            });
        }
    };
    let fix = match (c1_pa, static_curve) {
        (Some(_), Some(_)) => {
            return Err(AppError::Usage {
                option: "--static-curve",
                reason: "takes k from the curve's tangent; --c1-pa fixes C1 instead: give one of them".to_owned(),
            });
        }
        (_, Some(path)) => FoamFix::KFromStaticCurve(static_curve_of(path)?),
        (c1, None) => {
            let c1_pa = c1.unwrap_or(0.0);
            if !(c1_pa.is_finite() && c1_pa >= 0.0) {
                return Err(AppError::Usage {
                    option: "--c1-pa",
                    reason: format!("must be a finite number >= 0, got {c1_pa}"),
                });
            }
            FoamFix::C1(c1_pa)
        }
    };
    let d = crate::identify::FoamData::from_csv_file(data)?;
    let options = FoamFitOptions {
        weighting,
        fix,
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
