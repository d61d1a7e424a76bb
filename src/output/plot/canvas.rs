//! The canvas: a plotters drawing area with the few primitives the charts draw with (polylines,
//! 1 px lines, polygons, filled and outlined rectangles, discs, anchored text). Coordinates are
//! canvas pixels of the figure's nominal size; a canvas with `scale` > 1 draws everything that many
//! times larger, for the supersampled raster output.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::drawing::DrawingArea;
use plotters::element::{Circle, PathElement, Polygon, Rectangle};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, FontTransform, RGBAColor, RGBColor};

use super::error::DrawFail;
use super::frame::PixelRect;
use super::text::font;

/// A plotters drawing area with the few primitives used here. Coordinates are canvas pixels of
/// the figure's nominal size; `scale` > 1 draws everything that many times larger (the raster
/// output is drawn at 2× and averaged down, which anti-aliases lines and edges).
pub(super) struct Canvas<'a, DB: DrawingBackend> {
    pub(super) area: &'a DrawingArea<DB, Shift>,
    pub(super) scale: i32,
    /// Multiplier of font sizes and downward shift of text (fraction of the font size) that make
    /// this backend's text match the layout.
    pub(super) text_scale: f64,
    pub(super) text_drop: f64,
}

#[derive(Clone, Copy)]
pub(super) struct Anchor(pub(super) HPos, pub(super) VPos);

impl<DB: DrawingBackend> Canvas<'_, DB> {
    /// Centre of pixel `p` on the backend.
    fn centre(&self, p: (i32, i32)) -> (i32, i32) {
        let s = self.scale;
        (p.0 * s + s / 2, p.1 * s + s / 2)
    }

    /// Upper-left corner of pixel `p` on the backend.
    fn corner(&self, p: (i32, i32)) -> (i32, i32) {
        (p.0 * self.scale, p.1 * self.scale)
    }

    pub(super) fn polyline(&self, points: &[(i32, i32)], colour: RGBColor, width: u32) -> Result<(), DrawFail> {
        if points.len() >= 2 {
            let pts: Vec<(i32, i32)> = points.iter().map(|&p| self.centre(p)).collect();
            self.area
                .draw(&PathElement::new(pts, colour.stroke_width(width * self.scale as u32)))?;
        }
        Ok(())
    }

    /// A 1 px line; horizontal and vertical ones cover whole pixels, inclusive of both ends.
    pub(super) fn line(&self, a: (i32, i32), b: (i32, i32), colour: RGBColor) -> Result<(), DrawFail> {
        if self.scale > 1 && (a.0 == b.0 || a.1 == b.1) {
            let r = PixelRect {
                left: a.0.min(b.0),
                top: a.1.min(b.1),
                right: a.0.max(b.0) + 1,
                bottom: a.1.max(b.1) + 1,
            };
            return self.fill_rect(r, colour.mix(1.0));
        }
        self.polyline(&[a, b], colour, 1)
    }

    pub(super) fn polygon(&self, points: &[(i32, i32)], colour: RGBAColor) -> Result<(), DrawFail> {
        if points.len() >= 3 {
            let pts: Vec<(i32, i32)> = points.iter().map(|&p| self.centre(p)).collect();
            self.area.draw(&Polygon::new(pts, colour.filled()))?;
        }
        Ok(())
    }

    /// Fills the pixels `left..right` × `top..bottom` (right and bottom edges exclusive).
    pub(super) fn fill_rect(&self, r: PixelRect, colour: RGBAColor) -> Result<(), DrawFail> {
        let (a, b) = (self.corner((r.left, r.top)), self.corner((r.right, r.bottom)));
        self.area.draw(&Rectangle::new([a, b], colour.filled()))?;
        Ok(())
    }

    /// A 1 px outline through the pixels of the rectangle's four edges.
    pub(super) fn stroke_rect(&self, r: PixelRect, colour: RGBColor) -> Result<(), DrawFail> {
        if self.scale == 1 {
            self.area.draw(&Rectangle::new(
                [(r.left, r.top), (r.right, r.bottom)],
                colour.stroke_width(1),
            ))?;
            return Ok(());
        }
        self.line((r.left, r.top), (r.right, r.top), colour)?;
        self.line((r.left, r.bottom), (r.right, r.bottom), colour)?;
        self.line((r.left, r.top), (r.left, r.bottom), colour)?;
        self.line((r.right, r.top), (r.right, r.bottom), colour)
    }

    pub(super) fn disc(
        &self,
        c: (i32, i32),
        radius: i32,
        fill: RGBAColor,
        edge: Option<RGBAColor>,
    ) -> Result<(), DrawFail> {
        let (c, radius) = (self.centre(c), radius * self.scale);
        self.area.draw(&Circle::new(c, radius, fill.filled()))?;
        if let Some(edge) = edge {
            self.area
                .draw(&Circle::new(c, radius, edge.stroke_width(self.scale as u32)))?;
        }
        Ok(())
    }

    /// Draws `text` anchored at `pos`; `vertical` turns it to read bottom to top.
    pub(super) fn text(
        &self,
        text: &str,
        pos: (i32, i32),
        size: f64,
        colour: RGBColor,
        anchor: Anchor,
        vertical: bool,
    ) -> Result<(), DrawFail> {
        if text.is_empty() {
            return Ok(());
        }
        let size = size * f64::from(self.scale);
        let mut f = font(size * self.text_scale);
        if vertical {
            f = f.transform(FontTransform::Rotate270);
        }
        let style = f.color(&colour).pos(Pos::new(anchor.0, anchor.1));
        let drop = (size * self.text_drop).round() as i32;
        let pos = self.corner(pos);
        let pos = if vertical {
            (pos.0 + drop, pos.1)
        } else {
            (pos.0, pos.1 + drop)
        };
        self.area.draw_text(text, &style, pos)?;
        Ok(())
    }
}
