//! What a study measures of every (design, occupant) sample, and the statistics it reports of them.
//!
//! [`Objectives`] holds one value per objective, by name; [`Objective`] names one of them (a
//! Pareto objective, a designs.parquet column group, a sensitivity output); [`PerObjective`] keeps
//! one `T` per objective (the streaming statistics of a design). All three, and the column list
//! [`OBJECTIVE_COLUMNS`], come from the single list in the `objectives!` invocation below: adding
//! an objective is one line there plus its computation in
//! [`crate::study::montecarlo::evaluate_occupant`]; the Parquet writers, the study checker and the
//! reports follow from the list.
//!
//! [`Statistic`] names a robust statistic over a population (mean, sd, min, max, p5, p50, p95),
//! computed from an [`ObjectiveStats`] sketch.

use crate::algo::stats::ObjectiveStats;
use serde::{Deserialize, Serialize};

macro_rules! objectives {
    ($( $(#[$doc:meta])* $field:ident => $variant:ident : $label:literal, )*) => {
        /// The objectives of one sample; NaN where not computed (no excitation, or the sample
        /// failed before that stage).
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        pub struct Objectives {
            $( $(#[$doc])* pub $field: f64, )*
        }

        /// One objective of [`Objectives`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        pub enum Objective {
            $( $(#[$doc])* $variant, )*
        }

        /// A results column for people, with its unit: an objective (`peak_apparent_mass_kg` → "peak
/// apparent mass (kg)"), an objective's statistic (`seat_value_p95` → "p95 SEAT"), a design
/// variable or the foam mass; other names are returned as they are.
pub fn column_label(column: &str) -> String {
    if let Some(o) = Objective::from_column(column) {
        return o.label().to_owned();
    }
    if let Some((base, stat)) = column.rsplit_once('_')
        && let (Some(o), Some(_)) = (Objective::from_column(base), Statistic::parse(stat))
    {
        return format!("{stat} {}", o.label());
    }
    match column {
        "foam_mass_kg" => "foam mass (kg)",
        "thickness_m" => "thickness (m)",
        "density_kg_per_m3" => "density (kg/m³)",
        "contact_area_m2" => "contact area (m²)",
        "plate_mass_kg" => "plate mass (kg)",
        "excitation_rms_ms2" => "excitation r.m.s. (m/s²)",
        "suspension_stiffness_n_per_m" => "suspension stiffness (N/m)",
        "suspension_damping_n_s_per_m" => "suspension damping (N·s/m)",
        "suspension_travel_m" => "suspension travel (m)",
        "feasible_share" => "feasible share",
        "clamped_share" => "clamped share",
        "share_above_action_a8" => "share above the A(8) action value",
        "share_above_limit_a8" => "share above the A(8) limit value",
        "share_above_action_vdv" => "share above the VDV action value",
        "share_above_limit_vdv" => "share above the VDV limit value",
        other => other,
    }
    .to_owned()
}

impl Objective {
            /// Every objective, in column order.
            pub const ALL: [Objective; OBJECTIVE_COUNT] = [$(Objective::$variant),*];

            /// The objective's column name (its field name in [`Objectives`], with the unit).
            pub fn column(self) -> &'static str {
                match self {
                    $(Objective::$variant => stringify!($field),)*
                }
            }

            /// The quantity and its unit for people: axis titles and table headers.
            pub fn label(self) -> &'static str {
                match self {
                    $(Objective::$variant => $label,)*
                }
            }
        }

        impl Objectives {
            /// Every objective NaN.
            pub const NAN: Objectives = Objectives { $( $field: f64::NAN, )* };

            /// The value of `objective`.
            pub fn get(&self, objective: Objective) -> f64 {
                match objective {
                    $(Objective::$variant => self.$field,)*
                }
            }

            /// The value of `objective`, to set.
            pub fn get_mut(&mut self, objective: Objective) -> &mut f64 {
                match objective {
                    $(Objective::$variant => &mut self.$field,)*
                }
            }
        }

        /// The column names of [`Objectives`], in column order.
        pub const OBJECTIVE_COLUMNS: [&str; OBJECTIVE_COUNT] = [$(stringify!($field)),*];
    };
}

/// How many objectives a sample has.
pub const OBJECTIVE_COUNT: usize = 18;

objectives! {
    /// Peak of |M(ω)| over the grid, refined by Brent's method, kg.
    peak_apparent_mass_kg => PeakApparentMass : "peak apparent mass (kg)",
    /// Frequency of that peak, Hz.
    peak_frequency_hz => PeakFrequency : "peak frequency (Hz)",
    /// Peak of |T(ω)| (plate to cushion top).
    peak_transmissibility => PeakTransmissibility : "peak transmissibility",
    /// Frequency of that peak, Hz.
    peak_transmissibility_frequency_hz => PeakTransmissibilityFrequency : "peak transmissibility frequency (Hz)",
    /// ISO 2631-1 weighted r.m.s. acceleration on the seat, m/s² (under an excitation).
    seat_weighted_rms_ms2 => SeatWeightedRms : "seat weighted r.m.s. (m/s²)",
    /// SEAT: seat over floor weighted r.m.s. (under an excitation).
    seat_value => SeatValue : "SEAT",
    /// Static deflection ε0·h of the cushion under the occupant, m.
    static_deflection_m => StaticDeflection : "static deflection (m)",
    /// ISO 2631-1 vibration dose value of the weighted seat acceleration under the study's
    /// `[signal]`, m/s^1.75 (time domain).
    seat_vdv_m_s1_75 => SeatVdv : "seat VDV (m/s^1.75)",
    /// Maximum transient vibration value (linear running r.m.s., τ = 1 s) on the seat, m/s²
    /// (time domain).
    seat_mtvv_ms2 => SeatMtvv : "seat MTVV (m/s²)",
    /// Crest factor of the weighted seat acceleration (time domain).
    seat_crest_factor => SeatCrestFactor : "seat crest factor",
    /// Largest cushion strain ε0 + ε under the signal (time domain).
    max_cushion_strain => MaxCushionStrain : "largest cushion strain",
    /// Time the occupant spends lifted off the cushion, s (time domain).
    lift_off_s => LiftOff : "time lifted off (s)",
    /// ISO 2631-1 weighted r.m.s. of the simulated seat acceleration under the study's `[signal]`,
    /// m/s² (time domain; `seat_weighted_rms_ms2` is the frequency domain's under `[excitation]`).
    seat_weighted_rms_time_ms2 => SeatWeightedRmsTime : "seat weighted r.m.s. in time (m/s²)",
    /// Daily exposure A(8) = √(Σ a_wi² T_i / 8 h) of `[exposure]`, m/s², k = 1 (vertical): the seat's
    /// a_w is the time-domain one (`seat_weighted_rms_time_ms2`) when the study has a `[signal]`,
    /// else the frequency-domain `seat_weighted_rms_ms2` under `[excitation]`.
    a8_ms2 => A8 : "daily exposure A(8) (m/s²)",
    /// Daily VDV (Σ VDV_i⁴)^¼ of `[exposure]`, the seat's VDV_t·(T/t)^¼ from the `[signal]`'s record
    /// of t seconds, m/s^1.75 (time domain).
    daily_vdv_m_s1_75 => DailyVdv : "daily VDV (m/s^1.75)",
    /// Entries onto either end stop of the `[suspension]` under the `[signal]` (time domain; a
    /// count, so p95 = 0 means at least 95 % of occupants never reach a stop).
    end_stop_impacts => EndStopImpacts : "end-stop impacts",
    /// Largest suspension travel |z| about the ride position under the `[signal]`, m (time domain).
    max_suspension_travel_m => MaxSuspensionTravel : "largest suspension travel (m)",
    /// Time the cushion spends bottomed out (strain at the static curve's last point), s (time
    /// domain).
    bottoming_s => Bottoming : "time bottomed out (s)",
}

impl Objective {
    /// Whether the objective comes from a simulation in time (needs a `[signal]`).
    pub fn is_time_domain(self) -> bool {
        matches!(
            self,
            Objective::SeatVdv
                | Objective::SeatMtvv
                | Objective::SeatCrestFactor
                | Objective::MaxCushionStrain
                | Objective::LiftOff
                | Objective::SeatWeightedRmsTime
                | Objective::DailyVdv
                | Objective::EndStopImpacts
                | Objective::MaxSuspensionTravel
                | Objective::Bottoming
        )
    }

    /// Whether the objective is the suspension's (needs a `[suspension]`).
    pub fn is_suspension(self) -> bool {
        matches!(self, Objective::EndStopImpacts | Objective::MaxSuspensionTravel)
    }

    /// Whether the objective is a daily exposure (needs an `[exposure]`).
    pub fn is_exposure(self) -> bool {
        matches!(self, Objective::A8 | Objective::DailyVdv)
    }

    /// The objectives a study without `[exposure]` or `[suspension]` measures: all but theirs, and but
    /// the time-domain ones when it has no `[signal]` (their columns are then left out of the
    /// tables rather than written as NaN).
    pub fn measured(time_domain: bool) -> impl Iterator<Item = Objective> {
        Objective::measured_in(Measured {
            time_domain,
            exposure: false,
            suspension: false,
        })
    }

    /// The objectives a study measures ([`Measured`]).
    pub fn measured_in(m: Measured) -> impl Iterator<Item = Objective> {
        Objective::ALL.into_iter().filter(move |o| m.has(*o))
    }

    /// The objective whose column is `name`.
    pub fn from_column(name: &str) -> Option<Objective> {
        Objective::ALL.into_iter().find(|o| o.column() == name)
    }

    /// Its position in column order.
    pub fn index(self) -> usize {
        self as usize
    }
}

impl Objectives {
    /// The values in column order.
    pub fn to_array(&self) -> [f64; OBJECTIVE_COUNT] {
        Objective::ALL.map(|o| self.get(o))
    }

    /// From values in column order.
    pub fn from_array(values: [f64; OBJECTIVE_COUNT]) -> Objectives {
        let mut out = Objectives::NAN;
        for (o, v) in Objective::ALL.into_iter().zip(values) {
            *out.get_mut(o) = v;
        }
        out
    }
}

/// Which families of objectives a population study measures: the time-domain ones under a
/// `[signal]`, the daily exposure ones with an `[exposure]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Measured {
    pub time_domain: bool,
    pub exposure: bool,
    /// The study has a `[suspension]` (its time-domain objectives have columns).
    pub suspension: bool,
}

impl Measured {
    /// What `study` measures (nothing of either family for a kind without a population).
    pub fn of(study: &crate::study::Study) -> Self {
        Self {
            time_domain: study.kind.population().is_some_and(|p| p.time_domain.is_some()),
            exposure: study.exposure.is_some(),
            suspension: study.suspension.is_some(),
        }
    }

    /// Whether `objective` has a column. The time-domain a_w is only written beside the exposure
    /// it feeds (studies without `[exposure]` keep the columns they had before it existed).
    pub fn has(self, objective: Objective) -> bool {
        match objective {
            Objective::SeatWeightedRmsTime | Objective::DailyVdv => self.time_domain && self.exposure,
            Objective::A8 => self.exposure,
            o if o.is_suspension() => self.time_domain && self.suspension,
            o => self.time_domain || !o.is_time_domain(),
        }
    }
}

/// One `T` per objective, indexed by [`Objective`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerObjective<T>([T; OBJECTIVE_COUNT]);

impl<T> PerObjective<T> {
    /// `T` for every objective from `f`.
    pub fn from_fn(f: impl FnMut(Objective) -> T) -> Self {
        PerObjective(Objective::ALL.map(f))
    }

    /// (objective, value) in column order.
    pub fn iter(&self) -> impl Iterator<Item = (Objective, &T)> {
        Objective::ALL.into_iter().zip(self.0.iter())
    }

    /// (objective, value) in column order, to change.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = (Objective, &mut T)> {
        Objective::ALL.into_iter().zip(self.0.iter_mut())
    }
}

impl<T: Default> Default for PerObjective<T> {
    fn default() -> Self {
        Self::from_fn(|_| T::default())
    }
}

impl<T> std::ops::Index<Objective> for PerObjective<T> {
    type Output = T;
    fn index(&self, o: Objective) -> &T {
        &self.0[o.index()]
    }
}

impl<T> std::ops::IndexMut<Objective> for PerObjective<T> {
    fn index_mut(&mut self, o: Objective) -> &mut T {
        &mut self.0[o.index()]
    }
}

/// A robust statistic of an objective over a population.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Statistic {
    Mean,
    /// Sample standard deviation (n − 1).
    Sd,
    /// 5th percentile.
    P5,
    /// Median.
    P50,
    /// 95th percentile.
    P95,
    Max,
    Min,
    /// Share of the samples above zero (e.g. of occupants with an end-stop impact).
    SharePositive,
}

impl Statistic {
    /// Every statistic, in the order study files and messages list them.
    pub const ALL: [Statistic; 8] = [
        Statistic::Mean,
        Statistic::Sd,
        Statistic::P5,
        Statistic::P50,
        Statistic::P95,
        Statistic::Max,
        Statistic::Min,
        Statistic::SharePositive,
    ];

    /// The statistics of every objective in `designs.parquet`, in column order.
    pub const DESIGN_COLUMNS: [Statistic; 6] = [
        Statistic::Mean,
        Statistic::Sd,
        Statistic::P5,
        Statistic::P50,
        Statistic::P95,
        Statistic::Max,
    ];

    /// The name used in study files and as a column suffix (`peak_apparent_mass_kg_p95`).
    pub fn as_str(self) -> &'static str {
        match self {
            Statistic::Mean => "mean",
            Statistic::Sd => "sd",
            Statistic::P5 => "p5",
            Statistic::P50 => "p50",
            Statistic::P95 => "p95",
            Statistic::Max => "max",
            Statistic::Min => "min",
            Statistic::SharePositive => "share_positive",
        }
    }

    /// The statistic named `name` in a study file.
    pub fn parse(name: &str) -> Option<Statistic> {
        Statistic::ALL.into_iter().find(|s| s.as_str() == name)
    }

    /// Its value for a streaming summary (NaN for an empty one).
    pub fn of(self, s: &ObjectiveStats) -> f64 {
        match self {
            Statistic::Mean => s.mean(),
            Statistic::Sd => s.sd(),
            Statistic::Min => s.min(),
            Statistic::Max => s.max(),
            Statistic::P5 => s.quantile(0.05),
            Statistic::P50 => s.quantile(0.5),
            Statistic::P95 => s.quantile(0.95),
            Statistic::SharePositive => s.share_positive(),
        }
    }
}

impl std::fmt::Display for Statistic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_fields_and_variants_agree() {
        assert_eq!(OBJECTIVE_COLUMNS.len(), Objective::ALL.len());
        for (k, o) in Objective::ALL.into_iter().enumerate() {
            assert_eq!(o.index(), k);
            assert_eq!(o.column(), OBJECTIVE_COLUMNS[k]);
            assert_eq!(Objective::from_column(o.column()), Some(o));
        }
        let mut v = Objectives::NAN;
        *v.get_mut(Objective::SeatValue) = 0.75;
        assert_eq!(v.seat_value, 0.75);
        assert_eq!(v.to_array()[Objective::SeatValue.index()], 0.75);
        assert_eq!(Objectives::from_array(v.to_array()).seat_value, 0.75);
        assert_eq!(Objective::from_column("nonsense"), None);
    }

    #[test]
    fn statistics_parse_and_evaluate() {
        for s in Statistic::ALL {
            assert_eq!(Statistic::parse(s.as_str()), Some(s));
        }
        assert_eq!(Statistic::parse("median"), None);
        let mut stats = ObjectiveStats::default();
        for v in [1.0, 2.0, 3.0, 4.0] {
            stats.push(v);
        }
        assert_eq!(Statistic::Mean.of(&stats), 2.5);
        assert_eq!(Statistic::Min.of(&stats), 1.0);
        assert_eq!(Statistic::Max.of(&stats), 4.0);
        // Sample sd of 1..4: sqrt(5/3).
        assert!((Statistic::Sd.of(&stats) - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }
}

#[cfg(test)]
mod label_tests {
    use super::*;

    #[test]
    fn columns_read_as_quantities_with_units() {
        assert_eq!(column_label("peak_apparent_mass_kg"), "peak apparent mass (kg)");
        assert_eq!(column_label("peak_apparent_mass_kg_p95"), "p95 peak apparent mass (kg)");
        assert_eq!(column_label("seat_value_mean"), "mean SEAT");
        assert_eq!(column_label("seat_vdv_m_s1_75_p95"), "p95 seat VDV (m/s^1.75)");
        assert_eq!(column_label("foam_mass_kg"), "foam mass (kg)");
        assert_eq!(column_label("something_else"), "something_else");
        for o in Objective::ALL {
            assert!(!o.label().contains('_'), "{}: {}", o.column(), o.label());
        }
    }
}
