//! Instances: a shape placed in the world by a general affine transform, with the inverse maps
//! that rays and normals need precomputed.
//!
//! Transforms need not be rigid: scenes deliberately show the shear and shrink of entry-wise
//! matrix interpolation. Rays go into object space through `object_from_world` *without*
//! renormalizing the direction, so the hit parameter `t` is the same in both spaces; normals come
//! back through the inverse transpose of the linear part.

use glam::{Affine3A, Mat3A, Vec3A};
use thiserror::Error;

use super::intersect::Aabb;

use super::ray::Ray;

/// Why an instance could not be placed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InstanceError {
    #[error("the instance transform is not finite")]
    NonFinite,
}

/// Below this |det| of the linear part an instance is degenerate: squashed flat (as entry-wise
/// matrix lerp between I and a half turn does at its midpoint), it has no volume and no visible
/// surface, and is left out of the frame instead of producing NaNs.
pub const DEGENERATE_DETERMINANT: f32 = 1e-9;

/// A shape in the world: which shape, which material, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instance {
    /// Index into the frame's shape table.
    pub shape: u32,
    /// Index into the frame's material table.
    pub material: u32,
    world_from_object: Affine3A,
    object_from_world: Affine3A,
    /// Inverse transpose of the linear part: object normals to world normals (unnormalized).
    world_normal_from_object: Mat3A,
    degenerate: bool,
    /// Index into the frame's motions when the instance moves while the shutter is open
    /// ([`super::motion::Motion`]); its transforms above are then those at the frame's time.
    motion: Option<u32>,
}

impl Instance {
    /// Places `shape` with `world_from_object`. A non-finite transform is an error; a singular
    /// one gives a degenerate instance (see [`Instance::is_degenerate`]).
    pub fn new(
        shape: u32,
        material: u32,
        world_from_object: Affine3A,
    ) -> Result<Self, InstanceError> {
        let m = world_from_object;
        if !(m.matrix3.is_finite() && m.translation.is_finite()) {
            return Err(InstanceError::NonFinite);
        }
        let det = m.matrix3.determinant();
        // Scale-aware: compare with the size of the matrix entries cubed.
        let scale =
            m.matrix3.x_axis.length() * m.matrix3.y_axis.length() * m.matrix3.z_axis.length();
        let degenerate = !(det.abs() > DEGENERATE_DETERMINANT * scale.max(f32::MIN_POSITIVE));
        let (object_from_world, world_normal_from_object) = if degenerate {
            (Affine3A::IDENTITY, Mat3A::IDENTITY)
        } else {
            let inv = m.inverse();
            (inv, inv.matrix3.transpose())
        };
        Ok(Self {
            shape,
            material,
            world_from_object,
            object_from_world,
            world_normal_from_object,
            degenerate,
            motion: None,
        })
    }

    /// The same instance, moving by motion `index` of its frame while the shutter is open.
    pub fn with_motion(self, index: u32) -> Self {
        Self {
            motion: Some(index),
            ..self
        }
    }

    /// The index of the instance's motion in its frame, `None` for an instance that holds
    /// still while the shutter is open.
    #[inline]
    pub fn motion(&self) -> Option<u32> {
        self.motion
    }

    /// The same shape and material placed by `world_from_object` (a moving instance at one
    /// instant), without its motion; `None` when the transform is not finite or singular.
    #[inline]
    pub fn placed_at(&self, world_from_object: Affine3A) -> Option<Self> {
        Self::new(self.shape, self.material, world_from_object)
            .ok()
            .filter(|i| !i.degenerate)
    }

    pub fn world_from_object(&self) -> &Affine3A {
        &self.world_from_object
    }

    pub fn object_from_world(&self) -> &Affine3A {
        &self.object_from_world
    }

    /// Whether the transform is singular (the instance is flat and invisible).
    pub fn is_degenerate(&self) -> bool {
        self.degenerate
    }

    /// The world ray in object space; the direction is not renormalized, so `t` carries over.
    #[inline]
    pub fn ray_to_object(&self, ray: &Ray) -> Ray {
        Ray::new(
            self.object_from_world.transform_point3a(ray.origin),
            self.object_from_world.transform_vector3a(ray.dir),
        )
    }

    /// An object-space normal as a unit world-space normal.
    #[inline]
    pub fn normal_to_world(&self, n: Vec3A) -> Vec3A {
        (self.world_normal_from_object * n).normalize_or_zero()
    }

    /// An object-space point in world space.
    #[inline]
    pub fn point_to_world(&self, p: Vec3A) -> Vec3A {
        self.world_from_object.transform_point3a(p)
    }

    /// The world bounds of object-space bounds: the box around the eight transformed corners.
    pub fn world_bounds(&self, object: &Aabb) -> Aabb {
        let mut out = Aabb::empty();
        for i in 0..8 {
            let corner = Vec3A::new(
                if i & 1 == 0 {
                    object.min.x
                } else {
                    object.max.x
                },
                if i & 2 == 0 {
                    object.min.y
                } else {
                    object.max.y
                },
                if i & 4 == 0 {
                    object.min.z
                } else {
                    object.max.z
                },
            );
            out.extend(self.world_from_object.transform_point3a(corner));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Mat3, Quat, Vec3};

    #[test]
    fn rays_and_normals_round_trip_through_a_sheared_transform() {
        let shear = Mat3::from_cols(Vec3::X, Vec3::new(0.7, 1.0, 0.0), Vec3::new(0.0, 0.2, 0.5));
        let m = Affine3A::from_mat3_translation(shear, Vec3::new(1.0, 2.0, 3.0));
        let inst = Instance::new(0, 0, m).unwrap();
        assert!(!inst.is_degenerate());
        let world = Ray::new(Vec3A::new(0.0, 5.0, -4.0), Vec3A::new(0.1, -1.0, 0.9));
        let obj = inst.ray_to_object(&world);
        // The same t lands on the same point in both spaces.
        for t in [0.0, 0.5, 3.0] {
            let p = inst.point_to_world(obj.at(t));
            assert!((p - world.at(t)).length() < 1e-5);
        }
        // A normal stays perpendicular to every transformed tangent.
        let n = Vec3A::new(0.3, 0.8, -0.52).normalize();
        let tangent = n.any_orthonormal_vector();
        let nw = inst.normal_to_world(n);
        let tw = m.transform_vector3a(tangent);
        assert!(nw.dot(tw).abs() < 1e-5);
        assert!((nw.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn singular_and_non_finite_transforms() {
        // Entry-wise lerp of I and a half turn about x, halfway: diag(1, 0, 0).
        let flat = Affine3A::from_mat3(Mat3::from_diagonal(Vec3::new(1.0, 0.0, 0.0)));
        assert!(Instance::new(0, 0, flat).unwrap().is_degenerate());
        let nan = Affine3A::from_translation(Vec3::new(f32::NAN, 0.0, 0.0));
        assert_eq!(Instance::new(0, 0, nan), Err(InstanceError::NonFinite));
        // Tiny but regular scales are not degenerate.
        let tiny = Affine3A::from_scale(Vec3::splat(1e-3));
        assert!(!Instance::new(0, 0, tiny).unwrap().is_degenerate());
    }

    #[test]
    fn world_bounds_contain_the_transformed_box() {
        let m = Affine3A::from_rotation_translation(
            Quat::from_rotation_y(0.7),
            Vec3::new(1.0, 0.0, 0.0),
        );
        let inst = Instance::new(0, 0, m).unwrap();
        let b = Aabb::new(Vec3A::splat(-1.0), Vec3A::splat(1.0));
        let w = inst.world_bounds(&b);
        for i in 0..8 {
            let c = Vec3A::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            let p = m.transform_point3a(c);
            assert!(w.contains_point(p - (p - w.center()) * 1e-6));
        }
    }
}
