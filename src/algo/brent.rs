//! Brent's method for the maximum of a function of one variable on a bracket.
//!
//! R. P. Brent, *Algorithms for Minimization without Derivatives*, Prentice-Hall 1973, ch. 5
//! (the `localmin` procedure, here on −f): each step fits a parabola through the best three points
//! (x, w, v) and moves to its vertex,
//!
//! ```text
//!     u = x − ½ · ((x − w)² (g(x) − g(v)) − (x − v)² (g(x) − g(w)))
//!               / ((x − w)   (g(x) − g(v)) − (x − v)   (g(x) − g(w)))       (g = −f)
//! ```
//!
//! unless the step leaves the bracket or is not smaller than half the step before last, in which case it
//! takes a golden-section step, a fraction (3 − √5)/2 ≈ 0.382 of the larger part of the bracket.
//! So it never does worse than golden section and converges superlinearly on a smooth maximum.
//! Plain `f64` and a closure: it knows nothing of what is maximised (the seat's peak search is one
//! caller).

/// Maximum of `f` on [lo, hi] by Brent's method (R. P. Brent, *Algorithms for Minimization
/// without Derivatives*, 1973, ch. 5): successive parabolic interpolation through the best three
/// points, with a golden-section step whenever the parabola is not trusted, so it never does worse
/// than golden section and converges superlinearly on a smooth peak. Starts from `x0` (inside the
/// bracket) whose value `f0` is known. Stops when the bracket around the best point is within
/// `tolerance` of it on both sides, i.e. the returned abscissa is within `tolerance` of the
/// bracketed maximum.
pub fn brent_max(lo: f64, hi: f64, x0: f64, f0: f64, tolerance: f64, f: impl Fn(f64) -> f64) -> (f64, f64) {
    const GOLDEN: f64 = 0.381_966_011_250_105_1; // (3 − √5) / 2
    // Minimise g = −f; the bracket [a, b] always holds the best point x.
    let (mut a, mut b) = (lo.min(hi), lo.max(hi));
    let mut x = x0.clamp(a, b);
    let (mut w, mut v) = (x, x);
    let mut gx = -f0;
    let (mut gw, mut gv) = (gx, gx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    // Half the requested tolerance per side, plus a relative floor at the precision of f64.
    let absolute = 0.5 * tolerance;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        let tol1 = absolute + 4.0 * f64::EPSILON * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            // Parabola through (x, gx), (w, gw), (v, gv).
            let r = (x - w) * (gx - gv);
            let mut q = (x - v) * (gx - gw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let previous = e;
            e = d;
            if p.abs() < (0.5 * q * previous).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if x < m { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tol1 { x + d } else { x + tol1.copysign(d) };
        let gu = -f(u);
        if gu <= gx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, gv) = (w, gw);
            (w, gw) = (x, gx);
            (x, gx) = (u, gu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if gu <= gw || w == x {
                (v, gv) = (w, gw);
                (w, gw) = (u, gu);
            } else if gu <= gv || v == x || v == w {
                (v, gv) = (u, gu);
            }
        }
    }
    (x, -gx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_smooth_and_kinked_maxima_within_the_tolerance() {
        use std::cell::Cell;
        let tolerance = 1e-5;
        for peak in [4.0123456, 4.05, 4.0999] {
            let calls = Cell::new(0);
            // Smooth, asymmetric peak (a resonance-like Lorentzian times a slope).
            let smooth = |x: f64| {
                calls.set(calls.get() + 1);
                (1.0 + 0.1 * x) / (1.0 + 400.0 * (x - peak).powi(2))
            };
            // The maximiser of (1 + 0.1x)/(1 + 400(x − p)²) solves a quadratic.
            let (c, k) = (0.1, 400.0);
            let root = {
                // d/dx: c(1 + k(x−p)²) − (1 + cx)·2k(x−p) = 0 → with y = x − p:
                // −ck y² − 2k(1 + cp) y + c = 0
                let (qa, qb, qc) = (-c * k, -2.0 * k * (1.0 + c * peak), c);
                let y = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
                peak + y
            };
            // Within 1e-5 of the maximiser, f is within ½·|f"|·(1e-5)² ≈ 6e-8 of the maximum.
            for (lo, hi, start, most) in [(3.9, 4.1, 4.0, 30), (root - 0.004, root + 0.006, root + 0.001, 9)] {
                calls.set(0);
                let (x, v) = brent_max(lo, hi, start, smooth(start), tolerance, smooth);
                assert!((x - root).abs() <= tolerance, "{x} vs {root}");
                assert!((v - smooth(root)).abs() < 1e-7, "{v}");
                // On the narrow bracket golden section needs ln(0.01 / 1e-5) / ln(1.618) ≈ 15
                // evaluations.
                assert!(calls.get() <= most, "{} evaluations on [{lo}, {hi}]", calls.get());
            }
            // A kink (no parabola fits) still converges, through the golden-section steps.
            let kink = |x: f64| -(x - peak).abs();
            let (x, _) = brent_max(3.9, 4.1, 3.95, kink(3.95), tolerance, kink);
            assert!((x - peak).abs() <= tolerance, "{x} vs {peak}");
        }
    }
}
