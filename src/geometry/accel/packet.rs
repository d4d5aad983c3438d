//! Packets of [`PACKET`] rays through the top level, for the Julia set's packet tracer
//! ([`crate::geometry::julia`], `packet.rs`): each ray is traversed alone as in
//! [`Accel::closest_hit`] and [`Accel::occluded`], every other shape tested at once, but the
//! Julia instances it reaches are set aside; then each such instance marches all the rays that
//! reached it together, each with its own `t_max` (the nearest other hit).
//!
//! The answers are those of the one-ray queries: the nearest hit within `(t_min, t_max)` does
//! not depend on the order in which the instances are asked (a shape asked with a smaller
//! `t_max` gives the same hit or none; the Julia march stops at `t_max` with the same steps up to
//! there). Only the work may differ: boxes beyond a Julia hit are no longer culled by it, and a
//! shadow ray blocked by another shape skips the march. Ties of exactly equal `t` between two
//! instances could go the other way.
//!
//! Packets are for frames that hold still: every instance is asked at the frame's time, so the
//! renderer traces frames with moving instances (motion blur) one ray at a time.
//!
//! Nothing here allocates, locks or dispatches dynamically.

use glam::UVec2;
use obvhs::ray::Ray as BvhRay;

use super::{Accel, Hit, positive_zeros};
use crate::geometry::intersect::Cost;
use crate::geometry::julia::{Julia, Query};
use crate::geometry::ray::Ray;
use crate::geometry::shape::Shape;

/// Rays per packet: runs of this many pixels are traced together, their Julia marches
/// [`LANES`](crate::geometry::julia::LANES) at a time (a lane whose march ends takes the next
/// ray).
pub const PACKET: usize = 32;

/// The most Julia instances one ray of a packet sets aside; a ray that reaches more is traced
/// alone (the one-ray query).
const MAX_DEFERRED: usize = 4;

/// The Julia instances one ray reached, not yet marched.
#[derive(Clone, Copy)]
struct Deferred {
    list: [u32; MAX_DEFERRED],
    len: usize,
    overflow: bool,
}

impl Deferred {
    const EMPTY: Deferred = Deferred {
        list: [0; MAX_DEFERRED],
        len: 0,
        overflow: false,
    };

    fn push(&mut self, index: u32) {
        if self.len < MAX_DEFERRED {
            self.list[self.len] = index;
            self.len += 1;
        } else {
            self.overflow = true;
        }
    }

    fn first(&self) -> Option<u32> {
        (self.len > 0).then(|| self.list[0])
    }

    /// Removes `index` from the list; whether it was there.
    fn take(&mut self, index: u32) -> bool {
        let Some(k) = self.list[..self.len].iter().position(|&i| i == index) else {
            return false;
        };
        self.list.copy_within(k + 1..self.len, k);
        self.len -= 1;
        true
    }
}

impl Accel<'_> {
    /// The Julia set of instance `index`, if its shape is one.
    #[inline]
    fn julia_of(&self, index: u32) -> Option<&Julia> {
        match self.shape_of(index)? {
            Shape::Julia(j) => Some(j),
            _ => None,
        }
    }

    /// Sets instance `index` aside if it is a Julia set; whether it was.
    #[inline]
    fn defer(&self, index: u32, deferred: &mut Deferred) -> bool {
        let julia = self.julia_of(index).is_some();
        if julia {
            deferred.push(index);
        }
        julia
    }

    /// [`Accel::closest_hit`] without the Julia instances, which go to `deferred`.
    fn closest_hit_deferring(
        &self,
        ray: &Ray,
        t_max: f32,
        cost: &mut Cost,
        deferred: &mut Deferred,
    ) -> Option<Hit> {
        let t_min = 0.0;
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        for &i in &self.unbounded {
            if self.defer(i, deferred) {
                continue;
            }
            if let Some((t, h)) = self.test_instance(i, ray, t_min, t_best, 0.0, cost) {
                t_best = t;
                best = Some(h);
            }
        }
        if self.bounded.is_empty() {
            return best;
        }
        let dir = positive_zeros(ray.dir);
        let mut traverse_ray = BvhRay::new(ray.origin, dir, t_min, t_best);
        let mut state = self.tlas.new_traversal(dir);
        let mut node;
        obvhs::traverse!(
            self.tlas,
            node,
            state,
            {
                cost.nodes += 1;
                node.intersect_ray(&traverse_ray, state.oct_inv4)
            },
            {
                let prim = self.tlas.primitive_indices[state.primitive_id as usize];
                let index = self.bounded[prim as usize];
                if !self.defer(index, deferred)
                    && let Some((t, h)) =
                        self.test_instance(index, ray, t_min, traverse_ray.tmax, 0.0, cost)
                {
                    traverse_ray.tmax = t;
                    best = Some(h);
                }
            }
        );
        best
    }

    /// [`Accel::occluded`] without the Julia instances, which go to `deferred`.
    fn occluded_deferring(
        &self,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        cost: &mut Cost,
        deferred: &mut Deferred,
    ) -> bool {
        let blocks = |index: u32, cost: &mut Cost, deferred: &mut Deferred| {
            if self.defer(index, deferred) {
                return false;
            }
            self.occludes(index, ray, t_min, t_max, 0.0, cost)
        };
        for &i in &self.unbounded {
            if blocks(i, cost, deferred) {
                return true;
            }
        }
        if self.bounded.is_empty() {
            return false;
        }
        let dir = positive_zeros(ray.dir);
        let traverse_ray = BvhRay::new(ray.origin, dir, t_min, t_max);
        let mut state = self.tlas.new_traversal(dir);
        let mut node;
        let mut hit = false;
        'outer: {
            obvhs::traverse!(
                self.tlas,
                node,
                state,
                {
                    cost.nodes += 1;
                    node.intersect_ray(&traverse_ray, state.oct_inv4)
                },
                {
                    let prim = self.tlas.primitive_indices[state.primitive_id as usize];
                    if blocks(self.bounded[prim as usize], cost, deferred) {
                        hit = true;
                        break 'outer;
                    }
                }
            );
        }
        hit
    }

    /// The closest hit of each ray with `0 < t < ∞` (`None` rays are idle slots): lane for lane
    /// what [`Accel::closest_hit`] returns (module docs), each lane's work added to its cost.
    pub fn closest_hit_packet(
        &self,
        rays: &[Option<Ray>; PACKET],
        costs: &mut [Cost; PACKET],
    ) -> [Option<Hit>; PACKET] {
        debug_assert!(!self.has_motion(), "packets are for frames that hold still");
        let mut best: [Option<Hit>; PACKET] = [None; PACKET];
        let mut deferred = [Deferred::EMPTY; PACKET];
        for l in 0..PACKET {
            let Some(ray) = &rays[l] else { continue };
            let mut cost = Cost::default();
            best[l] = self.closest_hit_deferring(ray, f32::INFINITY, &mut cost, &mut deferred[l]);
            if deferred[l].overflow {
                deferred[l] = Deferred::EMPTY;
                best[l] = self.closest_hit(ray, 0.0, f32::INFINITY, &mut costs[l]);
            } else {
                costs[l] += cost;
            }
        }
        // Each Julia instance over the lanes that reached it, nearest other hit as t_max.
        while let Some(index) = deferred.iter().find_map(Deferred::first) {
            let Some(julia) = self.julia_of(index) else {
                break;
            };
            let inst = &self.instances[index as usize];
            let mut queries: [Query; PACKET] = [None; PACKET];
            for l in 0..PACKET {
                if let Some(ray) = &rays[l]
                    && deferred[l].take(index)
                {
                    // The top level's test and the shape's own, as in `intersect`.
                    costs[l].primitives += 2;
                    let t_max = best[l].map_or(f32::INFINITY, |h| h.t);
                    queries[l] = Some((inst.ray_to_object(ray), 0.0, t_max));
                }
            }
            let hits = julia.hit_points_packet(&queries, costs);
            for l in 0..PACKET {
                let (Some((object_ray, ..)), Some((t, p))) = (queries[l], hits[l]) else {
                    continue;
                };
                if let Some(h) = julia.surface_hit(t, p) {
                    best[l] = Some(Hit {
                        t: h.t,
                        instance: index,
                        normal: inst.normal_to_world(h.normal),
                        object_point: object_ray.at(h.t),
                        uv: h.uv,
                    });
                }
            }
        }
        best
    }

    /// Whether each query's ray is blocked within its `(t_min, t_max)` (`None` queries are idle
    /// lanes, answered `false`): lane for lane what [`Accel::occluded`] returns.
    pub fn occluded_packet(
        &self,
        queries: &[Query; PACKET],
        costs: &mut [Cost; PACKET],
    ) -> [bool; PACKET] {
        debug_assert!(!self.has_motion(), "packets are for frames that hold still");
        let mut blocked = [false; PACKET];
        let mut deferred = [Deferred::EMPTY; PACKET];
        for l in 0..PACKET {
            let Some((ray, t_min, t_max)) = &queries[l] else {
                continue;
            };
            let mut cost = Cost::default();
            blocked[l] = self.occluded_deferring(ray, *t_min, *t_max, &mut cost, &mut deferred[l]);
            if deferred[l].overflow {
                deferred[l] = Deferred::EMPTY;
                blocked[l] = self.occluded(ray, *t_min, *t_max, &mut costs[l]);
            } else {
                costs[l] += cost;
            }
            if blocked[l] {
                deferred[l] = Deferred::EMPTY;
            }
        }
        while let Some(index) = deferred.iter().find_map(Deferred::first) {
            let Some(julia) = self.julia_of(index) else {
                break;
            };
            let inst = &self.instances[index as usize];
            let mut object: [Query; PACKET] = [None; PACKET];
            for l in 0..PACKET {
                if let Some((ray, t_min, t_max)) = &queries[l]
                    && !blocked[l]
                    && deferred[l].take(index)
                {
                    costs[l].primitives += 2;
                    object[l] = Some((inst.ray_to_object(ray), *t_min, *t_max));
                }
            }
            let hits = julia.occluded_packet(&object, costs);
            for l in 0..PACKET {
                if hits[l] {
                    blocked[l] = true;
                    deferred[l] = Deferred::EMPTY;
                }
            }
        }
        blocked
    }
}
