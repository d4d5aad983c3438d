//! `inbetween golden check|bless`: the golden-image tests of a manifest (DESIGN §7), for the
//! project's own suite and for its users' CI. `check` renders and compares every test's frames
//! and writes the report (HTML, JSON, JUnit XML); `bless` writes goldens, refusing when `CI` is
//! set.

use std::io::Write;
use std::path::PathBuf;

use super::CliError;
use crate::golden::check::{Blessed, FrameResult, bless, check};
use crate::golden::manifest::{GoldenTest, Manifest};
use crate::golden::report::write_report;
use crate::golden::{GoldenError, Verdict};

/// The manifest used when none is named.
pub const DEFAULT_MANIFEST: &str = "golden/manifest.toml";
/// The report folder used when none is named.
pub const DEFAULT_REPORT: &str = "out/golden-report";

/// What `golden` does.
#[derive(Debug, Clone)]
pub enum GoldenAction {
    Check { report: PathBuf },
    Bless { frames: Option<String>, force: bool },
}

/// A `golden` command.
#[derive(Debug, Clone)]
pub struct GoldenPlan {
    pub manifest: PathBuf,
    /// Only these tests (all when empty).
    pub tests: Vec<String>,
    pub action: GoldenAction,
    pub threads: Option<usize>,
}

fn golden_error(e: GoldenError) -> CliError {
    match e {
        GoldenError::Usage(m) => CliError::Usage(m),
        other => CliError::Failed(other.to_string()),
    }
}

/// Runs the plan, reporting to `out`.
pub fn golden(plan: &GoldenPlan, out: &mut dyn Write) -> Result<(), CliError> {
    let manifest = Manifest::load(&plan.manifest).map_err(golden_error)?;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = plan.threads {
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| CliError::Failed(format!("cannot start threads: {e}")))?;
    match &plan.action {
        GoldenAction::Check { report } => {
            let mut lines = Vec::new();
            let result = pool
                .install(|| {
                    check(
                        &manifest,
                        &plan.tests,
                        report,
                        &mut |t: &GoldenTest, f: &FrameResult| {
                            lines.push(format!("{} frame {}: {}", t.name, f.frame, f.summary()));
                            if let Some(st) = &f.stale {
                                lines.push(format!("  warning: {st}"));
                            }
                        },
                    )
                })
                .map_err(golden_error)?;
            for l in &lines {
                writeln!(out, "{l}")?;
            }
            let files = write_report(&result, report).map_err(golden_error)?;
            let frames: usize = result.tests.iter().map(|t| t.frames.len()).sum();
            let failed: Vec<String> = result
                .tests
                .iter()
                .flat_map(|t| {
                    t.frames
                        .iter()
                        .filter(|f| f.verdict() == Verdict::Failure)
                        .map(move |f| format!("{} frame {}", t.name, f.frame))
                })
                .collect();
            writeln!(
                out,
                "golden check: {} ({} tests, {frames} frames, {} failed) in {:.1} s; report {}",
                result.verdict(),
                result.tests.len(),
                failed.len(),
                result.elapsed.as_secs_f64(),
                files.html.display()
            )?;
            if !failed.is_empty() {
                return Err(CliError::Failed(format!(
                    "golden check failed: {}; see {} (bless intended changes with `inbetween golden bless TEST`)",
                    failed.join(", "),
                    files.html.display()
                )));
            }
            Ok(())
        }
        GoldenAction::Bless { frames, force } => {
            let mut lines = Vec::new();
            let done = pool
                .install(|| {
                    bless(
                        &manifest,
                        &plan.tests,
                        frames.as_deref(),
                        *force,
                        &mut |t, frame, b| {
                            lines.push(match b {
                                Blessed::Written(p) => {
                                    format!("{} frame {frame}: wrote {}", t.name, p.display())
                                }
                                Blessed::Kept(p) => format!(
                                    "{} frame {frame}: {} passes, kept (--force rewrites it)",
                                    t.name,
                                    p.display()
                                ),
                            });
                        },
                    )
                })
                .map_err(golden_error)?;
            for l in &lines {
                writeln!(out, "{l}")?;
            }
            let written = done
                .iter()
                .filter(|b| matches!(b, Blessed::Written(_)))
                .count();
            writeln!(
                out,
                "golden bless: {written} written, {} kept",
                done.len() - written
            )?;
            Ok(())
        }
    }
}
