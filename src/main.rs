//! The `inbetween` binary: parses the command line into a plan, runs the library, and maps
//! errors to exit codes (0 success, 1 failed job, 2 bad usage or a bad scene, 130 interrupted;
//! DESIGN §5).

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use inbetween::cli::check::CheckPlan;
use inbetween::cli::compare::ComparePlan;
use inbetween::cli::demo::{DemoPlan, DemoScene, parse_aovs};
use inbetween::cli::golden::{DEFAULT_MANIFEST, DEFAULT_REPORT, GoldenAction, GoldenPlan};
use inbetween::cli::plot::PlotPlan;
use inbetween::cli::render::{Formats, RenderPlan, SceneSource};
use inbetween::cli::sample::{SampleFormat, SamplePlan};
use inbetween::cli::sheet::{LabelSource, SheetPlan};
use inbetween::cli::turntable::TurntablePlan;
use inbetween::cli::{self, CliError, InterpPlan, TableFormat};
use inbetween::golden::Thresholds;
use inbetween::interp::euler::EulerSeq;
use inbetween::interp::rotation_curve::RotationMode;
use inbetween::output::sequence::Shard;
use inbetween::output::sheet::DEFAULT_GAP;
use inbetween::render::frame::{AmbientOcclusion, RenderSettings};
use inbetween::scene::turntable::Turntable;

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
    /// Render a scene's frames to its output pattern (#### is the frame number).
    ///
    /// Without SCENE, renders the built-in lecture scene (scenes/lecture.toml) to out/lecture/.
    Render {
        /// The scene file (TOML).
        scene: Option<PathBuf>,
        /// Frames: N, A-B, A-B:STEP, or a comma list, within the scene's range.
        #[arg(long)]
        frames: Option<String>,
        /// Render only block I of N (0-based), e.g. a Slurm array's or Kubernetes Indexed
        /// Job's index: the N shards together render every frame exactly once.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Output pattern with #### for the frame number, or a folder.
        #[arg(long)]
        out: Option<String>,
        /// Image size WIDTHxHEIGHT (default: the scene's).
        #[arg(long)]
        resolution: Option<String>,
        /// Samples per pixel (default: the scene's).
        #[arg(long)]
        samples: Option<u32>,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// File formats, comma separated: png, exr (default: the output pattern's extension).
        #[arg(long, value_delimiter = ',')]
        format: Vec<String>,
        /// Skip frames whose files exist and decode (resume a render).
        #[arg(long)]
        skip_existing: bool,
        /// Quick look: a quarter of the resolution on each side, one sample per pixel.
        #[arg(long)]
        preview: bool,
        /// Print rays per second, time per frame and peak memory.
        #[arg(long)]
        stats: bool,
        /// After the last frame, assemble the PNG frames into a movie: FILE.mp4 (H.264, yuv420p,
        /// for browsers and slides; odd sizes padded to even) or FILE.gif (looping).
        #[arg(long, value_name = "FILE")]
        movie: Option<PathBuf>,
        /// After the last frame, lay the PNG frames out as a labelled contact sheet (.png).
        #[arg(long, value_name = "FILE")]
        sheet: Option<PathBuf>,
    },
    /// Print the interpolation core's answer per frame and object, without rendering.
    Sample {
        scene: PathBuf,
        /// Frames: N, A-B, A-B:STEP, or a comma list (default: the scene's range).
        #[arg(long)]
        frames: Option<String>,
        /// Only this object (repeat for several).
        #[arg(long = "object", value_name = "NAME")]
        objects: Vec<String>,
        #[arg(long, value_enum, default_value_t = SampleFormatArg::Json)]
        format: SampleFormatArg,
    },
    /// Draw objects' angular speed (deg/s) and angle from their first plotted orientation
    /// (deg) over time, as an SVG or a PNG: chord interpolation (nlerp, matrix lerp) speeds up
    /// in the middle of a segment, slerp does not.
    Plot {
        scene: PathBuf,
        /// An object to plot (repeat for several; at least one).
        #[arg(long = "object", value_name = "NAME", required = true)]
        objects: Vec<String>,
        /// Frames: N, A-B, A-B:STEP, or a comma list (default: the scene's range).
        #[arg(long)]
        frames: Option<String>,
        /// The file to write: .svg or .png.
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// The plot's size, WIDTHxHEIGHT pixels (200 to 8192 a side).
        #[arg(long, default_value = "960x720")]
        size: String,
    },
    /// Lay frames out as a contact sheet: labelled thumbnails on one PNG, in the order given
    /// (a shell glob such as out/frame_*.png sorts by name).
    ///
    /// Frames are PNGs (8- or 16-bit) or EXRs (clamped to 0..1 and sRGB-encoded); they are
    /// scaled in linear light, and frames of another size than the first are letterboxed.
    Sheet {
        /// The frames (.png or .exr).
        #[arg(required = true, value_name = "FRAMES")]
        frames: Vec<PathBuf>,
        /// The PNG to write.
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Tiles per row (default: a near-square grid, ceil(sqrt(frames)); at most the frames).
        #[arg(long)]
        columns: Option<u32>,
        /// Tile width in pixels; the height keeps the first frame's aspect (default: the
        /// frame's width, at most 320).
        #[arg(long, value_name = "PIXELS")]
        width: Option<u32>,
        /// Each tile's label: the frame number (from the file's metadata, else its name's
        /// digits), the file name, or none.
        #[arg(long, value_enum, default_value_t = LabelArg::Frame)]
        label: LabelArg,
        /// Pixels between tiles and around the grid.
        #[arg(long, value_name = "PIXELS", default_value_t = DEFAULT_GAP)]
        gap: u32,
        /// Background colour: #rrggbb or a grey level 0-255 (default #202020).
        #[arg(long, value_name = "COLOUR")]
        background: Option<String>,
        /// A title above the grid.
        #[arg(long)]
        title: Option<String>,
    },
    /// Validate a scene and print a summary (frames, time range, objects, lights).
    Check { scene: PathBuf },
    /// One revolution of a model (OBJ), framed and lit automatically, as a movie.
    ///
    /// The model is scaled to fit, stands on a ground plane that catches its shadow, and turns
    /// once about the vertical with no repeated frame at the loop, lit by a key, a fill and a
    /// rim light. With a movie --out the frames go to the folder of the movie's name without
    /// the extension (out/knot.mp4 -> out/knot/), where --skip-existing resumes them.
    Turntable {
        /// The model (.obj).
        model: PathBuf,
        /// Frames in the revolution.
        #[arg(long, default_value_t = 120)]
        frames: u64,
        /// A movie (.mp4 or .gif), a frame pattern with #### or a folder
        /// (default: out/MODEL_turntable.mp4).
        #[arg(long)]
        out: Option<String>,
        /// Frames per second.
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        /// The camera's height as an angle above the horizontal, degrees (0 to 89).
        #[arg(long, value_name = "DEGREES", default_value_t = 20.0)]
        elevation: f64,
        /// Background: #rrggbb (sRGB) or r,g,b (linear).
        #[arg(long, value_name = "COLOUR")]
        background: Option<String>,
        /// The model's colour: #rrggbb (sRGB) or r,g,b (linear albedo).
        #[arg(long, value_name = "COLOUR")]
        color: Option<String>,
        /// Shade the facets flat instead of with smoothed normals.
        #[arg(long)]
        flat: bool,
        /// Image size WIDTHxHEIGHT (default 1280x720).
        #[arg(long)]
        resolution: Option<String>,
        /// Samples per pixel (default 16).
        #[arg(long)]
        samples: Option<u32>,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// Skip frames whose files exist and decode (resume).
        #[arg(long)]
        skip_existing: bool,
        /// Quick look: a quarter of the resolution on each side, one sample per pixel.
        #[arg(long)]
        preview: bool,
        /// Print rays per second, time per frame and peak memory.
        #[arg(long)]
        stats: bool,
        /// Write the turntable's scene file here instead of rendering (to edit, then render
        /// with `inbetween render FILE`).
        #[arg(long, value_name = "FILE.toml")]
        save_scene: Option<PathBuf>,
    },
    /// Golden-image tests: render a manifest's tests and compare them with their goldens
    /// (`check`), or write the goldens (`bless`, refused when CI is set).
    Golden {
        #[command(subcommand)]
        action: GoldenCommand,
    },
    /// Compare golden images with new ones: two files, two folders (matched by file name) or
    /// two frame patterns such as frame_####.png (matched by frame number).
    ///
    /// PNGs are compared as their stored sRGB codes (0..1), EXRs as their linear values. A pixel
    /// fails when a channel differs by more than --fail; the image fails when more than
    /// --failpercent of its pixels fail, a value differs by more than --hardfail, a value is NaN
    /// or infinite, or the sizes or channels differ. Exit codes: 0 pass (warnings allowed),
    /// 1 failure (a missing golden included), 2 bad usage or an unreadable file.
    Compare {
        /// The golden image, folder or frame pattern.
        golden: PathBuf,
        /// The new image, folder or frame pattern.
        actual: PathBuf,
        /// A pixel fails when any channel differs by more than this (0.004: one 8-bit code).
        #[arg(long, default_value_t = inbetween::golden::DEFAULT_FAIL)]
        fail: f32,
        /// The image fails when more than this percentage of its pixels fail.
        #[arg(long, default_value_t = 0.0)]
        failpercent: f32,
        /// The image fails when any value differs by more than this (default: infinity).
        #[arg(long)]
        hardfail: Option<f32>,
        /// A pixel warns when any channel differs by more than this (default: --fail's value).
        #[arg(long)]
        warn: Option<f32>,
        /// The image warns when more than this percentage of its pixels warn.
        #[arg(long, default_value_t = 0.0)]
        warnpercent: f32,
        /// Write the difference as a PNG (for folders and patterns: a folder, one image per
        /// failing or warning frame).
        #[arg(long, value_name = "FILE")]
        diff: Option<PathBuf>,
        /// Multiply the difference by this in the --diff image.
        #[arg(long, default_value_t = 16.0)]
        scale: f32,
        /// Write the --diff image as a heat map of each pixel's error relative to --fail.
        #[arg(long)]
        heatmap: bool,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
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

#[derive(Subcommand)]
enum GoldenCommand {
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
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Write goldens for the named tests (default: all): only missing or failing frames
    /// unless --force. Refused when the environment variable CI is set.
    Bless {
        tests: Vec<String>,
        #[arg(long)]
        manifest: Option<PathBuf>,
        /// Only these frames (N, A-B, A-B:STEP, comma lists) of the tests' frames.
        #[arg(long)]
        frames: Option<String>,
        /// Rewrite goldens that still pass.
        #[arg(long)]
        force: bool,
        #[arg(long)]
        threads: Option<usize>,
    },
}

fn golden_plan(action: GoldenCommand) -> Result<GoldenPlan, CliError> {
    let (manifest, tests, action, threads) = match action {
        GoldenCommand::Check {
            tests,
            manifest,
            report,
            threads,
        } => (manifest, tests, GoldenAction::Check { report }, threads),
        GoldenCommand::Bless {
            tests,
            manifest,
            frames,
            force,
            threads,
        } => (
            manifest.unwrap_or_else(|| PathBuf::from(DEFAULT_MANIFEST)),
            tests,
            GoldenAction::Bless { frames, force },
            threads,
        ),
    };
    if threads == Some(0) {
        return Err(CliError::Usage("--threads must be at least 1".into()));
    }
    Ok(GoldenPlan {
        manifest,
        tests,
        action,
        threads,
    })
}

#[derive(Clone, Copy, ValueEnum)]
enum LabelArg {
    Frame,
    File,
    None,
}

#[allow(clippy::too_many_arguments)]
fn sheet_plan(
    frames: Vec<PathBuf>,
    out: PathBuf,
    columns: Option<u32>,
    width: Option<u32>,
    label: LabelArg,
    gap: u32,
    background: Option<String>,
    title: Option<String>,
) -> Result<SheetPlan, CliError> {
    let mut plan = SheetPlan::new(frames, out);
    plan.label = match label {
        LabelArg::Frame => LabelSource::Frame,
        LabelArg::File => LabelSource::File,
        LabelArg::None => LabelSource::None,
    };
    plan.options.columns = columns;
    plan.options.tile_width = width;
    plan.options.gap = gap;
    if let Some(b) = background {
        plan.options.background = cli::sheet::parse_color(&b)?;
    }
    plan.options.title = title;
    Ok(plan)
}

#[derive(Clone, Copy, ValueEnum)]
enum SampleFormatArg {
    Json,
    Csv,
}

#[allow(clippy::too_many_arguments)]
fn render_plan(
    scene: Option<PathBuf>,
    frames: Option<String>,
    shard: Option<String>,
    out: Option<String>,
    resolution: Option<String>,
    samples: Option<u32>,
    threads: Option<usize>,
    format: &[String],
    skip_existing: bool,
    preview: bool,
    stats: bool,
    movie: Option<PathBuf>,
) -> Result<RenderPlan, CliError> {
    let scene = match scene {
        Some(p) => SceneSource::File(p),
        None => SceneSource::BuiltIn,
    };
    let shard = shard
        .map(|s| Shard::parse(&s).map_err(|e| CliError::Usage(format!("--shard: {e}"))))
        .transpose()?;
    let resolution = resolution.map(|r| parse_resolution(&r)).transpose()?;
    let formats = if format.is_empty() {
        None
    } else {
        let mut f = Formats {
            png: false,
            exr: false,
        };
        for name in format {
            match name.as_str() {
                "png" => f.png = true,
                "exr" => f.exr = true,
                other => {
                    return Err(CliError::Usage(format!(
                        "--format: unknown format \"{other}\"; expected png, exr or png,exr"
                    )));
                }
            }
        }
        Some(f)
    };
    if samples == Some(0) {
        return Err(CliError::Usage("--samples must be at least 1".into()));
    }
    Ok(RenderPlan {
        frames,
        shard,
        out,
        resolution,
        samples,
        threads,
        formats,
        skip_existing,
        preview,
        stats,
        progress: true,
        movie,
        ..RenderPlan::new(scene)
    })
}

/// Set by Ctrl-C: the render stops between rows and exits with 130.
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

#[allow(clippy::too_many_arguments)]
fn compare_plan(
    golden: PathBuf,
    actual: PathBuf,
    fail: f32,
    failpercent: f32,
    hardfail: Option<f32>,
    warn: Option<f32>,
    warnpercent: f32,
    diff: Option<PathBuf>,
    scale: f32,
    heatmap: bool,
    json: bool,
) -> Result<ComparePlan, CliError> {
    let thresholds = Thresholds {
        fail,
        fail_percent: failpercent,
        hard_fail: hardfail.unwrap_or(f32::INFINITY),
        warn: warn.unwrap_or(fail),
        warn_percent: warnpercent,
    };
    thresholds.validate().map_err(CliError::Usage)?;
    if heatmap && diff.is_none() {
        return Err(CliError::Usage(
            "--heatmap needs --diff FILE (where to write it)".into(),
        ));
    }
    Ok(ComparePlan {
        thresholds,
        diff,
        scale,
        heatmap,
        json,
        ..ComparePlan::new(golden, actual)
    })
}

fn main() -> ExitCode {
    let args = Args::parse();
    let result = match args.command {
        Command::Render {
            scene,
            frames,
            shard,
            out,
            resolution,
            samples,
            threads,
            format,
            skip_existing,
            preview,
            stats,
            movie,
            sheet,
        } => render_plan(
            scene,
            frames,
            shard,
            out,
            resolution,
            samples,
            threads,
            &format,
            skip_existing,
            preview,
            stats,
            movie,
        )
        .map(|plan| RenderPlan { sheet, ..plan })
        .and_then(|plan| {
            install_ctrlc();
            let stdout = std::io::stdout();
            let mut out = stdout.lock();
            let r = cli::render::render(&plan, &mut out, &CANCEL);
            out.flush()?;
            r
        }),
        Command::Sample {
            scene,
            frames,
            objects,
            format,
        } => {
            let plan = SamplePlan {
                scene,
                frames,
                objects,
                format: match format {
                    SampleFormatArg::Json => SampleFormat::Json,
                    SampleFormatArg::Csv => SampleFormat::Csv,
                },
            };
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            cli::sample::sample(&plan, &mut out).and_then(|()| Ok(out.flush()?))
        }
        Command::Plot {
            scene,
            objects,
            frames,
            out,
            size,
        } => parse_resolution(&size).and_then(|size| {
            let plan = PlotPlan {
                scene,
                objects,
                frames,
                out,
                size,
            };
            let stdout = std::io::stdout();
            let mut stdout = stdout.lock();
            cli::plot::plot(&plan, &mut stdout).and_then(|()| Ok(stdout.flush()?))
        }),
        Command::Sheet {
            frames,
            out,
            columns,
            width,
            label,
            gap,
            background,
            title,
        } => sheet_plan(frames, out, columns, width, label, gap, background, title).and_then(
            |plan| {
                let stdout = std::io::stdout();
                let mut stdout = stdout.lock();
                cli::sheet::sheet(&plan, &mut stdout).and_then(|()| Ok(stdout.flush()?))
            },
        ),
        Command::Turntable {
            model,
            frames,
            out,
            fps,
            elevation,
            background,
            color,
            flat,
            resolution,
            samples,
            threads,
            skip_existing,
            preview,
            stats,
            save_scene,
        } => (|| {
            let mut t = Turntable {
                frames,
                fps,
                elevation_deg: elevation,
                smooth: !flat,
                ..Turntable::default()
            };
            let colour = |flag: &str, v: &str| {
                cli::turntable::parse_colour(v).map_err(|e| CliError::Usage(format!("{flag}: {e}")))
            };
            if let Some(b) = &background {
                t.background = colour("--background", b)?;
            }
            if let Some(c) = &color {
                t.color = colour("--color", c)?;
            }
            if let Some(r) = &resolution {
                t.resolution = parse_resolution(r)?;
            }
            if let Some(n) = samples {
                t.samples = n;
            }
            Ok(TurntablePlan {
                model,
                turntable: t,
                out,
                save_scene,
                threads,
                skip_existing,
                preview,
                stats,
                progress: true,
            })
        })()
        .and_then(|plan| {
            install_ctrlc();
            let stdout = std::io::stdout();
            let mut out = stdout.lock();
            let r = cli::turntable::turntable(&plan, &mut out, &CANCEL);
            out.flush()?;
            r
        }),
        Command::Check { scene } => {
            let stdout = std::io::stdout();
            let mut out = stdout.lock();
            cli::check::check(&CheckPlan { scene }, &mut out).and_then(|()| Ok(out.flush()?))
        }
        Command::Golden { action } => golden_plan(action).and_then(|plan| {
            let stdout = std::io::stdout();
            let mut out = stdout.lock();
            let r = cli::golden::golden(&plan, &mut out);
            out.flush()?;
            r
        }),
        Command::Compare {
            golden,
            actual,
            fail,
            failpercent,
            hardfail,
            warn,
            warnpercent,
            diff,
            scale,
            heatmap,
            json,
        } => compare_plan(
            golden,
            actual,
            fail,
            failpercent,
            hardfail,
            warn,
            warnpercent,
            diff,
            scale,
            heatmap,
            json,
        )
        .and_then(|plan| {
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            let r = cli::compare::compare(&plan, &mut out);
            out.flush()?;
            r
        }),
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
        // A reader that stopped reading (`inbetween sample ... | head`) is not an error.
        Err(CliError::Io(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("inbetween: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
