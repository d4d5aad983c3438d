//! The `inbetween` binary: parses the command line into a plan, runs the library, and maps
//! errors to exit codes (0 success, 1 failed job, 2 bad usage; DESIGN §5).

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use inbetween::cli::demo::{DemoPlan, DemoScene, parse_aovs};
use inbetween::cli::{self, CliError, InterpPlan, TableFormat};
use inbetween::interp::euler::EulerSeq;
use inbetween::interp::rotation_curve::RotationMode;
use inbetween::render::frame::{AmbientOcclusion, RenderSettings};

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
    /// Render a built-in scene (no scene file needed): the lecture scene, or a field of spheres.
    Demo {
        /// "lecture", or "spheres" / "spheres:N" for a grid of N spheres (default 10000).
        #[arg(default_value = "lecture")]
        scene: String,
        /// Output path; the extension is replaced per format.
        #[arg(long, default_value = "out/lecture.png")]
        out: std::path::PathBuf,
        /// Image size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720")]
        resolution: String,
        /// Samples per pixel.
        #[arg(long, default_value_t = 4)]
        samples: u32,
        /// Maximum reflection/refraction depth.
        #[arg(long, default_value_t = 5)]
        max_depth: u32,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// Output formats, comma separated: png, exr.
        #[arg(long, default_value = "png", value_delimiter = ',')]
        format: Vec<String>,
        /// Debug outputs written as EXR layers, comma separated: normal, depth, albedo, object, cost.
        #[arg(long, value_delimiter = ',')]
        aov: Vec<String>,
        /// Ambient occlusion: this many rays per shading point darken the ambient light in
        /// creases (0: off).
        #[arg(long, default_value_t = 0)]
        ao: u32,
        /// Print timing and ray counts.
        #[arg(long)]
        stats: bool,
    },
}

/// Parses `WIDTHxHEIGHT`.
fn parse_resolution(s: &str) -> Result<(u32, u32), CliError> {
    let bad = || {
        CliError::Usage(format!(
            "bad resolution \"{s}\": expected WIDTHxHEIGHT, e.g. 1280x720"
        ))
    };
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    Ok((
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    ))
}

#[allow(clippy::too_many_arguments)]
fn demo_plan(
    scene: &str,
    out: std::path::PathBuf,
    resolution: &str,
    samples: u32,
    max_depth: u32,
    threads: Option<usize>,
    format: &[String],
    aov: &[String],
    ao: u32,
    stats: bool,
) -> Result<DemoPlan, CliError> {
    let scene = match scene.split_once(':') {
        None if scene == "lecture" => DemoScene::Lecture,
        None if scene == "spheres" => DemoScene::Spheres(10_000),
        Some(("spheres", n)) => DemoScene::Spheres(
            n.parse()
                .ok()
                .filter(|n| (1..=1_000_000).contains(n))
                .ok_or_else(|| {
                    CliError::Usage(format!("bad sphere count \"{n}\": expected 1 to 1000000"))
                })?,
        ),
        _ => {
            return Err(CliError::Usage(format!(
                "unknown demo scene \"{scene}\"; expected lecture or spheres[:N]"
            )));
        }
    };
    let (width, height) = parse_resolution(resolution)?;
    let (mut png, mut exr) = (false, false);
    for f in format {
        match f.as_str() {
            "png" => png = true,
            "exr" => exr = true,
            other => {
                return Err(CliError::Usage(format!(
                    "unknown format \"{other}\"; expected png or exr"
                )));
            }
        }
    }
    if threads == Some(0) {
        return Err(CliError::Usage("--threads must be at least 1".into()));
    }
    let settings = RenderSettings {
        width,
        height,
        samples,
        max_depth,
        aovs: parse_aovs(aov)?,
        ..RenderSettings::default()
    };
    let settings = RenderSettings {
        ambient_occlusion: (ao > 0).then_some(AmbientOcclusion {
            samples: ao.min(1024),
            distance: 1.5,
        }),
        ..settings
    };
    settings
        .validate()
        .map_err(|e| CliError::Usage(e.to_string()))?;
    Ok(DemoPlan {
        scene,
        out,
        png,
        exr,
        settings,
        threads,
        stats,
    })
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
        Command::Demo {
            scene,
            out,
            resolution,
            samples,
            max_depth,
            threads,
            format,
            aov,
            ao,
            stats,
        } => demo_plan(
            &scene,
            out,
            &resolution,
            samples,
            max_depth,
            threads,
            &format,
            &aov,
            ao,
            stats,
        )
        .and_then(|plan| {
            let stdout = std::io::stdout();
            let mut out = stdout.lock();
            cli::demo::demo(&plan, &mut out)?;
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
