//! `[[imports]]` of a BVH file, through the binary: `sample` prints the imported joints'
//! `world_from_object` (a `Zrotation Xrotation Yrotation` frame of (90, 0, 0) turns +X to +Y,
//! position channels move the root, End Sites sit at their offset), slerp by default and the
//! raw channels lerped with `interpolate = "euler"`, bones drawn with `skeleton = true`, and a
//! bad BVH is exit code 2 naming the BVH's line; `inbetween import --save-scene` writes the
//! scene `[[imports]]` makes.

mod common;

use common::{TempDir, go, s};
use serde_json::Value;

const ONE_JOINT: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  End Site
  {
    OFFSET 0 2 0
  }
}
MOTION
Frames: 3
Frame Time: 0.5
0 0 0 90 0 0
10 20 30 90 0 0
10 20 30 -170 0 0
";

fn scene(extra: &str) -> String {
    format!(
        "[render]\nfps = 2\nframes = [0, 4]\n[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\n\
         [[imports]]\npath = \"one.bvh\"\nname = \"w\"\n{extra}"
    )
}

fn sample(dir: &TempDir, extra: &str, object: &str) -> Vec<Value> {
    let path = dir.write("s.toml", &scene(extra));
    let (code, out, err) = go("sample --format json --object", &[object, s(&path)]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str::<Value>(&out)
        .unwrap()
        .as_array()
        .unwrap()
        .clone()
}

fn matrix(v: &Value) -> [[f64; 3]; 3] {
    let m = v["matrix"].as_array().unwrap();
    let row = |i: usize| {
        let r = m[i].as_array().unwrap();
        [
            r[0].as_f64().unwrap(),
            r[1].as_f64().unwrap(),
            r[2].as_f64().unwrap(),
        ]
    };
    [row(0), row(1), row(2)]
}

fn position(v: &Value) -> [f64; 3] {
    let p = v["position"].as_array().unwrap();
    [
        p[0].as_f64().unwrap(),
        p[1].as_f64().unwrap(),
        p[2].as_f64().unwrap(),
    ]
}

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
}

#[test]
fn sample_prints_the_imported_joints() {
    let dir = TempDir::new("import-sample");
    dir.write("one.bvh", ONE_JOINT);
    let rows = sample(&dir, "scale = 0.5\n", "w/Hips");
    assert_eq!(rows.len(), 5);
    // Frame 0: R_z(90): the first column (the image of +X) is +Y.
    let m = matrix(&rows[0]);
    assert!(close([m[0][0], m[1][0], m[2][0]], [0.0, 1.0, 0.0]), "{m:?}");
    assert!(close(position(&rows[0]), [0.0, 0.0, 0.0]));
    // Frame 1 (t = 0.5 s) is mocap frame 1: the position channels times the scale.
    assert!(close(position(&rows[1]), [5.0, 10.0, 15.0]));
    // Frames after the last mocap frame hold it.
    assert!(close(position(&rows[4]), [5.0, 10.0, 15.0]));
    // The End Site: the joint's frame times its offset (0, 2, 0) * 0.5 = +Y turned to -X.
    let end = sample(&dir, "scale = 0.5\n", "w/Hips/end");
    assert!(
        close(position(&end[0]), [-1.0, 0.0, 0.0]),
        "{:?}",
        position(&end[0])
    );
}

#[test]
fn slerp_by_default_and_the_raw_channels_with_euler() {
    let dir = TempDir::new("import-euler");
    dir.write("one.bvh", ONE_JOINT);
    // Between mocap frames 1 and 2 (t = 0.75 s, not a frame at 2 fps: use 4 fps), Z goes from
    // 90 to -170: slerp takes the 100 degree way (through 140), the Euler lerp the 260 degree
    // way back through 0 (at -40).
    let text = scene("").replace("fps = 2\nframes = [0, 4]", "fps = 4\nframes = [0, 8]");
    let path = dir.write("s.toml", &text);
    let (code, out, err) = go(
        "sample --format json --frames 3 --object w/Hips",
        &[s(&path)],
    );
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let m = matrix(&v[0]);
    let angle = m[1][0].atan2(m[0][0]).to_degrees();
    assert!((angle - 140.0).abs() < 1e-9, "slerp: {angle}");
    let path = dir.write(
        "s.toml",
        &text.replace("name = \"w\"\n", "name = \"w\"\ninterpolate = \"euler\"\n"),
    );
    let (code, out, err) = go(
        "sample --format json --frames 3 --object w/Hips",
        &[s(&path)],
    );
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let m = matrix(&v[0]);
    let angle = m[1][0].atan2(m[0][0]).to_degrees();
    assert!((angle - -40.0).abs() < 1e-9, "euler: {angle}");
}

#[test]
fn skeleton_bones_and_bad_files() {
    let dir = TempDir::new("import-bad");
    dir.write("one.bvh", ONE_JOINT);
    let path = dir.write("s.toml", &scene("skeleton = true\n"));
    let (code, out, err) = go("check", &[s(&path)]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("w/Hips/end/bone"), "{out}");
    assert!(out.contains("stick-figure"), "{out}");
    dir.write("one.bvh", &ONE_JOINT.replace("Frames: 3", "Frames: 4"));
    let (code, _, err) = go("check", &[s(&path)]);
    assert_eq!(code, 2);
    assert!(err.contains("one.bvh:16: Frames says 4"), "{err}");
    assert!(err.contains("s.toml:"), "{err}");
    dir.write("one.bvh", ONE_JOINT);
    let path = dir.write("s.toml", &scene("speed = 0\n"));
    let (code, _, err) = go("check", &[s(&path)]);
    assert_eq!(code, 2);
    assert!(err.contains("speed"), "{err}");
}

/// `inbetween import FILE --save-scene`: the saved scene loads and renders, and with its
/// imported tables replaced by the `[[imports]]` table of the same options it renders the same
/// pixels. A file that is not a BVH, or a bad one, is exit code 2.
#[test]
fn import_saves_the_scene_that_imports_make() {
    let dir = TempDir::new("import-save");
    let bvh = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/mocap_walk.bvh"),
    )
    .unwrap();
    let file = dir.write("walk.bvh", &bvh);
    let saved = dir.join("saved.toml");
    let (code, out, err) = go(
        "import --scale 0.01 --speed 0.5 --skeleton --interpolate euler --name walker",
        &[s(&file), "--save-scene", s(&saved)],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("17 joints, 40 frames"), "{out}");
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("name = \"walker/Hips\""), "{text}");
    assert!(text.contains("name = \"walker/LeftLeg/bone\""), "{text}");
    let (head, _) = text.split_once("# ---- imported ----").expect("the marker");
    let with_imports = dir.write(
        "imports.toml",
        &format!(
            "{head}[[imports]]\npath = \"walk.bvh\"\nname = \"walker\"\nscale = 0.01\n\
             speed = 0.5\nskeleton = true\ninterpolate = \"euler\"\n"
        ),
    );
    let render = |scene: &std::path::Path, out: &str| {
        let out = dir.join(out);
        let (code, _, err) = go(
            "render --frames 41 --resolution 160x90 --samples 1 --out",
            &[s(&out), s(scene)],
        );
        assert_eq!(code, 0, "{err}");
    };
    render(&saved, "a");
    render(&with_imports, "b");
    // Every pixel equal (the files differ in their metadata: the scene's path and hash).
    let (code, _, err) = go(
        "compare",
        &[
            s(&dir.join("a/frame_0041.png")),
            s(&dir.join("b/frame_0041.png")),
            "--fail",
            "0",
        ],
    );
    assert_eq!(code, 0, "{err}");

    // Not a BVH; a broken one.
    let obj = dir.write("m.obj", "v 0 0 0\n");
    let (code, _, err) = go("import", &[s(&obj), "--save-scene", s(&dir.join("x.toml"))]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(".bvh"), "{err}");
    let bad = dir.write("bad.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
    let (code, _, err) = go("import", &[s(&bad), "--save-scene", s(&dir.join("y.toml"))]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("bad.bvh"), "{err}");
    assert!(!dir.join("y.toml").exists());
}
