//! Tests of the image files: the sRGB curve and its 8-bit table, PNG and EXR round trips and
//! conventions, refusals of non-finite values, atomic writes, and (ignored) timings.
//!
//! Here: the helpers and the refusals of non-finite values, which both writers share; in
//! `tests/`, the rest, one file per module.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use glam::Vec4;

use super::*;
use crate::render::film::Film;

mod atomic;
mod exr;
mod metadata;
mod png;
mod srgb;
mod timing;
mod verify;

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
