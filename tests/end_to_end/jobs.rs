//! Background FE re-solves through a real server process: submit, poll, results, the field,
//! cancellation, back-pressure, bad bodies, idempotency, and what survives a crash or SIGTERM.
//! Each test has its own data dir and server.

use std::time::Duration;

use serde_json::{json, Value};

use crate::common::{self, server::Server};

/// Coarse meshes keep these runs short; the physics is checked elsewhere.
const QUICK_H: f64 = 8.0;

async fn post(
    client: &reqwest::Client,
    server: &Server,
    path: &str,
    body: Value,
) -> reqwest::Response {
    client
        .post(server.url(path))
        .json(&body)
        .send()
        .await
        .unwrap()
}

fn succeeded(job: &Value) -> bool {
    job["state"] == "succeeded"
}

#[tokio::test]
async fn a_solve_is_submitted_polled_and_its_result_and_field_fetched() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(dir.path(), &["--workers", "1"]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    let response = post(
        &client,
        &server,
        "/solve",
        json!({"angle": 94, "load": 150, "direction": "both", "h": QUICK_H}),
    )
    .await;
    assert_eq!(response.status(), 202);
    let location = response.headers()["location"].to_str().unwrap().to_string();
    let job: Value = response.json().await.unwrap();
    assert_eq!(location, format!("/jobs/{}", job["id"].as_str().unwrap()));
    assert_eq!(job["kind"], "solve");
    let id = job["id"].as_str().unwrap();
    let done = server
        .poll_job(&client, id, Duration::from_secs(120), |j| {
            j["state"]
                .as_str()
                .is_some_and(|s| s != "queued" && s != "running")
        })
        .await;
    assert_eq!(done["state"], "succeeded", "{done}");
    assert_eq!(done["progress"].as_f64(), Some(1.0));
    let result: Value = server
        .get_json(&client, &format!("/jobs/{id}/result"))
        .await;
    let rows = result["rows"].as_array().unwrap();
    assert_eq!(
        rows.len(),
        7,
        "four flexors and three extensors at one angle"
    );
    for b in result["balance"].as_array().unwrap() {
        let (e, m, j) = (
            b["external_moment_nmm"].as_f64().unwrap(),
            b["muscle_moment_nmm"].as_f64().unwrap(),
            b["joint_moment_nmm"].as_f64().unwrap(),
        );
        assert!(((m + j) - e).abs() < 0.005 * e.abs(), "statics close: {b}");
        assert!(b["max_von_mises_mpa"]["ulna"].as_f64().unwrap() > 0.0);
        assert_eq!(b["joint_reaction_n"].as_array().unwrap().len(), 3);
    }
    // A finished job's result and field never change: revalidating either is a 304 with the
    // same tag and no body (as openapi.yaml declares for both).
    for path in [
        format!("/jobs/{id}/result"),
        format!("/jobs/{id}/result.vtu"),
    ] {
        let first = client.get(server.url(&path)).send().await.unwrap();
        assert_eq!(first.status(), 200, "{path}");
        assert_eq!(
            first.headers()["cache-control"],
            "private, max-age=31536000, immutable"
        );
        let tag = first.headers()["etag"].clone();
        let again = client
            .get(server.url(&path))
            .header("if-none-match", tag.clone())
            .send()
            .await
            .unwrap();
        assert_eq!(again.status(), 304, "{path}");
        assert_eq!(again.headers()["etag"], tag, "{path}");
        assert!(again.bytes().await.unwrap().is_empty(), "{path}");
    }
    // The field opens: parse the VTU and check the von Mises array against the point count.
    let vtu = client
        .get(server.url(&format!("/jobs/{id}/result.vtu")))
        .send()
        .await
        .unwrap();
    assert_eq!(vtu.status(), 200);
    assert_eq!(vtu.headers()["content-type"], "application/xml");
    let text = vtu.text().await.unwrap();
    // The same file under XML's text type, for clients that read only text types.
    let as_text = client
        .get(server.url(&format!("/jobs/{id}/result.vtu")))
        .header("accept", "text/xml")
        .send()
        .await
        .unwrap();
    assert_eq!(as_text.headers()["content-type"], "text/xml; charset=utf-8");
    assert_eq!(as_text.text().await.unwrap(), text);
    let points: usize = text
        .split("NumberOfPoints=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let array = text
        .split("Name=\"von_mises\"")
        .nth(1)
        .expect("a von_mises array");
    let values: Vec<f64> = array
        .split('>')
        .nth(1)
        .unwrap()
        .split('<')
        .next()
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(values.len(), points);
    let max = values.iter().cloned().fold(0.0, f64::max);
    assert!(
        values.iter().all(|&v| v >= 0.0) && max > 1.0 && max < 1e4,
        "von Mises range 0…{max} MPa"
    );
    // The operator sees the same job in /metrics: one succeeded solve, its run time, and
    // every FE stage it went through. This server ran this one job only.
    let metrics = client
        .get(server.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    let sample = |prefix: &str| common::metric_sample(&metrics, prefix);
    assert_eq!(
        sample(r#"elbow_effort_jobs{state="succeeded"}"#),
        Some(1.0),
        "{metrics}"
    );
    assert_eq!(sample(r#"elbow_effort_jobs{state="queued"}"#), Some(0.0));
    assert_eq!(sample("elbow_effort_job_queue_depth "), Some(0.0));
    assert_eq!(
        sample(r#"elbow_effort_job_duration_seconds_count{kind="solve"}"#),
        Some(1.0)
    );
    let run_secs = sample(r#"elbow_effort_job_duration_seconds_sum{kind="solve"}"#).unwrap();
    for stage in [
        "meshing",
        "assembling",
        "factorizing",
        "solving",
        "recovering",
    ] {
        let stage_secs = sample(&format!(
            r#"elbow_effort_fe_stage_seconds_sum{{kind="solve",stage="{stage}"}}"#
        ))
        .unwrap_or_else(|| panic!("no {stage} timing:\n{metrics}"));
        assert!(
            (0.0..=run_secs).contains(&stage_secs),
            "{stage}: {stage_secs} s of a {run_secs} s run"
        );
    }
}

#[tokio::test]
async fn a_solve_of_the_default_model_agrees_with_the_fe_dataset() {
    // One engine: the same forces as the shipped `fe` sweep at a paper angle.
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(dir.path(), &["--workers", "1"]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    let response = post(
        &client,
        &server,
        "/solve?wait=60",
        json!({"angle": 114, "load": 150}),
    )
    .await;
    assert_eq!(response.status(), 200, "finished within the wait");
    let body: Value = response.json().await.unwrap();
    assert_eq!(body["state"], "succeeded", "{body}");
    let sweep: Value = server.get_json(&client, "/datasets/fe/sweep").await;
    let mut compared = 0;
    for row in body["result"]["rows"].as_array().unwrap() {
        let reference = sweep["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["angle_deg"] == row["angle_deg"] && r["muscle"] == row["muscle"])
            .unwrap();
        let (a, b) = (
            row["force_n"].as_f64().unwrap(),
            reference["force_n"].as_f64().unwrap(),
        );
        assert!(
            (a - b).abs() <= 1e-9 * b.abs(),
            "{}: solve {a} vs fe {b}",
            row["muscle"]
        );
        compared += 1;
    }
    assert_eq!(compared, 7);
}

#[tokio::test]
async fn queued_and_running_jobs_can_be_cancelled() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(dir.path(), &["--workers", "1"]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    // A sweep fine enough to be still running when we cancel it; a second one waits behind it.
    let running: Value = post(&client, &server, "/sweeps", json!({"h": 3.0}))
        .await
        .json()
        .await
        .unwrap();
    let queued: Value = post(&client, &server, "/sweeps", json!({"h": QUICK_H}))
        .await
        .json()
        .await
        .unwrap();
    let running_id = running["id"].as_str().unwrap();
    let queued_id = queued["id"].as_str().unwrap();
    server
        .poll_job(&client, running_id, Duration::from_secs(60), |j| {
            j["state"] == "running"
        })
        .await;

    let cancelled = client
        .delete(server.url(&format!("/jobs/{queued_id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(cancelled.status(), 200);
    let cancelled: Value = cancelled.json().await.unwrap();
    assert_eq!(cancelled["state"], "cancelled");

    let stopping = client
        .delete(server.url(&format!("/jobs/{running_id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(stopping.status(), 202);
    let stopping: Value = stopping.json().await.unwrap();
    assert_eq!(stopping["cancel_requested"], true);
    let stopped = server
        .poll_job(&client, running_id, Duration::from_secs(120), |j| {
            j["state"] != "running"
        })
        .await;
    assert_eq!(stopped["state"], "cancelled", "{stopped}");
    // The queued one never ran, and a finished job cannot be cancelled again.
    let never: Value = server
        .get_json(&client, &format!("/jobs/{queued_id}"))
        .await;
    assert!(never["started_at"].is_null(), "{never}");
    let again = client
        .delete(server.url(&format!("/jobs/{queued_id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(again.status(), 409);
    let result = client
        .get(server.url(&format!("/jobs/{running_id}/result")))
        .send()
        .await
        .unwrap();
    assert_eq!(result.status(), 409);
}

#[tokio::test]
async fn a_full_queue_answers_503_with_retry_after() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(dir.path(), &["--workers", "1", "--queue-capacity", "1"]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    let first: Value = post(&client, &server, "/sweeps", json!({"h": 3.0}))
        .await
        .json()
        .await
        .unwrap();
    server
        .poll_job(
            &client,
            first["id"].as_str().unwrap(),
            Duration::from_secs(60),
            |j| j["state"] == "running",
        )
        .await;
    assert_eq!(
        post(&client, &server, "/sweeps", json!({"h": QUICK_H}))
            .await
            .status(),
        202
    );
    let full = post(
        &client,
        &server,
        "/sweeps",
        json!({"h": QUICK_H, "angles": [50, 90, 130]}),
    )
    .await;
    assert_eq!(full.status(), 503);
    let retry: u64 = full.headers()["retry-after"]
        .to_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!(retry >= 1);
    assert_eq!(full.headers()["content-type"], "application/problem+json");
}

#[tokio::test]
async fn bad_request_bodies_are_problems_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(dir.path(), &["--workers", "1"]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    let cases: Vec<(&str, Value, u16, &str)> = vec![
        ("/solve", json!({}), 400, "angle"),
        ("/solve", json!({"angle": 90, "angles": [90]}), 400, "angle"),
        ("/solve", json!({"angle": "ninety"}), 400, "angle"),
        (
            "/solve",
            json!({"angle": 90, "colour": "red"}),
            400,
            "colour",
        ),
        (
            "/solve",
            json!({"angle": 90, "direction": "sideways"}),
            400,
            "direction",
        ),
        ("/solve", json!({"angle": 200}), 422, "angle"),
        ("/solve", json!({"angle": 90, "load": -5}), 422, "load"),
        ("/solve", json!({"angle": 90, "h": 0.5}), 422, "h"),
        ("/solve", json!({"angle": 90, "h": 1.0}), 422, "h"),
        (
            "/solve",
            json!({"angle": 90, "model": {"forearm_scale": 5}}),
            422,
            "model.forearm_scale",
        ),
        (
            "/solve",
            json!({"angle": 90, "model": {"forearm_scale": 1.1, "forearm_length_mm": 280}}),
            400,
            "model.forearm_scale",
        ),
        (
            "/solve",
            json!({"angle": 90, "model": {"rod_area_mm2": 0}}),
            422,
            "model.rod_area_mm2",
        ),
        ("/sweeps", json!({"angles": [60, 120]}), 422, "angles"),
        ("/sweeps", json!({"angles": [60, 60, 120]}), 422, "angles"),
    ];
    for (path, body, status, field) in cases {
        let response = post(&client, &server, path, body.clone()).await;
        assert_eq!(response.status().as_u16(), status, "{path} {body}");
        assert_eq!(
            response.headers()["content-type"],
            "application/problem+json"
        );
        let problem: Value = response.json().await.unwrap();
        let named = problem["parameter"].as_str().unwrap_or("");
        assert!(
            named.starts_with(field),
            "{path} {body}: names {named:?}, not {field}: {problem}"
        );
    }
    // Not JSON at all.
    let raw = client
        .post(server.url("/solve"))
        .header("content-type", "application/json")
        .body("{angle: 90")
        .send()
        .await
        .unwrap();
    assert_eq!(raw.status(), 400);
    let text = client
        .post(server.url("/solve"))
        .header("content-type", "text/plain")
        .body("angle=90")
        .send()
        .await
        .unwrap();
    assert_eq!(text.status(), 415);
    // The memory limit is stated.
    let tiny: Value = post(&client, &server, "/solve", json!({"angle": 90, "h": 1.0}))
        .await
        .json()
        .await
        .unwrap();
    assert!(tiny["detail"].as_str().unwrap().contains("GiB"), "{tiny}");
}

#[tokio::test]
async fn the_same_idempotency_key_and_body_return_the_same_job() {
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(dir.path(), &["--workers", "1"]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    let send = |body: Value| {
        client
            .post(server.url("/solve"))
            .header("idempotency-key", "order-66")
            .json(&body)
            .send()
    };
    let first = send(json!({"angle": 90, "h": QUICK_H})).await.unwrap();
    assert_eq!(first.status(), 202);
    let first: Value = first.json().await.unwrap();
    // Key order and spacing do not make another request.
    let again = client
        .post(server.url("/solve"))
        .header("idempotency-key", "order-66")
        .header("content-type", "application/json")
        .body(format!("{{ \"h\": {QUICK_H},  \"angle\": 90 }}"))
        .send()
        .await
        .unwrap();
    assert!(again.status() == 202 || again.status() == 200);
    assert_eq!(again.headers()["idempotent-replayed"], "true");
    let again: Value = again.json().await.unwrap();
    assert_eq!(again["id"], first["id"]);
    let conflict = send(json!({"angle": 91, "h": QUICK_H})).await.unwrap();
    assert_eq!(conflict.status(), 422);
    let list: Value = server.get_json(&client, "/jobs?kind=solve").await;
    assert_eq!(
        list["jobs"].as_array().unwrap().len(),
        1,
        "one job, not two: {list}"
    );
}

#[tokio::test]
async fn a_sweep_killed_mid_run_finishes_after_restart_and_its_dataset_is_served() {
    let dir = tempfile::tempdir().unwrap();
    let client = reqwest::Client::new();
    let mut first = Server::start(dir.path(), &["--workers", "1"]);
    first.ready(&client).await;
    let job: Value = post(
        &client,
        &first,
        "/sweeps",
        json!({"h": 4.0, "angles": [50, 70, 90, 110, 130]}),
    )
    .await
    .json()
    .await
    .unwrap();
    let id = job["id"].as_str().unwrap().to_string();
    first
        .poll_job(&client, &id, Duration::from_secs(60), |j| {
            j["state"] == "running"
        })
        .await;
    first.kill_hard();

    let second = Server::start(dir.path(), &["--workers", "1"]);
    second.ready(&client).await;
    let done = second
        .poll_job(&client, &id, Duration::from_secs(180), |j| {
            j["state"] != "queued" && j["state"] != "running"
        })
        .await;
    assert_eq!(done["state"], "succeeded", "{done}");
    assert!(
        done["attempts"].as_u64().unwrap() >= 1,
        "it was run again: {done}"
    );
    let result: Value = second
        .get_json(&client, &format!("/jobs/{id}/result"))
        .await;
    let dataset = result["dataset"].as_str().unwrap().to_string();
    let effort = client
        .get(second.url(&format!(
            "/effort?muscle=long_triceps&angle=100&load=150&dataset={dataset}"
        )))
        .send()
        .await
        .unwrap();
    assert_eq!(effort.status(), 200);
    drop(second);

    // And after another restart the dataset is still there, rebuilt from the store.
    let third = Server::start(dir.path(), &["--workers", "1"]);
    third.ready(&client).await;
    let info = client
        .get(third.url(&format!("/datasets/{dataset}")))
        .send()
        .await
        .unwrap();
    assert_eq!(info.status(), 200);
}

#[tokio::test]
async fn sigterm_during_a_running_job_requeues_it_and_it_finishes_later() {
    let dir = tempfile::tempdir().unwrap();
    let client = reqwest::Client::new();
    let mut first = Server::start(
        dir.path(),
        &["--workers", "1", "--shutdown-grace-secs", "5"],
    );
    first.ready(&client).await;
    let job: Value = post(&client, &first, "/sweeps", json!({"h": 3.0}))
        .await
        .json()
        .await
        .unwrap();
    let id = job["id"].as_str().unwrap().to_string();
    first
        .poll_job(&client, &id, Duration::from_secs(60), |j| {
            j["state"] == "running"
        })
        .await;
    let status = first.terminate();
    assert!(status.success(), "graceful exit: {status}");

    let second = Server::start(dir.path(), &["--workers", "1"]);
    second.ready(&client).await;
    let job: Value = second.get_json(&client, &format!("/jobs/{id}")).await;
    assert!(
        job["state"] == "queued" || job["state"] == "running" || job["state"] == "succeeded",
        "never lost: {job}"
    );
    let done = second
        .poll_job(&client, &id, Duration::from_secs(240), |j| {
            j["state"] != "queued" && j["state"] != "running"
        })
        .await;
    assert!(succeeded(&done), "{done}");
}
