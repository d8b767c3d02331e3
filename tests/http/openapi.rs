//! The committed `openapi.yaml` is exactly what the handlers generate, and its ranges and enums
//! are the code's validation constants — so the contract cannot drift from the service.

use std::collections::BTreeSet;

use serde_json::Value;

use elbow_effort::dataset::query::{
    BUILT_IN_ANGLE_RANGE_DEG, MAX_ANGLE_DEG, MAX_LOAD_N, MAX_MASS_KG, MIN_ANGLE_DEG,
};
use elbow_effort::dataset::Method;
use elbow_effort::http::routes::effort::EFFORT_PARAMETERS;
use elbow_effort::muscles::MuscleSelection;

use crate::common;

fn spec() -> Value {
    serde_json::to_value(elbow_effort::http::openapi()).unwrap()
}

/// `/effort`'s query string is one form-exploded object parameter; its schema is an `allOf` of
/// the fields and the rules that tie them together.
fn effort_query_schema(spec: &Value) -> Value {
    let parameters = spec["paths"]["/effort"]["get"]["parameters"]
        .as_array()
        .unwrap();
    assert_eq!(parameters.len(), 1, "/effort has one object parameter");
    let parameter = &parameters[0];
    assert_eq!(parameter["in"], "query");
    assert_eq!(parameter["style"], "form");
    assert_eq!(parameter["explode"], true);
    assert_eq!(parameter["required"], true);
    assert_eq!(
        parameter["schema"]["$ref"],
        "#/components/schemas/EffortQueryParams"
    );
    spec["components"]["schemas"]["EffortQueryParams"].clone()
}

fn effort_fields(spec: &Value) -> Value {
    effort_query_schema(spec)["allOf"][0].clone()
}

fn effort_parameter(spec: &Value, name: &str) -> Value {
    effort_fields(spec)["properties"][name].clone()
}

fn resolve(spec: &Value, schema: &Value) -> Value {
    match schema["$ref"].as_str() {
        Some(reference) => {
            let name = reference.trim_start_matches("#/components/schemas/");
            spec["components"]["schemas"][name].clone()
        }
        None => schema.clone(),
    }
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
    let fields = effort_fields(&spec);
    let documented: BTreeSet<String> = fields["properties"]
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect();
    let accepted: BTreeSet<String> = EFFORT_PARAMETERS.iter().map(|s| s.to_string()).collect();
    assert_eq!(documented, accepted);
    // The parser refuses any other parameter with a 400, and the spec says so.
    assert_eq!(fields["additionalProperties"], false);
    let required: BTreeSet<&str> = fields["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(required, BTreeSet::from(["muscle", "angle"]));
}

#[test]
fn effort_ranges_are_the_validation_constants() {
    let spec = spec();
    for (name, min, max) in [
        ("angle", MIN_ANGLE_DEG, MAX_ANGLE_DEG),
        ("load", 0.0, MAX_LOAD_N),
        ("mass_kg", 0.0, MAX_MASS_KG),
    ] {
        let schema = effort_parameter(&spec, name);
        assert_eq!(schema["minimum"].as_f64(), Some(min), "{name} minimum");
        assert_eq!(schema["maximum"].as_f64(), Some(max), "{name} maximum");
        // Absent is allowed for the optional ones, null never (a query string has no null).
        assert_eq!(schema["type"], "number", "{name}");
    }
    assert_eq!(effort_parameter(&spec, "dataset")["minLength"], 1);
}

/// Regression (schemathesis ST202 on `load=…&mass_kg=…`): "exactly one of load and mass_kg" is
/// stated as a oneOf of the two, not left to prose, so a spec-valid request is never a 400.
#[test]
fn effort_spec_states_exactly_one_of_load_and_mass_kg() {
    let rule = &effort_query_schema(&spec())["allOf"][1]["oneOf"];
    let required: Vec<Value> = rule
        .as_array()
        .unwrap()
        .iter()
        .map(|branch| branch["required"].clone())
        .collect();
    assert_eq!(
        required,
        [serde_json::json!(["load"]), serde_json::json!(["mass_kg"])]
    );
}

/// Regression (schemathesis ST202 on `angle=0` without `extrapolate`): the dataset's range binds
/// unless `extrapolate=true`, and the range quoted is the one the built-in dataset has.
#[test]
fn effort_spec_states_the_dataset_angle_range_unless_extrapolating() {
    let branches = effort_query_schema(&spec())["allOf"][2]["anyOf"].clone();
    let branches = branches.as_array().unwrap();
    assert_eq!(branches.len(), 2);
    assert_eq!(branches[0]["required"], serde_json::json!(["extrapolate"]));
    assert_eq!(
        branches[0]["properties"]["extrapolate"]["enum"],
        serde_json::json!([true])
    );
    let angle = &branches[1]["properties"]["angle"];
    assert_eq!(angle["minimum"].as_f64(), Some(BUILT_IN_ANGLE_RANGE_DEG[0]));
    assert_eq!(angle["maximum"].as_f64(), Some(BUILT_IN_ANGLE_RANGE_DEG[1]));
    let paper = elbow_effort::dataset::paper::paper_dataset().unwrap();
    assert_eq!(paper.info.angle_range_deg, BUILT_IN_ANGLE_RANGE_DEG);
}

#[test]
fn effort_enums_are_the_names_the_code_accepts() {
    let spec = spec();
    let names = |param: &str| -> BTreeSet<String> {
        resolve(&spec, &effort_parameter(&spec, param))["enum"]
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

/// Every documented path is served (the reverse holds by construction: API routes are only
/// added through utoipa-axum's `routes!`, which documents them; the pages for people, `/`,
/// `/explorer` and `/assets/…`, are not API operations and stay out of the document).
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
            let uri = match uri.as_str() {
                "/effort" => "/effort?muscle=all&angle=90&load=10".to_string(),
                "/plots/curves.svg" => "/plots/curves.svg?load=10".to_string(),
                "/plots/surface.svg" => "/plots/surface.svg?muscle=BRD".to_string(),
                _ => uri,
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
