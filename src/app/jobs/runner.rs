//! The jobs the application runs on the FE engine — one type per kind, each with its name, the
//! rule its request's angles follow and what it stores — and [`FeRunner`], the [`JobRunner`]
//! the worker pool calls, which finds a job's type by its kind name.
//!
//! One engine: a solve is a sweep over the requested angles and load cases at the requested
//! load ([`sweep::run_with_field`]), so a `/solve` of the default model at a paper angle gives
//! the `fe` dataset's forces exactly. A solve or sweep without fields runs on the cache of
//! condensed segments ([`run_plan`]); a solve without fields on a cached model needs no job at
//! all ([`solve_from_cache`]). Depends on: `jobs`, `sweep`, `dataset` (the cache of condensed
//! segments), `model` (the joint), the request rules and outputs beside it
//! (`app::jobs::request`, `app::jobs::output`) and `app::error`; never on axum or tokio
//! (runners run on the worker pool's threads).

use std::sync::Mutex;

use crate::app::error::AppError;
use crate::app::jobs::output::{solve_output, solve_result, sweep_output, SolveResult};
use crate::app::jobs::request::{AngleRule, JobLimits, Plan, SolveRequest};
use crate::dataset::segments_cache::Lookup;
use crate::dataset::{SegmentsCache, SegmentsSpec};
use crate::jobs::{
    Interrupted, JobContext, JobFailure, JobKind, JobOutput, JobRecord, JobRunner, NewJob,
};
use crate::model::file::JointModel;
use crate::sweep::{self, SweepResult};

/// One kind of FE job.
pub trait FeJob: Send + Sync {
    /// The kind name stored with every job of this type and shown by the API.
    fn name(&self) -> &'static str;
    /// How its requests read `angle` and `angles`.
    fn angle_rule(&self) -> AngleRule;
    /// Whether the engine also writes the field of the first configuration.
    fn keeps_field(&self) -> bool;
    /// What the job stores once the engine has run.
    fn output(
        &self,
        job_id: &str,
        result: SweepResult,
        field: Option<Vec<u8>>,
    ) -> Result<JobOutput, JobFailure>;

    fn kind(&self) -> JobKind {
        JobKind::new(self.name())
    }

    /// The job to queue for `request`, once it is known to run within `limits`. The stored
    /// request is the parsed one re-serialised, so two bodies that differ only in spacing or
    /// key order are the same request for idempotency.
    fn new_job(&self, request: &SolveRequest, limits: &JobLimits) -> Result<NewJob, AppError> {
        request.plan(self.angle_rule(), limits)?;
        let value = serde_json::to_value(request).map_err(AppError::internal)?;
        Ok(NewJob::new(self.kind(), value))
    }
}

/// `POST /solve`: one or more configurations, their rows and balance, and the first one's field.
#[derive(Debug, Clone, Copy, Default)]
pub struct SolveJob;

impl SolveJob {
    pub const NAME: &'static str = "solve";
}

impl FeJob for SolveJob {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn angle_rule(&self) -> AngleRule {
        AngleRule::Given
    }

    fn keeps_field(&self) -> bool {
        true
    }

    fn output(
        &self,
        _job_id: &str,
        result: SweepResult,
        field: Option<Vec<u8>>,
    ) -> Result<JobOutput, JobFailure> {
        solve_output(result, field)
    }
}

/// `POST /sweeps`: a full sweep that becomes a dataset.
#[derive(Debug, Clone, Copy, Default)]
pub struct SweepJob;

impl SweepJob {
    pub const NAME: &'static str = "sweep";
}

impl FeJob for SweepJob {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn angle_rule(&self) -> AngleRule {
        AngleRule::Sweep
    }

    fn keeps_field(&self) -> bool {
        false
    }

    fn output(
        &self,
        job_id: &str,
        result: SweepResult,
        _field: Option<Vec<u8>>,
    ) -> Result<JobOutput, JobFailure> {
        sweep_output(job_id, &result)
    }
}

/// Every kind of job the application runs.
pub const FE_JOBS: [&dyn FeJob; 2] = [&SolveJob, &SweepJob];

/// The kind names of [`FE_JOBS`] (the `kind` filter of the job list accepts these).
pub fn kind_names() -> Vec<&'static str> {
    FE_JOBS.iter().map(|job| job.name()).collect()
}

/// The job type of a kind, if the application has one.
pub fn fe_job(kind: &JobKind) -> Option<&'static dyn FeJob> {
    FE_JOBS.into_iter().find(|job| job.name() == kind.as_str())
}

/// Runs every kind of [`FE_JOBS`] on the FE engine.
pub struct FeRunner {
    pub limits: JobLimits,
    /// The cache of condensed segments the jobs share with `method=fe`: a hinge job without
    /// fields runs on its entry, and a job that condenses a model anyway leaves it there.
    pub cache: Option<SegmentsCache>,
}

impl FeRunner {
    /// The plan of a stored job, as its run will make it.
    fn plan(&self, job: &JobRecord) -> Result<(&'static dyn FeJob, Plan), JobFailure> {
        let fe_job = fe_job(&job.kind)
            .ok_or_else(|| JobFailure::failed(format!("no runner for job kind '{}'", job.kind)))?;
        let request: SolveRequest = serde_json::from_value(job.request.clone())
            .map_err(|e| JobFailure::failed(format!("stored request does not parse: {e}")))?;
        let plan = request
            .plan(fe_job.angle_rule(), &self.limits)
            .map_err(|e| JobFailure::failed(format!("request no longer valid: {e}")))?;
        Ok((fe_job, plan))
    }
}

impl JobRunner for FeRunner {
    /// The plan's peak-memory estimate (`super::estimate`), what `--job-memory-budget` shares
    /// out; `None` for a job that will fail at once anyway (its run says why).
    fn memory_estimate(&self, job: &JobRecord) -> Option<u64> {
        self.plan(job).ok().map(|(_, plan)| plan.estimated_bytes)
    }

    fn run(&self, job: &JobRecord, ctx: &JobContext) -> Result<JobOutput, JobFailure> {
        let (fe_job, plan) = self.plan(job)?;
        // The engine reports progress through a closure; an interruption (cancel, time limit,
        // shutdown) is kept aside so the job ends in the state it asked for.
        let interrupted: Mutex<Option<Interrupted>> = Mutex::new(None);
        let progress = |stage: &str, fraction: f64| -> Result<(), String> {
            ctx.step(stage, fraction).map_err(|why| {
                let text = why.to_string();
                *interrupted.lock().unwrap_or_else(|e| e.into_inner()) = Some(why);
                text
            })
        };
        let outcome = run_plan(&plan, &progress, fe_job.keeps_field(), self.cache.as_ref());
        if let Some(why) = interrupted.lock().unwrap_or_else(|e| e.into_inner()).take() {
            return Err(JobFailure::Interrupted(why));
        }
        let (result, field) = outcome.map_err(|e| JobFailure::from_error(&e))?;
        ctx.step("storing", 1.0)?;
        fe_job.output(&job.id, result, field)
    }
}

/// The cache's request for a plan's model (hinge joint only: the others do not condense).
fn segments_of(plan: &Plan) -> Option<SegmentsSpec> {
    (plan.settings.joint == JointModel::Hinge).then(|| {
        SegmentsSpec::new(
            std::sync::Arc::new(plan.file.clone()),
            plan.settings.h_mm,
            plan.settings.joint,
            plan.settings.solver,
        )
    })
}

/// Runs a plan on the engine, through `cache` when there is one: a hinge plan without fields
/// on the cache's entry (waiting for it to be read or built), any other hinge plan in full,
/// its condensation then left in the cache.
pub fn run_plan(
    plan: &Plan,
    progress: &dyn sweep::Progress,
    vtu: bool,
    cache: Option<&SegmentsCache>,
) -> Result<(SweepResult, Option<Vec<u8>>), sweep::SweepError> {
    let spec = cache.zip(segments_of(plan));
    let on_cache = !plan.settings.fields && plan.settings.geometry.is_linear();
    if let (Some((cache, spec)), true) = (&spec, on_cache) {
        progress
            .report("condensing", 0.0)
            .map_err(|reason| sweep::SweepError::Interrupted {
                stage: "condensing".into(),
                reason,
            })?;
        let segments = cache.wait(spec).map_err(sweep::SweepError::Settings)?;
        let result = sweep::run_on_segments(&plan.file, &segments, &plan.settings, progress)?;
        return Ok((result, None));
    }
    let (result, field, segments) =
        sweep::run_keeping_segments(&plan.file, &plan.settings, progress, vtu)?;
    if let (Some((cache, spec)), Some(segments)) = (spec, segments) {
        cache.insert(&spec, segments);
    }
    Ok((result, field))
}

/// A solve without fields answered at once from the cache (`POST /solve` with
/// `"fields": false`): `None` when the request asks for fields, its model does not condense
/// (cartilage ties) or its segments are not in memory yet — whose build this then starts —
/// so the caller queues it as a job instead.
pub fn solve_from_cache(
    request: &SolveRequest,
    limits: &JobLimits,
    cache: &SegmentsCache,
) -> Result<Option<SolveResult>, AppError> {
    if request.fields != Some(false) {
        return Ok(None);
    }
    let plan = request.plan(SolveJob.angle_rule(), limits)?;
    // The cache holds the linear condensation: a nonlinear solve is a job.
    if !plan.settings.geometry.is_linear() {
        return Ok(None);
    }
    let Some(spec) = segments_of(&plan) else {
        return Ok(None);
    };
    let Lookup::Ready(segments) = cache.lookup(&spec) else {
        return Ok(None);
    };
    // A pose the engine cannot solve (no tension-only equilibrium, a mechanism) is queued as a
    // job instead, which fails with its reason stored, as any solve job does.
    match sweep::run_on_segments(&plan.file, &segments, &plan.settings, &sweep::Silent) {
        Ok(result) => Ok(Some(solve_result(result))),
        Err(_) => Ok(None),
    }
}

/// Runs a solve in the foreground (the `solve` subcommand): the same rules, engine and result
/// as a solve job, with a progress callback. Returns the result and the field.
pub fn solve_now(
    request: &SolveRequest,
    limits: &JobLimits,
    progress: &dyn sweep::Progress,
) -> Result<(SolveResult, Option<Vec<u8>>), AppError> {
    let plan = request.plan(SolveJob.angle_rule(), limits)?;
    let (result, field) =
        sweep::run_with_field(&plan.file, &plan.settings, progress, SolveJob.keeps_field())?;
    Ok((solve_result(result), field))
}
