//! Built-in scenes that need no scene file: the lecture scene of the benchmarks and of the
//! `demo` command (a checker floor, a box, a striped sphere, a torus, a mirror sphere and two
//! point lights), and a field of many spheres.

use glam::{Affine3A, Quat, Vec3};

use super::camera::{Camera, Projection};
use super::frame::Frame;
use super::light::Light;
use super::material::{Material, Pattern, PatternSpace};
use crate::geometry::instance::Instance;
use crate::geometry::shape::Shape;
use crate::geometry::shapes::{Cuboid, Plane, Sphere, Torus};

fn place(shape: u32, material: u32, m: Affine3A) -> Instance {
    Instance::new(shape, material, m).expect("finite demo transform")
}

/// A frame under the demo scenes' sky (a pale blue background, a faint ambient light).
fn under_sky(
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
        background: Vec3::new(0.55, 0.65, 0.85),
        ambient: Vec3::splat(0.05),
    }
}

fn point_light(position: Vec3, intensity: f32) -> Light {
    Light::Point {
        position,
        intensity: Vec3::splat(intensity),
    }
}

fn perspective(position: Vec3, target: Vec3, fov_y_deg: f32, aspect: f32) -> Camera {
    Camera::look_at(
        position,
        target,
        Vec3::Y,
        Projection::Perspective { fov_y_deg },
        aspect,
    )
    .expect("valid demo camera")
}

/// The lecture scene for an image of the given aspect ratio (width / height).
pub fn lecture_scene(aspect: f32) -> (Vec<Shape>, Frame) {
    let shapes = vec![
        Shape::Plane(Plane::new(Vec3::Y, 0.0).expect("valid demo value")),
        Shape::Cuboid(Cuboid::new(Vec3::new(0.6, 0.6, 0.6)).expect("valid demo value")),
        Shape::Sphere(Sphere::new(0.7).expect("valid demo value")),
        Shape::Torus(Torus::new(0.6, 0.2).expect("valid demo value")),
    ];
    let materials = vec![
        Material {
            pattern: Pattern::Checker {
                scale: 1.0,
                other: Vec3::splat(0.15),
                space: PatternSpace::World,
            },
            ..Material::diffuse(Vec3::splat(0.85))
        },
        Material {
            specular: 0.3,
            shininess: 60.0,
            ..Material::diffuse(Vec3::new(0.8, 0.15, 0.1))
        },
        Material {
            pattern: Pattern::Stripes {
                scale: 0.2,
                other: Vec3::new(0.9, 0.9, 0.2),
                axis: 1,
                space: PatternSpace::Object,
            },
            ..Material::diffuse(Vec3::new(0.1, 0.3, 0.8))
        },
        Material {
            specular: 0.5,
            shininess: 40.0,
            ..Material::diffuse(Vec3::new(0.2, 0.7, 0.3))
        },
        Material {
            albedo: Vec3::ZERO,
            specular: 1.0,
            shininess: 200.0,
            mirror: 0.9,
            ..Material::default()
        },
    ];
    let instances = vec![
        place(0, 0, Affine3A::IDENTITY),
        place(
            1,
            1,
            Affine3A::from_rotation_translation(
                Quat::from_rotation_y(0.5),
                Vec3::new(-2.0, 0.6, 0.0),
            ),
        ),
        place(
            2,
            2,
            Affine3A::from_rotation_translation(
                Quat::from_rotation_x(0.4),
                Vec3::new(0.0, 0.7, 0.5),
            ),
        ),
        place(
            3,
            3,
            Affine3A::from_rotation_translation(
                Quat::from_rotation_x(1.1),
                Vec3::new(2.0, 0.8, 0.0),
            ),
        ),
        place(2, 4, Affine3A::from_translation(Vec3::new(0.8, 0.7, -2.0))),
    ];
    let lights = vec![
        point_light(Vec3::new(6.0, 10.0, 6.0), 300.0),
        point_light(Vec3::new(-6.0, 6.0, 4.0), 80.0),
    ];
    let camera = perspective(
        Vec3::new(0.0, 3.0, 10.0),
        Vec3::new(0.0, 1.0, 0.0),
        35.0,
        aspect,
    );
    (shapes, under_sky(instances, materials, lights, camera))
}

/// `count` small spheres in a square grid on a floor, seen from above at an angle (the
/// many-instances benchmark).
pub fn sphere_field(count: usize, aspect: f32) -> (Vec<Shape>, Frame) {
    let side = (count as f64).sqrt().ceil() as usize;
    let spacing = 1.0f32;
    let half = 0.5 * spacing * side as f32;
    let shapes = vec![
        Shape::Plane(Plane::new(Vec3::Y, 0.0).expect("valid demo value")),
        Shape::Sphere(Sphere::new(0.4).expect("valid demo value")),
    ];
    let materials = vec![
        Material::diffuse(Vec3::splat(0.7)),
        Material {
            specular: 0.4,
            shininess: 50.0,
            ..Material::diffuse(Vec3::new(0.8, 0.3, 0.2))
        },
        Material {
            specular: 0.4,
            shininess: 50.0,
            ..Material::diffuse(Vec3::new(0.2, 0.4, 0.8))
        },
    ];
    let mut instances = vec![place(0, 0, Affine3A::IDENTITY)];
    for i in 0..count {
        let (gx, gz) = ((i % side) as f32, (i / side) as f32);
        let p = Vec3::new(gx * spacing - half, 0.4, gz * spacing - half);
        instances.push(place(1, 1 + (i % 2) as u32, Affine3A::from_translation(p)));
    }
    let lights = vec![
        Light::Directional {
            direction: Vec3::new(-0.4, -1.0, -0.3),
            irradiance: Vec3::splat(2.5),
        },
        point_light(Vec3::new(0.0, 20.0, half), 400.0),
    ];
    let camera = perspective(
        Vec3::new(0.0, 0.45 * side as f32, 0.9 * side as f32),
        Vec3::ZERO,
        50.0,
        aspect,
    );
    (shapes, under_sky(instances, materials, lights, camera))
}

/// A torus tessellated into `2 · rings · segments` triangles (positions and indices), in the
/// xz-plane around y like the analytic torus: the large-mesh benchmark.
pub fn torus_mesh(major: f32, minor: f32, rings: u32, segments: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut pos = Vec::with_capacity((rings * segments) as usize);
    for i in 0..rings {
        let u = i as f32 / rings as f32 * std::f32::consts::TAU;
        for j in 0..segments {
            let v = j as f32 / segments as f32 * std::f32::consts::TAU;
            let r = major + minor * v.cos();
            pos.push(Vec3::new(r * u.cos(), minor * v.sin(), r * u.sin()));
        }
    }
    let mut idx = Vec::with_capacity((2 * rings * segments) as usize);
    for i in 0..rings {
        for j in 0..segments {
            let a = i * segments + j;
            let b = ((i + 1) % rings) * segments + j;
            let c = ((i + 1) % rings) * segments + (j + 1) % segments;
            let d = i * segments + (j + 1) % segments;
            idx.push([a, b, c]);
            idx.push([a, c, d]);
        }
    }
    (pos, idx)
}

/// The large-mesh scene: one mesh (shape 1) on a floor, two point lights.
pub fn mesh_scene(mesh: Shape, aspect: f32) -> (Vec<Shape>, Frame) {
    let shapes = vec![
        Shape::Plane(Plane::new(Vec3::Y, 0.0).expect("valid demo value")),
        mesh,
    ];
    let materials = vec![
        Material::diffuse(Vec3::splat(0.7)),
        Material {
            specular: 0.3,
            shininess: 40.0,
            ..Material::diffuse(Vec3::new(0.8, 0.6, 0.2))
        },
    ];
    let instances = vec![
        place(0, 0, Affine3A::IDENTITY),
        place(
            1,
            1,
            Affine3A::from_rotation_translation(
                Quat::from_rotation_x(0.6),
                Vec3::new(0.0, 1.2, 0.0),
            ),
        ),
    ];
    let lights = vec![
        point_light(Vec3::new(4.0, 8.0, 6.0), 250.0),
        point_light(Vec3::new(-5.0, 5.0, 3.0), 60.0),
    ];
    let camera = perspective(
        Vec3::new(0.0, 2.5, 5.0),
        Vec3::new(0.0, 1.0, 0.0),
        40.0,
        aspect,
    );
    (shapes, under_sky(instances, materials, lights, camera))
}
