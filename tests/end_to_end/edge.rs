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
