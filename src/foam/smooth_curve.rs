//! The static curve made smooth, for the nonlinear cushion in time.
//!
//! The measured static curve is a list of points joined by straight lines ([`StaticCurve`]). Its
//! slope jumps at every point, and the representative foam's operating point (ε0 = 0.5) sits on
//! one. A nonlinear elastic term built on a kinked curve would not tend to the linear model for
//! small strains (the kink gives a term proportional to |ε|). So the time-domain cushion uses the
//! monotone cubic Hermite interpolant through the same points (Fritsch & Carlson, SIAM J. Numer.
//! Anal. 17 (1980) 238–246):
//!
//! ```text
//!     σ(ε) on [εi, εi+1]: the cubic with σ(εi) = σi, σ'(εi) = mi, σ(εi+1) = σi+1, σ'(εi+1) = mi+1
//!     mi = harmonic-mean slope of the two segments (0 where they differ in sign), end slopes
//!          one-sided (three-point, limited so the curve stays monotone)
//! ```
//!
//! It passes through every measured point, is C¹, and is increasing wherever the data are.
//! Outside the points it continues as a straight line with the end slope: below the first point
//! (the occupant above the foam's free height, where only the sign of the total stress matters,
//! since the cushion cannot pull) and beyond the last one (bottoming: the caller flags every
//! instant there). Stresses are scaled by the density factor (ρ/ρref)^n like every modulus.

use super::StaticCurve;

/// A C¹ monotone interpolant of a static curve, density-scaled (strain dimensionless, stress Pa).
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothCurve {
    strain: Vec<f64>,
    stress_pa: Vec<f64>,
    slope_pa: Vec<f64>,
    /// 1/(εi+1 − εi) of each segment (the evaluation runs in every Newton step of a simulation).
    inv_width: Vec<f64>,
}

impl SmoothCurve {
    /// The interpolant of `curve` with every stress multiplied by `density_factor`.
    pub fn new(curve: &StaticCurve, density_factor: f64) -> Self {
        let strain = curve.strain().to_vec();
        let stress_pa: Vec<f64> = curve.stress_pa().iter().map(|s| s * density_factor).collect();
        let n = strain.len();
        let secant: Vec<f64> = (0..n - 1)
            .map(|i| (stress_pa[i + 1] - stress_pa[i]) / (strain[i + 1] - strain[i]))
            .collect();
        let mut slope_pa = vec![0.0; n];
        if n == 2 {
            slope_pa.fill(secant[0]);
        } else {
            for i in 1..n - 1 {
                let (a, b) = (secant[i - 1], secant[i]);
                if a * b > 0.0 {
                    // Weighted harmonic mean (Fritsch–Butland form of Fritsch–Carlson).
                    let (h0, h1) = (strain[i] - strain[i - 1], strain[i + 1] - strain[i]);
                    let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
                    slope_pa[i] = (w0 + w1) / (w0 / a + w1 / b);
                }
            }
            slope_pa[0] = end_slope(strain[1] - strain[0], strain[2] - strain[1], secant[0], secant[1]);
            slope_pa[n - 1] = end_slope(
                strain[n - 1] - strain[n - 2],
                strain[n - 2] - strain[n - 3],
                secant[n - 2],
                secant[n - 3],
            );
        }
        let inv_width = strain.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        SmoothCurve {
            strain,
            stress_pa,
            slope_pa,
            inv_width,
        }
    }

    /// The strain of the last measured point: beyond it the cushion is bottoming.
    pub fn end_strain(&self) -> f64 {
        *self.strain.last().expect("at least two points")
    }

    /// Stress σ(ε), Pa, and its slope dσ/dε, Pa, at `strain` (linear beyond the end points).
    pub fn stress_and_slope_pa(&self, strain: f64) -> (f64, f64) {
        self.stress_and_slope_near(strain, &std::cell::Cell::new(usize::MAX))
    }

    /// As [`SmoothCurve::stress_and_slope_pa`], looking first in the segment `hint` holds (and
    /// leaving there the segment used): a time integration moves along the curve a little per
    /// step, so the search is nearly always skipped. The value does not depend on the hint.
    pub fn stress_and_slope_near(&self, strain: f64, hint: &std::cell::Cell<usize>) -> (f64, f64) {
        let n = self.strain.len();
        if strain <= self.strain[0] {
            return (
                self.stress_pa[0] + self.slope_pa[0] * (strain - self.strain[0]),
                self.slope_pa[0],
            );
        }
        if strain >= self.strain[n - 1] {
            return (
                self.stress_pa[n - 1] + self.slope_pa[n - 1] * (strain - self.strain[n - 1]),
                self.slope_pa[n - 1],
            );
        }
        let h = hint.get();
        let i = if h < n - 1 && self.strain[h] <= strain && strain < self.strain[h + 1] {
            h
        } else {
            let i = self.strain.partition_point(|&e| e <= strain) - 1;
            hint.set(i);
            i
        };
        let h = self.strain[i + 1] - self.strain[i];
        let inv_h = self.inv_width[i];
        let t = (strain - self.strain[i]) * inv_h;
        let (y0, y1) = (self.stress_pa[i], self.stress_pa[i + 1]);
        let (m0, m1) = (self.slope_pa[i] * h, self.slope_pa[i + 1] * h);
        // Cubic Hermite basis on t ∈ [0, 1].
        let t2 = t * t;
        let t3 = t2 * t;
        let value =
            (2.0 * t3 - 3.0 * t2 + 1.0) * y0 + (t3 - 2.0 * t2 + t) * m0 + (-2.0 * t3 + 3.0 * t2) * y1 + (t3 - t2) * m1;
        let derivative = ((6.0 * t2 - 6.0 * t) * y0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * y1
            + (3.0 * t2 - 2.0 * t) * m1)
            * inv_h;
        (value, derivative)
    }
}

/// One-sided three-point end slope, limited so that the end interval stays monotone.
fn end_slope(h0: f64, h1: f64, s0: f64, s1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * s0 - h0 * s1) / (h0 + h1);
    if d * s0 <= 0.0 {
        0.0
    } else if s0 * s1 <= 0.0 && d.abs() > 3.0 * s0.abs() {
        3.0 * s0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    use crate::foam::static_curve::representative;

    #[test]
    fn passes_through_every_point_scaled_by_density() {
        let curve = representative();
        let smooth = SmoothCurve::new(&curve, 1.5);
        for (e, s) in curve.strain().iter().zip(curve.stress_pa()) {
            assert_relative_eq!(
                smooth.stress_and_slope_pa(*e).0,
                1.5 * s,
                max_relative = 1e-12,
                epsilon = 1e-9
            );
        }
    }

    #[test]
    fn is_increasing_and_its_slope_is_the_derivative() {
        let smooth = SmoothCurve::new(&representative(), 1.0);
        let mut last = f64::NEG_INFINITY;
        for i in 0..=2000 {
            let e = -0.05 + 0.95 * i as f64 / 2000.0;
            let (s, slope) = smooth.stress_and_slope_pa(e);
            assert!(s >= last, "not increasing at {e}");
            assert!(slope >= 0.0);
            last = s;
            // Central difference (the cubic is smooth inside a segment; 1e-7 stays inside one).
            let h = 1e-7;
            let numeric = (smooth.stress_and_slope_pa(e + h).0 - smooth.stress_and_slope_pa(e - h).0) / (2.0 * h);
            assert_relative_eq!(slope, numeric, max_relative = 1e-5, epsilon = 1e-3);
        }
    }

    #[test]
    fn slope_is_continuous_at_the_points() {
        let curve = representative();
        let smooth = SmoothCurve::new(&curve, 1.0);
        for &e in &curve.strain()[1..curve.strain().len() - 1] {
            let below = smooth.stress_and_slope_pa(e - 1e-10).1;
            let above = smooth.stress_and_slope_pa(e + 1e-10).1;
            assert_relative_eq!(below, above, max_relative = 1e-6);
        }
    }

    #[test]
    fn continues_linearly_beyond_the_last_point() {
        let smooth = SmoothCurve::new(&representative(), 1.0);
        let (s_end, m_end) = smooth.stress_and_slope_pa(0.8);
        let (s, m) = smooth.stress_and_slope_pa(0.9);
        assert_eq!(m, m_end);
        assert_relative_eq!(s, s_end + 0.1 * m_end, max_relative = 1e-12);
        assert!(s.is_finite() && smooth.stress_and_slope_pa(10.0).0.is_finite());
    }
}
