//! Motion blur (issue 19): the shutter's blur against analytic answers, a moving camera, the
//! closed shutter changing nothing, and determinism with the shutter open.

use std::path::Path;

use glam::Vec4;
use inbetween::pipeline;
use inbetween::render::film::Film;
use inbetween::render::frame::{Filter, RenderSettings};
use inbetween::render::renderer::render;
use inbetween::scene::Scene;

fn load(text: &str) -> Scene {
    Scene::from_text(text, Path::new("motion_blur_test.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// Frame `frame` of `scene` with `samples` per pixel, the box pixel filter (so a pixel is the
/// plain average over its square) and the shutter at `shutter`, on `threads` threads.
fn film(scene: &Scene, frame: u64, samples: u32, shutter: f32, threads: usize) -> Film {
    let settings = RenderSettings {
        samples,
        shutter,
        filter: Filter::Box,
        ..scene.render_settings(frame)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let e = pipeline::evaluate(scene, frame, &settings).unwrap();
        render(&e.shapes, &e.world, &settings).unwrap().0
    })
}

/// 96×12 pixels of 0.1 units: x in [−4.8, 4.8], y in [−0.6, 0.6].
const SPHERE_RENDER: &str = r#"
[render]
resolution = [96, 12]
fps = 24
frames = [0, 0]
background = [0, 0, 0]
[camera]
orthographic_height = 1.2
"#;

const GLOW: &str = r#"
[materials.glow]
albedo = [0, 0, 0]
emission = [1, 1, 1]
"#;

/// A glowing unit sphere whose centre moves from x = −2 to x = 1 while a half-open shutter
/// (1/48 s at 24 fps) is open: 144 units a second.
fn moving_sphere() -> String {
    format!(
        "{SPHERE_RENDER}position = [0, 0, 5]\n{GLOW}\n[[objects]]\nname = \"ball\"\n\
         shape = {{ sphere = {{ radius = 1.0 }} }}\nmaterial = \"glow\"\n\
         translate = \"[144 * t - 2, 0, 0]\"\n"
    )
}

/// The same picture made by the camera moving the other way past a sphere that stands still
/// (the camera looks down −z, with no aim).
fn moving_camera() -> String {
    format!(
        "{SPHERE_RENDER}position = \"[2 - 144 * t, 0, 5]\"\n{GLOW}\n[[objects]]\nname = \"ball\"\n\
         shape = {{ sphere = {{ radius = 1.0 }} }}\nmaterial = \"glow\"\n"
    )
}

/// The analytic picture: the sphere's silhouette (a unit disc) convolved with its motion (a box
/// from x = −2 to 1) and averaged over each pixel's square (the box filter), by 100 × 100
/// points per pixel, the motion's part exact (the overlap of two intervals).
fn analytic_sphere(px: u32, py: u32) -> f64 {
    let n = 100;
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            let x = -4.8 + 0.1 * (f64::from(px) + (f64::from(i) + 0.5) / f64::from(n));
            let y = 0.6 - 0.1 * (f64::from(py) + (f64::from(j) + 0.5) / f64::from(n));
            if y.abs() >= 1.0 {
                continue;
            }
            let w = (1.0 - y * y).sqrt();
            // Covered while the centre is within w of x: [x − w, x + w] ∩ [−2, 1].
            let overlap = ((x + w).min(1.0) - (x - w).max(-2.0)).max(0.0);
            sum += overlap / 3.0;
        }
    }
    sum / f64::from(n * n)
}

/// The largest difference between a film's red channel and the analytic profile, row by row.
fn largest_error(film: &Film) -> f64 {
    let mut worst = 0.0f64;
    for py in 0..film.height() {
        for px in 0..film.width() {
            let v = f64::from(film.pixel(px, py).x);
            worst = worst.max((v - analytic_sphere(px, py)).abs());
        }
    }
    worst
}

/// The issue's check: an orthographic camera sees a sphere moving at constant speed across
/// the frame while the shutter is open; every row's profile matches the analytic box
/// convolution of the silhouette within 2 % at 256 samples per pixel. The closed shutter is
/// far from it (a sharp disc), so the check could fail.
#[test]
fn a_moving_sphere_blurs_into_the_box_convolution_of_its_silhouette() {
    let scene = load(&moving_sphere());
    let open = film(&scene, 0, 256, 0.5, 2);
    let error = largest_error(&open);
    eprintln!("moving sphere, 256 spp: largest error {error:.4}");
    assert!(error <= 0.02, "{error}");
    let closed = film(&scene, 0, 256, 0.0, 2);
    assert!(largest_error(&closed) > 0.3);
}

/// A camera moving past a sphere that stands still makes the same picture: the camera blurs.
#[test]
fn a_moving_camera_blurs_what_stands_still() {
    let scene = load(&moving_camera());
    let e = pipeline::evaluate(
        &scene,
        0,
        &RenderSettings {
            shutter: 0.5,
            ..scene.render_settings(0)
        },
    )
    .unwrap();
    assert!(e.world.camera_motion.is_some() && e.world.motions.is_empty());
    let error = largest_error(&film(&scene, 0, 256, 0.5, 2));
    eprintln!("moving camera, 256 spp: largest error {error:.4}");
    assert!(error <= 0.02, "{error}");
}

/// A 128 × 128 view, 0.02 units a pixel, of a disc of radius 1.2 facing the camera, white for
/// object x ≥ 0 and black for x < 0 (stripes wider than the disc: one edge, a diameter), on a
/// parent turning 2880°/s about the view axis: 60° while a half-open shutter is open at 24 fps.
/// Ambient light alone: a pixel is its albedo.
const SPINNING_DISC: &str = r#"
[render]
resolution = [128, 128]
fps = 24
frames = [0, 0]
background = [0, 0, 0]
ambient = [1, 1, 1]
[camera]
position = [0, 0, 5]
orthographic_height = 2.56
[materials.half]
albedo = [1, 1, 1]
pattern = { stripes = { axis = "x", scale = 10.0, other = [0, 0, 0], space = "object" } }
[[objects]]
name = "spin"
rotate = { axis_deg = [0, 0, 1], angle_deg = "2880 * t" }
[[objects]]
name = "disc"
parent = "spin"
shape = { disk = { radius = 1.2 } }
material = "half"
rotate = { axis_deg = [1, 0, 0], angle_deg = 90 }
"#;

/// The angle the disc turns while the shutter is open.
const SWEEP: f64 = std::f64::consts::FRAC_PI_3;

/// The disc's edge blurred, at polar angle `phi` (radians, world, from +x): the fraction of the
/// turns `θ ∈ [0, SWEEP]` for which the point is on the white half (`cos(φ − θ) ≥ 0`).
fn analytic_disc(phi: f64) -> f64 {
    let n = 20_000;
    (0..n)
        .filter(|&k| (phi - SWEEP * (f64::from(k) + 0.5) / f64::from(n)).cos() >= 0.0)
        .count() as f64
        / f64::from(n)
}

/// The disc at the middle of the shutter, unblurred.
fn step_disc(phi: f64) -> f64 {
    f64::from(u8::from((phi - 0.5 * SWEEP).cos() >= 0.0))
}

/// Pixels of the annulus `inner ≤ ρ ≤ outer` (pixels from the centre): `(ρ, φ, value)`.
fn annulus(film: &Film, inner: f64, outer: f64) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::new();
    for py in 0..film.height() {
        for px in 0..film.width() {
            let x = f64::from(px) + 0.5 - 64.0;
            let y = 64.0 - (f64::from(py) + 0.5);
            let rho = x.hypot(y);
            if (inner..=outer).contains(&rho) {
                out.push((rho, y.atan2(x), f64::from(film.pixel(px, py).x)));
            }
        }
    }
    out
}

/// The edges' blur width as an angle: `4 ∬ |v − step| dA / (ρ₂² − ρ₁²)` over the annulus,
/// since a linear ramp of angular width α differs from the step at its middle by α/4 per edge
/// and there are two edges (a diameter).
fn blur_angle(film: &Film, inner: f64, outer: f64) -> f64 {
    let l1: f64 = annulus(film, inner, outer)
        .iter()
        .map(|&(_, phi, v)| (v - step_disc(phi)).abs())
        .sum();
    4.0 * l1 / (outer * outer - inner * inner)
}

/// The issue's check: a disc spinning about its axis at a known speed blurs its edge into
/// arcs of the analytic width, `ρ · 60°` at radius ρ: the measured blur angle is 60° within
/// 3 %, every pixel is the analytic arc ramp, and with the shutter closed there is no blur.
#[test]
fn a_spinning_disc_blurs_its_edges_into_arcs_of_the_analytic_width() {
    let scene = load(SPINNING_DISC);
    let open = film(&scene, 0, 256, 0.5, 2);
    let (inner, outer) = (16.0, 56.0);
    let angle = blur_angle(&open, inner, outer);
    eprintln!(
        "spinning disc, 256 spp: blur angle {:.3}° (analytic 60°)",
        angle.to_degrees()
    );
    assert!((angle / SWEEP - 1.0).abs() < 0.03, "{}", angle.to_degrees());
    let pixels = annulus(&open, inner, outer);
    let errors: Vec<f64> = pixels
        .iter()
        .map(|&(_, phi, v)| (v - analytic_disc(phi)).abs())
        .collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let worst = errors.iter().copied().fold(0.0, f64::max);
    eprintln!("spinning disc: mean error {mean:.4}, largest {worst:.4}");
    assert!(mean < 0.005 && worst < 0.06, "{mean} {worst}");
    // Closed: sharp edges at the frame's time, no blur to speak of.
    let closed = film(&scene, 0, 64, 0.0, 2);
    assert!(blur_angle(&closed, inner, outer) > 0.2 * SWEEP);
    let sharp = annulus(&closed, inner, outer)
        .iter()
        .map(|&(_, phi, v)| (v - f64::from(u8::from(phi.cos() >= 0.0))).abs())
        .sum::<f64>();
    assert!(4.0 * sharp / (outer * outer - inner * inner) < 0.05 * SWEEP);
}

/// With the shutter open, 1 and 2 threads give the same bits, and the frame differs from the
/// closed shutter's; with it closed, a frame is what it was before there was a shutter (the
/// same as a frame evaluated without one).
#[test]
fn open_shutter_frames_are_deterministic() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/motion_blur.toml"),
    )
    .unwrap();
    let scene = Scene::from_text(&text, Path::new("scenes/motion_blur.toml")).unwrap();
    let settings = RenderSettings {
        width: 96,
        height: 54,
        samples: 4,
        ..scene.render_settings(5)
    };
    assert_eq!(settings.shutter, 0.5);
    let render_on = |threads: usize, settings: &RenderSettings| -> Vec<Vec4> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let e = pipeline::evaluate(&scene, 5, settings).unwrap();
            assert!(settings.shutter == 0.0 || !e.world.motions.is_empty());
            render(&e.shapes, &e.world, settings)
                .unwrap()
                .0
                .pixels()
                .to_vec()
        })
    };
    let one = render_on(1, &settings);
    assert_eq!(one, render_on(2, &settings));
    let closed = RenderSettings {
        shutter: 0.0,
        ..settings
    };
    let sharp = render_on(2, &closed);
    assert_ne!(one, sharp);
    // The closed shutter is the frame of `Scene::at_aspect`, rendered as before.
    let world = scene.at_aspect(5, 96.0 / 54.0).unwrap();
    assert!(world.motions.is_empty() && world.camera_motion.is_none());
    let shapes = scene.shapes_at(5, &world.camera, 54).unwrap();
    assert_eq!(
        render(&shapes, &world, &closed).unwrap().0.pixels(),
        &sharp[..]
    );
}

/// Only what moves gets a motion; a frame where nothing moves renders the same with the
/// shutter open as closed (no time is drawn).
#[test]
fn what_stands_still_costs_nothing() {
    let text = format!(
        "{}\n[[objects]]\nname = \"still\"\nshape = {{ box = {{ half_size = [0.3, 0.3, 0.3] }} }}\n\
         material = \"glow\"\ntranslate = [3, 0, 0]\n",
        moving_sphere()
    );
    let scene = load(&text);
    let settings = RenderSettings {
        shutter: 0.5,
        ..scene.render_settings(0)
    };
    let e = pipeline::evaluate(&scene, 0, &settings).unwrap();
    assert_eq!(e.world.motions.len(), 1);
    assert!(e.world.instances[0].motion().is_some());
    assert!(e.world.instances[1].motion().is_none());
    assert!(e.world.camera_motion.is_none());
    // Nothing moves: open and closed are the same pixels.
    let still = load(&text.replace("\"[144 * t - 2, 0, 0]\"", "[-2, 0, 0]"));
    assert_eq!(
        film(&still, 0, 8, 0.5, 2).pixels(),
        film(&still, 0, 8, 0.0, 2).pixels()
    );
}
