//! Shared helpers for the HTTP tests: a router over the built-in datasets, and one-shot requests;
//! [`server`] starts the real binary. Included by the `http` and `end_to_end` binaries (by
//! path, from their folders) and by `metrics_jobs.rs`.
#![allow(dead_code)]

pub mod server;

use std::sync::Arc;

use axum::body::Body;
use axum::http::{HeaderMap, Request, StatusCode};
use axum::Router;
use http_body_util::BodyExt;
use tower::ServiceExt;

use elbow_effort::app::startup::offline_registry;
use elbow_effort::http::{router, AppState};

/// The service as `serve` builds it, with the start-up datasets loaded, readiness set and a
/// job queue in a fresh directory (no workers: submitted jobs stay queued).
pub fn app() -> Router {
    let dir = tempfile::tempdir().expect("a temp dir").keep();
    let queue =
        elbow_effort::jobs::JobQueue::open_sqlite(&dir, Default::default()).expect("a job store");
    let state = AppState::new(offline_registry().expect("datasets build"))
        .with_jobs(queue, elbow_effort::app::jobs::JobLimits::default());
    state.mark_ready();
    router(state)
}

/// The service before any dataset is loaded.
pub fn app_not_ready() -> Router {
    let state = AppState::new(Arc::new(elbow_effort::dataset::DatasetRegistry::new()));
    router(state)
}

pub struct Reply {
    pub status: StatusCode,
    pub content_type: String,
    pub headers: HeaderMap,
    pub body: Vec<u8>,
}

impl Reply {
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| {
            panic!(
                "body is not JSON ({e}): {}",
                String::from_utf8_lossy(&self.body)
            )
        })
    }

    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
}

pub async fn send(app: &Router, request: Request<Body>) -> Reply {
    let response = app
        .clone()
        .oneshot(request)
        .await
        .expect("the router answers");
    let status = response.status();
    let headers = response.headers().clone();
    let content_type = response
        .headers()
        .get("content-type")
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_string();
    let body = response
        .into_body()
        .collect()
        .await
        .unwrap()
        .to_bytes()
        .to_vec();
    Reply {
        status,
        content_type,
        headers,
        body,
    }
}

pub async fn get(app: &Router, uri: &str) -> Reply {
    send(app, Request::get(uri).body(Body::empty()).unwrap()).await
}

/// The value of the Prometheus sample line that starts with `prefix` (a metric name with its
/// labels, or a bare name followed by a space), if the text has one.
pub fn metric_sample(text: &str, prefix: &str) -> Option<f64> {
    text.lines()
        .find(|l| l.starts_with(prefix))
        .and_then(|l| l.rsplit(' ').next()?.parse().ok())
}
