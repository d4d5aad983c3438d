//! Springs between two particles: the force of a linear spring with Rayleigh damping along its
//! axis, and its Jacobian blocks for the implicit step (Baraff & Witkin 1998, §4: the force
//! derivatives of a condition `C = |x_b − x_a| − L` with energy `½ k C²`).
//!
//! With `d = x_b − x_a`, `l = |d|`, `u = d / l`, the force on `a` is
//! `f_a = k (l − L) u + c ((v_b − v_a)·u) u` (`c = damping · k`), and `f_b = −f_a`. Its
//! position derivative is `∂f_a/∂x_a = −K` with `K = k (u uᵀ + (1 − L/l) (I − u uᵀ))`; the
//! transverse term is negative for a compressed spring, which makes the system indefinite, so
//! it is clamped at zero (Choi & Ko, "Stable but Responsive Cloth", SIGGRAPH 2002): `K` stays
//! positive semi-definite and the conjugate gradient converges. The velocity derivative is
//! `∂f_a/∂v_a = −C` with `C = c u uᵀ` (the damping's own dependence on `x` is dropped, as
//! Baraff and Witkin do).

use glam::{DMat3, DVec3};

/// What a spring holds (they differ only in stiffness and rest length).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpringKind {
    /// Between neighbours of a row or column (or of a rope).
    Stretch,
    /// Along a cell's diagonals.
    Shear,
    /// Between every second particle of a row or column.
    Bend,
}

/// A linear spring between particles `a` and `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spring {
    pub a: u32,
    pub b: u32,
    /// Rest length, m, positive.
    pub rest: f64,
    /// Stiffness, N/m, positive.
    pub k: f64,
    pub kind: SpringKind,
}

/// A spring's force on `a` (minus that on `b`) and its Jacobian blocks `K` (of the positions)
/// and `C` (of the velocities), both symmetric positive semi-definite, as the module states.
/// A spring of zero length exerts nothing.
#[inline]
pub fn evaluate(
    s: &Spring,
    xa: DVec3,
    xb: DVec3,
    va: DVec3,
    vb: DVec3,
    damping: f64,
) -> (DVec3, DMat3, DMat3) {
    let d = xb - xa;
    let l = d.length();
    if !(l > 0.0) {
        return (DVec3::ZERO, DMat3::ZERO, DMat3::ZERO);
    }
    let u = d / l;
    let c = damping * s.k;
    let force = s.k * (l - s.rest) * u + c * (vb - va).dot(u) * u;
    let uu = outer(u);
    let transverse = (1.0 - s.rest / l).max(0.0);
    let k = s.k * (uu + transverse * (DMat3::IDENTITY - uu));
    (force, k, c * uu)
}

/// `u uᵀ`.
#[inline]
pub fn outer(u: DVec3) -> DMat3 {
    DMat3::from_cols(u * u.x, u * u.y, u * u.z)
}
