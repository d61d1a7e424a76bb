//! Libraries of foams, occupants and populations: `from = "foams/pu40.toml"` in a study's
//! `[foam]`, `[occupant]` or `[population]` table, or in a seat test's `[[person]]` (an occupant
//! file).
//!
//! The included file holds one table of the same name (`[foam]` in a foam file, with its
//! `[[foam.dynamic]]` rows and `static_curve`); its path is relative to the study file. Keys given
//! beside `from` override the file's: a value replaces the file's value, a table is merged key by
//! key (so `[population.body_mass_kg] mean = 82.0` keeps the file's standard deviation), an array
//! (the foam's `dynamic` rows, a population's branches) replaces the file's whole array.
//!
//! Every error names the file that holds the offending value: a key the study gives (or
//! overrides) is reported at the study's line, a key that came from the included file at that
//! file's line (the two documents share key paths, since the included file's table has the
//! section's name). An included file cannot include another.
//!
//! The texts and SHA-256 of the included files travel with the study ([`IncludedSource`],
//! written to every Parquet file as `seatopt.study_includes`), so that a results folder still
//! rebuilds its study when the library has changed or is not at hand.

use super::error::{KeyPath, StudyError};
use super::locate;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The study sections that may name a file to start from.
pub const INCLUDABLE: [&str; 3] = ["foam", "occupant", "population"];

/// One file a study includes, as it was read.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct IncludedSource {
    /// The section that includes it: `foam`, `occupant` or `population`, or `person[i]` (a seat
    /// test's person, from an occupant file).
    pub section: String,
    /// `from` as the study writes it.
    pub from: String,
    /// The file read: `from` relative to the study file's folder.
    pub path: PathBuf,
    /// Its text and the text's SHA-256 (lower-case hex).
    pub text: String,
    pub sha256: String,
}

/// Where included files are read from.
#[derive(Debug, Clone, Copy)]
pub enum Library<'a> {
    /// The files on disk, relative to the study file.
    Disk,
    /// Copies stored with results (a folder's metadata), found by section and `from`.
    Stored(&'a [IncludedSource]),
}

/// Lower-case hex SHA-256 of `text`.
pub fn sha256_hex(text: &str) -> String {
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The included files a results file stores under `seatopt.study_includes`; none when the key
/// is absent (results written before studies could include files).
pub fn from_metadata(json: Option<&str>) -> Result<Vec<IncludedSource>, String> {
    json.map_or(Ok(Vec::new()), |j| {
        serde_json::from_str(j).map_err(|e| format!("seatopt.study_includes is not a list of included files: {e}"))
    })
}

/// Replaces each `from` of `doc` by the included table merged with the keys beside it; returns
/// the files read, in section order (none for a study without `from`).
pub fn resolve(
    study_path: &Path,
    study_text: &str,
    doc: &mut toml::Table,
    library: Library<'_>,
) -> Result<Vec<IncludedSource>, StudyError> {
    let mut included = Vec::new();
    for section in INCLUDABLE {
        let Some(table) = doc.get_mut(section).and_then(toml::Value::as_table_mut) else {
            continue;
        };
        let at = KeyPath::root().key(section);
        if let Some(inc) = include_into(study_path, study_text, table, &at, section, section, library)? {
            included.push(inc);
        }
    }
    // A seat test's persons: `[[person]] from = "occupants/…"` starts from an occupant file.
    if let Some(persons) = doc.get_mut(PERSON).and_then(toml::Value::as_array_mut) {
        for (i, person) in persons.iter_mut().enumerate() {
            let Some(table) = person.as_table_mut() else {
                continue;
            };
            let at = KeyPath::root().key(PERSON).index(i);
            let stored = format!("{PERSON}[{i}]");
            if let Some(inc) = include_into(study_path, study_text, table, &at, "occupant", &stored, library)? {
                included.push(inc);
            }
        }
    }
    // Foams as a design choice: `[design] foam = ["foams/pu40.toml", …]` (each a path, or a
    // table with `from` and keys beside it), and a case's own foam: `[[case]] foam = { from = … }`.
    if let Some(choices) = doc
        .get_mut("design")
        .and_then(toml::Value::as_table_mut)
        .and_then(|d| d.get_mut("foam"))
        .and_then(toml::Value::as_array_mut)
    {
        for (j, choice) in choices.iter_mut().enumerate() {
            let at = KeyPath::root().key("design").key("foam").index(j);
            let stored = format!("design.foam[{j}]");
            if let Some(inc) = include_value(study_path, study_text, choice, &at, &stored, library)? {
                included.push(inc);
            }
        }
    }
    if let Some(cases) = doc.get_mut("case").and_then(toml::Value::as_array_mut) {
        for (i, case) in cases.iter_mut().enumerate() {
            let Some(foam) = case.as_table_mut().and_then(|c| c.get_mut("foam")) else {
                continue;
            };
            let at = KeyPath::root().key("case").index(i).key("foam");
            let stored = format!("case[{i}].foam");
            if let Some(inc) = include_value(study_path, study_text, foam, &at, &stored, library)? {
                included.push(inc);
            }
        }
    }
    Ok(included)
}

/// A foam given where a study may name a foam file: a path (the file's `[foam]` as it is) or a
/// table with `from` (and keys beside it); a table without `from` is the foam itself.
fn include_value(
    study_path: &Path,
    study_text: &str,
    value: &mut toml::Value,
    at: &KeyPath,
    stored: &str,
    library: Library<'_>,
) -> Result<Option<IncludedSource>, StudyError> {
    if let toml::Value::String(from) = value {
        let mut table = toml::Table::new();
        table.insert("from".to_owned(), toml::Value::String(std::mem::take(from)));
        *value = toml::Value::Table(table);
    }
    match value.as_table_mut() {
        Some(table) => include_into(study_path, study_text, table, at, "foam", stored, library),
        None => Ok(None),
    }
}

/// The array of tables whose entries may name an occupant file: a seat test's `[[person]]`.
pub const PERSON: &str = "person";

/// Replaces `table`'s `from` (at key path `at`) by the `[file_section]` table of the file it
/// names, merged with the keys beside it; `stored` names the copy in a results folder's metadata.
fn include_into(
    study_path: &Path,
    study_text: &str,
    table: &mut toml::Table,
    at: &KeyPath,
    file_section: &str,
    stored: &str,
    library: Library<'_>,
) -> Result<Option<IncludedSource>, StudyError> {
    let Some(from) = table.remove("from") else {
        return Ok(None);
    };
    let key = at.key("from");
    let study_error = |rule: String| StudyError::Invalid {
        path: study_path.to_owned(),
        line: locate::line_of_key(study_text, &key),
        key: key.to_string(),
        rule,
    };
    let Some(from) = from.as_str().map(str::to_owned) else {
        return Err(study_error(format!(
            "must be the path (a string) of a TOML file holding a [{file_section}] table, relative to the study file"
        )));
    };
    let path = study_path.parent().unwrap_or(Path::new(".")).join(&from);
    let text = match library {
        Library::Disk => {
            std::fs::read_to_string(&path).map_err(|e| study_error(format!("cannot read {}: {e}", path.display())))?
        }
        Library::Stored(copies) => copies
            .iter()
            .find(|s| s.section == stored && s.from == from)
            .map(|s| s.text.clone())
            .ok_or_else(|| {
                study_error(format!(
                    "the results' metadata holds no copy of {from} (seatopt.study_includes)"
                ))
            })?,
    };
    let mut merged = included_table(&path, &text, file_section)?;
    merge(&mut merged, std::mem::take(table));
    *table = merged;
    Ok(Some(IncludedSource {
        section: stored.to_owned(),
        from,
        sha256: sha256_hex(&text),
        path,
        text,
    }))
}

/// The `[section]` table of an included file, checked to be all the file holds.
fn included_table(path: &Path, text: &str, section: &str) -> Result<toml::Table, StudyError> {
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| locate::syntax_error(path, text, &e))?;
    let invalid = |key: KeyPath, rule: String| StudyError::Invalid {
        path: path.to_owned(),
        line: locate::line_of_key(text, &key),
        key: key.to_string(),
        rule,
    };
    if let Some(other) = doc.keys().find(|k| k.as_str() != section) {
        return Err(invalid(
            KeyPath::root().key(other),
            format!("an included {section} file holds one [{section}] table and nothing else"),
        ));
    }
    let Some(toml::Value::Table(table)) = doc.remove(section) else {
        return Err(StudyError::Invalid {
            path: path.to_owned(),
            line: None,
            key: section.to_owned(),
            rule: format!("an included {section} file must hold a [{section}] table"),
        });
    };
    if table.contains_key("from") {
        return Err(invalid(
            KeyPath::root().key(section).key("from"),
            "an included file cannot include another (give the keys here instead)".to_owned(),
        ));
    }
    Ok(table)
}

/// `over` merged into `base`: tables key by key, anything else replaced.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The key path a stored section names (`foam`, `person[2]`, `case[1].foam`, `design.foam[0]`).
fn section_path(section: &str) -> KeyPath {
    let mut path = KeyPath::root();
    for part in section.split('.') {
        let mut pieces = part.split('[');
        if let Some(key) = pieces.next().filter(|k| !k.is_empty()) {
            path = path.key(key);
        }
        for index in pieces {
            if let Ok(i) = index.trim_end_matches(']').parse::<usize>() {
                path = path.index(i);
            }
        }
    }
    path
}

/// The table an included file of `section` holds: `[occupant]` for a seat test's persons, else
/// the section's own last key (`foam` for `case[1].foam`).
fn file_section(section: &KeyPath) -> String {
    let last = section.segments().filter_map(Result::ok).last().unwrap_or_default();
    if last == PERSON { "occupant" } else { last }.to_owned()
}

/// The included file that holds the value at `key`, if it came from one (the key lies in an
/// included section and the study itself does not give it, nor a value that holds it), with the
/// key as that file writes it (`case[1].foam.dynamic[0].k_pa` is `foam.dynamic[0].k_pa` there).
pub fn origin<'a>(
    includes: &'a [IncludedSource],
    study_text: &str,
    key: &KeyPath,
) -> Option<(&'a IncludedSource, KeyPath)> {
    let doc: toml::Value = toml::Value::Table(toml::from_str(study_text).ok()?);
    let segments: Vec<_> = key.segments().collect();
    for include in includes {
        let prefix = section_path(&include.section);
        let prefix_segments: Vec<_> = prefix.segments().collect();
        if segments.len() <= prefix_segments.len() || segments[..prefix_segments.len()] != prefix_segments[..] {
            continue;
        }
        // The study's own value of the section (a path string: everything in it is the file's).
        let mut value = &doc;
        for segment in &prefix_segments {
            value = match (segment, value) {
                (Ok(k), toml::Value::Table(t)) => t.get(*k)?,
                (Err(i), toml::Value::Array(a)) => a.get(*i)?,
                _ => return None,
            };
        }
        let rest = &segments[prefix_segments.len()..];
        let mut in_file = KeyPath::root().key(&file_section(&prefix));
        for segment in rest {
            in_file = match segment {
                Ok(k) => in_file.key(k),
                Err(i) => in_file.index(*i),
            };
        }
        if value.is_str() {
            return Some((include, in_file)); // a path: the whole table is the file's
        }
        for segment in rest {
            match (segment, value) {
                (Ok(k), toml::Value::Table(t)) => match t.get(*k) {
                    None => return Some((include, in_file)),
                    Some(v) => value = v,
                },
                _ => return None, // inside an array or a value the study gave
            }
        }
        return None; // the study gives the value itself
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn keys_beside_from_override_tables_merge_and_arrays_replace() {
        let dir = tempfile::tempdir().unwrap();
        write(
            dir.path(),
            "lib/p.toml",
            "[population]\nsize = 10\nbody_mass_kg = { mean = 78.0, sd = 12.0 }\n[[population.branch]]\nmass_fraction = 0.5\n",
        );
        let study = "[population]\nfrom = \"lib/p.toml\"\nsize = 20\n[population.body_mass_kg]\nmean = 82.0\n";
        let path = write(dir.path(), "s.toml", study);
        let mut doc: toml::Table = toml::from_str(study).unwrap();
        let inc = resolve(&path, study, &mut doc, Library::Disk).unwrap();
        let p = doc["population"].as_table().unwrap();
        assert!(!p.contains_key("from"));
        assert_eq!(p["size"].as_integer(), Some(20));
        assert_eq!(p["body_mass_kg"]["mean"].as_float(), Some(82.0));
        assert_eq!(p["body_mass_kg"]["sd"].as_float(), Some(12.0));
        assert_eq!(p["branch"].as_array().unwrap().len(), 1);
        assert_eq!(inc.len(), 1);
        assert_eq!(inc[0].from, "lib/p.toml");
        assert_eq!(inc[0].sha256, sha256_hex(&inc[0].text));
        // Where each key came from.
        let at = |k: &[&str]| {
            let mut key = KeyPath::root();
            for s in k {
                key = key.key(s);
            }
            origin(&inc, study, &key).map(|(i, _)| i.from.clone())
        };
        assert_eq!(at(&["population", "size"]), None);
        assert_eq!(at(&["population", "body_mass_kg", "mean"]), None);
        assert_eq!(at(&["population", "body_mass_kg", "sd"]).as_deref(), Some("lib/p.toml"));
        assert_eq!(at(&["population", "branch"]).as_deref(), Some("lib/p.toml"));
        assert_eq!(at(&["population"]), None);
        // The stored copy resolves the same without the file.
        std::fs::remove_file(dir.path().join("lib/p.toml")).unwrap();
        let mut again: toml::Table = toml::from_str(study).unwrap();
        let stored = resolve(&path, study, &mut again, Library::Stored(&inc)).unwrap();
        assert_eq!(again, doc);
        assert_eq!(stored, inc);
        let mut missing: toml::Table = toml::from_str(study).unwrap();
        let e = resolve(&path, study, &mut missing, Library::Disk)
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml:2: key `population.from`: cannot read"), "{e}");
    }

    #[test]
    fn bad_included_files_are_named_with_their_line() {
        let dir = tempfile::tempdir().unwrap();
        let study = "[foam]\nfrom = \"f.toml\"\n";
        let path = write(dir.path(), "s.toml", study);
        for (text, expected) in [
            (
                "[foam]\nname = \"x\"\n[occupant]\nbody_mass_kg = 1.0\n",
                "f.toml:3: key `occupant`: an included foam file holds one [foam] table",
            ),
            ("[foam]\nname = \n", "f.toml:2"),
            (
                "[foam]\nfrom = \"g.toml\"\n",
                "f.toml:2: key `foam.from`: an included file cannot include another",
            ),
            (
                "name = \"x\"\n",
                "f.toml:1: key `name`: an included foam file holds one [foam] table",
            ),
            ("", "f.toml: key `foam`: an included foam file must hold a [foam] table"),
        ] {
            write(dir.path(), "f.toml", text);
            let mut doc: toml::Table = toml::from_str(study).unwrap();
            let e = resolve(&path, study, &mut doc, Library::Disk).unwrap_err().to_string();
            assert!(e.contains(expected), "{text:?}: {e}");
        }
        let study = "[foam]\nfrom = 3\n";
        let mut doc: toml::Table = toml::from_str(study).unwrap();
        let e = resolve(&path, study, &mut doc, Library::Disk).unwrap_err().to_string();
        assert!(e.contains("key `foam.from`: must be the path (a string)"), "{e}");
    }
}
