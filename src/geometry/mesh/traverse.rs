//! Ray intersection of a [`Mesh`] in object space: the walk of its CWBVH with obvhs'
//! `traverse!` macro and our own node test, and the watertight ray/triangle test of Woop, Benthin
//! & Wald (2013), which leaves no cracks between the triangles of a closed mesh.

use glam::{UVec2, Vec3A, Vec4, uvec2};
use obvhs::cwbvh::node::{CwBvhNode, extract_byte64};
use obvhs::faststack::StackStack;
use obvhs::traverse;

use super::{Mesh, STACK_SIZE};
use crate::geometry::intersect::{Aabb, Cost, Intersect, SurfaceHit};
use crate::geometry::ray::Ray;

/// Relative padding of a node's far distance. The slab distances are a few roundings away from
/// exact; Ize (2013) pads by `2γ₃ ≈ 3.6e-7` for the plain slab test, ours has two more operations.
const FAR_PAD: f32 = 1e-6;

/// Reciprocals of direction components are clamped to this magnitude so that a zero component
/// gives a huge finite slab distance instead of `0 · ∞ = NaN`.
const MAX_INV_DIR: f32 = 1e20;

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
                let tri = self.triangle(slot);
                if let Some((t, b)) = intersect_triangle::<KZ>(&tri, r, t_min, best_t) {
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
                    let tri = self.triangle(slot);
                    if intersect_triangle::<KZ>(&tri, r, t_min, t_max).is_some() {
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
pub(in crate::geometry) struct PreparedRay {
    origin: Vec3A,
    /// `1 / dir`, clamped to `±MAX_INV_DIR`, its sign that of `dir < 0` (so `-0.0` counts as +).
    inv_dir: Vec3A,
    /// Per axis, whether `dir < 0` (the node test then swaps near and far planes).
    neg: [bool; 3],
    /// obvhs' child-order code of the ray octant.
    pub(in crate::geometry) oct_inv4: u32,
    /// Woop et al.'s axis `kz`: that of the largest `|dir|` component.
    kz: usize,
    /// Woop et al.'s shear `(dx/dz, dy/dz, 1/dz)` in the permuted axes.
    shear: Vec3A,
}

impl PreparedRay {
    #[inline(always)]
    pub(in crate::geometry) fn new(ray: &Ray) -> Self {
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
pub(in crate::geometry) struct TraversalState {
    pub(in crate::geometry) stack: StackStack<UVec2, STACK_SIZE>,
    pub(in crate::geometry) current_group: UVec2,
    pub(in crate::geometry) primitive_group: UVec2,
    pub(in crate::geometry) oct_inv4: u32,
    pub(in crate::geometry) primitive_id: u32,
    pub(in crate::geometry) hitmask: u32,
}

impl TraversalState {
    #[inline(always)]
    pub(in crate::geometry) fn new(oct_inv4: u32) -> Self {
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
pub(in crate::geometry) fn node_hitmask(
    node: &CwBvhNode,
    r: &PreparedRay,
    t_min: f32,
    t_max: f32,
) -> u32 {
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
