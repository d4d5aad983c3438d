//! Rotation representations and the conversions between them: rotation matrix, axis-angle,
//! rotation vector and unit quaternion; matrix validity (`is_rotation`) and the nearest rotation
//! to any 3x3 matrix; and the lecture's deliberately flawed entry-wise [`matrix_lerp`].
//!
//! Conventions (ARCHITECTURE.md): active rotations acting on column vectors (`v' = M v`),
//! Hamilton quaternions (`v' = q v q⁻¹`), `q` and `-q` are the same rotation. Quaternions here
//! are glam's [`DQuat`]; a quaternion argument is expected to be unit length unless a function
//! says otherwise.

use glam::{DMat3, DQuat, DVec3};
use thiserror::Error;

/// Below this angle (radians) the trigonometric ratios of the exponential and logarithm maps are
/// replaced by their Taylor series, which are exact to f64 precision there.
pub(crate) const SMALL_ANGLE: f64 = 1e-4;

/// The default tolerance of [`is_rotation`]: the largest entry of `M Mᵀ - I`, and `|det M - 1|`.
pub const ROTATION_TOLERANCE: f64 = 1e-6;

/// Why a value could not be turned into a rotation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RotationError {
    #[error("the rotation axis has zero length")]
    ZeroAxis,
    #[error("the value is not finite")]
    NonFinite,
    #[error("the quaternion has zero length")]
    ZeroQuaternion,
    #[error(
        "the matrix is not a rotation: |M Mᵀ - I| = {orthogonality_error:.3e}, det = {determinant:.6}"
    )]
    NotARotation {
        orthogonality_error: f64,
        determinant: f64,
    },
}

/// The rotation by `angle` radians about `axis` (any non-zero length; it is normalized).
///
/// Counter-clockwise when looking down the axis towards the origin (right-hand rule).
pub fn quat_from_axis_angle(axis: DVec3, angle: f64) -> Result<DQuat, RotationError> {
    if !axis.is_finite() || !angle.is_finite() {
        return Err(RotationError::NonFinite);
    }
    let len = axis.length();
    if len == 0.0 || !len.is_finite() {
        return Err(RotationError::ZeroAxis);
    }
    Ok(DQuat::from_axis_angle(axis / len, angle))
}

/// The unit axis and the angle in `[0, π]` of a unit quaternion.
///
/// For the identity (angle 0) the axis is `+x` by convention. Robust near 0 and π: the angle is
/// `2 atan2(|v|, |w|)`, never `2 acos(w)`.
pub fn axis_angle_from_quat(q: DQuat) -> (DVec3, f64) {
    let q = if q.w < 0.0 { -q } else { q };
    let v = DVec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s == 0.0 {
        return (DVec3::X, 0.0);
    }
    (v / s, 2.0 * s.atan2(q.w))
}

/// The rotation vector (axis times angle, angle in `[0, π]`) of a unit quaternion.
///
/// The inverse of [`quat_from_rotvec`] up to the sign of the quaternion. Exact near the identity
/// (no division by a vanishing sine).
pub fn rotvec_from_quat(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = DVec3::new(q.x, q.y, q.z);
    let s = v.length();
    let angle = 2.0 * s.atan2(q.w);
    // v = sin(angle/2) axis, so rotvec = v * angle / sin(angle/2).
    let scale = if angle < SMALL_ANGLE {
        // angle / s = 2 atan(s/w) / s = (2/w) (1 − s²/(3w²) + O(s⁴)).
        2.0 / q.w * (1.0 - s * s / (3.0 * q.w * q.w))
    } else {
        angle / s
    };
    v * scale
}

/// The rotation about `rotvec`'s direction by `|rotvec|` radians (the exponential map of SO(3)).
///
/// `quat_from_rotvec(0) = identity`; no division by zero for small vectors.
pub fn quat_from_rotvec(rotvec: DVec3) -> DQuat {
    let angle = rotvec.length();
    let half = 0.5 * angle;
    // sin(half) / angle, by its series below SMALL_ANGLE.
    let k = if angle < SMALL_ANGLE {
        0.5 - angle * angle / 48.0
    } else {
        half.sin() / angle
    };
    let v = rotvec * k;
    DQuat::from_xyzw(v.x, v.y, v.z, half.cos())
}

/// The unit quaternion of a rotation matrix, robust for every rotation, 180° turns included.
///
/// Shepperd's (1978) method as scipy uses it: of the four squared-component estimates
/// (`1 + trace` and the three `1 - trace + 2 m_ii`) the largest is taken as the pivot, so the
/// division is never by a small number. The result is normalized; its sign is not canonical
/// (`q` and `-q` are the same rotation). For a matrix that is only nearly orthonormal the result
/// is close to the nearest rotation; use [`nearest_rotation`] first for anything worse.
pub fn quat_from_mat(m: &DMat3) -> DQuat {
    // e[r][c] = m[row r][column c]; glam stores columns.
    let e = |r: usize, c: usize| m.col(c)[r];
    let trace = e(0, 0) + e(1, 1) + e(2, 2);
    let decision = [e(0, 0), e(1, 1), e(2, 2), trace];
    let mut choice = 0;
    for (k, &d) in decision.iter().enumerate() {
        if d > decision[choice] {
            choice = k;
        }
    }
    let mut q = [0.0f64; 4]; // x, y, z, w
    if choice == 3 {
        q[0] = e(2, 1) - e(1, 2);
        q[1] = e(0, 2) - e(2, 0);
        q[2] = e(1, 0) - e(0, 1);
        q[3] = 1.0 + trace;
    } else {
        let i = choice;
        let j = (i + 1) % 3;
        let k = (j + 1) % 3;
        q[i] = 1.0 - trace + 2.0 * e(i, i);
        q[j] = e(j, i) + e(i, j);
        q[k] = e(k, i) + e(i, k);
        q[3] = e(k, j) - e(j, k);
    }
    // Divide by the length (as scipy does) rather than multiply by its reciprocal: the results
    // then agree with scipy's to the last bit.
    let q = DQuat::from_array(q);
    q / q.length()
}

/// The rotation matrix of a unit quaternion.
pub fn mat_from_quat(q: DQuat) -> DMat3 {
    DMat3::from_quat(q)
}

/// A matrix from its rows (files and the reference data write matrices row by row).
pub fn mat_from_rows(rows: [[f64; 3]; 3]) -> DMat3 {
    DMat3::from_cols_array_2d(&rows).transpose()
}

/// The rows of a matrix.
pub fn mat_to_rows(m: &DMat3) -> [[f64; 3]; 3] {
    m.transpose().to_cols_array_2d()
}

/// How far a matrix is from a rotation: the largest entry of `|M Mᵀ - I|`, and its determinant.
pub fn rotation_defect(m: &DMat3) -> (f64, f64) {
    let g = *m * m.transpose() - DMat3::IDENTITY;
    let err = g
        .to_cols_array()
        .iter()
        .fold(0.0f64, |acc, x| acc.max(x.abs()));
    (err, m.determinant())
}

/// Whether `m` is a rotation within `tol`: orthonormal (every entry of `M Mᵀ - I` at most `tol`
/// in magnitude) and with determinant within `tol` of `+1` (a reflection is not a rotation).
/// A non-finite matrix is never a rotation.
pub fn is_rotation(m: &DMat3, tol: f64) -> bool {
    if !m.is_finite() {
        return false;
    }
    let (err, det) = rotation_defect(m);
    err <= tol && (det - 1.0).abs() <= tol
}

/// `m` as a rotation quaternion if [`is_rotation`] holds with the default tolerance.
pub fn quat_from_rotation_matrix(m: &DMat3) -> Result<DQuat, RotationError> {
    if !m.is_finite() {
        return Err(RotationError::NonFinite);
    }
    if !is_rotation(m, ROTATION_TOLERANCE) {
        let (orthogonality_error, determinant) = rotation_defect(m);
        return Err(RotationError::NotARotation {
            orthogonality_error,
            determinant,
        });
    }
    Ok(quat_from_mat(m))
}

/// The rotation nearest to `m` in the Frobenius norm: `argmax_{R ∈ SO(3)} trace(Rᵀ M)`.
///
/// For `det M > 0` this is the orthogonal factor of the polar decomposition `M = R S` (Higham
/// 1986). It is found as Horn's (1987) / Bar-Itzhack's (2000) quaternion: the eigenvector of the
/// largest eigenvalue of a symmetric 4x4 matrix built from `M`, by cyclic Jacobi rotations. That
/// route also answers for singular matrices and for reflections (`det M ≤ 0`), where the
/// polar factor is not a rotation. Returns `None` only for a non-finite matrix.
pub fn nearest_rotation(m: &DMat3) -> Option<DQuat> {
    if !m.is_finite() {
        return None;
    }
    let e = |r: usize, c: usize| m.col(c)[r];
    // Maximizing trace(Rᵀ M) over unit q is maximizing qᵀ K q with K below (Bar-Itzhack 2000,
    // with the transposition that makes R act on column vectors), ordered (w, x, y, z).
    let (m00, m01, m02) = (e(0, 0), e(0, 1), e(0, 2));
    let (m10, m11, m12) = (e(1, 0), e(1, 1), e(1, 2));
    let (m20, m21, m22) = (e(2, 0), e(2, 1), e(2, 2));
    let mut k = [
        [m00 + m11 + m22, m21 - m12, m02 - m20, m10 - m01],
        [m21 - m12, m00 - m11 - m22, m01 + m10, m02 + m20],
        [m02 - m20, m01 + m10, m11 - m00 - m22, m12 + m21],
        [m10 - m01, m02 + m20, m12 + m21, m22 - m00 - m11],
    ];
    let mut v = [[0.0f64; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    jacobi_eigen_4(&mut k, &mut v);
    let mut best = 0;
    for i in 1..4 {
        if k[i][i] > k[best][best] {
            best = i;
        }
    }
    let q = DQuat::from_xyzw(v[1][best], v[2][best], v[3][best], v[0][best]);
    let len = q.length();
    if !(len > 0.0) {
        return Some(DQuat::IDENTITY);
    }
    Some(q / len)
}

/// Cyclic Jacobi eigenvalue iteration for a symmetric 4x4 matrix: on return `a` is diagonal (the
/// eigenvalues) and the columns of `v` are the eigenvectors.
fn jacobi_eigen_4(a: &mut [[f64; 4]; 4], v: &mut [[f64; 4]; 4]) {
    for _sweep in 0..50 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for (i, row) in a.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                if i == j {
                    diag += x * x;
                } else {
                    off += x * x;
                }
            }
        }
        if off <= 1e-30 * diag.max(f64::MIN_POSITIVE) {
            return;
        }
        for p in 0..3 {
            for q in (p + 1)..4 {
                let apq = a[p][q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                for k in 0..4 {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
}

/// The lecture's flawed interpolant: entry-wise `(1 - t) A + t B` of two matrices.
///
/// `matrix_lerp(A, B, 0) = A`, `matrix_lerp(A, B, 1) = B`; in between the result is in general
/// *not* a rotation even when A and B are: `matrix_lerp(I, Rx(90°), ½)` has `M Mᵀ = diag(1, ½, ½)`
/// and `det M = ½`, it shrinks and shears. Kept on purpose, so that scenes can show it.
pub fn matrix_lerp(a: &DMat3, b: &DMat3, t: f64) -> DMat3 {
    *a * (1.0 - t) + *b * t
}

/// The angle in `[0, π]` of the rotation that takes `a` to `b`, with `q` and `-q` the same
/// rotation (so `angle_between(q, -q) = 0`). Robust for nearly equal and nearly opposite inputs.
pub fn angle_between(a: DQuat, b: DQuat) -> f64 {
    let r = a.conjugate() * b;
    let v = DVec3::new(r.x, r.y, r.z).length();
    2.0 * v.atan2(r.w.abs())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn close_q(a: DQuat, b: DQuat, tol: f64) -> bool {
        angle_between(a, b) <= tol
    }

    #[test]
    fn axis_angle_round_trip_and_zero_axis() {
        let q = quat_from_axis_angle(DVec3::new(1.0, 1.0, 1.0), 2.0 * PI / 3.0).unwrap();
        let (axis, angle) = axis_angle_from_quat(q);
        assert!((angle - 2.0 * PI / 3.0).abs() < 1e-15);
        assert!((axis - DVec3::ONE.normalize()).length() < 1e-15);
        assert_eq!(
            quat_from_axis_angle(DVec3::ZERO, 1.0),
            Err(RotationError::ZeroAxis)
        );
        assert_eq!(
            quat_from_axis_angle(DVec3::X, f64::NAN),
            Err(RotationError::NonFinite)
        );
    }

    #[test]
    fn rotvec_round_trip_small_and_large() {
        for &angle in &[0.0, 1e-12, 1e-6, 9.9e-5, 1e-4, 0.3, 2.0, PI - 1e-9, PI] {
            let v = DVec3::new(0.3, -0.5, 0.8).normalize() * angle;
            let q = quat_from_rotvec(v);
            assert!((q.length() - 1.0).abs() < 1e-15);
            let back = rotvec_from_quat(q);
            assert!(
                (back - v).length() <= 1e-15 * (1.0 + angle),
                "{angle}: {back} vs {v}"
            );
        }
    }

    #[test]
    fn mat_to_quat_robust_at_180_degrees() {
        for axis in [
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            DVec3::new(1.0, 1.0, 0.0).normalize(),
            DVec3::new(-1.0, 2.0, 3.0).normalize(),
        ] {
            for &angle in &[PI, PI - 1e-10, 0.0, 1e-10, FRAC_PI_2] {
                let q = DQuat::from_axis_angle(axis, angle);
                let m = DMat3::from_quat(q);
                let back = quat_from_mat(&m);
                assert!(close_q(q, back, 1e-14), "{axis} {angle}");
                assert!((back.length() - 1.0).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn is_rotation_rejects_shear_scale_and_reflection() {
        let r = DMat3::from_quat(DQuat::from_axis_angle(
            DVec3::new(1.0, 2.0, 3.0).normalize(),
            1.0,
        ));
        assert!(is_rotation(&r, 1e-12));
        assert!(!is_rotation(&(r * 1.01), 1e-6));
        assert!(!is_rotation(
            &DMat3::from_diagonal(DVec3::new(1.0, 1.0, -1.0)),
            1e-6
        ));
        let mut shear = DMat3::IDENTITY;
        shear.y_axis.x = 0.1;
        assert!(!is_rotation(&shear, 1e-6));
        assert!(!is_rotation(
            &DMat3::from_diagonal(DVec3::splat(f64::NAN)),
            1e-6
        ));
        assert!(matches!(
            quat_from_rotation_matrix(&(r * 2.0)),
            Err(RotationError::NotARotation { .. })
        ));
    }

    #[test]
    fn nearest_rotation_recovers_rotation_from_polar_product() {
        let r = DQuat::from_axis_angle(DVec3::new(0.2, -1.0, 0.4).normalize(), 2.5);
        // M = R S with S symmetric positive definite: the polar factor is R.
        let s = DMat3::from_cols(
            DVec3::new(2.0, 0.3, 0.1),
            DVec3::new(0.3, 1.5, -0.2),
            DVec3::new(0.1, -0.2, 0.7),
        );
        let m = DMat3::from_quat(r) * s;
        let q = nearest_rotation(&m).unwrap();
        assert!(close_q(q, r, 1e-12), "{q} vs {r}");
        // An exact rotation is its own nearest rotation, the 180° turn included.
        let half_turn = DQuat::from_axis_angle(DVec3::Y, PI);
        assert!(close_q(
            nearest_rotation(&DMat3::from_quat(half_turn)).unwrap(),
            half_turn,
            1e-14
        ));
        // Singular and reflected inputs still give a unit rotation.
        for m in [
            DMat3::ZERO,
            DMat3::from_diagonal(DVec3::new(1.0, 1.0, -1.0)),
        ] {
            let q = nearest_rotation(&m).unwrap();
            assert!((q.length() - 1.0).abs() < 1e-12);
        }
        assert!(nearest_rotation(&DMat3::from_diagonal(DVec3::splat(f64::INFINITY))).is_none());
    }

    #[test]
    fn nearest_rotation_beats_nearby_rotations() {
        // argmax trace(Rᵀ M): no small perturbation of the answer does better.
        let m = mat_from_rows([[0.9, 0.3, -0.2], [-0.1, 0.8, 0.5], [0.4, -0.6, 1.1]]);
        let q = nearest_rotation(&m).unwrap();
        let score = |q: DQuat| {
            (DMat3::from_quat(q).transpose() * m).to_cols_array()[..]
                .iter()
                .step_by(4)
                .sum::<f64>()
        };
        let best = score(q);
        for axis in [DVec3::X, DVec3::Y, DVec3::Z, DVec3::ONE.normalize()] {
            for &d in &[1e-3, -1e-3] {
                assert!(score(q * DQuat::from_axis_angle(axis, d)) < best);
            }
        }
    }

    #[test]
    fn lecture_matrix_lerp_is_not_a_rotation() {
        let rx90 = DMat3::from_rotation_x(FRAC_PI_2);
        let m = matrix_lerp(&DMat3::IDENTITY, &rx90, 0.5);
        let mmt = m * m.transpose();
        let expected = DMat3::from_diagonal(DVec3::new(1.0, 0.5, 0.5));
        assert!(
            (mmt - expected)
                .to_cols_array()
                .iter()
                .all(|x| x.abs() < 1e-15)
        );
        assert!((m.determinant() - 0.5).abs() < 1e-15);
        assert!(!is_rotation(&m, 1e-3));
        assert_eq!(matrix_lerp(&DMat3::IDENTITY, &rx90, 0.0), DMat3::IDENTITY);
        assert_eq!(matrix_lerp(&DMat3::IDENTITY, &rx90, 1.0), rx90);
    }

    #[test]
    fn angle_between_is_sign_invariant() {
        let a = DQuat::from_axis_angle(DVec3::Z, 0.3);
        let b = DQuat::from_axis_angle(DVec3::Z, 1.0);
        assert!((angle_between(a, b) - 0.7).abs() < 1e-15);
        assert!((angle_between(a, -b) - 0.7).abs() < 1e-15);
        assert_eq!(angle_between(a, -a), 0.0);
    }
}
