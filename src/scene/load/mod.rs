//! Loading: a scene file's text, validated and compiled into a [`Scene`].
//!
//! Three passes, each error a [`Diagnostic`] with the file, line and column:
//! 1. syntax and schema, by the `toml` crate and serde (unknown keys get a "did you mean");
//! 2. every value on its own: animated values compile (key times, Euler orders, rotation
//!    matrices, formulas; [`super::value`]), shapes have positive sizes, limits hold;
//! 3. the references between tables: materials, parents and aim targets exist (with a "did you
//!    mean"), names are unique, and the hierarchy together with `look_at_object` has no cycle;
//!    the evaluation order (parents and targets first) is fixed here.
//!
//! Nothing is rendered or written: a bad scene fails before any frame.

mod body;
mod camera;
mod caption;
mod cloth;
mod ik;
mod julia;
mod light;
mod material;
mod object;
mod particles;
mod shape;

/// The simulation's and the Julia set's defaults, for the JSON Schema.
pub use body::{DEFAULT_GRAVITY, DEFAULT_STEP};
pub use cloth::ClothDefaults;
pub use ik::{DEFAULT_IK_ITERATIONS, DEFAULT_IK_TOLERANCE};
pub use julia::{
    DEFAULT_ITERATIONS as DEFAULT_JULIA_ITERATIONS, DEFAULT_THRESHOLD as DEFAULT_JULIA_THRESHOLD,
};
pub use particles::{DEFAULT_PARTICLE_FRICTION, DEFAULT_PARTICLE_RESTITUTION};

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DVec3, Vec3};

use super::diagnostic::{Diagnostic, FieldPath, did_you_mean, improve_serde_message, locate};
use super::file::{
    CameraFile, LIGHT_KINDS, LightFile, MaterialFile, ObjectFile, PATTERN_KIND_PARAMS,
    PATTERN_SPACES, PatternFile, RenderFile, STRIPE_AXES, ScaleFile, SceneFile, ShapeFile,
};
use super::value::{
    AimTarget, AnimatedScalar, AnimatedVec3, CompiledRotation, RotationFile, ScalarFile,
    ValueError, Variables, VectorFile,
};
use super::{
    AimSpec, CameraSpec, DEFAULT_FPS, LightKindSpec, LightSpec, MAX_FPS, MAX_FRAME, MAX_FRAMES,
    MAX_OBJECTS, MAX_SCENE_BYTES, MaterialSpec, ObjectSpec, PatternKind, PatternSpec,
    ProjectionSpec, RotationSpec, Scene, SceneError, SceneSettings, fnv1a,
};
use crate::geometry::mesh::Mesh;
use crate::geometry::shape::Shape;
use crate::geometry::shapes::{Cone, Cuboid, Cylinder, Disk, Plane, Sphere, Torus};
use crate::output::image::MAX_EXPOSURE;
use crate::output::sequence::{FrameRange, OutputPattern};
use crate::render::frame::{AmbientOcclusion, RenderSettings, SettingsField};
use crate::render::material::{Material, PatternSpace};

impl Scene {
    /// Reads and validates the scene file at `path` (at most [`MAX_SCENE_BYTES`]). Mesh paths
    /// are relative to the file's folder.
    ///
    /// # Errors
    ///
    /// [`SceneError::Read`] when the file cannot be read (or is too large), else
    /// [`SceneError::Invalid`] with the place and the reason.
    pub fn load(path: &Path) -> Result<Scene> {
        let read_err = |source| SceneError::Read {
            path: path.to_path_buf(),
            source,
        };
        let size = std::fs::metadata(path).map_err(read_err)?.len();
        if size > MAX_SCENE_BYTES {
            return Err(read_err(std::io::Error::other(format!(
                "it has {size} bytes, more than the limit of {MAX_SCENE_BYTES}"
            ))));
        }
        let bytes = std::fs::read(path).map_err(read_err)?;
        let text = String::from_utf8(bytes).map_err(|e| {
            read_err(std::io::Error::other(format!(
                "it is not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            )))
        })?;
        Scene::from_text(&text, path)
    }

    /// Validates the scene text `text`, as if read from `path` (which names the file in
    /// messages and anchors relative mesh paths; it need not exist unless a mesh is used).
    pub fn from_text(text: &str, path: &Path) -> Result<Scene> {
        let loader = Loader {
            file: path,
            text,
            gltf: std::cell::RefCell::new(BTreeMap::new()),
            import_notes: std::cell::RefCell::new(Vec::new()),
        };
        let file: SceneFile = toml::from_str(text).map_err(|e| {
            SceneError::Invalid(Box::new(Diagnostic::new(
                path,
                text,
                e.span(),
                improve_serde_message(e.message()),
            )))
        })?;
        if file.imports.is_empty() {
            return loader.compile(&file);
        }
        let file = loader.with_imports(file)?;
        loader.compile(&file)
    }
}

pub(super) struct Loader<'a> {
    pub(super) file: &'a Path,
    pub(super) text: &'a str,
    /// glTF files read so far (by the imports or a mesh shape), by path: each is read once.
    pub(super) gltf: std::cell::RefCell<BTreeMap<PathBuf, Arc<crate::geometry::gltf::GltfFile>>>,
    /// What the imports left out, for the scene's notes.
    pub(super) import_notes: std::cell::RefCell<Vec<String>>,
}

pub(super) type Result<T> = std::result::Result<T, SceneError>;

/// A loaded mesh's identity: the file, smooth shading, and the glTF part it holds.
pub(super) type MeshKey = (PathBuf, bool, Option<crate::geometry::mesh::GltfPart>);

fn key(path: &FieldPath, k: &str) -> FieldPath {
    path.key(k)
}

/// The path, under `base`, of the part of a value that `e` is about: `keys[i]` and field names.
fn value_path(base: &FieldPath, e: &ValueError) -> FieldPath {
    let mut p = base.clone();
    let mut e = e;
    loop {
        match e {
            ValueError::Key { index, source } => {
                p = p.key("keys").index(*index);
                e = source;
            }
            ValueError::Field { field, source } => {
                p = p.key(field);
                e = source;
            }
            ValueError::DegenerateSegment { segment } => {
                return p.key("keys").index(*segment);
            }
            // Errors about a key's time point at its `t`.
            ValueError::KeyTime(_)
                if matches!(p.0.last(), Some(super::diagnostic::Segment::Index(_))) =>
            {
                return p.key("t");
            }
            _ => return p,
        }
    }
}

impl Loader<'_> {
    /// The file with its `[[imports]]` turned into objects (after the file's own) and the
    /// shipped materials they use (unless the file defines one of that name).
    fn with_imports(&self, mut file: SceneFile) -> Result<SceneFile> {
        let dir = self.file.parent().unwrap_or(Path::new("."));
        for (i, imp) in file.imports.clone().iter().enumerate() {
            let imported = super::import::expand(imp, dir).map_err(|e| {
                self.error(
                    &FieldPath::root().key("imports").index(i).key(e.key()),
                    e.to_string(),
                )
            })?;
            for (name, m) in imported.materials {
                file.materials.entry(name).or_insert(m);
            }
            if file.camera.is_none() {
                file.camera = imported.camera;
            }
            file.lights.extend(imported.lights);
            self.import_notes.borrow_mut().extend(imported.notes);
            if let Some(g) = imported.gltf {
                self.gltf.borrow_mut().insert(dir.join(&imp.path), g);
            }
            if file.objects.len() + imported.objects.len() > MAX_OBJECTS {
                return Err(self.error(
                    &FieldPath::root().key("imports").index(i),
                    format!("the imports make more than {MAX_OBJECTS} objects"),
                ));
            }
            file.objects.extend(imported.objects);
        }
        Ok(file)
    }

    pub(super) fn error(&self, path: &FieldPath, message: impl Into<String>) -> SceneError {
        SceneError::Invalid(Box::new(Diagnostic::new(
            self.file,
            self.text,
            locate(self.text, path),
            message.into(),
        )))
    }

    pub(super) fn value_error(&self, path: &FieldPath, what: &str, e: ValueError) -> SceneError {
        self.error(&value_path(path, &e), format!("{what}: {e}"))
    }

    pub(super) fn scalar(
        &self,
        f: &ScalarFile,
        vars: &Variables,
        path: &FieldPath,
        what: &str,
    ) -> Result<AnimatedScalar> {
        f.compile(vars).map_err(|e| self.value_error(path, what, e))
    }

    pub(super) fn vec3(
        &self,
        f: &VectorFile,
        vars: &Variables,
        path: &FieldPath,
        what: &str,
    ) -> Result<AnimatedVec3> {
        f.compile::<DVec3>(vars)
            .map_err(|e| self.value_error(path, what, e))
    }

    pub(super) fn opt_scalar(
        &self,
        f: &Option<ScalarFile>,
        default: f64,
        vars: &Variables,
        path: &FieldPath,
        what: &str,
    ) -> Result<AnimatedScalar> {
        match f {
            Some(f) => self.scalar(f, vars, path, what),
            None => Ok(AnimatedScalar::constant(default)),
        }
    }

    pub(super) fn opt_vec3(
        &self,
        f: &Option<VectorFile>,
        default: DVec3,
        vars: &Variables,
        path: &FieldPath,
        what: &str,
    ) -> Result<AnimatedVec3> {
        match f {
            Some(f) => self.vec3(f, vars, path, what),
            None => Ok(AnimatedVec3::constant(default)),
        }
    }

    /// A reference to a named thing, with a "did you mean".
    fn resolve<'n>(
        &self,
        name: &str,
        names: &'n HashMap<&'n str, usize>,
        path: &FieldPath,
        what: &str,
    ) -> Result<usize> {
        if let Some(&i) = names.get(name) {
            return Ok(i);
        }
        let mut msg = format!("there is no {what} named \"{name}\"");
        if let Some(m) = did_you_mean(name, names.keys().copied()) {
            msg.push_str(&format!("; did you mean \"{m}\"?"));
        } else if names.is_empty() {
            msg.push_str(&format!(" (the scene defines no {what}s)"));
        } else {
            let mut all: Vec<&str> = names.keys().copied().collect();
            all.sort_unstable();
            let list: Vec<String> = all.iter().take(12).map(|s| format!("\"{s}\"")).collect();
            msg.push_str(&format!(" (defined: {})", list.join(", ")));
        }
        Err(self.error(path, msg))
    }

    fn compile(&self, file: &SceneFile) -> Result<Scene> {
        let root = FieldPath::root();
        let settings = self.settings(&file.render, &root.key("render"))?;

        // [variables]: formulas of t and frame; every other value may use them by name.
        let var_names: Vec<&str> = file.variables.keys().map(String::as_str).collect();
        let vars_path = root.key("variables");
        if var_names.len() > Variables::MAX_EXTRA {
            return Err(self.error(
                &vars_path,
                format!(
                    "{} variables, more than the limit of {}",
                    var_names.len(),
                    Variables::MAX_EXTRA
                ),
            ));
        }
        let vars = Variables::new(&var_names).map_err(|e| {
            let bad = var_names
                .iter()
                .find(|n| Variables::new(&[**n]).is_err())
                .map_or(vars_path.clone(), |n| vars_path.key(n));
            self.error(&bad, format!("bad variable name: {e}"))
        })?;
        let mut variables = Vec::new();
        for (name, value) in &file.variables {
            let p = vars_path.key(name);
            variables.push(self.scalar(
                value,
                &Variables::default(),
                &p,
                &format!("variable `{name}` (it may use `t` and `frame`, not other variables)"),
            )?);
        }

        // Materials, by name; objects without one share a default.
        let mut materials = Vec::new();
        let mut material_names: HashMap<&str, usize> = HashMap::new();
        for (name, m) in &file.materials {
            let p = root.key("materials").key(name);
            material_names.insert(name.as_str(), materials.len());
            materials.push(self.material(name, m, &vars, &p)?);
        }

        // Objects: names first (references may point forwards).
        if file.objects.len() > MAX_OBJECTS {
            return Err(self.error(
                &root.key("objects"),
                format!(
                    "{} objects, more than the limit of {MAX_OBJECTS}",
                    file.objects.len()
                ),
            ));
        }
        let mut object_names: HashMap<&str, usize> = HashMap::new();
        for (i, o) in file.objects.iter().enumerate() {
            let p = root.key("objects").index(i);
            if o.name.trim().is_empty() {
                return Err(self.error(&p.key("name"), "an object needs a non-empty name"));
            }
            if let Some(prev) = object_names.insert(o.name.as_str(), i) {
                return Err(self.error(
                    &p.key("name"),
                    format!(
                        "two objects are named \"{}\" (objects {prev} and {i}); names must be unique",
                        o.name
                    ),
                ));
            }
        }
        let mut shapes: Vec<Shape> = Vec::new();
        let mut meshes: BTreeMap<MeshKey, Arc<Mesh>> = BTreeMap::new();
        let mut notes = self.import_notes.borrow().clone();
        let mut default_material: Option<u32> = None;
        let mut julia = Vec::new();
        let mut objects = Vec::with_capacity(file.objects.len());
        for (i, o) in file.objects.iter().enumerate() {
            let p = root.key("objects").index(i);
            let shape = match &o.shape {
                Some(s @ ShapeFile::Julia(_)) => {
                    let (shape, spec) = self.julia(s, shapes.len(), &vars, &p.key("shape"))?;
                    shapes.push(shape);
                    julia.push(spec);
                    Some((shapes.len() - 1) as u32)
                }
                Some(s) => {
                    shapes.push(self.shape(s, &p.key("shape"), &mut meshes, &mut notes)?);
                    Some((shapes.len() - 1) as u32)
                }
                None => None,
            };
            let material = match &o.material {
                Some(name) => {
                    self.resolve(name, &material_names, &p.key("material"), "material")? as u32
                }
                None => *default_material.get_or_insert_with(|| {
                    materials.push(default_material_spec());
                    (materials.len() - 1) as u32
                }),
            };
            if o.shape.is_none() && o.material.is_some() {
                return Err(self.error(
                    &p.key("material"),
                    format!(
                        "object \"{}\" has a material but no shape (an empty only carries its children)",
                        o.name
                    ),
                ));
            }
            objects.push(self.object(o, shape, material, &object_names, &vars, &p)?);
        }

        let (bodies, particles, cloth_world) =
            self.simulation(file, &mut objects, &vars, &variables, &settings, &shapes)?;

        let Some(camera_file) = &file.camera else {
            return Err(self.error(
                &root,
                "the scene needs a [camera] (or an [[imports]] glTF file with a camera)",
            ));
        };
        let camera = self.camera(camera_file, &object_names, &vars, &root.key("camera"))?;

        let mut lights = Vec::new();
        for (i, l) in file.lights.iter().enumerate() {
            let p = root.key("lights").index(i);
            lights.push(self.light(l, &object_names, &vars, &p)?);
        }

        // The bodies' names in `Scene::bodies` order, for captions' `{NAME.energy}`.
        let mut body_names = vec![String::new(); bodies.len()];
        for o in &objects {
            if let Some(k) = o.body {
                body_names[k] = o.name.clone();
            }
        }
        // The `[[ik]]` chains' ends in file order, for captions' `{END.ik_residual}`.
        let chain_ends: Vec<String> = file.ik.iter().map(|k| k.end.clone()).collect();
        let mut captions = Vec::new();
        for (i, c) in file.captions.iter().enumerate() {
            let p = root.key("captions").index(i);
            captions.push(self.caption(c, &object_names, &vars, &body_names, &chain_ends, &p)?);
        }

        let order = self.evaluation_order(&objects, &file.objects)?;
        let ik = self.ik_chains(file, &objects, &object_names, &vars, &order)?;
        let r = &file.render;
        let background = self.opt_vec3(
            &r.background,
            DVec3::ZERO,
            &vars,
            &root.key("render").key("background"),
            "background",
        )?;
        let ambient = self.opt_vec3(
            &r.ambient,
            DVec3::ZERO,
            &vars,
            &root.key("render").key("ambient"),
            "ambient",
        )?;

        let mut scene = Scene {
            file: self.file.to_path_buf(),
            text: self.text.to_owned(),
            hash: fnv1a(self.text.as_bytes()),
            settings,
            vars,
            variables,
            shapes,
            materials,
            lights,
            objects,
            order,
            camera,
            background,
            ambient,
            julia,
            captions,
            bodies,
            particles,
            cloths: Vec::new(),
            notes,
            ik,
        };
        // Cloths are baked once the scene can place their pins (on animated parents).
        self.cloths(file, &mut scene, &cloth_world)?;
        // Julia sets, particles and cloths were placeholders until the scene could be
        // sampled: their first frame's.
        if !scene.julia.is_empty() || !scene.particles.is_empty() || !scene.cloths.is_empty() {
            let first = scene.settings.frames.first;
            scene.shapes = scene.shapes_with_pixel_angle(first, 0.0)?.into_owned();
        }
        Ok(scene)
    }

    fn settings(&self, r: &RenderFile, p: &FieldPath) -> Result<SceneSettings> {
        let defaults = RenderSettings::default();
        let [width, height] = r.resolution.unwrap_or([defaults.width, defaults.height]);
        let render = RenderSettings {
            width,
            height,
            samples: r.samples.unwrap_or(defaults.samples),
            max_depth: r.max_depth.unwrap_or(defaults.max_depth),
            seed: r.seed.unwrap_or(defaults.seed),
            ambient_occlusion: r.ambient_occlusion.map(|ao| AmbientOcclusion {
                samples: ao.samples,
                distance: ao.distance as f32,
            }),
            transparent_background: r
                .transparent_background
                .unwrap_or(defaults.transparent_background),
            shutter: r.shutter.map_or(defaults.shutter, |s| s as f32),
            ..defaults
        };
        // One validation for every source of settings; here its errors point at the key.
        render.validate().map_err(|e| {
            let name = match e.field() {
                Some(SettingsField::Resolution) => "resolution",
                Some(SettingsField::Samples) => "samples",
                Some(SettingsField::MaxDepth) => "max_depth",
                Some(SettingsField::AmbientOcclusion) => "ambient_occlusion",
                Some(SettingsField::Shutter) => "shutter",
                // Not settable in a file.
                Some(SettingsField::Filter) | None => "",
            };
            let at = if name.is_empty() {
                p.clone()
            } else {
                key(p, name)
            };
            self.error(&at, e.to_string())
        })?;
        let fps = r.fps.unwrap_or(DEFAULT_FPS);
        if !(fps > 0.0 && fps <= MAX_FPS) {
            return Err(self.error(
                &key(p, "fps"),
                format!("fps must be a number above 0 and at most {MAX_FPS}, found {fps}"),
            ));
        }
        let [first, last] = r.frames.unwrap_or([0, 0]);
        let frames = FrameRange::new(first, last).map_err(|_| {
            self.error(
                &key(p, "frames"),
                format!("the frame range [{first}, {last}] is reversed: expected [first, last] with first <= last"),
            )
        })?;
        if last > MAX_FRAME || last - first >= MAX_FRAMES {
            return Err(self.error(
                &key(p, "frames"),
                format!(
                    "the frame range [{first}, {last}] is beyond the limits: at most {MAX_FRAMES} frames, numbered up to {MAX_FRAME}"
                ),
            ));
        }
        let output = match &r.output {
            Some(o) => o.clone(),
            None => {
                let stem = self
                    .file
                    .file_stem()
                    .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
                format!("out/{stem}/frame_####.png")
            }
        };
        OutputPattern::parse(&output).map_err(|e| self.error(&key(p, "output"), e.to_string()))?;
        let exposure = r.exposure.unwrap_or(0.0);
        if !(exposure.abs() <= MAX_EXPOSURE as f64) {
            return Err(self.error(
                &key(p, "exposure"),
                format!("exposure must be within ±{MAX_EXPOSURE} stops, found {exposure}"),
            ));
        }
        Ok(SceneSettings {
            render,
            fps,
            frames,
            output,
            exposure: exposure as f32,
        })
    }

    /// Parents and aim targets before the objects that depend on them; a cycle is an error
    /// that lists it.
    fn evaluation_order(&self, objects: &[ObjectSpec], files: &[ObjectFile]) -> Result<Vec<usize>> {
        let deps = |i: usize| -> [Option<usize>; 2] {
            let o = &objects[i];
            let target = match &o.rotate {
                RotationSpec::Aim {
                    target: AimSpec::Object(j),
                    ..
                } => Some(*j),
                _ => None,
            };
            [o.parent, target]
        };
        // Iterative depth-first search: 0 unvisited, 1 on the stack, 2 done.
        let mut state = vec![0u8; objects.len()];
        let mut order = Vec::with_capacity(objects.len());
        for start in 0..objects.len() {
            if state[start] != 0 {
                continue;
            }
            let mut stack: Vec<(usize, usize)> = vec![(start, 0)];
            state[start] = 1;
            while let Some(&mut (node, ref mut next)) = stack.last_mut() {
                let d = deps(node);
                if *next < d.len() {
                    let k = *next;
                    *next += 1;
                    let Some(dep) = d[k] else { continue };
                    match state[dep] {
                        0 => {
                            state[dep] = 1;
                            stack.push((dep, 0));
                        }
                        1 => {
                            let pos = stack.iter().position(|(n, _)| *n == dep).unwrap_or(0);
                            let mut cycle: Vec<&str> = stack[pos..]
                                .iter()
                                .map(|(n, _)| files[*n].name.as_str())
                                .collect();
                            cycle.push(files[dep].name.as_str());
                            let field = if k == 0 { "parent" } else { "rotate" };
                            return Err(self.error(
                                &objects[node].path.key(field),
                                format!(
                                    "the objects depend on each other in a cycle ({}): an object cannot be placed by its own descendant",
                                    cycle.join(" -> ")
                                ),
                            ));
                        }
                        _ => {}
                    }
                } else {
                    state[node] = 2;
                    order.push(node);
                    stack.pop();
                }
            }
        }
        Ok(order)
    }
}

pub(super) fn file_name_eq(i: usize, names: &HashMap<&str, usize>, name: &str) -> bool {
    names.get(name) == Some(&i)
}

pub(super) fn default_material_spec() -> MaterialSpec {
    let d = Material::default();
    let v3 = |v: Vec3| DVec3::new(v.x as f64, v.y as f64, v.z as f64);
    MaterialSpec {
        name: "(default)".into(),
        implicit: true,
        albedo: AnimatedVec3::constant(v3(d.albedo)),
        pattern: None,
        specular: AnimatedScalar::constant(d.specular as f64),
        shininess: AnimatedScalar::constant(d.shininess as f64),
        mirror: AnimatedScalar::constant(d.mirror as f64),
        mirror_tint: AnimatedVec3::constant(v3(d.mirror_tint)),
        transmission: AnimatedScalar::constant(d.transmission as f64),
        ior: AnimatedScalar::constant(d.ior as f64),
        emission: AnimatedVec3::constant(v3(d.emission)),
        path: FieldPath::root(),
    }
}
