//! The worker pool with runners defined here: progress, cancellation, time limits, panics,
//! wake-ups, hooks and progress throttling. Runners and tests take turns through a [`Gate`], so
//! every assertion sees a known state.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::json;

use elbow_effort::jobs::{
    JobError, JobFailure, JobHooks, JobOutput, JobPage, JobQueue, JobRecord, JobResult, JobState,
    JobStore, ListQuery, NewJob, NoHooks, Outcome, PoolConfig, QueueConfig, QueueStats, Recovery,
    RunSummary, SqliteJobStore, Submission, WorkerPool,
};

use crate::support::{
    open_queue, place, pool_config, runner, solve, temp_dir, Backend, Gate, PATIENCE,
};

fn start(
    queue: &JobQueue,
    run: Arc<dyn elbow_effort::jobs::JobRunner>,
    config: PoolConfig,
) -> WorkerPool {
    WorkerPool::start(queue, run, Arc::new(NoHooks), config).expect("the pool starts")
}

fn progress_and_stage_are_persisted(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let gate = Gate::new();
    let g = Arc::clone(&gate);
    let pool = start(
        &queue,
        runner(move |_, ctx| {
            ctx.progress("meshing", 0.25);
            g.arrive("meshing");
            g.wait_for_go();
            ctx.progress("solving", 0.75);
            g.arrive("solving");
            g.wait_for_go();
            Ok(JobOutput::new(json!({"ok": true})))
        }),
        pool_config(1),
    );
    let id = queue.submit(solve(94)).unwrap().job.id;

    assert_eq!(gate.arrival(), "meshing");
    let job = queue.get(&id).unwrap();
    assert_eq!(job.state, JobState::Running);
    assert_eq!(job.stage.as_deref(), Some("meshing"));
    assert_eq!(job.progress, 0.25);
    assert!(job.started_at.is_some());
    gate.go();

    assert_eq!(gate.arrival(), "solving");
    let job = queue.get(&id).unwrap();
    assert_eq!(job.stage.as_deref(), Some("solving"));
    assert_eq!(job.progress, 0.75);
    gate.go();

    let done = queue.wait(&id, PATIENCE).unwrap();
    assert_eq!(done.state, JobState::Succeeded);
    assert_eq!(done.progress, 1.0);
    assert!(done.finished_at.is_some());
    assert!(done.run_duration().is_some());
    pool.shutdown(PATIENCE);
}

fn a_queued_job_cancelled_never_runs(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let gate = Gate::new();
    let ran = Arc::new(Mutex::new(Vec::new()));
    let (g, r) = (Arc::clone(&gate), Arc::clone(&ran));
    let pool = start(
        &queue,
        runner(move |job, _| {
            r.lock().unwrap().push(job.id.clone());
            g.arrive(job.id.clone());
            g.wait_for_go();
            Ok(JobOutput::default())
        }),
        pool_config(1),
    );
    let blocker = queue.submit(solve(1)).unwrap().job.id;
    assert_eq!(gate.arrival(), blocker, "the only worker is busy");
    let victim = queue.submit(solve(2)).unwrap().job.id;

    let cancelled = queue.cancel(&victim).unwrap();

    assert_eq!(cancelled.state, JobState::Cancelled);
    assert!(cancelled.started_at.is_none());
    assert!(cancelled.finished_at.is_some());
    gate.go();
    assert_eq!(
        queue.wait(&blocker, PATIENCE).unwrap().state,
        JobState::Succeeded
    );
    pool.shutdown(PATIENCE);
    assert_eq!(*ran.lock().unwrap(), [blocker]);
    let victim = queue.get(&victim).unwrap();
    assert_eq!(victim.state, JobState::Cancelled);
    assert_eq!(victim.attempts, 0);
}

fn a_running_job_cancelled_stops_at_its_next_checkpoint(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let gate = Gate::new();
    let g = Arc::clone(&gate);
    let pool = start(
        &queue,
        runner(move |job, ctx| {
            ctx.step("solving", 0.5)?;
            g.arrive(job.id.clone());
            g.wait_for_go();
            let checked = ctx.checkpoint();
            g.arrive(format!("{checked:?}"));
            checked?;
            g.arrive("went on after the checkpoint");
            Ok(JobOutput::default())
        }),
        pool_config(1),
    );
    let id = queue.submit(solve(94)).unwrap().job.id;
    assert_eq!(gate.arrival(), id);

    let flagged = queue.cancel(&id).unwrap();

    assert_eq!(
        flagged.state,
        JobState::Running,
        "it stops only at a checkpoint"
    );
    assert!(flagged.cancel_requested);
    gate.go();
    assert_eq!(gate.arrival(), "Err(Cancelled)");
    let done = queue.wait(&id, PATIENCE).unwrap();
    assert_eq!(done.state, JobState::Cancelled);
    assert_eq!(done.error, None);
    assert!(matches!(
        queue.result(&id),
        Err(JobError::InvalidState {
            state: JobState::Cancelled,
            ..
        })
    ));
    pool.shutdown(PATIENCE);
}

fn a_cancel_after_the_last_checkpoint_still_cancels(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let gate = Gate::new();
    let hooks = Arc::new(Recorder::default());
    let g = Arc::clone(&gate);
    let pool = WorkerPool::start(
        &queue,
        runner(move |job, ctx| {
            ctx.step("fitting", 0.9)?;
            g.arrive(job.id.clone());
            g.wait_for_go();
            Ok(JobOutput::new(json!({"dataset": "would-be"})))
        }),
        hooks.clone(),
        pool_config(1),
    )
    .unwrap();
    let id = queue.submit(solve(94)).unwrap().job.id;
    assert_eq!(gate.arrival(), id);

    queue.cancel(&id).unwrap();
    gate.go();

    assert_eq!(
        queue.wait(&id, PATIENCE).unwrap().state,
        JobState::Cancelled
    );
    pool.shutdown(PATIENCE);
    assert!(
        hooks.successes.lock().unwrap().is_empty(),
        "no dataset registered"
    );
}

fn a_job_over_its_time_limit_fails(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let config = PoolConfig {
        time_limit: Some(Duration::from_millis(50)),
        ..pool_config(1)
    };
    let pool = start(
        &queue,
        runner(|_, ctx| {
            // Simulated work that checks in often, as an FE loop would.
            let began = Instant::now();
            while began.elapsed() < PATIENCE {
                ctx.step("solving", 0.5)?;
                std::thread::sleep(Duration::from_millis(1));
            }
            Err(JobFailure::failed("the time limit never struck"))
        }),
        config,
    );
    let id = queue.submit(solve(94)).unwrap().job.id;

    let done = queue.wait(&id, PATIENCE).unwrap();

    assert_eq!(done.state, JobState::Failed);
    let error = done.error.unwrap();
    assert!(error.contains("time limit of 50ms exceeded"), "{error}");
    assert!(error.contains("solving"), "names the stage: {error}");
    pool.shutdown(PATIENCE);
}

fn a_runner_panic_fails_the_job_and_the_worker_survives(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let pool = start(
        &queue,
        runner(|job, _| {
            if job.request["angle"] == 13 {
                panic!("the mesher blew up at angle 13");
            }
            Ok(JobOutput::new(json!({"angle": job.request["angle"]})))
        }),
        pool_config(1),
    );
    let doomed = queue.submit(solve(13)).unwrap().job.id;
    let next = queue.submit(solve(94)).unwrap().job.id;

    let failed = queue.wait(&doomed, PATIENCE).unwrap();
    let after = queue.wait(&next, PATIENCE).unwrap();

    assert_eq!(failed.state, JobState::Failed);
    let error = failed.error.unwrap();
    assert!(error.contains("panicked"), "{error}");
    assert!(error.contains("the mesher blew up at angle 13"), "{error}");
    assert_eq!(
        after.state,
        JobState::Succeeded,
        "the only worker is still alive"
    );
    assert_eq!(queue.result(&next).unwrap().result, json!({"angle": 94}));
    pool.shutdown(PATIENCE);
}

fn a_runner_error_is_the_failed_jobs_error(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let pool = start(
        &queue,
        runner(|_, _| Err(JobFailure::failed("rod long_triceps is in compression"))),
        pool_config(1),
    );
    let id = queue.submit(solve(94)).unwrap().job.id;

    let done = queue.wait(&id, PATIENCE).unwrap();

    assert_eq!(done.state, JobState::Failed);
    assert_eq!(
        done.error.as_deref(),
        Some("rod long_triceps is in compression")
    );
    assert_eq!(done.attempts, 1);
    pool.shutdown(PATIENCE);
}

fn an_idle_worker_starts_a_submitted_job_without_polling(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    // pool_config's idle poll is an hour: only the submit's wake-up can start these jobs.
    let pool = start(
        &queue,
        runner(|_, _| Ok(JobOutput::default())),
        pool_config(1),
    );
    let first = queue.submit(solve(1)).unwrap().job.id;
    assert_eq!(
        queue.wait(&first, PATIENCE).unwrap().state,
        JobState::Succeeded
    );

    let began = Instant::now();
    let second = queue.submit(solve(2)).unwrap().job.id;
    let done = queue.wait(&second, PATIENCE).unwrap();

    assert_eq!(done.state, JobState::Succeeded);
    assert!(began.elapsed() < PATIENCE, "woken, not polled");
    pool.shutdown(PATIENCE);
}

/// Hooks that remember what they were told.
#[derive(Default)]
struct Recorder {
    successes: Mutex<Vec<(String, serde_json::Value)>>,
    runs: Mutex<Vec<(JobState, Vec<String>)>>,
}

impl JobHooks for Recorder {
    fn on_success(&self, job: &JobRecord, output: &JobOutput) {
        assert_eq!(
            job.state,
            JobState::Running,
            "told before the success is stored"
        );
        self.successes
            .lock()
            .unwrap()
            .push((job.id.clone(), output.result.clone()));
    }

    fn on_run_end(&self, job: &JobRecord, run: &RunSummary) {
        let stages = run.stages.iter().map(|(s, _)| s.clone()).collect();
        self.runs.lock().unwrap().push((job.state, stages));
    }
}

fn a_success_is_announced_to_the_hook_before_waiters_wake(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let hooks = Arc::new(Recorder::default());
    let pool = WorkerPool::start(
        &queue,
        runner(|_, ctx| {
            ctx.step("solving", 0.5)?;
            ctx.step("fitting", 0.9)?;
            Ok(JobOutput::new(json!({"dataset": "sweep-1"})))
        }),
        hooks.clone(),
        pool_config(1),
    )
    .unwrap();
    let id = queue
        .submit(NewJob::new(
            elbow_effort::jobs::JobKind::new("sweep"),
            json!({"angles": [44, 94]}),
        ))
        .unwrap()
        .job
        .id;

    let done = queue.wait(&id, PATIENCE).unwrap();

    assert_eq!(done.state, JobState::Succeeded);
    assert_eq!(
        *hooks.successes.lock().unwrap(),
        [(id, json!({"dataset": "sweep-1"}))]
    );
    pool.shutdown(PATIENCE);
    assert_eq!(
        *hooks.runs.lock().unwrap(),
        [(
            JobState::Succeeded,
            vec!["solving".to_string(), "fitting".to_string()]
        )]
    );
}

/// A hook that takes its time, as registering a sweep's dataset (parse, fit) does.
struct SlowHook {
    done: AtomicBool,
}

impl JobHooks for SlowHook {
    fn on_success(&self, _: &JobRecord, _: &JobOutput) {
        std::thread::sleep(Duration::from_millis(300));
        self.done.store(true, Ordering::SeqCst);
    }
}

/// The regression behind a flaky end-to-end test: a client polling `GET /jobs/{id}` saw
/// "succeeded" while the hook was still registering the sweep's dataset, and its next
/// `/effort?dataset=…` answered 404. Whoever reads the store must see the hook's work done.
/// Fails if the hook is called after the store records the success (the poll then sees
/// "succeeded" during the 300 ms sleep).
fn a_job_is_seen_succeeded_in_the_store_only_after_its_success_hook_ran(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let hooks = Arc::new(SlowHook {
        done: AtomicBool::new(false),
    });
    let pool = WorkerPool::start(
        &queue,
        runner(|_, _| Ok(JobOutput::default())),
        hooks.clone(),
        pool_config(1),
    )
    .unwrap();
    let id = queue.submit(solve(1)).unwrap().job.id;
    let store = queue.store();
    let began = Instant::now();
    loop {
        let seen = store.get(&id).unwrap();
        if seen.state == JobState::Succeeded {
            assert!(
                hooks.done.load(Ordering::SeqCst),
                "the store said succeeded before the hook finished"
            );
            break;
        }
        assert!(began.elapsed() < PATIENCE, "never finished: {seen:?}");
        std::thread::sleep(Duration::from_millis(2));
    }
    pool.shutdown(PATIENCE);
}

/// A store that counts progress writes and passes everything on to SQLite.
struct CountingStore {
    inner: SqliteJobStore,
    progress_writes: AtomicUsize,
}

impl JobStore for CountingStore {
    fn submit(&self, job: &NewJob, capacity: usize) -> Result<Submission, JobError> {
        self.inner.submit(job, capacity)
    }
    fn get(&self, id: &str) -> Result<JobRecord, JobError> {
        self.inner.get(id)
    }
    fn list(&self, query: &ListQuery) -> Result<JobPage, JobError> {
        self.inner.list(query)
    }
    fn claim_next(&self, worker: &str) -> Result<Option<JobRecord>, JobError> {
        self.inner.claim_next(worker)
    }
    fn update_progress(
        &self,
        id: &str,
        worker: &str,
        stage: &str,
        fraction: f64,
    ) -> Result<(), JobError> {
        self.progress_writes.fetch_add(1, Ordering::SeqCst);
        self.inner.update_progress(id, worker, stage, fraction)
    }
    fn heartbeat(&self, id: &str, worker: &str) -> Result<bool, JobError> {
        self.inner.heartbeat(id, worker)
    }
    fn request_cancel(&self, id: &str) -> Result<JobRecord, JobError> {
        self.inner.request_cancel(id)
    }
    fn finish(&self, id: &str, worker: &str, outcome: Outcome<'_>) -> Result<JobRecord, JobError> {
        self.inner.finish(id, worker, outcome)
    }
    fn release(&self, id: &str, worker: &str) -> Result<JobRecord, JobError> {
        self.inner.release(id, worker)
    }
    fn requeue_running(&self, max_attempts: u32) -> Result<Recovery, JobError> {
        self.inner.requeue_running(max_attempts)
    }
    fn result(&self, id: &str) -> Result<JobResult, JobError> {
        self.inner.result(id)
    }
    fn artifact(&self, id: &str, name: &str) -> Result<Vec<u8>, JobError> {
        self.inner.artifact(id, name)
    }
    fn stats(&self) -> Result<QueueStats, JobError> {
        self.inner.stats()
    }
}

#[test]
fn a_tight_progress_loop_is_throttled() {
    let dir = temp_dir();
    let store = Arc::new(CountingStore {
        inner: SqliteJobStore::open(dir.path()).unwrap(),
        progress_writes: AtomicUsize::new(0),
    });
    let queue = JobQueue::open(store.clone(), QueueConfig::default()).unwrap();
    let config = PoolConfig {
        progress_interval: Duration::from_secs(3600),
        ..pool_config(1)
    };
    let pool = start(
        &queue,
        runner(|_, ctx| {
            for i in 0..10_000 {
                ctx.progress("assembling", f64::from(i) / 10_000.0);
            }
            ctx.progress("solving", 0.9);
            Ok(JobOutput::default())
        }),
        config,
    );
    let id = queue.submit(solve(94)).unwrap().job.id;

    let done = queue.wait(&id, PATIENCE).unwrap();

    assert_eq!(done.state, JobState::Succeeded);
    assert_eq!(done.stage.as_deref(), Some("solving"));
    // One write when each stage began; the 9 999 updates in between waited for the interval.
    assert_eq!(store.progress_writes.load(Ordering::SeqCst), 2);
    pool.shutdown(PATIENCE);
}

fn an_interruption_is_reported_again_by_every_later_checkpoint(backend: Backend) {
    let dir = place(&backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let gate = Gate::new();
    let g = Arc::clone(&gate);
    let pool = start(
        &queue,
        runner(move |job, ctx| {
            g.arrive(job.id.clone());
            g.wait_for_go();
            let first = ctx.checkpoint();
            let second = ctx.checkpoint();
            g.arrive(format!("{first:?} {second:?}"));
            // A runner that swallows the interruption and fails otherwise still ends cancelled.
            Err(JobFailure::failed("gave up"))
        }),
        pool_config(1),
    );
    let id = queue.submit(solve(94)).unwrap().job.id;
    assert_eq!(gate.arrival(), id);

    queue.cancel(&id).unwrap();
    gate.go();

    assert_eq!(gate.arrival(), "Err(Cancelled) Err(Cancelled)");
    assert_eq!(
        queue.wait(&id, PATIENCE).unwrap().state,
        JobState::Cancelled
    );
    pool.shutdown(PATIENCE);
}

crate::on_both_stores!(
    progress_and_stage_are_persisted,
    a_queued_job_cancelled_never_runs,
    a_running_job_cancelled_stops_at_its_next_checkpoint,
    a_cancel_after_the_last_checkpoint_still_cancels,
    a_job_over_its_time_limit_fails,
    a_runner_panic_fails_the_job_and_the_worker_survives,
    a_runner_error_is_the_failed_jobs_error,
    an_idle_worker_starts_a_submitted_job_without_polling,
    a_success_is_announced_to_the_hook_before_waiters_wake,
    a_job_is_seen_succeeded_in_the_store_only_after_its_success_hook_ran,
    an_interruption_is_reported_again_by_every_later_checkpoint,
);
