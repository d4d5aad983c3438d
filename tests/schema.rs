//! The JSON Schemas of the scene file and of the golden manifest (`inbetween schema`,
//! `docs/*.schema.json`): current, valid draft-07, in step with the reference and the loader.
//!
//! - The shipped files are what the code generates, and what the binary prints.
//! - Every shipped scene, every TOML block of the README and of the reference's worked examples,
//!   and the golden manifest validate (TOML read by the `toml` crate, converted to JSON, checked
//!   by the `jsonschema` crate); wrong scenes fail the schema *and* the loader.
//! - Each documented table's keys (and each list's names) are exactly the schema's there, so
//!   with `tests/scene_format_doc.rs` (the reference's keys are the loader's) the schema's keys
//!   are the loader's.
//! - Where the schema states a default (taken from the code's defaults), the reference's
//!   Default cell says the same.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use inbetween::golden::schema::manifest_schema;
use inbetween::scene::Scene;
use inbetween::scene::reference::{Reference, SCENE_FORMAT};
use inbetween::scene::schema::{scene_schema, to_text};
use serde_json::Value;

mod common;
use common::toml_blocks;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn validator(schema: &Value) -> jsonschema::Validator {
    jsonschema::draft7::new(schema).expect("the schema compiles as draft-07")
}

/// TOML as the JSON an editor's schema sees.
fn toml_to_json(text: &str) -> Value {
    let value: toml::Table = toml::from_str(text).expect("valid TOML");
    serde_json::to_value(value).expect("TOML converts to JSON")
}

/// The schema's errors on `text`, as lines.
fn errors(v: &jsonschema::Validator, text: &str) -> Vec<String> {
    let json = toml_to_json(text);
    v.iter_errors(&json)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect()
}

#[test]
fn the_shipped_schemas_are_current() {
    for (file, schema) in [
        ("docs/inbetween.schema.json", scene_schema().unwrap()),
        (
            "docs/golden-manifest.schema.json",
            manifest_schema().unwrap(),
        ),
    ] {
        let shipped = std::fs::read_to_string(root().join(file)).unwrap();
        assert!(
            shipped == to_text(&schema),
            "{file} is stale: regenerate it with `inbetween schema{} > {file}`",
            if file.contains("manifest") {
                " --manifest"
            } else {
                ""
            }
        );
    }
}

#[test]
fn the_binary_prints_the_shipped_schemas() {
    for (args, file) in [
        (&["schema"][..], "docs/inbetween.schema.json"),
        (
            &["schema", "--manifest"][..],
            "docs/golden-manifest.schema.json",
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_inbetween"))
            .args(args)
            .output()
            .unwrap();
        assert!(out.status.success(), "{args:?}: {out:?}");
        let shipped = std::fs::read(root().join(file)).unwrap();
        assert!(
            out.stdout == shipped,
            "`inbetween {args:?}` differs from {file}"
        );
    }
}

#[test]
fn the_schemas_are_valid_draft_07() {
    for schema in [scene_schema().unwrap(), manifest_schema().unwrap()] {
        assert_eq!(schema["$schema"], "http://json-schema.org/draft-07/schema#");
        let problems: Vec<String> = jsonschema::draft7::meta::validate(&schema)
            .err()
            .into_iter()
            .map(|e| e.to_string())
            .collect();
        assert!(problems.is_empty(), "{problems:?}");
        validator(&schema);
    }
}

/// Every `*.toml` scene file the repository ships.
fn shipped_scenes() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for dir in ["scenes", "benches/scenes"] {
        for entry in std::fs::read_dir(root().join(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn every_shipped_scene_and_every_documented_scene_validates() {
    let v = validator(&scene_schema().unwrap());
    let mut checked = 0;
    let mut problems = Vec::new();
    let mut check = |name: String, text: &str| {
        checked += 1;
        let e = errors(&v, text);
        if !e.is_empty() {
            problems.push(format!("{name}:\n    {}", e.join("\n    ")));
        }
    };
    let scenes = shipped_scenes();
    assert!(scenes.len() >= 12, "only {} shipped scenes", scenes.len());
    for path in &scenes {
        check(
            path.display().to_string(),
            &std::fs::read_to_string(path).unwrap(),
        );
    }
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    // The README's scenes (its other TOML blocks are the editor set-up).
    let readme_blocks: Vec<String> = toml_blocks(&readme, None)
        .into_iter()
        .filter(|b| b.contains("[camera]"))
        .collect();
    assert!(readme_blocks.len() >= 2, "the README's scene blocks");
    for (i, block) in readme_blocks.iter().enumerate() {
        check(format!("README.md toml block {i}"), block);
    }
    let examples = toml_blocks(SCENE_FORMAT, Some("Worked examples"));
    assert!(examples.len() >= 6, "the reference's worked examples");
    for (i, block) in examples.iter().enumerate() {
        check(format!("docs/scene-format.md worked example {i}"), block);
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(checked >= 20);
}

#[test]
fn the_golden_manifest_validates() {
    let v = validator(&manifest_schema().unwrap());
    let text = std::fs::read_to_string(root().join("golden/manifest.toml")).unwrap();
    let e = errors(&v, &text);
    assert!(e.is_empty(), "{e:?}");
    for wrong in [
        "[[test]]\nname = \"a\"\nscene = \"s.toml\"\nframes = \"0\"\nsamples = 0\n",
        "[[test]]\nname = \"a b\"\nscene = \"s.toml\"\nframes = \"0\"\n",
        "[[test]]\nname = \"a\"\nscene = \"s.toml\"\nframes = \"0\"\nresolution = [640, 360]\n",
        "[defaults]\nfial = 0.1\n[[test]]\nname = \"a\"\nscene = \"s.toml\"\nframes = \"0\"\n",
        "[defaults]\nfail = 0.1\n",
    ] {
        assert!(
            !errors(&v, wrong).is_empty(),
            "the manifest schema accepts:\n{wrong}"
        );
    }
}

/// A complete scene around `rest`.
fn scene(rest: &str) -> String {
    format!("[camera]\nposition = [0, 1, 5]\nlook_at = [0, 0, 0]\n{rest}\n")
}

#[test]
fn wrong_scenes_fail_the_schema_as_they_fail_the_loader() {
    let v = validator(&scene_schema().unwrap());
    let object = |rest: &str| scene(&format!("[[objects]]\nname = \"a\"\n{rest}"));
    let wrong = [
        (
            "an unknown top-level key",
            format!("zzz = 1\n{}", scene("")),
        ),
        (
            "a misspelt [render] key",
            format!("[render]\nsampels = 4\n{}", scene("")),
        ),
        ("samples 0", format!("[render]\nsamples = 0\n{}", scene(""))),
        (
            "a resolution too big",
            format!("[render]\nresolution = [20000, 10]\n{}", scene("")),
        ),
        ("no camera", "[render]\nsamples = 4\n".to_owned()),
        ("a misspelt object key", object("tranlsate = [0, 1, 0]")),
        (
            "a misspelt shape kind",
            object("shape = { spheer = { radius = 1 } }"),
        ),
        (
            "two shape kinds",
            object("shape = { sphere = { radius = 1 }, box = { half_size = [1, 1, 1] } }"),
        ),
        (
            "a shape without its size",
            object("shape = { sphere = {} }"),
        ),
        (
            "a misspelt vector mode",
            object(
                "translate = { interpolate = \"lienar\", keys = [ { t = 0, value = [0, 0, 0] } ] }",
            ),
        ),
        (
            "a misspelt rotation mode",
            object(
                "rotate = { interpolate = \"slerpp\", keys = [ { t = 0, quat_wxyz = [1, 0, 0, 0] } ] }",
            ),
        ),
        (
            "a misspelt easing",
            object(
                "translate = { interpolate = \"linear\", easing = \"inout\", keys = [ { t = 0, value = [0, 0, 0] } ] }",
            ),
        ),
        (
            "a misspelt extrapolation",
            object(
                "translate = { interpolate = \"linear\", extrapolate = \"loop\", keys = [ { t = 0, value = [0, 0, 0] } ] }",
            ),
        ),
        (
            "an Euler order that is none",
            object("rotate = { euler_deg = [0, 0, 0], order = \"XXY\" }"),
        ),
        (
            "a rotation of two forms",
            object("rotate = { euler_deg = [0, 0, 0], quat_wxyz = [1, 0, 0, 0] }"),
        ),
        (
            "an aim of two targets",
            object("rotate = { look_at = [0, 0, 0], look_at_object = \"b\" }"),
        ),
        (
            "along_path = false",
            object("rotate = { along_path = false }"),
        ),
        (
            "a track with no keys",
            object("translate = { interpolate = \"linear\", keys = [] }"),
        ),
        ("a vector of two components", object("translate = [0, 1]")),
        (
            "a misspelt light kind",
            scene("[[lights]]\nkind = \"pointt\"\nposition = [0, 1, 0]\nintensity = [1, 1, 1]"),
        ),
        (
            "a point light without intensity",
            scene("[[lights]]\nkind = \"point\"\nposition = [0, 1, 0]"),
        ),
        (
            "a directional light with a position",
            scene(
                "[[lights]]\nkind = \"directional\"\ndirection = [0, -1, 0]\nirradiance = [1, 1, 1]\nposition = [0, 1, 0]",
            ),
        ),
        (
            "a stripe axis that is none",
            scene("[materials.m]\npattern = { stripes = { axis = \"w\" } }"),
        ),
        (
            "width on a checker",
            scene("[materials.m]\npattern = { checker = { width = 0.1 } }"),
        ),
        (
            "a misspelt anchor",
            scene("[[captions]]\ntext = \"x\"\nat = [0.5, 0.5]\nanchor = \"centre\""),
        ),
        (
            "a variable named t",
            format!("[variables]\nt = 1\n{}", scene("")),
        ),
        (
            "a variable named sin",
            format!("[variables]\nsin = 1\n{}", scene("")),
        ),
        (
            "a variable that is no identifier",
            format!("[variables]\n1a = 1\n{}", scene("")),
        ),
        (
            "julia iterations 0",
            object("shape = { julia = { c_wxyz = [0, 0, 0, 0], iterations = 0 } }"),
        ),
        (
            "julia c of three components",
            object("shape = { julia = { c_wxyz = [0, 0, 0] } }"),
        ),
    ];
    let mut problems = Vec::new();
    for (what, text) in &wrong {
        if errors(&v, text).is_empty() {
            problems.push(format!("the schema accepts {what}:\n{text}"));
        }
        if Scene::from_text(text, Path::new("wrong.toml")).is_ok() {
            problems.push(format!("the loader accepts {what}:\n{text}"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The keys a schema node documents: its `properties`, and those of the forms it is one of
/// (`anyOf`, `oneOf`, `allOf`), following `$ref`s into `definitions`; for a list of names, its
/// `enum`.
fn keys(root: &Value, node: &Value) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    if let Some(r) = node.get("$ref").and_then(Value::as_str) {
        let name = r
            .strip_prefix("#/definitions/")
            .expect("a local definition");
        return keys(root, &root["definitions"][name]);
    }
    if let Some(names) = node.get("enum").and_then(Value::as_array) {
        out.extend(names.iter().filter_map(|n| n.as_str().map(str::to_owned)));
    }
    if let Some(props) = node.get("properties").and_then(Value::as_object) {
        out.extend(props.keys().cloned());
    }
    for combinator in ["anyOf", "oneOf", "allOf"] {
        for form in node
            .get(combinator)
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            // The light kinds' conditions (`{ "properties": { "kind": ... } }`) restate keys.
            if form.get("additionalProperties").is_some() || form.get("$ref").is_some() {
                out.extend(keys(root, form));
            }
        }
    }
    out
}

/// The node at a JSON pointer.
fn at<'a>(schema: &'a Value, pointer: &str) -> &'a Value {
    schema
        .pointer(pointer)
        .unwrap_or_else(|| panic!("the schema has no {pointer}"))
}

/// Which schema nodes document which context of the reference. Contexts listed with no nodes
/// are not part of the schema (the formula language's functions and constants are strings).
fn scene_contexts() -> Vec<(&'static str, Vec<String>)> {
    let shape = |kind: &'static str| -> &'static str {
        match kind {
            "sphere" => "/definitions/shape/properties/sphere",
            "box" => "/definitions/shape/properties/box",
            "plane" => "/definitions/shape/properties/plane",
            "disk" => "/definitions/shape/properties/disk",
            "cylinder" => "/definitions/shape/properties/cylinder",
            "cone" => "/definitions/shape/properties/cone",
            "torus" => "/definitions/shape/properties/torus",
            "mesh" => "/definitions/shape/properties/mesh",
            "spheres" => "/definitions/shape/properties/spheres",
            "particles" => "/definitions/shape/properties/particles",
            "cloth" => "/definitions/shape/properties/cloth",
            "rope" => "/definitions/shape/properties/rope",
            _ => "/definitions/shape/properties/julia",
        }
    };
    let tracks = ["scalarTrack", "vectorTrack3", "vectorTrack4"];
    let track_nodes = |suffix: &str| -> Vec<String> {
        tracks
            .iter()
            .map(|t| format!("/definitions/{t}{suffix}"))
            .collect()
    };
    let contexts: Vec<(&'static str, Vec<&'static str>)> = vec![
        ("(scene)", vec![""]),
        ("[render]", vec!["/definitions/render"]),
        (
            "ambient_occlusion",
            vec!["/definitions/render/properties/ambient_occlusion"],
        ),
        ("[camera]", vec!["/definitions/camera"]),
        ("orbit", vec!["/definitions/camera/properties/orbit"]),
        ("[[lights]]", vec!["/definitions/light"]),
        ("light kinds", vec!["/definitions/light/properties/kind"]),
        ("[materials.NAME]", vec!["/definitions/material"]),
        ("pattern", vec!["/definitions/material/properties/pattern"]),
        (
            "pattern parameters",
            vec![
                "/definitions/material/properties/pattern/properties/checker",
                "/definitions/material/properties/pattern/properties/stripes",
                "/definitions/material/properties/pattern/properties/grid",
            ],
        ),
        ("[[objects]]", vec!["/definitions/object"]),
        ("shape", vec!["/definitions/shape"]),
        ("shape.sphere", vec![shape("sphere")]),
        ("shape.box", vec![shape("box")]),
        ("shape.plane", vec![shape("plane")]),
        ("shape.disk", vec![shape("disk")]),
        ("shape.cylinder", vec![shape("cylinder")]),
        ("shape.cone", vec![shape("cone")]),
        ("shape.torus", vec![shape("torus")]),
        ("shape.mesh", vec![shape("mesh")]),
        ("shape.julia", vec![shape("julia")]),
        (
            "slice",
            vec!["/definitions/shape/properties/julia/properties/slice"],
        ),
        ("[[captions]]", vec!["/definitions/caption"]),
        ("[simulation]", vec!["/properties/simulation"]),
        (
            "[objects.body]",
            vec!["/definitions/object/properties/body"],
        ),
        (
            "integrator",
            vec!["/definitions/object/properties/body/properties/integrator"],
        ),
        ("shape.spheres", vec![shape("spheres")]),
        ("shape.particles", vec![shape("particles")]),
        ("shape.cloth", vec![shape("cloth")]),
        ("shape.rope", vec![shape("rope")]),
        (
            "[objects.cloth]",
            vec!["/definitions/object/properties/cloth"],
        ),
        (
            "cloth integrator",
            vec!["/definitions/object/properties/cloth/properties/integrator"],
        ),
        (
            "[objects.emitter]",
            vec!["/definitions/object/properties/emitter"],
        ),
        (
            "emitter shape",
            vec!["/definitions/object/properties/emitter/properties/shape"],
        ),
        (
            "emitter shape.disc",
            vec!["/definitions/object/properties/emitter/properties/shape/properties/disc"],
        ),
        (
            "emitter shape.box",
            vec!["/definitions/object/properties/emitter/properties/shape/properties/box"],
        ),
        ("anchor", vec!["/definitions/caption/properties/anchor"]),
        ("[[ik]]", vec!["/properties/ik/items"]),
        ("[[imports]]", vec!["/properties/imports/items"]),
        (
            "[ik.joints.NAME]",
            vec!["/properties/ik/items/properties/joints/additionalProperties"],
        ),
        ("ik solver", vec!["/properties/ik/items/properties/solver"]),
        ("rotation", vec!["/definitions/rotation"]),
        ("rotation key", vec!["/definitions/rotationKey"]),
        (
            "rotation interpolate",
            vec!["/definitions/rotation/anyOf/4/properties/interpolate"],
        ),
        ("functions", vec![]),
        ("constants", vec![]),
    ];
    let mut out: Vec<(&'static str, Vec<String>)> = contexts
        .into_iter()
        .map(|(c, nodes)| (c, nodes.into_iter().map(str::to_owned).collect()))
        .collect();
    out.extend([
        ("track", track_nodes("")),
        ("track key", track_nodes("/properties/keys/items")),
        ("vector interpolate", track_nodes("/properties/interpolate")),
        ("easing", track_nodes("/properties/easing")),
        ("extrapolate", track_nodes("/properties/extrapolate")),
    ]);
    out
}

fn manifest_contexts() -> Vec<(&'static str, Vec<String>)> {
    vec![
        ("(manifest)", vec![String::new()]),
        ("[defaults]", vec!["/properties/defaults".to_owned()]),
        ("[[test]]", vec!["/properties/test/items".to_owned()]),
    ]
}

#[test]
fn the_schemas_document_exactly_the_keys_of_the_reference() {
    let reference = Reference::scene_format().unwrap();
    let scene = scene_schema().unwrap();
    let manifest = manifest_schema().unwrap();
    let mut problems = Vec::new();
    let mut mapped = BTreeSet::new();
    for (schema, contexts) in [(&scene, scene_contexts()), (&manifest, manifest_contexts())] {
        for (context, nodes) in contexts {
            mapped.insert(context);
            let documented: BTreeSet<String> = reference
                .rows(context)
                .iter()
                .map(|r| r.key.clone())
                .collect();
            if documented.is_empty() {
                problems.push(format!("`{context}`: the reference documents no keys"));
            }
            // The union over the nodes: a pattern kind takes only some of the parameters.
            let mut found = BTreeSet::new();
            for pointer in &nodes {
                found.extend(keys(schema, at(schema, pointer)));
            }
            if !nodes.is_empty() && found != documented {
                problems.push(format!(
                    "`{context}` at {nodes:?}: the schema has {found:?}, the reference {documented:?}"
                ));
            }
        }
    }
    for (context, rows) in reference.contexts() {
        if !rows.is_empty() && !mapped.contains(context) {
            problems.push(format!(
                "`{context}`: a table of the reference this test does not map to the schema"
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// `Default` cells the schema does not state as a value (prose, or `inf`, which JSON lacks).
fn toml_literal(cell: &str) -> Option<Value> {
    let inner = cell.strip_prefix('`')?.strip_suffix('`')?;
    let table: toml::Table = toml::from_str(&format!("x = {inner}")).ok()?;
    serde_json::to_value(&table["x"]).ok()
}

/// Numbers compared as numbers (`24` is `24.0`).
fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x.as_f64() == y.as_f64(),
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| same(a, b))
        }
        _ => a == b,
    }
}

#[test]
fn the_schemas_defaults_are_the_references() {
    let reference = Reference::scene_format().unwrap();
    let mut checked = 0;
    let mut problems = Vec::new();
    for (schema, contexts) in [
        (scene_schema().unwrap(), scene_contexts()),
        (manifest_schema().unwrap(), manifest_contexts()),
    ] {
        for (context, nodes) in contexts {
            for pointer in &nodes {
                let node = at(&schema, pointer);
                let Some(props) = node.get("properties").and_then(Value::as_object) else {
                    continue;
                };
                for (key, p) in props {
                    let Some(default) = p.get("default") else {
                        continue;
                    };
                    checked += 1;
                    let cell = reference
                        .row(context, key)
                        .and_then(|r| r.default_cell())
                        .unwrap_or("");
                    match toml_literal(cell) {
                        Some(doc) if same(&doc, default) => {}
                        _ => problems.push(format!(
                            "`{context}` `{key}`: the schema's default is {default}, the reference says {cell:?}"
                        )),
                    }
                }
            }
        }
    }
    assert!(checked >= 10, "only {checked} defaults checked");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_readme_and_the_taplo_config_point_editors_at_the_schemas() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    assert!(readme.contains("#:schema ./inbetween.schema.json"));
    assert!(readme.contains("inbetween completions bash"));
    let config: toml::Table =
        toml::from_str(&std::fs::read_to_string(root().join(".taplo.toml")).unwrap()).unwrap();
    let rules = config["rule"].as_array().unwrap();
    let mut schemas = BTreeSet::new();
    for rule in rules {
        let path = rule["schema"]["path"].as_str().unwrap();
        assert!(root().join(path).is_file(), ".taplo.toml names {path}");
        schemas.insert(path.to_owned());
        for include in rule["include"].as_array().unwrap() {
            let include = include.as_str().unwrap();
            let fixed = include.split('*').next().unwrap();
            assert!(
                root().join(fixed).exists(),
                ".taplo.toml includes {include}, but {fixed} does not exist"
            );
        }
    }
    assert_eq!(
        schemas,
        BTreeSet::from([
            "./docs/golden-manifest.schema.json".to_owned(),
            "./docs/inbetween.schema.json".to_owned()
        ])
    );
}
