//! The comparison with the paper — `elbow-effort compare`: a sweep's force and length of the
//! five muscles the paper's Table 2 reports, at its 13 angles, beside the paper's.
//!
//! Depends on: `dataset` (the paper's table, the fixture format), `muscles`, `sweep` and
//! `app::error`.

use std::path::{Path, PathBuf};

use crate::app::error::AppError;
use crate::dataset::fe::{FeFixture, FE_FIXTURE_JSON};
use crate::dataset::paper::paper_dataset;
use crate::muscles::Muscle;
use crate::sweep::SweepResult;

/// Why a sweep file cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum SweepFileError {
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("not a sweep file: {0}")]
    NotASweep(#[source] serde_json::Error),
}

/// One muscle at one angle: ours and the paper's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComparedValues {
    pub ours_force_n: f64,
    pub paper_force_n: f64,
    pub ours_length_mm: f64,
    pub paper_length_mm: f64,
}

/// One of the paper's angles: a cell per muscle of [`Comparison::muscles`] (`None` where either
/// side has no value).
#[derive(Debug, Clone, PartialEq)]
pub struct ComparedAngle {
    pub angle_deg: f64,
    pub muscles: Vec<Option<ComparedValues>>,
}

/// A sweep beside the paper's Table 2.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The muscles the paper reports, in its order.
    pub muscles: Vec<Muscle>,
    /// The paper's angles, in its order.
    pub angles: Vec<ComparedAngle>,
    /// Our sweep.
    pub sweep: SweepResult,
}

/// The sweep of a file written by `sweep --out`, or the shipped fixture's.
pub fn load_sweep(path: Option<&Path>) -> Result<SweepResult, AppError> {
    let text = match path {
        Some(path) => std::fs::read_to_string(path).map_err(|source| {
            AppError::internal(SweepFileError::Read {
                path: path.to_path_buf(),
                source,
            })
        })?,
        None => FE_FIXTURE_JSON.to_string(),
    };
    let fixture: FeFixture = serde_json::from_str(&text)
        .map_err(|e| AppError::internal(SweepFileError::NotASweep(e)))?;
    Ok(fixture.sweep)
}

/// `sweep` beside the paper's Table 2.
pub fn compare_with_paper(sweep: SweepResult) -> Result<Comparison, AppError> {
    let paper = paper_dataset()?;
    let muscles = paper.info.muscles.clone();
    let angles = paper
        .info
        .angles_deg
        .iter()
        .map(|&angle| ComparedAngle {
            angle_deg: angle,
            muscles: muscles
                .iter()
                .map(|m| {
                    let theirs = paper
                        .rows
                        .iter()
                        .find(|r| r.muscle == *m && r.angle_deg == angle)?;
                    let ours = sweep
                        .rows
                        .iter()
                        .find(|r| r.muscle == *m && r.angle_deg == angle)?;
                    Some(ComparedValues {
                        ours_force_n: ours.force_n,
                        paper_force_n: theirs.force_n,
                        ours_length_mm: ours.length_mm,
                        paper_length_mm: theirs.length_mm,
                    })
                })
                .collect(),
        })
        .collect();
    Ok(Comparison {
        muscles,
        angles,
        sweep,
    })
}
