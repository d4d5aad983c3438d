//! Criterion benchmarks of the interpolation core: ns per sample of slerp, squad, the C2
//! spline and the minimal-acceleration spline, track sampling with 10 vs 100,000 keys (the
//! ratio shows the O(log n) search), and the construction of the minimal-acceleration spline
//! for 10, 100 and 1000 keys.
//!
//! Run with `cargo bench --bench interp`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{DQuat, DVec3};

use inbetween::interp::minimal_acceleration::MinimalAccelerationSpline;
use inbetween::interp::quat::{SlerpArc, slerp};
use inbetween::interp::rotation_curve::{RotationCurve, RotationMode};
use inbetween::interp::rotation_spline::{EndCondition, RotationSpline};
use inbetween::interp::track::Track;

/// Deterministic, well-spread keys: a slow tumble about a wandering axis.
fn keys(n: usize) -> (Vec<f64>, Vec<DQuat>) {
    let times = (0..n).map(|i| i as f64 * 0.5).collect();
    let keys = (0..n)
        .map(|i| {
            let a = i as f64;
            let axis = DVec3::new(
                (0.7 * a).sin(),
                (1.3 * a).cos(),
                0.5 + 0.3 * (0.4 * a).sin(),
            )
            .normalize();
            DQuat::from_axis_angle(axis, 0.3 * a)
        })
        .collect();
    (times, keys)
}

/// Sample parameters that the optimizer cannot fold.
fn params(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (i as f64 * 0.618_033_988_749_895).fract())
        .collect()
}

fn bench(c: &mut Criterion) {
    let q0 = DQuat::from_axis_angle(DVec3::new(0.3, 1.0, -0.2).normalize(), 0.7);
    let q1 = DQuat::from_axis_angle(DVec3::new(-1.0, 0.2, 0.5).normalize(), 2.9);
    let us = params(1024);

    c.bench_function("slerp (two quaternions, per sample)", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(slerp(black_box(q0), black_box(q1), us[i]))
        })
    });
    let arc = SlerpArc::new(q0, q1);
    c.bench_function("slerp arc (prepared, per sample)", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(black_box(&arc).eval(us[i]))
        })
    });

    let (times, ks) = keys(10);
    let squad = RotationCurve::from_quats(RotationMode::Squad, &times, &ks).unwrap();
    c.bench_function("squad (segment eval, per sample)", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(black_box(&squad).eval(i % 9, us[i]))
        })
    });
    let spline = RotationSpline::new(&times, &ks, EndCondition::Natural).unwrap();
    c.bench_function("C2 spline (segment eval, per sample)", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(black_box(&spline).eval(i % 9, us[i]))
        })
    });

    let minimal = MinimalAccelerationSpline::new(&times, &ks).unwrap();
    c.bench_function(
        "minimal-acceleration spline (segment eval, per sample)",
        |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) & 1023;
                black_box(black_box(&minimal).eval(i % 9, us[i]))
            })
        },
    );

    for n in [10usize, 100_000] {
        let (times, ks) = keys(n);
        let track = Track::new(
            &times,
            RotationCurve::from_quats(RotationMode::Slerp, &times, &ks).unwrap(),
        )
        .unwrap();
        let span = times[n - 1];
        let ts: Vec<f64> = params(1024).iter().map(|u| u * span).collect();
        c.bench_function(&format!("slerp track sample, {n} keys"), |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) & 1023;
                black_box(black_box(&track).sample(ts[i]))
            })
        });
        let track = Track::new(
            &times,
            RotationCurve::from_quats(RotationMode::Spline, &times, &ks).unwrap(),
        )
        .unwrap();
        c.bench_function(&format!("C2 spline track sample, {n} keys"), |b| {
            let mut i = 0;
            b.iter(|| {
                i = (i + 1) & 1023;
                black_box(black_box(&track).sample(ts[i]))
            })
        });
    }
}

/// Construction of the minimal-acceleration spline (the Gauss–Newton solve from the C2 spline).
fn construction(c: &mut Criterion) {
    let mut group = c.benchmark_group("minimal-acceleration construction");
    group.sample_size(10);
    for n in [10usize, 100, 1000] {
        let (times, ks) = keys(n);
        group.bench_function(format!("{n} keys"), |b| {
            b.iter(|| black_box(MinimalAccelerationSpline::new(&times, &ks).unwrap()))
        });
    }
    group.finish();
}

criterion_group! {
    name = construct;
    config = Criterion::default().measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_millis(200));
    targets = construction
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches, construct);
