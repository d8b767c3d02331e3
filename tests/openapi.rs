//! The committed `openapi.yaml` is exactly what the handlers generate, and its ranges and enums
//! are the code's validation constants — so the contract cannot drift from the service.

mod common;

use std::collections::BTreeSet;

use serde_json::Value;

use elbow_effort::dataset::query::{MAX_ANGLE_DEG, MAX_LOAD_N, MAX_MASS_KG, MIN_ANGLE_DEG};
use elbow_effort::dataset::Method;
use elbow_effort::http::routes::effort::EFFORT_PARAMETERS;
use elbow_effort::muscles::MuscleSelection;

fn spec() -> Value {
    serde_json::to_value(elbow_effort::http::openapi()).unwrap()
}

fn effort_parameter(spec: &Value, name: &str) -> Value {
    spec["paths"]["/effort"]["get"]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == name)
        .unwrap_or_else(|| panic!("/effort documents no parameter '{name}'"))
        .clone()
}

#[test]
fn committed_openapi_yaml_matches_the_generated_document() {
    let committed =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml")).unwrap();
    let generated = elbow_effort::http::openapi_yaml();
    assert!(
        committed.trim_end() == generated.trim_end(),
        "openapi.yaml is stale: regenerate it with `cargo run --release -- openapi > openapi.yaml`"
    );
}

#[test]
fn the_document_is_openapi_3_1() {
    assert!(spec()["openapi"].as_str().unwrap().starts_with("3.1"));
}

#[test]
fn effort_parameters_are_exactly_those_the_parser_accepts() {
    let spec = spec();
    let documented: Vec<String> = spec["paths"]["/effort"]["get"]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(documented, EFFORT_PARAMETERS);
}

#[test]
fn effort_ranges_are_the_validation_constants() {
    let spec = spec();
    for (name, min, max) in [
        ("angle", MIN_ANGLE_DEG, MAX_ANGLE_DEG),
        ("load", 0.0, MAX_LOAD_N),
        ("mass_kg", 0.0, MAX_MASS_KG),
    ] {
        let schema = &effort_parameter(&spec, name)["schema"];
        assert_eq!(schema["minimum"].as_f64(), Some(min), "{name} minimum");
        assert_eq!(schema["maximum"].as_f64(), Some(max), "{name} maximum");
    }
}

#[test]
fn effort_enums_are_the_names_the_code_accepts() {
    let spec = spec();
    let names = |param: &str| -> BTreeSet<String> {
        effort_parameter(&spec, param)["schema"]["enum"]
            .as_array()
            .unwrap_or_else(|| panic!("{param} has no enum"))
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect()
    };
    let accepted: BTreeSet<String> = MuscleSelection::accepted_names()
        .into_iter()
        .map(String::from)
        .collect();
    assert_eq!(names("muscle"), accepted);
    for name in &accepted {
        assert!(MuscleSelection::parse(name).is_ok(), "{name}");
    }
    let methods: BTreeSet<String> = Method::NAMES.iter().map(|s| s.to_string()).collect();
    assert_eq!(names("method"), methods);
}

/// Every documented path is served (the reverse holds by construction: routes are only added
/// through utoipa-axum's `routes!`, which documents them).
#[tokio::test]
async fn every_documented_path_is_routed() {
    let app = common::app();
    let spec = spec();
    for (path, item) in spec["paths"].as_object().unwrap() {
        for method in item.as_object().unwrap().keys() {
            let uri = if path.starts_with("/jobs/") {
                path.replace("{id}", "00000000-0000-4000-8000-000000000000")
            } else {
                path.replace("{id}", "paper")
            };
            let uri = if uri == "/effort" {
                "/effort?muscle=all&angle=90&load=10".to_string()
            } else {
                uri
            };
            let request = axum::http::Request::builder()
                .method(method.to_uppercase().as_str())
                .uri(&uri)
                .header("content-type", "application/json")
                .body(axum::body::Body::from(if method == "post" {
                    "{}"
                } else {
                    ""
                }))
                .unwrap();
            let reply = common::send(&app, request).await;
            // The route exists when the router did not answer with its own 404/405: a handler
            // may still refuse (an unknown job, an empty body), in its own words.
            let body = reply.text();
            assert!(
                reply.status != axum::http::StatusCode::METHOD_NOT_ALLOWED
                    && !body.contains("no route"),
                "{method} {uri}: {} {body}",
                reply.status
            );
            if method == "get" && !path.starts_with("/jobs/") {
                assert!(
                    reply.status.is_success(),
                    "{method} {uri}: {}",
                    reply.status
                );
            }
        }
    }
}
