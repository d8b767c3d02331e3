//! The OpenAPI schemas of the `POST /solve` and `POST /sweeps` bodies, in the plain form client
//! generators turn into classes: one object whose properties are [`SolveRequest`]'s fields, each
//! with its own range, list length or enum (no `allOf` to merge). The rules that tie two fields
//! together — exactly one of `angle` and `angles`, a segment by scale or by length but not both —
//! are each one `not` beside the properties: JSON Schema validators and fuzzers apply it,
//! generators pass over it, and its description says it to a reader. Documentation only —
//! parsing and validation stay in `app::jobs` (`SolveRequest::plan`), which a test holds to the
//! same verdicts.
//! Depends on: `app::jobs` for the limits and `model` for the default model's lengths. Only the
//! routes use this file.

use std::borrow::Cow;

use serde_json::{json, Map, Value};
use utoipa::openapi::extensions::Extensions;
use utoipa::openapi::schema::{
    ArrayItems, KnownFormat, Object, ObjectBuilder, Schema, SchemaFormat, Type,
};
use utoipa::openapi::RefOr;
use utoipa::{PartialSchema, ToSchema};

use crate::app::jobs::{
    length_range_mm, ModelOverrides, SolveRequest, MAX_ANGLES, MAX_APERTURE_DEG, MIN_SWEEP_ANGLES,
    SCALE_RANGE,
};
use crate::model::ModelFile;

/// An aperture, degrees.
fn aperture() -> ObjectBuilder {
    ObjectBuilder::new()
        .schema_type(Type::Number)
        .format(Some(SchemaFormat::KnownFormat(KnownFormat::Double)))
        .minimum(Some(0.0))
        .maximum(Some(MAX_APERTURE_DEG))
}

/// The object schema a body type derives.
fn object_of(schema: RefOr<Schema>) -> Object {
    match schema {
        RefOr::T(Schema::Object(object)) => object,
        _ => unreachable!("the job body types derive object schemas"),
    }
}

/// `"name": {"type": ...}` for each pair, and all of them required: the fields are given
/// (present and not null; null counts as absent throughout the job bodies).
fn given(fields: &[(&str, &str)]) -> Value {
    let properties: Map<String, Value> = fields
        .iter()
        .map(|(name, kind)| (name.to_string(), json!({ "type": kind })))
        .collect();
    let names: Vec<&str> = fields.iter().map(|(name, _)| *name).collect();
    json!({ "required": names, "properties": properties })
}

/// Adds the keyword `not`: the body is invalid where `forbidden` holds. utoipa has no field for
/// it, so it goes among the extensions, which serialise beside the other keywords (one key, so
/// the document's text is the same from run to run).
fn forbid(object: &mut Object, description: &str, forbidden: Vec<Value>) {
    let rule = json!({ "description": description, "anyOf": forbidden });
    object
        .extensions
        .get_or_insert_with(Extensions::default)
        .insert("not".to_string(), rule);
}

/// `angles`: `min_items` to [`MAX_ANGLES`] distinct apertures, or null.
fn constrain_angles(body: &mut Object, min_items: usize) {
    let Some(RefOr::T(Schema::Array(list))) = body.properties.get_mut("angles") else {
        unreachable!("SolveRequest::angles is an optional list")
    };
    list.items = ArrayItems::RefOrSchema(Box::new(aperture().into()));
    list.min_items = Some(min_items);
    list.max_items = Some(MAX_ANGLES);
    list.unique_items = true;
}

/// The fields of [`SolveRequest`] with `angles` holding `min_items` or more.
fn body(description: &str, min_items: usize) -> Object {
    let mut body = object_of(SolveRequest::schema());
    body.description = Some(description.to_string());
    constrain_angles(&mut body, min_items);
    body
}

/// [`ModelOverrides`] as the bodies document it: the derived fields, each absolute length
/// bounded by [`SCALE_RANGE`] times the default model's (computed from the same default as the
/// validation, so the bounds are the same numbers), and a segment by scale or by length only.
fn model_overrides() -> RefOr<Schema> {
    let mut overrides = object_of(ModelOverrides::schema());
    let base = ModelFile::default_model();
    let (lo, hi) = SCALE_RANGE;
    let mut both_given = Vec::new();
    for (segment, default_mm) in [
        ("upper_arm", base.upper_arm_length_mm()),
        ("forearm", base.forearm_length_mm()),
    ] {
        let (min_mm, max_mm) = length_range_mm(default_mm);
        let length = format!("{segment}_length_mm");
        let Some(RefOr::T(Schema::Object(property))) = overrides.properties.get_mut(&length) else {
            unreachable!("ModelOverrides::{length} is an optional number")
        };
        property.exclusive_minimum = None;
        property.minimum = Some(min_mm.into());
        property.maximum = Some(max_mm.into());
        property.description = Some(format!(
            "{} {lo}–{hi} times the default {default_mm:.1} mm; not together with `{segment}_scale`.",
            property.description.as_deref().unwrap_or_default()
        ));
        both_given.push(given(&[
            (&format!("{segment}_scale"), "number"),
            (&length, "number"),
        ]));
    }
    forbid(
        &mut overrides,
        "A segment by scale factor or by length, not both (null counts as absent).",
        both_given,
    );
    overrides.into()
}

/// Registers what the bodies refer to, with [`ModelOverrides`] as [`model_overrides`] states it.
fn body_components(schemas: &mut Vec<(String, RefOr<Schema>)>) {
    <SolveRequest as ToSchema>::schemas(schemas);
    for (name, schema) in schemas.iter_mut() {
        if name == ModelOverrides::name().as_ref() {
            *schema = model_overrides();
        }
    }
}

/// `POST /solve`: exactly one of `angle` and `angles` (a null counts as absent).
pub struct SolveBody;

impl PartialSchema for SolveBody {
    fn schema() -> RefOr<Schema> {
        let mut body = body(
            "What to solve: one configuration at `angle`, or one per entry of `angles` (exactly \
one of the two).",
            1,
        );
        let neither =
            json!({ "properties": { "angle": { "type": "null" }, "angles": { "type": "null" } } });
        forbid(
            &mut body,
            "Exactly one of `angle` and `angles` (null counts as absent).",
            vec![given(&[("angle", "number"), ("angles", "array")]), neither],
        );
        // A coarse mesh (h = 8 mm) solves in about half a second here, so the example also
        // gives a fuzzer a job that finishes, whose result and field it can then fetch.
        body.examples = vec![json!({ "angle": 94.0, "h": 8.0 })];
        body.into()
    }
}

impl ToSchema for SolveBody {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("SolveBody")
    }

    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        body_components(schemas);
    }
}

/// `POST /sweeps`: `angles` (default the paper's 13), never a single `angle` — a curve needs
/// [`MIN_SWEEP_ANGLES`] distinct angles.
pub struct SweepBody;

impl PartialSchema for SweepBody {
    fn schema() -> RefOr<Schema> {
        let mut body = body(
            &format!(
                "What to sweep: `angles` — at least {MIN_SWEEP_ANGLES} distinct, default the \
paper's 44…164° every 10° — and no `angle`."
            ),
            MIN_SWEEP_ANGLES,
        );
        let no_angle = ObjectBuilder::new()
            .schema_type(Type::Null)
            .description(Some(
                "Not for a sweep (it takes `angles`); only null is accepted.",
            ));
        body.properties.insert("angle".to_string(), no_angle.into());
        // Three angles on a coarse mesh: a dataset in well under a second (see `SolveBody`).
        body.examples = vec![json!({ "angles": [44.0, 104.0, 164.0], "h": 8.0 })];
        body.into()
    }
}

impl ToSchema for SweepBody {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("SweepBody")
    }

    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        body_components(schemas);
    }
}
