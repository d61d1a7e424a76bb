//! `[excitation]`: the floor (seat-base) vibration a study's seats are judged under, and the ISO
//! 2631-1 metrics it gives each case.
//!
//! ```text
//!     a_wP = √( ∫ G(f) W(f)² df )            floor weighted r.m.s., m/s²
//!     a_wS = √( ∫ G(f) |T(f)|² W(f)² df )    seat (cushion top) weighted r.m.s., m/s²
//!     SEAT = a_wS / a_wP                      (×100 for per cent)
//!     eVDV = 1.4 · a_wS · duration_s^¼        estimated vibration dose value, m/s^1.75
//! ```
//!
//! G is the spectrum of `spectrum` (optionally rescaled to `rms_ms2`), W the weighting of
//! `weighting` (default Wk, vertical, seated), T the case's transmissibility of Eq. 13, evaluated
//! exactly at the nodes of an [`IntegrationGrid`] of its own over `band_min_hz`–`band_max_hz`
//! (default 0.5–80 Hz, ISO 2631-1's range for comfort) — never interpolated from the curve grid.
//! The grid is composite 6-point Gauss–Legendre in ln f, [`DEFAULT_PANELS_PER_DECADE`] = 12 panels
//! per decade (`panels_per_decade` to change it; 168 nodes over 0.5–80 Hz) with panel edges at the
//! spectrum's breakpoints. On the shipped seats SEAT agrees with a 160-panel grid to about 1e-9
//! relative (a test below checks < 1e-7), far inside the 0.1 % asked of it; the coarser grid keeps
//! population studies fast, since every sample evaluates T at every node.
//!
//! A `[[case]]` may carry its own `excitation = { ... }` (same keys), replacing the study's for that
//! case, so one study can compare seats under several inputs.

use super::spec::{RawExcitation, RawRmsKind};
use super::{Checker, KeyPath, StudyError};
use crate::iso2631::{
    COMFORT_BAND_HZ, IntegrationGrid, RoadClass, SeatTestClass, SeatValue, Spectrum, TabulatedPsd, Weighting,
    comfort_assessment, estimated_vdv, seat_value,
};
use std::path::Path;

/// Default Gauss–Legendre panels per decade of an excitation's integration grid.
pub const DEFAULT_PANELS_PER_DECADE: usize = 12;

/// A checked excitation.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    /// Short name for tables: "EM6", "road C at 20 m/s", "flat 0.5-80 Hz", the CSV's file name.
    pub label: String,
    pub spectrum: Spectrum,
    pub weighting: Weighting,
    /// Integration band, Hz.
    pub band_hz: (f64, f64),
    pub grid: IntegrationGrid,
    /// Exposure duration for the estimated VDV, s.
    pub duration_s: Option<f64>,
    /// Panels per decade of `grid`.
    pub panels_per_decade: usize,
    /// Quadrature weights w_j · G(f_j) · W(f_j)² at the grid nodes: a_wS² = Σ_j q_j |T(f_j)|².
    weighted_psd_weights: Vec<f64>,
    /// Quadrature weights w_j · G(f_j) / (2π f_j)⁴: the plate displacement PSD, so that the r.m.s.
    /// cushion compression is √(Σ_j d_j |1 − T(f_j)|²).
    displacement_weights: Vec<f64>,
    /// Unweighted r.m.s. of the floor acceleration over the band, m/s².
    unweighted_rms_m_per_s2: f64,
}

/// The ISO metrics of one case under its excitation.
#[derive(Debug, Clone, PartialEq)]
pub struct ExcitationMetrics {
    pub value: SeatValue,
    /// ISO 2631-1 Annex C comfort reaction to a_wS ("a little uncomfortable", ...).
    pub comfort: String,
    /// Estimated VDV, m/s^1.75, when `duration_s` is given.
    pub vdv_m_per_s1_75: Option<f64>,
}

impl Excitation {
    /// Frequencies (Hz) at which the caller evaluates |T|² for [`Excitation::metrics`].
    pub fn nodes_hz(&self) -> &[f64] {
        self.grid.nodes_hz()
    }

    /// Quadrature weights of the frequency-weighted floor acceleration PSD at
    /// [`Excitation::nodes_hz`] (a_wS² = Σ q·|T|²).
    pub fn seat_weights(&self) -> &[f64] {
        &self.weighted_psd_weights
    }

    /// Quadrature weights of the plate displacement PSD at [`Excitation::nodes_hz`], m²
    /// (see the field docs).
    pub fn displacement_weights(&self) -> &[f64] {
        &self.displacement_weights
    }

    /// Unweighted r.m.s. floor acceleration over the integration band, m/s².
    pub fn unweighted_rms_m_per_s2(&self) -> f64 {
        self.unweighted_rms_m_per_s2
    }

    /// The same excitation rescaled to an unweighted r.m.s. of `target_m_per_s2` over its band.
    pub fn rescaled_to_unweighted_rms(&self, target_m_per_s2: f64) -> Result<Self, crate::iso2631::IsoError> {
        let spectrum =
            self.spectrum
                .clone()
                .scaled_to_unweighted_rms(target_m_per_s2, self.band_hz.0, self.band_hz.1)?;
        let label = format!("{} at {target_m_per_s2} m/s2 r.m.s.", self.label);
        Self::build(
            label,
            spectrum,
            self.weighting,
            self.band_hz,
            self.duration_s,
            self.panels_per_decade,
        )
    }

    fn build(
        label: String,
        spectrum: Spectrum,
        weighting: Weighting,
        band_hz: (f64, f64),
        duration_s: Option<f64>,
        panels_per_decade: usize,
    ) -> Result<Self, crate::iso2631::IsoError> {
        let grid = IntegrationGrid::with_panels_per_decade(band_hz.0, band_hz.1, &spectrum, panels_per_decade)?;
        let weighted_psd_weights = grid.weighted_psd_weights(&spectrum, weighting);
        let displacement_weights = grid
            .nodes_hz()
            .iter()
            .zip(grid.weights_hz())
            .map(|(&f, &w)| w * spectrum.psd(f) / (2.0 * std::f64::consts::PI * f).powi(4))
            .collect();
        let unweighted_rms_m_per_s2 = crate::iso2631::unweighted_rms(&spectrum, &grid);
        Ok(Excitation {
            label,
            spectrum,
            weighting,
            band_hz,
            grid,
            duration_s,
            panels_per_decade,
            weighted_psd_weights,
            displacement_weights,
            unweighted_rms_m_per_s2,
        })
    }

    /// Floor weighted r.m.s. a_wP, m/s².
    pub fn floor_weighted_rms_m_per_s2(&self) -> f64 {
        self.weighted_psd_weights.iter().sum::<f64>().sqrt()
    }

    /// SEAT, comfort band and eVDV from |T|² at [`Excitation::nodes_hz`].
    pub fn metrics(&self, transmissibility_sq: &[f64]) -> Result<ExcitationMetrics, crate::iso2631::IsoError> {
        let value = seat_value(&self.spectrum, self.weighting, &self.grid, transmissibility_sq)?;
        let comfort = comfort_assessment(value.seat_weighted_rms_m_per_s2)?.label();
        let vdv_m_per_s1_75 = self
            .duration_s
            .map(|d| estimated_vdv(value.seat_weighted_rms_m_per_s2, d))
            .transpose()?;
        Ok(ExcitationMetrics {
            value,
            comfort,
            vdv_m_per_s1_75,
        })
    }
}

impl Checker<'_> {
    /// Check an `[excitation]` table (or a case's `excitation = {..}`) found at `at`.
    pub(crate) fn excitation(&self, raw: &RawExcitation, at: &KeyPath) -> Result<Excitation, StudyError> {
        let iso = |key: &str, e: crate::iso2631::IsoError| self.error(&at.key(key), e.to_string());
        let band_min = raw.band_min_hz.unwrap_or(COMFORT_BAND_HZ.0);
        let band_max = raw.band_max_hz.unwrap_or(COMFORT_BAND_HZ.1);
        self.positive(&at.key("band_min_hz"), band_min)?;
        self.positive(&at.key("band_max_hz"), band_max)?;
        if band_max <= band_min {
            return Err(self.error(
                &at.key("band_max_hz"),
                format!("must be above band_min_hz ({band_min}), got {band_max}"),
            ));
        }
        let weighting: Weighting = raw.weighting.parse().map_err(|e| iso("weighting", e))?;

        let kind = raw.spectrum.trim();
        let unused = |keys: &[(&str, bool)], what: &str| -> Result<(), StudyError> {
            for (key, set) in keys {
                if *set {
                    return Err(self.error(
                        &at.key(key),
                        format!("has no meaning with spectrum = \"{kind}\" ({what})"),
                    ));
                }
            }
            Ok(())
        };
        let (spectrum, label) = match kind.to_ascii_lowercase().as_str() {
            "flat" => {
                unused(
                    &[
                        ("road_class", raw.road_class.is_some()),
                        ("speed_m_per_s", raw.speed_m_per_s.is_some()),
                        ("path", raw.path.is_some()),
                    ],
                    "flat takes min_hz, max_hz, psd_m2_s4_per_hz",
                )?;
                let min_hz = self.positive(&at.key("min_hz"), raw.min_hz.unwrap_or(band_min))?;
                let max_hz = self.positive(&at.key("max_hz"), raw.max_hz.unwrap_or(band_max))?;
                if max_hz <= min_hz {
                    return Err(self.error(
                        &at.key("max_hz"),
                        format!("must be above min_hz ({min_hz}), got {max_hz}"),
                    ));
                }
                let psd = self.positive(&at.key("psd_m2_s4_per_hz"), raw.psd_m2_s4_per_hz.unwrap_or(1.0))?;
                let s = Spectrum::flat(min_hz, max_hz, psd).map_err(|e| iso("min_hz", e))?;
                (s, format!("flat {min_hz}-{max_hz} Hz"))
            }
            "road" => {
                unused(
                    &[
                        ("min_hz", raw.min_hz.is_some()),
                        ("max_hz", raw.max_hz.is_some()),
                        ("psd_m2_s4_per_hz", raw.psd_m2_s4_per_hz.is_some()),
                        ("path", raw.path.is_some()),
                    ],
                    "road takes road_class and speed_m_per_s",
                )?;
                let class_key = at.key("road_class");
                let Some(class) = &raw.road_class else {
                    return Err(self.error(
                        &class_key,
                        "is required with spectrum = \"road\" (\"A\"..\"H\", ISO 8608)",
                    ));
                };
                let class: RoadClass = class.parse().map_err(|e| iso("road_class", e))?;
                let Some(speed) = raw.speed_m_per_s else {
                    return Err(self.error(&at.key("speed_m_per_s"), "is required with spectrum = \"road\""));
                };
                let speed = self.positive(&at.key("speed_m_per_s"), speed)?;
                let s = Spectrum::road(class, speed).map_err(|e| iso("speed_m_per_s", e))?;
                (s, format!("road {class} at {speed} m/s"))
            }
            "csv" => {
                unused(
                    &[
                        ("min_hz", raw.min_hz.is_some()),
                        ("max_hz", raw.max_hz.is_some()),
                        ("psd_m2_s4_per_hz", raw.psd_m2_s4_per_hz.is_some()),
                        ("road_class", raw.road_class.is_some()),
                        ("speed_m_per_s", raw.speed_m_per_s.is_some()),
                    ],
                    "csv takes path",
                )?;
                let Some(path) = &raw.path else {
                    return Err(self.error(
                        &at.key("path"),
                        "is required with spectrum = \"csv\" (columns frequency_hz, psd_m2_s4_per_hz)",
                    ));
                };
                let (resolved, text) = self.read_input(&at.key("path"), path)?;
                let table =
                    TabulatedPsd::from_csv_str(&text, &resolved.display().to_string()).map_err(|e| iso("path", e))?;
                let label = Path::new(path)
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| path.clone());
                (Spectrum::Table(table), label)
            }
            other => {
                unused(
                    &[
                        ("min_hz", raw.min_hz.is_some()),
                        ("max_hz", raw.max_hz.is_some()),
                        ("psd_m2_s4_per_hz", raw.psd_m2_s4_per_hz.is_some()),
                        ("road_class", raw.road_class.is_some()),
                        ("speed_m_per_s", raw.speed_m_per_s.is_some()),
                        ("path", raw.path.is_some()),
                    ],
                    "a seat-test class is fully defined by its standard",
                )?;
                let class: SeatTestClass = other.parse().map_err(|_| {
                    self.error(
                        &at.key("spectrum"),
                        format!(
                            "unknown spectrum \"{kind}\"; expected \"flat\", \"road\", \"csv\" or a seat-test class \
                             EM1..EM9, IT1..IT4, AG1..AG3"
                        ),
                    )
                })?;
                (Spectrum::seat_test(class), class.name().to_owned())
            }
        };

        let (spectrum, label) = match (raw.rms_ms2, raw.rms_kind) {
            (None, None) => (spectrum, label),
            (None, Some(_)) => {
                return Err(self.error(&at.key("rms_kind"), "needs rms_ms2 (the target r.m.s.) beside it"));
            }
            (Some(target), kind) => {
                let target = self.positive(&at.key("rms_ms2"), target)?;
                let scaled = match kind.unwrap_or(RawRmsKind::Unweighted) {
                    RawRmsKind::Unweighted => spectrum.scaled_to_unweighted_rms(target, band_min, band_max),
                    RawRmsKind::Weighted => spectrum.scaled_to_weighted_rms(target, weighting, band_min, band_max),
                }
                .map_err(|e| iso("rms_ms2", e))?;
                (scaled, format!("{label} scaled to {target} m/s2"))
            }
        };
        let duration_s = raw
            .duration_s
            .map(|d| self.positive(&at.key("duration_s"), d))
            .transpose()?;
        let label = raw.name.clone().filter(|n| !n.trim().is_empty()).unwrap_or(label);
        let panels = match raw.panels_per_decade {
            None => DEFAULT_PANELS_PER_DECADE,
            Some(p) if (1..=10_000).contains(&p) => p as usize,
            Some(p) => {
                return Err(self.error(
                    &at.key("panels_per_decade"),
                    format!("must be between 1 and 10000, got {p}"),
                ));
            }
        };
        Excitation::build(label, spectrum, weighting, (band_min, band_max), duration_s, panels)
            .map_err(|e| iso("band_min_hz", e))
    }
}

#[cfg(test)]
mod tests {
    use crate::study::Study;
    use std::path::Path;

    fn study_with(excitation: &str) -> Result<Study, crate::study::StudyError> {
        let text = format!(
            r#"
[study]
name = "x"
kind = "evaluate"
[occupant]
body_mass_kg = 75.0
seat_load_fraction = 0.7
frame_mass_kg = 10.0
[[occupant.branch]]
mass_kg = 40.0
frequency_hz = 5.0
damping_ratio = 0.4
[seat]
plate_mass_kg = 5.0
[[case]]
name = "rigid"
cushion = false
{excitation}
"#
        );
        Study::from_toml(Path::new("x.toml"), &text)
    }

    #[test]
    fn unit_transmissibility_gives_seat_one_for_every_kind() {
        for ex in [
            "[excitation]\nspectrum = \"flat\"",
            "[excitation]\nspectrum = \"EM6\"",
            "[excitation]\nspectrum = \"IT2\"\nrms_ms2 = 1.0\nrms_kind = \"weighted\"",
            "[excitation]\nspectrum = \"road\"\nroad_class = \"C\"\nspeed_m_per_s = 20.0",
        ] {
            let s = study_with(ex).unwrap();
            let e = s.excitation.as_ref().unwrap();
            let ones = vec![1.0; e.nodes_hz().len()];
            let m = e.metrics(&ones).unwrap();
            assert!((m.value.seat - 1.0).abs() < 1e-12, "{ex}: {}", m.value.seat);
            // The hot path's weights give a_wS = a_wP when |T| = 1.
            let hot: f64 = e.seat_weights().iter().sum::<f64>().sqrt();
            assert!((hot - e.floor_weighted_rms_m_per_s2()).abs() < 1e-12);
        }
    }

    #[test]
    fn default_grid_is_converged_on_the_shipped_seats() {
        // SEAT of every case of studies/iso_inputs.toml on the default grid against 160 panels per
        // decade (2 100 nodes).
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/iso_inputs.toml");
        let s = Study::load(&path).unwrap();
        let crate::study::StudyKind::Evaluate(spec) = &s.kind else {
            panic!("an evaluate study")
        };
        for c in crate::study::evaluate::resolve(&s, spec).unwrap() {
            let e = c.case.excitation.as_ref().unwrap();
            let seat_on = |panels: usize| {
                let g = crate::iso2631::IntegrationGrid::with_panels_per_decade(
                    e.band_hz.0,
                    e.band_hz.1,
                    &e.spectrum,
                    panels,
                )
                .unwrap();
                let t: Vec<f64> = g
                    .nodes_hz()
                    .iter()
                    .map(|&f| c.system.transmissibility(2.0 * std::f64::consts::PI * f).norm_sqr())
                    .collect();
                crate::iso2631::seat_value(&e.spectrum, e.weighting, &g, &t)
                    .unwrap()
                    .seat
            };
            let (coarse, fine) = (seat_on(super::DEFAULT_PANELS_PER_DECADE), seat_on(160));
            assert!(
                (coarse - fine).abs() < 1e-7 * fine,
                "{}: {coarse} vs {fine}",
                c.case.name
            );
        }
    }

    #[test]
    fn weighted_rms_scaling_hits_its_target() {
        let s = study_with("[excitation]\nspectrum = \"EM6\"\nrms_ms2 = 0.8\nrms_kind = \"weighted\"").unwrap();
        let e = s.excitation.unwrap();
        assert!((e.floor_weighted_rms_m_per_s2() - 0.8).abs() < 1e-9);
    }

    #[test]
    fn errors_name_the_key_and_rule() {
        let cases = [
            (
                "[excitation]\nspectrum = \"EM10\"",
                "excitation.spectrum",
                "unknown spectrum",
            ),
            (
                "[excitation]\nspectrum = \"road\"\nspeed_m_per_s = 20.0",
                "excitation.road_class",
                "required",
            ),
            (
                "[excitation]\nspectrum = \"EM6\"\nroad_class = \"C\"",
                "excitation.road_class",
                "no meaning",
            ),
            (
                "[excitation]\nspectrum = \"flat\"\nweighting = \"Wz\"",
                "excitation.weighting",
                "Wk",
            ),
            (
                "[excitation]\nspectrum = \"flat\"\nrms_kind = \"weighted\"",
                "excitation.rms_kind",
                "rms_ms2",
            ),
            (
                "[excitation]\nspectrum = \"flat\"\nduration_s = -1.0",
                "excitation.duration_s",
                "> 0",
            ),
            (
                "[excitation]\nspectrum = \"flat\"\nband_min_hz = 10.0\nband_max_hz = 5.0",
                "excitation.band_max_hz",
                "above",
            ),
        ];
        for (ex, key, rule) in cases {
            let msg = study_with(ex).unwrap_err().to_string();
            assert!(msg.contains(key) && msg.contains(rule), "{ex}: {msg}");
        }
    }
}
