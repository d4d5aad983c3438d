//! The shape interface: what every shape, analytic or ray-marched or a triangle mesh, answers in
//! its own object space, and the [`Shape`] enum through which the renderer calls them without
//! dynamic dispatch.
//!
//! Rays reach a shape in object space through the inverse of an instance's affine transform and
//! are **not** renormalized there, so a hit's parameter `t` is the same in object and in world
//! space: every routine must accept a direction of any non-zero length. Adding a shape (the
//! quaternion Julia set, say) means one more variant and one more match arm in this file; the
//! acceleration structure, the instances and the integrator do not change.

use std::sync::Arc;

use glam::{Vec2, Vec3A};
pub use obvhs::aabb::Aabb;

use super::julia::Julia;
use super::mesh::Mesh;
use super::shapes::{Cone, Cuboid, Cylinder, Disk, Plane, Sphere, Torus};

/// A ray `origin + t · dir`, `t ≥ 0`. `dir` need not be unit length (object-space rays are the
/// world ray pushed through an affine map), but must be finite and non-zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    pub origin: Vec3A,
    pub dir: Vec3A,
}

impl Ray {
    #[inline]
    pub fn new(origin: Vec3A, dir: Vec3A) -> Self {
        Self { origin, dir }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3A {
        self.origin + self.dir * t
    }
}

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

/// Every shape the renderer knows. Meshes are shared (`Arc`) because a mesh's own BVH is built
/// once per sequence and reused in every frame in which the mesh appears.
#[derive(Debug, Clone)]
pub enum Shape {
    Sphere(Sphere),
    Cuboid(Cuboid),
    Plane(Plane),
    Disk(Disk),
    Cylinder(Cylinder),
    Cone(Cone),
    Torus(Torus),
    Julia(Julia),
    Mesh(Arc<Mesh>),
}

macro_rules! dispatch {
    ($self:expr, $s:ident => $e:expr) => {
        match $self {
            Shape::Sphere($s) => $e,
            Shape::Cuboid($s) => $e,
            Shape::Plane($s) => $e,
            Shape::Disk($s) => $e,
            Shape::Cylinder($s) => $e,
            Shape::Cone($s) => $e,
            Shape::Torus($s) => $e,
            Shape::Julia($s) => $e,
            Shape::Mesh($s) => $e,
        }
    };
}

impl Intersect for Shape {
    fn bounds(&self) -> Option<Aabb> {
        dispatch!(self, s => s.bounds())
    }

    #[inline]
    fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> Option<SurfaceHit> {
        dispatch!(self, s => s.intersect(ray, t_min, t_max, cost))
    }

    #[inline]
    fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> bool {
        dispatch!(self, s => s.occluded(ray, t_min, t_max, cost))
    }

    #[inline]
    fn ambient_occlusion(&self, point: Vec3A, normal: Vec3A) -> f32 {
        dispatch!(self, s => s.ambient_occlusion(point, normal))
    }
}
