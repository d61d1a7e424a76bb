//! The plain CSV text seatopt reads: measured apparent-mass and dynamic-stiffness curves
//! (`fit-body`, `fit-foam`), input spectra, acceleration records and occupant tables.
//!
//! Every such file is a header line naming the columns, then one row per line, comma separated.
//! Three habits of the programs that write them are accepted: a UTF-8 byte-order mark before the
//! header (spreadsheets write one), blank lines and `#` comment lines (skipped), and cells padded
//! with spaces or wrapped in double quotes (`"time_s"`). A comma inside quotes is not supported:
//! every comma separates two cells. Line numbers are the file's own 1-based lines, comments and
//! blank lines counted, so that a message points at the line a user opens in an editor.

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
    line.split(',')
        .map(|cell| cell.trim().trim_matches('"').trim())
        .collect()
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
    fn an_empty_or_comment_only_text_has_no_lines() {
        assert_eq!(data_lines("").count(), 0);
        assert_eq!(data_lines("\u{feff}\n# only a comment\n\n").count(), 0);
    }
}
