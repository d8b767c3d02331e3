//! The questions the page's forms ask, one small description each ([`PageOperation`]): the API
//! route it mirrors, its fields, and how the route's answer is put in words and marked on the
//! plots. The page draws one form per entry of [`OPERATIONS`] and answers a submitted one
//! (`GET /?op=<id>&…`, no script needed) through the route's own parser and use case, so the
//! words state exactly what the API answers.
//!
//! Adding an operation (say `/limits`) is one more entry: its fields, and an `answer` function
//! that calls the route's parser and application function and returns the sentences and the
//! plot marks (for the safe intervals, a `/plots/curves.svg` parameter that shades them, once
//! that plot draws it).

use crate::app::effort::{evaluate, EffortResponse};
use crate::dataset::Effort;
use crate::http::error::ApiError;
use crate::http::routes::effort::parse_query;
use crate::http::state::AppState;
use crate::muscles::Muscle;

use super::html::escape;

/// One form of the page.
pub struct PageOperation {
    /// The form's name: `op=<id>` in the page's query, `<id>-form` the form's element id and
    /// `<id>-<field>` its fields' ids.
    pub id: &'static str,
    /// The API route the form asks, named beside the form.
    pub route: &'static str,
    pub heading: &'static str,
    pub button: &'static str,
    pub fields: &'static [Field],
    /// The route's answer to the form's query (without `op`), as the page shows it; a refusal
    /// is the route's own problem.
    pub answer: fn(&AppState, Option<&str>) -> Result<Answered, ApiError>,
}

/// One field of a form: its query parameter, label, kind, default and help.
pub struct Field {
    pub name: &'static str,
    pub label: &'static str,
    pub input: Input,
    /// The value before anything is asked ("" for a dataset: the service's default).
    pub default: &'static str,
    pub help: Option<&'static str>,
}

/// What kind of control a field is.
pub enum Input {
    /// A muscle, an alias or a group (`all`, `flexors`, `extensors` first).
    Muscle,
    /// One of the datasets the service has loaded.
    Dataset,
    /// A required number in [min, max].
    Number { min: f64, max: f64 },
    /// One of fixed (value, label) choices.
    Choice(&'static [(&'static str, &'static str)]),
}

/// An answer as the page shows it.
pub struct Answered {
    /// One sentence per muscle, HTML (escaped), each force in a `<strong class="effort">`.
    pub sentences: Vec<String>,
    /// How it was obtained, in words (dataset and method).
    pub provenance: String,
    /// The query parameters of `/plots/curves.svg` that mark this answer; they replace the
    /// form's own (dataset, load, method, include_forearm) where they name the same one.
    pub curves_marks: Vec<(&'static str, String)>,
    /// The muscle whose Eq. 12 surface is shown beside the answer.
    pub surface_muscle: Option<Muscle>,
}

/// The page's forms, in the order shown; the first answers a query without `op`.
pub const OPERATIONS: &[PageOperation] = &[EFFORT];

/// The operation named `id`; without one, the first.
pub fn operation(id: Option<&str>) -> Option<&'static PageOperation> {
    match id {
        None => OPERATIONS.first(),
        Some(id) => OPERATIONS.iter().find(|op| op.id == id),
    }
}

const EFFORT: PageOperation = PageOperation {
    id: "effort",
    route: "/effort",
    heading: "Ask for an effort",
    button: "Compute the effort",
    fields: &[
        Field {
            name: "muscle",
            label: "Muscle or group",
            input: Input::Muscle,
            default: "long_biceps",
            help: None,
        },
        Field {
            name: "angle",
            label: "Aperture angle (deg)",
            input: Input::Number {
                min: 0.0,
                max: 180.0,
            },
            default: "119",
            help: Some("180 = fully extended; the built-in datasets span 44–164."),
        },
        Field {
            name: "load",
            label: "Load at the wrist (N)",
            input: Input::Number {
                min: 0.0,
                max: 10_000.0,
            },
            default: "235",
            help: Some("A 15 kg dumbbell is about 147 N."),
        },
        Field {
            name: "dataset",
            label: "Dataset",
            input: Input::Dataset,
            default: "",
            help: None,
        },
        Field {
            name: "method",
            label: "Method",
            input: Input::Choice(&[
                ("curve", "curve (Eq. 4 scaled by the load, Eq. 8)"),
                ("surface", "surface (Eq. 12)"),
            ]),
            default: "curve",
            help: None,
        },
        Field {
            name: "include_forearm",
            label: "Forearm's own weight",
            input: Input::Choice(&[
                ("true", "yes: add the forearm's weight"),
                ("false", "no: the load already includes it"),
            ]),
            default: "true",
            help: None,
        },
    ],
    answer: effort_answer,
};

/// `/effort`'s answer: a sentence per muscle; the curves plot rings each at the angle.
fn effort_answer(state: &AppState, query: Option<&str>) -> Result<Answered, ApiError> {
    let request = parse_query(query)?;
    let response = evaluate(&state.registry, &request)?;
    let efforts: Vec<&Effort> = match &response {
        EffortResponse::One(e) => vec![e],
        EffortResponse::Group(g) => g.results.iter().collect(),
    };
    let first = efforts.first().copied();
    let provenance = first.map_or_else(String::new, |e| {
        format!(
            "From dataset {}, method {}.",
            escape(&e.dataset),
            e.method.name()
        )
    });
    let mut curves_marks = vec![
        ("muscle", request.selection.to_string()),
        ("angle", request.query.angle_deg.to_string()),
        ("load", request.query.load_n.to_string()),
        ("method", request.query.method.name().to_string()),
        ("include_forearm", request.query.include_forearm.to_string()),
    ];
    if let Some(e) = first {
        curves_marks.push(("dataset", e.dataset.clone()));
    }
    if request.query.extrapolate {
        curves_marks.push(("extrapolate", "true".into()));
    }
    Ok(Answered {
        sentences: efforts.iter().map(|e| effort_in_words(e)).collect(),
        provenance,
        curves_marks,
        surface_muscle: first.map(|e| e.muscle),
    })
}

/// One muscle's answer as a sentence; the force shown to 0.1 N.
fn effort_in_words(e: &Effort) -> String {
    let mut s = format!(
        "<strong>{name}</strong> must develop <strong class=\"effort\">{effort:.1} N</strong> \
(95% band {lo:.1}–{hi:.1} N), {pct:.1}% of its maximum isometric force of {fmax:.1} N, to hold \
{load:.1} N at the wrist at an aperture of {angle:.1}° (equivalent wrist load W = {w:.1} N).",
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
    s
}
