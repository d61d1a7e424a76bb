"""Type stubs of seatopt's Python module (see the docstrings in __init__.py for units)."""

from os import PathLike
from pathlib import Path
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt
import polars as pl

__version__: str

Table = Optional[Mapping[str, Any]]
Occupants = Union[Mapping[str, Any], Sequence[Mapping[str, Any]]]
Seats = Union[Mapping[str, Any], Sequence[Mapping[str, Any]], None]
ArrayLike = npt.ArrayLike

class StudyError(ValueError):
    """A study, or a dict standing for one of its tables, broke a rule (the message names the key)."""

def apparent_mass(
    frequency_hz: ArrayLike, occupant: Occupants, foam: Table = None, seat: Seats = None, excitation: Table = None
) -> npt.NDArray[np.complex128]:
    """Apparent mass M(f) at the seat plate, kg (complex); one row per occupant or seat for a list.
    excitation: the [excitation] keys, for strain_amplitude = "auto"."""

def transmissibility(
    frequency_hz: ArrayLike, occupant: Occupants, foam: Table = None, seat: Seats = None, excitation: Table = None
) -> npt.NDArray[np.complex128]:
    """Transmissibility T(f), seat plate to cushion top (complex, dimensionless)."""

def peak(
    frequency_hz: ArrayLike,
    occupant: Mapping[str, Any],
    foam: Table = None,
    seat: Seats = None,
    quantity: str = "apparent_mass",
    excitation: Table = None,
) -> Union[Tuple[float, float], List[Tuple[float, float]]]:
    """(peak value, its frequency in Hz) of |M| (kg) or |T|; a list of them for a list of seats."""

def weighting(name: str, frequency_hz: ArrayLike) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(factor, phase_deg) of an ISO 2631-1 weighting."""

def seat_value(
    occupant: Mapping[str, Any], foam: Table, seat: Seats, excitation: Mapping[str, Any]
) -> Union[Dict[str, Any], List[Dict[str, Any]]]:
    """SEAT (ratio), floor and seat weighted r.m.s. (m/s²), comfort phrase, VDV (m/s^1.75); a list
    of them for a list of seats."""

class BodyFit(Dict[str, Any]):
    @property
    def toml(self) -> str: ...
    @property
    def report(self) -> str: ...

def fit_body(frequency_hz: ArrayLike, magnitude_kg: ArrayLike, phase_deg: ArrayLike, branches: int = 2) -> BodyFit:
    """Frame mass + branches fitted to a measured apparent mass (|M| in kg, phase in degrees)."""

class Results:
    dir: Path
    outcome: str
    exit_code: int
    summary_text: str
    def __init__(self, dir: Union[str, PathLike[str]], outcome: str = ..., exit_code: int = ..., summary_text: str = ...) -> None: ...
    @property
    def tables(self) -> List[str]: ...
    def table(self, name: str) -> pl.DataFrame: ...
    def __getattr__(self, name: str) -> pl.DataFrame: ...
    def __iter__(self) -> Iterator[str]: ...

def run(
    study_path: Union[str, PathLike[str]],
    out: Optional[Union[str, PathLike[str]]] = None,
    threads: Optional[int] = None,
    progress: bool = True,
    resume: bool = False,
    plots: bool = False,
    force: bool = False,
) -> Results:
    """Run a study file as `seatopt run` does (Ctrl-C checkpoints; resume=True continues;
    force=True replaces another study's results in `out`)."""

def simulate(
    acceleration_m_s2: ArrayLike,
    sample_rate_hz: float,
    occupant: Mapping[str, Any],
    foam: Table = None,
    seat: Table = None,
    simulation: Table = None,
    out: Optional[Union[str, PathLike[str]]] = None,
    progress: bool = False,
) -> Results:
    """A floor acceleration record (m/s²) through the seat in time: Results with .summary and .signals."""
