//! The sequential colour scale (viridis-like: perceptually ordered, dark to light, readable in grey
//! print), the colour bar that shows it beside scatter plots and heatmaps, and the finite value
//! range it spans.

use plotters::backend::DrawingBackend;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{Color, RGBColor};

use super::canvas::{Anchor, Canvas};
use super::error::DrawFail;
use super::frame::{Axis, PAD_PX, PixelRect, TICK_LEN_PX, round_px};
use super::style::{AXIS_INK, INK};
use super::text::{AXIS_LABEL_FONT_PX, TICK_FONT_PX, fit_font};
use super::ticks::{Ticks, linear_ticks, tick_target};

/// Viridis-like sequential scale (perceptually ordered, readable in grey print): `t` in [0, 1].
pub(super) fn colour_scale(t: f64) -> RGBColor {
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

pub(super) struct ColourBar {
    bar: PixelRect,
    lo: f64,
    hi: f64,
    ticks: Ticks,
    label: String,
    label_x: i32,
}

const COLOUR_BAR_WIDTH_PX: i32 = 20;

/// Width a colour bar column needs right of the plots, for a value range `lo..hi`.
pub(super) fn colour_bar_column_px(ticks: &Ticks, has_label: bool) -> i32 {
    let label = if has_label { AXIS_LABEL_FONT_PX as i32 + 12 } else { 0 };
    18 + COLOUR_BAR_WIDTH_PX + TICK_LEN_PX + 6 + ticks.max_label_width() + label + PAD_PX
}

pub(super) fn colour_bar(lo: f64, hi: f64, label: &str, top: i32, bottom: i32, column_left: i32) -> ColourBar {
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

pub(super) fn draw_colour_bar<DB: DrawingBackend>(c: &Canvas<'_, DB>, cb: &ColourBar) -> Result<(), DrawFail> {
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
pub(super) fn value_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_scale_runs_dark_to_light() {
        let lum = |c: RGBColor| 0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2);
        let samples: Vec<f64> = (0..=10).map(|i| lum(colour_scale(f64::from(i) / 10.0))).collect();
        assert!(samples.windows(2).all(|w| w[1] > w[0]), "{samples:?}");
    }
}
