//! `[design]`: the design space of a seat and the designs a study evaluates.
//!
//! Design variables (each a number = fixed, a list of values, or `{ min, max, levels }`):
//! `thickness_m`, `density_kg_per_m3` (scales every foam modulus by (ρ/ρref)^n, so it moves both
//! the pre-strain and the dynamic stiffness), `contact_area_m2`, `plate_mass_kg`, and the operating
//! condition `excitation_rms_ms2` (the study's excitation rescaled to that unweighted r.m.s.).
//! Variables not named come from `[seat]` (and the foam's reference density).
//!
//! **The foam** is a categorical variable: `foam = ["foams/pu40.toml", "foams/hr55.toml"]` (the
//! files resolved by [`super::include`]) gives the designs a choice of foams ([`FoamChoices`]);
//! each design names its foam ([`DesignFoam`]) and, unless `[design]` or `[seat]` gives a
//! density, takes that foam's reference density. The factorial varies the foam slowest, LHS
//! strata it like a range, a `[[design.point]]` names its own.
//!
//! Designs of experiments (`doe`):
//! - `"factorial"` (default): every combination of the variables' levels (a list's values, or
//!   `levels` points evenly spaced over [min, max], default 3), in the order thickness, density,
//!   contact area, plate mass, excitation, the last varying fastest;
//! - `"lhs"`: `samples` designs on a Latin hypercube over the ranges (each range cut into
//!   `samples` equal strata, one design per stratum per variable, strata paired by seeded random
//!   permutations, a uniform point inside each stratum; McKay, Beckman & Conover 1979);
//! - `"list"`: the `[[design.point]]` tables, in file order.
//!
//! **Every design variable reaches every family of objectives** (frequency domain: peak |M| and
//! T, a_wS and SEAT under the `[excitation]`; time domain: the metrics of the `[signal]`):
//! thickness, density and contact area through the cushion and its operating point,
//! `excitation_rms_ms2` by rescaling both the `[excitation]` and the `[signal]`. The one that
//! cannot is refused at load (`Checker::design_reaches_every_objective`): the plate mass under a
//! `[signal]`, since in time the plate moves with the floor (the signal is the plate's motion), so
//! no time-domain objective depends on it.

use super::spec::{RawDesign, RawRange, RawVariable};
use super::{Checker, KeyPath, StudyError};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A design variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DesignVariable {
    /// Cushion thickness h, m.
    Thickness,
    /// Foam density ρ, kg/m³ (scales every modulus by (ρ/ρref)^n).
    Density,
    /// Contact area S, m².
    ContactArea,
    /// Seat-plate mass ms, kg.
    PlateMass,
    /// Unweighted floor r.m.s. the excitation is rescaled to, m/s² (an operating condition).
    ExcitationRms,
    /// Suspension spring stiffness k_s, N/m (needs a `[suspension]`).
    SuspensionStiffness,
    /// Suspension viscous damping c_s, N·s/m (needs a `[suspension]`).
    SuspensionDamping,
    /// Suspension total stroke, m (needs a `[suspension]`).
    SuspensionTravel,
}

impl DesignVariable {
    /// Every variable, in column order.
    pub const ALL: [DesignVariable; 8] = [
        DesignVariable::Thickness,
        DesignVariable::Density,
        DesignVariable::ContactArea,
        DesignVariable::PlateMass,
        DesignVariable::ExcitationRms,
        DesignVariable::SuspensionStiffness,
        DesignVariable::SuspensionDamping,
        DesignVariable::SuspensionTravel,
    ];

    /// Whether it is a variable of the `[suspension]` (a column only in studies that have one).
    pub const fn is_suspension(self) -> bool {
        matches!(
            self,
            DesignVariable::SuspensionStiffness | DesignVariable::SuspensionDamping | DesignVariable::SuspensionTravel
        )
    }

    /// The variables that are columns of a study's tables: the suspension's only when the study
    /// has a `[suspension]`, so that tables of studies without one keep their columns.
    pub fn columns(has_suspension: bool) -> impl Iterator<Item = DesignVariable> {
        DesignVariable::ALL
            .into_iter()
            .filter(move |v| has_suspension || !v.is_suspension())
    }

    /// Its key in `[design]` and `[seat]`, and its column name.
    pub const fn column(self) -> &'static str {
        match self {
            DesignVariable::Thickness => "thickness_m",
            DesignVariable::Density => "density_kg_per_m3",
            DesignVariable::ContactArea => "contact_area_m2",
            DesignVariable::PlateMass => "plate_mass_kg",
            DesignVariable::ExcitationRms => "excitation_rms_ms2",
            DesignVariable::SuspensionStiffness => "suspension_stiffness_n_per_m",
            DesignVariable::SuspensionDamping => "suspension_damping_n_s_per_m",
            DesignVariable::SuspensionTravel => "suspension_travel_m",
        }
    }
}

/// The variables of a design, in column order.
pub const VARIABLES: [&str; 8] = [
    DesignVariable::Thickness.column(),
    DesignVariable::Density.column(),
    DesignVariable::ContactArea.column(),
    DesignVariable::PlateMass.column(),
    DesignVariable::ExcitationRms.column(),
    DesignVariable::SuspensionStiffness.column(),
    DesignVariable::SuspensionDamping.column(),
    DesignVariable::SuspensionTravel.column(),
];

/// One `T` per design variable, by name.
#[derive(Debug, Clone, PartialEq)]
pub struct PerVariable<T> {
    pub thickness_m: T,
    pub density_kg_per_m3: T,
    pub contact_area_m2: T,
    pub plate_mass_kg: T,
    pub excitation_rms_ms2: T,
    pub suspension_stiffness_n_per_m: T,
    pub suspension_damping_n_s_per_m: T,
    pub suspension_travel_m: T,
}

impl<T> PerVariable<T> {
    /// `T` for every variable from `f`.
    pub fn from_fn(mut f: impl FnMut(DesignVariable) -> T) -> Self {
        PerVariable {
            thickness_m: f(DesignVariable::Thickness),
            density_kg_per_m3: f(DesignVariable::Density),
            contact_area_m2: f(DesignVariable::ContactArea),
            plate_mass_kg: f(DesignVariable::PlateMass),
            excitation_rms_ms2: f(DesignVariable::ExcitationRms),
            suspension_stiffness_n_per_m: f(DesignVariable::SuspensionStiffness),
            suspension_damping_n_s_per_m: f(DesignVariable::SuspensionDamping),
            suspension_travel_m: f(DesignVariable::SuspensionTravel),
        }
    }

    /// The value of `variable`.
    pub fn get(&self, variable: DesignVariable) -> &T {
        match variable {
            DesignVariable::Thickness => &self.thickness_m,
            DesignVariable::Density => &self.density_kg_per_m3,
            DesignVariable::ContactArea => &self.contact_area_m2,
            DesignVariable::PlateMass => &self.plate_mass_kg,
            DesignVariable::ExcitationRms => &self.excitation_rms_ms2,
            DesignVariable::SuspensionStiffness => &self.suspension_stiffness_n_per_m,
            DesignVariable::SuspensionDamping => &self.suspension_damping_n_s_per_m,
            DesignVariable::SuspensionTravel => &self.suspension_travel_m,
        }
    }

    /// The value of `variable`, to set.
    pub fn get_mut(&mut self, variable: DesignVariable) -> &mut T {
        match variable {
            DesignVariable::Thickness => &mut self.thickness_m,
            DesignVariable::Density => &mut self.density_kg_per_m3,
            DesignVariable::ContactArea => &mut self.contact_area_m2,
            DesignVariable::PlateMass => &mut self.plate_mass_kg,
            DesignVariable::ExcitationRms => &mut self.excitation_rms_ms2,
            DesignVariable::SuspensionStiffness => &mut self.suspension_stiffness_n_per_m,
            DesignVariable::SuspensionDamping => &mut self.suspension_damping_n_s_per_m,
            DesignVariable::SuspensionTravel => &mut self.suspension_travel_m,
        }
    }

    /// (variable, value) in column order.
    pub fn iter(&self) -> impl Iterator<Item = (DesignVariable, &T)> {
        DesignVariable::ALL.into_iter().map(|v| (v, self.get(v)))
    }
}

/// The foam of a design's cushion: its place among the study's foams ([`super::Study::foams`])
/// and its name (the tables' `foam` column).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct DesignFoam {
    pub index: usize,
    pub name: String,
}

/// The foams a study's designs are made of: `[design] foam`'s choices in order, else the study's
/// `[foam]` alone.
#[derive(Debug, Clone, PartialEq)]
pub struct FoamChoices {
    /// Each foam's name and reference density.
    pub names: Vec<String>,
    pub reference_densities_kg_per_m3: Vec<f64>,
    /// What the study calls each: the path of `[design] foam` (else the foam's name).
    pub sources: Vec<String>,
    /// Whether a design's density is its foam's reference density: neither `[design]` nor
    /// `[seat]` gives a density, and the foam is a design choice.
    pub density_follows_foam: bool,
}

impl FoamChoices {
    /// The study's one foam (the foam is no design choice).
    pub fn single(foam: &crate::foam::Foam) -> Self {
        FoamChoices {
            names: vec![foam.name().to_owned()],
            reference_densities_kg_per_m3: vec![foam.reference_density_kg_per_m3()],
            sources: vec![foam.name().to_owned()],
            density_follows_foam: false,
        }
    }

    /// How many foams the designs choose from.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there is no foam at all (never, for a checked study).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Whether the foam is a design variable (two foams or more).
    pub fn varies(&self) -> bool {
        self.names.len() > 1
    }

    /// `design` made of foam `index` (its density the foam's own when it follows the foam).
    pub fn apply(&self, mut design: Design, index: usize) -> Design {
        let index = index.min(self.names.len().saturating_sub(1));
        if let Some(name) = self.names.get(index) {
            if self.density_follows_foam {
                design.density_kg_per_m3 = self.reference_densities_kg_per_m3[index];
            }
            design.foam = Some(DesignFoam {
                index,
                name: name.clone(),
            });
        }
        design
    }

    /// Foam `index` of a uniform number `u` in [0, 1) (Sobol' rows, Latin-hypercube strata).
    pub fn index_of_unit(&self, u: f64) -> usize {
        ((u * self.names.len() as f64) as usize).min(self.names.len().saturating_sub(1))
    }
}

/// One seat design.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Design {
    pub id: u64,
    pub name: String,
    pub thickness_m: f64,
    pub density_kg_per_m3: f64,
    pub contact_area_m2: f64,
    pub plate_mass_kg: f64,
    /// Unweighted floor r.m.s. the excitation is rescaled to; `None`: as declared.
    pub excitation_rms_ms2: Option<f64>,
    /// The suspension's spring, damping and stroke; `None` without a `[suspension]`.
    #[serde(default)]
    pub suspension_stiffness_n_per_m: Option<f64>,
    #[serde(default)]
    pub suspension_damping_n_s_per_m: Option<f64>,
    #[serde(default)]
    pub suspension_travel_m: Option<f64>,
    /// The foam of its cushion; `None`: the study's `[foam]`.
    #[serde(default)]
    pub foam: Option<DesignFoam>,
}

impl Design {
    /// The value of `variable` as a table writes it: `None` (null) for `excitation_rms_ms2` when the
    /// design does not rescale the excitation, and for the suspension's without one.
    pub fn column_value(&self, variable: DesignVariable) -> Option<f64> {
        match variable {
            DesignVariable::ExcitationRms => self.excitation_rms_ms2,
            DesignVariable::SuspensionStiffness => self.suspension_stiffness_n_per_m,
            DesignVariable::SuspensionDamping => self.suspension_damping_n_s_per_m,
            DesignVariable::SuspensionTravel => self.suspension_travel_m,
            v => Some(self.value(v)),
        }
    }

    /// The value of `variable` (`excitation_rms_ms2` and the suspension's NaN when not set).
    pub fn value(&self, variable: DesignVariable) -> f64 {
        match variable {
            DesignVariable::Thickness => self.thickness_m,
            DesignVariable::Density => self.density_kg_per_m3,
            DesignVariable::ContactArea => self.contact_area_m2,
            DesignVariable::PlateMass => self.plate_mass_kg,
            DesignVariable::ExcitationRms => self.excitation_rms_ms2.unwrap_or(f64::NAN),
            DesignVariable::SuspensionStiffness => self.suspension_stiffness_n_per_m.unwrap_or(f64::NAN),
            DesignVariable::SuspensionDamping => self.suspension_damping_n_s_per_m.unwrap_or(f64::NAN),
            DesignVariable::SuspensionTravel => self.suspension_travel_m.unwrap_or(f64::NAN),
        }
    }

    /// The study's suspension with this design's spring, damping and stroke.
    pub fn suspension(
        &self,
        base: &crate::seat::Suspension,
    ) -> Result<crate::seat::Suspension, crate::seat::SuspensionError> {
        base.with_design(
            self.suspension_stiffness_n_per_m.unwrap_or(base.stiffness_n_per_m),
            self.suspension_damping_n_s_per_m.unwrap_or(base.damping_n_s_per_m),
            self.suspension_travel_m.unwrap_or(base.travel_m),
        )
    }

    /// The design with these variable values (`excitation_rms_ms2` NaN: as declared).
    pub fn from_values(id: u64, name: String, v: &PerVariable<f64>) -> Design {
        Design {
            id,
            name,
            thickness_m: v.thickness_m,
            density_kg_per_m3: v.density_kg_per_m3,
            contact_area_m2: v.contact_area_m2,
            plate_mass_kg: v.plate_mass_kg,
            excitation_rms_ms2: (!v.excitation_rms_ms2.is_nan()).then_some(v.excitation_rms_ms2),
            suspension_stiffness_n_per_m: (!v.suspension_stiffness_n_per_m.is_nan())
                .then_some(v.suspension_stiffness_n_per_m),
            suspension_damping_n_s_per_m: (!v.suspension_damping_n_s_per_m.is_nan())
                .then_some(v.suspension_damping_n_s_per_m),
            suspension_travel_m: (!v.suspension_travel_m.is_nan()).then_some(v.suspension_travel_m),
            foam: None,
        }
    }
}

/// Baseline values from `[seat]` (and the foam).
#[derive(Debug, Clone, PartialEq)]
pub struct Baseline {
    pub thickness_m: Option<f64>,
    pub density_kg_per_m3: f64,
    pub contact_area_m2: Option<f64>,
    pub plate_mass_kg: f64,
    /// The `[suspension]`'s spring, damping and stroke (`None` each without one).
    pub suspension_stiffness_n_per_m: Option<f64>,
    pub suspension_damping_n_s_per_m: Option<f64>,
    pub suspension_travel_m: Option<f64>,
    /// The foams the designs are made of (`[design] foam`, else the study's `[foam]`).
    pub foams: FoamChoices,
}

impl Baseline {
    /// The suspension's values of a `[suspension]` (or none).
    pub fn with_suspension(mut self, suspension: Option<&crate::seat::Suspension>) -> Self {
        self.suspension_stiffness_n_per_m = suspension.map(|s| s.stiffness_n_per_m);
        self.suspension_damping_n_s_per_m = suspension.map(|s| s.damping_n_s_per_m);
        self.suspension_travel_m = suspension.map(|s| s.travel_m);
        self
    }

    /// The value of `variable` when `[design]` does not name it (`None`: no default).
    pub fn get(&self, variable: DesignVariable) -> Option<f64> {
        match variable {
            DesignVariable::Thickness => self.thickness_m,
            DesignVariable::Density => Some(self.density_kg_per_m3),
            DesignVariable::ContactArea => self.contact_area_m2,
            DesignVariable::PlateMass => Some(self.plate_mass_kg),
            DesignVariable::ExcitationRms => None,
            DesignVariable::SuspensionStiffness => self.suspension_stiffness_n_per_m,
            DesignVariable::SuspensionDamping => self.suspension_damping_n_s_per_m,
            DesignVariable::SuspensionTravel => self.suspension_travel_m,
        }
    }
}

/// A checked variable: its levels (factorial) and its range (LHS).
#[derive(Debug, Clone, PartialEq)]
enum Var {
    Fixed(Option<f64>),
    Levels(Vec<f64>),
    Range { min: f64, max: f64, levels: usize },
}

impl Checker<'_> {
    /// The designs of `[design]` (or the single `[seat]` design when there is no `[design]`).
    pub(crate) fn designs(
        &self,
        raw: Option<&RawDesign>,
        base: &Baseline,
        seed: u64,
        has_excitation: bool,
    ) -> Result<Vec<Design>, StudyError> {
        let at = KeyPath::root().key("design");
        let seat = KeyPath::root().key("seat");
        let empty = RawDesign {
            doe: None,
            samples: None,
            thickness_m: None,
            density_kg_per_m3: None,
            contact_area_m2: None,
            plate_mass_kg: None,
            excitation_rms_ms2: None,
            suspension_stiffness_n_per_m: None,
            suspension_damping_n_s_per_m: None,
            suspension_travel_m: None,
            foam: None,
            point: vec![],
        };
        let raw = raw.unwrap_or(&empty);
        let foams = &base.foams;
        let doe = raw
            .doe
            .clone()
            .unwrap_or_else(|| if raw.point.is_empty() { "factorial" } else { "list" }.to_owned());
        const N: usize = DesignVariable::ALL.len();
        let var = |name: &str, v: &Option<RawVariable>, fallback: Option<f64>| -> Result<Var, StudyError> {
            let key = at.key(name);
            let check = |x: f64| -> Result<f64, StudyError> {
                // A cushion may be absent, a plate massless, a suspension undamped.
                if name == "plate_mass_kg" || name == "thickness_m" || name == "suspension_damping_n_s_per_m" {
                    self.non_negative(&key, x)
                } else {
                    self.positive(&key, x)
                }
            };
            Ok(match v {
                None => Var::Fixed(fallback),
                Some(RawVariable::Value(x)) => Var::Fixed(Some(check(*x)?)),
                Some(RawVariable::List(xs)) => {
                    if xs.is_empty() {
                        return Err(self.error(&key, "a list of values must not be empty"));
                    }
                    Var::Levels(xs.iter().map(|&x| check(x)).collect::<Result<_, _>>()?)
                }
                Some(RawVariable::Range(RawRange { min, max, levels })) => {
                    check(*min)?;
                    check(*max)?;
                    if max <= min {
                        return Err(self.error(&key, format!("max must be above min ({min}), got {max}")));
                    }
                    let levels = levels.unwrap_or(3);
                    if !(1..=10_000).contains(&levels) {
                        return Err(self.error(&key, format!("levels must be between 1 and 10000, got {levels}")));
                    }
                    Var::Range {
                        min: *min,
                        max: *max,
                        levels: levels as usize,
                    }
                }
            })
        };
        if raw.excitation_rms_ms2.is_some() && !has_excitation {
            return Err(self.error(
                &at.key("excitation_rms_ms2"),
                "rescales the study's excitation, so the study needs an [excitation]",
            ));
        }
        let has_suspension = base.suspension_stiffness_n_per_m.is_some();
        let raws = PerVariable {
            thickness_m: &raw.thickness_m,
            density_kg_per_m3: &raw.density_kg_per_m3,
            contact_area_m2: &raw.contact_area_m2,
            plate_mass_kg: &raw.plate_mass_kg,
            excitation_rms_ms2: &raw.excitation_rms_ms2,
            suspension_stiffness_n_per_m: &raw.suspension_stiffness_n_per_m,
            suspension_damping_n_s_per_m: &raw.suspension_damping_n_s_per_m,
            suspension_travel_m: &raw.suspension_travel_m,
        };
        let mut vars: Vec<Var> = Vec::with_capacity(N);
        for variable in DesignVariable::ALL {
            let given = raws.get(variable);
            if variable.is_suspension() && given.is_some() && !has_suspension {
                return Err(self.needs_suspension(&at.key(variable.column())));
            }
            vars.push(var(variable.column(), given, base.get(variable))?);
        }
        let required = |i: usize, v: Option<f64>| -> Result<f64, StudyError> {
            v.ok_or_else(|| {
                self.error(
                    &seat.key(VARIABLES[i]),
                    format!("is required (or give design.{} a value)", VARIABLES[i]),
                )
            })
        };
        let make = |id: usize, name: String, v: [Option<f64>; N]| -> Result<Design, StudyError> {
            Ok(Design {
                id: id as u64,
                name,
                thickness_m: required(0, v[0])?,
                density_kg_per_m3: required(1, v[1])?,
                contact_area_m2: required(2, v[2])?,
                plate_mass_kg: required(3, v[3])?,
                excitation_rms_ms2: v[4],
                suspension_stiffness_n_per_m: v[5],
                suspension_damping_n_s_per_m: v[6],
                suspension_travel_m: v[7],
                foam: None,
            })
        };
        let mut designs = Vec::new();
        match doe.as_str() {
            "list" => {
                if raw.point.is_empty() {
                    return Err(self.error(&at.key("doe"), "\"list\" needs [[design.point]] tables"));
                }
                if let Some(k) = raw.samples.map(|_| "samples") {
                    return Err(self.error(&at.key(k), "has no meaning with doe = \"list\""));
                }
                for (i, p) in raw.point.iter().enumerate() {
                    let pk = at.key("point").index(i);
                    let pick = |j: usize, given: Option<f64>| -> Result<Option<f64>, StudyError> {
                        match given {
                            Some(x) if j == 0 || j == 3 || j == 6 => {
                                self.non_negative(&pk.key(VARIABLES[j]), x).map(Some)
                            }
                            Some(x) => self.positive(&pk.key(VARIABLES[j]), x).map(Some),
                            None => Ok(match &vars[j] {
                                Var::Fixed(v) => *v,
                                _ => {
                                    return Err(self.error(
                                        &at.key(VARIABLES[j]),
                                        "with doe = \"list\" a design variable is a single value (the default of \
                                         the points)",
                                    ));
                                }
                            }),
                        }
                    };
                    if p.excitation_rms_ms2.is_some() && !has_excitation {
                        return Err(self.error(&pk.key("excitation_rms_ms2"), "needs an [excitation] to rescale"));
                    }
                    for (j, given) in [
                        (5, p.suspension_stiffness_n_per_m),
                        (6, p.suspension_damping_n_s_per_m),
                        (7, p.suspension_travel_m),
                    ] {
                        if given.is_some() && !has_suspension {
                            return Err(self.needs_suspension(&pk.key(VARIABLES[j])));
                        }
                    }
                    let v = [
                        pick(0, p.thickness_m)?,
                        pick(1, p.density_kg_per_m3)?,
                        pick(2, p.contact_area_m2)?,
                        pick(3, p.plate_mass_kg)?,
                        pick(4, p.excitation_rms_ms2)?,
                        pick(5, p.suspension_stiffness_n_per_m)?,
                        pick(6, p.suspension_damping_n_s_per_m)?,
                        pick(7, p.suspension_travel_m)?,
                    ];
                    let name = p.name.clone().unwrap_or_else(|| format!("design {i}"));
                    let foam = match &p.foam {
                        Some(f) => foams
                            .sources
                            .iter()
                            .zip(&foams.names)
                            .position(|(s, n)| s == f || n == f)
                            .ok_or_else(|| {
                                let known: Vec<String> = foams.sources.iter().map(|s| format!("\"{s}\"")).collect();
                                self.error(
                                    &pk.key("foam"),
                                    format!(
                                        "\"{f}\" is none of the study's foams ([design] foam): {}",
                                        known.join(", ")
                                    ),
                                )
                            })?,
                        None if foams.varies() => {
                            return Err(self.error(
                                &pk.key("foam"),
                                "is required: [design] foam lists several foams, so each point names its own",
                            ));
                        }
                        None => 0,
                    };
                    designs.push(foams.apply(make(i, name, v)?, foam));
                }
            }
            "factorial" => {
                if !raw.point.is_empty() {
                    return Err(self.error(&at.key("point"), "[[design.point]] needs doe = \"list\""));
                }
                let levels: Vec<Vec<Option<f64>>> = vars
                    .iter()
                    .map(|v| match v {
                        Var::Fixed(x) => vec![*x],
                        Var::Levels(xs) => xs.iter().map(|&x| Some(x)).collect(),
                        Var::Range { min, max, levels } => (0..*levels)
                            .map(|i| {
                                Some(if *levels == 1 {
                                    0.5 * (min + max)
                                } else {
                                    min + (max - min) * i as f64 / (*levels - 1) as f64
                                })
                            })
                            .collect(),
                    })
                    .collect();
                // The foam varies slowest, then the variables in column order.
                let per_foam: usize = levels.iter().map(Vec::len).product();
                let total = per_foam * foams.len().max(1);
                if total > 10_000_000 {
                    return Err(self.error(&at, format!("the factorial has {total} designs; the limit is 10^7")));
                }
                for id in 0..total {
                    let mut rest = id % per_foam;
                    let mut v = [None; N];
                    for j in (0..N).rev() {
                        v[j] = levels[j][rest % levels[j].len()];
                        rest /= levels[j].len();
                    }
                    designs.push(foams.apply(make(id, format!("design {id}"), v)?, id / per_foam));
                }
            }
            "lhs" => {
                if !raw.point.is_empty() {
                    return Err(self.error(&at.key("point"), "[[design.point]] needs doe = \"list\""));
                }
                let Some(n) = raw.samples else {
                    return Err(self.error(&at.key("samples"), "is required with doe = \"lhs\""));
                };
                if !(1..=10_000_000).contains(&n) {
                    return Err(self.error(&at.key("samples"), format!("must be between 1 and 10^7, got {n}")));
                }
                let n = n as usize;
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x4c48_535f_4445_5349); // "LHS_DESI"
                let mut columns: Vec<Vec<Option<f64>>> = Vec::with_capacity(N);
                for (j, v) in vars.iter().enumerate() {
                    columns.push(match v {
                        Var::Fixed(x) => vec![*x; n],
                        Var::Levels(_) => {
                            return Err(self.error(
                                &at.key(VARIABLES[j]),
                                "with doe = \"lhs\" give a range { min, max } or a single value, not a list",
                            ));
                        }
                        Var::Range { min, max, .. } => {
                            let mut strata: Vec<usize> = (0..n).collect();
                            strata.shuffle(&mut rng);
                            strata
                                .iter()
                                .map(|&s| Some(min + (max - min) * (s as f64 + rng.random::<f64>()) / n as f64))
                                .collect()
                        }
                    });
                }
                // Column-major draws (one permutation per variable), row-major designs.
                #[allow(clippy::needless_range_loop)]
                // The foam as one more stratified column (drawn after the others, so a study
                // without a choice of foam keeps its designs): each foam in n / (foams) strata.
                let foam_of: Vec<usize> = if foams.varies() {
                    let mut strata: Vec<usize> = (0..n).collect();
                    strata.shuffle(&mut rng);
                    strata
                        .iter()
                        .map(|&s| foams.index_of_unit((s as f64 + 0.5) / n as f64))
                        .collect()
                } else {
                    vec![0; n]
                };
                for id in 0..n {
                    let v: [Option<f64>; N] = std::array::from_fn(|j| columns[j][id]);
                    designs.push(foams.apply(make(id, format!("design {id}"), v)?, foam_of[id]));
                }
            }
            other => {
                return Err(self.error(
                    &at.key("doe"),
                    format!("unknown design of experiments \"{other}\"; expected \"factorial\", \"lhs\" or \"list\""),
                ));
            }
        }
        Ok(designs)
    }

    /// The error for a suspension design variable (`key`) in a study without a `[suspension]`.
    pub(crate) fn needs_suspension(&self, key: &KeyPath) -> StudyError {
        self.error(
            key,
            "is a variable of the seat's suspension, so the study needs a [suspension]",
        )
    }

    /// Refuse a study in which a design variable cannot reach one of its families of objectives
    /// (module docs): a plate mass that varies (`plate_mass_varies`: the key that makes it vary)
    /// in a study simulated in time under a `[signal]`.
    pub(crate) fn design_reaches_every_objective(
        &self,
        plate_mass_varies: Option<KeyPath>,
        has_signal: bool,
        has_suspension: bool,
    ) -> Result<(), StudyError> {
        match plate_mass_varies {
            Some(key) if has_signal && !has_suspension => Err(self.error(
                &key,
                "the plate mass varies, but it reaches no time-domain objective (seat_vdv_m_s1_75, seat_mtvv_ms2, \
                 seat_crest_factor, max_cushion_strain, lift_off_s): in time the plate moves with the floor (the \
                 [signal] is the plate's motion), so the plate mass changes nothing the occupant feels; give it one \
                 value, or study it without a [signal] (it moves only the apparent mass M)",
            )),
            _ => Ok(()),
        }
    }
}

/// The key that makes the plate mass vary over `designs` (`[design] plate_mass_kg`, or the first
/// `[[design.point]]` that sets a different one), if it varies.
pub(crate) fn plate_mass_variation(raw: Option<&RawDesign>, designs: &[Design]) -> Option<KeyPath> {
    let first = designs.first()?.plate_mass_kg;
    if designs.iter().all(|d| d.plate_mass_kg == first) {
        return None;
    }
    let at = KeyPath::root().key("design");
    let point = raw.and_then(|r| r.point.iter().position(|p| p.plate_mass_kg.is_some_and(|m| m != first)));
    Some(match point {
        Some(i) if raw.is_some_and(|r| r.plate_mass_kg.is_none()) => at.key("point").index(i).key("plate_mass_kg"),
        _ => at.key("plate_mass_kg"),
    })
}

#[cfg(test)]
mod tests {
    //! Each design variable against each family of objectives (frequency and time domain), on the
    //! median occupant of the shipped adult population, the paper's seat, EM6 in both domains and
    //! the linear cushion in time at a fixed amplitude.

    use crate::study::sample::{DesignContext, Scratch, evaluate_occupant};
    use crate::study::{Study, StudyKind};
    use std::path::Path;

    const STUDY: &str = r#"
[study]
name = "reach"
kind = "monte-carlo"
seed = 7

[frequency]
min_hz = 0.5
max_hz = 20.0
points = 128
spacing = "log"

[population]
from = "populations/adults.toml"
size = 4

[excitation]
spectrum = "EM6"

[foam]
from = "foams/pu40.toml"
outside_table = "clamp"

[seat]
thickness_m = 0.100
contact_area_m2 = 0.111
plate_mass_kg = 8.1
pre_strain = "auto"
strain_amplitude = 0.02

[design]
doe = "list"

[[design.point]]
name = "base"

[[design.point]]
name = "thickness_m"
thickness_m = 0.08

[[design.point]]
name = "density_kg_per_m3"
density_kg_per_m3 = 45.0

[[design.point]]
name = "contact_area_m2"
contact_area_m2 = 0.13

[[design.point]]
name = "excitation_rms_ms2 0.5"
excitation_rms_ms2 = 0.5

[[design.point]]
name = "excitation_rms_ms2 2.0"
excitation_rms_ms2 = 2.0
"#;

    const SIGNAL: &str = r#"
[signal]
source = "spectrum"
spectrum = "EM6"
duration_s = 8.0
sample_rate_hz = 200.0

[simulation]
foam_model = "linear"
preroll_s = 4.0
max_step_s = 0.005
"#;

    fn study(text: &str) -> Result<Study, crate::study::StudyError> {
        // Beside the shipped studies, so that their `from` keys find the library.
        Study::from_toml(&Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/reach.toml"), text)
    }

    /// The objectives of the population's median occupant on every design, by design name.
    fn objectives(s: &Study) -> Vec<(String, crate::study::objectives::Objectives)> {
        let StudyKind::MonteCarlo(spec) = &s.kind else {
            panic!("a monte-carlo study")
        };
        spec.designs
            .iter()
            .map(|d| {
                let ctx = DesignContext::new(s, &spec.setup, d, false).unwrap();
                let mut scratch = Scratch::new(&ctx);
                let row = evaluate_occupant(&ctx, 0, spec.setup.population.median(), &mut scratch);
                assert_eq!(
                    row.status,
                    crate::study::sample::Status::Ok,
                    "{}: {:?}",
                    d.name,
                    row.reason
                );
                (d.name.clone(), row.objectives)
            })
            .collect()
    }

    fn relative_change(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn every_cushion_variable_reaches_both_families() {
        let s = study(&format!("{STUDY}{SIGNAL}")).unwrap();
        let all = objectives(&s);
        let base = all[0].1;
        // "Reaches": changes by far more than rounding and the 1e-5 Hz of the peak search (the
        // density moves the pre-strain and the moduli in opposite ways: peak |M| by 0.1 %).
        for (name, o) in &all[1..4] {
            // Frequency domain: the apparent mass and the seat r.m.s. under the excitation.
            assert!(
                relative_change(o.peak_apparent_mass_kg, base.peak_apparent_mass_kg) > 1e-5,
                "{name}: peak |M| {} vs {}",
                o.peak_apparent_mass_kg,
                base.peak_apparent_mass_kg
            );
            assert!(
                relative_change(o.seat_weighted_rms_ms2, base.seat_weighted_rms_ms2) > 1e-5,
                "{name}: a_wS {} vs {}",
                o.seat_weighted_rms_ms2,
                base.seat_weighted_rms_ms2
            );
            // Time domain: the seat VDV and the largest strain of the simulation.
            assert!(
                relative_change(o.seat_vdv_m_s1_75, base.seat_vdv_m_s1_75) > 1e-5,
                "{name}: VDV {} vs {}",
                o.seat_vdv_m_s1_75,
                base.seat_vdv_m_s1_75
            );
            assert!(
                relative_change(o.max_cushion_strain, base.max_cushion_strain) > 1e-5,
                "{name}: max strain {} vs {}",
                o.max_cushion_strain,
                base.max_cushion_strain
            );
        }
    }

    /// The issue's case: EM6 at 0.5 and 2.0 m/s² on a linear cushion at a fixed amplitude. Both
    /// domains are linear in the input, so a_wS and the VDV scale by 4 (the VDV to rounding, the
    /// integration being linear too); SEAT does not change.
    #[test]
    fn the_excitation_level_scales_both_families() {
        let s = study(&format!("{STUDY}{SIGNAL}")).unwrap();
        let all = objectives(&s);
        let (low, high) = (all[4].1, all[5].1);
        let ratio = |h: f64, l: f64| h / l;
        assert!((ratio(high.seat_weighted_rms_ms2, low.seat_weighted_rms_ms2) - 4.0).abs() < 1e-9);
        assert!(
            (ratio(high.seat_vdv_m_s1_75, low.seat_vdv_m_s1_75) - 4.0).abs() < 1e-9,
            "VDV {} at 2.0 vs {} at 0.5",
            high.seat_vdv_m_s1_75,
            low.seat_vdv_m_s1_75
        );
        assert!((ratio(high.seat_mtvv_ms2, low.seat_mtvv_ms2) - 4.0).abs() < 1e-9);
        assert!((high.seat_value - low.seat_value).abs() < 1e-12);
        // The floor level itself: the VDV at 2.0 m/s² is that of a signal of that r.m.s.
        assert!(high.seat_vdv_m_s1_75 > all[0].1.seat_vdv_m_s1_75);
    }

    /// The plate mass moves the apparent mass (frequency domain), and nothing in time: a study
    /// that varies it under a [signal] is refused, naming the variable and why.
    #[test]
    fn the_plate_mass_reaches_the_frequency_domain_and_is_refused_in_time() {
        let plate = format!("{STUDY}\n[[design.point]]\nname = \"plate_mass_kg\"\nplate_mass_kg = 12.0\n");
        let s = study(&plate).unwrap();
        let all = objectives(&s);
        let (base, heavy) = (all[0].1, all[6].1);
        assert!(relative_change(heavy.peak_apparent_mass_kg, base.peak_apparent_mass_kg) > 1e-3);
        let e = study(&format!("{plate}{SIGNAL}")).unwrap_err().to_string();
        assert!(e.contains("design.point[6].plate_mass_kg"), "{e}");
        assert!(e.contains("reaches no time-domain objective"), "{e}");
        assert!(e.contains("moves with the floor"), "{e}");
        // The same as a range of a factorial design.
        let factorial = format!(
            "{}{SIGNAL}",
            STUDY.split("[design]").next().unwrap().to_owned()
                + "[design]\nplate_mass_kg = { min = 6.0, max = 12.0, levels = 2 }\n"
        );
        let e = study(&factorial).unwrap_err().to_string();
        assert!(e.contains("design.plate_mass_kg"), "{e}");
        // One plate mass for every design is no variable: accepted.
        let fixed = factorial.replace("{ min = 6.0, max = 12.0, levels = 2 }", "12.0");
        study(&fixed).unwrap();
    }

    /// Under a [signal], "auto" is the r.m.s. strain of the response to the design's signal, and
    /// the level's design variable moves it; with the same spectrum in both domains it is the
    /// excitation's amplitude (to the line spacing of an 8 s record, 0.125 Hz).
    #[test]
    fn auto_amplitude_under_a_signal_is_that_of_the_signal() {
        let auto = STUDY.replace("strain_amplitude = 0.02", "strain_amplitude = \"auto\"");
        let s = study(&format!("{auto}{SIGNAL}")).unwrap();
        let StudyKind::MonteCarlo(spec) = &s.kind else {
            panic!("a monte-carlo study")
        };
        let amplitude = |setup: &crate::study::sample::PopulationSetup, d: usize| {
            let ctx = DesignContext::new(&s, setup, &spec.designs[d], false).unwrap();
            let mut scratch = Scratch::new(&ctx);
            let row = evaluate_occupant(&ctx, 0, setup.population.median(), &mut scratch);
            assert_eq!(row.status, crate::study::sample::Status::Ok, "{:?}", row.reason);
            row.operating_point.strain_amplitude
        };
        let mut frequency_only = spec.setup.clone();
        frequency_only.time_domain = None;
        let (base, from_excitation) = (amplitude(&spec.setup, 0), amplitude(&frequency_only, 0));
        assert!(
            relative_change(base, from_excitation) < 0.02,
            "signal {base} vs excitation {from_excitation}"
        );
        // At 0.5 and 2.0 m/s² (EM6 itself is 1.65 m/s² over the band).
        let (low, high) = (amplitude(&spec.setup, 4), amplitude(&spec.setup, 5));
        assert!(high > 2.0 * low, "amplitude at 2.0 m/s² {high} vs at 0.5 {low}");
        assert!(low < base && base < high);
        // Each iterate's amplitude came from the signal's lines: a different signal (a shock
        // train) gives a different amplitude whatever the [excitation].
        let shocks = format!(
            "{auto}[signal]\nsource = \"half-sine\"\npeak_ms2 = 50.0\npulse_s = 0.04\nperiod_s = 2.0\n\
             duration_s = 8.0\nsample_rate_hz = 200.0\n[simulation]\nfoam_model = \"linear\"\npreroll_s = 4.0\n\
             max_step_s = 0.005\n"
        );
        let t = study(&shocks).unwrap();
        let StudyKind::MonteCarlo(tspec) = &t.kind else {
            panic!("a monte-carlo study")
        };
        let ctx = DesignContext::new(&t, &tspec.setup, &tspec.designs[0], false).unwrap();
        let mut scratch = Scratch::new(&ctx);
        let a = evaluate_occupant(&ctx, 0, tspec.setup.population.median(), &mut scratch)
            .operating_point
            .strain_amplitude;
        assert!(
            relative_change(a, from_excitation) > 0.1,
            "shocks {a} vs EM6 {from_excitation}"
        );
    }
}
