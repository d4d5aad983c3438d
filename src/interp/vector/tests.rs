//! Unit tests of `vector`.

use super::*;
use crate::interp::key_times::KeyTimeProblem;
use proptest::prelude::*;

fn keys<V: Copy>(values: &[V]) -> Vec<VectorKey<V>> {
    values.iter().map(|&v| VectorKey::new(v)).collect()
}

fn curve<V: VectorValue>(mode: VectorMode, times: &[f64], values: &[V]) -> VectorCurve<V> {
    VectorCurve::new(mode, times, &keys(values)).unwrap()
}

fn close(a: DVec3, b: DVec3, rel: f64, scale: f64) -> bool {
    (a - b).length() <= rel * scale.max(1.0)
}

/// Second derivative with respect to u at u, from the coefficients.
fn second_u<V: VectorValue>(c: &VectorCurve<V>, seg: usize, u: f64) -> V {
    let s = &c.segments[seg];
    s.c * 2.0 + s.d * (6.0 * u)
}

const UNEVEN_T: [f64; 6] = [0.0, 0.3, 1.7, 2.0, 4.5, 4.6];
fn pts() -> Vec<DVec3> {
    vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 2.0, -1.0),
        DVec3::new(3.0, -1.0, 0.5),
        DVec3::new(3.5, 0.0, 2.0),
        DVec3::new(-2.0, 1.0, 1.0),
        DVec3::new(-2.5, 1.5, 0.0),
    ]
}

#[test]
fn mode_names_round_trip() {
    for m in VectorMode::ALL {
        assert_eq!(m.name().parse::<VectorMode>(), Ok(m));
        assert_eq!(m.to_string().parse::<VectorMode>(), Ok(m));
    }
    assert_eq!("catmull-rom".parse(), Ok(VectorMode::CatmullRom));
    for bad in ["Step", "catmull_rom", " linear", "b-spline", ""] {
        let e = bad.parse::<VectorMode>().unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "unknown vector interpolation \"{bad}\"; expected one of: step, linear, \
                 catmull-rom, centripetal, hermite, bezier, bspline"
            )
        );
    }
}

#[test]
fn step_holds_previous_key_and_is_key_at_key_time() {
    let c = curve(VectorMode::Step, &[0.0, 1.0, 3.0], &[1.0, 5.0, -2.0]);
    assert_eq!(c.eval(0, 0.0), 1.0);
    assert_eq!(c.eval(0, 0.5), 1.0);
    assert_eq!(c.eval(0, 1.0 - 1e-16), 1.0);
    assert_eq!(c.eval(0, 1.0), 5.0);
    assert_eq!(c.eval(1, 0.999), 5.0);
    assert_eq!(c.sample(0.999_999), 1.0);
    assert_eq!(c.sample(1.0), 5.0);
    assert_eq!(c.sample(2.9), 5.0);
    assert_eq!(c.sample(3.0), -2.0);
    assert_eq!(c.sample(-7.0), 1.0);
    assert_eq!(c.sample(70.0), -2.0);
    assert_eq!(c.eval_derivative(0, 0.3), 0.0);
}

#[test]
fn linear_is_lerp_and_derivative_is_per_second() {
    let c = curve(
        VectorMode::Linear,
        &[1.0, 3.0],
        &[DVec2::new(0.0, 2.0), DVec2::new(4.0, 0.0)],
    );
    assert_eq!(c.eval(0, 0.25), DVec2::new(1.0, 1.5));
    assert_eq!(c.sample(2.0), DVec2::new(2.0, 1.0));
    assert_eq!(c.eval_derivative(0, 0.7), DVec2::new(2.0, -1.0));
    assert_eq!(c.segment_count(), 1);
    assert_eq!(c.key_count(), 2);
}

#[test]
fn single_key_is_constant() {
    for m in VectorMode::ALL {
        let c = curve(m, &[2.0], &[DVec4::new(1.0, 2.0, 3.0, 4.0)]);
        assert_eq!(c.segment_count(), 0);
        assert_eq!(c.key_count(), 1);
        for t in [-1.0, 2.0, 5.0] {
            assert_eq!(c.sample(t), DVec4::new(1.0, 2.0, 3.0, 4.0));
            assert_eq!(c.sample_derivative(t), DVec4::ZERO);
        }
        assert_eq!(c.eval(0, 0.3), DVec4::new(1.0, 2.0, 3.0, 4.0));
    }
}

#[test]
fn two_keys_without_tangents_are_a_straight_line_in_every_cubic_mode() {
    for m in [
        VectorMode::CatmullRom,
        VectorMode::Centripetal,
        VectorMode::Hermite,
        VectorMode::Bezier,
        VectorMode::BSpline,
    ] {
        let c = curve(m, &[0.0, 2.0], &[DVec3::ZERO, DVec3::new(2.0, 4.0, -6.0)]);
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            assert!(
                close(c.eval(0, u), DVec3::new(2.0, 4.0, -6.0) * u, 1e-14, 6.0),
                "{m} {u}"
            );
            assert!(
                close(
                    c.eval_derivative(0, u),
                    DVec3::new(1.0, 2.0, -3.0),
                    1e-14,
                    3.0
                ),
                "{m}"
            );
        }
    }
}

#[test]
fn derivative_matches_central_differences_in_time() {
    let p = pts();
    for m in [
        VectorMode::Linear,
        VectorMode::CatmullRom,
        VectorMode::Centripetal,
        VectorMode::Bezier,
        VectorMode::BSpline,
    ] {
        let c = curve(m, &UNEVEN_T, &p);
        for seg in 0..c.segment_count() {
            let (t0, t1) = (UNEVEN_T[seg], UNEVEN_T[seg + 1]);
            for u in [0.2, 0.5, 0.8] {
                let t = t0 + u * (t1 - t0);
                let dt = 1e-6;
                let fd = (c.sample(t + dt) - c.sample(t - dt)) / (2.0 * dt);
                let d = c.sample_derivative(t);
                assert!(close(d, fd, 1e-6, d.length()), "{m} seg {seg}: {d} vs {fd}");
            }
        }
    }
}

#[test]
fn catmull_rom_is_c1_in_time_with_uneven_key_times() {
    let c = curve(VectorMode::CatmullRom, &UNEVEN_T, &pts());
    for i in 1..UNEVEN_T.len() - 1 {
        let left = c.eval_derivative(i - 1, 1.0);
        let right = c.eval_derivative(i, 0.0);
        assert!(
            close(left, right, 1e-12, left.length()),
            "key {i}: {left} vs {right}"
        );
        // Finite differences on both sides of the key agree (no jump in speed).
        let t = UNEVEN_T[i];
        let dt = 1e-7;
        let fl = (c.sample(t) - c.sample(t - dt)) / dt;
        let fr = (c.sample(t + dt) - c.sample(t)) / dt;
        assert!(close(fl, fr, 1e-4, fl.length()), "key {i}: {fl} vs {fr}");
    }
    // The tangent is the derivative of the parabola through the three keys at their times.
    let (t0, t1, t2) = (UNEVEN_T[0], UNEVEN_T[1], UNEVEN_T[2]);
    let p = pts();
    let parabola_slope = (p[0] * ((t1 - t2) / ((t0 - t1) * (t0 - t2))))
        + p[1] * ((2.0 * t1 - t0 - t2) / ((t1 - t0) * (t1 - t2)))
        + p[2] * ((t1 - t0) / ((t2 - t0) * (t2 - t1)));
    assert!(close(
        c.eval_derivative(1, 0.0),
        parabola_slope,
        1e-12,
        parabola_slope.length()
    ));
}

#[test]
fn catmull_rom_uniform_tangent_is_the_classic_one() {
    let c = curve(VectorMode::CatmullRom, &[0.0, 1.0, 2.0], &[0.0, 1.0, 4.0]);
    assert!((c.eval_derivative(0, 1.0) - 2.0).abs() < 1e-15);
    // End tangents: one-sided differences.
    assert!((c.eval_derivative(0, 0.0) - 1.0).abs() < 1e-15);
    assert!((c.eval_derivative(1, 1.0) - 3.0).abs() < 1e-15);
}

#[test]
fn hermite_follows_gltf_cubicspline() {
    let (t0, t1) = (1.0, 3.0);
    let (p0, p1) = (DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, 2.0, 1.0));
    let (m0, m1) = (DVec3::new(0.0, 1.0, 0.0), DVec3::new(-1.0, 0.5, 2.0));
    let k = [
        VectorKey::hermite(p0, DVec3::splat(9.0), m0),
        VectorKey::hermite(p1, m1, DVec3::splat(-9.0)),
    ];
    let c = VectorCurve::new(VectorMode::Hermite, &[t0, t1], &k).unwrap();
    let h = t1 - t0;
    for k in 0..=8 {
        let u = k as f64 / 8.0;
        let (u2, u3) = (u * u, u * u * u);
        let expect = p0 * (2.0 * u3 - 3.0 * u2 + 1.0)
            + m0 * (h * (u3 - 2.0 * u2 + u))
            + p1 * (-2.0 * u3 + 3.0 * u2)
            + m1 * (h * (u3 - u2));
        assert!(close(c.eval(0, u), expect, 1e-14, 3.0), "{u}");
    }
    assert!(close(c.eval_derivative(0, 0.0), m0, 1e-14, 1.0));
    assert!(close(c.eval_derivative(0, 1.0), m1, 1e-14, 1.0));
}

#[test]
fn hermite_with_shared_tangents_is_c1() {
    let p = pts();
    let k: Vec<_> = p
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let m = DVec3::new(i as f64 - 2.0, 1.0, 0.5 * i as f64);
            VectorKey::hermite(v, m, m)
        })
        .collect();
    let c = VectorCurve::new(VectorMode::Hermite, &UNEVEN_T, &k).unwrap();
    for i in 1..p.len() - 1 {
        let (l, r) = (c.eval_derivative(i - 1, 1.0), c.eval_derivative(i, 0.0));
        assert!(close(l, r, 1e-12, l.length()), "key {i}");
        assert!(close(r, k[i].out_tangent.unwrap(), 1e-12, r.length()));
        let (t, dt) = (UNEVEN_T[i], 1e-7);
        let fl = (c.sample(t) - c.sample(t - dt)) / dt;
        let fr = (c.sample(t + dt) - c.sample(t)) / dt;
        assert!(close(fl, fr, 1e-4, fl.length()), "key {i}: {fl} vs {fr}");
    }
}

#[test]
fn hermite_end_tangents_default_and_interior_ones_are_required() {
    // Interior keys without tangents are an error.
    assert!(matches!(
        VectorCurve::new(
            VectorMode::Hermite,
            &[0.0, 1.0, 2.0],
            &keys(&[0.0, 1.0, 2.0])
        ),
        Err(CurveError::MissingTangent {
            index: 1,
            side: TangentSide::In
        })
    ));
    // Missing first-out / last-in: one-sided differences (here a straight line).
    let k = [
        VectorKey::new(0.0),
        VectorKey::hermite(1.0, 1.0, 1.0),
        VectorKey::new(2.0),
    ];
    let c = VectorCurve::new(VectorMode::Hermite, &[0.0, 1.0, 2.0], &k).unwrap();
    assert_eq!(c.eval_derivative(0, 0.0), 1.0);
    assert!((c.sample(0.5) - 0.5).abs() < 1e-15);
    let k = [
        VectorKey::new(0.0),
        VectorKey {
            value: 1.0,
            in_tangent: Some(1.0),
            out_tangent: None,
        },
        VectorKey::new(2.0),
    ];
    let e = VectorCurve::new(VectorMode::Hermite, &[0.0, 1.0, 2.0], &k).unwrap_err();
    assert_eq!(
        e,
        CurveError::MissingTangent {
            index: 1,
            side: TangentSide::Out
        }
    );
    assert!(
        e.to_string()
            .starts_with("key 1: hermite interpolation needs an out tangent"),
        "{e}"
    );
}

#[test]
fn bezier_with_explicit_handles_and_automatic_ones() {
    let p0 = DVec2::new(0.0, 0.0);
    let p1 = DVec2::new(3.0, 0.0);
    let (h0, h1) = (DVec2::new(1.0, 2.0), DVec2::new(2.0, 2.0));
    let k = [
        VectorKey::bezier(p0, None, Some(h0)),
        VectorKey::bezier(p1, Some(h1), None),
    ];
    let c = VectorCurve::new(VectorMode::Bezier, &[0.0, 1.0], &k).unwrap();
    // De Casteljau at u = 0.5: (p0 + 3 h0 + 3 h1 + p1) / 8.
    assert_eq!(c.eval(0, 0.5), (p0 + h0 * 3.0 + h1 * 3.0 + p1) * 0.125);
    assert_eq!(c.eval_derivative(0, 0.0), (h0 - p0) * 3.0);
    // Without handles the Bezier curve is the Catmull-Rom curve.
    let b = curve(VectorMode::Bezier, &UNEVEN_T, &pts());
    let cr = curve(VectorMode::CatmullRom, &UNEVEN_T, &pts());
    for seg in 0..b.segment_count() {
        for u in [0.0, 0.1, 0.45, 0.9, 1.0] {
            assert!(close(b.eval(seg, u), cr.eval(seg, u), 1e-13, 5.0));
        }
    }
}

#[test]
fn centripetal_is_g1_in_time_and_c1_in_knot_parameter() {
    let p = pts();
    let c = curve(VectorMode::Centripetal, &UNEVEN_T, &p);
    let ds = |i: usize| (p[i + 1] - p[i]).length().sqrt();
    let h = |i: usize| UNEVEN_T[i + 1] - UNEVEN_T[i];
    for i in 1..p.len() - 1 {
        let l = c.eval_derivative(i - 1, 1.0);
        let r = c.eval_derivative(i, 0.0);
        // Direction continuous.
        assert!(close(l.normalize(), r.normalize(), 1e-12, 1.0), "key {i}");
        // dp/ds = dp/dt * dt/ds continuous.
        let ls = l * (h(i - 1) / ds(i - 1));
        let rs = r * (h(i) / ds(i));
        assert!(close(ls, rs, 1e-12, ls.length()), "key {i}: {ls} vs {rs}");
    }
}

#[test]
fn centripetal_does_not_overshoot_where_uniform_catmull_rom_does() {
    let t = [0.0, 1.0, 2.0, 3.0];
    let v = [0.0, 1.0, 1.01, 2.0];
    let cen = curve(VectorMode::Centripetal, &t, &v);
    let uni = curve(VectorMode::CatmullRom, &t, &v);
    let (mut cen_max, mut uni_max) = (f64::MIN, f64::MIN);
    for k in 0..=1000 {
        let u = k as f64 / 1000.0;
        cen_max = cen_max.max(cen.eval(1, u));
        uni_max = uni_max.max(uni.eval(1, u));
        assert!(cen.eval(1, u) >= 1.0 - 1e-15);
    }
    assert!(cen_max <= 1.01 + 1e-15, "{cen_max}");
    assert!(uni_max > 1.04, "{uni_max}");
}

fn polyline_self_intersects(pts: &[DVec2]) -> bool {
    let cross = |a: DVec2, b: DVec2| a.x * b.y - a.y * b.x;
    for i in 0..pts.len() - 1 {
        for j in i + 2..pts.len() - 1 {
            let (p, r) = (pts[i], pts[i + 1] - pts[i]);
            let (q, s) = (pts[j], pts[j + 1] - pts[j]);
            let den = cross(r, s);
            if den.abs() < 1e-300 {
                continue;
            }
            let tt = cross(q - p, s) / den;
            let uu = cross(q - p, r) / den;
            if (0.0..1.0).contains(&tt) && (0.0..1.0).contains(&uu) {
                return true;
            }
        }
    }
    false
}

#[test]
fn centripetal_has_no_loop_where_uniform_catmull_rom_has_one() {
    // Neighbours far ahead of a short middle chord, on both sides: the uniform spline loops.
    let v = [
        DVec2::new(3.0, 1.0),
        DVec2::new(0.0, 0.0),
        DVec2::new(1.0, 0.0),
        DVec2::new(4.0, -1.5),
    ];
    let t = [0.0, 1.0, 2.0, 3.0];
    let sample = |c: &VectorCurve<DVec2>| {
        (0..=2000)
            .map(|k| c.eval(1, k as f64 / 2000.0))
            .collect::<Vec<_>>()
    };
    let uni = curve(VectorMode::CatmullRom, &t, &v);
    let cen = curve(VectorMode::Centripetal, &t, &v);
    assert!(polyline_self_intersects(&sample(&uni)));
    assert!(!polyline_self_intersects(&sample(&cen)));
    // No cusp: the velocity never vanishes inside the segment.
    let chord = (v[2] - v[1]).length();
    for k in 0..=2000 {
        assert!(cen.eval_derivative(1, k as f64 / 2000.0).length() > 0.05 * chord);
    }
}

#[test]
fn centripetal_with_duplicate_values_is_finite_and_stops_at_them() {
    let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
    let v = [
        DVec3::ZERO,
        DVec3::ZERO,
        DVec3::X,
        DVec3::X,
        DVec3::X,
        DVec3::new(1.0, 1.0, 0.0),
    ];
    let c = curve(VectorMode::Centripetal, &t, &v);
    for seg in 0..c.segment_count() {
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            assert!(c.eval(seg, u).is_finite() && c.eval_derivative(seg, u).is_finite());
        }
    }
    for (i, &ti) in t.iter().enumerate() {
        assert_eq!(c.sample(ti), v[i]);
    }
    // The segments around a duplicate leave and enter it with zero velocity (C1 there).
    assert_eq!(c.eval_derivative(1, 0.0), DVec3::ZERO);
    assert_eq!(c.eval_derivative(1, 1.0), DVec3::ZERO);
    assert_eq!(c.eval(3, 0.5), DVec3::X);
    // All keys equal: constant.
    let c = curve(VectorMode::Centripetal, &[0.0, 1.0, 2.0], &[2.0, 2.0, 2.0]);
    assert_eq!(c.sample(0.7), 2.0);
    assert_eq!(c.sample_derivative(1.3), 0.0);
}

#[test]
fn bspline_passes_through_end_keys_only_and_is_c2() {
    let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
    let p = pts();
    let c = curve(VectorMode::BSpline, &t, &p);
    assert_eq!(c.sample(0.0), p[0]);
    assert_eq!(c.sample(5.0), p[5]);
    assert!(
        (c.sample(2.0) - p[2]).length() > 0.1,
        "interior keys are not interpolated"
    );
    for i in 1..p.len() - 1 {
        assert_eq!(c.eval(i - 1, 1.0), c.eval(i, 0.0));
        let l = c.eval(i - 1, 1.0 - f64::EPSILON);
        assert!(close(l, c.eval(i, 0.0), 1e-12, 5.0));
        let (d1l, d1r) = (c.eval_derivative(i - 1, 1.0), c.eval_derivative(i, 0.0));
        assert!(close(d1l, d1r, 1e-12, d1l.length()), "C1 at {i}");
        let (d2l, d2r) = (second_u(&c, i - 1, 1.0), second_u(&c, i, 0.0));
        assert!(
            close(d2l, d2r, 1e-12, d2l.length()),
            "C2 at {i}: {d2l} vs {d2r}"
        );
        // Finite differences of the second derivative in time, both sides.
        let (ti, dt) = (t[i], 1e-3);
        let sl = (c.sample(ti) - c.sample(ti - dt) * 2.0 + c.sample(ti - 2.0 * dt)) / (dt * dt);
        let sr = (c.sample(ti + 2.0 * dt) - c.sample(ti + dt) * 2.0 + c.sample(ti)) / (dt * dt);
        assert!(
            close(sl, sr, 2e-2, sl.length()),
            "C2 (fd) at {i}: {sl} vs {sr}"
        );
    }
    // Uniform B-spline of collinear, evenly spaced controls is linear, also at the ends.
    let c = curve(
        VectorMode::BSpline,
        &[0.0, 1.0, 2.0, 3.0],
        &[0.0, 1.0, 2.0, 3.0],
    );
    for k in 0..=30 {
        let tt = k as f64 / 10.0;
        assert!((c.sample(tt) - tt).abs() < 1e-14);
    }
}

#[test]
fn locate_clamps_and_maps_key_times_to_segment_starts() {
    let c = curve(VectorMode::Linear, &[0.0, 1.0, 3.0], &[0.0, 1.0, 0.0]);
    assert_eq!(c.locate(-1.0), (0, 0.0));
    assert_eq!(c.locate(0.5), (0, 0.5));
    assert_eq!(c.locate(1.0), (1, 0.0));
    assert_eq!(c.locate(2.0), (1, 0.5));
    assert_eq!(c.locate(3.0), (1, 1.0));
    assert_eq!(c.locate(9.0), (1, 1.0));
    assert!(c.locate(f64::NAN).1.is_nan());
    assert!(c.sample(f64::NAN).is_nan());
    assert_eq!(c.sample_derivative(4.0), 0.0);
    assert_eq!(c.sample_derivative(2.0), -0.5);
}

fn time_error(index: usize, problem: KeyTimeProblem) -> CurveError {
    CurveError::Times(KeyTimeError::Key { index, problem })
}

#[test]
fn bad_input_is_an_error_naming_the_key() {
    let v = keys(&[0.0, 1.0, 2.0]);
    let e = VectorCurve::<f64>::new(VectorMode::Linear, &[], &[]).unwrap_err();
    assert_eq!(e, CurveError::Times(KeyTimeError::NoKeys));
    let e = VectorCurve::new(VectorMode::Linear, &[0.0, 1.0], &v).unwrap_err();
    assert_eq!(
        e,
        CurveError::Times(KeyTimeError::CountMismatch { times: 2, keys: 3 })
    );
    let e = VectorCurve::new(VectorMode::Linear, &[0.0, 1.0, 1.0], &v).unwrap_err();
    assert_eq!(
        e,
        CurveError::Times(KeyTimeError::Key {
            index: 2,
            problem: KeyTimeProblem::NotIncreasing {
                time: 1.0,
                previous: 1.0
            }
        })
    );
    assert!(
        e.to_string()
            .starts_with("key 2: the key time t = 1 is not after the previous key's t = 1"),
        "{e}"
    );
    let e = VectorCurve::new(VectorMode::Linear, &[0.0, 2.0, 1.0], &v).unwrap_err();
    assert_eq!(
        e,
        time_error(
            2,
            KeyTimeProblem::NotIncreasing {
                time: 1.0,
                previous: 2.0
            }
        )
    );
    let e = VectorCurve::new(VectorMode::Step, &[0.0, f64::NAN, 1.0], &v).unwrap_err();
    assert!(
        matches!(
            e,
            CurveError::Times(KeyTimeError::Key {
                index: 1,
                problem: KeyTimeProblem::NotFinite { .. }
            })
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("key 1: the key time t = NaN is not finite"),
        "{e}"
    );
    let e = VectorCurve::new(VectorMode::Step, &[0.0, 1.0, f64::INFINITY], &v).unwrap_err();
    assert_eq!(
        e,
        time_error(
            2,
            KeyTimeProblem::NotFinite {
                time: f64::INFINITY
            }
        )
    );
    let e = VectorCurve::new(VectorMode::Linear, &[-1e308, 1e308], &keys(&[0.0, 1.0])).unwrap_err();
    assert_eq!(
        e,
        time_error(
            1,
            KeyTimeProblem::StepOverflow {
                time: 1e308,
                previous: -1e308
            }
        )
    );
    let bad = keys(&[DVec3::ZERO, DVec3::new(0.0, f64::NAN, 0.0)]);
    let e = VectorCurve::new(VectorMode::CatmullRom, &[0.0, 1.0], &bad).unwrap_err();
    assert!(matches!(e, CurveError::NonFiniteValue { index: 1, .. }));
    assert!(e.to_string().starts_with("key 1: value DVec3"), "{e}");
    let bad = [
        VectorKey::hermite(0.0, 0.0, f64::INFINITY),
        VectorKey::new(1.0),
    ];
    let e = VectorCurve::new(VectorMode::Hermite, &[0.0, 1.0], &bad).unwrap_err();
    assert_eq!(
        e,
        CurveError::NonFiniteTangent {
            index: 0,
            side: TangentSide::Out,
            value: "inf".into()
        }
    );
    // Modes without tangents ignore them.
    assert!(VectorCurve::new(VectorMode::Linear, &[0.0, 1.0], &bad).is_ok());
    let e =
        VectorCurve::new(VectorMode::CatmullRom, &[0.0, 1e-300], &keys(&[0.0, 1e300])).unwrap_err();
    assert_eq!(e, CurveError::Overflow { segment: 0 });
    let e = VectorCurve::new(
        VectorMode::Centripetal,
        &[0.0, 1.0],
        &keys(&[DVec2::ZERO, DVec2::splat(1e300)]),
    );
    // |v|² overflows: the chord-only two-key case is still finite, but three keys are not.
    assert!(e.is_ok());
    let e = VectorCurve::new(
        VectorMode::Centripetal,
        &[0.0, 1.0, 2.0],
        &keys(&[DVec2::ZERO, DVec2::splat(1e300), DVec2::ZERO]),
    )
    .unwrap_err();
    assert!(matches!(e, CurveError::Overflow { .. }), "{e}");
}

// ---- property tests ----

/// (times, values): 2..8 keys at uneven, strictly increasing times.
fn key_set() -> impl Strategy<Value = (Vec<f64>, Vec<DVec3>)> {
    (2usize..8).prop_flat_map(|n| {
        (
            -10.0f64..10.0,
            prop::collection::vec(0.02f64..5.0, n - 1),
            prop::collection::vec(prop::array::uniform3(-100.0f64..100.0), n),
        )
            .prop_map(|(t0, gaps, vals)| {
                let mut times = vec![t0];
                for g in gaps {
                    times.push(times.last().unwrap() + g);
                }
                (times, vals.into_iter().map(DVec3::from_array).collect())
            })
    })
}

fn scale(v: &[DVec3]) -> f64 {
    v.iter().map(|p| p.length()).fold(1.0, f64::max)
}

fn with_tangents(v: &[DVec3], seed: f64) -> Vec<VectorKey<DVec3>> {
    v.iter()
        .enumerate()
        .map(|(i, &p)| {
            let m = DVec3::new((i as f64 + seed).sin(), (i as f64 * seed).cos(), seed) * 10.0;
            VectorKey::hermite(p, m, m)
        })
        .collect()
}

proptest! {
    #[test]
    fn interpolating_modes_pass_through_their_keys((t, v) in key_set(), seed in -3.0f64..3.0) {
        let s = scale(&v);
        for m in VectorMode::ALL.into_iter().filter(|m| m.interpolates_keys()) {
            let k = if m == VectorMode::Hermite { with_tangents(&v, seed) } else { keys(&v) };
            let c = VectorCurve::new(m, &t, &k).unwrap();
            for (i, &ti) in t.iter().enumerate() {
                prop_assert!(close(c.sample(ti), v[i], 1e-12, s), "{m} key {i}");
                if i > 0 {
                    prop_assert!(close(c.eval(i - 1, 1.0), v[i], 1e-12, s));
                    // The polynomial itself, not only the exact end value, reaches the key.
                    if m != VectorMode::Step {
                        prop_assert!(close(c.eval(i - 1, 1.0 - f64::EPSILON), v[i], 1e-12, s), "{m} key {i}");
                    }
                }
            }
        }
        let b = VectorCurve::new(VectorMode::BSpline, &t, &keys(&v)).unwrap();
        prop_assert!(close(b.sample(t[0]), v[0], 1e-12, s));
        prop_assert!(close(b.sample(*t.last().unwrap()), *v.last().unwrap(), 1e-12, s));
    }

    #[test]
    fn catmull_rom_and_hermite_are_c1_in_time((t, v) in key_set(), seed in -3.0f64..3.0) {
        let cr = VectorCurve::new(VectorMode::CatmullRom, &t, &keys(&v)).unwrap();
        let he = VectorCurve::new(VectorMode::Hermite, &t, &with_tangents(&v, seed)).unwrap();
        for c in [&cr, &he] {
            for i in 1..t.len() - 1 {
                let (l, r) = (c.eval_derivative(i - 1, 1.0), c.eval_derivative(i, 0.0));
                let sc = l.length().max(r.length());
                prop_assert!(close(l, r, 1e-9, sc), "key {}: {} vs {}", i, l, r);
            }
        }
    }

    #[test]
    fn bspline_is_c2_in_u((t, v) in key_set()) {
        let c = VectorCurve::new(VectorMode::BSpline, &t, &keys(&v)).unwrap();
        let s = scale(&v);
        for i in 1..t.len() - 1 {
            prop_assert_eq!(c.eval(i - 1, 1.0), c.eval(i, 0.0));
            let hl = t[i] - t[i - 1];
            let hr = t[i + 1] - t[i];
            prop_assert!(close(c.eval_derivative(i - 1, 1.0) * hl, c.eval_derivative(i, 0.0) * hr, 1e-12, s));
            prop_assert!(close(second_u(&c, i - 1, 1.0), second_u(&c, i, 0.0), 1e-12, s));
        }
    }

    #[test]
    fn centripetal_is_c1_in_knot_parameter((t, v) in key_set()) {
        let c = VectorCurve::new(VectorMode::Centripetal, &t, &keys(&v)).unwrap();
        for i in 1..t.len() - 1 {
            let dsl = (v[i] - v[i - 1]).length().sqrt();
            let dsr = (v[i + 1] - v[i]).length().sqrt();
            let l = c.eval_derivative(i - 1, 1.0) * ((t[i] - t[i - 1]) / dsl);
            let r = c.eval_derivative(i, 0.0) * ((t[i + 1] - t[i]) / dsr);
            prop_assert!(close(l, r, 1e-9, l.length().max(r.length())), "key {}: {} vs {}", i, l, r);
        }
    }

    #[test]
    fn duplicate_values_never_give_nan(
        t in key_set().prop_map(|(t, _)| t),
        picks in prop::collection::vec(0usize..3, 8),
        seed in -3.0f64..3.0,
    ) {
        let pool = [DVec3::ZERO, DVec3::new(1.0, -2.0, 0.5), DVec3::new(1.0, -2.0, 0.5 + 1e-9)];
        let v: Vec<DVec3> = t.iter().zip(&picks).map(|(_, &k)| pool[k]).collect();
        for m in VectorMode::ALL {
            let k = if m == VectorMode::Hermite { with_tangents(&v, seed) } else { keys(&v) };
            let c = VectorCurve::new(m, &t, &k).unwrap();
            for seg in 0..c.segment_count() {
                for j in 0..=16 {
                    let u = j as f64 / 16.0;
                    prop_assert!(c.eval(seg, u).is_finite(), "{m}");
                    prop_assert!(c.eval_derivative(seg, u).is_finite(), "{m}");
                }
            }
            if m.interpolates_keys() {
                for (i, &ti) in t.iter().enumerate() {
                    prop_assert_eq!(c.sample(ti), v[i]);
                }
            }
        }
    }
}
