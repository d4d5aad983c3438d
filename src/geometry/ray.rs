//! The ray: an origin and a direction, in world space or pushed into an object's space by an
//! instance's affine transform. Object-space directions are **not** renormalized, so a hit's
//! parameter `t` is the same in object and in world space.

use glam::Vec3A;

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
