//! The elbow as a finite-element model: both segments' tet10 meshes with Table 1 materials,
//! RBE2 spiders at the insertions, the wrist and the joint, the muscles as RODs, the fixed
//! proximal humerus, gravity and the wrist load — posed at any aperture, in either of the
//! paper's two load cases (flexors with the load down, extensors with the load up).
//!
//! Two ways to solve one pose, one answer:
//!
//! - [`ElbowFe::solve_full`] assembles everything into one sparse model and solves it with
//!   [`fem::System`](crate::fem::System) — the reference, and the only way for the paper's cartilage-tie joint,
//!   whose tie pairs change with the pose.
//! - [`CondensedElbow`] (hinge joint) condenses each segment once, in its own frame, onto its
//!   interface nodes (hinge points, insertion spiders, wrist) — exact for linear statics (Guyan)
//!   — so that every pose is a rotation of the forearm's condensed matrix plus a dense solve of a
//!   few dozen unknowns. Full fields come back by [`CondensedElbow::recover_stresses`].
//!   A test holds the two to the same rod forces.
//!
//! Modelling choices (docs/MODEL.md says why): every bone spider is an RBE2 `123` (force
//! through the independent node, no moment, as the paper's); the humerus end of each ROD (where
//! the muscle leaves the humerus or its wrap cylinder) moves rigidly with a humerus frame node,
//! a `123456` spider on a shaft cross-section — so muscle and joint forces load the humerus as
//! a self-balanced pair instead of bending it as a cantilever; the ROD's stiffness uses the
//! whole path length, EA/L_path.
//!
//! Map, from the bottom up (each file uses only those above it in this list):
//! - [`tension`] — the tension-only active-set search both strategies run; [`solution`] — what
//!   a solved pose reports ([`PoseSolution`], with its [`TensionRecord`]), the reference load
//!   and the load directions.
//! - [`segment`] — one meshed segment as an `fem::Model`; [`spiders`] — the spiders built from
//!   the segments' interfaces ([`crate::model::elbow::SegmentInterfaces`]); [`vtu`] — ParaView
//!   bytes.
//! - [`elbow_fe`] — [`ElbowFe`], the equipped elbow both strategies start from.
//! - [`condensed_segments`] — [`CondensedSegments`], the condensed segments as owned data that
//!   solve poses (what the service caches and persists).
//! - [`full`] — the full strategy; [`condensed`] — the condensed strategy (hinge joint), which
//!   solves its poses through [`CondensedSegments`] and writes its ParaView file from the full
//!   strategy's assembled model.
//! - [`stress`] — peak stresses per body and tissue ([`TissueStress`]), overall and away from
//!   the spider patches, for either strategy's fields.
//! - [`nonlinear`] — the geometrically nonlinear re-solve of a pose on the full strategy's
//!   model (large rotation: SVK solids, Green–Lagrange rods, exact rigid spiders).
//! - [`linearity`] — the elbow's own verification cases (`elbow-effort verify`): direct solves
//!   at other loads against the split F = F_g + w·F_u.
//!
//! Depends on: the rest of `model`, `fem`, `crate::muscles` and, for the elbow's own
//! verification cases, `verification` (the files of this folder together); never on HTTP,
//! jobs, datasets or the sweep.

pub mod condensed;
pub mod condensed_segments;
pub mod elbow_fe;
pub mod full;
pub mod linearity;
pub mod nonlinear;
pub mod segment;
pub mod solution;
pub mod spiders;
pub mod stress;
pub mod tension;
pub mod vtu;

pub use crate::model::elbow::HUMERUS_FRAME_BAND_MM;
pub use condensed::{CondensedElbow, CondensedPose};
pub use condensed_segments::{CondensedSegments, MeshFacts, SegmentsData};
pub use elbow_fe::ElbowFe;
pub use full::{FullModel, FullPose};
pub use nonlinear::NonlinearRecord;
pub use segment::SegmentFe;
pub use solution::{
    load_direction, wrist_rotation_deg, Balance, MuscleForce, PoseSolution, TensionRecord,
    REFERENCE_LOAD_N,
};
pub use stress::{body_maxima, TissueStress, SPIDER_CLEARANCE_H};
pub use tension::{
    solve_tension_only, solve_tension_only_from, LoadRange, RodSolve, TensionOnly,
    TENSION_TOLERANCE,
};
