//! [`FeHooks`]: what the application does when its jobs end — a finished sweep becomes a
//! dataset in the registry, and every run's duration and FE stage timings become metrics.
//!
//! Depends on: `jobs` (the hook trait), `dataset` (the registry, a dataset from a sweep),
//! `model` (the default model a job's overrides apply to), the job kinds, requests and outputs
//! beside it (`super::runner`, `super::request`, `super::output`) and `app::error`.

use std::sync::Arc;

use crate::app::error::AppError;
use crate::app::jobs::output::{dataset_id, SWEEP_ARTIFACT};
use crate::app::jobs::request::SolveRequest;
use crate::app::jobs::runner::SweepJob;
use crate::dataset::fe::{dataset_from_sweep, FeFixture};
use crate::dataset::{DatasetKind, DatasetRegistry};
use crate::jobs::{JobHooks, JobOutput, JobRecord, RunSummary};
use crate::model::ModelFile;

/// Registers each finished sweep's dataset, and records job timings as metrics.
pub struct FeHooks {
    pub registry: Arc<DatasetRegistry>,
}

impl JobHooks for FeHooks {
    fn on_success(&self, job: &JobRecord, output: &JobOutput) {
        if job.kind.as_str() != SweepJob::NAME {
            return;
        }
        let Some((_, bytes)) = output
            .artifacts
            .iter()
            .find(|(name, _)| name == SWEEP_ARTIFACT)
        else {
            tracing::error!(job = %job.id, "a sweep job finished without its sweep artifact");
            return;
        };
        match register_sweep(&self.registry, job, bytes) {
            Ok(id) => tracing::info!(job = %job.id, dataset = %id, "sweep dataset registered"),
            Err(e) => {
                tracing::error!(job = %job.id, error = %e, "cannot register the sweep's dataset")
            }
        }
    }

    fn on_run_end(&self, job: &JobRecord, run: &RunSummary) {
        let kind = job.kind.as_str().to_string();
        metrics::histogram!("elbow_effort_job_duration_seconds", "kind" => kind.clone())
            .record(run.elapsed.as_secs_f64());
        for (stage, time) in &run.stages {
            metrics::histogram!("elbow_effort_fe_stage_seconds", "kind" => kind.clone(), "stage" => stage.clone())
                .record(time.as_secs_f64());
        }
    }
}

/// Registers the dataset of sweep job `job` from its `sweep.json` artifact; returns its id.
/// The model the job ran (the default model with the request's overrides) gives the dataset
/// its geometry, when it still has the sweep's model hash.
pub fn register_sweep(
    registry: &DatasetRegistry,
    job: &JobRecord,
    bytes: &[u8],
) -> Result<String, AppError> {
    let fixture: FeFixture = serde_json::from_slice(bytes).map_err(AppError::internal)?;
    let id = dataset_id(&job.id);
    let title = format!("Sweep job {}", job.id);
    let model = model_of(&job.request);
    let dataset = dataset_from_sweep(
        &id,
        &title,
        DatasetKind::Job,
        &fixture.sweep,
        model.as_ref(),
    )?;
    registry.insert(dataset);
    Ok(id)
}

/// The model file a stored job request runs, if the request still reads and applies.
fn model_of(request: &serde_json::Value) -> Option<ModelFile> {
    let request: SolveRequest = serde_json::from_value(request.clone()).ok()?;
    let overrides = request.model.unwrap_or_default();
    overrides.apply(&ModelFile::default_model()).ok()
}
