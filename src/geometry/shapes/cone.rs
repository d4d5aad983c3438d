//! The closed cone standing on the y axis: one nappe of the double cone intersected with the
//! slab between base and apex, its quadratic solved in `f64` without cancellation.

use glam::{DVec3, Vec2, Vec3A};

use super::{
    Part, ShapeError, check_size, finish, in_range, padded, polar_uv, turn_about_y, usable,
};
use crate::geometry::intersect::{Aabb, Cost, Intersect, SurfaceHit};
use crate::geometry::ray::Ray;

/// A closed cone standing on the y axis: the base, a disk of `radius` at y = 0 (capped, normal
/// -y), and the apex at y = `height`: `sqrt(x² + z²) ≤ radius · (1 - y / height)`, `0 ≤ y ≤
/// height`.
///
/// Intersection: the solid is convex, the intersection of one nappe of the double cone `x² + z² =
/// k² (height - y)²` (`k = radius / height`) with the slab `0 ≤ y ≤ height`; the ray's interval
/// inside it is the intersection of the two intervals, as for [`Cylinder`]. The quadratic is
/// solved in `f64` with the cancellation-free root pair `q / A`, `C / q`, because its leading
/// coefficient cancels for rays parallel to a generator and its constant term near the surface.
///
/// Normal: on the side, the analytic normal `(h·x/ρ, radius, h·z/ρ)` normalized (`ρ = sqrt(x² +
/// z²)`), which depends only on the angle about y; at the apex itself, where it is undefined,
/// +y. On the base, -y. uv: on the side `(φ / 2π, y / height)`; on the base polar, `(r / radius,
/// φ / 2π)`.
///
/// [`Cylinder`]: super::Cylinder
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    pub radius: f32,
    pub height: f32,
}

impl Cone {
    pub fn new(radius: f32, height: f32) -> Result<Self, ShapeError> {
        Ok(Self {
            radius: check_size("cone", "radius", radius)?,
            height: check_size("cone", "height", height)?,
        })
    }

    #[inline]
    fn nearest(
        &self,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        _: &mut Cost,
    ) -> Option<(f32, Part, DVec3)> {
        usable(ray)?;
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let height = f64::from(self.height);
        let k = f64::from(self.radius) / height;
        let k2 = k * k;
        let w = height - o.y;
        // f(t) = A t² + 2 B t + C: negative inside the double cone.
        let a = d.x * d.x + d.z * d.z - k2 * d.y * d.y;
        let b = o.x * d.x + o.z * d.z + k2 * w * d.y;
        let c = o.x * o.x + o.z * o.z - k2 * w * w;
        const INF: f64 = f64::INFINITY;
        let (cone_in, cone_out) = if a == 0.0 {
            // Parallel to a generator: f is linear, negative on a half-line.
            if b == 0.0 {
                if c <= 0.0 { (-INF, INF) } else { return None }
            } else {
                let t = -c / (2.0 * b);
                if b > 0.0 { (-INF, t) } else { (t, INF) }
            }
        } else {
            let mut disc = b * b - a * c;
            if a < 0.0 {
                // Steeper than the cone: the line runs from one nappe to the other, so the roots
                // are real; a negative `disc` is rounding on a line through the apex.
                disc = disc.max(0.0);
            } else if !(disc >= 0.0) {
                return None;
            }
            let q = -(b + disc.sqrt().copysign(b));
            let (r0, r1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
            let (t0, t1) = (r0.min(r1), r0.max(r1));
            if a > 0.0 {
                (t0, t1)
            } else if d.y > 0.0 {
                (-INF, t0) // the lower nappe is behind
            } else {
                (t1, INF)
            }
        };
        // The slab 0 ≤ y ≤ height; the y = height end only ever meets the solid at the apex.
        let (slab_in, slab_out, base_in, base_out) = if d.y != 0.0 {
            let (t_base, t_apex) = (-o.y / d.y, w / d.y);
            if d.y > 0.0 {
                (t_base, t_apex, true, false)
            } else {
                (t_apex, t_base, false, true)
            }
        } else if (0.0..=height).contains(&o.y) {
            (-INF, INF, false, false)
        } else {
            return None;
        };
        let (t_in, part_in) = if cone_in < slab_in && base_in {
            (slab_in, Part::Cap(-1.0))
        } else {
            (cone_in.max(slab_in), Part::Side)
        };
        let (t_out, part_out) = if cone_out > slab_out && base_out {
            (slab_out, Part::Cap(-1.0))
        } else {
            (cone_out.min(slab_out), Part::Side)
        };
        if !(t_in <= t_out) {
            return None;
        }
        let (ti, to) = (t_in as f32, t_out as f32);
        if in_range(ti, t_min, t_max) {
            Some((ti, part_in, o + d * t_in))
        } else if in_range(to, t_min, t_max) {
            Some((to, part_out, o + d * t_out))
        } else {
            None
        }
    }

    #[inline]
    fn dress(&self, _: &Ray, (t, part, p): (f32, Part, DVec3)) -> Option<SurfaceHit> {
        let p = p.as_vec3a();
        match part {
            Part::Side => {
                let rho = (p.x * p.x + p.z * p.z).sqrt();
                let normal = if rho > 0.0 {
                    let s = self.height / rho;
                    Vec3A::new(s * p.x, self.radius, s * p.z).normalize_or(Vec3A::Y)
                } else {
                    Vec3A::Y
                };
                let v = (p.y / self.height).clamp(0.0, 1.0);
                finish(t, normal, Vec2::new(turn_about_y(p.x, p.z), v))
            }
            Part::Cap(y) => finish(t, Vec3A::new(0.0, y, 0.0), polar_uv(p.x, p.z, self.radius)),
        }
    }
}

impl Intersect for Cone {
    fn bounds(&self) -> Option<Aabb> {
        let r = self.radius;
        Some(padded(
            Vec3A::new(-r, 0.0, -r),
            Vec3A::new(r, self.height, r),
        ))
    }
    intersect_via!(nearest, dress);
}
