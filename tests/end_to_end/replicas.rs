//! Two replica processes on one PostgreSQL database (`serve --database-url`): a job submitted
//! to one is polled, cancelled and fetched on the other, a sweep's dataset is served by both,
//! idempotency keys hold across them, and a replica killed mid-sweep loses the job to the
//! other once its lease expires — never run by both at once.
//!
//! They need a server: `ELBOW_EFFORT_TEST_DATABASE_URL` (`.ci/run` starts one with
//! `scripts/pg-cluster.sh`); without it each test says so on stderr and passes without running.
//! Each test has its own database and data dirs.

use std::io::Write;
use std::time::{Duration, Instant, SystemTime};

use serde_json::{json, Value};

use crate::common::server::Server;

/// Coarse meshes keep these runs short; the physics is checked elsewhere.
const QUICK_H: f64 = 8.0;
/// The lease the kill test runs with, seconds: short, so the takeover is quick to wait for.
const LEASE_SECS: f64 = 3.0;

/// A fresh database on the test server, or `None` (said on stderr) without one.
fn database(test: &str) -> Option<String> {
    let server = match std::env::var("ELBOW_EFFORT_TEST_DATABASE_URL") {
        Ok(url) if !url.is_empty() => url,
        _ => {
            // Straight to the stream: the harness hides what a passing test prints.
            let _ = writeln!(
                std::io::stderr(),
                "PostgreSQL test NOT RUN: {test} (set ELBOW_EFFORT_TEST_DATABASE_URL; .ci/run does)"
            );
            return None;
        }
    };
    // On a plain thread: the blocking client must not run on the test's async runtime.
    std::thread::spawn(move || {
        let name = format!("replicas_{}", uuid::Uuid::new_v4().simple());
        let mut admin = postgres::Client::connect(&server, postgres::NoTls).unwrap();
        admin
            .batch_execute(&format!("CREATE DATABASE {name}"))
            .unwrap();
        let (scheme, rest) = server.split_once("://").unwrap();
        let authority = rest.split(['/', '?']).next().unwrap();
        Some(format!("{scheme}://{authority}/{name}"))
    })
    .join()
    .unwrap()
}

/// A replica on `url` with its own data dir.
fn replica(dir: &tempfile::TempDir, url: &str, extra: &[&str]) -> Server {
    let mut flags = vec!["--workers", "1", "--database-url", url];
    flags.extend_from_slice(extra);
    Server::start(dir.path(), &flags)
}

async fn post(client: &reqwest::Client, server: &Server, path: &str, body: Value) -> Value {
    let response = client
        .post(server.url(path))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert!(
        response.status().is_success(),
        "{path}: {}",
        response.status()
    );
    response.json().await.unwrap()
}

async fn get(client: &reqwest::Client, server: &Server, path: &str) -> reqwest::Response {
    client.get(server.url(path)).send().await.unwrap()
}

/// Polls `path` on `server` until it answers 200 or `timeout` passes.
async fn until_ok(client: &reqwest::Client, server: &Server, path: &str, timeout: Duration) {
    let deadline = Instant::now() + timeout;
    loop {
        let status = get(client, server, path).await.status();
        if status == 200 {
            return;
        }
        assert!(
            Instant::now() < deadline,
            "{path} on {} still {status}",
            server.base
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

#[tokio::test]
async fn a_job_submitted_to_one_replica_is_polled_cancelled_and_fetched_on_the_other() {
    let Some(url) =
        database("a_job_submitted_to_one_replica_is_polled_cancelled_and_fetched_on_the_other")
    else {
        return;
    };
    let (dir_a, dir_b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (a, b) = (replica(&dir_a, &url, &[]), replica(&dir_b, &url, &[]));
    let client = reqwest::Client::new();
    a.ready(&client).await;
    b.ready(&client).await;

    // A solve submitted to A: B sees it, waits for it and serves its result and field.
    let solve = post(
        &client,
        &a,
        "/solve",
        json!({"angle": 94, "load": 150, "h": QUICK_H}),
    )
    .await;
    let id = solve["id"].as_str().unwrap();
    let done = b
        .poll_job(&client, id, Duration::from_secs(120), |j| {
            j["state"] == "succeeded"
        })
        .await;
    assert_eq!(done["attempts"], 1);
    let on_a: Value = get(&client, &a, &format!("/jobs/{id}/result"))
        .await
        .json()
        .await
        .unwrap();
    let on_b = get(&client, &b, &format!("/jobs/{id}/result")).await;
    assert_eq!(on_b.status(), 200);
    assert_eq!(
        on_b.json::<Value>().await.unwrap(),
        on_a,
        "one stored result"
    );
    let field = get(&client, &b, &format!("/jobs/{id}/result.vtu")).await;
    assert_eq!(field.status(), 200);
    assert!(field.bytes().await.unwrap().starts_with(b"<?xml"));

    // A sweep fine enough to be running when B cancels it, wherever it runs.
    let slow = post(&client, &a, "/sweeps", json!({"h": 3.0})).await;
    let slow_id = slow["id"].as_str().unwrap();
    b.poll_job(&client, slow_id, Duration::from_secs(60), |j| {
        j["state"] == "running"
    })
    .await;
    let cancel = client
        .delete(b.url(&format!("/jobs/{slow_id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(cancel.status(), 202);
    let stopped = a
        .poll_job(&client, slow_id, Duration::from_secs(60), |j| {
            j["state"] != "running"
        })
        .await;
    assert_eq!(stopped["state"], "cancelled", "{stopped}");
}

#[tokio::test]
async fn a_sweep_made_on_one_replica_is_a_dataset_on_both() {
    let Some(url) = database("a_sweep_made_on_one_replica_is_a_dataset_on_both") else {
        return;
    };
    let (dir_a, dir_b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (a, b) = (replica(&dir_a, &url, &[]), replica(&dir_b, &url, &[]));
    let client = reqwest::Client::new();
    a.ready(&client).await;
    b.ready(&client).await;
    let sweep = post(
        &client,
        &a,
        "/sweeps",
        json!({"h": QUICK_H, "angles": [50, 90, 130]}),
    )
    .await;
    let id = sweep["id"].as_str().unwrap();
    a.poll_job(&client, id, Duration::from_secs(120), |j| {
        j["state"] == "succeeded"
    })
    .await;
    let result: Value = get(&client, &a, &format!("/jobs/{id}/result"))
        .await
        .json()
        .await
        .unwrap();
    let dataset = result["dataset"]
        .as_str()
        .expect("the sweep names its dataset")
        .to_string();

    // Whichever replica ran it, the other learns of it without a restart.
    let effort = format!("/effort?dataset={dataset}&muscle=brachialis&angle=90&load=10");
    for replica in [&a, &b] {
        until_ok(
            &client,
            replica,
            &format!("/datasets/{dataset}"),
            Duration::from_secs(10),
        )
        .await;
        until_ok(&client, replica, &effort, Duration::from_secs(10)).await;
    }
    // The same fits on both: the same stored sweep, fitted the same way.
    let coefficients = format!("/datasets/{dataset}/coefficients");
    let on_a: Value = get(&client, &a, &coefficients).await.json().await.unwrap();
    let on_b: Value = get(&client, &b, &coefficients).await.json().await.unwrap();
    assert_eq!(on_a, on_b);
}

#[tokio::test]
async fn an_idempotency_key_holds_across_replicas() {
    let Some(url) = database("an_idempotency_key_holds_across_replicas") else {
        return;
    };
    let (dir_a, dir_b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (a, b) = (replica(&dir_a, &url, &[]), replica(&dir_b, &url, &[]));
    let client = reqwest::Client::new();
    a.ready(&client).await;
    b.ready(&client).await;
    let send = |server: &Server, body: Value| {
        client
            .post(server.url("/solve"))
            .header("idempotency-key", "across-replicas-1")
            .json(&body)
            .send()
    };
    let body = json!({"angle": 90, "load": 150, "h": QUICK_H});
    let first = send(&a, body.clone()).await.unwrap();
    assert_eq!(first.status(), 202);
    let first: Value = first.json().await.unwrap();
    let again = send(&b, body).await.unwrap();
    assert!(
        again.status() == 200 || again.status() == 202,
        "{}",
        again.status()
    );
    let again: Value = again.json().await.unwrap();
    assert_eq!(again["id"], first["id"], "one job for one key");
    let other = send(&b, json!({"angle": 91, "load": 150, "h": QUICK_H}))
        .await
        .unwrap();
    assert_eq!(other.status(), 422);
    let jobs: Value = get(&client, &b, "/jobs").await.json().await.unwrap();
    assert_eq!(jobs["jobs"].as_array().unwrap().len(), 1);
}

fn seconds(timestamp: &str) -> f64 {
    humantime::parse_rfc3339(timestamp)
        .unwrap()
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap()
        .as_secs_f64()
}

#[tokio::test]
async fn a_replica_killed_mid_sweep_loses_the_job_to_the_other_after_its_lease() {
    let Some(url) =
        database("a_replica_killed_mid_sweep_loses_the_job_to_the_other_after_its_lease")
    else {
        return;
    };
    let lease = LEASE_SECS.to_string();
    let flags = ["--job-lease-secs", lease.as_str()];
    let (dir_a, dir_b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let client = reqwest::Client::new();
    // A alone first, so that A is the one running the sweep.
    let mut a = replica(&dir_a, &url, &flags);
    a.ready(&client).await;
    let sweep = post(&client, &a, "/sweeps", json!({"h": QUICK_H})).await;
    let id = sweep["id"].as_str().unwrap().to_string();
    a.poll_job(&client, &id, Duration::from_secs(60), |j| {
        j["state"] == "running" && j["progress"].as_f64().unwrap_or(0.0) > 0.0
    })
    .await;
    let b = replica(&dir_b, &url, &flags);
    b.ready(&client).await;

    a.kill_hard();
    let killed_at = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap()
        .as_secs_f64();
    // Until the lease ends the job stays A's: B must not start it while A might still run.
    let mut taken_over_at = None;
    let deadline = Instant::now() + Duration::from_secs(180);
    let done = loop {
        let job: Value = get(&client, &b, &format!("/jobs/{id}"))
            .await
            .json()
            .await
            .unwrap();
        if job["attempts"] == 2 && taken_over_at.is_none() {
            taken_over_at = Some(seconds(job["started_at"].as_str().unwrap()));
        }
        if job["state"] == "succeeded" {
            break job;
        }
        assert!(
            job["state"] == "running" || job["state"] == "queued",
            "{job}"
        );
        assert!(Instant::now() < deadline, "never finished: {job}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert_eq!(done["attempts"], 2, "run once by A, once by B: {done}");
    let restarted = taken_over_at.expect("B's run was seen");
    // A renewed its lease at most a third of a lease before it died, so B's claim comes at
    // least two thirds of a lease after the kill (the clocks are this machine's and the
    // database's, on the same host).
    assert!(
        restarted - killed_at >= LEASE_SECS * 2.0 / 3.0,
        "taken over {:.2} s after the kill, lease {LEASE_SECS} s",
        restarted - killed_at
    );
    let dataset = format!("sweep-{}", &id[..8]);
    until_ok(
        &client,
        &b,
        &format!("/datasets/{dataset}"),
        Duration::from_secs(10),
    )
    .await;
}

/// A private cluster of `scripts/pg-cluster.sh` (the test stops and starts it), stopped and
/// removed when dropped.
struct PrivateCluster {
    dir: String,
    url: String,
}

impl PrivateCluster {
    fn start() -> Self {
        let out = std::process::Command::new("scripts/pg-cluster.sh")
            .arg("start")
            .output()
            .expect("scripts/pg-cluster.sh runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let value = |name: &str| {
            text.lines()
                .find_map(|l| l.strip_prefix(&format!("export {name}='")))
                .and_then(|v| v.strip_suffix('\''))
                .unwrap_or_else(|| panic!("{name} in {text}"))
                .to_string()
        };
        Self {
            dir: value("PG_CLUSTER_DIR"),
            url: value("ELBOW_EFFORT_TEST_DATABASE_URL"),
        }
    }

    fn run(&self, verb: &str) {
        let status = std::process::Command::new("scripts/pg-cluster.sh")
            .args([verb, &self.dir])
            .stderr(std::process::Stdio::null())
            .status()
            .unwrap();
        assert!(status.success(), "pg-cluster.sh {verb}");
    }
}

impl Drop for PrivateCluster {
    fn drop(&mut self) {
        self.run("stop");
    }
}

#[tokio::test]
async fn while_the_database_is_down_job_routes_answer_503_and_effort_keeps_answering() {
    // Its own cluster, since it stops it; the same switch as the other PostgreSQL tests.
    if database("while_the_database_is_down_job_routes_answer_503_and_effort_keeps_answering")
        .is_none()
    {
        return;
    }
    let cluster = PrivateCluster::start();
    let dir = tempfile::tempdir().unwrap();
    let server = replica(&dir, &cluster.url, &[]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    let sweep = post(&client, &server, "/sweeps", json!({"h": QUICK_H})).await;
    let id = sweep["id"].as_str().unwrap().to_string();
    server
        .poll_job(&client, &id, Duration::from_secs(60), |j| {
            j["state"] == "running"
        })
        .await;

    cluster.run("pause");
    // Long enough for several lease renewals and claims to fail, short enough for CI.
    let outage = Duration::from_secs(10);
    let until = Instant::now() + outage;
    let effort = "/effort?muscle=brachialis&angle=90&load=10";
    let (mut effort_answers, mut job_answers) = (0, 0);
    while Instant::now() < until {
        assert_eq!(get(&client, &server, effort).await.status(), 200);
        effort_answers += 1;
        let job = get(&client, &server, &format!("/jobs/{id}")).await;
        assert_eq!(job.status(), 503);
        assert!(
            job.headers()["retry-after"]
                .to_str()
                .unwrap()
                .parse::<u64>()
                .unwrap()
                >= 1
        );
        let problem: Value = job.json().await.unwrap();
        assert_eq!(
            problem["type"],
            "urn:elbow-effort:problem:store-unavailable"
        );
        job_answers += 1;
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    assert!(effort_answers > 10 && job_answers > 10);
    // Still ready for effort queries, and saying why the job routes are not answering.
    let ready: Value = get(&client, &server, "/readyz").await.json().await.unwrap();
    assert_eq!(ready["status"], "ready", "{ready}");
    assert_eq!(ready["job_store"], "unavailable", "{ready}");
    assert!(
        ready["job_store_detail"]
            .as_str()
            .is_some_and(|d| !d.is_empty()),
        "{ready}"
    );
    cluster.run("resume");
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let ready: Value = get(&client, &server, "/readyz").await.json().await.unwrap();
        if ready["job_store"] == "ok" {
            assert!(ready.get("job_store_detail").is_none(), "{ready}");
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the store never came back: {ready}"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }

    // The sweep that ran through the outage finishes once, on its first attempt.
    let done = server
        .poll_job(&client, &id, Duration::from_secs(180), |j| {
            j["state"] != "running" && j["state"] != "queued"
        })
        .await;
    assert_eq!(done["state"], "succeeded", "{done}");
    assert_eq!(done["attempts"], 1, "{done}");
}
