//! The look every chart shares: the series palette (Okabe–Ito, without its yellow), the ink, axis,
//! grid and note colours, the line width, and mixing a colour towards white or black.

use plotters::style::RGBColor;

/// Series colours: the Okabe–Ito palette (distinguishable with the common colour-vision
/// deficiencies) without its yellow, which is unreadable on white, plus two darker tones.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0x00, 0x72, 0xB2),
    RGBColor(0xD5, 0x5E, 0x00),
    RGBColor(0x00, 0x9E, 0x73),
    RGBColor(0xCC, 0x79, 0xA7),
    RGBColor(0xE6, 0x9F, 0x00),
    RGBColor(0x56, 0xB4, 0xE9),
    RGBColor(0x33, 0x33, 0x33),
    RGBColor(0x8C, 0x56, 0x4B),
];
pub(super) const INK: RGBColor = RGBColor(0x22, 0x22, 0x22);
pub(super) const AXIS_INK: RGBColor = RGBColor(0x40, 0x40, 0x40);
pub(super) const GRID_MAJOR: RGBColor = RGBColor(0xD6, 0xD6, 0xD6);
pub(super) const GRID_MINOR: RGBColor = RGBColor(0xEE, 0xEE, 0xEE);
pub(super) const NOTE_INK: RGBColor = RGBColor(0x66, 0x66, 0x66);
pub(super) const LEGEND_EDGE: RGBColor = RGBColor(0xB8, 0xB8, 0xB8);
pub(super) const MISSING_CELL: RGBColor = RGBColor(0xE0, 0xE0, 0xE0);
pub(super) const NO_COLOUR_POINT: RGBColor = RGBColor(0xA8, 0xA8, 0xA8);

/// Width of series lines, in pixels.
pub(super) const LINE_WIDTH_PX: u32 = 2;

/// Colour of the `index`-th series (cycles through the palette).
pub fn series_colour(index: usize) -> (u8, u8, u8) {
    let c = PALETTE[index % PALETTE.len()];
    (c.0, c.1, c.2)
}

/// [`series_colour`] as a plotters colour.
pub(super) fn palette(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

/// `c` moved the fraction `t` of the way to white (0: unchanged, 1: white).
pub(super) fn mix_with_white(c: RGBColor, t: f64) -> RGBColor {
    let m = |v: u8| (f64::from(v) + (255.0 - f64::from(v)) * t).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// `c` moved the fraction `t` of the way to black (0: unchanged, 1: black).
pub(super) fn mix_with_black(c: RGBColor, t: f64) -> RGBColor {
    let m = |v: u8| (f64::from(v) * (1.0 - t)).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}
