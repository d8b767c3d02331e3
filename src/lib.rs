//! elbow-effort: how much force each elbow muscle must develop to hold a load at the wrist.
//!
//! Crate map, in dependency order (each part uses only the parts before it; nothing points
//! back — `tests/architecture.rs` enforces the numeric core's independence):
//!
//! - `fem` — finite elements: tet10 solids, rods, RBE2, sparse Cholesky, recovery, VTK.
//! - `model` — the elbow: bones, muscles, posing, the two load cases (uses `fem`).
//! - `sweep` — angles × load cases → table of forces, lengths, moment arms (uses `model`).
//! - [`fit`] — curves (Eq. 4), surfaces (Eq. 12) and their statistics (uses nothing above).
//! - [`dataset`] — the paper's and FE datasets, the load model, effort queries (uses `fit`).
//! - `jobs` — background FE re-solves (queue, store, workers).
//! - [`http`] — the axum service: routes, problem+json errors, OpenAPI.
//!
//! `fem` and `fit` are plain numerics: no HTTP, no async, no I/O beyond what a caller hands them.

pub mod app;
pub mod cli;
pub mod config;
pub mod dataset;
pub mod fem;
pub mod fit;
pub mod http;
pub mod jobs;
pub mod model;
pub mod muscles;
pub mod sweep;
