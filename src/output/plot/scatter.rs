//! Scatter plots: a single scatter ([`ScatterChart`], [`scatter`]) and the pairwise matrix of k
//! objectives ([`ScatterMatrix`], [`scatter_matrix`]), points coloured by a continuous variable
//! ([`ColourBy`], with a colour bar) or all in the first palette colour.

use std::path::{Path, PathBuf};

use plotters::backend::DrawingBackend;
use plotters::style::{Color, RGBColor};

use super::canvas::Canvas;
use super::colour_bar::{ColourBar, colour_bar, colour_bar_column_px, colour_scale, draw_colour_bar, value_range};
use super::decor::{Decor, draw_axes, draw_empty_note, draw_grid, draw_note, draw_title, note_band_px, skipped_note};
use super::error::{DrawFail, PlotError};
use super::frame::{
    Axis, FIGURE_SIZE_PX, MATRIX_GAP_PX, PAD_PX, PixelRect, PlotFrame, RIGHT_PAD_PX, TALL_FIGURE_SIZE_PX,
    TITLE_BAND_PX, TOP_PAD_PX, accepts, bottom_margin, fit_axis, left_margin, x_label_top, y_label_centre_x,
};
use super::render::{Figure, write_figure};
use super::style::{NO_COLOUR_POINT, palette};
use super::text::ensure_font;
use super::ticks::{Ticks, axis_ticks, linear_ticks, tick_target};

const SCATTER_RADIUS_PX: i32 = 4;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::plot::testing::check_files;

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
}
