//! `GET /effort`: the force a muscle (or group) must develop at an angle and load. The handler
//! reads the query string into an [`EffortInput`] (400 for malformed text) and leaves every
//! other rule and the answer to `app::effort`; the rest of this file documents the parameters.

use axum::extract::State;
use axum::http::Uri;
use axum::response::Response;
use utoipa::openapi::path::{Parameter, ParameterBuilder, ParameterIn};
use utoipa::openapi::schema::Schema;
use utoipa::openapi::{RefOr, Required};
use utoipa::{IntoParams, PartialSchema, ToSchema};

use crate::app::effort::{
    evaluate, parse_method, parse_sharing, parse_without, EffortInput, EffortRequest,
    EffortResponse,
};
use crate::app::fe_effort::evaluate_fe;
use crate::dataset::{Method, MuscleMask, Sharing};
use crate::http::error::{ApiError, Problem};
use crate::http::json;
use crate::http::params::QueryParams;
use crate::http::state::AppState;

/// The parameters of `/effort`, one property each; an unknown parameter is a 400.
//
// Documentation only: parsing is `parse_query`, which names the offending parameter in every
// error. Optional fields are plain types with `serde(default)` so that the schema says "may be
// absent" rather than "may be null" (a query string has no null). `EffortQueryParams` turns the
// fields into the operation's parameters.
#[derive(Debug, ToSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
pub struct EffortQueryFields {
    muscle: MuscleName,
    /// Aperture angle in degrees (180 = fully extended, 44 = strongly flexed). Without
    /// `extrapolate=true` it must lie in the dataset's angle range (44–164 for the built-in
    /// datasets). Exactly one of `angle` and `flexion_deg` is required.
    #[schema(minimum = 0.0, maximum = 180.0, example = 119.0)]
    #[serde(default)]
    angle: f64,
    /// The angle as OpenSim's flexion `r_elbow_flex` in degrees (0 = fully extended):
    /// 180 − aperture.
    #[schema(minimum = 0.0, maximum = 180.0)]
    #[serde(default)]
    flexion_deg: f64,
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
    /// `curve` (Eq. 4 scaled by W/150, Eq. 8), `surface` (Eq. 12), or `fe`: the FE's own rod
    /// forces at this pose for the dataset's model (FE and job-made datasets; `paper` has none:
    /// 422), no fit. With `fe`, gravity acts on the meshed bodies as in a solve, so
    /// `include_forearm` has no effect; the band is the FE's (zero width: a deterministic
    /// solve); the answer adds `fit_error_n` = the curve's answer minus the FE's, and a `note`.
    /// While the model's condensed segments are built (once, a few seconds), 503 with
    /// `Retry-After`.
    #[schema(default = "curve")]
    #[serde(default)]
    method: Method,
    /// Add the forearm's own weight as W_s' = m·g·a/b at the wrist (Eq. 10–11). With `false`,
    /// `load` already is the equivalent wrist load W. No effect with `method=fe` (the FE always
    /// has gravity on its bodies).
    #[schema(default = true)]
    #[serde(default)]
    include_forearm: bool,
    /// Evaluate the fit outside the dataset's angle range.
    #[schema(default = false)]
    #[serde(default)]
    extrapolate: bool,
    /// How the moment is shared among the group's muscles: `fe` (the FE rod forces of the
    /// dataset's sweep, the paper's method), `rigid` (the paper's rods on rigid bones: F_i =
    /// k_i·r_i·M / Σ k_j·r_j²) or `static_optimization` (OpenSim's criterion: minimise Σ
    /// (F_i/Fmax_i)² with 0 ≤ F_i ≤ Fmax_i, solved exactly). `rigid` and `static_optimization` are
    /// computed from the dataset's model geometry at the angle itself (422 on `paper`, which has
    /// none).
    #[schema(default = "fe")]
    #[serde(default)]
    sharing: Sharing,
    /// Muscles left out of the sharing: comma-separated ids or aliases (`without=brachioradialis`
    /// is OpenSim's arm26 muscle set). They are omitted from a group's answers; asking for one of
    /// them alone is a 422. Only with `sharing=rigid` or `static_optimization` (422 with `fe`).
    #[schema(example = "brachioradialis")]
    #[serde(default)]
    without: String,
}

/// `/effort`'s query string as one OpenAPI parameter per property of [`EffortQueryFields`] (the
/// form generated clients turn into `muscle`, `angle`, `load` … arguments): the property's
/// description becomes the parameter's, its schema the parameter's schema, and the parameters
/// keep the order of [`EFFORT_PARAMETERS`]. The field list stays in the struct alone.
///
/// Three rules tie parameters together, and no list of independent parameters can state them:
/// exactly one of `angle` and `flexion_deg` (400), exactly one of `load` and `mass_kg` (400),
/// and, without `extrapolate=true`, the angle inside the dataset's range (422). The operation's description says that the server enforces them;
/// `scripts/schemathesis.toml` tells the fuzzer the same.
pub struct EffortQueryParams;

impl IntoParams for EffortQueryParams {
    fn into_params(_: impl Fn() -> Option<ParameterIn>) -> Vec<Parameter> {
        query_parameters(EffortQueryFields::schema(), &EFFORT_PARAMETERS)
    }
}

/// The properties of a documentation-only query struct's object schema as one OpenAPI query
/// parameter each, in the order of `order` (the parameter names the handler accepts); shared
/// with the plot routes, whose query strings are `/effort`'s.
pub fn query_parameters(fields: RefOr<Schema>, order: &[&str]) -> Vec<Parameter> {
    let RefOr::T(Schema::Object(fields)) = fields else {
        unreachable!("a query struct derives an object schema")
    };
    let mut parameters: Vec<Parameter> = fields
        .properties
        .into_iter()
        .map(|(name, schema)| {
            let (description, schema) = take_description(schema);
            // `in` before `required`: the builder forces `required` for a path parameter,
            // its default.
            ParameterBuilder::new()
                .parameter_in(ParameterIn::Query)
                .required(if fields.required.contains(&name) {
                    Required::True
                } else {
                    Required::False
                })
                .name(name)
                .description(description)
                .schema(Some(schema))
                .build()
        })
        .collect();
    parameters.sort_by_key(|p| {
        order
            .iter()
            .position(|n| *n == p.name)
            .unwrap_or(usize::MAX)
    });
    parameters
}

/// Moves a property's description out of its schema, to be the parameter's.
fn take_description(schema: RefOr<Schema>) -> (Option<String>, RefOr<Schema>) {
    match schema {
        RefOr::T(Schema::Object(mut object)) => {
            (object.description.take(), RefOr::T(Schema::Object(object)))
        }
        RefOr::Ref(mut reference) => {
            let text = std::mem::take(&mut reference.description);
            ((!text.is_empty()).then_some(text), RefOr::Ref(reference))
        }
        other => (None, other),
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
pub const EFFORT_PARAMETERS: [&str; 11] = [
    "muscle",
    "angle",
    "flexion_deg",
    "load",
    "mass_kg",
    "dataset",
    "method",
    "include_forearm",
    "extrapolate",
    "sharing",
    "without",
];

/// Muscle effort at an angle and load
///
/// The force each selected muscle must develop to hold the load at the wrist at this aperture
/// angle (isometric): by default the FE rod forces from the dataset's fits, with the 95% band
/// of the fit; with `sharing=rigid` or `static_optimization`, computed from the model's
/// geometry at the angle itself (bands are then the answer itself: no fit is read). Every
/// answer names its `sharing`.
///
/// Three rules tie parameters together; the server enforces them, as no schema of a single
/// parameter can: exactly one of `angle` and `flexion_deg` (else 400), exactly one of `load` and
/// `mass_kg` (else 400), and without `extrapolate=true`, the aperture inside the dataset's
/// `angle_range_deg` (`/datasets/{id}`; 44–164 for the built-in datasets, 16–136 as
/// `flexion_deg`), else 422.
#[utoipa::path(
    get,
    path = "/effort",
    tag = "effort",
    params(EffortQueryParams),
    responses(
        (status = 200, description = "Effort of the muscle, or `{results: [...]}` for a group", body = EffortResponse),
        (status = 400, description = "A parameter is missing, repeated, unknown or malformed", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown muscle or dataset, or a muscle the dataset has no data for; `valid` lists the ids", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Angle outside the dataset's range (without extrapolate), or a negative, non-finite or absurd load", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "No dataset loaded yet, or (`method=fe`) the dataset's FE model is being condensed: retry after `Retry-After` seconds", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn get_effort(State(state): State<AppState>, uri: Uri) -> Result<Response, ApiError> {
    // The URI, not `RawQuery`: the query is borrowed from it rather than copied.
    let request = parse_query(uri.query())?;
    let answer = answer(&state, &request).await?;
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

/// The answer to a validated request: the fits on the runtime (microseconds), the FE
/// (`method=fe`, a dense solve per load case) on a blocking thread.
pub async fn answer(state: &AppState, request: &EffortRequest) -> Result<EffortResponse, ApiError> {
    if request.query.method != Method::Fe {
        return Ok(evaluate(&state.registry, request)?);
    }
    let (registry, cache, request) = (
        state.registry.clone(),
        state.fe_cache.clone(),
        request.clone(),
    );
    let answer = tokio::task::spawn_blocking(move || evaluate_fe(&registry, &cache, &request))
        .await
        .map_err(ApiError::internal)??;
    Ok(answer)
}

/// Parses `/effort`'s query string (400 for malformed text) and checks it with the
/// application's rules (400, 404, 422).
pub fn parse_query(raw: Option<&str>) -> Result<EffortRequest, ApiError> {
    let params = QueryParams::parse(raw, &EFFORT_PARAMETERS)?;
    let muscle = params.required_text("muscle")?;
    let angle_deg = params.number("angle")?;
    let flexion_deg = params.number("flexion_deg")?;
    let load_n = params.number("load")?;
    let mass_kg = params.number("mass_kg")?;
    let EvaluationParams {
        method,
        include_forearm,
        extrapolate,
        sharing,
        without,
    } = EvaluationParams::read(&params)?;
    let dataset = params.text("dataset")?;
    let input = EffortInput {
        muscle,
        angle_deg,
        flexion_deg,
        load_n,
        mass_kg,
        dataset,
        method,
        include_forearm,
        extrapolate,
        sharing,
        without,
    };
    Ok(input.validate()?)
}

/// How an effort is evaluated, as `/effort` and the routes that share its parameters (`/limits`,
/// `/capacity`, `/plots/curves.svg`) read it from the query string, with `/effort`'s defaults.
#[derive(Debug, Clone, Copy)]
pub struct EvaluationParams {
    /// `method`; default `curve`.
    pub method: Method,
    /// `include_forearm`; default true.
    pub include_forearm: bool,
    /// `extrapolate`; default false.
    pub extrapolate: bool,
    /// `sharing`; default `fe`.
    pub sharing: Sharing,
    /// `without`; default none.
    pub without: MuscleMask,
}

impl EvaluationParams {
    /// Reads `method`, `include_forearm`, `extrapolate`, `sharing` and `without` (400 for
    /// malformed text, naming it; 404 for an unknown muscle in `without`).
    pub fn read(params: &QueryParams<'_>) -> Result<Self, ApiError> {
        let method = match params.text("method")? {
            Some(name) => parse_method(name)?,
            None => Method::default(),
        };
        Ok(Self {
            method,
            include_forearm: params.boolean("include_forearm")?.unwrap_or(true),
            extrapolate: params.boolean("extrapolate")?.unwrap_or(false),
            sharing: match params.text("sharing")? {
                Some(name) => parse_sharing(name)?,
                None => Sharing::default(),
            },
            without: match params.list("without") {
                Some(text) => parse_without(text)?,
                None => MuscleMask::EMPTY,
            },
        })
    }
}
