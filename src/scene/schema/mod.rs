//! The scene file as a JSON Schema, for editors: Taplo ("Even Better TOML" in VS Code, Helix,
//! Zed and the other Taplo-based editors) validates a scene against it and completes its keys
//! and names (ARCHITECTURE.md: Contracts, the scene file). `inbetween schema` prints it;
//! `docs/inbetween.schema.json` is the shipped copy, which a test keeps current.
//!
//! The schema is built here from the loader's own lists and limits (the mode, easing and
//! extrapolation names of `named_enum!`, the Euler sequences, the light kinds, the shape and
//! pattern kinds, `MAX_RESOLUTION` and the other constants), and every key's description is
//! its row of the users' reference `docs/scene-format.md` ([`super::reference`]): notes, type,
//! unit, default and example, so an editor's hover says what the reference says. Tests prove
//! that the schema's keys are the reference's (which are the loader's), that every shipped
//! scene validates, and that wrong scenes fail.
//!
//! It is written to draft-07 but uses only what Taplo reads (its schemas are draft 4 with
//! extensions): no `const`, no `if`/`then`, no numeric `exclusiveMinimum` ("above 0" limits
//! are left to the loader and stated in the description). A `$ref` is wrapped in `allOf`
//! where it has a description, because draft-07 and Taplo ignore a `$ref`'s siblings.
//! Taplo's `x-taplo` extension documents each name of a list (`docs.enumValues`) and names the
//! keys a completion inserts first (`initKeys`).

mod cloth;

use serde_json::{Map, Value, json};

use super::file::{ENGINES, LIGHT_KINDS, PATTERN_KIND_PARAMS, PATTERN_SPACES, STRIPE_AXES};
use super::load::{
    DEFAULT_GRAVITY, DEFAULT_IK_ITERATIONS, DEFAULT_IK_TOLERANCE, DEFAULT_JULIA_ITERATIONS,
    DEFAULT_JULIA_THRESHOLD, DEFAULT_PARTICLE_FRICTION, DEFAULT_PARTICLE_RESTITUTION, DEFAULT_STEP,
};
use super::reference::{Reference, ReferenceError};
use super::value::Variables;
use super::{DEFAULT_FPS, MAX_FPS, MAX_FRAME};
use crate::geometry::julia::{MAX_JULIA_ITERATIONS, MAX_JULIA_THRESHOLD, MIN_JULIA_THRESHOLD};
use crate::geometry::shapes::{MAX_SIZE, MIN_SIZE};
use crate::interp::euler::EulerSeq;
use crate::interp::expr;
use crate::interp::rotation_curve::RotationMode;
use crate::interp::track::{Easing, Extrapolation};
use crate::interp::vector::VectorMode;
use crate::output::image::MAX_EXPOSURE;
use crate::output::text::Anchor;
use crate::render::frame::{
    MAX_AO_DISTANCE, MAX_AO_SAMPLES, MAX_DEPTH, MAX_RESOLUTION, MAX_SAMPLES, RenderSettings,
};
use crate::render::material::Material;
use crate::scene::caption::{MAX_CAPTION_CHARS, MAX_CAPTION_SIZE};
use crate::sim::ik::{IkSolver, MAX_ITERATIONS as IK_MAX_ITERATIONS};
use crate::sim::particles::MAX_PARTICLES;
use crate::sim::rigid::Integrator;
use crate::sim::world::MAX_STEP;

/// The JSON Schema dialect of the schemas: draft-07.
pub const DRAFT: &str = "http://json-schema.org/draft-07/schema#";

/// Builds schema pieces whose descriptions come from the reference's rows.
#[derive(Debug, Clone, Copy)]
pub struct SchemaBuilder<'r> {
    reference: &'r Reference,
}

impl<'r> SchemaBuilder<'r> {
    pub fn new(reference: &'r Reference) -> Self {
        Self { reference }
    }

    /// A TOML table documented by `context`: an object with exactly these keys (unknown keys
    /// are refused, as the loader refuses them), each described by its row, `required` ones
    /// first in an editor's completion.
    pub fn table(&self, context: &str, properties: Vec<(&str, Value)>, required: &[&str]) -> Value {
        let mut props = Map::new();
        for (key, schema) in properties {
            props.insert(key.to_owned(), self.describe(context, key, schema));
        }
        let mut table = json!({
            "type": "object",
            "properties": props,
            "additionalProperties": false,
        });
        if !required.is_empty() {
            table["required"] = json!(required);
            table["x-taplo"] = json!({ "initKeys": required });
        }
        table
    }

    /// `schema` with the description of `key`'s row in `context` (unchanged without a row:
    /// the tests require one for every key).
    pub fn describe(&self, context: &str, key: &str, schema: Value) -> Value {
        match self.reference.row(context, key) {
            Some(row) => described(schema, &row.description()),
            None => schema,
        }
    }

    /// A string that is one of `names`; each name documented by its row of `context`, if any.
    pub fn names<S: AsRef<str>>(&self, context: &str, names: &[S]) -> Value {
        let names: Vec<&str> = names.iter().map(AsRef::as_ref).collect();
        let docs: Vec<Value> = names
            .iter()
            .map(|n| {
                self.reference
                    .row(context, n)
                    .map_or(Value::Null, |r| Value::String(r.description()))
            })
            .collect();
        let mut schema = json!({ "type": "string", "enum": names });
        if docs.iter().any(|d| !d.is_null()) {
            schema["x-taplo"] = json!({ "docs": { "enumValues": docs } });
        }
        schema
    }
}

/// `schema` with a description. A `$ref` is wrapped (`allOf`), since its siblings are ignored.
pub fn described(schema: Value, description: &str) -> Value {
    if schema.get("$ref").is_some() {
        json!({ "description": description, "allOf": [schema] })
    } else {
        let mut schema = schema;
        schema["description"] = Value::String(description.to_owned());
        schema
    }
}

/// `schema` with a default value. A `$ref` is wrapped (`allOf`), since its siblings are ignored.
pub fn defaulted(schema: Value, default: Value) -> Value {
    if schema.get("$ref").is_some() {
        json!({ "default": default, "allOf": [schema] })
    } else {
        let mut schema = schema;
        schema["default"] = default;
        schema
    }
}

/// `f32` as the shortest decimal that reads back as it (`0.8`, not `0.800000011920929`).
pub fn decimal(x: f32) -> Value {
    let shortest: f64 = x
        .to_string()
        .parse()
        .expect("a finite f32 prints as a number");
    json!(shortest)
}

/// A `Vec3` of `f32`s as three shortest decimals.
fn decimals(v: glam::Vec3) -> Value {
    Value::Array(v.to_array().into_iter().map(decimal).collect())
}

/// A reference to `#/definitions/NAME`.
pub fn definition(name: &str) -> Value {
    json!({ "$ref": format!("#/definitions/{name}") })
}

/// Any number (TOML integers and floats).
pub fn number() -> Value {
    json!({ "type": "number" })
}

/// A number within `[min, max]`.
pub fn number_within(min: f64, max: f64) -> Value {
    json!({ "type": "number", "minimum": min, "maximum": max })
}

/// An integer within `[min, max]`.
pub fn integer_within(min: u64, max: u64) -> Value {
    json!({ "type": "integer", "minimum": min, "maximum": max })
}

/// `true` or `false`.
pub fn boolean() -> Value {
    json!({ "type": "boolean" })
}

/// Any string.
pub fn string() -> Value {
    json!({ "type": "string" })
}

/// An array of exactly `n` items of `item`.
pub fn tuple(item: Value, n: usize) -> Value {
    json!({ "type": "array", "items": item, "minItems": n, "maxItems": n })
}

/// An array of `item`s, at least `min_items`.
pub fn array_of(item: Value, min_items: usize) -> Value {
    let mut schema = json!({ "type": "array", "items": item });
    if min_items > 0 {
        schema["minItems"] = json!(min_items);
    }
    schema
}

/// A TOML table of `value`s under names of the user's.
pub fn map_of(value: Value) -> Value {
    json!({ "type": "object", "additionalProperties": value })
}

/// One of `schemas` (`anyOf`: the forms are told apart by their keys, so at most one fits).
pub fn any_of(schemas: Vec<Value>) -> Value {
    json!({ "anyOf": schemas })
}

/// A table of one key among `kinds` (`shape = { sphere = { ... } }`), each kind's value its
/// schema, each described by its row of `context`.
fn one_kind(b: &SchemaBuilder, context: &str, kinds: Vec<(&str, Value)>) -> Value {
    let mut table = b.table(context, kinds, &[]);
    table["minProperties"] = json!(1);
    table["maxProperties"] = json!(1);
    table
}

/// The scene file's schema (draft-07), with descriptions from `reference`.
pub fn scene_schema_from(reference: &Reference) -> Value {
    let b = SchemaBuilder::new(reference);
    let mut definitions = Map::new();
    let mut define = |name: &str, schema: Value| {
        definitions.insert(name.to_owned(), schema);
    };
    define("scalar", animated(number(), "scalarTrack"));
    define("vector3", animated(tuple(number(), 3), "vectorTrack3"));
    define("vector4", animated(tuple(number(), 4), "vectorTrack4"));
    define("scalarTrack", track(&b, number()));
    define("vectorTrack3", track(&b, tuple(number(), 3)));
    define("vectorTrack4", track(&b, tuple(number(), 4)));
    define("rotation", rotation(&b));
    define("rotationKey", rotation_key(&b));
    define("render", render(&b));
    define("camera", camera(&b));
    define("light", light(&b));
    define("material", material(&b));
    define("object", object(&b));
    define("shape", shape(&b));
    define("caption", caption(&b));

    let mut schema = b.table(
        "(scene)",
        vec![
            ("render", definition("render")),
            ("variables", variables()),
            ("camera", definition("camera")),
            ("lights", array_of(definition("light"), 0)),
            ("materials", map_of(definition("material"))),
            ("objects", array_of(definition("object"), 0)),
            ("captions", array_of(definition("caption"), 0)),
            ("simulation", simulation(&b)),
            ("ik", array_of(ik(&b), 0)),
            ("imports", array_of(imports(&b), 0)),
        ],
        &[],
    );
    // A camera, unless an import may bring one (the loader says when none does).
    schema["anyOf"] = json!([{ "required": ["camera"] }, { "required": ["imports"] }]);
    schema["x-taplo"] = json!({ "initKeys": ["camera"] });
    let top = json!({
        "$schema": DRAFT,
        "title": "inbetween scene",
        "description": "A scene file of inbetween, the ray tracer for animation sequences: how \
                        to render, the camera, lights, materials, objects and captions, with \
                        any number that moves written as an animated value. The reference is \
                        docs/scene-format.md.",
    });
    let Value::Object(top) = top else {
        unreachable!("an object literal")
    };
    let Value::Object(body) = &mut schema else {
        unreachable!("a table is an object")
    };
    let mut out = top;
    out.append(body);
    out.insert("definitions".to_owned(), Value::Object(definitions));
    Value::Object(out)
}

/// The scene file's schema with the shipped reference's descriptions: what `inbetween schema`
/// prints and `docs/inbetween.schema.json` holds.
///
/// # Errors
///
/// The shipped reference does not parse (its tests prove it does).
pub fn scene_schema() -> Result<Value, ReferenceError> {
    Ok(scene_schema_from(&Reference::scene_format()?))
}

/// A schema as the shipped files hold it: pretty JSON (two-space indents) and a final newline.
pub fn to_text(schema: &Value) -> String {
    let mut text = serde_json::to_string_pretty(schema).expect("a JSON value always serializes");
    text.push('\n');
    text
}

/// A formula of the time: a string.
fn formula() -> Value {
    json!({
        "type": "string",
        "minLength": 1,
        "maxLength": expr::MAX_FORMULA_LEN,
        "description": "A formula of the time `t` in seconds (and `frame`, and the names of \
                        `[variables]`); trigonometric functions take radians. A vector's \
                        formula is a bracketed list: \"[0, sin(t), 0]\".",
    })
}

/// An animated value: a constant, a formula, or the track definition `track`.
fn animated(constant: Value, track: &str) -> Value {
    any_of(vec![constant, formula(), definition(track)])
}

/// A scalar or vector track whose values are `value`.
fn track(b: &SchemaBuilder, value: Value) -> Value {
    let key = b.table(
        "track key",
        vec![
            ("t", number()),
            ("value", value.clone()),
            ("in_tangent", value.clone()),
            ("out_tangent", value.clone()),
            ("handle_in", value.clone()),
            ("handle_out", value),
        ],
        &["t", "value"],
    );
    b.table(
        "track",
        vec![
            (
                "interpolate",
                b.names("vector interpolate", &VectorMode::NAMES),
            ),
            ("keys", array_of(key, 1)),
            ("easing", b.names("easing", &Easing::NAMES)),
            ("extrapolate", b.names("extrapolate", &Extrapolation::NAMES)),
            ("constant_speed", boolean()),
        ],
        &["interpolate", "keys"],
    )
}

/// The 24 Euler sequence names (scipy's).
fn euler_orders(b: &SchemaBuilder) -> Value {
    let names: Vec<String> = EulerSeq::ALL.iter().map(ToString::to_string).collect();
    b.names("rotation", &names)
}

/// A 3x3 matrix, rows first.
fn matrix() -> Value {
    tuple(tuple(number(), 3), 3)
}

/// A rotation: one of its forms, each a table of its own keys.
fn rotation(b: &SchemaBuilder) -> Value {
    let c = "rotation";
    let mut aim = b.table(
        c,
        vec![
            ("look_at", definition("vector3")),
            ("look_at_object", string()),
            ("along_path", json!({ "type": "boolean", "enum": [true] })),
            ("up", definition("vector3")),
        ],
        &[],
    );
    aim["oneOf"] = json!([
        { "required": ["look_at"] },
        { "required": ["look_at_object"] },
        { "required": ["along_path"] },
    ]);
    any_of(vec![
        b.table(
            c,
            vec![
                ("euler_deg", tuple(number(), 3)),
                ("order", euler_orders(b)),
            ],
            &["euler_deg"],
        ),
        b.table(
            c,
            vec![
                ("axis_deg", tuple(number(), 3)),
                ("angle_deg", definition("scalar")),
            ],
            &["axis_deg", "angle_deg"],
        ),
        b.table(c, vec![("quat_wxyz", tuple(number(), 4))], &["quat_wxyz"]),
        b.table(c, vec![("matrix", matrix())], &["matrix"]),
        b.table(
            c,
            vec![
                (
                    "interpolate",
                    b.names("rotation interpolate", &RotationMode::NAMES),
                ),
                ("keys", array_of(definition("rotationKey"), 1)),
                ("order", euler_orders(b)),
                ("easing", b.names("easing", &Easing::NAMES)),
                ("extrapolate", b.names("extrapolate", &Extrapolation::NAMES)),
                ("constant_speed", boolean()),
            ],
            &["interpolate", "keys"],
        ),
        aim,
    ])
}

/// One key of a rotation track: a time and one orientation form.
fn rotation_key(b: &SchemaBuilder) -> Value {
    let c = "rotation key";
    let form = |rest: Vec<(&str, Value)>, required: &[&str]| {
        let mut props = vec![("t", number())];
        props.extend(rest);
        let mut req = vec!["t"];
        req.extend_from_slice(required);
        b.table(c, props, &req)
    };
    any_of(vec![
        form(
            vec![
                ("euler_deg", tuple(number(), 3)),
                ("order", euler_orders(b)),
            ],
            &["euler_deg"],
        ),
        form(
            vec![("axis_deg", tuple(number(), 3)), ("angle_deg", number())],
            &["axis_deg", "angle_deg"],
        ),
        form(
            vec![
                ("quat_wxyz", tuple(number(), 4)),
                ("in_tangent", tuple(number(), 4)),
                ("out_tangent", tuple(number(), 4)),
            ],
            &["quat_wxyz"],
        ),
        form(vec![("matrix", matrix())], &["matrix"]),
    ])
}

/// `[render]`.
fn render(b: &SchemaBuilder) -> Value {
    let d = RenderSettings::default();
    let ao = b.table(
        "ambient_occlusion",
        vec![
            ("samples", integer_within(1, MAX_AO_SAMPLES.into())),
            ("distance", number_within(0.0, MAX_AO_DISTANCE.into())),
        ],
        &["samples", "distance"],
    );
    b.table(
        "[render]",
        vec![
            (
                "resolution",
                defaulted(
                    tuple(integer_within(1, MAX_RESOLUTION.into()), 2),
                    json!([d.width, d.height]),
                ),
            ),
            (
                "fps",
                defaulted(number_within(0.0, MAX_FPS), json!(DEFAULT_FPS)),
            ),
            ("frames", tuple(integer_within(0, MAX_FRAME), 2)),
            (
                "samples",
                defaulted(integer_within(1, MAX_SAMPLES.into()), json!(d.samples)),
            ),
            (
                "max_depth",
                defaulted(integer_within(0, MAX_DEPTH.into()), json!(d.max_depth)),
            ),
            (
                "seed",
                defaulted(integer_within(0, u64::MAX), json!(d.seed)),
            ),
            ("output", string()),
            ("background", definition("vector3")),
            ("ambient", definition("vector3")),
            (
                "exposure",
                defaulted(
                    number_within(-f64::from(MAX_EXPOSURE), f64::from(MAX_EXPOSURE)),
                    json!(0),
                ),
            ),
            ("ambient_occlusion", ao),
            (
                "transparent_background",
                defaulted(boolean(), json!(d.transparent_background)),
            ),
            ("shutter", defaulted(number_within(0.0, 1.0), json!(0))),
        ],
        &[],
    )
}

/// `[camera]` and its `orbit`.
fn camera(b: &SchemaBuilder) -> Value {
    let orbit = b.table(
        "orbit",
        vec![
            ("center", definition("vector3")),
            ("center_object", string()),
            ("radius", definition("scalar")),
            ("elevation_deg", definition("scalar")),
            ("turns", number()),
            ("start_deg", number()),
        ],
        &["radius"],
    );
    let mut camera = b.table(
        "[camera]",
        vec![
            ("position", definition("vector3")),
            ("orbit", orbit),
            ("look_at", definition("vector3")),
            ("look_at_object", string()),
            ("rotate", definition("rotation")),
            ("up", definition("vector3")),
            ("fov_deg", definition("scalar")),
            ("orthographic_height", definition("scalar")),
            ("aperture", definition("scalar")),
            ("focus_distance", definition("scalar")),
            ("parent", string()),
        ],
        &[],
    );
    camera["anyOf"] = json!([{ "required": ["position"] }, { "required": ["orbit"] }]);
    camera["x-taplo"] = json!({ "initKeys": ["position", "look_at"] });
    camera
}

/// `[[lights]]`: `kind` decides which keys are needed and which refused.
fn light(b: &SchemaBuilder) -> Value {
    let names: Vec<&str> = LIGHT_KINDS.iter().map(|k| k.name).collect();
    let mut light = b.table(
        "[[lights]]",
        vec![
            ("kind", b.names("light kinds", &names)),
            ("position", definition("vector3")),
            ("intensity", definition("vector3")),
            ("direction", definition("vector3")),
            ("irradiance", definition("vector3")),
            ("radius", definition("scalar")),
            ("parent", string()),
        ],
        &["kind"],
    );
    let kinds: Vec<Value> = LIGHT_KINDS
        .iter()
        .map(|k| {
            let refused: Vec<Value> = k
                .refuses
                .iter()
                .map(|key| json!({ "required": [key] }))
                .collect();
            json!({
                "properties": { "kind": { "enum": [k.name] } },
                "required": k.needs,
                "not": { "anyOf": refused },
            })
        })
        .collect();
    light["anyOf"] = Value::Array(kinds);
    light
}

/// `[materials.NAME]` and its pattern.
fn material(b: &SchemaBuilder) -> Value {
    let params = |kind: &str| {
        let mut props = vec![
            ("scale", definition("scalar")),
            ("other", definition("vector3")),
        ];
        for (key, kinds) in PATTERN_KIND_PARAMS {
            if kinds.contains(&kind) {
                let schema = match key {
                    "space" => b.names("pattern parameters", &PATTERN_SPACES),
                    "axis" => b.names("pattern parameters", &STRIPE_AXES),
                    _ => definition("scalar"),
                };
                props.push((key, schema));
            }
        }
        b.table("pattern parameters", props, &[])
    };
    let pattern = one_kind(
        b,
        "pattern",
        vec![
            ("checker", params("checker")),
            ("stripes", params("stripes")),
            ("grid", params("grid")),
        ],
    );
    let d = Material::default();
    let scalar = |x: f32| defaulted(definition("scalar"), decimal(x));
    let vector = |v: glam::Vec3| defaulted(definition("vector3"), decimals(v));
    b.table(
        "[materials.NAME]",
        vec![
            ("albedo", vector(d.albedo)),
            ("pattern", pattern),
            ("specular", scalar(d.specular)),
            ("shininess", scalar(d.shininess)),
            ("mirror", scalar(d.mirror)),
            ("mirror_tint", vector(d.mirror_tint)),
            ("transmission", scalar(d.transmission)),
            ("ior", scalar(d.ior)),
            ("emission", vector(d.emission)),
        ],
        &[],
    )
}

/// `[[objects]]`.
fn object(b: &SchemaBuilder) -> Value {
    b.table(
        "[[objects]]",
        vec![
            ("name", json!({ "type": "string", "minLength": 1 })),
            ("shape", definition("shape")),
            ("material", string()),
            ("parent", string()),
            ("translate", definition("vector3")),
            ("rotate", definition("rotation")),
            ("scale", any_of(vec![number(), definition("vector3")])),
            ("visible", boolean()),
            ("body", body(b)),
            ("collider", boolean()),
            ("emitter", emitter(b)),
            ("cloth", cloth::table(b)),
        ],
        &["name"],
    )
}

/// `[simulation]`.
fn simulation(b: &SchemaBuilder) -> Value {
    b.table(
        "[simulation]",
        vec![
            (
                "step",
                defaulted(number_within(0.0, MAX_STEP), json!(DEFAULT_STEP)),
            ),
            (
                "gravity",
                defaulted(tuple(number(), 3), json!(DEFAULT_GRAVITY)),
            ),
            (
                "engine",
                defaulted(b.names("[simulation]", &ENGINES), json!(ENGINES[0])),
            ),
        ],
        &[],
    )
}

/// `[[ik]]` and its `[ik.joints.NAME]` hinges.
fn ik(b: &SchemaBuilder) -> Value {
    let joint = b.table(
        "[ik.joints.NAME]",
        vec![
            ("axis", tuple(number(), 3)),
            ("limits_deg", tuple(number_within(-360.0, 360.0), 2)),
        ],
        &["axis"],
    );
    b.table(
        "[[ik]]",
        vec![
            ("chain", array_of(string(), 0)),
            ("end", string()),
            ("target", definition("vector3")),
            ("target_object", string()),
            (
                "solver",
                defaulted(
                    b.names("ik solver", &IkSolver::NAMES),
                    json!(IkSolver::default().name()),
                ),
            ),
            (
                "iterations",
                defaulted(
                    integer_within(1, IK_MAX_ITERATIONS as u64),
                    json!(DEFAULT_IK_ITERATIONS),
                ),
            ),
            (
                "tolerance",
                defaulted(
                    json!({ "type": "number", "minimum": 0 }),
                    json!(DEFAULT_IK_TOLERANCE),
                ),
            ),
            ("joints", map_of(joint)),
        ],
        &["chain", "end"],
    )
}

/// `[[imports]]`.
fn imports(b: &SchemaBuilder) -> Value {
    b.table(
        "[[imports]]",
        vec![
            ("path", string()),
            ("name", string()),
            (
                "interpolate",
                defaulted(
                    b.names("rotation interpolate", &RotationMode::NAMES),
                    json!(crate::scene::import::DEFAULT_INTERPOLATE.name()),
                ),
            ),
            ("scale", defaulted(number(), json!(1))),
            ("start", defaulted(number(), json!(0))),
            ("speed", defaulted(number(), json!(1))),
            ("skeleton", defaulted(boolean(), json!(false))),
            (
                "material",
                defaulted(string(), json!(crate::scene::import::STICK_FIGURE)),
            ),
            ("parent", string()),
            (
                "animation",
                json!({ "anyOf": [{ "type": "string" }, { "type": "integer", "minimum": 0 }] }),
            ),
            ("lights", defaulted(boolean(), json!(true))),
            ("camera", defaulted(boolean(), json!(true))),
        ],
        &["path", "name"],
    )
}

/// `[objects.body]`.
fn body(b: &SchemaBuilder) -> Value {
    let non_negative = || json!({ "type": "number", "minimum": 0 });
    let mut body = b.table(
        "[objects.body]",
        vec![
            ("mass", number()),
            ("density", number()),
            ("inertia", tuple(number(), 3)),
            ("velocity", tuple(number(), 3)),
            ("angular_velocity_deg", tuple(number(), 3)),
            (
                "integrator",
                defaulted(
                    b.names("integrator", &Integrator::NAMES),
                    json!(Integrator::default().name()),
                ),
            ),
            ("restitution", number_within(0.0, 1.0)),
            ("friction", non_negative()),
            ("linear_drag", non_negative()),
            ("quadratic_drag", non_negative()),
            ("force", definition("vector3")),
            ("torque", definition("vector3")),
        ],
        &[],
    );
    body["oneOf"] = json!([{ "required": ["mass"] }, { "required": ["density"] }]);
    body["x-taplo"] = json!({ "initKeys": ["mass"] });
    body
}

/// `[objects.emitter]`.
fn emitter(b: &SchemaBuilder) -> Value {
    let non_negative = || json!({ "type": "number", "minimum": 0 });
    let region = one_kind(
        b,
        "emitter shape",
        vec![
            (
                "point",
                json!({ "type": "object", "additionalProperties": false, "maxProperties": 0 }),
            ),
            (
                "disc",
                b.table(
                    "emitter shape.disc",
                    vec![("radius", non_negative())],
                    &["radius"],
                ),
            ),
            (
                "box",
                b.table(
                    "emitter shape.box",
                    vec![("half_size", tuple(non_negative(), 3))],
                    &["half_size"],
                ),
            ),
        ],
    );
    b.table(
        "[objects.emitter]",
        vec![
            ("rate", number()),
            ("burst", boolean()),
            ("lifetime", number()),
            ("shape", defaulted(region, json!({ "point": {} }))),
            (
                "direction",
                defaulted(tuple(number(), 3), json!([0.0, 1.0, 0.0])),
            ),
            (
                "spread_deg",
                defaulted(number_within(0.0, 180.0), json!(0.0)),
            ),
            (
                "speed",
                defaulted(tuple(non_negative(), 2), json!([1.0, 1.0])),
            ),
            ("drag", defaulted(non_negative(), json!(0.0))),
            (
                "restitution",
                defaulted(number_within(0.0, 1.0), json!(DEFAULT_PARTICLE_RESTITUTION)),
            ),
            (
                "friction",
                defaulted(non_negative(), json!(DEFAULT_PARTICLE_FRICTION)),
            ),
        ],
        &[],
    )
}

/// `shape = { KIND = { ... } }`.
fn shape(b: &SchemaBuilder) -> Value {
    let size = || number_within(f64::from(MIN_SIZE), f64::from(MAX_SIZE));
    let kind = |name: &str, props: Vec<(&str, Value)>, required: &[&str]| {
        b.table(&format!("shape.{name}"), props, required)
    };
    let slice = b.table(
        "slice",
        vec![
            ("w0", definition("scalar")),
            ("left", definition("rotation")),
            ("right", definition("rotation")),
        ],
        &[],
    );
    one_kind(
        b,
        "shape",
        vec![
            (
                "sphere",
                kind("sphere", vec![("radius", size())], &["radius"]),
            ),
            (
                "box",
                kind("box", vec![("half_size", tuple(size(), 3))], &["half_size"]),
            ),
            (
                "plane",
                kind(
                    "plane",
                    vec![("normal", tuple(number(), 3)), ("offset", number())],
                    &[],
                ),
            ),
            ("disk", kind("disk", vec![("radius", size())], &["radius"])),
            (
                "cylinder",
                kind(
                    "cylinder",
                    vec![("radius", size()), ("half_height", size())],
                    &["radius", "half_height"],
                ),
            ),
            (
                "cone",
                kind(
                    "cone",
                    vec![("radius", size()), ("height", size())],
                    &["radius", "height"],
                ),
            ),
            (
                "torus",
                kind(
                    "torus",
                    vec![("major_radius", size()), ("minor_radius", size())],
                    &["major_radius", "minor_radius"],
                ),
            ),
            (
                "mesh",
                kind(
                    "mesh",
                    vec![
                        ("path", json!({ "type": "string", "minLength": 1 })),
                        ("smooth", boolean()),
                        ("gltf_mesh", json!({ "type": "integer", "minimum": 0 })),
                        ("gltf_primitive", json!({ "type": "integer", "minimum": 0 })),
                    ],
                    &["path"],
                ),
            ),
            (
                "julia",
                kind(
                    "julia",
                    vec![
                        ("c_wxyz", definition("vector4")),
                        (
                            "iterations",
                            defaulted(
                                integer_within(1, MAX_JULIA_ITERATIONS.into()),
                                json!(DEFAULT_JULIA_ITERATIONS),
                            ),
                        ),
                        (
                            "threshold",
                            defaulted(
                                number_within(
                                    f64::from(MIN_JULIA_THRESHOLD),
                                    f64::from(MAX_JULIA_THRESHOLD),
                                ),
                                json!(DEFAULT_JULIA_THRESHOLD),
                            ),
                        ),
                        ("slice", slice),
                    ],
                    &["c_wxyz"],
                ),
            ),
            (
                "spheres",
                kind(
                    "spheres",
                    vec![
                        ("path", json!({ "type": "string", "minLength": 1 })),
                        ("radius", size()),
                    ],
                    &["path"],
                ),
            ),
            (
                "particles",
                kind(
                    "particles",
                    vec![
                        ("count", integer_within(1, MAX_PARTICLES.into())),
                        ("radius", size()),
                        (
                            "seed",
                            defaulted(integer_within(0, i64::MAX as u64), json!(0)),
                        ),
                    ],
                    &["count", "radius"],
                ),
            ),
        ]
        .into_iter()
        .chain(cloth::shapes(b))
        .collect(),
    )
}

/// `[[captions]]`.
fn caption(b: &SchemaBuilder) -> Value {
    b.table(
        "[[captions]]",
        vec![
            (
                "text",
                json!({ "type": "string", "maxLength": MAX_CAPTION_CHARS }),
            ),
            ("object", string()),
            ("offset", definition("vector3")),
            ("at", tuple(number(), 2)),
            ("anchor", b.names("anchor", &Anchor::NAMES)),
            ("size", number_within(0.0, MAX_CAPTION_SIZE)),
            ("color", tuple(number_within(0.0, 1.0), 3)),
            ("outline", boolean()),
            ("frames", tuple(integer_within(0, MAX_FRAME), 2)),
        ],
        &["text"],
    )
}

/// `[variables]`: animated scalars under identifiers that are not built in.
fn variables() -> Value {
    let mut reserved: Vec<&str> = vec![Variables::TIME, Variables::FRAME];
    reserved.extend_from_slice(expr::UNARY_FUNCTIONS);
    reserved.extend_from_slice(expr::BINARY_FUNCTIONS);
    reserved.extend_from_slice(expr::CONSTANTS);
    let mut schema = map_of(definition("scalar"));
    schema["maxProperties"] = json!(Variables::MAX_EXTRA);
    schema["propertyNames"] = json!({
        "pattern": "^[A-Za-z_][A-Za-z0-9_]*$",
        "not": { "enum": reserved },
    });
    schema
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every `properties` entry anywhere in `schema`, with its JSON pointer.
    fn properties(schema: &Value, at: &str, out: &mut Vec<(String, Value)>) {
        match schema {
            Value::Object(map) => {
                for (k, v) in map {
                    if k == "properties"
                        && let Value::Object(props) = v
                    {
                        for (name, p) in props {
                            out.push((format!("{at}/properties/{name}"), p.clone()));
                        }
                    }
                    properties(v, &format!("{at}/{k}"), out);
                }
            }
            Value::Array(items) => {
                for (i, v) in items.iter().enumerate() {
                    properties(v, &format!("{at}/{i}"), out);
                }
            }
            _ => {}
        }
    }

    #[test]
    fn every_key_of_the_schema_has_a_description_from_the_reference() {
        let schema = scene_schema().unwrap();
        let mut props = Vec::new();
        properties(&schema, "", &mut props);
        assert!(props.len() > 100, "only {} properties", props.len());
        let undescribed: Vec<&String> = props
            .iter()
            .filter(|(_, p)| !p.get("description").is_some_and(Value::is_string))
            // `{ "kind": { "enum": [...] } }` inside a light kind's condition is no key.
            .filter(|(at, _)| !at.contains("/anyOf/") || !at.ends_with("/properties/kind"))
            .map(|(at, _)| at)
            .collect();
        assert!(undescribed.is_empty(), "no description: {undescribed:?}");
    }

    #[test]
    fn a_description_is_wrapped_round_a_ref() {
        let d = described(definition("scalar"), "d");
        assert_eq!(
            d,
            json!({ "description": "d", "allOf": [{ "$ref": "#/definitions/scalar" }] })
        );
        assert_eq!(
            described(number(), "d"),
            json!({ "type": "number", "description": "d" })
        );
    }

    #[test]
    fn names_carry_their_reference_docs_for_editors() {
        let reference = Reference::scene_format().unwrap();
        let b = SchemaBuilder::new(&reference);
        let easing = b.names("easing", &Easing::NAMES);
        assert_eq!(easing["enum"], json!(Easing::NAMES));
        let docs = easing["x-taplo"]["docs"]["enumValues"].as_array().unwrap();
        assert_eq!(docs.len(), Easing::NAMES.len());
        assert!(docs.iter().all(Value::is_string), "{docs:?}");
        // No rows, no docs.
        assert!(b.names("nowhere", &["a"]).get("x-taplo").is_none());
    }

    #[test]
    fn degrees_and_seconds_are_named_in_the_descriptions() {
        let text = to_text(&scene_schema().unwrap());
        let schema: Value = serde_json::from_str(&text).unwrap();
        let mut props = Vec::new();
        properties(&schema, "", &mut props);
        for (at, p) in &props {
            let d = p["description"].as_str().unwrap_or("");
            if at.ends_with("_deg") {
                assert!(
                    d.contains("Unit: degrees") || d.contains("Unit: direction"),
                    "{at}: {d}"
                );
            }
            if at.ends_with("/properties/t") {
                assert!(d.contains("Unit: seconds"), "{at}: {d}");
            }
        }
    }
}
