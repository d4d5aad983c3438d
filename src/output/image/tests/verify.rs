//! Tests of `verify_image`: complete files pass; truncated, corrupt, empty, missing and
//! mislabelled ones fail.

use super::*;

/// A PNG and an EXR of the same film, with layers and metadata, in `dir`.
fn good_files(dir: &TestDir) -> [PathBuf; 2] {
    let mut film = test_film(64, 40);
    let depth = film.add_layer("depth", &["Z"]);
    for (i, v) in depth.data.iter_mut().enumerate() {
        *v = i as f32;
    }
    let mut meta = Metadata::new();
    meta.insert("inbetween:frame", "7").unwrap();
    let png = dir.join("frame_0007.png");
    let exr = dir.join("frame_0007.exr");
    write_png_with_metadata(&film, &png, &PngOptions::default(), &meta).unwrap();
    write_exr_with_metadata(&film, &exr, &ExrOptions::default(), &meta).unwrap();
    [png, exr]
}

#[test]
fn complete_files_pass() {
    let dir = TestDir::new("verifygood");
    for path in good_files(&dir) {
        verify_image(&path).unwrap();
    }
    // 16-bit RGBA and float, without metadata; an upper-case extension.
    let film = test_film(9, 7);
    let png = dir.join("F.PNG");
    let options = PngOptions {
        bit_depth: PngDepth::Sixteen,
        alpha: true,
        ..PngOptions::default()
    };
    write_png(&film, &png, &options).unwrap();
    verify_image(&png).unwrap();
    let exr = dir.join("F.Exr");
    let options = ExrOptions {
        precision: ExrPrecision::Float,
        layers: false,
    };
    write_exr(&film, &exr, &options).unwrap();
    verify_image(&exr).unwrap();
    // A file another program wrote.
    let foreign = dir.join("foreign.exr");
    ::exr::prelude::write_rgb_file(&foreign, 5, 3, |x, y| (x as f32, y as f32, 0.5_f32)).unwrap();
    verify_image(&foreign).unwrap();
}

#[test]
fn truncated_files_fail() {
    let dir = TestDir::new("verifytrunc");
    for path in good_files(&dir) {
        let bytes = fs::read(&path).unwrap();
        // Half, and cuts that leave all but the very end (for a PNG: the IEND chunk; for an
        // EXR: the last byte of the last block).
        let mut cuts = vec![bytes.len() / 2, bytes.len() - 1, 8, 1];
        if path.extension().unwrap() == "png" {
            cuts.push(bytes.len() - 12);
        }
        for cut in cuts {
            fs::write(&path, &bytes[..cut]).unwrap();
            let error = verify_image(&path).unwrap_err();
            assert!(
                matches!(error, ImageError::Png { .. } | ImageError::Exr { .. }),
                "{} cut at {cut}: {error}",
                path.display()
            );
            assert_eq!(error.path(), path);
        }
        // Restored, it passes again: the failures were the cuts.
        fs::write(&path, &bytes).unwrap();
        verify_image(&path).unwrap();
    }
}

#[test]
fn corrupt_files_fail() {
    let dir = TestDir::new("verifycorrupt");
    let [png, exr] = good_files(&dir);
    // One flipped bit, in the image data or in a text chunk: the CRCs catch it.
    let bytes = fs::read(&png).unwrap();
    let idat = bytes.windows(4).position(|w| w == b"IDAT").unwrap();
    let text = bytes.windows(4).position(|w| w == b"tEXt").unwrap();
    for at in [idat + 4 + 10, text + 4 + 3] {
        let mut corrupt = bytes.clone();
        corrupt[at] ^= 0x10;
        fs::write(&png, &corrupt).unwrap();
        let error = verify_image(&png).unwrap_err();
        assert!(matches!(error, ImageError::Png { .. }), "{at}: {error}");
    }
    // EXR has no checksums of its own, but each ZIP block's zlib stream has its Adler-32.
    let bytes = fs::read(&exr).unwrap();
    for at in [bytes.len() - 3, bytes.len() * 3 / 4, bytes.len() / 2] {
        let mut corrupt = bytes.clone();
        corrupt[at] ^= 0x10;
        fs::write(&exr, &corrupt).unwrap();
        let error = verify_image(&exr).unwrap_err();
        assert!(matches!(error, ImageError::Exr { .. }), "{at}: {error}");
    }
    let table = crate::output::image::exr_header::read_first_header(&bytes[..])
        .unwrap()
        .end
        + 1;
    let mut bad_offset = bytes.clone();
    bad_offset[table..table + 8].copy_from_slice(&(bytes.len() as u64 * 2).to_le_bytes());
    fs::write(&exr, &bad_offset).unwrap();
    assert!(matches!(
        verify_image(&exr).unwrap_err(),
        ImageError::Exr { .. }
    ));
}

#[test]
fn empty_missing_and_mislabelled_files_fail() {
    let dir = TestDir::new("verifyempty");
    let [png, exr] = good_files(&dir);
    for name in ["empty.png", "empty.exr"] {
        let path = dir.join(name);
        fs::write(&path, b"").unwrap();
        let error = verify_image(&path).unwrap_err();
        assert!(
            matches!(error, ImageError::Png { .. } | ImageError::Exr { .. }),
            "{name}: {error}"
        );
    }
    for name in ["missing.png", "missing.exr"] {
        let path = dir.join(name);
        let error = verify_image(&path).unwrap_err();
        assert!(matches!(error, ImageError::Io { .. }), "{name}: {error}");
        assert!(
            error.to_string().starts_with(&path.display().to_string()),
            "{error}"
        );
    }
    // A folder named like a frame.
    let folder = dir.join("folder.png");
    fs::create_dir(&folder).unwrap();
    assert!(verify_image(&folder).is_err());
    // The contents must match the extension.
    let swapped = dir.join("swapped.exr");
    fs::copy(&png, &swapped).unwrap();
    assert!(matches!(
        verify_image(&swapped).unwrap_err(),
        ImageError::Exr { .. }
    ));
    let swapped = dir.join("swapped.png");
    fs::copy(&exr, &swapped).unwrap();
    assert!(matches!(
        verify_image(&swapped).unwrap_err(),
        ImageError::Png { .. }
    ));
    // Other extensions are refused, without reading the file.
    for name in ["frame.jpg", "frame", "frame.png.tmp"] {
        let path = dir.join(name);
        fs::copy(&png, &path).unwrap();
        let error = verify_image(&path).unwrap_err();
        assert!(matches!(error, ImageError::Unsupported { .. }), "{name}");
    }
}
