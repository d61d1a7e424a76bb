//! Band charts: median lines over shaded `lo`–`hi` bands, one colour per group ([`BandChart`] of
//! [`Band`]s, drawn by [`band_chart`]).

use std::path::{Path, PathBuf};

use plotters::style::RGBColor;

use super::error::PlotError;
use super::frame::{FIGURE_SIZE_PX, accepts};
use super::legend::{LegendEntry, Swatch};
use super::render::write_figure;
use super::style::palette;
use super::text::ensure_font;
use super::xy::{XyContent, XyPart, layout_xy, runs};

/// One group of a [`BandChart`]: a median curve and the band between `lo` and `hi` (e.g. the 5th
/// and 95th percentiles of a population), all on the same `x`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Band {
    pub name: String,
    pub x: Vec<f64>,
    pub median: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

/// Median lines with shaded bands, one colour per group.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BandChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    /// What the shaded band is, e.g. `"5th–95th percentile"`; shown in the legend.
    pub band_label: String,
    pub groups: Vec<Band>,
}

/// Draws median lines with shaded `lo`–`hi` bands, one colour per group, to `<stem>.svg`/`.png`.
/// A point enters the band only where x, lo and hi are all drawable, and the median line only where
/// x and the median are.
pub fn band_chart(stem: &Path, spec: &BandChart) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let mut content = XyContent {
        log_x: spec.log_x,
        log_y: spec.log_y,
        ..XyContent::default()
    };
    for (i, g) in spec.groups.iter().enumerate() {
        for (what, v) in [("median", &g.median), ("lo", &g.lo), ("hi", &g.hi)] {
            if v.len() != g.x.len() {
                return Err(PlotError::LengthMismatch {
                    what: format!("{what} of band `{}` in chart `{}`", g.name, spec.title),
                    expected: g.x.len(),
                    found: v.len(),
                });
            }
        }
        let colour = palette(i);
        let ok_x = |x: f64| accepts(spec.log_x, x);
        let ok_y = |y: f64| accepts(spec.log_y, y);
        let (band_runs, _) = runs((0..g.x.len()).map(|k| {
            let (x, lo, hi) = (g.x[k], g.lo[k], g.hi[k]);
            (ok_x(x) && ok_y(lo) && ok_y(hi)).then_some((x, lo, hi))
        }));
        let (line_runs, skipped) =
            runs((0..g.x.len()).map(|k| (ok_x(g.x[k]) && ok_y(g.median[k])).then_some((g.x[k], g.median[k]))));
        content.skipped += skipped;
        content.total += g.x.len();
        content.bands.push((colour, band_runs));
        content.lines.push((colour, line_runs));
        content.legend.push(LegendEntry::new(&g.name, Swatch::Band(colour)));
    }
    if !spec.band_label.is_empty() && !spec.groups.is_empty() {
        let label = format!("line: median, band: {}", spec.band_label);
        content
            .legend
            .push(LegendEntry::new(&label, Swatch::Band(RGBColor(0x80, 0x80, 0x80))));
    }
    let part = XyPart {
        content,
        x_label: spec.x_label.clone(),
        y_label: spec.y_label.clone(),
    };
    write_figure(stem, &layout_xy(FIGURE_SIZE_PX, &spec.title, vec![part]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::plot::testing::check_files;

    #[test]
    fn band_chart_draws_bands_and_medians() {
        let dir = tempfile::tempdir().unwrap();
        let f: Vec<f64> = (0..200).map(|i| 0.5 * 1.02f64.powi(i)).collect();
        let groups = (0..3)
            .map(|g| {
                let fn_hz = 4.0 + 1.5 * f64::from(g);
                let med: Vec<f64> = f
                    .iter()
                    .map(|&f| 60.0 / (1.0 + ((f - fn_hz) / 2.0).powi(2)) + 20.0)
                    .collect();
                Band {
                    name: format!("design {}", g + 1),
                    x: f.clone(),
                    lo: med.iter().map(|m| 0.8 * m).collect(),
                    hi: med.iter().map(|m| 1.25 * m).collect(),
                    median: med,
                }
            })
            .collect();
        let spec = BandChart {
            title: "Apparent mass over the population".into(),
            x_label: "frequency f (Hz)".into(),
            y_label: "apparent mass |M| (kg)".into(),
            log_x: true,
            band_label: "5th–95th percentile".into(),
            groups,
            ..BandChart::default()
        };
        let svg = check_files(&band_chart(&dir.path().join("band"), &spec).unwrap(), FIGURE_SIZE_PX);
        assert!(svg.matches("<polygon").count() >= 3, "one shaded band per group");
        assert!(svg.contains("line: median, band: 5th–95th percentile"));
        let mut bad = spec.clone();
        bad.groups[1].hi.pop();
        assert!(matches!(
            band_chart(&dir.path().join("x"), &bad),
            Err(PlotError::LengthMismatch { .. })
        ));
    }
}
