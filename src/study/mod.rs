//! Studies: what a study file declares, checked into typed values, and how each kind is run.
//!
//! A study file is TOML (reference in the README). Loading happens in two steps, so that every
//! error names the file, the key, the line and the rule before any computation starts:
//! 1. [`spec`] deserialises strictly (unknown keys and wrong types are errors);
//! 2. [`Study::from_toml`] checks every value against the model's rules (positive masses,
//!    admissible foam constants, monotone static curve, ...) and builds the model objects.
//!
//! A [`Study`] holds what every kind shares (grid, foam, excitation, seed, the occupant) and its
//! [`StudyKind`], which carries that kind's spec:
//! - `evaluate` ([`evaluate`]): M(ω), T(ω) and their peaks for each `[[case]]`;
//! - `monte-carlo` ([`montecarlo`]): designs (a DOE, a list or the seat) × a population;
//! - `pareto` ([`pareto`]): the robust Pareto front by NSGA-II;
//! - `sensitivity` ([`sensitivity`]): Sobol' indices of design variables and occupant traits;
//! - `identify-body` / `identify-foam` ([`identify`]): fits to lab data;
//! - `simulate` ([`simulate`]): each case in time under a floor signal (record, multisine, shocks),
//!   with the ISO 2631-1 time-domain metrics (VDV, MTVV, crest factor, SEAT);
//! - `seat-test` ([`seat_test`]): the ISO 10326-1 laboratory test of the seat, SEAT for each test
//!   person (`[[person]]`) and the suspension's damping test, judged against the study's limits.
//!
//! The three population kinds share a [`sample::PopulationSetup`] and evaluate every (design,
//! occupant) pair with [`sample`]; [`objectives`] names what they measure and the statistics they
//! report. How a kind is *run* (units of work, checkpoints, resume) is [`crate::exec`]'s.

pub mod amplitude;
pub mod design;
pub mod error;
pub mod evaluate;
pub mod excitation;
pub mod exposure;
pub mod identify;
pub mod include;
pub mod inputs;
pub mod locate;
pub mod montecarlo;
pub mod objectives;
pub mod pareto;
pub mod plausible;
pub mod population;
pub mod sample;
pub mod seat_test;
pub mod sensitivity;
pub mod simulate;
pub mod spec;
pub mod suspension;

pub use error::{KeyPath, RunError, StudyError};
pub use excitation::{Excitation, ExcitationMetrics};

use crate::body::{Branch, ParallelBody};
use crate::foam::{Foam, FractionalZener, OperatingTable, OutsideTable, StaticCurve, TableRow};
use crate::seat::{FrequencyGrid, STANDARD_GRAVITY_M_PER_S2, Spacing};
use include::{IncludedSource, Library};
use inputs::{InputFile, InputLibrary, InputReader};
use spec::{AutoOr, RawOccupant, RawStudy};
use std::path::{Path, PathBuf};

/// Where a study came from: its file, its text, the files it includes, the data files it reads and
/// the SHA-256 of them all (for provenance and resume).
#[derive(Debug, Clone, PartialEq)]
pub struct StudySource {
    pub path: PathBuf,
    pub text: String,
    /// SHA-256 of the text alone when nothing is included or read; else of the text and every
    /// included and read file's hash, so that a changed foam file or record is a changed study.
    pub sha256: String,
    /// The files named by `from` keys ([`mod@include`]), in section order.
    pub includes: Vec<IncludedSource>,
    /// The data files the study reads ([`mod@inputs`]): records, PSD tables, subject tables, lab
    /// data.
    pub inputs: Vec<InputFile>,
}

impl StudySource {
    /// The data file read at `key` (e.g. `identify.data`).
    pub fn input(&self, key: &str) -> Option<&InputFile> {
        self.inputs.iter().find(|i| i.key == key)
    }
}

/// The kind of a study, as `[study] kind` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KindName {
    Evaluate,
    MonteCarlo,
    Pareto,
    Sensitivity,
    IdentifyBody,
    IdentifyFoam,
    Simulate,
    SeatTest,
}

impl KindName {
    /// Every kind, in the order messages list them.
    pub const ALL: [KindName; 8] = [
        KindName::Evaluate,
        KindName::Simulate,
        KindName::SeatTest,
        KindName::MonteCarlo,
        KindName::Pareto,
        KindName::Sensitivity,
        KindName::IdentifyBody,
        KindName::IdentifyFoam,
    ];

    /// The name in study files.
    pub fn as_str(self) -> &'static str {
        match self {
            KindName::Evaluate => "evaluate",
            KindName::MonteCarlo => "monte-carlo",
            KindName::Pareto => "pareto",
            KindName::Sensitivity => "sensitivity",
            KindName::IdentifyBody => "identify-body",
            KindName::IdentifyFoam => "identify-foam",
            KindName::Simulate => "simulate",
            KindName::SeatTest => "seat-test",
        }
    }

    /// The kind named `name` in a study file.
    pub fn parse(name: &str) -> Option<KindName> {
        KindName::ALL.into_iter().find(|k| k.as_str() == name)
    }
}

impl std::fmt::Display for KindName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What a study does, with the settings of that kind.
///
/// Adding a kind: a variant here with its spec, its name in [`KindName`], its checker in
/// [`Study::from_toml`] and its runner in [`crate::exec`]; the compiler lists every `match` that
/// must learn it.
#[derive(Debug, Clone, PartialEq)]
pub enum StudyKind {
    /// Curves and peaks of each case.
    Evaluate(evaluate::EvaluateSpec),
    /// Designs × a population of occupants, with robust statistics.
    MonteCarlo(montecarlo::MonteCarloSpec),
    /// NSGA-II search for the robust Pareto front.
    Pareto(pareto::ParetoSpec),
    /// Sobol' indices of design variables and occupant traits.
    Sensitivity(sensitivity::SensitivitySpec),
    /// Fit a body model to measured apparent mass, or fractional Zener constants to measured
    /// dynamic stiffness.
    Identify(identify::IdentifySpec),
    /// Each case in time under a floor signal, with ISO 2631-1 time-domain metrics.
    Simulate(simulate::SimulateSpec),
    /// The ISO 10326-1 laboratory test of the seat with its test persons.
    SeatTest(seat_test::SeatTestSpec),
}

impl StudyKind {
    /// The kind's name.
    pub fn name(&self) -> KindName {
        match self {
            StudyKind::Evaluate(_) => KindName::Evaluate,
            StudyKind::MonteCarlo(_) => KindName::MonteCarlo,
            StudyKind::Pareto(_) => KindName::Pareto,
            StudyKind::Sensitivity(_) => KindName::Sensitivity,
            StudyKind::Identify(identify::IdentifySpec::Body { .. }) => KindName::IdentifyBody,
            StudyKind::Identify(identify::IdentifySpec::Foam { .. }) => KindName::IdentifyFoam,
            StudyKind::Simulate(_) => KindName::Simulate,
            StudyKind::SeatTest(_) => KindName::SeatTest,
        }
    }

    /// The kind's name in study files.
    pub fn as_str(&self) -> &'static str {
        self.name().as_str()
    }

    /// The population set-up of the kinds that sample occupants.
    pub fn population(&self) -> Option<&sample::PopulationSetup> {
        match self {
            StudyKind::MonteCarlo(s) => Some(&s.setup),
            StudyKind::Pareto(s) => Some(&s.setup),
            StudyKind::Sensitivity(s) => Some(&s.setup),
            StudyKind::Evaluate(_) | StudyKind::Identify(_) | StudyKind::Simulate(_) | StudyKind::SeatTest(_) => None,
        }
    }
}

/// The seated occupant.
#[derive(Debug, Clone, PartialEq)]
pub struct Occupant {
    /// Total body mass, kg.
    pub body_mass_kg: f64,
    /// Share of the body weight carried by the seat (0..1].
    pub seat_load_fraction: f64,
    /// The apparent-mass model of the seated body.
    pub body: ParallelBody,
}

impl Occupant {
    /// Static seat load, N: seat-load fraction × body mass × g.
    pub fn seat_load_n(&self) -> f64 {
        self.seat_load_fraction * self.body_mass_kg * STANDARD_GRAVITY_M_PER_S2
    }
}

/// How the cushion's pre-strain is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PreStrain {
    /// From the seat load on the static curve: ε0 = σ⁻¹(seat load / contact area).
    Auto,
    /// As given.
    Given(f64),
}

/// A cushion design of a case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CushionDesign {
    pub thickness_m: f64,
    pub contact_area_m2: f64,
    pub density_kg_per_m3: f64,
    pub pre_strain: PreStrain,
    pub strain_amplitude: Amplitude,
}

/// How the dynamic strain amplitude (the foam table's second axis) is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Amplitude {
    /// As given.
    Given(f64),
    /// The r.m.s. dynamic strain under the excitation, by fixed-point iteration
    /// ([`amplitude::solve`]).
    Auto,
}

/// One case of a study: a seat plate and an optional cushion.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub name: String,
    /// Where the case is declared (`case[i]`, or `seat` for the single implicit case).
    pub key: KeyPath,
    pub plate_mass_kg: f64,
    /// `None`: the rigid seat (no cushion).
    pub cushion: Option<CushionDesign>,
    /// The case's excitation (its own, else the study's); `None`: no ISO metrics.
    pub excitation: Option<Excitation>,
    /// The case's own foam (`[[case]] foam`); `None`: the study's `[foam]`.
    pub foam: Option<Foam>,
    /// Whether the plate rides on the study's `[suspension]` (`[[case]] suspension = false`: on
    /// the floor; always false without a `[suspension]`).
    pub suspended: bool,
}

impl Case {
    /// The foam of the case's cushion: its own, else the study's.
    pub fn foam<'a>(&'a self, study: &'a Study) -> Option<&'a Foam> {
        self.foam.as_ref().or(study.foam.as_ref())
    }
}

/// A checked study, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    pub source: StudySource,
    pub name: String,
    pub description: String,
    pub grid: FrequencyGrid,
    pub spacing: Spacing,
    /// The occupant (evaluate studies), or the population's median occupant; `None` for
    /// identification studies.
    pub occupant: Option<Occupant>,
    pub foam: Option<Foam>,
    /// The foams a population study's designs choose from (`[design] foam`, in its order); empty
    /// when the foam is no design variable (every design is then of `foam`).
    pub foams: Vec<Foam>,
    pub outside_table: OutsideTable,
    /// The seat suspension below the plate (`[suspension]`); `None`: the plate moves with the floor.
    pub suspension: Option<crate::seat::Suspension>,
    /// The study's `[excitation]`, if any.
    pub excitation: Option<Excitation>,
    /// Seed of every random draw (`[study] seed`, default 0).
    pub seed: u64,
    /// What the study does, with that kind's settings.
    pub kind: StudyKind,
    /// The occupant's working day (`[exposure]`), for A(8) and the daily VDV.
    pub exposure: Option<crate::iso2631::exposure::Exposure>,
    /// The own floor inputs of the day's tasks that have one (`[[exposure.task]] excitation`), in
    /// task order.
    pub exposure_inputs: Vec<Excitation>,
    /// Values that pass the rules but look like unit slips ([`plausible`]), located.
    pub warnings: Vec<StudyWarning>,
}

/// A warning about a study's value: the file and line that hold it, its key, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyWarning {
    pub path: PathBuf,
    pub line: Option<usize>,
    pub key: String,
    pub message: String,
}

impl std::fmt::Display for StudyWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        write!(f, ": key `{}`: {}", self.key, self.message)
    }
}

impl Study {
    /// Read and check a study file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, StudyError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| StudyError::Read {
            path: path.to_owned(),
            reason: e.to_string(),
        })?;
        Self::from_toml(path, &text)
    }

    /// Check a study given as text; `path` is used in messages and provenance, and `from` keys
    /// are read relative to it.
    pub fn from_toml(path: &Path, text: &str) -> Result<Self, StudyError> {
        Self::from_toml_with(path, text, Library::Disk, InputLibrary::Disk)
    }

    /// Rebuild a study stored with its results: its text and the copies of the files it
    /// included (`seatopt.study_includes`), which stand in for the files on disk.
    pub fn from_stored(path: &Path, text: &str, includes: &[IncludedSource]) -> Result<Self, StudyError> {
        Self::from_toml_with(path, text, Library::Stored(includes), InputLibrary::Disk)
    }

    /// Rebuild the study of the results folder `dir`: as [`Study::from_stored`], with the data
    /// files read from the copies under `dir/inputs/` that `inputs` (`seatopt.study_inputs`)
    /// lists, so that the folder needs nothing else (any working directory, moved folders).
    pub fn from_results(
        dir: &Path,
        path: &Path,
        text: &str,
        includes: &[IncludedSource],
        inputs: &[InputFile],
    ) -> Result<Self, StudyError> {
        Self::from_toml_with(
            path,
            text,
            Library::Stored(includes),
            InputLibrary::Stored { dir, inputs },
        )
    }

    fn from_toml_with(
        path: &Path,
        text: &str,
        library: Library<'_>,
        input_library: InputLibrary<'_>,
    ) -> Result<Self, StudyError> {
        let syntax = |path: &Path, text: &str, e: toml::de::Error| locate::syntax_error(path, text, &e);
        let mut doc: toml::Table = toml::from_str(text).map_err(|e| syntax(path, text, e))?;
        let includes = include::resolve(path, text, &mut doc, library)?;
        let reader = InputReader::new(path, input_library);
        let v = Checker {
            path,
            text,
            includes: &includes,
            inputs: Some(&reader),
            warnings: Default::default(),
        };
        let raw: RawStudy = if includes.is_empty() {
            toml::from_str(text).map_err(|e| syntax(path, text, e))?
        } else {
            // The merged document is deserialised as text, so that an unknown key or a wrong
            // type still has a position; it is mapped back to the file that holds the key.
            let merged = toml::to_string(&doc).map_err(|e| StudyError::Syntax {
                path: path.to_owned(),
                line: None,
                key: None,
                message: format!("the study with its included files cannot be written as TOML: {e}"),
            })?;
            toml::from_str(&merged).map_err(|e| {
                let mut key = e.span().and_then(|s| locate::key_path_at(&merged, s.start));
                // A missing field is the table's, not that of the key its span starts at (unless
                // the span is the header of an empty table: then the table itself).
                let at_header = e.span().is_some_and(|s| merged[s.start..].starts_with('['));
                if e.message().starts_with("missing field") && !at_header {
                    key = key.map(|k| k.parent());
                }
                let (path, text, line) = match &key {
                    Some(k) => v.locate(k),
                    None => (path, text, None),
                };
                let key = key.map(|k| k.to_string());
                let line_text = line.and_then(|l| text.lines().nth(l - 1));
                StudyError::Syntax {
                    path: path.to_owned(),
                    line,
                    message: locate::explain_syntax(e.message().trim(), key.as_deref(), line_text),
                    key,
                }
            })?
        };
        let source = StudySource {
            path: path.to_owned(),
            text: text.to_owned(),
            sha256: String::new(),
            includes: includes.clone(),
            inputs: Vec::new(),
        };
        let mut warnings = Vec::new();
        for found in plausible::implausible(&raw) {
            if found.refuse {
                return Err(v.error(&found.key, found.message));
            }
            let (path, _, line) = v.locate(&found.key);
            warnings.push(StudyWarning {
                path: path.to_owned(),
                line,
                key: found.key.to_string(),
                message: found.message,
            });
        }
        // A unit slip often causes an error itself (stresses in kPa put the seat stress beyond
        // the curve): the warnings go with it.
        // So does a slip in a data file (a record in g gives a strain below the foam's table).
        let checked = v.check(raw, source);
        warnings.extend(v.warnings.take());
        let mut study = checked.map_err(|e| e.with_notes(&warnings))?;
        study.warnings = warnings;
        // The hash is taken once every data file has been read by the checks.
        let inputs = reader.into_inputs();
        let mut hashed = text.to_owned();
        for inc in &includes {
            hashed.push_str(&format!("\n\0{}\0{}\0{}", inc.section, inc.from, inc.sha256));
        }
        hashed.push_str(&inputs::hashed_text(&inputs));
        study.source.sha256 = include::sha256_hex(&hashed);
        study.source.inputs = inputs;
        Ok(study)
    }
}

impl Study {
    /// An error about `key` of this study's file, with its line.
    pub fn error(&self, key: &KeyPath, rule: impl Into<String>) -> StudyError {
        Checker {
            path: &self.source.path,
            text: &self.source.text,
            includes: &self.source.includes,
            inputs: None,
            warnings: Default::default(),
        }
        .error(key, rule)
    }
}

/// The parts of [`Study`] that evaluate and population studies share, as checked.
struct Seated {
    occupant: Occupant,
    foam: Option<Foam>,
    /// `[design] foam`'s choices (empty without).
    foams: Vec<Foam>,
    outside_table: OutsideTable,
    suspension: Option<crate::seat::Suspension>,
    excitation: Option<Excitation>,
    /// `[constraints] min_feasible_share` (pareto studies only).
    min_share: Option<f64>,
}

/// What is wrong with a branch that gives neither form whole: which keys of which form are
/// missing, or that the two forms are mixed.
fn branch_form_problem(stiffness: bool, damping: bool, frequency: bool, ratio: bool) -> String {
    let raw = stiffness || damping;
    let modal = frequency || ratio;
    let both = "a branch takes either stiffness_n_per_m and damping_n_s_per_m (raw form) or frequency_hz and \
                damping_ratio (modal form)";
    match (raw, modal) {
        (true, true) => format!("{both}, not a mix of the two"),
        (false, false) => format!("{both}: neither is given"),
        (true, false) => {
            let missing = if stiffness {
                "damping_n_s_per_m (N·s/m, ≥ 0)"
            } else {
                "stiffness_n_per_m (N/m, > 0)"
            };
            format!("raw form: {missing} is missing ({both})")
        }
        (false, true) => {
            let missing = if frequency {
                "damping_ratio (≥ 0)"
            } else {
                "frequency_hz (> 0)"
            };
            format!("modal form: {missing} is missing ({both})")
        }
    }
}

/// Validation context: builds errors that carry file, key and line.
pub(crate) struct Checker<'a> {
    pub path: &'a Path,
    pub text: &'a str,
    /// The files `from` keys included: a key that came from one is reported there.
    pub includes: &'a [IncludedSource],
    /// Reads (and records) the data files the study names; `None` after the checks.
    pub inputs: Option<&'a InputReader<'a>>,
    /// Warnings the checks raise about data files (a spectrum that does not cover its band, a
    /// record in g under a m/s² header).
    pub warnings: std::cell::RefCell<Vec<StudyWarning>>,
}

impl Checker<'_> {
    /// The text of the data file `from` that `key` names, recorded as one of the study's inputs;
    /// returns the file's path (relative to the study's folder) and its text.
    pub fn read_input(&self, key: &KeyPath, from: &str) -> Result<(PathBuf, String), StudyError> {
        let fallback;
        let reader = match self.inputs {
            Some(r) => r,
            None => {
                fallback = InputReader::new(self.path, InputLibrary::Disk);
                &fallback
            }
        };
        reader
            .read(&key.to_string(), from)
            .map_err(|e| self.error(key, e.to_string()))
    }

    /// Record a warning about `key`, with the file and line that hold it.
    pub fn warn(&self, key: &KeyPath, message: impl Into<String>) {
        let (path, _, line) = self.locate(key);
        let warning = StudyWarning {
            path: path.to_owned(),
            line,
            key: key.to_string(),
            message: message.into(),
        };
        let mut found = self.warnings.borrow_mut();
        if !found.contains(&warning) {
            found.push(warning);
        }
    }

    pub fn error(&self, key: &KeyPath, rule: impl Into<String>) -> StudyError {
        let (path, _, line) = self.locate(key);
        StudyError::Invalid {
            path: path.to_owned(),
            line,
            key: key.to_string(),
            rule: rule.into(),
        }
    }

    /// The file that holds `key` (the study, or the included file it came from), that file's
    /// text and the key's line in it.
    fn locate(&self, key: &KeyPath) -> (&Path, &str, Option<usize>) {
        match include::origin(self.includes, self.text, key) {
            Some((inc, in_file)) => (
                inc.path.as_path(),
                inc.text.as_str(),
                locate::line_of_key(&inc.text, &in_file),
            ),
            None => (self.path, self.text, locate::line_of_key(self.text, key)),
        }
    }

    /// A finite number > 0.
    pub fn positive(&self, key: &KeyPath, v: f64) -> Result<f64, StudyError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.error(key, format!("must be a finite number > 0, got {v}")))
        }
    }

    /// A share: a number in [0, 1].
    pub fn share(&self, key: &KeyPath, v: f64) -> Result<f64, StudyError> {
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err(self.error(key, format!("is a share of the population, in [0, 1], got {v}")))
        }
    }

    /// A finite number ≥ 0.
    pub fn non_negative(&self, key: &KeyPath, v: f64) -> Result<f64, StudyError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.error(key, format!("must be a finite number >= 0, got {v}")))
        }
    }

    fn check(&self, raw: RawStudy, source: StudySource) -> Result<Study, StudyError> {
        let root = KeyPath::root();
        let header = root.key("study");
        let name = raw.study.name.trim().to_owned();
        if name.is_empty() {
            return Err(self.error(&header.key("name"), "must not be empty"));
        }
        if name.contains(['/', '\\']) || name == "." || name == ".." {
            return Err(self.error(
                &header.key("name"),
                "names the results folder: no '/' or '\\', not '.' or '..'",
            ));
        }
        let kind = KindName::parse(&raw.study.kind).ok_or_else(|| {
            let known: Vec<_> = KindName::ALL.iter().map(|k| format!("\"{k}\"")).collect();
            self.error(
                &header.key("kind"),
                format!(
                    "unknown study kind \"{}\"; expected one of {}",
                    raw.study.kind,
                    known.join(", ")
                ),
            )
        })?;

        let fq = root.key("frequency");
        let f = &raw.frequency;
        let min_hz = self.non_negative(&fq.key("min_hz"), f.min_hz)?;
        let max_hz = self.positive(&fq.key("max_hz"), f.max_hz)?;
        if max_hz <= min_hz {
            return Err(self.error(
                &fq.key("max_hz"),
                format!("must be above min_hz ({min_hz}), got {max_hz}"),
            ));
        }
        if !(2..=1_000_000).contains(&f.points) {
            return Err(self.error(
                &fq.key("points"),
                format!("must be between 2 and 1000000, got {}", f.points),
            ));
        }
        let spacing = match f.spacing {
            spec::RawSpacing::Linear => Spacing::Linear,
            spec::RawSpacing::Log => Spacing::Log,
        };
        if spacing == Spacing::Log && min_hz <= 0.0 {
            return Err(self.error(&fq.key("min_hz"), "must be > 0 with spacing = \"log\""));
        }
        let grid = FrequencyGrid::new(min_hz, max_hz, f.points as usize, spacing)
            .map_err(|e| self.error(&fq, e.to_string()))?;

        let seed = match raw.study.seed {
            None => 0,
            Some(s) if s >= 0 => s as u64,
            Some(s) => return Err(self.error(&header.key("seed"), format!("must be >= 0, got {s}"))),
        };
        // Each arm checks the shared parts first, so their errors come before the kind's own.
        let (seated, kind) = match kind {
            KindName::IdentifyBody | KindName::IdentifyFoam => {
                return self.identification(raw, kind, source, name, seed);
            }
            KindName::Evaluate => {
                let seated = self.seated(&raw, kind)?;
                let cases = self.cases(&raw, seated.foam.as_ref(), seated.excitation.as_ref(), false)?;
                for (i, c) in raw.case.iter().enumerate() {
                    if c.foam_model.is_some() {
                        return Err(self.error(
                            &root.key("case").index(i).key("foam_model"),
                            "has no meaning in a study of kind \"evaluate\" (the frequency domain is linear)",
                        ));
                    }
                }
                (seated, StudyKind::Evaluate(evaluate::EvaluateSpec { cases }))
            }
            KindName::Simulate => {
                let seated = self.seated(&raw, kind)?;
                let (signal, spectrum) = self.signal(&raw, seed)?;
                // A case's "auto" amplitude is the r.m.s. strain of the response to the signal
                // itself (its lines, whatever [excitation] the study has).
                let excitation = seated.excitation.clone().or_else(|| spectrum.clone());
                let cases = self.cases(&raw, seated.foam.as_ref(), excitation.as_ref(), true)?;
                let spec = self.simulate(&raw, cases, spectrum, signal)?;
                (seated, StudyKind::Simulate(spec))
            }
            KindName::SeatTest => {
                let seated = self.seated(&raw, kind)?;
                let cases = self.cases(&raw, seated.foam.as_ref(), seated.excitation.as_ref(), true)?;
                let spec = self.seat_test(&raw, seed, cases, seated.suspension.is_some())?;
                (seated, StudyKind::SeatTest(spec))
            }
            KindName::MonteCarlo => {
                let seated = self.seated(&raw, kind)?;
                let (foam, excitation) = (seated.foam.as_ref(), seated.excitation.as_ref());
                let (mut setup, base) = self.population_setup(&raw, foam, excitation)?;
                let mut base = base.with_suspension(seated.suspension.as_ref());
                base.foams = self.foam_choices(&raw, &seated.foams, &base)?;
                setup.time_domain = self.time_domain(&raw, seed)?;
                let designs = self.designs(raw.design.as_ref(), &base, seed, excitation.is_some())?;
                self.design_reaches_every_objective(
                    design::plate_mass_variation(raw.design.as_ref(), &designs),
                    setup.time_domain.is_some(),
                    seated.suspension.is_some(),
                )?;
                let write_samples = raw.monte_carlo.as_ref().and_then(|m| m.write_samples).unwrap_or(true);
                let spec = montecarlo::MonteCarloSpec {
                    setup,
                    designs,
                    write_samples,
                };
                (seated, StudyKind::MonteCarlo(spec))
            }
            KindName::Sensitivity => {
                let seated = self.seated(&raw, kind)?;
                let (foam, excitation) = (seated.foam.as_ref(), seated.excitation.as_ref());
                let (setup, base) = self.population_setup(&raw, foam, excitation)?;
                let mut base = base.with_suspension(seated.suspension.as_ref());
                base.foams = self.foam_choices(&raw, &seated.foams, &base)?;
                if raw.design.as_ref().is_some_and(|d| d.excitation_rms_ms2.is_some()) && excitation.is_none() {
                    return Err(self.error(
                        &root.key("design").key("excitation_rms_ms2"),
                        "rescales the study's excitation, so the study needs an [excitation]",
                    ));
                }
                let spec = self.sensitivity(raw.sensitivity.as_ref(), raw.design.as_ref(), &base, setup)?;
                (seated, StudyKind::Sensitivity(spec))
            }
            KindName::Pareto => {
                let seated = self.seated(&raw, kind)?;
                let (foam, excitation) = (seated.foam.as_ref(), seated.excitation.as_ref());
                let (mut setup, base) = self.population_setup(&raw, foam, excitation)?;
                let mut base = base.with_suspension(seated.suspension.as_ref());
                base.foams = self.foam_choices(&raw, &seated.foams, &base)?;
                setup.time_domain = self.time_domain(&raw, seed)?;
                let spec = self.pareto(
                    raw.design.as_ref(),
                    &raw.objective,
                    raw.pareto.as_ref(),
                    &base,
                    seated.min_share,
                    setup,
                )?;
                let plate_mass_searched = match &spec.variables.plate_mass_kg {
                    pareto::SearchVariable::Fixed(_) => false,
                    pareto::SearchVariable::Real { .. } => true,
                    pareto::SearchVariable::Choice(xs) => xs.iter().any(|x| *x != xs[0]),
                };
                self.design_reaches_every_objective(
                    plate_mass_searched.then(|| root.key("design").key("plate_mass_kg")),
                    spec.setup.time_domain.is_some(),
                    seated.suspension.is_some(),
                )?;
                if !matches!(spec.variables.excitation_rms_ms2, pareto::SearchVariable::Fixed(_))
                    && excitation.is_none()
                {
                    return Err(self.error(
                        &root.key("design").key("excitation_rms_ms2"),
                        "rescales the study's excitation, so the study needs an [excitation]",
                    ));
                }
                (seated, StudyKind::Pareto(spec))
            }
        };
        let (seat_has_vibration, time_domain) = match &kind {
            StudyKind::Evaluate(s) => (s.cases.iter().any(|c| c.excitation.is_some()), false),
            StudyKind::Simulate(_) | StudyKind::SeatTest(_) => (true, true),
            k => {
                let td = k.population().is_some_and(|p| p.time_domain.is_some());
                (seated.excitation.is_some() || td, td)
            }
        };
        let (exposure, exposure_inputs) = match self.exposure(&raw, kind.name(), seat_has_vibration, time_domain)? {
            Some((e, inputs)) => (Some(e), inputs),
            None => (None, Vec::new()),
        };
        let Seated {
            occupant,
            foam,
            foams,
            outside_table,
            suspension,
            excitation,
            ..
        } = seated;
        Ok(Study {
            source,
            name,
            description: raw.study.description.trim().to_owned(),
            grid,
            spacing,
            occupant: Some(occupant),
            foam,
            foams,
            outside_table,
            suspension,
            excitation,
            seed,
            kind,
            exposure,
            exposure_inputs,
            warnings: Vec::new(),
        })
    }

    /// The foams a population study's designs are made of: `[design] foam`'s (each named by its
    /// path there), else the study's `[foam]` alone (`base.foams`).
    fn foam_choices(
        &self,
        raw: &RawStudy,
        foams: &[Foam],
        base: &design::Baseline,
    ) -> Result<design::FoamChoices, StudyError> {
        if foams.is_empty() {
            return Ok(base.foams.clone());
        }
        let at = KeyPath::root().key("design").key("foam");
        let mut names: Vec<String> = Vec::with_capacity(foams.len());
        for (j, f) in foams.iter().enumerate() {
            if let Some(k) = names.iter().position(|n| n == f.name()) {
                return Err(self.error(
                    &at.index(j),
                    format!(
                        "names the foam \"{}\" a second time (design.foam[{k}]): the tables tell foams apart by name",
                        f.name()
                    ),
                ));
            }
            names.push(f.name().to_owned());
        }
        let sources = (0..foams.len())
            .map(|j| {
                let stored = format!("design.foam[{j}]");
                self.includes
                    .iter()
                    .find(|i| i.section == stored)
                    .map_or_else(|| names[j].clone(), |i| i.from.clone())
            })
            .collect();
        let density_given = raw.design.as_ref().is_some_and(|d| d.density_kg_per_m3.is_some())
            || raw.seat.as_ref().is_some_and(|s| s.density_kg_per_m3.is_some());
        Ok(design::FoamChoices {
            reference_densities_kg_per_m3: foams.iter().map(Foam::reference_density_kg_per_m3).collect(),
            names,
            sources,
            density_follows_foam: foams.len() > 1 && !density_given,
        })
    }

    /// What evaluate and population studies share: the occupant (or the population's median
    /// one), the foam and the excitation; refuses tables that have no meaning for `kind`.
    fn seated(&self, raw: &RawStudy, kind: KindName) -> Result<Seated, StudyError> {
        let root = KeyPath::root();
        let occupant = match (&raw.occupant, kind) {
            (Some(_), KindName::SeatTest) => {
                return Err(self.error(
                    &root.key("occupant"),
                    "has no meaning in a seat test: its test persons are the [[person]] tables",
                ));
            }
            (Some(o), _) => self.occupant(o, &root.key("occupant"))?,
            (None, KindName::SeatTest) => self.persons(raw)?.remove(0).occupant,
            (None, KindName::Evaluate | KindName::Simulate) => {
                return Err(self.error(&root.key("occupant"), "this study kind needs an [occupant] table"));
            }
            (None, _) => match &raw.population {
                Some(p) => self.population(p, &root.key("population"))?.median_occupant(),
                None => return Err(self.error(&root.key("population"), "this study kind needs a [population] table")),
            },
        };
        let foams = match raw.design.as_ref().and_then(|d| d.foam.as_ref()) {
            None => Vec::new(),
            Some(list) => {
                let at = root.key("design").key("foam");
                if list.is_empty() {
                    return Err(self.error(&at, "a list of foams must not be empty"));
                }
                list.iter()
                    .enumerate()
                    .map(|(j, f)| self.foam(f, &at.index(j)))
                    .collect::<Result<Vec<_>, _>>()?
            }
        };
        // Without a [foam], the first of the designs' foams is the study's.
        let foam = match &raw.foam {
            Some(f) => Some(self.foam(f, &root.key("foam"))?),
            None => foams.first().cloned(),
        };
        let outside_table = match raw.foam.as_ref().map(|f| f.outside_table) {
            Some(spec::RawOutsideTable::Clamp) => OutsideTable::Clamp,
            Some(spec::RawOutsideTable::Error) => OutsideTable::Error,
            Some(spec::RawOutsideTable::Extrapolate) | None => OutsideTable::Extrapolate,
        };
        let excitation = raw
            .excitation
            .as_ref()
            .map(|e| self.excitation(e, &root.key("excitation")))
            .transpose()?;
        let suspension = raw
            .suspension
            .as_ref()
            .map(|s| {
                self.suspension(
                    s,
                    raw.excitation.is_some() || raw.signal.is_some() || raw.seat_test.is_some(),
                )
            })
            .transpose()?;
        let population_kind = !matches!(kind, KindName::Evaluate | KindName::Simulate | KindName::SeatTest);
        for (table, present, wanted) in [
            ("population", raw.population.is_some(), population_kind),
            ("design", raw.design.is_some(), population_kind),
            ("constraints", raw.constraints.is_some(), population_kind),
            ("monte_carlo", raw.monte_carlo.is_some(), population_kind),
            ("objective", !raw.objective.is_empty(), kind == KindName::Pareto),
            ("pareto", raw.pareto.is_some(), kind == KindName::Pareto),
            ("sensitivity", raw.sensitivity.is_some(), kind == KindName::Sensitivity),
            (
                "case",
                !raw.case.is_empty(),
                matches!(kind, KindName::Evaluate | KindName::Simulate),
            ),
            (
                "signal",
                raw.signal.is_some(),
                matches!(
                    kind,
                    KindName::Simulate | KindName::MonteCarlo | KindName::Pareto | KindName::SeatTest
                ),
            ),
            (
                "simulation",
                raw.simulation.is_some(),
                matches!(
                    kind,
                    KindName::Simulate | KindName::MonteCarlo | KindName::Pareto | KindName::SeatTest
                ),
            ),
            ("person", !raw.person.is_empty(), kind == KindName::SeatTest),
            ("seat_test", raw.seat_test.is_some(), kind == KindName::SeatTest),
        ] {
            if present && !wanted {
                return Err(self.error(
                    &root.key(table),
                    format!("has no meaning in a study of kind \"{kind}\""),
                ));
            }
        }
        if kind == KindName::Sensitivity
            && let Some(c) = &raw.constraints
        {
            for (key, set) in [
                ("max_extrapolated_share", c.max_extrapolated_share.is_some()),
                ("max_clamped_share", c.max_clamped_share.is_some()),
            ] {
                if set {
                    return Err(self.error(
                        &root.key("constraints").key(key),
                        "bounds a design's share of occupants, and a sensitivity study has no designs (it reports rows_outside_table)",
                    ));
                }
            }
            if !c.bound.is_empty() {
                return Err(self.error(
                    &root.key("constraints").key("bound"),
                    "bounds a statistic of a design's occupants, and a sensitivity study has no designs",
                ));
            }
        }
        let min_share = raw.constraints.as_ref().and_then(|c| c.min_feasible_share);
        if min_share.is_some() && kind != KindName::Pareto {
            return Err(self.error(
                &root.key("constraints").key("min_feasible_share"),
                "is a constraint on designs of a pareto search; monte-carlo studies report feasible_share",
            ));
        }
        Ok(Seated {
            foams,
            occupant,
            foam,
            outside_table,
            suspension,
            excitation,
            min_share,
        })
    }

    fn occupant(&self, o: &RawOccupant, at: &KeyPath) -> Result<Occupant, StudyError> {
        let body_mass_kg = self.positive(&at.key("body_mass_kg"), o.body_mass_kg)?;
        let fraction = o.seat_load_fraction;
        if !(fraction.is_finite() && fraction > 0.0 && fraction <= 1.0) {
            return Err(self.error(
                &at.key("seat_load_fraction"),
                format!("must be in (0, 1], got {fraction}"),
            ));
        }
        let frame = self.non_negative(&at.key("frame_mass_kg"), o.frame_mass_kg)?;
        let mut branches = Vec::with_capacity(o.branch.len());
        for (i, b) in o.branch.iter().enumerate() {
            let bp = at.key("branch").index(i);
            let mass = self.positive(&bp.key("mass_kg"), b.mass_kg)?;
            let branch = match (
                b.stiffness_n_per_m,
                b.damping_n_s_per_m,
                b.frequency_hz,
                b.damping_ratio,
            ) {
                (Some(k), Some(c), None, None) => {
                    let k = self.positive(&bp.key("stiffness_n_per_m"), k)?;
                    let c = self.non_negative(&bp.key("damping_n_s_per_m"), c)?;
                    Branch::raw(mass, k, c)
                }
                (None, None, Some(fr), Some(z)) => {
                    let fr = self.positive(&bp.key("frequency_hz"), fr)?;
                    let z = self.non_negative(&bp.key("damping_ratio"), z)?;
                    Branch::modal(mass, fr, z)
                }
                (k, c, fr, z) => {
                    return Err(self.error(
                        &bp,
                        branch_form_problem(k.is_some(), c.is_some(), fr.is_some(), z.is_some()),
                    ));
                }
            }
            .map_err(|e| self.error(&bp, e.to_string()))?;
            branches.push(branch);
        }
        let body = ParallelBody::new(frame, branches).map_err(|e| self.error(at, e.to_string()))?;
        Ok(Occupant {
            body_mass_kg,
            seat_load_fraction: fraction,
            body,
        })
    }

    fn foam(&self, f: &spec::RawFoam, at: &KeyPath) -> Result<Foam, StudyError> {
        let density = self.positive(&at.key("density_kg_per_m3"), f.density_kg_per_m3)?;
        let exponent = self.non_negative(&at.key("density_exponent"), f.density_exponent)?;
        let curve = StaticCurve::new(f.static_curve.strain.clone(), f.static_curve.stress_pa.clone())
            .map_err(|e| self.error(&at.key("static_curve"), e.to_string()))?;
        let dyn_at = at.key("dynamic");
        if f.dynamic.is_empty() {
            return Err(self.error(&dyn_at, "needs at least one [[foam.dynamic]] row"));
        }
        let mut rows = Vec::with_capacity(f.dynamic.len());
        for (i, d) in f.dynamic.iter().enumerate() {
            let dp = dyn_at.index(i);
            let constants =
                FractionalZener::new(d.k_pa, d.alpha, d.b_s_alpha, d.c1_pa, d.c2_pa_s_alpha).map_err(|e| {
                    let key = match &e {
                        crate::foam::FoamError::Inadmissible { rule, .. } => match rule.key() {
                            Some(k) => dp.key(k),
                            None => dp.clone(),
                        },
                        _ => dp.clone(),
                    };
                    self.error(&key, e.to_string())
                })?;
            rows.push(TableRow {
                pre_strain: d.pre_strain,
                strain_amplitude: d.strain_amplitude,
                constants,
            });
        }
        let table = OperatingTable::new(rows).map_err(|e| self.error(&dyn_at, e.to_string()))?;
        let name = if f.name.trim().is_empty() {
            "foam".to_owned()
        } else {
            f.name.trim().to_owned()
        };
        let fitted = crate::identify::fit_continuation(&table, &curve).law;
        let given = f.continuation.as_ref();
        let cont_at = at.key("continuation");
        let law = |name: &str, raw: Option<&spec::RawModulusLaw>, fitted: crate::foam::ModulusLaw| {
            let Some(r) = raw else { return Ok(fitted) };
            let here = cont_at.key(name);
            let amplitude = match (r.kraus_critical_amplitude, r.kraus_exponent, r.kraus_plateau_ratio) {
                (None, None, None) => crate::foam::AmplitudeLaw::Held,
                (Some(a), Some(m), Some(ratio)) => crate::foam::AmplitudeLaw::Kraus(
                    crate::foam::Kraus::new(a, m, ratio).map_err(|e| self.error(&here, e.to_string()))?,
                ),
                _ => {
                    return Err(self.error(
                        &here,
                        "give all three of kraus_critical_amplitude, kraus_exponent and kraus_plateau_ratio, or none (amplitude held at the table's edge)",
                    ));
                }
            };
            crate::foam::ModulusLaw::new(r.pre_strain_exponent, amplitude)
                .map_err(|e| self.error(&here.key("pre_strain_exponent"), e.to_string()))
        };
        let continuation = crate::foam::Continuation {
            k: law("k", given.and_then(|g| g.k.as_ref()), fitted.k)?,
            c1: law("c1", given.and_then(|g| g.c1.as_ref()), fitted.c1)?,
            excess: law("excess", given.and_then(|g| g.excess.as_ref()), fitted.excess)?,
        };
        Foam::new(name, density, exponent, curve, table)
            .map(|f| f.with_continuation(continuation))
            .map_err(|e| self.error(at, e.to_string()))
    }

    /// The `[[case]]` tables (or the single case of `[seat]`) of an evaluate or simulate study.
    /// With `auto_from_signal` (simulate), `strain_amplitude = "auto"` is solved on the study's
    /// `[signal]`, so it needs no excitation.
    fn cases(
        &self,
        raw: &RawStudy,
        foam: Option<&Foam>,
        excitation: Option<&Excitation>,
        auto_from_signal: bool,
    ) -> Result<Vec<Case>, StudyError> {
        let root = KeyPath::root();
        let Some(seat) = &raw.seat else {
            return Err(self.error(&root.key("seat"), "an evaluate or simulate study needs a [seat] table"));
        };
        let seat_at = root.key("seat");
        let single;
        let cases: Vec<(KeyPath, &spec::RawCase)> = if raw.case.is_empty() {
            single = spec::RawCase {
                name: raw.study.name.clone(),
                cushion: true,
                thickness_m: None,
                contact_area_m2: None,
                plate_mass_kg: None,
                pre_strain: None,
                strain_amplitude: None,
                density_kg_per_m3: None,
                excitation: None,
                foam_model: None,
                foam: None,
                suspension: None,
            };
            vec![(seat_at.clone(), &single)]
        } else {
            raw.case
                .iter()
                .enumerate()
                .map(|(i, c)| (root.key("case").index(i), c))
                .collect()
        };
        let mut out = Vec::with_capacity(cases.len());
        for (at, c) in cases {
            let name = c.name.trim().to_owned();
            if name.is_empty() {
                return Err(self.error(&at.key("name"), "must not be empty"));
            }
            if out.iter().any(|o: &Case| o.name == name) {
                return Err(self.error(&at.key("name"), format!("two cases are named \"{name}\"")));
            }
            // A key comes from the case when it overrides [seat], else from [seat].
            let from = |case_has: bool, key: &str| if case_has { at.key(key) } else { seat_at.key(key) };
            let plate_key = from(c.plate_mass_kg.is_some(), "plate_mass_kg");
            let plate_mass_kg = self.non_negative(&plate_key, c.plate_mass_kg.unwrap_or(seat.plate_mass_kg))?;
            let own_foam = c.foam.as_ref().map(|f| self.foam(f, &at.key("foam"))).transpose()?;
            if c.suspension.is_some() && raw.suspension.is_none() {
                return Err(self.error(
                    &at.key("suspension"),
                    "switches the study's [suspension] on or off for this case, so the study needs a [suspension]",
                ));
            }
            let cushion = if !c.cushion {
                for (key, set) in [
                    ("thickness_m", c.thickness_m.is_some()),
                    ("contact_area_m2", c.contact_area_m2.is_some()),
                    ("pre_strain", c.pre_strain.is_some()),
                    ("strain_amplitude", c.strain_amplitude.is_some()),
                    ("density_kg_per_m3", c.density_kg_per_m3.is_some()),
                    ("foam", c.foam.is_some()),
                ] {
                    if set {
                        return Err(self.error(&at.key(key), "has no meaning with cushion = false (the rigid seat)"));
                    }
                }
                None
            } else {
                let Some(foam) = own_foam.as_ref().or(foam) else {
                    return Err(self.error(
                        &root.key("foam"),
                        format!(
                            "case \"{name}\" has a cushion, so the study needs a [foam] table (or the case its own \
                             foam = {{ from = \"foams/…\" }})"
                        ),
                    ));
                };
                let need =
                    |case_v: Option<f64>, seat_v: Option<f64>, key: &str| -> Result<(KeyPath, f64), StudyError> {
                        match (case_v, seat_v) {
                            (Some(v), _) => Ok((at.key(key), v)),
                            (None, Some(v)) => Ok((seat_at.key(key), v)),
                            (None, None) => Err(self.error(
                                &seat_at.key(key),
                                format!("is required for the cushion of case \"{name}\""),
                            )),
                        }
                    };
                let (k, thickness) = need(c.thickness_m, seat.thickness_m, "thickness_m")?;
                let thickness_m = self.non_negative(&k, thickness)?;
                let (k, area) = need(c.contact_area_m2, seat.contact_area_m2, "contact_area_m2")?;
                let contact_area_m2 = self.positive(&k, area)?;
                let (k, amp) = match (c.strain_amplitude, seat.strain_amplitude) {
                    (Some(v), _) => (at.key("strain_amplitude"), v),
                    (None, Some(v)) => (seat_at.key("strain_amplitude"), v),
                    (None, None) => {
                        return Err(self.error(
                            &seat_at.key("strain_amplitude"),
                            format!("is required for the cushion of case \"{name}\" (a number or \"auto\")"),
                        ));
                    }
                };
                let strain_amplitude = match amp {
                    AutoOr::Value(v) => Amplitude::Given(self.positive(&k, v)?),
                    AutoOr::Auto => {
                        if c.excitation.is_none() && excitation.is_none() && !auto_from_signal {
                            return Err(self.error(
                                &k,
                                "\"auto\" is the r.m.s. strain under the excitation, so the study needs an [excitation]",
                            ));
                        }
                        Amplitude::Auto
                    }
                };
                let density_key = from(c.density_kg_per_m3.is_some(), "density_kg_per_m3");
                let density = c
                    .density_kg_per_m3
                    .or(seat.density_kg_per_m3)
                    .unwrap_or(foam.reference_density_kg_per_m3());
                let density_kg_per_m3 = self.positive(&density_key, density)?;
                let pre_key = from(c.pre_strain.is_some(), "pre_strain");
                let pre_strain = match c.pre_strain.unwrap_or(seat.pre_strain) {
                    AutoOr::Auto => PreStrain::Auto,
                    AutoOr::Value(v) if v.is_finite() && (0.0..1.0).contains(&v) => PreStrain::Given(v),
                    AutoOr::Value(v) => {
                        return Err(self.error(&pre_key, format!("must be in [0, 1) or \"auto\", got {v}")));
                    }
                };
                Some(CushionDesign {
                    thickness_m,
                    contact_area_m2,
                    density_kg_per_m3,
                    pre_strain,
                    strain_amplitude,
                })
            };
            let excitation = match &c.excitation {
                Some(e) => Some(self.excitation(e, &at.key("excitation"))?),
                None => excitation.cloned(),
            };
            out.push(Case {
                name,
                key: at.clone(),
                plate_mass_kg,
                cushion,
                excitation,
                foam: own_foam,
                suspended: raw.suspension.is_some() && c.suspension != Some(false),
            });
        }
        Ok(out)
    }
}
