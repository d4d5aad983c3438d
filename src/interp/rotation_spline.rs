//! The C2 interpolating rotation spline: a curve through every key orientation, at the key
//! times, with continuous angular velocity and angular acceleration.
//!
//! Construction (the one scipy's `RotationSpline` uses, after Jia 2017 and the cubic-in-rotation-
//! vector splines of Kim, Kim & Shin 1995 and Park & Ravani 1997): on segment `i`,
//! `R(t) = R_i exp(φ_i(t − t_i))` with `φ_i` a cubic vector polynomial, `φ_i(0) = 0` and
//! `φ_i(h_i) = r_i = log(R_i⁻¹ R_{i+1})` (rotation vectors). The body angular velocity is
//! `ω = J_r(φ) φ'` (`J_r` the right Jacobian of SO(3)), so choosing the angular velocity `ω_k` at
//! every key fixes each cubic as a Hermite segment; continuity of the angular acceleration at the
//! interior keys is a block-tridiagonal system in the `ω_k`, nonlinear only through the term
//! `(dJ_r/dt) φ'`, and solved by Newton's method with a block Thomas solve per step (scipy iterates a fixed point
//! instead, to a tolerance of 1e-9).
//!
//! Two end conditions: [`EndCondition::Natural`] (zero angular acceleration at the first and last
//! key, the analogue of the natural cubic spline, which minimizes the integral of the squared
//! second derivative in the Euclidean case) is the default; [`EndCondition::Chord`] fixes the end
//! angular velocities to the chord rates `r_0 / h_0` and `r_{n−2} / h_{n−2}` and reproduces scipy.

use glam::{DMat3, DQuat, DVec3};
use thiserror::Error;

use super::key_times::{KeyTimeError, KeyTimes};
use super::quat::align_hemispheres;
use super::rotation::{SMALL_ANGLE, quat_from_rotvec, rotvec_from_quat};

/// How the spline ends at its first and last key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EndCondition {
    /// Zero angular acceleration at both ends (the "natural" spline). The default.
    #[default]
    Natural,
    /// End angular velocities equal to the chord rates of the end segments: scipy's
    /// `RotationSpline`.
    Chord,
}

/// Why a spline could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SplineError {
    #[error("a rotation spline needs at least 2 keys, found {0}")]
    TooFewKeys(usize),
    /// Not one time per key, or a bad key time.
    #[error(transparent)]
    Times(#[from] KeyTimeError),
    #[error("key {index} is not a finite quaternion")]
    BadKey { index: usize },
    #[error(
        "the rotation spline did not converge (residual {residual:.3e}); the keys turn too far between neighbours: add keys in between"
    )]
    NotConverged { residual: f64 },
}

/// Iteration limit and tolerance of the Newton solve: far tighter than scipy's 1e-9, so the
/// acceleration is continuous to rounding error. Newton converges quadratically: a handful of
/// iterations in practice.
const MAX_ITERATIONS: usize = 50;
const TOLERANCE: f64 = 1e-15;

/// A C2 interpolating rotation spline over keys at strictly increasing times.
#[derive(Debug, Clone, PartialEq)]
pub struct RotationSpline {
    times: KeyTimes,
    keys: Vec<DQuat>,
    /// `φ_i(τ) = τ (c[0] + τ (c[1] + τ c[2]))` on segment `i`.
    coeffs: Vec<[DVec3; 3]>,
}

/// `x ↦ φ × x` as a matrix.
fn skew(v: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, v.z, -v.y),
        DVec3::new(-v.z, 0.0, v.x),
        DVec3::new(v.y, -v.x, 0.0),
    )
}

/// The right Jacobian `J_r(φ) = I − (1 − cos θ)/θ² [φ]× + (θ − sin θ)/θ³ [φ]×²`: body angular
/// velocity from the derivative of the rotation vector, `ω = J_r(φ) φ'`.
pub(crate) fn right_jacobian(phi: DVec3) -> DMat3 {
    let theta = phi.length();
    let (k1, k2) = if theta < SMALL_ANGLE {
        let t2 = theta * theta;
        (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        let half_sin = (0.5 * theta).sin();
        (
            2.0 * half_sin * half_sin / (theta * theta),
            (theta - theta.sin()) / (theta * theta * theta),
        )
    };
    let s = skew(phi);
    DMat3::IDENTITY - s * k1 + s * s * k2
}

/// The inverse right Jacobian `J_r⁻¹(φ) = I + ½ [φ]× + (1/θ² − (1 + cos θ)/(2 θ sin θ)) [φ]×²`.
/// Defined for `θ < 2π`; the spline only uses it for `θ ≤ π`.
pub(crate) fn right_jacobian_inverse(phi: DVec3) -> DMat3 {
    let theta = phi.length();
    let k = if theta < SMALL_ANGLE {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        (1.0 - 0.5 * theta / (0.5 * theta).tan()) / (theta * theta)
    };
    let s = skew(phi);
    DMat3::IDENTITY + s * 0.5 + s * s * k
}

/// `(d/dt J_r(φ)) φ'`: the part of the angular acceleration `J_r(φ) φ'' + (d/dt J_r(φ)) φ'` that
/// is nonlinear in the rotation vector.
pub(crate) fn acceleration_nonlinear_term(phi: DVec3, dphi: DVec3) -> DVec3 {
    let theta = phi.length();
    let (k1, k2, k3) = if theta < SMALL_ANGLE {
        let t2 = theta * theta;
        (
            1.0 / 12.0 - t2 / 180.0,
            -1.0 / 60.0 + t2 / 1260.0,
            1.0 / 6.0 - t2 / 120.0,
        )
    } else {
        let (s, c) = theta.sin_cos();
        let t2 = theta * theta;
        (
            (-theta * s - 2.0 * (c - 1.0)) / (t2 * t2),
            (-2.0 * theta + 3.0 * s - theta * c) / (t2 * t2 * theta),
            (theta - s) / (t2 * theta),
        )
    };
    let dp = phi.dot(dphi);
    let cp = phi.cross(dphi);
    let ccp = phi.cross(cp);
    let dccp = dphi.cross(cp);
    dp * (k1 * cp + k2 * ccp) + k3 * dccp
}

impl RotationSpline {
    /// Builds the spline through `keys` at `times` (valid [`KeyTimes`], one per key; at least
    /// two).
    ///
    /// The keys are hemisphere-aligned first, and each segment turns by the rotation vector of
    /// `R_i⁻¹ R_{i+1}` (at most 180°): key spacing must be dense enough for that to be meant.
    pub fn new(times: &[f64], keys: &[DQuat], end: EndCondition) -> Result<Self, SplineError> {
        let n = keys.len();
        if n < 2 && times.len() == n {
            return Err(SplineError::TooFewKeys(n));
        }
        let times = KeyTimes::for_keys(times, n)?;
        let mut keys: Vec<DQuat> = keys.to_vec();
        for (index, q) in keys.iter_mut().enumerate() {
            let len = q.length();
            if !q.is_finite() || len == 0.0 {
                return Err(SplineError::BadKey { index });
            }
            *q /= len;
        }
        align_hemispheres(&mut keys);

        let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        let r: Vec<DVec3> = keys
            .windows(2)
            .map(|w| rotvec_from_quat(w[0].conjugate() * w[1]))
            .collect();
        let jac: Vec<DMat3> = r.iter().map(|&v| right_jacobian(v)).collect();
        let jac_inv: Vec<DMat3> = r.iter().map(|&v| right_jacobian_inverse(v)).collect();

        // Initial guess: the average of the neighbouring chord rates.
        let mut omega: Vec<DVec3> = (0..n)
            .map(|k| {
                let left = if k > 0 {
                    r[k - 1] / h[k - 1]
                } else {
                    r[0] / h[0]
                };
                let right = if k + 1 < n {
                    r[k] / h[k]
                } else {
                    r[n - 2] / h[n - 2]
                };
                0.5 * (left + right)
            })
            .collect();

        // Rows L_k ω_{k-1} + D_k ω_k + U_k ω_{k+1} = b_k; the linear parts are fixed.
        let mut lower = vec![DMat3::ZERO; n];
        let mut diag = vec![DMat3::ZERO; n];
        let mut upper = vec![DMat3::ZERO; n];
        let mut rhs0 = vec![DVec3::ZERO; n];
        for k in 1..n - 1 {
            lower[k] = jac[k - 1] * (2.0 / h[k - 1]);
            diag[k] = DMat3::IDENTITY * (4.0 * (1.0 / h[k - 1] + 1.0 / h[k]));
            upper[k] = jac_inv[k] * (2.0 / h[k]);
            rhs0[k] = r[k - 1] * (6.0 / (h[k - 1] * h[k - 1])) + r[k] * (6.0 / (h[k] * h[k]));
        }
        let last = n - 1;
        match end {
            EndCondition::Natural => {
                diag[0] = DMat3::IDENTITY * (4.0 / h[0]);
                upper[0] = jac_inv[0] * (2.0 / h[0]);
                rhs0[0] = r[0] * (6.0 / (h[0] * h[0]));
                let (rl, hl) = (r[last - 1], h[last - 1]);
                lower[last] = jac[last - 1] * (2.0 / hl);
                diag[last] = DMat3::IDENTITY * (4.0 / hl);
                rhs0[last] = rl * (6.0 / (hl * hl));
            }
            EndCondition::Chord => {
                diag[0] = DMat3::IDENTITY;
                rhs0[0] = r[0] / h[0];
                diag[last] = DMat3::IDENTITY;
                rhs0[last] = r[last - 1] / h[last - 1];
            }
        }
        let natural_end = end == EndCondition::Natural;

        // Newton's method on F(ω) = A ω − b + N(ω) = 0. Row k's nonlinear term depends on ω_k
        // alone, through v = J_r⁻¹(r_{k−1}) ω_k, and is quadratic in v, so the Jacobian
        // A + diag(∂N_k/∂ω_k) stays block-tridiagonal and its diagonal blocks come exactly from
        // central differences.
        let has_term = |k: usize| k >= 1 && (k < last || natural_end);
        let mut residual_rows = vec![DVec3::ZERO; n];
        let mut diag_newton = vec![DMat3::ZERO; n];
        let mut c_prime = vec![DMat3::ZERO; n];
        let mut d_prime = vec![DVec3::ZERO; n];
        let mut residual = f64::INFINITY;
        for _ in 0..MAX_ITERATIONS {
            for k in 0..n {
                let mut f = diag[k] * omega[k] - rhs0[k];
                if k > 0 {
                    f += lower[k] * omega[k - 1];
                }
                if k < last {
                    f += upper[k] * omega[k + 1];
                }
                diag_newton[k] = diag[k];
                if has_term(k) {
                    let (rk, ji) = (r[k - 1], jac_inv[k - 1]);
                    let v = ji * omega[k];
                    f += acceleration_nonlinear_term(rk, v);
                    // ∂N/∂v column by column: for a quadratic, (N(v + e) − N(v − e)) / 2 is exact.
                    let e = 1.0 + v.length();
                    let dn = DMat3::from_cols(
                        (acceleration_nonlinear_term(rk, v + DVec3::X * e)
                            - acceleration_nonlinear_term(rk, v - DVec3::X * e))
                            / (2.0 * e),
                        (acceleration_nonlinear_term(rk, v + DVec3::Y * e)
                            - acceleration_nonlinear_term(rk, v - DVec3::Y * e))
                            / (2.0 * e),
                        (acceleration_nonlinear_term(rk, v + DVec3::Z * e)
                            - acceleration_nonlinear_term(rk, v - DVec3::Z * e))
                            / (2.0 * e),
                    );
                    diag_newton[k] += dn * ji;
                }
                residual_rows[k] = f;
            }
            // Block Thomas algorithm for the Newton step δ: J δ = −F.
            let m0 = diag_newton[0].inverse();
            c_prime[0] = m0 * upper[0];
            d_prime[0] = m0 * -residual_rows[0];
            for k in 1..n {
                let m = (diag_newton[k] - lower[k] * c_prime[k - 1]).inverse();
                c_prime[k] = m * upper[k];
                d_prime[k] = m * (-residual_rows[k] - lower[k] * d_prime[k - 1]);
            }
            let mut change: f64 = 0.0;
            let mut delta_next = DVec3::ZERO;
            for k in (0..n).rev() {
                let delta = if k == last {
                    d_prime[last]
                } else {
                    d_prime[k] - c_prime[k] * delta_next
                };
                change = change.max(delta.length() / (1.0 + omega[k].length()));
                omega[k] += delta;
                delta_next = delta;
            }
            if !change.is_finite() {
                break;
            }
            residual = change;
            if change <= TOLERANCE {
                break;
            }
        }
        if !(residual <= 1e-12) {
            return Err(SplineError::NotConverged { residual });
        }

        let coeffs = (0..n - 1)
            .map(|i| {
                let (hi, ri) = (h[i], r[i]);
                let a = omega[i];
                let b = jac_inv[i] * omega[i + 1];
                [
                    a,
                    (ri * (3.0 / hi) - 2.0 * a - b) / hi,
                    (a + b - ri * (2.0 / hi)) / (hi * hi),
                ]
            })
            .collect();
        Ok(Self {
            times,
            keys,
            coeffs,
        })
    }

    /// The key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The (hemisphere-aligned) keys.
    pub fn keys(&self) -> &[DQuat] {
        &self.keys
    }

    /// The segment that contains `t` (clamped to the key range), found by binary search.
    pub fn segment_at(&self, t: f64) -> usize {
        let i = self.times.partition_point(|&x| x <= t);
        i.clamp(1, self.times.len() - 1) - 1
    }

    fn local(&self, segment: usize, u: f64) -> (f64, &[DVec3; 3]) {
        let h = self.times[segment + 1] - self.times[segment];
        (u * h, &self.coeffs[segment])
    }

    /// The orientation at fraction `u ∈ [0, 1]` of segment `segment` (`u` beyond extrapolates
    /// the segment's cubic). `eval(i, 0) = key i`, `eval(i, 1) = key i+1` (to rounding).
    #[inline]
    pub fn eval(&self, segment: usize, u: f64) -> DQuat {
        let (tau, c) = self.local(segment, u);
        let phi = tau * (c[0] + tau * (c[1] + tau * c[2]));
        self.keys[segment] * quat_from_rotvec(phi)
    }

    /// The orientation at time `t`, held at the end keys outside the key range.
    pub fn sample(&self, t: f64) -> DQuat {
        let t = t.clamp(self.times[0], self.times[self.times.len() - 1]);
        let i = self.segment_at(t);
        let u = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
        self.eval(i, u)
    }

    /// The angular velocity (body frame, radians per unit of time) on `segment` at `u`.
    pub fn angular_velocity(&self, segment: usize, u: f64) -> DVec3 {
        let (tau, c) = self.local(segment, u);
        let phi = tau * (c[0] + tau * (c[1] + tau * c[2]));
        let dphi = c[0] + tau * (2.0 * c[1] + tau * 3.0 * c[2]);
        right_jacobian(phi) * dphi
    }

    /// The angular acceleration (body frame, radians per unit of time squared) on `segment` at
    /// `u`: `J_r(φ) φ'' + (d/dt J_r(φ)) φ'`.
    pub fn angular_acceleration(&self, segment: usize, u: f64) -> DVec3 {
        let (tau, c) = self.local(segment, u);
        let phi = tau * (c[0] + tau * (c[1] + tau * c[2]));
        let dphi = c[0] + tau * (2.0 * c[1] + tau * 3.0 * c[2]);
        let ddphi = 2.0 * c[1] + tau * 6.0 * c[2];
        right_jacobian(phi) * ddphi + acceleration_nonlinear_term(phi, dphi)
    }

    /// `∫ |α(t)|² dt` over the whole spline (α the angular acceleration), by 8-point
    /// Gauss–Legendre quadrature on 16 sub-intervals of every segment: the "bending energy" that
    /// the natural end condition keeps low.
    pub fn acceleration_energy(&self) -> f64 {
        let mut total = 0.0;
        for seg in 0..self.coeffs.len() {
            let h = self.times[seg + 1] - self.times[seg];
            total += gauss_legendre(0.0, 1.0, 16, |u| {
                self.angular_acceleration(seg, u).length_squared()
            }) * h;
        }
        total
    }
}

/// 8-point Gauss–Legendre nodes and weights on [-1, 1].
pub(crate) const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// `∫_a^b f` by 8-point Gauss–Legendre on `pieces` equal sub-intervals.
pub(crate) fn gauss_legendre(a: f64, b: f64, pieces: usize, f: impl Fn(f64) -> f64) -> f64 {
    let w = (b - a) / pieces as f64;
    let mut total = 0.0;
    for p in 0..pieces {
        let mid = a + (p as f64 + 0.5) * w;
        for &(x, wt) in &GL8 {
            total += wt * f(mid + 0.5 * w * x);
        }
    }
    total * 0.5 * w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interp::key_times::KeyTimeProblem;
    use crate::interp::rotation::angle_between;

    fn keys() -> (Vec<f64>, Vec<DQuat>) {
        let times = vec![0.0, 0.4, 1.5, 1.9, 3.2];
        let keys = vec![
            DQuat::IDENTITY,
            DQuat::from_axis_angle(DVec3::new(1.0, 0.2, 0.0).normalize(), 0.9),
            DQuat::from_axis_angle(DVec3::new(0.0, 1.0, 0.5).normalize(), 2.0),
            -DQuat::from_axis_angle(DVec3::new(-0.3, 0.4, 1.0).normalize(), 1.2),
            DQuat::from_axis_angle(DVec3::Z, 2.8),
        ];
        (times, keys)
    }

    #[test]
    fn jacobian_and_inverse_are_inverse() {
        for phi in [
            DVec3::ZERO,
            DVec3::new(1e-6, 0.0, 2e-6),
            DVec3::new(0.5, -1.0, 2.0),
        ] {
            let p = right_jacobian(phi) * right_jacobian_inverse(phi);
            let e = (p - DMat3::IDENTITY).to_cols_array();
            assert!(e.iter().all(|x| x.abs() < 1e-14), "{phi}");
        }
    }

    #[test]
    fn angular_velocity_matches_finite_differences() {
        let (times, keys) = keys();
        let s = RotationSpline::new(&times, &keys, EndCondition::Natural).unwrap();
        let h = 1e-6;
        for seg in 0..4 {
            let u = 0.37;
            let dt = times[seg + 1] - times[seg];
            let a = s.eval(seg, u - h / dt);
            let b = s.eval(seg, u + h / dt);
            let fd = 2.0 * crate::interp::quat::log(a.conjugate() * b) / (2.0 * h);
            let w = s.angular_velocity(seg, u);
            assert!((fd - w).length() < 1e-7 * (1.0 + w.length()), "{fd} vs {w}");
            let wa = s.angular_velocity(seg, u - h / dt);
            let wb = s.angular_velocity(seg, u + h / dt);
            let fda = (wb - wa) / (2.0 * h);
            let acc = s.angular_acceleration(seg, u);
            assert!(
                (fda - acc).length() < 1e-6 * (1.0 + acc.length()),
                "{fda} vs {acc}"
            );
        }
    }

    #[test]
    fn interpolates_and_is_c2_at_keys() {
        let (times, keys) = keys();
        for end in [EndCondition::Natural, EndCondition::Chord] {
            let s = RotationSpline::new(&times, &keys, end).unwrap();
            for i in 0..keys.len() - 1 {
                assert!(angle_between(s.eval(i, 0.0), keys[i]) < 1e-14);
                assert!(angle_between(s.eval(i, 1.0), keys[i + 1]) < 1e-12);
            }
            for k in 1..keys.len() - 1 {
                let (wl, wr) = (s.angular_velocity(k - 1, 1.0), s.angular_velocity(k, 0.0));
                let (al, ar) = (
                    s.angular_acceleration(k - 1, 1.0),
                    s.angular_acceleration(k, 0.0),
                );
                assert!(
                    (wl - wr).length() < 1e-12 * (1.0 + wl.length()),
                    "{end:?} ω at {k}"
                );
                assert!(
                    (al - ar).length() < 1e-10 * (1.0 + al.length()),
                    "{end:?} α at {k}"
                );
            }
            if end == EndCondition::Natural {
                assert!(s.angular_acceleration(0, 0.0).length() < 1e-10);
                assert!(s.angular_acceleration(keys.len() - 2, 1.0).length() < 1e-10);
            }
        }
    }

    #[test]
    fn two_keys_is_slerp() {
        let a = DQuat::from_axis_angle(DVec3::X, 0.2);
        let b = DQuat::from_axis_angle(DVec3::Y, 1.4);
        let s = RotationSpline::new(&[0.0, 2.0], &[a, b], EndCondition::Natural).unwrap();
        for i in 0..=10 {
            let u = i as f64 / 10.0;
            assert!(angle_between(s.eval(0, u), crate::interp::quat::slerp(a, b, u)) < 1e-14);
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let q = DQuat::IDENTITY;
        assert_eq!(
            RotationSpline::new(&[0.0], &[q], EndCondition::Natural),
            Err(SplineError::TooFewKeys(1))
        );
        assert_eq!(
            RotationSpline::new(&[0.0, 0.0], &[q, q], EndCondition::Natural),
            Err(SplineError::Times(KeyTimeError::Key {
                index: 1,
                problem: KeyTimeProblem::NotIncreasing {
                    time: 0.0,
                    previous: 0.0
                }
            }))
        );
        assert_eq!(
            RotationSpline::new(
                &[0.0, 1.0],
                &[q, DQuat::from_xyzw(f64::NAN, 0.0, 0.0, 1.0)],
                EndCondition::Natural
            ),
            Err(SplineError::BadKey { index: 1 })
        );
    }
}
