//! The committed `openapi.yaml` is exactly what the handlers generate, and its ranges and enums
//! are the code's validation constants — so the contract cannot drift from the service.

use std::collections::{BTreeMap, BTreeSet};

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

/// `/effort`'s query parameters: one per query parameter, the form generated clients turn into
/// `muscle`, `angle`, `load` … arguments. (Its one header parameter, `If-None-Match`, is the
/// caching layer's: `caching.rs`.)
fn effort_parameters(spec: &Value) -> Vec<Value> {
    let all = spec["paths"]["/effort"]["get"]["parameters"]
        .as_array()
        .unwrap();
    let (query, other): (Vec<Value>, Vec<Value>) =
        all.iter().cloned().partition(|p| p["in"] == "query");
    let other: Vec<(&str, &str)> = other
        .iter()
        .map(|p| (p["name"].as_str().unwrap(), p["in"].as_str().unwrap()))
        .collect();
    assert_eq!(other, [("If-None-Match", "header")]);
    query
}

/// The schema of one of `/effort`'s parameters.
fn effort_parameter(spec: &Value, name: &str) -> Value {
    effort_parameters(spec)
        .into_iter()
        .find(|p| p["name"] == name)
        .unwrap_or_else(|| panic!("/effort documents no parameter {name}"))["schema"]
        .clone()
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
    let parameters = effort_parameters(&spec());
    let names: Vec<&str> = parameters
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    // In the parser's order, which a generated client's signature follows.
    assert_eq!(names, EFFORT_PARAMETERS);
    for parameter in &parameters {
        // A description on the parameter, where generators put it in the argument's docs.
        assert!(parameter["description"].is_string() || parameter["name"] == "muscle");
        assert!(parameter["schema"]["description"].is_null(), "{parameter}");
    }
    let required: BTreeSet<&str> = parameters
        .iter()
        .filter(|p| p["required"] == true)
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    // `angle` or `flexion_deg`: exactly one, stated as a oneOf of the two.
    assert_eq!(required, BTreeSet::from(["muscle"]));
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

/// Regressions (schemathesis ST202 on `load=…&mass_kg=…` and on `angle=0` without
/// `extrapolate`): the two rules that tie `/effort`'s parameters together cannot be a schema
/// of one parameter, so the operation says that the server enforces them, with the range the
/// built-in datasets have. (`contract.rs` checks that the server does, on a grid of requests.)
#[test]
fn effort_spec_states_the_rules_the_server_enforces() {
    let spec = spec();
    let description = spec["paths"]["/effort"]["get"]["description"]
        .as_str()
        .unwrap()
        .replace('\n', " ");
    assert!(
        description.contains("exactly one of `load` and `mass_kg` (else 400)"),
        "{description}"
    );
    let [lo, hi] = BUILT_IN_ANGLE_RANGE_DEG;
    assert!(
        description.contains(&format!("{lo}–{hi} for the built-in datasets")),
        "{description}"
    );
    assert!(description.contains("without `extrapolate=true`"));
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

/// What client generators cannot turn into code (openapi-python-client 0.29 left out `POST
/// /solve` and `POST /sweeps` over it): a schema to be merged from an `allOf`, a union other
/// than "this or null", or a whole query string as one object parameter. Checked on everything
/// a request is made of — parameters, bodies and the components they refer to. A `not`, which
/// generators pass over, is not walked.
#[test]
fn request_schemas_need_no_merging() {
    let spec = spec();
    let mut walk = Walk {
        spec: &spec,
        seen: BTreeSet::new(),
        problems: Vec::new(),
    };
    for (path, item) in spec["paths"].as_object().unwrap() {
        for (method, operation) in item.as_object().unwrap() {
            let at = format!("{method} {path}");
            for parameter in operation["parameters"].as_array().into_iter().flatten() {
                if parameter["schema"]["type"] == "object" {
                    walk.problems.push(format!("{at}: an object parameter"));
                }
                walk.schema(&parameter["schema"], &at);
            }
            let bodies = operation["requestBody"]["content"].as_object();
            for media in bodies.into_iter().flat_map(|c| c.values()) {
                walk.schema(&media["schema"], &at);
            }
        }
    }
    assert!(walk.seen.contains("#/components/schemas/SolveBody"));
    assert!(walk.seen.contains("#/components/schemas/ModelOverrides"));
    assert!(walk.problems.is_empty(), "{}", walk.problems.join("\n"));
}

struct Walk<'a> {
    spec: &'a Value,
    seen: BTreeSet<String>,
    problems: Vec<String>,
}

impl Walk<'_> {
    fn schema(&mut self, schema: &Value, at: &str) {
        if let Some(reference) = schema["$ref"].as_str() {
            if self.seen.insert(reference.to_string()) {
                self.schema(&resolve(self.spec, schema), reference);
            }
            return;
        }
        if schema.get("allOf").is_some() {
            self.problems.push(format!("{at}: allOf"));
        }
        for key in ["anyOf", "oneOf"] {
            if let Some(branches) = schema[key].as_array() {
                let nulls = branches.iter().filter(|b| b["type"] == "null").count();
                if branches.len() != 2 || nulls != 1 {
                    self.problems
                        .push(format!("{at}: a {key} other than one schema or null"));
                }
            }
        }
        let properties = schema["properties"]
            .as_object()
            .into_iter()
            .flat_map(|p| p.values());
        let nested = ["items", "additionalProperties"]
            .into_iter()
            .map(|key| &schema[key])
            .filter(|s| s.is_object());
        let branches = ["anyOf", "oneOf"]
            .into_iter()
            .flat_map(|key| schema[key].as_array().into_iter().flatten());
        for child in properties.chain(nested).chain(branches) {
            self.schema(child, at);
        }
    }
}

/// The answers that create a job lead a client — and schemathesis' stateful phase — to it: a
/// link to each follow-up operation, with the `id` taken from the answer's body (`Job.id`,
/// always present). A sweep has no field, so no link to `result.vtu`.
#[test]
fn job_answers_link_to_the_job_they_created() {
    let spec = spec();
    let mut operations = BTreeMap::new();
    for (path, item) in spec["paths"].as_object().unwrap() {
        for operation in item.as_object().unwrap().values() {
            operations.insert(operation["operationId"].as_str().unwrap(), path.as_str());
        }
    }
    for (path, expected) in [
        ("/solve", vec!["get_job", "get_result", "get_vtu"]),
        ("/sweeps", vec!["get_job", "get_result"]),
    ] {
        for status in ["200", "202"] {
            let links = spec["paths"][path]["post"]["responses"][status]["links"]
                .as_object()
                .unwrap_or_else(|| panic!("POST {path} {status} has links"));
            let mut targets: Vec<&str> = links
                .values()
                .map(|l| l["operationId"].as_str().unwrap())
                .collect();
            targets.sort_unstable();
            assert_eq!(targets, expected, "POST {path} {status}");
            for link in links.values() {
                let target = operations[link["operationId"].as_str().unwrap()];
                assert!(target.starts_with("/jobs/{id}"), "{target}");
                assert_eq!(
                    link["parameters"],
                    serde_json::json!({"id": "$response.body#/id"})
                );
            }
        }
    }
    let job = &spec["components"]["schemas"]["Job"];
    assert!(job["required"].as_array().unwrap().contains(&"id".into()));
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
                "/limits" => "/limits?muscle=all&load=10&max_utilization=0.5".to_string(),
                "/capacity" => "/capacity?muscle=all&angle=90".to_string(),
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

/// Every `$ref` in the document names a schema it has: a type documented only through a
/// parameter list (`IntoParams`) is not collected on its own, and a generator refuses the whole
/// operation over a dangling reference (openapi-python-client did, for `/plots/surface.svg`).
#[test]
fn every_reference_resolves_to_a_component() {
    fn walk(value: &Value, found: &mut BTreeSet<String>) {
        match value {
            Value::Object(map) => {
                if let Some(Value::String(reference)) = map.get("$ref") {
                    found.insert(reference.clone());
                }
                map.values().for_each(|v| walk(v, found));
            }
            Value::Array(items) => items.iter().for_each(|v| walk(v, found)),
            _ => {}
        }
    }
    let spec = spec();
    let mut references = BTreeSet::new();
    walk(&spec, &mut references);
    assert!(references.len() > 10, "{references:?}");
    let schemas = spec["components"]["schemas"].as_object().unwrap();
    let dangling: Vec<_> = references
        .iter()
        .filter(|r| {
            r.strip_prefix("#/components/schemas/")
                .is_none_or(|name| !schemas.contains_key(name))
        })
        .collect();
    assert!(
        dangling.is_empty(),
        "references without a schema: {dangling:?}"
    );
}
