//! The flat shapes, which have no inside: the infinite [`Plane`] and the [`Disk`] in the
//! xz-plane. Both are hit from either side and report their front normal.

use glam::{Vec2, Vec3, Vec3A};

use super::{ShapeError, check_size, finish, in_range, padded, polar_uv, usable};
use crate::geometry::intersect::{Aabb, Cost, Intersect, SurfaceHit};
use crate::geometry::ray::Ray;

/// The infinite plane of the points `p` with `normal · p = offset`: `normal` is unit length, and
/// `offset` is the signed distance of the plane from the origin along it.
///
/// Intersection: `t = (offset - n·o) / (n·d)`; a ray parallel to the plane misses (even one lying
/// in it). Normal: `normal`, on both sides. [`Intersect::bounds`] is `None`.
///
/// uv: **not** in `[0, 1]` and not wrapped: the coordinates of the hit point along the
/// orthonormal pair `(e1, e2)` that [`Plane::basis`] returns (Duff et al., "Building an
/// Orthonormal Basis, Revisited", JCGT 2017), with `e1 × e2 = normal`. For the floor (`normal =
/// +y`) that is `(x, -z)`. Patterns that want a tiling wrap it themselves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub normal: Vec3,
    pub offset: f32,
}

impl Plane {
    /// `normal` need not be unit length: it is normalized, and `offset` is then the distance along
    /// the unit normal (`normal = [0, 2, 0], offset = 1` is the plane y = 1).
    pub fn new(normal: Vec3, offset: f32) -> Result<Self, ShapeError> {
        let unit = normal
            .try_normalize()
            .ok_or(ShapeError::BadNormal { normal })?;
        if !offset.is_finite() {
            return Err(ShapeError::NonFinite {
                shape: "plane",
                param: "offset",
                value: offset,
            });
        }
        Ok(Self {
            normal: unit,
            offset,
        })
    }

    /// The in-plane axes of the uv map: unit, orthogonal, `e1 × e2 = normal`.
    pub fn basis(&self) -> (Vec3, Vec3) {
        self.normal.any_orthonormal_pair()
    }

    #[inline]
    fn nearest(&self, ray: &Ray, t_min: f32, t_max: f32, _: &mut Cost) -> Option<f32> {
        usable(ray)?;
        let n = Vec3A::from(self.normal);
        // n·d = 0 gives ±∞ or NaN, both out of range.
        let t = (self.offset - n.dot(ray.origin)) / n.dot(ray.dir);
        in_range(t, t_min, t_max).then_some(t)
    }

    #[inline]
    fn dress(&self, ray: &Ray, t: f32) -> Option<SurfaceHit> {
        let p = Vec3::from(ray.at(t));
        let (e1, e2) = self.basis();
        finish(t, self.normal.into(), Vec2::new(p.dot(e1), p.dot(e2)))
    }
}

impl Intersect for Plane {
    fn bounds(&self) -> Option<Aabb> {
        None
    }
    intersect_via!(nearest, dress);
}

// ------------------------------------------------------------------------------------------------
// Disk

/// A disk of `radius` in the xz-plane (y = 0), centred at the origin, facing +y.
///
/// Intersection: the plane y = 0, then `x² + z² ≤ radius²`; a ray parallel to the disk misses.
/// Normal: +y, on both sides. uv: polar, `(r / radius, φ / 2π)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disk {
    pub radius: f32,
}

impl Disk {
    pub fn new(radius: f32) -> Result<Self, ShapeError> {
        Ok(Self {
            radius: check_size("disk", "radius", radius)?,
        })
    }

    #[inline]
    fn nearest(&self, ray: &Ray, t_min: f32, t_max: f32, _: &mut Cost) -> Option<(f32, Vec3A)> {
        usable(ray)?;
        let t = -ray.origin.y / ray.dir.y;
        if !in_range(t, t_min, t_max) {
            return None;
        }
        let p = ray.at(t);
        (p.x * p.x + p.z * p.z <= self.radius * self.radius).then_some((t, p))
    }

    #[inline]
    fn dress(&self, _: &Ray, (t, p): (f32, Vec3A)) -> Option<SurfaceHit> {
        finish(t, Vec3A::Y, polar_uv(p.x, p.z, self.radius))
    }
}

impl Intersect for Disk {
    fn bounds(&self) -> Option<Aabb> {
        let r = self.radius;
        Some(padded(Vec3A::new(-r, 0.0, -r), Vec3A::new(r, 0.0, r)))
    }
    intersect_via!(nearest, dress);
}
