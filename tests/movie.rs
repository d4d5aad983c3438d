//! `render --movie`: the binary assembles the rendered PNG frames into a looping GIF, and
//! refuses a movie it cannot write before rendering anything.

use std::io::Cursor;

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
        stdout.contains(&format!("wrote {} (4 frames)", gif.display())),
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
    let cases: [(&str, &[&str], &str); 4] = [
        ("x.avi", &[], "expected a .gif"),
        ("x.mp4", &[], "ffmpeg -framerate 24 -i "),
        ("x.gif", &["--shard", "0/2"], "--shard"),
        ("x.gif", &["--format", "exr"], "PNG"),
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
