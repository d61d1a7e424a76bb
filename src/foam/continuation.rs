//! The foam's constants outside its measured table: a continuation law of (pre-strain, amplitude,
//! density) that starts where the table ends.
//!
//! A study meets operating points the table does not cover: heavy occupants and soft or thin
//! cushions compress the foam past the last tabulated pre-strain, and mild excitation leaves the
//! dynamic strain below the smallest tabulated amplitude. Freezing the constants at the table's
//! edge ("clamp") stops the cushion stiffening exactly where densification makes it stiffen. The
//! continuation follows two physical trends instead, each fitted to the table's rows.
//!
//! Let (ε_e, a_e) be the point projected onto the table's rectangle (each coordinate clamped to
//! its axis) and q_e the interpolated value there of a modulus q ∈ {k, C1, e}, where e = C2 − b·C1
//! is the admissibility excess. Then
//!
//! ```text
//!     q(ε0, a) = q_e · (E_t(ε0) / E_t(ε_e))^β_q · K_q(a) / K_q(a_e)
//!     C2 = b·C1 + e,   α and b held at their values at (ε_e, a_e)
//! ```
//!
//! - **Pre-strain: the static curve's tangent.** E_t(ε) is the tangent modulus dσ/dε of the static
//!   curve made C¹ ([`SmoothCurve`], the monotone cubic through the measured points). The dynamic
//!   modulus of a pre-compressed open-cell foam follows the stiffness of its compressed structure:
//!   in the densification regime both grow together (Gibson & Ashby, "Cellular Solids", 2nd ed.,
//!   CUP 1997, §5.3 and §7.4). The exponent β_q is the slope of ln q against ln E_t over the
//!   table's pre-strains, one intercept per amplitude (β = 1, plain proportionality, where the
//!   table has one pre-strain). The curve spans 0 to its last point; beyond it there is no
//!   tangent, and the operating point is refused.
//! - **Amplitude: a saturating Payne-effect law.** Filled elastomers and foams soften with the
//!   dynamic strain amplitude between a small-amplitude plateau and a large-amplitude one; Kraus
//!   (J. Appl. Polym. Sci. Appl. Polym. Symp. 7 (1963) 75–91) gives the shape
//!
//!   ```text
//!       K(a) = r + (1 − r) / (1 + (a / a_c)^{2m}),     0 ≤ r ≤ 1, a_c > 0, m > 0
//!   ```
//!
//!   (r the ratio of the plateaus, a_c the characteristic amplitude, m Kraus's exponent), fitted
//!   to the table's amplitudes with one scale per pre-strain. It is bounded at both ends, so no
//!   amplitude can take a modulus to zero or infinity. With fewer than three amplitudes in the
//!   table the shape cannot be fitted and the amplitude dependence is held at the edge.
//! - **Density** scales every modulus by (ρ/ρref)^n after the continuation, as inside the table;
//!   E_t(ε0)/E_t(ε_e) is the same at every density.
//!
//! **Continuity and admissibility.** At the table's edge both factors are 1, so the continuation
//! meets the bilinear interpolation there. Every factor is finite and positive, so k ≥ 0, C1 ≥ 0
//! and e ≥ 0 carry over from the edge, C2 = b·C1 + e ≥ b·C1, and α and b are the edge's: the
//! thermodynamic rules hold wherever the law is used. A factor that cannot be formed (no tangent
//! beyond the static curve, a tangent that is not positive) refuses the operating point with
//! [`FoamError::Continuation`], which names the reason.
//!
//! **Distance from the table.** Each extrapolated point carries a normalised distance
//! d = √(dε² + da²), dε = |ε0 − ε_e| / (span of the pre-strain axis), da = |ln(a/a_e)| / (span of
//! ln a), a span of zero counting as 0.1 in ε and ln 2 in ln a: d = 1 is one table width away.

use super::{FoamError, SmoothCurve};
use std::fmt;

/// Kraus's saturating amplitude shape K(a) = r + (1 − r)/(1 + (a/a_c)^{2m}).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kraus {
    /// a_c, the dynamic strain amplitude at the middle of the softening.
    pub critical_amplitude: f64,
    /// m, Kraus's exponent (the softening's steepness in ln a).
    pub exponent: f64,
    /// r = large-amplitude plateau / small-amplitude plateau, in [0, 1].
    pub plateau_ratio: f64,
}

impl Kraus {
    /// Checked shape: a_c > 0, m > 0, 0 ≤ r ≤ 1, all finite.
    pub fn new(critical_amplitude: f64, exponent: f64, plateau_ratio: f64) -> Result<Self, FoamError> {
        let bad = |what: &str, v: f64| Err(FoamError::Continuation(format!("Kraus {what}, got {v}")));
        if !(critical_amplitude.is_finite() && critical_amplitude > 0.0) {
            return bad("critical amplitude must be > 0", critical_amplitude);
        }
        if !(exponent.is_finite() && exponent > 0.0) {
            return bad("exponent must be > 0", exponent);
        }
        if !(plateau_ratio.is_finite() && (0.0..=1.0).contains(&plateau_ratio)) {
            return bad("plateau ratio must be in [0, 1]", plateau_ratio);
        }
        Ok(Self {
            critical_amplitude,
            exponent,
            plateau_ratio,
        })
    }

    /// K(a), in (r, 1].
    pub fn shape(&self, strain_amplitude: f64) -> f64 {
        let x = (strain_amplitude / self.critical_amplitude).powf(2.0 * self.exponent);
        self.plateau_ratio + (1.0 - self.plateau_ratio) / (1.0 + x)
    }
}

/// How one modulus depends on the amplitude outside the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AmplitudeLaw {
    /// Held at the table's edge (the table has too few amplitudes to fit a shape).
    Held,
    /// Kraus's saturating shape.
    Kraus(Kraus),
}

impl AmplitudeLaw {
    /// K(a)/K(a_e): the factor from the edge amplitude to `a`.
    fn factor(&self, strain_amplitude: f64, edge: f64) -> f64 {
        match self {
            AmplitudeLaw::Held => 1.0,
            AmplitudeLaw::Kraus(k) => k.shape(strain_amplitude) / k.shape(edge),
        }
    }
}

/// The continuation of one modulus (k, C1 or the excess C2 − b·C1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModulusLaw {
    /// β of (E_t(ε0)/E_t(ε_e))^β.
    pub pre_strain_exponent: f64,
    pub amplitude: AmplitudeLaw,
}

impl ModulusLaw {
    /// Proportional to the static tangent, amplitude held: the law without any fitted data.
    pub const PROPORTIONAL: ModulusLaw = ModulusLaw {
        pre_strain_exponent: 1.0,
        amplitude: AmplitudeLaw::Held,
    };

    /// A law with a checked exponent (finite).
    pub fn new(pre_strain_exponent: f64, amplitude: AmplitudeLaw) -> Result<Self, FoamError> {
        if !pre_strain_exponent.is_finite() {
            return Err(FoamError::Continuation(format!(
                "pre-strain exponent must be finite, got {pre_strain_exponent}"
            )));
        }
        Ok(Self {
            pre_strain_exponent,
            amplitude,
        })
    }
}

/// The continuation law of a foam: one [`ModulusLaw`] for each of k, C1 and C2 − b·C1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Continuation {
    pub k: ModulusLaw,
    pub c1: ModulusLaw,
    pub excess: ModulusLaw,
}

impl Continuation {
    /// Every modulus proportional to the static tangent, amplitude held at the edge.
    pub const PROPORTIONAL: Continuation = Continuation {
        k: ModulusLaw::PROPORTIONAL,
        c1: ModulusLaw::PROPORTIONAL,
        excess: ModulusLaw::PROPORTIONAL,
    };

    /// The three laws with the names they have in study files and reports.
    pub fn laws(&self) -> [(&'static str, &ModulusLaw); 3] {
        [("k", &self.k), ("c1", &self.c1), ("excess", &self.excess)]
    }
}

/// Where an operating point left the table, and how far: per axis (requested, edge used as the
/// law's start), and the normalised distance of the module docs. Displayed as, e.g.,
/// `pre_strain 0.62 continued from table edge 0.5 (distance 0.6)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Extrapolated {
    pub pre_strain: Option<(f64, f64)>,
    pub strain_amplitude: Option<(f64, f64)>,
    /// Normalised distance from the table (0 inside; 1 = one table width).
    pub distance: f64,
}

impl fmt::Display for Extrapolated {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        super::table::write_departures(f, self.pre_strain, self.strain_amplitude, "continued from")?;
        write!(f, " (distance {})", crate::number::Short(self.distance))
    }
}

/// Normalised distance of (ε0, a) from the table whose axes span `pre_strains` and `amplitudes`.
pub fn table_distance(pre_strain: f64, strain_amplitude: f64, pre_strains: &[f64], amplitudes: &[f64]) -> f64 {
    let (e_lo, e_hi) = (pre_strains[0], pre_strains[pre_strains.len() - 1]);
    let (a_lo, a_hi) = (amplitudes[0], amplitudes[amplitudes.len() - 1]);
    let e_span = if e_hi > e_lo { e_hi - e_lo } else { 0.1 };
    let a_span = if a_hi > a_lo {
        (a_hi / a_lo).ln()
    } else {
        std::f64::consts::LN_2
    };
    let de = (pre_strain - pre_strain.clamp(e_lo, e_hi)).abs() / e_span;
    let da = (strain_amplitude / strain_amplitude.clamp(a_lo, a_hi)).ln().abs() / a_span;
    (de * de + da * da).sqrt()
}

/// The factors (k, C1, excess) that carry the constants at the edge (ε_e, a_e) to (ε0, a).
/// `curve` is the static curve made smooth at the reference density (the ratio of tangents does
/// not depend on density).
pub(crate) fn factors(
    law: &Continuation,
    curve: &SmoothCurve,
    pre_strain: (f64, f64),
    strain_amplitude: (f64, f64),
) -> Result<[f64; 3], FoamError> {
    let (eps, eps_edge) = pre_strain;
    let (amp, amp_edge) = strain_amplitude;
    let tangent_ratio = if eps == eps_edge {
        1.0
    } else {
        if eps > curve.end_strain() {
            return Err(FoamError::Continuation(format!(
                "pre_strain {} is beyond the static curve's last point {}: no tangent modulus to continue the table from",
                crate::number::Short(eps),
                crate::number::Short(curve.end_strain())
            )));
        }
        let (_, at) = curve.stress_and_slope_pa(eps);
        let (_, at_edge) = curve.stress_and_slope_pa(eps_edge);
        if !(at > 0.0 && at_edge > 0.0 && at.is_finite() && at_edge.is_finite()) {
            return Err(FoamError::Continuation(format!(
                "the static curve's tangent is not positive at pre_strain {} ({} Pa) or at the table edge {} ({} Pa)",
                crate::number::Short(eps),
                crate::number::Short(at),
                crate::number::Short(eps_edge),
                crate::number::Short(at_edge)
            )));
        }
        at / at_edge
    };
    let factor = |m: &ModulusLaw| -> Result<f64, FoamError> {
        let p = if tangent_ratio == 1.0 {
            1.0
        } else {
            tangent_ratio.powf(m.pre_strain_exponent)
        };
        let a = if amp == amp_edge {
            1.0
        } else {
            m.amplitude.factor(amp, amp_edge)
        };
        let f = p * a;
        if f.is_finite() && f > 0.0 {
            Ok(f)
        } else {
            Err(FoamError::Continuation(format!(
                "the continuation factor at pre_strain {} and strain_amplitude {} is {f}",
                crate::number::Short(eps),
                crate::number::Short(amp)
            )))
        }
    };
    Ok([factor(&law.k)?, factor(&law.c1)?, factor(&law.excess)?])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn paper_curve() -> SmoothCurve {
        SmoothCurve::new(&crate::foam::static_curve::representative(), 1.0)
    }

    #[test]
    fn kraus_shape_limits_and_midpoint() {
        let k = Kraus::new(0.05, 0.5, 0.4).unwrap();
        // At a = a_c the second term is (1 − r)/2: K = 0.4 + 0.3.
        assert_relative_eq!(k.shape(0.05), 0.7, max_relative = 1e-15);
        assert_relative_eq!(k.shape(1e-12), 1.0, max_relative = 1e-9);
        assert_relative_eq!(k.shape(1e9), 0.4, max_relative = 1e-8);
        assert!(Kraus::new(0.05, 0.5, 1.2).is_err());
        assert!(Kraus::new(0.0, 0.5, 0.2).is_err());
        assert!(Kraus::new(0.05, -1.0, 0.2).is_err());
    }

    #[test]
    fn factors_are_one_at_the_edge_and_follow_the_tangent() {
        let curve = paper_curve();
        let law = Continuation::PROPORTIONAL;
        assert_eq!(factors(&law, &curve, (0.5, 0.5), (0.1, 0.1)).unwrap(), [1.0; 3]);
        // β = 1: the ratio of the smooth curve's tangents, taken from the curve itself.
        let f = factors(&law, &curve, (0.6, 0.5), (0.1, 0.1)).unwrap();
        let ratio = curve.stress_and_slope_pa(0.6).1 / curve.stress_and_slope_pa(0.5).1;
        assert!(ratio > 1.5, "densification stiffens: {ratio}");
        assert_eq!(f, [ratio; 3]);
        // The ratio tends to 1 as the point approaches the edge (continuity).
        let near = factors(&law, &curve, (0.5 + 1e-9, 0.5), (0.1, 0.1)).unwrap();
        assert_relative_eq!(near[0], 1.0, max_relative = 1e-6);
    }

    #[test]
    fn beyond_the_static_curve_is_refused_with_the_reason() {
        let e = factors(&Continuation::PROPORTIONAL, &paper_curve(), (0.85, 0.5), (0.1, 0.1)).unwrap_err();
        assert!(
            e.to_string().contains("beyond the static curve's last point 0.8"),
            "{e}"
        );
    }

    #[test]
    fn kraus_factor_is_bounded_both_ways() {
        let law = ModulusLaw::new(0.6, AmplitudeLaw::Kraus(Kraus::new(0.09, 0.65, 0.42).unwrap())).unwrap();
        let c = Continuation {
            k: law,
            c1: law,
            excess: law,
        };
        let curve = paper_curve();
        let small = factors(&c, &curve, (0.4, 0.4), (1e-9, 0.005)).unwrap()[0];
        let large = factors(&c, &curve, (0.4, 0.4), (1e6, 0.1)).unwrap()[0];
        let k = Kraus::new(0.09, 0.65, 0.42).unwrap();
        assert_relative_eq!(small, 1.0 / k.shape(0.005), max_relative = 1e-9);
        assert_relative_eq!(large, 0.42 / k.shape(0.1), max_relative = 1e-6);
        assert!(small > 1.0 && large < 1.0);
    }

    #[test]
    fn distance_is_zero_inside_and_one_a_table_width_away() {
        let e = [0.3, 0.4, 0.5];
        let a = [0.01, 0.1];
        assert_eq!(table_distance(0.4, 0.05, &e, &a), 0.0);
        assert_relative_eq!(table_distance(0.7, 0.05, &e, &a), 1.0, max_relative = 1e-12);
        assert_relative_eq!(table_distance(0.4, 0.001, &e, &a), 1.0, max_relative = 1e-12);
        assert_relative_eq!(table_distance(0.7, 1.0, &e, &a), 2f64.sqrt(), max_relative = 1e-12);
    }
}
