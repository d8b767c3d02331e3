//! The job gauges of `/metrics` against the job store they report: queue depth and jobs by
//! state follow submissions and cancellations. One test in its own binary, because the
//! gauges are process-wide and another router's scrape would overwrite them.

mod common;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use serde_json::json;

async fn submit(app: &axum::Router, angle: f64) -> String {
    let request = Request::post("/solve")
        .header("content-type", "application/json")
        .body(Body::from(json!({"angle": angle, "h": 8.0}).to_string()))
        .unwrap();
    let reply = common::send(app, request).await;
    assert_eq!(reply.status, StatusCode::ACCEPTED, "{}", reply.text());
    reply.json()["id"].as_str().unwrap().to_string()
}

#[tokio::test]
async fn job_gauges_follow_the_store() {
    // `common::app` has a queue and no workers, so submitted jobs stay queued.
    let app = common::app();
    let ids = [
        submit(&app, 60.0).await,
        submit(&app, 90.0).await,
        submit(&app, 120.0).await,
    ];
    let cancel = Request::delete(format!("/jobs/{}", ids[1]))
        .body(Body::empty())
        .unwrap();
    assert_eq!(common::send(&app, cancel).await.status, StatusCode::OK);

    let text = common::get(&app, "/metrics").await.text();
    assert_eq!(
        common::metric_sample(&text, "elbow_effort_job_queue_depth "),
        Some(2.0),
        "{text}"
    );
    assert_eq!(
        common::metric_sample(&text, r#"elbow_effort_jobs{state="queued"}"#),
        Some(2.0)
    );
    assert_eq!(
        common::metric_sample(&text, r#"elbow_effort_jobs{state="cancelled"}"#),
        Some(1.0)
    );
    assert_eq!(
        common::metric_sample(&text, r#"elbow_effort_jobs{state="running"}"#),
        Some(0.0)
    );
    let capacity = elbow_effort::jobs::QueueConfig::default().capacity as f64;
    assert_eq!(
        common::metric_sample(&text, "elbow_effort_job_queue_capacity "),
        Some(capacity)
    );
    assert!(text.contains("# TYPE elbow_effort_jobs gauge"), "{text}");
}
