"""Throughput of seatopt.apparent_mass against the library's own kernel, in the same run.

    python benches/python_apparent_mass.py     (from the repository root, after `pip install ./python`)

10^6 (body, frequency) points: the paper occupant on the 100 mm cushion at 10^6 frequencies.
`seatopt._seatopt.kernel_seconds` times the same work inside Rust (same chunks, same threads,
results into Rust vectors; interleaved with the Python calls, best of 10 each); the Python call adds the crossing: the dict tables checked,
the numpy array read, two complex arrays handed back. Target: Python at >= 80 % of the kernel.
SEATOPT_BENCH_SMOKE=1 (as .ci/run does): 10^4 points, three rounds; checks that it runs, not the speed.
"""

import os
import platform
import time

import numpy as np

import seatopt
from seatopt import _seatopt


def cpu_model() -> str:
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main() -> None:
    occupant = {"from": "studies/occupants/paper.toml"}
    foam = {"from": "studies/foams/pu40.toml"}
    seat = {"thickness_m": 0.1, "contact_area_m2": 0.111, "plate_mass_kg": 8.1, "strain_amplitude": 0.1}
    smoke = os.environ.get("SEATOPT_BENCH_SMOKE") == "1"
    f = np.linspace(0.5, 80.0, 10_000 if smoke else 1_000_000)
    rounds = 3 if smoke else 10
    m = seatopt.apparent_mass(f, occupant, foam, seat)  # warm up
    if not (np.shape(m) == f.shape and np.all(np.isfinite(m))):
        raise SystemExit("seatopt.apparent_mass returned a curve that is not finite or not one value per frequency")
    # Interleaved, best of 10 each, so that a busy moment of the host hits both alike.
    best = kernel = float("inf")
    for _ in range(rounds):
        t0 = time.perf_counter()
        seatopt.apparent_mass(f, occupant, foam, seat)
        best = min(best, time.perf_counter() - t0)
        kernel = min(kernel, _seatopt.kernel_seconds(f, occupant, foam, seat, repeats=1))
    print(f"host: {cpu_model()}")
    print(f"points: {f.size:,}")
    print(f"Rust kernel:          {kernel * 1e3:8.2f} ms  ({f.size / kernel / 1e6:6.1f} M points/s)")
    print(f"seatopt.apparent_mass:{best * 1e3:8.2f} ms  ({f.size / best / 1e6:6.1f} M points/s)")
    print(f"Python / kernel throughput: {100 * kernel / best:.0f} %  (target >= 80 %)")


if __name__ == "__main__":
    main()
