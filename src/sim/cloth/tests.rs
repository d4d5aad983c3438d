//! The cloth's checks: the catenary, stability at one step per frame, the symplectic limit,
//! pins on an anchor, collisions, determinism.

use std::sync::Arc;

use glam::{DAffine3, DQuat, DVec3};

use super::bake::{Schedule, bake, substeps_needed};
use super::pcg::{BlockMatrix, Filter, Pcg};
use super::step::{Surroundings, symplectic_limit};
use super::*;
use crate::sim::collide::Collider;

const G: DVec3 = DVec3::new(0.0, -9.81, 0.0);

fn free() -> Surroundings<'static> {
    Surroundings {
        gravity: G,
        colliders: &[],
        obstacles: &[],
    }
}

fn schedule(step: f64, fps: f64, frames: usize) -> Schedule {
    Schedule {
        step,
        interval: 1.0 / fps,
        first: 0,
        count: frames,
    }
}

/// The catenary `y = a cosh((x − S/2)/a) − a cosh(S/2a)` through `(0, 0)` and `(S, 0)` of
/// length `L`: `a` solves `2a sinh(S/2a) = L` (bisection on `ln a`).
fn catenary_parameter(span: f64, length: f64) -> f64 {
    let excess = |a: f64| 2.0 * a * (span / (2.0 * a)).sinh() - length;
    let (mut lo, mut hi) = (1e-3 * span, 1e3 * span);
    assert!(excess(lo) > 0.0 && excess(hi) < 0.0);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if excess(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * hi).sqrt()
}

fn rope(segments: u32, span: f64, length: f64, ea: f64) -> Cloth {
    let mut r = Cloth::rope(
        length,
        segments,
        Some(span),
        0.2,
        Stiffness {
            stretch: ea,
            shear: 0.0,
            bend: 0.0,
        },
        DAffine3::IDENTITY,
    )
    .unwrap();
    r.pins = vec![0, segments];
    r.damping = 0.002;
    r.air_damping = 1.0;
    r
}

#[test]
fn a_pinned_rope_at_rest_lies_on_the_catenary_of_its_length() {
    let (span, length) = (2.0, 2.6);
    let r = rope(60, span, length, 2.0e4);
    let baked = bake(&r, free(), schedule(1.0 / 240.0, 24.0, 24 * 12 + 1)).unwrap();
    let last = baked.sample(baked.len() - 1);
    assert!(*baked.kinetic_energy.last().unwrap() < 1e-7);
    let a = catenary_parameter(span, length);
    let curve = |x: f64| a * ((x - 0.5 * span) / a).cosh() - a * (0.5 * span / a).cosh();
    // The distance of every particle to the curve (densely sampled), against the span.
    let dense: Vec<DVec3> = (0..=20_000)
        .map(|k| {
            let x = span * k as f64 / 20_000.0;
            DVec3::new(x, curve(x), 0.0)
        })
        .collect();
    let worst = last
        .iter()
        .map(|p| {
            dense
                .iter()
                .map(|q| q.distance(*p))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    assert!(
        worst < 0.01 * span,
        "the rope is {:.3} % of the span from the catenary",
        100.0 * worst / span
    );
    // The sag is the catenary's (not the V it started as).
    let sag = -last[30].y;
    let expected = -curve(0.5 * span);
    assert!((sag - expected).abs() < 0.01 * span, "{sag} vs {expected}");
    let v_depth = (0.25 * (length * length - span * span)).sqrt();
    assert!((sag - v_depth).abs() > 0.05, "still the initial V: {sag}");
}

#[test]
fn a_slack_rope_that_is_too_soft_misses_the_catenary() {
    // The same check fails for a rope that stretches: it is not vacuous.
    let (span, length) = (2.0, 2.6);
    let r = rope(60, span, length, 20.0);
    let baked = bake(&r, free(), schedule(1.0 / 240.0, 24.0, 24 * 8)).unwrap();
    let last = baked.sample(baked.len() - 1);
    let a = catenary_parameter(span, length);
    let expected = a * (0.5 * span / a).cosh() - a;
    assert!((-last[30].y - expected).abs() > 0.02 * span);
}

/// A horizontal `n × n` sheet 2 m wide, 1.4 m up, with the drape scene's coefficients
/// (springs scaled by `stretch / 1000`).
fn sheet(n: u32, stretch: f64) -> Cloth {
    let world_from_object = DAffine3::from_rotation_translation(
        DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2),
        DVec3::new(0.0, 1.4, 0.0),
    );
    let mut c = Cloth::grid(
        [2.0, 2.0],
        [n, n],
        0.2,
        Stiffness {
            stretch,
            shear: 0.5 * stretch,
            bend: 0.01 * stretch,
        },
        world_from_object,
    )
    .unwrap();
    c.damping = 0.001;
    c.air_damping = 0.1;
    c.thickness = 0.01;
    c.friction = 0.5;
    c
}

/// The drape's colliders: a ball of radius 0.45 on the floor.
fn ball_and_floor() -> [Collider; 2] {
    [
        Collider::Sphere {
            centre: DVec3::new(0.0, 0.45, 0.0),
            radius: 0.45,
        },
        Collider::plane(DVec3::ZERO, DVec3::Y).unwrap(),
    ]
}

#[test]
fn implicit_euler_at_one_step_per_frame_drapes_stably_over_a_sphere() {
    let cloth = sheet(25, 1000.0);
    let colliders = ball_and_floor();
    let around = Surroundings {
        gravity: G,
        colliders: &colliders,
        obstacles: &[],
    };
    let frames = 24 * 4;
    let baked = bake(&cloth, around, schedule(1.0 / 24.0, 24.0, frames)).unwrap();
    assert_eq!(baked.step, 1.0 / 24.0);
    assert_eq!(baked.substeps, 1);
    // No particle is faster than a free fall from the start to the floor.
    let bound = (2.0 * 9.81 * 1.4f64).sqrt();
    let fastest = baked.max_speed.iter().cloned().fold(0.0, f64::max);
    assert!(fastest < bound, "{fastest} m/s against {bound}");
    // Energy bounded (by the potential energy released) and decaying to rest.
    let mass: f64 = cloth.masses.iter().sum();
    let released = mass * 9.81 * 1.4;
    assert!(baked.kinetic_energy.iter().all(|&e| e < released));
    // Decaying: the last second keeps under 5 % of the peak (what is left is the contacts'
    // jitter at one step per frame: particles of the folds flickering in and out of contact).
    let peak = baked.kinetic_energy.iter().cloned().fold(0.0, f64::max);
    let tail = &baked.kinetic_energy[frames - 24..];
    assert!(
        tail.iter().all(|&e| e < 0.05 * peak),
        "{tail:?} against {peak}"
    );
    let slow = baked.max_speed[frames - 24..]
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    assert!(slow < 1.0, "{slow} m/s in the last second");
    // Nothing inside the sphere or the floor by more than 1 % of the thickness.
    for k in 0..baked.len() {
        for p in baked.sample(k) {
            for c in &colliders {
                assert!(c.distance(*p).0 >= 0.99 * cloth.thickness);
            }
        }
    }
    // The sheet hangs over the sphere: its middle on top, its corners below it.
    let last = baked.sample(frames - 1);
    let middle = last[12 + 25 * 12];
    assert!(
        middle.distance(DVec3::new(0.0, 0.91, 0.0)) < 0.1,
        "{middle}"
    );
    assert!((colliders[0].distance(middle).0 - cloth.thickness).abs() < 1e-3);
    assert!(last[0].y < 0.02, "{}", last[0]);
}

#[test]
fn symplectic_euler_needs_its_substeps_and_blows_up_without_them() {
    let mut cloth = sheet(12, 1000.0);
    cloth.integrator = ClothIntegrator::SymplecticEuler;
    let h = 1.0 / 24.0;
    let limit = symplectic_limit(&cloth);
    let needed = substeps_needed(&cloth, h);
    assert!(needed > 1 && (h / needed as f64) <= limit);
    // With the needed count it runs (and the bake picks it by itself).
    let baked = bake(&cloth, free(), schedule(h, 24.0, 24)).unwrap();
    assert_eq!(baked.substeps as u64, needed);
    assert!(baked.max_speed.iter().all(|&s| s < 10.0));
    // Asking for fewer is refused before running.
    cloth.substeps = Some((needed / 2) as u32);
    let e = bake(&cloth, free(), schedule(h, 24.0, 24)).unwrap_err();
    assert!(matches!(e, ClothError::Unstable { needed: n, .. } if n == needed));
    // And the refusal is right: run at 70 % of the limit's step count by hand, it explodes.
    // (A free-falling sheet at rest has nothing to amplify: it is nudged by a micrometre.)
    let run = |sub: u64| {
        let mut stepper = super::step::Stepper::new(&cloth, free());
        let mut state = stepper.initial();
        for (i, x) in state.x.iter_mut().enumerate() {
            x.y += 1e-6 * ((i * 7919 % 13) as f64);
        }
        let hs = h / sub as f64;
        for k in 1..=24 * sub {
            stepper.step(&mut state, hs, k as f64 * hs);
        }
        state
    };
    let state = run((0.7 * needed as f64) as u64);
    let blown = !state.v.iter().all(|v| v.is_finite()) || state.max_speed() > 1e3;
    assert!(blown, "stable at 70 %: {}", state.max_speed());
    // At the count it needs, the nudged sheet falls as a sheet: after 1 s under gravity and
    // air damping a, at (g / a)(1 − e^{−a}).
    let state = run(needed);
    let a = cloth.air_damping;
    let expected = 9.81 / a * (1.0 - (-a).exp());
    assert!(
        (state.max_speed() - expected).abs() < 0.05,
        "{}",
        state.max_speed()
    );
}

#[test]
fn the_bound_is_the_chain_s_exact_limit() {
    // A free chain of equal masses and springs: ω_max² → 4k/m, so the bound 2/ω_max is
    // √(m/k) for no damping.
    let mut r = rope(200, 1.0, 1.0, 100.0);
    r.pins.clear();
    r.damping = 0.0;
    r.air_damping = 0.0;
    let m = r.masses[1];
    let k = r.springs[0].k;
    assert!((symplectic_limit(&r) - (m / k).sqrt()).abs() < 1e-12 * (m / k).sqrt());
}

#[test]
fn pins_follow_their_anchor_and_frames_are_step_boundaries() {
    let mut c = sheet(8, 2000.0);
    c.pins = vec![0, 7];
    let anchor: AnchorFn = Arc::new(|t: f64| {
        DAffine3::from_rotation_translation(
            DQuat::from_rotation_y(t),
            DVec3::new(0.5 * t, 0.0, 0.0),
        )
    });
    c.anchor = Some(anchor.clone());
    let baked = bake(&c, free(), schedule(1.0 / 100.0, 24.0, 49)).unwrap();
    assert_eq!(baked.step, 1.0 / 120.0); // 5 steps per frame
    for k in [0usize, 24, 48] {
        let t = k as f64 / 24.0;
        let moved = anchor(t) * anchor(0.0).inverse();
        for p in [0usize, 7] {
            let want = moved.transform_point3(c.positions[p]);
            assert!(baked.sample(k)[p].distance(want) < 1e-12);
        }
    }
}

#[test]
fn a_bake_is_the_same_bits_every_time_and_later_frames_extend_earlier_ones() {
    let c = sheet(10, 3000.0);
    let a = bake(&c, free(), schedule(1.0 / 48.0, 24.0, 30)).unwrap();
    let b = bake(&c, free(), schedule(1.0 / 48.0, 24.0, 30)).unwrap();
    assert_eq!(a, b);
    let later = bake(
        &c,
        free(),
        Schedule {
            first: 20,
            count: 10,
            ..schedule(1.0 / 48.0, 24.0, 0)
        },
    )
    .unwrap();
    assert_eq!(later.sample(0), a.sample(20));
    assert_eq!(later.sample(9), a.sample(29));
}

#[test]
fn the_conjugate_gradient_solves_a_filtered_system() {
    // A 3-particle chain: solve, then check A x = b on the free rows and x = z on the fixed.
    let s = |a, b| springs::Spring {
        a,
        b,
        rest: 1.0,
        k: 1.0,
        kind: SpringKind::Stretch,
    };
    let c = Cloth::with_geometry(
        vec![DVec3::ZERO, DVec3::X * 1.2, DVec3::new(2.0, 0.5, 0.0)],
        vec![1.0; 3],
        vec![s(0, 1), s(1, 2)],
        Vec::new(),
    );
    let mut m = BlockMatrix {
        diagonal: vec![glam::DMat3::IDENTITY; 3],
        pairs: vec![(0, 1), (1, 2)],
        off: vec![glam::DMat3::ZERO; 2],
    };
    for (si, sp) in c.springs.iter().enumerate() {
        let (_, k, _) = springs::evaluate(
            sp,
            c.positions[sp.a as usize],
            c.positions[sp.b as usize],
            DVec3::ZERO,
            DVec3::ZERO,
            0.0,
        );
        m.diagonal[sp.a as usize] += k;
        m.diagonal[sp.b as usize] += k;
        m.off[si] = -k;
    }
    let b = vec![
        DVec3::new(1.0, 2.0, 3.0),
        DVec3::new(-1.0, 0.5, 0.0),
        DVec3::ONE,
    ];
    // Particle 2 pinned, particle 1 held along y (a contact whose normal is y).
    let filters = [Filter::Free, Filter::Normal(DVec3::Y), Filter::Fixed];
    let mut x = vec![
        DVec3::ZERO,
        DVec3::new(0.0, 0.7, 0.0),
        DVec3::new(0.3, 0.0, -0.2),
    ];
    let solve = Pcg::new(3).solve(&m, &b, &filters, &mut x, 1e-14, 100);
    assert!(solve.iterations <= 9, "{solve:?}");
    let mut y = vec![DVec3::ZERO; 3];
    m.mul(&x, &mut y);
    assert!(y[0].distance(b[0]) < 1e-12, "{} vs {}", y[0], b[0]);
    // Free directions of particle 1 solve their rows; its y is prescribed.
    assert!((y[1].x - b[1].x).abs() < 1e-12 && (y[1].z - b[1].z).abs() < 1e-12);
    assert_eq!(x[1].y, 0.7);
    assert_eq!(x[2], DVec3::new(0.3, 0.0, -0.2));
}

#[test]
fn bad_sheets_name_their_field() {
    let k = Stiffness {
        stretch: 1.0,
        shear: 1.0,
        bend: 0.0,
    };
    let grid = |res, k| Cloth::grid([1.0, 1.0], res, 0.1, k, DAffine3::IDENTITY);
    assert_eq!(grid([1, 1], k).unwrap_err().field(), Some("resolution"));
    assert_eq!(grid([2, 1], k).unwrap_err().field(), Some("resolution"));
    let zero = Stiffness { stretch: 0.0, ..k };
    assert_eq!(grid([4, 4], zero).unwrap_err().field(), Some("stretch"));
    let negative = Stiffness { shear: -1.0, ..k };
    assert_eq!(grid([4, 4], negative).unwrap_err().field(), Some("shear"));
    let mut c = grid([4, 4], k).unwrap();
    c.pins = vec![16];
    assert_eq!(c.validate().unwrap_err().field(), Some("pinned"));
    assert_eq!(
        grid_pin("left", 4, 3).unwrap(),
        vec![[0, 0], [0, 1], [0, 2]]
    );
    assert_eq!(grid_pin("bottom-right", 4, 3).unwrap(), vec![[3, 2]]);
    assert!(grid_pin("middle", 4, 3).is_none());
}

#[test]
fn wind_pushes_a_hanging_sheet_downwind() {
    let mut c = Cloth::grid(
        [1.0, 0.6],
        [10, 6],
        0.2,
        Stiffness {
            stretch: 2000.0,
            shear: 1000.0,
            bend: 10.0,
        },
        DAffine3::IDENTITY,
    )
    .unwrap();
    c.pins = grid_pin("left", 10, 6)
        .unwrap()
        .iter()
        .map(|[i, j]| i + 10 * j)
        .collect();
    c.air_damping = 0.5;
    c.wind = Some(Wind {
        velocity: Arc::new(|_, _| DVec3::new(0.0, 0.0, 5.0)),
        drag: 1.0,
    });
    let baked = bake(&c, free(), schedule(1.0 / 240.0, 24.0, 48)).unwrap();
    let last = baked.sample(47);
    let mean_z: f64 = last.iter().map(|p| p.z).sum::<f64>() / last.len() as f64;
    assert!(mean_z > 0.05, "{mean_z}");
}

/// The drape comes to rest: with the contact impulse's sign wrong (resting contacts released)
/// and particles moved out of the sphere at each step's end, the sheet kept 5 to 15 mJ of
/// jitter for as long as it ran (0.5 to 0.7 m/s at 20 s).
#[test]
fn a_draped_sheet_comes_to_rest() {
    let cloth = sheet(25, 1000.0);
    let colliders = ball_and_floor();
    let around = Surroundings {
        gravity: G,
        colliders: &colliders,
        obstacles: &[],
    };
    let frames = 24 * 10;
    let baked = bake(&cloth, around, schedule(1.0 / 24.0, 24.0, frames)).unwrap();
    let peak = baked.kinetic_energy.iter().cloned().fold(0.0, f64::max);
    let last = &baked.kinetic_energy[frames - 24..];
    let slow = baked.max_speed[frames - 24..]
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    println!(
        "drape at 9-10 s: fastest {slow:.2e} m/s, kinetic energy ≤ {:.2e} J (peak {peak:.3} J)",
        last.iter().cloned().fold(0.0, f64::max)
    );
    assert!(slow < 1e-3, "{slow} m/s");
    assert!(last.iter().all(|&e| e < 1e-6 * peak), "{last:?}");
}
