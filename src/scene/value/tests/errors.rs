//! Every error class of compiling and sampling, and of reading the TOML forms.

use super::*;
use crate::interp::key_times::KeyTimeProblem;
use crate::interp::named::UnknownName;
use crate::interp::vector::TangentSide;

fn vars() -> Variables {
    Variables::default()
}

fn scalar_err(value: &str) -> ValueError {
    match ok::<ScalarFile>(value).compile(&vars()) {
        Ok(v) => panic!("`{value}` compiled: {v:?}"),
        Err(e) => e,
    }
}

fn vec3_err(value: &str) -> ValueError {
    match ok::<VectorFile>(value).compile::<DVec3>(&vars()) {
        Ok(v) => panic!("`{value}` compiled: {v:?}"),
        Err(e) => e,
    }
}

fn rotation_err(value: &str) -> ValueError {
    match ok::<RotationFile>(value).compile(&vars()) {
        Ok(v) => panic!("`{value}` compiled: {v:?}"),
        Err(e) => e,
    }
}

/// The TOML error of a text that must not deserialize into `T`.
fn toml_err<T: DeserializeOwned + std::fmt::Debug>(value: &str) -> String {
    match parse::<T>(value) {
        Ok(v) => panic!("`{value}` parsed: {v:?}"),
        Err(e) => e.to_string(),
    }
}

fn contains(message: &str, parts: &[&str]) {
    for p in parts {
        assert!(message.contains(p), "`{p}` not in:\n{message}");
    }
}

// ---- names ----

#[test]
fn unknown_vector_interpolation_lists_the_modes() {
    let e = vec3_err(r#"{ interpolate = "slerp", keys = [ { t = 0, value = [0, 0, 0] } ] }"#);
    assert_eq!(e.fields(), ["interpolate"]);
    assert!(matches!(
        e.innermost(),
        ValueError::UnknownName(UnknownName {
            what: "vector interpolation",
            ..
        })
    ));
    contains(
        &e.to_string(),
        &[
            "interpolate: unknown vector interpolation \"slerp\"",
            "step, linear, catmull-rom, centripetal, hermite, bezier, bspline",
        ],
    );
    let e = scalar_err(r#"{ interpolate = "cubic", keys = [ { t = 0, value = 0 } ] }"#);
    contains(&e.to_string(), &["cubic", "catmull-rom"]);
}

#[test]
fn unknown_rotation_interpolation_lists_the_modes() {
    let e = rotation_err(
        r#"{ interpolate = "linear", keys = [ { t = 0, quat_wxyz = [1, 0, 0, 0] } ] }"#,
    );
    assert!(matches!(
        e.innermost(),
        ValueError::UnknownName(UnknownName {
            what: "rotation interpolation",
            ..
        })
    ));
    contains(
        &e.to_string(),
        &[
            "\"linear\"",
            "step, matrix-lerp, euler, nlerp, slerp, squad, bezier, bspline, spline",
        ],
    );
}

#[test]
fn unknown_easing_and_extrapolation() {
    let e = scalar_err(
        r#"{ interpolate = "linear", easing = "smooth", keys = [ { t = 0, value = 0 } ] }"#,
    );
    assert_eq!(e.fields(), ["easing"]);
    contains(&e.to_string(), &["smooth", "none, in, out, in-out"]);
    let e = scalar_err(
        r#"{ interpolate = "linear", extrapolate = "loop", keys = [ { t = 0, value = 0 } ] }"#,
    );
    assert_eq!(e.fields(), ["extrapolate"]);
    contains(&e.to_string(), &["loop", "hold, cycle, ping-pong"]);
}

#[test]
fn unknown_euler_order() {
    for order in ["XYY", "abc", "XyZ", "XYZW", ""] {
        let e = rotation_err(&format!("{{ euler_deg = [0, 0, 0], order = \"{order}\" }}"));
        assert_eq!(e.fields(), ["order"], "{order}");
        assert!(matches!(e.innermost(), ValueError::UnknownOrder { .. }));
        contains(
            &e.to_string(),
            &["expected e.g. \"XYZ\" (intrinsic", "or \"xyz\" (extrinsic"],
        );
    }
    let e = rotation_err(
        r#"{ interpolate = "euler", order = "QQQ", keys = [ { t = 0, euler_deg = [0, 0, 0] } ] }"#,
    );
    assert_eq!(e.fields(), ["order"]);
    assert_eq!(e.key_index(), None);
    let e = rotation_err(
        r#"{ interpolate = "slerp", keys = [ { t = 0, quat_wxyz = [1, 0, 0, 0] },
             { t = 1, euler_deg = [0, 0, 0], order = "xYz" } ] }"#,
    );
    assert_eq!(e.key_index(), Some(1));
    assert_eq!(e.fields(), ["order"]);
    contains(
        &e.to_string(),
        &["key 1: order: unknown Euler order", "mixed case"],
    );
}

// ---- keys ----

#[test]
fn key_times_must_be_finite_and_increasing() {
    let e = vec3_err(
        r#"{ interpolate = "linear", keys = [ { t = 0, value = [0, 0, 0] },
             { t = 2, value = [1, 0, 0] }, { t = 1.5, value = [2, 0, 0] } ] }"#,
    );
    assert_eq!(e.key_index(), Some(2));
    assert_eq!(
        e.innermost(),
        &ValueError::KeyTime(KeyTimeProblem::NotIncreasing {
            time: 1.5,
            previous: 2.0
        })
    );
    contains(
        &e.to_string(),
        &["key 2:", "t = 1.5", "t = 2", "increase strictly"],
    );
    // Equal times are not increasing either.
    let e = scalar_err(
        r#"{ interpolate = "step", keys = [ { t = 1, value = 0 }, { t = 1, value = 1 } ] }"#,
    );
    assert_eq!(e.key_index(), Some(1));
    let e = rotation_err(
        r#"{ interpolate = "slerp", keys = [ { t = nan, quat_wxyz = [1, 0, 0, 0] } ] }"#,
    );
    assert_eq!(e.key_index(), Some(0));
    assert!(matches!(
        e.innermost(),
        ValueError::KeyTime(KeyTimeProblem::NotFinite { .. })
    ));
    let e = scalar_err(
        r#"{ interpolate = "linear", keys = [ { t = 0, value = 0 }, { t = inf, value = 1 } ] }"#,
    );
    assert_eq!(e.key_index(), Some(1));
    contains(&e.to_string(), &["key 1:", "not finite"]);
    // Key times are limited (so that no span overflows).
    let e = scalar_err(
        r#"{ interpolate = "linear", keys = [ { t = 0, value = 0 }, { t = 1e10, value = 1 } ] }"#,
    );
    assert_eq!(e.key_index(), Some(1));
    assert_eq!(
        e.innermost(),
        &ValueError::KeyTime(KeyTimeProblem::OutOfRange {
            time: 1e10,
            limit: 1e9
        })
    );
    contains(&e.to_string(), &["t = 1e10 is beyond the limit of ±1e9 s"]);
    scalar(
        r#"{ interpolate = "linear", extrapolate = "ping-pong", keys = [ { t = -1e9, value = 0 }, { t = 1e9, value = 1 } ] }"#,
    );
    // Huge numbers are written with an exponent.
    let e = scalar_err(
        r#"{ interpolate = "linear", keys = [ { t = 0, value = 0 }, { t = -1e3, value = 1 } ] }"#,
    );
    contains(
        &e.to_string(),
        &["t = -1000 is not after the previous key's t = 0"],
    );
}

#[test]
fn empty_keys() {
    let e = scalar_err(r#"{ interpolate = "linear", keys = [] }"#);
    assert_eq!(e, ValueError::NoKeys);
    let e = rotation_err(r#"{ interpolate = "slerp", keys = [] }"#);
    assert_eq!(e, ValueError::NoKeys);
}

#[test]
fn hermite_needs_tangents() {
    let e = vec3_err(
        r#"{ interpolate = "hermite", keys = [ { t = 0, value = [0, 0, 0] }, { t = 1, value = [1, 0, 0] } ] }"#,
    );
    assert_eq!(e, ValueError::HermiteWithoutTangents);
    contains(
        &e.to_string(),
        &["in_tangent", "out_tangent", "catmull-rom"],
    );
    let e = scalar_err(
        r#"{ interpolate = "hermite", keys = [ { t = 0, value = 0, out_tangent = 1 },
             { t = 1, value = 1, in_tangent = 0 }, { t = 2, value = 0 } ] }"#,
    );
    assert_eq!(e.key_index(), Some(1));
    assert_eq!(
        e.innermost(),
        &ValueError::MissingTangent {
            side: TangentSide::Out
        }
    );
    contains(&e.to_string(), &["key 1:", "`out_tangent`"]);
}

#[test]
fn fields_of_another_mode_are_errors() {
    let e = vec3_err(
        r#"{ interpolate = "linear", keys = [ { t = 0, value = [0, 0, 0], in_tangent = [1, 0, 0] } ] }"#,
    );
    assert_eq!(e.key_index(), Some(0));
    contains(&e.to_string(), &["`in_tangent`", "hermite", "`linear`"]);
    let e = scalar_err(
        r#"{ interpolate = "hermite", keys = [ { t = 0, value = 0, out_tangent = 1, handle_out = 2 } ] }"#,
    );
    contains(&e.to_string(), &["`handle_out`", "bezier", "`hermite`"]);
}

#[test]
fn constant_speed_and_easing_conflict() {
    let e = scalar_err(
        r#"{ interpolate = "linear", easing = "in", constant_speed = true,
             keys = [ { t = 0, value = 0 }, { t = 1, value = 1 } ] }"#,
    );
    assert!(matches!(e, ValueError::ConflictingOptions(_)));
    contains(&e.to_string(), &["constant_speed", "easing"]);
}

// ---- numbers ----

#[test]
fn non_finite_numbers() {
    assert!(matches!(scalar_err("nan"), ValueError::NonFinite { .. }));
    contains(&scalar_err("inf").to_string(), &["inf is not finite"]);
    contains(
        &vec3_err("[1, nan, 0]").to_string(),
        &["[1, NaN, 0] is not finite"],
    );
    let e = vec3_err(
        r#"{ interpolate = "hermite", keys = [ { t = 0, value = [0, 0, 0], out_tangent = [0, -inf, 0] },
             { t = 1, value = [0, 0, 0] } ] }"#,
    );
    assert_eq!(e.key_index(), Some(0));
    assert_eq!(e.fields(), ["out_tangent"]);
    for (text, field) in [
        ("{ euler_deg = [0, inf, 0] }", "euler_deg"),
        ("{ axis_deg = [0, 1, 0], angle_deg = inf }", "angle_deg"),
        ("{ axis_deg = [0, nan, 0], angle_deg = 1 }", "axis_deg"),
        ("{ quat_wxyz = [nan, 0, 0, 0] }", "quat_wxyz"),
        ("{ matrix = [[1, 0, 0], [0, nan, 0], [0, 0, 1]] }", "matrix"),
        (
            "{ axis_deg = [0, 1, 0], angle_deg = { interpolate = \"linear\", keys = [ { t = 0, value = nan } ] } }",
            "angle_deg",
        ),
    ] {
        let e = rotation_err(text);
        assert_eq!(e.fields().first(), Some(&field), "{text}: {e}");
        assert!(
            matches!(e.innermost(), ValueError::NonFinite { .. }),
            "{text}: {e}"
        );
    }
}

#[test]
fn wrong_component_counts() {
    let e = vec3_err("[1, 2]");
    assert_eq!(
        e,
        ValueError::ComponentCount {
            expected: 3,
            found: 2
        }
    );
    contains(&e.to_string(), &["expected 3 numbers, found 2"]);
    let e = ok::<VectorFile>("[1, 2, 3]")
        .compile::<DVec4>(&vars())
        .unwrap_err();
    assert_eq!(
        e,
        ValueError::ComponentCount {
            expected: 4,
            found: 3
        }
    );
    let e = vec3_err(
        r#"{ interpolate = "step", keys = [ { t = 0, value = [0, 0, 0] }, { t = 1, value = [0, 0] } ] }"#,
    );
    assert_eq!(e.key_index(), Some(1));
    assert_eq!(e.fields(), ["value"]);
    contains(
        &e.to_string(),
        &["key 1: value: expected 3 numbers, found 2"],
    );
    for (text, field) in [
        ("{ euler_deg = [0, 0] }", "euler_deg"),
        ("{ axis_deg = [0, 1, 0, 0], angle_deg = 1 }", "axis_deg"),
        ("{ quat_wxyz = [1, 0, 0] }", "quat_wxyz"),
    ] {
        let e = rotation_err(text);
        assert_eq!(e.fields(), [field], "{text}");
        assert!(matches!(e.innermost(), ValueError::ComponentCount { .. }));
    }
    let e = rotation_err("{ matrix = [[1, 0, 0], [0, 1, 0]] }");
    contains(
        &e.to_string(),
        &["matrix: a matrix is 3 rows of 3 numbers", "found 2 rows"],
    );
    let e = rotation_err("{ matrix = [[1, 0, 0], [0, 1, 0, 0], [0, 0, 1]] }");
    contains(&e.to_string(), &["found row 1 with 4 numbers"]);
    // A vector formula of the wrong length.
    let e = vec3_err("\"[t, 0]\"");
    contains(
        &e.to_string(),
        &["formula `[t, 0]`", "expected 3 components, found 2"],
    );
}

#[test]
fn zero_axis_and_zero_quaternion() {
    let e = rotation_err("{ axis_deg = [0, 0, 0], angle_deg = 30 }");
    assert_eq!(e.fields(), ["axis_deg"]);
    assert_eq!(e.innermost(), &ValueError::ZeroAxis);
    contains(&e.to_string(), &["axis_deg: the axis has zero length"]);
    let e = rotation_err(r#"{ axis_deg = [0, 0, 0], angle_deg = "90 * t" }"#);
    assert_eq!(e.innermost(), &ValueError::ZeroAxis);
    let e = rotation_err(
        r#"{ interpolate = "nlerp", keys = [ { t = 0, quat_wxyz = [1, 0, 0, 0] },
             { t = 1, axis_deg = [0, 0, 0], angle_deg = 5 } ] }"#,
    );
    assert_eq!(e.key_index(), Some(1));
    assert_eq!(e.innermost(), &ValueError::ZeroAxis);
    let e = rotation_err("{ quat_wxyz = [0, 0, 0, 0] }");
    assert_eq!(e.innermost(), &ValueError::ZeroQuaternion);
    // Tiny and huge axes are fine: they are scaled before normalizing.
    for axis in ["[0, 1e-300, 0]", "[0, 1e300, 1e300]"] {
        rotation(&format!("{{ axis_deg = {axis}, angle_deg = 10 }}"));
    }
}

#[test]
fn matrices_must_be_rotations_except_in_matrix_lerp() {
    let e = rotation_err("{ matrix = [[2, 0, 0], [0, 1, 0], [0, 0, 1]] }");
    assert!(matches!(e.innermost(), ValueError::NotARotation { .. }));
    contains(
        &e.to_string(),
        &["not a rotation", "det = 2", "matrix-lerp"],
    );
    // A reflection is not a rotation.
    let e = rotation_err("{ matrix = [[-1, 0, 0], [0, 1, 0], [0, 0, 1]] }");
    assert!(matches!(e.innermost(), ValueError::NotARotation { .. }));
    let text = |mode: &str| {
        format!(
            r#"{{ interpolate = "{mode}", keys = [ {{ t = 0, quat_wxyz = [1, 0, 0, 0] }},
                {{ t = 1, matrix = [[2, 0.5, 0], [0, 1, 0], [0, 0, 0]] }} ] }}"#
        )
    };
    for mode in RotationMode::ALL {
        if mode == RotationMode::MatrixLerp {
            rotation(&text(mode.name()));
            continue;
        }
        let e = rotation_err(&text(mode.name()));
        assert_eq!(e.key_index(), Some(1), "{mode}");
        assert_eq!(e.fields(), ["matrix"]);
        assert!(
            matches!(e.innermost(), ValueError::NotARotation { .. }),
            "{mode}: {e}"
        );
        contains(
            &e.to_string(),
            &["key 1: matrix: the matrix is not a rotation"],
        );
    }
}

// ---- formulas ----

#[test]
fn formulas_that_do_not_parse() {
    let e = scalar_err("\"sin(\"");
    assert!(matches!(e, ValueError::Formula { .. }));
    contains(&e.to_string(), &["formula `sin(`", "column"]);
    let e = scalar_err("\"speed * t\"");
    contains(
        &e.to_string(),
        &["unknown", "`speed`", "allowed variables: t, frame"],
    );
    let e = vec3_err("\"0, t, 0\"");
    contains(&e.to_string(), &["brackets"]);
    let e = scalar_err("\"\"");
    contains(&e.to_string(), &["empty formula"]);
    // Known with the variable.
    let with = Variables::new(&["speed"]).unwrap();
    ok::<ScalarFile>("\"speed * t\"").compile(&with).unwrap();
    let e = rotation_err(r#"{ axis_deg = [0, 1, 0], angle_deg = "90 * tt" }"#);
    assert_eq!(e.fields(), ["angle_deg"]);
    contains(&e.to_string(), &["angle_deg: formula `90 * tt`", "`tt`"]);
}

#[test]
fn constant_formula_that_is_not_finite() {
    let e = scalar_err("\"1/0\"");
    assert!(matches!(e, ValueError::ConstantFormulaNotFinite { .. }));
    contains(&e.to_string(), &["`1/0`", "inf"]);
    let e = vec3_err("\"[0, sqrt(-1), 0]\"");
    assert!(matches!(e, ValueError::ConstantFormulaNotFinite { .. }));
}

#[test]
fn non_finite_samples_name_the_time() {
    let s = scalar("\"ln(t)\"");
    let e = s.sample(0.0, 0.0, &[]).unwrap_err();
    assert_eq!(
        e,
        ValueError::NonFiniteSample {
            formula: "ln(t)".into(),
            component: None,
            value: f64::NEG_INFINITY,
            t: 0.0,
            frame: 0.0
        }
    );
    contains(
        &e.to_string(),
        &["formula `ln(t)` gave -inf at t = 0 s (frame 0)"],
    );
    assert!(s.sample(1.0, 24.0, &[]).is_ok());
    let v = vec3("\"[0, 1 / (t - 2), 0]\"");
    let e = v.sample(2.0, 48.0, &[]).unwrap_err();
    contains(&e.to_string(), &["in component 1 at t = 2 s (frame 48)"]);
    let r = rotation(r#"{ axis_deg = [0, 1, 0], angle_deg = "sqrt(1 - t)" }"#);
    let e = r.sample(3.0, 72.0, &[]).unwrap_err();
    contains(&e.to_string(), &["gave NaN at t = 3 s"]);
}

#[test]
fn non_finite_times_and_wrong_variable_counts() {
    let s = scalar("\"t\"");
    assert!(matches!(
        s.sample(f64::NAN, 0.0, &[]),
        Err(ValueError::NonFiniteTimeArgument { .. })
    ));
    assert!(matches!(
        s.sample(0.0, f64::INFINITY, &[]),
        Err(ValueError::NonFiniteTimeArgument { .. })
    ));
    let track = scalar(
        r#"{ interpolate = "linear", keys = [ { t = 0, value = 0 }, { t = 1, value = 1 } ] }"#,
    );
    assert!(track.sample(f64::NAN, 0.0, &[]).is_err());
    let r =
        rotation(r#"{ interpolate = "slerp", keys = [ { t = 0, quat_wxyz = [1, 0, 0, 0] } ] }"#);
    assert!(r.sample(f64::INFINITY, 0.0, &[]).is_err());
    assert_eq!(
        s.sample(0.0, 0.0, &[1.0]),
        Err(ValueError::VariableCount {
            expected: 0,
            found: 1
        })
    );
}

#[test]
fn invalid_variable_names() {
    for (names, part) in [
        (&["t"][..], "built in"),
        (&["frame"][..], "built in"),
        (&["sin"][..], "function or constant"),
        (&["2x"][..], "ASCII letters"),
        (&["a", "a"][..], "twice"),
    ] {
        let e = Variables::new(names).unwrap_err();
        assert!(matches!(e, ValueError::Variables(_)));
        contains(&e.to_string(), &["scene variables", part]);
    }
    let many: Vec<String> = (0..=Variables::MAX_EXTRA)
        .map(|i| format!("v{i}"))
        .collect();
    assert!(Variables::new(&many).is_err());
    assert!(Variables::new(&many[..Variables::MAX_EXTRA]).is_ok());
}

#[test]
fn aim_errors() {
    let e = rotation_err(r#"{ look_at_object = " " }"#);
    assert_eq!(e.innermost(), &ValueError::EmptyObjectName);
    let e = rotation_err("{ look_at = [0, 0, 0], up = [0, 0, 0] }");
    assert_eq!(e.fields(), ["up"]);
    assert_eq!(e.innermost(), &ValueError::ZeroVector);
    let e = rotation_err("{ look_at = [0, 0] }");
    assert_eq!(e.fields(), ["look_at"]);
}

// ---- reading the TOML ----

#[test]
fn unknown_keys_are_named() {
    for (text, key) in [
        ("{ quat_wxyz = [1, 0, 0, 0], colour = 1 }", "colour"),
        (
            r#"{ interpolate = "slerp", keys = [ { t = 0, quat_wxyz = [1, 0, 0, 0], w = 1 } ] }"#,
            "w",
        ),
        ("{ look_at = [0, 0, 0], upp = [0, 1, 0] }", "upp"),
    ] {
        let m = toml_err::<RotationFile>(text);
        contains(&m, &[&format!("unknown field `{key}`"), "line 1"]);
    }
    let m = toml_err::<ScalarFile>(r#"{ interpolate = "linear", ease = "in", keys = [] }"#);
    contains(&m, &["unknown field `ease`", "easing"]);
    let m = toml_err::<VectorFile>(
        r#"{ interpolate = "hermite", keys = [ { t = 0, value = [0, 0, 0], tangent = [1, 0, 0] } ] }"#,
    );
    contains(&m, &["unknown field `tangent`", "in_tangent"]);
    // In a document, the error points at the line of the key.
    let m = toml::from_str::<Wrap<RotationFile>>("\n[x]\nquat_wxyz = [1, 0, 0, 0]\nspin = 3\n")
        .unwrap_err()
        .to_string();
    contains(&m, &["line 4", "unknown field `spin`"]);
}

#[test]
fn rotation_tables_that_mix_forms() {
    for (text, parts) in [
        (
            "{ euler_deg = [0, 0, 0], quat_wxyz = [1, 0, 0, 0] }",
            &["`euler_deg`, `quat_wxyz` are all given"][..],
        ),
        (
            r#"{ keys = [ { t = 0, quat_wxyz = [1, 0, 0, 0] } ] }"#,
            &["needs both `interpolate` and `keys`"],
        ),
        (
            r#"{ interpolate = "slerp" }"#,
            &["needs both `interpolate` and `keys`"],
        ),
        (
            r#"{ interpolate = "slerp", euler_deg = [0, 0, 0], keys = [] }"#,
            &["in `keys`, not `euler_deg`"],
        ),
        (
            "{ quat_wxyz = [1, 0, 0, 0], order = \"XYZ\" }",
            &["`order` applies to `euler_deg` only"],
        ),
        (
            "{ axis_deg = [0, 1, 0] }",
            &["`axis_deg` needs `angle_deg`"],
        ),
        ("{ angle_deg = 30 }", &["`angle_deg` needs `axis_deg`"]),
        (
            "{ angle_deg = \"30 * t\" }",
            &["`angle_deg` needs `axis_deg`"],
        ),
        ("{ along_path = false }", &["means no aim"]),
        (
            "{ look_at = [0, 0, 0], look_at_object = \"a\" }",
            &["one of `look_at`"],
        ),
        (
            "{ look_at = [0, 0, 0], euler_deg = [0, 0, 0] }",
            &["cannot also have `euler_deg`"],
        ),
        (
            "{ up = [0, 1, 0], quat_wxyz = [1, 0, 0, 0] }",
            &["`up` belongs to an aim"],
        ),
        (
            "{ quat_wxyz = [1, 0, 0, 0], easing = \"in\" }",
            &["`easing`: these options belong to a track"],
        ),
        ("{}", &["a rotation needs a form"]),
        ("3", &["invalid type", "a rotation table"]),
        ("\"90 * t\"", &["a rotation table"]),
        (
            r#"{ interpolate = "slerp", keys = [ { t = 0 } ] }"#,
            &["a key needs an orientation"],
        ),
        (
            r#"{ interpolate = "slerp", keys = [ { quat_wxyz = [1, 0, 0, 0] } ] }"#,
            &["missing field `t`"],
        ),
        (
            r#"{ interpolate = "slerp", keys = [ { t = 0, axis_deg = [1, 0, 0], angle_deg = "t" } ] }"#,
            &["invalid type"],
        ),
    ] {
        let m = toml_err::<RotationFile>(text);
        contains(&m, parts);
    }
}

#[test]
fn wrong_toml_types() {
    contains(&toml_err::<VectorFile>("3"), &["an array of numbers"]);
    contains(&toml_err::<VectorFile>("[1, \"a\", 3]"), &["invalid type"]);
    contains(
        &toml_err::<ScalarFile>("[1, 2]"),
        &["a number, a formula string"],
    );
    contains(
        &toml_err::<ScalarFile>("true"),
        &["a number, a formula string"],
    );
    contains(
        &toml_err::<ScalarFile>(r#"{ keys = [ { t = 0, value = 0 } ] }"#),
        &["missing field `interpolate`"],
    );
    contains(
        &toml_err::<VectorFile>(r#"{ interpolate = "linear", keys = [ { t = 0 } ] }"#),
        &["missing field `value`"],
    );
}

// ---- regressions found by the property tests ----

#[test]
fn huge_key_spans_are_refused_before_ping_pong_overflows() {
    let e = rotation_err(
        r#"{ interpolate = "matrix-lerp", extrapolate = "ping-pong", keys = [
             { t = 0.01, quat_wxyz = [0, 0, 0, 3] }, { t = 1e308, quat_wxyz = [0, 0, 0, 148] } ] }"#,
    );
    assert_eq!(
        e.innermost(),
        &ValueError::KeyTime(KeyTimeProblem::OutOfRange {
            time: 1e308,
            limit: 1e9
        })
    );
}

#[test]
fn keys_closer_than_the_minimum_spacing() {
    let e = rotation_err(
        r#"{ interpolate = "squad", keys = [ { t = 0, quat_wxyz = [0, 0, 0, -46.5] },
             { t = 1e-320, quat_wxyz = [0, 0, -131.7, 0] }, { t = 4.01, quat_wxyz = [0, 0, 0, 181] } ] }"#,
    );
    assert_eq!(e.key_index(), Some(1));
    assert!(matches!(
        e.innermost(),
        ValueError::KeyTime(KeyTimeProblem::TooClose { .. })
    ));
    contains(
        &e.to_string(),
        &["key 1:", "at least 1e-6 s apart", "`step`"],
    );
}

#[test]
fn degenerate_keys_are_an_error_at_compile_time_never_a_nan_later() {
    // A half turn, the identity, the same half turn written with the other sign: the spherical
    // Bezier construction of the interpolation core bisects two opposite quaternions here.
    let text = r#"{ interpolate = "bezier", keys = [ { t = 0, quat_wxyz = [0, 0, -1, 0] },
                   { t = 1, quat_wxyz = [1, 0, 0, 0] }, { t = 2, quat_wxyz = [0, 0, 1, 0] } ] }"#;
    match ok::<RotationFile>(text).compile_rotation(&vars()) {
        Ok(r) => {
            for t in [-1.0, 0.0, 0.5, 1.0, 1.5, 2.0, 3.0] {
                assert!(r.sample(t, 0.0, &[]).is_ok(), "t = {t}");
            }
        }
        Err(e) => {
            assert!(matches!(e, ValueError::DegenerateSegment { .. }), "{e}");
            assert_eq!(e.key_index(), Some(0));
            contains(
                &e.to_string(),
                &["between key 0 and key 1", "add a key in between"],
            );
        }
    }
}
