//! `inbetween interp`: prints a rotation track's samples: the interpolation core at work before any scene
//! or renderer is involved, and the lecture's comparison of modes in a table.

use std::fmt::Write as _;
use std::io::Write;

use glam::{DVec3, DVec4};

use super::CliError;
use crate::interp::euler::EulerSeq;
use crate::interp::rotation::{
    angle_between, is_rotation, mat_to_rows, quat_from_axis_angle, quat_from_mat,
};
use crate::interp::rotation_curve::{Orientation, RotationCurve, RotationKey, RotationMode};
use crate::interp::track::Track;

/// Output format of `interp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TableFormat {
    Table,
    Csv,
    Json,
}

/// What `inbetween interp` does.
#[derive(Debug, Clone)]
pub struct InterpPlan {
    pub modes: Vec<RotationMode>,
    /// `(time, key)` pairs; at least one.
    pub keys: Vec<(f64, RotationKey)>,
    /// The Euler sequence of the `euler` mode.
    pub order: EulerSeq,
    /// Number of intervals between the first and last key time (samples = steps + 1).
    pub steps: usize,
    pub format: TableFormat,
}

/// `inbetween interp`'s flags.
#[derive(Debug, clap::Args)]
pub struct InterpArgs {
    #[arg(long, default_value = "slerp", value_delimiter = ',', help = mode_help())]
    pub mode: Vec<String>,
    /// A key: T:axis=X,Y,Z:angle=DEG, T:euler=A,B,C[:order=XYZ] (degrees) or T:quat=W,X,Y,Z.
    #[arg(long = "key", value_name = "KEY")]
    pub keys: Vec<String>,
    /// The Euler sequence of the euler mode (scipy's names: XYZ intrinsic, xyz extrinsic).
    #[arg(long, default_value = "XYZ")]
    pub order: String,
    /// Intervals between the first and last key time (1 to 1000000).
    #[arg(long, default_value_t = 8)]
    pub steps: usize,
    #[arg(long, value_enum, default_value_t = TableFormat::Table)]
    pub format: TableFormat,
}

/// `--mode`'s help, listing the modes the interpolation core has.
fn mode_help() -> String {
    let names: Vec<&str> = RotationMode::ALL.iter().map(|m| m.name()).collect();
    format!(
        "Interpolation modes, comma separated, or \"all\": {}",
        names.join(", ")
    )
}

impl InterpArgs {
    /// The plan the flags ask for.
    ///
    /// # Errors
    ///
    /// [`CliError::Usage`] for an unknown mode (the message lists them), a bad key or order,
    /// or a step count out of range.
    pub fn plan(self) -> Result<InterpPlan, CliError> {
        let modes = if self.mode.iter().any(|m| m == "all") {
            RotationMode::ALL.to_vec()
        } else {
            self.mode
                .iter()
                .map(|m| {
                    m.parse::<RotationMode>()
                        .map_err(|e| CliError::Usage(format!("--mode: {e}")))
                })
                .collect::<Result<_, _>>()?
        };
        let order: EulerSeq = self
            .order
            .parse()
            .map_err(|e| CliError::Usage(format!("--order: {e}")))?;
        let keys = if self.keys.is_empty() {
            lecture_keys()
        } else {
            self.keys
                .iter()
                .map(|k| parse_key(k))
                .collect::<Result<_, _>>()?
        };
        if self.steps == 0 || self.steps > 1_000_000 {
            return Err(CliError::Usage(
                "--steps must be between 1 and 1000000".into(),
            ));
        }
        Ok(InterpPlan {
            modes,
            keys,
            order,
            steps: self.steps,
            format: self.format,
        })
    }
}

/// The lecture's example: from the identity to 120° about (1, 1, 1) over 4 seconds (the same
/// rotation as 90° about z then 90° about the fixed y axis).
pub fn lecture_keys() -> Vec<(f64, RotationKey)> {
    let q = quat_from_axis_angle(DVec3::ONE, 120f64.to_radians()).expect("non-zero axis");
    vec![
        (0.0, RotationKey::Quat(glam::DQuat::IDENTITY)),
        (4.0, RotationKey::Quat(q)),
    ]
}

/// Parses a key written `T:axis=X,Y,Z:angle=DEG`, `T:euler=A,B,C[:order=SEQ]` (degrees) or
/// `T:quat=W,X,Y,Z`.
pub fn parse_key(spec: &str) -> Result<(f64, RotationKey), CliError> {
    let bad = |why: &str| {
        CliError::Usage(format!(
            "bad key \"{spec}\": {why}; expected T:axis=X,Y,Z:angle=DEG, T:euler=A,B,C[:order=XYZ] or T:quat=W,X,Y,Z"
        ))
    };
    let mut parts = spec.split(':');
    let t: f64 = parts
        .next()
        .and_then(|s| s.trim().parse().ok())
        .filter(|t: &f64| t.is_finite())
        .ok_or_else(|| bad("the time is not a finite number"))?;
    let (mut axis, mut angle, mut euler, mut order, mut quat) = (None, None, None, None, None);
    for part in parts {
        let (name, value) = part
            .split_once('=')
            .ok_or_else(|| bad(&format!("\"{part}\" is not name=value")))?;
        let numbers = || -> Result<Vec<f64>, CliError> {
            value
                .split(',')
                .map(|x| x.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| bad(&format!("\"{value}\" is not a list of finite numbers")))
        };
        let three = |v: Vec<f64>| -> Result<DVec3, CliError> {
            (v.len() == 3)
                .then(|| DVec3::new(v[0], v[1], v[2]))
                .ok_or_else(|| bad(&format!("{name} takes 3 numbers")))
        };
        match name.trim() {
            "axis" => axis = Some(three(numbers()?)?),
            "angle" => {
                let v = numbers()?;
                angle = Some(
                    *v.first()
                        .filter(|_| v.len() == 1)
                        .ok_or_else(|| bad("angle takes 1 number"))?,
                );
            }
            "euler" => euler = Some(three(numbers()?)?),
            "order" => order = Some(value.parse::<EulerSeq>().map_err(|e| bad(&e.to_string()))?),
            "quat" => {
                let v = numbers()?;
                if v.len() != 4 {
                    return Err(bad("quat takes 4 numbers, w first"));
                }
                quat = Some(glam::DQuat::from_xyzw(v[1], v[2], v[3], v[0]));
            }
            other => return Err(bad(&format!("unknown field \"{other}\""))),
        }
    }
    let key = match (axis, angle, euler, quat) {
        (Some(axis), Some(angle), None, None) => RotationKey::Quat(
            quat_from_axis_angle(axis, angle.to_radians()).map_err(|e| bad(&e.to_string()))?,
        ),
        (None, None, Some(e), None) => RotationKey::Euler {
            seq: order.unwrap_or_default(),
            angles: e * std::f64::consts::PI / 180.0,
        },
        (None, None, None, Some(q)) => {
            if q.length() == 0.0 {
                return Err(bad("the quaternion has zero length"));
            }
            RotationKey::Quat(q.normalize())
        }
        _ => return Err(bad("give exactly one of axis+angle, euler or quat")),
    };
    Ok((t, key))
}

/// One row of `interp`'s output.
struct Row {
    mode: RotationMode,
    t: f64,
    orientation: Orientation,
    angle_from_first: Option<f64>,
}

/// Runs `inbetween interp`: samples each mode's track and prints the samples.
pub fn interp(plan: &InterpPlan, out: &mut dyn Write) -> Result<(), CliError> {
    if plan.keys.is_empty() {
        return Err(CliError::Usage("give at least one key".into()));
    }
    let mut keys = plan.keys.clone();
    keys.sort_by(|a, b| a.0.total_cmp(&b.0));
    let times: Vec<f64> = keys.iter().map(|k| k.0).collect();
    let values: Vec<RotationKey> = keys.iter().map(|k| k.1).collect();
    let first = values[0]
        .to_quat()
        .map_err(|e| CliError::Usage(format!("key 0: {e}")))?;
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let steps = plan.steps.max(1);

    let mut rows = Vec::new();
    for &mode in &plan.modes {
        let curve = RotationCurve::new(mode, &times, &values, plan.order)
            .map_err(|e| CliError::Usage(format!("{mode}: {e}")))?;
        let track = Track::new(&times, curve).map_err(|e| CliError::Usage(e.to_string()))?;
        for i in 0..=steps {
            let t = t0 + (t1 - t0) * i as f64 / steps as f64;
            let orientation = track.sample(t);
            rows.push(Row {
                mode,
                t,
                orientation,
                angle_from_first: rotation_of(&orientation).map(|q| angle_between(first, q)),
            });
        }
    }
    let text = match plan.format {
        TableFormat::Table => table(&rows),
        TableFormat::Csv => csv(&rows),
        TableFormat::Json => json(&rows),
    };
    out.write_all(text.as_bytes())?;
    Ok(())
}

/// The rotation of an orientation: its quaternion, or for a linear map that happens to be a
/// rotation (matrix-lerp at its keys), the quaternion of that matrix.
fn rotation_of(o: &Orientation) -> Option<glam::DQuat> {
    o.quat().or_else(|| {
        let m = o.matrix();
        is_rotation(&m, 1e-9).then(|| quat_from_mat(&m))
    })
}

fn wxyz(o: &Orientation) -> Option<[f64; 4]> {
    rotation_of(o).map(|q| {
        let q = if q.w < 0.0 { -q } else { q };
        let v = DVec4::from(q);
        [v.w, v.x, v.y, v.z]
    })
}

fn table(rows: &[Row]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<12} {:>8}  {:>36}  {:>10}  {:>7}  rotation",
        "mode", "t", "quat_wxyz", "angle_deg", "det"
    );
    for r in rows {
        let m = r.orientation.matrix();
        let q = wxyz(&r.orientation)
            .map(|q| format!("[{:+.5}, {:+.5}, {:+.5}, {:+.5}]", q[0], q[1], q[2], q[3]))
            .unwrap_or_else(|| "-".into());
        let angle = r
            .angle_from_first
            .map(|a| format!("{:.4}", a.to_degrees()))
            .unwrap_or_else(|| "-".into());
        let _ = writeln!(
            s,
            "{:<12} {:>8.4}  {:>36}  {:>10}  {:>7.4}  {}",
            r.mode.name(),
            r.t,
            q,
            angle,
            m.determinant(),
            if is_rotation(&m, 1e-9) { "yes" } else { "no" }
        );
    }
    s
}

fn csv(rows: &[Row]) -> String {
    let mut s =
        String::from("mode,t,qw,qx,qy,qz,angle_deg,det,m00,m01,m02,m10,m11,m12,m20,m21,m22\n");
    for r in rows {
        let m = r.orientation.matrix();
        let q = wxyz(&r.orientation)
            .map(|q| q.map(|x| x.to_string()).join(","))
            .unwrap_or_else(|| ",,,".into());
        let angle = r
            .angle_from_first
            .map(|a| a.to_degrees().to_string())
            .unwrap_or_default();
        let entries: Vec<String> = mat_to_rows(&m)
            .iter()
            .flatten()
            .map(|x| x.to_string())
            .collect();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            r.mode.name(),
            r.t,
            q,
            angle,
            m.determinant(),
            entries.join(",")
        );
    }
    s
}

fn json(rows: &[Row]) -> String {
    let values: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            let m = r.orientation.matrix();
            serde_json::json!({
                "mode": r.mode.name(),
                "t": r.t,
                "quat_wxyz": wxyz(&r.orientation),
                "angle_deg": r.angle_from_first.map(f64::to_degrees),
                "matrix": mat_to_rows(&m),
                "det": m.determinant(),
            })
        })
        .collect();
    let mut s = serde_json::to_string_pretty(&values).unwrap_or_default();
    s.push('\n');
    s
}
