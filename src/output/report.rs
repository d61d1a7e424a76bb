//! Study reports: one self-contained HTML file (embedded CSS and script, figures inlined as SVG, no
//! network references) and a Markdown twin that links the PNG figures by relative path.
//!
//! A [`Report`] is a title followed by blocks in the order they were added: paragraphs, key–value
//! lists, tables, figures and interactive views ([`super::explore`]). The only script in the HTML
//! is seatopt's own ([`super::explore::SCRIPT`]), which draws the views from their embedded JSON and
//! makes tables sortable; figures holding scripts are refused. All text is escaped on output, so names and values taken from study
//! files or results can never inject markup. In tables, a column whose cells are all numbers (a
//! number optionally followed by a short unit, e.g. `4.31 Hz` or `12 %`; blanks, `-`, `—` and
//! `n/a` allowed) is right-aligned with tabular digits so that decimals line up.
//!
//! The HTML prints cleanly: figures and tables are kept whole on a page, headings stay with what
//! follows them, and zebra rows keep their shading.
//!
//! ```
//! use seatopt::output::report::Report;
//!
//! let mut report = Report::new("Cushion study A");
//! report
//!     .paragraph("Three foam grades on the reference seat.")
//!     .key_values("Run", &[("designs", "3"), ("seed", "42")])
//!     .table("Results", &["design", "SEAT (%)"], &[vec!["soft", "91.2"], vec!["firm", "97.8"]]);
//! let html = report.render_html();
//! assert!(html.contains("<td class=\"num\">91.2</td>"));
//! ```

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// Why a report could not be built or written.
#[derive(Debug, Error)]
pub enum ReportError {
    /// The text given as a figure is not an SVG document.
    #[error("figure `{heading}`: the text is not an SVG document (no `<svg` element)")]
    NotSvg { heading: String },
    /// The SVG could run code or fetch something when opened; it is not inlined.
    #[error("figure `{heading}`: the SVG contains `{found}`, which a self-contained report cannot inline")]
    UnsafeSvg { heading: String, found: String },
    /// None of the files given for a figure is an `.svg`.
    #[error("figure `{heading}`: no .svg file among {paths:?}")]
    MissingSvg { heading: String, paths: Vec<PathBuf> },
    /// A figure file could not be read.
    #[error("reading {path}: {source}")]
    Read { path: PathBuf, source: io::Error },
    /// A report file could not be written.
    #[error("writing the report: {0}")]
    Write(#[from] super::parquet::OutputError),
}

#[derive(Clone, Debug, PartialEq)]
enum Block {
    Paragraph(String),
    KeyValues {
        heading: String,
        pairs: Vec<(String, String)>,
    },
    Table {
        heading: String,
        headers: Vec<String>,
        rows: Vec<Vec<String>>,
    },
    /// An interactive view, drawn by the report's script from its JSON.
    Explore {
        heading: String,
        json: String,
    },
    /// Inline SVG text (cleaned), and the file name of the PNG twin if known.
    Figure {
        heading: String,
        svg: String,
        png_file: Option<String>,
    },
}

/// The paths [`Report::write`] produced.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReportFiles {
    pub html: PathBuf,
    pub markdown: PathBuf,
}

/// A report under construction; see the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    title: String,
    blocks: Vec<Block>,
}

impl Report {
    /// An empty report with this title.
    pub fn new(title: impl Into<String>) -> Self {
        Report {
            title: title.into(),
            blocks: Vec::new(),
        }
    }

    /// Adds a paragraph of plain text; blank lines separate paragraphs.
    pub fn paragraph(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Paragraph(text.into()));
        self
    }

    /// Adds a list of named values under a heading (an empty heading draws none).
    pub fn key_values<K: AsRef<str>, V: AsRef<str>>(&mut self, heading: &str, pairs: &[(K, V)]) -> &mut Self {
        let pairs = pairs
            .iter()
            .map(|(k, v)| (k.as_ref().to_string(), v.as_ref().to_string()))
            .collect();
        self.blocks.push(Block::KeyValues {
            heading: heading.to_string(),
            pairs,
        });
        self
    }

    /// Adds a table. Rows shorter than the header (or than the longest row) are padded with blank
    /// cells.
    pub fn table<H: AsRef<str>, C: AsRef<str>>(&mut self, heading: &str, headers: &[H], rows: &[Vec<C>]) -> &mut Self {
        let headers = headers.iter().map(|h| h.as_ref().to_string()).collect();
        let rows = rows
            .iter()
            .map(|r| r.iter().map(|c| c.as_ref().to_string()).collect())
            .collect();
        self.blocks.push(Block::Table {
            heading: heading.to_string(),
            headers,
            rows,
        });
        self
    }

    /// Adds an interactive view (HTML only; the Markdown says where to find it).
    pub fn explore(&mut self, heading: &str, view: &super::explore::View) -> &mut Self {
        self.blocks.push(Block::Explore {
            heading: heading.to_string(),
            json: view.to_embedded_json(),
        });
        self
    }

    /// Adds a figure from SVG text, inlined in the HTML. The Markdown has no image for it (use
    /// [`Report::figure`] to link the PNG twin). SVG with scripts, event handlers, embedded HTML or
    /// references to the network is refused.
    pub fn svg(&mut self, heading: &str, svg_text: &str) -> Result<&mut Self, ReportError> {
        let svg = clean_svg(heading, svg_text)?;
        self.blocks.push(Block::Figure {
            heading: heading.to_string(),
            svg,
            png_file: None,
        });
        Ok(self)
    }

    /// Adds a figure from the files a [`crate::output::plot`] function returned: the `.svg` is
    /// inlined in the HTML, the `.png` (if among `paths`) is linked from the Markdown.
    pub fn figure(&mut self, heading: &str, paths: &[PathBuf]) -> Result<&mut Self, ReportError> {
        let has_ext = |p: &&PathBuf, ext: &str| p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext));
        let svg_path = paths
            .iter()
            .find(|p| has_ext(p, "svg"))
            .ok_or_else(|| ReportError::MissingSvg {
                heading: heading.to_string(),
                paths: paths.to_vec(),
            })?;
        let text = fs::read_to_string(svg_path).map_err(|source| ReportError::Read {
            path: svg_path.clone(),
            source,
        })?;
        let svg = clean_svg(heading, &text)?;
        let png_file = paths
            .iter()
            .find(|p| has_ext(p, "png"))
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned());
        self.blocks.push(Block::Figure {
            heading: heading.to_string(),
            svg,
            png_file,
        });
        Ok(self)
    }

    /// The report as one self-contained HTML document.
    pub fn render_html(&self) -> String {
        let mut out = String::with_capacity(16 * 1024);
        out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
        out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
        out.push_str(&format!(
            "<title>{}</title>\n<style>\n{CSS}</style>\n</head>\n<body>\n<main>\n",
            esc(&self.title)
        ));
        out.push_str(&format!("<h1>{}</h1>\n", esc(&self.title)));
        let mut views = 0;
        for block in &self.blocks {
            match block {
                Block::Paragraph(text) => {
                    for para in paragraphs(text) {
                        out.push_str(&format!("<p>{}</p>\n", esc(para)));
                    }
                }
                Block::KeyValues { heading, pairs } => {
                    out.push_str("<section>\n");
                    push_heading_html(&mut out, heading);
                    out.push_str("<table class=\"kv\">\n<tbody>\n");
                    // Values right-aligned only when all of them are numbers, as in a table column.
                    let values: Vec<Vec<String>> = pairs.iter().map(|(_, v)| vec![v.clone()]).collect();
                    let class = if numeric_columns(&values, 1)[0] {
                        " class=\"num\""
                    } else {
                        ""
                    };
                    for (k, v) in pairs {
                        out.push_str(&format!(
                            "<tr><th scope=\"row\">{}</th><td{class}>{}</td></tr>\n",
                            esc(k),
                            esc(v)
                        ));
                    }
                    out.push_str("</tbody>\n</table>\n</section>\n");
                }
                Block::Table { heading, headers, rows } => {
                    let (headers, rows) = rectangular(headers, rows);
                    let numeric = numeric_columns(&rows, headers.len());
                    let class = |c: usize| if numeric[c] { " class=\"num\"" } else { "" };
                    out.push_str("<section>\n");
                    push_heading_html(&mut out, heading);
                    out.push_str("<div class=\"table-wrap\">\n<table class=\"data\">\n");
                    if headers.iter().any(|h| !h.is_empty()) {
                        out.push_str("<thead>\n<tr>");
                        for (c, h) in headers.iter().enumerate() {
                            out.push_str(&format!("<th scope=\"col\"{}>{}</th>", class(c), esc(h)));
                        }
                        out.push_str("</tr>\n</thead>\n");
                    }
                    out.push_str("<tbody>\n");
                    for row in &rows {
                        out.push_str("<tr>");
                        for (c, cell) in row.iter().enumerate() {
                            out.push_str(&format!("<td{}>{}</td>", class(c), esc(cell)));
                        }
                        out.push_str("</tr>\n");
                    }
                    out.push_str("</tbody>\n</table>\n</div>\n</section>\n");
                }
                Block::Explore { heading, json } => {
                    views += 1;
                    out.push_str("<section class=\"explore-view\">\n");
                    push_heading_html(&mut out, heading);
                    out.push_str(&format!(
                        "<div class=\"explore\" id=\"explore-{views}\"><p class=\"hint\">Interactive view: \
                         it needs JavaScript, which this viewer has switched off. The figures below show the \
                         same results.</p></div>\n<script type=\"application/json\" class=\"seatopt-view\" \
                         data-for=\"explore-{views}\">{json}</script>\n</section>\n"
                    ));
                }
                Block::Figure { heading, svg, .. } => {
                    out.push_str("<section class=\"figure\">\n");
                    push_heading_html(&mut out, heading);
                    out.push_str("<figure>\n");
                    out.push_str(&label_svg(svg, heading));
                    out.push_str("\n</figure>\n</section>\n");
                }
            }
        }
        out.push_str("</main>\n<script>\n");
        out.push_str(super::explore::SCRIPT);
        out.push_str("</script>\n</body>\n</html>\n");
        out
    }

    /// The report as Markdown; figures link their PNG as `<image_dir_relative>/<name>.png`
    /// (the folder relative to where the Markdown file will be).
    pub fn render_markdown(&self, image_dir_relative: &Path) -> String {
        let mut out = format!("# {}\n", md_inline(&self.title));
        for block in &self.blocks {
            out.push('\n');
            match block {
                Block::Paragraph(text) => {
                    let paras: Vec<String> = paragraphs(text).map(md_paragraph).collect();
                    out.push_str(&paras.join("\n\n"));
                    out.push('\n');
                }
                Block::KeyValues { heading, pairs } => {
                    push_heading_md(&mut out, heading);
                    for (k, v) in pairs {
                        out.push_str(&format!("- **{}:** {}\n", md_inline(k), md_inline(v)));
                    }
                }
                Block::Table { heading, headers, rows } => {
                    push_heading_md(&mut out, heading);
                    let (headers, rows) = rectangular(headers, rows);
                    let numeric = numeric_columns(&rows, headers.len());
                    let line = |cells: &[String]| {
                        let cells: Vec<String> = cells.iter().map(|c| md_inline(c)).collect();
                        format!("| {} |\n", cells.join(" | "))
                    };
                    out.push_str(&line(&headers));
                    let rule: Vec<&str> = numeric.iter().map(|&n| if n { "---:" } else { "---" }).collect();
                    out.push_str(&format!("| {} |\n", rule.join(" | ")));
                    for row in &rows {
                        out.push_str(&line(row));
                    }
                }
                Block::Explore { heading, .. } => {
                    push_heading_md(&mut out, heading);
                    out.push_str("*(interactive view in report.html)*\n");
                }
                Block::Figure { heading, png_file, .. } => {
                    push_heading_md(&mut out, heading);
                    match png_file {
                        Some(name) => {
                            let path = image_dir_relative.join(name);
                            let path: Vec<String> = path
                                .components()
                                .filter(|c| !matches!(c, std::path::Component::CurDir))
                                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                                .collect();
                            let path = path.join("/");
                            let target = if path.contains([' ', '(', ')']) {
                                format!("<{path}>")
                            } else {
                                path
                            };
                            let alt = if heading.is_empty() {
                                "figure".to_string()
                            } else {
                                md_inline(heading)
                            };
                            out.push_str(&format!("![{alt}]({target})\n"));
                        }
                        None => out.push_str("*(figure shown in the HTML report)*\n"),
                    }
                }
            }
        }
        out
    }

    /// Writes `report.html` and `report.md` into `dir` (created if missing), each through
    /// [`super::atomic::write_atomic`]. `image_dir_relative` is where the PNGs are, relative to
    /// `dir`.
    pub fn write(&self, dir: &Path, image_dir_relative: &Path) -> Result<ReportFiles, ReportError> {
        let html = dir.join("report.html");
        let markdown = dir.join("report.md");
        write_atomic(&html, &self.render_html())?;
        write_atomic(&markdown, &self.render_markdown(image_dir_relative))?;
        Ok(ReportFiles { html, markdown })
    }
}

const CSS: &str = r#":root { color-scheme: light; }
body { margin: 0; background: #fff; color: #1d2125;
  font: 15px/1.5 "Segoe UI", "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; }
main { max-width: 1080px; margin: 0 auto; padding: 2rem 1.5rem 3rem; }
h1 { font-size: 1.7rem; margin: 0 0 1rem; padding-bottom: .4rem; border-bottom: 2px solid #2b5d8a; }
h2 { font-size: 1.2rem; margin: 2rem 0 .6rem; color: #1f3f5e; }
p { margin: .5rem 0 1rem; max-width: 80ch; }
table { border-collapse: collapse; margin: .25rem 0 1rem; font-size: .92rem; }
th, td { padding: .35rem .75rem; border-bottom: 1px solid #dde2e7; text-align: left; vertical-align: top; }
thead th { background: #e8eef4; border-bottom: 2px solid #b3c0cc; font-weight: 600; }
tbody tr:nth-child(even) { background: #f4f6f8; }
th.num, td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.kv th { font-weight: 600; color: #333; padding-right: 2rem; }
.table-wrap { overflow-x: auto; max-width: 100%; }
table.data { font-size: .85rem; }
table.data th { white-space: normal; min-width: 4.5rem; }
th.sortable { cursor: pointer; user-select: none; }
th.sortable:hover { background: #d9e3ee; }
th[aria-sort="ascending"]::after { content: " \25B2"; font-size: .7em; }
th[aria-sort="descending"]::after { content: " \25BC"; font-size: .7em; }
.explore { margin: .25rem 0 1.5rem; }
.explore-chart { display: block; width: 100%; max-width: 1000px; height: auto; border: 1px solid #e1e5ea;
  margin: .4rem 0; font-size: 12px; }
.explore-chart .tick { fill: #4a5560; font-size: 11px; }
.explore-chart .axis-title { fill: #1d2125; font-size: 13px; }
.explore-chart .axis-title.small { font-size: 11px; }
.scatter { max-width: 700px; }
circle.pt { fill: #1f77b4; fill-opacity: .8; stroke: #fff; stroke-width: 1; cursor: pointer; }
circle.pt:hover { stroke: #1d2125; stroke-width: 2; }
circle.pt.dimmed { fill: #b7c0c9; fill-opacity: .5; }
circle.pt.pinned { fill: #d62728; stroke: #1d2125; }
rect.brush { fill: #2b5d8a; fill-opacity: .12; stroke: #2b5d8a; stroke-dasharray: 4 3; pointer-events: none; }
polyline.pc-line { stroke: #1f77b4; stroke-opacity: .55; stroke-width: 1.3; cursor: pointer; }
polyline.pc-line.dimmed { stroke: #c5ccd3; stroke-opacity: .35; }
polyline.pc-line.pinned { stroke: #d62728; stroke-opacity: 1; stroke-width: 2.2; }
polyline.pc-line.hover { stroke: #1d2125; stroke-opacity: 1; stroke-width: 2.5; }
.controls { display: flex; flex-wrap: wrap; gap: .5rem 1rem; align-items: center; margin: .4rem 0; }
.toggles, .legend { display: flex; flex-wrap: wrap; gap: .25rem .9rem; margin: .3rem 0; font-size: .9rem; }
.toggle { display: inline-flex; align-items: center; gap: .3rem; cursor: pointer; }
.swatch { display: inline-block; width: .9rem; height: .9rem; border-radius: 2px; }
.design-list { display: flex; flex-wrap: wrap; gap: .2rem .8rem; max-height: 9rem; overflow-y: auto;
  border: 1px solid #e1e5ea; padding: .4rem; font-size: .9rem; }
.hint, .note { color: #4a5560; font-size: .9rem; }
.seatopt-tooltip { position: fixed; z-index: 10; background: #1d2125; color: #fff; padding: .4rem .6rem;
  border-radius: 4px; font-size: .8rem; line-height: 1.35; pointer-events: none; max-width: 22rem; }
button.unpin { border: none; background: none; cursor: pointer; font-size: 1rem; color: #a33; }
figure { margin: .5rem 0 1.5rem; }
figure svg { display: block; width: 100%; max-width: 1000px; height: auto; border: 1px solid #e1e5ea; }
@media print {
  body { font-size: 10pt; }
  main { max-width: none; padding: 0; }
  h2 { break-after: avoid; page-break-after: avoid; }
  section.figure, figure, table { break-inside: avoid; page-break-inside: avoid; }
  tbody tr:nth-child(even), thead th { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
  .table-wrap { overflow: visible; }
  /* The static figures below stand for the interactive views on paper. */
  section.explore-view, .seatopt-tooltip { display: none; }
  h2 { margin-top: 1.2rem; }
  /* Two figures to an A4 or Letter page. */
  figure svg { border: none; width: 80%; max-width: 100%; }
}
"#;

/// Escapes text for HTML element content and attribute values.
pub fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 8);
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

fn esc(text: &str) -> String {
    escape_html(text)
}

fn push_heading_html(out: &mut String, heading: &str) {
    if !heading.is_empty() {
        out.push_str(&format!("<h2>{}</h2>\n", esc(heading)));
    }
}

fn push_heading_md(out: &mut String, heading: &str) {
    if !heading.is_empty() {
        out.push_str(&format!("## {}\n\n", md_inline(heading)));
    }
}

fn paragraphs(text: &str) -> impl Iterator<Item = &str> {
    text.split("\n\n").map(str::trim).filter(|p| !p.is_empty())
}

/// Pads headers and rows to a common width.
fn rectangular(headers: &[String], rows: &[Vec<String>]) -> (Vec<String>, Vec<Vec<String>>) {
    let width = rows.iter().map(Vec::len).chain([headers.len()]).max().unwrap_or(0);
    let pad = |r: &[String]| {
        let mut r = r.to_vec();
        r.resize(width, String::new());
        r
    };
    (pad(headers), rows.iter().map(|r| pad(r)).collect())
}

/// Whether a cell reads as a number, optionally with a short unit: `-1.5e-3`, `4.31 Hz`, `12 %`.
fn is_numeric(cell: &str) -> bool {
    let t = cell.trim().replace('\u{2212}', "-");
    let t = t.strip_suffix('%').unwrap_or(&t).trim_end();
    let mut parts = t.splitn(2, char::is_whitespace);
    let number = parts.next().unwrap_or("");
    let unit = parts.next().unwrap_or("").trim();
    let unit_ok = unit.chars().count() <= 8 && !unit.contains(char::is_whitespace);
    !number.is_empty() && number.parse::<f64>().is_ok() && unit_ok
}

fn is_placeholder(cell: &str) -> bool {
    matches!(cell.trim(), "" | "-" | "—" | "–" | "n/a" | "N/A")
}

/// Columns whose non-placeholder cells are all numeric (and at least one is).
fn numeric_columns(rows: &[Vec<String>], width: usize) -> Vec<bool> {
    (0..width)
        .map(|c| {
            let cells: Vec<&str> = rows
                .iter()
                .map(|r| r[c].as_str())
                .filter(|s| !is_placeholder(s))
                .collect();
            !cells.is_empty() && cells.iter().all(|s| is_numeric(s))
        })
        .collect()
}

/// Markdown-escapes inline text: backslash-escapes the punctuation that Markdown (and tables)
/// would interpret, and flattens line breaks.
fn md_inline(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 8);
    for ch in text.chars() {
        match ch {
            '\\' | '`' | '*' | '_' | '[' | ']' | '<' | '>' | '|' | '#' | '!' => {
                out.push('\\');
                out.push(ch);
            }
            '\n' | '\r' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

fn md_paragraph(text: &str) -> String {
    let mut s = md_inline(text);
    // A leading list or quote marker would change the block's meaning.
    if s.starts_with(['-', '+', '=']) || (s.chars().next().is_some_and(|c| c.is_ascii_digit()) && s.contains(". ")) {
        s.insert(0, '\\');
    }
    s
}

/// Strips what precedes `<svg` (XML declaration, doctype, comments) and refuses active content.
fn clean_svg(heading: &str, text: &str) -> Result<String, ReportError> {
    let start = text.find("<svg").ok_or_else(|| ReportError::NotSvg {
        heading: heading.to_string(),
    })?;
    let svg = text[start..].trim_end();
    if !svg.ends_with("</svg>") {
        return Err(ReportError::NotSvg {
            heading: heading.to_string(),
        });
    }
    let lower = svg.to_ascii_lowercase();
    let unsafe_found = ["<script", "javascript:", "<foreignobject", "<iframe", "<image", "<use"]
        .iter()
        .find(|p| lower.contains(**p))
        .map(|p| p.to_string())
        .or_else(|| event_handler(&lower))
        .or_else(|| external_reference(&lower));
    match unsafe_found {
        Some(found) => Err(ReportError::UnsafeSvg {
            heading: heading.to_string(),
            found,
        }),
        None => Ok(svg.to_string()),
    }
}

/// An `on…=` attribute (onload, onclick, …), if any.
fn event_handler(lower_svg: &str) -> Option<String> {
    let bytes = lower_svg.as_bytes();
    let mut i = 0;
    while let Some(pos) = lower_svg[i..].find(" on") {
        let start = i + pos + 1;
        let mut j = start + 2;
        while j < bytes.len() && bytes[j].is_ascii_alphabetic() {
            j += 1;
        }
        if j > start + 2 && j < bytes.len() && bytes[j] == b'=' {
            // Only inside a tag: the last '<' before it is after the last '>'.
            let head = &lower_svg[..start];
            if head.rfind('<') > head.rfind('>') {
                return Some(lower_svg[start..=j].to_string());
            }
        }
        i = start;
    }
    None
}

/// A URL other than the SVG and XLink namespace declarations, if any.
fn external_reference(lower_svg: &str) -> Option<String> {
    let without_ns = lower_svg
        .replace("xmlns=\"http://www.w3.org/2000/svg\"", "")
        .replace("xmlns:xlink=\"http://www.w3.org/1999/xlink\"", "");
    ["http://", "https://", "url(", "@import"]
        .iter()
        .find(|p| without_ns.contains(**p))
        .map(|p| p.to_string())
}

/// Adds an accessible role and label to the root `<svg` tag.
fn label_svg(svg: &str, heading: &str) -> String {
    let label = if heading.is_empty() { "figure" } else { heading };
    format!(
        "<svg role=\"img\" aria-label=\"{}\"{}",
        esc(label),
        &svg["<svg".len()..]
    )
}

fn write_atomic(path: &Path, text: &str) -> Result<(), ReportError> {
    Ok(super::atomic::write_atomic(
        path,
        text.as_bytes(),
        super::atomic::Durability::Flushed,
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::plot;

    const SMALL_SVG: &str = "<?xml version=\"1.0\"?>\n<svg width=\"10\" height=\"10\" viewBox=\"0 0 10 10\" \
        xmlns=\"http://www.w3.org/2000/svg\"><rect x=\"0\" y=\"0\" width=\"5\" height=\"5\" fill=\"#000\"/></svg>\n";

    /// The HTML with the SVG namespace names removed must hold no URL at all, and its scripts are
    /// seatopt's own script and inert JSON views.
    fn assert_no_network_references(html: &str) {
        let strip = |t: &str| t.replace("\"http://www.w3.org/2000/svg\"", "\"\"");
        let stripped = strip(html);
        assert!(!stripped.contains("http://"), "http reference in report");
        assert!(!stripped.contains("https://"), "https reference in report");
        assert!(!stripped.contains("<link"), "external stylesheet in report");
        let own = format!("<script>\n{}</script>", strip(crate::output::explore::SCRIPT));
        assert_eq!(stripped.matches(&own).count(), 1, "the report's own script, once");
        let others = stripped.replace(&own, "");
        assert_eq!(
            others.matches("<script").count(),
            others
                .matches("<script type=\"application/json\" class=\"seatopt-view\"")
                .count(),
            "a script other than seatopt's own"
        );
    }

    #[test]
    fn text_is_escaped_everywhere() {
        let nasty = "<script>alert('x')</script> & \"quoted\"";
        let mut r = Report::new(nasty);
        r.paragraph(nasty)
            .key_values(nasty, &[(nasty, nasty)])
            .table(nasty, &[nasty], &[vec![nasty.to_string()]]);
        let html = r.render_html();
        assert!(!html.contains("<script>alert"), "{html}");
        assert_no_network_references(&html);
        let escaped = "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;quoted&quot;";
        // title, h1, paragraph, h2 ×2, key, value, header, cell
        assert_eq!(html.matches(escaped).count(), 9, "{html}");
        assert_eq!(escape_html("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&#39;");
    }

    #[test]
    fn html_holds_title_tables_and_inline_svg() {
        let mut r = Report::new("Cushion study A");
        r.paragraph("First paragraph.\n\nSecond paragraph.")
            .key_values("Run", &[("seed", "42"), ("study file", "studies/a.toml")])
            .table(
                "Designs",
                &["design".to_string(), "SEAT (%)".to_string(), "f_peak".to_string()],
                &[
                    vec!["soft".to_string(), "91.2".to_string(), "4.31 Hz".to_string()],
                    vec!["firm".to_string(), "n/a".to_string(), "5.02 Hz".to_string()],
                    vec!["short row".to_string()],
                ],
            );
        r.svg("Transmissibility", SMALL_SVG).unwrap();
        let html = r.render_html();
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.contains("<title>Cushion study A</title>") && html.contains("<h1>Cushion study A</h1>"));
        assert!(html.contains("<p>First paragraph.</p>\n<p>Second paragraph.</p>"));
        assert!(html.contains("<td>soft</td>") && html.contains("<td class=\"num\">91.2</td>"));
        assert!(
            html.contains("<td class=\"num\">4.31 Hz</td>"),
            "number with unit is right-aligned"
        );
        assert!(html.contains("<th scope=\"col\" class=\"num\">SEAT (%)</th>"));
        assert!(
            html.contains("<td>short row</td><td class=\"num\"></td><td class=\"num\"></td>"),
            "padded row"
        );
        // Key-value lists mixing text and numbers keep their values left-aligned.
        assert!(html.contains("<th scope=\"row\">seed</th><td>42</td>"));
        assert!(html.contains("<svg role=\"img\" aria-label=\"Transmissibility\" width=\"10\""));
        assert!(!html.contains("<?xml"), "XML declaration stripped");
        assert!(html.contains("tbody tr:nth-child(even)") && html.contains("@media print"));
        assert_no_network_references(&html);
    }

    #[test]
    fn explore_views_are_embedded_as_inert_json_before_the_script() {
        use crate::output::explore::{Curve, CurvesView, View};
        let mut r = Report::new("t");
        let view = View::Curves(CurvesView {
            title: "|M| </script>".into(),
            series: vec![Curve {
                name: "rigid".into(),
                x: vec![1.0],
                y: vec![2.0],
            }],
            ..CurvesView::default()
        });
        r.explore("Apparent mass, case by case", &view).explore("Second", &view);
        let html = r.render_html();
        assert_no_network_references(&html);
        assert!(html.contains("<div class=\"explore\" id=\"explore-1\">"));
        assert!(html.contains("data-for=\"explore-2\">{\"view\":\"curves\""));
        assert!(html.find("seatopt-view").unwrap() < html.find("<script>\n").unwrap());
        assert!(!html.contains("|M| </script>"));
        let md = r.render_markdown(Path::new("."));
        assert!(md.contains("## Apparent mass, case by case\n\n*(interactive view in report.html)*"));
    }

    #[test]
    fn unsafe_or_invalid_svg_is_refused() {
        let mut r = Report::new("t");
        assert!(matches!(r.svg("a", "not an svg"), Err(ReportError::NotSvg { .. })));
        let scripted = "<svg xmlns=\"http://www.w3.org/2000/svg\"><script>x()</script></svg>";
        assert!(matches!(r.svg("b", scripted), Err(ReportError::UnsafeSvg { .. })));
        let handler = "<svg xmlns=\"http://www.w3.org/2000/svg\" onload=\"x()\"></svg>";
        let e = r.svg("c", handler).unwrap_err();
        assert!(e.to_string().contains("onload="), "{e}");
        let remote = "<svg xmlns=\"http://www.w3.org/2000/svg\"><a href=\"https://example.org\">x</a></svg>";
        assert!(matches!(r.svg("d", remote), Err(ReportError::UnsafeSvg { .. })));
        // Text that merely mentions "on" is fine.
        r.svg(
            "e",
            "<svg xmlns=\"http://www.w3.org/2000/svg\"><text>load on seat=75 kg</text></svg>",
        )
        .unwrap();
    }

    #[test]
    fn markdown_links_pngs_and_aligns_numbers() {
        let dir = tempfile::tempdir().unwrap();
        let svg = dir.path().join("tf.svg");
        let png = dir.path().join("tf.png");
        fs::write(&svg, SMALL_SVG).unwrap();
        fs::write(&png, b"png").unwrap();
        let mut r = Report::new("Study *B*");
        r.paragraph("Values | with pipes")
            .table("T", &["name", "k (N/m)"], &[vec!["a|b", "1200"]]);
        r.figure("Transfer function", &[svg.clone(), png]).unwrap();
        r.svg("Inline only", SMALL_SVG).unwrap();
        let md = r.render_markdown(Path::new("figures"));
        assert!(md.starts_with("# Study \\*B\\*\n"));
        assert!(md.contains("Values \\| with pipes"));
        assert!(
            md.contains("| name | k (N/m) |\n| --- | ---: |\n| a\\|b | 1200 |\n"),
            "{md}"
        );
        assert!(md.contains("![Transfer function](figures/tf.png)"), "{md}");
        assert!(md.contains("*(figure shown in the HTML report)*"));
        assert!(
            r.render_markdown(Path::new("."))
                .contains("![Transfer function](tf.png)")
        );
        let e = r.figure("x", &[dir.path().join("only.png")]).unwrap_err();
        assert!(matches!(e, ReportError::MissingSvg { .. }));
    }

    #[test]
    fn numeric_detection() {
        for n in [
            "1",
            "-2.5",
            "1e-3",
            "4.31 Hz",
            "12 %",
            "12%",
            "\u{2212}3",
            "NaN",
            "75 kg",
        ] {
            assert!(is_numeric(n), "{n}");
        }
        for t in ["soft", "", "3 designs failed", "Hz 4", "1.2.3"] {
            assert!(!is_numeric(t), "{t}");
        }
    }

    /// End to end: two real charts into a temporary folder, then the report beside them.
    #[test]
    fn sample_report_with_two_charts() {
        let dir = tempfile::tempdir().unwrap();
        let figures = dir.path().join("figures");
        let f: Vec<f64> = (0..300).map(|i| 0.5 * 1.013f64.powi(i)).collect();
        let tr = |fn_hz: f64| -> Vec<f64> {
            f.iter()
                .map(|&f| {
                    let (r, z) = (f / fn_hz, 0.25);
                    ((1.0 + (2.0 * z * r).powi(2)) / ((1.0 - r * r).powi(2) + (2.0 * z * r).powi(2))).sqrt()
                })
                .collect()
        };
        let line = plot::LineChart {
            title: "Seat transmissibility".into(),
            x_label: "frequency f (Hz)".into(),
            y_label: "transmissibility |T| (-)".into(),
            log_x: true,
            series: vec![
                plot::Series {
                    name: "soft".into(),
                    x: f.clone(),
                    y: tr(4.5),
                },
                plot::Series {
                    name: "firm".into(),
                    x: f.clone(),
                    y: tr(6.0),
                },
            ],
            ..plot::LineChart::default()
        };
        let tf = plot::line_chart(&figures.join("transmissibility"), &line).unwrap();
        let bars = plot::BarChart {
            title: "Sobol indices of SEAT".into(),
            y_label: "index (-)".into(),
            categories: vec!["density".into(), "thickness".into()],
            groups: vec![plot::BarGroup {
                name: "S1".into(),
                values: vec![0.6, 0.3],
                lo: vec![0.55, 0.25],
                hi: vec![0.65, 0.35],
            }],
            ..plot::BarChart::default()
        };
        let sobol = plot::bar_chart_with_errors(&figures.join("sobol"), &bars).unwrap();

        let mut r = Report::new("Sample cushion study");
        r.paragraph("Two cushions, one occupant.")
            .key_values("Run", &[("seed", "7"), ("designs", "2")])
            .table(
                "Peaks",
                &["design", "f_peak (Hz)", "|T|_peak"],
                &[vec!["soft", "4.31", "2.28"], vec!["firm", "5.86", "2.01"]],
            );
        r.figure("Transmissibility", &tf)
            .unwrap()
            .figure("Sensitivity", &sobol)
            .unwrap();
        let files = r.write(dir.path(), Path::new("figures")).unwrap();

        let html = fs::read_to_string(&files.html).unwrap();
        assert_eq!(html.matches("<svg role=\"img\"").count(), 2);
        assert!(html.contains("aria-label=\"Transmissibility\"") && html.contains("aria-label=\"Sensitivity\""));
        assert!(html.contains("<td class=\"num\">4.31</td>"));
        assert_no_network_references(&html);
        let md = fs::read_to_string(&files.markdown).unwrap();
        assert!(md.contains("![Transmissibility](figures/transmissibility.png)"));
        assert!(md.contains("![Sensitivity](figures/sobol.png)"));
        for link in ["transmissibility.png", "sobol.png"] {
            assert!(
                dir.path().join("figures").join(link).is_file(),
                "{link} exists where the Markdown points"
            );
        }
    }
}
