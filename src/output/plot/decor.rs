//! What is drawn around a panel's plot area and across the figure: grid lines, the axis frame with
//! its tick marks and tick labels, the axis labels, the title, the note in the lower right corner
//! saying how many points are not shown, and the "no finite data to plot" note of an empty panel.

use plotters::backend::DrawingBackend;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{Color, WHITE};

use super::canvas::{Anchor, Canvas};
use super::error::DrawFail;
use super::frame::{PAD_PX, PixelRect, PlotFrame, TICK_LEN_PX, TITLE_BAND_PX, round_px};
use super::style::{AXIS_INK, GRID_MAJOR, GRID_MINOR, INK, NOTE_INK};
use super::text::{AXIS_LABEL_FONT_PX, EMPTY_FONT_PX, NOTE_FONT_PX, TICK_FONT_PX, TITLE_FONT_PX, fit_font, text_width};
use super::ticks::Ticks;

/// What is drawn around a panel's plot area.
#[derive(Clone, Debug, Default)]
pub(super) struct Decor {
    pub(super) x_ticks: Ticks,
    pub(super) y_ticks: Ticks,
    pub(super) x_tick_labels: bool,
    pub(super) y_tick_labels: bool,
    /// Axis label text and the pixel row of its top edge.
    pub(super) x_label: Option<(String, i32)>,
    /// Axis label text and the pixel column of its centre (the text reads bottom to top).
    pub(super) y_label: Option<(String, i32)>,
    pub(super) vertical_grid: bool,
    pub(super) horizontal_grid: bool,
}

pub(super) fn draw_grid<DB: DrawingBackend>(c: &Canvas<'_, DB>, f: &PlotFrame, d: &Decor) -> Result<(), DrawFail> {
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

pub(super) fn draw_axes<DB: DrawingBackend>(c: &Canvas<'_, DB>, f: &PlotFrame, d: &Decor) -> Result<(), DrawFail> {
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

pub(super) fn draw_title<DB: DrawingBackend>(c: &Canvas<'_, DB>, title: &str, width_px: i32) -> Result<(), DrawFail> {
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

pub(super) fn draw_note<DB: DrawingBackend>(
    c: &Canvas<'_, DB>,
    note: &str,
    size_px: (u32, u32),
) -> Result<(), DrawFail> {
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

pub(super) fn note_band_px(note: &Option<String>) -> i32 {
    if note.is_some() { NOTE_FONT_PX as i32 + 6 } else { 0 }
}

pub(super) fn draw_empty_note<DB: DrawingBackend>(c: &Canvas<'_, DB>, area: PixelRect) -> Result<(), DrawFail> {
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

pub(super) fn skipped_note(skipped: usize, total: usize, any_log: bool) -> Option<String> {
    (skipped > 0).then(|| {
        let why = if any_log {
            "non-finite, or ≤ 0 on a log axis"
        } else {
            "non-finite"
        };
        format!("{skipped} of {total} points not shown ({why})")
    })
}

#[cfg(test)]
mod tests {
    use crate::output::plot::band::{BandChart, band_chart};
    use crate::output::plot::bar::{BarChart, bar_chart_with_errors};
    use crate::output::plot::frame::FIGURE_SIZE_PX;
    use crate::output::plot::heatmap::{Heatmap, heatmap};
    use crate::output::plot::histogram::histogram;
    use crate::output::plot::line::{LineChart, Series, line_chart};
    use crate::output::plot::scatter::{ScatterChart, scatter};
    use crate::output::plot::testing::check_files;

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
}
