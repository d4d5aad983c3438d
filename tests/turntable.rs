//! `inbetween turntable` run as a user runs it: one revolution of an asymmetric model, framed
//! so that it fills the picture without leaving it, no repeated frame at the loop, a movie of
//! the frames, `--save-scene` giving the same pixels through `inbetween render`, and usage
//! errors (exit 2, nothing written).

mod common;
use common::*;

use image::RgbImage;

/// An irregular tetrahedron with a red-free colour elsewhere: no turn but a whole one maps it
/// onto itself.
const MODEL: &str =
    "v 0 0 0\nv 3 0 0.5\nv 0.5 0 2\nv 1 4 0.7\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";

fn read(path: &std::path::Path) -> RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// The box of the model's pixels (the model is pure red, pinker in its highlight; ground and
/// background are grey).
fn red_box(img: &RgbImage) -> Option<(u32, u32, u32, u32)> {
    let mut bb: Option<(u32, u32, u32, u32)> = None;
    for (x, y, p) in img.enumerate_pixels() {
        let [r, g, b] = p.0;
        if u32::from(r) > u32::from(g.max(b)) + 60 {
            let e = bb.get_or_insert((x, y, x, y));
            *e = (e.0.min(x), e.1.min(y), e.2.max(x), e.3.max(y));
        }
    }
    bb
}

#[test]
fn one_revolution_fills_the_view_never_repeats_and_makes_a_movie() {
    let dir = TempDir::new("turntable");
    let model = dir.write("tetra.obj", MODEL);
    let movie = dir.join("spin.gif");
    let (code, out, err) = go(
        "turntable",
        &[
            s(&model),
            "--frames",
            "8",
            "--resolution",
            "160x90",
            "--samples",
            "2",
            "--color",
            "1,0,0",
            "--flat",
            "--out",
            s(&movie),
        ],
    );
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(movie.exists(), "{out}");
    // The frames stay beside the movie, in the folder of its name: exactly one revolution.
    assert_eq!(
        names(&dir.join("spin")),
        frame_names(&(0..8).collect::<Vec<_>>(), "png")
    );
    let frames: Vec<RgbImage> = (0..8)
        .map(|f| read(&dir.join(&format!("spin/frame_{f:04}.png"))))
        .collect();
    for (i, a) in frames.iter().enumerate() {
        // Framing: the model is well inside the picture and fills a good part of it.
        let (x0, y0, x1, y1) = red_box(a).unwrap_or_else(|| panic!("frame {i}: no model"));
        assert!(
            x0 > 0 && y0 > 0 && x1 < 159 && y1 < 89,
            "frame {i} touches an edge"
        );
        let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
        assert!(
            h >= 45 || w >= 80,
            "frame {i}: the model is only {w}x{h} of 160x90"
        );
        for (j, b) in frames.iter().enumerate().skip(i + 1) {
            assert_ne!(a, b, "frames {i} and {j} are the same picture");
        }
    }
}

#[test]
fn the_saved_scene_renders_the_same_pixels() {
    let dir = TempDir::new("turntable-scene");
    std::fs::create_dir_all(dir.join("models")).unwrap();
    let model = dir.write("models/tetra.obj", MODEL);
    let scene = dir.join("tt.toml");
    let common = ["--frames", "6", "--resolution", "64x36", "--samples", "1"];
    let mut args = vec![s(&model)];
    args.extend(common);
    args.extend(["--elevation", "35", "--background", "#336699"]);
    let mut saved = args.clone();
    saved.extend(["--save-scene", s(&scene)]);
    let (code, out, err) = go("turntable", &saved);
    assert_eq!(code, 0, "{out}\n{err}");
    let text = std::fs::read_to_string(&scene).unwrap();
    // The mesh is named relative to the scene file, so the pair can be moved together.
    assert!(text.contains("path = \"models/tetra.obj\""), "{text}");
    let (code, out, err) = go("check", &[s(&scene)]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("0-5 (6 frames"), "{out}");

    let direct = dir.join("direct");
    let mut run = args.clone();
    run.extend(["--out", s(&direct)]);
    let (code, out, err) = go("turntable", &run);
    assert_eq!(code, 0, "{out}\n{err}");
    let via = dir.join("via");
    let (code, out, err) = go("render", &[s(&scene), "--out", s(&via)]);
    assert_eq!(code, 0, "{out}\n{err}");
    for f in 0..6 {
        let name = format!("frame_{f:04}.png");
        let name = name.as_str();
        assert_eq!(read(&direct.join(name)), read(&via.join(name)), "frame {f}");
    }
}

#[test]
fn bad_input_is_a_usage_error_and_writes_nothing() {
    let dir = TempDir::new("turntable-bad");
    let model = dir.write("tetra.obj", MODEL);
    let flat = dir.write("flat.obj", "v 0 0 0\nv 0 1 0\nv 0 2 0\nf 1 2 3\n");
    let out = dir.join("out");
    let m = s(&model);
    for (args, expect) in [
        (vec![s(&dir.join("missing.obj"))], "missing.obj"),
        (vec![m, "--elevation", "95"], "elevation"),
        (vec![m, "--frames", "1"], "at least 2 frames"),
        (vec![m, "--color", "red"], "--color"),
        (vec![m, "--background", "1,2"], "--background"),
        (vec![m, "--resolution", "0x10"], "resolution"),
        (vec![m, "--save-scene", "scene.txt"], ".toml"),
        (vec![m, "--out", "x.mkv"], "neither a movie"),
        (vec![s(&flat)], "zero area"),
    ] {
        let mut all = args.clone();
        all.extend(["--samples", "1"]);
        if !args.contains(&"--resolution") {
            all.extend(["--resolution", "32x18"]);
        }
        if !args.contains(&"--out") {
            all.extend(["--out", s(&out)]);
        }
        let (code, stdout, err) = go_in(Some(dir.path()), "turntable", &all);
        assert_eq!(code, 2, "{args:?}: {stdout}\n{err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}
