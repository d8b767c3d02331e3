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
use crate::dataset::query::{MAX_ANGLE_DEG, MAX_MASS_KG, MIN_ANGLE_DEG};
use crate::dataset::{DatasetRegistry, Effort, EffortQuery, Method, MuscleMask, Sharing};
use crate::muscles::MuscleSelection;

/// An effort question as the edges read it: the text and numbers given, not yet checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EffortInput<'a> {
    /// Muscle id, alias, or group.
    pub muscle: &'a str,
    /// Aperture angle in degrees; exactly one of `angle_deg` and `flexion_deg`.
    pub angle_deg: Option<f64>,
    /// OpenSim's flexion angle in degrees (0 = extended): the aperture is 180 − flexion.
    pub flexion_deg: Option<f64>,
    /// External wrist load in N; exactly one of `load_n` and `mass_kg`.
    pub load_n: Option<f64>,
    /// The load as a mass in kg held at the wrist.
    pub mass_kg: Option<f64>,
    /// Dataset id; `None` for the default.
    pub dataset: Option<&'a str>,
    pub method: Method,
    pub include_forearm: bool,
    pub extrapolate: bool,
    /// How the moment is shared among the group's muscles.
    pub sharing: Sharing,
    /// Muscles left out of the sharing (`rigid` and `static_optimization` only).
    pub without: MuscleMask,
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
// One muscle is the common answer, and the batch makes 100 000 of them: boxing it to shrink the
// enum would cost an allocation each.
#[allow(clippy::large_enum_variant)]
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

/// The sharing criterion named `name`.
pub fn parse_sharing(name: &str) -> Result<Sharing, AppError> {
    Sharing::parse(name).ok_or_else(|| AppError::Malformed {
        parameter: "sharing".into(),
        detail: format!(
            "query parameter 'sharing' must be one of {}, got '{name}'",
            Sharing::NAMES.join(", ")
        ),
        valid: Some(Sharing::NAMES.iter().map(|s| s.to_string()).collect()),
    })
}

/// The muscles a `without` list names (ids or aliases, comma-separated); an unknown name is
/// not found, listing the muscle ids.
pub fn parse_without(text: &str) -> Result<MuscleMask, AppError> {
    MuscleMask::parse(text).map_err(|name| {
        AppError::not_found(
            "without",
            format!(
                "without: unknown muscle '{name}' (give muscle ids or aliases, comma-separated)"
            ),
            crate::muscles::Muscle::ALL
                .iter()
                .map(|m| m.id().to_string())
                .collect(),
        )
    })
}

impl EffortInput<'_> {
    /// Checks the input: the load given once and in range, a known muscle, a physical angle.
    pub fn validate(&self) -> Result<EffortRequest, AppError> {
        not_empty("muscle", self.muscle)?;
        if let Some(dataset) = self.dataset {
            not_empty("dataset", dataset)?;
        }
        let angle_deg = aperture_of(self.angle_deg, self.flexion_deg)?;
        let load_n = load_of(self.load_n, self.mass_kg)?;
        let selection = parse_selection(self.muscle)?;
        let query = EffortQuery {
            angle_deg,
            load_n,
            method: self.method,
            include_forearm: self.include_forearm,
            extrapolate: self.extrapolate,
            sharing: self.sharing,
            without: self.without,
        };
        query.validate()?;
        Ok(EffortRequest {
            selection,
            dataset: self.dataset.map(str::to_string),
            query,
        })
    }
}

/// The aperture of an angle given either way: `angle` (aperture) or `flexion_deg`
/// (180 − aperture), exactly one of them. Every use case that takes an angle reads it here, so
/// every edge refuses the same pairs in the same words.
pub fn aperture_of(angle_deg: Option<f64>, flexion_deg: Option<f64>) -> Result<f64, AppError> {
    match (angle_deg, flexion_deg) {
        (Some(_), Some(_)) => Err(AppError::malformed(
            "angle",
            "give either angle or flexion_deg, not both",
        )),
        (None, None) => Err(AppError::malformed(
            "angle",
            "query parameter 'angle' (or 'flexion_deg') is required",
        )),
        (Some(angle), None) => Ok(angle),
        (None, Some(flexion)) => {
            if !(flexion.is_finite() && (MIN_ANGLE_DEG..=MAX_ANGLE_DEG).contains(&flexion)) {
                return Err(AppError::out_of_range(
                    "flexion_deg",
                    format!(
                        "flexion_deg must be a finite number of degrees between {MIN_ANGLE_DEG} and {MAX_ANGLE_DEG}, got {flexion}"
                    ),
                ));
            }
            Ok(MAX_ANGLE_DEG - flexion)
        }
    }
}

/// The wrist load in N of a load given either way — `load` in N or `mass_kg` — exactly one of
/// them (the mass in range; the load's range is
/// [`validate_load`](crate::dataset::query::validate_load)'s).
pub fn load_of(load_n: Option<f64>, mass_kg: Option<f64>) -> Result<f64, AppError> {
    let load_n = match (load_n, mass_kg) {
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
    Ok(load_n)
}

/// The muscle, group or alias `muscle` names; not found lists every accepted name.
pub fn parse_selection(muscle: &str) -> Result<MuscleSelection, AppError> {
    not_empty("muscle", muscle)?;
    MuscleSelection::parse(muscle).map_err(|e| {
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
pub fn not_empty(parameter: &str, value: &str) -> Result<(), AppError> {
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
