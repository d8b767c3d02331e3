//! One file per resource; request and response types live beside their handlers, except those
//! the command line shares (the effort answer, a dataset's coefficients, the job request), which
//! are the application's (`app`).

pub mod batch;
pub mod capacity;
pub mod datasets;
pub mod effort;
pub mod health;
pub mod job_bodies;
pub mod jobs;
pub mod limits;
pub mod muscles;
pub mod page;
pub mod plots;
