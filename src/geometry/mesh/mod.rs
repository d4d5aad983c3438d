//! Triangle meshes: validation, vertex normals, OBJ loading, and ray intersection in object space
//! through the mesh's own bounding volume hierarchy (the BLAS of the two-level structure).
//!
//! A [`Mesh`] is built once per sequence (the renderer shares it through `Arc<Mesh>`) and is
//! read-only afterwards. Construction validates the input, drops zero-area triangles, computes
//! angle-weighted vertex normals for smooth meshes that bring none, and builds an eight-wide
//! compressed BVH (CWBVH, Ylitie, Karras & Laine, "Efficient Incoherent Ray Traversal on GPUs
//! Through Compressed Wide BVHs", HPG 2017) with obvhs' PLOC builder (Meister & Bittner,
//! "Parallel Locally-Ordered Clustering for Bounding Volume Hierarchy Construction", TVCG 2018).
//! The triangles are then stored in the BVH's leaf order, so a leaf's triangles sit next to each
//! other in memory.
//!
//! Intersection walks the CWBVH with obvhs' `traverse!` macro, with a node test of our own
//! (obvhs' SIMD slab test, but honouring the ray's `t_min`, with a reciprocal that cannot make
//! NaNs and with the far distance padded as in Ize, "Robust BVH Ray Traversal", JCGT 2013), and
//! tests triangles with the watertight algorithm of Woop, Benthin & Wald, "Watertight
//! Ray/Triangle Intersection", JCGT 2013: a ray through a shared edge or vertex of a closed mesh
//! hits at least one of the triangles there, so closed meshes have no cracks. Rays arrive in
//! object space with a direction of any length (see [`super::shape`]); every `t` here is the
//! parameter of that ray, never a distance.

use std::collections::HashMap;
use std::fmt;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use glam::{DVec3, Vec2, Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;

use super::intersect::{Aabb, SurfaceHit};

/// The BLAS build from indexed triangles, without an expanded copy.
mod build;
/// The binary BVH collapsed to the CWBVH, with compact decisions.
mod collapse;
/// Meshes whose vertices move per frame (cloth, ropes), refit or rebuilt.
pub mod deform;
mod file;
mod gltf;
mod obj;
mod ply;
mod stl;
/// The CWBVH walk, shared with the sphere sets' BLAS ([`super::spheres`]).
pub(in crate::geometry) mod traverse;
/// Tubes round polylines (ropes).
pub mod tube;

pub use file::{LoadedMesh, MAX_OBJ_BYTES, MeshFormat};
pub use gltf::{GltfPart, Primitive, local_matrix, primitive, world_transforms};
pub use stl::StlError;

/// The largest coordinate magnitude a mesh vertex may have. Beyond it the products in the
/// triangle test could overflow `f32`. (Ray origins should stay within `1e18` for the same reason;
/// beyond, a ray may miss, but nothing panics.)
pub const MAX_COORDINATE: f32 = 1e15;

/// Traversal stack entries; one per BVH level is enough, and construction checks the depth.
pub(in crate::geometry) const STACK_SIZE: usize = 64;

/// The BVH preset: obvhs' `very_fast_build` (PLOC with the minimum search radius, 1 % of the
/// nodes reinserted, up to 3 triangles per leaf, no spatial splits). Measured against the other
/// presets on a 1M-triangle torus and a 1.3M-triangle bumpy sphere (2 cores, primary rays,
/// `million_triangle_build_and_primary_ray_throughput` in `tests/traverse.rs`), it built as fast as
/// any (about 0.5–0.8 s) and traced fastest: it visits fewer nodes per ray (8.3–8.7) than
/// `medium_build` (9.9–10.1), which took longer and traced 20 % slower; `slow_build`'s spatial
/// splits took twice as long to build without tracing faster.
const BUILD_PARAMS: BvhBuildParams = BvhBuildParams::very_fast_build();

/// Why a mesh could not be built or loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    #[error("cannot read mesh file {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("mesh file {} has {size} bytes, more than the limit of {limit}", path.display())]
    TooLarge {
        path: PathBuf,
        size: u64,
        limit: u64,
    },
    #[error("cannot parse OBJ file {}{}: {source}", path.display(), at_line(line))]
    Parse {
        path: PathBuf,
        /// The 1-based line of the error, when the parser stopped on a line of its own.
        line: Option<usize>,
        #[source]
        source: tobj::LoadError,
    },
    #[error("cannot parse STL file {}: {source}", path.display())]
    Stl {
        path: PathBuf,
        #[source]
        source: StlError,
    },
    #[error("cannot parse PLY file {}: {source}", path.display())]
    Ply {
        path: PathBuf,
        #[source]
        source: crate::geometry::ply::PlyError,
    },
    /// A glTF file that cannot be read or holds no usable triangles (the error names it).
    #[error(transparent)]
    Gltf(#[from] crate::geometry::gltf::GltfError),
    #[error(
        "mesh file {}: unknown extension (expected {})",
        path.display(),
        MeshFormat::EXTENSIONS
    )]
    Extension { path: PathBuf },
    /// A file parsed but its mesh is invalid (the inner error says how).
    #[error("mesh file {}: {source}", path.display())]
    InFile {
        path: PathBuf,
        #[source]
        source: Box<MeshError>,
    },
    #[error("vertex {vertex} has a non-finite {attribute}")]
    NonFinite {
        vertex: usize,
        attribute: &'static str,
    },
    #[error("vertex {vertex} has a coordinate beyond ±{MAX_COORDINATE:e}")]
    CoordinateTooLarge { vertex: usize },
    #[error(
        "triangle {triangle} refers to vertex {index}, but the mesh has {vertex_count} vertices"
    )]
    IndexOutOfRange {
        triangle: usize,
        index: u32,
        vertex_count: usize,
    },
    #[error("{attribute} has {len} entries for {vertex_count} vertices")]
    AttributeCount {
        attribute: &'static str,
        len: usize,
        vertex_count: usize,
    },
    #[error("the mesh has too many vertices for 32-bit indices")]
    TooManyVertices,
    #[error("the mesh has no triangles")]
    NoTriangles,
    #[error("all {degenerate} triangles of the mesh have zero area")]
    AllDegenerate { degenerate: usize },
    #[error("the mesh's BVH is {depth} levels deep; traversal supports {limit}")]
    TooDeep { depth: usize, limit: usize },
}

fn at_line(line: &Option<usize>) -> String {
    line.map(|l| format!(", line {l}")).unwrap_or_default()
}

/// A triangle mesh in object space with its own CWBVH, ready for intersection.
///
/// Invariants: at least one triangle; every stored triangle has non-zero area; positions are
/// finite and within [`MAX_COORDINATE`]; `tri_vertices[i]` is the triangle of BVH leaf slot
/// `i`, its indices below `positions.len()`; `normals` (smooth meshes only) and `uvs` (when
/// given) have one entry per stored position; the BVH is at most `STACK_SIZE` levels deep.
///
/// The storage is indexed (ARCHITECTURE.md: the ray tracer, big meshes): 12 bytes of indices a
/// triangle and 16 bytes a vertex, the vertices renumbered in order of first use by the leaves
/// so that a leaf's corners sit near each other in memory; the vertices no kept triangle uses
/// are not stored.
pub struct Mesh {
    bvh: CwBvh,
    /// Vertex positions, in order of first use by the BVH slots.
    positions: Vec<Vec3A>,
    /// Vertex indices per BVH slot.
    tri_vertices: Vec<[u32; 3]>,
    /// Unit vertex normals (empty for flat meshes).
    normals: Vec<Vec3>,
    /// Vertex texcoords (empty when the mesh has none).
    uvs: Vec<Vec2>,
    bounds: Aabb,
    vertex_count: usize,
    triangle_count: usize,
    degenerate_count: usize,
    smooth: bool,
    timings: MeshTimings,
}

/// Where a mesh's loading time went (wall clock), for `render --stats`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshTimings {
    /// Reading and parsing the file, and arranging its vertices (zero for a mesh built from
    /// arrays).
    pub read: Duration,
    /// Validation, normals and the BVH build ([`Mesh::from_triangles`]).
    pub build: Duration,
}

impl Mesh {
    /// Builds a mesh from shared vertices and counter-clockwise triangles (the outward side is the
    /// side from which `v0, v1, v2` turn counter-clockwise, as in OBJ).
    ///
    /// * `normals`, when given, must have one finite entry per vertex; they are normalized and
    ///   used only when `smooth` (flat meshes always shade with the geometric normal).
    /// * Without normals a smooth mesh gets angle-weighted vertex normals (Thürmer & Wüthrich,
    ///   "Computing Vertex Normals from Polygonal Facets", JGT 1998), summed over all vertices at
    ///   the same position, so a seam that splits vertices (for texcoords, say) stays smooth.
    /// * `uvs`, when given, one finite entry per vertex, are interpolated into
    ///   [`SurfaceHit::uv`] as they are (tiling coordinates outside `[0, 1]` are kept); without
    ///   them `uv` is the barycentric pair `(b1, b2)` of the hit.
    ///
    /// Errors: an index out of range, a non-finite value or a coordinate beyond
    /// [`MAX_COORDINATE`], attribute arrays of the wrong length, or no triangle with non-zero
    /// area. Zero-area triangles (repeated indices or collinear corners) are dropped and counted
    /// in [`Mesh::degenerate_count`].
    ///
    /// The arrays are consumed: the build keeps no expanded copy of the triangles (its largest
    /// transient is obvhs' PLOC working set, about 140 bytes a triangle), and what the mesh
    /// stores is indexed.
    pub fn from_triangles(
        positions: Vec<Vec3>,
        indices: Vec<[u32; 3]>,
        normals: Option<Vec<Vec3>>,
        uvs: Option<Vec<Vec2>>,
        smooth: bool,
    ) -> Result<Mesh, MeshError> {
        Self::build(positions, indices, normals, uvs, smooth, BUILD_PARAMS)
    }

    /// [`Mesh::from_triangles`] with a chosen BVH preset (for the build-time measurements).
    fn build(
        positions: Vec<Vec3>,
        mut indices: Vec<[u32; 3]>,
        normals: Option<Vec<Vec3>>,
        uvs: Option<Vec<Vec2>>,
        smooth: bool,
        params: BvhBuildParams,
    ) -> Result<Mesh, MeshError> {
        let start = Instant::now();
        let vertex_count = positions.len();
        for (vertex, p) in positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(MeshError::NonFinite {
                    vertex,
                    attribute: "position",
                });
            }
            if p.abs().max_element() > MAX_COORDINATE {
                return Err(MeshError::CoordinateTooLarge { vertex });
            }
        }
        check_attribute("normals", normals.as_deref(), vertex_count, Vec3::is_finite)?;
        check_attribute("texcoords", uvs.as_deref(), vertex_count, Vec2::is_finite)?;
        if indices.is_empty() {
            return Err(MeshError::NoTriangles);
        }
        if u32::try_from(vertex_count).is_err() {
            return Err(MeshError::TooManyVertices);
        }
        for (triangle, tri) in indices.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= vertex_count) {
                return Err(MeshError::IndexOutOfRange {
                    triangle,
                    index,
                    vertex_count,
                });
            }
        }

        // Kept in place, in order: the BVH numbers the kept triangles as before.
        let given = indices.len();
        indices.retain(|tri| {
            let p = tri.map(|i| positions[i as usize]);
            tri[0] != tri[1] && tri[1] != tri[2] && tri[2] != tri[0] && area2(p) > 0.0
        });
        let kept = indices;
        let degenerate_count = given - kept.len();
        if kept.is_empty() {
            return Err(MeshError::AllDegenerate {
                degenerate: degenerate_count,
            });
        }

        let normals = match (smooth, normals) {
            (false, _) => Vec::new(),
            (true, Some(given)) => given.into_iter().map(Vec3::normalize_or_zero).collect(),
            (true, None) => vertex_normals(&positions, &kept),
        };
        let bvh = build::cwbvh(&positions, &kept, params);
        let mut mesh = Mesh::assemble(
            bvh,
            Vertices {
                positions,
                normals,
                uvs: uvs.unwrap_or_default(),
            },
            &kept,
            degenerate_count,
            smooth,
        )?;
        mesh.timings.build = start.elapsed();
        Ok(mesh)
    }

    /// The mesh of a built BVH over `kept` (its primitive `i` is `kept[i]`): the triangles put
    /// in leaf order, the vertices renumbered in order of first use (unused ones dropped), the
    /// depth checked.
    fn assemble(
        mut bvh: CwBvh,
        vertices: Vertices,
        kept: &[[u32; 3]],
        degenerate_count: usize,
        smooth: bool,
    ) -> Result<Mesh, MeshError> {
        let depth = bvh_depth(&bvh);
        if depth >= STACK_SIZE {
            return Err(MeshError::TooDeep {
                depth,
                limit: STACK_SIZE - 1,
            });
        }
        let vertex_count = vertices.positions.len();
        // Leaf order; with spatial splits a triangle may appear in several leaves.
        let order = std::mem::take(&mut bvh.primitive_indices);
        let mut renumber = vec![u32::MAX; vertex_count];
        let mut used: Vec<u32> = Vec::with_capacity(vertex_count);
        let tri_vertices: Vec<[u32; 3]> = order
            .iter()
            .map(|&i| {
                kept[i as usize].map(|v| {
                    let slot = &mut renumber[v as usize];
                    if *slot == u32::MAX {
                        *slot = used.len() as u32;
                        used.push(v);
                    }
                    *slot
                })
            })
            .collect();
        drop(order);
        drop(renumber);
        let pick = |values: &[Vec3]| -> Vec<Vec3> {
            if values.is_empty() {
                Vec::new()
            } else {
                used.iter().map(|&v| values[v as usize]).collect()
            }
        };
        let positions: Vec<Vec3A> = used
            .iter()
            .map(|&v| Vec3A::from(vertices.positions[v as usize]))
            .collect();
        let normals = pick(&vertices.normals);
        let uvs = if vertices.uvs.is_empty() {
            Vec::new()
        } else {
            used.iter().map(|&v| vertices.uvs[v as usize]).collect()
        };
        let mut bounds = Aabb::empty();
        for &p in &positions {
            bounds.extend(p);
        }
        Ok(Mesh {
            bvh,
            positions,
            tri_vertices,
            normals,
            uvs,
            bounds,
            vertex_count,
            triangle_count: kept.len(),
            degenerate_count,
            smooth,
            timings: MeshTimings::default(),
        })
    }

    /// The kept triangles' vertex positions, object space, in BVH order.
    pub fn triangles(&self) -> Triangles<'_> {
        Triangles {
            positions: &self.positions,
            tris: &self.tri_vertices,
        }
    }

    /// The corners of BVH slot `slot`.
    #[inline(always)]
    fn triangle(&self, slot: usize) -> [Vec3A; 3] {
        self.tri_vertices[slot].map(|v| self.positions[v as usize])
    }

    /// Triangles kept (non-degenerate ones).
    pub fn triangle_count(&self) -> usize {
        self.triangle_count
    }

    /// Vertices given, used or not (for an OBJ file: its positions, or the distinct
    /// position/texcoord/normal combinations its faces name when they name texcoords or
    /// normals the mesh uses).
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// Zero-area triangles dropped at construction.
    pub fn degenerate_count(&self) -> usize {
        self.degenerate_count
    }

    /// Whether hits report interpolated vertex normals (else the geometric normal).
    pub fn smooth(&self) -> bool {
        self.smooth
    }

    /// Whether hits report interpolated texcoords (else barycentrics).
    pub fn has_uvs(&self) -> bool {
        !self.uvs.is_empty()
    }

    /// Nodes of the CWBVH (80 bytes each).
    pub fn bvh_node_count(&self) -> usize {
        self.bvh.nodes.len()
    }

    /// Bytes the mesh holds (BVH nodes, indices, vertices and their attributes), without the
    /// vectors' spare capacity.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(&self.bvh.nodes[..])
            + size_of_val(&self.bvh.primitive_indices[..])
            + size_of_val(&self.positions[..])
            + size_of_val(&self.tri_vertices[..])
            + size_of_val(&self.normals[..])
            + size_of_val(&self.uvs[..])
    }

    /// How long reading the file and building the mesh took.
    pub fn timings(&self) -> MeshTimings {
        self.timings
    }

    /// The surface data of a hit on BVH slot `slot` with barycentrics `b`.
    #[inline]
    fn surface(&self, slot: usize, t: f32, b: Vec3A) -> SurfaceHit {
        let [v0, v1, v2] = self.triangle(slot);
        let ids = self.tri_vertices[slot].map(|i| i as usize);
        let cross = (v1 - v0).cross(v2 - v0);
        let geometric = if cross.length_squared() > 1e-30 {
            cross.normalize()
        } else {
            // Tiny triangles underflow in f32; their cross product is non-zero in f64.
            let (d0, d1, d2) = (v0.as_dvec3(), v1.as_dvec3(), v2.as_dvec3());
            (d1 - d0).cross(d2 - d0).normalize_or_zero().as_vec3a()
        };
        let normal = if self.smooth {
            let n = b.x * Vec3A::from(self.normals[ids[0]])
                + b.y * Vec3A::from(self.normals[ids[1]])
                + b.z * Vec3A::from(self.normals[ids[2]]);
            n.try_normalize().unwrap_or(geometric)
        } else {
            geometric
        };
        let uv = if self.uvs.is_empty() {
            Vec2::new(b.y, b.z)
        } else {
            b.x * self.uvs[ids[0]] + b.y * self.uvs[ids[1]] + b.z * self.uvs[ids[2]]
        };
        SurfaceHit { t, normal, uv }
    }
}

/// A mesh's vertex arrays before [`Mesh::assemble`] renumbers them (`normals` and `uvs` empty
/// or one per position).
struct Vertices {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
}

/// A mesh's triangles as corner positions, in BVH order ([`Mesh::triangles`]).
#[derive(Clone, Copy)]
pub struct Triangles<'a> {
    positions: &'a [Vec3A],
    tris: &'a [[u32; 3]],
}

impl<'a> Triangles<'a> {
    /// Triangles kept.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// Never true for a built mesh (it has a triangle).
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// The triangles' corners.
    pub fn iter(&self) -> TrianglesIter<'a> {
        TrianglesIter {
            positions: self.positions,
            tris: self.tris.iter(),
        }
    }
}

impl<'a> IntoIterator for Triangles<'a> {
    type Item = [Vec3A; 3];
    type IntoIter = TrianglesIter<'a>;

    fn into_iter(self) -> TrianglesIter<'a> {
        self.iter()
    }
}

/// The iterator of [`Triangles::iter`].
#[derive(Clone)]
pub struct TrianglesIter<'a> {
    positions: &'a [Vec3A],
    tris: std::slice::Iter<'a, [u32; 3]>,
}

impl Iterator for TrianglesIter<'_> {
    type Item = [Vec3A; 3];

    fn next(&mut self) -> Option<[Vec3A; 3]> {
        let t = self.tris.next()?;
        Some(t.map(|v| self.positions[v as usize]))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        self.tris.size_hint()
    }
}

impl ExactSizeIterator for TrianglesIter<'_> {}

impl fmt::Debug for Mesh {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Mesh")
            .field("triangles", &self.triangle_count)
            .field("vertices", &self.vertex_count)
            .field("degenerate", &self.degenerate_count)
            .field("smooth", &self.smooth)
            .field("uvs", &self.has_uvs())
            .field("bvh_nodes", &self.bvh.nodes.len())
            .field("bounds", &self.bounds)
            .finish()
    }
}

/// Twice the triangle's area, in f64 (exact enough that only truly collinear corners give 0).
fn area2(p: [Vec3; 3]) -> f64 {
    let [a, b, c] = p.map(Vec3::as_dvec3);
    (b - a).cross(c - a).length()
}

/// Angle-weighted vertex normals (Thürmer & Wüthrich 1998), pooled over vertices that share a
/// position. Zero-area triangles contribute nothing; a vertex of none gets the zero vector.
fn vertex_normals(positions: &[Vec3], tris: &[[u32; 3]]) -> Vec<Vec3> {
    // `+ 0.0` turns -0.0 into 0.0 so that both weld.
    let key = |p: Vec3| {
        [
            (p.x + 0.0).to_bits(),
            (p.y + 0.0).to_bits(),
            (p.z + 0.0).to_bits(),
        ]
    };
    let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    let welded: Vec<u32> = (0..positions.len())
        .map(|i| *first.entry(key(positions[i])).or_insert(i as u32))
        .collect();
    drop(first);
    let mut sum = vec![DVec3::ZERO; positions.len()];
    for tri in tris {
        let p = tri.map(|i| positions[i as usize].as_dvec3());
        let Some(n) = (p[1] - p[0]).cross(p[2] - p[0]).try_normalize() else {
            continue;
        };
        for k in 0..3 {
            let e1 = p[(k + 1) % 3] - p[k];
            let e2 = p[(k + 2) % 3] - p[k];
            let angle = e1.cross(e2).length().atan2(e1.dot(e2));
            sum[welded[tri[k] as usize] as usize] += n * angle;
        }
    }
    welded
        .iter()
        .map(|&w| sum[w as usize].normalize_or_zero().as_vec3())
        .collect()
}

fn check_attribute<T: Copy>(
    attribute: &'static str,
    values: Option<&[T]>,
    vertex_count: usize,
    finite: impl Fn(T) -> bool,
) -> Result<(), MeshError> {
    let Some(values) = values else { return Ok(()) };
    if values.len() != vertex_count {
        return Err(MeshError::AttributeCount {
            attribute,
            len: values.len(),
            vertex_count,
        });
    }
    match values.iter().position(|&v| !finite(v)) {
        Some(vertex) => Err(MeshError::NonFinite { vertex, attribute }),
        None => Ok(()),
    }
}

/// Levels of the CWBVH (1 for a root alone).
pub(in crate::geometry) fn bvh_depth(bvh: &CwBvh) -> usize {
    let mut deepest = 0;
    let mut pending = vec![(0u32, 1usize)];
    while let Some((index, depth)) = pending.pop() {
        deepest = deepest.max(depth);
        let Some(node) = bvh.nodes.get(index as usize) else {
            continue;
        };
        for child in 0..8 {
            if !node.is_child_empty(child) && !node.is_leaf(child) {
                pending.push((node.child_node_index(child), depth + 1));
            }
        }
    }
    deepest
}

#[cfg(test)]
mod tests;
