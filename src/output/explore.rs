//! The data behind a report's interactive views, and the one script that draws them.
//!
//! `report.html` stays one self-contained file: the static figures (SVG inlined, PNG beside) are
//! what prints and what the Markdown links; above them, each [`View`] is embedded as a JSON block
//! (`<script type="application/json">`, inert data) that the report's own script
//! (`explore.js`, embedded verbatim, no network and no libraries) draws in the browser:
//!
//! - [`View::Curves`] — line charts whose cases can be switched on and off (evaluate, simulate);
//!   a case hidden in one chart is hidden in all of them.
//! - [`View::Pareto`] — the front as a scatter (axes chosen from any design variable or objective),
//!   hover for the design, drag a rectangle to select, click to pin designs into a comparison
//!   table; a parallel-coordinates view of the same points follows the selection.
//! - [`View::Designs`] — every design of a monte-carlo study in a selector, by default the two
//!   best and the two worst by the p95 of the chosen objective (said in a note), with the
//!   histogram of each selected design drawn on demand from pre-binned counts.
//!
//! The script also makes every data table sortable by a click on its header.

use serde::Serialize;

/// The report's script (see the module docs).
pub const SCRIPT: &str = include_str!("explore.js");

/// One interactive view; serialised with `"view": "curves" | "pareto" | "designs"`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "view", rename_all = "lowercase")]
pub enum View {
    Curves(CurvesView),
    Pareto(ParetoView),
    Designs(DesignsView),
}

/// Curves with one toggle per case.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CurvesView {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Curve>,
}

/// One case's curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Curve {
    /// The case name (the toggle's label and the key shared between charts).
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

/// A Pareto front: one point per design, `values[k]` of `fields[k]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParetoView {
    pub fields: Vec<Field>,
    pub points: Vec<Point>,
    /// The fields on the scatter's axes at first (indices into `fields`).
    pub x: usize,
    pub y: usize,
}

/// A quantity of a point, labelled with its unit ("p95 peak apparent mass (kg)").
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Field {
    pub key: String,
    pub label: String,
}

/// One design on the front.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Point {
    /// How the design is named in the tooltip and the pinned table ("design 17").
    pub id: String,
    pub values: Vec<f64>,
}

/// Every design of a monte-carlo study and the histograms of its objectives.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignsView {
    pub designs: Vec<DesignEntry>,
    pub objectives: Vec<Histograms>,
}

/// A design: its name, a label with its variables, and per objective (in the order of
/// [`DesignsView::objectives`]) the median and the 95th percentile from designs.parquet.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignEntry {
    pub name: String,
    pub label: String,
    pub p50: Vec<f64>,
    pub p95: Vec<f64>,
}

/// One objective's histograms: common bin edges, and per design the sample count in each bin.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Histograms {
    pub key: String,
    pub label: String,
    pub edges: Vec<f64>,
    /// `counts[design][bin]`, `edges.len() - 1` bins per design.
    pub counts: Vec<Vec<u64>>,
}

impl Histograms {
    /// Bins every design's values on `bins` common bins spanning all finite values (non-finite
    /// values are not counted).
    pub fn binned(key: &str, label: &str, per_design: &[Vec<f64>], bins: usize) -> Histograms {
        let bins = bins.max(1);
        let finite = || per_design.iter().flatten().copied().filter(|v| v.is_finite());
        let lo = finite().fold(f64::INFINITY, f64::min);
        let hi = finite().fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo > hi {
            (0.0, 1.0)
        } else if lo == hi {
            let d = if lo == 0.0 { 0.5 } else { lo.abs() * 0.05 };
            (lo - d, hi + d)
        } else {
            (lo, hi)
        };
        let width = (hi - lo) / bins as f64;
        let edges = (0..=bins).map(|b| lo + b as f64 * width).collect();
        let counts = per_design
            .iter()
            .map(|values| {
                let mut c = vec![0u64; bins];
                for v in values.iter().copied().filter(|v| v.is_finite()) {
                    c[(((v - lo) / width) as usize).min(bins - 1)] += 1;
                }
                c
            })
            .collect();
        Histograms {
            key: key.to_owned(),
            label: label.to_owned(),
            edges,
            counts,
        }
    }
}

impl View {
    /// The view as JSON that is safe inside a `<script>` element: `<`, `>` and `&` are written as
    /// `\u` escapes, so no text from a study can close the element. Non-finite numbers become
    /// `null` (the script shows them as "–").
    pub fn to_embedded_json(&self) -> String {
        let json = serde_json::to_string(self).unwrap_or_else(|_| "null".to_owned());
        json.replace('<', "\\u003c")
            .replace('>', "\\u003e")
            .replace('&', "\\u0026")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interactive charts colour series as the static figures do: the script's palette is
    /// the plots' one, in the same order.
    #[test]
    fn the_script_uses_the_static_figures_palette() {
        let line = SCRIPT
            .lines()
            .find(|l| l.contains("var COLOURS = ["))
            .expect("the script names its colours");
        let script: Vec<String> = line
            .split('"')
            .skip(1)
            .step_by(2)
            .map(str::to_ascii_lowercase)
            .collect();
        let figures: Vec<String> = (0..script.len().max(8))
            .map(|i| {
                let (r, g, b) = super::super::plot::series_colour(i);
                format!("#{r:02x}{g:02x}{b:02x}")
            })
            .collect();
        assert_eq!(script.len(), 8, "{script:?}");
        assert_eq!(script, figures[..8]);
    }

    #[test]
    fn histograms_share_edges_and_count_every_finite_value() {
        let h = Histograms::binned(
            "x",
            "x (kg)",
            &[vec![0.0, 1.0, 2.0, f64::NAN], vec![4.0, 4.0], vec![]],
            4,
        );
        assert_eq!(h.edges, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        // The top edge belongs to the last bin.
        assert_eq!(h.counts, vec![vec![1, 1, 1, 0], vec![0, 0, 0, 2], vec![0, 0, 0, 0]]);
        let flat = Histograms::binned("x", "x", &[vec![2.0, 2.0]], 3);
        assert_eq!(flat.counts[0].iter().sum::<u64>(), 2);
        assert!(flat.edges[0] < 2.0 && *flat.edges.last().unwrap() > 2.0);
    }

    #[test]
    fn embedded_json_cannot_close_its_script_element() {
        let v = View::Curves(CurvesView {
            title: "</script><script>alert(1)</script> & more".into(),
            series: vec![Curve {
                name: "a".into(),
                x: vec![1.0, f64::NAN],
                y: vec![2.0, f64::INFINITY],
            }],
            ..CurvesView::default()
        });
        let json = v.to_embedded_json();
        assert!(
            !json.contains('<') && !json.contains('>') && !json.contains('&'),
            "{json}"
        );
        let back: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(back["view"], "curves");
        assert_eq!(back["title"], "</script><script>alert(1)</script> & more");
        assert_eq!(back["series"][0]["x"][1], serde_json::Value::Null);
    }

    #[test]
    fn the_script_is_self_contained() {
        assert!(!SCRIPT.to_ascii_lowercase().contains("</script"));
        let without_ns = SCRIPT.replace("\"http://www.w3.org/2000/svg\"", "");
        for p in [
            "http://",
            "https://",
            "fetch(",
            "xmlhttprequest",
            "import(",
            "eval(",
            "innerhtml",
        ] {
            assert!(!without_ns.to_ascii_lowercase().contains(p), "{p} in explore.js");
        }
    }
}
