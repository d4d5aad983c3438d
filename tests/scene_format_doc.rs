//! `docs/scene-format.md` cannot drift from the loader: for every table of the scene file (and
//! of the golden manifest), the keys the loader accepts are exactly the keys the reference
//! documents, and every example of its "Worked examples" section loads.
//!
//! The accepted keys come from the loader itself: every serde type of the file denies unknown
//! fields, so a minimal scene with the key `zzz_unknown` in one table fails to load with
//! "unknown key `zzz_unknown` (expected one of `a`, `b`, ...)" (serde's list, reworded by
//! `scene::diagnostic::improve_serde_message`), and that list is the table's keys. Enums (the
//! shapes, the patterns) answer an unknown kind with the list of kinds the same way, and the
//! fields of an enum's struct variant (each shape's table), which toml words otherwise, are
//! reworded into the same form. The light kinds are matched by hand in
//! the loader, whose error for an unknown kind lists them; the names of modes, easings,
//! extrapolations, anchors and the formula language's functions and constants are read from
//! the code's own constants (`named_enum!`'s `NAMES`, `interp::expr`'s lists).
//!
//! The documented keys come from the doc's convention (written at its top, in an HTML comment):
//! a heading whose first backtick span names the context (`### \`[render]\``), then markdown
//! table rows whose first cell is a key in backticks (`` | `fps` | ... ``). Headings of other
//! sections have no backticks.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use inbetween::golden::manifest::Manifest;
use inbetween::interp::expr;
use inbetween::interp::rotation_curve::RotationMode;
use inbetween::interp::track::{Easing, Extrapolation};
use inbetween::interp::vector::VectorMode;
use inbetween::output::text::Anchor;
use inbetween::scene::Scene;
use inbetween::scene::reference::Reference;
use inbetween::sim::rigid::Integrator;

mod common;
use common::toml_blocks;

const DOC: &str = inbetween::scene::reference::SCENE_FORMAT;

/// A camera, so that a scene is complete when the probed table is elsewhere.
const CAMERA: &str = "[camera]\nposition = [0.0, 0.0, 5.0]\n";

/// Context (the doc's heading name) and a scene whose `zzz_unknown` sits in that table.
fn scene_probes() -> Vec<(&'static str, String)> {
    let object = |rest: &str| format!("{CAMERA}[[objects]]\nname = \"a\"\n{rest}\n");
    let shape = |kind: &str| object(&format!("shape = {{ {kind} = {{ zzz_unknown = 1 }} }}"));
    vec![
        ("(scene)", format!("zzz_unknown = 1\n{CAMERA}")),
        ("[render]", format!("[render]\nzzz_unknown = 1\n{CAMERA}")),
        (
            "ambient_occlusion",
            format!(
                "[render]\nambient_occlusion = {{ samples = 8, distance = 1.0, zzz_unknown = 1 }}\n{CAMERA}"
            ),
        ),
        ("[camera]", format!("{CAMERA}zzz_unknown = 1\n")),
        (
            "orbit",
            "[camera]\norbit = { radius = 5.0, zzz_unknown = 1 }\n".to_owned(),
        ),
        (
            "[[lights]]",
            format!("{CAMERA}[[lights]]\nkind = \"point\"\nzzz_unknown = 1\n"),
        ),
        (
            "[materials.NAME]",
            format!("{CAMERA}[materials.m]\nzzz_unknown = 1\n"),
        ),
        (
            "pattern",
            format!("{CAMERA}[materials.m]\npattern = {{ zzz_unknown = 1 }}\n"),
        ),
        (
            "pattern parameters",
            format!("{CAMERA}[materials.m]\npattern = {{ checker = {{ zzz_unknown = 1 }} }}\n"),
        ),
        ("[[objects]]", object("zzz_unknown = 1")),
        ("shape", object("shape = { zzz_unknown = 1 }")),
        ("shape.sphere", shape("sphere")),
        ("shape.box", shape("box")),
        ("shape.plane", shape("plane")),
        ("shape.disk", shape("disk")),
        ("shape.cylinder", shape("cylinder")),
        ("shape.cone", shape("cone")),
        ("shape.torus", shape("torus")),
        ("shape.mesh", shape("mesh")),
        ("shape.julia", shape("julia")),
        (
            "slice",
            object("shape = { julia = { c_wxyz = [0, 0, 0, 0], slice = { zzz_unknown = 1 } } }"),
        ),
        (
            "[[captions]]",
            format!("{CAMERA}[[captions]]\ntext = \"x\"\nzzz_unknown = 1\n"),
        ),
        // A scalar track (the camera's field of view) and a vector track (its position) are
        // one serde type with two value types; the doc has one table for both, checked twice.
        (
            "track",
            "[camera]\nposition = [0, 0, 5]\nfov_deg = { zzz_unknown = 1 }\n".to_owned(),
        ),
        ("track", "[camera]\nposition = { zzz_unknown = 1 }\n".to_owned()),
        (
            "track key",
            "[camera]\nposition = [0, 0, 5]\nfov_deg = { interpolate = \"linear\", keys = [ { t = 0, value = 40, zzz_unknown = 1 } ] }\n"
                .to_owned(),
        ),
        (
            "track key",
            "[camera]\nposition = { interpolate = \"linear\", keys = [ { t = 0, value = [0, 0, 5], zzz_unknown = 1 } ] }\n"
                .to_owned(),
        ),
        (
            "[simulation]",
            format!("{CAMERA}[simulation]\nzzz_unknown = 1\n"),
        ),
        ("[objects.body]", object("body = { zzz_unknown = 1 }")),
        ("shape.spheres", shape("spheres")),
        ("shape.particles", shape("particles")),
        ("[objects.emitter]", object("emitter = { zzz_unknown = 1 }")),
        ("shape.cloth", shape("cloth")),
        ("shape.rope", shape("rope")),
        ("[objects.cloth]", object("cloth = { zzz_unknown = 1 }")),
        ("emitter shape", object("emitter = { shape = { zzz_unknown = 1 } }")),
        (
            "emitter shape.disc",
            object("emitter = { shape = { disc = { zzz_unknown = 1 } } }"),
        ),
        (
            "emitter shape.box",
            object("emitter = { shape = { box = { zzz_unknown = 1 } } }"),
        ),
        (
            "[[ik]]",
            format!("{CAMERA}[[ik]]\nchain = []\nend = \"a\"\nzzz_unknown = 1\n"),
        ),
        (
            "[[imports]]",
            format!("{CAMERA}[[imports]]\npath = \"x.bvh\"\nname = \"a\"\nzzz_unknown = 1\n"),
        ),
        (
            "[ik.joints.NAME]",
            format!(
                "{CAMERA}[[ik]]\nchain = []\nend = \"a\"\n[ik.joints.a]\naxis = [0, 0, 1]\nzzz_unknown = 1\n"
            ),
        ),
        ("rotation", object("rotate = { zzz_unknown = 1 }")),
        (
            "rotation key",
            object("rotate = { interpolate = \"slerp\", keys = [ { t = 0, zzz_unknown = 1 } ] }"),
        ),
    ]
}

/// Context and a golden manifest whose `zzz_unknown` sits in that table.
fn manifest_probes() -> Vec<(&'static str, &'static str)> {
    vec![
        ("(manifest)", "zzz_unknown = 1\n"),
        ("[defaults]", "[defaults]\nzzz_unknown = 1\n"),
        (
            "[[test]]",
            "[[test]]\nname = \"a\"\nscene = \"a.toml\"\nframes = \"0\"\nzzz_unknown = 1\n",
        ),
    ]
}

/// The expected list of an error about `zzz_unknown`: "unknown key `zzz_unknown` ...
/// (expected one of `a`, `b`)" (the loader words serde's and toml's messages alike).
fn expected_keys(context: &str, message: &str) -> BTreeSet<String> {
    assert!(
        message.contains("`zzz_unknown`"),
        "{context}: the probe did not fail on `zzz_unknown`:\n{message}"
    );
    let marker = "(expected one of ";
    let start = message
        .find(marker)
        .unwrap_or_else(|| panic!("{context}: no list of expected keys in:\n{message}"))
        + marker.len();
    let end = start
        + message[start..]
            .find(')')
            .unwrap_or_else(|| panic!("{context}: unterminated list in:\n{message}"));
    let keys: BTreeSet<String> = message[start..end]
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_owned)
        .collect();
    assert!(!keys.is_empty(), "{context}: an empty list in:\n{message}");
    keys
}

/// The keys the loader accepts, per context.
fn accepted() -> BTreeMap<String, BTreeSet<String>> {
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut add = |context: &str, keys: BTreeSet<String>| {
        if let Some(prev) = out.get(context) {
            assert_eq!(
                prev, &keys,
                "{context}: two probes of one documented table disagree"
            );
        }
        out.insert(context.to_owned(), keys);
    };
    for (context, text) in scene_probes() {
        let message = match Scene::from_text(&text, Path::new("t.toml")) {
            Ok(_) => panic!("{context}: the probe loaded:\n{text}"),
            Err(e) => e.to_string(),
        };
        add(context, expected_keys(context, &message));
    }
    let dir =
        std::env::temp_dir().join(format!("inbetween-scene-format-doc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (context, text) in manifest_probes() {
        let path = dir.join("manifest.toml");
        std::fs::write(&path, text).unwrap();
        let message = match Manifest::load(&path) {
            Ok(_) => panic!("{context}: the probe loaded:\n{text}"),
            Err(e) => e.to_string(),
        };
        add(context, expected_keys(context, &message));
    }
    let _ = std::fs::remove_dir_all(&dir);
    // The light kinds are a string the loader matches by hand; its error lists them in quotes.
    let text = format!("{CAMERA}[[lights]]\nkind = \"zzz_unknown\"\n");
    let message = match Scene::from_text(&text, Path::new("t.toml")) {
        Ok(_) => panic!("light kinds: the probe loaded:\n{text}"),
        Err(e) => e.to_string(),
    };
    let list = message
        .split_once("(expected ")
        .unwrap_or_else(|| panic!("light kinds: no list in:\n{message}"))
        .1;
    let list = &list[..list.find(')').unwrap()];
    add(
        "light kinds",
        list.split('"')
            .skip(1)
            .step_by(2)
            .map(str::to_owned)
            .collect(),
    );
    // Lists of names the code keeps as constants (`named_enum!`'s `NAMES`, the formula
    // language's functions and constants): read from those constants.
    let names = |list: &[&str]| list.iter().map(|s| (*s).to_owned()).collect();
    add("vector interpolate", names(&VectorMode::NAMES));
    add("rotation interpolate", names(&RotationMode::NAMES));
    add("easing", names(&Easing::NAMES));
    add("extrapolate", names(&Extrapolation::NAMES));
    add("anchor", names(&Anchor::NAMES));
    add("integrator", names(&Integrator::NAMES));
    add("ik solver", names(&inbetween::sim::ik::IkSolver::NAMES));
    add(
        "cloth integrator",
        names(&inbetween::sim::cloth::ClothIntegrator::NAMES),
    );
    add(
        "functions",
        names(&[expr::UNARY_FUNCTIONS, expr::BINARY_FUNCTIONS].concat()),
    );
    add("constants", names(expr::CONSTANTS));
    out
}

/// The keys the doc documents, per context (see the convention at the top of the doc), read
/// by the library's reader of the doc (the one the JSON Schema takes its descriptions from).
fn documented() -> BTreeMap<String, BTreeSet<String>> {
    let reference = Reference::parse(DOC).unwrap_or_else(|e| panic!("{e}"));
    reference
        .contexts()
        .map(|(c, rows)| (c.to_owned(), rows.iter().map(|r| r.key.clone()).collect()))
        .collect()
}

#[test]
fn every_table_documents_exactly_the_keys_the_loader_accepts() {
    let accepted = accepted();
    let documented = documented();
    let mut problems = Vec::new();
    for (context, keys) in &accepted {
        let Some(doc) = documented.get(context) else {
            problems.push(format!(
                "`{context}`: no heading names it (expected keys: {keys:?})"
            ));
            continue;
        };
        let missing: Vec<&String> = keys.difference(doc).collect();
        let extra: Vec<&String> = doc.difference(keys).collect();
        if !missing.is_empty() {
            problems.push(format!(
                "`{context}`: accepted by the loader but not documented: {missing:?}"
            ));
        }
        if !extra.is_empty() {
            problems.push(format!(
                "`{context}`: documented but not accepted by the loader: {extra:?}"
            ));
        }
    }
    for (context, keys) in &documented {
        if !accepted.contains_key(context) && !keys.is_empty() {
            problems.push(format!(
                "`{context}`: the doc has a key table for it, but this test does not check it \
                 (add a probe, or take the backticks out of a heading that is not a table's)"
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "docs/scene-format.md and the loader disagree:\n  {}",
        problems.join("\n  ")
    );
}

/// The `toml` blocks of the doc's "Worked examples" section.
fn worked_examples() -> Vec<String> {
    toml_blocks(DOC, Some("Worked examples"))
}

#[test]
fn every_worked_example_loads() {
    let blocks = worked_examples();
    assert!(
        blocks.len() >= 6,
        "the worked examples have {} toml blocks, fewer than expected",
        blocks.len()
    );
    for (i, text) in blocks.iter().enumerate() {
        if let Err(e) = Scene::from_text(text, Path::new("example.toml")) {
            panic!("worked example {i} does not load: {e}\n{text}");
        }
    }
}

#[test]
fn the_readme_points_at_the_reference() {
    let readme = include_str!("../README.md");
    assert!(readme.contains("docs/scene-format.md"));
}

/// The value of every constant the doc names in a parenthesis after a limit (`1 to 16384
/// (`MAX_RESOLUTION`)`), from the code.
fn constants() -> BTreeMap<&'static str, Vec<f64>> {
    use inbetween::geometry::julia::{
        MAX_JULIA_ITERATIONS, MAX_JULIA_THRESHOLD, MIN_JULIA_THRESHOLD,
    };
    use inbetween::geometry::shapes::{MAX_SIZE, MIN_SIZE};
    use inbetween::golden::manifest::MAX_GOLDEN_SIZE;
    use inbetween::output::image::MAX_EXPOSURE;
    use inbetween::render::frame::{
        MAX_AO_DISTANCE, MAX_AO_SAMPLES, MAX_DEPTH, MAX_RESOLUTION, MAX_SAMPLES,
    };
    use inbetween::scene::caption::{MAX_CAPTION_CHARS, MAX_CAPTION_SIZE};
    use inbetween::scene::value::{MAX_KEY_TIME, MIN_KEY_SPACING, Variables};
    use inbetween::scene::{MAX_FPS, MAX_FRAME, MAX_FRAMES, MAX_OBJECTS, MAX_SCENE_BYTES};
    BTreeMap::from([
        ("MAX_RESOLUTION", vec![MAX_RESOLUTION as f64]),
        ("MAX_FPS", vec![MAX_FPS]),
        ("MAX_FRAME", vec![MAX_FRAME as f64]),
        ("MAX_FRAMES", vec![MAX_FRAMES as f64]),
        ("MAX_SAMPLES", vec![MAX_SAMPLES as f64]),
        ("MAX_DEPTH", vec![MAX_DEPTH as f64]),
        ("MAX_EXPOSURE", vec![MAX_EXPOSURE as f64]),
        ("MAX_AO_SAMPLES", vec![MAX_AO_SAMPLES as f64]),
        ("MAX_AO_DISTANCE", vec![MAX_AO_DISTANCE as f64]),
        ("MAX_SCENE_BYTES", vec![MAX_SCENE_BYTES as f64]),
        ("MAX_OBJECTS", vec![MAX_OBJECTS as f64]),
        ("Variables::MAX_EXTRA", vec![Variables::MAX_EXTRA as f64]),
        ("MIN_SIZE", vec![MIN_SIZE as f64]),
        ("MAX_SIZE", vec![MAX_SIZE as f64]),
        ("MAX_JULIA_ITERATIONS", vec![MAX_JULIA_ITERATIONS as f64]),
        ("MIN_JULIA_THRESHOLD", vec![MIN_JULIA_THRESHOLD as f64]),
        ("MAX_JULIA_THRESHOLD", vec![MAX_JULIA_THRESHOLD as f64]),
        ("MAX_CAPTION_SIZE", vec![MAX_CAPTION_SIZE]),
        ("MAX_CAPTION_CHARS", vec![MAX_CAPTION_CHARS as f64]),
        ("MAX_KEY_TIME", vec![MAX_KEY_TIME]),
        ("MAX_STEP", vec![inbetween::sim::world::MAX_STEP]),
        ("MAX_JOINTS", vec![inbetween::sim::ik::MAX_JOINTS as f64]),
        (
            "MAX_BVH_BYTES",
            vec![inbetween::import::bvh::MAX_BVH_BYTES as f64],
        ),
        (
            "MAX_GLTF_BYTES",
            vec![inbetween::geometry::gltf::MAX_GLTF_BYTES as f64],
        ),
        (
            "MAX_BVH_JOINTS",
            vec![inbetween::import::bvh::MAX_BVH_JOINTS as f64],
        ),
        (
            "MAX_ITERATIONS",
            vec![inbetween::sim::ik::MAX_ITERATIONS as f64],
        ),
        (
            "ALLOWED_LINEAR_ERROR",
            vec![inbetween::sim::rapier::ALLOWED_LINEAR_ERROR],
        ),
        (
            "MAX_SPHERES",
            vec![inbetween::geometry::spheres::MAX_SPHERES as f64],
        ),
        (
            "MAX_PARTICLES",
            vec![inbetween::sim::particles::MAX_PARTICLES as f64],
        ),
        (
            "MAX_CLOTH_PARTICLES",
            vec![inbetween::sim::cloth::MAX_CLOTH_PARTICLES as f64],
        ),
        (
            "MAX_CLOTH_SAMPLES",
            vec![inbetween::sim::cloth::MAX_CLOTH_SAMPLES as f64],
        ),
        (
            "MAX_PARTICLE_SAMPLES",
            vec![inbetween::sim::particles::MAX_PARTICLE_SAMPLES as f64],
        ),
        ("MIN_KEY_SPACING", vec![MIN_KEY_SPACING]),
        (
            "MAX_GOLDEN_SIZE",
            MAX_GOLDEN_SIZE.iter().map(|&s| s as f64).collect(),
        ),
    ])
}

/// The numbers written in `text`, in order: `16384`, `1,000,000`, `1e-5`, `±64` (as 64),
/// `320x180` (as 320 and 180), `8 MiB` (as 8 × 2^20).
fn numbers(text: &str) -> Vec<f64> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        if !chars[i].is_ascii_digit() {
            i += 1;
            continue;
        }
        let start = i;
        let digit_at = |j: usize| chars.get(j).is_some_and(char::is_ascii_digit);
        while i < chars.len() {
            let c = chars[i];
            let next_is_digit = digit_at(i + 1);
            let ok = c.is_ascii_digit()
                || ((c == '.' || c == ',') && next_is_digit)
                || ((c == 'e' || c == 'E')
                    && (next_is_digit
                        || (matches!(chars.get(i + 1), Some('-' | '+')) && digit_at(i + 2))))
                || ((c == '-' || c == '+') && matches!(chars[i - 1], 'e' | 'E'));
            if !ok {
                break;
            }
            i += 1;
        }
        let token: String = chars[start..i].iter().filter(|&&c| c != ',').collect();
        let mut value: f64 = token
            .parse()
            .unwrap_or_else(|_| panic!("not a number: {token}"));
        if chars[i..].iter().collect::<String>().starts_with(" MiB") {
            value *= (1u64 << 20) as f64;
        }
        out.push(value);
    }
    out
}

/// Each parenthesis of constant names in the doc (`(`MIN_SIZE`, `MAX_SIZE`)`), with the text
/// before it (code blocks excepted, lines joined).
fn named_limits() -> Vec<(Vec<String>, String)> {
    let is_constant = |name: &str| {
        let last = name.rsplit("::").next().unwrap();
        last.len() > 2
            && last.starts_with(|c: char| c.is_ascii_uppercase())
            && last
                .chars()
                .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
    };
    let mut text = String::new();
    let mut in_fence = false;
    for line in DOC.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
        } else if !in_fence {
            text.push_str(line);
            text.push(' ');
        }
    }
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = text[from..].find("(`") {
        let open = from + k;
        from = open + 2;
        let rest = &text[open + 1..];
        // The list ends at the parenthesis or at a colon after a name (`(`X`: why)`).
        let end = [rest.find(')'), rest.find("`:").map(|i| i + 1)]
            .into_iter()
            .flatten()
            .min()
            .unwrap_or(rest.len());
        let names: Vec<String> = rest[..end]
            .split(',')
            .map(|n| n.trim().trim_matches('`').to_owned())
            .collect();
        if names.iter().all(|n| is_constant(n)) {
            out.push((names, text[..open].to_owned()));
        }
    }
    out
}

#[test]
fn the_limits_in_the_doc_are_the_codes_constants() {
    let constants = constants();
    let limits = named_limits();
    let mut problems = Vec::new();
    let mut seen = BTreeSet::new();
    for (names, before) in &limits {
        let Some(values) = names
            .iter()
            .map(|n| constants.get(n.as_str()).cloned())
            .collect::<Option<Vec<Vec<f64>>>>()
        else {
            problems.push(format!(
                "{names:?}: a constant this test does not know (add it)"
            ));
            continue;
        };
        seen.extend(names.iter().cloned());
        let expected: Vec<f64> = values.concat();
        let written = numbers(before);
        let written = &written[written.len().saturating_sub(expected.len())..];
        let agree = written.len() == expected.len()
            && written
                .iter()
                .zip(&expected)
                .all(|(w, e)| (w - e).abs() <= 1e-6 * e.abs());
        if !agree {
            problems.push(format!(
                "{names:?}: the doc writes {written:?} before it, the code says {expected:?}"
            ));
        }
    }
    for name in constants.keys() {
        if !seen.contains(*name) {
            problems.push(format!("`{name}` is not named in the doc any more"));
        }
    }
    assert!(limits.len() >= 15, "only {} named limits", limits.len());
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn numbers_are_read_as_the_doc_writes_them() {
    assert_eq!(
        numbers("each 1 to 16384, 1,000,000 frames, 1e-5 to 1e6, ±64, 320x180, 8 MiB."),
        [
            1.0,
            16384.0,
            1e6,
            1e-5,
            1e6,
            64.0,
            320.0,
            180.0,
            8.0 * 1048576.0
        ]
    );
}
