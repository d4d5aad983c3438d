//! `inbetween plot` run as a user runs it: an SVG of the nlerp and slerp pointers of
//! scenes/lerp_vs_slerp_speed.toml, and usage errors (exit 2) for an unknown object and a PNG.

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
fn unknown_objects_and_png_are_usage_errors() {
    let dir = TempDir::new("plot-errors");
    let scene = speed_scene();
    let out = dir.join("c.svg");
    let (code, _, err) = go("plot", &[s(&scene), "--object", "slerpp", "--out", s(&out)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("did you mean \"slerp\""), "{err}");
    let png = dir.join("x.png");
    let (code, _, err) = go("plot", &[s(&scene), "--object", "slerp", "--out", s(&png)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("only .svg"), "{err}");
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
