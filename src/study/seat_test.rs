//! `kind = "seat-test"`: the laboratory test of a seat (ISO 10326-1:2016), simulated in time.
//!
//! The seat is the study's `[seat]` (cushion on its plate) on its `[suspension]`, if any; the test
//! persons are the study's `[[person]]` tables (each the keys of `[occupant]`, or `from` an
//! occupant file). Two checks:
//!
//! 1. **SEAT** (ISO 10326-1 §10.2): each person rides `runs` inputs (three by default), each a
//!    differently seeded multisine of the input class (`input = "EM6"`, any class of ISO 7096,
//!    EN 13490 or ISO 5007 that `[excitation]` knows, the study's
//!    `[excitation]`, or its `[signal]`; a measured record is one run). For each run, the
//!    frequency-weighted r.m.s. on the seat a_wS (the cushion top, the SIT-pad's place) and on the
//!    platform a_wP; the person's values are the arithmetic means of the runs, and
//!
//!    ```text
//!        SEAT = mean(a_wS) / mean(a_wP)
//!    ```
//!
//!    valid when every run's a_wS and a_wP lie within ±5 % of their mean (§10.2.1,
//!    [`RUN_TOLERANCE`]).
//! 2. **Damping test** (§10.3, with a suspension): a rigid inert mass (75 kg by default, ±1 % in
//!    the standard) on the seat, the platform driven by a sinusoid of peak displacement
//!    `damping_displacement_m` at frequencies stepped through the suspension's resonance. At each
//!    frequency f the seat is simulated to its periodic steady state (a pre-roll of
//!    [`DAMPING_SETTLE_CYCLES`] cycles) and the transmissibility is the ratio of the first-harmonic
//!    amplitudes of seat and platform acceleration over [`DAMPING_MEASURED_CYCLES`] whole cycles,
//!
//!    ```text
//!        T(f) = |A_S(f)| / |A_P(f)|,   A(f) = (2/N) Σₙ a(tₙ) e^{−i2πf tₙ}
//!    ```
//!
//!    The cushion's operating point under the mass (its `"auto"` strain amplitude) is solved with
//!    the suspension's spring and damper alone; friction and the stops act in the time domain only
//!    (a sinusoid is not the Gaussian motion of their statistical linearisation). The resonance
//!    f_r is the largest T of the sweep, refined by Brent's method between the
//!    sweep's neighbours ([`crate::algo::brent`]); a maximum at an end of the sweep is reported as
//!    outside it, not as a resonance.
//!
//! Acceptance values belong to the application standards (ISO 10326-1 clause 11; ISO 7096 for
//! earth-moving machinery): the study states them (`max_seat`, `max_damping_transmissibility`);
//! without one the verdict says so. Every simulation is [`super::simulate`]'s, on the same seat
//! with the person (or the mass) in place of the occupant.

use super::simulate::{SimulateCase, SimulateCaseResult, SimulateSpec, run_case, run_resolved};
use super::spec::{RawSignal, RawStudy};
use super::{Case, Checker, Excitation, KeyPath, Occupant, Study, StudyError};
use crate::body::ParallelBody;
use crate::iso2631::SeatTestClass;
use crate::signal::Signal;
use crate::signal::record::MIN_SAMPLE_RATE_HZ;
use num_complex::Complex64;
use rayon::prelude::*;

/// Runs per person when the study does not say (ISO 10326-1 §10.2.1: three).
pub const DEFAULT_RUNS: usize = 3;
/// Each run's a_wS and a_wP within this fraction of their mean (ISO 10326-1 §10.2.1: ±5 %).
pub const RUN_TOLERANCE: f64 = 0.05;
/// The inert mass of the damping test, kg (ISO 10326-1 §10.3: 75 kg ± 1 %; 60 kg for active
/// damping).
pub const DEFAULT_DAMPING_MASS_KG: f64 = 75.0;
/// Default sweep of the damping test, Hz (seatopt's choice: it holds the loaded natural frequency of
/// suspension seats, 1–2.5 Hz).
pub const DEFAULT_DAMPING_MIN_HZ: f64 = 0.5;
pub const DEFAULT_DAMPING_MAX_HZ: f64 = 5.0;
pub const DEFAULT_DAMPING_POINTS: usize = 46;
/// The band a damping sweep may cover, Hz.
pub const DAMPING_BAND_HZ: (f64, f64) = (0.1, 50.0);
/// Cycles of the sinusoid run before the measured ones (pre-roll over the periodic tail).
pub const DAMPING_SETTLE_CYCLES: usize = 20;
/// Whole cycles the amplitudes are measured over.
pub const DAMPING_MEASURED_CYCLES: usize = 8;
/// Samples per cycle of the damping input (more at low frequency, so the rate stays ≥ 400 Hz).
pub const DAMPING_SAMPLES_PER_CYCLE: usize = 200;
/// Resolution of the resonance frequency, Hz.
pub const RESONANCE_TOLERANCE_HZ: f64 = 2e-3;
/// Default run of a synthesised input: 60 s at 500 Hz (seatopt's choice, as `simulate_em6.toml`).
pub const DEFAULT_RUN_S: f64 = 60.0;
pub const DEFAULT_RUN_RATE_HZ: f64 = 500.0;

/// A test person.
#[derive(Debug, Clone, PartialEq)]
pub struct Person {
    pub name: String,
    /// Where the person is declared (`person[i]`).
    pub key: KeyPath,
    pub occupant: Occupant,
}

/// The acceptance limits the study states.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SeatTestLimits {
    pub max_seat: Option<f64>,
    pub max_damping_transmissibility: Option<f64>,
}

/// The damping test's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct DampingTest {
    pub mass_kg: f64,
    /// Peak platform displacement of the sinusoid, m.
    pub displacement_m: f64,
    /// The swept frequencies, Hz (evenly spaced).
    pub frequencies_hz: Vec<f64>,
}

/// The settings of a seat test.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatTestSpec {
    pub persons: Vec<Person>,
    /// The input's description ("EM6 multisine", a record's name).
    pub input_label: String,
    /// One simulate spec per run (the seat as its single case, the run's signal), in run order.
    pub runs: Vec<SimulateSpec>,
    /// The seed of each run's signal (`None`: a record).
    pub run_seeds: Vec<Option<u64>>,
    pub limits: SeatTestLimits,
    /// `None`: no suspension, so no damping test.
    pub damping: Option<DampingTest>,
}

impl SeatTestSpec {
    /// The seat, as a simulate case.
    pub fn seat(&self) -> &SimulateCase {
        &self.runs[0].cases[0]
    }
}

/// What a check concluded.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    Pass,
    Fail,
    /// The study states no limit for this check.
    NoLimit,
    /// The measurement itself is not valid (runs beyond ±5 %, a resonance outside the sweep).
    Invalid(String),
}

impl Verdict {
    /// The word in tables: "pass", "fail", "no limit", "invalid".
    pub fn as_str(&self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
            Verdict::NoLimit => "no limit",
            Verdict::Invalid(_) => "invalid",
        }
    }

    /// Why the measurement is not valid, if it is not.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Verdict::Invalid(why) => Some(why),
            _ => None,
        }
    }

    fn against(value: f64, limit: Option<f64>) -> Self {
        match limit {
            None => Verdict::NoLimit,
            Some(l) if value <= l => Verdict::Pass,
            Some(_) => Verdict::Fail,
        }
    }
}

/// One person's SEAT test.
#[derive(Debug, Clone, PartialEq)]
pub struct PersonResult {
    /// Each run's simulation, in run order.
    pub runs: Vec<SimulateCaseResult>,
    /// Means of the runs' a_wS and a_wP, m/s².
    pub seat_weighted_rms_ms2: f64,
    pub floor_weighted_rms_ms2: f64,
    /// Means of the runs' VDV on the seat and the platform, m/s^1.75.
    pub seat_vdv_m_s1_75: f64,
    pub floor_vdv_m_s1_75: f64,
    /// Largest |run / mean − 1| of a_wS and a_wP over the runs.
    pub max_run_deviation: f64,
    pub verdict: Verdict,
    /// A(8) and the daily VDV of the mean seat values, with `[exposure]`.
    pub exposure: Option<super::exposure::CaseExposure>,
}

impl PersonResult {
    /// SEAT = mean(a_wS) / mean(a_wP).
    pub fn seat_value(&self) -> f64 {
        self.seat_weighted_rms_ms2 / self.floor_weighted_rms_ms2
    }

    /// VDV-SEAT of the means, VDV_S / VDV_P.
    pub fn vdv_seat_value(&self) -> f64 {
        self.seat_vdv_m_s1_75 / self.floor_vdv_m_s1_75
    }

    /// Whether every run lies within ±5 % of the mean (§10.2.1).
    pub fn runs_agree(&self) -> bool {
        self.max_run_deviation <= RUN_TOLERANCE
    }
}

/// One frequency of the damping test.
#[derive(Debug, Clone, PartialEq)]
pub struct DampingPoint {
    pub frequency_hz: f64,
    /// |A_S| / |A_P| at the input frequency.
    pub transmissibility: f64,
    pub floor_amplitude_ms2: f64,
    pub seat_amplitude_ms2: f64,
    /// Largest |travel| about the ride position over the measured cycles, m.
    pub max_suspension_travel_m: f64,
    /// Entries onto a stop over the measured cycles.
    pub end_stop_impacts: u64,
    /// A point of the refinement around the resonance (not of the even sweep).
    pub refined: bool,
    /// Why the cushion's constants here are not on the foam's measured table (continued or
    /// clamped), if they are not.
    pub outside_table: Option<String>,
}

/// The damping test's result.
#[derive(Debug, Clone, PartialEq)]
pub struct DampingResult {
    /// Every simulated frequency, ascending.
    pub points: Vec<DampingPoint>,
    pub resonance_hz: f64,
    /// T(f_r).
    pub transmissibility: f64,
    pub verdict: Verdict,
}

/// The result of a seat test.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatTestResult {
    /// In the order of the study's persons.
    pub persons: Vec<PersonResult>,
    pub damping: Option<DampingResult>,
}

impl Checker<'_> {
    /// The `[[person]]` tables of a seat test, checked.
    pub(super) fn persons(&self, raw: &RawStudy) -> Result<Vec<Person>, StudyError> {
        let at = KeyPath::root().key(super::include::PERSON);
        if raw.person.is_empty() {
            return Err(self.error(
                &at,
                "a seat test needs its test persons: one [[person]] table each (name, and from = an occupant file or \
                 the keys of [occupant]); ISO 7096 tests a light and a heavy person",
            ));
        }
        let mut persons: Vec<Person> = Vec::with_capacity(raw.person.len());
        for (i, p) in raw.person.iter().enumerate() {
            let key = at.index(i);
            let name = p.name.trim().to_owned();
            if name.is_empty() {
                return Err(self.error(&key.key("name"), "must not be empty"));
            }
            if persons.iter().any(|q| q.name == name) {
                return Err(self.error(
                    &key.key("name"),
                    format!("\"{name}\" names an earlier person too: the tables tell persons apart by name"),
                ));
            }
            let occupant = self.occupant(&p.occupant(), &key)?;
            persons.push(Person { name, key, occupant });
        }
        Ok(persons)
    }

    /// `[seat_test]` and the runs' signals: `cases` holds the seat (the single case of `[seat]`).
    pub(super) fn seat_test(
        &self,
        raw: &RawStudy,
        seed: u64,
        cases: Vec<Case>,
        has_suspension: bool,
    ) -> Result<SeatTestSpec, StudyError> {
        let at = KeyPath::root().key("seat_test");
        let Some(st) = &raw.seat_test else {
            return Err(self.error(
                &at,
                "a seat test needs a [seat_test] table: its input (input = \"EM6\", \"excitation\" or \"signal\"), \
                 and the limits it is judged against",
            ));
        };
        let persons = self.persons(raw)?;
        let input = st
            .input
            .as_deref()
            .map(str::trim)
            .ok_or_else(|| self.error(&at.key("input"), "is required: an input class (\"EM6\", \"IT2\", \"AG1\", …), \"excitation\" (the study's [excitation]) or \"signal\" (the study's [signal])"))?;
        let synthesised = |what: &str| -> Result<(f64, f64), StudyError> {
            let duration = self.positive(&at.key("duration_s"), st.duration_s.unwrap_or(DEFAULT_RUN_S))?;
            let rate = self.positive(
                &at.key("sample_rate_hz"),
                st.sample_rate_hz.unwrap_or(DEFAULT_RUN_RATE_HZ),
            )?;
            if rate < MIN_SAMPLE_RATE_HZ {
                return Err(self.error(
                    &at.key("sample_rate_hz"),
                    format!("must be at least {MIN_SAMPLE_RATE_HZ} Hz (the ISO 2631-1 band reaches 80 Hz), got {rate}"),
                ));
            }
            if raw.signal.is_some() {
                return Err(self.error(
                    &KeyPath::root().key("signal"),
                    format!("has no meaning with [seat_test] input = \"{what}\" (give input = \"signal\" to use it)"),
                ));
            }
            Ok((duration, rate))
        };
        let blank = |spectrum: String, duration_s: f64, rate: f64| RawSignal {
            source: "spectrum".to_owned(),
            name: None,
            path: None,
            time_column: None,
            acceleration_column: None,
            duration_s: Some(duration_s),
            sample_rate_hz: Some(rate),
            spectrum: Some(spectrum),
            min_hz: None,
            max_hz: None,
            psd_m2_s4_per_hz: None,
            road_class: None,
            speed_m_per_s: None,
            rms_ms2: None,
            rms_kind: None,
            band_min_hz: None,
            band_max_hz: None,
            panels_per_decade: None,
            peak_ms2: None,
            pulse_s: None,
            period_s: None,
            base: None,
        };
        let signal_table = match input {
            "signal" => {
                for (key, set) in [
                    ("duration_s", st.duration_s.is_some()),
                    ("sample_rate_hz", st.sample_rate_hz.is_some()),
                ] {
                    if set {
                        return Err(self.error(
                            &at.key(key),
                            "has no meaning with input = \"signal\": the [signal] table sets its length and rate",
                        ));
                    }
                }
                raw.signal
                    .clone()
                    .ok_or_else(|| self.error(&at.key("input"), "is \"signal\", so the study needs a [signal] table"))?
            }
            "excitation" => {
                let (duration, rate) = synthesised(input)?;
                let e = raw.excitation.as_ref().ok_or_else(|| {
                    self.error(
                        &at.key("input"),
                        "is \"excitation\", so the study needs an [excitation] table",
                    )
                })?;
                if e.duration_s.is_some() || e.welch_window.is_some() {
                    return Err(self.error(
                        &at.key("input"),
                        "is \"excitation\", and a measured record's spectrum is not synthesised: give input = \"signal\" \
                         with [signal] source = \"csv\" to ride the record itself",
                    ));
                }
                RawSignal {
                    name: e.name.clone(),
                    path: e.path.clone(),
                    min_hz: e.min_hz,
                    max_hz: e.max_hz,
                    psd_m2_s4_per_hz: e.psd_m2_s4_per_hz,
                    road_class: e.road_class.clone(),
                    speed_m_per_s: e.speed_m_per_s,
                    rms_ms2: e.rms_ms2,
                    rms_kind: e.rms_kind,
                    band_min_hz: e.band_min_hz,
                    band_max_hz: e.band_max_hz,
                    panels_per_decade: e.panels_per_decade,
                    ..blank(e.spectrum.clone(), duration, rate)
                }
            }
            class => {
                let Ok(class) = class.parse::<SeatTestClass>() else {
                    let known: Vec<&str> = SeatTestClass::all().iter().map(|c| c.name()).collect();
                    return Err(self.error(
                        &at.key("input"),
                        format!(
                            "unknown input \"{class}\": expected an input class of the application standards ({}), \
                             \"excitation\" (the study's [excitation]) or \"signal\" (the study's [signal])",
                            known.join(", ")
                        ),
                    ));
                };
                let (duration, rate) = synthesised(input)?;
                blank(class.name().to_owned(), duration, rate)
            }
        };
        let record = signal_table.source.trim() == "csv";
        let runs = match st.runs {
            None if record => 1,
            None => DEFAULT_RUNS,
            Some(n) if n >= 1 && record && n != 1 => {
                return Err(self.error(
                    &at.key("runs"),
                    format!(
                        "a measured record is one run (a simulation replays it exactly, so its runs could not \
                         differ): give runs = 1, got {n}"
                    ),
                ));
            }
            Some(n) if (1..=100).contains(&n) => n as usize,
            Some(n) => return Err(self.error(&at.key("runs"), format!("must be between 1 and 100, got {n}"))),
        };
        let mut with_signal = raw.clone();
        with_signal.signal = Some(signal_table);
        let mut specs = Vec::with_capacity(runs);
        let mut run_seeds = Vec::with_capacity(runs);
        let mut label = String::new();
        for r in 0..runs {
            // Run r's multisine: the study's seed + r.
            let run_seed = seed.wrapping_add(r as u64);
            let (signal, spectrum) = self.signal(&with_signal, run_seed)?;
            if r == 0 {
                label = signal.label.clone();
            }
            run_seeds.push((!record).then_some(run_seed));
            specs.push(self.simulate(&with_signal, cases.clone(), spectrum, signal)?);
        }
        let limits = SeatTestLimits {
            max_seat: st.max_seat.map(|v| self.positive(&at.key("max_seat"), v)).transpose()?,
            max_damping_transmissibility: st
                .max_damping_transmissibility
                .map(|v| self.positive(&at.key("max_damping_transmissibility"), v))
                .transpose()?,
        };
        let damping_keys = [
            ("damping_mass_kg", st.damping_mass_kg.is_some()),
            ("damping_displacement_m", st.damping_displacement_m.is_some()),
            ("damping_min_hz", st.damping_min_hz.is_some()),
            ("damping_max_hz", st.damping_max_hz.is_some()),
            ("damping_points", st.damping_points.is_some()),
            (
                "max_damping_transmissibility",
                st.max_damping_transmissibility.is_some(),
            ),
        ];
        let damping = if has_suspension {
            Some(self.damping_test(st, &at)?)
        } else {
            if let Some((key, _)) = damping_keys.iter().find(|(_, set)| *set) {
                return Err(self.error(
                    &at.key(key),
                    "belongs to the damping test, which is the suspension's (ISO 10326-1 §10.3): the study has no \
                     [suspension]",
                ));
            }
            None
        };
        Ok(SeatTestSpec {
            persons,
            input_label: label,
            runs: specs,
            run_seeds,
            limits,
            damping,
        })
    }

    fn damping_test(&self, st: &super::spec::RawSeatTest, at: &KeyPath) -> Result<DampingTest, StudyError> {
        let mass_kg = self.positive(
            &at.key("damping_mass_kg"),
            st.damping_mass_kg.unwrap_or(DEFAULT_DAMPING_MASS_KG),
        )?;
        let displacement_m = st.damping_displacement_m.ok_or_else(|| {
            self.error(
                &at.key("damping_displacement_m"),
                "is required with a [suspension]: the peak platform displacement of the damping test's sinusoid, m, as \
                 the application standard gives it (seatopt does not invent one)",
            )
        })?;
        let displacement_m = self.positive(&at.key("damping_displacement_m"), displacement_m)?;
        let min_hz = self.positive(
            &at.key("damping_min_hz"),
            st.damping_min_hz.unwrap_or(DEFAULT_DAMPING_MIN_HZ),
        )?;
        let max_hz = self.positive(
            &at.key("damping_max_hz"),
            st.damping_max_hz.unwrap_or(DEFAULT_DAMPING_MAX_HZ),
        )?;
        if max_hz <= min_hz {
            return Err(self.error(
                &at.key("damping_max_hz"),
                format!("must be above damping_min_hz ({min_hz}), got {max_hz}"),
            ));
        }
        for (key, v) in [("damping_min_hz", min_hz), ("damping_max_hz", max_hz)] {
            if !(DAMPING_BAND_HZ.0..=DAMPING_BAND_HZ.1).contains(&v) {
                return Err(self.error(
                    &at.key(key),
                    format!(
                        "must lie in {}–{} Hz (a seat suspension's resonance is near 1–3 Hz), got {v}",
                        DAMPING_BAND_HZ.0, DAMPING_BAND_HZ.1
                    ),
                ));
            }
        }
        let points = match st.damping_points {
            None => DEFAULT_DAMPING_POINTS,
            Some(n) if (3..=1000).contains(&n) => n as usize,
            Some(n) => {
                return Err(self.error(
                    &at.key("damping_points"),
                    format!("must be between 3 and 1000, got {n}"),
                ));
            }
        };
        let frequencies_hz = (0..points)
            .map(|i| min_hz + (max_hz - min_hz) * i as f64 / (points - 1) as f64)
            .collect();
        Ok(DampingTest {
            mass_kg,
            displacement_m,
            frequencies_hz,
        })
    }
}

/// The study as if `occupant` sat on its seat.
fn with_occupant(study: &Study, occupant: &Occupant) -> Study {
    let mut s = study.clone();
    s.occupant = Some(occupant.clone());
    s
}

/// The inert mass of the damping test as an occupant: all of it on the seat, no branches.
fn inert_mass(mass_kg: f64) -> Occupant {
    Occupant {
        body_mass_kg: mass_kg,
        seat_load_fraction: 1.0,
        body: ParallelBody::new(mass_kg, Vec::new()).expect("a positive mass is a body"),
    }
}

/// Run a seat test: every person's runs in parallel, then the damping test.
pub fn run(study: &Study, spec: &SeatTestSpec) -> Result<SeatTestResult, StudyError> {
    let jobs: Vec<(usize, usize)> = (0..spec.persons.len())
        .flat_map(|p| (0..spec.runs.len()).map(move |r| (p, r)))
        .collect();
    let studies: Vec<Study> = spec.persons.iter().map(|p| with_occupant(study, &p.occupant)).collect();
    let mut results = jobs
        .par_iter()
        .map(|&(p, r)| {
            let run = &spec.runs[r];
            run_case(&studies[p], run, &run.cases[0]).map_err(|e| person_error(study, &spec.persons[p], e))
        })
        .collect::<Result<Vec<_>, _>>()?
        .into_iter();
    let persons = spec
        .persons
        .iter()
        .map(|_| {
            let runs: Vec<SimulateCaseResult> = results.by_ref().take(spec.runs.len()).collect();
            person_result(study, spec, runs)
        })
        .collect();
    let damping = spec
        .damping
        .as_ref()
        .map(|d| damping_test(study, spec, d))
        .transpose()?;
    Ok(SeatTestResult { persons, damping })
}

/// An error of a person's simulation, with the person's name.
fn person_error(study: &Study, person: &Person, e: StudyError) -> StudyError {
    match e {
        StudyError::Invalid { key, rule, .. } => {
            study.error(&person.key, format!("person \"{}\": at {key}: {rule}", person.name))
        }
        other => other,
    }
}

fn person_result(study: &Study, spec: &SeatTestSpec, runs: Vec<SimulateCaseResult>) -> PersonResult {
    let mean = |f: &dyn Fn(&SimulateCaseResult) -> f64| runs.iter().map(f).sum::<f64>() / runs.len() as f64;
    let a_ws = mean(&|r| r.seat.weighted_rms_ms2);
    let a_wp = mean(&|r| r.floor.weighted_rms_ms2);
    let deviation = runs
        .iter()
        .flat_map(|r| {
            [
                r.seat.weighted_rms_ms2 / a_ws - 1.0,
                r.floor.weighted_rms_ms2 / a_wp - 1.0,
            ]
        })
        .fold(0.0_f64, |m, d| m.max(d.abs()));
    let seat_vdv = mean(&|r| r.seat.vdv_m_s1_75);
    let floor_vdv = mean(&|r| r.floor.vdv_m_s1_75);
    let verdict = if deviation > RUN_TOLERANCE {
        Verdict::Invalid(format!(
            "a run's a_w is {:.1} % off the runs' mean (ISO 10326-1 §10.2.1 asks for ±{:.0} %)",
            deviation * 100.0,
            RUN_TOLERANCE * 100.0
        ))
    } else {
        Verdict::against(a_ws / a_wp, spec.limits.max_seat)
    };
    let exposure = study.exposure.as_ref().map(|e| {
        let duration = runs.first().map_or(f64::NAN, |r| r.seat.duration_s);
        let seat = crate::iso2631::exposure::SeatVibration::time_domain(a_ws, seat_vdv, duration);
        super::exposure::CaseExposure::of(e, &seat, true)
    });
    PersonResult {
        runs,
        seat_weighted_rms_ms2: a_ws,
        floor_weighted_rms_ms2: a_wp,
        seat_vdv_m_s1_75: seat_vdv,
        floor_vdv_m_s1_75: floor_vdv,
        max_run_deviation: deviation,
        verdict,
        exposure,
    }
}

/// The damping test: the inert mass on the seat, the sweep, and the refined resonance.
fn damping_test(study: &Study, spec: &SeatTestSpec, test: &DampingTest) -> Result<DampingResult, StudyError> {
    let mass_study = with_occupant(study, &inert_mass(test.mass_kg));
    let at = KeyPath::root().key("seat_test").key("damping_displacement_m");
    let wrap = |e: StudyError| match e {
        StudyError::Invalid { key, rule, .. } => mass_study.error(
            &at,
            format!("damping test ({} kg inert mass): at {key}: {rule}", test.mass_kg),
        ),
        other => other,
    };
    // The cushion's operating point under the mass (its "auto" strain amplitude) and the stops'
    // clearances come from the suspension's spring and damper alone: friction and stops act in time
    // only (a sinusoid is not the Gaussian motion their statistical linearisation assumes).
    let mut linear = mass_study.clone();
    linear.suspension = mass_study
        .suspension
        .as_ref()
        .map(crate::seat::Suspension::spring_and_damper);
    let point = |f: f64, refined: bool| damping_point((&mass_study, &linear), spec, test, f, refined).map_err(wrap);
    let mut points = test
        .frequencies_hz
        .par_iter()
        .map(|&f| point(f, false))
        .collect::<Result<Vec<_>, _>>()?;
    let best = (0..points.len())
        .max_by(|&a, &b| points[a].transmissibility.total_cmp(&points[b].transmissibility))
        .expect("a sweep has at least 3 points");
    let inside = best > 0 && best + 1 < points.len();
    let (mut resonance_hz, mut transmissibility) = (points[best].frequency_hz, points[best].transmissibility);
    if inside {
        let refined = std::sync::Mutex::new(Vec::new());
        let failed = std::sync::Mutex::new(None);
        let (f, t) = crate::algo::brent::brent_max(
            points[best - 1].frequency_hz,
            points[best + 1].frequency_hz,
            resonance_hz,
            transmissibility,
            RESONANCE_TOLERANCE_HZ,
            |f| match point(f, true) {
                Ok(p) => {
                    let t = p.transmissibility;
                    refined.lock().expect("not poisoned").push(p);
                    t
                }
                Err(e) => {
                    failed.lock().expect("not poisoned").get_or_insert(e);
                    f64::NEG_INFINITY
                }
            },
        );
        if let Some(e) = failed.into_inner().expect("not poisoned") {
            return Err(e);
        }
        if t > transmissibility {
            (resonance_hz, transmissibility) = (f, t);
        }
        points.extend(refined.into_inner().expect("not poisoned"));
        points.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    }
    let verdict = if inside {
        Verdict::against(transmissibility, spec.limits.max_damping_transmissibility)
    } else {
        let (lo, hi) = (
            test.frequencies_hz[0],
            test.frequencies_hz[test.frequencies_hz.len() - 1],
        );
        Verdict::Invalid(format!(
            "the largest transmissibility is at the end of the sweep ({resonance_hz:.3} Hz of {lo}–{hi} Hz): the \
             resonance is outside it (widen damping_min_hz / damping_max_hz)"
        ))
    };
    Ok(DampingResult {
        points,
        resonance_hz,
        transmissibility,
        verdict,
    })
}

/// The seat with the inert mass under the sinusoid at `f`, in its periodic steady state.
/// `studies`: the mass on the seat, and the same with the suspension's spring and damper alone
/// (for the operating point).
fn damping_point(
    (mass_study, linear): (&Study, &Study),
    spec: &SeatTestSpec,
    test: &DampingTest,
    f: f64,
    refined: bool,
) -> Result<DampingPoint, StudyError> {
    let template = &spec.runs[0];
    let per_cycle = DAMPING_SAMPLES_PER_CYCLE.max((2.0 * MIN_SAMPLE_RATE_HZ / f).ceil() as usize);
    let rate = f * per_cycle as f64;
    let n = per_cycle * DAMPING_MEASURED_CYCLES;
    let omega = std::f64::consts::TAU * f;
    // Platform displacement X sin ωt, so its acceleration is −ω² X sin ωt.
    let acceleration: Vec<f64> = (0..n)
        .map(|i| -omega * omega * test.displacement_m * (omega * i as f64 / rate).sin())
        .collect();
    let signal = Signal {
        label: format!("sine {f:.4} Hz, ±{} m", test.displacement_m),
        sample_rate_hz: rate,
        acceleration_m_s2: acceleration,
        periodic: true,
        notes: Vec::new(),
    };
    let run = SimulateSpec {
        cases: template.cases.clone(),
        lines: super::amplitude::SignalLines::new(&signal, template.weighting),
        signal,
        spectrum: None,
        weighting: template.weighting,
        preroll_s: DAMPING_SETTLE_CYCLES as f64 / f,
        max_step_s: template.max_step_s,
        mode_band: template.mode_band,
    };
    let resolved = super::evaluate::resolve_case_on(linear, &run.cases[0].case, Some(&run.lines))?;
    let result = run_resolved(mass_study, &run, &run.cases[0], resolved)?;
    let amplitude = |x: &[f64]| -> f64 {
        let sum: Complex64 = x
            .iter()
            .enumerate()
            .map(|(i, &a)| a * Complex64::from_polar(1.0, -omega * i as f64 / rate))
            .sum();
        2.0 * sum.norm() / x.len() as f64
    };
    let floor = amplitude(&run.signal.acceleration_m_s2);
    let seat = amplitude(&result.seat_acceleration_m_s2);
    let (travel, impacts) = result.suspension.as_ref().map_or((0.0, 0), |t| {
        (t.summary.max_suspension_travel_m, t.summary.end_stop_impacts)
    });
    Ok(DampingPoint {
        frequency_hz: f,
        transmissibility: seat / floor,
        floor_amplitude_ms2: floor,
        seat_amplitude_ms2: seat,
        max_suspension_travel_m: travel,
        end_stop_impacts: impacts,
        refined,
        outside_table: outside_table_note(&result),
    })
}

/// Why a simulation's cushion constants are not on the foam's measured table, if they are not.
pub fn outside_table_note(result: &SimulateCaseResult) -> Option<String> {
    let op = result.resolved.operating_point.as_ref()?;
    match (&op.extrapolated, &op.clamped) {
        (Some(x), _) => Some(format!("continued: {x}")),
        (None, Some(c)) => Some(format!("clamped: {c}")),
        (None, None) => None,
    }
}

/// The spectrum of the runs' input, if it has one (for the frequency-domain SEAT beside the
/// time-domain one).
pub fn input_spectrum(spec: &SeatTestSpec) -> Option<&Excitation> {
    spec.runs[0].spectrum.as_ref()
}
