//! Daily vibration exposure: A(8) and the daily VDV of ISO 2631-1:1997, compared with the
//! whole-body exposure action and limit values of Directive 2002/44/EC.
//!
//! # What is computed (SI units: m/s², m/s^1.75; durations in hours or seconds as named)
//!
//! ```text
//!     A(8)      = k · a_w · √(T / T0)                      one task, T0 = 8 h          [m/s²]
//!     A(8)      = √( Σ (k · a_wi)² · T_i / T0 )            several tasks i             [m/s²]
//!     VDV_day   = VDV_t · (T / t)^¼                        from a period t measured    [m/s^1.75]
//!     VDV_day   = ( Σ VDV_day,i⁴ )^¼                       several tasks i             [m/s^1.75]
//! ```
//!
//! - a_w: frequency-weighted r.m.s. acceleration of the seat (ISO 2631-1 §6.1, Formula 1), in the
//!   direction of the model: vertical (z), where the axis factor k = 1.0 ([`VERTICAL_AXIS_FACTOR`];
//!   k = 1.4 for x and y, ISO 2631-1 §7.2.3 and Directive 2002/44/EC Annex B.1 — not used here,
//!   this model has no horizontal axis).
//! - T: the daily exposure duration of the task, T0 = 8 h the reference duration
//!   ([`REFERENCE_DURATION_H`]).
//! - VDV_t: the vibration dose value (§6.3.2, Formula 5) over a measured period t; VDV grows with
//!   the fourth root of time when the vibration is stationary (§6.3.2: "the vibration dose value
//!   for the total exposure ... is the fourth root of the sum of the fourth powers").
//!
//! Source of the formulae: ISO 2631-1:1997 §6.3.2 (VDV over several periods) and Annex B (health
//! guidance caution zones), Directive 2002/44/EC of the European Parliament and of the Council of
//! 25 June 2002, Annex B (whole-body vibration: A(8) = k·a_w·√(T/T0), the axis factors); the
//! Directive's Article 3(2) gives the whole-body values:
//!
//! | value                   | A(8)              | VDV                    |
//! |-------------------------|-------------------|------------------------|
//! | daily exposure action   | 0.5 m/s²          | 9.1 m/s^1.75           |
//! | daily exposure limit    | 1.15 m/s²         | 21 m/s^1.75            |
//!
//! A member state chooses A(8) or VDV; both are reported here, each against its own pair of values.
//!
//! Example: 0.8 m/s² for 4 h a day is A(8) = 0.8·√(4/8) = 0.566 m/s², above the action value.
//!
//! ```
//! use seatopt::iso2631::exposure::{Exposure, SeatVibration};
//!
//! let day = Exposure::hours_per_day(4.0)?.evaluate(&SeatVibration::frequency_domain(0.8));
//! assert!((day.a8_ms2.unwrap() - 0.5657).abs() < 1e-4);
//! assert_eq!(day.above_action_a8, Some(true));
//! assert_eq!(day.above_limit_a8, Some(false));
//! assert_eq!(day.daily_vdv_m_s1_75, None); // the frequency domain has no VDV
//! # Ok::<(), seatopt::iso2631::IsoError>(())
//! ```

use super::{IsoError, Result};

/// T0: the reference duration of A(8), h.
pub const REFERENCE_DURATION_H: f64 = 8.0;
/// k for the vertical (z) axis, the only axis of this model (ISO 2631-1 §7.2.3; Directive
/// 2002/44/EC Annex B.1).
pub const VERTICAL_AXIS_FACTOR: f64 = 1.0;
/// Directive 2002/44/EC Art. 3(2)(b): whole-body daily exposure action value, A(8), m/s².
pub const ACTION_VALUE_A8_MS2: f64 = 0.5;
/// Directive 2002/44/EC Art. 3(2)(a): whole-body daily exposure limit value, A(8), m/s².
pub const LIMIT_VALUE_A8_MS2: f64 = 1.15;
/// Directive 2002/44/EC Art. 3(2)(b): whole-body daily exposure action value as a VDV,
/// m/s^1.75.
pub const ACTION_VALUE_VDV_M_S1_75: f64 = 9.1;
/// Directive 2002/44/EC Art. 3(2)(a): whole-body daily exposure limit value as a VDV, m/s^1.75.
pub const LIMIT_VALUE_VDV_M_S1_75: f64 = 21.0;
/// A day, h: the sum of the tasks' hours may not exceed it.
pub const HOURS_PER_DAY_MAX: f64 = 24.0;

/// A(8) of one task: k·a_w·√(T/8 h), k = 1.0 (vertical), m/s².
pub fn a8_ms2(weighted_rms_ms2: f64, hours: f64) -> f64 {
    VERTICAL_AXIS_FACTOR * weighted_rms_ms2 * (hours / REFERENCE_DURATION_H).sqrt()
}

/// A(8) of several tasks (a_wi in m/s², T_i in h): √(Σ (k·a_wi)² T_i / 8 h), m/s².
pub fn a8_of_tasks_ms2(tasks: &[(f64, f64)]) -> f64 {
    let sum: f64 = tasks
        .iter()
        .map(|&(a, hours)| (VERTICAL_AXIS_FACTOR * a).powi(2) * hours)
        .sum();
    (sum / REFERENCE_DURATION_H).sqrt()
}

/// The daily VDV of a task lasting `hours`, from the VDV measured over `measured_s` seconds:
/// VDV_t·(T/t)^¼, m/s^1.75.
pub fn daily_vdv_m_s1_75(vdv_m_s1_75: f64, measured_s: f64, hours: f64) -> f64 {
    vdv_m_s1_75 * (hours * 3600.0 / measured_s).powf(0.25)
}

/// The daily VDV of several tasks from their daily VDVs: (Σ VDV_i⁴)^¼, m/s^1.75.
pub fn daily_vdv_of_tasks_m_s1_75(vdvs: &[f64]) -> f64 {
    vdvs.iter().map(|v| v.powi(4)).sum::<f64>().powf(0.25)
}

/// What drives a task.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskSource {
    /// The seat's own vibration, as the study computes it (its excitation or signal).
    Seat,
    /// The seat under the task's own floor input (`[[exposure.task]] excitation`), its a_w
    /// computed by the study in the frequency domain (no VDV); `input` describes the input.
    OwnInput { input: String },
    /// A measured weighted r.m.s. (m/s²) and, optionally, a VDV (m/s^1.75) over a measured
    /// period (s).
    Measured {
        weighted_rms_ms2: f64,
        vdv: Option<MeasuredVdv>,
    },
}

/// A VDV measured over a period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredVdv {
    pub vdv_m_s1_75: f64,
    pub period_s: f64,
}

/// One task of a working day.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    pub name: String,
    /// Daily duration of the task, h (> 0).
    pub hours: f64,
    pub source: TaskSource,
}

/// A working day's vibration exposure: the tasks, at least one of them on the seat.
#[derive(Debug, Clone, PartialEq)]
pub struct Exposure {
    tasks: Vec<Task>,
}

/// The seat's vibration as measured by the study: its weighted r.m.s. and, in the time domain,
/// its VDV over the record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeatVibration {
    /// a_w of the seat, m/s² (NaN when unknown).
    pub weighted_rms_ms2: f64,
    /// The VDV of the seat over the record (`None` in the frequency domain).
    pub vdv: Option<MeasuredVdv>,
}

impl SeatVibration {
    /// A frequency-domain a_w (no VDV).
    pub fn frequency_domain(weighted_rms_ms2: f64) -> Self {
        Self {
            weighted_rms_ms2,
            vdv: None,
        }
    }

    /// A time-domain a_w and the VDV of a record lasting `record_s` seconds.
    pub fn time_domain(weighted_rms_ms2: f64, vdv_m_s1_75: f64, record_s: f64) -> Self {
        Self {
            weighted_rms_ms2,
            vdv: Some(MeasuredVdv {
                vdv_m_s1_75,
                period_s: record_s,
            }),
        }
    }
}

/// The daily exposure of a seat, with the Directive's four comparisons (`None` where the quantity
/// is not known).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DailyExposure {
    /// A(8), m/s².
    pub a8_ms2: Option<f64>,
    /// Daily VDV, m/s^1.75.
    pub daily_vdv_m_s1_75: Option<f64>,
    /// A(8) > [`ACTION_VALUE_A8_MS2`].
    pub above_action_a8: Option<bool>,
    /// A(8) > [`LIMIT_VALUE_A8_MS2`].
    pub above_limit_a8: Option<bool>,
    /// Daily VDV > [`ACTION_VALUE_VDV_M_S1_75`].
    pub above_action_vdv: Option<bool>,
    /// Daily VDV > [`LIMIT_VALUE_VDV_M_S1_75`].
    pub above_limit_vdv: Option<bool>,
}

impl DailyExposure {
    /// The comparisons of a given A(8) and daily VDV (non-finite values are unknown).
    pub fn of(a8_ms2: Option<f64>, daily_vdv_m_s1_75: Option<f64>) -> Self {
        let a8 = a8_ms2.filter(|v| v.is_finite());
        let vdv = daily_vdv_m_s1_75.filter(|v| v.is_finite());
        Self {
            a8_ms2: a8,
            daily_vdv_m_s1_75: vdv,
            above_action_a8: a8.map(|v| v > ACTION_VALUE_A8_MS2),
            above_limit_a8: a8.map(|v| v > LIMIT_VALUE_A8_MS2),
            above_action_vdv: vdv.map(|v| v > ACTION_VALUE_VDV_M_S1_75),
            above_limit_vdv: vdv.map(|v| v > LIMIT_VALUE_VDV_M_S1_75),
        }
    }
}

fn check_hours(hours: f64) -> Result<f64> {
    if hours.is_finite() && hours > 0.0 && hours <= HOURS_PER_DAY_MAX {
        Ok(hours)
    } else {
        Err(IsoError::InvalidExposureHours { hours })
    }
}

impl Exposure {
    /// The seat's vibration for `hours` a day (0 < hours ≤ 24).
    pub fn hours_per_day(hours: f64) -> Result<Self> {
        Self::with_tasks(vec![Task {
            name: "seat".to_owned(),
            hours,
            source: TaskSource::Seat,
        }])
    }

    /// A day of several tasks: each lasts 0 < hours ≤ 24, together at most 24 h, at least one on
    /// the seat; a measured a_w ≥ 0, a measured VDV ≥ 0 over a period > 0.
    pub fn with_tasks(tasks: Vec<Task>) -> Result<Self> {
        let mut total = 0.0;
        for t in &tasks {
            total += check_hours(t.hours)?;
            if let TaskSource::Measured { weighted_rms_ms2, vdv } = &t.source {
                if !(weighted_rms_ms2.is_finite() && *weighted_rms_ms2 >= 0.0) {
                    return Err(IsoError::InvalidAcceleration {
                        weighted_rms_m_per_s2: *weighted_rms_ms2,
                    });
                }
                if let Some(v) = vdv {
                    if !(v.vdv_m_s1_75.is_finite() && v.vdv_m_s1_75 >= 0.0) {
                        return Err(IsoError::InvalidVdv {
                            vdv_m_s1_75: v.vdv_m_s1_75,
                        });
                    }
                    if !(v.period_s.is_finite() && v.period_s > 0.0) {
                        return Err(IsoError::InvalidDuration { duration_s: v.period_s });
                    }
                }
            }
        }
        if total > HOURS_PER_DAY_MAX {
            return Err(IsoError::ExposureDayTooLong { hours: total });
        }
        if !tasks.iter().any(|t| t.source == TaskSource::Seat) {
            return Err(IsoError::NoSeatTask);
        }
        Ok(Self { tasks })
    }

    /// The tasks, in order.
    pub fn tasks(&self) -> &[Task] {
        &self.tasks
    }

    /// Hours of vibration a day, the sum over the tasks.
    pub fn total_hours(&self) -> f64 {
        self.tasks.iter().map(|t| t.hours).sum()
    }

    /// Hours a day on the seat (the tasks driven by the seat's own vibration).
    pub fn seat_hours(&self) -> f64 {
        self.tasks
            .iter()
            .filter(|t| t.source == TaskSource::Seat)
            .map(|t| t.hours)
            .sum()
    }

    /// A(8) and the daily VDV of the day with the seat vibrating as `seat` in its tasks. A(8) is
    /// unknown when the seat's a_w is; the daily VDV when the seat's or a measured task's VDV is.
    pub fn evaluate(&self, seat: &SeatVibration) -> DailyExposure {
        self.evaluate_with(seat, &[])
    }

    /// [`Exposure::evaluate`] with `own_inputs[k]` the seat under the k-th task that has its own
    /// input ([`TaskSource::OwnInput`], in task order; a_w unknown where missing).
    pub fn evaluate_with(&self, seat: &SeatVibration, own_inputs: &[SeatVibration]) -> DailyExposure {
        let mut a8_terms = Vec::with_capacity(self.tasks.len());
        let mut vdvs = Vec::with_capacity(self.tasks.len());
        let mut vdv_known = true;
        let mut own = own_inputs.iter();
        for t in &self.tasks {
            let (a_w, vdv) = match &t.source {
                TaskSource::Seat => (seat.weighted_rms_ms2, seat.vdv),
                TaskSource::OwnInput { .. } => own.next().map_or((f64::NAN, None), |s| (s.weighted_rms_ms2, s.vdv)),
                TaskSource::Measured { weighted_rms_ms2, vdv } => (*weighted_rms_ms2, *vdv),
            };
            a8_terms.push((a_w, t.hours));
            match vdv {
                Some(v) => vdvs.push(daily_vdv_m_s1_75(v.vdv_m_s1_75, v.period_s, t.hours)),
                None => vdv_known = false,
            }
        }
        let a8 = a8_of_tasks_ms2(&a8_terms);
        let vdv = vdv_known.then(|| daily_vdv_of_tasks_m_s1_75(&vdvs));
        DailyExposure::of(Some(a8), vdv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn one_task_a8_by_hand() {
        // 0.8 m/s² for 4 h: 0.8 · √(4/8) = 0.8 · 0.707107 = 0.565685 m/s².
        assert_relative_eq!(a8_ms2(0.8, 4.0), 0.565_685_424_949_238, epsilon = 1e-12);
        // 8 h: A(8) = a_w.
        assert_relative_eq!(a8_ms2(0.37, 8.0), 0.37, epsilon = 1e-15);
        // 1.15 m/s² reached by 0.5 m/s² after 8·(1.15/0.5)² = 42.32 h: never in a day.
        assert!(a8_ms2(0.5, 24.0) < LIMIT_VALUE_A8_MS2);
    }

    #[test]
    fn several_tasks_a8_by_hand() {
        // 1.0 m/s² for 2 h and 0.5 m/s² for 6 h: √((1·2 + 0.25·6)/8) = √(3.5/8) = √0.4375
        // = 0.661438 m/s².
        assert_relative_eq!(
            a8_of_tasks_ms2(&[(1.0, 2.0), (0.5, 6.0)]),
            0.661_437_827_766_148,
            epsilon = 1e-12
        );
    }

    #[test]
    fn daily_vdv_by_hand() {
        // VDV 5 m/s^1.75 over 60 s, 8 h a day: T/t = 28800/60 = 480, 480^¼ = 4.680695,
        // 5 · 4.680695 = 23.403 m/s^1.75 (above the limit value 21).
        let v = daily_vdv_m_s1_75(5.0, 60.0, 8.0);
        assert_relative_eq!(v, 23.403_473_193_207_4, epsilon = 1e-9);
        // Two tasks of daily VDV 10 and 20: (10⁴ + 20⁴)^¼ = (10000 + 160000)^¼ = 170000^¼
        // = 20.305 m/s^1.75.
        assert_relative_eq!(
            daily_vdv_of_tasks_m_s1_75(&[10.0, 20.0]),
            170_000f64.powf(0.25),
            epsilon = 1e-12
        );
        assert_relative_eq!(daily_vdv_of_tasks_m_s1_75(&[10.0, 20.0]), 20.305_431, epsilon = 1e-6);
    }

    #[test]
    fn directive_values_and_comparisons() {
        assert_eq!(ACTION_VALUE_A8_MS2, 0.5);
        assert_eq!(LIMIT_VALUE_A8_MS2, 1.15);
        assert_eq!(ACTION_VALUE_VDV_M_S1_75, 9.1);
        assert_eq!(LIMIT_VALUE_VDV_M_S1_75, 21.0);
        // VDV 5 over 60 s for 8 h = 23.4: above both VDV values. a_w 0.9 for 8 h = 0.9: above
        // the action value only.
        let day = Exposure::hours_per_day(8.0)
            .unwrap()
            .evaluate(&SeatVibration::time_domain(0.9, 5.0, 60.0));
        assert_relative_eq!(day.a8_ms2.unwrap(), 0.9, epsilon = 1e-15);
        assert_eq!(day.above_action_a8, Some(true));
        assert_eq!(day.above_limit_a8, Some(false));
        assert_relative_eq!(day.daily_vdv_m_s1_75.unwrap(), 23.403_473_193, epsilon = 1e-8);
        assert_eq!(day.above_action_vdv, Some(true));
        assert_eq!(day.above_limit_vdv, Some(true));
        // Exactly at a value is not above it.
        let at = DailyExposure::of(Some(0.5), Some(21.0));
        assert_eq!((at.above_action_a8, at.above_limit_vdv), (Some(false), Some(false)));
        // Unknown quantities give unknown comparisons.
        let none = DailyExposure::of(Some(f64::NAN), None);
        assert_eq!(none.a8_ms2, None);
        assert_eq!(none.above_action_a8, None);
        assert_eq!(none.above_limit_vdv, None);
    }

    #[test]
    fn a_day_of_seat_and_measured_tasks() {
        // Seat a_w 0.6 m/s² for 3 h (VDV 4 over 100 s), a forklift measured at 1.2 m/s² for 1 h
        // with VDV 8 over 600 s.
        // A(8) = √((0.36·3 + 1.44·1)/8) = √(2.52/8) = √0.315 = 0.561249 m/s².
        // VDV: seat 4·(10800/100)^¼ = 4·108^¼ = 4·3.223710 = 12.894839; forklift
        // 8·(3600/600)^¼ = 8·6^¼ = 8·1.565085 = 12.520678; (12.894839⁴ + 12.520678⁴)^¼
        // = (4⁴·108 + 8⁴·6)^¼ = (27648 + 24576)^¼ = 52224^¼ = 15.117 m/s^1.75.
        let day = Exposure::with_tasks(vec![
            Task {
                name: "drive".into(),
                hours: 3.0,
                source: TaskSource::Seat,
            },
            Task {
                name: "forklift".into(),
                hours: 1.0,
                source: TaskSource::Measured {
                    weighted_rms_ms2: 1.2,
                    vdv: Some(MeasuredVdv {
                        vdv_m_s1_75: 8.0,
                        period_s: 600.0,
                    }),
                },
            },
        ])
        .unwrap();
        assert_eq!(day.total_hours(), 4.0);
        assert_eq!(day.seat_hours(), 3.0);
        let r = day.evaluate(&SeatVibration::time_domain(0.6, 4.0, 100.0));
        assert_relative_eq!(r.a8_ms2.unwrap(), 0.315f64.sqrt(), epsilon = 1e-12);
        let seat = 4.0 * 108f64.powf(0.25);
        let fork = 8.0 * 6f64.powf(0.25);
        assert_relative_eq!(
            r.daily_vdv_m_s1_75.unwrap(),
            (seat.powi(4) + fork.powi(4)).powf(0.25),
            epsilon = 1e-12
        );
        assert_relative_eq!(r.daily_vdv_m_s1_75.unwrap(), 15.117, epsilon = 1e-3);
        // In the frequency domain the seat has no VDV: the day has none either.
        let f = day.evaluate(&SeatVibration::frequency_domain(0.6));
        assert_eq!(f.daily_vdv_m_s1_75, None);
        assert_relative_eq!(f.a8_ms2.unwrap(), 0.315f64.sqrt(), epsilon = 1e-12);
    }

    #[test]
    fn bad_days_are_refused() {
        assert!(matches!(
            Exposure::hours_per_day(0.0),
            Err(IsoError::InvalidExposureHours { .. })
        ));
        assert!(matches!(
            Exposure::hours_per_day(480.0),
            Err(IsoError::InvalidExposureHours { .. })
        ));
        let task = |hours, source| Task {
            name: "t".into(),
            hours,
            source,
        };
        assert!(matches!(
            Exposure::with_tasks(vec![task(16.0, TaskSource::Seat), task(9.0, TaskSource::Seat)]),
            Err(IsoError::ExposureDayTooLong { .. })
        ));
        let measured = TaskSource::Measured {
            weighted_rms_ms2: 0.5,
            vdv: None,
        };
        assert!(matches!(
            Exposure::with_tasks(vec![task(2.0, measured)]),
            Err(IsoError::NoSeatTask)
        ));
    }
}
