//! Images as their files store them: PNG codes over 255 or 65535, EXR floats as written;
//! whether two of them can be compared at all; and the difference of two images as a picture.
//!
//! The crate's own readers ([`read_png`](crate::output::image::read_png),
//! [`read_exr`](crate::output::image::read_exr)) return linear premultiplied films, which is
//! the right thing for rendering and the wrong one for comparing: a linearized PNG turns one
//! code of difference into anything from 0.0003 to 0.004. So PNGs are decoded here again
//! through the `image` crate (the same decoder), to their stored codes; EXRs go through
//! `read_exr` (which keeps the values as stored) plus a look at the header for an `A` channel,
//! which the film does not record.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use ::image::codecs::png::PngDecoder;
use ::image::{DynamicImage, ImageDecoder, Limits};
use glam::Vec4;

use super::GoldenError;
use crate::output::image::{ImageError, PngOptions, read_exr, srgb_decode, write_png};
use crate::render::film::{Film, MAX_DIMENSION};

/// What an image's values mean, so that a PNG is never compared with an EXR.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// sRGB-encoded display values in 0..1: a PNG's codes over 255 or 65535.
    Srgb,
    /// Scene-linear values, premultiplied: an EXR's floats.
    Linear,
}

impl Encoding {
    /// The name in messages and reports.
    pub fn name(self) -> &'static str {
        match self {
            Encoding::Srgb => "sRGB codes (PNG)",
            Encoding::Linear => "linear values (EXR)",
        }
    }
}

/// An image as its file stores it: `width × height` pixels of 3 (RGB) or 4 (RGBA) `f32`
/// values, interleaved, row by row, top row first (value `c` of pixel `(x, y)` is at
/// `(y * width + x) * channels + c`).
#[derive(Clone, PartialEq)]
pub struct Image {
    width: u32,
    height: u32,
    channels: usize,
    encoding: Encoding,
    data: Vec<f32>,
}

impl std::fmt::Debug for Image {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Image")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("channels", &self.channels)
            .field("encoding", &self.encoding)
            .finish_non_exhaustive()
    }
}

impl Image {
    /// An image from its values (layout in the type's docs). Values may be anything, NaN
    /// included: judging them is [`compare_images`](super::compare_images)' job.
    ///
    /// # Errors
    ///
    /// [`GoldenError::BadData`] when a side is 0 or beyond [`MAX_DIMENSION`], `channels` is not
    /// 3 or 4, or `data.len()` is not `width * height * channels`.
    pub fn new(
        width: u32,
        height: u32,
        channels: usize,
        encoding: Encoding,
        data: Vec<f32>,
    ) -> Result<Image, GoldenError> {
        if width == 0 || height == 0 || width > MAX_DIMENSION || height > MAX_DIMENSION {
            return Err(GoldenError::BadData(format!(
                "image size {width}x{height}: each side must be between 1 and {MAX_DIMENSION} pixels"
            )));
        }
        if channels != 3 && channels != 4 {
            return Err(GoldenError::BadData(format!(
                "{channels} channels: expected 3 (RGB) or 4 (RGBA)"
            )));
        }
        let expected = width as usize * height as usize * channels;
        if data.len() != expected {
            return Err(GoldenError::BadData(format!(
                "{} values for a {width}x{height} image of {channels} channels, expected {expected}",
                data.len()
            )));
        }
        Ok(Image {
            width,
            height,
            channels,
            encoding,
            data,
        })
    }

    /// A film's values as an EXR would store them: linear, premultiplied, RGB or RGBA.
    pub fn from_film(film: &Film, alpha: bool) -> Image {
        let channels = if alpha { 4 } else { 3 };
        let mut data = Vec::with_capacity(film.pixels().len() * channels);
        for p in film.pixels() {
            data.extend_from_slice(&p.to_array()[..channels]);
        }
        Image {
            width: film.width(),
            height: film.height(),
            channels,
            encoding: Encoding::Linear,
            data,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Values per pixel: 3 (RGB) or 4 (RGBA).
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Whether the image has an alpha channel.
    pub fn has_alpha(&self) -> bool {
        self.channels == 4
    }

    /// What the values mean.
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    /// All values, interleaved (layout in the type's docs).
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// Value `channel` of pixel `(x, y)`.
    ///
    /// # Panics
    ///
    /// When the pixel or the channel is outside the image.
    pub fn value(&self, x: u32, y: u32, channel: usize) -> f32 {
        assert!(x < self.width && y < self.height && channel < self.channels);
        self.data[(y as usize * self.width as usize + x as usize) * self.channels + channel]
    }
}

/// Reads a PNG or an EXR, by extension (any case), as stored (module docs).
///
/// - PNG, 8 or 16 bits: codes over 255 or 65535. Grey becomes RGB, grey + alpha RGBA, palette
///   images (and a `tRNS` transparency) are expanded as the decoder expands them; alpha is the
///   file's straight alpha. Colour-space chunks are ignored.
/// - EXR, half, float or uint samples: the first part with R, G and B, its values as `f32`; A
///   when that part has an `A` channel.
///
/// # Errors
///
/// [`GoldenError::NotFound`] when nothing is at `path`; [`GoldenError::Extension`] for another
/// extension; [`GoldenError::Image`] when the file cannot be read or decoded, or a side exceeds
/// [`MAX_DIMENSION`].
pub fn load_image(path: &Path) -> Result<Image, GoldenError> {
    if matches!(std::fs::metadata(path), Err(e) if e.kind() == std::io::ErrorKind::NotFound) {
        return Err(GoldenError::NotFound {
            path: path.to_path_buf(),
        });
    }
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let png = match extension.as_deref() {
        Some("png") => true,
        Some("exr") => false,
        _ => {
            return Err(GoldenError::Extension {
                path: path.to_path_buf(),
            });
        }
    };
    if png { load_png(path) } else { load_exr(path) }
}

fn load_png(path: &Path) -> Result<Image, GoldenError> {
    let png_error = |source| ImageError::Png {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(|source| ImageError::Io {
        path: path.to_path_buf(),
        what: "cannot open the file".to_owned(),
        source,
    })?;
    // As `read_png`: the size is checked before anything is decoded, so the decoder's own
    // allocation limit can be lifted.
    let decoder =
        PngDecoder::with_limits(BufReader::new(file), Limits::no_limits()).map_err(png_error)?;
    let (width, height) = decoder.dimensions();
    if width == 0 || height == 0 || width > MAX_DIMENSION || height > MAX_DIMENSION {
        return Err(ImageError::Unsupported {
            path: path.to_path_buf(),
            message: format!(
                "image size {width}x{height}: each side must be between 1 and {MAX_DIMENSION} pixels"
            ),
        }
        .into());
    }
    let image = DynamicImage::from_decoder(decoder).map_err(png_error)?;
    let color = image.color();
    let channels = if color.has_alpha() { 4 } else { 3 };
    let sixteen = color.bytes_per_pixel() / color.channel_count() > 1;
    let data: Vec<f32> = match (sixteen, channels) {
        (true, 4) => image
            .into_rgba16()
            .into_raw()
            .into_iter()
            .map(|c| f32::from(c) / 65535.0)
            .collect(),
        (true, _) => image
            .into_rgb16()
            .into_raw()
            .into_iter()
            .map(|c| f32::from(c) / 65535.0)
            .collect(),
        (false, 4) => image
            .into_rgba8()
            .into_raw()
            .into_iter()
            .map(|c| f32::from(c) / 255.0)
            .collect(),
        (false, _) => image
            .into_rgb8()
            .into_raw()
            .into_iter()
            .map(|c| f32::from(c) / 255.0)
            .collect(),
    };
    Image::new(width, height, channels, Encoding::Srgb, data)
}

fn load_exr(path: &Path) -> Result<Image, GoldenError> {
    // The header first (read_exr reads it too, and checks the sizes): does the part read_exr
    // takes, the first with R, G and B, have alpha?
    let meta =
        ::exr::meta::MetaData::read_from_file(path, false).map_err(|source| ImageError::Exr {
            path: path.to_path_buf(),
            source,
        })?;
    let has = |h: &::exr::meta::header::Header, name: &str| {
        h.channels.list.iter().any(|c| c.name == *name)
    };
    let alpha = meta
        .headers
        .iter()
        .find(|h| has(h, "R") && has(h, "G") && has(h, "B"))
        .is_some_and(|h| has(h, "A"));
    let film = read_exr(path)?;
    Ok(Image::from_film(&film, alpha))
}

/// The colour of a non-finite value in a difference image: magenta.
const NON_FINITE_COLOUR: [f32; 3] = [1.0, 0.0, 1.0];

/// Why two images cannot be compared value by value, if they cannot: sizes, channels or
/// encodings that differ. Both [`diff_image`] and the comparison ask it first.
pub(super) fn mismatch(golden: &Image, actual: &Image) -> Option<String> {
    if (golden.width(), golden.height()) != (actual.width(), actual.height()) {
        return Some(format!(
            "size mismatch: the golden is {}x{}, the actual image {}x{}",
            golden.width(),
            golden.height(),
            actual.width(),
            actual.height()
        ));
    }
    if golden.channels() != actual.channels() {
        let names = |n: usize| if n == 4 { "RGBA" } else { "RGB" };
        return Some(format!(
            "channel mismatch: the golden has {} channels ({}), the actual image {} ({})",
            golden.channels(),
            names(golden.channels()),
            actual.channels(),
            names(actual.channels())
        ));
    }
    if golden.encoding() != actual.encoding() {
        return Some(format!(
            "format mismatch: the golden holds {}, the actual image {}",
            golden.encoding().name(),
            actual.encoding().name()
        ));
    }
    None
}

/// The difference of two images as an RGB picture of display values (0..1, [`Encoding::Srgb`],
/// what [`write_diff_png`] stores as codes), the size of the images:
///
/// - plain: each colour channel `min(1, |golden − actual| × scale)` (alpha differences do not
///   show; the heat map shows them);
/// - `heatmap`: the pixel's largest error over all compared channels, alpha included, relative
///   to `fail` (`r = error / fail`), on a ramp black (`r = 0`) → blue (`r = 1`, the threshold) →
///   red (`r = 2`) → yellow (`r = 4`) → white (`r ≥ 16`): linear below the threshold, in
///   `log2 r` above it, so every failing pixel is red or brighter. With `fail = 0` any error is
///   white.
///
/// A pixel where either image holds NaN or an infinity is magenta in both forms.
///
/// # Errors
///
/// [`GoldenError::NotComparable`] when the sizes, channels or encodings differ;
/// [`GoldenError::BadData`] when `scale` is not finite and positive.
pub fn diff_image(
    golden: &Image,
    actual: &Image,
    scale: f32,
    heatmap: bool,
    fail: f32,
) -> Result<Image, GoldenError> {
    if let Some(reason) = mismatch(golden, actual) {
        return Err(GoldenError::NotComparable(reason));
    }
    if !(scale.is_finite() && scale > 0.0) {
        return Err(GoldenError::BadData(format!(
            "difference scale {scale}: expected a finite value above 0"
        )));
    }
    let n = golden.channels;
    let mut data = Vec::with_capacity(golden.width as usize * golden.height as usize * 3);
    for (g, a) in golden.data.chunks_exact(n).zip(actual.data.chunks_exact(n)) {
        if g.iter().chain(a).any(|v| !v.is_finite()) {
            data.extend_from_slice(&NON_FINITE_COLOUR);
            continue;
        }
        if heatmap {
            let error = g
                .iter()
                .zip(a)
                .map(|(g, a)| (f64::from(*g) - f64::from(*a)).abs())
                .fold(0.0, f64::max);
            data.extend_from_slice(&heat(error, f64::from(fail)));
        } else {
            for c in 0..3 {
                let d = (f64::from(g[c]) - f64::from(a[c])).abs() * f64::from(scale);
                data.push(d.min(1.0) as f32);
            }
        }
    }
    Image::new(golden.width, golden.height, 3, Encoding::Srgb, data)
}

/// The heat map's colour of one pixel's error (see [`diff_image`]).
fn heat(error: f64, fail: f64) -> [f32; 3] {
    if error == 0.0 {
        return [0.0; 3];
    }
    let r = if fail > 0.0 {
        error / fail
    } else {
        f64::INFINITY
    };
    if r <= 1.0 {
        return [0.0, 0.0, r as f32];
    }
    // Stops in log2 r: blue at 0, red at 1, yellow at 2, white at 4 and beyond.
    const STOPS: [(f64, [f64; 3]); 4] = [
        (0.0, [0.0, 0.0, 1.0]),
        (1.0, [1.0, 0.0, 0.0]),
        (2.0, [1.0, 1.0, 0.0]),
        (4.0, [1.0, 1.0, 1.0]),
    ];
    let u = r.log2().min(4.0);
    let k = STOPS.windows(2).position(|w| u <= w[1].0).unwrap_or(2);
    let ((u0, c0), (u1, c1)) = (STOPS[k], STOPS[k + 1]);
    let s = (u - u0) / (u1 - u0);
    [0, 1, 2].map(|i| (c0[i] + (c1[i] - c0[i]) * s) as f32)
}

/// Writes an image of display values in 0..1 ([`diff_image`]'s) as an 8-bit PNG whose codes
/// are the values (rounded to the nearest of 255 steps), RGB, or RGBA when the image has
/// alpha; atomically, through [`write_png`] (the values are linearized for the film that it
/// encodes back, which gives the same codes). Values outside 0..1 are clamped; non-finite ones
/// are refused.
///
/// # Errors
///
/// [`GoldenError::Image`] for a non-finite value or a failed write (the folder must exist).
pub fn write_diff_png(image: &Image, path: &Path) -> Result<(), GoldenError> {
    let n = image.channels;
    let pixels: Vec<Vec4> = image
        .data
        .chunks_exact(n)
        .map(|p| {
            let a = if n == 4 { p[3].clamp(0.0, 1.0) } else { 1.0 };
            // write_png un-premultiplies the colour by alpha and sRGB-encodes it.
            let linear = |v: f32| srgb_decode(v.clamp(0.0, 1.0)) * a;
            Vec4::new(linear(p[0]), linear(p[1]), linear(p[2]), a)
        })
        .collect();
    let film = Film::from_pixels(image.width, image.height, pixels).map_err(|source| {
        ImageError::Film {
            path: path.to_path_buf(),
            source,
        }
    })?;
    let options = PngOptions {
        alpha: n == 4,
        ..PngOptions::default()
    };
    write_png(&film, path, &options)?;
    Ok(())
}
