//! The capacity use case — `GET /capacity` and `elbow-effort capacity`: the largest external
//! wrist load at an angle for which a muscle (or every member of a group) stays within a limit.
//!
//! Exact, not searched: at a fixed angle the effort is affine in the load (Eq. 8 for the curve
//! method; Eq. 12 has no w² term), effort(L) = max(0, a + b·L) — with, for the surface method,
//! slack while the equivalent load W = L + W_s' ≤ 0. The loads within the limit are therefore
//! a union of at most two intervals whose ends are among 0, L* = (limit − a)/b, the slack
//! boundary and [`MAX_LOAD_N`]; the largest of those ends that is within the limit is the
//! answer. When even no load exceeds the limit (the forearm's own weight), the answer is 0 and
//! infeasible, with a sentence why; it is never negative.
//!
//! With `method=fe` the FE's own force is affine in the load too, piece by piece: for one
//! tension-only slack set, gravity and the wrist load are two right-hand sides of one linear
//! system. The pieces are walked from 0 to [`MAX_LOAD_N`] and each inverted exactly
//! ([`FeModel::largest_load_within`]).
//!
//! Depends on: `dataset` (the effort, its affine form in the load, the load model's g, the
//! cache of condensed segments), `muscles`, and beside it `app::effort` (the readers of muscle,
//! angle and dataset), `app::limits` (the limit and a selection's members), `app::fe_effort`
//! (the FE's force pieces), `app::datasets` and `app::error`.

use serde::Serialize;
use utoipa::ToSchema;

use crate::app::datasets::dataset;
use crate::app::effort::{aperture_of, not_empty, parse_selection};
use crate::app::error::AppError;
use crate::app::fe_effort::{fe_model_for, FeModel};
use crate::app::limits::{check_fe_sharing, check_without, members, Limit};
use crate::dataset::forms::LoadResponse;
use crate::dataset::load_model::STANDARD_GRAVITY_M_S2;
use crate::dataset::query::{validate_angle, MAX_ANGLE_DEG, MAX_LOAD_N};
use crate::dataset::{
    Dataset, DatasetRegistry, EffortQuery, Method, MuscleMask, QueryError, SegmentsCache, Sharing,
};
use crate::muscles::{Muscle, MuscleSelection};

/// A capacity question as the edges read it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CapacityInput<'a> {
    pub muscle: &'a str,
    /// Aperture in degrees; exactly one of `angle_deg` and `flexion_deg`.
    pub angle_deg: Option<f64>,
    pub flexion_deg: Option<f64>,
    /// At most one of `max_effort_n` and `max_utilization`; neither means Fmax
    /// (`max_utilization = 1`).
    pub max_effort_n: Option<f64>,
    pub max_utilization: Option<f64>,
    pub dataset: Option<&'a str>,
    pub method: Method,
    pub include_forearm: bool,
    pub extrapolate: bool,
    pub sharing: Sharing,
    pub without: MuscleMask,
}

/// A validated capacity question.
#[derive(Debug, Clone, PartialEq)]
pub struct CapacityRequest {
    pub selection: MuscleSelection,
    pub dataset: Option<String>,
    pub angle_deg: f64,
    pub limit: Limit,
    pub method: Method,
    pub include_forearm: bool,
    pub extrapolate: bool,
    pub sharing: Sharing,
    pub without: MuscleMask,
}

impl CapacityInput<'_> {
    pub fn validate(&self) -> Result<CapacityRequest, AppError> {
        not_empty("muscle", self.muscle)?;
        if let Some(dataset) = self.dataset {
            not_empty("dataset", dataset)?;
        }
        let angle_deg = aperture_of(self.angle_deg, self.flexion_deg)?;
        let selection = parse_selection(self.muscle)?;
        validate_angle(angle_deg)?;
        let limit = Limit::read(
            self.max_effort_n,
            self.max_utilization,
            Some(Limit::Utilization(1.0)),
        )?;
        check_without(self.sharing, self.without)?;
        check_fe_sharing(self.method, self.sharing)?;
        Ok(CapacityRequest {
            selection,
            dataset: self.dataset.map(str::to_string),
            angle_deg,
            limit,
            method: self.method,
            include_forearm: self.include_forearm,
            extrapolate: self.extrapolate,
            sharing: self.sharing,
            without: self.without,
        })
    }
}

/// How a capacity was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum CapacityMethod {
    /// Exactly: the effort is affine in the load at a fixed angle (Eq. 8; Eq. 12 has no w²
    /// term), so the largest load is (limit − a)/b, bounded by the slack boundary, 0 and the
    /// largest load accepted.
    ExactAffineInLoad,
    /// For the `rigid` and `static_optimization` sharing: the moment to hold is affine in the
    /// load, and each criterion's force is a continuous, non-decreasing, piecewise-linear
    /// function of it, inverted exactly (docs/MODEL.md, Sharing); under static optimisation
    /// the load is also bounded by what the group can hold with every muscle at Fmax.
    ExactInverseOfSharing,
    /// For `method=fe`: the FE's rod force is affine in the load for one tension-only slack
    /// set (the gravity and unit-load solves superposed), and the set changes only at loads the
    /// solve reports; the pieces are walked from 0 to the largest load accepted, one pose solve
    /// each, and each inverted exactly.
    ExactPiecewiseAffineFe,
}

/// The largest wrist load within the limit.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct CapacityAnswer {
    pub dataset: String,
    /// The muscle id, or the group's name.
    pub muscle: String,
    /// The aperture, degrees (180 = fully extended).
    #[schema(minimum = 0.0, maximum = 180.0)]
    pub angle_deg: f64,
    /// OpenSim's flexion angle, 180 − `angle_deg`, degrees.
    #[schema(minimum = 0.0, maximum = 180.0)]
    pub flexion_deg: f64,
    /// The limit, N; `null` for a group held to a fraction of each member's own Fmax.
    #[schema(exclusive_minimum = 0.0, maximum = 100000.0)]
    pub limit_n: Option<f64>,
    /// The largest external wrist load, N, within the limit: 0 when infeasible, and at most
    /// 10000 (the largest load the service accepts).
    #[schema(minimum = 0.0, maximum = 10000.0)]
    pub max_load_n: f64,
    /// `max_load_n` as a mass held at the wrist, kg (g = 9.81 m/s²).
    #[schema(minimum = 0.0, maximum = 1019.37)]
    pub max_mass_kg: f64,
    /// The member that sets `max_load_n` (the muscle itself for one muscle).
    pub limiting_muscle: Muscle,
    /// False when even no load at the wrist exceeds the limit.
    pub feasible: bool,
    /// Why the answer is 0 (infeasible) or capped at the largest load accepted; `null`
    /// otherwise.
    pub reason: Option<String>,
    /// How `max_load_n` was found.
    pub method: CapacityMethod,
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
    pub by_muscle: Option<Vec<CapacityAnswer>>,
}

/// Answers a validated capacity question from the registry — and, for `method=fe`, from the
/// dataset's condensed segments in `cache` ([`AppError::Warming`] while they build). With
/// `method=fe` this is FE work (a pose solve per piece): callers keep it off the async runtime.
pub fn capacity(
    registry: &DatasetRegistry,
    cache: &SegmentsCache,
    request: &CapacityRequest,
) -> Result<CapacityAnswer, AppError> {
    let dataset = dataset(registry, request.dataset.as_deref())?;
    let fe = fe_model_for(request.method, &dataset, cache)?;
    let answers = members(&dataset, request.selection, request.without)?
        .into_iter()
        .map(|m| muscle_capacity(&dataset, fe.as_ref(), m, request))
        .collect::<Result<Vec<_>, _>>()?;
    let limiting = answers
        .iter()
        // The smallest load; on a tie, an infeasible member (its reason is the one to give).
        .min_by(|a, b| {
            (a.max_load_n, a.feasible)
                .partial_cmp(&(b.max_load_n, b.feasible))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .expect("a selection has at least one member")
        .clone();
    if request.selection.is_single() {
        return Ok(limiting);
    }
    Ok(CapacityAnswer {
        muscle: request.selection.to_string(),
        limit_n: request.limit.common_n(),
        feasible: answers.iter().all(|a| a.feasible),
        by_muscle: Some(answers),
        ..limiting
    })
}

/// One muscle's capacity from its affine form in the load.
fn muscle_capacity(
    dataset: &Dataset,
    fe: Option<&FeModel>,
    muscle: Muscle,
    request: &CapacityRequest,
) -> Result<CapacityAnswer, AppError> {
    let limit_n = request.limit.for_muscle(muscle);
    let query_at = |load_n: f64| EffortQuery {
        angle_deg: request.angle_deg,
        load_n,
        method: request.method,
        include_forearm: request.include_forearm,
        extrapolate: request.extrapolate,
        sharing: request.sharing,
        without: request.without,
    };
    // Also the angle's check against the dataset's range, in `/effort`'s words; a group that
    // cannot hold even the forearm has no load to offer.
    let unloaded = match dataset.effort(muscle, &query_at(0.0)) {
        Ok(effort) => effort.effort_n,
        Err(QueryError::BeyondCapacity { .. }) => f64::INFINITY,
        Err(other) => return Err(other.into()),
    };
    let unloaded = match fe {
        Some(fe) => fe.effort_n(muscle, request.angle_deg, 0.0)?,
        None => unloaded,
    };
    // Under static optimisation, the load beyond which the group cannot hold the moment.
    let mut group_capacity_n = None;
    let largest = if let Some(fe) = fe {
        fe.largest_load_within(muscle, request.angle_deg, limit_n, MAX_LOAD_N)?
    } else if request.sharing.needs_geometry() {
        let (levers, index) = dataset.levers_for(muscle, request.angle_deg, &query_at(0.0))?;
        let largest_with = |limit: f64| {
            dataset.largest_load_shared(&levers, index, limit, request.angle_deg, &query_at(0.0))
        };
        if request.sharing == Sharing::StaticOptimization {
            group_capacity_n = largest_with(f64::INFINITY);
        }
        largest_with(limit_n).map(|load| load.min(MAX_LOAD_N))
    } else {
        let response = dataset.load_response(
            muscle,
            request.angle_deg,
            request.method,
            request.include_forearm,
        )?;
        largest_load_within(&response, limit_n)
    };
    let angle = request.angle_deg;
    let (max_load_n, reason) = match largest {
        None if unloaded.is_infinite() => (
            0.0,
            Some(format!(
                "even with no load at the wrist, the {} left in the sharing cannot hold the forearm's own weight at {angle}° with every one at its Fmax",
                muscle.group()
            )),
        ),
        None => (
            0.0,
            Some(format!(
                "even with no load at the wrist, {} must develop {unloaded:.1} N at {angle}° (the forearm's own weight), above the limit of {limit_n:.1} N",
                muscle.id()
            )),
        ),
        Some(load) if load >= MAX_LOAD_N => (
            MAX_LOAD_N,
            Some(format!(
                "{} stays within {limit_n:.1} N at {angle}° up to {MAX_LOAD_N} N, the largest load the service accepts",
                muscle.id()
            )),
        ),
        Some(load) if group_capacity_n == Some(load) => (
            load,
            Some(format!(
                "beyond {load:.1} N at {angle}° the {} left in the sharing cannot hold the moment even with every one at its Fmax; {} stays within {limit_n:.1} N up to there",
                muscle.group(),
                muscle.id()
            )),
        ),
        Some(load) => (load, None),
    };
    Ok(CapacityAnswer {
        dataset: dataset.info.id.clone(),
        muscle: muscle.id().to_string(),
        angle_deg: angle,
        flexion_deg: MAX_ANGLE_DEG - angle,
        limit_n: Some(limit_n),
        max_load_n,
        max_mass_kg: max_load_n / STANDARD_GRAVITY_M_S2,
        limiting_muscle: muscle,
        feasible: largest.is_some(),
        reason,
        method: if fe.is_some() {
            CapacityMethod::ExactPiecewiseAffineFe
        } else if request.sharing.needs_geometry() {
            CapacityMethod::ExactInverseOfSharing
        } else {
            CapacityMethod::ExactAffineInLoad
        },
        effort_method: request.method,
        sharing: request.sharing,
        without: request.without.muscles(),
        include_forearm: request.include_forearm,
        by_muscle: None,
    })
}

/// The largest load in [0, [`MAX_LOAD_N`]] whose effort is within `limit_n` (> 0), or `None`
/// when there is none. The set of such loads is a union of closed intervals — the slack loads
/// L ≤ s, and the loads where a + b·L ≤ limit — so its largest member is one of their ends.
fn largest_load_within(response: &LoadResponse, limit_n: f64) -> Option<f64> {
    let LoadResponse {
        offset_n: a,
        per_newton: b,
        slack_up_to_n,
    } = *response;
    let mut candidates = vec![0.0, MAX_LOAD_N];
    if b != 0.0 {
        candidates.push((limit_n - a) / b);
    }
    candidates.extend(slack_up_to_n);
    // L* itself gives a + b·L* = limit up to rounding: allow that rounding, 1e-9 relative
    // (far below the 0.01 N the answer is held to).
    let within = |load: f64| response.effort_n(load) <= limit_n * (1.0 + 1e-9);
    candidates
        .into_iter()
        .filter(|l| l.is_finite() && (0.0..=MAX_LOAD_N).contains(l) && within(*l))
        .max_by(f64::total_cmp)
}
