//! The rigid-body core against analytic solutions: the Dzhanibekov flip times (Jacobi elliptic
//! period), the conservation figures of each integrator, the symmetric top's precession rate,
//! the ball drop's exact piecewise parabola with its apex heights `h e²ⁿ` and its rest at
//! `y = r`, a box coming to rest on a face, determinism and the typed errors.
//!
//! `cargo test --release --test sim -- --nocapture` prints the measured figures.

use std::f64::consts::PI;
use std::sync::Arc;
use std::time::Instant;

use glam::{DQuat, DVec3};
use inbetween::sim::collide::{Collider, ColliderError, CollisionShape};
use inbetween::sim::inertia::Solid;
use inbetween::sim::rigid::{Integrator, RigidState, rotate_free};
use inbetween::sim::track::BodyTrack;
use inbetween::sim::world::{Body, MAX_STEP, SimError, World};

const H: f64 = 1.0 / 240.0;

/// The complete elliptic integral of the first kind `K(k)` by the arithmetic-geometric mean.
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0, (1.0 - k * k).sqrt());
    for _ in 0..30 {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    PI / (2.0 * a)
}

/// The Dzhanibekov setup of issue 15: I = (1, 2, 3), ω0 = (0, 2π, 0.02π), identity.
fn tbar(integrator: Integrator) -> World {
    let mut w = World::new();
    w.gravity = DVec3::ZERO;
    let mut b = Body::new(1.0, DVec3::new(1.0, 2.0, 3.0));
    b.integrator = integrator;
    b.angular_velocity = DVec3::new(0.0, 2.0 * PI, 0.02 * PI);
    w.bodies.push(b);
    w
}

/// The first flip time and the interval between flips, analytic (Landau & Lifshitz,
/// "Mechanics", §37: for L² > 2E I₂, ω₂ ∝ sn(ω_p t + K, k)).
fn dzhanibekov_analytic() -> (f64, f64) {
    let i = [1.0, 2.0, 3.0];
    let w = [0.0, 2.0 * PI, 0.02 * PI];
    let l2: f64 = (0..3).map(|k| (i[k] * w[k]).powi(2)).sum();
    let e2: f64 = (0..3).map(|k| i[k] * w[k] * w[k]).sum();
    assert!(l2 > e2 * i[1]);
    let wp = ((i[2] - i[1]) * (l2 - e2 * i[0]) / (i[0] * i[1] * i[2])).sqrt();
    let k2 = (i[1] - i[0]) * (e2 * i[2] - l2) / ((i[2] - i[1]) * (l2 - e2 * i[0]));
    let kk = elliptic_k(k2.sqrt());
    // ω₂ is at its maximum at t = 0 (sn = 1, argument K); it changes sign at arguments 2K, 4K…
    (kk / wp, 2.0 * kk / wp)
}

/// The sign changes of the body-frame ω_y, linearly interpolated between samples.
fn flips(track: &BodyTrack) -> Vec<f64> {
    let wy = |k: usize| {
        let s = &track.samples[k];
        (s.orientation.inverse() * s.angular_velocity).y
    };
    let mut out = Vec::new();
    for k in 1..track.samples.len() {
        let (a, b) = (wy(k - 1), wy(k));
        if a.signum() != b.signum() {
            let (ta, tb) = (track.samples[k - 1].t, track.samples[k].t);
            out.push(ta + (tb - ta) * a / (a - b));
        }
    }
    out
}

/// max |ΔE/E| and max |ΔL|/|L| over a track.
fn drift(track: &BodyTrack) -> (f64, f64) {
    let (e0, l0) = (track.kinetic_energy(0), track.angular_momentum(0));
    let mut out = (0.0f64, 0.0f64);
    for k in 0..track.samples.len() {
        out.0 = out.0.max((track.kinetic_energy(k) - e0).abs() / e0);
        out.1 = out
            .1
            .max((track.angular_momentum(k) - l0).length() / l0.length());
    }
    out
}

#[test]
fn dzhanibekov_flips_at_the_analytic_times() {
    let (first, interval) = dzhanibekov_analytic();
    println!(
        "analytic: first flip {first:.6} s, then every {interval:.6} s (period 4K/ω_p = {:.6} s)",
        2.0 * interval
    );
    assert!((first - 1.50012).abs() < 1e-5, "{first}");
    assert!((interval - 3.00024).abs() < 1e-5, "{interval}");
    let tracks = tbar(Integrator::ImplicitMidpoint).bake(10.0).unwrap();
    let got = flips(&tracks[0]);
    println!("implicit midpoint flips: {got:?}");
    assert_eq!(got.len(), 3, "{got:?}");
    for (n, t) in got.iter().enumerate() {
        let want = first + n as f64 * interval;
        assert!((t - want).abs() < H, "flip {n}: {t} vs {want}");
    }
    let (de, dl) = drift(&tracks[0]);
    println!("implicit midpoint over 10 s: max |ΔE/E| = {de:.3e}, max |ΔL|/|L| = {dl:.3e}");
    assert!(de < 1e-10 && dl < 1e-10);
}

#[test]
fn each_integrator_drift_over_ten_seconds() {
    for integrator in Integrator::ALL {
        let tracks = tbar(integrator).bake(10.0).unwrap();
        let (de, dl) = drift(&tracks[0]);
        let last = tracks[0].samples.len() - 1;
        let end = tracks[0].kinetic_energy(last) / tracks[0].kinetic_energy(0) - 1.0;
        println!(
            "{integrator}: max |ΔE/E| = {de:.3e} (at 10 s {end:+.3e}), max |ΔL|/|L| = {dl:.3e}, flips {:?}",
            flips(&tracks[0])
        );
        match integrator {
            Integrator::ImplicitMidpoint => assert!(de < 1e-10 && dl < 1e-10),
            // World L and |L| exactly, the energy bounded.
            Integrator::SymplecticEuler => assert!(dl < 1e-10 && de < 0.05),
            Integrator::ExplicitEuler => assert!(end > 1e-3),
        }
    }
}

#[test]
fn explicit_euler_gains_energy_every_step() {
    let inertia = DVec3::new(1.0, 2.0, 3.0);
    let mut s = RigidState::new(
        DVec3::ZERO,
        DQuat::IDENTITY,
        DVec3::ZERO,
        DVec3::new(0.0, 2.0 * PI, 0.02 * PI),
        inertia,
    );
    let mut e = s.rotational_energy(inertia);
    for step in 0..2400 {
        let (q, pi) = rotate_free(
            Integrator::ExplicitEuler,
            inertia,
            s.orientation,
            s.momentum_body,
            H,
        );
        s.orientation = q;
        s.momentum_body = pi;
        let e1 = s.rotational_energy(inertia);
        assert!(e1 > e, "step {step}: {e1} <= {e}");
        e = e1;
    }
}

#[test]
fn symmetric_top_precesses_at_the_analytic_rate() {
    // I1 = I2 = 1, I3 = 2: the body-frame ω turns about e3 at Ω = (I3 − I1)/I1 ω3.
    let (i1, i3, w3) = (1.0, 2.0, 2.0 * PI);
    let rate = (i3 - i1) / i1 * w3;
    let mut w = World::new();
    w.gravity = DVec3::ZERO;
    let mut b = Body::new(1.0, DVec3::new(i1, i1, i3));
    b.angular_velocity = DVec3::new(0.7, 0.0, w3);
    w.bodies.push(b);
    let track = &w.bake(10.0).unwrap()[0];
    // Unwrapped phase of (ω1, ω2) in the body frame.
    let mut phase = 0.0;
    let mut prev = 0.0;
    for s in &track.samples[1..] {
        let wb = s.orientation.inverse() * s.angular_velocity;
        let a = wb.y.atan2(wb.x);
        let mut d = a - prev;
        d -= (d / (2.0 * PI)).round() * 2.0 * PI;
        phase += d;
        prev = a;
    }
    let t = track.samples.last().unwrap().t;
    let measured = phase / t;
    let err = (measured - rate).abs() / rate;
    // The midpoint rule turns by 2 atan(hΩ/2) per step instead of hΩ: (hΩ)²/12 relative.
    let expected = 1.0 - 2.0 * (H * rate / 2.0).atan() / (H * rate);
    println!(
        "symmetric top: Ω = {rate:.9} rad/s, measured {measured:.9}, relative error {err:.3e} (midpoint's (hΩ)²/12 = {expected:.3e})"
    );
    assert!(err < 1e-4);
    assert!((err - expected).abs() < 1e-7);
}

const G: f64 = 9.81;
const R: f64 = 0.1;

fn ball_world(height: f64, vx: f64, friction: f64) -> World {
    let mut w = World::new();
    w.colliders
        .push(Collider::plane(DVec3::ZERO, DVec3::Y).unwrap());
    let mut b = Body::new(
        1.0,
        Solid::Sphere { radius: R }.principal_moments(1.0).unwrap(),
    );
    b.shape = Some(CollisionShape::Sphere { radius: R });
    b.position = DVec3::new(0.0, height + R, 0.0);
    b.velocity = DVec3::new(vx, 0.0, 0.0);
    b.restitution = 0.8;
    b.friction = friction;
    w.bodies.push(b);
    w
}

/// The exact bounce: impact times, and the apexes, under the bake's rest rule (an outgoing
/// speed below g h rests).
struct Bounce {
    impacts: Vec<(f64, f64)>, // (time, outgoing speed)
    rest: f64,
}

fn exact_bounce(height: f64, e: f64) -> Bounce {
    let mut t = (2.0 * height / G).sqrt();
    let mut v = G * t;
    let mut impacts = Vec::new();
    loop {
        let out = e * v;
        if out < G * H {
            impacts.push((t, 0.0));
            return Bounce { impacts, rest: t };
        }
        impacts.push((t, out));
        t += 2.0 * out / G;
        v = out;
    }
}

/// The exact height of the centre at `t`.
fn exact_y(b: &Bounce, height: f64, t: f64) -> f64 {
    if t <= b.impacts[0].0 {
        return R + height - 0.5 * G * t * t;
    }
    if t >= b.rest {
        return R;
    }
    let k = b.impacts.iter().rposition(|(ti, _)| *ti <= t).unwrap();
    let (ti, v) = b.impacts[k];
    let s = t - ti;
    R + v * s - 0.5 * G * s * s
}

#[test]
fn dropped_and_thrown_balls_follow_the_exact_parabolas_and_rest_at_r() {
    let height = 1.0;
    let b = exact_bounce(height, 0.8);
    println!(
        "ball: {} bounces, rests at t = {:.6} s (the real ball: {:.6} s)",
        b.impacts.len(),
        b.rest,
        (2.0 * height / G).sqrt() * (1.0 + 2.0 * 0.8 / 0.2)
    );
    for vx in [0.0, 1.5] {
        let t_end = 6.0;
        let start = Instant::now();
        let track = &ball_world(height, vx, 0.0).bake(t_end).unwrap()[0];
        let cost = start.elapsed();
        let mut worst = 0.0f64;
        for f in 0..=(t_end * 120.0) as usize {
            let t = f as f64 / 120.0;
            let (p, _) = track.sample(t);
            let want = DVec3::new(vx * t, exact_y(&b, height, t), 0.0);
            worst = worst.max((p - want).length());
        }
        println!("ball vx = {vx}: max error at 120 fps {worst:.3e} m; bake of {t_end} s: {cost:?}");
        assert!(worst < 1e-6, "{worst}");
        // Apexes h e^(2n).
        for (n, (ti, v)) in b.impacts.iter().enumerate() {
            if *v == 0.0 {
                break;
            }
            let apex = ti + v / G;
            let (p, _) = track.sample(apex);
            let want = height * 0.8f64.powi(2 * (n as i32 + 1));
            assert!(
                ((p.y - R) - want).abs() <= 1e-9 * want,
                "apex {n}: {} vs {want}",
                p.y - R
            );
        }
        // At rest: exactly at r, at every sample and between them.
        for s in track.samples.iter().filter(|s| s.t > b.rest + H) {
            assert_eq!(s.position.y, R, "t = {}", s.t);
            assert_eq!(s.velocity.y, 0.0);
        }
        for f in 0..100 {
            let t = b.rest + 0.1 + f as f64 * 0.01234;
            assert_eq!(track.sample(t).0.y, R);
        }
    }
}

#[test]
fn friction_turns_the_slide_into_rolling() {
    // With μ = 0.3 the thrown ball's bounces and rest slide it less and less: it ends rolling
    // without slipping (no rolling resistance, so it rolls on), at y = r.
    let track = &ball_world(1.0, 1.5, 0.3).bake(8.0).unwrap()[0];
    let last = track.samples.last().unwrap();
    let r = DVec3::new(0.0, -R, 0.0);
    let slip = last.velocity + last.angular_velocity.cross(r);
    println!(
        "ball with μ = 0.3: final vx = {:.6} m/s, slip {:.3e} m/s",
        last.velocity.x,
        slip.length()
    );
    assert!(slip.length() < 1e-9);
    assert!(last.velocity.x > 0.1 && last.velocity.x < 1.5);
    assert_eq!(last.position.y, R);
    // μ = 0: it slides on at 1.5 m/s.
    let track = &ball_world(1.0, 1.5, 0.0).bake(8.0).unwrap()[0];
    assert_eq!(track.samples.last().unwrap().velocity.x, 1.5);
}

fn box_vertices(p: DVec3, q: DQuat, h: DVec3) -> impl Iterator<Item = DVec3> {
    (0..8).map(move |i| {
        let s = |b: usize| if i & (1 << b) != 0 { 1.0 } else { -1.0 };
        p + q * DVec3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z)
    })
}

#[test]
fn a_dropped_box_comes_to_rest_on_a_face() {
    let h = DVec3::new(0.3, 0.1, 0.2);
    let mut w = World::new();
    w.colliders
        .push(Collider::plane(DVec3::ZERO, DVec3::Y).unwrap());
    let mut b = Body::new(
        2.0,
        Solid::Box { half_extents: h }
            .principal_moments(2.0)
            .unwrap(),
    );
    b.shape = Some(CollisionShape::Box { half_extents: h });
    b.position = DVec3::new(0.0, 1.0, 0.0);
    b.orientation = DQuat::from_axis_angle(DVec3::new(1.0, 0.3, 0.5).normalize(), 0.6);
    b.angular_velocity = DVec3::new(1.0, 2.0, -0.5);
    b.velocity = DVec3::new(0.5, 0.0, 0.0);
    b.restitution = 0.4;
    b.friction = 0.5;
    w.bodies.push(b);
    let start = Instant::now();
    let track = &w.bake(6.0).unwrap()[0];
    let cost = start.elapsed();
    let mut lowest = f64::INFINITY;
    for s in &track.samples {
        for v in box_vertices(s.position, s.orientation, h) {
            lowest = lowest.min(v.y);
        }
    }
    let mut lowest_frames = f64::INFINITY;
    for f in 0..=720 {
        let (p, q) = track.sample(f as f64 / 120.0);
        for v in box_vertices(p, q, h) {
            lowest_frames = lowest_frames.min(v.y);
        }
    }
    let last = track.samples.last().unwrap();
    // Which body axis points down, and how far from vertical it is.
    let down = (0..3)
        .map(|k| (last.orientation * DVec3::AXES[k]).y.abs())
        .fold(0.0f64, f64::max);
    let tilt = down.min(1.0).acos();
    println!(
        "box: lowest vertex {lowest:.3e} m at samples, {lowest_frames:.3e} m at 120 fps frames; final tilt {tilt:.3e} rad, centre y {:.9} m, speed {:.3e}; bake of 6 s {cost:?}",
        last.position.y,
        last.velocity.length()
    );
    assert!(lowest > -1e-9, "{lowest}");
    assert!(lowest_frames > -1e-3, "{lowest_frames}");
    assert!(tilt < 1e-3, "{tilt}");
    assert_eq!(last.velocity, DVec3::ZERO);
    // Resting on one of its faces: the centre at that half extent.
    let rest = [h.x, h.y, h.z]
        .into_iter()
        .map(|e| (last.position.y - e).abs())
        .fold(f64::INFINITY, f64::min);
    assert!(rest < 1e-4, "{}", last.position.y);
}

#[test]
fn bakes_are_bit_identical() {
    let mut w = ball_world(1.0, 1.5, 0.3);
    let mut spin = tbar(Integrator::ImplicitMidpoint).bodies.remove(0);
    spin.force = Some(Arc::new(|t: f64| DVec3::new(t.sin(), 0.0, 0.0)));
    spin.linear_drag = 0.1;
    spin.quadratic_drag = 0.05;
    w.bodies.push(spin);
    let a = w.bake(3.0).unwrap();
    let b = w.bake(3.0).unwrap();
    assert_eq!(a, b);
    for (x, y) in a.iter().zip(&b) {
        for (s, t) in x.samples.iter().zip(&y.samples) {
            assert_eq!(
                s.position.to_array().map(f64::to_bits),
                t.position.to_array().map(f64::to_bits)
            );
        }
    }
}

#[test]
fn one_bake_of_ten_seconds_costs() {
    let start = Instant::now();
    let n = 20;
    for _ in 0..n {
        let t = tbar(Integrator::ImplicitMidpoint).bake(10.0).unwrap();
        assert_eq!(t[0].samples.len(), 2401);
    }
    let spin = start.elapsed() / n;
    let start = Instant::now();
    for _ in 0..n {
        ball_world(1.0, 1.5, 0.3).bake(10.0).unwrap();
    }
    let ball = start.elapsed() / n;
    println!("bake of 10 s at 240 Hz: a free spinning body {spin:?}, a bouncing ball {ball:?}");
}

#[test]
fn bad_input_has_typed_errors() {
    let ok = ball_world(1.0, 0.0, 0.5);
    assert!(ok.validate(1.0).is_ok());
    let with = |f: &dyn Fn(&mut World)| {
        let mut w = ok.clone();
        f(&mut w);
        w.bake(1.0).unwrap_err()
    };
    assert!(matches!(with(&|w| w.step = 0.0), SimError::Step(_)));
    assert!(matches!(with(&|w| w.step = f64::NAN), SimError::Step(_)));
    assert!(matches!(
        with(&|w| w.step = 2.0 * MAX_STEP),
        SimError::StepTooLarge(_)
    ));
    assert!(matches!(
        with(&|w| w.gravity.y = f64::INFINITY),
        SimError::Gravity
    ));
    assert!(matches!(ok.bake(-1.0).unwrap_err(), SimError::EndTime(_)));
    assert!(matches!(
        with(&|w| w.step = 1e-9),
        SimError::TooManySteps { .. }
    ));
    let body = |f: &dyn Fn(&mut Body)| with(&|w| f(&mut w.bodies[0]));
    for (e, what) in [
        (body(&|b| b.mass = -1.0), "mass"),
        (body(&|b| b.inertia.y = 0.0), "inertia y"),
        (body(&|b| b.restitution = 1.5), "restitution"),
        (body(&|b| b.friction = -0.1), "friction"),
        (body(&|b| b.linear_drag = -1.0), "linear drag"),
        (body(&|b| b.quadratic_drag = f64::NAN), "quadratic drag"),
        (body(&|b| b.velocity.x = f64::NAN), "velocity"),
        (
            body(&|b| b.orientation = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)),
            "orientation",
        ),
        (
            body(&|b| b.shape = Some(CollisionShape::Sphere { radius: 0.0 })),
            "sphere radius",
        ),
    ] {
        match e {
            SimError::Body {
                index: 0, what: w, ..
            } => assert!(w.starts_with(what), "{w}"),
            other => panic!("{what}: {other:?}"),
        }
    }
    assert!(matches!(
        with(&|w| w.colliders.push(Collider::Sphere {
            centre: DVec3::ZERO,
            radius: -1.0
        })),
        SimError::Collider(ColliderError::NonPositive { index: 1, .. })
    ));
    assert!(matches!(
        Collider::plane(DVec3::ZERO, DVec3::ZERO),
        Err(ColliderError::ZeroNormal { .. })
    ));
    println!("{}", body(&|b| b.mass = -1.0));
}

#[test]
fn balls_bounce_and_rest_on_box_and_mesh_colliders() {
    // The same drop onto the top face of a box collider (y = 0) and onto a mesh floor: the
    // impact is found by sampling and bisection, so the first apex matches h e² to the
    // bisection's rounding, and the ball rests at y = r.
    let mut floor = Vec::new();
    for i in -4..4 {
        for j in -4..4 {
            let (x, z) = (i as f64, j as f64);
            let a = DVec3::new(x, 0.0, z);
            let b = DVec3::new(x + 1.0, 0.0, z);
            let c = DVec3::new(x + 1.0, 0.0, z + 1.0);
            let d = DVec3::new(x, 0.0, z + 1.0);
            floor.push([a, c, b]);
            floor.push([a, d, c]);
        }
    }
    let colliders = [
        Collider::Box {
            centre: DVec3::new(0.0, -0.5, 0.0),
            rotation: DQuat::IDENTITY,
            half_extents: DVec3::new(3.0, 0.5, 3.0),
        },
        Collider::mesh(&floor).unwrap(),
    ];
    let b = exact_bounce(1.0, 0.8);
    for c in colliders {
        let mut w = ball_world(1.0, 0.3, 0.0);
        w.colliders = vec![c];
        let track = &w.bake(6.0).unwrap()[0];
        let (t1, v1) = b.impacts[0];
        let (p, _) = track.sample(t1 + v1 / G);
        let apex = p.y - R;
        assert!((apex - 0.64).abs() < 1e-9, "{apex}");
        let mut worst = 0.0f64;
        for f in 0..=720 {
            let t = f as f64 / 120.0;
            worst = worst.max((track.sample(t).0.y - exact_y(&b, 1.0, t)).abs());
        }
        let last = track.samples.last().unwrap();
        println!(
            "ball on {}: first apex error {:.3e} m, max error {worst:.3e} m, final y − r = {:.3e}",
            match w.colliders[0] {
                Collider::Box { .. } => "a box",
                _ => "a mesh",
            },
            apex - 0.64,
            last.position.y - R
        );
        assert!(worst < 1e-6);
        assert!((last.position.y - R).abs() < 1e-12);
    }
}
