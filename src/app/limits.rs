//! The safe-range use case — `GET /limits` and `elbow-effort limits`: at a given load, the
//! angle intervals where a muscle's effort stays at or under a limit and those where it does
//! not, found exactly on the fitted function, never by sampling a grid.
//!
//! The range is cut at every angle where effort − limit can change sign or the effort can jump
//! (the real roots of the effort's polynomial forms, bracketed to
//! [`CROSSING_TOLERANCE_DEG`](crate::dataset::forms::CROSSING_TOLERANCE_DEG)); between two cuts the side is constant, and the effort at the
//! piece's midpoint — evaluated by `/effort`'s own code — says which. A group answers the
//! angles where every member stays under its own limit, and each member's answer.
//!
//! With `method=fe` the effort is the FE's own at every angle (`app::fe_effort`): no
//! polynomial, so the range is sampled and each sign change bisected, like the geometric
//! sharing criteria ([`LimitsMethod::SampledRootBracketing`]).
//!
//! The limit ([`Limit`]) is shared with `app::capacity`. Depends on: `dataset` (the effort, its
//! closed forms, the cache of condensed segments), `muscles`, and beside it `app::effort` (the
//! readers of muscle, load and dataset, so the same inputs are refused in the same words),
//! `app::fe_effort` (the FE's effort), `app::datasets` and `app::error`.

use serde::Serialize;
use utoipa::openapi::schema::{
    Array, ArrayBuilder, KnownFormat, ObjectBuilder, SchemaFormat, Type,
};
use utoipa::ToSchema;

use crate::app::datasets::dataset;
use crate::app::effort::{load_of, not_empty, parse_selection};
use crate::app::error::AppError;
use crate::app::fe_effort::{fe_model_for, FeModel};
use crate::dataset::forms::{sampled_sign_changes, CrossingQuestion};
use crate::dataset::query::{validate_load, MAX_ANGLE_DEG, MIN_ANGLE_DEG};
use crate::dataset::{
    Dataset, EffortQuery, Method, MuscleMask, QueryError, SegmentsCache, Sharing,
};
use crate::muscles::{Muscle, MuscleSelection};

/// Largest `max_effort` accepted, N: ten times the strongest muscle's Fmax (987.3 N,
/// docs/CONVENTIONS.md, Muscles) and more.
pub const MAX_EFFORT_LIMIT_N: f64 = 100_000.0;

/// The limit a muscle's effort is held to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Limit {
    /// The same force for every muscle, N.
    Effort(f64),
    /// A fraction (0, 1] of each muscle's own Fmax.
    Utilization(f64),
}

impl Limit {
    /// Reads `max_effort` / `max_utilization`: exactly one of them, or `default` when neither
    /// is given (`None`: one is required).
    pub fn read(
        max_effort_n: Option<f64>,
        max_utilization: Option<f64>,
        default: Option<Limit>,
    ) -> Result<Self, AppError> {
        match (max_effort_n, max_utilization) {
            (Some(_), Some(_)) => Err(AppError::malformed(
                "max_effort",
                "give either max_effort or max_utilization, not both",
            )),
            (None, None) => default.ok_or_else(|| {
                AppError::malformed(
                    "max_effort",
                    "query parameter 'max_effort' (or 'max_utilization') is required",
                )
            }),
            (Some(n), None) => {
                if !(n.is_finite() && n > 0.0 && n <= MAX_EFFORT_LIMIT_N) {
                    return Err(AppError::out_of_range(
                        "max_effort",
                        format!(
                            "max_effort must be a finite number of newtons above 0 and at most {MAX_EFFORT_LIMIT_N}, got {n}"
                        ),
                    ));
                }
                Ok(Limit::Effort(n))
            }
            (None, Some(u)) => {
                if !(u.is_finite() && u > 0.0 && u <= 1.0) {
                    return Err(AppError::out_of_range(
                        "max_utilization",
                        format!(
                            "max_utilization must be a fraction of Fmax above 0 and at most 1, got {u}"
                        ),
                    ));
                }
                Ok(Limit::Utilization(u))
            }
        }
    }

    /// The limit in N for `muscle`.
    pub fn for_muscle(self, muscle: Muscle) -> f64 {
        match self {
            Limit::Effort(n) => n,
            Limit::Utilization(u) => u * muscle.max_isometric_force_n(),
        }
    }

    /// The limit in N shared by every member of a group: a force limit is; a fraction of each
    /// member's Fmax is not (`None`).
    pub fn common_n(self) -> Option<f64> {
        match self {
            Limit::Effort(n) => Some(n),
            Limit::Utilization(_) => None,
        }
    }
}

/// A safe-range question as the edges read it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitsInput<'a> {
    /// Muscle id, alias, or group.
    pub muscle: &'a str,
    /// External wrist load in N; exactly one of `load_n` and `mass_kg`.
    pub load_n: Option<f64>,
    pub mass_kg: Option<f64>,
    /// Exactly one of `max_effort_n` and `max_utilization`.
    pub max_effort_n: Option<f64>,
    pub max_utilization: Option<f64>,
    pub dataset: Option<&'a str>,
    pub method: Method,
    pub include_forearm: bool,
    /// Search the whole physical range 0–180° (the fit evaluated outside its data) instead of
    /// the dataset's angle range.
    pub extrapolate: bool,
    pub sharing: Sharing,
    pub without: MuscleMask,
}

/// A validated safe-range question.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitsRequest {
    pub selection: MuscleSelection,
    pub dataset: Option<String>,
    pub load_n: f64,
    pub limit: Limit,
    pub method: Method,
    pub include_forearm: bool,
    pub extrapolate: bool,
    pub sharing: Sharing,
    pub without: MuscleMask,
}

impl LimitsInput<'_> {
    pub fn validate(&self) -> Result<LimitsRequest, AppError> {
        not_empty("muscle", self.muscle)?;
        if let Some(dataset) = self.dataset {
            not_empty("dataset", dataset)?;
        }
        let load_n = load_of(self.load_n, self.mass_kg)?;
        let selection = parse_selection(self.muscle)?;
        validate_load(load_n)?;
        let limit = Limit::read(self.max_effort_n, self.max_utilization, None)?;
        check_without(self.sharing, self.without)?;
        check_fe_sharing(self.method, self.sharing)?;
        Ok(LimitsRequest {
            selection,
            dataset: self.dataset.map(str::to_string),
            load_n,
            limit,
            method: self.method,
            include_forearm: self.include_forearm,
            extrapolate: self.extrapolate,
            sharing: self.sharing,
            without: self.without,
        })
    }
}

/// How the interval ends were found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum LimitsMethod {
    /// Exactly: the effort is piecewise a polynomial in the angle at a fixed load, so every
    /// end is a real root of effort − limit (or an angle where the effort's form changes),
    /// bracketed between the polynomial's critical points and bisected to 1e-9°.
    ExactRootBracketing,
    /// For the `rigid` and `static_optimization` sharing, whose forces come from the geometry
    /// at each angle and are smooth between changes of their active sets but no polynomial,
    /// and for `method=fe`, the FE's own force posed at each angle: the range is sampled every
    /// 0.25° (docs/MODEL.md, Sharing) and every sign change of effort − limit is bisected to
    /// 1e-9°. Two crossings closer together than the step can be missed.
    SampledRootBracketing,
}

/// Where the effort stays within the limit, and where it does not.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct LimitsAnswer {
    pub dataset: String,
    /// The muscle id, or the group's name.
    pub muscle: String,
    /// The external wrist load, N.
    #[schema(minimum = 0.0, maximum = 10000.0)]
    pub load_n: f64,
    /// The limit, N; `null` for a group held to a fraction of each member's own Fmax (each
    /// member's is in `by_muscle`).
    #[schema(exclusive_minimum = 0.0, maximum = 100000.0)]
    pub limit_n: Option<f64>,
    /// Aperture intervals [lo, hi], degrees, ascending, where the effort is at or under the
    /// limit (every member's, for a group). Interior ends are exact to 1e-9°.
    #[schema(schema_with = within_schema)]
    pub within_deg: Vec<[f64; 2]>,
    /// The rest of `angle_range_deg`: where the effort exceeds the limit.
    #[schema(schema_with = exceeded_schema)]
    pub exceeded_deg: Vec<[f64; 2]>,
    /// The range searched: the dataset's angle range, or 0–180° with `extrapolate=true`.
    #[schema(schema_with = range_schema)]
    pub angle_range_deg: [f64; 2],
    /// How the interval ends were found.
    pub method: LimitsMethod,
    /// How the effort is evaluated: `curve`, `surface` or `fe`, as on `/effort`.
    pub effort_method: Method,
    /// How the moment is shared among the group's muscles, as on `/effort`.
    pub sharing: Sharing,
    /// The muscles `without=` left out of the sharing.
    pub without: Vec<Muscle>,
    /// Whether the forearm's own weight was added to the load, as on `/effort`.
    pub include_forearm: bool,
    /// For a group: one answer per member the dataset has.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(no_recursion)]
    pub by_muscle: Option<Vec<LimitsAnswer>>,
}

/// An aperture interval [lo, hi] in the schema: two numbers of degrees in 0–180.
fn degree_interval() -> ArrayBuilder {
    let degrees = ObjectBuilder::new()
        .schema_type(Type::Number)
        .format(Some(SchemaFormat::KnownFormat(KnownFormat::Double)))
        .minimum(Some(MIN_ANGLE_DEG))
        .maximum(Some(MAX_ANGLE_DEG));
    ArrayBuilder::new()
        .items(degrees)
        .min_items(Some(2))
        .max_items(Some(2))
}

// `schema_with` replaces the field's schema, doc comment included: each field's function
// states its description again.

fn within_schema() -> Array {
    ArrayBuilder::new()
        .items(degree_interval())
        .description(Some(
            "Aperture intervals [lo, hi], degrees, ascending, where the effort is at or under the \
limit (every member's, for a group). Interior ends are exact to 1e-9°.",
        ))
        .build()
}

fn exceeded_schema() -> Array {
    ArrayBuilder::new()
        .items(degree_interval())
        .description(Some(
            "Aperture intervals [lo, hi], degrees, ascending: the rest of `angle_range_deg`, \
where the effort exceeds the limit (some member's, for a group).",
        ))
        .build()
}

fn range_schema() -> Array {
    degree_interval()
        .description(Some(
            "The range searched, degrees: the dataset's angle range, or 0–180° with \
`extrapolate=true`.",
        ))
        .build()
}

/// Answers a validated safe-range question from the registry — and, for `method=fe`, from the
/// dataset's condensed segments in `cache` ([`AppError::Warming`] while they build). With
/// `method=fe` this is FE work (a pose solve per angle asked): callers keep it off the async
/// runtime.
pub fn limits(
    registry: &crate::dataset::DatasetRegistry,
    cache: &SegmentsCache,
    request: &LimitsRequest,
) -> Result<LimitsAnswer, AppError> {
    let dataset = dataset(registry, request.dataset.as_deref())?;
    let fe = fe_model_for(request.method, &dataset, cache)?;
    let range = if request.extrapolate {
        [MIN_ANGLE_DEG, MAX_ANGLE_DEG]
    } else {
        dataset.info.angle_range_deg
    };
    let members = members(&dataset, request.selection, request.without)?;
    let answers = members
        .iter()
        .map(|&m| muscle_limits(&dataset, fe.as_ref(), m, request, range))
        .collect::<Result<Vec<_>, _>>()?;
    if let (MuscleSelection::One(_), [one]) = (request.selection, answers.as_slice()) {
        return Ok(one.clone());
    }
    let within = answers
        .iter()
        .map(|a| a.within_deg.clone())
        .reduce(|acc, w| intersect(&acc, &w))
        .unwrap_or_default();
    Ok(LimitsAnswer {
        dataset: dataset.info.id.clone(),
        muscle: request.selection.to_string(),
        load_n: request.load_n,
        limit_n: request.limit.common_n(),
        exceeded_deg: complement(&within, range),
        within_deg: within,
        angle_range_deg: range,
        method: limits_method(request),
        effort_method: request.method,
        sharing: request.sharing,
        without: request.without.muscles(),
        include_forearm: request.include_forearm,
        by_muscle: Some(answers),
    })
}

/// `without=` needs a sharing computed here: the same rule, in the same words, as `/effort`'s.
pub fn check_without(sharing: Sharing, without: MuscleMask) -> Result<(), AppError> {
    if sharing == Sharing::Fe && !without.is_empty() {
        return Err(QueryError::WithoutNeedsModelSharing.into());
    }
    Ok(())
}

/// `method=fe` is the FE's own split: the same rule, in the same words, as `/effort`'s.
pub fn check_fe_sharing(method: Method, sharing: Sharing) -> Result<(), AppError> {
    if method == Method::Fe && sharing != Sharing::Fe {
        return Err(QueryError::FeMethodWithOtherSharing(sharing).into());
    }
    Ok(())
}

/// How the interval ends are found for `request`'s method and sharing.
fn limits_method(request: &LimitsRequest) -> LimitsMethod {
    if request.method == Method::Fe || request.sharing.needs_geometry() {
        LimitsMethod::SampledRootBracketing
    } else {
        LimitsMethod::ExactRootBracketing
    }
}

/// The muscles of `selection` the dataset has, but those `without` leaves out (a single muscle
/// it lacks, or leaves out, is an error; a group keeps the members it has, as `/effort` does).
pub fn members(
    dataset: &Dataset,
    selection: MuscleSelection,
    without: MuscleMask,
) -> Result<Vec<Muscle>, AppError> {
    if let MuscleSelection::One(muscle) = selection {
        dataset.fit_of(muscle)?;
        if without.contains(muscle) {
            return Err(QueryError::MuscleLeftOut { muscle }.into());
        }
        return Ok(vec![muscle]);
    }
    let members: Vec<Muscle> = selection
        .muscles()
        .into_iter()
        .filter(|m| dataset.has_muscle(*m) && !without.contains(*m))
        .collect();
    if members.is_empty() {
        return Err(QueryError::NoMuscleOfSelection {
            selection: selection.to_string(),
            dataset: dataset.info.id.clone(),
            available: dataset.info.muscles.clone(),
        }
        .into());
    }
    Ok(members)
}

/// One muscle's intervals: cut the range at the candidates, classify each piece by its
/// midpoint's effort, merge neighbours on the same side.
fn muscle_limits(
    dataset: &Dataset,
    fe: Option<&FeModel>,
    muscle: Muscle,
    request: &LimitsRequest,
    range: [f64; 2],
) -> Result<LimitsAnswer, AppError> {
    let limit_n = request.limit.for_muscle(muscle);
    let query_at = |angle_deg: f64| EffortQuery {
        angle_deg,
        load_n: request.load_n,
        method: request.method,
        include_forearm: request.include_forearm,
        // The range was chosen by the caller; every angle asked is inside it.
        extrapolate: true,
        sharing: request.sharing,
        without: request.without,
    };
    // The one classifier of every piece (and of the samples, where there is no closed form).
    let exceeds = |angle_deg: f64| -> Result<bool, AppError> {
        match fe {
            Some(fe) => Ok(fe.effort_n(muscle, angle_deg, request.load_n)? > limit_n),
            None => Ok(dataset.exceeds(muscle, &query_at(angle_deg), limit_n)?),
        }
    };
    let candidates = if fe.is_some() {
        sampled_sign_changes(range, exceeds)?
    } else if request.sharing.needs_geometry() {
        dataset.sampled_crossings(muscle, &query_at(range[0]), limit_n, range)?
    } else {
        dataset.crossing_candidates(&CrossingQuestion {
            muscle,
            load_n: request.load_n,
            method: request.method,
            include_forearm: request.include_forearm,
            limit_n,
            range_deg: range,
        })?
    };
    let mut cuts = vec![range[0]];
    cuts.extend(
        candidates
            .into_iter()
            .filter(|&a| a > range[0] && a < range[1]),
    );
    cuts.push(range[1]);
    let mut within: Vec<[f64; 2]> = Vec::new();
    for piece in cuts.windows(2) {
        let (lo, hi) = (piece[0], piece[1]);
        if hi <= lo {
            continue;
        }
        if !exceeds(0.5 * (lo + hi))? {
            push_merged(&mut within, [lo, hi]);
        }
    }
    Ok(LimitsAnswer {
        dataset: dataset.info.id.clone(),
        muscle: muscle.id().to_string(),
        load_n: request.load_n,
        limit_n: Some(limit_n),
        exceeded_deg: complement(&within, range),
        within_deg: within,
        angle_range_deg: range,
        method: limits_method(request),
        effort_method: request.method,
        sharing: request.sharing,
        without: request.without.muscles(),
        include_forearm: request.include_forearm,
        by_muscle: None,
    })
}

/// Appends an interval, joining it to the last one when they touch.
fn push_merged(intervals: &mut Vec<[f64; 2]>, next: [f64; 2]) {
    match intervals.last_mut() {
        Some(last) if last[1] >= next[0] => last[1] = last[1].max(next[1]),
        _ => intervals.push(next),
    }
}

/// The intersection of two ascending lists of disjoint intervals (touching ends, which would
/// leave a single angle, are dropped: no posture is held at a point).
fn intersect(a: &[[f64; 2]], b: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        let lo = a[i][0].max(b[j][0]);
        let hi = a[i][1].min(b[j][1]);
        if hi > lo {
            out.push([lo, hi]);
        }
        if a[i][1] < b[j][1] {
            i += 1;
        } else {
            j += 1;
        }
    }
    out
}

/// The rest of `range` once `within` (ascending, disjoint, inside it) is taken out.
fn complement(within: &[[f64; 2]], range: [f64; 2]) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    let mut from = range[0];
    for &[lo, hi] in within {
        if lo > from {
            out.push([from, lo]);
        }
        from = from.max(hi);
    }
    if range[1] > from {
        out.push([from, range[1]]);
    }
    out
}
