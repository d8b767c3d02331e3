//! The elbow model's geometric half: model file, frames and posing, muscle paths with the wrap
//! cylinder, procedural bones, the tet10 mesher, node sets and segment masses.
//!
//! What lives here: everything about the elbow that does not need the FE engine. The FE model
//! (assembly of rods, RBE2s, joint, loads) will build on these pieces; until then `model`
//! depends on nothing of the crate outside itself, and it must never depend on `http`, `jobs`
//! or `dataset` (the crate map in `src/lib.rs`: `sweep → model → fem`).
//!
//! Map:
//! - [`file`] — the model file (serde structs, validation, hash); [`error`] — its errors.
//! - [`pose`] — frames S/H/F, aperture ↔ flexion, posing of forearm points.
//! - [`muscle`] and [`wrap`] — muscle paths, lengths, lines of action, moment arms.
//! - [`bones`] — implicit primitives and body shapes; [`mesher`] — grid → Kuhn tet10 mesher.
//! - [`nodesets`] — surface nodes, insertion areas, cartilage contact pairs, hinge points.
//! - [`mass`] — density scaling to the segment masses; [`elbow`] — both segments meshed.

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
