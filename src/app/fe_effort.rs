//! The FE answers of the effort use cases (`method=fe`): for a dataset that has a model (FE
//! and job-made sweeps), the rod forces of the requested pose itself — the model posed at the
//! angle, the condensed segments' dense interface solve with the wrist load and gravity on the
//! meshed bodies, tension only — from the cache of condensed segments, with no fit. Each answer
//! keeps the curve's fields where they mean the same (angle, moment, Fmax) and carries
//! `fit_error_n`, the curve's answer (forearm's weight included, as the FE has it) minus the
//! FE's: what Eq. 4 costs at this pose.
//!
//! A model whose segments are not in memory yet is built in the background and the question
//! answered [`AppError::Warming`] (503 with `Retry-After` over HTTP): never a multi-second
//! request. Callers run these functions off the async runtime: a pose is a dense solve.
//!
//! Depends on: `dataset` (the registry, queries, the cache of condensed segments, the model
//! geometry), `model` (a pose's solution, the load cases), `muscles`, `app::datasets` (finding
//! the dataset), `app::effort` (the request and answer types) and `app::error`.

use std::sync::Arc;

use crate::app::datasets::dataset;
use crate::app::effort::{EffortGroup, EffortRequest, EffortResponse};
use crate::app::error::AppError;
use crate::dataset::query::PER_NEWTON_FLOOR;
use crate::dataset::segments_cache::{Lookup, RETRY_AFTER_SECS};
use crate::dataset::{Dataset, DatasetRegistry, Effort, EffortQuery, Method, SegmentsCache};
use crate::model::fe::{CondensedSegments, MuscleForce, PoseSolution};
use crate::muscles::{Muscle, MuscleGroup, MuscleSelection};

/// What every FE answer says of itself (`note`).
pub const FE_NOTE: &str = "method=fe: the FE's own rod force at this pose (condensed segments, dense interface solve, tension only; no fit). Gravity acts on the meshed bodies as in a solve, so include_forearm has no effect. The band is the FE's: zero width, a deterministic solve exact to its relative residual. fit_error_n = the curve's answer (forearm included) minus this one.";

/// A dataset's model, ready for FE answers.
pub struct FeModel {
    pub dataset: Arc<Dataset>,
    pub segments: Arc<CondensedSegments>,
}

/// The condensed segments of `dataset`'s model from `cache`: 422 for a dataset without a model
/// (`paper`), [`AppError::Warming`] while they build.
pub fn fe_model(dataset: Arc<Dataset>, cache: &SegmentsCache) -> Result<FeModel, AppError> {
    let Some(geometry) = &dataset.geometry else {
        return Err(AppError::out_of_range(
            "method",
            format!(
                "dataset '{}' has no FE model (it is not an FE sweep of a known model file), so method=fe cannot answer from it; use method=curve or surface, or an FE dataset such as 'fe'",
                dataset.id()
            ),
        ));
    };
    match cache.lookup(&geometry.segments) {
        Lookup::Ready(segments) => Ok(FeModel {
            dataset: Arc::clone(&dataset),
            segments,
        }),
        Lookup::Building => Err(AppError::Warming {
            detail: format!(
                "the FE model of dataset '{}' is being condensed (mesh and factorisation, a few seconds once); retry in {RETRY_AFTER_SECS} s",
                dataset.id()
            ),
            retry_after_secs: RETRY_AFTER_SECS,
        }),
        Lookup::Failed(why) => Err(AppError::out_of_range(
            "method",
            format!(
                "dataset '{}' cannot answer method=fe: {why}",
                dataset.id()
            ),
        )),
    }
}

/// The FE model of `dataset` when `method` is `fe` (refusals as [`fe_model`]'s), else `None`:
/// what the range, capacity and plot use cases answer `method=fe` from.
pub fn fe_model_for(
    method: Method,
    dataset: &Arc<Dataset>,
    cache: &SegmentsCache,
) -> Result<Option<FeModel>, AppError> {
    match method {
        Method::Fe => fe_model(Arc::clone(dataset), cache).map(Some),
        _ => Ok(None),
    }
}

/// Waits until the FE model of the named (or default) dataset is in `cache` — building it
/// if need be — for callers that may block for it (the command line; about 3 s cold). A
/// dataset without a model is left to [`fe_model`] to refuse.
pub fn wait_for_fe_model(
    registry: &DatasetRegistry,
    cache: &SegmentsCache,
    dataset_id: Option<&str>,
) -> Result<(), AppError> {
    let dataset = dataset(registry, dataset_id)?;
    if let Some(geometry) = &dataset.geometry {
        cache
            .wait(&geometry.segments)
            .map_err(|why| AppError::out_of_range("method", why))?;
    }
    Ok(())
}

/// Answers a validated `method=fe` request from the registry and the cache.
pub fn evaluate_fe(
    registry: &DatasetRegistry,
    cache: &SegmentsCache,
    request: &EffortRequest,
) -> Result<EffortResponse, AppError> {
    let model = fe_model(dataset(registry, request.dataset.as_deref())?, cache)?;
    let mut results = model.efforts(request.selection, &request.query)?;
    if request.selection.is_single() {
        if let Some(one) = results.pop() {
            return Ok(EffortResponse::One(one));
        }
    }
    Ok(EffortResponse::Group(EffortGroup { results }))
}

impl FeModel {
    /// The FE efforts of every muscle of `selection` that the dataset has (as
    /// [`Dataset::efforts`] selects them), one pose solve per load case involved.
    pub fn efforts(
        &self,
        selection: MuscleSelection,
        query: &EffortQuery,
    ) -> Result<Vec<Effort>, AppError> {
        let curves = self.dataset.efforts(selection, &curve_query(query))?;
        let mut poses: Vec<(MuscleGroup, Option<PoseSolution>)> = Vec::with_capacity(2);
        curves
            .into_iter()
            .map(|curve| {
                let group = curve.group;
                let pose = match poses.iter().find(|(g, _)| *g == group) {
                    Some((_, pose)) => pose.clone(),
                    None => {
                        let pose = self.pose(query.angle_deg, group, query.load_n)?;
                        poses.push((group, pose.clone()));
                        pose
                    }
                };
                fe_effort(curve, pose.as_ref())
            })
            .collect()
    }

    /// The FE effort of one muscle.
    pub fn effort(&self, muscle: Muscle, query: &EffortQuery) -> Result<Effort, AppError> {
        let curve = self.dataset.effort(muscle, &curve_query(query))?;
        let pose = self.pose(query.angle_deg, muscle.group(), query.load_n)?;
        fe_effort(curve, pose.as_ref())
    }

    /// The pose of a load case; `None` when the load case's muscles need not pull at all (the
    /// external moment asks the other group: no tension-only equilibrium with these rods).
    pub fn pose(
        &self,
        angle_deg: f64,
        group: MuscleGroup,
        load_n: f64,
    ) -> Result<Option<PoseSolution>, AppError> {
        match self.segments.solve(angle_deg, group, load_n) {
            Ok(pose) => Ok(Some(pose)),
            Err(e) if !self.group_must_pull(angle_deg, group, load_n) => {
                tracing::debug!(error = %e, angle_deg, %group, load_n, "no tension-only pose: the group is slack");
                Ok(None)
            }
            Err(e) => Err(AppError::internal(e)),
        }
    }

    /// `muscle`'s FE effort alone (no curve beside it), N: the rod force of the pose, 0 when
    /// the rod or its whole group is slack. What `/limits` and `/capacity` classify with, so
    /// they agree with `/effort?method=fe` at every angle and load they report.
    pub fn effort_n(&self, muscle: Muscle, angle_deg: f64, load_n: f64) -> Result<f64, AppError> {
        Ok(self
            .force_piece(muscle, angle_deg, load_n)?
            .effort_n(load_n))
    }

    /// The affine piece of `muscle`'s FE force around the wrist load `load_n` at `angle_deg`:
    /// with the tension-only slack set of that pose fixed, gravity and the wrist load are two
    /// right-hand sides of one linear system, so F(w) = F_g + w·F_u exactly over the loads
    /// where that set stays right (the pose's `valid_loads`). A group that need not pull at
    /// all (the external moment is the other group's) is a zero piece over the loads where the
    /// moment keeps that sign — affine in w, so its sign change is exact too.
    pub fn force_piece(
        &self,
        muscle: Muscle,
        angle_deg: f64,
        load_n: f64,
    ) -> Result<ForcePiece, AppError> {
        let group = muscle.group();
        let Some(pose) = self.pose(angle_deg, group, load_n)? else {
            return Ok(self.slack_group_piece(angle_deg, group, load_n));
        };
        let force = rod_of(&pose, muscle)?;
        let range = pose.tension_only.valid_loads;
        let (gravity_n, per_newton) = if force.slack {
            (0.0, 0.0)
        } else {
            (force.gravity_n, force.per_newton)
        };
        Ok(ForcePiece {
            gravity_n,
            per_newton,
            from_n: range.from_n.min(load_n),
            to_n: range.to_n.map_or(f64::INFINITY, |to| to.max(load_n)),
        })
    }

    /// The zero piece of a group that need not pull at `load_n`: the loads around it where the
    /// external moment m(w) = m₀ + m₁·w keeps the sign that asks the other group.
    fn slack_group_piece(&self, angle_deg: f64, group: MuscleGroup, load_n: f64) -> ForcePiece {
        let (mut from_n, mut to_n) = (0.0, f64::INFINITY);
        if let Some(geometry) = &self.dataset.geometry {
            let m0 = geometry.external_moment_nmm(angle_deg, group, 0.0, true);
            let m1 = geometry.external_moment_nmm(angle_deg, group, 1.0, true) - m0;
            if m1 != 0.0 {
                let switch = -m0 / m1;
                if switch >= load_n {
                    to_n = switch;
                } else {
                    from_n = switch.max(0.0);
                }
            }
        }
        ForcePiece {
            gravity_n: 0.0,
            per_newton: 0.0,
            from_n: from_n.min(load_n),
            to_n: to_n.max(load_n),
        }
    }

    /// The largest wrist load in [0, `max_load_n`] at which `muscle`'s FE effort stays within
    /// `limit_n` (> 0), or `None` when even no load does. Exact: the load range is walked piece
    /// by piece ([`FeModel::force_piece`], one pose solve per piece, a handful in all), and on
    /// each affine piece the largest load within the limit is an end of the piece or the root
    /// (limit − F_g)/F_u. Loads in the gap of [`PIECE_STEP_RELATIVE`] between two pieces are
    /// not examined; the answer is held to 1e-9 relative in force.
    pub fn largest_load_within(
        &self,
        muscle: Muscle,
        angle_deg: f64,
        limit_n: f64,
        max_load_n: f64,
    ) -> Result<Option<f64>, AppError> {
        let mut best: Option<f64> = None;
        let mut load = 0.0_f64;
        for _ in 0..MAX_FORCE_PIECES {
            let piece = self.force_piece(muscle, angle_deg, load)?;
            let end = piece.to_n.min(max_load_n);
            if let Some(within) = piece.largest_within(load, end, limit_n) {
                best = Some(best.map_or(within, |b: f64| b.max(within)));
            }
            if end >= max_load_n {
                return Ok(best);
            }
            load = end.max(load) * (1.0 + PIECE_STEP_RELATIVE) + PIECE_STEP_RELATIVE;
        }
        Err(AppError::internal(format!(
            "the FE force of {muscle} at {angle_deg}° changed its slack set more than {MAX_FORCE_PIECES} times between 0 and {max_load_n} N"
        )))
    }

    /// Whether the external moment (load and forearm weight) is one the group's muscles
    /// supply: flexing (positive) for the flexors, extending for the extensors.
    fn group_must_pull(&self, angle_deg: f64, group: MuscleGroup, load_n: f64) -> bool {
        let Some(geometry) = &self.dataset.geometry else {
            return true;
        };
        let moment = geometry.external_moment_nmm(angle_deg, group, load_n, true);
        match group {
            MuscleGroup::Flexors => moment > 0.0,
            MuscleGroup::Extensors => moment < 0.0,
        }
    }
}

/// A load range with more tension-only slack sets than this is refused as a solver fault:
/// an elbow load case has at most one set per muscle switched off or on.
const MAX_FORCE_PIECES: usize = 64;

/// How far past a piece's end the next piece is solved, relative (and in N near 0 loads): the
/// set at the end itself is both pieces' (`valid_loads` are closed).
const PIECE_STEP_RELATIVE: f64 = 1e-9;

/// A muscle's FE force as an exact affine function of the wrist load w over [`from_n`,
/// `to_n`]: F(w) = `gravity_n` + w·`per_newton`, effort max(0, F).
///
/// [`from_n`]: ForcePiece::from_n
/// [`to_n`]: ForcePiece::to_n
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcePiece {
    pub gravity_n: f64,
    pub per_newton: f64,
    pub from_n: f64,
    /// Infinite when no rod's sign bounds the set above.
    pub to_n: f64,
}

impl ForcePiece {
    /// The effort at wrist load `load_n`, N.
    pub fn effort_n(&self, load_n: f64) -> f64 {
        (self.gravity_n + load_n * self.per_newton).max(0.0)
    }

    /// The largest load in [`lo`, `hi`] whose effort is within `limit_n` (1e-9 relative for
    /// rounding), if any: `hi` itself, or the root (limit − F_g)/F_u when the effort rises
    /// through the limit inside.
    pub fn largest_within(&self, lo: f64, hi: f64, limit_n: f64) -> Option<f64> {
        let within = |load: f64| self.effort_n(load) <= limit_n * (1.0 + 1e-9);
        if within(hi) {
            return Some(hi);
        }
        if !within(lo) || self.per_newton <= 0.0 {
            return None;
        }
        Some(((limit_n - self.gravity_n) / self.per_newton).clamp(lo, hi))
    }
}

/// The curve question an FE answer is compared with: the same angle and load, the forearm's
/// weight included (the FE always has gravity).
fn curve_query(query: &EffortQuery) -> EffortQuery {
    EffortQuery {
        method: Method::Curve,
        include_forearm: true,
        ..*query
    }
}

/// `muscle`'s rod in `pose` (every muscle of the load case has one: a miss is a bug).
fn rod_of(pose: &PoseSolution, muscle: Muscle) -> Result<&MuscleForce, AppError> {
    pose.muscles
        .iter()
        .find(|m| m.muscle == muscle)
        .ok_or_else(|| {
            AppError::internal(format!(
                "the FE pose at {}° has no rod for {muscle}",
                pose.aperture_deg
            ))
        })
}

/// The FE answer of one muscle from the curve's answer and the pose (`None`: its group slack).
fn fe_effort(curve: Effort, pose: Option<&PoseSolution>) -> Result<Effort, AppError> {
    let (force_n, gravity_n, per_newton, slack) = match pose {
        None => (0.0, 0.0, 0.0, true),
        Some(pose) => {
            let m = rod_of(pose, curve.muscle)?;
            (m.force_n, m.gravity_n, m.per_newton, m.slack)
        }
    };
    let effort_n = force_n.max(0.0);
    // W = load + W_s' with the FE's own F_g/F_u where the muscle resists the load.
    let wrist_equivalent_load_n = if per_newton.abs() > PER_NEWTON_FLOOR {
        curve.load_n + gravity_n / per_newton
    } else {
        curve.wrist_equivalent_load_n
    };
    Ok(Effort {
        wrist_equivalent_load_n,
        effort_n,
        ci95_n: [effort_n, effort_n],
        pi95_n: None,
        utilization: effort_n / curve.fmax_n,
        method: Method::Fe,
        slack: slack || force_n <= 0.0,
        fit_error_n: Some(curve.effort_n - effort_n),
        note: Some(FE_NOTE),
        ..curve
    })
}
