//! The application layer: every use case the two edges offer — the HTTP service (`http`) and the
//! command line (`cli`) — written once, on typed inputs, so that an offline answer and an API
//! answer cannot differ. The edges only read their text or flags into these inputs and render
//! what comes back (problem+json and a status, or a message and an exit code).
//!
//! - [`effort`] — an effort question: [`effort::EffortInput`] → validated request → answer.
//! - [`fe_effort`] — `method=fe`: the FE's own answer at any pose, from the cache of condensed
//!   segments, with what the fit costs there.
//! - [`batch`] — many effort questions in one call (`POST /effort/batch`, `batch`), each
//!   answered by [`effort`]'s rules; JSON and CSV in, CSV out.
//! - [`limits`], [`capacity`] — the safe angle ranges at a load, and the largest load at an
//!   angle, within an effort limit: solved exactly on the fitted function.
//! - [`datasets`] — finding a dataset; its fitted coefficients.
//! - [`plots`] — the numbers behind the plots: effort curves at a load, a muscle's surface.
//! - [`jobs`] — the FE jobs: requests and their rules, one type per kind, the runner and hooks.
//! - [`startup`] — the datasets a process starts with; finished sweeps after a restart.
//! - [`sweep`], [`compare`], [`verify`] — the offline sweep, the comparison with the paper's
//!   Table 2, the FE verification manual.
//! - [`error`] — [`AppError`], the kinds of refusal and failure the edges render.
//!
//! Depends on: `jobs`, `dataset`, `sweep`, `model`, `verification` and `muscles`. Never on the
//! edges (`http`, `cli`, `config`), axum, tokio or clap.

pub mod batch;
pub mod capacity;
pub mod compare;
pub mod datasets;
pub mod effort;
pub mod error;
pub mod fe_effort;
pub mod jobs;
pub mod limits;
pub mod plots;
pub mod startup;
pub mod sweep;
pub mod verify;

pub use error::AppError;
