//! `inbetween demo`: renders a built-in scene (no scene file needed) to PNG and/or EXR, with
//! debug outputs and timing statistics. The lecture scene is the default; `spheres` is the
//! many-instances benchmark scene.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use super::CliError;
use crate::output::aov::aov_picture;
use crate::output::image::{ExrOptions, ExrPrecision, PngOptions, write_exr, write_png};
use crate::render::demo::{lecture_scene, sphere_field};
use crate::render::frame::{Aovs, RenderSettings};
use crate::render::renderer::render;

/// Which built-in scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DemoScene {
    Lecture,
    /// A grid of this many spheres on a floor.
    Spheres(usize),
}

/// What `inbetween demo` does.
#[derive(Debug, Clone)]
pub struct DemoPlan {
    pub scene: DemoScene,
    /// Output path without extension; `.png` / `.exr` are added per format.
    pub out: PathBuf,
    pub png: bool,
    pub exr: bool,
    pub settings: RenderSettings,
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
    pub stats: bool,
}

/// Parses an AOV list (`normal,depth,albedo,object,cost`).
pub fn parse_aovs(list: &[String]) -> Result<Aovs, CliError> {
    let mut a = Aovs::default();
    for name in list {
        match name.as_str() {
            "normal" => a.normal = true,
            "depth" => a.depth = true,
            "albedo" => a.albedo = true,
            "object" => a.object = true,
            "cost" => a.cost = true,
            other => {
                return Err(CliError::Usage(format!(
                    "unknown AOV \"{other}\"; expected normal, depth, albedo, object or cost"
                )));
            }
        }
    }
    Ok(a)
}

/// Renders the plan's scene and writes its files; reports the files (and statistics) to `out`.
pub fn demo(plan: &DemoPlan, out: &mut dyn Write) -> Result<(), CliError> {
    let s = &plan.settings;
    s.validate().map_err(|e| CliError::Usage(e.to_string()))?;
    let aspect = s.width as f32 / s.height as f32;
    let (shapes, frame) = match plan.scene {
        DemoScene::Lecture => lecture_scene(aspect),
        DemoScene::Spheres(n) => sphere_field(n, aspect),
    };
    // The output folder first: a render that cannot be written is not started.
    if let Some(parent) = plan.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| {
            CliError::Failed(format!(
                "cannot create the output folder {}: {e}",
                parent.display()
            ))
        })?;
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = plan.threads {
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| CliError::Failed(format!("cannot start threads: {e}")))?;
    let start = Instant::now();
    let (film, stats) = pool
        .install(|| render(&shapes, &frame, s))
        .map_err(|e| CliError::Failed(e.to_string()))?;
    let elapsed = start.elapsed();
    if let Some((x, y)) = film.first_non_finite() {
        return Err(CliError::Failed(format!(
            "the render produced a non-finite pixel at ({x}, {y}): a renderer bug"
        )));
    }
    let mut written = Vec::new();
    if plan.png {
        let path = plan.out.with_extension("png");
        write_png(&film, &path, &PngOptions::default())
            .map_err(|e| CliError::Failed(e.to_string()))?;
        written.push(path);
        // Debug outputs as pictures beside the frame: out/lecture.cost.png and so on.
        for layer in film.layers() {
            if let Some(picture) = aov_picture(&film, &layer.name) {
                let path = plan.out.with_extension(format!("{}.png", layer.name));
                write_png(&picture, &path, &PngOptions::default())
                    .map_err(|e| CliError::Failed(e.to_string()))?;
                written.push(path);
            }
        }
    }
    if plan.exr {
        let path = plan.out.with_extension("exr");
        let options = ExrOptions {
            precision: ExrPrecision::Half,
            layers: true,
        };
        write_exr(&film, &path, &options).map_err(|e| CliError::Failed(e.to_string()))?;
        written.push(path);
    }
    for p in &written {
        writeln!(out, "wrote {}", p.display())?;
    }
    if plan.stats {
        let r = stats.rays;
        writeln!(
            out,
            "{}x{} {} spp, {} threads: frame {:.3} s (TLAS {:.2} ms, trace {:.3} s); rays {} = primary {} + shadow {} + secondary {}; {:.2} Mrays/s",
            s.width,
            s.height,
            s.samples,
            pool.current_num_threads(),
            elapsed.as_secs_f64(),
            stats.accel_build.as_secs_f64() * 1e3,
            stats.trace.as_secs_f64(),
            r.total(),
            r.primary,
            r.shadow,
            r.secondary,
            stats.rays_per_second() / 1e6
        )?;
    }
    Ok(())
}
