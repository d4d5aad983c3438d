//! `[[imports]]` of a glTF 2.0 file: its scene's nodes as objects, its materials, its first
//! camera and its punctual lights, and one animation's channels as the scene's own tracks.
//!
//! - Every node the scene places is an object `NAME/node name` (`NAME/3` for node 3 when it
//!   has no name; a name already taken gets `#index`), parented like the file's hierarchy (the
//!   roots on the import's `parent`, else the world), with the node's `translate`, `rotate`
//!   and `scale` (a `matrix` decomposed). `scale` multiplies the roots (their translation and
//!   scale), so the whole model scales about the import's origin.
//! - A node's mesh is drawn by mesh shapes that name the file's mesh and primitive
//!   (`shape = { mesh = { path, gltf_mesh, gltf_primitive } }`, read once by the loader and
//!   shared by every node that uses it): the node itself carries a mesh of one triangle
//!   primitive; with several, each is a child `NAME/node/primitive P`. Primitives with normals
//!   are smooth with them.
//! - Materials become `[materials."NAME/material name"]` (`NAME/material M` unnamed, and
//!   `NAME/default` for primitives without one) unless the scene defines that name; the
//!   mapping from metallic-roughness is [`material`]'s.
//! - The animation (`animation`, by name or index; default the first) drives its nodes'
//!   `translate`, `rotate` and `scale` through keyframe tracks: `STEP` is `step`, `LINEAR`
//!   is `linear` (vectors) and `slerp` (rotations, the shortest path after the core's
//!   hemisphere alignment), `CUBICSPLINE` is `hermite` with the file's tangents (rotations:
//!   the quaternion's components, then normalized), all as glTF 2.0 Appendix C defines them.
//!   Key time `t` plays at `start + t / speed` (tangents times `speed`); the tracks hold
//!   outside their keys (times clamp at the ends).
//! - The first node with a camera (depth first) gives the scene's camera, unless the scene
//!   has a `[camera]` or `camera = false`: a camera riding on the node, looking down its −Z
//!   with its +Y up, as glTF cameras do. Every node with a punctual light adds a light unless
//!   `lights = false`: point and spot lights ride on their node (a spot as a point light: the
//!   renderer has no cones), a directional light shines along its node's −Z in the rest pose.

use std::collections::HashSet;
use std::sync::Arc;

use glam::{DMat3, DQuat, DVec3};

use super::{ImportError, Imported, MIN_FRAME_STEP, check_name, empty, key_err, timing};
use crate::import::gltf::{
    CameraInfo, Channel, Gltf, Interpolation, LightInfo, MaterialInfo, Property,
};
use crate::scene::file::{
    CameraFile, ImportFile, LightFile, MaterialFile, NameOrIndex, ScaleFile, ShapeFile,
};
use crate::scene::value::{
    KeyFile, OrientationFile, RotationFile, RotationKeyFile, RotationTrackFile, ScalarFile,
    TrackFile, VectorFile,
};

/// The Blinn-Phong exponent of a GGX roughness: `2 / α² − 2` with `α = roughness²` (Walter et
/// al., "Microfacet Models for Refraction through Rough Surfaces", EGSR 2007, §5.2), between 1
/// and 10 000.
pub fn shininess(roughness: f64) -> f64 {
    let a = (roughness * roughness).max(1e-4);
    (2.0 / (a * a) - 2.0).clamp(1.0, 10_000.0)
}

/// The nearest of the renderer's materials to a glTF metallic-roughness material:
///
/// - a polished metal (`metallic ≥ 0.5`, `roughness < 0.25`) is a mirror tinted by the base
///   colour;
/// - a rough metal is Lambert in the base colour with a full Blinn-Phong highlight
///   (`specular = 1`, [`shininess`] of the roughness);
/// - a dielectric is Lambert in the base colour with a highlight of its Fresnel reflectance at
///   normal incidence, `specular = 0.04` (none at roughness 1);
/// - `emissiveFactor` is the emission; alpha is ignored.
pub fn material(m: &MaterialInfo) -> MaterialFile {
    let c = m.base_color.truncate();
    let rgb = vec![c.x, c.y, c.z];
    let mut out = MaterialFile {
        emission: (m.emissive != DVec3::ZERO)
            .then(|| VectorFile::Constant(vec![m.emissive.x, m.emissive.y, m.emissive.z])),
        ..MaterialFile::default()
    };
    if m.metallic >= 0.5 && m.roughness < 0.25 {
        out.mirror = Some(ScalarFile::Constant(1.0));
        out.mirror_tint = Some(VectorFile::Constant(rgb.clone()));
        out.albedo = Some(VectorFile::Constant(rgb));
    } else if m.metallic >= 0.5 {
        out.albedo = Some(VectorFile::Constant(rgb));
        out.specular = Some(ScalarFile::Constant(1.0));
        out.shininess = Some(ScalarFile::Constant(shininess(m.roughness)));
    } else {
        out.albedo = Some(VectorFile::Constant(rgb));
        if m.roughness < 1.0 {
            out.specular = Some(ScalarFile::Constant(0.04));
            out.shininess = Some(ScalarFile::Constant(shininess(m.roughness)));
        }
    }
    out
}

/// glTF's default material (§3.9.6): base colour 1, metallic 1, roughness 1.
fn default_material() -> MaterialInfo {
    MaterialInfo {
        name: None,
        base_color: glam::DVec4::ONE,
        metallic: 1.0,
        roughness: 1.0,
        emissive: DVec3::ZERO,
        base_color_texture: None,
    }
}

fn v3(v: DVec3) -> Vec<f64> {
    vec![v.x, v.y, v.z]
}

/// Names unique within the import: `base`, else `base#index`.
struct Names(HashSet<String>);

impl Names {
    fn take(&mut self, base: String, index: usize) -> String {
        let name = if self.0.contains(&base) {
            format!("{base}#{index}")
        } else {
            base
        };
        self.0.insert(name.clone());
        name
    }
}

/// The objects, materials, camera and lights of a read glTF file under the import's options.
///
/// # Errors
///
/// An option that does not apply (`interpolate`, `skeleton`, `material`) or is out of range,
/// an animation that does not exist, or keys that `speed` brings closer than 1e-6 s or past
/// ±1e9 s.
pub fn objects(data: Gltf, imp: &ImportFile) -> Result<Imported, ImportError> {
    check_name(imp)?;
    for (key, set) in [
        ("interpolate", imp.interpolate.is_some()),
        ("skeleton", imp.skeleton.is_some()),
        ("material", imp.material.is_some()),
    ] {
        if set {
            return Err(key_err(
                key,
                format!("`{key}` applies to BVH imports only (glTF files name their own)"),
            ));
        }
    }
    let (scale, start, speed) = timing(imp)?;
    let animation = match &imp.animation {
        None => data.animations.first(),
        Some(NameOrIndex::Index(i)) => Some(
            usize::try_from(*i)
                .ok()
                .and_then(|i| data.animations.get(i))
                .ok_or_else(|| {
                    key_err(
                        "animation",
                        format!(
                            "animation {i} does not exist ({} animations)",
                            data.animations.len()
                        ),
                    )
                })?,
        ),
        Some(NameOrIndex::Name(n)) => Some(
            data.animations
                .iter()
                .find(|a| a.name.as_deref() == Some(n))
                .ok_or_else(|| {
                    let names: Vec<String> = data
                        .animations
                        .iter()
                        .enumerate()
                        .map(|(i, a)| a.name.clone().unwrap_or_else(|| i.to_string()))
                        .collect();
                    key_err(
                        "animation",
                        format!(
                            "no animation is named \"{n}\" (the file has: {})",
                            names.join(", ")
                        ),
                    )
                })?,
        ),
    };
    let mut notes = data.notes.clone();
    let mut names = Names(HashSet::new());
    let mut node_name = vec![String::new(); data.nodes.len()];
    for &n in &data.order {
        let base = match &data.nodes[n].name {
            Some(s) if !s.is_empty() => format!("{}/{s}", imp.name),
            _ => format!("{}/{n}", imp.name),
        };
        node_name[n] = names.take(base, n);
    }
    let path = imp.path.clone();
    let mut material_names: Vec<Option<String>> = vec![None; data.materials.len()];
    let mut default_used = false;
    let mut materials = Vec::new();
    let mut material_name =
        |index: Option<usize>, materials: &mut Vec<(String, MaterialFile)>| match index {
            Some(i) => {
                if material_names[i].is_none() {
                    let m = &data.materials[i];
                    let base = match &m.name {
                        Some(s) if !s.is_empty() => format!("{}/{s}", imp.name),
                        _ => format!("{}/material {i}", imp.name),
                    };
                    let name = if materials.iter().any(|(n, _)| *n == base) {
                        format!("{base}#{i}")
                    } else {
                        base
                    };
                    materials.push((name.clone(), material(m)));
                    material_names[i] = Some(name);
                }
                material_names[i].clone().unwrap_or_default()
            }
            None => {
                let name = format!("{}/default", imp.name);
                if !default_used {
                    default_used = true;
                    materials.push((name.clone(), material(&default_material())));
                }
                name
            }
        };
    let channels_of = |n: usize, property: Property| -> Option<&Channel> {
        animation?
            .channels
            .iter()
            .find(|c| c.node == n && c.property == property)
    };
    let mut objects = Vec::new();
    let mut camera = None;
    let mut lights = Vec::new();
    let world = crate::geometry::mesh::world_transforms(&data.file);
    for &(n, world_from_node) in &world {
        let node = &data.nodes[n];
        let root = node.parent.is_none();
        let gain = if root { scale } else { 1.0 };
        let mut o = empty(
            node_name[n].clone(),
            match node.parent {
                Some(p) => Some(node_name[p].clone()),
                None => imp.parent.clone(),
            },
        );
        let retime = |c| Retime {
            start,
            speed,
            gain,
            c,
        };
        o.translate = match channels_of(n, Property::Translation) {
            Some(c) => Some(VectorFile::Track(retime(c).vector()?)),
            None if node.translation != DVec3::ZERO || gain != 1.0 => {
                Some(VectorFile::Constant(v3(node.translation * gain)))
            }
            None => None,
        };
        o.rotate = match channels_of(n, Property::Rotation) {
            Some(c) => Some(RotationFile::Track(retime(c).rotation()?)),
            None if node.rotation != DQuat::IDENTITY => {
                Some(RotationFile::Constant(OrientationFile::Quat {
                    quat_wxyz: wxyz(node.rotation),
                }))
            }
            None => None,
        };
        o.scale = match channels_of(n, Property::Scale) {
            Some(c) => Some(ScaleFile::Vector(VectorFile::Track(retime(c).vector()?))),
            None if node.scale != DVec3::ONE || gain != 1.0 => Some(ScaleFile::Vector(
                VectorFile::Constant(v3(node.scale * gain)),
            )),
            None => None,
        };
        let mut children = Vec::new();
        if let Some(m) = node.mesh {
            let prims: Vec<usize> = (0..data.meshes[m].primitives.len())
                .filter(|&p| data.meshes[m].primitives[p].triangles)
                .collect();
            let shape = |p: usize| ShapeFile::Mesh {
                path: path.clone(),
                smooth: Some(data.meshes[m].primitives[p].normals),
                gltf_mesh: Some(m as u64),
                gltf_primitive: Some(p as u64),
            };
            if let [p] = prims[..] {
                o.shape = Some(shape(p));
                o.material = Some(material_name(
                    data.meshes[m].primitives[p].material,
                    &mut materials,
                ));
            } else {
                for p in prims {
                    let mut c = empty(
                        format!("{}/primitive {p}", node_name[n]),
                        Some(node_name[n].clone()),
                    );
                    c.shape = Some(shape(p));
                    c.material = Some(material_name(
                        data.meshes[m].primitives[p].material,
                        &mut materials,
                    ));
                    children.push(c);
                }
            }
        }
        if let Some(c) = node.camera
            && imp.camera != Some(false)
        {
            if camera.is_none() {
                camera = Some(camera_file(data.cameras[c], &node_name[n], world_from_node));
            } else {
                notes.push(format!(
                    "{}: node {n}'s camera is not used (the first camera is)",
                    data.file.path.display()
                ));
            }
        }
        if let Some(l) = node.light
            && imp.lights != Some(false)
        {
            lights.push(light_file(data.lights[l], &node_name[n], world_from_node));
            if let LightInfo::Spot { .. } = data.lights[l] {
                notes.push(format!(
                    "{}: node {n}'s spot light is a point light (the renderer has no cones)",
                    data.file.path.display()
                ));
            }
        }
        objects.push(o);
        objects.extend(children);
    }
    Ok(Imported {
        objects,
        materials,
        lights,
        camera,
        notes,
        gltf: Some(Arc::new(data.file)),
    })
}

fn wxyz(q: DQuat) -> Vec<f64> {
    vec![q.w, q.x, q.y, q.z]
}

fn camera_file(c: CameraInfo, node: &str, _world: glam::DMat4) -> CameraFile {
    let (fov_deg, orthographic_height) = match c {
        CameraInfo::Perspective { yfov } => (Some(ScalarFile::Constant(yfov.to_degrees())), None),
        CameraInfo::Orthographic { ymag } => (None, Some(ScalarFile::Constant(2.0 * ymag))),
    };
    CameraFile {
        position: Some(VectorFile::Constant(vec![0.0, 0.0, 0.0])),
        orbit: None,
        look_at: None,
        look_at_object: None,
        rotate: None,
        up: None,
        fov_deg,
        orthographic_height,
        aperture: None,
        focus_distance: None,
        parent: Some(node.to_owned()),
    }
}

fn light_file(l: LightInfo, node: &str, world: glam::DMat4) -> LightFile {
    let mut out = LightFile {
        kind: "point".into(),
        position: None,
        intensity: None,
        direction: None,
        irradiance: None,
        radius: None,
        parent: None,
    };
    match l {
        LightInfo::Point { intensity } | LightInfo::Spot { intensity } => {
            out.position = Some(VectorFile::Constant(vec![0.0, 0.0, 0.0]));
            out.intensity = Some(VectorFile::Constant(v3(intensity)));
            out.parent = Some(node.to_owned());
        }
        LightInfo::Directional { irradiance } => {
            let d = (DMat3::from_mat4(world) * DVec3::NEG_Z).normalize_or(DVec3::NEG_Y);
            out.kind = "directional".into();
            out.direction = Some(VectorFile::Constant(v3(d)));
            out.irradiance = Some(VectorFile::Constant(v3(irradiance)));
        }
    }
    out
}

/// One channel re-timed into scene time.
struct Retime<'a> {
    start: f64,
    speed: f64,
    /// The import's `scale` for a root's translation and scale, else 1.
    gain: f64,
    c: &'a Channel,
}

impl Retime<'_> {
    fn times(&self) -> Result<Vec<f64>, ImportError> {
        let times: Vec<f64> = self
            .c
            .times
            .iter()
            .map(|t| self.start + t / self.speed)
            .collect();
        if let Some(w) = times.windows(2).find(|w| !(w[1] - w[0] >= MIN_FRAME_STEP)) {
            return Err(key_err(
                "speed",
                format!(
                    "speed {} brings two keys of node {} to {} s and {} s, closer than \
                     {MIN_FRAME_STEP} s",
                    self.speed, self.c.node, w[0], w[1]
                ),
            ));
        }
        if let Some(t) = times.iter().find(|t| !(t.abs() <= 1e9)) {
            return Err(key_err(
                "speed",
                format!(
                    "a key of node {} falls at {t} s, beyond ±1e9 s",
                    self.c.node
                ),
            ));
        }
        Ok(times)
    }

    fn mode(&self, rotation: bool) -> &'static str {
        match self.c.interpolation {
            Interpolation::Step => "step",
            Interpolation::Linear if rotation => "slerp",
            Interpolation::Linear => "linear",
            Interpolation::CubicSpline => "hermite",
        }
    }

    fn cubic(&self) -> bool {
        self.c.interpolation == Interpolation::CubicSpline
    }

    fn vector(&self) -> Result<TrackFile<Vec<f64>>, ImportError> {
        let times = self.times()?;
        let g = self.gain;
        let tangent = |v: &Vec<f64>| v.iter().map(|x| x * g * self.speed).collect::<Vec<f64>>();
        let keys = times
            .iter()
            .enumerate()
            .map(|(k, &t)| KeyFile {
                t,
                value: self.c.values[k].iter().map(|x| x * g).collect(),
                in_tangent: self.cubic().then(|| tangent(&self.c.in_tangents[k])),
                out_tangent: self.cubic().then(|| tangent(&self.c.out_tangents[k])),
                handle_in: None,
                handle_out: None,
            })
            .collect();
        Ok(TrackFile {
            interpolate: self.mode(false).into(),
            keys,
            easing: None,
            extrapolate: None,
            constant_speed: None,
        })
    }

    fn rotation(&self) -> Result<RotationTrackFile, ImportError> {
        let times = self.times()?;
        // The file stores [x, y, z, w]; the scene writes [w, x, y, z].
        let wxyz =
            |v: &Vec<f64>, gain: f64| vec![v[3] * gain, v[0] * gain, v[1] * gain, v[2] * gain];
        let keys = times
            .iter()
            .enumerate()
            .map(|(k, &t)| RotationKeyFile {
                t,
                orientation: OrientationFile::Quat {
                    quat_wxyz: wxyz(&self.c.values[k], 1.0),
                },
                in_tangent: self
                    .cubic()
                    .then(|| wxyz(&self.c.in_tangents[k], self.speed)),
                out_tangent: self
                    .cubic()
                    .then(|| wxyz(&self.c.out_tangents[k], self.speed)),
            })
            .collect();
        Ok(RotationTrackFile {
            interpolate: self.mode(true).into(),
            order: None,
            keys,
            easing: None,
            extrapolate: None,
            constant_speed: None,
        })
    }
}
