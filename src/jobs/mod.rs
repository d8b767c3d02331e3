//! Background jobs: a persistent queue, its store, its workers, cancellation, limits and
//! recovery — generic over what a job computes. A job's kind is a name and its request a JSON
//! payload, both chosen by the application (`app::jobs` plugs in the FE solves and sweeps);
//! this module stores them and never interprets them.
//!
//! - [`record`] — kinds, states, the job record, outputs, list queries, statistics.
//! - [`store`] — the [`JobStore`] trait: every state change as one atomic operation.
//! - [`sqlite`] — [`SqliteJobStore`], the embedded store (`jobs.sqlite3` under the data dir).
//! - [`postgres`] — [`PostgresJobStore`], the store several replicas share (leases, fencing,
//!   `LISTEN/NOTIFY`; `docs/SCALING.md`).
//! - [`queue`] — [`JobQueue`], what the HTTP layer holds: submit with back-pressure and
//!   idempotency, get, list, cancel, wait, results, statistics; start-up recovery.
//! - [`worker`] — [`WorkerPool`] of std threads calling a [`JobRunner`] with a [`JobContext`]
//!   (progress, checkpoints), and [`JobHooks`] to learn of successes and run timings.
//! - [`budget`] — [`MemoryBudget`]: the memory all workers of a process share, by estimate.
//! - [`error`] — [`JobError`].
//!
//! Life of a job: `submit` → queued → a worker claims it (oldest first) → running, reporting
//! progress → succeeded ([`JobHooks::on_success`] called, then result and artifacts stored) | failed
//! (runner error, panic, time limit) | cancelled (before it ran, or at a checkpoint after a
//! cancel). A graceful shutdown puts running jobs back in the queue; a crash leaves them
//! running, and the next start's [`JobQueue::open`] queues them again.
//!
//! The dependency rule: std, rusqlite, postgres, serde, serde_json, sha2, humantime, uuid, thiserror and
//! tracing. Depends on: nothing in the crate. Never axum or tokio (workers are plain threads, so
//! long work never lands on the async runtime), never `fem`, `model`, `sweep` or `dataset`:
//! what a job computes is plugged in from above as a [`JobRunner`].

pub mod budget;
pub mod error;
pub mod postgres;
pub mod queue;
pub mod record;
pub mod sqlite;
pub mod store;
pub mod worker;

pub use budget::{Admission, ExceedsBudget, MemoryBudget, MemoryGrant};
pub use error::JobError;
pub use postgres::{PostgresJobStore, PostgresOptions, PG_SCHEMA_VERSION};
pub use queue::{FinishedObserver, JobQueue, QueueConfig, WeakJobQueue};
pub use record::{
    now_timestamp, parse_timestamp, ArtifactInfo, InvalidKind, JobKind, JobOutput, JobPage,
    JobRecord, JobResult, JobState, ListQuery, NewJob, QueueStats, Recovery, Submitted,
    UnknownName, MAX_KIND_LEN, MAX_LIST_LIMIT, RECENT_RUNS,
};
pub use sqlite::{SqliteJobStore, SqliteOptions, DB_FILE, SCHEMA_VERSION};
pub use store::{JobStore, Outcome, StoreEvent, Submission};
pub use worker::{
    default_workers, Interrupted, JobContext, JobFailure, JobHooks, JobRunner, NoHooks, PoolConfig,
    RunSummary, ShutdownReport, WorkerPool,
};
