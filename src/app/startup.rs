//! The datasets a process starts with: the paper's and the `fe` sweep of the default model
//! (from the shipped fixture, the data-dir cache, or computed now with progress in the log),
//! the datasets of sweep jobs that finished before a restart, and the smaller set the offline
//! commands use.
//!
//! Depends on: `dataset`, `model` and `sweep` (the default model's sweep key), `jobs` (the
//! queue's finished sweeps), the job types of `app::jobs` and `app::error`.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crate::app::error::AppError;
use crate::app::jobs::hooks::register_sweep;
use crate::app::jobs::output::SWEEP_ARTIFACT;
use crate::app::jobs::runner::{FeJob, SweepJob};
use crate::dataset::fe::{self, FE_FIXTURE_JSON};
use crate::dataset::paper::paper_dataset;
use crate::dataset::segments_cache::Lookup;
use crate::dataset::{DatasetRegistry, SegmentsCache, SegmentsSpec};
use crate::jobs::{JobQueue, JobState};
use crate::model::ModelFile;
use crate::sweep::{SweepResult, SweepSettings};

/// The job-store directory inside a data dir.
pub fn jobs_dir(data_dir: &Path) -> PathBuf {
    data_dir.join("jobs")
}

/// The datasets available without a server: the paper's, and the `fe` sweep when the shipped
/// fixture matches the default model (offline commands never start a sweep behind your back).
pub fn offline_registry() -> Result<Arc<DatasetRegistry>, AppError> {
    let registry = DatasetRegistry::new();
    registry.insert(paper_dataset()?);
    if let Some(sweep) = shipped_fe_sweep() {
        registry.insert(fe::fe_dataset(&sweep)?);
    }
    Ok(Arc::new(registry))
}

/// The shipped `fe` sweep, if it is the default model's under the current engine.
pub fn shipped_fe_sweep() -> Option<SweepResult> {
    let file = ModelFile::default_model();
    let key = SweepSettings::of_model(&file).cache_key(&file);
    fe::matching_sweep(FE_FIXTURE_JSON, &key)
}

/// The paper's dataset, then the `fe` sweep of the default model: from the shipped fixture when
/// its key matches, else from the data-dir cache, else computed now (progress in the log).
pub fn load_startup_datasets(registry: &DatasetRegistry, data_dir: &Path) -> Result<(), AppError> {
    let start = Instant::now();
    registry.insert(paper_dataset()?);
    let last_logged = Mutex::new((String::new(), -1.0_f64));
    let log_progress = |stage: &str, fraction: f64| -> Result<(), String> {
        let mut last = last_logged.lock().unwrap_or_else(|e| e.into_inner());
        if last.0 != stage || fraction - last.1 >= 0.1 {
            tracing::info!(
                stage,
                percent = (100.0 * fraction).round(),
                "computing the fe sweep"
            );
            *last = (stage.to_string(), fraction);
        }
        Ok(())
    };
    let (sweep, origin) = fe::startup_sweep(data_dir, &log_progress)?;
    registry.insert(fe::fe_dataset(&sweep)?);
    tracing::info!(
        origin = ?origin,
        seconds = start.elapsed().as_secs_f64(),
        key = %sweep.key,
        "start-up datasets loaded"
    );
    Ok(())
}

/// The default model's condensed segments, as the `fe` dataset's geometry asks the cache for
/// them (its sweep's mesh size and joint are the model file's own).
pub fn default_segments() -> SegmentsSpec {
    let file = ModelFile::default_model();
    let settings = SweepSettings::of_model(&file);
    SegmentsSpec::new(Arc::new(file), settings.h_mm, settings.joint)
}

/// Starts the default model's condensed segments in the background — read back from the
/// cache's directory, else computed (about 3 s) and written there — without waiting for them.
pub fn warm_default_segments(cache: &SegmentsCache) -> SegmentsSpec {
    let spec = default_segments();
    if let Lookup::Failed(why) = cache.lookup(&spec) {
        tracing::error!(error = %why, "the default model's condensed segments cannot be built");
    }
    spec
}

/// Registers the datasets of every sweep job that succeeded before (restarts lose no
/// dataset). Returns how many were registered.
pub fn register_finished_sweeps(queue: &JobQueue, registry: &DatasetRegistry) -> usize {
    let jobs = match queue.succeeded(&SweepJob.kind()) {
        Ok(jobs) => jobs,
        Err(e) => {
            tracing::error!(error = %e, "cannot list finished sweeps");
            return 0;
        }
    };
    let mut registered = 0;
    for job in jobs.iter().filter(|j| j.state == JobState::Succeeded) {
        match queue
            .artifact(&job.id, SWEEP_ARTIFACT)
            .map_err(AppError::from)
            .and_then(|bytes| register_sweep(registry, job, &bytes))
        {
            Ok(_) => registered += 1,
            Err(e) => tracing::error!(job = %job.id, error = %e, "cannot restore a sweep dataset"),
        }
    }
    registered
}
