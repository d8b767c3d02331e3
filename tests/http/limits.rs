//! `GET /limits`, `GET /capacity`, `flexion_deg` and the sharing criteria over HTTP: the answers
//! are the application's, bad inputs get `/effort`'s problems in the same words, and the OpenAPI
//! document lists every parameter on its own.

use std::collections::BTreeSet;

use serde_json::Value;

use elbow_effort::app::capacity::{capacity, CapacityInput};
use elbow_effort::app::limits::{limits, LimitsInput};
use elbow_effort::app::startup::offline_registry;
use elbow_effort::dataset::{Method, MuscleMask, SegmentsCache, Sharing};
use elbow_effort::http::routes::capacity::CAPACITY_PARAMETERS;
use elbow_effort::http::routes::limits::LIMITS_PARAMETERS;

use crate::common::{app, get};

#[tokio::test]
async fn limits_answers_the_applications_answer() {
    let reply = get(
        &app(),
        "/limits?muscle=lateral_triceps&load=150&include_forearm=false&max_effort=200&dataset=paper",
    )
    .await;
    assert_eq!(reply.status, 200, "{}", reply.text());
    let body = reply.json();
    let keys: BTreeSet<&str> = body
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(
        keys,
        BTreeSet::from([
            "dataset",
            "muscle",
            "load_n",
            "limit_n",
            "within_deg",
            "exceeded_deg",
            "angle_range_deg",
            "method",
            "effort_method",
            "sharing",
            "without",
            "include_forearm"
        ])
    );
    let registry = offline_registry().unwrap();
    let request = LimitsInput {
        muscle: "lateral_triceps",
        load_n: Some(150.0),
        mass_kg: None,
        max_effort_n: Some(200.0),
        max_utilization: None,
        dataset: Some("paper"),
        method: Method::Curve,
        include_forearm: false,
        extrapolate: false,
        sharing: Sharing::Fe,
        without: MuscleMask::EMPTY,
    }
    .validate()
    .unwrap();
    let expected =
        serde_json::to_value(limits(&registry, &SegmentsCache::new(None, 1), &request).unwrap())
            .unwrap();
    assert_eq!(body, expected);
    let group = get(
        &app(),
        "/limits?muscle=flexors&mass_kg=12&max_utilization=0.3",
    )
    .await;
    assert_eq!(group.status, 200, "{}", group.text());
    let group = group.json();
    assert_eq!(group["limit_n"], Value::Null);
    assert_eq!(group["by_muscle"].as_array().unwrap().len(), 4);
}

#[tokio::test]
async fn capacity_answers_the_applications_answer() {
    let reply = get(
        &app(),
        "/capacity?muscle=all&flexion_deg=86&dataset=fe&method=surface",
    )
    .await;
    assert_eq!(reply.status, 200, "{}", reply.text());
    let body = reply.json();
    for key in [
        "dataset",
        "muscle",
        "angle_deg",
        "flexion_deg",
        "limit_n",
        "max_load_n",
        "max_mass_kg",
        "limiting_muscle",
        "feasible",
        "reason",
        "method",
        "effort_method",
        "sharing",
        "without",
        "include_forearm",
        "by_muscle",
    ] {
        assert!(body.get(key).is_some(), "{key} missing: {body}");
    }
    assert_eq!(body["angle_deg"], 94.0);
    assert_eq!(body["method"], "exact_affine_in_load");
    assert_eq!(body["effort_method"], "surface");
    let registry = offline_registry().unwrap();
    let request = CapacityInput {
        muscle: "all",
        angle_deg: None,
        flexion_deg: Some(86.0),
        max_effort_n: None,
        max_utilization: None,
        dataset: Some("fe"),
        method: Method::Surface,
        include_forearm: true,
        extrapolate: false,
        sharing: Sharing::Fe,
        without: MuscleMask::EMPTY,
    }
    .validate()
    .unwrap();
    let expected =
        serde_json::to_value(capacity(&registry, &SegmentsCache::new(None, 1), &request).unwrap())
            .unwrap();
    assert_eq!(body, expected);
}

/// (route and query, status, parameter the problem names, the detail's words where they are
/// the rule's own).
const BAD_QUERIES: &[(&str, u16, &str, &str)] = &[
    (
        "/limits?load=100&max_effort=100",
        400,
        "muscle",
        "query parameter 'muscle' is required",
    ),
    (
        "/limits?muscle=brachialis&max_effort=100",
        400,
        "load",
        "query parameter 'load' (or 'mass_kg') is required",
    ),
    (
        "/limits?muscle=brachialis&load=100",
        400,
        "max_effort",
        "query parameter 'max_effort' (or 'max_utilization') is required",
    ),
    (
        "/limits?muscle=brachialis&load=100&max_effort=100&max_utilization=0.5",
        400,
        "max_effort",
        "give either max_effort or max_utilization, not both",
    ),
    (
        "/limits?muscle=brachialis&load=100&max_effort=0",
        422,
        "max_effort",
        "",
    ),
    (
        "/limits?muscle=brachialis&load=100&max_utilization=1.5",
        422,
        "max_utilization",
        "",
    ),
    (
        "/limits?muscle=brachialis&load=-1&max_effort=100",
        422,
        "load",
        "",
    ),
    (
        "/limits?muscle=biceps&load=100&max_effort=100",
        404,
        "muscle",
        "",
    ),
    (
        "/limits?muscle=brachialis&load=100&max_effort=100&dataset=paper",
        404,
        "muscle",
        "",
    ),
    (
        "/limits?muscle=brachialis&load=100&max_effort=100&angle=90",
        400,
        "angle",
        "unknown query parameter 'angle'",
    ),
    (
        "/capacity?muscle=brachialis",
        400,
        "angle",
        "query parameter 'angle' (or 'flexion_deg') is required",
    ),
    (
        "/capacity?muscle=brachialis&angle=90&flexion_deg=90",
        400,
        "angle",
        "give either angle or flexion_deg, not both",
    ),
    ("/capacity?muscle=brachialis&angle=20", 422, "angle", ""),
    (
        "/capacity?muscle=brachialis&flexion_deg=200",
        422,
        "flexion_deg",
        "",
    ),
    (
        "/capacity?muscle=brachialis&angle=90&max_effort=-3",
        422,
        "max_effort",
        "",
    ),
    (
        "/capacity?muscle=brachialis&angle=90&load=3",
        400,
        "load",
        "unknown query parameter 'load'",
    ),
    (
        "/effort?muscle=brachialis&angle=90&flexion_deg=90&load=1",
        400,
        "angle",
        "give either angle or flexion_deg, not both",
    ),
    (
        "/effort?muscle=brachialis&load=1",
        400,
        "angle",
        "query parameter 'angle' (or 'flexion_deg') is required",
    ),
    (
        "/effort?muscle=brachialis&flexion_deg=-1&load=1",
        422,
        "flexion_deg",
        "",
    ),
    (
        "/effort?muscle=brachialis&flexion_deg=150&load=1",
        422,
        "angle",
        "",
    ),
];

#[tokio::test]
async fn bad_inputs_get_effort_s_problems() {
    let app = app();
    let mut failures = Vec::new();
    for &(uri, status, parameter, words) in BAD_QUERIES {
        let reply = get(&app, uri).await;
        let body = reply.json();
        let ok = reply.status.as_u16() == status
            && reply.content_type == "application/problem+json"
            && body["parameter"] == parameter
            && (words.is_empty() || body["detail"] == words);
        if !ok {
            failures.push(format!(
                "{uri}: expected {status} '{parameter}' '{words}', got {} {body}",
                reply.status
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `flexion_deg=θ` is `angle=180−θ`: the same answer, which carries both.
#[tokio::test]
async fn effort_accepts_flexion_and_answers_both_angles() {
    let app = app();
    let by_angle = get(&app, "/effort?muscle=all&angle=119&load=235")
        .await
        .json();
    let by_flexion = get(&app, "/effort?muscle=all&flexion_deg=61&load=235")
        .await
        .json();
    assert_eq!(by_angle, by_flexion);
    for e in by_angle["results"].as_array().unwrap() {
        assert_eq!(e["angle_deg"], 119.0);
        assert_eq!(e["flexion_deg"], 61.0);
        assert!(e["elbow_moment_nm"].is_number(), "{e}");
    }
    let fe = get(
        &app,
        "/effort?muscle=brachioradialis&angle=119&load=235&dataset=fe",
    )
    .await
    .json();
    assert!(fe["elbow_moment_nm"].as_f64().unwrap() > 0.0);
    let paper = get(
        &app,
        "/effort?muscle=long_biceps&angle=119&load=235&dataset=paper",
    )
    .await
    .json();
    assert_eq!(paper["elbow_moment_nm"], Value::Null);
}

/// The operation's query parameters; the one other it has is the caching layer's
/// `If-None-Match` header (`caching.rs` checks it against the service).
fn query_parameters(path: &str) -> Vec<Value> {
    let spec = serde_json::to_value(elbow_effort::http::openapi()).unwrap();
    let all = spec["paths"][path]["get"]["parameters"].as_array().unwrap();
    let (query, other): (Vec<Value>, Vec<Value>) =
        all.iter().cloned().partition(|p| p["in"] == "query");
    let other: Vec<&str> = other.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(other, ["If-None-Match"], "{path}");
    query
}

/// Each parameter is its own query parameter (what generated clients need), named as the
/// parser accepts them; only `muscle` is required.
#[test]
fn limits_and_capacity_document_every_parameter_on_its_own() {
    for (path, accepted) in [
        ("/limits", &LIMITS_PARAMETERS),
        ("/capacity", &CAPACITY_PARAMETERS),
    ] {
        let parameters = query_parameters(path);
        let names: Vec<&str> = parameters
            .iter()
            .map(|p| p["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, accepted.to_vec(), "{path}");
        for p in &parameters {
            assert_eq!(p["in"], "query", "{path} {p}");
            assert_eq!(p["required"], p["name"] == "muscle", "{path} {p}");
        }
        let utilization = parameters
            .iter()
            .find(|p| p["name"] == "max_utilization")
            .unwrap();
        assert_eq!(utilization["schema"]["exclusiveMinimum"], 0.0, "{path}");
        assert_eq!(utilization["schema"]["maximum"], 1.0, "{path}");
    }
}

/// `sharing` and `without` on every effort-producing route answer what the application answers
/// for the same question, name the criterion, and are refused in the same words everywhere.
#[tokio::test]
async fn every_effort_route_takes_the_sharing_and_names_it() {
    let app = app();
    let routes = [
        "/effort?muscle=flexors&angle=94&load=150",
        "/limits?muscle=flexors&load=100&max_utilization=0.8",
        "/capacity?muscle=flexors&angle=94",
        "/plots/curves.svg?muscle=flexors&load=100&shade_max_effort=150",
    ];
    for route in routes {
        for sharing in ["fe", "rigid", "static_optimization"] {
            let reply = get(&app, &format!("{route}&sharing={sharing}")).await;
            assert_eq!(reply.status, 200, "{route} {sharing}: {}", reply.text());
            if route.starts_with("/plots") {
                continue;
            }
            let body = reply.json();
            let named = body["sharing"]
                .as_str()
                .or_else(|| body["results"][0]["sharing"].as_str());
            assert_eq!(named, Some(sharing), "{route}: {body}");
        }
        // The paper's table has no geometry: the geometric criteria are a 422 naming `sharing`.
        let reply = get(&app, &format!("{route}&sharing=rigid&dataset=paper")).await;
        assert_eq!(reply.status, 422, "{route}: {}", reply.text());
        assert_eq!(reply.json()["parameter"], "sharing", "{route}");
        // `without` needs a geometric criterion.
        let reply = get(&app, &format!("{route}&without=brachioradialis")).await;
        assert_eq!(reply.status, 422, "{route}: {}", reply.text());
        assert_eq!(reply.json()["parameter"], "without", "{route}");
        let reply = get(&app, &format!("{route}&sharing=rigid&without=biceps")).await;
        assert_eq!(reply.status, 404, "{route}: {}", reply.text());
        let reply = get(&app, &format!("{route}&sharing=equal")).await;
        assert_eq!(reply.status, 400, "{route}: {}", reply.text());
        assert!(reply.json()["valid"].as_array().unwrap().len() == 3);
    }
    // arm26's flexors (no brachioradialis) at 94°: what the application answers, and three
    // answers where the group has four muscles.
    let reply = get(
        &app,
        "/effort?muscle=flexors&angle=94&load=150&sharing=static_optimization&without=BRD",
    )
    .await;
    let results = reply.json()["results"].as_array().unwrap().clone();
    assert_eq!(results.len(), 3);
    let registry = offline_registry().unwrap();
    let request = elbow_effort::app::effort::EffortInput {
        muscle: "flexors",
        angle_deg: Some(94.0),
        flexion_deg: None,
        load_n: Some(150.0),
        mass_kg: None,
        dataset: None,
        method: Method::Curve,
        include_forearm: true,
        extrapolate: false,
        sharing: Sharing::StaticOptimization,
        without: MuscleMask::parse("brachioradialis").unwrap(),
    }
    .validate()
    .unwrap();
    let answer =
        serde_json::to_value(elbow_effort::app::effort::evaluate(&registry, &request).unwrap())
            .unwrap();
    assert_eq!(answer["results"], serde_json::Value::Array(results));
    // Beyond what the three can hold: 422 on the load, giving the largest one.
    let reply = get(
        &app,
        "/effort?muscle=brachialis&angle=94&load=900&sharing=static_optimization&without=BRD",
    )
    .await;
    assert_eq!(reply.status, 422, "{}", reply.text());
    assert_eq!(reply.json()["parameter"], "load");
    // The batch takes them too, from the query string or the body, and writes them in CSV.
    let body = serde_json::json!({
        "without": "brachioradialis",
        "points": [{"muscle": "flexors", "angle": 94, "load": 150}]
    });
    let request = axum::http::Request::post("/effort/batch?sharing=rigid")
        .header("content-type", "application/json")
        .body(axum::body::Body::from(serde_json::to_vec(&body).unwrap()))
        .unwrap();
    let reply = crate::common::send(&app, request).await;
    assert_eq!(reply.status, 200, "{}", reply.text());
    let point = &reply.json()["results"][0]["results"];
    assert_eq!(point.as_array().unwrap().len(), 3);
    assert!(point
        .as_array()
        .unwrap()
        .iter()
        .all(|e| e["sharing"] == "rigid"));
}
