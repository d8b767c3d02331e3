//! Prometheus metrics: the process-wide recorder, the per-route request middleware, the
//! process's own figures (memory, CPU, open files) and the `/metrics` text rendering.
//!
//! One recorder per process (the `metrics` facade is global); tests that build many routers share
//! it, which is why counters are read as deltas there. Every name starts with
//! [`PREFIX`] (`elbow_effort_`), so that one scrape config — or one `{__name__=~"elbow_effort_.*"}`
//! — finds all of them beside other services'; otherwise names follow Prometheus conventions:
//! `*_total` counters, `*_seconds` histograms, `*_bytes`; the job gauges are set from the job
//! store at each scrape. Depends on: `sweep` (the engine source hash in the build info),
//! `jobs` and `dataset` (the statistics the gauges show).

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use axum::extract::{MatchedPath, Request};
use axum::http::Method;
use axum::middleware::Next;
use axum::response::Response;
use metrics::{Counter, Histogram};
use metrics_exporter_prometheus::{Matcher, PrometheusBuilder, PrometheusHandle};

/// What every metric name of the service starts with.
pub const PREFIX: &str = "elbow_effort_";

/// Latency buckets, seconds: from 50 µs (an effort query) to 60 s (a `?wait=` on a job).
const LATENCY_BUCKETS: [f64; 16] = [
    0.000_05, 0.000_1, 0.000_25, 0.000_5, 0.001, 0.002_5, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 1.0,
    5.0, 15.0, 60.0,
];

/// Job and FE-stage buckets, seconds: from a coarse one-angle solve (~0.1 s) to a fine-mesh
/// sweep (h = 1.75 mm took 260 s here, docs/PERFORMANCE.md) and the default one-hour job limit.
const JOB_BUCKETS: [f64; 12] = [
    0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0, 60.0, 300.0, 900.0, 3600.0,
];

/// The process's Prometheus handle, installing the recorder on first use.
pub fn handle() -> &'static PrometheusHandle {
    static HANDLE: OnceLock<PrometheusHandle> = OnceLock::new();
    HANDLE.get_or_init(|| {
        let recorder = PrometheusBuilder::new()
            .set_buckets(&LATENCY_BUCKETS)
            .expect("the bucket list is not empty")
            .set_buckets_for_metric(Matcher::Full("elbow_effort_job_duration_seconds".into()), &JOB_BUCKETS)
            .expect("the bucket list is not empty")
            .set_buckets_for_metric(Matcher::Full("elbow_effort_fe_stage_seconds".into()), &JOB_BUCKETS)
            .expect("the bucket list is not empty")
            .build_recorder();
        let handle = recorder.handle();
        // Another recorder may already be installed (an embedding program's); ours then only
        // renders what it records, which is nothing — say so rather than fail.
        if metrics::set_global_recorder(recorder).is_err() {
            tracing::warn!(
                "a global metrics recorder was already installed; /metrics will be empty"
            );
        }
        describe();
        // A constant 1 whose labels say which build answers: dashboards join on it, and a fleet
        // running two versions (or two engines, whose FE answers differ) shows it.
        metrics::gauge!(
            "elbow_effort_build_info",
            "version" => env!("CARGO_PKG_VERSION"),
            "engine" => crate::sweep::ENGINE_SOURCE_HASH
        )
        .set(1.0);
        // Histograms keep every sample until they are folded into their buckets, which
        // `render` does — so a service nobody scrapes would grow without bound. Fold them in the
        // background too (what the exporter's own `install` does).
        let upkeep = handle.clone();
        let spawned = std::thread::Builder::new()
            .name("metrics-upkeep".into())
            .spawn(move || loop {
                std::thread::sleep(UPKEEP_INTERVAL);
                upkeep.run_upkeep();
            });
        if let Err(err) = spawned {
            tracing::warn!(%err, "cannot start the metrics upkeep thread; histograms fold only when scraped");
        }
        handle.clone()
    })
}

/// How often histogram samples are folded into buckets when nobody scrapes `/metrics`.
const UPKEEP_INTERVAL: Duration = Duration::from_secs(5);

fn describe() {
    metrics::describe_gauge!(
        "elbow_effort_build_info",
        "Always 1; the labels name the service version and the FE engine's source hash"
    );
    metrics::describe_counter!(
        "elbow_effort_http_requests_total",
        "HTTP requests by route, method and status"
    );
    metrics::describe_histogram!(
        "elbow_effort_http_request_duration_seconds",
        metrics::Unit::Seconds,
        "HTTP request latency by route and method"
    );
    metrics::describe_counter!(
        "elbow_effort_effort_evaluations_total",
        "Muscle efforts evaluated, by dataset and method"
    );
    metrics::describe_counter!(
        "elbow_effort_http_requests_refused_total",
        "Requests answered 503 before their route finished: shed at the concurrency limit (overload) or past the request time limit (timeout)"
    );
    metrics::describe_gauge!(
        "elbow_effort_job_queue_depth",
        "Jobs waiting to be claimed by a worker"
    );
    metrics::describe_gauge!(
        "elbow_effort_job_queue_capacity",
        "Most jobs that may wait at once"
    );
    metrics::describe_gauge!("elbow_effort_jobs", "Jobs in the store, by state");
    metrics::describe_gauge!(
        "elbow_effort_fe_cache_entries",
        "Condensed FE segments in memory (method=fe, immediate /solve)"
    );
    metrics::describe_gauge!(
        "elbow_effort_fe_cache_capacity",
        "Most condensed FE segments kept in memory"
    );
    metrics::describe_gauge!(
        "elbow_effort_fe_cache_bytes",
        "Heap size of the condensed FE segments in memory, bytes"
    );
    metrics::describe_gauge!(
        "elbow_effort_fe_cache_building",
        "Condensed FE segments being read or computed"
    );
    metrics::describe_gauge!(
        "elbow_effort_fe_cache_computed",
        "Condensed FE segments computed (meshed and factorised) by this process"
    );
    metrics::describe_gauge!(
        "elbow_effort_fe_cache_loaded",
        "Condensed FE segments read back from the data dir by this process"
    );
    metrics::describe_histogram!(
        "elbow_effort_job_duration_seconds",
        metrics::Unit::Seconds,
        "Run time of finished jobs, by kind"
    );
    metrics::describe_histogram!(
        "elbow_effort_fe_stage_seconds",
        metrics::Unit::Seconds,
        "Time spent in each FE stage (meshing, assembling, factorizing, solving, recovering, fitting), by job kind"
    );
}

/// Sets the job gauges from a fresh read of the store (called at scrape time: a scrape is
/// rare, and the store — not a counter kept in memory — knows about jobs from before a restart).
pub fn set_job_gauges(stats: &crate::jobs::QueueStats, capacity: usize) {
    handle();
    metrics::gauge!("elbow_effort_job_queue_depth").set(stats.queue_depth() as f64);
    metrics::gauge!("elbow_effort_job_queue_capacity").set(capacity as f64);
    for (state, count) in stats.by_state() {
        metrics::gauge!("elbow_effort_jobs", "state" => state.as_str()).set(count as f64);
    }
}

/// The cache of condensed segments' sizes, read at scrape time.
pub fn set_fe_cache_gauges(stats: &crate::dataset::segments_cache::CacheStats) {
    handle();
    metrics::gauge!("elbow_effort_fe_cache_entries").set(stats.entries as f64);
    metrics::gauge!("elbow_effort_fe_cache_capacity").set(stats.capacity as f64);
    metrics::gauge!("elbow_effort_fe_cache_bytes").set(stats.bytes as f64);
    metrics::gauge!("elbow_effort_fe_cache_building").set(stats.building as f64);
    metrics::gauge!("elbow_effort_fe_cache_computed").set(stats.computed as f64);
    metrics::gauge!("elbow_effort_fe_cache_loaded").set(stats.loaded as f64);
}

/// Records count and latency of every request under its route template (never the raw path,
/// which would make a label per query).
pub async fn track_requests(request: Request, next: Next) -> Response {
    let start = Instant::now();
    let route = request.extensions().get::<MatchedPath>().cloned();
    let method = method_label(request.method());
    let response = next.run(request).await;
    let route = route.as_ref().map_or("unmatched", MatchedPath::as_str);
    record_request(
        route,
        method,
        response.status().as_u16(),
        start.elapsed().as_secs_f64(),
    );
    response
}

/// The method as a label: the standard ones by name, any other as `other`, so that clients
/// inventing methods cannot create series without bound.
pub(crate) fn method_label(method: &Method) -> &'static str {
    const STANDARD: [Method; 9] = [
        Method::GET,
        Method::POST,
        Method::PUT,
        Method::DELETE,
        Method::PATCH,
        Method::HEAD,
        Method::OPTIONS,
        Method::TRACE,
        Method::CONNECT,
    ];
    STANDARD
        .iter()
        .find(|m| *m == method)
        .map_or("other", Method::as_str)
}

/// The counter and histogram of one (route, method, status).
struct RequestMetrics {
    method: &'static str,
    status: u16,
    count: Counter,
    latency: Histogram,
}

fn record_request(route: &str, method: &'static str, status: u16, seconds: f64) {
    // Registering a labelled metric builds its key (allocating the labels) and looks it up in
    // the recorder's shared map, which per request cost more than the rest of this middleware.
    // Each worker thread keeps the handles it has used instead: routes are templates, methods
    // and statuses a few, so the cache stays small.
    thread_local! {
        static HANDLES: RefCell<HashMap<Box<str>, Vec<RequestMetrics>>> =
            RefCell::new(HashMap::new());
    }
    HANDLES.with_borrow_mut(|handles| {
        if !handles.contains_key(route) {
            handles.insert(route.into(), Vec::new());
        }
        let per_route = handles.get_mut(route).expect("inserted just above");
        let known = per_route
            .iter()
            .position(|m| m.method == method && m.status == status);
        let index = known.unwrap_or_else(|| {
            // A handle taken before the recorder exists would count nowhere, for good.
            handle();
            let route = route.to_owned();
            per_route.push(RequestMetrics {
                method,
                status,
                count: metrics::counter!("elbow_effort_http_requests_total", "route" => route.clone(), "method" => method, "status" => status.to_string()),
                latency: metrics::histogram!("elbow_effort_http_request_duration_seconds", "route" => route, "method" => method),
            });
            per_route.len() - 1
        });
        let metrics = &per_route[index];
        metrics.count.increment(1);
        metrics.latency.record(seconds);
    });
}

/// Counts a request refused by the middleware (`overload` or `timeout`): such a request never
/// reaches, or never leaves, [`track_requests`]. A rare path, so the handle is looked up each time.
pub fn count_refused(reason: &'static str) {
    handle();
    metrics::counter!("elbow_effort_http_requests_refused_total", "reason" => reason).increment(1);
}

/// Counts effort evaluations (called by the effort handler).
pub fn count_efforts(dataset: &str, method: &'static str, count: usize) {
    // Registering a labelled counter builds its key (allocating the labels) and looks it up in
    // the recorder's shared map; per request that is most of the cost. Each worker thread keeps
    // the handles it has used: a handful (datasets × methods), found by a short scan.
    thread_local! {
        static COUNTERS: RefCell<Vec<(Box<str>, &'static str, Counter)>> =
            const { RefCell::new(Vec::new()) };
    }
    COUNTERS.with_borrow_mut(|counters| {
        let found = counters
            .iter()
            .position(|(d, m, _)| **d == *dataset && *m == method);
        let index = found.unwrap_or_else(|| {
            // A handle taken before the recorder exists would count nowhere, for good.
            handle();
            let counter = metrics::counter!("elbow_effort_effort_evaluations_total", "dataset" => dataset.to_owned(), "method" => method);
            counters.push((dataset.into(), method, counter));
            counters.len() - 1
        });
        counters[index].2.increment(count as u64);
    });
}

/// The whole `/metrics` text: what the recorder holds, then the process's own figures.
pub fn render() -> String {
    let mut text = handle().render();
    text.push_str(&process_metrics(&ProcessSample::read()));
    text
}

/// The process's own figures at one moment, each `None` where the kernel would not say (not
/// Linux, or `/proc` not mounted): such a metric is left out rather than reported as 0.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct ProcessSample {
    /// Resident set size, bytes (`VmRSS` of `/proc/self/status`).
    pub resident_bytes: Option<u64>,
    /// User plus system CPU time, seconds (`getrusage(RUSAGE_SELF)`).
    pub cpu_seconds: Option<f64>,
    /// Open file descriptors (entries of `/proc/self/fd`).
    pub open_fds: Option<u64>,
    /// The soft limit on file descriptors (`RLIMIT_NOFILE`).
    pub max_fds: Option<u64>,
    /// Threads (`Threads` of `/proc/self/status`).
    pub threads: Option<u64>,
}

impl ProcessSample {
    /// Reads the figures now: a few system calls and two small `/proc` files, cheap beside a
    /// scrape's rendering.
    pub fn read() -> Self {
        let status = std::fs::read_to_string("/proc/self/status").ok();
        let field = |name: &str| status.as_deref().and_then(|s| status_field(s, name));
        Self {
            resident_bytes: field("VmRSS:").map(|kib| kib * 1024),
            cpu_seconds: cpu_seconds(),
            open_fds: std::fs::read_dir("/proc/self/fd")
                .ok()
                // The directory handle that lists them is one of them: not counted.
                .map(|dir| dir.count().saturating_sub(1) as u64),
            max_fds: nix::sys::resource::getrlimit(nix::sys::resource::Resource::RLIMIT_NOFILE)
                .ok()
                .map(|(soft, _hard)| soft),
            threads: field("Threads:"),
        }
    }
}

/// The number of a `/proc/self/status` line such as `VmRSS:   12345 kB` (the unit is left to
/// the caller: kB for the memory lines, none for `Threads`).
fn status_field(status: &str, name: &str) -> Option<u64> {
    status
        .lines()
        .find_map(|line| line.strip_prefix(name))
        .and_then(|rest| rest.split_whitespace().next()?.parse().ok())
}

fn cpu_seconds() -> Option<f64> {
    use nix::sys::resource::{getrusage, UsageWho};
    let usage = getrusage(UsageWho::RUSAGE_SELF).ok()?;
    let seconds = |t: nix::sys::time::TimeVal| t.tv_sec() as f64 + t.tv_usec() as f64 * 1e-6;
    Some(seconds(usage.user_time()) + seconds(usage.system_time()))
}

/// The figures in the Prometheus text format, under the names the Prometheus client libraries
/// give them (`process_resident_memory_bytes`, …) with our prefix. Written by hand rather than
/// through the recorder: CPU time is a counter with a fractional value, which the recorder's
/// integer counters cannot hold.
pub fn process_metrics(sample: &ProcessSample) -> String {
    use std::fmt::Write;
    let mut text = String::new();
    let mut metric = |name: &str, kind: &str, help: &str, value: Option<String>| {
        if let Some(value) = value {
            let _ = writeln!(text, "# HELP {PREFIX}{name} {help}");
            let _ = writeln!(text, "# TYPE {PREFIX}{name} {kind}");
            let _ = writeln!(text, "{PREFIX}{name} {value}");
        }
    };
    metric(
        "process_resident_memory_bytes",
        "gauge",
        "Resident memory size in bytes",
        sample.resident_bytes.map(|v| v.to_string()),
    );
    metric(
        "process_cpu_seconds_total",
        "counter",
        "Total user and system CPU time spent in seconds",
        sample.cpu_seconds.map(|v| format!("{v:.6}")),
    );
    metric(
        "process_open_fds",
        "gauge",
        "Number of open file descriptors",
        sample.open_fds.map(|v| v.to_string()),
    );
    metric(
        "process_max_fds",
        "gauge",
        "Maximum number of open file descriptors (the soft limit)",
        sample.max_fds.map(|v| v.to_string()),
    );
    metric(
        "process_threads",
        "gauge",
        "Number of OS threads of the process",
        sample.threads.map(|v| v.to_string()),
    );
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_fields_are_read_by_name() {
        let status = "Name:\telbow-effort\nVmHWM:\t   9000 kB\nVmRSS:\t   8192 kB\nThreads:\t7\n";
        assert_eq!(status_field(status, "VmRSS:"), Some(8192));
        assert_eq!(status_field(status, "Threads:"), Some(7));
        assert_eq!(status_field(status, "VmSwap:"), None);
    }

    #[test]
    fn an_unknown_figure_is_left_out_not_reported_zero() {
        let text = process_metrics(&ProcessSample {
            resident_bytes: Some(4096),
            ..ProcessSample::default()
        });
        assert!(text.contains("elbow_effort_process_resident_memory_bytes 4096\n"));
        assert!(!text.contains("cpu_seconds"), "{text}");
    }
}
