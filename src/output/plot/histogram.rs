//! Histograms: overlaid translucent step areas, one per group, over common bin edges spanning all
//! finite values ([`histogram`]).

use std::path::{Path, PathBuf};

use plotters::style::Color;

use super::error::PlotError;
use super::frame::FIGURE_SIZE_PX;
use super::legend::{LegendEntry, Swatch};
use super::render::write_figure;
use super::style::palette;
use super::text::ensure_font;
use super::xy::{XyContent, XyPart, layout_xy};

/// Draws overlaid histograms (one translucent step area per group, common bin edges spanning all
/// finite values) to `<stem>.svg`/`.png`. The y axis is the count per bin; legend entries give
/// each group's number of finite values.
pub fn histogram(
    stem: &Path,
    title: &str,
    x_label: &str,
    groups: &[(String, Vec<f64>)],
    bins: usize,
) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    if bins == 0 {
        return Err(PlotError::InvalidBins(bins));
    }
    let finite = || {
        groups
            .iter()
            .flat_map(|(_, v)| v.iter().copied().filter(|x| x.is_finite()))
    };
    let mut content = XyContent::default();
    let lo = finite().fold(f64::INFINITY, f64::min);
    let hi = finite().fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() {
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, hi + 0.5) };
        let width = (hi - lo) / bins as f64;
        let edges: Vec<f64> = (0..=bins)
            .map(|i| if i == bins { hi } else { lo + width * i as f64 })
            .collect();
        for (gi, (name, values)) in groups.iter().enumerate() {
            let colour = palette(gi);
            let mut counts = vec![0.0; bins];
            let mut n = 0usize;
            for &v in values.iter().filter(|v| v.is_finite()) {
                let k = (((v - lo) / width).floor().max(0.0) as usize).min(bins - 1);
                counts[k] += 1.0;
                n += 1;
            }
            content.legend.push(LegendEntry::new(
                &format!("{name} (n = {n})"),
                Swatch::Patch {
                    fill: colour.mix(0.28),
                    edge: colour,
                },
            ));
            content.steps.push((colour, edges.clone(), counts));
        }
    }
    content.total = groups.iter().map(|(_, v)| v.len()).sum();
    content.skipped = groups
        .iter()
        .map(|(_, v)| v.iter().filter(|x| !x.is_finite()).count())
        .sum();
    let part = XyPart {
        content,
        x_label: x_label.to_string(),
        y_label: "count per bin".to_string(),
    };
    write_figure(stem, &layout_xy(FIGURE_SIZE_PX, title, vec![part]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::plot::testing::check_files;

    #[test]
    fn histogram_counts_every_finite_value() {
        let dir = tempfile::tempdir().unwrap();
        let a: Vec<f64> = (0..500).map(|i| (f64::from(i) * 0.618).fract() * 4.0 + 1.0).collect();
        let mut b: Vec<f64> = (0..300).map(|i| (f64::from(i) * 0.414).fract() * 3.0 + 2.5).collect();
        b.push(f64::NAN);
        let groups = vec![("design A".to_string(), a), ("design B".to_string(), b)];
        let p = histogram(&dir.path().join("hist"), "SEAT value", "SEAT (%)", &groups, 24).unwrap();
        let svg = check_files(&p, FIGURE_SIZE_PX);
        assert!(svg.contains("design A (n = 500)") && svg.contains("design B (n = 300)"));
        assert!(svg.contains("1 of 801 points not shown"));
        assert!(svg.contains("count per bin"));
    }
}
