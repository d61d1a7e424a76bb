"""seatopt from Python: the seatopt engine (seat cushions against whole-body vibration) in a notebook.

The functions call the same Rust library as the ``seatopt`` command line, with the GIL released:

- :func:`apparent_mass`, :func:`transmissibility` and :func:`peak` for one occupant on one seat;
- :func:`weighting` and :func:`seat_value` for ISO 2631-1 frequency weighting and SEAT;
- :func:`fit_body` to identify a seated body from a measured apparent mass;
- :func:`run` to run a study file, giving a :class:`Results` whose tables are polars DataFrames;
- :func:`simulate` to put a measured or synthetic floor signal (a numpy array) through the seat.

Occupant, foam, seat and excitation are dicts with exactly the keys of a study file's
``[occupant]``, ``[foam]``, ``[seat]`` and ``[excitation]`` tables (``from = "..."`` works, relative
to the working folder). Bad input raises :class:`StudyError` with the CLI's rule, naming the
argument and key you passed (``seat["plate_mass_kg"]: must be a finite number >= 0, got -1``). A value
that passes the rules but looks like a unit slip (``seat["thickness_m"] = 1.0``: mm for m?) gives
the CLI's warning as a ``UserWarning``. Units are SI, as in the study files: Hz, kg, m, m/s².
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import threading
import warnings
import weakref
from pathlib import Path
from typing import Any, Dict, Iterator, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _seatopt
from ._seatopt import StudyError, __version__

__all__ = [
    "StudyError",
    "Results",
    "apparent_mass",
    "transmissibility",
    "peak",
    "weighting",
    "seat_value",
    "fit_body",
    "run",
    "simulate",
    "__version__",
]

Table = Optional[Mapping[str, Any]]
PathLike = Union[str, "os.PathLike[str]"]

_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))

# The seat of a design sweep being computed, per thread: its warnings and errors name `seat[i]`.
_sweep = threading.local()


def _in_sweep(message: str) -> str:
    """``seat["key"]`` of a message as ``seat[i]["key"]`` while seat ``i`` of a sweep is computed."""
    i = getattr(_sweep, "index", None)
    if i is None:
        return message
    return message.replace('seat["', f'seat[{i}]["').replace("seat: ", f"seat[{i}]: ", 1)


def _warn(message: str) -> None:
    """A UserWarning for the caller's line: the first frame outside this package (the library
    calls this for the unit slips it finds in the dicts)."""
    level = 2  # the caller of _warn (the library calls it from a frame of this package)
    frame = sys._getframe(1)
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE_DIR):
        frame = frame.f_back
        level += 1
    warnings.warn(_in_sweep(message), UserWarning, stacklevel=level)


def _each_seat(sweep: bool, seats: list, call) -> list:
    """``call(seat)`` for each seat; in a sweep, its errors and warnings name ``seat[i]``."""
    if not sweep:
        return [call(s) for s in seats]
    out = []
    for i, s in enumerate(seats):
        _sweep.index = i
        try:
            out.append(call(s))
        except StudyError as e:
            raise StudyError(_in_sweep(str(e))) from None
        finally:
            _sweep.index = None
    return out


def _needs_excitation(seats: list, excitation: Table) -> None:
    """Refuse ``strain_amplitude = "auto"`` without an excitation, naming the argument to pass."""
    if excitation is not None:
        return
    for i, s in enumerate(seats):
        if s is not None and s.get("strain_amplitude") == "auto":
            at = "seat" if len(seats) == 1 else f"seat[{i}]"
            raise StudyError(
                f'{at}["strain_amplitude"] = "auto" needs an excitation: the amplitude is the r.m.s. strain '
                'under it; pass excitation= with the keys of [excitation], e.g. excitation={"spectrum": "EM6", '
                '"weighting": "Wk"}, or give a number'
            )


def _frequencies(frequency_hz: Any) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(frequency_hz, dtype=np.float64).ravel())


def _seat(foam: Table, seat: Table) -> Optional[Dict[str, Any]]:
    """The seat table: without a foam and a seat, the rigid seat with no plate (the body alone)."""
    if seat is None and foam is None:
        return {"plate_mass_kg": 0.0}
    if seat is None:
        raise StudyError(
            "seat: a cushion needs its seat: a dict with the keys of [seat] (thickness_m, contact_area_m2, "
            "plate_mass_kg, pre_strain, strain_amplitude)"
        )
    return dict(seat)


def _table(value: Table) -> Optional[Dict[str, Any]]:
    return None if value is None else dict(value)


Occupants = Union[Mapping[str, Any], Sequence[Mapping[str, Any]]]


Seats = Union[Mapping[str, Any], Sequence[Mapping[str, Any]], None]


def _seats(foam: Table, seat: Seats) -> Tuple[bool, list]:
    """(whether a sweep was given, the seat tables): a list of seat dicts is a design sweep."""
    if seat is None or isinstance(seat, Mapping):
        return False, [_seat(foam, seat)]
    if isinstance(seat, (str, bytes)):
        raise StudyError(f"seat: a dict with the keys of [seat], or a list of them, got {seat!r}")
    seats = list(seat)
    for i, one in enumerate(seats):
        if not isinstance(one, Mapping):
            raise StudyError(f"seat[{i}]: a dict with the keys of [seat], got {type(one).__name__}")
    return True, [_seat(foam, one) for one in seats]


def _curves(
    frequency_hz: Any, occupant: Occupants, foam: Table, seat: Seats, which: int, excitation: Table = None
) -> np.ndarray:
    shape = np.shape(frequency_hz)
    f = _frequencies(frequency_hz)
    sweep, seats = _seats(foam, seat)
    _needs_excitation(seats, excitation)
    one = isinstance(occupant, Mapping)
    occupants = [occupant] if one else list(occupant)
    e = _table(excitation)

    def row(o: Mapping[str, Any], s: Dict[str, Any]) -> np.ndarray:
        return _seatopt.curves_py(f, dict(o), _table(foam), s, e)[which].reshape(shape)

    grid = [_each_seat(sweep, seats, lambda s: row(o, s)) for o in occupants]
    if not occupants:
        return np.empty((0,) + ((len(seats),) if sweep else ()) + shape, dtype=np.complex128)
    out = np.stack([np.stack(r) if sweep else r[0] for r in grid])
    return out[0] if one else out


def apparent_mass(
    frequency_hz: Any, occupant: Occupants, foam: Table = None, seat: Seats = None, excitation: Table = None
) -> np.ndarray:
    """Apparent mass M(f) at the seat plate, kg, as a complex array (paper Eq. 13).

    frequency_hz: frequencies in Hz (any array-like, > 0).
    occupant, foam, seat: dicts with the keys of a study's ``[occupant]``, ``[foam]`` and ``[seat]``
    tables. Without ``foam`` the seat is rigid (M is the body's own apparent mass, Eq. 1).
    excitation: the keys of ``[excitation]`` (as for :func:`seat_value`), needed by a seat with
    ``strain_amplitude = "auto"``: the amplitude is then the r.m.s. dynamic strain under that
    input, solved as ``seatopt run`` does. A seat with a number as its amplitude does not use it.
    A list of occupant dicts gives one row per occupant (shape: occupants × frequencies), a list of
    seat dicts one row per seat (a design sweep: seats × frequencies; both lists: occupants × seats
    × frequencies). The frequencies keep the shape of ``frequency_hz`` (a (20, 20) grid gives
    (20, 20) values).

    The values are those ``seatopt run`` writes to curves.parquet for the same frequencies (bit for
    bit: the same kernel). ``abs(M)`` is |M| in kg and ``np.angle(M, deg=True)`` its phase.
    Raises StudyError naming the argument and key (``seat["thickness_m"]``) when a table breaks a
    rule; warns (UserWarning) about a value that looks like a unit slip.
    """
    return _curves(frequency_hz, occupant, foam, seat, 0, excitation)


def transmissibility(
    frequency_hz: Any, occupant: Occupants, foam: Table = None, seat: Seats = None, excitation: Table = None
) -> np.ndarray:
    """Transmissibility T(f) from the seat plate to the cushion top (dimensionless, complex array).

    Same arguments as :func:`apparent_mass` (a list of occupants gives one row each; ``excitation``
    for ``strain_amplitude = "auto"``); for a rigid seat T = 1.
    """
    return _curves(frequency_hz, occupant, foam, seat, 1, excitation)


def peak(
    frequency_hz: Any,
    occupant: Mapping[str, Any],
    foam: Table = None,
    seat: Seats = None,
    quantity: str = "apparent_mass",
    excitation: Table = None,
) -> Tuple[float, float]:
    """(value, frequency_hz) of the peak of |M| (kg) or, with ``quantity="transmissibility"``, of |T|.

    The peak is searched on ``frequency_hz`` and refined between grid points to 1e-5 Hz, as
    ``seatopt run`` does for summary.parquet's ``peak_apparent_mass_kg`` / ``peak_frequency_hz``.
    A list of seat dicts (a design sweep) gives a list of (value, frequency_hz), one per seat.
    excitation: as for :func:`apparent_mass` (needed by ``strain_amplitude = "auto"``).
    """
    if quantity not in ("apparent_mass", "transmissibility"):
        raise StudyError(f"quantity: must be \"apparent_mass\" or \"transmissibility\", got {quantity!r}")
    sweep, seats = _seats(foam, seat)
    _needs_excitation(seats, excitation)
    f = _frequencies(frequency_hz)
    e = _table(excitation)

    def one(s: Dict[str, Any]) -> Tuple[float, float]:
        p = _seatopt.peaks(f, dict(occupant), _table(foam), s, e)
        if quantity == "apparent_mass":
            return (p["peak_apparent_mass_kg"], p["peak_frequency_hz"])
        return (p["peak_transmissibility"], p["peak_transmissibility_frequency_hz"])

    found = _each_seat(sweep, seats, one)
    return found if sweep else found[0]


def weighting(name: str, frequency_hz: Any) -> Tuple[np.ndarray, np.ndarray]:
    """(factor, phase_deg) of an ISO 2631-1 frequency weighting (Wk, Wd, Wb, ...) at frequency_hz.

    factor is |W(i2πf)| (dimensionless, band-limited as ISO 8041-1 specifies), phase_deg its phase in
    degrees: the values ``seatopt weighting NAME --freq ...`` prints.
    """
    return _seatopt.weighting(name, _frequencies(frequency_hz))


def seat_value(occupant: Mapping[str, Any], foam: Table, seat: Seats, excitation: Mapping[str, Any]) -> Any:
    """SEAT and the weighted r.m.s. accelerations under an input spectrum.

    excitation: the keys of a study's ``[excitation]`` table (e.g. ``{"spectrum": "EM6", "weighting":
    "Wk"}``). Returns a dict: ``seat_value`` (SEAT as a ratio, not %), ``floor_weighted_rms_ms2``,
    ``seat_weighted_rms_ms2`` (m/s²), ``comfort`` (the ISO 2631-1 Annex C phrase) and
    ``vdv_m_s1_75`` (the VDV estimated from the spectrum, m/s^1.75, when the excitation has a
    ``duration_s``; also under its older name ``evdv_m_s1_75``) — summary.parquet's values. A list
    of seat dicts (a design sweep) gives a list of such dicts, one per seat.
    """
    sweep, seats = _seats(foam, seat)

    def one(s: Dict[str, Any]) -> Dict[str, Any]:
        d = _seatopt.seat_value(dict(occupant), _table(foam), s, dict(excitation))
        # summary.parquet's name for the same value.
        d["vdv_m_s1_75"] = d.get("evdv_m_s1_75")
        return d

    rows = _each_seat(sweep, seats, one)
    return rows if sweep else rows[0]


class BodyFit(dict):
    """The result of :func:`fit_body`: a dict with ``static_mass_kg``, ``frame_mass_kg`` and
    ``branches`` (each parameter a dict of ``value`` and ``standard_error``), ``points``, ``toml``
    (a paste-ready ``[occupant]`` block) and ``report`` (the text ``seatopt fit-body`` prints)."""

    @property
    def toml(self) -> str:
        return self["toml"]

    @property
    def report(self) -> str:
        return self["report"]

    def __repr__(self) -> str:
        return self["report"]


def fit_body(frequency_hz: Any, magnitude_kg: Any, phase_deg: Any, branches: int = 2) -> BodyFit:
    """Identify a seated body (frame mass + ``branches`` spring-damper-mass branches, paper Eq. 1)
    from a measured apparent mass: |M| in kg and its phase in degrees (force over acceleration,
    e^{+iωt}: mostly negative phases) at frequency_hz. Gauss-Newton on amplitude and phase, as
    ``seatopt fit-body``.
    """
    arrays = [np.ascontiguousarray(np.asarray(a, dtype=np.float64).ravel()) for a in (frequency_hz, magnitude_kg, phase_deg)]
    return BodyFit(_seatopt.fit_body(*arrays, branches=branches))


class Results:
    """A folder of seatopt results. Each ``<name>.parquet`` in it is an attribute holding a polars
    DataFrame, read on first use: ``results.samples``, ``.designs``, ``.front``, ``.archive``,
    ``.summary``, ``.curves``, ``.signals``, ``.sobol``, ... (``results.tables`` lists them).

    ``outcome`` is "finished", "interrupted" or "already complete"; ``exit_code`` the CLI's exit
    status; ``summary_text`` the summary the CLI prints.
    """

    def __init__(self, dir: PathLike, outcome: str = "finished", exit_code: int = 0, summary_text: str = ""):
        self.dir = Path(dir)
        self.outcome = outcome
        self.exit_code = exit_code
        self.summary_text = summary_text
        self._cache: Dict[str, Any] = {}

    @property
    def tables(self) -> list:
        """The names of the Parquet tables in the folder."""
        return sorted(p.stem for p in self.dir.glob("*.parquet"))

    def table(self, name: str):
        """The table ``<name>.parquet`` as a polars DataFrame (read once, then kept)."""
        if name not in self._cache:
            path = self.dir / f"{name}.parquet"
            if not path.exists():
                raise AttributeError(f"{self.dir} has no {name}.parquet (tables: {', '.join(self.tables)})")
            import polars as pl

            self._cache[name] = pl.read_parquet(path)
        return self._cache[name]

    def __getattr__(self, name: str):
        if name.startswith("_"):
            raise AttributeError(name)
        return self.table(name)

    def __iter__(self) -> Iterator[str]:
        return iter(self.tables)

    def __repr__(self) -> str:
        return f"Results({str(self.dir)!r}, outcome={self.outcome!r}, tables={self.tables})"


def run(
    study_path: PathLike,
    out: Optional[PathLike] = None,
    threads: Optional[int] = None,
    progress: bool = True,
    resume: bool = False,
    plots: bool = False,
    force: bool = False,
) -> Results:
    """Run a study file as ``seatopt run`` does and return its :class:`Results`.

    out: the results folder (default ``results/<study name>/``, relative to the working folder).
    threads: worker threads (default: one per core). progress: the notices (and a bar when stderr is
    a terminal). resume: continue from the folder's checkpoint. plots: also write figures and
    report.html (off by default: notebooks draw their own). force: run even when ``out`` holds
    another study's results, removing the earlier run's files first (``seatopt run --force``).

    Ctrl-C (KeyboardInterrupt, also the notebook's interrupt button) stops the run at its next unit
    of work with a checkpoint, exactly as in a terminal, and is raised again; ``run(...,
    resume=True)`` continues from there.
    """
    return _run(study_path, out, threads, progress, resume, plots, force, generated=False)


def _run(
    study_path: PathLike,
    out: Optional[PathLike],
    threads: Optional[int],
    progress: bool,
    resume: bool,
    plots: bool,
    force: bool,
    generated: bool,
) -> Results:
    """:func:`run`; ``generated``: a study this module wrote from dicts and checked (its messages
    name the dict keys, its warnings were raised already)."""
    outcome, dir, code, summary = _seatopt.run(
        os.fspath(study_path),
        None if out is None else os.fspath(out),
        threads,
        progress,
        resume,
        not plots,
        force,
        generated,
    )
    if progress and summary:
        print(summary)
    return Results(dir, outcome, code, summary)


def simulate(
    acceleration_m_s2: Any,
    sample_rate_hz: float,
    occupant: Mapping[str, Any],
    foam: Table = None,
    seat: Table = None,
    simulation: Table = None,
    out: Optional[PathLike] = None,
    progress: bool = False,
) -> Results:
    """Put a floor acceleration record (m/s², uniformly sampled at sample_rate_hz) through the seat in
    time, as a ``kind = "simulate"`` study with ``[signal] source = "csv"`` does.

    simulation: the keys of ``[simulation]`` (``foam_model``, ``weighting``, ...). Returns the
    Results of the run: ``.summary`` (ISO 2631-1 metrics: a_w, VDV, MTVV, crest factor, lift-off)
    and ``.signals`` (the time histories). Without ``out`` the files go to a temporary folder that
    lives as long as the returned object. Errors and unit-slip warnings name the argument and key
    (``seat["plate_mass_kg"]``), as for :func:`apparent_mass`.
    """
    a = np.asarray(acceleration_m_s2, dtype=np.float64).ravel()
    if a.size < 2:
        raise StudyError("acceleration_m_s2: at least two samples")
    if not (np.isfinite(sample_rate_hz) and sample_rate_hz > 0):
        raise StudyError(f"sample_rate_hz: must be a finite number > 0 Hz, got {sample_rate_hz}")
    temporary = out is None
    work = Path(tempfile.mkdtemp(prefix="seatopt-simulate-")) if temporary else Path(out)
    work.mkdir(parents=True, exist_ok=True)
    try:
        results = _simulate_in(work, a, float(sample_rate_hz), occupant, foam, seat, simulation, progress)
    except BaseException:
        if temporary:
            shutil.rmtree(work, ignore_errors=True)
        raise
    if temporary:
        # The temporary folder lives as long as the results, and goes quietly with them.
        results._keep = weakref.finalize(results, shutil.rmtree, os.fspath(work), ignore_errors=True)
    return results


def _simulate_in(
    work: Path,
    a: np.ndarray,
    sample_rate_hz: float,
    occupant: Mapping[str, Any],
    foam: Table,
    seat: Table,
    simulation: Table,
    progress: bool,
) -> Results:
    """:func:`simulate` in the folder ``work``: the record as CSV, the study file, its run."""
    t = np.arange(a.size, dtype=np.float64) / sample_rate_hz
    csv = work / "signal.csv"
    with open(csv, "w") as f:
        f.write("time_s,acceleration_m_s2\n")
        for ti, ai in zip(t.tolist(), a.tolist()):
            f.write(f"{ti!r},{ai!r}\n")
    doc: Dict[str, Any] = {
        "study": {"name": "python-simulate", "kind": "simulate"},
        "occupant": _absolute_from(occupant),
        "seat": dict(seat or {}),
        "signal": {"source": "csv", "path": "signal.csv"},
    }
    if foam is not None:
        doc["foam"] = _absolute_from(foam)
    else:
        doc["case"] = [{"name": "rigid seat", "cushion": False}]
    if simulation:
        doc["simulation"] = dict(simulation)
    text = _seatopt.study_toml(doc)
    study = work / "study.toml"
    study.write_text(text)
    # Checked first, so that its warnings and errors name the dict keys, not the file's lines.
    _seatopt.check_study(text, os.fspath(study))
    return _run(study, work / "results", None, progress, False, False, False, generated=True)


def _absolute_from(table: Mapping[str, Any]) -> Dict[str, Any]:
    """A table whose ``from`` is made absolute (the study file is written elsewhere)."""
    t = dict(table)
    if isinstance(t.get("from"), str):
        t["from"] = os.path.abspath(t["from"])
    return t
