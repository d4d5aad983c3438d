//! Timings of the writers and their parts (ignored; run with `--ignored --nocapture`).

use std::io::Cursor;
use std::time::Instant;

use ::exr::prelude::{
    AnyChannel, AnyChannels, Blocks, Compression, Encoding, FlatSamples, LayerAttributes,
    LineOrder, WritableImage,
};
use ::image::ImageEncoder;
use ::image::codecs::png::{CompressionType, FilterType, PngEncoder};

use super::*;
use crate::output::image::exr::{encode_exr, samples};
use crate::output::image::png::{encode_channel, encode_channel_8, encode_png};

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
        drop(encode_png(&film, &PngOptions::default(), &Metadata::new()).unwrap())
    });
    println!("  of which encoding 8-bit  {ms:6.1} ms (the rest: file, fsync, rename)");
    let ms = mean_ms(5, &mut || {
        drop(encode_exr(&film, &ExrOptions::default(), &Metadata::new()).unwrap())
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
                    let image = ::exr::prelude::Image::from_layer(::exr::prelude::Layer::new(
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
