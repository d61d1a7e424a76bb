//! `seatopt compare`: the designs or cases of several results folders of one kind, side by side.
//!
//! Each kind has one table whose rows are the things compared ([`CompareKind`]): evaluate and
//! simulate `summary.parquet` (cases), monte-carlo `designs.parquet` (designs and their
//! statistics), pareto `front.parquet` (the front's designs), sensitivity `sobol.parquet` (input
//! → output), identify-body `parameters.parquet`, identify-foam `constants.parquet`. The folders'
//! kinds come from their Parquet metadata (`seatopt.study_kind`); folders of different kinds are
//! refused.
//!
//! `compare.parquet` has one row per compared item: `folder` (as given), `item` (the case,
//! design or row label), `delta_reference` (`folder | item` of the row the deltas are taken
//! against), `match` (how it was paired: "itself", "label", "exact design", "nearest design",
//! "first row") and `match_distance`, every column of the kind's table (the union over the
//! folders, null where a folder lacks it), then `<column>_delta` for every numeric column: the
//! value minus the reference's. Designs (monte-carlo, pareto) are paired by their design-variable
//! values: the first folder's design with the same values, else the nearest in the design space
//! with each variable scaled by its range over all rows (Euclidean, in `match_distance`). Other
//! items (cases, Sobol' pairs, fitted parameters) are paired by label, `--match LATER=FIRST`
//! pairing renamed ones; an item with no partner is taken against the first folder's first row.
//!
//! Beside it, `report.html` and `report.md` show the folders, the main columns with their deltas,
//! and an overlay figure where the kind has one: |M| curves of evaluate folders (from
//! `curves.parquet`), the designs' p5/p50/mean/p95 of the first objective as grouped bars for
//! monte-carlo, and the fronts on the first two objectives the pareto folders share.

use super::export::{provenance, result_tables};
use super::plot;
use super::report::Report;
use polars::prelude::*;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a comparison failed; every variant names the folder or file concerned.
#[derive(Debug, Error)]
pub enum CompareError {
    #[error(transparent)]
    Folder(#[from] super::export::ExportError),
    #[error(
        "{first} holds a study of kind {first_kind} but {other} one of kind {other_kind}: compare folders of one kind"
    )]
    MixedKinds {
        first: PathBuf,
        first_kind: String,
        other: PathBuf,
        other_kind: String,
    },
    #[error("{path}: the kind `{kind}` has no comparison table")]
    UnknownKind { path: PathBuf, kind: String },
    #[error("compare needs at least two results folders, got {0}")]
    TooFew(usize),
    #[error("{path}: {reason}")]
    Read { path: PathBuf, reason: String },
    #[error("{path}: cannot write: {reason}")]
    Write { path: PathBuf, reason: String },
}

impl CompareError {
    fn read(path: &Path, e: impl std::fmt::Display) -> Self {
        CompareError::Read {
            path: path.to_owned(),
            reason: e.to_string(),
        }
    }

    fn write(path: &Path, e: impl std::fmt::Display) -> Self {
        CompareError::Write {
            path: path.to_owned(),
            reason: e.to_string(),
        }
    }
}

/// How a row of a kind's table is labelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ItemLabel {
    /// The text of one column (`case`, `design`, `parameter`).
    Column(&'static str),
    /// `design <design_id>` (pareto).
    DesignId,
    /// `<input> → <output>` (sensitivity).
    InputOutput,
    /// `pre-strain <p>, amplitude <a>` (identify-foam).
    OperatingPoint,
}

/// What is compared for one study kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CompareKind {
    /// The table's file name.
    pub table: &'static str,
    pub label: ItemLabel,
    /// Whether equal labels in two studies name the same thing (then deltas pair them).
    pub labels_match_across_studies: bool,
    /// Whether rows are designs, paired by their design-variable values (monte-carlo, pareto).
    pub match_by_design: bool,
}

impl CompareKind {
    /// The comparison of `kind` (a `seatopt.study_kind` value), if it has one.
    pub fn of(kind: &str) -> Option<Self> {
        let (table, label, labels_match_across_studies) = match kind {
            "evaluate" | "simulate" => ("summary.parquet", ItemLabel::Column("case"), true),
            "monte-carlo" => ("designs.parquet", ItemLabel::Column("design"), false),
            "pareto" => ("front.parquet", ItemLabel::DesignId, false),
            "seat-test" => ("seat_test.parquet", ItemLabel::Column("person"), true),
            "sensitivity" => ("sobol.parquet", ItemLabel::InputOutput, true),
            "identify-body" => ("parameters.parquet", ItemLabel::Column("parameter"), true),
            "identify-foam" => ("constants.parquet", ItemLabel::OperatingPoint, true),
            _ => return None,
        };
        Some(Self {
            table,
            label,
            labels_match_across_studies,
            match_by_design: matches!(kind, "monte-carlo" | "pareto"),
        })
    }
}

/// What a comparison wrote.
#[derive(Debug, Clone)]
pub struct Compared {
    pub kind: String,
    pub out: PathBuf,
    pub written: Vec<PathBuf>,
    /// Rows of compare.parquet.
    pub rows: usize,
}

fn read_frame(path: &Path) -> Result<DataFrame, CompareError> {
    let file = std::fs::File::open(path).map_err(|e| CompareError::read(path, e))?;
    ParquetReader::new(file)
        .finish()
        .map_err(|e| CompareError::read(path, e))
}

fn text_cell(df: &DataFrame, column: &str, row: usize, path: &Path) -> Result<String, CompareError> {
    let c = df
        .column(column)
        .map_err(|e| CompareError::read(path, e))?
        .get(row)
        .map_err(|e| CompareError::read(path, e))?;
    Ok(match c {
        AnyValue::String(s) => s.to_owned(),
        AnyValue::StringOwned(s) => s.to_string(),
        AnyValue::Null => String::new(),
        other => other.to_string(),
    })
}

/// The label of every row of a kind's table.
fn item_labels(df: &DataFrame, label: ItemLabel, path: &Path) -> Result<Vec<String>, CompareError> {
    (0..df.height())
        .map(|r| {
            Ok(match label {
                ItemLabel::Column(c) => text_cell(df, c, r, path)?,
                ItemLabel::DesignId => format!("design {}", text_cell(df, "design_id", r, path)?),
                ItemLabel::InputOutput => format!(
                    "{} → {}",
                    text_cell(df, "input", r, path)?,
                    text_cell(df, "output", r, path)?
                ),
                ItemLabel::OperatingPoint => format!(
                    "pre-strain {}, amplitude {}",
                    text_cell(df, "pre_strain", r, path)?,
                    text_cell(df, "strain_amplitude", r, path)?
                ),
            })
        })
        .collect()
}

/// A folder's name for labels: its last component.
fn folder_name(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| dir.display().to_string())
}

/// The numeric values of `column` as f64 (null: None); all None when the frame lacks it.
fn f64_values(df: &DataFrame, column: &str) -> Vec<Option<f64>> {
    match df.column(column).and_then(|c| c.cast(&DataType::Float64)) {
        Ok(c) => match c.f64() {
            Ok(ca) => ca.iter().collect(),
            Err(_) => vec![None; df.height()],
        },
        Err(_) => vec![None; df.height()],
    }
}

/// A text column's values (`None` where null or absent).
fn str_values(df: &DataFrame, column: &str) -> Vec<Option<String>> {
    match df.column(column).and_then(|c| c.cast(&DataType::String)) {
        Ok(c) => match c.str() {
            Ok(ca) => ca.iter().map(|v| v.map(str::to_owned)).collect(),
            Err(_) => vec![None; df.height()],
        },
        Err(_) => vec![None; df.height()],
    }
}

/// One folder's table, read for comparison.
struct FolderTable {
    dir: PathBuf,
    path: PathBuf,
    frame: DataFrame,
    labels: Vec<String>,
}

/// Compare the results folders `dirs` (at least two, of one kind) into `out` (default:
/// `compare/` beside the first folder); see the module doc.
pub fn compare_results(dirs: &[PathBuf], out: Option<&Path>, aliases: &[LabelAlias]) -> Result<Compared, CompareError> {
    if dirs.len() < 2 {
        return Err(CompareError::TooFew(dirs.len()));
    }
    let mut kinds = Vec::new();
    for dir in dirs {
        let tables = result_tables(dir)?;
        kinds.push(provenance(dir, &tables)?.kind);
    }
    for (dir, kind) in dirs.iter().zip(&kinds).skip(1) {
        if *kind != kinds[0] {
            return Err(CompareError::MixedKinds {
                first: dirs[0].clone(),
                first_kind: kinds[0].clone(),
                other: dir.clone(),
                other_kind: kind.clone(),
            });
        }
    }
    let kind = kinds[0].clone();
    let spec = CompareKind::of(&kind).ok_or_else(|| CompareError::UnknownKind {
        path: dirs[0].clone(),
        kind: kind.clone(),
    })?;
    let mut folders = Vec::new();
    for dir in dirs {
        let path = dir.join(spec.table);
        let frame = read_frame(&path)?;
        let labels = item_labels(&frame, spec.label, &path)?;
        folders.push(FolderTable {
            dir: dir.clone(),
            path,
            frame,
            labels,
        });
    }
    let out = out.map(Path::to_owned).unwrap_or_else(|| {
        dirs[0]
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .join("compare")
    });
    let mut table = comparison_table(&folders, spec, aliases)?;
    let parquet = out.join("compare.parquet");
    let metadata = vec![
        ("seatopt.version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
        ("seatopt.compare_kind".to_owned(), kind.clone()),
        (
            "seatopt.compare_folders".to_owned(),
            serde_json::to_string(&dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>())
                .unwrap_or_default(),
        ),
    ];
    super::write_parquet_atomic(&parquet, &mut table, &metadata).map_err(|e| CompareError::write(&parquet, e))?;
    let mut written = vec![parquet];
    written.extend(write_report(&folders, &kind, &table, &out)?);
    Ok(Compared {
        kind,
        out,
        written,
        rows: table.height(),
    })
}

/// The type a union column takes in compare.parquet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ColumnType {
    Float,
    Int,
    Bool,
    Text,
}

impl ColumnType {
    fn of(dtype: &DataType) -> Self {
        if dtype.is_float() {
            ColumnType::Float
        } else if dtype.is_integer() {
            ColumnType::Int
        } else if *dtype == DataType::Boolean {
            ColumnType::Bool
        } else {
            ColumnType::Text
        }
    }

    fn dtype(self) -> DataType {
        match self {
            ColumnType::Float => DataType::Float64,
            ColumnType::Int => DataType::Int64,
            ColumnType::Bool => DataType::Boolean,
            ColumnType::Text => DataType::String,
        }
    }

    fn numeric(self) -> bool {
        matches!(self, ColumnType::Float | ColumnType::Int)
    }
}

/// `--match A=B`: an item labelled `A` in a later folder is paired with the first folder's `B` (a
/// renamed case).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabelAlias {
    pub later: String,
    pub first: String,
}

impl std::str::FromStr for LabelAlias {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        match text.split_once('=') {
            Some((a, b)) if !a.trim().is_empty() && !b.trim().is_empty() => Ok(LabelAlias {
                later: a.trim().to_owned(),
                first: b.trim().to_owned(),
            }),
            _ => Err(format!(
                "`{text}`: give LATER=FIRST, the item's label in a later folder and the first folder's label it is paired with"
            )),
        }
    }
}

/// How a row was paired with its reference row of the first folder (the `match` column).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Pairing {
    /// A row of the first folder: its own reference.
    Itself,
    /// The same label (or a `--match` alias).
    Label,
    /// The same design-variable values.
    Exact,
    /// The nearest design in the normalised design space (`match_distance`).
    Nearest(f64),
    /// Nothing to pair by: the first folder's first row.
    FirstRow,
}

impl Pairing {
    fn as_str(self) -> &'static str {
        match self {
            Pairing::Itself => "itself",
            Pairing::Label => "label",
            Pairing::Exact => "exact design",
            Pairing::Nearest(_) => "nearest design",
            Pairing::FirstRow => "first row",
        }
    }

    fn distance(self) -> Option<f64> {
        match self {
            Pairing::Exact => Some(0.0),
            Pairing::Nearest(d) => Some(d),
            _ => None,
        }
    }
}

/// For each row of every folder (in order), its reference row of the first folder and how it was
/// paired: designs by their design-variable values (exact, else the nearest after scaling each
/// variable by its range over all rows), other items by label.
fn pairings(folders: &[FolderTable], spec: CompareKind, aliases: &[LabelAlias]) -> Vec<(usize, Pairing)> {
    let first = &folders[0];
    let variables: Vec<&str> = if spec.match_by_design {
        crate::study::design::VARIABLES
            .iter()
            .copied()
            .filter(|v| folders.iter().all(|f| f.frame.column(v).is_ok()))
            .collect()
    } else {
        Vec::new()
    };
    let values: Vec<Vec<Vec<Option<f64>>>> = folders
        .iter()
        .map(|f| variables.iter().map(|v| f64_values(&f.frame, v)).collect())
        .collect();
    // Each variable's range over all rows (0: constant, left out of the distance).
    let ranges: Vec<f64> = (0..variables.len())
        .map(|k| {
            let all = values.iter().flat_map(|f| f[k].iter().flatten().copied());
            let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
            if hi > lo { hi - lo } else { 0.0 }
        })
        .collect();
    // The foam is categorical: a design pairs with one of the same foam when the two folders
    // share a foam (a study of two foams against another); folders of different foams (one study
    // per foam) pair by the other variables alone.
    let foams: Vec<Vec<Option<String>>> = folders.iter().map(|f| str_values(&f.frame, "foam")).collect();
    let shares_foam: Vec<bool> = foams
        .iter()
        .map(|f| {
            f.iter()
                .flatten()
                .any(|name| foams[0].iter().flatten().any(|x| x == name))
        })
        .collect();
    let distance = |fa: usize, ra: usize, rb: usize| -> f64 {
        if spec.match_by_design && shares_foam[fa] && foams[fa][ra] != foams[0][rb] {
            return f64::INFINITY;
        }
        let mut sum = 0.0;
        for k in 0..variables.len() {
            let (a, b) = (values[fa][k][ra], values[0][k][rb]);
            match (a, b) {
                (Some(a), Some(b)) if ranges[k] > 0.0 => sum += ((a - b) / ranges[k]).powi(2),
                (Some(a), Some(b)) if a != b => return f64::INFINITY,
                (None, Some(_)) | (Some(_), None) => return f64::INFINITY,
                _ => {}
            }
        }
        sum.sqrt()
    };
    let mut out = Vec::new();
    for (fi, f) in folders.iter().enumerate() {
        for (r, label) in f.labels.iter().enumerate() {
            if fi == 0 {
                out.push((r, Pairing::Itself));
                continue;
            }
            if spec.match_by_design && !variables.is_empty() && first.frame.height() > 0 {
                let (best, d) = (0..first.frame.height())
                    .map(|rb| (rb, distance(fi, r, rb)))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .expect("the first folder has rows");
                if d.is_finite() {
                    out.push((
                        best,
                        if d <= 1e-12 {
                            Pairing::Exact
                        } else {
                            Pairing::Nearest(d)
                        },
                    ));
                    continue;
                }
            }
            let wanted = aliases
                .iter()
                .find(|a| &a.later == label)
                .map_or(label.as_str(), |a| a.first.as_str());
            let by_label = (spec.labels_match_across_studies || aliases.iter().any(|a| &a.later == label))
                .then(|| first.labels.iter().position(|l| l == wanted))
                .flatten();
            out.push(match by_label {
                Some(i) => (i, Pairing::Label),
                None => (0, Pairing::FirstRow),
            });
        }
    }
    out
}

/// compare.parquet's frame; see the module doc.
fn comparison_table(
    folders: &[FolderTable],
    spec: CompareKind,
    aliases: &[LabelAlias],
) -> Result<DataFrame, CompareError> {
    // The union of the columns, in first-seen order; a float anywhere makes a numeric column float.
    let mut columns: Vec<(String, ColumnType)> = Vec::new();
    for f in folders {
        for c in f.frame.columns() {
            let t = ColumnType::of(c.dtype());
            match columns.iter_mut().find(|(n, _)| n == c.name().as_str()) {
                Some((_, known)) if *known == ColumnType::Int && t == ColumnType::Float => *known = t,
                Some((_, known)) if *known != t && !(known.numeric() && t.numeric()) => *known = ColumnType::Text,
                Some(_) => {}
                None => columns.push((c.name().to_string(), t)),
            }
        }
    }
    let rows: usize = folders.iter().map(|f| f.frame.height()).sum();
    let mut folder_col = Vec::with_capacity(rows);
    let mut item_col = Vec::with_capacity(rows);
    let mut reference_row = Vec::with_capacity(rows);
    let mut reference_col = Vec::with_capacity(rows);
    let first = &folders[0];
    let paired = pairings(folders, spec, aliases);
    let mut next = paired.iter();
    for f in folders {
        for label in &f.labels {
            let &(r, _) = next.next().expect("one pairing per row");
            folder_col.push(f.dir.display().to_string());
            item_col.push(label.clone());
            reference_row.push(r);
            reference_col.push(format!(
                "{} | {}",
                first.dir.display(),
                first.labels.get(r).map_or("", String::as_str)
            ));
        }
    }
    let mut out: Vec<Column> = vec![
        Column::new("folder".into(), folder_col),
        Column::new("item".into(), item_col),
        Column::new("delta_reference".into(), reference_col),
        Column::new(
            "match".into(),
            paired.iter().map(|(_, p)| p.as_str()).collect::<Vec<_>>(),
        ),
        Column::new(
            "match_distance".into(),
            paired.iter().map(|(_, p)| p.distance()).collect::<Vec<_>>(),
        ),
    ];
    let mut deltas = Vec::new();
    for (name, t) in &columns {
        let mut joined: Option<Series> = None;
        for f in folders {
            let part = match f.frame.column(name) {
                Ok(c) => c
                    .as_materialized_series()
                    .cast(&t.dtype())
                    .map_err(|e| CompareError::read(&f.path, format!("column `{name}`: {e}")))?,
                Err(_) => Series::full_null(name.as_str().into(), f.frame.height(), &t.dtype()),
            };
            match joined.as_mut() {
                Some(j) => {
                    j.append(&part)
                        .map_err(|e| CompareError::read(&f.path, format!("column `{name}`: {e}")))?;
                }
                None => joined = Some(part),
            }
        }
        let joined = joined.expect("at least two folders");
        if t.numeric() {
            let values: Vec<Option<f64>> = joined
                .cast(&DataType::Float64)
                .ok()
                .and_then(|s| s.f64().ok().map(|ca| ca.iter().collect()))
                .unwrap_or_else(|| vec![None; rows]);
            let delta: Vec<Option<f64>> = values
                .iter()
                .zip(&reference_row)
                .map(|(v, &r)| Some((*v)? - values[r]?))
                .collect();
            deltas.push(Column::new(format!("{name}_delta").into(), delta));
        }
        out.push(joined.into_column());
    }
    out.extend(deltas);
    DataFrame::new(rows, out).map_err(|e| CompareError::read(&folders[0].path, e))
}

/// Columns shown in the report's table, when present: the quantities seat engineers look at first.
const REPORT_COLUMNS: &[&str] = &[
    "peak_apparent_mass_kg",
    "peak_frequency_hz",
    "seat_value",
    "seat_vdv_m_s1_75",
    "peak_apparent_mass_kg_p95",
    "peak_apparent_mass_kg_mean",
    "seat_value_mean",
    "seat_vdv_m_s1_75_p95",
    "foam_mass_kg",
    "feasible_share",
    "s1",
    "st",
    "value",
];

/// A column of the report's table: its values and their deltas, row by row.
struct ShownColumn {
    values: Vec<Option<f64>>,
    deltas: Vec<Option<f64>>,
}

fn short(v: Option<f64>) -> String {
    match v {
        None => "–".to_owned(),
        Some(0.0) => "0".to_owned(),
        Some(v) if v.abs() >= 1e4 || v.abs() < 1e-3 => format!("{v:.4e}"),
        Some(v) => format!("{v:.4}"),
    }
}

fn write_report(
    folders: &[FolderTable],
    kind: &str,
    table: &DataFrame,
    out: &Path,
) -> Result<Vec<PathBuf>, CompareError> {
    let fig = out.join("figures");
    let mut report = Report::new(format!(
        "seatopt compare: {}",
        folders
            .iter()
            .map(|f| folder_name(&f.dir))
            .collect::<Vec<_>>()
            .join(" vs ")
    ));
    report.paragraph(format!(
        "Results folders of kind {kind} compared item by item ({} folders); deltas are against the first folder, {}: \
         a design against the design there with the same design-variable values, else the nearest one in the \
         design space scaled by each variable's range (the distance in match_distance); another item against the \
         item of the same label (or of its --match alias), else the first row. The column \"paired with\" names \
         the reference of each row. Every column and its delta is in compare.parquet.",
        folders.len(),
        folders[0].dir.display()
    ));
    let pairs: Vec<(String, String)> = folders
        .iter()
        .map(|f| {
            (
                f.dir.display().to_string(),
                format!("{} rows of {}", f.frame.height(), f.path.display()),
            )
        })
        .collect();
    report.key_values("Folders", &pairs);
    let shown: Vec<&str> = REPORT_COLUMNS
        .iter()
        .copied()
        .filter(|c| table.column(&format!("{c}_delta")).is_ok())
        .take(4)
        .collect();
    let mut headers = vec!["folder".to_owned(), "item".to_owned(), "paired with".to_owned()];
    for c in &shown {
        headers.push((*c).to_owned());
        headers.push(format!("Δ {c}"));
    }
    let items = text_values(table, "item");
    let folder_col = text_values(table, "folder");
    let references = text_values(table, "delta_reference");
    let how = text_values(table, "match");
    let distance = f64_values(table, "match_distance");
    let values: Vec<ShownColumn> = shown
        .iter()
        .map(|c| ShownColumn {
            values: f64_values(table, c),
            deltas: f64_values(table, &format!("{c}_delta")),
        })
        .collect();
    let rows: Vec<Vec<String>> = (0..table.height().min(200))
        .map(|r| {
            let reference = references[r].rsplit(" | ").next().unwrap_or("").to_owned();
            let paired = match (how[r].as_str(), distance[r]) {
                ("itself", _) => "–".to_owned(),
                ("nearest design", Some(d)) => format!("{reference} (nearest, distance {})", short(Some(d))),
                (h, _) => format!("{reference} ({h})"),
            };
            let mut row = vec![folder_col[r].clone(), items[r].clone(), paired];
            for column in &values {
                row.push(short(column.values[r]));
                row.push(short(column.deltas[r]));
            }
            row
        })
        .collect();
    report.table("Side by side", &headers, &rows);
    if table.height() > 200 {
        report.paragraph(format!(
            "The first 200 of {} rows; compare.parquet holds them all.",
            table.height()
        ));
    }
    let figure = match kind {
        "evaluate" => Some(apparent_mass_overlay(folders, &fig)?),
        "monte-carlo" => statistics_bars(folders, &fig)?,
        "pareto" => {
            let (paths, note) = front_overlay(folders, &fig)?;
            if let Some(note) = note {
                report.paragraph(note);
            }
            if let Some(hv) = common_hypervolume(folders)? {
                let rows: Vec<Vec<String>> = folders
                    .iter()
                    .zip(&hv.hypervolume)
                    .map(|(f, v)| {
                        vec![
                            f.dir.display().to_string(),
                            crate::number::Short(*v).to_string(),
                            crate::number::Short(v / hv.hypervolume[0]).to_string(),
                        ]
                    })
                    .collect();
                report.table(
                    &format!(
                        "Fronts by a common-reference hypervolume (objectives {}, reference point [{}]: each objective's \
                         worst front value over all folders plus a tenth of its range)",
                        hv.objectives.join(", "),
                        hv.reference.iter().map(|r| short(Some(*r))).collect::<Vec<_>>().join(", ")
                    ),
                    &["folder", "hypervolume", "ratio to the first"],
                    &rows,
                );
            }
            paths
        }
        _ => None,
    };
    let mut written = Vec::new();
    if let Some((heading, paths)) = figure {
        report
            .figure(&heading, &paths)
            .map_err(|e| CompareError::write(&fig, e))?;
        written.extend(paths);
    }
    let files = report
        .write(out, Path::new("figures"))
        .map_err(|e| CompareError::write(out, e))?;
    written.push(files.html);
    written.push(files.markdown);
    Ok(written)
}

fn text_values(df: &DataFrame, column: &str) -> Vec<String> {
    df.column(column)
        .ok()
        .and_then(|c| {
            c.str()
                .ok()
                .map(|ca| ca.iter().map(|v| v.unwrap_or("").to_owned()).collect())
        })
        .unwrap_or_else(|| vec![String::new(); df.height()])
}

type Figure = (String, Vec<PathBuf>);

/// |M| of every case of every evaluate folder, overlaid.
fn apparent_mass_overlay(folders: &[FolderTable], fig: &Path) -> Result<Figure, CompareError> {
    let mut series = Vec::new();
    for f in folders {
        let path = f.dir.join("curves.parquet");
        let curves = read_frame(&path)?;
        let cases = text_values(&curves, "case");
        let freq = f64_values(&curves, "frequency_hz");
        let abs = f64_values(&curves, "apparent_mass_abs_kg");
        let mut order: Vec<String> = Vec::new();
        for c in &cases {
            if !order.contains(c) {
                order.push(c.clone());
            }
        }
        for case in order {
            let (x, y): (Vec<f64>, Vec<f64>) = (0..curves.height())
                .filter(|&r| cases[r] == case)
                .map(|r| (freq[r].unwrap_or(f64::NAN), abs[r].unwrap_or(f64::NAN)))
                .unzip();
            series.push(plot::Series {
                name: format!("{}: {case}", folder_name(&f.dir)),
                x,
                y,
            });
        }
    }
    let chart = plot::LineChart {
        title: "Apparent mass |M| of every case".to_owned(),
        x_label: "frequency f (Hz)".to_owned(),
        y_label: "|M| (kg)".to_owned(),
        series,
        ..Default::default()
    };
    let paths = plot::line_chart(&fig.join("apparent_mass"), &chart).map_err(|e| CompareError::write(fig, e))?;
    Ok(("Apparent mass of the compared cases".to_owned(), paths))
}

/// The first objective's statistics of every design of every monte-carlo folder, as grouped bars.
fn statistics_bars(folders: &[FolderTable], fig: &Path) -> Result<Option<Figure>, CompareError> {
    let first = &folders[0].frame;
    let Some(objective) = first
        .get_column_names()
        .iter()
        .find_map(|n| n.as_str().strip_suffix("_mean").map(str::to_owned))
    else {
        return Ok(None);
    };
    let stats = ["p5", "p50", "mean", "p95"];
    let mut categories = Vec::new();
    let mut groups: Vec<plot::BarGroup> = stats
        .iter()
        .map(|s| plot::BarGroup {
            name: (*s).to_owned(),
            ..Default::default()
        })
        .collect();
    for f in folders {
        let columns: Vec<Vec<Option<f64>>> = stats
            .iter()
            .map(|s| f64_values(&f.frame, &format!("{objective}_{s}")))
            .collect();
        for (r, label) in f.labels.iter().enumerate() {
            categories.push(format!("{}: {label}", folder_name(&f.dir)));
            for (g, c) in groups.iter_mut().zip(&columns) {
                g.values.push(c[r].unwrap_or(f64::NAN));
            }
        }
    }
    let chart = plot::BarChart {
        title: format!("{objective} per design: p5, p50, mean, p95"),
        x_label: "design".to_owned(),
        y_label: objective.clone(),
        categories,
        groups,
    };
    let paths =
        plot::bar_chart_with_errors(&fig.join("statistics"), &chart).map_err(|e| CompareError::write(fig, e))?;
    Ok(Some((format!("{objective} of the compared designs"), paths)))
}

/// The objective columns of a pareto folder, from its study.
fn pareto_objectives(dir: &Path) -> Result<Vec<String>, CompareError> {
    Ok(pareto_senses(dir)?.into_iter().map(|(name, _)| name).collect())
}

/// Each objective of a pareto folder's study: its column name and whether it is maximised.
fn pareto_senses(dir: &Path) -> Result<Vec<(String, bool)>, CompareError> {
    let study = super::figures::study_of(dir).map_err(|e| CompareError::read(dir, e))?;
    Ok(match &study.kind {
        crate::study::StudyKind::Pareto(spec) => spec.objectives.iter().map(|o| (o.name(), o.maximise)).collect(),
        _ => Vec::new(),
    })
}

/// The fronts' hypervolumes against one reference point, on the objectives every folder shares
/// (each in the sense it is searched in: a maximised one negated). The reference is, per
/// objective, the worst value of any folder's feasible front member plus a tenth of the range
/// over all of them, so every member dominates it and the folders are measured alike.
struct CommonHypervolume {
    /// The shared objectives' columns.
    objectives: Vec<String>,
    /// The reference point, in the objectives' own sign.
    reference: Vec<f64>,
    /// Per folder, in order.
    hypervolume: Vec<f64>,
}

fn common_hypervolume(folders: &[FolderTable]) -> Result<Option<CommonHypervolume>, CompareError> {
    let senses: Vec<Vec<(String, bool)>> = folders
        .iter()
        .map(|f| pareto_senses(&f.dir))
        .collect::<Result<_, _>>()?;
    let shared: Vec<(String, bool)> = senses[0]
        .iter()
        .filter(|o| senses.iter().all(|s| s.contains(o)))
        .cloned()
        .collect();
    if shared.len() < 2 {
        return Ok(None);
    }
    // Every folder's feasible front members in the searched sense.
    let points: Vec<Vec<Vec<f64>>> = folders
        .iter()
        .map(|f| {
            let violation = f64_values(&f.frame, "violation");
            let columns: Vec<Vec<Option<f64>>> = shared.iter().map(|(o, _)| f64_values(&f.frame, o)).collect();
            (0..f.frame.height())
                .filter(|&r| violation.get(r).copied().flatten().is_none_or(|v| v <= 0.0))
                .filter_map(|r| {
                    shared
                        .iter()
                        .zip(&columns)
                        .map(|((_, max), c)| c[r].filter(|v| v.is_finite()).map(|v| if *max { -v } else { v }))
                        .collect::<Option<Vec<f64>>>()
                })
                .collect()
        })
        .collect();
    let all: Vec<&Vec<f64>> = points.iter().flatten().collect();
    if all.is_empty() {
        return Ok(None);
    }
    let searched_reference: Vec<f64> = (0..shared.len())
        .map(|k| {
            let (lo, hi) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p[k]), b.max(p[k]))
            });
            let span = if hi > lo { hi - lo } else { hi.abs().max(1.0) };
            hi + 0.1 * span
        })
        .collect();
    let hypervolume = points
        .iter()
        .map(|p| crate::algo::hypervolume::hypervolume(p, &searched_reference).unwrap_or(f64::NAN))
        .collect();
    Ok(Some(CommonHypervolume {
        reference: shared
            .iter()
            .zip(&searched_reference)
            .map(|((_, max), r)| if *max { -r } else { *r })
            .collect(),
        objectives: shared.into_iter().map(|(o, _)| o).collect(),
        hypervolume,
    }))
}

/// The fronts on the first two objectives every pareto folder has, each sorted along the first;
/// with one shared objective, that objective against the first design variable they share (and a
/// note saying so); with none, no figure and a note saying why.
fn front_overlay(folders: &[FolderTable], fig: &Path) -> Result<(Option<Figure>, Option<String>), CompareError> {
    let objectives: Vec<Vec<String>> = folders
        .iter()
        .map(|f| pareto_objectives(&f.dir))
        .collect::<Result<_, _>>()?;
    let shared: Vec<&String> = objectives[0]
        .iter()
        .filter(|o| objectives.iter().all(|os| os.contains(o)))
        .collect();
    let listed: Vec<String> = folders
        .iter()
        .zip(&objectives)
        .map(|(f, os)| format!("{}: {}", folder_name(&f.dir), os.join(", ")))
        .collect();
    // Columns every front has that are neither objectives nor bookkeeping: the design variables.
    let bookkeeping = ["design_id", "feasible_share", "violation", "rank", "crowding_distance"];
    let variables: Vec<String> = folders[0]
        .frame
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .filter(|n| !bookkeeping.contains(&n.as_str()) && !objectives.iter().any(|os| os.contains(n)))
        .filter(|n| {
            folders
                .iter()
                .all(|f| f.frame.column(n).is_ok_and(|c| c.dtype().is_primitive_numeric()))
        })
        .collect();
    let (xo, yo, note) = match (shared.as_slice(), variables.first()) {
        ([x, y, ..], _) => (x.as_str(), y.as_str(), None),
        ([y], Some(x)) => (
            x.as_str(),
            y.as_str(),
            Some(format!(
                "The fronts share one objective, {y} ({}), so it is drawn against the design variable {x}.",
                listed.join("; ")
            )),
        ),
        _ => {
            return Ok((
                None,
                Some(format!(
                    "The fronts share fewer than two objectives ({}), so no overlay is drawn.",
                    listed.join("; ")
                )),
            ));
        }
    };
    let mut series = Vec::new();
    for f in folders {
        let x = f64_values(&f.frame, xo);
        let y = f64_values(&f.frame, yo);
        let mut points: Vec<(f64, f64)> = x
            .iter()
            .zip(&y)
            .map(|(a, b)| (a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)))
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (x, y) = points.into_iter().unzip();
        series.push(plot::Series {
            name: folder_name(&f.dir),
            x,
            y,
        });
    }
    let chart = plot::LineChart {
        title: format!(
            "Pareto fronts: {} against {}",
            crate::study::objectives::column_label(yo),
            crate::study::objectives::column_label(xo)
        ),
        x_label: crate::study::objectives::column_label(xo),
        y_label: crate::study::objectives::column_label(yo),
        series,
        ..Default::default()
    };
    let paths = plot::line_chart(&fig.join("fronts"), &chart).map_err(|e| CompareError::write(fig, e))?;
    Ok((Some(("Pareto fronts overlaid".to_owned(), paths)), note))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_with_a_table_has_a_comparison() {
        for kind in [
            "evaluate",
            "simulate",
            "monte-carlo",
            "pareto",
            "sensitivity",
            "identify-body",
            "identify-foam",
        ] {
            assert!(CompareKind::of(kind).is_some(), "{kind}");
        }
        assert!(CompareKind::of("nonsense").is_none());
        assert!(!CompareKind::of("pareto").unwrap().labels_match_across_studies);
    }

    #[test]
    fn mixed_column_types_widen() {
        assert_eq!(ColumnType::of(&DataType::UInt32), ColumnType::Int);
        assert_eq!(ColumnType::of(&DataType::Float32), ColumnType::Float);
        assert!(ColumnType::Int.numeric() && !ColumnType::Bool.numeric());
    }
}
