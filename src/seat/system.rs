//! The occupant–cushion–plate system and Eq. 13 at one frequency (Hou 2014, §4, Eqs. 8–13).
//!
//! A [`SeatSystem`] is a body (any [`BodyModel`]) on an optional [`Cushion`] on a plate of mass ms.
//! With H(ω) the body's apparent mass and G(ω) the foam's complex modulus (Pa), a cushion of
//! thickness h (m) and contact area S (m²) gives
//!
//! ```text
//!     M(ω) = ms + H(ω) / (1 − ω² h H(ω) / (S G(ω)))          [kg]       (Eq. 13)
//!     T(ω) = Z0 / Zs = 1 / (1 − ω² h H(ω) / (S G(ω)))
//! ```
//!
//! [`SeatSystem::response`] is that formula; [`SeatSystem::response_sq`] gives |M|² and |T|² in the
//! batch kernel's algebra (H = A/B, G = P/D, one real division per magnitude), which is what the peak
//! search maximises. Without a cushion (the rigid seat) M = ms + H and T = 1.
//!
//! On a suspension ([`SeatSystem::with_suspension`], a linear or linearised
//! [`LinearSuspension`]) the plate is no longer the floor: with M_c and T_c the values above,
//! T_s = (k + iωc)/(k + iωc − ω² M_c) and the floor sees M = T_s·M_c, the cushion top T = T_s·T_c
//! ([`super::suspension`]). [`SeatSystem::response_parts`] gives the three factors apart.

use super::kernel::passes::{CoupledConstants, SuspensionConstants, closing_terms, plate_numerator, suspended_sq};
use super::suspension::LinearSuspension;
use crate::body::BodyModel;
use crate::foam::FractionalZener;
use num_complex::Complex64;
use thiserror::Error;

/// Standard acceleration of gravity, m/s² (CGPM 1901; ISO 80000-3).
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.80665;

/// A seat-geometry value that breaks a rule.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SeatError {
    #[error("{name} must be a finite number > 0, got {value}")]
    NotPositive { name: &'static str, value: f64 },
    #[error("{name} must be a finite number >= 0, got {value}")]
    Negative { name: &'static str, value: f64 },
}

/// The foam layer at its operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cushion {
    pub(super) thickness_m: f64,
    pub(super) contact_area_m2: f64,
    pub(super) law: FractionalZener,
}

impl Cushion {
    /// A cushion of thickness h (≥ 0; h = 0 is the rigid limit) and contact area S (> 0).
    pub fn new(thickness_m: f64, contact_area_m2: f64, law: FractionalZener) -> Result<Self, SeatError> {
        if !(thickness_m.is_finite() && thickness_m >= 0.0) {
            return Err(SeatError::Negative {
                name: "thickness_m",
                value: thickness_m,
            });
        }
        if !(contact_area_m2.is_finite() && contact_area_m2 > 0.0) {
            return Err(SeatError::NotPositive {
                name: "contact_area_m2",
                value: contact_area_m2,
            });
        }
        Ok(Self {
            thickness_m,
            contact_area_m2,
            law,
        })
    }
    pub fn thickness_m(&self) -> f64 {
        self.thickness_m
    }
    pub fn contact_area_m2(&self) -> f64 {
        self.contact_area_m2
    }
    pub fn law(&self) -> &FractionalZener {
        &self.law
    }
}

/// Body on an optional cushion on a seat plate.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatSystem<B> {
    body: B,
    plate_mass_kg: f64,
    cushion: Option<Cushion>,
    /// The (linearised) suspension below the plate; `None`: the plate moves with the floor.
    suspension: Option<LinearSuspension>,
}

/// The factors of a suspended seat's response at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseParts {
    /// M_c: the plate's apparent mass (Eq. 13, plate included), kg.
    pub plate_apparent_mass_kg: Complex64,
    /// T_c: plate → cushion top.
    pub cushion_transmissibility: Complex64,
    /// T_s: floor → plate (1 without a suspension).
    pub suspension_transmissibility: Complex64,
}

impl<B: BodyModel> SeatSystem<B> {
    /// `cushion = None` is the rigid seat: M = ms + H, T = 1.
    pub fn new(body: B, plate_mass_kg: f64, cushion: Option<Cushion>) -> Result<Self, SeatError> {
        if !(plate_mass_kg.is_finite() && plate_mass_kg >= 0.0) {
            return Err(SeatError::Negative {
                name: "plate_mass_kg",
                value: plate_mass_kg,
            });
        }
        Ok(Self {
            body,
            plate_mass_kg,
            cushion,
            suspension: None,
        })
    }

    /// The same seat on a (linearised) suspension, or on the floor with `None`.
    pub fn with_suspension(mut self, suspension: Option<LinearSuspension>) -> Self {
        self.suspension = suspension;
        self
    }

    pub fn suspension(&self) -> Option<&LinearSuspension> {
        self.suspension.as_ref()
    }

    /// M_c, T_c and T_s at one frequency (module docs).
    pub fn response_parts(&self, omega_rad_s: f64) -> ResponseParts {
        let (m, t) = self.plate_response(omega_rad_s);
        ResponseParts {
            plate_apparent_mass_kg: m,
            cushion_transmissibility: t,
            suspension_transmissibility: self
                .suspension
                .map_or(Complex64::new(1.0, 0.0), |s| s.transmissibility(omega_rad_s, m)),
        }
    }

    pub fn body(&self) -> &B {
        &self.body
    }
    pub fn plate_mass_kg(&self) -> f64 {
        self.plate_mass_kg
    }
    pub fn cushion(&self) -> Option<&Cushion> {
        self.cushion.as_ref()
    }

    /// Apparent mass M(ω) and transmissibility T(ω) to the cushion top, by the direct formula: at
    /// the plate (Eq. 13), or at the floor on a suspension (T_s·M_c, T_s·T_c).
    pub fn response(&self, omega_rad_s: f64) -> (Complex64, Complex64) {
        let (m, t) = self.plate_response(omega_rad_s);
        match self.suspension {
            None => (m, t),
            Some(s) => {
                let ts = s.transmissibility(omega_rad_s, m);
                (ts * m, ts * t)
            }
        }
    }

    /// M_c and T_c (Eq. 13 at the plate).
    fn plate_response(&self, omega_rad_s: f64) -> (Complex64, Complex64) {
        let h = self.body.apparent_mass_kg(omega_rad_s);
        let t = match &self.cushion {
            None => Complex64::new(1.0, 0.0),
            Some(c) => {
                let g = c.law.modulus_pa(omega_rad_s);
                let coupling = h * (omega_rad_s * omega_rad_s * c.thickness_m) / (g * c.contact_area_m2);
                (Complex64::new(1.0, 0.0) - coupling).inv()
            }
        };
        (h * t + self.plate_mass_kg, t)
    }

    /// (|M(ω)|², |T(ω)|²), what the peak search maximises, in the batch kernel's algebra: with
    /// H = A/B ([`BodyModel::apparent_mass_fraction`]), P = k·D + C1 + C2·w, D = 1 + b·w,
    /// w = (iω)^α and Q = B·S·P − ω²h·A·D, M = (ms·Q + A·S·P)/Q and T = B·S·P/Q, so each
    /// magnitude costs one real division and no complex one. On a suspension, with N = ms·Q + A·S·P,
    /// Z = k + iωc and E = Z·Q − ω²N, the floor's M = Z·N/E and T = Z·B·S·P/E: still one real
    /// division for both. Equal to [`SeatSystem::response`]'s magnitudes to rounding (a test
    /// checks 1e-12).
    pub fn response_sq(&self, omega_rad_s: f64) -> (f64, f64) {
        self.response_sq_with(omega_rad_s, &|c: &Cushion| c.law.power(omega_rad_s))
    }

    /// [`SeatSystem::response_sq`] with (iω)^α from `power` (the peak search computes it from a
    /// nearby grid point's, [`NearPower`](super::peak::NearPower)).
    pub(super) fn response_sq_with(&self, omega_rad_s: f64, power: &dyn Fn(&Cushion) -> Complex64) -> (f64, f64) {
        let (a, b) = self.body.apparent_mass_fraction(omega_rad_s);
        let omega_sq = omega_rad_s * omega_rad_s;
        match &self.cushion {
            None => match self.suspension {
                None => ((a + b * self.plate_mass_kg).norm_sqr() / b.norm_sqr(), 1.0),
                // M_c = (ms·B + A)/B, T_c = 1.
                Some(s) => {
                    let n = a + b * self.plate_mass_kg;
                    suspended_sq(
                        (omega_rad_s, omega_sq),
                        (n.re, n.im),
                        (b.re, b.im),
                        (b.re, b.im),
                        SuspensionConstants::of(&s),
                    )
                }
            },
            Some(c) => {
                let w = power(c);
                let t = closing_terms(
                    omega_sq,
                    (w.re, w.im),
                    (a.re, a.im),
                    (b.re, b.im),
                    CoupledConstants::new(self.plate_mass_kg, c),
                );
                if let Some(s) = self.suspension {
                    // At the floor: |M|² = |Z|²|N|²/|E|², |T|² = |Z|²|B·S·P|²/|E|², M_c = N/Q.
                    let n = plate_numerator((a.re, a.im), &t, self.plate_mass_kg);
                    return suspended_sq((omega_rad_s, omega_sq), n, t.q, t.bsp, SuspensionConstants::of(&s));
                }
                let (q, sp, bsp) = (
                    Complex64::new(t.q.0, t.q.1),
                    Complex64::new(t.sp.0, t.sp.1),
                    Complex64::new(t.bsp.0, t.bsp.1),
                );
                let q_sq = q.norm_sqr();
                (
                    (q * self.plate_mass_kg + a * sp).norm_sqr() / q_sq,
                    bsp.norm_sqr() / q_sq,
                )
            }
        }
    }

    /// Apparent mass M(ω) in kg (Eq. 13; at the floor on a suspension).
    pub fn apparent_mass_kg(&self, omega_rad_s: f64) -> Complex64 {
        self.response(omega_rad_s).0
    }

    /// Transmissibility T(ω) to the cushion top: Z0/Zs from the plate, or from the floor on a
    /// suspension.
    pub fn transmissibility(&self, omega_rad_s: f64) -> Complex64 {
        self.response(omega_rad_s).1
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{paper_body, paper_cushion};
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn static_limit_is_plate_plus_body_mass() {
        let s = SeatSystem::new(paper_body(), 8.1, Some(paper_cushion(0.1))).unwrap();
        let (m, t) = s.response(0.0);
        assert_relative_eq!(m.re, 8.1 + 62.25, max_relative = 1e-14);
        assert!(m.im.abs() < 1e-12);
        assert_relative_eq!(t.re, 1.0, max_relative = 1e-14);
    }

    #[test]
    fn zero_thickness_is_the_rigid_seat() {
        let body = paper_body();
        let thin = SeatSystem::new(body.clone(), 8.1, Some(paper_cushion(0.0))).unwrap();
        let thinner = SeatSystem::new(body.clone(), 8.1, Some(paper_cushion(1e-9))).unwrap();
        let rigid = SeatSystem::new(body.clone(), 8.1, None).unwrap();
        for f in [0.5, 3.0, 4.3, 9.0, 20.0] {
            let w = 2.0 * PI * f;
            let expected = body.apparent_mass_kg(w) + 8.1;
            for s in [&thin, &rigid] {
                let (m, t) = s.response(w);
                assert_relative_eq!(m.re, expected.re, max_relative = 1e-14);
                assert_relative_eq!(m.im, expected.im, max_relative = 1e-14);
                assert_eq!(t, Complex64::new(1.0, 0.0));
            }
            let (m, _) = thinner.response(w);
            assert_relative_eq!(m.re, expected.re, max_relative = 1e-6);
        }
    }

    #[test]
    fn bad_geometry_is_rejected() {
        let law = FractionalZener::new(1.0, 0.4, 0.02, 1.0, 1.0).unwrap();
        assert!(Cushion::new(-0.1, 0.1, law).is_err());
        assert!(Cushion::new(0.1, 0.0, law).is_err());
        assert!(SeatSystem::new(paper_body(), f64::NAN, None).is_err());
    }

    /// The suspended seat against the series system solved as one: the equations of motion of
    /// plate, body frame and branch masses (displacement amplitudes under a unit floor
    /// displacement; the cushion a complex spring S·G(ω)/h between plate and frame, the suspension
    /// k + iωc between floor and plate) assembled as a 4 × 4 complex matrix and solved by LU —
    /// no Eq. 13, no T_s. The floor's apparent mass is the suspension's force over the floor's
    /// acceleration, the transmissibility the frame's displacement. Tolerance 1e-10 relative
    /// (rounding of a 4 × 4 solve against the closed form).
    #[test]
    fn suspended_seat_equals_the_series_system_solved_as_one() {
        use nalgebra::{Matrix4, Vector4};
        let body = paper_body();
        let (plate_kg, k_s, c_s) = (12.0, 18_000.0, 900.0);
        let cushion = paper_cushion(0.09);
        let seat = SeatSystem::new(body.clone(), plate_kg, Some(cushion))
            .unwrap()
            .with_suspension(Some(LinearSuspension {
                stiffness_n_per_m: k_s,
                damping_n_s_per_m: c_s,
            }));
        let branches = body.branches();
        assert_eq!(branches.len(), 2);
        for f in [0.3, 1.0, 1.6, 2.5, 4.0, 5.5, 8.0, 12.5, 20.0, 40.0] {
            let w = 2.0 * PI * f;
            let i_w = Complex64::new(0.0, w);
            let z_s = Complex64::new(k_s, 0.0) + i_w * c_s;
            let k_c = cushion.law().modulus_pa(w) * cushion.contact_area_m2() / cushion.thickness_m();
            let z: Vec<Complex64> = branches
                .iter()
                .map(|b| Complex64::new(b.stiffness_n_per_m(), 0.0) + i_w * b.damping_n_s_per_m())
                .collect();
            let inertia = |m: f64| Complex64::new(-w * w * m, 0.0);
            let zero = Complex64::new(0.0, 0.0);
            // Unknowns: plate, frame, branch 1, branch 2.
            let a = Matrix4::new(
                inertia(plate_kg) + z_s + k_c,
                -k_c,
                zero,
                zero,
                -k_c,
                inertia(body.frame_mass_kg()) + k_c + z[0] + z[1],
                -z[0],
                -z[1],
                zero,
                -z[0],
                inertia(branches[0].mass_kg()) + z[0],
                zero,
                zero,
                -z[1],
                zero,
                inertia(branches[1].mass_kg()) + z[1],
            );
            let rhs = Vector4::new(z_s, zero, zero, zero);
            let x = a.lu().solve(&rhs).expect("a damped system is regular");
            let floor_apparent_mass = z_s * (Complex64::new(1.0, 0.0) - x[0]) / (-w * w);
            let (m, t) = seat.response(w);
            let parts = seat.response_parts(w);
            for (got, want) in [
                (m, floor_apparent_mass),
                (t, x[1]),
                (parts.suspension_transmissibility, x[0]),
                (parts.cushion_transmissibility, x[1] / x[0]),
            ] {
                assert!((got - want).norm() <= 1e-10 * want.norm(), "{f} Hz: {got} vs {want}");
            }
        }
    }

    /// A suspension far stiffer than anything above it is the plate on the floor: T_s → 1 and
    /// the floor sees Eq. 13 (k = 10¹² N/m: relative difference ~ ω²M/k, below 1e-6 at 20 Hz).
    #[test]
    fn a_rigid_suspension_is_the_plate_on_the_floor() {
        let on_floor = SeatSystem::new(paper_body(), 8.1, Some(paper_cushion(0.1))).unwrap();
        let suspended = on_floor.clone().with_suspension(Some(LinearSuspension {
            stiffness_n_per_m: 1e12,
            damping_n_s_per_m: 0.0,
        }));
        for f in [0.5, 4.3, 9.0, 20.0] {
            let w = 2.0 * PI * f;
            let (m0, t0) = on_floor.response(w);
            let (m1, t1) = suspended.response(w);
            assert!((m1 - m0).norm() <= 1e-6 * m0.norm(), "{f} Hz");
            assert!((t1 - t0).norm() <= 1e-6 * t0.norm(), "{f} Hz");
            let (m_sq, t_sq) = suspended.response_sq(w);
            assert_relative_eq!(m_sq, m1.norm_sqr(), max_relative = 1e-12);
            assert_relative_eq!(t_sq, t1.norm_sqr(), max_relative = 1e-12);
        }
    }
}
