//! A render job: a [`RenderPlan`] checked against its scene before any pixel is rendered. The
//! frame list (the scene's range, narrowed by `--frames`, then by `--shard`), the output
//! pattern and formats, the settings (the scene's with the flags' [`Overrides`]), the movie and
//! the sheet (their extension, rate and size, PNG frames, no shard), every frame evaluated,
//! and the output folders created: whatever is wrong with the plan fails here, in
//! milliseconds, with the flag or the place in the file named.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::{RenderPlan, SceneSource, load_scene};
use crate::cli::CliError;
use crate::output::movie::{MovieError, MovieKind, movie_kind};
use crate::output::sequence::{OutputPattern, parse_frames};
use crate::output::sheet::{SheetLayout, SheetOptions, extension};
use crate::pipeline::{Formats, FrameFiles, evaluate_all, flag_of};
use crate::render::frame::RenderSettings;
use crate::scene::Scene;

/// The scene shipped inside the binary: what `inbetween render` renders without a scene file.
pub const DEFAULT_SCENE: &str = include_str!("../../../scenes/lecture.toml");
/// The name the built-in scene goes by in messages and metadata.
pub const DEFAULT_SCENE_NAME: &str = "scenes/lecture.toml";

/// A validated render job.
pub struct Job {
    pub scene: Scene,
    /// The scene as the user named it (in messages and metadata).
    pub scene_name: String,
    /// The frames to render, in order.
    pub frames: Vec<u64>,
    pub pattern: OutputPattern,
    pub formats: Formats,
    /// Every frame's settings but its number.
    pub settings: RenderSettings,
    pub movie: Option<(MovieKind, PathBuf)>,
    pub sheet: Option<PathBuf>,
    /// Wall time of loading the scene (its mesh files and their BVHs included).
    pub load_time: Duration,
}

impl Job {
    /// Checks `plan` (module docs) and evaluates every frame.
    ///
    /// # Errors
    ///
    /// [`CliError::Usage`] naming the flag, [`CliError::Scene`] for a bad scene or a frame that
    /// cannot be evaluated, [`CliError::Failed`] when an output folder cannot be made.
    pub fn new(plan: &RenderPlan) -> Result<Job, CliError> {
        let load_start = Instant::now();
        let scene = load_scene(&plan.scene)?;
        let load_time = load_start.elapsed();
        let s = scene.settings();
        let mut frames = match &plan.frames {
            Some(spec) => parse_frames(spec, s.frames)
                .map_err(|e| CliError::Usage(format!("--frames: {e}")))?,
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
        let pattern = OutputPattern::parse(&pattern_text)
            .map_err(|e| CliError::Usage(format!("--out: {e}")))?;
        let formats = plan.formats.unwrap_or_else(|| {
            let exr = Path::new(&pattern_text)
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
            Formats { png: !exr, exr }
        });
        let movie_usage = |e: MovieError| CliError::Usage(format!("--movie: {e}"));
        let movie = match &plan.movie {
            Some(path) => Some((movie_kind(path).map_err(movie_usage)?, path.clone())),
            None => None,
        };
        check_assembled(plan, formats)?;
        let settings = plan
            .overrides
            .apply(scene.render_settings(0))
            .map_err(|e| {
                let flag = e
                    .field()
                    .and_then(flag_of)
                    .unwrap_or("the scene's [render]");
                CliError::Usage(format!("{flag}: {e}"))
            })?;
        let (width, height) = (settings.width, settings.height);
        if plan.sheet.is_some() {
            SheetLayout::new(frames.len(), (width, height), &SheetOptions::default())
                .map_err(|e| CliError::Usage(format!("--sheet: {e}")))?;
        }
        if let Some((kind, path)) = &movie {
            kind.check(movie_fps(&frames, s.fps), width, height, path)
                .map_err(movie_usage)?;
        }
        evaluate_all(&scene, &frames, &settings)?;
        let scene_name = match &plan.scene {
            SceneSource::File(p) => p.display().to_string(),
            SceneSource::BuiltIn => DEFAULT_SCENE_NAME.to_owned(),
            SceneSource::Text { name, .. } => name.display().to_string(),
        };
        let job = Job {
            scene,
            scene_name,
            frames,
            pattern,
            formats,
            settings,
            movie,
            sheet: plan.sheet.clone(),
            load_time,
        };
        job.create_folders()?;
        Ok(job)
    }

    /// The files of `frame`.
    pub fn files(&self, frame: u64) -> FrameFiles {
        FrameFiles::new(&self.pattern, frame, self.formats, &self.settings.aovs)
    }

    /// The PNG of every frame, in order: what movies and sheets are made of.
    pub fn pngs(&self) -> Vec<PathBuf> {
        self.frames
            .iter()
            .filter_map(|&frame| self.files(frame).png)
            .collect()
    }

    /// The rate at which the movie keeps the scene's time ([`movie_fps`]).
    pub fn movie_fps(&self) -> f64 {
        movie_fps(&self.frames, self.scene.settings().fps)
    }

    /// The folders of the first frame's files, the movie and the sheet, so that an unwritable
    /// path fails before any work.
    fn create_folders(&self) -> Result<(), CliError> {
        let Some(&first) = self.frames.first() else {
            return Ok(());
        };
        let files = self.files(first);
        let assembled = self.movie.iter().map(|(_, p)| p).chain(self.sheet.iter());
        for p in files.paths().chain(assembled) {
            if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| {
                    CliError::Failed(format!(
                        "cannot create the output folder {}: {e}",
                        dir.display()
                    ))
                })?;
            }
        }
        Ok(())
    }
}

/// Movies and sheets are made of the whole sequence's PNG frames: no shard, PNG written, and a
/// sheet is a `.png`.
fn check_assembled(plan: &RenderPlan, formats: Formats) -> Result<(), CliError> {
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
    if let Some(sheet) = &plan.sheet
        && extension(sheet) != "png"
    {
        return Err(CliError::Usage(format!(
            "--sheet {}: a contact sheet is written as .png",
            sheet.display()
        )));
    }
    Ok(())
}

/// The rate at which a movie of `frames` keeps the scene's time: the scene's fps for every
/// frame, less for a list with gaps (`--frames 0-95:2` plays at half the rate, so the movie
/// lasts as long as the sequence).
pub fn movie_fps(frames: &[u64], fps: f64) -> f64 {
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
