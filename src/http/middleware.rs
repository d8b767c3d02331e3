//! The tower stack around the router: panic catching, request ids, tracing spans, load shedding
//! with a concurrency limit, a request timeout, a body size limit (one for every route, and a
//! larger one for `POST /effort/batch` alone), compression, caching headers, API keys and CORS — and a last step that turns
//! any bare error status (a timeout, an oversized body, an overload) into an RFC 9457 problem,
//! so every error a client sees has a body.

use std::any::Any;
use std::time::{Duration, Instant};

use axum::error_handling::HandleErrorLayer;
use axum::extract::Request;
use axum::http::{header, HeaderName, HeaderValue, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use axum::{BoxError, Router};
use http_body_util::Limited;
use tower::ServiceBuilder;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::compression::CompressionLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::TraceLayer;

use super::error::{problem_response, ApiError, Problem, PROBLEM_JSON};
use super::routes::batch::BATCH_PATH;
use super::telemetry::method_label;
use super::timeout::RequestTimeoutLayer;
use crate::app::batch::BATCH_BODY_LIMIT_BYTES;

/// Limits and policies of the HTTP edge.
#[derive(Debug, Clone)]
pub struct HttpPolicy {
    /// Longest a request may take before it is answered 503.
    pub request_timeout: Duration,
    /// Largest request body accepted (413 beyond), on every route but the batch route.
    pub body_limit_bytes: usize,
    /// Largest body of `POST /effort/batch` (413 beyond): sized for its 100 000 points.
    pub batch_body_limit_bytes: usize,
    /// Requests served at once; beyond it, new ones are shed with 503 at once.
    pub concurrency_limit: usize,
    /// Origins allowed by CORS; empty = no CORS headers; "*" = any origin.
    pub cors_origins: Vec<String>,
    /// API keys and what they protect; `None`: every route open.
    pub auth: Option<super::auth::AuthPolicy>,
}

impl Default for HttpPolicy {
    fn default() -> Self {
        Self {
            request_timeout: Duration::from_secs(90),
            body_limit_bytes: 1 << 20,
            batch_body_limit_bytes: BATCH_BODY_LIMIT_BYTES,
            concurrency_limit: 1024,
            cors_origins: Vec::new(),
            auth: None,
        }
    }
}

const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// Wraps the routed service in the whole stack; the result is again a `Router`, so tests keep
/// driving it with `oneshot`.
pub fn wrap(inner: Router, policy: &HttpPolicy) -> Router {
    let stack = ServiceBuilder::new()
        .layer(CatchPanicLayer::custom(panic_problem))
        .layer(SetRequestIdLayer::new(REQUEST_ID, MakeRequestUuid))
        .layer(
            TraceLayer::new_for_http().make_span_with(|request: &Request| {
                let id = request
                    .headers()
                    .get(REQUEST_ID)
                    .and_then(|v| v.to_str().ok())
                    .unwrap_or("-");
                // DEBUG: a span per request at INFO (the default filter) cost more than the
                // effort computation. Server errors get their own ERROR line with the request's
                // identity (`problem_for_bare_errors`), so the default log misses nothing.
                tracing::debug_span!("request", method = %request.method(), uri = %request.uri(), request_id = %id)
            })
            .on_failure(()),
        )
        .layer(PropagateRequestIdLayer::new(REQUEST_ID))
        // Without configured origins there is no CORS layer at all: an empty `CorsLayer` still
        // costs every response its work and three `Vary` values.
        .option_layer(cors(&policy.cors_origins))
        // Outside compression: the ETag is the hash of the bytes as sent.
        .layer(axum::middleware::from_fn(super::caching::cache_headers))
        .layer(CompressionLayer::new())
        .layer(axum::middleware::from_fn(problem_for_bare_errors))
        // Before the load shedder and the body: a request without a key costs no slot and is
        // refused before its body is read.
        .option_layer(policy.auth.clone().map(|auth| {
            axum::middleware::from_fn_with_state(std::sync::Arc::new(auth), super::auth::require_key)
        }))
        .layer(HandleErrorLayer::new(overloaded))
        .load_shed()
        .concurrency_limit(policy.concurrency_limit)
        .layer(RequestTimeoutLayer::new(
            StatusCode::SERVICE_UNAVAILABLE,
            policy.request_timeout,
        ))
        .layer(axum::middleware::from_fn_with_state(
            BodyLimits::from(policy),
            limit_body,
        ))
        .service(inner);
    Router::new().fallback_service(stack)
}

/// The body limits of [`HttpPolicy`], for the middleware that applies them.
#[derive(Debug, Clone, Copy)]
struct BodyLimits {
    default: usize,
    batch: usize,
}

impl From<&HttpPolicy> for BodyLimits {
    fn from(policy: &HttpPolicy) -> Self {
        Self {
            default: policy.body_limit_bytes,
            batch: policy.batch_body_limit_bytes,
        }
    }
}

/// tower-http's body limit, with the limit chosen by route: a `Content-Length` above it is
/// refused at once, a body that grows past it while read fails (the handler answers 413). Either
/// way the 413 becomes a problem that states the limit.
async fn limit_body(
    axum::extract::State(limits): axum::extract::State<BodyLimits>,
    request: Request,
    next: Next,
) -> Response {
    let path_is_batch = request.uri().path() == BATCH_PATH;
    let limit = if path_is_batch {
        limits.batch
    } else {
        limits.default
    };
    let too_large = || {
        let route = if path_is_batch {
            " on POST /effort/batch"
        } else {
            ""
        };
        ApiError::PayloadTooLarge(format!(
            "the request body exceeds the size limit of {limit} bytes{route}"
        ))
        .into_response()
    };
    let declared = request
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|n| n > limit as u64) {
        return too_large();
    }
    let request = request.map(|body| axum::body::Body::new(Limited::new(body, limit)));
    let response = next.run(request).await;
    let is_problem = response
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes().starts_with(PROBLEM_JSON.as_bytes()));
    if response.status() == StatusCode::PAYLOAD_TOO_LARGE && !is_problem {
        return too_large();
    }
    response
}

fn cors(origins: &[String]) -> Option<CorsLayer> {
    if origins.is_empty() {
        return None;
    }
    let allow = if origins.iter().any(|o| o == "*") {
        AllowOrigin::any()
    } else {
        AllowOrigin::list(origins.iter().filter_map(|o| HeaderValue::from_str(o).ok()))
    };
    Some(
        CorsLayer::new()
            .allow_origin(allow)
            .allow_methods(tower_http::cors::Any)
            .allow_headers(tower_http::cors::Any)
            .expose_headers([REQUEST_ID, header::LOCATION, header::RETRY_AFTER]),
    )
}

/// Load shedding refused the request: the service is at its concurrency limit.
async fn overloaded(err: BoxError) -> Response {
    // Shed before routing, so the per-route metrics never see it.
    super::telemetry::count_refused("overload");
    let mut response = ApiError::Overloaded(err.to_string()).into_response();
    response
        .headers_mut()
        .insert(header::RETRY_AFTER, HeaderValue::from_static("1"));
    response
}

/// A panic anywhere below becomes a logged 500 problem; the detail stays in the log.
fn panic_problem(err: Box<dyn Any + Send + 'static>) -> Response {
    let detail = err
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| err.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "unknown panic".into());
    ApiError::internal(format!("panic: {detail}")).into_response()
}

/// Error responses without a body of their own (timeouts, 413s from the body limit, axum's
/// rejections) get a problem+json body with their status; every server error is logged with
/// what identifies its request.
async fn problem_for_bare_errors(request: Request, next: Next) -> Response {
    let start = Instant::now();
    // For the log line of a 5xx: reference-counted clones, formatted only if one comes.
    let method = request.method().clone();
    let uri = request.uri().clone();
    let request_id = request.headers().get(REQUEST_ID).cloned();
    let response = next.run(request).await;
    let status = response.status();
    if status.is_server_error() {
        let request_id = request_id
            .as_ref()
            .and_then(|v| v.to_str().ok())
            .unwrap_or("-");
        let (method, path, code) = (method_label(&method), uri.path(), status.as_u16());
        let latency_ms = start.elapsed().as_secs_f64() * 1e3;
        // A 503 is the service protecting itself (overload, time limit, still starting): a
        // warning, not an error.
        if status == StatusCode::SERVICE_UNAVAILABLE {
            tracing::warn!(
                method,
                path,
                status = code,
                request_id,
                latency_ms,
                "request refused"
            );
        } else {
            tracing::error!(
                method,
                path,
                status = code,
                request_id,
                latency_ms,
                "request failed"
            );
        }
    }
    // A problem, or the page for people stating its problem in words, keeps its body.
    let has_own_body = response
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| {
            let v = v.as_bytes();
            v.starts_with(PROBLEM_JSON.as_bytes()) || v.starts_with(b"text/html")
        });
    if !(status.is_client_error() || status.is_server_error()) || has_own_body {
        return response;
    }
    let detail = match status {
        StatusCode::PAYLOAD_TOO_LARGE => "the request body exceeds the size limit".to_string(),
        StatusCode::SERVICE_UNAVAILABLE => {
            "the request took longer than the time limit".to_string()
        }
        other => other.canonical_reason().unwrap_or("error").to_string(),
    };
    let problem = Problem {
        kind: format!("urn:elbow-effort:problem:http-{}", status.as_u16()),
        title: status.canonical_reason().unwrap_or("Error").to_string(),
        status: status.as_u16(),
        detail,
        parameter: None,
        valid: None,
    };
    let mut rebuilt = problem_response(status, &problem);
    for name in [header::RETRY_AFTER, header::ALLOW, header::LOCATION] {
        if let Some(v) = response.headers().get(&name) {
            rebuilt.headers_mut().insert(name, v.clone());
        }
    }
    rebuilt
}
