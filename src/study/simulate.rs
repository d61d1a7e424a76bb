//! `kind = "simulate"`: each case's occupant on its seat, driven in time by a floor acceleration,
//! with the ISO 2631-1 metrics of the floor and seat time histories.
//!
//! The cases are those of an evaluate study (`[seat]`, `[[case]]`, `cushion = false` for the rigid
//! seat), each resolved to its operating point the same way. The `[signal]` is a measured record
//! (`source = "csv"`), a multisine with the PSD of any `[excitation]` spectrum
//! (`source = "spectrum"`) or a half-sine shock train, optionally on top of such a spectrum
//! (`source = "half-sine"`, `base = { ... }`), see [`crate::signal`]. `[simulation]` chooses the
//! cushion law (`foam_model`, per case too), the weighting, the pre-roll and the step.
//!
//! For each case ([`run`]):
//! 1. the cushion in time: its fractional Zener law as a mode series ([`crate::foam::modes`]),
//!    linear or nonlinear ([`crate::seat::Simulator`]);
//! 2. a synthetic (periodic) signal is first run over its own last `preroll_s` (default 10 s), so
//!    the reported record is the periodic steady state; a record starts from rest;
//! 3. floor and seat accelerations are weighted ([`crate::iso2631::time`]: the exact analogue
//!    weighting by FFT, circular for periodic signals, zero-padded for records) and measured:
//!    a_w, running r.m.s., MTVV, VDV, crest factor, the §6.3.3 ratios, SEAT = a_wS/a_wP and
//!    VDV-SEAT = VDV_S/VDV_P;
//! 4. the cushion's strain and contact give the lift-off and bottoming times.
//!
//! A case's `strain_amplitude = "auto"` is the r.m.s. dynamic strain of the response to the signal
//! itself, solved on the signal's periodogram lines ([`super::amplitude::SignalLines`]), whatever
//! `[excitation]` the study has; each case reports the simulated r.m.s. strain beside the amplitude
//! used, and a fixed amplitude more than [`AMPLITUDE_MISMATCH_FACTOR`] off it is flagged.
//!
//! When the signal has a spectrum (`source = "spectrum"`, or the `base` of a shock train), the
//! case's frequency-domain SEAT of Eq. 13 under that spectrum is reported beside the time-domain
//! one: for the linear model and a multisine they agree to the weighting's and Newmark's accuracy.

use super::Amplitude;
use super::amplitude::SignalLines;
use super::evaluate::{ResolvedCase, resolve_case_on};
use super::spec::{AutoOr, RawExcitation, RawSimulation, RawStudy};
use super::{Case, Checker, Excitation, ExcitationMetrics, KeyPath, Study, StudyError};
use crate::foam::{ModeBand, SmoothCurve};
use crate::iso2631::Weighting;
use crate::iso2631::time::{self, TimeMetrics};
use crate::seat::{
    ContactSummary, FoamModel, SampleState, Simulator, SuspensionSummary, TransientCushion, TransientSuspension,
    run_signal,
};
use crate::signal::record::{RecordColumns, record_from_csv_text};
use crate::signal::shock::HalfSineTrain;
use crate::signal::{Signal, multisine::multisine};
use rayon::prelude::*;

/// Default pre-roll of a periodic signal, s.
pub const DEFAULT_PREROLL_S: f64 = 10.0;
/// Longest pre-roll accepted, s.
pub const MAX_PREROLL_S: f64 = 1000.0;
/// Default largest integration step, s.
pub const DEFAULT_MAX_STEP_S: f64 = 0.5e-3;
/// Smallest `max_step_s` accepted, s: below it a record of a minute takes more than 6·10⁸ steps
/// (a typo, not a study).
pub const MIN_STEP_S: f64 = 1e-7;
/// Time constant of the running r.m.s. (ISO 2631-1 §6.3.1), s.
pub const RUNNING_RMS_TAU_S: f64 = 1.0;

/// A fixed strain amplitude further than this factor from the simulated r.m.s. dynamic strain
/// (either way) is flagged (`amplitude_mismatch`): the foam constants were taken at an amplitude
/// the cushion does not reach.
pub const AMPLITUDE_MISMATCH_FACTOR: f64 = 2.0;

/// The settings of a simulate study.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateSpec {
    pub cases: Vec<SimulateCase>,
    pub signal: Signal,
    /// The signal's periodogram lines: a case's `strain_amplitude = "auto"` is solved on them
    /// ([`super::amplitude`]), the r.m.s. strain of the response to this very signal.
    pub lines: SignalLines,
    /// The spectrum the signal was synthesised from, if any (for the frequency-domain SEAT).
    pub spectrum: Option<Excitation>,
    pub weighting: Weighting,
    /// Pre-roll actually applied, s (0 for records).
    pub preroll_s: f64,
    pub max_step_s: f64,
    pub mode_band: ModeBand,
}

/// How a study simulates in time (`[simulation]`, checked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeSettings {
    pub foam_model: FoamModel,
    pub weighting: Weighting,
    /// Pre-roll of a periodic signal, s (0 for records).
    pub preroll_s: f64,
    pub max_step_s: f64,
    pub mode_band: ModeBand,
}

impl TimeSettings {
    /// Integration substeps per sample interval at `sample_rate_hz`.
    pub fn substeps(&self, sample_rate_hz: f64) -> usize {
        ((1.0 / sample_rate_hz) / self.max_step_s).ceil().max(1.0) as usize
    }
}

/// A signal every sample of a population study is simulated under.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDomainSetup {
    pub signal: Signal,
    pub settings: TimeSettings,
}

impl TimeDomainSetup {
    /// Pre-roll samples (periodic signals only).
    pub fn preroll_samples(&self) -> usize {
        if self.signal.periodic {
            (self.settings.preroll_s * self.signal.sample_rate_hz).round() as usize
        } else {
            0
        }
    }
}

/// A case and the cushion law it is simulated with.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateCase {
    pub case: Case,
    pub foam_model: FoamModel,
}

/// The time histories and metrics of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateCaseResult {
    pub resolved: ResolvedCase,
    pub foam_model: FoamModel,
    /// Integration substeps per sample interval, and the step, s.
    pub substeps: usize,
    pub time_step_s: f64,
    pub seat_acceleration_m_s2: Vec<f64>,
    /// Cushion strain ε0 + ε per sample (NaN on the rigid seat).
    pub cushion_strain: Vec<f64>,
    pub in_contact: Vec<bool>,
    pub floor_weighted_m_s2: Vec<f64>,
    pub seat_weighted_m_s2: Vec<f64>,
    /// Linear running r.m.s. of the weighted seat acceleration, τ = 1 s.
    pub seat_running_rms_ms2: Vec<f64>,
    pub floor: TimeMetrics,
    pub seat: TimeMetrics,
    pub contact: ContactSummary,
    /// The frequency-domain metrics of Eq. 13 under the signal's spectrum, if it has one.
    pub frequency_domain: Option<ExcitationMetrics>,
    /// R.m.s. of the simulated dynamic strain ε(t) − ε0 over the reported record (NaN on the
    /// rigid seat): the amplitude the cushion actually reaches.
    pub simulated_rms_strain: f64,
    /// A(8) and the daily VDV of the seat's time-domain a_w and VDV over the record (t = its
    /// duration), with `[exposure]`.
    pub exposure: Option<super::exposure::CaseExposure>,
    /// The plate on the suspension (`None` without a `[suspension]`).
    pub suspension: Option<SuspensionTrack>,
}

/// The plate's motion on the `[suspension]` over the reported record.
#[derive(Debug, Clone, PartialEq)]
pub struct SuspensionTrack {
    /// Travel z = x_plate − x_floor about the ride position, m, positive up.
    pub travel_m: Vec<f64>,
    /// Absolute plate acceleration, m/s².
    pub plate_acceleration_m_s2: Vec<f64>,
    /// Force of the end stops on the plate, N (0 off the stops).
    pub end_stop_force_n: Vec<f64>,
    pub summary: SuspensionSummary,
    /// Energy the friction and dampers took out over the whole run (pre-roll included), J (≥ 0).
    pub dissipated_j: f64,
}

impl SimulateCaseResult {
    /// SEAT from the time histories, a_wS / a_wP.
    pub fn seat_value(&self) -> f64 {
        self.seat.weighted_rms_ms2 / self.floor.weighted_rms_ms2
    }

    /// VDV-based SEAT, VDV_S / VDV_P.
    pub fn vdv_seat_value(&self) -> f64 {
        self.seat.vdv_m_s1_75 / self.floor.vdv_m_s1_75
    }

    /// The case's fixed strain amplitude, if it has one (not `"auto"`; `None` on the rigid seat).
    pub fn fixed_strain_amplitude(&self) -> Option<f64> {
        match self.resolved.case.cushion.map(|c| c.strain_amplitude) {
            Some(Amplitude::Given(a)) => Some(a),
            _ => None,
        }
    }

    /// Whether the case's fixed strain amplitude is more than [`AMPLITUDE_MISMATCH_FACTOR`] off the
    /// simulated r.m.s. strain (`None` on the rigid seat; `false` for `"auto"`).
    pub fn amplitude_mismatch(&self) -> Option<bool> {
        self.resolved.case.cushion?;
        Some(self.fixed_strain_amplitude().is_some_and(|a| {
            let ratio = a / self.simulated_rms_strain;
            !(ratio.is_finite() && (1.0 / AMPLITUDE_MISMATCH_FACTOR..=AMPLITUDE_MISMATCH_FACTOR).contains(&ratio))
        }))
    }
}

/// The result of a simulate study.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateResult {
    pub cases: Vec<SimulateCaseResult>,
}

impl Checker<'_> {
    /// `[signal]` and `[simulation]` of a simulate study, and the model of each case.
    pub(super) fn simulate(
        &self,
        raw: &RawStudy,
        cases: Vec<Case>,
        spectrum: Option<Excitation>,
        signal: Signal,
    ) -> Result<SimulateSpec, StudyError> {
        let settings = self.time_settings(raw, signal.periodic)?;
        let mut out = Vec::with_capacity(cases.len());
        for (case, raw_case) in cases.into_iter().zip(raw_cases(raw)) {
            let foam_model = match raw_case.and_then(|c| c.foam_model.as_deref()) {
                Some(name) => {
                    let key = case.key.key("foam_model");
                    if case.cushion.is_none() {
                        return Err(self.error(&key, "has no meaning with cushion = false (the rigid seat)"));
                    }
                    self.foam_model(Some(name), &key)?
                }
                None => settings.foam_model,
            };
            out.push(SimulateCase { case, foam_model });
        }
        Ok(SimulateSpec {
            cases: out,
            lines: SignalLines::new(&signal, settings.weighting),
            signal,
            spectrum,
            weighting: settings.weighting,
            preroll_s: settings.preroll_s,
            max_step_s: settings.max_step_s,
            mode_band: settings.mode_band,
        })
    }

    /// `[simulation]`, checked for a signal that is `periodic` (synthetic) or not (a record).
    pub(crate) fn time_settings(&self, raw: &RawStudy, periodic: bool) -> Result<TimeSettings, StudyError> {
        let at = KeyPath::root().key("simulation");
        let sim = raw.simulation.clone().unwrap_or_default();
        let foam_model = self.foam_model(sim.foam_model.as_deref(), &at.key("foam_model"))?;
        let weighting = self.simulation_weighting(&sim)?;
        let preroll_s = match (sim.preroll_s, periodic) {
            (None | Some(AutoOr::Auto), true) => DEFAULT_PREROLL_S,
            (None | Some(AutoOr::Auto), false) => 0.0,
            (Some(AutoOr::Value(v)), true) => {
                let v = self.non_negative(&at.key("preroll_s"), v)?;
                if v > MAX_PREROLL_S {
                    return Err(self.error(
                        &at.key("preroll_s"),
                        format!("must be at most {MAX_PREROLL_S} s (the default is {DEFAULT_PREROLL_S} s), got {v}"),
                    ));
                }
                v
            }
            (Some(AutoOr::Value(0.0)), false) => 0.0,
            (Some(AutoOr::Value(v)), false) => {
                return Err(self.error(
                    &at.key("preroll_s"),
                    format!(
                        "a measured record has no periodic tail to pre-roll over: it is simulated from rest (give 0 \
                         or \"auto\"), got {v}"
                    ),
                ));
            }
        };
        let max_step_s = self.positive(&at.key("max_step_s"), sim.max_step_s.unwrap_or(DEFAULT_MAX_STEP_S))?;
        if max_step_s < MIN_STEP_S {
            return Err(self.error(
                &at.key("max_step_s"),
                format!(
                    "must be at least {MIN_STEP_S} s (ten million steps a second; the default is {DEFAULT_MAX_STEP_S} s), \
                     got {max_step_s}"
                ),
            ));
        }
        let band = ModeBand::default();
        let min_hz = self.positive(&at.key("modes_min_hz"), sim.modes_min_hz.unwrap_or(band.min_hz))?;
        let max_hz = self.positive(&at.key("modes_max_hz"), sim.modes_max_hz.unwrap_or(band.max_hz))?;
        if max_hz <= min_hz {
            return Err(self.error(
                &at.key("modes_max_hz"),
                format!("must be above modes_min_hz ({min_hz}), got {max_hz}"),
            ));
        }
        Ok(TimeSettings {
            foam_model,
            weighting,
            preroll_s,
            max_step_s,
            mode_band: ModeBand { min_hz, max_hz },
        })
    }

    /// The `[signal]` of a population study (monte-carlo, pareto), if it has one: every sample is
    /// then also simulated in time.
    pub(crate) fn time_domain(&self, raw: &RawStudy, seed: u64) -> Result<Option<TimeDomainSetup>, StudyError> {
        if raw.signal.is_none() {
            if raw.simulation.is_some() {
                return Err(self.error(
                    &KeyPath::root().key("simulation"),
                    "sets up simulations in time, so the study needs a [signal]",
                ));
            }
            return Ok(None);
        }
        let (signal, _) = self.signal(raw, seed)?;
        let settings = self.time_settings(raw, signal.periodic)?;
        Ok(Some(TimeDomainSetup { signal, settings }))
    }

    fn foam_model(&self, name: Option<&str>, key: &KeyPath) -> Result<FoamModel, StudyError> {
        match name {
            None => Ok(FoamModel::Nonlinear),
            Some(n) => FoamModel::parse(n.trim())
                .ok_or_else(|| self.error(key, format!("must be \"linear\" or \"nonlinear\", got \"{n}\""))),
        }
    }

    fn simulation_weighting(&self, sim: &RawSimulation) -> Result<Weighting, StudyError> {
        sim.weighting
            .as_deref()
            .unwrap_or("Wk")
            .parse()
            .map_err(|e: crate::iso2631::IsoError| {
                self.error(&KeyPath::root().key("simulation").key("weighting"), e.to_string())
            })
    }

    /// The `[signal]` of a simulate study, built (a record read and checked, a synthetic signal
    /// synthesised) so that every error comes before any simulation; with the spectrum it was
    /// made from, if any.
    pub(super) fn signal(&self, raw: &RawStudy, seed: u64) -> Result<(Signal, Option<Excitation>), StudyError> {
        let root = KeyPath::root();
        let at = root.key("signal");
        let Some(s) = &raw.signal else {
            return Err(self.error(
                &at,
                "a simulate study needs a [signal] table (source = \"csv\", \"spectrum\" or \"half-sine\")",
            ));
        };
        let sim = raw.simulation.clone().unwrap_or_default();
        let weighting = self.simulation_weighting(&sim)?;
        let source = s.source.trim();
        let given = |key: &'static str, set: bool| (key, set);
        let excitation_keys = [
            given("spectrum", s.spectrum.is_some()),
            given("min_hz", s.min_hz.is_some()),
            given("max_hz", s.max_hz.is_some()),
            given("psd_m2_s4_per_hz", s.psd_m2_s4_per_hz.is_some()),
            given("road_class", s.road_class.is_some()),
            given("speed_m_per_s", s.speed_m_per_s.is_some()),
            given("rms_ms2", s.rms_ms2.is_some()),
            given("rms_kind", s.rms_kind.is_some()),
            given("band_min_hz", s.band_min_hz.is_some()),
            given("band_max_hz", s.band_max_hz.is_some()),
            given("panels_per_decade", s.panels_per_decade.is_some()),
        ];
        let shock_keys = [
            given("peak_ms2", s.peak_ms2.is_some()),
            given("pulse_s", s.pulse_s.is_some()),
            given("period_s", s.period_s.is_some()),
            given("base", s.base.is_some()),
        ];
        let record_keys = [
            given("time_column", s.time_column.is_some()),
            given("acceleration_column", s.acceleration_column.is_some()),
        ];
        let refuse = |keys: &[(&'static str, bool)], what: &str| -> Result<(), StudyError> {
            match keys.iter().find(|(_, set)| *set) {
                Some((key, _)) => Err(self.error(
                    &at.key(key),
                    format!("has no meaning with source = \"{source}\" ({what})"),
                )),
                None => Ok(()),
            }
        };
        let need = |key: &'static str, v: Option<f64>| -> Result<f64, StudyError> {
            let v = v.ok_or_else(|| self.error(&at.key(key), format!("is required with source = \"{source}\"")))?;
            self.positive(&at.key(key), v)
        };
        match source {
            "csv" => {
                refuse(
                    &excitation_keys,
                    "a record takes path, time_column and acceleration_column",
                )?;
                refuse(&shock_keys, "a record takes path, time_column and acceleration_column")?;
                refuse(
                    &[
                        given("duration_s", s.duration_s.is_some()),
                        given("sample_rate_hz", s.sample_rate_hz.is_some()),
                    ],
                    "a record's duration and rate are its own",
                )?;
                let Some(rel) = &s.path else {
                    return Err(self.error(
                        &at.key("path"),
                        "is required with source = \"csv\" (the record, relative to the study file)",
                    ));
                };
                let (path, text) = self.read_input(&at.key("path"), rel)?;
                let columns = RecordColumns {
                    time: s.time_column.clone().unwrap_or_else(|| RecordColumns::default().time),
                    acceleration: s
                        .acceleration_column
                        .clone()
                        .unwrap_or_else(|| RecordColumns::default().acceleration),
                };
                // Drift below the band: half the weighting's band-limiting high-pass corner.
                let cutoff = weighting.parameters().f1_hz / 2.0;
                let record = record_from_csv_text(&path, &text, &columns, cutoff)
                    .map_err(|e| self.error(&at.key("path"), e.to_string()))?;
                for w in &record.warnings {
                    self.warn(&at.key("path"), format!("{}: {w}", path.display()));
                }
                let mut signal = record.signal;
                if let Some(name) = &s.name {
                    signal.label = name.trim().to_owned();
                }
                Ok((signal, None))
            }
            "spectrum" => {
                refuse(&shock_keys, "a spectrum signal takes the keys of [excitation]")?;
                refuse(&record_keys, "a spectrum signal takes the keys of [excitation]")?;
                let duration = need("duration_s", s.duration_s)?;
                let rate = need("sample_rate_hz", s.sample_rate_hz)?;
                let Some(spectrum) = &s.spectrum else {
                    return Err(self.error(&at.key("spectrum"), "is required with source = \"spectrum\""));
                };
                let raw_excitation = RawExcitation {
                    spectrum: spectrum.clone(),
                    name: s.name.clone(),
                    min_hz: s.min_hz,
                    max_hz: s.max_hz,
                    psd_m2_s4_per_hz: s.psd_m2_s4_per_hz,
                    road_class: s.road_class.clone(),
                    speed_m_per_s: s.speed_m_per_s,
                    path: s.path.clone(),
                    weighting: weighting.to_string(),
                    rms_ms2: s.rms_ms2,
                    rms_kind: s.rms_kind,
                    duration_s: None,
                    band_min_hz: s.band_min_hz,
                    band_max_hz: s.band_max_hz,
                    panels_per_decade: s.panels_per_decade,
                    welch_window: None,
                    welch_segment_s: None,
                    welch_overlap: None,
                };
                let excitation = self.excitation(&raw_excitation, &at)?;
                let label = s
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("{} multisine", excitation.label));
                let signal = self.synthesise(&excitation, duration, rate, seed, &label, &at)?;
                Ok((signal, Some(excitation)))
            }
            "half-sine" => {
                refuse(&excitation_keys, "put the spectrum under the shocks in base = { ... }")?;
                refuse(
                    &record_keys,
                    "a shock train takes peak_ms2, pulse_s, period_s, duration_s, sample_rate_hz",
                )?;
                let peak = s
                    .peak_ms2
                    .ok_or_else(|| self.error(&at.key("peak_ms2"), "is required with source = \"half-sine\""))?;
                let train = HalfSineTrain {
                    peak_ms2: peak,
                    pulse_s: need("pulse_s", s.pulse_s)?,
                    period_s: need("period_s", s.period_s)?,
                    duration_s: need("duration_s", s.duration_s)?,
                    sample_rate_hz: need("sample_rate_hz", s.sample_rate_hz)?,
                };
                train.check().map_err(|(key, why)| self.error(&at.key(key), why))?;
                let label = s.name.clone().unwrap_or_else(|| {
                    format!(
                        "half-sine {} m/s², {} s every {} s",
                        peak, train.pulse_s, train.period_s
                    )
                });
                let mut signal = train.signal(&label).map_err(|e| self.error(&at, e.to_string()))?;
                let Some(base) = &s.base else {
                    return Ok((signal, None));
                };
                let base_at = at.key("base");
                if base.duration_s.is_some() {
                    return Err(self.error(
                        &base_at.key("duration_s"),
                        "has no meaning in base: the shock train's duration_s is the record's",
                    ));
                }
                let mut base = base.clone();
                base.weighting = weighting.to_string();
                let excitation = self.excitation(&base, &base_at)?;
                let under = self.synthesise(&excitation, train.duration_s, train.sample_rate_hz, seed, "", &base_at)?;
                for (a, b) in signal.acceleration_m_s2.iter_mut().zip(&under.acceleration_m_s2) {
                    *a += b;
                }
                if s.name.is_none() {
                    signal.label = format!("{} on {}", signal.label, excitation.label);
                }
                signal
                    .notes
                    .extend(under.notes.into_iter().map(|n| format!("base: {n}")));
                Ok((signal, Some(excitation)))
            }
            other => Err(self.error(
                &at.key("source"),
                format!("unknown signal source \"{other}\"; expected \"csv\", \"spectrum\" or \"half-sine\""),
            )),
        }
    }

    fn synthesise(
        &self,
        excitation: &Excitation,
        duration_s: f64,
        rate_hz: f64,
        seed: u64,
        label: &str,
        at: &KeyPath,
    ) -> Result<Signal, StudyError> {
        if rate_hz < crate::signal::record::MIN_SAMPLE_RATE_HZ {
            return Err(self.error(
                &at.key("sample_rate_hz"),
                format!(
                    "must be at least {} Hz (the ISO 2631-1 band reaches 80 Hz), got {rate_hz}",
                    crate::signal::record::MIN_SAMPLE_RATE_HZ
                ),
            ));
        }
        multisine(
            label,
            &excitation.spectrum,
            excitation.band_hz,
            duration_s,
            rate_hz,
            seed,
        )
        .map_err(|e| self.error(&at.key("duration_s"), e.to_string()))
    }
}

/// The raw case behind each checked case, in order (`None` for the single case of `[seat]`).
fn raw_cases(raw: &RawStudy) -> Vec<Option<&super::spec::RawCase>> {
    if raw.case.is_empty() {
        vec![None]
    } else {
        raw.case.iter().map(Some).collect()
    }
}

/// Run a simulate study: every case in parallel (each one sequential in time).
pub fn run(study: &Study, spec: &SimulateSpec) -> Result<SimulateResult, StudyError> {
    let cases = spec
        .cases
        .par_iter()
        .map(|c| run_case(study, spec, c))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SimulateResult { cases })
}

pub(crate) fn run_case(
    study: &Study,
    spec: &SimulateSpec,
    case: &SimulateCase,
) -> Result<SimulateCaseResult, StudyError> {
    let resolved = resolve_case_on(study, &case.case, Some(&spec.lines))?;
    run_resolved(study, spec, case, resolved)
}

/// [`run_case`] on a case already resolved to its operating point (and its suspension's
/// clearances); the time domain uses the study's whole `[suspension]`.
pub(crate) fn run_resolved(
    study: &Study,
    spec: &SimulateSpec,
    case: &SimulateCase,
    resolved: ResolvedCase,
) -> Result<SimulateCaseResult, StudyError> {
    let signal = &spec.signal;
    let rate = signal.sample_rate_hz;
    let substeps = (TimeSettings {
        foam_model: case.foam_model,
        weighting: spec.weighting,
        preroll_s: spec.preroll_s,
        max_step_s: spec.max_step_s,
        mode_band: spec.mode_band,
    })
    .substeps(rate);
    let transient = match (resolved.system.cushion(), &resolved.operating_point) {
        (Some(cushion), Some(op)) => {
            let foam = case
                .case
                .foam(study)
                .expect("checked at load: a cushion case has a foam");
            let factor = foam
                .density_factor(op.density_kg_per_m3)
                .map_err(|e| study.error(&case.case.key, e.to_string()))?;
            let curve = SmoothCurve::new(foam.static_curve(), factor);
            Some(TransientCushion::new(
                cushion,
                op,
                case.foam_model,
                curve,
                spec.mode_band,
            ))
        }
        _ => None,
    };
    let end_strain = transient.as_ref().map_or(f64::INFINITY, |t| t.end_strain);
    let mounted = match (&study.suspension, &resolved.suspension) {
        (Some(s), Some(l)) => Some(
            TransientSuspension::new(s.clone(), resolved.system.plate_mass_kg(), l.clearances)
                .map_err(|e| study.error(&KeyPath::root().key("suspension"), e.to_string()))?,
        ),
        _ => None,
    };
    let suspended = mounted.is_some();
    let mut sim = Simulator::with_suspension(resolved.system.body(), transient, mounted, rate, substeps);
    let n = signal.acceleration_m_s2.len();
    let preroll = if signal.periodic {
        (spec.preroll_s * rate).round() as usize
    } else {
        0
    };
    let (mut seat, mut strain, mut contact) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let mut states: Vec<SampleState> = Vec::with_capacity(n);
    run_signal(&mut sim, &signal.acceleration_m_s2, preroll, |s| states.push(s));
    for s in &states {
        seat.push(s.seat_acceleration_m_s2);
        strain.push(s.cushion_strain);
        contact.push(s.in_contact);
    }
    let contact_summary = ContactSummary::of(states.iter().copied(), 1.0 / rate, end_strain);
    let suspension = suspended.then(|| SuspensionTrack {
        travel_m: states.iter().map(|s| s.suspension_travel_m).collect(),
        plate_acceleration_m_s2: states.iter().map(|s| s.plate_acceleration_m_s2).collect(),
        end_stop_force_n: states.iter().map(|s| s.end_stop_force_n).collect(),
        summary: SuspensionSummary::of(states.iter().copied(), 1.0 / rate),
        dissipated_j: sim.suspension_dissipated_j(),
    });
    let simulated_rms_strain = resolved
        .operating_point
        .as_ref()
        .map_or(f64::NAN, |op| rms_dynamic_strain(&strain, op.pre_strain));
    let weigh = |x: &[f64]| {
        if signal.periodic {
            time::weight_periodic(x, rate, spec.weighting)
        } else {
            time::weight(x, rate, spec.weighting)
        }
        .map_err(|e| study.error(&KeyPath::root().key("signal"), e.to_string()))
    };
    let time_error = |e: time::TimeError| {
        study.error(
            &case.case.key,
            format!("case \"{}\": ISO 2631-1 time-domain metrics: {e}", case.case.name),
        )
    };
    let floor_weighted = weigh(&signal.acceleration_m_s2)?;
    let seat_weighted = weigh(&seat)?;
    let running = time::running_rms_linear(&seat_weighted, rate, RUNNING_RMS_TAU_S).map_err(time_error)?;
    let floor_metrics = time::metrics(&floor_weighted, rate).map_err(time_error)?;
    let seat_metrics = time::metrics(&seat_weighted, rate).map_err(time_error)?;
    let frequency_domain = match (&spec.spectrum, resolved.system.cushion().is_some()) {
        (Some(e), _) => {
            let t_sq: Vec<f64> = e
                .nodes_hz()
                .iter()
                .map(|&f| resolved.system.transmissibility(std::f64::consts::TAU * f).norm_sqr())
                .collect();
            Some(
                e.metrics(&t_sq)
                    .map_err(|err| study.error(&case.case.key, err.to_string()))?,
            )
        }
        (None, _) => None,
    };
    let exposure = study.exposure.as_ref().map(|e| {
        let seat = crate::iso2631::exposure::SeatVibration::time_domain(
            seat_metrics.weighted_rms_ms2,
            seat_metrics.vdv_m_s1_75,
            seat_metrics.duration_s,
        );
        let own = super::exposure::own_input_seats(&study.exposure_inputs, &resolved.system);
        super::exposure::CaseExposure::with_own_inputs(e, &seat, &own, true)
    });
    Ok(SimulateCaseResult {
        exposure,
        floor: floor_metrics,
        seat: seat_metrics,
        resolved,
        foam_model: case.foam_model,
        substeps,
        time_step_s: sim.dt_s(),
        seat_acceleration_m_s2: seat,
        cushion_strain: strain,
        in_contact: contact,
        floor_weighted_m_s2: floor_weighted,
        seat_weighted_m_s2: seat_weighted,
        seat_running_rms_ms2: running,
        contact: contact_summary,
        frequency_domain,
        simulated_rms_strain,
        suspension,
    })
}

/// R.m.s. of ε − ε0 over a strain history ε (the cushion's total strain), NaN for none.
pub fn rms_dynamic_strain(strain: &[f64], pre_strain: f64) -> f64 {
    let sum: f64 = strain.iter().map(|e| (e - pre_strain).powi(2)).sum();
    (sum / strain.len() as f64).sqrt()
}
