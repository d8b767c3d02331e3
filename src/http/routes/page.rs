//! The people's face of the service: `GET /` (one page: the effort form and its answer in
//! words, the curves and surface plots, safe angles and capacity, a jobs panel), `GET /explorer`
//! (the OpenAPI operations with a try-it form) and `GET /assets/{name}` (their style and script).
//! Everything is in the binary (`include_str!`), nothing is fetched from elsewhere.
//!
//! The page works without JavaScript: its plots are `<img>` of the SVG routes and its form is a
//! plain GET form that this handler answers through the same parsing and use case as `/effort`
//! (so the answer in words is the API's answer). Script only adds interaction: plots that follow
//! the form as it changes, the `/limits` and `/capacity` forms, the jobs panel, the try-it form.
//! These pages are not API operations, so they are not in the OpenAPI document.

use std::fmt::Write as _;
use std::sync::OnceLock;

use axum::extract::{Path, State};
use axum::http::{header, HeaderValue, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use serde_json::Value;

use crate::app::effort::{evaluate, EffortResponse};
use crate::dataset::{Effort, Method};
use crate::http::error::ApiError;
use crate::http::plot::escape_xml as escape;
use crate::http::routes::effort::{parse_query, EFFORT_PARAMETERS};
use crate::http::state::AppState;
use crate::muscles::{Muscle, MuscleSelection};

const PAGE_CSS: &str = include_str!("../assets/page.css");
const PAGE_JS: &str = include_str!("../assets/page.js");
const EXPLORER_JS: &str = include_str!("../assets/explorer.js");

/// The form's values before anything is asked: the README's example question.
const DEFAULT_MUSCLE: &str = "long_biceps";
const DEFAULT_ANGLE: &str = "119";
const DEFAULT_LOAD: &str = "235";

/// The page routes, merged into the service beside the API's.
pub fn router() -> Router<AppState> {
    Router::new()
        .route("/", get(index))
        .route("/explorer", get(explorer))
        .route("/assets/{name}", get(asset))
}

/// The form's fields as given (for refilling the form), by name.
struct FormValues(Vec<(String, String)>);

impl FormValues {
    fn read(raw: Option<&str>) -> Self {
        let pairs = form_urlencoded::parse(raw.unwrap_or("").as_bytes())
            .filter(|(name, _)| EFFORT_PARAMETERS.contains(&name.as_ref()))
            .map(|(n, v)| (n.into_owned(), v.into_owned()))
            .collect();
        Self(pairs)
    }

    fn get<'a>(&'a self, name: &str, default: &'a str) -> &'a str {
        self.0
            .iter()
            .find(|(n, _)| n == name)
            .map_or(default, |(_, v)| v.as_str())
    }
}

/// `GET /`: the page; with the form's query, its answer too (or the problem, in words, with the
/// problem's status).
async fn index(State(state): State<AppState>, uri: Uri) -> Response {
    let values = FormValues::read(uri.query());
    let asked = uri.query().is_some_and(|q| !q.is_empty());
    let outcome = asked.then(|| {
        parse_query(uri.query()).and_then(|r| Ok(evaluate(&state.registry, &r)?))
    });
    let status = match &outcome {
        Some(Err(err)) => err.status(),
        _ => StatusCode::OK,
    };
    let html = render_index(&state, &values, outcome.as_ref());
    html_response(status, html)
}

fn render_index(
    state: &AppState,
    values: &FormValues,
    outcome: Option<&Result<EffortResponse, ApiError>>,
) -> String {
    let default_dataset = state
        .registry
        .default_dataset()
        .map(|d| d.info.id.clone())
        .unwrap_or_default();
    let dataset = values.get("dataset", &default_dataset).to_string();
    let answer: Option<Vec<&Effort>> = match outcome {
        Some(Ok(EffortResponse::One(e))) => Some(vec![e]),
        Some(Ok(EffortResponse::Group(g))) => Some(g.results.iter().collect()),
        _ => None,
    };
    let mut html = String::with_capacity(16 * 1024);
    html.push_str(&head("elbow-effort — muscle efforts at the elbow"));
    html.push_str(
        "<header><h1>elbow-effort</h1><p>How much force each elbow muscle must develop to hold \
a load at the wrist, from finite-element sweeps and the fits of Eq. 4 and Eq. 12. Angles are \
apertures: 180° = fully extended, 44° = strongly flexed. Loads are vertical at the wrist, down for \
the flexors and up for the extensors.</p><nav aria-label=\"More\"><a href=\"/explorer\">API \
explorer</a> · <a href=\"/openapi.yaml\">openapi.yaml</a> · <a href=\"/datasets\">datasets \
(JSON)</a></nav></header>\n<main>\n",
    );
    html.push_str(&effort_form(state, values, &dataset));
    html.push_str(&answer_section(outcome, answer.as_deref()));
    html.push_str(&plots_section(values, &dataset, answer.as_deref()));
    html.push_str(&limits_section(values, &dataset));
    html.push_str(JOBS_SECTION);
    html.push_str("</main>\n<footer><p>Plots are SVG routes of their own: <code>/plots/curves.svg</code>, \
<code>/plots/surface.svg</code>. Everything on this page works offline.</p></footer>\n");
    html.push_str("<script src=\"/assets/page.js\"></script>\n</body>\n</html>\n");
    html
}

fn head(title: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" \
content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<link rel=\"stylesheet\" \
href=\"/assets/page.css\">\n</head>\n<body>\n",
        escape(title)
    )
}

/// `<option>`s of `choices` (value, label), `selected` marked.
fn options(choices: &[(String, String)], selected: &str) -> String {
    let mut out = String::new();
    for (value, label) in choices {
        let mark = if value == selected { " selected" } else { "" };
        let _ = write!(
            out,
            "<option value=\"{}\"{mark}>{}</option>",
            escape(value),
            escape(label)
        );
    }
    out
}

fn muscle_choices(with_groups: bool) -> Vec<(String, String)> {
    let mut choices: Vec<(String, String)> = Vec::new();
    if with_groups {
        for (id, label) in [
            ("all", "All seven muscles"),
            ("flexors", "Flexors (load down)"),
            ("extensors", "Extensors (load up)"),
        ] {
            choices.push((id.into(), label.into()));
        }
    }
    for m in Muscle::ALL {
        choices.push((m.id().into(), m.display_name().into()));
    }
    choices
}

fn dataset_choices(state: &AppState) -> Vec<(String, String)> {
    state
        .registry
        .all()
        .iter()
        .map(|d| (d.info.id.clone(), format!("{} — {}", d.info.id, d.info.title)))
        .collect()
}

fn yes_no(selected: &str) -> String {
    options(
        &[
            ("true".into(), "yes: add the forearm's weight".into()),
            ("false".into(), "no: the load already includes it".into()),
        ],
        selected,
    )
}

fn effort_form(state: &AppState, values: &FormValues, dataset: &str) -> String {
    let methods: Vec<(String, String)> = [
        ("curve", "curve (Eq. 4 scaled by the load, Eq. 8)"),
        ("surface", "surface (Eq. 12)"),
    ]
    .iter()
    .map(|(v, l)| (v.to_string(), l.to_string()))
    .collect();
    format!(
        "<section aria-labelledby=\"ask\"><h2 id=\"ask\">Ask for an effort</h2>\n\
<form id=\"effort-form\" method=\"get\" action=\"/\" class=\"grid\">\n\
<label for=\"muscle\">Muscle or group</label><select id=\"muscle\" name=\"muscle\">{muscles}</select>\n\
<label for=\"angle\">Aperture angle (deg)</label><input id=\"angle\" name=\"angle\" type=\"number\" \
min=\"0\" max=\"180\" step=\"any\" required value=\"{angle}\" aria-describedby=\"angle-help\">\n\
<small id=\"angle-help\">180 = fully extended; the built-in datasets span 44–164.</small>\n\
<label for=\"load\">Load at the wrist (N)</label><input id=\"load\" name=\"load\" type=\"number\" \
min=\"0\" max=\"10000\" step=\"any\" required value=\"{load}\" aria-describedby=\"load-help\">\n\
<small id=\"load-help\">A 15 kg dumbbell is about 147 N.</small>\n\
<label for=\"dataset\">Dataset</label><select id=\"dataset\" name=\"dataset\">{datasets}</select>\n\
<label for=\"method\">Method</label><select id=\"method\" name=\"method\">{methods}</select>\n\
<label for=\"include_forearm\">Forearm's own weight</label><select id=\"include_forearm\" \
name=\"include_forearm\">{forearm}</select>\n\
<button type=\"submit\">Compute the effort</button>\n</form></section>\n",
        muscles = options(&muscle_choices(true), values.get("muscle", DEFAULT_MUSCLE)),
        angle = escape(values.get("angle", DEFAULT_ANGLE)),
        load = escape(values.get("load", DEFAULT_LOAD)),
        datasets = options(&dataset_choices(state), dataset),
        methods = options(&methods, values.get("method", Method::default().name())),
        forearm = yes_no(values.get("include_forearm", "true")),
    )
}

fn answer_section(
    outcome: Option<&Result<EffortResponse, ApiError>>,
    answer: Option<&[&Effort]>,
) -> String {
    let body = match (outcome, answer) {
        (None, _) => "<p>Fill in the form and press <em>Compute the effort</em>.</p>".to_string(),
        (Some(Err(err)), _) => {
            let problem = err.to_problem();
            format!(
                "<p class=\"problem\" role=\"alert\"><strong>{}</strong>: {}</p>",
                escape(&problem.title),
                escape(&problem.detail)
            )
        }
        (Some(Ok(_)), Some(efforts)) => {
            let mut list = String::from("<ul class=\"answers\">");
            for e in efforts {
                list.push_str(&effort_in_words(e));
            }
            list.push_str("</ul>");
            list
        }
        (Some(Ok(_)), None) => String::new(),
    };
    format!(
        "<section aria-labelledby=\"answer\" aria-live=\"polite\"><h2 id=\"answer\">Answer</h2>\n\
{body}\n</section>\n"
    )
}

/// One muscle's answer as a sentence; the force shown to 0.1 N.
fn effort_in_words(e: &Effort) -> String {
    let mut s = format!(
        "<li data-muscle=\"{id}\"><strong>{name}</strong> must develop <strong class=\"effort\">{effort:.1} N</strong> \
(95% band {lo:.1}–{hi:.1} N), {pct:.1}% of its maximum isometric force of {fmax:.1} N, to hold \
{load:.1} N at the wrist at an aperture of {angle:.1}° (equivalent wrist load W = {w:.1} N).",
        id = e.muscle.id(),
        name = e.muscle.display_name(),
        effort = e.effort_n,
        lo = e.ci95_n[0],
        hi = e.ci95_n[1],
        pct = 100.0 * e.utilization,
        fmax = e.fmax_n,
        load = e.load_n,
        angle = e.angle_deg,
        w = e.wrist_equivalent_load_n,
    );
    if e.slack {
        s.push_str(" It is slack: this load does not call on it.");
    }
    if e.utilization > 1.0 {
        s.push_str(" That is more than it can give.");
    }
    if e.extrapolated {
        s.push_str(" This lies outside the data the fit was made on.");
    }
    s.push_str("</li>");
    s
}

/// A query string of `pairs`, percent-encoded.
fn query_string(pairs: &[(&str, &str)]) -> String {
    form_urlencoded::Serializer::new(String::new())
        .extend_pairs(pairs)
        .finish()
}

fn plots_section(values: &FormValues, dataset: &str, answer: Option<&[&Effort]>) -> String {
    let load = values.get("load", DEFAULT_LOAD);
    let method = values.get("method", Method::default().name());
    let forearm = values.get("include_forearm", "true");
    let asked = answer.map(|_| {
        (
            values.get("muscle", DEFAULT_MUSCLE).to_string(),
            values.get("angle", DEFAULT_ANGLE).to_string(),
        )
    });
    let mut curves = vec![
        ("dataset", dataset),
        ("load", load),
        ("method", method),
        ("include_forearm", forearm),
    ];
    if let Some((muscle, angle)) = &asked {
        curves.push(("muscle", muscle.as_str()));
        curves.push(("angle", angle.as_str()));
    }
    // The surface of the muscle answered for (a group's first), else of the form's muscle.
    let surface_muscle = match answer.and_then(|efforts| efforts.first()) {
        Some(first) => first.muscle.id(),
        None => match MuscleSelection::parse(values.get("muscle", DEFAULT_MUSCLE)) {
            Ok(MuscleSelection::One(m)) => m.id(),
            _ => DEFAULT_MUSCLE,
        },
    };
    let curves_url = format!("/plots/curves.svg?{}", query_string(&curves));
    let surface_url = format!(
        "/plots/surface.svg?{}",
        query_string(&[("muscle", surface_muscle), ("dataset", dataset)])
    );
    let marked = if answer.is_some() {
        " The answer is marked with rings at the chosen angle."
    } else {
        ""
    };
    format!(
        "<section aria-labelledby=\"plots\"><h2 id=\"plots\">Plots</h2>\n\
<figure><img id=\"curves-plot\" src=\"{curves}\" width=\"860\" height=\"520\" alt=\"Required \
force of each muscle against the aperture angle at {load} N: fitted curves, 95% bands and the \
sweep's points.{marked}\"><figcaption>Effort against the angle at the chosen load: lines are the \
fits, shaded bands their 95% confidence, dots the sweep's own points.{marked} <a \
href=\"{curves}\">Open the SVG</a>.</figcaption></figure>\n\
<figure><img id=\"surface-plot\" src=\"{surface}\" width=\"860\" height=\"520\" alt=\"Eq. 12 \
surface of {sm} over angle and equivalent wrist load, with its Fmax contour.\"><figcaption>The \
Eq. 12 surface of one muscle over angle × equivalent wrist load W, the white line where it reaches \
the muscle's Fmax. <a href=\"{surface}\">Open the SVG</a>.</figcaption></figure>\n</section>\n",
        curves = escape(&curves_url),
        surface = escape(&surface_url),
        load = escape(load),
        sm = escape(surface_muscle),
    )
}

fn limits_section(values: &FormValues, dataset: &str) -> String {
    let muscles = options(
        &muscle_choices(true),
        values.get("muscle", DEFAULT_MUSCLE),
    );
    format!(
        "<section aria-labelledby=\"limits\"><h2 id=\"limits\">Safe angles and the largest load</h2>\n\
<p>Where does the effort stay within a limit, and what is the most the wrist may hold at an angle? \
These use <code>/limits</code> and <code>/capacity</code> when this server has them.</p>\n\
<div class=\"pair\">\n\
<form id=\"limits-form\" method=\"get\" action=\"/limits\" class=\"grid\" data-kind=\"limits\">\n\
<label for=\"limits-muscle\">Muscle or group</label><select id=\"limits-muscle\" name=\"muscle\">{muscles}</select>\n\
<label for=\"limits-load\">Load at the wrist (N)</label><input id=\"limits-load\" name=\"load\" \
type=\"number\" min=\"0\" step=\"any\" required value=\"{load}\">\n\
<label for=\"limits-max\">Limit (N)</label><input id=\"limits-max\" name=\"max_effort\" \
type=\"number\" min=\"0\" step=\"any\" required value=\"200\">\n\
<input type=\"hidden\" name=\"dataset\" value=\"{dataset}\">\n\
<button type=\"submit\">Find the safe angles</button>\n\
<output id=\"limits-answer\" class=\"answer\" aria-live=\"polite\"></output>\n</form>\n\
<form id=\"capacity-form\" method=\"get\" action=\"/capacity\" class=\"grid\" data-kind=\"capacity\">\n\
<label for=\"capacity-muscle\">Muscle or group</label><select id=\"capacity-muscle\" name=\"muscle\">{muscles}</select>\n\
<label for=\"capacity-angle\">Aperture angle (deg)</label><input id=\"capacity-angle\" \
name=\"angle\" type=\"number\" min=\"0\" max=\"180\" step=\"any\" required value=\"{angle}\">\n\
<label for=\"capacity-util\">Share of Fmax allowed (0–1)</label><input id=\"capacity-util\" \
name=\"max_utilization\" type=\"number\" min=\"0\" max=\"1\" step=\"any\" required value=\"1\">\n\
<input type=\"hidden\" name=\"dataset\" value=\"{dataset}\">\n\
<button type=\"submit\">Find the largest load</button>\n\
<output id=\"capacity-answer\" class=\"answer\" aria-live=\"polite\"></output>\n</form>\n\
</div>\n</section>\n",
        load = escape(values.get("load", DEFAULT_LOAD)),
        angle = escape(values.get("angle", DEFAULT_ANGLE)),
        dataset = escape(dataset),
    )
}

const JOBS_SECTION: &str = "<section aria-labelledby=\"jobs\"><h2 id=\"jobs\">FE jobs</h2>\n\
<p>Re-solve the finite-element model with your own numbers: one solve (<code>POST /solve</code>) \
or a whole sweep that becomes a dataset (<code>POST /sweeps</code>).</p>\n\
<noscript><p>The jobs panel needs JavaScript; without it, send <code>POST /solve</code> as the \
README shows.</p></noscript>\n\
<form id=\"job-form\" class=\"grid\" hidden>\n\
<label for=\"job-kind\">Job</label><select id=\"job-kind\" name=\"kind\"><option value=\"solve\">one \
solve</option><option value=\"sweeps\">a sweep (new dataset)</option></select>\n\
<label for=\"job-angle\">Aperture angle (deg, solve)</label><input id=\"job-angle\" name=\"angle\" \
type=\"number\" min=\"0\" max=\"180\" step=\"any\" value=\"94\">\n\
<label for=\"job-load\">Load at the wrist (N)</label><input id=\"job-load\" name=\"load\" \
type=\"number\" min=\"0\" step=\"any\" value=\"200\">\n\
<label for=\"job-direction\">Load direction</label><select id=\"job-direction\" name=\"direction\">\
<option value=\"down\">down (flexors)</option><option value=\"up\">up (extensors)</option>\
<option value=\"both\">both</option></select>\n\
<label for=\"job-h\">Mesh size h (mm, optional)</label><input id=\"job-h\" name=\"h\" \
type=\"number\" min=\"0\" step=\"any\">\n\
<label for=\"job-forearm-scale\">Forearm scale (0.5–2, optional)</label><input \
id=\"job-forearm-scale\" name=\"forearm_scale\" type=\"number\" min=\"0.5\" max=\"2\" step=\"any\">\n\
<label for=\"job-forearm-mass\">Forearm mass (kg, optional)</label><input id=\"job-forearm-mass\" \
name=\"forearm_mass_kg\" type=\"number\" min=\"0\" step=\"any\">\n\
<button type=\"submit\">Submit the job</button>\n</form>\n\
<div id=\"job-status\" aria-live=\"polite\"></div>\n\
<div id=\"job-result\"></div>\n</section>\n";

/// `GET /explorer`: every operation of the OpenAPI document with a try-it form (the list is
/// rendered here, so it reads without script; `explorer.js` sends the requests).
async fn explorer() -> Response {
    static PAGE: OnceLock<String> = OnceLock::new();
    let html = PAGE.get_or_init(|| {
        let spec = serde_json::to_value(crate::http::openapi()).unwrap_or(Value::Null);
        render_explorer(&spec)
    });
    html_response(StatusCode::OK, html.clone())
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
/// query string of the examples the document gives.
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
                    names.push(format!("{name} ({})", parameter["in"].as_str().unwrap_or("")));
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
                names.push(format!("{name} ({})", parameter["in"].as_str().unwrap_or("")));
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

/// `GET /assets/{name}`: the page's style and scripts.
async fn asset(Path(name): Path<String>) -> Response {
    let (body, media) = match name.as_str() {
        "page.css" => (PAGE_CSS, "text/css; charset=utf-8"),
        "page.js" => (PAGE_JS, "text/javascript; charset=utf-8"),
        "explorer.js" => (EXPLORER_JS, "text/javascript; charset=utf-8"),
        _ => {
            return ApiError::NotFound {
                parameter: Some("name".into()),
                detail: format!("no asset '{name}'"),
                valid: Some(vec![
                    "page.css".into(),
                    "page.js".into(),
                    "explorer.js".into(),
                ]),
            }
            .into_response()
        }
    };
    let mut response = body.into_response();
    response
        .headers_mut()
        .insert(header::CONTENT_TYPE, HeaderValue::from_static(media));
    response
}

fn html_response(status: StatusCode, html: String) -> Response {
    let mut response = (status, html).into_response();
    response.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/html; charset=utf-8"),
    );
    response
}
