#!/usr/bin/env python3
"""Golden data for seatopt's iso2631::time tests, from an implementation independent of the Rust one.

Signal (fully defined by formula; the Rust test rebuilds it at t_n = n / 1000 s, n = 0 .. 19 999):

    x(t) = fade(t) * [0.6 sin(2π 1.7 t) + 0.9 sin(2π 4.3 t) + 0.4 sin(2π 11.9 t) + 0.25 sin(2π 37 t)]
           + Σ_{k=0..4} 8 sin(π (t − t_k)/D)  for t_k ≤ t ≤ t_k + D,   t_k = 2.5 + 4k s, D = 0.05 s
    fade(t) = ½ (1 − cos(π t / 0.5)) for t < 0.5 s, else 1                                 [m/s²]

Weighting: ISO 2631-1 Wk, built here from the ISO 8041-1 formulae as four analogue second-order
sections (transfer functions in s), and applied in ZERO STATE by scipy.signal.lsim (exact
matrix-exponential solution for a piecewise-linear input) on a 32 kHz grid on which the signal is
evaluated from its formula, section by section; the result is then taken at every 32nd sample
(t_n = n / 1000 s). The Rust side instead applies the exact analogue response by FFT to the 1 kHz
samples: the two differ by the first-order-hold interpolation of the cascade at 32 kHz (~(π f/fs)²/3,
2e-5 at 80 Hz) and by the content of the half-sine kinks above 500 Hz that the 1 kHz record aliases.

Metrics on the 1 kHz weighted samples (rectangle rule, Δt = 1 ms, T = 20 s):
    a_w = sqrt(mean y²); VDV = (Σ y⁴ Δt)^¼; MTVV = max over n of sqrt(Σ_{n−999..n} y² / 1000)
    (window starting at 0 before t = 1 s); crest = max|y| / a_w; ratios MTVV/a_w, VDV/(a_w T^¼).

Run:  python3 gen_time_metrics.py   (numpy, scipy) → time_metrics_golden.csv, time_metrics_waveform.csv
"""
import os
import numpy as np
from scipy import signal

FS = 1000.0
N = 20000
UP = 32


def test_signal(t):
    fade = np.where(t < 0.5, 0.5 * (1.0 - np.cos(np.pi * t / 0.5)), 1.0)
    tone = (0.6 * np.sin(2 * np.pi * 1.7 * t) + 0.9 * np.sin(2 * np.pi * 4.3 * t)
            + 0.4 * np.sin(2 * np.pi * 11.9 * t) + 0.25 * np.sin(2 * np.pi * 37.0 * t))
    x = fade * tone
    d = 0.05
    for k in range(5):
        t0 = 2.5 + 4.0 * k
        inside = (t >= t0) & (t <= t0 + d)
        x = x + np.where(inside, 8.0 * np.sin(np.pi * (t - t0) / d), 0.0)
    return x


def wk_sections():
    """Wk (ISO 8041-1 Formulae 1–4, Table 3) as analogue (num, den) polynomials in s."""
    w = lambda f: 2 * np.pi * f
    q1 = q2 = 1 / np.sqrt(2)
    w1, w2, w3, w4, w5, w6 = w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35)
    q4, q5, q6, k = 0.63, 0.91, 0.91, 1.0
    hh = ([1.0, 0.0, 0.0], [1.0, w1 / q1, w1 ** 2])
    hl = ([w2 ** 2], [1.0, w2 / q2, w2 ** 2])
    ht = ([k * w4 ** 2 / w3, k * w4 ** 2], [1.0, w4 / q4, w4 ** 2])
    hs = ([1.0, w5 / q5, w5 ** 2], [1.0, w6 / q6, w6 ** 2])  # (ω5/ω6)² folded in
    return [hh, hl, ht, hs]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    # Self-check of the section product against ISO 8041-1 Annex B (Wk at 1 Hz: 0.4825).
    h = 1.0
    for num, den in wk_sections():
        h *= signal.freqs(num, den, worN=[2 * np.pi * 1.0])[1][0]
    assert abs(abs(h) - 0.4825) < 5e-4, abs(h)

    m = np.arange(N * UP)
    t_fine = m / (FS * UP)
    y = test_signal(t_fine)
    for num, den in wk_sections():
        _, y, _ = signal.lsim((num, den), y, t_fine)
    yw = y[::UP]  # t_n = n / 1000 s

    dt = 1.0 / FS
    duration = N * dt
    a_w = np.sqrt(np.mean(yw ** 2))
    vdv = (np.sum(yw ** 4) * dt) ** 0.25
    c = np.concatenate(([0.0], np.cumsum(yw ** 2)))
    L = 1000
    lo = np.maximum(np.arange(1, N + 1) - L, 0)
    win = c[1:] - c[lo]
    mtvv = np.sqrt(np.max(win) / L)
    crest = np.max(np.abs(yw)) / a_w
    rows = [
        ("duration_s", duration),
        ("weighted_rms_ms2", a_w),
        ("vdv_m_s1_75", vdv),
        ("mtvv_ms2", mtvv),
        ("crest_factor", crest),
        ("mtvv_ratio", mtvv / a_w),
        ("vdv_ratio", vdv / (a_w * duration ** 0.25)),
    ]
    with open(os.path.join(here, "time_metrics_golden.csv"), "w") as f:
        f.write("# gen_time_metrics.py: Wk by scipy.signal.lsim at 32 kHz, zero state; metrics at 1 kHz\n")
        f.write("name,value\n")
        for name, value in rows:
            f.write(f"{name},{value:.17g}\n")
    with open(os.path.join(here, "time_metrics_waveform.csv"), "w") as f:
        f.write("# gen_time_metrics.py: Wk-weighted waveform, every 10th 1 kHz sample\n")
        f.write("index,weighted_ms2\n")
        for n in range(0, N, 10):
            f.write(f"{n},{yw[n]:.17g}\n")
    for name, value in rows:
        print(f"{name:18s} {value:.10g}")


if __name__ == "__main__":
    main()
