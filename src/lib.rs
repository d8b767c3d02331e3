//! elbow-effort: how much force each elbow muscle must develop to hold a load at the wrist.
//!
//! Crate map, one layer per bullet from the top down: the modules a bullet names before its
//! dash. A module uses only modules of layers below its own — and of those only the ones its
//! opening doc lists in its `Depends on:` sentence — and no two files import each other,
//! directly or through others. `tests/architecture` reads this list and those sentences and
//! holds the source to them.
//!
//! - `main` (the binary) — wiring: parses the command line, starts tracing, runs a command.
//! - [`cli`] — the offline subcommands: flags to the application's inputs, answers to text.
//!   Never `http`.
//! - [`config`] — the clap types and the service's settings: an edge beside `cli` (which reads
//!   them), filling in the settings types of `http`.
//! - [`http`] — the axum service: routes, problem+json errors, OpenAPI, middleware, metrics,
//!   the serving loop, the page for people with its SVG plots (drawn with plotters); the only
//!   module that imports axum.
//! - [`app`] — the application: every use case both edges offer (efforts, datasets, FE jobs,
//!   start-up, the offline sweep, the comparison with the paper, verification, the numbers
//!   behind the plots), on typed inputs, with one error type the edges render.
//! - [`jobs`] and [`dataset`], side by side — background jobs, generic: the persistent queue,
//!   its store, its workers, where a kind is a name and a request a payload it does not
//!   interpret; and the paper's and FE datasets, the load model, effort queries.
//! - [`sweep`] — angles × load cases → table of forces, lengths, moment arms.
//! - [`model`] — the elbow: bones, muscles, posing, the two load cases, on the FE engine.
//! - [`verification`] — the FE verification cases: the engine against closed forms, shared by
//!   `elbow-effort verify` and the tests.
//! - [`fem`] — finite elements: tet10 solids, rods, RBE2, sparse Cholesky, recovery, VTK.
//! - [`fit`] and [`muscles`], at the bottom — curves (Eq. 4), surfaces (Eq. 12) and their
//!   statistics; the seven muscles, their names, groups and Fmax.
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
pub mod verification;
