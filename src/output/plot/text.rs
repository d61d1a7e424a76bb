//! Text: the embedded DejaVu Sans font and its registration with plotters, the font sizes of every
//! kind of text, and text measurement as the bitmap renderer lays text out (the width of a string,
//! the size at which a label fits a width, a label cut with "…").
//!
//! The font is `src/output/fonts/DejaVuSans.ttf` (DejaVu Sans 2.37, Bitstream Vera licence, see
//! `src/output/fonts/LICENSE-DejaVu.txt`), compiled into the binary so that PNG output needs no
//! system font library. Sizes are in plotters' size unit: the font's ascent-to-descent height in
//! pixels.

use std::sync::OnceLock;

use plotters::style::{FontDesc, FontFamily, FontStyle};

use super::error::PlotError;

/// The embedded TrueType font (DejaVu Sans 2.37, Bitstream Vera licence).
static FONT_TTF: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

// Font sizes, in plotters' size unit (the font's ascent-to-descent height in pixels).
pub(super) const TITLE_FONT_PX: f64 = 26.0;
pub(super) const AXIS_LABEL_FONT_PX: f64 = 19.0;
pub(super) const TICK_FONT_PX: f64 = 16.0;
pub(super) const LEGEND_FONT_PX: f64 = 16.0;
pub(super) const MARKER_FONT_PX: f64 = 15.0;
pub(super) const NOTE_FONT_PX: f64 = 14.0;
pub(super) const EMPTY_FONT_PX: f64 = 20.0;

/// The font family text is drawn with. The embedded font is registered under this name for the
/// PNG renderer; SVG viewers read it as a CSS font list, and Verdana has nearly the same metrics as
/// DejaVu Sans (both descend from the same design brief), so text keeps the width it was laid out for.
const FONT_FAMILY: &str = "DejaVu Sans, Verdana, sans-serif";

pub(super) fn font(size: f64) -> FontDesc<'static> {
    FontDesc::new(FontFamily::Name(FONT_FAMILY), size, FontStyle::Normal)
}

/// Width in pixels of `text` at font size `size`, as the bitmap renderer lays it out.
pub(super) fn text_width(text: &str, size: f64) -> i32 {
    if text.is_empty() {
        return 0;
    }
    match font(size).box_size(text) {
        Ok((w, _)) => w as i32,
        // Only reachable if the font is not registered; an average glyph is ~0.55 em wide.
        Err(_) => (text.chars().count() as f64 * size * 0.55) as i32,
    }
}

/// Font size no larger than `size` at which `text` fits in `max_width_px`.
pub(super) fn fit_font(text: &str, size: f64, max_width_px: i32) -> f64 {
    let w = text_width(text, size);
    if w <= max_width_px || w == 0 {
        size
    } else {
        (size * f64::from(max_width_px) / f64::from(w)).max(10.0)
    }
}

/// `text`, cut at the end with "…" if wider than `max_width_px` at font size `size`.
pub(super) fn ellipsize(text: &str, size: f64, max_width_px: i32) -> String {
    if text_width(text, size) <= max_width_px {
        return text.to_string();
    }
    let mut cut: String = text.to_string();
    while !cut.is_empty() && text_width(&format!("{cut}…"), size) > max_width_px {
        cut.pop();
    }
    format!("{}…", cut.trim_end())
}

pub(super) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok =
        *REGISTERED.get_or_init(|| plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_TTF).is_ok());
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_labels_are_cut_to_fit() {
        ensure_font().unwrap();
        let long = "a very long series name that would push the legend across the whole figure";
        let cut = ellipsize(long, LEGEND_FONT_PX, 200);
        assert!(cut.ends_with('…') && cut.len() < long.len());
        assert!(text_width(&cut, LEGEND_FONT_PX) <= 200);
        assert_eq!(ellipsize("short", LEGEND_FONT_PX, 200), "short");
    }
}
