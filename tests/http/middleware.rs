//! The edge stack: request ids, panics, body limits, overload, compression, CORS and metrics.

use std::time::Duration;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use axum::routing::{get, post};
use axum::Router;

use elbow_effort::http::middleware::{wrap, HttpPolicy};

use crate::common::{self, app, send};

#[tokio::test]
async fn every_response_carries_a_request_id_and_a_given_one_is_propagated() {
    let app = app();
    let response = tower::ServiceExt::oneshot(
        app.clone(),
        Request::get("/healthz").body(Body::empty()).unwrap(),
    )
    .await
    .unwrap();
    let generated = response.headers()["x-request-id"]
        .to_str()
        .unwrap()
        .to_string();
    assert_eq!(generated.len(), 36, "a UUID: {generated}");
    let response = tower::ServiceExt::oneshot(
        app,
        Request::get("/healthz")
            .header("x-request-id", "trace-me-42")
            .body(Body::empty())
            .unwrap(),
    )
    .await
    .unwrap();
    assert_eq!(response.headers()["x-request-id"], "trace-me-42");
}

#[tokio::test]
async fn a_panicking_handler_answers_a_problem_500_and_the_service_survives() {
    let inner = Router::new()
        .route(
            "/boom",
            get(|| async { panic!("deliberate") as &'static str }),
        )
        .route("/fine", get(|| async { "fine" }));
    let app = wrap(inner, &HttpPolicy::default());
    let reply = send(&app, Request::get("/boom").body(Body::empty()).unwrap()).await;
    assert_eq!(reply.status, StatusCode::INTERNAL_SERVER_ERROR);
    assert_eq!(reply.content_type, "application/problem+json");
    assert!(
        !reply.text().contains("deliberate"),
        "panic details stay in the log"
    );
    let reply = send(&app, Request::get("/fine").body(Body::empty()).unwrap()).await;
    assert_eq!(reply.status, StatusCode::OK);
}

#[tokio::test]
async fn an_oversized_body_is_a_413_problem() {
    let inner = Router::new().route("/echo", post(|body: String| async move { body }));
    let policy = HttpPolicy {
        body_limit_bytes: 16,
        ..HttpPolicy::default()
    };
    let app = wrap(inner, &policy);
    let reply = send(
        &app,
        Request::post("/echo")
            .body(Body::from(vec![b'x'; 64]))
            .unwrap(),
    )
    .await;
    assert_eq!(reply.status, StatusCode::PAYLOAD_TOO_LARGE);
    assert_eq!(reply.content_type, "application/problem+json");
    assert_eq!(reply.json()["status"], 413);
}

#[tokio::test]
async fn a_slow_request_times_out_with_a_503_problem() {
    let inner = Router::new().route(
        "/slow",
        get(|| async {
            tokio::time::sleep(Duration::from_secs(5)).await;
            "late"
        }),
    );
    let policy = HttpPolicy {
        request_timeout: Duration::from_millis(50),
        ..HttpPolicy::default()
    };
    let before = refused("timeout");
    let reply = send(
        &wrap(inner, &policy),
        Request::get("/slow").body(Body::empty()).unwrap(),
    )
    .await;
    assert_eq!(reply.status, StatusCode::SERVICE_UNAVAILABLE);
    assert_eq!(reply.content_type, "application/problem+json");
    // The route's metrics never saw it finish; the refusal counter did (other tests may add
    // to it concurrently: a lower bound).
    assert!(refused("timeout") - before >= 1.0);
}

/// The process's `elbow_effort_http_requests_refused_total` for `reason`.
fn refused(reason: &str) -> f64 {
    let text = elbow_effort::http::telemetry::handle().render();
    sample(
        &text,
        &format!(r#"elbow_effort_http_requests_refused_total{{reason="{reason}"}}"#),
    )
}

#[tokio::test]
async fn requests_beyond_the_concurrency_limit_are_shed_with_retry_after() {
    let (entered_tx, mut entered_rx) = tokio::sync::mpsc::channel::<()>(1);
    let release = std::sync::Arc::new(tokio::sync::Notify::new());
    let gate = release.clone();
    let inner = Router::new().route(
        "/hold",
        get(move || {
            let entered = entered_tx.clone();
            let gate = gate.clone();
            async move {
                let _ = entered.send(()).await;
                gate.notified().await;
                "released"
            }
        }),
    );
    let policy = HttpPolicy {
        concurrency_limit: 1,
        ..HttpPolicy::default()
    };
    let app = wrap(inner, &policy);
    let first = tokio::spawn({
        let app = app.clone();
        async move { send(&app, Request::get("/hold").body(Body::empty()).unwrap()).await }
    });
    entered_rx.recv().await.unwrap();
    let before = refused("overload");
    let shed = send(&app, Request::get("/hold").body(Body::empty()).unwrap()).await;
    assert_eq!(shed.status, StatusCode::SERVICE_UNAVAILABLE);
    assert_eq!(shed.content_type, "application/problem+json");
    assert!(refused("overload") - before >= 1.0);
    release.notify_one();
    assert_eq!(first.await.unwrap().status, StatusCode::OK);
}

#[tokio::test]
async fn large_bodies_are_compressed_when_the_client_accepts_gzip() {
    let response = tower::ServiceExt::oneshot(
        app(),
        Request::get("/datasets/paper/coefficients")
            .header("accept-encoding", "gzip")
            .body(Body::empty())
            .unwrap(),
    )
    .await
    .unwrap();
    assert_eq!(response.headers()["content-encoding"], "gzip");
}

#[tokio::test]
async fn cors_allows_configured_origins_only() {
    let inner = Router::new().route("/x", get(|| async { "x" }));
    let policy = HttpPolicy {
        cors_origins: vec!["https://tools.example".into()],
        ..HttpPolicy::default()
    };
    let app = wrap(inner, &policy);
    let allowed = tower::ServiceExt::oneshot(
        app.clone(),
        Request::get("/x")
            .header("origin", "https://tools.example")
            .body(Body::empty())
            .unwrap(),
    )
    .await
    .unwrap();
    assert_eq!(
        allowed.headers()["access-control-allow-origin"],
        "https://tools.example"
    );
    let other = tower::ServiceExt::oneshot(
        app,
        Request::get("/x")
            .header("origin", "https://evil.example")
            .body(Body::empty())
            .unwrap(),
    )
    .await
    .unwrap();
    assert!(other.headers().get("access-control-allow-origin").is_none());
}

/// The value of the sample line that starts with `prefix`; a counter not yet created is 0.
fn sample(text: &str, prefix: &str) -> f64 {
    common::metric_sample(text, prefix).unwrap_or(0.0)
}

#[tokio::test]
async fn metrics_parse_as_prometheus_text_and_counters_move_with_traffic() {
    let app = app();
    let scrape = |app: Router| async move { common::get(&app, "/metrics").await.text() };
    let route = r#"elbow_effort_http_requests_total{route="/effort",method="GET",status="200"}"#;
    let efforts = r#"elbow_effort_effort_evaluations_total{dataset="paper",method="curve"}"#;
    let before = scrape(app.clone()).await;
    for _ in 0..3 {
        let r = common::get(&app, "/effort?muscle=all&angle=90&load=50&dataset=paper").await;
        assert_eq!(r.status, StatusCode::OK);
    }
    let after = scrape(app.clone()).await;
    // Other tests in this binary may add traffic concurrently, so the deltas are lower bounds.
    assert!(
        sample(&after, route) - sample(&before, route) >= 3.0,
        "{after}"
    );
    assert!(sample(&after, efforts) - sample(&before, efforts) >= 15.0);
    // Every non-comment line is `name{labels} value` with a numeric value.
    for line in after
        .lines()
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
    {
        let value = line.rsplit(' ').next().unwrap();
        assert!(value.parse::<f64>().is_ok(), "not a sample: {line}");
        let name = line.split(['{', ' ']).next().unwrap();
        assert!(
            name.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':'),
            "{line}"
        );
    }
    assert!(
        after.contains("# TYPE elbow_effort_http_request_duration_seconds histogram"),
        "{after}"
    );
}

/// Without configured origins there is no CORS layer: no CORS headers, no `Vary` on `Origin`.
#[tokio::test]
async fn no_cors_headers_unless_origins_are_configured() {
    let inner = Router::new().route("/x", get(|| async { "x" }));
    let reply = tower::ServiceExt::oneshot(
        wrap(inner, &HttpPolicy::default()),
        Request::get("/x")
            .header("origin", "https://tools.example")
            .body(Body::empty())
            .unwrap(),
    )
    .await
    .unwrap();
    assert_eq!(reply.status(), StatusCode::OK);
    assert!(reply.headers().get("access-control-allow-origin").is_none());
    let vary: Vec<&str> = reply
        .headers()
        .get_all("vary")
        .iter()
        .filter_map(|v| v.to_str().ok())
        .collect();
    assert!(!vary.iter().any(|v| v.contains("origin")), "{vary:?}");
}

/// Methods are metric labels only by their standard names: invented ones are all `other`, so a
/// client cannot create series without bound.
#[tokio::test]
async fn invented_methods_share_one_metric_label() {
    let app = app();
    for method in ["FROBNICATE", "XYZZY"] {
        let reply = common::send(
            &app,
            Request::builder()
                .method(method)
                .uri("/healthz")
                .body(Body::empty())
                .unwrap(),
        )
        .await;
        assert_eq!(reply.status, StatusCode::METHOD_NOT_ALLOWED);
    }
    let text = common::get(&app, "/metrics").await.text();
    assert!(
        sample(
            &text,
            r#"elbow_effort_http_requests_total{route="/healthz",method="other",status="405"}"#
        ) >= 2.0,
        "{text}"
    );
    assert!(!text.contains("FROBNICATE") && !text.contains("XYZZY"));
}
