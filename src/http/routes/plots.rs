//! `GET /plots/curves.svg` and `GET /plots/surface.svg`: the plots of the page as routes of
//! their own, for a report or a notebook to embed. The handlers read the query string (400 for
//! malformed text, as `/effort` does), leave the rules and the numbers to `app::plots` and
//! draw with `http::plot`; the rest of this file documents the parameters.

use std::borrow::Cow;

use axum::extract::State;
use axum::http::{header, HeaderMap, Uri};
use axum::response::{IntoResponse, Response};
use utoipa::openapi::path::{Parameter, ParameterIn};
use utoipa::openapi::schema::{ObjectBuilder, Schema, Type};
use utoipa::openapi::RefOr;
use utoipa::{IntoParams, PartialSchema, ToSchema};

use crate::app::plots::{curves, single_muscle_names, surface, CurvesInput, SurfaceInput};
use crate::dataset::{Method, Sharing};
use crate::http::error::{ApiError, Problem};
use crate::http::negotiate;
use crate::http::params::QueryParams;
use crate::http::plot::{curves_svg, surface_svg};
use crate::http::routes::effort::{query_parameters, EvaluationParams, MuscleName};
use crate::http::state::AppState;

/// Media type of the plots.
pub const SVG: &str = "image/svg+xml";

/// The parameters of `/plots/curves.svg`: `/effort`'s, with `muscle` (default `all`) and
/// `angle` optional.
//
// Documentation only, like `EffortQueryFields`; parsing is `parse_curves_query`.
#[derive(Debug, ToSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
pub struct CurvesQueryFields {
    /// The muscles drawn: a muscle, an alias or a group; default `all`.
    #[serde(default)]
    muscle: MuscleName,
    /// Marks the answer at this aperture angle (deg) on every curve; the same rules as
    /// `/effort`'s `angle`.
    #[schema(minimum = 0.0, maximum = 180.0, example = 119.0)]
    #[serde(default)]
    angle: f64,
    /// The marked angle as OpenSim's flexion in degrees (0 = extended): 180 − aperture; at most
    /// one of `angle` and `flexion_deg`.
    #[schema(minimum = 0.0, maximum = 180.0)]
    #[serde(default)]
    flexion_deg: f64,
    /// External vertical wrist load in N; exactly one of `load` and `mass_kg`.
    #[schema(minimum = 0.0, maximum = 10000.0, example = 150.0)]
    #[serde(default)]
    load: f64,
    /// The load as a mass in kg held at the wrist (g = 9.81 m/s²).
    #[schema(minimum = 0.0, maximum = 1000.0)]
    #[serde(default)]
    mass_kg: f64,
    /// Dataset id (see `/datasets`); default: the best one loaded.
    #[schema(min_length = 1, example = "paper")]
    #[serde(default)]
    dataset: String,
    /// `curve` (Eq. 4, Eq. 8) or `surface` (Eq. 12 at this load).
    #[schema(default = "curve")]
    #[serde(default)]
    method: Method,
    /// Add the forearm's own weight (Eq. 10–11); `false`: `load` already is W.
    #[schema(default = true)]
    #[serde(default)]
    include_forearm: bool,
    /// Allow a marked `angle` outside the dataset's range (the curves are widened to it).
    #[schema(default = false)]
    #[serde(default)]
    extrapolate: bool,
    /// How the moment is shared, as `/effort`'s `sharing`: each curve is `/effort`'s answer at
    /// every angle (the sweep's points stay the FE's, so `rigid` shows how far it is from them).
    #[schema(default = "fe")]
    #[serde(default)]
    sharing: Sharing,
    /// Muscles left out of the sharing, as `/effort`'s `without`.
    #[schema(example = "brachioradialis")]
    #[serde(default)]
    without: String,
    /// An effort limit in N: the angles where a drawn muscle's effort exceeds it are tinted,
    /// the intervals `/limits` answers (`exceeded_deg`) for the same muscle, load and method
    /// with `max_effort` = this limit.
    #[schema(exclusive_minimum = 0.0, maximum = 100000.0, example = 200.0)]
    #[serde(default)]
    shade_max_effort: f64,
}

/// The parameter names [`CurvesQueryFields`] documents: `/effort`'s, and the limit shaded.
pub const CURVES_PARAMETERS: [&str; 12] = [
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
    "shade_max_effort",
];

/// The query string of `/plots/curves.svg` as one OpenAPI parameter per property of
/// [`CurvesQueryFields`]; `/effort`'s cross-parameter rules hold and are the server's to enforce.
pub struct CurvesQueryParams;

impl IntoParams for CurvesQueryParams {
    fn into_params(_: impl Fn() -> Option<ParameterIn>) -> Vec<Parameter> {
        query_parameters(CurvesQueryFields::schema(), &CURVES_PARAMETERS)
    }
}

/// The parameters of `/plots/surface.svg`, one property each (documentation only; parsing is
/// the handler's).
#[derive(Debug, ToSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
pub struct SurfaceQueryFields {
    muscle: SingleMuscleName,
    /// Dataset id (see `/datasets`); default: the best one loaded.
    #[schema(min_length = 1, example = "paper")]
    #[serde(default)]
    dataset: String,
}

/// The parameter names [`SurfaceQueryFields`] documents.
pub const SURFACE_PARAMETERS: [&str; 2] = ["muscle", "dataset"];

/// `/plots/surface.svg`'s query string as one OpenAPI parameter per property.
pub struct SurfaceQueryParams;

impl IntoParams for SurfaceQueryParams {
    fn into_params(_: impl Fn() -> Option<ParameterIn>) -> Vec<Parameter> {
        query_parameters(SurfaceQueryFields::schema(), &SURFACE_PARAMETERS)
    }
}

/// One muscle's id or alias (no group: a surface is one muscle's).
#[derive(Debug)]
pub struct SingleMuscleName;

impl PartialSchema for SingleMuscleName {
    fn schema() -> RefOr<Schema> {
        ObjectBuilder::new()
            .schema_type(Type::String)
            .description(Some("A muscle's id or alias (not a group)."))
            .enum_values(Some(single_muscle_names()))
            .into()
    }
}

impl ToSchema for SingleMuscleName {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("SingleMuscleName")
    }
}

/// Effort curves of every muscle at one load
///
/// Each selected muscle's required force against the aperture angle at this load: the fitted
/// curve, its 95% band and the sweep's points; with `angle`, the `/effort` answer there marked;
/// with `shade_max_effort`, the angles over that limit tinted (`/limits`' `exceeded_deg`). Bad
/// parameters get the same problems as `/effort`.
#[utoipa::path(
    get,
    path = "/plots/curves.svg",
    tag = "plots",
    params(CurvesQueryParams),
    responses(
        (status = 200, description = "The plot (SVG); the same text as `text/xml` with `Accept: text/xml`", content(
            (String = "image/svg+xml"),
            (String = "text/xml"),
        )),
        (status = 400, description = "A parameter is missing, repeated, unknown or malformed", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown muscle or dataset, or a muscle the dataset has no data for", body = Problem, content_type = "application/problem+json"),
        (status = 406, description = "The Accept header allows neither image/svg+xml nor text/xml", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Angle outside the dataset's range (without extrapolate), or a load out of range", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "No dataset loaded yet, or (`method=fe`) the dataset's FE model is being condensed: retry after `Retry-After` seconds", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn get_curves(
    State(state): State<AppState>,
    uri: Uri,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    let params = QueryParams::parse(uri.query(), &CURVES_PARAMETERS)?;
    let input = curves_input(&params)?;
    let data = if input.method == Method::Fe {
        // The FE's curves are a pose solve per sample: off the runtime. `CurvesInput` borrows
        // the query string, so the blocking thread reads it again.
        let (registry, cache, raw) = (
            state.registry.clone(),
            state.fe_cache.clone(),
            uri.query().map(str::to_string),
        );
        tokio::task::spawn_blocking(move || -> Result<_, ApiError> {
            let params = QueryParams::parse(raw.as_deref(), &CURVES_PARAMETERS)?;
            Ok(curves(&registry, &cache, &curves_input(&params)?)?)
        })
        .await
        .map_err(ApiError::internal)??
    } else {
        curves(&state.registry, &state.fe_cache, &input)?
    };
    svg_response(curves_svg(&data).map_err(ApiError::internal)?, &headers)
}

/// The curves plot's question from its parsed query string.
fn curves_input<'a>(params: &'a QueryParams<'_>) -> Result<CurvesInput<'a>, ApiError> {
    let settings = EvaluationParams::read(params)?;
    Ok(CurvesInput {
        muscle: params.text("muscle")?,
        angle_deg: params.number("angle")?,
        flexion_deg: params.number("flexion_deg")?,
        load_n: params.number("load")?,
        mass_kg: params.number("mass_kg")?,
        dataset: params.text("dataset")?,
        method: settings.method,
        include_forearm: settings.include_forearm,
        extrapolate: settings.extrapolate,
        sharing: settings.sharing,
        without: settings.without,
        shade_max_effort_n: params.number("shade_max_effort")?,
    })
}

/// A muscle's Eq. 12 surface over angle × load
///
/// The heat map of the force one muscle needs over aperture angle × equivalent wrist load W
/// (forearm included), with the contour where it reaches the muscle's Fmax.
#[utoipa::path(
    get,
    path = "/plots/surface.svg",
    tag = "plots",
    params(SurfaceQueryParams),
    responses(
        (status = 200, description = "The plot (SVG); the same text as `text/xml` with `Accept: text/xml`", content(
            (String = "image/svg+xml"),
            (String = "text/xml"),
        )),
        (status = 400, description = "A parameter is missing, repeated, unknown or malformed, or a group named", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown muscle or dataset, or a muscle the dataset has no data for", body = Problem, content_type = "application/problem+json"),
        (status = 406, description = "The Accept header allows neither image/svg+xml nor text/xml", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "No dataset loaded yet", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn get_surface(
    State(state): State<AppState>,
    uri: Uri,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    let params = QueryParams::parse(uri.query(), &SURFACE_PARAMETERS)?;
    let input = SurfaceInput {
        muscle: params.required_text("muscle")?,
        dataset: params.text("dataset")?,
    };
    let data = surface(&state.registry, &input)?;
    svg_response(surface_svg(&data).map_err(ApiError::internal)?, &headers)
}

/// The plot as `image/svg+xml`; the same text as `text/xml` (SVG is XML) with
/// `Accept: text/xml`, for clients (and generated ones) that read only text types.
fn svg_response(svg: String, headers: &HeaderMap) -> Result<Response, ApiError> {
    let media = negotiate::choose(headers, &[SVG, "text/xml"])?;
    let mut response = svg.into_response();
    response
        .headers_mut()
        .insert(header::CONTENT_TYPE, negotiate::content_type(media));
    Ok(response)
}
