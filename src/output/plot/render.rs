//! From a figure to files: the [`Figure`] trait every chart implements, rendering to SVG text and
//! to an RGB buffer (drawn at [`RASTER_SCALE`]× and averaged down, so that lines and edges are
//! anti-aliased), and writing `<stem>.svg` and `<stem>.png`, each through a hidden temporary name
//! in the destination folder renamed into place, so a reader never sees a half-written figure.

use std::fs;
use std::path::{Path, PathBuf};

use plotters::backend::{BitMapBackend, DrawingBackend, SVGBackend};
use plotters::drawing::IntoDrawingArea;
use plotters::style::WHITE;

use super::canvas::Canvas;
use super::error::{DrawFail, PlotError};

/// The bitmap text renderer puts glyphs about this fraction of the font size higher than SVG viewers
/// do for the same anchor; PNG text is moved down by it so both files look alike.
const RASTER_TEXT_DROP: f64 = 0.11;
/// plotters writes SVG font sizes as size / 1.24 while the bitmap renderer scales the font's
/// ascent-to-descent height to the size, which for DejaVu Sans makes the em 2048/2384 of it. SVG
/// sizes are multiplied by the ratio (≈ 1.066) so that text is as large as in the PNG.
const SVG_TEXT_SCALE: f64 = 1.24 * 2048.0 / 2384.0;

/// A figure that can be drawn on any plotters backend.
pub(super) trait Figure {
    fn size_px(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, c: &Canvas<'_, DB>) -> Result<(), DrawFail>;
}

fn render_svg<F: Figure>(fig: &F) -> Result<String, DrawFail> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, fig.size_px()).into_drawing_area();
        root.fill(&WHITE)?;
        fig.draw(&Canvas {
            area: &root,
            scale: 1,
            text_scale: SVG_TEXT_SCALE,
            text_drop: 0.0,
        })?;
        root.present()?;
    }
    Ok(out)
}

/// Supersampling factor of the raster output; [`halve`] brings it back to size.
const RASTER_SCALE: u32 = 2;
const _: () = assert!(RASTER_SCALE == 2, "halve() averages 2×2 blocks");

/// Renders into an RGB buffer of the figure's size (3 bytes a pixel, rows top to bottom): drawn
/// at [`RASTER_SCALE`]× and box-filtered down. These are exactly the pixels the PNG file holds.
pub(super) fn render_rgb<F: Figure>(fig: &F) -> Result<Vec<u8>, DrawFail> {
    let (w, h) = fig.size_px();
    let s = RASTER_SCALE;
    // Starts white, like the SVG's background.
    let mut big = vec![255u8; (w * s * h * s * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut big, (w * s, h * s)).into_drawing_area();
        fig.draw(&Canvas {
            area: &root,
            scale: s as i32,
            text_scale: 1.0,
            text_drop: RASTER_TEXT_DROP,
        })?;
        root.present()?;
    }
    Ok(halve(&big, w as usize, h as usize))
}

/// Averages each 2×2 block of an RGB image of (2w)×(2h) pixels into one pixel of a w×h image.
fn halve(big: &[u8], w: usize, h: usize) -> Vec<u8> {
    let row = 2 * w * 3;
    let mut out = Vec::with_capacity(w * h * 3);
    for pair in big.chunks_exact(2 * row).take(h) {
        let (r0, r1) = pair.split_at(row);
        for (a, b) in r0.chunks_exact(6).zip(r1.chunks_exact(6)) {
            // Most blocks are one flat colour (background, fills): copy it.
            if a == b && a[..3] == a[3..] {
                out.extend_from_slice(&a[..3]);
                continue;
            }
            for ch in 0..3 {
                let sum = u16::from(a[ch]) + u16::from(a[3 + ch]) + u16::from(b[ch]) + u16::from(b[3 + ch]);
                out.push(((sum + 2) / 4) as u8);
            }
        }
    }
    out
}

fn render_png_file<F: Figure>(fig: &F, path: &Path) -> Result<(), DrawFail> {
    let pixels = render_rgb(fig)?;
    let mut backend = BitMapBackend::new(path, fig.size_px());
    backend
        .blit_bitmap((0, 0), fig.size_px(), &pixels)
        .map_err(|e| DrawFail(e.to_string()))?;
    backend.present().map_err(|e| DrawFail(e.to_string()))?;
    Ok(())
}

fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// A hidden sibling of `path` ending in `.<ext>` (plotters picks the image format by extension).
fn temp_sibling(path: &Path, ext: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.partial-{}.{ext}", std::process::id()))
}

pub(super) fn write_figure<F: Figure>(stem: &Path, fig: &F) -> Result<Vec<PathBuf>, PlotError> {
    let svg_path = with_suffix(stem, "svg");
    let png_path = with_suffix(stem, "png");
    if let Some(dir) = stem.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(|source| PlotError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }

    let svg = render_svg(fig).map_err(|e| PlotError::Draw {
        path: svg_path.clone(),
        message: e.0,
    })?;
    let tmp = temp_sibling(&svg_path, "svg");
    fs::write(&tmp, svg.as_bytes()).map_err(|source| PlotError::Io {
        path: tmp.clone(),
        source,
    })?;
    fs::rename(&tmp, &svg_path).map_err(|source| PlotError::Io {
        path: svg_path.clone(),
        source,
    })?;

    let tmp = temp_sibling(&png_path, "png");
    if let Err(e) = render_png_file(fig, &tmp) {
        let _ = fs::remove_file(&tmp);
        return Err(PlotError::Draw {
            path: png_path,
            message: e.0,
        });
    }
    fs::rename(&tmp, &png_path).map_err(|source| PlotError::Io {
        path: png_path.clone(),
        source,
    })?;
    Ok(vec![svg_path, png_path])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::plot::frame::FIGURE_SIZE_PX;
    use crate::output::plot::line::line_chart;
    use crate::output::plot::testing::{check_files, peak_chart};

    #[test]
    fn text_is_escaped_in_svg() {
        let dir = tempfile::tempdir().unwrap();
        let mut spec = peak_chart();
        spec.title = "a < b & c".into();
        let svg = check_files(&line_chart(&dir.path().join("esc"), &spec).unwrap(), FIGURE_SIZE_PX);
        assert!(svg.contains("a &lt; b &amp; c"));
    }

    #[test]
    fn stem_with_dots_keeps_its_name() {
        let dir = tempfile::tempdir().unwrap();
        let paths = line_chart(&dir.path().join("sub/run.v2"), &peak_chart()).unwrap();
        assert_eq!(paths[0].file_name().unwrap(), "run.v2.svg");
        assert_eq!(paths[1].file_name().unwrap(), "run.v2.png");
        let leftovers: Vec<_> = fs::read_dir(dir.path().join("sub"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    }

    #[test]
    fn halving_averages_two_by_two_blocks() {
        // 4×2 pixels: a flat red block, then a block of two black and two white pixels.
        let mut big = Vec::new();
        for _ in 0..2 {
            big.extend_from_slice(&[255, 0, 0, 255, 0, 0, 0, 0, 0, 255, 255, 255]);
        }
        assert_eq!(halve(&big, 2, 1), vec![255, 0, 0, 128, 128, 128]);
    }
}
