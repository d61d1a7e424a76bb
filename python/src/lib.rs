//! `seatopt._seatopt`: the seatopt library seen from Python (PyO3). The Python package
//! (`python/seatopt/__init__.py`) wraps these functions with their documented signatures.
//!
//! Occupant, foam, seat and excitation are dicts with exactly the keys of the study file's
//! `[occupant]`, `[foam]`, `[seat]` and `[excitation]` tables. They are written into an evaluate
//! study and checked by the same code as `seatopt check`, so the rules are the CLI's; its errors
//! are raised as `seatopt.StudyError` and its unit-slip warnings as `UserWarning`s (through
//! `seatopt._warn`), both naming the argument and key the caller passed, not a line of the
//! generated study ([`arguments`]). Curves come from the same kernel as `seatopt run` (bit for bit
//! on the same frequencies). Every computation runs with the GIL released.

mod arguments;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use num_complex::Complex64;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rayon::prelude::*;

use seatopt::exec::progress::{Observer, TerminalProgress, Tick};
use seatopt::exec::{self, Outcome, RunOptions, interrupt};
use seatopt::seat::{Curve, CurveKernel, FrequencyGrid, Response};
use seatopt::study::evaluate::{self, ResolvedCase};
use seatopt::study::{Study, StudyKind, StudyWarning};

use arguments::Generated;

create_exception!(
    seatopt,
    StudyError,
    PyValueError,
    "A study, or a dict standing for one of its tables, broke a rule: the message names the key."
);

/// Points per parallel chunk of a frequency array (one kernel each).
const CHUNK_POINTS: usize = 16_384;

fn study_error(e: impl std::fmt::Display) -> PyErr {
    StudyError::new_err(e.to_string())
}

/// A Python value as a TOML value (the types a study file has); `key` is the value as the
/// caller wrote it (`seat["thickness_m"]`), for messages.
fn to_toml(key: &str, value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(value.extract()?));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        return Ok(toml::Value::Table(to_table(key, d)?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = value.try_iter()?.collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(
            items
                .iter()
                .enumerate()
                .map(|(i, v)| to_toml(&format!("{key}[{i}]"), v))
                .collect::<PyResult<_>>()?,
        ));
    }
    // numpy scalars and anything else that converts to a float.
    if let Ok(v) = value.extract::<f64>() {
        return Ok(toml::Value::Float(v));
    }
    Err(StudyError::new_err(format!(
        "{key}: a {} cannot stand in a study file (use numbers, strings, booleans, lists and dicts)",
        value.get_type().name()?
    )))
}

/// A dict as a TOML table; `name` is the dict as the caller wrote it (`seat`), empty for the
/// dict of a whole study (its keys are the tables).
fn to_table(name: &str, d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            let what = if name.is_empty() { "the study" } else { name };
            StudyError::new_err(format!("{what}: every key must be a string"))
        })?;
        if v.is_none() {
            continue;
        }
        let label = if name.is_empty() {
            key.clone()
        } else {
            format!("{name}[{key:?}]")
        };
        let value = to_toml(&label, &v)?;
        t.insert(key, value);
    }
    Ok(t)
}

/// Names the generated study in the library's messages (they are told in the caller's terms
/// before they reach Python, [`arguments`]); `from = "…"` resolves against the working folder.
const ARGUMENTS_PATH: &str = "<python arguments>";

/// The tables of one evaluate study built from dicts.
struct Tables {
    occupant: toml::Table,
    foam: Option<toml::Table>,
    seat: toml::Table,
    excitation: Option<toml::Table>,
}

/// Why a call on dicts failed: the library refused the study (told in the caller's terms), or
/// something else went wrong (its message as it is).
enum Failure {
    Study(seatopt::study::StudyError),
    Other(String),
}

impl Tables {
    fn new(
        occupant: &Bound<'_, PyDict>,
        foam: Option<&Bound<'_, PyDict>>,
        seat: Option<&Bound<'_, PyDict>>,
        excitation: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Tables> {
        Ok(Tables {
            occupant: to_table("occupant", occupant)?,
            foam: foam.map(|f| to_table("foam", f)).transpose()?,
            seat: seat.map(|s| to_table("seat", s)).transpose()?.unwrap_or_default(),
            excitation: excitation.map(|e| to_table("excitation", e)).transpose()?,
        })
    }

    /// The evaluate study of the tables, as a TOML document. Without a foam the seat is rigid.
    fn document(&self) -> toml::Table {
        let mut doc = toml::Table::new();
        let mut head = toml::Table::new();
        head.insert("name".into(), "python".into());
        head.insert("kind".into(), "evaluate".into());
        doc.insert("study".into(), toml::Value::Table(head));
        doc.insert("occupant".into(), toml::Value::Table(self.occupant.clone()));
        if let Some(f) = &self.foam {
            doc.insert("foam".into(), toml::Value::Table(f.clone()));
        }
        doc.insert("seat".into(), toml::Value::Table(self.seat.clone()));
        if let Some(e) = &self.excitation {
            doc.insert("excitation".into(), toml::Value::Table(e.clone()));
        }
        if self.foam.is_none() {
            let mut case = toml::Table::new();
            case.insert("name".into(), "rigid seat".into());
            case.insert("cushion".into(), false.into());
            doc.insert("case".into(), toml::Value::Array(vec![toml::Value::Table(case)]));
        }
        doc
    }

    /// The generated study, for telling its messages in the caller's terms.
    fn generated(&self) -> Generated {
        Generated {
            path: PathBuf::from(ARGUMENTS_PATH),
            doc: self.document(),
        }
    }

    /// The study, checked as `seatopt check` checks a file (`from = "…"` relative to the
    /// working folder).
    fn study(&self) -> Result<Study, Failure> {
        let text = toml::to_string(&self.document()).map_err(|e| Failure::Other(e.to_string()))?;
        Study::from_toml(Path::new(ARGUMENTS_PATH), &text).map_err(Failure::Study)
    }

    /// The Python error of a failure: the library's message in the caller's terms.
    fn error(&self, failure: Failure) -> PyErr {
        match failure {
            Failure::Study(e) => StudyError::new_err(self.generated().error_message(&e)),
            Failure::Other(why) => StudyError::new_err(why),
        }
    }

    /// Raise the study's warnings (unit slips) as Python `UserWarning`s naming the dict keys.
    fn warn(&self, py: Python<'_>, warnings: &[StudyWarning]) -> PyResult<()> {
        if warnings.is_empty() {
            return Ok(());
        }
        let generated = self.generated();
        let messages: Vec<String> = warnings.iter().map(|w| generated.warning_message(w)).collect();
        emit_warnings(py, &messages)
    }
}

/// `seatopt._warn(message)` for each message: a `UserWarning` attributed to the caller's line
/// (the first frame outside the package).
fn emit_warnings(py: Python<'_>, messages: &[String]) -> PyResult<()> {
    let warn = py.import("seatopt")?.getattr("_warn")?;
    for m in messages {
        warn.call1((m,))?;
    }
    Ok(())
}

/// The study and its one resolved case.
fn resolved(tables: &Tables) -> Result<(Study, ResolvedCase), Failure> {
    let study = tables.study()?;
    let StudyKind::Evaluate(spec) = &study.kind else {
        unreachable!("built as an evaluate study")
    };
    // A unit slip often causes the error (a density in the wrong unit puts the pre-strain outside
    // the foam's table): the warnings go with it, as `seatopt check` gives them.
    let mut cases = evaluate::resolve(&study, spec).map_err(|e| Failure::Study(e.with_notes(&study.warnings)))?;
    let case = cases.remove(0);
    Ok((study, case))
}

fn checked_frequencies(frequency_hz: &[f64]) -> PyResult<()> {
    if frequency_hz.is_empty() {
        return Err(StudyError::new_err("frequency_hz: at least one frequency"));
    }
    if let Some(bad) = frequency_hz.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(StudyError::new_err(format!(
            "frequency_hz: every frequency must be a finite number > 0 Hz, got {bad}"
        )));
    }
    Ok(())
}

/// Two arrays handed to Python: (M, T) or (factor, phase).
type ArrayPair<'py, T> = (Bound<'py, PyArray1<T>>, Bound<'py, PyArray1<T>>);

/// The case's curve on `grid`, by the kernel `seatopt run` uses.
fn curve_on(case: &ResolvedCase, grid: FrequencyGrid) -> Curve {
    let mut kernel = CurveKernel::new(grid);
    let mut curve = Curve::default();
    kernel.evaluate(
        case.system.body(),
        case.system.plate_mass_kg(),
        case.system.cushion(),
        &mut curve,
    );
    curve
}

/// M(f) and T(f) of the case on `frequency_hz`, in parallel chunks (each point is computed the
/// same way in any chunk: the kernel has no state across points).
fn curves(case: &ResolvedCase, frequency_hz: &[f64]) -> (Vec<Complex64>, Vec<Complex64>) {
    let parts: Vec<(Vec<Complex64>, Vec<Complex64>)> = frequency_hz
        .par_chunks(CHUNK_POINTS)
        .map(|chunk| {
            let curve = curve_on(case, FrequencyGrid::from_frequencies(chunk.to_vec()));
            let m = (0..chunk.len())
                .map(|i| Complex64::new(curve.apparent_mass_re_kg[i], curve.apparent_mass_im_kg[i]))
                .collect();
            let t = (0..chunk.len())
                .map(|i| Complex64::new(curve.transmissibility_re[i], curve.transmissibility_im[i]))
                .collect();
            (m, t)
        })
        .collect();
    let mut m = Vec::with_capacity(frequency_hz.len());
    let mut t = Vec::with_capacity(frequency_hz.len());
    for (pm, pt) in parts {
        m.extend(pm);
        t.extend(pt);
    }
    (m, t)
}

/// (M, T) as complex arrays on `frequency_hz`. `excitation` (the keys of `[excitation]`) is
/// what `strain_amplitude = "auto"` solves the amplitude under.
#[pyfunction]
#[pyo3(signature = (frequency_hz, occupant, foam=None, seat=None, excitation=None))]
fn curves_py<'py>(
    py: Python<'py>,
    frequency_hz: PyReadonlyArray1<'py, f64>,
    occupant: &Bound<'py, PyDict>,
    foam: Option<&Bound<'py, PyDict>>,
    seat: Option<&Bound<'py, PyDict>>,
    excitation: Option<&Bound<'py, PyDict>>,
) -> PyResult<ArrayPair<'py, Complex64>> {
    let tables = Tables::new(occupant, foam, seat, excitation)?;
    // Read in place (no copy): the array is borrowed read-only for the call.
    let f = frequency_hz.as_slice()?;
    checked_frequencies(f)?;
    let (warnings, (m, t)) = py
        .detach(|| resolved(&tables).map(|(study, case)| (study.warnings, curves(&case, f))))
        .map_err(|e| tables.error(e))?;
    tables.warn(py, &warnings)?;
    Ok((m.into_pyarray(py), t.into_pyarray(py)))
}

/// The peaks of |M| and |T| on `frequency_hz`, refined between grid points as `seatopt run` does;
/// `excitation` as for [`curves_py`].
#[pyfunction]
#[pyo3(signature = (frequency_hz, occupant, foam=None, seat=None, excitation=None))]
fn peaks<'py>(
    py: Python<'py>,
    frequency_hz: PyReadonlyArray1<'py, f64>,
    occupant: &Bound<'py, PyDict>,
    foam: Option<&Bound<'py, PyDict>>,
    seat: Option<&Bound<'py, PyDict>>,
    excitation: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let tables = Tables::new(occupant, foam, seat, excitation)?;
    let f = frequency_hz.as_slice()?.to_vec();
    checked_frequencies(&f)?;
    let (warnings, response, rigid) = py
        .detach(|| {
            resolved(&tables).map(|(study, case)| {
                let grid = FrequencyGrid::from_frequencies(f);
                let curve = curve_on(&case, grid.clone());
                (
                    study.warnings,
                    Response::locate(&case.system, &grid, &curve),
                    case.system.cushion().is_none(),
                )
            })
        })
        .map_err(|e| tables.error(e))?;
    tables.warn(py, &warnings)?;
    let d = PyDict::new(py);
    d.set_item("peak_apparent_mass_kg", response.apparent_mass.value)?;
    d.set_item("peak_frequency_hz", response.apparent_mass.frequency_hz)?;
    d.set_item("peak_at_grid_edge", response.apparent_mass.at_grid_edge)?;
    d.set_item("peak_transmissibility", response.transmissibility.value)?;
    // A rigid seat has |T| = 1 everywhere: no frequency of its peak (null in summary.parquet).
    d.set_item(
        "peak_transmissibility_frequency_hz",
        (!rigid).then_some(response.transmissibility.frequency_hz),
    )?;
    Ok(d)
}

/// (factor, phase_deg) of an ISO 2631-1 / ISO 8041-1 weighting at `frequency_hz`.
#[pyfunction]
fn weighting<'py>(
    py: Python<'py>,
    name: &str,
    frequency_hz: PyReadonlyArray1<'py, f64>,
) -> PyResult<ArrayPair<'py, f64>> {
    let w: seatopt::iso2631::Weighting = name.parse().map_err(study_error)?;
    let f = frequency_hz.as_slice()?.to_vec();
    checked_frequencies(&f)?;
    let (factor, phase): (Vec<f64>, Vec<f64>) =
        py.detach(|| f.par_iter().map(|&x| (w.factor(x), w.phase_deg(x))).unzip());
    Ok((factor.into_pyarray(py), phase.into_pyarray(py)))
}

/// SEAT and the weighted r.m.s. values of the seat under an `[excitation]` spectrum.
#[pyfunction]
#[pyo3(signature = (occupant, foam, seat, excitation))]
fn seat_value<'py>(
    py: Python<'py>,
    occupant: &Bound<'py, PyDict>,
    foam: Option<&Bound<'py, PyDict>>,
    seat: Option<&Bound<'py, PyDict>>,
    excitation: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let tables = Tables::new(occupant, foam, seat, Some(excitation))?;
    let (warnings, iso) = py
        .detach(|| -> Result<_, Failure> {
            let study = tables.study()?;
            let StudyKind::Evaluate(spec) = &study.kind else {
                unreachable!("built as an evaluate study")
            };
            let result = evaluate::run(&study, spec).map_err(|e| Failure::Study(e.with_notes(&study.warnings)))?;
            Ok((study.warnings.clone(), result.cases[0].iso.clone()))
        })
        .map_err(|e| tables.error(e))?;
    tables.warn(py, &warnings)?;
    let iso = iso.ok_or_else(|| StudyError::new_err("excitation: no spectrum to weigh"))?;
    let d = PyDict::new(py);
    d.set_item("seat_value", iso.value.seat)?;
    d.set_item("floor_weighted_rms_ms2", iso.value.floor_weighted_rms_m_per_s2)?;
    d.set_item("seat_weighted_rms_ms2", iso.value.seat_weighted_rms_m_per_s2)?;
    d.set_item("comfort", iso.comfort)?;
    d.set_item("evdv_m_s1_75", iso.vdv_m_per_s1_75)?;
    Ok(d)
}

/// The body fit of `seatopt fit-body` on arrays.
#[pyfunction]
#[pyo3(signature = (frequency_hz, magnitude_kg, phase_deg, branches=2))]
fn fit_body<'py>(
    py: Python<'py>,
    frequency_hz: PyReadonlyArray1<'py, f64>,
    magnitude_kg: PyReadonlyArray1<'py, f64>,
    phase_deg: PyReadonlyArray1<'py, f64>,
    branches: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let (f, m, p) = (
        frequency_hz.as_slice()?.to_vec(),
        magnitude_kg.as_slice()?.to_vec(),
        phase_deg.as_slice()?.to_vec(),
    );
    let fit = py
        .detach(|| -> Result<_, String> {
            let data = seatopt::identify::BodyData::new(f, m, p).map_err(|e| e.to_string())?;
            let options = seatopt::identify::BodyFitOptions {
                branches,
                ..Default::default()
            };
            seatopt::identify::fit_body(&data, &options).map_err(|e| e.to_string())
        })
        .map_err(study_error)?;
    let estimate = |e: &seatopt::identify::ParameterEstimate| -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("value", e.value)?;
        d.set_item("standard_error", e.standard_error)?;
        Ok(d)
    };
    let d = PyDict::new(py);
    d.set_item("static_mass_kg", estimate(&fit.static_mass_kg)?)?;
    d.set_item("frame_mass_kg", estimate(&fit.frame_mass_kg)?)?;
    let list = PyList::empty(py);
    for b in &fit.branches {
        let bd = PyDict::new(py);
        bd.set_item("mass_kg", estimate(&b.mass_kg)?)?;
        bd.set_item("stiffness_n_per_m", estimate(&b.stiffness_n_per_m)?)?;
        bd.set_item("damping_n_s_per_m", estimate(&b.damping_n_s_per_m)?)?;
        bd.set_item("frequency_hz", estimate(&b.frequency_hz)?)?;
        bd.set_item("damping_ratio", estimate(&b.damping_ratio)?)?;
        list.append(bd)?;
    }
    d.set_item("branches", list)?;
    d.set_item("points", fit.points)?;
    d.set_item("toml", fit.to_toml())?;
    d.set_item("report", fit.report())?;
    Ok(d)
}

/// `seatopt run` from Python: the run goes on in a thread of its own while this one waits with
/// the GIL released, looking for Python's signals every 50 ms. A KeyboardInterrupt asks the run
/// to stop at its next unit (it checkpoints, as Ctrl-C does in a terminal), then is raised again.
/// Returns (outcome, results folder, exit status, summary text).
///
/// `generated`: the study file is one the module wrote from the caller's dicts (`simulate`), already
/// checked by [`check_study`] (which raised its warnings): the run's warning notices are not
/// printed again, and an error names the caller's keys, not the file's lines.
#[pyfunction]
#[pyo3(signature = (study_path, out=None, threads=None, progress=true, resume=false, no_plots=false, force=false, generated=false))]
#[allow(clippy::too_many_arguments)] // one per keyword of `seatopt.run`, as Python passes them
fn run(
    py: Python<'_>,
    study_path: PathBuf,
    out: Option<PathBuf>,
    threads: Option<usize>,
    progress: bool,
    resume: bool,
    no_plots: bool,
    force: bool,
    generated: bool,
) -> PyResult<(String, PathBuf, u8, String)> {
    let caller = generated.then(|| generated_file(&study_path)).transpose()?;
    let load_error = |e: seatopt::study::StudyError| match &caller {
        Some(g) => StudyError::new_err(g.error_message(&e)),
        None => study_error(e),
    };
    let study = py.detach(|| Study::load(&study_path)).map_err(load_error)?;
    let dir = out.clone().unwrap_or_else(|| exec::default_output_dir(&study));
    let options = RunOptions {
        out: Some(dir.clone()),
        quiet: !progress,
        resume,
        no_plots,
        force,
        keep_signal_handlers: true,
        resume_hint: Some("resume=True"),
        ..RunOptions::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    interrupt::clear();
    let path = study_path.clone();
    let worker = std::thread::spawn(move || {
        let mut observer = CallerProgress {
            terminal: TerminalProgress::new(!progress),
            warnings_raised: generated,
        };
        pool.install(|| exec::run_study(&path, &options, &mut observer))
    });
    let mut pending: Option<PyErr> = None;
    while !worker.is_finished() {
        py.detach(|| std::thread::sleep(Duration::from_millis(50)));
        if pending.is_none()
            && let Err(e) = py.check_signals()
        {
            interrupt::request();
            pending = Some(e);
        }
    }
    let report = py
        .detach(|| worker.join())
        .map_err(|_| PyValueError::new_err("the run panicked"))?;
    interrupt::clear();
    if let Some(e) = pending {
        return Err(e);
    }
    let report = report.map_err(|e| match (e, &caller) {
        (exec::ExecError::Study(e), Some(_)) => load_error(e),
        (e, _) => study_error(e),
    })?;
    let outcome = match report.outcome {
        Outcome::Finished => "finished",
        Outcome::Interrupted => "interrupted",
        Outcome::AlreadyComplete => "already complete",
    };
    Ok((outcome.to_owned(), dir, report.exit_code(), report.finished.summary))
}

/// The study file the module wrote at `path` from the caller's dicts, for telling its messages in
/// the caller's terms.
fn generated_file(path: &Path) -> PyResult<Generated> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| StudyError::new_err(format!("the generated study cannot be read: {e}")))?;
    let doc = toml::from_str(&text).map_err(study_error)?;
    Ok(Generated {
        path: path.to_owned(),
        doc,
    })
}

/// The terminal's progress, without the warning notices of a generated study (they were raised
/// as Python warnings by [`check_study`]).
struct CallerProgress {
    terminal: TerminalProgress,
    warnings_raised: bool,
}

impl Observer for CallerProgress {
    fn start(&mut self, total: u64, done: u64, unit: &'static str) {
        self.terminal.start(total, done, unit);
    }
    fn advance(&mut self, n: u64) {
        self.terminal.advance(n);
    }
    fn finish(&mut self, completed: bool) {
        self.terminal.finish(completed);
    }
    fn notice(&mut self, text: &str) {
        if !(self.warnings_raised && text.starts_with("warning: ")) {
            self.terminal.notice(text);
        }
    }
    fn status(&mut self, text: &str) {
        self.terminal.status(text);
    }
    fn phase(&mut self, total: u64, what: &'static str) -> Tick {
        self.terminal.phase(total, what)
    }
    fn end_phase(&mut self) {
        self.terminal.end_phase();
    }
}

/// Check the study file the module wrote at `study_path` (text `text`) as `seatopt check` does:
/// its warnings raised as `UserWarning`s and its error as a `StudyError`, both naming the
/// caller's keys (`simulate`'s dicts) rather than the file's lines.
#[pyfunction]
fn check_study(py: Python<'_>, text: &str, study_path: PathBuf) -> PyResult<()> {
    let doc = toml::from_str(text).map_err(study_error)?;
    let generated = Generated {
        path: study_path.clone(),
        doc,
    };
    let warnings = py
        .detach(|| Study::from_toml(&study_path, text).map(|s| s.warnings))
        .map_err(|e| StudyError::new_err(generated.error_message(&e)))?;
    let messages: Vec<String> = warnings.iter().map(|w| generated.warning_message(w)).collect();
    emit_warnings(py, &messages)
}

/// Seconds the library takes for the same work as `apparent_mass(frequency_hz, …)` (the kernel
/// over the frequencies, in the same parallel chunks, into Rust vectors), best of `repeats`:
/// the reference the Python call is measured against in `python/bench.py`.
#[pyfunction]
#[pyo3(signature = (frequency_hz, occupant, foam=None, seat=None, repeats=5))]
fn kernel_seconds<'py>(
    py: Python<'py>,
    frequency_hz: PyReadonlyArray1<'py, f64>,
    occupant: &Bound<'py, PyDict>,
    foam: Option<&Bound<'py, PyDict>>,
    seat: Option<&Bound<'py, PyDict>>,
    repeats: usize,
) -> PyResult<f64> {
    let tables = Tables::new(occupant, foam, seat, None)?;
    let f = frequency_hz.as_slice()?.to_vec();
    checked_frequencies(&f)?;
    py.detach(|| -> Result<f64, Failure> {
        let (_, case) = resolved(&tables)?;
        let mut best = f64::INFINITY;
        for _ in 0..repeats.max(1) {
            let t0 = Instant::now();
            let (m, t) = curves(&case, &f);
            std::hint::black_box((&m, &t));
            best = best.min(t0.elapsed().as_secs_f64());
        }
        Ok(best)
    })
    .map_err(|e| tables.error(e))
}

/// A study file's text from a dict of its tables (the same conversion the functions above use).
#[pyfunction]
fn study_toml(doc: &Bound<'_, PyDict>) -> PyResult<String> {
    let table = to_table("", doc)?;
    toml::to_string(&table).map_err(study_error)
}

#[pymodule]
fn _seatopt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("StudyError", m.py().get_type::<StudyError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(curves_py, m)?)?;
    m.add_function(wrap_pyfunction!(peaks, m)?)?;
    m.add_function(wrap_pyfunction!(weighting, m)?)?;
    m.add_function(wrap_pyfunction!(seat_value, m)?)?;
    m.add_function(wrap_pyfunction!(fit_body, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(kernel_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(study_toml, m)?)?;
    m.add_function(wrap_pyfunction!(check_study, m)?)?;
    Ok(())
}
