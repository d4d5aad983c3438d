use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec4;

use super::*;
use crate::output::image::{ExrOptions, ExrPrecision, PngDepth, PngOptions, write_exr, write_png};
use crate::render::film::Film;

fn linear(width: u32, height: u32, channels: usize, data: Vec<f32>) -> Image {
    Image::new(width, height, channels, Encoding::Linear, data).unwrap()
}

fn flat(width: u32, height: u32, channels: usize, v: f32) -> Image {
    linear(
        width,
        height,
        channels,
        vec![v; (width * height) as usize * channels],
    )
}

/// A fresh folder, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Scratch {
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "inbetween-golden-{}-{tag}-{}",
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
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn identical_images_pass_with_infinite_psnr_and_zero_errors() {
    let a = linear(2, 2, 4, (0..16).map(|i| i as f32 / 16.0).collect());
    let c = compare_images(&a, &a.clone(), &Thresholds::default());
    assert_eq!(c.verdict, Verdict::Pass);
    assert_eq!(c.reason, None);
    assert_eq!((c.mean_error, c.rms, c.max_error), (0.0, 0.0, 0.0));
    assert_eq!(c.psnr, f64::INFINITY);
    assert_eq!(c.max_at, None);
    assert_eq!((c.warn_pixels, c.fail_pixels, c.non_finite), (0, 0, 0));
    assert!(c.compared());
}

#[test]
fn metrics_of_a_hand_made_case() {
    // Differences 0, 0, 0.125 | 0, 0.5, 0 (exact in binary).
    let g = linear(2, 1, 3, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    let a = linear(2, 1, 3, vec![0.0, 0.0, 0.125, 1.0, 0.5, 1.0]);
    let c = compare_images(&g, &a, &Thresholds::default());
    let mse = (0.125f64 * 0.125 + 0.25) / 6.0;
    assert!((c.mean_error - 0.625 / 6.0).abs() < 1e-15);
    assert!((c.rms - mse.sqrt()).abs() < 1e-15);
    assert!((c.psnr - 10.0 * (1.0 / mse).log10()).abs() < 1e-12);
    assert!((c.psnr - 13.5389).abs() < 1e-3, "{}", c.psnr);
    assert_eq!(c.max_error, 0.5);
    assert_eq!(c.max_at, Some((1, 0, 1)));
    assert_eq!((c.golden_value, c.actual_value), (1.0, 0.5));
    assert_eq!((c.warn_pixels, c.fail_pixels), (2, 2));
    assert_eq!(c.fail_percent(), 100.0);
    assert_eq!(c.verdict, Verdict::Failure);
}

#[test]
fn the_maximum_is_located_in_two_dimensions() {
    let g = flat(5, 4, 3, 0.25);
    let mut data = g.data().to_vec();
    data[(3 * 5 + 2) * 3 + 2] = 0.75; // (2, 3), B
    data[(5 + 4) * 3] = 0.5; // (4, 1), R: smaller
    let c = compare_images(&g, &linear(5, 4, 3, data), &Thresholds::default());
    assert_eq!(c.max_at, Some((2, 3, 2)));
    assert_eq!((c.golden_value, c.actual_value), (0.25, 0.75));
    assert_eq!(c.fail_pixels, 2);
}

#[test]
fn one_nan_fails_whatever_the_thresholds() {
    let g = flat(8, 8, 4, 0.5);
    let mut data = g.data().to_vec();
    data[(2 * 8 + 3) * 4 + 1] = f32::NAN;
    let a = linear(8, 8, 4, data);
    let lenient = Thresholds {
        fail: 1e9,
        fail_percent: 100.0,
        hard_fail: f32::INFINITY,
        warn: 1e9,
        warn_percent: 100.0,
    };
    for t in [Thresholds::default(), lenient] {
        let c = compare_images(&g, &a, &t);
        assert_eq!(c.verdict, Verdict::Failure);
        assert_eq!(c.non_finite, 1);
        let reason = c.reason.unwrap();
        assert!(reason.contains("(3, 2) channel G"), "{reason}");
        assert!(reason.contains("NaN"), "{reason}");
        // The other values are equal: the metrics over the finite ones say so.
        assert_eq!(c.max_error, 0.0);
        assert_eq!(c.mean_error, 0.0);
    }
}

#[test]
fn an_all_nan_image_fails_and_so_does_a_nan_golden() {
    let g = flat(4, 4, 3, 0.5);
    let nan = flat(4, 4, 3, f32::NAN);
    let c = compare_images(&g, &nan, &Thresholds::default());
    assert_eq!(c.verdict, Verdict::Failure);
    assert_eq!((c.non_finite, c.fail_pixels), (16, 16));
    assert!(c.mean_error.is_nan() && c.psnr.is_nan());
    assert!(c.compared());
    // Both full of NaN: still a failure (idiff passes it).
    let c = compare_images(&nan, &nan, &Thresholds::default());
    assert_eq!(c.verdict, Verdict::Failure);
    assert!(c.reason.unwrap().contains("both images"));
}

#[test]
fn infinities_fail() {
    let g = flat(3, 3, 3, 0.5);
    for v in [f32::INFINITY, f32::NEG_INFINITY] {
        let mut data = g.data().to_vec();
        data[4] = v;
        let c = compare_images(&g, &linear(3, 3, 3, data), &Thresholds::default());
        assert_eq!(c.verdict, Verdict::Failure);
        assert_eq!(c.non_finite, 1);
        assert!(c.reason.unwrap().contains("inf"));
    }
}

#[test]
fn warnings_without_failures() {
    let g = flat(10, 10, 3, 0.5);
    let mut data = g.data().to_vec();
    data[0] = 0.503; // over warn 0.002, under fail 0.004
    let a = linear(10, 10, 3, data);
    let t = Thresholds {
        warn: 0.002,
        ..Thresholds::default()
    };
    let c = compare_images(&g, &a, &t);
    assert_eq!(c.verdict, Verdict::Warning);
    assert_eq!((c.warn_pixels, c.fail_pixels), (1, 0));
    assert!(c.reason.unwrap().contains("--warn 0.002"));
    // Allowed by --warnpercent: a pass.
    let t = Thresholds {
        warn_percent: 1.0,
        ..t
    };
    assert_eq!(compare_images(&g, &a, &t).verdict, Verdict::Pass);
}

#[test]
fn fail_percent_allows_some_pixels_and_hard_fail_still_catches_one() {
    let g = flat(10, 10, 3, 0.5);
    let mut data = g.data().to_vec();
    data[0] = 0.9;
    let a = linear(10, 10, 3, data);
    let allow = Thresholds {
        fail_percent: 1.0, // one pixel of 100 is 1 %, not more
        ..Thresholds::default()
    };
    let c = compare_images(&g, &a, &allow);
    assert_eq!(c.fail_pixels, 1);
    assert_eq!(c.verdict, Verdict::Warning, "{:?}", c.reason);
    let hard = Thresholds {
        hard_fail: 0.25,
        ..allow
    };
    let c = compare_images(&g, &a, &hard);
    assert_eq!(c.verdict, Verdict::Failure);
    assert!(c.reason.unwrap().contains("--hardfail 0.25"));
    let just_over = Thresholds {
        fail_percent: 0.99,
        ..allow
    };
    assert_eq!(compare_images(&g, &a, &just_over).verdict, Verdict::Failure);
}

#[test]
fn the_threshold_is_strict() {
    // 0.25 vs 0.5: exactly 0.25, not more than 0.25.
    let g = flat(1, 1, 3, 0.25);
    let a = flat(1, 1, 3, 0.5);
    let t = Thresholds {
        fail: 0.25,
        warn: 0.25,
        ..Thresholds::default()
    };
    assert_eq!(compare_images(&g, &a, &t).verdict, Verdict::Pass);
}

#[test]
fn mismatches_fail_with_their_own_message() {
    let c = compare_images(
        &flat(64, 64, 3, 0.0),
        &flat(64, 32, 3, 0.0),
        &Thresholds::default(),
    );
    assert_eq!(c.verdict, Verdict::Failure);
    assert!(!c.compared());
    let reason = c.reason.unwrap();
    assert!(reason.starts_with("size mismatch"), "{reason}");
    assert!(
        reason.contains("64x64") && reason.contains("64x32"),
        "{reason}"
    );

    let c = compare_images(
        &flat(4, 4, 3, 0.0),
        &flat(4, 4, 4, 0.0),
        &Thresholds::default(),
    );
    assert_eq!(c.verdict, Verdict::Failure);
    assert!(c.reason.unwrap().starts_with("channel mismatch"));

    let png = Image::new(4, 4, 3, Encoding::Srgb, vec![0.0; 48]).unwrap();
    let c = compare_images(&png, &flat(4, 4, 3, 0.0), &Thresholds::default());
    assert!(c.reason.unwrap().starts_with("format mismatch"));
}

#[test]
fn verdicts_are_ordered() {
    assert!(Verdict::Pass < Verdict::Warning && Verdict::Warning < Verdict::Failure);
    assert_eq!(
        [Verdict::Warning, Verdict::Failure, Verdict::Pass]
            .into_iter()
            .max(),
        Some(Verdict::Failure)
    );
}

#[test]
fn thresholds_are_validated() {
    assert!(Thresholds::default().validate().is_ok());
    let bad = [
        Thresholds {
            fail: -1.0,
            ..Thresholds::default()
        },
        Thresholds {
            fail: f32::NAN,
            ..Thresholds::default()
        },
        Thresholds {
            fail_percent: 101.0,
            ..Thresholds::default()
        },
        Thresholds {
            hard_fail: f32::NAN,
            ..Thresholds::default()
        },
    ];
    for t in bad {
        assert!(t.validate().is_err(), "{t:?}");
    }
}

#[test]
fn bad_image_data_is_refused() {
    assert!(Image::new(0, 4, 3, Encoding::Linear, vec![]).is_err());
    assert!(Image::new(2, 2, 2, Encoding::Linear, vec![0.0; 8]).is_err());
    assert!(Image::new(2, 2, 3, Encoding::Linear, vec![0.0; 11]).is_err());
}

fn film(width: u32, height: u32, f: impl Fn(u32, u32) -> Vec4) -> Film {
    let pixels = (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .map(|(x, y)| f(x, y))
        .collect();
    Film::from_pixels(width, height, pixels).unwrap()
}

#[test]
fn pngs_are_read_as_their_stored_codes() {
    let dir = Scratch::new("png-codes");
    // Linear 0.2 encodes to sRGB code round(0.4845 * 255) = 124, not 51.
    let f = film(3, 2, |x, _| Vec4::new(0.2, x as f32 / 2.0, 1.0, 1.0));
    let p8 = dir.join("a.png");
    write_png(&f, &p8, &PngOptions::default()).unwrap();
    let image = load_image(&p8).unwrap();
    assert_eq!((image.width(), image.height(), image.channels()), (3, 2, 3));
    assert_eq!(image.encoding(), Encoding::Srgb);
    assert_eq!(image.value(0, 0, 0), 124.0 / 255.0);
    assert_eq!(image.value(2, 1, 2), 1.0);

    let p16 = dir.join("b.png");
    let options = PngOptions {
        bit_depth: PngDepth::Sixteen,
        alpha: true,
        ..PngOptions::default()
    };
    let half_covered = film(1, 1, |_, _| Vec4::new(0.1, 0.1, 0.1, 0.5));
    write_png(&half_covered, &p16, &options).unwrap();
    let image = load_image(&p16).unwrap();
    assert_eq!(image.channels(), 4);
    assert_eq!(image.value(0, 0, 3), 32768.0 / 65535.0);
    // Straight alpha: the colour is 0.2 linear, encoded.
    let code = (crate::output::image::srgb_encode(0.2) * 65535.0).round();
    assert_eq!(image.value(0, 0, 0), code / 65535.0);
}

#[test]
fn exrs_are_read_as_stored_with_their_alpha() {
    let dir = Scratch::new("exr");
    let f = film(4, 3, |x, y| {
        Vec4::new(x as f32 * 10.0, y as f32, 0.125, 0.5)
    });
    let p = dir.join("a.exr");
    let options = ExrOptions {
        precision: ExrPrecision::Float,
        layers: false,
    };
    write_exr(&f, &p, &options).unwrap();
    let image = load_image(&p).unwrap();
    assert_eq!(image.encoding(), Encoding::Linear);
    assert_eq!(image.channels(), 4);
    assert_eq!(image.value(3, 2, 0), 30.0);
    assert_eq!(image.value(3, 2, 1), 2.0);
    assert_eq!(image.value(3, 2, 3), 0.5);

    // An RGB file (written by the exr crate) has three channels.
    let rgb = dir.join("rgb.exr");
    ::exr::prelude::write_rgb_file(&rgb, 2, 2, |x, y| (x as f32, y as f32, f32::NAN)).unwrap();
    let image = load_image(&rgb).unwrap();
    assert_eq!(image.channels(), 3);
    assert!(image.value(1, 1, 2).is_nan());
    assert_eq!(image.value(1, 0, 0), 1.0);
}

#[test]
fn load_errors_are_told_apart() {
    let dir = Scratch::new("errors");
    assert!(matches!(
        load_image(&dir.join("missing.png")),
        Err(GoldenError::NotFound { .. })
    ));
    let corrupt = dir.join("corrupt.png");
    std::fs::write(&corrupt, b"\x89PNG\r\n\x1a\nnot really").unwrap();
    assert!(matches!(load_image(&corrupt), Err(GoldenError::Image(_))));
    let corrupt = dir.join("corrupt.exr");
    std::fs::write(&corrupt, b"v/1\x01garbage").unwrap();
    assert!(matches!(load_image(&corrupt), Err(GoldenError::Image(_))));
    let other = dir.join("x.jpg");
    std::fs::write(&other, b"").unwrap();
    assert!(matches!(
        load_image(&other),
        Err(GoldenError::Extension { .. })
    ));
}

#[test]
fn the_difference_image_is_scaled_and_clamped() {
    let g = linear(2, 1, 4, vec![0.5, 0.5, 0.5, 1.0, 0.0, 0.0, 0.0, 1.0]);
    let a = linear(2, 1, 4, vec![0.51, 0.5, 0.49, 0.0, 1.0, 0.0, f32::NAN, 1.0]);
    let d = diff_image(&g, &a, 16.0, false, 0.004).unwrap();
    assert_eq!((d.width(), d.height(), d.channels()), (2, 1, 3));
    assert!((d.value(0, 0, 0) - 0.16).abs() < 1e-5);
    assert_eq!(d.value(0, 0, 1), 0.0);
    assert!((d.value(0, 0, 2) - 0.16).abs() < 1e-5);
    // A non-finite value is magenta.
    assert_eq!(
        [d.value(1, 0, 0), d.value(1, 0, 1), d.value(1, 0, 2)],
        [1.0, 0.0, 1.0]
    );
    assert!(diff_image(&g, &flat(2, 2, 4, 0.0), 16.0, false, 0.004).is_err());
}

#[test]
fn the_heat_map_ramps_relative_to_fail() {
    let g = flat(6, 1, 3, 0.0);
    let errors = [0.0, 0.002, 0.004, 0.008, 0.016, 1.0];
    let data = errors.iter().flat_map(|&e| [e, 0.0, 0.0]).collect();
    let d = diff_image(&g, &linear(6, 1, 3, data), 16.0, true, 0.004).unwrap();
    let px = |x| [d.value(x, 0, 0), d.value(x, 0, 1), d.value(x, 0, 2)];
    assert_eq!(px(0), [0.0, 0.0, 0.0]);
    assert_eq!(px(1), [0.0, 0.0, 0.5]);
    assert_eq!(px(2), [0.0, 0.0, 1.0]);
    assert_eq!(px(3), [1.0, 0.0, 0.0]);
    assert_eq!(px(4), [1.0, 1.0, 0.0]);
    assert_eq!(px(5), [1.0, 1.0, 1.0]);
}

#[test]
fn a_difference_png_stores_the_values_as_codes() {
    let dir = Scratch::new("diff-png");
    let values: Vec<f32> = (0..256 * 3).map(|i| (i / 3) as f32 / 255.0).collect();
    let image = Image::new(256, 1, 3, Encoding::Srgb, values.clone()).unwrap();
    let p = dir.join("d.png");
    write_diff_png(&image, &p).unwrap();
    let back = load_image(&p).unwrap();
    assert_eq!(back.data(), &values[..]);
}

fn touch(path: &Path) {
    std::fs::write(path, b"").unwrap();
}

#[test]
fn folders_pair_by_name_with_the_extras_on_both_sides() {
    let dir = Scratch::new("folders");
    let (g, a) = (dir.join("golden"), dir.join("actual"));
    std::fs::create_dir_all(&g).unwrap();
    std::fs::create_dir_all(&a).unwrap();
    for n in ["a.png", "b.exr", "notes.txt", ".hidden.png"] {
        touch(&g.join(n));
    }
    for n in ["a.png", "c.png"] {
        touch(&a.join(n));
    }
    let p = pair_up(&g, &a).unwrap();
    assert!(p.set);
    let names: Vec<&str> = p.pairs.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["a.png", "b.exr", "c.png"]);
    assert_eq!(p.pairs[2].golden, g.join("c.png"));
    assert_eq!(p.pairs[1].actual, a.join("b.exr"));
    // A folder against a file is bad usage.
    assert!(matches!(
        pair_up(&g, &a.join("a.png")),
        Err(GoldenError::Usage(_))
    ));
}

#[test]
fn patterns_pair_by_frame_number() {
    let dir = Scratch::new("patterns");
    let (g, a) = (dir.join("golden"), dir.join("out"));
    std::fs::create_dir_all(&g).unwrap();
    std::fs::create_dir_all(&a).unwrap();
    for n in [
        "frame_0001.png",
        "frame_0002.png",
        "frame_12345.png",
        "frame_001.png",
        "frame_0003.exr",
        "frame_00004.png",
    ] {
        touch(&g.join(n));
    }
    for n in ["shot_0002.png", "shot_0007.png"] {
        touch(&a.join(n));
    }
    let p = pair_up(&g.join("frame_####.png"), &a.join("shot_####.png")).unwrap();
    let frames: Vec<u64> = p.pairs.iter().map(|p| p.frame.unwrap()).collect();
    assert_eq!(frames, [1, 2, 7, 12345]);
    assert_eq!(p.pairs[0].actual, a.join("shot_0001.png"));
    assert_eq!(p.pairs[2].golden, g.join("frame_0007.png"));
    assert_eq!(p.pairs[2].actual, a.join("shot_0007.png"));
    // Against a folder: the golden pattern's file names.
    let p = pair_up(&g.join("frame_####.png"), &a).unwrap();
    assert_eq!(p.pairs[1].actual, a.join("frame_0002.png"));
    // Bad patterns.
    assert!(FramePattern::parse(Path::new("a_##_##.png")).is_err());
    assert!(FramePattern::parse(Path::new("#/a_##.png")).is_err());
    assert_eq!(FramePattern::parse(Path::new("a.png")).unwrap(), None);
}

#[test]
fn a_file_against_a_folder_takes_the_file_of_its_name() {
    let dir = Scratch::new("file-folder");
    let g = dir.join("g.png");
    touch(&g);
    std::fs::create_dir_all(dir.join("out")).unwrap();
    let p = pair_up(&g, &dir.join("out")).unwrap();
    assert!(!p.set);
    assert_eq!(p.pairs[0].actual, dir.join("out").join("g.png"));
}

#[test]
fn blocks_merge_into_the_whole_images_answer_whatever_the_threads() {
    // 100x70 is three blocks of rows; the places must come out in image coordinates.
    let at = |x: usize, y: usize, c: usize| (y * 100 + x) * 3 + c;
    let mut golden: Vec<f32> = (0..100 * 70 * 3).map(|i| (i % 97) as f32 / 97.0).collect();
    golden[at(7, 40, 1)] = 0.25;
    golden[at(3, 65, 2)] = 0.25;
    let mut data = golden.clone();
    data[at(7, 40, 1)] = 0.75; // the largest error, first of a tie
    data[at(3, 65, 2)] = 0.75;
    data[at(10, 50, 0)] = f32::NAN;
    data[at(90, 60, 0)] = f32::INFINITY;
    let g = linear(100, 70, 3, golden);
    let a = linear(100, 70, 3, data);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| compare_images(&g, &a, &Thresholds::default()))
    };
    let c = run(1);
    assert_eq!(c.max_at, Some((7, 40, 1)));
    assert_eq!(c.non_finite, 2);
    assert_eq!(c.fail_pixels, 4);
    assert!(c.reason.as_ref().unwrap().contains("(10, 50) channel R"));
    assert_eq!(c, run(2));
    assert_eq!(c, run(3));
}

#[test]
fn a_720p_comparison_takes_milliseconds() {
    let (w, h) = (1280, 720);
    let g = linear(
        w,
        h,
        4,
        (0..w * h * 4).map(|i| (i % 251) as f32 / 251.0).collect(),
    );
    let a = linear(
        w,
        h,
        4,
        g.data().iter().map(|v| v * 0.999 + 0.0005).collect(),
    );
    let t = Thresholds::default();
    compare_images(&g, &a, &t);
    let start = std::time::Instant::now();
    let c = compare_images(&g, &a, &t);
    let elapsed = start.elapsed();
    assert!(c.compared());
    // A few ms in release; generous for debug builds and loaded machines.
    let limit = if cfg!(debug_assertions) { 2000 } else { 100 };
    assert!(elapsed.as_millis() < limit, "{elapsed:?}");
}
