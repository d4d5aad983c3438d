//! `inbetween golden check|bless`: the golden-image tests of a manifest (ARCHITECTURE.md: Contracts, golden checks), for the
//! project's own suite and for its users' CI. `check` renders and compares every test's frames
//! and writes the report (HTML, JSON, JUnit XML); `bless` writes goldens, refusing when `CI` is
//! set.

use std::io::Write;
use std::path::PathBuf;

use super::CliError;
use super::args::{parse_threads, thread_pool};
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

/// `inbetween golden`'s subcommands and their flags.
#[derive(Debug, clap::Subcommand)]
pub enum GoldenArgs {
    /// Render every test's frames and compare them with the goldens; write a report (HTML,
    /// JSON, JUnit XML). Exit 1 when a frame fails.
    Check {
        /// Only these tests (default: all).
        tests: Vec<String>,
        #[arg(long, default_value = DEFAULT_MANIFEST)]
        manifest: PathBuf,
        /// Where the report and the new renders go.
        #[arg(long, default_value = DEFAULT_REPORT)]
        report: PathBuf,
        /// Worker threads (default: one per core).
        #[arg(long, value_parser = parse_threads)]
        threads: Option<usize>,
    },
    /// Write goldens for the named tests (default: all): only missing or failing frames
    /// unless --force. Refused when the environment variable CI is set.
    Bless {
        tests: Vec<String>,
        #[arg(long, default_value = DEFAULT_MANIFEST)]
        manifest: PathBuf,
        /// Only these frames (N, A-B, A-B:STEP, comma lists) of the tests' frames.
        #[arg(long)]
        frames: Option<String>,
        /// Rewrite goldens that still pass.
        #[arg(long)]
        force: bool,
        /// Worker threads (default: one per core).
        #[arg(long, value_parser = parse_threads)]
        threads: Option<usize>,
    },
}

impl GoldenArgs {
    /// The plan the flags ask for.
    pub fn plan(self) -> GoldenPlan {
        match self {
            GoldenArgs::Check {
                tests,
                manifest,
                report,
                threads,
            } => GoldenPlan {
                manifest,
                tests,
                action: GoldenAction::Check { report },
                threads,
            },
            GoldenArgs::Bless {
                tests,
                manifest,
                frames,
                force,
                threads,
            } => GoldenPlan {
                manifest,
                tests,
                action: GoldenAction::Bless { frames, force },
                threads,
            },
        }
    }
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
    let pool = thread_pool(plan.threads)?;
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
