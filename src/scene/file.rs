//! The scene file as serde reads it (ARCHITECTURE.md: Contracts, the scene file): the whole TOML document, table by table,
//! with values kept as written (degrees, names as strings, animated values in their file
//! forms from [`super::value`]). Every table denies unknown keys, so that a misspelt key is an
//! error with a "did you mean" rather than a silently ignored setting. Meaning is checked and
//! converted by the loader ([`super::load`]), which knows where each value sits in the text.
//!
//! ```toml
//! [render]
//! resolution = [1280, 720]
//! fps = 24
//! frames = [0, 95]          # inclusive
//! samples = 4
//! max_depth = 5
//! seed = 0
//! output = "out/lecture/frame_####.png"
//! background = [0.55, 0.65, 0.85]
//!
//! [variables]               # animated scalars every formula may use by name
//! seconds = "60 * t"
//!
//! [camera]
//! position = [0.0, 3.0, 10.0]
//! look_at = [0.0, 1.0, 0.0]  # or look_at_object = "name", or rotate = <rotation>
//! fov_deg = 35.0
//!
//! [[lights]]
//! kind = "point"            # point | directional | sphere
//! position = [6.0, 10.0, 6.0]
//! intensity = [300.0, 300.0, 300.0]
//!
//! [materials.red]
//! albedo = [0.8, 0.15, 0.1]
//!
//! [[objects]]
//! name = "box"
//! shape = { box = { half_size = [0.75, 0.25, 0.5] } }
//! material = "red"
//! parent = "table"
//! translate = [0.0, 1.0, 0.0]
//! rotate = { axis_deg = [0, 1, 0], angle_deg = "90 * t" }
//! scale = 1.5               # or [x, y, z], or any animated vector
//! ```

use std::collections::BTreeMap;

use serde::Deserialize;
use serde::de::{Deserializer, IntoDeserializer};

use super::value::{RotationFile, ScalarFile, VectorFile};

/// The whole scene file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    #[serde(default)]
    pub render: RenderFile,
    /// Animated scalars, by name, that every other formula may use (each sees `t` and `frame`
    /// only).
    #[serde(default)]
    pub variables: BTreeMap<String, ScalarFile>,
    /// Required unless an `[[imports]]` glTF file brings a camera (the scene's wins).
    pub camera: Option<CameraFile>,
    #[serde(default)]
    pub lights: Vec<LightFile>,
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialFile>,
    #[serde(default)]
    pub objects: Vec<ObjectFile>,
    /// Text burned into the frames.
    #[serde(default)]
    pub captions: Vec<CaptionFile>,
    /// The physics of the objects with a `body`: needed once any object has one.
    pub simulation: Option<SimulationFile>,
    /// Inverse kinematics: chains of objects whose rotations are solved per frame.
    #[serde(default)]
    pub ik: Vec<IkFile>,
    /// Other tools' files (BVH motion capture) turned into objects at load.
    #[serde(default)]
    pub imports: Vec<ImportFile>,
}

/// `[[imports]]`: a BVH motion-capture file turned into objects (one empty per joint and End
/// Site, named `NAME/joint`, with keyframe tracks; bones drawn with `skeleton = true`), or a
/// glTF 2.0 file's nodes (objects `NAME/node` with their meshes, materials, animation, and the
/// file's cameras and lights), as `crate::scene::import` describes.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImportFile {
    /// The file, relative to the scene file's folder (`.bvh`, `.gltf` or `.glb`).
    pub path: String,
    /// The prefix of the imported objects' names: `"walker"` gives `"walker/Hips"`.
    pub name: String,
    /// The rotation mode between mocap frames (default `"slerp"`; `"euler"` interpolates the
    /// raw channel angles).
    pub interpolate: Option<String>,
    /// Lengths times this factor (default 1; 0.01 for files in centimetres).
    pub scale: Option<f64>,
    /// The scene time of the file's first frame, seconds (default 0).
    pub start: Option<f64>,
    /// Playback speed (default 1; 0.5 plays at half speed).
    pub speed: Option<f64>,
    /// Draw a cone from each joint to each child (default `false`).
    pub skeleton: Option<bool>,
    /// The bones' material (default `"stick-figure"`, shipped unless the scene defines it).
    pub material: Option<String>,
    /// An object that carries the imported roots (default: the world).
    pub parent: Option<String>,
    /// glTF: the animation to play, by name or index (default the file's first).
    pub animation: Option<NameOrIndex>,
    /// glTF: add the file's punctual lights to the scene's (default `true`).
    pub lights: Option<bool>,
    /// glTF: use the file's first camera when the scene has no `[camera]` (default `true`).
    pub camera: Option<bool>,
}

/// A name or a 0-based index (`animation = "Walk"` or `animation = 0`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum NameOrIndex {
    Index(u64),
    Name(String),
}

/// `[[ik]]`: a chain of objects (root first, each the parent of the next) whose rotations are
/// solved at every frame so that `end` (a descendant of the last) reaches the target. Each
/// joint keeps its own `rotate` as its rest pose; the solved turn is applied after it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IkFile {
    pub chain: Vec<String>,
    pub end: String,
    /// A point in world space (any animated vector); or `target_object`.
    pub target: Option<VectorFile>,
    /// An object whose origin is the target; or `target`.
    pub target_object: Option<String>,
    /// `"damped-least-squares"` (default), `"jacobian-transpose"` or `"ccd"`.
    pub solver: Option<String>,
    /// Iterations per frame at most (default 100).
    pub iterations: Option<u64>,
    /// Stop once the end is this close to the target, scene units (default 1e-9).
    pub tolerance: Option<f64>,
    /// Hinges, by joint name: those joints turn about one axis only.
    #[serde(default)]
    pub joints: BTreeMap<String, IkJointFile>,
}

/// `[ik.joints.NAME]`: a hinge joint.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IkJointFile {
    /// The hinge's axis in the joint's rest frame.
    pub axis: [f64; 3],
    /// `[min, max]` angle from the rest pose, degrees (default: no limits).
    pub limits_deg: Option<[f64; 2]>,
}

/// `[simulation]`: the fixed step and the gravity of every body's simulation, and which engine
/// runs it. The bodies are simulated once, at load, from t = 0 to the last frame (the bake).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationFile {
    /// Seconds (default 1/240), independent of fps; at most one frame.
    pub step: Option<f64>,
    /// m/s², world frame (default `[0, -9.81, 0]`).
    pub gravity: Option<[f64; 3]>,
    /// `"inbetween"` (the default: our integrators, bodies against static colliders) or
    /// `"rapier"` (rapier3d: contacts between bodies too; cargo feature `rapier`).
    pub engine: Option<String>,
}

/// The simulation engines (`[simulation] engine`); index 0 is the default.
/// Both names are known to every build; a build without the cargo feature `rapier` refuses
/// `"rapier"` with an error that says so.
pub const ENGINES: [&str; 2] = ["inbetween", "rapier"];

/// `[objects.body]`: the object is a rigid body, moved by the simulation from its `translate`
/// and `rotate` (constants: the state at t = 0).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyFile {
    /// kg; or `density`.
    pub mass: Option<f64>,
    /// kg/m³, with the shape's volume; or `mass`.
    pub density: Option<f64>,
    /// Principal moments about the centre of mass along the object's axes, kg m² (default:
    /// from the shape and the mass).
    pub inertia: Option<[f64; 3]>,
    /// m/s, world frame, at t = 0 (default zero).
    pub velocity: Option<[f64; 3]>,
    /// deg/s, world frame, at t = 0 (default zero).
    pub angular_velocity_deg: Option<[f64; 3]>,
    /// `"implicit-midpoint"` (default), `"symplectic-euler"` or `"explicit-euler"`.
    pub integrator: Option<String>,
    /// Against the colliders, 0 to 1 (default 0.5).
    pub restitution: Option<f64>,
    /// Coulomb coefficient against the colliders (default 0.5).
    pub friction: Option<f64>,
    /// `c1` of the drag force `-c1 v`, N s/m (default 0).
    pub linear_drag: Option<f64>,
    /// `c2` of the drag force `-c2 |v| v`, N s²/m² (default 0).
    pub quadratic_drag: Option<f64>,
    /// An extra force through the centre of mass, world frame, N; animated.
    pub force: Option<VectorFile>,
    /// An extra torque, world frame, N m; animated.
    pub torque: Option<VectorFile>,
}

/// `[[captions]]`: a text label burned into every frame (or the frames of `frames`), either
/// under an object (`object`, its origin plus a world-space `offset`, projected by the camera)
/// or at a point of the picture (`at`: fractions of the width and height from the top-left
/// corner). `anchor` says which point of the text's box sits there (default `"top"` under an
/// object, so the text hangs below the point, and `"center"` at a point): `top-left`, `top`,
/// `top-right`, `left`, `center`, `right`, `bottom-left`, `bottom`, `bottom-right`.
///
/// `text` may name the frame's numbers in braces: `{frame}`, `{t}` (seconds, 2 decimals),
/// `{t:.1}` (1 decimal), any `[variables]` entry (`{seconds:.0}`); `{{` and `}}` are braces.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptionFile {
    pub text: String,
    pub object: Option<String>,
    /// World-space offset from the object's origin (default `[0, 0, 0]`); animated.
    pub offset: Option<VectorFile>,
    pub at: Option<[f64; 2]>,
    pub anchor: Option<String>,
    /// The font size (pixels per em) as a fraction of the picture's height (default 0.05).
    pub size: Option<f64>,
    /// sRGB colour, each 0 to 1 (default white).
    pub color: Option<[f64; 3]>,
    /// A dark outline so the text reads on any background (default `true`).
    pub outline: Option<bool>,
    /// Shown only in frames `[first, last]` (default every frame).
    pub frames: Option<[u64; 2]>,
}

/// `[render]`: how the sequence is rendered. Every field has a default.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderFile {
    /// `[width, height]` in pixels (default `[640, 360]`).
    pub resolution: Option<[u32; 2]>,
    /// Frames per second (default 24): frame `f` is at `t = f / fps`.
    pub fps: Option<f64>,
    /// The scene's own frame range `[first, last]`, inclusive (default `[0, 0]`).
    pub frames: Option<[u64; 2]>,
    /// Samples per pixel (default 4).
    pub samples: Option<u32>,
    /// Reflection and refraction bounces (default 5).
    pub max_depth: Option<u32>,
    /// The seed of every random number (default 0).
    pub seed: Option<u64>,
    /// The output pattern, relative to the working directory; `####` is the zero-padded frame
    /// number (default `"out/<scene file stem>/frame_####.png"`).
    pub output: Option<String>,
    /// What rays that miss everything see, linear RGB (default `[0, 0, 0]`).
    pub background: Option<VectorFile>,
    /// Uniform ambient light scaled by albedo (default `[0, 0, 0]`).
    pub ambient: Option<VectorFile>,
    /// Exposure of the PNG frames in stops (default 0).
    pub exposure: Option<f64>,
    /// Ambient occlusion (default off).
    pub ambient_occlusion: Option<AmbientOcclusionFile>,
    /// Misses are transparent (alpha 0) instead of the background (default `false`).
    pub transparent_background: Option<bool>,
    /// Motion blur: the fraction of the frame interval the shutter is open, from the frame's
    /// time (default 0: no blur).
    pub shutter: Option<f64>,
}

/// `ambient_occlusion = { samples = 8, distance = 1.0 }`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AmbientOcclusionFile {
    pub samples: u32,
    pub distance: f64,
}

/// `[camera]`. Where it is (`position`, in its parent's space) and where it looks: at a point
/// (`look_at`, world space), at an object (`look_at_object`), or along a rotation (`rotate`,
/// any rotation value including aim constraints; the camera looks down its −Z axis). With none
/// of the three it looks down −Z. `up` keeps the horizon level (default `[0, 1, 0]`).
/// Instead of `position` and an aim, `orbit` circles the camera round a point (a turntable).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraFile {
    /// Required unless the camera has an `orbit`.
    pub position: Option<VectorFile>,
    /// Circles the camera round a point or an object, looking at it (see [`OrbitFile`]).
    pub orbit: Option<OrbitFile>,
    pub look_at: Option<VectorFile>,
    pub look_at_object: Option<String>,
    pub rotate: Option<RotationFile>,
    pub up: Option<VectorFile>,
    /// The vertical field of view of a perspective camera, degrees (default 40).
    pub fov_deg: Option<ScalarFile>,
    /// Makes the camera orthographic, spanning this many world units vertically.
    pub orthographic_height: Option<ScalarFile>,
    /// Thin-lens radius in world units (default 0: a pinhole).
    pub aperture: Option<ScalarFile>,
    /// Distance of the plane in focus (default: the distance to `look_at`).
    pub focus_distance: Option<ScalarFile>,
    /// Rides on this object: its position is in the object's space.
    pub parent: Option<String>,
}

/// `orbit = { center = [0, 1, 0], radius = 6, elevation_deg = 20, turns = 1, start_deg = 0 }`
/// (or `center_object = "name"` for a moving centre): the camera circles the world `+Y` axis
/// through the centre at `radius`, raised by `elevation_deg` above the centre's horizontal
/// plane, always looking at the centre with `up` (default `+Y`) keeping the horizon level.
///
/// The angle round the axis goes by frames, not seconds: frame `f` of the scene's range
/// `[first, last]` is at `start_deg + 360 * turns * (f - first) / (last - first + 1)` degrees,
/// so one turn over the range never shows the same view twice and frame `last + 1` would be
/// frame `first` again: the sequence loops without a repeated frame. At 0 degrees the camera
/// is on the centre's `+Z` side looking towards `-Z`; the angle grows counter-clockwise seen
/// from above. `radius` and `elevation_deg` are animated values (a spiral, a crane move).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitFile {
    /// The point circled, world space (default the origin).
    pub center: Option<VectorFile>,
    /// Circle this object's origin instead (its world position at each frame).
    pub center_object: Option<String>,
    pub radius: ScalarFile,
    /// Height of the camera above the centre's horizontal plane, as an angle (default 0;
    /// strictly between -90 and 90).
    pub elevation_deg: Option<ScalarFile>,
    /// Turns over the scene's frame range (default 1; negative turns clockwise).
    pub turns: Option<f64>,
    /// The angle of the first frame (default 0).
    pub start_deg: Option<f64>,
}

/// A light kind of `[[lights]]`: its name, the keys it needs and the keys it refuses (the
/// loader checks them; the JSON Schema states them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LightKindKeys {
    pub name: &'static str,
    pub needs: &'static [&'static str],
    pub refuses: &'static [&'static str],
}

/// The light kinds, in the order errors list them.
pub const LIGHT_KINDS: [LightKindKeys; 3] = [
    LightKindKeys {
        name: "point",
        needs: &["position", "intensity"],
        refuses: &["direction", "irradiance", "radius"],
    },
    LightKindKeys {
        name: "directional",
        needs: &["direction", "irradiance"],
        refuses: &["position", "intensity", "radius", "parent"],
    },
    LightKindKeys {
        name: "sphere",
        needs: &["position", "radius", "intensity"],
        refuses: &["direction", "irradiance"],
    },
];

/// A pattern's `space` names: index 0 is object space (the default), 1 world space.
pub const PATTERN_SPACES: [&str; 2] = ["object", "world"];

/// A stripes pattern's `axis` names: index `i` is axis `i` (the default `"x"`).
pub const STRIPE_AXES: [&str; 3] = ["x", "y", "z"];

/// The pattern parameters that apply to some kinds only, with those kinds (`scale` and
/// `other` apply to every kind).
pub const PATTERN_KIND_PARAMS: [(&str, &[&str]); 3] = [
    ("space", &["checker", "stripes"]),
    ("axis", &["stripes"]),
    ("width", &["grid"]),
];

/// `[[lights]]`: `kind = "point"` (`position`, `intensity`), `"directional"` (`direction`,
/// `irradiance`) or `"sphere"` (`position`, `radius`, `intensity`). `parent` makes a point or
/// sphere light ride on an object.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightFile {
    pub kind: String,
    pub position: Option<VectorFile>,
    pub intensity: Option<VectorFile>,
    pub direction: Option<VectorFile>,
    pub irradiance: Option<VectorFile>,
    pub radius: Option<ScalarFile>,
    pub parent: Option<String>,
}

/// `[materials.NAME]`: every field optional (defaults of [`crate::render::material::Material`]:
/// albedo 0.8 grey, no highlight, no mirror, no glass, no emission).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    pub albedo: Option<VectorFile>,
    pub pattern: Option<PatternFile>,
    pub specular: Option<ScalarFile>,
    pub shininess: Option<ScalarFile>,
    pub mirror: Option<ScalarFile>,
    pub mirror_tint: Option<VectorFile>,
    pub transmission: Option<ScalarFile>,
    pub ior: Option<ScalarFile>,
    pub emission: Option<VectorFile>,
}

/// A procedural pattern: `{ checker = { scale = 1.0, other = [0.1, 0.1, 0.1] } }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PatternFile {
    Checker(PatternParams),
    Stripes(PatternParams),
    Grid(PatternParams),
}

/// The parameters of a pattern. `space` (`"object"` or `"world"`, default object) applies to
/// checker and stripes, `axis` (`"x"`, `"y"`, `"z"`, default x) to stripes, `width` (default
/// 0.05) to grid.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatternParams {
    pub scale: Option<ScalarFile>,
    pub other: Option<VectorFile>,
    pub space: Option<String>,
    pub axis: Option<String>,
    pub width: Option<ScalarFile>,
}

/// `[[objects]]`: a named rigid object. Without a `shape` it is an empty (a pivot for its
/// children, as a gimbal's rings hang on each other). `world = parent's world × translate ×
/// rotate × scale`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectFile {
    pub name: String,
    pub shape: Option<ShapeFile>,
    pub material: Option<String>,
    pub parent: Option<String>,
    pub translate: Option<VectorFile>,
    pub rotate: Option<RotationFile>,
    pub scale: Option<ScaleFile>,
    /// Hidden objects still carry their children (default `true`).
    pub visible: Option<bool>,
    /// A rigid body, moved by the `[simulation]`.
    pub body: Option<BodyFile>,
    /// A static collider of the simulation's bodies (plane, box, sphere or mesh; default
    /// `false`).
    pub collider: Option<bool>,
    /// How a `particles` shape's particles are born (needs that shape and a `[simulation]`).
    pub emitter: Option<EmitterFile>,
    /// The material and integrator of a `cloth` or `rope` shape (needs that shape and a
    /// `[simulation]`; every key optional).
    pub cloth: Option<ClothFile>,
}

/// `[objects.cloth]`: the mass-spring model of a `cloth` or `rope` shape and how it is stepped
/// (ARCHITECTURE.md: Simulation).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClothFile {
    /// kg/m², a cloth's (default 0.2).
    pub mass_per_area: Option<f64>,
    /// kg/m, a rope's (default 0.1).
    pub mass_per_length: Option<f64>,
    /// Stretch springs: N/m per spring for a cloth, the axial stiffness EA (N) for a rope.
    pub stretch: Option<f64>,
    /// Shear springs (cloth only), N/m.
    pub shear: Option<f64>,
    /// Bend springs: N/m for a cloth, N for a rope (0: none).
    pub bend: Option<f64>,
    /// Rayleigh damping of every spring, s (a spring `k` damps with `damping * k`).
    pub damping: Option<f64>,
    /// Air damping `-air_damping * m * v`, 1/s.
    pub air_damping: Option<f64>,
    /// `"implicit-euler"` (default) or `"symplectic-euler"`.
    pub integrator: Option<String>,
    /// Substeps per simulation step (default: 1, or symplectic Euler's stability limit's).
    pub substeps: Option<u32>,
    /// The distance kept from colliders, m (default 0.01).
    pub thickness: Option<f64>,
    /// Coulomb coefficient against colliders (default 0.3).
    pub friction: Option<f64>,
    /// The wind velocity, m/s: `[x, y, z]` or a formula of `x`, `y`, `z` (world) and `t`.
    pub wind: Option<toml::Value>,
    /// The wind's drag coefficient, N s/m³ (default 1).
    pub wind_drag: Option<f64>,
}

/// `[objects.emitter]`: where, when and how fast a particle system's particles are born, and
/// how they bounce. The birth region and the direction are in the object's space.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmitterFile {
    /// Particles per second (particle `k` is born at `k / rate`); or `burst`.
    pub rate: Option<f64>,
    /// All particles born at t = 0; or `rate`.
    pub burst: Option<bool>,
    /// Seconds (default: forever).
    pub lifetime: Option<f64>,
    /// The birth region (default `{ point = {} }`).
    pub shape: Option<EmitterShapeFile>,
    /// The velocity cone's axis, object space (default `[0, 1, 0]`).
    pub direction: Option<[f64; 3]>,
    /// The cone's half-angle, degrees (default 0).
    pub spread_deg: Option<f64>,
    /// `[min, max]` birth speed, m/s (default `[1, 1]`).
    pub speed: Option<[f64; 2]>,
    /// `k` of the drag acceleration `-k v`, 1/s (default 0).
    pub drag: Option<f64>,
    /// Against the colliders, 0 to 1 (default 0.5).
    pub restitution: Option<f64>,
    /// Coulomb coefficient against the colliders (default 0.5).
    pub friction: Option<f64>,
}

/// The birth region of `[objects.emitter]`: `{ point = {} }`, `{ disc = { radius } }` (in the
/// xz-plane) or `{ box = { half_size } }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum EmitterShapeFile {
    Point {},
    Disc { radius: f64 },
    Box { half_size: [f64; 3] },
}

/// A shape in object space (ARCHITECTURE.md: Contracts, the scene file).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeFile {
    Sphere {
        radius: f64,
    },
    Box {
        half_size: [f64; 3],
    },
    Plane {
        normal: Option<[f64; 3]>,
        offset: Option<f64>,
    },
    Disk {
        radius: f64,
    },
    Cylinder {
        radius: f64,
        half_height: f64,
    },
    Cone {
        radius: f64,
        height: f64,
    },
    Torus {
        major_radius: f64,
        minor_radius: f64,
    },
    Mesh {
        /// Relative to the scene file's folder.
        path: String,
        smooth: Option<bool>,
        /// glTF: this mesh of the file only (0-based), untransformed; default every mesh of
        /// its scene flattened under the nodes' transforms.
        gltf_mesh: Option<u64>,
        /// glTF: this primitive of `gltf_mesh` only (default all of them).
        gltf_primitive: Option<u64>,
    },
    /// The quaternion Julia set `z <- z^2 + c`, sliced to 3D (ARCHITECTURE.md: Contracts, the scene file).
    Julia(Box<JuliaFile>),
    /// A static point cloud: spheres read from a CSV or PLY file.
    Spheres {
        /// Relative to the scene file's folder.
        path: String,
        /// The radius of spheres the file gives none.
        radius: Option<f64>,
    },
    /// A particle system, born by the object's `[objects.emitter]`, simulated at load.
    Particles {
        count: u64,
        radius: f64,
        seed: Option<u64>,
    },
    /// A mass-spring sheet in the object's xy-plane, facing +z, simulated at load.
    Cloth {
        /// `[w, h]`, m.
        size: [f64; 2],
        /// `[nx, ny]` particles, at least 2 each.
        resolution: [u32; 2],
        /// Corner or edge names, or `[i, j]` grid indices.
        pinned: Option<Vec<toml::Value>>,
    },
    /// A mass-spring chain from the object's origin along +x, simulated at load.
    Rope {
        /// Rest length, m.
        length: f64,
        segments: u32,
        /// The distance between its ends at t = 0, m (default `length`): a slack rope starts
        /// as a V.
        span: Option<f64>,
        /// The drawn tube's radius, m (default 0.01).
        radius: Option<f64>,
        /// `"start"`, `"end"` or particle indices.
        pinned: Option<Vec<toml::Value>>,
    },
}

/// `shape = { julia = { c_wxyz = [...], iterations = 10, threshold = 1e-3, slice = {...} } }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JuliaFile {
    /// `c = w + x i + y j + z k`: a 4-vector, formula or vector track.
    pub c_wxyz: VectorFile,
    /// The iteration limit (default 10).
    pub iterations: Option<u32>,
    /// The smallest surface distance, object units (default 1e-3); the distance also grows
    /// with the distance from the camera, as half a pixel's footprint.
    pub threshold: Option<f64>,
    /// Which 3D slice of the 4D set (default the `k = 0` slice).
    pub slice: Option<SliceFile>,
}

/// `slice = { w0 = 0.0, left = { quat_wxyz = [1, 0, 0, 0] }, right = ... }`: object-space
/// `(x, y, z)` is the quaternion `left * (x + y i + z j + w0 k) * right`; every field animated.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SliceFile {
    pub w0: Option<ScalarFile>,
    pub left: Option<RotationFile>,
    pub right: Option<RotationFile>,
}

impl ShapeFile {
    /// The shape's name as the file writes it.
    pub fn kind(&self) -> &'static str {
        match self {
            ShapeFile::Sphere { .. } => "sphere",
            ShapeFile::Box { .. } => "box",
            ShapeFile::Plane { .. } => "plane",
            ShapeFile::Disk { .. } => "disk",
            ShapeFile::Cylinder { .. } => "cylinder",
            ShapeFile::Cone { .. } => "cone",
            ShapeFile::Torus { .. } => "torus",
            ShapeFile::Mesh { .. } => "mesh",
            ShapeFile::Julia(_) => "julia",
            ShapeFile::Spheres { .. } => "spheres",
            ShapeFile::Particles { .. } => "particles",
            ShapeFile::Cloth { .. } => "cloth",
            ShapeFile::Rope { .. } => "rope",
        }
    }
}

/// `scale`: a number (uniform, constant) or any animated vector.
#[derive(Debug, Clone, PartialEq)]
pub enum ScaleFile {
    Uniform(f64),
    Vector(VectorFile),
}

impl<'de> Deserialize<'de> for ScaleFile {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let value = toml::Value::deserialize(d)?;
        match value {
            toml::Value::Integer(i) => Ok(ScaleFile::Uniform(i as f64)),
            toml::Value::Float(f) => Ok(ScaleFile::Uniform(f)),
            other => VectorFile::deserialize(other.into_deserializer())
                .map(ScaleFile::Vector)
                .map_err(serde::de::Error::custom),
        }
    }
}
