//! The JSON Schema of the deformable objects: the `cloth` and `rope` shape kinds and
//! `[objects.cloth]`, built like the rest of the schema from the loader's names, limits and
//! defaults ([`crate::scene::load::ClothDefaults`]) and described by the reference's rows.

use serde_json::{Value, json};

use super::{SchemaBuilder, any_of, array_of, defaulted, integer_within, number, string, tuple};
use crate::scene::load::ClothDefaults;
use crate::sim::cloth::{ClothIntegrator, MAX_CLOTH_PARTICLES, PIN_NAMES, ROPE_PIN_NAMES};

/// Above 0 (the schema says at least 0: no numeric `exclusiveMinimum` for Taplo; the loader
/// refuses 0).
fn positive() -> Value {
    json!({ "type": "number", "minimum": 0 })
}

fn non_negative() -> Value {
    json!({ "type": "number", "minimum": 0 })
}

/// The `cloth` and `rope` kinds of `shape`.
pub(super) fn shapes(b: &SchemaBuilder) -> Vec<(&'static str, Value)> {
    let grid_pin = any_of(vec![
        json!({ "type": "string", "enum": PIN_NAMES }),
        tuple(integer_within(0, MAX_CLOTH_PARTICLES as u64), 2),
    ]);
    let rope_pin = any_of(vec![
        json!({ "type": "string", "enum": ROPE_PIN_NAMES }),
        integer_within(0, MAX_CLOTH_PARTICLES as u64),
    ]);
    vec![
        (
            "cloth",
            b.table(
                "shape.cloth",
                vec![
                    ("size", tuple(positive(), 2)),
                    (
                        "resolution",
                        tuple(integer_within(2, MAX_CLOTH_PARTICLES as u64), 2),
                    ),
                    ("pinned", array_of(grid_pin, 0)),
                ],
                &["size", "resolution"],
            ),
        ),
        (
            "rope",
            b.table(
                "shape.rope",
                vec![
                    ("length", positive()),
                    (
                        "segments",
                        integer_within(1, MAX_CLOTH_PARTICLES as u64 - 1),
                    ),
                    ("span", positive()),
                    (
                        "radius",
                        defaulted(positive(), json!(ClothDefaults::ROPE_RADIUS)),
                    ),
                    ("pinned", array_of(rope_pin, 0)),
                ],
                &["length", "segments"],
            ),
        ),
    ]
}

/// `[objects.cloth]`.
pub(super) fn table(b: &SchemaBuilder) -> Value {
    let d = |schema: Value, v: f64| defaulted(schema, json!(v));
    b.table(
        "[objects.cloth]",
        vec![
            ("mass_per_area", d(positive(), ClothDefaults::MASS_PER_AREA)),
            (
                "mass_per_length",
                d(positive(), ClothDefaults::MASS_PER_LENGTH),
            ),
            ("stretch", d(positive(), ClothDefaults::STRETCH)),
            ("shear", d(positive(), ClothDefaults::SHEAR)),
            ("bend", non_negative()),
            ("damping", d(non_negative(), ClothDefaults::DAMPING)),
            ("air_damping", d(non_negative(), ClothDefaults::AIR_DAMPING)),
            (
                "integrator",
                defaulted(
                    b.names("cloth integrator", &ClothIntegrator::NAMES),
                    json!(ClothIntegrator::default().name()),
                ),
            ),
            ("substeps", integer_within(1, u32::MAX as u64)),
            ("thickness", d(positive(), ClothDefaults::THICKNESS)),
            ("friction", d(non_negative(), ClothDefaults::FRICTION)),
            ("wind", any_of(vec![tuple(number(), 3), string()])),
            ("wind_drag", d(non_negative(), ClothDefaults::WIND_DRAG)),
        ],
        &[],
    )
}
