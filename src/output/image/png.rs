//! PNG files: films to 8- or 16-bit sRGB codes through exposure, clamping and the sRGB curve
//! (with a table for the 8-bit codes), with text chunks for the metadata, and PNG files back to
//! linear premultiplied films and metadata.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

use ::image::codecs::png::PngDecoder;
use ::image::error::{DecodingError, EncodingError, ImageFormatHint};
use ::image::{DynamicImage, ImageDecoder, ImageFormat, Limits};
use ::png::text_metadata::{ITXtChunk, TEXtChunk};
use glam::Vec4;

use super::atomic::write_atomically;
use super::metadata::{Metadata, is_latin1};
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

/// Writes `film` to `path` as a PNG, atomically (module docs), without metadata: the same as
/// [`write_png_with_metadata`] with an empty [`Metadata`].
///
/// Per colour channel: `v * 2^exposure`, clamped to [0, 1], [`srgb_encode`]d, times 255 or
/// 65535, rounded to the nearest integer. Alpha (with `options.alpha`): clamped to [0, 1],
/// times 255 or 65535, rounded; the colour is divided by it first (where it is 0 the colour is
/// written as 0). The PNG carries no colour-space chunk; viewers assume sRGB. The same film and
/// options give the same bytes.
///
/// # Errors
///
/// [`ImageError::BadExposure`], [`ImageError::NonFinitePixel`] (nothing is written), and the
/// file errors of an atomic write: [`ImageError::MissingFolder`], [`ImageError::Io`].
pub fn write_png(film: &Film, path: &Path, options: &PngOptions) -> Result<(), ImageError> {
    write_png_with_metadata(film, path, options, &Metadata::new())
}

/// Writes `film` to `path` as a PNG, atomically, with `metadata` as text chunks: pixels as
/// [`write_png`] encodes them, and one chunk per pair, in the metadata's order, between the
/// header and the image data. A pair whose value is Latin-1 is a `tEXt` chunk (the form every
/// tool reads), any other an uncompressed `iTXt` chunk (UTF-8, empty language tag and
/// translated keyword). With empty metadata the bytes are exactly [`write_png`]'s; the same
/// film, options and metadata give the same bytes. [`read_png_metadata`] reads the pairs back.
///
/// # Errors
///
/// As [`write_png`].
pub fn write_png_with_metadata(
    film: &Film,
    path: &Path,
    options: &PngOptions,
    metadata: &Metadata,
) -> Result<(), ImageError> {
    if !options.exposure.is_finite() || options.exposure.abs() > MAX_EXPOSURE {
        return Err(ImageError::BadExposure {
            path: path.to_path_buf(),
            exposure: options.exposure,
        });
    }
    check_pixels(film, path)?;
    let bytes = encode_png(film, options, metadata).map_err(|source| ImageError::Png {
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
    metadata: &Metadata,
) -> Result<Vec<u8>, ::image::ImageError> {
    let scale = options.exposure.exp2();
    let channels = if options.alpha { 4 } else { 3 };
    let pixels = film.pixels();
    let raw = match options.bit_depth {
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
            raw
        }
        PngDepth::Sixteen => {
            // PNG stores 16-bit samples big-endian.
            let mut raw = Vec::with_capacity(pixels.len() * channels * 2);
            for &p in pixels {
                let (rgb, a) = straight(p, options.alpha);
                let rgb = rgb * scale;
                for v in [rgb.x, rgb.y, rgb.z] {
                    raw.extend_from_slice(&(encode_channel(v, 65535.0) as u16).to_be_bytes());
                }
                if options.alpha {
                    raw.extend_from_slice(&(encode_alpha(a, 65535.0) as u16).to_be_bytes());
                }
            }
            raw
        }
    };
    let mut bytes = Vec::new();
    // The png crate directly, configured as the image crate's PngEncoder configures it for
    // `new_with_quality(CompressionType::Fast, FilterType::Adaptive)` (which the writer used
    // before metadata, and which cannot write text chunks): the same bytes without metadata
    // (tested against it). Fast deflate with adaptive filtering is a few percent larger than
    // the default level and several times faster (see the timing test).
    let mut encoder = ::png::Encoder::new(&mut bytes, film.width(), film.height());
    encoder.set_color(if options.alpha {
        ::png::ColorType::Rgba
    } else {
        ::png::ColorType::Rgb
    });
    encoder.set_depth(match options.bit_depth {
        PngDepth::Eight => ::png::BitDepth::Eight,
        PngDepth::Sixteen => ::png::BitDepth::Sixteen,
    });
    encoder.set_compression(::png::Compression::Fast);
    encoder.set_filter(::png::Filter::Adaptive);
    let mut writer = encoder.write_header().map_err(png_encoding_error)?;
    for (key, value) in metadata {
        let written = if is_latin1(value) {
            writer.write_text_chunk(&TEXtChunk::new(key, value))
        } else {
            writer.write_text_chunk(&ITXtChunk::new(key, value))
        };
        written.map_err(png_encoding_error)?;
    }
    writer.write_image_data(&raw).map_err(png_encoding_error)?;
    writer.finish().map_err(png_encoding_error)?;
    Ok(bytes)
}

/// The png crate's encoding error as the image crate's, which [`ImageError::Png`] carries.
fn png_encoding_error(error: ::png::EncodingError) -> ::image::ImageError {
    match error {
        ::png::EncodingError::IoError(e) => ::image::ImageError::IoError(e),
        e => ::image::ImageError::Encoding(EncodingError::new(
            ImageFormatHint::Exact(ImageFormat::Png),
            e,
        )),
    }
}

/// The png crate's decoding error as the image crate's, which [`ImageError::Png`] carries.
fn png_decoding_error(error: ::png::DecodingError) -> ::image::ImageError {
    match error {
        ::png::DecodingError::IoError(e) => ::image::ImageError::IoError(e),
        e => ::image::ImageError::Decoding(DecodingError::new(
            ImageFormatHint::Exact(ImageFormat::Png),
            e,
        )),
    }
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

/// The kinds of PNG text chunk, in the order the file holds them.
#[derive(Clone, Copy)]
enum TextKind {
    Latin1,
    CompressedLatin1,
    Utf8,
}

/// Reads the text chunks of a PNG (`tEXt`, `zTXt` and `iTXt`, wherever they are in the file)
/// as metadata, in file order: the pairs [`write_png_with_metadata`] wrote, in their order.
///
/// Pairs are taken as [`Metadata::insert`] would take them in file order: a key seen again
/// replaces the earlier value in place, and pairs it refuses (keywords that are not valid keys,
/// from other software) are skipped. So are text chunks the PNG decoder rejects (bad CRC, bad
/// encoding, compressed text that does not inflate to at most 2 MiB), as viewers skip them.
/// The image data is skipped, not decoded: this does not check the pixels ([`verify_image`]
/// does).
///
/// # Errors
///
/// [`ImageError::Io`] when the file cannot be opened or read, [`ImageError::Png`] when it is
/// not a PNG, a critical chunk's CRC is wrong (the image data's included) or it ends before
/// its `IEND` chunk.
///
/// [`verify_image`]: super::verify_image
pub fn read_png_metadata(path: &Path) -> Result<Metadata, ImageError> {
    let png_error = |source| ImageError::Png {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io_error(path, "cannot open the file"))?;
    let mut input = BufReader::with_capacity(1 << 16, file);
    let mut decoder = ::png::StreamingDecoder::new();
    let mut order = Vec::new();
    loop {
        let buf = input
            .fill_buf()
            .map_err(io_error(path, "cannot read the file"))?;
        if buf.is_empty() {
            let eof = std::io::Error::new(
                std::io::ErrorKind::UnexpectedEof,
                "the file ends before its IEND chunk",
            );
            return Err(png_error(png_decoding_error(eof.into())));
        }
        // No image buffer: the decoder skips the image data without inflating it.
        let (consumed, decoded) = decoder
            .update(buf, None)
            .map_err(|e| png_error(png_decoding_error(e)))?;
        input.consume(consumed);
        if let ::png::Decoded::ChunkComplete(kind) = decoded {
            match kind {
                ::png::chunk::tEXt => order.push(TextKind::Latin1),
                ::png::chunk::zTXt => order.push(TextKind::CompressedLatin1),
                ::png::chunk::iTXt => order.push(TextKind::Utf8),
                ::png::chunk::IEND => break,
                _ => {}
            }
        }
    }
    let mut metadata = Metadata::new();
    let Some(info) = decoder.info() else {
        return Ok(metadata); // unreachable: IEND comes after IHDR
    };
    // Each completed text chunk appended one entry to its kind's list (a rejected one is a
    // `BadAncillaryChunk` instead), so the kinds in file order interleave the lists exactly.
    let mut latin1 = info.uncompressed_latin1_text.iter();
    let mut compressed = info.compressed_latin1_text.iter();
    let mut utf8 = info.utf8_text.iter();
    for kind in order {
        let pair = match kind {
            TextKind::Latin1 => latin1
                .next()
                .map(|c| Some((c.keyword.clone(), c.text.clone()))),
            TextKind::CompressedLatin1 => compressed.next().map(|c| {
                let mut c = c.clone();
                c.decompress_text().ok()?;
                Some((c.keyword.clone(), c.get_text().ok()?))
            }),
            TextKind::Utf8 => utf8.next().map(|c| {
                let mut c = c.clone();
                c.decompress_text().ok()?;
                Some((c.keyword.clone(), c.get_text().ok()?))
            }),
        };
        if let Some(Some((key, value))) = pair {
            let _ = metadata.insert(key, value); // refused pairs are skipped (docs)
        }
    }
    Ok(metadata)
}

/// Decodes a whole PNG through its `IEND` chunk, checking every chunk's CRC and the image
/// data's Adler-32; the pixels are discarded.
pub(super) fn verify_png(path: &Path) -> Result<(), ImageError> {
    let png_error = |source| ImageError::Png {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io_error(path, "cannot open the file"))?;
    // Every checksum, and a bad CRC fails even in an ancillary chunk (the decoder's defaults
    // skip the Adler-32 and ancillary chunks with a bad CRC). The size is checked against
    // MAX_DIMENSION before the image buffer is allocated, so the decoder's own memory limit is
    // lifted, as in read_png.
    let mut checks = ::png::DecodeOptions::default();
    checks.set_ignore_checksums(false);
    checks.set_skip_ancillary_crc_failures(false);
    let mut decoder = ::png::Decoder::new_with_options(BufReader::new(file), checks);
    decoder.set_limits(::png::Limits { bytes: usize::MAX });
    let (width, height) = {
        let info = decoder
            .read_header_info()
            .map_err(|e| png_error(png_decoding_error(e)))?;
        (info.width, info.height)
    };
    check_read_size(path, width as usize, height as usize)?;
    let mut reader = decoder
        .read_info()
        .map_err(|e| png_error(png_decoding_error(e)))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| ImageError::Unsupported {
            path: path.to_path_buf(),
            message: format!("image size {width}x{height} does not fit in memory"),
        })?;
    let mut buf = vec![0u8; size];
    reader
        .next_frame(&mut buf)
        .map_err(|e| png_error(png_decoding_error(e)))?;
    reader
        .finish()
        .map_err(|e| png_error(png_decoding_error(e)))?;
    Ok(())
}
