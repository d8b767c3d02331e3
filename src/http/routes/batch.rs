//! `POST /effort/batch`: many effort questions in one request. The handler reads the body's
//! media type and the wanted answer's (JSON or CSV either way), the shared settings from the
//! query string, and leaves reading the points, every rule and every answer to `app::batch`
//! (which asks `app::effort` each point's question); the work runs on tokio's blocking pool,
//! since 100 000 points take tens of milliseconds, and the answer is streamed in chunks as it is
//! written. The rest of this file documents the route.
//!
//! Its body limit is its own (`HttpPolicy::batch_body_limit_bytes`, sized for 100 000 points),
//! applied by the middleware to [`BATCH_PATH`] alone.

use std::borrow::Cow;

use axum::body::{Body, Bytes};
use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use utoipa::openapi::schema::{ObjectBuilder, OneOfBuilder, Schema, Type};
use utoipa::openapi::{Ref, RefOr};
use utoipa::{IntoParams, PartialSchema, ToSchema};

use crate::app::batch::{
    csv_answer_in_chunks, efforts_in, read_batch, Batch, BatchInput, SettingsGiven,
};
use crate::app::effort::{parse_method, parse_sharing, parse_without};
use crate::dataset::query::Effort;
use crate::dataset::{DatasetRegistry, Method, SegmentsCache, Sharing};
use crate::http::error::{ApiError, Problem};
use crate::http::json::BatchJson;
use crate::http::negotiate;
use crate::http::params::QueryParams;
use crate::http::routes::datasets::{CSV, JSON};
use crate::http::routes::effort::MuscleName;
use crate::http::state::AppState;

/// The route's path (the middleware gives it its own body limit).
pub const BATCH_PATH: &str = "/effort/batch";

/// The query parameters the route accepts: the settings every point shares.
pub const BATCH_PARAMETERS: [&str; 6] = [
    "dataset",
    "method",
    "include_forearm",
    "extrapolate",
    "sharing",
    "without",
];

/// The settings shared by every point, as query parameters (a JSON body may give them in its
/// own fields instead; given in both, they must agree).
#[derive(Debug, IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)]
pub struct BatchQuery {
    /// Dataset id (see `/datasets`); default: the best one loaded (`fe`, else `paper`).
    #[param(min_length = 1, example = "paper")]
    dataset: Option<String>,
    /// `curve` (Eq. 4 scaled by W/150, Eq. 8) or `surface` (Eq. 12); default `curve`.
    #[param(inline)]
    method: Option<Method>,
    /// Add the forearm's own weight at the wrist (Eq. 10–11); default true.
    include_forearm: Option<bool>,
    /// Evaluate the fit outside the dataset's angle range; default false.
    extrapolate: Option<bool>,
    /// How the moment is shared, as `/effort`'s `sharing`; default `fe`.
    #[param(inline)]
    sharing: Option<Sharing>,
    /// Muscles left out of the sharing, as `/effort`'s `without`.
    #[param(example = "brachioradialis")]
    without: Option<String>,
}

/// A batch as a JSON body.
//
// Documentation only: the body is read by `app::batch::read_json`, leniently per point (a bad
// point is that point's error) and strictly for the fields here. Optional fields are plain
// types with `serde(default)`, so the schema says "may be absent" rather than "may be null".
#[derive(Debug, ToSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
pub struct BatchBody {
    /// Dataset id (see `/datasets`); default: the best one loaded. The `dataset` query
    /// parameter, when also given, must be the same (so for every setting here).
    #[schema(min_length = 1, example = "paper")]
    #[serde(default)]
    dataset: String,
    /// `curve` (Eq. 4 scaled by W/150, Eq. 8) or `surface` (Eq. 12).
    #[schema(default = "curve")]
    #[serde(default)]
    method: Method,
    /// Add the forearm's own weight as W_s' = m·g·a/b at the wrist (Eq. 10–11).
    #[schema(default = true)]
    #[serde(default)]
    include_forearm: bool,
    /// Evaluate the fit outside the dataset's angle range.
    #[schema(default = false)]
    #[serde(default)]
    extrapolate: bool,
    /// How the moment is shared among the group's muscles, as `/effort`'s `sharing`.
    #[schema(default = "fe")]
    #[serde(default)]
    sharing: Sharing,
    /// Muscles left out of the sharing, comma-separated, as `/effort`'s `without`.
    #[schema(example = "brachioradialis")]
    #[serde(default)]
    without: String,
    /// The points, answered in this order; at most 100 000 (413 beyond).
    #[schema(max_items = 100000)]
    points: Vec<BatchPoint>,
}

/// One question of a batch: `/effort`'s muscle, angle and load. Exactly one of `angle` and
/// `flexion_deg`, exactly one of `load` and `mass_kg`, and without `extrapolate` an angle in the
/// dataset's range (44–164° for the built-in datasets): the server checks these per point, and
/// a point that breaks one gets `{"error": <problem>}` in its place while the others are
/// answered. So does a point with a field of the wrong type or an unknown field.
#[derive(Debug, ToSchema)]
#[allow(dead_code)]
pub struct BatchPoint {
    muscle: MuscleName,
    /// Aperture angle in degrees (180 = fully extended, 44 = strongly flexed).
    #[schema(minimum = 0.0, maximum = 180.0, example = 119.0)]
    #[serde(default)]
    angle: f64,
    /// Flexion in degrees (0 = fully extended; OpenSim's `r_elbow_flex`): aperture = 180 −
    /// flexion_deg.
    #[schema(minimum = 0.0, maximum = 180.0)]
    #[serde(default)]
    flexion_deg: f64,
    /// External vertical load at the wrist in N (down for flexors, up for extensors).
    #[schema(minimum = 0.0, maximum = 10000.0, example = 235.0)]
    #[serde(default)]
    load: f64,
    /// The load as a mass in kg held at the wrist (converted with g = 9.81 m/s²).
    #[schema(minimum = 0.0, maximum = 1000.0)]
    #[serde(default)]
    mass_kg: f64,
    /// The client's name for the point (a frame number or a string), echoed as text in its
    /// answer.
    #[schema(example = "frame-0001")]
    #[serde(default)]
    id: String,
}

/// A batch's JSON answer: one entry per point, in the points' order.
#[derive(Debug, ToSchema)]
#[allow(dead_code)]
pub struct BatchResponse {
    results: Vec<BatchResult>,
}

/// One point's answer: `/effort`'s answer for it — one muscle's effort, or `{"results": [...]}`
/// with one effort per member for a group (`flexors`, `extensors`, `all`) — or
/// `{"error": <problem>}` with the problem `/effort` would answer for the same question. Each is
/// led by the point's `id` when it had one.
#[derive(Debug)]
pub struct BatchResult;

impl PartialSchema for BatchResult {
    fn schema() -> RefOr<Schema> {
        OneOfBuilder::new()
            .description(Some(
                "One point's answer: one muscle's effort, a group's efforts, or the point's problem.",
            ))
            .item(Ref::from_schema_name("BatchEffort"))
            .item(Ref::from_schema_name("BatchGroupEfforts"))
            .item(Ref::from_schema_name("BatchPointError"))
            .into()
    }
}

impl ToSchema for BatchResult {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("BatchResult")
    }

    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        schemas.push(("BatchEffort".into(), batch_effort_schema()));
        schemas.push(("BatchGroupEfforts".into(), BatchGroupEfforts::schema()));
        schemas.push(("BatchPointError".into(), BatchPointError::schema()));
        schemas.push((Effort::name().into_owned(), Effort::schema()));
        schemas.push((Problem::name().into_owned(), Problem::schema()));
        Effort::schemas(schemas);
        BatchGroupEfforts::schemas(schemas);
        BatchPointError::schemas(schemas);
    }
}

/// One muscle's answer in a batch: `Effort`'s fields (stated in full, not as an `allOf`, which
/// client generators merge badly), led by the point's `id`.
fn batch_effort_schema() -> RefOr<Schema> {
    let mut schema = Effort::schema();
    if let RefOr::T(Schema::Object(object)) = &mut schema {
        object.description =
            Some("One muscle's effort (as `/effort` answers it), with the point's id.".into());
        object.properties.insert("id".into(), point_id_schema());
    }
    schema
}

fn point_id_schema() -> RefOr<Schema> {
    ObjectBuilder::new()
        .schema_type(Type::String)
        .description(Some(
            "The point's `id`, when it had one (a number is echoed as text).",
        ))
        .into()
}

/// A group's answer in a batch.
#[derive(Debug, ToSchema)]
#[allow(dead_code)]
pub struct BatchGroupEfforts {
    /// The point's `id`, when it had one (a number is echoed as text).
    #[serde(default)]
    id: String,
    /// One effort per member of the group that the dataset has.
    results: Vec<Effort>,
}

/// A point that could not be answered; the others were.
#[derive(Debug, ToSchema)]
#[allow(dead_code)]
pub struct BatchPointError {
    /// The point's `id`, when it had one (a number is echoed as text).
    #[serde(default)]
    id: String,
    /// The problem `/effort` would answer for this point's question (its `status` is what
    /// `/effort` would have answered; the batch itself is 200).
    error: Problem,
}

/// Efforts of many points in one request
///
/// Motion-capture frames, a recorded task: every point is `/effort`'s question (muscle, angle or
/// flexion, load or mass), answered in order with exactly `/effort`'s answer, or with its own
/// problem — one bad point never fails the batch. The dataset, method, `include_forearm` and
/// `extrapolate` are shared by all points (query parameters, or fields of a JSON body). Up to
/// 100 000 points per request (413 beyond, and for a body over the route's size limit, by
/// default 32 000 000 bytes).
///
/// Bodies: `application/json` (`BatchBody`) or `text/csv` with a header row naming the columns
/// — `muscle`, `angle` or `flexion_deg`, `load` or `mass_kg`, optionally `id` — and one point a
/// row (an empty cell is a value left out). Answers: `application/json` (`BatchResponse`), or
/// `text/csv` when the `Accept` header lists it before JSON.
#[utoipa::path(
    post,
    path = "/effort/batch",
    tag = "effort",
    params(BatchQuery),
    request_body(
        description = "The points, as JSON or as CSV.",
        content(
            (BatchBody = "application/json"),
            (String = "text/csv", example = json!("muscle,angle,load,id\nlong_biceps,119,235,frame-1\nflexors,94,150,frame-2\n")),
        )
    ),
    responses(
        (status = 200, description = "One answer per point, in order. As CSV: one row per point and muscle (a group's point has a row per member), columns point (the point's 0-based index), id, muscle, group, angle_deg, flexion_deg, load_n, wrist_equivalent_load_n, elbow_moment_nm (empty where the dataset has no geometry), effort_n, ci95_low_n, ci95_high_n, pi95_low_n, pi95_high_n, fmax_n, utilization, method, sharing, activation (empty outside `static_optimization`), extrapolated, slack, dataset, error; a point without an answer has one row with its muscle as given and the problem's detail in `error`. Forces in N, angles in degrees (aperture), numbers in shortest round-trip form.", content(
            (BatchResponse = "application/json"),
            (String = "text/csv"),
        )),
        (status = 400, description = "The body cannot be read (not JSON, an unknown top-level field, a CSV header without the columns it needs), or a query parameter is malformed or a setting is given differently in the query and in the body", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown dataset; `valid` lists the ids", body = Problem, content_type = "application/problem+json"),
        (status = 406, description = "The `Accept` header allows neither JSON nor CSV", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "More than 100 000 points, or a body over the route's size limit; the detail states the limit", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "The body is neither application/json nor text/csv", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "No dataset loaded yet", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn post_effort_batch(
    State(state): State<AppState>,
    uri: Uri,
    headers: HeaderMap,
    body: Body,
) -> Result<Response, ApiError> {
    let format = BodyFormat::of(&headers)?;
    let csv = wants_csv(&headers)?;
    let query = settings_in_query(uri.query())?;
    // The middleware's `Limited` body enforces the route's limit; a bare 413 here is turned
    // into the problem that states it.
    let bytes = match axum::body::to_bytes(body, usize::MAX).await {
        Ok(bytes) => bytes,
        Err(err) if is_length_limit(&err) => {
            return Ok(StatusCode::PAYLOAD_TOO_LARGE.into_response())
        }
        Err(err) => {
            return Err(ApiError::bad_request(
                "body",
                format!("cannot read the request body: {err}"),
            ))
        }
    };
    let (registry, cache) = (state.registry.clone(), state.fe_cache.clone());
    let (head_tx, head_rx) = tokio::sync::oneshot::channel();
    let (chunk_tx, chunk_rx) = tokio::sync::mpsc::channel(CHUNKS_IN_FLIGHT);
    tokio::task::spawn_blocking(move || {
        let sources = Sources {
            registry: &registry,
            cache: &cache,
        };
        answer(sources, format, query, &bytes, csv, head_tx, chunk_tx)
    });
    // The status is known once the batch is read (what all its points share is checked); the
    // answer follows as it is written.
    match head_rx.await {
        Ok(Ok(content_type)) => {
            let body = Body::new(ChunkBody(chunk_rx));
            Ok(([(header::CONTENT_TYPE, content_type)], body).into_response())
        }
        Ok(Err(err)) => Err(err),
        Err(_) => Err(ApiError::internal(AnswerTaskEnded)),
    }
}

/// Bytes of one chunk of the streamed answer: large enough that sending costs nothing beside
/// writing, small enough that a batch's answer never sits whole in memory (54 MB for 100 000
/// single-muscle points in JSON) and its pages are reused rather than faulted in afresh.
const CHUNK_BYTES: usize = 256 * 1024;

/// Chunks written ahead of the client (back-pressure beyond them).
const CHUNKS_IN_FLIGHT: usize = 4;

/// The blocking task ended without saying whether the batch reads (it panicked).
#[derive(Debug, thiserror::Error)]
#[error("the batch's task ended before answering")]
struct AnswerTaskEnded;

/// The answer's body: the chunks the blocking task sends, in order, until it drops its sender.
struct ChunkBody(tokio::sync::mpsc::Receiver<Bytes>);

impl http_body::Body for ChunkBody {
    type Data = Bytes;
    type Error = std::convert::Infallible;

    fn poll_frame(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<Option<Result<http_body::Frame<Bytes>, Self::Error>>> {
        self.0
            .poll_recv(cx)
            .map(|chunk| chunk.map(|bytes| Ok(http_body::Frame::data(bytes))))
    }
}

/// The body's media type.
#[derive(Debug, Clone, Copy, PartialEq)]
enum BodyFormat {
    Json,
    Csv,
}

impl BodyFormat {
    /// JSON when no `Content-Type` is given.
    fn of(headers: &HeaderMap) -> Result<Self, ApiError> {
        let Some(content_type) = headers
            .get(header::CONTENT_TYPE)
            .and_then(|v| v.to_str().ok())
        else {
            return Ok(Self::Json);
        };
        let media = content_type.trim_start().to_ascii_lowercase();
        if media.starts_with("application/json") {
            Ok(Self::Json)
        } else if media.starts_with("text/csv") {
            Ok(Self::Csv)
        } else {
            Err(ApiError::UnsupportedMediaType(format!(
                "the body must be application/json or text/csv, got {content_type}"
            )))
        }
    }
}

/// CSV or JSON by the `Accept` header and its q-values (`text/*` means CSV); 406 for an
/// `Accept` that allows neither.
fn wants_csv(headers: &HeaderMap) -> Result<bool, ApiError> {
    Ok(negotiate::choose(headers, &[JSON, CSV])? == CSV)
}

/// The settings the query string gives.
fn settings_in_query(raw: Option<&str>) -> Result<SettingsGiven, ApiError> {
    let params = QueryParams::parse(raw, &BATCH_PARAMETERS)?;
    Ok(SettingsGiven {
        dataset: params.text("dataset")?.map(str::to_string),
        method: params.text("method")?.map(parse_method).transpose()?,
        include_forearm: params.boolean("include_forearm")?,
        extrapolate: params.boolean("extrapolate")?,
        sharing: params.text("sharing")?.map(parse_sharing).transpose()?,
        without: params.list("without").map(parse_without).transpose()?,
    })
}

fn is_length_limit(err: &axum::Error) -> bool {
    let mut source: Option<&(dyn std::error::Error + 'static)> = Some(err);
    while let Some(e) = source {
        if e.is::<http_body_util::LengthLimitError>() {
            return true;
        }
        source = e.source();
    }
    false
}

/// Where a batch's answers come from: the datasets, and the FE's condensed segments.
#[derive(Clone, Copy)]
struct Sources<'a> {
    registry: &'a DatasetRegistry,
    cache: &'a SegmentsCache,
}

/// Reads, answers and writes the batch (on the blocking pool): `app::batch`'s use case, the
/// one `elbow-effort batch` calls. Whether the batch reads goes to `head` (with the answer's
/// media type), then the answer to `chunks`, CSV or JSON with each point's problem; a client
/// that hangs up stops the work.
fn answer(
    sources: Sources<'_>,
    format: BodyFormat,
    query: SettingsGiven,
    body: &[u8],
    csv: bool,
    head: tokio::sync::oneshot::Sender<Result<HeaderValue, ApiError>>,
    chunks: tokio::sync::mpsc::Sender<Bytes>,
) {
    let body = match format {
        BodyFormat::Json => BatchInput::Json(body),
        BodyFormat::Csv => BatchInput::Csv(body),
    };
    let batch = match read_batch(sources.registry, query, body)
        .and_then(|batch| batch.with_fe_cache(sources.cache))
    {
        Ok(batch) => batch,
        Err(err) => {
            let _ = head.send(Err(err.into()));
            return;
        }
    };
    let (dataset, method) = (batch.dataset_id().to_string(), batch.method());
    let content_type = HeaderValue::from_static(if csv {
        "text/csv; charset=utf-8"
    } else {
        "application/json"
    });
    if head.send(Ok(content_type)).is_err() {
        return;
    }
    let send = |chunk: Vec<u8>| chunks.blocking_send(Bytes::from(chunk)).is_ok();
    let efforts = if csv {
        csv_answer_in_chunks(batch, CHUNK_BYTES, |text| send(text.into_bytes()))
    } else {
        json_answer_in_chunks(batch, send)
    };
    crate::http::telemetry::count_efforts(&dataset, method.name(), efforts);
}

/// The JSON answer, `{"results": [...]}`, in chunks of about [`CHUNK_BYTES`]; returns the
/// efforts written.
fn json_answer_in_chunks(batch: Batch<'_>, mut send: impl FnMut(Vec<u8>) -> bool) -> usize {
    let mut efforts = 0;
    let mut out = BatchJson::for_chunks(CHUNK_BYTES);
    for (point, outcome) in batch.answers() {
        efforts += efforts_in(&outcome);
        let answer = outcome.map_err(|err| ApiError::from(err).to_problem());
        if let Err(err) = out.push(point.id.as_deref(), answer.as_ref()) {
            // Every field serialises; should one not, the answer ends here, cut short.
            tracing::error!(detail = %err, "cannot serialize a batch answer");
            return efforts;
        }
        if let Some(chunk) = out.take_chunk(CHUNK_BYTES) {
            if !send(chunk) {
                return efforts;
            }
        }
    }
    send(out.finish());
    efforts
}
