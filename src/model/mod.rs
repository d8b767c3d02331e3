//! The elbow model: the model file, frames and posing, muscle paths over the wrap cylinder,
//! procedural bones, the tet10 mesher, node sets, segment masses — and, on the FE engine, the
//! elbow as an FE model with its two ways of solving a pose ([`fe`]).
//!
//! Depends on: `fem` (the mesher's element quality, the FE model, the FE errors it wraps),
//! `crate::muscles` (the muscle ids) and `verification` (the case type the elbow's own
//! checks of linearity in the load report in). It must never reach `sweep`, `http`, `jobs` or `dataset`
//! (the crate map in `src/lib.rs`: `sweep → model → fem`).
//!
//! Map, from the bottom up (no file uses one listed after it):
//! - [`error`] — the model's errors; [`validate`] — the number checks of the file's fields.
//! - [`shape_spec`] — primitives and shapes as the file writes them; [`bones`] — their implicit
//!   functions and the compiled body shapes.
//! - [`file`](mod@file) — the model file (serde structs, validation, hash).
//! - [`pose`] — frames S/H/F, aperture ↔ flexion, posing of forearm points.
//! - [`wrap`] and [`muscle`] — muscle paths, lengths, lines of action, moment arms.
//! - [`mesher`] — grid → Kuhn tet10 mesher; [`nodesets`] — surface nodes, insertion areas,
//!   cartilage contact pairs, hinge points; [`mass`] — density scaling to the segment masses.
//! - [`elbow`] — both segments meshed, with the interfaces the FE model attaches to.
//! - [`fe`] — the FE model of the elbow: spiders, rods, joint, loads, the full and the
//!   condensed solve.

pub mod bones;
pub mod elbow;
pub mod error;
pub mod fe;
pub mod file;
pub mod mass;
pub mod mesher;
pub mod muscle;
pub mod nodesets;
pub mod pose;
pub mod shape_spec;
pub mod validate;
pub mod wrap;

pub use elbow::{ElbowMeshes, SegmentMesh};
pub use error::ModelError;
pub use file::ModelFile;
pub use muscle::{Muscle, MuscleGroup, MusclePath, MuscleSet};
pub use pose::Kinematics;
