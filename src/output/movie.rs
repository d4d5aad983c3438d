//! Movies: a sequence's PNG frames assembled into one file, with no external program.
//!
//! **GIF** ([`write_gif`]) is the one movie format written here: a looping animated GIF of the
//! frames' stored 8-bit sRGB codes (a 16-bit PNG is reduced to 8 bits, an RGBA one keeps its
//! fully transparent pixels transparent). Each frame gets its own 256-colour palette from the
//! NeuQuant quantizer (the `image` crate's GIF encoder at its best-quality setting, which keeps
//! the exact colours of a frame that has 256 or fewer), so a smooth gradient in one shot does
//! not share its palette with the next.
//!
//! **Timing.** A GIF's frame delays are whole hundredths of a second, so most frame rates
//! cannot be met by one delay: 24 fps would be 4.17 cs. Delays alternate instead
//! ([`gif_delays`]): frame `i` ends at `round((i + 1) * 100 / fps)` cs, so 24 fps gives
//! 4, 4, 5, 4, 4, 4 cs (repeating), and every frame starts within half a hundredth of a second
//! of its true time; the movie's length is the sequence's length (to the nearest cs). Viewers
//! play delays below 2 cs as 10 cs, so the frame rate is at most [`MAX_GIF_FPS`] (50 fps, every
//! delay 2 cs); the longest delay a GIF holds (655.35 s) sets [`MIN_GIF_FPS`].
//!
//! **Writing** is atomic like the frames' (encoded in memory, then
//! [`write_bytes_atomically`]): a failed or killed assembly leaves nothing, or the previous
//! movie, under the name.
//!
//! **MP4** is not written: [`movie_kind`] refuses it with the `ffmpeg` command that assembles
//! the frames instead ([`movie_kind_for`] builds it for a given frame pattern and rate).

use std::path::{Path, PathBuf};

use ::image::codecs::gif::{GifEncoder, Repeat};
use ::image::{Delay, Frame, ImageReader, RgbaImage};
use thiserror::Error;

use crate::output::image::{ImageError, write_bytes_atomically};

/// The highest frame rate a GIF is written at: every delay 2 cs (viewers play shorter delays
/// as 10 cs).
pub const MAX_GIF_FPS: f64 = 50.0;
/// The lowest frame rate a GIF is written at: a delay of `u16::MAX` cs (655.35 s).
pub const MIN_GIF_FPS: f64 = 100.0 / u16::MAX as f64;

/// What kind of movie a file name asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MovieKind {
    /// `.gif`: [`write_gif`].
    Gif,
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
    #[error("{}: GIF encoding failed: {source}", path.display())]
    Encode {
        path: PathBuf,
        #[source]
        source: ::image::ImageError,
    },
    /// The atomic write failed (the message starts with the path).
    #[error("{0}")]
    Write(#[from] ImageError),
    #[error(
        "{}: MP4 output is not available yet; use .gif, or assemble the PNG frames with \
         ffmpeg: {command}",
        path.display()
    )]
    Mp4Unavailable { path: PathBuf, command: String },
    #[error(
        "{}: unknown movie format{}; expected a .gif file",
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

/// The movie kind `path` asks for, by its extension (any case): `.gif` is [`MovieKind::Gif`].
///
/// # Errors
///
/// [`MovieError::Mp4Unavailable`] for `.mp4`, with an `ffmpeg` command for frames at
/// `out/frame_%04d.png` and 24 fps (use [`movie_kind_for`] for the real ones);
/// [`MovieError::UnknownFormat`] for anything else.
pub fn movie_kind(path: &Path) -> Result<MovieKind, MovieError> {
    movie_kind_for(path, "out/frame_%04d.png", 0, 24.0)
}

/// [`movie_kind`], with the `ffmpeg` command of the `.mp4` refusal built for frames at
/// `frames` (an `ffmpeg` sequence pattern, e.g. `out/x/frame_%04d.png`, as
/// [`OutputPattern::ffmpeg_pattern`] gives it) starting at frame `first`, at `fps`.
///
/// [`OutputPattern::ffmpeg_pattern`]: crate::output::sequence::OutputPattern::ffmpeg_pattern
pub fn movie_kind_for(
    path: &Path,
    frames: &str,
    first: u64,
    fps: f64,
) -> Result<MovieKind, MovieError> {
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match extension.as_deref() {
        Some("gif") => Ok(MovieKind::Gif),
        Some("mp4") => Err(MovieError::Mp4Unavailable {
            path: path.to_path_buf(),
            command: ffmpeg_command(frames, first, fps, path),
        }),
        _ => Err(MovieError::UnknownFormat {
            path: path.to_path_buf(),
            extension: path.extension().map(|e| e.to_string_lossy().into_owned()),
        }),
    }
}

/// The `ffmpeg` command that assembles the frames at `frames` (a sequence pattern) from frame
/// `first` at `fps` into an H.264 movie at `out` that every player opens (`yuv420p`).
pub fn ffmpeg_command(frames: &str, first: u64, fps: f64, out: &Path) -> String {
    let mut words = vec![
        "ffmpeg".to_owned(),
        "-framerate".to_owned(),
        fps.to_string(),
    ];
    // ffmpeg looks for the first file among numbers 0 to 4 by itself.
    if first > 4 {
        words.push("-start_number".to_owned());
        words.push(first.to_string());
    }
    words.push("-i".to_owned());
    words.push(shell_word(frames));
    words.push("-pix_fmt".to_owned());
    words.push("yuv420p".to_owned());
    words.push(shell_word(&out.to_string_lossy()));
    words.join(" ")
}

/// `word` as one POSIX shell word: as it is when it holds only safe characters, else quoted.
fn shell_word(word: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "%_-./:=+,@".contains(c);
    if !word.is_empty() && word.chars().all(safe) {
        word.to_owned()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// Checks that `fps` is a frame rate a GIF can play ([`MIN_GIF_FPS`] to [`MAX_GIF_FPS`]); the
/// error names `path`, the movie.
pub fn check_gif_fps(fps: f64, path: &Path) -> Result<(), MovieError> {
    if fps.is_finite() && (MIN_GIF_FPS..=MAX_GIF_FPS).contains(&fps) {
        Ok(())
    } else {
        Err(MovieError::FrameRate {
            path: path.to_path_buf(),
            fps,
        })
    }
}

/// The delays, in hundredths of a second, of `count` frames at `fps` (module docs): frame `i`
/// shows from `round(i * 100 / fps)` to `round((i + 1) * 100 / fps)` cs. For a rate within
/// [`MIN_GIF_FPS`] and [`MAX_GIF_FPS`], every delay is at least 2 cs and fits a GIF's 16 bits.
pub fn gif_delays(fps: f64, count: usize) -> Vec<u16> {
    let end = |i: usize| (i as f64 * 100.0 / fps).round();
    (0..count)
        .map(|i| (end(i + 1) - end(i)).clamp(0.0, f64::from(u16::MAX)) as u16)
        .collect()
}

/// Writes the PNG files `frames`, in order, as a looping animated GIF at `fps` to `path`,
/// atomically (module docs): per-frame NeuQuant palettes, delays from [`gif_delays`], looping
/// forever (the `NETSCAPE2.0` extension with a count of 0).
///
/// # Errors
///
/// [`MovieError::NoFrames`], [`MovieError::FrameRate`] (before any frame is read),
/// [`MovieError::Read`] for a frame that does not open or decode, [`MovieError::SizeMismatch`]
/// for one whose size differs from the first's, [`MovieError::Encode`], and the file errors of
/// an atomic write ([`MovieError::Write`]: the folder must exist). On any error nothing is
/// written.
pub fn write_gif(frames: &[PathBuf], fps: f64, path: &Path) -> Result<(), MovieError> {
    if frames.is_empty() {
        return Err(MovieError::NoFrames {
            path: path.to_path_buf(),
        });
    }
    check_gif_fps(fps, path)?;
    let encode_error = |source| MovieError::Encode {
        path: path.to_path_buf(),
        source,
    };
    let delays = gif_delays(fps, frames.len());
    let mut bytes = Vec::new();
    {
        // Speed 1: NeuQuant learns from every pixel (the best palette; it costs well under a
        // second for a 1080p frame, little beside rendering it).
        let mut encoder = GifEncoder::new_with_speed(&mut bytes, 1);
        encoder.set_repeat(Repeat::Infinite).map_err(encode_error)?;
        let mut first_size: Option<(u32, u32)> = None;
        for (frame, &delay) in frames.iter().zip(&delays) {
            let image = read_frame(frame, path)?;
            let size = image.dimensions();
            match first_size {
                None => first_size = Some(size),
                Some((w, h)) if (w, h) != size => {
                    return Err(MovieError::SizeMismatch {
                        path: path.to_path_buf(),
                        frame: frame.clone(),
                        width: size.0,
                        height: size.1,
                        first: frames[0].clone(),
                        first_width: w,
                        first_height: h,
                    });
                }
                Some(_) => {}
            }
            // The encoder takes whole milliseconds and writes whole hundredths (rounding
            // down), so a delay of `delay` cs passes through exactly.
            let delay = Delay::from_numer_denom_ms(u32::from(delay) * 10, 1);
            encoder
                .encode_frame(Frame::from_parts(image, 0, 0, delay))
                .map_err(encode_error)?;
        }
    }
    write_bytes_atomically(path, &bytes)?;
    Ok(())
}

/// One frame's stored codes, as 8-bit RGBA (the encoder's input).
fn read_frame(frame: &Path, path: &Path) -> Result<RgbaImage, MovieError> {
    let read_error = |source| MovieError::Read {
        path: path.to_path_buf(),
        frame: frame.to_path_buf(),
        source,
    };
    let reader = ImageReader::open(frame)
        .map_err(|e| read_error(::image::ImageError::IoError(e)))?
        .with_guessed_format()
        .map_err(|e| read_error(::image::ImageError::IoError(e)))?;
    Ok(reader.decode().map_err(read_error)?.into_rgba8())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::image::{PngOptions, srgb_decode, write_png};
    use crate::render::film::Film;
    use ::image::AnimationDecoder;
    use ::image::codecs::gif::GifDecoder;
    use glam::Vec4;
    use std::io::Cursor;

    /// A fresh folder under the temporary folder, removed when dropped.
    struct Dir(PathBuf);

    impl Dir {
        fn new(tag: &str) -> Dir {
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

    /// Writes a solid frame of the 8-bit sRGB codes `rgb`.
    fn solid(dir: &Path, name: &str, (w, h): (u32, u32), rgb: [u8; 3]) -> PathBuf {
        let [r, g, b] = rgb.map(|c| srgb_decode(f32::from(c) / 255.0));
        let film = Film::from_pixels(w, h, vec![Vec4::new(r, g, b, 1.0); (w * h) as usize]);
        let p = dir.join(name);
        write_png(&film.unwrap(), &p, &PngOptions::default()).unwrap();
        p
    }

    const COLOURS: [[u8; 3]; 3] = [[200, 30, 40], [20, 180, 60], [30, 50, 220]];

    #[test]
    fn three_frames_loop_with_their_colours_and_delays() {
        let dir = Dir::new("three");
        let frames: Vec<PathBuf> = COLOURS
            .iter()
            .enumerate()
            .map(|(i, &c)| solid(&dir.0, &format!("f{i}.png"), (8, 5), c))
            .collect();
        let gif = dir.0.join("m.gif");
        write_gif(&frames, 24.0, &gif).unwrap();

        let bytes = std::fs::read(&gif).unwrap();
        assert!(bytes.starts_with(b"GIF89a"));
        // Looping forever: the application extension NETSCAPE2.0, sub-block 1, count 0.
        let netscape = b"NETSCAPE2.0\x03\x01\x00\x00\x00";
        assert!(bytes.windows(netscape.len()).any(|w| w == netscape));
        let decoded = GifDecoder::new(Cursor::new(bytes))
            .unwrap()
            .into_frames()
            .collect_frames()
            .unwrap();
        assert_eq!(decoded.len(), 3);
        for (i, frame) in decoded.iter().enumerate() {
            assert_eq!(frame.buffer().dimensions(), (8, 5));
            let (num, den) = frame.delay().numer_denom_ms();
            let want = [40, 40, 50][i];
            assert_eq!(num / den, want, "frame {i}");
            for p in frame.buffer().pixels() {
                for c in 0..3 {
                    let d = i32::from(p.0[c]) - i32::from(COLOURS[i][c]);
                    assert!(d.abs() <= 2, "frame {i}: {:?} vs {:?}", p.0, COLOURS[i]);
                }
                assert_eq!(p.0[3], 255);
            }
        }
        // Nothing else in the folder (no temporary file left behind).
        assert_eq!(std::fs::read_dir(&dir.0).unwrap().count(), 4);
    }

    #[test]
    fn delays_alternate_to_keep_the_rate() {
        assert_eq!(gif_delays(24.0, 6), vec![4, 4, 5, 4, 4, 4]);
        let d = gif_delays(24.0, 240);
        assert_eq!(d.iter().map(|&c| u32::from(c)).sum::<u32>(), 1000);
        assert_eq!(gif_delays(25.0, 3), vec![4, 4, 4]);
        assert_eq!(gif_delays(30.0, 3), vec![3, 4, 3]);
        assert_eq!(gif_delays(50.0, 3), vec![2, 2, 2]);
        assert!(gif_delays(49.0, 500).iter().all(|&c| c >= 2));
        assert_eq!(gif_delays(MIN_GIF_FPS, 1), vec![u16::MAX]);
    }

    #[test]
    fn refusals() {
        let dir = Dir::new("refuse");
        let gif = dir.0.join("m.gif");
        let e = write_gif(&[], 24.0, &gif).unwrap_err();
        assert!(matches!(e, MovieError::NoFrames { .. }), "{e}");
        assert!(e.to_string().contains("at least one frame"), "{e}");

        let a = solid(&dir.0, "a.png", (8, 5), COLOURS[0]);
        let b = solid(&dir.0, "b.png", (5, 8), COLOURS[1]);
        let e = write_gif(&[a.clone(), b], 24.0, &gif).unwrap_err();
        assert!(matches!(e, MovieError::SizeMismatch { .. }), "{e}");
        let m = e.to_string();
        assert!(
            m.contains("5x8") && m.contains("8x5") && m.contains("same size"),
            "{m}"
        );

        let e = write_gif(&[a.clone(), dir.0.join("missing.png")], 24.0, &gif).unwrap_err();
        assert!(matches!(e, MovieError::Read { .. }), "{e}");
        assert!(e.to_string().contains("missing.png"), "{e}");

        for fps in [0.0, -1.0, 60.0, f64::NAN, f64::INFINITY] {
            let e = write_gif(std::slice::from_ref(&a), fps, &gif).unwrap_err();
            assert!(matches!(e, MovieError::FrameRate { .. }), "{fps}: {e}");
        }

        let e = write_gif(&[a], 24.0, &dir.0.join("no/such/m.gif")).unwrap_err();
        assert!(matches!(e, MovieError::Write(_)), "{e}");
        assert!(!gif.exists());
    }

    #[test]
    fn kinds_by_extension() {
        assert_eq!(movie_kind(Path::new("out.gif")).unwrap(), MovieKind::Gif);
        assert_eq!(movie_kind(Path::new("a/OUT.GIF")).unwrap(), MovieKind::Gif);

        let e = movie_kind(Path::new("out.mp4")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "out.mp4: MP4 output is not available yet; use .gif, or assemble the PNG frames \
             with ffmpeg: ffmpeg -framerate 24 -i out/frame_%04d.png -pix_fmt yuv420p out.mp4"
        );
        let e =
            movie_kind_for(Path::new("my movie.MP4"), "out/x/f_%03d.png", 10, 23.976).unwrap_err();
        assert!(
            e.to_string().ends_with(
                "ffmpeg -framerate 23.976 -start_number 10 -i out/x/f_%03d.png -pix_fmt \
                 yuv420p 'my movie.MP4'"
            ),
            "{e}"
        );

        for (name, shown) in [("x.avi", "\".avi\""), ("x", "(no extension)")] {
            let e = movie_kind(Path::new(name)).unwrap_err();
            let m = e.to_string();
            assert!(matches!(e, MovieError::UnknownFormat { .. }), "{m}");
            assert!(m.contains(shown) && m.contains(".gif"), "{m}");
        }
    }
}
