#!/usr/bin/env python3
"""Golden values of the one-parameter Mittag-Leffler function E_a(-z) for seatopt's
foam mode-series tests (src/foam/modes.rs, const ML_GOLDEN).

Grid: a in {0.1, ..., 0.9}; z_i = 10**(-2 + i/10), i = 0..50 (1e-2 .. 1e3).

Each value is computed by two independent methods with mpmath and the pair must agree to
1e-12 relative (or the script fails):
  1. the power series  sum_k (-z)^k / Gamma(a k + 1)  at a working precision raised to cover
     the cancellation (the largest term is ~ exp(z**(1/a))), when that precision stays below
     ~370 digits (else 3.);
  2. the spectral (Laplace) integral, valid for 0 < a < 1 (Gorenflo & Mainardi), with r = e^v:
        E_a(-z) = int_0^inf exp(-r z**(1/a)) K_a(r) dr,
        K_a(r) = sin(a pi) r**(a-1) / (pi (r**(2a) + 2 r**a cos(a pi) + 1)),
     evaluated in v = ln r (density sin(a pi)/(2 pi (cosh(a v) + cos(a pi))), its exact CDF for
     the tail where exp(-r x) = 1 to 45 digits) with tanh-sinh quadrature at 40 digits;
  3. where the series is too costly, mpmath.invertlaplace (Talbot) of s**(a-1)/(s**a + z) at t = 1
     replaces it as the second method.
A known closed form checks the machinery: E_1/2(-x) = erfcx(x) = exp(x^2) erfc(x)
(E_1/2(-1) = 0.4275835762...).

Output: a Rust const table on stdout (pasted into modes.rs); a summary on stderr.
Usage: python3 gen_mittag_leffler.py > ml_golden.rs.txt
"""
import sys
import mpmath as mp

ALPHAS = [round(0.1 * j, 1) for j in range(1, 10)]
ZS_EXP = [mp.mpf(-2) + mp.mpf(i) / 10 for i in range(51)]


def ml_series(a, z):
    a = mp.mpf(a)
    z = mp.mpf(z)
    # log10 of the largest term of sum z^k / Gamma(a k + 1) is about z^(1/a) / ln 10.
    big = float(z ** (1 / a)) / 2.302585 if z > 1 else 0.0
    if big > 300:
        return None
    with mp.workdps(int(40 + 1.1 * big)):
        s = mp.mpf(0)
        term_k = 0
        k = 0
        while True:
            t = (-z) ** k / mp.gamma(a * k + 1)
            s += t
            if k > 10 and abs(t) < mp.mpf(10) ** (-(mp.mp.dps - 5)) * max(abs(s), mp.mpf(10) ** -300):
                # the terms decrease monotonically once past the peak
                if k > term_k:
                    break
            if abs(t) > 0 and k > 0:
                term_k = k if abs(t) > 1 else term_k
            k += 1
        return +s


def ml_spectral(a, z):
    with mp.workdps(40):
        a = mp.mpf(a)
        x = mp.mpf(z) ** (1 / a)
        c = mp.cos(a * mp.pi)
        sa = mp.sin(a * mp.pi)

        # r = e^v: the kernel K_a(r) dr becomes the density g(v) dv below, with int g = 1.
        def g(v):
            return sa / (2 * mp.pi * (mp.cosh(a * v) + c))

        def cdf(v):
            return mp.mpf(1) / 2 + mp.atan(mp.tan(a * mp.pi / 2) * mp.tanh(a * v / 2)) / (a * mp.pi)

        # Below v0 the factor exp(-x e^v) is 1 to 45 digits: that tail is cdf(v0) exactly.
        # Above v1 it is below e^-300: the rest is negligible.
        v0 = mp.log(mp.mpf(10) ** -45 / x)
        v1 = mp.log(300 / x)
        pts = mp.linspace(v0, v1, int((v1 - v0) / 2) + 2)
        return cdf(v0) + mp.quad(lambda v: g(v) * mp.exp(-x * mp.exp(v)), pts)


def ml_talbot(a, z):
    with mp.workdps(40):
        a = mp.mpf(a)
        z = mp.mpf(z)
        return mp.invertlaplace(lambda s: s ** (a - 1) / (s ** a + z), 1, method="talbot")


def main():
    mp.mp.dps = 30
    # closed-form check of the machinery
    for x in ["0.1", "1", "3", "10"]:
        ref = mp.exp(mp.mpf(x) ** 2) * mp.erfc(mp.mpf(x))
        for fn in (ml_series, ml_spectral, ml_talbot):
            v = fn(0.5, x)
            if v is None:
                continue
            assert abs(v / ref - 1) < 1e-15, (fn.__name__, x, v, ref)
    print(f"# check E_1/2(-1) = {mp.nstr(ml_series(0.5, 1), 12)} (erfcx(1) = 0.427583576156)",
          file=sys.stderr)
    worst = 0.0
    rows = []
    for a in ALPHAS:
        vals = []
        for e in ZS_EXP:
            z = mp.mpf(10) ** e
            v1 = ml_series(a, z)
            src = "series"
            if v1 is None:
                v1 = ml_talbot(a, z)
                src = "talbot"
            v2 = ml_spectral(a, z)
            d = float(abs(v1 / v2 - 1))
            worst = max(worst, d)
            assert d < 1e-12, (a, float(z), src, v1, v2)
            vals.append(v2)
        rows.append((a, vals))
        print(f"# alpha {a}: ok", file=sys.stderr)
    print(f"# worst relative disagreement between methods: {worst:.2e} (at {mp.mp.dps} digits)", file=sys.stderr)
    print("/// E_α(−z) at z_i = 10^(−2 + i/10), i = 0..50, per α (tests/data/gen_mittag_leffler.py).")
    print("const ML_GOLDEN: [(f64, [f64; 51]); 9] = [")
    for a, vals in rows:
        print(f"    ({a}, [")
        for i in range(0, len(vals), 4):
            # repr of the nearest double: the shortest literal that round-trips
            print("        " + " ".join(repr(float(v)) + "," for v in vals[i:i + 4]))
        print("    ]),")
    print("];")


if __name__ == "__main__":
    main()
