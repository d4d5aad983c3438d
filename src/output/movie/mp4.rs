//! MP4 movies: the frames as H.264 (OpenH264, Cisco's encoder built from source by the
//! `openh264` crate) in an MP4 file laid out for the web (`mux.rs`).
//!
//! **Pictures** (`yuv.rs`): 4:2:0 (`yuv420p`), BT.709 matrix, limited range, from the PNGs'
//! 8-bit sRGB codes as they are; the SPS (VUI) and the sample entry (`colr`) both say BT.709
//! primaries, transfer and matrix, limited range. A frame of odd width or height is padded to
//! the next even size by repeating its last column or row ([`mp4_size`]: 161x91 becomes
//! 162x92); a frame with alpha is composited over black.
//!
//! **Stream.** Constrained Baseline (what OpenH264 encodes: no B-frames, so samples are stored
//! in display order and need no composition offsets), every frame at the constant quantizer
//! [`MP4_QP`] (OpenH264's "buffer based" rate control with its QP range pinned, which never
//! drops a frame), an IDR frame first and then every two seconds (and at a scene change, if
//! the encoder detects one), so every frame decodes and seeking is quick.
//!
//! **Timing** ([`mp4_timescale`]): the rate is written as an exact fraction `p/q` (24 fps is
//! 24/1, 23.976 is 2997/125, 24000/1001 stays 24000/1001), timescale `1000 p` and every frame
//! `1000 q` units (or `p` and `q` when those overflow), so frames are evenly spaced and the
//! movie lasts `count / fps` exactly.
//!
//! **Speed.** A second thread reads and converts the next frames (rayon over rows) while this
//! one encodes, two frames ahead at most; the encoder itself is single-threaded (one slice a
//! frame).

use std::path::{Path, PathBuf};
use std::sync::mpsc::sync_channel;

use openh264::OpenH264API;
use openh264::encoder::{
    BitRate, Complexity, Encoder, EncoderConfig, FrameRate, FrameType, IntraFramePeriod, QpRange,
    RateControlMode, UsageType, VuiConfig,
};
use openh264::formats::YUVSlices;

use super::mux::{H264Track, mp4_file};
use super::yuv::{I420, even};
use super::{MovieError, MovieInfo, file_length, read_frame};
use crate::output::image::write_bytes_atomically;

/// The lowest frame rate an MP4 is written at (100 s a frame).
pub const MIN_MP4_FPS: f64 = 0.01;
/// The highest frame rate an MP4 is written at.
pub const MAX_MP4_FPS: f64 = 240.0;
/// The shortest side OpenH264 encodes (one macroblock).
pub const MIN_MP4_SIDE: u32 = 16;
/// The longer side OpenH264 encodes at most (after padding to even).
pub const MAX_MP4_LONG_SIDE: u32 = 3840;
/// The shorter side OpenH264 encodes at most (after padding to even).
pub const MAX_MP4_SHORT_SIDE: u32 = 2160;
/// The quantizer of every frame (H.264's scale of 0, lossless-like, to 51). 20 keeps rendered
/// lecture frames clean, edges and flat colours alike (about 39 dB PSNR in RGB at 1280x720,
/// most of the loss the 4:2:0 chroma's), at roughly 70 kB a frame for a busy 720p frame with
/// sampling noise and much less for flat ones.
pub const MP4_QP: u8 = 20;
/// Seconds between IDR frames.
const KEYFRAME_SECONDS: f64 = 2.0;

/// Checks that `fps` is a rate an MP4 is written at ([`MIN_MP4_FPS`] to [`MAX_MP4_FPS`]); the
/// error ([`MovieError::Mp4FrameRate`]) names `path`, the movie.
pub fn check_mp4_fps(fps: f64, path: &Path) -> Result<(), MovieError> {
    if fps.is_finite() && (MIN_MP4_FPS..=MAX_MP4_FPS).contains(&fps) {
        Ok(())
    } else {
        Err(MovieError::Mp4FrameRate {
            path: path.to_path_buf(),
            fps,
        })
    }
}

/// Checks that frames of `width` x `height` can be encoded: padded to even ([`mp4_size`]), each
/// side at least [`MIN_MP4_SIDE`], the longer at most [`MAX_MP4_LONG_SIDE`] and the shorter at
/// most [`MAX_MP4_SHORT_SIDE`] ([`MovieError::Mp4Size`] names `path`, the movie).
pub fn check_mp4_size(width: u32, height: u32, path: &Path) -> Result<(), MovieError> {
    let (w, h) = mp4_size(width, height);
    if w.min(h) >= MIN_MP4_SIDE && w.max(h) <= MAX_MP4_LONG_SIDE && w.min(h) <= MAX_MP4_SHORT_SIDE {
        Ok(())
    } else {
        Err(MovieError::Mp4Size {
            path: path.to_path_buf(),
            width,
            height,
        })
    }
}

/// The picture size of an MP4 of frames of `width` x `height`: each side rounded up to even
/// (4:2:0), the added column or row a copy of the last.
pub fn mp4_size(width: u32, height: u32) -> (u32, u32) {
    (even(width), even(height))
}

/// The timescale (units a second) and the duration of one frame in those units of an MP4 at
/// `fps` (module docs): `fps` as the fraction `p/q` nearest to it with `q` at most 10⁶ (exact
/// for every rate written as a decimal of up to six places, or as a ratio of small integers),
/// then `(1000 p, 1000 q)` when both fit 32 bits, else `(p, q)`. `fps` must be positive and
/// finite ([`check_mp4_fps`]).
pub fn mp4_timescale(fps: f64) -> (u32, u32) {
    let (p, q) = nearest_fraction(fps, 1_000_000);
    match (p.checked_mul(1000), q.checked_mul(1000)) {
        (Some(a), Some(b)) if a <= u64::from(u32::MAX) && b <= u64::from(u32::MAX) => {
            (a as u32, b as u32)
        }
        _ => (
            p.clamp(1, u64::from(u32::MAX)) as u32,
            q.clamp(1, u64::from(u32::MAX)) as u32,
        ),
    }
}

/// The convergent `p/q` of the continued fraction of `x > 0` closest to it with `q <= max_q`
/// (stopping once it is within 1e-12 relatively, where an f64 no longer tells them apart).
fn nearest_fraction(x: f64, max_q: u64) -> (u64, u64) {
    // Convergents h(n)/k(n): h(n) = a(n) h(n-1) + h(n-2), and the same for k.
    let (mut h0, mut h1, mut k0, mut k1) = (0u64, 1u64, 1u64, 0u64);
    let mut r = x;
    for _ in 0..64 {
        let a = r.floor();
        if !(0.0..1e15).contains(&a) {
            break;
        }
        let a = a as u64;
        let (Some(h2), Some(k2)) = (
            a.checked_mul(h1).and_then(|v| v.checked_add(h0)),
            a.checked_mul(k1).and_then(|v| v.checked_add(k0)),
        ) else {
            break;
        };
        if k2 > max_q {
            break;
        }
        (h0, h1, k0, k1) = (h1, h2, k1, k2);
        let fraction = r - a as f64;
        if fraction <= 0.0 || ((h1 as f64 / k1 as f64) - x).abs() <= 1e-12 * x {
            break;
        }
        r = 1.0 / fraction;
    }
    if k1 == 0 {
        (x.round() as u64, 1)
    } else {
        (h1, k1)
    }
}

/// The encoder's settings for a movie of `width` x `height` at `fps` (module docs).
fn encoder_config(fps: f64, width: usize, height: usize) -> EncoderConfig {
    let keyframes = (KEYFRAME_SECONDS * fps).round().max(1.0) as u32;
    // The rate control ignores the bitrate at a pinned QP, but the encoder picks the stream's
    // level from it: 0.6 bits a pixel is about what QP 20 spends on a noisy rendered frame.
    let bitrate = (0.6 * (width * height) as f64 * fps).clamp(1e5, 2e8) as u32;
    EncoderConfig::new()
        .usage_type(UsageType::CameraVideoRealTime)
        // "Buffer based" with min = max QP: the constant quantizer, no frame ever skipped
        // (quality and bitrate modes would skip frames to meet a rate, or warn when told not to).
        .rate_control_mode(RateControlMode::Bufferbased)
        .qp(QpRange::new(MP4_QP, MP4_QP))
        .bitrate(BitRate::from_bps(bitrate))
        .skip_frames(false)
        // OpenH264 takes rates of 1 to 60 fps here (it budgets with them; the file's timing is
        // the container's).
        .max_frame_rate(FrameRate::from_hz(fps.clamp(1.0, 60.0) as f32))
        .intra_frame_period(IntraFramePeriod::from_num_frames(keyframes))
        .complexity(Complexity::Medium)
        .num_threads(1)
        .vui(VuiConfig::bt709())
}

/// One frame as the encoder takes it, with the frame's own size, or why it could not be read.
type Picture = Result<(I420, (u32, u32)), MovieError>;

/// Writes the PNG files `frames`, in order, as H.264 in MP4 at `fps` to `path`, atomically
/// (module docs). The movie is `even(width)` x `even(height)` ([`mp4_size`]).
///
/// # Errors
///
/// [`MovieError::NoFrames`]; [`MovieError::Mp4FrameRate`] and [`MovieError::Mp4Size`] (before
/// any frame is encoded); [`MovieError::Read`] for a frame that does not open or decode,
/// [`MovieError::SizeMismatch`] for one whose size differs from the first's;
/// [`MovieError::H264`], [`MovieError::H264Stream`] and [`MovieError::Mux`] from the encoder
/// and the muxer; and the file errors of an atomic write ([`MovieError::Write`]: the folder
/// must exist). On any error nothing is written.
pub fn write_mp4(frames: &[PathBuf], fps: f64, path: &Path) -> Result<MovieInfo, MovieError> {
    if frames.is_empty() {
        return Err(MovieError::NoFrames {
            path: path.to_path_buf(),
        });
    }
    check_mp4_fps(fps, path)?;
    let (frame_size, track) = std::thread::scope(|scope| {
        // Two pictures in flight beside the one being encoded.
        let (send, receive) = sync_channel::<Picture>(2);
        scope.spawn(move || {
            let mut first: Option<(u32, u32)> = None;
            for i in 0..frames.len() {
                let picture = read_frame(frames, i, first, path).and_then(|image| {
                    let size = (image.width(), image.height());
                    if first.is_none() {
                        check_mp4_size(size.0, size.1, path)?;
                        first = Some(size);
                    }
                    Ok((picture_of(image), size))
                });
                let failed = picture.is_err();
                // A closed channel: the encoder stopped on an error of its own.
                if send.send(picture).is_err() || failed {
                    return;
                }
            }
        });
        encode(frames, fps, path, receive.iter())
    })?;
    let bytes = mp4_file(&track).map_err(|source| MovieError::Mux {
        path: path.to_path_buf(),
        source,
    })?;
    write_bytes_atomically(path, &bytes)?;
    Ok(MovieInfo {
        frames: frames.len(),
        frame_size,
        size: (u32::from(track.width), u32::from(track.height)),
        bytes: file_length(path),
    })
}

/// The encoder's picture of a decoded frame.
fn picture_of(image: ::image::DynamicImage) -> I420 {
    let (w, h) = (image.width() as usize, image.height() as usize);
    if image.color().has_alpha() {
        I420::from_srgb8(image.into_rgba8().as_raw(), 4, w, h)
    } else {
        I420::from_srgb8(image.into_rgb8().as_raw(), 3, w, h)
    }
}

/// Encodes the pictures of `frames` (as they arrive from the reading thread, with each
/// frame's size) into one H.264 track at `fps`: the frames' size and the track.
fn encode(
    frames: &[PathBuf],
    fps: f64,
    path: &Path,
    pictures: impl Iterator<Item = Picture>,
) -> Result<((u32, u32), H264Track), MovieError> {
    let stream_error = |message: String| MovieError::H264Stream {
        path: path.to_path_buf(),
        message,
    };
    let (timescale, sample_delta) = mp4_timescale(fps);
    let mut encoder: Option<Encoder> = None;
    let mut frame_size = (0, 0);
    let mut track = H264Track {
        width: 0,
        height: 0,
        timescale,
        sample_delta,
        sps: Vec::new(),
        pps: Vec::new(),
        sample_sizes: Vec::with_capacity(frames.len()),
        sync_samples: Vec::new(),
        data: Vec::new(),
    };
    let mut count = 0;
    for (i, picture) in pictures.enumerate() {
        let (picture, size) = picture?;
        let h264_error = |source| MovieError::H264 {
            path: path.to_path_buf(),
            frame: frames[i].clone(),
            source: Box::new(source),
        };
        let encoder = match &mut encoder {
            Some(e) => e,
            None => {
                frame_size = size;
                // At most MAX_MP4_LONG_SIDE (checked by the reader).
                track.width = picture.width as u16;
                track.height = picture.height as u16;
                let config = encoder_config(fps, picture.width, picture.height);
                let e = Encoder::with_api_config(OpenH264API::from_source(), config)
                    .map_err(h264_error)?;
                encoder.insert(e)
            }
        };
        let yuv = YUVSlices::new(
            (&picture.y, &picture.u, &picture.v),
            (picture.width, picture.height),
            (picture.width, picture.width / 2, picture.width / 2),
        );
        let stream = encoder.encode(&yuv).map_err(h264_error)?;
        if matches!(stream.frame_type(), FrameType::Skip | FrameType::Invalid) {
            return Err(stream_error(format!(
                "the encoder dropped the frame {}",
                frames[i].display()
            )));
        }
        let start = track.data.len();
        let mut idr = false;
        for l in 0..stream.num_layers() {
            let Some(layer) = stream.layer(l) else {
                continue;
            };
            for n in 0..layer.nal_count() {
                let Some(nal) = layer.nal_unit(n).map(without_start_code) else {
                    continue;
                };
                let Some(&header) = nal.first() else {
                    continue;
                };
                match header & 0x1f {
                    // The first parameter sets go to avcC; OpenH264 repeats the same ones
                    // before every IDR frame (constant ids), which are left out. Different
                    // ones stay in the stream, where decoders take them too.
                    7 if track.sps.is_empty() => {
                        track.sps = nal.to_vec();
                        continue;
                    }
                    8 if track.pps.is_empty() => {
                        track.pps = nal.to_vec();
                        continue;
                    }
                    7 if nal == track.sps.as_slice() => continue,
                    8 if nal == track.pps.as_slice() => continue,
                    5 => idr = true,
                    _ => {}
                }
                track
                    .data
                    .extend_from_slice(&(nal.len() as u32).to_be_bytes());
                track.data.extend_from_slice(nal);
            }
        }
        if track.data.len() == start {
            return Err(stream_error(format!(
                "no picture for the frame {}",
                frames[i].display()
            )));
        }
        if i == 0 && !idr {
            return Err(stream_error("the first frame is not an IDR frame".into()));
        }
        if idr {
            track.sync_samples.push(i as u32 + 1);
        }
        track.sample_sizes.push((track.data.len() - start) as u32);
        count += 1;
    }
    if count != frames.len() {
        // The reader stopped without an error: it cannot, but say so rather than write a short
        // movie.
        return Err(stream_error(format!(
            "{count} of {} frames were encoded",
            frames.len()
        )));
    }
    if track.sps.is_empty() || track.pps.is_empty() {
        return Err(stream_error("no parameter sets (SPS, PPS)".into()));
    }
    Ok((frame_size, track))
}

/// A NAL unit as OpenH264 hands it (behind an Annex B start code, `00 00 01` or
/// `00 00 00 01`) without the start code.
fn without_start_code(nal: &[u8]) -> &[u8] {
    match nal {
        [0, 0, 0, 1, rest @ ..] | [0, 0, 1, rest @ ..] => rest,
        _ => nal,
    }
}

#[cfg(test)]
#[path = "mp4_tests.rs"]
mod tests;
