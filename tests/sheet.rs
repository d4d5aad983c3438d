//! `inbetween sheet` run as a user runs it: ten frames of scenes/clock.toml on a 4x3 grid,
//! tiles that are the frames, labels from the frames' metadata, EXR frames, and the usage
//! errors (exit 2) that write nothing.

use std::path::{Path, PathBuf};

use image::RgbImage;

mod common;
use common::*;

const GAP: u32 = 4;
const BACKGROUND: [u8; 3] = [32, 32, 32];

fn clock() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/clock.toml")
}

/// Renders frames 0-9 of the clock at 64x36 into `dir/frames/` in `formats`; their paths in
/// frame order, per format.
fn render_frames(dir: &TempDir, formats: &str) -> Vec<PathBuf> {
    let out = dir.join("frames");
    std::fs::create_dir_all(&out).unwrap();
    let (code, _, err) = go(
        "render --frames 0-9 --resolution 64x36 --samples 1 --format",
        &[
            formats,
            s(&clock()),
            "--out",
            &format!("{}/", out.display()),
        ],
    );
    assert_eq!(code, 0, "{err}");
    let mut paths: Vec<PathBuf> = names(&out).into_iter().map(|n| out.join(n)).collect();
    paths.sort();
    paths
}

fn sheet(frames: &[PathBuf], out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args: Vec<&str> = frames.iter().map(|p| s(p)).collect();
    args.extend(["--out", s(out)]);
    args.extend(extra);
    go("sheet", &args)
}

fn read_rgb(path: &Path) -> RgbImage {
    image::open(path).unwrap().into_rgb8()
}

/// The mean absolute difference of tile `i` of `sheet` (64x36 tiles on `columns` columns)
/// against `frame`, over the pixels `keep` selects.
fn tile_difference(
    sheet: &RgbImage,
    i: u32,
    columns: u32,
    frame: &RgbImage,
    keep: impl Fn(u32, u32) -> bool,
) -> f64 {
    let (ox, oy) = (
        GAP + (i % columns) * (64 + GAP),
        GAP + (i / columns) * (36 + GAP),
    );
    let (mut sum, mut n) = (0.0, 0.0);
    for y in 0..36 {
        for x in 0..64 {
            if keep(x, y) {
                let a = sheet.get_pixel(ox + x, oy + y);
                let b = frame.get_pixel(x, y);
                for c in 0..3 {
                    sum += (f64::from(a[c]) - f64::from(b[c])).abs();
                    n += 1.0;
                }
            }
        }
    }
    sum / n
}

/// Whether the label may have drawn at `(x, y)` of a 64x36 tile (its bottom-left quarter).
fn in_label(x: u32, y: u32) -> bool {
    x < 40 && y >= 18
}

#[test]
fn ten_frames_make_a_four_by_three_sheet_of_labelled_tiles() {
    let dir = TempDir::new("sheet");
    let frames = render_frames(&dir, "png");
    assert_eq!(frames.len(), 10);
    let out = dir.join("sheet.png");
    let (code, stdout, err) = sheet(&frames, &out, &["--columns", "4", "--width", "64"]);
    assert_eq!(code, 0, "{err}");
    let (w, h) = (4 * 64 + 5 * GAP, 3 * 36 + 4 * GAP);
    assert!(
        stdout.contains(&format!(
            "wrote {} (10 frames, 4x3, {w}x{h})",
            out.display()
        )),
        "{stdout}"
    );
    let labelled = read_rgb(&out);
    assert_eq!(labelled.dimensions(), (w, h));
    let plain_out = dir.join("plain.png");
    let (code, _, err) = sheet(
        &frames,
        &plain_out,
        &["--columns", "4", "--width", "64", "--label", "none"],
    );
    assert_eq!(code, 0, "{err}");
    let plain = read_rgb(&plain_out);

    for (i, path) in frames.iter().enumerate() {
        let frame = read_rgb(path);
        let i = i as u32;
        // Unlabelled, a tile is its frame exactly (same size: copied, not resampled).
        assert_eq!(
            tile_difference(&plain, i, 4, &frame, |_, _| true),
            0.0,
            "{i}"
        );
        // Labelled, it is the frame away from the label, and differs from it at the label.
        let away = tile_difference(&labelled, i, 4, &frame, |x, y| !in_label(x, y));
        assert!(away < 0.5, "tile {i}: {away}");
        let at = tile_difference(&labelled, i, 4, &frame, in_label);
        assert!(at > 2.0, "tile {i}: the label changed too little ({at})");
    }
    // The clock moves: neighbouring tiles differ.
    let f0 = read_rgb(&frames[0]);
    assert!(tile_difference(&plain, 9, 4, &f0, |_, _| true) > 0.1);
    // Cells 11 and 12 are background, and so are the gaps.
    for i in [10, 11] {
        let (ox, oy) = (GAP + (i % 4) * (64 + GAP), GAP + (i / 4) * (36 + GAP));
        for y in 0..36 {
            for x in 0..64 {
                assert_eq!(labelled.get_pixel(ox + x, oy + y).0, BACKGROUND);
            }
        }
    }
    for y in 0..h {
        assert_eq!(labelled.get_pixel(GAP + 64 + 1, y).0, BACKGROUND);
    }
    // Only the two sheets were written next to the frames (no temporary files).
    let listing = names(dir.path());
    assert_eq!(
        listing.into_iter().collect::<Vec<_>>(),
        ["frames", "plain.png", "sheet.png"]
    );
}

#[test]
fn labels_come_from_the_frames_metadata_and_defaults_fit_the_frames() {
    let dir = TempDir::new("sheet-labels");
    let frames = render_frames(&dir, "png");
    // A frame renamed without digits keeps its number: the metadata says 3.
    let renamed = dir.join("renamed.png");
    std::fs::copy(&frames[3], &renamed).unwrap();
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    assert_eq!(sheet(std::slice::from_ref(&renamed), &a, &[]).0, 0);
    assert_eq!(sheet(&[frames[3].clone()], &b, &[]).0, 0);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // --label file draws the name instead.
    let c = dir.join("c.png");
    assert_eq!(sheet(&[renamed], &c, &["--label", "file"]).0, 0);
    assert_ne!(read_rgb(&a), read_rgb(&c));

    // Defaults: 10 frames on ceil(sqrt(10)) = 4 columns, tiles the frames' own 64 pixels,
    // and a title band above them.
    let d = dir.join("d.png");
    let (code, stdout, err) = sheet(&frames, &d, &["--title", "clock.toml", "--gap", "2"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("(10 frames, 4x3, "), "{stdout}");
    let (w, h) = read_rgb(&d).dimensions();
    assert_eq!(w, 4 * 64 + 5 * 2);
    assert!(h > 3 * 36 + 4 * 2, "the title band: {h}");
    // The same inputs give the same bytes.
    let e = dir.join("e.png");
    assert_eq!(
        sheet(&frames, &e, &["--title", "clock.toml", "--gap", "2"]).0,
        0
    );
    assert_eq!(std::fs::read(&d).unwrap(), std::fs::read(&e).unwrap());
    // Halving the tiles (an area-filtered reduction) halves the sheet, and a background.
    let f = dir.join("f.png");
    let (code, stdout, err) = sheet(
        &frames,
        &f,
        &["--width", "32", "--columns", "5", "--background", "#ff0000"],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains(&format!("5x2, {}x{}", 5 * 32 + 6 * GAP, 2 * 18 + 3 * GAP)),
        "{stdout}"
    );
    assert_eq!(read_rgb(&f).get_pixel(0, 0).0, [255, 0, 0]);
}

#[test]
fn exr_frames_look_like_their_pngs() {
    let dir = TempDir::new("sheet-exr");
    let all = render_frames(&dir, "png,exr");
    let pick = |ext: &str| -> Vec<PathBuf> {
        let v: Vec<PathBuf> = all
            .iter()
            .filter(|p| p.extension().unwrap() == ext)
            .cloned()
            .collect();
        assert_eq!(v.len(), 10);
        v
    };
    let (png, exr) = (dir.join("png.png"), dir.join("exr.png"));
    assert_eq!(sheet(&pick("png"), &png, &["--label", "none"]).0, 0);
    let (code, _, err) = sheet(&pick("exr"), &exr, &["--label", "none"]);
    assert_eq!(code, 0, "{err}");
    let (a, b) = (read_rgb(&png), read_rgb(&exr));
    assert_eq!(a.dimensions(), b.dimensions());
    let max = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap();
    assert!(max <= 2, "{max}");
}

#[test]
fn bad_input_is_a_usage_error_that_writes_nothing() {
    let dir = TempDir::new("sheet-errors");
    let frames = render_frames(&dir, "png");
    let out = dir.join("sheet.png");
    // No frames at all: clap's usage error.
    let (code, _, _) = go("sheet --out", &[s(&out)]);
    assert_eq!(code, 2);
    // A missing file, named.
    let missing = dir.join("frames/frame_0099.png");
    let (code, _, err) = sheet(&[frames[0].clone(), missing.clone()], &out, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(s(&missing)), "{err}");
    // A corrupt file, named.
    let corrupt = dir.write("corrupt.png", "not a png");
    let (code, _, err) = sheet(std::slice::from_ref(&corrupt), &out, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(s(&corrupt)), "{err}");
    // Not a PNG or EXR, by its name; a sheet that is not .png.
    let text = dir.write("notes.txt", "x");
    let (code, _, err) = sheet(&[frames[0].clone(), text.clone()], &out, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("notes.txt") && err.contains("PNG or EXR"),
        "{err}"
    );
    let (code, _, err) = sheet(&frames, &dir.join("sheet.jpg"), &[]);
    assert_eq!(code, 2, "{err}");
    // Options out of range.
    for bad in [
        &["--columns", "0"][..],
        &["--width", "0"],
        &["--width", "20000"],
        &["--background", "blue"],
        &["--label", "time"],
    ] {
        let (code, _, err) = sheet(&frames, &out, bad);
        assert_eq!(code, 2, "{bad:?}: {err}");
    }
    // A sheet too large to write.
    let (code, _, err) = sheet(&frames, &out, &["--width", "16000", "--columns", "10"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("at most 16384"), "{err}");
    assert!(!out.exists());
    assert!(!dir.join("sheet.jpg").exists());
    // A folder that does not exist: the write fails (exit 1).
    let (code, _, err) = sheet(&frames, &dir.join("no/sheet.png"), &[]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(
        names(dir.path()).into_iter().collect::<Vec<_>>(),
        ["corrupt.png", "frames", "notes.txt"]
    );
}

/// `render --sheet` lays out the frames it rendered, the same sheet as `inbetween sheet` of
/// those files; with `--shard`, EXR only, or another extension it is refused before any work.
#[test]
fn render_makes_the_sheet_of_its_frames() {
    let dir = TempDir::new("render-sheet");
    let frames = dir.join("f");
    let by_render = dir.join("by-render.png");
    let (code, out, err) = go(
        "render --frames 0-5 --resolution 64x36 --samples 1",
        &[
            s(&clock()),
            "--out",
            &format!("{}/", frames.display()),
            "--sheet",
            s(&by_render),
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("(6 frames, 3x2, 208x84)"), "{out}");
    let pngs: Vec<PathBuf> = (0..6)
        .map(|f| frames.join(format!("frame_{f:04}.png")))
        .collect();
    let by_sheet = dir.join("by-sheet.png");
    let (code, _, err) = sheet(&pngs, &by_sheet, &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(read_rgb(&by_render), read_rgb(&by_sheet));

    let not_written = dir.join("nothing");
    let scene = clock();
    for extra in [
        vec!["--sheet", "s.jpg"],
        vec!["--sheet", "s.png", "--shard", "0/2"],
        vec!["--sheet", "s.png", "--format", "exr"],
    ] {
        let mut args = vec![s(&scene), "--out"];
        let folder = format!("{}/", not_written.display());
        args.push(&folder);
        args.extend(extra.iter().copied());
        let (code, _, err) = go("render --frames 0-1 --resolution 32x18 --samples 1", &args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains("--sheet"), "{extra:?}: {err}");
        assert!(!not_written.exists(), "{extra:?}");
    }
}
