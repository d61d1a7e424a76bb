//! XY panels, shared by line, band and histogram charts: their content in data units (runs of
//! drawable points, broken where a point cannot be drawn; bands; histogram steps; markers), its
//! mapping to pixels and to legend obstacles, and the layout of one or more panels stacked on one
//! shared x axis.

use plotters::backend::DrawingBackend;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{Color, RGBColor, WHITE};

use super::canvas::{Anchor, Canvas};
use super::decor::{Decor, draw_axes, draw_empty_note, draw_grid, draw_note, draw_title, note_band_px, skipped_note};
use super::error::DrawFail;
use super::frame::{
    Axis, PAD_PX, PANEL_GAP_PX, PixelRect, PlotFrame, RIGHT_PAD_PX, TITLE_BAND_PX, TOP_PAD_PX, bottom_margin, fit_axis,
    left_margin, round_px, x_label_top, y_label_centre_x,
};
use super::legend::{LegendEntry, Obstacles, draw_legend, legend_size, resolve_legends};
use super::render::Figure;
use super::style::{INK, LINE_WIDTH_PX, mix_with_white};
use super::text::{MARKER_FONT_PX, text_width};
use super::ticks::{Ticks, axis_ticks, tick_target};

/// Runs of consecutive drawable (x, y) points; a line is broken between runs.
type XyRuns = Vec<Vec<(f64, f64)>>;
/// Runs of consecutive drawable (x, lo, hi) band points.
type BandRuns = Vec<Vec<(f64, f64, f64)>>;

#[derive(Clone, Debug, Default)]
pub(super) struct XyContent {
    pub(super) log_x: bool,
    pub(super) log_y: bool,
    /// Per series: its colour and its runs of drawable (x, y) points.
    pub(super) lines: Vec<(RGBColor, XyRuns)>,
    /// Per band: its colour and runs of drawable (x, lo, hi).
    pub(super) bands: Vec<(RGBColor, BandRuns)>,
    /// Per histogram group: its colour, bin edges and counts.
    pub(super) steps: Vec<(RGBColor, Vec<f64>, Vec<f64>)>,
    pub(super) markers: Vec<(f64, f64, String)>,
    pub(super) legend: Vec<LegendEntry>,
    pub(super) skipped: usize,
    pub(super) total: usize,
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
pub(super) fn runs<T: Copy>(items: impl Iterator<Item = Option<T>>) -> (Vec<Vec<T>>, usize) {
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

pub(super) fn xy_obstacles(content: &XyContent, f: &PlotFrame) -> Obstacles {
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

pub(super) struct XyPanel {
    pub(super) frame: PlotFrame,
    pub(super) decor: Decor,
    pub(super) content: XyContent,
    pub(super) legend: Option<PixelRect>,
}

pub(super) struct XyFigure {
    pub(super) size: (u32, u32),
    pub(super) title: String,
    pub(super) panels: Vec<XyPanel>,
    pub(super) note: Option<String>,
}

pub(super) struct XyPart {
    pub(super) content: XyContent,
    pub(super) x_label: String,
    pub(super) y_label: String,
}

/// Lays out one or more XY panels stacked vertically, sharing one x axis (taken from all panels'
/// data; logarithmic if the first panel's is).
pub(super) fn layout_xy(size: (u32, u32), title: &str, parts: Vec<XyPart>) -> XyFigure {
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
