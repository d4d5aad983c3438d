//! The sphere, centred at the origin: a quadratic whose discriminant comes from the distance
//! between the centre and the line, so that far origins and grazing rays keep their precision.

use glam::{Vec2, Vec3A};

use super::{ShapeError, atan2_turns, check_size, finish, in_range, padded, turn_about_y, usable};
use crate::geometry::intersect::{Aabb, Cost, Intersect, SurfaceHit};
use crate::geometry::ray::Ray;

/// A sphere of `radius` centred at the origin.
///
/// Intersection: the quadratic with the discriminant computed from the distance between the
/// centre and the line, `r² - |o - (o·d / d·d) d|²` (Haines, Günther and Akenine-Möller, "Precision
/// Improvements for Ray/Sphere Intersection", Ray Tracing Gems, 2019), which keeps its precision
/// for far origins and grazing rays. A ray tangent to the sphere hits or misses, never NaN.
///
/// Normal: `p / radius`. uv: `u = φ / 2π` (longitude about +y, module docs), `v = 0.5 +
/// latitude / π` (0 at the south pole -y, 1 at the north pole +y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    pub radius: f32,
}

impl Sphere {
    pub fn new(radius: f32) -> Result<Self, ShapeError> {
        Ok(Self {
            radius: check_size("sphere", "radius", radius)?,
        })
    }

    #[inline]
    fn nearest(&self, ray: &Ray, t_min: f32, t_max: f32, _: &mut Cost) -> Option<f32> {
        let a = usable(ray)?;
        nearest_on_sphere(ray.origin, ray.dir, a, self.radius, t_min, t_max)
    }

    #[inline]
    fn dress(&self, ray: &Ray, t: f32) -> Option<SurfaceHit> {
        let n = (ray.at(t) / self.radius).normalize_or(Vec3A::Y);
        finish(t, n, sphere_uv(n))
    }
}

/// The nearest `t` in `(t_min, t_max)` at which the ray `o + t d` (`a = |d|²`, a normal `f32`)
/// meets the sphere of `radius` about the origin: the precise quadratic of [`Sphere`]. Shared
/// with the sphere sets ([`crate::geometry::spheres`]), which pass `o` relative to the centre.
#[inline(always)]
pub(crate) fn nearest_on_sphere(
    o: Vec3A,
    d: Vec3A,
    a: f32,
    radius: f32,
    t_min: f32,
    t_max: f32,
) -> Option<f32> {
    let t_mid = -o.dot(d) / a;
    let closest = o + d * t_mid;
    let disc = radius * radius - closest.length_squared(); // Δ / a
    if !(disc >= 0.0) {
        return None;
    }
    let half = (disc / a).sqrt();
    let (t0, t1) = (t_mid - half, t_mid + half);
    if in_range(t0, t_min, t_max) {
        Some(t0)
    } else if in_range(t1, t_min, t_max) {
        Some(t1)
    } else {
        None
    }
}

/// [`Sphere`]'s uv of the unit normal `n`.
#[inline]
pub(crate) fn sphere_uv(n: Vec3A) -> Vec2 {
    let latitude = atan2_turns(n.y, (n.x * n.x + n.z * n.z).sqrt()); // in [-1/4, 1/4]
    Vec2::new(
        turn_about_y(n.x, n.z),
        (0.5 + 2.0 * latitude).clamp(0.0, 1.0),
    )
}

impl Intersect for Sphere {
    fn bounds(&self) -> Option<Aabb> {
        let r = Vec3A::splat(self.radius);
        Some(padded(-r, r))
    }
    intersect_via!(nearest, dress);
}
