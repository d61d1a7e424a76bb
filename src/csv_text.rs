//! The plain CSV text seatopt reads: measured apparent-mass and dynamic-stiffness curves
//! (`fit-body`, `fit-foam`), input spectra, acceleration records and occupant tables.
//!
//! Every such file is a header line naming the columns, then one row per line, comma separated.
//! Three habits of the programs that write them are accepted: a UTF-8 byte-order mark before the
//! header (spreadsheets write one), blank lines and `#` comment lines (skipped), and cells padded
//! with spaces or wrapped in double quotes (`"time_s"`). A comma inside quotes is not supported:
//! every comma separates two cells. Line numbers are the file's own 1-based lines, comments and
//! blank lines counted, so that a message points at the line a user opens in an editor.
//!
//! A spreadsheet set to a European locale writes `;` between cells and a decimal comma (`0,5`).
//! [`Dialect::detect`] reads the separator from the header: `;` when the header holds a `;` and no
//! `,`, a tab when it holds a tab and neither, else `,` (a plain comma file reads exactly as it
//! always did). With `;` or a tab, a comma inside a cell is the decimal mark. Refused, naming the
//! line: a header with both `;` and `,` (no way to tell the separator), a `;` file mixing decimal
//! commas and points (thousands separators), and a comma file whose every row has more cells than
//! the header and no decimal point (decimal commas splitting each number in two).

use std::borrow::Cow;
use thiserror::Error;

/// How a file separates its cells and writes its decimal mark.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dialect {
    /// `,`, `;` or a tab.
    pub delimiter: char,
    /// A comma inside a cell is the decimal mark (only with `;` or a tab).
    pub decimal_comma: bool,
}

/// A file whose separator or decimal mark cannot be told.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DialectError {
    #[error(
        "line {line}: the header {header:?} holds both ';' and ',', so the separator cannot be told; \
         save the file with one of them (',' between cells with decimal points, or ';' with decimal commas)"
    )]
    MixedDelimiters { line: usize, header: String },
    #[error(
        "line {line}, column {column} ({name:?}): \"{cell}\" has a decimal point, but line {comma_line} \
         writes a decimal comma (delimiter ';' and decimal comma detected); a number with both marks, or \
         points beside commas, means thousands separators: save the numbers without them"
    )]
    MixedDecimalMarks {
        line: usize,
        column: usize,
        name: String,
        cell: String,
        comma_line: usize,
    },
    #[error(
        "line {line}: has {found} cells but the header names {expected} columns, and so does every row, \
         with no decimal point in the file: decimal commas in a comma-separated file (\"0,5\" read as two \
         cells)? Save it with ';' between cells, or with decimal points"
    )]
    DecimalCommaInCommaFile { line: usize, found: usize, expected: usize },
}

impl Dialect {
    /// Comma separated, decimal point: the format seatopt always read.
    pub const PLAIN: Dialect = Dialect {
        delimiter: ',',
        decimal_comma: false,
    };

    /// The dialect of `text` (see the module's notes): the separator from its header line, the
    /// decimal mark from its cells.
    pub fn detect(text: &str) -> Result<Dialect, DialectError> {
        let mut lines = data_lines(text);
        let Some((header_line, header)) = lines.next() else {
            return Ok(Dialect::PLAIN);
        };
        let (semi, comma, tab) = (header.contains(';'), header.contains(','), header.contains('\t'));
        let delimiter = match (semi, comma, tab) {
            (true, true, _) => {
                return Err(DialectError::MixedDelimiters {
                    line: header_line,
                    header: header.to_owned(),
                });
            }
            (true, false, _) => ';',
            (false, false, true) => '\t',
            _ => ',',
        };
        if delimiter == ',' {
            let expected = cells(header).len();
            let mut first = None;
            for (line, row) in lines {
                let row_cells = cells(row);
                let numeric = row_cells.iter().all(|c| c.parse::<f64>().is_ok() && !c.contains('.'));
                if row_cells.len() <= expected || !numeric {
                    return Ok(Dialect::PLAIN);
                }
                first.get_or_insert((line, row_cells.len()));
            }
            return match first {
                Some((line, found)) => Err(DialectError::DecimalCommaInCommaFile { line, found, expected }),
                None => Ok(Dialect::PLAIN),
            };
        }
        let names = split(header, delimiter);
        let mut comma_line = None;
        let mut point = None;
        for (line, row) in lines {
            for (i, cell) in split(row, delimiter).into_iter().enumerate() {
                let (has_comma, has_point) = (cell.contains(','), cell.contains('.'));
                if has_comma && comma_line.is_none() {
                    comma_line = Some(line);
                }
                if has_point && point.is_none() {
                    point = Some((line, i, cell.to_owned()));
                }
                if has_comma && has_point {
                    point = Some((line, i, cell.to_owned()));
                    comma_line = Some(line);
                    break;
                }
            }
            if comma_line.is_some() && point.is_some() {
                break;
            }
        }
        if let (Some(comma_line), Some((line, i, cell))) = (comma_line, point) {
            return Err(DialectError::MixedDecimalMarks {
                line,
                column: i + 1,
                name: names.get(i).map_or_else(String::new, |n| (*n).to_owned()),
                cell,
                comma_line,
            });
        }
        Ok(Dialect {
            delimiter,
            decimal_comma: comma_line.is_some(),
        })
    }

    /// The cells of one line: split at the delimiter, trimmed of spaces and enclosing double
    /// quotes, a decimal comma turned into a point.
    pub fn cells<'a>(&self, line: &'a str) -> Vec<Cow<'a, str>> {
        split(line, self.delimiter)
            .into_iter()
            .map(|c| {
                if self.decimal_comma && c.contains(',') {
                    Cow::Owned(c.replace(',', "."))
                } else {
                    Cow::Borrowed(c)
                }
            })
            .collect()
    }

    /// What was detected, for a reader's notes; `None` for a plain comma file.
    pub fn note(&self) -> Option<String> {
        let delimiter = match self.delimiter {
            ',' => return None,
            '\t' => "tab".to_owned(),
            d => format!("'{d}'"),
        };
        Some(if self.decimal_comma {
            format!(
                "delimiter {delimiter} and decimal comma detected; read as {delimiter}-separated cells with ',' as the decimal mark"
            )
        } else {
            format!("delimiter {delimiter} detected; read as {delimiter}-separated cells with '.' as the decimal mark")
        })
    }
}

fn split(line: &str, delimiter: char) -> Vec<&str> {
    line.split(delimiter)
        .map(|cell| cell.trim().trim_matches('"').trim())
        .collect()
}

/// The header and data lines of `text`, each with its 1-based line number, trimmed; blank lines,
/// `#` comment lines and a leading byte-order mark are left out.
pub fn data_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.strip_prefix('\u{feff}')
        .unwrap_or(text)
        .lines()
        .enumerate()
        .map(|(i, line)| (i + 1, line.trim()))
        .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'))
}

/// The cells of one line: split at every comma, trimmed of spaces and enclosing double quotes.
pub fn cells(line: &str) -> Vec<&str> {
    split(line, ',')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_blank_lines_and_the_byte_order_mark_are_skipped_with_file_line_numbers() {
        let text = "\u{feff}# measured 2026-03-02\ntime_s, acceleration_m_s2\n\n0.0, 1.5\n  # pause\n0.001,2\n";
        let lines: Vec<(usize, &str)> = data_lines(text).collect();
        assert_eq!(
            lines,
            vec![(2, "time_s, acceleration_m_s2"), (4, "0.0, 1.5"), (6, "0.001,2")]
        );
    }

    #[test]
    fn cells_lose_their_spaces_and_quotes_but_keep_empty_cells() {
        assert_eq!(
            cells(" \"time_s\" ,acceleration_m_s2 , \" x \""),
            vec!["time_s", "acceleration_m_s2", "x"]
        );
        assert_eq!(cells("1.0,,3"), vec!["1.0", "", "3"]);
        assert_eq!(cells(""), vec![""]);
    }

    #[test]
    fn a_plain_comma_file_is_the_plain_dialect_and_a_european_export_is_detected() {
        let plain = "time_s,acceleration_m_s2\n0.0,1.5\n0.001,2\n";
        assert_eq!(Dialect::detect(plain).unwrap(), Dialect::PLAIN);
        assert_eq!(Dialect::PLAIN.note(), None);
        // Integers only, as many cells as the header: still plain.
        assert_eq!(Dialect::detect("a,b\n1,2\n3,4\n").unwrap(), Dialect::PLAIN);
        let european = "\"time_s\";\"acceleration_m_s2\"\r\n0;1,5\r\n0,001;-2\r\n";
        let d = Dialect::detect(european).unwrap();
        assert_eq!(
            d,
            Dialect {
                delimiter: ';',
                decimal_comma: true
            }
        );
        assert_eq!(d.cells("0,001;-2"), vec!["0.001", "-2"]);
        assert!(
            d.note()
                .unwrap()
                .starts_with("delimiter ';' and decimal comma detected")
        );
        let points = Dialect::detect("a;b\n0.5;1\n").unwrap();
        assert_eq!(
            points,
            Dialect {
                delimiter: ';',
                decimal_comma: false
            }
        );
        assert_eq!(
            points.note().unwrap(),
            "delimiter ';' detected; read as ';'-separated cells with '.' as the decimal mark"
        );
        let tab = Dialect::detect("a\tb\n0,5\t1\n").unwrap();
        assert_eq!(
            tab,
            Dialect {
                delimiter: '\t',
                decimal_comma: true
            }
        );
        assert_eq!(tab.cells("0,5\t1"), vec!["0.5", "1"]);
    }

    #[test]
    fn separators_and_decimal_marks_that_cannot_be_told_are_refused_naming_the_line() {
        let e = Dialect::detect("# x\ntime_s;acc,g\n").unwrap_err().to_string();
        assert!(
            e.starts_with("line 2: the header \"time_s;acc,g\" holds both ';' and ','"),
            "{e}"
        );
        let e = Dialect::detect("a;b\n0,5;1\n1.000,5;2\n").unwrap_err().to_string();
        assert!(
            e.starts_with("line 3, column 1 (\"a\"): \"1.000,5\" has a decimal point, but line 3"),
            "{e}"
        );
        let e = Dialect::detect("a;b\n0,5;1\n1;2.5\n").unwrap_err().to_string();
        assert!(
            e.starts_with("line 3, column 2 (\"b\"): \"2.5\" has a decimal point, but line 2"),
            "{e}"
        );
        let e = Dialect::detect("t,a\n0,001,0,5\n0,002,1\n").unwrap_err().to_string();
        assert!(
            e.starts_with("line 2: has 4 cells but the header names 2 columns"),
            "{e}"
        );
    }

    #[test]
    fn an_empty_or_comment_only_text_has_no_lines() {
        assert_eq!(data_lines("").count(), 0);
        assert_eq!(data_lines("\u{feff}\n# only a comment\n\n").count(), 0);
    }
}
