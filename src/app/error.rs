//! [`AppError`]: every way a use case of the application can refuse or fail, in the kinds the
//! edges render — the HTTP layer as a status and an RFC 9457 problem, the command line as a
//! message and an exit code.
//!
//! The domain errors convert with `From` (so `?` works in the use cases): a query that cannot be
//! answered ([`QueryError`]), a job request that cannot run ([`RequestError`]), what the job
//! store refuses ([`JobError`]), and the model, sweep and dataset errors of work that fails.
//! Failures keep their error as the `source`. Depends on: `dataset`, `jobs`, `model`, `sweep`
//! and the request rules (`app::jobs::request`); knows nothing of HTTP status codes or exit
//! codes.

use crate::app::jobs::request::RequestError;
use crate::dataset::fe::FeStartupError;
use crate::dataset::{DatasetError, QueryError};
use crate::jobs::JobError;
use crate::model::ModelError;
use crate::sweep::SweepError;

/// Any error a failure can carry as its source.
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// No such thing (muscle, dataset, job, artifact); `valid` lists what exists when that list
    /// is short.
    #[error("{detail}")]
    NotFound {
        parameter: String,
        detail: String,
        valid: Option<Vec<String>>,
    },
    /// The input does not say what it means: missing, contradictory, not one of its choices.
    #[error("{detail}")]
    Malformed {
        parameter: String,
        detail: String,
        valid: Option<Vec<String>>,
    },
    /// Well-formed, but outside what can be answered (a range, a memory limit, an idempotency
    /// key already used for another request).
    #[error("{detail}")]
    OutOfRange { parameter: String, detail: String },
    /// The state of something does not allow it yet (the result of an unfinished job).
    #[error("{0}")]
    Conflict(String),
    /// More work in one request than it may hold (a batch of more points than its limit); the
    /// message states the limit.
    #[error("{0}")]
    TooLarge(String),
    /// Starting up: nothing to answer from yet.
    #[error("{0}")]
    NotReady(String),
    /// What the answer needs is being computed (a model's condensed segments, for an FE
    /// answer); it is likely there in `retry_after_secs`.
    #[error("{detail}")]
    Warming {
        detail: String,
        retry_after_secs: u64,
    },
    /// The job queue is full; a slot is likely free in `retry_after_secs`.
    #[error("{detail}")]
    QueueFull {
        detail: String,
        retry_after_secs: u64,
    },
    /// The job store cannot be reached (its database is down or restarting); it is likely
    /// back in `retry_after_secs`. Nothing was lost: the request may be repeated.
    #[error("{detail}")]
    StoreUnavailable {
        detail: String,
        retry_after_secs: u64,
    },
    /// The work itself failed, through no fault of the input's form: a model file that cannot
    /// be read, a model the engine cannot mesh, fits that fail, the job store, a bug. The
    /// message is the source's own.
    #[error("{source}")]
    Internal {
        #[source]
        source: BoxError,
    },
}

impl AppError {
    pub fn not_found(parameter: &str, detail: impl Into<String>, valid: Vec<String>) -> Self {
        Self::NotFound {
            parameter: parameter.to_string(),
            detail: detail.into(),
            valid: Some(valid),
        }
    }

    pub fn malformed(parameter: &str, detail: impl Into<String>) -> Self {
        Self::Malformed {
            parameter: parameter.to_string(),
            detail: detail.into(),
            valid: None,
        }
    }

    pub fn out_of_range(parameter: &str, detail: impl Into<String>) -> Self {
        Self::OutOfRange {
            parameter: parameter.to_string(),
            detail: detail.into(),
        }
    }

    pub fn internal(source: impl Into<BoxError>) -> Self {
        Self::Internal {
            source: source.into(),
        }
    }

    /// The parameter (or field) the error is about, when it is about one.
    pub fn parameter(&self) -> Option<&str> {
        match self {
            Self::NotFound { parameter, .. }
            | Self::Malformed { parameter, .. }
            | Self::OutOfRange { parameter, .. } => Some(parameter),
            _ => None,
        }
    }

    /// The values that would have been accepted, when the error has them.
    pub fn valid(&self) -> Option<&[String]> {
        match self {
            Self::NotFound { valid, .. } | Self::Malformed { valid, .. } => valid.as_deref(),
            _ => None,
        }
    }
}

impl From<QueryError> for AppError {
    fn from(err: QueryError) -> Self {
        match &err {
            QueryError::MuscleNotInDataset { available, .. }
            | QueryError::NoMuscleOfSelection { available, .. } => AppError::not_found(
                err.parameter(),
                err.to_string(),
                available.iter().map(|m| m.id().to_string()).collect(),
            ),
            _ => AppError::out_of_range(err.parameter(), err.to_string()),
        }
    }
}

impl From<RequestError> for AppError {
    fn from(err: RequestError) -> Self {
        if err.malformed {
            AppError::malformed(&err.field, err.to_string())
        } else {
            AppError::out_of_range(&err.field, err.to_string())
        }
    }
}

impl From<JobError> for AppError {
    fn from(err: JobError) -> Self {
        match &err {
            JobError::NotFound { .. } => AppError::NotFound {
                parameter: "id".into(),
                detail: err.to_string(),
                valid: None,
            },
            JobError::ArtifactNotFound { available, .. } => AppError::NotFound {
                parameter: "id".into(),
                detail: err.to_string(),
                valid: Some(available.clone()),
            },
            JobError::QueueFull {
                retry_after_secs, ..
            } => AppError::QueueFull {
                detail: err.to_string(),
                retry_after_secs: *retry_after_secs,
            },
            JobError::IdempotencyConflict { .. } => {
                AppError::out_of_range("Idempotency-Key", err.to_string())
            }
            JobError::InvalidState { .. } => AppError::Conflict(err.to_string()),
            JobError::InvalidCursor(_) => AppError::malformed("cursor", err.to_string()),
            JobError::StoreUnavailable {
                retry_after_secs, ..
            } => AppError::StoreUnavailable {
                detail: err.to_string(),
                retry_after_secs: *retry_after_secs,
            },
            _ => AppError::internal(err),
        }
    }
}

impl From<ModelError> for AppError {
    fn from(err: ModelError) -> Self {
        AppError::internal(err)
    }
}

impl From<SweepError> for AppError {
    fn from(err: SweepError) -> Self {
        AppError::internal(err)
    }
}

impl From<DatasetError> for AppError {
    fn from(err: DatasetError) -> Self {
        AppError::internal(err)
    }
}

impl From<FeStartupError> for AppError {
    fn from(err: FeStartupError) -> Self {
        AppError::internal(err)
    }
}
