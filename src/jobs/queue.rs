//! [`JobQueue`]: what the HTTP layer holds — submit with back-pressure, look up, list, cancel,
//! wait for a job, read results and statistics — over any [`JobStore`].
//!
//! The store makes each state change atomic; the queue adds the policy around it: the queue's
//! capacity and its Retry-After estimate, start-up recovery, and the wake-ups that let idle
//! workers start a submitted job at once and let a waiting request see a job finish at once
//! (condition variables, with a slow poll as a safety net for changes made by another process).
//! Every method blocks on the store: from async code, call it on a blocking thread. Depends on:
//! std, tracing and the rest of `jobs`.

use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError, Weak};
use std::time::{Duration, Instant};

use super::error::JobError;
use super::record::{
    JobKind, JobPage, JobRecord, JobResult, JobState, ListQuery, NewJob, QueueStats, Recovery,
    Submitted,
};
use super::sqlite::SqliteJobStore;
use super::store::{JobStore, StoreEvent, Submission};

/// Told the id of every job that reached a final state, here or — with a shared store — on
/// another replica ([`JobQueue::on_finished`]); `None` after a resync, when any job may have.
pub type FinishedObserver = Arc<dyn Fn(Option<&str>) + Send + Sync>;

/// Limits and timings of a queue.
#[derive(Debug, Clone, PartialEq)]
pub struct QueueConfig {
    /// Most jobs waiting at once; a submit beyond it is [`JobError::QueueFull`].
    pub capacity: usize,
    /// A job that was running when its process died this many times is failed at start-up
    /// instead of being queued again.
    pub max_attempts: u32,
    /// The run time assumed by the Retry-After estimate until some job has succeeded.
    pub assumed_run_time: Duration,
    /// Retry-After never exceeds this.
    pub max_retry_after: Duration,
    /// How often a waiter re-reads the store even when not woken (changes by other processes).
    pub poll_interval: Duration,
}

impl Default for QueueConfig {
    fn default() -> Self {
        Self {
            capacity: 64,
            max_attempts: 3,
            assumed_run_time: Duration::from_secs(60),
            max_retry_after: Duration::from_secs(600),
            poll_interval: Duration::from_secs(1),
        }
    }
}

/// The job queue. Cheap to clone (one `Arc`); every clone is the same queue.
#[derive(Clone)]
pub struct JobQueue {
    inner: Arc<Inner>,
}

/// A handle that does not keep the queue alive ([`JobQueue::downgrade`]), for threads that
/// should end with it.
#[derive(Clone)]
pub struct WeakJobQueue(Weak<Inner>);

impl WeakJobQueue {
    /// The queue, while some [`JobQueue`] still holds it.
    pub fn upgrade(&self) -> Option<JobQueue> {
        self.0.upgrade().map(|inner| JobQueue { inner })
    }
}

struct Inner {
    store: Arc<dyn JobStore>,
    config: QueueConfig,
    recovery: Recovery,
    /// Workers of the pools started on this queue (for the Retry-After estimate).
    workers: AtomicUsize,
    /// In-process cancel flags of the jobs this process runs, so a cancel reaches the worker's
    /// next checkpoint without waiting for its next heartbeat.
    running: Mutex<HashMap<String, Arc<AtomicBool>>>,
    signals: Mutex<Generations>,
    work: Condvar,
    finished: Condvar,
    observers: Mutex<Vec<FinishedObserver>>,
}

/// Counters bumped on every wake-up; a waiter sleeps while the one it read is unchanged, so a
/// wake-up between its read of the store and its wait is never lost.
#[derive(Debug, Default)]
struct Generations {
    work: u64,
    finished: u64,
}

impl std::fmt::Debug for JobQueue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JobQueue")
            .field("config", &self.inner.config)
            .field("workers", &self.inner.workers.load(Ordering::Relaxed))
            .finish_non_exhaustive()
    }
}

impl JobQueue {
    /// Opens the queue over `store` and recovers the jobs a dead process left running
    /// ([`JobStore::requeue_running`]); call once at start-up, before starting workers.
    pub fn open(store: Arc<dyn JobStore>, config: QueueConfig) -> Result<Self, JobError> {
        let recovery = store.requeue_running(config.max_attempts)?;
        if recovery != Recovery::default() {
            tracing::warn!(
                requeued = recovery.requeued.len(),
                given_up = recovery.given_up.len(),
                cancelled = recovery.cancelled.len(),
                "recovered jobs left running by a previous process"
            );
        }
        let queue = Self {
            inner: Arc::new(Inner {
                store,
                config,
                recovery,
                workers: AtomicUsize::new(0),
                running: Mutex::new(HashMap::new()),
                signals: Mutex::new(Generations::default()),
                work: Condvar::new(),
                finished: Condvar::new(),
                observers: Mutex::new(Vec::new()),
            }),
        };
        // Weak: the store's listener thread must not keep the queue (and so the store) alive.
        let weak = Arc::downgrade(&queue.inner);
        let sink = move |event: StoreEvent| {
            if let Some(inner) = weak.upgrade() {
                JobQueue { inner }.on_store_event(event);
            }
        };
        if queue.inner.store.subscribe(Box::new(sink))? {
            tracing::debug!("listening to the job store's changes");
        }
        Ok(queue)
    }

    /// What a shared store's listener reports, turned into the same wake-ups as local changes.
    fn on_store_event(&self, event: StoreEvent) {
        match event {
            StoreEvent::Queued => self.wake_workers(),
            StoreEvent::Finished(id) => {
                self.notify_finished();
                self.tell_observers(Some(&id));
            }
            StoreEvent::CancelRequested(id) => {
                if let Some(flag) = self.running().get(&id) {
                    flag.store(true, Ordering::SeqCst);
                }
            }
            StoreEvent::Resync => {
                self.wake_workers();
                self.notify_finished();
                self.tell_observers(None);
            }
        }
    }

    /// Calls `observer` with the id of every job a shared store reports finished from now on —
    /// on whichever replica it ran — so a replica learns of datasets made elsewhere. It runs on
    /// the store's listener thread: keep it short. (A store without a feed reports nothing:
    /// its jobs finish in this process, whose [`JobHooks`](super::JobHooks) see them.)
    pub fn on_finished(&self, observer: FinishedObserver) {
        self.observers().push(observer);
    }

    fn tell_observers(&self, id: Option<&str>) {
        let observers = self.observers().clone();
        for observer in observers {
            observer(id);
        }
    }

    fn observers(&self) -> MutexGuard<'_, Vec<FinishedObserver>> {
        self.inner
            .observers
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }

    /// Takes back the jobs whose worker is gone ([`JobStore::requeue_running`]): called by the
    /// pool every lease period when the store is shared, so a replica that died is recovered
    /// by the others without any restart. Wakes the workers when something was queued again.
    pub fn recover_expired(&self) -> Result<Recovery, JobError> {
        let recovery = self
            .inner
            .store
            .requeue_running(self.inner.config.max_attempts)?;
        if !recovery.requeued.is_empty() {
            tracing::warn!(jobs = ?recovery.requeued, "jobs whose lease expired queued again");
            self.wake_workers();
        }
        if !recovery.given_up.is_empty() || !recovery.cancelled.is_empty() {
            tracing::warn!(given_up = ?recovery.given_up, cancelled = ?recovery.cancelled,
                "jobs whose lease expired ended");
            self.notify_finished();
        }
        Ok(recovery)
    }

    /// The in-process cancel flag of a job this process runs (the pool's lease renewal sets it
    /// when the store says a cancel was requested elsewhere).
    pub(crate) fn flag_cancel(&self, id: &str) {
        if let Some(flag) = self.running().get(id) {
            flag.store(true, Ordering::SeqCst);
        }
    }

    /// [`Self::open`] over a [`SqliteJobStore`] in `data_dir`.
    pub fn open_sqlite(data_dir: impl AsRef<Path>, config: QueueConfig) -> Result<Self, JobError> {
        let store = SqliteJobStore::open(data_dir)?;
        Self::open(Arc::new(store), config)
    }

    pub fn downgrade(&self) -> WeakJobQueue {
        WeakJobQueue(Arc::downgrade(&self.inner))
    }

    pub fn store(&self) -> &Arc<dyn JobStore> {
        &self.inner.store
    }

    pub fn config(&self) -> &QueueConfig {
        &self.inner.config
    }

    /// What start-up recovery did.
    pub fn recovery(&self) -> &Recovery {
        &self.inner.recovery
    }

    /// Enqueues a job, or returns the existing one for a repeated idempotency key and body.
    /// Errors: [`JobError::QueueFull`] with a Retry-After estimate,
    /// [`JobError::IdempotencyConflict`].
    pub fn submit(&self, job: NewJob) -> Result<Submitted, JobError> {
        let capacity = self.inner.config.capacity;
        match self.inner.store.submit(&job, capacity)? {
            Submission::Created(job) => {
                tracing::info!(job = %job.id, kind = %job.kind, "job queued");
                self.wake_workers();
                Ok(Submitted { job, created: true })
            }
            Submission::Existing(job) => {
                tracing::debug!(job = %job.id, "idempotent resubmission");
                Ok(Submitted {
                    job,
                    created: false,
                })
            }
            Submission::QueueFull { queued } => {
                let stats = self.inner.store.stats()?;
                let retry_after_secs = self.retry_after_secs(&stats);
                tracing::warn!(queued, capacity, retry_after_secs, "job queue full");
                Err(JobError::QueueFull {
                    capacity,
                    retry_after_secs,
                })
            }
        }
    }

    /// Seconds until a queue slot is likely free: a slot frees when a running job ends and a
    /// worker takes a queued one, so about one mean run time divided among the workers. With a
    /// shared store those are the workers of every replica that hold a live claim
    /// ([`QueueStats::busy_workers`]): when the queue is full every worker able to run a job is
    /// running one. Without (or with none busy) this process's own workers.
    pub fn retry_after_secs(&self, stats: &QueueStats) -> u64 {
        let per_job = stats
            .mean_run_secs
            .unwrap_or_else(|| self.inner.config.assumed_run_time.as_secs_f64());
        let local = self.inner.workers.load(Ordering::Relaxed) as u64;
        let workers = stats
            .busy_workers
            .filter(|&n| n > 0)
            .unwrap_or(local)
            .max(1) as f64;
        let max = self.inner.config.max_retry_after.as_secs().max(1);
        ((per_job / workers).ceil() as u64).clamp(1, max)
    }

    pub fn get(&self, id: &str) -> Result<JobRecord, JobError> {
        self.inner.store.get(id)
    }

    pub fn list(&self, query: &ListQuery) -> Result<JobPage, JobError> {
        self.inner.store.list(query)
    }

    /// Every succeeded job of `kind`, newest first (at start-up, an application rebuilds what
    /// earlier jobs made).
    pub fn succeeded(&self, kind: &JobKind) -> Result<Vec<JobRecord>, JobError> {
        let mut query = ListQuery {
            state: Some(JobState::Succeeded),
            kind: Some(kind.clone()),
            limit: super::record::MAX_LIST_LIMIT,
            cursor: None,
        };
        let mut jobs = Vec::new();
        loop {
            let page = self.inner.store.list(&query)?;
            jobs.extend(page.jobs);
            match page.next_cursor {
                Some(cursor) => query.cursor = Some(cursor),
                None => return Ok(jobs),
            }
        }
    }

    /// Cancels a job (see [`JobStore::request_cancel`]) and tells its worker, if it runs here.
    pub fn cancel(&self, id: &str) -> Result<JobRecord, JobError> {
        let job = self.inner.store.request_cancel(id)?;
        match job.state {
            JobState::Running => {
                if let Some(flag) = self.running().get(id) {
                    flag.store(true, Ordering::SeqCst);
                }
                tracing::info!(job = %id, "cancel requested for a running job");
            }
            JobState::Cancelled => {
                tracing::info!(job = %id, "job cancelled");
                self.notify_finished();
            }
            _ => {}
        }
        Ok(job)
    }

    /// Blocks until the job is finished or `timeout` passes, then returns it as it is
    /// (`?wait=S`). Finishing wakes the waiter at once.
    pub fn wait(&self, id: &str, timeout: Duration) -> Result<JobRecord, JobError> {
        let deadline = Instant::now() + timeout;
        loop {
            let seen = self.signals().finished;
            let job = self.inner.store.get(id)?;
            let now = Instant::now();
            if job.state.is_terminal() || now >= deadline {
                return Ok(job);
            }
            let slice = (deadline - now).min(self.inner.config.poll_interval);
            let guard = self.signals();
            let _unused = self
                .inner
                .finished
                .wait_timeout_while(guard, slice, |g| g.finished == seen)
                .unwrap_or_else(PoisonError::into_inner);
        }
    }

    pub fn result(&self, id: &str) -> Result<JobResult, JobError> {
        self.inner.store.result(id)
    }

    pub fn artifact(&self, id: &str, name: &str) -> Result<Vec<u8>, JobError> {
        self.inner.store.artifact(id, name)
    }

    /// Counts by state and the mean recent run time (metrics: queue depth, jobs by state).
    pub fn stats(&self) -> Result<QueueStats, JobError> {
        self.inner.store.stats()
    }

    /// Workers currently started on this queue.
    pub fn workers(&self) -> usize {
        self.inner.workers.load(Ordering::Relaxed)
    }

    // ---- for the worker pool -------------------------------------------------------------

    pub(crate) fn add_workers(&self, n: usize) {
        self.inner.workers.fetch_add(n, Ordering::Relaxed);
    }

    pub(crate) fn remove_workers(&self, n: usize) {
        // Saturating: a pool never removes more than it added, but never underflow anyway.
        let _ = self
            .inner
            .workers
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |w| {
                Some(w.saturating_sub(n))
            });
    }

    pub(crate) fn register_running(&self, id: &str) -> Arc<AtomicBool> {
        let flag = Arc::new(AtomicBool::new(false));
        self.running().insert(id.to_string(), Arc::clone(&flag));
        flag
    }

    pub(crate) fn unregister_running(&self, id: &str) {
        self.running().remove(id);
    }

    /// The current work generation, read before looking for work.
    pub(crate) fn work_generation(&self) -> u64 {
        self.signals().work
    }

    /// Sleeps until work may have arrived after generation `seen`, or `timeout` passes.
    pub(crate) fn wait_for_work(&self, seen: u64, timeout: Duration) {
        let guard = self.signals();
        let _unused = self
            .inner
            .work
            .wait_timeout_while(guard, timeout, |g| g.work == seen)
            .unwrap_or_else(PoisonError::into_inner);
    }

    /// Wakes every idle worker: called on submit and shutdown, and public for a shared store's
    /// change listener (a job queued by another replica).
    pub fn wake_workers(&self) {
        self.signals().work += 1;
        self.inner.work.notify_all();
    }

    /// Wakes every waiter of [`Self::wait`]: some job has finished (here, or — told by a
    /// shared store's change listener — on another replica).
    pub fn notify_finished(&self) {
        self.signals().finished += 1;
        self.inner.finished.notify_all();
    }

    fn signals(&self) -> MutexGuard<'_, Generations> {
        // Counters only: a panic elsewhere cannot leave them inconsistent.
        self.inner
            .signals
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }

    fn running(&self) -> MutexGuard<'_, HashMap<String, Arc<AtomicBool>>> {
        self.inner
            .running
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }
}
