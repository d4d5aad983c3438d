//! `inbetween compare GOLDEN ACTUAL`: compares golden images with new ones, file by file, and
//! prints the metrics and a verdict per image (or JSON), writing difference images on request.
//!
//! GOLDEN and ACTUAL are two files, two folders (matched by file name) or two frame patterns
//! (`frame_####.png`, matched by frame number; ACTUAL may be a folder); see
//! [`pair_up`]. The rule and the metrics are [`crate::golden`]'s.
//!
//! Exit codes (through [`CliError::exit_code`]): 0 when every image passes (warnings allowed);
//! 1 when one fails, including a golden that does not exist (the message says how to bless it)
//! and a golden without its actual image; 2 for bad usage or a file that exists but cannot be
//! read or decoded (an unreadable file wins over failures: the comparison is not complete).
//! The closing line of a failure says what happened: images that differ, or images missing
//! on one side, and "nothing was compared" when no pair of images was.
//!
//! Differences (`--diff`): for two files, the difference image of the pair, written whenever
//! the images could be compared; for a set, a folder (created if needed) with one
//! `<stem>.diff.png` per frame that fails or warns (`<file name>.diff.png` when a PNG and an EXR
//! of the set share a stem).

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::CliError;
use crate::golden::{
    Comparison, GoldenError, Image, Pair, Thresholds, Verdict, channel_name, compare_images,
    diff_image, format_percent, load_image, pair_up, write_diff_png,
};

/// What `inbetween compare` does.
#[derive(Debug, Clone)]
pub struct ComparePlan {
    pub golden: PathBuf,
    pub actual: PathBuf,
    pub thresholds: Thresholds,
    /// Where difference images go: a `.png` file for two files, a folder for a set.
    pub diff: Option<PathBuf>,
    /// The factor of the plain difference image (16 by default).
    pub scale: f32,
    /// A heat map instead of the scaled difference.
    pub heatmap: bool,
    /// JSON on the output instead of text.
    pub json: bool,
}

impl ComparePlan {
    /// A plan with the default thresholds, no difference image, text output.
    pub fn new(golden: impl Into<PathBuf>, actual: impl Into<PathBuf>) -> ComparePlan {
        ComparePlan {
            golden: golden.into(),
            actual: actual.into(),
            thresholds: Thresholds::default(),
            diff: None,
            scale: 16.0,
            heatmap: false,
            json: false,
        }
    }
}

/// What became of one pair.
enum Outcome {
    Compared {
        comparison: Comparison,
        /// The difference image written, or why writing it failed.
        diff: Result<Option<PathBuf>, String>,
    },
    /// No golden: a failure, with the command that blesses it.
    MissingGolden { actual_exists: bool },
    /// A golden without its actual image: a failure.
    MissingActual,
    /// A file exists but does not read: exit code 2.
    Unreadable(String),
}

impl Outcome {
    /// The verdict, `None` for an unreadable file.
    fn verdict(&self) -> Option<Verdict> {
        match self {
            Outcome::Compared { comparison, diff } => Some(if diff.is_err() {
                Verdict::Failure
            } else {
                comparison.verdict
            }),
            Outcome::MissingGolden { .. } | Outcome::MissingActual => Some(Verdict::Failure),
            Outcome::Unreadable(_) => None,
        }
    }

    fn verdict_name(&self) -> &'static str {
        self.verdict().map_or("ERROR", Verdict::name)
    }
}

/// Runs the comparison and writes the report to `out`.
///
/// # Errors
///
/// [`CliError::Usage`] (exit code 2) for bad thresholds or arguments, or when a file cannot be
/// read (after the report); [`CliError::Failed`] (exit code 1) when an image fails;
/// [`CliError::Io`] when the report cannot be written.
pub fn compare(plan: &ComparePlan, out: &mut dyn Write) -> Result<(), CliError> {
    plan.thresholds.validate().map_err(CliError::Usage)?;
    if !(plan.scale.is_finite() && plan.scale > 0.0) {
        return Err(CliError::Usage(format!(
            "--scale {}: expected a finite value above 0",
            plan.scale
        )));
    }
    let pairing = pair_up(&plan.golden, &plan.actual).map_err(|e| match e {
        GoldenError::Usage(m) => CliError::Usage(m),
        e => CliError::Usage(e.to_string()),
    })?;
    let diff_names = match &plan.diff {
        None => None,
        Some(diff) if pairing.set => {
            if diff.exists() && !diff.is_dir() {
                return Err(CliError::Usage(format!(
                    "--diff {}: comparing a set, --diff names a folder, and this is a file",
                    diff.display()
                )));
            }
            Some(diff_file_names(&pairing.pairs))
        }
        Some(diff) => {
            let png = diff
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("png"));
            if !png {
                return Err(CliError::Usage(format!(
                    "--diff {}: the difference image is a PNG: expected a .png file",
                    diff.display()
                )));
            }
            None
        }
    };

    let mut outcomes = Vec::with_capacity(pairing.pairs.len());
    for (i, pair) in pairing.pairs.iter().enumerate() {
        let target = plan.diff.as_ref().map(|d| match &diff_names {
            Some(names) => (d.join(&names[i]), true),
            None => (d.clone(), false),
        });
        outcomes.push(compare_pair(pair, plan, target));
    }

    if plan.json {
        let report = json_report(plan, &pairing.pairs, &outcomes);
        serde_json::to_writer_pretty(&mut *out, &report).map_err(std::io::Error::from)?;
        writeln!(out)?;
    } else {
        for (pair, outcome) in pairing.pairs.iter().zip(&outcomes) {
            write_text(out, pair, outcome)?;
        }
        if pairing.set {
            write_summary(out, &outcomes)?;
        }
    }

    if pairing.pairs.is_empty() {
        return Err(CliError::Failed(format!(
            "FAILURE: nothing to compare: no .png or .exr image in {} or {}",
            plan.golden.display(),
            plan.actual.display()
        )));
    }
    let unreadable: Vec<&str> = outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Unreadable(m) => Some(m.as_str()),
            _ => None,
        })
        .collect();
    if let Some(first) = unreadable.first() {
        return Err(CliError::Usage(format!(
            "{} of {} images could not be read; {first}",
            unreadable.len(),
            outcomes.len()
        )));
    }
    if outcomes
        .iter()
        .any(|o| o.verdict() == Some(Verdict::Failure))
    {
        return Err(CliError::Failed(failure_line(
            pairing.set,
            &pairing.pairs,
            &outcomes,
        )));
    }
    Ok(())
}

/// Why a failing pair failed, for the closing line: (singular, plural) of what its images
/// did, so that a missing image never reads as a difference.
fn failure_kind(outcome: &Outcome) -> Option<(&'static str, &'static str)> {
    match outcome {
        Outcome::MissingActual => Some((
            "has no new image to compare",
            "have no new image to compare",
        )),
        Outcome::MissingGolden { .. } => Some(("has no golden", "have no golden")),
        Outcome::Unreadable(_) => None,
        Outcome::Compared { comparison, diff } => {
            if !comparison.compared() {
                Some(("cannot be compared", "cannot be compared"))
            } else if comparison.verdict == Verdict::Failure {
                Some(("differs", "differ"))
            } else if diff.is_err() {
                Some((
                    "passes but its difference image was not written",
                    "pass but their difference images were not written",
                ))
            } else {
                None
            }
        }
    }
}

/// The last line of a failing comparison (at least one outcome fails, none is unreadable): what
/// happened, and "nothing was compared" when no pair of images was compared at all.
///
/// Two files: `FAILURE: the images differ`, `FAILURE: the images cannot be compared: <why>`,
/// `FAILURE: nothing was compared: <file> does not exist`, …; a set: `FAILURE: 2 of 3 images
/// failed: 1 has no new image to compare, 1 differs` (`; nothing was compared` when none was).
fn failure_line(set: bool, pairs: &[Pair], outcomes: &[Outcome]) -> String {
    if let ([pair], [outcome], false) = (pairs, outcomes, set) {
        return match outcome {
            Outcome::MissingActual => format!(
                "FAILURE: nothing was compared: {} does not exist",
                pair.actual.display()
            ),
            Outcome::MissingGolden {
                actual_exists: true,
            } => format!(
                "FAILURE: nothing was compared: the golden {} does not exist",
                pair.golden.display()
            ),
            Outcome::MissingGolden {
                actual_exists: false,
            } => format!(
                "FAILURE: nothing was compared: neither {} nor {} exists",
                pair.golden.display(),
                pair.actual.display()
            ),
            Outcome::Compared { comparison: c, .. } if !c.compared() => format!(
                "FAILURE: the images cannot be compared: {}",
                c.reason.as_deref().unwrap_or("they differ in kind")
            ),
            Outcome::Compared {
                comparison: c,
                diff: Err(e),
            } if c.verdict != Verdict::Failure => format!("FAILURE: {e}"),
            _ => "FAILURE: the images differ".to_owned(),
        };
    }
    // Kinds in order of first appearance, with their counts.
    let mut kinds: Vec<((&str, &str), usize)> = Vec::new();
    for kind in outcomes.iter().filter_map(failure_kind) {
        match kinds.iter_mut().find(|(k, _)| *k == kind) {
            Some((_, n)) => *n += 1,
            None => kinds.push((kind, 1)),
        }
    }
    let failed: usize = kinds.iter().map(|(_, n)| n).sum();
    let parts: Vec<String> = kinds
        .iter()
        .map(|((one, many), n)| format!("{n} {}", if *n == 1 { one } else { many }))
        .collect();
    let compared = outcomes
        .iter()
        .any(|o| matches!(o, Outcome::Compared { comparison, .. } if comparison.compared()));
    format!(
        "FAILURE: {failed} of {} images failed: {}{}",
        outcomes.len(),
        parts.join(", "),
        if compared {
            ""
        } else {
            "; nothing was compared"
        }
    )
}

/// The file name of each pair's difference image in a set's `--diff` folder.
fn diff_file_names(pairs: &[Pair]) -> Vec<String> {
    let stem = |p: &Pair| {
        Path::new(&p.name)
            .file_stem()
            .map_or_else(|| p.name.clone(), |s| s.to_string_lossy().into_owned())
    };
    let mut count: HashMap<String, usize> = HashMap::new();
    for p in pairs {
        *count.entry(stem(p)).or_default() += 1;
    }
    pairs
        .iter()
        .map(|p| {
            let s = stem(p);
            if count[&s] > 1 {
                format!("{}.diff.png", p.name)
            } else {
                format!("{s}.diff.png")
            }
        })
        .collect()
}

/// Loads and compares one pair; writes its difference image to `diff` (a path, and whether
/// it is in a set's folder, where only failing and warning frames get one).
fn compare_pair(pair: &Pair, plan: &ComparePlan, diff: Option<(PathBuf, bool)>) -> Outcome {
    let golden = match load_image(&pair.golden) {
        Ok(image) => image,
        Err(GoldenError::NotFound { .. }) => {
            return Outcome::MissingGolden {
                actual_exists: pair.actual.exists(),
            };
        }
        Err(e) => return Outcome::Unreadable(e.to_string()),
    };
    let actual = match load_image(&pair.actual) {
        Ok(image) => image,
        Err(GoldenError::NotFound { .. }) => return Outcome::MissingActual,
        Err(e) => return Outcome::Unreadable(e.to_string()),
    };
    let comparison = compare_images(&golden, &actual, &plan.thresholds);
    let diff = match diff {
        Some((path, in_set))
            if comparison.compared() && (!in_set || comparison.verdict > Verdict::Pass) =>
        {
            write_diff(&golden, &actual, plan, &path).map(|()| Some(path))
        }
        _ => Ok(None),
    };
    Outcome::Compared { comparison, diff }
}

fn write_diff(
    golden: &Image,
    actual: &Image,
    plan: &ComparePlan,
    path: &Path,
) -> Result<(), String> {
    let image = diff_image(
        golden,
        actual,
        plan.scale,
        plan.heatmap,
        plan.thresholds.fail,
    )
    .map_err(|e| e.to_string())?;
    if let Some(folder) = path.parent().filter(|f| !f.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder)
            .map_err(|e| format!("{}: cannot create the folder: {e}", folder.display()))?;
    }
    write_diff_png(&image, path).map_err(|e| format!("writing the difference image: {e}"))
}

/// How to bless a missing golden.
fn bless_hint(pair: &Pair, actual_exists: bool) -> String {
    let golden = pair.golden.display();
    let actual = pair.actual.display();
    if !actual_exists {
        return format!(
            "no golden: {golden} does not exist (nor does {actual}, the image to compare)"
        );
    }
    let copy = if pair.actual.is_dir() { "cp -r" } else { "cp" };
    format!(
        "no golden: {golden} does not exist. If {actual} is right, bless it by copying it \
         there ({copy} {actual} {golden}), or with `inbetween golden bless` for the tests of a \
         golden manifest"
    )
}

/// A number for the text report: shortest round-trip form for f32-sized values.
fn num(v: f64) -> String {
    if v.is_nan() {
        "n/a".to_owned()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_owned()
    } else {
        format!("{}", v as f32)
    }
}

fn pixels(n: u64) -> String {
    format!("{n} pixel{}", if n == 1 { "" } else { "s" })
}

fn write_text(out: &mut dyn Write, pair: &Pair, outcome: &Outcome) -> Result<(), CliError> {
    writeln!(
        out,
        "{} vs {}: {}",
        pair.golden.display(),
        pair.actual.display(),
        outcome.verdict_name()
    )?;
    match outcome {
        Outcome::MissingGolden { actual_exists } => {
            writeln!(out, "  FAILURE: {}", bless_hint(pair, *actual_exists))?;
        }
        Outcome::MissingActual => writeln!(
            out,
            "  FAILURE: no actual image: {} does not exist (a golden without its new image fails)",
            pair.actual.display()
        )?,
        Outcome::Unreadable(message) => writeln!(out, "  ERROR: {message}")?,
        Outcome::Compared {
            comparison: c,
            diff,
        } => {
            let layout = if c.channels == 4 { "RGBA" } else { "RGB" };
            writeln!(out, "  size        {}x{}, {layout}", c.width, c.height)?;
            if c.compared() {
                let psnr = if c.psnr.is_finite() {
                    format!("{:.2} dB", c.psnr)
                } else {
                    num(c.psnr)
                };
                writeln!(
                    out,
                    "  mean error  {}   RMS {}   PSNR {psnr}",
                    num(c.mean_error),
                    num(c.rms)
                )?;
                match c.max_at {
                    Some((x, y, ch)) => writeln!(
                        out,
                        "  max error   {} at ({x}, {y}) channel {}: golden {}, actual {}",
                        c.max_error,
                        channel_name(ch),
                        c.golden_value,
                        c.actual_value
                    )?,
                    None => writeln!(out, "  max error   0")?,
                }
                writeln!(
                    out,
                    "  over warn   {} ({})   over fail {} ({})",
                    pixels(c.warn_pixels),
                    format_percent(c.warn_percent()),
                    pixels(c.fail_pixels),
                    format_percent(c.fail_percent())
                )?;
                if c.non_finite > 0 {
                    writeln!(out, "  non-finite  {}", pixels(c.non_finite))?;
                }
            }
            match diff {
                Ok(Some(path)) => writeln!(out, "  diff        {}", path.display())?,
                Ok(None) => {}
                Err(e) => writeln!(out, "  FAILURE: {e}")?,
            }
            if let Some(reason) = &c.reason {
                writeln!(out, "  {}: {reason}", c.verdict)?;
            }
        }
    }
    Ok(())
}

fn write_summary(out: &mut dyn Write, outcomes: &[Outcome]) -> Result<(), CliError> {
    let count = |v: Option<Verdict>| outcomes.iter().filter(|o| o.verdict() == v).count();
    writeln!(
        out,
        "{} images: {} passed, {} warned, {} failed, {} unreadable: {}",
        outcomes.len(),
        count(Some(Verdict::Pass)),
        count(Some(Verdict::Warning)),
        count(Some(Verdict::Failure)),
        count(None),
        overall(outcomes)
    )?;
    Ok(())
}

/// The set's verdict: ERROR when a file could not be read, FAILURE when nothing was compared,
/// else the worst image's.
fn overall(outcomes: &[Outcome]) -> &'static str {
    if outcomes.iter().any(|o| o.verdict().is_none()) {
        return "ERROR";
    }
    outcomes
        .iter()
        .filter_map(Outcome::verdict)
        .max()
        .map_or("FAILURE", Verdict::name)
}

/// An f32 as the JSON number of its shortest decimal form (0.004, not 0.004000000189989805);
/// null when not finite.
fn f32_json(v: f32) -> Value {
    v.to_string()
        .parse::<f64>()
        .ok()
        .and_then(serde_json::Number::from_f64)
        .map_or(Value::Null, Value::Number)
}

fn path_json(p: &Path) -> Value {
    Value::String(p.to_string_lossy().into_owned())
}

fn json_report(plan: &ComparePlan, pairs: &[Pair], outcomes: &[Outcome]) -> Value {
    let t = &plan.thresholds;
    let images: Vec<Value> = pairs
        .iter()
        .zip(outcomes)
        .map(|(pair, outcome)| {
            let mut row = json!({
                "name": pair.name,
                "frame": pair.frame,
                "golden": path_json(&pair.golden),
                "actual": path_json(&pair.actual),
                "verdict": outcome.verdict_name(),
                "reason": Value::Null,
                "width": Value::Null,
                "height": Value::Null,
                "channels": Value::Null,
                "mean_error": Value::Null,
                "rms": Value::Null,
                "psnr": Value::Null,
                "max_error": Value::Null,
                "max_at": Value::Null,
                "golden_value": Value::Null,
                "actual_value": Value::Null,
                "warn_pixels": Value::Null,
                "warn_percent": Value::Null,
                "fail_pixels": Value::Null,
                "fail_percent": Value::Null,
                "non_finite": Value::Null,
                "diff": Value::Null,
            });
            let reason = match outcome {
                Outcome::MissingGolden { actual_exists } => Some(bless_hint(pair, *actual_exists)),
                Outcome::MissingActual => Some(format!(
                    "no actual image: {} does not exist",
                    pair.actual.display()
                )),
                Outcome::Unreadable(m) => Some(m.clone()),
                Outcome::Compared {
                    comparison: c,
                    diff,
                } => {
                    row["width"] = json!(c.width);
                    row["height"] = json!(c.height);
                    row["channels"] = json!(c.channels);
                    if c.compared() {
                        row["mean_error"] = json!(c.mean_error);
                        row["rms"] = json!(c.rms);
                        // JSON has no infinity; "inf" is what float() in Python reads as one.
                        row["psnr"] = if c.psnr.is_infinite() {
                            json!("inf")
                        } else {
                            json!(c.psnr)
                        };
                        row["max_error"] = f32_json(c.max_error);
                        row["max_at"] = c.max_at.map_or(
                            Value::Null,
                            |(x, y, ch)| json!({"x": x, "y": y, "channel": channel_name(ch)}),
                        );
                        row["golden_value"] = f32_json(c.golden_value);
                        row["actual_value"] = f32_json(c.actual_value);
                        row["warn_pixels"] = json!(c.warn_pixels);
                        row["warn_percent"] = json!(c.warn_percent());
                        row["fail_pixels"] = json!(c.fail_pixels);
                        row["fail_percent"] = json!(c.fail_percent());
                        row["non_finite"] = json!(c.non_finite);
                    }
                    match diff {
                        Ok(Some(p)) => row["diff"] = path_json(p),
                        Ok(None) => {}
                        Err(e) => {
                            return {
                                let why =
                                    c.reason.as_ref().map_or(e.clone(), |r| format!("{r}; {e}"));
                                row["reason"] = json!(why);
                                row
                            };
                        }
                    }
                    c.reason.clone()
                }
            };
            row["reason"] = json!(reason);
            row
        })
        .collect();
    json!({
        "verdict": overall(outcomes),
        "thresholds": {
            "fail": f32_json(t.fail),
            "failpercent": f32_json(t.fail_percent),
            "hardfail": if t.hard_fail.is_infinite() { json!("inf") } else { f32_json(t.hard_fail) },
            "warn": f32_json(t.warn),
            "warnpercent": f32_json(t.warn_percent),
        },
        "images": images,
    })
}

/// `inbetween compare`'s flags.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// The golden image, folder or frame pattern.
    pub golden: PathBuf,
    /// The new image, folder or frame pattern.
    pub actual: PathBuf,
    /// A pixel fails when any channel differs by more than this (0.004: one 8-bit code).
    #[arg(long, default_value_t = crate::golden::DEFAULT_FAIL)]
    pub fail: f32,
    /// The image fails when more than this percentage of its pixels fail.
    #[arg(long, default_value_t = 0.0)]
    pub failpercent: f32,
    /// The image fails when any value differs by more than this (default: infinity).
    #[arg(long)]
    pub hardfail: Option<f32>,
    /// A pixel warns when any channel differs by more than this (default: --fail's value).
    #[arg(long)]
    pub warn: Option<f32>,
    /// The image warns when more than this percentage of its pixels warn.
    #[arg(long, default_value_t = 0.0)]
    pub warnpercent: f32,
    /// Write the difference as a PNG (for folders and patterns: a folder, one image per
    /// failing or warning frame).
    #[arg(long, value_name = "FILE")]
    pub diff: Option<PathBuf>,
    /// Multiply the difference by this in the --diff image.
    #[arg(long, default_value_t = 16.0)]
    pub scale: f32,
    /// Write the --diff image as a heat map of each pixel's error relative to --fail.
    #[arg(long)]
    pub heatmap: bool,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

impl CompareArgs {
    /// The plan the flags ask for.
    ///
    /// # Errors
    ///
    /// [`CliError::Usage`] for thresholds out of range, or `--heatmap` without `--diff`.
    pub fn plan(self) -> Result<ComparePlan, CliError> {
        let thresholds = Thresholds {
            fail: self.fail,
            fail_percent: self.failpercent,
            hard_fail: self.hardfail.unwrap_or(f32::INFINITY),
            warn: self.warn.unwrap_or(self.fail),
            warn_percent: self.warnpercent,
        };
        thresholds.validate().map_err(CliError::Usage)?;
        if self.heatmap && self.diff.is_none() {
            return Err(CliError::Usage(
                "--heatmap needs --diff FILE (where to write it)".into(),
            ));
        }
        Ok(ComparePlan {
            thresholds,
            diff: self.diff,
            scale: self.scale,
            heatmap: self.heatmap,
            json: self.json,
            ..ComparePlan::new(self.golden, self.actual)
        })
    }
}
