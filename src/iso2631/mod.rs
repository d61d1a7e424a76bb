//! ISO-weighted vibration transmission: frequency weightings, input spectra, SEAT and comfort.
//!
//! This module turns a floor (seat-base) acceleration spectrum and a seat transmissibility into the
//! numbers a seat designer is judged by.
//!
//! ```text
//!     a_w,floor = √( ∫ G(f) W(f)² df )                        [m/s²]   weighted r.m.s. at the floor
//!     a_w,seat  = √( ∫ G(f) |T(f)|² W(f)² df )                [m/s²]   weighted r.m.s. on the cushion
//!     SEAT      = a_w,seat / a_w,floor                        [-]      (Griffin's seat effective
//!                                                                       amplitude transmissibility)
//!     eVDV      = 1.4 · a_w · T_exposure^¼                    [m/s^1.75]
//! ```
//!
//! - G(f): floor acceleration power spectral density, (m/s²)²/Hz, one-sided, f in Hz.
//! - W(f) = |Hh·Hl·Ht·Hs|: the frequency weighting of ISO 2631-1:1997 Annex A, as specified exactly
//!   (the analogue filter products of Formulae 1–5) in ISO 8041-1:2017 (see [`weighting`]).
//! - T(f): seat transmissibility (floor → cushion top), supplied by the caller as |T|² at the nodes
//!   of an [`IntegrationGrid`].
//! - The integrals run over 0.5–80 Hz by default ([`COMFORT_BAND_HZ`], ISO 2631-1's range for
//!   comfort), clipped to where G is non-zero.
//!
//! Submodules:
//! - [`weighting`]: Wb, Wc, Wd, We, Wf, Wj, Wk, Wm as complex responses, factors and phases;
//! - [`spectrum`]: flat bands, seat-test input classes (ISO 7096 EM1–EM9, EN 13490 IT1–IT4,
//!   ISO 5007 AG1–AG3), ISO 8608 road classes A–H, tabulated PSDs from CSV, and scaling by a gain;
//! - [`metrics`]: the integration grid, weighted and unweighted r.m.s., SEAT, the ISO 2631-1 comfort
//!   scale and the estimated vibration dose value;
//! - [`exposure`]: the daily exposure A(8) and daily VDV, against the whole-body action and limit
//!   values of Directive 2002/44/EC;
//! - [`welch`]: Welch's one-sided PSD of a sampled record (a measured record as an `[excitation]`);
//! - `scaling` (private): scaling a spectrum to a target unweighted or weighted r.m.s.
//!   ([`Spectrum::scaled_to_unweighted_rms`], [`Spectrum::scaled_to_weighted_rms`]), which measures
//!   the spectrum with [`metrics`].
//!
//! Dependencies point one way: `weighting` and `spectrum` use nothing of the others (but
//! [`IsoError`]), `metrics` uses both, `scaling` uses all three.
//!
//! Example: SEAT of a single-degree-of-freedom seat (4 Hz, 25 % damping) on a flat spectrum.
//!
//! ```
//! use seatopt::iso2631::{IntegrationGrid, Spectrum, Weighting, comfort_assessment, seat_value};
//!
//! let floor = Spectrum::flat(0.5, 80.0, 1.0)?; // 1 (m/s²)²/Hz from 0.5 to 80 Hz
//! let grid = IntegrationGrid::comfort_band(&floor)?; // 0.5–80 Hz, nodes at the band edges
//! // |T|² at exactly the grid's nodes.
//! let t_sq: Vec<f64> = grid
//!     .nodes_hz()
//!     .iter()
//!     .map(|&f| {
//!         let (r, zeta) = (f / 4.0, 0.25);
//!         let num = 1.0 + (2.0 * zeta * r).powi(2);
//!         let den = (1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2);
//!         num / den
//!     })
//!     .collect();
//! let value = seat_value(&floor, Weighting::Wk, &grid, &t_sq)?;
//! assert!((value.seat - 0.7458).abs() < 1e-3);
//! let comfort = comfort_assessment(value.seat_weighted_rms_m_per_s2)?;
//! assert_eq!(comfort.label(), "extremely uncomfortable");
//! # Ok::<(), seatopt::iso2631::IsoError>(())
//! ```
//!
//! References: ISO 2631-1:1997 (Annex A weightings, Annex C comfort scale); ISO 2631-2:2003 (Wm);
//! ISO 2631-4:2001 and BS 6841:1987 (Wb); ISO 8041-1:2017 (Table 3 filter parameters, Annex B
//! design-goal tables); ISO 7096:2000, EN 13490:2001, ISO 5007:2003 (seat-test spectra); ISO 8608
//! (road profiles); M. J. Griffin, *Handbook of Human Vibration* (1990) for SEAT.

pub mod exposure;
pub mod metrics;
mod scaling;
pub mod spectrum;
pub mod time;
pub mod weighting;
pub mod welch;

pub use metrics::{
    COMFORT_BAND_HZ, ComfortAssessment, ComfortLevel, IntegrationGrid, SeatValue, comfort_assessment, estimated_vdv,
    floor_weighted_rms, seat_value, seat_weighted_rms, unweighted_rms, unweighted_rms_in_band,
};
pub use spectrum::{
    BinnedPsd, FlatBand, RoadClass, RoadInput, SeatTestClass, SeatTestDefinition, Spectrum, TabulatedPsd,
};
pub use weighting::{Weighting, WeightingParameters, third_octave_centre_hz, third_octave_centres_hz};

use thiserror::Error;

/// A value handed to this module that breaks one of its rules; each variant carries the offending
/// value(s). Table variants name the file (or the caller-given source name) and the 1-based line.
#[derive(Debug, Error)]
pub enum IsoError {
    /// A weighting name that is not one of Wb, Wc, Wd, We, Wf, Wj, Wk, Wm.
    #[error("unknown frequency weighting {name:?}: expected one of Wb, Wc, Wd, We, Wf, Wj, Wk, Wm")]
    UnknownWeighting { name: String },
    /// A seat-test class name that is not EM1–EM9, IT1–IT4 or AG1–AG3.
    #[error("unknown seat-test input class {name:?}: expected EM1..EM9, IT1..IT4 or AG1..AG3")]
    UnknownSeatTestClass { name: String },
    /// A road class name that is not A–H.
    #[error("unknown ISO 8608 road class {name:?}: expected one of A..H")]
    UnknownRoadClass { name: String },
    /// A frequency band whose limits are not finite numbers with 0 < min < max (max may be +∞ only
    /// where stated).
    #[error("invalid frequency band {min_hz} .. {max_hz} Hz: need finite 0 < min < max")]
    InvalidBand { min_hz: f64, max_hz: f64 },
    /// A flat PSD level that is not a finite number > 0.
    #[error("flat PSD level must be a finite number > 0 (m/s²)²/Hz, got {psd_m2_s4_per_hz}")]
    InvalidPsdLevel { psd_m2_s4_per_hz: f64 },
    /// A vehicle speed that is not a finite number > 0.
    #[error("road speed must be a finite number > 0 m/s, got {speed_m_per_s}")]
    InvalidSpeed { speed_m_per_s: f64 },
    /// A spectrum gain that is not a finite number > 0.
    #[error("spectrum gain must be a finite number > 0, got {gain}")]
    InvalidGain { gain: f64 },
    /// A target r.m.s. acceleration that is not a finite number > 0.
    #[error("target r.m.s. acceleration must be a finite number > 0 m/s², got {target_rms_m_per_s2}")]
    InvalidTarget { target_rms_m_per_s2: f64 },
    /// The spectrum (times the weighting, where one applies) carries no power in the band, so a
    /// ratio or a scaling is undefined.
    #[error("the spectrum has no power in the band {min_hz} .. {max_hz} Hz")]
    NoPowerInBand { min_hz: f64, max_hz: f64 },
    /// An integration-grid resolution below one panel per decade.
    #[error("panels per decade must be at least 1, got {panels_per_decade}")]
    InvalidResolution { panels_per_decade: usize },
    /// A sample vector whose length differs from the grid's node count.
    #[error("expected {expected} samples (one per grid node), got {found}")]
    SampleCount { expected: usize, found: usize },
    /// A squared transmissibility (or other sample) that is negative or not finite.
    #[error("sample {index} at {frequency_hz} Hz must be a finite number >= 0, got {value}")]
    InvalidSample {
        index: usize,
        frequency_hz: f64,
        value: f64,
    },
    /// A weighted r.m.s. acceleration that is negative or not finite.
    #[error("weighted r.m.s. acceleration must be a finite number >= 0 m/s², got {weighted_rms_m_per_s2}")]
    InvalidAcceleration { weighted_rms_m_per_s2: f64 },
    /// An exposure duration that is negative or not finite.
    #[error("exposure duration must be a finite number >= 0 s, got {duration_s}")]
    InvalidDuration { duration_s: f64 },
    /// A daily exposure duration that is not in (0, 24] h.
    #[error("a daily exposure duration must be a finite number of hours in (0, 24], got {hours}")]
    InvalidExposureHours { hours: f64 },
    /// Tasks whose hours add up to more than a day.
    #[error("the tasks of a day add up to {hours} h, more than 24 h")]
    ExposureDayTooLong { hours: f64 },
    /// A day of measured tasks only: the exposure would not depend on the seat.
    #[error("at least one task of the day must be the seat's own vibration")]
    NoSeatTask,
    /// A vibration dose value that is negative or not finite.
    #[error("a vibration dose value must be a finite number >= 0 m/s^1.75, got {vdv_m_s1_75}")]
    InvalidVdv { vdv_m_s1_75: f64 },
    /// The PSD table could not be read.
    #[error("{file}: cannot read PSD table")]
    TableIo {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// The table's separator or decimal mark cannot be told.
    #[error("{file}: {source}")]
    TableDialect {
        file: String,
        source: Box<crate::csv_text::DialectError>,
    },
    /// The PSD table has no header line.
    #[error("{file}: empty PSD table (expected header `frequency_hz,psd_m2_s4_per_hz`)")]
    TableEmpty { file: String },
    /// The header lacks a required column.
    #[error("{file}:{line}: header has no column `{column}` (expected `frequency_hz,psd_m2_s4_per_hz`)")]
    TableMissingColumn {
        file: String,
        line: usize,
        column: &'static str,
    },
    /// A data row has fewer fields than the header needs.
    #[error("{file}:{line}: no value in column `{column}`")]
    TableMissingValue {
        file: String,
        line: usize,
        column: &'static str,
    },
    /// A field that is not a finite number.
    #[error("{file}:{line}: column `{column}` value {value:?} is not a finite number")]
    TableNonNumeric {
        file: String,
        line: usize,
        column: &'static str,
        value: String,
    },
    /// A frequency that is not > 0.
    #[error("{file}:{line}: frequency must be > 0 Hz, got {frequency_hz}")]
    TableNonPositiveFrequency {
        file: String,
        line: usize,
        frequency_hz: f64,
    },
    /// A negative PSD value.
    #[error("{file}:{line}: PSD must be >= 0 (m/s²)²/Hz, got {psd_m2_s4_per_hz}")]
    TableNegativePsd {
        file: String,
        line: usize,
        psd_m2_s4_per_hz: f64,
    },
    /// A frequency equal to the one before it.
    #[error("{file}:{line}: duplicate frequency {frequency_hz} Hz")]
    TableDuplicateFrequency {
        file: String,
        line: usize,
        frequency_hz: f64,
    },
    /// A frequency below the one before it.
    #[error(
        "{file}:{line}: frequency {frequency_hz} Hz is below the previous row's {previous_hz} Hz (rows must be sorted)"
    )]
    TableUnsortedFrequency {
        file: String,
        line: usize,
        frequency_hz: f64,
        previous_hz: f64,
    },
    /// Fewer than two points, or point lists of different lengths.
    #[error(
        "{file}: a PSD table needs at least 2 points with one PSD value each, got {frequencies} frequencies and {values} values"
    )]
    TableTooFewPoints {
        file: String,
        frequencies: usize,
        values: usize,
    },
}

/// Result alias of this module.
pub type Result<T> = std::result::Result<T, IsoError>;
