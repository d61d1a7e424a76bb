//! The parallel seated-body model of Hou (2014), Eq. 1 (the structure of ISO 5982:2001 for N = 2).
//!
//! A frame mass m0 rests directly on the seat; each of N branches p is a mass mp on a spring kp and a
//! damper cp in parallel, attached to the seat surface:
//!
//! ```text
//!     H(ω) = m0 + Σp  mp (kp + iω cp) / (kp − mp ω² + iω cp)          [kg]
//! ```
//!
//! H(0) = m0 + Σ mp. A branch may be given raw (mass, stiffness N/m, damping N·s/m) or modal
//! (mass, natural frequency fp in Hz, damping ratio ζp), with kp = mp (2π fp)² and cp = 2 ζp √(kp mp).
//! One branch with m0 = 0 is the textbook base-excited single-degree-of-freedom oscillator.

use super::{BodyError, BodyModel, check_non_negative, check_positive};
use crate::seat::GridFraction;
use num_complex::Complex64;
use std::f64::consts::PI;

/// One spring–damper–mass branch, in raw (physical) parameters. Construct through
/// [`Branch::raw`] or [`Branch::modal`], which check the values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Branch {
    mass_kg: f64,
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
}

impl Branch {
    /// A branch from mass (> 0), stiffness (> 0) and damping (≥ 0).
    pub fn raw(mass_kg: f64, stiffness_n_per_m: f64, damping_n_s_per_m: f64) -> Result<Self, BodyError> {
        Ok(Self {
            mass_kg: check_positive("mass_kg", mass_kg)?,
            stiffness_n_per_m: check_positive("stiffness_n_per_m", stiffness_n_per_m)?,
            damping_n_s_per_m: check_non_negative("damping_n_s_per_m", damping_n_s_per_m)?,
        })
    }

    /// A branch from mass (> 0), undamped natural frequency fp (> 0, Hz) and damping ratio ζ (≥ 0):
    /// kp = mp (2π fp)², cp = 2 ζ √(kp mp).
    pub fn modal(mass_kg: f64, frequency_hz: f64, damping_ratio: f64) -> Result<Self, BodyError> {
        let m = check_positive("mass_kg", mass_kg)?;
        let f = check_positive("frequency_hz", frequency_hz)?;
        let zeta = check_non_negative("damping_ratio", damping_ratio)?;
        let k = m * (2.0 * PI * f).powi(2);
        Self::raw(m, k, 2.0 * zeta * (k * m).sqrt())
    }

    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }
    pub fn stiffness_n_per_m(&self) -> f64 {
        self.stiffness_n_per_m
    }
    pub fn damping_n_s_per_m(&self) -> f64 {
        self.damping_n_s_per_m
    }
    /// Undamped natural frequency √(k/m) / 2π in Hz.
    pub fn frequency_hz(&self) -> f64 {
        (self.stiffness_n_per_m / self.mass_kg).sqrt() / (2.0 * PI)
    }
    /// Damping ratio c / (2 √(k m)).
    pub fn damping_ratio(&self) -> f64 {
        self.damping_n_s_per_m / (2.0 * (self.stiffness_n_per_m * self.mass_kg).sqrt())
    }

    /// This branch's term of Eq. 1: m (k + iωc) / (k − m ω² + iωc).
    #[inline]
    pub fn apparent_mass_kg(&self, omega_rad_s: f64) -> Complex64 {
        let (m, k, c) = (self.mass_kg, self.stiffness_n_per_m, self.damping_n_s_per_m);
        let num = Complex64::new(m * k, m * omega_rad_s * c);
        let den = Complex64::new(k - m * omega_rad_s * omega_rad_s, omega_rad_s * c);
        num / den
    }
}

/// A branch as written in a study file: raw or modal. Checked into a [`Branch`] by
/// [`BranchSpec::to_branch`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BranchSpec {
    Raw {
        mass_kg: f64,
        stiffness_n_per_m: f64,
        damping_n_s_per_m: f64,
    },
    Modal {
        mass_kg: f64,
        frequency_hz: f64,
        damping_ratio: f64,
    },
}

impl BranchSpec {
    pub fn to_branch(&self) -> Result<Branch, BodyError> {
        match *self {
            BranchSpec::Raw {
                mass_kg,
                stiffness_n_per_m,
                damping_n_s_per_m,
            } => Branch::raw(mass_kg, stiffness_n_per_m, damping_n_s_per_m),
            BranchSpec::Modal {
                mass_kg,
                frequency_hz,
                damping_ratio,
            } => Branch::modal(mass_kg, frequency_hz, damping_ratio),
        }
    }
}

/// Frame mass plus parallel branches (Eq. 1). Immutable once built.
#[derive(Debug, PartialEq)]
pub struct ParallelBody {
    frame_mass_kg: f64,
    branches: Vec<Branch>,
}

impl Clone for ParallelBody {
    fn clone(&self) -> Self {
        Self {
            frame_mass_kg: self.frame_mass_kg,
            branches: self.branches.clone(),
        }
    }

    /// Reuses this body's branch vector.
    fn clone_from(&mut self, source: &Self) {
        self.frame_mass_kg = source.frame_mass_kg;
        self.branches.clone_from(&source.branches);
    }
}

impl ParallelBody {
    /// A body from its frame mass (≥ 0) and branches; the total mass must be > 0.
    pub fn new(frame_mass_kg: f64, branches: Vec<Branch>) -> Result<Self, BodyError> {
        let frame_mass_kg = check_non_negative("frame_mass_kg", frame_mass_kg)?;
        if frame_mass_kg == 0.0 && branches.is_empty() {
            return Err(BodyError::Massless);
        }
        Ok(Self {
            frame_mass_kg,
            branches,
        })
    }

    pub fn frame_mass_kg(&self) -> f64 {
        self.frame_mass_kg
    }

    pub fn branches(&self) -> &[Branch] {
        &self.branches
    }
}

impl BodyModel for ParallelBody {
    fn apparent_mass_kg(&self, omega_rad_s: f64) -> Complex64 {
        self.branches
            .iter()
            .fold(Complex64::new(self.frame_mass_kg, 0.0), |h, b| {
                h + b.apparent_mass_kg(omega_rad_s)
            })
    }

    fn static_mass_kg(&self) -> f64 {
        self.frame_mass_kg + self.branches.iter().map(|b| b.mass_kg).sum::<f64>()
    }

    /// A = m0, B = 1, then per branch A ← A·d + n·B, B ← B·d with n = m (k + iωc) and
    /// d = k − m ω² + iωc: H = A/B with no division.
    fn apparent_mass_fraction(&self, omega_rad_s: f64) -> (Complex64, Complex64) {
        let w = omega_rad_s;
        self.branches.iter().fold(
            (Complex64::new(self.frame_mass_kg, 0.0), Complex64::new(1.0, 0.0)),
            |(a, b), br| {
                let d = Complex64::new(br.stiffness_n_per_m - br.mass_kg * w * w, w * br.damping_n_s_per_m);
                let n = Complex64::new(br.mass_kg * br.stiffness_n_per_m, br.mass_kg * w * br.damping_n_s_per_m);
                (a * d + n * b, b * d)
            },
        )
    }

    /// The branches over the whole grid, one vectorised pass per branch (each branch term divided by
    /// its k; [`GridFraction::accumulate_parallel`]).
    fn apparent_mass_on_grid(&self, out: &mut GridFraction<'_>) {
        out.accumulate_parallel(self.frame_mass_kg, &self.branches);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_fraction_is_the_apparent_mass() {
        let body = ParallelBody::new(
            8.0,
            vec![
                Branch::modal(42.0, 5.0, 0.40).unwrap(),
                Branch::modal(12.0, 10.5, 0.3).unwrap(),
            ],
        )
        .unwrap();
        for f in [0.0, 0.5, 4.9, 11.0, 80.0] {
            let w = 2.0 * PI * f;
            let (a, b) = body.apparent_mass_fraction(w);
            let h = body.apparent_mass_kg(w);
            assert_relative_eq!((a / b).re, h.re, max_relative = 1e-13);
            assert_relative_eq!((a / b).im, h.im, max_relative = 1e-13, epsilon = 1e-12);
        }
    }

    /// model.md §4: branch 1 m = 42 kg, f = 5 Hz, ζ = 0.40 gives k = 41452.3 N/m, c = 1055.58 N·s/m.
    #[test]
    fn modal_form_matches_model_md_numbers() {
        let b = Branch::modal(42.0, 5.0, 0.40).unwrap();
        assert_relative_eq!(b.stiffness_n_per_m(), 41452.3, max_relative = 2e-6);
        assert_relative_eq!(b.damping_n_s_per_m(), 1055.58, max_relative = 5e-6);
        let b2 = Branch::modal(12.25, 10.5, 0.35).unwrap();
        assert_relative_eq!(b2.stiffness_n_per_m(), 53318.1, max_relative = 2e-6);
        assert_relative_eq!(b2.damping_n_s_per_m(), 565.72, max_relative = 1e-5);
        assert_relative_eq!(b.frequency_hz(), 5.0, max_relative = 1e-14);
        assert_relative_eq!(b.damping_ratio(), 0.40, max_relative = 1e-14);
    }

    #[test]
    fn static_mass_is_h_at_zero() {
        let body = ParallelBody::new(
            8.0,
            vec![
                Branch::modal(42.0, 5.0, 0.4).unwrap(),
                Branch::modal(12.25, 10.5, 0.35).unwrap(),
            ],
        )
        .unwrap();
        let h0 = body.apparent_mass_kg(0.0);
        assert_relative_eq!(h0.re, 62.25, max_relative = 1e-14);
        assert!(h0.im.abs() < 1e-12);
        assert_relative_eq!(body.static_mass_kg(), 62.25, max_relative = 1e-14);
    }

    /// One branch, m0 = 0: H/m is the base-excited SDOF transmissibility (1 + 2iζr)/(1 − r² + 2iζr).
    #[test]
    fn single_branch_is_base_excited_oscillator() {
        let (m, fnat, zeta) = (50.0, 4.0, 0.25);
        let body = ParallelBody::new(0.0, vec![Branch::modal(m, fnat, zeta).unwrap()]).unwrap();
        for f in [0.5, 2.0, 4.0, 7.3, 20.0] {
            let r = f / fnat;
            let expected = Complex64::new(1.0, 2.0 * zeta * r) / Complex64::new(1.0 - r * r, 2.0 * zeta * r);
            let h = body.apparent_mass_kg(2.0 * PI * f) / m;
            assert_relative_eq!(h.re, expected.re, max_relative = 1e-12);
            assert_relative_eq!(h.im, expected.im, max_relative = 1e-12);
        }
    }

    #[test]
    fn bad_parameters_are_rejected_with_their_name() {
        let e = Branch::raw(-1.0, 1.0, 1.0).unwrap_err();
        assert_eq!(
            e,
            BodyError::NotPositive {
                name: "mass_kg",
                value: -1.0
            }
        );
        assert!(Branch::modal(1.0, f64::NAN, 0.1).is_err());
        assert!(
            Branch::raw(1.0, 1.0, -0.5)
                .unwrap_err()
                .to_string()
                .contains("damping_n_s_per_m")
        );
        assert_eq!(ParallelBody::new(0.0, vec![]).unwrap_err(), BodyError::Massless);
        assert!(ParallelBody::new(-2.0, vec![]).is_err());
    }
}
