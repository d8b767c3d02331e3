//! [`JobError`]: everything a job store or the queue can refuse or fail with.
//!
//! Each variant's doc names the HTTP status the service should answer with, so the HTTP layer
//! has one obvious match; this module itself knows nothing of HTTP. The backend's own error is
//! boxed in [`JobError::Store`], so the [`JobStore`](super::JobStore) trait does not tie other
//! backends to rusqlite; a lost PostgreSQL connection is [`JobError::StoreUnavailable`], which
//! the edge answers 503 with Retry-After.

use std::path::PathBuf;

use super::record::JobState;

#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// 404: no job has this id.
    #[error("no job with id '{id}'")]
    NotFound { id: String },

    /// 404: the job exists but has no artifact of this name.
    #[error("job '{id}' has no artifact '{name}'")]
    ArtifactNotFound {
        id: String,
        name: String,
        /// The artifacts it does have.
        available: Vec<String>,
    },

    /// 503 with `Retry-After: retry_after_secs`: `capacity` jobs are already waiting.
    #[error(
        "the job queue is full ({capacity} jobs waiting); retry in about {retry_after_secs} s"
    )]
    QueueFull {
        capacity: usize,
        retry_after_secs: u64,
    },

    /// 422 (IETF idempotency-key draft; 409 is also defensible): the key was already used with a
    /// different request. `existing` is the job the key belongs to.
    #[error(
        "the idempotency key '{key}' was already used for a different request (job {existing})"
    )]
    IdempotencyConflict { key: String, existing: String },

    /// 409: the operation needs the job in another state (the result of a job that has not
    /// succeeded).
    #[error("job '{id}' is {state}; this needs it {expected}")]
    InvalidState {
        id: String,
        state: JobState,
        expected: &'static str,
    },

    /// 500 (a worker's own, never a client's): the job is no longer running under this worker
    /// — finished, or recovered and taken by another worker after its lease expired.
    #[error("job '{id}' is no longer held by worker '{worker}' (it is {state})")]
    LeaseLost {
        id: String,
        worker: String,
        state: JobState,
    },

    /// 400: a list cursor that no page of ours handed out.
    #[error("invalid list cursor '{0}'")]
    InvalidCursor(String),

    /// 500 at start-up: another process holds the store's file (one process per data dir).
    #[error("the job store {path} is in use by another process")]
    StoreInUse { path: PathBuf },

    /// 500 at start-up: the file was written by a newer build.
    #[error("the job store {path} has schema version {found}; this build knows up to {supported}")]
    SchemaTooNew {
        path: PathBuf,
        found: i64,
        supported: i64,
    },

    /// 500 at start-up: the database was migrated by a newer build.
    #[error("the job database has schema version {found}; this build knows up to {supported}")]
    DatabaseSchemaTooNew { found: i64, supported: i64 },

    /// 503 with `Retry-After: retry_after_secs`: the shared store cannot be reached (the
    /// database is down, restarting, or the connection was lost). Nothing was changed, or the
    /// database rolled it back; the request may be repeated.
    #[error("the job store is unreachable ({source}); retry in about {retry_after_secs} s")]
    StoreUnavailable {
        retry_after_secs: u64,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },

    /// 500: the data dir cannot be created or read.
    #[error("job store directory {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// 500 at start-up: the operating system refused a worker thread.
    #[error("cannot start a job worker thread: {0}")]
    Spawn(#[source] std::io::Error),

    /// 500: a row the store cannot read back (an unknown state name, broken JSON).
    #[error("job store holds a corrupt record: {0}")]
    Corrupt(String),

    /// 500: the backend failed (SQLite error, lost connection, …).
    #[error("job store: {0}")]
    Store(#[source] Box<dyn std::error::Error + Send + Sync>),
}

impl JobError {
    /// The Retry-After value to send, for the errors that have one.
    pub fn retry_after_secs(&self) -> Option<u64> {
        match self {
            Self::QueueFull {
                retry_after_secs, ..
            }
            | Self::StoreUnavailable {
                retry_after_secs, ..
            } => Some(*retry_after_secs),
            _ => None,
        }
    }

    /// True for errors caused by the request (4xx), false for the service's own faults (5xx).
    pub fn is_client_error(&self) -> bool {
        matches!(
            self,
            Self::NotFound { .. }
                | Self::ArtifactNotFound { .. }
                | Self::IdempotencyConflict { .. }
                | Self::InvalidState { .. }
                | Self::InvalidCursor(_)
        )
    }
}

impl From<rusqlite::Error> for JobError {
    fn from(err: rusqlite::Error) -> Self {
        Self::Store(Box::new(err))
    }
}
