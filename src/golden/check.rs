//! `golden check` and `golden bless`: render each manifest test's frames and compare them with
//! their goldens, or write the goldens.
//!
//! A check renders every frame to `<work>/<test>/frame_####.new.png` (with its provenance, like
//! any frame of `render`), compares it with `<golden folder>/<test>/frame_####.png` value by
//! value ([`compare_images`]), and for frames that do not pass also writes the golden's copy
//! and a difference picture beside it, for the report. A missing golden fails, with the command
//! that blesses it. A golden whose recorded scene hash or settings differ from the scene's now
//! passes or fails on its pixels alone, with a warning that the scene changed since blessing.
//!
//! Blessing renders the same frames the same way and writes them as goldens, atomically; by
//! default only frames that are missing or fail, all with `force`; never when the environment
//! variable `CI` is set (a CI job must not rewrite the goldens it checks).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use super::manifest::{GoldenTest, Manifest};
use super::{
    Comparison, GoldenError, Image, Verdict, compare_images, diff_image, load_image, write_diff_png,
};
use crate::output::image::read_png_metadata;
use crate::pipeline::provenance::{SCENE_HASH_KEY, SETTINGS_KEY, settings_line};
use crate::pipeline::{self, FrameError, FrameFiles, Overrides, RenderedFrame, render_frame};
use crate::render::frame::RenderSettings;
use crate::scene::Scene;

/// What became of one frame.
#[derive(Debug, Clone)]
pub enum FrameOutcome {
    Compared(Comparison),
    /// No golden file: bless it.
    MissingGolden,
    /// The frame could not be rendered, written or read.
    Error(String),
}

/// One frame of a test.
#[derive(Debug, Clone)]
pub struct FrameResult {
    pub frame: u64,
    pub golden: PathBuf,
    /// The new render, when it was written.
    pub new: Option<PathBuf>,
    /// The golden's copy and the difference, beside the new render, for frames that did not
    /// pass.
    pub golden_copy: Option<PathBuf>,
    pub diff: Option<PathBuf>,
    pub outcome: FrameOutcome,
    /// Why the golden's provenance differs from the scene now (scene hash, settings).
    pub stale: Option<String>,
}

impl FrameResult {
    pub fn verdict(&self) -> Verdict {
        match &self.outcome {
            FrameOutcome::Compared(c) => c.verdict,
            FrameOutcome::MissingGolden | FrameOutcome::Error(_) => Verdict::Failure,
        }
    }

    /// One line: the verdict and what decided it.
    pub fn summary(&self) -> String {
        match &self.outcome {
            FrameOutcome::MissingGolden => format!(
                "FAILURE: no golden {} (bless it with `inbetween golden bless`)",
                self.golden.display()
            ),
            FrameOutcome::Error(e) => format!("FAILURE: {e}"),
            FrameOutcome::Compared(c) => {
                let mut s = format!(
                    "{}: max error {}{}, {} pixels over fail ({}), PSNR {}",
                    c.verdict,
                    c.max_error,
                    match c.max_at {
                        Some((x, y, ch)) => format!(
                            " at pixel ({x}, {y}) channel {} (golden {}, new {})",
                            super::channel_name(ch),
                            c.golden_value,
                            c.actual_value
                        ),
                        None => String::new(),
                    },
                    c.fail_pixels,
                    super::compare::format_percent(c.fail_percent()),
                    if c.psnr.is_infinite() {
                        "inf".to_owned()
                    } else {
                        format!("{:.2} dB", c.psnr)
                    }
                );
                if let Some(r) = &c.reason {
                    s.push_str(&format!("; {r}"));
                }
                s
            }
        }
    }
}

/// One test.
#[derive(Debug, Clone)]
pub struct TestResult {
    pub name: String,
    pub scene: PathBuf,
    pub frames: Vec<FrameResult>,
    pub elapsed: Duration,
    /// The test's `fail` threshold (for the report's plot).
    pub fail: f32,
}

impl TestResult {
    pub fn verdict(&self) -> Verdict {
        self.frames
            .iter()
            .map(FrameResult::verdict)
            .max()
            .unwrap_or(Verdict::Pass)
    }
}

/// A whole check.
#[derive(Debug, Clone)]
pub struct CheckResult {
    pub manifest: PathBuf,
    pub tests: Vec<TestResult>,
    pub elapsed: Duration,
}

impl CheckResult {
    pub fn verdict(&self) -> Verdict {
        self.tests
            .iter()
            .map(TestResult::verdict)
            .max()
            .unwrap_or(Verdict::Pass)
    }
}

/// The tests named in `only` (all when empty); an unknown name is an error.
pub fn select<'m>(
    manifest: &'m Manifest,
    only: &[String],
) -> Result<Vec<&'m GoldenTest>, GoldenError> {
    for name in only {
        if !manifest.tests.iter().any(|t| &t.name == name) {
            let names: Vec<&str> = manifest.tests.iter().map(|t| t.name.as_str()).collect();
            return Err(GoldenError::Usage(format!(
                "the manifest {} has no test \"{name}\" (its tests: {})",
                manifest.path.display(),
                names.join(", ")
            )));
        }
    }
    Ok(manifest
        .tests
        .iter()
        .filter(|t| only.is_empty() || only.contains(&t.name))
        .collect())
}

/// The settings frame `frame` of `test` renders with: the scene's, at the test's size and
/// samples ([`Overrides`], as `render --resolution --samples` would apply them).
pub fn test_settings(test: &GoldenTest, scene: &Scene) -> Result<RenderSettings, String> {
    Overrides {
        resolution: Some((test.width, test.height)),
        samples: Some(test.samples),
        ..Overrides::default()
    }
    .apply(scene.render_settings(0))
    .map_err(|e| e.to_string())
}

/// Renders frame `frame` of `test`'s scene as the golden test does, through the one pipeline
/// that `render` uses ([`render_frame`]), on the current rayon pool.
pub fn render_test_frame(
    test: &GoldenTest,
    scene: &Scene,
    frame: u64,
) -> Result<RenderedFrame, String> {
    let settings = test_settings(test, scene)?;
    render_frame(
        scene,
        &test.scene.display().to_string(),
        frame,
        &settings,
        &AtomicBool::new(false),
    )
    .map_err(|e| match e {
        FrameError::Failed { why, .. } => why,
        e => e.to_string(),
    })
}

/// Writes `rendered` as the PNG at `path` (as `render` writes it), creating its folder.
fn write_frame(rendered: &RenderedFrame, path: &Path) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    pipeline::write_frame(rendered, &FrameFiles::png(path))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Why a golden's recorded provenance differs from what the scene would record now.
fn staleness(golden: &Path, scene: &Scene, settings: &RenderSettings) -> Option<String> {
    let meta = read_png_metadata(golden).ok()?;
    let mut why = Vec::new();
    if meta
        .get(SCENE_HASH_KEY)
        .is_some_and(|h| h != scene.hash_hex())
    {
        why.push("the scene file changed since this golden was blessed".to_owned());
    }
    let now = settings_line(settings, scene.settings().exposure);
    if let Some(then) = meta.get(SETTINGS_KEY)
        && then != now
    {
        why.push(format!(
            "the settings changed since blessing ({then} then, {now} now)"
        ));
    }
    (!why.is_empty()).then(|| why.join("; "))
}

/// Checks the tests of `manifest` named in `only` (all when empty), writing new renders and
/// differences under `work`. `progress` is told each frame's result as it comes.
pub fn check(
    manifest: &Manifest,
    only: &[String],
    work: &Path,
    progress: &mut dyn FnMut(&GoldenTest, &FrameResult),
) -> Result<CheckResult, GoldenError> {
    let start = Instant::now();
    let mut tests = Vec::new();
    for test in select(manifest, only)? {
        let t0 = Instant::now();
        let scene = Scene::load(&test.scene).map_err(|e| GoldenError::Usage(e.to_string()))?;
        let mut frames = Vec::new();
        for &frame in &test.frames {
            let golden = test.golden_path(frame);
            let dir = work.join(&test.name);
            let stem = format!("frame_{frame:04}");
            let mut result = FrameResult {
                frame,
                golden: golden.clone(),
                new: None,
                golden_copy: None,
                diff: None,
                outcome: FrameOutcome::MissingGolden,
                stale: None,
            };
            match render_test_frame(test, &scene, frame) {
                Err(e) => result.outcome = FrameOutcome::Error(e),
                Ok(rendered) => {
                    let new = dir.join(format!("{stem}.new.png"));
                    match write_frame(&rendered, &new) {
                        Err(e) => result.outcome = FrameOutcome::Error(e),
                        Ok(()) => {
                            result.new = Some(new.clone());
                            if golden.is_file() {
                                result.stale = staleness(&golden, &scene, &rendered.settings);
                                result.outcome =
                                    compare_files(&golden, &new, test, &dir, &stem, &mut result);
                            }
                        }
                    }
                }
            }
            progress(test, &result);
            frames.push(result);
        }
        tests.push(TestResult {
            name: test.name.clone(),
            scene: test.scene.clone(),
            frames,
            elapsed: t0.elapsed(),
            fail: test.thresholds.fail,
        });
    }
    Ok(CheckResult {
        manifest: manifest.path.clone(),
        tests,
        elapsed: start.elapsed(),
    })
}

fn compare_files(
    golden: &Path,
    new: &Path,
    test: &GoldenTest,
    dir: &Path,
    stem: &str,
    result: &mut FrameResult,
) -> FrameOutcome {
    let (g, n): (Image, Image) = match (load_image(golden), load_image(new)) {
        (Ok(g), Ok(n)) => (g, n),
        (Err(e), _) | (_, Err(e)) => return FrameOutcome::Error(e.to_string()),
    };
    let c = compare_images(&g, &n, &test.thresholds);
    if c.verdict != Verdict::Pass {
        let copy = dir.join(format!("{stem}.golden.png"));
        if std::fs::copy(golden, &copy).is_ok() {
            result.golden_copy = Some(copy);
        }
        if let Ok(d) = diff_image(&g, &n, 16.0, true, test.thresholds.fail) {
            let path = dir.join(format!("{stem}.diff.png"));
            if write_diff_png(&d, &path).is_ok() {
                result.diff = Some(path);
            }
        }
    }
    FrameOutcome::Compared(c)
}

/// What blessing did to one frame.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Blessed {
    Written(PathBuf),
    /// The golden exists and passes: left alone (without `force`).
    Kept(PathBuf),
}

/// Blesses the frames of the tests named in `only` (all when empty), restricted to `frames`
/// (a `--frames` list) when given: renders them and writes the goldens that are missing or
/// fail (all of them with `force`). Refused when the environment variable `CI` is set.
pub fn bless(
    manifest: &Manifest,
    only: &[String],
    frames: Option<&str>,
    force: bool,
    progress: &mut dyn FnMut(&GoldenTest, u64, &Blessed),
) -> Result<Vec<Blessed>, GoldenError> {
    if std::env::var_os("CI").is_some() {
        return Err(GoldenError::Usage(
            "refusing to bless goldens with CI set: a CI job must not rewrite the goldens it checks; bless on a workstation and commit the files".into(),
        ));
    }
    let mut done = Vec::new();
    for test in select(manifest, only)? {
        let scene = Scene::load(&test.scene).map_err(|e| GoldenError::Usage(e.to_string()))?;
        let wanted: Vec<u64> = match frames {
            Some(spec) => {
                let list = crate::output::sequence::parse_frames(spec, scene.settings().frames)
                    .map_err(|e| GoldenError::Usage(format!("--frames: {e}")))?;
                test.frames
                    .iter()
                    .copied()
                    .filter(|f| list.contains(f))
                    .collect()
            }
            None => test.frames.clone(),
        };
        for frame in wanted {
            let golden = test.golden_path(frame);
            let rendered = render_test_frame(test, &scene, frame).map_err(GoldenError::Usage)?;
            if !force && golden.is_file() {
                // Keep a golden that still passes.
                let tmp = golden.with_extension("bless-check.png");
                write_frame(&rendered, &tmp).map_err(GoldenError::Usage)?;
                let passes = match (load_image(&golden), load_image(&tmp)) {
                    (Ok(g), Ok(n)) => {
                        compare_images(&g, &n, &test.thresholds).verdict != Verdict::Failure
                    }
                    _ => false,
                };
                let _ = std::fs::remove_file(&tmp);
                if passes {
                    let b = Blessed::Kept(golden);
                    progress(test, frame, &b);
                    done.push(b);
                    continue;
                }
            }
            write_frame(&rendered, &golden).map_err(GoldenError::Usage)?;
            let b = Blessed::Written(golden);
            progress(test, frame, &b);
            done.push(b);
        }
    }
    Ok(done)
}
