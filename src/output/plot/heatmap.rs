//! Heatmaps: a matrix of values, one row per named item and one column per position along x,
//! coloured on the sequential colour scale with a colour bar ([`Heatmap`], [`heatmap`]).

use std::path::{Path, PathBuf};

use plotters::backend::DrawingBackend;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{Color, RGBColor};

use super::canvas::{Anchor, Canvas};
use super::colour_bar::{ColourBar, colour_bar, colour_bar_column_px, colour_scale, draw_colour_bar, value_range};
use super::decor::{Decor, draw_axes, draw_empty_note, draw_note, draw_title, note_band_px};
use super::error::{DrawFail, PlotError};
use super::frame::{
    Axis, FIGURE_SIZE_PX, PixelRect, PlotFrame, TICK_LEN_PX, TITLE_BAND_PX, TOP_PAD_PX, accepts, bottom_margin,
    left_margin, round_px, x_label_top, y_label_centre_x,
};
use super::render::{Figure, write_figure};
use super::style::{AXIS_INK, INK, MISSING_CELL};
use super::text::{TICK_FONT_PX, ellipsize, ensure_font, text_width};
use super::ticks::{Ticks, axis_ticks, linear_ticks, tick_target};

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

/// Longest row label, in pixels; longer labels are cut with "…".
const ROW_LABEL_MAX_PX: i32 = 260;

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
    use crate::output::plot::testing::check_files;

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
}
