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
use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::Duration;

use glam::{DVec3, UVec2, Vec2, Vec3, Vec3A, Vec4, uvec2};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::node::{CwBvhNode, extract_byte64};
use obvhs::faststack::StackStack;
use obvhs::traverse;
use obvhs::triangle::Triangle;

use super::shape::{Aabb, Cost, Intersect, Ray, SurfaceHit};

/// The largest OBJ file [`Mesh::from_obj`] reads, in bytes (1 GiB: tens of millions of triangles).
pub const MAX_OBJ_BYTES: u64 = 1 << 30;

/// The largest coordinate magnitude a mesh vertex may have. Beyond it the products in the
/// triangle test could overflow `f32`. (Ray origins should stay within `1e18` for the same reason;
/// beyond, a ray may miss, but nothing panics.)
pub const MAX_COORDINATE: f32 = 1e15;

/// Traversal stack entries; one per BVH level is enough, and construction checks the depth.
const STACK_SIZE: usize = 64;

/// The BVH preset: obvhs' `very_fast_build` (PLOC with the minimum search radius, 1 % of the
/// nodes reinserted, up to 3 triangles per leaf, no spatial splits). Measured against the other
/// presets on a 1M-triangle torus and a 1.3M-triangle bumpy sphere (2 cores, primary rays,
/// `million_triangle_build_and_primary_ray_throughput` in `mesh_tests.rs`), it built as fast as
/// any (about 0.5–0.8 s) and traced fastest: it visits fewer nodes per ray (8.3–8.7) than
/// `medium_build` (9.9–10.1), which took longer and traced 20 % slower; `slow_build`'s spatial
/// splits took twice as long to build without tracing faster.
const BUILD_PARAMS: BvhBuildParams = BvhBuildParams::very_fast_build();

/// Relative padding of a node's far distance. The slab distances are a few roundings away from
/// exact; Ize (2013) pads by `2γ₃ ≈ 3.6e-7` for the plain slab test, ours has two more operations.
const FAR_PAD: f32 = 1e-6;

/// Reciprocals of direction components are clamped to this magnitude so that a zero component
/// gives a huge finite slab distance instead of `0 · ∞ = NaN`.
const MAX_INV_DIR: f32 = 1e20;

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
/// finite and within [`MAX_COORDINATE`]; `normals` (smooth meshes only) are unit or zero;
/// `tris[i]` and `tri_vertices[i]` are the triangle of BVH leaf slot `i`; the BVH is at most
/// `STACK_SIZE` levels deep.
pub struct Mesh {
    bvh: CwBvh,
    /// Vertex positions per BVH slot.
    tris: Vec<[Vec3A; 3]>,
    /// Vertex indices per BVH slot, for interpolating normals and texcoords of the closest hit.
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
        indices: Vec<[u32; 3]>,
        normals: Option<Vec<Vec3>>,
        uvs: Option<Vec<Vec2>>,
        smooth: bool,
        params: BvhBuildParams,
    ) -> Result<Mesh, MeshError> {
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

        let mut kept = Vec::with_capacity(indices.len());
        for (triangle, tri) in indices.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= vertex_count) {
                return Err(MeshError::IndexOutOfRange {
                    triangle,
                    index,
                    vertex_count,
                });
            }
            let p = tri.map(|i| positions[i as usize]);
            if tri[0] != tri[1] && tri[1] != tri[2] && tri[2] != tri[0] && area2(p) > 0.0 {
                kept.push(*tri);
            }
        }
        let degenerate_count = indices.len() - kept.len();
        if kept.is_empty() {
            return Err(MeshError::AllDegenerate {
                degenerate: degenerate_count,
            });
        }
        drop(indices);

        let normals = match (smooth, normals) {
            (false, _) => Vec::new(),
            (true, Some(given)) => given.into_iter().map(Vec3::normalize_or_zero).collect(),
            (true, None) => vertex_normals(&positions, &kept),
        };

        let bvh_tris: Vec<Triangle> = kept
            .iter()
            .map(|t| {
                let [v0, v1, v2] = t.map(|i| Vec3A::from(positions[i as usize]));
                Triangle { v0, v1, v2 }
            })
            .collect();
        let mut bounds = Aabb::empty();
        for t in &bvh_tris {
            bounds.extend(t.v0).extend(t.v1).extend(t.v2);
        }
        let mut bvh = build_cwbvh_from_tris(&bvh_tris, params, &mut Duration::default());
        let depth = bvh_depth(&bvh);
        if depth >= STACK_SIZE {
            return Err(MeshError::TooDeep {
                depth,
                limit: STACK_SIZE - 1,
            });
        }

        // Reorder into leaf order; with spatial splits a triangle may appear in several leaves.
        let order = std::mem::take(&mut bvh.primitive_indices);
        let tris = order
            .iter()
            .map(|&i| {
                let t = &bvh_tris[i as usize];
                [t.v0, t.v1, t.v2]
            })
            .collect();
        let tri_vertices = order.iter().map(|&i| kept[i as usize]).collect();

        Ok(Mesh {
            bvh,
            tris,
            tri_vertices,
            normals,
            uvs: uvs.unwrap_or_default(),
            bounds,
            vertex_count,
            triangle_count: kept.len(),
            degenerate_count,
            smooth,
        })
    }

    /// Loads a Wavefront OBJ file with tobj: polygons are triangulated (as fans), points and
    /// lines ignored, materials not read, and all objects and groups merged into one mesh.
    ///
    /// With `smooth`, the file's vertex normals are used where the file gives them for every
    /// vertex of an object, and computed as in [`Mesh::from_triangles`] elsewhere. Texcoords
    /// (`vt`) become [`SurfaceHit::uv`] when present; an object without them, in a file where
    /// others have them, gets `(0, 0)`.
    ///
    /// Errors, each naming the path: the file cannot be read or is larger than
    /// [`MAX_OBJ_BYTES`]; a line does not parse (with its line number); a face refers to a
    /// missing vertex; the mesh is invalid as in [`Mesh::from_triangles`] (for instance it has no
    /// faces).
    pub fn from_obj(path: &Path, smooth: bool) -> Result<Mesh, MeshError> {
        let bytes = read_limited(path)?;
        // Triangulated, a single index per vertex, points and lines dropped.
        let options = tobj::GPU_LOAD_OPTIONS;
        let mut rest: &[u8] = &bytes;
        // The material loader declines: materials come from the scene file, not from `mtllib`.
        let loaded = tobj::load_obj_buf(&mut rest, &options, |_| {
            Err(tobj::LoadError::GenericFailure)
        });
        let models = match loaded {
            Ok((models, _materials)) => models,
            Err(source) => {
                let line = line_local(source).then(|| line_of(&bytes, bytes.len() - rest.len()));
                return Err(MeshError::Parse {
                    path: path.to_owned(),
                    line,
                    source,
                });
            }
        };
        drop(bytes);
        let in_file = |source| MeshError::InFile {
            path: path.to_owned(),
            source: Box::new(source),
        };

        let mut positions: Vec<Vec3> = Vec::new();
        let mut indices: Vec<[u32; 3]> = Vec::new();
        let mut file_normals: Vec<Option<Vec3>> = Vec::new();
        let mut file_uvs: Vec<Option<Vec2>> = Vec::new();
        for model in &models {
            let m = &model.mesh;
            let base =
                u32::try_from(positions.len()).map_err(|_| in_file(MeshError::TooManyVertices))?;
            let count = m.positions.len() / 3;
            if u32::try_from(positions.len() + count).is_err() {
                return Err(in_file(MeshError::TooManyVertices));
            }
            positions.extend(
                m.positions
                    .chunks_exact(3)
                    .map(|p| Vec3::new(p[0], p[1], p[2])),
            );
            indices.extend(
                m.indices
                    .chunks_exact(3)
                    .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
            );
            if m.normals.len() == 3 * count {
                file_normals.extend(
                    m.normals
                        .chunks_exact(3)
                        .map(|n| Some(Vec3::new(n[0], n[1], n[2]))),
                );
            } else {
                file_normals.resize(positions.len(), None);
            }
            if m.texcoords.len() == 2 * count {
                file_uvs.extend(
                    m.texcoords
                        .chunks_exact(2)
                        .map(|t| Some(Vec2::new(t[0], t[1]))),
                );
            } else {
                file_uvs.resize(positions.len(), None);
            }
        }

        let normals = if !smooth || file_normals.iter().all(Option::is_none) {
            None
        } else if file_normals.iter().all(Option::is_some) {
            Some(file_normals.into_iter().flatten().collect())
        } else {
            // Computed where the file has none; the degenerate triangles contribute nothing.
            let mut computed =
                vertex_normals(&positions, &indices_in_range(&indices, positions.len()));
            for (n, f) in computed.iter_mut().zip(file_normals) {
                if let Some(f) = f {
                    *n = f;
                }
            }
            Some(computed)
        };
        let uvs = if file_uvs.iter().all(Option::is_none) {
            None
        } else {
            Some(
                file_uvs
                    .into_iter()
                    .map(Option::unwrap_or_default)
                    .collect(),
            )
        };
        Mesh::from_triangles(positions, indices, normals, uvs, smooth).map_err(in_file)
    }

    /// Triangles kept (non-degenerate ones).
    pub fn triangle_count(&self) -> usize {
        self.triangle_count
    }

    /// Vertices given, used or not (for an OBJ file, after tobj gave each distinct
    /// position/texcoord/normal combination its own vertex).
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

    /// The surface data of a hit on BVH slot `slot` with barycentrics `b`.
    #[inline]
    fn surface(&self, slot: usize, t: f32, b: Vec3A) -> SurfaceHit {
        let [v0, v1, v2] = self.tris[slot];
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

impl Intersect for Mesh {
    /// The box around the kept triangles (flat in one axis for a planar mesh).
    fn bounds(&self) -> Option<Aabb> {
        Some(self.bounds)
    }

    /// The closest triangle hit with `t_min < t < t_max`. Counts visited BVH nodes in
    /// `cost.nodes` and tested triangles in `cost.primitives`. The normal is the geometric one
    /// (counter-clockwise side) of flat meshes, the interpolated one of smooth meshes.
    fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> Option<SurfaceHit> {
        if !(t_min < t_max) {
            return None;
        }
        let r = PreparedRay::new(ray);
        let (found, nodes, prims) = match r.kz {
            0 => self.closest::<0>(&r, t_min, t_max),
            1 => self.closest::<1>(&r, t_min, t_max),
            _ => self.closest::<2>(&r, t_min, t_max),
        };
        cost.nodes = cost.nodes.saturating_add(nodes);
        cost.primitives = cost.primitives.saturating_add(prims);
        found.map(|(slot, t, b)| self.surface(slot, t, b))
    }

    /// Any triangle hit with `t_min < t < t_max`; stops at the first one found.
    fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> bool {
        if !(t_min < t_max) {
            return false;
        }
        let r = PreparedRay::new(ray);
        let (hit, nodes, prims) = match r.kz {
            0 => self.any::<0>(&r, t_min, t_max),
            1 => self.any::<1>(&r, t_min, t_max),
            _ => self.any::<2>(&r, t_min, t_max),
        };
        cost.nodes = cost.nodes.saturating_add(nodes);
        cost.primitives = cost.primitives.saturating_add(prims);
        hit
    }
}

impl Mesh {
    /// Closest-hit traversal for rays whose largest direction component is axis `KZ` (a
    /// constant, so that Woop et al.'s axis permutation is a fixed shuffle). Returns the BVH
    /// slot, `t` and barycentrics of the hit, and the nodes and triangles visited.
    #[inline(always)]
    fn closest<const KZ: usize>(
        &self,
        r: &PreparedRay,
        t_min: f32,
        t_max: f32,
    ) -> (Option<(usize, f32, Vec3A)>, u32, u32) {
        let mut state = TraversalState::new(r.oct_inv4);
        let mut node: &CwBvhNode;
        let (mut nodes, mut prims) = (0u32, 0u32);
        let mut best_t = t_max;
        let mut best = usize::MAX;
        let mut bary = Vec3A::ZERO;
        traverse!(
            self.bvh,
            node,
            state,
            {
                nodes += 1;
                node_hitmask(node, r, t_min, best_t)
            },
            {
                prims += 1;
                let slot = state.primitive_id as usize;
                if let Some((t, b)) = intersect_triangle::<KZ>(&self.tris[slot], r, t_min, best_t) {
                    best_t = t;
                    best = slot;
                    bary = b;
                }
            }
        );
        (
            (best != usize::MAX).then_some((best, best_t, bary)),
            nodes,
            prims,
        )
    }

    /// Any-hit traversal (see [`Mesh::closest`]): stops at the first triangle hit.
    #[inline(always)]
    fn any<const KZ: usize>(&self, r: &PreparedRay, t_min: f32, t_max: f32) -> (bool, u32, u32) {
        let mut state = TraversalState::new(r.oct_inv4);
        let mut node: &CwBvhNode;
        let (mut nodes, mut prims) = (0u32, 0u32);
        let mut hit = false;
        'traversal: {
            traverse!(
                self.bvh,
                node,
                state,
                {
                    nodes += 1;
                    node_hitmask(node, r, t_min, t_max)
                },
                {
                    prims += 1;
                    let slot = state.primitive_id as usize;
                    if intersect_triangle::<KZ>(&self.tris[slot], r, t_min, t_max).is_some() {
                        hit = true;
                        break 'traversal;
                    }
                }
            );
        }
        (hit, nodes, prims)
    }
}

/// What traversal needs of a ray, computed once per ray.
struct PreparedRay {
    origin: Vec3A,
    /// `1 / dir`, clamped to `±MAX_INV_DIR`, its sign that of `dir < 0` (so `-0.0` counts as +).
    inv_dir: Vec3A,
    /// Per axis, whether `dir < 0` (the node test then swaps near and far planes).
    neg: [bool; 3],
    /// obvhs' child-order code of the ray octant.
    oct_inv4: u32,
    /// Woop et al.'s axis `kz`: that of the largest `|dir|` component.
    kz: usize,
    /// Woop et al.'s shear `(dx/dz, dy/dz, 1/dz)` in the permuted axes.
    shear: Vec3A,
}

impl PreparedRay {
    #[inline(always)]
    fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        let neg = [d.x < 0.0, d.y < 0.0, d.z < 0.0];
        let inv = |c: f32, negative: bool| {
            let r = 1.0 / c;
            if r.abs() <= MAX_INV_DIR {
                r
            } else if negative {
                -MAX_INV_DIR
            } else {
                MAX_INV_DIR
            }
        };
        let inv_dir = Vec3A::new(inv(d.x, neg[0]), inv(d.y, neg[1]), inv(d.z, neg[2]));
        // The same octant code as obvhs' `ray_get_octant_inv4`.
        let oct_inv4 = (if neg[0] { 0 } else { 0x0404_0404 })
            | (if neg[1] { 0 } else { 0x0202_0202 })
            | (if neg[2] { 0 } else { 0x0101_0101 });

        let a = d.abs();
        let kz = if a.x > a.y {
            if a.x > a.z { 0 } else { 2 }
        } else if a.y > a.z {
            1
        } else {
            2
        };
        // Woop et al. swap kx and ky when dir[kz] < 0 to keep the winding; without culling only
        // the common sign of the edge functions changes, so the permutation is the cyclic one.
        let dp = match kz {
            0 => permute::<0>(d),
            1 => permute::<1>(d),
            _ => permute::<2>(d),
        };
        let shear = Vec3A::new(dp.x / dp.z, dp.y / dp.z, 1.0 / dp.z);
        Self {
            origin: ray.origin,
            inv_dir,
            neg,
            oct_inv4,
            kz,
            shear,
        }
    }
}

/// Woop et al.'s axis permutation with `kz = KZ`, `kx = KZ + 1`, `ky = KZ + 2` (mod 3), so that
/// the ray's dominant axis becomes z.
#[inline(always)]
fn permute<const KZ: usize>(v: Vec3A) -> Vec3A {
    match KZ {
        0 => Vec3A::new(v.y, v.z, v.x),
        1 => Vec3A::new(v.z, v.x, v.y),
        _ => v,
    }
}

/// obvhs' `Traversal` with a deeper stack (the fields are those the `traverse!` macro uses).
struct TraversalState {
    stack: StackStack<UVec2, STACK_SIZE>,
    current_group: UVec2,
    primitive_group: UVec2,
    oct_inv4: u32,
    primitive_id: u32,
    hitmask: u32,
}

impl TraversalState {
    #[inline(always)]
    fn new(oct_inv4: u32) -> Self {
        Self {
            stack: StackStack::default(),
            // The root, as obvhs starts it.
            current_group: uvec2(0, 0x8000_0000),
            primitive_group: UVec2::ZERO,
            oct_inv4,
            primitive_id: 0,
            hitmask: 0,
        }
    }
}

/// The hit mask of a CWBVH node's children for the ray on `[t_min, t_max]`, four children at a
/// time (obvhs' `intersect_ray_simd` in safe glam vectors, plus `t_min` and the far padding).
#[inline(always)]
fn node_hitmask(node: &CwBvhNode, r: &PreparedRay, t_min: f32, t_max: f32) -> u32 {
    let scale = node.compute_extent() * r.inv_dir;
    let offset = (Vec3A::from(node.p) - r.origin) * r.inv_dir;
    let (child_bits8, bit_index8) = node.get_child_and_index_bits(r.oct_inv4);
    let pick = |neg: bool, lo, hi| if neg { (hi, lo) } else { (lo, hi) };
    let (near_x, far_x) = pick(r.neg[0], &node.child_min_x, &node.child_max_x);
    let (near_y, far_y) = pick(r.neg[1], &node.child_min_y, &node.child_max_y);
    let (near_z, far_z) = pick(r.neg[2], &node.child_min_z, &node.child_max_z);
    let t_min4 = Vec4::splat(t_min);
    let t_max4 = Vec4::splat(t_max);
    let mut hit_mask = 0;
    for i in 0..2 {
        let q = |a: &[u8; 8]| {
            Vec4::new(
                a[4 * i] as f32,
                a[4 * i + 1] as f32,
                a[4 * i + 2] as f32,
                a[4 * i + 3] as f32,
            )
        };
        let near = (q(near_x) * scale.x + offset.x)
            .max(q(near_y) * scale.y + offset.y)
            .max(q(near_z) * scale.z + offset.z)
            .max(t_min4);
        let far = (q(far_x) * scale.x + offset.x)
            .min(q(far_y) * scale.y + offset.y)
            .min(q(far_z) * scale.z + offset.z);
        let far = (far + far.abs() * FAR_PAD).min(t_max4);
        let mask = near.cmple(far).bitmask();
        for j in 0..4 {
            if mask & (1 << j) != 0 {
                let child = 4 * i + j;
                hit_mask |= extract_byte64(child_bits8, child) << extract_byte64(bit_index8, child);
            }
        }
    }
    hit_mask
}

/// Woop, Benthin & Wald (2013), without backface culling: `Some((t, (b0, b1, b2)))` when the ray
/// meets the triangle at `t_min < t < t_max`, `b` the barycentrics of `v0, v1, v2`. The edge
/// functions are recomputed in f64 when one is exactly zero, as the paper does, so the sign
/// decision on a shared edge is the same for both triangles. NaN anywhere gives `None`.
#[inline(always)]
fn intersect_triangle<const KZ: usize>(
    tri: &[Vec3A; 3],
    r: &PreparedRay,
    t_min: f32,
    t_max: f32,
) -> Option<(f32, Vec3A)> {
    let a = permute::<KZ>(tri[0] - r.origin);
    let b = permute::<KZ>(tri[1] - r.origin);
    let c = permute::<KZ>(tri[2] - r.origin);
    let s = r.shear;
    let (ax, ay) = (a.x - s.x * a.z, a.y - s.y * a.z);
    let (bx, by) = (b.x - s.x * b.z, b.y - s.y * b.z);
    let (cx, cy) = (c.x - s.x * c.z, c.y - s.y * c.z);
    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v == 0.0 || w == 0.0 {
        let f = |px: f32, py: f32, qx: f32, qy: f32| {
            (f64::from(px) * f64::from(qy) - f64::from(py) * f64::from(qx)) as f32
        };
        u = f(cx, cy, bx, by);
        v = f(ax, ay, cx, cy);
        w = f(bx, by, ax, ay);
    }
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let scaled_t = u * (s.z * a.z) + v * (s.z * b.z) + w * (s.z * c.z);
    let inv_det = 1.0 / det;
    let t = scaled_t * inv_det;
    if !(t > t_min && t < t_max) {
        return None;
    }
    Some((t, Vec3A::new(u, v, w) * inv_det))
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

/// The triangles whose indices are all below `vertex_count` (the rest are reported later).
fn indices_in_range(indices: &[[u32; 3]], vertex_count: usize) -> Vec<[u32; 3]> {
    indices
        .iter()
        .copied()
        .filter(|t| t.iter().all(|&i| (i as usize) < vertex_count))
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
fn bvh_depth(bvh: &CwBvh) -> usize {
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

fn read_limited(path: &Path) -> Result<Vec<u8>, MeshError> {
    let read_error = |source| MeshError::Read {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::File::open(path).map_err(read_error)?;
    let size = file.metadata().map_err(read_error)?.len();
    if size > MAX_OBJ_BYTES {
        return Err(MeshError::TooLarge {
            path: path.to_owned(),
            size,
            limit: MAX_OBJ_BYTES,
        });
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(MAX_OBJ_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(read_error)?;
    if bytes.len() as u64 > MAX_OBJ_BYTES {
        return Err(MeshError::TooLarge {
            path: path.to_owned(),
            size: bytes.len() as u64,
            limit: MAX_OBJ_BYTES,
        });
    }
    Ok(bytes)
}

/// Whether tobj reports this error on the line it stopped at (out-of-range face indices are
/// found later, when an object is finished).
fn line_local(e: tobj::LoadError) -> bool {
    use tobj::LoadError as E;
    matches!(
        e,
        E::ReadError
            | E::UnrecognizedCharacter
            | E::PositionParseError
            | E::ScalingByZeroError
            | E::ColorParseError
            | E::NormalParseError
            | E::TexcoordParseError
            | E::FaceParseError
            | E::MaterialParseError
            | E::InvalidObjectName
            | E::InvalidPolygon
    )
}

/// The 1-based number of the line that ends at byte `consumed` (the parser read it last).
fn line_of(bytes: &[u8], consumed: usize) -> usize {
    let read = &bytes[..consumed.min(bytes.len())];
    let newlines = read.iter().filter(|&&b| b == b'\n').count();
    if read.last() == Some(&b'\n') {
        newlines.max(1)
    } else {
        newlines + 1
    }
}

#[cfg(test)]
#[path = "mesh_tests.rs"]
mod tests;
