//! The job bodies of `openapi.yaml` call valid exactly the bodies the service accepts: a table
//! of bodies goes both through a small JSON Schema evaluator over the generated document and
//! through `POST /solve` and `POST /sweeps` of the real router, and the two verdicts must agree.
//! (schemathesis checks the same agreement by random generation in `.ci/run`; this table pins
//! the edges — both angle forms, nulls, repeats, list lengths, ranges, and the two rules each
//! stated as a `not`.)

use axum::body::Body;
use axum::http::{Request, StatusCode};
use serde_json::{json, Value};

use elbow_effort::app::jobs::{length_range_mm, MAX_ANGLES, MIN_SWEEP_ANGLES};
use elbow_effort::model::ModelFile;

use crate::common;

/// A JSON Schema (2020-12) evaluator for the keywords the job bodies use. Numbers compare as
/// f64, as JSON Schema's equality does (94 and 94.0 are the same number).
struct Evaluator {
    spec: Value,
}

impl Evaluator {
    fn resolve<'a>(&'a self, schema: &'a Value) -> &'a Value {
        match schema["$ref"].as_str() {
            Some(r) => {
                &self.spec["components"]["schemas"][r.trim_start_matches("#/components/schemas/")]
            }
            None => schema,
        }
    }

    fn valid(&self, schema: &Value, value: &Value) -> bool {
        let schema = self.resolve(schema);
        let all = |key: &str| {
            schema[key]
                .as_array()
                .is_none_or(|s| s.iter().all(|s| self.valid(s, value)))
        };
        let any = |key: &str| {
            schema[key]
                .as_array()
                .is_none_or(|s| s.iter().any(|s| self.valid(s, value)))
        };
        let one = schema["oneOf"]
            .as_array()
            .is_none_or(|s| s.iter().filter(|s| self.valid(s, value)).count() == 1);
        let not = schema.get("not").is_none_or(|n| !self.valid(n, value));
        all("allOf")
            && any("anyOf")
            && one
            && not
            && self.type_ok(schema, value)
            && self.keywords_ok(schema, value)
    }

    fn type_ok(&self, schema: &Value, value: &Value) -> bool {
        let is = |t: &str| match t {
            "null" => value.is_null(),
            "number" => value.is_number(),
            "integer" => value.as_f64().is_some_and(|v| v.fract() == 0.0),
            "string" => value.is_string(),
            "boolean" => value.is_boolean(),
            "array" => value.is_array(),
            "object" => value.is_object(),
            other => panic!("type {other}"),
        };
        match &schema["type"] {
            Value::Null => true,
            Value::String(t) => is(t),
            Value::Array(ts) => ts.iter().any(|t| is(t.as_str().unwrap())),
            other => panic!("type {other}"),
        }
    }

    fn keywords_ok(&self, schema: &Value, value: &Value) -> bool {
        if let Some(v) = value.as_f64() {
            if schema["minimum"].as_f64().is_some_and(|m| v < m)
                || schema["maximum"].as_f64().is_some_and(|m| v > m)
                || schema["exclusiveMinimum"].as_f64().is_some_and(|m| v <= m)
                || schema["exclusiveMaximum"].as_f64().is_some_and(|m| v >= m)
            {
                return false;
            }
        }
        if let Some(options) = schema["enum"].as_array() {
            if !options.contains(value) {
                return false;
            }
        }
        if let Some(items) = value.as_array() {
            let n = items.len() as u64;
            let distinct = items.iter().enumerate().all(|(i, a)| {
                items[..i].iter().all(|b| match (a.as_f64(), b.as_f64()) {
                    (Some(x), Some(y)) => x != y,
                    _ => a != b,
                })
            });
            if schema["minItems"].as_u64().is_some_and(|m| n < m)
                || schema["maxItems"].as_u64().is_some_and(|m| n > m)
                || (schema["uniqueItems"] == true && !distinct)
                || (!schema["items"].is_null()
                    && !items.iter().all(|i| self.valid(&schema["items"], i)))
            {
                return false;
            }
        }
        if let Some(object) = value.as_object() {
            let properties = schema["properties"].as_object();
            let required_present = schema["required"]
                .as_array()
                .is_none_or(|r| r.iter().all(|k| object.contains_key(k.as_str().unwrap())));
            let known = schema["additionalProperties"] != false
                || object
                    .keys()
                    .all(|k| properties.is_some_and(|p| p.contains_key(k)));
            let each = object.iter().all(|(k, v)| {
                properties
                    .and_then(|p| p.get(k))
                    .is_none_or(|s| self.valid(s, v))
            });
            if !(required_present && known && each) {
                return false;
            }
        }
        true
    }
}

fn body_schema(spec: &Value, path: &str) -> Value {
    spec["paths"][path]["post"]["requestBody"]["content"]["application/json"]["schema"].clone()
}

/// Accepted (202) or refused (400/422) by the route; anything else is a test failure.
async fn accepted(app: &axum::Router, path: &str, body: &Value) -> bool {
    let request = Request::post(path)
        .header("content-type", "application/json")
        .body(Body::from(body.to_string()))
        .unwrap();
    let reply = common::send(app, request).await;
    match reply.status {
        StatusCode::ACCEPTED => true,
        StatusCode::BAD_REQUEST | StatusCode::UNPROCESSABLE_ENTITY => false,
        other => panic!("{path} {body}: {other} {}", reply.text()),
    }
}

fn table() -> Vec<Value> {
    let list = |n: usize| -> Vec<f64> { (0..n).map(|i| 10.0 + 4.0 * i as f64).collect() };
    // The bounds of an absolute segment length, from the default model as the service has it.
    let model = ModelFile::default_model();
    let (upper_min, upper_max) = length_range_mm(model.upper_arm_length_mm());
    let (forearm_min, forearm_max) = length_range_mm(model.forearm_length_mm());
    vec![
        json!({}),
        json!({"angle": 94}),
        json!({"angle": 0}),
        json!({"angle": 180}),
        json!({"angle": -0.5}),
        json!({"angle": 180.5}),
        json!({"angle": null}),
        json!({"angle": 94, "angles": null}),
        json!({"angle": null, "angles": [94, 100]}),
        json!({"angle": 94, "angles": [94]}),
        json!({"angle": 94, "angles": []}),
        json!({"angles": []}),
        json!({"angles": [94]}),
        json!({"angles": [44, 54]}),
        json!({"angles": [44, 54, 64]}),
        json!({"angles": [44, 54, 54.0]}),
        json!({"angles": [44, 54, 181]}),
        json!({"angles": list(MIN_SWEEP_ANGLES - 1)}),
        json!({"angles": list(MIN_SWEEP_ANGLES)}),
        json!({"angles": list(MAX_ANGLES)}),
        json!({"angles": list(MAX_ANGLES + 1)}),
        json!({"angles": null}),
        json!({"angles": "94"}),
        json!({"angle": 90, "h": 0.5}),
        json!({"angle": 90, "h": 20}),
        json!({"angle": 90, "load": -1}),
        json!({"angle": 90, "load": 10000}),
        json!({"angle": 90, "direction": "sideways"}),
        json!({"angle": 90, "direction": null, "model": null}),
        json!({"angle": 90, "bogus": 1}),
        json!({"angle": 90, "model": {"upper_arm_scale": 0.5, "forearm_scale": 2}}),
        json!({"angle": 90, "model": {"upper_arm_scale": 0.49}}),
        json!({"angle": 90, "model": {"upper_arm_scale": 1.1, "upper_arm_length_mm": 300}}),
        json!({"angle": 90, "model": {"upper_arm_scale": null, "upper_arm_length_mm": 300}}),
        json!({"angle": 90, "model": {"forearm_scale": 1.2, "forearm_length_mm": null}}),
        json!({"angle": 90, "model": {"upper_arm_scale": 1.1, "forearm_length_mm": 300}}),
        json!({"angle": null, "angles": null}),
        json!({"angle": 90, "model": {"upper_arm_length_mm": upper_min}}),
        json!({"angle": 90, "model": {"upper_arm_length_mm": upper_max}}),
        json!({"angle": 90, "model": {"upper_arm_length_mm": upper_min - 0.01}}),
        json!({"angle": 90, "model": {"forearm_length_mm": forearm_min}}),
        json!({"angle": 90, "model": {"forearm_length_mm": forearm_max}}),
        json!({"angle": 90, "model": {"forearm_length_mm": forearm_max + 0.01}}),
        json!({"angle": 90, "model": {"upper_arm_mass_kg": 0}}),
        json!({"angle": 90, "model": {"upper_arm_mass_kg": 50, "rod_young_mpa": 1e6}}),
        json!({"angle": 90, "model": {"bone_young_mpa": 0}}),
        json!({"angle": 90, "model": {"bone_young_mpa": 8600}}),
        json!({"angle": 90, "model": {"bone_young_mpa": 1e7}}),
        json!({"angle": 90, "model": {"bone_young_mpa": 1.0001e7}}),
        json!({"angle": 90, "model": {"joint": "cartilage_ties"}}),
        json!({"angle": 90, "model": {"joint": "ball"}}),
        // The whole body null: absent, as any null in these bodies.
        Value::Null,
    ]
}

#[tokio::test]
async fn the_documented_job_bodies_are_exactly_the_accepted_ones() {
    let spec = serde_json::to_value(elbow_effort::http::openapi()).unwrap();
    let evaluator = Evaluator { spec: spec.clone() };
    let app = common::app();
    let mut disagreements = Vec::new();
    let mut verdicts = [0usize; 2];
    for path in ["/solve", "/sweeps"] {
        let schema = body_schema(&spec, path);
        assert!(!schema.is_null(), "{path} documents a JSON body");
        for body in table() {
            let documented = evaluator.valid(&schema, &body);
            let served = accepted(&app, path, &body).await;
            verdicts[usize::from(served)] += 1;
            if documented != served {
                disagreements.push(format!(
                    "{path} {body}: spec says {documented}, service says {served}"
                ));
            }
        }
    }
    assert!(disagreements.is_empty(), "{}", disagreements.join("\n"));
    // A table where everything passes (or fails) would prove nothing.
    assert!(
        verdicts[0] >= 10 && verdicts[1] >= 10,
        "refused/accepted: {verdicts:?}"
    );
}

/// Regression (schemathesis ST201 on `POST /sweeps` without a body): a missing body is the
/// paper's default sweep, so the sweep's body is optional in the spec, and the solve's, which
/// needs an angle, is required.
#[tokio::test]
async fn the_sweep_body_is_optional_and_the_solve_body_required() {
    let spec = serde_json::to_value(elbow_effort::http::openapi()).unwrap();
    let app = common::app();
    for (path, required) in [("/solve", true), ("/sweeps", false)] {
        let documented = spec["paths"][path]["post"]["requestBody"]["required"] == true;
        assert_eq!(documented, required, "{path}");
        let request = Request::post(path).body(Body::empty()).unwrap();
        let reply = common::send(&app, request).await;
        let expected = if required {
            StatusCode::BAD_REQUEST
        } else {
            StatusCode::ACCEPTED
        };
        assert_eq!(reply.status, expected, "{path}: {}", reply.text());
    }
}

/// Each body's examples are bodies the spec calls valid and the route accepts (they are what a
/// reader copies, and the first requests schemathesis sends).
#[tokio::test]
async fn the_body_examples_are_accepted() {
    let spec = serde_json::to_value(elbow_effort::http::openapi()).unwrap();
    let evaluator = Evaluator { spec: spec.clone() };
    let app = common::app();
    for (path, name) in [("/solve", "SolveBody"), ("/sweeps", "SweepBody")] {
        let examples = spec["components"]["schemas"][name]["examples"]
            .as_array()
            .unwrap_or_else(|| panic!("{name} has examples"))
            .clone();
        assert!(!examples.is_empty(), "{name}");
        let schema = body_schema(&spec, path);
        for example in examples {
            assert!(evaluator.valid(&schema, &example), "{path} {example}");
            assert!(accepted(&app, path, &example).await, "{path} {example}");
        }
    }
}
