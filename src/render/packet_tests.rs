//! The packet path of the renderer against one ray at a time: a Julia set over a floor, with a
//! point, a sphere and a directional light, ambient light (the set's own occlusion) and traced
//! ambient occlusion, rendered both ways gives the same film, bit for bit, and the same ray
//! counts; with the normal, depth and albedo layers too. (The cost layer may differ: a packet's
//! top-level traversal is not culled by its Julia hits.)

use glam::{Affine3A, Quat, Vec3};

use super::camera::{Camera, Projection};
use super::frame::{AmbientOcclusion, Aovs, Frame, RenderSettings};
use super::light::Light;
use super::material::Material;
use super::renderer::{render, render_one_ray_at_a_time};
use crate::geometry::instance::Instance;
use crate::geometry::julia::{Julia, JuliaParams, JuliaSlice};
use crate::geometry::shape::Shape;
use crate::geometry::shapes::{Plane, Sphere};

/// The benchmark frame's set (benches/scenes/julia_benchmark.toml) at `pixel_angle`.
fn julia(pixel_angle: f32) -> Julia {
    Julia::new(JuliaParams {
        c: [-0.291, -0.399, 0.339, 0.437],
        iterations: 10,
        threshold: 1e-3,
        pixel_angle,
        slice: JuliaSlice::default(),
    })
    .unwrap()
}

fn scene(width: u32, height: u32) -> (Vec<Shape>, Frame) {
    let fov = 40.0f32;
    let pixel_angle = 2.0 * (0.5 * fov.to_radians()).tan() / height as f32;
    let shapes = vec![
        Shape::Julia(julia(pixel_angle)),
        Shape::Plane(Plane::new(Vec3::Y, -1.3).unwrap()),
        Shape::Sphere(Sphere::new(0.3).unwrap()),
    ];
    let copper = Material {
        specular: 0.5,
        shininess: 40.0,
        ..Material::diffuse(Vec3::new(0.85, 0.45, 0.25))
    };
    let instances = vec![
        Instance::new(0, 0, Affine3A::from_rotation_y(30f32.to_radians())).unwrap(),
        Instance::new(1, 1, Affine3A::IDENTITY).unwrap(),
        Instance::new(
            2,
            1,
            Affine3A::from_scale_rotation_translation(
                Vec3::ONE,
                Quat::IDENTITY,
                Vec3::new(1.3, -0.6, 0.8),
            ),
        )
        .unwrap(),
    ];
    let frame = Frame {
        instances,
        materials: vec![copper, Material::diffuse(Vec3::splat(0.5))],
        lights: vec![
            Light::Point {
                position: Vec3::new(4.0, 6.0, 5.0),
                intensity: Vec3::splat(120.0),
            },
            Light::Sphere {
                center: Vec3::new(-3.0, 5.0, 4.0),
                radius: 0.8,
                intensity: Vec3::splat(50.0),
            },
            Light::Directional {
                direction: Vec3::new(-0.6, -0.3, -1.0).normalize(),
                irradiance: Vec3::splat(0.4),
            },
        ],
        camera: Camera::look_at(
            Vec3::new(0.0, 0.9, 3.4),
            Vec3::ZERO,
            Vec3::Y,
            Projection::Perspective { fov_y_deg: fov },
            width as f32 / height as f32,
        )
        .unwrap(),
        background: Vec3::new(0.08, 0.09, 0.12),
        ambient: Vec3::splat(0.2),
        motions: Vec::new(),
        camera_motion: None,
    };
    (shapes, frame)
}

#[test]
fn packets_render_the_film_of_one_ray_at_a_time() {
    // 203 columns: the last run of each row is a partial packet.
    let (w, h) = (203, 120);
    let (shapes, frame) = scene(w, h);
    for (samples, ambient_occlusion) in [
        (1, None),
        (
            2,
            Some(AmbientOcclusion {
                samples: 2,
                distance: 0.5,
            }),
        ),
    ] {
        let settings = RenderSettings {
            width: w,
            height: h,
            samples,
            max_depth: 2,
            ambient_occlusion,
            aovs: Aovs {
                normal: true,
                depth: true,
                albedo: true,
                ..Aovs::default()
            },
            ..RenderSettings::default()
        };
        let (packets, ps) = render(&shapes, &frame, &settings).unwrap();
        let (reference, rs) = render_one_ray_at_a_time(&shapes, &frame, &settings).unwrap();
        assert_eq!(ps.rays, rs.rays);
        let differ = packets
            .pixels()
            .iter()
            .zip(reference.pixels())
            .filter(|(a, b)| a.to_array().map(f32::to_bits) != b.to_array().map(f32::to_bits))
            .count();
        assert_eq!(differ, 0, "{differ} pixels differ");
        assert!(packets.pixels() == reference.pixels());
        for name in ["normal", "depth", "albedo"] {
            assert!(
                packets.layer(name) == reference.layer(name),
                "layer {name} differs"
            );
        }
        // The set covers a good part of the frame, and its marches are counted.
        assert!(ps.estimates > 20 * u64::from(w * h), "{}", ps.estimates);
    }
}
