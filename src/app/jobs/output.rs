//! What the FE jobs store when they succeed: a solve's rows, balance and field, a sweep's
//! dataset id and its sweep (to rebuild the dataset after a restart), under the artifact names
//! the API serves.
//!
//! Depends on: `sweep` (its result types), `dataset` (a sweep's fits are checked before it is
//! stored), `jobs` (the output a runner hands back) and `muscles`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::dataset::fe::{dataset_from_sweep, fixture_json};
use crate::dataset::DatasetKind;
use crate::jobs::{JobFailure, JobOutput};
use crate::muscles::MuscleGroup;
use crate::sweep::{self, SweepResult, SweepSettings};

/// The artifact under which a sweep job keeps its sweep (fixture format), to rebuild its
/// dataset after a restart.
pub const SWEEP_ARTIFACT: &str = "sweep.json";
/// The artifact of a solve's field.
pub const VTU_ARTIFACT: &str = "result.vtu";

/// What a `solve` job stores as its result: the sweep's rows and balance for the solved
/// configuration(s), and the settings they came from.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct SolveResult {
    /// One row per angle, load case and muscle, at the requested load (with gravity).
    #[schema(value_type = Vec<Object>)]
    pub rows: Vec<sweep::SweepRow>,
    /// Statics, joint reaction, wrist displacement and rotation, and peak von Mises per body and
    /// tissue of every solve.
    #[schema(value_type = Vec<Object>)]
    pub balance: Vec<sweep::SolveRecord>,
    #[schema(value_type = Object)]
    pub settings: SweepSettings,
    #[schema(value_type = Object)]
    pub mesh: sweep::MeshSummary,
    pub model_hash: String,
    /// Which configuration `result.vtu` holds; `null` when the solve recovered no fields (an
    /// immediate `"fields": false` answer, or a job without fields).
    #[schema(value_type = Option<Object>)]
    pub vtu: Option<VtuConfiguration>,
    #[schema(value_type = Object)]
    pub timings: sweep::SweepTimings,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct VtuConfiguration {
    pub angle_deg: f64,
    pub load_case: MuscleGroup,
}

/// What a `sweep` job stores as its result.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct SweepJobResult {
    /// The id of the dataset it registered.
    pub dataset: String,
}

/// The dataset id of a sweep job.
pub fn dataset_id(job_id: &str) -> String {
    format!("sweep-{}", &job_id[..job_id.len().min(8)])
}

/// A solve's result from the sweep that ran it; `result.vtu` holds the first configuration.
pub fn solve_result(result: SweepResult) -> SolveResult {
    let fields = result.settings.fields;
    let vtu = result
        .solves
        .first()
        .filter(|_| fields)
        .map(|s| VtuConfiguration {
            angle_deg: s.angle_deg,
            load_case: s.load_case,
        });
    SolveResult {
        rows: result.rows,
        balance: result.solves,
        settings: result.settings,
        mesh: result.mesh,
        model_hash: result.model_hash,
        vtu,
        timings: result.timings,
    }
}

/// What a solve job stores: its result, and its field as `result.vtu`.
pub fn solve_output(result: SweepResult, field: Option<Vec<u8>>) -> Result<JobOutput, JobFailure> {
    let value = serde_json::to_value(solve_result(result))
        .map_err(|e| JobFailure::failed(e.to_string()))?;
    let mut output = JobOutput::new(value);
    if let Some(bytes) = field {
        output = output.with_artifact(VTU_ARTIFACT, bytes);
    }
    Ok(output)
}

/// What a sweep job stores: its dataset's id, and the sweep as `sweep.json`.
pub fn sweep_output(job_id: &str, result: &SweepResult) -> Result<JobOutput, JobFailure> {
    let id = dataset_id(job_id);
    // Fit now, so a sweep whose fits fail fails as a job rather than at registration.
    dataset_from_sweep(&id, "job sweep", DatasetKind::Job, result, None)
        .map_err(|e| JobFailure::from_error(&e))?;
    let text = fixture_json(result).map_err(|e| JobFailure::from_error(&e))?;
    let value = serde_json::to_value(SweepJobResult { dataset: id })
        .map_err(|e| JobFailure::failed(e.to_string()))?;
    Ok(JobOutput::new(value).with_artifact(SWEEP_ARTIFACT, text.into_bytes()))
}
