//! `inbetween plot` run as a user runs it: an SVG and a PNG of the nlerp and slerp pointers of
//! scenes/lerp_vs_slerp_speed.toml, and usage errors (exit 2) for an unknown object, another
//! format and a bad size.

mod common;
use common::*;

fn speed_scene() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lerp_vs_slerp_speed.toml")
}

#[test]
fn plots_nlerp_against_slerp_as_svg() {
    let dir = TempDir::new("plot");
    let out = dir.join("curves.svg");
    let scene = speed_scene();
    let (code, stdout, err) = go(
        "plot",
        &[
            s(&scene),
            "--object",
            "nlerp",
            "--object",
            "slerp",
            "--out",
            s(&out),
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("2 objects, 84 frames"), "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.trim_start().starts_with("<svg"));
    assert!(text.trim_end().ends_with("</svg>"));
    assert!(text.lines().any(|l| l.trim() == "nlerp") && text.lines().any(|l| l.trim() == "slerp"));
    // Only the SVG is left in the folder (no temporary file).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    let (code, _, err) = go(
        "plot --frames 0-40:4",
        &[
            s(&scene),
            "--object",
            "slerp",
            "--out",
            s(&dir.join("few.svg")),
        ],
    );
    assert_eq!(code, 0, "{err}");
}

#[test]
fn plots_nlerp_against_slerp_as_png() {
    let dir = TempDir::new("plot-png");
    let out = dir.join("curves.png");
    let scene = speed_scene();
    let args = |out: &std::path::Path| {
        vec![
            s(&scene).to_owned(),
            "--object".into(),
            "nlerp".into(),
            "--object".into(),
            "slerp".into(),
            "--out".into(),
            s(out).to_owned(),
        ]
    };
    let a = args(&out);
    let (code, stdout, err) = go("plot", &a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("2 objects, 84 frames"), "{stdout}");
    let image = image::open(&out).unwrap().into_rgb8();
    // The default size.
    assert_eq!(image.dimensions(), (960, 720));
    // The curves in their legend colours (plotters' palette, as the SVG writes them), many
    // other colours (antialiased text and lines), a white background.
    let count = |rgb: [u8; 3]| image.pixels().filter(|p| p.0 == rgb).count();
    assert!(count([0xE6, 0x19, 0x4B]) > 500, "nlerp's red");
    assert!(count([0x3C, 0xB4, 0x4B]) > 500, "slerp's green");
    assert!(count([255, 255, 255]) > 960 * 720 / 2);
    let distinct: std::collections::BTreeSet<[u8; 3]> = image.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 100, "{} colours", distinct.len());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    // A requested size; the same curves give the same bytes.
    let small = dir.join("small.png");
    let mut b = args(&small);
    b.extend(["--size".into(), "480x360".into()]);
    let b: Vec<&str> = b.iter().map(String::as_str).collect();
    let (code, _, err) = go("plot", &b);
    assert_eq!(code, 0, "{err}");
    assert_eq!(image::image_dimensions(&small).unwrap(), (480, 360));
    let bytes = std::fs::read(&small).unwrap();
    assert_eq!(go("plot", &b).0, 0);
    assert_eq!(std::fs::read(&small).unwrap(), bytes);
}

#[test]
fn unknown_objects_and_other_formats_are_usage_errors() {
    let dir = TempDir::new("plot-errors");
    let scene = speed_scene();
    let out = dir.join("c.svg");
    let (code, _, err) = go("plot", &[s(&scene), "--object", "slerpp", "--out", s(&out)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("did you mean \"slerp\""), "{err}");
    let jpg = dir.join("x.jpg");
    let (code, _, err) = go("plot", &[s(&scene), "--object", "slerp", "--out", s(&jpg)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(".svg or .png"), "{err}");
    for size in ["10x10", "960", "99999x720"] {
        let png = dir.join("x.png");
        let more = [
            s(&scene),
            "--object",
            "slerp",
            "--out",
            s(&png),
            "--size",
            size,
        ];
        let (code, _, err) = go("plot", &more);
        assert_eq!(code, 2, "{size}: {err}");
    }
    // No --object at all: clap's usage error.
    let (code, _, _) = go("plot", &[s(&scene), "--out", s(&out)]);
    assert_eq!(code, 2);
    // A folder that does not exist: the write fails.
    let (code, _, err) = go(
        "plot",
        &[
            s(&scene),
            "--object",
            "slerp",
            "--out",
            s(&dir.join("no/c.svg")),
        ],
    );
    assert_eq!(code, 1, "{err}");
    assert!(names(dir.path()).is_empty());
}
