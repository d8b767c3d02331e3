//! Two replica processes on one PostgreSQL database (`serve --database-url`): a job submitted
//! to one is polled, cancelled and fetched on the other, a sweep's dataset is served by both,
//! idempotency keys hold across them, and a replica killed mid-sweep loses the job to the
//! other once its lease expires — never run by both at once.
//!
//! They need a server: `ELBOW_EFFORT_TEST_DATABASE_URL` (`.ci/run` starts one with
//! `scripts/pg-cluster.sh`); without it each test says so on stderr and passes without running.
//! Each test has its own database and data dirs.

use std::collections::{BTreeSet, HashMap};
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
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

/// How long the outage test keeps the database stopped: the acceptance figure.
const OUTAGE: Duration = Duration::from_secs(30);

/// One row of the `jobs` table as the watcher reads it.
#[derive(Debug, Clone)]
struct Row {
    state: String,
    worker: Option<String>,
    attempts: i32,
}

/// Reads the `jobs` table directly (the API hides the worker), on a plain thread.
fn rows(client: &mut postgres::Client) -> Result<HashMap<String, Row>, postgres::Error> {
    let found = client.query("SELECT id, state, worker, attempts FROM jobs", &[])?;
    Ok(found
        .iter()
        .map(|r| {
            let row = Row {
                state: r.get(1),
                worker: r.get(2),
                attempts: r.get(3),
            };
            (r.get::<_, String>(0), row)
        })
        .collect())
}

/// Every worker each job was seen running under, and the most attempts seen, sampled every
/// 100 ms from the database until `stop` (reconnecting through the outage).
#[derive(Debug, Default)]
struct Watched {
    workers: HashMap<String, BTreeSet<String>>,
    max_attempts: HashMap<String, i32>,
}

fn watch_jobs(url: String, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<Watched> {
    std::thread::spawn(move || {
        let mut watched = Watched::default();
        let mut client = None;
        while !stop.load(Ordering::SeqCst) {
            if client.is_none() {
                client = postgres::Client::connect(&url, postgres::NoTls).ok();
            }
            if let Some(c) = client.as_mut() {
                match rows(c) {
                    Ok(rows) => {
                        for (id, row) in rows {
                            let most = watched.max_attempts.entry(id.clone()).or_default();
                            *most = (*most).max(row.attempts);
                            if let (true, Some(worker)) = (row.state == "running", row.worker) {
                                watched.workers.entry(id).or_default().insert(worker);
                            }
                        }
                    }
                    Err(_) => client = None,
                }
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        watched
    })
}

/// `/effort` answers a load task saw: how many, and the first few that were not 200.
#[derive(Debug, Default)]
struct Load {
    answers: u64,
    failures: Vec<String>,
}

/// GETs `/effort` on `base` back to back (5 ms apart, angles 50°–150° in turn) until
/// `stop`, counting every answer.
fn effort_load(base: String, stop: Arc<AtomicBool>) -> tokio::task::JoinHandle<Load> {
    tokio::spawn(async move {
        let client = reqwest::Client::new();
        let mut load = Load::default();
        // Inside the brachialis range of the default dataset, which refuses 40° and 180°.
        let mut angle = 50;
        while !stop.load(Ordering::SeqCst) {
            angle = if angle >= 150 { 50 } else { angle + 1 };
            let url = format!("{base}/effort?muscle=brachialis&angle={angle}&load=10");
            let outcome = client.get(&url).send().await;
            load.answers += 1;
            match outcome {
                Ok(r) if r.status() == 200 => {}
                Ok(r) if load.failures.len() < 5 => load.failures.push(r.status().to_string()),
                Err(e) if load.failures.len() < 5 => load.failures.push(e.to_string()),
                _ => {}
            }
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
        load
    })
}

/// A job route's answer while the database is away: 503, a Retry-After of at least 1 s, and
/// the store-unavailable problem.
async fn assert_store_unavailable(response: reqwest::Response, what: &str) {
    assert_eq!(response.status(), 503, "{what}");
    let retry_after = response.headers().get("retry-after").map(|v| {
        v.to_str()
            .ok()
            .and_then(|t| t.parse::<u64>().ok())
            .unwrap_or(0)
    });
    assert!(
        retry_after.is_some_and(|s| s >= 1),
        "{what}: {retry_after:?}"
    );
    let problem: Value = response.json().await.unwrap();
    assert_eq!(
        problem["type"], "urn:elbow-effort:problem:store-unavailable",
        "{what}: {problem}"
    );
}

async fn job_store_readiness(client: &reqwest::Client, server: &Server) -> Value {
    let ready = get(client, server, "/readyz").await;
    assert_eq!(ready.status(), 200, "ready for effort queries either way");
    ready.json().await.unwrap()
}

fn unix_now() -> f64 {
    SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap()
        .as_secs_f64()
}

/// The acceptance: the database stopped for 30 s while two replicas run jobs (two
/// running, three queued) and `/effort` is under load on both. `/effort` keeps answering 200,
/// submits and polls answer 503 with Retry-After, `/readyz` says why; once the database is
/// back every job succeeds, each claimed once (attempt 1, one worker) — the running ones by
/// the worker that held them before the outage, the queued ones only after it.
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_30_s_database_outage_under_effort_load_loses_no_job_and_runs_none_twice() {
    // Its own cluster, since it stops it; the same switch as the other PostgreSQL tests.
    if database("a_30_s_database_outage_under_effort_load_loses_no_job_and_runs_none_twice")
        .is_none()
    {
        return;
    }
    let cluster = PrivateCluster::start();
    let (dir_a, dir_b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (a, b) = (
        replica(&dir_a, &cluster.url, &[]),
        replica(&dir_b, &cluster.url, &[]),
    );
    let replicas = [&a, &b];
    let client = reqwest::Client::new();
    a.ready(&client).await;
    b.ready(&client).await;

    // One long job per replica (each has one worker): a fine solve that runs through the
    // outage, and a sweep that ends during it and must wait to record its outcome.
    let mut long = Vec::new();
    for (server, body) in [
        (&a, json!({"angle": 73, "load": 150, "h": 3.0})),
        (&b, json!({"h": 5.0})),
    ] {
        let kind = if body.get("angle").is_some() {
            "/solve"
        } else {
            "/sweeps"
        };
        let id = post(&client, server, kind, body).await["id"]
            .as_str()
            .unwrap()
            .to_string();
        a.poll_job(&client, &id, Duration::from_secs(60), |j| {
            j["state"] == "running"
        })
        .await;
        long.push(id);
    }
    // Both workers busy: these wait in the queue through the outage.
    let mut queued = Vec::new();
    for (n, angle) in [61, 62, 63].into_iter().enumerate() {
        let body = json!({"angle": angle, "load": 150, "h": QUICK_H});
        let job = post(&client, replicas[n % 2], "/solve", body).await;
        queued.push(job["id"].as_str().unwrap().to_string());
    }
    let url = cluster.url.clone();
    let before = std::thread::spawn(move || {
        rows(&mut postgres::Client::connect(&url, postgres::NoTls).unwrap()).unwrap()
    })
    .join()
    .unwrap();
    for id in &long {
        assert_eq!(before[id].state, "running", "{id}: {before:?}");
    }
    for id in &queued {
        assert_eq!(before[id].state, "queued", "{id}: {before:?}");
    }
    let holder = |id: &String| before[id].worker.clone().unwrap();
    let process = |worker: String| worker.split('/').next().unwrap().to_string();
    assert_ne!(
        process(holder(&long[0])),
        process(holder(&long[1])),
        "one long job on each replica"
    );

    let stop_watch = Arc::new(AtomicBool::new(false));
    let watcher = watch_jobs(cluster.url.clone(), Arc::clone(&stop_watch));
    let stop_load = Arc::new(AtomicBool::new(false));
    let loads: Vec<_> = [&a, &b, &a, &b]
        .iter()
        .map(|server| effort_load(server.base.clone(), Arc::clone(&stop_load)))
        .collect();

    let paused_at = unix_now();
    cluster.run("pause");
    let outage_started = Instant::now();
    let every_job: Vec<&String> = long.iter().chain(&queued).collect();
    let (mut polls_503, mut submits_503, mut tick) = (0, 0, 0usize);
    let mut readiness_checked = false;
    while outage_started.elapsed() < OUTAGE {
        let server = replicas[tick % 2];
        let id = every_job[tick % every_job.len()];
        let poll = get(&client, server, &format!("/jobs/{id}")).await;
        assert_store_unavailable(poll, &format!("GET /jobs/{id} on {}", server.base)).await;
        polls_503 += 1;
        if tick % 4 == 0 {
            let body = json!({"angle": 100, "load": 150, "h": QUICK_H});
            let submit = client.post(server.url("/solve")).json(&body).send();
            let submit = submit.await.unwrap();
            assert_store_unavailable(submit, &format!("POST /solve on {}", server.base)).await;
            submits_503 += 1;
        }
        // Once the replicas have noticed, and both say why.
        if !readiness_checked && outage_started.elapsed() > Duration::from_secs(2) {
            for server in replicas {
                let ready = job_store_readiness(&client, server).await;
                assert_eq!(ready["status"], "ready", "{ready}");
                assert_eq!(ready["job_store"], "unavailable", "{ready}");
                let detail = ready["job_store_detail"].as_str().unwrap_or("");
                assert!(!detail.is_empty(), "{ready}");
            }
            readiness_checked = true;
        }
        tick += 1;
        tokio::time::sleep(Duration::from_millis(250)).await;
    }
    let resumed_at = unix_now();
    let back = Instant::now();
    cluster.run("resume");
    let restart = back.elapsed();

    for server in replicas {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            let ready = job_store_readiness(&client, server).await;
            if ready["job_store"] == "ok" {
                assert!(ready.get("job_store_detail").is_none(), "{ready}");
                break;
            }
            assert!(Instant::now() < deadline, "never back: {ready}");
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    }
    let store_back = back.elapsed();
    let mut done = HashMap::new();
    for id in &every_job {
        let job = b
            .poll_job(&client, id, Duration::from_secs(180), |j| {
                j["state"] != "running" && j["state"] != "queued"
            })
            .await;
        done.insert(id.to_string(), job);
    }
    let all_done = back.elapsed();
    stop_load.store(true, Ordering::SeqCst);
    stop_watch.store(true, Ordering::SeqCst);
    let mut effort = Load::default();
    for load in loads {
        let load = load.await.unwrap();
        effort.answers += load.answers;
        effort.failures.extend(load.failures);
    }
    let watched = watcher.join().unwrap();

    assert!(effort.failures.is_empty(), "{:?}", effort.failures);
    assert!(effort.answers > 1000, "{} /effort answers", effort.answers);
    // A 250 ms tick for 30 s: 120 polls and 30 submits on a quiet machine; fewer when loaded.
    assert!(readiness_checked && polls_503 >= 50 && submits_503 >= 10);
    for id in &every_job {
        let job = &done[id.as_str()];
        assert_eq!(job["state"], "succeeded", "{job}");
        assert_eq!(job["attempts"], 1, "claimed once: {job}");
        assert_eq!(watched.max_attempts[id.as_str()], 1, "{id}: {watched:?}");
        let ran_by = &watched.workers[id.as_str()];
        assert_eq!(ran_by.len(), 1, "{id} ran under one worker: {ran_by:?}");
        let started = seconds(job["started_at"].as_str().unwrap());
        let finished = seconds(job["finished_at"].as_str().unwrap());
        assert!(started < finished, "{job}");
        if long.contains(id) {
            assert!(started < paused_at, "{job}");
            assert_eq!(ran_by.first(), Some(&holder(id)), "kept by its holder");
        } else {
            assert!(started > resumed_at, "claimed after the outage: {job}");
        }
    }
    let sweep: Value = get(&client, &a, &format!("/jobs/{}/result", long[1]))
        .await
        .json()
        .await
        .unwrap();
    let dataset = sweep["dataset"].as_str().unwrap();
    for server in replicas {
        let path = format!("/datasets/{dataset}");
        until_ok(&client, server, &path, Duration::from_secs(10)).await;
    }
    // Straight to the stream: the figures docs/SCALING.md quotes.
    let _ = writeln!(
        std::io::stderr(),
        "outage {} s: /effort {} answers, all 200; job routes 503: {polls_503} polls, \
         {submits_503} submits; from the restart's start: database up in {:.1} s, store ok on \
         both in {:.1} s, all {} jobs succeeded in {:.1} s",
        OUTAGE.as_secs(),
        effort.answers,
        restart.as_secs_f64(),
        store_back.as_secs_f64(),
        every_job.len(),
        all_done.as_secs_f64()
    );
}

/// Back-pressure across replicas: with a full queue the Retry-After is a mean run time shared
/// by the workers of both replicas. Before any job has succeeded the queue assumes a 60 s run
/// (`QueueConfig::assumed_run_time`), so two busy workers, one per replica, make it 30 s on
/// either replica — where counting its own single worker would say 60.
#[tokio::test]
async fn a_full_queue_tells_a_retry_after_shared_by_both_replicas_workers() {
    let Some(url) = database("a_full_queue_tells_a_retry_after_shared_by_both_replicas_workers")
    else {
        return;
    };
    let flags = ["--queue-capacity", "1"];
    let (dir_a, dir_b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (a, b) = (replica(&dir_a, &url, &flags), replica(&dir_b, &url, &flags));
    let client = reqwest::Client::new();
    a.ready(&client).await;
    b.ready(&client).await;
    // Fine sweeps, long enough to keep both workers busy while the queue is checked.
    let mut jobs = Vec::new();
    for server in [&a, &b] {
        let job = post(&client, server, "/sweeps", json!({"h": 3.0})).await;
        let id = job["id"].as_str().unwrap().to_string();
        a.poll_job(&client, &id, Duration::from_secs(60), |j| {
            j["state"] == "running"
        })
        .await;
        jobs.push(id);
    }
    let waiting = post(&client, &a, "/sweeps", json!({"h": QUICK_H})).await;
    jobs.push(waiting["id"].as_str().unwrap().to_string());

    let assumed_run_secs = 60;
    for server in [&a, &b] {
        let full = client
            .post(server.url("/sweeps"))
            .json(&json!({"h": QUICK_H, "angles": [50, 90, 130]}))
            .send()
            .await
            .unwrap();
        assert_eq!(full.status(), 503, "{}", server.base);
        let retry: u64 = full.headers()["retry-after"]
            .to_str()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(retry, assumed_run_secs / 2, "on {}", server.base);
    }
    // Still both running (so no run time was measured meanwhile): the figure above was the
    // assumed one.
    for id in &jobs[..2] {
        let job: Value = get(&client, &b, &format!("/jobs/{id}"))
            .await
            .json()
            .await
            .unwrap();
        assert_eq!(job["state"], "running", "{job}");
    }
    for id in &jobs {
        let cancel = client.delete(a.url(&format!("/jobs/{id}"))).send().await;
        assert!(cancel.unwrap().status().is_success());
    }
}
