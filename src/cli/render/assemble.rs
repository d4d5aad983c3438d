//! The files `render` assembles from the frames on disk once every frame of the job succeeded
//! (rendered or skipped): the contact sheet (`--sheet`, as [`crate::cli::sheet`] makes it) and
//! the movie (`--movie`, [`crate::output::movie`]), so that a resumed render assembles the same
//! files as an uninterrupted one.

use std::io::Write;
use std::time::Instant;

use super::job::Job;
use crate::cli::CliError;
use crate::cli::sheet::{SheetPlan, sheet};
use crate::output::movie::write_movie;

/// Writes the job's sheet and movie, when it has them, and one line about each to `out`.
///
/// # Errors
///
/// [`CliError::Failed`] when a file cannot be made, and write errors of `out`.
pub fn assemble(job: &Job, out: &mut dyn Write) -> Result<(), CliError> {
    if job.sheet.is_none() && job.movie.is_none() {
        return Ok(());
    }
    let pngs = job.pngs();
    if let Some(path) = &job.sheet {
        sheet(&SheetPlan::new(pngs.clone(), path.clone()), out)?;
    }
    if let Some((kind, path)) = &job.movie {
        let t0 = Instant::now();
        let info = write_movie(*kind, &pngs, job.movie_fps(), path)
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
            path.display(),
            info.frames,
            t0.elapsed().as_secs_f64()
        )?;
    }
    Ok(())
}
