//! `inbetween check`: validates a scene without rendering and prints a summary. Every frame of
//! the scene's range is evaluated too (cheap: no pixels), so a formula that leaves its domain at
//! frame 50 is found now rather than in the middle of a render.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;

use super::CliError;
use crate::pipeline::evaluate_all;
use crate::scene::Scene;

/// What `inbetween check` does (its flags are its plan).
#[derive(Debug, Clone, Args)]
pub struct CheckPlan {
    /// The scene file (TOML).
    pub scene: PathBuf,
}

/// Loads the scene, evaluates each of its frames, and writes a summary to `out`.
pub fn check(plan: &CheckPlan, out: &mut dyn Write) -> Result<(), CliError> {
    let scene = Scene::load(&plan.scene)?;
    let s = scene.settings();
    evaluate_all(&scene, &s.frames.all(), &scene.render_settings(0))?;
    let (t0, t1) = (scene.time_of(s.frames.first), scene.time_of(s.frames.last));
    writeln!(out, "{}: ok", plan.scene.display())?;
    for note in scene.notes() {
        writeln!(out, "  note       {note}")?;
    }
    writeln!(
        out,
        "  frames     {}-{} ({} frames at {} fps, t = {} s to {} s)",
        s.frames.first,
        s.frames.last,
        s.frames.frame_count(),
        s.fps,
        t0,
        t1
    )?;
    let shutter = if s.render.shutter > 0.0 {
        format!(", shutter {}", s.render.shutter)
    } else {
        String::new()
    };
    writeln!(
        out,
        "  render     {}x{}, {} samples per pixel, max depth {}, seed {}{shutter}",
        s.render.width, s.render.height, s.render.samples, s.render.max_depth, s.render.seed
    )?;
    writeln!(out, "  output     {}", s.output)?;
    let names: Vec<&str> = scene.object_names().collect();
    writeln!(out, "  objects    {}{}", names.len(), list(&names))?;
    writeln!(out, "  lights     {}", scene.light_count())?;
    let materials: Vec<&str> = scene.material_names().collect();
    writeln!(out, "  materials  {}{}", materials.len(), list(&materials))?;
    writeln!(out, "  captions   {}", scene.caption_count())?;
    writeln!(out, "  hash       {}", scene.hash_hex())?;
    Ok(())
}

fn list(names: &[&str]) -> String {
    if names.is_empty() {
        return String::new();
    }
    let shown: Vec<&str> = names.iter().take(20).copied().collect();
    let more = if names.len() > shown.len() {
        format!(", and {} more", names.len() - shown.len())
    } else {
        String::new()
    };
    format!(": {}{more}", shown.join(", "))
}
