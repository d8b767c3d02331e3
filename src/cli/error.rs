//! [`CliError`]: why a subcommand did not do its work, as the message `main` prints after
//! `error: ` and the exit code it ends with — 2 for a flag value the command cannot use (as
//! clap's own usage errors), 1 for everything else.
//!
//! Depends on: `app` (its errors, rendered with their valid values) and the probe beside it
//! (`super::healthcheck`).

use std::path::PathBuf;

use super::healthcheck::HealthcheckError;
use crate::app::AppError;

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A flag value the command cannot use.
    #[error(transparent)]
    Usage(#[from] UsageError),
    /// The application refused the input or failed.
    #[error("{}", describe(.0))]
    App(#[from] AppError),
    /// An input could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// An output file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The answer could not be rendered as JSON.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// The progress bar's template does not parse.
    #[error(transparent)]
    ProgressBar(#[from] indicatif::style::TemplateError),
    /// Some verification case failed; the report is part of the message.
    #[error("{report}\nverification failed")]
    VerificationFailed { report: String },
    /// The service did not answer its health check with 200.
    #[error(transparent)]
    Healthcheck(#[from] HealthcheckError),
}

/// A flag value the command cannot map to the application's input.
#[derive(Debug, thiserror::Error)]
pub enum UsageError {
    #[error("--direction is down, up or both, got {0}")]
    Direction(String),
    #[error("--geometry is linear or nonlinear, got {0}")]
    Geometry(String),
    #[error("--model: {0}")]
    ModelOverrides(#[source] serde_json::Error),
}

impl CliError {
    /// The process exit code: 2 for usage errors, 1 for failures.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Usage(_) => 2,
            _ => 1,
        }
    }
}

/// The application's message, and the values that would have been accepted.
fn describe(err: &AppError) -> String {
    match err.valid() {
        Some(valid) => format!("{err} (valid: {})", valid.join(", ")),
        None => err.to_string(),
    }
}
