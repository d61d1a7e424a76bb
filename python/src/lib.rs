//! `seatopt._seatopt`: the seatopt library seen from Python (PyO3). The Python package
//! (`python/seatopt/__init__.py`) wraps these functions with their documented signatures.
//!
//! Occupant, foam, seat and excitation are dicts with exactly the keys of the study file's
//! `[occupant]`, `[foam]`, `[seat]` and `[excitation]` tables. They are written into an evaluate
//! study and checked by the same code as `seatopt check`, so the errors are the CLI's, raised as
//! `seatopt.StudyError`. Curves come from the same kernel as `seatopt run` (bit for bit on the same
//! frequencies). Every computation runs with the GIL released.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use num_complex::Complex64;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rayon::prelude::*;

use seatopt::exec::{self, Outcome, RunOptions, interrupt, progress::TerminalProgress};
use seatopt::seat::{Curve, CurveKernel, FrequencyGrid, Response};
use seatopt::study::evaluate::{self, ResolvedCase};
use seatopt::study::{Study, StudyKind};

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

/// A Python value as a TOML value (the types a study file has).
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
            items.iter().map(|v| to_toml(key, v)).collect::<PyResult<_>>()?,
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

fn to_table(section: &str, d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| StudyError::new_err(format!("[{section}]: every key must be a string")))?;
        if v.is_none() {
            continue;
        }
        let value = to_toml(&format!("[{section}] {key}"), &v)?;
        t.insert(key, value);
    }
    Ok(t)
}

/// The tables of one evaluate study built from dicts.
struct Tables {
    occupant: toml::Table,
    foam: Option<toml::Table>,
    seat: toml::Table,
    excitation: Option<toml::Table>,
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

    /// The study, checked as `seatopt check` checks a file (`from = "…"` relative to the
    /// working folder). Without a foam the seat is rigid.
    fn study(&self) -> Result<Study, String> {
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
        let text = toml::to_string(&doc).map_err(|e| e.to_string())?;
        // Named for the messages; `from = "…"` resolves against the working folder.
        Study::from_toml(std::path::Path::new("<python arguments>"), &text).map_err(|e| e.to_string())
    }
}

/// The study and its one resolved case.
fn resolved(tables: &Tables) -> Result<(Study, ResolvedCase), String> {
    let study = tables.study()?;
    let StudyKind::Evaluate(spec) = &study.kind else {
        unreachable!("built as an evaluate study")
    };
    let mut cases = evaluate::resolve(&study, spec).map_err(|e| e.to_string())?;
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

/// (M, T) as complex arrays on `frequency_hz`.
#[pyfunction]
#[pyo3(signature = (frequency_hz, occupant, foam=None, seat=None))]
fn curves_py<'py>(
    py: Python<'py>,
    frequency_hz: PyReadonlyArray1<'py, f64>,
    occupant: &Bound<'py, PyDict>,
    foam: Option<&Bound<'py, PyDict>>,
    seat: Option<&Bound<'py, PyDict>>,
) -> PyResult<ArrayPair<'py, Complex64>> {
    let tables = Tables::new(occupant, foam, seat, None)?;
    // Read in place (no copy): the array is borrowed read-only for the call.
    let f = frequency_hz.as_slice()?;
    checked_frequencies(f)?;
    let (m, t) = py
        .detach(|| resolved(&tables).map(|(_, case)| curves(&case, f)))
        .map_err(study_error)?;
    Ok((m.into_pyarray(py), t.into_pyarray(py)))
}

/// The peaks of |M| and |T| on `frequency_hz`, refined between grid points as `seatopt run` does.
#[pyfunction]
#[pyo3(signature = (frequency_hz, occupant, foam=None, seat=None))]
fn peaks<'py>(
    py: Python<'py>,
    frequency_hz: PyReadonlyArray1<'py, f64>,
    occupant: &Bound<'py, PyDict>,
    foam: Option<&Bound<'py, PyDict>>,
    seat: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let tables = Tables::new(occupant, foam, seat, None)?;
    let f = frequency_hz.as_slice()?.to_vec();
    checked_frequencies(&f)?;
    let response = py
        .detach(|| {
            resolved(&tables).map(|(_, case)| {
                let grid = FrequencyGrid::from_frequencies(f);
                let mut kernel = CurveKernel::new(grid.clone());
                let mut curve = Curve::default();
                kernel.evaluate(
                    case.system.body(),
                    case.system.plate_mass_kg(),
                    case.system.cushion(),
                    &mut curve,
                );
                (
                    Response::locate(&case.system, &grid, &curve),
                    case.system.cushion().is_none(),
                )
            })
        })
        .map_err(study_error)?;
    let (response, rigid) = response;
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
    let iso = py
        .detach(|| -> Result<_, String> {
            let study = tables.study()?;
            let StudyKind::Evaluate(spec) = &study.kind else {
                unreachable!("built as an evaluate study")
            };
            let result = evaluate::run(&study, spec).map_err(|e| e.to_string())?;
            Ok(result.cases[0].iso.clone())
        })
        .map_err(study_error)?
        .ok_or_else(|| StudyError::new_err("[excitation]: no spectrum to weigh"))?;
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
#[pyfunction]
#[pyo3(signature = (study_path, out=None, threads=None, progress=true, resume=false, no_plots=false, force=false))]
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
) -> PyResult<(String, PathBuf, u8, String)> {
    let study = py.detach(|| Study::load(&study_path)).map_err(study_error)?;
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
        let mut observer = TerminalProgress::new(!progress);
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
    let report = report.map_err(study_error)?;
    let outcome = match report.outcome {
        Outcome::Finished => "finished",
        Outcome::Interrupted => "interrupted",
        Outcome::AlreadyComplete => "already complete",
    };
    Ok((outcome.to_owned(), dir, report.exit_code(), report.finished.summary))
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
    py.detach(|| -> Result<f64, String> {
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
    .map_err(study_error)
}

/// A study file's text from a dict of its tables (the same conversion the functions above use).
#[pyfunction]
fn study_toml(doc: &Bound<'_, PyDict>) -> PyResult<String> {
    let table = to_table("study file", doc)?;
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
    Ok(())
}
