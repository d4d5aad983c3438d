//! Tests of loading and animating whole scenes: the schema, the error classes (each with its
//! place in the file), the hierarchy, aim constraints, and agreement with the interpolation core.

use std::path::Path;

use glam::{DQuat, DVec3};

use super::{Scene, SceneError};
use crate::interp::euler::{EulerSeq, euler_to_quat};
use crate::interp::quat::slerp;

const HEAD: &str = r#"
[render]
resolution = [32, 18]
fps = 10
frames = [0, 20]
samples = 1
[camera]
position = [0, 2, 8]
look_at = [0, 0, 0]
"#;

fn load(body: &str) -> Result<Scene, SceneError> {
    Scene::from_text(&format!("{HEAD}{body}"), Path::new("test.toml"))
}

/// The error's message, its line and column (1-based, in the full text with HEAD).
fn error(body: &str) -> (String, Option<usize>, Option<usize>) {
    match load(body) {
        Ok(_) => panic!("expected an error for:\n{body}"),
        Err(SceneError::Invalid(d)) => (d.to_string(), d.line, d.column),
        Err(e) => panic!("expected an invalid-scene error, got {e}"),
    }
}

fn head_lines() -> usize {
    HEAD.matches('\n').count()
}

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).length() <= tol
}

fn same_rotation(a: DQuat, b: DQuat, tol: f64) -> bool {
    a.dot(b).abs() >= 1.0 - tol
}

#[test]
fn the_design_example_loads_and_renders_frames() {
    let text = r#"
[render]
resolution = [1280, 720]
fps = 24
frames = [0, 95]
samples = 4
max_depth = 5
seed = 0
output = "out/slerp_vs_euler/frame_####.png"
background = [0.55, 0.65, 0.85]

[camera]
position = [0.0, 3.0, 10.0]
look_at = [0.0, 1.0, 0.0]
fov_deg = 35.0

[[lights]]
kind = "point"
position = [6.0, 10.0, 6.0]
intensity = [300.0, 300.0, 300.0]

[materials.red]
albedo = [0.8, 0.15, 0.1]
specular = 0.3
shininess = 60.0

[materials.floor]
albedo = [0.9, 0.9, 0.9]
pattern = { checker = { scale = 1.0, other = [0.15, 0.15, 0.15] } }

[[objects]]
name = "table"
shape = { box = { half_size = [2.0, 0.1, 1.0] } }
material = "floor"

[[objects]]
name = "euler"
shape = { box = { half_size = [0.75, 0.25, 0.5] } }
material = "red"
translate = [-3.0, 1.0, 0.0]
[objects.rotate]
interpolate = "euler"
order = "XYZ"
keys = [
  { t = 0.0, euler_deg = [0.0, 0.0, 0.0] },
  { t = 4.0, axis_deg = [1.0, 1.0, 1.0], angle_deg = 120.0 },
]

[[objects]]
name = "ball"
parent = "table"
shape = { sphere = { radius = 0.3 } }
translate = "[0, abs(sin(6*t + 0.3)) * exp(-0.4*t), 0]"
"#;
    let scene = Scene::from_text(text, Path::new("design.toml")).unwrap();
    let s = scene.settings();
    assert_eq!(
        (s.render.width, s.render.height, s.fps, s.render.samples),
        (1280, 720, 24.0, 4)
    );
    assert_eq!((s.frames.first, s.frames.last), (0, 95));
    assert_eq!(scene.object_count(), 3);
    let frame = scene.at(48).unwrap();
    assert_eq!(frame.instances.len(), 3);
    assert_eq!(frame.lights.len(), 1);
    // Two named materials and the default of the ball, which names none.
    assert_eq!(frame.materials.len(), 3);
    // The ball bounces with the formula, on the table.
    let t = 48.0 / 24.0;
    let y = (6.0f64 * t + 0.3).sin().abs() * (-0.4 * t).exp();
    let ball = &scene.poses(48).unwrap()[2];
    assert!((ball.world_from_object.translation.y - y).abs() < 1e-12);
}

#[test]
fn unknown_keys_are_errors_with_a_suggestion_and_a_place() {
    let (msg, line, col) =
        error("[[objects]]\nname = \"a\"\nrotat = { quat_wxyz = [1, 0, 0, 0] }\n");
    assert!(
        msg.contains("unknown key `rotat`; did you mean `rotate`?"),
        "{msg}"
    );
    assert_eq!(line, Some(head_lines() + 3));
    assert_eq!(col, Some(1));
    let (msg, _, _) = error("[[objects]]\nname = \"a\"\nshape = { sphre = { radius = 1 } }\n");
    assert!(msg.contains("did you mean `sphere`?"), "{msg}");
    let (msg, _, _) = error("[rendr]\nfps = 3\n");
    assert!(msg.contains("did you mean `render`?"), "{msg}");
    assert!(msg.starts_with("test.toml:"), "{msg}");
}

#[test]
fn syntax_errors_name_the_line() {
    let (msg, line, _) = error("[[objects]]\nname = \"a\nshape = 1\n");
    assert_eq!(line, Some(head_lines() + 2), "{msg}");
}

#[test]
fn every_error_class_has_a_message_and_a_place() {
    // (body, a phrase of the message, the text the error must point at)
    let cases: &[(&str, &str, &str)] = &[
        (
            "[[objects]]\nname = \"a\"\nshape = { sphere = { radius = -1.0 } }\n",
            "radius",
            "-1.0",
        ),
        (
            "[[objects]]\nname = \"a\"\nshape = { sphere = { radius = nan } }\n",
            "finite",
            "nan",
        ),
        (
            "[[objects]]\nname = \"a\"\ntranslate = [0, inf, 0]\n",
            "finite",
            "[0, inf, 0]",
        ),
        (
            "[[objects]]\nname = \"a\"\nrotate = { axis_deg = [0, 0, 0], angle_deg = 30 }\n",
            "axis",
            "[0, 0, 0]",
        ),
        (
            "[[objects]]\nname = \"a\"\nrotate = { interpolate = \"slerp\", keys = [ { t = 1.0, quat_wxyz = [1, 0, 0, 0] }, { t = 0.5, quat_wxyz = [0, 1, 0, 0] } ] }\n",
            "increas",
            "0.5",
        ),
        (
            "[[objects]]\nname = \"a\"\nrotate = { matrix = [[1, 0, 0], [0, 2, 0], [0, 0, 1]] }\n",
            "rotation",
            "[[1, 0, 0], [0, 2, 0], [0, 0, 1]]",
        ),
        (
            "[[objects]]\nname = \"a\"\nshape = { sphere = { radius = 1 } }\nmaterial = \"rde\"\n[materials.red]\nalbedo = [1, 0, 0]\n",
            "did you mean \"red\"",
            "\"rde\"",
        ),
        (
            "[[objects]]\nname = \"arm\"\nparent = \"bsae\"\n[[objects]]\nname = \"base\"\n",
            "did you mean \"base\"",
            "\"bsae\"",
        ),
        ("[render]\n", "", ""), // placeholder, replaced below
        (
            "[[objects]]\nname = \"a\"\nshape = { mesh = { path = \"no/such.obj\" } }\n",
            "not found",
            "\"no/such.obj\"",
        ),
        (
            "[[objects]]\nname = \"a\"\nparent = \"b\"\n[[objects]]\nname = \"b\"\nparent = \"a\"\n",
            "cycle",
            "\"",
        ),
        (
            "[[objects]]\nname = \"a\"\n[[objects]]\nname = \"a\"\n",
            "unique",
            "\"a\"",
        ),
        (
            "[[objects]]\nname = \"a\"\ntranslate = \"[0, sin(q), 0]\"\n",
            "q",
            "\"[0, sin(q), 0]\"",
        ),
        (
            "[[lights]]\nkind = \"spot\"\nposition = [0, 1, 0]\n",
            "unknown light kind",
            "\"spot\"",
        ),
        (
            "[[lights]]\nkind = \"point\"\nposition = [0, 1, 0]\n",
            "needs `intensity`",
            "[[lights]]",
        ),
        (
            "[[objects]]\nname = \"a\"\nrotate = { look_at_object = \"a\" }\n",
            "itself",
            "\"a\"",
        ),
        (
            "[[objects]]\nname = \"a\"\nrotate = { along_path = true }\n",
            "does not move",
            "{ along_path = true }",
        ),
    ];
    for (body, phrase, at) in cases {
        if body.starts_with("[render]") {
            continue;
        }
        let text = format!("{HEAD}{body}");
        let (msg, line, col) = error(body);
        assert!(msg.contains(phrase), "expected \"{phrase}\" in:\n{msg}");
        let (line, col) = (line.expect("a line"), col.expect("a column"));
        let line_text = text.lines().nth(line - 1).unwrap();
        let rest: String = line_text.chars().skip(col - 1).collect();
        assert!(
            rest.starts_with(at),
            "for\n{body}\nthe error points at `{rest}`, expected `{at}`:\n{msg}"
        );
    }
}

#[test]
fn limits_of_the_render_table_are_errors() {
    for (render, phrase) in [
        ("resolution = [20000, 10]", "resolution"),
        ("resolution = [0, 10]", "resolution"),
        ("samples = 0", "samples"),
        ("samples = 100000", "samples"),
        ("max_depth = 1000", "max_depth"),
        ("fps = 0", "fps"),
        ("frames = [5, 2]", "reversed"),
        ("output = \"out/frame.png\"", "#"),
        ("exposure = 1000.0", "exposure"),
        (
            "ambient_occlusion = { samples = 0, distance = 1.0 }",
            "ambient occlusion",
        ),
        (
            "ambient_occlusion = { samples = 1025, distance = 1.0 }",
            "1 to 1024",
        ),
        (
            "ambient_occlusion = { samples = 8, distance = 1e7 }",
            "ambient occlusion",
        ),
    ] {
        let text = format!("[render]\n{render}\n[camera]\nposition = [0, 0, 5]\n");
        match Scene::from_text(&text, Path::new("r.toml")) {
            Err(SceneError::Invalid(d)) => {
                assert!(d.message.contains(phrase), "{render}: {}", d.message);
                assert_eq!(d.line, Some(2), "{render}");
            }
            other => panic!("{render}: expected an error, got {other:?}"),
        }
    }
}

#[test]
fn matrix_keys_need_not_be_rotations_in_a_matrix_lerp_track() {
    let body = "[[objects]]\nname = \"a\"\nshape = { box = { half_size = [1, 1, 1] } }\nrotate = { interpolate = \"matrix-lerp\", keys = [ { t = 0, matrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] }, { t = 1, matrix = [[1, 0, 0], [0, 0, -1], [0, 1, 0]] } ] }\n";
    let scene = load(body).unwrap();
    // At the keys a rotation (with its quaternion), between them not (`null`: ARCHITECTURE.md, Contracts, the command line).
    assert!(scene.poses(0).unwrap()[0].rotation.is_some());
    let mid = &scene.poses(5).unwrap()[0];
    assert!(mid.rotation.is_none());
    let m = mid.world_from_object.matrix3;
    // Entry-wise lerp of I and Rx(90) at 1/2: the y and z columns shrink to |(0, .5, .5)|.
    assert!((m.y_axis.length() - 0.5f64.sqrt()).abs() < 1e-12);
    assert!(scene.at(5).is_ok());
}

#[test]
fn hierarchy_composes_parent_then_child() {
    let body = r#"
[[objects]]
name = "base"
translate = [1, 0, 0]
rotate = { axis_deg = [0, 1, 0], angle_deg = "90 * t" }
[[objects]]
name = "arm"
parent = "base"
translate = [2, 0, 0]
shape = { sphere = { radius = 0.1 } }
"#;
    let scene = load(body).unwrap();
    for frame in [0, 5, 10, 13] {
        let t = frame as f64 / 10.0;
        let poses = scene.poses(frame).unwrap();
        let q = DQuat::from_axis_angle(DVec3::Y, (90.0 * t).to_radians());
        let expect = DVec3::X + q * DVec3::new(2.0, 0.0, 0.0);
        assert!(close(poses[1].world_from_object.translation, expect, 1e-12));
        assert!(same_rotation(poses[1].rotation.unwrap(), q, 1e-14));
    }
}

#[test]
fn a_gimbal_is_three_nested_rings() {
    // Each ring turns by one Euler angle about its own axis; the innermost's world rotation is
    // the intrinsic XYZ sequence of the three angles.
    let body = r#"
[[objects]]
name = "outer"
shape = { torus = { major_radius = 2.0, minor_radius = 0.05 } }
rotate = { axis_deg = [1, 0, 0], angle_deg = "30 * t" }
[[objects]]
name = "middle"
parent = "outer"
shape = { torus = { major_radius = 1.8, minor_radius = 0.05 } }
rotate = { axis_deg = [0, 1, 0], angle_deg = "45 * t" }
[[objects]]
name = "inner"
parent = "middle"
shape = { torus = { major_radius = 1.6, minor_radius = 0.05 } }
rotate = { axis_deg = [0, 0, 1], angle_deg = "60 * t" }
"#;
    let scene = load(body).unwrap();
    let poses = scene.poses(20).unwrap();
    let angles = DVec3::new(60f64, 90.0, 120.0).map(f64::to_radians);
    let expect = euler_to_quat(EulerSeq::parse("XYZ").unwrap(), angles);
    assert!(same_rotation(poses[2].rotation.unwrap(), expect, 1e-14));
    assert_eq!(scene.at(20).unwrap().instances.len(), 3);
}

#[test]
fn children_may_come_before_their_parents_in_the_file() {
    let body = "[[objects]]\nname = \"c\"\nparent = \"p\"\ntranslate = [0, 1, 0]\n[[objects]]\nname = \"p\"\ntranslate = [5, 0, 0]\n";
    let poses = load(body).unwrap().poses(0).unwrap();
    assert_eq!(poses[0].name, "c");
    assert!(close(
        poses[0].world_from_object.translation,
        DVec3::new(5.0, 1.0, 0.0),
        0.0
    ));
}

#[test]
fn sampled_rotations_are_the_interpolation_cores_answers() {
    let body = r#"
[[objects]]
name = "s"
rotate = { interpolate = "slerp", keys = [ { t = 0.0, quat_wxyz = [1, 0, 0, 0] }, { t = 2.0, axis_deg = [1, 1, 0], angle_deg = 150.0 } ] }
"#;
    let scene = load(body).unwrap();
    let q1 = DQuat::from_axis_angle(DVec3::new(1.0, 1.0, 0.0).normalize(), 150f64.to_radians());
    for frame in 0..=20 {
        let u = (frame as f64 / 10.0 / 2.0).min(1.0);
        let q = scene.poses(frame).unwrap()[0].rotation.unwrap();
        let expect = slerp(DQuat::IDENTITY, q1, u);
        assert!(
            q.abs_diff_eq(expect, 1e-15),
            "frame {frame}: {q} vs {expect}"
        );
    }
}

#[test]
fn euler_keys_of_every_sequence_round_trip() {
    let angles = [10.0, 20.0, 30.0];
    for seq in EulerSeq::ALL {
        let body = format!(
            "[[objects]]\nname = \"e\"\nrotate = {{ euler_deg = [{}, {}, {}], order = \"{}\" }}\n",
            angles[0], angles[1], angles[2], seq
        );
        let scene = load(&body).unwrap();
        let q = scene.poses(0).unwrap()[0].rotation.unwrap();
        let expect = euler_to_quat(seq, DVec3::from_array(angles).map(f64::to_radians));
        assert!(same_rotation(q, expect, 1e-15), "{seq}");
    }
}

#[test]
fn look_at_object_points_minus_z_at_the_target_and_keeps_level() {
    let body = r#"
[[objects]]
name = "target"
translate = "[3 * cos(t), 1, 3 * sin(t)]"
[[objects]]
name = "eye"
translate = [0, 0.5, 0]
rotate = { look_at_object = "target", up = [0, 1, 0] }
shape = { cone = { radius = 0.2, height = 0.5 } }
"#;
    let scene = load(body).unwrap();
    for frame in [0, 7, 15] {
        let p = scene.poses(frame).unwrap();
        let dir =
            (p[0].world_from_object.translation - p[1].world_from_object.translation).normalize();
        let q = p[1].rotation.unwrap();
        assert!(close(q * DVec3::NEG_Z, dir, 1e-12));
        assert!((q * DVec3::X).y.abs() < 1e-12);
    }
}

#[test]
fn along_path_faces_the_direction_of_motion() {
    let body = r#"
[[objects]]
name = "plane"
translate = { interpolate = "catmull-rom", keys = [ { t = 0, value = [0, 0, 0] }, { t = 1, value = [4, 1, 0] }, { t = 2, value = [8, 0, 4] } ] }
rotate = { along_path = true }
shape = { box = { half_size = [0.5, 0.1, 1.0] } }
"#;
    let scene = load(body).unwrap();
    for frame in [3, 10, 17] {
        let h = 1e-4;
        let t = frame as f64 / 10.0;
        // The direction of motion, by the scene's own positions at nearby times.
        let p = scene.poses(frame).unwrap()[0].clone();
        let text = format!("{HEAD}{body}");
        let fine = Scene::from_text(
            &text.replace("fps = 10", "fps = 10000"),
            Path::new("f.toml"),
        )
        .unwrap();
        let a = fine.poses(((t - h) * 10000.0).round() as u64).unwrap()[0]
            .world_from_object
            .translation;
        let b = fine.poses(((t + h) * 10000.0).round() as u64).unwrap()[0]
            .world_from_object
            .translation;
        let dir = (b - a).normalize();
        let q = p.rotation.unwrap();
        assert!(
            close(q * DVec3::NEG_Z, dir, 1e-4),
            "frame {frame}: {} vs {dir}",
            q * DVec3::NEG_Z
        );
        assert!((q * DVec3::X).y.abs() < 1e-12);
    }
}

#[test]
fn variables_feed_formulas() {
    let body = "[variables]\nseconds = \"60 * t\"\n[[objects]]\nname = \"hand\"\nrotate = { axis_deg = [0, 0, -1], angle_deg = \"6 * seconds\" }\n";
    let scene = load(body).unwrap();
    let q = scene.poses(5).unwrap()[0].rotation.unwrap();
    let expect = DQuat::from_axis_angle(DVec3::NEG_Z, (6.0f64 * 60.0 * 0.5).to_radians());
    assert!(same_rotation(q, expect, 1e-14));
}

#[test]
fn evaluation_errors_name_the_frame_and_the_value() {
    let body = "[[objects]]\nname = \"a\"\ntranslate = \"[0, sqrt(1 - t), 0]\"\n";
    let scene = load(body).unwrap();
    assert!(scene.at(10).is_ok());
    match scene.at(15) {
        Err(SceneError::Evaluate(d)) => {
            assert!(d.message.contains("frame 15"), "{}", d.message);
            assert_eq!(d.line, Some(head_lines() + 3));
        }
        other => panic!("expected an evaluation error, got {other:?}"),
    }
}

#[test]
fn frames_are_pure_functions_of_the_frame_number() {
    let body = "[[objects]]\nname = \"a\"\nshape = { sphere = { radius = 1 } }\ntranslate = \"[sin(t), 0, 0]\"\n";
    let scene = load(body).unwrap();
    let a = scene.poses(7).unwrap();
    let _ = scene.poses(3).unwrap();
    assert_eq!(a, scene.poses(7).unwrap());
}

#[test]
fn camera_forms() {
    for cam in [
        "position = [0, 2, 8]\nlook_at = [0, 0, 0]",
        "position = [0, 2, 8]\nlook_at_object = \"a\"",
        "position = [0, 2, 8]\nrotate = { axis_deg = [1, 0, 0], angle_deg = -10 }",
        "position = \"[8 * sin(t), 2, 8 * cos(t)]\"\nrotate = { look_at = [0, 0, 0] }",
        "position = [0, 2, 8]\northographic_height = 5.0\nlook_at = [0, 0, 0]",
        "position = [0, 2, 8]\nlook_at = [0, 0, 0]\naperture = 0.1\nfocus_distance = 8",
    ] {
        let text = format!(
            "[camera]\n{cam}\n[[objects]]\nname = \"a\"\nshape = {{ sphere = {{ radius = 1 }} }}\n"
        );
        let scene =
            Scene::from_text(&text, Path::new("c.toml")).unwrap_or_else(|e| panic!("{cam}: {e}"));
        scene.at(0).unwrap_or_else(|e| panic!("{cam}: {e}"));
    }
    let text = "[camera]\nposition = [0, 2, 8]\nlook_at = [0, 0, 0]\nrotate = { quat_wxyz = [1, 0, 0, 0] }\n";
    assert!(Scene::from_text(text, Path::new("c.toml")).is_err());
}

#[test]
fn meshes_load_relative_to_the_scene_file() {
    let dir = std::env::temp_dir().join(format!("inbetween-scene-mesh-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::write(
        dir.join("models/tri.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let text = format!(
        "{HEAD}[[objects]]\nname = \"m\"\nshape = {{ mesh = {{ path = \"models/tri.obj\" }} }}\n"
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, &text).unwrap();
    let scene = Scene::load(&path).unwrap();
    assert_eq!(scene.shapes().len(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn julia_parameters_are_animated_values() {
    let body = r#"
[[objects]]
name = "j"
[objects.shape.julia]
c_wxyz = "[-0.2 + 0.1 * t, 0.6, 0.2, 0.2]"
iterations = 9
threshold = 0.002
slice = { w0 = "0.5 * t", left = { axis_deg = [0, 0, 1], angle_deg = "90 * t" } }
"#;
    let scene = load(body).unwrap();
    let frame = scene.at(10).unwrap();
    let shapes = scene.shapes_at(10, &frame.camera, 18).unwrap();
    let crate::geometry::shape::Shape::Julia(j) = &shapes[0] else {
        panic!("a Julia set");
    };
    let p = j.params();
    assert!((p.c[0] - (-0.2 + 0.1)).abs() < 1e-6, "{:?}", p.c);
    assert_eq!((p.iterations, p.threshold), (9, 0.002));
    assert!((p.slice.w0 - 0.5).abs() < 1e-6);
    let expect = glam::Quat::from_axis_angle(glam::Vec3::Z, 90f32.to_radians());
    assert!(p.slice.left.dot(expect).abs() > 1.0 - 1e-6);
    assert_eq!(p.slice.right, glam::Quat::IDENTITY);
    // The surface distance follows the pixel: 2 tan(fov / 2) / height.
    let fov = 40f32.to_radians();
    assert!((p.pixel_angle - 2.0 * (fov / 2.0).tan() / 18.0).abs() < 1e-6);
    // Scenes without a Julia set lend their shapes, they do not copy them.
    let plain = load("[[objects]]\nname = \"s\"\nshape = { sphere = { radius = 1 } }\n").unwrap();
    let f = plain.at(0).unwrap();
    assert!(matches!(
        plain.shapes_at(0, &f.camera, 18).unwrap(),
        std::borrow::Cow::Borrowed(_)
    ));
}

#[test]
fn julia_errors_have_places() {
    let (msg, _, _) =
        error("[[objects]]\nname = \"j\"\nshape = { julia = { c_wxyz = [0, 0, 0] } }\n");
    assert!(msg.contains("4 numbers"), "{msg}");
    let (msg, _, _) = error(
        "[[objects]]\nname = \"j\"\nshape = { julia = { c_wxyz = [0, 0, 0, 0], iterations = 0 } }\n",
    );
    assert!(msg.contains("iterations"), "{msg}");
    let (msg, _, _) = error(
        "[[objects]]\nname = \"j\"\nshape = { julia = { c_wxyz = [0, 0, 0, 0], slice = { left = { look_at = [0, 0, 0] } } } }\n",
    );
    assert!(msg.contains("not an aim"), "{msg}");
    let body = "[[objects]]\nname = \"j\"\nshape = { julia = { c_wxyz = [0, 0, 0, 0], slice = { left = { interpolate = \"matrix-lerp\", keys = [ { t = 0, matrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] }, { t = 1, matrix = [[1, 0, 0], [0, 0, -1], [0, 1, 0]] } ] } } } }\n";
    let (msg, _, col) = error(body);
    assert!(msg.contains("must stay a rotation"), "{msg}");
    assert_eq!(
        col,
        Some(body.find("\"matrix-lerp\"").unwrap() - body.find("shape").unwrap() + 1)
    );
}

fn orbit_scene(orbit: &str, frames: &str) -> Result<Scene, SceneError> {
    let text = format!(
        "[render]\nfps = 10\nframes = {frames}\n[camera]\norbit = {orbit}\n\
         [[objects]]\nname = \"a\"\nshape = {{ sphere = {{ radius = 1 }} }}\n\
         translate = \"[t, 0, 0]\"\n"
    );
    Scene::from_text(&text, Path::new("orbit.toml"))
}

fn camera_of(scene: &Scene, frame: u64) -> (DVec3, DVec3) {
    let f = scene.at(frame).unwrap();
    let m = f.camera.world_from_camera();
    let p = f.camera.position();
    let forward = m.matrix3 * glam::Vec3A::NEG_Z;
    (
        DVec3::new(p.x as f64, p.y as f64, p.z as f64),
        DVec3::new(forward.x as f64, forward.y as f64, forward.z as f64).normalize(),
    )
}

#[test]
fn an_orbit_circles_its_centre_once_over_the_range_without_repeating_a_frame() {
    let scene = orbit_scene(
        "{ center = [1, 2, 3], radius = 5, elevation_deg = 30 }",
        "[10, 49]",
    )
    .unwrap();
    let center = DVec3::new(1.0, 2.0, 3.0);
    let e = 30f64.to_radians();
    for (frame, azimuth_deg) in [
        (10u64, 0.0f64),
        (20, 90.0),
        (30, 180.0),
        (40, 270.0),
        (49, 351.0),
    ] {
        let (p, forward) = camera_of(&scene, frame);
        let a = azimuth_deg.to_radians();
        let expected = center + 5.0 * DVec3::new(e.cos() * a.sin(), e.sin(), e.cos() * a.cos());
        assert!(close(p, expected, 1e-5), "frame {frame}: {p} vs {expected}");
        // It looks at the centre, and the horizon stays level (the camera's x axis is horizontal).
        assert!(
            close(forward, (center - p).normalize(), 1e-5),
            "frame {frame}"
        );
        let right = f_right(&scene, frame);
        assert!(right.y.abs() < 1e-5, "frame {frame}: right {right}");
    }
    // The last frame is one step short of the first: no repeated frame at the loop.
    let (first, _) = camera_of(&scene, 10);
    let (last, _) = camera_of(&scene, 49);
    let step = 2.0 * 5.0 * e.cos() * (std::f64::consts::PI / 40.0).sin();
    assert!(((first - last).length() - step).abs() < 1e-4);
}

fn f_right(scene: &Scene, frame: u64) -> DVec3 {
    let f = scene.at(frame).unwrap();
    let x = f.camera.world_from_camera().matrix3 * glam::Vec3A::X;
    DVec3::new(x.x as f64, x.y as f64, x.z as f64)
}

#[test]
fn an_orbit_takes_turns_a_start_angle_animated_values_and_an_object_centre() {
    // Two turns backwards from 90 degrees: frame 5 of [0, 19] is half a turn on, at -90.
    let scene = orbit_scene("{ radius = 2, turns = -2, start_deg = 90 }", "[0, 19]").unwrap();
    let (p, _) = camera_of(&scene, 5);
    assert!(close(p, DVec3::new(-2.0, 0.0, 0.0), 1e-5), "{p}");
    // A spiral: the radius grows with time.
    let scene = orbit_scene("{ radius = \"1 + t\" }", "[0, 19]").unwrap();
    let (p, _) = camera_of(&scene, 10);
    assert!((p.length() - 2.0).abs() < 1e-5, "{p}");
    // Round a moving object: it stays in the middle of the view.
    let scene = orbit_scene("{ center_object = \"a\", radius = 4 }", "[0, 19]").unwrap();
    for frame in [0, 7, 15] {
        let (p, forward) = camera_of(&scene, frame);
        let a = DVec3::new(frame as f64 / 10.0, 0.0, 0.0);
        assert!(close(forward, (a - p).normalize(), 1e-5), "frame {frame}");
        assert!(((a - p).length() - 4.0).abs() < 1e-5);
    }
}

#[test]
fn orbit_errors_point_at_the_value() {
    for (orbit, expect) in [
        ("{ radius = 0 }", "radius must be positive"),
        (
            "{ radius = 2, elevation_deg = 90 }",
            "strictly between -90 and 90",
        ),
        (
            "{ radius = 2, center = [0, 0, 0], center_object = \"a\" }",
            "not both",
        ),
        ("{ radius = 2, center_object = \"b\" }", "did you mean"),
        ("{ radius = 2, turns = nan }", "finite"),
        ("{ radius = 2, spin = 1 }", "spin"),
    ] {
        let e = orbit_scene(orbit, "[0, 9]")
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(e.contains(expect), "{orbit}: {e}");
        assert!(e.contains("orbit.toml:5:"), "{orbit}: {e}");
    }
    for extra in [
        "position = [0, 0, 5]",
        "look_at = [0, 0, 0]",
        "parent = \"a\"",
    ] {
        let text =
            format!("[camera]\norbit = {{ radius = 2 }}\n{extra}\n[[objects]]\nname = \"a\"\n");
        let e = Scene::from_text(&text, Path::new("o.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("has an `orbit`") && e.contains("o.toml:3:"),
            "{extra}: {e}"
        );
    }
    let e = Scene::from_text("[camera]\nfov_deg = 30\n", Path::new("o.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs a `position`"), "{e}");
    // An elevation that leaves its range at some frame fails at that frame.
    let scene = orbit_scene("{ radius = 2, elevation_deg = \"100 * t\" }", "[0, 19]").unwrap();
    assert!(scene.at(5).is_ok());
    let e = scene.at(19).unwrap_err().to_string();
    assert!(e.contains("frame 19") && e.contains("elevation"), "{e}");
}

#[test]
fn captions_are_placed_under_their_objects_and_fill_in_the_frame() {
    let scene = load(
        "[variables]\nsec = \"60 * t\"\n\
         [[objects]]\nname = \"a\"\nshape = { sphere = { radius = 1 } }\ntranslate = \"[t, 0, 0]\"\n\
         [[captions]]\ntext = \"a at {t:.1} s\"\nobject = \"a\"\noffset = [0, -1, 0]\n\
         [[captions]]\ntext = \"frame {frame}, {sec:.0} s\"\nat = [0.9, 0.1]\nanchor = \"top-right\"\nsize = 0.03\n\
         [[captions]]\ntext = \"late\"\nat = [0.5, 0.5]\nframes = [10, 20]\n",
    )
    .unwrap();
    let frame = scene.at(5).unwrap();
    let captions = scene.captions_at(5, &frame.camera).unwrap();
    assert_eq!(captions.len(), 2, "the third starts at frame 10");
    assert_eq!(captions[0].text, "a at 0.5 s");
    assert_eq!(captions[0].anchor, crate::output::text::Anchor::Top);
    // The anchor is the projection of the object's origin plus the offset.
    let ndc = frame
        .camera
        .project(glam::Vec3A::new(0.5, -1.0, 0.0))
        .unwrap();
    let (x, y) = captions[0].at;
    assert!((x - (ndc.x + 1.0) / 2.0).abs() < 1e-6 && (y - (1.0 - ndc.y) / 2.0).abs() < 1e-6);
    assert!(x > 0.5 && y > 0.5, "right of and below the centre: {x} {y}");
    assert_eq!(captions[1].text, "frame 5, 30 s");
    assert_eq!(captions[1].at, (0.9, 0.1));
    assert_eq!(captions[1].size, 0.03);
    assert_eq!(scene.captions_at(10, &frame.camera).unwrap().len(), 3);
}

#[test]
fn caption_errors_point_at_the_value() {
    let obj = "[[objects]]\nname = \"box\"\nshape = { sphere = { radius = 1 } }\n";
    for (caption, expect, line) in [
        ("text = \"x\"", "needs a place", 4),
        ("text = \"x\"\nobject = \"bx\"", "did you mean \"box\"", 6),
        ("text = \"x\"\nobject = \"box\"\nat = [0, 0]", "not both", 7),
        (
            "text = \"x\"\nat = [0, 0]\noffset = [0, 1, 0]",
            "has none",
            7,
        ),
        ("text = \"{time}\"\nat = [0, 0]", "names nothing", 5),
        (
            "text = \"x\"\nat = [0, 0]\nanchor = \"topp\"",
            "did you mean \"top\"",
            7,
        ),
        ("text = \"x\"\nat = [0, 0]\nsize = 0", "above 0", 7),
        ("text = \"x\"\nat = [0, 0]\ncolor = [1, 2, 0]", "sRGB", 7),
        (
            "text = \"x\"\nat = [0, 0]\nframes = [5, 2]",
            "end before",
            7,
        ),
        ("text = \"x\"\nat = [0, 0]\nfont = \"Comic\"", "font", 7),
    ] {
        let (msg, l, _) = error(&format!("{obj}[[captions]]\n{caption}\n"));
        assert!(msg.contains(expect), "{caption}: {msg}");
        assert_eq!(l, Some(head_lines() + line), "{caption}: {msg}");
    }
}
