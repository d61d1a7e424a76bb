//! Study-file errors: every one names the file, the key (as a dotted path such as
//! `occupant.branch[1].mass_kg`), the line where the TOML document gives one, and the rule.

use std::fmt;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A problem with a study file or with the study it describes.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StudyError {
    /// The file could not be read.
    #[error("{path}: cannot read the study file: {reason}")]
    Read { path: PathBuf, reason: String },
    /// The TOML is malformed, a key is unknown, or a value has the wrong type.
    #[error("{}", Located { path, line: *line, key: key.as_deref(), message })]
    Syntax {
        path: PathBuf,
        line: Option<usize>,
        key: Option<String>,
        message: String,
    },
    /// A key's value breaks a rule of the model or of the study.
    #[error("{}", Located { path, line: *line, key: Some(key), message: rule })]
    Invalid {
        path: PathBuf,
        line: Option<usize>,
        key: String,
        rule: String,
    },
}

/// Why a checked study could not be evaluated (its file was fine).
#[derive(Debug, Error)]
pub enum RunError {
    /// A population kind without a foam (the checker refuses such files; a study built in code
    /// may still lack one).
    #[error("the study has no [foam] table")]
    NoFoam,
    /// A design's excitation level cannot be reached by rescaling the study's spectrum.
    /// A design's suspension values are outside what a suspension can be.
    #[error("design \"{design}\": the suspension cannot take its values: {source}")]
    Suspension {
        design: String,
        #[source]
        source: crate::seat::SuspensionError,
    },
    #[error("design \"{design}\": the excitation cannot be rescaled: {source}")]
    Rescale {
        design: String,
        #[source]
        source: crate::iso2631::IsoError,
    },
    /// A design's excitation level cannot be given to the `[signal]` (a signal of zero r.m.s.).
    #[error(
        "design \"{design}\": the [signal] cannot be rescaled to excitation_rms_ms2 = {target}: its r.m.s. is {rms_m_s2} m/s²"
    )]
    SignalRescale { design: String, target: f64, rms_m_s2: f64 },
    /// Candidates evaluated in other processes (MPI ranks) failed there or did not come back.
    #[error("candidates on other MPI ranks: {0}")]
    Elsewhere(String),
    /// The NSGA-II optimiser refused its settings or an evaluation.
    #[error("NSGA-II: {0}")]
    Optimiser(#[from] crate::algo::nsga2::Nsga2Error),
    /// The Sobol' design or analysis failed.
    #[error("Sobol' analysis: {0}")]
    Sobol(#[from] crate::algo::sobol::SobolError),
    /// Outputs of a sensitivity run do not match its design (a damaged or foreign part).
    #[error("expected {expected} rows of outputs, got {got}")]
    RowCount { expected: usize, got: usize },
}

impl StudyError {
    /// The error with each of `warnings` as a `note:` line after its rule (a broken rule is
    /// often the consequence of the unit slip a warning names).
    pub fn with_notes(self, warnings: &[super::StudyWarning]) -> StudyError {
        match self {
            StudyError::Invalid {
                path,
                line,
                key,
                mut rule,
            } => {
                for w in warnings {
                    rule.push_str(&format!("\nnote: {w}"));
                }
                StudyError::Invalid { path, line, key, rule }
            }
            other => other,
        }
    }

    /// The key path the error is about, when there is one.
    pub fn key(&self) -> Option<&str> {
        match self {
            StudyError::Read { .. } => None,
            StudyError::Syntax { key, .. } => key.as_deref(),
            StudyError::Invalid { key, .. } => Some(key),
        }
    }
}

struct Located<'a> {
    path: &'a Path,
    line: Option<usize>,
    key: Option<&'a str>,
    message: &'a str,
}

impl fmt::Display for Located<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(key) = self.key {
            write!(f, ": key `{key}`")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// A key path inside a study document, built while validating.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KeyPath(Vec<Segment>);

#[derive(Debug, Clone, PartialEq, Eq)]
enum Segment {
    Key(String),
    Index(usize),
}

impl KeyPath {
    pub fn root() -> Self {
        Self(Vec::new())
    }
    /// `self.key`
    pub fn key(&self, key: &str) -> Self {
        let mut p = self.clone();
        p.0.push(Segment::Key(key.to_owned()));
        p
    }
    /// The path without its last segment (the root stays the root).
    pub fn parent(&self) -> Self {
        let mut p = self.clone();
        p.0.pop();
        p
    }
    /// `self[index]`
    pub fn index(&self, index: usize) -> Self {
        let mut p = self.clone();
        p.0.push(Segment::Index(index));
        p
    }
    /// Segments as (key, or array index).
    pub(crate) fn segments(&self) -> impl Iterator<Item = Result<&str, usize>> {
        self.0.iter().map(|s| match s {
            Segment::Key(k) => Ok(k.as_str()),
            Segment::Index(i) => Err(*i),
        })
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (n, s) in self.0.iter().enumerate() {
            match s {
                Segment::Key(k) if n == 0 => write!(f, "{k}")?,
                Segment::Key(k) => write!(f, ".{k}")?,
                Segment::Index(i) => write!(f, "[{i}]")?,
            }
        }
        Ok(())
    }
}
