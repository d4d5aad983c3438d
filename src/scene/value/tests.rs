//! Tests of `scene::value`: TOML text, parsed with the toml crate into the file types, compiled
//! and sampled. Errors are in `tests/errors.rs`, property tests in `tests/props.rs`.

use glam::{DMat3, DQuat, DVec3, DVec4};
use serde::Deserialize;
use serde::de::DeserializeOwned;

use super::*;
use crate::interp::euler::{EulerSeq, euler_to_quat};
use crate::interp::rotation::{angle_between, mat_from_rows};
use crate::interp::rotation_curve::{Orientation, RotationCurve, RotationKey, RotationMode};
use crate::interp::track::{Easing, Extrapolation, Track};
use crate::interp::vector::{VectorCurve, VectorKey, VectorMode};

mod errors;
mod props;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Wrap<T> {
    x: T,
}

/// Parses `x = <text>` (a TOML value, inline) into `T`.
fn parse<T: DeserializeOwned>(value: &str) -> Result<T, toml::de::Error> {
    toml::from_str::<Wrap<T>>(&format!("x = {value}")).map(|w| w.x)
}

fn ok<T: DeserializeOwned>(value: &str) -> T {
    parse(value).unwrap_or_else(|e| panic!("`{value}` did not parse:\n{e}"))
}

fn scalar(value: &str) -> AnimatedScalar {
    ok::<ScalarFile>(value)
        .compile(&Variables::default())
        .unwrap_or_else(|e| panic!("`{value}`: {e}"))
}

fn vec3(value: &str) -> AnimatedVec3 {
    ok::<VectorFile>(value)
        .compile(&Variables::default())
        .unwrap_or_else(|e| panic!("`{value}`: {e}"))
}

fn rotation(value: &str) -> AnimatedRotation {
    ok::<RotationFile>(value)
        .compile_rotation(&Variables::default())
        .unwrap_or_else(|e| panic!("`{value}`: {e}"))
}

fn quat_at(r: &AnimatedRotation, t: f64) -> DQuat {
    r.sample(t, t * 24.0, &[])
        .unwrap()
        .quat()
        .expect("a rotation")
}

fn assert_same_rotation(a: DQuat, b: DQuat, tol: f64) {
    assert!(angle_between(a, b) <= tol, "{a:?} vs {b:?}");
}

// ---- scalars ----

#[test]
fn scalar_constant_number_and_integer() {
    let s = scalar("1.5");
    assert!(s.is_constant());
    assert_eq!(s.as_constant(), Some(1.5));
    assert_eq!(s.key_times(), None);
    assert_eq!(s.sample(3.0, 72.0, &[]).unwrap(), 1.5);
    assert_eq!(scalar("-7").sample(0.0, 0.0, &[]).unwrap(), -7.0);
}

#[test]
fn scalar_formula_sees_t_and_frame() {
    let s = scalar("\"90 * t + frame\"");
    assert!(!s.is_constant());
    assert_eq!(s.formula(), Some("90 * t + frame"));
    assert_eq!(s.sample(2.0, 48.0, &[]).unwrap(), 228.0);
}

#[test]
fn constant_formula_is_folded() {
    let s = scalar("\"2 * pi\"");
    assert!(s.is_constant());
    assert_eq!(s.as_constant(), Some(2.0 * std::f64::consts::PI));
    let v = vec3("\"[1, 2 * 3, -1]\"");
    assert_eq!(v.as_constant(), Some(DVec3::new(1.0, 6.0, -1.0)));
}

#[test]
fn scalar_linear_track() {
    let s = scalar(
        r#"{ interpolate = "linear", keys = [ { t = 0.0, value = 0.0 }, { t = 8, value = 720 } ] }"#,
    );
    assert_eq!(s.key_times(), Some(&[0.0, 8.0][..]));
    assert!(!s.is_constant());
    assert_eq!(s.sample(2.0, 0.0, &[]).unwrap(), 180.0);
    // Hold outside the keys by default.
    assert_eq!(s.sample(-1.0, 0.0, &[]).unwrap(), 0.0);
    assert_eq!(s.sample(100.0, 0.0, &[]).unwrap(), 720.0);
}

#[test]
fn scalar_track_options_match_interp() {
    let s = scalar(
        r#"{ interpolate = "catmull-rom", easing = "in-out", extrapolate = "ping-pong",
             keys = [ { t = 0.0, value = 0.0 }, { t = 1.0, value = 2.0 }, { t = 3.0, value = -1.0 } ] }"#,
    );
    let times = [0.0, 1.0, 3.0];
    let keys = [0.0, 2.0, -1.0].map(VectorKey::new);
    let direct = Track::new(
        &times,
        VectorCurve::new(VectorMode::CatmullRom, &times, &keys).unwrap(),
    )
    .unwrap()
    .with_easing(Easing::InOut)
    .with_extrapolation(Extrapolation::PingPong, Extrapolation::PingPong);
    for t in [-2.5, -0.3, 0.0, 0.4, 1.0, 1.7, 3.0, 4.2, 7.9] {
        assert_eq!(s.sample(t, 0.0, &[]).unwrap(), direct.sample(t), "t = {t}");
    }
}

#[test]
fn scalar_track_cycle_and_constant_speed() {
    let s = scalar(
        r#"{ interpolate = "linear", extrapolate = "cycle", constant_speed = true,
             keys = [ { t = 0.0, value = 0.0 }, { t = 1.0, value = 1.0 }, { t = 4.0, value = 2.0 } ] }"#,
    );
    // Constant speed: 2 units over 4 s.
    assert!((s.sample(2.0, 0.0, &[]).unwrap() - 1.0).abs() < 1e-9);
    assert!((s.sample(1.0, 0.0, &[]).unwrap() - 0.5).abs() < 1e-9);
    // Cycle: t = 5 is t = 1.
    assert!((s.sample(5.0, 0.0, &[]).unwrap() - 0.5).abs() < 1e-9);
}

#[test]
fn single_key_track_is_constant() {
    let s = scalar(r#"{ interpolate = "step", keys = [ { t = 1.0, value = 4.0 } ] }"#);
    assert!(s.is_constant());
    assert_eq!(s.as_constant(), None);
    assert_eq!(s.key_times(), Some(&[1.0][..]));
    assert_eq!(s.sample(-9.0, 0.0, &[]).unwrap(), 4.0);
}

#[test]
fn every_vector_mode_applies_to_scalars() {
    for mode in VectorMode::ALL {
        let tangents = if mode == VectorMode::Hermite {
            ", in_tangent = 1.0, out_tangent = 1.0"
        } else {
            ""
        };
        let text = format!(
            r#"{{ interpolate = "{mode}", keys = [ {{ t = 0, value = 0{tangents} }},
                {{ t = 1, value = 1{tangents} }}, {{ t = 2, value = 0{tangents} }} ] }}"#
        );
        let s = scalar(&text);
        assert_eq!(s.sample(0.0, 0.0, &[]).unwrap(), 0.0, "{mode}");
        assert_eq!(s.sample(2.0, 0.0, &[]).unwrap(), 0.0, "{mode}");
    }
}

#[test]
fn user_variables_follow_t_and_frame() {
    let vars = Variables::new(&["speed", "phase"]).unwrap();
    assert_eq!(vars.extra(), ["speed", "phase"]);
    assert_eq!(vars.names(), ["t", "frame", "speed", "phase"]);
    let s = ok::<ScalarFile>("\"speed * t + phase\"")
        .compile(&vars)
        .unwrap();
    assert_eq!(s.sample(3.0, 72.0, &[2.0, 0.5]).unwrap(), 6.5);
    let v: AnimatedVec3 = ok::<VectorFile>("\"[speed, phase, frame]\"")
        .compile(&vars)
        .unwrap();
    assert_eq!(
        v.sample(1.0, 24.0, &[2.0, 0.5]).unwrap(),
        DVec3::new(2.0, 0.5, 24.0)
    );
}

// ---- vectors ----

#[test]
fn vector_constant() {
    let v = vec3("[1, 2.5, -3]");
    assert!(v.is_constant());
    assert_eq!(v.sample(0.0, 0.0, &[]).unwrap(), DVec3::new(1.0, 2.5, -3.0));
    let c: AnimatedVec4 = ok::<VectorFile>("[-0.291, -0.399, 0.339, 0.437]")
        .compile(&Variables::default())
        .unwrap();
    assert_eq!(
        c.sample(0.0, 0.0, &[]).unwrap(),
        DVec4::new(-0.291, -0.399, 0.339, 0.437)
    );
}

#[test]
fn bouncing_ball_formula() {
    let v = vec3(r#""[0, abs(sin(6*t + 0.3)) * exp(-0.4*t), 0]""#);
    assert!(!v.is_constant());
    for frame in 0..48 {
        let t = frame as f64 / 24.0;
        let p = v.sample(t, frame as f64, &[]).unwrap();
        let y = (6.0 * t + 0.3).sin().abs() * (-0.4 * t).exp();
        assert_eq!(p.x, 0.0);
        assert_eq!(p.z, 0.0);
        assert!((p.y - y).abs() <= 1e-15, "t = {t}: {} vs {y}", p.y);
    }
}

#[test]
fn julia_c_formula_has_four_components() {
    let c: AnimatedVec4 = ok::<VectorFile>(r#""[-0.291 + 0.05*cos(t), -0.399, 0.339, 0.437]""#)
        .compile(&Variables::default())
        .unwrap();
    let v = c.sample(0.0, 0.0, &[]).unwrap();
    assert!((v.x - (-0.241)).abs() < 1e-15);
    assert_eq!(v.w, 0.437);
}

#[test]
fn vector_catmull_rom_track_matches_interp() {
    let v = vec3(
        r#"{ interpolate = "catmull-rom", keys = [ { t = 0.0, value = [0, 0, 0] },
             { t = 1.0, value = [1, 2, 0] }, { t = 2.5, value = [3, 0, 1] } ] }"#,
    );
    let times = [0.0, 1.0, 2.5];
    let keys = [
        DVec3::ZERO,
        DVec3::new(1.0, 2.0, 0.0),
        DVec3::new(3.0, 0.0, 1.0),
    ]
    .map(VectorKey::new);
    let direct = Track::new(
        &times,
        VectorCurve::new(VectorMode::CatmullRom, &times, &keys).unwrap(),
    )
    .unwrap();
    for t in [0.0, 0.3, 1.0, 1.9, 2.5, 3.0] {
        assert_eq!(v.sample(t, 0.0, &[]).unwrap(), direct.sample(t));
    }
    assert_eq!(v.key_times(), Some(&times[..]));
}

#[test]
fn vector_hermite_tangents_and_bezier_handles() {
    let h = vec3(
        r#"{ interpolate = "hermite", keys = [
             { t = 0.0, value = [0, 0, 0], out_tangent = [1, 0, 0] },
             { t = 2.0, value = [1, 0, 0], in_tangent = [0, 3, 0], out_tangent = [0, 3, 0] },
             { t = 3.0, value = [1, 1, 0] } ] }"#,
    );
    let times = [0.0, 2.0, 3.0];
    let keys = [
        VectorKey {
            value: DVec3::ZERO,
            in_tangent: None,
            out_tangent: Some(DVec3::X),
        },
        VectorKey::hermite(DVec3::X, DVec3::Y * 3.0, DVec3::Y * 3.0),
        VectorKey::new(DVec3::new(1.0, 1.0, 0.0)),
    ];
    let direct = VectorCurve::new(VectorMode::Hermite, &times, &keys).unwrap();
    for t in [0.0, 0.5, 1.5, 2.0, 2.7, 3.0] {
        assert_eq!(h.sample(t, 0.0, &[]).unwrap(), direct.sample(t));
    }

    let b = vec3(
        r#"{ interpolate = "bezier", keys = [
             { t = 0.0, value = [0, 0, 0], handle_out = [0, 1, 0] },
             { t = 1.0, value = [1, 0, 0], handle_in = [1, 1, 0] } ] }"#,
    );
    // The Bezier curve with controls (0,0), (0,1), (1,1), (1,0) at u = 1/2 is (1/2, 3/4).
    let mid = b.sample(0.5, 0.0, &[]).unwrap();
    assert!(
        (mid - DVec3::new(0.5, 0.75, 0.0)).length() < 1e-15,
        "{mid:?}"
    );
}

#[test]
fn track_as_toml_sections() {
    #[derive(Deserialize)]
    struct Object {
        translate: VectorFile,
        rotate: RotationFile,
    }
    let o: Object = toml::from_str(
        r#"
        [translate]
        interpolate = "linear"
        [[translate.keys]]
        t = 0.0
        value = [0, 0, 0]
        [[translate.keys]]
        t = 2.0
        value = [2, 0, 0]

        [rotate]
        interpolate = "euler"
        order = "XYZ"
        keys = [
          { t = 0.0, euler_deg = [0.0, 0.0, 0.0] },
          { t = 4.0, axis_deg = [1.0, 1.0, 1.0], angle_deg = 120.0 },
        ]
        "#,
    )
    .unwrap();
    let vars = Variables::default();
    let tr: AnimatedVec3 = o.translate.compile(&vars).unwrap();
    assert_eq!(tr.sample(1.0, 24.0, &[]).unwrap(), DVec3::X);
    let r = o.rotate.compile_rotation(&vars).unwrap();
    // 120° about (1,1,1) is the cyclic permutation x -> y -> z: XYZ angles (90, 0, 90).
    let end = quat_at(&r, 4.0);
    assert_same_rotation(
        end,
        DQuat::from_axis_angle(DVec3::ONE.normalize(), 120f64.to_radians()),
        1e-12,
    );
}

// ---- rotations ----

#[test]
fn constant_rotation_forms() {
    let e = rotation("{ euler_deg = [10.0, 20.0, 30.0], order = \"zyx\" }");
    assert!(e.is_constant());
    assert_eq!(e.key_times(), None);
    let seq = EulerSeq::parse("zyx").unwrap();
    let want = euler_to_quat(
        seq,
        DVec3::new(10.0, 20.0, 30.0) * (std::f64::consts::PI / 180.0),
    );
    assert_same_rotation(quat_at(&e, 0.0), want, 1e-15);

    let a = rotation("{ axis_deg = [0.0, 2.0, 0.0], angle_deg = 45.0 }");
    assert!(a.is_constant());
    assert_eq!(
        quat_at(&a, 1.0),
        DQuat::from_axis_angle(DVec3::Y, 45f64.to_radians())
    );

    let q = rotation("{ quat_wxyz = [1.0, 0.0, 0.0, 0.0] }");
    assert_eq!(quat_at(&q, 0.0), DQuat::IDENTITY);
    // Not unit length: normalized; w first.
    let q = rotation("{ quat_wxyz = [1, 1, 0, 0] }");
    assert_same_rotation(
        quat_at(&q, 0.0),
        DQuat::from_axis_angle(DVec3::X, std::f64::consts::FRAC_PI_2),
        1e-15,
    );

    let m = rotation("{ matrix = [[0, -1, 0], [1, 0, 0], [0, 0, 1]] }");
    // Rows: x -> y, a quarter turn about z.
    assert_same_rotation(
        quat_at(&m, 0.0),
        DQuat::from_axis_angle(DVec3::Z, std::f64::consts::FRAC_PI_2),
        1e-15,
    );
    let id = rotation("{ matrix = [[1,0,0],[0,1,0],[0,0,1]] }");
    assert_eq!(quat_at(&id, 0.0), DQuat::IDENTITY);
}

#[test]
fn euler_default_order_is_intrinsic_xyz() {
    let r = rotation("{ euler_deg = [30, 40, 50] }");
    let want = euler_to_quat(
        EulerSeq::parse("XYZ").unwrap(),
        DVec3::new(30f64.to_radians(), 40f64.to_radians(), 50f64.to_radians()),
    );
    assert_eq!(quat_at(&r, 0.0), want);
}

#[test]
fn euler_constants_of_all_24_sequences() {
    let angles = [
        [10.0, 20.0, 30.0],
        [-170.0, 89.0, 45.5],
        [0.0, 180.0, -90.0],
    ];
    for seq in EulerSeq::ALL {
        for a in angles {
            let text = format!(
                "{{ euler_deg = [{}, {}, {}], order = \"{seq}\" }}",
                a[0], a[1], a[2]
            );
            let r = rotation(&text);
            let rad = DVec3::new(a[0], a[1], a[2]).to_array().map(f64::to_radians);
            let want = euler_to_quat(seq, DVec3::from_array(rad));
            assert_eq!(quat_at(&r, 0.0), want, "{text}");
            // As a key of an euler track in its own sequence too.
            let text = format!(
                "{{ interpolate = \"euler\", order = \"{seq}\", keys = [ {{ t = 0, euler_deg = [{}, {}, {}] }} ] }}",
                a[0], a[1], a[2]
            );
            assert_eq!(quat_at(&rotation(&text), 5.0), want, "{text}");
        }
    }
}

#[test]
fn slerp_track_equals_interp() {
    let r = rotation(
        r#"{ interpolate = "slerp", keys = [
             { t = 0.0, quat_wxyz = [1, 0, 0, 0] },
             { t = 1.0, axis_deg = [1, 0, 0], angle_deg = 90.0 },
             { t = 2.0, euler_deg = [0, 90, 0], order = "ZYX" },
             { t = 3.5, matrix = [[0, -1, 0], [1, 0, 0], [0, 0, 1]] } ] }"#,
    );
    let times = [0.0, 1.0, 2.0, 3.5];
    let keys = [
        RotationKey::Quat(DQuat::IDENTITY),
        RotationKey::Quat(DQuat::from_axis_angle(DVec3::X, 90f64.to_radians())),
        RotationKey::Euler {
            seq: EulerSeq::parse("ZYX").unwrap(),
            angles: DVec3::new(0.0, 90f64.to_radians(), 0.0),
        },
        RotationKey::Matrix(mat_from_rows([
            [0.0, -1.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
        ])),
    ];
    let curve =
        RotationCurve::new(RotationMode::Slerp, &times, &keys, EulerSeq::default()).unwrap();
    let direct = Track::new(&times, curve).unwrap();
    assert_eq!(r.key_times(), Some(&times[..]));
    assert!(!r.is_constant());
    for t in [-1.0, 0.0, 0.25, 0.5, 1.0, 1.3, 2.0, 2.9, 3.5, 9.0] {
        assert_eq!(r.sample(t, 0.0, &[]).unwrap(), direct.sample(t), "t = {t}");
    }
}

#[test]
fn every_rotation_mode_compiles_and_hits_the_end_keys() {
    for mode in RotationMode::ALL {
        let text = format!(
            r#"{{ interpolate = "{mode}", keys = [ {{ t = 0, quat_wxyz = [1, 0, 0, 0] }},
                {{ t = 1, axis_deg = [0, 1, 0], angle_deg = 60 }},
                {{ t = 2, euler_deg = [30, 0, 10] }} ] }}"#
        );
        let r = rotation(&text);
        let end = r.sample(2.0, 0.0, &[]).unwrap();
        let want = euler_to_quat(
            EulerSeq::default(),
            DVec3::new(30f64.to_radians(), 0.0, 10f64.to_radians()),
        );
        match end {
            Orientation::Rotation(q) => assert_same_rotation(q, want, 1e-9),
            Orientation::Linear(m) => {
                assert_eq!(mode, RotationMode::MatrixLerp);
                assert!((m - DMat3::from_quat(want)).abs_diff_eq(DMat3::ZERO, 1e-12));
            }
        }
    }
}

#[test]
fn key_order_overrides_track_order() {
    // The track order applies to keys without one; a key's own order wins.
    let r = rotation(
        r#"{ interpolate = "step", order = "zxz", keys = [
             { t = 0, euler_deg = [10, 20, 30] }, { t = 1, euler_deg = [10, 20, 30], order = "XYZ" } ] }"#,
    );
    let rad = DVec3::new(10f64.to_radians(), 20f64.to_radians(), 30f64.to_radians());
    let zxz = euler_to_quat(EulerSeq::parse("zxz").unwrap(), rad);
    let xyz = euler_to_quat(EulerSeq::parse("XYZ").unwrap(), rad);
    assert_same_rotation(quat_at(&r, 0.5), zxz, 1e-15);
    assert_same_rotation(quat_at(&r, 1.0), xyz, 1e-15);
}

#[test]
fn turntable_formula_three_seconds_is_270_about_y() {
    let r = rotation(r#"{ axis_deg = [0, 1, 0], angle_deg = "90 * t" }"#);
    assert!(!r.is_constant());
    let (axis, angle) = r.turn().unwrap();
    assert_eq!(axis, DVec3::Y);
    assert_eq!(angle.formula(), Some("90 * t"));
    let q = quat_at(&r, 3.0);
    assert_eq!(q, DQuat::from_axis_angle(DVec3::Y, 270f64.to_radians()));
    // 270° about +y is 90° about −y.
    assert_same_rotation(
        q,
        DQuat::from_axis_angle(-DVec3::Y, 90f64.to_radians()),
        1e-15,
    );
    let x = q * DVec3::X;
    assert!((x - DVec3::Z).length() < 1e-15, "{x:?}");
}

#[test]
fn turntable_track_runs_past_a_full_turn() {
    let r = rotation(
        r#"{ axis_deg = [0, 1, 0], angle_deg = { interpolate = "linear",
             keys = [ { t = 0.0, value = 0.0 }, { t = 8.0, value = 720.0 } ] } }"#,
    );
    assert_eq!(r.key_times(), Some(&[0.0, 8.0][..]));
    // Half way is 360°: the identity rotation (as the quaternion −1).
    let q = quat_at(&r, 4.0);
    assert_same_rotation(q, DQuat::IDENTITY, 1e-12);
    assert!(q.w < 0.0);
    // At 1 s, 90°; at 3 s, 270°: the shortest path could never give these in one segment.
    assert_same_rotation(
        quat_at(&r, 3.0),
        DQuat::from_axis_angle(DVec3::Y, 270f64.to_radians()),
        1e-12,
    );
}

#[test]
fn constant_angle_formula_turn_is_constant() {
    let r = rotation(r#"{ axis_deg = [0, 0, 1], angle_deg = "30 + 15" }"#);
    assert!(r.is_constant());
    assert_eq!(
        quat_at(&r, 7.0),
        DQuat::from_axis_angle(DVec3::Z, 45f64.to_radians())
    );
}

#[test]
fn matrix_lerp_accepts_any_matrix_and_returns_linear() {
    let r = rotation(
        r#"{ interpolate = "matrix-lerp", keys = [
             { t = 0, matrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] },
             { t = 1, matrix = [[2, 0.5, 0], [0, 1, 0], [0, 0, 0]] } ] }"#,
    );
    match r.sample(0.5, 12.0, &[]).unwrap() {
        Orientation::Linear(m) => {
            let want = mat_from_rows([[1.5, 0.25, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.5]]);
            assert!(m.abs_diff_eq(want, 1e-15), "{m:?}");
        }
        o => panic!("expected a linear map, got {o:?}"),
    }
    // Also with rotation keys, the lerp of two rotations is not a rotation.
    let r = rotation(
        r#"{ interpolate = "matrix-lerp", keys = [ { t = 0, quat_wxyz = [1, 0, 0, 0] },
             { t = 1, axis_deg = [0, 0, 1], angle_deg = 90 } ] }"#,
    );
    let o = r.sample(0.5, 0.0, &[]).unwrap();
    assert!(o.quat().is_none());
    assert!((o.matrix().determinant() - 0.5).abs() < 1e-12);
}

#[test]
fn aim_forms_compile_for_the_scene_layer() {
    let vars = Variables::default();
    let aim = |text: &str| match ok::<RotationFile>(text).compile(&vars).unwrap() {
        CompiledRotation::Aim(a) => a,
        CompiledRotation::Rotation(_) => panic!("`{text}` is an aim"),
    };
    let a = aim("{ look_at = [0, 1, 0] }");
    match &a.target {
        AimTarget::Point(p) => assert_eq!(p.as_constant(), Some(DVec3::Y)),
        t => panic!("{t:?}"),
    }
    assert_eq!(a.up.as_constant(), Some(DVec3::Y));
    let a = aim(r#"{ look_at = "[sin(t), 0, 0]", up = [0, 0, 1] }"#);
    assert!(matches!(&a.target, AimTarget::Point(p) if !p.is_constant()));
    assert_eq!(a.up.as_constant(), Some(DVec3::Z));
    let a = aim(r#"{ look_at_object = "ball" }"#);
    assert!(matches!(&a.target, AimTarget::Object(n) if n == "ball"));
    let a = aim("{ along_path = true, up = [0, 1, 0] }");
    assert!(matches!(a.target, AimTarget::AlongPath));
    // Where an aim makes no sense.
    let e = ok::<RotationFile>("{ along_path = true }")
        .compile_rotation(&vars)
        .unwrap_err();
    assert_eq!(e, ValueError::AimNotAllowed);
}

#[test]
fn file_types_hold_what_was_written() {
    assert_eq!(ok::<ScalarFile>("2"), ScalarFile::Constant(2.0));
    assert_eq!(
        ok::<VectorFile>("\"[t, 0, 0]\""),
        VectorFile::Formula("[t, 0, 0]".into())
    );
    assert_eq!(
        ok::<RotationFile>("{ axis_deg = [0, 1, 0], angle_deg = 45 }"),
        RotationFile::Constant(OrientationFile::AxisAngle {
            axis_deg: vec![0.0, 1.0, 0.0],
            angle_deg: 45.0
        })
    );
    assert_eq!(
        ok::<RotationFile>("{ axis_deg = [0, 1, 0], angle_deg = \"90 * t\" }"),
        RotationFile::Turn {
            axis_deg: vec![0.0, 1.0, 0.0],
            angle_deg: ScalarFile::Formula("90 * t".into())
        }
    );
    match ok::<RotationFile>(
        r#"{ interpolate = "squad", order = "zyx", easing = "out", keys = [ { t = 1, euler_deg = [1, 2, 3] } ] }"#,
    ) {
        RotationFile::Track(t) => {
            assert_eq!(t.interpolate, "squad");
            assert_eq!(t.order.as_deref(), Some("zyx"));
            assert_eq!(t.easing.as_deref(), Some("out"));
            assert_eq!(
                t.keys[0],
                RotationKeyFile {
                    t: 1.0,
                    orientation: OrientationFile::Euler {
                        euler_deg: vec![1.0, 2.0, 3.0],
                        order: None
                    },
                    in_tangent: None,
                    out_tangent: None,
                }
            );
        }
        r => panic!("{r:?}"),
    }
}

#[test]
fn samplers_are_send_sync_clone() {
    fn check<T: Send + Sync + Clone + 'static>() {}
    check::<AnimatedScalar>();
    check::<AnimatedVec3>();
    check::<AnimatedVec4>();
    check::<AnimatedRotation>();
    check::<CompiledRotation>();
    check::<ValueError>();
}
