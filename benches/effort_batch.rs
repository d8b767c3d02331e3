//! `POST /effort/batch` at its limit: 100 000 points in one request. Prints the server-side
//! time of each stage — reading the JSON body, answering every point, writing the JSON answer —
//! and of the whole request through the router (middleware, body, blocking pool, response),
//! as medians over several runs, with the CPU time the process spent on the whole request and
//! the peak memory of one request: the process's resident peak (VmHWM in `/proc/self/status`,
//! reset through `/proc/self/clear_refs` just before the request) above its resident size
//! before it (VmRSS).
//!
//! ```text
//! cargo bench --bench effort_batch              # 100 000 points, 9 runs
//! cargo bench --bench effort_batch -- 5 20000   # runs, points
//! ```
//!
//! The points are one muscle each (the seven muscles and their aliases in turn), apertures over
//! the built-in range 44–164°, loads 0–300 N or masses 0–30 kg, every third by flexion: what a
//! motion-capture export asks per frame and muscle. The aim (issue 10): the whole batch in
//! under 100 ms of server CPU.

use std::hint::black_box;
use std::time::Instant;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use http_body_util::BodyExt;
use tower::ServiceExt;

use elbow_effort::app::batch::{
    csv_answer_in_chunks, read_batch, read_json, BatchInput, SettingsGiven,
};
use elbow_effort::app::effort::EffortResponse;
use elbow_effort::app::startup::offline_registry;
use elbow_effort::http::json::BatchJson;
use elbow_effort::http::{router, ApiError, AppState, Problem};

/// The route's chunk of streamed answer (`CHUNK_BYTES` in src/http/routes/batch.rs).
const CHUNK_BYTES: usize = 256 * 1024;

const MUSCLES: [&str; 10] = [
    "long_biceps",
    "short_biceps",
    "brachialis",
    "brachioradialis",
    "long_triceps",
    "lateral_triceps",
    "medial_triceps",
    "BIClong",
    "TRIlat",
    "BRA",
];

/// The request body: `points` points, deterministic (a 64-bit LCG).
fn body(points: usize) -> Vec<u8> {
    let mut state = 20261220u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut out = String::from(r#"{"dataset":"fe","points":["#);
    for i in 0..points {
        if i > 0 {
            out.push(',');
        }
        let muscle = MUSCLES[i % MUSCLES.len()];
        let aperture = 44.0 + 120.0 * next();
        let angle = if i % 3 == 0 {
            format!(r#""flexion_deg":{}"#, 180.0 - aperture)
        } else {
            format!(r#""angle":{aperture}"#)
        };
        let load = if i % 4 == 0 {
            format!(r#""mass_kg":{}"#, 30.0 * next())
        } else {
            format!(r#""load":{}"#, 300.0 * next())
        };
        out.push_str(&format!(
            r#"{{"muscle":"{muscle}",{angle},{load},"id":"frame-{i}"}}"#
        ));
    }
    out.push_str("]}");
    out.into_bytes()
}

/// CPU time of every thread of the process so far, ns (`/proc/self/task/*/schedstat`): the
/// request's own CPU time, wherever tokio ran it, without a libc dependency.
fn process_cpu_ns() -> u64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return 0;
    };
    tasks
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
        .sum()
}

/// A `/proc/self/status` figure in MiB (`VmRSS`, `VmHWM`), NaN where there is none.
fn status_mib(key: &str) -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with(key))?;
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

/// Resets the process's resident peak (VmHWM) to its current size (Linux ≥ 4.0); false where
/// that is refused, and the peak then covers the whole run.
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

fn median(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// The 1-, 5- and 15-minute load averages (`/proc/loadavg`), to say how busy the machine was.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

/// This thread's CPU time so far, ns (`/proc/thread-self/schedstat`).
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Median wall and CPU milliseconds of `runs` calls of `f` (on this thread: on a loaded
/// machine the wall time includes waiting for a core, the CPU time does not).
fn time_ms(runs: usize, mut f: impl FnMut()) -> (f64, f64) {
    let (walls, cpus) = (0..runs)
        .map(|_| {
            let (start, cpu) = (Instant::now(), thread_cpu_ns());
            f();
            let cpu_ms = (thread_cpu_ns() - cpu) as f64 / 1e6;
            (start.elapsed().as_secs_f64() * 1e3, cpu_ms)
        })
        .unzip();
    (median(walls), median(cpus))
}

fn main() {
    let numbers: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let runs = numbers.first().copied().unwrap_or(9).max(1);
    let points = numbers.get(1).copied().unwrap_or(100_000);
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::new("info,tower_http=info"))
        .with_writer(std::io::sink)
        .with_ansi(false)
        .init();
    let registry = offline_registry().expect("datasets build");
    let body = body(points);

    let read = time_ms(runs, || {
        black_box(read_json(&body).expect("the body reads"));
    });
    // The writers as the route runs them: the answer in chunks of 256 KiB, each handed on (here
    // dropped) as it is full.
    let push =
        |out: &mut BatchJson, id: Option<&str>, answer: Result<&EffortResponse, &Problem>| {
            out.push(id, answer).unwrap();
            if let Some(chunk) = out.take_chunk(CHUNK_BYTES) {
                black_box(chunk);
            }
        };
    let answer_all = |write: Option<&str>| {
        let batch = read_batch(&registry, SettingsGiven::default(), BatchInput::Json(&body))
            .expect("the batch reads");
        match write {
            Some("json") => {
                let mut out = BatchJson::for_chunks(CHUNK_BYTES);
                for (point, outcome) in batch.answers() {
                    let answer = outcome.map_err(|e| ApiError::from(e).to_problem());
                    push(&mut out, point.id.as_deref(), answer.as_ref());
                }
                black_box(out.finish());
            }
            Some(_) => {
                csv_answer_in_chunks(batch, CHUNK_BYTES, |chunk| {
                    black_box(chunk);
                    true
                });
            }
            None => {
                for (point, outcome) in batch.answers() {
                    black_box((point, outcome.is_ok()));
                }
            }
        }
    };
    // The JSON writer alone, on answers computed once.
    let answers: Vec<_> = read_batch(&registry, SettingsGiven::default(), BatchInput::Json(&body))
        .expect("the batch reads")
        .answers()
        .map(|(point, outcome)| {
            let answer = outcome.map_err(|e| ApiError::from(e).to_problem());
            (point, answer)
        })
        .collect();
    let write_only = time_ms(runs, || {
        let mut out = BatchJson::for_chunks(CHUNK_BYTES);
        for (point, answer) in &answers {
            push(&mut out, point.id.as_deref(), answer.as_ref());
        }
        black_box(out.finish());
    });
    drop(answers);
    let read_answer = time_ms(runs, || answer_all(None));
    let read_answer_write = time_ms(runs, || answer_all(Some("json")));
    let read_answer_csv = time_ms(runs, || answer_all(Some("csv")));

    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .expect("a runtime");
    let state = AppState::new(registry.clone());
    state.mark_ready();
    let app = router(state);
    let mut walls = Vec::new();
    let mut cpus = Vec::new();
    let mut answer_bytes = 0;
    let (mut rss_before, mut peak, mut peak_is_one_request) = (f64::NAN, f64::NAN, false);
    for run in 0..runs {
        let request = Request::post("/effort/batch")
            .header("content-type", "application/json")
            .body(Body::from(body.clone()))
            .unwrap();
        if run == 0 {
            rss_before = status_mib("VmRSS:");
            peak_is_one_request = reset_peak();
        }
        let (cpu, start) = (process_cpu_ns(), Instant::now());
        let response = runtime.block_on(async {
            let response = app.clone().oneshot(request).await.unwrap();
            assert_eq!(response.status(), StatusCode::OK);
            // Drained chunk by chunk, as a socket would send them: the client's copy of the
            // whole answer is not the server's cost.
            let mut body = response.into_body();
            let mut bytes = 0;
            while let Some(frame) = body.frame().await {
                if let Ok(data) = frame.unwrap().into_data() {
                    bytes += data.len();
                }
            }
            bytes
        });
        walls.push(start.elapsed().as_secs_f64() * 1e3);
        cpus.push((process_cpu_ns() - cpu) as f64 / 1e6);
        answer_bytes = response;
        if run == 0 {
            peak = status_mib("VmHWM:");
        }
    }
    let whole = (median(walls), median(cpus));
    let per_point = |ms: f64| ms * 1e3 / points as f64;
    println!(
        "{points} points, {} MB in, {} MB out; medians of {runs} runs; load average {}",
        body.len() as f64 / 1e6,
        answer_bytes as f64 / 1e6,
        load_average()
    );
    println!("| stage | wall ms | CPU ms | CPU µs/point |");
    println!("|---|---|---|---|");
    for (stage, (wall, cpu)) in [
        ("read the JSON body", read),
        ("read + answer every point", read_answer),
        (
            "write the JSON answer alone (answers computed before)",
            write_only,
        ),
        ("read + answer + write the JSON answer", read_answer_write),
        ("read + answer + write the CSV answer", read_answer_csv),
        ("whole JSON request through the router (process CPU)", whole),
    ] {
        println!("| {stage} | {wall:.1} | {cpu:.1} | {:.3} |", per_point(cpu));
    }
    let scope = if peak_is_one_request {
        "during one whole request"
    } else {
        "over the whole run (clear_refs refused)"
    };
    println!(
        "peak memory {scope}: VmHWM {peak:.0} MiB, {:.0} MiB above VmRSS {rss_before:.0} MiB before it",
        peak - rss_before
    );
}
