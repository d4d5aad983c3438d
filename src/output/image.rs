//! Image files: films to PNG (8- or 16-bit sRGB) and EXR (linear half or float), and back.
//!
//! **Radiometry** (DESIGN §3). A [`Film`] holds scene-linear, premultiplied RGBA. The PNG writer
//! is the one place where that becomes display values: multiply by `2^exposure`, clamp to
//! [0, 1], apply the sRGB transfer function ([`srgb_encode`], the exact piecewise curve of IEC
//! 61966-2-1, not a 2.2 gamma), round to the nearest 8- or 16-bit code. Alpha is written
//! linearly; with alpha on, the colour is un-premultiplied first (PNG stores straight alpha),
//! without it the colour is the film's, i.e. composited over black. The EXR writer stores the
//! linear values untouched (EXR is premultiplied by definition), in half or float.
//!
//! **Atomic writes** (DESIGN §6). A writer encodes the whole file in memory, writes it to a
//! temporary file in the destination folder (`.<file name>.tmp-<pid>-<counter>`), flushes and
//! syncs it, and renames it over the destination. A killed render therefore never leaves a
//! truncated frame under the final name; on any error the temporary file is removed and an
//! existing file at the destination is left as it was. The destination folder must exist:
//! writers never create folders (the caller, which knows the output pattern, does), and a
//! missing one is [`ImageError::MissingFolder`].
//!
//! **Refusals.** A non-finite pixel is a renderer bug (DESIGN §6): both writers refuse a film
//! with one, naming the first pixel ([`ImageError::NonFinitePixel`]); the EXR writer checks the
//! AOV layers it writes too ([`ImageError::NonFiniteLayer`]), so a miss's depth must be written
//! as a finite value. The golden checker fails any frame with a NaN or infinity (DESIGN §7).
//!
//! **Readers** ([`read_png`], [`read_exr`]) exist for tests and the golden checker. They return
//! a film in the same convention (linear, premultiplied), take values as they are in the file
//! (non-finite ones included: judging them is the caller's job) and refuse images larger than
//! [`MAX_DIMENSION`] on a side before decoding them.

use std::ffi::OsString;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufReader, Cursor, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use ::image::codecs::png::{CompressionType, FilterType, PngDecoder, PngEncoder};
use ::image::{DynamicImage, ImageDecoder, ImageEncoder, Limits};
use exr::prelude::{
    AnyChannel, AnyChannels, AttributeValue, Blocks, Compression, Encoding, FlatSamples,
    LayerAttributes, LineOrder, ReadChannels, ReadLayers, Text, WritableImage, f16,
};
use glam::Vec4;
use thiserror::Error;

use crate::render::film::{Film, FilmError, MAX_DIMENSION};

/// The largest exposure, in stops, either way. `2^64` already maps any sensible radiance to
/// white or black; the limit keeps `2^exposure` finite and non-zero.
pub const MAX_EXPOSURE: f32 = 64.0;

/// Name of the EXR header attribute (a text vector) in which [`write_exr`] records the AOV
/// channels in the film's order (`"albedo.R"`, `"albedo.G"`, ...). EXR stores channels sorted
/// by name; [`read_exr`] uses this list to restore the film's layer and channel order.
pub const EXR_LAYER_ORDER_ATTRIBUTE: &str = "inbetweenLayerChannels";

/// Why an image could not be written or read. Every message starts with the file's path.
#[derive(Debug, Error)]
pub enum ImageError {
    #[error("{}: {what}: {source}", path.display())]
    Io {
        path: PathBuf,
        what: String,
        #[source]
        source: io::Error,
    },
    #[error(
        "{}: the folder {} does not exist (writers do not create folders; the caller does)",
        path.display(),
        folder.display()
    )]
    MissingFolder { path: PathBuf, folder: PathBuf },
    #[error(
        "{}: pixel ({x}, {y}) is not finite: {value} (a non-finite pixel is a renderer bug)",
        path.display()
    )]
    NonFinitePixel {
        path: PathBuf,
        x: u32,
        y: u32,
        value: Vec4,
    },
    #[error(
        "{}: layer {layer:?}, pixel ({x}, {y}), channel {channel:?} is not finite: {value} \
         (a non-finite value is a renderer bug)",
        path.display()
    )]
    NonFiniteLayer {
        path: PathBuf,
        layer: String,
        x: u32,
        y: u32,
        channel: String,
        value: f32,
    },
    #[error(
        "{}: exposure {exposure} stops: expected a finite value within ±{MAX_EXPOSURE}",
        path.display()
    )]
    BadExposure { path: PathBuf, exposure: f32 },
    #[error("{}: {source}", path.display())]
    Film {
        path: PathBuf,
        #[source]
        source: FilmError,
    },
    #[error("{}: PNG: {source}", path.display())]
    Png {
        path: PathBuf,
        #[source]
        source: ::image::ImageError,
    },
    #[error("{}: EXR: {source}", path.display())]
    Exr {
        path: PathBuf,
        #[source]
        source: exr::error::Error,
    },
    #[error("{}: {message}", path.display())]
    Unsupported { path: PathBuf, message: String },
}

impl ImageError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            ImageError::Io { path, .. }
            | ImageError::MissingFolder { path, .. }
            | ImageError::NonFinitePixel { path, .. }
            | ImageError::NonFiniteLayer { path, .. }
            | ImageError::BadExposure { path, .. }
            | ImageError::Film { path, .. }
            | ImageError::Png { path, .. }
            | ImageError::Exr { path, .. }
            | ImageError::Unsupported { path, .. } => path,
        }
    }
}

fn io_error(path: &Path, what: impl Into<String>) -> impl FnOnce(io::Error) -> ImageError {
    let path = path.to_path_buf();
    let what = what.into();
    move |source| ImageError::Io { path, what, source }
}

// ---------------------------------------------------------------------------------------------
// sRGB

/// The sRGB transfer function (IEC 61966-2-1): linear light to the encoded value, both nominally
/// in [0, 1]. `12.92 x` up to `x = 0.0031308`, then `1.055 x^(1/2.4) - 0.055`. Values below 0
/// take the linear segment and values above 1 the power segment (no clamping); NaN gives NaN.
///
/// With the standard's constants the segments do not quite meet: at the knee the power segment
/// starts 2.6e-8 below the linear one, so the curve steps down once by that much. That is 1/300
/// of a 16-bit step and never changes an 8- or 16-bit code; the curve is kept exact rather than
/// patched.
#[inline]
pub fn srgb_encode(linear: f32) -> f32 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`srgb_encode`]: an encoded sRGB value to linear light. `s / 12.92` up to
/// `s = 0.04045`, then `((s + 0.055) / 1.055)^2.4`. No clamping; NaN gives NaN.
#[inline]
pub fn srgb_decode(encoded: f32) -> f32 {
    if encoded <= 0.040_45 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

// ---------------------------------------------------------------------------------------------
// PNG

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
fn encode_channel(exposed: f32, max: f32) -> u32 {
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
fn encode_channel_8(exposed: f32) -> u8 {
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
const SRGB8_FIRST_BUCKET: usize = (113 << 23) >> 15;

/// Buckets from 2^-14 up to and including the one that starts at 1.0.
const SRGB8_BUCKETS: usize = ((127 << 23) >> 15) - SRGB8_FIRST_BUCKET + 1;

/// Per bucket: the least value with the next code (`INFINITY` when the bucket has one code),
/// and the bucket's lowest code. Built once, in about a millisecond.
fn srgb8_table() -> &'static [(f32, u8); SRGB8_BUCKETS] {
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

fn encode_png(film: &Film, options: &PngOptions) -> Result<Vec<u8>, ::image::ImageError> {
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

// ---------------------------------------------------------------------------------------------
// EXR

/// Sample type of the channels of an EXR.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExrPrecision {
    /// 16-bit half float: 11 significant bits, up to 65504 (larger values are saturated to
    /// 65504, so that the file stays finite). The usual choice for beauty frames.
    #[default]
    Half,
    /// 32-bit float: the film's values exactly.
    Float,
}

/// How [`write_exr`] stores a film.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExrOptions {
    /// Sample type of RGBA and the AOV channels. Two kinds of AOV channel are always written as
    /// float: depth (a layer whose only channel is `Z`) and ids (any channel named `id`), since
    /// half holds integers exactly only up to 2048 and depth to three significant digits.
    pub precision: ExrPrecision,
    /// Write the film's AOV layers too, as channels `<layer>.<channel>` (the EXR convention for
    /// layers in a single-part file).
    pub layers: bool,
}

impl Default for ExrOptions {
    /// Half precision, with the layers.
    fn default() -> Self {
        ExrOptions {
            precision: ExrPrecision::Half,
            layers: true,
        }
    }
}

/// The compression [`write_exr`] uses: ZIP over blocks of 16 scan lines. Lossless (half and
/// float come back bit for bit), read by every EXR reader, deterministic, and on rendered frames
/// smaller than RLE and cheaper than PIZ to decode; the timing test compares them.
pub const EXR_COMPRESSION: Compression = Compression::ZIP16;

/// Writes `film` to `path` as a single-part scan-line EXR, atomically (module docs).
///
/// Channels `R`, `G`, `B`, `A` hold the film's linear premultiplied RGBA; with
/// `options.layers`, each AOV channel is a channel `<layer>.<channel>` (e.g. `albedo.R`,
/// `depth.Z`), and the attribute [`EXR_LAYER_ORDER_ATTRIBUTE`] records their order. The data
/// window is the display window, `(0, 0)` to `(width - 1, height - 1)`, increasing line order,
/// [`EXR_COMPRESSION`]. The same film gives the same bytes.
///
/// # Errors
///
/// [`ImageError::NonFinitePixel`], [`ImageError::NonFiniteLayer`] and [`ImageError::Film`] (a
/// layer whose public fields were left inconsistent): nothing is written. Then the file errors
/// of an atomic write: [`ImageError::MissingFolder`], [`ImageError::Io`].
pub fn write_exr(film: &Film, path: &Path, options: &ExrOptions) -> Result<(), ImageError> {
    check_pixels(film, path)?;
    if options.layers {
        film.validate_layers().map_err(|source| ImageError::Film {
            path: path.to_path_buf(),
            source,
        })?;
        check_layers(film, path)?;
    }
    let bytes = encode_exr(film, options).map_err(|source| ImageError::Exr {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomically(path, &bytes)
}

fn samples(values: impl ExactSizeIterator<Item = f32>, precision: ExrPrecision) -> FlatSamples {
    match precision {
        ExrPrecision::Float => FlatSamples::F32(values.collect()),
        ExrPrecision::Half => FlatSamples::F16(
            values
                .map(|v| f16::from_f32(v.clamp(-65504.0, 65504.0)))
                .collect(),
        ),
    }
}

fn exr_text(name: &str) -> Text {
    // Film names are printable ASCII (Film::try_add_layer), which EXR text holds as is.
    Text::new_or_panic(name)
}

fn encode_exr(film: &Film, options: &ExrOptions) -> exr::error::Result<Vec<u8>> {
    let size = (film.width() as usize, film.height() as usize);
    let pixels = film.pixels();
    let mut channels: Vec<AnyChannel<FlatSamples>> = ["R", "G", "B", "A"]
        .iter()
        .enumerate()
        .map(|(c, name)| {
            AnyChannel::new(
                exr_text(name),
                samples(pixels.iter().map(|p| p[c]), options.precision),
            )
        })
        .collect();
    let mut attributes = LayerAttributes {
        software_name: Some(exr_text(concat!("inbetween ", env!("CARGO_PKG_VERSION")))),
        ..LayerAttributes::default()
    };
    if options.layers && !film.layers().is_empty() {
        let mut order = Vec::new();
        for layer in film.layers() {
            let k = layer.channel_count();
            for (c, channel) in layer.channels.iter().enumerate() {
                let depth = k == 1 && channel == "Z";
                let precision = if depth || channel == "id" {
                    ExrPrecision::Float
                } else {
                    options.precision
                };
                let name = exr_text(&format!("{}.{}", layer.name, channel));
                let values = layer.data.iter().skip(c).step_by(k).copied();
                channels.push(AnyChannel::new(name.clone(), samples(values, precision)));
                order.push(name);
            }
        }
        attributes.other.insert(
            exr_text(EXR_LAYER_ORDER_ATTRIBUTE),
            AttributeValue::TextVector(order),
        );
    }
    let encoding = Encoding {
        compression: EXR_COMPRESSION,
        blocks: Blocks::ScanLines,
        // Increasing, not Unspecified: with Unspecified the exr crate writes blocks in the order
        // its threads finish them, and the same film would give different bytes.
        line_order: LineOrder::Increasing,
    };
    let layer = exr::prelude::Layer::new(
        size,
        attributes,
        encoding,
        AnyChannels::sort(channels.into()),
    );
    let image = exr::prelude::Image::from_layer(layer);
    let mut bytes = Cursor::new(Vec::new());
    // Sequential compression: the exr crate would otherwise build a thread pool of every core
    // for each file, ignoring the render's thread count (see the timing test for the cost).
    image.write().non_parallel().to_buffered(&mut bytes)?;
    Ok(bytes.into_inner())
}

/// Rank of a channel name within a layer when the file does not record the order: R, G, B, A
/// first, then the rest alphabetically.
fn channel_rank(name: &str) -> (usize, &str) {
    let rank = ["R", "G", "B", "A"]
        .iter()
        .position(|c| *c == name)
        .unwrap_or(4);
    (rank, name)
}

fn flat_to_f32(samples: &FlatSamples) -> Vec<f32> {
    match samples {
        FlatSamples::F16(v) => v.iter().map(|h| h.to_f32()).collect(),
        FlatSamples::F32(v) => v.clone(),
        FlatSamples::U32(v) => v.iter().map(|&u| u as f32).collect(),
    }
}

/// Reads an EXR into a film.
///
/// The first part (EXR "layer" in the exr crate's words) with channels `R`, `G` and `B` gives
/// the pixels; `A` is optional (1 when missing). Its channels named `<layer>.<channel>` (split
/// at the last dot) come back as AOV layers, in the order [`write_exr`] recorded, else R, G, B,
/// A first and the rest alphabetically. Only the largest resolution level is read; the data
/// window's size is the film's size (its offset is ignored); half, float and uint samples all
/// become `f32`.
///
/// Not read (documented limits): other parts, channels without a dot other than R, G, B, A
/// (e.g. a bare `Z`), AOV layers whose names [`Film::try_add_layer`] refuses or beyond
/// [`crate::render::film::MAX_LAYERS`], deep data.
///
/// # Errors
///
/// [`ImageError::Exr`] when the file does not decode (including a missing file),
/// [`ImageError::Unsupported`] when no part has R, G and B, a channel is subsampled, or a side
/// exceeds [`MAX_DIMENSION`].
pub fn read_exr(path: &Path) -> Result<Film, ImageError> {
    let exr_error = |source| ImageError::Exr {
        path: path.to_path_buf(),
        source,
    };
    let unsupported = |message: &str| ImageError::Unsupported {
        path: path.to_path_buf(),
        message: message.to_owned(),
    };
    // Sizes first, from the headers alone, so that a hostile header cannot make the decoder
    // allocate gigabytes.
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(exr_error)?;
    for header in &meta.headers {
        check_read_size(path, header.layer_size.0, header.layer_size.1)?;
    }
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .map_err(exr_error)?;
    let has = |layer: &exr::prelude::Layer<AnyChannels<FlatSamples>>, name: &str| {
        layer.channel_data.list.iter().any(|c| c.name == *name)
    };
    let part = image
        .layer_data
        .iter()
        .find(|l| has(l, "R") && has(l, "G") && has(l, "B"))
        .ok_or_else(|| unsupported("no part of the file has R, G and B channels"))?;
    if part
        .channel_data
        .list
        .iter()
        .any(|c| c.sampling != exr::math::Vec2(1, 1))
    {
        return Err(unsupported("subsampled channels are not supported"));
    }
    let (width, height) = (part.size.0, part.size.1);
    let film_error = |source| ImageError::Film {
        path: path.to_path_buf(),
        source,
    };
    let channel = |name: &str| {
        part.channel_data
            .list
            .iter()
            .find(|c| c.name == *name)
            .map(|c| flat_to_f32(&c.sample_data))
    };
    let (r, g, b) = (
        channel("R").unwrap_or_default(),
        channel("G").unwrap_or_default(),
        channel("B").unwrap_or_default(),
    );
    let a = channel("A");
    let pixels = (0..width * height)
        .map(|i| Vec4::new(r[i], g[i], b[i], a.as_ref().map_or(1.0, |a| a[i])))
        .collect();
    let mut film = Film::from_pixels(width as u32, height as u32, pixels).map_err(film_error)?;

    // AOV channels: the recorded order first, then whatever else has a dot, by rank.
    let dotted: Vec<String> = part
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .filter(|n| n.contains('.'))
        .collect();
    let mut ordered: Vec<String> = Vec::new();
    if let Some(AttributeValue::TextVector(recorded)) = part
        .attributes
        .other
        .get(&exr_text(EXR_LAYER_ORDER_ATTRIBUTE))
    {
        for name in recorded.iter().map(|t| t.to_string()) {
            if dotted.contains(&name) && !ordered.contains(&name) {
                ordered.push(name);
            }
        }
    }
    let mut rest: Vec<&String> = dotted.iter().filter(|n| !ordered.contains(n)).collect();
    rest.sort_by(|x, y| {
        let (lx, cx) = x.rsplit_once('.').expect("dotted");
        let (ly, cy) = y.rsplit_once('.').expect("dotted");
        (lx, channel_rank(cx)).cmp(&(ly, channel_rank(cy)))
    });
    ordered.extend(rest.into_iter().cloned());
    let mut groups: Vec<(String, Vec<String>)> = Vec::new();
    for full in &ordered {
        let (layer, ch) = full.rsplit_once('.').expect("dotted");
        match groups.iter_mut().find(|(l, _)| l == layer) {
            Some((_, channels)) => channels.push(ch.to_owned()),
            None => groups.push((layer.to_owned(), vec![ch.to_owned()])),
        }
    }
    for (name, channels) in groups {
        let columns: Vec<Vec<f32>> = channels
            .iter()
            .map(|c| channel(&format!("{name}.{c}")).unwrap_or_default())
            .collect();
        let Ok(layer) = film.try_add_layer(&name, &channels) else {
            continue; // a name or count the film refuses: documented as not read
        };
        let k = channels.len();
        for (c, column) in columns.iter().enumerate() {
            for (i, v) in column.iter().enumerate() {
                layer.data[i * k + c] = *v;
            }
        }
    }
    Ok(film)
}

// ---------------------------------------------------------------------------------------------
// Checks

fn check_read_size(path: &Path, width: usize, height: usize) -> Result<(), ImageError> {
    let max = MAX_DIMENSION as usize;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(ImageError::Unsupported {
            path: path.to_path_buf(),
            message: format!(
                "image size {width}x{height}: each side must be between 1 and {MAX_DIMENSION} pixels"
            ),
        });
    }
    Ok(())
}

fn check_pixels(film: &Film, path: &Path) -> Result<(), ImageError> {
    match film.first_non_finite() {
        None => Ok(()),
        Some((x, y)) => Err(ImageError::NonFinitePixel {
            path: path.to_path_buf(),
            x,
            y,
            value: film.pixel(x, y),
        }),
    }
}

fn check_layers(film: &Film, path: &Path) -> Result<(), ImageError> {
    let width = film.width() as usize;
    for layer in film.layers() {
        if let Some(i) = layer.first_non_finite() {
            let k = layer.channel_count();
            let pixel = i / k;
            return Err(ImageError::NonFiniteLayer {
                path: path.to_path_buf(),
                layer: layer.name.clone(),
                x: (pixel % width) as u32,
                y: (pixel / width) as u32,
                channel: layer.channels[i % k].clone(),
                value: layer.data[i],
            });
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Atomic writes

/// Distinguishes the temporary files of concurrent writes within one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Removes the temporary file when dropped, unless it was renamed into place: on every error
/// path, and on a panic too.
struct TempFile {
    path: PathBuf,
    armed: bool,
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if self.armed {
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// Writes `bytes` to `path` through a synced temporary file in the same folder and a rename
/// (module docs). The folder must exist.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), ImageError> {
    let Some(file_name) = path.file_name() else {
        return Err(ImageError::Unsupported {
            path: path.to_path_buf(),
            message: "not a file path".to_owned(),
        });
    };
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match fs::metadata(folder) {
        Ok(meta) if meta.is_dir() => {}
        Ok(_) => {
            return Err(ImageError::Unsupported {
                path: path.to_path_buf(),
                message: format!("{} is not a folder", folder.display()),
            });
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            return Err(ImageError::MissingFolder {
                path: path.to_path_buf(),
                folder: folder.to_path_buf(),
            });
        }
        Err(e) => return Err(io_error(path, "cannot inspect the folder")(e)),
    }

    // A leftover from a killed process with the same id may hold a name: try the next one.
    let mut attempt = 0;
    let (mut file, temp) = loop {
        let mut name = OsString::from(".");
        name.push(file_name);
        name.push(format!(
            ".tmp-{}-{}",
            std::process::id(),
            TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let temp_path = folder.join(name);
        match OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp_path)
        {
            Ok(file) => {
                let temp = TempFile {
                    path: temp_path,
                    armed: true,
                };
                break (file, temp);
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && attempt < 16 => attempt += 1,
            Err(e) => {
                let what = format!("cannot create the temporary file {}", temp_path.display());
                return Err(io_error(path, what)(e));
            }
        }
    };
    let what = |verb: &str| format!("cannot {verb} the temporary file {}", temp.path.display());
    file.write_all(bytes)
        .map_err(io_error(path, what("write")))?;
    file.flush().map_err(io_error(path, what("flush")))?;
    file.sync_all().map_err(io_error(path, what("sync")))?;
    drop(file);
    fs::rename(&temp.path, path).map_err(io_error(
        path,
        format!("cannot rename {} into place", temp.path.display()),
    ))?;
    let mut temp = temp;
    temp.armed = false;
    // Make the rename itself durable. Best effort: the frame is complete either way.
    #[cfg(unix)]
    if let Ok(dir) = File::open(folder) {
        let _ = dir.sync_all();
    }
    Ok(())
}

#[cfg(test)]
#[path = "image_tests.rs"]
mod tests;
