//! `inbetween render`: renders a scene's frames to its output pattern (ARCHITECTURE.md: Contracts, the command line; Contracts, files and failures).
//!
//! The frame list is the scene's range, narrowed by `--frames` and then by `--shard I/N`
//! (contiguous blocks, so that a Slurm array or a Kubernetes Indexed Job passes its index).
//! Each frame goes through the one pipeline ([`crate::pipeline`]): evaluated, rendered on a
//! pool of `--threads` workers, captioned and written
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

//! `--aov normal,depth,albedo,object,cost` adds debug layers: in the EXR as layers, and beside
//! each PNG as pictures (`frame_0001.normal.png`, ...).
//!
//! The command is three steps: a [`job::Job`] (the plan checked against the scene, every frame
//! evaluated), the frame loop ([`frames::render_frames`]) and the assembly of the movie and the
//! sheet ([`assemble::assemble`]).

pub mod assemble;
pub mod frames;
pub mod job;

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Args;

use super::CliError;
use super::args::{
    FileFormat, SequenceFlags, formats, parse_aov, parse_format, parse_size, thread_pool,
};
use crate::geometry::shape::Shape;
use crate::output::memory::peak_memory_bytes;
use crate::output::sequence::Shard;
use crate::pipeline::{Formats, Overrides};
use crate::render::frame::{Aov, Aovs};
use crate::scene::{Scene, SceneError};
pub use job::{DEFAULT_SCENE, DEFAULT_SCENE_NAME};

/// `inbetween render`'s flags.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The scene file (TOML).
    pub scene: Option<PathBuf>,
    /// Frames: N, A-B, A-B:STEP, or a comma list, within the scene's range.
    #[arg(long)]
    pub frames: Option<String>,
    /// Render only block I of N (0-based), e.g. a Slurm array's or Kubernetes Indexed
    /// Job's index: the N shards together render every frame exactly once.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Output pattern with #### for the frame number, or a folder.
    #[arg(long)]
    pub out: Option<String>,
    /// Image size WIDTHxHEIGHT (default: the scene's).
    #[arg(long, value_name = "WIDTHxHEIGHT", value_parser = parse_size)]
    pub resolution: Option<(u32, u32)>,
    /// Samples per pixel (default: the scene's).
    #[arg(long)]
    pub samples: Option<u32>,
    /// Motion blur: the fraction of the frame interval the shutter is open, from the frame's
    /// time, 0 to 1 (default: the scene's; 0 is no blur).
    #[arg(long, value_name = "FRACTION")]
    pub shutter: Option<f32>,
    /// File formats, comma separated: png, exr (default: the output pattern's extension).
    #[arg(long, value_delimiter = ',', value_parser = parse_format)]
    pub format: Vec<FileFormat>,
    /// Debug layers, comma separated: normal, depth, albedo, object, cost. They go into the EXR
    /// as layers and beside each PNG as pictures (frame_0001.normal.png).
    #[arg(long, value_delimiter = ',', value_parser = parse_aov)]
    pub aov: Vec<Aov>,
    #[command(flatten)]
    pub run: SequenceFlags,
    /// After the last frame, assemble the PNG frames into a movie: FILE.mp4 (H.264, yuv420p,
    /// for browsers and slides; odd sizes padded to even) or FILE.gif (looping).
    #[arg(long, value_name = "FILE")]
    pub movie: Option<PathBuf>,
    /// After the last frame, lay the PNG frames out as a labelled contact sheet (.png).
    #[arg(long, value_name = "FILE")]
    pub sheet: Option<PathBuf>,
}

impl RenderArgs {
    /// The plan the flags ask for.
    ///
    /// # Errors
    ///
    /// [`CliError::Usage`] for a bad `--shard`.
    pub fn plan(self) -> Result<RenderPlan, CliError> {
        let shard = self
            .shard
            .map(|s| Shard::parse(&s).map_err(|e| CliError::Usage(format!("--shard: {e}"))))
            .transpose()?;
        Ok(RenderPlan {
            frames: self.frames,
            shard,
            out: self.out,
            overrides: Overrides {
                resolution: self.resolution,
                samples: self.samples,
                preview: self.run.preview,
                aovs: Aovs::of(&self.aov),
                shutter: self.shutter,
            },
            threads: self.run.threads,
            formats: formats(&self.format),
            skip_existing: self.run.skip_existing,
            stats: self.run.stats,
            progress: true,
            movie: self.movie,
            sheet: self.sheet,
            ..RenderPlan::new(match self.scene {
                Some(p) => SceneSource::File(p),
                None => SceneSource::BuiltIn,
            })
        })
    }
}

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

/// What `inbetween render` does; `None` fields take the scene's own settings.
#[derive(Debug, Clone)]
pub struct RenderPlan {
    pub scene: SceneSource,
    pub frames: Option<String>,
    pub shard: Option<Shard>,
    /// An output pattern with `#`s, or a folder (frames go to `FOLDER/frame_####.png`).
    pub out: Option<String>,
    /// Size, samples, preview and AOVs over the scene's settings.
    pub overrides: Overrides,
    pub threads: Option<usize>,
    /// Default: from the output pattern's extension.
    pub formats: Option<Formats>,
    pub skip_existing: bool,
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
            overrides: Overrides::default(),
            threads: None,
            formats: None,
            skip_existing: false,
            stats: false,
            progress: false,
            movie: None,
            sheet: None,
        }
    }
}

/// Loads the plan's scene.
/// What the loader noted about the scene (a symplectic cloth's substeps) goes to stderr.
pub fn load_scene(source: &SceneSource) -> Result<Scene, SceneError> {
    let scene = match source {
        SceneSource::File(p) => Scene::load(p),
        SceneSource::BuiltIn => Scene::from_text(DEFAULT_SCENE, Path::new(DEFAULT_SCENE_NAME)),
        SceneSource::Text { text, name } => Scene::from_text(text, name),
    }?;
    for note in scene.notes() {
        eprintln!("note: {note}");
    }
    Ok(scene)
}

/// `--stats`' breakdown of the load and the trace: the scene's load, of which its meshes' files
/// (read and parse) and builds (BVH), and the rays' time over every frame.
fn load_line(job: &job::Job, trace: std::time::Duration) -> String {
    let mut seen = std::collections::HashSet::new();
    let (mut read, mut build) = (std::time::Duration::ZERO, std::time::Duration::ZERO);
    let (mut meshes, mut triangles, mut bytes) = (0, 0, 0);
    for shape in job.scene.shapes() {
        if let Shape::Mesh(m) = shape
            && seen.insert(std::sync::Arc::as_ptr(m))
        {
            let t = m.timings();
            read += t.read;
            build += t.build;
            meshes += 1;
            triangles += m.triangle_count();
            bytes += m.memory_bytes();
        }
    }
    let secs = |d: std::time::Duration| d.as_secs_f64();
    let meshes = if meshes == 0 {
        String::new()
    } else {
        format!(
            " (meshes: read and parse {:.3} s, BVH {:.3} s; {triangles} triangles in {meshes} \
             mesh{}, {:.1} MiB)",
            secs(read),
            secs(build),
            if meshes == 1 { "" } else { "es" },
            bytes as f64 / (1 << 20) as f64
        )
    };
    format!(
        "stats: load {:.3} s{meshes}, trace {:.3} s",
        secs(job.load_time),
        secs(trace)
    )
}

/// Renders the plan's frames; reports each frame (or a progress bar) and a summary to `out`.
pub fn render(plan: &RenderPlan, out: &mut dyn Write, cancel: &AtomicBool) -> Result<(), CliError> {
    let job = job::Job::new(plan)?;
    let pool = thread_pool(plan.threads)?;
    let bar = (plan.progress && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(job.frames.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} frames, eta {eta} {msg}",
            )
            .expect("a valid template"),
        );
        bar
    });
    let start = std::time::Instant::now();
    let mut report = |line: String| -> Result<(), CliError> {
        match &bar {
            Some(b) => b.println(line),
            None => writeln!(out, "{line}")?,
        }
        Ok(())
    };
    let mut progress = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let summary = frames::render_frames(
        &job,
        &pool,
        plan.skip_existing,
        plan.stats,
        cancel,
        &mut report,
        &mut progress,
    )?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let s = &job.settings;
    writeln!(
        out,
        "{} frames rendered, {} skipped, {} failed, in {:.2} s ({}x{}, {} spp, {} threads)",
        summary.rendered,
        summary.skipped,
        summary.failed.len(),
        start.elapsed().as_secs_f64(),
        s.width,
        s.height,
        s.samples,
        pool.current_num_threads()
    )?;
    if plan.stats {
        writeln!(out, "{}", load_line(&job, summary.trace))?;
    }
    if plan.stats && !summary.times.is_empty() {
        let mut times = summary.times.clone();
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
            summary.rays as f64 / summary.trace.as_secs_f64().max(1e-9) / 1e6,
        )?;
    }
    if !summary.failed.is_empty() {
        let list: Vec<String> = summary
            .failed
            .iter()
            .map(|(f, why)| format!("frame {f}: {why}"))
            .collect();
        let assembled: String = job
            .movie
            .iter()
            .map(|(_, p)| p)
            .chain(job.sheet.iter())
            .map(|m| format!("\n{} was not written", m.display()))
            .collect();
        return Err(CliError::Failed(format!(
            "{} of {} frames failed:\n  {}{assembled}",
            summary.failed.len(),
            job.frames.len(),
            list.join("\n  ")
        )));
    }
    if cancel.load(Ordering::Relaxed) {
        return Err(CliError::Interrupted);
    }
    assemble::assemble(&job, out)
}
