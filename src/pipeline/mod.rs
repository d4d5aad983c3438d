//! The pipeline: one frame, one way, for every command. A frame of a scene is evaluated
//! ([`Scene::at_aspect`], [`Scene::shapes_at`], [`Scene::captions_at`]), rendered
//! ([`render_cancellable`]), checked for non-finite pixels, captioned
//! ([`burn_captions`]), given its provenance ([`provenance::frame_metadata`]) and written
//! ([`write_frame`]: PNG, EXR with the AOV layers, AOV pictures beside the PNG). `render`,
//! `golden check` and `bless`, `check` and `turntable` all go through these functions, so the
//! golden checker proves exactly what users get.
//!
//! The settings of a frame are the scene's `[render]` table ([`Scene::render_settings`]) with
//! [`Overrides`] applied (a command's flags, a golden test's size and samples), validated once
//! by [`RenderSettings::validate`].
//!
//! Layer 4 (ARCHITECTURE.md): it imports `scene/`, `output/` and what lies below them, and is
//! imported by `golden/` and the commands.

pub mod provenance;

use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use thiserror::Error;

use crate::geometry::shape::Shape;
use crate::output::caption::{Caption, burn_captions};
use crate::output::image::{
    ExrOptions, ExrPrecision, ImageError, Metadata, PngOptions, write_exr_with_metadata,
    write_png_with_metadata,
};
use crate::output::sequence::OutputPattern;
use crate::render::film::Film;
use crate::render::frame::{Aovs, Frame, RenderError, RenderSettings, SettingsField};
use crate::render::renderer::{RenderStats, render_cancellable};
use crate::scene::{Scene, SceneError};

/// Changes to a scene's own render settings, from a command's flags or a golden test.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// `WIDTHxHEIGHT` instead of the scene's resolution.
    pub resolution: Option<(u32, u32)>,
    /// Samples per pixel instead of the scene's.
    pub samples: Option<u32>,
    /// A quarter of the resolution on each side (at least 1 pixel), one sample per pixel:
    /// applied after `resolution` and `samples`.
    pub preview: bool,
    /// Debug layers to render besides the colour (added to the scene's, which has none).
    pub aovs: Aovs,
    /// The shutter (a fraction of the frame interval, motion blur) instead of the scene's.
    pub shutter: Option<f32>,
}

impl Overrides {
    /// `base` (a scene's settings) with the overrides applied, validated.
    ///
    /// # Errors
    ///
    /// The [`RenderError`] of [`RenderSettings::validate`]; [`RenderError::field`] says which
    /// setting, so the caller can name its flag ([`flag_of`]).
    pub fn apply(&self, base: RenderSettings) -> Result<RenderSettings, RenderError> {
        let (mut width, mut height) = self.resolution.unwrap_or((base.width, base.height));
        let mut samples = self.samples.unwrap_or(base.samples);
        if self.preview {
            width = (width / 4).max(1);
            height = (height / 4).max(1);
            samples = 1;
        }
        let settings = RenderSettings {
            width,
            height,
            samples,
            aovs: base.aovs.union(self.aovs),
            shutter: self.shutter.unwrap_or(base.shutter),
            ..base
        };
        settings.validate()?;
        Ok(settings)
    }
}

/// The command-line flag that sets `field`, for error messages (`None`: no flag sets it, the
/// value is the scene's).
pub fn flag_of(field: SettingsField) -> Option<&'static str> {
    match field {
        SettingsField::Resolution => Some("--resolution"),
        SettingsField::Samples => Some("--samples"),
        SettingsField::Shutter => Some("--shutter"),
        SettingsField::MaxDepth | SettingsField::Filter | SettingsField::AmbientOcclusion => None,
    }
}

/// One frame evaluated: the world, its shapes (the Julia sets rebuilt for this frame) and its
/// captions, for a picture of the settings' size.
pub struct Evaluated<'s> {
    pub world: Frame,
    pub shapes: Cow<'s, [Shape]>,
    pub captions: Vec<Caption>,
}

/// Evaluates frame `frame` of `scene` for a picture of `settings`' size (its aspect ratio frames
/// the camera, its height sets the Julia sets' surface distance) and shutter (the motions of
/// what moves while it is open).
///
/// # Errors
///
/// [`SceneError::Evaluate`] when a value cannot be evaluated at this frame.
pub fn evaluate<'s>(
    scene: &'s Scene,
    frame: u64,
    settings: &RenderSettings,
) -> Result<Evaluated<'s>, SceneError> {
    let aspect = settings.width as f32 / settings.height as f32;
    let world = scene.at_shutter(frame, aspect, settings.shutter)?;
    let shapes = scene.shapes_at(frame, &world.camera, settings.height)?;
    let captions = scene.captions_at(frame, &world.camera)?;
    Ok(Evaluated {
        world,
        shapes,
        captions,
    })
}

/// Evaluates every frame of `frames` (no pixels: milliseconds), so that a value that fails at
/// frame 90 stops a command before the first frame is rendered.
///
/// # Errors
///
/// The first frame's [`SceneError`], in order.
pub fn evaluate_all(
    scene: &Scene,
    frames: &[u64],
    settings: &RenderSettings,
) -> Result<(), SceneError> {
    for &frame in frames {
        evaluate(scene, frame, settings)?;
    }
    Ok(())
}

/// A rendered frame, captioned, with the metadata its files carry.
#[derive(Debug, Clone)]
pub struct RenderedFrame {
    pub frame: u64,
    pub film: Film,
    pub stats: RenderStats,
    /// The settings it was rendered with (`frame` set).
    pub settings: RenderSettings,
    pub metadata: Metadata,
    /// The PNG exposure in stops (the scene's).
    pub exposure: f32,
}

/// Why a frame was not rendered.
#[derive(Debug, Error)]
pub enum FrameError {
    /// A value of the scene cannot be evaluated at this frame: the scene is bad.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The cancel flag was set: nothing of the frame is kept.
    #[error("the render was interrupted")]
    Interrupted,
    /// The frame is bad (a non-finite pixel, a caption that cannot be drawn, an invalid frame):
    /// the others may still render.
    #[error("frame {frame}: {why}")]
    Failed { frame: u64, why: String },
}

/// Renders frame `frame` of `scene` with `settings` (whose `frame` is replaced by `frame`) on
/// the current rayon pool: evaluate, render, refuse non-finite pixels, burn the captions, and
/// make the metadata naming the scene as `scene_name`. The pixels depend only on the scene, the
/// frame and the settings.
///
/// # Errors
///
/// [`FrameError::Scene`] for a value that cannot be evaluated, [`FrameError::Interrupted`] when
/// `cancel` is set before the last row starts or after the render, [`FrameError::Failed`] for a
/// frame that cannot be rendered or captioned.
pub fn render_frame(
    scene: &Scene,
    scene_name: &str,
    frame: u64,
    settings: &RenderSettings,
    cancel: &AtomicBool,
) -> Result<RenderedFrame, FrameError> {
    let failed = |why: String| FrameError::Failed { frame, why };
    let settings = RenderSettings {
        frame: frame as i64,
        ..*settings
    };
    let evaluated = evaluate(scene, frame, &settings)?;
    let (mut film, stats) =
        match render_cancellable(&evaluated.shapes, &evaluated.world, &settings, cancel) {
            Ok(r) => r,
            Err(RenderError::Cancelled) => return Err(FrameError::Interrupted),
            Err(e) => return Err(failed(e.to_string())),
        };
    if cancel.load(Ordering::Relaxed) {
        return Err(FrameError::Interrupted);
    }
    if let Some((x, y)) = film.first_non_finite() {
        return Err(failed(format!(
            "a non-finite pixel at ({x}, {y}): a renderer bug"
        )));
    }
    let exposure = scene.settings().exposure;
    burn_captions(&mut film, &evaluated.captions, exposure)
        .map_err(|e| failed(format!("a caption cannot be drawn: {e}")))?;
    let metadata = provenance::frame_metadata(scene, scene_name, frame, &settings)
        .map_err(|e| failed(format!("frame metadata: {e}")))?;
    Ok(RenderedFrame {
        frame,
        film,
        stats,
        settings,
        metadata,
        exposure,
    })
}

/// Which files a frame gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Formats {
    pub png: bool,
    pub exr: bool,
}

/// One frame's files: the PNG and the EXR (each when asked for) and, beside the PNG, a picture
/// of each AOV layer (`frame_0001.normal.png`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameFiles {
    pub png: Option<PathBuf>,
    pub exr: Option<PathBuf>,
    /// `(layer name, path)` of the AOV pictures.
    pub aov_pictures: Vec<(&'static str, PathBuf)>,
}

impl FrameFiles {
    /// The files of frame `frame` under `pattern`, in `formats`, with pictures of `aovs` beside
    /// the PNG.
    pub fn new(pattern: &OutputPattern, frame: u64, formats: Formats, aovs: &Aovs) -> Self {
        let png = formats
            .png
            .then(|| pattern.path_with_extension(frame, "png"));
        let aov_pictures = match &png {
            Some(p) => aovs
                .iter()
                .map(|a| (a.name(), p.with_extension(format!("{}.png", a.name()))))
                .collect(),
            None => Vec::new(),
        };
        FrameFiles {
            png,
            exr: formats
                .exr
                .then(|| pattern.path_with_extension(frame, "exr")),
            aov_pictures,
        }
    }

    /// Only a PNG at `path`.
    pub fn png(path: &Path) -> Self {
        FrameFiles {
            png: Some(path.to_owned()),
            exr: None,
            aov_pictures: Vec::new(),
        }
    }

    /// Every file, the PNG first.
    pub fn paths(&self) -> impl Iterator<Item = &PathBuf> {
        self.png
            .iter()
            .chain(self.exr.iter())
            .chain(self.aov_pictures.iter().map(|(_, p)| p))
    }
}

/// Writes `frame`'s files, each atomically, with its metadata: the PNG (sRGB at the scene's
/// exposure, alpha when the background is transparent), the EXR (half floats, the AOV layers
/// included) and the AOV pictures. Returns the paths written, in [`FrameFiles::paths`] order.
/// The destination folders must exist.
///
/// # Errors
///
/// The first [`ImageError`]; files written before it stay (each is complete).
pub fn write_frame(frame: &RenderedFrame, files: &FrameFiles) -> Result<Vec<PathBuf>, ImageError> {
    let mut written = Vec::new();
    let png_options = PngOptions {
        exposure: frame.exposure,
        alpha: frame.settings.transparent_background,
        ..PngOptions::default()
    };
    if let Some(p) = &files.png {
        write_png_with_metadata(&frame.film, p, &png_options, &frame.metadata)?;
        written.push(p.clone());
    }
    if let Some(p) = &files.exr {
        let options = ExrOptions {
            precision: ExrPrecision::Half,
            layers: true,
        };
        write_exr_with_metadata(&frame.film, p, &options, &frame.metadata)?;
        written.push(p.clone());
    }
    for (name, p) in &files.aov_pictures {
        if let Some(picture) = crate::output::aov::aov_picture(&frame.film, name) {
            write_png_with_metadata(&picture, p, &PngOptions::default(), &frame.metadata)?;
            written.push(p.clone());
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests;
