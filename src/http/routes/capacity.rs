//! `GET /capacity`: the largest wrist load at an angle for which a muscle (or every member of a
//! group) stays within a limit. The handler reads the query string into a [`CapacityInput`]
//! (400 for malformed text) and leaves every rule and the answer to `app::capacity`; the
//! parameters are documented one by one ([`CapacityParams`]).
//!
//! Depends on: `app` (the use case), `dataset` (the methods), `http::error`, `http::params`,
//! `http::state` and `super::effort` (the muscle names, how an effort is evaluated).

use axum::extract::State;
use axum::http::Uri;
use axum::Json;
use utoipa::IntoParams;

use super::effort::MuscleName;
use crate::app::capacity::{capacity, CapacityAnswer, CapacityInput, CapacityRequest};
use crate::dataset::{Method, Sharing};
use crate::http::error::{ApiError, Problem};
use crate::http::params::QueryParams;
use crate::http::routes::effort::EvaluationParams;
use crate::http::state::AppState;

/// The query parameters of `/capacity`. Rules the list cannot state, enforced by the server:
/// exactly one of `angle` and `flexion_deg`, at most one of `max_effort` and
/// `max_utilization` (400 otherwise), and without `extrapolate=true` the angle in the
/// dataset's range (44–164° for the built-in datasets; 422 otherwise).
#[derive(Debug, IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)]
pub struct CapacityParams {
    /// Muscle id, alias, or group (`flexors`, `extensors`, `all`: the smallest capacity of its
    /// members, and which member sets it).
    muscle: MuscleName,
    /// Aperture angle in degrees (180 = fully extended). Exactly one of `angle` and
    /// `flexion_deg` (enforced by the server).
    #[param(minimum = 0.0, maximum = 180.0, example = 94.0)]
    angle: Option<f64>,
    /// The angle as OpenSim's flexion `r_elbow_flex` in degrees (0 = extended): 180 − aperture.
    #[param(minimum = 0.0, maximum = 180.0)]
    flexion_deg: Option<f64>,
    /// The effort limit in N; default: each muscle's Fmax (`max_utilization=1`).
    #[param(exclusive_minimum = 0.0, maximum = 100000.0, example = 200.0)]
    max_effort: Option<f64>,
    /// The limit as a fraction of each muscle's own Fmax, in (0, 1]; default 1.
    #[param(exclusive_minimum = 0.0, maximum = 1.0)]
    max_utilization: Option<f64>,
    /// Dataset id (see `/datasets`); default: the best one loaded (`fe`, else `paper`).
    #[param(min_length = 1, example = "paper")]
    dataset: Option<String>,
    /// `curve` (Eq. 4 scaled by W/150, Eq. 8) or `surface` (Eq. 12); default `curve`. `fe` is
    /// refused here (422): this route does not root-find on the FE yet.
    #[param(inline)]
    method: Option<Method>,
    /// Add the forearm's own weight (Eq. 10–11); default true.
    include_forearm: Option<bool>,
    /// Allow an angle outside the dataset's range; default false.
    extrapolate: Option<bool>,
    /// How the moment is shared among the group's muscles: `fe` (the FE rod forces of the
    /// dataset's sweep, the paper's method), `rigid` (the paper's rods on rigid bones: F_i =
    /// k_i·r_i·M / Σ k_j·r_j²) or `static_optimization` (OpenSim's criterion: minimise Σ
    /// (F_i/Fmax_i)² with 0 ≤ F_i ≤ Fmax_i, solved exactly). `rigid` and `static_optimization` are
    /// computed from the dataset's model geometry at the angle itself (422 on `paper`, which has
    /// none).
    #[param(inline)]
    sharing: Option<Sharing>,
    /// Muscles left out of the sharing: comma-separated ids or aliases (`without=brachioradialis`
    /// is OpenSim's arm26 muscle set). They are omitted from a group's answers; asking for one of
    /// them alone is a 422. Only with `sharing=rigid` or `static_optimization` (422 with `fe`).
    #[param(example = "brachioradialis")]
    without: Option<String>,
}

/// The parameter names [`CapacityParams`] documents.
pub const CAPACITY_PARAMETERS: [&str; 11] = [
    "muscle",
    "angle",
    "flexion_deg",
    "max_effort",
    "max_utilization",
    "dataset",
    "method",
    "include_forearm",
    "extrapolate",
    "sharing",
    "without",
];

/// The largest load at an angle
///
/// The largest external wrist load in N at this angle for which the muscle's effort stays
/// within the limit (default: its Fmax). Exact: the effort is affine in the load at a fixed
/// angle (Eq. 8), so the answer solves a + b·L = limit. When even no load is within the limit
/// (the forearm's own weight), `max_load_n` is 0 with `feasible: false` and a `reason`.
#[utoipa::path(
    get,
    path = "/capacity",
    tag = "effort",
    params(CapacityParams),
    responses(
        (status = 200, description = "The largest load within the limit", body = CapacityAnswer),
        (status = 400, description = "A parameter is missing, repeated, unknown or malformed; not exactly one of `angle`/`flexion_deg`, or both `max_effort` and `max_utilization`", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown muscle or dataset, or a muscle the dataset has no data for; `valid` lists the ids", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Angle outside the dataset's range (without extrapolate), or a limit out of its range", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "No dataset loaded yet, or (`method=fe`) the dataset's FE model is being condensed: retry after `Retry-After` seconds", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn get_capacity(
    State(state): State<AppState>,
    uri: Uri,
) -> Result<Json<CapacityAnswer>, ApiError> {
    let request = parse_query(uri.query())?;
    Ok(Json(answer(&state, request).await?))
}

/// The answer to a validated request: the fits' closed forms on the runtime (microseconds),
/// the FE (`method=fe`, a pose solve per piece of the load range) on a blocking thread.
pub async fn answer(
    state: &AppState,
    request: CapacityRequest,
) -> Result<CapacityAnswer, ApiError> {
    if request.method != Method::Fe {
        return Ok(capacity(&state.registry, &state.fe_cache, &request)?);
    }
    let (registry, cache) = (state.registry.clone(), state.fe_cache.clone());
    let answer = tokio::task::spawn_blocking(move || capacity(&registry, &cache, &request))
        .await
        .map_err(ApiError::internal)??;
    Ok(answer)
}

/// Parses `/capacity`'s query string (400 for malformed text) and checks it with the
/// application's rules.
pub fn parse_query(raw: Option<&str>) -> Result<CapacityRequest, ApiError> {
    let params = QueryParams::parse(raw, &CAPACITY_PARAMETERS)?;
    let settings = EvaluationParams::read(&params)?;
    let input = CapacityInput {
        muscle: params.required_text("muscle")?,
        angle_deg: params.number("angle")?,
        flexion_deg: params.number("flexion_deg")?,
        max_effort_n: params.number("max_effort")?,
        max_utilization: params.number("max_utilization")?,
        dataset: params.text("dataset")?,
        method: settings.method,
        include_forearm: settings.include_forearm,
        extrapolate: settings.extrapolate,
        sharing: settings.sharing,
        without: settings.without,
    };
    Ok(input.validate()?)
}
