//! GIF movies: a looping animated GIF of the frames' stored 8-bit sRGB codes (an RGBA frame
//! keeps its fully transparent pixels transparent, and each frame clears to the background
//! before the next, so nothing shows through). Each frame gets its own 256-colour palette from
//! the `gif` crate's NeuQuant quantizer at its best-quality setting (which keeps the exact
//! colours of a frame that has 256 or fewer), so a smooth gradient in one shot does not share
//! its palette with the next.
//!
//! **Speed.** Quantizing is most of the work (about 0.7 s for a 1280x720 frame) and each frame
//! is quantized alone, so frames are read and quantized in parallel (rayon), a batch of a few
//! per worker at a time so memory stays bounded, then written in order: the bytes are the same
//! for any number of threads.
//!
//! **Timing.** A GIF's frame delays are whole hundredths of a second, so most frame rates
//! cannot be met by one delay: 24 fps would be 4.17 cs. Delays alternate instead
//! ([`gif_delays`]): frame `i` ends at `round((i + 1) * 100 / fps)` cs, so 24 fps gives
//! 4, 4, 5, 4, 4, 4 cs (repeating), and every frame starts within half a hundredth of a second
//! of its true time; the movie's length is the sequence's length (to the nearest cs). Viewers
//! play delays below 2 cs as 10 cs, so the frame rate is at most [`MAX_GIF_FPS`] (50 fps, every
//! delay 2 cs); the longest delay a GIF holds (655.35 s) sets [`MIN_GIF_FPS`].

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::{MovieError, MovieInfo, file_length, read_frame};
use crate::output::image::write_bytes_atomically;

/// The highest frame rate a GIF is written at: every delay 2 cs (viewers play shorter delays
/// as 10 cs).
pub const MAX_GIF_FPS: f64 = 50.0;
/// The lowest frame rate a GIF is written at: a delay of `u16::MAX` cs (655.35 s).
pub const MIN_GIF_FPS: f64 = 100.0 / u16::MAX as f64;

/// Checks that `fps` is a frame rate a GIF can play ([`MIN_GIF_FPS`] to [`MAX_GIF_FPS`]); the
/// error ([`MovieError::FrameRate`]) names `path`, the movie.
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
/// for one whose size differs from the first's, [`MovieError::GifSize`] for frames wider or
/// taller than 65 535 pixels, [`MovieError::GifEncode`], and the file errors of
/// an atomic write ([`MovieError::Write`]: the folder must exist). On any error nothing is
/// written.
pub fn write_gif(frames: &[PathBuf], fps: f64, path: &Path) -> Result<MovieInfo, MovieError> {
    if frames.is_empty() {
        return Err(MovieError::NoFrames {
            path: path.to_path_buf(),
        });
    }
    check_gif_fps(fps, path)?;
    let delays = gif_delays(fps, frames.len());
    // The first frame sets the size the others must have.
    let first = read_frame(frames, 0, None, path)?;
    let (w, h) = (first.width(), first.height());
    drop(first);
    let (Ok(w16), Ok(h16)) = (u16::try_from(w), u16::try_from(h)) else {
        return Err(MovieError::GifSize {
            path: path.to_path_buf(),
            width: w,
            height: h,
        });
    };
    let gif_error = |source| MovieError::GifEncode {
        path: path.to_path_buf(),
        source,
    };
    let mut bytes = Vec::new();
    {
        let mut encoder = ::gif::Encoder::new(&mut bytes, w16, h16, &[]).map_err(gif_error)?;
        encoder
            .set_repeat(::gif::Repeat::Infinite)
            .map_err(gif_error)?;
        let batch = 2 * rayon::current_num_threads().max(1);
        for start in (0..frames.len()).step_by(batch) {
            let end = (start + batch).min(frames.len());
            let quantized: Vec<::gif::Frame<'static>> = (start..end)
                .into_par_iter()
                .map(|i| {
                    let mut rgba = read_frame(frames, i, Some((w, h)), path)?
                        .into_rgba8()
                        .into_raw();
                    // Speed 1: NeuQuant learns from every pixel (the best palette).
                    let mut frame = ::gif::Frame::from_rgba_speed(w16, h16, &mut rgba, 1);
                    frame.delay = delays[i];
                    frame.dispose = ::gif::DisposalMethod::Background;
                    Ok(frame)
                })
                .collect::<Result<_, MovieError>>()?;
            for frame in &quantized {
                encoder.write_frame(frame).map_err(gif_error)?;
            }
        }
    }
    write_bytes_atomically(path, &bytes)?;
    let size = (w, h);
    Ok(MovieInfo {
        frames: frames.len(),
        frame_size: size,
        size,
        bytes: file_length(path),
    })
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{Dir, solid};
    use super::*;
    use ::image::AnimationDecoder;
    use ::image::codecs::gif::GifDecoder;
    use std::io::Cursor;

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
        let info = write_gif(&frames, 24.0, &gif).unwrap();
        assert_eq!(
            (info.frames, info.frame_size, info.size),
            (3, (8, 5), (8, 5))
        );

        let bytes = std::fs::read(&gif).unwrap();
        assert_eq!(info.bytes, bytes.len() as u64);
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
    fn the_bytes_do_not_depend_on_the_thread_count() {
        let dir = Dir::new("threads");
        let frames: Vec<PathBuf> = (0..7)
            .map(|i| solid(&dir.0, &format!("f{i}.png"), (9, 4), COLOURS[i % 3]))
            .collect();
        let write = |threads: usize, name: &str| {
            let gif = dir.0.join(name);
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| write_gif(&frames, 10.0, &gif))
                .unwrap();
            std::fs::read(&gif).unwrap()
        };
        assert_eq!(write(1, "one.gif"), write(3, "three.gif"));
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
}
