//! Tests of metadata: the key and value rules, round trips through PNG text chunks and EXR
//! attributes (order, awkward characters, pixels untouched, deterministic bytes), foreign files.

use ::image::ImageEncoder;
use ::image::codecs::png::{CompressionType, FilterType, PngEncoder};

use ::exr::prelude::WritableImage;

use super::*;
use crate::output::image::exr::encode_exr;
use crate::output::image::exr_header::read_first_header;
use crate::output::image::png::encode_png;

/// Pairs with spaces, `=`, Latin-1 and other non-ASCII characters, mixing tEXt and iTXt values.
fn awkward() -> Metadata {
    let mut meta = Metadata::new();
    for (k, v) in [
        (
            "inbetween:scene_hash",
            "sha256:9f86d081884c7d659a2feaa0c55ad015",
        ),
        ("inbetween:frame", "12"),
        (
            "inbetween:settings",
            "samples=16 depth=5 filter=tent(1.0) a=b=c",
        ),
        ("inbetween:version", "0.1.0"),
        ("key with spaces = and equals", "  value with  spaces  "),
        ("café crème", "naïve façade, £5 ±1°"), // Latin-1: tEXt
        ("inbetween:title", "Drehung → 90° 回転 🎬"), // not Latin-1: iTXt
        ("inbetween:multiline", "line 1\nline 2\ttab\r\n"), // control characters
        ("inbetween:empty", ""),
        ("inbetween:last", "ü"),
    ] {
        meta.insert(k, v).unwrap();
    }
    meta
}

fn pairs(meta: &Metadata) -> Vec<(String, String)> {
    meta.iter()
        .map(|(k, v)| (k.to_owned(), v.to_owned()))
        .collect()
}

/// The chunk types of a PNG, in order.
fn png_chunks(bytes: &[u8]) -> Vec<String> {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let mut chunks = Vec::new();
    let mut i = 8;
    while i < bytes.len() {
        let length = u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
        chunks.push(String::from_utf8_lossy(&bytes[i + 4..i + 8]).into_owned());
        i += 12 + length;
    }
    assert_eq!(i, bytes.len());
    chunks
}

// ---------------------------------------------------------------------------------------------
// The type

#[test]
fn keys_that_both_formats_hold_are_accepted() {
    let mut meta = Metadata::new();
    let long = "k".repeat(MAX_METADATA_KEY_CHARS);
    for key in [
        "inbetween:frame",
        "a",
        "two words",
        "a = b",
        "~!@#$%^&*()_+{}|:\"<>?`-=[]\\;',./",
        "ÿ¡éÀ",
        long.as_str(),
        "Software", // a PNG keyword, not an EXR name (those are lower case)
        "Owner",
    ] {
        assert_eq!(check_key(key), Ok(()), "{key:?}");
        meta.insert(key, "v").unwrap();
    }
    assert_eq!(meta.len(), 9);
}

#[test]
fn keys_that_a_format_cannot_hold_are_refused_with_the_reason() {
    let too_long = "k".repeat(MAX_METADATA_KEY_CHARS + 1);
    for (key, reason) in [
        ("", "empty"),
        (too_long.as_str(), "80 characters"),
        (" lead", "space"),
        ("trail ", "space"),
        ("two  spaces", "space"),
        ("arrow→", "U+2192"),
        ("new\nline", "U+000A"),
        ("tab\there", "U+0009"),
        ("nul\0", "U+0000"),
        ("del\u{7f}", "U+007F"),
        ("nbsp\u{a0}", "U+00A0"), // Latin-1 but not printable in a PNG keyword
        ("c1\u{85}", "U+0085"),
        ("owner", "standard EXR"),
        ("comments", "standard EXR"),
        ("software", "standard EXR"),
        ("channels", "standard EXR"),
        ("dataWindow", "standard EXR"),
        (EXR_LAYER_ORDER_ATTRIBUTE, "standard EXR"),
    ] {
        let error = check_key(key).unwrap_err();
        let message = error.to_string();
        assert!(matches!(error, MetadataError::BadKey { .. }), "{key:?}");
        assert!(message.contains(reason), "{key:?}: {message}");
        assert!(message.contains(&format!("{key:?}")), "{message}");
        let mut meta = Metadata::new();
        assert_eq!(meta.insert(key, "v").unwrap_err(), error);
        assert!(meta.is_empty());
    }
}

#[test]
fn values_with_nul_or_too_long_are_refused_and_leave_the_metadata_as_it_was() {
    let mut meta = Metadata::new();
    meta.insert("k", "old").unwrap();
    let error = meta.insert("k", "a\0b").unwrap_err();
    assert!(matches!(error, MetadataError::BadValue { .. }), "{error}");
    assert!(error.to_string().contains("NUL"), "{error}");
    let huge = "x".repeat(MAX_METADATA_VALUE_BYTES + 1);
    assert!(matches!(
        meta.insert("k", huge).unwrap_err(),
        MetadataError::BadValue { .. }
    ));
    assert_eq!(meta.get("k"), Some("old"));
    // The limit is in UTF-8 bytes, and itself allowed.
    meta.insert("k", "x".repeat(MAX_METADATA_VALUE_BYTES))
        .unwrap();
    let over = "é".repeat(MAX_METADATA_VALUE_BYTES / 2 + 1);
    assert!(meta.insert("k", over).is_err());
}

#[test]
fn insert_replaces_in_place_and_order_matters() {
    let mut meta = Metadata::new();
    assert_eq!(meta.insert("b", "1").unwrap(), None);
    assert_eq!(meta.insert("a", "2").unwrap(), None);
    assert_eq!(meta.insert("c", "3").unwrap(), None);
    assert_eq!(meta.insert("a", "4").unwrap(), Some("2".to_owned()));
    let expected = [("b", "1"), ("a", "4"), ("c", "3")];
    assert_eq!(meta.iter().collect::<Vec<_>>(), expected);
    assert_eq!((&meta).into_iter().collect::<Vec<_>>(), expected);
    assert_eq!(meta.get("a"), Some("4"));
    assert_eq!(meta.get("A"), None);

    let mut other = Metadata::new();
    for (k, v) in [("a", "4"), ("b", "1"), ("c", "3")] {
        other.insert(k, v).unwrap();
    }
    assert_ne!(meta, other, "same pairs, another order");
    assert_eq!(other.remove("a"), Some("4".to_owned()));
    assert_eq!(other.remove("a"), None);
    assert_eq!(other.iter().collect::<Vec<_>>(), [("b", "1"), ("c", "3")]);
}

// ---------------------------------------------------------------------------------------------
// PNG

#[test]
fn png_metadata_round_trips_in_order() {
    let dir = TestDir::new("pngmeta");
    let film = test_film(20, 10);
    let meta = awkward();
    for options in [
        PngOptions::default(),
        PngOptions {
            bit_depth: PngDepth::Sixteen,
            alpha: true,
            exposure: 1.5,
        },
    ] {
        let path = dir.join("frame_0012.png");
        write_png_with_metadata(&film, &path, &options, &meta).unwrap();
        let back = read_png_metadata(&path).unwrap();
        assert_eq!(pairs(&back), pairs(&meta));
        assert_eq!(back, meta);
        // Pixels: the same film as without metadata.
        let plain = dir.join("plain.png");
        write_png(&film, &plain, &options).unwrap();
        assert_eq!(read_png(&path).unwrap(), read_png(&plain).unwrap());
        assert!(read_png_metadata(&plain).unwrap().is_empty());
    }
    assert!(dir.leftovers().is_empty());
}

#[test]
fn png_metadata_is_one_text_chunk_per_pair_before_the_image_data() {
    let film = test_film(8, 4);
    let meta = awkward();
    let bytes = encode_png(&film, &PngOptions::default(), &meta).unwrap();
    let chunks = png_chunks(&bytes);
    let text: Vec<&str> = chunks
        .iter()
        .map(String::as_str)
        .filter(|c| matches!(*c, "tEXt" | "zTXt" | "iTXt"))
        .collect();
    // Latin-1 values in tEXt, the one with an arrow and CJK in iTXt, in the pairs' order.
    let expected: Vec<&str> = meta
        .iter()
        .map(|(_, v)| {
            if v.chars().all(|c| (c as u32) < 256) {
                "tEXt"
            } else {
                "iTXt"
            }
        })
        .collect();
    assert_eq!(text, expected);
    assert_eq!(text.iter().filter(|c| **c == "iTXt").count(), 1);
    let first_idat = chunks.iter().position(|c| c == "IDAT").unwrap();
    assert_eq!(&chunks[..1], ["IHDR"]);
    assert_eq!(chunks[1..first_idat].len(), meta.len());
    assert_eq!(chunks.last().unwrap(), "IEND");
    // The keyword and Latin-1 text are in the bytes as Latin-1 (one byte per character).
    let latin1: Vec<u8> = "café crème\0naïve façade, £5 ±1°"
        .chars()
        .map(|c| c as u8)
        .collect();
    assert!(bytes.windows(latin1.len()).any(|w| w == latin1));
    // The iTXt text as UTF-8.
    let utf8 = "Drehung → 90° 回転 🎬".as_bytes();
    assert!(bytes.windows(utf8.len()).any(|w| w == utf8));
}

/// The writer before metadata: the image crate's encoder, 16-bit samples in native order.
fn png_by_the_image_crate(film: &Film, options: &PngOptions) -> Vec<u8> {
    let encode = |p: Vec4| {
        let (rgb, a) = if options.alpha && p.w > 0.0 {
            (p.truncate() / p.w.min(1.0), p.w.clamp(0.0, 1.0))
        } else if options.alpha {
            (glam::Vec3::ZERO, 0.0)
        } else {
            (p.truncate(), 1.0)
        };
        let rgb = rgb * options.exposure.exp2();
        (rgb, a)
    };
    let mut raw = Vec::new();
    let color = match (options.bit_depth, options.alpha) {
        (PngDepth::Eight, false) => ::image::ExtendedColorType::Rgb8,
        (PngDepth::Eight, true) => ::image::ExtendedColorType::Rgba8,
        (PngDepth::Sixteen, false) => ::image::ExtendedColorType::Rgb16,
        (PngDepth::Sixteen, true) => ::image::ExtendedColorType::Rgba16,
    };
    for &p in film.pixels() {
        let (rgb, a) = encode(p);
        let max = match options.bit_depth {
            PngDepth::Eight => 255.0,
            PngDepth::Sixteen => 65535.0,
        };
        let mut values: Vec<u32> = [rgb.x, rgb.y, rgb.z]
            .iter()
            .map(|&v| (srgb_encode(v.clamp(0.0, 1.0)) * max + 0.5) as u32)
            .collect();
        if options.alpha {
            values.push((a * max + 0.5) as u32);
        }
        for v in values {
            match options.bit_depth {
                PngDepth::Eight => raw.push(v as u8),
                PngDepth::Sixteen => raw.extend_from_slice(&(v as u16).to_ne_bytes()),
            }
        }
    }
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Adaptive)
        .write_image(&raw, film.width(), film.height(), color)
        .unwrap();
    bytes
}

#[test]
fn png_without_metadata_has_the_bytes_of_the_image_crate_encoder() {
    let dir = TestDir::new("pngsame");
    let mut film = test_film(37, 23);
    // Some coverage, for the alpha variants.
    let mut rand = noise(11);
    for p in film.pixels_mut() {
        let a = (rand() * 1.2).min(1.0);
        *p = (p.truncate() * a).extend(a);
    }
    for bit_depth in [PngDepth::Eight, PngDepth::Sixteen] {
        for alpha in [false, true] {
            let options = PngOptions {
                bit_depth,
                alpha,
                exposure: -0.5,
            };
            let reference = png_by_the_image_crate(&film, &options);
            let path = dir.join("f.png");
            write_png(&film, &path, &options).unwrap();
            assert!(
                fs::read(&path).unwrap() == reference,
                "{bit_depth:?} alpha {alpha}"
            );
            write_png_with_metadata(&film, &path, &options, &Metadata::new()).unwrap();
            assert!(fs::read(&path).unwrap() == reference);
            // With metadata, only the text chunks are added: the image data is the same.
            write_png_with_metadata(&film, &path, &options, &awkward()).unwrap();
            let with = fs::read(&path).unwrap();
            let idat = |bytes: &[u8]| {
                let start = bytes.windows(4).position(|w| w == b"IDAT").unwrap() - 4;
                bytes[start..].to_vec()
            };
            assert!(idat(&with) == idat(&reference));
            assert!(with.len() > reference.len());
        }
    }
}

#[test]
fn png_with_metadata_is_deterministic() {
    let dir = TestDir::new("pngmetadet");
    let film = test_film(32, 16);
    let meta = awkward();
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    write_png_with_metadata(&film, &a, &PngOptions::default(), &meta).unwrap();
    write_png_with_metadata(&film.clone(), &b, &PngOptions::default(), &meta.clone()).unwrap();
    assert_eq!(fs::read(&a).unwrap(), fs::read(&b).unwrap());
    // Another order of the same pairs is another file.
    let mut reversed = Metadata::new();
    let all: Vec<_> = meta.iter().collect();
    for (k, v) in all.into_iter().rev() {
        reversed.insert(k, v).unwrap();
    }
    write_png_with_metadata(&film, &b, &PngOptions::default(), &reversed).unwrap();
    assert_ne!(fs::read(&a).unwrap(), fs::read(&b).unwrap());
    assert_eq!(read_png_metadata(&b).unwrap(), reversed);
}

#[test]
fn png_metadata_reader_takes_foreign_text_chunks_in_file_order() {
    let dir = TestDir::new("pngmetaforeign");
    let path = dir.join("foreign.png");
    let mut bytes = Vec::new();
    {
        let mut encoder = ::png::Encoder::new(&mut bytes, 2, 1);
        encoder.set_color(::png::ColorType::Grayscale);
        encoder.set_depth(::png::BitDepth::Eight);
        let mut writer = encoder.write_header().unwrap();
        use ::png::text_metadata::{ITXtChunk, TEXtChunk, ZTXtChunk};
        writer
            .write_text_chunk(&ZTXtChunk::new("Comment", "compressed latin-1 ½"))
            .unwrap();
        writer
            .write_text_chunk(&TEXtChunk::new("Title", "plain"))
            .unwrap();
        let mut itxt = ITXtChunk::new("Author", "Zoë → compressed");
        itxt.compressed = true;
        writer.write_text_chunk(&itxt).unwrap();
        // A keyword Metadata refuses (two spaces): skipped.
        writer
            .write_text_chunk(&TEXtChunk::new("bad  key", "x"))
            .unwrap();
        // A key again: replaces the first value in place.
        writer
            .write_text_chunk(&TEXtChunk::new("Title", "again"))
            .unwrap();
        writer.write_image_data(&[10, 20]).unwrap();
        // After the image data.
        writer
            .write_text_chunk(&TEXtChunk::new("Trailer", "after IDAT"))
            .unwrap();
        writer.finish().unwrap();
    }
    // A text chunk with a broken CRC: the decoder rejects it, the others stay in order.
    let bad = {
        let mut chunk = Vec::new();
        let data = b"Broken\0crc";
        chunk.extend_from_slice(&(data.len() as u32).to_be_bytes());
        chunk.extend_from_slice(b"tEXt");
        chunk.extend_from_slice(data);
        chunk.extend_from_slice(&[0, 0, 0, 0]);
        chunk
    };
    let iend = bytes.len() - 12;
    bytes.splice(iend..iend, bad);
    fs::write(&path, &bytes).unwrap();
    assert!(png_chunks(&bytes).contains(&"zTXt".to_owned()));

    let meta = read_png_metadata(&path).unwrap();
    assert_eq!(
        meta.iter().collect::<Vec<_>>(),
        [
            ("Comment", "compressed latin-1 ½"),
            ("Title", "again"),
            ("Author", "Zoë → compressed"),
            ("Trailer", "after IDAT"),
        ]
    );
}

#[test]
fn png_metadata_reader_errors() {
    let dir = TestDir::new("pngmetaerr");
    let missing = dir.join("missing.png");
    let error = read_png_metadata(&missing).unwrap_err();
    assert!(matches!(error, ImageError::Io { .. }), "{error}");
    assert_eq!(error.path(), missing);
    let path = dir.join("f.png");
    write_png_with_metadata(
        &test_film(16, 16),
        &path,
        &PngOptions::default(),
        &awkward(),
    )
    .unwrap();
    let bytes = fs::read(&path).unwrap();
    for cut in [0, 7, 40, bytes.len() / 2, bytes.len() - 1] {
        fs::write(&path, &bytes[..cut]).unwrap();
        let error = read_png_metadata(&path).unwrap_err();
        assert!(matches!(error, ImageError::Png { .. }), "{cut}: {error}");
        assert!(
            error.to_string().starts_with(&path.display().to_string()),
            "{error}"
        );
    }
    fs::write(&path, b"GIF89a not a png").unwrap();
    assert!(matches!(
        read_png_metadata(&path).unwrap_err(),
        ImageError::Png { .. }
    ));
}

// ---------------------------------------------------------------------------------------------
// EXR

#[test]
fn exr_metadata_round_trips_in_order_with_layers() {
    let dir = TestDir::new("exrmeta");
    let mut film = test_film(21, 9);
    let albedo = film.add_layer("albedo", &["R", "G", "B"]);
    for (i, v) in albedo.data.iter_mut().enumerate() {
        *v = i as f32 / 1000.0;
    }
    film.add_layer("depth", &["Z"]);
    let meta = awkward();
    for (precision, layers) in [
        (ExrPrecision::Half, true),
        (ExrPrecision::Float, true),
        (ExrPrecision::Float, false),
    ] {
        let options = ExrOptions { precision, layers };
        let path = dir.join("frame_0012.exr");
        write_exr_with_metadata(&film, &path, &options, &meta).unwrap();
        let back = read_exr_metadata(&path).unwrap();
        assert_eq!(pairs(&back), pairs(&meta), "{options:?}");
        // Pixels and layers: the same film as without metadata.
        let plain = dir.join("plain.exr");
        write_exr(&film, &plain, &options).unwrap();
        assert_eq!(read_exr(&path).unwrap(), read_exr(&plain).unwrap());
        assert!(read_exr_metadata(&plain).unwrap().is_empty());
        // The exr crate reads the file pedantically, and sees string attributes.
        let header = &::exr::meta::MetaData::read_from_file(&path, true)
            .unwrap()
            .headers[0];
        let frame = header
            .own_attributes
            .other
            .get(&::exr::prelude::Text::from("inbetween:frame"))
            .unwrap();
        assert!(matches!(frame, ::exr::prelude::AttributeValue::Text(t) if t.eq("12")));
        assert_eq!(
            header.own_attributes.other.len(),
            meta.len() + usize::from(layers)
        );
    }
    assert!(dir.leftovers().is_empty());
}

#[test]
fn exr_metadata_attributes_come_last_in_a_fixed_order() {
    let mut film = test_film(8, 8);
    film.add_layer("normal", &["X", "Y", "Z"]);
    let meta = awkward();
    let bytes = encode_exr(&film, &ExrOptions::default(), &meta).unwrap();
    let header = read_first_header(&bytes[..]).unwrap();
    let names: Vec<String> = header
        .attributes
        .iter()
        .map(|a| String::from_utf8(a.name.clone()).unwrap())
        .collect();
    let n = names.len();
    let mut expected = vec![EXR_LAYER_ORDER_ATTRIBUTE.to_owned()];
    expected.extend(meta.iter().map(|(k, _)| k.to_owned()));
    assert_eq!(names[n - expected.len()..], expected[..]);
    let title = header
        .attributes
        .iter()
        .find(|a| a.name == b"inbetween:title")
        .unwrap();
    assert_eq!(title.type_name, b"string");
    assert_eq!(title.value, "Drehung → 90° 回転 🎬".as_bytes());
    // Many encodings in one process: the exr crate's HashMap alone would vary the order.
    for _ in 0..20 {
        assert!(encode_exr(&film, &ExrOptions::default(), &meta).unwrap() == bytes);
    }
}

#[test]
fn exr_with_metadata_is_deterministic_and_without_it_unchanged() {
    let dir = TestDir::new("exrmetadet");
    let film = test_film(40, 20);
    let meta = awkward();
    let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
    write_exr_with_metadata(&film, &a, &ExrOptions::default(), &meta).unwrap();
    write_exr_with_metadata(&film.clone(), &b, &ExrOptions::default(), &meta.clone()).unwrap();
    assert_eq!(fs::read(&a).unwrap(), fs::read(&b).unwrap());
    // Without metadata: write_exr's bytes, which are the encoding without any `other` entry
    // beyond the layer order.
    write_exr(&film, &a, &ExrOptions::default()).unwrap();
    write_exr_with_metadata(&film, &b, &ExrOptions::default(), &Metadata::new()).unwrap();
    assert_eq!(fs::read(&a).unwrap(), fs::read(&b).unwrap());
    // The metadata adds exactly its attribute records to the header.
    let with = encode_exr(&film, &ExrOptions::default(), &meta).unwrap();
    let without = fs::read(&a).unwrap();
    let records: usize = meta
        .iter()
        .map(|(k, v)| k.len() + 1 + "string".len() + 1 + 4 + v.len())
        .sum();
    assert_eq!(with.len(), without.len() + records);
}

#[test]
fn exr_metadata_with_long_keys_sets_the_long_names_flag() {
    let dir = TestDir::new("exrlong");
    let film = test_film(4, 4);
    let mut meta = Metadata::new();
    let long = "é".repeat(MAX_METADATA_KEY_CHARS); // 158 bytes in UTF-8
    meta.insert(long.as_str(), "long").unwrap();
    meta.insert("inbetween:a_key_of_more_than_31_bytes", "x")
        .unwrap();
    let path = dir.join("f.exr");
    write_exr_with_metadata(&film, &path, &ExrOptions::default(), &meta).unwrap();
    let bytes = fs::read(&path).unwrap();
    assert_ne!(
        bytes[5] & 0x04,
        0,
        "bit 10 of the version field: long names"
    );
    assert_eq!(read_exr_metadata(&path).unwrap(), meta);
    let plain = dir.join("plain.exr");
    write_exr(&film, &plain, &ExrOptions::default()).unwrap();
    assert_eq!(read_exr(&path).unwrap(), read_exr(&plain).unwrap());
    verify_image(&path).unwrap();
}

#[test]
fn exr_metadata_reader_takes_custom_strings_only() {
    let dir = TestDir::new("exrmetaforeign");
    use ::exr::prelude::{
        AnyChannel, AnyChannels, AttributeValue, Encoding, FlatSamples, Image, Layer,
        LayerAttributes, Text,
    };
    let mut attributes = LayerAttributes {
        owner: Some(Text::from("someone")),
        comments: Some(Text::from("a comment")),
        ..LayerAttributes::default()
    };
    attributes.other.insert(
        Text::from("oiio:ColorSpace"),
        AttributeValue::Text(Text::from("lin_rec709")),
    );
    attributes
        .other
        .insert(Text::from("renderTime"), AttributeValue::F32(1.5));
    // Latin-1 bytes (the exr crate's own convention): not UTF-8, read as Latin-1.
    attributes.other.insert(
        Text::new_or_panic("caf\u{e9}"),
        AttributeValue::Text(Text::new_or_panic("cr\u{e8}me")),
    );
    let image = Image::from_layer(Layer::new(
        (2, 2),
        attributes,
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(
            vec![
                AnyChannel::new("R", FlatSamples::F32(vec![0.5; 4])),
                AnyChannel::new("G", FlatSamples::F32(vec![0.5; 4])),
                AnyChannel::new("B", FlatSamples::F32(vec![0.5; 4])),
            ]
            .into(),
        ),
    ));
    let path = dir.join("foreign.exr");
    image.write().to_file(&path).unwrap();
    let meta = read_exr_metadata(&path).unwrap();
    let mut got: Vec<(&str, &str)> = meta.iter().collect();
    got.sort(); // the exr crate wrote them in its HashMap's order
    assert_eq!(got, [("café", "crème"), ("oiio:ColorSpace", "lin_rec709")]);
}

#[test]
fn exr_metadata_reader_errors() {
    let dir = TestDir::new("exrmetaerr");
    let missing = dir.join("missing.exr");
    assert!(matches!(
        read_exr_metadata(&missing).unwrap_err(),
        ImageError::Io { .. }
    ));
    let path = dir.join("f.exr");
    write_exr_with_metadata(&test_film(8, 8), &path, &ExrOptions::default(), &awkward()).unwrap();
    let bytes = fs::read(&path).unwrap();
    let header_end = read_first_header(&bytes[..]).unwrap().end;
    // Cut anywhere inside the header: an error, never a partial list.
    for cut in [0, 3, 4, 8, 20, header_end / 2, header_end - 1, header_end] {
        fs::write(&path, &bytes[..cut]).unwrap();
        let error = read_exr_metadata(&path).unwrap_err();
        assert!(matches!(error, ImageError::Exr { .. }), "{cut}: {error}");
    }
    // Cut after the header: the metadata is all there (the pixels are verify_image's job).
    fs::write(&path, &bytes[..header_end + 1]).unwrap();
    assert_eq!(read_exr_metadata(&path).unwrap(), awkward());
    fs::write(&path, b"\x89PNG\r\n\x1a\n").unwrap();
    let error = read_exr_metadata(&path).unwrap_err();
    assert!(error.to_string().contains("magic number"), "{error}");
}
