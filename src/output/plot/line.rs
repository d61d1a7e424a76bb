//! Line charts: a [`LineChart`] of named [`Series`] and labelled [`Marker`]s, drawn alone
//! ([`line_chart`]) or as two panels sharing the x axis ([`stacked_line_chart`]);
//! [`line_chart_frame`] gives the pixel mapping of a drawn chart.

use std::path::{Path, PathBuf};

use super::error::PlotError;
use super::frame::{FIGURE_SIZE_PX, PlotFrame, TALL_FIGURE_SIZE_PX, accepts};
use super::legend::{LegendEntry, Swatch};
use super::render::write_figure;
use super::style::palette;
use super::text::ensure_font;
use super::xy::{XyContent, XyFigure, XyPart, layout_xy, runs};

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

pub(super) fn line_figure(spec: &LineChart) -> Result<XyFigure, PlotError> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::plot::render::render_rgb;
    use crate::output::plot::style::series_colour;
    use crate::output::plot::testing::{attr, check_files, peak_chart, polylines};
    use crate::output::plot::xy::xy_obstacles;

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
}
