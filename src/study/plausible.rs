//! Plausibility: values that pass the model's rules but are almost surely a unit slip.
//!
//! `thickness_m = 80` is a valid positive length, and with `outside_table = "clamp"` it even runs:
//! to a 16 m deflection and "not uncomfortable". The checks here look at every length, area,
//! mass, density and foam stress a study gives and
//! - warn (in `seatopt check` and at the start of `seatopt run`) when a value lies outside what a
//!   vehicle seat and its occupant can be, naming the key and the likely slip (mm for m, cm² for
//!   m², lb for kg, kPa for Pa, g/cm³ for kg/m³);
//! - refuse values no seat can have (a cushion thicker than 3 m, a contact area above 10 m², an
//!   occupant above 1 000 kg).
//!
//! The ranges are deliberately wide (a seat engineer studying an unusual seat should not be
//! nagged): cushion thickness 5 mm – 0.3 m, contact area ≤ 0.5 m², body mass 20–250 kg, foam
//! density 10–300 kg/m³, static-curve stresses reaching 100 Pa – 10 MPa, fractional Zener moduli
//! 100 Pa – 100 MPa, plate mass ≤ 100 kg. An exposure (`[excitation] duration_s`, the time the
//! estimated VDV is taken over) of at most [`SHORTEST_EXPOSURE_S`] is likely hours written as
//! seconds.

use super::KeyPath;
use super::spec::{RawDist, RawStudy, RawVariable};

/// A value outside its plausible range: `refuse` when no seat can have it.
#[derive(Debug, Clone, PartialEq)]
pub struct Implausible {
    pub key: KeyPath,
    pub message: String,
    pub refuse: bool,
}

/// One quantity's plausible range and the slip to suggest on either side.
struct Range {
    what: &'static str,
    unit: &'static str,
    low: f64,
    high: f64,
    /// Above this the value is refused (no seat has it).
    impossible: f64,
    hint_low: &'static str,
    hint_high: &'static str,
}

const THICKNESS: Range = Range {
    what: "a cushion thickness",
    unit: "m",
    low: 0.005,
    high: 0.3,
    impossible: 3.0,
    hint_low: "",
    hint_high: "a thickness in mm? (100 mm is thickness_m = 0.1)",
};
const AREA: Range = Range {
    what: "a seat contact area",
    unit: "m²",
    low: 0.0,
    high: 0.5,
    impossible: 10.0,
    hint_low: "",
    hint_high: "an area in cm²? (1110 cm² is contact_area_m2 = 0.111)",
};
const BODY_MASS: Range = Range {
    what: "an occupant's body mass",
    unit: "kg",
    low: 20.0,
    high: 250.0,
    impossible: 1000.0,
    hint_low: "",
    hint_high: "a mass in lb or g? (165 lb is 75 kg)",
};
const DENSITY: Range = Range {
    what: "a seat foam's density",
    unit: "kg/m³",
    low: 10.0,
    high: 300.0,
    impossible: f64::INFINITY,
    hint_low: "a density in g/cm³? (0.04 g/cm³ is 40 kg/m³)",
    hint_high: "",
};
const PLATE_MASS: Range = Range {
    what: "a seat plate's mass",
    unit: "kg",
    low: 0.0,
    high: 100.0,
    impossible: f64::INFINITY,
    hint_low: "",
    hint_high: "a mass in g or lb?",
};
const CURVE_STRESS: Range = Range {
    what: "the largest stress of a seat foam's static curve",
    unit: "Pa",
    low: 100.0,
    high: 1e7,
    impossible: f64::INFINITY,
    hint_low: "stresses in kPa? (26 kPa is 26000 Pa): the seat stress (about 5 kPa) would lie beyond the curve",
    hint_high: "stresses in mPa, or in Pa × 1000?",
};
const MODULUS: Range = Range {
    what: "a foam modulus",
    unit: "Pa",
    low: 100.0,
    high: 1e8,
    impossible: f64::INFINITY,
    hint_low: "a modulus in kPa? (30 kPa is 30000 Pa)",
    hint_high: "a modulus in mPa, or in Pa × 1000?",
};

fn check(range: &Range, key: KeyPath, v: f64, out: &mut Vec<Implausible>) {
    if !v.is_finite() || v <= 0.0 {
        return; // the model's own rules refuse these, with their own message
    }
    let shown = crate::number::Short(v);
    if v > range.impossible {
        out.push(Implausible {
            key,
            message: format!(
                "{shown} {} is not {} any seat can have (above {} {}); {}",
                range.unit,
                range.what,
                crate::number::Short(range.impossible),
                range.unit,
                range.hint_high
            ),
            refuse: true,
        });
    } else if v > range.high || v < range.low {
        let (side, bound, hint) = if v > range.high {
            ("above", range.high, range.hint_high)
        } else {
            ("below", range.low, range.hint_low)
        };
        let hint = if hint.is_empty() {
            String::new()
        } else {
            format!("; {hint}")
        };
        out.push(Implausible {
            key,
            message: format!(
                "{shown} {} is implausible for {} ({side} {} {}){hint}",
                range.unit,
                range.what,
                crate::number::Short(bound),
                range.unit
            ),
            refuse: false,
        });
    }
}

fn variable(range: &Range, key: KeyPath, v: &Option<RawVariable>, out: &mut Vec<Implausible>) {
    match v {
        None => {}
        Some(RawVariable::Value(x)) => check(range, key, *x, out),
        Some(RawVariable::List(xs)) => {
            for (i, x) in xs.iter().enumerate() {
                check(range, key.index(i), *x, out);
            }
        }
        Some(RawVariable::Range(r)) => {
            check(range, key.key("min"), r.min, out);
            check(range, key.key("max"), r.max, out);
        }
    }
}

fn dist(range: &Range, key: KeyPath, d: &Option<RawDist>, out: &mut Vec<Implausible>) {
    match d {
        None => {}
        Some(RawDist::Value(x)) => check(range, key, *x, out),
        Some(RawDist::Table(t)) => {
            for (name, v) in [("mean", t.mean), ("min", t.min), ("max", t.max)] {
                if let Some(v) = v {
                    check(range, key.key(name), v, out);
                }
            }
        }
    }
}

/// An exposure at or below this (s) warns: 8 meant as hours reads as 8 s.
pub const SHORTEST_EXPOSURE_S: f64 = 24.0;

fn exposure(key: KeyPath, excitation: &Option<super::spec::RawExcitation>, out: &mut Vec<Implausible>) {
    let Some(d) = excitation.as_ref().and_then(|e| e.duration_s) else {
        return;
    };
    if d.is_finite() && d > 0.0 && d <= SHORTEST_EXPOSURE_S {
        out.push(Implausible {
            key: key.key("duration_s"),
            message: format!(
                "{} s is implausibly short for a daily exposure (at most {SHORTEST_EXPOSURE_S} s): hours? (8 h = 28800 s)",
                crate::number::Short(d)
            ),
            refuse: false,
        });
    }
}

fn option(range: &Range, key: KeyPath, v: Option<f64>, out: &mut Vec<Implausible>) {
    if let Some(v) = v {
        check(range, key, v, out);
    }
}

/// Every implausible value of a study, in the order of its sections.
pub fn implausible(raw: &RawStudy) -> Vec<Implausible> {
    let root = KeyPath::root();
    let mut out = Vec::new();
    if let Some(o) = &raw.occupant {
        check(
            &BODY_MASS,
            root.key("occupant").key("body_mass_kg"),
            o.body_mass_kg,
            &mut out,
        );
    }
    if let Some(p) = &raw.population {
        dist(
            &BODY_MASS,
            root.key("population").key("body_mass_kg"),
            &p.body_mass_kg,
            &mut out,
        );
    }
    if let Some(f) = &raw.foam {
        let at = root.key("foam");
        check(&DENSITY, at.key("density_kg_per_m3"), f.density_kg_per_m3, &mut out);
        if let Some(top) = f.static_curve.stress_pa.iter().copied().reduce(f64::max) {
            check(&CURVE_STRESS, at.key("static_curve").key("stress_pa"), top, &mut out);
        }
        for (i, row) in f.dynamic.iter().enumerate() {
            let at = at.key("dynamic").index(i);
            let before = out.len();
            check(&MODULUS, at.key("k_pa"), row.k_pa, &mut out);
            check(&MODULUS, at.key("c1_pa"), row.c1_pa, &mut out);
            if out.len() > before + 1 {
                break; // one row tells the slip; the rest would repeat it
            }
        }
    }
    if let Some(s) = &raw.seat {
        let at = root.key("seat");
        option(&THICKNESS, at.key("thickness_m"), s.thickness_m, &mut out);
        option(&AREA, at.key("contact_area_m2"), s.contact_area_m2, &mut out);
        option(&DENSITY, at.key("density_kg_per_m3"), s.density_kg_per_m3, &mut out);
        check(&PLATE_MASS, at.key("plate_mass_kg"), s.plate_mass_kg, &mut out);
    }
    exposure(root.key("excitation"), &raw.excitation, &mut out);
    for (i, c) in raw.case.iter().enumerate() {
        let at = root.key("case").index(i);
        exposure(at.key("excitation"), &c.excitation, &mut out);
        option(&THICKNESS, at.key("thickness_m"), c.thickness_m, &mut out);
        option(&AREA, at.key("contact_area_m2"), c.contact_area_m2, &mut out);
        option(&DENSITY, at.key("density_kg_per_m3"), c.density_kg_per_m3, &mut out);
        option(&PLATE_MASS, at.key("plate_mass_kg"), c.plate_mass_kg, &mut out);
    }
    if let Some(d) = &raw.design {
        let at = root.key("design");
        variable(&THICKNESS, at.key("thickness_m"), &d.thickness_m, &mut out);
        variable(&AREA, at.key("contact_area_m2"), &d.contact_area_m2, &mut out);
        variable(&DENSITY, at.key("density_kg_per_m3"), &d.density_kg_per_m3, &mut out);
        variable(&PLATE_MASS, at.key("plate_mass_kg"), &d.plate_mass_kg, &mut out);
        for (i, p) in d.point.iter().enumerate() {
            let at = at.key("point").index(i);
            option(&THICKNESS, at.key("thickness_m"), p.thickness_m, &mut out);
            option(&AREA, at.key("contact_area_m2"), p.contact_area_m2, &mut out);
            option(&DENSITY, at.key("density_kg_per_m3"), p.density_kg_per_m3, &mut out);
            option(&PLATE_MASS, at.key("plate_mass_kg"), p.plate_mass_kg, &mut out);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn found(v: f64, range: &Range) -> Option<Implausible> {
        let mut out = Vec::new();
        check(range, KeyPath::root().key("seat").key("thickness_m"), v, &mut out);
        out.pop()
    }

    #[test]
    fn unit_slips_are_named_and_impossible_values_refused() {
        assert_eq!(found(0.1, &THICKNESS), None);
        let w = found(0.8, &THICKNESS).unwrap();
        assert!(!w.refuse);
        assert!(
            w.message
                .contains("0.8 m is implausible for a cushion thickness (above 0.3 m)"),
            "{}",
            w.message
        );
        assert!(w.message.contains("in mm"), "{}", w.message);
        let e = found(80.0, &THICKNESS).unwrap();
        assert!(
            e.refuse
                && e.message
                    .starts_with("80 m is not a cushion thickness any seat can have"),
            "{}",
            e.message
        );
        assert!(found(26.0, &CURVE_STRESS).unwrap().message.contains("kPa"));
        assert!(found(0.04, &DENSITY).unwrap().message.contains("g/cm³"));
        assert!(found(165.0 * 1000.0, &BODY_MASS).unwrap().refuse);
        assert!(!found(300.0, &BODY_MASS).unwrap().refuse);
        assert_eq!(found(-1.0, &THICKNESS), None, "left to the model's rules");
    }

    #[test]
    fn an_exposure_of_hours_written_as_seconds_warns() {
        let at = |d: f64| {
            let raw: RawStudy = toml::from_str(&format!(
                "[study]\nname = \"x\"\nkind = \"evaluate\"\n[excitation]\nspectrum = \"flat\"\nduration_s = {d:?}\n"
            ))
            .unwrap();
            implausible(&raw)
        };
        let w = at(8.0);
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].key.to_string(), "excitation.duration_s");
        assert!(!w[0].refuse);
        assert_eq!(
            w[0].message,
            "8 s is implausibly short for a daily exposure (at most 24 s): hours? (8 h = 28800 s)"
        );
        assert!(at(28800.0).is_empty());
        assert!(at(25.0).is_empty());
    }
}
