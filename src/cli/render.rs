//! `inbetween render`: renders a scene's frames to its output pattern (DESIGN.md §5, §6).
//!
//! The frame list is the scene's range, narrowed by `--frames` and then by `--shard I/N`
//! (contiguous blocks, so that a Slurm array or a Kubernetes Indexed Job passes its index).
//! Each frame is evaluated (`Scene::at`), rendered on a pool of `--threads` workers and written
//! atomically (a temporary file in the same folder, then a rename) with its provenance in the
//! file's metadata: the scene's hash, the frame, the settings, the program version. A frame's
//! pixels depend only on the scene, the frame number and the settings, so shards run as
//! separate processes give the same bytes as one process, and `--skip-existing` (which skips
//! frames whose files exist and decode) resumes a killed render with the same result as an
//! uninterrupted one.
//!
//! Interruption: the caller's `cancel` flag (set by Ctrl-C in the binary) is checked between
//! rows; the frame in flight is dropped, nothing partial is written, and the command returns
//! [`CliError::Interrupted`] (exit code 130). A frame that fails (a write error, a non-finite
//! pixel) does not stop the others; the command then fails with exit code 1 naming them.
//!
//! `--sheet FILE.png` lays the same PNG frames out as a contact sheet ([`super::sheet`]), with
//! the same checks before anything is rendered (and the sheet's size among them).
//!
//! `--movie FILE` (`.mp4`: H.264; `.gif`: a looping GIF; [`crate::output::movie`]) assembles
//! the PNG frames of every frame of the plan, rendered or skipped, in order, once all of them
//! succeeded, at the rate that keeps the scene's time (`movie_fps`), and reports its frames,
//! size, length and the time it took. It is checked before anything is rendered: the
//! extension, the frame rate and the size (what the format holds), that PNG frames are
//! written, and that there is no `--shard` (a shard holds only part of the sequence).

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::CliError;
use super::sheet::SheetPlan;
use crate::output::caption::burn_captions;
use crate::output::image::{
    ExrOptions, ExrPrecision, ImageError, PngOptions, verify_image, write_exr_with_metadata,
    write_png_with_metadata,
};
use crate::output::memory::peak_memory_bytes;
use crate::output::movie::{MovieError, movie_kind, write_movie};
use crate::output::sequence::{OutputPattern, Shard, parse_frames};
use crate::output::sheet::{SheetLayout, SheetOptions, extension};
use crate::render::frame::{RenderError, RenderSettings};
use crate::render::renderer::render_cancellable;
use crate::scene::{Scene, SceneError};

/// The scene shipped inside the binary: what `inbetween render` renders without a scene file.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/lecture.toml");
/// The name the built-in scene goes by in messages.
pub const DEFAULT_SCENE_NAME: &str = "scenes/lecture.toml";

/// Where the scene comes from.
#[derive(Debug, Clone)]
pub enum SceneSource {
    File(PathBuf),
    /// [`DEFAULT_SCENE`].
    BuiltIn,
    /// A scene written by the program (a turntable), read as if it were the file `name`
    /// (relative paths in it are relative to `name`'s folder).
    Text {
        text: String,
        name: PathBuf,
    },
}

/// Which files each frame gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Formats {
    pub png: bool,
    pub exr: bool,
}

/// What `inbetween render` does; `None` fields take the scene's own settings.
#[derive(Debug, Clone)]
pub struct RenderPlan {
    pub scene: SceneSource,
    pub frames: Option<String>,
    pub shard: Option<Shard>,
    /// An output pattern with `#`s, or a folder (frames go to `FOLDER/frame_####.png`).
    pub out: Option<String>,
    pub resolution: Option<(u32, u32)>,
    pub samples: Option<u32>,
    pub threads: Option<usize>,
    /// Default: from the output pattern's extension.
    pub formats: Option<Formats>,
    pub skip_existing: bool,
    /// A quarter of the resolution on each side, one sample per pixel.
    pub preview: bool,
    pub stats: bool,
    /// Draw a progress bar (on a terminal) instead of a line per frame.
    pub progress: bool,
    /// Assemble the PNG frames into this movie (a `.mp4` or `.gif`) after the last frame.
    pub movie: Option<PathBuf>,
    /// Lay the PNG frames out as a contact sheet (a `.png`) after the last frame.
    pub sheet: Option<PathBuf>,
}

impl RenderPlan {
    /// A plan that renders `scene` with its own settings.
    pub fn new(scene: SceneSource) -> Self {
        Self {
            scene,
            frames: None,
            shard: None,
            out: None,
            resolution: None,
            samples: None,
            threads: None,
            formats: None,
            skip_existing: false,
            preview: false,
            stats: false,
            progress: false,
            movie: None,
            sheet: None,
        }
    }
}

/// Loads the plan's scene.
pub fn load_scene(source: &SceneSource) -> Result<Scene, SceneError> {
    match source {
        SceneSource::File(p) => Scene::load(p),
        SceneSource::BuiltIn => Scene::from_text(DEFAULT_SCENE, Path::new(DEFAULT_SCENE_NAME)),
        SceneSource::Text { text, name } => Scene::from_text(text, name),
    }
}

/// One frame's files.
struct Outputs {
    png: Option<PathBuf>,
    exr: Option<PathBuf>,
}

impl Outputs {
    fn paths(&self) -> impl Iterator<Item = &PathBuf> {
        self.png.iter().chain(self.exr.iter())
    }
}

/// Renders the plan's frames; reports each frame (or a progress bar) and a summary to `out`.
pub fn render(plan: &RenderPlan, out: &mut dyn Write, cancel: &AtomicBool) -> Result<(), CliError> {
    let scene = load_scene(&plan.scene)?;
    let s = scene.settings().clone();

    // Which frames, which files.
    let mut frames = match &plan.frames {
        Some(spec) => {
            parse_frames(spec, s.frames).map_err(|e| CliError::Usage(format!("--frames: {e}")))?
        }
        None => s.frames.all(),
    };
    if let Some(shard) = plan.shard {
        frames = shard.select(&frames).to_vec();
    }
    let pattern_text = match &plan.out {
        Some(o) if o.contains('#') => o.clone(),
        Some(folder) => Path::new(folder)
            .join("frame_####.png")
            .to_string_lossy()
            .into_owned(),
        None => s.output.clone(),
    };
    let pattern =
        OutputPattern::parse(&pattern_text).map_err(|e| CliError::Usage(format!("--out: {e}")))?;
    let formats = plan.formats.unwrap_or_else(|| {
        let exr = Path::new(&pattern_text)
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
        Formats { png: !exr, exr }
    });
    // The movie's kind, checked before any work (its rate and size below, once the resolution
    // is known).
    let usage = |e: MovieError| CliError::Usage(format!("--movie: {e}"));
    let movie_kind = plan
        .movie
        .as_deref()
        .map(movie_kind)
        .transpose()
        .map_err(usage)?;
    // Movies and sheets are made of the whole sequence's PNG frames.
    let assembled = [
        ("--movie", plan.movie.is_some()),
        ("--sheet", plan.sheet.is_some()),
    ];
    for (flag, _) in assembled.iter().filter(|(_, set)| *set) {
        if plan.shard.is_some() {
            return Err(CliError::Usage(format!(
                "{flag} cannot be used with --shard: a shard renders only part of the \
                 sequence; render the shards without {flag}, then, once all of them have \
                 finished, run the render once more without --shard, with --skip-existing \
                 {flag} FILE (it skips every frame and assembles the file)"
            )));
        }
        if !formats.png {
            return Err(CliError::Usage(format!(
                "{flag} is assembled from the PNG frames, but only EXR is written; add png \
                 (--format png,exr)"
            )));
        }
    }
    if let Some(sheet) = &plan.sheet {
        if extension(sheet) != "png" {
            return Err(CliError::Usage(format!(
                "--sheet {}: a contact sheet is written as .png",
                sheet.display()
            )));
        }
    }
    let outputs = |frame: u64| Outputs {
        png: formats
            .png
            .then(|| pattern.path_with_extension(frame, "png")),
        exr: formats
            .exr
            .then(|| pattern.path_with_extension(frame, "exr")),
    };

    // How to render.
    let (mut width, mut height) = plan.resolution.unwrap_or((s.width, s.height));
    let mut samples = plan.samples.unwrap_or(s.samples);
    if plan.preview {
        width = (width / 4).max(1);
        height = (height / 4).max(1);
        samples = 1;
    }
    let base = RenderSettings {
        width,
        height,
        samples,
        ..scene.render_settings(0)
    };
    base.validate()
        .map_err(|e| CliError::Usage(e.to_string()))?;
    if plan.sheet.is_some() {
        SheetLayout::new(frames.len(), (width, height), &SheetOptions::default())
            .map_err(|e| CliError::Usage(format!("--sheet: {e}")))?;
    }
    if let (Some(kind), Some(movie)) = (movie_kind, &plan.movie) {
        kind.check(movie_fps(&frames, s.fps), width, height, movie)
            .map_err(usage)?;
    }
    if plan.threads == Some(0) {
        return Err(CliError::Usage("--threads must be at least 1".into()));
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = plan.threads {
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| CliError::Failed(format!("cannot start threads: {e}")))?;

    // Every frame is evaluated before the first is rendered: a bad value at frame 90 is found
    // in milliseconds, not after an hour of rendering.
    let aspect = width as f32 / height as f32;
    for &frame in &frames {
        let world = scene.at_aspect(frame, aspect)?;
        scene.shapes_at(frame, &world.camera, height)?;
        scene.captions_at(frame, &world.camera)?;
    }
    // The output folders, so that an unwritable path fails before any work.
    if let Some(&first) = frames.first() {
        for p in outputs(first)
            .paths()
            .chain(plan.movie.iter())
            .chain(plan.sheet.iter())
        {
            if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| {
                    CliError::Failed(format!(
                        "cannot create the output folder {}: {e}",
                        dir.display()
                    ))
                })?;
            }
        }
    }

    let scene_name = match &plan.scene {
        SceneSource::File(p) => p.display().to_string(),
        SceneSource::BuiltIn => DEFAULT_SCENE_NAME.to_owned(),
        SceneSource::Text { name, .. } => name.display().to_string(),
    };
    let bar = (plan.progress && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(frames.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} frames, eta {eta} {msg}",
            )
            .expect("a valid template"),
        );
        bar
    });
    let report = |line: String, out: &mut dyn Write| -> Result<(), CliError> {
        match &bar {
            Some(b) => {
                b.println(line);
                Ok(())
            }
            None => Ok(writeln!(out, "{line}")?),
        }
    };

    let start = Instant::now();
    let mut times: Vec<Duration> = Vec::new();
    let mut rays = 0u64;
    let mut trace = Duration::ZERO;
    let (mut rendered, mut skipped) = (0usize, 0usize);
    let mut failed: Vec<(u64, String)> = Vec::new();
    for &frame in &frames {
        if cancel.load(Ordering::Relaxed) {
            return Err(CliError::Interrupted);
        }
        let files = outputs(frame);
        if plan.skip_existing && files.paths().all(|p| verify_image(p).is_ok()) {
            skipped += 1;
            report(format!("frame {frame}: exists, skipped"), out)?;
            if let Some(b) = &bar {
                b.inc(1);
            }
            continue;
        }
        let t0 = Instant::now();
        let world = scene.at_aspect(frame, aspect)?;
        let shapes = scene.shapes_at(frame, &world.camera, height)?;
        let settings = RenderSettings {
            frame: frame as i64,
            ..base
        };
        let result = pool.install(|| render_cancellable(&shapes, &world, &settings, cancel));
        let (mut film, stats) = match result {
            Ok(r) => r,
            Err(RenderError::Cancelled) => return Err(CliError::Interrupted),
            Err(e) => return Err(CliError::Failed(format!("frame {frame}: {e}"))),
        };
        if cancel.load(Ordering::Relaxed) {
            return Err(CliError::Interrupted);
        }
        if let Some((x, y)) = film.first_non_finite() {
            let why = format!("a non-finite pixel at ({x}, {y}): a renderer bug");
            report(format!("frame {frame}: FAILED: {why}"), out)?;
            failed.push((frame, why));
            continue;
        }
        let captions = scene.captions_at(frame, &world.camera)?;
        if let Err(e) = burn_captions(&mut film, &captions, s.exposure) {
            let why = format!("a caption cannot be drawn: {e}");
            report(format!("frame {frame}: FAILED: {why}"), out)?;
            failed.push((frame, why));
            continue;
        }
        let meta = scene
            .frame_metadata(&scene_name, frame, &settings)
            .map_err(|e| CliError::Failed(format!("frame metadata: {e}")))?;
        let t = scene.time_of(frame);
        let mut written = Vec::new();
        let mut write = || -> Result<(), ImageError> {
            if let Some(p) = &files.png {
                let options = PngOptions {
                    exposure: s.exposure,
                    alpha: s.transparent_background,
                    ..PngOptions::default()
                };
                write_png_with_metadata(&film, p, &options, &meta)?;
                written.push(p.clone());
            }
            if let Some(p) = &files.exr {
                let options = ExrOptions {
                    precision: ExrPrecision::Half,
                    layers: true,
                };
                write_exr_with_metadata(&film, p, &options, &meta)?;
                written.push(p.clone());
            }
            Ok(())
        };
        if let Err(e) = write() {
            report(format!("frame {frame}: FAILED: {e}"), out)?;
            failed.push((frame, e.to_string()));
            continue;
        }
        let elapsed = t0.elapsed();
        times.push(elapsed);
        rays += stats.rays.total();
        trace += stats.trace;
        rendered += 1;
        let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        let mut line = format!(
            "frame {frame} (t = {t:.3} s): {} in {:.2} s",
            names.join(", "),
            elapsed.as_secs_f64()
        );
        if plan.stats {
            line.push_str(&format!(
                ", {:.2} Mrays/s, TLAS {:.2} ms",
                stats.rays_per_second() / 1e6,
                stats.accel_build.as_secs_f64() * 1e3
            ));
        }
        report(line, out)?;
        if let Some(b) = &bar {
            b.inc(1);
        }
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }

    let total = start.elapsed();
    writeln!(
        out,
        "{rendered} frames rendered, {skipped} skipped, {} failed, in {:.2} s ({width}x{height}, {samples} spp, {} threads)",
        failed.len(),
        total.as_secs_f64(),
        pool.current_num_threads()
    )?;
    if plan.stats && !times.is_empty() {
        times.sort_unstable();
        let median = times[times.len() / 2];
        let memory = peak_memory_bytes().map_or("unknown".to_owned(), |b| {
            format!("{:.1} MiB", b as f64 / (1 << 20) as f64)
        });
        writeln!(
            out,
            "stats: median {:.3} s per frame (min {:.3}, max {:.3}); {:.2} Mrays/s over the traced time; peak memory {memory}",
            median.as_secs_f64(),
            times[0].as_secs_f64(),
            times[times.len() - 1].as_secs_f64(),
            rays as f64 / trace.as_secs_f64().max(1e-9) / 1e6,
        )?;
    }
    if !failed.is_empty() {
        let list: Vec<String> = failed
            .iter()
            .map(|(f, why)| format!("frame {f}: {why}"))
            .collect();
        let movie: String = plan
            .movie
            .iter()
            .chain(plan.sheet.iter())
            .map(|m| format!("\n{} was not written", m.display()))
            .collect();
        return Err(CliError::Failed(format!(
            "{} of {} frames failed:\n  {}{movie}",
            failed.len(),
            frames.len(),
            list.join("\n  ")
        )));
    }
    if cancel.load(Ordering::Relaxed) {
        return Err(CliError::Interrupted);
    }
    let pngs: Vec<PathBuf> = frames
        .iter()
        .filter_map(|&frame| outputs(frame).png)
        .collect();
    if let Some(sheet) = &plan.sheet {
        super::sheet::sheet(&SheetPlan::new(pngs.clone(), sheet.clone()), out)?;
    }
    if let (Some(kind), Some(movie)) = (movie_kind, &plan.movie) {
        let t0 = Instant::now();
        let info = write_movie(kind, &pngs, movie_fps(&frames, s.fps), movie)
            .map_err(|e| CliError::Failed(e.to_string()))?;
        let ((w, h), (fw, fh)) = (info.size, info.frame_size);
        let size = if info.size == info.frame_size {
            format!("{w}x{h}")
        } else {
            format!("{fw}x{fh} padded to {w}x{h}")
        };
        let length = if info.bytes < 1_000_000 {
            format!("{:.1} kB", info.bytes as f64 / 1e3)
        } else {
            format!("{:.2} MB", info.bytes as f64 / 1e6)
        };
        writeln!(
            out,
            "wrote {} ({} frames, {size}, {length}) in {:.2} s",
            movie.display(),
            info.frames,
            t0.elapsed().as_secs_f64()
        )?;
    }
    Ok(())
}

/// The rate at which a movie of `frames` keeps the scene's time: the scene's fps for every
/// frame, less for a list with gaps (`--frames 0-95:2` plays at half the rate, so the movie
/// lasts as long as the sequence).
fn movie_fps(frames: &[u64], fps: f64) -> f64 {
    match (frames.first(), frames.last()) {
        (Some(&a), Some(&b)) if b > a => fps * (frames.len() - 1) as f64 / (b - a) as f64,
        _ => fps,
    }
}

#[cfg(test)]
mod tests {
    use super::movie_fps;

    #[test]
    fn movies_of_stepped_frame_lists_keep_the_scene_time() {
        assert_eq!(movie_fps(&[0, 1, 2, 3], 24.0), 24.0);
        assert_eq!(movie_fps(&[0, 2, 4, 6], 24.0), 12.0);
        assert_eq!(movie_fps(&[10, 13, 16], 30.0), 10.0);
        assert_eq!(movie_fps(&[5], 24.0), 24.0);
        assert_eq!(movie_fps(&[], 24.0), 24.0);
    }
}
