//! The HTTP service (`src/http`) driven in-process with `tower::ServiceExt::oneshot`: every
//! route, every bad input's problem, the edge stack, and the OpenAPI document against the
//! handlers. One test binary; a module per topic.
//!
//! The process-wide metrics recorder is shared by all of them, so their metric assertions are
//! lower bounds; the exact job gauges are checked in `tests/metrics_jobs.rs`, a binary of its
//! own.

mod batch;
mod caching;
#[path = "../common/mod.rs"]
mod common;
mod contract;
mod errors;
mod fe;
mod limits;
mod middleware;
mod openapi;
mod openapi_job_bodies;
mod page;
mod plots;
mod routes;
