//! Floor (seat-base) vertical acceleration spectra: one-sided PSDs G(f) in (m/s²)²/Hz, f in Hz.
//!
//! Kinds of [`Spectrum`]:
//!
//! - **Flat band** ([`FlatBand`]): G(f) = G0 for min ≤ f ≤ max, 0 outside.
//! - **Seat-test input classes** ([`SeatTestClass`]): the simulator inputs of ISO 7096:2000
//!   (earth-moving machinery, EM1–EM9), EN 13490:2001 (industrial trucks, IT1–IT4) and
//!   ISO 5007:2003 (agricultural tractors, AG1–AG3), each
//!
//!   ```text
//!       G(f) = G0 · |HP(f)|² · |LP(f)|²,   |HP|² = 1 / (1 + (fh/f)^(2 nh)),   |LP|² = 1 / (1 + (f/fl)^(2 nl))
//!   ```
//!
//!   with Butterworth high- and low-pass sections of orders nh, nl (the magnitude of a cascade of
//!   Butterworth second-order sections, Q = 0.541/1.306 for order 4, 0.510/0.601/0.900/2.563 for
//!   order 8). Every class states an unweighted r.m.s. over a band (0.89–11.22 Hz or
//!   0.89–17.78 Hz, the outer edges of the one-third-octave bands 1–10 Hz or 1–16 Hz); see
//!   [`SeatTestClass::definition`].
//! - **ISO 8608 road classes A–H** ([`RoadInput`]) at speed v, before any vehicle transfer
//!   function (the acceleration of the road surface under the wheel):
//!
//!   ```text
//!       Gd(n) = Gd(n0) (n/n0)^-2,   n0 = 0.1 cycle/m,   Gd(n0) = 16·4^j ×10⁻⁶ m³ (A: j = 0 … H: j = 7)
//!   ```
//!
//!   Derivation of the temporal acceleration PSD: a profile with spatial frequency n [cycle/m]
//!   passed at speed v [m/s] appears at temporal frequency f = n v. Power is conserved across the
//!   change of variable, Gz(f) df = Gd(n) dn with dn = df / v, so the displacement PSD in time is
//!   Gz(f) = Gd(f/v) / v = Gd(n0) n0² v² f⁻² / v = Gd(n0) n0² v / f² [m²/Hz]. Differentiating twice
//!   multiplies the PSD by (2πf)⁴:
//!
//!   ```text
//!       Ga(f) = (2πf)⁴ · Gd(n0) n0² v / f² = 16 π⁴ Gd(n0) n0² v f²      [(m/s²)²/Hz]
//!   ```
//!
//!   It grows without bound with f, so the integration band matters.
//! - **Tabulated** ([`TabulatedPsd`]): points read from a CSV file with header
//!   `frequency_hz,psd_m2_s4_per_hz`, interpolated log-log between points (linearly where a point is
//!   zero) and zero outside the table.
//! - **Binned** ([`BinnedPsd`]): a PSD estimated on equally spaced bins f_k = f_0 + kΔf (a Welch
//!   estimate of a measured record), constant over each bin [f_k − Δf/2, f_k + Δf/2) and zero
//!   outside them, so that its integral over the bins is Σ P_k Δf, the estimate's mean square
//!   (interpolating between bins would not keep it: log-log between a line's peak bin and its
//!   neighbours loses most of the line's power).
//! - **Scaled**: any of the above times a gain, e.g. to reach a target unweighted or weighted r.m.s.
//!   ([`Spectrum::scaled_to_unweighted_rms`], [`Spectrum::scaled_to_weighted_rms`]).
//!
//! This module owns the PSD shapes, their parameters and their checked construction, and depends on
//! nothing else in `iso2631` but its error type. Measuring a spectrum (r.m.s., SEAT) belongs to
//! [`super::metrics`], which builds on this module; scaling a spectrum to a target r.m.s. needs that
//! measurement and is defined beside it, in `scaling.rs`.
//!
//! Seat-test constants: ISO 7096:2000 (EN ISO 7096:2000), EN 13490:2001 and ISO 5007:2003, as
//! transcribed in the HVLab Human Response to Vibration toolbox of ISVR, University of Southampton
//! (`hvtestspectrum.m` issue 1.1, PSD filters and G0; `hvtestsignal.m` issue 2.1, r.m.s. values and
//! their bands). EM1, EM6, IT2 and AG1 agree with docs/model.md §5. The PSD of every class
//! reproduces its printed r.m.s. within 0.5 % except EM7 — see [`SeatTestClass::Em7`].

use super::{IsoError, Result};
use crate::csv_text;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::fmt;
use std::path::Path;
use std::str::FromStr;

/// A floor acceleration PSD, (m/s²)²/Hz. Construct through the checked constructors of its parts.
#[derive(Debug, Clone, PartialEq)]
pub enum Spectrum {
    /// Flat band, zero outside.
    Flat(FlatBand),
    /// A seat-test input class of ISO 7096 / EN 13490 / ISO 5007.
    SeatTest(SeatTestClass),
    /// ISO 8608 road class at a speed.
    Road(RoadInput),
    /// Tabulated PSD.
    Table(TabulatedPsd),
    /// A PSD on equally spaced bins, constant over each.
    Bins(BinnedPsd),
    /// Another spectrum times a gain.
    Scaled(ScaledSpectrum),
}

/// A spectrum multiplied by a positive gain (on the PSD, i.e. the r.m.s. scales by √gain).
#[derive(Debug, Clone, PartialEq)]
pub struct ScaledSpectrum {
    gain: f64,
    base: Box<Spectrum>,
}

impl ScaledSpectrum {
    /// The PSD gain.
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// The unscaled spectrum (never itself `Scaled`: gains are merged).
    pub fn base(&self) -> &Spectrum {
        &self.base
    }
}

impl Spectrum {
    /// A flat band; see [`FlatBand::new`].
    pub fn flat(min_hz: f64, max_hz: f64, psd_m2_s4_per_hz: f64) -> Result<Self> {
        FlatBand::new(min_hz, max_hz, psd_m2_s4_per_hz).map(Spectrum::Flat)
    }

    /// A seat-test input class.
    pub fn seat_test(class: SeatTestClass) -> Self {
        Spectrum::SeatTest(class)
    }

    /// An ISO 8608 road class at `speed_m_per_s`; see [`RoadInput::new`].
    pub fn road(class: RoadClass, speed_m_per_s: f64) -> Result<Self> {
        RoadInput::new(class, speed_m_per_s).map(Spectrum::Road)
    }

    /// PSD at `frequency_hz`, (m/s²)²/Hz; 0 for f ≤ 0 or a non-finite f.
    pub fn psd(&self, frequency_hz: f64) -> f64 {
        if !(frequency_hz.is_finite() && frequency_hz > 0.0) {
            return 0.0;
        }
        match self {
            Spectrum::Flat(band) => band.psd(frequency_hz),
            Spectrum::SeatTest(class) => class.psd(frequency_hz),
            Spectrum::Road(road) => road.acceleration_psd(frequency_hz),
            Spectrum::Table(table) => table.psd(frequency_hz),
            Spectrum::Bins(bins) => bins.psd(frequency_hz),
            Spectrum::Scaled(scaled) => scaled.gain * scaled.base.psd(frequency_hz),
        }
    }

    /// The PSD gain relative to the unscaled spectrum (1 unless `Scaled`).
    pub fn gain(&self) -> f64 {
        match self {
            Spectrum::Scaled(scaled) => scaled.gain,
            _ => 1.0,
        }
    }

    /// The unscaled spectrum (self unless `Scaled`).
    pub fn base(&self) -> &Spectrum {
        match self {
            Spectrum::Scaled(scaled) => &scaled.base,
            other => other,
        }
    }

    /// Frequencies where the PSD has a discontinuity, a kink or a corner, ascending: band edges of a
    /// flat band, filter corners of a seat-test class, table points. An integration grid puts panel
    /// boundaries there.
    pub fn breakpoints_hz(&self) -> Vec<f64> {
        match self {
            Spectrum::Flat(band) => vec![band.min_hz, band.max_hz],
            Spectrum::SeatTest(class) => {
                let d = class.definition();
                let mut corners = vec![d.high_pass_hz, d.low_pass_hz];
                corners.sort_by(f64::total_cmp);
                corners
            }
            Spectrum::Road(_) => Vec::new(),
            Spectrum::Table(table) => table.frequencies_hz.clone(),
            Spectrum::Bins(bins) => (0..=bins.values.len()).map(|k| bins.edge_hz(k)).collect(),
            Spectrum::Scaled(scaled) => scaled.base.breakpoints_hz(),
        }
    }

    /// The closed frequency range outside which the PSD is zero, `(0, ∞)` when unbounded; `None`
    /// when the PSD is zero everywhere (a table of zeros).
    pub fn support_hz(&self) -> Option<(f64, f64)> {
        match self {
            Spectrum::Flat(band) => Some((band.min_hz, band.max_hz)),
            Spectrum::SeatTest(_) | Spectrum::Road(_) => Some((0.0, f64::INFINITY)),
            Spectrum::Table(table) => table.support_hz(),
            Spectrum::Bins(bins) => bins.support_hz(),
            Spectrum::Scaled(scaled) => scaled.base.support_hz(),
        }
    }

    /// This spectrum with its PSD multiplied by `gain` (finite, > 0); gains of nested scalings are
    /// merged.
    pub fn scaled(self, gain: f64) -> Result<Self> {
        if !(gain.is_finite() && gain > 0.0) {
            return Err(IsoError::InvalidGain { gain });
        }
        Ok(match self {
            Spectrum::Scaled(ScaledSpectrum { gain: inner, base }) => Spectrum::Scaled(ScaledSpectrum {
                gain: inner * gain,
                base,
            }),
            other => Spectrum::Scaled(ScaledSpectrum {
                gain,
                base: Box::new(other),
            }),
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Flat band
// ---------------------------------------------------------------------------------------------

/// A flat PSD level over a closed band, zero outside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlatBand {
    min_hz: f64,
    max_hz: f64,
    psd_m2_s4_per_hz: f64,
}

impl FlatBand {
    /// Checked: 0 < min_hz < max_hz, both finite; psd finite and > 0.
    pub fn new(min_hz: f64, max_hz: f64, psd_m2_s4_per_hz: f64) -> Result<Self> {
        if !(min_hz.is_finite() && max_hz.is_finite() && min_hz > 0.0 && min_hz < max_hz) {
            return Err(IsoError::InvalidBand { min_hz, max_hz });
        }
        if !(psd_m2_s4_per_hz.is_finite() && psd_m2_s4_per_hz > 0.0) {
            return Err(IsoError::InvalidPsdLevel { psd_m2_s4_per_hz });
        }
        Ok(Self {
            min_hz,
            max_hz,
            psd_m2_s4_per_hz,
        })
    }

    /// Lower band edge, Hz.
    pub fn min_hz(&self) -> f64 {
        self.min_hz
    }

    /// Upper band edge, Hz.
    pub fn max_hz(&self) -> f64 {
        self.max_hz
    }

    /// PSD level inside the band, (m/s²)²/Hz.
    pub fn psd_m2_s4_per_hz(&self) -> f64 {
        self.psd_m2_s4_per_hz
    }

    /// G(f): the level for min ≤ f ≤ max, 0 outside.
    pub fn psd(&self, frequency_hz: f64) -> f64 {
        if frequency_hz >= self.min_hz && frequency_hz <= self.max_hz {
            self.psd_m2_s4_per_hz
        } else {
            0.0
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Seat-test input classes
// ---------------------------------------------------------------------------------------------

/// Simulated-input spectral classes of the seat-test standards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum SeatTestClass {
    /// ISO 7096:2000 class EM1.
    Em1,
    /// ISO 7096:2000 class EM2.
    Em2,
    /// ISO 7096:2000 class EM3.
    Em3,
    /// ISO 7096:2000 class EM4.
    Em4,
    /// ISO 7096:2000 class EM5.
    Em5,
    /// ISO 7096:2000 class EM6.
    Em6,
    /// ISO 7096:2000 class EM7. Known disagreement: the standard's PSD (identical to AG1's:
    /// HP 3.0 Hz and LP 3.5 Hz, 8th order, G0 = 9.25 (m/s²)²/Hz) integrates to 2.255 m/s² over
    /// 0.89–11.22 Hz, while the r.m.s. printed for EM7 is 2.36 m/s² (4.4 % more). The identical AG1
    /// PSD is printed with 2.26 m/s², which it reproduces, so we take 2.36 to be the inconsistent
    /// number and **follow the PSD**. [`SeatTestDefinition::published_rms_m_per_s2`] still reports
    /// 2.36; to reproduce it, use [`Spectrum::scaled_to_unweighted_rms`] with (2.36, 0.89, 11.22).
    Em7,
    /// ISO 7096:2000 class EM8.
    Em8,
    /// ISO 7096:2000 class EM9.
    Em9,
    /// EN 13490:2001 class IT1.
    It1,
    /// EN 13490:2001 class IT2.
    It2,
    /// EN 13490:2001 class IT3.
    It3,
    /// EN 13490:2001 class IT4.
    It4,
    /// ISO 5007:2003 class AG1 (tractors up to 3 600 kg).
    Ag1,
    /// ISO 5007:2003 class AG2 (tractors of 3 600 kg to 6 500 kg).
    Ag2,
    /// ISO 5007:2003 class AG3 (tractors over 6 500 kg).
    Ag3,
}

/// The definition of one seat-test input class (see the module docs for the sources).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeatTestDefinition {
    /// Defining standard.
    pub standard: &'static str,
    /// Butterworth high-pass corner fh, Hz.
    pub high_pass_hz: f64,
    /// High-pass order nh.
    pub high_pass_order: u32,
    /// Butterworth low-pass corner fl, Hz.
    pub low_pass_hz: f64,
    /// Low-pass order nl.
    pub low_pass_order: u32,
    /// PSD scale G0, (m/s²)²/Hz.
    pub g0_m2_s4_per_hz: f64,
    /// Unweighted r.m.s. acceleration the standard prints for the class, m/s².
    pub published_rms_m_per_s2: f64,
    /// The band the printed r.m.s. refers to, Hz.
    pub rms_band_hz: (f64, f64),
}

const BAND_TO_10_HZ: (f64, f64) = (0.89, 11.22);
const BAND_TO_16_HZ: (f64, f64) = (0.89, 17.78);

const fn class(
    standard: &'static str,
    high_pass: (f64, u32),
    low_pass: (f64, u32),
    g0_m2_s4_per_hz: f64,
    published_rms_m_per_s2: f64,
    rms_band_hz: (f64, f64),
) -> SeatTestDefinition {
    SeatTestDefinition {
        standard,
        high_pass_hz: high_pass.0,
        high_pass_order: high_pass.1,
        low_pass_hz: low_pass.0,
        low_pass_order: low_pass.1,
        g0_m2_s4_per_hz,
        published_rms_m_per_s2,
        rms_band_hz,
    }
}

const ISO_7096: &str = "ISO 7096:2000";
const EN_13490: &str = "EN 13490:2001";
const ISO_5007: &str = "ISO 5007:2003";

impl SeatTestClass {
    /// Every class, EM1..EM9, IT1..IT4, AG1..AG3.
    pub const ALL: [SeatTestClass; 16] = [
        SeatTestClass::Em1,
        SeatTestClass::Em2,
        SeatTestClass::Em3,
        SeatTestClass::Em4,
        SeatTestClass::Em5,
        SeatTestClass::Em6,
        SeatTestClass::Em7,
        SeatTestClass::Em8,
        SeatTestClass::Em9,
        SeatTestClass::It1,
        SeatTestClass::It2,
        SeatTestClass::It3,
        SeatTestClass::It4,
        SeatTestClass::Ag1,
        SeatTestClass::Ag2,
        SeatTestClass::Ag3,
    ];

    /// Every class.
    pub fn all() -> &'static [SeatTestClass] {
        &Self::ALL
    }

    /// Canonical name ("EM6", "IT2", "AG1", …).
    pub fn name(self) -> &'static str {
        match self {
            SeatTestClass::Em1 => "EM1",
            SeatTestClass::Em2 => "EM2",
            SeatTestClass::Em3 => "EM3",
            SeatTestClass::Em4 => "EM4",
            SeatTestClass::Em5 => "EM5",
            SeatTestClass::Em6 => "EM6",
            SeatTestClass::Em7 => "EM7",
            SeatTestClass::Em8 => "EM8",
            SeatTestClass::Em9 => "EM9",
            SeatTestClass::It1 => "IT1",
            SeatTestClass::It2 => "IT2",
            SeatTestClass::It3 => "IT3",
            SeatTestClass::It4 => "IT4",
            SeatTestClass::Ag1 => "AG1",
            SeatTestClass::Ag2 => "AG2",
            SeatTestClass::Ag3 => "AG3",
        }
    }

    /// The class definition: filter corners and orders, G0, printed r.m.s. and its band.
    pub fn definition(self) -> SeatTestDefinition {
        match self {
            SeatTestClass::Em1 => class(ISO_7096, (1.5, 4), (2.5, 4), 2.82, 1.71, BAND_TO_10_HZ),
            SeatTestClass::Em2 => class(ISO_7096, (1.5, 4), (3.0, 4), 2.72, 2.05, BAND_TO_10_HZ),
            SeatTestClass::Em3 => class(ISO_7096, (1.5, 4), (3.0, 4), 1.93, 1.73, BAND_TO_10_HZ),
            SeatTestClass::Em4 => class(ISO_7096, (1.5, 4), (3.0, 4), 0.60, 0.96, BAND_TO_10_HZ),
            SeatTestClass::Em5 => class(ISO_7096, (1.5, 4), (3.5, 1), 1.11, 1.94, BAND_TO_16_HZ),
            SeatTestClass::Em6 => class(ISO_7096, (6.5, 2), (9.0, 2), 0.79, 1.65, BAND_TO_16_HZ),
            SeatTestClass::Em7 => class(ISO_7096, (3.0, 8), (3.5, 8), 9.25, 2.36, BAND_TO_10_HZ),
            SeatTestClass::Em8 => class(ISO_7096, (3.0, 4), (3.0, 2), 1.45, 1.05, BAND_TO_16_HZ),
            SeatTestClass::Em9 => class(ISO_7096, (3.5, 4), (4.0, 2), 2.10, 1.63, BAND_TO_16_HZ),
            SeatTestClass::It1 => class(EN_13490, (4.5, 4), (5.0, 2), 1.66, 1.58, BAND_TO_16_HZ),
            SeatTestClass::It2 => class(EN_13490, (3.0, 4), (3.0, 2), 1.45, 1.05, BAND_TO_16_HZ),
            SeatTestClass::It3 => class(EN_13490, (1.5, 4), (3.0, 4), 0.60, 0.96, BAND_TO_10_HZ),
            SeatTestClass::It4 => class(EN_13490, (1.5, 4), (3.0, 4), 1.64, 1.59, BAND_TO_16_HZ),
            SeatTestClass::Ag1 => class(ISO_5007, (3.0, 8), (3.5, 8), 9.25, 2.26, BAND_TO_10_HZ),
            SeatTestClass::Ag2 => class(ISO_5007, (2.1, 8), (2.6, 8), 7.22, 1.94, BAND_TO_10_HZ),
            SeatTestClass::Ag3 => class(ISO_5007, (1.95, 8), (2.45, 8), 5.85, 1.74, BAND_TO_10_HZ),
        }
    }

    /// G(f) = G0 / (1 + (fh/f)^(2 nh)) / (1 + (f/fl)^(2 nl)), (m/s²)²/Hz; 0 for f ≤ 0. The formula
    /// is used at every frequency, also outside the band of the printed r.m.s.
    pub fn psd(self, frequency_hz: f64) -> f64 {
        if frequency_hz.is_nan() || frequency_hz <= 0.0 {
            return 0.0;
        }
        let d = self.definition();
        let high = (d.high_pass_hz / frequency_hz).powi(2 * d.high_pass_order as i32);
        let low = (frequency_hz / d.low_pass_hz).powi(2 * d.low_pass_order as i32);
        d.g0_m2_s4_per_hz / ((1.0 + high) * (1.0 + low))
    }
}

impl fmt::Display for SeatTestClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SeatTestClass {
    type Err = IsoError;

    /// Parses "EM6", "em6", "EM 6", "EM-6", "em_6" (case-insensitive; one optional space, hyphen or
    /// underscore between letters and digit).
    fn from_str(text: &str) -> Result<Self> {
        let compact: String = text.trim().chars().filter(|c| !matches!(c, ' ' | '-' | '_')).collect();
        SeatTestClass::ALL
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(&compact))
            .ok_or_else(|| IsoError::UnknownSeatTestClass { name: text.to_string() })
    }
}

impl TryFrom<String> for SeatTestClass {
    type Error = IsoError;

    fn try_from(text: String) -> Result<Self> {
        text.parse()
    }
}

impl From<SeatTestClass> for String {
    fn from(c: SeatTestClass) -> String {
        c.name().to_string()
    }
}

// ---------------------------------------------------------------------------------------------
// ISO 8608 road
// ---------------------------------------------------------------------------------------------

/// ISO 8608 reference spatial frequency n0, cycle/m.
pub const ROAD_REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M: f64 = 0.1;

/// ISO 8608 road roughness classes, A (very good) to H (very poor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum RoadClass {
    /// Class A, Gd(n0) = 16e-6 m³.
    A,
    /// Class B, 64e-6 m³.
    B,
    /// Class C, 256e-6 m³.
    C,
    /// Class D, 1024e-6 m³.
    D,
    /// Class E, 4096e-6 m³.
    E,
    /// Class F, 16384e-6 m³.
    F,
    /// Class G, 65536e-6 m³.
    G,
    /// Class H, 262144e-6 m³.
    H,
}

impl RoadClass {
    /// Every class, A..H.
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    /// Canonical name, "A".."H".
    pub fn name(self) -> &'static str {
        match self {
            RoadClass::A => "A",
            RoadClass::B => "B",
            RoadClass::C => "C",
            RoadClass::D => "D",
            RoadClass::E => "E",
            RoadClass::F => "F",
            RoadClass::G => "G",
            RoadClass::H => "H",
        }
    }

    /// Geometric class midpoint of the displacement PSD at n0, Gd(n0) = 16·4^j × 10⁻⁶ m³
    /// (ISO 8608, class A: j = 0 … class H: j = 7).
    pub fn displacement_psd_at_n0_m3(self) -> f64 {
        let j = self as i32;
        16e-6 * 4f64.powi(j)
    }
}

impl fmt::Display for RoadClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for RoadClass {
    type Err = IsoError;

    /// Parses "A".."H", case-insensitive.
    fn from_str(text: &str) -> Result<Self> {
        let wanted = text.trim();
        RoadClass::ALL
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(wanted))
            .ok_or_else(|| IsoError::UnknownRoadClass { name: text.to_string() })
    }
}

impl TryFrom<String> for RoadClass {
    type Error = IsoError;

    fn try_from(text: String) -> Result<Self> {
        text.parse()
    }
}

impl From<RoadClass> for String {
    fn from(c: RoadClass) -> String {
        c.name().to_string()
    }
}

/// An ISO 8608 road class driven at a constant speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadInput {
    class: RoadClass,
    speed_m_per_s: f64,
}

impl RoadInput {
    /// Checked: speed finite and > 0.
    pub fn new(class: RoadClass, speed_m_per_s: f64) -> Result<Self> {
        if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
            return Err(IsoError::InvalidSpeed { speed_m_per_s });
        }
        Ok(Self { class, speed_m_per_s })
    }

    /// The road class.
    pub fn class(&self) -> RoadClass {
        self.class
    }

    /// The speed, m/s.
    pub fn speed_m_per_s(&self) -> f64 {
        self.speed_m_per_s
    }

    /// Spatial displacement PSD Gd(n) = Gd(n0)(n/n0)⁻², m³ (= m²/(cycle/m)); 0 for n ≤ 0.
    pub fn displacement_psd_m3(&self, spatial_frequency_cycles_per_m: f64) -> f64 {
        let n = spatial_frequency_cycles_per_m;
        if n.is_nan() || n <= 0.0 {
            return 0.0;
        }
        let n0 = ROAD_REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M;
        self.class.displacement_psd_at_n0_m3() * (n0 / n).powi(2)
    }

    /// Temporal acceleration PSD at the road surface, 16 π⁴ Gd(n0) n0² v f², (m/s²)²/Hz (derivation
    /// in the module docs); 0 for f ≤ 0.
    pub fn acceleration_psd(&self, frequency_hz: f64) -> f64 {
        if frequency_hz.is_nan() || frequency_hz <= 0.0 {
            return 0.0;
        }
        let n0 = ROAD_REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M;
        16.0 * PI.powi(4)
            * self.class.displacement_psd_at_n0_m3()
            * n0
            * n0
            * self.speed_m_per_s
            * frequency_hz
            * frequency_hz
    }
}

// ---------------------------------------------------------------------------------------------
// Tabulated PSD
// ---------------------------------------------------------------------------------------------

/// CSV column holding the frequency.
pub const FREQUENCY_COLUMN: &str = "frequency_hz";
/// CSV column holding the PSD.
pub const PSD_COLUMN: &str = "psd_m2_s4_per_hz";

/// A PSD given at points: frequencies strictly increasing and > 0, values ≥ 0.
///
/// Between two points it is interpolated linearly in (log f, log G) — a power law, exact for the
/// straight lines of a log-log plot — except where either point is 0, where it is interpolated
/// linearly in (f, G) (a logarithm of 0 does not exist; this keeps a table that starts or ends at
/// zero continuous). Outside [first, last] frequency the PSD is 0.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedPsd {
    source: String,
    frequencies_hz: Vec<f64>,
    psd_m2_s4_per_hz: Vec<f64>,
}

impl TabulatedPsd {
    /// A table from points built in code; `source` names it in errors, where "line" is the 1-based
    /// point number.
    pub fn new(source: impl Into<String>, frequencies_hz: Vec<f64>, psd_m2_s4_per_hz: Vec<f64>) -> Result<Self> {
        let source = source.into();
        if frequencies_hz.len() != psd_m2_s4_per_hz.len() || frequencies_hz.len() < 2 {
            return Err(IsoError::TableTooFewPoints {
                file: source,
                frequencies: frequencies_hz.len(),
                values: psd_m2_s4_per_hz.len(),
            });
        }
        for (i, (&f, &g)) in frequencies_hz.iter().zip(&psd_m2_s4_per_hz).enumerate() {
            let previous = if i == 0 { None } else { Some(frequencies_hz[i - 1]) };
            check_point(&source, i + 1, f, g, previous)?;
        }
        Ok(Self {
            source,
            frequencies_hz,
            psd_m2_s4_per_hz,
        })
    }

    /// Reads a CSV file; see [`TabulatedPsd::from_csv_str`] for the format. Errors name the path.
    pub fn from_csv_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| IsoError::TableIo {
            file: file.clone(),
            source,
        })?;
        Self::from_csv_str(&text, &file)
    }

    /// Parses CSV text. Format: a header line naming the columns `frequency_hz` and
    /// `psd_m2_s4_per_hz` (in any order; other columns are ignored), then one point per line, comma
    /// separated. Blank lines and lines starting with `#` are skipped. Errors carry `source` and the
    /// 1-based line number in the text: missing column or value, non-numeric or non-finite value,
    /// frequency ≤ 0, negative PSD, duplicate or unsorted frequency, fewer than 2 points.
    pub fn from_csv_str(text: &str, source: &str) -> Result<Self> {
        let file = source.to_string();
        let dialect = csv_text::Dialect::detect(text).map_err(|source| IsoError::TableDialect {
            file: file.clone(),
            source: Box::new(source),
        })?;
        let mut lines = csv_text::data_lines(text);
        let (header_line, header) = lines
            .next()
            .ok_or_else(|| IsoError::TableEmpty { file: file.clone() })?;
        let columns = dialect.cells(header);
        let column_index = |name: &'static str| {
            columns
                .iter()
                .position(|c| *c == name)
                .ok_or_else(|| IsoError::TableMissingColumn {
                    file: file.clone(),
                    line: header_line,
                    column: name,
                })
        };
        let frequency_index = column_index(FREQUENCY_COLUMN)?;
        let psd_index = column_index(PSD_COLUMN)?;

        let mut frequencies_hz = Vec::new();
        let mut psd_m2_s4_per_hz = Vec::new();
        for (line, row) in lines {
            let fields = dialect.cells(row);
            let field = |index: usize, column: &'static str| -> Result<f64> {
                let raw = fields
                    .get(index)
                    .map(|v| v.as_ref())
                    .filter(|v| !v.is_empty())
                    .ok_or_else(|| IsoError::TableMissingValue {
                        file: file.clone(),
                        line,
                        column,
                    })?;
                raw.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| IsoError::TableNonNumeric {
                        file: file.clone(),
                        line,
                        column,
                        value: raw.to_string(),
                    })
            };
            let f = field(frequency_index, FREQUENCY_COLUMN)?;
            let g = field(psd_index, PSD_COLUMN)?;
            check_point(&file, line, f, g, frequencies_hz.last().copied())?;
            frequencies_hz.push(f);
            psd_m2_s4_per_hz.push(g);
        }
        if frequencies_hz.len() < 2 {
            return Err(IsoError::TableTooFewPoints {
                file,
                frequencies: frequencies_hz.len(),
                values: psd_m2_s4_per_hz.len(),
            });
        }
        Ok(Self {
            source: file,
            frequencies_hz,
            psd_m2_s4_per_hz,
        })
    }

    /// Where the table came from (file path or caller-given name).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Table frequencies, Hz, strictly increasing.
    pub fn frequencies_hz(&self) -> &[f64] {
        &self.frequencies_hz
    }

    /// Table PSD values, (m/s²)²/Hz.
    pub fn psd_values_m2_s4_per_hz(&self) -> &[f64] {
        &self.psd_m2_s4_per_hz
    }

    /// Interpolated PSD (see the type docs), 0 outside the table.
    pub fn psd(&self, frequency_hz: f64) -> f64 {
        let f = &self.frequencies_hz;
        let g = &self.psd_m2_s4_per_hz;
        let last = f.len() - 1;
        if !(frequency_hz >= f[0] && frequency_hz <= f[last]) {
            return 0.0;
        }
        // Index of the first point strictly above the frequency, clamped so that [hi-1, hi] is a
        // segment containing it.
        let hi = f.partition_point(|&x| x <= frequency_hz).clamp(1, last);
        let lo = hi - 1;
        if frequency_hz == f[lo] {
            return g[lo];
        }
        if frequency_hz == f[hi] {
            return g[hi];
        }
        let (f0, f1, g0, g1) = (f[lo], f[hi], g[lo], g[hi]);
        if g0 > 0.0 && g1 > 0.0 {
            let t = (frequency_hz / f0).ln() / (f1 / f0).ln();
            (g0.ln() + t * (g1 / g0).ln()).exp()
        } else {
            let t = (frequency_hz - f0) / (f1 - f0);
            g0 + t * (g1 - g0)
        }
    }

    /// Closed range outside which the interpolated PSD is zero; `None` for a table of zeros.
    fn support_hz(&self) -> Option<(f64, f64)> {
        let g = &self.psd_m2_s4_per_hz;
        let first = g.iter().position(|&v| v > 0.0)?;
        let last = g.iter().rposition(|&v| v > 0.0)?;
        let lo = first.saturating_sub(1);
        let hi = (last + 1).min(g.len() - 1);
        Some((self.frequencies_hz[lo], self.frequencies_hz[hi]))
    }
}

/// A PSD on bins f_k = first + k·Δf (k = 0 … n−1), P_k over [f_k − Δf/2, f_k + Δf/2), zero
/// outside; see the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct BinnedPsd {
    source: String,
    first_hz: f64,
    resolution_hz: f64,
    values: Vec<f64>,
}

impl BinnedPsd {
    /// Bins from `first_hz` (> Δf/2, so that every bin lies above 0 Hz) every `resolution_hz`,
    /// values ≥ 0 and finite; `source` names it in errors (the "line" is the 1-based bin).
    pub fn new(source: impl Into<String>, first_hz: f64, resolution_hz: f64, values: Vec<f64>) -> Result<Self> {
        let source = source.into();
        if values.is_empty() {
            return Err(IsoError::TableTooFewPoints {
                file: source,
                frequencies: 0,
                values: 0,
            });
        }
        if !(resolution_hz.is_finite()
            && resolution_hz > 0.0
            && first_hz.is_finite()
            && first_hz >= resolution_hz / 2.0)
        {
            return Err(IsoError::TableNonPositiveFrequency {
                file: source,
                line: 1,
                frequency_hz: first_hz - resolution_hz / 2.0,
            });
        }
        for (k, &v) in values.iter().enumerate() {
            check_point(&source, k + 1, first_hz + k as f64 * resolution_hz, v, None)?;
        }
        Ok(Self {
            source,
            first_hz,
            resolution_hz,
            values,
        })
    }

    /// Where the bins came from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Bin centres, Hz.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        (0..self.values.len())
            .map(|k| self.first_hz + k as f64 * self.resolution_hz)
            .collect()
    }

    /// Bin values, (m/s²)²/Hz.
    pub fn psd_values_m2_s4_per_hz(&self) -> &[f64] {
        &self.values
    }

    /// Bin width Δf, Hz.
    pub fn resolution_hz(&self) -> f64 {
        self.resolution_hz
    }

    /// Lower edge of bin k (k = n: the upper edge of the last bin), Hz.
    fn edge_hz(&self, k: usize) -> f64 {
        self.first_hz + (k as f64 - 0.5) * self.resolution_hz
    }

    /// P_k of the bin holding `frequency_hz`, 0 outside the bins.
    pub fn psd(&self, frequency_hz: f64) -> f64 {
        let u = (frequency_hz - self.first_hz) / self.resolution_hz + 0.5;
        // NaN and frequencies below the first bin are outside.
        if u.is_nan() || u < 0.0 {
            return 0.0;
        }
        self.values.get(u.floor() as usize).copied().unwrap_or(0.0)
    }

    fn support_hz(&self) -> Option<(f64, f64)> {
        let first = self.values.iter().position(|&v| v > 0.0)?;
        let last = self.values.iter().rposition(|&v| v > 0.0)?;
        Some((self.edge_hz(first), self.edge_hz(last + 1)))
    }
}

fn check_point(file: &str, line: usize, frequency_hz: f64, psd: f64, previous_hz: Option<f64>) -> Result<()> {
    let file = || file.to_string();
    if !frequency_hz.is_finite() {
        return Err(IsoError::TableNonNumeric {
            file: file(),
            line,
            column: FREQUENCY_COLUMN,
            value: frequency_hz.to_string(),
        });
    }
    if !psd.is_finite() {
        return Err(IsoError::TableNonNumeric {
            file: file(),
            line,
            column: PSD_COLUMN,
            value: psd.to_string(),
        });
    }
    if frequency_hz <= 0.0 {
        return Err(IsoError::TableNonPositiveFrequency {
            file: file(),
            line,
            frequency_hz,
        });
    }
    if psd < 0.0 {
        return Err(IsoError::TableNegativePsd {
            file: file(),
            line,
            psd_m2_s4_per_hz: psd,
        });
    }
    if let Some(previous_hz) = previous_hz {
        if frequency_hz == previous_hz {
            return Err(IsoError::TableDuplicateFrequency {
                file: file(),
                line,
                frequency_hz,
            });
        }
        if frequency_hz < previous_hz {
            return Err(IsoError::TableUnsortedFrequency {
                file: file(),
                line,
                frequency_hz,
                previous_hz,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    // The printed r.m.s. values are checked with the integration grid of `metrics`, and EM7's is
    // reached with the scaling of `scaling`: only these tests look downstream; the spectra
    // themselves depend on neither.
    use crate::iso2631::metrics::unweighted_rms_in_band;
    use approx::assert_relative_eq;

    /// Every class's PSD reproduces the unweighted r.m.s. its standard prints, over the band the
    /// standard states, within 1 % (sources: ISO 7096:2000, EN 13490:2001, ISO 5007:2003 via the
    /// HVLab toolbox, see the module docs). EM7 is the documented exception, tested below.
    #[test]
    fn seat_test_classes_reproduce_their_published_rms() {
        for class in SeatTestClass::ALL {
            if class == SeatTestClass::Em7 {
                continue;
            }
            let d = class.definition();
            let rms = unweighted_rms_in_band(&Spectrum::seat_test(class), d.rms_band_hz.0, d.rms_band_hz.1).unwrap();
            let error = rms / d.published_rms_m_per_s2 - 1.0;
            assert!(
                error.abs() < 0.01,
                "{class}: PSD gives {rms:.4} m/s² over {:?} Hz, {} prints {} m/s² ({:+.2} %)",
                d.rms_band_hz,
                d.standard,
                d.published_rms_m_per_s2,
                100.0 * error
            );
        }
    }

    /// EM6 as stated in docs/model.md §5: 1.65 m/s² over 0.89–17.78 Hz, within 1 %.
    #[test]
    fn em6_matches_model_md() {
        let rms = unweighted_rms_in_band(&Spectrum::seat_test(SeatTestClass::Em6), 0.89, 17.78).unwrap();
        assert_relative_eq!(rms, 1.65, max_relative = 0.01);
    }

    /// EM7 follows its PSD (the decision documented on [`SeatTestClass::Em7`]): it reproduces 2.26
    /// m/s² (AG1's printed value for the same PSD) within 1 % and misses the 2.36 m/s² printed for
    /// EM7 by more than 3 %. If this test fails, the EM7 decision has changed: update the docs.
    #[test]
    fn em7_follows_its_psd_not_its_printed_rms() {
        let d = SeatTestClass::Em7.definition();
        let rms = unweighted_rms_in_band(&Spectrum::seat_test(SeatTestClass::Em7), 0.89, 11.22).unwrap();
        assert_relative_eq!(rms, 2.26, max_relative = 0.01);
        assert!(rms / d.published_rms_m_per_s2 < 0.97, "EM7 rms {rms}");
        assert_eq!(SeatTestClass::Em7.psd(3.2), SeatTestClass::Ag1.psd(3.2));
        // The printed value is reachable by explicit scaling.
        let scaled = Spectrum::seat_test(SeatTestClass::Em7)
            .scaled_to_unweighted_rms(2.36, 0.89, 11.22)
            .unwrap();
        assert_relative_eq!(
            unweighted_rms_in_band(&scaled, 0.89, 11.22).unwrap(),
            2.36,
            max_relative = 1e-9
        );
    }

    /// The PSD is G0 · |HP|² · |LP|² with Butterworth magnitudes: at a corner its section halves
    /// the PSD (hand-evaluated products).
    #[test]
    fn seat_test_psd_is_the_butterworth_product() {
        let d = SeatTestClass::Em6.definition();
        let f: f64 = 6.5;
        let expected = 0.79 / (1.0 + 1.0) / (1.0 + (f / 9.0).powi(4));
        assert_relative_eq!(SeatTestClass::Em6.psd(f), expected, max_relative = 1e-14);
        assert_eq!(d.high_pass_order, 2);
        assert_eq!(SeatTestClass::Em6.psd(0.0), 0.0);
        // 1st-order low pass of EM5: at 3.5 Hz the LP halves the PSD.
        let f5: f64 = 3.5;
        let hp = 1.0 / (1.0 + (1.5 / f5).powi(8));
        assert_relative_eq!(SeatTestClass::Em5.psd(f5), 1.11 * hp * 0.5, max_relative = 1e-14);
    }

    #[test]
    fn seat_test_names_parse() {
        for c in SeatTestClass::all() {
            assert_eq!(c.to_string().parse::<SeatTestClass>().unwrap(), *c);
        }
        assert_eq!("em 6".parse::<SeatTestClass>().unwrap(), SeatTestClass::Em6);
        assert_eq!("It-2".parse::<SeatTestClass>().unwrap(), SeatTestClass::It2);
        assert_eq!("ag_3".parse::<SeatTestClass>().unwrap(), SeatTestClass::Ag3);
        assert!(
            matches!("EM10".parse::<SeatTestClass>(), Err(IsoError::UnknownSeatTestClass { name }) if name == "EM10")
        );
    }

    /// ISO 8608 class midpoints 16·4^j × 10⁻⁶ m³.
    #[test]
    fn road_class_midpoints() {
        assert_eq!(RoadClass::A.displacement_psd_at_n0_m3(), 16e-6);
        assert_relative_eq!(RoadClass::C.displacement_psd_at_n0_m3(), 256e-6, max_relative = 1e-15);
        assert_relative_eq!(
            RoadClass::H.displacement_psd_at_n0_m3(),
            262_144e-6,
            max_relative = 1e-15
        );
        assert_eq!("c".parse::<RoadClass>().unwrap(), RoadClass::C);
        assert!(matches!(
            "I".parse::<RoadClass>(),
            Err(IsoError::UnknownRoadClass { .. })
        ));
    }

    /// Hand computation, class C at 20 m/s, f = 5 Hz:
    /// 16 π⁴ = 1558.5455; × 256e-6 m³ × (0.1)² × 20 m/s × 25 Hz² = 1.994938 (m/s²)²/Hz.
    /// Second route, through the derivation: n = f/v = 0.25 cycle/m, Gd = 256e-6 / (2.5)² =
    /// 4.096e-5 m³, Gz = Gd/v = 2.048e-6 m²/Hz, Ga = (2π·5)⁴ Gz = 974 090.9 × 2.048e-6 = 1.994938.
    #[test]
    fn road_acceleration_psd_matches_hand_computation() {
        let road = RoadInput::new(RoadClass::C, 20.0).unwrap();
        let f = 5.0;
        assert_relative_eq!(road.acceleration_psd(f), 1.994_938, max_relative = 1e-6);
        let n = f / road.speed_m_per_s();
        assert_relative_eq!(road.displacement_psd_m3(n), 4.096e-5, max_relative = 1e-12);
        let via_displacement = (2.0 * PI * f).powi(4) * road.displacement_psd_m3(n) / road.speed_m_per_s();
        assert_relative_eq!(road.acceleration_psd(f), via_displacement, max_relative = 1e-12);
        // ∝ v and ∝ f².
        let fast = RoadInput::new(RoadClass::C, 40.0).unwrap();
        assert_relative_eq!(
            fast.acceleration_psd(f),
            2.0 * road.acceleration_psd(f),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            road.acceleration_psd(10.0),
            4.0 * road.acceleration_psd(5.0),
            max_relative = 1e-12
        );
        assert!(
            matches!(RoadInput::new(RoadClass::A, 0.0), Err(IsoError::InvalidSpeed { speed_m_per_s }) if speed_m_per_s == 0.0)
        );
    }

    #[test]
    fn flat_band_is_zero_outside_and_validated() {
        let s = Spectrum::flat(1.0, 10.0, 0.5).unwrap();
        assert_eq!(s.psd(0.999), 0.0);
        assert_eq!(s.psd(1.0), 0.5);
        assert_eq!(s.psd(10.0), 0.5);
        assert_eq!(s.psd(10.001), 0.0);
        assert!(matches!(Spectrum::flat(10.0, 1.0, 1.0), Err(IsoError::InvalidBand { min_hz, .. }) if min_hz == 10.0));
        assert!(matches!(
            Spectrum::flat(0.0, 1.0, 1.0),
            Err(IsoError::InvalidBand { .. })
        ));
        assert!(
            matches!(Spectrum::flat(1.0, 2.0, -1.0), Err(IsoError::InvalidPsdLevel { psd_m2_s4_per_hz }) if psd_m2_s4_per_hz == -1.0)
        );
    }

    #[test]
    fn table_interpolates_log_log_and_linearly_at_zero() {
        let t = TabulatedPsd::new("test", vec![1.0, 10.0, 20.0, 40.0], vec![1.0, 100.0, 0.0, 4.0]).unwrap();
        // Power law G ∝ f² between (1, 1) and (10, 100): G(√10) = 10, G(2) = 4.
        assert_relative_eq!(t.psd(10f64.sqrt()), 10.0, max_relative = 1e-12);
        assert_relative_eq!(t.psd(2.0), 4.0, max_relative = 1e-12);
        // Linear where an end is zero: halfway between (10, 100) and (20, 0) is 50.
        assert_relative_eq!(t.psd(15.0), 50.0, max_relative = 1e-12);
        assert_relative_eq!(t.psd(30.0), 2.0, max_relative = 1e-12);
        // Nodes exact, zero outside.
        assert_eq!(t.psd(1.0), 1.0);
        assert_eq!(t.psd(20.0), 0.0);
        assert_eq!(t.psd(40.0), 4.0);
        assert_eq!(t.psd(0.99), 0.0);
        assert_eq!(t.psd(40.01), 0.0);
    }

    #[test]
    fn table_support_trims_zero_ends() {
        let t = TabulatedPsd::new("t", vec![1.0, 2.0, 3.0, 4.0, 5.0], vec![0.0, 0.0, 1.0, 0.0, 0.0]).unwrap();
        assert_eq!(Spectrum::Table(t).support_hz(), Some((2.0, 4.0)));
        let zeros = TabulatedPsd::new("z", vec![1.0, 2.0], vec![0.0, 0.0]).unwrap();
        assert_eq!(Spectrum::Table(zeros).support_hz(), None);
    }

    #[test]
    fn csv_parses_with_comments_blank_lines_and_column_order() {
        let text = "# measured floor PSD\n\npsd_m2_s4_per_hz, frequency_hz ,note\n0.1,1.0,a\n0.4, 2.0\n\n0.2,4.0,b\n";
        let t = TabulatedPsd::from_csv_str(text, "floor.csv").unwrap();
        assert_eq!(t.frequencies_hz(), &[1.0, 2.0, 4.0]);
        assert_eq!(t.psd_values_m2_s4_per_hz(), &[0.1, 0.4, 0.2]);
        assert_eq!(t.source(), "floor.csv");
    }

    #[test]
    fn csv_file_round_trip_and_io_error() {
        let dir = std::env::temp_dir().join(format!("seatopt-iso2631-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("psd.csv");
        std::fs::write(&path, "frequency_hz,psd_m2_s4_per_hz\n1,0.5\n10,0.5\n").unwrap();
        let t = TabulatedPsd::from_csv_file(&path).unwrap();
        assert_eq!(t.source(), path.display().to_string());
        assert_relative_eq!(t.psd(3.0), 0.5, max_relative = 1e-12);
        std::fs::remove_file(&path).unwrap();
        match TabulatedPsd::from_csv_file(&path) {
            Err(IsoError::TableIo { file, .. }) => assert_eq!(file, path.display().to_string()),
            other => panic!("expected TableIo, got {other:?}"),
        }
        std::fs::remove_dir(&dir).ok();
    }

    /// A European export (`;`, decimal commas) reads as the plain table; a mixed one is refused.
    #[test]
    fn a_semicolon_table_with_decimal_commas_reads_as_the_plain_one() {
        let plain = TabulatedPsd::from_csv_str("frequency_hz,psd_m2_s4_per_hz\n1,0.5\n10,0.25\n", "a.csv").unwrap();
        let eu = TabulatedPsd::from_csv_str("\"frequency_hz\";\"psd_m2_s4_per_hz\"\r\n1;0,5\r\n10;0,25\r\n", "b.csv")
            .unwrap();
        assert_eq!(plain.psd(3.0), eu.psd(3.0));
        let e = TabulatedPsd::from_csv_str("frequency_hz;psd_m2_s4_per_hz\n1;0,5\n10;0.25\n", "c.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("c.csv: line 3, column 2 (\"psd_m2_s4_per_hz\"): \"0.25\" has a decimal point"),
            "{e}"
        );
    }

    /// Every CSV error names the file and the offending line and value.
    #[test]
    fn csv_errors_name_file_line_and_value() {
        let parse = |text: &str| TabulatedPsd::from_csv_str(text, "in.csv").unwrap_err();
        let header = "frequency_hz,psd_m2_s4_per_hz\n";

        match parse("") {
            IsoError::TableEmpty { file } => assert_eq!(file, "in.csv"),
            e => panic!("{e:?}"),
        }
        match parse("# only a comment\nfrequency_hz,psd\n1,2\n") {
            IsoError::TableMissingColumn { file, line, column } => {
                assert_eq!((file.as_str(), line, column), ("in.csv", 2, "psd_m2_s4_per_hz"));
            }
            e => panic!("{e:?}"),
        }
        match parse("freq,psd_m2_s4_per_hz\n1,2\n") {
            IsoError::TableMissingColumn { column, .. } => assert_eq!(column, "frequency_hz"),
            e => panic!("{e:?}"),
        }
        match parse(&format!("{header}1,0.1\n2\n")) {
            IsoError::TableMissingValue { line, column, .. } => assert_eq!((line, column), (3, "psd_m2_s4_per_hz")),
            e => panic!("{e:?}"),
        }
        match parse(&format!("{header}1,0.1\n2,abc\n")) {
            IsoError::TableNonNumeric {
                line, column, value, ..
            } => {
                assert_eq!((line, column, value.as_str()), (3, "psd_m2_s4_per_hz", "abc"));
            }
            e => panic!("{e:?}"),
        }
        match parse(&format!("{header}NaN,0.1\n2,1\n")) {
            IsoError::TableNonNumeric { line, column, .. } => assert_eq!((line, column), (2, "frequency_hz")),
            e => panic!("{e:?}"),
        }
        match parse(&format!("{header}0,0.1\n2,1\n")) {
            IsoError::TableNonPositiveFrequency { line, frequency_hz, .. } => {
                assert_eq!((line, frequency_hz), (2, 0.0))
            }
            e => panic!("{e:?}"),
        }
        match parse(&format!("{header}1,0.1\n2,-0.5\n")) {
            IsoError::TableNegativePsd {
                line, psd_m2_s4_per_hz, ..
            } => assert_eq!((line, psd_m2_s4_per_hz), (3, -0.5)),
            e => panic!("{e:?}"),
        }
        match parse(&format!("{header}1,0.1\n\n2,0.2\n2,0.3\n")) {
            IsoError::TableDuplicateFrequency { line, frequency_hz, .. } => assert_eq!((line, frequency_hz), (5, 2.0)),
            e => panic!("{e:?}"),
        }
        match parse(&format!("{header}1,0.1\n3,0.2\n2,0.3\n")) {
            IsoError::TableUnsortedFrequency {
                line,
                frequency_hz,
                previous_hz,
                ..
            } => {
                assert_eq!((line, frequency_hz, previous_hz), (4, 2.0, 3.0));
            }
            e => panic!("{e:?}"),
        }
        match parse(&format!("{header}1,0.1\n")) {
            IsoError::TableTooFewPoints { frequencies, .. } => assert_eq!(frequencies, 1),
            e => panic!("{e:?}"),
        }
        // The message carries file:line.
        let message = parse(&format!("{header}1,0.1\n2,-0.5\n")).to_string();
        assert!(message.starts_with("in.csv:3:"), "{message}");
    }

    #[test]
    fn scaling_merges_gains() {
        let flat = Spectrum::flat(1.0, 10.0, 2.0).unwrap();
        let twice = flat.clone().scaled(2.0).unwrap().scaled(3.0).unwrap();
        assert_eq!(twice.gain(), 6.0);
        assert_eq!(twice.base(), &flat);
        assert_eq!(twice.psd(5.0), 12.0);
        assert!(matches!(flat.clone().scaled(0.0), Err(IsoError::InvalidGain { gain }) if gain == 0.0));
    }

    #[test]
    fn breakpoints_and_support() {
        assert_eq!(Spectrum::flat(1.0, 2.0, 1.0).unwrap().breakpoints_hz(), vec![1.0, 2.0]);
        assert_eq!(Spectrum::seat_test(SeatTestClass::Em6).breakpoints_hz(), vec![6.5, 9.0]);
        assert_eq!(Spectrum::seat_test(SeatTestClass::It2).breakpoints_hz(), vec![3.0, 3.0]);
        assert!(Spectrum::road(RoadClass::B, 10.0).unwrap().breakpoints_hz().is_empty());
        assert_eq!(
            Spectrum::road(RoadClass::B, 10.0).unwrap().support_hz(),
            Some((0.0, f64::INFINITY))
        );
        assert_eq!(Spectrum::seat_test(SeatTestClass::Em1).psd(-1.0), 0.0);
    }

    #[test]
    fn serde_uses_canonical_names() {
        // Serialize/Deserialize go through String; check the conversion directly.
        assert_eq!(String::from(SeatTestClass::Em6), "EM6");
        assert_eq!(SeatTestClass::try_from("em6".to_string()).unwrap(), SeatTestClass::Em6);
        assert_eq!(String::from(RoadClass::D), "D");
        assert_eq!(RoadClass::try_from("d".to_string()).unwrap(), RoadClass::D);
    }

    #[test]
    fn bins_are_constant_over_each_bin_and_integrate_to_their_sum() {
        let b = BinnedPsd::new("w", 0.5, 0.5, vec![1.0, 0.0, 4.0, 2.0]).unwrap();
        // Bins [0.25, 0.75), [0.75, 1.25), [1.25, 1.75), [1.75, 2.25).
        assert_eq!(b.psd(0.2), 0.0);
        assert_eq!(b.psd(0.25), 1.0);
        assert_eq!(b.psd(0.74), 1.0);
        assert_eq!(b.psd(1.0), 0.0);
        assert_eq!(b.psd(1.3), 4.0);
        assert_eq!(b.psd(2.2), 2.0);
        assert_eq!(b.psd(2.25), 0.0);
        let s = Spectrum::Bins(b);
        assert_eq!(s.support_hz(), Some((0.25, 2.25)));
        assert_eq!(s.breakpoints_hz(), vec![0.25, 0.75, 1.25, 1.75, 2.25]);
        // Panel edges at the bin edges: the unweighted mean square is Σ P Δf = 3.5 exactly.
        let grid = crate::iso2631::IntegrationGrid::new(0.1, 10.0, &s).unwrap();
        let ms = crate::iso2631::unweighted_rms(&s, &grid).powi(2);
        assert!((ms - 3.5).abs() < 1e-12, "{ms}");
        assert!(
            BinnedPsd::new("w", 0.1, 0.5, vec![1.0]).is_err(),
            "a bin reaching below 0 Hz"
        );
        assert!(BinnedPsd::new("w", 1.0, 0.5, vec![-1.0]).is_err(), "a negative PSD");
    }
}
