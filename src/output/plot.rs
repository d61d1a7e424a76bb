//! Figures for design reviews: line, stacked line, percentile band, histogram, scatter (single and
//! pairwise matrix), grouped bars with error bars, and heatmap charts.
//!
//! Every function takes plain data (numbers, names, axis labels; no seatopt types), writes the same
//! figure twice, as `<stem>.svg` (vector, for the HTML report and for editing) and `<stem>.png`
//! (raster, for slides and Markdown), and returns the two paths in that order. Each file is written
//! to a hidden temporary name in the destination folder and renamed into place, so a reader never sees
//! a half-written figure.
//!
//! Axes, ticks, grid, legend and colour bars are laid out here, on top of plotters' drawing
//! primitives, so that the geometry is known exactly: [`PlotFrame`] maps a data point to the pixel
//! it is drawn at, `px = left + (a(x) - a(lo)) / (a(hi) - a(lo)) · (right - left)` with `a = log10`
//! on a logarithmic axis and the identity otherwise (and likewise for y, counted from the bottom).
//! The same mapping draws the figure and checks it in the tests below.
//!
//! Values that cannot be drawn (NaN, ±inf, and values ≤ 0 on a logarithmic axis) are skipped: a
//! line is broken at them rather than joined across, and a note in the figure's lower right corner
//! says how many points are not shown. A chart with nothing to draw still gets its axes and a note
//! "no finite data to plot" instead of failing. Malformed input (mismatched lengths, zero bins,
//! ragged rows) is an error naming the offending value.
//!
//! Text is drawn with DejaVu Sans, embedded in the binary (`fonts/DejaVuSans.ttf`, Bitstream Vera
//! licence, see `fonts/LICENSE-DejaVu.txt`) and registered with plotters' `ab_glyph` renderer, so PNG
//! output needs no system font library. SVG text asks for `DejaVu Sans, Verdana, sans-serif`.
//! The PNG is drawn at 2× and averaged down, so its lines and edges are anti-aliased.
//!
//! Units: every size here is in pixels of the 1000 px wide canvas; data units are whatever the caller
//! states in the axis labels, e.g. `"frequency f (Hz)"`.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::backend::{BitMapBackend, DrawingBackend, SVGBackend};
use plotters::coord::Shift;
use plotters::drawing::{DrawingArea, DrawingAreaErrorKind, IntoDrawingArea};
use plotters::element::{Circle, PathElement, Polygon, Rectangle};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, FontDesc, FontFamily, FontStyle, FontTransform, RGBAColor, RGBColor, WHITE};
use thiserror::Error;

/// Canvas of the single-panel charts, in pixels (width, height).
pub const FIGURE_SIZE_PX: (u32, u32) = (1000, 600);
/// Canvas of [`stacked_line_chart`] and of scatter matrices with three or more objectives.
pub const TALL_FIGURE_SIZE_PX: (u32, u32) = (1000, 820);

/// The embedded TrueType font (DejaVu Sans 2.37, Bitstream Vera licence).
static FONT_TTF: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

// Font sizes, in plotters' size unit (the font's ascent-to-descent height in pixels).
const TITLE_FONT_PX: f64 = 26.0;
const AXIS_LABEL_FONT_PX: f64 = 19.0;
const TICK_FONT_PX: f64 = 16.0;
const LEGEND_FONT_PX: f64 = 16.0;
const MARKER_FONT_PX: f64 = 15.0;
const NOTE_FONT_PX: f64 = 14.0;
const EMPTY_FONT_PX: f64 = 20.0;

// Layout, in pixels.
const PAD_PX: i32 = 12;
const TITLE_BAND_PX: i32 = 52;
const TOP_PAD_PX: i32 = 10;
const RIGHT_PAD_PX: i32 = 30;
const TICK_LEN_PX: i32 = 6;
const PANEL_GAP_PX: i32 = 22;
const MATRIX_GAP_PX: i32 = 14;
const LEGEND_INSET_PX: i32 = 10;
const LEGEND_PAD_PX: i32 = 8;
const LEGEND_ROW_PX: i32 = 24;
const LEGEND_SWATCH_PX: i32 = 30;
const LINE_WIDTH_PX: u32 = 2;
const SCATTER_RADIUS_PX: i32 = 4;

/// The bitmap text renderer puts glyphs about this fraction of the font size higher than SVG viewers
/// do for the same anchor; PNG text is moved down by it so both files look alike.
const RASTER_TEXT_DROP: f64 = 0.11;
/// plotters writes SVG font sizes as size / 1.24 while the bitmap renderer scales the font's
/// ascent-to-descent height to the size, which for DejaVu Sans makes the em 2048/2384 of it. SVG
/// sizes are multiplied by the ratio (≈ 1.066) so that text is as large as in the PNG.
const SVG_TEXT_SCALE: f64 = 1.24 * 2048.0 / 2384.0;

/// Series colours: the Okabe–Ito palette (distinguishable with the common colour-vision
/// deficiencies) without its yellow, which is unreadable on white, plus two darker tones.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0x00, 0x72, 0xB2),
    RGBColor(0xD5, 0x5E, 0x00),
    RGBColor(0x00, 0x9E, 0x73),
    RGBColor(0xCC, 0x79, 0xA7),
    RGBColor(0xE6, 0x9F, 0x00),
    RGBColor(0x56, 0xB4, 0xE9),
    RGBColor(0x33, 0x33, 0x33),
    RGBColor(0x8C, 0x56, 0x4B),
];
const INK: RGBColor = RGBColor(0x22, 0x22, 0x22);
const AXIS_INK: RGBColor = RGBColor(0x40, 0x40, 0x40);
const GRID_MAJOR: RGBColor = RGBColor(0xD6, 0xD6, 0xD6);
const GRID_MINOR: RGBColor = RGBColor(0xEE, 0xEE, 0xEE);
const NOTE_INK: RGBColor = RGBColor(0x66, 0x66, 0x66);
const LEGEND_EDGE: RGBColor = RGBColor(0xB8, 0xB8, 0xB8);
const MISSING_CELL: RGBColor = RGBColor(0xE0, 0xE0, 0xE0);
const NO_COLOUR_POINT: RGBColor = RGBColor(0xA8, 0xA8, 0xA8);

/// Colour of the `index`-th series (cycles through the palette).
pub fn series_colour(index: usize) -> (u8, u8, u8) {
    let c = PALETTE[index % PALETTE.len()];
    (c.0, c.1, c.2)
}

fn palette(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// Why a figure could not be made.
#[derive(Debug, Error)]
pub enum PlotError {
    /// Two inputs that must pair up element by element have different lengths.
    #[error("{what} has {found} values, expected {expected} to match")]
    LengthMismatch {
        what: String,
        expected: usize,
        found: usize,
    },
    /// A histogram needs at least one bin.
    #[error("a histogram needs at least one bin, got bins = {0}")]
    InvalidBins(usize),
    /// A scatter matrix needs at least two objectives.
    #[error("a scatter matrix needs at least 2 objectives, got {0}")]
    TooFewDimensions(usize),
    /// The heatmap's x values must be finite, positive on a log axis, and strictly increasing.
    #[error("heatmap x[{index}] = {value} must be finite (> 0 on a log axis) and above the value before it")]
    NotIncreasing { index: usize, value: f64 },
    /// A requested colour range is unusable.
    #[error("colour range ({lo}, {hi}) must be finite with lo < hi")]
    InvalidRange { lo: f64, hi: f64 },
    /// The embedded font was rejected by the font renderer.
    #[error("the embedded DejaVu Sans font could not be registered with plotters")]
    Font,
    /// plotters failed while drawing or encoding a file.
    #[error("drawing {path}: {message}")]
    Draw { path: PathBuf, message: String },
    /// A file or folder could not be written.
    #[error("writing {path}: {source}")]
    Io { path: PathBuf, source: io::Error },
}

/// A drawing failure inside plotters, before the file it was meant for is known.
#[derive(Debug)]
struct DrawFail(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawFail {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawFail(e.to_string())
    }
}

fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok =
        *REGISTERED.get_or_init(|| plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_TTF).is_ok());
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

// ---------------------------------------------------------------------------------------------
// Public chart descriptions
// ---------------------------------------------------------------------------------------------

/// One named curve: `y[i]` drawn against `x[i]`, points joined in the given order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

/// An annotated point, e.g. a resonance peak: drawn as a ring with its label beside it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Marker {
    pub x: f64,
    pub y: f64,
    pub label: String,
}

/// A line chart. Labels should name the quantity and its unit, e.g. `"|M| (kg)"`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    pub markers: Vec<Marker>,
}

/// One group of a [`BandChart`]: a median curve and the band between `lo` and `hi` (e.g. the 5th
/// and 95th percentiles of a population), all on the same `x`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Band {
    pub name: String,
    pub x: Vec<f64>,
    pub median: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

/// Median lines with shaded bands, one colour per group.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BandChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    /// What the shaded band is, e.g. `"5th–95th percentile"`; shown in the legend.
    pub band_label: String,
    pub groups: Vec<Band>,
}

/// A continuous variable that colours scatter points, with its label for the colour bar.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ColourBy {
    pub label: String,
    pub values: Vec<f64>,
}

/// A single scatter plot, optionally coloured by a continuous variable.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScatterChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub colour_by: Option<ColourBy>,
}

/// Pairwise scatter of `k` objectives: `points[i][j]` is objective `j` of point `i`. Drawn as the
/// lower triangle of a (k−1)×(k−1) grid, k(k−1)/2 panels, axes shared along rows and columns.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScatterMatrix {
    pub title: String,
    /// One label per objective, with its unit.
    pub labels: Vec<String>,
    pub points: Vec<Vec<f64>>,
    pub colour_by: Option<ColourBy>,
}

/// One group of bars (e.g. first-order indices S1): one value per category, with optional error
/// bars from `lo[i]` to `hi[i]` (leave both empty for none; NaN skips a single error bar).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BarGroup {
    pub name: String,
    pub values: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

/// Grouped bars: for each category (e.g. an input parameter) one bar per group, side by side.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BarChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub categories: Vec<String>,
    pub groups: Vec<BarGroup>,
}

/// A matrix of values, rows = named items (e.g. inputs), columns = positions along x (e.g.
/// frequencies). Each cell spans from the midpoint to its neighbours (geometric midpoint on a log
/// axis). Non-finite cells are drawn grey.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Heatmap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    /// Column positions, strictly increasing.
    pub x: Vec<f64>,
    pub row_labels: Vec<String>,
    /// `values[row][column]`.
    pub values: Vec<Vec<f64>>,
    pub colour_label: String,
    /// Fixed colour scale (lo, hi), e.g. (0, 1) for Sobol indices; `None` uses the data range.
    pub value_range: Option<(f64, f64)>,
}

// ---------------------------------------------------------------------------------------------
// Geometry
// ---------------------------------------------------------------------------------------------

/// A rectangle in canvas pixels; `right` and `bottom` are the pixel coordinates of those edges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelRect {
    pub left: i32,
    pub top: i32,
    pub right: i32,
    pub bottom: i32,
}

impl PixelRect {
    /// `right - left`.
    pub fn width(&self) -> i32 {
        self.right - self.left
    }

    /// `bottom - top`.
    pub fn height(&self) -> i32 {
        self.bottom - self.top
    }

    fn intersects(&self, o: &PixelRect) -> bool {
        self.left <= o.right && o.left <= self.right && self.top <= o.bottom && o.top <= self.bottom
    }

    fn contains(&self, (x, y): (i32, i32)) -> bool {
        x >= self.left && x <= self.right && y >= self.top && y <= self.bottom
    }

    fn inflate(&self, d: i32) -> PixelRect {
        PixelRect {
            left: self.left - d,
            top: self.top - d,
            right: self.right + d,
            bottom: self.bottom + d,
        }
    }
}

/// One axis: its data range and whether it is logarithmic (then `0 < lo < hi`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl Axis {
    /// Whether `v` can be drawn on this axis.
    pub fn accepts(&self, v: f64) -> bool {
        accepts(self.log, v)
    }

    fn axis_value(self, v: f64) -> f64 {
        if self.log { v.log10() } else { v }
    }

    /// Position of `v` along the axis: 0 at `lo`, 1 at `hi`.
    pub fn fraction(&self, v: f64) -> f64 {
        let (a, b) = (self.axis_value(self.lo), self.axis_value(self.hi));
        (self.axis_value(v) - a) / (b - a)
    }
}

fn accepts(log: bool, v: f64) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

/// Where a panel's data are drawn: its plot area in canvas pixels and its two axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotFrame {
    pub area: PixelRect,
    pub x: Axis,
    pub y: Axis,
}

impl PlotFrame {
    /// Horizontal pixel coordinate of data value `x` (unrounded).
    pub fn x_px(&self, x: f64) -> f64 {
        f64::from(self.area.left) + self.x.fraction(x) * f64::from(self.area.width())
    }

    /// Vertical pixel coordinate of data value `y` (unrounded; pixels count downwards).
    pub fn y_px(&self, y: f64) -> f64 {
        f64::from(self.area.bottom) - self.y.fraction(y) * f64::from(self.area.height())
    }

    /// The pixel at which the data point (x, y) is drawn.
    pub fn to_px(&self, x: f64, y: f64) -> (i32, i32) {
        (round_px(self.x_px(x)), round_px(self.y_px(y)))
    }
}

fn round_px(v: f64) -> i32 {
    // Clamp far-off values so that integer conversion stays meaningful.
    v.clamp(-1.0e6, 1.0e6).round() as i32
}

/// Fits an axis to the drawable values, padded by fractions of the span on each side (in log10
/// space on a log axis). Without drawable values the axis is [0, 1] (or [1, 10] when logarithmic).
fn fit_axis(values: impl IntoIterator<Item = f64>, log: bool, pad_lo: f64, pad_hi: f64) -> Axis {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values.into_iter().filter(|v| accepts(log, *v)) {
        let a = if log { v.log10() } else { v };
        lo = lo.min(a);
        hi = hi.max(a);
    }
    if !lo.is_finite() {
        return if log {
            Axis { lo: 1.0, hi: 10.0, log }
        } else {
            Axis { lo: 0.0, hi: 1.0, log }
        };
    }
    if hi - lo <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        // A single value: open a span around it.
        let half = if log {
            0.5
        } else if lo == 0.0 {
            1.0
        } else {
            0.1 * lo.abs()
        };
        lo -= half;
        hi += half;
    } else {
        let span = hi - lo;
        lo -= pad_lo * span;
        hi += pad_hi * span;
    }
    if log {
        Axis {
            lo: 10f64.powf(lo),
            hi: 10f64.powf(hi),
            log,
        }
    } else {
        Axis { lo, hi, log }
    }
}

// ---------------------------------------------------------------------------------------------
// Ticks and number formatting
// ---------------------------------------------------------------------------------------------

/// Tick positions in data units: labelled major ticks (an empty label draws the grid line only)
/// and unlabelled minor grid lines.
#[derive(Clone, Debug, Default, PartialEq)]
struct Ticks {
    major: Vec<(f64, String)>,
    minor: Vec<f64>,
}

impl Ticks {
    fn max_label_width(&self) -> i32 {
        self.major
            .iter()
            .map(|(_, s)| text_width(s, TICK_FONT_PX))
            .max()
            .unwrap_or(0)
    }
}

fn tick_target(length_px: i32, spacing_px: i32) -> usize {
    (length_px / spacing_px).max(2) as usize
}

fn axis_ticks(axis: &Axis, target: usize) -> Ticks {
    if axis.log {
        log_ticks(axis.lo, axis.hi, target)
    } else {
        linear_ticks(axis.lo, axis.hi, target)
    }
}

/// A "nice" step (1, 2, 2.5 or 5 times a power of ten) giving the interval count nearest `target`.
fn nice_step(span: f64, target: usize) -> f64 {
    let target = target.max(1) as f64;
    let mag = 10f64.powf((span / target).log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .min_by(|a, b| ((span / a) - target).abs().total_cmp(&((span / b) - target).abs()))
        .unwrap_or(mag)
}

fn linear_ticks(lo: f64, hi: f64, target: usize) -> Ticks {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return Ticks::default();
    }
    let step = nice_step(span, target);
    let decimals = decimals_for_step(step);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let major = (first..=last)
        .map(|k| {
            let v = if k == 0 { 0.0 } else { k as f64 * step };
            (v, format_linear(v, step, decimals))
        })
        .collect();
    Ticks {
        major,
        minor: Vec::new(),
    }
}

/// Decimals needed to print multiples of `step` exactly (0.25 → 2, 5 → 0).
fn decimals_for_step(step: f64) -> usize {
    let mut d = 0;
    let mut s = step;
    while d < 12 && (s - s.round()).abs() > 1e-6 * s.abs().max(1.0) {
        s *= 10.0;
        d += 1;
    }
    d
}

fn format_linear(v: f64, step: f64, decimals: usize) -> String {
    if v != 0.0 && (v.abs() >= 1e7 || step < 1e-4) {
        return format_sci(v);
    }
    let s = format!("{v:.decimals$}");
    // "-0.0" reads as a different number from "0.0".
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

fn format_sci(v: f64) -> String {
    // Rust's shortest exponential form: 2.5e-5, 1e7.
    format!("{v:e}")
}

/// A value on a log axis: plain decimals between 1e-4 and 1e7, exponential outside.
fn format_log(v: f64) -> String {
    if !(1e-4..1e7).contains(&v.abs()) {
        return format_sci(v);
    }
    let decimals = (-(v.abs().log10() + 1e-9).floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

fn log_ticks(lo: f64, hi: f64, target: usize) -> Ticks {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Ticks::default();
    }
    let in_range = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let d0 = lo.log10().floor() as i32;
    let d1 = hi.log10().ceil() as i32;
    let mut candidates: Vec<(f64, u32)> = Vec::new(); // (value, mantissa 1..9)
    for d in d0..=d1 {
        for m in 1..=9u32 {
            let v = f64::from(m) * 10f64.powi(d);
            if in_range(v) {
                candidates.push((v, m));
            }
        }
    }
    let decades = candidates.iter().filter(|(_, m)| *m == 1).count();
    let span_decades = (hi / lo).log10();
    // Which mantissas get a label: decades over wide ranges, 1-2-5 over up to ~2.5 decades, and
    // every integer mantissa when even 1-2-5 would leave fewer than three labels.
    let labelled: &[u32] = if span_decades > 2.5 && decades >= 2 {
        &[1]
    } else if candidates.iter().filter(|(_, m)| matches!(m, 1 | 2 | 5)).count() >= 3 {
        &[1, 2, 5]
    } else {
        &[1, 2, 3, 4, 5, 6, 7, 8, 9]
    };
    let decades_only = labelled.len() == 1;
    // Thin decade labels over very wide ranges.
    let every = if decades_only {
        decades.div_ceil(target.max(2)).max(1)
    } else {
        1
    };
    let mut major = Vec::new();
    let mut minor = Vec::new();
    let mut decade_index = 0usize;
    for (v, m) in candidates {
        if labelled.contains(&m) {
            if decades_only {
                let label = if decade_index.is_multiple_of(every) {
                    format_log(v)
                } else {
                    String::new()
                };
                decade_index += 1;
                major.push((v, label));
            } else {
                major.push((v, format_log(v)));
            }
        } else {
            minor.push(v);
        }
    }
    Ticks { major, minor }
}

// ---------------------------------------------------------------------------------------------
// Text measurement
// ---------------------------------------------------------------------------------------------

/// The font family text is drawn with. The embedded font is registered under this name for the
/// PNG renderer; SVG viewers read it as a CSS font list, and Verdana has nearly the same metrics as
/// DejaVu Sans (both descend from the same design brief), so text keeps the width it was laid out for.
const FONT_FAMILY: &str = "DejaVu Sans, Verdana, sans-serif";

fn font(size: f64) -> FontDesc<'static> {
    FontDesc::new(FontFamily::Name(FONT_FAMILY), size, FontStyle::Normal)
}

/// Width in pixels of `text` at font size `size`, as the bitmap renderer lays it out.
fn text_width(text: &str, size: f64) -> i32 {
    if text.is_empty() {
        return 0;
    }
    match font(size).box_size(text) {
        Ok((w, _)) => w as i32,
        // Only reachable if the font is not registered; an average glyph is ~0.55 em wide.
        Err(_) => (text.chars().count() as f64 * size * 0.55) as i32,
    }
}

/// Font size no larger than `size` at which `text` fits in `max_width_px`.
fn fit_font(text: &str, size: f64, max_width_px: i32) -> f64 {
    let w = text_width(text, size);
    if w <= max_width_px || w == 0 {
        size
    } else {
        (size * f64::from(max_width_px) / f64::from(w)).max(10.0)
    }
}

/// `text`, cut at the end with "…" if wider than `max_width_px` at font size `size`.
fn ellipsize(text: &str, size: f64, max_width_px: i32) -> String {
    if text_width(text, size) <= max_width_px {
        return text.to_string();
    }
    let mut cut: String = text.to_string();
    while !cut.is_empty() && text_width(&format!("{cut}…"), size) > max_width_px {
        cut.pop();
    }
    format!("{}…", cut.trim_end())
}

// ---------------------------------------------------------------------------------------------
// Canvas: plotters drawing area with the few primitives used here
// ---------------------------------------------------------------------------------------------

/// A plotters drawing area with the few primitives used here. Coordinates are canvas pixels of
/// the figure's nominal size; `scale` > 1 draws everything that many times larger (the raster
/// output is drawn at 2× and averaged down, which anti-aliases lines and edges).
struct Canvas<'a, DB: DrawingBackend> {
    area: &'a DrawingArea<DB, Shift>,
    scale: i32,
    /// Multiplier of font sizes and downward shift of text (fraction of the font size) that make
    /// this backend's text match the layout.
    text_scale: f64,
    text_drop: f64,
}

#[derive(Clone, Copy)]
struct Anchor(HPos, VPos);

impl<DB: DrawingBackend> Canvas<'_, DB> {
    /// Centre of pixel `p` on the backend.
    fn centre(&self, p: (i32, i32)) -> (i32, i32) {
        let s = self.scale;
        (p.0 * s + s / 2, p.1 * s + s / 2)
    }

    /// Upper-left corner of pixel `p` on the backend.
    fn corner(&self, p: (i32, i32)) -> (i32, i32) {
        (p.0 * self.scale, p.1 * self.scale)
    }

    fn polyline(&self, points: &[(i32, i32)], colour: RGBColor, width: u32) -> Result<(), DrawFail> {
        if points.len() >= 2 {
            let pts: Vec<(i32, i32)> = points.iter().map(|&p| self.centre(p)).collect();
            self.area
                .draw(&PathElement::new(pts, colour.stroke_width(width * self.scale as u32)))?;
        }
        Ok(())
    }

    /// A 1 px line; horizontal and vertical ones cover whole pixels, inclusive of both ends.
    fn line(&self, a: (i32, i32), b: (i32, i32), colour: RGBColor) -> Result<(), DrawFail> {
        if self.scale > 1 && (a.0 == b.0 || a.1 == b.1) {
            let r = PixelRect {
                left: a.0.min(b.0),
                top: a.1.min(b.1),
                right: a.0.max(b.0) + 1,
                bottom: a.1.max(b.1) + 1,
            };
            return self.fill_rect(r, colour.mix(1.0));
        }
        self.polyline(&[a, b], colour, 1)
    }

    fn polygon(&self, points: &[(i32, i32)], colour: RGBAColor) -> Result<(), DrawFail> {
        if points.len() >= 3 {
            let pts: Vec<(i32, i32)> = points.iter().map(|&p| self.centre(p)).collect();
            self.area.draw(&Polygon::new(pts, colour.filled()))?;
        }
        Ok(())
    }

    /// Fills the pixels `left..right` × `top..bottom` (right and bottom edges exclusive).
    fn fill_rect(&self, r: PixelRect, colour: RGBAColor) -> Result<(), DrawFail> {
        let (a, b) = (self.corner((r.left, r.top)), self.corner((r.right, r.bottom)));
        self.area.draw(&Rectangle::new([a, b], colour.filled()))?;
        Ok(())
    }

    /// A 1 px outline through the pixels of the rectangle's four edges.
    fn stroke_rect(&self, r: PixelRect, colour: RGBColor) -> Result<(), DrawFail> {
        if self.scale == 1 {
            self.area.draw(&Rectangle::new(
                [(r.left, r.top), (r.right, r.bottom)],
                colour.stroke_width(1),
            ))?;
            return Ok(());
        }
        self.line((r.left, r.top), (r.right, r.top), colour)?;
        self.line((r.left, r.bottom), (r.right, r.bottom), colour)?;
        self.line((r.left, r.top), (r.left, r.bottom), colour)?;
        self.line((r.right, r.top), (r.right, r.bottom), colour)
    }

    fn disc(&self, c: (i32, i32), radius: i32, fill: RGBAColor, edge: Option<RGBAColor>) -> Result<(), DrawFail> {
        let (c, radius) = (self.centre(c), radius * self.scale);
        self.area.draw(&Circle::new(c, radius, fill.filled()))?;
        if let Some(edge) = edge {
            self.area
                .draw(&Circle::new(c, radius, edge.stroke_width(self.scale as u32)))?;
        }
        Ok(())
    }

    /// Draws `text` anchored at `pos`; `vertical` turns it to read bottom to top.
    fn text(
        &self,
        text: &str,
        pos: (i32, i32),
        size: f64,
        colour: RGBColor,
        anchor: Anchor,
        vertical: bool,
    ) -> Result<(), DrawFail> {
        if text.is_empty() {
            return Ok(());
        }
        let size = size * f64::from(self.scale);
        let mut f = font(size * self.text_scale);
        if vertical {
            f = f.transform(FontTransform::Rotate270);
        }
        let style = f.color(&colour).pos(Pos::new(anchor.0, anchor.1));
        let drop = (size * self.text_drop).round() as i32;
        let pos = self.corner(pos);
        let pos = if vertical {
            (pos.0 + drop, pos.1)
        } else {
            (pos.0, pos.1 + drop)
        };
        self.area.draw_text(text, &style, pos)?;
        Ok(())
    }
}

/// A figure that can be drawn on any plotters backend.
trait Figure {
    fn size_px(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>) -> Result<(), DrawFail>;
}

fn render_svg<F: Figure>(fig: &F) -> Result<String, DrawFail> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, fig.size_px()).into_drawing_area();
        root.fill(&WHITE)?;
        fig.draw(&Canvas {
            area: &root,
            scale: 1,
            text_scale: SVG_TEXT_SCALE,
            text_drop: 0.0,
        })?;
        root.present()?;
    }
    Ok(out)
}

/// Supersampling factor of the raster output; [`halve`] brings it back to size.
const RASTER_SCALE: u32 = 2;
const _: () = assert!(RASTER_SCALE == 2, "halve() averages 2×2 blocks");

/// Renders into an RGB buffer of the figure's size (3 bytes a pixel, rows top to bottom): drawn
/// at [`RASTER_SCALE`]× and box-filtered down. These are exactly the pixels the PNG file holds.
fn render_rgb<F: Figure>(fig: &F) -> Result<Vec<u8>, DrawFail> {
    let (w, h) = fig.size_px();
    let s = RASTER_SCALE;
    // Starts white, like the SVG's background.
    let mut big = vec![255u8; (w * s * h * s * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut big, (w * s, h * s)).into_drawing_area();
        fig.draw(&Canvas {
            area: &root,
            scale: s as i32,
            text_scale: 1.0,
            text_drop: RASTER_TEXT_DROP,
        })?;
        root.present()?;
    }
    Ok(halve(&big, w as usize, h as usize))
}

/// Averages each 2×2 block of an RGB image of (2w)×(2h) pixels into one pixel of a w×h image.
fn halve(big: &[u8], w: usize, h: usize) -> Vec<u8> {
    let row = 2 * w * 3;
    let mut out = Vec::with_capacity(w * h * 3);
    for pair in big.chunks_exact(2 * row).take(h) {
        let (r0, r1) = pair.split_at(row);
        for (a, b) in r0.chunks_exact(6).zip(r1.chunks_exact(6)) {
            // Most blocks are one flat colour (background, fills): copy it.
            if a == b && a[..3] == a[3..] {
                out.extend_from_slice(&a[..3]);
                continue;
            }
            for ch in 0..3 {
                let sum = u16::from(a[ch]) + u16::from(a[3 + ch]) + u16::from(b[ch]) + u16::from(b[3 + ch]);
                out.push(((sum + 2) / 4) as u8);
            }
        }
    }
    out
}

fn render_png_file<F: Figure>(fig: &F, path: &Path) -> Result<(), DrawFail> {
    let pixels = render_rgb(fig)?;
    let mut backend = BitMapBackend::new(path, fig.size_px());
    backend
        .blit_bitmap((0, 0), fig.size_px(), &pixels)
        .map_err(|e| DrawFail(e.to_string()))?;
    backend.present().map_err(|e| DrawFail(e.to_string()))?;
    Ok(())
}

fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// A hidden sibling of `path` ending in `.<ext>` (plotters picks the image format by extension).
fn temp_sibling(path: &Path, ext: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.partial-{}.{ext}", std::process::id()))
}

fn write_figure<F: Figure>(stem: &Path, fig: &F) -> Result<Vec<PathBuf>, PlotError> {
    let svg_path = with_suffix(stem, "svg");
    let png_path = with_suffix(stem, "png");
    if let Some(dir) = stem.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(|source| PlotError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }

    let svg = render_svg(fig).map_err(|e| PlotError::Draw {
        path: svg_path.clone(),
        message: e.0,
    })?;
    let tmp = temp_sibling(&svg_path, "svg");
    fs::write(&tmp, svg.as_bytes()).map_err(|source| PlotError::Io {
        path: tmp.clone(),
        source,
    })?;
    fs::rename(&tmp, &svg_path).map_err(|source| PlotError::Io {
        path: svg_path.clone(),
        source,
    })?;

    let tmp = temp_sibling(&png_path, "png");
    if let Err(e) = render_png_file(fig, &tmp) {
        let _ = fs::remove_file(&tmp);
        return Err(PlotError::Draw {
            path: png_path,
            message: e.0,
        });
    }
    fs::rename(&tmp, &png_path).map_err(|source| PlotError::Io {
        path: png_path.clone(),
        source,
    })?;
    Ok(vec![svg_path, png_path])
}

// ---------------------------------------------------------------------------------------------
// Shared panel decoration: grid, frame, ticks, axis labels, legend, notes
// ---------------------------------------------------------------------------------------------

/// What is drawn around a panel's plot area.
#[derive(Clone, Debug, Default)]
struct Decor {
    x_ticks: Ticks,
    y_ticks: Ticks,
    x_tick_labels: bool,
    y_tick_labels: bool,
    /// Axis label text and the pixel row of its top edge.
    x_label: Option<(String, i32)>,
    /// Axis label text and the pixel column of its centre (the text reads bottom to top).
    y_label: Option<(String, i32)>,
    vertical_grid: bool,
    horizontal_grid: bool,
}

/// Space needed left of a plot area: axis label, tick labels `tick_label_w` wide, tick marks.
fn left_margin(tick_label_w: i32, has_label: bool) -> i32 {
    let label = if has_label { AXIS_LABEL_FONT_PX as i32 + 10 } else { 0 };
    PAD_PX + label + tick_label_w + 8 + TICK_LEN_PX
}

/// Centre column of the rotated y-axis label (flush with the figure's left padding).
fn y_label_centre_x() -> i32 {
    PAD_PX + AXIS_LABEL_FONT_PX as i32 / 2
}

/// Space needed below a plot area: tick marks, tick labels, axis label.
fn bottom_margin(has_tick_labels: bool, has_label: bool) -> i32 {
    let ticks = if has_tick_labels { 4 + TICK_FONT_PX as i32 } else { 0 };
    let label = if has_label { 8 + AXIS_LABEL_FONT_PX as i32 } else { 0 };
    TICK_LEN_PX + ticks + label + PAD_PX
}

fn x_label_top(plot_bottom: i32, has_tick_labels: bool) -> i32 {
    plot_bottom
        + TICK_LEN_PX
        + if has_tick_labels {
            4 + TICK_FONT_PX as i32 + 8
        } else {
            6
        }
}

fn draw_grid<DB: DrawingBackend>(c: &Canvas<'_, DB>, f: &PlotFrame, d: &Decor) -> Result<(), DrawFail> {
    let a = f.area;
    let inside_x = |px: i32| px > a.left && px < a.right;
    let inside_y = |py: i32| py > a.top && py < a.bottom;
    if d.vertical_grid {
        for &v in &d.x_ticks.minor {
            let px = round_px(f.x_px(v));
            if inside_x(px) {
                c.line((px, a.top), (px, a.bottom), GRID_MINOR)?;
            }
        }
    }
    if d.horizontal_grid {
        for &v in &d.y_ticks.minor {
            let py = round_px(f.y_px(v));
            if inside_y(py) {
                c.line((a.left, py), (a.right, py), GRID_MINOR)?;
            }
        }
    }
    if d.vertical_grid {
        for (v, _) in &d.x_ticks.major {
            let px = round_px(f.x_px(*v));
            if inside_x(px) {
                c.line((px, a.top), (px, a.bottom), GRID_MAJOR)?;
            }
        }
    }
    if d.horizontal_grid {
        for (v, _) in &d.y_ticks.major {
            let py = round_px(f.y_px(*v));
            if inside_y(py) {
                c.line((a.left, py), (a.right, py), GRID_MAJOR)?;
            }
        }
    }
    Ok(())
}

fn draw_axes<DB: DrawingBackend>(c: &Canvas<'_, DB>, f: &PlotFrame, d: &Decor) -> Result<(), DrawFail> {
    let a = f.area;
    c.stroke_rect(a, AXIS_INK)?;
    for (v, label) in &d.x_ticks.major {
        let px = round_px(f.x_px(*v));
        if px < a.left - 1 || px > a.right + 1 {
            continue;
        }
        c.line((px, a.bottom), (px, a.bottom + TICK_LEN_PX), AXIS_INK)?;
        if d.x_tick_labels {
            let pos = (px, a.bottom + TICK_LEN_PX + 4);
            c.text(label, pos, TICK_FONT_PX, INK, Anchor(HPos::Center, VPos::Top), false)?;
        }
    }
    for (v, label) in &d.y_ticks.major {
        let py = round_px(f.y_px(*v));
        if py < a.top - 1 || py > a.bottom + 1 {
            continue;
        }
        c.line((a.left - TICK_LEN_PX, py), (a.left, py), AXIS_INK)?;
        if d.y_tick_labels {
            let pos = (a.left - TICK_LEN_PX - 6, py);
            c.text(label, pos, TICK_FONT_PX, INK, Anchor(HPos::Right, VPos::Center), false)?;
        }
    }
    if let Some((label, top)) = &d.x_label {
        let pos = ((a.left + a.right) / 2, *top);
        let size = fit_font(label, AXIS_LABEL_FONT_PX, a.width());
        c.text(label, pos, size, INK, Anchor(HPos::Center, VPos::Top), false)?;
    }
    if let Some((label, x)) = &d.y_label {
        let pos = (*x, (a.top + a.bottom) / 2);
        let size = fit_font(label, AXIS_LABEL_FONT_PX, a.height());
        c.text(label, pos, size, INK, Anchor(HPos::Center, VPos::Center), true)?;
    }
    Ok(())
}

fn draw_title<DB: DrawingBackend>(c: &Canvas<'_, DB>, title: &str, width_px: i32) -> Result<(), DrawFail> {
    let size = fit_font(title, TITLE_FONT_PX, width_px - 2 * PAD_PX);
    c.text(
        title,
        (width_px / 2, TITLE_BAND_PX / 2 + 2),
        size,
        INK,
        Anchor(HPos::Center, VPos::Center),
        false,
    )
}

fn draw_note<DB: DrawingBackend>(c: &Canvas<'_, DB>, note: &str, size_px: (u32, u32)) -> Result<(), DrawFail> {
    let pos = (size_px.0 as i32 - PAD_PX, size_px.1 as i32 - 6);
    c.text(
        note,
        pos,
        NOTE_FONT_PX,
        NOTE_INK,
        Anchor(HPos::Right, VPos::Bottom),
        false,
    )
}

fn note_band_px(note: &Option<String>) -> i32 {
    if note.is_some() { NOTE_FONT_PX as i32 + 6 } else { 0 }
}

fn draw_empty_note<DB: DrawingBackend>(c: &Canvas<'_, DB>, area: PixelRect) -> Result<(), DrawFail> {
    const NOTE: &str = "no finite data to plot";
    let (cx, cy) = ((area.left + area.right) / 2, (area.top + area.bottom) / 2);
    let half_w = text_width(NOTE, EMPTY_FONT_PX) / 2 + 10;
    let half_h = EMPTY_FONT_PX as i32 / 2 + 6;
    let backdrop = PixelRect {
        left: cx - half_w,
        top: cy - half_h,
        right: cx + half_w,
        bottom: cy + half_h,
    };
    c.fill_rect(backdrop, WHITE.mix(1.0))?;
    c.text(
        NOTE,
        (cx, cy),
        EMPTY_FONT_PX,
        NOTE_INK,
        Anchor(HPos::Center, VPos::Center),
        false,
    )
}

fn skipped_note(skipped: usize, total: usize, any_log: bool) -> Option<String> {
    (skipped > 0).then(|| {
        let why = if any_log {
            "non-finite, or ≤ 0 on a log axis"
        } else {
            "non-finite"
        };
        format!("{skipped} of {total} points not shown ({why})")
    })
}

#[derive(Clone, Debug)]
enum Swatch {
    Line(RGBColor),
    /// A line over a shaded patch.
    Band(RGBColor),
    /// A filled patch with an edge.
    Patch {
        fill: RGBAColor,
        edge: RGBColor,
    },
}

#[derive(Clone, Debug)]
struct LegendEntry {
    label: String,
    swatch: Swatch,
}

/// Longest legend text, in pixels; longer labels are cut with "…".
const LEGEND_TEXT_MAX_PX: i32 = 380;
/// Longest category or row label, in pixels.
const CATEGORY_LABEL_MAX_PX: i32 = 200;
const ROW_LABEL_MAX_PX: i32 = 260;

impl LegendEntry {
    fn new(label: &str, swatch: Swatch) -> Self {
        LegendEntry {
            label: ellipsize(label, LEGEND_FONT_PX, LEGEND_TEXT_MAX_PX),
            swatch,
        }
    }
}

fn legend_size(entries: &[LegendEntry]) -> (i32, i32) {
    let text_w = entries
        .iter()
        .map(|e| text_width(&e.label, LEGEND_FONT_PX))
        .max()
        .unwrap_or(0);
    let w = 2 * LEGEND_PAD_PX + LEGEND_SWATCH_PX + 8 + text_w;
    let h = 2 * LEGEND_PAD_PX + LEGEND_ROW_PX * entries.len() as i32 - 4;
    (w, h)
}

/// What the legend must not cover: pixels of drawn lines and points, and rectangles of filled areas.
#[derive(Default)]
struct Obstacles {
    points: Vec<(i32, i32)>,
    rects: Vec<PixelRect>,
}

impl Obstacles {
    /// Adds a drawn polyline, sampled every 2 px along each segment.
    fn add_polyline(&mut self, pts: &[(i32, i32)]) {
        if let [only] = pts {
            self.points.push(*only);
        }
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 2).max(1);
            for i in 0..=n {
                let t = f64::from(i) / f64::from(n);
                let x = f64::from(a.0) + t * f64::from(b.0 - a.0);
                let y = f64::from(a.1) + t * f64::from(b.1 - a.1);
                self.points.push((x.round() as i32, y.round() as i32));
            }
        }
    }

    fn hits(&self, r: &PixelRect) -> bool {
        let r = r.inflate(4);
        self.points.iter().any(|p| r.contains(*p)) || self.rects.iter().any(|o| o.intersects(&r))
    }
}

/// The first free spot for a legend of `size` inside `area`: corners first, then edge middles.
/// `None` when every spot would cover data.
fn place_legend(area: PixelRect, size: (i32, i32), obstacles: &Obstacles) -> Option<PixelRect> {
    let (w, h) = size;
    let i = LEGEND_INSET_PX;
    if w + 2 * i > area.width() || h + 2 * i > area.height() {
        return None;
    }
    let (l, r) = (area.left + i, area.right - i - w);
    let (t, b) = (area.top + i, area.bottom - i - h);
    let (cx, cy) = ((area.left + area.right - w) / 2, (area.top + area.bottom - h) / 2);
    let candidates = [(r, t), (l, t), (r, b), (l, b), (cx, t), (cx, b), (r, cy), (l, cy)];
    candidates
        .iter()
        .map(|&(x, y)| PixelRect {
            left: x,
            top: y,
            right: x + w,
            bottom: y + h,
        })
        .find(|rect| !obstacles.hits(rect))
}

fn draw_legend<DB: DrawingBackend>(c: &Canvas<'_, DB>, at: PixelRect, entries: &[LegendEntry]) -> Result<(), DrawFail> {
    c.fill_rect(at, WHITE.mix(0.92))?;
    c.stroke_rect(at, LEGEND_EDGE)?;
    for (i, e) in entries.iter().enumerate() {
        let cy = at.top + LEGEND_PAD_PX + LEGEND_ROW_PX * i as i32 + (LEGEND_ROW_PX - 4) / 2;
        let sx0 = at.left + LEGEND_PAD_PX;
        let sx1 = sx0 + LEGEND_SWATCH_PX;
        let patch = PixelRect {
            left: sx0,
            top: cy - 7,
            right: sx1,
            bottom: cy + 7,
        };
        match &e.swatch {
            Swatch::Line(col) => c.polyline(&[(sx0, cy), (sx1, cy)], *col, LINE_WIDTH_PX + 1)?,
            Swatch::Band(col) => {
                c.fill_rect(patch, col.mix(0.22))?;
                c.polyline(&[(sx0, cy), (sx1, cy)], *col, LINE_WIDTH_PX)?;
            }
            Swatch::Patch { fill, edge } => {
                c.fill_rect(patch, *fill)?;
                c.stroke_rect(patch, *edge)?;
            }
        }
        let pos = (sx1 + 8, cy);
        c.text(
            &e.label,
            pos,
            LEGEND_FONT_PX,
            INK,
            Anchor(HPos::Left, VPos::Center),
            false,
        )?;
    }
    Ok(())
}

/// Picks legend rectangles for panels whose legends are `sizes` (None: no legend). Tries inside
/// each plot area first; if any legend would cover data, narrows every plot area by `reserve_px`
/// (via `narrow`) and puts the homeless legends in the freed column at the right.
fn resolve_legends(
    frames: &mut [PlotFrame],
    sizes: &[Option<(i32, i32)>],
    obstacles: &dyn Fn(usize, &PlotFrame) -> Obstacles,
) -> Vec<Option<PixelRect>> {
    let try_inside = |frames: &[PlotFrame]| -> Vec<Option<Option<PixelRect>>> {
        frames
            .iter()
            .enumerate()
            .map(|(i, f)| sizes[i].map(|s| place_legend(f.area, s, &obstacles(i, f))))
            .collect()
    };
    let first = try_inside(frames);
    if first.iter().all(|p| !matches!(p, Some(None))) {
        return first.into_iter().map(|p| p.flatten()).collect();
    }
    let reserve = sizes.iter().flatten().map(|s| s.0).max().unwrap_or(0) + 2 * LEGEND_INSET_PX;
    for f in frames.iter_mut() {
        f.area.right -= reserve;
    }
    let second = try_inside(frames);
    second
        .into_iter()
        .enumerate()
        .map(|(i, p)| match p {
            None => None,
            Some(Some(inside)) => Some(inside),
            Some(None) => {
                let (w, h) = sizes[i].unwrap_or((0, 0));
                let left = frames[i].area.right + LEGEND_INSET_PX + 4;
                let top = frames[i].area.top;
                Some(PixelRect {
                    left,
                    top,
                    right: left + w,
                    bottom: top + h,
                })
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// XY panels: lines, bands, histogram steps, markers
// ---------------------------------------------------------------------------------------------

/// Runs of consecutive drawable (x, y) points; a line is broken between runs.
type XyRuns = Vec<Vec<(f64, f64)>>;
/// Runs of consecutive drawable (x, lo, hi) band points.
type BandRuns = Vec<Vec<(f64, f64, f64)>>;
/// Per category: the bar value and its error bar (lo, hi), if any.
type BarValues = Vec<(f64, Option<(f64, f64)>)>;

#[derive(Clone, Debug, Default)]
struct XyContent {
    log_x: bool,
    log_y: bool,
    /// Per series: its colour and its runs of drawable (x, y) points.
    lines: Vec<(RGBColor, XyRuns)>,
    /// Per band: its colour and runs of drawable (x, lo, hi).
    bands: Vec<(RGBColor, BandRuns)>,
    /// Per histogram group: its colour, bin edges and counts.
    steps: Vec<(RGBColor, Vec<f64>, Vec<f64>)>,
    markers: Vec<(f64, f64, String)>,
    legend: Vec<LegendEntry>,
    skipped: usize,
    total: usize,
}

impl XyContent {
    fn x_values(&self) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::new();
        v.extend(
            self.lines
                .iter()
                .flat_map(|(_, runs)| runs.iter().flatten().map(|p| p.0)),
        );
        v.extend(
            self.bands
                .iter()
                .flat_map(|(_, runs)| runs.iter().flatten().map(|p| p.0)),
        );
        v.extend(self.steps.iter().flat_map(|(_, edges, _)| edges.iter().copied()));
        v.extend(self.markers.iter().map(|m| m.0));
        v
    }

    fn y_values(&self) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::new();
        v.extend(
            self.lines
                .iter()
                .flat_map(|(_, runs)| runs.iter().flatten().map(|p| p.1)),
        );
        v.extend(
            self.bands
                .iter()
                .flat_map(|(_, runs)| runs.iter().flatten().flat_map(|p| [p.1, p.2])),
        );
        for (_, _, counts) in &self.steps {
            v.push(0.0);
            v.extend(counts.iter().copied());
        }
        v.extend(self.markers.iter().map(|m| m.1));
        v
    }

    fn is_empty(&self) -> bool {
        self.lines.iter().all(|(_, r)| r.is_empty())
            && self.bands.iter().all(|(_, r)| r.is_empty())
            && self.steps.is_empty()
            && self.markers.is_empty()
    }

    fn y_axis(&self) -> Axis {
        let top_pad = if self.markers.is_empty() { 0.05 } else { 0.14 };
        let bottom_pad = if self.steps.is_empty() { 0.05 } else { 0.0 };
        fit_axis(
            self.y_values(),
            self.log_y,
            bottom_pad,
            if self.steps.is_empty() { top_pad } else { 0.08 },
        )
    }
}

/// Splits paired sequences into runs of consecutive drawable points.
fn runs<T: Copy>(items: impl Iterator<Item = Option<T>>) -> (Vec<Vec<T>>, usize) {
    let mut out: Vec<Vec<T>> = Vec::new();
    let mut current: Vec<T> = Vec::new();
    let mut skipped = 0;
    for item in items {
        match item {
            Some(p) => current.push(p),
            None => {
                skipped += 1;
                if !current.is_empty() {
                    out.push(std::mem::take(&mut current));
                }
            }
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    (out, skipped)
}

/// Maps a run to pixels, dropping consecutive duplicates.
fn run_px(f: &PlotFrame, run: &[(f64, f64)]) -> Vec<(i32, i32)> {
    let mut out: Vec<(i32, i32)> = Vec::with_capacity(run.len());
    for &(x, y) in run {
        let p = f.to_px(x, y);
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    out
}

fn band_polygon_px(f: &PlotFrame, run: &[(f64, f64, f64)]) -> Vec<(i32, i32)> {
    let upper = run.iter().map(|&(x, _, hi)| f.to_px(x, hi));
    let lower = run.iter().rev().map(|&(x, lo, _)| f.to_px(x, lo));
    upper.chain(lower).collect()
}

fn step_outline_px(f: &PlotFrame, edges: &[f64], counts: &[f64]) -> Vec<(i32, i32)> {
    let mut pts = Vec::with_capacity(2 * counts.len() + 2);
    pts.push(f.to_px(edges[0], 0.0));
    for (i, &n) in counts.iter().enumerate() {
        pts.push(f.to_px(edges[i], n));
        pts.push(f.to_px(edges[i + 1], n));
    }
    pts.push(f.to_px(edges[counts.len()], 0.0));
    pts
}

/// Text box of a marker label: right of and above the marker, flipped to stay inside the plot.
fn marker_label_box(area: PixelRect, (px, py): (i32, i32), label: &str) -> PixelRect {
    let w = text_width(label, MARKER_FONT_PX);
    let h = MARKER_FONT_PX as i32;
    let mut left = px + 9;
    if left + w > area.right - 4 {
        left = px - 9 - w;
    }
    let mut top = py - 8 - h;
    if top < area.top + 3 {
        top = py + 8;
    }
    PixelRect {
        left,
        top,
        right: left + w,
        bottom: top + h,
    }
}

fn xy_obstacles(content: &XyContent, f: &PlotFrame) -> Obstacles {
    let mut o = Obstacles::default();
    for (_, runs) in &content.lines {
        for run in runs {
            o.add_polyline(&run_px(f, run));
        }
    }
    for (_, runs) in &content.bands {
        for run in runs {
            // Sample the band as vertical strokes every couple of pixels.
            for w in run.windows(2) {
                let (a, b) = (w[0], w[1]);
                let (xa, xb) = (f.x_px(a.0), f.x_px(b.0));
                let n = ((xb - xa).abs() / 2.0).ceil().max(1.0) as i32;
                for i in 0..=n {
                    let t = f64::from(i) / f64::from(n);
                    let x = round_px(xa + t * (xb - xa));
                    let top = round_px(f.y_px(a.2) + t * (f.y_px(b.2) - f.y_px(a.2)));
                    let bottom = round_px(f.y_px(a.1) + t * (f.y_px(b.1) - f.y_px(a.1)));
                    o.rects.push(PixelRect {
                        left: x,
                        top: top.min(bottom),
                        right: x,
                        bottom: top.max(bottom),
                    });
                }
            }
            if let [only] = run.as_slice() {
                let (x, top) = f.to_px(only.0, only.2);
                let (_, bottom) = f.to_px(only.0, only.1);
                o.rects.push(PixelRect {
                    left: x,
                    top,
                    right: x,
                    bottom,
                });
            }
        }
    }
    for (_, edges, counts) in &content.steps {
        for (i, &n) in counts.iter().enumerate() {
            if n > 0.0 {
                let (l, t) = f.to_px(edges[i], n);
                let (r, b) = f.to_px(edges[i + 1], 0.0);
                o.rects.push(PixelRect {
                    left: l,
                    top: t,
                    right: r,
                    bottom: b,
                });
            }
        }
    }
    for (x, y, label) in &content.markers {
        let p = f.to_px(*x, *y);
        o.rects.push(PixelRect {
            left: p.0 - 6,
            top: p.1 - 6,
            right: p.0 + 6,
            bottom: p.1 + 6,
        });
        o.rects.push(marker_label_box(f.area, p, label));
    }
    o
}

struct XyPanel {
    frame: PlotFrame,
    decor: Decor,
    content: XyContent,
    legend: Option<PixelRect>,
}

struct XyFigure {
    size: (u32, u32),
    title: String,
    panels: Vec<XyPanel>,
    note: Option<String>,
}

struct XyPart {
    content: XyContent,
    x_label: String,
    y_label: String,
}

/// Lays out one or more XY panels stacked vertically, sharing one x axis (taken from all panels'
/// data; logarithmic if the first panel's is).
fn layout_xy(size: (u32, u32), title: &str, parts: Vec<XyPart>) -> XyFigure {
    let (w, h) = (size.0 as i32, size.1 as i32);
    let n = parts.len().max(1) as i32;
    let log_x = parts.first().is_some_and(|p| p.content.log_x);
    let x_axis = fit_axis(parts.iter().flat_map(|p| p.content.x_values()), log_x, 0.0, 0.0);

    let skipped: usize = parts.iter().map(|p| p.content.skipped).sum();
    let total: usize = parts.iter().map(|p| p.content.total).sum();
    let any_log = log_x || parts.iter().any(|p| p.content.log_y);
    let note = skipped_note(skipped, total, any_log);

    let x_label = parts.last().map(|p| p.x_label.clone()).unwrap_or_default();
    let bottom = bottom_margin(true, !x_label.is_empty()) + note_band_px(&note);
    let plot_h = (h - TITLE_BAND_PX - TOP_PAD_PX - bottom - (n - 1) * PANEL_GAP_PX) / n;
    let x_ticks = axis_ticks(&x_axis, tick_target(w - 200, 100));

    let y_axes: Vec<Axis> = parts.iter().map(|p| p.content.y_axis()).collect();
    let y_ticks: Vec<Ticks> = y_axes.iter().map(|a| axis_ticks(a, tick_target(plot_h, 60))).collect();
    let left = parts
        .iter()
        .zip(&y_ticks)
        .map(|(p, t)| left_margin(t.max_label_width(), !p.y_label.is_empty()))
        .max()
        .unwrap_or(PAD_PX);

    let mut frames: Vec<PlotFrame> = (0..parts.len())
        .map(|i| {
            let top = TITLE_BAND_PX + TOP_PAD_PX + i as i32 * (plot_h + PANEL_GAP_PX);
            let area = PixelRect {
                left,
                top,
                right: w - RIGHT_PAD_PX,
                bottom: top + plot_h,
            };
            PlotFrame {
                area,
                x: x_axis,
                y: y_axes[i],
            }
        })
        .collect();
    let sizes: Vec<Option<(i32, i32)>> = parts
        .iter()
        .map(|p| (!p.content.legend.is_empty()).then(|| legend_size(&p.content.legend)))
        .collect();
    let legends = resolve_legends(&mut frames, &sizes, &|i, f| xy_obstacles(&parts[i].content, f));

    let last = parts.len().saturating_sub(1);
    let panels = parts
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            let frame = frames[i];
            let is_last = i == last;
            let decor = Decor {
                x_ticks: x_ticks.clone(),
                y_ticks: y_ticks[i].clone(),
                x_tick_labels: is_last,
                y_tick_labels: true,
                x_label: (is_last && !p.x_label.is_empty())
                    .then(|| (p.x_label.clone(), x_label_top(frame.area.bottom, true))),
                y_label: (!p.y_label.is_empty()).then(|| (p.y_label.clone(), y_label_centre_x())),
                vertical_grid: true,
                horizontal_grid: true,
            };
            XyPanel {
                frame,
                decor,
                content: p.content,
                legend: legends[i],
            }
        })
        .collect();
    XyFigure {
        size,
        title: title.to_string(),
        panels,
        note,
    }
}

impl Figure for XyFigure {
    fn size_px(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>) -> Result<(), DrawFail> {
        draw_title(c, &self.title, self.size.0 as i32)?;
        for p in &self.panels {
            let f = &p.frame;
            draw_grid(c, f, &p.decor)?;
            for (col, runs) in &p.content.bands {
                for run in runs {
                    c.polygon(&band_polygon_px(f, run), col.mix(0.20))?;
                    let lo: Vec<(f64, f64)> = run.iter().map(|&(x, lo, _)| (x, lo)).collect();
                    let hi: Vec<(f64, f64)> = run.iter().map(|&(x, _, hi)| (x, hi)).collect();
                    c.polyline(&run_px(f, &lo), mix_with_white(*col, 0.45), 1)?;
                    c.polyline(&run_px(f, &hi), mix_with_white(*col, 0.45), 1)?;
                }
            }
            for (col, edges, counts) in &p.content.steps {
                let outline = step_outline_px(f, edges, counts);
                c.polygon(&outline, col.mix(0.28))?;
                c.polyline(&outline, *col, LINE_WIDTH_PX)?;
            }
            for (col, runs) in &p.content.lines {
                for run in runs {
                    let px = run_px(f, run);
                    if px.len() == 1 {
                        c.disc(px[0], 3, col.mix(1.0), None)?;
                    } else {
                        c.polyline(&px, *col, LINE_WIDTH_PX)?;
                    }
                }
            }
            draw_axes(c, f, &p.decor)?;
            for (x, y, label) in &p.content.markers {
                let pt = f.to_px(*x, *y);
                c.disc(pt, 5, WHITE.mix(1.0), Some(INK.mix(1.0)))?;
                c.disc(pt, 2, INK.mix(1.0), None)?;
                let b = marker_label_box(f.area, pt, label);
                c.fill_rect(b.inflate(2), WHITE.mix(0.85))?;
                c.text(
                    label,
                    (b.left, b.top),
                    MARKER_FONT_PX,
                    INK,
                    Anchor(HPos::Left, VPos::Top),
                    false,
                )?;
            }
            if let Some(at) = p.legend {
                draw_legend(c, at, &p.content.legend)?;
            }
            if p.content.is_empty() {
                draw_empty_note(c, f.area)?;
            }
        }
        if let Some(note) = &self.note {
            draw_note(c, note, self.size)?;
        }
        Ok(())
    }
}

fn mix_with_white(c: RGBColor, t: f64) -> RGBColor {
    let m = |v: u8| (f64::from(v) + (255.0 - f64::from(v)) * t).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

fn line_content(spec: &LineChart) -> Result<XyContent, PlotError> {
    let mut content = XyContent {
        log_x: spec.log_x,
        log_y: spec.log_y,
        ..XyContent::default()
    };
    for (i, s) in spec.series.iter().enumerate() {
        if s.x.len() != s.y.len() {
            return Err(PlotError::LengthMismatch {
                what: format!("y of series `{}` in chart `{}`", s.name, spec.title),
                expected: s.x.len(),
                found: s.y.len(),
            });
        }
        let colour = palette(i);
        let pts =
            s.x.iter()
                .zip(&s.y)
                .map(|(&x, &y)| (accepts(spec.log_x, x) && accepts(spec.log_y, y)).then_some((x, y)));
        let (r, skipped) = runs(pts);
        content.skipped += skipped;
        content.total += s.x.len();
        content.lines.push((colour, r));
        if !s.name.is_empty() {
            content.legend.push(LegendEntry::new(&s.name, Swatch::Line(colour)));
        }
    }
    for m in &spec.markers {
        content.total += 1;
        if accepts(spec.log_x, m.x) && accepts(spec.log_y, m.y) {
            content.markers.push((m.x, m.y, m.label.clone()));
        } else {
            content.skipped += 1;
        }
    }
    Ok(content)
}

fn line_figure(spec: &LineChart) -> Result<XyFigure, PlotError> {
    let content = line_content(spec)?;
    let part = XyPart {
        content,
        x_label: spec.x_label.clone(),
        y_label: spec.y_label.clone(),
    };
    Ok(layout_xy(FIGURE_SIZE_PX, &spec.title, vec![part]))
}

/// Draws a line chart to `<stem>.svg` and `<stem>.png` (1000×600 px) and returns both paths.
///
/// Series are drawn in palette order; named series get a legend entry, placed in the first corner
/// of the plot where it covers no data (or beside the plot if there is none). Markers are drawn
/// as rings with their labels. The x axis spans the data exactly, the y axis with 5 % margins.
pub fn line_chart(stem: &Path, spec: &LineChart) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    write_figure(stem, &line_figure(spec)?)
}

/// The plot area and axes [`line_chart`] draws `spec` into: maps data to canvas pixels, e.g. to
/// annotate or check the figure.
pub fn line_chart_frame(spec: &LineChart) -> Result<PlotFrame, PlotError> {
    ensure_font()?;
    let fig = line_figure(spec)?;
    Ok(fig.panels[0].frame)
}

/// Draws two line charts stacked, sharing the x axis (e.g. magnitude over phase), to
/// `<stem>.svg`/`.png` (1000×820 px). The figure title is `top.title` (`bottom.title` is not
/// drawn); the x axis is logarithmic if `top.log_x` and is labelled with `bottom.x_label`.
pub fn stacked_line_chart(stem: &Path, top: &LineChart, bottom: &LineChart) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let mut bottom_content = line_content(bottom)?;
    bottom_content.log_x = top.log_x;
    let top_content = line_content(top)?;
    let parts = vec![
        XyPart {
            content: top_content,
            x_label: String::new(),
            y_label: top.y_label.clone(),
        },
        XyPart {
            content: bottom_content,
            x_label: bottom.x_label.clone(),
            y_label: bottom.y_label.clone(),
        },
    ];
    write_figure(stem, &layout_xy(TALL_FIGURE_SIZE_PX, &top.title, parts))
}

/// Draws median lines with shaded `lo`–`hi` bands, one colour per group, to `<stem>.svg`/`.png`.
/// A point enters the band only where x, lo and hi are all drawable, and the median line only where
/// x and the median are.
pub fn band_chart(stem: &Path, spec: &BandChart) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let mut content = XyContent {
        log_x: spec.log_x,
        log_y: spec.log_y,
        ..XyContent::default()
    };
    for (i, g) in spec.groups.iter().enumerate() {
        for (what, v) in [("median", &g.median), ("lo", &g.lo), ("hi", &g.hi)] {
            if v.len() != g.x.len() {
                return Err(PlotError::LengthMismatch {
                    what: format!("{what} of band `{}` in chart `{}`", g.name, spec.title),
                    expected: g.x.len(),
                    found: v.len(),
                });
            }
        }
        let colour = palette(i);
        let ok_x = |x: f64| accepts(spec.log_x, x);
        let ok_y = |y: f64| accepts(spec.log_y, y);
        let (band_runs, _) = runs((0..g.x.len()).map(|k| {
            let (x, lo, hi) = (g.x[k], g.lo[k], g.hi[k]);
            (ok_x(x) && ok_y(lo) && ok_y(hi)).then_some((x, lo, hi))
        }));
        let (line_runs, skipped) =
            runs((0..g.x.len()).map(|k| (ok_x(g.x[k]) && ok_y(g.median[k])).then_some((g.x[k], g.median[k]))));
        content.skipped += skipped;
        content.total += g.x.len();
        content.bands.push((colour, band_runs));
        content.lines.push((colour, line_runs));
        content.legend.push(LegendEntry::new(&g.name, Swatch::Band(colour)));
    }
    if !spec.band_label.is_empty() && !spec.groups.is_empty() {
        let label = format!("line: median, band: {}", spec.band_label);
        content
            .legend
            .push(LegendEntry::new(&label, Swatch::Band(RGBColor(0x80, 0x80, 0x80))));
    }
    let part = XyPart {
        content,
        x_label: spec.x_label.clone(),
        y_label: spec.y_label.clone(),
    };
    write_figure(stem, &layout_xy(FIGURE_SIZE_PX, &spec.title, vec![part]))
}

/// Draws overlaid histograms (one translucent step area per group, common bin edges spanning all
/// finite values) to `<stem>.svg`/`.png`. The y axis is the count per bin; legend entries give
/// each group's number of finite values.
pub fn histogram(
    stem: &Path,
    title: &str,
    x_label: &str,
    groups: &[(String, Vec<f64>)],
    bins: usize,
) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    if bins == 0 {
        return Err(PlotError::InvalidBins(bins));
    }
    let finite = || {
        groups
            .iter()
            .flat_map(|(_, v)| v.iter().copied().filter(|x| x.is_finite()))
    };
    let mut content = XyContent::default();
    let lo = finite().fold(f64::INFINITY, f64::min);
    let hi = finite().fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() {
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, hi + 0.5) };
        let width = (hi - lo) / bins as f64;
        let edges: Vec<f64> = (0..=bins)
            .map(|i| if i == bins { hi } else { lo + width * i as f64 })
            .collect();
        for (gi, (name, values)) in groups.iter().enumerate() {
            let colour = palette(gi);
            let mut counts = vec![0.0; bins];
            let mut n = 0usize;
            for &v in values.iter().filter(|v| v.is_finite()) {
                let k = (((v - lo) / width).floor().max(0.0) as usize).min(bins - 1);
                counts[k] += 1.0;
                n += 1;
            }
            content.legend.push(LegendEntry::new(
                &format!("{name} (n = {n})"),
                Swatch::Patch {
                    fill: colour.mix(0.28),
                    edge: colour,
                },
            ));
            content.steps.push((colour, edges.clone(), counts));
        }
    }
    content.total = groups.iter().map(|(_, v)| v.len()).sum();
    content.skipped = groups
        .iter()
        .map(|(_, v)| v.iter().filter(|x| !x.is_finite()).count())
        .sum();
    let part = XyPart {
        content,
        x_label: x_label.to_string(),
        y_label: "count per bin".to_string(),
    };
    write_figure(stem, &layout_xy(FIGURE_SIZE_PX, title, vec![part]))
}

// ---------------------------------------------------------------------------------------------
// Colour scale
// ---------------------------------------------------------------------------------------------

/// Viridis-like sequential scale (perceptually ordered, readable in grey print): `t` in [0, 1].
fn colour_scale(t: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 82, 139),
        (44, 114, 142),
        (33, 145, 140),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let s = t * (ANCHORS.len() - 1) as f64;
    let i = (s.floor() as usize).min(ANCHORS.len() - 2);
    let u = s - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let lerp = |p: u8, q: u8| (f64::from(p) + u * (f64::from(q) - f64::from(p))).round() as u8;
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

struct ColourBar {
    bar: PixelRect,
    lo: f64,
    hi: f64,
    ticks: Ticks,
    label: String,
    label_x: i32,
}

const COLOUR_BAR_WIDTH_PX: i32 = 20;

/// Width a colour bar column needs right of the plots, for a value range `lo..hi`.
fn colour_bar_column_px(ticks: &Ticks, has_label: bool) -> i32 {
    let label = if has_label { AXIS_LABEL_FONT_PX as i32 + 12 } else { 0 };
    18 + COLOUR_BAR_WIDTH_PX + TICK_LEN_PX + 6 + ticks.max_label_width() + label + PAD_PX
}

fn colour_bar(lo: f64, hi: f64, label: &str, top: i32, bottom: i32, column_left: i32) -> ColourBar {
    let ticks = linear_ticks(lo, hi, tick_target(bottom - top, 70));
    let left = column_left + 18;
    let bar = PixelRect {
        left,
        top,
        right: left + COLOUR_BAR_WIDTH_PX,
        bottom,
    };
    let label_x = bar.right + TICK_LEN_PX + 6 + ticks.max_label_width() + 12 + AXIS_LABEL_FONT_PX as i32 / 2;
    ColourBar {
        bar,
        lo,
        hi,
        ticks,
        label: label.to_string(),
        label_x,
    }
}

fn draw_colour_bar<DB: DrawingBackend>(c: &Canvas<'_, DB>, cb: &ColourBar) -> Result<(), DrawFail> {
    let b = cb.bar;
    let slices = (b.height() / 3).max(1);
    for i in 0..slices {
        // Integer slice edges so neighbouring slices share their boundary pixel.
        let y1 = b.bottom - b.height() * i / slices;
        let y0 = b.bottom - b.height() * (i + 1) / slices;
        let t = (f64::from(i) + 0.5) / f64::from(slices);
        c.fill_rect(
            PixelRect {
                left: b.left,
                top: y0,
                right: b.right,
                bottom: y1,
            },
            colour_scale(t).mix(1.0),
        )?;
    }
    c.stroke_rect(b, AXIS_INK)?;
    let axis = Axis {
        lo: cb.lo,
        hi: cb.hi,
        log: false,
    };
    for (v, label) in &cb.ticks.major {
        let py = round_px(f64::from(b.bottom) - axis.fraction(*v) * f64::from(b.height()));
        c.line((b.right, py), (b.right + TICK_LEN_PX, py), AXIS_INK)?;
        let pos = (b.right + TICK_LEN_PX + 6, py);
        c.text(label, pos, TICK_FONT_PX, INK, Anchor(HPos::Left, VPos::Center), false)?;
    }
    let pos = (cb.label_x, (b.top + b.bottom) / 2);
    let size = fit_font(&cb.label, AXIS_LABEL_FONT_PX, b.height());
    c.text(&cb.label, pos, size, INK, Anchor(HPos::Center, VPos::Center), true)
}

/// Finite range of `values`, opened around a single value.
fn value_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return None;
    }
    if hi > lo {
        Some((lo, hi))
    } else {
        let half = if lo == 0.0 { 0.5 } else { 0.1 * lo.abs() };
        Some((lo - half, hi + half))
    }
}

// ---------------------------------------------------------------------------------------------
// Scatter plots
// ---------------------------------------------------------------------------------------------

struct ScatterPanel {
    frame: PlotFrame,
    decor: Decor,
    /// Pixel position and colour of each drawn point.
    points: Vec<((i32, i32), RGBColor)>,
}

struct ScatterFigure {
    size: (u32, u32),
    title: String,
    panels: Vec<ScatterPanel>,
    colour_bar: Option<ColourBar>,
    note: Option<String>,
    empty: bool,
}

impl Figure for ScatterFigure {
    fn size_px(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>) -> Result<(), DrawFail> {
        draw_title(c, &self.title, self.size.0 as i32)?;
        for p in &self.panels {
            draw_grid(c, &p.frame, &p.decor)?;
            for (pt, col) in &p.points {
                c.disc(*pt, SCATTER_RADIUS_PX, col.mix(0.9), Some(RGBColor(0, 0, 0).mix(0.35)))?;
            }
            draw_axes(c, &p.frame, &p.decor)?;
            if self.empty {
                draw_empty_note(c, p.frame.area)?;
            }
        }
        if let Some(cb) = &self.colour_bar {
            draw_colour_bar(c, cb)?;
        }
        if let Some(note) = &self.note {
            draw_note(c, note, self.size)?;
        }
        Ok(())
    }
}

/// Everything a scatter figure needs, in data units: `columns[j][i]` is coordinate j of point i.
struct ScatterData<'a> {
    title: &'a str,
    labels: Vec<&'a str>,
    log: Vec<bool>,
    columns: Vec<Vec<f64>>,
    colour_by: Option<&'a ColourBy>,
}

fn scatter_figure(d: ScatterData<'_>) -> Result<ScatterFigure, PlotError> {
    let k = d.columns.len();
    let n = d.columns.first().map_or(0, Vec::len);
    if let Some(cb) = d.colour_by
        && cb.values.len() != n
    {
        return Err(PlotError::LengthMismatch {
            what: format!("colour values `{}` of chart `{}`", cb.label, d.title),
            expected: n,
            found: cb.values.len(),
        });
    }
    let size = if k <= 2 { FIGURE_SIZE_PX } else { TALL_FIGURE_SIZE_PX };
    let (w, h) = (size.0 as i32, size.1 as i32);
    let drawable = |i: usize| (0..k).all(|j| accepts(d.log[j], d.columns[j][i]));
    let shown: Vec<usize> = (0..n).filter(|&i| drawable(i)).collect();
    let colour_range = d
        .colour_by
        .and_then(|cb| value_range(shown.iter().map(|&i| cb.values[i])));
    let no_colour = d
        .colour_by
        .map_or(0, |cb| shown.iter().filter(|&&i| !cb.values[i].is_finite()).count());

    let mut notes = Vec::new();
    if let Some(s) = skipped_note(n - shown.len(), n, d.log.iter().any(|&l| l)) {
        notes.push(s);
    }
    if no_colour > 0 {
        notes.push(format!("{no_colour} points without a colour value drawn grey"));
    }
    let note = (!notes.is_empty()).then(|| notes.join("; "));

    let axes: Vec<Axis> = (0..k)
        .map(|j| fit_axis(shown.iter().map(|&i| d.columns[j][i]), d.log[j], 0.05, 0.05))
        .collect();
    let m = (k - 1).max(1) as i32; // grid cells per side
    let est_cell = (w - 260) / m;
    let ticks: Vec<Ticks> = axes.iter().map(|a| axis_ticks(a, tick_target(est_cell, 75))).collect();

    // Rows show objectives 1..k (y), columns objectives 0..k-1 (x).
    let left = (1..k)
        .map(|j| left_margin(ticks[j].max_label_width(), !d.labels[j].is_empty()))
        .max()
        .unwrap_or(PAD_PX);
    let cb_ticks = colour_range.map(|(lo, hi)| linear_ticks(lo, hi, 6));
    let right_reserve = match (&cb_ticks, d.colour_by) {
        (Some(t), Some(cb)) => colour_bar_column_px(t, !cb.label.is_empty()),
        _ => RIGHT_PAD_PX,
    };
    let bottom = bottom_margin(true, d.labels.iter().any(|l| !l.is_empty())) + note_band_px(&note);
    let grid = PixelRect {
        left,
        top: TITLE_BAND_PX + TOP_PAD_PX,
        right: w - right_reserve,
        bottom: h - bottom,
    };
    let cell_w = (grid.width() - (m - 1) * MATRIX_GAP_PX) / m;
    let cell_h = (grid.height() - (m - 1) * MATRIX_GAP_PX) / m;

    let mut panels = Vec::new();
    for row in 0..m {
        for col in 0..=row {
            let (xj, yj) = (col as usize, row as usize + 1);
            let l = grid.left + col * (cell_w + MATRIX_GAP_PX);
            let t = grid.top + row * (cell_h + MATRIX_GAP_PX);
            let area = PixelRect {
                left: l,
                top: t,
                right: l + cell_w,
                bottom: t + cell_h,
            };
            let frame = PlotFrame {
                area,
                x: axes[xj],
                y: axes[yj],
            };
            let bottom_row = row == m - 1;
            let left_col = col == 0;
            let decor = Decor {
                x_ticks: ticks[xj].clone(),
                y_ticks: ticks[yj].clone(),
                x_tick_labels: bottom_row,
                y_tick_labels: left_col,
                x_label: (bottom_row && !d.labels[xj].is_empty())
                    .then(|| (d.labels[xj].to_string(), x_label_top(area.bottom, true))),
                y_label: (left_col && !d.labels[yj].is_empty()).then(|| (d.labels[yj].to_string(), y_label_centre_x())),
                vertical_grid: true,
                horizontal_grid: true,
            };
            let points = shown
                .iter()
                .map(|&i| {
                    let colour = match (d.colour_by, colour_range) {
                        (Some(cb), Some((lo, hi))) if cb.values[i].is_finite() => {
                            colour_scale((cb.values[i] - lo) / (hi - lo))
                        }
                        (Some(_), _) => NO_COLOUR_POINT,
                        (None, _) => palette(0),
                    };
                    (frame.to_px(d.columns[xj][i], d.columns[yj][i]), colour)
                })
                .collect();
            panels.push(ScatterPanel { frame, decor, points });
        }
    }
    let colour_bar = match (colour_range, d.colour_by) {
        (Some((lo, hi)), Some(cb)) => Some(colour_bar(lo, hi, &cb.label, grid.top, grid.bottom, grid.right)),
        _ => None,
    };
    Ok(ScatterFigure {
        size,
        title: d.title.to_string(),
        panels,
        colour_bar,
        note,
        empty: shown.is_empty(),
    })
}

/// Draws one scatter plot to `<stem>.svg`/`.png`, points coloured by `colour_by` (with a colour
/// bar) or all in the first palette colour.
pub fn scatter(stem: &Path, spec: &ScatterChart) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    if spec.x.len() != spec.y.len() {
        return Err(PlotError::LengthMismatch {
            what: format!("y of scatter `{}`", spec.title),
            expected: spec.x.len(),
            found: spec.y.len(),
        });
    }
    let data = ScatterData {
        title: &spec.title,
        labels: vec![&spec.x_label, &spec.y_label],
        log: vec![spec.log_x, spec.log_y],
        columns: vec![spec.x.clone(), spec.y.clone()],
        colour_by: spec.colour_by.as_ref(),
    };
    write_figure(stem, &scatter_figure(data)?)
}

/// Draws the pairwise scatter matrix of a set of k-objective points (e.g. a Pareto front) to
/// `<stem>.svg`/`.png`: the lower triangle of a (k−1)×(k−1) grid, objective j against objective i
/// for every j < i, x axes shared down each column and y axes along each row. 1000×600 px for
/// k = 2, 1000×820 px above.
pub fn scatter_matrix(stem: &Path, spec: &ScatterMatrix) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let k = spec.labels.len();
    if k < 2 {
        return Err(PlotError::TooFewDimensions(k));
    }
    let mut columns = vec![Vec::with_capacity(spec.points.len()); k];
    for (i, p) in spec.points.iter().enumerate() {
        if p.len() != k {
            return Err(PlotError::LengthMismatch {
                what: format!("point {i} of scatter matrix `{}`", spec.title),
                expected: k,
                found: p.len(),
            });
        }
        for (j, v) in p.iter().enumerate() {
            columns[j].push(*v);
        }
    }
    let data = ScatterData {
        title: &spec.title,
        labels: spec.labels.iter().map(String::as_str).collect(),
        log: vec![false; k],
        columns,
        colour_by: spec.colour_by.as_ref(),
    };
    write_figure(stem, &scatter_figure(data)?)
}

// ---------------------------------------------------------------------------------------------
// Grouped bars with error bars
// ---------------------------------------------------------------------------------------------

struct BarFigure {
    title: String,
    frame: PlotFrame,
    decor: Decor,
    categories: Vec<String>,
    vertical_categories: bool,
    /// Per group: colour and per category (value, Option<(lo, hi)>), NaN values skipped.
    groups: Vec<(RGBColor, BarValues)>,
    legend_entries: Vec<LegendEntry>,
    legend: Option<PixelRect>,
    note: Option<String>,
}

const GROUP_SPAN: f64 = 0.8;

fn bar_span(groups: usize, cat: usize, g: usize) -> (f64, f64) {
    let w = GROUP_SPAN / groups.max(1) as f64;
    let left = cat as f64 - GROUP_SPAN / 2.0 + g as f64 * w;
    (left, left + w)
}

fn bar_obstacles(fig_groups: &[(RGBColor, BarValues)], f: &PlotFrame) -> Obstacles {
    let mut o = Obstacles::default();
    let n = fig_groups.len();
    for (g, (_, bars)) in fig_groups.iter().enumerate() {
        for (cat, (v, err)) in bars.iter().enumerate() {
            let (x0, x1) = bar_span(n, cat, g);
            if v.is_finite() {
                let (l, t) = f.to_px(x0, v.max(0.0));
                let (r, b) = f.to_px(x1, v.min(0.0));
                o.rects.push(PixelRect {
                    left: l,
                    top: t,
                    right: r,
                    bottom: b,
                });
            }
            if let Some((lo, hi)) = err {
                let (l, t) = f.to_px(x0, *hi);
                let (r, b) = f.to_px(x1, *lo);
                o.rects.push(PixelRect {
                    left: l,
                    top: t,
                    right: r,
                    bottom: b,
                });
            }
        }
    }
    o
}

impl Figure for BarFigure {
    fn size_px(&self) -> (u32, u32) {
        FIGURE_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>) -> Result<(), DrawFail> {
        let f = &self.frame;
        draw_title(c, &self.title, FIGURE_SIZE_PX.0 as i32)?;
        draw_grid(c, f, &self.decor)?;
        if f.y.lo < 0.0 && f.y.hi > 0.0 {
            let y0 = round_px(f.y_px(0.0));
            c.line((f.area.left, y0), (f.area.right, y0), AXIS_INK)?;
        }
        let n = self.groups.len();
        for (g, (col, bars)) in self.groups.iter().enumerate() {
            for (cat, (v, err)) in bars.iter().enumerate() {
                let (x0, x1) = bar_span(n, cat, g);
                if v.is_finite() {
                    let (l, t) = f.to_px(x0, v.max(0.0));
                    let (r, b) = f.to_px(x1, v.min(0.0));
                    let rect = PixelRect {
                        left: l + 1,
                        top: t,
                        right: r - 1,
                        bottom: b,
                    };
                    c.fill_rect(rect, col.mix(0.85))?;
                    c.stroke_rect(rect, mix_with_black(*col, 0.3))?;
                }
                if let Some((lo, hi)) = err {
                    let xm = round_px(f.x_px(0.5 * (x0 + x1)));
                    let cap = (round_px(f.x_px(x1)) - round_px(f.x_px(x0))) / 4;
                    let (yl, yh) = (round_px(f.y_px(*lo)), round_px(f.y_px(*hi)));
                    c.polyline(&[(xm, yl), (xm, yh)], INK, 2)?;
                    c.polyline(&[(xm - cap, yl), (xm + cap, yl)], INK, 2)?;
                    c.polyline(&[(xm - cap, yh), (xm + cap, yh)], INK, 2)?;
                }
            }
        }
        draw_axes(c, f, &self.decor)?;
        for (cat, label) in self.categories.iter().enumerate() {
            let px = round_px(f.x_px(cat as f64));
            let top = f.area.bottom + TICK_LEN_PX + 4;
            c.line((px, f.area.bottom), (px, f.area.bottom + TICK_LEN_PX), AXIS_INK)?;
            if self.vertical_categories {
                c.text(
                    label,
                    (px, top),
                    TICK_FONT_PX,
                    INK,
                    Anchor(HPos::Right, VPos::Center),
                    true,
                )?;
            } else {
                c.text(
                    label,
                    (px, top),
                    TICK_FONT_PX,
                    INK,
                    Anchor(HPos::Center, VPos::Top),
                    false,
                )?;
            }
        }
        if let Some(at) = self.legend {
            draw_legend(c, at, &self.legend_entries)?;
        }
        if self
            .groups
            .iter()
            .all(|(_, bars)| bars.iter().all(|(v, e)| !v.is_finite() && e.is_none()))
        {
            draw_empty_note(c, f.area)?;
        }
        if let Some(note) = &self.note {
            draw_note(c, note, FIGURE_SIZE_PX)?;
        }
        Ok(())
    }
}

fn mix_with_black(c: RGBColor, t: f64) -> RGBColor {
    let m = |v: u8| (f64::from(v) * (1.0 - t)).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// Draws grouped bars with error bars to `<stem>.svg`/`.png`: for each category one bar per group
/// side by side (e.g. S1 and ST of each input), error bars from `lo` to `hi`. Bars start at zero;
/// the y axis includes zero. Category names turn vertical when they do not fit side by side, and
/// names wider than 200 px are cut with "…" (as are legend texts over 380 px).
pub fn bar_chart_with_errors(stem: &Path, spec: &BarChart) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let n_cat = spec.categories.len();
    let mut groups = Vec::with_capacity(spec.groups.len());
    let mut legend_entries = Vec::new();
    let (mut skipped, mut total) = (0usize, 0usize);
    for (gi, g) in spec.groups.iter().enumerate() {
        let check = |what: &str, v: &Vec<f64>, allow_empty: bool| {
            if v.len() != n_cat && !(allow_empty && v.is_empty()) {
                return Err(PlotError::LengthMismatch {
                    what: format!("{what} of bar group `{}` in chart `{}`", g.name, spec.title),
                    expected: n_cat,
                    found: v.len(),
                });
            }
            Ok(())
        };
        check("values", &g.values, false)?;
        check("lo", &g.lo, true)?;
        check("hi", &g.hi, true)?;
        if g.lo.len() != g.hi.len() {
            return Err(PlotError::LengthMismatch {
                what: format!("hi of bar group `{}` in chart `{}`", g.name, spec.title),
                expected: g.lo.len(),
                found: g.hi.len(),
            });
        }
        let colour = palette(gi);
        let bars: BarValues = (0..n_cat)
            .map(|i| {
                let v = g.values[i];
                total += 1;
                if !v.is_finite() {
                    skipped += 1;
                }
                let err = if g.lo.is_empty() {
                    None
                } else {
                    let (lo, hi) = (g.lo[i], g.hi[i]);
                    (lo.is_finite() && hi.is_finite()).then_some((lo.min(hi), lo.max(hi)))
                };
                (v, err)
            })
            .collect();
        groups.push((colour, bars));
        if !g.name.is_empty() {
            let swatch = Swatch::Patch {
                fill: colour.mix(0.85),
                edge: mix_with_black(colour, 0.3),
            };
            legend_entries.push(LegendEntry::new(&g.name, swatch));
        }
    }
    let note = skipped_note(skipped, total, false);

    // Every drawn value and error-bar end, plus zero (bars start there).
    let drawn: Vec<f64> = groups
        .iter()
        .flat_map(|(_, bars)| bars.iter())
        .flat_map(|(v, e)| {
            let (lo, hi) = e.unwrap_or((f64::NAN, f64::NAN));
            [*v, lo, hi]
        })
        .filter(|v| v.is_finite())
        .chain([0.0])
        .collect();
    let mut y = fit_axis(drawn.iter().copied(), false, 0.05, 0.08);
    if drawn.iter().all(|&v| v >= 0.0) {
        // Nothing below zero: the axis starts at the bars' base.
        y.lo = 0.0;
    }
    let x = Axis {
        lo: -0.5,
        hi: n_cat.max(1) as f64 - 0.5,
        log: false,
    };

    let (w, h) = (FIGURE_SIZE_PX.0 as i32, FIGURE_SIZE_PX.1 as i32);
    let est_plot_w = w - 180;
    let slot_px = est_plot_w / n_cat.max(1) as i32;
    let categories: Vec<String> = spec
        .categories
        .iter()
        .map(|c| ellipsize(c, TICK_FONT_PX, CATEGORY_LABEL_MAX_PX))
        .collect();
    let label_w = categories
        .iter()
        .map(|s| text_width(s, TICK_FONT_PX))
        .max()
        .unwrap_or(0);
    let vertical = label_w > slot_px - 10;
    let cat_band = if vertical { label_w + 4 } else { TICK_FONT_PX as i32 + 4 };
    let x_lab = if spec.x_label.is_empty() {
        0
    } else {
        8 + AXIS_LABEL_FONT_PX as i32
    };
    let bottom = TICK_LEN_PX + cat_band + x_lab + PAD_PX + note_band_px(&note);

    let y_ticks = linear_ticks(y.lo, y.hi, tick_target(h - 200, 60));
    let left = left_margin(y_ticks.max_label_width(), !spec.y_label.is_empty());
    let area = PixelRect {
        left,
        top: TITLE_BAND_PX + TOP_PAD_PX,
        right: w - RIGHT_PAD_PX,
        bottom: h - bottom,
    };
    let mut frames = [PlotFrame { area, x, y }];
    let sizes = [(!legend_entries.is_empty()).then(|| legend_size(&legend_entries))];
    let legend = resolve_legends(&mut frames, &sizes, &|_, f| bar_obstacles(&groups, f))[0];
    let frame = frames[0];
    let decor = Decor {
        x_ticks: Ticks::default(),
        y_ticks,
        x_tick_labels: false,
        y_tick_labels: true,
        x_label: (!spec.x_label.is_empty())
            .then(|| (spec.x_label.clone(), frame.area.bottom + TICK_LEN_PX + cat_band + 8)),
        y_label: (!spec.y_label.is_empty()).then(|| (spec.y_label.clone(), y_label_centre_x())),
        vertical_grid: false,
        horizontal_grid: true,
    };
    let fig = BarFigure {
        title: spec.title.clone(),
        frame,
        decor,
        categories,
        vertical_categories: vertical,
        groups,
        legend_entries,
        legend,
        note,
    };
    write_figure(stem, &fig)
}

// ---------------------------------------------------------------------------------------------
// Heatmap
// ---------------------------------------------------------------------------------------------

struct HeatmapFigure {
    title: String,
    frame: PlotFrame,
    decor: Decor,
    /// Cell column edges in pixels (len = columns + 1) and row edges (len = rows + 1).
    col_edges_px: Vec<i32>,
    row_edges_px: Vec<i32>,
    row_labels: Vec<String>,
    cells: Vec<Vec<Option<RGBColor>>>,
    colour_bar: ColourBar,
    note: Option<String>,
}

impl Figure for HeatmapFigure {
    fn size_px(&self) -> (u32, u32) {
        FIGURE_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>) -> Result<(), DrawFail> {
        draw_title(c, &self.title, FIGURE_SIZE_PX.0 as i32)?;
        for (r, row) in self.cells.iter().enumerate() {
            for (k, cell) in row.iter().enumerate() {
                let rect = PixelRect {
                    left: self.col_edges_px[k],
                    top: self.row_edges_px[r],
                    right: self.col_edges_px[k + 1],
                    bottom: self.row_edges_px[r + 1],
                };
                c.fill_rect(rect, cell.unwrap_or(MISSING_CELL).mix(1.0))?;
            }
        }
        let a = self.frame.area;
        if self.row_edges_px.len() > 2 && a.height() / (self.row_edges_px.len() as i32 - 1) >= 8 {
            for &y in &self.row_edges_px[1..self.row_edges_px.len() - 1] {
                c.line((a.left, y), (a.right, y), RGBColor(255, 255, 255))?;
            }
        }
        draw_axes(c, &self.frame, &self.decor)?;
        for (r, label) in self.row_labels.iter().enumerate() {
            let py = (self.row_edges_px[r] + self.row_edges_px[r + 1]) / 2;
            c.line((a.left - TICK_LEN_PX, py), (a.left, py), AXIS_INK)?;
            let pos = (a.left - TICK_LEN_PX - 6, py);
            c.text(label, pos, TICK_FONT_PX, INK, Anchor(HPos::Right, VPos::Center), false)?;
        }
        draw_colour_bar(c, &self.colour_bar)?;
        if self.cells.iter().all(|r| r.iter().all(Option::is_none)) {
            draw_empty_note(c, a)?;
        }
        if let Some(note) = &self.note {
            draw_note(c, note, FIGURE_SIZE_PX)?;
        }
        Ok(())
    }
}

/// Draws a heatmap to `<stem>.svg`/`.png`: one row per label (top to bottom in the given order),
/// one column per x position (the cell spans halfway to each neighbour), coloured on a sequential
/// scale with a colour bar. Values outside `value_range` take the end colours; row labels wider
/// than 260 px are cut with "…".
pub fn heatmap(stem: &Path, spec: &Heatmap) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let n_rows = spec.row_labels.len();
    let n_cols = spec.x.len();
    if spec.values.len() != n_rows {
        return Err(PlotError::LengthMismatch {
            what: format!("rows of heatmap `{}`", spec.title),
            expected: n_rows,
            found: spec.values.len(),
        });
    }
    for (r, row) in spec.values.iter().enumerate() {
        if row.len() != n_cols {
            return Err(PlotError::LengthMismatch {
                what: format!("row {r} (`{}`) of heatmap `{}`", spec.row_labels[r], spec.title),
                expected: n_cols,
                found: row.len(),
            });
        }
    }
    for (i, &v) in spec.x.iter().enumerate() {
        if !accepts(spec.log_x, v) || (i > 0 && v <= spec.x[i - 1]) {
            return Err(PlotError::NotIncreasing { index: i, value: v });
        }
    }
    let (lo, hi) = match spec.value_range {
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
        Some((lo, hi)) => return Err(PlotError::InvalidRange { lo, hi }),
        None => value_range(spec.values.iter().flatten().copied()).unwrap_or((0.0, 1.0)),
    };

    // Column edges in axis space (log10 on a log axis), midway between neighbours.
    let a: Vec<f64> = spec.x.iter().map(|&v| if spec.log_x { v.log10() } else { v }).collect();
    let mut edges = Vec::with_capacity(n_cols + 1);
    match a.len() {
        0 => edges.extend([0.0, 1.0]),
        1 => {
            let half = if spec.log_x {
                0.1
            } else if a[0] == 0.0 {
                0.5
            } else {
                0.1 * a[0].abs()
            };
            edges.extend([a[0] - half, a[0] + half]);
        }
        m => {
            edges.push(a[0] - 0.5 * (a[1] - a[0]));
            edges.extend(a.windows(2).map(|p| 0.5 * (p[0] + p[1])));
            edges.push(a[m - 1] + 0.5 * (a[m - 1] - a[m - 2]));
        }
    }
    let from_axis = |v: f64| if spec.log_x { 10f64.powf(v) } else { v };
    let x = Axis {
        lo: from_axis(edges[0]),
        hi: from_axis(edges[edges.len() - 1]),
        log: spec.log_x,
    };

    let missing = spec.values.iter().flatten().filter(|v| !v.is_finite()).count();
    let note = (missing > 0).then(|| format!("grey cells: no value ({missing} of {})", n_rows * n_cols));

    let (w, h) = (FIGURE_SIZE_PX.0 as i32, FIGURE_SIZE_PX.1 as i32);
    let cb_ticks = linear_ticks(lo, hi, 6);
    let right_reserve = colour_bar_column_px(&cb_ticks, !spec.colour_label.is_empty());
    let row_labels: Vec<String> = spec
        .row_labels
        .iter()
        .map(|r| ellipsize(r, TICK_FONT_PX, ROW_LABEL_MAX_PX))
        .collect();
    let row_label_w = row_labels
        .iter()
        .map(|s| text_width(s, TICK_FONT_PX))
        .max()
        .unwrap_or(0);
    let left = left_margin(row_label_w, !spec.y_label.is_empty());
    let bottom = bottom_margin(true, !spec.x_label.is_empty()) + note_band_px(&note);
    let area = PixelRect {
        left,
        top: TITLE_BAND_PX + TOP_PAD_PX,
        right: w - right_reserve,
        bottom: h - bottom,
    };
    let frame = PlotFrame {
        area,
        x,
        y: Axis {
            lo: 0.0,
            hi: n_rows.max(1) as f64,
            log: false,
        },
    };

    let col_edges_px: Vec<i32> = edges.iter().map(|&e| round_px(frame.x_px(from_axis(e)))).collect();
    let row_edges_px: Vec<i32> = (0..=n_rows)
        .map(|r| round_px(f64::from(area.top) + f64::from(area.height()) * r as f64 / n_rows.max(1) as f64))
        .collect();
    let cells = spec
        .values
        .iter()
        .map(|row| {
            row.iter()
                .map(|&v| v.is_finite().then(|| colour_scale((v - lo) / (hi - lo))))
                .collect()
        })
        .collect();
    let decor = Decor {
        x_ticks: axis_ticks(&x, tick_target(area.width(), 110)),
        y_ticks: Ticks::default(),
        x_tick_labels: true,
        y_tick_labels: false,
        x_label: (!spec.x_label.is_empty()).then(|| (spec.x_label.clone(), x_label_top(area.bottom, true))),
        y_label: (!spec.y_label.is_empty()).then(|| (spec.y_label.clone(), y_label_centre_x())),
        vertical_grid: false,
        horizontal_grid: false,
    };
    let fig = HeatmapFigure {
        title: spec.title.clone(),
        frame,
        decor,
        col_edges_px,
        row_edges_px,
        row_labels,
        cells,
        colour_bar: colour_bar(lo, hi, &spec.colour_label, area.top, area.bottom, area.right),
        note,
    };
    write_figure(stem, &fig)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Checks `paths` are `[svg, png]`, the SVG is a complete SVG document and the PNG has a valid
    /// signature and header of the expected size; returns the SVG text.
    fn check_files(paths: &[PathBuf], size: (u32, u32)) -> String {
        assert_eq!(paths.len(), 2, "{paths:?}");
        assert_eq!(paths[0].extension().unwrap(), "svg");
        assert_eq!(paths[1].extension().unwrap(), "png");
        let svg = fs::read_to_string(&paths[0]).unwrap();
        assert!(
            svg.starts_with("<svg") || svg.starts_with("<?xml"),
            "{}",
            &svg[..svg.len().min(80)]
        );
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(svg.len() > 2_000, "svg suspiciously small: {} bytes", svg.len());
        let png = fs::read(&paths[1]).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&png[12..16], b"IHDR");
        let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
        let height = u32::from_be_bytes(png[20..24].try_into().unwrap());
        assert_eq!((width, height), size);
        assert!(png.len() > 8_000, "png suspiciously small: {} bytes", png.len());
        svg
    }

    /// Every polyline of the given stroke colour, as lists of vertices.
    fn polylines(svg: &str, stroke: &str) -> Vec<Vec<(i32, i32)>> {
        svg.split("<polyline")
            .skip(1)
            .filter(|el| el.contains(&format!("stroke=\"{stroke}\"")))
            .map(|el| {
                let start = el.find("points=\"").unwrap() + 8;
                let end = start + el[start..].find('"').unwrap();
                el[start..end]
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect()
            })
            .collect()
    }

    fn attr(el: &str, name: &str) -> i32 {
        let key = format!(" {name}=\"");
        let start = el.find(&key).unwrap() + key.len();
        let end = start + el[start..].find('"').unwrap();
        el[start..end].parse().unwrap()
    }

    fn peak_chart() -> LineChart {
        // A sharp resonance-like peak at x = 4.0, sampled on 0.5..20 in steps of 0.05.
        let x: Vec<f64> = (0..=390).map(|i| 0.5 + 0.05 * f64::from(i)).collect();
        let y: Vec<f64> = x.iter().map(|&x| 1.0 / (1.0 + ((x - 4.0) / 0.2).powi(2))).collect();
        LineChart {
            title: "Single peak".into(),
            x_label: "frequency f (Hz)".into(),
            y_label: "transmissibility |T| (-)".into(),
            series: vec![Series {
                name: "design A".into(),
                x,
                y,
            }],
            ..LineChart::default()
        }
    }

    fn fr_chart(log_x: bool) -> LineChart {
        let f: Vec<f64> = (0..400).map(|i| 0.5 * 1.01f64.powi(i)).collect();
        let series = [(4.5, 0.25, "soft cushion"), (6.0, 0.3, "stiff cushion")]
            .iter()
            .map(|&(fn_hz, zeta, name)| {
                let y = f
                    .iter()
                    .map(|&f| {
                        let r: f64 = f / fn_hz;
                        ((1.0 + (2.0 * zeta * r).powi(2)) / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2))).sqrt()
                    })
                    .collect();
                Series {
                    name: name.into(),
                    x: f.clone(),
                    y,
                }
            })
            .collect();
        LineChart {
            title: "Seat transmissibility".into(),
            x_label: "frequency f (Hz)".into(),
            y_label: "transmissibility |T| (-)".into(),
            log_x,
            series,
            markers: vec![Marker {
                x: 4.3,
                y: 2.2,
                label: "peak 4.3 Hz".into(),
            }],
            ..LineChart::default()
        }
    }

    #[test]
    fn svg_peak_is_drawn_at_its_x_pixel() {
        let dir = tempfile::tempdir().unwrap();
        let spec = peak_chart();
        let paths = line_chart(&dir.path().join("peak"), &spec).unwrap();
        let svg = check_files(&paths, FIGURE_SIZE_PX);

        // The plot frame as drawn: the rectangle stroked in the axis colour.
        let frame_el = svg
            .split("<rect")
            .skip(1)
            .find(|el| el.contains("stroke=\"#404040\""))
            .unwrap();
        let (left, width) = (attr(frame_el, "x"), attr(frame_el, "width"));
        let frame = line_chart_frame(&spec).unwrap();
        assert_eq!(
            (left, left + width),
            (frame.area.left, frame.area.right),
            "helper frame = drawn frame"
        );
        assert!(
            (frame.x.lo - 0.5).abs() < 1e-12 && (frame.x.hi - 20.0).abs() < 1e-12,
            "{:?}",
            frame.x
        );
        let expected_px = f64::from(left) + (4.0 - 0.5) / (20.0 - 0.5) * f64::from(width);

        let lines = polylines(&svg, "#0072B2");
        let series = lines.iter().max_by_key(|l| l.len()).unwrap();
        assert!(series.len() > 100, "series polyline has {} vertices", series.len());
        let top = series.iter().min_by_key(|p| p.1).unwrap();
        assert!(
            (f64::from(top.0) - expected_px).abs() <= 2.0,
            "peak at x px {}, expected {expected_px:.1}",
            top.0
        );
        assert!((f64::from(top.0) - frame.x_px(4.0)).abs() <= 2.0);
    }

    #[test]
    fn png_peak_is_drawn_at_its_x_pixel() {
        ensure_font().unwrap();
        let spec = peak_chart();
        let fig = line_figure(&spec).unwrap();
        let buf = render_rgb(&fig).unwrap();
        let (w, _) = FIGURE_SIZE_PX;
        let frame = fig.panels[0].frame;
        let legend = fig.panels[0].legend.expect("named series has a legend");
        let (r, g, b) = series_colour(0);
        // The topmost row holding the series colour, outside the legend box; mean column there.
        let mut hit: Option<(i32, Vec<i32>)> = None;
        for y in frame.area.top..=frame.area.bottom {
            let cols: Vec<i32> = (frame.area.left..=frame.area.right)
                .filter(|&x| !legend.inflate(1).contains((x, y)))
                .filter(|&x| {
                    // Anti-aliasing blends edges; the line's core keeps the series colour.
                    let i = ((y as u32 * w + x as u32) * 3) as usize;
                    let near = |a: u8, b: u8| a.abs_diff(b) <= 12;
                    near(buf[i], r) && near(buf[i + 1], g) && near(buf[i + 2], b)
                })
                .collect();
            if !cols.is_empty() {
                hit = Some((y, cols));
                break;
            }
        }
        let (y, cols) = hit.expect("series colour found in the plot area");
        let mean = f64::from(cols.iter().sum::<i32>()) / cols.len() as f64;
        let expected = frame.x_px(4.0);
        assert!(
            (mean - expected).abs() <= 2.0,
            "topmost pixel row {y}: columns {cols:?}, expected {expected:.1}"
        );
        assert!(
            (f64::from(y) - frame.y_px(1.0)).abs() <= 3.0,
            "peak row {y} vs {}",
            frame.y_px(1.0)
        );

        // And the file written from the same figure is a PNG of that size.
        let dir = tempfile::tempdir().unwrap();
        check_files(&line_chart(&dir.path().join("peak"), &spec).unwrap(), FIGURE_SIZE_PX);
    }

    #[test]
    fn line_chart_log_axis_with_markers_and_legend() {
        let dir = tempfile::tempdir().unwrap();
        let spec = fr_chart(true);
        let svg = check_files(&line_chart(&dir.path().join("fr"), &spec).unwrap(), FIGURE_SIZE_PX);
        for text in [
            "Seat transmissibility",
            "frequency f (Hz)",
            "soft cushion",
            "stiff cushion",
            "peak 4.3 Hz",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
        // Decade labels on the log axis.
        for decade in [">\n1\n<", ">\n10\n<"] {
            assert!(svg.contains(decade), "missing decade label {decade:?}");
        }
        let frame = line_chart_frame(&spec).unwrap();
        assert!(frame.x.log);
        // The legend box lies inside the plot area or to its right, never over the series.
        let fig = line_figure(&spec).unwrap();
        let legend = fig.panels[0].legend.unwrap();
        assert!(!xy_obstacles(&fig.panels[0].content, &fig.panels[0].frame).hits(&legend));
    }

    #[test]
    fn legend_moves_beside_the_plot_when_every_corner_is_covered() {
        ensure_font().unwrap();
        // A dense zig-zag fills the whole plot area.
        let x: Vec<f64> = (0..400).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|&x| if (x as i64) % 2 == 0 { 0.0 } else { 1.0 }).collect();
        let spec = LineChart {
            title: "Noise".into(),
            series: vec![Series {
                name: "noise".into(),
                x,
                y,
            }],
            ..LineChart::default()
        };
        let fig = line_figure(&spec).unwrap();
        let p = &fig.panels[0];
        let legend = p.legend.unwrap();
        assert!(
            legend.left > p.frame.area.right,
            "legend {legend:?} outside plot {:?}",
            p.frame.area
        );
        assert!(legend.right < FIGURE_SIZE_PX.0 as i32);
    }

    #[test]
    fn nan_breaks_the_line_and_is_noted() {
        let dir = tempfile::tempdir().unwrap();
        let mut spec = peak_chart();
        spec.series[0].y[100] = f64::NAN;
        spec.series[0].y[200] = f64::INFINITY;
        let svg = check_files(&line_chart(&dir.path().join("gaps"), &spec).unwrap(), FIGURE_SIZE_PX);
        let runs = polylines(&svg, "#0072B2").into_iter().filter(|l| l.len() > 10).count();
        assert_eq!(runs, 3, "line broken at two points");
        assert!(svg.contains("2 of 391 points not shown (non-finite)"));
    }

    #[test]
    fn log_axis_skips_non_positive_values() {
        let dir = tempfile::tempdir().unwrap();
        let mut spec = fr_chart(true);
        spec.log_y = true;
        spec.series[0].y[5] = 0.0;
        spec.series[0].x[7] = -1.0;
        let svg = check_files(&line_chart(&dir.path().join("logskip"), &spec).unwrap(), FIGURE_SIZE_PX);
        assert!(svg.contains("2 of 801 points not shown (non-finite, or ≤ 0 on a log axis)"));
    }

    #[test]
    fn empty_inputs_draw_an_empty_chart_with_a_note() {
        let dir = tempfile::tempdir().unwrap();
        let empty = LineChart {
            title: "Nothing".into(),
            ..LineChart::default()
        };
        let svg = check_files(&line_chart(&dir.path().join("empty"), &empty).unwrap(), FIGURE_SIZE_PX);
        assert!(svg.contains("no finite data to plot"));

        let all_nan = LineChart {
            title: "All NaN".into(),
            log_x: true,
            series: vec![Series {
                name: "nan".into(),
                x: vec![f64::NAN; 3],
                y: vec![1.0; 3],
            }],
            ..LineChart::default()
        };
        let svg = check_files(&line_chart(&dir.path().join("nan"), &all_nan).unwrap(), FIGURE_SIZE_PX);
        assert!(svg.contains("no finite data to plot"));

        let p = histogram(&dir.path().join("h"), "Empty", "x (m)", &[("a".into(), vec![])], 10).unwrap();
        assert!(check_files(&p, FIGURE_SIZE_PX).contains("no finite data to plot"));
        let p = scatter(&dir.path().join("s"), &ScatterChart::default()).unwrap();
        assert!(check_files(&p, FIGURE_SIZE_PX).contains("no finite data to plot"));
        let p = bar_chart_with_errors(&dir.path().join("b"), &BarChart::default()).unwrap();
        check_files(&p, FIGURE_SIZE_PX);
        let p = heatmap(&dir.path().join("m"), &Heatmap::default()).unwrap();
        check_files(&p, FIGURE_SIZE_PX);
        let p = band_chart(&dir.path().join("band"), &BandChart::default()).unwrap();
        check_files(&p, FIGURE_SIZE_PX);
    }

    #[test]
    fn malformed_inputs_are_errors_naming_the_value() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("bad");
        let mut spec = peak_chart();
        spec.series[0].y.pop();
        let e = line_chart(&stem, &spec).unwrap_err();
        assert!(
            matches!(
                e,
                PlotError::LengthMismatch {
                    expected: 391,
                    found: 390,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("design A"), "{e}");

        assert!(matches!(
            histogram(&stem, "t", "x", &[], 0),
            Err(PlotError::InvalidBins(0))
        ));

        let m = ScatterMatrix {
            labels: vec!["a".into()],
            ..ScatterMatrix::default()
        };
        assert!(matches!(scatter_matrix(&stem, &m), Err(PlotError::TooFewDimensions(1))));
        let m = ScatterMatrix {
            labels: vec!["a".into(), "b".into()],
            points: vec![vec![1.0, 2.0], vec![1.0]],
            ..ScatterMatrix::default()
        };
        assert!(matches!(
            scatter_matrix(&stem, &m),
            Err(PlotError::LengthMismatch { found: 1, .. })
        ));

        let hm = Heatmap {
            x: vec![1.0, 3.0, 2.0],
            row_labels: vec!["k".into()],
            values: vec![vec![0.0; 3]],
            ..Heatmap::default()
        };
        assert!(matches!(
            heatmap(&stem, &hm),
            Err(PlotError::NotIncreasing { index: 2, .. })
        ));
        let hm = Heatmap {
            value_range: Some((1.0, 1.0)),
            ..hm.clone()
        };
        assert!(matches!(
            heatmap(
                &stem,
                &Heatmap {
                    x: vec![1.0, 2.0, 3.0],
                    ..hm
                }
            ),
            Err(PlotError::InvalidRange { .. })
        ));
        assert!(!stem.with_extension("svg").exists());
    }

    #[test]
    fn stacked_chart_shares_the_x_axis() {
        let dir = tempfile::tempdir().unwrap();
        let top = fr_chart(true);
        let f = top.series[0].x.clone();
        let phase: Vec<f64> = f
            .iter()
            .map(|&f| -(2.0 * 0.25 * f / 4.5).atan2(1.0 - (f / 4.5).powi(2)).to_degrees())
            .collect();
        let bottom = LineChart {
            x_label: "frequency f (Hz)".into(),
            y_label: "phase φ (deg)".into(),
            series: vec![Series {
                name: "soft cushion".into(),
                x: f,
                y: phase,
            }],
            ..LineChart::default()
        };
        let svg = check_files(
            &stacked_line_chart(&dir.path().join("bode"), &top, &bottom).unwrap(),
            TALL_FIGURE_SIZE_PX,
        );
        let frames: Vec<(i32, i32)> = svg
            .split("<rect")
            .skip(1)
            .filter(|el| el.contains("stroke=\"#404040\""))
            .map(|el| (attr(el, "x"), attr(el, "width")))
            .collect();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[0], frames[1], "both panels span the same pixels");
        assert!(svg.contains("phase φ (deg)"));
        assert_eq!(
            svg.matches("frequency f (Hz)").count(),
            1,
            "x label drawn once, under the lower panel"
        );
    }

    #[test]
    fn band_chart_draws_bands_and_medians() {
        let dir = tempfile::tempdir().unwrap();
        let f: Vec<f64> = (0..200).map(|i| 0.5 * 1.02f64.powi(i)).collect();
        let groups = (0..3)
            .map(|g| {
                let fn_hz = 4.0 + 1.5 * f64::from(g);
                let med: Vec<f64> = f
                    .iter()
                    .map(|&f| 60.0 / (1.0 + ((f - fn_hz) / 2.0).powi(2)) + 20.0)
                    .collect();
                Band {
                    name: format!("design {}", g + 1),
                    x: f.clone(),
                    lo: med.iter().map(|m| 0.8 * m).collect(),
                    hi: med.iter().map(|m| 1.25 * m).collect(),
                    median: med,
                }
            })
            .collect();
        let spec = BandChart {
            title: "Apparent mass over the population".into(),
            x_label: "frequency f (Hz)".into(),
            y_label: "apparent mass |M| (kg)".into(),
            log_x: true,
            band_label: "5th–95th percentile".into(),
            groups,
            ..BandChart::default()
        };
        let svg = check_files(&band_chart(&dir.path().join("band"), &spec).unwrap(), FIGURE_SIZE_PX);
        assert!(svg.matches("<polygon").count() >= 3, "one shaded band per group");
        assert!(svg.contains("line: median, band: 5th–95th percentile"));
        let mut bad = spec.clone();
        bad.groups[1].hi.pop();
        assert!(matches!(
            band_chart(&dir.path().join("x"), &bad),
            Err(PlotError::LengthMismatch { .. })
        ));
    }

    #[test]
    fn histogram_counts_every_finite_value() {
        let dir = tempfile::tempdir().unwrap();
        let a: Vec<f64> = (0..500).map(|i| (f64::from(i) * 0.618).fract() * 4.0 + 1.0).collect();
        let mut b: Vec<f64> = (0..300).map(|i| (f64::from(i) * 0.414).fract() * 3.0 + 2.5).collect();
        b.push(f64::NAN);
        let groups = vec![("design A".to_string(), a), ("design B".to_string(), b)];
        let p = histogram(&dir.path().join("hist"), "SEAT value", "SEAT (%)", &groups, 24).unwrap();
        let svg = check_files(&p, FIGURE_SIZE_PX);
        assert!(svg.contains("design A (n = 500)") && svg.contains("design B (n = 300)"));
        assert!(svg.contains("1 of 801 points not shown"));
        assert!(svg.contains("count per bin"));
    }

    fn pareto(k: usize, n: usize) -> ScatterMatrix {
        let points: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let t = (i as f64 + 0.5) / n as f64;
                (0..k)
                    .map(|j| ((t + 0.37 * j as f64) * std::f64::consts::PI).sin().abs() * (10.0 + j as f64))
                    .collect()
            })
            .collect();
        ScatterMatrix {
            title: "Pareto front".into(),
            labels: (0..k)
                .map(|j| format!("objective {} (unit {})", j + 1, j + 1))
                .collect(),
            colour_by: Some(ColourBy {
                label: "foam thickness t (mm)".into(),
                values: (0..n).map(|i| 40.0 + 60.0 * i as f64 / n as f64).collect(),
            }),
            points,
        }
    }

    #[test]
    fn scatter_matrix_has_one_panel_per_pair() {
        let dir = tempfile::tempdir().unwrap();
        for (k, size) in [(2, FIGURE_SIZE_PX), (3, TALL_FIGURE_SIZE_PX), (4, TALL_FIGURE_SIZE_PX)] {
            let spec = pareto(k, 60);
            let svg = check_files(
                &scatter_matrix(&dir.path().join(format!("pm{k}")), &spec).unwrap(),
                size,
            );
            let frames = svg
                .split("<rect")
                .skip(1)
                .filter(|el| el.contains("stroke=\"#404040\""))
                .count();
            // k(k-1)/2 panels plus the colour bar's outline.
            assert_eq!(frames, k * (k - 1) / 2 + 1, "k = {k}");
            assert!(svg.matches("<circle").count() >= 60 * k * (k - 1) / 2);
            assert!(svg.contains("foam thickness t (mm)"));
        }
    }

    #[test]
    fn scatter_colours_follow_the_colour_variable() {
        let dir = tempfile::tempdir().unwrap();
        let spec = ScatterChart {
            title: "Trade-off".into(),
            x_label: "SEAT (%)".into(),
            y_label: "cushion mass m (kg)".into(),
            x: vec![60.0, 70.0, 80.0, f64::NAN],
            y: vec![3.0, 2.0, 1.5, 1.0],
            colour_by: Some(ColourBy {
                label: "thickness (mm)".into(),
                values: vec![0.0, 0.5, f64::NAN, 1.0],
            }),
            ..ScatterChart::default()
        };
        let svg = check_files(&scatter(&dir.path().join("sc"), &spec).unwrap(), FIGURE_SIZE_PX);
        let lo = colour_scale(0.0);
        assert!(svg.contains(&format!("fill=\"#{:02X}{:02X}{:02X}\"", lo.0, lo.1, lo.2)));
        assert!(svg.contains("1 of 4 points not shown"));
        assert!(svg.contains("1 points without a colour value drawn grey"));
        let bad = ScatterChart { y: vec![1.0], ..spec };
        assert!(matches!(
            scatter(&dir.path().join("x"), &bad),
            Err(PlotError::LengthMismatch { .. })
        ));
    }

    fn sobol_bars() -> BarChart {
        let categories: Vec<String> = ["foam density", "thickness", "body mass", "damping ratio", "preload"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let s1 = [0.42, 0.25, 0.12, 0.05, -0.01];
        let st = [0.55, 0.33, 0.18, 0.07, 0.02];
        let group = |name: &str, v: &[f64]| BarGroup {
            name: name.into(),
            values: v.to_vec(),
            lo: v.iter().map(|x| x - 0.04).collect(),
            hi: v.iter().map(|x| x + 0.05).collect(),
        };
        BarChart {
            title: "Sobol indices of SEAT".into(),
            x_label: "input".into(),
            y_label: "Sobol index (-)".into(),
            categories,
            groups: vec![group("S1 (first order)", &s1), group("ST (total)", &st)],
        }
    }

    #[test]
    fn bar_chart_draws_bars_and_error_bars() {
        let dir = tempfile::tempdir().unwrap();
        let spec = sobol_bars();
        let svg = check_files(
            &bar_chart_with_errors(&dir.path().join("sobol"), &spec).unwrap(),
            FIGURE_SIZE_PX,
        );
        // 10 bars plus legend patches; 3 strokes per error bar.
        let (r, g, b) = series_colour(0);
        assert!(svg.matches(&format!("fill=\"#{r:02X}{g:02X}{b:02X}\"")).count() >= 5);
        assert_eq!(polylines(&svg, "#222222").len(), 30);
        for c in &spec.categories {
            assert!(svg.contains(c.as_str()));
        }
        let mut bad = spec.clone();
        bad.groups[0].lo.pop();
        assert!(matches!(
            bar_chart_with_errors(&dir.path().join("x"), &bad),
            Err(PlotError::LengthMismatch { .. })
        ));
    }

    fn sobol_map() -> Heatmap {
        let x: Vec<f64> = (0..60).map(|i| 0.5 * 1.07f64.powi(i)).collect();
        let rows = ["foam density", "thickness", "body mass", "damping ratio"];
        let values = rows
            .iter()
            .enumerate()
            .map(|(r, _)| {
                x.iter()
                    .map(|&f| {
                        let centre = 2.0 + 3.0 * r as f64;
                        (-((f / centre).ln()).powi(2)).exp() * (0.9 - 0.15 * r as f64)
                    })
                    .collect()
            })
            .collect();
        Heatmap {
            title: "First-order Sobol index by frequency".into(),
            x_label: "frequency f (Hz)".into(),
            y_label: "input".into(),
            log_x: true,
            x,
            row_labels: rows.iter().map(|s| s.to_string()).collect(),
            values,
            colour_label: "S1 (-)".into(),
            value_range: Some((0.0, 1.0)),
        }
    }

    #[test]
    fn heatmap_fills_one_cell_per_value() {
        let dir = tempfile::tempdir().unwrap();
        let mut spec = sobol_map();
        spec.values[1][3] = f64::NAN;
        let svg = check_files(&heatmap(&dir.path().join("map"), &spec).unwrap(), FIGURE_SIZE_PX);
        let filled = svg
            .split("<rect")
            .skip(1)
            .filter(|el| el.contains("stroke=\"none\""))
            .count();
        assert!(filled >= 4 * 60, "{filled} filled rects");
        assert!(svg.contains("grey cells: no value (1 of 240)"));
        for r in &spec.row_labels {
            assert!(svg.contains(r.as_str()));
        }
    }

    #[test]
    fn text_is_escaped_in_svg() {
        let dir = tempfile::tempdir().unwrap();
        let mut spec = peak_chart();
        spec.title = "a < b & c".into();
        let svg = check_files(&line_chart(&dir.path().join("esc"), &spec).unwrap(), FIGURE_SIZE_PX);
        assert!(svg.contains("a &lt; b &amp; c"));
    }

    #[test]
    fn stem_with_dots_keeps_its_name() {
        let dir = tempfile::tempdir().unwrap();
        let paths = line_chart(&dir.path().join("sub/run.v2"), &peak_chart()).unwrap();
        assert_eq!(paths[0].file_name().unwrap(), "run.v2.svg");
        assert_eq!(paths[1].file_name().unwrap(), "run.v2.png");
        let leftovers: Vec<_> = fs::read_dir(dir.path().join("sub"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    }

    #[test]
    fn linear_ticks_are_nice_numbers() {
        let t = linear_ticks(0.5, 20.0, 8);
        let v: Vec<f64> = t.major.iter().map(|p| p.0).collect();
        assert_eq!(v, vec![2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0]);
        assert_eq!(t.major[1].1, "5.0");
        let t = linear_ticks(-0.03, 0.61, 6);
        let labels: Vec<&str> = t.major.iter().map(|p| p.1.as_str()).collect();
        assert_eq!(labels, vec!["0.0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6"]);
        assert_eq!(nice_step(2.6, 5), 0.5);
        let t = linear_ticks(-1.0e-3, 1.0e-3, 4);
        assert!(t.major.iter().any(|p| p.1 == "0.0000" || p.1 == "0"), "{t:?}");
        assert_eq!(format_linear(2.5e7, 5e6, 0), "2.5e7");
    }

    #[test]
    fn log_ticks_label_decades() {
        let t = log_ticks(0.5, 200.0, 8);
        let labels: Vec<&str> = t.major.iter().map(|p| p.1.as_str()).collect();
        assert_eq!(labels, vec!["1", "10", "100"]);
        assert!(t.minor.contains(&0.5) && t.minor.iter().any(|v| (v - 20.0).abs() < 1e-9));
        // Under one decade the 1-2-5 values are labelled.
        let t = log_ticks(1.5, 9.0, 8);
        let labels: Vec<&str> = t.major.iter().map(|p| p.1.as_str()).collect();
        assert_eq!(labels, vec!["2", "3", "4", "5", "6", "7", "8", "9"]);
        // Up to about 2.5 decades: 1-2-5.
        let t = log_ticks(0.8, 30.0, 8);
        let labels: Vec<&str> = t.major.iter().map(|p| p.1.as_str()).collect();
        assert_eq!(labels, vec!["1", "2", "5", "10", "20"]);
        // Many decades: every other decade labelled, the rest keep their grid line.
        let t = log_ticks(0.1, 1.0e6, 4);
        let labels: Vec<&str> = t.major.iter().map(|p| p.1.as_str()).collect();
        assert_eq!(labels, vec!["0.1", "", "10", "", "1000", "", "100000", ""]);
        assert_eq!(format_log(0.02), "0.02");
        assert_eq!(format_log(1e-6), "1e-6");
    }

    #[test]
    fn frame_maps_data_to_pixels() {
        let f = PlotFrame {
            area: PixelRect {
                left: 100,
                top: 50,
                right: 900,
                bottom: 450,
            },
            x: Axis {
                lo: 1.0,
                hi: 100.0,
                log: true,
            },
            y: Axis {
                lo: -1.0,
                hi: 1.0,
                log: false,
            },
        };
        assert!((f.x_px(10.0) - 500.0).abs() < 1e-9);
        assert!((f.y_px(0.0) - 250.0).abs() < 1e-9);
        assert_eq!(f.to_px(100.0, 1.0), (900, 50));
    }

    #[test]
    fn fit_axis_pads_and_handles_degenerate_ranges() {
        let a = fit_axis([1.0, 3.0, f64::NAN], false, 0.05, 0.05);
        assert!((a.lo - 0.9).abs() < 1e-12 && (a.hi - 3.1).abs() < 1e-12);
        let a = fit_axis([2.0, 2.0], false, 0.05, 0.05);
        assert!(a.lo < 2.0 && a.hi > 2.0);
        let a = fit_axis([-1.0, 0.0], true, 0.0, 0.0);
        assert_eq!((a.lo, a.hi), (1.0, 10.0));
    }

    #[test]
    fn long_labels_are_cut_to_fit() {
        ensure_font().unwrap();
        let long = "a very long series name that would push the legend across the whole figure";
        let cut = ellipsize(long, LEGEND_FONT_PX, 200);
        assert!(cut.ends_with('…') && cut.len() < long.len());
        assert!(text_width(&cut, LEGEND_FONT_PX) <= 200);
        assert_eq!(ellipsize("short", LEGEND_FONT_PX, 200), "short");
    }

    #[test]
    fn halving_averages_two_by_two_blocks() {
        // 4×2 pixels: a flat red block, then a block of two black and two white pixels.
        let mut big = Vec::new();
        for _ in 0..2 {
            big.extend_from_slice(&[255, 0, 0, 255, 0, 0, 0, 0, 0, 255, 255, 255]);
        }
        assert_eq!(halve(&big, 2, 1), vec![255, 0, 0, 128, 128, 128]);
    }

    #[test]
    fn colour_scale_runs_dark_to_light() {
        let lum = |c: RGBColor| 0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2);
        let samples: Vec<f64> = (0..=10).map(|i| lum(colour_scale(f64::from(i) / 10.0))).collect();
        assert!(samples.windows(2).all(|w| w[1] > w[0]), "{samples:?}");
    }
}
