//! PNG files: films to 8- or 16-bit sRGB codes through exposure, clamping and the sRGB curve
//! (with a table for the 8-bit codes), and PNG files back to linear premultiplied films.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use ::image::codecs::png::{CompressionType, FilterType, PngDecoder, PngEncoder};
use ::image::{DynamicImage, ImageDecoder, ImageEncoder, Limits};
use glam::Vec4;

use super::atomic::write_atomically;
use super::srgb::{srgb_decode, srgb_encode};
use super::{ImageError, MAX_EXPOSURE, check_pixels, check_read_size, io_error};
use crate::render::film::Film;

/// Bits per channel of a PNG.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PngDepth {
    /// 8 bits per channel: the usual frame for movies and previews.
    #[default]
    Eight,
    /// 16 bits per channel: no banding in dark gradients.
    Sixteen,
}

/// How [`write_png`] encodes a film.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PngOptions {
    /// Bits per channel.
    pub bit_depth: PngDepth,
    /// Exposure in stops: linear values are multiplied by `2^exposure` before clamping and
    /// encoding. Finite, within ±[`MAX_EXPOSURE`]. Alpha is not exposed.
    pub exposure: f32,
    /// Write RGBA (straight alpha, the film's colour divided by its alpha) instead of RGB (the
    /// film's premultiplied colour, i.e. over black).
    pub alpha: bool,
}

impl Default for PngOptions {
    /// 8-bit RGB at exposure 0.
    fn default() -> Self {
        PngOptions {
            bit_depth: PngDepth::Eight,
            exposure: 0.0,
            alpha: false,
        }
    }
}

/// Writes `film` to `path` as a PNG, atomically (module docs).
///
/// Per colour channel: `v * 2^exposure`, clamped to [0, 1], [`srgb_encode`]d, times 255 or
/// 65535, rounded to the nearest integer. Alpha (with `options.alpha`): clamped to [0, 1],
/// times 255 or 65535, rounded; the colour is divided by it first (where it is 0 the colour is
/// written as 0). The PNG carries no colour-space chunk; viewers assume sRGB.
///
/// # Errors
///
/// [`ImageError::BadExposure`], [`ImageError::NonFinitePixel`] (nothing is written), and the
/// file errors of an atomic write: [`ImageError::MissingFolder`], [`ImageError::Io`].
pub fn write_png(film: &Film, path: &Path, options: &PngOptions) -> Result<(), ImageError> {
    if !options.exposure.is_finite() || options.exposure.abs() > MAX_EXPOSURE {
        return Err(ImageError::BadExposure {
            path: path.to_path_buf(),
            exposure: options.exposure,
        });
    }
    check_pixels(film, path)?;
    let bytes = encode_png(film, options).map_err(|source| ImageError::Png {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomically(path, &bytes)
}

/// The colour and alpha to encode for one premultiplied pixel.
#[inline]
fn straight(pixel: Vec4, alpha: bool) -> (glam::Vec3, f32) {
    if !alpha {
        return (pixel.truncate(), 1.0);
    }
    let a = pixel.w.clamp(0.0, 1.0);
    if a > 0.0 {
        (pixel.truncate() / a, a)
    } else {
        (glam::Vec3::ZERO, 0.0)
    }
}

/// One colour channel: exposed linear value to the rounded code, `0..=max`.
#[inline]
pub(super) fn encode_channel(exposed: f32, max: f32) -> u32 {
    // `exposed` is finite or ±inf (overexposed); clamp maps both into [0, 1]. Adding 0.5 and
    // truncating rounds to nearest for these non-negative values.
    (srgb_encode(exposed.clamp(0.0, 1.0)) * max + 0.5) as u32
}

/// The 8-bit colour code of an exposed linear value, exactly as `encode_channel(v, 255)` gives
/// it, from a table instead of a `powf`: 3 to 5 times faster over a frame (timing test).
///
/// Buckets by the float's bits: exponent and the top 8 mantissa bits, for values from 2^-14 to
/// 1 (3585 buckets; everything below 2^-14 is code 0). Over a bucket the value changes by at
/// most 1/256 of itself, the sRGB curve by at most 0.44 of a code, so a bucket holds its lowest
/// code and the least value that reaches the next code. Each threshold is found by bisection
/// with `encode_channel` itself, so the table gives the same codes as the formula (checked for
/// every bucket boundary and a dense sweep by the tests).
#[inline]
pub(super) fn encode_channel_8(exposed: f32) -> u8 {
    // Not clamp(): this maps NaN (never reached: writers refuse it) and -0.0 to +0.0, whose
    // bits index the table.
    let v = if exposed > 0.0 { exposed.min(1.0) } else { 0.0 };
    let bits = v.to_bits();
    let table = srgb8_table();
    let i = ((bits >> 15) as usize).saturating_sub(SRGB8_FIRST_BUCKET);
    let (threshold, base) = table[i];
    base + u8::from(v >= threshold)
}

/// `bits >> 15` of 2^-14, the first bucket of [`srgb8_table`].
pub(super) const SRGB8_FIRST_BUCKET: usize = (113 << 23) >> 15;

/// Buckets from 2^-14 up to and including the one that starts at 1.0.
pub(super) const SRGB8_BUCKETS: usize = ((127 << 23) >> 15) - SRGB8_FIRST_BUCKET + 1;

/// Per bucket: the least value with the next code (`INFINITY` when the bucket has one code),
/// and the bucket's lowest code. Built once, in about a millisecond.
pub(super) fn srgb8_table() -> &'static [(f32, u8); SRGB8_BUCKETS] {
    static TABLE: std::sync::OnceLock<Box<[(f32, u8); SRGB8_BUCKETS]>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut table = Box::new([(f32::INFINITY, 0u8); SRGB8_BUCKETS]);
        for (i, entry) in table.iter_mut().enumerate() {
            let first = ((SRGB8_FIRST_BUCKET + i) << 15) as u32;
            // The bucket at 1.0 holds only 1.0 after clamping.
            let last = if i + 1 == SRGB8_BUCKETS {
                first
            } else {
                first + (1 << 15) - 1
            };
            let code = |bits: u32| encode_channel(f32::from_bits(bits), 255.0);
            let (low, high) = (code(first), code(last));
            debug_assert!(high <= low + 1, "more than one code step in a bucket");
            *entry = (f32::INFINITY, low as u8);
            if high > low {
                // Least bits in (first, last] whose code is `high`.
                let (mut lo, mut hi) = (first, last);
                while hi - lo > 1 {
                    let mid = lo + (hi - lo) / 2;
                    if code(mid) > low { hi = mid } else { lo = mid }
                }
                entry.0 = f32::from_bits(hi);
            }
        }
        table
    })
}

#[inline]
fn encode_alpha(a: f32, max: f32) -> u32 {
    (a.clamp(0.0, 1.0) * max + 0.5) as u32
}

pub(super) fn encode_png(
    film: &Film,
    options: &PngOptions,
) -> Result<Vec<u8>, ::image::ImageError> {
    let scale = options.exposure.exp2();
    let channels = if options.alpha { 4 } else { 3 };
    let pixels = film.pixels();
    let (raw, color) = match options.bit_depth {
        PngDepth::Eight => {
            let mut raw = Vec::with_capacity(pixels.len() * channels);
            for &p in pixels {
                let (rgb, a) = straight(p, options.alpha);
                let rgb = rgb * scale;
                raw.push(encode_channel_8(rgb.x));
                raw.push(encode_channel_8(rgb.y));
                raw.push(encode_channel_8(rgb.z));
                if options.alpha {
                    raw.push(encode_alpha(a, 255.0) as u8);
                }
            }
            let color = if options.alpha {
                ::image::ExtendedColorType::Rgba8
            } else {
                ::image::ExtendedColorType::Rgb8
            };
            (raw, color)
        }
        PngDepth::Sixteen => {
            // The encoder takes 16-bit samples in native byte order.
            let mut raw = Vec::with_capacity(pixels.len() * channels * 2);
            for &p in pixels {
                let (rgb, a) = straight(p, options.alpha);
                let rgb = rgb * scale;
                for v in [rgb.x, rgb.y, rgb.z] {
                    raw.extend_from_slice(&(encode_channel(v, 65535.0) as u16).to_ne_bytes());
                }
                if options.alpha {
                    raw.extend_from_slice(&(encode_alpha(a, 65535.0) as u16).to_ne_bytes());
                }
            }
            let color = if options.alpha {
                ::image::ExtendedColorType::Rgba16
            } else {
                ::image::ExtendedColorType::Rgb16
            };
            (raw, color)
        }
    };
    let mut bytes = Vec::new();
    // Fast deflate with adaptive filtering: a few percent larger than the default level and
    // several times faster (see the timing test).
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Adaptive)
        .write_image(&raw, film.width(), film.height(), color)?;
    Ok(bytes)
}

/// Reads a PNG (8- or 16-bit; grey, grey+alpha, RGB or RGBA; palette images expanded) into a
/// film: each colour code through [`srgb_decode`] to linear, alpha linear (1 when the file has
/// none), the colour multiplied by alpha (the film is premultiplied). The exposure the file was
/// written with is not known and not undone. Any colour-space chunk in the file is ignored: the
/// codes are taken as sRGB.
///
/// # Errors
///
/// [`ImageError::Io`] when the file cannot be opened, [`ImageError::Png`] when it does not
/// decode, [`ImageError::Unsupported`] when a side exceeds [`MAX_DIMENSION`].
///
/// [`MAX_DIMENSION`]: crate::render::film::MAX_DIMENSION
pub fn read_png(path: &Path) -> Result<Film, ImageError> {
    let png_error = |source| ImageError::Png {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io_error(path, "cannot open the file"))?;
    // The size is checked against MAX_DIMENSION before anything is decoded, so the decoder's own
    // allocation limit (512 MiB, below a 16K 16-bit RGBA image) is lifted.
    let decoder =
        PngDecoder::with_limits(BufReader::new(file), Limits::no_limits()).map_err(png_error)?;
    let (width, height) = decoder.dimensions();
    check_read_size(path, width as usize, height as usize)?;
    let image = DynamicImage::from_decoder(decoder).map_err(png_error)?;
    let has_alpha = image.color().has_alpha();
    let sixteen = image.color().bytes_per_pixel() / image.color().channel_count() > 1;
    let pixels = if sixteen {
        let lut: Vec<f32> = (0..=u16::MAX)
            .map(|c| srgb_decode(f32::from(c) / 65535.0))
            .collect();
        let rgba = image.into_rgba16();
        rgba.pixels()
            .map(|p| {
                let [r, g, b, a] = p.0;
                let a = if has_alpha {
                    f32::from(a) / 65535.0
                } else {
                    1.0
                };
                let rgb = glam::Vec3::new(lut[r as usize], lut[g as usize], lut[b as usize]);
                (rgb * a).extend(a)
            })
            .collect()
    } else {
        let lut: Vec<f32> = (0..=u8::MAX)
            .map(|c| srgb_decode(f32::from(c) / 255.0))
            .collect();
        let rgba = image.into_rgba8();
        rgba.pixels()
            .map(|p| {
                let [r, g, b, a] = p.0;
                let a = if has_alpha { f32::from(a) / 255.0 } else { 1.0 };
                let rgb = glam::Vec3::new(lut[r as usize], lut[g as usize], lut[b as usize]);
                (rgb * a).extend(a)
            })
            .collect()
    };
    Film::from_pixels(width, height, pixels).map_err(|source| ImageError::Film {
        path: path.to_path_buf(),
        source,
    })
}
