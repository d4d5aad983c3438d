//! A plotters drawing backend on an 8-bit RGBA image, with text set in the shipped font by
//! [`crate::output::text`] (plotters' own bitmap text needs system font libraries). Shapes go
//! through plotters' default rasterizers, pixel by pixel; each pixel is blended "over" on the
//! sRGB codes, as plotters' bitmap backend does.

use std::convert::Infallible;

use image::{Rgba, RgbaImage};
use plotters::prelude::DrawingBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind, FontTransform,
};

use crate::output::text::{Anchor, Font, MAX_TEXT_SIZE, MIN_TEXT_SIZE, TextStyle};

/// Draws into `image`. A text size `s` is set at `s / 1.24` pixels per em, the font size
/// plotters' SVG backend writes for it, so both formats look alike.
pub(super) struct ImageBackend<'a> {
    pub image: &'a mut RgbaImage,
}

type BackendResult = Result<(), DrawingErrorKind<Infallible>>;

impl DrawingBackend for ImageBackend<'_> {
    type ErrorType = Infallible;

    fn get_size(&self) -> (u32, u32) {
        self.image.dimensions()
    }

    fn ensure_prepared(&mut self) -> BackendResult {
        Ok(())
    }

    fn present(&mut self) -> BackendResult {
        Ok(())
    }

    fn draw_pixel(&mut self, (x, y): BackendCoord, color: BackendColor) -> BackendResult {
        let (w, h) = self.image.dimensions();
        if x < 0 || y < 0 || x as u32 >= w || y as u32 >= h {
            return Ok(());
        }
        let a = color.alpha.clamp(0.0, 1.0) as f32;
        if a <= 0.0 {
            return Ok(());
        }
        let p = self.image.get_pixel_mut(x as u32, y as u32);
        let (r, g, b) = color.rgb;
        for (d, s) in p.0.iter_mut().zip([r, g, b]) {
            *d = (f32::from(s) * a + f32::from(*d) * (1.0 - a)).round() as u8;
        }
        p.0[3] = 255;
        Ok(())
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> BackendResult {
        let color = style.color();
        if color.alpha <= 0.0 {
            return Ok(());
        }
        let size = em_size(style.size());
        let rendered = Font::builtin()
            .render(text, &TextStyle::new(size))
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let anchor = style.anchor();
        let fx = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => 0.5,
            HPos::Right => 1.0,
        };
        let fy = match anchor.v_pos {
            VPos::Top => 0.0,
            VPos::Center => 0.5,
            VPos::Bottom => 1.0,
        };
        // plotters puts the anchor of the upright text on `pos` and turns the text about it:
        // turn the text, and find where the anchor went in the turned box.
        let (rendered, (fx, fy)) = match style.transform() {
            FontTransform::None => (rendered, (fx, fy)),
            FontTransform::Rotate270 => (rendered.rotated_ccw(), (fy, 1.0 - fx)),
            FontTransform::Rotate180 => {
                (rendered.rotated_ccw().rotated_ccw(), (1.0 - fx, 1.0 - fy))
            }
            FontTransform::Rotate90 => (
                rendered.rotated_ccw().rotated_ccw().rotated_ccw(),
                (1.0 - fy, fx),
            ),
        };
        let at = (pos.0 as f32, pos.1 as f32);
        let placed = rendered.place(at, anchor_at(fx, fy));
        let (r, g, b) = color.rgb;
        let alpha = (color.alpha.clamp(0.0, 1.0) * 255.0).round() as u8;
        rendered.draw_rgba8(self.image, placed, Rgba([r, g, b, alpha]), Rgba([0; 4]));
        Ok(())
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Infallible>> {
        let size = em_size(style.size());
        let layout = Font::builtin()
            .layout(text, &TextStyle::new(size))
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        Ok((layout.width.ceil() as u32, layout.height.ceil() as u32))
    }
}

/// Pixels per em for plotters' text size `size` (type docs), within the text module's limits.
fn em_size(size: f64) -> f32 {
    ((size / 1.24) as f32).clamp(MIN_TEXT_SIZE, MAX_TEXT_SIZE)
}

/// The anchor whose fractions are `(fx, fy)` (each 0, 0.5 or 1).
fn anchor_at(fx: f32, fy: f32) -> Anchor {
    let column = (fx * 2.0).round() as i32;
    let row = (fy * 2.0).round() as i32;
    match (row, column) {
        (0, 0) => Anchor::TopLeft,
        (0, 1) => Anchor::Top,
        (0, _) => Anchor::TopRight,
        (1, 0) => Anchor::Left,
        (1, 1) => Anchor::Center,
        (1, _) => Anchor::Right,
        (_, 0) => Anchor::BottomLeft,
        (_, 1) => Anchor::Bottom,
        _ => Anchor::BottomRight,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchors_round_trip_through_their_fractions() {
        for a in Anchor::ALL {
            let (fx, fy) = a.fractions();
            assert_eq!(anchor_at(fx, fy), a);
        }
    }
}
