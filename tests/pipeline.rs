//! One frame, one way: `render` and `golden check` make the same file for the same frame and
//! settings (they call the same pipeline function), and `render --aov` writes the debug layers
//! for any scene file, into the EXR and as pictures beside the PNG.

mod common;

use std::path::Path;

use common::{TempDir, go, s};
use inbetween::output::image::{read_exr, read_png, read_png_metadata};

fn scene(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

/// For scenes with captions, a Julia set and a moving camera: the golden check's new frame and
/// `render`'s frame are the same bytes (pixels and metadata, the scene named the same way).
#[test]
fn render_and_golden_check_write_the_same_file() {
    for (name, frame) in [
        ("clock.toml", 17u64),
        ("julia_morph.toml", 5),
        ("lecture.toml", 30),
    ] {
        let dir = TempDir::new("pipeline");
        let scene = scene(name);
        let manifest = dir.write(
            "manifest.toml",
            &format!(
                "[[test]]\nname = \"t\"\nscene = \"{}\"\nframes = \"{frame}\"\nresolution = [96, 54]\nsamples = 2\n",
                s(&scene)
            ),
        );
        // No golden yet: the check fails (exit 1) but writes its new render.
        let report = dir.join("report");
        let (code, out, err) = go(
            "golden check --manifest",
            &[s(&manifest), "--report", s(&report)],
        );
        assert_eq!(code, 1, "{name}: {out}{err}");
        let checked = report.join(format!("t/frame_{frame:04}.new.png"));
        let rendered_dir = dir.join("render");
        let (code, out, err) = go(
            "render",
            &[
                s(&scene),
                "--frames",
                &frame.to_string(),
                "--resolution",
                "96x54",
                "--samples",
                "2",
                "--out",
                s(&rendered_dir),
            ],
        );
        assert_eq!(code, 0, "{name}: {out}{err}");
        let rendered = rendered_dir.join(format!("frame_{frame:04}.png"));
        let a = std::fs::read(&checked).unwrap();
        let b = std::fs::read(&rendered).unwrap();
        assert!(
            a == b,
            "{name}: {} and {} differ",
            checked.display(),
            rendered.display()
        );
        // Not two empty pictures: the frame shows something.
        let film = read_png(&rendered).unwrap();
        let first = film.pixels()[0];
        assert!(film.pixels().iter().any(|p| *p != first), "{name}");
    }
}

/// `render` of frame 12 of `slerp_vs_euler_vs_matrix.toml` at 64x36, 1 spp, into `out`, with
/// `more` flags.
fn render_frame_12(out: &Path, more: &[&str]) -> (i32, String, String) {
    let scene = scene("slerp_vs_euler_vs_matrix.toml");
    let mut args = vec![
        s(&scene),
        "--frames",
        "12",
        "--resolution",
        "64x36",
        "--samples",
        "1",
        "--out",
        s(out),
    ];
    args.extend_from_slice(more);
    go("render", &args)
}

/// Every debug layer, in the EXR too.
const ALL_AOVS: [&str; 4] = [
    "--format",
    "png,exr",
    "--aov",
    "normal,depth,albedo,object,cost",
];

#[test]
fn render_aov_writes_exr_layers_and_pictures_for_a_scene_file() {
    let dir = TempDir::new("aov");
    let (code, out, err) = render_frame_12(dir.path(), &ALL_AOVS);
    assert_eq!(code, 0, "{out}{err}");
    let exr = read_exr(&dir.join("frame_0012.exr")).unwrap();
    let mut layers: Vec<&str> = exr.layers().iter().map(|l| l.name.as_str()).collect();
    layers.sort_unstable();
    assert_eq!(layers, ["albedo", "cost", "depth", "normal", "object"]);
    // Normals of a hit are unit vectors; somewhere something is hit.
    let normal = exr.layer("normal").unwrap();
    let hit = (0..64 * 36).any(|i| {
        let n = normal.pixel(i);
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        (len - 1.0).abs() < 0.02
    });
    assert!(hit, "no unit normal in the normal layer");
    let png = dir.join("frame_0012.png");
    for name in ["normal", "depth", "albedo", "object", "cost"] {
        let p = dir.join(&format!("frame_0012.{name}.png"));
        let picture = read_png(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!((picture.width(), picture.height()), (64, 36), "{name}");
        // The pictures carry the frame's provenance too.
        assert_eq!(
            read_png_metadata(&p).unwrap().get("inbetween:frame"),
            Some("12"),
            "{name}"
        );
    }
    assert!(out.contains("frame_0012.cost.png"), "{out}");
    // The colour itself is the same as without AOVs.
    let plain = TempDir::new("aov-plain");
    let (code, out, err) = render_frame_12(plain.path(), &[]);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(
        read_png(&png).unwrap().pixels(),
        read_png(&plain.join("frame_0012.png")).unwrap().pixels()
    );
    // Resuming counts the pictures as the frame's files: delete one and the frame renders again.
    std::fs::remove_file(dir.join("frame_0012.depth.png")).unwrap();
    let mut resume = ALL_AOVS.to_vec();
    resume.push("--skip-existing");
    let (code, out, err) = render_frame_12(dir.path(), &resume);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("1 frames rendered, 0 skipped"), "{out}");
    assert!(dir.join("frame_0012.depth.png").is_file());
}

#[test]
fn a_bad_aov_or_setting_names_its_flag() {
    for (args, needle) in [
        (vec!["--aov", "colour"], "unknown AOV \"colour\""),
        (vec!["--samples", "0"], "--samples"),
        (vec!["--samples", "70000"], "--samples"),
        (vec!["--resolution", "0x10"], "--resolution"),
        (vec!["--resolution", "64"], "WIDTHxHEIGHT"),
        (vec!["--threads", "0"], "--threads"),
        (vec!["--format", "jpg"], "unknown format \"jpg\""),
    ] {
        let dir = TempDir::new("flags");
        let mut all = vec!["--frames", "0", "--out", s(dir.path())];
        all.extend(args.iter().copied());
        let (code, out, err) = go("render", &all);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "{args:?}"
        );
    }
}
