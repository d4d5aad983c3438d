//! Unit tests of `rotation_curve`.

use super::*;
use crate::interp::rotation::angle_between;

fn q(axis: DVec3, angle: f64) -> DQuat {
    DQuat::from_axis_angle(axis.normalize(), angle)
}

fn sample_keys() -> (Vec<f64>, Vec<DQuat>) {
    (
        vec![0.0, 0.3, 1.6, 2.0, 3.5],
        vec![
            q(DVec3::X, 0.0),
            q(DVec3::new(1.0, 1.0, 0.0), 0.8),
            -q(DVec3::new(0.0, 1.0, 1.0), 1.7),
            q(DVec3::new(1.0, -0.5, 0.2), 2.4),
            q(DVec3::Z, 0.6),
        ],
    )
}

/// The one-sided body angular velocities at `t`, to second order: with
/// `g(s) = 2 log(q(t)⁻¹ q(t + s))`, `ω = g'(0) ≈ (4 g(ε) − g(2ε)) / 2ε` from either side.
fn one_sided_angular_velocities(f: &dyn Fn(f64) -> DQuat, t: f64) -> (DVec3, DVec3) {
    let eps = 1e-5;
    let q0 = f(t);
    let g = |s: f64| {
        let d = q0.conjugate() * f(t + s);
        let d = if d.w < 0.0 { -d } else { d };
        log(d) * 2.0
    };
    let right = (4.0 * g(eps) - g(2.0 * eps)) / (2.0 * eps);
    let left = -(4.0 * g(-eps) - g(-2.0 * eps)) / (2.0 * eps);
    (left, right)
}

/// Body angular velocity by central differences at time `t` of a function of time.
fn angular_velocity(f: &dyn Fn(f64) -> DQuat, t: f64, h: f64) -> DVec3 {
    let a = f(t - h);
    let b = f(t + h);
    let d = a.conjugate() * b;
    let d = if d.w < 0.0 { -d } else { d };
    log(d) * (2.0 / (2.0 * h))
}

fn curve_at(c: &RotationCurve, times: &[f64], t: f64) -> DQuat {
    let i = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1) - 1;
    let u = (t - times[i]) / (times[i + 1] - times[i]);
    c.eval(i, u).quat().unwrap()
}

#[test]
fn mode_names_round_trip() {
    for m in RotationMode::ALL {
        assert_eq!(m.name().parse::<RotationMode>(), Ok(m));
    }
    assert_eq!(
        "Slerp".parse::<RotationMode>().unwrap_err().to_string(),
        "unknown rotation interpolation \"Slerp\"; expected one of: step, matrix-lerp, euler, \
         nlerp, slerp, squad, bezier, bspline, spline, minimal-acceleration, hermite"
    );
    assert_eq!(RotationMode::NAMES.len(), RotationMode::ALL.len());
}

#[test]
fn interpolating_modes_pass_through_keys() {
    let (times, keys) = sample_keys();
    for mode in RotationMode::ALL {
        let c = RotationCurve::from_quats(mode, &times, &keys).unwrap();
        for i in 0..keys.len() - 1 {
            let at0 = c.eval(i, 0.0).matrix();
            let at1 = c.eval(i, 1.0).matrix();
            let k0 = DMat3::from_quat(keys[i]);
            let k1 = DMat3::from_quat(keys[i + 1]);
            let err = |a: DMat3, b: DMat3| {
                (a - b)
                    .to_cols_array()
                    .iter()
                    .fold(0.0f64, |m, x| m.max(x.abs()))
            };
            if mode.interpolates() {
                assert!(err(at0, k0) < 1e-12, "{mode} at key {i}");
                assert!(err(at1, k1) < 1e-12, "{mode} at key {}", i + 1);
            } else if i == 0 {
                assert!(err(at0, k0) < 1e-12, "{mode} starts at the first key");
            }
        }
        let end = c.eval(keys.len() - 2, 1.0).matrix();
        let last = DMat3::from_quat(keys[keys.len() - 1]);
        assert!(
            (end - last).to_cols_array().iter().all(|x| x.abs() < 1e-12),
            "{mode} ends at the last key"
        );
    }
}

#[test]
fn squad_with_uneven_times_is_c1_in_time_and_the_plain_formula_is_not() {
    let (times, keys) = sample_keys();
    let mut aligned = keys.clone();
    align_hemispheres(&mut aligned);
    let fixed = RotationCurve::from_quats(RotationMode::Squad, &times, &keys).unwrap();
    let s = squad_inner_points_uniform(&aligned);
    let plain = |t: f64| {
        let i = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1) - 1;
        let u = (t - times[i]) / (times[i + 1] - times[i]);
        squad(aligned[i], aligned[i + 1], s[i], s[i + 1], u)
    };
    let h = 1e-6;
    let mut plain_worst: f64 = 0.0;
    for k in 1..times.len() - 1 {
        let tk = times[k];
        let f = |t: f64| curve_at(&fixed, &times, t);
        let (left, right) = one_sided_angular_velocities(&f, tk);
        let jump = (right - left).length();
        assert!(
            jump < 1e-6 * (1.0 + left.length()),
            "time-aware squad jumps by {jump} at key {k}"
        );
        let pl = angular_velocity(&plain, tk - 2e-4, h);
        let pr = angular_velocity(&plain, tk + 2e-4, h);
        plain_worst = plain_worst.max((pr - pl).length() / pl.length());
    }
    assert!(
        plain_worst > 0.5,
        "the plain formula should jump at uneven keys ({plain_worst})"
    );
}

#[test]
fn squad_with_even_times_is_shoemakes() {
    let (_, keys) = sample_keys();
    let mut aligned = keys.clone();
    align_hemispheres(&mut aligned);
    let times: Vec<f64> = (0..keys.len()).map(|i| i as f64 * 0.5).collect();
    let inner = squad_inner_points(&times, &aligned);
    let s = squad_inner_points_uniform(&aligned);
    for i in 0..keys.len() - 1 {
        assert!(angle_between(inner[i][0], s[i]) < 1e-14, "a_{i}");
        assert!(angle_between(inner[i][1], s[i + 1]) < 1e-14, "b_{}", i + 1);
    }
}

#[test]
fn bezier_is_c1_in_time() {
    let (times, keys) = sample_keys();
    let c = RotationCurve::from_quats(RotationMode::Bezier, &times, &keys).unwrap();
    let f = |t: f64| curve_at(&c, &times, t);
    for k in 1..times.len() - 1 {
        let tk = times[k];
        let (l1, r1) = one_sided_angular_velocities(&f, tk);
        let jump = (r1 - l1).length();
        assert!(
            jump < 1e-6 * (1.0 + l1.length()),
            "bezier jumps by {jump} at key {k}"
        );
    }
}

#[test]
fn bspline_is_c2_and_unit() {
    let (times, keys) = sample_keys();
    let c = RotationCurve::from_quats(RotationMode::BSpline, &times, &keys).unwrap();
    for seg in 0..keys.len() - 2 {
        // Within u, second differences across the knot agree.
        let f = |u: f64| {
            if u < 1.0 {
                c.eval(seg, u).quat().unwrap()
            } else {
                c.eval(seg + 1, u - 1.0).quat().unwrap()
            }
        };
        let h = 1e-3;
        let w = |u: f64| angular_velocity(&f, u, 1e-6);
        let acc_left = (w(1.0 - h) - w(1.0 - 2.0 * h)) / h;
        let acc_right = (w(1.0 + 2.0 * h) - w(1.0 + h)) / h;
        assert!((acc_left - acc_right).length() < 1e-2 * (1.0 + acc_left.length()));
        for i in 0..=10 {
            let q = c.eval(seg, i as f64 / 10.0).quat().unwrap();
            assert!((q.length() - 1.0).abs() < 1e-14);
        }
    }
}

#[test]
fn euler_mode_lerps_angles_as_written() {
    let seq: EulerSeq = "ZYX".parse().unwrap();
    let keys = [
        RotationKey::Euler {
            seq,
            angles: DVec3::ZERO,
        },
        RotationKey::Euler {
            seq,
            angles: DVec3::new(270f64.to_radians(), 0.0, 0.0),
        },
    ];
    let c = RotationCurve::new(RotationMode::Euler, &[0.0, 1.0], &keys, seq).unwrap();
    // Halfway is 135° about z, not -45°.
    let mid = c.eval(0, 0.5).quat().unwrap();
    assert!(angle_between(mid, q(DVec3::Z, 135f64.to_radians())) < 1e-14);
}

#[test]
fn matrix_lerp_mode_accepts_any_matrix_and_other_modes_refuse() {
    let shear = DMat3::from_cols(DVec3::X, DVec3::new(0.5, 1.0, 0.0), DVec3::Z);
    let keys = [
        RotationKey::Matrix(DMat3::IDENTITY),
        RotationKey::Matrix(shear),
    ];
    let seq = EulerSeq::default();
    let c = RotationCurve::new(RotationMode::MatrixLerp, &[0.0, 1.0], &keys, seq).unwrap();
    assert!(c.eval(0, 0.5).quat().is_none());
    assert!(matches!(
        RotationCurve::new(RotationMode::Slerp, &[0.0, 1.0], &keys, seq),
        Err(CurveError::BadKey { index: 1, .. })
    ));
    assert!(matches!(
        RotationCurve::new(RotationMode::Slerp, &[0.0, 0.0], &keys[..1].repeat(2), seq),
        Err(CurveError::Times(KeyTimeError::Key { index: 1, .. }))
    ));
    assert!(matches!(
        RotationCurve::new(RotationMode::Slerp, &[], &[], seq),
        Err(CurveError::Times(KeyTimeError::NoKeys))
    ));
}

#[test]
fn single_key_is_constant_in_every_mode() {
    let k = q(DVec3::new(1.0, 2.0, 3.0), 1.0);
    for mode in RotationMode::ALL {
        let c = RotationCurve::from_quats(mode, &[2.0], &[k]).unwrap();
        let m = c.eval(0, 0.0).matrix();
        assert!(
            (m - DMat3::from_quat(k))
                .to_cols_array()
                .iter()
                .all(|x| x.abs() < 1e-14),
            "{mode}"
        );
    }
}

#[test]
fn bezier_through_a_key_that_doubles_back_is_finite() {
    // A half turn, the identity, the same half turn with the other sign: Shoemake's Bisect would
    // meet two opposite points at the middle key (found by the scene layer's property tests).
    let keys = [
        DQuat::from_xyzw(0.0, 0.0, -1.0, 0.0),
        DQuat::IDENTITY,
        DQuat::from_xyzw(0.0, 0.0, 1.0, 0.0),
    ];
    let c = RotationCurve::from_quats(RotationMode::Bezier, &[0.0, 1.0, 2.0], &keys).unwrap();
    for seg in 0..2 {
        for i in 0..=10 {
            let q = c.eval(seg, i as f64 / 10.0).quat().unwrap();
            assert!(
                q.is_finite() && (q.length() - 1.0).abs() < 1e-12,
                "segment {seg} at {i}"
            );
        }
    }
    assert!(angle_between(c.eval(0, 1.0).quat().unwrap(), DQuat::IDENTITY) < 1e-12);
}
