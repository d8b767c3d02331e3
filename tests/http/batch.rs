//! `POST /effort/batch`: every point answered as `/effort` answers the same question (checked
//! against single `/effort` requests, to 1e-9), CSV in and out agreeing with JSON, a bad point
//! answered with its own problem while the others are answered, and the limits — 100 000
//! points, the route's own body limit, no other route's grown.

use axum::body::Body;
use axum::http::{Request, StatusCode};
use axum::Router;
use serde_json::{json, Value};

use elbow_effort::app::batch::{BATCH_BODY_LIMIT_BYTES, MAX_POINTS};
use elbow_effort::app::startup::offline_registry;
use elbow_effort::http::{router_with, AppState, HttpPolicy};

use crate::common::{app, get, send, Reply};

/// Relative tolerance of a batch number against the single request's: both run the same
/// arithmetic on the same f64 inputs, so they agree to rounding (in practice exactly).
const TOLERANCE: f64 = 1e-9;

async fn post(app: &Router, uri: &str, content_type: &str, accept: &str, body: Vec<u8>) -> Reply {
    let request = Request::post(uri)
        .header("content-type", content_type)
        .header("accept", accept)
        .body(Body::from(body))
        .unwrap();
    send(app, request).await
}

async fn post_json(app: &Router, body: &Value) -> Reply {
    post(
        app,
        "/effort/batch",
        "application/json",
        "application/json",
        serde_json::to_vec(body).unwrap(),
    )
    .await
}

/// A deterministic generator (64-bit LCG, Knuth's constants) for the points.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[((self.next() * items.len() as f64) as usize).min(items.len() - 1)]
    }
}

const MUSCLES: [&str; 13] = [
    "long_biceps",
    "short_biceps",
    "brachialis",
    "brachioradialis",
    "long_triceps",
    "lateral_triceps",
    "medial_triceps",
    "TRIlat",
    "BIClong",
    "flexors",
    "extensors",
    "all",
    "BRA",
];

/// `count` valid points over the built-in datasets' range: angles as apertures or as
/// flexions, loads in N or as masses, each with an id. Also the `/effort` query of each.
fn points(count: usize, seed: u64) -> (Vec<Value>, Vec<String>) {
    let mut rng = Lcg(seed);
    let mut points = Vec::with_capacity(count);
    let mut queries = Vec::with_capacity(count);
    for i in 0..count {
        let muscle = rng.pick(&MUSCLES);
        let aperture = 44.0 + 120.0 * rng.next();
        let mut point = json!({"muscle": muscle, "id": format!("frame-{i}")});
        // The query gives the aperture the batch derives from the flexion: 180 − flexion.
        let angle = if rng.next() < 0.3 {
            let flexion = 180.0 - aperture;
            point["flexion_deg"] = json!(flexion);
            180.0 - flexion
        } else {
            point["angle"] = json!(aperture);
            aperture
        };
        let load = if rng.next() < 0.3 {
            let mass = 30.0 * rng.next();
            point["mass_kg"] = json!(mass);
            format!("mass_kg={mass}")
        } else {
            let load = 300.0 * rng.next();
            point["load"] = json!(load);
            format!("load={load}")
        };
        points.push(point);
        queries.push(format!("/effort?muscle={muscle}&angle={angle}&{load}"));
    }
    (points, queries)
}

/// Every number in `a` and `b` agrees to [`TOLERANCE`] (relative), everything else exactly.
fn assert_same(a: &Value, b: &Value, context: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= TOLERANCE * x.abs().max(y.abs()).max(1.0),
                "{context}: {x} vs {y}"
            );
        }
        (Value::Object(x), Value::Object(y)) => {
            let keys = |o: &serde_json::Map<String, Value>| {
                o.keys().cloned().collect::<std::collections::BTreeSet<_>>()
            };
            assert_eq!(keys(x), keys(y), "{context}");
            for (k, v) in x {
                assert_same(v, &y[k], &format!("{context}.{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{context}");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                assert_same(u, v, &format!("{context}[{i}]"));
            }
        }
        _ => assert_eq!(a, b, "{context}"),
    }
}

/// A batch answer as `/effort` would give it: without its `id`, and a point's error as the
/// bare problem.
fn without_id(result: &Value) -> Value {
    if let Some(problem) = result.get("error") {
        return problem.clone();
    }
    let mut result = result.clone();
    result.as_object_mut().unwrap().remove("id");
    result
}

#[tokio::test]
async fn a_100000_point_batch_answers_every_point_as_single_efforts_do() {
    let app = app();
    let (points, queries) = points(MAX_POINTS, 20261220);
    let reply = post_json(&app, &json!({ "points": points })).await;
    assert_eq!(
        reply.status,
        StatusCode::OK,
        "{}",
        &reply.text()[..500.min(reply.body.len())]
    );
    assert_eq!(reply.content_type, "application/json");
    let body = reply.json();
    let results = body["results"].as_array().unwrap();
    assert_eq!(results.len(), MAX_POINTS);
    for (i, result) in results.iter().enumerate() {
        assert_eq!(result["id"], format!("frame-{i}"), "point {i}");
        assert!(result.get("error").is_none(), "point {i}: {result}");
        let group = result.get("results").and_then(Value::as_array);
        let efforts = group.map_or(1, Vec::len);
        assert!(efforts >= 1, "point {i}: {result}");
    }
    // A sample of 1 000, every 100th point, against `/effort` asked one at a time.
    for i in (0..MAX_POINTS).step_by(MAX_POINTS / 1000) {
        let single = get(&app, &queries[i]).await;
        assert_eq!(
            single.status,
            StatusCode::OK,
            "{}: {}",
            queries[i],
            single.text()
        );
        assert_same(&without_id(&results[i]), &single.json(), &queries[i]);
    }
}

#[tokio::test]
async fn settings_apply_to_every_point_from_the_query_or_the_body() {
    let app = app();
    let (points, queries) = points(200, 7);
    let settings = "dataset=paper&method=surface&include_forearm=false";
    let in_body = post_json(
        &app,
        &json!({"dataset": "paper", "method": "surface", "include_forearm": false, "points": points}),
    )
    .await;
    let in_query = post(
        &app,
        &format!("/effort/batch?{settings}"),
        "application/json",
        "application/json",
        serde_json::to_vec(&json!({ "points": points })).unwrap(),
    )
    .await;
    assert_eq!(in_body.status, StatusCode::OK, "{}", in_body.text());
    assert_eq!(in_body.body, in_query.body);
    let results = in_body.json()["results"].as_array().unwrap().clone();
    for (i, query) in queries.iter().enumerate().step_by(10) {
        let single = get(&app, &format!("{query}&{settings}")).await.json();
        assert_same(&without_id(&results[i]), &single, query);
    }
    // Both places at once is ambiguous.
    let both = post(
        &app,
        "/effort/batch?dataset=paper",
        "application/json",
        "application/json",
        serde_json::to_vec(&json!({"dataset": "fe", "points": points})).unwrap(),
    )
    .await;
    assert_eq!(both.status, StatusCode::BAD_REQUEST);
    assert_eq!(both.json()["parameter"], "dataset");
    // The same setting in both places is no ambiguity.
    let alike = post(
        &app,
        "/effort/batch?dataset=paper&method=surface",
        "application/json",
        "application/json",
        serde_json::to_vec(&json!({"dataset": "paper", "method": "surface", "include_forearm": false, "points": points})).unwrap(),
    )
    .await;
    assert_eq!(alike.status, StatusCode::OK, "{}", alike.text());
    assert_eq!(alike.body, in_body.body);
}

#[tokio::test]
async fn a_bad_point_gets_the_problem_effort_gives_and_the_others_are_answered() {
    let app = app();
    // (point, the /effort query asking the same, when one can).
    let cases: Vec<(Value, Option<&str>)> = vec![
        (
            json!({"muscle": "biceps", "angle": 90, "load": 100}),
            Some("muscle=biceps&angle=90&load=100"),
        ),
        (
            json!({"muscle": "TRIlong", "angle": 170, "load": 100}),
            Some("muscle=TRIlong&angle=170&load=100"),
        ),
        (
            json!({"muscle": "TRIlong", "angle": 90, "load": -5}),
            Some("muscle=TRIlong&angle=90&load=-5"),
        ),
        (
            json!({"muscle": "TRIlong", "angle": 90, "load": 5, "mass_kg": 1}),
            Some("muscle=TRIlong&angle=90&load=5&mass_kg=1"),
        ),
        (
            json!({"muscle": "TRIlong", "angle": 90, "mass_kg": 2000}),
            Some("muscle=TRIlong&angle=90&mass_kg=2000"),
        ),
        (
            json!({"muscle": "TRIlong", "angle": 90}),
            Some("muscle=TRIlong&angle=90"),
        ),
        (
            json!({"muscle": "TRIlong", "flexion_deg": 190, "load": 5}),
            None,
        ),
        (
            json!({"muscle": "TRIlong", "angle": 90, "flexion_deg": 90, "load": 5}),
            None,
        ),
        (json!({"muscle": "TRIlong", "load": 5}), None),
        (json!({"angle": 90, "load": 5}), None),
        (
            json!({"muscle": "TRIlong", "angle": "ninety", "load": 5}),
            None,
        ),
        (
            json!({"muscle": "TRIlong", "angle": 90, "load": 5, "colour": "red"}),
            None,
        ),
        (json!([1, 2]), None),
    ];
    let good = json!({"muscle": "long_biceps", "angle": 119, "load": 235, "id": "good"});
    let mut body_points = vec![good.clone()];
    for (point, _) in &cases {
        body_points.push(point.clone());
        body_points.push(good.clone());
    }
    let reply = post_json(&app, &json!({"dataset": "paper", "points": body_points})).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.text());
    let results = reply.json()["results"].as_array().unwrap().clone();
    assert_eq!(results.len(), 2 * cases.len() + 1);
    let single_good = get(
        &app,
        "/effort?muscle=long_biceps&angle=119&load=235&dataset=paper",
    )
    .await
    .json();
    for (k, (point, query)) in cases.iter().enumerate() {
        let error = &results[2 * k + 1]["error"];
        assert!(
            error.is_object(),
            "{point} was answered: {}",
            results[2 * k + 1]
        );
        let status = error["status"].as_u64().unwrap();
        assert!([400, 404, 422].contains(&status), "{point}: {error}");
        if let Some(query) = query {
            let single = get(&app, &format!("/effort?{query}&dataset=paper")).await;
            assert_eq!(single.status.as_u16() as u64, status, "{point}");
            assert_eq!(error, &single.json(), "{point}");
        }
        for neighbour in [2 * k, 2 * k + 2] {
            assert_same(&without_id(&results[neighbour]), &single_good, "good point");
        }
    }
    let problem = |k: usize| results[2 * k + 1]["error"].clone();
    assert_eq!(problem(6)["parameter"], "flexion_deg");
    assert_eq!(problem(6)["status"], 422);
    assert_eq!(
        problem(7)["detail"],
        "give either angle or flexion_deg, not both"
    );
    assert_eq!(problem(8)["parameter"], "angle");
    assert_eq!(problem(9)["parameter"], "muscle");
    assert_eq!(problem(10)["parameter"], "angle");
    assert_eq!(problem(11)["parameter"], "colour");
}

#[tokio::test]
async fn what_every_point_shares_refuses_the_whole_batch() {
    let app = app();
    let point = json!({"muscle": "BRA", "angle": 90, "load": 5});
    for (body, status, parameter) in [
        (
            json!({"dataset": "nope", "points": [point]}),
            404,
            "dataset",
        ),
        (
            json!({"method": "spline", "points": [point]}),
            400,
            "method",
        ),
        (json!({"points": 5}), 400, "points"),
        (json!({}), 400, "body"),
        // A setting is left out to take its default; `null` is not one of its values.
        (
            json!({"extrapolate": null, "points": [point]}),
            400,
            "extrapolate",
        ),
    ] {
        let reply = post_json(&app, &body).await;
        assert_eq!(reply.status.as_u16(), status, "{body}: {}", reply.text());
        assert_eq!(reply.content_type, "application/problem+json");
        assert_eq!(reply.json()["parameter"], parameter, "{body}");
    }
    let unknown = post_json(&app, &json!({"points": [point], "colour": 1})).await;
    assert_eq!(unknown.status, StatusCode::BAD_REQUEST);
    assert!(unknown.json()["detail"]
        .as_str()
        .unwrap()
        .contains("colour"));
    let not_json = post(
        &app,
        "/effort/batch",
        "application/xml",
        "",
        b"<a/>".to_vec(),
    )
    .await;
    assert_eq!(not_json.status, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    let csv_header = post(
        &app,
        "/effort/batch",
        "text/csv",
        "",
        b"muscle,load\nBRA,5\n".to_vec(),
    )
    .await;
    assert_eq!(csv_header.status, StatusCode::BAD_REQUEST);
    assert_eq!(csv_header.json()["parameter"], "header");
    let refused = post(
        &app,
        "/effort/batch",
        "application/json",
        "image/png",
        serde_json::to_vec(&json!({"points": []})).unwrap(),
    )
    .await;
    assert_eq!(refused.status, StatusCode::NOT_ACCEPTABLE);
    let empty = post_json(&app, &json!({"points": []})).await;
    assert_eq!(empty.json(), json!({"results": []}));
}

/// Parses our CSV answer (quoted cells included) into rows of cells.
fn csv_rows(text: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                cell.push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => row.push(std::mem::take(&mut cell)),
            ('\n', false) => {
                row.push(std::mem::take(&mut cell));
                rows.push(std::mem::take(&mut row));
            }
            (c, _) => cell.push(c),
        }
    }
    rows
}

#[tokio::test]
async fn csv_in_and_out_round_trip_to_the_json_answer() {
    let app = app();
    let mut csv = String::from("id,muscle,angle,flexion_deg,load,mass_kg\n");
    // Enough points that both answers are streamed in several of the route's 256 KiB chunks.
    let (points, _) = points(2000, 99);
    for p in &points {
        let cell = |k: &str| p.get(k).map(|v| v.to_string()).unwrap_or_default();
        csv.push_str(&format!(
            "\"{}, take 1\",{},{},{},{},{}\n",
            p["id"].as_str().unwrap(),
            p["muscle"].as_str().unwrap(),
            cell("angle"),
            cell("flexion_deg"),
            cell("load"),
            cell("mass_kg")
        ));
    }
    csv.push_str("\"bad \"\"one\"\"\",biceps,90,,5,\n");
    let as_json = post(
        &app,
        "/effort/batch?dataset=paper",
        "text/csv",
        "application/json",
        csv.clone().into_bytes(),
    )
    .await;
    assert_eq!(as_json.status, StatusCode::OK, "{}", as_json.text());
    let as_csv = post(
        &app,
        "/effort/batch?dataset=paper",
        "text/csv; charset=utf-8",
        "text/csv",
        csv.into_bytes(),
    )
    .await;
    assert_eq!(as_csv.status, StatusCode::OK, "{}", as_csv.text());
    assert_eq!(as_csv.content_type, "text/csv; charset=utf-8");
    assert!(
        as_csv.body.len() > 2 * 256 * 1024,
        "{} bytes",
        as_csv.body.len()
    );
    assert!(
        as_json.body.len() > 2 * 256 * 1024,
        "{} bytes",
        as_json.body.len()
    );
    let results = as_json.json()["results"].as_array().unwrap().clone();
    assert_eq!(results.len(), points.len() + 1);
    let rows = csv_rows(&as_csv.text());
    let header = rows[0].clone();
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    // One row per point × muscle, in order: the JSON answers flattened.
    let given = |i: usize| {
        points
            .get(i)
            .map_or("biceps", |p| p["muscle"].as_str().unwrap())
    };
    let mut expected = Vec::new();
    for (i, result) in results.iter().enumerate() {
        match result.get("results") {
            Some(group) => expected.extend(
                group
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|e| (i, result["id"].clone(), e.clone())),
            ),
            None => expected.push((i, result["id"].clone(), result.clone())),
        }
    }
    assert!(results.last().unwrap().get("error").is_some());
    assert_eq!(rows.len() - 1, expected.len());
    for (row, (i, id, effort)) in rows[1..].iter().zip(&expected) {
        assert_eq!(row.len(), header.len(), "{row:?}");
        assert_eq!(row[column("point")], i.to_string());
        assert_eq!(&row[column("id")], id.as_str().unwrap());
        if let Some(problem) = effort.get("error") {
            assert_eq!(row[column("muscle")], given(*i));
            assert_eq!(row[column("error")], problem["detail"].as_str().unwrap());
            assert_eq!(row[column("effort_n")], "");
            continue;
        }
        assert_eq!(row[column("error")], "");
        for name in ["muscle", "group", "method", "dataset"] {
            assert_eq!(row[column(name)], effort[name].as_str().unwrap(), "{name}");
        }
        for name in [
            "angle_deg",
            "load_n",
            "wrist_equivalent_load_n",
            "effort_n",
            "fmax_n",
            "utilization",
        ] {
            // Shortest round-trip text: the same f64 back.
            let cell: f64 = row[column(name)].parse().unwrap();
            assert_eq!(cell, effort[name].as_f64().unwrap(), "{name}");
        }
        for (name, band, k) in [
            ("ci95_low_n", "ci95_n", 0),
            ("ci95_high_n", "ci95_n", 1),
            ("pi95_low_n", "pi95_n", 0),
            ("pi95_high_n", "pi95_n", 1),
        ] {
            let cell: f64 = row[column(name)].parse().unwrap();
            assert_eq!(cell, effort[band][k].as_f64().unwrap(), "{name}");
        }
        for name in ["extrapolated", "slack"] {
            assert_eq!(row[column(name)], effort[name].to_string(), "{name}");
        }
    }
}

#[tokio::test]
async fn more_than_100000_points_is_a_413_that_states_the_limit() {
    let app = app();
    let point = json!({"muscle": "BRA", "angle": 90, "load": 5});
    let points = vec![point; MAX_POINTS + 1];
    let reply = post_json(&app, &json!({ "points": points })).await;
    assert_eq!(reply.status, StatusCode::PAYLOAD_TOO_LARGE);
    assert_eq!(reply.content_type, "application/problem+json");
    let detail = reply.json()["detail"].as_str().unwrap().to_string();
    assert!(
        detail.contains("100000") && detail.contains("100001"),
        "{detail}"
    );
    let mut csv = String::from("muscle,angle,load\n");
    for _ in 0..=MAX_POINTS {
        csv.push_str("BRA,90,5\n");
    }
    let reply = post(&app, "/effort/batch", "text/csv", "", csv.into_bytes()).await;
    assert_eq!(reply.status, StatusCode::PAYLOAD_TOO_LARGE);
    assert!(reply.json()["detail"].as_str().unwrap().contains("100000"));
}

#[tokio::test]
async fn the_batch_body_limit_is_the_batch_routes_alone() {
    // The default limits: 1 MiB everywhere, 32 MB for the batch.
    let app = app();
    assert_eq!(BATCH_BODY_LIMIT_BYTES, 32_000_000);
    let (many, _) = points(30_000, 3);
    let body = serde_json::to_vec(&json!({ "points": many })).unwrap();
    assert!(body.len() > 2 << 20, "{} bytes", body.len());
    let batch = post(&app, "/effort/batch", "application/json", "", body.clone()).await;
    assert_eq!(batch.status, StatusCode::OK);
    let solve = post(&app, "/solve", "application/json", "", body).await;
    assert_eq!(solve.status, StatusCode::PAYLOAD_TOO_LARGE);
    let detail = solve.json()["detail"].as_str().unwrap().to_string();
    assert!(detail.contains(&(1u32 << 20).to_string()), "{detail}");
    // A batch over its own limit, declared or streamed, is refused with that limit.
    let state = AppState::new(offline_registry().unwrap());
    state.mark_ready();
    let policy = HttpPolicy {
        batch_body_limit_bytes: 1000,
        ..HttpPolicy::default()
    };
    let small = router_with(state, &policy);
    let (few, _) = points(100, 3);
    let body = serde_json::to_vec(&json!({ "points": few })).unwrap();
    let declared = Request::post("/effort/batch")
        .header("content-length", body.len())
        .body(Body::from(body.clone()))
        .unwrap();
    // Without a Content-Length the body is refused while it is read.
    let streamed = Request::post("/effort/batch")
        .body(Body::from(body))
        .unwrap();
    for request in [declared, streamed] {
        let reply = send(&small, request).await;
        assert_eq!(reply.status, StatusCode::PAYLOAD_TOO_LARGE);
        assert_eq!(reply.content_type, "application/problem+json");
        let detail = reply.json()["detail"].as_str().unwrap().to_string();
        assert!(
            detail.contains("1000 bytes") && detail.contains("/effort/batch"),
            "{detail}"
        );
    }
}
