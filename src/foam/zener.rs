//! The fractional Zener viscoelastic law of the cushion foam (Hou 2014, Eqs. 2–4 and 7).
//!
//! ```text
//!     σ = k ε + σV,     σV + b D^α σV = C1 ε + C2 D^α ε          (Riemann–Liouville D^α)
//!     G(ω) = k + (C1 + C2 (iω)^α) / (1 + b (iω)^α),   (iω)^α = ω^α e^{iαπ/2}
//! ```
//!
//! Units: k, C1 in Pa; C2 in Pa·s^α; b in s^α; α dimensionless. Storage modulus G' = Re G, loss
//! modulus G'' = Im G. Limits: G(0) = k + C1, G(∞) = k + C2/b.
//!
//! Admissibility (thermodynamics, paper Eq. 7; it makes G''(ω) ≥ 0 at every ω):
//! 0 < α < 1, b > 0, C1 ≥ 0, k ≥ 0, C2 ≥ b·C1. Indeed
//! Im[(C1 + C2 w)/(1 + b w)] = (C2 − b C1) Im w / |1 + b w|² with Im w = ω^α sin(απ/2) ≥ 0.

use super::{FoamError, ZenerRule};
use num_complex::Complex64;
use std::f64::consts::FRAC_PI_2;

/// Checked fractional Zener constants at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FractionalZener {
    k_pa: f64,
    alpha: f64,
    b_s_alpha: f64,
    c1_pa: f64,
    c2_pa_s_alpha: f64,
    /// (cos, sin) of απ/2, the phase of (iω)^α at every ω (a function of α alone).
    phase: (f64, f64),
}

/// (cos απ/2, sin απ/2), the phase of (iω)^α. The last α is remembered per thread: a study
/// builds a law for every sample and amplitude step, nearly always with the same α.
fn phase(alpha: f64) -> (f64, f64) {
    thread_local! {
        static LAST: std::cell::Cell<(f64, (f64, f64))> = const { std::cell::Cell::new((f64::NAN, (f64::NAN, f64::NAN))) };
    }
    LAST.with(|last| {
        let (a, p) = last.get();
        if a == alpha {
            return p;
        }
        let angle = alpha * FRAC_PI_2;
        let p = (angle.cos(), angle.sin());
        last.set((alpha, p));
        p
    })
}

impl FractionalZener {
    /// Constants checked against the admissibility rules; the error names the broken rule and the
    /// offending value(s).
    pub fn new(k_pa: f64, alpha: f64, b_s_alpha: f64, c1_pa: f64, c2_pa_s_alpha: f64) -> Result<Self, FoamError> {
        let bad = |rule: ZenerRule, detail: String| Err(FoamError::Inadmissible { rule, detail });
        for (name, v) in [
            ("k_pa", k_pa),
            ("alpha", alpha),
            ("b_s_alpha", b_s_alpha),
            ("c1_pa", c1_pa),
            ("c2_pa_s_alpha", c2_pa_s_alpha),
        ] {
            if !v.is_finite() {
                return bad(ZenerRule::Finite, format!("{name} = {v}"));
            }
        }
        if !(alpha > 0.0 && alpha < 1.0) {
            return bad(ZenerRule::AlphaInUnitInterval, format!("alpha = {alpha}"));
        }
        if b_s_alpha <= 0.0 {
            return bad(ZenerRule::BPositive, format!("b_s_alpha = {b_s_alpha}"));
        }
        if c1_pa < 0.0 {
            return bad(ZenerRule::C1NonNegative, format!("c1_pa = {c1_pa}"));
        }
        if k_pa < 0.0 {
            return bad(ZenerRule::KNonNegative, format!("k_pa = {k_pa}"));
        }
        // A relative slack of a few ulps keeps constants that sit exactly on the boundary
        // C2 = b·C1 (a purely elastic foam) admissible after rounding.
        if c2_pa_s_alpha < b_s_alpha * c1_pa * (1.0 - 4.0 * f64::EPSILON) {
            return bad(
                ZenerRule::C2AtLeastBC1,
                format!(
                    "c2_pa_s_alpha = {c2_pa_s_alpha} < b_s_alpha * c1_pa = {}",
                    b_s_alpha * c1_pa
                ),
            );
        }
        Ok(Self {
            k_pa,
            alpha,
            b_s_alpha,
            c1_pa,
            c2_pa_s_alpha,
            phase: phase(alpha),
        })
    }

    pub fn k_pa(&self) -> f64 {
        self.k_pa
    }
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    pub fn b_s_alpha(&self) -> f64 {
        self.b_s_alpha
    }
    pub fn c1_pa(&self) -> f64 {
        self.c1_pa
    }
    pub fn c2_pa_s_alpha(&self) -> f64 {
        self.c2_pa_s_alpha
    }

    /// The same law with k, C1 and C2 multiplied by `factor` (> 0); α and b kept.
    pub fn scaled(&self, factor: f64) -> Result<Self, FoamError> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(FoamError::NotPositive {
                name: "modulus scale factor",
                value: factor,
            });
        }
        Self::new(
            self.k_pa * factor,
            self.alpha,
            self.b_s_alpha,
            self.c1_pa * factor,
            self.c2_pa_s_alpha * factor,
        )
    }

    /// (iω)^α = ω^α e^{iαπ/2}: one `powf` per frequency, shared by every law with the same α.
    #[inline]
    pub fn fractional_power(alpha: f64, omega_rad_s: f64) -> Complex64 {
        Complex64::from_polar(omega_rad_s.powf(alpha), alpha * FRAC_PI_2)
    }

    /// G from a precomputed w = (iω)^α.
    #[inline]
    pub fn modulus_from_power(&self, w: Complex64) -> Complex64 {
        let num = Complex64::new(self.c1_pa, 0.0) + w * self.c2_pa_s_alpha;
        let den = Complex64::new(1.0, 0.0) + w * self.b_s_alpha;
        num / den + self.k_pa
    }

    /// Complex dynamic modulus G(ω) in Pa. The phase of (iω)^α is kept with the law, so this
    /// computes the same value as [`FractionalZener::fractional_power`] with one `powf` and no
    /// trigonometry.
    pub fn modulus_pa(&self, omega_rad_s: f64) -> Complex64 {
        self.modulus_from_power(self.power(omega_rad_s))
    }

    /// (iω)^α of this law's α, with its kept phase (one `powf`).
    #[inline]
    pub fn power(&self, omega_rad_s: f64) -> Complex64 {
        let r = omega_rad_s.powf(self.alpha);
        Complex64::new(r * self.phase.0, r * self.phase.1)
    }

    /// Storage modulus G'(ω) = Re G, Pa.
    pub fn storage_pa(&self, omega_rad_s: f64) -> f64 {
        self.modulus_pa(omega_rad_s).re
    }

    /// Loss modulus G''(ω) = Im G, Pa.
    pub fn loss_pa(&self, omega_rad_s: f64) -> f64 {
        self.modulus_pa(omega_rad_s).im
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// model.md §4, (ε0 0.5, amplitude 0.1).
    fn law() -> FractionalZener {
        FractionalZener::new(40_000.0, 0.4, 0.02, 16_000.0, 4603.0).unwrap()
    }

    #[test]
    fn modulus_with_the_kept_phase_equals_the_polar_power() {
        let g = law();
        for w in [0.0, 0.3, 1.0, 31.4, 500.0, 1e6] {
            let polar = g.modulus_from_power(FractionalZener::fractional_power(g.alpha(), w));
            assert_eq!(g.modulus_pa(w), polar, "at {w} rad/s");
        }
    }

    #[test]
    fn limits_at_zero_and_infinity() {
        let g = law();
        assert_relative_eq!(g.modulus_pa(0.0).re, 56_000.0, max_relative = 1e-14);
        assert_eq!(g.modulus_pa(0.0).im, 0.0);
        let g_inf = g.modulus_pa(1e40);
        assert_relative_eq!(g_inf.re, 40_000.0 + 4603.0 / 0.02, max_relative = 1e-6);
    }

    #[test]
    fn each_rule_is_enforced_and_named() {
        let rule = |r: Result<FractionalZener, FoamError>| match r {
            Err(FoamError::Inadmissible { rule, .. }) => rule.as_str(),
            other => panic!("expected inadmissible, got {other:?}"),
        };
        assert_eq!(rule(FractionalZener::new(1.0, 1.2, 0.02, 1.0, 1.0)), "0 < alpha < 1");
        assert_eq!(rule(FractionalZener::new(1.0, 0.0, 0.02, 1.0, 1.0)), "0 < alpha < 1");
        assert_eq!(rule(FractionalZener::new(1.0, 0.4, 0.0, 1.0, 1.0)), "b > 0");
        assert_eq!(rule(FractionalZener::new(1.0, 0.4, 0.02, -1.0, 1.0)), "C1 >= 0");
        assert_eq!(rule(FractionalZener::new(-1.0, 0.4, 0.02, 1.0, 1.0)), "k >= 0");
        assert_eq!(rule(FractionalZener::new(1.0, 0.4, 0.02, 1000.0, 19.0)), "C2 >= b*C1");
        assert_eq!(
            rule(FractionalZener::new(f64::NAN, 0.4, 0.02, 1.0, 1.0)),
            "finite constants"
        );
        // On the boundary C2 = b·C1 the foam is elastic: admissible, G'' = 0.
        let elastic = FractionalZener::new(1.0, 0.4, 0.02, 1000.0, 20.0).unwrap();
        assert!(elastic.loss_pa(30.0).abs() < 1e-9);
    }

    proptest! {
        /// Passivity: every admissible law has G'' ≥ 0 at every frequency.
        #[test]
        fn admissible_laws_are_passive(
            k in 0.0f64..1e5, alpha in 0.01f64..0.99, b in 1e-4f64..1.0,
            c1 in 0.0f64..1e5, excess in 0.0f64..1e4, f in 1e-3f64..1e3,
        ) {
            let g = FractionalZener::new(k, alpha, b, c1, b * c1 + excess).unwrap();
            prop_assert!(g.loss_pa(2.0 * std::f64::consts::PI * f) >= -1e-9 * (k + c1 + 1.0));
        }
    }
}
