//! The effort use case — `GET /effort` and `elbow-effort effort`: an [`EffortInput`] as either
//! edge has it once its text or flags are read, validated into an [`EffortRequest`], evaluated
//! against the dataset registry into an [`EffortResponse`]. Every rule and every message lives
//! here, so the two edges refuse the same inputs in the same words.
//!
//! Depends on: `dataset` (queries, the load model's g, the registry), `muscles`,
//! `app::datasets` (finding the dataset) and `app::error`.

use serde::Serialize;
use utoipa::ToSchema;

use crate::app::datasets::dataset;
use crate::app::error::AppError;
use crate::dataset::load_model::STANDARD_GRAVITY_M_S2;
use crate::dataset::query::MAX_MASS_KG;
use crate::dataset::{DatasetRegistry, Effort, EffortQuery, Method};
use crate::muscles::MuscleSelection;

/// An effort question as the edges read it: the text and numbers given, not yet checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EffortInput<'a> {
    /// Muscle id, alias, or group.
    pub muscle: &'a str,
    /// Aperture angle in degrees.
    pub angle_deg: f64,
    /// External wrist load in N; exactly one of `load_n` and `mass_kg`.
    pub load_n: Option<f64>,
    /// The load as a mass in kg held at the wrist.
    pub mass_kg: Option<f64>,
    /// Dataset id; `None` for the default.
    pub dataset: Option<&'a str>,
    pub method: Method,
    pub include_forearm: bool,
    pub extrapolate: bool,
}

/// A validated effort request.
#[derive(Debug, Clone)]
pub struct EffortRequest {
    pub selection: MuscleSelection,
    pub dataset: Option<String>,
    pub query: EffortQuery,
}

/// One muscle's effort, or a group's.
#[derive(Debug, Serialize, ToSchema)]
#[serde(untagged)]
pub enum EffortResponse {
    One(Effort),
    Group(EffortGroup),
}

/// The efforts of every muscle of a group that the dataset has.
#[derive(Debug, Serialize, ToSchema)]
pub struct EffortGroup {
    pub results: Vec<Effort>,
}

/// The evaluation method named `name`.
pub fn parse_method(name: &str) -> Result<Method, AppError> {
    Method::parse(name).ok_or_else(|| AppError::Malformed {
        parameter: "method".into(),
        detail: format!(
            "query parameter 'method' must be one of {}, got '{name}'",
            Method::NAMES.join(", ")
        ),
        valid: Some(Method::NAMES.iter().map(|s| s.to_string()).collect()),
    })
}

impl EffortInput<'_> {
    /// Checks the input: the load given once and in range, a known muscle, a physical angle.
    pub fn validate(&self) -> Result<EffortRequest, AppError> {
        not_empty("muscle", self.muscle)?;
        if let Some(dataset) = self.dataset {
            not_empty("dataset", dataset)?;
        }
        let load_n = match (self.load_n, self.mass_kg) {
            (Some(_), Some(_)) => {
                return Err(AppError::malformed(
                    "load",
                    "give either load or mass_kg, not both",
                ))
            }
            (None, None) => {
                return Err(AppError::malformed(
                    "load",
                    "query parameter 'load' (or 'mass_kg') is required",
                ))
            }
            (Some(load), None) => load,
            (None, Some(mass)) => {
                if !(mass.is_finite() && (0.0..=MAX_MASS_KG).contains(&mass)) {
                    return Err(AppError::out_of_range(
                        "mass_kg",
                        format!(
                            "mass_kg must be a finite number between 0 and {MAX_MASS_KG}, got {mass}"
                        ),
                    ));
                }
                mass * STANDARD_GRAVITY_M_S2
            }
        };
        let selection = parse_selection(self.muscle)?;
        let query = EffortQuery {
            angle_deg: self.angle_deg,
            load_n,
            method: self.method,
            include_forearm: self.include_forearm,
            extrapolate: self.extrapolate,
        };
        query.validate()?;
        Ok(EffortRequest {
            selection,
            dataset: self.dataset.map(str::to_string),
            query,
        })
    }
}

/// The muscle, group or alias named `name`; an unknown name lists the accepted ones.
pub fn parse_selection(name: &str) -> Result<MuscleSelection, AppError> {
    MuscleSelection::parse(name).map_err(|e| {
        AppError::not_found(
            "muscle",
            e.to_string(),
            MuscleSelection::accepted_names()
                .into_iter()
                .map(String::from)
                .collect(),
        )
    })
}

/// An empty value is never what anyone means (the HTTP edge refuses it while parsing; the
/// command line reaches this).
fn not_empty(parameter: &str, value: &str) -> Result<(), AppError> {
    if value.is_empty() {
        return Err(AppError::malformed(
            parameter,
            format!("query parameter '{parameter}' is empty"),
        ));
    }
    Ok(())
}

/// Answers a validated request from the registry.
pub fn evaluate(
    registry: &DatasetRegistry,
    request: &EffortRequest,
) -> Result<EffortResponse, AppError> {
    let dataset = dataset(registry, request.dataset.as_deref())?;
    let mut results = dataset.efforts(request.selection, &request.query)?;
    if request.selection.is_single() {
        if let Some(one) = results.pop() {
            return Ok(EffortResponse::One(one));
        }
    }
    Ok(EffortResponse::Group(EffortGroup { results }))
}
