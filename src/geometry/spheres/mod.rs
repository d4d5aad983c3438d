//! Sets of spheres behind one bounding volume hierarchy: the BLAS of static point clouds
//! (`shape = { spheres = { path = "cloud.csv" } }`) and of a particle system's live particles,
//! rebuilt per frame (ARCHITECTURE.md: The ray tracer).
//!
//! A [`SphereSet`] holds each sphere as one `Vec4` (centre `xyz`, radius `w`: 16 bytes, no heap
//! allocation per sphere), stored in the BVH's leaf order, and an eight-wide compressed BVH built
//! over the spheres' boxes with obvhs' PLOC builder, with the mesh's preset. The walk is the
//! mesh's (`mesh/traverse.rs`: obvhs' `traverse!` with our node test); the ray–sphere test is
//! [`Sphere`](super::shapes::Sphere)'s precise quadratic about each centre. Nothing in the walk
//! allocates, locks or dispatches dynamically.
//!
//! The set keeps no per-sphere identity: a hit reports the surface (`t`, normal, uv), not which
//! sphere it was (the original order is dropped with the BVH's index array, 4 bytes a sphere).

mod cloud;
mod traverse;

pub use cloud::{MAX_CLOUD_BYTES, SpheresFileError};

use std::fmt;
use std::time::Duration;

use glam::{Vec3A, Vec4};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh;

use super::intersect::Aabb;
use super::mesh::{STACK_SIZE, bvh_depth};
use super::shapes::{MAX_SIZE, MIN_SIZE};

/// The most spheres in one set (a cloud file or a particle system's live particles): 2²⁴, about
/// 0.3 GB of spheres and BVH.
pub const MAX_SPHERES: usize = 16_777_216;

/// The largest coordinate magnitude of a sphere's centre (as a mesh vertex's).
pub const MAX_CENTRE: f32 = 1e15;

/// The BVH preset: the mesh's (`very_fast_build`: PLOC, up to 3 spheres a leaf).
const BUILD_PARAMS: BvhBuildParams = BvhBuildParams::very_fast_build();

/// Why a sphere set could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SpheresError {
    #[error("a sphere set needs at least one sphere")]
    Empty,
    #[error("{count} spheres, more than the limit of {MAX_SPHERES}")]
    TooMany { count: usize },
    #[error("sphere {index}: the centre must be finite and within ±{MAX_CENTRE:e}, found {centre}")]
    BadCentre { index: usize, centre: Vec3A },
    #[error(
        "sphere {index}: the radius must be a number from {MIN_SIZE} to {MAX_SIZE}, found {radius}"
    )]
    BadRadius { index: usize, radius: f32 },
    #[error("the spheres' BVH is {depth} levels deep; traversal supports {limit}")]
    TooDeep { depth: usize, limit: usize },
}

/// Spheres in object space with their own CWBVH, ready for intersection.
///
/// Invariants: at least one sphere; centres finite within [`MAX_CENTRE`]; radii in
/// [`MIN_SIZE`]`..=`[`MAX_SIZE`]; `spheres[i]` is the sphere of BVH leaf slot `i`; the BVH is at
/// most `STACK_SIZE` levels deep.
pub struct SphereSet {
    bvh: CwBvh,
    /// Centre and radius per BVH slot.
    spheres: Vec<Vec4>,
    bounds: Aabb,
}

impl SphereSet {
    /// Builds the set of `spheres` (`xyz` the centre, `w` the radius), consuming the vector
    /// (its storage is reused for the leaf order where it can be).
    ///
    /// # Errors
    ///
    /// No sphere, more than [`MAX_SPHERES`], a centre not finite or beyond [`MAX_CENTRE`], a
    /// radius outside [`MIN_SIZE`]`..=`[`MAX_SIZE`] (the first bad sphere is named by its index).
    pub fn new(spheres: Vec<Vec4>) -> Result<SphereSet, SpheresError> {
        if spheres.is_empty() {
            return Err(SpheresError::Empty);
        }
        if spheres.len() > MAX_SPHERES {
            return Err(SpheresError::TooMany {
                count: spheres.len(),
            });
        }
        for (index, s) in spheres.iter().enumerate() {
            let centre = Vec3A::from(s.truncate());
            if !centre.is_finite() || centre.abs().max_element() > MAX_CENTRE {
                return Err(SpheresError::BadCentre { index, centre });
            }
            if !(MIN_SIZE..=MAX_SIZE).contains(&s.w) {
                return Err(SpheresError::BadRadius { index, radius: s.w });
            }
        }
        let aabbs: Vec<Aabb> = spheres.iter().map(|&s| sphere_box(s)).collect();
        let mut bounds = Aabb::empty();
        for b in &aabbs {
            bounds = bounds.union(b);
        }
        let mut bvh = build_cwbvh(&aabbs, BUILD_PARAMS, &mut Duration::default());
        drop(aabbs);
        let depth = bvh_depth(&bvh);
        if depth >= STACK_SIZE {
            return Err(SpheresError::TooDeep {
                depth,
                limit: STACK_SIZE - 1,
            });
        }
        let order = std::mem::take(&mut bvh.primitive_indices);
        let spheres = if order.len() == spheres.len() {
            // Permute in place (cycle by cycle), so that no second copy of the spheres is made.
            let mut spheres = spheres;
            let mut order = order;
            for start in 0..order.len() {
                let mut slot = start;
                while order[slot] as usize != start {
                    let from = order[slot] as usize;
                    spheres.swap(slot, from);
                    order[slot] = slot as u32;
                    slot = from;
                }
                order[slot] = slot as u32;
            }
            spheres
        } else {
            order.iter().map(|&i| spheres[i as usize]).collect()
        };
        Ok(SphereSet {
            bvh,
            spheres,
            bounds,
        })
    }

    /// The spheres (`xyz` centre, `w` radius), object space, in BVH order.
    pub fn spheres(&self) -> &[Vec4] {
        &self.spheres
    }

    /// How many spheres the set holds.
    pub fn len(&self) -> usize {
        self.spheres.len()
    }

    /// Always `false`: a set has at least one sphere.
    pub fn is_empty(&self) -> bool {
        self.spheres.is_empty()
    }

    /// Nodes of the CWBVH (80 bytes each).
    pub fn bvh_node_count(&self) -> usize {
        self.bvh.nodes.len()
    }

    /// Bytes held: the spheres and the BVH nodes.
    pub fn memory_bytes(&self) -> usize {
        self.spheres.capacity() * std::mem::size_of::<Vec4>()
            + self.bvh.nodes.capacity() * std::mem::size_of::<obvhs::cwbvh::node::CwBvhNode>()
    }
}

/// The box of a sphere, grown by a relative `1e-5` of its radius so that rounding in the node
/// test never culls a grazing ray.
fn sphere_box(s: Vec4) -> Aabb {
    let c = Vec3A::from(s.truncate());
    let r = Vec3A::splat(s.w * (1.0 + 1e-5));
    Aabb::new(c - r, c + r)
}

impl fmt::Debug for SphereSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SphereSet")
            .field("spheres", &self.spheres.len())
            .field("bvh_nodes", &self.bvh.nodes.len())
            .field("bounds", &self.bounds)
            .finish()
    }
}

#[cfg(test)]
mod tests;
