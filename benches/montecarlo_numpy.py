#!/usr/bin/env python3
"""The work of `seatopt run studies/population.toml` in numpy, for benchmarking seatopt's Monte Carlo path.

Per occupant (vectorised over chunks of samples, default 4096, as arrays of samples x frequencies):

1. draw the occupant: body mass, seat-load fraction and two modal branches from the study's
   distributions (truncated normals and uniforms by inverse CDF, scipy.special.ndtr/ndtri), with the
   Gaussian copula of [population.correlation] through a Cholesky factor (numpy Generator, its own
   random stream: samples are not seatopt's, only their law is);
2. operating point: seat stress lambda*m*g/S, pre-strain on the (density-scaled) static curve by
   np.interp on the inverse curve, foam constants by bilinear interpolation on the
   (pre-strain, amplitude) table with outside_table = "clamp", amplitude "auto" by the fixed-point
   iteration of src/study/amplitude.rs (from the median occupant's amplitude on the design, secant
   steps, relative tolerance 1e-6, damped after 20 steps, 200 at most) on the excitation's own
   quadrature grid;
3. M(w) and T(w) (Eq. 13) on the study's grid (256 log-spaced points 0.5-20 Hz), peaks of |M| and
   |T| bracketed as seatopt brackets them (a narrow bracket around the vertex of the parabola through
   the grid maximum and its neighbours, the full bracket between the neighbours as fallback) and
   refined by a vectorised golden-section search on the exact Eq. 13 to 1e-5 Hz, seatopt's
   tolerance (seatopt uses Brent's method per sample, which needs fewer evaluations but branches
   per sample; numpy's lockstep golden section is its natural form);
4. a_wS = sqrt(sum q_j |T(f_j)|^2) and SEAT = a_wS / a_wP on the composite 6-point Gauss-Legendre
   grid in ln f (the study's panels_per_decade, default 12 as in seatopt, over 0.5-80 Hz, the
   spectrum's breakpoints as panel edges), with
   the ISO 8041 Wk weighting and the ISO 7096 EM6 spectrum;
5. constraints (pre_strain <= 0.55, static deflection <= 0.06 m), statistics per design (mean, sd,
   p5, p50, p95, max over every sample with a value, feasible share), samples and designs written
   to Parquet with pyarrow, with the same columns as seatopt's samples.parquet and designs.parquet
   and seatopt's layout (zstd, except the sampled float columns: uncompressed, no dictionary).

Usage:  python3 benches/montecarlo_numpy.py [N] [--study studies/population.toml] [--out DIR]
                                            [--chunk 4096] [--compare results/population/designs.parquet]
        python3 benches/montecarlo_numpy.py --replay results/population/samples.parquet
            (a model check, not a benchmark: evaluates seatopt's own occupants and compares sample
             by sample)

Importable: pareto_pymoo.py uses Study, Excitation, Evaluator and sample_population.
"""
from __future__ import annotations

import time

T_PROCESS = time.perf_counter()  # before the heavy imports

import argparse  # noqa: E402
import math
import os
import sys
from dataclasses import dataclass, field

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from scipy.special import ndtr, ndtri

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study_toml import load_study  # noqa: E402  (includes resolved as seatopt resolves them)

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
STANDARD_GRAVITY = 9.80665
TWO_PI = 2.0 * math.pi

# --------------------------------------------------------------------------------------------------
# ISO 2631-1 / ISO 8041-1 weighting (parameters as in src/iso2631/weighting.rs)
# --------------------------------------------------------------------------------------------------
INF = math.inf
# f1, q1, f2, q2, f3, f4, q4, f5, q5, f6, q6, gain
WEIGHTINGS = {
    "Wk": (0.4, 1 / math.sqrt(2), 100.0, 1 / math.sqrt(2), 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
    "Wb": (0.4, 1 / math.sqrt(2), 100.0, 1 / math.sqrt(2), 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024),
    "Wd": (0.4, 1 / math.sqrt(2), 100.0, 1 / math.sqrt(2), 2.0, 2.0, 0.63, INF, 1.0, INF, 1.0, 1.0),
}


def _second_order(s, corner_hz, q):
    """1 + u/q + u^2 with u = s / (2 pi f); 1 for an infinite corner."""
    if not math.isfinite(corner_hz):
        return np.ones_like(s)
    u = s / (TWO_PI * corner_hz)
    return 1.0 + u / q + u * u


def weighting_response(name, f_hz):
    """Complex weighting Hh*Hl*Ht*Hs at frequencies f_hz (ISO 8041-1:2017 formulae 1-5)."""
    f1, q1, f2, q2, f3, f4, q4, f5, q5, f6, q6, gain = WEIGHTINGS[name]
    s = 1j * TWO_PI * np.asarray(f_hz, dtype=float)
    w1 = TWO_PI * f1
    band = s * s / (s * s + s * (w1 / q1) + w1 * w1) / _second_order(s, f2, q2)
    zero = (1.0 + s / (TWO_PI * f3)) if math.isfinite(f3) else np.ones_like(s)
    transition = zero * gain / _second_order(s, f4, q4)
    if math.isfinite(f5) and math.isfinite(f6):
        step = _second_order(s, f5, q5) / _second_order(s, f6, q6) * (f5 / f6) ** 2
    else:
        step = np.ones_like(s)
    return band * transition * step


def weighting_factor_sq(name, f_hz):
    r = weighting_response(name, f_hz)
    return r.real**2 + r.imag**2


# --------------------------------------------------------------------------------------------------
# Seat-test input spectra (ISO 7096 EM6 as in src/iso2631/spectrum.rs)
# --------------------------------------------------------------------------------------------------
# class: (high-pass corner Hz, order), (low-pass corner Hz, order), G0 (m/s^2)^2/Hz
SEAT_TEST = {
    "EM6": ((6.5, 2), (9.0, 2), 0.79),
}


def seat_test_psd(name, f_hz):
    """G(f) = G0 / (1 + (fh/f)^(2 nh)) / (1 + (f/fl)^(2 nl)), (m/s^2)^2/Hz."""
    (fh, nh), (fl, nl), g0 = SEAT_TEST[name]
    f = np.asarray(f_hz, dtype=float)
    return g0 / ((1.0 + (fh / f) ** (2 * nh)) * (1.0 + (f / fl) ** (2 * nl)))


def seat_test_breakpoints(name):
    (fh, _), (fl, _), _ = SEAT_TEST[name]
    return sorted([fh, fl])


# Gauss-Legendre 6-point rule (symmetric half), as in src/iso2631/metrics.rs.
GL6_NODES = np.array([0.2386191860831969, 0.6612093864662645, 0.932469514203152])
GL6_WEIGHTS = np.array([0.467913934572691, 0.3607615730481386, 0.1713244923791704])


def integration_grid(lo, hi, breakpoints, panels_per_decade=12):
    """Nodes f_j and weights w_j (Hz): composite 6-point Gauss-Legendre in ln f with panel edges at
    the spectrum's breakpoints inside (lo, hi), at least `panels_per_decade` panels per decade."""
    edges = [lo]
    for b in sorted(b for b in breakpoints if lo < b < hi):
        if b / edges[-1] - 1.0 > 1e-12 and hi / b - 1.0 > 1e-12:
            edges.append(b)
    edges.append(hi)
    x = np.concatenate([-GL6_NODES[::-1], GL6_NODES])
    w = np.concatenate([GL6_WEIGHTS[::-1], GL6_WEIGHTS])
    nodes, weights = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        panels = max(int(math.ceil(math.log10(b / a) * panels_per_decade)), 1)
        ua, ub = math.log(a), math.log(b)
        half = 0.5 * (ub - ua) / panels
        centres = ua + (2 * np.arange(panels) + 1) * half
        u = (centres[:, None] + half * x[None, :]).ravel()
        f = np.exp(u)
        nodes.append(f)
        weights.append(np.tile(half * w, panels) * f)
    return np.concatenate(nodes), np.concatenate(weights)


@dataclass
class Excitation:
    spectrum: str
    weighting: str
    band_hz: tuple
    nodes_hz: np.ndarray = field(repr=False)
    weights_hz: np.ndarray = field(repr=False)
    q: np.ndarray = field(repr=False)  # w_j G_j W_j^2: a_wS^2 = sum q_j |T_j|^2
    d: np.ndarray = field(repr=False)  # w_j G_j / (2 pi f_j)^4: rms compression^2 = sum d_j |1-T_j|^2
    floor_weighted_rms: float = 0.0
    unweighted_rms: float = 0.0

    @classmethod
    def build(cls, spectrum, weighting, band_hz=(0.5, 80.0), panels_per_decade=12):
        if spectrum not in SEAT_TEST:
            raise SystemExit(f"spectrum {spectrum!r}: only {sorted(SEAT_TEST)} are implemented here")
        if weighting not in WEIGHTINGS:
            raise SystemExit(f"weighting {weighting!r}: only {sorted(WEIGHTINGS)} are implemented here")
        nodes, weights = integration_grid(band_hz[0], band_hz[1], seat_test_breakpoints(spectrum), panels_per_decade)
        g = seat_test_psd(spectrum, nodes)
        q = weights * g * weighting_factor_sq(weighting, nodes)
        d = weights * g / (TWO_PI * nodes) ** 4
        return cls(spectrum, weighting, band_hz, nodes, weights, q, d,
                   float(np.sqrt(q.sum())), float(np.sqrt((weights * g).sum())))


# --------------------------------------------------------------------------------------------------
# The study file
# --------------------------------------------------------------------------------------------------
@dataclass
class Dist:
    kind: str  # fixed | normal | lognormal | uniform
    a: float = math.nan  # fixed value | mean | mu_ln | min
    b: float = math.nan  # sd | sigma_ln | max
    lo: float | None = None
    hi: float | None = None

    @classmethod
    def parse(cls, raw):
        if isinstance(raw, (int, float)):
            return cls("fixed", float(raw))
        kind = raw["distribution"]
        if kind == "normal":
            return cls("normal", raw["mean"], raw["sd"], raw.get("min"), raw.get("max"))
        if kind == "lognormal":
            s2 = math.log(1.0 + (raw["sd"] / raw["mean"]) ** 2)
            return cls("lognormal", math.log(raw["mean"]) - s2 / 2, math.sqrt(s2), raw.get("min"), raw.get("max"))
        if kind == "uniform":
            return cls("uniform", raw["min"], raw["max"])
        raise SystemExit(f"distribution {kind!r} is not implemented in this benchmark")

    @property
    def random(self):
        return self.kind != "fixed"

    def inverse_cdf(self, u):
        """x = F^-1(u), truncation by mapping u onto [F(min), F(max)] (as distribution.rs)."""
        if self.kind == "fixed":
            return np.full_like(u, self.a)
        if self.kind == "uniform":
            return self.a + (self.b - self.a) * u
        if self.kind == "normal":
            z = lambda x: (x - self.a) / self.b  # noqa: E731
            mu, sigma, tr = self.a, self.b, lambda x: x
        else:
            z = lambda x: (math.log(x) - self.a) / self.b if x > 0 else -math.inf  # noqa: E731
            mu, sigma, tr = self.a, self.b, np.exp
        lo = float(ndtr(z(self.lo))) if self.lo is not None else 0.0
        hi = float(ndtr(z(self.hi))) if self.hi is not None else 1.0
        v = np.clip(lo + (hi - lo) * u, 1e-300, 1.0 - 1e-16)
        return tr(mu + sigma * ndtri(v))


@dataclass
class Study:
    path: str
    name: str
    seed: int
    grid_hz: np.ndarray
    size: int
    inputs: list  # (name, Dist) in seatopt's draw order
    cholesky: np.ndarray | None  # over the random inputs
    n_branches: int
    foam_rho_ref: float
    foam_exponent: float
    clamp: bool
    static_strain: np.ndarray
    static_stress: np.ndarray
    table_e: np.ndarray  # pre-strain axis
    table_a: np.ndarray  # amplitude axis
    table: dict  # k, alpha, b, c1, c2 -> (n_e, n_a)
    thickness_m: float
    density: float
    contact_area_m2: float
    plate_mass_kg: float
    max_pre_strain: float | None
    max_deflection_m: float | None
    spectrum: str
    weighting: str
    band_hz: tuple
    raw: dict = field(repr=False)
    panels_per_decade: int = 12

    @classmethod
    def load(cls, path):
        raw, _ = load_study(path)
        fr = raw["frequency"]
        n = fr["points"]
        if fr.get("spacing", "linear") == "log":
            grid = fr["min_hz"] * np.exp(math.log(fr["max_hz"] / fr["min_hz"]) * np.arange(n) / (n - 1))
        else:
            grid = fr["min_hz"] + (fr["max_hz"] - fr["min_hz"]) * np.arange(n) / (n - 1)
        pop = raw["population"]
        inputs = [("body_mass_kg", Dist.parse(pop["body_mass_kg"])),
                  ("seat_load_fraction", Dist.parse(pop["seat_load_fraction"]))]
        for p, br in enumerate(pop["branch"], start=1):
            for key in ("mass_fraction", "frequency_hz", "damping_ratio"):
                inputs.append((f"branch{p}_{key}", Dist.parse(br[key])))
        if any(key.startswith("softening") for key in pop):
            raise SystemExit("[population.softening] is not implemented in this benchmark")
        random_names = [nm for nm, d in inputs if d.random]
        chol = None
        if "correlation" in pop:
            c = pop["correlation"]
            full = np.eye(len(random_names))
            idx = [random_names.index(nm) for nm in c["inputs"]]
            for a, ia in enumerate(idx):
                for b, ib in enumerate(idx):
                    full[ia, ib] = c["matrix"][a][b]
            chol = np.linalg.cholesky(full)
        foam = raw["foam"]
        rows = foam["dynamic"]
        te = np.array(sorted({r["pre_strain"] for r in rows}))
        ta = np.array(sorted({r["strain_amplitude"] for r in rows}))
        keys = {"k": "k_pa", "alpha": "alpha", "b": "b_s_alpha", "c1": "c1_pa", "c2": "c2_pa_s_alpha"}
        table = {k: np.full((len(te), len(ta)), np.nan) for k in keys}
        for r in rows:
            i, j = int(np.searchsorted(te, r["pre_strain"])), int(np.searchsorted(ta, r["strain_amplitude"]))
            for k, rk in keys.items():
                table[k][i, j] = r[rk]
        if any(np.isnan(v).any() for v in table.values()):
            raise SystemExit("the foam table must be a full grid")
        seat = raw["seat"]
        if seat.get("pre_strain", "auto") != "auto" or seat.get("strain_amplitude") != "auto":
            raise SystemExit("this benchmark implements pre_strain = \"auto\" and strain_amplitude = \"auto\" only")
        cons = raw.get("constraints", {})
        ex = raw["excitation"]
        if "rms_ms2" in ex:
            raise SystemExit("excitation rescaling (rms_ms2) is not implemented in this benchmark")
        return cls(
            path=path, name=raw["study"]["name"], seed=int(raw["study"].get("seed", 0)), grid_hz=grid,
            size=int(pop["size"]), inputs=inputs, cholesky=chol, n_branches=len(pop["branch"]),
            foam_rho_ref=float(foam["density_kg_per_m3"]), foam_exponent=float(foam.get("density_exponent", 2.0)),
            clamp=foam.get("outside_table", "error") == "clamp",
            static_strain=np.array(foam["static_curve"]["strain"], float),
            static_stress=np.array(foam["static_curve"]["stress_pa"], float),
            table_e=te, table_a=ta, table=table,
            thickness_m=float(seat["thickness_m"]),
            density=float(seat.get("density_kg_per_m3", foam["density_kg_per_m3"])),
            contact_area_m2=float(seat["contact_area_m2"]), plate_mass_kg=float(seat["plate_mass_kg"]),
            max_pre_strain=cons.get("max_pre_strain"), max_deflection_m=cons.get("max_static_deflection_m"),
            spectrum=ex["spectrum"], weighting=ex.get("weighting", "Wk"),
            band_hz=(float(ex.get("band_min_hz", 0.5)), float(ex.get("band_max_hz", 80.0))), raw=raw,
            panels_per_decade=int(ex.get("panels_per_decade", 12)),
        )

    def excitation(self):
        return Excitation.build(self.spectrum, self.weighting, self.band_hz, self.panels_per_decade)


# --------------------------------------------------------------------------------------------------
# Population
# --------------------------------------------------------------------------------------------------
def sample_population(study: Study, xi: np.ndarray):
    """Occupants from standard normals xi (n x number of random inputs): z = L xi, x = F^-1(Phi(z))."""
    z = xi if study.cholesky is None else xi @ study.cholesky.T
    u = ndtr(z)
    cols, k = {}, 0
    for name, d in study.inputs:
        if d.random:
            cols[name] = d.inverse_cdf(u[:, k])
            k += 1
        else:
            cols[name] = np.full(len(xi), d.a)
    return cols


def n_random(study: Study):
    return sum(d.random for _, d in study.inputs)


# --------------------------------------------------------------------------------------------------
# Evaluation
# --------------------------------------------------------------------------------------------------
INV_PHI = 0.6180339887498949
PEAK_TOLERANCE_HZ = 1e-5  # src/seat.rs PEAK_TOLERANCE_HZ
AMP_TOLERANCE = 1e-6
RELAX_AFTER = 20
MAX_ITERATIONS = 200

OBJECTIVES = ["peak_apparent_mass_kg", "peak_frequency_hz", "peak_transmissibility",
              "peak_transmissibility_frequency_hz", "seat_weighted_rms_ms2", "seat_value", "static_deflection_m"]
OK, INFEASIBLE, FAILED = 0, 1, 2
STATUS_NAMES = np.array(["ok", "infeasible", "failed"], dtype=object)


def rust_float(x):
    """f64 Display as Rust prints it (shortest round trip, no trailing .0)."""
    s = repr(float(x))
    return s[:-2] if s.endswith(".0") else s


class Evaluator:
    """Vectorised seatopt model for one study and its excitation."""

    def __init__(self, study: Study, excitation: Excitation):
        self.s = study
        self.ex = excitation
        self.grid_hz = study.grid_hz
        self.w_grid = TWO_PI * study.grid_hz
        self.w_nodes = TWO_PI * excitation.nodes_hz
        # seatopt's kernel computes w = (i w)^alpha once per alpha and shares it. When the table has one
        # alpha and one b (as here), 1/(1 + b w) and w/(1 + b w) are per-frequency vectors too, and
        # G = k + C1 u + C2 v is real arithmetic on (samples x frequencies) arrays.
        alphas, bs = np.unique(study.table["alpha"]), np.unique(study.table["b"])
        self.common = len(alphas) == 1 and len(bs) == 1
        self.uv = {}
        if self.common:
            a, b = float(alphas[0]), float(bs[0])
            for which, w in (("grid", self.w_grid), ("nodes", self.w_nodes)):
                p = w**a * np.exp(1j * a * math.pi / 2)
                u = 1.0 / (1.0 + b * p)
                v = p * u
                self.uv[which] = (u.real.copy(), u.imag.copy(), v.real.copy(), v.imag.copy())
        self.amp_start = math.sqrt(study.table_a[0] * study.table_a[-1])

    # ---- foam ------------------------------------------------------------------------------------
    def _locate(self, axis, x):
        lo, hi = axis[0], axis[-1]
        outside = (x < lo) | (x > hi)
        xin = np.clip(x, lo, hi) if self.s.clamp else x
        if len(axis) == 1:
            return np.zeros(len(x), int), np.zeros(len(x)), outside
        i = np.clip(np.searchsorted(axis, xin, side="right"), 1, len(axis) - 1) - 1
        return i, (xin - axis[i]) / (axis[i + 1] - axis[i]), outside

    def constants(self, e0, amp, factor):
        """Bilinear (k, alpha, b, C1, C2) at (e0, amp) with the clamp policy, moduli x density factor;
        C2 = b C1 + max(mix(C2 - b C1), 0) as table.rs (keeps C2 >= b C1)."""
        t = self.s.table
        i, u, oe = self._locate(self.s.table_e, e0)
        j, v, oa = self._locate(self.s.table_a, amp)
        i1 = np.minimum(i + 1, len(self.s.table_e) - 1)
        j1 = np.minimum(j + 1, len(self.s.table_a) - 1)
        w00, w01, w10, w11 = (1 - u) * (1 - v), (1 - u) * v, u * (1 - v), u * v

        def mix(a):
            return w00 * a[i, j] + w01 * a[i, j1] + w10 * a[i1, j] + w11 * a[i1, j1]

        k, alpha, b, c1 = mix(t["k"]), mix(t["alpha"]), mix(t["b"]), mix(t["c1"])
        excess = np.maximum(mix(t["c2"] - t["b"] * t["c1"]), 0.0)
        c2 = b * c1 + excess
        return k * factor, alpha, b, c1 * factor, c2 * factor, oe, oa

    def modulus(self, which, k, alpha, b, c1, c2):
        """G(w) = k + (C1 + C2 (iw)^alpha) / (1 + b (iw)^alpha) per sample on the grid or the nodes,
        as (real, imaginary) arrays (n, F)."""
        if self.common:
            u_re, u_im, v_re, v_im = self.uv[which]
            g_re = k[:, None] + c1[:, None] * u_re + c2[:, None] * v_re
            g_im = c1[:, None] * u_im + c2[:, None] * v_im
            return g_re, g_im
        w = self.w_grid if which == "grid" else self.w_nodes
        p = w[None, :] ** alpha[:, None] * np.exp(1j * alpha * math.pi / 2)[:, None]
        g = k[:, None] + (c1[:, None] + c2[:, None] * p) / (1.0 + b[:, None] * p)
        return g.real, g.imag

    # ---- body ------------------------------------------------------------------------------------
    @staticmethod
    def body_h(w, m0, mp, kp, cp):
        """H(w) = m0 + sum_p mp (kp + i w cp) / (kp - mp w^2 + i w cp) on a frequency set w (F,) -> (n, F)."""
        ww = w[None, :]
        h = np.empty((len(m0), len(w)), complex)
        h[:] = m0[:, None]
        for p in range(mp.shape[1]):
            m, k, c = mp[:, p : p + 1], kp[:, p : p + 1], cp[:, p : p + 1]
            iwc = 1j * ww * c
            h += m * (k + iwc) / (k - m * ww * ww + iwc)
        return h

    @staticmethod
    def body_h_at(w, m0, mp, kp, cp):
        """H at one frequency per sample: w (n,) -> (n,)."""
        h = m0.astype(complex)
        for p in range(mp.shape[1]):
            m, k, c = mp[:, p], kp[:, p], cp[:, p]
            iwc = 1j * w * c
            h = h + m * (k + iwc) / (k - m * w * w + iwc)
        return h

    # ---- the sample path -------------------------------------------------------------------------
    def amplitude_starts(self, h, rho, S, plate):
        """Start of each sample's amplitude iteration, as seatopt's DesignContext: the converged
        amplitude of the population's median occupant on that sample's design (NaN: none)."""
        designs = np.stack([h, rho, S, plate], 1)
        uniq, inverse = np.unique(designs, axis=0, return_inverse=True)
        median = {nm: np.full(len(uniq), float(d.inverse_cdf(np.array(0.5)))) for nm, d in self.s.inputs}
        out = self.evaluate(median, uniq[:, 0], uniq[:, 1], uniq[:, 2], uniq[:, 3], amp_start=np.nan)
        return out["strain_amplitude"][inverse.ravel()]

    def evaluate(self, occ: dict, thickness, density, area, plate, want_detail=True, amp_start=None):
        """Evaluate samples given occupant columns (arrays) and per-sample (or scalar) design values.
        Returns a dict of arrays (objectives, operating point, status, flags). `amp_start`: start
        of the amplitude iteration (None: the median occupant's amplitude per design, as seatopt;
        NaN: the table's geometric middle)."""
        s = self.s
        bm = np.asarray(occ["body_mass_kg"], float)
        n = len(bm)
        h = np.broadcast_to(np.asarray(thickness, float), (n,)).copy()
        rho = np.broadcast_to(np.asarray(density, float), (n,)).copy()
        S = np.broadcast_to(np.asarray(area, float), (n,)).copy()
        ms_plate = np.broadcast_to(np.asarray(plate, float), (n,)).copy()
        slf = np.asarray(occ["seat_load_fraction"], float)
        nb = s.n_branches
        phi = np.stack([occ[f"branch{p}_mass_fraction"] for p in range(1, nb + 1)], 1)
        fb = np.stack([occ[f"branch{p}_frequency_hz"] for p in range(1, nb + 1)], 1)
        zb = np.stack([occ[f"branch{p}_damping_ratio"] for p in range(1, nb + 1)], 1)
        seated = slf * bm
        mp = phi * seated[:, None]
        kp = mp * (TWO_PI * fb) ** 2
        cp = 2.0 * zb * np.sqrt(kp * mp)
        m0 = seated * (1.0 - phi.sum(1))

        out = {k: np.full(n, np.nan) for k in OBJECTIVES}
        for k in ("seat_stress_pa", "pre_strain", "strain_amplitude", "k_pa", "alpha", "b_s_alpha", "c1_pa",
                  "c2_pa_s_alpha"):
            out[k] = np.full(n, np.nan)
        out["amplitude_iterations"] = np.zeros(n, np.uint32)
        status = np.full(n, OK, np.int8)
        reason_code = np.zeros(n, np.int8)  # 0 none, 1 body, 2 stress outside curve, 3 not converged, 4 not finite
        out["seated_mass_kg"], out["frame_mass_kg"] = seated, m0
        out["phi_sum"] = phi.sum(1)
        for p in range(nb):
            out[f"branch{p + 1}_mass_kg"] = mp[:, p]

        bad_body = ~(m0 >= 0.0)
        status[bad_body] = FAILED
        reason_code[bad_body] = 1

        load = seated * STANDARD_GRAVITY
        stress = load / S
        out["seat_stress_pa"] = stress
        factor = (rho / s.foam_rho_ref) ** s.foam_exponent
        ref = stress / factor
        inside = (ref >= s.static_stress[0]) & (ref <= s.static_stress[-1])
        e0 = np.where(inside, np.interp(ref, s.static_stress, s.static_strain), np.nan)
        off = ~inside & ~bad_body
        status[off] = INFEASIBLE
        reason_code[off] = 2
        out["pre_strain"] = np.where(bad_body, np.nan, e0)
        out["static_deflection_m"] = np.where(bad_body, np.nan, e0 * h)

        live = np.flatnonzero(status == OK)
        # ---- amplitude "auto": fixed point on the excitation nodes -----------------------------------
        # With C = w^2 h H / S (fixed while the amplitude iterates) and T = 1 / (1 - C/G) = G / (G - C):
        # |1 - T|^2 = |C|^2 / |G - C|^2 and |T|^2 = |G|^2 / |G - C|^2.
        Hn = self.body_h(self.w_nodes, m0[live], mp[live], kp[live], cp[live])  # (L, J)
        Cn = (h[live] / S[live])[:, None] * (self.w_nodes**2)[None, :] * Hn
        del Hn
        c_re, c_im = Cn.real.copy(), Cn.imag.copy()
        c_sq = c_re * c_re + c_im * c_im
        del Cn
        d = self.ex.d
        if amp_start is None:
            start = self.amplitude_starts(h, rho, S, ms_plate)[live]
        else:
            start = np.full(len(live), amp_start)
        amp = np.where(np.isfinite(start) & (start > 0), start, self.amp_start)
        prev_a = np.full(len(live), np.nan)  # the previous iterate and its g, for the secant step
        prev_g = np.full(len(live), np.nan)
        final = np.full(len(live), np.nan)
        iters = np.zeros(len(live), np.uint32)
        fail = np.zeros(len(live), np.int8)
        act = np.arange(len(live))
        for it in range(1, MAX_ITERATIONS + 1):
            gi = live[act]
            full = len(act) == len(live)
            k, al, b, c1, c2, _, _ = self.constants(e0[gi], amp[act], factor[gi])
            g_re, g_im = self.modulus("nodes", k, al, b, c1, c2)
            if full:
                a_re, a_im, a_sq = c_re, c_im, c_sq
            else:
                a_re, a_im, a_sq = c_re[act], c_im[act], c_sq[act]
            g_re -= a_re
            g_im -= a_im
            r = a_sq / (g_re * g_re + g_im * g_im)
            g = np.sqrt(r @ d) / h[gi]
            good = np.isfinite(g) & (g > 0)
            conv = good & (np.abs(g - amp[act]) <= AMP_TOLERANCE * amp[act])
            # The converged amplitude is the last iterate, whose response passed the test (as
            # src/study/amplitude.rs returns it).
            final[act[conv]] = amp[act][conv]
            iters[act[conv]] = it
            fail[act[~good]] = 4
            # Secant on h = g - a through the last two iterates (src/study/amplitude.rs), the plain
            # step when the secant is unusable; damped steps from RELAX_AFTER on.
            a1, h1 = amp[act], g - amp[act]
            a0, h0 = prev_a[act], prev_g[act] - prev_a[act]
            with np.errstate(divide="ignore", invalid="ignore"):
                sec = a1 - h1 / ((h1 - h0) / (a1 - a0))
            usable = np.isfinite(sec) & (sec > 0) & (np.abs(sec - a1) <= 10.0 * np.abs(h1))
            nxt = np.where(usable, sec, g) if it < RELAX_AFTER else 0.5 * (amp[act] + g)
            prev_a[act], prev_g[act] = a1, g
            keep = good & ~conv
            amp[act[keep]] = nxt[keep]
            act = act[keep]
            if len(act) == 0:
                break
        fail[act] = 3
        out["_last_amp"] = np.full(n, np.nan)
        out["_last_amp"][live[act]] = amp[act]
        notconv = fail != 0
        status[live[notconv]] = FAILED
        reason_code[live[notconv]] = fail[notconv]
        iters_all = np.zeros(n, np.uint32)
        iters_all[live] = iters
        out["amplitude_iterations"] = iters_all

        sel = ~notconv
        live = live[sel]
        c_re, c_im, final = c_re[sel], c_im[sel], final[sel]
        k, al, b, c1, c2, oe, oa = self.constants(e0[live], final, factor[live])
        for key, v in (("strain_amplitude", final), ("k_pa", k), ("alpha", al), ("b_s_alpha", b),
                       ("c1_pa", c1), ("c2_pa_s_alpha", c2)):
            out[key][live] = v
        clamp_e = np.zeros(n, bool)
        clamp_a = np.zeros(n, bool)
        clamp_e[live], clamp_a[live] = oe, oa

        # ---- SEAT on the excitation nodes -----------------------------------------------------------
        g_re, g_im = self.modulus("nodes", k, al, b, c1, c2)
        t_sq = g_re * g_re + g_im * g_im
        g_re -= c_re
        g_im -= c_im
        t_sq /= g_re * g_re + g_im * g_im  # |T|^2 = |G|^2 / |G - C|^2
        aws = np.sqrt(t_sq @ self.ex.q)
        out["seat_weighted_rms_ms2"][live] = aws
        out["seat_value"][live] = aws / self.ex.floor_weighted_rms
        del c_re, c_im, c_sq, g_re, g_im, t_sq

        # ---- M and T on the study grid, peaks --------------------------------------------------------
        m0l, mpl, kpl, cpl = m0[live], mp[live], kp[live], cp[live]
        hl, Sl, msl = h[live], S[live], ms_plate[live]
        Hg = self.body_h(self.w_grid, m0l, mpl, kpl, cpl)
        g_re, g_im = self.modulus("grid", k, al, b, c1, c2)
        G = g_re + 1j * g_im
        T = G / (G - (hl / Sl)[:, None] * (self.w_grid**2)[None, :] * Hg)
        M = msl[:, None] + Hg * T
        m_abs = np.abs(M)
        t_abs = np.abs(T)
        del Hg, G, T, M

        def exact(f_hz):
            w = TWO_PI * f_hz
            H = self.body_h_at(w, m0l, mpl, kpl, cpl)
            p = w**al * np.exp(1j * al * math.pi / 2)
            Gx = k + (c1 + c2 * p) / (1.0 + b * p)
            Tx = 1.0 / (1.0 - w * w * hl * H / (Sl * Gx))
            return np.abs(msl + H * Tx), np.abs(Tx)

        (fm, vm), (ft, vt) = self.refine_peaks(m_abs, t_abs, exact)
        out["peak_apparent_mass_kg"][live], out["peak_frequency_hz"][live] = vm, fm
        out["peak_transmissibility"][live], out["peak_transmissibility_frequency_hz"][live] = vt, ft

        nonfinite = np.zeros(n, bool)
        nonfinite[live] = ~(np.isfinite(vm) & np.isfinite(fm) & np.isfinite(vt) & np.isfinite(ft))
        status[nonfinite] = FAILED
        reason_code[nonfinite] = 5

        # ---- constraints ---------------------------------------------------------------------------
        ok = status == OK
        viol_e = np.zeros(n, bool)
        viol_d = np.zeros(n, bool)
        if s.max_pre_strain is not None:
            viol_e = ok & (e0 > s.max_pre_strain)
        if s.max_deflection_m is not None:
            viol_d = ok & (e0 * h > s.max_deflection_m)
        status[viol_e | viol_d] = INFEASIBLE
        out.update(status=status, reason_code=reason_code, viol_e=viol_e, viol_d=viol_d, clamp_e=clamp_e,
                   clamp_a=clamp_a, e0=e0, thickness=h, density=rho, area=S, plate=ms_plate, factor=factor)
        return out

    @staticmethod
    def golden(lo, hi, f_of):
        """Vectorised golden-section maximum of f_of (frequency array -> value array) on [lo, hi]
        per row, to PEAK_TOLERANCE_HZ."""
        x1 = hi - INV_PHI * (hi - lo)
        x2 = lo + INV_PHI * (hi - lo)
        f1, f2 = f_of(x1), f_of(x2)
        while True:
            act = hi - lo > PEAK_TOLERANCE_HZ
            if not act.any():
                break
            up = act & (f1 < f2)  # maximum in [x1, hi]
            down = act & ~(f1 < f2)  # maximum in [lo, x2]
            lo = np.where(up, x1, lo)
            hi = np.where(down, x2, hi)
            nx1 = np.where(up, x2, np.where(down, hi - INV_PHI * (hi - lo), x1))
            nx2 = np.where(up, lo + INV_PHI * (hi - lo), np.where(down, x1, x2))
            nf1 = np.where(up, f2, f1)
            nf2 = np.where(down, f1, f2)
            fp = f_of(np.where(up, nx2, nx1))
            x1, x2 = nx1, nx2
            f1 = np.where(down, fp, nf1)
            f2 = np.where(up, fp, nf2)
        take1 = f1 >= f2
        return np.where(take1, x1, x2), np.where(take1, f1, f2)

    def refine_peaks(self, m_abs, t_abs, exact):
        """Peaks of the exact |M| and |T| to PEAK_TOLERANCE_HZ around each row's grid maximum, as
        src/seat.rs refine_from_parabola brackets them: a narrow bracket (a tenth of the grid
        spacing) around the vertex of the parabola through the grid maximum and its neighbours,
        the full bracket between the neighbours where the maximum lands on a narrow edge (or the
        grid maximum is at the grid's end); the grid value is kept if it is not beaten. The search
        in each bracket is golden section, in lockstep over the rows (numpy's natural form; seatopt
        uses Brent's method per sample)."""
        f = self.grid_hz
        n_pts = len(f)
        res = []
        for which, vals in ((0, m_abs), (1, t_abs)):
            i = np.argmax(vals, axis=1)
            rows = np.arange(len(i))
            vgrid = vals[rows, i]
            x0, x1, x2 = f[np.maximum(i - 1, 0)], f[i], f[np.minimum(i + 1, n_pts - 1)]
            # Parabola through the squared values (as seatopt).
            y0 = vals[rows, np.maximum(i - 1, 0)] ** 2
            y1 = vgrid**2
            y2 = vals[rows, np.minimum(i + 1, n_pts - 1)] ** 2
            with np.errstate(divide="ignore", invalid="ignore"):
                den = (x0 - x1) * (x0 - x2) * (x1 - x2)
                pa = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
                pb = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / den
                vertex = np.clip(-pb / (2.0 * pa), x0, x2)
            interior = (i > 0) & (i < n_pts - 1) & (pa < 0)
            vertex = np.where(interior, vertex, x1)
            half = 0.05 * np.minimum(x1 - x0, x2 - x1)
            lo, hi = np.maximum(vertex - half, x0), np.minimum(vertex + half, x2)
            f_of = lambda x: exact(x)[which]  # noqa: E731
            x, v = self.golden(lo, hi, f_of)
            edge = ((np.abs(x - lo) <= 2 * PEAK_TOLERANCE_HZ) & (lo != x0)) | (
                (np.abs(x - hi) <= 2 * PEAK_TOLERANCE_HZ) & (hi != x2))
            full = ~interior | edge | (v < vgrid)
            if full.any():
                xf, vf = self.golden(x0, x2, f_of)
                x, v = np.where(full, xf, x), np.where(full, vf, v)
            beat = v >= vgrid
            res.append((np.where(beat, x, f[i]), np.where(beat, v, vgrid)))
        return res


# --------------------------------------------------------------------------------------------------
# Reasons, Parquet, statistics
# --------------------------------------------------------------------------------------------------
def reasons(out, study: Study):
    """Per-sample reason strings in seatopt's wording (None where seatopt writes none)."""
    n = len(out["status"])
    r = [None] * n
    s = study
    for i in np.flatnonzero(out["reason_code"] != 0):
        c = out["reason_code"][i]
        if c == 1:
            total = out["phi_sum"][i]
            r[i] = f"body: branch mass fractions sum to {total:.4f} >= 1"
        elif c == 2:
            f = out["factor"][i]
            r[i] = (f"stress {rust_float(out['seat_stress_pa'][i])} Pa is outside the static curve "
                    f"({rust_float(s.static_stress[0] * f)} .. {rust_float(s.static_stress[-1] * f)} Pa)")
        elif c == 3:
            r[i] = f"the amplitude iteration did not converge in {MAX_ITERATIONS} steps"
        elif c == 4:
            r[i] = "the r.m.s. strain is not finite"
        else:
            r[i] = "non-finite response"
    for i in np.flatnonzero(out["clamp_e"] | out["clamp_a"]):
        parts = []
        if out["clamp_e"][i]:
            e = out["e0"][i]
            parts.append(f"pre_strain {rust_float(e)} clamped to table edge "
                         f"{rust_float(np.clip(e, s.table_e[0], s.table_e[-1]))}")
        if out["clamp_a"][i]:
            a = out["strain_amplitude"][i]
            parts.append(f"strain_amplitude {rust_float(a)} clamped to table edge "
                         f"{rust_float(np.clip(a, s.table_a[0], s.table_a[-1]))}")
        r[i] = "clamped: " + "; ".join(parts)
    for i in np.flatnonzero(out["viol_e"] | out["viol_d"]):
        parts = []
        if out["viol_e"][i]:
            parts.append(f"pre_strain {out['e0'][i]:.4f} > max_pre_strain {rust_float(s.max_pre_strain)}")
        if out["viol_d"][i]:
            parts.append(f"static deflection {out['e0'][i] * out['thickness'][i]:.4f} m > "
                         f"max_static_deflection_m {rust_float(s.max_deflection_m)}")
        r[i] = "; ".join(parts)
    return r


def sample_table(design_id, first_id, occ, out, study):
    n = len(out["status"])
    cols = {
        "design_id": pa.array(np.full(n, design_id, np.uint64)),
        "sample_id": pa.array(np.arange(first_id, first_id + n, dtype=np.uint64)),
        "thickness_m": out["thickness"], "density_kg_per_m3": out["density"], "contact_area_m2": out["area"],
        "plate_mass_kg": out["plate"], "excitation_rms_ms2": np.full(n, np.nan),
        "body_mass_kg": occ["body_mass_kg"], "seat_load_fraction": occ["seat_load_fraction"],
        "seated_mass_kg": out["seated_mass_kg"], "frame_mass_kg": out["frame_mass_kg"],
    }
    for p in range(1, study.n_branches + 1):
        cols[f"branch{p}_mass_fraction"] = occ[f"branch{p}_mass_fraction"]
        cols[f"branch{p}_mass_kg"] = out[f"branch{p}_mass_kg"]
        cols[f"branch{p}_frequency_hz"] = occ[f"branch{p}_frequency_hz"]
        cols[f"branch{p}_damping_ratio"] = occ[f"branch{p}_damping_ratio"]
    cols["frequency_factor"] = np.ones(n)
    for k in ("seat_stress_pa", "pre_strain", "strain_amplitude"):
        cols[k] = out[k]
    cols["amplitude_iterations"] = pa.array(out["amplitude_iterations"], pa.uint32())
    for k in ("k_pa", "alpha", "b_s_alpha", "c1_pa", "c2_pa_s_alpha"):
        cols[k] = out[k]
    for k in OBJECTIVES:
        cols[k] = out[k]
    cols["status"] = pa.array(STATUS_NAMES[out["status"]].tolist(), pa.string())
    cols["reason"] = pa.array(reasons(out, study), pa.string())
    return pa.table({k: (v if isinstance(v, pa.Array) else pa.array(np.asarray(v))) for k, v in cols.items()})


def nearest_rank(sorted_finite, p):
    """seatopt's quantile rank: ceil(p n), clamped to [1, n] (its DDSketch returns the value of that
    rank to 1e-4 relative; here it is exact)."""
    n = len(sorted_finite)
    if n == 0:
        return math.nan
    rank = min(max(int(math.ceil(p * n)), 1), n)
    return float(sorted_finite[rank - 1])


def statistics(values):
    v = np.sort(values[np.isfinite(values)])
    n = len(v)
    return {
        "mean": float(v.mean()) if n else math.nan,
        "sd": float(v.std(ddof=1)) if n > 1 else math.nan,
        "p5": nearest_rank(v, 0.05), "p50": nearest_rank(v, 0.5), "p95": nearest_rank(v, 0.95),
        "max": float(v[-1]) if n else math.nan,
    }


def top_reason(status, reason_list):
    counts = {}
    for st, r in zip(status, reason_list):
        if st != OK and r:
            key = r
            for ci, ch in enumerate(r):
                if ch.isdigit():
                    key = r[:ci]
                    break
            key = key.strip()
            counts[key] = counts.get(key, 0) + 1
    if not counts:
        return None
    best = max(sorted(counts), key=lambda k: counts[k])
    return f"{best} ({counts[best]} samples)"


def design_row(design_id, study, objectives, status, reason_list):
    n = len(status)
    row = {"design_id": design_id, "design": f"design {design_id}", "thickness_m": study.thickness_m,
           "density_kg_per_m3": study.density, "contact_area_m2": study.contact_area_m2,
           "plate_mass_kg": study.plate_mass_kg, "excitation_rms_ms2": math.nan, "samples": n,
           "feasible": int((status == OK).sum()), "failed": int((status == FAILED).sum())}
    row["feasible_share"] = row["feasible"] / n if n else math.nan
    for k in OBJECTIVES:
        for sk, sv in statistics(objectives[k]).items():
            row[f"{k}_{sk}"] = sv
    row["top_reason"] = top_reason(status, reason_list)
    return row


# --------------------------------------------------------------------------------------------------
# Self-checks of the ISO parts (cheap; run every time)
# --------------------------------------------------------------------------------------------------
def self_check(ex: Excitation):
    # ISO 8041-1 Annex B design goals at exact band centres (model.md section 5).
    for f, want in ((1.0, 0.4825), (10**0.6, 0.9648), (10**0.8, 1.054), (10**1.2, 0.7743)):
        got = abs(weighting_response("Wk", f))
        assert abs(got - want) < 6e-4 * want, (f, got, want)
    # EM6: 1.65 m/s^2 unweighted r.m.s. over 0.89-17.78 Hz (printed value, within 1 %).
    nodes, w = integration_grid(0.89, 17.78, seat_test_breakpoints("EM6"))
    rms = math.sqrt((w * seat_test_psd("EM6", nodes)).sum())
    assert abs(rms - 1.65) < 0.0165, rms
    assert np.all(np.diff(ex.nodes_hz) > 0)


# --------------------------------------------------------------------------------------------------
# main
# --------------------------------------------------------------------------------------------------
COMPARED = [("peak_apparent_mass_kg", "p50"), ("peak_apparent_mass_kg", "p95"), ("peak_apparent_mass_kg", "mean"),
            ("peak_frequency_hz", "p50"), ("peak_transmissibility", "p50"), ("seat_value", "p50"),
            ("seat_value", "p95"), ("seat_value", "mean"), ("seat_weighted_rms_ms2", "p50"),
            ("static_deflection_m", "p50")]


def bootstrap_se(values, stat, size, reps=400, seed=1):
    """Standard error of `stat` over samples of `size` drawn from this run's values (bootstrap)."""
    v = values[np.isfinite(values)]
    rng = np.random.default_rng(seed)
    draws = np.sort(v[rng.integers(0, len(v), size=(reps, size))], axis=1)
    if stat == "mean":
        est = draws.mean(1)
    else:
        p = {"p5": 0.05, "p50": 0.5, "p95": 0.95}[stat]
        est = draws[:, min(max(int(math.ceil(p * size)), 1), size) - 1]
    return float(est.std(ddof=1))


def compare(row, objectives, feasible_share, ref_path):
    ref = pq.read_table(ref_path).to_pylist()[0]
    n_ref = ref["samples"]
    print(f"\ncomparison with seatopt ({os.path.relpath(ref_path, REPO)}, N = {n_ref}); different random streams,")
    print("so these are two independent samples of the same population: compare statistics, not samples.")
    print("sigma = standard error of the difference: sqrt(se(n_ref)^2 + se(n)^2), se(m) by bootstrap resamples of")
    print("size m from this run's samples")
    n = row["samples"]
    print(f"{'statistic':42s} {'numpy':>12s} {'seatopt':>12s} {'diff %':>8s} {'diff/sigma':>10s}")
    for q, st in COMPARED:
        a, b = row[f"{q}_{st}"], ref[f"{q}_{st}"]
        se = math.hypot(bootstrap_se(objectives[q], st, n_ref), bootstrap_se(objectives[q], st, min(n, 20000), 100)
                        * math.sqrt(min(n, 20000) / n))
        print(f"{q + ' ' + st:42s} {a:12.6g} {b:12.6g} {100 * (a - b) / b:8.2f} {(a - b) / se if se else 0:10.2f}")
    fs_ref = ref["feasible_share"]
    se = math.sqrt(fs_ref * (1 - fs_ref) * (1 / n + 1 / n_ref))
    print(f"{'feasible share':42s} {feasible_share:12.6g} {fs_ref:12.6g} "
          f"{100 * (feasible_share - fs_ref) / fs_ref:8.2f} {(feasible_share - fs_ref) / se:10.2f}")


# --replay --strict: the largest relative difference a column may show (peak frequencies: both
# sides stop within 1e-5 Hz of the peak; everything else is the same arithmetic).
REPLAY_TOLERANCE = {"peak_frequency_hz": 1e-5, "peak_transmissibility_frequency_hz": 1e-5}
REPLAY_DEFAULT_TOLERANCE = 1e-9


def replay(study, ex, path):
    """Model check: evaluate seatopt's own occupants and compare sample by sample. Returns whether
    every column is within REPLAY_TOLERANCE and iterations, status and reasons are all equal."""
    t = pq.read_table(path)
    cols = {c: t.column(c).to_numpy(zero_copy_only=False) for c in t.schema.names}
    occ = {nm: cols[nm] for nm, _ in study.inputs}
    ev = Evaluator(study, ex)
    t0 = time.perf_counter()
    out = ev.evaluate(occ, cols["thickness_m"], cols["density_kg_per_m3"], cols["contact_area_m2"],
                      cols["plate_mass_kg"])
    dt = time.perf_counter() - t0
    print(f"replayed {len(occ['body_mass_kg'])} seatopt occupants from {path} in {dt:.2f} s")
    print(f"{'column':36s} {'max |rel diff|':>15s} {'median':>10s}")
    ok = True
    for k in ["pre_strain", "strain_amplitude", "k_pa", "c1_pa", "c2_pa_s_alpha"] + OBJECTIVES:
        a, b = out[k], cols[k]
        m = np.isfinite(a) & np.isfinite(b)
        rel = np.abs(a[m] - b[m]) / np.maximum(np.abs(b[m]), 1e-300)
        worst = rel.max() if rel.size else 0.0
        within = worst <= REPLAY_TOLERANCE.get(k, REPLAY_DEFAULT_TOLERANCE) and np.array_equal(
            np.isfinite(a), np.isfinite(b))
        ok &= bool(within)
        print(f"{k:36s} {worst:15.3e} {np.median(rel) if rel.size else 0.0:10.2e}" + ("" if within else "  DIFFERS"))
    it = out["amplitude_iterations"].astype(int) - cols["amplitude_iterations"].astype(int)
    print(f"amplitude iterations equal in {np.mean(it == 0) * 100:.1f} % of samples")
    st = STATUS_NAMES[out["status"]]
    print(f"status equal in {np.mean(st == cols['status']) * 100:.2f} % of samples")
    rs = reasons(out, study)
    same = np.mean([a == b for a, b in zip(rs, cols["reason"])])
    print(f"reason text equal in {same * 100:.2f} % of samples")
    return ok and bool(np.all(it == 0)) and bool(np.all(st == cols["status"])) and same == 1.0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("size", nargs="?", type=int, default=100_000, help="population size N (default 100000)")
    ap.add_argument("--study", default=os.path.join(REPO, "studies", "population.toml"))
    ap.add_argument("--out", default=None, help="output folder (default /tmp/seatopt-bench/montecarlo_numpy_N)")
    ap.add_argument("--chunk", type=int, default=4096, help="samples per vectorised block")
    ap.add_argument("--seed", type=int, default=None, help="numpy seed (default: the study's seed)")
    ap.add_argument("--compare", default=os.path.join(REPO, "results", "population", "designs.parquet"),
                    help="seatopt's designs.parquet to compare with ('' to skip)")
    ap.add_argument("--no-samples", action="store_true", help="do not write samples.parquet")
    ap.add_argument("--replay", default=None, help="evaluate the occupants of a seatopt samples.parquet instead")
    ap.add_argument("--strict", action="store_true",
                    help="with --replay: exit 1 unless every sample agrees with seatopt's (REPLAY_TOLERANCE)")
    args = ap.parse_args(argv)

    t_start = time.perf_counter()
    study = Study.load(args.study)
    ex = study.excitation()
    self_check(ex)
    if args.replay:
        ok = replay(study, ex, args.replay)
        if args.strict and not ok:
            raise SystemExit("--replay --strict: the peer and seatopt disagree (above)")
        return
    n_total = args.size
    out_dir = args.out or f"/tmp/seatopt-bench/montecarlo_numpy_{n_total}"
    os.makedirs(out_dir, exist_ok=True)
    ev = Evaluator(study, ex)
    rng = np.random.default_rng(study.seed if args.seed is None else args.seed)
    k_rand = n_random(study)

    writer = None
    objectives = {k: [] for k in OBJECTIVES}
    statuses, reason_all, iterations_all = [], [], []
    t_eval = t_write = 0.0
    for start in range(0, n_total, args.chunk):
        m = min(args.chunk, n_total - start)
        t0 = time.perf_counter()
        occ = sample_population(study, rng.standard_normal((m, k_rand)))
        out = ev.evaluate(occ, study.thickness_m, study.density, study.contact_area_m2, study.plate_mass_kg)
        t1 = time.perf_counter()
        table = sample_table(0, start, occ, out, study)
        if not args.no_samples:
            if writer is None:
                # seatopt's layout: sampled (varying) float columns uncompressed and without a
                # dictionary, everything else zstd (src/output/parquet.rs, encode_parquet).
                varying = {
                    f.name for f in table.schema
                    if pa.types.is_floating(f.type) and len(set(table.column(f.name).to_numpy().tolist())) > 1
                }
                codecs = {f.name: ("none" if f.name in varying else "zstd") for f in table.schema}
                dictionary = [f.name for f in table.schema if not pa.types.is_floating(f.type)]
                writer = pq.ParquetWriter(os.path.join(out_dir, "samples.parquet"), table.schema,
                                          compression=codecs, use_dictionary=dictionary)
            writer.write_table(table)
        t_write += time.perf_counter() - t1
        t_eval += t1 - t0
        for k in OBJECTIVES:
            objectives[k].append(out[k])
        statuses.append(out["status"])
        iterations_all.append(out["amplitude_iterations"])
        reason_all.extend(table.column("reason").to_pylist())
    if writer is not None:
        writer.close()
    objectives = {k: np.concatenate(v) for k, v in objectives.items()}
    status = np.concatenate(statuses)
    iterations = np.concatenate(iterations_all)
    t2 = time.perf_counter()
    row = design_row(0, study, objectives, status, reason_all)
    pq.write_table(pa.Table.from_pylist([row]), os.path.join(out_dir, "designs.parquet"), compression="zstd")
    seconds = time.perf_counter() - t_start
    t_stats = time.perf_counter() - t2

    print(f"numpy {np.__version__}, scipy, pyarrow {pa.__version__}; study {os.path.relpath(args.study, REPO)}, "
          f"{len(study.grid_hz)} frequencies {study.grid_hz[0]:g}-{study.grid_hz[-1]:g} Hz, "
          f"{len(ex.nodes_hz)} quadrature nodes, chunk {args.chunk}")
    print(f"samples       {n_total}")
    print(f"seconds       {seconds:.3f}   (evaluate {t_eval:.3f}, reasons+parquet {t_write:.3f}, "
          f"statistics {t_stats:.3f}, rest {seconds - t_eval - t_write - t_stats:.3f})")
    print(f"samples/s     {n_total / seconds:.1f}   (with imports: {time.perf_counter() - T_PROCESS:.3f} s)")
    fs = row["feasible_share"]
    print(f"feasible      {row['feasible']} ({100 * fs:.2f} %), failed {row['failed']}, top reason: {row['top_reason']}")
    print(f"peak apparent mass  p50 {row['peak_apparent_mass_kg_p50']:.3f} kg   p95 {row['peak_apparent_mass_kg_p95']:.3f} kg"
          f"   (at p50 {row['peak_frequency_hz_p50']:.4f} Hz)")
    print(f"SEAT (EM6, {study.weighting})   p50 {row['seat_value_p50']:.5f}      p95 {row['seat_value_p95']:.5f}"
          f"   (a_wP = {ex.floor_weighted_rms:.5f} m/s^2)")
    print(f"amplitude iterations  median {np.median(iterations):.0f}, max {iterations.max()}")
    print(f"written: {out_dir}/designs.parquet" + ("" if args.no_samples else f", {out_dir}/samples.parquet"))
    if args.compare and os.path.exists(args.compare):
        compare(row, objectives, fs, args.compare)


if __name__ == "__main__":
    main(sys.argv[1:])
