//! Burning captions into a film: each [`Caption`] of a frame set in the shipped font
//! ([`crate::output::text`]) and composited over the film's linear pixels before they are
//! written, so PNG, EXR, movies and golden checks all carry the same text.
//!
//! The caption's colour is sRGB (as people pick colours); it is linearized and divided by the
//! scene's exposure gain, so that after the PNG writer's exposure the text has the colour asked
//! for (white stays white at any exposure). The outline is black at 80 % opacity, of radius 6 %
//! of the text size (at least a pixel), under the ink. Sizes are the caption's fraction of the
//! picture's height, clamped to the text module's limits (1 to 1024 px per em). Several lines
//! are centred on each other.

use glam::Vec4;

use crate::output::image::srgb_decode;
use crate::output::text::{
    Align, Anchor, Font, MAX_TEXT_SIZE, MIN_TEXT_SIZE, TextError, TextStyle,
};
use crate::render::film::Film;

/// A caption of one frame, ready to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Caption {
    /// The text with the frame's numbers filled in.
    pub text: String,
    /// Where the anchor goes: fractions of the picture's width and height from its top-left
    /// corner (outside `[0, 1]` is off the picture).
    pub at: (f32, f32),
    pub anchor: Anchor,
    /// Pixels per em as a fraction of the picture's height.
    pub size: f32,
    /// sRGB, each 0 to 1.
    pub color: [f32; 3],
    pub outline: bool,
}

/// The outline's opacity.
const OUTLINE_ALPHA: f32 = 0.8;

/// Composites `captions` over `film`, whose PNG will be written at `exposure` stops.
///
/// # Errors
///
/// [`TextError`] when a caption cannot be set (more characters or pixels than the text
/// module's limits); the film is then partly drawn and should not be written.
pub fn burn_captions(
    film: &mut Film,
    captions: &[Caption],
    exposure: f32,
) -> Result<(), TextError> {
    if captions.is_empty() {
        return Ok(());
    }
    let (width, height) = (film.width(), film.height());
    let gain = 2f32.powf(-exposure);
    let font = Font::builtin();
    for c in captions {
        if c.text.trim().is_empty() {
            continue;
        }
        let size = (c.size * height as f32).clamp(MIN_TEXT_SIZE, MAX_TEXT_SIZE);
        let mut style = TextStyle::new(size).aligned(Align::Center);
        if c.outline {
            style = style.with_outline((0.06 * size).max(1.0));
        }
        let text = font.render(&c.text, &style)?;
        let pos = text.place((c.at.0 * width as f32, c.at.1 * height as f32), c.anchor);
        let [r, g, b] = c.color.map(|v| srgb_decode(v) * gain);
        text.draw_linear(
            film.pixels_mut(),
            width,
            pos,
            Vec4::new(r, g, b, 1.0),
            Vec4::new(0.0, 0.0, 0.0, OUTLINE_ALPHA),
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::text::Anchor;

    fn caption(text: &str, at: (f32, f32), anchor: Anchor, outline: bool) -> Caption {
        Caption {
            text: text.to_owned(),
            at,
            anchor,
            size: 0.2,
            color: [1.0, 0.5, 0.0],
            outline,
        }
    }

    fn grey(w: u32, h: u32) -> Film {
        let mut f = Film::new(w, h).unwrap();
        for p in f.pixels_mut() {
            *p = Vec4::new(0.2, 0.2, 0.2, 1.0);
        }
        f
    }

    /// The box of pixels that changed.
    fn changed(a: &Film, b: &Film) -> Option<(u32, u32, u32, u32)> {
        let mut bb: Option<(u32, u32, u32, u32)> = None;
        for y in 0..a.height() {
            for x in 0..a.width() {
                if a.pixel(x, y) != b.pixel(x, y) {
                    let e = bb.get_or_insert((x, y, x, y));
                    *e = (e.0.min(x), e.1.min(y), e.2.max(x), e.3.max(y));
                }
            }
        }
        bb
    }

    #[test]
    fn a_caption_is_drawn_where_it_is_anchored_in_its_colour() {
        let plain = grey(200, 100);
        let mut film = plain.clone();
        let c = caption("slerp", (0.5, 0.5), Anchor::Center, false);
        burn_captions(&mut film, &[c], 0.0).unwrap();
        let (x0, y0, x1, y1) = changed(&plain, &film).expect("something drawn");
        // Centred on (100, 50), within a few pixels (the ink is not its layout box).
        let (cx, cy) = ((x0 + x1) as f32 / 2.0, (y0 + y1) as f32 / 2.0);
        assert!(
            (cx - 100.0).abs() < 4.0 && (cy - 50.0).abs() < 6.0,
            "{cx} {cy}"
        );
        // 20 px text: a few tens of pixels wide, at most ~20 high.
        assert!(x1 - x0 > 30 && y1 - y0 <= 22, "{x0} {y0} {x1} {y1}");
        // Fully covered pixels have the caption's linear colour.
        let full = film
            .pixels()
            .iter()
            .filter(|p| (p.x - 1.0).abs() < 1e-6 && (p.y - srgb_decode(0.5)).abs() < 1e-6)
            .count();
        assert!(full > 20, "{full} fully inked pixels");
    }

    #[test]
    fn exposure_is_compensated_and_outlines_darken_around_the_text() {
        let plain = grey(200, 100);
        let mut film = plain.clone();
        let c = caption("W", (0.5, 0.5), Anchor::Center, true);
        burn_captions(&mut film, &[c], 1.0).unwrap();
        let max_r = film.pixels().iter().map(|p| p.x).fold(0.0, f32::max);
        assert!(
            (max_r - 0.5).abs() < 1e-6,
            "{max_r}: white at 2^-1 before a +1 stop PNG"
        );
        let darker = film.pixels().iter().filter(|p| p.x < 0.1).count();
        assert!(darker > 10, "the outline darkens {darker} pixels");
    }

    #[test]
    fn captions_off_the_picture_or_empty_draw_nothing_and_never_panic() {
        let plain = grey(64, 32);
        let mut film = plain.clone();
        let cs = [
            caption("far away", (5.0, -3.0), Anchor::Top, true),
            caption("", (0.5, 0.5), Anchor::Center, true),
            caption("   ", (0.5, 0.5), Anchor::Center, true),
            caption("edge", (1.0, 1.0), Anchor::TopLeft, true),
        ];
        burn_captions(&mut film, &cs, 0.0).unwrap();
        assert_eq!(changed(&plain, &film), None);
        // Half on the picture: drawn, clipped.
        let c = caption("edge", (0.0, 0.5), Anchor::Center, true);
        burn_captions(&mut film, &[c], 0.0).unwrap();
        assert!(changed(&plain, &film).is_some());
    }
}
