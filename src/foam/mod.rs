//! Polyurethane foam cushion material (Hou 2014, §3, Eqs. 2–7).
//!
//! About a static pre-compression ε0 the small-amplitude stress is σ = k ε + σV, with the fractional
//! Zener viscoelastic term σV + b D^α σV = C1 ε + C2 D^α ε. Its complex modulus is
//!
//! ```text
//!     G(ω) = k + (C1 + C2 (iω)^α) / (1 + b (iω)^α)       [Pa],   (iω)^α = ω^α e^{iαπ/2}
//! ```
//!
//! - [`static_curve`]: the piecewise-linear pseudo-static stress–strain curve that fixes ε0 from the
//!   seat load;
//! - [`zener`]: the fractional Zener law and its thermodynamic admissibility rules;
//! - [`table`]: the constants tabulated over (pre-strain, strain amplitude) and their interpolation;
//! - [`continuation`]: the constants outside the table, continued from its edge by the static
//!   curve's tangent (pre-strain) and a Kraus law (amplitude), admissible by construction;
//! - [`smooth_curve`]: the static curve as a C¹ monotone cubic, for the nonlinear cushion in time;
//! - [`modes`]: the fractional Zener law in time, as a spring plus Maxwell modes (memory-free);
//! - [`Foam`] (here): a named foam of a reference density, with density scaling of all moduli by
//!   (ρ/ρref)^n (Gibson–Ashby: n = 2 for open-cell foams), α and b kept.

pub mod continuation;
pub mod modes;
pub mod smooth_curve;
pub mod static_curve;
pub mod table;
pub mod zener;

pub use continuation::{AmplitudeLaw, Continuation, Extrapolated, Kraus, ModulusLaw};
pub use modes::{ModeBand, ModeSeries, ModeStepper};
pub use smooth_curve::SmoothCurve;
pub use static_curve::StaticCurve;
pub use table::{Clamped, OperatingPoint, OperatingTable, OutsideTable, TableRow};
pub use zener::FractionalZener;

use thiserror::Error;

/// The admissibility rules of the fractional Zener constants (Hou 2014, Eq. 7, and finiteness).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZenerRule {
    /// Every constant is a finite number.
    Finite,
    /// 0 < α < 1.
    AlphaInUnitInterval,
    /// b > 0.
    BPositive,
    /// C1 ≥ 0.
    C1NonNegative,
    /// k ≥ 0.
    KNonNegative,
    /// C2 ≥ b·C1 (the loss modulus is never negative).
    C2AtLeastBC1,
}

impl ZenerRule {
    /// The rule as it reads in messages.
    pub fn as_str(self) -> &'static str {
        match self {
            ZenerRule::Finite => "finite constants",
            ZenerRule::AlphaInUnitInterval => "0 < alpha < 1",
            ZenerRule::BPositive => "b > 0",
            ZenerRule::C1NonNegative => "C1 >= 0",
            ZenerRule::KNonNegative => "k >= 0",
            ZenerRule::C2AtLeastBC1 => "C2 >= b*C1",
        }
    }

    /// The study-file key of the constant the rule constrains (`None`: any of them).
    pub fn key(self) -> Option<&'static str> {
        match self {
            ZenerRule::Finite => None,
            ZenerRule::AlphaInUnitInterval => Some("alpha"),
            ZenerRule::BPositive => Some("b_s_alpha"),
            ZenerRule::C1NonNegative => Some("c1_pa"),
            ZenerRule::KNonNegative => Some("k_pa"),
            ZenerRule::C2AtLeastBC1 => Some("c2_pa_s_alpha"),
        }
    }
}

impl std::fmt::Display for ZenerRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Default Gibson–Ashby exponent for the modulus of an open-cell foam: E ∝ ρ².
pub const DEFAULT_DENSITY_EXPONENT: f64 = 2.0;

/// A foam parameter or operating point that breaks a rule.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FoamError {
    /// A fractional Zener constant violates an admissibility rule (thermodynamics: G'' ≥ 0).
    #[error("inadmissible fractional Zener constants: rule {rule} is broken ({detail})")]
    Inadmissible { rule: ZenerRule, detail: String },
    /// The static curve is malformed.
    #[error("static curve: {0}")]
    StaticCurve(String),
    /// A stress outside the static curve's range.
    #[error(
        "stress {} Pa is outside the static curve ({} .. {} Pa)",
        crate::number::Short(*stress_pa),
        crate::number::Short(*min_pa),
        crate::number::Short(*max_pa)
    )]
    StressOutsideCurve { stress_pa: f64, min_pa: f64, max_pa: f64 },
    /// The operating-point table is malformed.
    #[error("dynamic table: {0}")]
    Table(String),
    /// An operating point outside the table under the "error" policy.
    #[error(
        "{quantity} {} is outside the dynamic table ({} .. {}); set outside_table = \"extrapolate\" to continue the constants by the foam's continuation law, or \"clamp\" to clamp them, and flag the sample",
        crate::number::Short(*value),
        crate::number::Short(*min),
        crate::number::Short(*max)
    )]
    OutsideTable {
        quantity: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    /// The continuation law outside the table cannot be formed or applied at a point.
    #[error("continuation outside the dynamic table: {0}")]
    Continuation(String),
    /// A density or exponent that is not usable.
    #[error("{name} must be a finite number > 0, got {value}")]
    NotPositive { name: &'static str, value: f64 },
}

/// A foam grade: static curve and dynamic table measured at a reference density.
#[derive(Debug, Clone, PartialEq)]
pub struct Foam {
    name: String,
    reference_density_kg_per_m3: f64,
    density_exponent: f64,
    static_curve: StaticCurve,
    table: OperatingTable,
    /// The static curve made smooth at the reference density: the continuation's tangent.
    smooth_curve: SmoothCurve,
    continuation: Continuation,
}

impl Foam {
    /// A foam from its data measured at `reference_density_kg_per_m3`; `density_exponent` is n of
    /// (ρ/ρref)^n (finite, ≥ 0).
    pub fn new(
        name: impl Into<String>,
        reference_density_kg_per_m3: f64,
        density_exponent: f64,
        static_curve: StaticCurve,
        table: OperatingTable,
    ) -> Result<Self, FoamError> {
        if !(reference_density_kg_per_m3.is_finite() && reference_density_kg_per_m3 > 0.0) {
            return Err(FoamError::NotPositive {
                name: "density_kg_per_m3",
                value: reference_density_kg_per_m3,
            });
        }
        if !(density_exponent.is_finite() && density_exponent >= 0.0) {
            return Err(FoamError::NotPositive {
                name: "density_exponent",
                value: density_exponent,
            });
        }
        Ok(Self {
            name: name.into(),
            reference_density_kg_per_m3,
            density_exponent,
            smooth_curve: SmoothCurve::new(&static_curve, 1.0),
            static_curve,
            table,
            continuation: Continuation::PROPORTIONAL,
        })
    }

    /// The same foam with `continuation` as its law outside the table (without one, every
    /// modulus follows the static curve's tangent and the amplitude is held at the edge).
    pub fn with_continuation(mut self, continuation: Continuation) -> Self {
        self.continuation = continuation;
        self
    }

    /// The continuation law outside the table.
    pub fn continuation(&self) -> &Continuation {
        &self.continuation
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn reference_density_kg_per_m3(&self) -> f64 {
        self.reference_density_kg_per_m3
    }
    pub fn density_exponent(&self) -> f64 {
        self.density_exponent
    }
    /// Static curve at the reference density.
    pub fn static_curve(&self) -> &StaticCurve {
        &self.static_curve
    }
    /// Dynamic table at the reference density.
    pub fn table(&self) -> &OperatingTable {
        &self.table
    }

    /// Scale factor (ρ/ρref)^n of every modulus and static stress at density ρ.
    pub fn density_factor(&self, density_kg_per_m3: f64) -> Result<f64, FoamError> {
        if !(density_kg_per_m3.is_finite() && density_kg_per_m3 > 0.0) {
            return Err(FoamError::NotPositive {
                name: "density_kg_per_m3",
                value: density_kg_per_m3,
            });
        }
        let ratio = density_kg_per_m3 / self.reference_density_kg_per_m3;
        // A population study asks for one design's density several times per sample (pre-strain,
        // then every amplitude iterate): the last answer is kept per thread (same bits as powf).
        thread_local! {
            static LAST: std::cell::Cell<(u64, u64, f64)> = const { std::cell::Cell::new((u64::MAX, u64::MAX, f64::NAN)) };
        }
        let key = (ratio.to_bits(), self.density_exponent.to_bits());
        Ok(LAST.with(|last| {
            let (r, n, factor) = last.get();
            if (r, n) == key {
                factor
            } else {
                let factor = ratio.powf(self.density_exponent);
                last.set((key.0, key.1, factor));
                factor
            }
        }))
    }

    /// Pre-strain ε0 under a static stress σ0 at density ρ: the inverse of the scaled static curve,
    /// i.e. the inverse of the reference curve at σ0 / (ρ/ρref)^n.
    pub fn pre_strain(&self, stress_pa: f64, density_kg_per_m3: f64) -> Result<f64, FoamError> {
        let factor = self.density_factor(density_kg_per_m3)?;
        self.static_curve
            .strain_at_stress(stress_pa / factor)
            .map_err(|e| match e {
                FoamError::StressOutsideCurve { min_pa, max_pa, .. } => FoamError::StressOutsideCurve {
                    stress_pa,
                    min_pa: min_pa * factor,
                    max_pa: max_pa * factor,
                },
                other => other,
            })
    }

    /// Operating point at (ε0, amplitude) and density ρ: constants interpolated in the table (or,
    /// outside it under [`OutsideTable::Extrapolate`], continued from its edge by
    /// [`continuation`]), then every modulus (k, C1, C2) scaled by (ρ/ρref)^n.
    pub fn operating_point(
        &self,
        pre_strain: f64,
        strain_amplitude: f64,
        density_kg_per_m3: f64,
        policy: OutsideTable,
    ) -> Result<OperatingPoint, FoamError> {
        let factor = self.density_factor(density_kg_per_m3)?;
        let mut op = self.table.interpolate(pre_strain, strain_amplitude, policy)?;
        if let Some(x) = &op.extrapolated {
            let edge = |axis: Option<(f64, f64)>, v: f64| axis.map_or((v, v), |(_, e)| (v, e));
            let [fk, fc1, fe] = continuation::factors(
                &self.continuation,
                &self.smooth_curve,
                edge(x.pre_strain, pre_strain),
                edge(x.strain_amplitude, strain_amplitude),
            )?;
            let c = op.constants;
            let b = c.b_s_alpha();
            let excess = (c.c2_pa_s_alpha() - b * c.c1_pa()).max(0.0) * fe;
            let c1 = c.c1_pa() * fc1;
            op.constants = FractionalZener::new(c.k_pa() * fk, c.alpha(), b, c1, b * c1 + excess)?;
        }
        op.constants = op.constants.scaled(factor)?;
        Ok(op)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn foam(exponent: f64) -> Foam {
        let curve = StaticCurve::new(vec![0.0, 0.5, 1.0], vec![0.0, 1000.0, 3000.0]).unwrap();
        let row = |e, a, k| TableRow {
            pre_strain: e,
            strain_amplitude: a,
            constants: FractionalZener::new(k, 0.4, 0.02, 10_000.0, 3000.0).unwrap(),
        };
        let table = OperatingTable::new(vec![row(0.3, 0.05, 20_000.0), row(0.6, 0.05, 40_000.0)]).unwrap();
        Foam::new("test", 40.0, exponent, curve, table).unwrap()
    }

    #[test]
    fn density_scaling_scales_moduli_and_static_stress() {
        let f = foam(2.0);
        assert_relative_eq!(f.density_factor(60.0).unwrap(), 2.25, max_relative = 1e-14);
        // stress 1000 Pa at ρref is ε = 0.5; at 1.5 ρref the curve is 2.25× stiffer.
        assert_relative_eq!(f.pre_strain(1000.0, 40.0).unwrap(), 0.5, max_relative = 1e-14);
        assert_relative_eq!(f.pre_strain(2250.0, 60.0).unwrap(), 0.5, max_relative = 1e-14);
        let op0 = f.operating_point(0.5, 0.05, 40.0, OutsideTable::Error).unwrap();
        let op1 = f.operating_point(0.5, 0.05, 60.0, OutsideTable::Error).unwrap();
        assert_relative_eq!(op1.constants.k_pa(), 2.25 * op0.constants.k_pa(), max_relative = 1e-14);
        assert_relative_eq!(
            op1.constants.c1_pa(),
            2.25 * op0.constants.c1_pa(),
            max_relative = 1e-14
        );
        assert_relative_eq!(
            op1.constants.c2_pa_s_alpha(),
            2.25 * op0.constants.c2_pa_s_alpha(),
            max_relative = 1e-14
        );
        assert_eq!(op1.constants.alpha(), op0.constants.alpha());
        assert_eq!(op1.constants.b_s_alpha(), op0.constants.b_s_alpha());
    }

    /// Outside the table the constants continue from the edge: equal at the edge, stiffer into
    /// densification (the test curve's tangent doubles past ε = 0.5), admissible everywhere,
    /// density-scaled like the table, flagged with the distance; `Error` and `Clamp` unchanged.
    #[test]
    fn extrapolation_continues_from_the_edge_and_stays_admissible() {
        let f = foam(2.0);
        let edge = f.operating_point(0.6, 0.05, 40.0, OutsideTable::Error).unwrap();
        let just = f
            .operating_point(0.6 + 1e-9, 0.05, 40.0, OutsideTable::Extrapolate)
            .unwrap();
        assert_relative_eq!(just.constants.k_pa(), edge.constants.k_pa(), max_relative = 1e-6);
        assert!(just.extrapolated.is_some() && just.clamped.is_none());
        let far = f.operating_point(0.9, 0.05, 40.0, OutsideTable::Extrapolate).unwrap();
        assert!(far.constants.k_pa() > edge.constants.k_pa(), "{far:?}");
        let x = far.extrapolated.unwrap();
        assert_eq!(x.pre_strain, Some((0.9, 0.6)));
        assert_relative_eq!(x.distance, 1.0, max_relative = 1e-12);
        for e in [0.0, 0.05, 0.2, 0.65, 0.8, 0.95, 1.0] {
            for a in [1e-6, 1e-3, 0.05, 0.5, 5.0] {
                let c = f
                    .operating_point(e, a, 40.0, OutsideTable::Extrapolate)
                    .unwrap()
                    .constants;
                assert!(
                    c.c2_pa_s_alpha() >= c.b_s_alpha() * c.c1_pa() && c.k_pa() >= 0.0,
                    "{e} {a}: {c:?}"
                );
                assert!(c.loss_pa(30.0) >= 0.0);
            }
        }
        let dense = f.operating_point(0.9, 0.05, 60.0, OutsideTable::Extrapolate).unwrap();
        assert_relative_eq!(
            dense.constants.k_pa(),
            2.25 * far.constants.k_pa(),
            max_relative = 1e-12
        );
        // Beyond the static curve (it ends at ε = 1) there is no tangent: refused, with the reason.
        let e = f
            .operating_point(1.05, 0.05, 40.0, OutsideTable::Extrapolate)
            .unwrap_err();
        assert!(matches!(e, FoamError::Continuation(_)), "{e}");
        assert!(f.operating_point(0.9, 0.05, 40.0, OutsideTable::Error).is_err());
        let clamped = f.operating_point(0.9, 0.05, 40.0, OutsideTable::Clamp).unwrap();
        assert_eq!(clamped.constants, edge.constants);
        assert!(clamped.clamped.is_some() && clamped.extrapolated.is_none());
    }

    #[test]
    fn exponent_zero_changes_nothing() {
        let f = foam(0.0);
        assert_eq!(f.density_factor(80.0).unwrap(), 1.0);
        assert_eq!(f.pre_strain(1000.0, 80.0).unwrap(), f.pre_strain(1000.0, 40.0).unwrap());
        assert_eq!(
            f.operating_point(0.4, 0.05, 80.0, OutsideTable::Error).unwrap(),
            f.operating_point(0.4, 0.05, 40.0, OutsideTable::Error).unwrap()
        );
    }

    #[test]
    fn stress_outside_scaled_curve_reports_scaled_range() {
        let f = foam(2.0);
        match f.pre_strain(1.0e6, 60.0).unwrap_err() {
            FoamError::StressOutsideCurve { stress_pa, max_pa, .. } => {
                assert_eq!(stress_pa, 1.0e6);
                assert_relative_eq!(max_pa, 3000.0 * 2.25, max_relative = 1e-14);
            }
            e => panic!("unexpected {e}"),
        }
        assert!(f.density_factor(-1.0).is_err());
    }
}
