//! The datasets a process starts with: the paper's and the `fe` sweep of the default model
//! (from the shipped fixture, the data-dir cache, or computed now with progress in the log),
//! the datasets of sweep jobs that finished before a restart, and the smaller set the offline
//! commands use.
//!
//! Depends on: `dataset`, `model` and `sweep` (the default model's sweep key), `jobs` (the
//! queue's finished sweeps), the job types of `app::jobs` and `app::error`.

use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

use crate::app::error::AppError;
use crate::app::jobs::hooks::register_sweep;
use crate::app::jobs::output::{dataset_id, SWEEP_ARTIFACT};
use crate::app::jobs::runner::{FeJob, SweepJob};
use crate::dataset::fe::{self, FE_FIXTURE_JSON};
use crate::dataset::paper::paper_dataset;
use crate::dataset::segments_cache::Lookup;
use crate::dataset::{DatasetRegistry, SegmentsCache, SegmentsSpec};
use crate::jobs::{
    JobError, JobQueue, JobState, JobStore, PostgresJobStore, PostgresOptions, SqliteJobStore,
};
use crate::model::ModelFile;
use crate::sweep::{SweepResult, SweepSettings};

/// The job-store directory inside a data dir.
pub fn jobs_dir(data_dir: &Path) -> PathBuf {
    data_dir.join("jobs")
}

/// Where the job store is: SQLite in `jobs_dir`, or the PostgreSQL database every replica
/// shares.
#[derive(Debug, Clone)]
pub struct StoreLocation {
    pub jobs_dir: PathBuf,
    pub database_url: Option<String>,
    /// How long a claim lasts without renewal (PostgreSQL only).
    pub lease: Duration,
}

impl StoreLocation {
    /// Opens the store (migrating its schema). Blocks: never call it on an async runtime's
    /// thread (the PostgreSQL client would panic there).
    pub fn open(&self) -> Result<Arc<dyn JobStore>, JobError> {
        match &self.database_url {
            Some(url) => {
                let options = PostgresOptions {
                    lease: self.lease,
                    ..PostgresOptions::default()
                };
                let store = PostgresJobStore::open(url, options)?;
                tracing::info!(
                    lease_secs = self.lease.as_secs_f64(),
                    "job store: postgresql"
                );
                Ok(Arc::new(store))
            }
            None => {
                let store = SqliteJobStore::open(&self.jobs_dir)?;
                tracing::info!(path = %store.path().display(), "job store: sqlite");
                Ok(Arc::new(store))
            }
        }
    }
}

/// Registers the dataset of every sweep another replica finishes, as the shared store reports
/// it, and after a listener reconnect every sweep not known yet — so `/datasets` and
/// `/effort?dataset=sweep-…` answer on every replica without a restart. The work (reading the
/// artifact, fitting the curves) runs on a thread of its own, not the store's listener. With
/// SQLite nothing is reported and the hooks register this process's sweeps.
pub fn follow_shared_sweeps(queue: &JobQueue, registry: &Arc<DatasetRegistry>) {
    let (tx, rx) = mpsc::channel::<Option<String>>();
    let tx = Mutex::new(tx);
    queue.on_finished(Arc::new(move |id: Option<&str>| {
        let _ = tx
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .send(id.map(str::to_string));
    }));
    // Weak: this thread must not keep the queue, and so the store, alive; it ends with them.
    let weak_queue = queue.downgrade();
    let registry = Arc::clone(registry);
    let spawned = std::thread::Builder::new()
        .name("dataset-sync".into())
        .spawn(move || {
            while let Ok(event) = rx.recv() {
                let Some(queue) = weak_queue.upgrade() else {
                    return;
                };
                match event {
                    Some(id) => register_shared_sweep(&queue, &registry, &id),
                    None => {
                        let restored = register_finished_sweeps(&queue, &registry);
                        if restored > 0 {
                            tracing::info!(restored, "sweep datasets of other replicas registered");
                        }
                    }
                }
            }
        });
    if let Err(e) = spawned {
        tracing::error!(error = %e, "cannot start the dataset sync thread");
    }
}

/// Registers the dataset of job `id` if it is a succeeded sweep not registered yet.
fn register_shared_sweep(queue: &JobQueue, registry: &DatasetRegistry, id: &str) {
    if registry.get(&dataset_id(id)).is_some() {
        return;
    }
    let registered = queue.get(id).map_err(AppError::from).and_then(|job| {
        if job.kind != SweepJob.kind() || job.state != JobState::Succeeded {
            return Ok(None);
        }
        let bytes = queue.artifact(id, SWEEP_ARTIFACT)?;
        register_sweep(registry, &job, &bytes).map(Some)
    });
    match registered {
        Ok(Some(dataset)) => {
            tracing::info!(job = %id, %dataset, "sweep dataset of another replica registered")
        }
        Ok(None) => {}
        Err(e) => tracing::error!(job = %id, error = %e, "cannot register a shared sweep dataset"),
    }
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
    SegmentsSpec::new(
        Arc::new(file),
        settings.h_mm,
        settings.joint,
        settings.solver,
    )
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
/// dataset), skipping those already registered. Returns how many were registered.
pub fn register_finished_sweeps(queue: &JobQueue, registry: &DatasetRegistry) -> usize {
    let jobs = match queue.succeeded(&SweepJob.kind()) {
        Ok(jobs) => jobs,
        Err(e) => {
            tracing::error!(error = %e, "cannot list finished sweeps");
            return 0;
        }
    };
    let mut registered = 0;
    let known = |id: &str| registry.get(&dataset_id(id)).is_some();
    for job in jobs
        .iter()
        .filter(|j| j.state == JobState::Succeeded && !known(&j.id))
    {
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
