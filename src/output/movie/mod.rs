//! Movies: a sequence's PNG frames assembled into one file, with no external program.
//!
//! The kind comes from the file's extension ([`movie_kind`]):
//!
//! - **`.mp4`** ([`write_mp4`], `mp4.rs`): H.264 (OpenH264, built from source by its crate) in an
//!   MP4 file laid out for the web (`ftyp`, `moov`, then `mdat`, so a browser starts playing
//!   before the whole file has arrived), 4:2:0 (`yuv420p`) BT.709 limited range, every frame at
//!   the same constant quantizer, an IDR frame every two seconds. Plays in browsers and slide
//!   software. Odd sizes are padded to even ones; see `mp4.rs` for colour, alpha and timing.
//! - **`.gif`** ([`write_gif`], `gif.rs`): a looping animated GIF with a NeuQuant palette per
//!   frame and delays that keep the frame rate on average.
//!
//! **Frames.** Both read the PNG files the render wrote, in order, as their stored 8-bit sRGB
//! codes (a 16-bit PNG is reduced to 8 bits). Every frame must decode and have the first
//! frame's size: a missing or unreadable frame is [`MovieError::Read`], a frame of another size
//! [`MovieError::SizeMismatch`], and nothing is written.
//!
//! **Checks before work.** [`MovieKind::check`] refuses a frame rate or a size the kind cannot
//! hold, so that `render --movie` fails before rendering rather than after.
//!
//! **Writing** is atomic like the frames' (encoded in memory, then
//! [`write_bytes_atomically`]): a failed or killed assembly leaves nothing, or the previous
//! movie, under the name.
//!
//! [`write_bytes_atomically`]: crate::output::image::write_bytes_atomically

mod gif;
mod mp4;
mod mux;
mod yuv;

use std::path::{Path, PathBuf};

use ::image::{DynamicImage, ImageReader};
use thiserror::Error;

use crate::output::image::ImageError;

pub use gif::{MAX_GIF_FPS, MIN_GIF_FPS, check_gif_fps, gif_delays, write_gif};
pub use mp4::{
    MAX_MP4_FPS, MAX_MP4_LONG_SIDE, MAX_MP4_SHORT_SIDE, MIN_MP4_FPS, MIN_MP4_SIDE, MP4_QP,
    check_mp4_fps, check_mp4_size, mp4_size, mp4_timescale, write_mp4,
};
pub use yuv::{I420, even};

/// What kind of movie a file name asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MovieKind {
    /// `.gif`: [`write_gif`].
    Gif,
    /// `.mp4`: [`write_mp4`].
    Mp4,
}

impl MovieKind {
    /// Checks that a movie of this kind can be written at `fps` from frames of `width` x
    /// `height` (GIF: [`check_gif_fps`]; MP4: [`check_mp4_fps`] and [`check_mp4_size`]); the
    /// error names `path`, the movie.
    pub fn check(self, fps: f64, width: u32, height: u32, path: &Path) -> Result<(), MovieError> {
        match self {
            MovieKind::Gif => check_gif_fps(fps, path),
            MovieKind::Mp4 => {
                check_mp4_fps(fps, path)?;
                check_mp4_size(width, height, path)
            }
        }
    }
}

/// What was written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MovieInfo {
    pub frames: usize,
    /// The frames' size.
    pub frame_size: (u32, u32),
    /// The movie's picture size: the frames' for a GIF, rounded up to even for an MP4
    /// ([`mp4_size`]).
    pub size: (u32, u32),
    /// The file's length.
    pub bytes: u64,
}

/// Why a movie could not be written. Every message starts with the movie's path.
#[derive(Debug, Error)]
pub enum MovieError {
    #[error("{}: a movie needs at least one frame", path.display())]
    NoFrames { path: PathBuf },
    #[error("{}: cannot read the frame {}: {source}", path.display(), frame.display())]
    Read {
        path: PathBuf,
        frame: PathBuf,
        #[source]
        source: ::image::ImageError,
    },
    #[error(
        "{}: the frame {} is {width}x{height} but the first frame ({}) is \
         {first_width}x{first_height}; every frame of a movie must have the same size",
        path.display(),
        frame.display(),
        first.display()
    )]
    SizeMismatch {
        path: PathBuf,
        frame: PathBuf,
        width: u32,
        height: u32,
        first: PathBuf,
        first_width: u32,
        first_height: u32,
    },
    #[error(
        "{}: {fps} fps: a GIF plays between {MIN_GIF_FPS:.4} and {MAX_GIF_FPS} fps (its delays \
         are whole hundredths of a second, and viewers slow delays below 2 cs to 10 cs)",
        path.display()
    )]
    FrameRate { path: PathBuf, fps: f64 },
    #[error(
        "{}: {fps} fps: an MP4 is written between {MIN_MP4_FPS} and {MAX_MP4_FPS} fps",
        path.display()
    )]
    Mp4FrameRate { path: PathBuf, fps: f64 },
    #[error(
        "{}: {width}x{height}: the H.264 encoder (OpenH264) takes pictures of at least \
         {MIN_MP4_SIDE}x{MIN_MP4_SIDE} and at most {MAX_MP4_LONG_SIDE}x{MAX_MP4_SHORT_SIDE} (or \
         {MAX_MP4_SHORT_SIDE}x{MAX_MP4_LONG_SIDE}); change --resolution, or write a .gif",
        path.display()
    )]
    Mp4Size {
        path: PathBuf,
        width: u32,
        height: u32,
    },
    #[error("{}: GIF encoding failed: {source}", path.display())]
    GifEncode {
        path: PathBuf,
        #[source]
        source: ::gif::EncodingError,
    },
    #[error(
        "{}: the frames are {width}x{height}, larger than a GIF holds (65535 a side)",
        path.display()
    )]
    GifSize {
        path: PathBuf,
        width: u32,
        height: u32,
    },
    #[error("{}: H.264 encoding of the frame {} failed: {source}", path.display(), frame.display())]
    H264 {
        path: PathBuf,
        frame: PathBuf,
        /// Boxed: the encoder's error carries a backtrace.
        #[source]
        source: Box<openh264::Error>,
    },
    /// The encoder's output was not what an MP4 track needs (a dropped frame, no parameter
    /// sets): a bug here or in the encoder, reported instead of writing a broken movie.
    #[error("{}: the H.264 stream cannot be stored: {message}", path.display())]
    H264Stream { path: PathBuf, message: String },
    #[error("{}: MP4 muxing failed: {source}", path.display())]
    Mux {
        path: PathBuf,
        #[source]
        source: mp4_atom::Error,
    },
    /// The atomic write failed (the message starts with the path).
    #[error("{0}")]
    Write(#[from] ImageError),
    #[error(
        "{}: unknown movie format{}; expected a .mp4 or .gif file",
        path.display(),
        match extension {
            Some(e) => format!(" \".{e}\""),
            None => " (no extension)".to_owned(),
        }
    )]
    UnknownFormat {
        path: PathBuf,
        extension: Option<String>,
    },
}

/// The movie kind `path` asks for, by its extension (any case): `.mp4` is [`MovieKind::Mp4`],
/// `.gif` [`MovieKind::Gif`].
///
/// # Errors
///
/// [`MovieError::UnknownFormat`] for any other extension, or none.
pub fn movie_kind(path: &Path) -> Result<MovieKind, MovieError> {
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match extension.as_deref() {
        Some("gif") => Ok(MovieKind::Gif),
        Some("mp4") => Ok(MovieKind::Mp4),
        _ => Err(MovieError::UnknownFormat {
            path: path.to_path_buf(),
            extension: path.extension().map(|e| e.to_string_lossy().into_owned()),
        }),
    }
}

/// Writes the PNG files `frames`, in order, as a movie of `kind` at `fps` to `path`,
/// atomically: [`write_gif`] or [`write_mp4`], whose docs list the errors.
pub fn write_movie(
    kind: MovieKind,
    frames: &[PathBuf],
    fps: f64,
    path: &Path,
) -> Result<MovieInfo, MovieError> {
    match kind {
        MovieKind::Gif => write_gif(frames, fps, path),
        MovieKind::Mp4 => write_mp4(frames, fps, path),
    }
}

/// Frame `i` of `frames`, decoded, after checking that its size is `first` (the first frame's,
/// when known): [`MovieError::Read`] or [`MovieError::SizeMismatch`] naming `path`, the movie.
fn read_frame(
    frames: &[PathBuf],
    i: usize,
    first: Option<(u32, u32)>,
    path: &Path,
) -> Result<DynamicImage, MovieError> {
    let frame = &frames[i];
    let read_error = |source| MovieError::Read {
        path: path.to_path_buf(),
        frame: frame.clone(),
        source,
    };
    let reader = ImageReader::open(frame)
        .map_err(|e| read_error(::image::ImageError::IoError(e)))?
        .with_guessed_format()
        .map_err(|e| read_error(::image::ImageError::IoError(e)))?;
    let image = reader.decode().map_err(read_error)?;
    let size = (image.width(), image.height());
    match first {
        Some((w, h)) if (w, h) != size => Err(MovieError::SizeMismatch {
            path: path.to_path_buf(),
            frame: frame.clone(),
            width: size.0,
            height: size.1,
            first: frames[0].clone(),
            first_width: w,
            first_height: h,
        }),
        _ => Ok(image),
    }
}

/// The length of the file just written at `path` (0 if it cannot be read back).
fn file_length(path: &Path) -> u64 {
    std::fs::metadata(path).map_or(0, |m| m.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_by_extension() {
        assert_eq!(movie_kind(Path::new("out.gif")).unwrap(), MovieKind::Gif);
        assert_eq!(movie_kind(Path::new("a/OUT.GIF")).unwrap(), MovieKind::Gif);
        assert_eq!(movie_kind(Path::new("out.mp4")).unwrap(), MovieKind::Mp4);
        assert_eq!(
            movie_kind(Path::new("my movie.MP4")).unwrap(),
            MovieKind::Mp4
        );

        for (name, shown) in [("x.avi", "\".avi\""), ("x", "(no extension)")] {
            let e = movie_kind(Path::new(name)).unwrap_err();
            let m = e.to_string();
            assert!(matches!(e, MovieError::UnknownFormat { .. }), "{m}");
            assert!(m.contains(shown) && m.contains(".mp4 or .gif"), "{m}");
        }
    }

    #[test]
    fn checks_before_rendering() {
        let (gif, mp4) = (Path::new("m.gif"), Path::new("m.mp4"));
        MovieKind::Gif.check(24.0, 20_000, 20_000, gif).unwrap();
        MovieKind::Mp4.check(24.0, 1921, 1081, mp4).unwrap();
        MovieKind::Mp4.check(120.0, 1280, 720, mp4).unwrap();
        let e = MovieKind::Gif.check(60.0, 10, 10, gif).unwrap_err();
        assert!(matches!(e, MovieError::FrameRate { .. }), "{e}");
        let e = MovieKind::Mp4.check(300.0, 10, 10, mp4).unwrap_err();
        assert!(matches!(e, MovieError::Mp4FrameRate { .. }), "{e}");
        assert!(e.to_string().starts_with("m.mp4: 300 fps"), "{e}");
        for (w, h) in [(4096, 2160), (14, 100)] {
            let e = MovieKind::Mp4.check(24.0, w, h, mp4).unwrap_err();
            assert!(matches!(e, MovieError::Mp4Size { .. }), "{e}");
        }
    }
}

/// Helpers of the movie tests: temporary folders and frames of known colours.
#[cfg(test)]
mod test_support {
    use std::path::{Path, PathBuf};

    use glam::Vec4;

    use crate::output::image::{PngOptions, srgb_decode, write_png};
    use crate::render::film::Film;

    /// A fresh folder under the temporary folder, removed when dropped.
    pub struct Dir(pub PathBuf);

    impl Dir {
        pub fn new(tag: &str) -> Dir {
            use std::sync::atomic::{AtomicUsize, Ordering};
            static N: AtomicUsize = AtomicUsize::new(0);
            let n = N.fetch_add(1, Ordering::Relaxed);
            let name = format!("inbetween-movie-{}-{tag}-{n}", std::process::id());
            let dir = std::env::temp_dir().join(name);
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            Dir(dir)
        }
    }

    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// Writes a frame whose pixel (x, y) has the 8-bit sRGB codes `rgb(x, y)`.
    pub fn frame(
        dir: &Path,
        name: &str,
        (w, h): (u32, u32),
        rgb: impl Fn(u32, u32) -> [u8; 3],
    ) -> PathBuf {
        let mut pixels = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                let [r, g, b] = rgb(x, y).map(|c| srgb_decode(f32::from(c) / 255.0));
                pixels.push(Vec4::new(r, g, b, 1.0));
            }
        }
        let film = Film::from_pixels(w, h, pixels).unwrap();
        let p = dir.join(name);
        write_png(&film, &p, &PngOptions::default()).unwrap();
        p
    }

    /// Writes a solid frame of the 8-bit sRGB codes `rgb`.
    pub fn solid(dir: &Path, name: &str, size: (u32, u32), rgb: [u8; 3]) -> PathBuf {
        frame(dir, name, size, |_, _| rgb)
    }
}
