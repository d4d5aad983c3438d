//! The two-level acceleration structure: a top-level BVH (obvhs CWBVH) over the world bounds of
//! the frame's instances, rebuilt every frame, whose leaves carry the ray into each instance's
//! object space and ask its shape, which for a mesh is a bottom-level BVH built once per sequence
//! (see [`super::mesh`]). Unbounded shapes (infinite planes) are tested outside the tree.
//!
//! obvhs has no instancing of its own: the leaf closure of the traversal does the transform.
//! A moving instance (motion blur) is placed by its [`Motion`] at the query's shutter time,
//! and the tree bounds it over the whole interval; instances that hold still cost nothing
//! more than a branch.
//! Closest-hit and occlusion queries, one ray at a time or in packets of eight (`packet.rs`, for
//! the Julia set's packet tracer); none allocates, locks or dispatches dynamically.

use std::time::Duration;

use glam::{UVec2, Vec2, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::{CwBvh, builder::build_cwbvh};
use obvhs::ray::Ray as BvhRay;

use super::instance::Instance;
use super::intersect::{Aabb, Cost, Intersect};
use super::motion::Motion;
use super::ray::Ray;
use super::shape::Shape;

mod packet;

pub use packet::PACKET;

/// Below this many bounded instances the tree is skipped and they are tested one by one.
const MIN_TREE_INSTANCES: usize = 2;

/// `v` with every `-0.0` made `+0.0`. obvhs takes a direction's octant from comparisons
/// (`-0.0 < 0` is false) but its inverse from the sign (`1 / -0.0 = -∞`), and a ray along an axis
/// written with negative zeros (`-Vec3A::Z`) then misses every node.
#[inline]
pub fn positive_zeros(v: Vec3A) -> Vec3A {
    v + Vec3A::ZERO
}

/// A hit in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// The ray parameter (the world ray's; object rays keep it).
    pub t: f32,
    /// Index of the instance hit.
    pub instance: u32,
    /// Unit outward normal in world space (not flipped toward the ray).
    pub normal: Vec3A,
    /// The hit point in object space (for object-space patterns).
    pub object_point: Vec3A,
    /// The shape's surface coordinates.
    pub uv: Vec2,
}

/// The acceleration structure of one frame, borrowing its shapes and instances.
pub struct Accel<'a> {
    shapes: &'a [Shape],
    instances: &'a [Instance],
    /// The motions moving instances name ([`Instance::motion`]).
    motions: &'a [Motion],
    tlas: CwBvh,
    /// Instance index of each TLAS primitive (in build order).
    bounded: Vec<u32>,
    /// Instances tested one by one: unbounded shapes, and everything when there are too few
    /// bounded instances for a tree (obvhs' CWBVH of a single primitive misses every ray).
    unbounded: Vec<u32>,
}

impl<'a> Accel<'a> {
    /// Builds the top level over `instances` (each naming a shape in `shapes`), all holding
    /// still. Degenerate instances and instances of unknown shapes are left out.
    pub fn build(shapes: &'a [Shape], instances: &'a [Instance]) -> Self {
        Self::build_moving(shapes, instances, &[])
    }

    /// [`Accel::build`] where instances may move: an instance whose [`Instance::motion`]
    /// names one of `motions` is bounded over the whole shutter interval
    /// ([`Motion::bounds`]) and placed at each query's time; a motion index out of range is
    /// read as holding still.
    pub fn build_moving(
        shapes: &'a [Shape],
        instances: &'a [Instance],
        motions: &'a [Motion],
    ) -> Self {
        let mut aabbs = Vec::with_capacity(instances.len());
        let mut bounded = Vec::with_capacity(instances.len());
        let mut unbounded = Vec::new();
        for (i, inst) in instances.iter().enumerate() {
            let Some(shape) = shapes.get(inst.shape as usize) else {
                continue;
            };
            if inst.is_degenerate() {
                continue;
            }
            match shape.bounds() {
                Some(b) => {
                    aabbs.push(match inst.motion().and_then(|m| motions.get(m as usize)) {
                        Some(motion) => motion.bounds(&b),
                        None => inst.world_bounds(&b),
                    });
                    bounded.push(i as u32);
                }
                None => unbounded.push(i as u32),
            }
        }
        if bounded.len() < MIN_TREE_INSTANCES {
            unbounded.append(&mut bounded);
            aabbs.clear();
        }
        let tlas = build_cwbvh(
            &aabbs,
            BvhBuildParams::fast_build(),
            &mut Duration::default(),
        );
        Self {
            shapes,
            instances,
            motions,
            tlas,
            bounded,
            unbounded,
        }
    }

    /// The shape of instance `index`, if there is one.
    #[inline]
    pub fn shape_of(&self, index: u32) -> Option<&'a Shape> {
        let inst = self.instances.get(index as usize)?;
        self.shapes.get(inst.shape as usize)
    }

    /// The number of instances in the tree and tested one by one outside it.
    pub fn instance_counts(&self) -> (usize, usize) {
        (self.bounded.len(), self.unbounded.len())
    }

    /// The world bounds of everything bounded (empty if nothing is).
    pub fn bounds(&self) -> Aabb {
        if self.bounded.is_empty() {
            Aabb::empty()
        } else {
            self.tlas.total_aabb
        }
    }

    /// Whether any instance moves.
    pub fn has_motion(&self) -> bool {
        !self.motions.is_empty()
    }

    /// Instance `index` at shutter fraction `time` (`[0, 1]`): itself when it holds still,
    /// else placed by its motion there; `None` when that placement is singular (the instance is
    /// flat and hit by nothing then) or there is no such instance.
    #[inline]
    pub fn instance_at(&self, index: u32, time: f32) -> Option<Instance> {
        let inst = self.instances.get(index as usize)?;
        self.moved(inst, time).unwrap_or(Some(*inst))
    }

    /// `inst` at `time` when it moves (`Some`, `None` inside when singular there), `None`
    /// when it holds still.
    #[inline]
    fn moved(&self, inst: &Instance, time: f32) -> Option<Option<Instance>> {
        let motion = self.motions.get(inst.motion()? as usize)?;
        Some(inst.placed_at(motion.at(time)))
    }

    #[inline]
    fn test_instance(
        &self,
        index: u32,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        time: f32,
        cost: &mut Cost,
    ) -> Option<(f32, Hit)> {
        let inst = &self.instances[index as usize];
        if inst.motion().is_some() {
            return self.test_moving(index, ray, t_min, t_max, time, cost);
        }
        self.test_placed(index, inst, ray, t_min, t_max, cost)
    }

    /// [`Accel::test_instance`] of a moving instance, placed at `time` first: out of line, so
    /// that instances holding still pay one branch.
    #[inline(never)]
    fn test_moving(
        &self,
        index: u32,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        time: f32,
        cost: &mut Cost,
    ) -> Option<(f32, Hit)> {
        let inst = &self.instances[index as usize];
        match self.moved(inst, time) {
            None => self.test_placed(index, inst, ray, t_min, t_max, cost),
            Some(placed) => self.test_placed(index, &placed?, ray, t_min, t_max, cost),
        }
    }

    /// Instance `index`, placed as `inst`, against `ray`.
    #[inline(always)]
    fn test_placed(
        &self,
        index: u32,
        inst: &Instance,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        cost: &mut Cost,
    ) -> Option<(f32, Hit)> {
        let shape = &self.shapes[inst.shape as usize];
        cost.primitives += 1;
        let object_ray = inst.ray_to_object(ray);
        let h = shape.intersect(&object_ray, t_min, t_max, cost)?;
        Some((
            h.t,
            Hit {
                t: h.t,
                instance: index,
                normal: inst.normal_to_world(h.normal),
                object_point: object_ray.at(h.t),
                uv: h.uv,
            },
        ))
    }

    /// Whether instance `index`, at shutter time `time`, blocks `ray` within `(t_min, t_max)`.
    #[inline]
    fn occludes(
        &self,
        index: u32,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        time: f32,
        cost: &mut Cost,
    ) -> bool {
        let inst = &self.instances[index as usize];
        if inst.motion().is_some() {
            return self.occludes_moving(inst, ray, t_min, t_max, time, cost);
        }
        let shape = &self.shapes[inst.shape as usize];
        cost.primitives += 1;
        shape.occluded(&inst.ray_to_object(ray), t_min, t_max, cost)
    }

    /// [`Accel::occludes`] of a moving instance, out of line.
    #[inline(never)]
    fn occludes_moving(
        &self,
        inst: &Instance,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        time: f32,
        cost: &mut Cost,
    ) -> bool {
        let placed = match self.moved(inst, time) {
            None => *inst,
            Some(None) => return false,
            Some(Some(placed)) => placed,
        };
        let shape = &self.shapes[placed.shape as usize];
        cost.primitives += 1;
        shape.occluded(&placed.ray_to_object(ray), t_min, t_max, cost)
    }

    /// The closest hit along `ray` with `t_min < t < t_max`, every instance at the frame's
    /// time (the shutter's opening).
    pub fn closest_hit(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> Option<Hit> {
        self.closest_hit_at(ray, t_min, t_max, 0.0, cost)
    }

    /// The closest hit along `ray` with `t_min < t < t_max`, moving instances placed at
    /// shutter fraction `time` (`[0, 1]`).
    pub fn closest_hit_at(
        &self,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        time: f32,
        cost: &mut Cost,
    ) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        for &i in &self.unbounded {
            if let Some((t, h)) = self.test_instance(i, ray, t_min, t_best, time, cost) {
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
                if let Some((t, h)) =
                    self.test_instance(index, ray, t_min, traverse_ray.tmax, time, cost)
                {
                    traverse_ray.tmax = t;
                    best = Some(h);
                }
            }
        );
        best
    }

    /// Whether anything lies along `ray` with `t_min < t < t_max` (shadow rays), every
    /// instance at the frame's time (the shutter's opening).
    pub fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> bool {
        self.occluded_at(ray, t_min, t_max, 0.0, cost)
    }

    /// Whether anything lies along `ray` with `t_min < t < t_max`, moving instances placed at
    /// shutter fraction `time` (`[0, 1]`).
    pub fn occluded_at(
        &self,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        time: f32,
        cost: &mut Cost,
    ) -> bool {
        for &i in &self.unbounded {
            if self.occludes(i, ray, t_min, t_max, time, cost) {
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
                    let index = self.bounded[prim as usize];
                    if self.occludes(index, ray, t_min, t_max, time, cost) {
                        hit = true;
                        break 'outer;
                    }
                }
            );
        }
        hit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::{Cuboid, Plane, Sphere, Torus};
    use glam::{Affine3A, Quat, Vec3};

    /// The closest hit of `ray` over every instance, one by one: `(t, instance index)`.
    fn brute_force(
        shapes: &[Shape],
        ray: &Ray,
        instances: impl Iterator<Item = Instance>,
    ) -> Option<(f32, u32)> {
        let mut best: Option<(f32, u32)> = None;
        for (i, inst) in instances.enumerate() {
            let h = shapes[inst.shape as usize].intersect(
                &inst.ray_to_object(ray),
                0.0,
                f32::INFINITY,
                &mut Cost::default(),
            );
            if let Some(h) = h
                && best.is_none_or(|(t, _)| h.t < t)
            {
                best = Some((h.t, i as u32));
            }
        }
        best
    }

    /// A deterministic pseudo-random number in [0, 1).
    fn rnd(i: u32) -> f32 {
        let mut h = i.wrapping_mul(0x9e37_79b9) ^ 0x85eb_ca6b;
        h ^= h >> 15;
        h = h.wrapping_mul(0x2c1b_3c6d);
        h ^= h >> 12;
        (h >> 8) as f32 / 16_777_216.0
    }

    fn scene() -> (Vec<Shape>, Vec<Instance>) {
        let shapes = vec![
            Shape::Sphere(Sphere::new(0.5).unwrap()),
            Shape::Cuboid(Cuboid::new(Vec3::new(0.3, 0.6, 0.2)).unwrap()),
            Shape::Torus(Torus::new(0.5, 0.15).unwrap()),
            Shape::Plane(Plane::new(Vec3::Y, -3.0).unwrap()),
        ];
        let mut instances = vec![Instance::new(3, 0, Affine3A::IDENTITY).unwrap()];
        for i in 0..300u32 {
            let p = Vec3::new(
                rnd(3 * i) * 20.0 - 10.0,
                rnd(3 * i + 1) * 6.0 - 2.0,
                rnd(3 * i + 2) * 20.0 - 10.0,
            );
            let q = Quat::from_axis_angle(
                Vec3::new(rnd(i + 7), rnd(i + 8), 0.3).normalize(),
                rnd(i + 9) * 6.0,
            );
            let s = Vec3::new(0.5 + rnd(i + 10), 0.5 + rnd(i + 11), 0.5 + rnd(i + 12));
            instances.push(
                Instance::new(i % 3, 0, Affine3A::from_scale_rotation_translation(s, q, p))
                    .unwrap(),
            );
        }
        (shapes, instances)
    }

    #[test]
    fn tlas_agrees_with_brute_force() {
        let (shapes, instances) = scene();
        let accel = Accel::build(&shapes, &instances);
        assert_eq!(accel.instance_counts(), (300, 1));
        let mut mismatches = 0;
        for k in 0..4000u32 {
            let o = Vec3A::new(
                rnd(k * 5) * 30.0 - 15.0,
                rnd(k * 5 + 1) * 10.0 - 3.0,
                rnd(k * 5 + 2) * 30.0 - 15.0,
            );
            let target = Vec3A::new(
                rnd(k * 7) * 20.0 - 10.0,
                rnd(k * 7 + 1) * 4.0 - 2.0,
                rnd(k * 7 + 2) * 20.0 - 10.0,
            );
            let ray = Ray::new(o, target - o);
            let mut cost = Cost::default();
            let got = accel.closest_hit(&ray, 0.0, f32::INFINITY, &mut cost);
            let best = brute_force(&shapes, &ray, instances.iter().copied());
            match (got, best) {
                (None, None) => {}
                (Some(g), Some((t, i)))
                    if g.instance == i && (g.t - t).abs() <= 1e-5 * t.max(1.0) => {}
                _ => mismatches += 1,
            }
            let occluded = accel.occluded(&ray, 0.0, f32::INFINITY, &mut cost);
            assert_eq!(occluded, best.is_some(), "ray {k}");
            if let Some((t, _)) = best {
                // Nothing strictly before the closest hit.
                assert!(
                    !accel.occluded(&ray, 0.0, t * 0.999, &mut Cost::default()),
                    "ray {k}"
                );
            }
        }
        assert_eq!(mismatches, 0);
    }

    /// Moving instances (every third one of the random scene, each turning and sliding over
    /// the interval) are found at any shutter time as a brute-force test of every instance
    /// placed at that time finds them: the tree's bounds hold them over the whole interval.
    #[test]
    fn moving_instances_are_found_at_any_time() {
        use glam::{DAffine3, DQuat, DVec3};
        let (shapes, instances) = scene();
        let mut motions = Vec::new();
        let moving: Vec<Instance> = instances
            .iter()
            .enumerate()
            .map(|(i, inst)| {
                if i % 3 != 1 {
                    return *inst;
                }
                let start = inst.world_from_object().as_daffine3();
                let k = i as u32;
                let place = |u: f64| {
                    DAffine3::from_rotation_translation(
                        DQuat::from_rotation_y(3.0 * u * f64::from(rnd(k + 20))),
                        DVec3::new(4.0 * u * f64::from(rnd(k + 21)), u, 0.0),
                    ) * start
                };
                let keys = [place(0.0), place(0.5), place(1.0)];
                let middles = [place(0.25), place(0.75)];
                let object = shapes[inst.shape as usize].bounds().unwrap();
                let (motion, _) =
                    crate::geometry::motion::Motion::fit(&keys, &middles, &object).unwrap();
                motions.push(motion);
                inst.with_motion(motions.len() as u32 - 1)
            })
            .collect();
        let accel = Accel::build_moving(&shapes, &moving, &motions);
        assert!(accel.has_motion());
        let mut hits_on_moving = 0;
        for k in 0..3000u32 {
            let time = rnd(k * 11 + 5);
            let o = Vec3A::new(
                rnd(k * 5) * 30.0 - 15.0,
                rnd(k * 5 + 1) * 10.0 - 3.0,
                rnd(k * 5 + 2) * 30.0 - 15.0,
            );
            let target = Vec3A::new(
                rnd(k * 7) * 24.0 - 10.0,
                rnd(k * 7 + 1) * 4.0 - 2.0,
                rnd(k * 7 + 2) * 20.0 - 10.0,
            );
            let ray = Ray::new(o, target - o);
            let got = accel.closest_hit_at(&ray, 0.0, f32::INFINITY, time, &mut Cost::default());
            let placed = (0..moving.len()).map(|i| accel.instance_at(i as u32, time).unwrap());
            let best = brute_force(&shapes, &ray, placed);
            match (got, best) {
                (None, None) => {}
                (Some(g), Some((t, i))) => {
                    assert_eq!(g.instance, i, "ray {k}");
                    assert!((g.t - t).abs() <= 1e-5 * t.max(1.0), "ray {k}");
                    hits_on_moving += usize::from(i % 3 == 1);
                }
                _ => panic!("ray {k} at {time}: {got:?} against {best:?}"),
            }
            assert_eq!(
                accel.occluded_at(&ray, 0.0, f32::INFINITY, time, &mut Cost::default()),
                best.is_some(),
                "ray {k}"
            );
        }
        assert!(hits_on_moving > 100, "{hits_on_moving}");
    }

    #[test]
    fn degenerate_instances_are_left_out_and_counted_work_grows() {
        let shapes = vec![Shape::Sphere(Sphere::new(1.0).unwrap())];
        let flat = Affine3A::from_mat3(glam::Mat3::from_diagonal(Vec3::new(1.0, 0.0, 1.0)));
        let instances = vec![
            Instance::new(0, 0, flat).unwrap(),
            Instance::new(0, 0, Affine3A::IDENTITY).unwrap(),
        ];
        let accel = Accel::build(&shapes, &instances);
        assert_eq!(accel.instance_counts(), (0, 1));
        let mut cost = Cost::default();
        let hit = accel
            .closest_hit(
                &Ray::new(Vec3A::new(0.0, 0.0, 5.0), -Vec3A::Z),
                0.0,
                f32::INFINITY,
                &mut cost,
            )
            .unwrap();
        assert_eq!(hit.instance, 1);
        assert!((hit.t - 4.0).abs() < 1e-5);
        assert!(cost.primitives >= 1);
        // Two and three instances go in the tree, and are found.
        for n in [2usize, 3] {
            let many: Vec<Instance> = (0..n)
                .map(|i| {
                    Instance::new(
                        0,
                        0,
                        Affine3A::from_translation(Vec3::new(3.0 * i as f32, 0.0, 0.0)),
                    )
                    .unwrap()
                })
                .collect();
            let accel = Accel::build(&shapes, &many);
            assert_eq!(accel.instance_counts(), (n, 0));
            for i in 0..n {
                let o = Vec3A::new(3.0 * i as f32, 0.0, 5.0);
                // `-Vec3A::Z` is (-0, -0, -1): negative zeros must not make the tree miss.
                let hit = accel
                    .closest_hit(&Ray::new(o, -Vec3A::Z), 0.0, f32::INFINITY, &mut cost)
                    .unwrap();
                assert_eq!(hit.instance as usize, i);
                assert!(accel.occluded(&Ray::new(o, -Vec3A::Z), 0.0, f32::INFINITY, &mut cost));
            }
        }
        // An empty frame hits nothing.
        let none = Accel::build(&shapes, &[]);
        assert!(
            none.closest_hit(&Ray::new(Vec3A::ZERO, Vec3A::X), 0.0, 1.0, &mut cost)
                .is_none()
        );
        assert!(!none.occluded(&Ray::new(Vec3A::ZERO, Vec3A::X), 0.0, 1.0, &mut cost));
    }
}
