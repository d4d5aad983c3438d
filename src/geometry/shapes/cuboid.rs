//! The axis-aligned box centred at the origin ([`Cuboid`]): the slab method, with a direction
//! component of zero handled explicitly.

use glam::{Vec2, Vec3, Vec3A};

use super::{ShapeError, check_size, finish, in_range, padded, usable};
use crate::geometry::intersect::{Aabb, Cost, Intersect, SurfaceHit};
use crate::geometry::ray::Ray;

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
