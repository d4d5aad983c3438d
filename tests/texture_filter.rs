//! Filtered patterns on the shipped lecture scene (issue 19, "Filtered textures"): the checker
//! floor just below the horizon of `scenes/lecture.toml` frame 30 at 640×360, where point-sampled
//! cells are smaller than a pixel and 4 samples make noise that changes every frame.
//!
//! The band is the 60 rows below the horizon, which the camera (at (0, 3.2, 11) looking at
//! (0, 1.1, 0), 35° vertical field of view) puts at row 360 · (1 − tan 10.81° / tan 17.5°) / 2 =
//! 71.0: rows 72 to 131. Pixels whose first sample sees anything but the floor (the slerp box
//! reaches into the band) are masked out. Values are linear RGB, every channel counted.
//!
//! Run with `--nocapture` to see the figures the note quotes.

use inbetween::pipeline::evaluate;
use inbetween::render::frame::{Aovs, RenderSettings};
use inbetween::render::renderer::render;
use inbetween::scene::Scene;

const BAND: [u32; 2] = [72, 132];
/// The near floor: the bottom rows, big cells with sharp edges.
const NEAR: [u32; 2] = [300, 360];

struct Band {
    rgb: Vec<[f32; 3]>,
    /// The instance each pixel's first sample hit (−1 for none).
    object: Vec<i32>,
    width: usize,
}

fn render_band(frame: u64, samples: u32, filter_patterns: bool, rows: [u32; 2]) -> Band {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lecture.toml");
    let scene = Scene::load(&path).unwrap();
    let settings = RenderSettings {
        width: 640,
        height: 360,
        samples,
        frame: frame as i64,
        filter_patterns,
        rows: Some(rows),
        aovs: Aovs {
            object: true,
            ..Aovs::default()
        },
        ..scene.render_settings(frame)
    };
    let evaluated = evaluate(&scene, frame, &settings).unwrap();
    let (film, _) = render(&evaluated.shapes, &evaluated.world, &settings).unwrap();
    let objects = film.layer("object").expect("the object AOV");
    let (mut rgb, mut object) = (Vec::new(), Vec::new());
    for y in rows[0]..rows[1] {
        for x in 0..640 {
            let p = film.pixel(x, y);
            rgb.push([p.x, p.y, p.z]);
            object.push(objects.pixel(film.index(x, y))[0] as i32);
        }
    }
    Band {
        rgb,
        object,
        width: 640,
    }
}

/// The floor's instance: what the bottom row's middle pixel sees.
fn floor_id(near: &Band) -> i32 {
    near.object[near.object.len() - near.width / 2]
}

/// Whether pixel `i` sees the floor in every band.
fn on_floor(bands: &[&Band], floor: i32, i: usize) -> bool {
    bands.iter().all(|b| b.object[i] == floor)
}

/// The RMS difference of two bands over the floor's pixels, every channel.
fn rms(a: &Band, b: &Band, floor: i32) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for i in 0..a.rgb.len() {
        if on_floor(&[a, b], floor, i) {
            for c in 0..3 {
                sum += f64::from(a.rgb[i][c] - b.rgb[i][c]).powi(2);
                n += 1;
            }
        }
    }
    assert!(n > 3 * 30_000, "the mask left {n} values");
    (sum / n as f64).sqrt()
}

/// The mean absolute difference of two bands over the floor's pixels, every channel.
fn mean_abs(a: &Band, b: &Band, floor: i32) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for i in 0..a.rgb.len() {
        if on_floor(&[a, b], floor, i) {
            for c in 0..3 {
                sum += f64::from((a.rgb[i][c] - b.rgb[i][c]).abs());
                n += 1;
            }
        }
    }
    sum / n as f64
}

/// The edge contrast of a band: the mean absolute difference of horizontally and vertically
/// neighbouring floor pixels' luminance.
fn edge_contrast(b: &Band, floor: i32) -> f64 {
    let lum = |p: [f32; 3]| {
        0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
    };
    let (mut sum, mut n) = (0.0, 0usize);
    let w = b.width;
    for i in 0..b.rgb.len() {
        for j in [i + 1, i + w] {
            if j < b.rgb.len()
                && (j != i + 1 || j % w != 0)
                && b.object[i] == floor
                && b.object[j] == floor
            {
                sum += (lum(b.rgb[i]) - lum(b.rgb[j])).abs();
                n += 1;
            }
        }
    }
    sum / n as f64
}

#[test]
fn the_distant_floor_converges_at_four_samples_and_stops_flickering() {
    let near = render_band(30, 4, true, NEAR);
    let floor = floor_id(&near);
    let filtered_4 = render_band(30, 4, true, BAND);
    let filtered_256 = render_band(30, 256, true, BAND);
    let point_256 = render_band(30, 256, false, BAND);
    let point_4 = render_band(30, 4, false, BAND);

    let against_own = rms(&filtered_4, &filtered_256, floor);
    let against_true = rms(&filtered_4, &point_256, floor);
    let before = rms(&point_4, &point_256, floor);
    let grey = {
        // The floor blurred to its mean: the band's mean colour everywhere.
        let mut mean = [0.0f64; 3];
        let mut n = 0;
        for i in 0..point_256.rgb.len() {
            if point_256.object[i] == floor {
                for c in 0..3 {
                    mean[c] += f64::from(point_256.rgb[i][c]);
                }
                n += 1;
            }
        }
        let mean = mean.map(|m| (m / f64::from(n)) as f32);
        let flat = Band {
            rgb: vec![mean; point_256.rgb.len()],
            object: point_256.object.clone(),
            width: 640,
        };
        rms(&flat, &point_256, floor)
    };
    eprintln!(
        "horizon band RMS at 4 spp: against the filtered 256 spp {against_own:.4}, against the \
         point-sampled 256 spp {against_true:.4} (point-sampled 4 spp: {before:.4}; a uniform \
         grey: {grey:.4})"
    );
    assert!(against_own <= 0.010, "{against_own}");
    assert!(against_true <= 0.020, "{against_true}");
    assert!(before > 2.0 * against_own, "{before} vs {against_own}");

    // Flicker on the static camera: frames 0 and 1 at 4 spp.
    let flicker = |filter: bool| {
        let a = render_band(0, 4, filter, BAND);
        let b = render_band(1, 4, filter, BAND);
        mean_abs(&a, &b, floor)
    };
    let (flicker_point, flicker_filtered) = (flicker(false), flicker(true));
    eprintln!(
        "horizon band flicker (frames 0 and 1, 4 spp): point-sampled {flicker_point:.4}, \
         filtered {flicker_filtered:.4}, {:.1}x less",
        flicker_point / flicker_filtered
    );
    assert!(
        flicker_point >= 4.0 * flicker_filtered,
        "{flicker_point} vs {flicker_filtered}"
    );
}

#[test]
fn the_near_floor_keeps_its_edges() {
    let filtered = render_band(30, 64, true, NEAR);
    let point = render_band(30, 64, false, NEAR);
    let floor = floor_id(&point);
    let (f, p) = (
        edge_contrast(&filtered, floor),
        edge_contrast(&point, floor),
    );
    eprintln!(
        "near floor edge contrast at 64 spp: filtered {f:.5}, point-sampled {p:.5}, ratio {:.4}",
        f / p
    );
    assert!((f / p - 1.0).abs() <= 0.05, "{f} vs {p}");
}
