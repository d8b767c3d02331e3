//! The service's own cost per request, without the network: the whole middleware stack and the
//! handler, driven with `oneshot` on one thread. `scripts/bench-http.sh` measures the service
//! behind real sockets with wrk; this isolates the part our code decides, and is steady enough
//! on a shared machine to compare one change with the next (the fastest of several batches is
//! kept, which filters out the time other processes took the core).
//!
//! ```text
//! cargo bench --bench http_oneshot              # the bench-http.sh endpoints
//! cargo bench --bench http_oneshot -- 20000     # requests per batch
//! ```

use std::time::Instant;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use http_body_util::BodyExt;
use tower::ServiceExt;

use elbow_effort::app::startup::offline_registry;
use elbow_effort::http::{router, AppState};

const ENDPOINTS: [(&str, &str); 3] = [
    ("healthz", "/healthz"),
    (
        "effort one",
        "/effort?muscle=long_biceps&angle=119&load=235&dataset=paper",
    ),
    (
        "effort all",
        "/effort?muscle=all&angle=119&load=235&dataset=paper",
    ),
];
const BATCHES: usize = 7;

fn main() {
    // `cargo bench` passes `--bench`; a number is the batch size.
    let per_batch: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(20_000);
    // The subscriber `serve` installs, with its default filter, so that per-request spans cost
    // what they cost in service (the lines themselves go nowhere).
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::new("info,tower_http=info"))
        .with_writer(std::io::sink)
        .with_ansi(false)
        .init();
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("a runtime");
    let state = AppState::new(offline_registry().expect("datasets build"));
    state.mark_ready();
    let app = router(state);
    println!("| endpoint | µs/request (fastest of {BATCHES} × {per_batch}) | median batch |");
    println!("|---|---|---|");
    for (name, uri) in ENDPOINTS {
        let mut batches: Vec<f64> = (0..BATCHES)
            .map(|_| {
                runtime.block_on(async {
                    let start = Instant::now();
                    for _ in 0..per_batch {
                        let request = Request::get(uri).body(Body::empty()).unwrap();
                        let response = app.clone().oneshot(request).await.unwrap();
                        assert_eq!(response.status(), StatusCode::OK, "{uri}");
                        // Collecting the body is part of the cost (compression, for one).
                        let body = response.into_body().collect().await.unwrap();
                        std::hint::black_box(body);
                    }
                    start.elapsed().as_secs_f64() * 1e6 / per_batch as f64
                })
            })
            .collect();
        batches.sort_by(f64::total_cmp);
        println!(
            "| {name} | {:.2} | {:.2} |",
            batches[0],
            batches[BATCHES / 2]
        );
    }
}
