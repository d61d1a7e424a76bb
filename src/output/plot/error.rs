//! Why a figure could not be made: [`PlotError`], the error every chart function returns, naming
//! the offending value, file or folder; and `DrawFail`, a plotters failure caught while drawing,
//! before the file it was meant for is known (the writer adds the path).

use std::io;
use std::path::PathBuf;

use plotters::drawing::DrawingAreaErrorKind;
use thiserror::Error;

/// Why a figure could not be made.
#[derive(Debug, Error)]
pub enum PlotError {
    /// Two inputs that must pair up element by element have different lengths.
    #[error("{what} has {found} values, expected {expected} to match")]
    LengthMismatch {
        what: String,
        expected: usize,
        found: usize,
    },
    /// A histogram needs at least one bin.
    #[error("a histogram needs at least one bin, got bins = {0}")]
    InvalidBins(usize),
    /// A scatter matrix needs at least two objectives.
    #[error("a scatter matrix needs at least 2 objectives, got {0}")]
    TooFewDimensions(usize),
    /// The heatmap's x values must be finite, positive on a log axis, and strictly increasing.
    #[error("heatmap x[{index}] = {value} must be finite (> 0 on a log axis) and above the value before it")]
    NotIncreasing { index: usize, value: f64 },
    /// A requested colour range is unusable.
    #[error("colour range ({lo}, {hi}) must be finite with lo < hi")]
    InvalidRange { lo: f64, hi: f64 },
    /// The embedded font was rejected by the font renderer.
    #[error("the embedded DejaVu Sans font could not be registered with plotters")]
    Font,
    /// plotters failed while drawing or encoding a file.
    #[error("drawing {path}: {message}")]
    Draw { path: PathBuf, message: String },
    /// A file or folder could not be written.
    #[error("writing {path}: {source}")]
    Io { path: PathBuf, source: io::Error },
}

/// A drawing failure inside plotters, before the file it was meant for is known.
#[derive(Debug)]
pub(super) struct DrawFail(pub(super) String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawFail {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawFail(e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::plot::heatmap::{Heatmap, heatmap};
    use crate::output::plot::histogram::histogram;
    use crate::output::plot::line::line_chart;
    use crate::output::plot::scatter::{ScatterMatrix, scatter_matrix};
    use crate::output::plot::testing::peak_chart;

    #[test]
    fn malformed_inputs_are_errors_naming_the_value() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("bad");
        let mut spec = peak_chart();
        spec.series[0].y.pop();
        let e = line_chart(&stem, &spec).unwrap_err();
        assert!(
            matches!(
                e,
                PlotError::LengthMismatch {
                    expected: 391,
                    found: 390,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("design A"), "{e}");

        assert!(matches!(
            histogram(&stem, "t", "x", &[], 0),
            Err(PlotError::InvalidBins(0))
        ));

        let m = ScatterMatrix {
            labels: vec!["a".into()],
            ..ScatterMatrix::default()
        };
        assert!(matches!(scatter_matrix(&stem, &m), Err(PlotError::TooFewDimensions(1))));
        let m = ScatterMatrix {
            labels: vec!["a".into(), "b".into()],
            points: vec![vec![1.0, 2.0], vec![1.0]],
            ..ScatterMatrix::default()
        };
        assert!(matches!(
            scatter_matrix(&stem, &m),
            Err(PlotError::LengthMismatch { found: 1, .. })
        ));

        let hm = Heatmap {
            x: vec![1.0, 3.0, 2.0],
            row_labels: vec!["k".into()],
            values: vec![vec![0.0; 3]],
            ..Heatmap::default()
        };
        assert!(matches!(
            heatmap(&stem, &hm),
            Err(PlotError::NotIncreasing { index: 2, .. })
        ));
        let hm = Heatmap {
            value_range: Some((1.0, 1.0)),
            ..hm.clone()
        };
        assert!(matches!(
            heatmap(
                &stem,
                &Heatmap {
                    x: vec![1.0, 2.0, 3.0],
                    ..hm
                }
            ),
            Err(PlotError::InvalidRange { .. })
        ));
        assert!(!stem.with_extension("svg").exists());
    }
}
