//! Whether a frame file is complete: a full decode, by extension.

use std::path::Path;

use super::ImageError;
use super::exr::verify_exr;
use super::png::verify_png;

/// Checks that the file at `path` is a complete, uncorrupted image by decoding all of it, the
/// way `--skip-existing` decides that a frame needs no rendering again. The extension picks
/// the format (`.png` or `.exr`, any case); the contents must then be of that format.
///
/// - PNG: every chunk through `IEND`, each chunk's CRC and the image data's Adler-32 checked,
///   the image data inflated and unfiltered in full.
/// - EXR: every block of every part and resolution level decompressed, pedantically (a missing
///   or malformed block or an inconsistent offset table fails). EXR has no checksums of its
///   own: corruption is caught where the compression notices it (the zlib stream of each ZIP
///   block carries an Adler-32, so a flipped bit in [`EXR_COMPRESSION`]'s blocks fails).
///   Bytes after the last block are not judged.
///
/// Nothing is judged about the pixel values themselves (the writers refuse non-finite ones);
/// a file another program wrote passes if it decodes. The pixels are decoded and discarded:
/// this costs about what reading the frame costs.
///
/// ```no_run
/// use std::path::Path;
/// use inbetween::output::image::verify_image;
///
/// if verify_image(Path::new("out/frame_0012.exr")).is_ok() {
///     // complete: skip this frame
/// }
/// ```
///
/// # Errors
///
/// [`ImageError::Unsupported`] for another extension (or none) or a side beyond
/// [`MAX_DIMENSION`]; [`ImageError::Io`] when the file cannot be opened (missing, a folder,
/// no permission); [`ImageError::Png`] / [`ImageError::Exr`] when it does not decode in full
/// (empty, truncated, corrupt, of the other format).
///
/// [`MAX_DIMENSION`]: crate::render::film::MAX_DIMENSION
/// [`EXR_COMPRESSION`]: super::EXR_COMPRESSION
pub fn verify_image(path: &Path) -> Result<(), ImageError> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("png") => verify_png(path),
        Some("exr") => verify_exr(path),
        _ => Err(ImageError::Unsupported {
            path: path.to_path_buf(),
            message: "cannot verify this file: the extension must be .png or .exr".to_owned(),
        }),
    }
}
