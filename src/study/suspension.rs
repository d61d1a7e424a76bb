//! `[suspension]`: the seat suspension below the plate, as a study states it, and the frequency-domain
//! stage that puts a resolved cushion on it.
//!
//! The model is [`crate::seat::Suspension`]. In the frequency domain the suspension's friction,
//! damper curve and end stops are linearised under the response to the study's input
//! (`[excitation]`, or the `[signal]`'s periodogram lines) by statistical linearisation
//! ([`crate::seat::Suspension::equivalent`]), iterated to a fixed point as the cushion's strain
//! amplitude is ([`super::amplitude`]):
//!
//! ```text
//!     σ_z² = Σ d_i |T_s(f_i) − 1|²,   σ_v² = Σ d_i (2πf_i)² |T_s(f_i) − 1|²     (extension, velocity)
//!     (k_eq, c_eq) = equivalent(σ_z, σ_v),  T_s from (k_eq, c_eq) and M_c
//! ```
//!
//! with d_i the input's floor-displacement weights. Without an input there is nothing to
//! linearise about: a suspension with friction or a damper curve is then refused at load, and end
//! stops are not felt (the linear part alone).
//!
//! Each occupant's clearances to the stops follow from its static load W = M_c(0)·g (the plate and
//! the occupant's seat load) and the ride position ([`crate::seat::Suspension::clearances`]).

use super::amplitude::StrainInput;
use super::spec::{RawRidePosition, RawSuspension};
use super::{Checker, KeyPath, StudyError};
use crate::seat::{Clearances, DamperCurve, LinearSuspension, RidePosition, STANDARD_GRAVITY_M_PER_S2, Suspension};
use num_complex::Complex64;

/// Relative change of (k_eq, c_eq) at which the linearisation stops.
pub const TOLERANCE: f64 = 1e-7;
/// Steps before the linearisation is declared non-convergent.
pub const MAX_ITERATIONS: usize = 200;

/// The suspension linearised under an input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearised {
    pub equivalent: LinearSuspension,
    /// R.m.s. extension about the ride position, m.
    pub rms_travel_m: f64,
    /// R.m.s. extension velocity, m/s.
    pub rms_velocity_m_s: f64,
    /// Linearisation steps (0: no input to linearise about, the linear part alone; 1: nothing
    /// depended on the motion, exact).
    pub iterations: u32,
    /// The stroke to each stop from the occupant's ride position.
    pub clearances: Clearances,
}

impl Linearised {
    /// How the frequency domain treated the suspension, for tables and the terminal.
    pub fn method(&self) -> &'static str {
        match self.iterations {
            0 => "linear part (no input to linearise about)",
            1 => "exact (linear)",
            _ => "statistical linearisation",
        }
    }
}

/// The static load on the suspension of a seat whose plate sees the dynamic mass M_c(0), N.
pub fn static_load_n(plate_static_mass_kg: f64) -> f64 {
    plate_static_mass_kg * STANDARD_GRAVITY_M_PER_S2
}

/// The r.m.s. extension and velocity for T_s on `omega`, weights `d`.
fn rms_motion(s: &LinearSuspension, omega: &[f64], m_c: &[Complex64], d: &[f64]) -> (f64, f64) {
    let (mut z2, mut v2) = (0.0, 0.0);
    for ((&w, &m), &di) in omega.iter().zip(m_c).zip(d) {
        let rel = (s.transmissibility(w, m) - 1.0).norm_sqr() * di;
        z2 += rel;
        v2 += rel * w * w;
    }
    (z2.sqrt(), v2.sqrt())
}

/// Linearise `suspension` (clearances `clearances`) for the plate dynamic mass `m_c` at the
/// input's nodes (`omega`, rad/s) under its displacement weights `d` (module docs). The linear
/// part is returned at once when nothing depends on the motion.
pub fn linearise(
    suspension: &Suspension,
    clearances: &Clearances,
    omega: &[f64],
    m_c: &[Complex64],
    d: &[f64],
) -> Result<Linearised, String> {
    linearise_with(suspension, clearances, |s| rms_motion(s, omega, m_c, d))
}

/// [`linearise`] with the r.m.s. extension and velocity of a candidate (k_eq, c_eq) given by
/// `rms_motion` (the amplitude iteration's kernel pass,
/// [`CurveKernel::mounted_sums`](crate::seat::CurveKernel::mounted_sums)). Its last call is
/// with the returned equivalent; a linear suspension (no friction, damper curve or stops) takes
/// one call and no iteration.
pub fn linearise_with(
    suspension: &Suspension,
    clearances: &Clearances,
    mut rms_motion: impl FnMut(&LinearSuspension) -> (f64, f64),
) -> Result<Linearised, String> {
    let mut eq = suspension.linear_part();
    let (mut sz, mut sv) = rms_motion(&eq);
    if suspension.is_linear() {
        return Ok(Linearised {
            equivalent: eq,
            rms_travel_m: sz,
            rms_velocity_m_s: sv,
            iterations: 1,
            clearances: *clearances,
        });
    }
    for iteration in 1..=MAX_ITERATIONS {
        let next = suspension.equivalent(clearances, sz, sv);
        let change = ((next.stiffness_n_per_m - eq.stiffness_n_per_m) / eq.stiffness_n_per_m)
            .abs()
            .max((next.damping_n_s_per_m - eq.damping_n_s_per_m).abs() / eq.damping_n_s_per_m.max(1e-9));
        // Damped after the first steps: c_eq and σ_v pull against each other.
        eq = if iteration > 10 {
            LinearSuspension {
                stiffness_n_per_m: 0.5 * (eq.stiffness_n_per_m + next.stiffness_n_per_m),
                damping_n_s_per_m: 0.5 * (eq.damping_n_s_per_m + next.damping_n_s_per_m),
            }
        } else {
            next
        };
        (sz, sv) = rms_motion(&eq);
        if !(sz.is_finite() && sv.is_finite()) {
            return Err("the suspension's linearised response is not finite".into());
        }
        if change <= TOLERANCE {
            return Ok(Linearised {
                equivalent: eq,
                rms_travel_m: sz,
                rms_velocity_m_s: sv,
                iterations: iteration as u32,
                clearances: *clearances,
            });
        }
    }
    Err(format!(
        "the suspension's statistical linearisation did not converge in {MAX_ITERATIONS} steps"
    ))
}

/// [`linearise`] on a [`StrainInput`]'s nodes for M_c given by `plate_mass` at each node's ω.
pub fn linearise_on<I: StrainInput + ?Sized>(
    suspension: &Suspension,
    clearances: &Clearances,
    input: &I,
    plate_mass: impl Fn(f64) -> Complex64,
) -> Result<Linearised, String> {
    let omega: Vec<f64> = input
        .nodes_hz()
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    let m_c: Vec<Complex64> = omega.iter().map(|&w| plate_mass(w)).collect();
    linearise(suspension, clearances, &omega, &m_c, input.displacement_weights())
}

impl Checker<'_> {
    /// `[suspension]`, checked; `has_input`: the study has an `[excitation]` or a `[signal]` to
    /// linearise friction and a damper curve about.
    pub(crate) fn suspension(&self, raw: &RawSuspension, has_input: bool) -> Result<Suspension, StudyError> {
        let k = KeyPath::root().key("suspension");
        let ride_position = match &raw.ride_position {
            RawRidePosition::MidTravel => RidePosition::MidTravel,
            RawRidePosition::Name(n) if n.trim() == "mid-travel" => RidePosition::MidTravel,
            RawRidePosition::Name(n) => {
                return Err(self.error(
                    &k.key("ride_position"),
                    format!("must be \"mid-travel\" or {{ preload_n = … }}, got \"{n}\""),
                ));
            }
            RawRidePosition::Preload { preload_n } => RidePosition::Preload {
                preload_n: self.non_negative(&k.key("ride_position").key("preload_n"), *preload_n)?,
            },
        };
        let stiffness = self.positive(&k.key("stiffness_n_per_m"), raw.stiffness_n_per_m)?;
        let damping = self.non_negative(&k.key("damping_n_s_per_m"), raw.damping_n_s_per_m)?;
        let travel = self.positive(&k.key("travel_m"), raw.travel_m)?;
        if travel > 0.5 {
            self.warn(
                &k.key("travel_m"),
                format!("{travel} m is a total stroke beyond any seat suspension's (typically 0.05–0.2 m): millimetres meant?"),
            );
        }
        let end_stop = match raw.end_stop_stiffness_n_per_m {
            Some(v) => self.non_negative(&k.key("end_stop_stiffness_n_per_m"), v)?,
            None => {
                return Err(self.error(
                    &k.key("end_stop_stiffness_n_per_m"),
                    "is required (N/m, the bump stops at both ends of the travel; 0 for none)",
                ));
            }
        };
        let end_stop_damping =
            self.non_negative(&k.key("end_stop_damping_n_s_per_m"), raw.end_stop_damping_n_s_per_m)?;
        let friction = self.non_negative(&k.key("friction_n"), raw.friction_n)?;
        let damper = raw
            .damper
            .as_ref()
            .map(|d| DamperCurve::new(d.velocity_m_s.clone(), d.force_n.clone()))
            .transpose()
            .map_err(|e| self.error(&k.key("damper"), e.to_string()))?;
        if !has_input {
            for (key, set) in [("friction_n", friction > 0.0), ("damper", damper.is_some())] {
                if set {
                    return Err(self.error(
                        &k.key(key),
                        "enters the frequency domain by a linearisation about the response to an input, so the study \
                         needs an [excitation] or a [signal]",
                    ));
                }
            }
        }
        Suspension::new(
            stiffness,
            damping,
            travel,
            ride_position,
            end_stop,
            end_stop_damping,
            friction,
            damper,
        )
        .map_err(|e| self.error(&k, e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A rigid mass on friction only, driven by one line: the fixed point c_eq = F√(2/π)/σ_v holds
    /// at the returned gains.
    #[test]
    fn friction_linearisation_reaches_its_fixed_point() {
        let s = Suspension::new(10_000.0, 0.0, 0.2, RidePosition::MidTravel, 0.0, 0.0, 40.0, None).unwrap();
        let cl = s.clearances(1000.0).unwrap();
        let omega = [2.0 * std::f64::consts::PI * 2.0];
        let m = [Complex64::new(100.0, 0.0)];
        let d = [1e-4]; // 1 cm r.m.s. floor displacement
        let lin = linearise(&s, &cl, &omega, &m, &d).unwrap();
        let expected = 40.0 * (2.0 / std::f64::consts::PI).sqrt() / lin.rms_velocity_m_s;
        assert_relative_eq!(lin.equivalent.damping_n_s_per_m, expected, max_relative = 1e-6);
        assert!(lin.iterations > 1);
    }

    #[test]
    fn a_linear_suspension_needs_no_iteration() {
        let s = Suspension::new(10_000.0, 500.0, 0.2, RidePosition::MidTravel, 0.0, 0.0, 0.0, None).unwrap();
        let cl = s.clearances(1000.0).unwrap();
        let lin = linearise(&s, &cl, &[10.0], &[Complex64::new(100.0, 0.0)], &[1e-4]).unwrap();
        assert_eq!(lin.equivalent, s.linear_part());
        assert_eq!(lin.iterations, 1);
    }
}
