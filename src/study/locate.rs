//! Finding keys and lines in a study document, so that errors found after parsing still point at
//! the line that holds the offending value.

use super::error::KeyPath;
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
    let doc = DeTable::parse(text).ok()?;
    find_in_table(doc.get_ref(), offset, &KeyPath::root()).map(|p| p.to_string())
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
    fn finds_key_at_offset() {
        let off = DOC.find("-1").unwrap();
        assert_eq!(key_at(DOC, off).as_deref(), Some("case[1].thickness_m"));
        assert_eq!(line_of(DOC, off), 9);
    }
}
