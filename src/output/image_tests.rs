use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use glam::Vec4;

use super::*;
use crate::render::film::Film;

/// A fresh folder under the system's temporary folder, removed when dropped.
struct TestDir(PathBuf);

impl TestDir {
    fn new(name: &str) -> TestDir {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let path = std::env::temp_dir().join(format!(
            "inbetween-image-{name}-{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = fs::remove_dir_all(&path);
        fs::create_dir_all(&path).unwrap();
        TestDir(path)
    }

    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// The names in the folder, sorted.
    fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    fn leftovers(&self) -> Vec<String> {
        self.names()
            .into_iter()
            .filter(|n| n.contains(".tmp-"))
            .collect()
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// A small deterministic pseudo-random sequence in [0, 1).
fn noise(seed: u64) -> impl FnMut() -> f32 {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A film that covers the whole [0, 1] range, the knee, out-of-range values and every 8-bit
/// code's exact linear value.
fn test_film(width: u32, height: u32) -> Film {
    let mut rand = noise(7);
    let special = [
        0.0,
        1.0,
        0.003_130_8,
        0.0031,
        0.0032,
        1e-6,
        0.5,
        0.18,
        2.0,
        -0.5,
        1e9,
    ];
    let n = (width * height) as usize;
    let pixels = (0..n)
        .map(|i| {
            let r = special.get(i).copied().unwrap_or_else(&mut rand);
            let g = srgb_decode((i % 256) as f32 / 255.0);
            let b = rand() * rand();
            Vec4::new(r, g, b, 1.0)
        })
        .collect();
    Film::from_pixels(width, height, pixels).unwrap()
}

fn code(v: f32, max: f32) -> f32 {
    srgb_encode(v.clamp(0.0, 1.0)) * max
}

// ---------------------------------------------------------------------------------------------
// sRGB curve

#[test]
fn srgb_end_points_and_knee() {
    assert_eq!(srgb_encode(0.0), 0.0);
    assert_eq!(srgb_decode(0.0), 0.0);
    assert!((srgb_encode(1.0) - 1.0).abs() < 1e-6);
    assert!((srgb_decode(1.0) - 1.0).abs() < 1e-6);
    // At the knee both segments agree to the precision of the standard's constants.
    let linear_side = 12.92 * 0.003_130_8_f32;
    let power_side = 1.055 * 0.003_130_8_f32.powf(1.0 / 2.4) - 0.055;
    assert!((linear_side - power_side).abs() < 1e-6);
    assert!((srgb_encode(0.003_130_8) - 0.040_45).abs() < 1e-6);
    assert!((srgb_decode(0.040_45) - 0.003_130_8).abs() < 1e-7);
    // Just below the knee the curve is the linear segment, just above the power one.
    assert_eq!(srgb_encode(0.002), 12.92 * 0.002);
    assert_eq!(srgb_decode(0.02), 0.02 / 12.92);
    assert!((srgb_encode(0.5) - 0.735_356_7).abs() < 1e-6);
    assert!((srgb_decode(0.5) - 0.214_041_14).abs() < 1e-6);
    // Not a 2.2 gamma: that would give 0.7297 for 0.5.
    assert!((srgb_encode(0.5) - 0.5f32.powf(1.0 / 2.2)).abs() > 5e-3);
}

#[test]
fn srgb_is_monotone() {
    // Every float around both knees, then a dense sweep of [0, 1]. The encoding steps down once,
    // by the standard's own 2.6e-8 mismatch at the knee (see srgb_encode); nowhere else.
    let knee = 0.003_130_8_f32;
    for (around, f) in [
        (knee, srgb_encode as fn(f32) -> f32),
        (0.040_45, srgb_decode),
    ] {
        let mut x = f32::from_bits(around.to_bits() - 2000);
        let mut previous = f(x);
        for _ in 0..4000 {
            let next = f32::from_bits(x.to_bits() + 1);
            let y = f(next);
            if x == knee && around == knee {
                assert!(y < previous && previous - y < 3e-8, "the knee step");
            } else {
                assert!(y >= previous, "not monotone at {next}");
            }
            (x, previous) = (next, y);
        }
    }
    for f in [srgb_encode as fn(f32) -> f32, srgb_decode] {
        let mut previous = f(0.0);
        for i in 1..=1_000_000 {
            let y = f(i as f32 / 1_000_000.0);
            assert!(y >= previous, "not monotone at {i}e-6");
            previous = y;
        }
    }
    // The codes are monotone, the knee included.
    for max in [255.0, 65535.0] {
        let mut x = f32::from_bits(knee.to_bits() - 100_000);
        let mut previous = encode_channel(x, max);
        for _ in 0..200_000 {
            x = f32::from_bits(x.to_bits() + 1);
            let c = encode_channel(x, max);
            assert!(c >= previous, "code not monotone at {x}");
            previous = c;
        }
        let mut previous = 0;
        for i in 0..=2_000_000 {
            let c = encode_channel(i as f32 / 2_000_000.0, max);
            assert!(c >= previous);
            previous = c;
        }
        assert_eq!(previous as f32, max);
    }
}

#[test]
fn srgb_round_trips() {
    for i in 0..=10_000 {
        let x = i as f32 / 10_000.0;
        let there_and_back = srgb_decode(srgb_encode(x));
        assert!((there_and_back - x).abs() <= 2e-6 * x.max(1e-3), "{x}");
        let back_and_there = srgb_encode(srgb_decode(x));
        assert!((back_and_there - x).abs() <= 2e-6, "{x}");
    }
}

#[test]
fn srgb8_table_matches_the_formula() {
    let check = |v: f32| {
        assert_eq!(
            u32::from(encode_channel_8(v)),
            encode_channel(v, 255.0),
            "at {v} ({:#x})",
            v.to_bits()
        );
    };
    // Every bucket's first and last floats and its threshold's neighbours.
    for i in 0..SRGB8_BUCKETS {
        let first = ((SRGB8_FIRST_BUCKET + i) << 15) as u32;
        for bits in [first, first + 1, first + (1 << 15) - 1] {
            check(f32::from_bits(bits));
        }
        let threshold = srgb8_table()[i].0;
        if threshold.is_finite() {
            for d in [-1i32, 0, 1] {
                check(f32::from_bits((threshold.to_bits() as i32 + d) as u32));
            }
        }
    }
    // Every 37th float in [0, 1], out-of-range values, the knee.
    let mut bits = 0u32;
    while bits <= 1.0f32.to_bits() {
        check(f32::from_bits(bits));
        bits += 37;
    }
    for v in [
        -0.0,
        -1.0,
        1.5,
        f32::INFINITY,
        f32::NEG_INFINITY,
        0.003_130_8,
        1e-30,
        0.0,
    ] {
        check(v);
    }
    assert_eq!(encode_channel_8(f32::NAN), 0);
}

// ---------------------------------------------------------------------------------------------
// PNG

#[test]
fn png_8_bit_round_trip_within_half_a_step() {
    let dir = TestDir::new("png8");
    let film = test_film(64, 32);
    let path = dir.join("frame_0001.png");
    write_png(&film, &path, &PngOptions::default()).unwrap();
    let back = read_png(&path).unwrap();
    assert_eq!((back.width(), back.height()), (64, 32));
    for (i, (a, b)) in film.pixels().iter().zip(back.pixels()).enumerate() {
        for c in 0..3 {
            let written = code(a[c], 255.0);
            let reread = code(b[c], 255.0);
            // The decoded value sits on a code: re-encoding gives that code (to float error),
            // within half a step of the exact encoding of the original.
            assert!((reread - reread.round()).abs() < 1e-3, "pixel {i} {c}");
            assert!(
                (reread - written).abs() <= 0.5 + 1e-3,
                "pixel {i} {c}: {a} {b}"
            );
        }
        assert_eq!(b.w, 1.0);
    }
    // Each 8-bit code's exact linear value comes back exactly that code.
    for x in 0..64u32 {
        let expected = srgb_decode((x % 256) as f32 / 255.0);
        assert!((back.pixel(x, 0).y - expected).abs() < 1e-6);
    }
    assert!(dir.leftovers().is_empty());
}

#[test]
fn png_16_bit_round_trip_within_half_a_step() {
    let dir = TestDir::new("png16");
    let film = test_film(48, 16);
    let path = dir.join("frame.png");
    let options = PngOptions {
        bit_depth: PngDepth::Sixteen,
        ..PngOptions::default()
    };
    write_png(&film, &path, &options).unwrap();
    let back = read_png(&path).unwrap();
    for (i, (a, b)) in film.pixels().iter().zip(back.pixels()).enumerate() {
        for c in 0..3 {
            let written = code(a[c], 65535.0);
            let reread = code(b[c], 65535.0);
            assert!(
                (reread - written).abs() <= 0.5 + 0.02,
                "pixel {i} {c}: {a} {b}"
            );
        }
    }
    // 16 bits resolve what 8 bits cannot.
    let dark = Film::from_pixels(2, 1, vec![Vec4::new(0.001, 0.0011, 0.0, 1.0); 2]).unwrap();
    write_png(&dark, &path, &options).unwrap();
    let p = read_png(&path).unwrap().pixel(0, 0);
    assert!(
        (p.x - 0.001).abs() < 1e-6 && (p.y - 0.0011).abs() < 1e-6,
        "{p}"
    );
}

#[test]
fn png_alpha_is_straight_in_the_file_and_premultiplied_in_the_film() {
    let dir = TestDir::new("pngalpha");
    let path = dir.join("a.png");
    let pixels = vec![
        Vec4::new(0.5, 0.25, 0.1, 0.5), // half-covered (1, 0.5, 0.2)
        Vec4::new(0.0, 0.0, 0.0, 0.0),  // empty
        Vec4::new(0.2, 0.2, 0.2, 1.0),  // opaque
        Vec4::new(0.3, 0.0, 0.0, 0.0),  // glow without coverage: not representable
    ];
    let film = Film::from_pixels(2, 2, pixels.clone()).unwrap();
    let options = PngOptions {
        alpha: true,
        ..PngOptions::default()
    };
    write_png(&film, &path, &options).unwrap();

    let raw = ::image::open(&path).unwrap().into_rgba8();
    assert_eq!(raw.get_pixel(0, 0).0, [255, 188, 124, 128]);
    assert_eq!(raw.get_pixel(1, 0).0, [0, 0, 0, 0]);
    assert_eq!(raw.get_pixel(0, 1).0[3], 255);
    assert_eq!(raw.get_pixel(1, 1).0, [0, 0, 0, 0]);

    let back = read_png(&path).unwrap();
    let p = back.pixel(0, 0);
    assert!((p.w - 128.0 / 255.0).abs() < 1e-6);
    assert!((p.x / p.w - 1.0).abs() < 1e-6, "{p}");
    assert_eq!(back.pixel(1, 0), Vec4::ZERO);
    assert!((back.pixel(0, 1) - pixels[2]).abs().max_element() < 2e-3);

    // Without alpha the file is RGB, the colour over black.
    write_png(&film, &path, &PngOptions::default()).unwrap();
    let raw = ::image::open(&path).unwrap();
    assert_eq!(raw.color(), ::image::ColorType::Rgb8);
    assert_eq!(raw.into_rgb8().get_pixel(0, 0).0, [188, 137, 89]);
}

#[test]
fn png_exposure_plus_one_doubles() {
    let dir = TestDir::new("pngexposure");
    let film = test_film(32, 8);
    let doubled = Film::from_pixels(
        32,
        8,
        film.pixels()
            .iter()
            .map(|p| (p.truncate() * 2.0).extend(p.w))
            .collect(),
    )
    .unwrap();
    for bit_depth in [PngDepth::Eight, PngDepth::Sixteen] {
        let exposed = dir.join("exposed.png");
        let plain = dir.join("plain.png");
        let options = PngOptions {
            bit_depth,
            exposure: 1.0,
            alpha: false,
        };
        write_png(&film, &exposed, &options).unwrap();
        let options = PngOptions {
            exposure: 0.0,
            ..options
        };
        write_png(&doubled, &plain, &options).unwrap();
        assert_eq!(fs::read(&exposed).unwrap(), fs::read(&plain).unwrap());
    }
    // A mid grey at -1 stop reads back as half of it (exposure is not undone).
    let grey = Film::from_pixels(1, 1, vec![Vec4::new(0.4, 0.4, 0.4, 1.0)]).unwrap();
    let path = dir.join("grey.png");
    let options = PngOptions {
        bit_depth: PngDepth::Sixteen,
        exposure: -1.0,
        alpha: false,
    };
    write_png(&grey, &path, &options).unwrap();
    assert!((read_png(&path).unwrap().pixel(0, 0).x - 0.2).abs() < 1e-5);
}

#[test]
fn png_bad_exposure_is_refused() {
    let dir = TestDir::new("pngbadexposure");
    let film = Film::new(2, 2).unwrap();
    for exposure in [f32::NAN, f32::INFINITY, 65.0, -100.0] {
        let options = PngOptions {
            exposure,
            ..PngOptions::default()
        };
        let error = write_png(&film, &dir.join("x.png"), &options).unwrap_err();
        assert!(matches!(error, ImageError::BadExposure { .. }), "{error}");
    }
    assert!(dir.names().is_empty());
}

#[test]
fn png_reads_grey_and_grey_alpha() {
    let dir = TestDir::new("pnggrey");
    let path = dir.join("grey.png");
    ::image::GrayImage::from_raw(2, 1, vec![0, 188])
        .unwrap()
        .save(&path)
        .unwrap();
    let film = read_png(&path).unwrap();
    assert_eq!(film.pixel(0, 0), Vec4::new(0.0, 0.0, 0.0, 1.0));
    let p = film.pixel(1, 0);
    assert!((p.x - srgb_decode(188.0 / 255.0)).abs() < 1e-6 && p.x == p.z && p.w == 1.0);
}

#[test]
fn png_reader_errors_name_the_file() {
    let dir = TestDir::new("pngerrors");
    let missing = dir.join("missing.png");
    let error = read_png(&missing).unwrap_err();
    assert!(
        error
            .to_string()
            .starts_with(&missing.display().to_string()),
        "{error}"
    );
    assert!(matches!(error, ImageError::Io { .. }));
    let junk = dir.join("junk.png");
    fs::write(&junk, b"not a png at all").unwrap();
    let error = read_png(&junk).unwrap_err();
    assert!(matches!(error, ImageError::Png { .. }), "{error}");
    assert!(error.to_string().starts_with(&junk.display().to_string()));
    assert_eq!(error.path(), junk.as_path());
}

// ---------------------------------------------------------------------------------------------
// Non-finite pixels

#[test]
fn non_finite_pixels_are_refused_and_nothing_is_written() {
    let dir = TestDir::new("nonfinite");
    let mut film = test_film(8, 4);
    film.set_pixel(5, 2, Vec4::new(0.1, f32::NAN, 0.0, 1.0));
    film.set_pixel(1, 3, Vec4::new(f32::INFINITY, 0.0, 0.0, 1.0));
    let png = dir.join("frame_0001.png");
    let error = write_png(&film, &png, &PngOptions::default()).unwrap_err();
    let message = error.to_string();
    assert!(
        matches!(error, ImageError::NonFinitePixel { x: 5, y: 2, .. }),
        "{message}"
    );
    assert!(message.starts_with(&png.display().to_string()), "{message}");
    assert!(
        message.contains("(5, 2)") && message.contains("NaN"),
        "{message}"
    );
    let exr = dir.join("frame_0001.exr");
    let error = write_exr(&film, &exr, &ExrOptions::default()).unwrap_err();
    assert!(matches!(
        error,
        ImageError::NonFinitePixel { x: 5, y: 2, .. }
    ));
    assert!(dir.names().is_empty(), "{:?}", dir.names());
}

#[test]
fn non_finite_layer_values_are_refused_when_written() {
    let dir = TestDir::new("nonfinitelayer");
    let mut film = test_film(4, 4);
    let depth = film.add_layer("depth", &["Z"]);
    depth.data[4 * 2 + 3] = f32::INFINITY;
    let path = dir.join("f.exr");
    let error = write_exr(&film, &path, &ExrOptions::default()).unwrap_err();
    let message = error.to_string();
    assert!(
        matches!(
            &error,
            ImageError::NonFiniteLayer { layer, x: 3, y: 2, channel, .. }
                if layer == "depth" && channel == "Z"
        ),
        "{message}"
    );
    assert!(dir.names().is_empty());
    // Without the layers the beauty pass is fine, and so is the PNG.
    let no_layers = ExrOptions {
        layers: false,
        ..ExrOptions::default()
    };
    write_exr(&film, &path, &no_layers).unwrap();
    write_png(&film, &dir.join("f.png"), &PngOptions::default()).unwrap();
}

// ---------------------------------------------------------------------------------------------
// EXR

fn film_with_layers(width: u32, height: u32) -> Film {
    let mut film = test_film(width, height);
    let mut rand = noise(3);
    for p in film.pixels_mut() {
        p.w = rand();
    }
    let albedo = film.add_layer("albedo", &["R", "G", "B"]);
    for v in &mut albedo.data {
        *v = rand();
    }
    let depth = film.add_layer("depth", &["Z"]);
    for (i, v) in depth.data.iter_mut().enumerate() {
        *v = 1.0 + i as f32 * 0.001_234_5;
    }
    let id = film.add_layer("id", &["id"]);
    for (i, v) in id.data.iter_mut().enumerate() {
        *v = (i * 977 % 100_003) as f32;
    }
    // Channel names that sort differently from their order.
    let normal = film.add_layer("normal", &["Z", "Y", "X"]);
    for v in &mut normal.data {
        *v = rand() * 2.0 - 1.0;
    }
    film
}

#[test]
fn exr_float_round_trip_is_exact_with_layers() {
    let dir = TestDir::new("exrfloat");
    let film = film_with_layers(37, 19);
    let path = dir.join("frame_0001.exr");
    let options = ExrOptions {
        precision: ExrPrecision::Float,
        layers: true,
    };
    write_exr(&film, &path, &options).unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!(back, film);
    assert_eq!(back.layers()[3].channels, ["Z", "Y", "X"]);
    assert!(dir.leftovers().is_empty());
}

#[test]
fn exr_half_round_trip_to_half_precision() {
    let dir = TestDir::new("exrhalf");
    let film = film_with_layers(37, 19);
    let path = dir.join("frame.exr");
    write_exr(&film, &path, &ExrOptions::default()).unwrap();
    let back = read_exr(&path).unwrap();
    let half = |v: f32| f16::from_f32(v.clamp(-65504.0, 65504.0)).to_f32();
    for (a, b) in film.pixels().iter().zip(back.pixels()) {
        for c in 0..4 {
            assert_eq!(half(a[c]), b[c], "{a} {b}");
            // Half keeps 11 significant bits.
            if a[c].abs() < 65504.0 {
                assert!((a[c] - b[c]).abs() <= a[c].abs() * 4.9e-4 + 6e-8, "{a} {b}");
            }
        }
    }
    // 1e9 saturates to the largest half instead of becoming infinite.
    assert_eq!(back.pixel(10, 0).x, 65504.0);
    assert_eq!(back.layers().len(), 4);
    for (a, b) in film.layers().iter().zip(back.layers()) {
        assert_eq!((&a.name, &a.channels), (&b.name, &b.channels));
        for (i, (x, y)) in a.data.iter().zip(&b.data).enumerate() {
            let channel = &a.channels[i % a.channel_count()];
            if channel == "Z" && a.name == "depth" || channel == "id" {
                assert_eq!(x, y, "{} is always float", a.name);
            } else {
                assert_eq!(half(*x), *y);
            }
        }
    }
}

#[test]
fn exr_without_layers_has_only_rgba() {
    let dir = TestDir::new("exrnolayers");
    let film = film_with_layers(8, 8);
    let path = dir.join("f.exr");
    let options = ExrOptions {
        precision: ExrPrecision::Float,
        layers: false,
    };
    write_exr(&film, &path, &options).unwrap();
    let back = read_exr(&path).unwrap();
    assert!(back.layers().is_empty());
    assert_eq!(back.pixels(), film.pixels());
}

#[test]
fn exr_channel_names_follow_the_convention() {
    let dir = TestDir::new("exrnames");
    let film = film_with_layers(4, 4);
    let path = dir.join("f.exr");
    write_exr(&film, &path, &ExrOptions::default()).unwrap();
    let meta = exr::meta::MetaData::read_from_file(&path, true).unwrap();
    assert_eq!(meta.headers.len(), 1);
    let header = &meta.headers[0];
    let names: Vec<String> = header
        .channels
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    assert_eq!(
        names,
        [
            "A", "B", "G", "R", "albedo.B", "albedo.G", "albedo.R", "depth.Z", "id.id", "normal.X",
            "normal.Y", "normal.Z"
        ]
    );
    let types: Vec<_> = header.channels.list.iter().map(|c| c.sample_type).collect();
    use exr::prelude::SampleType::{F16, F32};
    assert_eq!(
        types,
        [F16, F16, F16, F16, F16, F16, F16, F32, F32, F16, F16, F16]
    );
    assert_eq!(header.compression, EXR_COMPRESSION);
}

#[test]
fn exr_reads_foreign_files() {
    let dir = TestDir::new("exrforeign");
    // RGB without alpha, written by the exr crate's own one-liner.
    let path = dir.join("rgb.exr");
    exr::prelude::write_rgb_file(&path, 3, 2, |x, y| (x as f32, y as f32, 0.5_f32)).unwrap();
    let film = read_exr(&path).unwrap();
    assert_eq!(film.pixel(2, 1), Vec4::new(2.0, 1.0, 0.5, 1.0));
    assert!(film.layers().is_empty());

    // Dotted channels without the order attribute: grouped, RGBA first; a bare Z is not read.
    use exr::prelude::{AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer};
    let n = 6;
    let channel = |name: &str, v: f32| AnyChannel::new(name, FlatSamples::F32(vec![v; n]));
    let channels = vec![
        channel("R", 1.0),
        channel("G", 2.0),
        channel("B", 3.0),
        channel("Z", 9.0),
        channel("diffuse.A", 4.0),
        channel("diffuse.R", 5.0),
        channel("diffuse.B", 6.0),
        channel("diffuse.G", 7.0),
        channel("light.key.Y", 8.0),
        channel("bad name.X", 8.0),
    ];
    let image = Image::from_layer(Layer::new(
        (3, 2),
        exr::prelude::LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(channels.into()),
    ));
    let path = dir.join("dotted.exr");
    image.write().to_file(&path).unwrap();
    let film = read_exr(&path).unwrap();
    assert_eq!(film.pixel(0, 0), Vec4::new(1.0, 2.0, 3.0, 1.0));
    let names: Vec<_> = film.layers().iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["diffuse", "light.key"]);
    let diffuse = film.layer("diffuse").unwrap();
    assert_eq!(diffuse.channels, ["R", "G", "B", "A"]);
    assert_eq!(diffuse.pixel(5), &[5.0, 7.0, 6.0, 4.0]);
    assert_eq!(film.layer("light.key").unwrap().pixel(0), &[8.0]);
}

#[test]
fn exr_reader_errors_name_the_file() {
    let dir = TestDir::new("exrerrors");
    let missing = dir.join("missing.exr");
    let error = read_exr(&missing).unwrap_err();
    assert!(
        error
            .to_string()
            .starts_with(&missing.display().to_string()),
        "{error}"
    );
    let junk = dir.join("junk.exr");
    fs::write(&junk, b"not an exr").unwrap();
    let error = read_exr(&junk).unwrap_err();
    assert!(matches!(error, ImageError::Exr { .. }), "{error}");
    // A file without colour channels.
    use exr::prelude::{AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer};
    let image = Image::from_layer(Layer::new(
        (2, 2),
        exr::prelude::LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(vec![AnyChannel::new("Y", FlatSamples::F32(vec![0.5; 4]))].into()),
    ));
    let luma = dir.join("luma.exr");
    image.write().to_file(&luma).unwrap();
    let error = read_exr(&luma).unwrap_err();
    assert!(matches!(error, ImageError::Unsupported { .. }), "{error}");
}

#[test]
fn outputs_are_deterministic() {
    let dir = TestDir::new("deterministic");
    let film = film_with_layers(64, 40);
    let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
    write_exr(&film, &a, &ExrOptions::default()).unwrap();
    write_exr(&film.clone(), &b, &ExrOptions::default()).unwrap();
    assert_eq!(fs::read(&a).unwrap(), fs::read(&b).unwrap());
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    write_png(&film, &a, &PngOptions::default()).unwrap();
    write_png(&film, &b, &PngOptions::default()).unwrap();
    assert_eq!(fs::read(&a).unwrap(), fs::read(&b).unwrap());
}

// ---------------------------------------------------------------------------------------------
// Atomic writes

#[test]
fn missing_folder_is_an_error_and_not_created() {
    let dir = TestDir::new("missing");
    let path = dir.join("out").join("frame_0001.png");
    let film = test_film(4, 4);
    let error = write_png(&film, &path, &PngOptions::default()).unwrap_err();
    assert!(
        matches!(&error, ImageError::MissingFolder { folder, .. } if folder == &dir.join("out")),
        "{error}"
    );
    let message = error.to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "{message}"
    );
    assert!(message.contains("does not exist"), "{message}");
    let error = write_exr(&film, &path, &ExrOptions::default()).unwrap_err();
    assert!(matches!(error, ImageError::MissingFolder { .. }));
    assert!(dir.names().is_empty());
}

#[test]
fn existing_file_is_replaced_only_on_success() {
    let dir = TestDir::new("replace");
    let path = dir.join("frame.png");
    fs::write(&path, b"old frame").unwrap();

    // A refused film leaves the old file alone.
    let mut bad = test_film(4, 4);
    bad.set_pixel(0, 0, Vec4::splat(f32::NAN));
    assert!(write_png(&bad, &path, &PngOptions::default()).is_err());
    assert_eq!(fs::read(&path).unwrap(), b"old frame");

    // A good one replaces it whole.
    let film = test_film(4, 4);
    write_png(&film, &path, &PngOptions::default()).unwrap();
    assert_eq!(read_png(&path).unwrap().width(), 4);
    assert_eq!(dir.names(), ["frame.png"]);

    let exr = dir.join("frame.exr");
    fs::write(&exr, b"old").unwrap();
    write_exr(&film, &exr, &ExrOptions::default()).unwrap();
    assert_eq!(read_exr(&exr).unwrap().width(), 4);
    assert_eq!(dir.names(), ["frame.exr", "frame.png"]);
}

#[test]
fn failed_rename_removes_the_temporary_file() {
    let dir = TestDir::new("renamefail");
    // The destination is a non-empty folder: the temporary file is written, the rename fails.
    let path = dir.join("frame.png");
    fs::create_dir(&path).unwrap();
    fs::write(path.join("keep"), b"x").unwrap();
    let film = test_film(4, 4);
    let error = write_png(&film, &path, &PngOptions::default()).unwrap_err();
    assert!(matches!(error, ImageError::Io { .. }), "{error}");
    assert!(error.to_string().contains("rename"), "{error}");
    assert_eq!(dir.names(), ["frame.png"]);
    assert_eq!(fs::read(path.join("keep")).unwrap(), b"x");
    let error = write_exr(&film, &path, &ExrOptions::default()).unwrap_err();
    assert!(matches!(error, ImageError::Io { .. }), "{error}");
    assert_eq!(dir.names(), ["frame.png"]);
}

#[test]
fn parent_that_is_a_file_is_an_error() {
    let dir = TestDir::new("parentfile");
    fs::write(dir.join("out"), b"").unwrap();
    let path = dir.join("out").join("f.png");
    let error = write_png(&test_film(2, 2), &path, &PngOptions::default()).unwrap_err();
    assert!(error.to_string().contains("not a folder"), "{error}");
}

#[cfg(unix)]
#[test]
fn read_only_folder_fails_and_leaves_nothing() {
    use std::os::unix::fs::PermissionsExt;
    let dir = TestDir::new("readonly");
    let folder = dir.join("ro");
    fs::create_dir(&folder).unwrap();
    fs::set_permissions(&folder, fs::Permissions::from_mode(0o555)).unwrap();
    // Root ignores permissions; there the check says nothing.
    let probe = folder.join("probe");
    let enforced = fs::write(&probe, b"").is_err();
    let _ = fs::remove_file(&probe);
    if enforced {
        let path = folder.join("f.png");
        let error = write_png(&test_film(2, 2), &path, &PngOptions::default()).unwrap_err();
        assert!(matches!(error, ImageError::Io { .. }), "{error}");
        assert!(error.to_string().contains("temporary file"), "{error}");
        assert_eq!(fs::read_dir(&folder).unwrap().count(), 0);
    }
    fs::set_permissions(&folder, fs::Permissions::from_mode(0o755)).unwrap();
}

#[test]
fn concurrent_writes_to_one_folder_do_not_collide() {
    let dir = TestDir::new("concurrent");
    let film = test_film(16, 16);
    std::thread::scope(|scope| {
        for t in 0..4 {
            let (dir, film) = (&dir, &film);
            scope.spawn(move || {
                for i in 0..5 {
                    let path = dir.join(&format!("f{t}_{i}.png"));
                    write_png(film, &path, &PngOptions::default()).unwrap();
                    // All threads also hammer one shared name.
                    write_png(film, &dir.join("shared.png"), &PngOptions::default()).unwrap();
                }
            });
        }
    });
    assert_eq!(dir.names().len(), 21);
    assert!(dir.leftovers().is_empty());
    assert_eq!(read_png(&dir.join("shared.png")).unwrap().width(), 16);
}

#[test]
fn relative_path_without_folder_writes_to_the_current_folder() {
    // Path::parent of "x.png" is "": the writer uses "." for the temporary file.
    let name = format!("inbetween-image-test-{}.png", std::process::id());
    let path = Path::new(&name);
    write_png(&test_film(2, 2), path, &PngOptions::default()).unwrap();
    assert!(path.exists());
    fs::remove_file(path).unwrap();
}

// ---------------------------------------------------------------------------------------------
// Timing (run with `cargo test --release --lib output::image -- --ignored --nocapture`)

fn render_like_film(width: u32, height: u32) -> Film {
    // Smooth shading, hard edges and sampling noise, like a path-traced frame.
    let mut rand = noise(11);
    let mut film = Film::new(width, height).unwrap();
    for (y, row) in film.rows_mut().enumerate() {
        for (x, p) in row.iter_mut().enumerate() {
            let (u, v) = (x as f32 / width as f32, y as f32 / height as f32);
            let d = ((u - 0.5).powi(2) + (v - 0.5).powi(2)).sqrt();
            let base = if d < 0.3 {
                Vec4::new(0.8 * (1.0 - d), 0.3, 0.1 + u, 1.0)
            } else {
                Vec4::new(0.05, 0.07, 0.1 + 0.2 * v, 1.0)
            };
            let n = 1.0 + 0.1 * (rand() - 0.5);
            *p = (base.truncate() * n).extend(1.0);
        }
    }
    film
}

/// Mean milliseconds of `runs` calls of `f` after one warm-up call.
fn mean_ms(runs: u32, f: &mut dyn FnMut()) -> f64 {
    f();
    let start = Instant::now();
    for _ in 0..runs {
        f();
    }
    start.elapsed().as_secs_f64() * 1000.0 / f64::from(runs)
}

fn kib(path: &Path) -> u64 {
    fs::metadata(path).map(|m| m.len() / 1024).unwrap_or(0)
}

#[test]
#[ignore = "timing: run explicitly with --ignored --nocapture"]
fn timing_1280x720() {
    let dir = TestDir::new("timing");
    let film = render_like_film(1280, 720);
    let png = dir.join("f8.png");
    let ms = mean_ms(5, &mut || {
        write_png(&film, &png, &PngOptions::default()).unwrap()
    });
    println!("write_png 8-bit RGB        {ms:6.1} ms {:6} KiB", kib(&png));
    let png16 = dir.join("f16.png");
    let options = PngOptions {
        bit_depth: PngDepth::Sixteen,
        ..PngOptions::default()
    };
    let ms = mean_ms(5, &mut || write_png(&film, &png16, &options).unwrap());
    println!(
        "write_png 16-bit RGB       {ms:6.1} ms {:6} KiB",
        kib(&png16)
    );
    let exr = dir.join("fh.exr");
    let ms = mean_ms(5, &mut || {
        write_exr(&film, &exr, &ExrOptions::default()).unwrap()
    });
    println!("write_exr half RGBA        {ms:6.1} ms {:6} KiB", kib(&exr));
    let exrf = dir.join("ff.exr");
    let options = ExrOptions {
        precision: ExrPrecision::Float,
        layers: true,
    };
    let ms = mean_ms(5, &mut || write_exr(&film, &exrf, &options).unwrap());
    println!(
        "write_exr float RGBA       {ms:6.1} ms {:6} KiB",
        kib(&exrf)
    );
    let ms = mean_ms(5, &mut || {
        drop(encode_png(&film, &PngOptions::default()).unwrap())
    });
    println!("  of which encoding 8-bit  {ms:6.1} ms (the rest: file, fsync, rename)");
    let ms = mean_ms(5, &mut || {
        drop(encode_exr(&film, &ExrOptions::default()).unwrap())
    });
    println!("  of which encoding half   {ms:6.1} ms");
    let ms = mean_ms(5, &mut || drop(read_png(&png).unwrap()));
    println!("read_png 8-bit             {ms:6.1} ms");
    let ms = mean_ms(5, &mut || drop(read_exr(&exr).unwrap()));
    println!("read_exr half              {ms:6.1} ms");

    // The sRGB step of the 8-bit writer: formula against table.
    let mut sum = 0u64;
    let ms = mean_ms(5, &mut || {
        for p in film.pixels() {
            for c in 0..3 {
                sum += u64::from(encode_channel(p[c], 255.0));
            }
        }
    });
    println!("sRGB 8-bit, powf formula   {ms:6.1} ms");
    let ms = mean_ms(5, &mut || {
        for p in film.pixels() {
            for c in 0..3 {
                sum += u64::from(encode_channel_8(p[c]));
            }
        }
    });
    println!("sRGB 8-bit, bucket table   {ms:6.1} ms");
    std::hint::black_box(sum);

    // Alternatives considered: PNG deflate levels.
    let raw: Vec<u8> = film
        .pixels()
        .iter()
        .flat_map(|p| [0, 1, 2].map(|c| encode_channel_8(p[c])))
        .collect();
    for (label, compression) in [
        ("Fast (chosen)", CompressionType::Fast),
        ("Default", CompressionType::Default),
        ("Best", CompressionType::Best),
    ] {
        let mut len = 0;
        let ms = mean_ms(3, &mut || {
            let mut bytes = Vec::new();
            PngEncoder::new_with_quality(&mut bytes, compression, FilterType::Adaptive)
                .write_image(&raw, 1280, 720, ::image::ExtendedColorType::Rgb8)
                .unwrap();
            len = bytes.len();
        });
        println!(
            "png deflate {label:<14} {ms:6.1} ms {:6} KiB (encode only)",
            len / 1024
        );
    }

    // Alternatives considered: EXR compressions, on a noisy and on a clean frame.
    let clean = Film::from_pixels(
        1280,
        720,
        film.pixels()
            .iter()
            .enumerate()
            .map(|(i, _)| {
                let (x, y) = ((i % 1280) as f32 / 1280.0, (i / 1280) as f32 / 720.0);
                if (x - 0.5).powi(2) + (y - 0.5).powi(2) < 0.09 {
                    Vec4::new(0.8, 0.3, 0.1, 1.0)
                } else {
                    Vec4::new(0.05, 0.07, 0.1 + 0.2 * y, 1.0)
                }
            })
            .collect(),
    )
    .unwrap();
    for (name, frame) in [("noisy", &film), ("clean", &clean)] {
        for precision in [ExrPrecision::Half, ExrPrecision::Float] {
            for (label, compression, parallel) in [
                ("ZIP16 (chosen)", Compression::ZIP16, false),
                ("ZIP16 parallel", Compression::ZIP16, true),
                ("PIZ", Compression::PIZ, false),
                ("RLE", Compression::RLE, false),
                ("none", Compression::Uncompressed, false),
            ] {
                let path = dir.join("alt.exr");
                let write_ms = mean_ms(3, &mut || {
                    let pixels = frame.pixels();
                    let channels: Vec<AnyChannel<FlatSamples>> = ["R", "G", "B", "A"]
                        .iter()
                        .enumerate()
                        .map(|(c, n)| {
                            AnyChannel::new(*n, samples(pixels.iter().map(|p| p[c]), precision))
                        })
                        .collect();
                    let encoding = Encoding {
                        compression,
                        blocks: Blocks::ScanLines,
                        line_order: LineOrder::Increasing,
                    };
                    let image = exr::prelude::Image::from_layer(exr::prelude::Layer::new(
                        (1280, 720),
                        LayerAttributes::default(),
                        encoding,
                        AnyChannels::sort(channels.into()),
                    ));
                    let mut bytes = Cursor::new(Vec::new());
                    let writer = image.write();
                    let writer = if parallel {
                        writer
                    } else {
                        writer.non_parallel()
                    };
                    writer.to_buffered(&mut bytes).unwrap();
                    fs::write(&path, bytes.into_inner()).unwrap();
                });
                let read_ms = mean_ms(3, &mut || drop(read_exr(&path).unwrap()));
                println!(
                    "exr {name} {precision:?} {label:<15} write {write_ms:6.1} ms  read \
                     {read_ms:5.1} ms {:6} KiB",
                    kib(&path)
                );
            }
        }
    }
}
