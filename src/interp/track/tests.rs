//! Unit tests of `track`.

use super::*;
use crate::interp::rotation_curve::RotationMode;
use crate::interp::vector::{VectorKey, VectorMode};

fn scalar_track(mode: VectorMode, times: &[f64], values: &[f64]) -> Track<VectorCurve<f64>> {
    let keys: Vec<VectorKey<f64>> = values.iter().map(|&v| VectorKey::new(v)).collect();
    Track::new(times, VectorCurve::new(mode, times, &keys).unwrap()).unwrap()
}

#[test]
fn step_holds_the_previous_key() {
    let t = scalar_track(VectorMode::Step, &[0.0, 1.0, 2.0], &[10.0, 20.0, 30.0]);
    assert_eq!(t.sample(-1.0), 10.0);
    assert_eq!(t.sample(0.0), 10.0);
    assert_eq!(t.sample(0.999), 10.0);
    assert_eq!(t.sample(1.0), 20.0);
    assert_eq!(t.sample(1.5), 20.0);
    assert_eq!(t.sample(2.0), 30.0);
    assert_eq!(t.sample(7.0), 30.0);
}

#[test]
fn extrapolation_hold_cycle_ping_pong() {
    let base = scalar_track(VectorMode::Linear, &[1.0, 3.0], &[0.0, 10.0]);
    assert_eq!(base.sample(0.0), 0.0);
    assert_eq!(base.sample(5.0), 10.0);
    let cycle = base
        .clone()
        .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle);
    assert!((cycle.sample(4.0) - 5.0).abs() < 1e-12); // 4 ≡ 2
    assert!((cycle.sample(0.5) - 7.5).abs() < 1e-12); // 0.5 ≡ 2.5
    assert!((cycle.sample(1.0 + 2.0 * 1000.0 + 0.5) - 2.5).abs() < 1e-9);
    let pp = base.with_extrapolation(Extrapolation::PingPong, Extrapolation::PingPong);
    assert!((pp.sample(4.0) - 5.0).abs() < 1e-12); // back down from 10
    assert!((pp.sample(5.0) - 0.0).abs() < 1e-12);
    assert!((pp.sample(6.0) - 5.0).abs() < 1e-12);
    assert!((pp.sample(0.0) - 5.0).abs() < 1e-12);
}

#[test]
fn easing_keeps_the_keys_and_slows_the_ends() {
    for e in Easing::ALL {
        assert_eq!(e.apply(0.0), 0.0);
        assert_eq!(e.apply(1.0), 1.0);
        assert_eq!(e.name().parse::<Easing>(), Ok(e));
    }
    let t = scalar_track(VectorMode::Linear, &[0.0, 1.0], &[0.0, 1.0]).with_easing(Easing::InOut);
    assert!(t.sample(0.01) < 0.001);
    assert!((t.sample(0.5) - 0.5).abs() < 1e-15);
    assert_eq!(
        "sideways".parse::<Easing>().unwrap_err().to_string(),
        "unknown easing \"sideways\"; expected one of: none, in, out, in-out"
    );
    assert_eq!(Extrapolation::NAMES, ["hold", "cycle", "ping-pong"]);
    assert!("ping-pong".parse::<Extrapolation>().is_ok());
}

#[test]
fn single_key_track_is_constant() {
    let t = scalar_track(VectorMode::CatmullRom, &[3.0], &[4.5]);
    for x in [-10.0, 3.0, 100.0] {
        assert_eq!(t.sample(x), 4.5);
    }
    let q = DQuat::from_rotation_y(0.4);
    let r = Track::new(
        &[0.0],
        RotationCurve::from_quats(RotationMode::Spline, &[0.0], &[q]).unwrap(),
    )
    .unwrap();
    assert_eq!(r.sample(5.0).quat(), Some(q));
}

#[test]
fn bad_times_are_errors() {
    let curve = VectorCurve::new(
        VectorMode::Linear,
        &[0.0, 1.0],
        &[VectorKey::new(0.0), VectorKey::new(1.0)],
    )
    .unwrap();
    assert_eq!(
        Track::new(&[], curve.clone()).err(),
        Some(KeyTimeError::NoKeys)
    );
    assert_eq!(
        Track::new(&[1.0, 1.0], curve.clone())
            .err()
            .and_then(|e| e.index()),
        Some(1)
    );
    assert_eq!(
        Track::new(&[0.0, f64::NAN], curve)
            .err()
            .and_then(|e| e.index()),
        Some(1)
    );
}

#[test]
fn turntable_turns_past_180_degrees_at_constant_speed() {
    // 0° → 720° over 8 s: two full turns at 90°/s.
    let angle = scalar_track(VectorMode::Linear, &[0.0, 8.0], &[0.0, 720f64.to_radians()]);
    let table = AxisAngleTrack::new(DVec3::Y, angle).unwrap();
    let expected = |t: f64| DQuat::from_rotation_y((90.0 * t).to_radians());
    for i in 0..=64 {
        let t = i as f64 / 8.0;
        assert!(
            angle_between(table.sample(t), expected(t)) < 1e-12,
            "t = {t}"
        );
    }
    // Every frame-to-frame step is the same 11.25°, through 180° and 360°.
    for i in 0..64 {
        let (a, b) = (i as f64 / 8.0, (i + 1) as f64 / 8.0);
        let step = angle_between(table.sample(a), table.sample(b));
        assert!((step - 11.25f64.to_radians()).abs() < 1e-12);
    }
    assert!(AxisAngleTrack::new(DVec3::ZERO, 0.0).is_none());
}

#[test]
fn constant_speed_evens_out_nlerp() {
    let a = DQuat::IDENTITY;
    let b = DQuat::from_rotation_z(2.8);
    let curve = RotationCurve::from_quats(RotationMode::Nlerp, &[0.0, 1.0], &[a, b]).unwrap();
    let uneven = Track::new(&[0.0, 1.0], curve.clone()).unwrap();
    let even = Track::new(&[0.0, 1.0], curve)
        .unwrap()
        .with_constant_speed(true);
    let step = |tr: &Track<RotationCurve>, i: usize| {
        let (p, q) = (tr.sample(i as f64 / 20.0), tr.sample((i + 1) as f64 / 20.0));
        angle_between(p.quat().unwrap(), q.quat().unwrap())
    };
    let uneven_steps: Vec<f64> = (0..20).map(|i| step(&uneven, i)).collect();
    let even_steps: Vec<f64> = (0..20).map(|i| step(&even, i)).collect();
    let spread = |v: &[f64]| {
        v.iter().cloned().fold(f64::MIN, f64::max) / v.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(
        spread(&uneven_steps) > 1.5,
        "nlerp should be uneven: {}",
        spread(&uneven_steps)
    );
    assert!(
        spread(&even_steps) < 1.0 + 1e-6,
        "reparametrized: {}",
        spread(&even_steps)
    );
    // Same ends.
    assert!(angle_between(even.sample(0.0).quat().unwrap(), a) < 1e-12);
    assert!(angle_between(even.sample(1.0).quat().unwrap(), b) < 1e-12);
}

#[test]
fn sampling_is_a_binary_search() {
    // 100,000 keys: every sample lands in the right segment.
    let n = 100_000;
    let times: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let values: Vec<f64> = (0..n).map(|i| (i * 2) as f64).collect();
    let t = scalar_track(VectorMode::Linear, &times, &values);
    for &x in &[0.25, 777.5, 54_321.75, 99_998.5] {
        assert!((t.sample(x) - 2.0 * x).abs() < 1e-9);
    }
}
