//! Deformable meshes: a fixed topology whose vertices move every frame (a cloth, a rope's
//! tube; skinned meshes later), made into an ordinary [`Mesh`] per frame with smooth normals
//! recomputed from that frame's positions.
//!
//! Two ways to the frame's BLAS, both kept and measured (ARCHITECTURE.md: the ray tracer):
//!
//! - [`Deformable::refit`]: the binary BVH built once over the rest pose (obvhs PLOC with the
//!   mesh's preset, reinsertion-optimised) keeps its tree; each frame its leaves take the
//!   moved triangles' bounds, the inner nodes are refit bottom-up (obvhs `refit_all`), and the
//!   tree is collapsed into the eight-wide CWBVH the traversal walks. Cheap, but the tree's
//!   quality degrades as the shape moves away from the rest pose (boxes overlap more).
//! - [`Deformable::rebuild`]: a fresh build from the frame's triangles ([`Mesh::from_triangles`]).
//!
//! Zero-area triangles are kept in a refit mesh (its topology is fixed): they have no area for
//! the watertight test to hit. Normals are angle-weighted (Thürmer & Wüthrich 1998) over each
//! vertex's own triangles, without welding vertices that happen to share a position (two
//! layers of a folded sheet keep their own normals).

use glam::{DVec3, Vec3, Vec3A};
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::PlocBuilder;
use obvhs::triangle::Triangle;

use super::{BUILD_PARAMS, MAX_COORDINATE, Mesh, MeshError, Vertices, collapse};

/// A mesh topology whose vertex positions change per frame.
#[derive(Clone)]
pub struct Deformable {
    indices: Vec<[u32; 3]>,
    vertex_count: usize,
    /// The binary BVH over the rest pose's triangles (leaf primitives index `indices`).
    rest: Bvh2,
}

impl std::fmt::Debug for Deformable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Deformable")
            .field("triangles", &self.indices.len())
            .field("vertices", &self.vertex_count)
            .field("bvh2_nodes", &self.rest.nodes.len())
            .finish()
    }
}

impl Deformable {
    /// The topology of `indices` over `rest` (the rest pose: its BVH is the refit's tree).
    /// Errors as [`Mesh::from_triangles`]'s (out-of-range indices, non-finite positions, no
    /// triangle).
    pub fn new(rest: &[Vec3], indices: Vec<[u32; 3]>) -> Result<Deformable, MeshError> {
        // Validates the rest pose as an ordinary mesh would be.
        Mesh::from_triangles(rest.to_vec(), indices.clone(), None, None, true)?;
        let tris = triangles(rest, &indices);
        let p = BUILD_PARAMS;
        let mut bvh = PlocBuilder::with_capacity(tris.len()).build(
            p.ploc_search_distance,
            &tris,
            (0..tris.len() as u32).collect(),
            p.sort_precision,
            p.search_depth_threshold,
        );
        ReinsertionOptimizer::default().run(&mut bvh, p.reinsertion_batch_ratio, None);
        Ok(Deformable {
            indices,
            vertex_count: rest.len(),
            rest: bvh,
        })
    }

    /// Vertices of every frame's mesh.
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// The triangles (vertex indices, counter-clockwise from the front).
    pub fn indices(&self) -> &[[u32; 3]] {
        &self.indices
    }

    /// The mesh at `positions` by refitting the rest pose's tree (see the module).
    pub fn refit(&self, positions: &[Vec3]) -> Result<Mesh, MeshError> {
        check(positions, self.vertex_count)?;
        let tris = triangles(positions, &self.indices);
        let mut bvh = self.rest.clone();
        for node in bvh.nodes.iter_mut().filter(|n| n.is_leaf()) {
            let first = node.first_index as usize;
            let mut aabb = obvhs::aabb::Aabb::INVALID;
            for &prim in &self.rest.primitive_indices[first..first + node.prim_count as usize] {
                aabb = aabb.union(&tris[prim as usize].aabb());
            }
            node.set_aabb(aabb);
        }
        bvh.refit_all();
        let cw = collapse::bvh2_to_cwbvh(&bvh, BUILD_PARAMS.max_prims_per_leaf.clamp(1, 3));
        Mesh::assemble(
            cw,
            Vertices {
                positions: positions.to_vec(),
                normals: vertex_normals_unwelded(positions, &self.indices),
                uvs: Vec::new(),
            },
            &self.indices,
            0,
            true,
        )
    }

    /// The mesh at `positions` by building its BVH afresh (see the module).
    pub fn rebuild(&self, positions: &[Vec3]) -> Result<Mesh, MeshError> {
        check(positions, self.vertex_count)?;
        let normals = vertex_normals_unwelded(positions, &self.indices);
        Mesh::from_triangles(
            positions.to_vec(),
            self.indices.clone(),
            Some(normals),
            None,
            true,
        )
    }
}

fn check(positions: &[Vec3], vertex_count: usize) -> Result<(), MeshError> {
    if positions.len() != vertex_count {
        return Err(MeshError::AttributeCount {
            attribute: "positions",
            len: positions.len(),
            vertex_count,
        });
    }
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
    Ok(())
}

fn triangles(positions: &[Vec3], indices: &[[u32; 3]]) -> Vec<Triangle> {
    indices
        .iter()
        .map(|t| {
            let [v0, v1, v2] = t.map(|i| Vec3A::from(positions[i as usize]));
            Triangle { v0, v1, v2 }
        })
        .collect()
}

/// Angle-weighted vertex normals over each vertex's own triangles (no welding).
pub fn vertex_normals_unwelded(positions: &[Vec3], tris: &[[u32; 3]]) -> Vec<Vec3> {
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
            sum[tri[k] as usize] += n * angle;
        }
    }
    sum.iter()
        .map(|s| s.normalize_or_zero().as_vec3())
        .collect()
}

#[cfg(test)]
mod tests {
    use std::time::Instant;

    use super::*;
    use crate::geometry::intersect::{Cost, Intersect};
    use crate::geometry::ray::Ray;

    /// An `nx × ny` sheet in the xy-plane, and its triangles.
    fn sheet(nx: u32, ny: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut p = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                p.push(Vec3::new(
                    i as f32 / (nx - 1) as f32,
                    j as f32 / (ny - 1) as f32,
                    0.0,
                ));
            }
        }
        let mut t = Vec::new();
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let a = i + nx * j;
                t.push([a, a + 1, a + nx + 1]);
                t.push([a, a + nx + 1, a + nx]);
            }
        }
        (p, t)
    }

    /// The sheet rolled half round a cylinder of radius 0.3 along y, and waved.
    fn deformed(rest: &[Vec3], phase: f32) -> Vec<Vec3> {
        rest.iter()
            .map(|v| {
                let a = v.x * std::f32::consts::PI;
                Vec3::new(
                    0.3 * a.cos(),
                    v.y + 0.05 * (6.0 * v.x + phase).sin(),
                    0.3 * a.sin(),
                )
            })
            .collect()
    }

    #[test]
    fn a_refit_mesh_hits_what_a_rebuilt_one_hits_with_the_frame_s_normals() {
        let (rest, tris) = sheet(24, 24);
        let d = Deformable::new(&rest, tris).unwrap();
        let moved = deformed(&rest, 1.0);
        let refit = d.refit(&moved).unwrap();
        let rebuilt = d.rebuild(&moved).unwrap();
        let mut hits = 0;
        for k in 0..400 {
            let (u, v) = ((k % 20) as f32 / 19.0, (k / 20) as f32 / 19.0);
            let ray = Ray::new(
                Vec3A::new(-0.6 + 1.2 * u, -0.1 + 1.2 * v, 2.0),
                Vec3A::new(0.0, 0.0, -1.0),
            );
            let a = refit.intersect(&ray, 0.0, f32::INFINITY, &mut Cost::default());
            let b = rebuilt.intersect(&ray, 0.0, f32::INFINITY, &mut Cost::default());
            match (a, b) {
                (Some(a), Some(b)) => {
                    hits += 1;
                    assert!((a.t - b.t).abs() < 1e-6, "{} {}", a.t, b.t);
                    assert!((a.normal - b.normal).length() < 1e-5);
                    // A rolled sheet seen from +z: smooth normals of the frame, not of the
                    // flat rest pose (which all point along ±z).
                    if u > 0.2 && u < 0.8 {
                        assert!(a.normal.z.abs() < 0.999, "{:?}", a.normal);
                    }
                }
                (None, None) => {}
                other => panic!("ray {k}: {other:?}"),
            }
        }
        // Rays span x in [-0.6, 0.6], the rolled sheet [-0.3, 0.3]: about 40 % hit.
        assert!(hits > 120, "{hits}");
        // The rest pose's bounds are not the frame's.
        assert!(refit.bounds.max.z > 0.25);
    }

    #[test]
    fn a_wrong_vertex_count_or_a_nan_is_an_error() {
        let (rest, tris) = sheet(4, 4);
        let d = Deformable::new(&rest, tris).unwrap();
        assert!(matches!(
            d.refit(&rest[1..]),
            Err(MeshError::AttributeCount { .. })
        ));
        let mut bad = rest.clone();
        bad[3].x = f32::NAN;
        assert!(matches!(
            d.refit(&bad),
            Err(MeshError::NonFinite { vertex: 3, .. })
        ));
    }

    /// Refit against rebuild per frame, on 40×24 and 100×100 sheets (`cargo test --release
    /// -- --ignored refit_against_rebuild --nocapture`).
    #[test]
    #[ignore]
    fn refit_against_rebuild_timing() {
        for (nx, ny) in [(40u32, 24u32), (100, 100)] {
            let (rest, tris) = sheet(nx, ny);
            let d = Deformable::new(&rest, tris).unwrap();
            let frames: Vec<Vec<Vec3>> = (0..20).map(|f| deformed(&rest, f as f32 * 0.3)).collect();
            let time = |f: &dyn Fn(&[Vec3]) -> Mesh| {
                let start = Instant::now();
                for p in &frames {
                    std::hint::black_box(f(p));
                }
                start.elapsed().as_secs_f64() / frames.len() as f64
            };
            let refit = time(&|p| d.refit(p).unwrap());
            let rebuild = time(&|p| d.rebuild(p).unwrap());
            println!(
                "{nx}×{ny} sheet ({} triangles): refit {:.3} ms, rebuild {:.3} ms per frame",
                d.indices().len(),
                refit * 1e3,
                rebuild * 1e3
            );
        }
    }
}
