//! The per-frame overhead of animation (issue 4): evaluating a scene at a frame (`Scene::at`:
//! every animated value, aims, the hierarchy; `shapes_at` for the Julia sets' parameters) and
//! rebuilding the TLAS, against rendering the
//! frame. Loading is excluded. Both are timed in one run, alternating, and reported as medians
//! and as a ratio (the machines are shared and noisy: a ratio in one run is what compares).
//!
//! Run with `cargo bench --bench scene` (optionally `-- SCENE.toml`); default: the shipped
//! lecture scene at 1280x720 with its own samples per pixel, and at 1 sample.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use inbetween::geometry::accel::Accel;
use inbetween::render::frame::RenderSettings;
use inbetween::render::renderer::render;
use inbetween::scene::Scene;

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort_unstable();
    v[v.len() / 2]
}

fn main() {
    let path = std::env::args()
        .skip(1)
        .find(|a| a.ends_with(".toml"))
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lecture.toml").to_owned());
    let scene = Scene::load(Path::new(&path)).expect("the scene loads");
    let frames = scene.settings().frames;
    let (w, h) = (1280u32, 720u32);
    let aspect = w as f32 / h as f32;
    let threads = rayon::current_num_threads();
    for samples in [scene.settings().render.samples, 1] {
        let mut overhead = Vec::new();
        let mut renders = Vec::new();
        let rounds = 7;
        for round in 0..rounds {
            let frame = frames.first + (round as u64 * 7) % frames.frame_count();
            // The overhead: many repetitions per sample, it is short.
            let reps = 200;
            let t0 = Instant::now();
            for _ in 0..reps {
                let world = scene.at_aspect(frame, aspect).unwrap();
                let shapes = scene.shapes_at(frame, &world.camera, h).unwrap();
                let accel = Accel::build(&shapes, &world.instances);
                black_box(&accel);
            }
            overhead.push(t0.elapsed() / reps);
            let world = scene.at_aspect(frame, aspect).unwrap();
            let shapes = scene.shapes_at(frame, &world.camera, h).unwrap();
            let settings = RenderSettings {
                width: w,
                height: h,
                samples,
                frame: frame as i64,
                ..scene.render_settings(frame)
            };
            let t0 = Instant::now();
            black_box(render(&shapes, &world, &settings).unwrap());
            renders.push(t0.elapsed());
        }
        let (o, r) = (median(overhead), median(renders));
        println!(
            "{path}: {w}x{h}, {samples} spp, {threads} threads: Scene::at + TLAS median {:.1} us, render median {:.1} ms, overhead {:.4} % of the frame",
            o.as_secs_f64() * 1e6,
            r.as_secs_f64() * 1e3,
            100.0 * o.as_secs_f64() / r.as_secs_f64()
        );
    }
}
