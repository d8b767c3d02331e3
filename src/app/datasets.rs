//! Finding a dataset, and its fits as data: the coefficients `GET /datasets/{id}/coefficients`
//! and `fit --json` answer, and the curves `fit` lays out as the paper's Table 3.
//!
//! Depends on: `dataset`, `muscles` and `app::error`.

use std::collections::BTreeMap;
use std::sync::Arc;

use serde::Serialize;
use utoipa::ToSchema;

use crate::app::error::AppError;
use crate::dataset::{Dataset, DatasetRegistry, MuscleFit};
use crate::muscles::Muscle;

/// The named dataset, or the default one; not found lists the ids that exist.
pub fn dataset(registry: &DatasetRegistry, id: Option<&str>) -> Result<Arc<Dataset>, AppError> {
    match id {
        Some(id) => registry.get(id).ok_or_else(|| {
            AppError::not_found("dataset", format!("unknown dataset '{id}'"), registry.ids())
        }),
        None => registry
            .default_dataset()
            .ok_or_else(|| AppError::NotReady("no dataset is loaded yet; retry shortly".into())),
    }
}

/// Eq. 4 curve of one muscle with MATLAB-style statistics.
#[derive(Debug, Serialize, ToSchema)]
pub struct CurveCoefficients {
    pub degree: usize,
    /// a0, a1, … of Σ a_i α^i, α in degrees, full f64 precision.
    pub coefficients: Vec<f64>,
    /// 95% bounds of every coefficient (Student t, n − p degrees of freedom).
    pub ci95: Vec<[f64; 2]>,
    pub sse: f64,
    pub r2: f64,
    pub adj_r2: f64,
    pub rmse: f64,
    pub n: usize,
}

/// Eq. 12 surface of one muscle, f(α, W), α in degrees and W the equivalent wrist load in N.
#[derive(Debug, Serialize, ToSchema)]
pub struct SurfaceCoefficients {
    /// Term names in the order of `coefficients`: p00, p10, p01, p11, p20, p21, p30, p31, p40.
    pub terms: Vec<String>,
    pub coefficients: Vec<f64>,
    pub ci95: Vec<[f64; 2]>,
    pub sse: f64,
    pub r2: f64,
    pub adj_r2: f64,
    pub rmse: f64,
    pub n: usize,
    /// Range of W (N) the surface was fitted over.
    #[schema(min_items = 2, max_items = 2)]
    pub load_range_n: [f64; 2],
}

#[derive(Debug, Serialize, ToSchema)]
pub struct MuscleCoefficients {
    pub curve: CurveCoefficients,
    pub surface: SurfaceCoefficients,
}

/// Every muscle's fits: its Eq. 4 curve and Eq. 12 surface, coefficients of α in degrees.
#[derive(Debug, Serialize, ToSchema)]
pub struct Coefficients {
    pub dataset: String,
    /// The equivalent wrist load W (N) the curves are at.
    pub reference_load_n: f64,
    pub muscles: BTreeMap<Muscle, MuscleCoefficients>,
}

/// Every muscle's curve and surface coefficients with their statistics.
pub fn coefficients_of(dataset: &Dataset) -> Coefficients {
    Coefficients {
        dataset: dataset.id().to_string(),
        reference_load_n: dataset.info.load_model.reference_load_n,
        muscles: dataset
            .fits
            .iter()
            .map(|(m, fit)| {
                (
                    *m,
                    muscle_coefficients(fit, dataset.info.surface_load_range_n),
                )
            })
            .collect(),
    }
}

fn muscle_coefficients(fit: &MuscleFit, load_range_n: [f64; 2]) -> MuscleCoefficients {
    let c = &fit.curve;
    let s = &fit.surface;
    MuscleCoefficients {
        curve: CurveCoefficients {
            degree: c.degree,
            coefficients: c.coefficients.clone(),
            ci95: c.ci95.clone(),
            sse: c.statistics.sse,
            r2: c.statistics.r2,
            adj_r2: c.statistics.adj_r2,
            rmse: c.statistics.rmse,
            n: c.statistics.n,
        },
        surface: SurfaceCoefficients {
            terms: s.term_names(),
            coefficients: s.coefficients.clone(),
            ci95: s.ci95.clone(),
            sse: s.statistics.sse,
            r2: s.statistics.r2,
            adj_r2: s.statistics.adj_r2,
            rmse: s.statistics.rmse,
            n: s.statistics.n,
            load_range_n,
        },
    }
}
