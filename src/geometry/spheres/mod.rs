//! Sets of spheres behind one bounding volume hierarchy: the BLAS of static point clouds
//! (`shape = { spheres = { path = "cloud.csv" } }`) and of a particle system's live particles,
//! rebuilt per frame (ARCHITECTURE.md: The ray tracer).
//!
//! A [`SphereSet`] holds each sphere as one `Vec4` (centre `xyz`, radius `w`: 16 bytes, no heap
//! allocation per sphere), stored in the BVH's leaf order, and an eight-wide compressed BVH built
//! with obvhs' PLOC builder (the mesh's preset) over the boxes of pairs of spheres consecutive
//! in Morton order (`GROUP`), plus one `u32` per pair (where its spheres start). The walk is the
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

/// The BVH preset: the mesh's (`very_fast_build`: PLOC, up to 3 groups of spheres a leaf; one
/// group a leaf traced no faster on the 1M grid).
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
/// [`MIN_SIZE`]`..=`[`MAX_SIZE`]; BVH slot `i` holds `spheres[starts[i]..starts[i + 1]]` (at
/// most [`GROUP`]); the BVH is at most `STACK_SIZE` levels deep.
pub struct SphereSet {
    bvh: CwBvh,
    /// Centre and radius, in groups of up to [`GROUP`] in BVH leaf order.
    spheres: Vec<Vec4>,
    /// The first sphere of BVH slot `i`'s group is `spheres[starts[i]]`, its last before
    /// `starts[i + 1]`.
    starts: Vec<u32>,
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
        let mut bounds = Aabb::empty();
        for &s in &spheres {
            bounds = bounds.union(&sphere_box(s));
        }
        // Morton order, so that every run of GROUP consecutive spheres is a tight cluster.
        let spheres = morton_sorted(spheres, &bounds);
        let aabbs: Vec<Aabb> = spheres
            .chunks(GROUP)
            .map(|g| {
                g.iter()
                    .fold(Aabb::empty(), |b, &s| b.union(&sphere_box(s)))
            })
            .collect();
        let mut bvh = build_cwbvh(&aabbs, BUILD_PARAMS, &mut Duration::default());
        drop(aabbs);
        bvh.nodes.shrink_to_fit();
        let depth = bvh_depth(&bvh);
        if depth >= STACK_SIZE {
            return Err(SpheresError::TooDeep {
                depth,
                limit: STACK_SIZE - 1,
            });
        }
        // Groups in leaf order (each group's spheres stay together); the last group may be
        // short, so the groups are gathered rather than swapped.
        let order = std::mem::take(&mut bvh.primitive_indices);
        let mut sorted = Vec::with_capacity(spheres.len());
        let mut starts = Vec::with_capacity(order.len() + 1);
        for &g in &order {
            starts.push(sorted.len() as u32);
            let first = g as usize * GROUP;
            sorted.extend_from_slice(&spheres[first..(first + GROUP).min(spheres.len())]);
        }
        starts.push(sorted.len() as u32);
        drop(spheres);
        let spheres = sorted;
        Ok(SphereSet {
            bvh,
            spheres,
            starts,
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
            + self.starts.capacity() * 4
            + self.bvh.nodes.capacity() * std::mem::size_of::<obvhs::cwbvh::node::CwBvhNode>()
    }
}

/// Spheres per BVH primitive: the BVH is built over boxes of this many spheres consecutive in
/// Morton order, which halves the builder's memory (obvhs' PLOC and its CWBVH conversion take
/// about 250 bytes per primitive at their peak) and time, for a few more sphere tests per leaf.
/// On the 1M-sphere grid (examples/sphere_grid.rs, 1280x720, 2 threads): groups of 1, 2 and 4
/// peaked at 285, 168 and 112 MB and took 1.9, 2.0 and 3.0 s (tracing slows with bigger groups).
const GROUP: usize = 2;

/// `spheres` sorted by the 30-bit Morton code of their centres in `bounds`.
fn morton_sorted(spheres: Vec<Vec4>, bounds: &Aabb) -> Vec<Vec4> {
    let size = (bounds.max - bounds.min).max(Vec3A::splat(f32::MIN_POSITIVE));
    let spread = |v: u32| {
        let mut x = v & 0x3ff;
        x = (x | (x << 16)) & 0x0300_00ff;
        x = (x | (x << 8)) & 0x0300_f00f;
        x = (x | (x << 4)) & 0x030c_30c3;
        (x | (x << 2)) & 0x0924_9249
    };
    let mut keys: Vec<(u32, u32)> = spheres
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let q = ((Vec3A::from(s.truncate()) - bounds.min) / size * 1023.0)
                .clamp(Vec3A::ZERO, Vec3A::splat(1023.0));
            let code = spread(q.x as u32) | (spread(q.y as u32) << 1) | (spread(q.z as u32) << 2);
            (code, i as u32)
        })
        .collect();
    keys.sort_unstable();
    keys.iter().map(|&(_, i)| spheres[i as usize]).collect()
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
