//! Pseudo-static stress–strain curve of the foam, piecewise linear (Hou 2014, §3.1).
//!
//! Given as points (εi, σi) with both strain and stress strictly increasing, so the curve is
//! invertible: the pre-strain under a seat load is ε0 = σ⁻¹(σ0), σ0 = seat load / contact area.
//! Between points the curve is linear; outside the first and last point it is not defined (an
//! error, never an extrapolation).

use super::FoamError;

/// A strictly increasing piecewise-linear stress–strain curve (strain dimensionless, stress in Pa).
#[derive(Debug, Clone, PartialEq)]
pub struct StaticCurve {
    strain: Vec<f64>,
    stress_pa: Vec<f64>,
}

impl StaticCurve {
    /// Checks: at least two points, equal lengths, finite values, strain ≥ 0, strain and stress
    /// strictly increasing.
    pub fn new(strain: Vec<f64>, stress_pa: Vec<f64>) -> Result<Self, FoamError> {
        if strain.len() != stress_pa.len() {
            return Err(FoamError::StaticCurve(format!(
                "strain has {} points but stress_pa has {}; they must pair up",
                strain.len(),
                stress_pa.len()
            )));
        }
        if strain.len() < 2 {
            return Err(FoamError::StaticCurve(format!(
                "needs at least 2 points, got {}",
                strain.len()
            )));
        }
        if let Some((i, v)) = strain
            .iter()
            .chain(&stress_pa)
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(FoamError::StaticCurve(format!(
                "value #{} is not finite ({v})",
                i % strain.len() + 1
            )));
        }
        if strain[0] != 0.0 || stress_pa[0] != 0.0 {
            return Err(FoamError::StaticCurve(format!(
                "must start at the unloaded foam, strain 0 and stress_pa 0; the first point is ({}, {} Pa) \
                 (the pre-strain of a light seat load is read between (0, 0) and the next point)",
                strain[0], stress_pa[0]
            )));
        }
        for (name, v) in [("strain", &strain), ("stress_pa", &stress_pa)] {
            if let Some(i) = (1..v.len()).find(|&i| v[i] <= v[i - 1]) {
                return Err(FoamError::StaticCurve(format!(
                    "{name} must be strictly increasing, but point {} ({}) is not above point {} ({})",
                    i + 1,
                    v[i],
                    i,
                    v[i - 1]
                )));
            }
        }
        Ok(Self { strain, stress_pa })
    }

    pub fn strain(&self) -> &[f64] {
        &self.strain
    }
    pub fn stress_pa(&self) -> &[f64] {
        &self.stress_pa
    }

    /// Index i of the segment [xi, xi+1] holding x (x inside [x0, xlast]).
    fn segment(xs: &[f64], x: f64) -> usize {
        let i = xs.partition_point(|&v| v <= x);
        i.clamp(1, xs.len() - 1) - 1
    }

    /// Stress at strain ε (Pa); `None` outside the curve.
    pub fn stress_at(&self, strain: f64) -> Option<f64> {
        let (xs, ys) = (&self.strain, &self.stress_pa);
        if !(strain >= xs[0] && strain <= xs[xs.len() - 1]) {
            return None;
        }
        let i = Self::segment(xs, strain);
        Some(ys[i] + (ys[i + 1] - ys[i]) * (strain - xs[i]) / (xs[i + 1] - xs[i]))
    }

    /// Strain under stress σ (the inverse curve); an error outside the curve's stress range.
    pub fn strain_at_stress(&self, stress_pa: f64) -> Result<f64, FoamError> {
        let (xs, ys) = (&self.strain, &self.stress_pa);
        let (lo, hi) = (ys[0], ys[ys.len() - 1]);
        if !(stress_pa >= lo && stress_pa <= hi) {
            return Err(FoamError::StressOutsideCurve {
                stress_pa,
                min_pa: lo,
                max_pa: hi,
            });
        }
        let i = Self::segment(ys, stress_pa);
        Ok(xs[i] + (xs[i + 1] - xs[i]) * (stress_pa - ys[i]) / (ys[i + 1] - ys[i]))
    }

    /// Tangent modulus dσ/dε (Pa) of the segment holding ε; at a breakpoint, the mean of the two
    /// neighbouring slopes. `None` outside the curve.
    pub fn tangent_pa(&self, strain: f64) -> Option<f64> {
        let (xs, ys) = (&self.strain, &self.stress_pa);
        self.stress_at(strain)?;
        let slope = |i: usize| (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]);
        let i = Self::segment(xs, strain);
        let at_inner_break = xs[1..xs.len() - 1].contains(&strain);
        if at_inner_break {
            let j = xs.iter().position(|&x| x == strain).unwrap_or(i);
            Some(0.5 * (slope(j - 1) + slope(j)))
        } else {
            Some(slope(i))
        }
    }
}

/// The representative static curve of model.md §4, for the foam's tests.
#[cfg(test)]
pub(crate) fn representative() -> StaticCurve {
    StaticCurve::new(
        vec![0.0, 0.05, 0.10, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80],
        vec![
            0.0, 1500.0, 2300.0, 3000.0, 3600.0, 4300.0, 5500.0, 8000.0, 13000.0, 26000.0,
        ],
    )
    .unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn curve() -> StaticCurve {
        representative()
    }

    #[test]
    fn inverse_at_breakpoints_and_between() {
        let c = curve();
        assert_relative_eq!(c.strain_at_stress(5500.0).unwrap(), 0.5, max_relative = 1e-14);
        assert_relative_eq!(c.strain_at_stress(4900.0).unwrap(), 0.45, max_relative = 1e-14);
        assert_relative_eq!(c.stress_at(0.45).unwrap(), 4900.0, max_relative = 1e-14);
        assert_eq!(c.strain_at_stress(0.0).unwrap(), 0.0);
        assert_eq!(c.strain_at_stress(26000.0).unwrap(), 0.8);
        assert!(matches!(
            c.strain_at_stress(26001.0),
            Err(FoamError::StressOutsideCurve { .. })
        ));
        assert!(c.strain_at_stress(f64::NAN).is_err());
        assert!(c.stress_at(0.9).is_none());
    }

    #[test]
    fn tangent_is_segment_slope_and_mean_at_breaks() {
        let c = curve();
        assert_relative_eq!(c.tangent_pa(0.45).unwrap(), 12_000.0, max_relative = 1e-12);
        assert_relative_eq!(
            c.tangent_pa(0.5).unwrap(),
            0.5 * (12_000.0 + 25_000.0),
            max_relative = 1e-12
        );
        assert_relative_eq!(c.tangent_pa(0.0).unwrap(), 30_000.0, max_relative = 1e-12);
    }

    #[test]
    fn malformed_curves_name_the_rule() {
        let e = StaticCurve::new(vec![0.0, 0.2, 0.1], vec![0.0, 1.0, 2.0]).unwrap_err();
        assert!(e.to_string().contains("strain must be strictly increasing"), "{e}");
        let e = StaticCurve::new(vec![0.0, 0.1, 0.2], vec![0.0, 2.0, 2.0]).unwrap_err();
        assert!(e.to_string().contains("stress_pa must be strictly increasing"), "{e}");
        assert!(StaticCurve::new(vec![0.0], vec![0.0]).is_err());
        assert!(StaticCurve::new(vec![0.0, 0.1], vec![0.0]).is_err());
        assert!(StaticCurve::new(vec![-0.1, 0.1], vec![0.0, 1.0]).is_err());
        // The unloaded foam is (0, 0): a curve starting elsewhere is refused by name.
        let e = StaticCurve::new(vec![0.05, 0.1], vec![1500.0, 2300.0]).unwrap_err();
        assert!(
            e.to_string()
                .contains("must start at the unloaded foam, strain 0 and stress_pa 0"),
            "{e}"
        );
        assert!(StaticCurve::new(vec![0.0, 0.1], vec![100.0, 2300.0]).is_err());
    }

    proptest! {
        /// σ(ε(σ)) = σ everywhere on the curve.
        #[test]
        fn inverse_round_trips(s in 0.0f64..26000.0) {
            let c = curve();
            let e = c.strain_at_stress(s).unwrap();
            prop_assert!((c.stress_at(e).unwrap() - s).abs() <= 1e-9 * (1.0 + s));
        }
    }
}
