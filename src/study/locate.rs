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
