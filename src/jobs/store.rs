//! [`JobStore`]: the persistence contract of the queue, and the small types its methods trade.
//!
//! Every state change is one atomic operation here (submit with its capacity and idempotency
//! check, claim, cancel, finish, release, recovery), so the queue and the workers above need no
//! locks of their own to stay correct, and a shared store (PostgreSQL, `docs/SCALING.md`) can
//! replace [`SqliteJobStore`](super::SqliteJobStore) for several replicas. Policy — Retry-After
//! estimates, waking workers, time limits — lives in [`JobQueue`](super::JobQueue) and the
//! [`WorkerPool`](super::WorkerPool), not here. Depends on: `super::record` and `super::error`
//! only.

use std::time::Duration;

use super::error::JobError;
use super::record::{
    JobOutput, JobPage, JobRecord, JobResult, ListQuery, NewJob, QueueStats, Recovery,
};

/// What [`JobStore::submit`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Submission {
    /// A new queued job.
    Created(JobRecord),
    /// The job an earlier submit with the same idempotency key and the same request created.
    Existing(JobRecord),
    /// Refused: `queued` jobs already wait, which is at least the capacity. Nothing was written.
    QueueFull { queued: u64 },
}

/// A change another process made to a shared store, as its listener reports it
/// ([`JobStore::subscribe`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StoreEvent {
    /// A job was queued (submitted, released, or re-queued after its lease expired).
    Queued,
    /// The job reached a final state.
    Finished(String),
    /// A cancel was requested for the running job.
    CancelRequested(String),
    /// The listener (re)connected: changes may have been missed, so re-read what matters.
    Resync,
}

/// How a run ended, as [`JobStore::finish`] records it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome<'a> {
    /// Store the result and artifacts; progress becomes 1.
    Succeeded(&'a JobOutput),
    /// Store the error message.
    Failed(&'a str),
    /// Stopped at a checkpoint after a cancel request.
    Cancelled,
}

/// Persistent, shareable job storage. Implementations are `Send + Sync` and do their own
/// locking or connection pooling; every method is one transaction.
///
/// Ids are the UUID strings of [`JobRecord::id`]. Methods naming an unknown id answer
/// [`JobError::NotFound`].
///
/// The methods a worker calls on a running job take the `worker` name it claimed the job with
/// and act only while that worker still holds it: [`JobError::LeaseLost`] otherwise. With one
/// process that never happens; with a shared store it fences off a worker whose lease expired
/// and whose job another replica has taken since (`docs/SCALING.md`).
pub trait JobStore: Send + Sync {
    /// Enqueues `job` unless `capacity` jobs are already queued. With an idempotency key: the
    /// same key with the same kind and request (compared by a hash of their canonical JSON)
    /// answers [`Submission::Existing`] — even when the queue is full — and the same key with
    /// anything else is [`JobError::IdempotencyConflict`].
    fn submit(&self, job: &NewJob, capacity: usize) -> Result<Submission, JobError>;

    fn get(&self, id: &str) -> Result<JobRecord, JobError>;

    /// Jobs newest first, filtered and paginated by `query`.
    fn list(&self, query: &ListQuery) -> Result<JobPage, JobError>;

    /// Atomically moves the oldest queued job to running, owned by `worker`, counts the attempt
    /// and returns it; `None` when nothing is queued. Two claimers never get the same job.
    fn claim_next(&self, worker: &str) -> Result<Option<JobRecord>, JobError>;

    /// Records a running job's stage and fraction done (0–1; clamped). Also a heartbeat.
    fn update_progress(
        &self,
        id: &str,
        worker: &str,
        stage: &str,
        fraction: f64,
    ) -> Result<(), JobError>;

    /// Tells the store the running job's worker is alive (a lease renewal for shared stores)
    /// and answers whether a cancel has been requested meanwhile.
    fn heartbeat(&self, id: &str, worker: &str) -> Result<bool, JobError>;

    /// Cancels a job: a queued one becomes cancelled at once and never runs; a running one gets
    /// its `cancel_requested` flag and stays running until its worker reaches a checkpoint; a
    /// finished one is left as it is. Returns the job afterwards.
    fn request_cancel(&self, id: &str) -> Result<JobRecord, JobError>;

    /// Ends a running job.
    fn finish(&self, id: &str, worker: &str, outcome: Outcome<'_>) -> Result<JobRecord, JobError>;

    /// Hands a running job back to the queue without counting the attempt (graceful
    /// shutdown). A job whose cancel was requested is cancelled instead.
    fn release(&self, id: &str, worker: &str) -> Result<JobRecord, JobError>;

    /// Start-up recovery of jobs whose worker is gone: back to queued, or failed once they were
    /// started `max_attempts` times (a job that kills its process must not loop forever), or
    /// cancelled when their cancel was requested. For SQLite that is every running job (one
    /// process owns the file); a shared store takes those whose lease expired.
    fn requeue_running(&self, max_attempts: u32) -> Result<Recovery, JobError>;

    /// A succeeded job's result and the list of its artifacts.
    fn result(&self, id: &str) -> Result<JobResult, JobError>;

    /// One artifact's bytes.
    fn artifact(&self, id: &str, name: &str) -> Result<Vec<u8>, JobError>;

    /// Counts by state and recent run times.
    fn stats(&self) -> Result<QueueStats, JobError>;

    /// How long a claim lasts without a heartbeat, for stores shared by several processes;
    /// `None` for a store one process owns. With a lease, [`Self::requeue_running`] takes only
    /// expired claims, so the pool may call it periodically and renews its jobs' leases.
    fn lease(&self) -> Option<Duration> {
        None
    }

    /// Starts delivering changes made by other processes to `sink` (on a thread of the
    /// store's), until the store is dropped. `false`: this store has no such feed, and the
    /// queue relies on its own wake-ups and slow polls.
    fn subscribe(&self, sink: Box<dyn Fn(StoreEvent) + Send + Sync>) -> Result<bool, JobError> {
        let _ = sink;
        Ok(false)
    }

    /// Jobs waiting to be claimed.
    fn queue_depth(&self) -> Result<u64, JobError> {
        Ok(self.stats()?.queued)
    }
}
