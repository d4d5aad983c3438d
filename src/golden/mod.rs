//! Golden images: comparing what a render wrote with what it should have written (ARCHITECTURE.md: Contracts, golden checks).
//!
//! Layer 4: this module reads files through [`crate::output`] and builds films of
//! [`crate::render`]; nothing imports it but the CLI.
//!
//! ```text
//! GOLDEN, ACTUAL ──pair_up──▶ [Pair] ──load_image──▶ Image, Image ──compare_images──▶ Comparison
//!                                                                 └──diff_image──▶ Image ──write_diff_png──▶ PNG
//! ```
//!
//! **What is compared: the values the files store** ([`Image`], [`load_image`]). A PNG's values
//! are its sRGB-encoded codes divided by 255 or 65535 (0..1), not linearized, so a threshold of
//! 0.004 is about one 8-bit code whatever the brightness; an EXR's are its linear floats as
//! stored (premultiplied). Grey PNGs count as RGB (the grey value in each colour channel), so a
//! grey file and an RGB file of the same greys are equal. The channels are R, G, B, plus A when
//! the files have alpha; a file with alpha against one without is a channel mismatch, as is a
//! PNG against an EXR (codes against linear values). An EXR's auxiliary layers are not compared.
//!
//! **The per-pixel rule** ([`compare_images`], [`Thresholds`]) is OpenImageIO `idiff`'s,
//! without its traps: a pixel fails when any channel differs by more than `fail`; the image
//! fails when more than `fail_percent` percent of its pixels fail, or any value differs by more
//! than `hard_fail`, or any value of either image is NaN or infinite (whatever the thresholds:
//! `idiff` 2.4 passes an image full of NaNs), or the sizes, channels or encodings differ. It
//! warns, short of failing, when more than `warn_percent` percent of its pixels differ by more
//! than `warn`.
//!
//! **Metrics** ([`Comparison`]), over every compared value (pixels × channels) whose two sides
//! are finite: mean absolute error, RMS, PSNR in dB with peak 1.0 (`+inf` for identical
//! images), the largest error with its pixel, channel and both values, and the number of
//! pixels over `warn` and over `fail` (a pixel holding a non-finite value counts as over both).
//!
//! **Sets** ([`pair_up`]): either argument may be a folder (every `.png` / `.exr` of the golden
//! folder, matched by name in the actual one) or a frame pattern (`frame_####.png`: a run of
//! `#` is the zero-padded frame number; every matching file of the golden pattern's folder). A
//! golden without its actual image, an actual image without its golden, and a golden that does
//! not exist at all are failures of their own ([`Pair`]).
//!
//! **Differences** ([`diff_image`], [`write_diff_png`]): the absolute difference scaled (16× by
//! default, as Blender's test reports), or a false-colour heat map of each pixel's largest
//! error relative to `fail`, written as an 8-bit PNG through the crate's atomic writer.

use std::path::PathBuf;

use thiserror::Error;

use crate::output::image::ImageError;

pub mod check;
mod compare;
mod image;
pub mod manifest;
mod pairs;
pub mod report;
pub mod schema;

pub use self::compare::{
    Comparison, DEFAULT_FAIL, Thresholds, Verdict, channel_name, compare_images, format_percent,
};
pub use self::image::{Encoding, Image, diff_image, load_image, write_diff_png};
pub use self::pairs::{FramePattern, Pair, Pairing, pair_up};

/// Why an image could not be loaded, compared or written, or a set could not be listed.
#[derive(Debug, Error)]
pub enum GoldenError {
    /// The file does not exist: for a golden a failure to bless, not a broken file.
    #[error("{}: no such file", path.display())]
    NotFound { path: PathBuf },
    /// The file exists but cannot be read or decoded (corrupt, truncated, of another format).
    #[error(transparent)]
    Image(#[from] ImageError),
    /// Neither `.png` nor `.exr`.
    #[error("{}: expected a .png or .exr file", path.display())]
    Extension { path: PathBuf },
    /// Pixel data that does not make an image ([`Image::new`]).
    #[error("bad image data: {0}")]
    BadData(String),
    /// The two images cannot be compared value by value (sizes, channels or encodings differ).
    #[error("the images cannot be compared: {0}")]
    NotComparable(String),
    /// The arguments do not make a comparison (e.g. a folder against a file).
    #[error("{0}")]
    Usage(String),
    /// A folder could not be listed.
    #[error("{}: cannot list the folder: {source}", path.display())]
    Folder {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

#[cfg(test)]
mod tests;
