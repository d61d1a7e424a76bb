//! `kind = "identify-body"` / `"identify-foam"`: a lab's data set and fit settings as a study file,
//! so that an identification is one reproducible command ([`crate::identify`] does the fitting).
//!
//! ```toml
//! [study]
//! name = "body-fit"
//! kind = "identify-body"
//! seed = 2014
//!
//! [identify]
//! data = "data/body_apparent_mass.csv"   # frequency_hz, magnitude_kg, phase_deg
//! branches = 2
//! ```

use super::spec::{RawIdentify, RawStudy};
use super::{Checker, FrequencyGrid, KeyPath, KindName, Spacing, Study, StudyError, StudyKind, StudySource};
use crate::foam::{OutsideTable, StaticCurve};
use crate::identify::{BodyFitOptions, FoamFitOptions, FoamFix, FoamWeighting};
use std::path::PathBuf;

/// What an identification study fits.
#[derive(Debug, Clone, PartialEq)]
pub enum IdentifySpec {
    Body { data: PathBuf, options: BodyFitOptions },
    Foam { data: PathBuf, options: FoamFitOptions },
}

impl Checker<'_> {
    pub(crate) fn identification(
        &self,
        raw: RawStudy,
        kind: KindName,
        source: StudySource,
        name: String,
        seed: u64,
    ) -> Result<Study, StudyError> {
        let root = KeyPath::root();
        for (table, present) in [
            ("occupant", raw.occupant.is_some()),
            ("foam", raw.foam.is_some()),
            ("seat", raw.seat.is_some()),
            ("suspension", raw.suspension.is_some()),
            ("excitation", raw.excitation.is_some()),
            ("case", !raw.case.is_empty()),
            ("population", raw.population.is_some()),
            ("design", raw.design.is_some()),
            ("constraints", raw.constraints.is_some()),
            ("monte_carlo", raw.monte_carlo.is_some()),
            ("objective", !raw.objective.is_empty()),
            ("pareto", raw.pareto.is_some()),
            ("sensitivity", raw.sensitivity.is_some()),
            ("exposure", raw.exposure.is_some()),
        ] {
            if present {
                return Err(self.error(
                    &root.key(table),
                    format!("has no meaning in a study of kind \"{}\"", kind.as_str()),
                ));
            }
        }
        let at = root.key("identify");
        let Some(r) = &raw.identify else {
            return Err(self.error(
                &at,
                "an identification study needs an [identify] table (data = \"file.csv\")",
            ));
        };
        let spec = self.identify(r, kind, seed, &at)?;
        Ok(Study {
            source,
            name,
            description: raw.study.description.trim().to_owned(),
            grid: FrequencyGrid::from_frequencies(vec![1.0]),
            spacing: Spacing::Linear,
            occupant: None,
            foam: None,
            foams: Vec::new(),
            outside_table: OutsideTable::Error,
            suspension: None,
            excitation: None,
            seed,
            kind: StudyKind::Identify(spec),
            exposure: None,
            exposure_inputs: Vec::new(),
            warnings: Vec::new(),
        })
    }

    fn identify(&self, r: &RawIdentify, kind: KindName, seed: u64, at: &KeyPath) -> Result<IdentifySpec, StudyError> {
        // Read now, so that the lab data is one of the study's inputs (hashed, stored with the
        // results); it is parsed when the study runs.
        let (data, _) = self.read_input(&at.key("data"), &r.data)?;
        let count = |key: &str, v: Option<i64>, default: usize, max: i64| -> Result<usize, StudyError> {
            match v {
                None => Ok(default),
                Some(n) if (1..=max).contains(&n) => Ok(n as usize),
                Some(n) => Err(self.error(&at.key(key), format!("must be between 1 and {max}, got {n}"))),
            }
        };
        let body_only = [
            ("branches", r.branches.is_some()),
            ("start_frequency_min_hz", r.start_frequency_min_hz.is_some()),
            ("start_frequency_max_hz", r.start_frequency_max_hz.is_some()),
        ];
        let foam_only = [
            ("weighting", r.weighting.is_some()),
            ("fix", r.fix.is_some()),
            ("c1_pa", r.c1_pa.is_some()),
            ("static_curve", r.static_curve.is_some()),
        ];
        let (unused, other) = match kind {
            KindName::IdentifyBody => (&foam_only[..], "identify-foam"),
            _ => (&body_only[..], "identify-body"),
        };
        for (key, set) in unused {
            if *set {
                return Err(self.error(&at.key(key), format!("is a key of {other} studies")));
            }
        }
        match kind {
            KindName::IdentifyBody => {
                let d = BodyFitOptions::default();
                let lo = r.start_frequency_min_hz.unwrap_or(d.start_frequency_range_hz.0);
                let hi = r.start_frequency_max_hz.unwrap_or(d.start_frequency_range_hz.1);
                self.positive(&at.key("start_frequency_min_hz"), lo)?;
                if !(hi.is_finite() && hi > lo) {
                    return Err(self.error(
                        &at.key("start_frequency_max_hz"),
                        format!("must be above start_frequency_min_hz ({lo}), got {hi}"),
                    ));
                }
                Ok(IdentifySpec::Body {
                    data,
                    options: BodyFitOptions {
                        branches: count("branches", r.branches, d.branches, 10)?,
                        starts: count("starts", r.starts, d.starts, 10_000)?,
                        start_frequency_range_hz: (lo, hi),
                        seed,
                        max_iterations: count("max_iterations", r.max_iterations, d.max_iterations as usize, 1_000_000)?
                            as u64,
                    },
                })
            }
            _ => {
                let d = FoamFitOptions::default();
                let weighting = match r.weighting.as_deref().unwrap_or("per-component") {
                    "per-component" => FoamWeighting::PerComponent,
                    "relative" => FoamWeighting::Relative,
                    "absolute" => FoamWeighting::Absolute,
                    other => {
                        return Err(self.error(
                            &at.key("weighting"),
                            format!("unknown weighting \"{other}\"; expected \"per-component\", \"relative\" or \"absolute\""),
                        ));
                    }
                };
                let fix = match r.fix.as_deref().unwrap_or("c1") {
                    "c1" => {
                        if r.static_curve.is_some() {
                            return Err(self.error(&at.key("static_curve"), "is used only with fix = \"static-curve\""));
                        }
                        FoamFix::C1(self.non_negative(&at.key("c1_pa"), r.c1_pa.unwrap_or(0.0))?)
                    }
                    "static-curve" => {
                        if r.c1_pa.is_some() {
                            return Err(self.error(&at.key("c1_pa"), "is used only with fix = \"c1\""));
                        }
                        let Some(c) = &r.static_curve else {
                            return Err(self.error(
                                &at.key("static_curve"),
                                "is required with fix = \"static-curve\" ({ strain = [..], stress_pa = [..] })",
                            ));
                        };
                        FoamFix::KFromStaticCurve(
                            StaticCurve::new(c.strain.clone(), c.stress_pa.clone())
                                .map_err(|e| self.error(&at.key("static_curve"), e.to_string()))?,
                        )
                    }
                    other => {
                        return Err(self.error(
                            &at.key("fix"),
                            format!("must be \"c1\" or \"static-curve\", got \"{other}\""),
                        ));
                    }
                };
                Ok(IdentifySpec::Foam {
                    data,
                    options: FoamFitOptions {
                        weighting,
                        fix,
                        starts: count("starts", r.starts, d.starts, 10_000)?,
                        seed,
                        max_iterations: count("max_iterations", r.max_iterations, d.max_iterations as usize, 1_000_000)?
                            as u64,
                    },
                })
            }
        }
    }
}
