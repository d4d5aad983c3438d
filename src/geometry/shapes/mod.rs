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
//!
//! [`Intersect`]: super::intersect::Intersect
//! [`Intersect::bounds`]: super::intersect::Intersect::bounds
//! [`Intersect::occluded`]: super::intersect::Intersect::occluded

use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, FRAC_PI_4, PI};

use glam::{Vec2, Vec3, Vec3A};
use thiserror::Error;

use super::intersect::{Aabb, SurfaceHit};

use super::ray::Ray;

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
    #[error("{shape}: {param} = {value} is outside the supported range {min} to {max}")]
    NotInRange {
        shape: &'static str,
        param: &'static str,
        value: f32,
        min: f32,
        max: f32,
    },
    #[error("{shape}: {param} must be a unit quaternion, got length {length}")]
    NotUnit {
        shape: &'static str,
        param: &'static str,
        length: f32,
    },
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
pub(crate) fn atan2_turns(y: f32, x: f32) -> f32 {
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
pub(crate) fn turn_about_y(x: f32, z: f32) -> f32 {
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

/// Which part of a capped cylinder or cone was hit.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Part {
    Side,
    /// A cap, with the y component (±1) of its outward normal.
    Cap(f32),
}

// The shapes, one per file (the plane and the disk together). They come after
// `intersect_via!`, which is in scope only below its definition.

mod cone;
mod cuboid;
mod cylinder;
mod plane;
mod sphere;
mod torus;

pub use cone::Cone;
pub use cuboid::Cuboid;
pub use cylinder::Cylinder;
pub use plane::{Disk, Plane};
pub use sphere::Sphere;
pub(crate) use sphere::{nearest_on_sphere, sphere_uv};
pub use torus::Torus;

#[cfg(test)]
mod tests;
