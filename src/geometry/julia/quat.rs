//! The f32 quaternion arithmetic of the Julia iteration, written out by hand on a plain 4-vector
//! `(r, i, j, k)` (real part first): the Hamilton product, the square, and the symmetric product
//! `z δ + δ z` that pushes a tangent vector through `z ↦ z² + c`. Also the slice of R⁴ that maps
//! object space into the quaternions.
//!
//! glam's `Quat` stores `(x, y, z, w)` with `w` the real part; [`Q4::from_glam`] is the one place
//! where that order is converted.

use glam::{Quat, Vec3A};
use wide::f32x8;

/// A quaternion `r + i·i + j·j + k·k` in f32.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Q4 {
    pub r: f32,
    pub i: f32,
    pub j: f32,
    pub k: f32,
}

impl Q4 {
    pub const ONE: Q4 = Q4::new(1.0, 0.0, 0.0, 0.0);
    pub const I: Q4 = Q4::new(0.0, 1.0, 0.0, 0.0);
    pub const J: Q4 = Q4::new(0.0, 0.0, 1.0, 0.0);
    pub const K: Q4 = Q4::new(0.0, 0.0, 0.0, 1.0);

    #[inline(always)]
    pub const fn new(r: f32, i: f32, j: f32, k: f32) -> Self {
        Self { r, i, j, k }
    }

    /// From `[real, i, j, k]`.
    #[inline]
    pub const fn from_wxyz(q: [f32; 4]) -> Self {
        Self::new(q[0], q[1], q[2], q[3])
    }

    /// From glam's `Quat`, whose `w` is the real part.
    #[inline]
    pub fn from_glam(q: Quat) -> Self {
        Self::new(q.w, q.x, q.y, q.z)
    }

    #[inline(always)]
    pub fn add(self, o: Q4) -> Q4 {
        Q4::new(self.r + o.r, self.i + o.i, self.j + o.j, self.k + o.k)
    }

    #[inline(always)]
    pub fn scale(self, s: f32) -> Q4 {
        Q4::new(self.r * s, self.i * s, self.j * s, self.k * s)
    }

    /// The Euclidean inner product of R⁴.
    #[inline(always)]
    pub fn dot(self, o: Q4) -> f32 {
        self.r * o.r + self.i * o.i + self.j * o.j + self.k * o.k
    }

    /// `|q|²`.
    #[inline(always)]
    pub fn norm2(self) -> f32 {
        self.dot(self)
    }

    /// The Hamilton product `self · o`.
    #[inline]
    pub fn mul(self, o: Q4) -> Q4 {
        let (a, b) = (self, o);
        Q4::new(
            a.r * b.r - a.i * b.i - a.j * b.j - a.k * b.k,
            a.r * b.i + a.i * b.r + a.j * b.k - a.k * b.j,
            a.r * b.j - a.i * b.k + a.j * b.r + a.k * b.i,
            a.r * b.k + a.i * b.j - a.j * b.i + a.k * b.r,
        )
    }

    /// `q²` for `q = (r, v)`: `(r² − |v|², 2 r v)` (the cross product `v × v` vanishes).
    #[inline(always)]
    pub fn square(self) -> Q4 {
        let r2 = 2.0 * self.r;
        Q4::new(
            self.r * self.r - self.i * self.i - self.j * self.j - self.k * self.k,
            r2 * self.i,
            r2 * self.j,
            r2 * self.k,
        )
    }

    /// The derivative of `z ↦ z²` at `self` in the direction `d`: `z d + d z`, which for
    /// `z = (r, v)`, `d = (a, u)` is `2 (r a − v·u, r u + a v)` (the cross products cancel).
    #[inline(always)]
    pub fn square_derivative(self, d: Q4) -> Q4 {
        let (r, a) = (2.0 * self.r, 2.0 * d.r);
        Q4::new(
            r * d.r - 2.0 * (self.i * d.i + self.j * d.j + self.k * d.k),
            r * d.i + a * self.i,
            r * d.j + a * self.j,
            r * d.k + a * self.k,
        )
    }
}

/// Eight quaternions, one per lane of a packet, component by component.
#[derive(Debug, Clone, Copy)]
pub(super) struct Q8 {
    pub r: f32x8,
    pub i: f32x8,
    pub j: f32x8,
    pub k: f32x8,
}

impl Q8 {
    /// From eight quaternions, lane `l` from `q[l]`.
    #[inline(always)]
    pub fn gather(q: &[Q4; 8]) -> Q8 {
        Q8 {
            r: f32x8::from(q.map(|q| q.r)),
            i: f32x8::from(q.map(|q| q.i)),
            j: f32x8::from(q.map(|q| q.j)),
            k: f32x8::from(q.map(|q| q.k)),
        }
    }

    /// Sets lane `l` to `q`.
    #[inline(always)]
    pub fn set(&mut self, l: usize, q: Q4) {
        self.r.as_mut_array()[l] = q.r;
        self.i.as_mut_array()[l] = q.i;
        self.j.as_mut_array()[l] = q.j;
        self.k.as_mut_array()[l] = q.k;
    }
}

/// The affine map from object space into R⁴, `p ↦ left · (x + y i + z j + w0 k) · right`,
/// precomputed as an origin and the images of the three object axes. With unit `left` and
/// `right` the map `q ↦ left q right` is a rotation of R⁴, so the axes are orthonormal and the
/// map is an isometry onto its 3-plane, which lies at distance `|w0|` from the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SliceMap {
    pub origin: Q4,
    pub axes: [Q4; 3],
}

impl SliceMap {
    /// From unit quaternions `left` and `right` (not checked here).
    pub fn new(w0: f32, left: Q4, right: Q4) -> Self {
        let image = |q: Q4| left.mul(q).mul(right);
        Self {
            origin: image(Q4::K.scale(w0)),
            axes: [image(Q4::ONE), image(Q4::I), image(Q4::J)],
        }
    }

    #[inline(always)]
    pub fn map(&self, p: Vec3A) -> Q4 {
        let [ax, ay, az] = self.axes;
        self.origin
            .add(ax.scale(p.x))
            .add(ay.scale(p.y))
            .add(az.scale(p.z))
    }
}
