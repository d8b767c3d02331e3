//! Datasets: a sweep table (force, length, moment arm per angle and muscle) together with the
//! curves (Eq. 4) and surfaces (Eq. 12) fitted to it, and the linear load response that turns
//! them into efforts for any load.
//!
//! Every muscle's force is linear in the external wrist load w (the FE model is linear, and the
//! paper's Eq. 8 says the same): F(α, w) = F_g(α) + w·F_u(α), with F_g the force the forearm's
//! own weight demands and F_u the force per newton at the wrist. FE sweeps solve the two
//! separately; for the paper's table, F_u = F₁₅₀/150 and F_g = ±W_s'·F_u (Eq. 10–11). Both
//! columns are fitted once ([`CurveFamily`]), which gives every load its exact fit and band.
//!
//! The paper's own Table 2 is one dataset (`paper`); FE sweeps and job-made sweeps are others.
//! Depends on: `fit`, `muscles`, and for the FE sweeps `sweep` and `model`; knows nothing of
//! HTTP or async.

pub mod fe;
pub mod forms;
pub mod geometry;
pub mod load_model;
pub mod paper;
pub mod query;
pub mod registry;
pub mod segments_cache;
pub mod sharing;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::fit::{CurveFamily, FitError, PolynomialCurve, PolynomialSurface, EQ12_TERMS};
use crate::muscles::{Muscle, MuscleGroup};

pub use geometry::Geometry;
pub use load_model::LoadModel;
pub use query::{Effort, EffortQuery, Method, QueryError};
pub use registry::DatasetRegistry;
pub use segments_cache::{SegmentsCache, SegmentsSpec};
pub use sharing::{MuscleMask, Sharing};

/// Where a dataset's numbers came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum DatasetKind {
    /// Transcribed from the paper's tables.
    Paper,
    /// Our FE sweep of the default model.
    Fe,
    /// A sweep made by a background job.
    Job,
}

/// Equivalent wrist loads W (N) on which every surface is fitted: 0…1000 N every 50 N.
pub const SURFACE_LOAD_STEP_N: f64 = 50.0;
pub const SURFACE_MAX_LOAD_N: f64 = 1000.0;

/// One muscle's column of a sweep, as a builder receives it.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleSeries {
    pub muscle: Muscle,
    /// Force at the dataset's reference load case (the sweep table's force), one per angle.
    pub force_n: Vec<f64>,
    /// F_g: force with no external load, from the forearm's weight alone.
    pub gravity_n: Vec<f64>,
    /// F_u: force per newton of external wrist load.
    pub per_newton: Vec<f64>,
    pub length_mm: Vec<f64>,
    /// dL/dα in mm per rad, when the geometry is known.
    pub moment_arm_mm: Option<Vec<f64>>,
    /// Degree of the Eq. 4 curves.
    pub curve_degree: usize,
}

impl MuscleSeries {
    /// A column of forces at the equivalent wrist load W_ref (the paper's Table 2), read through
    /// the paper's load model: F_u = F/W_ref, F_g = ±W_s'·F_u (+ for flexors, − for extensors).
    pub fn from_reference_forces(
        muscle: Muscle,
        force_n: Vec<f64>,
        length_mm: Vec<f64>,
        curve_degree: usize,
        load_model: &LoadModel,
    ) -> Self {
        let forearm = load_model.wrist_equivalent_n(0.0, muscle.group(), true);
        let per_newton: Vec<f64> = force_n
            .iter()
            .map(|f| f / load_model.reference_load_n)
            .collect();
        let gravity_n = per_newton.iter().map(|u| forearm * u).collect();
        Self {
            muscle,
            force_n,
            gravity_n,
            per_newton,
            length_mm,
            moment_arm_mm: None,
            curve_degree,
        }
    }
}

/// One solve's statics: the external moment about the elbow axis (flexing positive: what the
/// muscles and the joint must supply against the load and the forearm's weight) and who
/// carries it; FE solves add the joint reaction, wrist displacement and rotation, and peak
/// stresses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct BalanceRow {
    pub angle_deg: f64,
    pub load_case: MuscleGroup,
    pub external_moment_nmm: f64,
    /// Σ F_i·r_i.
    pub muscle_moment_nmm: f64,
    pub joint_moment_nmm: f64,
    /// Force the humerus applies to the forearm through the joint, N (world frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_reaction_n: Option<[f64; 3]>,
    /// Displacement of the wrist point, mm (world frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wrist_displacement_mm: Option<[f64; 3]>,
    /// The wrist's rotation about the elbow axis beyond the rigid pose, degrees, positive when
    /// the deformation opens the elbow (docs/MODEL.md, "Wrist rotation").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wrist_rotation_deg: Option<f64>,
    /// Largest nodal von Mises stress per body, MPa: the larger of its bone's and its
    /// cartilage's, each averaged over its own elements (`stresses` has both).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_von_mises_mpa: Option<BTreeMap<String, f64>>,
    /// Peak von Mises stresses per body and tissue, overall and away from the spider patches.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stresses: Option<Vec<TissueStress>>,
}

/// Tissue of a `TissueStress`: bone or cartilage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum StressTissue {
    Bone,
    Cartilage,
}

/// Peak von Mises stresses of one body's tissue in one FE solve. The nodal values behind them
/// are averaged over this body's elements of this tissue only, never across bone and cartilage
/// or across two bones at a node they share.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct TissueStress {
    /// `humerus`, `ulna` or `radius`.
    pub body: String,
    pub tissue: StressTissue,
    /// Largest nodal von Mises stress, MPa.
    pub max_von_mises_mpa: f64,
    /// The same over the elements more than 2h (twice the mesh size) from every RBE2 spider
    /// node, where the rigid patches' stress concentrations have died down; null when no
    /// element of the tissue is that far.
    pub max_von_mises_away_from_spiders_mpa: Option<f64>,
}

/// Everything needed to build a dataset.
#[derive(Debug, Clone)]
pub struct DatasetSpec {
    pub id: String,
    pub title: String,
    pub kind: DatasetKind,
    pub source: String,
    pub load_model: LoadModel,
    pub angles_deg: Vec<f64>,
    pub series: Vec<MuscleSeries>,
    pub balance: Option<Vec<BalanceRow>>,
    pub model_hash: Option<String>,
}

/// A row of the sweep table: one muscle at one angle in one load case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SweepRow {
    pub angle_deg: f64,
    pub load_case: MuscleGroup,
    pub muscle: Muscle,
    pub force_n: f64,
    pub length_mm: f64,
    pub moment_arm_mm: Option<f64>,
    /// The part of `force_n` due to the forearm's weight, N (for the paper's table, Eq. 10's
    /// ±W_s'·F/150).
    pub gravity_n: f64,
    /// Force per newton of external wrist load, N/N.
    pub per_newton: f64,
}

/// A muscle's fits: the published curve of the table's forces, the load response, the surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MuscleFit {
    /// Eq. 4 fitted to the sweep table's forces (comparable with the paper's Table 3).
    pub curve: PolynomialCurve,
    /// Columns [F_g, F_u] fitted together: effort(α, w) = F_g(α) + w·F_u(α).
    pub response: CurveFamily,
    /// Eq. 12 in the equivalent wrist load W, fitted to samples W·F_u(α).
    pub surface: PolynomialSurface,
}

/// Summary of a dataset, as `/datasets` lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct DatasetInfo {
    pub id: String,
    pub title: String,
    pub kind: DatasetKind,
    pub source: String,
    pub angles_deg: Vec<f64>,
    /// [lowest, highest] angle of the sweep: `/effort` answers inside it without `extrapolate`.
    #[schema(min_items = 2, max_items = 2)]
    pub angle_range_deg: [f64; 2],
    pub muscles: Vec<Muscle>,
    pub load_model: LoadModel,
    /// Range of W over which the surfaces were fitted.
    #[schema(min_items = 2, max_items = 2)]
    pub surface_load_range_n: [f64; 2],
    pub model_hash: Option<String>,
}

/// A dataset ready to answer effort queries.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    pub info: DatasetInfo,
    pub rows: Vec<SweepRow>,
    pub balance: Option<Vec<BalanceRow>>,
    pub fits: BTreeMap<Muscle, MuscleFit>,
    /// The model geometry, where the dataset has it (FE and job-made datasets whose model is
    /// known): the elbow moment of every answer comes from it.
    pub geometry: Option<Geometry>,
}

/// Why a dataset could not be built or loaded.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error("dataset '{dataset}': muscle {muscle}: {source}")]
    Fit {
        dataset: String,
        muscle: Muscle,
        #[source]
        source: FitError,
    },
    #[error("dataset '{dataset}': muscle {muscle}: {what} has {got} values for {expected} angles")]
    ColumnLength {
        dataset: String,
        muscle: Muscle,
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("dataset '{dataset}' has no angles")]
    NoAngles { dataset: String },
    #[error("dataset '{dataset}': muscle {muscle} appears twice")]
    DuplicateMuscle { dataset: String, muscle: Muscle },
    #[error("cannot parse dataset file {what}: {source}")]
    Parse {
        what: String,
        #[source]
        source: serde_json::Error,
    },
    #[error("dataset file {what}: curve_degrees has no entry for '{name}'")]
    MissingCurveDegree { what: String, name: String },
    #[error("dataset file {what}: unknown muscle '{name}'")]
    UnknownMuscle { what: String, name: String },
}

impl Dataset {
    /// Fits every muscle's curve and surface and assembles the table.
    pub fn build(spec: DatasetSpec) -> Result<Self, DatasetError> {
        let n = spec.angles_deg.len();
        if n == 0 {
            return Err(DatasetError::NoAngles { dataset: spec.id });
        }
        let mut fits = BTreeMap::new();
        let mut rows = Vec::with_capacity(n * spec.series.len());
        for series in &spec.series {
            check_columns(&spec, series)?;
            if fits.contains_key(&series.muscle) {
                return Err(DatasetError::DuplicateMuscle {
                    dataset: spec.id.clone(),
                    muscle: series.muscle,
                });
            }
            let fit = fit_muscle(&spec, series).map_err(|source| DatasetError::Fit {
                dataset: spec.id.clone(),
                muscle: series.muscle,
                source,
            })?;
            fits.insert(series.muscle, fit);
            rows.extend((0..n).map(|i| SweepRow {
                angle_deg: spec.angles_deg[i],
                load_case: series.muscle.group(),
                muscle: series.muscle,
                force_n: series.force_n[i],
                length_mm: series.length_mm[i],
                moment_arm_mm: series.moment_arm_mm.as_ref().map(|r| r[i]),
                gravity_n: series.gravity_n[i],
                per_newton: series.per_newton[i],
            }));
        }
        // Table order: by load case, then angle, then muscle (how the paper's models run).
        rows.sort_by(|a, b| {
            (a.load_case, a.angle_deg, a.muscle)
                .partial_cmp(&(b.load_case, b.angle_deg, b.muscle))
                .expect("angles are finite")
        });
        let lo = spec
            .angles_deg
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let hi = spec
            .angles_deg
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let info = DatasetInfo {
            id: spec.id,
            title: spec.title,
            kind: spec.kind,
            source: spec.source,
            angles_deg: spec.angles_deg,
            angle_range_deg: [lo, hi],
            muscles: fits.keys().copied().collect(),
            load_model: spec.load_model,
            surface_load_range_n: [0.0, SURFACE_MAX_LOAD_N],
            model_hash: spec.model_hash,
        };
        Ok(Self {
            info,
            rows,
            balance: spec.balance,
            fits,
            geometry: None,
        })
    }

    /// The dataset with its model geometry attached.
    pub fn with_geometry(mut self, geometry: Option<Geometry>) -> Self {
        self.geometry = geometry;
        self
    }

    pub fn id(&self) -> &str {
        &self.info.id
    }

    pub fn has_muscle(&self, muscle: Muscle) -> bool {
        self.fits.contains_key(&muscle)
    }
}

fn check_columns(spec: &DatasetSpec, series: &MuscleSeries) -> Result<(), DatasetError> {
    let expected = spec.angles_deg.len();
    let columns = [
        ("force_n", series.force_n.len()),
        ("gravity_n", series.gravity_n.len()),
        ("per_newton", series.per_newton.len()),
        ("length_mm", series.length_mm.len()),
        (
            "moment_arm_mm",
            series.moment_arm_mm.as_ref().map_or(expected, Vec::len),
        ),
    ];
    for (what, got) in columns {
        if got != expected {
            return Err(DatasetError::ColumnLength {
                dataset: spec.id.clone(),
                muscle: series.muscle,
                what,
                expected,
                got,
            });
        }
    }
    Ok(())
}

/// Eq. 4 on the table's forces; the [F_g, F_u] family; Eq. 12 on a grid of W over 0…1000 N with
/// samples W·F_u(α) — the force at equivalent wrist load W, the forearm's weight included in W.
fn fit_muscle(spec: &DatasetSpec, series: &MuscleSeries) -> Result<MuscleFit, FitError> {
    let angles = &spec.angles_deg;
    let curve = PolynomialCurve::fit(angles, &series.force_n, series.curve_degree)?;
    let response = CurveFamily::fit(
        angles,
        &[&series.gravity_n, &series.per_newton],
        series.curve_degree,
    )?;
    let steps = (SURFACE_MAX_LOAD_N / SURFACE_LOAD_STEP_N).round() as usize;
    let mut grid_angles = Vec::new();
    let mut loads = Vec::new();
    let mut values = Vec::new();
    for (&angle, &per_newton) in angles.iter().zip(&series.per_newton) {
        for step in 0..=steps {
            let w = step as f64 * SURFACE_LOAD_STEP_N;
            grid_angles.push(angle);
            loads.push(w);
            values.push(w * per_newton);
        }
    }
    // Eq. 12 needs five distinct angles for its α⁴ term; a shorter job-made sweep keeps the
    // terms its angles can determine (powers of α below their count).
    let mut distinct = angles.clone();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    let terms: Vec<(usize, usize)> = EQ12_TERMS
        .iter()
        .copied()
        .filter(|&(i, _)| i < distinct.len())
        .collect();
    let surface = PolynomialSurface::fit(&grid_angles, &loads, &values, &terms)?;
    Ok(MuscleFit {
        curve,
        response,
        surface,
    })
}
