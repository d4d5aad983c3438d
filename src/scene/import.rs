//! `[[imports]]`: a BVH motion-capture file turned into scene objects, as file types the
//! ordinary loader then checks and compiles, so an imported joint is an object like any other
//! (`sample` prints it, `plot` draws it, captions and parents may name it).
//!
//! - Every joint is an empty named `NAME/joint`, parented like the hierarchy (the roots on the
//!   import's `parent`, else the world); every End Site an empty `NAME/joint/end`.
//! - `translate` is the joint's `OFFSET` plus its position channels, times `scale`: a `linear`
//!   vector track over the mocap frames where the joint has position channels, else a constant.
//! - `rotate` is a rotation track with one key per mocap frame. In every mode but `euler` a key
//!   is the quaternion of the channels composed intrinsically in their listed order
//!   (`Zrotation Xrotation Yrotation` at `(a, b, c)`: `R_z(a) R_x(b) R_y(c)`, `import::bvh_pose`);
//!   with `interpolate = "euler"` the keys are the raw channel angles, as written, in the
//!   intrinsic sequence the channels spell (`"ZXY"`), so the Euler lerp runs on the data.
//! - Mocap frame `i` is at `t = start + i · frame_time / speed`; before the first and after the
//!   last frame the tracks hold (times clamp at the ends).
//! - `skeleton = true` adds a bone per joint→child (End Sites included): an object
//!   `NAME/child/bone` (`NAME/joint/end/bone`) under the joint, a cone from the joint (its base,
//!   radius [`BONE_RADIUS`] × the bone's length) to the child (its apex), in `material`
//!   (default [`STICK_FIGURE`], added to the scene unless it defines a material of that name).
//!
//! [`objects_toml`] writes the same objects as scene text (`inbetween import --save-scene`).

use std::fmt::Write as _;
use std::path::Path;

use glam::{DQuat, DVec3};
use thiserror::Error;

use super::file::{ImportFile, MaterialFile, ObjectFile, ShapeFile};
use super::value::{
    KeyFile, OrientationFile, RotationFile, RotationKeyFile, RotationTrackFile, ScalarFile,
    TrackFile, VectorFile,
};
use crate::import::bvh::{self, Bvh, BvhError};
use crate::import::bvh_pose::{
    EulerChannelsError, euler_deg, euler_sequence, has_position, has_rotation, local_rotation,
    local_translation,
};
use crate::interp::rotation_curve::RotationMode;

/// The material of the bones unless the import names another.
pub const STICK_FIGURE: &str = "stick-figure";
/// A bone cone's base radius as a fraction of its length.
pub const BONE_RADIUS: f64 = 0.08;
/// Bones shorter than this (scene units, after `scale`) are not drawn.
pub const MIN_BONE: f64 = 1e-4;
/// The rotation mode of an import that does not say.
pub const DEFAULT_INTERPOLATE: RotationMode = RotationMode::Slerp;
/// The smallest time between two mocap frames after `speed`, seconds (the scene's key limit).
pub const MIN_FRAME_STEP: f64 = 1e-6;

/// Why an import could not be turned into objects; `key` is the import's key at fault.
#[derive(Debug, Error)]
pub enum ImportError {
    #[error("{0}")]
    Bvh(#[from] BvhError),
    #[error("{message}")]
    Key { key: &'static str, message: String },
    #[error("interpolate = \"euler\": {0}")]
    Euler(#[from] EulerChannelsError),
}

impl ImportError {
    /// The import's key the error is about (`path` for the file itself).
    pub fn key(&self) -> &'static str {
        match self {
            ImportError::Bvh(_) => "path",
            ImportError::Key { key, .. } => key,
            ImportError::Euler(_) => "interpolate",
        }
    }
}

/// The objects (and the shipped material, when the bones use it) of one import.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    pub objects: Vec<ObjectFile>,
    /// `(name, material)`: [`STICK_FIGURE`] when bones are drawn in it.
    pub materials: Vec<(String, MaterialFile)>,
}

/// The shipped stick-figure material: a warm matte ochre with a soft highlight.
pub fn stick_figure_material() -> MaterialFile {
    MaterialFile {
        albedo: Some(VectorFile::Constant(vec![0.85, 0.6, 0.22])),
        specular: Some(ScalarFile::Constant(0.25)),
        shininess: Some(ScalarFile::Constant(40.0)),
        ..MaterialFile::default()
    }
}

fn key_err(key: &'static str, message: impl Into<String>) -> ImportError {
    ImportError::Key {
        key,
        message: message.into(),
    }
}

fn empty(name: String, parent: Option<String>) -> ObjectFile {
    ObjectFile {
        name,
        shape: None,
        material: None,
        parent,
        translate: None,
        rotate: None,
        scale: None,
        visible: None,
        body: None,
        collider: None,
        emitter: None,
        cloth: None,
    }
}

fn vec3(v: DVec3) -> Vec<f64> {
    vec![v.x, v.y, v.z]
}

fn quat(q: DQuat) -> OrientationFile {
    OrientationFile::Quat {
        quat_wxyz: vec![q.w, q.x, q.y, q.z],
    }
}

/// Reads the import's file (relative to `scene_dir`) and makes its objects.
///
/// # Errors
///
/// The file cannot be read or parsed, an option is out of range, or `interpolate = "euler"`
/// meets a joint whose rotation channels are not one Euler sequence.
pub fn expand(imp: &ImportFile, scene_dir: &Path) -> Result<Imported, ImportError> {
    let path = scene_dir.join(&imp.path);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("bvh") {
        return Err(key_err(
            "path",
            format!("\"{}\": imports read BVH files (.bvh)", imp.path),
        ));
    }
    let bvh = bvh::read(&path)?;
    objects(&bvh, imp)
}

/// The objects of a parsed BVH under the import's options.
///
/// # Errors
///
/// As [`expand`], but for the file.
pub fn objects(bvh: &Bvh, imp: &ImportFile) -> Result<Imported, ImportError> {
    if imp.name.trim().is_empty() {
        return Err(key_err("name", "an import needs a non-empty name"));
    }
    let mode = match &imp.interpolate {
        None => DEFAULT_INTERPOLATE,
        Some(s) => s.parse::<RotationMode>().map_err(|_| {
            key_err(
                "interpolate",
                format!(
                    "\"{s}\" is not a rotation mode ({})",
                    RotationMode::NAMES.join(", ")
                ),
            )
        })?,
    };
    let scale = imp.scale.unwrap_or(1.0);
    if !scale.is_finite() || scale <= 0.0 {
        return Err(key_err(
            "scale",
            format!("scale must be positive and finite, not {scale}"),
        ));
    }
    let start = imp.start.unwrap_or(0.0);
    if !start.is_finite() || start.abs() > 1e9 {
        return Err(key_err(
            "start",
            format!("start must be finite and within ±1e9 s, not {start}"),
        ));
    }
    let speed = imp.speed.unwrap_or(1.0);
    let step = bvh.frame_time / speed;
    if !speed.is_finite() || speed <= 0.0 || !(step >= MIN_FRAME_STEP) {
        return Err(key_err(
            "speed",
            format!(
                "speed must be positive and leave at least {MIN_FRAME_STEP} s between mocap \
                 frames (the frame time is {} s), not {speed}",
                bvh.frame_time
            ),
        ));
    }
    let last = start + step * (bvh.frame_count() - 1) as f64;
    if !last.is_finite() || last.abs() > 1e9 {
        return Err(key_err(
            "speed",
            format!("the last mocap frame falls at {last} s, beyond ±1e9 s"),
        ));
    }
    let times: Vec<f64> = (0..bvh.frame_count())
        .map(|i| start + step * i as f64)
        .collect();
    let name_of = |j: usize| format!("{}/{}", imp.name, bvh.joints[j].name);
    let skeleton = imp.skeleton.unwrap_or(false);
    let material = imp
        .material
        .clone()
        .unwrap_or_else(|| STICK_FIGURE.to_owned());
    let mut objects = Vec::new();
    let mut bones = Vec::new();
    for (j, joint) in bvh.joints.iter().enumerate() {
        let parent = match joint.parent {
            Some(p) => Some(name_of(p)),
            None => imp.parent.clone(),
        };
        let mut o = empty(name_of(j), parent);
        let frames = bvh.frame_count();
        o.translate = Some(if has_position(joint) && frames > 1 {
            VectorFile::Track(TrackFile {
                interpolate: "linear".into(),
                keys: (0..frames)
                    .map(|f| KeyFile {
                        t: times[f],
                        value: vec3(local_translation(joint, bvh.joint_values(j, f), scale)),
                        in_tangent: None,
                        out_tangent: None,
                        handle_in: None,
                        handle_out: None,
                    })
                    .collect(),
                easing: None,
                extrapolate: None,
                constant_speed: None,
            })
        } else {
            VectorFile::Constant(vec3(local_translation(
                joint,
                bvh.joint_values(j, 0),
                scale,
            )))
        });
        if has_rotation(joint) {
            o.rotate = Some(rotation(bvh, j, mode, &times)?);
        }
        objects.push(o);
        if let Some(end) = joint.end_site {
            let mut e = empty(format!("{}/end", name_of(j)), Some(name_of(j)));
            e.translate = Some(VectorFile::Constant(vec3(end * scale)));
            objects.push(e);
            if skeleton {
                bones.extend(bone(
                    format!("{}/end/bone", name_of(j)),
                    name_of(j),
                    end * scale,
                    &material,
                ));
            }
        }
        if skeleton && let Some(p) = joint.parent {
            bones.extend(bone(
                format!("{}/bone", name_of(j)),
                name_of(p),
                joint.offset * scale,
                &material,
            ));
        }
    }
    objects.extend(bones);
    let materials = if skeleton && material == STICK_FIGURE {
        vec![(STICK_FIGURE.to_owned(), stick_figure_material())]
    } else {
        Vec::new()
    };
    Ok(Imported { objects, materials })
}

/// A cone in `parent`'s frame from its origin (the base) to `to` (the apex), or `None` when
/// the bone is shorter than [`MIN_BONE`].
fn bone(name: String, parent: String, to: DVec3, material: &str) -> Option<ObjectFile> {
    let length = to.length();
    if !(length >= MIN_BONE) {
        return None;
    }
    let mut o = empty(name, Some(parent));
    o.shape = Some(ShapeFile::Cone {
        radius: BONE_RADIUS * length,
        height: length,
    });
    o.material = Some(material.to_owned());
    o.rotate = Some(RotationFile::Constant(quat(DQuat::from_rotation_arc(
        DVec3::Y,
        to / length,
    ))));
    Some(o)
}

/// Joint `j`'s rotation: a track of one key per mocap frame (a constant for a single frame).
fn rotation(
    bvh: &Bvh,
    j: usize,
    mode: RotationMode,
    times: &[f64],
) -> Result<RotationFile, ImportError> {
    let joint = &bvh.joints[j];
    if bvh.frame_count() == 1 {
        return Ok(RotationFile::Constant(quat(local_rotation(
            joint,
            bvh.joint_values(j, 0),
        ))));
    }
    let (order, keys) = if mode == RotationMode::Euler {
        let seq = euler_sequence(joint)?.unwrap_or_default();
        let keys = times
            .iter()
            .enumerate()
            .map(|(f, &t)| RotationKeyFile {
                t,
                orientation: OrientationFile::Euler {
                    euler_deg: euler_deg(joint, bvh.joint_values(j, f)).to_vec(),
                    order: None,
                },
            })
            .collect();
        (Some(seq.to_string()), keys)
    } else {
        let keys = times
            .iter()
            .enumerate()
            .map(|(f, &t)| RotationKeyFile {
                t,
                orientation: quat(local_rotation(joint, bvh.joint_values(j, f))),
            })
            .collect();
        (None, keys)
    };
    Ok(RotationFile::Track(RotationTrackFile {
        interpolate: mode.name().to_owned(),
        order,
        keys,
        easing: None,
        extrapolate: None,
        constant_speed: None,
    }))
}

/// A float as TOML writes it, exactly (Rust's shortest round-trip form, always with a `.` or
/// an exponent).
fn num(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.0")
    }
}

fn nums(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| num(*x)).collect();
    format!("[{}]", parts.join(", "))
}

/// A TOML string.
fn string(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

fn orientation(o: &OrientationFile) -> String {
    match o {
        OrientationFile::Quat { quat_wxyz } => format!("quat_wxyz = {}", nums(quat_wxyz)),
        OrientationFile::Euler { euler_deg, .. } => format!("euler_deg = {}", nums(euler_deg)),
        // The import writes only the two forms above.
        OrientationFile::AxisAngle { .. } | OrientationFile::Matrix { .. } => String::new(),
    }
}

/// The imported objects and materials as scene text (`[materials.NAME]` tables, then one
/// `[[objects]]` table each), which the loader reads back into the same file types: the
/// numbers are written in their exact round-trip form.
pub fn objects_toml(imported: &Imported) -> String {
    let mut out = String::new();
    for (name, m) in &imported.materials {
        let _ = writeln!(out, "[materials.{}]", string(name));
        if let Some(VectorFile::Constant(a)) = &m.albedo {
            let _ = writeln!(out, "albedo = {}", nums(a));
        }
        if let Some(ScalarFile::Constant(s)) = &m.specular {
            let _ = writeln!(out, "specular = {}", num(*s));
        }
        if let Some(ScalarFile::Constant(s)) = &m.shininess {
            let _ = writeln!(out, "shininess = {}", num(*s));
        }
        out.push('\n');
    }
    for o in &imported.objects {
        let _ = writeln!(out, "[[objects]]\nname = {}", string(&o.name));
        if let Some(p) = &o.parent {
            let _ = writeln!(out, "parent = {}", string(p));
        }
        if let Some(ShapeFile::Cone { radius, height }) = &o.shape {
            let _ = writeln!(
                out,
                "shape = {{ cone = {{ radius = {}, height = {} }} }}",
                num(*radius),
                num(*height)
            );
        }
        if let Some(m) = &o.material {
            let _ = writeln!(out, "material = {}", string(m));
        }
        match &o.translate {
            Some(VectorFile::Constant(v)) => {
                let _ = writeln!(out, "translate = {}", nums(v));
            }
            Some(VectorFile::Track(t)) => {
                let _ = writeln!(
                    out,
                    "[objects.translate]\ninterpolate = {}\nkeys = [",
                    string(&t.interpolate)
                );
                for k in &t.keys {
                    let _ = writeln!(out, "  {{ t = {}, value = {} }},", num(k.t), nums(&k.value));
                }
                out.push_str("]\n");
            }
            _ => {}
        }
        match &o.rotate {
            Some(RotationFile::Constant(c)) => {
                let _ = writeln!(out, "rotate = {{ {} }}", orientation(c));
            }
            Some(RotationFile::Track(t)) => {
                let _ = writeln!(
                    out,
                    "[objects.rotate]\ninterpolate = {}",
                    string(&t.interpolate)
                );
                if let Some(order) = &t.order {
                    let _ = writeln!(out, "order = {}", string(order));
                }
                out.push_str("keys = [\n");
                for k in &t.keys {
                    let _ = writeln!(
                        out,
                        "  {{ t = {}, {} }},",
                        num(k.t),
                        orientation(&k.orientation)
                    );
                }
                out.push_str("]\n");
            }
            _ => {}
        }
        out.push('\n');
    }
    out
}
