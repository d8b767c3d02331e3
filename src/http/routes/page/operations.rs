//! The questions the page's forms ask, one small description each ([`PageOperation`]): the API
//! route it mirrors, its fields, and how the route's answer is put in words and marked on the
//! plots. The page draws one form per entry of [`OPERATIONS`] and answers a submitted one
//! (`GET /?op=<id>&…`, no script needed) through the route's own parser and use case, so the
//! words state exactly what the API answers.
//!
//! Adding an operation is one more entry: its fields, and an `answer` function that calls the
//! route's parser and application function and returns the sentences and the plot marks (a
//! `/limits` answer tints the angles over its limit with `/plots/curves.svg`'s
//! `shade_max_effort`).

use crate::app::capacity::{capacity, CapacityAnswer};
use crate::app::effort::{evaluate, EffortResponse};
use crate::app::fe_effort::evaluate_fe;
use crate::app::limits::{limits, LimitsAnswer};
use crate::dataset::{Effort, Method, MuscleMask, Sharing};
use crate::http::error::ApiError;
use crate::http::routes::effort::parse_query;
use crate::http::routes::{capacity as capacity_route, limits as limits_route};
use crate::http::state::AppState;
use crate::muscles::{Muscle, MuscleSelection};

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
pub const OPERATIONS: &[PageOperation] = &[EFFORT, LIMITS, CAPACITY];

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
            input: METHOD_CHOICES,
            default: "curve",
            help: None,
        },
        SHARING_FIELD,
        WITHOUT_FIELD,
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
    let response = if request.query.method == Method::Fe {
        evaluate_fe(&state.registry, &state.fe_cache, &request)?
    } else {
        evaluate(&state.registry, &request)?
    };
    let efforts: Vec<&Effort> = match &response {
        EffortResponse::One(e) => vec![e],
        EffortResponse::Group(g) => g.results.iter().collect(),
    };
    let first = efforts.first().copied();
    let provenance = first.map_or_else(String::new, |e| {
        provenance_of(&e.dataset, e.method.name(), e.sharing, &e.without)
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
    curves_marks.extend(sharing_marks(request.query.sharing, request.query.without));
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

/// One muscle's answer as a sentence; the force shown to 0.1 N. A fitted answer gives its 95%
/// band; a computed one (rigid, static optimisation) has none to give, and static optimisation
/// says its activation.
fn effort_in_words(e: &Effort) -> String {
    let band = match (e.sharing, e.activation) {
        (Sharing::Fe, _) => format!("95% band {:.1}–{:.1} N, ", e.ci95_n[0], e.ci95_n[1]),
        (_, Some(activation)) => format!("activation {activation:.3}, "),
        (_, None) => String::new(),
    };
    let mut s = format!(
        "<strong>{name}</strong> must develop <strong class=\"effort\">{effort:.1} N</strong> \
({band}{pct:.1}% of its maximum isometric force of {fmax:.1} N) to hold \
{load:.1} N at the wrist at an aperture of {angle:.1}° (equivalent wrist load W = {w:.1} N).",
        name = e.muscle.display_name(),
        effort = e.effort_n,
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

/// The fields every form shares after its own: dataset, method and the forearm's weight.
const DATASET_FIELD: Field = Field {
    name: "dataset",
    label: "Dataset",
    input: Input::Dataset,
    default: "",
    help: None,
};
/// The methods every form offers: the two fits, and the FE itself at the pose asked.
const METHOD_CHOICES: Input = Input::Choice(&[
    ("curve", "curve (Eq. 4 scaled by the load, Eq. 8)"),
    ("surface", "surface (Eq. 12)"),
    ("fe", "fe: the FE itself at this pose (no fit; sharing fe)"),
]);
const METHOD_FIELD: Field = Field {
    name: "method",
    label: "Method",
    input: METHOD_CHOICES,
    default: "curve",
    help: None,
};
const SHARING_FIELD: Field = Field {
    name: "sharing",
    label: "How the muscles share the moment",
    input: Input::Choice(&[
        ("fe", "fe: the FE rod forces (the paper's method)"),
        ("rigid", "rigid: the paper's rods on rigid bones"),
        (
            "static_optimization",
            "static optimisation: least Σ (F/Fmax)², none beyond Fmax",
        ),
    ]),
    default: "fe",
    help: Some("rigid and static optimisation are computed from the model at the angle itself."),
};
const WITHOUT_FIELD: Field = Field {
    name: "without",
    label: "Muscles left out",
    input: Input::Choice(&[
        ("", "none"),
        ("brachioradialis", "brachioradialis (OpenSim's arm26 set)"),
    ]),
    default: "",
    help: Some("Only with rigid or static optimisation."),
};
const FOREARM_FIELD: Field = Field {
    name: "include_forearm",
    label: "Forearm's own weight",
    input: Input::Choice(&[
        ("true", "yes: add the forearm's weight"),
        ("false", "no: the load already includes it"),
    ]),
    default: "true",
    help: None,
};

const LIMITS: PageOperation = PageOperation {
    id: "limits",
    route: "/limits",
    heading: "Find the safe angles",
    button: "Find the safe angles",
    fields: &[
        Field {
            name: "muscle",
            label: "Muscle or group",
            input: Input::Muscle,
            default: "lateral_triceps",
            help: None,
        },
        Field {
            name: "load",
            label: "Load at the wrist (N)",
            input: Input::Number {
                min: 0.0,
                max: 10_000.0,
            },
            default: "150",
            help: None,
        },
        Field {
            name: "max_effort",
            label: "Effort limit (N)",
            input: Input::Number {
                min: 0.0,
                max: 100_000.0,
            },
            default: "200",
            help: Some("The same limit for every muscle of a group."),
        },
        DATASET_FIELD,
        METHOD_FIELD,
        SHARING_FIELD,
        WITHOUT_FIELD,
        FOREARM_FIELD,
    ],
    answer: limits_answer,
};

const CAPACITY: PageOperation = PageOperation {
    id: "capacity",
    route: "/capacity",
    heading: "Find the largest load",
    button: "Find the largest load",
    fields: &[
        Field {
            name: "muscle",
            label: "Muscle or group",
            input: Input::Muscle,
            default: "flexors",
            help: None,
        },
        Field {
            name: "angle",
            label: "Aperture angle (deg)",
            input: Input::Number {
                min: 0.0,
                max: 180.0,
            },
            default: "94",
            help: Some("180 = fully extended; the built-in datasets span 44–164."),
        },
        Field {
            name: "max_utilization",
            label: "Limit as a fraction of Fmax",
            input: Input::Number { min: 0.0, max: 1.0 },
            default: "1",
            help: Some("1 = each muscle's maximum isometric force."),
        },
        DATASET_FIELD,
        METHOD_FIELD,
        SHARING_FIELD,
        WITHOUT_FIELD,
        FOREARM_FIELD,
    ],
    answer: capacity_answer,
};

/// Degree intervals in words, ends to 0.1°: "44–67.6° and 127.9–164°".
fn intervals_in_words(intervals: &[[f64; 2]]) -> String {
    let words: Vec<String> = intervals
        .iter()
        .map(|[lo, hi]| format!("{}–{}°", round1(*lo), round1(*hi)))
        .collect();
    match words.as_slice() {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// `x` to 0.1, without a trailing ".0" (164°, 67.6°).
fn round1(x: f64) -> String {
    let rounded = (x * 10.0).round() / 10.0;
    format!("{rounded}")
}

/// How an answer was obtained, in words: the dataset and the sharing — with the method for the
/// FE sharing (read through a fit), and the muscles left out.
fn provenance_of(dataset: &str, method: &str, sharing: Sharing, without: &[Muscle]) -> String {
    let how = match sharing {
        Sharing::Fe => format!("sharing fe, method {method}"),
        other => format!(
            "sharing {}, computed from the model's geometry at the angle (no fit)",
            other.name()
        ),
    };
    let mut text = format!("From dataset {}, {how}", escape(dataset));
    if !without.is_empty() {
        let ids: Vec<&str> = without.iter().map(|m| m.id()).collect();
        text.push_str(&format!(", without {}", ids.join(", ")));
    }
    text.push('.');
    text
}

/// The curves plot's marks for a sharing, as the answer's query gave it.
fn sharing_marks(sharing: Sharing, without: MuscleMask) -> Vec<(&'static str, String)> {
    let mut marks = vec![("sharing", sharing.name().to_string())];
    if !without.is_empty() {
        let ids: Vec<&str> = without.muscles().iter().map(|m| m.id()).collect();
        marks.push(("without", ids.join(",")));
    }
    marks
}

/// `/limits`' answer: where the effort stays within the limit and where not; the curves plot
/// tints the angles over it.
fn limits_answer(state: &AppState, query: Option<&str>) -> Result<Answered, ApiError> {
    let request = limits_route::parse_query(query)?;
    let answer = limits(&state.registry, &state.fe_cache, &request)?;
    let mut sentences = vec![limits_in_words(&answer)];
    if let Some(members) = &answer.by_muscle {
        sentences.extend(members.iter().map(limits_in_words));
    }
    let mut curves_marks = vec![
        ("muscle", request.selection.to_string()),
        ("load", request.load_n.to_string()),
        ("method", request.method.name().to_string()),
        ("include_forearm", request.include_forearm.to_string()),
        ("dataset", answer.dataset.clone()),
    ];
    curves_marks.extend(sharing_marks(request.sharing, request.without));
    // A limit shared by the muscles drawn is shaded; a fraction of each one's Fmax is not one
    // line on the plot.
    if let Some(limit_n) = answer.limit_n {
        curves_marks.push(("shade_max_effort", limit_n.to_string()));
    }
    if request.extrapolate {
        curves_marks.push(("extrapolate", "true".into()));
    }
    Ok(Answered {
        sentences,
        provenance: provenance_of(
            &answer.dataset,
            request.method.name(),
            answer.sharing,
            &answer.without,
        ),
        curves_marks,
        surface_muscle: match request.selection {
            MuscleSelection::One(m) => Some(m),
            _ => None,
        },
    })
}

/// One `/limits` answer as a sentence.
fn limits_in_words(a: &LimitsAnswer) -> String {
    let limit = match a.limit_n {
        Some(n) => format!("{} N", round1(n)),
        None => "each member's own limit".to_string(),
    };
    let name = escape(&a.muscle);
    let load = round1(a.load_n);
    match (a.within_deg.is_empty(), a.exceeded_deg.is_empty()) {
        (false, true) => format!(
            "<strong>{name}</strong> at {load} N stays within {limit} over the whole range <strong class=\"within\">{}</strong>.",
            intervals_in_words(&a.within_deg)
        ),
        (true, _) => format!(
            "<strong>{name}</strong> at {load} N exceeds {limit} over the whole range <strong class=\"exceeded\">{}</strong>.",
            intervals_in_words(&a.exceeded_deg)
        ),
        (false, false) => format!(
            "<strong>{name}</strong> at {load} N stays within {limit} over <strong class=\"within\">{}</strong>; exceeds it over <strong class=\"exceeded\">{}</strong>.",
            intervals_in_words(&a.within_deg),
            intervals_in_words(&a.exceeded_deg)
        ),
    }
}

/// `/capacity`'s answer: the largest load and the muscle that sets it; the curves plot rings
/// the efforts at that load and angle.
fn capacity_answer(state: &AppState, query: Option<&str>) -> Result<Answered, ApiError> {
    let request = capacity_route::parse_query(query)?;
    let answer = capacity(&state.registry, &state.fe_cache, &request)?;
    let mut sentences = vec![capacity_in_words(&answer)];
    if let Some(members) = &answer.by_muscle {
        sentences.extend(members.iter().map(capacity_in_words));
    }
    let mut curves_marks = vec![
        ("muscle", request.selection.to_string()),
        ("angle", request.angle_deg.to_string()),
        ("load", answer.max_load_n.to_string()),
        ("method", request.method.name().to_string()),
        ("include_forearm", request.include_forearm.to_string()),
        ("dataset", answer.dataset.clone()),
    ];
    curves_marks.extend(sharing_marks(request.sharing, request.without));
    if request.extrapolate {
        curves_marks.push(("extrapolate", "true".into()));
    }
    Ok(Answered {
        sentences,
        provenance: provenance_of(
            &answer.dataset,
            request.method.name(),
            answer.sharing,
            &answer.without,
        ),
        curves_marks,
        surface_muscle: Some(answer.limiting_muscle),
    })
}

/// One `/capacity` answer as a sentence; the load to 0.1 N, the mass to 0.01 kg.
fn capacity_in_words(a: &CapacityAnswer) -> String {
    let mut s = format!(
        "<strong>{name}</strong> can hold at most <strong class=\"capacity\">{load:.1} N</strong> (<strong class=\"capacity-mass\">{mass:.2} kg</strong>) at {angle}° aperture, limited by {by}",
        name = escape(&a.muscle),
        load = a.max_load_n,
        mass = a.max_mass_kg,
        angle = round1(a.angle_deg),
        by = a.limiting_muscle.display_name(),
    );
    match a.limit_n {
        Some(n) => s.push_str(&format!(" (limit {} N).", round1(n))),
        None => s.push('.'),
    }
    if let Some(reason) = &a.reason {
        s.push_str(&format!(" {}", escape(reason)));
    }
    s
}
