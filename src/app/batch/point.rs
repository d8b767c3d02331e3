//! One point of a batch as the readers leave it, the settings every point shares, and what a
//! point is answered with — the types the readers, the evaluation and the writers of
//! `app::batch` share (so that none of them imports another).
//!
//! Depends on: `app::effort` (the single-query input a point becomes), `app::error` and
//! `dataset` (the evaluation method).

use std::borrow::Cow;

use crate::app::effort::{EffortInput, EffortResponse};
use crate::app::error::AppError;
use crate::dataset::{Method, MuscleMask, Sharing};

/// Most points one batch may hold; a larger batch is refused whole (413 at the HTTP edge).
pub const MAX_POINTS: usize = 100_000;

/// Request-body bytes allowed per point: the HTTP edge sizes the batch route's body limit as
/// [`MAX_POINTS`] × this. A point written compactly takes 50–120 bytes
/// (`{"muscle":"lateral_triceps","flexion_deg":61.2345,"mass_kg":12.5,"id":"trial-3/frame-00123"},`
/// is 93), so 320 leaves room for indentation and long ids, while a batch of more than
/// [`MAX_POINTS`] compact points still fits and is refused with the point limit rather than
/// the byte limit.
pub const BODY_BYTES_PER_POINT: usize = 320;

/// The default body limit of the batch route: 32 000 000 bytes.
pub const BATCH_BODY_LIMIT_BYTES: usize = MAX_POINTS * BODY_BYTES_PER_POINT;

/// The field names a point may have, in the order the CSV writer and the docs list them.
pub const POINT_FIELDS: [&str; 6] = ["muscle", "angle", "flexion_deg", "load", "mass_kg", "id"];

/// What every point of a batch is evaluated with (the `/effort` parameters that are not the
/// point's own).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchSettings {
    /// Dataset id; `None` for the default one.
    pub dataset: Option<String>,
    pub method: Method,
    pub include_forearm: bool,
    pub extrapolate: bool,
    pub sharing: Sharing,
    pub without: MuscleMask,
}

/// The settings as one source gives them (the query string, a JSON body, command-line flags):
/// each `None` when that source does not say.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SettingsGiven {
    pub dataset: Option<String>,
    pub method: Option<Method>,
    pub include_forearm: Option<bool>,
    pub extrapolate: Option<bool>,
    pub sharing: Option<Sharing>,
    pub without: Option<MuscleMask>,
}

impl SettingsGiven {
    /// The settings of two sources (the query string and the body): each given by one of them,
    /// or by both alike (a client may well repeat one), defaults as on `/effort` (the default
    /// dataset, `curve`, forearm included, no extrapolation). Given differently, nobody can
    /// tell which is meant: the batch is refused.
    pub fn merge(self, other: SettingsGiven) -> Result<BatchSettings, AppError> {
        fn one<T: PartialEq>(
            name: &str,
            a: Option<T>,
            b: Option<T>,
        ) -> Result<Option<T>, AppError> {
            match (a, b) {
                (Some(a), Some(b)) if a != b => Err(AppError::malformed(
                    name,
                    format!("'{name}' is given differently in the query string and in the body"),
                )),
                (a, b) => Ok(a.or(b)),
            }
        }
        Ok(BatchSettings {
            dataset: one("dataset", self.dataset, other.dataset)?,
            method: one("method", self.method, other.method)?.unwrap_or_default(),
            include_forearm: one(
                "include_forearm",
                self.include_forearm,
                other.include_forearm,
            )?
            .unwrap_or(true),
            extrapolate: one("extrapolate", self.extrapolate, other.extrapolate)?.unwrap_or(false),
            sharing: one("sharing", self.sharing, other.sharing)?.unwrap_or_default(),
            without: one("without", self.without, other.without)?.unwrap_or_default(),
        })
    }
}

/// One point of a batch, read but not yet checked. Text borrows from the request body unless
/// it had to be unescaped.
#[derive(Debug, Default)]
pub struct BatchPoint<'a> {
    /// Muscle id, alias or group, as given.
    pub muscle: Option<Cow<'a, str>>,
    /// Aperture in degrees (180 = extended); exactly one of this and `flexion_deg`.
    pub angle_deg: Option<f64>,
    /// Flexion in degrees (0 = extended, OpenSim's `r_elbow_flex`).
    pub flexion_deg: Option<f64>,
    /// External wrist load in N; exactly one of this and `mass_kg`.
    pub load_n: Option<f64>,
    pub mass_kg: Option<f64>,
    /// The client's name for the point, echoed in its answer.
    pub id: Option<Cow<'a, str>>,
    /// What the reader could not read (a field of the wrong type, an unknown field, a cell that
    /// is not a number): the point's answer, whatever else it holds. Boxed: rare, and large.
    pub problem: Option<Box<AppError>>,
}

impl BatchPoint<'_> {
    /// Keeps the first problem met while reading.
    pub fn note_problem(&mut self, problem: AppError) {
        if self.problem.is_none() {
            self.problem = Some(Box::new(problem));
        }
    }

    /// The point as the single effort question `/effort` would be asked, given `settings` (the
    /// dataset is left out: the batch has found it once for all its points).
    pub fn effort_input(&self, settings: &BatchSettings) -> Result<EffortInput<'_>, AppError> {
        let muscle = self
            .muscle
            .as_deref()
            .ok_or_else(|| AppError::malformed("muscle", "'muscle' is required in every point"))?;
        Ok(EffortInput {
            muscle,
            // `/effort`'s own rule turns flexion into aperture (`app::effort::aperture_of`).
            angle_deg: self.angle_deg,
            flexion_deg: self.flexion_deg,
            load_n: self.load_n,
            mass_kg: self.mass_kg,
            dataset: None,
            method: settings.method,
            include_forearm: settings.include_forearm,
            extrapolate: settings.extrapolate,
            sharing: settings.sharing,
            without: settings.without,
        })
    }
}

/// What one point is answered with: `/effort`'s answer for it, or why it has none.
pub type PointOutcome = Result<EffortResponse, AppError>;
