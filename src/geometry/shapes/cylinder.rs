//! The closed cylinder about the y axis: the ray's interval inside an infinite cylinder,
//! intersected with its interval inside the slab between the caps.

use glam::{Vec2, Vec3A};

use super::{
    Part, ShapeError, check_size, finish, in_range, padded, polar_uv, turn_about_y, usable,
};
use crate::geometry::intersect::{Aabb, Cost, Intersect, SurfaceHit};
use crate::geometry::ray::Ray;

/// A closed cylinder about the y axis: `x² + z² ≤ radius²`, `|y| ≤ half_height`, both caps.
///
/// Intersection: the solid is the intersection of an infinite cylinder and a slab, so the ray's
/// parameter interval inside it is the intersection of the two intervals (side: a quadratic in
/// the Haines et al. 2019 form, see [`Sphere`]; slab: two planes). The entry is returned, or the
/// exit when the entry is not in `(t_min, t_max)`; the rims between side and caps leave no crack.
///
/// Normal: radial `(x, 0, z) / r` on the side, ±y on the caps. uv: on the side `(φ / 2π, (y + h)
/// / 2h)`; on each cap polar, `(r / radius, φ / 2π)`.
///
/// [`Sphere`]: super::Sphere
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    pub radius: f32,
    pub half_height: f32,
}

impl Cylinder {
    pub fn new(radius: f32, half_height: f32) -> Result<Self, ShapeError> {
        Ok(Self {
            radius: check_size("cylinder", "radius", radius)?,
            half_height: check_size("cylinder", "half_height", half_height)?,
        })
    }

    #[inline]
    fn nearest(&self, ray: &Ray, t_min: f32, t_max: f32, _: &mut Cost) -> Option<(f32, Part)> {
        usable(ray)?;
        let (o, d) = (ray.origin, ray.dir);
        let (r, h) = (self.radius, self.half_height);
        // The infinite cylinder.
        let a = d.x * d.x + d.z * d.z;
        let (side_in, side_out) = if a > 0.0 {
            let t_mid = -(o.x * d.x + o.z * d.z) / a;
            let (cx, cz) = (o.x + t_mid * d.x, o.z + t_mid * d.z);
            let disc = r * r - (cx * cx + cz * cz);
            if !(disc >= 0.0) {
                return None;
            }
            let half = (disc / a).sqrt();
            (t_mid - half, t_mid + half)
        } else if o.x * o.x + o.z * o.z <= r * r {
            (f32::NEG_INFINITY, f32::INFINITY)
        } else {
            return None;
        };
        // The slab |y| ≤ h, and the cap crossed at each end.
        let (slab_in, slab_out, cap_in, cap_out) = if d.y != 0.0 {
            let (t_bottom, t_top) = ((-h - o.y) / d.y, (h - o.y) / d.y);
            if d.y > 0.0 {
                (t_bottom, t_top, -1.0, 1.0)
            } else {
                (t_top, t_bottom, 1.0, -1.0)
            }
        } else if o.y.abs() <= h {
            (f32::NEG_INFINITY, f32::INFINITY, 0.0, 0.0)
        } else {
            return None;
        };
        let (t_in, part_in) = if side_in >= slab_in {
            (side_in, Part::Side)
        } else {
            (slab_in, Part::Cap(cap_in))
        };
        let (t_out, part_out) = if side_out <= slab_out {
            (side_out, Part::Side)
        } else {
            (slab_out, Part::Cap(cap_out))
        };
        if !(t_in <= t_out) {
            None
        } else if in_range(t_in, t_min, t_max) {
            Some((t_in, part_in))
        } else if in_range(t_out, t_min, t_max) {
            Some((t_out, part_out))
        } else {
            None
        }
    }

    #[inline]
    fn dress(&self, ray: &Ray, (t, part): (f32, Part)) -> Option<SurfaceHit> {
        let p = ray.at(t);
        match part {
            Part::Side => {
                let normal = Vec3A::new(p.x, 0.0, p.z).normalize_or(Vec3A::X);
                let v = (0.5 + 0.5 * p.y / self.half_height).clamp(0.0, 1.0);
                finish(t, normal, Vec2::new(turn_about_y(p.x, p.z), v))
            }
            Part::Cap(y) => finish(t, Vec3A::new(0.0, y, 0.0), polar_uv(p.x, p.z, self.radius)),
        }
    }
}

impl Intersect for Cylinder {
    fn bounds(&self) -> Option<Aabb> {
        let h = Vec3A::new(self.radius, self.half_height, self.radius);
        Some(padded(-h, h))
    }
    intersect_via!(nearest, dress);
}
