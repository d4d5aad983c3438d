//! `sample` (ARCHITECTURE.md: Contracts, the command line): its JSON and CSV schema, and its numbers against the interpolation
//! core's own curves (slerp, squad, spline, catmull-rom, a formula, and Euler angles in all 24
//! sequences).

use std::collections::BTreeSet;
use std::path::Path;

use glam::{DMat3, DQuat, DVec3, DVec4};
use serde_json::Value;

use inbetween::interp::euler::{EulerSeq, euler_lerp, euler_to_mat, euler_to_quat};
use inbetween::interp::rotation_curve::{RotationCurve, RotationKey, RotationMode};
use inbetween::interp::track::Track;
use inbetween::interp::vector::{VectorCurve, VectorKey, VectorMode};

mod common;
use common::*;

fn sample_json(scene: &Path, words: &str) -> Vec<Value> {
    let (code, out, err) = go(&format!("sample --format json {words}"), &[s(scene)]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

fn nums(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).unwrap()
}

#[test]
fn sample_json_and_csv_follow_the_schema() {
    let scene = lecture();
    let rows = sample_json(&scene, "--frames 0,6,30,54");
    assert_eq!(rows.len(), 4 * 8);
    let keys: BTreeSet<&str> = ["frame", "t", "object", "position", "quat_wxyz", "matrix"].into();
    for r in &rows {
        let got: BTreeSet<&str> = r.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(got, keys);
        let (t, frame) = (r["t"].as_f64(), r["frame"].as_u64());
        assert_eq!(t, frame.map(|f| f as f64 / 24.0));
        assert_eq!(nums(&r["position"]).len(), 3);
        assert!(r["quat_wxyz"].is_null() || nums(&r["quat_wxyz"]).len() == 4);
        let m = r["matrix"].as_array().unwrap();
        assert!(m.len() == 3 && m.iter().all(|row| nums(row).len() == 3));
    }
    // Per frame, the objects in file order.
    let order: Vec<String> = rows[7..10]
        .iter()
        .map(|r| format!("{}", r["object"]))
        .collect();
    assert_eq!(order, ["\"ball\"", "\"floor\"", "\"matrix-lerp\""]);
    assert_eq!(
        (&rows[7]["frame"], &rows[8]["frame"]),
        (&0.into(), &6.into())
    );
    // Matrix lerp has no quaternion between its keys (t = 0.25 and 2.25), nor has its child.
    let find = |f: u64, o: &str| rows.iter().find(|r| r["frame"] == f && r["object"] == o);
    let at = |f: u64, o: &str| find(f, o).unwrap();
    for o in ["matrix-lerp", "nose-matrix-lerp"] {
        assert!(!at(0, o)["quat_wxyz"].is_null(), "{o}");
        assert!(at(30, o)["quat_wxyz"].is_null(), "{o}");
    }
    assert!(!at(30, "slerp")["quat_wxyz"].is_null());

    // CSV: the same rows and numbers, the quaternion empty where JSON has null.
    let (code, out, err) = go("sample --frames 0,6,30,54 --format csv", &[s(&scene)]);
    assert_eq!(code, 0, "{err}");
    let mut lines = out.lines();
    let header = "frame,t,object,px,py,pz,qw,qx,qy,qz,m00,m01,m02,m10,m11,m12,m20,m21,m22";
    assert_eq!(lines.next(), Some(header));
    let csv: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(csv.len(), rows.len());
    for (c, r) in csv.iter().zip(&rows) {
        assert_eq!(c.len(), 19);
        assert_eq!(c[0].parse::<u64>().unwrap(), r["frame"].as_u64().unwrap());
        assert_eq!(c[1].parse::<f64>().unwrap(), r["t"].as_f64().unwrap());
        assert_eq!(c[2], r["object"].as_str().unwrap());
        let mut want = nums(&r["position"]);
        match r["quat_wxyz"].is_null() {
            true => assert!(c[6..10].iter().all(|f| f.is_empty()), "{c:?}"),
            false => want.extend(nums(&r["quat_wxyz"])),
        }
        want.extend(r["matrix"].as_array().unwrap().iter().flat_map(nums));
        let fields = c[3..].iter().filter(|f| !f.is_empty());
        let got: Vec<f64> = fields.map(|f| f.parse().unwrap()).collect();
        assert_eq!(got, want, "{c:?}");
    }

    // --object filters (repeatable); an unknown name is bad usage with a suggestion.
    let only = sample_json(&scene, "--frames 1-3 --object ball --object euler");
    let names: Vec<&str> = only.iter().map(|r| r["object"].as_str().unwrap()).collect();
    assert_eq!(names, ["euler", "ball", "euler", "ball", "euler", "ball"]);
    let (code, _, err) = go("sample --object slerpp", &[s(&scene)]);
    assert_eq!(code, 2);
    assert!(err.contains("did you mean \"slerp\""), "{err}");
}

/// `a` and `b` are the same rotation (`q` and `-q` alike) to 1e-12.
fn assert_same_rotation(a: DQuat, b: DQuat, what: &str) {
    let d = |q: DQuat| DVec4::from(q).abs().max_element();
    assert!(d(a - b).min(d(a + b)) < 1e-12, "{what}: {a} vs {b}");
}

/// The rows of `json` (a 3x3 array) equal those of `m` to 1e-12.
fn assert_matrix(json: &Value, m: DMat3, what: &str) {
    let got: Vec<f64> = json.as_array().unwrap().iter().flat_map(nums).collect();
    let want = m.transpose().to_cols_array();
    let far = got.iter().zip(want).any(|(g, w)| (g - w).abs() >= 1e-12);
    assert!(got.len() == 9 && !far, "{what}: {got:?} vs {m}");
}

fn quat_of(row: &Value) -> DQuat {
    let q = nums(&row["quat_wxyz"]);
    DQuat::from_xyzw(q[1], q[2], q[3], q[0])
}

fn assert_close(got: &Value, want: DVec3, what: &str) {
    let got = DVec3::from_slice(&nums(got));
    let err = (got - want).abs().max_element();
    assert!(err < 1e-12, "{what}: {got} vs {want}");
}

/// Keys of the squad and spline tracks: (t, axis, angle in degrees).
type AxisKeys = [(f64, [f64; 3], f64); 4];
const SQUAD: AxisKeys = [
    (0.0, [0.0, 1.0, 0.0], 20.0),
    (0.1, [1.0, 0.0, 0.0], 80.0),
    (0.35, [0.0, 0.0, 1.0], -120.0),
    (0.5, [1.0, 1.0, 0.0], 45.0),
];
const SPLINE: AxisKeys = [
    (0.05, [0.0, 0.0, 1.0], 10.0),
    (0.2, [0.0, 1.0, 0.0], 100.0),
    (0.3, [1.0, 0.0, 1.0], 170.0),
    (0.45, [1.0, -1.0, 0.5], 60.0),
];
/// Keys of the catmull-rom translate track: (t, value).
const PATH: [(f64, [f64; 3]); 4] = [
    (0.0, [0.0, 0.0, 0.0]),
    (0.15, [1.0, 2.0, -1.0]),
    (0.3, [2.0, 0.5, 0.0]),
    (0.45, [3.0, -1.0, 2.0]),
];

/// `[{ t = .., axis_deg = .., angle_deg = .. }, ...]`
fn axis_keys(keys: &AxisKeys) -> String {
    let key = |(t, a, d): &(f64, [f64; 3], f64)| {
        format!("{{ t = {t:?}, axis_deg = {a:?}, angle_deg = {d:?} }}")
    };
    format!("[{}]", keys.iter().map(key).collect::<Vec<_>>().join(", "))
}

fn core_scene() -> String {
    let key = |(t, v): &(f64, [f64; 3])| format!("{{ t = {t:?}, value = {v:?} }}");
    let path = PATH.iter().map(key).collect::<Vec<_>>().join(", ");
    format!(
        r#"[render]
resolution = [32, 18]
fps = 24
frames = [0, 14]

[camera]
position = [0.0, 1.0, 8.0]
look_at = [0.0, 0.0, 0.0]

[[objects]]
name = "slerp"
[objects.rotate]
interpolate = "slerp"
keys = [
  {{ t = 0.0, quat_wxyz = [1.0, 0.0, 0.0, 0.0] }},
  {{ t = 0.25, axis_deg = [1.0, 2.0, 3.0], angle_deg = 150.0 }},
  {{ t = 0.5, euler_deg = [10.0, -40.0, 70.0], order = "zyx" }},
]

[[objects]]
name = "formula"
translate = "[sin(2*t), t*t - 1, 0.5*cos(3*t) + frame/24]"

[[objects]]
name = "squad"
rotate = {{ interpolate = "squad", keys = {} }}

[[objects]]
name = "spline"
rotate = {{ interpolate = "spline", keys = {} }}

[[objects]]
name = "catmull-rom"
translate = {{ interpolate = "catmull-rom", keys = [{path}] }}
"#,
        axis_keys(&SQUAD),
        axis_keys(&SPLINE),
    )
}

fn axis_angle(axis: [f64; 3], deg: f64) -> RotationKey {
    let axis = DVec3::from(axis).normalize();
    RotationKey::Quat(DQuat::from_axis_angle(axis, deg.to_radians()))
}

fn rad(d: [f64; 3]) -> DVec3 {
    DVec3::new(d[0].to_radians(), d[1].to_radians(), d[2].to_radians())
}

fn rotation_track(mode: RotationMode, times: &[f64], keys: &[RotationKey]) -> Track<RotationCurve> {
    let curve = RotationCurve::new(mode, times, keys, EulerSeq::default()).unwrap();
    Track::new(times, curve).unwrap()
}

fn axis_track(mode: RotationMode, keys: &AxisKeys) -> Track<RotationCurve> {
    let times: Vec<f64> = keys.iter().map(|k| k.0).collect();
    let keys: Vec<RotationKey> = keys.iter().map(|k| axis_angle(k.1, k.2)).collect();
    rotation_track(mode, &times, &keys)
}

#[test]
fn sample_equals_the_interpolation_core() {
    let dir = TempDir::new("core");
    let scene = dir.write("core.toml", &core_scene());
    let rows = sample_json(&scene, "");
    assert_eq!(rows.len(), 15 * 5);
    let zyx = "zyx".parse().unwrap();
    let angles = rad([10.0, -40.0, 70.0]);
    let euler = RotationKey::Euler { seq: zyx, angles };
    let slerp_keys = [
        RotationKey::Quat(DQuat::IDENTITY),
        axis_angle([1.0, 2.0, 3.0], 150.0),
        euler,
    ];
    let slerp = rotation_track(RotationMode::Slerp, &[0.0, 0.25, 0.5], &slerp_keys);
    let tracks = [
        ("slerp", slerp),
        ("squad", axis_track(RotationMode::Squad, &SQUAD)),
        ("spline", axis_track(RotationMode::Spline, &SPLINE)),
    ];
    let times: Vec<f64> = PATH.iter().map(|k| k.0).collect();
    let keys: Vec<VectorKey<DVec3>> = PATH.iter().map(|k| VectorKey::new(k.1.into())).collect();
    let curve = VectorCurve::new(VectorMode::CatmullRom, &times, &keys).unwrap();
    let path = Track::new(&times, curve).unwrap();
    for frame in 0..=14u64 {
        let t = frame as f64 / 24.0;
        let find = |o: &str| {
            rows.iter()
                .find(|r| r["frame"] == frame && r["object"] == o)
        };
        let row = |o: &str| find(o).unwrap();
        for (name, track) in &tracks {
            let (r, what) = (row(name), format!("{name} at frame {frame}"));
            let q = track.sample(t).quat().unwrap();
            assert_same_rotation(quat_of(r), q, &what);
            assert_matrix(&r["matrix"], DMat3::from_quat(q), &what);
            assert_eq!(nums(&r["position"]), [0.0; 3]);
        }
        let what = format!("at frame {frame}");
        assert_close(&row("catmull-rom")["position"], path.sample(t), &what);
        let f = DVec3::new((2.0 * t).sin(), t * t - 1.0, 0.5 * (3.0 * t).cos() + t);
        assert_close(&row("formula")["position"], f, &what);
        for o in ["catmull-rom", "formula"] {
            assert_same_rotation(quat_of(row(o)), DQuat::IDENTITY, o);
        }
    }
}

#[test]
fn euler_keys_of_all_24_sequences_round_trip() {
    let constant = [30.0, -50.0, 110.0];
    let (k0, k1) = ([10.0, 20.0, 30.0], [100.0, -60.0, 250.0]);
    let mut text =
        String::from("[render]\nfps = 2\nframes = [0, 2]\n[camera]\nposition = [0, 0, 5]\n");
    let keys = format!("[{{ t = 0.0, euler_deg = {k0:?} }}, {{ t = 1.0, euler_deg = {k1:?} }}]");
    for seq in EulerSeq::ALL {
        let c = format!("{{ euler_deg = {constant:?}, order = \"{seq}\" }}");
        let k = format!("{{ interpolate = \"euler\", order = \"{seq}\", keys = {keys} }}");
        let objects = format!(
            "[[objects]]\nname = \"const-{seq}\"\nrotate = {c}\n[[objects]]\nname = \"track-{seq}\"\nrotate = {k}\n"
        );
        text.push_str(&objects);
    }
    let dir = TempDir::new("euler");
    let scene = dir.write("euler.toml", &text);
    let rows = sample_json(&scene, "--frames 1");
    assert_eq!(rows.len(), 48);
    for seq in EulerSeq::ALL {
        let row = |o: String| rows.iter().find(|r| r["object"] == o.as_str()).unwrap();
        let (c, what) = (row(format!("const-{seq}")), format!("constant {seq}"));
        assert_same_rotation(quat_of(c), euler_to_quat(seq, rad(constant)), &what);
        assert_matrix(&c["matrix"], euler_to_mat(seq, rad(constant)), &what);
        // Frame 1 is t = 0.5, halfway between the keys: the midpoint of the angles as written.
        let mid = euler_lerp(rad(k0), rad(k1), 0.5);
        let (k, what) = (row(format!("track-{seq}")), format!("track {seq}"));
        assert_same_rotation(quat_of(k), euler_to_quat(seq, mid), &what);
        assert_matrix(&k["matrix"], euler_to_mat(seq, mid), &what);
    }
}
