//! End to end over real sockets: the `elbow-effort` binary as a user starts it, and the router
//! served in-process on 127.0.0.1:0, both queried with an HTTP client.

use std::process::Command;

use crate::common::server::Server;

#[tokio::test]
async fn the_binary_answers_the_papers_worked_example_over_a_socket() {
    let data_dir = tempfile::tempdir().unwrap();
    let mut server = Server::start(data_dir.path(), &[]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    // The paper's §4: 235 N at 119° → long biceps 477 N, short biceps 245 N.
    for (muscle, paper) in [("long_biceps", 477.0), ("short_biceps", 245.0)] {
        let url = format!(
            "{}/effort?muscle={muscle}&angle=119&load=235&dataset=paper",
            server.base
        );
        let response = client.get(url).send().await.unwrap();
        assert_eq!(response.status(), 200);
        let body: serde_json::Value = response.json().await.unwrap();
        let effort = body["effort_n"].as_f64().unwrap();
        assert!(
            (effort - paper).abs() / paper < 0.03,
            "{muscle}: {effort} vs {paper}"
        );
    }
    let bad = client
        .get(format!(
            "{}/effort?muscle=long_biceps&angle=300&load=1",
            server.base
        ))
        .send()
        .await
        .unwrap();
    assert_eq!(bad.status(), 422);
    assert_eq!(bad.headers()["content-type"], "application/problem+json");
    let probe = Command::new(env!("CARGO_BIN_EXE_elbow-effort"))
        .args(["healthcheck", "--url", &format!("{}/healthz", server.base)])
        .status()
        .unwrap();
    assert!(
        probe.success(),
        "the container HEALTHCHECK command passes against a live server"
    );
    let status = server.terminate();
    assert!(status.success(), "graceful shutdown exits 0, got {status}");
}

#[tokio::test]
async fn the_binary_serves_every_muscle_from_the_fe_dataset_by_default() {
    let data_dir = tempfile::tempdir().unwrap();
    let server = Server::start(data_dir.path(), &[]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    let datasets: serde_json::Value = client
        .get(format!("{}/datasets", server.base))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(datasets["default"], "fe");
    let fe = datasets["datasets"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["id"] == "fe")
        .unwrap();
    assert_eq!(fe["muscles"].as_array().unwrap().len(), 7);
    for muscle in [
        "long_biceps",
        "short_biceps",
        "brachialis",
        "brachioradialis",
        "long_triceps",
        "lateral_triceps",
        "medial_triceps",
    ] {
        let body: serde_json::Value = client
            .get(format!(
                "{}/effort?muscle={muscle}&angle=104&load=150",
                server.base
            ))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        assert_eq!(body["dataset"], "fe", "{body}");
        let effort = body["effort_n"].as_f64().unwrap();
        let [lo, hi] = [
            body["ci95_n"][0].as_f64().unwrap(),
            body["ci95_n"][1].as_f64().unwrap(),
        ];
        assert!(
            effort > 0.0 && lo <= effort && effort <= hi,
            "{muscle}: {body}"
        );
    }
    // The sweep endpoint carries the table and the statics of every solve.
    let sweep: serde_json::Value = client
        .get(format!("{}/datasets/fe/sweep", server.base))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(sweep["rows"].as_array().unwrap().len(), 13 * 7);
    let balance = sweep["balance"].as_array().unwrap();
    assert_eq!(balance.len(), 26);
    for b in balance {
        let (e, m, j) = (
            b["external_moment_nmm"].as_f64().unwrap(),
            b["muscle_moment_nmm"].as_f64().unwrap(),
            b["joint_moment_nmm"].as_f64().unwrap(),
        );
        assert!(((m + j) - e).abs() < 0.005 * e.abs(), "{b}");
    }
}

#[tokio::test]
async fn the_router_serves_over_a_loopback_socket() {
    let state =
        elbow_effort::http::AppState::new(elbow_effort::app::startup::offline_registry().unwrap());
    state.mark_ready();
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let base = format!("http://{}", listener.local_addr().unwrap());
    tokio::spawn(async move { axum::serve(listener, elbow_effort::http::router(state)).await });
    let client = reqwest::Client::new();
    let body: serde_json::Value = client
        .get(format!(
            "{base}/effort?muscle=extensors&angle=119&load=235&dataset=paper"
        ))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let results = body["results"].as_array().unwrap();
    assert_eq!(results.len(), 3);
    // The paper's §4 gives 438 N for the long triceps (its surface); our curve must be within 3%.
    let long = results
        .iter()
        .find(|r| r["muscle"] == "long_triceps")
        .unwrap();
    let effort = long["effort_n"].as_f64().unwrap();
    assert!((effort - 438.0).abs() / 438.0 < 0.03, "{effort}");
    let csv = client
        .get(format!("{base}/datasets/paper/sweep"))
        .header("accept", "text/csv")
        .send()
        .await
        .unwrap();
    assert!(csv.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/csv"));
}
