//! Tests of the particle systems: exact flight with and without drag, bounces that come to rest
//! on the floor, the live ranges, the cone, determinism across sample rates, and bad input.

use glam::{DAffine3, DVec3};

use super::*;

fn emitter() -> Emitter {
    Emitter {
        count: 1,
        radius: 0.05,
        seed: 1,
        birth: Birth::Burst,
        lifetime: f64::INFINITY,
        region: Region::Point,
        world_from_emitter: DAffine3::from_translation(DVec3::new(0.0, 1.0, 0.0)),
        direction: DVec3::X,
        spread: 0.0,
        speed: [2.0, 2.0],
        drag: 0.0,
        restitution: 0.5,
        friction: 0.0,
    }
}

const G: DVec3 = DVec3::new(0.0, -9.81, 0.0);

fn frames(fps: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| k as f64 / fps).collect()
}

#[test]
fn free_flight_is_the_exact_parabola() {
    let e = emitter();
    let times = frames(24.0, 10);
    let b = bake(&e, 1.0 / 240.0, G, &[], &times).unwrap();
    for (k, &t) in times.iter().enumerate() {
        let (first, p) = b.live(k);
        assert_eq!((first, p.len()), (0, 1));
        let want = DVec3::new(2.0 * t, 1.0 - 0.5 * 9.81 * t * t, 0.0);
        let got = DVec3::from_array(p[0].map(f64::from));
        assert!((got - want).length() < 1e-6, "{t}: {got} {want}");
    }
}

#[test]
fn linear_drag_is_exact_too() {
    let mut e = emitter();
    e.drag = 0.7;
    let times = frames(10.0, 21);
    let b = bake(&e, 1.0 / 240.0, G, &[], &times).unwrap();
    let k = 0.7;
    for (i, &t) in times.iter().enumerate() {
        let v0 = DVec3::new(2.0, 0.0, 0.0);
        let v_inf = G / k;
        let want =
            DVec3::new(0.0, 1.0, 0.0) + v_inf * t + (v0 - v_inf) * (1.0 - (-k * t).exp()) / k;
        let got = DVec3::from_array(b.live(i).1[0].map(f64::from));
        assert!(
            (got - want).length() < 1e-5 * (1.0 + want.length()),
            "{t}: {got} {want}"
        );
    }
}

#[test]
fn bounces_come_to_rest_on_the_floor() {
    let mut e = emitter();
    e.count = 200;
    e.spread = 0.5;
    e.speed = [0.5, 3.0];
    e.friction = 0.3;
    let floor = Collider::plane(DVec3::ZERO, DVec3::Y).unwrap();
    let times = frames(24.0, 24 * 8);
    let b = bake(&e, 1.0 / 240.0, G, &[floor], &times).unwrap();
    for k in 0..times.len() {
        for p in b.live(k).1 {
            assert!(p[1] >= 0.05 - 1e-6, "sample {k}: {p:?}");
        }
    }
    // After 8 s they all lie on it, still.
    let last = b.live(times.len() - 1).1;
    let before = b.live(times.len() - 2).1;
    for (p, q) in last.iter().zip(before) {
        assert!((p[1] - 0.05).abs() < 1e-6, "{p:?}");
        assert!((p[0] - q[0]).abs() < 1e-6 && (p[2] - q[2]).abs() < 1e-6);
    }
}

#[test]
fn live_particles_are_a_range_of_ids() {
    let mut e = emitter();
    e.count = 100;
    e.birth = Birth::Rate(10.0);
    e.lifetime = 1.0;
    assert_eq!(e.live_range(0.0), (0, 1));
    assert_eq!(e.live_range(2.05), (11, 21));
    assert_eq!(e.live_range(100.0), (100, 100));
    let times = [0.0, 0.5, 2.05, 50.0];
    let b = bake(&e, 1.0 / 240.0, G, &[], &times).unwrap();
    assert_eq!(b.live(2).0, 11);
    assert_eq!(b.live(2).1.len(), 10);
    assert_eq!(b.live(3).1.len(), 0);
    assert_eq!(b.live(99).1.len(), 0); // clamped to the last sample
}

#[test]
fn the_cone_and_the_speeds_stay_in_their_ranges() {
    let mut e = emitter();
    e.count = 5000;
    e.direction = DVec3::new(0.0, 1.0, 1.0);
    e.spread = 20f64.to_radians();
    e.speed = [1.0, 4.0];
    e.region = Region::Disc { radius: 0.3 };
    let axis = e.direction.normalize();
    let mut widest = 0.0f64;
    for k in 0..e.count {
        let (x, v) = e.birth_state(k);
        let angle = v.normalize().dot(axis).clamp(-1.0, 1.0).acos();
        widest = widest.max(angle);
        assert!(angle <= e.spread + 1e-12);
        assert!((1.0..=4.0).contains(&v.length()));
        let local = x - DVec3::Y;
        assert!(local.y.abs() < 1e-12 && local.length() <= 0.3 + 1e-12);
    }
    assert!(widest > 0.95 * e.spread);
}

#[test]
fn the_paths_do_not_depend_on_the_sample_rate() {
    let mut e = emitter();
    e.count = 300;
    e.birth = Birth::Rate(100.0);
    e.spread = 1.0;
    e.speed = [1.0, 5.0];
    e.drag = 0.2;
    let floor = Collider::plane(DVec3::ZERO, DVec3::Y).unwrap();
    let a = bake(
        &e,
        1.0 / 240.0,
        G,
        std::slice::from_ref(&floor),
        &frames(24.0, 73),
    )
    .unwrap();
    let b = bake(
        &e,
        1.0 / 240.0,
        G,
        std::slice::from_ref(&floor),
        &frames(30.0, 91),
    )
    .unwrap();
    // t = 1, 2, 3 s are frames 24k and 30k.
    for s in 1..=3 {
        assert_eq!(a.live(24 * s), b.live(30 * s));
    }
    assert_eq!(
        a,
        bake(&e, 1.0 / 240.0, G, &[floor], &frames(24.0, 73)).unwrap()
    );
}

/// A change that makes an emitter invalid.
type Change = fn(&mut Emitter);

#[test]
fn bad_input_names_the_field() {
    let cases: [(Change, &str); 12] = [
        (|e| e.count = 0, "count"),
        (|e| e.count = MAX_PARTICLES + 1, "count"),
        (|e| e.lifetime = -1.0, "lifetime"),
        (|e| e.birth = Birth::Rate(0.0), "rate"),
        (|e| e.spread = 4.0, "spread_deg"),
        (|e| e.speed = [3.0, 1.0], "speed"),
        (|e| e.direction = DVec3::ZERO, "direction"),
        (|e| e.drag = -1.0, "drag"),
        (|e| e.restitution = 1.5, "restitution"),
        (|e| e.friction = f64::NAN, "friction"),
        (|e| e.radius = 0.0, "radius"),
        (|e| e.region = Region::Disc { radius: -1.0 }, "shape"),
    ];
    for (change, want) in cases {
        let mut e = emitter();
        change(&mut e);
        let err = bake(&e, 0.01, G, &[], &[0.0]).unwrap_err();
        assert_eq!(err.field(), Some(want), "{err}");
    }
    let mut e = emitter();
    e.count = MAX_PARTICLES;
    let many = frames(24.0, 200);
    assert!(matches!(
        bake(&e, 0.01, G, &[], &many),
        Err(ParticleError::TooManySamples { .. })
    ));
    assert_eq!(
        bake(&emitter(), 0.0, G, &[], &[0.0]),
        Err(ParticleError::Step(0.0))
    );
    assert_eq!(
        bake(&emitter(), 0.01, G, &[], &[1.0, 0.5]),
        Err(ParticleError::Times)
    );
}
