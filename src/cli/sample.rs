//! `inbetween sample`: the interpolation core's answer per frame and object, without rendering,
//! in the JSON or CSV schema of ARCHITECTURE.md (Contracts, the command line). Also how users debug a scene.
//!
//! JSON: one array of `{"frame": 0, "t": 0.0, "object": "name", "position": [x, y, z],
//! "quat_wxyz": [w, x, y, z] or null, "matrix": [[..], [..], [..]]}` (rows of the upper 3x3 of
//! `world_from_object`). CSV: `frame,t,object,px,py,pz,qw,qx,qy,qz,m00,...,m22`, the quaternion
//! fields empty where JSON has null. Numbers are f64 with full precision (shortest text that
//! reads back to the same double). With `--vertices`, the rows of deformable objects (cloth,
//! rope) add `"vertices": [[x, y, z], ...]`, their particles in world space.

use std::io::Write;
use std::path::PathBuf;

use serde_json::json;

use super::CliError;
use crate::output::sequence::parse_frames;
use crate::scene::diagnostic::did_you_mean;
use crate::scene::{ObjectPose, Scene};

/// The output format of `sample`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SampleFormat {
    Json,
    Csv,
}

/// What `inbetween sample` does (its flags are its plan).
#[derive(Debug, Clone, clap::Args)]
pub struct SamplePlan {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// Frames: N, A-B, A-B:STEP, or a comma list (default: the scene's range).
    #[arg(long)]
    pub frames: Option<String>,
    /// Only this object (repeat for several; default: all, in file order).
    #[arg(long = "object", value_name = "NAME")]
    pub objects: Vec<String>,
    #[arg(long, value_enum, default_value_t = SampleFormat::Json)]
    pub format: SampleFormat,
    /// Add `"vertices": [[x, y, z], ...]` (world space) to the rows of deformable objects
    /// (cloth, rope); JSON only.
    #[arg(long)]
    pub vertices: bool,
}

/// Samples the plan's frames and writes them to `out`.
pub fn sample(plan: &SamplePlan, out: &mut dyn Write) -> Result<(), CliError> {
    if plan.vertices && plan.format != SampleFormat::Json {
        return Err(CliError::Usage(
            "--vertices: only with --format json (a row's vertices are a list)".into(),
        ));
    }
    let scene = Scene::load(&plan.scene)?;
    let range = scene.settings().frames;
    let frames = match &plan.frames {
        Some(spec) => {
            parse_frames(spec, range).map_err(|e| CliError::Usage(format!("--frames: {e}")))?
        }
        None => range.all(),
    };
    let names: Vec<&str> = scene.object_names().collect();
    for wanted in &plan.objects {
        if !names.contains(&wanted.as_str()) {
            let mut msg = format!("--object: the scene has no object named \"{wanted}\"");
            if let Some(m) = did_you_mean(wanted, names.iter().copied()) {
                msg.push_str(&format!("; did you mean \"{m}\"?"));
            }
            return Err(CliError::Usage(msg));
        }
    }
    let keep = |p: &ObjectPose| plan.objects.is_empty() || plan.objects.contains(&p.name);
    match plan.format {
        SampleFormat::Json => {
            let mut rows = Vec::new();
            for &frame in &frames {
                let t = scene.time_of(frame);
                let vertices = if plan.vertices {
                    scene.vertices(frame)
                } else {
                    Vec::new()
                };
                for (i, p) in scene.poses(frame)?.iter().enumerate() {
                    if !keep(p) {
                        continue;
                    }
                    let mut row = json_row(frame, t, p);
                    if let Some((_, v)) = vertices.iter().find(|(k, _)| *k == i) {
                        let list: Vec<[f64; 3]> = v.iter().map(|p| p.to_array()).collect();
                        row["vertices"] = json!(list);
                    }
                    rows.push(row);
                }
            }
            serde_json::to_writer_pretty(&mut *out, &rows).map_err(std::io::Error::other)?;
            writeln!(out)?;
        }
        SampleFormat::Csv => {
            writeln!(out, "{}", CSV_HEADER)?;
            for &frame in &frames {
                let t = scene.time_of(frame);
                for p in scene.poses(frame)?.iter().filter(|p| keep(p)) {
                    writeln!(out, "{}", csv_row(frame, t, p))?;
                }
            }
        }
    }
    Ok(())
}

/// The CSV columns, ARCHITECTURE.md (Contracts, the command line).
pub const CSV_HEADER: &str =
    "frame,t,object,px,py,pz,qw,qx,qy,qz,m00,m01,m02,m10,m11,m12,m20,m21,m22";

fn rows_of(p: &ObjectPose) -> [[f64; 3]; 3] {
    let m = p.world_from_object.matrix3;
    // glam stores columns; the schema writes rows.
    [
        [m.x_axis.x, m.y_axis.x, m.z_axis.x],
        [m.x_axis.y, m.y_axis.y, m.z_axis.y],
        [m.x_axis.z, m.y_axis.z, m.z_axis.z],
    ]
}

fn json_row(frame: u64, t: f64, p: &ObjectPose) -> serde_json::Value {
    let pos = p.world_from_object.translation;
    json!({
        "frame": frame,
        "t": t,
        "object": p.name,
        "position": [pos.x, pos.y, pos.z],
        "quat_wxyz": p.rotation.map(|q| [q.w, q.x, q.y, q.z]),
        "matrix": rows_of(p),
    })
}

fn csv_field(name: &str) -> String {
    if name.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", name.replace('"', "\"\""))
    } else {
        name.to_owned()
    }
}

fn csv_row(frame: u64, t: f64, p: &ObjectPose) -> String {
    let pos = p.world_from_object.translation;
    let mut s = format!(
        "{frame},{t:?},{},{:?},{:?},{:?}",
        csv_field(&p.name),
        pos.x,
        pos.y,
        pos.z
    );
    match p.rotation {
        Some(q) => s.push_str(&format!(",{:?},{:?},{:?},{:?}", q.w, q.x, q.y, q.z)),
        None => s.push_str(",,,,"),
    }
    for row in rows_of(p) {
        for v in row {
            s.push_str(&format!(",{v:?}"));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DAffine3, DMat3, DQuat, DVec3};

    #[test]
    fn csv_rows_follow_the_header_and_quote_names() {
        let p = ObjectPose {
            name: "a,b".into(),
            world_from_object: DAffine3::from_mat3_translation(
                DMat3::from_quat(DQuat::from_rotation_z(0.5)),
                DVec3::new(1.0, 2.0, 3.0),
            ),
            rotation: Some(DQuat::from_rotation_z(0.5)),
        };
        let row = csv_row(3, 0.125, &p);
        assert!(row.starts_with("3,0.125,\"a,b\",1.0,2.0,3.0,"), "{row}");
        // 19 columns, the name counting once.
        let unquoted = row.replace("\"a,b\"", "x");
        assert_eq!(unquoted.split(',').count(), CSV_HEADER.split(',').count());
        // Row 0 of Rz(0.5) is [cos, -sin, 0].
        let fields: Vec<f64> = unquoted
            .split(',')
            .skip(10)
            .map(|f| f.parse().unwrap())
            .collect();
        assert_eq!(fields[0], 0.5f64.cos());
        assert_eq!(fields[1], -(0.5f64.sin()));
        let none = ObjectPose {
            rotation: None,
            ..p
        };
        assert!(csv_row(0, 0.0, &none).contains(",3.0,,,,,"));
    }

    #[test]
    fn json_rows_have_the_schema_fields() {
        let p = ObjectPose {
            name: "o".into(),
            world_from_object: DAffine3::IDENTITY,
            rotation: None,
        };
        let v = json_row(2, 0.5, &p);
        assert_eq!(v["frame"], 2);
        assert_eq!(v["t"], 0.5);
        assert!(v["quat_wxyz"].is_null());
        assert_eq!(v["matrix"][1][1], 1.0);
        assert_eq!(v["position"].as_array().unwrap().len(), 3);
    }
}
