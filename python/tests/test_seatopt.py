"""The Python module against the CLI, on the shipped studies.

Run from the repository root after `pip install ./python`: `python -m pytest python/tests`.
The CLI is `target/release/seatopt` (built by `cargo test --release` / `cargo build --release`),
or the program named by SEATOPT_CLI.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import polars as pl
import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

import seatopt

ROOT = Path(__file__).resolve().parents[2]
CLI = Path(os.environ.get("SEATOPT_CLI", ROOT / "target" / "release" / "seatopt"))


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    # `from = "studies/..."` in the dicts below resolves against the working folder.
    monkeypatch.chdir(ROOT)


def cli(*args: str) -> subprocess.CompletedProcess:
    if not CLI.exists():
        pytest.fail(f"{CLI} is missing: build it with `cargo build --release` (or set SEATOPT_CLI)")
    return subprocess.run([str(CLI), *args], capture_output=True, text=True, check=True)


def with_library_paths(table: dict, study_dir: Path) -> dict:
    t = dict(table)
    if "from" in t:
        t["from"] = str((study_dir / t["from"]).relative_to(ROOT))
    return t


def cases_of(study_file: str):
    """(case name, occupant, foam, seat, excitation) for every [[case]] of an evaluate study, as
    dicts with the study file's keys: a case's keys override [seat], `cushion = false` drops the foam."""
    path = ROOT / "studies" / study_file
    doc = tomllib.loads(path.read_text())
    occupant = with_library_paths(doc["occupant"], path.parent)
    foam = with_library_paths(doc["foam"], path.parent)
    for case in doc["case"]:
        case = dict(case)
        name = case.pop("name")
        cushion = case.pop("cushion", True)
        excitation = case.pop("excitation", doc.get("excitation"))
        seat = {**doc["seat"], **case}
        if not cushion:
            seat = {"plate_mass_kg": seat["plate_mass_kg"]}
        yield name, occupant, (foam if cushion else None), seat, excitation


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    cli("run", str(ROOT / "studies" / "paper.toml"), "--out", str(out), "--quiet", "--no-plots")
    return pl.read_parquet(out / "curves.parquet"), pl.read_parquet(out / "summary.parquet")


def test_curves_equal_the_cli_bit_for_bit(paper_run):
    curves, _ = paper_run
    n = 0
    for name, occupant, foam, seat, _ in cases_of("paper.toml"):
        c = curves.filter(pl.col("case") == name)
        f = c["frequency_hz"].to_numpy()
        m = seatopt.apparent_mass(f, occupant, foam, seat)
        t = seatopt.transmissibility(f, occupant, foam, seat)
        assert np.array_equal(m.real, c["apparent_mass_re_kg"].to_numpy()), name
        assert np.array_equal(m.imag, c["apparent_mass_im_kg"].to_numpy()), name
        assert np.array_equal(t.real, c["transmissibility_re"].to_numpy()), name
        assert np.array_equal(t.imag, c["transmissibility_im"].to_numpy()), name
        # |M| is a derived column (Rust's hypot; numpy's may differ in the last bit).
        np.testing.assert_allclose(np.abs(m), c["apparent_mass_abs_kg"].to_numpy(), rtol=1e-15)
        n += 1
    assert n == 4


def test_large_arrays_are_computed_in_chunks_with_the_same_values(paper_run):
    # More points than one parallel chunk: every point as on its own.
    _, occupant, foam, seat, _ = list(cases_of("paper.toml"))[1]
    f = np.linspace(0.5, 20.0, 50_001)
    m = seatopt.apparent_mass(f, occupant, foam, seat)
    picked = f[::997]
    assert np.array_equal(m[::997], seatopt.apparent_mass(picked, occupant, foam, seat))


def test_a_list_of_occupants_gives_one_row_each():
    f = np.linspace(0.5, 20.0, 50)
    light = {"from": "studies/occupants/paper.toml", "frame_mass_kg": 6.0}
    heavy = {"from": "studies/occupants/paper.toml", "frame_mass_kg": 12.0}
    seat = {"plate_mass_kg": 8.1}
    both = seatopt.apparent_mass(f, [light, heavy], None, seat)
    assert both.shape == (2, f.size)
    assert np.array_equal(both[0], seatopt.apparent_mass(f, light, None, seat))
    assert np.array_equal(both[1], seatopt.apparent_mass(f, heavy, None, seat))
    # A heavier frame mass: a larger apparent mass at low frequency, by the difference.
    assert abs(both[1][0]) - abs(both[0][0]) == pytest.approx(6.0, rel=0.01)
    assert seatopt.transmissibility(f, [light], None, seat).shape == (1, f.size)


def test_rigid_seat_without_a_seat_and_frequency_grids_keep_their_shape():
    occupant = {"from": "studies/occupants/paper.toml"}
    f = np.linspace(0.5, 20.0, 400).reshape(20, 20)
    # Without a foam and a seat: the rigid seat, no plate (the body's own apparent mass, Eq. 1).
    m = seatopt.apparent_mass(f, occupant)
    assert m.shape == (20, 20)
    with_plate = seatopt.apparent_mass(f, occupant, None, {"plate_mass_kg": 0.0})
    assert np.array_equal(m, with_plate)
    assert np.array_equal(m.ravel(), seatopt.apparent_mass(f.ravel(), occupant))
    assert seatopt.apparent_mass(f, [occupant, occupant]).shape == (2, 20, 20)
    # At 0.5 Hz the body moves as one: |M| is near the seated mass (62.25 kg).
    assert abs(m[0, 0]) == pytest.approx(62.25, rel=0.02)
    # A foam without its seat is named, not a TOML key of a generated file.
    with pytest.raises(seatopt.StudyError, match="seat: a cushion needs its seat"):
        seatopt.apparent_mass(f, occupant, {"from": "studies/foams/pu40.toml"})


def test_a_list_of_seats_is_a_design_sweep_one_row_each():
    f = np.linspace(0.5, 20.0, 60)
    occupant = {"from": "studies/occupants/paper.toml"}
    foam = {"from": "studies/foams/pu40.toml"}
    seats = [
        {"thickness_m": h, "contact_area_m2": 0.111, "plate_mass_kg": 8.1, "strain_amplitude": 0.05}
        for h in (0.06, 0.08, 0.10, 0.12)
    ]
    m = seatopt.apparent_mass(f, occupant, foam, seats)
    assert m.shape == (4, f.size)
    for row, seat in zip(m, seats):
        assert np.array_equal(row, seatopt.apparent_mass(f, occupant, foam, seat))
    assert seatopt.apparent_mass(f, [occupant, occupant], foam, seats).shape == (2, 4, f.size)
    peaks = seatopt.peak(f, occupant, foam, seats)
    assert peaks == [seatopt.peak(f, occupant, foam, s) for s in seats]
    # A thicker cushion is softer: its resonance is lower.
    assert [p[1] for p in peaks] == sorted((p[1] for p in peaks), reverse=True)
    iso = seatopt.seat_value(occupant, foam, seats, {"spectrum": "EM6", "weighting": "Wk"})
    assert [d["seat_value"] for d in iso] == [
        seatopt.seat_value(occupant, foam, s, {"spectrum": "EM6", "weighting": "Wk"})["seat_value"] for s in seats
    ]
    with pytest.raises(seatopt.StudyError, match=r"seat\[1\]: a dict"):
        seatopt.apparent_mass(f, occupant, foam, [seats[0], 3])


def test_peaks_and_seat_values_equal_the_summary(paper_run):
    curves, summary = paper_run
    for name, occupant, foam, seat, excitation in cases_of("paper.toml"):
        row = summary.filter(pl.col("case") == name).row(0, named=True)
        f = curves.filter(pl.col("case") == name)["frequency_hz"].to_numpy()
        assert seatopt.peak(f, occupant, foam, seat) == (row["peak_apparent_mass_kg"], row["peak_frequency_hz"])
        assert seatopt.peak(f, occupant, foam, seat, quantity="transmissibility") == (
            row["peak_transmissibility"],
            row["peak_transmissibility_frequency_hz"],
        )
        iso = seatopt.seat_value(occupant, foam, seat, excitation)
        assert iso["seat_value"] == row["seat_value"], name
        assert iso["seat_weighted_rms_ms2"] == row["seat_weighted_rms_ms2"], name
        assert iso["floor_weighted_rms_ms2"] == row["floor_weighted_rms_ms2"], name
        assert iso["comfort"] == row["comfort"], name
        assert iso["evdv_m_s1_75"] == row["vdv_m_s1_75"], name
        assert iso["vdv_m_s1_75"] == row["vdv_m_s1_75"], name


def test_seat_values_of_other_spectra_equal_the_cli(tmp_path):
    cli("run", str(ROOT / "studies" / "iso_inputs.toml"), "--out", str(tmp_path), "--quiet", "--no-plots")
    summary = pl.read_parquet(tmp_path / "summary.parquet")
    for name, occupant, foam, seat, excitation in cases_of("iso_inputs.toml"):
        row = summary.filter(pl.col("case") == name).row(0, named=True)
        assert seatopt.seat_value(occupant, foam, seat, excitation)["seat_value"] == row["seat_value"], name


def test_weighting_matches_the_cli_table():
    f = np.array([0.5, 1.0, 4.0, 8.0, 16.0, 63.0])
    factor, phase = seatopt.weighting("Wk", f)
    out = cli("weighting", "Wk", "--csv", "--freq", ",".join(str(x) for x in f)).stdout.splitlines()
    header = out[0].split(",")
    rows = [dict(zip(header, line.split(","))) for line in out[1:]]
    assert len(rows) == len(f)
    for k, r in enumerate(rows):
        # The CLI prints a fixed number of digits: equal to what it prints.
        printed = r["factor"]
        digits = len(printed.split(".")[1]) if "." in printed else 0
        assert round(float(factor[k]), digits) == pytest.approx(float(printed), abs=10 ** -digits), r
        printed = r["phase_deg"]
        digits = len(printed.split(".")[1]) if "." in printed else 0
        assert round(float(phase[k]), digits) == pytest.approx(float(printed), abs=10 ** -digits), r
    with pytest.raises(seatopt.StudyError, match="Wz"):
        seatopt.weighting("Wz", f)


def test_fit_body_equals_the_cli():
    data = pl.read_csv(ROOT / "studies" / "data" / "body_apparent_mass.csv", comment_prefix="#")
    fit = seatopt.fit_body(data["frequency_hz"], data["magnitude_kg"], data["phase_deg"], branches=2)
    printed = cli("fit-body", str(ROOT / "studies" / "data" / "body_apparent_mass.csv"), "--branches", "2").stdout
    # The same block, but for the comment naming the data's source.
    def block(text):
        return [line for line in text.splitlines() if not line.startswith("#")]

    assert block(fit.toml) == block(printed.split("# Fitted by", 1)[1].split("\n", 1)[1])
    assert "<in-memory body data>" in fit.toml
    assert len(fit["branches"]) == 2
    for b in fit["branches"]:
        assert b["frequency_hz"]["value"] > 0 and b["frequency_hz"]["standard_error"] >= 0
    assert fit["static_mass_kg"]["value"] > fit["frame_mass_kg"]["value"] > 0


def test_bad_input_raises_study_error_naming_the_key():
    occupant = {"from": "studies/occupants/paper.toml"}
    foam = {"from": "studies/foams/pu40.toml"}
    seat = {"thickness_m": 0.1, "contact_area_m2": 0.111, "plate_mass_kg": 8.1, "strain_amplitude": 0.1}
    f = [1.0, 2.0]
    with pytest.raises(seatopt.StudyError, match="thickness_m"):
        seatopt.apparent_mass(f, occupant, foam, {**seat, "thickness_m": -0.1})
    with pytest.raises(seatopt.StudyError, match="did you mean"):
        seatopt.apparent_mass(f, occupant, foam, {**seat, "thicknes_m": 0.1})
    with pytest.raises(seatopt.StudyError, match="frequency_hz"):
        seatopt.apparent_mass([1.0, -2.0], occupant, foam, seat)
    with pytest.raises(seatopt.StudyError, match=r"seat.*plate_mass_kg"):
        seatopt.apparent_mass(f, occupant, None, {})
    # StudyError is a ValueError, for code that catches those.
    assert issubclass(seatopt.StudyError, ValueError)


def test_the_gil_is_released_during_a_call():
    occupant = {"from": "studies/occupants/paper.toml"}
    foam = {"from": "studies/foams/pu40.toml"}
    seat = {"thickness_m": 0.1, "contact_area_m2": 0.111, "plate_mass_kg": 8.1, "strain_amplitude": 0.1}
    f = np.linspace(0.5, 20.0, 2_000_000)
    done = threading.Event()
    spans = []

    def work():
        t0 = time.perf_counter()
        for _ in range(3):
            seatopt.apparent_mass(f, occupant, foam, seat)
        spans.append(time.perf_counter() - t0)
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    # With the GIL held by the call this thread would not run until it returned: a handful of
    # ticks at most. Released, it ticks about once a millisecond of the call.
    assert spans[0] > 0.05, "the call was too short to tell"
    assert ticks > 0.2 * spans[0] / 0.001, f"{ticks} ticks during {spans[0]:.3f} s"


RUN_SCRIPT = textwrap.dedent(
    """
    import sys, seatopt
    try:
        r = seatopt.run(sys.argv[1], out=sys.argv[2], resume=sys.argv[3] == "resume", progress=True)
        print("OUTCOME", r.outcome, r.designs.height)
    except KeyboardInterrupt:
        print("KEYBOARDINTERRUPT")
        sys.exit(130)
    """
)


def population_study(tmp_path: Path, size: int) -> Path:
    text = (ROOT / "studies" / "population.toml").read_text()
    text = text.replace('from = "', f'from = "{ROOT / "studies"}/')
    assert "size = 2000" in text
    study = tmp_path / "p.toml"
    study.write_text(text.replace("size = 2000", f"size = {size}"))
    return study


def test_interrupt_and_resume_from_python(tmp_path):
    study = population_study(tmp_path, 3_000_000)
    out = tmp_path / "out"
    script = tmp_path / "run.py"
    script.write_text(RUN_SCRIPT)
    proc = subprocess.Popen(
        [sys.executable, str(script), str(study), str(out), "fresh"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # Interrupt once the first checkpoint is written (the run is well under way).
    t0 = time.time()
    while not (out / "checkpoint.json").exists():
        assert proc.poll() is None, proc.communicate()
        assert time.time() - t0 < 60, "no checkpoint within 60 s"
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, (stdout, stderr)
    assert "KEYBOARDINTERRUPT" in stdout
    # The message says how Python continues, not the CLI's flag.
    assert "interrupted" in stderr and "resume=True" in stderr and "--resume" not in stderr, stderr
    assert (out / "checkpoint.json").exists()

    resumed = subprocess.run(
        [sys.executable, str(script), str(study), str(out), "resume"], capture_output=True, text=True, timeout=300
    )
    assert resumed.returncode == 0, resumed.stderr
    assert "OUTCOME finished 1" in resumed.stdout
    assert "resuming from" in resumed.stderr

    # The resumed result is the uninterrupted one.
    whole = tmp_path / "whole"
    r = seatopt.run(study, out=whole, progress=False)
    assert r.outcome == "finished"
    assert r.designs.equals(pl.read_parquet(out / "designs.parquet"))


def test_results_tables_are_polars_frames(tmp_path):
    study = population_study(tmp_path, 500)
    r = seatopt.run(study, out=tmp_path / "o", threads=1, progress=False)
    assert r.outcome == "finished" and r.exit_code == 0
    assert {"samples", "designs"} <= set(r.tables)
    assert isinstance(r.samples, pl.DataFrame) and r.samples.height == 500
    assert r.samples is r.samples  # read once
    with pytest.raises(AttributeError, match="front.parquet"):
        r.front
    # The same samples as the CLI on two threads.
    cli("run", str(study), "--out", str(tmp_path / "c"), "--quiet", "--no-plots")
    assert r.samples.equals(pl.read_parquet(tmp_path / "c" / "samples.parquet"))


def test_simulate_a_numpy_signal_equals_the_csv_study(tmp_path):
    rate = 400.0
    t = np.arange(0, 8.0, 1 / rate)
    a = 0.8 * np.sin(2 * np.pi * 3.1 * t) + 0.3 * np.sin(2 * np.pi * 7.3 * t + 0.4)
    occupant = {"from": "studies/occupants/paper.toml"}
    foam = {"from": "studies/foams/pu40.toml"}
    seat = {"thickness_m": 0.1, "contact_area_m2": 0.111, "plate_mass_kg": 8.1, "strain_amplitude": 0.1}
    r = seatopt.simulate(a, rate, occupant, foam, seat, simulation={"foam_model": "nonlinear"})
    row = r.summary.row(0, named=True)
    assert row["duration_s"] == pytest.approx(len(a) / rate, rel=1e-9)
    assert row["seat_weighted_rms_ms2"] > 0 and np.isfinite(row["seat_vdv_m_s1_75"])
    assert r.signals.height == len(a)
    # The same record through a study file and the CLI.
    csv = tmp_path / "floor.csv"
    with open(csv, "w") as f:
        f.write("time_s,acceleration_m_s2\n")
        for ti, ai in zip((np.arange(a.size) / rate).tolist(), a.tolist()):
            f.write(f"{ti!r},{ai!r}\n")
    study = tmp_path / "s.toml"
    study.write_text(
        textwrap.dedent(
            f"""
            [study]
            name = "s"
            kind = "simulate"
            [occupant]
            from = "{ROOT}/studies/occupants/paper.toml"
            [foam]
            from = "{ROOT}/studies/foams/pu40.toml"
            [seat]
            thickness_m = 0.1
            contact_area_m2 = 0.111
            plate_mass_kg = 8.1
            strain_amplitude = 0.1
            [signal]
            source = "csv"
            path = "floor.csv"
            [simulation]
            foam_model = "nonlinear"
            """
        )
    )
    cli("run", str(study), "--out", str(tmp_path / "cli"), "--quiet", "--no-plots")
    theirs = pl.read_parquet(tmp_path / "cli" / "summary.parquet").row(0, named=True)
    for key in ("seat_weighted_rms_ms2", "seat_vdv_m_s1_75", "seat_mtvv_ms2", "max_cushion_strain"):
        assert row[key] == theirs[key], key


def test_help_says_what_a_user_needs():
    doc = seatopt.apparent_mass.__doc__
    assert "kg" in doc and "Hz" in doc and "StudyError" in doc
    stubs = (Path(seatopt.__file__).parent / "__init__.pyi").read_text()
    for name in seatopt.__all__:
        if name != "__version__":
            assert re.search(rf"(def|class) {name}\b", stubs), name


def test_the_readme_example_runs(tmp_path, monkeypatch):
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Python", 1)[1]
    code = section.split("```python", 1)[1].split("```", 1)[0]
    namespace: dict = {}
    exec(compile(code, "README.md (Python section)", "exec"), namespace)


PAPER_OCCUPANT = {"from": "studies/occupants/paper.toml"}
PU40 = {"from": "studies/foams/pu40.toml"}
PAPER_SEAT = {"thickness_m": 0.1, "contact_area_m2": 0.111, "plate_mass_kg": 8.1, "strain_amplitude": 0.1}


def evaluate_study(tmp_path: Path, name: str, seat: dict, foam: str = "", excitation: str = "") -> Path:
    """An evaluate study file of the paper occupant on PU 40 with `seat`'s keys as [seat]."""
    seat_lines = "\n".join(f"{k} = {v!r}".replace("'", '"') for k, v in seat.items())
    text = textwrap.dedent(
        f"""
        [study]
        name = "{name}"
        kind = "evaluate"
        [frequency]
        min_hz = 0.5
        max_hz = 20.0
        points = 200
        [occupant]
        from = "{ROOT}/studies/occupants/paper.toml"
        [foam]
        from = "{ROOT}/studies/foams/pu40.toml"
        """
    )
    text += foam + "\n[seat]\n" + seat_lines + "\n" + excitation
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def cli_warnings(study: Path) -> dict:
    """{key: message} of the warnings `seatopt check` prints for a study file."""
    out = subprocess.run([str(CLI), "check", str(study)], capture_output=True, text=True)
    found = {}
    for line in (out.stdout + out.stderr).splitlines():
        m = re.match(r"warning: .*?: key `([^`]+)`: (.*)", line)
        if m:
            found[m.group(1)] = m.group(2)
    return found


def test_unit_slips_in_dicts_warn_naming_the_key_as_the_cli_does(tmp_path):
    f = np.linspace(0.5, 20.0, 40)
    slipped = {**PAPER_SEAT, "thickness_m": 1.0}
    with pytest.warns(UserWarning) as caught:
        seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, slipped)
    assert len(caught) == 1
    message = str(caught[0].message)
    # The CLI's warning for the same value in a study file, under the dict's key.
    cli = cli_warnings(evaluate_study(tmp_path, "thick", slipped))
    assert message == f'seat["thickness_m"] = 1.0: {cli["seat.thickness_m"]}'
    assert "1 m is implausible for a cushion thickness" in message and "in mm?" in message
    # Attributed to the caller's line, not to the package.
    assert caught[0].filename == __file__
    # Every dict: the occupant, the foam, the excitation; a sweep names the seat.
    with pytest.warns(UserWarning, match=r'^occupant\["body_mass_kg"\] = 300\.0: 300 kg is implausible'):
        seatopt.peak(f, {**PAPER_OCCUPANT, "body_mass_kg": 300.0}, PU40, PAPER_SEAT)
    with pytest.warns(UserWarning, match=r'^foam\["density_kg_per_m3"\] = 0\.04: .*g/cm³'):
        seatopt.transmissibility(f, PAPER_OCCUPANT, {**PU40, "density_kg_per_m3": 0.04}, PAPER_SEAT)
    with pytest.warns(UserWarning, match=r'^excitation\["duration_s"\] = 8\.0: 8 s is implausibly short'):
        seatopt.seat_value(PAPER_OCCUPANT, PU40, PAPER_SEAT, {"spectrum": "EM6", "weighting": "Wk", "duration_s": 8.0})
    with pytest.warns(UserWarning, match=r'^seat\[1\]\["thickness_m"\] = 1\.0: ') as caught:
        seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, [PAPER_SEAT, slipped])
    assert len(caught) == 1
    # A simulated record: the same warning, not a line of the study file it writes.
    a = np.sin(2 * np.pi * 3.0 * np.arange(0, 4.0, 1 / 400.0))
    with pytest.warns(UserWarning, match=r'^seat\["thickness_m"\] = 1\.0: 1 m is implausible') as caught:
        seatopt.simulate(a, 400.0, PAPER_OCCUPANT, PU40, slipped)
    assert all("study.toml" not in str(w.message) for w in caught)
    # Plausible values warn about nothing.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, PAPER_SEAT)
        seatopt.simulate(a, 400.0, PAPER_OCCUPANT, PU40, PAPER_SEAT)


def test_errors_name_the_argument_and_key_not_the_generated_study(tmp_path):
    f = np.linspace(0.5, 20.0, 40)

    def error(call) -> str:
        with pytest.raises(seatopt.StudyError) as e:
            call()
        text = str(e.value)
        assert "<python arguments>" not in text and ".toml:" not in text.replace("bad.toml:", ""), text
        assert not re.search(r"key `\w+[.\[]", text), text  # no dotted key of a study file
        return text

    rule = "must be a finite number >= 0, got -1"
    assert error(lambda: seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, {**PAPER_SEAT, "plate_mass_kg": -1.0})) == (
        f'seat["plate_mass_kg"]: {rule}'
    )
    # The rule is the CLI's for the same value in a study file.
    study = evaluate_study(tmp_path, "plate", {**PAPER_SEAT, "plate_mass_kg": -1.0})
    out = subprocess.run([str(CLI), "check", str(study)], capture_output=True, text=True)
    assert f"key `seat.plate_mass_kg`: {rule}" in out.stderr
    # The rigid seat (no foam) and a sweep.
    assert error(lambda: seatopt.apparent_mass(f, PAPER_OCCUPANT, None, {"plate_mass_kg": -1.0})) == (
        f'seat["plate_mass_kg"]: {rule}'
    )
    assert error(
        lambda: seatopt.peak(f, PAPER_OCCUPANT, PU40, [PAPER_SEAT, {**PAPER_SEAT, "plate_mass_kg": -1.0}])
    ) == f'seat[1]["plate_mass_kg"]: {rule}'
    assert error(lambda: seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, {**PAPER_SEAT, "thicknes_m": 0.1})).startswith(
        'seat["thicknes_m"]: unknown key `thicknes_m`; did you mean `thickness_m`?'
    )
    assert error(lambda: seatopt.apparent_mass(f, PAPER_OCCUPANT, None, {})) == 'seat: missing field `plate_mass_kg`'
    # An error at the operating point names its cause, with the unit slip as a note.
    text = error(
        lambda: seatopt.apparent_mass(
            f, PAPER_OCCUPANT, {**PU40, "outside_table": "error"}, {**PAPER_SEAT, "density_kg_per_m3": 400.0}
        )
    )
    first, note = text.split("\n")
    assert first.startswith('seat["density_kg_per_m3"]: density_kg_per_m3 = 400 kg/m³'), text
    assert "pre_strain 0.001833 is outside the dynamic table" in first and "case " not in first, text
    assert note.startswith('note: seat["density_kg_per_m3"] = 400.0: 400 kg/m³ is implausible'), text
    # A key from a file the dict names keeps that file and line (the caller wrote them).
    bad = tmp_path / "bad.toml"
    pu40 = (ROOT / "studies" / "foams" / "pu40.toml").read_text()
    bad.write_text(pu40.replace("density_kg_per_m3 = 40.0", "density_kg_per_m3 = -40.0", 1))
    line = pu40.splitlines().index("density_kg_per_m3 = 40.0") + 1
    assert error(lambda: seatopt.apparent_mass(f, PAPER_OCCUPANT, {"from": str(bad)}, PAPER_SEAT)) == (
        f'foam["density_kg_per_m3"] (from {bad}:{line}): must be a finite number > 0, got -40'
    )
    # simulate writes a study file: its errors name the dicts, not that file, and its temporary
    # folder goes with the failed call.
    a = np.sin(2 * np.pi * 3.0 * np.arange(0, 4.0, 1 / 400.0))
    temporary = lambda: set(Path(tempfile.gettempdir()).glob("seatopt-simulate-*"))  # noqa: E731
    before = temporary()
    text = error(lambda: seatopt.simulate(a, 400.0, PAPER_OCCUPANT, PU40, {**PAPER_SEAT, "plate_mass_kg": -1.0}))
    assert text == f'seat["plate_mass_kg"]: {rule}'
    text = error(
        lambda: seatopt.simulate(a, 400.0, PAPER_OCCUPANT, PU40, PAPER_SEAT, simulation={"foam_modle": "linear"})
    )
    assert text.startswith('simulation["foam_modle"]: unknown key `foam_modle`; did you mean `foam_model`?'), text
    assert temporary() == before
    # A successful call keeps its folder as long as the results, no longer.
    r = seatopt.simulate(a, 400.0, PAPER_OCCUPANT, PU40, PAPER_SEAT)
    (made,) = temporary() - before
    assert r.summary.height == 1 and made.is_dir()
    del r
    assert not made.exists()


def test_auto_strain_amplitude_takes_an_excitation_as_the_cli_does(tmp_path):
    auto = {**PAPER_SEAT, "strain_amplitude": "auto"}
    em6 = {"spectrum": "EM6", "weighting": "Wk"}
    study = evaluate_study(tmp_path, "auto", auto, excitation='[excitation]\nspectrum = "EM6"\nweighting = "Wk"\n')
    cli("run", str(study), "--out", str(tmp_path / "o"), "--quiet", "--no-plots")
    curves = pl.read_parquet(tmp_path / "o" / "curves.parquet")
    row = pl.read_parquet(tmp_path / "o" / "summary.parquet").row(0, named=True)
    f = curves["frequency_hz"].to_numpy()
    m = seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, auto, excitation=em6)
    t = seatopt.transmissibility(f, PAPER_OCCUPANT, PU40, auto, excitation=em6)
    assert np.array_equal(m.real, curves["apparent_mass_re_kg"].to_numpy())
    assert np.array_equal(m.imag, curves["apparent_mass_im_kg"].to_numpy())
    assert np.array_equal(t.real, curves["transmissibility_re"].to_numpy())
    assert seatopt.peak(f, PAPER_OCCUPANT, PU40, auto, excitation=em6) == (
        row["peak_apparent_mass_kg"],
        row["peak_frequency_hz"],
    )
    # The solved amplitude given as a number: the same cushion; a different amplitude is not.
    solved = {**PAPER_SEAT, "strain_amplitude": row["strain_amplitude"]}
    assert 0.001 < row["strain_amplitude"] < 0.1
    assert np.array_equal(m, seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, solved))
    assert not np.array_equal(m, seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, PAPER_SEAT))
    # A given amplitude does not use the excitation.
    assert np.array_equal(
        seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, PAPER_SEAT, excitation=em6),
        seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, PAPER_SEAT),
    )
    # A sweep with one "auto" seat.
    sweep = seatopt.peak(f, PAPER_OCCUPANT, PU40, [PAPER_SEAT, auto], excitation=em6)
    assert sweep[1] == (row["peak_apparent_mass_kg"], row["peak_frequency_hz"])
    # Without an excitation: a ValueError saying what "auto" needs.
    for call in (
        lambda: seatopt.apparent_mass(f, PAPER_OCCUPANT, PU40, auto),
        lambda: seatopt.peak(f, PAPER_OCCUPANT, PU40, auto),
    ):
        with pytest.raises(ValueError, match=r'^seat\["strain_amplitude"\] = "auto" needs an excitation: .*excitation='):
            call()
    with pytest.raises(seatopt.StudyError, match=r'^seat\[1\]\["strain_amplitude"\] = "auto" needs an excitation'):
        seatopt.peak(f, PAPER_OCCUPANT, PU40, [PAPER_SEAT, auto])
