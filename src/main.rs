//! The `inbetween` binary: parses the command line ([`inbetween::cli::Cli`]), runs the command,
//! and maps its error to an exit code: 0 success, 1 a failed job, 2 bad usage or a bad scene,
//! 130 interrupted (README, "The commands"). Everything else is library code in `cli/`.

use std::io::Write;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Parser;

use inbetween::cli::{Cli, CliError};

/// Set by Ctrl-C: a render stops between rows and exits with 130.
static CANCEL: AtomicBool = AtomicBool::new(false);

/// The first Ctrl-C stops cleanly (the frame in flight is dropped, nothing partial is
/// written); a second one exits at once.
fn install_ctrlc() {
    let _ = ctrlc::set_handler(|| {
        if CANCEL.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.command.is_cancellable() {
        install_ctrlc();
    }
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let result = cli.command.run(&mut out, &CANCEL);
    let result = result.and_then(|()| Ok(out.flush()?));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stopped reading (`inbetween sample ... | head`) is not an error.
        Err(CliError::Io(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("inbetween: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
