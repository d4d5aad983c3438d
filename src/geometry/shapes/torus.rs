//! The ring torus about the y axis and the real-root isolation of its depressed quartic in
//! `f64`: the chord of the bounding sphere is cut where the quartic is monotone, and each sign
//! change is found by a bracketed Newton iteration.

use glam::{DVec3, Vec2, Vec3A};

use super::{
    ShapeError, atan2_turns, check_size, finish, in_range, padded, turn_about_y, usable, wrap_turn,
};
use crate::geometry::intersect::{Aabb, Cost, Intersect, SurfaceHit};
use crate::geometry::ray::Ray;

/// A ring torus in the xz-plane around the y axis: the points at distance `minor_radius` from the
/// circle of `major_radius` about y, `(sqrt(x² + z²) - R)² + y² = r²`. `new` requires `0 < r <
/// R`: the horn (`r = R`) and spindle (`r > R`) tori are rejected, since their surface meets
/// itself and the quartic then also describes an inner surface that is not part of the solid.
///
/// Intersection, all in `f64`:
/// 1. the ray's chord of the bounding sphere of radius `R + r` (grown by one part in 10⁶), as for
///    [`Sphere`]; a miss there is a miss;
/// 2. the origin moved to the chord's midpoint and the direction normalized (its length is kept
///    to turn the unit-speed parameter `s` back into the ray's `t`), which makes the quartic in
///    `s` monic and *depressed*, `s⁴ + c₂ s² + c₁ s + c₀`, with `|s| ≤ R + r`: well scaled for
///    any origin distance and direction length;
/// 3. real-root isolation instead of a closed form: the real roots of the cubic derivative (its
///    own monotone pieces split at `±sqrt(-c₂ / 6)`) cut the chord into pieces on which the
///    quartic is monotone, and a piece whose ends differ in sign holds exactly one root, which a
///    bracketed Newton iteration (Newton steps, bisection when a step would leave the bracket or
///    stall; "rtsafe", Numerical Recipes §9.4) converges to within 1e-10 (R + r). The pieces are
///    walked from the near end and the walk stops at the first root in `(t_min, t_max)`.
///
/// Because every returned root is a sign change of the quartic, there are no false hits; because
/// a tangency is decided by the sign of the quartic at a critical point, grazing rays agree with
/// the analytic silhouette to rounding in `f64`, with no speckles or holes (Ferrari's and
/// Descartes' formulas lose those digits to cancellation at grazing angles). The Newton iteration
/// on the quartic itself is the final polish, so no separate polishing step follows.
///
/// Normal: the normalized gradient of `(|p|² + R² - r²)² - 4R²(x² + z²)`, which on the surface
/// points away from the tube's centre circle. uv: `(φ / 2π, θ / 2π)`, `φ` the angle about y
/// (module docs), `θ = atan2(y, sqrt(x² + z²) - R)` the angle about the tube in `[0, 2π)`: zero
/// on the outer equator, a quarter turn on top.
///
/// [`Sphere`]: super::Sphere
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Torus {
    pub major_radius: f32,
    pub minor_radius: f32,
}

/// `s⁴ + c2 s² + c1 s + c0`.
#[derive(Clone, Copy)]
struct DepressedQuartic {
    c2: f64,
    c1: f64,
    c0: f64,
}

impl DepressedQuartic {
    #[inline]
    fn value(&self, s: f64) -> f64 {
        let s2 = s * s;
        s2 * (s2 + self.c2) + self.c1 * s + self.c0
    }

    #[inline]
    fn slope(&self, s: f64) -> f64 {
        s * (4.0 * s * s + 2.0 * self.c2) + self.c1
    }

    #[inline]
    fn curvature(&self, s: f64) -> f64 {
        12.0 * s * s + 2.0 * self.c2
    }
}

#[inline]
fn sign_change(fa: f64, fb: f64) -> bool {
    (fa > 0.0 && fb <= 0.0) || (fa < 0.0 && fb >= 0.0)
}

/// The root of `f` in `[a, b]`, given `f(a)` and `f(b)` of opposite signs and `f` monotone there:
/// Newton steps kept inside a shrinking bracket, bisection when a step would leave it or fail to
/// halve the step before last ("rtsafe"). `f` returns the value and the derivative.
#[inline]
fn bracketed_newton(
    f: impl Fn(f64) -> (f64, f64),
    (a, fa): (f64, f64),
    (b, fb): (f64, f64),
    tol: f64,
    iterations: &mut u32,
) -> f64 {
    if fb == 0.0 {
        return b;
    }
    if fa == 0.0 {
        return a;
    }
    let (mut lo, mut hi) = if fa < 0.0 { (a, b) } else { (b, a) }; // f(lo) < 0 < f(hi)
    // Start from the secant point, strictly inside the bracket.
    let mut x = a - fa * (b - a) / (fb - fa);
    if !(x > a.min(b) && x < a.max(b)) {
        x = 0.5 * (a + b);
    }
    let (mut step, mut step_before) = ((b - a).abs(), (b - a).abs());
    for _ in 0..64 {
        *iterations += 1;
        let (fx, dfx) = f(x);
        if fx == 0.0 {
            break;
        }
        if fx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let leaves = ((x - hi) * dfx - fx) * ((x - lo) * dfx - fx) >= 0.0;
        let stalls = (2.0 * fx).abs() > (step_before * dfx).abs();
        step_before = step;
        if leaves || stalls {
            step = 0.5 * (hi - lo);
            x = lo + step;
        } else {
            step = fx / dfx;
            x -= step;
        }
        if step.abs() <= tol {
            break;
        }
    }
    x
}

impl DepressedQuartic {
    /// The real roots in `[lo, hi]` in increasing order, each offered to `accept` until it takes
    /// one; that root is returned.
    #[inline]
    fn first_root(
        &self,
        lo: f64,
        hi: f64,
        tol: f64,
        iterations: &mut u32,
        mut accept: impl FnMut(f64) -> bool,
    ) -> Option<f64> {
        let value = |s: f64| (self.value(s), self.slope(s));
        let slope = |s: f64| (self.slope(s), self.curvature(s));
        // Where the slope (a cubic) is monotone: split at the zeros of its derivative.
        let mut ends = [hi; 3];
        if self.c2 < 0.0 {
            let w = (-self.c2 / 6.0).sqrt();
            let mut n = 0;
            for e in [-w, w] {
                if e > lo && e < hi {
                    ends[n] = e;
                    n += 1;
                }
            }
        }
        // Walk the pieces on which the quartic is monotone, from `lo`.
        let mut a = (lo, self.value(lo));
        let mut c = (lo, self.slope(lo));
        for end in ends {
            if end <= c.0 {
                continue;
            }
            let e = (end, self.slope(end));
            if sign_change(c.1, e.1) {
                let crit = bracketed_newton(slope, c, e, tol, iterations);
                let b = (crit, self.value(crit));
                if sign_change(a.1, b.1) {
                    let root = bracketed_newton(value, a, b, tol, iterations);
                    if accept(root) {
                        return Some(root);
                    }
                }
                a = b;
            }
            c = e;
        }
        let b = (hi, self.value(hi));
        if sign_change(a.1, b.1) {
            let root = bracketed_newton(value, a, b, tol, iterations);
            if accept(root) {
                return Some(root);
            }
        }
        None
    }
}

impl Torus {
    pub fn new(major_radius: f32, minor_radius: f32) -> Result<Self, ShapeError> {
        let major = check_size("torus", "major_radius", major_radius)?;
        let minor = check_size("torus", "minor_radius", minor_radius)?;
        if !(minor < major) {
            return Err(ShapeError::SelfIntersecting { major, minor });
        }
        Ok(Self {
            major_radius: major,
            minor_radius: minor,
        })
    }

    /// The nearest `t` and its object-space point in `f64`.
    #[inline]
    fn nearest(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> Option<(f32, DVec3)> {
        usable(ray)?;
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let (big, small) = (f64::from(self.major_radius), f64::from(self.minor_radius));
        let outer = (big + small) * (1.0 + 1e-6);
        // 1. The chord of the bounding sphere, about its midpoint.
        let len2 = d.length_squared();
        let len = len2.sqrt();
        let t_mid = -o.dot(d) / len2;
        let m = o + d * t_mid;
        let m2 = m.length_squared();
        if !(m2 < outer * outer) {
            return None;
        }
        let half = (outer * outer - m2).sqrt();
        let lo = ((f64::from(t_min) - t_mid) * len).max(-half);
        let hi = ((f64::from(t_max) - t_mid) * len).min(half);
        if !(lo < hi) {
            return None;
        }
        // 2. The depressed quartic in s, p = m + s u: (s² + k)² - 4R²((m + s u)_xz)² with
        //    m·u = 0, k = |m|² + R² - r².
        let u = d / len;
        let k = m2 + big * big - small * small;
        let four_r2 = 4.0 * big * big;
        let quartic = DepressedQuartic {
            c2: 2.0 * k - four_r2 * (u.x * u.x + u.z * u.z),
            c1: -2.0 * four_r2 * (m.x * u.x + m.z * u.z),
            c0: k * k - four_r2 * (m.x * m.x + m.z * m.z),
        };
        // 3. The first root whose t, in f32, is in range.
        let mut t_hit = 0.0f32;
        let mut iterations = 0;
        let root = quartic.first_root(lo, hi, 1e-10 * outer, &mut iterations, |s| {
            t_hit = (t_mid + s / len) as f32;
            in_range(t_hit, t_min, t_max)
        });
        cost.steps += iterations;
        root.map(|s| (t_hit, m + u * s))
    }

    #[inline]
    fn dress(&self, _: &Ray, (t, p): (f32, DVec3)) -> Option<SurfaceHit> {
        let (big, small) = (f64::from(self.major_radius), f64::from(self.minor_radius));
        let base = p.length_squared() + big * big - small * small;
        let gradient = p * (4.0 * base) - DVec3::new(p.x, 0.0, p.z) * (8.0 * big * big);
        let normal = gradient.normalize_or(DVec3::Y).as_vec3a();
        let rho = (p.x * p.x + p.z * p.z).sqrt();
        let v = wrap_turn(atan2_turns(p.y as f32, (rho - big) as f32));
        finish(
            t,
            normal,
            Vec2::new(turn_about_y(p.x as f32, p.z as f32), v),
        )
    }
}

impl Intersect for Torus {
    fn bounds(&self) -> Option<Aabb> {
        let (big, small) = (self.major_radius, self.minor_radius);
        let h = Vec3A::new(big + small, small, big + small);
        Some(padded(-h, h))
    }
    intersect_via!(nearest, dress);
}
