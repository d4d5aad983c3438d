//! Criterion benchmarks of the quaternion Julia set: the two normals (the analytic gradient of
//! the potential, `Julia::normal`, against central differences of the distance estimate,
//! `central_difference_normal`) at the hit points of one image, the same image traced and shaded
//! with each, and the intersection per ray (primary rays with their normal, and shadow-style
//! `occluded` queries).
//!
//! Run with `cargo bench --bench julia`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Quat, Vec3, Vec3A};

use inbetween::geometry::intersect::{Cost, Intersect};
use inbetween::geometry::julia::{Julia, JuliaParams, JuliaSlice, central_difference_normal};
use inbetween::geometry::ray::Ray;

const W: u32 = 320;
const H: u32 = 240;
const FOV: f32 = 0.75;

/// The rays of a `W × H` pinhole image of the set from `eye`, looking at the origin.
fn image_rays(eye: Vec3A) -> Vec<Ray> {
    let tan = (0.5 * FOV).tan();
    let f = (-eye).normalize();
    let r = f.cross(Vec3A::Y).normalize();
    let up = r.cross(f);
    (0..H)
        .flat_map(|y| {
            (0..W).map(move |x| {
                let px = ((x as f32 + 0.5) / W as f32 * 2.0 - 1.0) * tan * (W as f32 / H as f32);
                let py = (1.0 - (y as f32 + 0.5) / H as f32 * 2.0) * tan;
                Ray::new(eye, f + r * px + up * py)
            })
        })
        .collect()
}

fn sets() -> [(&'static str, Julia); 2] {
    let make = |c, iterations, slice| {
        Julia::new(JuliaParams {
            c,
            iterations,
            threshold: 1e-3,
            pixel_angle: FOV / H as f32,
            slice,
        })
        .unwrap()
    };
    [
        (
            "thin_12",
            make([-0.125, -0.256, 0.847, 0.0895], 12, JuliaSlice::default()),
        ),
        (
            "smooth_turned_40",
            make(
                [-0.2, 0.6, 0.2, 0.2],
                40,
                JuliaSlice {
                    w0: 0.1,
                    left: Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
                    right: Quat::IDENTITY,
                },
            ),
        ),
    ]
}

/// One image: every ray traced, every hit given a normal by `normal`.
fn image(rays: &[Ray], julia: &Julia, normal: impl Fn(Vec3A) -> Vec3A) -> f32 {
    let mut cost = Cost::default();
    rays.iter()
        .filter_map(|r| julia.hit_point(r, 0.0, f32::INFINITY, &mut cost))
        .map(|(_, p)| normal(p).x)
        .sum()
}

fn bench(c: &mut Criterion) {
    let eye = Vec3A::new(0.3, 0.8, 3.2);
    let rays = image_rays(eye);
    for (name, julia) in sets() {
        let points: Vec<Vec3A> = rays
            .iter()
            .filter_map(|r| julia.hit_point(r, 0.0, f32::INFINITY, &mut Cost::default()))
            .map(|(_, p)| p)
            .collect();
        let h = 0.25 * julia.params().threshold;
        println!("{name}: {} rays, {} hits", rays.len(), points.len());

        let mut group = c.benchmark_group(format!("julia_{name}"));
        group.sample_size(20);
        group.throughput(Throughput::Elements(points.len() as u64));
        group.bench_function("normal/analytic", |b| {
            b.iter(|| points.iter().map(|&p| julia.normal(p).x).sum::<f32>())
        });
        group.bench_function("normal/central_differences", |b| {
            b.iter(|| {
                points
                    .iter()
                    .map(|&p| central_difference_normal(&julia, p, h).x)
                    .sum::<f32>()
            })
        });
        // The same image, traced and given normals each way.
        group.throughput(Throughput::Elements(rays.len() as u64));
        group.bench_function("image/analytic", |b| {
            b.iter(|| image(&rays, &julia, |p| julia.normal(p)))
        });
        group.bench_function("image/central_differences", |b| {
            b.iter(|| image(&rays, &julia, |p| central_difference_normal(&julia, p, h)))
        });
        group.bench_function("intersect_per_ray", |b| {
            b.iter(|| {
                let mut cost = Cost::default();
                rays.iter()
                    .filter(|r| julia.intersect(r, 0.0, f32::INFINITY, &mut cost).is_some())
                    .count()
            })
        });
        group.bench_function("occluded_per_ray", |b| {
            b.iter(|| {
                let mut cost = Cost::default();
                rays.iter()
                    .filter(|r| julia.occluded(r, 0.0, f32::INFINITY, &mut cost))
                    .count()
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
