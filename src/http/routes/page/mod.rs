//! The people's face of the service: `GET /` (one page: a form per operation of
//! [`operations::OPERATIONS`] with its answer in words, the curves and surface plots that mark
//! it, a jobs panel), `GET /explorer` (the OpenAPI operations with a try-it form, in
//! [`explorer`]) and `GET /assets/{name}` (their style and script). Everything is in the binary
//! (`include_str!`); nothing is fetched from elsewhere.
//!
//! The page works without JavaScript: its plots are `<img>` of the SVG routes and each form is a
//! plain GET form to `/` that this handler answers through the same parsing and use case as the
//! route it mirrors (so the answer in words is the API's answer). Script only adds interaction:
//! plots that follow a form as it changes, and the jobs panel. These pages are not API
//! operations, so they are not in the OpenAPI document.

pub mod explorer;
pub mod html;
pub mod operations;

use std::fmt::Write as _;

use axum::extract::{Path, State};
use axum::http::{header, HeaderValue, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;

use crate::http::error::ApiError;
use crate::http::state::AppState;
use crate::muscles::{Muscle, MuscleSelection};

use html::{escape, head, html_response, options};
use operations::{operation, Answered, Field, Input, PageOperation, OPERATIONS};

const PAGE_CSS: &str = include_str!("../../assets/page.css");
const PAGE_JS: &str = include_str!("../../assets/page.js");
const EXPLORER_JS: &str = include_str!("../../assets/explorer.js");

/// The query parameter that names the form a query comes from.
const OP: &str = "op";
/// What the curves plot is drawn for before anything is answered, besides the fields' defaults.
const PLOT_PARAMETERS: [&str; 4] = ["dataset", "load", "method", "include_forearm"];

/// The page routes, merged into the service beside the API's.
pub fn router() -> Router<AppState> {
    Router::new()
        .route("/", get(index))
        .route("/explorer", get(explorer::explorer))
        .route("/assets/{name}", get(asset))
}

/// The page's query as given, in order (for refilling the forms and for the route asked).
#[derive(Clone)]
struct FormValues(Vec<(String, String)>);

impl FormValues {
    fn read(raw: Option<&str>) -> Self {
        let pairs = form_urlencoded::parse(raw.unwrap_or("").as_bytes())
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

    /// The query the route is asked: everything but `op`, re-encoded (repeats kept, so the
    /// route refuses them as it would).
    fn route_query(&self) -> Option<String> {
        let pairs: Vec<_> = self.0.iter().filter(|(n, _)| n != OP).collect();
        (!pairs.is_empty()).then(|| {
            form_urlencoded::Serializer::new(String::new())
                .extend_pairs(pairs)
                .finish()
        })
    }
}

/// A submitted form: which operation, and its answer or the route's problem.
struct Outcome {
    operation: Option<&'static PageOperation>,
    answer: Result<Answered, ApiError>,
}

/// `GET /`: the page; with a form's query, its answer too (or the problem, in words, with the
/// problem's status).
async fn index(State(state): State<AppState>, uri: Uri) -> Response {
    let values = FormValues::read(uri.query());
    let outcome = if values.0.is_empty() {
        None
    } else {
        // An answer may be FE work (`method=fe`: pose solves): asked off the runtime.
        let (asking, asked) = (state.clone(), values.clone());
        match tokio::task::spawn_blocking(move || ask(&asking, &asked)).await {
            Ok(outcome) => Some(outcome),
            Err(e) => Some(Outcome {
                operation: None,
                answer: Err(ApiError::internal(e)),
            }),
        }
    };
    let status = match &outcome {
        Some(Outcome { answer: Err(e), .. }) => e.status(),
        _ => StatusCode::OK,
    };
    html_response(status, render_index(&state, &values, outcome.as_ref()))
}

fn ask(state: &AppState, values: &FormValues) -> Outcome {
    let named = values
        .0
        .iter()
        .find(|(n, _)| n == OP)
        .map(|(_, v)| v.as_str());
    let Some(op) = operation(named) else {
        let answer = Err(ApiError::NotFound {
            parameter: Some(OP.into()),
            detail: format!("the page has no form '{}'", named.unwrap_or("")),
            valid: Some(OPERATIONS.iter().map(|op| op.id.to_string()).collect()),
        });
        return Outcome {
            operation: None,
            answer,
        };
    };
    Outcome {
        operation: Some(op),
        answer: (op.answer)(state, values.route_query().as_deref()),
    }
}

fn render_index(state: &AppState, values: &FormValues, outcome: Option<&Outcome>) -> String {
    let mut html = String::with_capacity(24 * 1024);
    html.push_str(&head("elbow-effort — muscle efforts at the elbow"));
    html.push_str(
        "<header><h1>elbow-effort</h1><p>How much force each elbow muscle must develop to hold \
a load at the wrist, from finite-element sweeps and the fits of Eq. 4 and Eq. 12. Angles are \
apertures: 180° = fully extended, 44° = strongly flexed. Loads are vertical at the wrist, down for \
the flexors and up for the extensors.</p><nav aria-label=\"More\"><a href=\"/explorer\">API \
explorer</a> · <a href=\"/openapi.yaml\">openapi.yaml</a> · <a href=\"/datasets\">datasets \
(JSON)</a></nav></header>\n<main>\n<div class=\"ask-and-answer\">\n",
    );
    for op in OPERATIONS {
        html.push_str(&form(state, op, values));
    }
    html.push_str(&answer_section(outcome));
    html.push_str("</div>\n");
    let answered = outcome.and_then(|o| o.answer.as_ref().ok());
    html.push_str(&plots_section(state, values, answered));
    html.push_str(JOBS_SECTION);
    html.push_str(
        "</main>\n<footer><p>Plots are SVG routes of their own: <code>/plots/curves.svg</code>, \
<code>/plots/surface.svg</code>. Everything on this page works offline.</p></footer>\n",
    );
    html.push_str("<script src=\"/assets/page.js\"></script>\n</body>\n</html>\n");
    html
}

fn muscle_choices() -> Vec<(String, String)> {
    let groups = [
        ("all", "All seven muscles"),
        ("flexors", "Flexors (load down)"),
        ("extensors", "Extensors (load up)"),
    ];
    groups
        .iter()
        .map(|(id, label)| (id.to_string(), label.to_string()))
        .chain(
            Muscle::ALL
                .iter()
                .map(|m| (m.id().to_string(), m.display_name().to_string())),
        )
        .collect()
}

fn dataset_choices(state: &AppState) -> Vec<(String, String)> {
    state
        .registry
        .all()
        .iter()
        .map(|d| {
            (
                d.info.id.clone(),
                format!("{} — {}", d.info.id, d.info.title),
            )
        })
        .collect()
}

/// The service's default dataset id ("" before any is loaded).
fn default_dataset(state: &AppState) -> String {
    state
        .registry
        .default_dataset()
        .map(|d| d.info.id.clone())
        .unwrap_or_default()
}

/// The value a field shows: what was asked, else its default.
fn shown_value(state: &AppState, values: &FormValues, field: &Field) -> String {
    let default = match field.input {
        Input::Dataset if field.default.is_empty() => default_dataset(state),
        _ => field.default.to_string(),
    };
    values.get(field.name, &default).to_string()
}

/// One operation's form, drawn from its description.
fn form(state: &AppState, op: &PageOperation, values: &FormValues) -> String {
    let id = op.id;
    let mut fields = String::new();
    for field in op.fields {
        let control = format!("{id}-{}", field.name);
        let value = shown_value(state, values, field);
        let described = match field.help {
            Some(_) => format!(" aria-describedby=\"{control}-help\""),
            None => String::new(),
        };
        let _ = write!(
            fields,
            "<label for=\"{control}\">{}</label>",
            escape(field.label)
        );
        let choices = |list: Vec<(String, String)>| {
            format!(
                "<select id=\"{control}\" name=\"{}\"{described}>{}</select>\n",
                field.name,
                options(&list, &value)
            )
        };
        fields.push_str(&match field.input {
            Input::Muscle => choices(muscle_choices()),
            Input::Dataset => choices(dataset_choices(state)),
            Input::Choice(list) => choices(
                list.iter()
                    .map(|(v, l)| (v.to_string(), l.to_string()))
                    .collect(),
            ),
            Input::Number { min, max } => format!(
                "<input id=\"{control}\" name=\"{}\" type=\"number\" min=\"{min}\" max=\"{max}\" \
step=\"any\" required value=\"{}\"{described}>\n",
                field.name,
                escape(&value)
            ),
        });
        if let Some(help) = field.help {
            let _ = writeln!(
                fields,
                "<small id=\"{control}-help\">{}</small>",
                escape(help)
            );
        }
    }
    format!(
        "<section aria-labelledby=\"{id}-heading\"><h2 id=\"{id}-heading\">{heading} \
<small>(<code>GET {route}</code>)</small></h2>\n\
<form id=\"{id}-form\" class=\"ask grid\" method=\"get\" action=\"/\">\n\
<input type=\"hidden\" name=\"{OP}\" value=\"{id}\">\n{fields}\
<button type=\"submit\">{button}</button>\n</form></section>\n",
        heading = escape(op.heading),
        route = escape(op.route),
        button = escape(op.button),
    )
}

fn answer_section(outcome: Option<&Outcome>) -> String {
    let body = match outcome {
        None => "<p>Fill in a form and press its button.</p>".to_string(),
        Some(Outcome {
            answer: Err(err), ..
        }) => {
            let problem = err.to_problem();
            format!(
                "<p class=\"problem\" role=\"alert\"><strong>{}</strong>: {}</p>",
                escape(&problem.title),
                escape(&problem.detail)
            )
        }
        Some(Outcome {
            operation,
            answer: Ok(answered),
        }) => {
            let mut out = String::new();
            if let Some(op) = operation {
                let _ = write!(
                    out,
                    "<p>The answer of <code>GET {}</code>:</p>",
                    escape(op.route)
                );
            }
            out.push_str("<ul class=\"answers\">");
            for sentence in &answered.sentences {
                let _ = write!(out, "<li>{sentence}</li>");
            }
            let _ = write!(
                out,
                "</ul><p class=\"provenance\">{}</p>",
                answered.provenance
            );
            out
        }
    };
    format!(
        "<section id=\"answer-section\" aria-labelledby=\"answer\" aria-live=\"polite\"><h2 \
id=\"answer\">Answer</h2>\n{body}\n</section>\n"
    )
}

/// The first default any form gives the field `name` (the plots' starting point).
fn field_default(state: &AppState, name: &str) -> String {
    OPERATIONS
        .iter()
        .flat_map(|op| op.fields)
        .find(|f| f.name == name)
        .map(|f| shown_value(state, &FormValues(Vec::new()), f))
        .unwrap_or_default()
}

/// The curves plot's query: the forms' defaults, replaced by the answer's marks.
fn curves_query(state: &AppState, answered: Option<&Answered>) -> String {
    let mut pairs: Vec<(&str, String)> = PLOT_PARAMETERS
        .iter()
        .map(|&name| (name, field_default(state, name)))
        .collect();
    for (name, value) in answered.map_or(&[][..], |a| a.curves_marks.as_slice()) {
        match pairs.iter_mut().find(|(n, _)| n == name) {
            Some(pair) => pair.1 = value.clone(),
            None => pairs.push((*name, value.clone())),
        }
    }
    form_urlencoded::Serializer::new(String::new())
        .extend_pairs(pairs)
        .finish()
}

fn plots_section(state: &AppState, values: &FormValues, answered: Option<&Answered>) -> String {
    // The surface of the muscle answered for, else of a single muscle asked, else the default.
    let asked_muscle = match MuscleSelection::parse(values.get("muscle", "")) {
        Ok(MuscleSelection::One(m)) => Some(m),
        _ => None,
    };
    let default_muscle = field_default(state, "muscle");
    let surface_muscle = answered
        .and_then(|a| a.surface_muscle)
        .or(asked_muscle)
        .map_or(default_muscle.as_str(), |m| m.id());
    let dataset = answered
        .and_then(|a| a.curves_marks.iter().find(|(n, _)| *n == "dataset"))
        .map_or_else(|| field_default(state, "dataset"), |(_, v)| v.clone());
    let curves_url = format!("/plots/curves.svg?{}", curves_query(state, answered));
    let surface_url = format!(
        "/plots/surface.svg?{}",
        form_urlencoded::Serializer::new(String::new())
            .extend_pairs([("muscle", surface_muscle), ("dataset", dataset.as_str())])
            .finish()
    );
    let marked = if answered.is_some() {
        " The answer is marked with rings at the chosen angle."
    } else {
        ""
    };
    format!(
        "<section aria-labelledby=\"plots\"><h2 id=\"plots\">Plots</h2>\n\
<figure><img id=\"curves-plot\" src=\"{curves}\" width=\"860\" height=\"520\" alt=\"Required \
force of each muscle against the aperture angle: fitted curves, 95% bands and the sweep's \
points.{marked}\"><figcaption>Effort against the angle at the chosen load: lines are the fits, \
shaded bands their 95% confidence, dots the sweep's own points.{marked} <a href=\"{curves}\">Open \
the SVG</a>.</figcaption></figure>\n\
<figure><img id=\"surface-plot\" src=\"{surface}\" width=\"860\" height=\"520\" alt=\"Eq. 12 \
surface of {sm} over angle and equivalent wrist load, with its Fmax contour.\"><figcaption>The \
Eq. 12 surface of one muscle over angle × equivalent wrist load W, the white line where it reaches \
the muscle's Fmax. <a href=\"{surface}\">Open the SVG</a>.</figcaption></figure>\n</section>\n",
        curves = escape(&curves_url),
        surface = escape(&surface_url),
        sm = escape(surface_muscle),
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
<progress id=\"job-progress\" max=\"1\" value=\"0\" aria-label=\"Job progress\" hidden></progress>\n\
<div id=\"job-status\" aria-live=\"polite\"></div>\n\
<div id=\"job-result\"></div>\n</section>\n";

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
