//! Figures for design reviews: line, stacked line, percentile band, histogram, scatter (single and
//! pairwise matrix), grouped bars with error bars, and heatmap charts.
//!
//! **Plain data in.** Every function takes plain data: slices and vectors of numbers, strings,
//! numbers, and this module's own small description structs ([`LineChart`], [`Series`],
//! [`BandChart`], [`ScatterMatrix`], [`BarChart`], [`Heatmap`], …). The plot layer imports no
//! seatopt model, study or result type (nothing from `crate::` outside this folder; its only
//! dependencies are std, plotters and thiserror), so it knows nothing of what it draws; turning
//! results into these structs is the job of [`crate::output::figures`]. Keep it that way.
//!
//! Every chart function writes the same figure twice, as `<stem>.svg` (vector, for the HTML report
//! and for editing) and `<stem>.png` (raster, for slides and Markdown), and returns the two paths in
//! that order. Each file is written to a hidden temporary name in the destination folder and renamed
//! into place, so a reader never sees a half-written figure.
//!
//! Axes, ticks, grid, legend and colour bars are laid out here, on top of plotters' drawing
//! primitives, so that the geometry is known exactly: [`PlotFrame`] maps a data point to the pixel
//! it is drawn at, `px = left + (a(x) - a(lo)) / (a(hi) - a(lo)) · (right - left)` with `a = log10`
//! on a logarithmic axis and the identity otherwise (and likewise for y, counted from the bottom).
//! The same mapping draws the figure and checks it in the tests.
//!
//! Values that cannot be drawn (NaN, ±inf, and values ≤ 0 on a logarithmic axis) are skipped: a
//! line is broken at them rather than joined across, and a note in the figure's lower right corner
//! says how many points are not shown. A chart with nothing to draw still gets its axes and a note
//! "no finite data to plot" instead of failing. Malformed input (mismatched lengths, zero bins,
//! ragged rows) is an error naming the offending value.
//!
//! Text is drawn with DejaVu Sans, embedded in the binary (`src/output/fonts/DejaVuSans.ttf`,
//! Bitstream Vera licence, see `src/output/fonts/LICENSE-DejaVu.txt`) and registered with plotters'
//! `ab_glyph` renderer, so PNG output needs no system font library. SVG text asks for
//! `DejaVu Sans, Verdana, sans-serif`. The PNG is drawn at 2× and averaged down, so its lines and
//! edges are anti-aliased.
//!
//! Units: every size here is in pixels of the 1000 px wide canvas; data units are whatever the caller
//! states in the axis labels, e.g. `"frequency f (Hz)"`.
//!
//! Files, by what they own:
//!
//! - `error.rs`: [`PlotError`], and the drawing failure it is built from;
//! - `frame.rs`: canvas sizes, pixel rectangles, axes, the data-to-pixel mapping, axis fitting and
//!   the margins around a plot area;
//! - `ticks.rs`: tick choice and number formatting on linear and logarithmic axes;
//! - `text.rs`: the embedded font, font sizes and text measurement;
//! - `style.rs`: palette, ink and grid colours, line width;
//! - `canvas.rs`: the drawing primitives on a plotters backend;
//! - `render.rs`: the figure trait, SVG and anti-aliased raster rendering, atomic file writing;
//! - `decor.rs`: grid, axis frame, tick and axis labels, title and notes of a panel;
//! - `legend.rs`: legend entries, size and placement clear of the data;
//! - `colour_bar.rs`: the sequential colour scale and its colour bar;
//! - `xy.rs`: XY panels (runs of points, bands, histogram steps, markers) and their stacked layout;
//! - the charts: `line.rs` ([`line_chart`], [`stacked_line_chart`], [`line_chart_frame`]), `band.rs`
//!   ([`band_chart`]), `histogram.rs` ([`histogram()`]), `scatter.rs` ([`scatter()`],
//!   [`scatter_matrix`]), `bar.rs` ([`bar_chart_with_errors`]), `heatmap.rs` ([`heatmap()`]).

mod band;
mod bar;
mod canvas;
mod colour_bar;
mod decor;
mod error;
mod frame;
mod heatmap;
mod histogram;
mod legend;
mod line;
mod render;
mod scatter;
mod style;
#[cfg(test)]
mod testing;
mod text;
mod ticks;
mod xy;

pub use band::{Band, BandChart, band_chart};
pub use bar::{BarChart, BarGroup, bar_chart_with_errors};
pub use error::PlotError;
pub use frame::{Axis, FIGURE_SIZE_PX, PixelRect, PlotFrame, TALL_FIGURE_SIZE_PX};
pub use heatmap::{Heatmap, heatmap};
pub use histogram::histogram;
pub use line::{LineChart, Marker, Series, line_chart, line_chart_frame, stacked_line_chart};
pub use scatter::{ColourBy, ScatterChart, ScatterMatrix, scatter, scatter_matrix};
pub use style::series_colour;
