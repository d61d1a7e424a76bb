//! Messages about a study generated from Python dicts, told in the caller's terms.
//!
//! The functions of the module write the dicts they are given into a study (in memory, or a
//! temporary file for `simulate`) and check it with the library. The library's errors and
//! warnings name that study's file, line and dotted key (`<python arguments>:7: key
//! `seat.plate_mass_kg``), which the caller never wrote. [`Generated`] turns them into the
//! argument and key the caller passed: `seat["plate_mass_kg"]: must be a finite number >= 0, got
//! -1`, and for a warning the value too (`seat["thickness_m"] = 1.0: …`). The rule text is kept
//! as the library wrote it. A key that came from a file the dict names with `from = "…"` keeps
//! that file and line, which the caller did write.

use std::path::{Path, PathBuf};

use seatopt::study::{StudyError, StudyWarning};

/// The Python argument that stands for the study's `section`: the tables the module generates
/// (`[[case]]`, `[signal]`) are the caller's seat and signal.
fn argument(section: &str) -> &str {
    match section {
        // The module's only case is the seat (rigid, or the one [seat] of the dicts).
        "case" => "seat",
        // simulate's [signal] is the array it was given.
        "signal" => "acceleration_m_s2",
        other => other,
    }
}

/// One segment of a dotted key path as the library prints it (`branch[1]`, `mass_kg`).
enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

/// The segments of a dotted key path such as `occupant.branch[1].mass_kg`.
fn segments(key: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if !name.is_empty() {
            out.push(Segment::Key(name));
        }
        while let Some((index, after)) = rest.split_once(']') {
            match index.parse() {
                Ok(i) => out.push(Segment::Index(i)),
                Err(_) => out.push(Segment::Key(index)),
            }
            rest = after.strip_prefix('[').unwrap_or(after);
        }
    }
    out
}

/// The library's dotted key as Python subscripts of the argument that holds it:
/// `seat.plate_mass_kg` → `seat["plate_mass_kg"]`, `occupant.branch[1].mass_kg` →
/// `occupant["branch"][1]["mass_kg"]`, `case[0]` → `seat`.
pub fn python_key(key: &str) -> String {
    let parts = segments(key);
    let mut parts = parts.iter().peekable();
    let mut out = match parts.next() {
        Some(Segment::Key(section)) => argument(section).to_owned(),
        Some(Segment::Index(i)) => format!("[{i}]"),
        None => return key.to_owned(),
    };
    // The case index is the module's own (one generated case).
    if out == "seat" && matches!(parts.peek(), Some(Segment::Index(_))) {
        parts.next();
    }
    for part in parts {
        match part {
            Segment::Key(k) => out.push_str(&format!("[\"{k}\"]")),
            Segment::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// The rule without the `case "…": ` the library puts before a case's rule (the caller gave no
/// case).
fn without_case(rule: &str) -> &str {
    if let Some(rest) = rule.strip_prefix("case \"")
        && let Some((_, after)) = rest.split_once("\": ")
    {
        return after;
    }
    rule
}

/// A study the module generated from the caller's arguments: its path (as the library names it
/// in messages) and its tables.
pub struct Generated {
    pub path: PathBuf,
    pub doc: toml::Table,
}

impl Generated {
    /// The value the caller gave at the library's dotted `key`, as TOML writes it.
    fn value_at(&self, key: &str) -> Option<String> {
        let mut parts = segments(key).into_iter();
        let Some(Segment::Key(section)) = parts.next() else {
            return None;
        };
        let mut value = self.doc.get(section)?;
        for part in parts {
            value = match part {
                Segment::Key(k) => value.as_table()?.get(k)?,
                Segment::Index(i) => value.as_array()?.get(i)?,
            };
        }
        match value {
            toml::Value::Table(_) | toml::Value::Array(_) => None,
            v => Some(v.to_string()),
        }
    }

    /// `key` and where it is, in the caller's terms: the Python key, and the file and line when
    /// it came from a file the caller named (`from = "…"`).
    fn place(&self, path: &Path, line: Option<usize>, key: Option<&str>) -> String {
        let python = key.map(python_key);
        if path == self.path {
            return python.unwrap_or_else(|| "the arguments".to_owned());
        }
        let file = match line {
            Some(l) => format!("{}:{l}", path.display()),
            None => path.display().to_string(),
        };
        match python {
            Some(k) => format!("{k} (from {file})"),
            None => file,
        }
    }

    /// A `note: …` line the library appended to a rule (a warning in its display form), told in
    /// the caller's terms; other lines as they are.
    fn note(&self, line: &str) -> String {
        let generated = self.path.display().to_string();
        let Some(rest) = line
            .strip_prefix("note: ")
            .and_then(|r| r.strip_prefix(generated.as_str()))
        else {
            return line.to_owned();
        };
        // `[:LINE]: key `KEY`: MESSAGE`
        let rest = match rest.strip_prefix(':') {
            Some(r) => r.trim_start_matches(|c: char| c.is_ascii_digit()),
            None => rest,
        };
        let Some((key, message)) = rest.strip_prefix(": key `").and_then(|r| r.split_once("`: ")) else {
            return line.to_owned();
        };
        format!("note: {}: {message}", self.with_value(key))
    }

    /// The Python key with the value the caller gave (`seat["thickness_m"] = 1.0`).
    fn with_value(&self, key: &str) -> String {
        match self.value_at(key) {
            Some(v) => format!("{} = {v}", python_key(key)),
            None => python_key(key),
        }
    }

    /// The library's error in the caller's terms, keeping its rule.
    pub fn error_message(&self, e: &StudyError) -> String {
        match e {
            StudyError::Read { path, reason } if *path == self.path => {
                format!("the generated study cannot be read: {reason}")
            }
            StudyError::Read { .. } => e.to_string(),
            StudyError::Syntax {
                path,
                line,
                key,
                message,
            } => {
                format!("{}: {}", self.place(path, *line, key.as_deref()), self.rule(message))
            }
            StudyError::Invalid { path, line, key, rule } => {
                format!("{}: {}", self.place(path, *line, Some(key)), self.rule(rule))
            }
        }
    }

    /// A rule (and its notes) in the caller's terms.
    fn rule(&self, rule: &str) -> String {
        without_case(rule)
            .lines()
            .map(|l| self.note(l))
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// A warning in the caller's terms: the key, with its value when the caller gave it.
    pub fn warning_message(&self, w: &StudyWarning) -> String {
        let at = if w.path == self.path {
            self.with_value(&w.key)
        } else {
            self.place(&w.path, w.line, Some(&w.key))
        };
        format!("{at}: {}", w.message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn generated() -> Generated {
        Generated {
            path: PathBuf::from("<python arguments>"),
            doc: toml::from_str("[seat]\nthickness_m = 1.0\n[occupant]\nbranch = [{ mass_kg = 3.0 }]\n").unwrap(),
        }
    }

    #[test]
    fn dotted_keys_become_python_subscripts() {
        assert_eq!(python_key("seat.plate_mass_kg"), "seat[\"plate_mass_kg\"]");
        assert_eq!(
            python_key("occupant.branch[1].mass_kg"),
            "occupant[\"branch\"][1][\"mass_kg\"]"
        );
        assert_eq!(python_key("case[0]"), "seat");
        assert_eq!(python_key("case[0].thickness_m"), "seat[\"thickness_m\"]");
        assert_eq!(python_key("signal.path"), "acceleration_m_s2[\"path\"]");
        assert_eq!(python_key("foam"), "foam");
    }

    #[test]
    fn errors_name_the_argument_not_the_generated_file() {
        let g = generated();
        let e = StudyError::Invalid {
            path: g.path.clone(),
            line: Some(3),
            key: "case[0].contact_area_m2".into(),
            rule: "case \"python\": too small\nnote: <python arguments>:2: key `seat.thickness_m`: 1 m is implausible"
                .into(),
        };
        assert_eq!(
            g.error_message(&e),
            "seat[\"contact_area_m2\"]: too small\nnote: seat[\"thickness_m\"] = 1.0: 1 m is implausible"
        );
        let included = StudyError::Invalid {
            path: PathBuf::from("foams/x.toml"),
            line: Some(9),
            key: "foam.density_kg_per_m3".into(),
            rule: "must be > 0".into(),
        };
        assert_eq!(
            g.error_message(&included),
            "foam[\"density_kg_per_m3\"] (from foams/x.toml:9): must be > 0"
        );
        let w = StudyWarning {
            path: g.path.clone(),
            line: Some(2),
            key: "occupant.branch[0].mass_kg".into(),
            message: "heavy".into(),
        };
        assert_eq!(
            g.warning_message(&w),
            "occupant[\"branch\"][0][\"mass_kg\"] = 3.0: heavy"
        );
    }
}
