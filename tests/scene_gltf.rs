//! `[[imports]]` of glTF 2.0 files, through the binary, on files a test helper writes
//! (`common::gltf_writer`): a three-node hierarchy animated by every sampler kind samples as
//! glTF 2.0 Appendix C says, to 1e-6 at frames between keys (the expectation computed here,
//! independently: lerp, shortest-path slerp of a pair with negative dot, step, cubic Hermite
//! with non-zero tangents scaled by the key interval, normalized for rotations), the `.gltf`
//! and `.glb` forms sample identically, a shared mesh, materials, the file's camera and light,
//! `inbetween import --save-scene` renders the same pixels as the `[[imports]]` table, and bad
//! files are exit code 2 naming the file.

mod common;

use common::gltf_writer::GltfWriter;
use common::{TempDir, go, s};
use glam::{DMat4, DQuat, DVec3};
use serde_json::{Value, json};

const KEYS: [f32; 3] = [0.0, 0.7, 1.3];

/// Quaternion pairs `[x, y, z, w]`; the second and third keys of the LINEAR rotation have a
/// negative dot product.
const LINEAR_ROT: [[f32; 4]; 3] = [
    [0.0, 0.0, 0.0, 1.0],
    [0.0, 0.6, 0.0, 0.8],
    [0.0, -0.28, -0.96, 0.0],
];

/// CUBICSPLINE rotation: per key (in-tangent, value, out-tangent), `[x, y, z, w]`.
const CUBIC_ROT: [[[f32; 4]; 3]; 3] = [
    [[0.0; 4], [0.0, 0.0, 0.0, 1.0], [0.3, -0.2, 0.5, 0.1]],
    [
        [0.4, 0.1, -0.3, 0.2],
        [0.6, 0.0, 0.0, 0.8],
        [-0.2, 0.5, 0.1, 0.3],
    ],
    [[0.1, 0.2, 0.3, -0.4], [0.0, 0.0, 0.6, 0.8], [0.0; 4]],
];

const CUBIC_POS: [[[f32; 3]; 3]; 3] = [
    [[0.0; 3], [0.0, 1.0, 0.0], [2.0, -1.0, 0.5]],
    [[-1.5, 0.5, 1.0], [0.5, 1.5, -0.25], [1.0, 1.0, -2.0]],
    [[0.5, -0.5, 0.25], [1.0, 1.0, 0.5], [0.0; 3]],
];

const LINEAR_POS: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 2.0, 0.5], [-1.0, 0.5, 3.0]];
const STEP_SCALE: [[f32; 3]; 3] = [[1.0, 1.0, 1.0], [2.0, 0.5, 1.0], [0.5, 0.5, 3.0]];

fn flat<const N: usize>(v: &[[f32; N]]) -> Vec<f32> {
    v.iter().flatten().copied().collect()
}

/// A tetrahedron mesh, a material, and three nodes: `root` (LINEAR translation) → `arm`
/// (LINEAR rotation, STEP scale, both sharing the mesh with `root`) → `hand` (CUBICSPLINE
/// rotation and translation).
fn animated() -> GltfWriter {
    let mut w = GltfWriter::new();
    w.push(
        "materials",
        json!({ "name": "clay", "pbrMetallicRoughness": {
            "baseColorFactor": [0.8, 0.3, 0.2, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6 } }),
    );
    let mesh = w.mesh(
        &[
            [0.0, 0.0, 0.0],
            [0.5, 0.0, 0.1],
            [0.1, 0.0, 0.5],
            [0.2, 0.6, 0.2],
        ],
        &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        Some(0),
    );
    w.push(
        "nodes",
        json!({ "name": "root", "mesh": mesh, "children": [1] }),
    );
    w.push(
        "nodes",
        json!({ "name": "arm", "mesh": mesh, "children": [2], "translation": [0.0, 1.0, 0.0] }),
    );
    w.push(
        "nodes",
        json!({ "name": "hand", "rotation": [0.0, 0.0, 0.0, 1.0] }),
    );
    w.push("scenes", json!({ "nodes": [0] }));
    w.doc["scene"] = json!(0);
    let input = w.floats(&KEYS, "SCALAR");
    let lp = w.floats(&flat(&LINEAR_POS), "VEC3");
    let lr = w.floats(&flat(&LINEAR_ROT), "VEC4");
    let ss = w.floats(&flat(&STEP_SCALE), "VEC3");
    let cr: Vec<[f32; 4]> = CUBIC_ROT.iter().flatten().copied().collect();
    let cr = w.floats(&flat(&cr), "VEC4");
    let cp: Vec<[f32; 3]> = CUBIC_POS.iter().flatten().copied().collect();
    let cp = w.floats(&flat(&cp), "VEC3");
    let sampler = |output: usize, interpolation: &str| json!({ "input": input, "output": output, "interpolation": interpolation });
    let channel = |sampler: usize, node: usize, path: &str| json!({ "sampler": sampler, "target": { "node": node, "path": path } });
    w.push(
        "animations",
        json!({
            "name": "everything",
            "samplers": [sampler(lp, "LINEAR"), sampler(lr, "LINEAR"), sampler(ss, "STEP"),
                         sampler(cr, "CUBICSPLINE"), sampler(cp, "CUBICSPLINE")],
            "channels": [channel(0, 0, "translation"), channel(1, 1, "rotation"),
                         channel(2, 1, "scale"), channel(3, 2, "rotation"),
                         channel(4, 2, "translation")],
        }),
    );
    w
}

fn f(v: f32) -> f64 {
    v as f64
}

/// The key interval of `t` and its fraction; times clamp at the ends.
fn locate(t: f64) -> (usize, f64, f64) {
    let k: Vec<f64> = KEYS.iter().map(|&x| f(x)).collect();
    if t <= k[0] {
        return (0, 0.0, k[1] - k[0]);
    }
    if t >= k[2] {
        return (1, 1.0, k[2] - k[1]);
    }
    let i = if t < k[1] { 0 } else { 1 };
    (i, (t - k[i]) / (k[i + 1] - k[i]), k[i + 1] - k[i])
}

fn hermite(p0: f64, m0: f64, p1: f64, m1: f64, s: f64, td: f64) -> f64 {
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * p0
        + (s3 - 2.0 * s2 + s) * td * m0
        + (-2.0 * s3 + 3.0 * s2) * p1
        + (s3 - s2) * td * m1
}

/// The spec's local transforms at `t`, from first principles.
fn expected(t: f64) -> [DMat4; 3] {
    let (i, u, td) = locate(t);
    // root: LINEAR translation.
    let lerp = |a: f32, b: f32| f(a) + (f(b) - f(a)) * u;
    let root_t = DVec3::new(
        lerp(LINEAR_POS[i][0], LINEAR_POS[i + 1][0]),
        lerp(LINEAR_POS[i][1], LINEAR_POS[i + 1][1]),
        lerp(LINEAR_POS[i][2], LINEAR_POS[i + 1][2]),
    );
    // arm: LINEAR rotation (slerp, shortest path), STEP scale.
    let a: [f64; 4] = LINEAR_ROT[i].map(f);
    let mut b: [f64; 4] = LINEAR_ROT[i + 1].map(f);
    let mut dot: f64 = (0..4).map(|c| a[c] * b[c]).sum();
    if dot < 0.0 {
        b = b.map(|x| -x);
        dot = -dot;
    }
    let theta = dot.min(1.0).acos();
    let (wa, wb) = if theta < 1e-12 {
        (1.0 - u, u)
    } else {
        (
            ((1.0 - u) * theta).sin() / theta.sin(),
            (u * theta).sin() / theta.sin(),
        )
    };
    let q: Vec<f64> = (0..4).map(|c| wa * a[c] + wb * b[c]).collect();
    let arm_r = DQuat::from_xyzw(q[0], q[1], q[2], q[3]).normalize();
    let step = if u >= 1.0 { i + 1 } else { i };
    let arm_s = DVec3::from_array(STEP_SCALE[step].map(f));
    // hand: CUBICSPLINE rotation and translation.
    let cub = |k: &[[[f32; 4]; 3]; 3], c: usize| {
        hermite(
            f(k[i][1][c]),
            f(k[i][2][c]),
            f(k[i + 1][1][c]),
            f(k[i + 1][0][c]),
            u,
            td,
        )
    };
    let hr = DQuat::from_xyzw(
        cub(&CUBIC_ROT, 0),
        cub(&CUBIC_ROT, 1),
        cub(&CUBIC_ROT, 2),
        cub(&CUBIC_ROT, 3),
    )
    .normalize();
    let cubp = |c: usize| {
        hermite(
            f(CUBIC_POS[i][1][c]),
            f(CUBIC_POS[i][2][c]),
            f(CUBIC_POS[i + 1][1][c]),
            f(CUBIC_POS[i + 1][0][c]),
            u,
            td,
        )
    };
    let ht = DVec3::new(cubp(0), cubp(1), cubp(2));
    [
        DMat4::from_translation(root_t),
        DMat4::from_scale_rotation_translation(arm_s, arm_r, DVec3::Y),
        DMat4::from_rotation_translation(hr, ht),
    ]
}

const FPS: f64 = 10.0;

fn scene(path: &str, extra: &str) -> String {
    format!(
        "[render]\nfps = {FPS}\nframes = [0, 16]\n[camera]\nposition = [0, 1, 6]\nlook_at = [0, 1, 0]\n\
         [[lights]]\nkind = \"point\"\nposition = [3, 5, 4]\nintensity = [40, 40, 40]\n\
         [[imports]]\npath = \"{path}\"\nname = \"g\"\n{extra}"
    )
}

fn sample_all(dir: &TempDir, scene_text: &str) -> Vec<Value> {
    let path = dir.write("s.toml", scene_text);
    let (code, out, err) = go("sample --format json", &[s(&path)]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str::<Value>(&out)
        .unwrap()
        .as_array()
        .unwrap()
        .clone()
}

fn world_of(v: &Value) -> (DVec3, [[f64; 3]; 3]) {
    let p = v["position"].as_array().unwrap();
    let p = DVec3::new(
        p[0].as_f64().unwrap(),
        p[1].as_f64().unwrap(),
        p[2].as_f64().unwrap(),
    );
    let m = v["matrix"].as_array().unwrap();
    let row = |i: usize| {
        let r = m[i].as_array().unwrap();
        [0, 1, 2].map(|j| r[j].as_f64().unwrap())
    };
    (p, [row(0), row(1), row(2)])
}

#[test]
fn every_sampler_kind_samples_as_the_spec_says_and_gltf_and_glb_agree() {
    let dir = TempDir::new("gltf-anim");
    let w = animated();
    std::fs::write(dir.join("a.gltf"), w.gltf_embedded()).unwrap();
    std::fs::write(dir.join("a.glb"), w.glb()).unwrap();
    let from_gltf = sample_all(&dir, &scene("a.gltf", ""));
    let from_glb = sample_all(&dir, &scene("a.glb", ""));
    assert_eq!(from_gltf, from_glb, "the .gltf and .glb forms differ");
    let mut checked = 0;
    for v in &from_gltf {
        let frame = v["frame"].as_u64().unwrap();
        let t = frame as f64 / FPS;
        let [r, a, h] = expected(t);
        let want = match v["object"].as_str().unwrap() {
            "g/root" => r,
            "g/arm" => r * a,
            "g/hand" => r * a * h,
            other => panic!("unexpected object {other}"),
        };
        let (p, m) = world_of(v);
        assert!(
            (p - want.w_axis.truncate()).abs().max_element() < 1e-6,
            "{} at frame {frame}: {p} against {}",
            v["object"],
            want.w_axis.truncate()
        );
        for i in 0..3 {
            for j in 0..3 {
                let e = want.col(j)[i];
                assert!(
                    (m[i][j] - e).abs() < 1e-6,
                    "{} at frame {frame}: m[{i}][{j}] = {} against {e}",
                    v["object"],
                    m[i][j]
                );
            }
        }
        checked += 1;
    }
    // Frames 0..=16 of three objects, most of them between keys (0.7 s and 1.3 s are not
    // frames at 10 fps), and past the last key (clamped).
    assert_eq!(checked, 17 * 3);
}

#[test]
fn a_static_model_renders_with_its_camera_light_and_materials_and_save_scene_agrees() {
    let dir = TempDir::new("gltf-static");
    let mut w = animated();
    w.doc.as_object_mut().unwrap().remove("animations");
    // A camera node looking at the model from +Z, and a point light, under the root.
    w.push(
        "cameras",
        json!({ "type": "perspective", "perspective": { "yfov": 0.7, "znear": 0.1 } }),
    );
    w.doc["extensionsUsed"] = json!(["KHR_lights_punctual"]);
    w.doc["extensions"] = json!({ "KHR_lights_punctual": { "lights": [
        { "type": "point", "color": [1.0, 0.9, 0.8], "intensity": 30.0 } ] } });
    w.push(
        "nodes",
        json!({ "name": "cam", "camera": 0, "translation": [0.3, 1.0, 4.0] }),
    );
    w.push(
        "nodes",
        json!({ "name": "lamp", "translation": [2.0, 4.0, 3.0],
        "extensions": { "KHR_lights_punctual": { "light": 0 } } }),
    );
    w.doc["scenes"] = json!([{ "nodes": [0, 3, 4] }]);
    let (json, bin) = w.gltf_external("m.bin");
    std::fs::write(dir.join("m.gltf"), json).unwrap();
    std::fs::write(dir.join("m.bin"), bin).unwrap();
    // No [camera]: the file's is used.
    let with_imports = dir.write(
        "imports.toml",
        "[render]\nresolution = [96, 64]\nsamples = 2\nbackground = [0.1, 0.1, 0.12]\n\
         [[imports]]\npath = \"m.gltf\"\nname = \"m\"\n",
    );
    let (code, out, err) = go("check", &[s(&with_imports)]);
    assert_eq!(code, 0, "{out}\n{err}");
    let saved = dir.join("saved.toml");
    let (code, out, err) = go(
        "import --name m",
        &[s(&dir.join("m.gltf")), "--save-scene", s(&saved)],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("5 nodes"), "{out}");
    let text = std::fs::read_to_string(&saved).unwrap();
    for needle in [
        "name = \"m/root\"",
        "name = \"m/arm\"",
        "parent = \"m/root\"",
        "[materials.\"m/clay\"]",
        "gltf_mesh = 0",
        "parent = \"m/cam\"",
        "kind = \"point\"",
    ] {
        assert!(text.contains(needle), "{needle} missing from\n{text}");
    }
    // Both nodes that use mesh 0 name the same mesh.
    assert_eq!(
        text.matches("gltf_mesh = 0, gltf_primitive = 0").count(),
        2,
        "{text}"
    );
    let render = |scene: &std::path::Path, out: &str| {
        let out = dir.join(out);
        let (code, _, err) = go(
            "render --frames 0 --resolution 96x64 --samples 2 --out",
            &[s(&out), s(scene)],
        );
        assert_eq!(code, 0, "{err}");
        image::open(out.join("frame_0000.png")).unwrap().to_rgba8()
    };
    let (head, _) = text.split_once("# ---- imported ----").expect("the marker");
    // The saved scene's own tables (render, camera, floor) with the import in place of the
    // expanded tables: the same pixels.
    let again = dir.write(
        "again.toml",
        &format!("{head}\n[[imports]]\npath = \"m.gltf\"\nname = \"m\"\n"),
    );
    let a = render(&saved, "a");
    let b = render(&again, "b");
    assert_eq!(a, b, "the saved scene and the import render differently");
    // The model is in the picture.
    let lit = a.pixels().filter(|p| p.0[0] > 60).count();
    assert!(lit > 50, "{lit} lit pixels");
}

#[test]
fn bad_gltf_files_are_exit_code_2_naming_the_file() {
    let dir = TempDir::new("gltf-bad");
    let good = animated();
    let mut cycle = animated();
    cycle.doc["nodes"][2]["children"] = json!([0]);
    let mut counts = animated();
    counts.doc["animations"][0]["samplers"][0]["interpolation"] = json!("CUBICSPLINE");
    let huge = good
        .gltf_embedded()
        .replace("\"count\":4", "\"count\":4000000000");
    assert!(huge.contains("4000000000"));
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("truncated.glb", good.glb()[..40].to_vec()),
        ("cycle.gltf", cycle.gltf_embedded().into_bytes()),
        ("counts.gltf", counts.gltf_embedded().into_bytes()),
        ("huge.gltf", huge.into_bytes()),
    ];
    for (name, bytes) in cases {
        std::fs::write(dir.join(name), &bytes).unwrap();
        let scene_file = dir.write("s.toml", &scene(name, ""));
        let (code, _, err) = go("check", &[s(&scene_file)]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(name), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
}
