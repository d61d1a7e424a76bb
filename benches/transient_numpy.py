#!/usr/bin/env python3
"""The work of benches/transient.rs (group transient_em6_300s_2khz) in numpy: the two-branch paper
occupant on the nonlinear (or linear) foam cushion under the 5-minute EM6 multisine at 2 kHz, the
scheme of src/seat/transient.rs step() line by line:

- Newmark average acceleration (beta = 1/4, gamma = 1/2), the branches condensed onto the frame DOF
  u0, the floor acceleration linear between samples (substeps);
- the foam's Maxwell modes updated exactly for a strain linear over the step (ModeStepper in
  src/foam/modes.rs: E = exp(-dt/tau), r = g (-expm1(-x)/x), q <- E q + r d_eps):
  sigma_Z(eps_{n+1}) = K_inst eps_{n+1} + history, history = sum E q - (sum r) eps_n;
- nonlinear cushion: sigma = max(0, sigma0 + [C(eps0+eps) - C(eps0) - C'(eps0) eps] + sigma_Z), C
  the monotone cubic Hermite interpolant of the static curve (Fritsch-Carlson slopes in the
  Fritsch-Butland form, three-point limited end slopes: src/foam/smooth_curve.rs), solved by the
  safeguarded Newton of solve_monotone (from the Taylor extrapolation of the last step; bracket,
  bisection; converged when the Newton step is below 1e-12 h);
- linear cushion: the condensed equation solved directly.

It reads target/transient_peer_input.json (+ the floor and the Rust output as raw little-endian f64)
written by `cargo bench --bench transient`, checks that it computes the same seat acceleration as
seatopt, and prints time steps per second.

How it is vectorised: the time loop is a Python loop (each step depends on the previous one and on
a scalar Newton solve, so it cannot be vectorised over time); each step updates the foam's modes as
numpy arrays (q = e*q + r*d, history = e.q), the per-step constants (Newmark coefficients, the
condensed stiffness, the mode decays and gains) are computed once, and the two body branches and
the scalar Newton iteration are plain Python floats (faster than 2-element numpy arrays). Because
pure-Python stepping is slow, the peer times a prefix of the record (--steps, default 60 000 time
steps = 30 s of the 300 s record) and reports steps/s over it; --steps 0 runs the whole record.

--numba adds an extra peer, clearly labelled: the same step compiled with numba's @njit (the whole
time loop compiled), if numba is importable.
"""
import argparse
import bisect
import json
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


# ----------------------------------------------------------------------------------------------
# The smooth static curve (src/foam/smooth_curve.rs), same operations in the same order
# ----------------------------------------------------------------------------------------------

def end_slope(h0, h1, s0, s1):
    d = ((2.0 * h0 + h1) * s0 - h0 * s1) / (h0 + h1)
    if d * s0 <= 0.0:
        return 0.0
    if s0 * s1 <= 0.0 and abs(d) > 3.0 * abs(s0):
        return 3.0 * s0
    return d


def smooth_curve(strain, stress, density_factor):
    stress = [s * density_factor for s in stress]
    n = len(strain)
    secant = [(stress[i + 1] - stress[i]) / (strain[i + 1] - strain[i]) for i in range(n - 1)]
    slope = [0.0] * n
    if n == 2:
        slope = [secant[0]] * 2
    else:
        for i in range(1, n - 1):
            a, b = secant[i - 1], secant[i]
            if a * b > 0.0:
                h0, h1 = strain[i] - strain[i - 1], strain[i + 1] - strain[i]
                w0, w1 = 2.0 * h1 + h0, h1 + 2.0 * h0
                slope[i] = (w0 + w1) / (w0 / a + w1 / b)
        slope[0] = end_slope(strain[1] - strain[0], strain[2] - strain[1], secant[0], secant[1])
        slope[n - 1] = end_slope(strain[n - 1] - strain[n - 2], strain[n - 2] - strain[n - 3], secant[n - 2], secant[n - 3])
    return list(strain), stress, slope


def make_stress_and_slope(curve):
    xs, ys, ms = curve
    n = len(xs)
    x_first, x_last = xs[0], xs[n - 1]
    bisect_right = bisect.bisect_right

    def stress_and_slope(e):
        if e <= x_first:
            return ys[0] + ms[0] * (e - x_first), ms[0]
        if e >= x_last:
            return ys[n - 1] + ms[n - 1] * (e - x_last), ms[n - 1]
        i = bisect_right(xs, e) - 1  # partition_point(|x| x <= e) - 1
        h = xs[i + 1] - xs[i]
        t = (e - xs[i]) / h
        y0, y1 = ys[i], ys[i + 1]
        m0, m1 = ms[i] * h, ms[i + 1] * h
        t2 = t * t
        t3 = t2 * t
        value = (2.0 * t3 - 3.0 * t2 + 1.0) * y0 + (t3 - 2.0 * t2 + t) * m0 + (-2.0 * t3 + 3.0 * t2) * y1 + (t3 - t2) * m1
        derivative = ((6.0 * t2 - 6.0 * t) * y0 + (3.0 * t2 - 4.0 * t + 1.0) * m0 + (-6.0 * t2 + 6.0 * t) * y1
                      + (3.0 * t2 - 2.0 * t) * m1) / h
        return value, derivative

    return stress_and_slope


# ----------------------------------------------------------------------------------------------
# Inputs
# ----------------------------------------------------------------------------------------------

def load(path):
    with open(path) as f:
        spec = json.load(f)
    base = os.path.dirname(path)
    floor = np.fromfile(os.path.join(base, spec["floor_bin"]), dtype="<f8")
    assert floor.size == spec["floor_samples"], (floor.size, spec["floor_samples"])
    return spec, floor


LANES = 4  # src/foam/modes.rs: the modes in groups of 4 (padding modes: decay 0, gain 0)


def mode_stepper(spec, dt):
    """ModeSeries::stepper(dt) (src/foam/modes.rs): E = exp(-x), r = g (-expm1(-x)/x), x = dt/tau,
    K_inst = spring + sum r; the arrays padded to a multiple of LANES."""
    spring = spec["modes"]["spring_pa"]
    modes = spec["modes"]["modes"]
    n = len(modes)
    padded = -(-n // LANES) * LANES
    decay, gain = [0.0] * padded, [0.0] * padded
    for i, m in enumerate(modes):
        x = dt / m["tau_s"]
        decay[i] = math.exp(-x)
        gain[i] = m["weight_pa"] * (1.0 if x < 1e-300 else -math.expm1(-x) / x)
    gain_sum = 0.0
    for g in gain:
        gain_sum += g
    instant = spring + gain_sum
    return spring, instant, gain_sum, np.array(decay), np.array(gain)


# ----------------------------------------------------------------------------------------------
# The numpy peer: Python time loop, numpy over the modes
# ----------------------------------------------------------------------------------------------

def simulate_numpy(spec, floor, samples, nonlinear):
    dt = spec["dt_s"]
    substeps = spec["substeps"]
    m0 = spec["body"]["m0_kg"]
    br = spec["body"]["branches"]
    cu = spec["cushion"]
    s, h, sigma0, e0 = cu["contact_area_m2"], cu["thickness_m"], cu["seat_stress_pa"], cu["pre_strain"]
    sc = cu["static_curve"]
    curve = make_stress_and_slope(smooth_curve(sc["strain"], sc["stress_pa"], sc["density_factor"]))
    c_rest, slope_rest = curve(e0)
    spring, k_inst, gain_sum, decay, gain = mode_stepper(spec, dt)
    big_a, big_b = 4.0 / (dt * dt), 2.0 / dt
    # Per-branch constants (fixed dt): kappa, d, and the condensed stiffness lin (same order as Rust).
    mk = [(b["m_kg"], b["k_n_per_m"], b["c_n_s_per_m"]) for b in br]
    # BranchState: kappa = k + c*2/dt, inv_d = 1/(m*4/dt^2 + kappa) (the same expressions as Rust).
    kap = [k + c * 2.0 / dt for (m, k, c) in mk]
    inv = [1.0 / (m * 4.0 / (dt * dt) + kp) for (m, k, c), kp in zip(mk, kap)]
    lin = m0 * big_a
    for kp, iv in zip(kap, inv):
        lin -= kp * (kp * iv - 1.0)
    if len(mk) != 2:
        raise SystemExit("this peer is written for two branches (the paper occupant)")
    (m1, k1, c1), (m2, k2, c2) = mk
    kap1, kap2 = kap
    d1, d2 = inv
    tol = 1e-12 * h
    inf = math.inf
    isfinite = math.isfinite

    out = np.empty(samples)
    # State.
    u0 = v0 = 0.0
    ub1 = vb1 = ub2 = vb2 = 0.0
    q = np.zeros(decay.size)
    strain = 0.0
    history = 0.0
    newton = 0
    lost = 0
    a_first = float(floor[0])
    a0 = -a_first
    ab1 = ab2 = -a_first
    out[0] = a0 + a_first
    frm = a_first
    fl = floor[:samples].tolist()
    dot = np.dot

    for i in range(1, samples):
        nxt = fl[i]
        for j in range(1, substeps + 1):
            a_s = frm + (nxt - frm) * j / substeps
            # Predictors.
            hat_a0 = -big_a * (u0 + dt * v0) - a0
            hat_v0 = -big_b * u0 - v0
            constant = m0 * (hat_a0 + a_s)
            ha1 = -big_a * (ub1 + dt * vb1) - ab1
            hv1 = -big_b * ub1 - vb1
            beta1 = (-m1 * (ha1 + a_s) - c1 * (hv1 - hat_v0)) * d1
            constant -= kap1 * beta1 + c1 * (hv1 - hat_v0)
            ha2 = -big_a * (ub2 + dt * vb2) - ab2
            hv2 = -big_b * ub2 - vb2
            beta2 = (-m2 * (ha2 + a_s) - c2 * (hv2 - hat_v0)) * d2
            constant -= kap2 * beta2 + c2 * (hv2 - hat_v0)
            if not nonlinear:
                u = -(constant - s * history) / (lin + s * k_inst / h)
                contact = sigma0 + k_inst * (-u / h) + history >= 0.0
            else:
                # solve_monotone(residual, guess, h), guess = the Taylor extrapolation of the last step
                x = u0 + dt * v0 + 0.5 * dt * dt * a0
                it = 0
                lo, hi = -inf, inf
                while True:
                    eps = -x / h
                    cv, sl = curve(e0 + eps)
                    sigma = sigma0 + (cv - c_rest - slope_rest * eps) + k_inst * eps + history
                    if sigma > 0.0:
                        r = lin * x + constant - s * (sigma - sigma0)
                        dr = lin + s * (sl - slope_rest + k_inst) / h
                        contact = True
                    else:
                        r = lin * x + constant + s * sigma0
                        dr = lin
                        contact = False
                    it += 1
                    if r == 0.0:
                        u = x
                        break
                    if r > 0.0:
                        hi = x
                    else:
                        lo = x
                    step = r / dr if dr != 0.0 else math.nan
                    if abs(step) <= tol:  # converged
                        u = x - step
                        break
                    nx = x - step
                    if not (lo < nx < hi) or not isfinite(nx):
                        if isfinite(lo) and isfinite(hi):
                            nx = 0.5 * (lo + hi)
                        elif isfinite(lo):
                            nx = lo + max(h, abs(x - lo) * 2.0)
                        else:
                            nx = hi - max(h, abs(hi - x) * 2.0)
                    if it >= 200:
                        u = nx
                        break
                    x = nx
                newton += it
            # Update every DOF from the condensed solution.
            ub = (kap1 * u - m1 * (ha1 + a_s) - c1 * (hv1 - hat_v0)) * d1
            ab1 = big_a * ub + ha1
            vb1 = big_b * ub + hv1
            ub1 = ub
            ub = (kap2 * u - m2 * (ha2 + a_s) - c2 * (hv2 - hat_v0)) * d2
            ab2 = big_a * ub + ha2
            vb2 = big_b * ub + hv2
            ub2 = ub
            a0 = big_a * u + hat_a0
            v0 = big_b * u + hat_v0
            u0 = u
            # ModeStepper::commit(-u0/h): exact update of every mode for a strain linear over the
            # step; history = sum E q - (sum r) eps_n for the next step.
            strain_next = -u0 / h
            q *= decay
            q += gain * (strain_next - strain)
            strain = strain_next
            history = dot(decay, q) - gain_sum * strain_next
        frm = nxt
        out[i] = a0 + nxt
        lost += not contact
    return out, newton, lost


# ----------------------------------------------------------------------------------------------
# The extra peer: the same scheme compiled by numba (the whole loop), if numba is installed
# ----------------------------------------------------------------------------------------------

def numba_kernel():
    import numba

    @numba.njit(cache=False, fastmath=False)
    def curve_eval(xs, ys, ms, e):
        n = xs.size
        if e <= xs[0]:
            return ys[0] + ms[0] * (e - xs[0]), ms[0]
        if e >= xs[n - 1]:
            return ys[n - 1] + ms[n - 1] * (e - xs[n - 1]), ms[n - 1]
        i = np.searchsorted(xs, e, side="right") - 1
        h = xs[i + 1] - xs[i]
        t = (e - xs[i]) / h
        y0, y1 = ys[i], ys[i + 1]
        m0, m1 = ms[i] * h, ms[i + 1] * h
        t2 = t * t
        t3 = t2 * t
        value = (2.0 * t3 - 3.0 * t2 + 1.0) * y0 + (t3 - 2.0 * t2 + t) * m0 + (-2.0 * t3 + 3.0 * t2) * y1 + (t3 - t2) * m1
        derivative = ((6.0 * t2 - 6.0 * t) * y0 + (3.0 * t2 - 4.0 * t + 1.0) * m0 + (-6.0 * t2 + 6.0 * t) * y1
                      + (3.0 * t2 - 2.0 * t) * m1) / h
        return value, derivative

    @numba.njit(cache=False, fastmath=False)
    def run(floor, samples, substeps, dt, m0, bm, bk, bc, s, h, sigma0, e0, xs, ys, ms,
            spring, k_inst, gain_sum, decay, gain, nonlinear):
        big_a, big_b = 4.0 / (dt * dt), 2.0 / dt
        nb = bm.size
        kap = np.empty(nb)
        dd = np.empty(nb)  # 1/d
        lin = m0 * big_a
        for p in range(nb):
            kap[p] = bk[p] + bc[p] * 2.0 / dt
            dd[p] = 1.0 / (bm[p] * 4.0 / (dt * dt) + kap[p])
            lin -= kap[p] * (kap[p] * dd[p] - 1.0)
        c_rest, slope_rest = curve_eval(xs, ys, ms, e0)
        acc = np.zeros(4)
        tol = 1e-12 * h
        ub = np.zeros(nb)
        vb = np.zeros(nb)
        ab = np.empty(nb)
        ha = np.empty(nb)
        hv = np.empty(nb)
        q = np.zeros(decay.size)
        out = np.empty(samples)
        u0 = 0.0
        v0 = 0.0
        a0 = -floor[0]
        for p in range(nb):
            ab[p] = -floor[0]
        out[0] = a0 + floor[0]
        strain = 0.0
        history = 0.0
        newton = 0
        lost = 0
        frm = floor[0]
        contact = True
        for i in range(1, samples):
            nxt = floor[i]
            for j in range(1, substeps + 1):
                a_s = frm + (nxt - frm) * j / substeps
                hat_a0 = -big_a * (u0 + dt * v0) - a0
                hat_v0 = -big_b * u0 - v0
                constant = m0 * (hat_a0 + a_s)
                for p in range(nb):
                    ha[p] = -big_a * (ub[p] + dt * vb[p]) - ab[p]
                    hv[p] = -big_b * ub[p] - vb[p]
                    beta = (-bm[p] * (ha[p] + a_s) - bc[p] * (hv[p] - hat_v0)) * dd[p]
                    constant -= kap[p] * beta + bc[p] * (hv[p] - hat_v0)
                if not nonlinear:
                    u = -(constant - s * history) / (lin + s * k_inst / h)
                    contact = sigma0 + k_inst * (-u / h) + history >= 0.0
                else:
                    x = u0 + dt * v0 + 0.5 * dt * dt * a0
                    it = 0
                    lo = -np.inf
                    hi = np.inf
                    while True:
                        eps = -x / h
                        cv, sl = curve_eval(xs, ys, ms, e0 + eps)
                        sigma = sigma0 + (cv - c_rest - slope_rest * eps) + k_inst * eps + history
                        if sigma > 0.0:
                            r = lin * x + constant - s * (sigma - sigma0)
                            dr = lin + s * (sl - slope_rest + k_inst) / h
                            contact = True
                        else:
                            r = lin * x + constant + s * sigma0
                            dr = lin
                            contact = False
                        it += 1
                        if r == 0.0:
                            u = x
                            break
                        if r > 0.0:
                            hi = x
                        else:
                            lo = x
                        step = r / dr
                        if abs(step) <= tol:
                            u = x - step
                            break
                        nx = x - step
                        if not (nx > lo and nx < hi) or not np.isfinite(nx):
                            if np.isfinite(lo) and np.isfinite(hi):
                                nx = 0.5 * (lo + hi)
                            elif np.isfinite(lo):
                                nx = lo + max(h, abs(x - lo) * 2.0)
                            else:
                                nx = hi - max(h, abs(hi - x) * 2.0)
                        if it >= 200:
                            u = nx
                            break
                        x = nx
                    newton += it
                for p in range(nb):
                    up = (kap[p] * u - bm[p] * (ha[p] + a_s) - bc[p] * (hv[p] - hat_v0)) * dd[p]
                    ab[p] = big_a * up + ha[p]
                    vb[p] = big_b * up + hv[p]
                    ub[p] = up
                a0 = big_a * u + hat_a0
                v0 = big_b * u + hat_v0
                u0 = u
                strain_next = -u0 / h
                d = strain_next - strain
                acc[:] = 0.0
                for m in range(q.size):  # 4 lane accumulators, as modes.rs advance()
                    q[m] = decay[m] * q[m] + gain[m] * d
                    acc[m % 4] += decay[m] * q[m]
                strain = strain_next
                history = (((acc[0] + acc[1]) + acc[2]) + acc[3]) - gain_sum * strain_next
            frm = nxt
            out[i] = a0 + nxt
            if not contact:
                lost += 1
        return out, newton, lost

    return numba, run


def simulate_numba(run, spec, floor, samples, nonlinear):
    dt = spec["dt_s"]
    br = spec["body"]["branches"]
    cu = spec["cushion"]
    sc = cu["static_curve"]
    xs, ys, ms = smooth_curve(sc["strain"], sc["stress_pa"], sc["density_factor"])
    spring, k_inst, gain_sum, decay, gain = mode_stepper(spec, dt)
    return run(np.ascontiguousarray(floor), samples, spec["substeps"], dt, spec["body"]["m0_kg"],
               np.array([b["m_kg"] for b in br]), np.array([b["k_n_per_m"] for b in br]),
               np.array([b["c_n_s_per_m"] for b in br]), cu["contact_area_m2"], cu["thickness_m"],
               cu["seat_stress_pa"], cu["pre_strain"], np.array(xs), np.array(ys), np.array(ms),
               spring, k_inst, gain_sum, decay, gain, nonlinear)


# ----------------------------------------------------------------------------------------------

def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def check(label, out, rust, reference, base):
    """Agreement with the Rust output: r.m.s. of the difference relative to the r.m.s."""
    first = np.array(rust["seat_first_m_s2"])
    n = min(first.size, out.size)
    rel_first = rms(out[:n] - first[:n]) / rms(first[:n])
    seat = np.fromfile(os.path.join(base, rust["seat_bin"]), dtype="<f8")[: out.size]
    rel_prefix = rms(out - seat) / rms(seat)
    print(f"  agreement with seatopt ({label}): r.m.s.(peer - rust)/r.m.s.(rust) = {rel_first:.2e} over the first {n} "
          f"samples, {rel_prefix:.2e} over all {out.size} samples run (max |diff| {np.max(np.abs(out - seat)):.2e} m/s²)")
    if out.size == reference["floor_samples"]:
        print(f"  whole-record seat r.m.s.: peer {rms(out):.12f}, rust {rust['seat_rms_m_s2']:.12f} m/s²")
    return rel_first, rel_prefix


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--input", default=os.path.join(HERE, "..", "target", "transient_peer_input.json"))
    p.add_argument("--steps", type=int, default=60_000,
                   help="time steps to run and time (a prefix of the record); 0 = the whole record")
    p.add_argument("--model", choices=["nonlinear", "linear", "both"], default="nonlinear")
    p.add_argument("--repeats", type=int, default=1, help="timed repeats of the numpy peer (best is reported)")
    p.add_argument("--numba", action="store_true", help="also run the extra numba peer (if numba is importable)")
    p.add_argument("--max-rel-diff", type=float, default=None,
                   help="exit 1 if the peer's r.m.s. difference from seatopt's output, relative to its r.m.s., "
                        "exceeds this (the smoke mode of compare_transient.sh: 1e-8)")
    a = p.parse_args()
    disagree = []
    path = os.path.abspath(a.input)
    if not os.path.exists(path):
        sys.exit(f"{path} missing: run `cargo bench --bench transient` first (it writes the peer input)")
    spec, floor = load(path)
    base = os.path.dirname(path)
    substeps = spec["substeps"]
    samples = floor.size if a.steps <= 0 else min(floor.size, a.steps // substeps + 1)
    steps = (samples - 1) * substeps
    # Consistency of the re-implemented pieces with the Rust values written beside them.
    cu = spec["cushion"]
    sc = cu["static_curve"]
    curve = make_stress_and_slope(smooth_curve(sc["strain"], sc["stress_pa"], sc["density_factor"]))
    c_rest = curve(cu["pre_strain"])
    _, k_inst, _, _, _ = mode_stepper(spec, spec["dt_s"])
    print(f"numpy {np.__version__}, Python {sys.version.split()[0]}: {len(spec['modes']['modes'])} foam modes, "
          f"{len(spec['body']['branches'])} branches, dt {spec['dt_s'] * 1e3:g} ms, substeps {substeps}")
    print(f"  smooth curve at the pre-strain: peer {c_rest}, rust {tuple(cu['smooth_curve_at_rest'])}")
    models = ["nonlinear", "linear"] if a.model == "both" else [a.model]
    for model in models:
        rust = spec["rust"][model]
        print(f"  instant stiffness ({model} stepper): peer {k_inst!r}, rust {rust['instant_stiffness_pa']!r}"
              + ("" if k_inst == rust["instant_stiffness_pa"] else "  <-- differs: the stepper's formula changed?"))
    results = {}
    for model in models:
        nonlinear = model == "nonlinear"
        rust = spec["rust"][model]
        best = math.inf
        for _ in range(max(1, a.repeats)):
            t0 = time.perf_counter()
            out, newton, lost = simulate_numpy(spec, floor, samples, nonlinear)
            best = min(best, time.perf_counter() - t0)
        rate = steps / best
        results[model] = rate
        what = "the whole record" if samples == floor.size else f"a prefix of {samples} of {floor.size} samples"
        print(f"numpy peer ({model}, Python time loop, numpy over the modes): {steps} time steps ({what}) in "
              f"{best:.3f} s = {rate / 1e6:.4f} M steps/s"
              + (f"; {newton / steps:.2f} Newton iterations/step" if nonlinear else "")
              + f"; {lost} samples without contact")
        _, rel_prefix = check("numpy", out, rust, spec, base)
        if a.max_rel_diff is not None and not rel_prefix <= a.max_rel_diff:
            disagree.append(f"{model}: {rel_prefix:.2e}")
        print(f"RESULT numpy_{model}_steps_per_s {rate:.6e}")
    if disagree:
        sys.exit(f"the numpy peer disagrees with seatopt beyond --max-rel-diff {a.max_rel_diff:g}: "
                 + ", ".join(disagree))
    if a.numba:
        try:
            numba, run = numba_kernel()
        except ImportError:
            print("numba peer: numba is not importable here (pip install numba); skipped")
            return
        for model in models:
            nonlinear = model == "nonlinear"
            rust = spec["rust"][model]
            n_all = floor.size
            simulate_numba(run, spec, floor, 100, nonlinear)  # compile (not timed)
            best = math.inf
            for _ in range(3):
                t0 = time.perf_counter()
                out, newton, lost = simulate_numba(run, spec, floor, n_all, nonlinear)
                best = min(best, time.perf_counter() - t0)
            steps_all = (n_all - 1) * substeps
            rate = steps_all / best
            print(f"EXTRA PEER numba {numba.__version__} ({model}, whole loop compiled by @njit, best of 3, compile "
                  f"time excluded): {steps_all} time steps (the whole record) in {best:.4f} s = {rate / 1e6:.3f} M "
                  f"steps/s" + (f"; {newton / steps_all:.2f} Newton iterations/step (rust "
                                f"{rust['newton_iterations'] / steps_all:.2f})" if nonlinear else ""))
            check("numba", out, rust, spec, base)
            print(f"RESULT numba_{model}_steps_per_s {rate:.6e}")


if __name__ == "__main__":
    main()
