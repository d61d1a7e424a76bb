//! A cushion's operating point under its occupant (model.md §2).
//!
//! The static contact stress is σ0 = seat load / S (Pa, the load in N being the seat-load fraction ×
//! body mass × g); the pre-strain ε0 is the inverse of the density-scaled static curve at σ0 (or given);
//! the fractional Zener constants (k, α, b, C1, C2) are interpolated in the foam's table at
//! (ε0, εa) and scaled by density. The static deflection is ε0 · h (m).

use crate::foam::{Foam, FoamError, FractionalZener, OutsideTable};

/// The resolved operating point of a cushion under its occupant.
#[derive(Debug, Clone, PartialEq)]
pub struct CushionOperatingPoint {
    /// Static contact stress σ0 = seat load / contact area, Pa.
    pub seat_stress_pa: f64,
    /// Pre-strain ε0 (from σ0 on the static curve, or as given).
    pub pre_strain: f64,
    /// Whether ε0 was derived from the seat load.
    pub pre_strain_auto: bool,
    /// Dynamic strain amplitude εa.
    pub strain_amplitude: f64,
    /// Static deflection ε0 · h, m.
    pub static_deflection_m: f64,
    /// Foam density of the design, kg/m³.
    pub density_kg_per_m3: f64,
    /// Interpolated and density-scaled foam constants.
    pub constants: FractionalZener,
    /// Set when the point was outside the foam table and clamped to its edge.
    pub clamped: Option<crate::foam::Clamped>,
    /// Set when the point was outside the foam table and its constants were continued.
    pub extrapolated: Option<crate::foam::Extrapolated>,
}

/// The inputs that fix a cushion's operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CushionInputs {
    pub thickness_m: f64,
    pub contact_area_m2: f64,
    pub density_kg_per_m3: f64,
    /// `None`: derive ε0 from the seat load.
    pub pre_strain: Option<f64>,
    pub strain_amplitude: f64,
}

/// Resolve a cushion's operating point under a static seat load (N): σ0 = load / S,
/// ε0 = inverse static curve at σ0 (density-scaled), constants interpolated at (ε0, εa).
pub fn resolve_operating_point(
    foam: &Foam,
    seat_load_n: f64,
    inputs: &CushionInputs,
    policy: OutsideTable,
) -> Result<CushionOperatingPoint, FoamError> {
    let seat_stress_pa = seat_load_n / inputs.contact_area_m2;
    let pre_strain = match inputs.pre_strain {
        Some(e) => e,
        None => foam.pre_strain(seat_stress_pa, inputs.density_kg_per_m3)?,
    };
    let op = foam.operating_point(pre_strain, inputs.strain_amplitude, inputs.density_kg_per_m3, policy)?;
    Ok(CushionOperatingPoint {
        seat_stress_pa,
        pre_strain,
        pre_strain_auto: inputs.pre_strain.is_none(),
        strain_amplitude: inputs.strain_amplitude,
        static_deflection_m: pre_strain * inputs.thickness_m,
        density_kg_per_m3: inputs.density_kg_per_m3,
        constants: op.constants,
        clamped: op.clamped,
        extrapolated: op.extrapolated,
    })
}
