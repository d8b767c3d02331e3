//! [`FeHooks`]: what the application does when its jobs end — a finished sweep becomes a
//! dataset in the registry, and every run's duration and FE stage timings become metrics.
//!
//! Depends on: `jobs` (the hook trait), `dataset` (the registry, a dataset from a sweep), the
//! job kinds and outputs beside it (`super::runner`, `super::output`) and `app::error`.

use std::sync::Arc;

use crate::app::error::AppError;
use crate::app::jobs::output::{dataset_id, SWEEP_ARTIFACT};
use crate::app::jobs::runner::SweepJob;
use crate::dataset::fe::{dataset_from_sweep, FeFixture};
use crate::dataset::{DatasetKind, DatasetRegistry};
use crate::jobs::{JobHooks, JobOutput, JobRecord, RunSummary};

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
        match register_sweep(&self.registry, &job.id, bytes) {
            Ok(id) => tracing::info!(job = %job.id, dataset = %id, "sweep dataset registered"),
            Err(e) => {
                tracing::error!(job = %job.id, error = %e, "cannot register the sweep's dataset")
            }
        }
    }

    fn on_run_end(&self, job: &JobRecord, run: &RunSummary) {
        let kind = job.kind.as_str().to_string();
        metrics::histogram!("job_duration_seconds", "kind" => kind.clone())
            .record(run.elapsed.as_secs_f64());
        for (stage, time) in &run.stages {
            metrics::histogram!("fe_stage_seconds", "kind" => kind.clone(), "stage" => stage.clone())
                .record(time.as_secs_f64());
        }
    }
}

/// Registers the dataset of sweep job `job_id` from its `sweep.json` artifact; returns its id.
pub fn register_sweep(
    registry: &DatasetRegistry,
    job_id: &str,
    bytes: &[u8],
) -> Result<String, AppError> {
    let fixture: FeFixture = serde_json::from_slice(bytes).map_err(AppError::internal)?;
    let id = dataset_id(job_id);
    let title = format!("Sweep job {job_id}");
    let dataset = dataset_from_sweep(&id, &title, DatasetKind::Job, &fixture.sweep)?;
    registry.insert(dataset);
    Ok(id)
}
