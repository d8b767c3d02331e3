//! Every bad input of the effort API gets its status and an RFC 9457 problem+json body naming the
//! offending parameter; nothing panics or answers 500.

use axum::http::StatusCode;

use crate::common::{self, app, get};

/// (query, expected status, parameter the problem must name).
const BAD_EFFORT_QUERIES: &[(&str, u16, &str)] = &[
    // 400: missing, malformed, repeated, unknown.
    ("angle=90&load=100", 400, "muscle"),
    ("muscle=long_biceps&load=100", 400, "angle"),
    ("muscle=long_biceps&angle=90", 400, "load"),
    ("muscle=long_biceps&angle=ninety&load=100", 400, "angle"),
    ("muscle=long_biceps&angle=90&load=heavy", 400, "load"),
    ("muscle=long_biceps&angle=90&load=", 400, "load"),
    (
        "muscle=long_biceps&angle=90&load=100&dataset=",
        400,
        "dataset",
    ),
    (
        "muscle=long_biceps&angle=90&load=100&mass_kg=10",
        400,
        "load",
    ),
    (
        "muscle=long_biceps&angle=90&angle=91&load=100",
        400,
        "angle",
    ),
    ("muscle=long_biceps&angel=90&load=100", 400, "angel"),
    (
        "muscle=long_biceps&angle=90&load=100&method=spline",
        400,
        "method",
    ),
    (
        "muscle=long_biceps&angle=90&load=100&include_forearm=maybe",
        400,
        "include_forearm",
    ),
    (
        "muscle=long_biceps&angle=90&load=100&extrapolate=1",
        400,
        "extrapolate",
    ),
    // 404: unknown muscle or dataset, or a muscle the dataset lacks.
    ("muscle=biceps&angle=90&load=100", 404, "muscle"),
    (
        "muscle=long_biceps&angle=90&load=100&dataset=nope",
        404,
        "dataset",
    ),
    // Blanks are a value (the spec says minLength 1, not "no blanks"): no such dataset.
    (
        "muscle=long_biceps&angle=90&load=100&dataset=%20",
        404,
        "dataset",
    ),
    (
        "muscle=brachialis&angle=90&load=100&dataset=paper",
        404,
        "muscle",
    ),
    // 422: out of range.
    ("muscle=long_biceps&angle=30&load=100", 422, "angle"),
    ("muscle=long_biceps&angle=170&load=100", 422, "angle"),
    (
        "muscle=long_biceps&angle=190&load=100&extrapolate=true",
        422,
        "angle",
    ),
    (
        "muscle=long_biceps&angle=-5&load=100&extrapolate=true",
        422,
        "angle",
    ),
    ("muscle=long_biceps&angle=NaN&load=100", 422, "angle"),
    ("muscle=long_biceps&angle=90&load=-1", 422, "load"),
    ("muscle=long_biceps&angle=90&load=NaN", 422, "load"),
    ("muscle=long_biceps&angle=90&load=inf", 422, "load"),
    ("muscle=long_biceps&angle=90&load=10001", 422, "load"),
    ("muscle=long_biceps&angle=90&mass_kg=-3", 422, "mass_kg"),
    ("muscle=long_biceps&angle=90&mass_kg=1e6", 422, "mass_kg"),
];

#[tokio::test]
async fn every_bad_effort_query_gets_its_status_and_a_problem_naming_the_parameter() {
    let app = app();
    let mut failures = Vec::new();
    for &(query, status, parameter) in BAD_EFFORT_QUERIES {
        let reply = get(&app, &format!("/effort?{query}")).await;
        let ok = reply.status.as_u16() == status
            && reply.content_type == "application/problem+json"
            && {
                let body = reply.json();
                body["status"] == status
                    && body["parameter"] == parameter
                    && body["type"]
                        .as_str()
                        .is_some_and(|t| t.starts_with("urn:elbow-effort:problem:"))
                    && body["title"].is_string()
                    && body["detail"].as_str().is_some_and(|d| !d.is_empty())
            };
        if !ok {
            failures.push(format!(
                "{query}: expected {status} naming '{parameter}', got {} {} {}",
                reply.status,
                reply.content_type,
                reply.text()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[tokio::test]
async fn not_found_problems_list_the_valid_ids() {
    let app = app();
    let muscle = get(&app, "/effort?muscle=biceps&angle=90&load=100")
        .await
        .json();
    let valid: Vec<&str> = muscle["valid"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(
        valid.contains(&"long_biceps") && valid.contains(&"flexors") && valid.contains(&"TRImed")
    );
    let dataset = get(&app, "/datasets/nope/sweep").await;
    assert_eq!(dataset.status, StatusCode::NOT_FOUND);
    let ids = dataset.json()["valid"].clone();
    assert!(
        ids.as_array().unwrap().iter().any(|v| v == "paper")
            && ids.as_array().unwrap().iter().any(|v| v == "fe"),
        "{ids}"
    );
    let lacking = get(
        &app,
        "/effort?muscle=brachialis&angle=90&load=100&dataset=paper",
    )
    .await
    .json();
    assert_eq!(lacking["valid"].as_array().unwrap().len(), 5);
}

#[tokio::test]
async fn unknown_routes_and_methods_are_problems_too() {
    let app = app();
    let missing = get(&app, "/nowhere").await;
    assert_eq!(missing.status, StatusCode::NOT_FOUND);
    assert_eq!(missing.content_type, "application/problem+json");
    let wrong_method = common::send(
        &app,
        axum::http::Request::delete("/effort")
            .body(axum::body::Body::empty())
            .unwrap(),
    )
    .await;
    assert_eq!(wrong_method.status, StatusCode::METHOD_NOT_ALLOWED);
    assert_eq!(wrong_method.content_type, "application/problem+json");
    let bad_format = get(&app, "/datasets/paper/sweep?format=xml").await;
    assert_eq!(bad_format.status, StatusCode::BAD_REQUEST);
    assert_eq!(bad_format.json()["parameter"], "format");
}

/// A sweep of odd inputs: whatever they are, the answer is a 2xx or a 4xx problem, never a 5xx.
#[tokio::test]
async fn odd_inputs_never_produce_a_server_error() {
    let app = app();
    let raw = [
        "", "0", "-0", "1e308", "-1e308", "1e-320", "180", "44", "164", "%00", "%FF", "NaN", "0x10",
    ];
    let encoded = ["😀", "+inf", " 90", "90&&"]
        .map(|v| form_urlencoded::byte_serialize(v.as_bytes()).collect::<String>());
    let values: Vec<&str> = raw
        .iter()
        .copied()
        .chain(encoded.iter().map(String::as_str))
        .collect();
    for angle in &values {
        for load in &values {
            let uri = format!(
                "/effort?muscle=all&angle={angle}&load={load}&extrapolate=true&method=surface"
            );
            let reply = get(&app, &uri).await;
            assert!(
                reply.status.is_success() || reply.status.is_client_error(),
                "{uri}: {} {}",
                reply.status,
                reply.text()
            );
            if reply.status.is_client_error() {
                assert_eq!(reply.content_type, "application/problem+json", "{uri}");
            }
        }
    }
}
