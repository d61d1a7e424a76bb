//! `seatopt export` on every committed results folder, checked by reading its output back
//! independently: the CSV files with a small RFC 4180 parser of this file, the workbooks by
//! unzipping them and reading the sheet XML, both against the Parquet tables read with polars.

mod common;

use common::{assert_exit, bin, frame, root, shown};
use polars::prelude::*;
use std::collections::BTreeMap;
use std::io::Read as _;
use std::path::{Path, PathBuf};

/// Every committed results folder (`results/*` holding a Parquet file).
fn committed_results() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("results"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir() && !parquet_tables(p).is_empty())
        .collect();
    dirs.sort();
    assert!(dirs.len() >= 13, "expected the committed results, found {dirs:?}");
    dirs
}

fn parquet_tables(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "parquet") && p.is_file())
        .collect();
    files.sort();
    files
}

fn stem(p: &Path) -> String {
    p.file_stem().unwrap().to_string_lossy().into_owned()
}

fn export(dir: &Path, format: &str, out: &Path) -> std::process::Output {
    bin()
        .args([
            "export",
            dir.to_str().unwrap(),
            "--format",
            format,
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap()
}

fn metadata(path: &Path, key: &str) -> String {
    seatopt::output::parquet::key_value_metadata(path)
        .unwrap()
        .into_iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v)
        .unwrap_or_else(|| panic!("{}: no {key}", path.display()))
}

/// RFC 4180 records: fields split at commas, quoted fields may hold commas, doubled quotes and
/// line breaks.
fn parse_csv(text: &str) -> Vec<Vec<String>> {
    let mut records = Vec::new();
    let mut record = Vec::new();
    let mut field = String::new();
    let mut chars = text.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => quoted = false,
                other => field.push(other),
            }
            continue;
        }
        match c {
            '"' => {
                assert!(field.is_empty(), "a quote inside an unquoted field: {field:?}");
                quoted = true;
            }
            ',' => record.push(std::mem::take(&mut field)),
            '\n' => {
                record.push(std::mem::take(&mut field));
                records.push(std::mem::take(&mut record));
            }
            '\r' => panic!("CR in CSV output"),
            other => field.push(other),
        }
    }
    assert!(!quoted, "unterminated quoted field");
    assert!(field.is_empty() && record.is_empty(), "the last record has no line end");
    records
}

/// The value polars reads, as a comparable cell.
#[derive(Debug, Clone, PartialEq)]
enum Expected {
    Null,
    Float(f64),
    Int(i64),
    Bool(bool),
    Text(String),
}

fn expected_column(column: &Column) -> Vec<Expected> {
    let s = column.as_materialized_series();
    let n = s.len();
    let dtype = s.dtype().clone();
    if dtype.is_float() {
        let ca = s.cast(&DataType::Float64).unwrap();
        let ca = ca.f64().unwrap();
        (0..n)
            .map(|i| ca.get(i).map_or(Expected::Null, Expected::Float))
            .collect()
    } else if dtype.is_integer() {
        let ca = s.cast(&DataType::Int64).unwrap();
        let ca = ca.i64().unwrap();
        (0..n)
            .map(|i| ca.get(i).map_or(Expected::Null, Expected::Int))
            .collect()
    } else if dtype == DataType::Boolean {
        let ca = s.bool().unwrap();
        (0..n)
            .map(|i| ca.get(i).map_or(Expected::Null, Expected::Bool))
            .collect()
    } else {
        assert_eq!(
            dtype,
            DataType::String,
            "{}: a column type the test does not know",
            column.name()
        );
        let ca = s.str().unwrap();
        (0..n)
            .map(|i| ca.get(i).map_or(Expected::Null, |t| Expected::Text(t.to_owned())))
            .collect()
    }
}

fn check_csv_field(field: &str, expected: &Expected, what: &str) {
    match expected {
        Expected::Null => assert_eq!(field, "", "{what}: null"),
        Expected::Float(v) if v.is_nan() => assert_eq!(field, "NaN", "{what}"),
        Expected::Float(v) => {
            let back: f64 = field.parse().unwrap_or_else(|e| panic!("{what}: {field:?}: {e}"));
            assert_eq!(
                back.to_bits(),
                v.to_bits(),
                "{what}: {field} does not round-trip to {v:e}"
            );
        }
        Expected::Int(v) => assert_eq!(field, v.to_string(), "{what}"),
        Expected::Bool(v) => assert_eq!(field, v.to_string(), "{what}"),
        Expected::Text(t) => assert_eq!(field, t, "{what}"),
    }
}

#[test]
fn csv_export_of_every_committed_folder_matches_its_parquet() {
    let tmp = tempfile::tempdir().unwrap();
    for dir in committed_results() {
        let name = stem(&dir);
        let out = tmp.path().join(&name);
        let o = export(&dir, "csv", &out);
        assert_exit(&o, 0, &format!("export {name} csv"));
        let stdout = String::from_utf8_lossy(&o.stdout);
        let tables = parquet_tables(&dir);
        for table in &tables {
            let csv_path = out.join(format!("{}.csv", stem(table)));
            assert!(
                stdout.contains(&format!("wrote {}", csv_path.display())),
                "{}",
                shown(&o)
            );
            let df = frame(table);
            let records = parse_csv(&std::fs::read_to_string(&csv_path).unwrap());
            let what = format!("{name}/{}", stem(table));
            let header: Vec<String> = df.get_column_names().iter().map(|s| s.to_string()).collect();
            assert_eq!(records[0], header, "{what}: header");
            assert_eq!(records.len() - 1, df.height(), "{what}: rows");
            for (c, column) in df.columns().iter().enumerate() {
                for (r, expected) in expected_column(column).iter().enumerate() {
                    let field = &records[r + 1][c];
                    check_csv_field(field, expected, &format!("{what} row {r} `{}`", column.name()));
                }
            }
        }
        // The study, its included files and the provenance beside the tables.
        let first = &tables[0];
        let study = std::fs::read_to_string(out.join("study.toml")).unwrap();
        assert_eq!(study, metadata(first, "seatopt.study_toml"), "{name}: study.toml");
        let includes: Vec<serde_json::Value> =
            serde_json::from_str(&metadata(first, "seatopt.study_includes")).unwrap_or_default();
        for inc in &includes {
            let from = inc["from"].as_str().unwrap();
            let text = std::fs::read_to_string(out.join(from)).unwrap_or_else(|e| panic!("{name}: {from}: {e}"));
            assert_eq!(text, inc["text"].as_str().unwrap(), "{name}: {from}");
        }
        let provenance = std::fs::read_to_string(out.join("provenance.txt")).unwrap();
        assert!(
            provenance.contains(&metadata(first, "seatopt.study_sha256")),
            "{name}: {provenance}"
        );
        let leftovers: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(leftovers.is_empty(), "{name}: temporary files left: {leftovers:?}");
    }
}

/// A sheet's cells by (row, column), 0-based; empty cells are absent.
type SheetCells = BTreeMap<(u32, u32), XlsxCell>;

/// One sheet of a workbook read back from its XML.
struct Sheet {
    name: String,
    cells: SheetCells,
}

/// A workbook read back from its XML, sheets in their order.
struct Workbook {
    sheets: Vec<Sheet>,
}

#[derive(Debug, Clone, PartialEq)]
enum XlsxCell {
    Number(f64),
    Bool(bool),
    Text(String),
}

fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let end = rest[i..].find(';').expect("an entity ends with ;") + i;
        let entity = &rest[i + 1..end];
        match entity {
            "amp" => out.push('&'),
            "lt" => out.push('<'),
            "gt" => out.push('>'),
            "quot" => out.push('"'),
            "apos" => out.push('\''),
            e if e.starts_with("#x") => out.push(char::from_u32(u32::from_str_radix(&e[2..], 16).unwrap()).unwrap()),
            e if e.starts_with('#') => out.push(char::from_u32(e[1..].parse().unwrap()).unwrap()),
            other => panic!("unknown entity &{other};"),
        }
        rest = &rest[end + 1..];
    }
    out.push_str(rest);
    out
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(&tag[start..start + tag[start..].find('"')?])
}

/// The text of every `<t>` element between `open` and `close` (rich text runs joined).
fn element_texts(xml: &str, open: &str, close: &str) -> Vec<String> {
    xml.split(open)
        .skip(1)
        .map(|item| {
            let item = &item[..item.find(close).unwrap_or(item.len())];
            let mut text = String::new();
            for piece in item.split("<t").skip(1) {
                let body = &piece[piece.find('>').unwrap() + 1..];
                if piece.starts_with("/>") {
                    continue;
                }
                text.push_str(&unescape(&body[..body.find("</t>").unwrap()]));
            }
            text
        })
        .collect()
}

/// "AB12" → (row 11, column 27).
fn cell_ref(r: &str) -> (u32, u32) {
    let letters: String = r.chars().take_while(char::is_ascii_alphabetic).collect();
    let col = letters.bytes().fold(0u32, |acc, b| acc * 26 + u32::from(b - b'A' + 1)) - 1;
    let row: u32 = r[letters.len()..].parse().unwrap();
    (row - 1, col)
}

fn read_workbook(path: &Path) -> Workbook {
    let file = std::fs::File::open(path).unwrap();
    let mut zip = ::zip::ZipArchive::new(file).unwrap();
    let mut part = |name: &str| -> String {
        let mut s = String::new();
        zip.by_name(name)
            .unwrap_or_else(|e| panic!("{}: {name}: {e}", path.display()))
            .read_to_string(&mut s)
            .unwrap();
        s
    };
    let workbook = part("xl/workbook.xml");
    let rels = part("xl/_rels/workbook.xml.rels");
    let shared = if rels.contains("sharedStrings.xml") {
        element_texts(&part("xl/sharedStrings.xml"), "<si>", "</si>")
    } else {
        Vec::new()
    };
    let targets: BTreeMap<String, String> = rels
        .split("<Relationship ")
        .skip(1)
        .map(|r| {
            (
                attr(&format!(" {r}"), "Id").unwrap().to_owned(),
                attr(&format!(" {r}"), "Target").unwrap().to_owned(),
            )
        })
        .collect();
    let mut sheets = Vec::new();
    for tag in workbook.split("<sheet ").skip(1) {
        let tag = format!(" {}", &tag[..tag.find("/>").unwrap()]);
        let name = unescape(attr(&tag, "name").unwrap());
        let target = &targets[attr(&tag, "r:id").unwrap()];
        let xml = part(&format!("xl/{target}"));
        let mut cells = BTreeMap::new();
        for c in xml.split("<c ").skip(1) {
            let head = format!(" {}", &c[..c.find('>').unwrap()]);
            let at = cell_ref(attr(&head, "r").unwrap());
            if head.ends_with('/') {
                continue; // an empty, formatted cell
            }
            let body = &c[c.find('>').unwrap() + 1..];
            let value = |body: &str| -> String {
                let start = body.find("<v>").expect("a value") + 3;
                unescape(&body[start..start + body[start..].find("</v>").unwrap()])
            };
            let cell = match attr(&head, "t") {
                Some("s") => XlsxCell::Text(shared[value(body).parse::<usize>().unwrap()].clone()),
                Some("b") => XlsxCell::Bool(value(body) == "1"),
                Some("str") => XlsxCell::Text(value(body)),
                Some("inlineStr") => XlsxCell::Text(element_texts(body, "<is>", "</is>").remove(0)),
                Some(other) => panic!("cell type {other}"),
                None => XlsxCell::Number(value(body).parse().unwrap()),
            };
            cells.insert(at, cell);
        }
        sheets.push(Sheet { name, cells });
    }
    Workbook { sheets }
}

impl Workbook {
    fn sheet(&self, name: &str) -> &SheetCells {
        &self
            .sheets
            .iter()
            .find(|s| s.name == name)
            .unwrap_or_else(|| panic!("no sheet {name}; sheets: {:?}", self.names()))
            .cells
    }

    fn names(&self) -> Vec<String> {
        self.sheets.iter().map(|s| s.name.clone()).collect()
    }
}

fn rows_of(sheet: &SheetCells) -> u32 {
    sheet.keys().map(|(r, _)| r + 1).max().unwrap_or(0)
}

fn check_xlsx_cell(cell: Option<&XlsxCell>, expected: &Expected, what: &str) {
    match expected {
        Expected::Null => assert_eq!(cell, None, "{what}: null is an empty cell"),
        Expected::Float(v) if v.is_nan() => assert_eq!(cell, None, "{what}: NaN is an empty cell"),
        Expected::Float(v) if v.is_infinite() => {
            let text = if *v > 0.0 { "inf" } else { "-inf" };
            assert_eq!(cell, Some(&XlsxCell::Text(text.into())), "{what}");
        }
        Expected::Float(v) => match cell {
            Some(XlsxCell::Number(x)) => assert_eq!(x.to_bits(), v.to_bits(), "{what}: {x:e} vs {v:e}"),
            other => panic!("{what}: {other:?}, expected the number {v}"),
        },
        Expected::Int(v) => assert_eq!(cell, Some(&XlsxCell::Number(*v as f64)), "{what}"),
        Expected::Bool(v) => assert_eq!(cell, Some(&XlsxCell::Bool(*v)), "{what}"),
        Expected::Text(t) => assert_eq!(cell, Some(&XlsxCell::Text(t.clone())), "{what}"),
    }
}

/// A table's values in the sheets `parts` (each with the header row), compared with polars: every
/// row of small tables, every 7th row and the last of large ones.
fn check_table_in_sheets(book: &Workbook, parts: &[String], per_sheet: usize, df: &DataFrame, what: &str) {
    let header: Vec<String> = df.get_column_names().iter().map(|s| s.to_string()).collect();
    let mut sheet_of_row = Vec::new();
    for part in parts {
        let sheet = book.sheet(part);
        for (c, h) in header.iter().enumerate() {
            assert_eq!(
                sheet.get(&(0, c as u32)),
                Some(&XlsxCell::Text(h.clone())),
                "{what} {part}: header"
            );
        }
        sheet_of_row.push(sheet);
    }
    let rows = df.height();
    assert_eq!(
        rows.div_ceil(per_sheet).max(1),
        parts.len(),
        "{what}: sheets for {rows} rows"
    );
    let step = if rows > 5000 { 7 } else { 1 };
    for (c, column) in df.columns().iter().enumerate() {
        let expected = expected_column(column);
        let sample = (0..rows).step_by(step).chain(rows.checked_sub(1));
        for r in sample {
            let sheet = sheet_of_row[r / per_sheet];
            let at = ((r % per_sheet) as u32 + 1, c as u32);
            check_xlsx_cell(
                sheet.get(&at),
                &expected[r],
                &format!("{what} row {r} `{}`", column.name()),
            );
        }
    }
}

#[test]
fn xlsx_export_of_every_committed_folder_matches_its_parquet() {
    let tmp = tempfile::tempdir().unwrap();
    for dir in committed_results() {
        let name = stem(&dir);
        let out = tmp.path().join(format!("{name}.xlsx"));
        let o = export(&dir, "xlsx", &out);
        assert_exit(&o, 0, &format!("export {name} xlsx"));
        assert!(
            String::from_utf8_lossy(&o.stdout).contains(&format!("wrote {}", out.display())),
            "{}",
            shown(&o)
        );
        let book = read_workbook(&out);
        let tables = parquet_tables(&dir);
        let mut expected_names = vec!["study".to_owned()];
        expected_names.extend(tables.iter().map(|t| stem(t)));
        assert_eq!(book.names(), expected_names, "{name}: sheets");
        for table in &tables {
            let df = frame(table);
            let sheet = book.sheet(&stem(table));
            // A row whose every cell is empty writes no cell: count rows from the last non-empty one.
            let last_filled = (0..df.height())
                .rev()
                .find(|&r| df.columns().iter().any(|c| !c.get(r).unwrap().is_null()))
                .map_or(0, |r| r + 1);
            assert_eq!(rows_of(sheet) as usize - 1, last_filled, "{name}/{}: rows", stem(table));
            check_table_in_sheets(
                &book,
                &[stem(table)],
                usize::MAX,
                &df,
                &format!("{name}/{}", stem(table)),
            );
        }
        // The study sheet: the SHA-256 and the study's first line, each in a cell of its own.
        let study = book.sheet("study");
        let texts: Vec<&str> = study
            .values()
            .filter_map(|c| match c {
                XlsxCell::Text(t) => Some(t.as_str()),
                _ => None,
            })
            .collect();
        let first = &tables[0];
        let sha = metadata(first, "seatopt.study_sha256");
        assert!(texts.contains(&sha.as_str()), "{name}: the study sheet lacks {sha}");
        let toml = metadata(first, "seatopt.study_toml");
        let first_line = toml.lines().find(|l| !l.is_empty()).unwrap();
        assert!(
            texts.contains(&first_line),
            "{name}: the study sheet lacks {first_line:?}"
        );
        assert!(
            texts.contains(&metadata(first, "seatopt.study_kind").as_str()),
            "{name}: kind"
        );
    }
}

/// A table longer than a sheet continues on `name (2)`, `name (3)`, ... each with its header, and
/// the study sheet says so (a small row limit stands in for Excel's 1 048 576).
#[test]
fn a_table_longer_than_a_sheet_continues_on_numbered_sheets() {
    use seatopt::output::export::{ExportFormat, ExportOptions, export_results};
    let tmp = tempfile::tempdir().unwrap();
    let dir = root().join("results/paper");
    let out = tmp.path().join("split.xlsx");
    let options = ExportOptions {
        out: Some(out.clone()),
        max_rows_per_sheet: 500,
        ..ExportOptions::new(ExportFormat::Xlsx)
    };
    let exported = export_results(&dir, &options).unwrap();
    let curves = frame(&dir.join("curves.parquet"));
    assert_eq!(curves.height(), 1600, "the test assumes paper's 1600 curve rows");
    let parts = ["curves", "curves (2)", "curves (3)", "curves (4)"].map(String::from);
    let table = exported.tables.iter().find(|t| t.name == "curves").unwrap();
    assert_eq!(table.parts, parts);
    let book = read_workbook(&out);
    assert_eq!(
        book.names(),
        ["study", "curves", "curves (2)", "curves (3)", "curves (4)", "summary"]
    );
    for (k, part) in parts.iter().enumerate() {
        let expected = (1600 - 500 * k).min(500);
        assert_eq!(rows_of(book.sheet(part)) as usize - 1, expected, "{part}: rows");
    }
    check_table_in_sheets(&book, &parts, 500, &curves, "paper/curves split");
    let study = book.sheet("study");
    assert!(
        study
            .values()
            .any(|c| matches!(c, XlsxCell::Text(t) if t.contains("continued on curves (2), curves (3), curves (4)"))),
        "the study sheet notes the split"
    );
}

/// Without --out the workbook and the CSV folder go into the results folder (a copy here).
#[test]
fn default_outputs_go_into_the_results_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("paper");
    std::fs::create_dir(&dir).unwrap();
    for f in ["summary.parquet", "curves.parquet", "run.json"] {
        std::fs::copy(root().join("results/paper").join(f), dir.join(f)).unwrap();
    }
    for format in ["xlsx", "csv"] {
        let o = bin()
            .args(["export", dir.to_str().unwrap(), "--format", format, "--quiet"])
            .output()
            .unwrap();
        assert_exit(&o, 0, format);
        assert!(o.stdout.is_empty(), "--quiet prints nothing: {}", shown(&o));
    }
    assert!(dir.join("export.xlsx").is_file());
    assert!(dir.join("export-csv/summary.csv").is_file());
    let provenance = std::fs::read_to_string(dir.join("export-csv/provenance.txt")).unwrap();
    let run: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert!(
        provenance.contains(run["finished_utc"].as_str().unwrap()),
        "the finish time from run.json: {provenance}"
    );
}

#[test]
fn errors_name_the_path() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("no-such-results");
    let o = bin()
        .args(["export", missing.to_str().unwrap(), "--format", "csv"])
        .output()
        .unwrap();
    assert_exit(&o, 1, "missing folder");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no-such-results") && err.contains("no such folder"),
        "{}",
        shown(&o)
    );

    // A folder without seatopt Parquet files (the figures folder of a committed result).
    let figures = root().join("results/paper/figures");
    let o = export(&figures, "xlsx", &tmp.path().join("x.xlsx"));
    assert_exit(&o, 1, "not a results folder");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("not a seatopt results folder") && err.contains("figures"),
        "{}",
        shown(&o)
    );
    assert!(!tmp.path().join("x.xlsx").exists());

    // An unknown format is a usage error.
    let o = export(&root().join("results/paper"), "ods", &tmp.path().join("x.ods"));
    assert_exit(&o, 64, "unknown format");
    assert!(String::from_utf8_lossy(&o.stderr).contains("ods"), "{}", shown(&o));

    // An output below a regular file cannot be written: the error names it, and nothing is left.
    let blocker = tmp.path().join("a-file");
    std::fs::write(&blocker, "x").unwrap();
    for (format, out) in [("xlsx", blocker.join("out.xlsx")), ("csv", blocker.join("csv"))] {
        let o = export(&root().join("results/paper"), format, &out);
        assert_exit(&o, 1, &format!("unwritable {format}"));
        assert!(String::from_utf8_lossy(&o.stderr).contains("a-file"), "{}", shown(&o));
    }
    let names: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, [std::ffi::OsString::from("a-file")], "no half-written output");
}

/// The `study` sheet gives numbers as numbers: the run time and, beside each study line
/// `key = <number>`, the value TOML reads (a string, a header or an array line has none).
#[test]
fn the_study_sheet_writes_the_study_numbers_as_numbers() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = root().join("results/paper");
    let out = tmp.path().join("paper.xlsx");
    assert_exit(&export(&dir, "xlsx", &out), 0, "export paper xlsx");
    let book = read_workbook(&out);
    let study = book.sheet("study");
    let row_of = |text: &str| {
        study
            .iter()
            .find(|((_, c), v)| *c == 1 && matches!(v, XlsxCell::Text(t) if t == text))
            .map(|((r, _), _)| *r)
            .unwrap_or_else(|| panic!("no line {text:?} in the study sheet"))
    };
    let value = |row: u32| study.get(&(row, 2));
    assert_eq!(value(row_of("thickness_m = 0.100")), Some(&XlsxCell::Number(0.1)));
    assert_eq!(
        value(row_of(
            "contact_area_m2 = 0.111            # gives pre-strain 0.50 for this occupant"
        )),
        Some(&XlsxCell::Number(0.111))
    );
    assert_eq!(value(row_of("points = 400")), Some(&XlsxCell::Number(400.0)));
    assert_eq!(value(row_of("duration_s = 28800.0")), Some(&XlsxCell::Number(28800.0)));
    for text in ["[seat]", "pre_strain = \"auto\"", "name = \"paper\""] {
        assert_eq!(value(row_of(text)), None, "{text}");
    }
    // The provenance's run time is a number, the same as run.json's.
    let run: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    let seconds = run["run_seconds"].as_f64().unwrap();
    let field = study
        .iter()
        .find(|((_, c), v)| *c == 0 && matches!(v, XlsxCell::Text(t) if t == "run time (s)"))
        .map(|((r, _), _)| *r)
        .unwrap();
    assert_eq!(study.get(&(field, 1)), Some(&XlsxCell::Number(seconds)));
}
