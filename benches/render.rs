//! Criterion benchmarks of the renderer: whole frames at 1280×720, 1 sample per pixel, with 1
//! and 2 threads, on (a) the still life (`benches/scenes/still_life.toml`: every kind of
//! surface), (b) 10,000 spheres, (c) a 1,000,000-triangle mesh — all scene files, the last two
//! generated here as TOML (and an OBJ) and loaded like any scene;
//! each in three variants that isolate the ray kinds (primary only; primary and shadow rays;
//! everything, with reflections), reported as rays per second (criterion's throughput). Also the
//! BVH build of the 1M-triangle mesh and the per-frame TLAS rebuild for 1,000 instances.
//!
//! Run with `cargo bench --bench render`.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

use inbetween::geometry::accel::Accel;
use inbetween::geometry::mesh::Mesh;
use inbetween::geometry::shape::Shape;
use inbetween::render::frame::{Frame, RenderSettings};
use inbetween::render::renderer::render;
use inbetween::scene::Scene;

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

/// The sky and floor of the generated scenes.
const SKY: &str = "background = [0.55, 0.65, 0.85]\nambient = [0.05, 0.05, 0.05]\n";

/// `count` small spheres in a square grid on a floor, seen from above at an angle (the
/// many-instances benchmark), as a scene file.
fn sphere_field_toml(count: usize) -> String {
    let side = (count as f64).sqrt().ceil() as usize;
    let half = 0.5 * side as f64;
    let mut t = format!("[render]\nresolution = [{W}, {H}]\n{SKY}");
    writeln!(
        t,
        "[camera]\nposition = [0.0, {}, {}]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 50.0",
        0.45 * side as f32,
        0.9 * side as f32
    )
    .unwrap();
    t.push_str("[[lights]]\nkind = \"directional\"\ndirection = [-0.4, -1.0, -0.3]\nirradiance = [2.5, 2.5, 2.5]\n");
    writeln!(t, "[[lights]]\nkind = \"point\"\nposition = [0.0, 20.0, {half}]\nintensity = [400.0, 400.0, 400.0]").unwrap();
    t.push_str("[materials.floor]\nalbedo = [0.7, 0.7, 0.7]\n");
    t.push_str("[materials.red]\nalbedo = [0.8, 0.3, 0.2]\nspecular = 0.4\nshininess = 50.0\n");
    t.push_str("[materials.blue]\nalbedo = [0.2, 0.4, 0.8]\nspecular = 0.4\nshininess = 50.0\n");
    t.push_str("[[objects]]\nname = \"floor\"\nshape = { plane = { normal = [0.0, 1.0, 0.0] } }\nmaterial = \"floor\"\n");
    for i in 0..count {
        let (gx, gz) = ((i % side) as f64, (i / side) as f64);
        writeln!(
            t,
            "[[objects]]\nname = \"s{i}\"\nshape = {{ sphere = {{ radius = 0.4 }} }}\nmaterial = \"{}\"\ntranslate = [{}, 0.4, {}]",
            if i % 2 == 0 { "red" } else { "blue" },
            gx - half,
            gz - half
        )
        .unwrap();
    }
    t
}

/// A torus tessellated into `2 · rings · segments` triangles (positions and indices), in the
/// xz-plane around y like the analytic torus: the large-mesh benchmark.
fn torus_mesh(
    major: f32,
    minor: f32,
    rings: u32,
    segments: u32,
) -> (Vec<glam::Vec3>, Vec<[u32; 3]>) {
    let mut pos = Vec::with_capacity((rings * segments) as usize);
    for i in 0..rings {
        let u = i as f32 / rings as f32 * std::f32::consts::TAU;
        for j in 0..segments {
            let v = j as f32 / segments as f32 * std::f32::consts::TAU;
            let r = major + minor * v.cos();
            pos.push(glam::Vec3::new(r * u.cos(), minor * v.sin(), r * u.sin()));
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

/// The large-mesh scene: the mesh in `obj` (a file name beside the scene) on a floor, tilted,
/// under two point lights.
fn mesh_scene_toml(obj: &str) -> String {
    format!(
        "[render]\nresolution = [{W}, {H}]\n{SKY}\
         [camera]\nposition = [0.0, 2.5, 5.0]\nlook_at = [0.0, 1.0, 0.0]\nfov_deg = 40.0\n\
         [[lights]]\nkind = \"point\"\nposition = [4.0, 8.0, 6.0]\nintensity = [250.0, 250.0, 250.0]\n\
         [[lights]]\nkind = \"point\"\nposition = [-5.0, 5.0, 3.0]\nintensity = [60.0, 60.0, 60.0]\n\
         [materials.floor]\nalbedo = [0.7, 0.7, 0.7]\n\
         [materials.gold]\nalbedo = [0.8, 0.6, 0.2]\nspecular = 0.3\nshininess = 40.0\n\
         [[objects]]\nname = \"floor\"\nshape = {{ plane = {{ normal = [0.0, 1.0, 0.0] }} }}\nmaterial = \"floor\"\n\
         [[objects]]\nname = \"torus\"\nshape = {{ mesh = {{ path = \"{obj}\", smooth = true }} }}\nmaterial = \"gold\"\n\
         translate = [0.0, 1.2, 0.0]\nrotate = {{ axis_deg = [1.0, 0.0, 0.0], angle_deg = 34.37746770784939 }}\n"
    )
}

/// Frame 0 of a scene, with its shapes.
fn frame_of(scene: &Scene) -> (Vec<Shape>, Frame) {
    let frame = scene.at(0).expect("the benchmark scene evaluates");
    (scene.shapes().to_vec(), frame)
}

fn bench(c: &mut Criterion) {
    let still_life = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/still_life.toml");
    let (shapes, frame) = frame_of(&Scene::load(&still_life).expect("the still life loads"));
    bench_scene(c, "still_life", &shapes, &frame);

    let spheres = |n| {
        let text = sphere_field_toml(n);
        frame_of(&Scene::from_text(&text, Path::new("spheres.toml")).expect("the field loads"))
    };
    let (shapes, frame) = spheres(10_000);
    bench_scene(c, "spheres_10k", &shapes, &frame);

    // TLAS rebuild for 1,000 instances, against rendering that frame.
    let (shapes, frame) = spheres(1_000);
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
    // The same mesh as a file of a scene, loaded as users load theirs.
    let dir = std::env::temp_dir().join(format!("inbetween-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut obj = String::with_capacity(64 * (pos.len() + idx.len()));
    for p in &pos {
        writeln!(obj, "v {} {} {}", p.x, p.y, p.z).unwrap();
    }
    for [a, b, c] in &idx {
        writeln!(obj, "f {} {} {}", a + 1, b + 1, c + 1).unwrap();
    }
    std::fs::write(dir.join("torus_1m.obj"), obj).unwrap();
    let scene = Scene::from_text(&mesh_scene_toml("torus_1m.obj"), &dir.join("mesh.toml"))
        .expect("the mesh scene loads");
    let (shapes, frame) = frame_of(&scene);
    let _ = std::fs::remove_dir_all(&dir);
    bench_scene(c, "mesh_1M", &shapes, &frame);
}

criterion_group!(benches, bench);
criterion_main!(benches);
