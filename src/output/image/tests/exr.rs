//! Tests of EXR files: float and half round trips with layers, channel names, foreign files,
//! errors, and deterministic output.

use ::exr::prelude::{WritableImage, f16};

use super::*;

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
    let meta = ::exr::meta::MetaData::read_from_file(&path, true).unwrap();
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
    use ::exr::prelude::SampleType::{F16, F32};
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
    ::exr::prelude::write_rgb_file(&path, 3, 2, |x, y| (x as f32, y as f32, 0.5_f32)).unwrap();
    let film = read_exr(&path).unwrap();
    assert_eq!(film.pixel(2, 1), Vec4::new(2.0, 1.0, 0.5, 1.0));
    assert!(film.layers().is_empty());

    // Dotted channels without the order attribute: grouped, RGBA first; a bare Z is not read.
    use ::exr::prelude::{AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer};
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
        ::exr::prelude::LayerAttributes::default(),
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
    use ::exr::prelude::{AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer};
    let image = Image::from_layer(Layer::new(
        (2, 2),
        ::exr::prelude::LayerAttributes::default(),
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
