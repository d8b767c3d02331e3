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
