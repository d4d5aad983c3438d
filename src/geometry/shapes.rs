//! Analytic shapes, each intersected in its own object space: sphere, box ([`Cuboid`]), plane,
//! disk, cylinder, cone and torus.
//!
//! Conventions (DESIGN.md §3–§4): right-handed, Y up. The disk lies in the xz-plane facing +y,
//! the cylinder and the cone stand on the y axis, the torus lies in the xz-plane around y.
//!
//! What every shape here guarantees, on top of the [`Intersect`] contract:
//!
//! - `ray.dir` need not be unit length: the returned `t` is the parameter of the ray as given, so
//!   scaling `dir` by `k` scales `t` by `1/k` and leaves the hit point unchanged.
//! - Only hits with `t_min < t < t_max` (strict) count; the nearest one is returned. A ray whose
//!   origin is inside a solid gets the far surface.
//! - `normal` is unit length and faces out of the solid (for the plane and the disk, which have
//!   no inside, it is their front side, `normal` and +y), whichever side the ray comes from.
//! - A ray with a non-finite origin or direction, a direction whose squared length is not a
//!   normal `f32` (|dir| below about 1e-19 or above about 1e19), or NaN limits, misses. Nothing
//!   allocates, locks or panics.
//! - Angles about the y axis are `φ = atan2(-z, x)` in `[0, 2π)`: zero on +x and increasing
//!   right-handedly about +y (a quarter turn reaches -z). The `u` or `v` that carries an angle
//!   is `φ / 2π`, and so jumps from 1 to 0 across the half-plane z = 0, x > 0. Angles come from a
//!   polynomial `atan2` good to 1e-7 of a turn, the same bits on every platform.
//! - [`Intersect::bounds`] is the tight box grown by [`BOUNDS_PAD`] times its largest half
//!   extent, so that rounding in a transformed box never culls a grazing ray.
//! - Each call adds one to `cost.primitives`; the torus also adds its root-finder iterations to
//!   `cost.steps`. [`Intersect::occluded`] skips the normal and the uv.
//!
//! Sizes (radii, half sizes, heights) must lie in [`MIN_SIZE`]`..=`[`MAX_SIZE`]: outside that the
//! `f32` squares and the torus quartic lose their precision.

use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, FRAC_PI_4, PI};

use glam::{DVec3, Vec2, Vec3, Vec3A};
use thiserror::Error;

use super::shape::{Aabb, Cost, Intersect, Ray, SurfaceHit};

/// The smallest size (radius, half size, height) a shape accepts.
pub const MIN_SIZE: f32 = 1e-6;
/// The largest size (radius, half size, height) a shape accepts.
pub const MAX_SIZE: f32 = 1e6;
/// Bounds are padded by this fraction of their largest half extent.
pub const BOUNDS_PAD: f32 = 1e-5;

const INV_TAU: f32 = 0.5 * FRAC_1_PI;

/// Why a shape could not be made.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum ShapeError {
    #[error("{shape}: {param} must be finite, got {value}")]
    NonFinite {
        shape: &'static str,
        param: &'static str,
        value: f32,
    },
    #[error("{shape}: {param} must be positive, got {value}")]
    NotPositive {
        shape: &'static str,
        param: &'static str,
        value: f32,
    },
    #[error("{shape}: {param} = {value} is outside the supported range {MIN_SIZE} to {MAX_SIZE}")]
    OutOfRange {
        shape: &'static str,
        param: &'static str,
        value: f32,
    },
    #[error("plane: the normal {normal} must be finite and non-zero")]
    BadNormal { normal: Vec3 },
    #[error(
        "torus: the minor radius {minor} must be smaller than the major radius {major} \
         (horn and spindle tori are not supported)"
    )]
    SelfIntersecting { major: f32, minor: f32 },
}

fn check_size(shape: &'static str, param: &'static str, value: f32) -> Result<f32, ShapeError> {
    if !value.is_finite() {
        Err(ShapeError::NonFinite {
            shape,
            param,
            value,
        })
    } else if !(value > 0.0) {
        Err(ShapeError::NotPositive {
            shape,
            param,
            value,
        })
    } else if !(MIN_SIZE..=MAX_SIZE).contains(&value) {
        Err(ShapeError::OutOfRange {
            shape,
            param,
            value,
        })
    } else {
        Ok(value)
    }
}

/// `|dir|²` when the ray can be traced at all (see the module contract), else `None`.
#[inline]
fn usable(ray: &Ray) -> Option<f32> {
    let a = ray.dir.length_squared();
    (ray.origin.is_finite() && a.is_normal()).then_some(a)
}

#[inline]
fn in_range(t: f32, t_min: f32, t_max: f32) -> bool {
    t > t_min && t < t_max
}

/// `atan2(y, x) / 2π`, in `[-0.5, 0.5]`, to within 1e-7 (of a turn) for finite inputs, and 0
/// for `(0, 0)`. Reduced to `[0, tan(π/8)]` by the octant symmetries and `(a - 1) / (a + 1)`, then
/// the minimax polynomial of Cephes' `atanf` (S. Moshier). Plain IEEE arithmetic, so the uv are
/// bit-identical on every platform (no libm), and free of branches: 11 ns against 41 ns for
/// `f32::atan2` on random inputs (a micro-benchmark on the development machine).
#[inline]
fn atan2_turns(y: f32, x: f32) -> f32 {
    let (ax, ay) = (x.abs(), y.abs());
    let a = ax.min(ay) / ax.max(ay).max(f32::MIN_POSITIVE); // in [0, 1], 0 for (0, 0)
    // Above tan(π/8), atan(a) = π/4 + atan((a - 1) / (a + 1)): written with k = 0 or 1, so
    // that the compiler does not branch around the division.
    let k = f32::from(u8::from(a > 0.414_213_57));
    let b = (a - k) / (1.0 + k * a);
    let z = b * b;
    let p =
        (((8.053_744_5e-2 * z - 1.387_768_6e-1) * z + 1.997_771_1e-1) * z - 3.333_295e-1) * z * b
            + b;
    let mut r = p + k * FRAC_PI_4;
    r = if ay > ax { FRAC_PI_2 - r } else { r };
    r = if x < 0.0 { PI - r } else { r };
    r.copysign(y) * INV_TAU
}

/// A signed fraction of a turn moved into `[0, 1]`.
#[inline]
fn wrap_turn(a: f32) -> f32 {
    if a < 0.0 { (a + 1.0).min(1.0) } else { a }
}

/// `φ / 2π` in `[0, 1]` for the angle about +y of the direction `(x, ·, z)` (module docs).
#[inline]
fn turn_about_y(x: f32, z: f32) -> f32 {
    wrap_turn(atan2_turns(-z, x))
}

/// Polar coordinates in the xz-plane: `(r / radius, φ / 2π)`, both clamped to `[0, 1]`.
#[inline]
fn polar_uv(x: f32, z: f32, radius: f32) -> Vec2 {
    Vec2::new(
        ((x * x + z * z).sqrt() / radius).min(1.0),
        turn_about_y(x, z),
    )
}

#[inline]
fn finish(t: f32, normal: Vec3A, uv: Vec2) -> Option<SurfaceHit> {
    (normal.is_finite() && uv.is_finite()).then_some(SurfaceHit { t, normal, uv })
}

fn padded(min: Vec3A, max: Vec3A) -> Aabb {
    let pad = Vec3A::splat(0.5 * (max - min).max_element() * BOUNDS_PAD);
    Aabb::new(min - pad, max + pad)
}

/// The usual shape of a shape's `intersect`: count it, find the nearest `t` and what was hit,
/// then dress it as a [`SurfaceHit`].
macro_rules! intersect_via {
    ($nearest:ident, $dress:ident) => {
        fn intersect(
            &self,
            ray: &Ray,
            t_min: f32,
            t_max: f32,
            cost: &mut Cost,
        ) -> Option<SurfaceHit> {
            cost.primitives += 1;
            let found = self.$nearest(ray, t_min, t_max, cost)?;
            self.$dress(ray, found)
        }

        fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> bool {
            cost.primitives += 1;
            self.$nearest(ray, t_min, t_max, cost).is_some()
        }
    };
}

// ------------------------------------------------------------------------------------------------
// Sphere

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

// ------------------------------------------------------------------------------------------------
// Cuboid

/// An axis-aligned box centred at the origin, `|x| ≤ half_size.x` and so on.
///
/// Intersection: the slab method (Kay and Kajiya 1986) in the form of Williams, Barrus, Morley
/// and Shirley, "An Efficient and Robust Ray–Box Intersection Algorithm" (JGT, 2005): per axis,
/// the entry and exit parameters picked by the sign of `1 / dir`; a direction component of zero
/// is handled explicitly (inside that slab, or a miss), so no `0 · ∞` NaN arises.
///
/// Normal: ±the axis of the face hit. uv: on the face normal to axis `k`, the coordinates along
/// axes `(k+1) % 3` and `(k+2) % 3`, each mapped from `[-h, h]` to `[0, 1]`: `(y, z)` on the x
/// faces, `(z, x)` on the y faces, `(x, y)` on the z faces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cuboid {
    pub half_size: Vec3,
}

impl Cuboid {
    pub fn new(half_size: Vec3) -> Result<Self, ShapeError> {
        check_size("box", "half_size.x", half_size.x)?;
        check_size("box", "half_size.y", half_size.y)?;
        check_size("box", "half_size.z", half_size.z)?;
        Ok(Self { half_size })
    }

    /// The nearest `t`, the axis of its face and the sign of its outward normal.
    #[inline]
    fn nearest(
        &self,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        _: &mut Cost,
    ) -> Option<(f32, usize, f32)> {
        usable(ray)?;
        let (mut t_in, mut t_out) = (f32::NEG_INFINITY, f32::INFINITY);
        let (mut axis_in, mut axis_out) = (0, 0);
        for i in 0..3 {
            let (o, d, h) = (ray.origin[i], ray.dir[i], self.half_size[i]);
            if d == 0.0 {
                if o.abs() > h {
                    return None;
                }
                continue;
            }
            let inv = 1.0 / d;
            let (near, far) = if inv >= 0.0 {
                ((-h - o) * inv, (h - o) * inv)
            } else {
                ((h - o) * inv, (-h - o) * inv)
            };
            if near > t_in {
                t_in = near;
                axis_in = i;
            }
            if far < t_out {
                t_out = far;
                axis_out = i;
            }
        }
        if !(t_in <= t_out) {
            return None;
        }
        if in_range(t_in, t_min, t_max) {
            Some((t_in, axis_in, -ray.dir[axis_in].signum()))
        } else if in_range(t_out, t_min, t_max) {
            Some((t_out, axis_out, ray.dir[axis_out].signum()))
        } else {
            None
        }
    }

    #[inline]
    fn dress(&self, ray: &Ray, (t, k, sign): (f32, usize, f32)) -> Option<SurfaceHit> {
        let p = ray.at(t);
        let mut normal = Vec3A::ZERO;
        normal[k] = sign;
        let h = self.half_size;
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let face = |a: usize| (0.5 + 0.5 * p[a] / h[a]).clamp(0.0, 1.0);
        finish(t, normal, Vec2::new(face(i), face(j)))
    }
}

impl Intersect for Cuboid {
    fn bounds(&self) -> Option<Aabb> {
        let h = Vec3A::from(self.half_size);
        Some(padded(-h, h))
    }
    intersect_via!(nearest, dress);
}

// ------------------------------------------------------------------------------------------------
// Plane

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

// ------------------------------------------------------------------------------------------------
// Cylinder

/// Which part of a capped cylinder or cone was hit.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Part {
    Side,
    /// A cap, with the y component (±1) of its outward normal.
    Cap(f32),
}

/// A closed cylinder about the y axis: `x² + z² ≤ radius²`, `|y| ≤ half_height`, both caps.
///
/// Intersection: the solid is the intersection of an infinite cylinder and a slab, so the ray's
/// parameter interval inside it is the intersection of the two intervals (side: a quadratic in
/// the Haines et al. 2019 form, see [`Sphere`]; slab: two planes). The entry is returned, or the
/// exit when the entry is not in `(t_min, t_max)`; the rims between side and caps leave no crack.
///
/// Normal: radial `(x, 0, z) / r` on the side, ±y on the caps. uv: on the side `(φ / 2π, (y + h)
/// / 2h)`; on each cap polar, `(r / radius, φ / 2π)`.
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

// ------------------------------------------------------------------------------------------------
// Cone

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

// ------------------------------------------------------------------------------------------------
// Torus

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

#[cfg(test)]
#[path = "shapes_tests.rs"]
mod tests;
