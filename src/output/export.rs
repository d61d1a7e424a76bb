//! `seatopt export`: every table of a results folder, for readers without Parquet (Excel, a
//! colleague's spreadsheet), with the study that made it.
//!
//! The tables are the `*.parquet` files at the folder's top level (`summary`, `curves`,
//! `samples`, `designs`, `front`, `archive`, `generations`, `sobol`, ...). A folder is a seatopt
//! results folder when at least one of them carries seatopt's key-value metadata
//! (`seatopt.study_kind`); the provenance (kind, name, study path and SHA-256, seatopt version,
//! seed, the study's text and each included library file) comes from the first such file, and the
//! finish time and run time from `run.json` when it is there.
//!
//! Two formats, one [`ExportFormat`]:
//! - **xlsx** (default path `DIR/export.xlsx`): one workbook. The sheet `study` comes first: the
//!   provenance (the seed and the run time as numbers), the list of tables with their rows and
//!   sheets, then the study file's text line by line and each included file's text; a line
//!   `key = <number>` also has the number TOML reads in the `value` column beside it, as a number. Then one sheet per table, named after the file's stem
//!   (at most 31 characters, Excel's limit). The header row is bold and frozen; floating-point
//!   numbers, integers and booleans are written as numbers and booleans, strings as strings;
//!   nulls and NaN are empty cells, ±infinity the strings `inf` / `-inf` (Excel has no
//!   infinity). Integers are stored as Excel numbers, exact up to 2^53. A sheet holds at most
//!   1 048 576 rows, the header included: a longer table continues on sheets `samples (2)`,
//!   `samples (3)`, ..., each with the header again, and the `study` sheet says so.
//! - **csv** (default folder `DIR/export-csv/`): one `<table>.csv` per Parquet file (a header
//!   row; floats in Rust's shortest round-trip form, so parsing a field gives back the stored
//!   `f64` bit for bit; `NaN`, `inf` and `-inf` spelled so; nulls empty; a field quoted when it
//!   holds a comma, a quote or a line break, quotes doubled), `study.toml` (the study's text), each
//!   included file under its `from` path (under `included/<section>/` when `from` leaves the
//!   folder), each data file the study read (records, PSD and subject tables, lab data: the
//!   copies under the results folder's `inputs/`) under its path as the study writes it (under
//!   `outside/` when that leaves the folder), so that `seatopt run export-csv/study.toml` runs the
//!   study again, and `provenance.txt`.
//!
//! Tables are read one at a time. Every file is written under a temporary name in its folder and
//! renamed into place, so an interrupted export leaves no partial file under a final name (a CSV
//! folder may then hold some of its tables, each complete).
//!
//! Limits: the workbook is assembled in memory before it is saved (rust_xlsxwriter's
//! constant-memory mode is not built into seatopt), about 200 bytes per cell (`results/pothole`:
//! 1.6 million cells, 320 MB), so tens of millions of cells need gigabytes; CSV streams each
//! table. Columns of other types than numbers, booleans and strings (none in seatopt's tables
//! today) are written as polars casts them to text.

use super::atomic::temporary_path;
use super::figures::RunRecord;
use crate::study::include::IncludedSource;
use crate::study::inputs::{InputFile, stored_name};
use polars::prelude::*;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Component, Path, PathBuf};
use thiserror::Error;

/// Data rows a sheet can hold below its header (Excel: 1 048 576 rows per sheet).
pub const EXCEL_MAX_DATA_ROWS: usize = 1_048_576 - 1;

/// Excel's longest sheet name, in characters.
const SHEET_NAME_MAX_CHARS: usize = 31;

/// The name of the provenance sheet of a workbook.
pub const STUDY_SHEET: &str = "study";

/// What `seatopt export` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// A folder of CSV files.
    Csv,
    /// One Excel workbook.
    Xlsx,
}

impl ExportFormat {
    /// The name on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            ExportFormat::Csv => "csv",
            ExportFormat::Xlsx => "xlsx",
        }
    }
}

impl std::fmt::Display for ExportFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for ExportFormat {
    type Err = ExportError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "csv" => Ok(ExportFormat::Csv),
            "xlsx" => Ok(ExportFormat::Xlsx),
            other => Err(ExportError::UnknownFormat(other.to_owned())),
        }
    }
}

/// Why an export failed; every variant names the path it concerns.
#[derive(Debug, Error)]
pub enum ExportError {
    #[error("{path}: no such folder")]
    MissingDir { path: PathBuf },
    #[error("{path}: not a seatopt results folder (no Parquet file with seatopt metadata at its top level)")]
    NotResults { path: PathBuf },
    #[error("{path}: cannot read: {reason}")]
    Read { path: PathBuf, reason: String },
    #[error("{path}: cannot write: {reason}")]
    Write { path: PathBuf, reason: String },
    #[error("unknown export format \"{0}\"; expected csv or xlsx")]
    UnknownFormat(String),
}

impl ExportError {
    fn read(path: &Path, e: impl std::fmt::Display) -> Self {
        ExportError::Read {
            path: path.to_owned(),
            reason: e.to_string(),
        }
    }

    fn write(path: &Path, e: impl std::fmt::Display) -> Self {
        ExportError::Write {
            path: path.to_owned(),
            reason: e.to_string(),
        }
    }
}

impl From<super::OutputError> for ExportError {
    fn from(e: super::OutputError) -> Self {
        match e {
            super::OutputError::Io { path, reason } | super::OutputError::Table { path, reason } => {
                ExportError::Write { path, reason }
            }
        }
    }
}

/// How to export.
#[derive(Debug, Clone)]
pub struct ExportOptions {
    pub format: ExportFormat,
    /// The workbook file (xlsx) or folder (csv); default `DIR/export.xlsx` or `DIR/export-csv/`.
    pub out: Option<PathBuf>,
    /// Data rows per sheet before a table continues on the next sheet (xlsx);
    /// [`EXCEL_MAX_DATA_ROWS`] unless a test wants small sheets.
    pub max_rows_per_sheet: usize,
}

impl ExportOptions {
    /// `format` at its default place, with Excel's row limit.
    pub fn new(format: ExportFormat) -> Self {
        Self {
            format,
            out: None,
            max_rows_per_sheet: EXCEL_MAX_DATA_ROWS,
        }
    }
}

/// One table as exported.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportedTable {
    /// The Parquet file's stem.
    pub name: String,
    pub rows: usize,
    pub columns: usize,
    /// Where it went: its sheets (xlsx; more than one when it exceeds a sheet) or its CSV file name.
    pub parts: Vec<String>,
}

/// What an export wrote.
#[derive(Debug, Clone)]
pub struct Exported {
    pub format: ExportFormat,
    /// The workbook, or the CSV folder's files.
    pub written: Vec<PathBuf>,
    pub tables: Vec<ExportedTable>,
}

/// The study behind a results folder, from its Parquet metadata and `run.json`.
#[derive(Debug, Clone, Default)]
pub struct Provenance {
    pub kind: String,
    pub name: String,
    pub study_path: String,
    pub study_sha256: String,
    pub seatopt_version: String,
    pub seed: Option<String>,
    pub study_toml: String,
    pub includes: Vec<IncludedSource>,
    /// The data files the study read (`seatopt.study_inputs`), with their text from the folder's
    /// `inputs/` (else from where the run read them; empty when neither is at hand).
    pub inputs: Vec<InputFile>,
    /// `run.json`, when the folder has one.
    pub run: Option<RunRecord>,
}

impl Provenance {
    /// The provenance as (field, value) rows, in the order both formats show them.
    fn fields(&self) -> Vec<(String, String)> {
        let mut rows = vec![
            ("kind".to_owned(), self.kind.clone()),
            ("study".to_owned(), self.name.clone()),
            ("study file".to_owned(), self.study_path.clone()),
            ("study SHA-256".to_owned(), self.study_sha256.clone()),
            ("seatopt version".to_owned(), self.seatopt_version.clone()),
            (
                "seed".to_owned(),
                self.seed
                    .clone()
                    .unwrap_or_else(|| "none (not a random kind)".to_owned()),
            ),
        ];
        if let Some(run) = &self.run {
            rows.push(("finished".to_owned(), run.finished_utc.clone()));
            rows.push(("run time (s)".to_owned(), format!("{}", run.run_seconds)));
        }
        for inc in &self.includes {
            rows.push((
                format!("included [{}] from", inc.section),
                format!("{} ({})", inc.from, inc.path.display()),
            ));
            rows.push((format!("included [{}] SHA-256", inc.section), inc.sha256.clone()));
        }
        for input in &self.inputs {
            rows.push((format!("input {} from", input.key), input.from.clone()));
            rows.push((format!("input {} SHA-256", input.key), input.sha256.clone()));
        }
        rows
    }
}

/// The tables of a results folder: its top-level `*.parquet` files, by name.
pub fn result_tables(dir: &Path) -> Result<Vec<PathBuf>, ExportError> {
    if !dir.is_dir() {
        return Err(ExportError::MissingDir { path: dir.to_owned() });
    }
    let mut tables = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| ExportError::read(dir, e))? {
        let path = entry.map_err(|e| ExportError::read(dir, e))?.path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if path.is_file() && name.ends_with(".parquet") && !name.starts_with('.') {
            tables.push(path);
        }
    }
    tables.sort();
    Ok(tables)
}

/// The provenance of a results folder (the first table with seatopt metadata, and `run.json`).
pub fn provenance(dir: &Path, tables: &[PathBuf]) -> Result<Provenance, ExportError> {
    for table in tables {
        let kv = super::parquet::key_value_metadata(table).map_err(|e| ExportError::read(table, e))?;
        let get = |k: &str| kv.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
        let Some(kind) = get("seatopt.study_kind") else {
            continue;
        };
        let includes = crate::study::include::from_metadata(get("seatopt.study_includes").as_deref())
            .map_err(|e| ExportError::read(table, e))?;
        let run = std::fs::read_to_string(dir.join("run.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<RunRecord>(&t).ok());
        let mut inputs = InputFile::from_metadata(get("seatopt.study_inputs").as_deref())
            .map_err(|e| ExportError::read(table, e))?;
        for input in &mut inputs {
            input.text = std::fs::read_to_string(dir.join(&input.stored))
                .or_else(|_| std::fs::read_to_string(&input.path))
                .unwrap_or_default();
        }
        return Ok(Provenance {
            kind,
            name: get("seatopt.study_name").unwrap_or_default(),
            study_path: get("seatopt.study_path").unwrap_or_default(),
            study_sha256: get("seatopt.study_sha256").unwrap_or_default(),
            seatopt_version: get("seatopt.version").unwrap_or_default(),
            seed: get("seatopt.seed"),
            study_toml: get("seatopt.study_toml").unwrap_or_default(),
            includes,
            inputs,
            run,
        });
    }
    Err(ExportError::NotResults { path: dir.to_owned() })
}

/// Export every table of the results folder `dir`; see the module doc.
pub fn export_results(dir: &Path, options: &ExportOptions) -> Result<Exported, ExportError> {
    let tables = result_tables(dir)?;
    let provenance = provenance(dir, &tables)?;
    match options.format {
        ExportFormat::Xlsx => {
            let out = options.out.clone().unwrap_or_else(|| dir.join("export.xlsx"));
            let rows = options.max_rows_per_sheet.clamp(1, EXCEL_MAX_DATA_ROWS);
            let exported = write_workbook(&tables, &provenance, &out, rows)?;
            Ok(Exported {
                format: ExportFormat::Xlsx,
                written: vec![out],
                tables: exported,
            })
        }
        ExportFormat::Csv => {
            let out = options.out.clone().unwrap_or_else(|| dir.join("export-csv"));
            let (written, exported) = write_csv_folder(&tables, &provenance, &out)?;
            Ok(Exported {
                format: ExportFormat::Csv,
                written,
                tables: exported,
            })
        }
    }
}

/// One table as cells: its name (the file's stem), row count, column names and columns.
struct TableCells {
    name: String,
    rows: usize,
    headers: Vec<String>,
    columns: Vec<Cells>,
}

impl TableCells {
    fn read(table: &Path) -> Result<Self, ExportError> {
        let df = read_table(table)?;
        Ok(TableCells {
            name: stem(table),
            rows: df.height(),
            headers: df.get_column_names().iter().map(|n| n.to_string()).collect(),
            columns: df
                .columns()
                .iter()
                .map(|c| Cells::of(c, table))
                .collect::<Result<_, _>>()?,
        })
    }
}

/// One Parquet table, read whole.
fn read_table(path: &Path) -> Result<DataFrame, ExportError> {
    let file = std::fs::File::open(path).map_err(|e| ExportError::read(path, e))?;
    ParquetReader::new(file)
        .finish()
        .map_err(|e| ExportError::read(path, e))
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// A column's values, by kind of cell.
enum Cells {
    Float(Float64Chunked),
    Int(Int64Chunked),
    UInt(UInt64Chunked),
    Bool(BooleanChunked),
    Text(StringChunked),
}

/// One cell of [`Cells`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Cell<'a> {
    Null,
    Float(f64),
    Int(i64),
    UInt(u64),
    Bool(bool),
    Text(&'a str),
}

impl Cells {
    fn of(column: &Column, table: &Path) -> Result<Self, ExportError> {
        let bad = |e: PolarsError| ExportError::read(table, format!("column `{}`: {e}", column.name()));
        let s = column.as_materialized_series().rechunk();
        let dtype = s.dtype().clone();
        Ok(if dtype.is_float() {
            Cells::Float(s.cast(&DataType::Float64).map_err(bad)?.f64().map_err(bad)?.clone())
        } else if dtype.is_signed_integer() {
            Cells::Int(s.cast(&DataType::Int64).map_err(bad)?.i64().map_err(bad)?.clone())
        } else if dtype.is_unsigned_integer() {
            Cells::UInt(s.cast(&DataType::UInt64).map_err(bad)?.u64().map_err(bad)?.clone())
        } else if dtype == DataType::Boolean {
            Cells::Bool(s.bool().map_err(bad)?.clone())
        } else {
            Cells::Text(s.cast(&DataType::String).map_err(bad)?.str().map_err(bad)?.clone())
        })
    }

    fn get(&self, row: usize) -> Cell<'_> {
        let cell = match self {
            Cells::Float(c) => c.get(row).map(Cell::Float),
            Cells::Int(c) => c.get(row).map(Cell::Int),
            Cells::UInt(c) => c.get(row).map(Cell::UInt),
            Cells::Bool(c) => c.get(row).map(Cell::Bool),
            Cells::Text(c) => c.get(row).map(Cell::Text),
        };
        cell.unwrap_or(Cell::Null)
    }

    /// A column width (characters) that shows the header and the first rows.
    fn width_chars(&self, header: &str, rows: usize) -> f64 {
        let sample = (0..rows.min(200)).map(|r| match self.get(r) {
            Cell::Null => 0,
            Cell::Float(_) => 12,
            Cell::Int(v) => v.to_string().len(),
            Cell::UInt(v) => v.to_string().len(),
            Cell::Bool(_) => 5,
            Cell::Text(t) => t.chars().count(),
        });
        let widest = sample.max().unwrap_or(0).max(header.chars().count() + 2);
        widest.clamp(8, 60) as f64
    }
}

/// A float as CSV and provenance text show it: Rust's shortest round-trip form.
fn float_text(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_owned()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_owned()
    } else {
        format!("{v}")
    }
}

// ---------------------------------------------------------------------------------------------
// xlsx

/// The sheet names of a table of `rows` data rows: its stem (made a valid sheet name), then
/// `stem (2)`, `stem (3)`, ... for every further `rows_per_sheet` rows.
pub fn sheet_names(stem: &str, rows: usize, rows_per_sheet: usize) -> Vec<String> {
    let clean: String = stem
        .chars()
        .map(|c| if "[]:*?/\\".contains(c) { '_' } else { c })
        .collect();
    let sheets = rows.div_ceil(rows_per_sheet.max(1)).max(1);
    (1..=sheets)
        .map(|k| {
            let suffix = if k == 1 { String::new() } else { format!(" ({k})") };
            let keep = SHEET_NAME_MAX_CHARS - suffix.chars().count();
            let base: String = clean.chars().take(keep).collect();
            format!("{base}{suffix}")
        })
        .collect()
}

fn xlsx_error(path: &Path) -> impl Fn(rust_xlsxwriter::XlsxError) -> ExportError + '_ {
    move |e| ExportError::write(path, format!("building the workbook: {e}"))
}

fn write_workbook(
    tables: &[PathBuf],
    provenance: &Provenance,
    out: &Path,
    rows_per_sheet: usize,
) -> Result<Vec<ExportedTable>, ExportError> {
    use rust_xlsxwriter::{Format, Workbook};
    let err = xlsx_error(out);
    let bold = Format::new().set_bold();
    let mut workbook = Workbook::new();
    workbook.add_worksheet().set_name(STUDY_SHEET).map_err(&err)?;
    let mut exported = Vec::new();
    for table in tables {
        let TableCells {
            name,
            rows,
            headers,
            columns,
        } = TableCells::read(table)?;
        if headers.len() > usize::from(u16::MAX) {
            return Err(ExportError::write(
                out,
                format!("{name}: {} columns exceed Excel's 16 384", headers.len()),
            ));
        }
        let names = sheet_names(&name, rows, rows_per_sheet);
        for (part, sheet_name) in names.iter().enumerate() {
            let sheet = workbook.add_worksheet();
            sheet.set_name(sheet_name).map_err(&err)?;
            for (c, (header, cells)) in headers.iter().zip(&columns).enumerate() {
                let c = c as u16;
                sheet.write_string_with_format(0, c, header, &bold).map_err(&err)?;
                sheet
                    .set_column_width(c, cells.width_chars(header, rows))
                    .map_err(&err)?;
            }
            sheet.set_freeze_panes(1, 0).map_err(&err)?;
            let first = part * rows_per_sheet;
            for r in first..rows.min(first + rows_per_sheet) {
                let xr = (r - first + 1) as u32;
                for (c, cells) in columns.iter().enumerate() {
                    let c = c as u16;
                    match cells.get(r) {
                        Cell::Null => {}
                        Cell::Float(v) if v.is_nan() => {}
                        Cell::Float(v) if v.is_infinite() => {
                            sheet.write_string(xr, c, float_text(v)).map_err(&err)?;
                        }
                        Cell::Float(v) => {
                            sheet.write_number(xr, c, v).map_err(&err)?;
                        }
                        Cell::Int(v) => {
                            sheet.write_number(xr, c, v as f64).map_err(&err)?;
                        }
                        Cell::UInt(v) => {
                            sheet.write_number(xr, c, v as f64).map_err(&err)?;
                        }
                        Cell::Bool(v) => {
                            sheet.write_boolean(xr, c, v).map_err(&err)?;
                        }
                        Cell::Text(t) => {
                            sheet.write_string(xr, c, t).map_err(&err)?;
                        }
                    }
                }
            }
        }
        exported.push(ExportedTable {
            name,
            rows,
            columns: headers.len(),
            parts: names,
        });
    }
    fill_study_sheet(
        workbook.worksheet_from_name(STUDY_SHEET).map_err(&err)?,
        provenance,
        &exported,
        &bold,
    )
    .map_err(&err)?;
    save_workbook(&mut workbook, out)?;
    Ok(exported)
}

/// The `study` sheet: provenance, the tables and where they went, the study's text.
fn fill_study_sheet(
    sheet: &mut rust_xlsxwriter::Worksheet,
    provenance: &Provenance,
    tables: &[ExportedTable],
    bold: &rust_xlsxwriter::Format,
) -> Result<(), rust_xlsxwriter::XlsxError> {
    let mut row: u32 = 0;
    sheet.write_string_with_format(row, 0, "field", bold)?;
    sheet.write_string_with_format(row, 1, "value", bold)?;
    sheet.set_freeze_panes(1, 0)?;
    sheet.set_column_width(0, 28)?;
    sheet.set_column_width(1, 100)?;
    for (field, value) in provenance.fields() {
        row += 1;
        sheet.write_string(row, 0, field)?;
        // The seed and the run time are numbers (a seed beyond 2^53 stays text: Excel would round it).
        match value.parse::<f64>() {
            Ok(v) if v.is_finite() && v.abs() <= EXACT_IN_EXCEL && value.trim() == value => {
                sheet.write_number(row, 1, v)?
            }
            _ => sheet.write_string(row, 1, value)?,
        };
    }
    row += 2;
    sheet.write_string_with_format(row, 0, "table", bold)?;
    sheet.write_string_with_format(row, 1, "rows, columns and sheets", bold)?;
    for t in tables {
        row += 1;
        sheet.write_string(row, 0, &t.name)?;
        let mut text = format!("{} rows, {} columns: sheet {}", t.rows, t.columns, t.parts[0]);
        if t.parts.len() > 1 {
            let _ = write!(
                text,
                "; more rows than a sheet holds, continued on {} (each with the header row)",
                t.parts[1..].join(", ")
            );
        }
        sheet.write_string(row, 1, text)?;
    }
    let texts = std::iter::once((format!("study file {}", provenance.study_path), &provenance.study_toml)).chain(
        provenance
            .includes
            .iter()
            .map(|i| (format!("included [{}] {}", i.section, i.from), &i.text)),
    );
    for (title, text) in texts {
        row += 2;
        sheet.write_string_with_format(row, 0, "line", bold)?;
        sheet.write_string_with_format(row, 1, title, bold)?;
        sheet.write_string_with_format(row, 2, "value", bold)?;
        for (n, line) in text.lines().enumerate() {
            row += 1;
            sheet.write_number(row, 0, (n + 1) as f64)?;
            if !line.is_empty() {
                sheet.write_string(row, 1, line)?;
            }
            if let Some(v) = toml_number(line) {
                sheet.write_number(row, 2, v)?;
            }
        }
    }
    Ok(())
}

/// The largest integer an Excel number (an f64) holds exactly, 2^53.
const EXACT_IN_EXCEL: f64 = 9_007_199_254_740_992.0;

/// The number a study file's line gives its key, when the line is `key = <integer or float>`
/// (a dotted key and a trailing comment allowed): the value TOML reads, for the study sheet's
/// `value` column. `None` for headers, comments, strings, arrays, inline tables, ±inf and NaN,
/// and integers beyond 2^53.
fn toml_number(line: &str) -> Option<f64> {
    let trimmed = line.trim_start();
    let (_, rhs) = trimmed.split_once('=')?;
    if trimmed.starts_with('#') || trimmed.starts_with('[') || rhs.trim_start().starts_with('{') {
        return None;
    }
    let table: toml::Table = toml::from_str(line).ok()?;
    let mut value = table.values().next().filter(|_| table.len() == 1)?;
    while let toml::Value::Table(t) = value {
        // A dotted key (`a.b = 1`) is one line, one value.
        value = t.values().next().filter(|_| t.len() == 1)?;
    }
    match value {
        toml::Value::Float(v) if v.is_finite() => Some(*v),
        toml::Value::Integer(i) if (*i as f64).abs() <= EXACT_IN_EXCEL => Some(*i as f64),
        _ => None,
    }
}

/// Save under a temporary sibling name, then rename into place.
fn save_workbook(workbook: &mut rust_xlsxwriter::Workbook, out: &Path) -> Result<(), ExportError> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| ExportError::write(dir, e))?;
    }
    let tmp = temporary_path(out);
    let result = workbook
        .save(&tmp)
        .map_err(|e| ExportError::write(out, e))
        .and_then(|()| std::fs::rename(&tmp, out).map_err(|e| ExportError::write(out, e)));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

// ---------------------------------------------------------------------------------------------
// csv

/// A CSV field: quoted (quotes doubled) when it holds a comma, a quote or a line break.
pub fn csv_field(text: &str) -> std::borrow::Cow<'_, str> {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\"")).into()
    } else {
        text.into()
    }
}

fn csv_cell(out: &mut String, cell: Cell<'_>) {
    match cell {
        Cell::Null => {}
        Cell::Float(v) => out.push_str(&float_text(v)),
        Cell::Int(v) => {
            let _ = write!(out, "{v}");
        }
        Cell::UInt(v) => {
            let _ = write!(out, "{v}");
        }
        Cell::Bool(v) => out.push_str(if v { "true" } else { "false" }),
        Cell::Text(t) => out.push_str(&csv_field(t)),
    }
}

/// Write a file through a buffered writer under a temporary sibling name, then rename it.
fn write_streamed(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), ExportError> {
    let tmp = temporary_path(path);
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        w.flush()?;
        std::fs::rename(&tmp, path)
    })()
    .map_err(|e| ExportError::write(path, e));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Where an included file goes in a CSV folder: its `from` path when that stays inside the
/// folder, else `included/<section>/<file name>`.
fn included_file_path(inc: &IncludedSource) -> PathBuf {
    let from = Path::new(&inc.from);
    if !inc.from.is_empty() && from.components().all(|c| matches!(c, Component::Normal(_))) {
        return from.to_owned();
    }
    let file = from
        .file_name()
        .map_or_else(|| "included.toml".into(), |n| n.to_owned());
    Path::new("included").join(&inc.section).join(file)
}

fn provenance_text(provenance: &Provenance, tables: &[ExportedTable]) -> String {
    let mut s = String::new();
    for (field, value) in provenance.fields() {
        let _ = writeln!(s, "{field}: {value}");
    }
    s.push_str("\ntables:\n");
    for t in tables {
        let _ = writeln!(s, "{}: {} rows, {} columns", t.parts[0], t.rows, t.columns);
    }
    s.push_str("\nstudy.toml holds the study file's text");
    if provenance.includes.is_empty() {
        s.push_str(".\n");
    } else {
        s.push_str(", and the included files are beside it:\n");
        for inc in &provenance.includes {
            let _ = writeln!(
                s,
                "  [{}] {} -> {}",
                inc.section,
                inc.from,
                included_file_path(inc).display()
            );
        }
    }
    if !provenance.inputs.is_empty() {
        s.push_str("\nthe data files the study read are beside it too:\n");
        for input in &provenance.inputs {
            if input.text.is_empty() {
                let _ = writeln!(s, "  {} {} (not in the results folder)", input.key, input.from);
            } else {
                let _ = writeln!(
                    s,
                    "  {} {} -> {}",
                    input.key,
                    input.from,
                    stored_name(&input.from).display()
                );
            }
        }
    }
    s
}

fn write_csv_folder(
    tables: &[PathBuf],
    provenance: &Provenance,
    out: &Path,
) -> Result<(Vec<PathBuf>, Vec<ExportedTable>), ExportError> {
    std::fs::create_dir_all(out).map_err(|e| ExportError::write(out, e))?;
    let mut written = Vec::new();
    let mut exported = Vec::new();
    for table in tables {
        let TableCells {
            name,
            rows,
            headers,
            columns,
        } = TableCells::read(table)?;
        let file_name = format!("{name}.csv");
        let path = out.join(&file_name);
        write_streamed(&path, |w| {
            let header: Vec<_> = headers.iter().map(|h| csv_field(h)).collect();
            writeln!(w, "{}", header.join(","))?;
            let mut line = String::new();
            for r in 0..rows {
                line.clear();
                for (c, cells) in columns.iter().enumerate() {
                    if c > 0 {
                        line.push(',');
                    }
                    csv_cell(&mut line, cells.get(r));
                }
                line.push('\n');
                w.write_all(line.as_bytes())?;
            }
            Ok(())
        })?;
        written.push(path);
        exported.push(ExportedTable {
            name,
            rows,
            columns: headers.len(),
            parts: vec![file_name],
        });
    }
    let study = out.join("study.toml");
    super::parquet::write_text_atomic(&study, &provenance.study_toml)?;
    written.push(study);
    for inc in &provenance.includes {
        let path = out.join(included_file_path(inc));
        super::atomic::write_atomic(&path, inc.text.as_bytes(), super::atomic::Durability::Flushed)?;
        written.push(path);
    }
    for input in provenance.inputs.iter().filter(|i| !i.text.is_empty()) {
        let path = out.join(stored_name(&input.from));
        super::atomic::write_atomic(&path, input.text.as_bytes(), super::atomic::Durability::Flushed)?;
        written.push(path);
    }
    let prov = out.join("provenance.txt");
    super::parquet::write_text_atomic(&prov, &provenance_text(provenance, &exported))?;
    written.push(prov);
    Ok((written, exported))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_study_line_of_a_number_gives_that_number() {
        assert_eq!(toml_number("thickness_m = 0.100"), Some(0.1));
        assert_eq!(
            toml_number("contact_area_m2 = 0.111            # gives pre-strain 0.50"),
            Some(0.111)
        );
        assert_eq!(toml_number("points = 400"), Some(400.0));
        assert_eq!(toml_number("static_curve.stress_pa = 1.5e3"), Some(1500.0));
        for text in [
            "[seat]",
            "# thickness_m = 0.1",
            "name = \"paper\"",
            "pre_strain = \"auto\"",
            "strain = [0.0, 0.05]",
            "x = { a = 1 }",
            "x = inf",
            "seed = 18446744073709551615",
            "",
            "not toml at all = = 3",
        ] {
            assert_eq!(toml_number(text), None, "{text}");
        }
    }

    #[test]
    fn sheet_names_split_and_fit_excel() {
        assert_eq!(sheet_names("samples", 0, 10), ["samples"]);
        assert_eq!(sheet_names("samples", 10, 10), ["samples"]);
        assert_eq!(
            sheet_names("samples", 25, 10),
            ["samples", "samples (2)", "samples (3)"]
        );
        let long = "a_table_name_much_longer_than_excel_allows";
        for name in sheet_names(long, 30, 10) {
            assert!(name.chars().count() <= 31, "{name}");
        }
        assert_eq!(sheet_names("a/b", 1, 10), ["a_b"]);
    }

    #[test]
    fn csv_fields_are_quoted_only_when_needed() {
        assert_eq!(csv_field("rigid seat"), "rigid seat");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(csv_field("two\nlines"), "\"two\nlines\"");
    }

    #[test]
    fn floats_round_trip_through_their_text() {
        for v in [0.1, 1.0 / 3.0, 1e-300, 6.02214076e23, -0.0, f64::MIN_POSITIVE, f64::MAX] {
            let back: f64 = float_text(v).parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v}");
        }
        assert_eq!(float_text(f64::NAN), "NaN");
        assert_eq!(float_text(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn included_files_stay_inside_the_export_folder() {
        let inc = |from: &str| IncludedSource {
            section: "foam".into(),
            from: from.into(),
            path: PathBuf::from(from),
            text: String::new(),
            sha256: String::new(),
        };
        assert_eq!(
            included_file_path(&inc("foams/pu40.toml")),
            Path::new("foams/pu40.toml")
        );
        assert_eq!(
            included_file_path(&inc("/abs/foams/pu40.toml")),
            Path::new("included/foam/pu40.toml")
        );
        assert_eq!(
            included_file_path(&inc("../pu40.toml")),
            Path::new("included/foam/pu40.toml")
        );
    }

    #[test]
    fn formats_parse_by_name() {
        assert_eq!("csv".parse::<ExportFormat>().unwrap(), ExportFormat::Csv);
        assert_eq!("xlsx".parse::<ExportFormat>().unwrap(), ExportFormat::Xlsx);
        let e = "ods".parse::<ExportFormat>().unwrap_err();
        assert!(e.to_string().contains("ods"), "{e}");
    }
}
