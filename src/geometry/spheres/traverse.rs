//! Ray intersection of a [`SphereSet`] in object space: the mesh's CWBVH walk (obvhs'
//! `traverse!` with our node test, `mesh/traverse.rs`) with [`Sphere`]'s precise ray–sphere
//! quadratic about each centre.
//!
//! [`Sphere`]: crate::geometry::shapes::Sphere

use glam::{UVec2, Vec3A};
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::traverse;

use super::SphereSet;
use crate::geometry::intersect::{Aabb, Cost, Intersect, SurfaceHit};
use crate::geometry::mesh::traverse::{PreparedRay, TraversalState, node_hitmask};
use crate::geometry::ray::Ray;
use crate::geometry::shapes::{nearest_on_sphere, sphere_uv};

impl Intersect for SphereSet {
    /// The box around every sphere.
    fn bounds(&self) -> Option<Aabb> {
        Some(self.bounds)
    }

    /// The closest sphere hit with `t_min < t < t_max` (a ray starting inside a sphere gets its
    /// far side). Counts visited BVH nodes in `cost.nodes` and tested spheres in
    /// `cost.primitives`. Normal `(p − centre) / radius`, uv as [`Sphere`]'s about the centre.
    ///
    /// [`Sphere`]: crate::geometry::shapes::Sphere
    fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> Option<SurfaceHit> {
        let a = ray.dir.length_squared();
        if !(t_min < t_max) || !ray.origin.is_finite() || !a.is_normal() {
            return None;
        }
        let r = PreparedRay::new(ray);
        let (found, nodes, prims) = self.closest(ray, a, &r, t_min, t_max);
        cost.nodes = cost.nodes.saturating_add(nodes);
        cost.primitives = cost.primitives.saturating_add(prims);
        let (slot, t) = found?;
        let s = self.spheres[slot];
        let centre = Vec3A::from(s.truncate());
        let n = (((ray.origin - centre) + ray.dir * t) / s.w).normalize_or(Vec3A::Y);
        let uv = sphere_uv(n);
        (n.is_finite() && uv.is_finite()).then_some(SurfaceHit { t, normal: n, uv })
    }

    /// Any sphere hit with `t_min < t < t_max`; stops at the first one found.
    fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> bool {
        let a = ray.dir.length_squared();
        if !(t_min < t_max) || !ray.origin.is_finite() || !a.is_normal() {
            return false;
        }
        let r = PreparedRay::new(ray);
        let (hit, nodes, prims) = self.any(ray, a, &r, t_min, t_max);
        cost.nodes = cost.nodes.saturating_add(nodes);
        cost.primitives = cost.primitives.saturating_add(prims);
        hit
    }
}

impl SphereSet {
    /// Closest-hit traversal: the index into `spheres` and `t` of the hit, and the nodes and spheres
    /// visited. `a = |ray.dir|²`.
    #[inline(always)]
    fn closest(
        &self,
        ray: &Ray,
        a: f32,
        r: &PreparedRay,
        t_min: f32,
        t_max: f32,
    ) -> (Option<(usize, f32)>, u32, u32) {
        let mut state = TraversalState::new(r.oct_inv4);
        let mut node: &CwBvhNode;
        let (mut nodes, mut prims) = (0u32, 0u32);
        let mut best_t = t_max;
        let mut best = usize::MAX;
        traverse!(
            self.bvh,
            node,
            state,
            {
                nodes += 1;
                node_hitmask(node, r, t_min, best_t)
            },
            {
                let slot = state.primitive_id as usize;
                let group = self.starts[slot] as usize..self.starts[slot + 1] as usize;
                for k in group {
                    prims += 1;
                    let s = self.spheres[k];
                    let o = ray.origin - Vec3A::from(s.truncate());
                    if let Some(t) = nearest_on_sphere(o, ray.dir, a, s.w, t_min, best_t) {
                        best_t = t;
                        best = k;
                    }
                }
            }
        );
        ((best != usize::MAX).then_some((best, best_t)), nodes, prims)
    }

    /// Any-hit traversal (see [`SphereSet::closest`]): stops at the first sphere hit.
    #[inline(always)]
    fn any(&self, ray: &Ray, a: f32, r: &PreparedRay, t_min: f32, t_max: f32) -> (bool, u32, u32) {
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
                    let slot = state.primitive_id as usize;
                    let group = self.starts[slot] as usize..self.starts[slot + 1] as usize;
                    for k in group {
                        prims += 1;
                        let s = self.spheres[k];
                        let o = ray.origin - Vec3A::from(s.truncate());
                        if nearest_on_sphere(o, ray.dir, a, s.w, t_min, t_max).is_some() {
                            hit = true;
                            break 'traversal;
                        }
                    }
                }
            );
        }
        (hit, nodes, prims)
    }
}
