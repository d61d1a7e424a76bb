//! `[design]`: the design space of a seat and the designs a study evaluates.
//!
//! Design variables (each a number = fixed, a list of values, or `{ min, max, levels }`):
//! `thickness_m`, `density_kg_per_m3` (scales every foam modulus by (ρ/ρref)^n, so it moves both
//! the pre-strain and the dynamic stiffness), `contact_area_m2`, `plate_mass_kg`, and the operating
//! condition `excitation_rms_ms2` (the study's excitation rescaled to that unweighted r.m.s.).
//! Variables not named come from `[seat]` (and the foam's reference density).
//!
//! Designs of experiments (`doe`):
//! - `"factorial"` (default): every combination of the variables' levels (a list's values, or
//!   `levels` points evenly spaced over [min, max], default 3), in the order thickness, density,
//!   contact area, plate mass, excitation, the last varying fastest;
//! - `"lhs"`: `samples` designs on a Latin hypercube over the ranges (each range cut into
//!   `samples` equal strata, one design per stratum per variable, strata paired by seeded random
//!   permutations, a uniform point inside each stratum; McKay, Beckman & Conover 1979);
//! - `"list"`: the `[[design.point]]` tables, in file order.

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
}

impl DesignVariable {
    /// Every variable, in column order.
    pub const ALL: [DesignVariable; 5] = [
        DesignVariable::Thickness,
        DesignVariable::Density,
        DesignVariable::ContactArea,
        DesignVariable::PlateMass,
        DesignVariable::ExcitationRms,
    ];

    /// Its key in `[design]` and `[seat]`, and its column name.
    pub const fn column(self) -> &'static str {
        match self {
            DesignVariable::Thickness => "thickness_m",
            DesignVariable::Density => "density_kg_per_m3",
            DesignVariable::ContactArea => "contact_area_m2",
            DesignVariable::PlateMass => "plate_mass_kg",
            DesignVariable::ExcitationRms => "excitation_rms_ms2",
        }
    }
}

/// The variables of a design, in column order.
pub const VARIABLES: [&str; 5] = [
    DesignVariable::Thickness.column(),
    DesignVariable::Density.column(),
    DesignVariable::ContactArea.column(),
    DesignVariable::PlateMass.column(),
    DesignVariable::ExcitationRms.column(),
];

/// One `T` per design variable, by name.
#[derive(Debug, Clone, PartialEq)]
pub struct PerVariable<T> {
    pub thickness_m: T,
    pub density_kg_per_m3: T,
    pub contact_area_m2: T,
    pub plate_mass_kg: T,
    pub excitation_rms_ms2: T,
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
        }
    }

    /// (variable, value) in column order.
    pub fn iter(&self) -> impl Iterator<Item = (DesignVariable, &T)> {
        DesignVariable::ALL.into_iter().map(|v| (v, self.get(v)))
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
}

impl Design {
    /// The value of `variable` (`excitation_rms_ms2` NaN when not set).
    pub fn value(&self, variable: DesignVariable) -> f64 {
        match variable {
            DesignVariable::Thickness => self.thickness_m,
            DesignVariable::Density => self.density_kg_per_m3,
            DesignVariable::ContactArea => self.contact_area_m2,
            DesignVariable::PlateMass => self.plate_mass_kg,
            DesignVariable::ExcitationRms => self.excitation_rms_ms2.unwrap_or(f64::NAN),
        }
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
        }
    }
}

/// Baseline values from `[seat]` (and the foam).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Baseline {
    pub thickness_m: Option<f64>,
    pub density_kg_per_m3: f64,
    pub contact_area_m2: Option<f64>,
    pub plate_mass_kg: f64,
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
            point: vec![],
        };
        let raw = raw.unwrap_or(&empty);
        let doe = raw
            .doe
            .clone()
            .unwrap_or_else(|| if raw.point.is_empty() { "factorial" } else { "list" }.to_owned());
        let var = |name: &str, v: &Option<RawVariable>, fallback: Option<f64>| -> Result<Var, StudyError> {
            let key = at.key(name);
            let check = |x: f64| -> Result<f64, StudyError> {
                if name == "plate_mass_kg" || name == "thickness_m" {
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
        let vars = [
            var("thickness_m", &raw.thickness_m, base.thickness_m)?,
            var(
                "density_kg_per_m3",
                &raw.density_kg_per_m3,
                Some(base.density_kg_per_m3),
            )?,
            var("contact_area_m2", &raw.contact_area_m2, base.contact_area_m2)?,
            var("plate_mass_kg", &raw.plate_mass_kg, Some(base.plate_mass_kg))?,
            var("excitation_rms_ms2", &raw.excitation_rms_ms2, None)?,
        ];
        let required = |i: usize, v: Option<f64>| -> Result<f64, StudyError> {
            v.ok_or_else(|| {
                self.error(
                    &seat.key(VARIABLES[i]),
                    format!("is required (or give design.{} a value)", VARIABLES[i]),
                )
            })
        };
        let make = |id: usize, name: String, v: [Option<f64>; 5]| -> Result<Design, StudyError> {
            Ok(Design {
                id: id as u64,
                name,
                thickness_m: required(0, v[0])?,
                density_kg_per_m3: required(1, v[1])?,
                contact_area_m2: required(2, v[2])?,
                plate_mass_kg: required(3, v[3])?,
                excitation_rms_ms2: v[4],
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
                            Some(x) if j == 0 || j == 3 => self.non_negative(&pk.key(VARIABLES[j]), x).map(Some),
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
                    let v = [
                        pick(0, p.thickness_m)?,
                        pick(1, p.density_kg_per_m3)?,
                        pick(2, p.contact_area_m2)?,
                        pick(3, p.plate_mass_kg)?,
                        pick(4, p.excitation_rms_ms2)?,
                    ];
                    let name = p.name.clone().unwrap_or_else(|| format!("design {i}"));
                    designs.push(make(i, name, v)?);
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
                let total: usize = levels.iter().map(Vec::len).product();
                if total > 10_000_000 {
                    return Err(self.error(&at, format!("the factorial has {total} designs; the limit is 10^7")));
                }
                for id in 0..total {
                    let mut rest = id;
                    let mut v = [None; 5];
                    for j in (0..5).rev() {
                        v[j] = levels[j][rest % levels[j].len()];
                        rest /= levels[j].len();
                    }
                    designs.push(make(id, format!("design {id}"), v)?);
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
                let mut columns: Vec<Vec<Option<f64>>> = Vec::with_capacity(5);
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
                for id in 0..n {
                    let v: [Option<f64>; 5] = std::array::from_fn(|j| columns[j][id]);
                    designs.push(make(id, format!("design {id}"), v)?);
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
}
