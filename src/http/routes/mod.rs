//! One file per resource; request and response types live beside their handlers.

pub mod datasets;
pub mod effort;
pub mod health;
pub mod job_bodies;
pub mod jobs;
pub mod muscles;
