//! Weighted transmission metrics: the integration grid, weighted r.m.s., SEAT, comfort, eVDV.
//!
//! ```text
//!     a_w,floor = √( ∫ G(f) W(f)² df )                     [m/s²]
//!     a_w,seat  = √( ∫ G(f) |T(f)|² W(f)² df )             [m/s²]
//!     SEAT      = a_w,seat / a_w,floor                     [-]     (×100 for SEAT %)
//!     a_rms     = √( ∫ G(f) df )                           [m/s²]  unweighted
//!     eVDV      = 1.4 · a_w · T^¼                          [m/s^1.75]
//! ```
//!
//! G: floor acceleration PSD [(m/s²)²/Hz]; W: frequency weighting factor; T: seat transmissibility
//! (floor → cushion), given by the caller as |T|² at the grid nodes.
//!
//! **Integration rule.** [`IntegrationGrid`] is composite 6-point Gauss–Legendre quadrature in
//! u = ln f (∫ g df = ∫ g(eᵘ) eᵘ du). The band [min, max] is first clipped to where the PSD is
//! non-zero; the clipped band is cut at every breakpoint of the spectrum (flat-band edges, filter
//! corners, table points) so that no panel straddles a discontinuity or a kink; each piece is split
//! into equal panels in ln f, at least [`DEFAULT_PANELS_PER_DECADE`] = 40 per decade (panel width
//! ≤ 5.9 % of f). Gauss–Legendre with 6 points is exact for polynomials of degree 11 in u on each
//! panel. Accuracy, tested in this file against grids ten times finer and against an independent
//! adaptive integration (SciPy `quad`): relative error below 1e-6 for the weighted and unweighted
//! r.m.s. of every built-in spectrum, and below 1e-4 for SEAT of a base-excited single-degree-of-
//! freedom seat down to 5 % damping — well inside the 0.1 % target. Lightly damped resonances
//! narrower than about a panel (ζ ≲ 0.02) need a finer grid
//! ([`IntegrationGrid::with_panels_per_decade`]).
//!
//! Callers that supply a transmissibility evaluate |T|² at exactly [`IntegrationGrid::nodes_hz`]
//! and pass those samples in the same order.
//!
//! **Comfort scale** (ISO 2631-1:1997 Annex C.2.3, a_w in m/s²): < 0.315 not uncomfortable;
//! 0.315–0.63 a little uncomfortable; 0.5–1 fairly uncomfortable; 0.8–1.6 uncomfortable; 1.25–2.5
//! very uncomfortable; > 2 extremely uncomfortable. The ranges overlap; see [`comfort_assessment`].
//!
//! **eVDV** = 1.4 a_w T^¼ (BS 6841:1987; the constant 1.4 is the ratio VDV/(a_rms T^¼) of a
//! stationary Gaussian signal, valid for crest factors up to about 6).
//!
//! Dependencies point one way: this module builds on [`super::spectrum`] (what is integrated) and
//! [`super::weighting`]; neither of them uses it.

use super::spectrum::Spectrum;
use super::weighting::Weighting;
use super::{IsoError, Result};
use serde::Serialize;
use std::fmt;

/// ISO 2631-1 frequency range for comfort, Hz: the default integration band.
pub const COMFORT_BAND_HZ: (f64, f64) = (0.5, 80.0);

/// Default resolution of an [`IntegrationGrid`]: Gauss–Legendre panels per decade of frequency.
pub const DEFAULT_PANELS_PER_DECADE: usize = 40;

/// Gauss–Legendre abscissae on [−1, 1], 6 points (positive half; the rule is symmetric).
const GL6_NODES: [f64; 3] = [0.238_619_186_083_196_9, 0.661_209_386_466_264_5, 0.932_469_514_203_152];
/// Gauss–Legendre weights matching [`GL6_NODES`].
const GL6_WEIGHTS: [f64; 3] = [0.467_913_934_572_691, 0.360_761_573_048_138_6, 0.171_324_492_379_170_4];

/// Quadrature nodes f_j and weights w_j (Hz) such that ∫ g(f) df ≈ Σ w_j g(f_j) over a band,
/// built for one spectrum (its support and breakpoints; see the module docs for the rule).
#[derive(Debug, Clone, PartialEq)]
pub struct IntegrationGrid {
    band_hz: (f64, f64),
    nodes_hz: Vec<f64>,
    weights_hz: Vec<f64>,
}

impl IntegrationGrid {
    /// Grid over [min_hz, max_hz] clipped to the spectrum's support, default resolution.
    ///
    /// Errors: [`IsoError::InvalidBand`] unless 0 < min_hz < max_hz (finite);
    /// [`IsoError::NoPowerInBand`] when the spectrum is zero throughout the band.
    pub fn new(min_hz: f64, max_hz: f64, spectrum: &Spectrum) -> Result<Self> {
        Self::with_panels_per_decade(min_hz, max_hz, spectrum, DEFAULT_PANELS_PER_DECADE)
    }

    /// Grid over the ISO 2631-1 comfort band, 0.5–80 Hz.
    pub fn comfort_band(spectrum: &Spectrum) -> Result<Self> {
        Self::new(COMFORT_BAND_HZ.0, COMFORT_BAND_HZ.1, spectrum)
    }

    /// Grid with at least `panels_per_decade` (≥ 1) 6-point panels per decade.
    pub fn with_panels_per_decade(
        min_hz: f64,
        max_hz: f64,
        spectrum: &Spectrum,
        panels_per_decade: usize,
    ) -> Result<Self> {
        if !(min_hz.is_finite() && max_hz.is_finite() && min_hz > 0.0 && min_hz < max_hz) {
            return Err(IsoError::InvalidBand { min_hz, max_hz });
        }
        if panels_per_decade == 0 {
            return Err(IsoError::InvalidResolution { panels_per_decade });
        }
        let no_power = IsoError::NoPowerInBand { min_hz, max_hz };
        let (support_lo, support_hi) = spectrum.support_hz().ok_or(no_power)?;
        let lo = min_hz.max(support_lo);
        let hi = max_hz.min(support_hi);
        if lo >= hi {
            return Err(IsoError::NoPowerInBand { min_hz, max_hz });
        }

        // Panel edges: lo, the breakpoints strictly inside, hi. A breakpoint within 1e-12 (relative)
        // of its neighbour is dropped: such a sliver panel adds nothing.
        let mut inner: Vec<f64> = spectrum
            .breakpoints_hz()
            .into_iter()
            .filter(|&b| b > lo && b < hi)
            .collect();
        inner.sort_by(f64::total_cmp);
        let mut edges = vec![lo];
        for b in inner {
            let last = edges[edges.len() - 1];
            if b / last - 1.0 > 1e-12 && hi / b - 1.0 > 1e-12 {
                edges.push(b);
            }
        }
        edges.push(hi);

        let mut nodes_hz = Vec::new();
        let mut weights_hz = Vec::new();
        for pair in edges.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let decades = (b / a).log10();
            let panels = ((decades * panels_per_decade as f64).ceil() as usize).max(1);
            let (u_a, u_b) = (a.ln(), b.ln());
            let half = 0.5 * (u_b - u_a) / panels as f64;
            for k in 0..panels {
                let centre = u_a + (2 * k + 1) as f64 * half;
                // Ascending order: negative abscissae first.
                for i in (0..GL6_NODES.len()).rev() {
                    push_node(
                        &mut nodes_hz,
                        &mut weights_hz,
                        centre - half * GL6_NODES[i],
                        half * GL6_WEIGHTS[i],
                    );
                }
                for i in 0..GL6_NODES.len() {
                    push_node(
                        &mut nodes_hz,
                        &mut weights_hz,
                        centre + half * GL6_NODES[i],
                        half * GL6_WEIGHTS[i],
                    );
                }
            }
        }
        Ok(Self {
            band_hz: (lo, hi),
            nodes_hz,
            weights_hz,
        })
    }

    /// The integrated band after clipping to the spectrum's support, Hz.
    pub fn band_hz(&self) -> (f64, f64) {
        self.band_hz
    }

    /// Node frequencies f_j, Hz, strictly increasing.
    pub fn nodes_hz(&self) -> &[f64] {
        &self.nodes_hz
    }

    /// Quadrature weights w_j, Hz (including the Jacobian f of the ln f substitution).
    pub fn weights_hz(&self) -> &[f64] {
        &self.weights_hz
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes_hz.len()
    }

    /// Whether the grid has no nodes (never true for a constructed grid).
    pub fn is_empty(&self) -> bool {
        self.nodes_hz.is_empty()
    }

    /// Σ w_j g(f_j) ≈ ∫ g(f) df over the band.
    pub fn integrate(&self, mut integrand: impl FnMut(f64) -> f64) -> f64 {
        self.nodes_hz
            .iter()
            .zip(&self.weights_hz)
            .map(|(&f, &w)| w * integrand(f))
            .sum()
    }

    /// Σ w_j s_j for samples s_j taken at the nodes; errors when the count differs.
    pub fn integrate_samples(&self, samples: &[f64]) -> Result<f64> {
        self.check_count(samples)?;
        Ok(self.weights_hz.iter().zip(samples).map(|(w, s)| w * s).sum())
    }

    /// Per-node weights c_j = w_j G(f_j) W(f_j)², so that a_w,seat² = Σ c_j |T(f_j)|². Precompute
    /// once per (spectrum, weighting) when many transmissibilities are evaluated on the same grid.
    pub fn weighted_psd_weights(&self, spectrum: &Spectrum, weighting: Weighting) -> Vec<f64> {
        self.nodes_hz
            .iter()
            .zip(&self.weights_hz)
            .map(|(&f, &w)| w * spectrum.psd(f) * weighting.factor_sq(f))
            .collect()
    }

    fn check_count(&self, samples: &[f64]) -> Result<()> {
        if samples.len() == self.nodes_hz.len() {
            Ok(())
        } else {
            Err(IsoError::SampleCount {
                expected: self.nodes_hz.len(),
                found: samples.len(),
            })
        }
    }
}

fn push_node(nodes_hz: &mut Vec<f64>, weights_hz: &mut Vec<f64>, u: f64, du_weight: f64) {
    let f = u.exp();
    nodes_hz.push(f);
    weights_hz.push(du_weight * f);
}

/// Weighted r.m.s. of the floor acceleration, √(∫ G W² df), m/s².
pub fn floor_weighted_rms(spectrum: &Spectrum, weighting: Weighting, grid: &IntegrationGrid) -> f64 {
    grid.integrate(|f| spectrum.psd(f) * weighting.factor_sq(f)).sqrt()
}

/// Weighted r.m.s. on the seat, √(∫ G |T|² W² df), m/s², with `transmissibility_sq[j]` = |T(f_j)|²
/// at the grid nodes. Errors on a wrong sample count or a negative / non-finite sample.
pub fn seat_weighted_rms(
    spectrum: &Spectrum,
    weighting: Weighting,
    grid: &IntegrationGrid,
    transmissibility_sq: &[f64],
) -> Result<f64> {
    grid.check_count(transmissibility_sq)?;
    let mut sum = 0.0;
    for (j, ((&f, &w), &t2)) in grid
        .nodes_hz
        .iter()
        .zip(&grid.weights_hz)
        .zip(transmissibility_sq)
        .enumerate()
    {
        if !(t2.is_finite() && t2 >= 0.0) {
            return Err(IsoError::InvalidSample {
                index: j,
                frequency_hz: f,
                value: t2,
            });
        }
        sum += w * spectrum.psd(f) * weighting.factor_sq(f) * t2;
    }
    Ok(sum.sqrt())
}

/// Unweighted r.m.s. over the grid's band, √(∫ G df), m/s².
pub fn unweighted_rms(spectrum: &Spectrum, grid: &IntegrationGrid) -> f64 {
    grid.integrate(|f| spectrum.psd(f)).sqrt()
}

/// Unweighted r.m.s. over [min_hz, max_hz] at the default resolution, m/s²; 0 when the spectrum
/// has no power in the band. Errors on an invalid band.
pub fn unweighted_rms_in_band(spectrum: &Spectrum, min_hz: f64, max_hz: f64) -> Result<f64> {
    match IntegrationGrid::new(min_hz, max_hz, spectrum) {
        Ok(grid) => Ok(unweighted_rms(spectrum, &grid)),
        Err(IsoError::NoPowerInBand { .. }) => Ok(0.0),
        Err(e) => Err(e),
    }
}

/// SEAT and the two weighted r.m.s. values it is the ratio of.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeatValue {
    /// SEAT = a_w,seat / a_w,floor (dimensionless; 1 = no isolation).
    pub seat: f64,
    /// Weighted r.m.s. at the floor, m/s².
    pub floor_weighted_rms_m_per_s2: f64,
    /// Weighted r.m.s. on the seat, m/s².
    pub seat_weighted_rms_m_per_s2: f64,
}

impl SeatValue {
    /// SEAT in per cent.
    pub fn seat_percent(&self) -> f64 {
        100.0 * self.seat
    }
}

/// SEAT of a seat with |T(f_j)|² = `transmissibility_sq[j]` under `spectrum`, weighted by
/// `weighting`. Errors: wrong sample count or invalid sample; [`IsoError::NoPowerInBand`] when the
/// weighted floor r.m.s. is zero (ratio undefined).
pub fn seat_value(
    spectrum: &Spectrum,
    weighting: Weighting,
    grid: &IntegrationGrid,
    transmissibility_sq: &[f64],
) -> Result<SeatValue> {
    let seat_rms = seat_weighted_rms(spectrum, weighting, grid, transmissibility_sq)?;
    let floor_rms = floor_weighted_rms(spectrum, weighting, grid);
    if floor_rms.is_nan() || floor_rms <= 0.0 {
        let (min_hz, max_hz) = grid.band_hz;
        return Err(IsoError::NoPowerInBand { min_hz, max_hz });
    }
    Ok(SeatValue {
        seat: seat_rms / floor_rms,
        floor_weighted_rms_m_per_s2: floor_rms,
        seat_weighted_rms_m_per_s2: seat_rms,
    })
}

/// A comfort reaction of ISO 2631-1:1997 Annex C.2.3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ComfortLevel {
    /// a_w < 0.315 m/s².
    NotUncomfortable,
    /// 0.315–0.63 m/s².
    ALittleUncomfortable,
    /// 0.5–1 m/s².
    FairlyUncomfortable,
    /// 0.8–1.6 m/s².
    Uncomfortable,
    /// 1.25–2.5 m/s².
    VeryUncomfortable,
    /// > 2 m/s².
    ExtremelyUncomfortable,
}

impl ComfortLevel {
    /// All levels, mildest first.
    pub const ALL: [ComfortLevel; 6] = [
        ComfortLevel::NotUncomfortable,
        ComfortLevel::ALittleUncomfortable,
        ComfortLevel::FairlyUncomfortable,
        ComfortLevel::Uncomfortable,
        ComfortLevel::VeryUncomfortable,
        ComfortLevel::ExtremelyUncomfortable,
    ];

    /// The ISO 2631-1 wording.
    pub fn label(self) -> &'static str {
        match self {
            ComfortLevel::NotUncomfortable => "not uncomfortable",
            ComfortLevel::ALittleUncomfortable => "a little uncomfortable",
            ComfortLevel::FairlyUncomfortable => "fairly uncomfortable",
            ComfortLevel::Uncomfortable => "uncomfortable",
            ComfortLevel::VeryUncomfortable => "very uncomfortable",
            ComfortLevel::ExtremelyUncomfortable => "extremely uncomfortable",
        }
    }

    /// The half-open range [low, high) of a_w in m/s² the level covers (see [`comfort_assessment`]).
    pub fn range_m_per_s2(self) -> (f64, f64) {
        match self {
            ComfortLevel::NotUncomfortable => (0.0, 0.315),
            ComfortLevel::ALittleUncomfortable => (0.315, 0.63),
            ComfortLevel::FairlyUncomfortable => (0.5, 1.0),
            ComfortLevel::Uncomfortable => (0.8, 1.6),
            ComfortLevel::VeryUncomfortable => (1.25, 2.5),
            ComfortLevel::ExtremelyUncomfortable => (2.0, f64::INFINITY),
        }
    }

    fn contains(self, weighted_rms_m_per_s2: f64) -> bool {
        let (low, high) = self.range_m_per_s2();
        weighted_rms_m_per_s2 >= low && weighted_rms_m_per_s2 < high
    }
}

impl fmt::Display for ComfortLevel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

/// Where an overall weighted r.m.s. falls on the ISO 2631-1 comfort scale.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComfortAssessment {
    weighted_rms_m_per_s2: f64,
    levels: Vec<ComfortLevel>,
}

impl ComfortAssessment {
    /// The assessed a_w, m/s².
    pub fn weighted_rms_m_per_s2(&self) -> f64 {
        self.weighted_rms_m_per_s2
    }

    /// The one or two levels whose ranges contain a_w, mildest first.
    pub fn levels(&self) -> &[ComfortLevel] {
        &self.levels
    }

    /// Whether a_w lies where two ranges overlap.
    pub fn is_overlap(&self) -> bool {
        self.levels.len() > 1
    }

    /// The label: one level's wording, or two joined by " / " in an overlap, e.g.
    /// "a little uncomfortable / fairly uncomfortable".
    pub fn label(&self) -> String {
        self.levels.iter().map(|l| l.label()).collect::<Vec<_>>().join(" / ")
    }
}

impl fmt::Display for ComfortAssessment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.label())
    }
}

/// Places a_w (m/s², finite, ≥ 0) on the ISO 2631-1 comfort scale.
///
/// Rule: each level covers the half-open range [low, high) of [`ComfortLevel::range_m_per_s2`]; the
/// open-ended rows are read as [0, 0.315) and [2, ∞). Every level whose range contains a_w is
/// reported, so the overlaps of the standard's scale (0.5–0.63, 0.8–1.0, 1.25–1.6, 2.0–2.5 m/s²)
/// give two levels and a label such as "a little uncomfortable / fairly uncomfortable". Exactly
/// at a range's upper limit the level no longer applies (0.63 is "fairly uncomfortable" only).
pub fn comfort_assessment(weighted_rms_m_per_s2: f64) -> Result<ComfortAssessment> {
    if !(weighted_rms_m_per_s2.is_finite() && weighted_rms_m_per_s2 >= 0.0) {
        return Err(IsoError::InvalidAcceleration { weighted_rms_m_per_s2 });
    }
    let levels = ComfortLevel::ALL
        .into_iter()
        .filter(|l| l.contains(weighted_rms_m_per_s2))
        .collect();
    Ok(ComfortAssessment {
        weighted_rms_m_per_s2,
        levels,
    })
}

/// Estimated vibration dose value eVDV = 1.4 · a_w · T^¼, m/s^1.75, for a weighted r.m.s. a_w
/// (m/s²) lasting `duration_s` seconds (BS 6841:1987; meaningful for crest factors up to ≈ 6).
pub fn estimated_vdv(weighted_rms_m_per_s2: f64, duration_s: f64) -> Result<f64> {
    if !(weighted_rms_m_per_s2.is_finite() && weighted_rms_m_per_s2 >= 0.0) {
        return Err(IsoError::InvalidAcceleration { weighted_rms_m_per_s2 });
    }
    if !(duration_s.is_finite() && duration_s >= 0.0) {
        return Err(IsoError::InvalidDuration { duration_s });
    }
    Ok(1.4 * weighted_rms_m_per_s2 * duration_s.powf(0.25))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iso2631::spectrum::{RoadClass, SeatTestClass, TabulatedPsd};
    use approx::assert_relative_eq;
    use num_complex::Complex64;

    /// Base-excited single-degree-of-freedom transmissibility T = (1 + 2iζr)/(1 − r² + 2iζr).
    fn sdof_sq(frequency_hz: f64, natural_hz: f64, damping_ratio: f64) -> f64 {
        let r = frequency_hz / natural_hz;
        let num = Complex64::new(1.0, 2.0 * damping_ratio * r);
        let den = Complex64::new(1.0 - r * r, 2.0 * damping_ratio * r);
        (num / den).norm_sqr()
    }

    fn sdof_samples(grid: &IntegrationGrid, natural_hz: f64, damping_ratio: f64) -> Vec<f64> {
        grid.nodes_hz()
            .iter()
            .map(|&f| sdof_sq(f, natural_hz, damping_ratio))
            .collect()
    }

    /// One spectrum of every kind.
    fn every_kind() -> Vec<(&'static str, Spectrum)> {
        let table = TabulatedPsd::new(
            "table",
            vec![0.8, 2.0, 5.0, 12.0, 30.0, 60.0],
            vec![0.0, 0.3, 1.2, 0.6, 0.05, 0.0],
        )
        .unwrap();
        let mut all = vec![
            ("flat", Spectrum::flat(0.5, 80.0, 1.0).unwrap()),
            ("flat sub-band", Spectrum::flat(2.0, 20.0, 0.3).unwrap()),
            ("road", Spectrum::road(RoadClass::C, 20.0).unwrap()),
            ("table", Spectrum::Table(table)),
            ("scaled", Spectrum::seat_test(SeatTestClass::Em6).scaled(2.5).unwrap()),
        ];
        for class in SeatTestClass::ALL {
            all.push((class.name(), Spectrum::seat_test(class)));
        }
        all
    }

    /// Golden: a single-degree-of-freedom seat (fn = 4 Hz, ζ = 0.25) under the flat 0.5–80 Hz
    /// spectrum of PSD 1 (m/s²)²/Hz, Wk. Reference values computed independently with SciPy 1.17
    /// `integrate.quad` (epsrel 1e-13) on the same analytic Wk of ISO 8041-1: a_w,floor =
    /// 4.521633440 m/s², a_w,seat = 3.372279266 m/s², SEAT = 0.745809962. docs/model.md states
    /// SEAT = 0.7458 ± 0.001 and a_wP = 4.5216 m/s².
    #[test]
    fn sdof_seat_under_flat_spectrum_matches_independent_integration() {
        let spectrum = Spectrum::flat(0.5, 80.0, 1.0).unwrap();
        let grid = IntegrationGrid::comfort_band(&spectrum).unwrap();
        let value = seat_value(&spectrum, Weighting::Wk, &grid, &sdof_samples(&grid, 4.0, 0.25)).unwrap();
        assert_relative_eq!(value.floor_weighted_rms_m_per_s2, 4.521_633_440, max_relative = 1e-6);
        assert_relative_eq!(value.seat_weighted_rms_m_per_s2, 3.372_279_266, max_relative = 1e-6);
        assert_relative_eq!(value.seat, 0.745_809_962, max_relative = 1e-6);
        // The model.md statement, at its own tolerances.
        assert!((value.seat - 0.7458).abs() <= 0.001);
        assert_relative_eq!(value.floor_weighted_rms_m_per_s2, 4.5216, max_relative = 1e-4);
        assert_relative_eq!(value.seat_percent(), 74.580_996_2, max_relative = 1e-6);
    }

    /// Golden: weighted (Wk) and unweighted r.m.s. over 0.5–80 Hz of seat-test classes and a road,
    /// computed independently with SciPy 1.17 `integrate.quad` (epsrel 1e-13) from the same
    /// formulas (ISO 8041-1 Wk; Butterworth class PSDs; ISO 8608 class C at 20 m/s). Tolerance
    /// 1e-6 relative, the accuracy stated for the rule on built-in spectra.
    #[test]
    fn weighted_rms_matches_independent_integration() {
        let cases = [
            (Spectrum::seat_test(SeatTestClass::Em6), 1.640_219_371, 1.734_994_990),
            (Spectrum::seat_test(SeatTestClass::Ag1), 1.889_450_538, 2.255_360_970),
            (Spectrum::seat_test(SeatTestClass::Em5), 1.720_078_372, 2.082_227_114),
            (
                Spectrum::road(RoadClass::C, 20.0).unwrap(),
                29.020_900_11,
                116.699_505_9,
            ),
        ];
        for (spectrum, weighted, unweighted) in cases {
            let grid = IntegrationGrid::comfort_band(&spectrum).unwrap();
            assert_relative_eq!(
                floor_weighted_rms(&spectrum, Weighting::Wk, &grid),
                weighted,
                max_relative = 1e-6
            );
            assert_relative_eq!(unweighted_rms(&spectrum, &grid), unweighted, max_relative = 1e-6);
        }
    }

    /// SEAT is 1 for T ≡ 1 and c for T ≡ c, for every kind of spectrum (exact identity of the
    /// definition; tolerance 1e-12 for rounding).
    #[test]
    fn seat_of_a_constant_transmissibility_is_that_constant() {
        for (name, spectrum) in every_kind() {
            let grid = IntegrationGrid::comfort_band(&spectrum).unwrap();
            for c in [1.0, 0.37, 2.2] {
                let samples = vec![c * c; grid.len()];
                let value = seat_value(&spectrum, Weighting::Wk, &grid, &samples).unwrap();
                assert_relative_eq!(value.seat, c, max_relative = 1e-12);
                assert!(value.floor_weighted_rms_m_per_s2 > 0.0, "{name}");
            }
        }
    }

    /// The default grid agrees with a grid ten times finer, which converges independently, for
    /// every kind of spectrum: weighted (Wk, Wd) and unweighted r.m.s. within 1e-6, SEAT of a
    /// 5 %-damped single-degree-of-freedom seat within 1e-4 (the stated accuracy of the rule).
    #[test]
    fn default_grid_is_converged() {
        for (name, spectrum) in every_kind() {
            let coarse = IntegrationGrid::comfort_band(&spectrum).unwrap();
            let fine = IntegrationGrid::with_panels_per_decade(0.5, 80.0, &spectrum, 400).unwrap();
            for w in [Weighting::Wk, Weighting::Wd] {
                let (a, b) = (
                    floor_weighted_rms(&spectrum, w, &coarse),
                    floor_weighted_rms(&spectrum, w, &fine),
                );
                assert!((a / b - 1.0).abs() < 1e-6, "{name} {w}: {a} vs {b}");
            }
            let (a, b) = (unweighted_rms(&spectrum, &coarse), unweighted_rms(&spectrum, &fine));
            assert!((a / b - 1.0).abs() < 1e-6, "{name} unweighted: {a} vs {b}");
            for (natural_hz, zeta) in [(1.5, 0.05), (4.0, 0.05), (4.0, 0.25)] {
                let sc = seat_value(
                    &spectrum,
                    Weighting::Wk,
                    &coarse,
                    &sdof_samples(&coarse, natural_hz, zeta),
                )
                .unwrap();
                let sf = seat_value(&spectrum, Weighting::Wk, &fine, &sdof_samples(&fine, natural_hz, zeta)).unwrap();
                assert!(
                    (sc.seat / sf.seat - 1.0).abs() < 1e-4,
                    "{name} fn {natural_hz} ζ {zeta}: {} vs {}",
                    sc.seat,
                    sf.seat
                );
            }
        }
    }

    /// Flat band: ∫ G df = G (max − min) exactly; the grid is clipped to the band and its weights
    /// sum to the band width.
    #[test]
    fn grid_is_clipped_to_the_support_and_exact_for_a_flat_band() {
        let spectrum = Spectrum::flat(2.0, 20.0, 0.3).unwrap();
        let grid = IntegrationGrid::comfort_band(&spectrum).unwrap();
        assert_eq!(grid.band_hz(), (2.0, 20.0));
        assert!(grid.nodes_hz().iter().all(|&f| f > 2.0 && f < 20.0));
        assert!(grid.nodes_hz().windows(2).all(|p| p[0] < p[1]));
        assert!(grid.weights_hz().iter().all(|&w| w > 0.0));
        assert_relative_eq!(grid.weights_hz().iter().sum::<f64>(), 18.0, max_relative = 1e-13);
        assert_relative_eq!(
            unweighted_rms(&spectrum, &grid),
            (0.3f64 * 18.0).sqrt(),
            max_relative = 1e-13
        );
        assert_relative_eq!(
            grid.integrate_samples(&vec![1.0; grid.len()]).unwrap(),
            18.0,
            max_relative = 1e-13
        );
        // 40 panels per decade × 6 nodes over one decade.
        assert_eq!(grid.len(), 240);
        // A polynomial in f of moderate degree is integrated exactly: ∫ f³ df over 2..20.
        assert_relative_eq!(
            grid.integrate(|f| f.powi(3)),
            (20f64.powi(4) - 2f64.powi(4)) / 4.0,
            max_relative = 1e-12
        );
    }

    /// Table nodes become panel boundaries, so the piecewise interpolant is integrated to rounding:
    /// a table that is linear in f between points with a zero end integrates to the trapezoid area.
    #[test]
    fn table_breakpoints_are_panel_boundaries() {
        let table = TabulatedPsd::new("tri", vec![1.0, 3.0, 5.0], vec![0.0, 2.0, 0.0]).unwrap();
        let spectrum = Spectrum::Table(table);
        let grid = IntegrationGrid::comfort_band(&spectrum).unwrap();
        assert_eq!(grid.band_hz(), (1.0, 5.0));
        assert_relative_eq!(unweighted_rms(&spectrum, &grid).powi(2), 4.0, max_relative = 1e-12);
    }

    #[test]
    fn precomputed_weights_give_the_same_seat_rms() {
        let spectrum = Spectrum::seat_test(SeatTestClass::Em6);
        let grid = IntegrationGrid::comfort_band(&spectrum).unwrap();
        let t2 = sdof_samples(&grid, 3.0, 0.3);
        let weights = grid.weighted_psd_weights(&spectrum, Weighting::Wk);
        let direct = seat_weighted_rms(&spectrum, Weighting::Wk, &grid, &t2).unwrap();
        let via: f64 = weights.iter().zip(&t2).map(|(c, t)| c * t).sum::<f64>().sqrt();
        assert_relative_eq!(direct, via, max_relative = 1e-13);
    }

    #[test]
    fn grid_and_sample_errors_carry_values() {
        let spectrum = Spectrum::flat(1.0, 10.0, 1.0).unwrap();
        assert!(matches!(
            IntegrationGrid::new(20.0, 30.0, &spectrum),
            Err(IsoError::NoPowerInBand { min_hz, max_hz }) if (min_hz, max_hz) == (20.0, 30.0)
        ));
        assert!(matches!(
            IntegrationGrid::new(5.0, 5.0, &spectrum),
            Err(IsoError::InvalidBand { .. })
        ));
        assert!(matches!(
            IntegrationGrid::new(-1.0, 5.0, &spectrum),
            Err(IsoError::InvalidBand { .. })
        ));
        assert!(matches!(
            IntegrationGrid::with_panels_per_decade(1.0, 5.0, &spectrum, 0),
            Err(IsoError::InvalidResolution { panels_per_decade: 0 })
        ));
        let zeros = Spectrum::Table(TabulatedPsd::new("z", vec![1.0, 2.0], vec![0.0, 0.0]).unwrap());
        assert!(matches!(
            IntegrationGrid::comfort_band(&zeros),
            Err(IsoError::NoPowerInBand { .. })
        ));
        assert_eq!(unweighted_rms_in_band(&spectrum, 20.0, 30.0).unwrap(), 0.0);

        let grid = IntegrationGrid::comfort_band(&spectrum).unwrap();
        assert!(matches!(
            seat_value(&spectrum, Weighting::Wk, &grid, &[1.0, 1.0]),
            Err(IsoError::SampleCount { expected, found: 2 }) if expected == grid.len()
        ));
        let mut bad = vec![1.0; grid.len()];
        bad[7] = -0.1;
        match seat_weighted_rms(&spectrum, Weighting::Wk, &grid, &bad) {
            Err(IsoError::InvalidSample {
                index,
                frequency_hz,
                value,
            }) => {
                assert_eq!((index, value), (7, -0.1));
                assert_eq!(frequency_hz, grid.nodes_hz()[7]);
            }
            other => panic!("expected InvalidSample, got {other:?}"),
        }
        bad[7] = f64::NAN;
        assert!(matches!(
            seat_weighted_rms(&spectrum, Weighting::Wk, &grid, &bad),
            Err(IsoError::InvalidSample { .. })
        ));
    }

    /// Wf is small but non-zero above 1 Hz, so SEAT stays defined there; a zero transmissibility
    /// gives SEAT 0; a grid built for another spectrum that leaves no weighted power is reported
    /// as NoPowerInBand rather than divided by.
    #[test]
    fn seat_edge_cases() {
        let spectrum = Spectrum::flat(1.0, 10.0, 1.0).unwrap();
        let grid = IntegrationGrid::comfort_band(&spectrum).unwrap();
        let wf = seat_value(&spectrum, Weighting::Wf, &grid, &vec![0.25; grid.len()]).unwrap();
        assert_relative_eq!(wf.seat, 0.5, max_relative = 1e-12);
        let zero_t = seat_value(&spectrum, Weighting::Wk, &grid, &vec![0.0; grid.len()]).unwrap();
        assert_eq!(zero_t.seat, 0.0);
        let elsewhere = Spectrum::flat(20.0, 30.0, 1.0).unwrap();
        assert!(matches!(
            seat_value(&elsewhere, Weighting::Wk, &grid, &vec![1.0; grid.len()]),
            Err(IsoError::NoPowerInBand { min_hz, max_hz }) if (min_hz, max_hz) == (1.0, 10.0)
        ));
    }

    /// ISO 2631-1:1997 Annex C.2.3 comfort scale, with the overlap rule of [`comfort_assessment`].
    #[test]
    fn comfort_labels_follow_iso_2631_1_with_overlaps() {
        let label = |a: f64| comfort_assessment(a).unwrap().label();
        assert_eq!(label(0.0), "not uncomfortable");
        assert_eq!(label(0.2), "not uncomfortable");
        assert_eq!(label(0.315), "a little uncomfortable");
        assert_eq!(label(0.4), "a little uncomfortable");
        assert_eq!(label(0.55), "a little uncomfortable / fairly uncomfortable");
        assert_eq!(label(0.63), "fairly uncomfortable");
        assert_eq!(label(0.7), "fairly uncomfortable");
        assert_eq!(label(0.9), "fairly uncomfortable / uncomfortable");
        assert_eq!(label(1.0), "uncomfortable");
        assert_eq!(label(1.3), "uncomfortable / very uncomfortable");
        assert_eq!(label(1.8), "very uncomfortable");
        assert_eq!(label(2.2), "very uncomfortable / extremely uncomfortable");
        assert_eq!(label(2.5), "extremely uncomfortable");
        assert_eq!(label(10.0), "extremely uncomfortable");
        let overlap = comfort_assessment(0.55).unwrap();
        assert!(overlap.is_overlap());
        assert_eq!(
            overlap.levels(),
            &[ComfortLevel::ALittleUncomfortable, ComfortLevel::FairlyUncomfortable]
        );
        assert_eq!(overlap.to_string(), overlap.label());
        // Every a_w ≥ 0 gets at least one and at most two levels.
        for k in 0..=3000 {
            let a = k as f64 * 0.001;
            let n = comfort_assessment(a).unwrap().levels().len();
            assert!((1..=2).contains(&n), "a_w = {a}: {n} levels");
        }
        assert!(matches!(
            comfort_assessment(-0.1),
            Err(IsoError::InvalidAcceleration { .. })
        ));
        assert!(matches!(
            comfort_assessment(f64::NAN),
            Err(IsoError::InvalidAcceleration { .. })
        ));
    }

    /// eVDV = 1.4 a_w T^¼. Hand computation: a_w = 0.5 m/s², T = 8 h = 28 800 s, T^¼ = 13.027 11,
    /// eVDV = 0.7 × 13.027 11 = 9.118 98 m/s^1.75.
    #[test]
    fn estimated_vdv_matches_hand_computation() {
        assert_relative_eq!(estimated_vdv(0.5, 28_800.0).unwrap(), 9.118_98, max_relative = 1e-6);
        assert_eq!(estimated_vdv(1.0, 0.0).unwrap(), 0.0);
        assert_relative_eq!(estimated_vdv(1.0, 16.0).unwrap(), 2.8, max_relative = 1e-14);
        assert!(
            matches!(estimated_vdv(1.0, -1.0), Err(IsoError::InvalidDuration { duration_s }) if duration_s == -1.0)
        );
        assert!(matches!(
            estimated_vdv(-1.0, 1.0),
            Err(IsoError::InvalidAcceleration { .. })
        ));
    }
}
