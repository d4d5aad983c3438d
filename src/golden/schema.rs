//! The golden manifest (`golden/manifest.toml`) as a JSON Schema, for editors, built as the
//! scene file's is ([`crate::scene::schema`]): keys, limits and defaults from the manifest's
//! loader, descriptions from the manifest's section of `docs/scene-format.md`. `inbetween
//! schema --manifest` prints it; `docs/golden-manifest.schema.json` is the shipped copy.

use serde_json::{Value, json};

use super::DEFAULT_FAIL;
use super::manifest::MAX_GOLDEN_SIZE;
use crate::render::frame::{MAX_SAMPLES, RenderSettings};
use crate::scene::reference::{Reference, ReferenceError};
use crate::scene::schema::{
    DRAFT, SchemaBuilder, array_of, decimal, integer_within, number_within, string,
};

/// The render size, samples and thresholds a test takes; with the loader's defaults where
/// `defaults` is set (the `[defaults]` table).
fn settings(defaults: bool) -> Vec<(&'static str, Value)> {
    let side = |max: u32| integer_within(1, max.into());
    let mut resolution = json!({
        "type": "array",
        "items": [side(MAX_GOLDEN_SIZE[0]), side(MAX_GOLDEN_SIZE[1])],
        "minItems": 2,
        "maxItems": 2,
    });
    let mut samples = integer_within(1, MAX_SAMPLES.into());
    let channel = || json!({ "type": "number", "minimum": 0 });
    let percent = || number_within(0.0, 100.0);
    let (mut fail, mut warn, mut fail_percent, mut warn_percent) =
        (channel(), channel(), percent(), percent());
    if defaults {
        resolution["default"] = json!(MAX_GOLDEN_SIZE);
        samples["default"] = json!(RenderSettings::default().samples);
        fail["default"] = decimal(DEFAULT_FAIL);
        warn["default"] = decimal(DEFAULT_FAIL);
        fail_percent["default"] = json!(0);
        warn_percent["default"] = json!(0);
    }
    vec![
        ("resolution", resolution),
        ("samples", samples),
        ("fail", fail),
        ("failpercent", fail_percent),
        ("hardfail", channel()),
        ("warn", warn),
        ("warnpercent", warn_percent),
    ]
}

/// The golden manifest's schema (draft-07), with descriptions from `reference`.
pub fn manifest_schema_from(reference: &Reference) -> Value {
    let b = SchemaBuilder::new(reference);
    let defaults = b.table("[defaults]", settings(true), &[]);
    let mut test_keys = vec![
        (
            "name",
            json!({ "type": "string", "pattern": "^[A-Za-z0-9_-]+$" }),
        ),
        ("scene", json!({ "type": "string", "minLength": 1 })),
        ("frames", string()),
    ];
    test_keys.extend(settings(false));
    let test = b.table("[[test]]", test_keys, &["name", "scene", "frames"]);
    let mut schema = b.table(
        "(manifest)",
        vec![("defaults", defaults), ("test", array_of(test, 1))],
        &["test"],
    );
    schema["$schema"] = json!(DRAFT);
    schema["title"] = json!("inbetween golden manifest");
    schema["description"] = json!(
        "The golden-image tests of `inbetween golden`: which scenes, which frames, at what size \
         and samples, with which thresholds. The reference is docs/scene-format.md."
    );
    schema
}

/// The golden manifest's schema with the shipped reference's descriptions.
///
/// # Errors
///
/// The shipped reference does not parse (its tests prove it does).
pub fn manifest_schema() -> Result<Value, ReferenceError> {
    Ok(manifest_schema_from(&Reference::scene_format()?))
}
