//! The intersection interface: what every shape, analytic or ray-marched or a triangle mesh,
//! answers in its own object space ([`Intersect`]), the [`SurfaceHit`] it returns, the [`Cost`]
//! it reports and the [`Aabb`] bounds it has (obvhs's box, so the acceleration structures take
//! them as they are).
//!
//! Rays reach a shape in object space through the inverse of an instance's affine transform and
//! are **not** renormalized there, so a hit's parameter `t` is the same in object and in world
//! space: every routine must accept a direction of any non-zero length. This file knows no
//! shape; the shapes implement the trait and `shape.rs` gathers them into one enum.

use glam::{Vec2, Vec3A};
pub use obvhs::aabb::Aabb;

use super::ray::Ray;

/// Where a ray meets a surface, in the shape's object space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceHit {
    /// The ray parameter, in `(t_min, t_max)`.
    pub t: f32,
    /// The unit outward surface normal in object space (not flipped towards the ray: the
    /// integrator decides which side it is on). For meshes with smooth normals, the interpolated
    /// shading normal.
    pub normal: Vec3A,
    /// Surface coordinates in `[0, 1]²` for texture patterns (each shape documents its map).
    pub uv: Vec2,
}

/// The work an intersection did, for the `cost` debug output and the benchmarks: BVH nodes
/// visited, primitives tested, distance-estimate steps.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Cost {
    pub nodes: u32,
    pub primitives: u32,
    pub steps: u32,
}

impl std::ops::AddAssign for Cost {
    fn add_assign(&mut self, o: Cost) {
        self.nodes += o.nodes;
        self.primitives += o.primitives;
        self.steps += o.steps;
    }
}

impl Cost {
    /// One number for the heat map.
    pub fn total(&self) -> u32 {
        self.nodes + self.primitives + self.steps
    }
}

/// What every shape answers in object space.
pub trait Intersect {
    /// The object-space bounds, or `None` for an unbounded shape (the infinite plane), which the
    /// acceleration structure then tests outside its tree.
    fn bounds(&self) -> Option<Aabb>;

    /// The closest hit with `t_min < t < t_max`, or `None`. `ray.dir` need not be unit length.
    /// Adds its work to `cost`. Must not allocate, lock or panic, whatever the ray.
    fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> Option<SurfaceHit>;

    /// Whether anything is hit with `t_min < t < t_max` (shadow rays). Shapes may answer faster
    /// than [`Intersect::intersect`] by stopping at the first hit found.
    fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> bool {
        self.intersect(ray, t_min, t_max, cost).is_some()
    }

    /// The fraction in `[0, 1]` of the ambient light that reaches the object-space `point` on
    /// the surface with unit outward `normal`, as far as the shape itself can tell cheaply (the
    /// Julia set from its distance estimate); 1, no occlusion, unless a shape overrides it.
    /// Called once per shading point when the frame has ambient light.
    fn ambient_occlusion(&self, point: Vec3A, normal: Vec3A) -> f32 {
        let _ = (point, normal);
        1.0
    }
}
