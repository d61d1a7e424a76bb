//! Plot-area geometry: the canvas sizes, [`PixelRect`], [`Axis`] and [`PlotFrame`], which maps a data
//! point to the pixel it is drawn at,
//!
//! ```text
//!     px = left + (a(x) − a(lo)) / (a(hi) − a(lo)) · (right − left)
//! ```
//!
//! with `a = log10` on a logarithmic axis and the identity otherwise (and likewise for y, counted
//! from the bottom); fitting an axis to the drawable values; and the margins a plot area leaves for
//! the title band, tick marks, tick labels and axis labels.
//!
//! Units: canvas pixels (of the 1000 px wide canvas); data units are the caller's.

use super::text::{AXIS_LABEL_FONT_PX, TICK_FONT_PX};

/// Canvas of the single-panel charts, in pixels (width, height).
pub const FIGURE_SIZE_PX: (u32, u32) = (1000, 600);
/// Canvas of [`stacked_line_chart`](super::stacked_line_chart) and of scatter matrices with three
/// or more objectives.
pub const TALL_FIGURE_SIZE_PX: (u32, u32) = (1000, 820);

// Layout, in pixels.
pub(super) const PAD_PX: i32 = 12;
pub(super) const TITLE_BAND_PX: i32 = 52;
pub(super) const TOP_PAD_PX: i32 = 10;
pub(super) const RIGHT_PAD_PX: i32 = 30;
pub(super) const TICK_LEN_PX: i32 = 6;
pub(super) const PANEL_GAP_PX: i32 = 22;
pub(super) const MATRIX_GAP_PX: i32 = 14;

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

    pub(super) fn intersects(&self, o: &PixelRect) -> bool {
        self.left <= o.right && o.left <= self.right && self.top <= o.bottom && o.top <= self.bottom
    }

    pub(super) fn contains(&self, (x, y): (i32, i32)) -> bool {
        x >= self.left && x <= self.right && y >= self.top && y <= self.bottom
    }

    pub(super) fn inflate(&self, d: i32) -> PixelRect {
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

pub(super) fn accepts(log: bool, v: f64) -> bool {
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

pub(super) fn round_px(v: f64) -> i32 {
    // Clamp far-off values so that integer conversion stays meaningful.
    v.clamp(-1.0e6, 1.0e6).round() as i32
}

/// Fits an axis to the drawable values, padded by fractions of the span on each side (in log10
/// space on a log axis). Without drawable values the axis is [0, 1] (or [1, 10] when logarithmic).
pub(super) fn fit_axis(values: impl IntoIterator<Item = f64>, log: bool, pad_lo: f64, pad_hi: f64) -> Axis {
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

/// Space needed left of a plot area: axis label, tick labels `tick_label_w` wide, tick marks.
pub(super) fn left_margin(tick_label_w: i32, has_label: bool) -> i32 {
    let label = if has_label { AXIS_LABEL_FONT_PX as i32 + 10 } else { 0 };
    PAD_PX + label + tick_label_w + 8 + TICK_LEN_PX
}

/// Centre column of the rotated y-axis label (flush with the figure's left padding).
pub(super) fn y_label_centre_x() -> i32 {
    PAD_PX + AXIS_LABEL_FONT_PX as i32 / 2
}

/// Space needed below a plot area: tick marks, tick labels, axis label.
pub(super) fn bottom_margin(has_tick_labels: bool, has_label: bool) -> i32 {
    let ticks = if has_tick_labels { 4 + TICK_FONT_PX as i32 } else { 0 };
    let label = if has_label { 8 + AXIS_LABEL_FONT_PX as i32 } else { 0 };
    TICK_LEN_PX + ticks + label + PAD_PX
}

pub(super) fn x_label_top(plot_bottom: i32, has_tick_labels: bool) -> i32 {
    plot_bottom
        + TICK_LEN_PX
        + if has_tick_labels {
            4 + TICK_FONT_PX as i32 + 8
        } else {
            6
        }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
