//! The frame loop of `render`: each frame of a [`Job`] skipped (with `--skip-existing`, when
//! its files exist and decode) or rendered and written through the pipeline
//! ([`render_frame`], [`write_frame`]), reported as it finishes. A frame that fails (a write
//! error, a non-finite pixel, a caption that cannot be drawn) does not stop the others; a bad
//! value of the scene or the cancel flag stops the loop.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rayon::ThreadPool;

use super::job::Job;
use crate::cli::CliError;
use crate::output::image::verify_image;
use crate::pipeline::{FrameError, render_frame, write_frame};

/// What became of the frames.
#[derive(Debug, Default)]
pub struct Summary {
    pub rendered: usize,
    pub skipped: usize,
    /// Frames that failed, with why.
    pub failed: Vec<(u64, String)>,
    /// Wall time of each rendered frame (render and write).
    pub times: Vec<Duration>,
    /// Rays traced over every frame, and the time spent tracing them.
    pub rays: u64,
    pub trace: Duration,
}

/// Renders `job`'s frames on `pool`, telling `report` one line per frame (and `progress` once
/// per frame done, skipped or failed).
///
/// # Errors
///
/// [`CliError::Interrupted`] when `cancel` is set, [`CliError::Scene`] for a value that cannot
/// be evaluated, and what `report` returns.
pub fn render_frames(
    job: &Job,
    pool: &ThreadPool,
    skip_existing: bool,
    stats: bool,
    cancel: &AtomicBool,
    report: &mut dyn FnMut(String) -> Result<(), CliError>,
    progress: &mut dyn FnMut(),
) -> Result<Summary, CliError> {
    let mut summary = Summary::default();
    for &frame in &job.frames {
        if cancel.load(Ordering::Relaxed) {
            return Err(CliError::Interrupted);
        }
        let files = job.files(frame);
        if skip_existing && files.paths().all(|p| verify_image(p).is_ok()) {
            summary.skipped += 1;
            report(format!("frame {frame}: exists, skipped"))?;
            progress();
            continue;
        }
        let t0 = Instant::now();
        let rendered = pool
            .install(|| render_frame(&job.scene, &job.scene_name, frame, &job.settings, cancel));
        let rendered = match rendered {
            Ok(r) => r,
            Err(FrameError::Interrupted) => return Err(CliError::Interrupted),
            Err(FrameError::Scene(e)) => return Err(CliError::Scene(e)),
            Err(FrameError::Failed { why, .. }) => {
                report(format!("frame {frame}: FAILED: {why}"))?;
                summary.failed.push((frame, why));
                progress();
                continue;
            }
        };
        let written = match write_frame(&rendered, &files) {
            Ok(w) => w,
            Err(e) => {
                report(format!("frame {frame}: FAILED: {e}"))?;
                summary.failed.push((frame, e.to_string()));
                progress();
                continue;
            }
        };
        let elapsed = t0.elapsed();
        summary.times.push(elapsed);
        summary.rays += rendered.stats.rays.total();
        summary.trace += rendered.stats.trace;
        summary.rendered += 1;
        let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        let mut line = format!(
            "frame {frame} (t = {:.3} s): {} in {:.2} s",
            job.scene.time_of(frame),
            names.join(", "),
            elapsed.as_secs_f64()
        );
        if stats {
            line.push_str(&format!(
                ", {:.2} Mrays/s, TLAS {:.2} ms",
                rendered.stats.rays_per_second() / 1e6,
                rendered.stats.accel_build.as_secs_f64() * 1e3
            ));
            if let Some(each) = rendered.stats.time_per_estimate() {
                line.push_str(&format!(
                    ", {:.1} distance estimates per pixel, at most {:.0} ns each",
                    rendered.stats.estimates_per_pixel(),
                    each.as_secs_f64() * 1e9
                ));
            }
        }
        report(line)?;
        progress();
    }
    Ok(summary)
}
