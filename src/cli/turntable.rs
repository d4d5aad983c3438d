//! `inbetween turntable MODEL`: one revolution of a model, framed and lit automatically
//! ([`crate::scene::turntable`]), rendered like any scene and assembled into a movie.
//!
//! `--out` names a movie (`.mp4` or `.gif`: the frames go to the folder of the same name
//! without the extension, `out/knot.mp4` → `out/knot/frame_####.png`, and stay there, so
//! `--skip-existing` resumes a killed run), or a frame pattern or folder (frames only). The
//! default is `out/<model>_turntable.mp4`. `--save-scene FILE` writes the scene instead of
//! rendering it, for the user to edit and render with `inbetween render FILE`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use super::CliError;
use super::args::{Colour, SequenceFlags, parse_colour, parse_size};
use super::render::{RenderPlan, SceneSource, render};
use crate::geometry::mesh::Mesh;
use crate::output::image::write_bytes_atomically;
use crate::output::movie::movie_kind;
use crate::scene::turntable::{ModelBounds, Turntable, turntable_scene};

/// What `inbetween turntable` does.
#[derive(Debug, Clone)]
pub struct TurntablePlan {
    pub model: PathBuf,
    pub turntable: Turntable,
    /// A movie (`.mp4`, `.gif`), a frame pattern with `#`s, or a folder.
    pub out: Option<String>,
    /// Write the scene file here and stop.
    pub save_scene: Option<PathBuf>,
    pub threads: Option<usize>,
    pub skip_existing: bool,
    pub preview: bool,
    pub stats: bool,
    pub progress: bool,
}

/// `inbetween turntable`'s flags.
#[derive(Debug, clap::Args)]
pub struct TurntableArgs {
    /// The model (.obj, .stl, .ply, .gltf or .glb).
    pub model: PathBuf,
    /// Frames in the revolution.
    #[arg(long, default_value_t = Turntable::default().frames)]
    pub frames: u64,
    /// A movie (.mp4 or .gif), a frame pattern with #### or a folder
    /// (default: out/MODEL_turntable.mp4).
    #[arg(long)]
    pub out: Option<String>,
    /// Frames per second.
    #[arg(long, default_value_t = Turntable::default().fps)]
    pub fps: f64,
    /// The camera's height as an angle above the horizontal, degrees (0 to 89).
    #[arg(long, value_name = "DEGREES", default_value_t = Turntable::default().elevation_deg)]
    pub elevation: f64,
    /// Background: #rrggbb (sRGB), a grey level 0-255, or r,g,b (linear).
    #[arg(long, value_name = "COLOUR", value_parser = parse_colour)]
    pub background: Option<Colour>,
    /// The model's colour: #rrggbb (sRGB), a grey level 0-255, or r,g,b (linear albedo).
    #[arg(long, value_name = "COLOUR", value_parser = parse_colour)]
    pub color: Option<Colour>,
    /// Shade the facets flat instead of with smoothed normals.
    #[arg(long)]
    pub flat: bool,
    /// Image size WIDTHxHEIGHT (default 1280x720).
    #[arg(long, value_name = "WIDTHxHEIGHT", value_parser = parse_size)]
    pub resolution: Option<(u32, u32)>,
    /// Samples per pixel (default 16: the studio lights are spheres, whose soft shadows
    /// need them).
    #[arg(long)]
    pub samples: Option<u32>,
    #[command(flatten)]
    pub run: SequenceFlags,
    /// Write the turntable's scene file here instead of rendering (to edit, then render
    /// with `inbetween render FILE`).
    #[arg(long, value_name = "FILE.toml")]
    pub save_scene: Option<PathBuf>,
}

impl TurntableArgs {
    /// The plan the flags ask for.
    pub fn plan(self) -> TurntablePlan {
        let defaults = Turntable::default();
        let turntable = Turntable {
            frames: self.frames,
            fps: self.fps,
            elevation_deg: self.elevation,
            smooth: !self.flat,
            background: self.background.map_or(defaults.background, Colour::linear),
            color: self.color.map_or(defaults.color, Colour::linear),
            resolution: self.resolution.unwrap_or(defaults.resolution),
            samples: self.samples.unwrap_or(defaults.samples),
            ..defaults
        };
        TurntablePlan {
            model: self.model,
            turntable,
            out: self.out,
            save_scene: self.save_scene,
            threads: self.run.threads,
            skip_existing: self.run.skip_existing,
            preview: self.run.preview,
            stats: self.run.stats,
            progress: true,
        }
    }
}

/// The movie the output names (a `.mp4` or `.gif`, [`movie_kind`]), if any.
fn movie_of(out: &str) -> Option<PathBuf> {
    movie_kind(Path::new(out)).ok().map(|_| PathBuf::from(out))
}

/// `path` written relative to `base` (a folder) when it lies inside it, else absolute.
fn path_from(base: &Path, path: &Path) -> PathBuf {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_owned());
    let (base, path) = (abs(base), abs(path));
    match path.strip_prefix(&base) {
        Ok(rel) => rel.to_owned(),
        Err(_) => path,
    }
}

/// Renders (or writes, with `--save-scene`) the turntable of the plan's model.
pub fn turntable(
    plan: &TurntablePlan,
    out: &mut dyn Write,
    cancel: &AtomicBool,
) -> Result<(), CliError> {
    // Its notes are the scene's too: `render` prints them when it loads the scene.
    let mesh = Mesh::from_file(&plan.model, plan.turntable.smooth)
        .map_err(|e| CliError::Usage(format!("{e}")))?
        .mesh;
    let bounds = ModelBounds::of_mesh(&mesh).ok_or_else(|| {
        CliError::Usage(format!(
            "{}: the model has no finite vertices",
            plan.model.display()
        ))
    })?;
    let model_dir = plan
        .model
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let bad = |e: crate::scene::turntable::TurntableError| {
        CliError::Usage(format!("{}: {e}", plan.model.display()))
    };

    if let Some(file) = &plan.save_scene {
        if file.extension().and_then(|e| e.to_str()) != Some("toml") {
            return Err(CliError::Usage(format!(
                "--save-scene: `{}` should be a .toml file",
                file.display()
            )));
        }
        let scene_dir = file
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let model = path_from(scene_dir, &plan.model);
        let text =
            turntable_scene(&model.to_string_lossy(), &bounds, &plan.turntable).map_err(bad)?;
        write_bytes_atomically(file, text.as_bytes())
            .map_err(|e| CliError::Failed(format!("{}: {e}", file.display())))?;
        writeln!(
            out,
            "wrote {} (render it with `inbetween render {}`)",
            file.display(),
            file.display()
        )?;
        return Ok(());
    }

    // Loaded as if it were a file beside the model, so the mesh path is the model's name.
    let name = plan
        .model
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem = plan
        .model
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".to_owned());
    let text = turntable_scene(&name, &bounds, &plan.turntable).map_err(bad)?;
    let target = plan
        .out
        .clone()
        .unwrap_or_else(|| format!("out/{stem}_turntable.mp4"));
    let movie = movie_of(&target);
    let has_extension = Path::new(&target).extension().is_some();
    if movie.is_none() && has_extension && !target.contains('#') && !Path::new(&target).is_dir() {
        return Err(CliError::Usage(format!(
            "--out: `{target}` is neither a movie (.mp4, .gif), a frame pattern with #### nor a \
             folder"
        )));
    }
    let frames = match &movie {
        Some(m) => m.with_extension("").to_string_lossy().into_owned(),
        None => target.clone(),
    };
    let mut render_plan = RenderPlan::new(SceneSource::Text {
        text,
        name: model_dir.join(format!("{stem}.turntable.toml")),
    });
    render_plan.out = Some(frames);
    render_plan.movie = movie;
    render_plan.threads = plan.threads;
    render_plan.skip_existing = plan.skip_existing;
    render_plan.overrides.preview = plan.preview;
    render_plan.stats = plan.stats;
    render_plan.progress = plan.progress;
    render(&render_plan, out, cancel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn movies_are_named_by_extension() {
        assert_eq!(movie_of("a/b.mp4"), Some(PathBuf::from("a/b.mp4")));
        assert_eq!(movie_of("b.GIF"), Some(PathBuf::from("b.GIF")));
        assert_eq!(movie_of("frames/f_####.png"), None);
        assert_eq!(movie_of("frames"), None);
    }
}
