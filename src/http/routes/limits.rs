//! `GET /limits`: the angle intervals where a muscle's (or every member's) effort stays within
//! a limit at a load. The handler reads the query string into a [`LimitsInput`] (400 for
//! malformed text) and leaves every rule and the answer to `app::limits`; the parameters are
//! documented one by one ([`LimitsParams`]), as generated clients need them.
//!
//! Depends on: `app` (the use case), `dataset` (the methods), `http::error`, `http::params`,
//! `http::state` and `super::effort` (the muscle names, how an effort is evaluated).

use axum::extract::State;
use axum::http::Uri;
use axum::Json;
use utoipa::IntoParams;

use super::effort::MuscleName;
use crate::app::limits::{limits, LimitsAnswer, LimitsInput, LimitsRequest};
use crate::dataset::{Method, Sharing};
use crate::http::error::{ApiError, Problem};
use crate::http::params::QueryParams;
use crate::http::routes::effort::EvaluationParams;
use crate::http::state::AppState;

/// The query parameters of `/limits`. Rules the list cannot state, enforced by the server: exactly
/// one of `load` and `mass_kg`, and exactly one of `max_effort` and `max_utilization` (400
/// otherwise).
#[derive(Debug, IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)]
pub struct LimitsParams {
    /// Muscle id, alias, or group (`flexors`, `extensors`, `all`: the angles where every
    /// member stays within its own limit).
    muscle: MuscleName,
    /// External vertical load at the wrist in N (down for flexors, up for extensors). Exactly
    /// one of `load` and `mass_kg` (enforced by the server).
    #[param(minimum = 0.0, maximum = 10000.0, example = 150.0)]
    load: Option<f64>,
    /// The load as a mass in kg held at the wrist (g = 9.81 m/s²).
    #[param(minimum = 0.0, maximum = 1000.0)]
    mass_kg: Option<f64>,
    /// The effort limit in N, the same for every member of a group. Exactly one of
    /// `max_effort` and `max_utilization` (enforced by the server).
    #[param(exclusive_minimum = 0.0, maximum = 100000.0, example = 200.0)]
    max_effort: Option<f64>,
    /// The limit as a fraction of each muscle's own Fmax, in (0, 1].
    #[param(exclusive_minimum = 0.0, maximum = 1.0)]
    max_utilization: Option<f64>,
    /// Dataset id (see `/datasets`); default: the best one loaded (`fe`, else `paper`).
    #[param(min_length = 1, example = "paper")]
    dataset: Option<String>,
    /// `curve` (Eq. 4 scaled by W/150, Eq. 8) or `surface` (Eq. 12); default `curve`. `fe` is
    /// refused here (422): this route does not root-find on the FE yet.
    #[param(inline)]
    method: Option<Method>,
    /// Add the forearm's own weight (Eq. 10–11); default true. With `false`, `load` already
    /// is the equivalent wrist load W.
    include_forearm: Option<bool>,
    /// Search the whole physical range 0–180° (the fit evaluated outside its data) instead of
    /// the dataset's angle range; default false.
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

/// The parameter names [`LimitsParams`] documents.
pub const LIMITS_PARAMETERS: [&str; 11] = [
    "muscle",
    "load",
    "mass_kg",
    "max_effort",
    "max_utilization",
    "dataset",
    "method",
    "include_forearm",
    "extrapolate",
    "sharing",
    "without",
];

/// Safe angle ranges at a load
///
/// The aperture intervals, within the dataset's angle range, where the muscle's effort stays at
/// or under the limit (`within_deg`) and where it exceeds it (`exceeded_deg`): found by exact
/// root bracketing on the fitted function, never by sampling, ends to 1e-9°. A group answers
/// the intervals where every member stays within its own limit, plus `by_muscle`.
#[utoipa::path(
    get,
    path = "/limits",
    tag = "effort",
    params(LimitsParams),
    responses(
        (status = 200, description = "The intervals within and over the limit", body = LimitsAnswer),
        (status = 400, description = "A parameter is missing, repeated, unknown or malformed; not exactly one of `load`/`mass_kg` or of `max_effort`/`max_utilization`", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown muscle or dataset, or a muscle the dataset has no data for; `valid` lists the ids", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A negative, non-finite or absurd load, or a limit out of its range", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "No dataset loaded yet, or (`method=fe`) the dataset's FE model is being condensed: retry after `Retry-After` seconds", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn get_limits(
    State(state): State<AppState>,
    uri: Uri,
) -> Result<Json<LimitsAnswer>, ApiError> {
    let request = parse_query(uri.query())?;
    Ok(Json(answer(&state, request).await?))
}

/// The answer to a validated request: the fits' closed forms on the runtime (microseconds),
/// the FE (`method=fe`, a pose solve per angle sampled) on a blocking thread.
pub async fn answer(state: &AppState, request: LimitsRequest) -> Result<LimitsAnswer, ApiError> {
    if request.method != Method::Fe {
        return Ok(limits(&state.registry, &state.fe_cache, &request)?);
    }
    let (registry, cache) = (state.registry.clone(), state.fe_cache.clone());
    let answer = tokio::task::spawn_blocking(move || limits(&registry, &cache, &request))
        .await
        .map_err(ApiError::internal)??;
    Ok(answer)
}

/// Parses `/limits`'s query string (400 for malformed text) and checks it with the
/// application's rules.
pub fn parse_query(raw: Option<&str>) -> Result<LimitsRequest, ApiError> {
    let params = QueryParams::parse(raw, &LIMITS_PARAMETERS)?;
    let settings = EvaluationParams::read(&params)?;
    let input = LimitsInput {
        muscle: params.required_text("muscle")?,
        load_n: params.number("load")?,
        mass_kg: params.number("mass_kg")?,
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
