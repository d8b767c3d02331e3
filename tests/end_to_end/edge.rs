//! The deployable edge on the real binary: metric names and the process's own figures, roles,
//! API keys — what a scraper, a load balancer or an orchestrator sees of one process.

use crate::common::metric_sample;
use crate::common::server::Server;

async fn scrape(server: &Server, client: &reqwest::Client) -> String {
    let response = client.get(server.url("/metrics")).send().await.unwrap();
    assert_eq!(response.status(), 200);
    response.text().await.unwrap()
}

/// A number of `/proc/<pid>/status`, read by the test itself — the figure the service reports
/// of itself must agree with what the kernel says about the process from outside.
fn proc_status(pid: u32, name: &str) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix(name))
        .and_then(|rest| rest.split_whitespace().next()?.parse().ok())
        .unwrap_or_else(|| panic!("no {name} in /proc/{pid}/status"))
}

#[tokio::test]
async fn every_metric_is_prefixed_and_the_process_reports_itself_as_the_kernel_sees_it() {
    let data_dir = tempfile::tempdir().unwrap();
    let server = Server::start(data_dir.path(), &["--workers", "1"]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    client
        .get(server.url("/effort?muscle=all&angle=90&load=50&dataset=paper"))
        .send()
        .await
        .unwrap();
    let text = scrape(&server, &client).await;

    for line in text.lines().filter(|l| !l.is_empty()) {
        let name = line
            .strip_prefix("# HELP ")
            .or_else(|| line.strip_prefix("# TYPE "))
            .unwrap_or(line);
        assert!(name.starts_with("elbow_effort_"), "unprefixed: {line}");
    }
    assert!(text.contains("elbow_effort_http_requests_total{"), "{text}");

    let build = format!(
        "elbow_effort_build_info{{version=\"{}\",engine=\"{}\"}}",
        env!("CARGO_PKG_VERSION"),
        elbow_effort::sweep::ENGINE_SOURCE_HASH
    );
    assert_eq!(metric_sample(&text, &build), Some(1.0), "{text}");

    // Resident memory moves between the scrape and our read; 25 % is far wider than that and
    // far narrower than a unit error (kB vs bytes is × 1024).
    let reported = metric_sample(&text, "elbow_effort_process_resident_memory_bytes ").unwrap();
    let kernel = (proc_status(server.pid(), "VmRSS:") * 1024) as f64;
    assert!(
        (reported - kernel).abs() / kernel < 0.25,
        "reported {reported} B, kernel {kernel} B"
    );
    // Threads: the pool's one worker, the runtime's and the loaders'; the count is stable once
    // ready, but a blocking thread may come or go, hence ± 2.
    let threads = metric_sample(&text, "elbow_effort_process_threads ").unwrap();
    let kernel_threads = proc_status(server.pid(), "Threads:") as f64;
    assert!(
        (threads - kernel_threads).abs() <= 2.0,
        "{threads} vs {kernel_threads}"
    );
    // Open descriptors: the kernel's count of /proc/<pid>/fd, give or take the scrape's socket.
    let fds = metric_sample(&text, "elbow_effort_process_open_fds ").unwrap();
    let kernel_fds = std::fs::read_dir(format!("/proc/{}/fd", server.pid()))
        .unwrap()
        .count() as f64;
    assert!((fds - kernel_fds).abs() <= 2.0, "{fds} vs {kernel_fds}");
    assert!(metric_sample(&text, "elbow_effort_process_max_fds ").unwrap() >= fds);

    // CPU time is a counter: it never goes back, and busy work makes it grow.
    let before = metric_sample(&text, "elbow_effort_process_cpu_seconds_total ").unwrap();
    assert!(before > 0.0);
    for _ in 0..200 {
        client
            .get(server.url("/limits?muscle=all&load=50&max_utilization=0.5&dataset=paper"))
            .send()
            .await
            .unwrap();
    }
    let after = metric_sample(
        &scrape(&server, &client).await,
        "elbow_effort_process_cpu_seconds_total ",
    )
    .unwrap();
    assert!(after > before, "{after} after {before}");
}

/// A solve that the FE cache cannot answer at once, so it is always queued as a job: a coarse
/// mesh (8 mm, seconds to solve) with its field asked for.
fn quick_job() -> serde_json::Value {
    serde_json::json!({"angle": 94, "load": 150, "direction": "both", "h": 8.0})
}

fn problem_of(status: u16, body: &serde_json::Value) {
    assert_eq!(body["status"], status, "{body}");
    assert!(body["type"]
        .as_str()
        .unwrap()
        .starts_with("urn:elbow-effort:problem:"));
}

#[tokio::test]
async fn job_routes_need_a_key_from_the_file_and_effort_routes_stay_open() {
    let data_dir = tempfile::tempdir().unwrap();
    let keys = data_dir.path().join("keys");
    std::fs::write(&keys, "# the ops team\nkey-one\n\n  key-two   # ci\n").unwrap();
    let server = Server::start(
        data_dir.path(),
        &["--workers", "1", "--api-keys-file", keys.to_str().unwrap()],
    );
    let client = reqwest::Client::new();
    server.ready(&client).await;

    let bare = client.get(server.url("/jobs")).send().await.unwrap();
    assert_eq!(bare.status(), 401);
    assert_eq!(bare.headers()["content-type"], "application/problem+json");
    assert_eq!(
        bare.headers()["www-authenticate"],
        r#"Bearer realm="elbow-effort""#
    );
    problem_of(401, &bare.json().await.unwrap());

    let wrong = client
        .post(server.url("/solve"))
        .bearer_auth("key-on")
        .json(&quick_job())
        .send()
        .await
        .unwrap();
    assert_eq!(wrong.status(), 401);
    assert!(wrong.headers()["www-authenticate"]
        .to_str()
        .unwrap()
        .contains(r#"error="invalid_token""#));

    let submitted = client
        .post(server.url("/solve"))
        .bearer_auth("key-one")
        .json(&quick_job())
        .send()
        .await
        .unwrap();
    assert_eq!(submitted.status(), 202);
    let job: serde_json::Value = submitted.json().await.unwrap();
    let by_header = client
        .get(server.url(&format!("/jobs/{}", job["id"].as_str().unwrap())))
        .header("x-api-key", "key-two")
        .send()
        .await
        .unwrap();
    assert_eq!(
        by_header.status(),
        200,
        "the second key of the file, as X-Api-Key"
    );

    for open in [
        "/effort?muscle=all&angle=90&load=50&dataset=paper",
        "/readyz",
        "/metrics",
    ] {
        let answer = client.get(server.url(open)).send().await.unwrap();
        assert_eq!(answer.status(), 200, "{open} needs no key");
    }
}

#[tokio::test]
async fn protect_all_closes_every_api_route_but_the_probes() {
    let data_dir = tempfile::tempdir().unwrap();
    let server = Server::start(
        data_dir.path(),
        &["--workers", "1", "--api-keys", "k1,k2", "--protect-all"],
    );
    let client = reqwest::Client::new();
    server.ready(&client).await;
    let effort = "/effort?muscle=all&angle=90&load=50&dataset=paper";
    assert_eq!(
        client
            .get(server.url(effort))
            .send()
            .await
            .unwrap()
            .status(),
        401
    );
    let keyed = client
        .get(server.url(effort))
        .bearer_auth("k2")
        .send()
        .await
        .unwrap();
    assert_eq!(keyed.status(), 200);
    assert_eq!(
        client
            .get(server.url("/healthz"))
            .send()
            .await
            .unwrap()
            .status(),
        200
    );
}

#[test]
fn a_keys_file_without_keys_stops_the_service_from_starting_open() {
    let data_dir = tempfile::tempdir().unwrap();
    let keys = data_dir.path().join("keys");
    std::fs::write(&keys, "# nobody yet\n\n").unwrap();
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_elbow-effort"))
        .args(["serve", "--port", "0", "--api-keys-file"])
        .arg(&keys)
        .arg("--data-dir")
        .arg(data_dir.path())
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("holds no API key"), "{stderr}");
}

#[tokio::test]
async fn a_worker_serves_only_probes_and_metrics() {
    let data_dir = tempfile::tempdir().unwrap();
    let server = Server::start(data_dir.path(), &["--role", "worker", "--workers", "1"]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    for path in ["/healthz", "/metrics"] {
        assert_eq!(
            client.get(server.url(path)).send().await.unwrap().status(),
            200,
            "{path}"
        );
    }
    for path in ["/effort?muscle=all&angle=90&load=50", "/jobs", "/datasets"] {
        let answer = client.get(server.url(path)).send().await.unwrap();
        assert_eq!(answer.status(), 404, "{path}");
        let body: serde_json::Value = answer.json().await.unwrap();
        problem_of(404, &body);
        assert!(
            body["detail"].as_str().unwrap().contains("--role worker"),
            "{body}"
        );
    }
}

#[tokio::test]
async fn an_api_replica_queues_jobs_that_a_worker_on_the_same_store_runs() {
    let data_dir = tempfile::tempdir().unwrap();
    let mut api = Server::start(data_dir.path(), &["--role", "api"]);
    let client = reqwest::Client::new();
    api.ready(&client).await;
    let submitted = client
        .post(api.url("/solve"))
        .json(&quick_job())
        .send()
        .await
        .unwrap();
    assert_eq!(submitted.status(), 202);
    let id = submitted.json::<serde_json::Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    // Far longer than the job takes on a worker (about a second at h = 8 mm): nobody runs it.
    tokio::time::sleep(std::time::Duration::from_secs(3)).await;
    let job: serde_json::Value = api.get_json(&client, &format!("/jobs/{id}")).await;
    assert_eq!(job["state"], "queued", "an api replica runs no job: {job}");
    assert!(api.terminate().success());

    let worker = Server::start(data_dir.path(), &["--role", "worker", "--workers", "1"]);
    worker.ready(&client).await;
    // The worker has no job routes, and the SQLite store admits one process at a time (the
    // split needs a shared store to run side by side); its metrics read the store.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    let succeeded = r#"elbow_effort_jobs{state="succeeded"}"#;
    while metric_sample(&scrape(&worker, &client).await, succeeded) != Some(1.0) {
        assert!(
            std::time::Instant::now() < deadline,
            "the worker never ran {id}"
        );
        tokio::time::sleep(std::time::Duration::from_millis(200)).await;
    }
    drop(worker);
    let api = Server::start(data_dir.path(), &["--role", "api"]);
    api.ready(&client).await;
    let result = client
        .get(api.url(&format!("/jobs/{id}/result")))
        .send()
        .await
        .unwrap();
    assert_eq!(
        result.status(),
        200,
        "the worker's result, served by the api replica"
    );
}

#[tokio::test]
async fn an_effort_only_replica_has_no_store_and_says_jobs_are_disabled() {
    let data_dir = tempfile::tempdir().unwrap();
    let server = Server::start(data_dir.path(), &["--no-jobs"]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    let effort = client
        .get(server.url("/effort?muscle=all&angle=90&load=50&dataset=paper"))
        .send()
        .await
        .unwrap();
    assert_eq!(effort.status(), 200);
    for answer in [
        client
            .post(server.url("/solve"))
            .json(&quick_job())
            .send()
            .await
            .unwrap(),
        client.get(server.url("/jobs")).send().await.unwrap(),
    ] {
        assert_eq!(answer.status(), 404);
        let body: serde_json::Value = answer.json().await.unwrap();
        assert!(
            body["detail"]
                .as_str()
                .unwrap()
                .contains("jobs are disabled"),
            "{body}"
        );
    }
    assert!(
        !elbow_effort::app::startup::jobs_dir(data_dir.path()).exists(),
        "no job store was created"
    );
    let metrics = scrape(&server, &client).await;
    assert!(!metrics.contains("elbow_effort_jobs{"), "{metrics}");
}

#[tokio::test]
async fn sigterm_makes_readyz_503_at_once_and_hands_the_running_job_back_within_the_grace() {
    let data_dir = tempfile::tempdir().unwrap();
    let flags = [
        "--workers",
        "1",
        "--drain-delay-secs",
        "3",
        "--shutdown-grace-secs",
        "10",
    ];
    let mut server = Server::start(data_dir.path(), &flags);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    // A fine sweep: far longer than the test, with checkpoints between its solves.
    let job: serde_json::Value = client
        .post(server.url("/sweeps"))
        .json(&serde_json::json!({"h": 3.0}))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let id = job["id"].as_str().unwrap().to_string();
    let running = server
        .poll_job(&client, &id, std::time::Duration::from_secs(60), |j| {
            j["state"] == "running"
        })
        .await;
    assert_eq!(running["attempts"], 1, "{running}");

    let signalled = std::time::Instant::now();
    std::process::Command::new("kill")
        .args(["-TERM", &server.pid().to_string()])
        .status()
        .unwrap();
    // Within the drain delay the socket still answers, and readiness is withdrawn.
    let mut readyz = 0;
    while signalled.elapsed() < std::time::Duration::from_secs(2) {
        readyz = client
            .get(server.url("/readyz"))
            .send()
            .await
            .unwrap()
            .status()
            .as_u16();
        if readyz == 503 {
            break;
        }
    }
    assert_eq!(readyz, 503, "readyz after SIGTERM");
    let status = server.terminate();
    let took = signalled.elapsed();
    assert!(status.success(), "{status}");
    assert!(
        took < std::time::Duration::from_secs(11),
        "exit after {took:?}, grace 10 s"
    );

    // After a restart the job runs again on its first counted attempt: the interrupted one was
    // handed back, not used up (a crash would make this 2).
    let server = Server::start(data_dir.path(), &["--workers", "1"]);
    server.ready(&client).await;
    let again = server
        .poll_job(&client, &id, std::time::Duration::from_secs(60), |j| {
            j["state"] == "running"
        })
        .await;
    assert_eq!(again["attempts"], 1, "{again}");
}
