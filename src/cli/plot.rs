//! `inbetween plot`: each named object's angular speed, angle from its first plotted
//! orientation and angular acceleration (with `∫|α|² dt` in the legend) over the frames, drawn as an SVG or a PNG ([`crate::output::plot`]; the format
//! is the `--out` file's extension) — the lecture's
//! point that interpolating along the chord (nlerp, matrix lerp) speeds up in the middle of a
//! segment while slerp does not.
//!
//! The orientation at a frame is the pose's rotation or, for a matrix that is not one (matrix
//! lerp), the nearest rotation of its 3x3, so every mode plots. The scene can be sampled at
//! frames only, so the speed is the angle between consecutive listed frames over their time
//! step, plotted at the midpoint time; the acceleration is the change of the world angular
//! velocity `2 log(q₁ q₀⁻¹) / Δt` between consecutive steps over the time between their
//! midpoints (its magnitude is the body frame's too), plotted at the middle frame, and
//! `∫|α|² dt` is its sum times that time (a velocity that jumps at a key, as slerp's does,
//! shows as a spike of about `Δω / Δt`, and its energy grows with the frame rate).

use std::io::Write;
use std::path::PathBuf;

use glam::DQuat;

use super::CliError;
use crate::interp::rotation::{angle_between, nearest_rotation};
use crate::output::plot::{PlotCurves, PlotError, write_plot_png, write_plot_svg};
use crate::output::sequence::parse_frames;
use crate::scene::Scene;
use crate::scene::diagnostic::did_you_mean;

/// What `inbetween plot` does (its flags are its plan).
#[derive(Debug, Clone, clap::Args)]
pub struct PlotPlan {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// An object to plot (repeat for several; at least one).
    #[arg(long = "object", value_name = "NAME", required = true)]
    pub objects: Vec<String>,
    /// Frames: N, A-B, A-B:STEP, or a comma list (default: the scene's range).
    #[arg(long)]
    pub frames: Option<String>,
    /// The file to write: .svg or .png.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// The plot's size, WIDTHxHEIGHT pixels (200 to 8192 a side).
    #[arg(long, value_name = "WIDTHxHEIGHT", default_value = "960x720", value_parser = super::args::parse_size)]
    pub size: (u32, u32),
}

/// Checks the plan, samples the curves, writes the SVG or PNG and prints one line about it to
/// `out`.
pub fn plot(plan: &PlotPlan, out: &mut dyn Write) -> Result<(), CliError> {
    let ext = plan
        .out
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let write = match ext.as_str() {
        "svg" => write_plot_svg,
        "png" => write_plot_png,
        _ => {
            return Err(CliError::Usage(format!(
                "--out {}: a plot is written as .svg or .png",
                plan.out.display()
            )));
        }
    };
    let usage = |e: PlotError| CliError::Usage(format!("--size: {e}"));
    // Refuse a bad size before sampling the scene.
    crate::output::plot::check_plot_size(plan.size).map_err(usage)?;
    let scene = Scene::load(&plan.scene)?;
    let curves = sample_curves(&scene, &plan.objects, plan.frames.as_deref())?;
    let title = format!(
        "{}: angular speed, angle from the first frame, angular acceleration",
        plan.scene.file_name().map_or_else(
            || plan.scene.display().to_string(),
            |n| n.to_string_lossy().into_owned()
        )
    );
    write(&plan.out, &title, &curves, plan.size).map_err(|e| CliError::Failed(e.to_string()))?;
    writeln!(
        out,
        "wrote {} ({} object{}, {} frames)",
        plan.out.display(),
        curves.len(),
        if curves.len() == 1 { "" } else { "s" },
        curves.first().map_or(0, |c| c.angle.len())
    )?;
    Ok(())
}

/// The curves of `objects` (in that order) over the `frames` list (default: the scene's range).
pub fn sample_curves(
    scene: &Scene,
    objects: &[String],
    frames: Option<&str>,
) -> Result<Vec<PlotCurves>, CliError> {
    if objects.is_empty() {
        return Err(CliError::Usage("--object: name at least one object".into()));
    }
    let names: Vec<&str> = scene.object_names().collect();
    for wanted in objects {
        if !names.contains(&wanted.as_str()) {
            let mut msg = format!("--object: the scene has no object named \"{wanted}\"");
            if let Some(m) = did_you_mean(wanted, names.iter().copied()) {
                msg.push_str(&format!("; did you mean \"{m}\"?"));
            }
            return Err(CliError::Usage(msg));
        }
    }
    let range = scene.settings().frames;
    let frames = match frames {
        Some(spec) => {
            parse_frames(spec, range).map_err(|e| CliError::Usage(format!("--frames: {e}")))?
        }
        None => range.all(),
    };
    // rotations[i] = (t, q) per frame of object i.
    let mut rotations: Vec<Vec<(f64, DQuat)>> =
        vec![Vec::with_capacity(frames.len()); objects.len()];
    for &frame in &frames {
        let t = scene.time_of(frame);
        let poses = scene.poses(frame)?;
        for (i, wanted) in objects.iter().enumerate() {
            let pose = poses
                .iter()
                .find(|p| &p.name == wanted)
                .expect("names checked above");
            let q = match pose.rotation {
                Some(q) => q,
                None => nearest_rotation(&pose.world_from_object.matrix3).ok_or_else(|| {
                    CliError::Failed(format!(
                        "frame {frame}: object \"{wanted}\" has a non-finite matrix"
                    ))
                })?,
            };
            rotations[i].push((t, q));
        }
    }
    Ok(objects
        .iter()
        .zip(&rotations)
        .map(|(name, rs)| curves_of(name, rs))
        .collect())
}

/// Speed between consecutive samples (at the midpoint time) and angle from the first sample.
fn curves_of(name: &str, rs: &[(f64, DQuat)]) -> PlotCurves {
    let speed = rs
        .windows(2)
        .filter(|w| w[1].0 > w[0].0)
        .map(|w| {
            let (t0, q0) = w[0];
            let (t1, q1) = w[1];
            (
                0.5 * (t0 + t1),
                angle_between(q0, q1).to_degrees() / (t1 - t0),
            )
        })
        .collect();
    // World angular velocities between consecutive samples, at their midpoints.
    let omega: Vec<(f64, glam::DVec3)> = rs
        .windows(2)
        .filter(|w| w[1].0 > w[0].0)
        .map(|w| {
            let (t0, q0) = w[0];
            let (t1, q1) = w[1];
            (
                0.5 * (t0 + t1),
                2.0 * crate::interp::quat::log(q1 * q0.conjugate()) / (t1 - t0),
            )
        })
        .collect();
    let alpha: Vec<(f64, f64, f64)> = omega
        .windows(2)
        .map(|w| {
            let dt = w[1].0 - w[0].0;
            let a = (w[1].1 - w[0].1).length() / dt;
            (0.5 * (w[0].0 + w[1].0), a, dt)
        })
        .collect();
    let energy = (!alpha.is_empty()).then(|| alpha.iter().map(|&(_, a, dt)| a * a * dt).sum());
    let acceleration = alpha.iter().map(|&(t, a, _)| (t, a.to_degrees())).collect();
    let angle = match rs.first() {
        Some(&(_, first)) => rs
            .iter()
            .map(|&(t, q)| (t, angle_between(first, q).to_degrees()))
            .collect(),
        None => Vec::new(),
    };
    PlotCurves {
        name: name.to_owned(),
        speed,
        angle,
        acceleration,
        energy,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::plot::tests::has_text;
    use std::path::Path;

    /// Two objects between the same two keys 170 degrees apart, one nlerp, one slerp, and one
    /// matrix lerp (not a rotation in between: it plots through the nearest rotation).
    const SCENE: &str = r#"
[render]
resolution = [32, 18]
fps = 10
frames = [0, 30]
samples = 1
[camera]
position = [0, 2, 8]
look_at = [0, 0, 0]

[[objects]]
name = "chord"
[objects.rotate]
interpolate = "nlerp"
keys = [
  { t = 0.0, quat_wxyz = [1.0, 0.0, 0.0, 0.0] },
  { t = 3.0, axis_deg = [0.0, 0.0, -1.0], angle_deg = 170.0 },
]

[[objects]]
name = "arc"
[objects.rotate]
interpolate = "slerp"
keys = [
  { t = 0.0, quat_wxyz = [1.0, 0.0, 0.0, 0.0] },
  { t = 3.0, axis_deg = [0.0, 0.0, -1.0], angle_deg = 170.0 },
]
"#;

    fn scene() -> Scene {
        Scene::from_text(SCENE, Path::new("test.toml")).unwrap()
    }

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn slerp_turns_evenly_and_nlerp_speeds_up_in_the_middle() {
        let curves = sample_curves(&scene(), &names(&["chord", "arc"]), None).unwrap();
        assert_eq!(curves.len(), 2);
        let (chord, arc) = (&curves[0], &curves[1]);
        assert_eq!(arc.angle.len(), 31);
        assert_eq!(arc.speed.len(), 30);
        // slerp: 170 degrees in 3 s, constant.
        let expected = 170.0 / 3.0;
        for &(t, v) in &arc.speed {
            assert!(((v - expected) / expected).abs() < 1e-6, "t = {t}: {v}");
        }
        assert!((arc.speed[0].0 - 0.05).abs() < 1e-12);
        // nlerp: faster in the middle than at the ends by more than 20 %.
        let mid = chord.speed[chord.speed.len() / 2].1;
        let first = chord.speed[0].1;
        let last = chord.speed[chord.speed.len() - 1].1;
        assert!(
            mid > 1.2 * first && mid > 1.2 * last,
            "{first} {mid} {last}"
        );
        // slerp between two keys turns at a constant rate: no acceleration, no energy; nlerp's
        // rate changes.
        assert_eq!(arc.acceleration.len(), 29);
        assert!(
            arc.acceleration.iter().all(|&(_, a)| a < 1e-6),
            "{:?}",
            arc.acceleration
        );
        assert!(arc.energy.unwrap() < 1e-12);
        assert!(chord.energy.unwrap() > 1e-3, "{:?}", chord.energy);
        // Both end 170 degrees from where they started.
        for c in &curves {
            assert_eq!(c.angle[0], (0.0, 0.0));
            assert!((c.angle[30].1 - 170.0).abs() < 1e-9, "{}", c.angle[30].1);
        }
    }

    /// The shipped scene's plot: between its keys (0.25 s and 3.25 s, 170 degrees), slerp's
    /// speed is flat within 1 % and nlerp's is not.
    #[test]
    fn the_shipped_speed_scene_plots_flat_slerp_and_uneven_nlerp() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lerp_vs_slerp_speed.toml");
        let scene = Scene::load(&path).unwrap();
        let curves = sample_curves(&scene, &names(&["nlerp", "slerp"]), None).unwrap();
        let between = |c: &PlotCurves| -> Vec<f64> {
            c.speed
                .iter()
                .filter(|(t, _)| *t > 0.25 && *t < 3.25)
                .map(|p| p.1)
                .collect()
        };
        let spread = |v: &[f64]| {
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            ((hi - mean).max(mean - lo) / mean, mean)
        };
        let (nlerp, slerp) = (between(&curves[0]), between(&curves[1]));
        assert!(slerp.len() > 60, "{} samples", slerp.len());
        let (slerp_spread, slerp_mean) = spread(&slerp);
        assert!(
            slerp_spread < 0.01,
            "slerp's speed varies by {slerp_spread}"
        );
        assert!(
            (slerp_mean - 170.0 / 3.0).abs() < 0.01 * 170.0 / 3.0,
            "{slerp_mean}"
        );
        let (nlerp_spread, _) = spread(&nlerp);
        assert!(
            nlerp_spread > 0.2,
            "nlerp's speed varies by only {nlerp_spread}"
        );
    }

    /// The minimal-acceleration scene between its first and last key (frames 6 to 78): the
    /// energy from the frames orders the four curves as the theory does.
    #[test]
    fn minimal_acceleration_bends_least_in_the_shipped_scene() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/minimal_acceleration.toml");
        let scene = Scene::load(&path).unwrap();
        let curves = sample_curves(
            &scene,
            &names(&["slerp", "squad", "spline", "minimal"]),
            Some("6-78"),
        )
        .unwrap();
        let e: Vec<f64> = curves.iter().map(|c| c.energy.unwrap()).collect();
        assert!(e[3] < e[2] && e[2] < e[1] && e[1] < e[0], "{e:?}");
    }

    #[test]
    fn frames_lists_and_bad_names() {
        let s = scene();
        let curves = sample_curves(&s, &names(&["arc"]), Some("0-30:10")).unwrap();
        assert_eq!(curves[0].angle.len(), 4);
        // 1 s steps: still 170/3 degrees per second, at t = 0.5, 1.5, 2.5.
        assert_eq!(
            curves[0].speed.iter().map(|p| p.0).collect::<Vec<_>>(),
            vec![0.5, 1.5, 2.5]
        );
        assert!((curves[0].speed[1].1 - 170.0 / 3.0).abs() < 1e-9);
        let err = sample_curves(&s, &names(&["arcc"]), None).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("did you mean \"arc\""), "{err}");
        let err = sample_curves(&s, &[], None).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        let err = sample_curves(&s, &names(&["arc"]), Some("99")).unwrap_err();
        assert_eq!(err.exit_code(), 2);
    }

    #[test]
    fn the_command_refuses_other_formats_and_writes_svg_and_png() {
        let dir = std::env::temp_dir().join(format!("inbetween-plot-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let scene_path = dir.join("s.toml");
        std::fs::write(&scene_path, SCENE).unwrap();
        let mut plan = PlotPlan {
            scene: scene_path,
            objects: names(&["chord", "arc"]),
            frames: None,
            out: dir.join("x.jpg"),
            size: crate::output::plot::PLOT_SIZE,
        };
        let err = plot(&plan, &mut Vec::new()).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains(".svg or .png"), "{err}");
        plan.out = dir.join("x.png");
        plan.size = (10, 10);
        let err = plot(&plan, &mut Vec::new()).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("--size"), "{err}");
        plan.size = (320, 240);
        plot(&plan, &mut Vec::new()).unwrap();
        let png = ::image::open(&plan.out).unwrap();
        assert_eq!((png.width(), png.height()), (320, 240));
        plan.size = crate::output::plot::PLOT_SIZE;
        plan.out = dir.join("curves.svg");
        let mut said = Vec::new();
        plot(&plan, &mut said).unwrap();
        let text = std::fs::read_to_string(&plan.out).unwrap();
        plan.out = dir.join("missing").join("c.svg");
        let err = plot(&plan, &mut Vec::new()).unwrap_err();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(err.exit_code(), 1);
        assert!(text.trim_start().starts_with("<svg"));
        assert!(has_text(&text, "chord") && has_text(&text, "arc"));
        assert!(
            String::from_utf8(said)
                .unwrap()
                .contains("2 objects, 31 frames")
        );
    }
}
