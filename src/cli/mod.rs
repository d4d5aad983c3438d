//! The commands behind the binary, as library code: each takes a plan (plain data parsed from
//! the command line by `main.rs`) and writes its answer to a `Write` or to files, so integration
//! tests and other programs can run them without a process.

use std::io;

use thiserror::Error;

pub mod check;
pub mod compare;
pub mod demo;
pub mod golden;
pub mod interp;
pub mod plot;
pub mod render;
pub mod sample;
pub mod sheet;
pub mod turntable;

pub use interp::{InterpPlan, TableFormat, interp, lecture_keys, parse_key};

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
    /// The process exit code (DESIGN §5): 2 for bad usage or a bad scene, 1 for a failed job,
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
