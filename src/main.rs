//! The `inbetween` binary: parses the command line into a plan, runs the library, and maps
//! errors to exit codes (0 success, 1 failed job, 2 bad usage; DESIGN §5).

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use inbetween::cli::{self, CliError, InterpPlan, TableFormat};
use inbetween::interp::euler::EulerSeq;
use inbetween::interp::rotation_curve::RotationMode;

#[derive(Parser)]
#[command(
    name = "inbetween",
    version,
    about = "An offline CPU ray tracer for animation sequences"
)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the samples of a rotation track, for one or more interpolation modes.
    ///
    /// Without --key, the lecture's example: identity at t = 0 to 120° about (1, 1, 1) at t = 4.
    Interp {
        /// Interpolation modes, comma separated, or "all": step, matrix-lerp, euler, nlerp,
        /// slerp, squad, bezier, bspline, spline.
        #[arg(long, default_value = "slerp", value_delimiter = ',')]
        mode: Vec<String>,
        /// A key: T:axis=X,Y,Z:angle=DEG, T:euler=A,B,C[:order=XYZ] (degrees) or T:quat=W,X,Y,Z.
        #[arg(long = "key", value_name = "KEY")]
        keys: Vec<String>,
        /// The Euler sequence of the euler mode (scipy's names: XYZ intrinsic, xyz extrinsic).
        #[arg(long, default_value = "XYZ")]
        order: String,
        /// Intervals between the first and last key time.
        #[arg(long, default_value_t = 8)]
        steps: usize,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Table,
    Csv,
    Json,
}

fn interp_plan(
    mode: Vec<String>,
    keys: Vec<String>,
    order: String,
    steps: usize,
    format: Format,
) -> Result<InterpPlan, CliError> {
    let modes = if mode.iter().any(|m| m == "all") {
        RotationMode::ALL.to_vec()
    } else {
        mode.iter()
            .map(|m| {
                m.parse::<RotationMode>()
                    .map_err(|e| CliError::Usage(e.to_string()))
            })
            .collect::<Result<_, _>>()?
    };
    let order: EulerSeq = order
        .parse()
        .map_err(|e| CliError::Usage(format!("--order: {e}")))?;
    let keys = if keys.is_empty() {
        cli::lecture_keys()
    } else {
        keys.iter()
            .map(|k| cli::parse_key(k))
            .collect::<Result<_, _>>()?
    };
    if steps == 0 || steps > 1_000_000 {
        return Err(CliError::Usage(
            "--steps must be between 1 and 1000000".into(),
        ));
    }
    Ok(InterpPlan {
        modes,
        keys,
        order,
        steps,
        format: match format {
            Format::Table => TableFormat::Table,
            Format::Csv => TableFormat::Csv,
            Format::Json => TableFormat::Json,
        },
    })
}

fn main() -> ExitCode {
    let args = Args::parse();
    let result = match args.command {
        Command::Interp {
            mode,
            keys,
            order,
            steps,
            format,
        } => interp_plan(mode, keys, order, steps, format).and_then(|plan| {
            let stdout = std::io::stdout();
            let mut out = stdout.lock();
            cli::interp(&plan, &mut out)?;
            out.flush()?;
            Ok(())
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("inbetween: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
