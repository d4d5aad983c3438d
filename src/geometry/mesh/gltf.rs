//! glTF meshes ([`Mesh::from_gltf_file`]): one primitive, one mesh's primitives, or every
//! mesh of the file's scene flattened under its nodes' transforms into one mesh (what
//! `shape = { mesh = { path = "x.glb" } }` loads). Triangles come from `TRIANGLES`,
//! `TRIANGLE_STRIP` and `TRIANGLE_FAN` primitives (glTF 2.0 §3.7.2.1), indexed or not;
//! `NORMAL` and `TEXCOORD_0` are kept when present. Points and lines have no surface: a
//! selected one is an error, a flattened file skips them with a note.

use glam::{DMat3, DMat4, DVec3, Vec2, Vec3};

use super::file::LoadedMesh;
use super::{Mesh, MeshError};
use crate::geometry::gltf::{GltfError, GltfFile};

/// Which triangles of a glTF file make the mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum GltfPart {
    /// Every mesh that the file's scene places, under its node's world transform.
    Scene,
    /// Mesh `mesh`'s primitives (all of them, or one), untransformed.
    Mesh {
        mesh: usize,
        primitive: Option<usize>,
    },
}

/// One primitive's triangles and attributes, as the file stores them.
pub struct Primitive {
    pub positions: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
    pub normals: Option<Vec<Vec3>>,
    pub uvs: Option<Vec<Vec2>>,
}

fn vec3s(v: Vec<f32>) -> Vec<Vec3> {
    v.chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect()
}

/// Primitive `p` of mesh `m`, or `None` for points and lines.
///
/// # Errors
///
/// The mesh or primitive does not exist, has no `POSITION`, an attribute's count differs from
/// the positions', an index is out of range, or an accessor is bad ([`GltfFile::floats`]).
pub fn primitive(file: &GltfFile, m: usize, p: usize) -> Result<Option<Primitive>, GltfError> {
    use gltf::mesh::{Mode, Semantic};
    let mesh = file
        .document
        .meshes()
        .nth(m)
        .ok_or_else(|| file.invalid(format!("mesh {m} does not exist")))?;
    let prim = mesh.primitives().nth(p).ok_or_else(|| {
        file.invalid(format!(
            "mesh {m} has {} primitives, not {}",
            mesh.primitives().len(),
            p + 1
        ))
    })?;
    let mode = prim.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        return Ok(None);
    }
    let what = |a: &str| format!("{a} of mesh {m} primitive {p}");
    let position = prim
        .get(&Semantic::Positions)
        .ok_or_else(|| file.invalid(format!("mesh {m} primitive {p} has no POSITION")))?;
    let positions = vec3s(file.floats(position.index(), 3, &what("POSITION"))?);
    let n = positions.len();
    let count_check = |len: usize, attribute: &str| {
        if len == n {
            Ok(())
        } else {
            Err(file.invalid(format!(
                "{} has {len} entries for {n} positions",
                what(attribute)
            )))
        }
    };
    let normals = match prim.get(&Semantic::Normals) {
        Some(a) => {
            let v = vec3s(file.floats(a.index(), 3, &what("NORMAL"))?);
            count_check(v.len(), "NORMAL")?;
            Some(v)
        }
        None => None,
    };
    let uvs = match prim.get(&Semantic::TexCoords(0)) {
        Some(a) => {
            let v: Vec<Vec2> = file
                .floats(a.index(), 2, &what("TEXCOORD_0"))?
                .chunks_exact(2)
                .map(|c| Vec2::new(c[0], c[1]))
                .collect();
            count_check(v.len(), "TEXCOORD_0")?;
            Some(v)
        }
        None => None,
    };
    let list: Vec<u32> = match prim.indices() {
        Some(a) => file.indices(a.index(), &what("indices"))?,
        None => (0..n as u32).collect(),
    };
    if let Some(bad) = list.iter().find(|&&i| i as usize >= n) {
        return Err(file.invalid(format!(
            "{} refers to vertex {bad}, but there are {n} positions",
            what("indices")
        )));
    }
    let indices: Vec<[u32; 3]> = match mode {
        Mode::Triangles => list.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        // Strips alternate their winding so every triangle keeps the first one's.
        Mode::TriangleStrip => (2..list.len())
            .map(|i| {
                if i % 2 == 0 {
                    [list[i - 2], list[i - 1], list[i]]
                } else {
                    [list[i - 1], list[i - 2], list[i]]
                }
            })
            .collect(),
        _ => (2..list.len())
            .map(|i| [list[0], list[i - 1], list[i]])
            .collect(),
    };
    Ok(Some(Primitive {
        positions,
        indices,
        normals,
        uvs,
    }))
}

/// `world_from_node` of every node the scene places, in depth-first order from the scene's
/// roots (the file's node graph is a forest, [`GltfFile::open`]).
pub fn world_transforms(file: &GltfFile) -> Vec<(usize, DMat4)> {
    let nodes: Vec<gltf::Node> = file.document.nodes().collect();
    let mut out = Vec::new();
    let mut stack: Vec<(usize, DMat4)> = file
        .root_nodes()
        .into_iter()
        .rev()
        .map(|n| (n, DMat4::IDENTITY))
        .collect();
    while let Some((n, parent)) = stack.pop() {
        let local = local_matrix(&nodes[n]);
        let world = parent * local;
        out.push((n, world));
        let children: Vec<usize> = nodes[n].children().map(|c| c.index()).collect();
        stack.extend(children.into_iter().rev().map(|c| (c, world)));
    }
    out
}

/// A node's `parent_from_node`: its matrix, or `T · R · S`.
pub fn local_matrix(node: &gltf::Node) -> DMat4 {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)))
        }
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let [x, y, z, w] = rotation.map(f64::from);
            DMat4::from_scale_rotation_translation(
                DVec3::from_array(scale.map(f64::from)),
                glam::DQuat::from_xyzw(x, y, z, w).normalize(),
                DVec3::from_array(translation.map(f64::from)),
            )
        }
    }
}

impl Mesh {
    /// The mesh of `part` of a glTF file. `smooth` shades with the file's normals (or computed
    /// ones where a primitive has none). Primitives are concatenated in order; in
    /// [`GltfPart::Scene`] each under its node's world transform (normals by the inverse
    /// transpose, the winding reversed where the transform mirrors, as glTF 2.0 §3.7.4 says).
    ///
    /// # Errors
    ///
    /// [`MeshError::Gltf`] for a bad file, a missing mesh or primitive, a selected primitive
    /// of points or lines, or no triangles at all; [`MeshError::InFile`] when the triangles do
    /// not make a valid mesh ([`Mesh::from_triangles`]).
    pub fn from_gltf_file(
        file: &GltfFile,
        smooth: bool,
        part: GltfPart,
    ) -> Result<LoadedMesh, MeshError> {
        let mut positions = Vec::new();
        let mut indices = Vec::new();
        let mut normals: Vec<Vec3> = Vec::new();
        let mut uvs: Vec<Vec2> = Vec::new();
        let (mut all_normals, mut all_uvs) = (true, true);
        let mut skipped = 0;
        let mut pieces: Vec<(usize, usize, DMat4)> = Vec::new();
        match part {
            GltfPart::Scene => {
                for (n, world) in world_transforms(file) {
                    if let Some(mesh) = file.document.nodes().nth(n).and_then(|n| n.mesh()) {
                        for p in 0..mesh.primitives().len() {
                            pieces.push((mesh.index(), p, world));
                        }
                    }
                }
            }
            GltfPart::Mesh { mesh, primitive } => {
                let count = file
                    .document
                    .meshes()
                    .nth(mesh)
                    .ok_or_else(|| file.invalid(format!("mesh {mesh} does not exist")))?
                    .primitives()
                    .len();
                match primitive {
                    Some(p) => pieces.push((mesh, p, DMat4::IDENTITY)),
                    None => pieces.extend((0..count).map(|p| (mesh, p, DMat4::IDENTITY))),
                }
            }
        }
        for (m, p, world) in pieces {
            let Some(prim) = primitive(file, m, p)? else {
                if matches!(
                    part,
                    GltfPart::Mesh {
                        primitive: Some(_),
                        ..
                    }
                ) {
                    return Err(file
                        .invalid(format!("mesh {m} primitive {p} is points or lines"))
                        .into());
                }
                skipped += 1;
                continue;
            };
            let base = u32::try_from(positions.len()).map_err(|_| MeshError::TooManyVertices)?;
            let linear = DMat3::from_mat4(world);
            let normal_map = linear.inverse().transpose();
            let mirrored = linear.determinant() < 0.0;
            positions.extend(prim.positions.iter().map(|&v| {
                if world == DMat4::IDENTITY {
                    v
                } else {
                    world.transform_point3(v.as_dvec3()).as_vec3()
                }
            }));
            indices.extend(prim.indices.iter().map(|t| {
                let t = t.map(|i| i + base);
                if mirrored { [t[0], t[2], t[1]] } else { t }
            }));
            match prim.normals {
                Some(ns) if all_normals => normals.extend(ns.iter().map(|&n| {
                    if world == DMat4::IDENTITY {
                        n
                    } else {
                        (normal_map * n.as_dvec3()).normalize_or_zero().as_vec3()
                    }
                })),
                _ => all_normals = false,
            }
            match prim.uvs {
                Some(uv) if all_uvs => uvs.extend(uv),
                _ => all_uvs = false,
            }
        }
        if indices.is_empty() {
            return Err(file.invalid("no triangles to make a mesh of").into());
        }
        let mesh = Mesh::from_triangles(
            positions,
            indices,
            all_normals.then_some(normals),
            all_uvs.then_some(uvs),
            smooth,
        )
        .map_err(|source| MeshError::InFile {
            path: file.path.clone(),
            source: Box::new(source),
        })?;
        let notes = if skipped > 0 {
            vec![format!(
                "{}: {skipped} primitives of points or lines are not drawn",
                file.path.display()
            )]
        } else {
            Vec::new()
        };
        Ok(LoadedMesh { mesh, notes })
    }
}
