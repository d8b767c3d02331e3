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
//! [`read_batch`] is the use case both edges call (body and settings in, a [`Batch`] out, its
//! points answered as [`Batch::answers`] is drained); [`csv_answer_in_chunks`] is its CSV
//! answer, streamed by the route and taken whole by the command line ([`csv_answer`]): the same
//! bytes either way.
//!
//! The dataset is found once for the batch, not once per point, and a point's text borrows
//! from the body: 100 000 points are read, answered and written in tens of milliseconds
//! (docs/PERFORMANCE.md).
//!
//! A `method=fe` batch is answered by the FE itself (`app::fe_effort`), from the cache the edge
//! hands over ([`Batch::with_fe_cache`]): found once for the batch, like the dataset.
//!
//! Depends on: `app::datasets` (finding the dataset), `app::effort`, `app::fe_effort`,
//! `app::error`, `dataset` and `muscles`.

pub mod point;
pub mod read;
pub mod write;

use std::sync::Arc;

use write::{write_csv_header, write_csv_rows, CSV_ROW_BYTES};

use crate::app::datasets::dataset;
use crate::app::effort::{EffortGroup, EffortRequest, EffortResponse};
use crate::app::error::AppError;
use crate::app::fe_effort::{fe_model, FeModel};
use crate::dataset::{Dataset, DatasetRegistry, Method, SegmentsCache};
use crate::muscles::MuscleSelection;

pub use point::{
    BatchPoint, BatchSettings, PointOutcome, SettingsGiven, BATCH_BODY_LIMIT_BYTES, MAX_POINTS,
};
pub use read::{read_csv, read_json, JsonBatch};

/// A batch's body as an edge received it: the route's `Content-Type`, or what the command line
/// finds on its input.
#[derive(Debug, Clone, Copy)]
pub enum BatchInput<'a> {
    /// `{"dataset"?, "method"?, "include_forearm"?, "extrapolate"?, "points": [...]}`.
    Json(&'a [u8]),
    /// A header row naming the columns, then one point a row.
    Csv(&'a [u8]),
}

/// The batch use case, as both edges call it: reads the body's points, merges the settings the
/// edge gives (query string or flags) with the body's own, and finds the dataset once. What the
/// whole batch shares is checked here; each point is answered as [`Batch::answers`] is drained.
pub fn read_batch<'a>(
    registry: &DatasetRegistry,
    given: SettingsGiven,
    body: BatchInput<'a>,
) -> Result<Batch<'a>, AppError> {
    let (in_body, points) = match body {
        BatchInput::Json(bytes) => {
            let batch = read_json(bytes)?;
            (batch.settings, batch.points)
        }
        BatchInput::Csv(bytes) => {
            let text = std::str::from_utf8(bytes).map_err(|e| {
                AppError::malformed("body", format!("the CSV body is not UTF-8: {e}"))
            })?;
            (SettingsGiven::default(), read_csv(text)?)
        }
    };
    Batch::new(registry, given.merge(in_body)?, points)
}

/// A batch's whole CSV answer, and how many efforts it holds.
#[derive(Debug)]
pub struct CsvAnswer {
    pub text: String,
    pub efforts: usize,
}

/// The CSV answer in one piece (the command line's): [`csv_answer_in_chunks`] with a single
/// chunk, so the same bytes as the route streams.
pub fn csv_answer(batch: Batch<'_>) -> CsvAnswer {
    let mut text = String::new();
    let efforts = csv_answer_in_chunks(batch, usize::MAX, |chunk| {
        text = chunk;
        true
    });
    CsvAnswer { text, efforts }
}

/// Answers every point of `batch` and writes the CSV answer — the header, then each point's rows
/// in order — handing it to `emit` in chunks of about `chunk_bytes` (whole rows; the last chunk
/// may be shorter). `emit` answers false when nobody reads any more, and the rest is not
/// evaluated. Returns how many efforts were written.
pub fn csv_answer_in_chunks(
    batch: Batch<'_>,
    chunk_bytes: usize,
    mut emit: impl FnMut(String) -> bool,
) -> usize {
    // A chunk is cut after the row that passes `chunk_bytes`, so it holds up to one row more.
    let capacity = |rows_left: usize| {
        (64 + rows_left.saturating_mul(CSV_ROW_BYTES)).min(chunk_bytes.saturating_add(1024))
    };
    let mut text = String::with_capacity(capacity(batch.len()));
    write_csv_header(&mut text);
    let mut efforts = 0;
    let points = batch.len();
    for (index, (point, outcome)) in batch.answers().enumerate() {
        efforts += efforts_in(&outcome);
        write_csv_rows(&mut text, index, &point, &outcome);
        if text.len() >= chunk_bytes {
            let next = String::with_capacity(capacity(points - index - 1));
            if !emit(std::mem::replace(&mut text, next)) {
                return efforts;
            }
        }
    }
    if !text.is_empty() {
        emit(text);
    }
    efforts
}

/// How many efforts an answer holds: 1 for a muscle, one per member for a group, 0 for a point
/// without an answer (what the service's effort counter counts).
pub fn efforts_in(outcome: &PointOutcome) -> usize {
    match outcome {
        Ok(EffortResponse::One(_)) => 1,
        Ok(EffortResponse::Group(group)) => group.results.len(),
        Err(_) => 0,
    }
}

/// A batch ready to answer: its dataset (found once), its settings and its points.
pub struct Batch<'a> {
    dataset: Arc<Dataset>,
    settings: BatchSettings,
    points: Vec<BatchPoint<'a>>,
    /// The dataset's FE model, for a `method=fe` batch.
    fe: Option<FeModel>,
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
            fe: None,
        })
    }

    /// The batch with the FE model its `method=fe` points are answered from (found in `cache`:
    /// 422 without a model, [`AppError::Warming`] while it builds); other methods unchanged.
    pub fn with_fe_cache(mut self, cache: &SegmentsCache) -> Result<Self, AppError> {
        if self.settings.method == Method::Fe {
            self.fe = Some(fe_model(Arc::clone(&self.dataset), cache)?);
        }
        Ok(self)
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
    /// renders each answer as it comes rather than holding all of them). A `method=fe` batch is
    /// answered [`FE_CHUNK_POINTS`] points at a time, split over the machine's cores: a pose
    /// solve per point (microseconds each) is the whole cost there, and the points are
    /// independent. The fits answer on the calling thread: a point costs less than a hand-off.
    pub fn answers(self) -> impl Iterator<Item = (BatchPoint<'a>, PointOutcome)> {
        let Batch {
            dataset,
            settings,
            points,
            fe,
        } = self;
        let threads = match fe {
            Some(_) => std::thread::available_parallelism().map_or(1, |n| n.get()),
            None => 1,
        };
        let mut points = points.into_iter();
        std::iter::from_fn(move || {
            let chunk: Vec<BatchPoint<'a>> = points.by_ref().take(FE_CHUNK_POINTS).collect();
            (!chunk.is_empty())
                .then(|| answer_chunk(&dataset, fe.as_ref(), &settings, chunk, threads))
        })
        .flatten()
    }
}

/// Points of a `method=fe` batch answered together (split over the cores) before the writer
/// renders them: about 10 ms of pose solves per core, and a bounded amount held at once.
pub const FE_CHUNK_POINTS: usize = 4096;

/// `chunk`'s answers in its order, on `threads` scoped threads (the calling one alone for 1).
fn answer_chunk<'a>(
    dataset: &Dataset,
    fe: Option<&FeModel>,
    settings: &BatchSettings,
    chunk: Vec<BatchPoint<'a>>,
    threads: usize,
) -> Vec<(BatchPoint<'a>, PointOutcome)> {
    let answer_all = |part: Vec<BatchPoint<'a>>| -> Vec<(BatchPoint<'a>, PointOutcome)> {
        part.into_iter()
            .map(|mut point| {
                let outcome = answer(dataset, fe, settings, &mut point);
                (point, outcome)
            })
            .collect()
    };
    if threads <= 1 || chunk.len() < 2 * threads {
        return answer_all(chunk);
    }
    let per_thread = chunk.len().div_ceil(threads);
    let mut parts: Vec<Vec<BatchPoint<'a>>> = Vec::with_capacity(threads);
    let mut rest = chunk.into_iter();
    loop {
        let part: Vec<BatchPoint<'a>> = rest.by_ref().take(per_thread).collect();
        if part.is_empty() {
            break;
        }
        parts.push(part);
    }
    std::thread::scope(|scope| {
        let workers: Vec<_> = parts
            .into_iter()
            .map(|part| scope.spawn(|| answer_all(part)))
            .collect();
        workers
            .into_iter()
            .flat_map(|worker| {
                worker
                    .join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            })
            .collect()
    })
}

/// One point's answer: its reading problem if it had one, else `/effort`'s validation and
/// evaluation of the same question.
fn answer(
    dataset: &Dataset,
    fe: Option<&FeModel>,
    settings: &BatchSettings,
    point: &mut BatchPoint<'_>,
) -> PointOutcome {
    if let Some(problem) = point.problem.take() {
        return Err(*problem);
    }
    let request = point.effort_input(settings)?.validate()?;
    if request.query.method == Method::Fe {
        return fe_evaluate_on(fe, &request);
    }
    evaluate_on(dataset, &request)
}

/// `app::fe_effort::evaluate_fe` on a model already found.
fn fe_evaluate_on(fe: Option<&FeModel>, request: &EffortRequest) -> PointOutcome {
    let fe = fe
        .ok_or_else(|| AppError::internal("a method=fe batch was answered without its FE model"))?;
    match request.selection {
        MuscleSelection::One(muscle) => Ok(EffortResponse::One(fe.effort(muscle, &request.query)?)),
        group => Ok(EffortResponse::Group(EffortGroup {
            results: fe.efforts(group, &request.query)?,
        })),
    }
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
