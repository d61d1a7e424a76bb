//! Grouped bar charts with error bars ([`BarChart`] of [`BarGroup`]s, drawn by
//! [`bar_chart_with_errors`]): for each category one bar per group, side by side, e.g. the first-order
//! and total Sobol' indices of each input.

use std::path::{Path, PathBuf};

use plotters::backend::DrawingBackend;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{Color, RGBColor};

use super::canvas::{Anchor, Canvas};
use super::decor::{Decor, draw_axes, draw_empty_note, draw_grid, draw_note, draw_title, note_band_px, skipped_note};
use super::error::{DrawFail, PlotError};
use super::frame::{
    Axis, FIGURE_SIZE_PX, PAD_PX, PixelRect, PlotFrame, RIGHT_PAD_PX, TICK_LEN_PX, TITLE_BAND_PX, TOP_PAD_PX, fit_axis,
    left_margin, round_px, y_label_centre_x,
};
use super::legend::{LegendEntry, Obstacles, Swatch, draw_legend, legend_size, resolve_legends};
use super::render::{Figure, write_figure};
use super::style::{AXIS_INK, INK, mix_with_black, palette};
use super::text::{AXIS_LABEL_FONT_PX, TICK_FONT_PX, ellipsize, ensure_font, text_width};
use super::ticks::{Ticks, linear_ticks, tick_target};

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

/// Longest category label, in pixels; longer names are cut with "…".
const CATEGORY_LABEL_MAX_PX: i32 = 200;

/// Per category: the bar value and its error bar (lo, hi), if any.
type BarValues = Vec<(f64, Option<(f64, f64)>)>;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::plot::style::series_colour;
    use crate::output::plot::testing::{check_files, polylines};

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
}
