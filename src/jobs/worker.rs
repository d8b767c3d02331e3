//! The [`WorkerPool`]: N plain std threads that claim queued jobs and hand them to a
//! [`JobRunner`], with the [`JobContext`] a runner reports progress to and checks for
//! cancellation, its time limit and shutdown.
//!
//! What a job computes is the runner's business (the FE engine plugs one in); this module owns
//! the life around it: claim, run on a blocking thread, catch a panic, record the outcome,
//! announce a success, wake whoever waits. Interruption is cooperative — a runner stops only at
//! a [`JobContext::checkpoint`] — because an FE factorisation cannot be torn down safely from
//! outside. Never async, never axum. Depends on: std, tracing and the rest of `jobs`.

use std::any::Any;
use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::budget::{Admission, MemoryBudget};
use super::error::JobError;
use super::queue::JobQueue;
use super::record::{JobOutput, JobRecord, JobState};
use super::store::Outcome;

/// Computes one job. Called on a worker thread; may block for minutes, and should call
/// [`JobContext::checkpoint`] between its stages (and inside long loops) and propagate its
/// error with `?`.
pub trait JobRunner: Send + Sync {
    fn run(&self, job: &JobRecord, ctx: &JobContext) -> Result<JobOutput, JobFailure>;

    /// Peak bytes the run of `job` is expected to use, checked against the pool's
    /// [`PoolConfig::memory_budget`] before it starts; `None` (the default) when unknown, and
    /// such a job starts without taking any of the budget.
    fn memory_estimate(&self, job: &JobRecord) -> Option<u64> {
        let _ = job;
        None
    }
}

/// Any suitable closure is a runner (tests, small tools).
impl<F> JobRunner for F
where
    F: Fn(&JobRecord, &JobContext) -> Result<JobOutput, JobFailure> + Send + Sync,
{
    fn run(&self, job: &JobRecord, ctx: &JobContext) -> Result<JobOutput, JobFailure> {
        self(job, ctx)
    }
}

/// Why a run did not produce an output.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JobFailure {
    /// A checkpoint said stop; the pool decides what that means for the job.
    #[error(transparent)]
    Interrupted(#[from] Interrupted),
    /// The job cannot be done (bad model, solver failure, …): it fails with this message.
    #[error("{0}")]
    Failed(String),
}

impl JobFailure {
    pub fn failed(message: impl std::fmt::Display) -> Self {
        Self::Failed(message.to_string())
    }

    /// The error and its chain of sources, joined by ": ".
    pub fn from_error(err: &(dyn std::error::Error + 'static)) -> Self {
        let mut message = err.to_string();
        let mut source = err.source();
        while let Some(cause) = source {
            message.push_str(": ");
            message.push_str(&cause.to_string());
            source = cause.source();
        }
        Self::Failed(message)
    }
}

/// What a checkpoint reports when the run must stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Interrupted {
    /// A cancel was requested: the job ends cancelled.
    #[error("the job was cancelled")]
    Cancelled,
    /// The per-job time limit passed: the job fails.
    #[error("time limit of {} exceeded", humantime::format_duration(*limit))]
    TimedOut { limit: Duration },
    /// The pool is shutting down: the job goes back to the queue, to run again later.
    #[error("the worker pool is shutting down")]
    ShuttingDown,
    /// The job is no longer this worker's (finished elsewhere, or its lease expired and another
    /// worker took it): the run is abandoned and nothing is recorded.
    #[error("the job is no longer held by this worker")]
    LeaseLost,
}

/// What the owner of the pool learns about runs. Every method has an empty default; hooks run
/// on the worker thread, and a panic in one is logged and swallowed.
pub trait JobHooks: Send + Sync {
    /// A job's run succeeded with `output`; called just before the success is stored (`job` is
    /// the running record), so a sweep's dataset is registered before any client — a
    /// [`JobQueue::wait`]er or a poller reading the store — can see the job done. If the store
    /// then refuses (the lease was lost), the job runs again and this is called again with an
    /// output of the same job, so the hook must be idempotent.
    fn on_success(&self, job: &JobRecord, output: &JobOutput) {
        let _ = (job, output);
    }

    /// A run ended, however (`job` is as stored afterwards: finished, or queued again after a
    /// shutdown). For metrics: job duration and per-stage timings.
    fn on_run_end(&self, job: &JobRecord, run: &RunSummary) {
        let _ = (job, run);
    }
}

/// Hooks that do nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHooks;

impl JobHooks for NoHooks {}

/// Timings of one run, for [`JobHooks::on_run_end`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// From claim to the recorded outcome.
    pub elapsed: Duration,
    /// Each stage the runner reported, in order, with the time spent in it.
    pub stages: Vec<(String, Duration)>,
    /// Set when a checkpoint stopped the run.
    pub interrupted: Option<Interrupted>,
}

/// Size and timings of a pool.
#[derive(Debug, Clone, PartialEq)]
pub struct PoolConfig {
    /// Worker threads (at least 1).
    pub workers: usize,
    /// Longest one run may take, counted from its claim (a job run again after a restart gets
    /// a fresh limit) and seen at checkpoints; `None` for no limit.
    pub time_limit: Option<Duration>,
    /// Least time between two progress writes of one job with the same stage (a stage change
    /// is written at once), so a tight loop reporting progress does not hammer the store.
    pub progress_interval: Duration,
    /// Least time between two heartbeats of one job; a heartbeat also reads the store's cancel
    /// flag (a cancel made by another process).
    pub heartbeat_interval: Duration,
    /// How long an idle worker sleeps before looking at the store again when nobody wakes it
    /// (jobs submitted by another process).
    pub idle_poll: Duration,
    /// The memory all this pool's workers share, by the runner's
    /// [`JobRunner::memory_estimate`]: a job starts only when its estimate fits beside the
    /// running jobs' (`super::budget`). `None`: no shared limit.
    pub memory_budget: Option<MemoryBudget>,
}

impl Default for PoolConfig {
    fn default() -> Self {
        Self {
            workers: default_workers(),
            time_limit: Some(Duration::from_secs(3600)),
            progress_interval: Duration::from_millis(250),
            heartbeat_interval: Duration::from_secs(1),
            idle_poll: Duration::from_secs(2),
            memory_budget: None,
        }
    }
}

/// One worker per core, minus one for the HTTP side; at least one.
pub fn default_workers() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2)
        .saturating_sub(1)
        .max(1)
}

/// What [`WorkerPool::shutdown`] did.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ShutdownReport {
    /// Jobs put back in the queue, their attempt not counted: stopped at a checkpoint, or
    /// handed back at the deadline when their runner reached none in time.
    pub requeued: Vec<String>,
    /// Jobs the store would not take back at the deadline (it could not be reached); they
    /// stay `running` there and are recovered at the next start (or by another replica once
    /// their lease expires).
    pub still_running: Vec<String>,
}

/// Running worker threads.
pub struct WorkerPool {
    queue: JobQueue,
    shared: Arc<PoolShared>,
    handles: Vec<JoinHandle<()>>,
    exited: mpsc::Receiver<usize>,
}

struct PoolShared {
    stopping: Arc<AtomicBool>,
    /// The token naming this pool's workers (`<process>/worker-N`).
    process: String,
    /// Worker index → the job it runs now.
    current: Mutex<HashMap<usize, String>>,
    requeued: Mutex<Vec<String>>,
}

impl PoolShared {
    fn current(&self) -> MutexGuard<'_, HashMap<usize, String>> {
        self.current.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl std::fmt::Debug for WorkerPool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorkerPool")
            .field("workers", &self.handles.len())
            .field("stopping", &self.shared.stopping.load(Ordering::Relaxed))
            .finish_non_exhaustive()
    }
}

impl WorkerPool {
    /// Starts `config.workers` threads (`job-worker-N`) taking jobs from `queue`.
    pub fn start(
        queue: &JobQueue,
        runner: Arc<dyn JobRunner>,
        hooks: Arc<dyn JobHooks>,
        config: PoolConfig,
    ) -> Result<Self, JobError> {
        let workers = config.workers.max(1);
        // Worker names must be unique across processes and replicas (in a container every
        // process is pid 1), because a shared store fences a worker's updates by its name.
        let process = uuid::Uuid::new_v4().simple().to_string()[..12].to_string();
        let shared = Arc::new(PoolShared {
            stopping: Arc::new(AtomicBool::new(false)),
            process: process.clone(),
            current: Mutex::new(HashMap::new()),
            requeued: Mutex::new(Vec::new()),
        });
        let (exited_tx, exited) = mpsc::channel();
        let mut pool = Self {
            queue: queue.clone(),
            shared: Arc::clone(&shared),
            handles: Vec::with_capacity(workers),
            exited,
        };
        for index in 0..workers {
            let worker = Worker {
                index,
                name: worker_name(&process, index),
                queue: queue.clone(),
                runner: Arc::clone(&runner),
                hooks: Arc::clone(&hooks),
                config: config.clone(),
                shared: Arc::clone(&shared),
            };
            let exited_tx = exited_tx.clone();
            let handle = std::thread::Builder::new()
                .name(format!("job-worker-{index}"))
                .spawn(move || {
                    // Reported even if the loop itself panics, so shutdown never waits for a
                    // thread that is gone.
                    let _exit = ExitSignal(exited_tx, index);
                    worker.run_loop();
                })
                .map_err(JobError::Spawn)?;
            pool.handles.push(handle);
            queue.add_workers(1);
        }
        if let Some(lease) = queue.store().lease() {
            let (queue, shared) = (queue.clone(), Arc::clone(&shared));
            std::thread::Builder::new()
                .name("job-leases".into())
                .spawn(move || keep_leases(&queue, &shared, lease))
                .map_err(JobError::Spawn)?;
        }
        tracing::info!(workers, "job workers started");
        Ok(pool)
    }

    /// Worker threads of this pool.
    pub fn workers(&self) -> usize {
        self.handles.len()
    }

    /// Stops taking jobs, stops running ones at their next checkpoint and puts them back in
    /// the queue, and waits up to `deadline` for the threads to end.
    pub fn shutdown(mut self, deadline: Duration) -> ShutdownReport {
        self.signal_stop();
        let until = Instant::now() + deadline;
        let mut ended = vec![false; self.handles.len()];
        while ended.iter().any(|e| !e) {
            let left = until.saturating_duration_since(Instant::now());
            match self.exited.recv_timeout(left) {
                Ok(index) => ended[index] = true,
                Err(_) => break,
            }
        }
        for (index, handle) in std::mem::take(&mut self.handles).into_iter().enumerate() {
            if ended[index] {
                // The thread has signalled its exit, so this join returns at once.
                let _ = handle.join();
            }
        }
        let mut requeued = std::mem::take(
            &mut *self
                .shared
                .requeued
                .lock()
                .unwrap_or_else(PoisonError::into_inner),
        );
        // A job whose worker did not reach a checkpoint in time is handed back here, in the
        // worker's name, so a shutdown never uses up one of its attempts (the next start, or
        // another replica, runs it again as a fresh attempt). The thread itself is left to the
        // process's exit; should it still write before then, the store's fencing refuses it
        // (the job is no longer held by that worker).
        let mut still_running = Vec::new();
        let current: Vec<(usize, String)> = self
            .shared
            .current()
            .iter()
            .map(|(index, id)| (*index, id.clone()))
            .collect();
        for (index, id) in current {
            match self
                .queue
                .store()
                .release(&id, &worker_name(&self.shared.process, index))
            {
                Ok(_) => requeued.push(id),
                // Handed back by its own worker meanwhile, or no longer ours: nothing to do.
                Err(JobError::LeaseLost { .. }) => {}
                Err(err) => {
                    tracing::warn!(job = %id, error = %err, "cannot hand back a job at the shutdown deadline; it will be recovered at the next start");
                    still_running.push(id);
                }
            }
        }
        if !requeued.is_empty() {
            tracing::info!(jobs = ?requeued, "jobs handed back to the queue at shutdown");
        }
        tracing::info!(requeued = requeued.len(), "job workers stopped");
        ShutdownReport {
            requeued,
            still_running,
        }
    }

    fn signal_stop(&self) {
        if !self.shared.stopping.swap(true, Ordering::SeqCst) {
            self.queue.remove_workers(self.handles.len());
        }
        self.queue.wake_workers();
    }
}

impl Drop for WorkerPool {
    /// Dropping a pool without [`Self::shutdown`] still stops its threads (without waiting).
    fn drop(&mut self) {
        self.signal_stop();
    }
}

fn worker_name(process: &str, index: usize) -> String {
    format!("{process}/worker-{index}")
}

/// For a shared store, three times per lease: renews the leases of the jobs this pool runs —
/// whether or not their runners reach a checkpoint, since one FE factorisation may outlast a
/// lease — and re-queues the jobs of replicas that stopped renewing theirs. A cancel the
/// renewal reports reaches the runner's next checkpoint through its in-process flag.
fn keep_leases(queue: &JobQueue, shared: &PoolShared, lease: Duration) {
    let period = (lease / 3).max(Duration::from_millis(100));
    let mut next = Instant::now();
    let mut takeback = Takeback::new(lease);
    while !shared.stopping.load(Ordering::SeqCst) {
        if Instant::now() < next {
            std::thread::sleep(Duration::from_millis(50).min(period));
            continue;
        }
        next = Instant::now() + period;
        let current: Vec<(usize, String)> = shared
            .current()
            .iter()
            .map(|(index, id)| (*index, id.clone()))
            .collect();
        for (index, id) in current {
            match queue
                .store()
                .heartbeat(&id, &worker_name(&shared.process, index))
            {
                Ok(true) => queue.flag_cancel(&id),
                Ok(false) => {}
                // The worker's own next checkpoint finds out and abandons the run.
                Err(JobError::LeaseLost { .. }) => {}
                Err(err) => tracing::warn!(job = %id, error = %err, "cannot renew a job's lease"),
            }
        }
        let looked = if takeback.allowed(Instant::now()) {
            queue.recover_expired().map(drop)
        } else {
            // Still reading the store, so that an outage within the grace restarts it.
            queue.store().queue_depth().map(drop)
        };
        if let Err(err) = &looked {
            tracing::warn!(error = %err, "cannot look for jobs whose lease expired");
        }
        takeback.saw(&looked, Instant::now());
    }
}

/// When this replica may take back expired leases. After it could not reach the store, it
/// waits one full lease: while the database was away nobody could renew, so every lease may
/// have run out, and a replica that is alive needs up to a renewal period (a third of a
/// lease) to renew its jobs' leases once the database is back. Taking them back sooner would
/// run a live job a second time; waiting delays only the takeover of a dead replica's jobs.
#[derive(Debug, Clone, Copy)]
struct Takeback {
    lease: Duration,
    /// The last time the store could not be reached.
    unreachable_at: Option<Instant>,
}

impl Takeback {
    fn new(lease: Duration) -> Self {
        Self {
            lease,
            unreachable_at: None,
        }
    }

    fn allowed(&self, now: Instant) -> bool {
        self.unreachable_at
            .is_none_or(|at| now.saturating_duration_since(at) >= self.lease)
    }

    fn saw(&mut self, looked: &Result<(), JobError>, now: Instant) {
        if let Err(JobError::StoreUnavailable { .. }) = looked {
            self.unreachable_at = Some(now);
        }
    }
}

struct ExitSignal(mpsc::Sender<usize>, usize);

impl Drop for ExitSignal {
    fn drop(&mut self) {
        let _ = self.0.send(self.1);
    }
}

/// How long a worker keeps trying to record a finished run while the store is unreachable.
const OUTCOME_PATIENCE: Duration = Duration::from_secs(300);

/// One worker thread's state.
struct Worker {
    index: usize,
    name: String,
    queue: JobQueue,
    runner: Arc<dyn JobRunner>,
    hooks: Arc<dyn JobHooks>,
    config: PoolConfig,
    shared: Arc<PoolShared>,
}

impl Worker {
    fn run_loop(&self) {
        while !self.shared.stopping.load(Ordering::SeqCst) {
            // Read before claiming: a submit after this read changes it, so the wait below
            // returns at once instead of missing that job.
            let seen = self.queue.work_generation();
            match self.queue.store().claim_next(&self.name) {
                Ok(Some(job)) => self.admit(job),
                Ok(None) => self.queue.wait_for_work(seen, self.config.idle_poll),
                Err(err) => {
                    tracing::error!(worker = %self.name, error = %err, "cannot claim a job");
                    self.queue.wait_for_work(seen, self.config.idle_poll);
                }
            }
        }
    }

    /// Runs a claimed job if its memory estimate fits the budget; otherwise hands it back to
    /// the queue and waits for memory to be released (the oldest queued job is claimed first,
    /// so the same job is tried again, and small jobs do not overtake it indefinitely).
    fn admit(&self, job: JobRecord) {
        let budget = self.config.memory_budget.as_ref();
        let Some((budget, bytes)) = budget.zip(self.runner.memory_estimate(&job)) else {
            return self.run_job(job);
        };
        match budget.try_acquire(bytes) {
            Ok(Admission::Granted(grant)) => {
                self.run_job(job);
                // Only now, after the outcome is stored: a job admitted by this release starts
                // after this one's `finished_at`.
                drop(grant);
            }
            Ok(Admission::NoRoom { seen }) => {
                let (id, worker) = (job.id.as_str(), self.name.as_str());
                tracing::debug!(job = %id, bytes, "no memory for the job yet; handed back");
                match self.while_unreachable(|| self.queue.store().release(id, worker)) {
                    // A cancel asked meanwhile ends the job at the hand-back.
                    Ok(after) if after.state.is_terminal() => self.queue.notify_finished(),
                    Ok(_) => {}
                    // Left running in the store: its lease (or the next start) recovers it.
                    Err(err) => tracing::error!(job = %id, error = %err, "cannot hand a job back"),
                }
                budget.wait_for_release(seen, self.config.idle_poll, || {
                    self.shared.stopping.load(Ordering::SeqCst)
                });
            }
            Err(too_big) => {
                let message = too_big.to_string();
                let (id, worker) = (job.id.as_str(), self.name.as_str());
                match self.while_unreachable(|| {
                    self.queue
                        .store()
                        .finish(id, worker, Outcome::Failed(&message))
                }) {
                    Ok(_) => self.queue.notify_finished(),
                    Err(err) => tracing::error!(job = %id, error = %err, "cannot fail a job"),
                }
            }
        }
    }

    fn run_job(&self, job: JobRecord) {
        let started = Instant::now();
        let span = tracing::info_span!("job", id = %job.id, kind = %job.kind);
        let _entered = span.enter();
        tracing::info!(attempt = job.attempts, "job started");
        self.shared.current().insert(self.index, job.id.clone());
        let cancel = self.queue.register_running(&job.id);
        let ctx = JobContext::new(
            &job,
            &self.name,
            self.queue.clone(),
            cancel,
            Arc::clone(&self.shared.stopping),
            &self.config,
        );

        let ran = catch_unwind(AssertUnwindSafe(|| self.runner.run(&job, &ctx)));
        let interrupted = ctx.interruption();
        let stages = ctx.stage_times();
        let decision = match ran {
            Ok(Ok(output)) => {
                // A cancel that arrived after the last checkpoint still wins: the client was
                // told the job would end cancelled, and a sweep must not register a dataset.
                if ctx.cancel_seen() {
                    Decision::Stop(Interrupted::Cancelled)
                } else {
                    Decision::Succeed(output)
                }
            }
            // The context's own record beats what the runner returned: a runner that turned a
            // checkpoint's error into a plain failure still gets the right outcome.
            Ok(Err(failure)) => match (interrupted, failure) {
                (Some(stop), _) | (None, JobFailure::Interrupted(stop)) => Decision::Stop(stop),
                (None, JobFailure::Failed(message)) => Decision::Fail(message),
            },
            Err(panic) => {
                let message = format!("the job runner panicked: {}", panic_message(&*panic));
                tracing::error!(error = %message, "job runner panicked");
                Decision::Fail(message)
            }
        };

        let recorded = self.record(&job, decision, &ctx);
        self.queue.unregister_running(&job.id);
        self.shared.current().remove(&self.index);
        if let Some(after) = recorded {
            let summary = RunSummary {
                elapsed: started.elapsed(),
                stages,
                interrupted,
            };
            self.guarded("on_run_end", || self.hooks.on_run_end(&after, &summary));
            if after.state.is_terminal() {
                self.queue.notify_finished();
            }
        }
    }

    /// Stores the outcome; `None` if the store refused (the job then stays running there and
    /// start-up recovery takes it).
    fn record(&self, job: &JobRecord, decision: Decision, ctx: &JobContext) -> Option<JobRecord> {
        let store = self.queue.store();
        let (id, worker) = (job.id.as_str(), self.name.as_str());
        if let Decision::Stop(Interrupted::LeaseLost) = decision {
            tracing::warn!(worker, "job lost to another worker; its run is abandoned");
            return None;
        }
        if let Decision::Succeed(output) = &decision {
            // Before the store says "succeeded": a client polling the store must never see
            // a job done whose side effects (a sweep's dataset) are not in place yet.
            self.guarded("on_success", || self.hooks.on_success(job, output));
        }
        let time_limit_message = |limit: &Duration| {
            let stage = ctx.stage().unwrap_or_else(|| "none".to_string());
            format!(
                "time limit of {} exceeded (stage: {stage})",
                humantime::format_duration(*limit)
            )
        };
        let stored = self.while_unreachable(|| match &decision {
            Decision::Succeed(output) => store.finish(id, worker, Outcome::Succeeded(output)),
            Decision::Fail(message) => store.finish(id, worker, Outcome::Failed(message)),
            Decision::Stop(Interrupted::Cancelled) => store.finish(id, worker, Outcome::Cancelled),
            Decision::Stop(Interrupted::TimedOut { limit }) => {
                store.finish(id, worker, Outcome::Failed(&time_limit_message(limit)))
            }
            Decision::Stop(Interrupted::ShuttingDown) => store.release(id, worker),
            Decision::Stop(Interrupted::LeaseLost) => unreachable!("returned above"),
        });
        match stored {
            Ok(after) => {
                tracing::info!(state = %after.state, "job run ended");
                if matches!(decision, Decision::Stop(Interrupted::ShuttingDown))
                    && after.state == JobState::Queued
                {
                    self.shared
                        .requeued
                        .lock()
                        .unwrap_or_else(PoisonError::into_inner)
                        .push(after.id.clone());
                }
                Some(after)
            }
            Err(err) => {
                tracing::error!(error = %err, "cannot record the job's outcome");
                None
            }
        }
    }

    /// Runs `write` again while the store is unreachable (a database restarting): a finished
    /// run's outcome is worth waiting for, since dropping it would run the job again. Gives up
    /// when the pool stops, or after [`OUTCOME_PATIENCE`] — then the lease expires and another
    /// worker runs the job again.
    fn while_unreachable(
        &self,
        mut write: impl FnMut() -> Result<JobRecord, JobError>,
    ) -> Result<JobRecord, JobError> {
        let give_up = Instant::now() + OUTCOME_PATIENCE;
        let mut pause = Duration::from_millis(100);
        loop {
            match write() {
                Err(JobError::StoreUnavailable { .. })
                    if Instant::now() < give_up && !self.shared.stopping.load(Ordering::SeqCst) =>
                {
                    tracing::warn!("job store unreachable; retrying to record the outcome");
                    std::thread::sleep(pause);
                    pause = (pause * 2).min(Duration::from_secs(2));
                }
                other => return other,
            }
        }
    }

    fn guarded(&self, hook: &str, call: impl FnOnce()) {
        if let Err(panic) = catch_unwind(AssertUnwindSafe(call)) {
            tracing::error!(hook, panic = %panic_message(&*panic), "job hook panicked");
        }
    }
}

enum Decision {
    Succeed(JobOutput),
    Fail(String),
    Stop(Interrupted),
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(text) = payload.downcast_ref::<&str>() {
        (*text).to_string()
    } else if let Some(text) = payload.downcast_ref::<String>() {
        text.clone()
    } else {
        "(a non-text panic payload)".to_string()
    }
}

/// What a runner sees of its job's surroundings: progress reporting and the checkpoint. `Sync`,
/// so a runner may report from several threads of its own.
pub struct JobContext {
    job_id: String,
    worker: String,
    queue: JobQueue,
    cancel: Arc<AtomicBool>,
    stopping: Arc<AtomicBool>,
    started: Instant,
    time_limit: Option<Duration>,
    progress_interval: Duration,
    heartbeat_interval: Duration,
    state: Mutex<ContextState>,
}

struct ContextState {
    stage: Option<String>,
    stage_started: Instant,
    stages: Vec<(String, Duration)>,
    /// Last fraction written to the store, and when.
    written: Option<(f64, Instant)>,
    /// A fraction held back by throttling, written at the next chance.
    pending: Option<f64>,
    last_heartbeat: Option<Instant>,
    /// The first interruption reported; every later checkpoint reports it again.
    interrupted: Option<Interrupted>,
}

impl std::fmt::Debug for JobContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JobContext")
            .field("job_id", &self.job_id)
            .field("elapsed", &self.started.elapsed())
            .finish_non_exhaustive()
    }
}

impl JobContext {
    fn new(
        job: &JobRecord,
        worker: &str,
        queue: JobQueue,
        cancel: Arc<AtomicBool>,
        stopping: Arc<AtomicBool>,
        config: &PoolConfig,
    ) -> Self {
        let now = Instant::now();
        Self {
            job_id: job.id.clone(),
            worker: worker.to_string(),
            queue,
            cancel,
            stopping,
            started: now,
            time_limit: config.time_limit,
            progress_interval: config.progress_interval,
            heartbeat_interval: config.heartbeat_interval,
            state: Mutex::new(ContextState {
                stage: None,
                stage_started: now,
                stages: Vec::new(),
                written: None,
                pending: None,
                // None: the first checkpoint asks the store, which catches a cancel that came
                // between the claim and the registration of the in-process flag.
                last_heartbeat: None,
                interrupted: None,
            }),
        }
    }

    pub fn job_id(&self) -> &str {
        &self.job_id
    }

    /// Time since the worker claimed the job.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }

    /// Time left before the limit, if there is one.
    pub fn time_left(&self) -> Option<Duration> {
        self.time_limit
            .map(|limit| limit.saturating_sub(self.started.elapsed()))
    }

    /// Reports the stage and the fraction of the whole job done (0–1). A new stage is stored
    /// at once; within a stage, at most one write per progress interval (the latest value wins
    /// and is written at a later call or checkpoint). Never fails: a store error is logged,
    /// because losing a progress update must not fail an FE solve.
    pub fn progress(&self, stage: &str, fraction: f64) {
        let fraction = if fraction.is_finite() {
            fraction.clamp(0.0, 1.0)
        } else {
            return;
        };
        let now = Instant::now();
        let mut state = self.lock();
        if state.stage.as_deref() != Some(stage) {
            if let Some(previous) = state.stage.take() {
                let spent = now - state.stage_started;
                state.stages.push((previous, spent));
            }
            state.stage = Some(stage.to_string());
            state.stage_started = now;
            self.write(&mut state, fraction, now);
        } else if self.due(&state, now) {
            if state.written.map(|(f, _)| f) != Some(fraction) {
                self.write(&mut state, fraction, now);
            }
        } else {
            state.pending = Some(fraction);
        }
    }

    /// Returns `Err` when the run must stop: cancelled, over its time limit, or the pool is
    /// shutting down. Cheap (an atomic load; the store is asked at most once per heartbeat
    /// interval), so call it often. Once it has failed it keeps failing with the same reason.
    pub fn checkpoint(&self) -> Result<(), Interrupted> {
        let now = Instant::now();
        let mut state = self.lock();
        if let Some(stop) = state.interrupted {
            return Err(stop);
        }
        if let Some(fraction) = state.pending {
            if self.due(&state, now) {
                self.write(&mut state, fraction, now);
            }
        }
        let stop = self.stop_reason(&mut state, now);
        state.interrupted = stop;
        stop.map_or(Ok(()), Err)
    }

    /// [`Self::progress`] then [`Self::checkpoint`]: the usual call between FE stages.
    pub fn step(&self, stage: &str, fraction: f64) -> Result<(), Interrupted> {
        self.progress(stage, fraction);
        self.checkpoint()
    }

    fn stop_reason(&self, state: &mut ContextState, now: Instant) -> Option<Interrupted> {
        if self.cancel.load(Ordering::SeqCst) {
            return Some(Interrupted::Cancelled);
        }
        let heartbeat_due = state
            .last_heartbeat
            .is_none_or(|t| now - t >= self.heartbeat_interval);
        if heartbeat_due {
            state.last_heartbeat = Some(now);
            match self.queue.store().heartbeat(&self.job_id, &self.worker) {
                Ok(true) => {
                    self.cancel.store(true, Ordering::SeqCst);
                    return Some(Interrupted::Cancelled);
                }
                Ok(false) => {}
                Err(JobError::LeaseLost { state, .. }) => {
                    tracing::warn!(%state, "job is no longer held here; stopping it");
                    return Some(Interrupted::LeaseLost);
                }
                Err(err) => tracing::warn!(error = %err, "job heartbeat failed"),
            }
        }
        if let Some(limit) = self.time_limit {
            if now - self.started >= limit {
                return Some(Interrupted::TimedOut { limit });
            }
        }
        if self.stopping.load(Ordering::SeqCst) {
            return Some(Interrupted::ShuttingDown);
        }
        None
    }

    fn due(&self, state: &ContextState, now: Instant) -> bool {
        state
            .written
            .is_none_or(|(_, at)| now - at >= self.progress_interval)
    }

    fn write(&self, state: &mut ContextState, fraction: f64, now: Instant) {
        let Some(stage) = state.stage.as_deref() else {
            return;
        };
        match self
            .queue
            .store()
            .update_progress(&self.job_id, &self.worker, stage, fraction)
        {
            Ok(()) => {
                state.written = Some((fraction, now));
                state.pending = None;
            }
            Err(err) => tracing::warn!(error = %err, "cannot store job progress"),
        }
    }

    fn interruption(&self) -> Option<Interrupted> {
        self.lock().interrupted
    }

    /// A cancel seen in-process, or one the store holds (asked now, whatever the interval).
    fn cancel_seen(&self) -> bool {
        self.cancel.load(Ordering::SeqCst)
            || matches!(
                self.queue.store().heartbeat(&self.job_id, &self.worker),
                Ok(true)
            )
    }

    fn stage(&self) -> Option<String> {
        self.lock().stage.clone()
    }

    fn stage_times(&self) -> Vec<(String, Duration)> {
        let state = self.lock();
        let mut stages = state.stages.clone();
        if let Some(current) = &state.stage {
            stages.push((current.clone(), state.stage_started.elapsed()));
        }
        stages
    }

    fn lock(&self) -> MutexGuard<'_, ContextState> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unreachable() -> Result<(), JobError> {
        Err(JobError::StoreUnavailable {
            retry_after_secs: 5,
            source: "connection refused".into(),
        })
    }

    #[test]
    fn expired_leases_are_taken_back_one_full_lease_after_the_store_was_last_unreachable() {
        let lease = Duration::from_secs(30);
        let start = Instant::now();
        let mut takeback = Takeback::new(lease);
        assert!(
            takeback.allowed(start),
            "a replica that never lost the store"
        );
        takeback.saw(&unreachable(), start);
        // A later failure restarts the wait; answers and other errors do not.
        let last = start + Duration::from_secs(12);
        takeback.saw(&unreachable(), last);
        takeback.saw(&Ok(()), last + Duration::from_secs(1));
        let other = Err(JobError::NotFound { id: "x".into() });
        takeback.saw(&other, last + Duration::from_secs(2));
        assert!(!takeback.allowed(last + lease - Duration::from_millis(1)));
        assert!(takeback.allowed(last + lease));
    }
}
