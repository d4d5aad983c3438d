//! The scene loader never panics, whatever the text (ARCHITECTURE.md: Contracts, files and failures): property tests feed
//! `Scene::from_text` arbitrary strings, TOML-like noise, and valid scenes (the shipped lecture
//! scene and a few hand-written ones that use every part of the format) mutated by deleting a
//! byte range, duplicating or swapping lines, replacing a number (by a random one, `nan`,
//! `inf`, `-1`, `0`, `1e300`, ...) or a key name (by a random identifier or another key of the
//! format), inserting a line, or truncating. Each text loads or fails; a scene that loads
//! evaluates (`at` and `poses`) at its first, a middle and its last frame without panicking; and
//! every `SceneError::Invalid` (and `Evaluate`) has a message and, when it names a line, a line
//! the text has. Texts that would make the loader open a mesh file are skipped, so that nothing
//! outside the repository is read.

use std::path::Path;

use proptest::prelude::*;

use inbetween::scene::{Scene, SceneError};

const LECTURE: &str = include_str!("../scenes/lecture.toml");

/// Tracks of every vector and rotation mode, easing, extrapolation, constant speed, turns,
/// variables, scales.
const TRACKS: &str = r#"[render]
resolution = [48, 27]
fps = 12
frames = [0, 24]
samples = 1
max_depth = 3
seed = 7
exposure = 0.5

[variables]
wobble = "sin(3*t)"
ramp = { interpolate = "linear", keys = [ { t = 0.0, value = 0.0 }, { t = 2.0, value = 1.0 } ] }

[camera]
position = [0.0, 2.0, 9.0]
look_at = [0.0, 0.5, 0.0]
fov_deg = "40 + 5*wobble"

[[lights]]
kind = "point"
position = [4.0, 6.0, 4.0]
intensity = [80.0, 80.0, 80.0]

[materials.paint]
albedo = "[0.5 + 0.3*ramp, 0.2, 0.1]"
specular = 0.3
shininess = 40.0

[[objects]]
name = "hermite"
shape = { sphere = { radius = 0.3 } }
material = "paint"
translate = { interpolate = "hermite", keys = [ { t = 0.0, value = [0, 0, 0], out_tangent = [1, 0, 0] }, { t = 1.0, value = [1, 1, 0], in_tangent = [0, 1, 0], out_tangent = [0, 1, 0] }, { t = 2.0, value = [2, 0, 0], in_tangent = [1, 0, 0] } ] }
rotate = { interpolate = "squad", easing = "in-out", keys = [ { t = 0.0, quat_wxyz = [1, 0, 0, 0] }, { t = 0.5, axis_deg = [0, 1, 0], angle_deg = 90.0 }, { t = 1.5, euler_deg = [30, 60, 10], order = "zxz" }, { t = 2.0, matrix = [[0, -1, 0], [1, 0, 0], [0, 0, 1]] } ] }

[[objects]]
name = "bezier"
shape = { box = { half_size = [0.2, 0.3, 0.4] } }
translate = { interpolate = "bezier", extrapolate = "ping-pong", keys = [ { t = 0.0, value = [-2, 0, 0], handle_out = [-1, 1, 0] }, { t = 1.0, value = [0, 0, 1] }, { t = 1.5, value = [1, 0, 0], handle_in = [0.5, 1, 0] } ] }
rotate = { interpolate = "spline", extrapolate = "cycle", keys = [ { t = 0.0, quat_wxyz = [1, 0, 0, 0] }, { t = 0.7, axis_deg = [1, 0, 0], angle_deg = 170.0 }, { t = 1.4, axis_deg = [0, 0, 1], angle_deg = -120.0 } ] }
scale = 1.5

[[objects]]
name = "bspline"
shape = { cylinder = { radius = 0.2, half_height = 0.5 } }
translate = { interpolate = "bspline", constant_speed = true, keys = [ { t = 0.0, value = [0, 0, -1] }, { t = 0.5, value = [1, 0, -1] }, { t = 1.0, value = [1, 1, -1] }, { t = 2.0, value = [0, 1, -1] } ] }
rotate = { interpolate = "bspline", keys = [ { t = 0.0, quat_wxyz = [1, 0, 0, 0] }, { t = 1.0, axis_deg = [0, 1, 1], angle_deg = 60.0 }, { t = 2.0, axis_deg = [1, 1, 1], angle_deg = 120.0 } ] }
scale = "[1, 1 + 0.2*wobble, 1]"

[[objects]]
name = "others"
shape = { cone = { radius = 0.3, height = 0.6 } }
translate = { interpolate = "centripetal", keys = [ { t = 0.0, value = [0, 0, 2] }, { t = 1.0, value = [1, 0, 2] }, { t = 2.0, value = [1, 1, 2] } ] }
rotate = { interpolate = "euler", order = "yxz", constant_speed = true, keys = [ { t = 0.0, euler_deg = [0, 0, 0] }, { t = 2.0, euler_deg = [270, 10, -30] } ] }

[[objects]]
name = "turntable"
shape = { torus = { major_radius = 0.5, minor_radius = 0.1 } }
translate = "[2, 0.5 + 0.1*frame/12, 0]"
rotate = { axis_deg = [0, 1, 0], angle_deg = { interpolate = "step", keys = [ { t = 0.0, value = 0.0 }, { t = 1.0, value = 400.0 } ] } }

[[objects]]
name = "steps"
shape = { disk = { radius = 0.5 } }
translate = { interpolate = "step", keys = [ { t = 0.0, value = [0, -1, 0] }, { t = 1.0, value = [0, -0.5, 0] } ] }
rotate = { interpolate = "nlerp", keys = [ { t = 0.0, quat_wxyz = [1, 0, 0, 0] }, { t = 2.0, quat_wxyz = [0, 0, 1, 0] } ] }
visible = false
"#;

/// The hierarchy, aim constraints, camera forms, lights of every kind, materials and patterns.
const RIG: &str = r#"[render]
resolution = [32, 18]
fps = 24
frames = [3, 40]
samples = 2
output = "out/rig/f_###.exr"
background = "[0.2, 0.3, 0.5 + 0.1*sin(t)]"
ambient = [0.05, 0.05, 0.05]
ambient_occlusion = { samples = 4, distance = 1.0 }
transparent_background = true

[camera]
parent = "dolly"
position = [0.0, 1.0, 6.0]
look_at_object = "head"
up = [0.0, 1.0, 0.0]
aperture = 0.05
focus_distance = "6 + t"

[[lights]]
kind = "directional"
direction = [0.3, -1.0, -0.2]
irradiance = [1.0, 1.0, 0.9]

[[lights]]
kind = "sphere"
parent = "head"
position = [0.0, 1.0, 0.0]
radius = "0.2 + 0.05*sin(t)"
intensity = [40.0, 40.0, 40.0]

[materials.floor]
albedo = [0.8, 0.8, 0.8]
pattern = { stripes = { scale = 0.5, axis = "z", space = "world", other = [0.1, 0.1, 0.1] } }

[materials.grid]
albedo = [0.9, 0.9, 0.9]
pattern = { grid = { scale = 1.0, width = 0.1 } }

[materials.glass]
transmission = 1.0
ior = 1.5

[materials.chrome]
albedo = [0.0, 0.0, 0.0]
specular = 1.0
shininess = 200.0
mirror = 0.9
mirror_tint = [1.0, 0.9, 0.8]

[materials.lamp]
emission = "[4, 4, 3 + sin(t)]"

[[objects]]
name = "floor"
shape = { plane = { normal = [0.0, 1.0, 0.0], offset = 0.0 } }
material = "floor"

[[objects]]
name = "dolly"
translate = "[sin(t), 0, 0]"

[[objects]]
name = "body"
shape = { box = { half_size = [0.5, 0.8, 0.3] } }
material = "grid"
translate = { interpolate = "linear", extrapolate = "cycle", keys = [ { t = 0.0, value = [0, 1, 0] }, { t = 1.0, value = [1, 1, 0] } ] }
rotate = { along_path = true }

[[objects]]
name = "head"
parent = "body"
shape = { sphere = { radius = 0.3 } }
material = "glass"
translate = [0.0, 1.1, 0.0]
rotate = { look_at = [0.0, 0.0, 5.0], up = [0.0, 1.0, 0.0] }

[[objects]]
name = "eye"
parent = "head"
shape = { sphere = { radius = 0.08 } }
material = "chrome"
translate = [0.1, 0.1, 0.25]
rotate = { look_at_object = "lamp" }
scale = [1.0, 1.0, 0.5]

[[objects]]
name = "lamp"
shape = { sphere = { radius = 0.2 } }
material = "lamp"
translate = [-2.0, 3.0, 1.0]
rotate = { quat_wxyz = [0.9, 0.1, 0.3, 0.0] }
"#;

/// A minimal scene and an orthographic camera turned by a constant rotation.
const TINY: &str = r#"[camera]
position = [0, 0, 5]
rotate = { euler_deg = [0, 10, 0], order = "xyz" }
orthographic_height = 4.0

[[objects]]
name = "a"
shape = { sphere = { radius = 1 } }
rotate = { matrix = [[1, 0, 0], [0, 0, -1], [0, 1, 0]] }
"#;

static SEEDS: [&str; 4] = [LECTURE, TRACKS, RIG, TINY];

/// Key names of the format, for renaming one key into another.
const KEYS: &[&str] = &[
    "render",
    "resolution",
    "fps",
    "frames",
    "samples",
    "max_depth",
    "seed",
    "output",
    "background",
    "ambient",
    "exposure",
    "ambient_occlusion",
    "distance",
    "camera",
    "position",
    "look_at",
    "look_at_object",
    "along_path",
    "up",
    "fov_deg",
    "orthographic_height",
    "aperture",
    "focus_distance",
    "parent",
    "lights",
    "kind",
    "intensity",
    "direction",
    "irradiance",
    "radius",
    "materials",
    "albedo",
    "pattern",
    "checker",
    "stripes",
    "grid",
    "scale",
    "other",
    "space",
    "axis",
    "width",
    "specular",
    "shininess",
    "mirror",
    "mirror_tint",
    "transmission",
    "ior",
    "emission",
    "objects",
    "name",
    "shape",
    "sphere",
    "box",
    "half_size",
    "plane",
    "normal",
    "offset",
    "disk",
    "cylinder",
    "half_height",
    "cone",
    "height",
    "torus",
    "major_radius",
    "minor_radius",
    "material",
    "translate",
    "rotate",
    "visible",
    "interpolate",
    "keys",
    "t",
    "value",
    "order",
    "easing",
    "extrapolate",
    "constant_speed",
    "euler_deg",
    "axis_deg",
    "angle_deg",
    "quat_wxyz",
    "matrix",
    "in_tangent",
    "out_tangent",
    "handle_in",
    "handle_out",
    "variables",
];

/// Numbers that stress the checks.
const NUMBERS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "+inf",
    "-1",
    "0",
    "-0.0",
    "1",
    "1e300",
    "-1e300",
    "1e-300",
    "1e9",
    "1e10",
    "4294967295",
    "4294967296",
    "18446744073709551615",
    "-9223372036854775808",
    "16384",
    "16385",
    "65536",
    "65537",
    "0.5",
    "180",
    "360",
    "1e-7",
    "2.5",
];

/// Lines that may be inserted.
const LINES: &[&str] = &[
    "[[objects]]",
    "name = \"ball\"",
    "parent = \"ball\"",
    "[render]",
    "[camera]",
    "[[lights]]",
    "kind = \"sphere\"",
    "rotate = { along_path = true }",
    "rotate = { look_at_object = \"floor\" }",
    "translate = \"[t, t/0, ln(t)]\"",
    "translate = \"[sqrt(-1), 0, 0]\"",
    "scale = \"[0, 0, sin(t)]\"",
    "fov_deg = \"180 * t\"",
    "up = [0, 0, -1]",
    "[variables]",
    "x = \"x + t\"",
    "frames = [0, 18446744073709551615]",
    "keys = []",
    "shape = { torus = { major_radius = 0.1, minor_radius = 0.5 } }",
    "albedo = \"[2, -1, t]\"",
    "emission = [1e300, 1e300, 1e300]",
];

#[derive(Debug, Clone)]
enum Mutation {
    DeleteRange(prop::sample::Index, usize),
    DuplicateLine(prop::sample::Index),
    SwapLines(prop::sample::Index, prop::sample::Index),
    ReplaceNumber(prop::sample::Index, String),
    RenameKey(prop::sample::Index, String),
    InsertLine(prop::sample::Index, String),
    Truncate(prop::sample::Index),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let index = any::<prop::sample::Index>;
    let number = prop_oneof![
        prop::sample::select(NUMBERS).prop_map(str::to_owned),
        any::<f64>().prop_map(|x| format!("{x:?}")),
        any::<i64>().prop_map(|x| x.to_string()),
        (-1e3..1e3f64).prop_map(|x| format!("{x}")),
    ];
    let ident = prop_oneof![
        prop::sample::select(KEYS).prop_map(str::to_owned),
        "[a-z_][a-z0-9_-]{0,10}",
    ];
    let line = prop_oneof![
        prop::sample::select(LINES).prop_map(str::to_owned),
        "[a-z_]{1,8} = [-0-9.\\[\\], ]{0,12}",
    ];
    prop_oneof![
        1 => (index(), 0..40usize).prop_map(|(i, n)| Mutation::DeleteRange(i, n)),
        2 => index().prop_map(Mutation::DuplicateLine),
        1 => (index(), index()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        4 => (index(), number).prop_map(|(i, n)| Mutation::ReplaceNumber(i, n)),
        3 => (index(), ident).prop_map(|(i, k)| Mutation::RenameKey(i, k)),
        2 => (index(), line).prop_map(|(i, l)| Mutation::InsertLine(i, l)),
        1 => index().prop_map(Mutation::Truncate),
    ]
}

fn floor_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The byte ranges of the numbers in `text` (a digit run, with its sign, point and exponent).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if !starts {
            i += 1;
            continue;
        }
        let start = if i > 0 && (b[i - 1] == b'-' || b[i - 1] == b'+') {
            i - 1
        } else {
            i
        };
        let mut j = i;
        while j < b.len()
            && (b[j].is_ascii_digit()
                || b"._eE".contains(&b[j])
                || (matches!(b[j], b'-' | b'+') && matches!(b[j - 1], b'e' | b'E')))
        {
            j += 1;
        }
        out.push((start, j));
        i = j;
    }
    out
}

/// The byte ranges of the key names in `text`: identifiers followed by `=`.
fn keys(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_' || c == b'-';
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if !word(b[i]) || (i > 0 && word(b[i - 1])) {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < b.len() && word(b[j]) {
            j += 1;
        }
        let mut k = j;
        while k < b.len() && b[k] == b' ' {
            k += 1;
        }
        if k < b.len() && b[k] == b'=' && !b[i].is_ascii_digit() {
            out.push((i, j));
        }
        i = j;
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<&str> = text.split('\n').collect();
    match m {
        Mutation::DeleteRange(at, n) => {
            if text.is_empty() {
                return String::new();
            }
            let a = floor_boundary(text, at.index(text.len()));
            let b = floor_boundary(text, a + n);
            format!("{}{}", &text[..a], &text[b..])
        }
        Mutation::DuplicateLine(i) => {
            let i = i.index(lines.len());
            lines.insert(i, lines[i]);
            lines.join("\n")
        }
        Mutation::SwapLines(a, b) => {
            let (a, b) = (a.index(lines.len()), b.index(lines.len()));
            lines.swap(a, b);
            lines.join("\n")
        }
        Mutation::ReplaceNumber(i, with) | Mutation::RenameKey(i, with) => {
            let spans = match m {
                Mutation::ReplaceNumber(..) => numbers(text),
                _ => keys(text),
            };
            if spans.is_empty() {
                return text.to_owned();
            }
            let (a, b) = spans[i.index(spans.len())];
            format!("{}{with}{}", &text[..a], &text[b..])
        }
        Mutation::InsertLine(i, line) => {
            let i = i.index(lines.len() + 1);
            lines.insert(i, line);
            lines.join("\n")
        }
        Mutation::Truncate(at) => text[..floor_boundary(text, at.index(text.len() + 1))].to_owned(),
    }
}

/// The number of lines of `text`, counting the (possibly empty) one after the last newline.
fn line_count(text: &str) -> usize {
    text.matches('\n').count() + 1
}

fn check_error(text: &str, e: &SceneError) -> Result<(), TestCaseError> {
    if let Some(d) = e.diagnostic() {
        prop_assert!(!d.message.trim().is_empty(), "empty message: {e:?}");
        if let Some(line) = d.line {
            prop_assert!(line >= 1 && line <= line_count(text), "line {line}: {e}");
            prop_assert!(d.column.is_some_and(|c| c >= 1), "{e:?}");
        }
    }
    prop_assert!(!e.to_string().trim().is_empty());
    Ok(())
}

/// Loads `text`; for a scene, evaluates its first, a middle and its last frame. Errors are
/// checked by [`check_error`]; a panic fails the property (proptest catches it).
fn exercise(text: &str) -> Result<(), TestCaseError> {
    // A mesh path would be opened relative to the working folder: keep to the repository.
    if text.contains("mesh") && text.contains("path") {
        return Ok(());
    }
    let scene = match Scene::from_text(text, Path::new("fuzz.toml")) {
        Ok(scene) => scene,
        Err(e) => {
            prop_assert!(matches!(e, SceneError::Invalid(_)), "{e:?}");
            return check_error(text, &e);
        }
    };
    let r = scene.settings().frames;
    for frame in [r.first, r.first + (r.last - r.first) / 2, r.last] {
        if let Err(e) = scene.at(frame) {
            check_error(text, &e)?;
        }
        match scene.poses(frame) {
            Ok(poses) => prop_assert_eq!(poses.len(), scene.object_count()),
            Err(e) => check_error(text, &e)?,
        }
    }
    Ok(())
}

#[test]
fn every_seed_loads_and_evaluates() {
    for (i, seed) in SEEDS.iter().enumerate() {
        let scene = Scene::from_text(seed, Path::new("seed.toml"))
            .unwrap_or_else(|e| panic!("seed {i}: {e}"));
        let r = scene.settings().frames;
        for frame in r.first..=r.last {
            scene
                .at(frame)
                .unwrap_or_else(|e| panic!("seed {i}, frame {frame}: {e}"));
            scene.poses(frame).unwrap();
        }
        // The mutation helpers find numbers and keys in every seed.
        assert!(
            numbers(seed).len() > 10 && keys(seed).len() > 10,
            "seed {i}"
        );
    }
}

#[test]
fn mutation_helpers_find_numbers_and_keys() {
    let text = "a_b = [1.5, -2e-3, 7]\nx2 = { t = 0.25 }";
    let spans: Vec<&str> = numbers(text).iter().map(|&(a, b)| &text[a..b]).collect();
    assert_eq!(spans, ["1.5", "-2e-3", "7", "0.25"]);
    let spans: Vec<&str> = keys(text).iter().map(|&(a, b)| &text[a..b]).collect();
    assert_eq!(spans, ["a_b", "x2", "t"]);
}

/// `cases` cases, and no regression file written beside the tests (a failure found here is kept
/// as a regular `#[test]` instead).
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn arbitrary_strings_never_panic(text in any::<String>()) {
        exercise(&text)?;
    }

    #[test]
    fn toml_like_noise_never_panics(
        text in "([a-z_]{1,6} = |\\[\\[?[a-z]{1,8}\\]\\]?\n|[-0-9.e]{1,6}|\"[a-z#/ ]{0,6}\"|[{}\\[\\],=\n ]){0,40}"
    ) {
        exercise(&text)?;
    }
}

proptest! {
    #![proptest_config(config(1024))]

    #[test]
    fn mutated_scenes_never_panic(
        seed in prop::sample::select(&SEEDS[..]),
        mutations in prop::collection::vec(mutation(), 1..5),
    ) {
        let mut text = seed.to_owned();
        for m in &mutations {
            text = apply(&text, m);
        }
        exercise(&text)?;
    }
}
