//! Criterion benchmarks of the quaternion Julia set: the two normals (the analytic gradient of
//! the potential, `Julia::normal`, against central differences of the distance estimate,
//! `central_difference_normal`) at the hit points of one image, the same image traced and shaded
//! with each, and the intersection per ray (primary rays with their normal, and shadow-style
//! `occluded` queries).
//!
//! First of all it renders issue 14's benchmark frame (`benches/scenes/julia_benchmark.toml`:
//! 1280×720, 1 sample, one point light with shadows) through the scene loader with 1 and 2
//! threads, best of three each, and prints the frame's time, the distance-estimate
//! evaluations per pixel, the thread time per evaluation and the 1-/2-thread ratio; then the
//! frame on 2 threads as a criterion benchmark.
//!
//! Run with `cargo bench --bench julia`.

use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Quat, Vec3, Vec3A};

use inbetween::geometry::intersect::{Cost, Intersect};
use inbetween::geometry::julia::{Julia, JuliaParams, JuliaSlice, central_difference_normal};
use inbetween::geometry::ray::Ray;
use inbetween::render::renderer::render;
use inbetween::scene::Scene;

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

/// Issue 14's benchmark frame on 1 and 2 threads (module docs).
fn benchmark_frame(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/julia_benchmark.toml");
    let scene = Scene::load(&path).expect("the benchmark frame loads");
    let frame = scene.at(0).expect("the benchmark frame evaluates");
    let settings = scene.render_settings(0);
    let shapes = scene
        .shapes_at(0, &frame.camera, settings.height)
        .expect("the Julia set builds");
    let mut best = [Duration::MAX; 2];
    for (threads, best) in [1usize, 2].into_iter().zip(&mut best) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for _ in 0..3 {
            let (_, stats) = pool.install(|| render(&shapes, &frame, &settings).unwrap());
            *best = (*best).min(stats.accel_build + stats.trace);
            if threads == 2 {
                println!(
                    "julia benchmark frame, {threads} threads: {:.3} s, {:.1} distance estimates per pixel, at most {:.0} ns of thread time each",
                    (stats.accel_build + stats.trace).as_secs_f64(),
                    stats.estimates_per_pixel(),
                    stats.time_per_estimate().unwrap_or_default().as_secs_f64() * 1e9
                );
            }
        }
    }
    println!(
        "julia benchmark frame: best of 3 {:.3} s on 1 thread, {:.3} s on 2, ratio {:.2}",
        best[0].as_secs_f64(),
        best[1].as_secs_f64(),
        best[0].as_secs_f64() / best[1].as_secs_f64()
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let mut group = c.benchmark_group("julia_benchmark_frame");
    group.sample_size(10);
    group.bench_function("2_threads", |b| {
        b.iter(|| pool.install(|| render(&shapes, &frame, &settings).unwrap()))
    });
    group.finish();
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

criterion_group!(benches, benchmark_frame, bench);
criterion_main!(benches);
