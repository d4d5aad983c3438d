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
        let (o, d) = (ray.origin, ray.dir);
        let t_mid = -o.dot(d) / a;
        let closest = o + d * t_mid;
        let disc = self.radius * self.radius - closest.length_squared(); // Δ / a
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

    #[inline]
    fn dress(&self, ray: &Ray, t: f32) -> Option<SurfaceHit> {
        let n = (ray.at(t) / self.radius).normalize_or(Vec3A::Y);
        let latitude = atan2_turns(n.y, (n.x * n.x + n.z * n.z).sqrt()); // in [-1/4, 1/4]
        let uv = Vec2::new(
            turn_about_y(n.x, n.z),
            (0.5 + 2.0 * latitude).clamp(0.0, 1.0),
        );
        finish(t, n, uv)
    }
}

impl Intersect for Sphere {
    fn bounds(&self) -> Option<Aabb> {
        let r = Vec3A::splat(self.radius);
        Some(padded(-r, r))
    }
    intersect_via!(nearest, dress);
}
