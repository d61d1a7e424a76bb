//! Finding keys and lines in a study document, so that errors found after parsing still point at
//! the line that holds the offending value, and the key a case's foam error is about.

use super::error::KeyPath;
use super::{Case, CushionDesign, PreStrain};
use crate::foam::{Foam, FoamError};
use toml::de::{DeTable, DeValue};

/// 1-based line number of byte `offset` in `text`.
pub fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Line of the value at `path`, or of the deepest part of the path that exists; `None` when not
/// even the first key is in the document.
pub fn line_of_key(text: &str, path: &KeyPath) -> Option<usize> {
    let doc = DeTable::parse(text).ok()?;
    let mut span = None;
    let mut table: Option<&DeTable> = Some(doc.get_ref());
    let mut value: Option<&DeValue> = None;
    for seg in path.segments() {
        match seg {
            Ok(key) => {
                let Some((k, v)) = table
                    .take()
                    .and_then(|t| t.iter().find(|(k, _)| k.get_ref().as_ref() == key))
                else {
                    break;
                };
                span = Some(if matches!(v.get_ref(), DeValue::Table(_) | DeValue::Array(_)) {
                    k.span()
                } else {
                    v.span()
                });
                value = Some(v.get_ref());
            }
            Err(index) => {
                let Some(item) = (match value {
                    Some(DeValue::Array(items)) => items.get(index),
                    _ => None,
                }) else {
                    break;
                };
                if !item.span().is_empty() {
                    span = Some(item.span());
                }
                value = Some(item.get_ref());
            }
        }
        table = match value {
            Some(DeValue::Table(t)) => Some(t),
            _ => None,
        };
    }
    span.map(|s| line_of(text, s.start))
}

/// Dotted key path of the innermost key or value whose span holds byte `offset`.
pub fn key_at(text: &str, offset: usize) -> Option<String> {
    key_path_at(text, offset).map(|p| p.to_string())
}

/// The error of a TOML parse or deserialisation of `text` (the file at `path`), with its line,
/// key and an [`explain_syntax`]ed message.
pub fn syntax_error(path: &std::path::Path, text: &str, e: &toml::de::Error) -> super::StudyError {
    let offset = e.span().map(|s| s.start);
    let line = offset.map(|o| line_of(text, o));
    let key = offset.and_then(|o| key_at(text, o));
    let line_text = line.and_then(|l| text.lines().nth(l - 1));
    super::StudyError::Syntax {
        path: path.to_owned(),
        line,
        message: explain_syntax(e.message().trim(), key.as_deref(), line_text),
        key,
    }
}

/// A parser message made more helpful: an unknown key or table gets "did you mean" the nearest
/// allowed name, a duplicate key is named. `key` is the dotted path the error is at, `line_text`
/// the line of the document it points to.
pub fn explain_syntax(message: &str, key: Option<&str>, line_text: Option<&str>) -> String {
    if let Some(rest) = message.strip_prefix("unknown field `")
        && let Some((name, expected)) = rest.split_once("`, expected one of ")
    {
        let allowed: Vec<&str> = expected.split(", ").map(|a| a.trim_matches('`')).collect();
        let top_level = key.is_some_and(|k| !k.contains('.') && !k.contains('['));
        let nearest = nearest(name, &allowed);
        return match (top_level, nearest) {
            (true, Some(n)) => format!("unknown table [{name}]; did you mean [{n}]? (tables: {expected})"),
            (true, None) => format!("unknown table [{name}] (tables: {expected})"),
            (false, Some(n)) => format!("unknown key `{name}`; did you mean `{n}`? (keys here: {expected})"),
            (false, None) => format!("unknown key `{name}` (keys here: {expected})"),
        };
    }
    if message.starts_with("duplicate key")
        && let Some(line) = line_text
    {
        let line = line.trim();
        let name = if line.starts_with('[') {
            format!("[{}]", line.trim_matches(|c| c == '[' || c == ']'))
        } else {
            format!("`{}`", line.split('=').next().unwrap_or(line).trim())
        };
        return format!("duplicate key {name}: it is given twice in the same table; keep one");
    }
    message.to_owned()
}

/// The allowed name nearest to `name`: an edit distance of at most a third of its length (at
/// least 1, at most 3), or one being a prefix of the other (`min` for `min_hz`).
fn nearest<'a>(name: &str, allowed: &[&'a str]) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).clamp(1, 3);
    allowed
        .iter()
        .map(|a| (edit_distance(name, a), *a))
        .filter(|(d, a)| *d <= limit || (name.len() >= 3 && (a.starts_with(name) || name.starts_with(a))))
        .min_by_key(|(d, _)| *d)
        .map(|(_, a)| a)
}

/// Levenshtein distance (insertions, deletions and substitutions of one character each).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut current = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != *cb);
            current[j + 1] = substitution.min(previous[j + 1] + 1).min(current[j] + 1);
        }
        previous = current;
    }
    previous[b.len()]
}

/// The key path of the innermost key or value whose span holds byte `offset`.
pub fn key_path_at(text: &str, offset: usize) -> Option<KeyPath> {
    let doc = DeTable::parse(text).ok()?;
    find_in_table(doc.get_ref(), offset, &KeyPath::root())
}

fn holds(span: std::ops::Range<usize>, offset: usize) -> bool {
    span.start <= offset && offset < span.end.max(span.start + 1)
}

/// A table's header span does not cover its body, so every child is searched, not only those
/// whose span holds the offset.
fn find_in_table(table: &DeTable, offset: usize, at: &KeyPath) -> Option<KeyPath> {
    for (k, v) in table.iter() {
        let here = at.key(k.get_ref().as_ref());
        if let Some(deeper) = find_in_value(v.get_ref(), offset, &here) {
            return Some(deeper);
        }
        if holds(k.span(), offset) || holds(v.span(), offset) {
            return Some(here);
        }
    }
    None
}

fn find_in_value(value: &DeValue, offset: usize, at: &KeyPath) -> Option<KeyPath> {
    match value {
        DeValue::Table(t) => find_in_table(t, offset, at),
        DeValue::Array(items) => items.iter().enumerate().find_map(|(i, item)| {
            let here = at.index(i);
            find_in_value(item.get_ref(), offset, &here).or_else(|| holds(item.span(), offset).then_some(here))
        }),
        _ => None,
    }
}

/// Whether `text` gives the value at `path` itself (not only a table above it).
pub fn has_key(text: &str, path: &KeyPath) -> bool {
    let Ok(doc) = toml::from_str::<toml::Table>(text) else {
        return false;
    };
    let mut value: Option<&toml::Value> = None;
    let mut table = Some(&doc);
    for seg in path.segments() {
        value = match seg {
            Ok(key) => table.and_then(|t| t.get(key)),
            Err(index) => value.and_then(|v| v.as_array()).and_then(|a| a.get(index)),
        };
        let Some(v) = value else {
            return false;
        };
        table = v.as_table();
    }
    value.is_some()
}

/// The key that caused a foam error at the operating point of `case` (its cushion `design`, the
/// seat load `load_n`), and the rule to tell there.
///
/// A value is blamed where the study gives it: the case's own key when the case overrides
/// `[seat]`, else `[seat]`'s. A pre-strain computed from the seat load (`pre_strain = "auto"`)
/// and a seat stress outside the static curve follow from the contact area and the density
/// together: the density is blamed when it was given and the foam's own density would have put
/// the operating point inside the foam's data (a density slip, such as 400 for 40 kg/m³), the
/// contact area otherwise.
pub(crate) fn foam_error_key(
    text: &str,
    case: &Case,
    design: &CushionDesign,
    foam: &Foam,
    load_n: f64,
    e: &FoamError,
) -> (KeyPath, String) {
    let given_at = |key: &str| {
        let own = case.key.key(key);
        if has_key(text, &own) {
            own
        } else {
            KeyPath::root().key("seat").key(key)
        }
    };
    let reference = foam.reference_density_kg_per_m3();
    let stress_pa = load_n / design.contact_area_m2;
    let density = design.density_kg_per_m3;
    // The density is the cause when the foam's own density resolves the operating point.
    let density_slip = density != reference
        && foam.pre_strain(stress_pa, reference).is_ok_and(|pre| {
            let axis = foam.table().pre_strains();
            !matches!(e, FoamError::OutsideTable { quantity, .. } if *quantity == "pre_strain")
                || (axis[0]..=axis[axis.len() - 1]).contains(&pre)
        });
    let by_density = || {
        (
            given_at("density_kg_per_m3"),
            format!(
                "density_kg_per_m3 = {} kg/m³ (the foam's own is {} kg/m³) scales the static curve the pre-strain \
                 is read from: {e}",
                crate::number::Short(density),
                crate::number::Short(reference)
            ),
        )
    };
    let by_area = |why: String| (given_at("contact_area_m2"), why);
    match e {
        FoamError::StressOutsideCurve { .. } if density_slip => by_density(),
        FoamError::StressOutsideCurve { .. } => by_area(format!(
            "seat load {load_n:.1} N over contact_area_m2 = {} m² gives a static stress outside the foam's static \
             curve: {e}",
            design.contact_area_m2
        )),
        FoamError::OutsideTable { quantity, .. } if *quantity == "pre_strain" => match design.pre_strain {
            PreStrain::Given(_) => (given_at("pre_strain"), e.to_string()),
            PreStrain::Auto if density_slip => by_density(),
            PreStrain::Auto => by_area(format!(
                "the pre-strain follows from the seat load {load_n:.1} N over contact_area_m2 = {} m²: {e}",
                design.contact_area_m2
            )),
        },
        FoamError::OutsideTable { quantity, .. } => (given_at(quantity), e.to_string()),
        _ => (given_at("density_kg_per_m3"), e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "[study]\nname = \"x\"\n\n[[case]]\nname = \"a\"\n\n[[case]]\nname = \"b\"\nthickness_m = -1\n";

    #[test]
    fn finds_lines_of_nested_keys() {
        let p = KeyPath::root().key("case").index(1).key("thickness_m");
        assert_eq!(line_of_key(DOC, &p), Some(9));
        assert_eq!(line_of_key(DOC, &KeyPath::root().key("study").key("name")), Some(2));
        assert_eq!(line_of_key(DOC, &KeyPath::root().key("nothing")), None);
        // A key the case does not set falls back to the case's own line.
        assert_eq!(
            line_of_key(DOC, &KeyPath::root().key("case").index(0).key("thickness_m")),
            Some(4)
        );
    }

    #[test]
    fn knows_which_keys_a_document_gives() {
        assert!(has_key(DOC, &KeyPath::root().key("case").index(1).key("thickness_m")));
        assert!(!has_key(DOC, &KeyPath::root().key("case").index(0).key("thickness_m")));
        assert!(!has_key(DOC, &KeyPath::root().key("case").index(2)));
        assert!(has_key(DOC, &KeyPath::root().key("study")));
    }

    #[test]
    fn finds_key_at_offset() {
        let off = DOC.find("-1").unwrap();
        assert_eq!(key_at(DOC, off).as_deref(), Some("case[1].thickness_m"));
        assert_eq!(line_of(DOC, off), 9);
    }
}
