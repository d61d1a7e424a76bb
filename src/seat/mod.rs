//! The coupled occupant–cushion–seat-plate system (Hou 2014, §4, Eqs. 8–13) and its response
//! metrics.
//!
//! A seat plate of mass ms is driven by F(t); a foam cushion of thickness h and contact area S sits
//! on it; the occupant, of apparent mass H(ω), sits on the cushion. With Zs the plate and Z0 the
//! cushion-top displacement, the cushion force is V = S·G(ω)·(Zs − Z0)/h and the body force is
//! −ω² H Z0. Eliminating Z0 gives the apparent mass at the plate and the plate-to-cushion-top
//! transmissibility:
//!
//! ```text
//!     M(ω) = ms + H(ω) / (1 − ω² h H(ω) / (S G(ω)))          [kg]       (Eq. 13)
//!     T(ω) = Z0 / Zs = 1 / (1 − ω² h H(ω) / (S G(ω)))
//! ```
//!
//! M(0) = ms + H(0); as h → 0 (or without a cushion, the rigid seat) M = ms + H and T = 1. H may
//! come from any [`BodyModel`](crate::body::BodyModel) (paper §4.2).
//!
//! What each file owns:
//! - `system.rs`: the system itself ([`SeatSystem`], [`Cushion`], [`SeatError`],
//!   [`STANDARD_GRAVITY_M_PER_S2`]) and Eq. 13 at one frequency, directly
//!   ([`SeatSystem::response`]) and in the batch kernel's algebra ([`SeatSystem::response_sq`]);
//! - `operating_point.rs`: the cushion's pre-strain and foam constants under its occupant
//!   ([`resolve_operating_point`], [`CushionInputs`], [`CushionOperatingPoint`]);
//! - `grid.rs`: the frequency grid ([`FrequencyGrid`], [`Spacing`]);
//! - `kernel/`: Eq. 13 over a whole grid in structure-of-arrays form, with H = A/B and G = P/D and
//!   one complex division per point ([`CurveKernel`], [`Curve`], [`FractionalPowers`]); the body's
//!   side of it ([`GridFraction`], filled by
//!   [`BodyModel::apparent_mass_on_grid`](crate::body::BodyModel::apparent_mass_on_grid)); its
//!   passes and their SIMD variants;
//! - `transient.rs`: the same system in time — a floor acceleration in, seat acceleration, cushion
//!   strain and contact out; linear (Eq. 13 in time) or nonlinear cushion, Newmark integration
//!   ([`Simulator`], [`TransientCushion`], [`FoamModel`], [`run_signal`], [`ContactSummary`], folded
//!   sample by sample by [`ContactFold`]); the
//!   plate on the seat suspension as one more degree of freedom of the same stepper
//!   ([`TransientSuspension`], [`SuspensionSummary`], [`SuspensionFold`]);
//! - `suspension.rs`: the seat suspension below the plate ([`Suspension`]: spring, damper, friction,
//!   damper curve, end stops, ride position), its frequency-domain factor T_s ([`LinearSuspension`])
//!   and the statistical linearisation of its nonlinear parts;
//! - `peak.rs`: peaks beyond the grid — the grid maximum brackets the peak, Brent's method
//!   ([`crate::algo::brent`]) on the scalar |M(ω)|² refines it to [`PEAK_TOLERANCE_HZ`]
//!   ([`Response`], [`Peak`], [`refine_peak`]).
//!
//! The files are private; every public item is re-exported here, as `crate::seat::X`.

mod grid;
mod kernel;
mod operating_point;
mod peak;
mod suspension;
mod system;
mod transient;

pub use grid::{FrequencyGrid, Spacing};
pub use kernel::{Curve, CurveKernel, FractionalPowers, GridFraction, MountedSums};
pub use operating_point::{CushionInputs, CushionOperatingPoint, resolve_operating_point};
pub use peak::{PEAK_TOLERANCE_HZ, Peak, Response, refine_peak};
pub use suspension::{Clearances, DamperCurve, LinearSuspension, RidePosition, Suspension, SuspensionError};
pub use system::{Cushion, ResponseParts, STANDARD_GRAVITY_M_PER_S2, SeatError, SeatSystem};
pub use transient::{
    ContactFold, ContactSummary, FoamModel, SampleState, Simulator, SuspensionFold, SuspensionSummary,
    TransientCushion, TransientSuspension, run_signal,
};

/// The body and cushion the unit tests share: model.md §4's representative occupant and the foam
/// at (ε0 0.5, amplitude 0.1).
#[cfg(test)]
mod fixtures {
    use super::Cushion;
    use crate::body::{Branch, ParallelBody};
    use crate::foam::FractionalZener;

    pub(super) fn paper_body() -> ParallelBody {
        ParallelBody::new(
            8.0,
            vec![
                Branch::modal(42.0, 5.0, 0.40).unwrap(),
                Branch::modal(12.25, 10.5, 0.35).unwrap(),
            ],
        )
        .unwrap()
    }

    pub(super) fn paper_cushion(thickness_m: f64) -> Cushion {
        Cushion::new(
            thickness_m,
            0.111,
            FractionalZener::new(40_000.0, 0.4, 0.02, 16_000.0, 4603.0).unwrap(),
        )
        .unwrap()
    }
}
