//! The memory estimate that refuses, before it is queued, a job that would not fit in memory.
//!
//! Depends on: `model` (segment lengths, the joint model) only.

use crate::model::file::JointModel;
use crate::model::ModelFile;

/// Peak memory of a segment factorization, measured on this machine (docs/PERFORMANCE.md):
/// the upper arm at h = 2 mm (180 092 nodes) peaked at 4.35 GB; sparse Cholesky memory on
/// these meshes grows like n^1.4 (the fem bench). Nodes grow like h⁻³.
pub fn estimate_bytes(file: &ModelFile, h_mm: f64, joint: JointModel) -> u64 {
    const MEASURED_NODES: f64 = 180_092.0;
    const MEASURED_BYTES: f64 = 4.35e9;
    const NODES_AT_4MM_UPPER: f64 = 25_281.0;
    const NODES_AT_4MM_BOTH: f64 = 41_285.0;
    let size = (file.upper_arm_length_mm() / 290.7).max(file.forearm_length_mm() / 253.8);
    let nodes_at_4 = match joint {
        // Condensed segment by segment: the larger segment sets the peak.
        JointModel::Hinge => NODES_AT_4MM_UPPER,
        // One model with both segments.
        JointModel::CartilageTies => NODES_AT_4MM_BOTH,
    };
    let nodes = nodes_at_4 * (4.0 / h_mm).powi(3) * size.powi(3);
    (MEASURED_BYTES * (nodes / MEASURED_NODES).powf(1.4)).max(2e8) as u64
}

/// Peak memory of an iterative (PCG, two-level p-multigrid) job: it solves each pose on the
/// whole model (both segments, either joint), and its memory grows like the mesh — the matrix
/// in two storages, a dozen vectors and the coarse factor, per node of the full model
/// ([`ITERATIVE_BYTES_PER_NODE`], measured by `benches/iterative_solver.rs`).
pub fn estimate_iterative_bytes(file: &ModelFile, h_mm: f64) -> u64 {
    const NODES_AT_4MM_BOTH: f64 = 41_285.0;
    let size = (file.upper_arm_length_mm() / 290.7).max(file.forearm_length_mm() / 253.8);
    let nodes = NODES_AT_4MM_BOTH * (4.0 / h_mm).powi(3) * size.powi(3);
    (ITERATIVE_BYTES_PER_NODE * nodes).max(2e8) as u64
}

/// Peak resident bytes per node of the full elbow model in an iterative pose solve, with a
/// margin over the largest measured (docs/PERFORMANCE.md, "Iterative solver").
pub const ITERATIVE_BYTES_PER_NODE: f64 = 12_000.0;
