//! Ray differentials (Igehy, "Tracing ray differentials", SIGGRAPH 1999): with each camera ray,
//! the two rays through the neighbouring image positions one pixel step to the right and one
//! down, carried through mirror reflection and refraction, so that a hit knows the footprint of
//! its pixel on the surface and a pattern can be filtered over it (`pattern_filter.rs`).
//!
//! The offset rays are kept as whole rays (origin and unit direction) rather than as
//! derivatives, and the footprint is where they meet the hit's tangent plane, as pbrt-v4 does.
//! The camera makes them through its own `ray` map, so every projection and the thin lens (the
//! same lens sample) are exact. At a mirror or a refraction the offset rays leave from their own
//! tangent-plane points, reflected or refracted about the hit's normal: exact for flat mirrors
//! and glass, and for curved ones the footprint ignores the curvature (the normal's change across
//! the footprint), which underestimates the footprint's growth after a convex mirror.

use glam::Vec3A;

use super::material::{reflect, refract};
use crate::geometry::ray::Ray;

/// The largest footprint kept, in world units: past it a pattern is filtered to its mean anyway,
/// and it keeps grazing hits (an offset ray almost parallel to the plane) finite.
const MAX_FOOTPRINT: f32 = 1e6;

/// The rays through the neighbouring image positions of a ray: one step right (`x`) and one step
/// down (`y`). Directions are unit length, as the main ray's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayDifferential {
    pub x: Ray,
    pub y: Ray,
}

/// A pixel's footprint on a surface: the displacements of the hit point towards the two
/// neighbouring image positions, in world space (on the tangent plane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    pub dp_dx: Vec3A,
    pub dp_dy: Vec3A,
}

impl Footprint {
    /// The half-extents, per axis, of the box around the point that holds the footprint's
    /// parallelogram `p ± dp_dx ± dp_dy` scaled by one half each side (pbrt's filter width:
    /// `max(|dp/dx|, |dp/dy|)` per axis).
    #[inline]
    pub fn half_extent(&self) -> Vec3A {
        self.dp_dx.abs().max(self.dp_dy.abs())
    }
}

impl RayDifferential {
    /// The footprint at the point `p` with unit normal `n` that the main ray hit: where the offset
    /// rays meet the tangent plane. `None` when an offset ray runs parallel to the plane or meets
    /// it behind its origin, or the footprint is not finite (the pattern is then not filtered).
    #[inline]
    pub fn footprint(&self, p: Vec3A, n: Vec3A) -> Option<Footprint> {
        let d = n.dot(p);
        let meet = |r: &Ray| -> Option<Vec3A> {
            let denom = n.dot(r.dir);
            let t = (d - n.dot(r.origin)) / denom;
            let q = r.origin + r.dir * t;
            (t > 0.0 && q.is_finite()).then_some(q - p)
        };
        let dp_dx = meet(&self.x)?;
        let dp_dy = meet(&self.y)?;
        let far = dp_dx.length_squared().max(dp_dy.length_squared());
        (far <= MAX_FOOTPRINT * MAX_FOOTPRINT).then_some(Footprint { dp_dx, dp_dy })
    }

    /// The differential of the mirror reflection about the unit normal `n` (facing the incoming
    /// side) of a ray that hit `p` with footprint `f`: each offset ray leaves from its own point
    /// of the footprint, its direction reflected about `n`.
    #[inline]
    pub fn reflected(&self, p: Vec3A, f: &Footprint, n: Vec3A) -> RayDifferential {
        RayDifferential {
            x: Ray::new(p + f.dp_dx, reflect(self.x.dir, n)),
            y: Ray::new(p + f.dp_dy, reflect(self.y.dir, n)),
        }
    }

    /// The differential of the refraction with index ratio `eta` through the unit normal `n`
    /// (facing the incoming side); `None` when an offset ray is totally reflected (the
    /// transmitted ray then carries no differential and its patterns are not filtered).
    #[inline]
    pub fn refracted(
        &self,
        p: Vec3A,
        f: &Footprint,
        n: Vec3A,
        eta: f32,
    ) -> Option<RayDifferential> {
        Some(RayDifferential {
            x: Ray::new(p + f.dp_dx, refract(self.x.dir, n, eta)?.normalize()),
            y: Ray::new(p + f.dp_dy, refract(self.y.dir, n, eta)?.normalize()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
        Ray::new(Vec3A::from(o), Vec3A::from(d).normalize())
    }

    /// Rays from one point through a plane at distance `h` below: the footprint is the spacing
    /// of their crossings, `h · tan` differences, exactly.
    #[test]
    fn footprint_on_a_plane_is_where_the_offset_rays_cross_it() {
        let diff = RayDifferential {
            x: ray([0.0, 2.0, 0.0], [0.1, -1.0, 0.0]),
            y: ray([0.0, 2.0, 0.0], [0.0, -1.0, 0.2]),
        };
        let f = diff.footprint(Vec3A::ZERO, Vec3A::Y).unwrap();
        assert!(
            (f.dp_dx - Vec3A::new(0.2, 0.0, 0.0)).length() < 1e-6,
            "{f:?}"
        );
        assert!(
            (f.dp_dy - Vec3A::new(0.0, 0.0, 0.4)).length() < 1e-6,
            "{f:?}"
        );
        assert!((f.half_extent() - Vec3A::new(0.2, 0.0, 0.4)).length() < 1e-6);
    }

    #[test]
    fn offset_rays_that_miss_the_plane_give_no_footprint() {
        let diff = RayDifferential {
            x: ray([0.0, 2.0, 0.0], [1.0, 0.0, 0.0]),
            y: ray([0.0, 2.0, 0.0], [0.0, 1.0, 0.0]),
        };
        assert!(diff.footprint(Vec3A::ZERO, Vec3A::Y).is_none());
    }

    /// A flat mirror: the reflected differential is the differential of the mirror image
    /// camera, so its footprint on a plane beyond is what the unfolded rays give.
    #[test]
    fn a_flat_mirror_unfolds_the_differential() {
        // Rays from (0, 2, 0) down to the mirror y = 0, then to the plane y = 3 above it:
        // unfolded, the plane is at depth 5 below the origin.
        let diff = RayDifferential {
            x: ray([0.0, 2.0, 0.0], [0.1, -1.0, 0.0]),
            y: ray([0.0, 2.0, 0.0], [0.0, -1.0, 0.2]),
        };
        let f = diff.footprint(Vec3A::ZERO, Vec3A::Y).unwrap();
        let r = diff.reflected(Vec3A::ZERO, &f, Vec3A::Y);
        let at = Vec3A::new(0.0, 3.0, 0.0);
        let g = r.footprint(at, -Vec3A::Y).unwrap();
        assert!(
            (g.dp_dx - Vec3A::new(0.5, 0.0, 0.0)).length() < 1e-5,
            "{g:?}"
        );
        assert!(
            (g.dp_dy - Vec3A::new(0.0, 0.0, 1.0)).length() < 1e-5,
            "{g:?}"
        );
    }

    /// Refraction at normal incidence through a flat slab keeps a parallel bundle parallel, and
    /// bends an oblique offset ray by Snell's law.
    #[test]
    fn refraction_bends_the_offset_rays_by_snell() {
        let diff = RayDifferential {
            x: ray([0.3, 1.0, 0.0], [0.0, -1.0, 0.0]),
            y: ray([0.0, 1.0, 0.0], [0.6, -0.8, 0.0]),
        };
        let f = Footprint {
            dp_dx: Vec3A::new(0.3, 0.0, 0.0),
            dp_dy: Vec3A::new(0.75, 0.0, 0.0),
        };
        let t = diff
            .refracted(Vec3A::ZERO, &f, Vec3A::Y, 1.0 / 1.5)
            .unwrap();
        assert!((t.x.dir - Vec3A::NEG_Y).length() < 1e-6);
        let sin_t = t.y.dir.x;
        assert!((sin_t - 0.6 / 1.5).abs() < 1e-6, "{sin_t}");
        assert!((t.y.dir.length() - 1.0).abs() < 1e-6);
        // From inside glass at a grazing angle: total internal reflection.
        let tir = RayDifferential {
            x: ray([0.0, 1.0, 0.0], [0.9, -0.1, 0.0]),
            y: ray([0.0, 1.0, 0.0], [0.9, -0.1, 0.0]),
        };
        assert!(tir.refracted(Vec3A::ZERO, &f, Vec3A::Y, 1.5).is_none());
    }
}
