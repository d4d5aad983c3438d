//! Text burned into images: captions, contact-sheet labels, plot text. A [`Font`] (the shipped
//! Go Medium, [`Font::builtin`], or any TrueType/OpenType file) lays a string out
//! ([`Font::layout`]: advance width, ascent, descent, line height, several lines on `'\n'`)
//! and rasterizes it ([`Font::render`]) into a [`RenderedText`]: a coverage [`Mask`] of the
//! ink and, with [`TextStyle::outline`], a second mask of the ink dilated by that radius, to
//! draw in a dark colour behind light text so it reads on any background. The masks are placed
//! by an [`Anchor`] of the layout box (or of the ink, [`RenderedText::place_ink`]) and
//! composited with [`RenderedText::draw_rgba8`] (8-bit sRGB images) or
//! [`RenderedText::draw_linear`] (linear premultiplied pixels such as a film's).
//!
//! **Geometry.** Sizes are pixels per em (a CSS font size). The layout box's top-left corner is
//! the origin; `x` grows right, `y` down; the first baseline is at `y = ascent`, each further
//! line `line_height` lower, and baselines are rounded to whole pixels, so horizontal strokes
//! are the same crisp rows wherever the text is placed. Pen positions along a line keep their
//! fractions (kerning and advances as the font gives them). Placement rounds to whole pixels:
//! the same text gives the same masks at any position, and the pixels drawn move with it.
//!
//! **Characters.** `'\n'` breaks lines (a `"\r\n"` pair too); other control characters are
//! skipped; a tab advances like a space; a character the font lacks draws its `.notdef` glyph
//! (a box in Go Medium), so missing glyphs are visible rather than silently dropped.
//!
//! **Compositing.** Coverage is alpha. [`RenderedText::draw_rgba8`] blends in the image's own
//! sRGB-encoded values (the convention for 8-bit text: the antialiasing the font designer saw)
//! with straight-alpha "over"; [`RenderedText::draw_linear`] takes premultiplied linear colours
//! and blends in linear light, as the film's other contents are. Both draw the outline first
//! and the fill over it, clip to the image, and accept positions partly or wholly outside it.
//!
//! **Limits.** Sizes from [`MIN_TEXT_SIZE`] to [`MAX_TEXT_SIZE`], outlines up to
//! [`MAX_OUTLINE`], at most [`MAX_TEXT_CHARS`] characters and [`MAX_MASK_PIXELS`] mask pixels:
//! anything beyond is a [`TextError`], never a panic or an unbounded allocation. Rendering is
//! deterministic (no threads, no caches, no time).

use crate::interp::named::named_enum;
use std::sync::OnceLock;

use ab_glyph::{Font as _, FontArc, Glyph, GlyphId, PxScale, ScaleFont, point};
use glam::Vec4;
use image::{Rgba, RgbaImage};
use thiserror::Error;

/// The shipped font file: Go Medium (Bigelow & Holmes, BSD-3-clause; `assets/fonts/`).
pub const BUILTIN_FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/Go-Medium.ttf");

/// The smallest text size, in pixels per em.
pub const MIN_TEXT_SIZE: f32 = 1.0;
/// The largest text size, in pixels per em.
pub const MAX_TEXT_SIZE: f32 = 1024.0;
/// The largest outline radius, in pixels.
pub const MAX_OUTLINE: f32 = 16.0;
/// The most characters in one text.
pub const MAX_TEXT_CHARS: usize = 100_000;
/// The most pixels in one mask (its width times its height): 64 MiB of coverage.
pub const MAX_MASK_PIXELS: u64 = 1 << 24;

/// Why a text could not be laid out or rendered.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TextError {
    #[error(
        "text size {0} px: expected a finite size from {MIN_TEXT_SIZE} to {MAX_TEXT_SIZE} \
         pixels per em"
    )]
    BadSize(f32),
    #[error("text outline {0} px: expected a finite radius from 0 to {MAX_OUTLINE} pixels")]
    BadOutline(f32),
    #[error("line spacing {0}: expected a finite factor from 0.5 to 4")]
    BadLineSpacing(f32),
    #[error("the text has {0} characters, more than {MAX_TEXT_CHARS}")]
    TooLong(usize),
    #[error("the text would be {width}x{height} pixels, more than {MAX_MASK_PIXELS} pixels in all")]
    TooLarge { width: u64, height: u64 },
    #[error("not a usable font: {0}")]
    BadFont(String),
}

/// A parsed font. Cheap to clone (the data is shared).
#[derive(Clone)]
pub struct Font {
    inner: FontArc,
}

impl std::fmt::Debug for Font {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Font")
            .field("glyphs", &self.inner.glyph_count())
            .finish()
    }
}

impl Default for Font {
    /// The shipped font ([`Font::builtin`]).
    fn default() -> Self {
        Font::builtin().clone()
    }
}

impl Font {
    /// The shipped font, Go Medium, parsed once per process.
    pub fn builtin() -> &'static Font {
        static FONT: OnceLock<Font> = OnceLock::new();
        FONT.get_or_init(|| {
            let inner = FontArc::try_from_slice(BUILTIN_FONT_BYTES)
                .expect("the shipped font parses (tested)");
            Font { inner }
        })
    }

    /// A font from the bytes of a TrueType or OpenType file.
    ///
    /// # Errors
    ///
    /// [`TextError::BadFont`] when the bytes are not a font, or a font without the metrics
    /// layout needs (units per em, a positive height).
    pub fn from_bytes(bytes: Vec<u8>) -> Result<Font, TextError> {
        let inner = FontArc::try_from_vec(bytes).map_err(|e| TextError::BadFont(e.to_string()))?;
        let font = Font { inner };
        match font.inner.units_per_em() {
            Some(u) if u > 0.0 && font.inner.height_unscaled() > 0.0 => Ok(font),
            _ => Err(TextError::BadFont(
                "no units per em or no positive height".into(),
            )),
        }
    }

    /// The font's vertical metrics at `size` pixels per em, with a line spacing of 1.
    ///
    /// # Errors
    ///
    /// [`TextError::BadSize`].
    pub fn metrics(&self, size: f32) -> Result<LineMetrics, TextError> {
        check_size(size)?;
        let scaled = self.inner.as_scaled(self.scale(size));
        Ok(LineMetrics {
            ascent: scaled.ascent(),
            descent: -scaled.descent(),
            line_height: scaled.ascent() - scaled.descent() + scaled.line_gap(),
        })
    }

    /// Lays `text` out with `style` (module docs for the geometry and the characters).
    /// Empty text is one empty line: width 0, the height of a line, nothing to draw.
    ///
    /// # Errors
    ///
    /// [`TextError::BadSize`], [`TextError::BadLineSpacing`] (the outline is not checked
    /// here), [`TextError::TooLong`].
    pub fn layout(&self, text: &str, style: &TextStyle) -> Result<TextLayout, TextError> {
        check_size(style.size)?;
        if !(0.5..=4.0).contains(&style.line_spacing) {
            return Err(TextError::BadLineSpacing(style.line_spacing));
        }
        let chars = text.chars().count();
        if chars > MAX_TEXT_CHARS {
            return Err(TextError::TooLong(chars));
        }
        let scale = self.scale(style.size);
        let scaled = self.inner.as_scaled(scale);
        let metrics = self.metrics(style.size)?;
        let line_height = metrics.line_height * style.line_spacing;
        let space = scaled.glyph_id(' ');

        // Each line's glyphs with pen positions from 0, and the line's advance width.
        let mut lines: Vec<(Vec<Glyph>, f32)> = Vec::new();
        for line in text.split('\n') {
            let mut glyphs = Vec::new();
            let mut pen = 0.0f32;
            let mut previous: Option<GlyphId> = None;
            for c in line.chars() {
                let id = match c {
                    '\t' => space,
                    c if c.is_control() => continue,
                    c => scaled.glyph_id(c),
                };
                if let Some(p) = previous {
                    pen += scaled.kern(p, id);
                }
                glyphs.push(id.with_scale_and_position(scale, point(pen, 0.0)));
                pen += scaled.h_advance(id);
                previous = Some(id);
            }
            lines.push((glyphs, pen.max(0.0)));
        }
        let width = lines.iter().map(|l| l.1).fold(0.0f32, f32::max);
        let mut glyphs = Vec::new();
        for (i, (line, line_width)) in lines.iter().enumerate() {
            let baseline = (metrics.ascent + i as f32 * line_height).round();
            let shift = (width - line_width) * style.align.fraction();
            glyphs.extend(line.iter().map(|g| Glyph {
                position: point(g.position.x + shift, baseline),
                ..g.clone()
            }));
        }
        let n = lines.len();
        Ok(TextLayout {
            width,
            height: metrics.ascent + metrics.descent + (n - 1) as f32 * line_height,
            ascent: metrics.ascent,
            descent: metrics.descent,
            line_height,
            lines: n,
            glyphs,
        })
    }

    /// Lays `text` out and rasterizes it: the ink's coverage and, when `style.outline > 0`,
    /// the outline's (the ink dilated by that radius, antialiased), on one grid that holds
    /// both. Empty or blank text gives empty masks (0 by 0).
    ///
    /// # Errors
    ///
    /// Those of [`Font::layout`], [`TextError::BadOutline`], and [`TextError::TooLarge`] when
    /// the grid would exceed [`MAX_MASK_PIXELS`] (checked before anything is allocated).
    pub fn render(&self, text: &str, style: &TextStyle) -> Result<RenderedText, TextError> {
        if !(0.0..=MAX_OUTLINE).contains(&style.outline) {
            return Err(TextError::BadOutline(style.outline));
        }
        let layout = self.layout(text, style)?;
        let outlined: Vec<_> = layout
            .glyphs
            .iter()
            .filter_map(|g| self.inner.outline_glyph(g.clone()))
            .collect();
        let pad = if style.outline > 0.0 {
            style.outline.ceil() as i64 + 1
        } else {
            0
        };
        // The union of the glyphs' pixel bounds (whole pixels), padded for the outline.
        let mut bounds: Option<(i64, i64, i64, i64)> = None;
        for g in &outlined {
            let b = g.px_bounds();
            let (x0, y0, x1, y1) = (
                b.min.x as i64,
                b.min.y as i64,
                b.max.x as i64,
                b.max.y as i64,
            );
            if x1 <= x0 || y1 <= y0 {
                continue;
            }
            bounds = Some(match bounds {
                None => (x0, y0, x1, y1),
                Some((a0, b0, a1, b1)) => (a0.min(x0), b0.min(y0), a1.max(x1), b1.max(y1)),
            });
        }
        let Some((x0, y0, x1, y1)) = bounds else {
            return Ok(RenderedText {
                layout,
                left: 0,
                top: 0,
                fill: Mask::empty(),
                outline: style.outline.gt(&0.0).then(Mask::empty),
                ink: None,
            });
        };
        let (left, top) = (x0 - pad, y0 - pad);
        let (width, height) = ((x1 - x0 + 2 * pad) as u64, (y1 - y0 + 2 * pad) as u64);
        if width * height > MAX_MASK_PIXELS {
            return Err(TextError::TooLarge { width, height });
        }
        let mut fill = Mask::new(width as u32, height as u32);
        for g in &outlined {
            let b = g.px_bounds();
            let (gx, gy) = (b.min.x as i64 - left, b.min.y as i64 - top);
            g.draw(|x, y, c| {
                let (px, py) = (gx + i64::from(x), gy + i64::from(y));
                if (0..width as i64).contains(&px) && (0..height as i64).contains(&py) {
                    let v = &mut fill.coverage[(py as u64 * width + px as u64) as usize];
                    *v = (*v + c).min(1.0);
                }
            });
        }
        let ink = fill.ink_bounds().map(|(a, b, c, d)| {
            let (l, t) = (left as i32, top as i32);
            (a as i32 + l, b as i32 + t, c as i32 + l, d as i32 + t)
        });
        let outline = (style.outline > 0.0).then(|| fill.dilate(style.outline));
        Ok(RenderedText {
            layout,
            left: left as i32,
            top: top as i32,
            fill,
            outline,
            ink,
        })
    }

    /// `PxScale` (ab_glyph's height in pixels) for `size` pixels per em.
    fn scale(&self, size: f32) -> PxScale {
        let per_em = self.inner.units_per_em().unwrap_or(1000.0);
        PxScale::from(size * self.inner.height_unscaled() / per_em)
    }
}

fn check_size(size: f32) -> Result<(), TextError> {
    if (MIN_TEXT_SIZE..=MAX_TEXT_SIZE).contains(&size) {
        Ok(())
    } else {
        Err(TextError::BadSize(size))
    }
}

/// A font's vertical metrics at one size, in pixels: all positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineMetrics {
    /// From the baseline up to the top of the line.
    pub ascent: f32,
    /// From the baseline down to the bottom of the line.
    pub descent: f32,
    /// From one baseline to the next (ascent, descent and the font's line gap).
    pub line_height: f32,
}

/// How [`Font::layout`] and [`Font::render`] set a text.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextStyle {
    /// Pixels per em, from [`MIN_TEXT_SIZE`] to [`MAX_TEXT_SIZE`].
    pub size: f32,
    /// Baseline-to-baseline distance as a multiple of the font's line height, 0.5 to 4.
    pub line_spacing: f32,
    /// How lines shorter than the widest sit in the layout box.
    pub align: Align,
    /// Outline radius in pixels (0: none), up to [`MAX_OUTLINE`].
    pub outline: f32,
}

impl Default for TextStyle {
    /// 16 px, single-spaced, left-aligned, no outline.
    fn default() -> Self {
        TextStyle::new(16.0)
    }
}

impl TextStyle {
    /// `size` pixels per em, single-spaced, left-aligned, no outline.
    pub fn new(size: f32) -> TextStyle {
        TextStyle {
            size,
            line_spacing: 1.0,
            align: Align::Left,
            outline: 0.0,
        }
    }

    /// The same style with an outline of `radius` pixels.
    pub fn with_outline(self, radius: f32) -> TextStyle {
        TextStyle {
            outline: radius,
            ..self
        }
    }

    /// The same style with lines aligned by `align`.
    pub fn aligned(self, align: Align) -> TextStyle {
        TextStyle { align, ..self }
    }
}

/// How the lines of a text sit in its layout box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Align {
    #[default]
    Left,
    Center,
    Right,
}

impl Align {
    fn fraction(self) -> f32 {
        match self {
            Align::Left => 0.0,
            Align::Center => 0.5,
            Align::Right => 1.0,
        }
    }
}

named_enum! {
    /// A point of a box that is put on a given position: its corners, the middles of its
    /// sides, its centre. Named as scene files name them (`anchor = "top-left"`).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Anchor("anchor") {
        #[default]
        TopLeft = "top-left",
        Top = "top",
        TopRight = "top-right",
        Left = "left",
        Center = "center",
        Right = "right",
        BottomLeft = "bottom-left",
        Bottom = "bottom",
        BottomRight = "bottom-right",
    }
}

impl Anchor {
    /// The anchor as fractions of the box's width and height from its top-left corner:
    /// `(0, 0)` top-left, `(0.5, 1)` bottom centre.
    pub fn fractions(self) -> (f32, f32) {
        match self {
            Anchor::TopLeft => (0.0, 0.0),
            Anchor::Top => (0.5, 0.0),
            Anchor::TopRight => (1.0, 0.0),
            Anchor::Left => (0.0, 0.5),
            Anchor::Center => (0.5, 0.5),
            Anchor::Right => (1.0, 0.5),
            Anchor::BottomLeft => (0.0, 1.0),
            Anchor::Bottom => (0.5, 1.0),
            Anchor::BottomRight => (1.0, 1.0),
        }
    }
}

/// A laid-out text: the layout box's size and metrics, in pixels, and the positioned glyphs.
#[derive(Debug, Clone)]
pub struct TextLayout {
    /// The widest line's advance width.
    pub width: f32,
    /// `ascent + descent + (lines - 1) * line_height`.
    pub height: f32,
    /// From the top of the box to the first baseline.
    pub ascent: f32,
    /// From the last baseline to the bottom of the box.
    pub descent: f32,
    /// From one baseline to the next (the style's spacing applied).
    pub line_height: f32,
    /// The number of lines (at least 1).
    pub lines: usize,
    glyphs: Vec<Glyph>,
}

impl TextLayout {
    /// The number of glyphs set (characters skipped as control characters excluded).
    pub fn glyph_count(&self) -> usize {
        self.glyphs.len()
    }
}

/// A coverage mask: `width × height` values from 0 (none) to 1 (full), row by row, top row
/// first.
#[derive(Debug, Clone, PartialEq)]
pub struct Mask {
    pub width: u32,
    pub height: u32,
    pub coverage: Vec<f32>,
}

impl Mask {
    fn new(width: u32, height: u32) -> Mask {
        Mask {
            width,
            height,
            coverage: vec![0.0; width as usize * height as usize],
        }
    }

    fn empty() -> Mask {
        Mask::new(0, 0)
    }

    /// The coverage at `(x, y)`, 0 outside the mask.
    pub fn get(&self, x: i64, y: i64) -> f32 {
        if (0..i64::from(self.width)).contains(&x) && (0..i64::from(self.height)).contains(&y) {
            self.coverage[y as usize * self.width as usize + x as usize]
        } else {
            0.0
        }
    }

    /// Whether no pixel has any coverage.
    pub fn is_blank(&self) -> bool {
        self.coverage.iter().all(|&c| c <= 0.0)
    }

    /// The smallest box `(x0, y0, x1, y1)` (ends exclusive) holding every covered pixel.
    pub fn ink_bounds(&self) -> Option<(u32, u32, u32, u32)> {
        let w = self.width as usize;
        let mut b: Option<(u32, u32, u32, u32)> = None;
        for (i, &c) in self.coverage.iter().enumerate() {
            if c > 0.0 {
                let (x, y) = ((i % w) as u32, (i / w) as u32);
                b = Some(match b {
                    None => (x, y, x + 1, y + 1),
                    Some((x0, y0, x1, y1)) => (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1)),
                });
            }
        }
        b
    }

    /// The pixels of the mask with coverage that fall inside a `width × height` image when the
    /// mask's top-left pixel is at `(x, y)` there: `(image x, image y, coverage)`, row by row.
    pub fn clipped(
        &self,
        (x, y): (i32, i32),
        width: u32,
        height: u32,
    ) -> impl Iterator<Item = (u32, u32, f32)> + '_ {
        let (x, y) = (i64::from(x), i64::from(y));
        let mx0 = (-x).clamp(0, i64::from(self.width));
        let mx1 = (i64::from(width) - x).clamp(mx0, i64::from(self.width));
        let my0 = (-y).clamp(0, i64::from(self.height));
        let my1 = (i64::from(height) - y).clamp(my0, i64::from(self.height));
        let w = self.width as usize;
        (my0..my1).flat_map(move |my| {
            (mx0..mx1).filter_map(move |mx| {
                let c = self.coverage[my as usize * w + mx as usize];
                (c > 0.0).then(|| ((mx + x) as u32, (my + y) as u32, c))
            })
        })
    }

    /// The mask dilated by a disc of `radius` pixels, antialiased: each pixel takes the most
    /// of `c(q) + radius - |p - q|` (clamped to [0, 1]) over the pixels `q` near it, so a fully
    /// covered pixel's disc is solid to `radius` and fades over the next pixel. Pixels whose
    /// eight neighbours are all fully covered are not spread (their discs lie within their
    /// neighbours'), which keeps the cost to the outline's length times the disc's area.
    fn dilate(&self, radius: f32) -> Mask {
        let (w, h) = (i64::from(self.width), i64::from(self.height));
        let mut out = self.clone();
        let reach = radius.ceil() as i64 + 1;
        for y in 0..h {
            for x in 0..w {
                let c = self.get(x, y);
                if c <= 0.0 {
                    continue;
                }
                let interior = c >= 1.0
                    && (-1..=1).all(|dy| (-1..=1).all(|dx| self.get(x + dx, y + dy) >= 1.0));
                if interior {
                    continue;
                }
                for dy in -reach..=reach {
                    let py = y + dy;
                    if !(0..h).contains(&py) {
                        continue;
                    }
                    for dx in -reach..=reach {
                        let px = x + dx;
                        if !(0..w).contains(&px) {
                            continue;
                        }
                        let d = ((dx * dx + dy * dy) as f32).sqrt();
                        let v = (c + radius - d).clamp(0.0, 1.0);
                        let o = &mut out.coverage[(py * w + px) as usize];
                        if v > *o {
                            *o = v;
                        }
                    }
                }
            }
        }
        out
    }

    /// The mask turned a quarter turn counter-clockwise (for text that reads upwards).
    fn rotated_ccw(&self) -> Mask {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut out = Mask::new(self.height, self.width);
        for y in 0..h {
            for x in 0..w {
                // (x, y) goes to (y, w - 1 - x) in the h-wide result.
                out.coverage[(w - 1 - x) * h + y] = self.coverage[y * w + x];
            }
        }
        out
    }
}

/// A rasterized text ([`Font::render`]): its layout, the ink's mask and the outline's mask on
/// one grid, and where that grid sits relative to the layout box.
#[derive(Debug, Clone)]
pub struct RenderedText {
    pub layout: TextLayout,
    /// The position of the grid's top-left pixel relative to the layout box's top-left
    /// corner: `(left, top)`, usually negative by the outline's padding or a glyph's overhang.
    pub left: i32,
    pub top: i32,
    /// The ink's coverage.
    pub fill: Mask,
    /// The outline's coverage (the ink dilated; it includes the ink), the same size as
    /// `fill`; `None` when the style has no outline.
    pub outline: Option<Mask>,
    /// The covered pixels' box `(x0, y0, x1, y1)` (ends exclusive) relative to the layout
    /// box's top-left corner; `None` when nothing is inked.
    pub ink: Option<(i32, i32, i32, i32)>,
}

impl RenderedText {
    /// Where the grid's top-left pixel goes in an image so that the layout box's `anchor`
    /// lands on `at` (whole pixels, rounded to nearest).
    pub fn place(&self, at: (f32, f32), anchor: Anchor) -> (i32, i32) {
        let (fx, fy) = anchor.fractions();
        let (w, h) = (self.layout.width, self.layout.height);
        let x0 = (at.0 - fx * w).round();
        let y0 = (at.1 - fy * h).round();
        (
            clamp_i32(x0 as i64 + i64::from(self.left)),
            clamp_i32(y0 as i64 + i64::from(self.top)),
        )
    }

    /// Like [`RenderedText::place`], for the box of the inked pixels instead of the layout box:
    /// exact margins from an edge, or ink centred on a point whatever the letters' shapes.
    /// Blank text is placed by its layout box.
    pub fn place_ink(&self, at: (f32, f32), anchor: Anchor) -> (i32, i32) {
        let Some((x0, y0, x1, y1)) = self.ink else {
            return self.place(at, anchor);
        };
        let (fx, fy) = anchor.fractions();
        let bx = (at.0 - fx * (x1 - x0) as f32).round() as i64;
        let by = (at.1 - fy * (y1 - y0) as f32).round() as i64;
        // Ink pixel (x0, y0) goes to (bx, by); the grid's (0, 0) is (left, top) in box terms.
        (
            clamp_i32(bx + i64::from(self.left) - i64::from(x0)),
            clamp_i32(by + i64::from(self.top) - i64::from(y0)),
        )
    }

    /// Whether there is nothing to draw.
    pub fn is_blank(&self) -> bool {
        self.ink.is_none()
    }

    /// The text turned a quarter turn counter-clockwise, reading upwards (a vertical axis
    /// label). The layout box turns with it: its width and height swap, `left`/`top` are the
    /// turned grid's position relative to the turned box's top-left corner.
    pub fn rotated_ccw(&self) -> RenderedText {
        let (w, h) = (self.layout.width, self.layout.height);
        // Box point (x, y) goes to (y, w - x); with the grid at (left, top) and `gw` wide, the
        // grid's right column (left + gw) becomes the top row.
        let gw = self.fill.width as i32;
        let box_w = w.round() as i32;
        let mut layout = self.layout.clone();
        layout.width = h;
        layout.height = w;
        RenderedText {
            layout,
            left: self.top,
            top: box_w - (self.left + gw),
            fill: self.fill.rotated_ccw(),
            outline: self.outline.as_ref().map(Mask::rotated_ccw),
            ink: self
                .ink
                .map(|(x0, y0, x1, y1)| (y0, box_w - x1, y1, box_w - x0)),
        }
    }

    /// Composites the text over an 8-bit sRGB image with its grid's top-left pixel at `pos`
    /// (from [`RenderedText::place`]): the outline in `outline` (when the text has one), then
    /// the ink in `fill`. Colours are straight-alpha sRGB; each mask's coverage times the
    /// colour's alpha is the alpha of a straight-alpha "over" computed on the encoded values,
    /// rounded to the nearest code. Pixels outside the image are skipped.
    pub fn draw_rgba8(
        &self,
        image: &mut RgbaImage,
        pos: (i32, i32),
        fill: Rgba<u8>,
        outline: Rgba<u8>,
    ) {
        let (w, h) = image.dimensions();
        let layers = self.outline.iter().map(|m| (m, outline));
        for (mask, color) in layers.chain(std::iter::once((&self.fill, fill))) {
            let alpha = f32::from(color[3]) / 255.0;
            for (x, y, c) in mask.clipped(pos, w, h) {
                let p = image.get_pixel_mut(x, y);
                *p = over_rgba8(color, alpha * c, *p);
            }
        }
    }

    /// Composites the text over linear premultiplied RGBA pixels (a film's, row by row,
    /// `width` wide, `pixels.len() / width` high) with its grid's top-left pixel at `pos`.
    /// `fill` and `outline` are premultiplied linear colours (opaque white is `Vec4::ONE`);
    /// each pixel becomes `colour * c + pixel * (1 - colour.w * c)` for the mask's coverage
    /// `c`, the outline first. Pixels outside the image are skipped.
    pub fn draw_linear(
        &self,
        pixels: &mut [Vec4],
        width: u32,
        pos: (i32, i32),
        fill: Vec4,
        outline: Vec4,
    ) {
        if width == 0 {
            return;
        }
        let height = (pixels.len() / width as usize) as u32;
        let layers = self.outline.iter().map(|m| (m, outline));
        for (mask, color) in layers.chain(std::iter::once((&self.fill, fill))) {
            for (x, y, c) in mask.clipped(pos, width, height) {
                let p = &mut pixels[y as usize * width as usize + x as usize];
                *p = color * c + *p * (1.0 - color.w * c);
            }
        }
    }
}

fn clamp_i32(v: i64) -> i32 {
    v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
}

/// Straight-alpha "over" of `color` with alpha `a` (0..1) on `dst`, on the encoded values.
fn over_rgba8(color: Rgba<u8>, a: f32, dst: Rgba<u8>) -> Rgba<u8> {
    if a <= 0.0 {
        return dst;
    }
    let da = f32::from(dst[3]) / 255.0;
    let out_a = a + da * (1.0 - a);
    let mut out = [0u8; 4];
    for i in 0..3 {
        let v = (f32::from(color[i]) * a + f32::from(dst[i]) * da * (1.0 - a)) / out_a;
        out[i] = v.round().clamp(0.0, 255.0) as u8;
    }
    out[3] = (out_a * 255.0).round().clamp(0.0, 255.0) as u8;
    Rgba(out)
}

#[cfg(test)]
mod tests;
