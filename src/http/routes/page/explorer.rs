//! `GET /explorer`: every operation of the OpenAPI document, listed in HTML (so it reads
//! without script) with a try-it form per operation that `explorer.js` sends to this server.
//! The list is read from the document `/openapi.yaml` serves (kept in the state), so it cannot
//! drift.

use std::fmt::Write as _;

use axum::extract::State;
use axum::http::StatusCode;
use axum::response::Response;
use serde_json::Value;

use crate::http::state::AppState;

use super::html::{escape, head, html_response};

/// `GET /explorer`: every operation of the OpenAPI document with a try-it form (the list is
/// rendered here, so it reads without script; `explorer.js` sends the requests).
pub async fn explorer(State(state): State<AppState>) -> Response {
    html_response(StatusCode::OK, render_explorer(&state.openapi_json))
}

fn render_explorer(spec: &Value) -> String {
    let mut html = head("elbow-effort — API explorer");
    html.push_str(
        "<header><h1>API explorer</h1><p>Every operation of <a href=\"/openapi.yaml\">this \
service's OpenAPI document</a>, with a form to try it against this server. <a href=\"/\">Back to \
the page</a>.</p></header>\n<main>\n<nav aria-label=\"Operations\"><ul class=\"ops\">",
    );
    let operations = operations(spec);
    for op in &operations {
        let _ = write!(
            html,
            "<li><a href=\"#{}\"><code>{} {}</code></a> {}</li>",
            op.anchor,
            op.method.to_uppercase(),
            escape(&op.path),
            escape(&op.summary)
        );
    }
    html.push_str("</ul></nav>\n");
    for op in &operations {
        html.push_str(&operation_section(op));
    }
    html.push_str("</main>\n<script src=\"/assets/explorer.js\"></script>\n</body>\n</html>\n");
    html
}

/// One operation of the document, as the explorer shows it.
struct Operation {
    method: String,
    path: String,
    anchor: String,
    summary: String,
    description: String,
    parameters: Vec<String>,
    example_query: String,
    has_body: bool,
}

fn operations(spec: &Value) -> Vec<Operation> {
    let mut out = Vec::new();
    let Some(paths) = spec["paths"].as_object() else {
        return out;
    };
    for (path, item) in paths {
        let Some(item) = item.as_object() else {
            continue;
        };
        for (method, op) in item {
            if !["get", "post", "put", "delete", "patch"].contains(&method.as_str()) {
                continue;
            }
            let (parameters, example_query) = parameters_of(spec, op);
            let slug: String = path
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
                .collect();
            out.push(Operation {
                method: method.clone(),
                path: path.clone(),
                anchor: format!("op-{method}{slug}")
                    .trim_end_matches('-')
                    .to_string(),
                summary: op["summary"].as_str().unwrap_or("").to_string(),
                description: op["description"].as_str().unwrap_or("").to_string(),
                parameters,
                example_query,
                has_body: op.get("requestBody").is_some(),
            });
        }
    }
    out
}

/// The names of an operation's parameters (an object parameter's properties, expanded) and a
/// query string of the examples the document gives (one of two alternatives, such as `angle`
/// and `flexion_deg`, carries none, so the query is one the server accepts).
fn parameters_of(spec: &Value, op: &Value) -> (Vec<String>, String) {
    let mut names = Vec::new();
    let mut examples: Vec<(String, String)> = Vec::new();
    for parameter in op["parameters"].as_array().into_iter().flatten() {
        let schema = resolve(spec, &parameter["schema"]);
        let fields = match schema["allOf"].get(0) {
            Some(first) => resolve(spec, first),
            None => schema.clone(),
        };
        match fields["properties"].as_object() {
            Some(properties) if parameter["explode"] == Value::Bool(true) => {
                let required = fields["required"].as_array().cloned().unwrap_or_default();
                for (name, property) in properties {
                    names.push(format!(
                        "{name} ({})",
                        parameter["in"].as_str().unwrap_or("")
                    ));
                    // The document's example, else a required choice's first value.
                    let first_choice = || {
                        let is_required = required.iter().any(|r| r == name);
                        let choices = resolve(spec, property)["enum"].get(0).cloned();
                        choices.filter(|_| is_required)
                    };
                    let example = example_text(&property["example"])
                        .or_else(|| first_choice().as_ref().and_then(example_text));
                    if let Some(example) = example {
                        examples.push((name.clone(), example));
                    }
                }
            }
            _ => {
                let name = parameter["name"].as_str().unwrap_or("").to_string();
                names.push(format!(
                    "{name} ({})",
                    parameter["in"].as_str().unwrap_or("")
                ));
                // One parameter each (as `/effort`'s): its example, else a required
                // parameter's first choice.
                let first_choice = || {
                    let is_required = parameter["required"] == Value::Bool(true);
                    schema["enum"].get(0).cloned().filter(|_| is_required)
                };
                let example = example_text(&parameter["example"])
                    .or_else(|| example_text(&schema["example"]))
                    .or_else(|| first_choice().as_ref().and_then(example_text));
                if let (Some(example), Some("query")) = (example, parameter["in"].as_str()) {
                    examples.push((name, example));
                }
            }
        }
    }
    let query = form_urlencoded::Serializer::new(String::new())
        .extend_pairs(examples)
        .finish();
    (names, query)
}

fn example_text(example: &Value) -> Option<String> {
    match example {
        Value::String(s) => Some(s.clone()),
        Value::Number(n) => Some(n.to_string()),
        Value::Bool(b) => Some(b.to_string()),
        _ => None,
    }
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

fn operation_section(op: &Operation) -> String {
    let method = op.method.to_uppercase();
    let parameters = if op.parameters.is_empty() {
        "<p>No parameters.</p>".to_string()
    } else {
        let items: String = op
            .parameters
            .iter()
            .map(|p| format!("<li><code>{}</code></li>", escape(p)))
            .collect();
        format!("<p>Parameters:</p><ul>{items}</ul>")
    };
    let description = op.description.split("\n\n").next().unwrap_or("");
    let body = if op.has_body {
        format!(
            "<label for=\"{a}-body\">JSON body</label><textarea id=\"{a}-body\" name=\"body\" \
rows=\"3\">{{}}</textarea>",
            a = op.anchor
        )
    } else {
        String::new()
    };
    format!(
        "<section id=\"{a}\" class=\"operation\" aria-labelledby=\"{a}-title\"><h2 id=\"{a}-title\">\
<code>{method} {path}</code></h2>\n<p><strong>{summary}</strong></p><p>{description}</p>\n{parameters}\n\
<form class=\"try grid\" data-method=\"{method}\" hidden>\n\
<label for=\"{a}-path\">Path</label><input id=\"{a}-path\" name=\"path\" value=\"{path}\">\n\
<label for=\"{a}-query\">Query string</label><input id=\"{a}-query\" name=\"query\" value=\"{query}\">\n\
{body}<button type=\"submit\">Send {method}</button>\n</form>\n\
<pre class=\"response\" aria-live=\"polite\"></pre>\n</section>\n",
        a = op.anchor,
        path = escape(&op.path),
        summary = escape(&op.summary),
        description = escape(description),
        query = escape(&op.example_query),
    )
}
