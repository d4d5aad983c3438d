//! Criterion benchmarks of the renderer: whole frames at 1280×720, 1 sample per pixel, with 1
//! and 2 threads, on (a) the lecture scene, (b) 10,000 spheres, (c) a 1,000,000-triangle mesh;
//! each in three variants that isolate the ray kinds (primary only; primary and shadow rays;
//! everything, with reflections), reported as rays per second (criterion's throughput). Also the
//! BVH build of the 1M-triangle mesh and the per-frame TLAS rebuild for 1,000 instances.
//!
//! Run with `cargo bench --bench render`.

use std::sync::Arc;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

use inbetween::geometry::accel::Accel;
use inbetween::geometry::mesh::Mesh;
use inbetween::geometry::shape::Shape;
use inbetween::render::demo::{lecture_scene, mesh_scene, sphere_field, torus_mesh};
use inbetween::render::frame::{Frame, RenderSettings};
use inbetween::render::renderer::render;

const W: u32 = 1280;
const H: u32 = 720;

fn variants(frame: &Frame) -> [(&'static str, Frame, u32); 3] {
    let mut primary = frame.clone();
    primary.lights.clear();
    primary.ambient = glam::Vec3::ZERO;
    let mut shadow = frame.clone();
    for m in &mut shadow.materials {
        m.mirror = 0.0;
        m.transmission = 0.0;
    }
    [
        ("primary", primary, 0),
        ("primary+shadow", shadow, 0),
        ("full", frame.clone(), 5),
    ]
}

fn bench_scene(c: &mut Criterion, name: &str, shapes: &[Shape], frame: &Frame) {
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    for (variant, f, depth) in variants(frame) {
        let settings = RenderSettings {
            width: W,
            height: H,
            samples: 1,
            max_depth: depth,
            ..RenderSettings::default()
        };
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (_, stats) = pool.install(|| render(shapes, &f, &settings).unwrap());
            println!(
                "{name}/{variant}/{threads} threads: rays {} (primary {}, shadow {}, secondary {}), one frame {:.3} s",
                stats.rays.total(),
                stats.rays.primary,
                stats.rays.shadow,
                stats.rays.secondary,
                (stats.accel_build + stats.trace).as_secs_f64()
            );
            group.throughput(Throughput::Elements(stats.rays.total()));
            group.bench_with_input(
                BenchmarkId::new(variant, format!("{threads}t")),
                &threads,
                |b, _| b.iter(|| pool.install(|| render(shapes, &f, &settings).unwrap())),
            );
        }
    }
    group.finish();
}

fn bench(c: &mut Criterion) {
    let aspect = W as f32 / H as f32;
    let (shapes, frame) = lecture_scene(aspect);
    bench_scene(c, "lecture", &shapes, &frame);

    let (shapes, frame) = sphere_field(10_000, aspect);
    bench_scene(c, "spheres_10k", &shapes, &frame);

    // TLAS rebuild for 1,000 instances, against rendering that frame.
    let (shapes, frame) = sphere_field(1_000, aspect);
    c.bench_function("tlas_build_1000_instances", |b| {
        b.iter(|| Accel::build(&shapes, &frame.instances))
    });

    let (pos, idx) = torus_mesh(1.0, 0.35, 1000, 500);
    let start = Instant::now();
    let mesh = Mesh::from_triangles(pos.clone(), idx.clone(), None, None, true).unwrap();
    println!(
        "mesh BVH of {} triangles built in {:.3} s",
        mesh.triangle_count(),
        start.elapsed().as_secs_f64()
    );
    let mut group = c.benchmark_group("mesh_build");
    group.sample_size(10);
    group.bench_function("1M triangles", |b| {
        b.iter(|| Mesh::from_triangles(pos.clone(), idx.clone(), None, None, true).unwrap())
    });
    group.finish();
    let (shapes, frame) = mesh_scene(Shape::Mesh(Arc::new(mesh)), aspect);
    bench_scene(c, "mesh_1M", &shapes, &frame);
}

criterion_group!(benches, bench);
criterion_main!(benches);
