//! Whole-frame renders with a known answer: radiometry of a Lambert sphere read back from EXR,
//! instances against baked geometry, the torus's silhouette, Snell's law through a glass slab,
//! determinism across thread counts, and cancellation (a film is whole or not at all).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use glam::{Affine3A, Mat3, Quat, Vec2, Vec3, Vec4};

use inbetween::geometry::instance::Instance;
use inbetween::geometry::mesh::Mesh;
use inbetween::geometry::shape::Shape;
use inbetween::geometry::shapes::{Cuboid, Plane, Sphere, Torus};
use inbetween::output::image::{ExrOptions, ExrPrecision, read_exr, write_exr};
use inbetween::render::camera::{Camera, Projection};
use inbetween::render::film::Film;
use inbetween::render::frame::{
    AmbientOcclusion, Aovs, Filter, Frame, RenderError, RenderSettings,
};
use inbetween::render::light::Light;
use inbetween::render::material::{Material, Pattern, PatternSpace};
use inbetween::render::renderer::{render, render_cancellable};
use inbetween::scene::Scene;

/// The still life (`benches/scenes/still_life.toml`: every kind of surface) for a picture of
/// `aspect`, through the scene layer.
fn still_life(aspect: f32) -> (Vec<Shape>, Frame) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/still_life.toml");
    let scene = Scene::load(&path).unwrap();
    let frame = scene.at_aspect(0, aspect).unwrap();
    (scene.shapes().to_vec(), frame)
}

fn ortho(height: f32, aspect: f32) -> Camera {
    Camera::look_at(
        Vec3::new(0.0, 0.0, 10.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height },
        aspect,
    )
    .unwrap()
}

fn settings(width: u32, height: u32, samples: u32) -> RenderSettings {
    RenderSettings {
        width,
        height,
        samples,
        filter: Filter::Box,
        ..RenderSettings::default()
    }
}

fn frame(
    instances: Vec<Instance>,
    materials: Vec<Material>,
    lights: Vec<Light>,
    camera: Camera,
) -> Frame {
    Frame {
        instances,
        materials,
        lights,
        camera,
        background: Vec3::ZERO,
        ambient: Vec3::ZERO,
        motions: Vec::new(),
        camera_motion: None,
    }
}

fn tmp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("inbetween-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn lambert_sphere_under_directional_light_matches_the_formula() {
    let (albedo, e) = (0.5f32, 3.0f32);
    let shapes = vec![Shape::Sphere(Sphere::new(1.0).unwrap())];
    let f = frame(
        vec![Instance::new(0, 0, Affine3A::IDENTITY).unwrap()],
        vec![Material::diffuse(Vec3::splat(albedo))],
        vec![Light::Directional {
            direction: Vec3::new(0.0, 0.0, -1.0),
            irradiance: Vec3::splat(e),
        }],
        ortho(2.2, 1.0),
    );
    let s = settings(64, 64, 64);
    let (film, _) = render(&shapes, &f, &s).unwrap();
    // Through the EXR writer and reader, as a user's pipeline would see it.
    let path = tmp_dir("lambert").join("sphere.exr");
    write_exr(
        &film,
        &path,
        &ExrOptions {
            precision: ExrPrecision::Float,
            layers: false,
        },
    )
    .unwrap();
    let back = read_exr(&path).unwrap();
    let mut checked = 0;
    let mut worst: f32 = 0.0;
    for y in 0..64u32 {
        for x in 0..64u32 {
            let px = Vec2::new(
                (x as f32 + 0.5) / 64.0 * 2.2 - 1.1,
                1.1 - (y as f32 + 0.5) / 64.0 * 2.2,
            );
            let r = px.length();
            let got = back.pixel(x, y);
            if r < 0.85 {
                let cos = (1.0 - r * r).sqrt();
                let expected = albedo * e * cos / std::f32::consts::PI;
                let rel = (got.x - expected).abs() / expected;
                worst = worst.max(rel);
                assert!(rel < 0.01, "pixel ({x}, {y}): {} vs {expected}", got.x);
                assert_eq!(got.w, 1.0);
                checked += 1;
            } else if r > 1.05 {
                // The (black) background, opaque.
                assert_eq!(
                    got,
                    Vec4::new(0.0, 0.0, 0.0, 1.0),
                    "pixel ({x}, {y}) outside the sphere"
                );
            }
        }
    }
    assert!(checked > 1500);
    println!("Lambert sphere: {checked} pixels, worst relative error {worst:.2e}");
}

#[test]
fn an_instance_transform_renders_like_baked_geometry() {
    // A sphere of radius 1 scaled by 1.5 and moved, against a sphere of radius 1.5 placed there.
    let shapes = vec![
        Shape::Sphere(Sphere::new(1.0).unwrap()),
        Shape::Sphere(Sphere::new(1.5).unwrap()),
    ];
    let m = vec![Material::diffuse(Vec3::new(0.7, 0.5, 0.3))];
    let lights = vec![Light::Point {
        position: Vec3::new(3.0, 4.0, 5.0),
        intensity: Vec3::splat(60.0),
    }];
    let cam = Camera::look_at(
        Vec3::new(0.0, 1.0, 6.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective { fov_y_deg: 40.0 },
        1.0,
    )
    .unwrap();
    let place = Affine3A::from_scale_rotation_translation(
        Vec3::splat(1.5),
        Quat::from_rotation_y(0.8),
        Vec3::new(0.3, 0.2, 0.0),
    );
    let moved = Affine3A::from_translation(Vec3::new(0.3, 0.2, 0.0));
    let a = frame(
        vec![Instance::new(0, 0, place).unwrap()],
        m.clone(),
        lights.clone(),
        cam,
    );
    let b = frame(vec![Instance::new(1, 0, moved).unwrap()], m, lights, cam);
    let s = settings(48, 48, 4);
    let (fa, _) = render(&shapes, &a, &s).unwrap();
    let (fb, _) = render(&shapes, &b, &s).unwrap();
    let worst = fa
        .pixels()
        .iter()
        .zip(fb.pixels())
        .map(|(p, q)| (*p - *q).abs().max_element())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-3, "instance vs baked: {worst}");
}

#[test]
fn a_sheared_instance_matches_the_sheared_mesh() {
    // Shear is what entry-wise matrix lerp produces: the renderer must handle it exactly.
    let shear = Mat3::from_cols(Vec3::X, Vec3::new(0.6, 1.0, 0.0), Vec3::new(0.0, 0.3, 0.8));
    let m = Affine3A::from_mat3(shear);
    let (pos, idx) = cube_triangles();
    let baked: Vec<Vec3> = pos.iter().map(|p| shear * *p).collect();
    let shapes = vec![
        Shape::Mesh(Arc::new(
            Mesh::from_triangles(pos, idx.clone(), None, None, false).unwrap(),
        )),
        Shape::Mesh(Arc::new(
            Mesh::from_triangles(baked, idx, None, None, false).unwrap(),
        )),
    ];
    let mats = vec![Material::diffuse(Vec3::splat(0.8))];
    let lights = vec![Light::Directional {
        direction: Vec3::new(-0.3, -1.0, -0.5),
        irradiance: Vec3::splat(2.0),
    }];
    let cam = Camera::look_at(
        Vec3::new(2.0, 3.0, 5.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective { fov_y_deg: 45.0 },
        1.0,
    )
    .unwrap();
    let a = frame(
        vec![Instance::new(0, 0, m).unwrap()],
        mats.clone(),
        lights.clone(),
        cam,
    );
    let b = frame(
        vec![Instance::new(1, 0, Affine3A::IDENTITY).unwrap()],
        mats,
        lights,
        cam,
    );
    let s = settings(48, 48, 4);
    let (fa, _) = render(&shapes, &a, &s).unwrap();
    let (fb, _) = render(&shapes, &b, &s).unwrap();
    let differing = fa
        .pixels()
        .iter()
        .zip(fb.pixels())
        .filter(|(p, q)| (**p - **q).abs().max_element() > 2e-3)
        .count();
    // Edge pixels may differ by a sample landing on the other side of an edge.
    assert!(differing <= 4, "{differing} pixels differ");
}

fn cube_triangles() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let pos: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { -0.5 } else { 0.5 },
                if i & 2 == 0 { -0.5 } else { 0.5 },
                if i & 4 == 0 { -0.5 } else { 0.5 },
            )
        })
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let idx = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    (pos, idx)
}

#[test]
fn the_torus_has_no_holes_against_its_silhouette() {
    // Seen from above (orthographic, along -y), the torus covers R - r < |(x, z)| < R + r.
    let (major, minor) = (0.75f32, 0.25f32);
    let shapes = vec![Shape::Torus(Torus::new(major, minor).unwrap())];
    let cam = Camera::look_at(
        Vec3::new(0.0, 5.0, 0.0),
        Vec3::ZERO,
        Vec3::Z,
        Projection::Orthographic { height: 2.2 },
        1.0,
    )
    .unwrap();
    let f = frame(
        vec![Instance::new(0, 0, Affine3A::IDENTITY).unwrap()],
        vec![Material::diffuse(Vec3::ONE)],
        vec![Light::Directional {
            direction: Vec3::new(0.0, -1.0, 0.0),
            irradiance: Vec3::ONE,
        }],
        cam,
    );
    let n = 200;
    let s = RenderSettings {
        width: n,
        height: n,
        samples: 1,
        filter: Filter::Box,
        transparent_background: true,
        ..RenderSettings::default()
    };
    // One centred sample per pixel: Box filter with 1 sample is jittered, so compare coverage
    // against the analytic silhouette away from a band of one pixel at its edges.
    let (film, _) = render(&shapes, &f, &s).unwrap();
    let px = 2.2 / n as f32;
    let mut mismatches = 0;
    for y in 0..n {
        for x in 0..n {
            let wx = -1.1 + (x as f32 + 0.5) * px;
            let wz = -1.1 + (y as f32 + 0.5) * px;
            let rho = (wx * wx + wz * wz).sqrt();
            let inside = rho > major - minor + px && rho < major + minor - px;
            let outside = rho < major - minor - px || rho > major + minor + px;
            let covered = film.pixel(x, y).w > 0.0;
            if (inside && !covered) || (outside && covered) {
                mismatches += 1;
            }
        }
    }
    assert_eq!(mismatches, 0);
}

#[test]
fn same_pixels_with_one_and_two_threads() {
    let (shapes, f) = still_life(1.6);
    let s = RenderSettings {
        width: 96,
        height: 54,
        samples: 3,
        max_depth: 4,
        aovs: Aovs {
            cost: true,
            ..Aovs::default()
        },
        ..RenderSettings::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| render(&shapes, &f, &s).unwrap().0)
    };
    let one: Film = run(1);
    let two: Film = run(2);
    assert!(
        one.pixels()
            .iter()
            .zip(two.pixels())
            .all(|(a, b)| a.to_array().map(f32::to_bits) == b.to_array().map(f32::to_bits))
    );
    assert_eq!(
        one.layer("cost").map(|l| &l.data),
        two.layer("cost").map(|l| &l.data)
    );
    assert!(one.is_finite());
}

#[test]
fn a_glass_slab_shifts_the_view_by_snells_law() {
    // Orthographic rays along -z cross a slab of thickness 1 turned by 40° about y, then meet a
    // wall whose albedo steps from dark to bright at x = 0 (lit by ambient light only). A slab
    // shifts a ray sideways by t sin(θ − θt) / cos θt without changing its direction.
    let (theta, ior, thickness) = (40f32.to_radians(), 1.5f32, 1.0f32);
    let shapes = vec![
        Shape::Plane(Plane::new(Vec3::Z, -4.0).unwrap()),
        Shape::Cuboid(Cuboid::new(Vec3::new(3.0, 3.0, 0.5 * thickness)).unwrap()),
    ];
    let wall = Material {
        pattern: Pattern::Stripes {
            scale: 100.0,
            other: Vec3::ZERO,
            axis: 0,
            space: PatternSpace::World,
        },
        ..Material::diffuse(Vec3::ONE)
    };
    let glass = Material {
        albedo: Vec3::ZERO,
        transmission: 1.0,
        ior,
        ..Material::default()
    };
    let f = Frame {
        instances: vec![
            Instance::new(0, 0, Affine3A::IDENTITY).unwrap(),
            Instance::new(1, 1, Affine3A::from_rotation_y(theta)).unwrap(),
        ],
        materials: vec![wall, glass],
        lights: vec![],
        camera: Camera::look_at(
            Vec3::new(0.0, 0.0, 10.0),
            Vec3::ZERO,
            Vec3::Y,
            Projection::Orthographic { height: 1.0 },
            2.0,
        )
        .unwrap(),
        background: Vec3::ZERO,
        ambient: Vec3::ONE,
        motions: Vec::new(),
        camera_motion: None,
    };
    let (w, h) = (800u32, 8u32);
    let s = RenderSettings {
        width: w,
        height: h,
        samples: 16,
        max_depth: 6,
        ..RenderSettings::default()
    };
    let (film, _) = render(&shapes, &f, &s).unwrap();
    // The edge: where the middle row crosses half of its brightest value.
    let row: Vec<f32> = (0..w).map(|x| film.pixel(x, h / 2).x).collect();
    let top = row.iter().cloned().fold(0.0f32, f32::max);
    let half = 0.5 * top;
    let i = row
        .windows(2)
        .position(|p| (p[0] - half) * (p[1] - half) <= 0.0)
        .expect("an edge");
    let frac = (half - row[i]) / (row[i + 1] - row[i]);
    let pixel = 2.0 / w as f32; // the view is 2 units wide
    let x_edge = -1.0 + (i as f32 + 0.5 + frac) * pixel;
    let theta_t = (theta.sin() / ior).asin();
    let shift = thickness * (theta - theta_t).sin() / theta_t.cos();
    // The wall is bright for x in [0, 100) and dark just below 0; the edge appears shifted by the
    // slab (the sign depends on which way it is turned).
    println!("glass slab: edge at {x_edge}, Snell's law shift {shift}, pixel {pixel}");
    assert!(
        (x_edge.abs() - shift).abs() < 1.5 * pixel,
        "edge at {x_edge}, Snell's law says ±{shift}"
    );
}

// Bits of whole films (every layer on): determinism with many lights, and cancellation (a film
// comes back whole, bit for bit the uncancelled one, or not at all).
fn aov_settings(width: u32, height: u32) -> RenderSettings {
    RenderSettings {
        width,
        height,
        samples: 2,
        aovs: Aovs {
            normal: true,
            depth: true,
            albedo: true,
            object: true,
            cost: true,
        },
        ..RenderSettings::default()
    }
}

/// A layer's name, channels and values as bits.
type LayerBits = (String, Vec<String>, Vec<u32>);

/// Every pixel and layer value as bits, with the layer names and channels.
fn bits(film: &Film) -> (Vec<[u32; 4]>, Vec<LayerBits>) {
    let pixels = film
        .pixels()
        .iter()
        .map(|p| p.to_array().map(f32::to_bits))
        .collect();
    let layers = film
        .layers()
        .iter()
        .map(|l| {
            let data = l.data.iter().map(|v| v.to_bits()).collect();
            (l.name.clone(), l.channels.clone(), data)
        })
        .collect();
    (pixels, layers)
}

/// 40 sphere lights (past the 20 whose dimensions are in the depth blocks) and 24 AO rays
/// (past 12) at every bounce of a mirror: the frame is the same on 1 and 2 threads, bit for
/// bit, and each light and AO ray draws its own random numbers.
#[test]
fn many_area_lights_and_ambient_occlusion_render_deterministically() {
    let shapes = vec![
        Shape::Plane(Plane::new(Vec3::Y, 0.0).unwrap()),
        Shape::Sphere(Sphere::new(0.8).unwrap()),
    ];
    let instances = vec![
        Instance::new(0, 0, Affine3A::IDENTITY).unwrap(),
        Instance::new(1, 1, Affine3A::from_translation(Vec3::new(0.0, 0.8, 0.0))).unwrap(),
        Instance::new(1, 0, Affine3A::from_translation(Vec3::new(1.9, 0.8, -0.5))).unwrap(),
    ];
    let lights = (0..40)
        .map(|i| {
            let a = i as f32 * std::f32::consts::TAU / 40.0;
            Light::Sphere {
                center: Vec3::new(3.0 * a.cos(), 2.5 + 0.02 * i as f32, 3.0 * a.sin()),
                radius: 0.3,
                intensity: Vec3::splat(0.4),
            }
        })
        .collect();
    let frame = Frame {
        instances,
        materials: vec![
            Material::diffuse(Vec3::splat(0.7)),
            Material {
                mirror: 0.8,
                ..Material::diffuse(Vec3::splat(0.2))
            },
        ],
        lights,
        camera: Camera::look_at(
            Vec3::new(0.0, 2.0, 5.0),
            Vec3::new(0.0, 0.6, 0.0),
            Vec3::Y,
            Projection::Perspective { fov_y_deg: 45.0 },
            1.5,
        )
        .unwrap(),
        background: Vec3::new(0.3, 0.4, 0.6),
        ambient: Vec3::splat(0.3),
        motions: Vec::new(),
        camera_motion: None,
    };
    let s = RenderSettings {
        max_depth: 3,
        ambient_occlusion: Some(AmbientOcclusion {
            samples: 24,
            distance: 2.0,
        }),
        ..aov_settings(24, 16)
    };
    let films: Vec<_> = [1, 2]
        .map(|threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| render(&shapes, &frame, &s).unwrap())
        })
        .into();
    assert_eq!(bits(&films[0].0), bits(&films[1].0));
    assert_eq!(films[0].1.rays, films[1].1.rays);
    let rays = films[0].1.rays;
    assert!(rays.shadow > 40 * 24 * 16 && rays.secondary > 0, "{rays:?}");
    // Lit, and not uniformly: the soft shadows and the occlusion are there.
    let lum: Vec<f32> = films[0].0.pixels().iter().map(|p| p.x).collect();
    let (lo, hi) = lum
        .iter()
        .fold((f32::MAX, 0.0f32), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(lo.is_finite() && hi > lo + 0.05, "{lo} {hi}");
}

#[test]
fn a_flag_set_before_the_call_cancels() {
    let (shapes, frame) = still_life(16.0 / 9.0);
    let cancel = AtomicBool::new(true);
    let result = render_cancellable(&shapes, &frame, &aov_settings(32, 18), &cancel);
    assert_eq!(result.unwrap_err(), RenderError::Cancelled);
    assert_eq!(
        RenderError::Cancelled.to_string(),
        "the render was interrupted"
    );
    // The flag is only read.
    assert!(cancel.load(Ordering::Relaxed));
}

#[test]
fn invalid_settings_are_reported_before_cancellation() {
    let (shapes, frame) = still_life(1.0);
    let bad = RenderSettings {
        samples: 0,
        ..aov_settings(8, 8)
    };
    let result = render_cancellable(&shapes, &frame, &bad, &AtomicBool::new(true));
    assert_eq!(result.unwrap_err(), RenderError::BadSamples(0));
}

#[test]
fn an_unset_flag_gives_the_film_of_render_bit_for_bit() {
    let (shapes, frame) = still_life(16.0 / 9.0);
    let s = aov_settings(48, 27);
    let (reference, ref_stats) = render(&shapes, &frame, &s).unwrap();
    let cancel = AtomicBool::new(false);
    let (film, stats) = render_cancellable(&shapes, &frame, &s, &cancel).unwrap();
    assert_eq!((film.width(), film.height()), (48, 27));
    assert_eq!(film.layers().len(), 5);
    assert_eq!(bits(&film), bits(&reference));
    assert_eq!(stats.rays, ref_stats.rays);
    // The scene is not empty: a film of zeros would also be "equal".
    assert!(
        film.pixels()
            .iter()
            .any(|p| p.truncate().max_element() > 0.0)
    );
}

#[test]
fn a_flag_set_during_the_render_gives_cancelled_or_the_whole_film() {
    // One thread, many rows: the flag is set a moment after the start, so most runs stop
    // early; either way no partial film may come back.
    let (shapes, frame) = still_life(1.0);
    let s = RenderSettings {
        samples: 4,
        ..aov_settings(160, 160)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let reference = pool.install(|| render(&shapes, &frame, &s).unwrap().0);
    let cancel = AtomicBool::new(false);
    let result = std::thread::scope(|scope| {
        scope.spawn(|| {
            std::thread::sleep(Duration::from_millis(2));
            cancel.store(true, Ordering::Relaxed);
        });
        pool.install(|| render_cancellable(&shapes, &frame, &s, &cancel))
    });
    match result {
        Err(e) => assert_eq!(e, RenderError::Cancelled),
        Ok((film, _)) => assert_eq!(bits(&film), bits(&reference)),
    }
}
