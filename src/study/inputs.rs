//! The data files a study reads: a CSV `[signal]` record, a PSD table (`spectrum = "csv"`), a
//! subject table (`[population] subjects`) and the lab data of an identification study
//! (`[identify] data`).
//!
//! Each is read once, while the study is checked, through [`InputReader::read`], which records it
//! as an [`InputFile`]: the study key that names it, the path as the study writes it, its text and
//! the text's SHA-256. The study's SHA-256 covers each input's hash (so a changed record is a
//! changed study, and `--resume` refuses it, naming the file: the per-file hashes travel in the
//! checkpoint and in the Parquet metadata as `seatopt.study_inputs`).
//!
//! A run stores every input with its results, under `DIR/inputs/` ([`InputFile::stored`]: the
//! path as written when it stays below the study's folder, else `inputs/outside/<file name>`), so
//! that `seatopt plot`, `merge` and `export` rebuild the study from the folder alone, from any
//! working directory and after the folder was moved ([`InputLibrary::Stored`]). A stored copy
//! whose SHA-256 differs from the metadata's is refused, naming it.

use super::include::sha256_hex;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::path::{Component, Path, PathBuf};

/// The folder of a results folder that holds the run's inputs.
pub const INPUTS_DIR: &str = "inputs";

/// One data file a study read.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputFile {
    /// The study key that names the file (`signal.path`, `case[1].excitation.path`,
    /// `population.subjects`, `identify.data`).
    pub key: String,
    /// The path as the study writes it.
    pub from: String,
    /// The file read: `from` relative to the study file's folder.
    pub path: PathBuf,
    /// SHA-256 of its text (lower-case hex).
    pub sha256: String,
    /// Where a results folder keeps its copy, relative to the folder (`inputs/...`).
    pub stored: String,
    /// Its text (not in the metadata: the copy under `inputs/` holds it).
    #[serde(skip)]
    pub text: String,
}

impl InputFile {
    /// The stored copies a results file lists under `seatopt.study_inputs`; none when the key is
    /// absent (results written before inputs were stored).
    pub fn from_metadata(json: Option<&str>) -> Result<Vec<InputFile>, String> {
        json.map_or(Ok(Vec::new()), |j| {
            serde_json::from_str(j).map_err(|e| format!("seatopt.study_inputs is not a list of input files: {e}"))
        })
    }
}

/// Where a copy of `from` goes below a folder: `from` itself when it names a file below it, else
/// `outside/<file name>`.
pub fn stored_name(from: &str) -> PathBuf {
    let p = Path::new(from);
    if !from.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_))) {
        return p.to_owned();
    }
    let file = p.file_name().map_or_else(|| "input".into(), |n| n.to_owned());
    Path::new("outside").join(file)
}

/// Where a study's data files are read from.
#[derive(Debug, Clone, Copy)]
pub enum InputLibrary<'a> {
    /// The files on disk, relative to the study file.
    Disk,
    /// The copies in a results folder (`dir`), as its metadata lists them; a file the list does
    /// not hold (results written before inputs were stored) is read from disk.
    Stored { dir: &'a Path, inputs: &'a [InputFile] },
}

/// Why an input could not be read.
#[derive(Debug, Clone, PartialEq)]
pub enum InputProblem {
    /// The file cannot be read (missing, unreadable, not UTF-8).
    Read { path: PathBuf, reason: String },
    /// A results folder's copy is not the file the run read.
    Changed {
        path: PathBuf,
        expected: String,
        found: String,
    },
}

impl std::fmt::Display for InputProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InputProblem::Read { path, reason } => write!(f, "cannot read {}: {reason}", path.display()),
            InputProblem::Changed { path, expected, found } => write!(
                f,
                "{} is not the file the run read (SHA-256 {found}, the results' metadata says {expected})",
                path.display(),
                expected = &expected[..expected.len().min(12)],
                found = &found[..found.len().min(12)],
            ),
        }
    }
}

/// Reads a study's inputs and keeps what it read.
#[derive(Debug)]
pub struct InputReader<'a> {
    library: InputLibrary<'a>,
    study_dir: PathBuf,
    read: RefCell<Vec<InputFile>>,
}

impl<'a> InputReader<'a> {
    /// A reader for the study at `study_path`.
    pub fn new(study_path: &Path, library: InputLibrary<'a>) -> Self {
        InputReader {
            library,
            study_dir: study_path.parent().unwrap_or(Path::new(".")).to_owned(),
            read: RefCell::new(Vec::new()),
        }
    }

    /// `from` relative to the study file's folder (absolute paths as they are).
    pub fn resolve(&self, from: &str) -> PathBuf {
        let p = Path::new(from);
        if p.is_absolute() {
            p.to_owned()
        } else {
            self.study_dir.join(p)
        }
    }

    /// The text of the file `from` names at `key`, recorded as one of the study's inputs; returns
    /// the resolved path (for messages) and the text.
    pub fn read(&self, key: &str, from: &str) -> Result<(PathBuf, String), InputProblem> {
        let path = self.resolve(from);
        let stored_copy = match self.library {
            InputLibrary::Disk => None,
            InputLibrary::Stored { dir, inputs } => inputs
                .iter()
                .find(|i| i.key == key && i.from == from)
                .map(|i| (dir.join(&i.stored), i.sha256.clone())),
        };
        let (read_path, expected) = match stored_copy {
            Some((copy, sha)) => (copy, Some(sha)),
            None => (path.clone(), None),
        };
        let text = std::fs::read_to_string(&read_path).map_err(|e| InputProblem::Read {
            path: read_path.clone(),
            reason: e.to_string(),
        })?;
        let sha256 = sha256_hex(&text);
        if let Some(expected) = expected
            && expected != sha256
        {
            return Err(InputProblem::Changed {
                path: read_path,
                expected,
                found: sha256,
            });
        }
        let mut read = self.read.borrow_mut();
        if !read.iter().any(|i| i.key == key && i.from == from) {
            let stored = unique_stored_name(&read, from, &sha256);
            read.push(InputFile {
                key: key.to_owned(),
                from: from.to_owned(),
                path: path.clone(),
                stored,
                sha256,
                text: text.clone(),
            });
        }
        Ok((path, text))
    }

    /// Every input read, in the order the study named them.
    pub fn into_inputs(self) -> Vec<InputFile> {
        self.read.into_inner()
    }
}

/// `inputs/<stored name>` for `from`, numbered when another input of other content already has
/// that name.
fn unique_stored_name(taken: &[InputFile], from: &str, sha256: &str) -> String {
    let base = Path::new(INPUTS_DIR).join(stored_name(from));
    let shown = |p: &Path| p.to_string_lossy().replace('\\', "/");
    let mut candidate = shown(&base);
    let mut n = 2;
    while let Some(other) = taken.iter().find(|i| i.stored == candidate) {
        if other.sha256 == sha256 {
            break;
        }
        let stem = base
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let ext = base
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        candidate = shown(&base.with_file_name(format!("{stem}-{n}{ext}")));
        n += 1;
    }
    candidate
}

/// The text hashed into a study's SHA-256 for its inputs: empty when it has none, so that the
/// SHA-256 of a study without data files is unchanged.
pub fn hashed_text(inputs: &[InputFile]) -> String {
    inputs
        .iter()
        .map(|i| format!("\n\0input\0{}\0{}\0{}", i.key, i.from, i.sha256))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stored_names_keep_paths_below_the_study_and_move_the_others_outside() {
        assert_eq!(stored_name("data/rec.csv"), PathBuf::from("data/rec.csv"));
        assert_eq!(stored_name("../data/rec.csv"), PathBuf::from("outside/rec.csv"));
        assert_eq!(stored_name("/abs/rec.csv"), PathBuf::from("outside/rec.csv"));
    }

    #[test]
    fn a_read_is_recorded_once_with_its_hash_and_a_stored_copy_is_checked() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join("data")).unwrap();
        std::fs::write(dir.path().join("data/a.csv"), "x\n1\n").unwrap();
        let study = dir.path().join("s.toml");
        let reader = InputReader::new(&study, InputLibrary::Disk);
        reader.read("signal.path", "data/a.csv").unwrap();
        reader.read("signal.path", "data/a.csv").unwrap();
        let inputs = reader.into_inputs();
        assert_eq!(inputs.len(), 1);
        assert_eq!(inputs[0].stored, "inputs/data/a.csv");
        assert_eq!(inputs[0].sha256, sha256_hex("x\n1\n"));

        let results = dir.path().join("results");
        std::fs::create_dir_all(results.join("inputs/data")).unwrap();
        std::fs::write(results.join("inputs/data/a.csv"), "x\n1\n").unwrap();
        let elsewhere = Path::new("/nowhere/s.toml");
        let stored = InputReader::new(
            elsewhere,
            InputLibrary::Stored {
                dir: &results,
                inputs: &inputs,
            },
        );
        assert_eq!(stored.read("signal.path", "data/a.csv").unwrap().1, "x\n1\n");
        std::fs::write(results.join("inputs/data/a.csv"), "x\n3\n").unwrap();
        let e = stored.read("signal.path", "data/a.csv").unwrap_err();
        assert!(matches!(e, InputProblem::Changed { .. }), "{e}");
        assert!(e.to_string().contains("inputs/data/a.csv"), "{e}");
    }

    #[test]
    fn two_inputs_of_one_name_and_other_contents_get_two_copies() {
        let a = InputFile {
            key: "case[0].excitation.path".into(),
            from: "a/psd.csv".into(),
            path: "a/psd.csv".into(),
            sha256: "1".into(),
            stored: "inputs/outside/psd.csv".into(),
            text: String::new(),
        };
        assert_eq!(
            unique_stored_name(std::slice::from_ref(&a), "../psd.csv", "2"),
            "inputs/outside/psd-2.csv"
        );
        assert_eq!(unique_stored_name(&[a], "../psd.csv", "1"), "inputs/outside/psd.csv");
    }
}

#[cfg(test)]
mod study_tests {
    use crate::study::Study;
    use std::path::Path;

    /// The shipped subject-table study, loaded from a copy in `dir` with its table beside it.
    fn subjects_study(dir: &Path, table: &str) -> Study {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
        let text = std::fs::read_to_string(root.join("population_subjects.toml"))
            .unwrap()
            .replace("from = \"", &format!("from = \"{}/", root.display()));
        std::fs::create_dir_all(dir.join("data")).unwrap();
        std::fs::write(dir.join("data/subjects.csv"), table).unwrap();
        std::fs::write(dir.join("s.toml"), &text).unwrap();
        Study::load(dir.join("s.toml")).unwrap()
    }

    #[test]
    fn a_data_file_is_one_of_the_study_inputs_and_part_of_its_sha256() {
        let dir = tempfile::tempdir().unwrap();
        let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/data/subjects.csv");
        let table = std::fs::read_to_string(shipped).unwrap();
        let a = subjects_study(dir.path(), &table);
        assert_eq!(a.source.inputs.len(), 1);
        let input = &a.source.inputs[0];
        assert_eq!(
            (input.key.as_str(), input.from.as_str(), input.stored.as_str()),
            ("population.subjects", "data/subjects.csv", "inputs/data/subjects.csv")
        );
        let last = table.lines().last().unwrap();
        let b = subjects_study(dir.path(), &format!("{table}{last}\n"));
        assert_ne!(a.source.sha256, b.source.sha256, "a changed table is a changed study");
        assert_eq!(a.source.text, b.source.text);
    }

    #[test]
    fn a_study_without_data_files_keeps_the_sha256_of_its_text_and_includes() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/paper.toml");
        let study = Study::load(&path).unwrap();
        assert!(study.source.inputs.is_empty());
        let mut hashed = study.source.text.clone();
        for inc in &study.source.includes {
            hashed.push_str(&format!("\n\0{}\0{}\0{}", inc.section, inc.from, inc.sha256));
        }
        assert_eq!(study.source.sha256, crate::study::include::sha256_hex(&hashed));
    }
}
