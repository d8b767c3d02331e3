//! `/datasets…`: what datasets exist, their sweep tables (JSON or CSV) and their fits.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use axum::extract::{Path, RawQuery, State};
use axum::http::{header, HeaderMap, HeaderValue};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;
use utoipa::{IntoParams, ToSchema};

use crate::app::datasets::{coefficients_of, Coefficients};
use crate::dataset::{BalanceRow, Dataset, DatasetInfo, SweepRow};
use crate::http::error::{ApiError, Problem};
use crate::http::negotiate;
use crate::http::params::QueryParams;
use crate::http::state::AppState;
use crate::muscles::Muscle;

/// All datasets and the default one.
#[derive(Debug, Serialize, ToSchema)]
pub struct DatasetList {
    /// The dataset `/effort` uses when none is named.
    pub default: Option<String>,
    pub datasets: Vec<DatasetInfo>,
}

/// List datasets
#[utoipa::path(get, path = "/datasets", tag = "datasets",
    responses((status = 200, description = "Every loaded dataset", body = DatasetList)))]
pub async fn list_datasets(State(state): State<AppState>) -> Json<DatasetList> {
    Json(DatasetList {
        default: state.registry.default_dataset().map(|d| d.id().to_string()),
        datasets: state
            .registry
            .all()
            .iter()
            .map(|d| d.info.clone())
            .collect(),
    })
}

/// One dataset's summary plus how its curves were fitted.
#[derive(Debug, Serialize, ToSchema)]
pub struct DatasetDetail {
    #[serde(flatten)]
    pub info: DatasetInfo,
    /// Degree of each muscle's Eq. 4 curve.
    pub curve_degrees: BTreeMap<Muscle, usize>,
    /// Number of rows in the sweep table.
    pub rows: usize,
}

/// Describe a dataset
#[utoipa::path(get, path = "/datasets/{id}", tag = "datasets",
    params(("id" = String, Path, description = "Dataset id", example = "paper")),
    responses(
        (status = 200, description = "The dataset", body = DatasetDetail),
        (status = 404, description = "Unknown dataset; `valid` lists the ids", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_dataset(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<DatasetDetail>, ApiError> {
    let dataset = state.dataset(Some(&id))?;
    Ok(Json(DatasetDetail {
        info: dataset.info.clone(),
        curve_degrees: dataset
            .fits
            .iter()
            .map(|(m, f)| (*m, f.curve.degree))
            .collect(),
        rows: dataset.rows.len(),
    }))
}

/// The sweep table: one row per angle, load case and muscle, and the statics of every solve.
#[derive(Debug, Serialize, ToSchema)]
pub struct Sweep {
    pub dataset: String,
    pub rows: Vec<SweepRow>,
    /// Statics of every solve (absent for the paper's dataset, which does not publish it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub balance: Option<Vec<BalanceRow>>,
}

/// Query parameters of `/datasets/{id}/sweep`.
#[derive(Debug, IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)]
pub struct SweepParams {
    /// `json` or `csv`; overrides the Accept header.
    #[param(inline)]
    format: Option<SweepFormat>,
}

#[derive(Debug, Clone, Copy, PartialEq, ToSchema)]
#[allow(dead_code, non_camel_case_types)]
pub enum SweepFormat {
    json,
    csv,
}

/// A dataset's sweep table
///
/// One row per angle, load case and muscle: force at the reference load, whole muscle length
/// and moment arm. JSON by default; CSV with `Accept: text/csv` or `?format=csv`.
#[utoipa::path(get, path = "/datasets/{id}/sweep", tag = "datasets",
    params(("id" = String, Path, description = "Dataset id", example = "paper"), SweepParams),
    responses(
        (status = 200, description = "The sweep table", content(
            (Sweep = "application/json"),
            (String = "text/csv", example = "angle_deg,load_case,muscle,force_n,length_mm,moment_arm_mm,gravity_n,per_newton\n44,flexors,long_biceps,244,373,,17.15,1.627\n"),
        )),
        (status = 400, description = "Unknown parameter or format", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "Unknown dataset", body = Problem, content_type = "application/problem+json"),
        (status = 406, description = "Without `format`, an Accept header that allows neither JSON nor CSV", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_sweep(
    State(state): State<AppState>,
    Path(id): Path<String>,
    RawQuery(raw): RawQuery,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    let params = QueryParams::parse(raw.as_deref(), &["format"])?;
    let format = params.choice("format", &["json", "csv"])?;
    let dataset = state.dataset(Some(&id))?;
    let wants_csv = match format {
        Some(f) => f == "csv",
        None => negotiate::choose(&headers, &[JSON, CSV])? == CSV,
    };
    if wants_csv {
        let mut response = sweep_csv(&dataset).into_response();
        response.headers_mut().insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/csv; charset=utf-8"),
        );
        return Ok(response);
    }
    Ok(Json(Sweep {
        dataset: dataset.id().to_string(),
        rows: dataset.rows.clone(),
        balance: dataset.balance.clone(),
    })
    .into_response())
}

/// The two media types of the table routes (this one and `POST /effort/batch`), JSON first:
/// the default.
pub(crate) const JSON: &str = "application/json";
pub(crate) const CSV: &str = "text/csv";

fn sweep_csv(dataset: &Dataset) -> String {
    let mut out = String::from(
        "angle_deg,load_case,muscle,force_n,length_mm,moment_arm_mm,gravity_n,per_newton\n",
    );
    for r in &dataset.rows {
        let arm = r.moment_arm_mm.map(|v| v.to_string()).unwrap_or_default();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{}",
            r.angle_deg,
            r.load_case,
            r.muscle,
            r.force_n,
            r.length_mm,
            arm,
            r.gravity_n,
            r.per_newton
        );
    }
    out
}

/// A dataset's fitted curves and surfaces
#[utoipa::path(get, path = "/datasets/{id}/coefficients", tag = "datasets",
    params(("id" = String, Path, description = "Dataset id", example = "paper")),
    responses(
        (status = 200, description = "Curves (Eq. 4) and surfaces (Eq. 12) with their statistics", body = Coefficients),
        (status = 404, description = "Unknown dataset", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_coefficients(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Coefficients>, ApiError> {
    let dataset = state.dataset(Some(&id))?;
    Ok(Json(coefficients_of(&dataset)))
}
