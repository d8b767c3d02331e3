//! Background FE re-solves: `POST /solve`, `POST /sweeps`, and `/jobs…` to follow, fetch and
//! cancel them. Every store call blocks on SQLite, so it runs on tokio's blocking pool; the FE
//! work itself runs on the job workers' own threads. The kinds, their request rules and what
//! they store are `app::jobs`'; this file reads and writes HTTP.

use std::borrow::Cow;
use std::time::Duration;

use axum::body::Bytes;
use axum::extract::{Path, RawQuery, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;
use utoipa::openapi::schema::{ObjectBuilder, Schema, Type};
use utoipa::openapi::RefOr;
use utoipa::{IntoParams, PartialSchema, ToSchema};

use crate::app::jobs::{
    kind_names, solve_from_cache, FeJob, SolveJob, SolveRequest, SolveResult, SweepJob,
    VTU_ARTIFACT,
};
use crate::http::error::{ApiError, Problem};
use crate::http::negotiate;
use crate::http::params::QueryParams;
use crate::http::routes::job_bodies::{SolveBody, SweepBody};
use crate::http::state::{AppState, JobsState};
use crate::jobs::{JobError, JobKind, JobRecord, JobState, ListQuery, MAX_LIST_LIMIT};

/// How long `?wait=` may block, at most.
pub const MAX_WAIT: Duration = Duration::from_secs(60);

/// A job as the API shows it.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Job {
    pub id: String,
    #[schema(inline, value_type = KindName)]
    pub kind: String,
    #[schema(inline)]
    pub state: StateName,
    /// Fraction done, 0–1.
    #[schema(minimum = 0.0, maximum = 1.0)]
    pub progress: f64,
    /// Current stage: meshing, assembling, factorizing, solving, recovering, fitting, storing.
    pub stage: Option<String>,
    /// RFC 3339 UTC timestamps.
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// Why the job failed.
    pub error: Option<String>,
    /// A cancel was asked for while it ran; it stops at its next checkpoint.
    pub cancel_requested: bool,
    /// Runs started and not handed back cleanly (a crash restarts the job).
    pub attempts: u32,
}

/// The schema of a job kind: the names the application registers ([`kind_names`]).
#[derive(Debug)]
pub struct KindName;

impl PartialSchema for KindName {
    fn schema() -> RefOr<Schema> {
        ObjectBuilder::new()
            .schema_type(Type::String)
            .description(Some("Job kinds."))
            .enum_values(Some(kind_names()))
            .into()
    }
}

impl ToSchema for KindName {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("KindName")
    }
}

/// Job states.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum StateName {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

impl From<&JobRecord> for Job {
    fn from(r: &JobRecord) -> Self {
        Job {
            id: r.id.clone(),
            kind: r.kind.to_string(),
            state: match r.state {
                JobState::Queued => StateName::Queued,
                JobState::Running => StateName::Running,
                JobState::Succeeded => StateName::Succeeded,
                JobState::Failed => StateName::Failed,
                JobState::Cancelled => StateName::Cancelled,
            },
            progress: r.progress,
            stage: r.stage.clone(),
            created_at: r.created_at.clone(),
            started_at: r.started_at.clone(),
            finished_at: r.finished_at.clone(),
            error: r.error.clone(),
            cancel_requested: r.cancel_requested,
            attempts: r.attempts,
        }
    }
}

/// A finished job with its result (`?wait=` that saw it finish).
#[derive(Debug, Serialize, ToSchema)]
pub struct JobWithResult {
    #[serde(flatten)]
    pub job: Job,
    /// The result (`GET /jobs/{id}/result`) when the job succeeded; null when it failed or was
    /// cancelled (its `error` says why).
    #[schema(value_type = Option<Object>)]
    pub result: Option<serde_json::Value>,
}

/// A solve answered at once, without a job: `"fields": false` on a model whose condensed
/// segments are cached (forces, balance and statics; no stresses, no `.vtu`).
// `deny_unknown_fields` documents `additionalProperties: false`, which tells this answer from a
// job with its result (which also has `result`) in `SolveAnswer`'s `oneOf`.
#[derive(Debug, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ImmediateSolve {
    /// What a solve job's result holds (`GET /jobs/{id}/result`), `vtu` null.
    pub result: SolveResult,
}

/// `POST /solve`'s 200: a finished job with its result, or a solve answered at once.
#[derive(Debug, Serialize, ToSchema)]
#[serde(untagged)]
pub enum SolveAnswer {
    Job(JobWithResult),
    Immediate(ImmediateSolve),
}

/// `?wait=` of the submit routes.
#[derive(Debug, IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)]
pub struct WaitParams {
    /// Seconds to wait for the job to finish before answering (0–60); then 200 with the result,
    /// or 202 if it is still going.
    #[param(minimum = 0.0, maximum = 60.0)]
    wait: Option<f64>,
}

/// The `Idempotency-Key` header: the same key and body return the same job.
#[derive(Debug, IntoParams)]
#[into_params(parameter_in = Header)]
#[allow(dead_code)]
pub struct IdempotencyHeader {
    /// Any 1–255 visible ASCII characters chosen by the client.
    #[param(rename = "Idempotency-Key", pattern = "^[\\x21-\\x7E]{1,255}$")]
    idempotency_key: Option<String>,
}

/// Run one FE configuration in the background
///
/// Angle(s), load, direction and model overrides; answers 202 with `Location: /jobs/{id}`.
/// The result carries the sweep's rows and balance for the configuration(s), with peak von Mises
/// stresses per body and tissue (overall and away from the spider patches), joint reaction,
/// wrist displacement and rotation; `result.vtu` the first one's field.
///
/// With `"fields": false` (forces, balance and statics only) on a hinge model whose condensed
/// segments are cached (the default model's are, once warm: `/readyz` `fe_warm`), the answer is
/// 200 at once with `{"result": …}` and no job; otherwise it is queued as usual (and the
/// model's segments start building, so the next such request is immediate).
#[utoipa::path(post, path = "/solve", tag = "jobs", security(("api_key" = [])),
    params(WaitParams, IdempotencyHeader),
    request_body(content = SolveBody, description = "What to solve", content_type = "application/json"),
    responses(
        (status = 401, description = "API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)", body = Problem, content_type = "application/problem+json"),
        (status = 200, description = "Finished within `wait`: the job with its result; or, `fields: false` on a cached model, the result at once without a job (`ImmediateSolve`, no `Location`)", body = SolveAnswer,
            headers(("Location" = String, description = "/jobs/{id}")),
            links(
                ("job" = (operation_id = "get_job", parameters(("id" = "$response.body#/id")), description = "The job's state")),
                ("result" = (operation_id = "get_result", parameters(("id" = "$response.body#/id")), description = "Its result, once it has succeeded")),
                ("field" = (operation_id = "get_vtu", parameters(("id" = "$response.body#/id")), description = "The first configuration's field, once it has succeeded")),
            )),
        (status = 202, description = "Queued or running; follow `Location`", body = Job,
            headers(("Location" = String, description = "/jobs/{id}")),
            links(
                ("job" = (operation_id = "get_job", parameters(("id" = "$response.body#/id")), description = "The job's state")),
                ("result" = (operation_id = "get_result", parameters(("id" = "$response.body#/id")), description = "Its result, once it has succeeded")),
                ("field" = (operation_id = "get_vtu", parameters(("id" = "$response.body#/id")), description = "The first configuration's field, once it has succeeded")),
            )),
        (status = 400, description = "Malformed body or parameter", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Body is not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Out of range (angle, load, h, overrides; h too small for memory) or an idempotency key reused with another body", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Job queue full (see Retry-After)", body = Problem, content_type = "application/problem+json",
            headers(("Retry-After" = u64, description = "Seconds"))),
    ))]
pub async fn post_solve(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
    headers: HeaderMap,
    body: Bytes,
) -> Result<Response, ApiError> {
    submit(&SolveJob, state, raw, headers, body).await
}

/// Run a full sweep in the background; on success it becomes a dataset
///
/// Same body as `/solve`; `angles` defaults to the paper's 13. The result is
/// `{"dataset": "<id>"}`, which `/effort?dataset=<id>` and `/datasets/<id>/…` then serve.
#[utoipa::path(post, path = "/sweeps", tag = "jobs", security(("api_key" = [])),
    params(WaitParams, IdempotencyHeader),
    request_body(content = Option<SweepBody>, description = "What to sweep; optional (no body, like `{}`, is the paper's default sweep)", content_type = "application/json"),
    responses(
        (status = 401, description = "API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)", body = Problem, content_type = "application/problem+json"),
        (status = 200, description = "Finished within `wait`: the job with its result", body = JobWithResult,
            headers(("Location" = String, description = "/jobs/{id}")),
            links(
                ("job" = (operation_id = "get_job", parameters(("id" = "$response.body#/id")), description = "The job's state")),
                ("result" = (operation_id = "get_result", parameters(("id" = "$response.body#/id")), description = "Its result (`{\"dataset\": id}`), once it has succeeded")),
            )),
        (status = 202, description = "Queued or running; follow `Location`", body = Job,
            headers(("Location" = String, description = "/jobs/{id}")),
            links(
                ("job" = (operation_id = "get_job", parameters(("id" = "$response.body#/id")), description = "The job's state")),
                ("result" = (operation_id = "get_result", parameters(("id" = "$response.body#/id")), description = "Its result (`{\"dataset\": id}`), once it has succeeded")),
            )),
        (status = 400, description = "Malformed body or parameter", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Body is not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Out of range, or an idempotency key reused with another body", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Job queue full (see Retry-After)", body = Problem, content_type = "application/problem+json",
            headers(("Retry-After" = u64, description = "Seconds"))),
    ))]
pub async fn post_sweeps(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
    headers: HeaderMap,
    body: Bytes,
) -> Result<Response, ApiError> {
    submit(&SweepJob, state, raw, headers, body).await
}

async fn submit(
    fe_job: &dyn FeJob,
    state: AppState,
    raw: Option<String>,
    headers: HeaderMap,
    body: Bytes,
) -> Result<Response, ApiError> {
    let params = QueryParams::parse(raw.as_deref(), &["wait"])?;
    let wait = match params.number("wait")? {
        Some(s) if !(s.is_finite() && (0.0..=MAX_WAIT.as_secs_f64()).contains(&s)) => {
            return Err(ApiError::unprocessable(
                "wait",
                format!("wait is 0–{} s, got {s}", MAX_WAIT.as_secs()),
            ))
        }
        other => other.unwrap_or(0.0),
    };
    check_json_content_type(&headers)?;
    let request = parse_body(&body)?;
    let jobs = state.jobs()?.clone();
    if fe_job.name() == SolveJob::NAME && request.fields == Some(false) {
        let (limits, cache, asked) = (jobs.limits, state.fe_cache.clone(), request.clone());
        let immediate =
            tokio::task::spawn_blocking(move || solve_from_cache(&asked, &limits, &cache))
                .await
                .map_err(ApiError::internal)??;
        if let Some(result) = immediate {
            return Ok((StatusCode::OK, Json(ImmediateSolve { result })).into_response());
        }
    }
    let mut job = fe_job.new_job(&request, &jobs.limits)?;
    if let Some(key) = idempotency_key(&headers)? {
        job = job.with_idempotency_key(key);
    }
    let queue = jobs.queue.clone();
    let submitted = blocking(move || queue.submit(job)).await?;
    let mut record = submitted.job;
    if wait > 0.0 && !record.state.is_terminal() {
        let (queue, id) = (jobs.queue.clone(), record.id.clone());
        record =
            blocking(move || queue.wait(&id, std::time::Duration::from_secs_f64(wait))).await?;
    }
    let mut response = if record.state.is_terminal() {
        let result = finished_result(&jobs, &record).await?;
        (
            StatusCode::OK,
            Json(JobWithResult {
                job: Job::from(&record),
                result,
            }),
        )
            .into_response()
    } else {
        (StatusCode::ACCEPTED, Json(Job::from(&record))).into_response()
    };
    if let Ok(location) = HeaderValue::from_str(&format!("/jobs/{}", record.id)) {
        response.headers_mut().insert(header::LOCATION, location);
    }
    if !submitted.created {
        response
            .headers_mut()
            .insert("idempotent-replayed", HeaderValue::from_static("true"));
    }
    Ok(response)
}

async fn finished_result(
    jobs: &JobsState,
    record: &JobRecord,
) -> Result<Option<serde_json::Value>, ApiError> {
    if record.state != JobState::Succeeded {
        return Ok(None);
    }
    let (queue, id) = (jobs.queue.clone(), record.id.clone());
    Ok(Some(blocking(move || queue.result(&id)).await?.result))
}

fn check_json_content_type(headers: &HeaderMap) -> Result<(), ApiError> {
    match headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
    {
        None => Ok(()),
        Some(ct)
            if ct
                .trim_start()
                .to_ascii_lowercase()
                .starts_with("application/json") =>
        {
            Ok(())
        }
        Some(ct) => Err(ApiError::UnsupportedMediaType(format!(
            "the body must be application/json, got {ct}"
        ))),
    }
}

/// The body as a [`SolveRequest`]; a 400 names the field that is wrong (serde's path). No body
/// and a JSON `null` are the empty request, as null counts as absent throughout the job bodies
/// (the sweep's spec says its body is optional, which a generated `Option` may send as null).
fn parse_body(body: &[u8]) -> Result<SolveRequest, ApiError> {
    if body.iter().all(u8::is_ascii_whitespace) || body.trim_ascii() == b"null" {
        return Ok(SolveRequest::default());
    }
    let mut de = serde_json::Deserializer::from_slice(body);
    let parsed: SolveRequest = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." {
            "body".to_string()
        } else {
            path
        };
        ApiError::bad_request(field, format!("invalid request body: {}", e.inner()))
    })?;
    de.end()
        .map_err(|e| ApiError::bad_request("body", format!("invalid request body: {e}")))?;
    Ok(parsed)
}

fn idempotency_key(headers: &HeaderMap) -> Result<Option<String>, ApiError> {
    let Some(value) = headers.get("idempotency-key") else {
        return Ok(None);
    };
    let text = value.to_str().ok().filter(|t| {
        !t.is_empty() && t.len() <= 255 && t.bytes().all(|b| (0x21..=0x7e).contains(&b))
    });
    text.map(|t| Some(t.to_string())).ok_or_else(|| {
        ApiError::bad_request(
            "Idempotency-Key",
            "the key must be 1–255 visible ASCII characters",
        )
    })
}

async fn blocking<T: Send + 'static>(
    f: impl FnOnce() -> Result<T, JobError> + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(f)
        .await
        .map_err(ApiError::internal)?
        .map_err(ApiError::from)
}

/// Query of `GET /jobs`.
#[derive(Debug, IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)]
pub struct ListParams {
    /// Only jobs in this state.
    #[param(inline)]
    state: Option<StateName>,
    /// Only jobs of this kind.
    #[param(inline)]
    kind: Option<KindName>,
    /// Page size, 1–500 (default 50).
    #[param(minimum = 1, maximum = 500)]
    limit: Option<u32>,
    /// `next_cursor` of the previous page.
    #[param(pattern = "^[1-9][0-9]{0,17}$")]
    cursor: Option<String>,
}

/// One page of jobs, newest first.
#[derive(Debug, Serialize, ToSchema)]
pub struct JobList {
    pub jobs: Vec<Job>,
    /// Pass as `cursor` for the next page; absent on the last.
    pub next_cursor: Option<String>,
}

/// List jobs
#[utoipa::path(get, path = "/jobs", tag = "jobs", security(("api_key" = [])), params(ListParams),
    responses(
        (status = 401, description = "API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)", body = Problem, content_type = "application/problem+json"),
        (status = 200, description = "A page of jobs, newest first", body = JobList),
        (status = 400, description = "Bad filter, limit or cursor", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn list_jobs(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Json<JobList>, ApiError> {
    let params = QueryParams::parse(raw.as_deref(), &["state", "kind", "limit", "cursor"])?;
    let states = ["queued", "running", "succeeded", "failed", "cancelled"];
    let state_filter = params
        .choice("state", &states)?
        .map(|s| s.parse::<JobState>().expect("listed names parse"));
    let kind = params.choice("kind", &kind_names())?.map(|k| {
        k.parse::<JobKind>()
            .expect("registered kind names are valid")
    });
    let limit = match params.number("limit")? {
        None => 50,
        Some(l) if l.fract() == 0.0 && (1.0..=MAX_LIST_LIMIT as f64).contains(&l) => l as usize,
        Some(l) => {
            return Err(ApiError::bad_request(
                "limit",
                format!("limit is an integer 1–{MAX_LIST_LIMIT}, got {l}"),
            ))
        }
    };
    let query = ListQuery {
        state: state_filter,
        kind,
        limit,
        cursor: params.text("cursor")?.map(str::to_string),
    };
    let queue = state.jobs()?.queue.clone();
    let page = blocking(move || queue.list(&query)).await?;
    Ok(Json(JobList {
        jobs: page.jobs.iter().map(Job::from).collect(),
        next_cursor: page.next_cursor,
    }))
}

/// A job's state and progress
#[utoipa::path(get, path = "/jobs/{id}", tag = "jobs", security(("api_key" = [])),
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 401, description = "API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)", body = Problem, content_type = "application/problem+json"),
        (status = 200, description = "The job", body = Job),
        (status = 404, description = "Unknown job", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_job(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Job>, ApiError> {
    let queue = state.jobs()?.queue.clone();
    let record = blocking(move || queue.get(&id)).await?;
    Ok(Json(Job::from(&record)))
}

/// A finished job's result
#[utoipa::path(get, path = "/jobs/{id}/result", tag = "jobs", security(("api_key" = [])),
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 401, description = "API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)", body = Problem, content_type = "application/problem+json"),
        (status = 200, description = "A solve's rows and balance, or a sweep's `{\"dataset\": id}`", body = Object),
        (status = 404, description = "Unknown job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded (yet)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_result(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<serde_json::Value>, ApiError> {
    let queue = state.jobs()?.queue.clone();
    let record = {
        let (queue, id) = (queue.clone(), id.clone());
        blocking(move || queue.get(&id)).await?
    };
    if record.state != JobState::Succeeded {
        let why = record
            .error
            .as_deref()
            .map(|e| format!(": {e}"))
            .unwrap_or_default();
        return Err(ApiError::Conflict(format!(
            "job {id} is {}{why}; it has no result",
            record.state.as_str()
        )));
    }
    Ok(Json(blocking(move || queue.result(&id)).await?.result))
}

/// A solve's field for ParaView
///
/// A VTK XML file, as `application/xml`; the same bytes as `text/xml` (XML's text type) with
/// `Accept: text/xml`, for clients (and generated ones) that read only text types.
#[utoipa::path(get, path = "/jobs/{id}/result.vtu", tag = "jobs", security(("api_key" = [])),
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 401, description = "API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)", body = Problem, content_type = "application/problem+json"),
        (status = 200, description = "VTK XML unstructured grid: displacement, von Mises, rod forces", content(
            (String = "application/xml"),
            (String = "text/xml"),
        )),
        (status = 404, description = "Unknown job, or a job without a field (sweeps)", body = Problem, content_type = "application/problem+json"),
        (status = 406, description = "The Accept header allows neither application/xml nor text/xml", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded (yet)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_vtu(
    State(state): State<AppState>,
    Path(id): Path<String>,
    request_headers: HeaderMap,
) -> Result<Response, ApiError> {
    let queue = state.jobs()?.queue.clone();
    let record = {
        let (queue, id) = (queue.clone(), id.clone());
        blocking(move || queue.get(&id)).await?
    };
    if record.state != JobState::Succeeded {
        return Err(ApiError::Conflict(format!(
            "job {id} is {}; it has no field",
            record.state.as_str()
        )));
    }
    let media = negotiate::choose(&request_headers, &["application/xml", "text/xml"])?;
    let name = id.clone();
    let bytes = blocking(move || queue.artifact(&id, VTU_ARTIFACT)).await?;
    let mut response = bytes.into_response();
    response
        .headers_mut()
        .insert(header::CONTENT_TYPE, negotiate::content_type(media));
    if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{name}.vtu\"")) {
        response
            .headers_mut()
            .insert(header::CONTENT_DISPOSITION, v);
    }
    Ok(response)
}

/// Cancel a job
///
/// A queued job never runs (200, cancelled); a running one stops at its next checkpoint (202,
/// `cancel_requested`); a finished one cannot be cancelled (409).
#[utoipa::path(delete, path = "/jobs/{id}", tag = "jobs", security(("api_key" = [])),
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 401, description = "API keys are configured and the request has no valid one (`WWW-Authenticate` says how to present it)", body = Problem, content_type = "application/problem+json"),
        (status = 200, description = "Cancelled", body = Job),
        (status = 202, description = "Running: it stops at its next checkpoint", body = Job),
        (status = 404, description = "Unknown job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "Already finished", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn cancel_job(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let queue = state.jobs()?.queue.clone();
    let record = {
        let (queue, id) = (queue.clone(), id.clone());
        blocking(move || queue.get(&id)).await?
    };
    if record.state.is_terminal() {
        return Err(ApiError::Conflict(format!(
            "job {id} is already {}",
            record.state.as_str()
        )));
    }
    let record = blocking(move || queue.cancel(&id)).await?;
    let status = if record.state == JobState::Cancelled {
        StatusCode::OK
    } else {
        StatusCode::ACCEPTED
    };
    Ok((status, Json(Job::from(&record))).into_response())
}
