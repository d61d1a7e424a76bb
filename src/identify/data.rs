//! Measurement files for identification: a small, strict CSV reader.
//!
//! Format (both files):
//! - comma-separated, UTF-8 (a leading byte-order mark is skipped), `\n` or `\r\n` line ends;
//! - the first line that is neither blank nor a `#` comment is the header; column names are trimmed
//!   and compared case-insensitively, in any order;
//! - blank lines and lines starting with `#` are skipped anywhere (they still count as lines);
//! - every data row has as many fields as the header; fields are plain decimal numbers (no quotes);
//! - **extra columns are ignored** (measurement files often carry coherence or channel columns);
//!   a missing required column is an error, and so is a column named twice.
//!
//! Body apparent mass (`frequency_hz, magnitude_kg, phase_deg`): frequency > 0 and finite, strictly
//! increasing down the file; magnitude |H| in kg, ≥ 0; phase of H in degrees (any branch: only
//! e^{i·phase} is used).
//!
//! Foam complex modulus (`pre_strain, strain_amplitude, frequency_hz, storage_pa, loss_pa`): one row
//! per frequency of one operating point (pre-strain in [0, 1), strain amplitude > 0); rows of
//! different operating points may be interleaved, but within an operating point the frequencies
//! (> 0) must be strictly increasing down the file. Storage modulus G' > 0; loss modulus G'' finite
//! (a slightly negative measured G'' is kept, not rejected, since noise makes it so for nearly
//! elastic foams).
//!
//! Every error names the file and the 1-based line (header = line 1 when nothing precedes it).
//! Data built from vectors ([`BodyData::new`], [`FoamData::new`]) is checked by the same rules and
//! its errors count lines as if the data were written to a CSV with the header on line 1.

use super::{IdentifyError, vector_line};
use crate::csv_text;
use num_complex::Complex64;
use std::path::Path;

/// Measured apparent mass H(f) at increasing frequencies.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyData {
    source: String,
    frequency_hz: Vec<f64>,
    magnitude_kg: Vec<f64>,
    phase_deg: Vec<f64>,
    lines: Vec<usize>,
}

/// The columns of a body file, in the order the reader returns them.
const BODY_COLUMNS: [&str; 3] = ["frequency_hz", "magnitude_kg", "phase_deg"];

/// The columns of a foam file, in the order the reader returns them.
const FOAM_COLUMNS: [&str; 5] = [
    "pre_strain",
    "strain_amplitude",
    "frequency_hz",
    "storage_pa",
    "loss_pa",
];

impl BodyData {
    /// Read a body CSV (module docs give the format).
    pub fn from_csv_file(path: impl AsRef<Path>) -> Result<Self, IdentifyError> {
        let (file, text) = read_file(path.as_ref())?;
        Self::from_csv_str(&file, &text)
    }

    /// Parse body CSV text; `source` names it in errors.
    pub fn from_csv_str(source: &str, text: &str) -> Result<Self, IdentifyError> {
        let rows = read_table(source, text, &BODY_COLUMNS)?;
        let mut data = Self {
            source: source.to_string(),
            frequency_hz: Vec::with_capacity(rows.len()),
            magnitude_kg: Vec::with_capacity(rows.len()),
            phase_deg: Vec::with_capacity(rows.len()),
            lines: Vec::with_capacity(rows.len()),
        };
        for (line, v) in rows {
            data.frequency_hz.push(v[0]);
            data.magnitude_kg.push(v[1]);
            data.phase_deg.push(v[2]);
            data.lines.push(line);
        }
        data.check()?;
        Ok(data)
    }

    /// Data from vectors of equal length (checked like a file; source `<in-memory body data>`).
    pub fn new(frequency_hz: Vec<f64>, magnitude_kg: Vec<f64>, phase_deg: Vec<f64>) -> Result<Self, IdentifyError> {
        let source = "<in-memory body data>".to_string();
        let n = frequency_hz.len();
        for (len, column) in [(magnitude_kg.len(), "magnitude_kg"), (phase_deg.len(), "phase_deg")] {
            if len != n {
                return Err(IdentifyError::LengthMismatch {
                    file: source,
                    column,
                    expected: n,
                    found: len,
                });
            }
        }
        let data = Self {
            source,
            lines: (0..n).map(vector_line).collect(),
            frequency_hz,
            magnitude_kg,
            phase_deg,
        };
        data.check()?;
        Ok(data)
    }

    /// Data from complex apparent masses H (kg) at the given frequencies.
    pub fn from_apparent_mass(frequency_hz: Vec<f64>, h_kg: &[Complex64]) -> Result<Self, IdentifyError> {
        let magnitude = h_kg.iter().map(|h| h.norm()).collect();
        let phase = h_kg.iter().map(|h| h.arg().to_degrees()).collect();
        Self::new(frequency_hz, magnitude, phase)
    }

    fn check(&self) -> Result<(), IdentifyError> {
        let file = &self.source;
        if self.frequency_hz.is_empty() {
            return Err(IdentifyError::NoData {
                file: file.clone(),
                line: 1,
            });
        }
        for i in 0..self.len() {
            let line = self.lines[i];
            check_value(file, line, "frequency_hz", self.frequency_hz[i], Rule::Positive)?;
            let m = self.magnitude_kg[i];
            check_value(file, line, "magnitude_kg", m, Rule::Finite)?;
            if m < 0.0 {
                return Err(IdentifyError::NegativeMagnitude {
                    file: file.clone(),
                    line,
                    value: m,
                });
            }
            check_value(file, line, "phase_deg", self.phase_deg[i], Rule::Finite)?;
        }
        check_increasing(
            file,
            "",
            self.frequency_hz.iter().copied().zip(self.lines.iter().copied()),
        )
    }

    /// Name of the source (file path or `<in-memory body data>`).
    pub fn source(&self) -> &str {
        &self.source
    }
    /// Number of frequency points.
    pub fn len(&self) -> usize {
        self.frequency_hz.len()
    }
    /// Always false: empty data is refused at construction.
    pub fn is_empty(&self) -> bool {
        self.frequency_hz.is_empty()
    }
    pub fn frequency_hz(&self) -> &[f64] {
        &self.frequency_hz
    }
    pub fn magnitude_kg(&self) -> &[f64] {
        &self.magnitude_kg
    }
    pub fn phase_deg(&self) -> &[f64] {
        &self.phase_deg
    }
    /// 1-based source line of each point.
    pub fn lines(&self) -> &[usize] {
        &self.lines
    }
    /// Complex apparent mass Hm = |Hm| e^{i·phase} (kg) at each point.
    pub fn apparent_mass_kg(&self) -> Vec<Complex64> {
        self.magnitude_kg
            .iter()
            .zip(&self.phase_deg)
            .map(|(&m, &p)| Complex64::from_polar(m, p.to_radians()))
            .collect()
    }
}

/// One measured point of a foam's complex modulus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoamRecord {
    pub pre_strain: f64,
    pub strain_amplitude: f64,
    pub frequency_hz: f64,
    pub storage_pa: f64,
    pub loss_pa: f64,
}

/// Measured complex moduli at one or more operating points.
#[derive(Debug, Clone, PartialEq)]
pub struct FoamData {
    source: String,
    records: Vec<FoamRecord>,
    lines: Vec<usize>,
}

/// The points of one operating point (pre-strain, strain amplitude), frequencies increasing.
#[derive(Debug, Clone, PartialEq)]
pub struct FoamGroup {
    pub pre_strain: f64,
    pub strain_amplitude: f64,
    pub frequency_hz: Vec<f64>,
    pub storage_pa: Vec<f64>,
    pub loss_pa: Vec<f64>,
    /// 1-based source line of each point.
    pub lines: Vec<usize>,
}

impl FoamGroup {
    /// `pre_strain 0.3, strain_amplitude 0.02`, for messages.
    pub fn label(&self) -> String {
        format!(
            "pre_strain {}, strain_amplitude {}",
            self.pre_strain, self.strain_amplitude
        )
    }
}

impl FoamData {
    /// Read a foam CSV (module docs give the format).
    pub fn from_csv_file(path: impl AsRef<Path>) -> Result<Self, IdentifyError> {
        let (file, text) = read_file(path.as_ref())?;
        Self::from_csv_str(&file, &text)
    }

    /// Parse foam CSV text; `source` names it in errors.
    pub fn from_csv_str(source: &str, text: &str) -> Result<Self, IdentifyError> {
        let rows = read_table(source, text, &FOAM_COLUMNS)?;
        let (lines, records) = rows
            .into_iter()
            .map(|(line, v)| {
                (
                    line,
                    FoamRecord {
                        pre_strain: v[0],
                        strain_amplitude: v[1],
                        frequency_hz: v[2],
                        storage_pa: v[3],
                        loss_pa: v[4],
                    },
                )
            })
            .unzip();
        let data = Self {
            source: source.to_string(),
            records,
            lines,
        };
        data.check()?;
        Ok(data)
    }

    /// Data from records (checked like a file; source `<in-memory foam data>`).
    pub fn new(records: Vec<FoamRecord>) -> Result<Self, IdentifyError> {
        let data = Self {
            source: "<in-memory foam data>".to_string(),
            lines: (0..records.len()).map(vector_line).collect(),
            records,
        };
        data.check()?;
        Ok(data)
    }

    fn check(&self) -> Result<(), IdentifyError> {
        let file = &self.source;
        if self.records.is_empty() {
            return Err(IdentifyError::NoData {
                file: file.clone(),
                line: 1,
            });
        }
        for (r, &line) in self.records.iter().zip(&self.lines) {
            check_value(file, line, "pre_strain", r.pre_strain, Rule::UnitInterval)?;
            check_value(file, line, "strain_amplitude", r.strain_amplitude, Rule::Positive)?;
            check_value(file, line, "frequency_hz", r.frequency_hz, Rule::Positive)?;
            check_value(file, line, "storage_pa", r.storage_pa, Rule::Positive)?;
            check_value(file, line, "loss_pa", r.loss_pa, Rule::Finite)?;
        }
        for g in self.groups() {
            check_increasing(
                file,
                &format!(" within {}", g.label()),
                g.frequency_hz.iter().copied().zip(g.lines.iter().copied()),
            )?;
        }
        Ok(())
    }

    /// Name of the source (file path or `<in-memory foam data>`).
    pub fn source(&self) -> &str {
        &self.source
    }
    pub fn records(&self) -> &[FoamRecord] {
        &self.records
    }
    /// 1-based source line of each record.
    pub fn lines(&self) -> &[usize] {
        &self.lines
    }

    /// The operating points, sorted by (pre-strain, strain amplitude); points in file order.
    pub fn groups(&self) -> Vec<FoamGroup> {
        let mut groups: Vec<FoamGroup> = Vec::new();
        for (r, &line) in self.records.iter().zip(&self.lines) {
            let g = match groups
                .iter_mut()
                .find(|g| g.pre_strain == r.pre_strain && g.strain_amplitude == r.strain_amplitude)
            {
                Some(g) => g,
                None => {
                    groups.push(FoamGroup {
                        pre_strain: r.pre_strain,
                        strain_amplitude: r.strain_amplitude,
                        frequency_hz: Vec::new(),
                        storage_pa: Vec::new(),
                        loss_pa: Vec::new(),
                        lines: Vec::new(),
                    });
                    groups.last_mut().expect("just pushed")
                }
            };
            g.frequency_hz.push(r.frequency_hz);
            g.storage_pa.push(r.storage_pa);
            g.loss_pa.push(r.loss_pa);
            g.lines.push(line);
        }
        groups.sort_by(|a, b| {
            a.pre_strain
                .total_cmp(&b.pre_strain)
                .then(a.strain_amplitude.total_cmp(&b.strain_amplitude))
        });
        groups
    }
}

#[derive(Clone, Copy)]
enum Rule {
    Finite,
    Positive,
    UnitInterval,
}

fn check_value(file: &str, line: usize, column: &'static str, value: f64, rule: Rule) -> Result<(), IdentifyError> {
    let (ok, text) = match rule {
        Rule::Finite => (value.is_finite(), "a finite number"),
        Rule::Positive => (value.is_finite() && value > 0.0, "a finite number > 0"),
        Rule::UnitInterval => (value.is_finite() && (0.0..1.0).contains(&value), "in [0, 1)"),
    };
    if ok {
        Ok(())
    } else {
        Err(IdentifyError::InvalidValue {
            file: file.to_string(),
            line,
            column,
            rule: text,
            value,
        })
    }
}

/// Frequencies (with their lines) must be strictly increasing.
fn check_increasing(
    file: &str,
    context: &str,
    mut points: impl Iterator<Item = (f64, usize)>,
) -> Result<(), IdentifyError> {
    let Some(mut prev) = points.next() else {
        return Ok(());
    };
    for (f, line) in points {
        if f == prev.0 {
            return Err(IdentifyError::DuplicateFrequency {
                file: file.to_string(),
                line,
                context: context.to_string(),
                frequency_hz: f,
                previous_line: prev.1,
            });
        }
        if f < prev.0 {
            return Err(IdentifyError::UnsortedFrequency {
                file: file.to_string(),
                line,
                context: context.to_string(),
                frequency_hz: f,
                previous_hz: prev.0,
                previous_line: prev.1,
            });
        }
        prev = (f, line);
    }
    Ok(())
}

fn read_file(path: &Path) -> Result<(String, String), IdentifyError> {
    let file = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => Ok((file, text)),
        Err(source) => Err(IdentifyError::Io { file, source }),
    }
}

/// Data rows as (1-based line, values of `required` in that order).
fn read_table(file: &str, text: &str, required: &[&'static str]) -> Result<Vec<(usize, Vec<f64>)>, IdentifyError> {
    let dialect = csv_text::Dialect::detect(text).map_err(|source| IdentifyError::Dialect {
        file: file.to_string(),
        source: Box::new(source),
    })?;
    let mut lines = csv_text::data_lines(text);
    let Some((header_line, header)) = lines.next() else {
        return Err(IdentifyError::EmptyFile {
            file: file.to_string(),
            line: text.lines().count().max(1),
            expected: required.join(", "),
        });
    };
    let names: Vec<String> = dialect
        .cells(header)
        .into_iter()
        .map(|n| n.to_ascii_lowercase())
        .collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(IdentifyError::DuplicateColumn {
                file: file.to_string(),
                line: header_line,
                column: n.clone(),
            });
        }
    }
    let mut index = Vec::with_capacity(required.len());
    for &column in required {
        match names.iter().position(|n| n == column) {
            Some(i) => index.push(i),
            None => {
                return Err(IdentifyError::MissingColumn {
                    file: file.to_string(),
                    line: header_line,
                    column,
                    found: names.join(", "),
                });
            }
        }
    }
    let mut rows = Vec::new();
    for (line, row) in lines {
        let fields = dialect.cells(row);
        if fields.len() != names.len() {
            return Err(IdentifyError::FieldCount {
                file: file.to_string(),
                line,
                expected: names.len(),
                found: fields.len(),
            });
        }
        let mut values = Vec::with_capacity(required.len());
        for (&column, &i) in required.iter().zip(&index) {
            let text = fields[i].as_ref();
            match text.parse::<f64>() {
                Ok(v) => values.push(v),
                Err(_) => {
                    return Err(IdentifyError::NotNumeric {
                        file: file.to_string(),
                        line,
                        column,
                        text: text.to_string(),
                    });
                }
            }
        }
        rows.push((line, values));
    }
    if rows.is_empty() {
        return Err(IdentifyError::NoData {
            file: file.to_string(),
            line: header_line,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err_body(text: &str) -> String {
        BodyData::from_csv_str("body.csv", text).unwrap_err().to_string()
    }

    #[test]
    fn a_semicolon_table_with_decimal_commas_reads_as_the_plain_one() {
        let plain = read_table("a.csv", "x,y\n1,0.5\n2,0.25\n", &["x", "y"]).unwrap();
        let eu = read_table("b.csv", "x;y\n1;0,5\n2;0,25\n", &["x", "y"]).unwrap();
        assert_eq!(plain, eu);
        let e = read_table("c.csv", "x;y,z\n1;0,5\n", &["x"]).unwrap_err().to_string();
        assert!(
            e.starts_with("c.csv: line 1: the header \"x;y,z\" holds both ';' and ','"),
            "{e}"
        );
    }

    #[test]
    fn body_columns_in_any_order_extras_ignored_comments_skipped() {
        let text = "\u{feff}# measured 2024\nphase_deg, coherence ,Frequency_Hz,magnitude_kg\r\n\
                    -1.0,0.99,0.5,60.0\r\n\n# mid-file comment\n-10.0,0.98,1.0,61.5\n";
        let d = BodyData::from_csv_str("body.csv", text).unwrap();
        assert_eq!(d.frequency_hz(), &[0.5, 1.0]);
        assert_eq!(d.magnitude_kg(), &[60.0, 61.5]);
        assert_eq!(d.phase_deg(), &[-1.0, -10.0]);
        assert_eq!(d.lines(), &[3, 6]);
        let h = d.apparent_mass_kg();
        assert!((h[1].arg().to_degrees() + 10.0).abs() < 1e-12);
    }

    #[test]
    fn body_errors_name_file_and_line() {
        let head = "frequency_hz,magnitude_kg,phase_deg\n";
        let e = err_body(&format!("{head}1.0,60,0\n2.0,61,-5\n1.5,62,-6\n"));
        assert!(
            e.starts_with("body.csv:4: frequencies must be strictly increasing"),
            "{e}"
        );
        assert!(e.contains("1.5 Hz follows 2 Hz on line 3"), "{e}");
        let e = err_body(&format!("{head}1.0,60,0\n1.0,61,-5\n"));
        assert!(e.starts_with("body.csv:3: duplicate frequency 1 Hz"), "{e}");
        assert!(e.contains("already on line 2"), "{e}");
        let e = err_body(&format!("{head}1.0,60,0\n2.0,-61,-5\n"));
        assert!(e.starts_with("body.csv:3: magnitude_kg must be >= 0, got -61"), "{e}");
        let e = err_body("frequency_hz,phase_deg\n1.0,0\n");
        assert!(e.starts_with("body.csv:1: missing column `magnitude_kg`"), "{e}");
        let e = err_body(&format!("{head}1.0,sixty,0\n"));
        assert!(
            e.starts_with("body.csv:2: column `magnitude_kg`: `sixty` is not a number"),
            "{e}"
        );
        let e = err_body(&format!("{head}1.0,60\n"));
        assert!(e.starts_with("body.csv:2: 2 fields, but the header has 3"), "{e}");
        let e = err_body(&format!("{head}-1.0,60,0\n"));
        assert!(
            e.starts_with("body.csv:2: column `frequency_hz` must be a finite number > 0"),
            "{e}"
        );
        let e = err_body(&format!("{head}1.0,NaN,0\n"));
        assert!(
            e.starts_with("body.csv:2: column `magnitude_kg` must be a finite number"),
            "{e}"
        );
        let e = err_body("");
        assert!(e.starts_with("body.csv:1: empty file"), "{e}");
        let e = err_body("# only a comment\n\n");
        assert!(e.starts_with("body.csv:2: empty file"), "{e}");
        let e = err_body(head);
        assert!(e.starts_with("body.csv:1: no data rows"), "{e}");
        let e = err_body("frequency_hz,magnitude_kg,phase_deg,Magnitude_kg\n1,2,3,4\n");
        assert!(e.starts_with("body.csv:1: column `magnitude_kg` appears twice"), "{e}");
    }

    #[test]
    fn body_from_vectors_is_checked_with_csv_line_numbers() {
        let e = BodyData::new(vec![1.0, 3.0, 2.0], vec![1.0; 3], vec![0.0; 3]).unwrap_err();
        assert!(e.to_string().starts_with("<in-memory body data>:4: "), "{e}");
        assert!(BodyData::new(vec![1.0, 2.0], vec![1.0], vec![0.0, 0.0]).is_err());
        let e = BodyData::new(vec![], vec![], vec![]).unwrap_err();
        assert!(matches!(e, IdentifyError::NoData { .. }));
        let e = BodyData::from_csv_file("/nonexistent/x.csv").unwrap_err();
        assert!(e.to_string().starts_with("/nonexistent/x.csv: cannot read"), "{e}");
    }

    #[test]
    fn foam_groups_interleaved_sorted_and_checked_per_group() {
        let text = "pre_strain,strain_amplitude,frequency_hz,storage_pa,loss_pa\n\
                    0.5,0.1,1.0,60000,5000\n\
                    0.3,0.02,1.0,40000,3000\n\
                    0.5,0.1,2.0,61000,5100\n\
                    0.3,0.02,2.0,41000,3100\n";
        let d = FoamData::from_csv_str("foam.csv", text).unwrap();
        let g = d.groups();
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].pre_strain, g[0].strain_amplitude), (0.3, 0.02));
        assert_eq!(g[0].frequency_hz, vec![1.0, 2.0]);
        assert_eq!(g[0].lines, vec![3, 5]);
        assert_eq!(g[1].storage_pa, vec![60000.0, 61000.0]);

        let bad = text.replace("0.3,0.02,2.0", "0.3,0.02,0.5");
        let e = FoamData::from_csv_str("foam.csv", &bad).unwrap_err().to_string();
        assert!(
            e.starts_with("foam.csv:5: frequencies must be strictly increasing within pre_strain 0.3"),
            "{e}"
        );
        let bad = text.replace("0.3,0.02,2.0", "0.3,0.02,1.0");
        let e = FoamData::from_csv_str("foam.csv", &bad).unwrap_err().to_string();
        assert!(
            e.starts_with("foam.csv:5: duplicate frequency 1 Hz within pre_strain 0.3"),
            "{e}"
        );
        let bad = text.replace("storage_pa,", "");
        let e = FoamData::from_csv_str("foam.csv", &bad).unwrap_err().to_string();
        assert!(e.starts_with("foam.csv:1: missing column `storage_pa`"), "{e}");
        let bad = text.replace("61000", "-61000");
        let e = FoamData::from_csv_str("foam.csv", &bad).unwrap_err().to_string();
        assert!(
            e.starts_with("foam.csv:4: column `storage_pa` must be a finite number > 0"),
            "{e}"
        );
        let bad = text.replace("0.5,0.1,1.0", "1.5,0.1,1.0");
        let e = FoamData::from_csv_str("foam.csv", &bad).unwrap_err().to_string();
        assert!(
            e.starts_with("foam.csv:2: column `pre_strain` must be in [0, 1)"),
            "{e}"
        );
    }
}
