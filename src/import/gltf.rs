//! glTF 2.0 scenes as plain data ([`read`]): the nodes of the file's scene with their names,
//! parents and local TRS (a `matrix` decomposed, as §3.5.2 requires it to be decomposable),
//! the meshes' primitives and their materials' factors, cameras, punctual lights
//! (`KHR_lights_punctual`) and the animations' channels with their key times and values
//! checked (glTF 2.0 §3.11: inputs strictly increasing, outputs one per input, three for
//! `CUBICSPLINE`: in-tangent, value, out-tangent). The file itself is read by
//! [`crate::geometry::gltf`]; the scene layer turns this data into objects
//! (`scene::import::gltf`).

use std::path::Path;

use glam::{DMat4, DQuat, DVec3, DVec4};

use crate::geometry::gltf::{GltfError, GltfFile};
use crate::geometry::mesh::local_matrix;

/// A node of the imported scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// The file's name for it, if any.
    pub name: Option<String>,
    /// Its parent node (`None` for the scene's roots).
    pub parent: Option<usize>,
    pub translation: DVec3,
    pub rotation: DQuat,
    pub scale: DVec3,
    pub mesh: Option<usize>,
    pub camera: Option<usize>,
    pub light: Option<usize>,
    /// The node has a skin (not imported: drawn in its bind pose).
    pub skinned: bool,
}

/// A mesh: its primitives' materials (`None`: glTF's default material) and whether each has
/// triangles (points and lines are not drawn).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshInfo {
    pub name: Option<String>,
    pub primitives: Vec<PrimitiveInfo>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrimitiveInfo {
    pub material: Option<usize>,
    pub triangles: bool,
    /// The primitive brings `NORMAL`s (then it is shaded smooth with them).
    pub normals: bool,
}

/// A material's metallic-roughness factors (linear) and emission.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialInfo {
    pub name: Option<String>,
    pub base_color: DVec4,
    pub metallic: f64,
    pub roughness: f64,
    pub emissive: DVec3,
    /// The base colour texture's image index, if any.
    pub base_color_texture: Option<usize>,
}

/// A camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraInfo {
    /// Vertical field of view, radians.
    Perspective { yfov: f64 },
    /// Half the vertical extent, scene units.
    Orthographic { ymag: f64 },
}

/// A punctual light: colour times intensity (candela for point and spot, lux for
/// directional), as the extension defines it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightInfo {
    Directional {
        irradiance: DVec3,
    },
    Point {
        intensity: DVec3,
    },
    /// A spot: imported as a point light (the renderer has no cones).
    Spot {
        intensity: DVec3,
    },
}

/// Which part of a node's transform a channel animates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Property {
    Translation,
    Rotation,
    Scale,
}

/// A sampler's interpolation (glTF 2.0 Appendix C).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    Step,
    Linear,
    CubicSpline,
}

/// One animation channel: per key a time, a value and (for `CUBICSPLINE`) the in- and
/// out-tangents, each of 3 components (4 for rotations, `[x, y, z, w]` as the file stores
/// them).
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    pub node: usize,
    pub property: Property,
    pub interpolation: Interpolation,
    pub times: Vec<f64>,
    pub values: Vec<Vec<f64>>,
    pub in_tangents: Vec<Vec<f64>>,
    pub out_tangents: Vec<Vec<f64>>,
}

/// An animation: its name and channels (morph-target weights are left out).
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    pub name: Option<String>,
    pub channels: Vec<Channel>,
}

/// The plain data of a glTF file.
pub struct Gltf {
    pub file: GltfFile,
    pub nodes: Vec<Node>,
    /// The nodes the scene places, parents before children.
    pub order: Vec<usize>,
    pub meshes: Vec<MeshInfo>,
    pub materials: Vec<MaterialInfo>,
    pub cameras: Vec<CameraInfo>,
    pub lights: Vec<LightInfo>,
    pub animations: Vec<Animation>,
    /// What the import leaves out (skins, morph targets), one line each.
    pub notes: Vec<String>,
}

fn f64s(v: [f32; 3]) -> DVec3 {
    DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}

/// A node's local transform as `(T, R, S)`: the file's TRS, or its matrix decomposed.
fn trs(node: &gltf::Node) -> (DVec3, DQuat, DVec3) {
    match node.transform() {
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let [x, y, z, w] = rotation.map(f64::from);
            let q = DQuat::from_xyzw(x, y, z, w);
            let len = q.length();
            let q = if len > 0.0 && len.is_finite() {
                q / len
            } else {
                DQuat::IDENTITY
            };
            (f64s(translation), q, f64s(scale))
        }
        gltf::scene::Transform::Matrix { .. } => {
            let m: DMat4 = local_matrix(node);
            let (s, r, t) = m.to_scale_rotation_translation();
            (t, r.normalize(), s)
        }
    }
}

/// Reads a glTF file's scene.
///
/// # Errors
///
/// [`GltfError`] naming the file: it cannot be read or is invalid ([`GltfFile::open`]), a
/// transform is not finite, or an animation sampler is bad (key times not finite or not
/// strictly increasing, an output count that does not match, values of the wrong type).
pub fn read(path: &Path) -> Result<Gltf, GltfError> {
    let file = GltfFile::open(path)?;
    let mut notes = Vec::new();
    let doc = &file.document;
    let mut nodes = Vec::new();
    for node in doc.nodes() {
        let (translation, rotation, scale) = trs(&node);
        if !(translation.is_finite() && rotation.is_finite() && scale.is_finite()) {
            return Err(file.invalid(format!(
                "node {}: its transform is not finite",
                node.index()
            )));
        }
        nodes.push(Node {
            name: node.name().map(str::to_owned),
            parent: file.parents[node.index()],
            translation,
            rotation,
            scale,
            mesh: node.mesh().map(|m| m.index()),
            camera: node.camera().map(|c| c.index()),
            light: node.light().map(|l| l.index()),
            skinned: node.skin().is_some(),
        });
    }
    let order: Vec<usize> = crate::geometry::mesh::world_transforms(&file)
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    if order.iter().any(|&n| nodes[n].skinned) {
        notes.push(format!(
            "{}: skins are not imported; skinned meshes are drawn in their bind pose",
            path.display()
        ));
    }
    let meshes = doc
        .meshes()
        .map(|m| MeshInfo {
            name: m.name().map(str::to_owned),
            primitives: m
                .primitives()
                .map(|p| PrimitiveInfo {
                    material: p.material().index(),
                    triangles: matches!(
                        p.mode(),
                        gltf::mesh::Mode::Triangles
                            | gltf::mesh::Mode::TriangleStrip
                            | gltf::mesh::Mode::TriangleFan
                    ),
                    normals: p.get(&gltf::mesh::Semantic::Normals).is_some(),
                })
                .collect(),
        })
        .collect();
    let materials = doc
        .materials()
        .map(|m| {
            let pbr = m.pbr_metallic_roughness();
            let c = pbr.base_color_factor().map(f64::from);
            MaterialInfo {
                name: m.name().map(str::to_owned),
                base_color: DVec4::from_array(c),
                metallic: pbr.metallic_factor() as f64,
                roughness: pbr.roughness_factor() as f64,
                emissive: f64s(m.emissive_factor()),
                base_color_texture: pbr
                    .base_color_texture()
                    .map(|t| t.texture().source().index()),
            }
        })
        .collect();
    let cameras = doc
        .cameras()
        .map(|c| match c.projection() {
            gltf::camera::Projection::Perspective(p) => CameraInfo::Perspective {
                yfov: p.yfov() as f64,
            },
            gltf::camera::Projection::Orthographic(o) => CameraInfo::Orthographic {
                ymag: o.ymag() as f64,
            },
        })
        .collect();
    let lights = match doc.lights() {
        Some(lights) => lights
            .map(|l| {
                let power = f64s(l.color()) * l.intensity() as f64;
                match l.kind() {
                    gltf::khr_lights_punctual::Kind::Directional => {
                        LightInfo::Directional { irradiance: power }
                    }
                    gltf::khr_lights_punctual::Kind::Point => LightInfo::Point { intensity: power },
                    gltf::khr_lights_punctual::Kind::Spot { .. } => {
                        LightInfo::Spot { intensity: power }
                    }
                }
            })
            .collect(),
        None => Vec::new(),
    };
    let mut animations = Vec::new();
    for anim in doc.animations() {
        let mut channels = Vec::new();
        for ch in anim.channels() {
            let property = match ch.target().property() {
                gltf::animation::Property::Translation => Property::Translation,
                gltf::animation::Property::Rotation => Property::Rotation,
                gltf::animation::Property::Scale => Property::Scale,
                gltf::animation::Property::MorphTargetWeights => {
                    notes.push(format!(
                        "{}: animation {}: morph target weights are not imported",
                        path.display(),
                        anim.index()
                    ));
                    continue;
                }
            };
            channels.push(channel(&file, anim.index(), &ch, property)?);
        }
        animations.push(Animation {
            name: anim.name().map(str::to_owned),
            channels,
        });
    }
    Ok(Gltf {
        nodes,
        order,
        meshes,
        materials,
        cameras,
        lights,
        animations,
        notes,
        file,
    })
}

/// One channel's sampler read and checked.
fn channel(
    file: &GltfFile,
    a: usize,
    ch: &gltf::animation::Channel,
    property: Property,
) -> Result<Channel, GltfError> {
    let sampler = ch.sampler();
    let interpolation = match sampler.interpolation() {
        gltf::animation::Interpolation::Step => Interpolation::Step,
        gltf::animation::Interpolation::Linear => Interpolation::Linear,
        gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
    };
    let what = format!("animation {a} channel {}", ch.index());
    let times: Vec<f64> = file
        .floats(sampler.input().index(), 1, &format!("{what} input"))?
        .into_iter()
        .map(f64::from)
        .collect();
    if times.is_empty() {
        return Err(file.invalid(format!("{what}: the sampler has no keys")));
    }
    if let Some(i) = times.windows(2).position(|w| !(w[1] > w[0])) {
        return Err(file.invalid(format!(
            "{what}: key times must increase strictly, but key {} is at {} s and key {} at {} s",
            i,
            times[i],
            i + 1,
            times[i + 1]
        )));
    }
    let components = if property == Property::Rotation { 4 } else { 3 };
    let flat = file.floats(
        sampler.output().index(),
        components,
        &format!("{what} output"),
    )?;
    let per_key = if interpolation == Interpolation::CubicSpline {
        3
    } else {
        1
    };
    let n = times.len();
    if flat.len() != n * per_key * components {
        return Err(file.invalid(format!(
            "{what}: {n} key times need {} output values, the sampler has {}",
            n * per_key,
            flat.len() / components
        )));
    }
    let element = |i: usize| -> Vec<f64> {
        flat[i * components..(i + 1) * components]
            .iter()
            .map(|&v| v as f64)
            .collect()
    };
    let (values, in_tangents, out_tangents) = if per_key == 3 {
        (
            (0..n).map(|k| element(3 * k + 1)).collect(),
            (0..n).map(|k| element(3 * k)).collect(),
            (0..n).map(|k| element(3 * k + 2)).collect(),
        )
    } else {
        ((0..n).map(element).collect(), Vec::new(), Vec::new())
    };
    Ok(Channel {
        node: ch.target().node().index(),
        property,
        interpolation,
        times,
        values,
        in_tangents,
        out_tangents,
    })
}
