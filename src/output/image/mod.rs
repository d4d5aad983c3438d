//! Image files: films to PNG (8- or 16-bit sRGB) and EXR (linear half or float), and back.
//!
//! **Radiometry** (ARCHITECTURE.md: Conventions). A [`Film`] holds scene-linear, premultiplied RGBA. The PNG writer
//! is the one place where that becomes display values: multiply by `2^exposure`, clamp to
//! [0, 1], apply the sRGB transfer function ([`srgb_encode`], the exact piecewise curve of IEC
//! 61966-2-1, not a 2.2 gamma), round to the nearest 8- or 16-bit code. Alpha is written
//! linearly; with alpha on, the colour is un-premultiplied first (PNG stores straight alpha),
//! without it the colour is the film's, i.e. composited over black. The EXR writer stores the
//! linear values untouched (EXR is premultiplied by definition), in half or float.
//!
//! **Atomic writes** (ARCHITECTURE.md: Contracts, files and failures). A writer encodes the whole file in memory, writes it to a
//! temporary file in the destination folder (`.<file name>.tmp-<pid>-<counter>`), flushes and
//! syncs it, and renames it over the destination. A killed render therefore never leaves a
//! truncated frame under the final name; on any error the temporary file is removed and an
//! existing file at the destination is left as it was. The destination folder must exist:
//! writers never create folders (the caller, which knows the output pattern, does), and a
//! missing one is [`ImageError::MissingFolder`].
//!
//! **Refusals.** A non-finite pixel is a renderer bug (ARCHITECTURE.md: Contracts, files and failures): both writers refuse a film
//! with one, naming the first pixel ([`ImageError::NonFinitePixel`]); the EXR writer checks the
//! AOV layers it writes too ([`ImageError::NonFiniteLayer`]), so a miss's depth must be written
//! as a finite value. The golden checker fails any frame with a NaN or infinity (ARCHITECTURE.md: Contracts, golden checks).
//!
//! **Readers** ([`read_png`], [`read_exr`]) exist for tests and the golden checker. They return
//! a film in the same convention (linear, premultiplied), take values as they are in the file
//! (non-finite ones included: judging them is the caller's job) and refuse images larger than
//! [`MAX_DIMENSION`] on a side before decoding them.
//!
//! **Metadata** ([`Metadata`]): ordered (key, value) text pairs per frame, written by
//! [`write_png_with_metadata`] (`tEXt`/`iTXt` chunks) and [`write_exr_with_metadata`] (string
//! attributes), atomically and deterministically like the pixels, and read back by
//! [`read_png_metadata`] and [`read_exr_metadata`] without decoding the pixels.
//!
//! **Completeness** ([`verify_image`]): a full decode of a PNG or EXR, which fails on a
//! truncated or corrupt file; `--skip-existing` skips the frames whose file passes it.

use std::io;
use std::path::{Path, PathBuf};

use glam::Vec4;
use thiserror::Error;

use crate::render::film::{Film, FilmError, MAX_DIMENSION};

mod atomic;
pub use atomic::write_atomically as write_bytes_atomically;
mod exr;
mod exr_header;
mod metadata;
mod png;
mod srgb;
mod verify;

pub use self::exr::{
    EXR_COMPRESSION, EXR_LAYER_ORDER_ATTRIBUTE, ExrOptions, ExrPrecision, read_exr,
    read_exr_metadata, write_exr, write_exr_with_metadata,
};
pub use self::png::{
    PngDepth, PngOptions, read_png, read_png_metadata, write_png, write_png_with_metadata,
};
pub use metadata::{
    MAX_METADATA_KEY_CHARS, MAX_METADATA_VALUE_BYTES, Metadata, MetadataError, check_key,
};
pub use srgb::{srgb_decode, srgb_encode};
pub use verify::verify_image;

/// The largest exposure, in stops, either way. `2^64` already maps any sensible radiance to
/// white or black; the limit keeps `2^exposure` finite and non-zero.
pub const MAX_EXPOSURE: f32 = 64.0;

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
        source: ::exr::error::Error,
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

#[cfg(test)]
mod tests;
