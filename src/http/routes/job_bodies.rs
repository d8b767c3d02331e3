//! The OpenAPI schemas of the `POST /solve` and `POST /sweeps` bodies: the fields of
//! [`SolveRequest`] plus the angle and model rules that no per-field schema can state, so the document
//! calls valid exactly the bodies the service accepts. Documentation only — parsing and
//! validation stay in `app::jobs` (`SolveRequest::plan`), which a test holds to the same rules.
//! Depends on: `app::jobs` for the limits and `model` for the default model's lengths. Only the
//! routes use this file.

use std::borrow::Cow;

use utoipa::openapi::schema::{
    AllOfBuilder, AnyOfBuilder, ArrayBuilder, ObjectBuilder, Schema, SchemaType, Type,
};
use utoipa::openapi::RefOr;
use utoipa::{PartialSchema, ToSchema};

use crate::app::jobs::{
    length_range_mm, SolveRequest, MAX_ANGLES, MAX_APERTURE_DEG, MIN_SWEEP_ANGLES, SCALE_RANGE,
};
use crate::model::ModelFile;

/// An aperture, degrees.
fn aperture() -> ObjectBuilder {
    ObjectBuilder::new()
        .schema_type(Type::Number)
        .minimum(Some(0.0))
        .maximum(Some(MAX_APERTURE_DEG))
}

/// A list of distinct apertures of `min_items` to [`MAX_ANGLES`] entries.
fn aperture_list(min_items: usize) -> ArrayBuilder {
    ArrayBuilder::new()
        .items(aperture())
        .min_items(Some(min_items))
        .max_items(Some(MAX_ANGLES))
        .unique_items(true)
}

/// A property that is absent or null (a constraint on an object that may hold more).
fn absent(object: ObjectBuilder, name: &str) -> ObjectBuilder {
    object.property(name, ObjectBuilder::new().schema_type(Type::Null))
}

fn any_object() -> ObjectBuilder {
    ObjectBuilder::new().schema_type(SchemaType::AnyValue)
}

fn with_rule(description: &str, rule: impl Into<RefOr<Schema>>) -> RefOr<Schema> {
    AllOfBuilder::new()
        .description(Some(description))
        .item(SolveRequest::schema())
        .item(rule)
        .item(model_rule())
        .into()
}

/// The rules of `model` its fields cannot state: each segment by scale factor or by length,
/// not both, and the lengths within [`SCALE_RANGE`] times the default model's (computed here
/// from the same default as the validation, so the bounds are the same numbers). `properties`
/// and `required` apply to objects only, so a null `model` passes.
fn model_rule() -> ObjectBuilder {
    let base = ModelFile::default_model();
    let (lo, hi) = SCALE_RANGE;
    let segment = |name: &str, default_mm: f64| {
        let (min_mm, max_mm) = length_range_mm(default_mm);
        let length = format!("{name}_length_mm");
        let not_both = AnyOfBuilder::new()
            .description(Some(format!("`{name}_scale` or `{length}`, not both")))
            .item(absent(any_object(), &format!("{name}_scale")))
            .item(absent(any_object(), &length));
        let bounds = any_object().property(
            length,
            ObjectBuilder::new()
                .schema_type(SchemaType::AnyValue)
                .minimum(Some(min_mm))
                .maximum(Some(max_mm))
                .description(Some(format!("{lo}–{hi} times the default {default_mm} mm"))),
        );
        AllOfBuilder::new().item(not_both).item(bounds)
    };
    let model = AllOfBuilder::new()
        .item(segment("upper_arm", base.upper_arm_length_mm()))
        .item(segment("forearm", base.forearm_length_mm()));
    any_object().property("model", model)
}

/// `POST /solve`: exactly one of `angle` and `angles` (a null counts as absent).
pub struct SolveBody;

impl PartialSchema for SolveBody {
    fn schema() -> RefOr<Schema> {
        let one_angle =
            absent(any_object().required("angle"), "angles").property("angle", aperture());
        let angle_list =
            absent(any_object().required("angles"), "angle").property("angles", aperture_list(1));
        let rule = AnyOfBuilder::new()
            .description(Some(
                "Exactly one of `angle` and `angles` (null counts as absent); the angles distinct.",
            ))
            .item(one_angle)
            .item(angle_list);
        with_rule("What to solve.", rule)
    }
}

impl ToSchema for SolveBody {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("SolveBody")
    }

    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        <SolveRequest as ToSchema>::schemas(schemas);
    }
}

/// `POST /sweeps`: `angles` (default the paper's 13), never a single `angle` — a curve needs
/// [`MIN_SWEEP_ANGLES`] distinct angles.
pub struct SweepBody;

impl PartialSchema for SweepBody {
    fn schema() -> RefOr<Schema> {
        let angles = AnyOfBuilder::new()
            .item(ObjectBuilder::new().schema_type(Type::Null))
            .item(aperture_list(MIN_SWEEP_ANGLES));
        let rule = absent(any_object(), "angle")
            .property("angles", angles)
            .description(Some(format!(
                "A sweep takes `angles` — at least {MIN_SWEEP_ANGLES} distinct, default the \
paper's 44…164° every 10° — and no `angle` (null counts as absent)."
            )));
        with_rule("What to sweep.", rule)
    }
}

impl ToSchema for SweepBody {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("SweepBody")
    }

    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        <SolveRequest as ToSchema>::schemas(schemas);
    }
}
