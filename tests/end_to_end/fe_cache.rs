//! The cache of condensed segments across a restart: a service on a fresh data dir computes the
//! default model's segments in the background and writes them there; a second service on the
//! same data dir reads them back instead of computing (the `elbow_effort_fe_cache_computed` and
//! `elbow_effort_fe_cache_loaded` gauges say which), and answers `method=fe` with the same bytes.

use std::time::{Duration, Instant};

use crate::common::metric_sample;
use crate::common::server::Server;

/// Polls `/readyz` until it reports the default model's segments warm.
async fn warm(server: &Server, client: &reqwest::Client) {
    server.ready(client).await;
    let deadline = Instant::now() + Duration::from_secs(120);
    while Instant::now() < deadline {
        let ready: serde_json::Value = server.get_json(client, "/readyz").await;
        if ready["fe_warm"] == true {
            return;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("the default model's segments never became warm");
}

async fn gauge(server: &Server, client: &reqwest::Client, name: &str) -> f64 {
    let text = client
        .get(server.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    metric_sample(&text, &format!("{name} ")).unwrap_or_else(|| panic!("no {name} in /metrics"))
}

#[tokio::test]
async fn a_restart_on_the_same_data_dir_reads_the_segments_back_without_computing() {
    let dir = tempfile::tempdir().unwrap();
    let client = reqwest::Client::new();
    let question = "/effort?muscle=all&angle=101.5&load=80&method=fe";

    let mut first = Server::start(dir.path(), &[]);
    warm(&first, &client).await;
    assert_eq!(
        gauge(&first, &client, "elbow_effort_fe_cache_computed").await,
        1.0
    );
    assert_eq!(
        gauge(&first, &client, "elbow_effort_fe_cache_loaded").await,
        0.0
    );
    // 16 models by default (`--fe-cache-entries`).
    assert_eq!(
        gauge(&first, &client, "elbow_effort_fe_cache_capacity").await,
        16.0
    );
    let before = client.get(first.url(question)).send().await.unwrap();
    assert_eq!(before.status(), 200);
    let before = before.text().await.unwrap();
    first.terminate();
    let stored: Vec<_> = std::fs::read_dir(dir.path().join("cache"))
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with("fe-segments-"))
        .collect();
    assert_eq!(stored.len(), 1, "one entry persisted");

    // The second service is also told a cache size of its own: the gauge reports it.
    let mut second = Server::start(dir.path(), &["--fe-cache-entries", "3"]);
    warm(&second, &client).await;
    assert_eq!(
        gauge(&second, &client, "elbow_effort_fe_cache_capacity").await,
        3.0
    );
    assert_eq!(
        gauge(&second, &client, "elbow_effort_fe_cache_computed").await,
        0.0
    );
    assert_eq!(
        gauge(&second, &client, "elbow_effort_fe_cache_loaded").await,
        1.0
    );
    let after = client.get(second.url(question)).send().await.unwrap();
    assert_eq!(after.status(), 200);
    assert_eq!(
        after.text().await.unwrap(),
        before,
        "the same numbers, read back exactly"
    );
    second.terminate();
}
