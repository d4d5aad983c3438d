//! The commands behind the binary, as library code. Each command's file holds its flags (a
//! clap `Args` type), the plan they convert into (plain data: what to do, checked), and the
//! function that runs the plan and writes its answer to a `Write` or to files, so integration
//! tests and other programs can run the commands without a process. [`Cli`] is the whole
//! command line; [`Command::run`] dispatches; `main.rs` only parses, runs and maps errors to
//! exit codes (ripgrep's shape).

use std::io::{self, BufWriter, Write};
use std::sync::atomic::AtomicBool;

use clap::{Parser, Subcommand};
use thiserror::Error;

pub mod args;
pub mod check;
pub mod compare;
pub mod docs;
pub mod golden;
pub mod import;
pub mod interp;
pub mod plot;
pub mod render;
pub mod sample;
pub mod sheet;
pub mod turntable;

pub use interp::{InterpPlan, TableFormat, interp, lecture_keys, parse_key};

/// The command line of `inbetween`.
#[derive(Debug, Parser)]
#[command(
    name = "inbetween",
    version,
    about = "An offline CPU ray tracer for animation sequences"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The commands (ARCHITECTURE.md: Contracts, the command line).
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene's frames to its output pattern (#### is the frame number).
    ///
    /// Without SCENE, renders the built-in lecture scene (scenes/lecture.toml) to out/lecture/.
    Render(render::RenderArgs),
    /// Print the interpolation core's answer per frame and object, without rendering.
    Sample(sample::SamplePlan),
    /// Draw objects' angular speed (deg/s) and angle from their first plotted orientation
    /// (deg) over time, as an SVG or a PNG: chord interpolation (nlerp, matrix lerp) speeds up
    /// in the middle of a segment, slerp does not.
    Plot(plot::PlotPlan),
    /// Lay frames out as a contact sheet: labelled thumbnails on one PNG, in the order given
    /// (a shell glob such as out/frame_*.png sorts by name).
    ///
    /// Frames are PNGs (8- or 16-bit) or EXRs (clamped to 0..1 and sRGB-encoded); they are
    /// scaled in linear light, and frames of another size than the first are letterboxed.
    Sheet(sheet::SheetArgs),
    /// Validate a scene and print a summary (frames, time range, objects, lights).
    Check(check::CheckPlan),
    /// One revolution of a model (OBJ, STL or PLY), framed and lit automatically, as a movie.
    ///
    /// The model is scaled to fit, stands on a ground plane that catches its shadow, and turns
    /// once about the vertical with no repeated frame at the loop, lit by a key, a fill and a
    /// rim light. With a movie --out the frames go to the folder of the movie's name without
    /// the extension (out/knot.mp4 -> out/knot/), where --skip-existing resumes them.
    Turntable(turntable::TurntableArgs),
    /// Golden-image tests: render a manifest's tests and compare them with their goldens
    /// (`check`), or write the goldens (`bless`, refused when CI is set).
    #[command(subcommand)]
    Golden(golden::GoldenArgs),
    /// Compare golden images with new ones: two files, two folders (matched by file name) or
    /// two frame patterns such as frame_####.png (matched by frame number).
    ///
    /// PNGs are compared as their stored sRGB codes (0..1), EXRs as their linear values. A pixel
    /// fails when a channel differs by more than --fail; the image fails when more than
    /// --failpercent of its pixels fail, a value differs by more than --hardfail, a value is NaN
    /// or infinite, or the sizes or channels differ. Exit codes: 0 pass (warnings allowed),
    /// 1 failure (a missing golden included), 2 bad usage or an unreadable file.
    Compare(compare::CompareArgs),
    /// Write the scene an [[imports]] table of FILE would make, expanded for editing.
    ///
    /// FILE is a BVH motion capture (.bvh). The scene gets a camera that frames every joint
    /// over every frame, two lights and a floor, then the imported objects (one per joint and
    /// End Site, with a key per mocap frame) and, with --skeleton, the bones.
    Import(import::ImportPlan),
    /// Print the samples of a rotation track, for one or more interpolation modes.
    ///
    /// Without --key, the lecture's example: identity at t = 0 to 120° about (1, 1, 1) at t = 4.
    Interp(interp::InterpArgs),
    /// Print a shell completion script: bash, zsh, fish, powershell or elvish.
    ///
    /// For example `inbetween completions bash > ~/.local/share/bash-completion/completions/inbetween`.
    Completions(docs::CompletionsArgs),
    /// Print the man page (roff): `inbetween man > inbetween.1`, then `man -l inbetween.1`.
    Man,
    /// Print the JSON Schema of the scene file (or, with --manifest, of the golden manifest),
    /// for editors: Taplo-based ones (VS Code's Even Better TOML, Helix, Zed) validate and
    /// complete scene files with it. The shipped copy is docs/inbetween.schema.json.
    Schema(docs::SchemaArgs),
}

impl Command {
    /// Whether Ctrl-C should stop the command cleanly (through the cancel flag) rather than
    /// end the process: the commands that render.
    pub fn is_cancellable(&self) -> bool {
        matches!(self, Command::Render(_) | Command::Turntable(_))
    }

    /// Runs the command, writing its report to `out`; `cancel` (set by Ctrl-C) stops a render
    /// between rows.
    ///
    /// # Errors
    ///
    /// The command's [`CliError`], whose [`CliError::exit_code`] the binary returns.
    pub fn run(self, out: &mut dyn Write, cancel: &AtomicBool) -> Result<(), CliError> {
        match self {
            Command::Render(a) => render::render(&a.plan()?, out, cancel),
            Command::Sample(plan) => buffered(out, |w| sample::sample(&plan, w)),
            Command::Plot(plan) => plot::plot(&plan, out),
            Command::Sheet(a) => sheet::sheet(&a.plan(), out),
            Command::Check(plan) => check::check(&plan, out),
            Command::Turntable(a) => turntable::turntable(&a.plan(), out, cancel),
            Command::Golden(a) => golden::golden(&a.plan(), out),
            Command::Compare(a) => {
                let plan = a.plan()?;
                buffered(out, |w| compare::compare(&plan, w))
            }
            Command::Import(plan) => import::import(&plan, out),
            Command::Interp(a) => interp(&a.plan()?, out),
            Command::Completions(a) => docs::completions(&a, out),
            Command::Man => buffered(out, docs::man),
            Command::Schema(a) => docs::schema(&a, out),
        }
    }
}

/// Runs `f` on a buffer over `out` (for commands that print many lines), flushing it after.
fn buffered(
    out: &mut dyn Write,
    f: impl FnOnce(&mut dyn Write) -> Result<(), CliError>,
) -> Result<(), CliError> {
    let mut w = BufWriter::new(out);
    let result = f(&mut w);
    let flushed = w.flush();
    result?;
    Ok(flushed?)
}

/// A command-line error: bad usage (exit code 2) or a failed write (exit code 1).
#[derive(Debug, Error)]
pub enum CliError {
    #[error("{0}")]
    Usage(String),
    #[error("writing the output failed: {0}")]
    Io(#[from] io::Error),
    /// The job itself failed (a render or a write).
    #[error("{0}")]
    Failed(String),
    /// The scene file is bad (or a value of it cannot be evaluated at some frame): do not retry.
    #[error("{0}")]
    Scene(#[from] crate::scene::SceneError),
    /// Stopped by the user (Ctrl-C); nothing partial was written.
    #[error("interrupted; frames already written are complete, the one in flight was dropped")]
    Interrupted,
}

impl CliError {
    /// The process exit code (ARCHITECTURE.md: Contracts, the command line): 2 for bad usage or a bad scene, 1 for a failed job,
    /// 130 when interrupted.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Scene(_) => 2,
            CliError::Io(_) | CliError::Failed(_) => 1,
            CliError::Interrupted => 130,
        }
    }
}
