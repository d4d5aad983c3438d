//! `render --movie`: the binary assembles the rendered PNG frames into an MP4 (H.264) or a
//! looping GIF, and refuses a movie it cannot write before rendering anything.
//!
//! The MP4 tests decode the movie with ffprobe and ffmpeg (`.ci/run` installs them). Without
//! ffprobe they fail when `CI` is set and are skipped, with a note, otherwise.

use std::io::Cursor;
use std::path::Path;
use std::process::Command;

use image::AnimationDecoder;
use image::codecs::gif::GifDecoder;

mod common;
use common::*;

#[test]
fn render_writes_a_gif_of_the_frames() {
    let dir = TempDir::new("movie");
    let scene = dir.write("small.toml", SMALL);
    let out = dir.join("out");
    let gif = out.join("m.gif");
    let more = [
        s(&scene),
        "--frames",
        "0-3",
        "--resolution",
        "32x18",
        "--samples",
        "1",
        "--out",
        s(&out),
        "--movie",
        s(&gif),
    ];
    let (code, stdout, err) = go("render", &more);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains(&format!("wrote {} (4 frames, 32x18, ", gif.display())),
        "{stdout}"
    );
    let frames = GifDecoder::new(Cursor::new(std::fs::read(&gif).unwrap()))
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 4);
    for f in &frames {
        assert_eq!(f.buffer().dimensions(), (32, 18));
    }

    // Resuming with every frame present skips them all and assembles the movie again.
    std::fs::remove_file(&gif).unwrap();
    let (code, stdout, err) = go("render --skip-existing", &more);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("0 frames rendered, 4 skipped"), "{stdout}");
    assert!(gif.exists());
}

#[test]
fn a_movie_it_cannot_write_is_refused_before_rendering() {
    let dir = TempDir::new("movie-refused");
    let scene = dir.write("small.toml", SMALL);
    let out = dir.join("out");
    let cases: [(&str, &[&str], &str); 8] = [
        ("x.avi", &[], "expected a .mp4 or .gif"),
        ("x", &[], "expected a .mp4 or .gif"),
        ("x.gif", &["--shard", "0/2"], "--shard"),
        ("x.gif", &["--format", "exr"], "PNG"),
        ("x.mp4", &["--shard", "0/2"], "--shard"),
        ("x.mp4", &["--format", "exr"], "PNG"),
        ("x.mp4", &["--resolution", "12x8"], "at least 16x16"),
        ("x.mp4", &["--resolution", "4000x2000"], "at most 3840x2160"),
    ];
    for (movie, extra, message) in cases {
        let movie = dir.join(movie);
        let mut more = vec![s(&scene), "--frames", "0-1", "--out", s(&out), "--movie"];
        more.push(s(&movie));
        more.extend_from_slice(extra);
        let (code, _, err) = go("render", &more);
        assert_eq!(code, 2, "{movie:?} {extra:?}: {err}");
        assert!(err.contains(message), "{movie:?} {extra:?}: {err}");
        assert!(!out.exists(), "{movie:?} {extra:?}: frames were written");
        assert!(!movie.exists());
    }
}

/// ffprobe is on the path; without it a test returns (after a note), or fails on CI.
fn have_ffprobe(test: &str) -> bool {
    let found = Command::new("ffprobe")
        .arg("-version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "{test}: ffprobe is not installed, and CI must have it (.ci/run installs ffmpeg)"
        );
        eprintln!("note: {test} skipped: ffprobe is not installed (apt-get install ffmpeg)");
    }
    found
}

/// What ffprobe reads from the movie's video stream, decoding every frame.
fn probe(movie: &Path) -> serde_json::Value {
    let out = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-count_frames",
            "-select_streams",
            "v:0",
            "-show_entries",
        ])
        .arg(
            "stream=codec_name,pix_fmt,width,height,nb_read_frames,r_frame_rate,color_space,\
             color_range,color_primaries,color_transfer:format=duration",
        )
        .args(["-of", "json"])
        .arg(movie)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && err.trim().is_empty(),
        "ffprobe: {err}"
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    json
}

/// Renders frames `frames` of the slerp/Euler/matrix scene at `resolution`, one sample, into
/// `dir`, with `--movie dir/m.mp4`: the movie and what the render printed.
fn render_mp4(dir: &TempDir, frames: &str, resolution: &str) -> (std::path::PathBuf, String) {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/slerp_vs_euler_vs_matrix.toml");
    let out = dir.join("out");
    let mp4 = out.join("m.mp4");
    let args = [
        s(&scene),
        "--frames",
        frames,
        "--resolution",
        resolution,
        "--samples",
        "1",
        "--out",
        s(&out),
        "--movie",
        s(&mp4),
    ];
    let (code, stdout, err) = go("render", &args);
    assert_eq!(code, 0, "{err}");
    (mp4, stdout)
}

#[test]
fn render_writes_an_h264_mp4_that_ffprobe_decodes() {
    if !have_ffprobe("render_writes_an_h264_mp4_that_ffprobe_decodes") {
        return;
    }
    let dir = TempDir::new("mp4");
    let (mp4, stdout) = render_mp4(&dir, "0-11", "160x90");
    let line = format!("wrote {} (12 frames, 160x90, ", mp4.display());
    assert!(stdout.contains(&line), "{stdout}");
    let p = probe(&mp4);
    let v = &p["streams"][0];
    assert_eq!(v["codec_name"], "h264", "{p}");
    assert_eq!(v["pix_fmt"], "yuv420p", "{p}");
    assert_eq!(
        (&v["width"], &v["height"]),
        (&160.into(), &90.into()),
        "{p}"
    );
    assert_eq!(v["nb_read_frames"], "12", "{p}");
    assert_eq!(v["r_frame_rate"], "24/1", "{p}");
    // The colour tags a player converts with: BT.709, limited range.
    for key in ["color_space", "color_primaries", "color_transfer"] {
        assert_eq!(v[key], "bt709", "{key}: {p}");
    }
    assert_eq!(v["color_range"], "tv", "{p}");
    assert_eq!(p["format"]["duration"], "0.500000", "{p}");

    // A stepped frame list plays at the rate that keeps the scene's time: every second frame
    // at 12 fps.
    let dir = TempDir::new("mp4-step");
    let (mp4, _) = render_mp4(&dir, "0-11:2", "160x90");
    let p = probe(&mp4);
    assert_eq!(p["streams"][0]["nb_read_frames"], "6", "{p}");
    assert_eq!(p["streams"][0]["r_frame_rate"], "12/1", "{p}");
    assert_eq!(p["format"]["duration"], "0.500000", "{p}");
}

#[test]
fn an_odd_size_mp4_is_padded_to_even() {
    if !have_ffprobe("an_odd_size_mp4_is_padded_to_even") {
        return;
    }
    let dir = TempDir::new("mp4-odd");
    let (mp4, stdout) = render_mp4(&dir, "0-5", "161x91");
    let line = format!(
        "wrote {} (6 frames, 161x91 padded to 162x92, ",
        mp4.display()
    );
    assert!(stdout.contains(&line), "{stdout}");
    let p = probe(&mp4);
    let v = &p["streams"][0];
    assert_eq!(
        (&v["width"], &v["height"]),
        (&162.into(), &92.into()),
        "{p}"
    );
    assert_eq!(v["nb_read_frames"], "6", "{p}");
    assert_eq!(v["pix_fmt"], "yuv420p", "{p}");
}

/// Frame 0 of `mp4` decoded by ffmpeg to 8-bit RGB (accurate rounding), after the filters
/// `filters` (empty: convert by the stream's own colour tags).
fn decode_first_frame(mp4: &Path, filters: &str, raw: &Path) -> Vec<u8> {
    let status = Command::new("ffmpeg")
        .args(["-v", "error", "-y", "-i"])
        .arg(mp4)
        .args(["-frames:v", "1", "-vf", &format!("{filters}format=rgb24")])
        .args(["-sws_flags", "bicubic+accurate_rnd+full_chroma_int"])
        .args(["-f", "rawvideo", "-pix_fmt", "rgb24"])
        .arg(raw)
        .status()
        .unwrap();
    assert!(status.success());
    std::fs::read(raw).unwrap()
}

/// The mean absolute difference of two pictures of the same size, in codes, and the mean
/// signed one.
fn mean_error(a: &[u8], b: &[u8]) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    let (mut abs, mut signed) = (0.0, 0.0);
    for (&x, &y) in a.iter().zip(b) {
        let d = f64::from(x) - f64::from(y);
        abs += d.abs();
        signed += d;
    }
    (abs / a.len() as f64, signed / a.len() as f64)
}

#[test]
fn mp4_colours_come_back_when_decoded_by_the_streams_tags() {
    if !have_ffprobe("mp4_colours_come_back_when_decoded_by_the_streams_tags") {
        return;
    }
    // Saturated colours, where the matrices differ most: a magenta background, a green ball.
    let scene = SMALL
        .replace(
            "background = [0.5, 0.6, 0.8]",
            "background = [0.8, 0.02, 0.3]",
        )
        .replace("albedo = [0.8, 0.2, 0.1]", "albedo = [0.05, 0.6, 0.1]");
    assert_ne!(scene, SMALL);
    let dir = TempDir::new("mp4-colours");
    let scene = dir.write("saturated.toml", &scene);
    let out = dir.join("out");
    let mp4 = out.join("m.mp4");
    let args = [
        s(&scene),
        "--frames",
        "0-3",
        "--resolution",
        "96x54",
        "--samples",
        "4",
        "--out",
        s(&out),
        "--movie",
        s(&mp4),
    ];
    let (code, _, err) = go("render", &args);
    assert_eq!(code, 0, "{err}");
    let png = image::open(out.join("frame_0000.png")).unwrap().into_rgb8();
    let raw = dir.join("f0.rgb");

    // As a player converts it (BT.709, limited range, as tagged): within about a code.
    let (mae, bias) = mean_error(&decode_first_frame(&mp4, "", &raw), png.as_raw());
    assert!(
        mae < 2.5 && bias.abs() < 0.5,
        "error {mae:.2} codes, bias {bias:.2}"
    );
    // The test can tell: read with BT.601's matrix, or as full range, the colours are off.
    let bt601 = "scale=in_color_matrix=bt601:in_range=tv,";
    let (wrong, _) = mean_error(&decode_first_frame(&mp4, bt601, &raw), png.as_raw());
    assert!(
        wrong > 4.0 * mae.max(1.0),
        "BT.601: {wrong:.2} codes against {mae:.2}"
    );
    let full = "scale=in_color_matrix=bt709:in_range=pc,";
    let (wrong, _) = mean_error(&decode_first_frame(&mp4, full, &raw), png.as_raw());
    assert!(
        wrong > 4.0 * mae.max(1.0),
        "full range: {wrong:.2} codes against {mae:.2}"
    );
}
