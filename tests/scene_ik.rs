//! `[[ik]]` in scenes: the shipped arm reaches the bouncing ball wherever it can and stretches
//! towards it elsewhere, frames are pure functions of the frame number, no joint jumps between
//! frames, `sample` prints the solved joints, the three solvers converge differently on a
//! budget (measured, not ranked in advance), and every bad chain is an error that names its place in the file.

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3};
use inbetween::interp::rotation::angle_between;
use inbetween::scene::Scene;

mod common;
use common::*;

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

fn pose_of(scene: &Scene, frame: u64, name: &str) -> (DVec3, Option<DQuat>) {
    let p = scene
        .poses(frame)
        .unwrap()
        .into_iter()
        .find(|p| p.name == name)
        .unwrap();
    (p.world_from_object.translation, p.rotation)
}

#[test]
fn the_arm_reaches_the_ball_or_stretches_towards_it_without_jumps() {
    let scene = Scene::load(&shipped("ik_arm.toml")).unwrap();
    let (mut reached, mut stretched) = (0, 0);
    let mut worst_step: f64 = 0.0;
    let mut worst_bend_near: f64 = 0.0;
    let mut previous: Option<Vec<DQuat>> = None;
    for f in 0..=95 {
        let (hand, _) = pose_of(&scene, f, "hand");
        let (grip, _) = pose_of(&scene, f, "grip");
        let (shoulder, _) = pose_of(&scene, f, "shoulder");
        let reach = 1.6 + 1.4 + 0.8;
        if (grip - shoulder).length() < reach - 1e-3 {
            assert!(
                (hand - grip).length() < 1e-6,
                "frame {f}: {}",
                (hand - grip).length()
            );
            reached += 1;
        } else {
            // Out of reach: pointing at the target, and straight once it is well out of reach.
            // Just beyond reach the damped steps straighten the last bend slowly (their gain
            // on it is about the excess distance over the damping), so 100 iterations leave
            // up to 0.024 rad of bend 3 cm beyond reach: measured, reported, not hidden.
            let along = (hand - shoulder).normalize();
            let (elbow, _) = pose_of(&scene, f, "elbow");
            let beyond = (grip - shoulder).length() - reach;
            let pointing = along.angle_between((grip - shoulder).normalize());
            let bend = along.angle_between((hand - elbow).normalize());
            worst_bend_near = if beyond < 0.5 {
                worst_bend_near.max(bend)
            } else {
                worst_bend_near
            };
            if beyond >= 0.5 {
                assert!(
                    pointing < 1e-4 && bend < 1e-4,
                    "frame {f}: {pointing} {bend}"
                );
            } else {
                assert!(
                    pointing < 0.05 && bend < 0.05,
                    "frame {f}: {pointing} {bend}"
                );
            }
            stretched += 1;
        }
        let joints: Vec<DQuat> = ["shoulder", "elbow", "wrist"]
            .iter()
            .map(|j| pose_of(&scene, f, j).1.unwrap())
            .collect();
        if let Some(prev) = &previous {
            for (a, b) in prev.iter().zip(&joints) {
                worst_step = worst_step.max(angle_between(*a, *b));
            }
        }
        previous = Some(joints);
    }
    println!(
        "ik_arm: {reached} frames reached, {stretched} stretched (bend within 0.5 m of reach up to {worst_bend_near:.1e} rad), largest joint step {:.1}° per frame",
        worst_step.to_degrees()
    );
    assert!(reached > 40 && stretched > 5, "{reached} {stretched}");
    assert!(
        worst_step < 30f64.to_radians(),
        "{}°",
        worst_step.to_degrees()
    );
}

#[test]
fn a_frame_is_the_same_alone_or_after_the_others() {
    let path = shipped("ik_arm.toml");
    let alone = Scene::load(&path).unwrap().poses(60).unwrap();
    let scene = Scene::load(&path).unwrap();
    for f in 0..60 {
        scene.poses(f).unwrap();
    }
    assert_eq!(scene.poses(60).unwrap(), alone);
}

#[test]
fn sample_prints_the_solved_joints() {
    let path = shipped("ik_arm.toml");
    let (code, out, err) = go(
        "sample --frames 40 --object elbow --format json",
        &[s(&path)],
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let q = &v[0]["quat_wxyz"];
    let q = DQuat::from_xyzw(
        q[1].as_f64().unwrap(),
        q[2].as_f64().unwrap(),
        q[3].as_f64().unwrap(),
        q[0].as_f64().unwrap(),
    );
    let scene = Scene::load(&path).unwrap();
    let (_, solved) = pose_of(&scene, 40, "elbow");
    assert!(angle_between(q, solved.unwrap()) < 1e-12);
    // Not the rest pose (30° about z below the shoulder's turn).
    let (_, shoulder) = pose_of(&scene, 40, "shoulder");
    let rest = shoulder.unwrap() * DQuat::from_axis_angle(DVec3::Z, 30f64.to_radians());
    assert!(angle_between(q, rest) > 1e-3);
}

#[test]
fn on_a_budget_gradient_descent_lags_behind() {
    let scene = Scene::load(&shipped("ik_solvers.toml")).unwrap();
    let mut sums = [0.0f64; 3];
    for f in 0..=95 {
        for (k, name) in ["jt", "dls", "ccd"].iter().enumerate() {
            let (hand, _) = pose_of(&scene, f, &format!("hand-{name}"));
            let (target, _) = pose_of(&scene, f, &format!("target-{name}"));
            sums[k] += (hand - target).length() / 96.0;
        }
    }
    println!(
        "ik_solvers, mean residual over 96 frames at 3 iterations: jacobian-transpose {:.2e} m, damped-least-squares {:.2e} m, ccd {:.2e} m",
        sums[0], sums[1], sums[2]
    );
    // From a rest pose far from the target, three steps of gradient descent leave the hand
    // far off, while damped least squares and CCD (whose sweep turns each joint all the way)
    // get close; CCD, unclamped, closest.
    assert!(
        sums[1] < 0.5 * sums[0] && sums[2] < 0.5 * sums[0],
        "{sums:?}"
    );
    assert!(sums[2] < sums[1], "{sums:?}");
}

const ARM: &str = r#"
[camera]
position = [0, 0, 5]

[[objects]]
name = "a"
[[objects]]
name = "b"
parent = "a"
translate = [0, 1, 0]
[[objects]]
name = "c"
parent = "b"
translate = [0, 1, 0]
[[objects]]
name = "other"
translate = [1, 0, 0]
"#;

/// The scene with `ik` appended must fail at the line holding `line`, with `message` in it.
fn fails(ik: &str, line: &str, message: &str) {
    let text = format!("{ARM}{ik}");
    let err = Scene::from_text(&text, Path::new("ik.toml"))
        .err()
        .unwrap_or_else(|| panic!("loaded:\n{ik}"))
        .to_string();
    let at = text.find(line).unwrap_or_else(|| panic!("{line}"));
    let number = text[..at].matches('\n').count() + 1;
    assert!(
        err.contains(&format!("ik.toml:{number}:")),
        "{err}\nexpected line {number}"
    );
    assert!(err.contains(message), "{err}\nexpected: {message}");
}

#[test]
fn bad_chains_name_their_place() {
    // A chain that is not a parent chain.
    fails(
        "[[ik]]\nchain = [\"a\", \"c\"]\nend = \"c\"\ntarget = [0, 1, 1]\n",
        "chain = [",
        "\"c\" is not a child of \"a\"",
    );
    // An end that is not a descendant of the chain.
    fails(
        "[[ik]]\nchain = [\"a\", \"b\"]\nend = \"other\"\ntarget = [0, 1, 1]\n",
        "end = \"other\"",
        "not a descendant of the chain's last joint \"b\"",
    );
    // A joint used by two chains.
    fails(
        "[[ik]]\nchain = [\"a\"]\nend = \"b\"\ntarget = [0, 1, 1]\n[[ik]]\nchain = [\"a\", \"b\"]\nend = \"c\"\ntarget = [0, 1, 1]\n",
        "chain = [\"a\", \"b\"]",
        "a joint of ik[0] already",
    );
    // A target that names a chain member, or a descendant of one.
    fails(
        "[[ik]]\nchain = [\"a\"]\nend = \"b\"\ntarget_object = \"a\"\n",
        "target_object",
        "is a joint of this chain",
    );
    fails(
        "[[ik]]\nchain = [\"a\"]\nend = \"b\"\ntarget_object = \"c\"\n",
        "target_object",
        "a descendant of a joint of this chain",
    );
    // A negative tolerance, too many iterations, an unknown solver, a hinge of no joint.
    fails(
        "[[ik]]\nchain = [\"a\"]\nend = \"b\"\ntarget = [0, 1, 1]\ntolerance = -1e-3\n",
        "tolerance = -1e-3",
        "not below 0",
    );
    fails(
        "[[ik]]\nchain = [\"a\"]\nend = \"b\"\ntarget = [0, 1, 1]\niterations = 0\n",
        "iterations = 0",
        "from 1 to 10000",
    );
    fails(
        "[[ik]]\nchain = [\"a\"]\nend = \"b\"\ntarget = [0, 1, 1]\nsolver = \"newton\"\n",
        "solver = \"newton\"",
        "jacobian-transpose, damped-least-squares, ccd",
    );
    fails(
        "[[ik]]\nchain = [\"a\"]\nend = \"b\"\ntarget = [0, 1, 1]\n[ik.joints.c]\naxis = [0, 0, 1]\n",
        "[ik.joints.c]",
        "\"c\" is not a joint of this chain",
    );
    fails(
        "[[ik]]\nchain = [\"a\"]\nend = \"b\"\ntarget = [0, 1, 1]\n[ik.joints.a]\naxis = [0, 0, 1]\nlimits_deg = [10, -10]\n",
        "limits_deg",
        "min <= max",
    );
    // Neither or both targets.
    fails(
        "[[ik]]\nchain = [\"a\"]\nend = \"b\"\n",
        "[[ik]]",
        "exactly one of `target`",
    );
}

#[test]
fn hinge_limits_hold_in_a_scene() {
    let text = format!(
        "{ARM}[[ik]]\nchain = [\"a\", \"b\"]\nend = \"c\"\ntarget = \"[2 * cos(t), 0.5, 0]\"\n[ik.joints.a]\naxis = [0, 0, 1]\nlimits_deg = [-40, 40]\n[ik.joints.b]\naxis = [0, 0, 1]\nlimits_deg = [0, 90]\n"
    );
    let scene = Scene::from_text(&text, Path::new("ik.toml")).unwrap();
    for f in 0..48 {
        let (_, a) = pose_of(&scene, f, "a");
        let (_, b) = pose_of(&scene, f, "b");
        let (a, b) = (a.unwrap(), b.unwrap());
        let rel = a.conjugate() * b;
        for (q, lo, hi) in [(a, -40.0f64, 40.0f64), (rel, 0.0, 90.0)] {
            let (axis, angle) = q.to_axis_angle();
            let signed = if axis.z < 0.0 { -angle } else { angle };
            let signed = if signed > std::f64::consts::PI {
                signed - std::f64::consts::TAU
            } else {
                signed
            };
            assert!(
                signed >= lo.to_radians() - 1e-9 && signed <= hi.to_radians() + 1e-9,
                "frame {f}: {}° outside [{lo}, {hi}]",
                signed.to_degrees()
            );
            // A hinge about z: no turn about any other axis.
            assert!(angle < 1e-12 || (axis.z.abs() - 1.0).abs() < 1e-9);
        }
    }
}
