//! `[exposure]`: the occupant's working day, for the daily exposure A(8) and daily VDV of
//! ISO 2631-1 against the whole-body values of Directive 2002/44/EC ([`crate::iso2631::exposure`]).
//!
//! ```toml
//! [exposure]
//! hours_per_day = 6          # the seat's own vibration, 6 h a day
//! ```
//!
//! or a day of tasks, at least one of them on the seat (a task without `weighted_rms_ms2`), the
//! others measured elsewhere:
//!
//! ```toml
//! [[exposure.task]]
//! name = "drive"
//! hours = 5                  # the seat under the study's [excitation] / [signal]
//! [[exposure.task]]
//! name = "forklift"
//! hours = 1.5
//! weighted_rms_ms2 = 0.9     # measured a_w
//! vdv_m_s1_75 = 6.0          # optional: a measured VDV ...
//! vdv_period_s = 600         # ... over this period
//! [[exposure.task]]
//! name = "site"
//! hours = 1
//! excitation = { spectrum = "EM3" }   # this seat under another floor input (a_w only)
//! ```
//!
//! Where the seat's a_w comes from: evaluate, the frequency-domain a_w under the case's
//! `[excitation]`; simulate, the time-domain a_w and VDV of the record (t = the record's
//! duration); population kinds, the time-domain a_w and VDV when the study has a `[signal]`, else
//! the frequency-domain a_w under `[excitation]` ([`apply`]).

use super::excitation::Excitation;
use super::objectives::Objectives;
use super::sample::DesignContext;
use super::spec::{RawExposure, RawStudy};
use super::{Checker, KeyPath, KindName, StudyError};
use crate::body::ParallelBody;
use crate::iso2631::exposure::{
    ACTION_VALUE_A8_MS2, ACTION_VALUE_VDV_M_S1_75, DailyExposure, Exposure, HOURS_PER_DAY_MAX, LIMIT_VALUE_A8_MS2,
    LIMIT_VALUE_VDV_M_S1_75, MeasuredVdv, SeatVibration, Task, TaskSource,
};
use crate::seat::SeatSystem;

/// Hours a day above which `hours_per_day` (or the tasks' sum) warns: a long shift is 12 h.
pub const LONGEST_PLAUSIBLE_DAY_H: f64 = 16.0;

/// The daily exposure of a population sample, set in `obj.a8_ms2` and `obj.daily_vdv_m_s1_75`
/// (NaN where not computable: no `[exposure]`, no a_w or no VDV). The seat's a_w is the
/// time-domain `seat_weighted_rms_time_ms2` when the sample was simulated under a `[signal]`,
/// else the frequency-domain `seat_weighted_rms_ms2`; its VDV is `seat_vdv_m_s1_75` over the
/// design's record.
pub fn apply(ctx: &DesignContext, system: &SeatSystem<ParallelBody>, obj: &mut Objectives) {
    let Some(exposure) = &ctx.study.exposure else {
        return;
    };
    let own = own_input_seats(&ctx.study.exposure_inputs, system);
    let record_s = ctx
        .signal
        .as_ref()
        .or(ctx.setup.time_domain.as_ref().map(|td| &td.signal))
        .map(|s| s.duration_s());
    let seat = match record_s {
        Some(t) => SeatVibration::time_domain(obj.seat_weighted_rms_time_ms2, obj.seat_vdv_m_s1_75, t),
        None => SeatVibration::frequency_domain(obj.seat_weighted_rms_ms2),
    };
    let day = exposure.evaluate_with(&seat, &own);
    obj.a8_ms2 = day.a8_ms2.unwrap_or(f64::NAN);
    obj.daily_vdv_m_s1_75 = day.daily_vdv_m_s1_75.unwrap_or(f64::NAN);
}

/// The seat under each task's own floor input (`inputs`, in task order), in the frequency
/// domain: a_w = √(Σ_j q_j |T(f_j)|²) over the input's quadrature nodes, T the system's floor →
/// cushion-top transmissibility (on a suspension, with the suspension as the system holds it:
/// linearised under the study's own input). No VDV (a spectrum has no time record).
pub fn own_input_seats(inputs: &[Excitation], system: &SeatSystem<ParallelBody>) -> Vec<SeatVibration> {
    inputs
        .iter()
        .map(|ex| {
            let sum: f64 = ex
                .nodes_hz()
                .iter()
                .zip(ex.seat_weights())
                .map(|(&f, &q)| q * system.transmissibility(2.0 * std::f64::consts::PI * f).norm_sqr())
                .sum();
            SeatVibration::frequency_domain(sum.sqrt())
        })
        .collect()
}

/// Per design: how many samples have each quantity and how many are above each Directive value.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ExposureCounts {
    /// Samples with a finite A(8).
    pub a8_samples: u64,
    pub above_action_a8: u64,
    pub above_limit_a8: u64,
    /// Samples with a finite daily VDV.
    pub vdv_samples: u64,
    pub above_action_vdv: u64,
    pub above_limit_vdv: u64,
}

/// The four shares of a design, each in column order of the tables.
pub const SHARE_COLUMNS: [&str; 4] = [
    "share_above_action_a8",
    "share_above_limit_a8",
    "share_above_action_vdv",
    "share_above_limit_vdv",
];

impl ExposureCounts {
    /// Count one sample's objectives.
    pub fn count(&mut self, obj: &Objectives) {
        let day = DailyExposure::of(Some(obj.a8_ms2), Some(obj.daily_vdv_m_s1_75));
        if day.a8_ms2.is_some() {
            self.a8_samples += 1;
            self.above_action_a8 += u64::from(day.above_action_a8 == Some(true));
            self.above_limit_a8 += u64::from(day.above_limit_a8 == Some(true));
        }
        if day.daily_vdv_m_s1_75.is_some() {
            self.vdv_samples += 1;
            self.above_action_vdv += u64::from(day.above_action_vdv == Some(true));
            self.above_limit_vdv += u64::from(day.above_limit_vdv == Some(true));
        }
    }

    /// The shares above the A(8) action and limit values and the VDV action and limit values,
    /// among the samples that have the quantity ([`SHARE_COLUMNS`]'s order); NaN where none has it.
    pub fn shares(&self) -> [f64; 4] {
        let share = |n: u64, of: u64| if of == 0 { f64::NAN } else { n as f64 / of as f64 };
        [
            share(self.above_action_a8, self.a8_samples),
            share(self.above_limit_a8, self.a8_samples),
            share(self.above_action_vdv, self.vdv_samples),
            share(self.above_limit_vdv, self.vdv_samples),
        ]
    }
}

/// The daily exposure of an evaluate or simulate case, with why a quantity is missing.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseExposure {
    pub day: DailyExposure,
    /// Why A(8) or the daily VDV is `None` ([`missing_note`]).
    pub note: Option<String>,
}

impl CaseExposure {
    /// The day of `exposure` with the seat vibrating as `seat`; `time_domain`: whether `seat`
    /// comes from a time record.
    pub fn of(exposure: &Exposure, seat: &SeatVibration, time_domain: bool) -> Self {
        Self::with_own_inputs(exposure, seat, &[], time_domain)
    }

    /// [`CaseExposure::of`] with the seat under the tasks' own inputs ([`own_input_seats`]).
    pub fn with_own_inputs(
        exposure: &Exposure,
        seat: &SeatVibration,
        own: &[SeatVibration],
        time_domain: bool,
    ) -> Self {
        let day = exposure.evaluate_with(seat, own);
        let note = missing_note(&day, exposure, time_domain);
        Self { day, note }
    }

    /// The line for people: [`describe`], and the note when something is missing.
    pub fn describe(&self) -> String {
        match &self.note {
            Some(n) => format!("{} ({n})", describe(&self.day)),
            None => describe(&self.day),
        }
    }
}

/// Why a study without a `[signal]` has no daily VDV (a note beside its null values).
pub const NO_VDV_NOTE: &str = "daily VDV not computed: the study has no [signal], and a VDV needs a time record \
     (the frequency domain gives A(8) only)";

/// Why a day's A(8) or daily VDV is missing, for the note beside its null (`None` when both are
/// known). `time_domain`: whether the seat's vibration came from a time record.
pub fn missing_note(day: &DailyExposure, exposure: &Exposure, time_domain: bool) -> Option<String> {
    let mut why = Vec::new();
    if day.a8_ms2.is_none() {
        why.push("A(8) not computed: the seat has no a_w (no excitation, or its response failed)".to_owned());
    }
    if day.daily_vdv_m_s1_75.is_none() {
        let measured_without_vdv = exposure
            .tasks()
            .iter()
            .filter(|t| matches!(t.source, TaskSource::Measured { vdv: None, .. }))
            .map(|t| t.name.as_str())
            .collect::<Vec<_>>();
        let own_inputs = exposure
            .tasks()
            .iter()
            .filter(|t| matches!(t.source, TaskSource::OwnInput { .. }))
            .map(|t| t.name.as_str())
            .collect::<Vec<_>>();
        why.push(if !time_domain {
            NO_VDV_NOTE.to_owned()
        } else if !own_inputs.is_empty() {
            format!(
                "daily VDV not computed: task {} is the seat under a spectrum (frequency domain: a_w only)",
                own_inputs.join(", ")
            )
        } else if !measured_without_vdv.is_empty() {
            format!(
                "daily VDV not computed: task {} has no vdv_m_s1_75",
                measured_without_vdv.join(", ")
            )
        } else {
            "daily VDV not computed: the seat's VDV over the record is not finite".to_owned()
        });
    }
    (!why.is_empty()).then(|| why.join("; "))
}

/// The day for people: `6 h on the seat` or `drive 5 h (seat), forklift 1.5 h (a_w 0.9 m/s²)`.
pub fn describe_day(e: &Exposure) -> String {
    use crate::number::Short;
    e.tasks()
        .iter()
        .map(|t| match &t.source {
            TaskSource::Seat if e.tasks().len() == 1 => format!("{} h a day on the seat", Short(t.hours)),
            TaskSource::Seat => format!("{} {} h (seat)", t.name, Short(t.hours)),
            TaskSource::OwnInput { input } => format!("{} {} h (seat under {input})", t.name, Short(t.hours)),
            TaskSource::Measured { weighted_rms_ms2, vdv } => {
                let mut s = format!("{} {} h (a_w {} m/s²", t.name, Short(t.hours), Short(*weighted_rms_ms2));
                if let Some(v) = vdv {
                    s.push_str(&format!(
                        ", VDV {} m/s^1.75 over {} s",
                        Short(v.vdv_m_s1_75),
                        Short(v.period_s)
                    ));
                }
                s.push(')');
                s
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// A design's line in a population summary: median A(8) and the shares of its occupants above the
/// Directive's values (`None` when the study has no `[exposure]`, i.e. no sample has an A(8)).
pub fn design_line(d: &super::sample::DesignSummary) -> Option<String> {
    let c = &d.exposure;
    if c.a8_samples == 0 && c.vdv_samples == 0 {
        return None;
    }
    let [aa, al, va, vl] = d.exposure_shares();
    let mut s = format!(
        "A(8) p50 {:.3} m/s², above action {:.1} % / limit {:.1} % (of {} samples)",
        d.stats[super::objectives::Objective::A8].quantile(0.5),
        100.0 * aa,
        100.0 * al,
        c.a8_samples
    );
    if c.vdv_samples > 0 {
        s.push_str(&format!(
            "; daily VDV p50 {:.2} m/s^1.75, above action {:.1} % / limit {:.1} %",
            d.stats[super::objectives::Objective::DailyVdv].quantile(0.5),
            100.0 * va,
            100.0 * vl
        ));
    } else {
        s.push_str("; no daily VDV (no [signal])");
    }
    Some(s)
}

/// A line for people about a day's exposure: A(8) and the daily VDV against the Directive's
/// values (a missing one is said missing; [`missing_note`] says why).
pub fn describe(day: &DailyExposure) -> String {
    let verdict = |v: Option<f64>, action: f64, limit: f64| match v {
        Some(x) if x > limit => "above the limit value",
        Some(x) if x > action => "above the action value",
        Some(_) => "below the action value",
        None => "",
    };
    let mut s = match day.a8_ms2 {
        Some(a) => format!(
            "A(8) {a:.3} m/s² ({}; action {ACTION_VALUE_A8_MS2}, limit {LIMIT_VALUE_A8_MS2})",
            verdict(day.a8_ms2, ACTION_VALUE_A8_MS2, LIMIT_VALUE_A8_MS2)
        ),
        None => "A(8) not computed".to_owned(),
    };
    match day.daily_vdv_m_s1_75 {
        Some(v) => s.push_str(&format!(
            ", daily VDV {v:.2} m/s^1.75 ({}; action {ACTION_VALUE_VDV_M_S1_75}, limit {LIMIT_VALUE_VDV_M_S1_75})",
            verdict(day.daily_vdv_m_s1_75, ACTION_VALUE_VDV_M_S1_75, LIMIT_VALUE_VDV_M_S1_75)
        )),
        None => s.push_str(", daily VDV not computed"),
    }
    s
}

impl Checker<'_> {
    /// Check `[exposure]` for a study of `kind` (refused in identification studies by their own
    /// checker). `seat_has_vibration`: whether the study gives the seat an a_w at all (an
    /// `[excitation]` or a `[signal]`).
    pub(crate) fn exposure(
        &self,
        raw: &RawStudy,
        kind: KindName,
        seat_has_vibration: bool,
        time_domain: bool,
    ) -> Result<Option<(Exposure, Vec<Excitation>)>, StudyError> {
        let root = KeyPath::root();
        let at = root.key("exposure");
        let population = !matches!(kind, KindName::Evaluate | KindName::Simulate | KindName::SeatTest);
        self.exposure_uses(raw, population, time_domain)?;
        let Some(e) = &raw.exposure else {
            return Ok(None);
        };
        if !seat_has_vibration {
            let needs = match kind {
                KindName::Evaluate => "an [excitation] (the study's or a case's)",
                _ => "an [excitation] or a [signal]",
            };
            return Err(self.error(
                &at,
                format!("is the daily exposure to the seat's vibration, so the study needs {needs} to give its a_w"),
            ));
        }
        let (exposure, inputs) = self.exposure_table(e, &at)?;
        if kind == KindName::SeatTest
            && let Some(i) = e.task.iter().position(|t| t.excitation.is_some())
        {
            return Err(self.error(
                &at.key("task").index(i).key("excitation"),
                "has no meaning in a seat test: its persons sit on the seat under the test input only",
            ));
        }
        Ok(Some((exposure, inputs)))
    }

    /// The day's tasks, and the own floor inputs of the tasks that have one (in task order).
    fn exposure_table(&self, e: &RawExposure, at: &KeyPath) -> Result<(Exposure, Vec<Excitation>), StudyError> {
        let mut inputs = Vec::new();
        let hours_rule = |key: &KeyPath, h: f64| -> Result<f64, StudyError> {
            if !(h.is_finite() && h > 0.0) {
                return Err(self.error(key, format!("must be a number of hours > 0, got {h}")));
            }
            if h > HOURS_PER_DAY_MAX {
                let hint = if (60.0..=24.0 * 60.0).contains(&h) {
                    format!(" (minutes? {h} min = {:.3} h)", h / 60.0)
                } else if h > 24.0 * 60.0 {
                    format!(" (seconds? {h} s = {:.3} h)", h / 3600.0)
                } else {
                    String::new()
                };
                return Err(self.error(
                    key,
                    format!("is hours a day, at most {HOURS_PER_DAY_MAX}, got {h}{hint}"),
                ));
            }
            Ok(h)
        };
        let long_day = |key: &KeyPath, h: f64, what: &str| {
            if h > LONGEST_PLAUSIBLE_DAY_H {
                self.warn(
                    key,
                    format!(
                        "{what} {} h a day is more than {LONGEST_PLAUSIBLE_DAY_H} h: minutes or seconds meant? (8 h = 480 min = 28800 s)",
                        crate::number::Short(h)
                    ),
                );
            }
        };
        let tasks = match (e.hours_per_day, e.task.is_empty()) {
            (Some(_), false) => {
                return Err(self.error(
                    &at.key("hours_per_day"),
                    "give either hours_per_day (the seat's vibration alone) or [[exposure.task]] rows (each with its hours), not both",
                ));
            }
            (None, true) => {
                return Err(self.error(
                    &at.key("hours_per_day"),
                    "is required (hours a day on the seat), or give [[exposure.task]] rows",
                ));
            }
            (Some(h), true) => {
                let key = at.key("hours_per_day");
                let h = hours_rule(&key, h)?;
                long_day(&key, h, "hours_per_day =");
                vec![Task {
                    name: "seat".to_owned(),
                    hours: h,
                    source: TaskSource::Seat,
                }]
            }
            (None, false) => {
                let mut tasks: Vec<Task> = Vec::with_capacity(e.task.len());
                let mut total = 0.0;
                for (i, t) in e.task.iter().enumerate() {
                    let tk = at.key("task").index(i);
                    if t.signal.is_some() {
                        return Err(self.error(
                            &tk.key("signal"),
                            "a task's own time record is not simulated: give the task's floor input as a spectrum \
                             (excitation = { spectrum = ... }: the seat's a_w under it, in the frequency domain), or \
                             its measured weighted_rms_ms2 (and vdv_m_s1_75 with vdv_period_s)",
                        ));
                    }
                    let name = t.name.trim().to_owned();
                    if name.is_empty() {
                        return Err(self.error(&tk.key("name"), "must not be empty"));
                    }
                    if tasks.iter().any(|o| o.name == name) {
                        return Err(self.error(&tk.key("name"), format!("two tasks are named \"{name}\"")));
                    }
                    let hours = hours_rule(&tk.key("hours"), t.hours)?;
                    total += hours;
                    if total > HOURS_PER_DAY_MAX {
                        return Err(self.error(
                            &tk.key("hours"),
                            format!(
                                "the tasks' hours add up to {} h by this task, more than a day ({HOURS_PER_DAY_MAX} h)",
                                crate::number::Short(total)
                            ),
                        ));
                    }
                    let source = match (t.weighted_rms_ms2, t.vdv_m_s1_75, t.vdv_period_s) {
                        (None, None, None) if t.excitation.is_some() => {
                            let ex_at = tk.key("excitation");
                            let ex = self.excitation(t.excitation.as_ref().expect("given"), &ex_at)?;
                            let input = ex.label.clone();
                            inputs.push(ex);
                            TaskSource::OwnInput { input }
                        }
                        (None, None, None) => TaskSource::Seat,
                        _ if t.excitation.is_some() => {
                            return Err(self.error(
                                &tk.key("excitation"),
                                "a task is either the seat under its own input (excitation) or measured \
                                 (weighted_rms_ms2), not both",
                            ));
                        }
                        (None, _, _) => {
                            let key = if t.vdv_m_s1_75.is_some() {
                                "vdv_m_s1_75"
                            } else {
                                "vdv_period_s"
                            };
                            return Err(self.error(
                                &tk.key(key),
                                "belongs to a measured task, which needs its weighted_rms_ms2 (m/s²) too",
                            ));
                        }
                        (Some(a), vdv, period) => {
                            let weighted_rms_ms2 = self.non_negative(&tk.key("weighted_rms_ms2"), a)?;
                            let vdv = match (vdv, period) {
                                (None, None) => None,
                                (Some(v), Some(p)) => Some(MeasuredVdv {
                                    vdv_m_s1_75: self.non_negative(&tk.key("vdv_m_s1_75"), v)?,
                                    period_s: self.positive(&tk.key("vdv_period_s"), p)?,
                                }),
                                (Some(_), None) => {
                                    return Err(self.error(
                                        &tk.key("vdv_period_s"),
                                        "is required with vdv_m_s1_75: the period (s) the VDV was measured over",
                                    ));
                                }
                                (None, Some(_)) => {
                                    return Err(
                                        self.error(&tk.key("vdv_period_s"), "has no meaning without vdv_m_s1_75")
                                    );
                                }
                            };
                            TaskSource::Measured { weighted_rms_ms2, vdv }
                        }
                    };
                    tasks.push(Task { name, hours, source });
                }
                if !tasks.iter().any(|t| t.source == TaskSource::Seat) {
                    return Err(self.error(
                        &at.key("task"),
                        "needs at least one task on the seat (without weighted_rms_ms2): else the exposure does not depend on the seat",
                    ));
                }
                long_day(&at.key("task"), total, "the tasks' hours add up to");
                tasks
            }
        };
        let exposure = Exposure::with_tasks(tasks).map_err(|e| self.error(at, e.to_string()))?;
        Ok((exposure, inputs))
    }

    /// The keys that use the exposure (`[constraints] max_a8_ms2`, `max_daily_vdv_m_s1_75`,
    /// `[[objective]] quantity = "a8_ms2"`) need an `[exposure]`; the daily VDV a `[signal]` too.
    fn exposure_uses(&self, raw: &RawStudy, population: bool, time_domain: bool) -> Result<(), StudyError> {
        let root = KeyPath::root();
        let has = raw.exposure.is_some();
        if let Some(c) = &raw.constraints
            && population
        {
            let ck = root.key("constraints");
            for (key, set, vdv) in [
                ("max_a8_ms2", c.max_a8_ms2.is_some(), false),
                ("max_daily_vdv_m_s1_75", c.max_daily_vdv_m_s1_75.is_some(), true),
            ] {
                if set && !has {
                    return Err(self.error(
                        &ck.key(key),
                        "bounds the daily exposure, so the study needs an [exposure] table (hours_per_day)",
                    ));
                }
                if set && vdv && !time_domain {
                    return Err(self.error(
                        &ck.key(key),
                        "bounds the daily VDV, which is measured in time under a [signal], and the study has none",
                    ));
                }
            }
        }
        for (i, o) in raw.objective.iter().enumerate() {
            if !has
                && let Some(objective) = super::objectives::Objective::from_column(&o.quantity)
                && objective.is_exposure()
            {
                return Err(self.error(
                    &root.key("objective").index(i).key("quantity"),
                    format!(
                        "\"{}\" is a daily exposure, so the study needs an [exposure] table (hours_per_day)",
                        o.quantity
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_shares() {
        let mut c = ExposureCounts::default();
        for (a8, vdv) in [(0.4, f64::NAN), (0.6, 10.0), (1.2, 22.0), (f64::NAN, f64::NAN)] {
            let mut o = Objectives::NAN;
            o.a8_ms2 = a8;
            o.daily_vdv_m_s1_75 = vdv;
            c.count(&o);
        }
        // A(8) known for 3: above 0.5 → 0.6, 1.2 (2/3); above 1.15 → 1.2 (1/3). VDV known for
        // 2: above 9.1 → both (1); above 21 → 22 (1/2).
        assert_eq!(c.shares(), [2.0 / 3.0, 1.0 / 3.0, 1.0, 0.5]);
        assert!(ExposureCounts::default().shares().iter().all(|s| s.is_nan()));
    }
}
