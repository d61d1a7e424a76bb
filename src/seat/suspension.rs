//! The seat suspension below the plate: a spring, a viscous damper, Coulomb friction, an optional
//! measured damper curve and bump stops at both ends of its stroke.
//!
//! The plate (mass ms, the suspended frame and cushion pan) rides on the suspension; the floor
//! drives the suspension's base. With z = x_plate − x_floor the suspension's extension about the
//! ride position (positive up) and v = ż, the suspension pushes the plate with
//!
//! ```text
//!     F(z, v) = −k z − c v − F_c sgn(v) − F_d(v) − F_stop(z, v)                        [N]
//!     F_stop  = k_e (z − d_up) + c_e v      for z > d_up          (extension stop)
//!             = k_e (z + d_down) + c_e v    for z < −d_down       (compression stop)
//! ```
//!
//! d_up and d_down are the clearances from the ride position to the stops ([`Clearances`]). With
//! `ride_position = "mid-travel"` (the weight adjustment of real seats) each occupant's static load
//! is taken up so the seat rests mid-stroke: d_up = d_down = travel/2. With a fixed preload P the
//! spring settles by (W − P)/k under the static load W (plate plus the occupant's seat load), so the
//! clearances differ, and an occupant for whom they leave no stroke rests on a stop (refused).
//!
//! **Frequency domain.** With the cushion–occupant dynamic mass M_c(ω) of Eq. 13 on the plate
//! (plate mass included), a linear suspension gives (seat-test.md §1)
//!
//! ```text
//!     T_s(ω) = x_p / x_f = (k + iωc) / (k + iωc − ω² M_c(ω))        floor → plate
//!     M_floor(ω) = T_s M_c,      T(ω) = T_s T_c                     floor → cushion top
//! ```
//!
//! k → ∞ returns the rigid mount exactly. Friction, the damper curve and the stops enter by
//! statistical linearisation under a Gaussian response (Roberts & Spanos, *Random Vibration and
//! Statistical Linearization*, Wiley 1990, ch. 5; Booton's equivalent gains): the equivalent
//! gains are E[F·v]/E[v²] and E[F·z]/E[z²] for the stationary Gaussian z and v of r.m.s. σ_z and
//! σ_v (which are independent, since E[z ż] = 0). In closed form:
//!
//! ```text
//!     c_eq = c + F_c √(2/π) / σ_v + E[F_d(v) v] / σ_v² + c_e (Q(d_up/σ_z) + Q(d_down/σ_z))
//!     k_eq = k + k_e (Q(d_up/σ_z) + Q(d_down/σ_z))          Q the Gaussian tail 1 − Φ
//! ```
//!
//! (the stop term: E[k_e (z − d) z; z > d] = k_e σ_z² Q(d/σ_z)). E[F_d(v) v] is a Gauss–Hermite
//! quadrature of the interpolated curve. σ_z and σ_v depend on the gains, so the caller iterates
//! ([`Suspension::equivalent`] is one step), as the cushion's strain amplitude is iterated.

use num_complex::Complex64;
use thiserror::Error;

/// A suspension value that breaks a rule.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SuspensionError {
    #[error("{name} must be a finite number > 0, got {value}")]
    NotPositive { name: &'static str, value: f64 },
    #[error("{name} must be a finite number >= 0, got {value}")]
    Negative { name: &'static str, value: f64 },
    #[error("damper: {0}")]
    Damper(String),
    #[error(
        "the seat rests on its {stop} stop: the static load {static_load_n:.1} N against the preload {preload_n:.1} N \
         deflects the spring by {deflection_m:.4} m, more than half the travel ({half_travel_m:.4} m)"
    )]
    RestsOnStop {
        stop: &'static str,
        static_load_n: f64,
        preload_n: f64,
        deflection_m: f64,
        half_travel_m: f64,
    },
}

/// Where the seat rests in its stroke.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RidePosition {
    /// Each occupant's static deflection is taken up (the weight adjustment): the seat rests at
    /// mid-stroke.
    MidTravel,
    /// A fixed spring preload, N, at mid-stroke: the seat settles by (W − P)/k.
    Preload { preload_n: f64 },
}

/// A measured damper: force against velocity, compression (v < 0) and rebound (v > 0) may differ.
/// The force opposes the motion: it has the sign of the velocity (F·v ≥ 0, a damper only
/// dissipates). Between points it is interpolated linearly, beyond them continued with the end
/// segments' slopes.
#[derive(Debug, Clone, PartialEq)]
pub struct DamperCurve {
    velocity_m_s: Vec<f64>,
    force_n: Vec<f64>,
    /// Each segment's slope dF/dv, N·s/m (computed once from the points).
    slope_n_s_per_m: Vec<f64>,
}

impl DamperCurve {
    /// Points with strictly increasing velocities (at least two), every force of its velocity's
    /// sign (zero at zero velocity) and finite.
    pub fn new(velocity_m_s: Vec<f64>, force_n: Vec<f64>) -> Result<Self, SuspensionError> {
        let bad = |m: String| Err(SuspensionError::Damper(m));
        if velocity_m_s.len() != force_n.len() {
            return bad(format!(
                "velocity_m_s has {} values and force_n {}: they pair up",
                velocity_m_s.len(),
                force_n.len()
            ));
        }
        if velocity_m_s.len() < 2 {
            return bad("needs at least two points".into());
        }
        if velocity_m_s.iter().chain(&force_n).any(|v| !v.is_finite()) {
            return bad("every value must be finite".into());
        }
        if let Some(w) = velocity_m_s.windows(2).find(|w| w[1] <= w[0]) {
            return bad(format!("velocity_m_s must increase strictly ({} then {})", w[0], w[1]));
        }
        if let Some((v, f)) = velocity_m_s
            .iter()
            .zip(&force_n)
            .find(|(v, f)| **v * **f < 0.0 || (**v == 0.0 && **f != 0.0))
        {
            return bad(format!(
                "force_n {f} at velocity {v} m/s pushes with the motion: a damper's force has the velocity's sign \
                 (positive in rebound, negative in compression), so it only dissipates"
            ));
        }
        let slope_n_s_per_m = (0..velocity_m_s.len() - 1)
            .map(|i| (force_n[i + 1] - force_n[i]) / (velocity_m_s[i + 1] - velocity_m_s[i]))
            .collect();
        let curve = DamperCurve {
            velocity_m_s,
            force_n,
            slope_n_s_per_m,
        };
        // Continued beyond the ends with the end slopes: those must not reverse the force's sign.
        let (first, last) = (curve.slope(0), curve.slope(curve.velocity_m_s.len() - 2));
        if first < 0.0 || last < 0.0 {
            return bad("the end segments must not fall (the curve is continued with their slopes)".into());
        }
        Ok(curve)
    }

    pub fn velocity_m_s(&self) -> &[f64] {
        &self.velocity_m_s
    }
    pub fn force_n(&self) -> &[f64] {
        &self.force_n
    }

    fn slope(&self, i: usize) -> f64 {
        self.slope_n_s_per_m[i]
    }

    /// The force at velocity `v` and its slope dF/dv.
    pub fn force_and_slope(&self, v: f64) -> (f64, f64) {
        let x = &self.velocity_m_s;
        let n = x.len();
        let i = x.partition_point(|&xi| xi <= v).clamp(1, n - 1) - 1;
        self.on_segment(i, v)
    }

    /// [`DamperCurve::force_and_slope`], looking first in the segment `hint` holds (and leaving
    /// there the segment used): a time integration moves along the curve a little per step, so the
    /// search is nearly always skipped. The value does not depend on the hint. (Inlined: the time
    /// step calls it on its serial chain, and a call spills every live register.)
    #[inline]
    pub fn force_and_slope_near(&self, v: f64, hint: &std::cell::Cell<usize>) -> (f64, f64) {
        let x = &self.velocity_m_s;
        let n = x.len();
        let h = hint.get();
        // Segment i serves (x[i], x[i+1]]'s left-closed range, the first and last also beyond the
        // ends (the search's clamp).
        let holds = h < n - 1 && (h == 0 || x[h] <= v) && (h == n - 2 || v < x[h + 1]);
        if holds {
            return self.on_segment(h, v);
        }
        let i = x.partition_point(|&xi| xi <= v).clamp(1, n - 1) - 1;
        hint.set(i);
        self.on_segment(i, v)
    }

    #[inline]
    fn on_segment(&self, i: usize, v: f64) -> (f64, f64) {
        let x = &self.velocity_m_s;
        let s = self.slope(i);
        // Points beyond the ends follow the end segment's slope; the curve holds 0 at v = 0 only
        // when a point says so, so the force is also clipped to the velocity's sign.
        let f = self.force_n[i] + s * (v - x[i]);
        if f * v < 0.0 { (0.0, 0.0) } else { (f, s) }
    }
}

/// The suspension of a seat, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Suspension {
    pub(crate) stiffness_n_per_m: f64,
    pub(crate) damping_n_s_per_m: f64,
    pub(crate) travel_m: f64,
    pub(crate) ride_position: RidePosition,
    pub(crate) end_stop_stiffness_n_per_m: f64,
    pub(crate) end_stop_damping_n_s_per_m: f64,
    pub(crate) friction_n: f64,
    pub(crate) damper: Option<DamperCurve>,
}

/// The stroke left from the ride position to each stop, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearances {
    /// Extension room (up, z > 0).
    pub extension_m: f64,
    /// Compression room (down, z < 0).
    pub compression_m: f64,
}

/// A linear (or linearised) suspension: a spring and a viscous damper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSuspension {
    pub stiffness_n_per_m: f64,
    pub damping_n_s_per_m: f64,
}

impl LinearSuspension {
    /// T_s(ω) = (k + iωc) / (k + iωc − ω² M_c) for the dynamic mass `m_c` on the plate.
    #[inline]
    pub fn transmissibility(&self, omega_rad_s: f64, m_c: Complex64) -> Complex64 {
        let z = Complex64::new(self.stiffness_n_per_m, omega_rad_s * self.damping_n_s_per_m);
        z / (z - m_c * (omega_rad_s * omega_rad_s))
    }
}

/// Gaussian tail Q(u) = P(X > u σ) for X ~ N(0, σ²).
fn gaussian_tail(u: f64) -> f64 {
    0.5 * libm::erfc(u / std::f64::consts::SQRT_2)
}

/// Nodes and weights of the 20-point Gauss–Hermite rule for E[g(X)], X ~ N(0, 1) (probabilists'
/// form, weights sum to 1), computed once by Golub–Welsch.
fn hermite_rule() -> &'static [(f64, f64)] {
    use std::sync::OnceLock;
    static RULE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    RULE.get_or_init(|| {
        // Jacobi matrix of the probabilists' Hermite polynomials: off-diagonal √k.
        let n = 20;
        let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
        for k in 1..n {
            let b = (k as f64).sqrt();
            m[(k, k - 1)] = b;
            m[(k - 1, k)] = b;
        }
        let eig = m.symmetric_eigen();
        let mut rule: Vec<(f64, f64)> = (0..n)
            .map(|i| (eig.eigenvalues[i], eig.eigenvectors[(0, i)].powi(2)))
            .collect();
        rule.sort_by(|a, b| a.0.total_cmp(&b.0));
        rule
    })
}

impl Suspension {
    /// A suspension from its parts; every stiffness, damping and force ≥ 0, the stiffness and
    /// travel > 0.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        stiffness_n_per_m: f64,
        damping_n_s_per_m: f64,
        travel_m: f64,
        ride_position: RidePosition,
        end_stop_stiffness_n_per_m: f64,
        end_stop_damping_n_s_per_m: f64,
        friction_n: f64,
        damper: Option<DamperCurve>,
    ) -> Result<Self, SuspensionError> {
        let positive = |name, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(SuspensionError::NotPositive { name, value })
            }
        };
        let non_negative = |name, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(SuspensionError::Negative { name, value })
            }
        };
        positive("stiffness_n_per_m", stiffness_n_per_m)?;
        non_negative("damping_n_s_per_m", damping_n_s_per_m)?;
        positive("travel_m", travel_m)?;
        non_negative("end_stop_stiffness_n_per_m", end_stop_stiffness_n_per_m)?;
        non_negative("end_stop_damping_n_s_per_m", end_stop_damping_n_s_per_m)?;
        non_negative("friction_n", friction_n)?;
        if let RidePosition::Preload { preload_n } = ride_position {
            non_negative("preload_n", preload_n)?;
        }
        Ok(Self {
            stiffness_n_per_m,
            damping_n_s_per_m,
            travel_m,
            ride_position,
            end_stop_stiffness_n_per_m,
            end_stop_damping_n_s_per_m,
            friction_n,
            damper,
        })
    }

    pub fn stiffness_n_per_m(&self) -> f64 {
        self.stiffness_n_per_m
    }
    pub fn damping_n_s_per_m(&self) -> f64 {
        self.damping_n_s_per_m
    }
    pub fn travel_m(&self) -> f64 {
        self.travel_m
    }
    pub fn ride_position(&self) -> RidePosition {
        self.ride_position
    }
    pub fn end_stop_stiffness_n_per_m(&self) -> f64 {
        self.end_stop_stiffness_n_per_m
    }
    pub fn end_stop_damping_n_s_per_m(&self) -> f64 {
        self.end_stop_damping_n_s_per_m
    }
    pub fn friction_n(&self) -> f64 {
        self.friction_n
    }
    pub fn damper(&self) -> Option<&DamperCurve> {
        self.damper.as_ref()
    }

    /// The same suspension with other spring, damping or travel (design variables).
    pub fn with_design(
        &self,
        stiffness_n_per_m: f64,
        damping_n_s_per_m: f64,
        travel_m: f64,
    ) -> Result<Self, SuspensionError> {
        Suspension::new(
            stiffness_n_per_m,
            damping_n_s_per_m,
            travel_m,
            self.ride_position,
            self.end_stop_stiffness_n_per_m,
            self.end_stop_damping_n_s_per_m,
            self.friction_n,
            self.damper.clone(),
        )
    }

    /// Whether the frequency domain is exact: no friction, no damper curve. (The stops are
    /// linearised by the probability of reaching them, which vanishes for small motion.)
    pub fn has_nonlinear_damping(&self) -> bool {
        self.friction_n > 0.0 || self.damper.is_some()
    }

    /// Whether nothing in it depends on the motion: no friction, no damper curve, no stops (whose
    /// linearisation depends on the travel). Its frequency-domain equivalent is then its
    /// [`Suspension::linear_part`], without a linearisation step.
    pub fn is_linear(&self) -> bool {
        !self.has_nonlinear_damping() && self.end_stop_stiffness_n_per_m == 0.0
    }

    /// The same suspension without friction, damper curve and stops: its spring and viscous
    /// damper on the same stroke and ride position.
    pub fn spring_and_damper(&self) -> Suspension {
        Suspension {
            end_stop_stiffness_n_per_m: 0.0,
            end_stop_damping_n_s_per_m: 0.0,
            friction_n: 0.0,
            damper: None,
            ..self.clone()
        }
    }

    /// The spring and viscous damper alone.
    pub fn linear_part(&self) -> LinearSuspension {
        LinearSuspension {
            stiffness_n_per_m: self.stiffness_n_per_m,
            damping_n_s_per_m: self.damping_n_s_per_m,
        }
    }

    /// The clearances to the stops under a static load (plate and the occupant's seat load), N.
    pub fn clearances(&self, static_load_n: f64) -> Result<Clearances, SuspensionError> {
        let half = 0.5 * self.travel_m;
        match self.ride_position {
            RidePosition::MidTravel => Ok(Clearances {
                extension_m: half,
                compression_m: half,
            }),
            RidePosition::Preload { preload_n } => {
                // Settling down by s = (W − P)/k from mid-stroke.
                let settle = (static_load_n - preload_n) / self.stiffness_n_per_m;
                if settle.abs() >= half {
                    return Err(SuspensionError::RestsOnStop {
                        stop: if settle > 0.0 { "compression" } else { "extension" },
                        static_load_n,
                        preload_n,
                        deflection_m: settle,
                        half_travel_m: half,
                    });
                }
                Ok(Clearances {
                    extension_m: half + settle,
                    compression_m: half - settle,
                })
            }
        }
    }

    /// One step of the statistical linearisation (module docs): the equivalent spring and damper
    /// for a Gaussian extension of r.m.s. `sigma_z_m` and velocity of r.m.s. `sigma_v_m_s`.
    pub fn equivalent(&self, clearances: &Clearances, sigma_z_m: f64, sigma_v_m_s: f64) -> LinearSuspension {
        let on_stop = if sigma_z_m > 0.0 {
            gaussian_tail(clearances.extension_m / sigma_z_m) + gaussian_tail(clearances.compression_m / sigma_z_m)
        } else {
            0.0
        };
        let mut c = self.damping_n_s_per_m + self.end_stop_damping_n_s_per_m * on_stop;
        if sigma_v_m_s > 0.0 {
            c += self.friction_n * (2.0 / std::f64::consts::PI).sqrt() / sigma_v_m_s;
            if let Some(d) = &self.damper {
                let e: f64 = hermite_rule()
                    .iter()
                    .map(|&(x, w)| {
                        let v = x * sigma_v_m_s;
                        w * d.force_and_slope(v).0 * v
                    })
                    .sum();
                c += e / (sigma_v_m_s * sigma_v_m_s);
            }
        } else if let Some(d) = &self.damper {
            // At rest: the curve's slope at zero.
            c += d.force_and_slope(0.0).1;
        }
        LinearSuspension {
            stiffness_n_per_m: self.stiffness_n_per_m + self.end_stop_stiffness_n_per_m * on_stop,
            damping_n_s_per_m: c,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn plain(k: f64, c: f64) -> Suspension {
        Suspension::new(k, c, 0.1, RidePosition::MidTravel, 0.0, 0.0, 0.0, None).unwrap()
    }

    #[test]
    fn transmissibility_of_a_rigid_mass_is_the_textbook_one() {
        // A rigid mass m: T_s = (k + iωc)/(k − ω²m + iωc); |T_s| = 1 at ω = √(2k/m) for any c,
        // and at ω = √(k/m), |T_s| = √(1 + (2ζ)²)/(2ζ).
        let (k, c, m) = (20_000.0, 600.0, 80.0);
        let s = plain(k, c).linear_part();
        let w = (2.0 * k / m).sqrt();
        assert_relative_eq!(
            s.transmissibility(w, Complex64::new(m, 0.0)).norm(),
            1.0,
            max_relative = 1e-12
        );
        let wn = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let expected = (1.0 + (2.0 * zeta).powi(2)).sqrt() / (2.0 * zeta);
        assert_relative_eq!(
            s.transmissibility(wn, Complex64::new(m, 0.0)).norm(),
            expected,
            max_relative = 1e-12
        );
        // Stiff mount: T_s → 1.
        let stiff = plain(1e15, 0.0).linear_part();
        assert!((stiff.transmissibility(30.0, Complex64::new(m, 5.0)) - 1.0).norm() < 1e-9);
    }

    #[test]
    fn friction_linearises_to_the_gaussian_gain() {
        let s = Suspension::new(1e4, 100.0, 0.1, RidePosition::MidTravel, 0.0, 0.0, 50.0, None).unwrap();
        let cl = s.clearances(700.0).unwrap();
        let eq = s.equivalent(&cl, 0.01, 0.2);
        assert_relative_eq!(
            eq.damping_n_s_per_m,
            100.0 + 50.0 * (2.0 / std::f64::consts::PI).sqrt() / 0.2,
            max_relative = 1e-12
        );
        assert_eq!(eq.stiffness_n_per_m, 1e4);
    }

    #[test]
    fn a_linear_damper_curve_adds_its_slope() {
        // F = 800 v (rebound) and 400 v (compression): E[F v]/E[v²] = (800 + 400)/2.
        let d = DamperCurve::new(vec![-1.0, 0.0, 1.0], vec![-400.0, 0.0, 800.0]).unwrap();
        let s = Suspension::new(1e4, 0.0, 0.1, RidePosition::MidTravel, 0.0, 0.0, 0.0, Some(d)).unwrap();
        let eq = s.equivalent(&s.clearances(700.0).unwrap(), 0.01, 0.3);
        assert_relative_eq!(eq.damping_n_s_per_m, 600.0, max_relative = 1e-9);
    }

    #[test]
    fn stops_linearise_by_the_chance_of_reaching_them() {
        let s = Suspension::new(1e4, 0.0, 0.1, RidePosition::MidTravel, 1e6, 0.0, 0.0, None).unwrap();
        let cl = s.clearances(700.0).unwrap();
        // σ_z = d: each stop is reached with probability Q(1) = 0.158655.
        let eq = s.equivalent(&cl, 0.05, 0.1);
        assert_relative_eq!(
            eq.stiffness_n_per_m,
            1e4 + 1e6 * 2.0 * 0.158_655_253_931_457,
            max_relative = 1e-9
        );
        // Small motion: the stops are not felt.
        assert_relative_eq!(
            s.equivalent(&cl, 1e-4, 0.1).stiffness_n_per_m,
            1e4,
            max_relative = 1e-12
        );
    }

    #[test]
    fn a_preload_moves_the_ride_position_and_may_rest_on_a_stop() {
        let s = Suspension::new(
            2e4,
            0.0,
            0.1,
            RidePosition::Preload { preload_n: 600.0 },
            1e6,
            0.0,
            0.0,
            None,
        )
        .unwrap();
        let cl = s.clearances(800.0).unwrap(); // settles 0.01 m
        assert_relative_eq!(cl.compression_m, 0.04, max_relative = 1e-12);
        assert_relative_eq!(cl.extension_m, 0.06, max_relative = 1e-12);
        let err = s.clearances(1700.0).unwrap_err();
        assert!(err.to_string().contains("compression stop"), "{err}");
    }

    #[test]
    fn bad_parts_are_refused() {
        assert!(Suspension::new(0.0, 0.0, 0.1, RidePosition::MidTravel, 0.0, 0.0, 0.0, None).is_err());
        assert!(Suspension::new(1e4, -1.0, 0.1, RidePosition::MidTravel, 0.0, 0.0, 0.0, None).is_err());
        assert!(Suspension::new(1e4, 0.0, 0.0, RidePosition::MidTravel, 0.0, 0.0, 0.0, None).is_err());
        assert!(DamperCurve::new(vec![0.0, 1.0], vec![0.0]).is_err());
        assert!(DamperCurve::new(vec![1.0, 0.0], vec![1.0, 0.0]).is_err());
        let e = DamperCurve::new(vec![-1.0, 1.0], vec![100.0, 200.0]).unwrap_err();
        assert!(e.to_string().contains("only dissipates"), "{e}");
    }

    /// The hinted lookup gives the search's values bit for bit, whatever the hint holds.
    #[test]
    fn the_hinted_damper_lookup_is_the_search() {
        let d = DamperCurve::new(vec![-1.0, -0.1, 0.0, 0.1, 1.0], vec![-450.0, -60.0, 0.0, 80.0, 800.0]).unwrap();
        let hint = std::cell::Cell::new(0);
        for i in -3000..=3000 {
            let v = i as f64 * 7e-4;
            for h in [hint.get(), 0, 1, 2, 3, 7] {
                let probe = std::cell::Cell::new(h);
                assert_eq!(d.force_and_slope_near(v, &probe), d.force_and_slope(v), "{v} from {h}");
            }
            assert_eq!(d.force_and_slope_near(v, &hint), d.force_and_slope(v), "{v}");
        }
        for v in [-1.0, -0.1, 0.0, 0.1, 1.0, f64::NAN] {
            let probe = std::cell::Cell::new(2);
            let (a, b) = (d.force_and_slope_near(v, &probe), d.force_and_slope(v));
            assert!(a == b || (a.0.is_nan() && b.0.is_nan()), "{v}");
        }
    }

    #[test]
    fn hermite_rule_integrates_gaussian_moments() {
        let r = hermite_rule();
        let m = |p: i32| r.iter().map(|(x, w)| w * x.powi(p)).sum::<f64>();
        assert_relative_eq!(m(0), 1.0, max_relative = 1e-12);
        assert_relative_eq!(m(2), 1.0, max_relative = 1e-12);
        assert_relative_eq!(m(4), 3.0, max_relative = 1e-10);
        assert_relative_eq!(m(6), 15.0, max_relative = 1e-9);
    }
}
