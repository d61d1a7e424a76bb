//! Scaling a spectrum to a target r.m.s. acceleration: [`Spectrum::scaled_to_unweighted_rms`] and
//! [`Spectrum::scaled_to_weighted_rms`], e.g. a seat-test class at its printed level or a measured
//! PSD at the level of a study.
//!
//! ```text
//!     gain = (a_target / a_current)²,   a_current = √( ∫ G(f) df )  or  √( ∫ G(f) W(f)² df )
//! ```
//!
//! over [min_hz, max_hz] on the default [`IntegrationGrid`]; the PSD is multiplied by the gain
//! ([`Spectrum::scaled`]), so the r.m.s. scales by √gain. These methods live here rather than in
//! [`super::spectrum`] because they measure the spectrum with [`super::metrics`]: the spectra know
//! nothing of integration, the metrics build on the spectra, and this module on both.

use super::metrics::{IntegrationGrid, floor_weighted_rms, unweighted_rms};
use super::spectrum::Spectrum;
use super::weighting::Weighting;
use super::{IsoError, Result};

impl Spectrum {
    /// This spectrum scaled so that its unweighted r.m.s. over [min_hz, max_hz] is
    /// `target_rms_m_per_s2`. Errors when the band is invalid or carries no power.
    pub fn scaled_to_unweighted_rms(self, target_rms_m_per_s2: f64, min_hz: f64, max_hz: f64) -> Result<Self> {
        check_target(target_rms_m_per_s2)?;
        let grid = IntegrationGrid::new(min_hz, max_hz, &self)?;
        let current = unweighted_rms(&self, &grid);
        self.rescale(current, target_rms_m_per_s2, min_hz, max_hz)
    }

    /// This spectrum scaled so that its `weighting`-weighted r.m.s. over [min_hz, max_hz] is
    /// `target_rms_m_per_s2`. Errors when the band is invalid or carries no power.
    pub fn scaled_to_weighted_rms(
        self,
        target_rms_m_per_s2: f64,
        weighting: Weighting,
        min_hz: f64,
        max_hz: f64,
    ) -> Result<Self> {
        check_target(target_rms_m_per_s2)?;
        let grid = IntegrationGrid::new(min_hz, max_hz, &self)?;
        let current = floor_weighted_rms(&self, weighting, &grid);
        self.rescale(current, target_rms_m_per_s2, min_hz, max_hz)
    }

    fn rescale(self, current_rms: f64, target_rms: f64, min_hz: f64, max_hz: f64) -> Result<Self> {
        if !(current_rms > 0.0 && current_rms.is_finite()) {
            return Err(IsoError::NoPowerInBand { min_hz, max_hz });
        }
        let ratio = target_rms / current_rms;
        self.scaled(ratio * ratio)
    }
}

fn check_target(target_rms_m_per_s2: f64) -> Result<()> {
    if target_rms_m_per_s2.is_finite() && target_rms_m_per_s2 > 0.0 {
        Ok(())
    } else {
        Err(IsoError::InvalidTarget { target_rms_m_per_s2 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iso2631::spectrum::SeatTestClass;
    use approx::assert_relative_eq;

    #[test]
    fn scaling_hits_unweighted_and_weighted_targets() {
        let flat = Spectrum::flat(1.0, 10.0, 2.0).unwrap();

        // Unweighted target over a sub-band: exact for a flat band, rms = √(G·Δf).
        let scaled = flat.clone().scaled_to_unweighted_rms(1.5, 2.0, 6.0).unwrap();
        assert_relative_eq!(scaled.psd(3.0), 1.5 * 1.5 / 4.0, max_relative = 1e-12);

        // Weighted target, checked with an independent grid.
        let em6 = Spectrum::seat_test(SeatTestClass::Em6);
        let target = 0.8;
        let scaled = em6.scaled_to_weighted_rms(target, Weighting::Wk, 0.5, 80.0).unwrap();
        let grid = IntegrationGrid::with_panels_per_decade(0.5, 80.0, &scaled, 200).unwrap();
        assert_relative_eq!(
            floor_weighted_rms(&scaled, Weighting::Wk, &grid),
            target,
            max_relative = 1e-9
        );

        assert!(matches!(
            flat.clone().scaled_to_unweighted_rms(1.0, 20.0, 30.0),
            Err(IsoError::NoPowerInBand { min_hz, .. }) if min_hz == 20.0
        ));
        assert!(matches!(
            flat.scaled_to_unweighted_rms(-1.0, 2.0, 3.0),
            Err(IsoError::InvalidTarget { .. })
        ));
    }
}
