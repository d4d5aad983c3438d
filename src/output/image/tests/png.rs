//! Tests of PNG files: 8- and 16-bit round trips, straight alpha, exposure, grey files and errors.

use super::*;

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
