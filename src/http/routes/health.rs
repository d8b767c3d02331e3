//! Liveness, readiness and the OpenAPI document.

use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;
use utoipa::ToSchema;

use crate::http::error::{ApiError, Problem};
use crate::http::negotiate;
use crate::http::state::AppState;

#[derive(Debug, Serialize, ToSchema)]
pub struct Health {
    /// `ok` when the process serves requests; `ready` when it can answer effort queries.
    pub status: &'static str,
    /// Loaded datasets (readiness only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub datasets: Option<Vec<String>>,
    /// Readiness only: whether the default model's condensed FE segments are in memory, so
    /// that `method=fe` on `fe` answers at once (`false`: still building in the background;
    /// such requests answer 503 with `Retry-After` meanwhile). Readiness does not wait for it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fe_warm: Option<bool>,
    /// Readiness only, on a replica with a job store: `ok` when the store answered just now,
    /// `unavailable` when it did not (PostgreSQL down or unreachable: the job routes answer 503
    /// with `Retry-After` meanwhile, and nothing is lost). Effort queries do not need the
    /// store, so the replica stays ready either way; `job_store_detail` says why.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub job_store: Option<&'static str>,
    /// Why the job store is unavailable (readiness only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub job_store_detail: Option<String>,
}

/// How long readiness waits for the job store before reporting it unavailable: under the 1 s
/// that probes (Kubernetes' default `timeoutSeconds`) give the whole answer.
const STORE_PROBE_TIMEOUT: std::time::Duration = std::time::Duration::from_millis(800);

/// Liveness
#[utoipa::path(get, path = "/healthz", tag = "operations",
    responses((status = 200, description = "The process is up", body = Health)))]
pub async fn healthz() -> Json<Health> {
    Json(Health {
        status: "ok",
        datasets: None,
        fe_warm: None,
        job_store: None,
        job_store_detail: None,
    })
}

/// Readiness
#[utoipa::path(get, path = "/readyz", tag = "operations",
    responses(
        (status = 200, description = "Datasets are loaded; effort queries will be answered", body = Health),
        (status = 503, description = "Still loading or computing the start-up datasets, or shutting down (from the first stop signal)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn readyz(State(state): State<AppState>) -> Result<Json<Health>, ApiError> {
    if state.is_draining() {
        return Err(ApiError::NotReady(
            "shutting down: this replica finishes what it has and takes no new work".into(),
        ));
    }
    if !state.is_ready() || state.registry.is_empty() {
        return Err(ApiError::NotReady(
            "the start-up datasets are still loading".into(),
        ));
    }
    let (job_store, job_store_detail) = match probe_job_store(&state).await {
        None => (None, None),
        Some(Ok(())) => (Some("ok"), None),
        Some(Err(why)) => (Some("unavailable"), Some(why)),
    };
    Ok(Json(Health {
        status: "ready",
        datasets: Some(state.registry.ids()),
        fe_warm: state
            .default_segments
            .as_ref()
            .map(|spec| state.fe_cache.is_warm(spec)),
        job_store,
        job_store_detail,
    }))
}

/// Asks the job store for its queue depth (one cheap query), off the runtime — the store is
/// blocking I/O — and at most [`STORE_PROBE_TIMEOUT`]; `None` without a store.
async fn probe_job_store(state: &AppState) -> Option<Result<(), String>> {
    let queue = state.jobs.as_ref()?.queue.clone();
    let asked = tokio::task::spawn_blocking(move || queue.store().queue_depth());
    Some(
        match tokio::time::timeout(STORE_PROBE_TIMEOUT, asked).await {
            Ok(Ok(Ok(_))) => Ok(()),
            Ok(Ok(Err(err))) => Err(err.to_string()),
            Ok(Err(join)) => Err(format!("the probe failed: {join}")),
            Err(_) => Err(format!(
                "no answer within {} ms",
                STORE_PROBE_TIMEOUT.as_millis()
            )),
        },
    )
}

/// This API's OpenAPI 3.1 document
///
/// YAML, as `application/yaml`; the same text as `text/plain` with `Accept: text/plain`, for
/// clients (and generated ones) that read only text types.
#[utoipa::path(get, path = "/openapi.yaml", tag = "operations",
    responses((status = 200, description = "The OpenAPI document (YAML)", content(
        (String = "application/yaml"),
        (String = "text/plain"),
    )),
    (status = 406, description = "The Accept header allows neither type", body = Problem, content_type = "application/problem+json")))]
pub async fn openapi_yaml(
    State(state): State<AppState>,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    let media = negotiate::choose(&headers, &["application/yaml", "text/plain"])?;
    let mut response = state.openapi_yaml.to_string().into_response();
    response
        .headers_mut()
        .insert(header::CONTENT_TYPE, negotiate::content_type(media));
    Ok(response)
}

/// Prometheus metrics
///
/// Every name starts with `elbow_effort_`. Request counts and latency histograms per route and
/// status, effort evaluations, the cache of condensed FE segments (`elbow_effort_fe_cache_entries`,
/// `elbow_effort_fe_cache_bytes`, …), (with the job queue) queue depth, jobs by state, job
/// durations and FE stage timings; the process's resident memory, CPU seconds, open and maximum
/// file descriptors and threads (`elbow_effort_process_*`); and `elbow_effort_build_info{version,engine}`,
/// always 1.
#[utoipa::path(get, path = "/metrics", tag = "operations",
    responses((status = 200, description = "Prometheus text exposition format 0.0.4", body = String, content_type = "text/plain")))]
pub async fn metrics(State(state): State<AppState>) -> Response {
    if let Some(jobs) = &state.jobs {
        // The job gauges are read from the store at scrape time (it is the truth across
        // restarts); the store is blocking I/O, so off the runtime. A store error leaves the
        // previous values and is logged: the rest of the scrape is still worth serving.
        let queue = jobs.queue.clone();
        match tokio::task::spawn_blocking(move || queue.stats()).await {
            Ok(Ok(stats)) => {
                crate::http::telemetry::set_job_gauges(&stats, jobs.queue.config().capacity)
            }
            Ok(Err(err)) => tracing::warn!(%err, "cannot read job counts for /metrics"),
            Err(err) => tracing::warn!(%err, "job count task failed"),
        }
    }
    crate::http::telemetry::set_fe_cache_gauges(&state.fe_cache.stats());
    let mut response = crate::http::telemetry::render().into_response();
    response.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/plain; version=0.0.4; charset=utf-8"),
    );
    response
}
