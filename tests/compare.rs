//! `inbetween compare`, run as a user runs it: verdicts, exit codes, messages, JSON, diffs,
//! folders and frame patterns, and the cases where `idiff` is wrong (NaNs pass there).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec4;
use inbetween::golden::load_image;
use inbetween::output::image::{
    ExrOptions, ExrPrecision, PngDepth, PngOptions, srgb_decode, write_exr, write_png,
};
use inbetween::render::film::Film;

/// A fresh folder, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Scratch {
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "inbetween-compare-{}-{tag}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn dir(&self, name: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::create_dir_all(&p).unwrap();
        p
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run(args: &[&dyn AsRef<std::ffi::OsStr>]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .arg("compare")
        .args(args.iter().map(|a| a.as_ref()))
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A film whose PNG holds exactly `code(x, y)` in every colour channel (8-bit).
fn png_codes(path: &Path, width: u32, height: u32, code: impl Fn(u32, u32) -> u8) {
    let pixels = (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .map(|(x, y)| {
            let v = srgb_decode(f32::from(code(x, y)) / 255.0);
            Vec4::new(v, v, v, 1.0)
        })
        .collect();
    let film = Film::from_pixels(width, height, pixels).unwrap();
    write_png(&film, path, &PngOptions::default()).unwrap();
}

fn gradient(x: u32, y: u32) -> u8 {
    ((x * 7 + y * 3) % 200 + 20) as u8
}

/// An EXR of float RGBA, with `value(x, y)` in every colour channel; written by the exr crate,
/// which (unlike the crate's writer) takes NaN and infinity.
fn exr_values(
    path: &Path,
    width: usize,
    height: usize,
    value: impl Fn(usize, usize) -> f32 + Sync,
) {
    exr::prelude::write_rgba_file(path, width, height, |x, y| {
        let v = value(x, y);
        (v, v, v, 1.0f32)
    })
    .unwrap();
}

#[test]
fn identical_files_pass_with_infinite_psnr() {
    let s = Scratch::new("identical");
    let (g, a) = (s.join("g.png"), s.join("a.png"));
    png_codes(&g, 16, 8, gradient);
    png_codes(&a, 16, 8, gradient);
    let (code, out, err) = run(&[&g, &a]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains(": PASS"), "{out}");
    assert!(out.contains("PSNR inf"), "{out}");
    assert!(out.contains("mean error  0 "), "{out}");
    assert!(out.contains("max error   0\n"), "{out}");
}

#[test]
fn two_codes_off_fails_by_default_and_passes_with_failpercent() {
    let s = Scratch::new("two-codes");
    let (g, a) = (s.join("g.png"), s.join("a.png"));
    png_codes(&g, 64, 64, gradient);
    png_codes(&a, 64, 64, |x, y| {
        gradient(x, y) + 2 * u8::from((x, y) == (5, 9))
    });
    let (code, out, err) = run(&[&g, &a]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains(": FAILURE"), "{out}");
    assert!(
        out.contains("at (5, 9) channel R"),
        "the first channel of the worst pixel: {out}"
    );
    assert!(err.contains("FAILURE"), "{err}");
    // One pixel of 4096 is 0.0244 %.
    let (code, out, err) = run(&[&g, &a, &"--failpercent", &"0.05"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains(": WARNING"), "{out}");
    // One code off passes outright at the default threshold.
    let b = s.join("b.png");
    png_codes(&b, 64, 64, |x, y| {
        gradient(x, y) + u8::from((x, y) == (5, 9))
    });
    let (code, out, _) = run(&[&g, &b]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains(": PASS"), "{out}");
}

#[test]
fn hardfail_catches_one_big_pixel_that_failpercent_allows() {
    let s = Scratch::new("hardfail");
    let (g, a) = (s.join("g.png"), s.join("a.png"));
    png_codes(&g, 32, 32, gradient);
    png_codes(&a, 32, 32, |x, y| {
        if (x, y) == (1, 2) {
            255
        } else {
            gradient(x, y)
        }
    });
    let (code, out, _) = run(&[&g, &a, &"--failpercent", &"10"]);
    assert_eq!(code, 0, "{out}");
    let (code, out, _) = run(&[&g, &a, &"--failpercent", &"10", &"--hardfail", &"0.5"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("--hardfail 0.5"), "{out}");
}

#[test]
fn one_nan_pixel_in_an_otherwise_identical_exr_fails() {
    let s = Scratch::new("nan");
    let (g, a) = (s.join("g.exr"), s.join("a.exr"));
    let value = |x: usize, y: usize| (x + y) as f32 * 0.01;
    exr_values(&g, 16, 16, value);
    exr_values(&a, 16, 16, |x, y| {
        if (x, y) == (4, 7) {
            f32::NAN
        } else {
            value(x, y)
        }
    });
    // Even with thresholds that would let anything through.
    let (code, out, _) = run(&[&g, &a, &"--fail", &"1000", &"--failpercent", &"100"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("(4, 7)") && out.contains("NaN"), "{out}");
    assert!(out.contains("non-finite  1 pixel"), "{out}");
}

#[test]
fn an_all_nan_image_and_an_infinity_fail() {
    let s = Scratch::new("all-nan");
    let (g, nan, inf) = (s.join("g.exr"), s.join("nan.exr"), s.join("inf.exr"));
    exr_values(&g, 8, 8, |_, _| 0.5);
    exr_values(&nan, 8, 8, |_, _| f32::NAN);
    exr_values(&inf, 8, 8, |x, _| if x == 3 { f32::INFINITY } else { 0.5 });
    let (code, out, _) = run(&[&g, &nan]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("64 pixels with NaN"), "{out}");
    let (code, out, _) = run(&[&nan, &nan]);
    assert_eq!(code, 1, "idiff passes this: {out}");
    let (code, out, _) = run(&[&g, &inf]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("inf"), "{out}");
}

#[test]
fn warnings_without_failures_exit_zero() {
    let s = Scratch::new("warn");
    let (g, a) = (s.join("g.png"), s.join("a.png"));
    png_codes(&g, 8, 8, gradient);
    png_codes(&a, 8, 8, |x, y| gradient(x, y) + u8::from(x == 0));
    let (code, out, err) = run(&[&g, &a, &"--warn", &"0.002", &"--json"]);
    assert_eq!(code, 0, "{out}{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["verdict"], "WARNING");
    assert_eq!(report["images"][0]["verdict"], "WARNING");
    assert_eq!(report["images"][0]["warn_pixels"], 8);
    assert_eq!(report["images"][0]["fail_pixels"], 0);
}

#[test]
fn size_and_channel_mismatches_fail_with_their_own_message() {
    let s = Scratch::new("mismatch");
    let (g, a) = (s.join("g.png"), s.join("a.png"));
    png_codes(&g, 64, 64, gradient);
    png_codes(&a, 64, 32, gradient);
    let (code, out, _) = run(&[&g, &a]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("size mismatch"), "{out}");
    assert!(out.contains("64x64") && out.contains("64x32"), "{out}");

    let rgba = s.join("rgba.png");
    let film = Film::from_pixels(64, 64, vec![Vec4::new(0.5, 0.5, 0.5, 1.0); 64 * 64]).unwrap();
    let options = PngOptions {
        alpha: true,
        ..PngOptions::default()
    };
    write_png(&film, &rgba, &options).unwrap();
    let (code, out, _) = run(&[&g, &rgba]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("channel mismatch"), "{out}");
    assert!(out.contains("(RGB)") && out.contains("(RGBA)"), "{out}");
}

#[test]
fn sixteen_bit_pngs_compare_their_codes() {
    let s = Scratch::new("sixteen");
    let (g, a) = (s.join("g.png"), s.join("a.png"));
    let options = PngOptions {
        bit_depth: PngDepth::Sixteen,
        ..PngOptions::default()
    };
    let film = |v: f32| Film::from_pixels(4, 4, vec![Vec4::new(v, v, v, 1.0); 16]).unwrap();
    write_png(&film(0.2), &g, &options).unwrap();
    write_png(&film(0.2001), &a, &options).unwrap();
    let (code, out, _) = run(&[&g, &a, &"--json"]);
    assert_eq!(code, 0, "{out}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let max = report["images"][0]["max_error"].as_f64().unwrap();
    // A few 16-bit codes apart, not zero.
    assert!(max > 0.5 / 65535.0 && max < 0.001, "{max}");
}

#[test]
fn json_has_the_fields() {
    let s = Scratch::new("json");
    let (g, a) = (s.join("g.exr"), s.join("a.exr"));
    exr_values(&g, 4, 2, |_, _| 0.25);
    exr_values(&a, 4, 2, |x, y| if (x, y) == (3, 1) { 0.75 } else { 0.25 });
    let (code, out, err) = run(&[&g, &a, &"--json"]);
    assert_eq!(code, 1, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["verdict"], "FAILURE");
    assert_eq!(report["thresholds"]["fail"], 0.004);
    assert_eq!(report["thresholds"]["hardfail"], "inf");
    let row = &report["images"][0];
    assert_eq!(row["verdict"], "FAILURE");
    assert_eq!(
        (row["width"].clone(), row["height"].clone()),
        (4.into(), 2.into())
    );
    assert_eq!(row["channels"], 4);
    assert_eq!(row["max_error"], 0.5);
    assert_eq!(row["max_at"]["x"], 3);
    assert_eq!(row["max_at"]["y"], 1);
    assert_eq!(row["max_at"]["channel"], "R");
    assert_eq!(row["golden_value"], 0.25);
    assert_eq!(row["actual_value"], 0.75);
    // 3 of 32 values differ by 0.5.
    assert!((row["mean_error"].as_f64().unwrap() - 1.5 / 32.0).abs() < 1e-12);
    let rms = (0.75f64 / 32.0).sqrt();
    assert!((row["rms"].as_f64().unwrap() - rms).abs() < 1e-12);
    let psnr = -20.0 * rms.log10();
    assert!((row["psnr"].as_f64().unwrap() - psnr).abs() < 1e-9);
    assert_eq!(row["fail_pixels"], 1);
    assert_eq!(row["fail_percent"], 12.5);
    assert_eq!(row["warn_pixels"], 1);
    assert_eq!(row["non_finite"], 0);
    assert!(row["reason"].as_str().unwrap().contains("--fail 0.004"));
    assert!(row["diff"].is_null());
    // Identical: PSNR "inf", no reason.
    let (code, out, _) = run(&[&g, &g, &"--json"]);
    assert_eq!(code, 0);
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["images"][0]["psnr"], "inf");
    assert!(report["images"][0]["reason"].is_null());
    assert!(report["images"][0]["max_at"].is_null());
}

#[test]
fn diff_writes_the_scaled_difference() {
    let s = Scratch::new("diff");
    let (g, a, d) = (s.join("g.png"), s.join("a.png"), s.join("d.png"));
    png_codes(&g, 20, 10, gradient);
    png_codes(&a, 20, 10, |x, y| {
        gradient(x, y).saturating_sub((x % 3) as u8)
    });
    let (code, out, _) = run(&[&g, &a, &"--diff", &d]);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains(&format!("diff        {}", d.display())),
        "{out}"
    );
    let diff = load_image(&d).unwrap();
    assert_eq!((diff.width(), diff.height(), diff.channels()), (20, 10, 3));
    for y in 0..10 {
        for x in 0..20 {
            let want = (16.0
                * f32::from(gradient(x, y) - gradient(x, y).saturating_sub((x % 3) as u8))
                / 255.0)
                .min(1.0);
            for c in 0..3 {
                let got = diff.value(x, y, c);
                assert!(
                    (got - want).abs() <= 0.5 / 255.0 + 1e-6,
                    "({x}, {y}): {got} vs {want}"
                );
            }
        }
    }
    // A heat map: black where equal, red or brighter where failing.
    let h = s.join("h.png");
    let (code, _, _) = run(&[&g, &a, &"--diff", &h, &"--heatmap"]);
    assert_eq!(code, 1);
    let heat = load_image(&h).unwrap();
    assert_eq!(heat.value(0, 0, 0), 0.0);
    assert_eq!(heat.value(0, 0, 2), 0.0);
    // One code off (x = 1) is just under --fail: blue; two codes (x = 2) are about red.
    assert_eq!(heat.value(1, 0, 0), 0.0);
    assert!(heat.value(1, 0, 2) > 0.95);
    assert!(heat.value(2, 0, 0) > 0.95 && heat.value(2, 0, 2) < 0.05);
    // --heatmap without --diff, and a --diff that is no PNG, are usage errors.
    assert_eq!(run(&[&g, &a, &"--heatmap"]).0, 2);
    assert_eq!(run(&[&g, &a, &"--diff", &s.join("d.exr")]).0, 2);
}

#[test]
fn a_corrupt_file_is_exit_2_and_bad_options_too() {
    let s = Scratch::new("corrupt");
    let (g, a) = (s.join("g.png"), s.join("a.png"));
    png_codes(&g, 8, 8, gradient);
    let bytes = std::fs::read(&g).unwrap();
    std::fs::write(&a, &bytes[..bytes.len() / 2]).unwrap();
    let (code, _, err) = run(&[&g, &a]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("a.png"), "{err}");
    std::fs::write(&a, b"not a png at all").unwrap();
    assert_eq!(run(&[&g, &a]).0, 2);
    assert_eq!(run(&[&g, &g, &"--failpercent", &"200"]).0, 2);
    assert_eq!(run(&[&g, &g, &"--fail", &"-1"]).0, 2);
    assert_eq!(run(&[&g, &g, &"--fail", &"x"]).0, 2);
}

#[test]
fn a_missing_golden_fails_with_the_bless_hint() {
    let s = Scratch::new("missing");
    let a = s.join("a.png");
    png_codes(&a, 8, 8, gradient);
    let (code, out, _) = run(&[&s.join("nope.png"), &a]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("inbetween golden bless"), "{out}");
    assert!(out.contains(&format!("cp {}", a.display())), "{out}");
    // A missing golden folder too.
    let out_dir = s.dir("out");
    png_codes(&out_dir.join("f.png"), 8, 8, gradient);
    let (code, out, _) = run(&[&s.join("golden"), &out_dir]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("cp -r"), "{out}");
    // A missing actual image is a failure, not a broken file.
    let (code, out, _) = run(&[&a, &s.join("not-rendered.png")]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("no actual image"), "{out}");
}

#[test]
fn folders_compare_file_by_file() {
    let s = Scratch::new("folders");
    let (g, a) = (s.dir("golden"), s.dir("actual"));
    for name in ["a.png", "b.png"] {
        png_codes(&g.join(name), 8, 8, gradient);
        png_codes(&a.join(name), 8, 8, gradient);
    }
    std::fs::write(g.join("README.txt"), "not an image").unwrap();
    let (code, out, err) = run(&[&g, &a]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("2 images: 2 passed"), "{out}");

    // An actual image without a golden: a failure with the hint.
    png_codes(&a.join("c.png"), 8, 8, gradient);
    let (code, out, err) = run(&[&g, &a]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("inbetween golden bless"), "{out}");
    assert!(err.contains("1 of 3 images failed"), "{err}");
    std::fs::remove_file(a.join("c.png")).unwrap();

    // A golden without its actual image fails too.
    std::fs::remove_file(a.join("b.png")).unwrap();
    let (code, out, _) = run(&[&g, &a, &"--json"]);
    assert_eq!(code, 1, "{out}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = report["images"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["verdict"], "PASS");
    assert_eq!(rows[1]["verdict"], "FAILURE");
    assert!(
        rows[1]["reason"]
            .as_str()
            .unwrap()
            .contains("no actual image")
    );

    // A corrupt file in a set: exit 2 after comparing the rest.
    std::fs::write(a.join("b.png"), b"junk").unwrap();
    let (code, out, _) = run(&[&g, &a]);
    assert_eq!(code, 2, "{out}");
    assert!(out.contains("a.png: PASS"), "{out}");
    assert!(out.contains("ERROR"), "{out}");
}

#[test]
fn patterns_compare_frame_by_frame_with_diffs_of_failing_frames() {
    let s = Scratch::new("patterns");
    let (g, a) = (s.dir("golden"), s.dir("out"));
    for f in 1..=3 {
        png_codes(&g.join(format!("frame_{f:04}.png")), 8, 4, gradient);
        let shift = if f == 2 { 5 } else { 0 };
        png_codes(&a.join(format!("frame_{f:04}.png")), 8, 4, |x, y| {
            gradient(x, y) + shift
        });
    }
    // Not part of the pattern.
    png_codes(&g.join("other.png"), 2, 2, gradient);
    let diffs = s.join("diffs");
    let (code, out, err) = run(&[
        &g.join("frame_####.png"),
        &a.join("frame_####.png"),
        &"--diff",
        &diffs,
    ]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        out.contains("3 images: 2 passed, 0 warned, 1 failed"),
        "{out}"
    );
    let written: Vec<String> = std::fs::read_dir(&diffs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(written, ["frame_0002.diff.png"]);
    let d = load_image(&diffs.join("frame_0002.diff.png")).unwrap();
    assert_eq!((d.width(), d.height()), (8, 4));
    assert!((d.value(0, 0, 0) - 80.0 / 255.0).abs() < 1e-6);

    // ACTUAL as a folder; an extra frame in it has no golden.
    png_codes(&a.join("frame_0004.png"), 8, 4, gradient);
    let (code, out, _) = run(&[&g.join("frame_####.png"), &a, &"--fail", &"0.1"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("frame_0004.png does not exist"), "{out}");
    assert!(out.contains("inbetween golden bless"), "{out}");
    // Frames 1 to 3 alone pass with a lenient threshold.
    std::fs::remove_file(a.join("frame_0004.png")).unwrap();
    let (code, out, _) = run(&[&g.join("frame_####.png"), &a, &"--fail", &"0.1"]);
    assert_eq!(code, 0, "{out}");
    // A pattern that matches nothing on either side fails.
    let (code, _, err) = run(&[&g.join("shot_####.png"), &a.join("shot_####.png")]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("nothing to compare"), "{err}");
}

#[test]
fn exr_halves_and_floats_compare() {
    let s = Scratch::new("exr-precision");
    let (h, f) = (s.join("h.exr"), s.join("f.exr"));
    let film = Film::from_pixels(4, 4, vec![Vec4::new(0.3, 0.6, 0.9, 1.0); 16]).unwrap();
    let half = ExrOptions {
        precision: ExrPrecision::Half,
        layers: false,
    };
    let float = ExrOptions {
        precision: ExrPrecision::Float,
        ..half
    };
    write_exr(&film, &h, &half).unwrap();
    write_exr(&film, &f, &float).unwrap();
    // Half rounding is below 0.004 at these values: a pass, with a small non-zero error.
    let (code, out, _) = run(&[&f, &h, &"--json"]);
    assert_eq!(code, 0, "{out}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let max = report["images"][0]["max_error"].as_f64().unwrap();
    assert!(max > 0.0 && max < 0.001, "{max}");
    // A PNG against an EXR is a format mismatch.
    let p = s.join("p.png");
    let rgba = PngOptions {
        alpha: true,
        ..PngOptions::default()
    };
    write_png(&film, &p, &rgba).unwrap();
    let (code, out, _) = run(&[&p, &h]);
    assert_eq!(code, 1);
    assert!(out.contains("format mismatch"), "{out}");
}

/// The error (the closing line) of a run.
fn last_line(err: &str) -> &str {
    err.lines().last().unwrap_or("")
}

#[test]
fn a_missing_image_is_not_a_difference() {
    let s = Scratch::new("missing-side");
    let g = s.join("g.png");
    png_codes(&g, 8, 8, gradient);
    // Two files, the new one missing: a failure (exit 1) in which nothing was compared.
    let nope = s.join("nope.png");
    let (code, out, err) = run(&[&g, &nope]);
    assert_eq!(code, 1, "{out}{err}");
    let line = last_line(&err);
    assert!(
        line.contains(&format!(
            "FAILURE: nothing was compared: {} does not exist",
            nope.display()
        )),
        "{err}"
    );
    assert!(!err.contains("differ"), "{err}");
    // The golden missing, and both.
    let (code, _, err) = run(&[&nope, &g]);
    assert_eq!(code, 1, "{err}");
    assert!(
        last_line(&err).contains("nothing was compared: the golden"),
        "{err}"
    );
    let (code, _, err) = run(&[&nope, &s.join("nope2.png")]);
    assert_eq!(code, 1, "{err}");
    assert!(
        last_line(&err).contains("nothing was compared: neither"),
        "{err}"
    );
    // Images that differ still say so; a size mismatch says it was not compared.
    let a = s.join("a.png");
    png_codes(&a, 8, 8, |x, y| gradient(x, y) + 9);
    let (code, _, err) = run(&[&g, &a]);
    assert_eq!(code, 1, "{err}");
    assert!(
        last_line(&err).ends_with("FAILURE: the images differ"),
        "{err}"
    );
    png_codes(&a, 4, 8, gradient);
    let (code, _, err) = run(&[&g, &a]);
    assert_eq!(code, 1, "{err}");
    assert!(
        last_line(&err).contains("FAILURE: the images cannot be compared: size mismatch"),
        "{err}"
    );

    // Folders: one frame not rendered, one that differs.
    let (gd, ad) = (s.dir("golden"), s.dir("out"));
    for f in 0..3 {
        png_codes(&gd.join(format!("frame_{f:04}.png")), 8, 4, gradient);
    }
    png_codes(&ad.join("frame_0000.png"), 8, 4, gradient);
    png_codes(&ad.join("frame_0002.png"), 8, 4, gradient);
    let (code, _, err) = run(&[&gd, &ad]);
    assert_eq!(code, 1, "{err}");
    assert!(
        last_line(&err).ends_with("FAILURE: 1 of 3 images failed: 1 has no new image to compare"),
        "{err}"
    );
    png_codes(&ad.join("frame_0002.png"), 8, 4, |x, y| gradient(x, y) + 9);
    let (code, _, err) = run(&[&gd.join("frame_####.png"), &ad.join("frame_####.png")]);
    assert_eq!(code, 1, "{err}");
    assert!(
        last_line(&err)
            .ends_with("FAILURE: 2 of 3 images failed: 1 has no new image to compare, 1 differs"),
        "{err}"
    );
    // Nothing rendered at all.
    let empty = s.dir("empty");
    let (code, _, err) = run(&[&gd, &empty]);
    assert_eq!(code, 1, "{err}");
    assert!(
        last_line(&err).ends_with(
            "FAILURE: 3 of 3 images failed: 3 have no new image to compare; nothing was compared"
        ),
        "{err}"
    );
}
