//! Property tests of the rotation curves: unit norm, `q`/`−q` invariance, slerp's constant
//! angular speed, interpolation of the keys, and C1 / C2 continuity at the keys measured by
//! finite differences in time.

use glam::{DQuat, DVec3};
use proptest::prelude::*;

use inbetween::interp::quat::{log, slerp};
use inbetween::interp::rotation::angle_between;
use inbetween::interp::rotation_curve::{RotationCurve, RotationMode};
use inbetween::interp::track::Track;

fn unit_quat() -> impl Strategy<Value = DQuat> {
    // A uniform-ish direction in R⁴, normalized (rejecting the tiny ones).
    prop::array::uniform4(-1.0f64..1.0)
        .prop_filter("not too short", |v| {
            v.iter().map(|x| x * x).sum::<f64>() > 0.01
        })
        .prop_map(|v| DQuat::from_xyzw(v[0], v[1], v[2], v[3]).normalize())
}

/// Keys whose neighbours are at most `max_deg` apart, at strictly increasing, uneven times.
fn key_sequence(max_keys: usize, max_deg: f64) -> impl Strategy<Value = (Vec<f64>, Vec<DQuat>)> {
    (3..=max_keys).prop_flat_map(move |n| {
        (
            unit_quat(),
            prop::collection::vec(
                (
                    prop::array::uniform3(-1.0f64..1.0)
                        .prop_filter("axis", |a| a.iter().map(|x| x * x).sum::<f64>() > 0.01),
                    5.0f64..max_deg,
                    0.2f64..2.0,
                    any::<bool>(),
                ),
                n - 1,
            ),
        )
            .prop_map(|(start, steps)| {
                let mut times = vec![0.0];
                let mut keys = vec![start];
                for (axis, deg, dt, flip) in steps {
                    let axis = DVec3::from(axis).normalize();
                    let next =
                        *keys.last().unwrap() * DQuat::from_axis_angle(axis, deg.to_radians());
                    // Random signs: the curves must not care.
                    keys.push(if flip { -next } else { next });
                    times.push(times.last().unwrap() + dt);
                }
                (times, keys)
            })
    })
}

fn track(mode: RotationMode, times: &[f64], keys: &[DQuat]) -> Track<RotationCurve> {
    Track::new(times, RotationCurve::from_quats(mode, times, keys).unwrap()).unwrap()
}

fn q_at(tr: &Track<RotationCurve>, t: f64) -> DQuat {
    tr.sample(t).quat().unwrap()
}

/// Body angular velocity at `t` by central differences.
fn omega(tr: &Track<RotationCurve>, t: f64) -> DVec3 {
    let h = 1e-6;
    let d = q_at(tr, t - h).conjugate() * q_at(tr, t + h);
    let d = if d.w < 0.0 { -d } else { d };
    log(d) * (2.0 / (2.0 * h))
}

fn alpha(tr: &Track<RotationCurve>, t: f64) -> DVec3 {
    let h = 1e-4;
    (omega(tr, t + h) - omega(tr, t - h)) / (2.0 * h)
}

/// The one-sided body angular velocities at `t` (from the left and from the right), to second
/// order: with `g(s) = 2 log(q(t)⁻¹ q(t + s))`, `g(0) = 0` and `ω = g'(0) ≈ (4 g(ε) − g(2ε)) / 2ε`.
fn one_sided_omegas(tr: &Track<RotationCurve>, t: f64) -> (DVec3, DVec3) {
    let eps = 1e-5;
    let q0 = q_at(tr, t);
    let g = |s: f64| {
        let d = q0.conjugate() * q_at(tr, t + s);
        let d = if d.w < 0.0 { -d } else { d };
        log(d) * 2.0
    };
    let right = (4.0 * g(eps) - g(2.0 * eps)) / (2.0 * eps);
    let left = -(4.0 * g(-eps) - g(-2.0 * eps)) / (2.0 * eps);
    (left, right)
}

/// The jump of `f` at `t`: one-sided limits extrapolated linearly from `t ± δ`, `t ± 2δ`.
fn jump(f: impl Fn(f64) -> DVec3, t: f64, delta: f64) -> (f64, f64) {
    let left = 2.0 * f(t - delta) - f(t - 2.0 * delta);
    let right = 2.0 * f(t + delta) - f(t + 2.0 * delta);
    ((left - right).length(), left.length().max(right.length()))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn slerp_is_unit_sign_invariant_and_constant_speed(a in unit_quat(), b in unit_quat(), t in 0.0f64..1.0) {
        let s = slerp(a, b, t);
        prop_assert!((s.length() - 1.0).abs() < 1e-12);
        prop_assert!(angle_between(s, slerp(a, -b, t)) < 1e-12);
        prop_assert!(angle_between(s, slerp(-a, b, t)) < 1e-12);
        // Angle from the start grows linearly with t.
        let total = angle_between(a, b);
        prop_assert!((angle_between(a, s) - t * total).abs() < 1e-9);
        // And so does the angle to the end.
        prop_assert!((angle_between(s, b) - (1.0 - t) * total).abs() < 1e-9);
    }

    #[test]
    fn every_curve_is_unit_and_sign_invariant((times, keys) in key_sequence(6, 150.0)) {
        let flipped: Vec<DQuat> = keys.iter().enumerate().map(|(i, &q)| if i % 2 == 0 { -q } else { q }).collect();
        for mode in RotationMode::ALL {
            let a = track(mode, &times, &keys);
            let b = track(mode, &times, &flipped);
            let end = *times.last().unwrap();
            for i in 0..=40 {
                let t = end * i as f64 / 40.0;
                let m = a.sample(t).matrix();
                let mb = b.sample(t).matrix();
                prop_assert!((m - mb).abs().to_cols_array().iter().all(|x| *x < 1e-9), "{mode} at {t}");
                if let Some(q) = a.sample(t).quat() {
                    prop_assert!((q.length() - 1.0).abs() < 1e-12, "{mode} at {t}");
                }
            }
        }
    }

    #[test]
    fn interpolating_curves_pass_through_their_keys((times, keys) in key_sequence(7, 150.0)) {
        for mode in RotationMode::ALL.into_iter().filter(|m| m.interpolates() && *m != RotationMode::MatrixLerp) {
            let tr = track(mode, &times, &keys);
            for (&t, &k) in times.iter().zip(&keys) {
                prop_assert!(angle_between(q_at(&tr, t), k) < 1e-9, "{mode} misses its key at {t}");
            }
        }
        // The B-spline passes through its first and last key.
        let tr = track(RotationMode::BSpline, &times, &keys);
        prop_assert!(angle_between(q_at(&tr, times[0]), keys[0]) < 1e-9);
        let n = keys.len() - 1;
        prop_assert!(angle_between(q_at(&tr, times[n]), keys[n]) < 1e-9);
    }

    #[test]
    fn c1_curves_have_continuous_angular_velocity_at_uneven_keys((times, keys) in key_sequence(6, 120.0)) {
        for mode in [RotationMode::Squad, RotationMode::Bezier, RotationMode::Spline] {
            let tr = track(mode, &times, &keys);
            for &tk in &times[1..times.len() - 1] {
                let (l, r) = one_sided_omegas(&tr, tk);
                let j = (l - r).length();
                let scale = l.length().max(r.length());
                prop_assert!(j < 1e-5 * (1.0 + scale), "{mode}: ω jumps by {j} at {tk} (|ω| {scale})");
            }
        }
    }

    #[test]
    fn c2_curves_have_continuous_angular_acceleration((times, keys) in key_sequence(6, 120.0)) {
        let tr = track(RotationMode::Spline, &times, &keys);
        for &tk in &times[1..times.len() - 1] {
            let (j, scale) = jump(|t| alpha(&tr, t), tk, 2e-3);
            prop_assert!(j < 2e-2 * (1.0 + scale), "spline: α jumps by {j} at {tk} (|α| {scale})");
        }
        // The B-spline is C2 in its parameter: with evenly spaced keys, in time too.
        let even: Vec<f64> = (0..keys.len()).map(|i| i as f64 * 0.7).collect();
        let tr = track(RotationMode::BSpline, &even, &keys);
        for &tk in &even[1..even.len() - 1] {
            let (j, scale) = jump(|t| alpha(&tr, t), tk, 2e-3);
            prop_assert!(j < 2e-2 * (1.0 + scale), "bspline: α jumps by {j} at {tk} (|α| {scale})");
        }
    }
}

/// The continuity measure itself must see a kink: piecewise slerp is not C1, squad not C2.
#[test]
fn the_continuity_measure_detects_kinks() {
    let times = [0.0, 0.6, 2.0];
    let keys = [
        DQuat::IDENTITY,
        DQuat::from_axis_angle(DVec3::X, 1.0),
        DQuat::from_axis_angle(DVec3::new(1.0, 1.0, 0.0).normalize(), 2.0),
    ];
    let slerp_track = track(RotationMode::Slerp, &times, &keys);
    let (l, r) = one_sided_omegas(&slerp_track, 0.6);
    let (j, scale) = ((l - r).length(), l.length().max(r.length()));
    assert!(
        j > 0.1 * scale,
        "piecewise slerp should kink: {j} vs {scale}"
    );
    let squad_track = track(RotationMode::Squad, &times, &keys);
    let (j, scale) = jump(|t| alpha(&squad_track, t), 0.6, 2e-3);
    assert!(
        j > 0.1 * (1.0 + scale),
        "squad's acceleration should jump: {j} vs {scale}"
    );
}
