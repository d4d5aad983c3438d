//! The golden manifest (`golden/manifest.toml`): which scenes are golden tests, which frames,
//! at what size and samples, and with which thresholds. Goldens live beside the manifest, at
//! `<test>/frame_####.png`.
//!
//! ```toml
//! [defaults]                 # every field optional; these are the defaults
//! resolution = [320, 180]    # at most 320x180: goldens are small
//! samples = 4
//! fail = 0.004               # per channel, about one 8-bit code
//! failpercent = 0.0          # percent of pixels allowed over `fail`
//! hardfail = inf             # no pixel may differ by more
//! warn = 0.004
//! warnpercent = 0.0
//!
//! [[test]]
//! name = "lecture"
//! scene = "../scenes/lecture.toml"   # relative to the manifest
//! frames = "0,30"                    # a --frames list within the scene's range
//! samples = 2                        # any default may be overridden per test
//! failpercent = 0.1
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{GoldenError, Thresholds};
use crate::output::sequence::{OutputPattern, parse_frames};
use crate::render::frame::RenderSettings;
use crate::scene::Scene;
use crate::scene::diagnostic::{Diagnostic, improve_serde_message};

/// The largest golden image, per side.
pub const MAX_GOLDEN_SIZE: [u32; 2] = [320, 180];

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SettingsFile {
    resolution: Option<[u32; 2]>,
    samples: Option<u32>,
    fail: Option<f32>,
    failpercent: Option<f32>,
    hardfail: Option<f32>,
    warn: Option<f32>,
    warnpercent: Option<f32>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct TestFile {
    name: String,
    scene: String,
    frames: String,
    resolution: Option<[u32; 2]>,
    samples: Option<u32>,
    fail: Option<f32>,
    failpercent: Option<f32>,
    hardfail: Option<f32>,
    warn: Option<f32>,
    warnpercent: Option<f32>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestFile {
    #[serde(default)]
    defaults: SettingsFile,
    #[serde(default, rename = "test")]
    tests: Vec<TestFile>,
}

/// One golden test: a scene, its frames, how to render and compare them.
#[derive(Debug, Clone)]
pub struct GoldenTest {
    pub name: String,
    /// The scene file (resolved against the manifest's folder).
    pub scene: PathBuf,
    pub frames: Vec<u64>,
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub thresholds: Thresholds,
    /// `<manifest folder>/<name>/frame_####.png`.
    pub golden: OutputPattern,
}

/// A parsed manifest.
#[derive(Debug, Clone)]
pub struct Manifest {
    pub path: PathBuf,
    pub tests: Vec<GoldenTest>,
}

impl GoldenTest {
    /// The golden file of `frame`.
    pub fn golden_path(&self, frame: u64) -> PathBuf {
        self.golden.path(frame)
    }
}

impl Manifest {
    /// Reads and checks the manifest at `path`: names unique and usable as folder names, scenes
    /// that load, frames within their scene's range, sizes within [`MAX_GOLDEN_SIZE`].
    pub fn load(path: &Path) -> Result<Manifest, GoldenError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            GoldenError::Usage(format!("cannot read the manifest {}: {e}", path.display()))
        })?;
        let bad = |span: Option<std::ops::Range<usize>>, message: String| {
            GoldenError::Usage(Diagnostic::new(path, &text, span, message).to_string())
        };
        let file: ManifestFile =
            toml::from_str(&text).map_err(|e| bad(e.span(), improve_serde_message(e.message())))?;
        let folder = path.parent().unwrap_or(Path::new(""));
        let d = &file.defaults;
        let mut tests = Vec::new();
        for t in &file.tests {
            let s = t;
            let here = |msg: String| {
                let span = text
                    .find(&format!("\"{}\"", t.name))
                    .map(|i| i..i + t.name.len() + 2);
                bad(span, format!("golden test \"{}\": {msg}", t.name))
            };
            if t.name.is_empty()
                || !t
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                return Err(here(
                    "a test's name is its folder: use letters, digits, - and _".into(),
                ));
            }
            if tests.iter().any(|o: &GoldenTest| o.name == t.name) {
                return Err(here("two tests have this name".into()));
            }
            let scene_path = folder.join(&t.scene);
            let scene = Scene::load(&scene_path).map_err(|e| here(e.to_string()))?;
            let frames = parse_frames(&t.frames, scene.settings().frames)
                .map_err(|e| here(format!("frames: {e}")))?;
            let [width, height] = s.resolution.or(d.resolution).unwrap_or(MAX_GOLDEN_SIZE);
            if width == 0
                || height == 0
                || width > MAX_GOLDEN_SIZE[0]
                || height > MAX_GOLDEN_SIZE[1]
            {
                return Err(here(format!(
                    "the resolution {width}x{height} is beyond the golden limit of {}x{} (goldens are small)",
                    MAX_GOLDEN_SIZE[0], MAX_GOLDEN_SIZE[1]
                )));
            }
            let defaults = RenderSettings::default();
            let samples = s.samples.or(d.samples).unwrap_or(defaults.samples);
            // The one validation of render settings (the size is within it already).
            RenderSettings {
                width,
                height,
                samples,
                ..defaults
            }
            .validate()
            .map_err(|e| here(e.to_string()))?;
            let base = Thresholds::default();
            let thresholds = Thresholds {
                fail: s.fail.or(d.fail).unwrap_or(base.fail),
                fail_percent: s.failpercent.or(d.failpercent).unwrap_or(base.fail_percent),
                hard_fail: s.hardfail.or(d.hardfail).unwrap_or(base.hard_fail),
                warn: s.warn.or(d.warn).unwrap_or(base.warn),
                warn_percent: s.warnpercent.or(d.warnpercent).unwrap_or(base.warn_percent),
            };
            thresholds.validate().map_err(|e| here(e.to_string()))?;
            let golden = folder.join(&t.name).join("frame_####.png");
            tests.push(GoldenTest {
                name: t.name.clone(),
                scene: scene_path,
                frames,
                width,
                height,
                samples,
                thresholds,
                golden: OutputPattern::parse(&golden.to_string_lossy())
                    .map_err(|e| here(e.to_string()))?,
            });
        }
        if tests.is_empty() {
            return Err(bad(None, "the manifest lists no [[test]]".into()));
        }
        Ok(Manifest {
            path: path.to_path_buf(),
            tests,
        })
    }
}
