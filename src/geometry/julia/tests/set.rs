//! The slice map, the constructor, the bounding ball, the unit ball of c = 0.

use super::*;

#[test]
fn default_slice_is_the_k_zero_slice() {
    let s = JuliaSlice::default();
    let map = SliceMap::new(s.w0, Q4::from_glam(s.left), Q4::from_glam(s.right));
    let mut rng = Rng(5);
    for _ in 0..100 {
        let p = rng.direction() * rng.range(0.0, 3.0);
        assert_eq!(map.map(p), Q4::new(p.x, p.y, p.z, 0.0));
    }
    let j = julia(THIN, 10);
    assert_eq!(j.slice, map);
}

#[test]
fn turned_slice_is_an_isometry() {
    let s = turned_slice();
    let j = Julia::new(JuliaParams {
        slice: s,
        ..params(THIN, 10)
    })
    .unwrap();
    let map = j.slice;
    let mut rng = Rng(6);
    for _ in 0..1000 {
        let (p, p2) = (rng.direction() * 1.5, rng.direction() * 1.5);
        let q = map.map(p);
        // Directly: left (x + y i + z j + w0 k) right, with glam's (x, y, z, w) order.
        let direct = Q4::from_glam(s.left * Quat::from_xyzw(p.y, p.z, s.w0, p.x) * s.right);
        assert!(
            q.add(direct.scale(-1.0)).norm2().sqrt() < 1e-5,
            "{q:?} vs {direct:?}"
        );
        assert!((q.norm2() - (p.length_squared() + s.w0 * s.w0)).abs() < 1e-5);
        let d = q.add(map.map(p2).scale(-1.0)).norm2().sqrt();
        assert!((d - p.distance(p2)).abs() < 1e-5);
        assert_ne!(q, Q4::new(p.x, p.y, p.z, s.w0)); // really turned
    }
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        assert!(map.axes[a].dot(map.axes[b]).abs() < 1e-6);
    }
}

#[test]
fn new_checks_its_parameters() {
    let good = params(THIN, 10);
    let bad = |p: JuliaParams| Julia::new(p).unwrap_err();
    assert!(matches!(
        bad(JuliaParams {
            c: [0.0, f32::NAN, 0.0, 0.0],
            ..good
        }),
        ShapeError::NonFinite { param: "c", .. }
    ));
    assert!(matches!(
        bad(JuliaParams {
            c: [2e3, 0.0, 0.0, 0.0],
            ..good
        }),
        ShapeError::NotInRange { param: "|c|", .. }
    ));
    for n in [0, MAX_JULIA_ITERATIONS + 1] {
        assert!(matches!(
            bad(JuliaParams {
                iterations: n,
                ..good
            }),
            ShapeError::NotInRange {
                param: "iterations",
                ..
            }
        ));
    }
    for t in [0.0, -1e-3, 1e-6, 2.0, f32::NAN, INF] {
        let e = bad(JuliaParams {
            threshold: t,
            ..good
        });
        assert!(
            matches!(
                e,
                ShapeError::NotInRange {
                    param: "threshold",
                    ..
                } | ShapeError::NonFinite {
                    param: "threshold",
                    ..
                }
            ),
            "{t}: {e}"
        );
    }
    for a in [-1e-3, 2.0, f32::NAN] {
        assert!(
            Julia::new(JuliaParams {
                pixel_angle: a,
                ..good
            })
            .is_err()
        );
    }
    let slice = |w0, left, right| JuliaParams {
        slice: JuliaSlice { w0, left, right },
        ..good
    };
    assert!(Julia::new(slice(f32::NAN, Quat::IDENTITY, Quat::IDENTITY)).is_err());
    assert!(matches!(
        bad(slice(
            0.0,
            Quat::from_xyzw(0.0, 0.0, 0.0, 1.1),
            Quat::IDENTITY
        )),
        ShapeError::NotUnit { param: "left", .. }
    ));
    assert!(matches!(
        bad(slice(
            0.0,
            Quat::IDENTITY,
            Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)
        )),
        ShapeError::NotUnit { param: "right", .. }
    ));
    assert!(
        Julia::new(slice(
            0.0,
            Quat::from_xyzw(0.0, 0.0, f32::NAN, 1.0),
            Quat::IDENTITY
        ))
        .is_err()
    );
    // The edges are accepted; nearly unit quaternions are normalized.
    for p in [
        JuliaParams {
            iterations: 1,
            threshold: MIN_JULIA_THRESHOLD,
            ..good
        },
        JuliaParams {
            iterations: MAX_JULIA_ITERATIONS,
            threshold: MAX_JULIA_THRESHOLD,
            pixel_angle: MAX_JULIA_PIXEL_ANGLE,
            ..good
        },
    ] {
        assert_eq!(Julia::new(p).unwrap().params(), &p);
    }
    let j = Julia::new(slice(
        0.0,
        Quat::from_xyzw(0.0, 0.0, 0.0, 1.0005),
        Quat::IDENTITY,
    ))
    .unwrap();
    assert!((j.params().slice.left.length() - 1.0).abs() < 1e-6);
    // Messages name the shape and the parameter.
    let msg = bad(JuliaParams {
        iterations: 0,
        ..good
    })
    .to_string();
    assert!(msg.contains("julia") && msg.contains("iterations"), "{msg}");
}

/// Every point outside the bounding ball escapes within the iteration limit (so the estimate is
/// positive there), for connected and dust-like sets, few and many iterations; for c = 0 the ball
/// is the set itself.
#[test]
fn bounding_ball_holds_the_set() {
    let mut rng = Rng(7);
    for c in [
        THIN,
        SMOOTH,
        DENDRITE,
        [0.0; 4],
        [-2.0, 0.0, 0.0, 0.0],
        [1.5, -1.2, 0.8, 0.5],
    ] {
        let c_norm = Q4::from_wxyz(c).norm2().sqrt();
        let r_c = 0.5 * (1.0 + (1.0 + 4.0 * c_norm).sqrt());
        for n in [1, 3, 12, 200] {
            let j = julia(c, n);
            assert!(j.radius4 >= r_c, "{c:?} {n}: {} < R_c {r_c}", j.radius4);
            assert_eq!(j.radius, j.radius4); // w0 = 0
            for _ in 0..2000 {
                let q = rng.quat(1.0);
                let q = q.scale(j.radius4 * rng.range(1.0, 2.0) / q.norm2().sqrt());
                assert!(j.estimate(q) > 0.0, "{c:?} {n}: {q:?} is in the set");
            }
        }
        // Farther slices are smaller; beyond the ball there is nothing.
        let slice = |w0| JuliaParams {
            slice: JuliaSlice {
                w0,
                ..JuliaSlice::default()
            },
            ..params(c, 12)
        };
        let j = Julia::new(slice(0.5)).unwrap();
        let r4 = j.radius4;
        assert!((j.radius - (r4 * r4 - 0.25).sqrt()).abs() < 1e-5);
        let empty = Julia::new(slice(r4 * 1.01)).unwrap();
        assert_eq!(empty.radius, 0.0);
        assert_eq!(hit(&empty, &Ray::new(Vec3A::Z * 3.0, -Vec3A::Z)), None);
    }
    let n = 10;
    let j = julia([0.0; 4], n);
    let exact = j.escape2.sqrt().powf(0.5f32.powi(n as i32));
    assert!(
        (j.radius4 / exact - 1.0).abs() < 2e-4,
        "{} vs {exact}",
        j.radius4
    );
}

/// For c = 0 the set is the unit ball, and the estimate is `|p| (ln|p| − 2⁻ᴺ ln E) / 2`
/// whatever the escape step: the ray hits the unit sphere with the sphere's normal.
#[test]
fn c_zero_is_the_unit_ball() {
    let j = julia([0.0; 4], 30);
    let mut rng = Rng(8);
    for _ in 0..2000 {
        let p = rng.direction() * rng.range(1.001, 3.0);
        let r = p.length();
        let exact = 0.5 * r * r.ln();
        let de = j.distance_estimate(p);
        assert!((de - exact).abs() <= 2e-3 * exact, "{r}: {de} vs {exact}");
        let inside = rng.direction() * rng.range(0.0, 0.999);
        assert!(j.distance_estimate(inside) <= 0.0);
    }
    assert!((j.radius() - 1.0).abs() < 2e-4);
    for _ in 0..500 {
        let o = rng.direction() * 3.0;
        let target = rng.direction() * 0.9;
        let r = Ray::new(o, (target - o) * 0.7);
        let h = hit(&j, &r).expect("aimed inside the ball");
        let p = r.at(h.t);
        assert!((p.length() - 1.0).abs() < 1e-3, "{}", p.length());
        assert!(angle_deg(h.normal, p.normalize()) < 0.1);
        assert!(angle_deg(central_difference_normal(&j, p, 1e-5), p.normalize()) < 0.5);
        assert!(j.ambient_occlusion(p, h.normal) > 0.999, "a ball is open");
    }
}
