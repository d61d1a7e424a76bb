//! Legends: entries (a swatch and a label cut to fit), the size of their box, and its placement:
//! the first corner (then edge middle) of the plot area where the box covers no drawn data
//! ([`Obstacles`]); when a panel has no such spot, every plot area is narrowed and the legends go in
//! the column freed at the right.

use plotters::backend::DrawingBackend;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{Color, RGBAColor, RGBColor, WHITE};

use super::canvas::{Anchor, Canvas};
use super::error::DrawFail;
use super::frame::{PixelRect, PlotFrame};
use super::style::{INK, LEGEND_EDGE, LINE_WIDTH_PX};
use super::text::{LEGEND_FONT_PX, ellipsize, text_width};

// Legend box layout, in pixels.
const LEGEND_INSET_PX: i32 = 10;
const LEGEND_PAD_PX: i32 = 8;
const LEGEND_ROW_PX: i32 = 24;
const LEGEND_SWATCH_PX: i32 = 30;

#[derive(Clone, Debug)]
pub(super) enum Swatch {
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
pub(super) struct LegendEntry {
    pub(super) label: String,
    pub(super) swatch: Swatch,
}

/// Longest legend text, in pixels; longer labels are cut with "…".
const LEGEND_TEXT_MAX_PX: i32 = 380;

impl LegendEntry {
    pub(super) fn new(label: &str, swatch: Swatch) -> Self {
        LegendEntry {
            label: ellipsize(label, LEGEND_FONT_PX, LEGEND_TEXT_MAX_PX),
            swatch,
        }
    }
}

pub(super) fn legend_size(entries: &[LegendEntry]) -> (i32, i32) {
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
pub(super) struct Obstacles {
    pub(super) points: Vec<(i32, i32)>,
    pub(super) rects: Vec<PixelRect>,
}

impl Obstacles {
    /// Adds a drawn polyline, sampled every 2 px along each segment.
    pub(super) fn add_polyline(&mut self, pts: &[(i32, i32)]) {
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

    pub(super) fn hits(&self, r: &PixelRect) -> bool {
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

pub(super) fn draw_legend<DB: DrawingBackend>(
    c: &Canvas<'_, DB>,
    at: PixelRect,
    entries: &[LegendEntry],
) -> Result<(), DrawFail> {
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
pub(super) fn resolve_legends(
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

#[cfg(test)]
mod tests {
    use crate::output::plot::frame::FIGURE_SIZE_PX;
    use crate::output::plot::line::{LineChart, Series, line_figure};
    use crate::output::plot::text::ensure_font;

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
}
