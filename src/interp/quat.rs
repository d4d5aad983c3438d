//! Quaternion algebra beyond glam, and the two-key quaternion interpolants.
//!
//! `log`, `exp` and `pow` of unit quaternions, the Hamilton product written as the lecture writes
//! it, hemisphere alignment of key sequences, `nlerp`, and `slerp` on the short and on the long
//! path (Shoemake 1985), all free of NaN for identical, nearly identical and opposite inputs.
//!
//! A pure quaternion `(0, v)` is represented by its vector part `v: DVec3`. For a unit
//! quaternion `q = (cos θ, sin θ n)`, `log q = θ n` with `θ ∈ [0, π]`; the rotation it describes
//! turns by `2θ`, so a rotation vector is `2 log q`.

use glam::{DQuat, DVec3, DVec4};

use super::rotation::SMALL_ANGLE;

/// The Hamilton product in the lecture's form: for `q1 = {s1; v1}`, `q2 = {s2; v2}`,
/// `q1 q2 = {s1 s2 − v1·v2; s1 v2 + s2 v1 + v1 × v2}`.
///
/// The same as glam's `q1 * q2`; written out so that a test can hold glam to the lecture.
pub fn hamilton_product(q1: DQuat, q2: DQuat) -> DQuat {
    let (s1, v1) = (q1.w, q1.xyz());
    let (s2, v2) = (q2.w, q2.xyz());
    let s = s1 * s2 - v1.dot(v2);
    let v = s1 * v2 + s2 * v1 + v1.cross(v2);
    DQuat::from_xyzw(v.x, v.y, v.z, s)
}

/// The logarithm of a unit quaternion: the pure quaternion `θ n` with `q = (cos θ, sin θ n)` and
/// `θ ∈ [0, π]`.
///
/// `exp(log(q)) = q`; `log(identity) = 0`; `log(-identity)` is `π x̂` (the axis of a quaternion
/// with no vector part is chosen as +x). Robust near both: `θ = atan2(|v|, w)`.
pub fn log(q: DQuat) -> DVec3 {
    let v = q.xyz();
    let s = v.length();
    let theta = s.atan2(q.w);
    if s == 0.0 {
        if q.w < 0.0 {
            return DVec3::new(theta, 0.0, 0.0);
        }
        return DVec3::ZERO;
    }
    // theta / s = atan(s/w) / s = (1/w) (1 − s²/(3w²) + O(s⁴)), bounded for small theta.
    let k = if theta < SMALL_ANGLE {
        (1.0 - s * s / (3.0 * q.w * q.w)) / q.w
    } else {
        theta / s
    };
    v * k
}

/// The exponential of a pure quaternion `v`: `(cos |v|, sin |v| v/|v|)`, a unit quaternion.
///
/// `exp(0) = identity`, `exp(log(q)) = q`, and `exp(v)` is the rotation by `2|v|` about `v`.
pub fn exp(v: DVec3) -> DQuat {
    let theta = v.length();
    let (s, c) = theta.sin_cos();
    let k = if theta < SMALL_ANGLE {
        1.0 - theta * theta / 6.0
    } else {
        s / theta
    };
    let w = v * k;
    DQuat::from_xyzw(w.x, w.y, w.z, c)
}

/// `q^t = exp(t log q)`: the rotation of `q` scaled to `t` times its angle, about its axis.
///
/// `pow(q, 0) = identity`, `pow(q, 1) = q`, `pow(q, ½)² = q`. The path goes through the sign of
/// `q` as given: `pow(-q, t)` is the long way round. Use [`pow_short`] for the short way.
pub fn pow(q: DQuat, t: f64) -> DQuat {
    exp(log(q) * t)
}

/// [`pow`] of `q` or `-q`, whichever has the non-negative scalar part: the short way round.
pub fn pow_short(q: DQuat, t: f64) -> DQuat {
    pow(if q.w < 0.0 { -q } else { q }, t)
}

/// `q` or `-q`, whichever is in the hemisphere of `reference` (`dot(result, reference) ≥ 0`).
///
/// On the boundary (`dot = 0`, rotations exactly 180° apart, where both signs are equally near)
/// `-q` is taken: the tie-break scipy's `Slerp` makes, so that half turns follow scipy's path.
#[inline]
pub fn align(q: DQuat, reference: DQuat) -> DQuat {
    if q.dot(reference) <= 0.0 { -q } else { q }
}

/// Flips signs along a key sequence so that consecutive keys lie in one hemisphere
/// (`dot(q[i], q[i+1]) ≥ 0`): the first key keeps its sign.
///
/// A curve through aligned keys never takes the long way round between two keys by accident.
/// The rotations are unchanged (`q` and `-q` are the same rotation).
pub fn align_hemispheres(keys: &mut [DQuat]) {
    for i in 1..keys.len() {
        keys[i] = align(keys[i], keys[i - 1]);
    }
}

/// Normalized linear interpolation on the short path: `normalize((1 − t) q0 + t q1')` with `q1'`
/// the sign of `q1` nearer `q0`.
///
/// `nlerp(q0, q1, 0) = q0`, `nlerp(q0, q1, 1) = ±q1`. It follows the same great arc as slerp
/// but not at constant speed: it is fastest in the middle (the lecture's point). Never NaN for
/// unit inputs: after alignment `|(1 − t) q0 + t q1'|² ≥ ½`.
pub fn nlerp(q0: DQuat, q1: DQuat, t: f64) -> DQuat {
    let q1 = align(q1, q0);
    let v = DVec4::from(q0) * (1.0 - t) + DVec4::from(q1) * t;
    DQuat::from_vec4(v / v.length())
}

/// Spherical linear interpolation on the short path (Shoemake 1985): the rotation that goes from
/// `q0` at `t = 0` to `q1` at `t = 1` at constant angular speed about a fixed axis, turning by at
/// most 180°. `q1` and `-q1` give the same result.
///
/// `slerp(q0, q1, 0) = q0` exactly; `slerp(q0, q1, 1) = ±q1`; identical and nearly identical
/// inputs give no NaN; the result has unit norm to about 1e-15. For `t` outside `[0, 1]` it
/// extrapolates along the same great circle.
///
/// ```
/// use glam::{DQuat, DVec3};
/// use inbetween::interp::quat::slerp;
/// use inbetween::interp::rotation::angle_between;
///
/// let a = DQuat::IDENTITY;
/// let b = DQuat::from_axis_angle(DVec3::Z, 2.0);
/// // A third of the way is a third of the angle, and -b is the same rotation as b.
/// let s = slerp(a, -b, 1.0 / 3.0);
/// assert!((angle_between(a, s) - 2.0 / 3.0).abs() < 1e-15);
/// assert_eq!(slerp(a, a, 0.5), a);
/// ```
pub fn slerp(q0: DQuat, q1: DQuat, t: f64) -> DQuat {
    slerp_unchecked(q0, align(q1, q0), t)
}

/// Spherical linear interpolation on the long path: the same axis as [`slerp`] but the other way
/// round, turning by `360° − φ` where slerp turns by `φ` (Shoemake's great circle through `q0` and
/// the sign of `q1` farther from `q0`).
///
/// `slerp_long(q0, q1, 0) = q0`, `slerp_long(q0, q1, 1) = ±q1`. When `q1 = ±q0` (slerp would not
/// move) the long path is a full turn, and its axis is not determined by the keys: it is taken as
/// `q0`'s own rotation axis, or `+x` for the identity, so the result is deterministic and never
/// NaN (glam's `slerp` of `q` and `-q` returns NaN).
pub fn slerp_long(q0: DQuat, q1: DQuat, t: f64) -> DQuat {
    let q1 = -align(q1, q0);
    let d = DVec4::from(q1) + DVec4::from(q0);
    if d.length_squared() < 1e-24 {
        // q1 = -q0: a full turn (the half great circle in S³) about a chosen body axis.
        let axis = {
            let v = q0.xyz();
            let l = v.length();
            if l > 1e-12 { v / l } else { DVec3::X }
        };
        // q0 ⊥ = q0 · (0, axis) is orthogonal to q0 in R⁴; the half circle q0 cos(πt) + q0⊥ sin(πt).
        let perp = q0 * DQuat::from_xyzw(axis.x, axis.y, axis.z, 0.0);
        let (s, c) = (std::f64::consts::PI * t).sin_cos();
        return DQuat::from_vec4(DVec4::from(q0) * c + DVec4::from(perp) * s);
    }
    slerp_wide(q0, q1, t)
}

/// Slerp along the great arc from `q0` to `q1` as signed, for any arc up to (but excluding) a
/// half circle of the 4-sphere: the angle from `2 atan2(|q0 − q1|, |q0 + q1|)`, accurate even
/// where `q1` is nearly `−q0` (the long path), at the price of an `atan2`.
fn slerp_wide(q0: DQuat, q1: DQuat, t: f64) -> DQuat {
    let a = DVec4::from(q0);
    let b = DVec4::from(q1);
    let x = (a - b).length();
    let y = (a + b).length();
    let theta = 2.0 * x.atan2(y);
    if theta < 1e-8 {
        let v = a * (1.0 - t) + b * t;
        return DQuat::from_vec4(v / v.length());
    }
    let n = x * x + y * y;
    let sin_theta = 2.0 * x * y / n;
    let cos_theta = (y * y - x * x) / n;
    let (s, c) = (t * theta).sin_cos();
    let wb = s / sin_theta;
    let wa = c - cos_theta * wb;
    DQuat::from_vec4(a * wa + b * wb)
}

/// Slerp along the great arc from `q0` to `q1` exactly as signed, with no alignment.
///
/// With `x = |q0 − q1| = 2 sin(θ/2)` the arc angle is `θ = 2 asin(x/2)`, accurate for every
/// angle up to a quarter turn of the 4-sphere (unlike `acos(dot)`, which loses half the digits
/// near 0); `sin θ` and `cos θ` follow from `x` without cancellation, and the weights
/// `sin((1 − t)θ)/sin θ`, `sin(tθ)/sin θ` from one `sin_cos`. Precondition: both unit and
/// `q1 ≠ −q0`; past a quarter circle (`dot(q0, q1) < 0`, as squad's inner slerps may be) it
/// switches to the `atan2` form, accurate up to the antipode.
#[inline]
pub fn slerp_unchecked(q0: DQuat, q1: DQuat, t: f64) -> DQuat {
    let a = DVec4::from(q0);
    let b = DVec4::from(q1);
    let x2 = (a - b).length_squared();
    if x2 < 1e-16 {
        // θ < 1e-8: the arc is a straight segment to O(θ²) ≈ 1e-16.
        let v = a * (1.0 - t) + b * t;
        return DQuat::from_vec4(v / v.length());
    }
    if x2 > 2.0 {
        // Past a quarter of the 4-sphere asin loses accuracy: take the atan2 form.
        return slerp_wide(q0, q1, t);
    }
    let x = x2.sqrt();
    let half = (0.5 * x).asin();
    let theta = 2.0 * half;
    // sin θ = 2 sin(θ/2) cos(θ/2) = x √(1 − x²/4); cos θ = 1 − x²/2.
    let sin_theta = x * (1.0 - 0.25 * x2).max(0.0).sqrt();
    let cos_theta = 1.0 - 0.5 * x2;
    let (s, c) = (t * theta).sin_cos();
    let wb = s / sin_theta;
    let wa = c - cos_theta * wb;
    DQuat::from_vec4(a * wa + b * wb)
}

/// A slerp arc prepared once for many samples: `q0 · exp(t · log(q0⁻¹ q1'))`, with `q1'` the sign
/// of `q1` nearer `q0`. Evaluating costs one `sin_cos` and one quaternion product.
///
/// `eval(0) = q0`, `eval(1) = ±q1`, unit norm everywhere, constant angular speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlerpArc {
    pub q0: DQuat,
    /// Unit axis of `q0⁻¹ q1'` (body frame), `+x` when the arc has no length.
    axis: DVec3,
    /// Half the rotation angle from `q0` to `q1`: `|log(q0⁻¹ q1')|`, in `[0, π/2]`.
    half_angle: f64,
}

impl SlerpArc {
    pub fn new(q0: DQuat, q1: DQuat) -> Self {
        let l = log(q0.conjugate() * align(q1, q0));
        let half_angle = l.length();
        let axis = if half_angle > 0.0 {
            l / half_angle
        } else {
            DVec3::X
        };
        Self {
            q0,
            axis,
            half_angle,
        }
    }

    #[inline]
    pub fn eval(&self, t: f64) -> DQuat {
        let (s, c) = (self.half_angle * t).sin_cos();
        let v = self.axis * s;
        self.q0 * DQuat::from_xyzw(v.x, v.y, v.z, c)
    }

    /// The rotation angle (radians) from `q0` to `q1`, in `[0, π]`.
    pub fn angle(&self) -> f64 {
        2.0 * self.half_angle
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interp::rotation::angle_between;
    use std::f64::consts::PI;

    fn q(axis: DVec3, angle: f64) -> DQuat {
        DQuat::from_axis_angle(axis.normalize(), angle)
    }

    #[test]
    fn hamilton_product_matches_glam_and_lecture() {
        let a = DQuat::from_xyzw(0.1, -0.7, 0.3, 0.5);
        let b = DQuat::from_xyzw(-0.4, 0.2, 0.9, -0.1);
        let h = hamilton_product(a, b);
        let g = a * b;
        assert!((DVec4::from(h) - DVec4::from(g)).length() < 1e-15);
        // The lecture: 90° about y times 90° about z is 120° about (1, 1, 1).
        let r = hamilton_product(q(DVec3::Y, PI / 2.0), q(DVec3::Z, PI / 2.0));
        assert!((DVec4::from(r) - DVec4::splat(0.5)).length() < 1e-15);
    }

    #[test]
    fn log_exp_pow_identities() {
        for &angle in &[0.0, 1e-10, 1e-5, 0.5, 3.0, PI - 1e-9, PI] {
            let q0 = q(DVec3::new(1.0, -2.0, 0.5), angle);
            let l = log(q0);
            assert!((l.length() - angle / 2.0).abs() < 1e-15);
            assert!(angle_between(exp(l), q0) < 1e-15);
            assert!((DVec4::from(exp(l)) - DVec4::from(q0)).length() < 1e-15);
            let h = pow(q0, 0.5);
            assert!(angle_between(h * h, q0) < 1e-14);
            assert_eq!(pow(q0, 0.0), DQuat::IDENTITY);
        }
        assert_eq!(log(DQuat::IDENTITY), DVec3::ZERO);
        assert!((log(-DQuat::IDENTITY) - DVec3::new(PI, 0.0, 0.0)).length() < 1e-15);
        // pow through a negative scalar part is the long way; pow_short is not.
        let neg = -q(DVec3::Z, 0.4);
        assert!((angle_between(pow(neg, 0.5), q(DVec3::Z, 0.2))) > 1.0);
        assert!(angle_between(pow_short(neg, 0.5), q(DVec3::Z, 0.2)) < 1e-15);
    }

    #[test]
    fn slerp_ends_and_constant_speed() {
        let a = q(DVec3::new(0.3, 1.0, -0.2), 0.7);
        let b = q(DVec3::new(-1.0, 0.2, 0.5), 2.9);
        assert_eq!(slerp(a, b, 0.0), a);
        assert!(angle_between(slerp(a, b, 1.0), b) < 1e-15);
        let total = angle_between(a, b);
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            let s = slerp(a, b, t);
            assert!((s.length() - 1.0).abs() < 1e-15);
            assert!((angle_between(a, s) - t * total).abs() < 1e-13);
            // The prepared arc is the same curve.
            let arc = SlerpArc::new(a, b);
            assert!(angle_between(arc.eval(t), s) < 1e-14);
        }
        // q1 and -q1 are the same rotation.
        assert!(angle_between(slerp(a, -b, 0.3), slerp(a, b, 0.3)) < 1e-15);
    }

    #[test]
    fn slerp_identical_and_nearly_identical_inputs() {
        let a = q(DVec3::new(0.3, 1.0, -0.2), 0.7);
        for d in [0.0, 1e-300, 1e-16, 1e-12, 1e-9, 1e-7] {
            let b = a * q(DVec3::X, d);
            for &t in &[0.0, 0.25, 0.5, 1.0] {
                for s in [slerp(a, b, t), slerp(a, -b, t), slerp_unchecked(a, b, t)] {
                    assert!(s.is_finite());
                    assert!((s.length() - 1.0).abs() < 1e-15);
                    assert!((angle_between(a, s) - t * d).abs() < 1e-15 + 1e-9 * d);
                }
                let arc = SlerpArc::new(a, b);
                assert!(arc.eval(t).is_finite());
            }
        }
    }

    #[test]
    fn slerp_long_goes_the_other_way_and_never_nans() {
        let a = q(DVec3::Z, 0.0);
        let b = q(DVec3::Z, PI / 2.0);
        // Long way from 0° to 90° about z: through -135° at the middle (360 - 90 = 270 turned).
        let mid = slerp_long(a, b, 0.5);
        assert!(angle_between(mid, q(DVec3::Z, -3.0 * PI / 4.0)) < 1e-14);
        assert!(angle_between(slerp_long(a, b, 1.0), b) < 1e-14);
        // q vs -q: a full turn, no NaN, unit norm, back at the start at t = 1.
        for base in [DQuat::IDENTITY, q(DVec3::new(1.0, 2.0, 3.0), 1.0)] {
            for other in [base, -base] {
                for i in 0..=8 {
                    let t = i as f64 / 8.0;
                    let s = slerp_long(base, other, t);
                    assert!(s.is_finite() && (s.length() - 1.0).abs() < 1e-15);
                    // It turns by 2πt in total.
                    let turned = angle_between(base, s);
                    let expected = if t <= 0.5 {
                        2.0 * PI * t
                    } else {
                        2.0 * PI * (1.0 - t)
                    };
                    assert!(
                        (turned - expected).abs() < 1e-12,
                        "{t}: {turned} vs {expected}"
                    );
                }
            }
        }
    }

    #[test]
    fn nlerp_is_uneven_but_on_the_same_arc() {
        let a = q(DVec3::Y, 0.0);
        let b = q(DVec3::Y, 2.5);
        let total = angle_between(a, b);
        let first = angle_between(a, nlerp(a, b, 0.1));
        let middle = angle_between(nlerp(a, b, 0.45), nlerp(a, b, 0.55));
        assert!(
            middle > first * 1.2,
            "nlerp should be fastest in the middle"
        );
        let m = nlerp(a, b, 0.5);
        assert!(angle_between(m, slerp(a, b, 0.5)) < 1e-14);
        assert!((angle_between(a, m) - total / 2.0).abs() < 1e-14);
        assert!(nlerp(a, -a, 0.5).is_finite());
    }

    #[test]
    fn align_hemispheres_makes_consecutive_dots_non_negative() {
        let mut keys = vec![
            q(DVec3::X, 0.1),
            -q(DVec3::X, 0.5),
            q(DVec3::Y, 3.0),
            -q(DVec3::Z, 2.0),
        ];
        let before = keys.clone();
        align_hemispheres(&mut keys);
        assert_eq!(keys[0], before[0]);
        for i in 1..keys.len() {
            assert!(keys[i - 1].dot(keys[i]) >= 0.0);
            assert!(angle_between(keys[i], before[i]) < 1e-15);
        }
    }
}
