//! The offline sweep — `elbow-effort sweep`: a model file (or the default model) swept over
//! its angles and both load cases, and saved in the fixture format the service loads.
//!
//! Depends on: `model` (the model file, the mesh-size rule), `sweep`, `dataset` (the fixture
//! format) and `app::error`.

use std::path::{Path, PathBuf};

use crate::app::error::AppError;
use crate::dataset::fe::{fixture_json, write_atomically};
use crate::model::file::{check_h, JointModel};
use crate::model::ModelFile;
/// The solver choice a sweep command takes (the sweep's own type).
pub use crate::sweep::Solver;
use crate::sweep::{self, Progress, SweepResult, SweepSettings};

/// What to sweep; every `None` is the model's own.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SweepCommand<'a> {
    /// A model file (JSON); `None` for the shipped default model.
    pub model: Option<&'a Path>,
    pub h_mm: Option<f64>,
    pub angles_deg: Option<Vec<f64>>,
    pub joint: Option<JointModel>,
    /// Method of the sparse solves; `None` for the direct default.
    pub solver: Option<Solver>,
    /// Recover stresses and fields (`None`: yes, as a sweep does by default).
    pub fields: Option<bool>,
}

/// A file the sweep could not be written to.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteFailed {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

/// A sweep ready to run: the model and the settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPlan {
    pub file: ModelFile,
    pub settings: SweepSettings,
}

/// Reads the model and checks the settings.
pub fn plan_sweep(command: &SweepCommand<'_>) -> Result<SweepPlan, AppError> {
    let file = match command.model {
        Some(path) => ModelFile::load(path)?,
        None => ModelFile::default_model(),
    };
    let mut settings = SweepSettings::of_model(&file);
    if let Some(h) = command.h_mm {
        check_h(h)?;
        settings.h_mm = h;
    }
    if let Some(angles) = &command.angles_deg {
        settings.angles_deg = angles.clone();
    }
    if let Some(joint) = command.joint {
        settings.joint = joint;
    }
    if let Some(solver) = command.solver {
        settings.solver = solver;
    }
    if let Some(fields) = command.fields {
        settings.fields = fields;
    }
    Ok(SweepPlan { file, settings })
}

impl SweepPlan {
    /// Runs the sweep, reporting to `progress`.
    pub fn run(&self, progress: &dyn Progress) -> Result<SweepResult, AppError> {
        Ok(sweep::run(&self.file, &self.settings, progress)?)
    }
}

/// Writes the sweep and its fits to `path` in the fixture format (atomically).
pub fn save_fixture(path: &Path, result: &SweepResult) -> Result<(), AppError> {
    let text = fixture_json(result)?;
    write_atomically(path, &text).map_err(|source| {
        AppError::internal(WriteFailed {
            path: path.to_path_buf(),
            source,
        })
    })
}
