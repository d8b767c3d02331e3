//! The batch use case — `POST /effort/batch` and `elbow-effort batch`: many effort questions
//! (motion-capture frames) in one call, answered in order, each exactly as `/effort` answers it
//! — the single question is validated by `app::effort`'s own rules — or with the problem that
//! point alone has. One bad point never fails the batch; what fails the whole batch is what all
//! its points share (an unknown dataset or method, a body that cannot be read, more than
//! [`MAX_POINTS`] points).
//!
//! - [`point`] — a point as read, the shared settings, what a point is answered with.
//! - [`read`] — JSON and CSV bodies into points.
//! - [`write`] — answers as CSV, one row per point × muscle.
//!
//! The dataset is found once for the batch, not once per point, and a point's text borrows
//! from the body: 100 000 points are read, answered and written in tens of milliseconds
//! (docs/PERFORMANCE.md).
//!
//! Depends on: `app::datasets` (finding the dataset), `app::effort`, `app::error`, `dataset`
//! and `muscles`.

pub mod point;
pub mod read;
pub mod write;

use std::sync::Arc;

use crate::app::datasets::dataset;
use crate::app::effort::{EffortGroup, EffortRequest, EffortResponse};
use crate::app::error::AppError;
use crate::dataset::{Dataset, DatasetRegistry, Method};
use crate::muscles::MuscleSelection;

pub use point::{
    aperture_deg, BatchPoint, BatchSettings, PointOutcome, SettingsGiven, BATCH_BODY_LIMIT_BYTES,
    MAX_POINTS,
};
pub use read::{read_csv, read_json, JsonBatch};

/// A batch ready to answer: its dataset (found once), its settings and its points.
pub struct Batch<'a> {
    dataset: Arc<Dataset>,
    settings: BatchSettings,
    points: Vec<BatchPoint<'a>>,
}

impl<'a> Batch<'a> {
    /// Finds the batch's dataset; an unknown one refuses the whole batch (404), as no point
    /// could be answered.
    pub fn new(
        registry: &DatasetRegistry,
        settings: BatchSettings,
        points: Vec<BatchPoint<'a>>,
    ) -> Result<Self, AppError> {
        if let Some(id) = settings.dataset.as_deref() {
            if id.is_empty() {
                return Err(AppError::malformed("dataset", "'dataset' is empty"));
            }
        }
        let dataset = dataset(registry, settings.dataset.as_deref())?;
        Ok(Self {
            dataset,
            settings,
            points,
        })
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The id of the dataset every point is answered from.
    pub fn dataset_id(&self) -> &str {
        self.dataset.id()
    }

    pub fn method(&self) -> Method {
        self.settings.method
    }

    /// Every point with its answer, in order, evaluated as the iterator is drained (a writer
    /// renders each answer as it comes rather than holding all of them).
    pub fn answers(self) -> impl Iterator<Item = (BatchPoint<'a>, PointOutcome)> {
        let Batch {
            dataset,
            settings,
            points,
        } = self;
        points.into_iter().map(move |mut point| {
            let outcome = answer(&dataset, &settings, &mut point);
            (point, outcome)
        })
    }
}

/// One point's answer: its reading problem if it had one, else `/effort`'s validation and
/// evaluation of the same question.
fn answer(dataset: &Dataset, settings: &BatchSettings, point: &mut BatchPoint<'_>) -> PointOutcome {
    if let Some(problem) = point.problem.take() {
        return Err(*problem);
    }
    let request = point.effort_input(settings)?.validate()?;
    evaluate_on(dataset, &request)
}

/// `app::effort::evaluate` on a dataset already found: the same answer for the same request.
fn evaluate_on(dataset: &Dataset, request: &EffortRequest) -> PointOutcome {
    match request.selection {
        MuscleSelection::One(muscle) => {
            Ok(EffortResponse::One(dataset.effort(muscle, &request.query)?))
        }
        group => Ok(EffortResponse::Group(EffortGroup {
            results: dataset.efforts(group, &request.query)?,
        })),
    }
}
