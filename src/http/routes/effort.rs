//! `GET /effort`: the force a muscle (or group) must develop at an angle and load. The handler
//! reads the query string into an [`EffortInput`] (400 for malformed text) and leaves every
//! other rule and the answer to `app::effort`; the rest of this file documents the parameters.

use std::borrow::Cow;

use axum::extract::State;
use axum::http::Uri;
use axum::response::Response;
use utoipa::openapi::schema::{
    AllOfBuilder, AnyOfBuilder, ObjectBuilder, OneOfBuilder, Schema, SchemaType, Type,
};
use utoipa::openapi::RefOr;
use utoipa::{PartialSchema, ToSchema};

use crate::app::effort::{evaluate, parse_method, EffortInput, EffortRequest, EffortResponse};
use crate::dataset::query::BUILT_IN_ANGLE_RANGE_DEG;
use crate::dataset::Method;
use crate::http::error::{ApiError, Problem};
use crate::http::json;
use crate::http::params::QueryParams;
use crate::http::state::AppState;

/// The parameters of `/effort`, one property each; an unknown parameter is a 400.
//
// Documentation only: parsing is `parse_query`, which names the offending parameter in every
// error. Optional fields are plain types with `serde(default)` so that the schema says "may be
// absent" rather than "may be null" (a query string has no null). The rules that tie parameters
// together are added by `EffortQueryParams`.
#[derive(Debug, ToSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
pub struct EffortQueryFields {
    muscle: MuscleName,
    /// Aperture angle in degrees (180 = fully extended, 44 = strongly flexed). Without
    /// `extrapolate=true` it must lie in the dataset's angle range (44–164 for the built-in
    /// datasets).
    #[schema(minimum = 0.0, maximum = 180.0, example = 119.0)]
    angle: f64,
    /// External vertical load at the wrist in N (down for flexors, up for extensors). Exactly one
    /// of `load` and `mass_kg` is required.
    #[schema(minimum = 0.0, maximum = 10000.0, example = 235.0)]
    #[serde(default)]
    load: f64,
    /// The load as a mass in kg held at the wrist (converted with g = 9.81 m/s²).
    #[schema(minimum = 0.0, maximum = 1000.0)]
    #[serde(default)]
    mass_kg: f64,
    /// Dataset id (see `/datasets`); default: the best one loaded (`fe`, else `paper`).
    #[schema(min_length = 1, example = "paper")]
    #[serde(default)]
    dataset: String,
    /// `curve` (Eq. 4 scaled by W/150, Eq. 8) or `surface` (Eq. 12).
    #[schema(default = "curve")]
    #[serde(default)]
    method: Method,
    /// Add the forearm's own weight as W_s' = m·g·a/b at the wrist (Eq. 10–11). With `false`,
    /// `load` already is the equivalent wrist load W.
    #[schema(default = true)]
    #[serde(default)]
    include_forearm: bool,
    /// Evaluate the fit outside the dataset's angle range.
    #[schema(default = false)]
    #[serde(default)]
    extrapolate: bool,
}

/// `/effort`'s whole query string as one form-exploded object parameter: its fields, plus the
/// two rules no list of independent parameters can state — exactly one of `load` and `mass_kg`,
/// and the dataset's angle range unless `extrapolate=true`. Stating them lets clients (and
/// schemathesis) know which requests are answered 200 and which are refused, instead of the spec
/// calling requests valid that the service must refuse.
pub struct EffortQueryParams;

impl PartialSchema for EffortQueryParams {
    fn schema() -> RefOr<Schema> {
        AllOfBuilder::new()
            .description(Some(
                "The query string of `/effort`: one parameter per property.",
            ))
            .item(EffortQueryFields::schema())
            .item(exactly_one_load())
            .item(angle_rule())
            .into()
    }
}

/// The rule "exactly one of `load` and `mass_kg`", as a schema (also the curves plot's).
pub fn exactly_one_load() -> RefOr<Schema> {
    let required = |name: &str| {
        ObjectBuilder::new()
            .schema_type(SchemaType::AnyValue)
            .required(name)
    };
    OneOfBuilder::new()
        .description(Some("Exactly one of `load` and `mass_kg`."))
        .item(required("load"))
        .item(required("mass_kg"))
        .into()
}

/// The rule "`angle`, when given, lies in the dataset's range unless `extrapolate=true`", as a
/// schema (also the curves plot's).
pub fn angle_rule() -> RefOr<Schema> {
    let [lo, hi] = BUILT_IN_ANGLE_RANGE_DEG;
    let extrapolating = ObjectBuilder::new()
        .schema_type(SchemaType::AnyValue)
        .required("extrapolate")
        .property(
            "extrapolate",
            ObjectBuilder::new()
                .schema_type(Type::Boolean)
                .enum_values(Some([true])),
        );
    let in_dataset_range = ObjectBuilder::new()
        .schema_type(SchemaType::AnyValue)
        .property(
            "angle",
            ObjectBuilder::new()
                .schema_type(Type::Number)
                .minimum(Some(lo))
                .maximum(Some(hi)),
        );
    AnyOfBuilder::new()
        .description(Some(format!(
            "Without `extrapolate=true`, `angle` lies in the dataset's range: {lo}–{hi}° for the \
built-in datasets (`paper`, and `fe` when loaded); another dataset's range is its \
`angle_range_deg` in `/datasets/{{id}}`, outside which the answer is 422."
        )))
        .item(extrapolating)
        .item(in_dataset_range)
        .into()
}

impl ToSchema for EffortQueryParams {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("EffortQueryParams")
    }

    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        EffortQueryFields::schemas(schemas);
    }
}

/// Muscle id, alias, or group: the seven ids, the three groups and the aliases.
#[derive(Debug, ToSchema)]
#[schema(as = MuscleName)]
#[allow(dead_code, non_camel_case_types)]
pub enum MuscleName {
    long_biceps,
    short_biceps,
    brachialis,
    brachioradialis,
    long_triceps,
    lateral_triceps,
    medial_triceps,
    flexors,
    extensors,
    all,
    BIClong,
    biceps_long,
    BICshort,
    BRA,
    BRD,
    long_supinator,
    TRIlong,
    TRIlat,
    side_triceps,
    TRImed,
    medium_triceps,
    middle_triceps,
}

/// The parameter names [`EffortQueryFields`] documents.
pub const EFFORT_PARAMETERS: [&str; 8] = [
    "muscle",
    "angle",
    "load",
    "mass_kg",
    "dataset",
    "method",
    "include_forearm",
    "extrapolate",
];

/// Muscle effort at an angle and load
///
/// The force each selected muscle must develop to hold the load at the wrist at this aperture
/// angle (isometric), from the dataset's fits, with the 95% band of the fit.
#[utoipa::path(
    get,
    path = "/effort",
    tag = "effort",
    params(("query" = EffortQueryParams, Query, style = Form, explode,
        description = "The query parameters (`muscle=…&angle=…&load=…`), as the properties of `EffortQueryParams`.")),
    responses(
        (status = 200, description = "Effort of the muscle, or `{results: [...]}` for a group", body = EffortResponse),
        (status = 400, description = "A parameter is missing, repeated, unknown or malformed", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown muscle or dataset, or a muscle the dataset has no data for; `valid` lists the ids", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Angle outside the dataset's range (without extrapolate), or a negative, non-finite or absurd load", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "No dataset loaded yet", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn get_effort(State(state): State<AppState>, uri: Uri) -> Result<Response, ApiError> {
    // The URI, not `RawQuery`: the query is borrowed from it rather than copied.
    let request = parse_query(uri.query())?;
    let answer = evaluate(&state.registry, &request)?;
    let (dataset, count) = match &answer {
        EffortResponse::One(e) => (e.dataset.as_str(), 1),
        EffortResponse::Group(g) => (
            g.results.first().map_or("", |e| e.dataset.as_str()),
            g.results.len(),
        ),
    };
    crate::http::telemetry::count_efforts(dataset, request.query.method.name(), count);
    Ok(json::effort_response(&answer))
}

/// Parses `/effort`'s query string (400 for malformed text) and checks it with the
/// application's rules (400, 404, 422).
pub fn parse_query(raw: Option<&str>) -> Result<EffortRequest, ApiError> {
    let params = QueryParams::parse(raw, &EFFORT_PARAMETERS)?;
    let muscle = params.required_text("muscle")?;
    let angle_deg = params.required_number("angle")?;
    let load_n = params.number("load")?;
    let mass_kg = params.number("mass_kg")?;
    let method = match params.text("method")? {
        Some(name) => parse_method(name)?,
        None => Method::default(),
    };
    let include_forearm = params.boolean("include_forearm")?.unwrap_or(true);
    let extrapolate = params.boolean("extrapolate")?.unwrap_or(false);
    let dataset = params.text("dataset")?;
    let input = EffortInput {
        muscle,
        angle_deg,
        load_n,
        mass_kg,
        dataset,
        method,
        include_forearm,
        extrapolate,
    };
    Ok(input.validate()?)
}
