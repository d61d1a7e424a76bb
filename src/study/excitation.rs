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
//!
//! `spectrum = "record"` takes a measured floor record (`path`, columns `time_s` and
//! `acceleration_m_s2`), read and detrended exactly as a `[signal]` record (mean and linear trend,
//! then the zero-phase drift high pass at half the weighting's band-limiting corner; see
//! [`crate::signal::record`]), and turns it into G(f) by Welch's method ([`crate::iso2631::welch`]):
//! `welch_window` (default "hann"), `welch_segment_s` (default [`DEFAULT_SEGMENT_S`] = 10 s, i.e.
//! 0.1 Hz bins, shortened to the record's length) and `welch_overlap` (default 0.5). The bins above
//! 0 Hz are the spectrum, constant over each bin ([`BinnedPsd`]), so that the quadrature
//! integrates Σ_k P_k ∫_bin W² df and the spectrum's mean square is the estimate's. The record's
//! weighted r.m.s. is then known twice, and both are kept ([`RecordSpectrum`]):
//!
//! ```text
//!     a_w,freq = √( ∫ G_welch(f) W(f)² df )   over band_min_hz–band_max_hz
//!     a_w,time = √( mean a_w(t)² )             the record weighted in time (iso2631::time), all frequencies
//! ```
//!
//! Their ratio shows what the spectrum loses or adds: leakage of the window, bins outside the
//! band, a record too short for its lowest frequencies. A table (`"csv"`) or a record PSD whose
//! frequencies do not reach both ends of the band is zero where they do not: the check warns,
//! naming the file, the range covered and the band.

use super::spec::{RawExcitation, RawRmsKind};
use super::{Checker, KeyPath, StudyError};
use crate::iso2631::welch::{DEFAULT_OVERLAP, DEFAULT_SEGMENT_S, WelchError, WelchWindow, welch};
use crate::iso2631::{
    BinnedPsd, COMFORT_BAND_HZ, IntegrationGrid, RoadClass, SeatTestClass, SeatValue, Spectrum, TabulatedPsd,
    Weighting, comfort_assessment, estimated_vdv, floor_weighted_rms, seat_value,
};
use crate::signal::record::{RecordColumns, from_csv_text};
use std::path::Path;

/// A measured record used as an excitation (`spectrum = "record"`): how its PSD was estimated and
/// its weighted r.m.s. from the PSD and from the time history.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSpectrum {
    /// The record's file, as the study names it.
    pub file: String,
    pub samples: usize,
    pub sample_rate_hz: f64,
    pub window: WelchWindow,
    /// Welch segment length, s.
    pub segment_s: f64,
    /// Overlap of consecutive segments as used (whole samples), fraction of a segment.
    pub overlap: f64,
    /// Segments averaged.
    pub segments: usize,
    /// Bin spacing, Hz.
    pub resolution_hz: f64,
    /// Mean square of the detrended record, (m/s²)².
    pub mean_square_m2_s4: f64,
    /// Σ P_k Δf over every bin of the PSD, (m/s²)² (Parseval: ≈ the mean square).
    pub psd_mean_square_m2_s4: f64,
    /// a_w of the record weighted in time (ISO 2631-1 §6.1), m/s².
    pub weighted_rms_time_ms2: f64,
    /// a_w from the PSD over the excitation's band, before any `rms_ms2` rescaling, m/s².
    pub weighted_rms_frequency_ms2: f64,
}

impl RecordSpectrum {
    /// Frequency-domain over time-domain a_w.
    pub fn ratio(&self) -> f64 {
        self.weighted_rms_frequency_ms2 / self.weighted_rms_time_ms2
    }

    /// One line for summaries and `seatopt check`.
    pub fn describe(&self, weighting: Weighting, band_hz: (f64, f64)) -> String {
        format!(
            "record {}: {} samples at {} Hz ({:.1} s); Welch PSD ({} window, {} s segments, overlap {}, {} segments, \
             {:.4} Hz bins); {weighting} a_w from the PSD over {}-{} Hz {:.4} m/s², from the time history {:.4} m/s² \
             (ratio {:.4})",
            self.file,
            self.samples,
            self.sample_rate_hz,
            self.samples as f64 / self.sample_rate_hz,
            self.window,
            self.segment_s,
            self.overlap,
            self.segments,
            self.resolution_hz,
            band_hz.0,
            band_hz.1,
            self.weighted_rms_frequency_ms2,
            self.weighted_rms_time_ms2,
            self.ratio()
        )
    }
}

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
    /// The measured record behind a `spectrum = "record"`.
    pub record: Option<RecordSpectrum>,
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
        let label = format!("{} at {target_m_per_s2} m/s² r.m.s.", self.label);
        let mut e = Self::build(
            label,
            spectrum,
            self.weighting,
            self.band_hz,
            self.duration_s,
            self.panels_per_decade,
        )?;
        e.record = self.record.clone();
        Ok(e)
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
            record: None,
        })
    }

    /// The line that sets a record's frequency- and time-domain a_w side by side
    /// (`spectrum = "record"` only).
    pub fn record_line(&self) -> Option<String> {
        self.record.as_ref().map(|r| r.describe(self.weighting, self.band_hz))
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
        let mut record = None;
        let (spectrum, label) = match kind.to_ascii_lowercase().as_str() {
            "flat" => {
                unused(
                    &[
                        ("road_class", raw.road_class.is_some()),
                        ("speed_m_per_s", raw.speed_m_per_s.is_some()),
                        ("path", raw.path.is_some()),
                        ("welch_window", raw.welch_window.is_some()),
                        ("welch_segment_s", raw.welch_segment_s.is_some()),
                        ("welch_overlap", raw.welch_overlap.is_some()),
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
                        ("welch_window", raw.welch_window.is_some()),
                        ("welch_segment_s", raw.welch_segment_s.is_some()),
                        ("welch_overlap", raw.welch_overlap.is_some()),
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
                        ("welch_window", raw.welch_window.is_some()),
                        ("welch_segment_s", raw.welch_segment_s.is_some()),
                        ("welch_overlap", raw.welch_overlap.is_some()),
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
                let f = table.frequencies_hz();
                self.warn_coverage(&at.key("path"), path, (f[0], f[f.len() - 1]), (band_min, band_max));
                (Spectrum::Table(table), file_label(path))
            }
            "record" => {
                unused(
                    &[
                        ("min_hz", raw.min_hz.is_some()),
                        ("max_hz", raw.max_hz.is_some()),
                        ("psd_m2_s4_per_hz", raw.psd_m2_s4_per_hz.is_some()),
                        ("road_class", raw.road_class.is_some()),
                        ("speed_m_per_s", raw.speed_m_per_s.is_some()),
                    ],
                    "record takes path, welch_window, welch_segment_s, welch_overlap",
                )?;
                let Some(path) = &raw.path else {
                    return Err(self.error(
                        &at.key("path"),
                        "is required with spectrum = \"record\" (columns time_s, acceleration_m_s2)",
                    ));
                };
                let (spectrum, found) = self.record_spectrum(raw, at, path, weighting, (band_min, band_max), panels)?;
                record = Some(found);
                (spectrum, file_label(path))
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
                        ("welch_window", raw.welch_window.is_some()),
                        ("welch_segment_s", raw.welch_segment_s.is_some()),
                        ("welch_overlap", raw.welch_overlap.is_some()),
                    ],
                    "a seat-test class is fully defined by its standard",
                )?;
                let class: SeatTestClass = other.parse().map_err(|_| {
                    self.error(
                        &at.key("spectrum"),
                        format!(
                            "unknown spectrum \"{kind}\"; expected \"flat\", \"road\", \"csv\", \"record\" or a seat-test class \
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
                (scaled, format!("{label} scaled to {target} m/s²"))
            }
        };
        let duration_s = raw
            .duration_s
            .map(|d| self.positive(&at.key("duration_s"), d))
            .transpose()?;
        let label = raw.name.clone().filter(|n| !n.trim().is_empty()).unwrap_or(label);
        let mut e = Excitation::build(label, spectrum, weighting, (band_min, band_max), duration_s, panels)
            .map_err(|e| iso("band_min_hz", e))?;
        e.record = record;
        Ok(e)
    }

    /// The Welch PSD of the record at `path` and what it gives (see the module docs).
    fn record_spectrum(
        &self,
        raw: &RawExcitation,
        at: &KeyPath,
        path: &str,
        weighting: Weighting,
        band_hz: (f64, f64),
        panels: usize,
    ) -> Result<(Spectrum, RecordSpectrum), StudyError> {
        let path_key = at.key("path");
        let (resolved, text) = self.read_input(&path_key, path)?;
        // The drift filter of a [signal] record: half the weighting's band-limiting corner.
        let cutoff = weighting.parameters().f1_hz / 2.0;
        let signal = from_csv_text(&resolved, &text, &RecordColumns::default(), cutoff)
            .map_err(|e| self.error(&path_key, e.to_string()))?;
        let (x, fs) = (&signal.acceleration_m_s2, signal.sample_rate_hz);
        let window: WelchWindow = match &raw.welch_window {
            None => WelchWindow::Hann,
            Some(w) => w
                .parse()
                .map_err(|e: WelchError| self.error(&at.key("welch_window"), e.to_string()))?,
        };
        let record_s = x.len() as f64 / fs;
        let segment_samples = match raw.welch_segment_s {
            None => ((DEFAULT_SEGMENT_S * fs).round() as usize).min(x.len()),
            Some(seg) => {
                let key = at.key("welch_segment_s");
                let seg = self.positive(&key, seg)?;
                let n = (seg * fs).round() as usize;
                if n > x.len() {
                    return Err(self.error(
                        &key,
                        format!(
                            "{seg} s is longer than the record {path} ({record_s} s, {} samples at {fs} Hz); a segment \
                             is at most the record's length",
                            x.len()
                        ),
                    ));
                }
                n
            }
        };
        let overlap = match raw.welch_overlap {
            None => DEFAULT_OVERLAP,
            Some(o) if o.is_finite() && (0.0..1.0).contains(&o) => o,
            Some(o) => {
                return Err(self.error(
                    &at.key("welch_overlap"),
                    format!("must be at least 0 and below 1, got {o}"),
                ));
            }
        };
        let psd = welch(x, fs, window, segment_samples, overlap).map_err(|e| {
            let key = match e {
                WelchError::InvalidOverlap { .. } => "welch_overlap",
                _ => "welch_segment_s",
            };
            self.error(&at.key(key), format!("{path}: {e}"))
        })?;
        // The bins above 0 Hz (the DC bin of a detrended record holds next to nothing).
        let df = psd.resolution_hz();
        let bins = BinnedPsd::new(
            format!("{} (Welch PSD)", resolved.display()),
            df,
            df,
            psd.psd_m2_s4_per_hz[1..].to_vec(),
        )
        .map_err(|e| self.error(&path_key, e.to_string()))?;
        let top = psd.frequencies_hz[psd.frequencies_hz.len() - 1];
        self.warn_coverage(&path_key, path, (df, top), band_hz);
        let spectrum = Spectrum::Bins(bins);

        let located = |e: &dyn std::fmt::Display| self.error(&path_key, format!("{path}: {e}"));
        let weighted = crate::iso2631::time::weight(x, fs, weighting).map_err(|e| located(&e))?;
        let time = crate::iso2631::time::metrics(&weighted, fs).map_err(|e| located(&e))?;
        let grid = IntegrationGrid::with_panels_per_decade(band_hz.0, band_hz.1, &spectrum, panels)
            .map_err(|e| located(&e))?;
        let record = RecordSpectrum {
            file: path.to_owned(),
            samples: x.len(),
            sample_rate_hz: fs,
            window,
            segment_s: psd.segment_s(),
            overlap: psd.overlap_samples as f64 / psd.segment_samples as f64,
            segments: psd.segments,
            resolution_hz: psd.resolution_hz(),
            mean_square_m2_s4: x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64,
            psd_mean_square_m2_s4: psd.mean_square(),
            weighted_rms_time_ms2: time.weighted_rms_ms2,
            weighted_rms_frequency_ms2: floor_weighted_rms(&spectrum, weighting, &grid),
        };
        Ok((spectrum, record))
    }

    /// Warn when a PSD given at `covered_hz` does not reach both ends of the integration band.
    fn warn_coverage(&self, key: &KeyPath, file: &str, covered_hz: (f64, f64), band_hz: (f64, f64)) {
        // A point within 0.1 % of a band edge covers it.
        let short_low = covered_hz.0 > band_hz.0 * (1.0 + 1e-3);
        let short_high = covered_hz.1 < band_hz.1 * (1.0 - 1e-3);
        if !(short_low || short_high) {
            return;
        }
        let mut gaps = Vec::new();
        if short_low {
            gaps.push(format!("{}-{} Hz", band_hz.0, covered_hz.0.min(band_hz.1)));
        }
        if short_high {
            gaps.push(format!("{}-{} Hz", covered_hz.1.max(band_hz.0), band_hz.1));
        }
        self.warn(
            key,
            format!(
                "the PSD of {file} covers {}-{} Hz, but the integration band is {}-{} Hz: the spectrum is zero in {} \
                 (extend the table or the record, or set band_min_hz / band_max_hz)",
                covered_hz.0,
                covered_hz.1,
                band_hz.0,
                band_hz.1,
                gaps.join(" and ")
            ),
        );
    }
}

/// The file name of `path`, for tables.
fn file_label(path: &str) -> String {
    Path::new(path)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.to_owned())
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

    /// A record of `seconds` at 200 Hz from `f(t)`, written to a temporary file.
    fn record(dir: &Path, seconds: f64, f: impl Fn(f64) -> f64) -> std::path::PathBuf {
        let path = dir.join("record.csv");
        let mut text = String::from("time_s,acceleration_m_s2\n");
        for i in 0..(seconds * 200.0) as usize {
            let t = i as f64 / 200.0;
            text.push_str(&format!("{t},{}\n", f(t)));
        }
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn a_record_spectrum_keeps_the_records_mean_square_and_weighted_rms() {
        // Sines at 2, 5 and 16 Hz: a_w = √(Σ (A_i W(f_i))² / 2) both ways.
        let dir = tempfile::tempdir().unwrap();
        let lines = [(2.0, 1.0), (5.0, 0.5), (16.0, 0.8)];
        let path = record(dir.path(), 60.0, |t| {
            lines
                .iter()
                .map(|&(f, a)| a * (2.0 * std::f64::consts::PI * f * t).sin())
                .sum()
        });
        let s = study_with(&format!(
            "[excitation]\nspectrum = \"record\"\npath = \"{}\"",
            path.display()
        ))
        .unwrap();
        let e = s.excitation.unwrap();
        let r = e.record.as_ref().unwrap();
        assert_eq!((r.segments, r.window.name()), (11, "hann"));
        assert!((r.resolution_hz - 0.1).abs() < 1e-12 && (r.segment_s - 10.0).abs() < 1e-12);
        // Parseval: the PSD over every bin holds the record's mean square (Σ A²/2 = 0.945).
        let expected_ms: f64 = lines.iter().map(|&(_, a)| a * a / 2.0).sum();
        assert!((r.mean_square_m2_s4 - expected_ms).abs() < 1e-3 * expected_ms);
        assert!((r.psd_mean_square_m2_s4 - r.mean_square_m2_s4).abs() < 1e-3 * r.mean_square_m2_s4);
        let w = crate::iso2631::Weighting::Wk;
        let exact: f64 = lines
            .iter()
            .map(|&(f, a)| (a * w.factor(f)).powi(2) / 2.0)
            .sum::<f64>()
            .sqrt();
        assert!(
            (r.weighted_rms_time_ms2 - exact).abs() < 5e-3 * exact,
            "{} vs {exact}",
            r.weighted_rms_time_ms2
        );
        assert!(
            (r.weighted_rms_frequency_ms2 - exact).abs() < 5e-3 * exact,
            "{} vs {exact}",
            r.weighted_rms_frequency_ms2
        );
        assert!((e.floor_weighted_rms_m_per_s2() - r.weighted_rms_frequency_ms2).abs() < 1e-12);
        assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    }

    #[test]
    fn a_table_short_of_the_band_is_warned_about() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("psd.csv");
        std::fs::write(&path, "frequency_hz,psd_m2_s4_per_hz\n1,1\n50,1\n").unwrap();
        let s = study_with(&format!(
            "[excitation]\nspectrum = \"csv\"\npath = \"{}\"",
            path.display()
        ))
        .unwrap();
        assert_eq!(s.warnings.len(), 1);
        let w = &s.warnings[0];
        assert_eq!(w.key, "excitation.path");
        assert!(
            w.message.contains("covers 1-50 Hz") && w.message.contains("0.5-80 Hz"),
            "{}",
            w.message
        );
        // Inside the band it is silent.
        let s = study_with(&format!(
            "[excitation]\nspectrum = \"csv\"\npath = \"{}\"\nband_min_hz = 1.0\nband_max_hz = 50.0",
            path.display()
        ))
        .unwrap();
        assert!(s.warnings.is_empty());
    }
}
