//! FE re-solves as background jobs: the request of `POST /solve` and `POST /sweeps` and its
//! rules, the memory estimate that refuses what would not fit, one job type per kind and the
//! [`JobRunner`](crate::jobs::JobRunner) that runs them on the sweep engine, what they store,
//! and the hooks that turn a finished sweep into a dataset.
//!
//! - [`request`] — [`SolveRequest`], [`ModelOverrides`], validation into a [`Plan`], limits.
//! - [`estimate`] — peak memory of a plan.
//! - [`output`] — what a solve and a sweep store, and under which artifact names.
//! - [`runner`] — [`SolveJob`], [`SweepJob`] and [`FeRunner`], the dispatcher by kind name;
//!   [`solve_now`] for the foreground.
//! - [`hooks`] — [`FeHooks`]: sweep datasets and job metrics.
//!
//! Depends on: `jobs`, `sweep`, `model`, `dataset`, `muscles` and
//! [`app::error`](crate::app::error); never on axum or tokio.

pub mod estimate;
pub mod hooks;
pub mod output;
pub mod request;
pub mod runner;

pub use hooks::FeHooks;
pub use output::{SolveResult, SweepJobResult, SWEEP_ARTIFACT, VTU_ARTIFACT};
pub use request::{
    length_range_mm, AngleRule, Direction, GeometryChoice, JobLimits, JointChoice, ModelOverrides,
    Plan, RequestError, SolveRequest, MAX_ANGLES, MAX_APERTURE_DEG, MAX_JOB_LOAD_N,
    MIN_SWEEP_ANGLES, SCALE_RANGE,
};
pub use runner::{
    fe_job, kind_names, run_plan, solve_from_cache, solve_now, FeJob, FeRunner, SolveJob, SweepJob,
    FE_JOBS,
};
