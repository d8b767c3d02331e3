//! `method=fe` from the cache of condensed segments (issue 12). Prints, for the default model:
//!
//! - the cold build: meshing and condensing both segments into a cache entry, and reading the
//!   entry back from a data dir (what a restart does);
//! - warm in-process latency of one muscle and of `muscle=all` (two load cases), p50 and p99
//!   over random apertures 44–164° and loads 0–300 N;
//! - HTTP throughput of `method=fe` and `method=curve` in the same run, and their ratio: through
//!   the router in-process (`oneshot`: no sockets, so the blocking pool's hand-off is all the
//!   difference) and over real HTTP on loopback TCP (`axum::serve` and `reqwest` clients with
//!   keep-alive, one and several at once: what a client sees);
//! - a 100 000-point `method=fe` batch through `app::batch` (read, answer, CSV);
//! - a warm sweep without fields (the model's 13 angles × 2 load cases on the entry).
//!
//! ```text
//! cargo bench --bench fe_cache              # 2000 latency samples, 100 000 batch points
//! cargo bench --bench fe_cache -- 500 20000 # samples, batch points
//! ```
//!
//! Targets (issue 12): p50 under 100 µs, HTTP `fe` ≥ 50% of `curve`, the batch under 2 s on
//! 2 cores, the warm sweep under 0.5 s.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use http_body_util::BodyExt;
use tower::ServiceExt;

use elbow_effort::app::batch::{csv_answer, read_batch, BatchInput, SettingsGiven};
use elbow_effort::app::fe_effort::fe_model;
use elbow_effort::app::startup::{default_segments, offline_registry};
use elbow_effort::dataset::{EffortQuery, Method, MuscleMask, SegmentsCache, Sharing};
use elbow_effort::http::{router, AppState};
use elbow_effort::muscles::{Muscle, MuscleSelection};
use elbow_effort::sweep::{self, SweepSettings};

/// Deterministic uniform numbers in [0, 1) (a 64-bit LCG).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn latency(label: &str, samples: usize, mut run: impl FnMut(&mut Lcg)) {
    let mut rng = Lcg(20261223);
    let mut times: Vec<f64> = (0..samples)
        .map(|_| {
            let t = Instant::now();
            run(&mut rng);
            t.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    times.sort_by(f64::total_cmp);
    println!(
        "{label}: p50 {:.1} µs, p99 {:.1} µs ({samples} samples)",
        percentile(&times, 0.5),
        percentile(&times, 0.99)
    );
}

async fn throughput(app: &axum::Router, method: &str, requests: usize) -> f64 {
    let mut rng = Lcg(7);
    let start = Instant::now();
    for _ in 0..requests {
        let uri = format!(
            "/effort?muscle=long_biceps&angle={:.3}&load={:.1}&method={method}",
            44.0 + 120.0 * rng.next(),
            300.0 * rng.next()
        );
        let response = app
            .clone()
            .oneshot(Request::get(uri).body(Body::empty()).unwrap())
            .await
            .unwrap();
        assert_eq!(response.status(), StatusCode::OK);
        black_box(response.into_body().collect().await.unwrap().to_bytes());
    }
    requests as f64 / start.elapsed().as_secs_f64()
}

/// Requests per second over real HTTP/1.1 on loopback TCP (`axum::serve`, one keep-alive
/// connection per client), `streams` clients at once: what a client of the service sees.
async fn tcp_throughput(base: &str, method: &'static str, requests: usize, streams: usize) -> f64 {
    let start = Instant::now();
    let tasks: Vec<_> = (0..streams)
        .map(|stream| {
            let base = base.to_string();
            tokio::spawn(async move {
                let client = reqwest::Client::new();
                let mut rng = Lcg(7 + stream as u64);
                for _ in 0..requests / streams {
                    let url = format!(
                        "{base}/effort?muscle=long_biceps&angle={:.3}&load={:.1}&method={method}",
                        44.0 + 120.0 * rng.next(),
                        300.0 * rng.next()
                    );
                    let response = client.get(url).send().await.unwrap();
                    assert_eq!(response.status(), 200);
                    black_box(response.bytes().await.unwrap());
                }
            })
        })
        .collect();
    for task in tasks {
        task.await.unwrap();
    }
    (requests / streams * streams) as f64 / start.elapsed().as_secs_f64()
}

/// Requests per second with `streams` clients at once on the multi-threaded runtime (what the
/// blocking pool's hand-off costs when requests overlap, as they do under load).
async fn concurrent_throughput(
    app: &axum::Router,
    method: &'static str,
    requests: usize,
    streams: usize,
) -> f64 {
    let start = Instant::now();
    let tasks: Vec<_> = (0..streams)
        .map(|_| {
            let app = app.clone();
            tokio::spawn(async move { throughput(&app, method, requests / streams).await })
        })
        .collect();
    for task in tasks {
        task.await.unwrap();
    }
    (requests / streams * streams) as f64 / start.elapsed().as_secs_f64()
}

fn batch_body(points: usize) -> Vec<u8> {
    let muscles = [
        "long_biceps",
        "short_biceps",
        "brachialis",
        "brachioradialis",
        "long_triceps",
        "lateral_triceps",
        "medial_triceps",
    ];
    let mut rng = Lcg(20261220);
    let mut out = String::from(r#"{"dataset":"fe","method":"fe","points":["#);
    for i in 0..points {
        if i > 0 {
            out.push(',');
        }
        out.push_str(&format!(
            r#"{{"muscle":"{}","angle":{},"load":{}}}"#,
            muscles[i % muscles.len()],
            44.0 + 120.0 * rng.next(),
            300.0 * rng.next()
        ));
    }
    out.push_str("]}");
    out.into_bytes()
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let samples = args.first().copied().unwrap_or(2000);
    let points = args.get(1).copied().unwrap_or(100_000);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("fe_cache bench on {cores} cores");

    // Cold: mesh and condense, persisted; then a second cache reads it back.
    let dir = tempfile::tempdir().unwrap();
    let spec = default_segments();
    let cache = SegmentsCache::new(Some(dir.path().to_path_buf()), 4);
    let t = Instant::now();
    let segments = cache.wait(&spec).unwrap();
    println!(
        "cold build (mesh + condense + persist): {:.2} s; entry {} kB in memory",
        t.elapsed().as_secs_f64(),
        segments.size_bytes() / 1024
    );
    let reread = SegmentsCache::new(Some(dir.path().to_path_buf()), 4);
    let t = Instant::now();
    reread.wait(&spec).unwrap();
    println!(
        "restart (read back from the data dir): {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );

    let registry = offline_registry().unwrap();
    let fe = fe_model(registry.get("fe").expect("fe dataset"), &cache).unwrap();
    let query = |rng: &mut Lcg| EffortQuery {
        angle_deg: 44.0 + 120.0 * rng.next(),
        load_n: 300.0 * rng.next(),
        method: Method::Fe,
        include_forearm: true,
        extrapolate: false,
        sharing: Sharing::Fe,
        without: MuscleMask::EMPTY,
    };
    latency("warm method=fe, one muscle (in-process)", samples, |rng| {
        black_box(fe.effort(Muscle::LongBiceps, &query(rng)).unwrap());
    });
    latency("warm method=fe, muscle=all (in-process)", samples, |rng| {
        black_box(fe.efforts(MuscleSelection::All, &query(rng)).unwrap());
    });

    let state = AppState::new(Arc::clone(&registry)).with_fe_cache(cache.clone(), Some(spec));
    state.mark_ready();
    let app = router(state);
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let (fe_rps, curve_rps) = runtime.block_on(async {
        throughput(&app, "fe", 200).await; // warm-up
        let fe = throughput(&app, "fe", samples).await;
        let curve = throughput(&app, "curve", samples).await;
        (fe, curve)
    });
    println!(
        "HTTP (router oneshot, sequential): fe {fe_rps:.0} req/s, curve {curve_rps:.0} req/s, fe/curve {:.0}%",
        100.0 * fe_rps / curve_rps
    );
    let streams = 4 * cores;
    let (fe_rps, curve_rps) = runtime.block_on(async {
        let fe = concurrent_throughput(&app, "fe", 4 * samples, streams).await;
        let curve = concurrent_throughput(&app, "curve", 4 * samples, streams).await;
        (fe, curve)
    });
    println!(
        "HTTP (router oneshot, {streams} concurrent clients): fe {fe_rps:.0} req/s, curve {curve_rps:.0} req/s, fe/curve {:.0}%",
        100.0 * fe_rps / curve_rps
    );

    let base = runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let base = format!("http://{}", listener.local_addr().unwrap());
        let app = app.clone();
        tokio::spawn(async move { axum::serve(listener, app).await.unwrap() });
        base
    });
    for clients in [1, streams] {
        let (fe_rps, curve_rps) = runtime.block_on(async {
            tcp_throughput(&base, "fe", 200, clients).await; // warm-up: connections, pool
            let fe = tcp_throughput(&base, "fe", 2 * samples, clients).await;
            let curve = tcp_throughput(&base, "curve", 2 * samples, clients).await;
            (fe, curve)
        });
        println!(
            "HTTP over loopback TCP, {clients} keep-alive client(s): fe {fe_rps:.0} req/s, curve {curve_rps:.0} req/s, fe/curve {:.0}%",
            100.0 * fe_rps / curve_rps
        );
    }

    let body = batch_body(points);
    let t = Instant::now();
    let batch = read_batch(&registry, SettingsGiven::default(), BatchInput::Json(&body))
        .unwrap()
        .with_fe_cache(&cache)
        .unwrap();
    let answer = csv_answer(batch);
    println!(
        "{points}-point method=fe batch (read, answer, CSV): {:.2} s, {} efforts",
        t.elapsed().as_secs_f64(),
        answer.efforts
    );

    let file = (*spec_file()).clone();
    let settings = SweepSettings {
        fields: false,
        ..SweepSettings::of_model(&file)
    };
    let t = Instant::now();
    let result = sweep::run_on_segments(&file, &segments, &settings, &sweep::Silent).unwrap();
    println!(
        "warm sweep without fields ({} solves): {:.1} ms",
        result.solves.len(),
        t.elapsed().as_secs_f64() * 1e3
    );
}

fn spec_file() -> Arc<elbow_effort::model::ModelFile> {
    default_segments().file
}
