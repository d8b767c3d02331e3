//! `method=fe` and the immediate `/solve`: the FE's own answers from the cache of condensed
//! segments, held to independent paths — the `fe` dataset's rows (the shipped sweep, made by
//! `sweep::run` from a fresh mesh and factorisation) at a sweep angle, and a foreground solve
//! (`solve_now`: what a `/solve` job runs, meshing and condensing afresh) between grid angles.
//! Tolerance 1e-9·max(1 N, |F|): both sides are the same f64 arithmetic on the same inputs.
//! Sequential condensations are bit-identical; concurrent ones in one process can get other
//! METIS orderings (tests/dataset/fe.rs says so) and were seen here to differ by 1.5e-9
//! relative — so every condensation of this file holds [`FE_WORK`] while it runs.

use std::sync::{LazyLock, Mutex, MutexGuard};

use axum::body::Body;
use axum::http::{Request, StatusCode};
use axum::Router;
use tower::ServiceExt;

use elbow_effort::app::jobs::{solve_now, Direction, JobLimits, SolveRequest};
use elbow_effort::app::startup::{default_segments, offline_registry};
use elbow_effort::dataset::segments_cache::DEFAULT_CAPACITY;
use elbow_effort::dataset::{SegmentsCache, SegmentsSpec};
use elbow_effort::http::{router, AppState};
use elbow_effort::sweep::Silent;

use crate::common::{get, metric_sample, send};

/// Held by whatever meshes and condenses in this file, so no two run at once.
static FE_WORK: Mutex<()> = Mutex::new(());

fn fe_work() -> MutexGuard<'static, ()> {
    FE_WORK.lock().unwrap_or_else(|e| e.into_inner())
}

/// One warm cache for the binary: the default model condensed once (about 3 s).
static WARM: LazyLock<(SegmentsCache, SegmentsSpec)> = LazyLock::new(|| {
    let _alone = fe_work();
    let cache = SegmentsCache::new(None, DEFAULT_CAPACITY);
    let spec = default_segments();
    cache.wait(&spec).expect("the default model condenses");
    (cache, spec)
});

fn app_with(cache: SegmentsCache, spec: SegmentsSpec) -> Router {
    let dir = tempfile::tempdir().expect("a temp dir").keep();
    let queue =
        elbow_effort::jobs::JobQueue::open_sqlite(&dir, Default::default()).expect("a job store");
    let state = AppState::new(offline_registry().expect("datasets build"))
        .with_jobs(queue, JobLimits::default())
        .with_fe_cache(cache, Some(spec));
    state.mark_ready();
    router(state)
}

fn warm_app() -> Router {
    let (cache, spec) = WARM.clone();
    app_with(cache, spec)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// The `fe` dataset's force of `muscle` at `angle` (the sweep's 150 N with gravity).
fn fe_row(muscle: &str, angle: f64) -> f64 {
    let registry = offline_registry().unwrap();
    let fe = registry
        .get("fe")
        .expect("the shipped fe sweep matches this engine");
    fe.rows
        .iter()
        .find(|r| r.muscle.id() == muscle && r.angle_deg == angle)
        .unwrap_or_else(|| panic!("no fe row for {muscle} at {angle}"))
        .force_n
}

#[tokio::test]
async fn fe_at_a_sweep_angle_equals_the_fe_datasets_rows() {
    let app = warm_app();
    let fe = get(&app, "/effort?muscle=all&angle=94&load=150&method=fe").await;
    assert_eq!(fe.status, StatusCode::OK, "{}", fe.text());
    let curve = get(&app, "/effort?muscle=all&angle=94&load=150&method=curve").await;
    let (fe, curve) = (fe.json(), curve.json());
    let results = fe["results"].as_array().unwrap();
    assert_eq!(results.len(), 7);
    for (answer, curved) in results.iter().zip(curve["results"].as_array().unwrap()) {
        let muscle = answer["muscle"].as_str().unwrap();
        let effort = answer["effort_n"].as_f64().unwrap();
        let row = fe_row(muscle, 94.0).max(0.0);
        assert!(close(effort, row), "{muscle}: fe {effort} vs row {row}");
        assert_eq!(answer["method"], "fe");
        // The band of a deterministic solve: zero width around the answer.
        assert_eq!(answer["ci95_n"][0].as_f64(), Some(effort));
        assert_eq!(answer["ci95_n"][1].as_f64(), Some(effort));
        assert!(answer["pi95_n"].is_null());
        assert!(answer["note"].as_str().unwrap().contains("include_forearm"));
        // fit_error_n = the curve's answer (forearm included, the default) minus the FE's.
        let fit_error = answer["fit_error_n"].as_f64().unwrap();
        let curve_effort = curved["effort_n"].as_f64().unwrap();
        assert!(close(fit_error, curve_effort - effort), "{muscle}");
    }
}

#[tokio::test]
async fn fe_between_grid_angles_equals_a_foreground_solve() {
    let app = warm_app();
    let (angle, load) = (99.5, 235.0);
    let request = SolveRequest {
        angle: Some(angle),
        load: Some(load),
        direction: Some(Direction::Both),
        ..SolveRequest::default()
    };
    // A fresh mesh and condensation: what a /solve job runs.
    let (solved, _) = tokio::task::spawn_blocking(move || {
        let _alone = fe_work();
        solve_now(&request, &JobLimits::default(), &Silent).expect("the solve runs")
    })
    .await
    .unwrap();
    let fe = get(
        &app,
        &format!("/effort?muscle=all&angle={angle}&load={load}&method=fe"),
    )
    .await;
    assert_eq!(fe.status, StatusCode::OK, "{}", fe.text());
    let fe = fe.json();
    for answer in fe["results"].as_array().unwrap() {
        let muscle = answer["muscle"].as_str().unwrap();
        let row = solved
            .rows
            .iter()
            .find(|r| r.muscle.id() == muscle)
            .unwrap_or_else(|| panic!("the solve has {muscle}"));
        let effort = answer["effort_n"].as_f64().unwrap();
        assert!(
            close(effort, row.force_n.max(0.0)),
            "{muscle}: fe {effort} vs solve {}",
            row.force_n
        );
        assert_eq!(
            answer["slack"].as_bool(),
            Some(row.slack || row.force_n <= 0.0)
        );
    }
    // include_forearm has no effect on the FE's answer.
    let without = get(
        &app,
        &format!(
            "/effort?muscle=long_biceps&angle={angle}&load={load}&method=fe&include_forearm=false"
        ),
    )
    .await
    .json();
    let with = get(
        &app,
        &format!("/effort?muscle=long_biceps&angle={angle}&load={load}&method=fe"),
    )
    .await
    .json();
    assert_eq!(without["effort_n"], with["effort_n"]);
}

#[tokio::test]
async fn fe_on_the_paper_dataset_is_refused_with_the_reason() {
    let app = warm_app();
    let reply = get(
        &app,
        "/effort?muscle=long_biceps&angle=94&load=150&method=fe&dataset=paper",
    )
    .await;
    assert_eq!(reply.status, StatusCode::UNPROCESSABLE_ENTITY);
    let problem = reply.json();
    assert_eq!(problem["parameter"], "method");
    assert!(
        problem["detail"].as_str().unwrap().contains("no FE model"),
        "{problem}"
    );
}

// The guard keeps other tests' condensations out while this one's build runs; no task of this
// test's own (current-thread) runtime takes it, so holding it across its awaits cannot deadlock.
#[allow(clippy::await_holding_lock)]
#[tokio::test]
async fn a_cold_cache_answers_503_with_retry_after_at_once_then_warms() {
    // Its own build runs on the cache's thread: alone, until it is waited for below.
    let alone = fe_work();
    let cache = SegmentsCache::new(None, DEFAULT_CAPACITY);
    let spec = default_segments();
    let app = app_with(cache.clone(), spec.clone());
    let ready = get(&app, "/readyz").await.json();
    assert_eq!(ready["fe_warm"], false, "{ready}");
    let response = app
        .clone()
        .oneshot(
            Request::get("/effort?muscle=brachialis&angle=120&load=50&method=fe")
                .body(Body::empty())
                .unwrap(),
        )
        .await
        .unwrap();
    assert_eq!(response.status(), StatusCode::SERVICE_UNAVAILABLE);
    let retry: u64 = response.headers()["retry-after"]
        .to_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!(retry >= 1);
    // The request started the build; once it is done the same question answers.
    let cache_for_wait = cache.clone();
    tokio::task::spawn_blocking(move || cache_for_wait.wait(&spec).unwrap())
        .await
        .unwrap();
    drop(alone);
    let warm = get(
        &app,
        "/effort?muscle=brachialis&angle=120&load=50&method=fe",
    )
    .await;
    assert_eq!(warm.status, StatusCode::OK, "{}", warm.text());
    assert_eq!(get(&app, "/readyz").await.json()["fe_warm"], true);
    let metrics = get(&app, "/metrics").await.text();
    assert!(metric_sample(&metrics, "elbow_effort_fe_cache_entries ").unwrap() >= 1.0);
    assert!(metric_sample(&metrics, "elbow_effort_fe_cache_bytes ").unwrap() > 0.0);
}

#[tokio::test]
async fn solve_without_fields_on_a_cached_model_answers_at_once() {
    let app = warm_app();
    let reply = send(
        &app,
        Request::post("/solve")
            .header("content-type", "application/json")
            .body(Body::from(r#"{"angle": 124, "fields": false}"#))
            .unwrap(),
    )
    .await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text());
    let result = &reply.json()["result"];
    let rows = result["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 7, "both load cases at 124°");
    for row in rows {
        let muscle = row["muscle"].as_str().unwrap();
        let force = row["force_n"].as_f64().unwrap();
        assert!(close(force, fe_row(muscle, 124.0)), "{muscle}");
    }
    // The statics of each solve are the fe dataset's balance rows (the shipped sweep's).
    let registry = offline_registry().unwrap();
    let fe = registry.get("fe").unwrap();
    let balance = fe.balance.as_ref().unwrap();
    for solve in result["balance"].as_array().unwrap() {
        let row = balance
            .iter()
            .find(|b| b.angle_deg == 124.0 && serde_json::json!(b.load_case) == solve["load_case"])
            .expect("a balance row at 124°");
        for (key, expected) in [
            ("external_moment_nmm", row.external_moment_nmm),
            ("muscle_moment_nmm", row.muscle_moment_nmm),
            ("joint_moment_nmm", row.joint_moment_nmm),
        ] {
            let got = solve[key].as_f64().unwrap();
            assert!(close(got, expected), "{key}: {got} vs {expected}");
        }
        // No fields were asked for: no stresses recovered.
        assert!(solve["max_von_mises_mpa"].as_object().unwrap().is_empty());
    }
    assert!(result["vtu"].is_null());
}

/// What the cache cannot answer is queued as a job, never a 500 at once: a nonlinear solve (the
/// cache holds the linear condensation) and a pose with no tension-only equilibrium (fuzzed:
/// an aperture of 1e-45° under 6.3 kN), whose job then fails with its reason stored.
#[tokio::test]
async fn solve_without_fields_that_the_cache_cannot_answer_is_queued() {
    let app = warm_app();
    for body in [
        r#"{"angle": 124, "fields": false, "geometry": "nonlinear"}"#,
        r#"{"angles": [8.494924746914016, 1.401298464324817e-45], "fields": false, "load": 6328.335270185445}"#,
    ] {
        let reply = send(
            &app,
            Request::post("/solve")
                .header("content-type", "application/json")
                .body(Body::from(body))
                .unwrap(),
        )
        .await;
        assert_eq!(
            reply.status,
            StatusCode::ACCEPTED,
            "{body}: {}",
            reply.text()
        );
        assert!(reply.json()["id"].is_string(), "a job: {}", reply.text());
    }
}

/// The `fe` dataset's row of `muscle` at `angle`: (F_g, F_u), the split of the sweep's solve.
fn fe_split(muscle: &str, angle: f64) -> (f64, f64) {
    let registry = offline_registry().unwrap();
    let fe = registry.get("fe").expect("the shipped fe sweep");
    let row = fe
        .rows
        .iter()
        .find(|r| r.muscle.id() == muscle && r.angle_deg == angle)
        .unwrap_or_else(|| panic!("no fe row for {muscle} at {angle}"));
    (row.gravity_n, row.per_newton)
}

/// `/effort?method=fe`'s effort of one muscle, N.
async fn fe_effort(app: &Router, muscle: &str, angle: f64, load: f64) -> f64 {
    let uri =
        format!("/effort?muscle={muscle}&angle={angle}&load={load}&method=fe&extrapolate=true");
    let reply = get(app, &uri).await;
    assert_eq!(reply.status, StatusCode::OK, "{uri}: {}", reply.text());
    reply.json()["effort_n"].as_f64().unwrap()
}

/// At a sweep angle the FE force is F_g + L·F_u of the sweep's own row for as long as its
/// slack set holds, so the largest load within Fmax is (Fmax − F_g)/F_u from the shipped rows —
/// derived without the capacity's walk over pieces. Every muscle at 94°, both groups: the
/// extensors' pieces start where gravity stops asking the flexors, so a walk that lost a piece
/// or inverted the wrong one would miss. 1e-9 relative. At the answer, `/effort?method=fe`
/// reaches the limit (1e-9) and just beyond it (+1e-6 relative) exceeds it.
#[tokio::test]
async fn fe_capacity_at_a_sweep_angle_inverts_the_fe_rows() {
    let app = warm_app();
    let reply = get(&app, "/capacity?muscle=all&angle=94&method=fe").await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text());
    let answer = reply.json();
    assert_eq!(answer["method"], "exact_piecewise_affine_fe");
    assert_eq!(answer["effort_method"], "fe");
    let members = answer["by_muscle"].as_array().unwrap();
    assert_eq!(members.len(), 7);
    let mut smallest = f64::INFINITY;
    for member in members {
        let muscle = member["muscle"].as_str().unwrap();
        let fmax = member["limit_n"].as_f64().unwrap();
        let (gravity, per_newton) = fe_split(muscle, 94.0);
        let expected = ((fmax - gravity) / per_newton).min(10_000.0);
        let got = member["max_load_n"].as_f64().unwrap();
        assert!(
            close(got, expected),
            "{muscle}: {got} N vs rows {expected} N"
        );
        let at = fe_effort(&app, muscle, 94.0, got).await;
        assert!(
            close(at, fmax),
            "{muscle}: {at} N at the capacity, limit {fmax} N"
        );
        let beyond = fe_effort(&app, muscle, 94.0, got * (1.0 + 1e-6)).await;
        assert!(
            beyond > fmax,
            "{muscle}: {beyond} N just beyond the capacity"
        );
        smallest = smallest.min(got);
    }
    assert_eq!(answer["max_load_n"].as_f64(), Some(smallest));
}

/// `/limits?method=fe` against the FE itself: at every interior end the effort of
/// `/effort?method=fe` is on one side of the limit 1e-6° before it and on the other 1e-6°
/// after (the ends are bisected to 1e-9°); and a scan every 1° (not the route's 0.25° grid)
/// finds every sample inside `within_deg` at or under the limit and every one in
/// `exceeded_deg` over it. The long triceps at 100 N and 30 % of Fmax is over its limit in the
/// middle of the range only: two interior ends, which a monotone shortcut would miss.
#[tokio::test]
async fn fe_limits_ends_are_where_the_fe_effort_crosses_the_limit() {
    let app = warm_app();
    let reply = get(
        &app,
        "/limits?muscle=long_triceps&load=100&max_utilization=0.3&method=fe",
    )
    .await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text());
    let answer = reply.json();
    assert_eq!(answer["method"], "sampled_root_bracketing");
    assert_eq!(answer["effort_method"], "fe");
    let limit = answer["limit_n"].as_f64().unwrap();
    let intervals = |key: &str| -> Vec<[f64; 2]> {
        answer[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| [i[0].as_f64().unwrap(), i[1].as_f64().unwrap()])
            .collect()
    };
    let (within, exceeded) = (intervals("within_deg"), intervals("exceeded_deg"));
    let [lo, hi] = [44.0, 164.0];
    let interior: Vec<f64> = exceeded
        .iter()
        .flatten()
        .copied()
        .filter(|&a| a > lo && a < hi)
        .collect();
    assert_eq!(
        interior.len(),
        2,
        "two crossings: {within:?} / {exceeded:?}"
    );
    for end in interior {
        let before = fe_effort(&app, "long_triceps", end - 1e-6, 100.0).await;
        let after = fe_effort(&app, "long_triceps", end + 1e-6, 100.0).await;
        assert!(
            (before - limit) * (after - limit) < 0.0,
            "{end}°: {before} and {after} N around the limit {limit} N"
        );
    }
    let inside = |set: &[[f64; 2]], a: f64| set.iter().any(|[l, h]| a > l + 1e-6 && a < h - 1e-6);
    for step in 0..=120 {
        let angle = lo + step as f64;
        let effort = fe_effort(&app, "long_triceps", angle, 100.0).await;
        if inside(&within, angle) {
            assert!(effort <= limit, "{angle}°: {effort} N inside within_deg");
        }
        if inside(&exceeded, angle) {
            assert!(effort > limit, "{angle}°: {effort} N inside exceeded_deg");
        }
    }
}

/// The curves plot draws the FE itself with `method=fe` (it used to refuse it): the title names
/// the method, and the plot's own dataset and the shading (`/limits?method=fe`) are answered.
#[tokio::test]
async fn the_curves_plot_draws_the_fe_with_method_fe() {
    let app = warm_app();
    let reply = get(
        &app,
        "/plots/curves.svg?muscle=flexors&load=150&method=fe&shade_max_effort=300",
    )
    .await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text());
    let svg = reply.text();
    assert!(svg.contains("dataset fe, method fe"), "{svg}");
}

/// The page's limits form offers `method=fe` and answers it with `/limits`' own FE answer: its
/// sentence names the route's interval ends (rounded as the page rounds) and its provenance the
/// method.
#[tokio::test]
async fn the_page_answers_the_limits_form_with_the_fe() {
    let app = warm_app();
    let query = "muscle=long_triceps&load=100&max_utilization=0.3&method=fe";
    let route = get(&app, &format!("/limits?{query}")).await.json();
    let page = get(&app, &format!("/?op=limits&{query}")).await;
    assert_eq!(page.status, StatusCode::OK, "{}", page.text());
    let html = page.text();
    assert!(html.contains("<option value=\"fe\" selected>"), "{html}");
    assert!(html.contains("sharing fe, method fe"), "{html}");
    for end in route["exceeded_deg"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|i| i.as_array().unwrap())
    {
        let shown = format!("{:.1}", end.as_f64().unwrap());
        assert!(html.contains(&shown), "{shown} not on the page: {html}");
    }
}
