//! The scene layer: the scene file's description of a moving world (objects, camera, lights,
//! materials and how each of them moves), turned into a plain
//! [`Frame`](crate::render::frame::Frame) per instant through the interpolation core. Every
//! value that can move is an *animated value*: a constant, a keyframe track, or a formula of `t`
//! (ARCHITECTURE.md: Contracts, the scene file).
//!
//! - [`mod@file`]: the TOML schema as serde reads it; [`value`]: the animated values' file forms and
//!   their compiled samplers.
//! - [`load`]: validation of a file into an immutable [`Scene`], every error a [`Diagnostic`]
//!   with the file, line and column ([`diagnostic`]).
//! - [`animate`]: `Scene::at(frame)`, a pure function of the frame number: it samples every
//!   animated value, resolves aim constraints ([`aim`]) and composes the hierarchy (forward
//!   kinematics, `world = parent's world × translate × rotate × scale`).
//!
//! ```
//! use std::path::Path;
//! use inbetween::scene::Scene;
//!
//! let text = r#"
//! [render]
//! resolution = [64, 36]
//! frames = [0, 23]
//! [camera]
//! position = [0, 1, 5]
//! look_at = [0, 0, 0]
//! [[objects]]
//! name = "ball"
//! shape = { sphere = { radius = 0.5 } }
//! translate = "[0, abs(sin(3*t)), 0]"
//! "#;
//! let scene = Scene::from_text(text, Path::new("ball.toml")).unwrap();
//! let poses = scene.poses(12).unwrap();
//! assert_eq!(poses[0].name, "ball");
//! assert!((poses[0].world_from_object.translation.y - (1.5f64).sin().abs()).abs() < 1e-12);
//! let frame = scene.at(12).unwrap();
//! assert_eq!(frame.instances.len(), 1);
//! ```

pub mod aim;
pub mod animate;
pub mod caption;
pub mod diagnostic;
pub mod file;
pub mod import;
pub mod load;
pub mod reference;
pub mod schema;
pub mod turntable;
pub mod value;

use std::path::{Path, PathBuf};

use glam::{DAffine3, DQuat};
use thiserror::Error;

pub use diagnostic::{Diagnostic, FieldPath};

use crate::geometry::shape::Shape;
use crate::output::sequence::FrameRange;
use crate::render::frame::RenderSettings;
use crate::render::material::PatternSpace;
use value::{AnimatedRotation, AnimatedScalar, AnimatedVec3, Variables};

/// The largest scene file accepted, in bytes.
pub const MAX_SCENE_BYTES: u64 = 8 << 20;
/// The largest number of objects in a scene.
pub const MAX_OBJECTS: usize = 1 << 20;
/// The most frames in a scene's range (a day at 10 fps is 864 000).
pub const MAX_FRAMES: u64 = 1_000_000;
/// The largest frame number.
pub const MAX_FRAME: u64 = 1_000_000_000;
/// The largest frames per second.
pub const MAX_FPS: f64 = 10_000.0;
/// The frames per second of a scene that does not say.
pub const DEFAULT_FPS: f64 = 24.0;

/// Why a scene could not be loaded, or a frame of it evaluated.
#[derive(Debug, Error)]
pub enum SceneError {
    #[error("cannot read the scene file {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not a valid scene: syntax, schema or meaning.
    #[error("{0}")]
    Invalid(Box<Diagnostic>),
    /// A value could not be evaluated at some frame (a formula that leaves its domain, a camera
    /// whose up vector is parallel to its view, a material out of range): also a scene error.
    #[error("{0}")]
    Evaluate(Box<Diagnostic>),
}

impl SceneError {
    /// The diagnostic, for errors at a place in the file.
    pub fn diagnostic(&self) -> Option<&Diagnostic> {
        match self {
            SceneError::Invalid(d) | SceneError::Evaluate(d) => Some(d),
            SceneError::Read { .. } => None,
        }
    }
}

/// A scene's `[render]` table, validated: how its frames are rendered ([`RenderSettings`], the
/// one settings record, with `frame` 0) and the sequence around them.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSettings {
    /// Size, samples, depth, seed, ambient occlusion, transparency; `frame` is 0 (each frame's
    /// own comes from [`Scene::render_settings`]).
    pub render: RenderSettings,
    pub fps: f64,
    pub frames: FrameRange,
    /// The output pattern (`####` for the frame number).
    pub output: String,
    pub exposure: f32,
}

/// A scene, validated and compiled: immutable; [`Scene::at`] gives the world at any frame.
#[derive(Debug, Clone)]
pub struct Scene {
    pub(crate) file: PathBuf,
    pub(crate) text: String,
    pub(crate) hash: u64,
    pub(crate) settings: SceneSettings,
    pub(crate) vars: Variables,
    /// The `[variables]`, in the order of `vars.extra()`.
    pub(crate) variables: Vec<AnimatedScalar>,
    pub(crate) shapes: Vec<Shape>,
    pub(crate) materials: Vec<MaterialSpec>,
    pub(crate) lights: Vec<LightSpec>,
    /// In file order.
    pub(crate) objects: Vec<ObjectSpec>,
    /// Indices into `objects`, each after its parent and its aim target.
    pub(crate) order: Vec<usize>,
    pub(crate) camera: CameraSpec,
    pub(crate) background: AnimatedVec3,
    pub(crate) ambient: AnimatedVec3,
    /// The Julia sets, whose parameters move: their shapes are rebuilt per frame.
    pub(crate) julia: Vec<JuliaSpec>,
    pub(crate) captions: Vec<caption::CaptionSpec>,
    /// The baked rigid bodies (`ObjectSpec::body` indexes them).
    pub(crate) bodies: Vec<BodySpec>,
    /// The baked particle systems (`ObjectSpec::particles` indexes them): their sphere sets
    /// are rebuilt per frame.
    pub(crate) particles: Vec<ParticleSpec>,
    /// The baked cloths and ropes (`ObjectSpec::cloth` indexes them): their meshes are
    /// refit per frame.
    pub(crate) cloths: Vec<ClothSpec>,
    /// What the loader reports about the scene (a symplectic cloth's substeps, say).
    pub(crate) notes: Vec<String>,
    /// The `[[ik]]` chains, in the order they are solved (each after any chain its root hangs
    /// from).
    pub(crate) ik: Vec<IkSpec>,
}

/// A compiled `[[ik]]` chain.
#[derive(Debug, Clone)]
pub(crate) struct IkSpec {
    /// Object indices, root first, each the parent of the next.
    pub chain: Vec<usize>,
    /// The end effector: a descendant of the last joint.
    pub end: usize,
    pub target: IkTarget,
    pub joints: Vec<crate::sim::ik::Joint>,
    pub settings: crate::sim::ik::IkSettings,
    pub path: FieldPath,
    /// Its place among the file's `[[ik]]` tables (captions name chains in file order).
    pub file_index: usize,
}

/// Where an IK chain reaches.
#[derive(Debug, Clone)]
pub(crate) enum IkTarget {
    /// A point in world space.
    Point(AnimatedVec3),
    /// An object's origin (index into `objects`).
    Object(usize),
}

/// One object's place at one frame, in f64 (what `inbetween sample` prints).
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectPose {
    pub name: String,
    pub world_from_object: DAffine3,
    /// The rotation of `world_from_object` when its linear part is a rotation times a positive
    /// scale along the object's axes (no shear): the interpolation core's quaternion (sign
    /// included) where the hierarchy lets it through unchanged. `None` otherwise, as for a
    /// `matrix-lerp` track between its keys.
    pub rotation: Option<DQuat>,
}

impl Scene {
    /// The file the scene was read from (or named by [`Scene::from_text`]).
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// A 64-bit FNV-1a hash of the scene file's bytes, as 16 hex digits: which version of the
    /// file a frame was rendered from (a change detector, not a cryptographic digest).
    pub fn hash_hex(&self) -> String {
        format!("{:016x}", self.hash)
    }

    pub fn settings(&self) -> &SceneSettings {
        &self.settings
    }

    /// The shapes the frames' instances name, as loaded (built once: meshes carry their BVH).
    /// Julia sets here have their parameters at the scene's first frame; [`Scene::shapes_at`]
    /// gives every frame's.
    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    /// The objects' names, in file order.
    pub fn object_names(&self) -> impl Iterator<Item = &str> {
        self.objects.iter().map(|o| o.name.as_str())
    }

    pub fn object_count(&self) -> usize {
        self.objects.len()
    }

    pub fn light_count(&self) -> usize {
        self.lights.len()
    }

    /// The names of the named materials (not the default one objects without a material get).
    pub fn material_names(&self) -> impl Iterator<Item = &str> {
        self.materials
            .iter()
            .filter(|m| !m.implicit)
            .map(|m| m.name.as_str())
    }

    /// What the loader reports about the scene, one line each (a symplectic cloth's
    /// substeps and stability limit): `check` and `render` print them.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The world-space vertices of every deformable object (cloth: its particles; rope: its
    /// particles along the chain) at frame `frame`, by object index in file order.
    pub fn vertices(&self, frame: u64) -> Vec<(usize, &[glam::DVec3])> {
        self.objects
            .iter()
            .enumerate()
            .filter_map(|(i, o)| o.cloth.map(|k| (i, self.cloths[k].positions(frame))))
            .collect()
    }

    /// The time of frame `frame`, `frame / fps` seconds.
    pub fn time_of(&self, frame: u64) -> f64 {
        crate::output::sequence::frame_time(frame, self.settings.fps)
    }
}

pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// How an object (or the camera) is turned.
#[derive(Debug, Clone)]
pub(crate) enum RotationSpec {
    Rotation(AnimatedRotation),
    Aim {
        target: AimSpec,
        up: AnimatedVec3,
        path: FieldPath,
    },
}

#[derive(Debug, Clone)]
pub(crate) enum AimSpec {
    /// A point in world space.
    Point(AnimatedVec3),
    /// An object's origin (index into `objects`).
    Object(usize),
    /// The direction of motion of the object's own `translate`.
    AlongPath,
}

#[derive(Debug, Clone)]
pub(crate) struct ObjectSpec {
    pub name: String,
    pub shape: Option<u32>,
    pub material: u32,
    pub parent: Option<usize>,
    pub translate: Option<AnimatedVec3>,
    pub rotate: RotationSpec,
    pub scale: Option<AnimatedVec3>,
    pub visible: bool,
    pub path: FieldPath,
    /// Moved by the simulation: an index into `Scene::bodies` (set once the bake is done).
    pub body: Option<usize>,
    /// A particle system: an index into `Scene::particles` (drawn in world space).
    pub particles: Option<usize>,
    /// A cloth or rope: an index into `Scene::cloths` (drawn in world space).
    pub cloth: Option<usize>,
}

/// A baked cloth or rope: the shape slot its per-frame mesh fills, the mesh's topology, and
/// the particles' world positions at every frame from `first_frame` to the scene's last.
#[derive(Debug, Clone)]
pub(crate) struct ClothSpec {
    pub shape: usize,
    pub first_frame: u64,
    pub bake: std::sync::Arc<crate::sim::cloth::bake::ClothBake>,
    pub mesh: std::sync::Arc<crate::geometry::mesh::deform::Deformable>,
    /// A rope's tube radius (its mesh is a tube round the particles); `None` for a sheet.
    pub tube: Option<f32>,
}

impl ClothSpec {
    /// The particles' world positions at frame `frame` (held before the first and after the
    /// last frame of the range).
    pub fn positions(&self, frame: u64) -> &[glam::DVec3] {
        self.bake
            .sample(frame.saturating_sub(self.first_frame) as usize)
    }

    /// The mesh vertices at frame `frame`, f32 (the sheet's particles, or the rope's tube).
    pub fn mesh_vertices(&self, frame: u64) -> Vec<glam::Vec3> {
        let p = self.positions(frame);
        match self.tube {
            None => p.iter().map(|v| v.as_vec3()).collect(),
            Some(r) => crate::geometry::mesh::tube::vertices(p, r),
        }
    }
}

/// A baked particle system: the shape slot its per-frame sphere set fills, the particles'
/// radius, and their world-space centres at every frame from `first_frame` to the scene's last.
#[derive(Debug, Clone)]
pub(crate) struct ParticleSpec {
    pub shape: usize,
    pub radius: f32,
    pub first_frame: u64,
    pub bake: std::sync::Arc<crate::sim::particles::ParticleBake>,
}

impl ParticleSpec {
    /// The live particles' centres at frame `frame` (held before the first and after the last
    /// frame of the range).
    pub fn live(&self, frame: u64) -> &[[f32; 3]] {
        self.bake
            .live(frame.saturating_sub(self.first_frame) as usize)
            .1
    }
}

/// A baked rigid body: its centre of mass and orientation over time, and where the object's
/// origin sits in the body's frame (minus the centre of mass in scaled object space).
#[derive(Debug, Clone)]
pub(crate) struct BodySpec {
    pub track: std::sync::Arc<crate::sim::track::BodyTrack>,
    /// The object's origin in the body frame.
    pub origin_in_body: glam::DVec3,
    /// The body's axes in the object's (a mesh's principal axes; identity for a solid).
    pub object_from_body: glam::DQuat,
}

impl BodySpec {
    /// The body's mechanical energy at `t` and its change since t = 0, at the bake's
    /// resolution (the last sample at or before `t`; before the first, the first).
    pub(crate) fn readout(&self, t: f64) -> caption::BodyReadout {
        let samples = &self.track.samples;
        let i = samples.partition_point(|s| s.t <= t).saturating_sub(1);
        let energy = |i: usize| self.track.kinetic_energy(i) + self.track.potential_energy(i);
        let (e0, e) = (energy(0), energy(i));
        caption::BodyReadout {
            energy: e,
            drift_percent: 100.0 * (e - e0) / e0.abs(),
        }
    }
}

/// `[camera] orbit` (see [`file::OrbitFile`]).
#[derive(Debug, Clone)]
pub(crate) struct OrbitSpec {
    pub center: OrbitCenter,
    pub radius: AnimatedScalar,
    pub elevation_deg: AnimatedScalar,
    pub turns: f64,
    pub start_deg: f64,
}

/// What an orbit circles.
#[derive(Debug, Clone)]
pub(crate) enum OrbitCenter {
    /// A point in world space.
    Point(AnimatedVec3),
    /// An object's origin (index into `objects`).
    Object(usize),
}

#[derive(Debug, Clone)]
pub(crate) enum ProjectionSpec {
    Perspective { fov_deg: AnimatedScalar },
    Orthographic { height: AnimatedScalar },
}

#[derive(Debug, Clone)]
pub(crate) struct CameraSpec {
    pub parent: Option<usize>,
    /// Unused (the origin) when the camera has an orbit.
    pub position: AnimatedVec3,
    /// Replaces `position` and `rotate`: the camera circles a centre and looks at it.
    pub orbit: Option<OrbitSpec>,
    pub rotate: RotationSpec,
    pub up: AnimatedVec3,
    pub projection: ProjectionSpec,
    pub aperture: Option<AnimatedScalar>,
    pub focus_distance: Option<AnimatedScalar>,
}

#[derive(Debug, Clone)]
pub(crate) enum PatternKind {
    Checker { space: PatternSpace },
    Stripes { space: PatternSpace, axis: u8 },
    Grid { width: AnimatedScalar },
}

#[derive(Debug, Clone)]
pub(crate) struct PatternSpec {
    pub kind: PatternKind,
    pub scale: AnimatedScalar,
    pub other: AnimatedVec3,
}

#[derive(Debug, Clone)]
pub(crate) struct MaterialSpec {
    pub name: String,
    /// The default material of objects that name none.
    pub implicit: bool,
    pub albedo: AnimatedVec3,
    pub pattern: Option<PatternSpec>,
    pub specular: AnimatedScalar,
    pub shininess: AnimatedScalar,
    pub mirror: AnimatedScalar,
    pub mirror_tint: AnimatedVec3,
    pub transmission: AnimatedScalar,
    pub ior: AnimatedScalar,
    pub emission: AnimatedVec3,
    pub path: FieldPath,
}

#[derive(Debug, Clone)]
pub(crate) enum LightKindSpec {
    Point {
        position: AnimatedVec3,
        intensity: AnimatedVec3,
    },
    Directional {
        direction: AnimatedVec3,
        irradiance: AnimatedVec3,
    },
    Sphere {
        position: AnimatedVec3,
        radius: AnimatedScalar,
        intensity: AnimatedVec3,
    },
}

/// A Julia set's animated parameters; `shape` indexes `Scene::shapes`.
#[derive(Debug, Clone)]
pub(crate) struct JuliaSpec {
    pub shape: usize,
    pub c: value::AnimatedVec4,
    pub iterations: u32,
    pub threshold: f32,
    pub w0: AnimatedScalar,
    pub left: AnimatedRotation,
    pub right: AnimatedRotation,
    pub path: FieldPath,
}

#[derive(Debug, Clone)]
pub(crate) struct LightSpec {
    pub kind: LightKindSpec,
    pub parent: Option<usize>,
    pub path: FieldPath,
}

#[cfg(test)]
mod tests;
