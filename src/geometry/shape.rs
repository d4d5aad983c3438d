//! The [`Shape`] enum: every shape the renderer knows, behind one type that implements
//! [`Intersect`] by a `match` on its variant, so the renderer calls shapes without dynamic
//! dispatch.
//!
//! The interface itself (`Intersect`, `SurfaceHit`, `Cost`, `Aabb`) lives in `intersect.rs` and
//! the ray in `ray.rs`; the shapes import those and never this file, which imports them. Adding a
//! shape (the quaternion Julia set, say) means one more variant and one more match arm here; the
//! acceleration structure, the instances and the integrator do not change.

use std::sync::Arc;

use glam::Vec3A;

use super::intersect::{Aabb, Cost, Intersect, SurfaceHit};
use super::julia::Julia;
use super::mesh::Mesh;
use super::ray::Ray;
use super::shapes::{Cone, Cuboid, Cylinder, Disk, Plane, Sphere, Torus};
use super::spheres::SphereSet;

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
    /// Spheres behind one BVH: a point cloud (built once) or a particle system's live
    /// particles (rebuilt per frame).
    Spheres(Arc<SphereSet>),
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
            Shape::Spheres($s) => $e,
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
