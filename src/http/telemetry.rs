//! Prometheus metrics: the process-wide recorder, the per-route request middleware, and the
//! `/metrics` text rendering.
//!
//! One recorder per process (the `metrics` facade is global); tests that build many routers share
//! it, which is why counters are read as deltas there. Names follow Prometheus conventions:
//! `*_total` counters, `*_seconds` histograms; the job gauges are set from the job store at
//! each scrape.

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
            .set_buckets_for_metric(Matcher::Full("job_duration_seconds".into()), &JOB_BUCKETS)
            .expect("the bucket list is not empty")
            .set_buckets_for_metric(Matcher::Full("fe_stage_seconds".into()), &JOB_BUCKETS)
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
    metrics::describe_counter!(
        "http_requests_total",
        "HTTP requests by route, method and status"
    );
    metrics::describe_histogram!(
        "http_request_duration_seconds",
        metrics::Unit::Seconds,
        "HTTP request latency by route and method"
    );
    metrics::describe_counter!(
        "effort_evaluations_total",
        "Muscle efforts evaluated, by dataset and method"
    );
    metrics::describe_counter!(
        "http_requests_refused_total",
        "Requests answered 503 before their route finished: shed at the concurrency limit (overload) or past the request time limit (timeout)"
    );
    metrics::describe_gauge!("job_queue_depth", "Jobs waiting to be claimed by a worker");
    metrics::describe_gauge!("job_queue_capacity", "Most jobs that may wait at once");
    metrics::describe_gauge!("jobs", "Jobs in the store, by state");
    metrics::describe_gauge!(
        "fe_cache_entries",
        "Condensed FE segments in memory (method=fe, immediate /solve)"
    );
    metrics::describe_gauge!(
        "fe_cache_capacity",
        "Most condensed FE segments kept in memory"
    );
    metrics::describe_gauge!(
        "fe_cache_bytes",
        "Heap size of the condensed FE segments in memory, bytes"
    );
    metrics::describe_gauge!(
        "fe_cache_building",
        "Condensed FE segments being read or computed"
    );
    metrics::describe_gauge!(
        "fe_cache_computed",
        "Condensed FE segments computed (meshed and factorised) by this process"
    );
    metrics::describe_gauge!(
        "fe_cache_loaded",
        "Condensed FE segments read back from the data dir by this process"
    );
    metrics::describe_histogram!(
        "job_duration_seconds",
        metrics::Unit::Seconds,
        "Run time of finished jobs, by kind"
    );
    metrics::describe_histogram!(
        "fe_stage_seconds",
        metrics::Unit::Seconds,
        "Time spent in each FE stage (meshing, assembling, factorizing, solving, recovering, fitting), by job kind"
    );
}

/// Sets the job gauges from a fresh read of the store (called at scrape time: a scrape is
/// rare, and the store — not a counter kept in memory — knows about jobs from before a restart).
pub fn set_job_gauges(stats: &crate::jobs::QueueStats, capacity: usize) {
    handle();
    metrics::gauge!("job_queue_depth").set(stats.queue_depth() as f64);
    metrics::gauge!("job_queue_capacity").set(capacity as f64);
    for (state, count) in stats.by_state() {
        metrics::gauge!("jobs", "state" => state.as_str()).set(count as f64);
    }
}

/// The cache of condensed segments' sizes, read at scrape time.
pub fn set_fe_cache_gauges(stats: &crate::dataset::segments_cache::CacheStats) {
    handle();
    metrics::gauge!("fe_cache_entries").set(stats.entries as f64);
    metrics::gauge!("fe_cache_capacity").set(stats.capacity as f64);
    metrics::gauge!("fe_cache_bytes").set(stats.bytes as f64);
    metrics::gauge!("fe_cache_building").set(stats.building as f64);
    metrics::gauge!("fe_cache_computed").set(stats.computed as f64);
    metrics::gauge!("fe_cache_loaded").set(stats.loaded as f64);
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
                count: metrics::counter!("http_requests_total", "route" => route.clone(), "method" => method, "status" => status.to_string()),
                latency: metrics::histogram!("http_request_duration_seconds", "route" => route, "method" => method),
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
    metrics::counter!("http_requests_refused_total", "reason" => reason).increment(1);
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
            let counter = metrics::counter!("effort_evaluations_total", "dataset" => dataset.to_owned(), "method" => method);
            counters.push((dataset.into(), method, counter));
            counters.len() - 1
        });
        counters[index].2.increment(count as u64);
    });
}
