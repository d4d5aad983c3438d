//! `[[imports]]`: a BVH motion-capture file or a glTF 2.0 scene ([`gltf`]) turned into scene
//! objects, as file types the ordinary loader then checks and compiles, so an imported joint
//! or node is an object like any other (`sample` prints it, `plot` draws it, captions and
//! parents may name it). For BVH:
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

use std::path::Path;
use std::sync::Arc;

use glam::{DQuat, DVec3};
use thiserror::Error;

use super::file::{CameraFile, ImportFile, LightFile, MaterialFile, ObjectFile, ShapeFile};
use super::value::{
    KeyFile, OrientationFile, RotationFile, RotationKeyFile, RotationTrackFile, ScalarFile,
    TrackFile, VectorFile,
};
use crate::geometry::gltf::{GltfError, GltfFile};
use crate::import::bvh::{self, Bvh, BvhError};
use crate::import::bvh_pose::{
    EulerChannelsError, euler_deg, euler_sequence, has_position, has_rotation, local_rotation,
    local_translation,
};
use crate::interp::rotation_curve::RotationMode;

pub mod gltf;
mod text;

pub use text::{camera_toml, objects_toml};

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
    #[error("{0}")]
    Gltf(#[from] GltfError),
    #[error("{message}")]
    Key { key: &'static str, message: String },
    #[error("interpolate = \"euler\": {0}")]
    Euler(#[from] EulerChannelsError),
}

impl ImportError {
    /// The import's key the error is about (`path` for the file itself).
    pub fn key(&self) -> &'static str {
        match self {
            ImportError::Bvh(_) | ImportError::Gltf(_) => "path",
            ImportError::Key { key, .. } => key,
            ImportError::Euler(_) => "interpolate",
        }
    }
}

/// The objects (and the shipped material, when the bones use it) of one import.
#[derive(Clone, Default)]
pub struct Imported {
    pub objects: Vec<ObjectFile>,
    /// `(name, material)`: [`STICK_FIGURE`] when bones are drawn in it; a glTF file's
    /// materials.
    pub materials: Vec<(String, MaterialFile)>,
    /// A glTF file's punctual lights (added to the scene's).
    pub lights: Vec<LightFile>,
    /// A glTF file's first camera (used when the scene has none).
    pub camera: Option<CameraFile>,
    /// What the import left out, one line each (the scene's notes).
    pub notes: Vec<String>,
    /// The glTF file read, whose meshes the objects' shapes name (the loader reads it once).
    pub gltf: Option<Arc<GltfFile>>,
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
    match ext.as_deref() {
        Some("bvh") => {
            let only_gltf = [
                ("animation", imp.animation.is_some()),
                ("lights", imp.lights.is_some()),
                ("camera", imp.camera.is_some()),
            ];
            if let Some((key, _)) = only_gltf.iter().find(|(_, set)| *set) {
                return Err(key_err(
                    key,
                    format!("`{key}` applies to glTF imports only"),
                ));
            }
            let bvh = bvh::read(&path)?;
            objects(&bvh, imp)
        }
        Some("gltf" | "glb") => {
            let data = crate::import::gltf::read(&path)?;
            gltf::objects(data, imp)
        }
        _ => Err(key_err(
            "path",
            format!(
                "\"{}\": imports read BVH (.bvh) and glTF (.gltf, .glb) files",
                imp.path
            ),
        )),
    }
}

/// The objects of a parsed BVH under the import's options.
///
/// # Errors
///
/// As [`expand`], but for the file.
pub fn objects(bvh: &Bvh, imp: &ImportFile) -> Result<Imported, ImportError> {
    check_name(imp)?;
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
    let (scale, start, speed) = timing(imp)?;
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
    Ok(Imported {
        objects,
        materials,
        ..Imported::default()
    })
}

fn check_name(imp: &ImportFile) -> Result<(), ImportError> {
    if imp.name.trim().is_empty() {
        return Err(key_err("name", "an import needs a non-empty name"));
    }
    Ok(())
}

/// `scale`, `start` and `speed`, checked (`speed` only for being positive and finite).
fn timing(imp: &ImportFile) -> Result<(f64, f64, f64), ImportError> {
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
    if !speed.is_finite() || speed <= 0.0 {
        return Err(key_err(
            "speed",
            format!("speed must be positive and finite, not {speed}"),
        ));
    }
    Ok((scale, start, speed))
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
                in_tangent: None,
                out_tangent: None,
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
                in_tangent: None,
                out_tangent: None,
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
