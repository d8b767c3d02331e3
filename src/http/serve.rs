//! Running the service: open the job store, bind the socket, load the start-up datasets off the
//! async runtime while `/healthz` already answers, start the job workers, serve until SIGTERM or
//! Ctrl-C (taken by [`StopSignals`](crate::http::signals::StopSignals)), then drain — in-flight
//! requests within a grace period, running jobs back to the queue.
//!
//! Depends on: `app` (start-up datasets, the FE runner and hooks), `jobs` (queue, workers),
//! `dataset` (the registry) and the rest of `http`.

use std::future::IntoFuture;
use std::net::IpAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::net::TcpListener;

use crate::app::jobs::{FeHooks, FeRunner, JobLimits};
use crate::app::startup::{
    follow_shared_sweeps, jobs_dir, load_startup_datasets, register_finished_sweeps,
    warm_default_segments, StoreLocation,
};
use crate::app::AppError;
use crate::dataset::{DatasetRegistry, SegmentsCache};
use crate::http::signals::StopSignals;
use crate::http::{router_with, worker_router, AppState, HttpPolicy};
use crate::jobs::{
    default_workers, JobError, JobQueue, MemoryBudget, PoolConfig, QueueConfig, WorkerPool,
};

/// What one process of the service does. `Api` and `Worker` split one service over processes
/// that share a job store: HTTP replicas scale with requests, workers with FE work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// HTTP and job workers: one process is the whole service.
    All,
    /// HTTP, submitting jobs to the store; runs none.
    Api,
    /// Job workers; HTTP only for `/healthz`, `/readyz` and `/metrics` (probes, scrapes).
    Worker,
    /// HTTP without any job store (`--no-jobs`): the job routes answer 404 problems.
    EffortOnly,
}

impl Role {
    fn has_store(self) -> bool {
        self != Self::EffortOnly
    }

    fn runs_jobs(self) -> bool {
        matches!(self, Self::All | Self::Worker)
    }
}

/// What `serve` is told (the command line and environment of `elbow-effort serve`).
#[derive(Debug, Clone)]
pub struct ServiceSettings {
    pub bind: IpAddr,
    pub port: u16,
    /// Where the service keeps what it computes (caches, jobs).
    pub data_dir: PathBuf,
    /// Job worker threads; `None` for one per core minus one.
    pub workers: Option<usize>,
    pub queue_capacity: usize,
    pub job_time_limit: Duration,
    /// Memory one job may use, GiB.
    pub job_memory_gib: f64,
    /// Memory all the job workers of this process may use at once, GiB (`None`: the same as
    /// `job_memory_gib`, so one job at its limit runs alone).
    pub job_memory_budget_gib: Option<f64>,
    /// Models kept in the in-memory cache of condensed segments (at least 1).
    pub fe_cache_entries: usize,
    /// The whole shutdown, from the first stop signal to the exit: the drain delay, in-flight
    /// requests and the jobs' checkpoints all fit in it.
    pub shutdown_grace: Duration,
    /// After the stop signal, how long the socket still accepts while `/readyz` answers 503,
    /// so that a load balancer stops routing here before connections are refused.
    pub drain_delay: Duration,
    pub role: Role,
    /// A PostgreSQL job store shared by replicas; `None` for SQLite under the data dir.
    pub database_url: Option<String>,
    /// How long a running job's claim lasts without renewal (shared store only).
    pub job_lease: Duration,
    pub policy: HttpPolicy,
}

/// Why the service could not start, or stopped abnormally.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error("cannot create data dir {}: {source}", path.display())]
    DataDir {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot open the job store: {0}")]
    JobStore(#[source] JobError),
    #[error("cannot listen on {bind}:{port}: {source}")]
    Listen {
        bind: IpAddr,
        port: u16,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot start the job workers: {0}")]
    Workers(#[source] JobError),
    #[error("cannot take over the stop signals (SIGTERM, SIGINT): {0}")]
    Signals(#[source] std::io::Error),
    #[error("dataset loader crashed: {0}")]
    LoaderCrashed(#[source] tokio::task::JoinError),
    #[error("cannot load the start-up datasets: {0}")]
    Datasets(#[source] AppError),
    /// The runtime, the socket or the server failed.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// A task of the service panicked or was cancelled.
    #[error(transparent)]
    Task(#[from] tokio::task::JoinError),
}

fn gib_bytes(gib: f64) -> u64 {
    // At least 0.1 GiB: a zero or negative setting would refuse every job.
    (gib.max(0.1) * (1u64 << 30) as f64) as u64
}

/// The limit a submitted job's estimate must fit: its own (`--job-memory-gib`) or, when that is
/// smaller, the budget of all workers, since a job above the whole budget could never start.
fn job_limits(job_memory_gib: f64, budget_gib: Option<f64>) -> JobLimits {
    let job = gib_bytes(job_memory_gib);
    match budget_gib.map(gib_bytes) {
        Some(budget) if budget < job => JobLimits {
            memory_bytes: budget,
            setting: "--job-memory-budget",
        },
        _ => JobLimits {
            memory_bytes: job,
            setting: "--job-memory-gib",
        },
    }
}

/// Kept from the jobs' share of the grace period: time to record the hand-backs and exit.
const EXIT_MARGIN: Duration = Duration::from_millis(500);

/// Runs the service on a new tokio runtime until it is stopped.
pub fn serve(settings: ServiceSettings) -> Result<(), ServeError> {
    std::fs::create_dir_all(&settings.data_dir).map_err(|source| ServeError::DataDir {
        path: settings.data_dir.clone(),
        source,
    })?;
    // Before any thread starts, so that every thread inherits the blocked stop signals.
    let signals = StopSignals::take_over().map_err(ServeError::Signals)?;
    let runtime = tokio::runtime::Runtime::new()?;
    runtime.block_on(run_service(settings, signals))
}

async fn run_service(settings: ServiceSettings, signals: StopSignals) -> Result<(), ServeError> {
    let registry = Arc::new(DatasetRegistry::new());
    let limits = job_limits(settings.job_memory_gib, settings.job_memory_budget_gib);
    let budget = MemoryBudget::new(gib_bytes(
        settings
            .job_memory_budget_gib
            .unwrap_or(settings.job_memory_gib),
    ));
    let queue = if settings.role.has_store() {
        let queue_config = QueueConfig {
            capacity: settings.queue_capacity.max(1),
            ..QueueConfig::default()
        };
        let store_at = StoreLocation {
            jobs_dir: jobs_dir(&settings.data_dir),
            database_url: settings.database_url.clone(),
            lease: settings.job_lease,
        };
        // On a blocking thread: the PostgreSQL client must never run on the async runtime's.
        let queue =
            tokio::task::spawn_blocking(move || JobQueue::open(store_at.open()?, queue_config))
                .await?
                .map_err(ServeError::JobStore)?;
        follow_shared_sweeps(&queue, &registry);
        tracing::info!(recovery = ?queue.recovery(), "job store open");
        Some(queue)
    } else {
        tracing::info!("no job store (--no-jobs): the job routes answer 404");
        None
    };
    // The default model's condensed segments start at once, on a thread of their own: readiness
    // does not wait for them (`/readyz` says whether they are warm).
    let fe_cache = SegmentsCache::new(
        Some(SegmentsCache::dir_of(&settings.data_dir)),
        settings.fe_cache_entries.max(1),
    );
    let default_segments = warm_default_segments(&fe_cache);
    let mut state = AppState::new(Arc::clone(&registry))
        .with_fe_cache(fe_cache.clone(), Some(default_segments));
    if let Some(queue) = &queue {
        state = state.with_jobs(queue.clone(), limits);
    }
    let listener = TcpListener::bind((settings.bind, settings.port))
        .await
        .map_err(|source| ServeError::Listen {
            bind: settings.bind,
            port: settings.port,
            source,
        })?;
    let address = listener.local_addr()?;

    // Datasets load off the async runtime; the socket answers /healthz meanwhile.
    let loader_state = state.clone();
    let data_dir = settings.data_dir.clone();
    let loader_queue = queue.clone();
    let loader = tokio::task::spawn_blocking(move || -> Result<(), AppError> {
        load_startup_datasets(&loader_state.registry, &data_dir)?;
        if let Some(queue) = &loader_queue {
            let restored = register_finished_sweeps(queue, &loader_state.registry);
            if restored > 0 {
                tracing::info!(restored, "sweep datasets of earlier jobs registered");
            }
        }
        loader_state.mark_ready();
        Ok(())
    });
    // FE work runs on the pool's own threads, never on the async runtime.
    let pool = match &queue {
        Some(queue) if settings.role.runs_jobs() => Some(
            WorkerPool::start(
                queue,
                Arc::new(FeRunner {
                    limits,
                    cache: Some(fe_cache),
                }),
                Arc::new(FeHooks {
                    registry: Arc::clone(&registry),
                }),
                PoolConfig {
                    workers: settings.workers.unwrap_or_else(default_workers).max(1),
                    time_limit: Some(settings.job_time_limit.max(Duration::from_secs(1))),
                    memory_budget: Some(budget),
                    ..PoolConfig::default()
                },
            )
            .map_err(ServeError::Workers)?,
        ),
        _ => None,
    };
    tracing::info!(role = ?settings.role, workers = pool.is_some(), "role");
    tracing::info!(%address, data_dir = %settings.data_dir.display(), "listening on http://{address}");

    // The first signal starts one grace period. At once: `/readyz` answers 503 and the job
    // workers are told to stop at their next checkpoint (a job handed back is re-queued without
    // using up an attempt). After the drain delay — time for a load balancer to see the 503 and
    // stop sending here — the socket stops accepting and in-flight requests finish. Whatever
    // is still running when the grace ends is cut off; the process exits within it.
    let (signal_tx, signal_rx) = tokio::sync::oneshot::channel::<Instant>();
    let (stop_tx, stop_rx) = tokio::sync::watch::channel(false);
    let drain_delay = settings.drain_delay.min(settings.shutdown_grace);
    let draining = state.clone();
    tokio::spawn(async move {
        let signal = signals.received().await;
        let at = Instant::now();
        draining.mark_draining();
        tracing::info!(
            signal,
            drain_delay_secs = drain_delay.as_secs_f64(),
            "shutdown signal received; /readyz now answers 503"
        );
        let _ = signal_tx.send(at);
        tokio::time::sleep(drain_delay).await;
        let _ = stop_tx.send(true);
    });
    let app = if settings.role == Role::Worker {
        worker_router(state, &settings.policy)
    } else {
        router_with(state, &settings.policy)
    };
    let mut server_stop = stop_rx;
    let server = axum::serve(listener, app).with_graceful_shutdown(async move {
        let _ = server_stop.wait_for(|stop| *stop).await;
    });
    let mut server = tokio::spawn(server.into_future());

    // A dataset that cannot be built is a broken installation: stop rather than serve unready.
    loader
        .await
        .map_err(ServeError::LoaderCrashed)?
        .map_err(ServeError::Datasets)?;
    tracing::info!(datasets = ?registry.ids(), "ready");

    let signalled_at = tokio::select! {
        served = &mut server => {
            // The server ended without a signal: a failure (or it was never started).
            served??;
            Instant::now()
        }
        at = signal_rx => at.unwrap_or_else(|_| Instant::now()),
    };
    let grace = settings.shutdown_grace;
    let deadline = signalled_at + grace;
    // The jobs' share: until the deadline less a margin to record their hand-back and exit.
    let jobs = pool.map(|pool| {
        let share = deadline
            .saturating_duration_since(Instant::now())
            .saturating_sub(EXIT_MARGIN);
        tokio::task::spawn_blocking(move || pool.shutdown(share))
    });
    if !server.is_finished() {
        tokio::select! {
            served = &mut server => {
                served??;
            }
            _ = tokio::time::sleep_until(deadline.into()) => {
                tracing::warn!(grace_secs = grace.as_secs(), "shutdown deadline passed with requests in flight; closing them");
                server.abort();
            }
        }
    }
    if let Some(jobs) = jobs {
        let report = jobs.await?;
        tracing::info!(requeued = ?report.requeued, still_running = ?report.still_running, "job workers stopped");
    }
    tracing::info!(seconds = signalled_at.elapsed().as_secs_f64(), "stopped");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::jobs::{AngleRule, SolveRequest};

    const GIB: u64 = 1 << 30;

    #[test]
    fn the_smaller_of_the_job_limit_and_the_budget_refuses_at_submission() {
        assert_eq!(
            job_limits(12.0, None),
            JobLimits {
                memory_bytes: 12 * GIB,
                setting: "--job-memory-gib"
            }
        );
        assert_eq!(job_limits(1.0, Some(4.0)).setting, "--job-memory-gib");
        let budget = job_limits(12.0, Some(0.5));
        assert_eq!(budget.memory_bytes, GIB / 2);
        assert_eq!(budget.setting, "--job-memory-budget");
    }

    /// A request above a 0.5 GiB budget gets the 422 detail that names the budget's setting.
    /// h = 2 mm on the default (hinge) model is estimated at 4.35 GB (the measured point of
    /// `estimate_bytes`), far above 0.5 GiB, whatever the solver choice.
    #[test]
    fn a_request_above_the_whole_budget_is_refused_naming_it() {
        let request: SolveRequest =
            serde_json::from_value(serde_json::json!({"angle": 90, "h": 2.0, "solver": "direct"}))
                .unwrap();
        let err = request
            .plan(AngleRule::Given, &job_limits(12.0, Some(0.5)))
            .unwrap_err();
        assert_eq!(err.field, "h");
        assert!(err.detail.contains("--job-memory-budget"), "{}", err.detail);
        assert!(!err.malformed);
    }
}
