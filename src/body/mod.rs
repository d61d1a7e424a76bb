//! Seated-body models: the apparent mass H(ω) that a seated person presents to the seat surface.
//!
//! Apparent mass is the ratio of the vertical force at the seat surface to the acceleration of that
//! surface, F(ω) / (−ω² Z0(ω)), in kg. At ω = 0 it is the static mass the seat carries.
//!
//! The trait [`BodyModel`] is what the coupled seat system (paper Eq. 13, [`crate::seat`]) needs from a
//! body, so any body model can sit on the cushion (Hou 2014, §4.2): H(ω) at one frequency, its
//! static mass, and optionally H as a fraction A/B and H over a whole grid for the batch kernel
//! (by default from H(ω) point by point). The shipped model is the parallel
//! frame-mass-plus-branches model of the paper's Eq. 1, in [`parallel`].

pub mod parallel;

pub use parallel::{Branch, BranchSpec, ParallelBody};

use crate::seat::GridFraction;
use num_complex::Complex64;
use thiserror::Error;

/// What the seat system needs from a seated-body model.
pub trait BodyModel {
    /// Complex apparent mass H(ω) in kg at angular frequency `omega_rad_s`.
    fn apparent_mass_kg(&self, omega_rad_s: f64) -> Complex64;

    /// Static mass carried by the seat, H(0), in kg.
    fn static_mass_kg(&self) -> f64;

    /// H(ω) as a fraction (A, B) with H = A/B, for callers that combine it further without
    /// dividing (the peak search of [`crate::seat::SeatSystem::response_sq`]). The default is
    /// (H, 1).
    fn apparent_mass_fraction(&self, omega_rad_s: f64) -> (Complex64, Complex64) {
        (self.apparent_mass_kg(omega_rad_s), Complex64::new(1.0, 0.0))
    }

    /// H(ω) = A/B at every frequency of the seat's batch kernel ([`crate::seat::CurveKernel`]),
    /// into `out`. The default evaluates [`BodyModel::apparent_mass_fraction`] point by point
    /// ([`GridFraction::fill_pointwise`]); a model with a faster form over a whole grid overrides it
    /// ([`ParallelBody`] hands its branches to [`GridFraction::accumulate_parallel`]).
    fn apparent_mass_on_grid(&self, out: &mut GridFraction<'_>) {
        out.fill_pointwise(|omega_rad_s| self.apparent_mass_fraction(omega_rad_s));
    }
}

/// A body parameter that breaks a physical rule.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BodyError {
    /// A value that must be strictly positive is not (or is not finite).
    #[error("{name} must be a finite number > 0, got {value}")]
    NotPositive { name: &'static str, value: f64 },
    /// A value that must be non-negative is not (or is not finite).
    #[error("{name} must be a finite number >= 0, got {value}")]
    Negative { name: &'static str, value: f64 },
    /// A body with no mass at all.
    #[error("the body has no mass: frame mass is 0 and there are no branches")]
    Massless,
}

pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<f64, BodyError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(BodyError::NotPositive { name, value })
    }
}

pub(crate) fn check_non_negative(name: &'static str, value: f64) -> Result<f64, BodyError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(BodyError::Negative { name, value })
    }
}
