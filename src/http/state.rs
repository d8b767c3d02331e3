//! What every handler shares: the dataset registry, readiness, the job queue with its limits,
//! the cache of condensed segments, and the rendered OpenAPI document (YAML to serve, JSON for
//! the explorer).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::app::datasets::dataset;
use crate::app::jobs::JobLimits;
use crate::dataset::segments_cache::DEFAULT_CAPACITY;
use crate::dataset::{Dataset, DatasetRegistry, SegmentsCache, SegmentsSpec};
use crate::jobs::JobQueue;

use super::error::ApiError;

#[derive(Clone)]
pub struct AppState {
    pub registry: Arc<DatasetRegistry>,
    /// Set once the start-up datasets are loaded; `/readyz` reports it.
    pub ready: Arc<AtomicBool>,
    /// Set at the first stop signal: `/readyz` answers 503 from then on.
    pub draining: Arc<AtomicBool>,
    /// Filled by [`super::router`] from the same route table that serves the requests.
    pub(crate) openapi_yaml: Arc<str>,
    /// The same document as JSON, which the API explorer lists.
    pub(crate) openapi_json: Arc<serde_json::Value>,
    /// The background job queue (absent in a service built without one).
    pub jobs: Option<JobsState>,
    /// The condensed segments behind `method=fe` and immediate `/solve`s.
    pub fe_cache: SegmentsCache,
    /// The default model's segments, which `/readyz` reports warm or not (none: not known).
    pub default_segments: Option<SegmentsSpec>,
}

/// What the job routes need.
#[derive(Clone)]
pub struct JobsState {
    pub queue: JobQueue,
    pub limits: JobLimits,
}

impl AppState {
    pub fn new(registry: Arc<DatasetRegistry>) -> Self {
        Self {
            registry,
            ready: Arc::new(AtomicBool::new(false)),
            draining: Arc::new(AtomicBool::new(false)),
            openapi_yaml: Arc::from(""),
            openapi_json: Arc::new(serde_json::Value::Null),
            jobs: None,
            fe_cache: SegmentsCache::new(None, DEFAULT_CAPACITY),
            default_segments: None,
        }
    }

    /// The same state with this cache of condensed segments, whose `default` entry `/readyz`
    /// reports.
    pub fn with_fe_cache(mut self, cache: SegmentsCache, default: Option<SegmentsSpec>) -> Self {
        self.fe_cache = cache;
        self.default_segments = default;
        self
    }

    /// The same state with a job queue.
    pub fn with_jobs(mut self, queue: JobQueue, limits: JobLimits) -> Self {
        self.jobs = Some(JobsState { queue, limits });
        self
    }

    pub fn jobs(&self) -> Result<&JobsState, ApiError> {
        // 404, not 503: an effort-only replica (`--no-jobs`) will never have jobs, and a 503
        // would tell clients and load balancers to retry here.
        self.jobs.as_ref().ok_or_else(|| ApiError::NotFound {
            parameter: None,
            detail: "jobs are disabled on this replica (serve --no-jobs): it answers effort \
                     queries only; submit and read jobs on a replica with a job store"
                .into(),
            valid: None,
        })
    }

    pub fn mark_ready(&self) {
        self.ready.store(true, Ordering::Release);
    }

    pub fn mark_draining(&self) {
        self.draining.store(true, Ordering::Release);
    }

    pub fn is_draining(&self) -> bool {
        self.draining.load(Ordering::Acquire)
    }

    pub fn is_ready(&self) -> bool {
        self.ready.load(Ordering::Acquire)
    }

    /// The named dataset, or the default one; a 404 lists the ids that exist.
    pub fn dataset(&self, id: Option<&str>) -> Result<Arc<Dataset>, ApiError> {
        Ok(dataset(&self.registry, id)?)
    }
}
