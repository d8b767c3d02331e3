//! The pool's memory budget (`PoolConfig::memory_budget`) on both stores: two jobs whose
//! estimates do not fit together run one after the other, as the store's own `started_at` and
//! `finished_at` show; two that fit run at once; one above the whole budget fails unrun. The
//! runner's estimate is the job's `angle` field, in bytes, so each test picks its sizes.

use std::sync::Arc;
use std::time::SystemTime;

use serde_json::json;

use elbow_effort::jobs::{
    parse_timestamp, JobContext, JobFailure, JobOutput, JobRecord, JobRunner, JobState,
    MemoryBudget, NoHooks, PoolConfig, QueueConfig, WorkerPool,
};

use crate::support::{open_queue, place, pool_config, solve, Backend, Gate, PATIENCE};

/// Announces each job at the gate and waits there for the test's go; estimates a job at its
/// `angle` bytes.
struct SizedRunner {
    gate: Arc<Gate>,
}

impl JobRunner for SizedRunner {
    fn run(&self, job: &JobRecord, _ctx: &JobContext) -> Result<JobOutput, JobFailure> {
        self.gate.arrive(job.id.clone());
        self.gate.wait_for_go();
        Ok(JobOutput::new(json!({ "ok": true })))
    }

    fn memory_estimate(&self, job: &JobRecord) -> Option<u64> {
        job.request["angle"].as_u64()
    }
}

fn start_with_budget(
    backend: &Backend,
    budget_bytes: u64,
) -> (
    crate::support::Place,
    elbow_effort::jobs::JobQueue,
    Arc<Gate>,
    WorkerPool,
) {
    let dir = place(backend);
    let queue = open_queue(&dir, QueueConfig::default());
    let gate = Gate::new();
    let pool = WorkerPool::start(
        &queue,
        Arc::new(SizedRunner {
            gate: Arc::clone(&gate),
        }),
        Arc::new(NoHooks),
        PoolConfig {
            memory_budget: Some(MemoryBudget::new(budget_bytes)),
            ..pool_config(2)
        },
    )
    .expect("the pool starts");
    (dir, queue, gate, pool)
}

fn at(timestamp: Option<&str>) -> SystemTime {
    parse_timestamp(timestamp.expect("a timestamp")).expect("a timestamp the store wrote")
}

/// Budget 10, two jobs of 6: two workers, yet the second starts only after the first is stored
/// finished (its `started_at` ≥ the first's `finished_at`; equal allowed, the stores keep
/// milliseconds or finer), and the hand-backs while it waited count no attempt.
fn two_jobs_that_do_not_fit_together_run_one_after_the_other(backend: Backend) {
    let (_dir, queue, gate, pool) = start_with_budget(&backend, 10);
    let a = queue.submit(solve(6)).unwrap().job.id;
    let b = queue.submit(solve(6)).unwrap().job.id;

    let first = gate.arrival();
    gate.go();
    let second = gate.arrival();
    gate.go();
    assert_ne!(first, second);
    let first = queue.wait(&first, PATIENCE).unwrap();
    let second = queue.wait(&second, PATIENCE).unwrap();

    for job in [&first, &second] {
        assert_eq!(job.state, JobState::Succeeded, "{job:?}");
        assert_eq!(job.attempts, 1, "hand-backs must not count: {job:?}");
    }
    assert!(
        at(second.started_at.as_deref()) >= at(first.finished_at.as_deref()),
        "the runs overlapped: first {:?}–{:?}, second {:?}–{:?}",
        first.started_at,
        first.finished_at,
        second.started_at,
        second.finished_at
    );
    assert!([&a, &b].contains(&&first.id) && [&a, &b].contains(&&second.id));
    pool.shutdown(PATIENCE);
}

/// The control: budget 12 holds both jobs of 6, so both runners are at the gate before either
/// is let go (with two workers), which the previous test's budget prevents.
fn two_jobs_that_fit_together_run_at_once(backend: Backend) {
    let (_dir, queue, gate, pool) = start_with_budget(&backend, 12);
    let a = queue.submit(solve(6)).unwrap().job.id;
    let b = queue.submit(solve(6)).unwrap().job.id;

    let mut arrived = [gate.arrival(), gate.arrival()];
    arrived.sort();
    let mut submitted = [a.clone(), b.clone()];
    submitted.sort();
    assert_eq!(arrived, submitted);
    for id in [&a, &b] {
        assert_eq!(queue.get(id).unwrap().state, JobState::Running);
    }
    gate.go();
    gate.go();
    for id in [&a, &b] {
        assert_eq!(queue.wait(id, PATIENCE).unwrap().state, JobState::Succeeded);
    }
    pool.shutdown(PATIENCE);
}

/// A job above the whole budget could never start: it fails, naming the setting, and its runner
/// is never called (the gate would hear of it); a job that fits still runs afterwards.
fn a_job_above_the_whole_budget_fails_without_running(backend: Backend) {
    let (_dir, queue, gate, pool) = start_with_budget(&backend, 10);
    let too_big = queue.submit(solve(11)).unwrap().job.id;
    let failed = queue.wait(&too_big, PATIENCE).unwrap();
    assert_eq!(failed.state, JobState::Failed);
    let error = failed.error.unwrap_or_default();
    assert!(error.contains("--job-memory-budget"), "{error}");

    let fits = queue.submit(solve(10)).unwrap().job.id;
    assert_eq!(gate.arrival(), fits);
    gate.go();
    assert_eq!(
        queue.wait(&fits, PATIENCE).unwrap().state,
        JobState::Succeeded
    );
    pool.shutdown(PATIENCE);
}

crate::on_both_stores!(
    two_jobs_that_do_not_fit_together_run_one_after_the_other,
    two_jobs_that_fit_together_run_at_once,
    a_job_above_the_whole_budget_fails_without_running,
);
