//! Effort queries: validation of (angle, load, method, …) and evaluation of a dataset's fits
//! through the load model, with a 95% band from the fit's covariance.
//!
//! The limits here are the API's limits: the OpenAPI document quotes these constants, so the
//! spec and the validation cannot disagree. Depends on: the rest of `dataset` (its geometry gives
//! the elbow moment) and `muscles`.

use serde::{Deserialize, Serialize};

use super::sharing::{
    demand_reaching, direction_of, optimal_forces, rigid_forces, Lever, MuscleMask, Sharing,
    SharingError,
};
use super::{Dataset, Geometry, MuscleFit};
use crate::muscles::{Muscle, MuscleGroup, MuscleSelection};

/// Loads above this are refused as absurd (a 1-tonne weight at the wrist).
pub const MAX_LOAD_N: f64 = 10_000.0;
/// `mass_kg` (an alternative to `load`, converted with g = 9.81 m/s²) is capped at 1000 kg.
pub const MAX_MASS_KG: f64 = 1_000.0;
/// Below this force per newton (N/N) the muscle is taken not to resist the load at all, and
/// W_s' = F_g/F_u gives way to the load model's W_s' (a ratio of two vanishing numbers).
pub const PER_NEWTON_FLOOR: f64 = 1e-9;
/// Physically meaningful apertures: 0° (folded) … 180° (fully extended). Extrapolation is never
/// allowed beyond these.
pub const MIN_ANGLE_DEG: f64 = 0.0;
pub const MAX_ANGLE_DEG: f64 = 180.0;
/// The angle range of the datasets the service ships (the paper's Table 2, and the FE sweep over
/// the same 13 angles): where `/effort` answers without `extrapolate=true`. The OpenAPI document
/// quotes it; a test checks the `paper` dataset spans exactly this.
pub const BUILT_IN_ANGLE_RANGE_DEG: [f64; 2] = [44.0, 164.0];

/// How an effort is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Eq. 4 curve at the reference load, scaled by W / W_ref (Eq. 8).
    #[default]
    Curve,
    /// Eq. 12 surface f(α, W).
    Surface,
    /// The FE itself: the rod forces of the requested pose of the dataset's model (posing,
    /// the condensed segments' dense interface solve, tension only), no fit. Gravity acts on
    /// the meshed bodies as in a solve, so `include_forearm` has no effect; the band is the FE's
    /// (zero width: a deterministic solve, exact to its relative residual, ≤ 1e-6 by the
    /// solver's limit). Answered by the application layer (`app::fe_effort`), which reports
    /// the curve's answer minus this one as `fit_error_n`.
    Fe,
}

impl Method {
    pub const NAMES: [&'static str; 3] = ["curve", "surface", "fe"];

    pub fn name(self) -> &'static str {
        match self {
            Self::Curve => "curve",
            Self::Surface => "surface",
            Self::Fe => "fe",
        }
    }

    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "curve" => Some(Self::Curve),
            "surface" => Some(Self::Surface),
            "fe" => Some(Self::Fe),
            _ => None,
        }
    }
}

/// One effort question, independent of the muscle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EffortQuery {
    /// Aperture angle in degrees (180 = fully extended).
    pub angle_deg: f64,
    /// External vertical wrist load in N (down for flexors, up for extensors).
    pub load_n: f64,
    pub method: Method,
    /// Add the forearm's own weight through W_s' (Eq. 10–11).
    pub include_forearm: bool,
    /// Allow angles outside the dataset's range (and loads outside a surface's range).
    pub extrapolate: bool,
    /// How the moment is shared among the group's muscles.
    pub sharing: Sharing,
    /// Muscles left out of the sharing (`rigid` and `static_optimization` only).
    pub without: MuscleMask,
}

/// Why a query cannot be answered; each names the offending parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QueryError {
    #[error("angle must be a finite number of degrees between {MIN_ANGLE_DEG} and {MAX_ANGLE_DEG}, got {0}")]
    AngleNotPhysical(f64),
    #[error("angle {angle}° is outside the range {min}°–{max}° of dataset '{dataset}'; pass extrapolate=true to evaluate the fit outside it")]
    AngleOutsideDataset {
        angle: f64,
        dataset: String,
        min: f64,
        max: f64,
    },
    #[error("load must be a finite number of newtons between 0 and {MAX_LOAD_N}, got {0}")]
    LoadOutOfRange(f64),
    #[error("dataset '{dataset}' has no data for {muscle}")]
    MuscleNotInDataset {
        muscle: Muscle,
        dataset: String,
        available: Vec<Muscle>,
    },
    #[error("dataset '{dataset}' has no muscle of the group '{selection}'")]
    NoMuscleOfSelection {
        selection: String,
        dataset: String,
        available: Vec<Muscle>,
    },
    #[error("sharing '{}' computes the forces from the model's geometry at the asked angle, and dataset '{dataset}' has none (its forces come from a table without the model); use sharing=fe, or an FE dataset", .sharing.name())]
    SharingNeedsGeometry { sharing: Sharing, dataset: String },
    #[error("without= leaves muscles out of a sharing computed here (rigid or static_optimization); the fe sharing is the sweep's FE solve with every muscle, so it cannot leave one out")]
    WithoutNeedsModelSharing,
    #[error("method=fe is the FE's own split of the moment at this pose; sharing '{}' is another criterion: ask for sharing=fe (the default) with method=fe", .0.name())]
    FeMethodWithOtherSharing(Sharing),
    #[error("{muscle} is asked for and also left out by without=")]
    MuscleLeftOut { muscle: Muscle },
    #[error("{}", beyond_capacity_detail(.group, .sharing, .angle_deg, .load_n, .max_load_n))]
    BeyondCapacity {
        group: MuscleGroup,
        sharing: Sharing,
        angle_deg: f64,
        load_n: f64,
        /// The largest wrist load the remaining muscles can hold, N (0 when they cannot even
        /// hold the forearm).
        max_load_n: f64,
    },
}

fn beyond_capacity_detail(
    group: &MuscleGroup,
    sharing: &Sharing,
    angle_deg: &f64,
    load_n: &f64,
    max_load_n: &f64,
) -> String {
    let held = if *max_load_n > 0.0 {
        format!("the largest load they can hold there is {max_load_n:.1} N")
    } else {
        "they cannot hold even the forearm's own weight there".to_string()
    };
    format!(
        "under sharing '{}' no muscle may pull beyond its Fmax, and the {group} in the sharing cannot hold {load_n} N at the wrist at {angle_deg}°: {held}",
        sharing.name()
    )
}

impl QueryError {
    /// The query parameter the error is about.
    pub fn parameter(&self) -> &'static str {
        match self {
            Self::AngleNotPhysical(_) | Self::AngleOutsideDataset { .. } => "angle",
            Self::LoadOutOfRange(_) => "load",
            Self::MuscleNotInDataset { .. }
            | Self::NoMuscleOfSelection { .. }
            | Self::MuscleLeftOut { .. } => "muscle",
            Self::SharingNeedsGeometry { .. } => "sharing",
            Self::WithoutNeedsModelSharing => "without",
            Self::FeMethodWithOtherSharing(_) => "sharing",
            Self::BeyondCapacity { .. } => "load",
        }
    }
}

impl EffortQuery {
    /// Checks the muscle-independent limits.
    pub fn validate(&self) -> Result<(), QueryError> {
        validate_angle(self.angle_deg)?;
        validate_load(self.load_n)?;
        if self.sharing == Sharing::Fe && !self.without.is_empty() {
            return Err(QueryError::WithoutNeedsModelSharing);
        }
        if self.method == Method::Fe && self.sharing != Sharing::Fe {
            return Err(QueryError::FeMethodWithOtherSharing(self.sharing));
        }
        Ok(())
    }
}

/// An aperture must be a finite number of degrees in 0–180.
pub fn validate_angle(angle_deg: f64) -> Result<(), QueryError> {
    if !(angle_deg.is_finite() && (MIN_ANGLE_DEG..=MAX_ANGLE_DEG).contains(&angle_deg)) {
        return Err(QueryError::AngleNotPhysical(angle_deg));
    }
    Ok(())
}

/// A wrist load must be a finite number of newtons in 0–[`MAX_LOAD_N`].
pub fn validate_load(load_n: f64) -> Result<(), QueryError> {
    if !(load_n.is_finite() && (0.0..=MAX_LOAD_N).contains(&load_n)) {
        return Err(QueryError::LoadOutOfRange(load_n));
    }
    Ok(())
}

/// Units of every number in an [`Effort`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Units {
    pub angle: &'static str,
    pub force: &'static str,
    pub load: &'static str,
}

pub const UNITS: Units = Units {
    angle: "deg (aperture: 180 = fully extended)",
    force: "N",
    load: "N (vertical at the wrist: down for flexors, up for extensors)",
};

/// The answer for one muscle.
#[derive(Debug, Clone, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Effort {
    pub dataset: String,
    pub muscle: Muscle,
    pub group: MuscleGroup,
    pub angle_deg: f64,
    /// OpenSim's flexion angle, 180 − `angle_deg` (0 = fully extended), degrees.
    #[schema(minimum = 0.0, maximum = 180.0)]
    pub flexion_deg: f64,
    pub load_n: f64,
    pub wrist_equivalent_load_n: f64,
    /// The external moment about the elbow axis that the muscles balance, N·m, flexing positive
    /// (docs/CONVENTIONS.md, Moments): from the dataset's model geometry at this angle; `null`
    /// where the dataset has none (`paper`).
    pub elbow_moment_nm: Option<f64>,
    pub effort_n: f64,
    /// 95% confidence band of the fitted effort (the fit's covariance), [lower, upper].
    #[schema(min_items = 2, max_items = 2)]
    pub ci95_n: [f64; 2],
    /// 95% prediction band (curve method): where a new FE solve at this angle would fall.
    #[schema(min_items = 2, max_items = 2)]
    pub pi95_n: Option<[f64; 2]>,
    pub fmax_n: f64,
    pub utilization: f64,
    /// How the curve is read for the `fe` sharing; the other criteria are computed from the
    /// geometry at the angle itself, and `method` has no effect on them.
    pub method: Method,
    /// How the moment was shared among the group's muscles.
    pub sharing: Sharing,
    /// F / Fmax under `static_optimization` (its criterion's variable, in 0…1); `null` for the
    /// other criteria (see `utilization`).
    pub activation: Option<f64>,
    /// The muscles `without=` left out of the sharing (they carry nothing).
    pub without: Vec<Muscle>,
    /// True when the answer lies outside the data the fit was made on: an angle outside the
    /// dataset's range (`extrapolate=true`), or for a surface an equivalent load W outside its
    /// fitted range.
    pub extrapolated: bool,
    /// True when the muscle need not pull at all (e.g. an upward load smaller than the forearm's
    /// weight leaves the extensors slack): effort is then 0.
    pub slack: bool,
    pub units: Units,
    /// `method=fe` only: the curve's answer (Eq. 4 through the load model, the forearm's weight
    /// included) minus the FE's, N — what the fit costs at this pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit_error_n: Option<f64>,
    /// `method=fe` only: what the FE answer is and is not (gravity on the meshed bodies,
    /// `include_forearm` without effect, the band of a deterministic solve).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<&'static str>,
}

impl Dataset {
    /// W = load + W_s': the equivalent wrist load. W_s' = F_g/F_u at α (for the paper's table
    /// exactly ±m·g·a/b; for an FE sweep the forearm's weight as the model distributes it), falling
    /// back on the load model where F_u vanishes.
    /// `gravity` and `per_newton` are the fitted F_g(α) and F_u(α).
    fn wrist_equivalent_n(
        &self,
        gravity: f64,
        per_newton: f64,
        muscle: Muscle,
        query: &EffortQuery,
    ) -> f64 {
        if !query.include_forearm {
            return query.load_n;
        }
        query.load_n + self.forearm_at_wrist_n(gravity, per_newton, muscle)
    }

    /// W_s' with its sign for `muscle`'s load case: F_g/F_u, or the load model's where F_u
    /// vanishes (|F_u| ≤ [`PER_NEWTON_FLOOR`]).
    pub(super) fn forearm_at_wrist_n(&self, gravity: f64, per_newton: f64, muscle: Muscle) -> f64 {
        if per_newton.abs() > PER_NEWTON_FLOOR {
            gravity / per_newton
        } else {
            self.info
                .load_model
                .wrist_equivalent_n(0.0, muscle.group(), true)
        }
    }

    /// Evaluates every muscle of `selection` that this dataset has (a single muscle it lacks is
    /// an error; a group keeps the members it has).
    pub fn efforts(
        &self,
        selection: MuscleSelection,
        query: &EffortQuery,
    ) -> Result<Vec<Effort>, QueryError> {
        if let MuscleSelection::One(muscle) = selection {
            return Ok(vec![self.effort(muscle, query)?]);
        }
        let efforts = selection
            .muscles()
            .into_iter()
            .filter(|m| self.has_muscle(*m) && !query.without.contains(*m))
            .map(|m| self.effort(m, query))
            .collect::<Result<Vec<_>, _>>()?;
        if efforts.is_empty() {
            return Err(QueryError::NoMuscleOfSelection {
                selection: selection.to_string(),
                dataset: self.info.id.clone(),
                available: self.info.muscles.clone(),
            });
        }
        Ok(efforts)
    }

    /// The fits of `muscle`, or why the dataset has none.
    pub fn fit_of(&self, muscle: Muscle) -> Result<&MuscleFit, QueryError> {
        self.fits
            .get(&muscle)
            .ok_or_else(|| QueryError::MuscleNotInDataset {
                muscle,
                dataset: self.info.id.clone(),
                available: self.info.muscles.clone(),
            })
    }

    /// Evaluates the effort of `muscle` for `query` (already validated by [`EffortQuery::validate`]).
    pub fn effort(&self, muscle: Muscle, query: &EffortQuery) -> Result<Effort, QueryError> {
        match query.sharing {
            Sharing::Fe => self.fitted_effort(muscle, query),
            Sharing::Rigid | Sharing::StaticOptimization => self.shared_effort(muscle, query),
        }
    }

    /// Refuses an angle outside the dataset's range unless the query extrapolates; says
    /// whether it is outside.
    fn check_angle(&self, angle: f64, query: &EffortQuery) -> Result<bool, QueryError> {
        let [min, max] = self.info.angle_range_deg;
        let outside_angles = angle < min || angle > max;
        if outside_angles && !query.extrapolate {
            return Err(QueryError::AngleOutsideDataset {
                angle,
                dataset: self.info.id.clone(),
                min,
                max,
            });
        }
        Ok(outside_angles)
    }

    /// The `fe` sharing: the sweep's FE forces through the fitted curve or surface.
    fn fitted_effort(&self, muscle: Muscle, query: &EffortQuery) -> Result<Effort, QueryError> {
        let fit = self.fit_of(muscle)?;
        let angle = query.angle_deg;
        let outside_angles = self.check_angle(angle, query)?;
        let response = &fit.response;
        // The fitted columns at α, evaluated once: F_g (the forearm's weight) and F_u (per
        // newton at the wrist); the value of any combination is their weighted sum.
        let gravity = response.column_value(angle, 0);
        let per_newton = response.column_value(angle, 1);
        // Weights of [F_g, F_u]: without the forearm, `load` already is W and F_g is not added.
        let weights = [if query.include_forearm { 1.0 } else { 0.0 }, query.load_n];
        let w = self.wrist_equivalent_n(gravity, per_newton, muscle, query);
        let (value, ci, pi, outside_loads) = match query.method {
            // `fe` is answered above this layer from the FE itself; what it asks of the dataset
            // is the curve's answer, to compare with.
            Method::Curve | Method::Fe => {
                let value = weights[0] * gravity + weights[1] * per_newton;
                let uncertainty = response.uncertainty(angle, &weights);
                (
                    value,
                    uncertainty.confidence_band(value),
                    Some(uncertainty.prediction_band(value)),
                    false,
                )
            }
            Method::Surface => {
                // Eq. 12 is affine in W by its form (no w² terms) and fitted to samples exactly
                // proportional to W, so past its fitted W range it continues the same straight
                // line, as the curve method (Eq. 8) does for any load: evaluate, and flag the
                // answer as outside the fitted range. Only the angle, in which the polynomial is
                // quartic, needs the client's consent (`extrapolate`).
                // W ≤ 0 (an upward load lighter than the forearm, for an extensor) leaves
                // nothing to pull against: slack by F ∝ W (Eq. 8), whatever the surface's small
                // W-independent residual would say there.
                if w <= 0.0 {
                    (0.0, [0.0, 0.0], None, false)
                } else {
                    let [wmin, wmax] = self.info.surface_load_range_n;
                    let outside = w < wmin || w > wmax;
                    let (value, band) = fit.surface.evaluate_with_band(angle, w);
                    (value, band, None, outside)
                }
            }
        };
        let group = muscle.group();
        // Muscles only pull: a non-positive required force means the muscle is slack.
        let slack = value.is_nan() || value <= 0.0;
        let clamp = |band: [f64; 2]| band.map(|v| v.max(0.0));
        let effort_n = value.max(0.0);
        let fmax_n = muscle.max_isometric_force_n();
        Ok(Effort {
            dataset: self.info.id.clone(),
            muscle,
            group,
            angle_deg: angle,
            flexion_deg: MAX_ANGLE_DEG - angle,
            load_n: query.load_n,
            wrist_equivalent_load_n: w,
            elbow_moment_nm: self.geometry.as_ref().map(|g| {
                g.external_moment_nmm(angle, group, query.load_n, query.include_forearm) / 1000.0
            }),
            effort_n,
            ci95_n: clamp(ci),
            pi95_n: pi.map(clamp),
            fmax_n,
            utilization: effort_n / fmax_n,
            method: query.method,
            sharing: Sharing::Fe,
            activation: None,
            without: Vec::new(),
            extrapolated: outside_angles || outside_loads,
            slack,
            units: UNITS,
            fit_error_n: None,
            note: None,
        })
    }

    /// The model geometry a geometric sharing criterion needs, or why there is none.
    pub fn sharing_geometry(&self, sharing: Sharing) -> Result<&Geometry, QueryError> {
        self.geometry
            .as_ref()
            .ok_or_else(|| QueryError::SharingNeedsGeometry {
                sharing,
                dataset: self.info.id.clone(),
            })
    }

    /// The levers `query` shares among at `muscle`'s group, with `muscle`'s index among them.
    pub fn levers_for(
        &self,
        muscle: Muscle,
        angle_deg: f64,
        query: &EffortQuery,
    ) -> Result<(Vec<Lever>, usize), QueryError> {
        let geometry = self.sharing_geometry(query.sharing)?;
        if query.without.contains(muscle) {
            return Err(QueryError::MuscleLeftOut { muscle });
        }
        let levers = geometry.levers(angle_deg, muscle.group(), query.without);
        let index = levers
            .iter()
            .position(|l| l.muscle == muscle)
            .ok_or_else(|| QueryError::MuscleNotInDataset {
                muscle,
                dataset: self.info.id.clone(),
                available: self.info.muscles.clone(),
            })?;
        Ok((levers, index))
    }

    /// `rigid` and `static_optimization`: the group's levers at the angle itself share the
    /// external moment the geometry gives there (module `dataset::sharing`). No fit is read, so
    /// the bands are the answer itself: the modelling choices, not a fit, are its uncertainty
    /// (docs/MODEL.md, Sensitivity).
    fn shared_effort(&self, muscle: Muscle, query: &EffortQuery) -> Result<Effort, QueryError> {
        let angle = query.angle_deg;
        let outside_angles = self.check_angle(angle, query)?;
        let (levers, index) = self.levers_for(muscle, angle, query)?;
        let geometry = self.sharing_geometry(query.sharing)?;
        let group = muscle.group();
        let direction = direction_of(group);
        let moment_nmm =
            geometry.external_moment_nmm(angle, group, query.load_n, query.include_forearm);
        let beyond = |err: SharingError| {
            let SharingError::BeyondCapacity { capacity_nmm, .. } = err;
            QueryError::BeyondCapacity {
                group,
                sharing: query.sharing,
                angle_deg: angle,
                load_n: query.load_n,
                max_load_n: load_at_demand(geometry, group, angle, query, capacity_nmm).max(0.0),
            }
        };
        let forces = match query.sharing {
            Sharing::Rigid => rigid_forces(&levers, direction, direction * moment_nmm),
            _ => optimal_forces(&levers, direction, direction * moment_nmm).map(|o| o.forces_n),
        }
        .map_err(beyond)?;
        let effort_n = forces[index];
        let fmax_n = muscle.max_isometric_force_n();
        let per_newton_nmm = geometry.load_moment_nmm(angle, group, 1.0);
        Ok(Effort {
            dataset: self.info.id.clone(),
            muscle,
            group,
            angle_deg: angle,
            flexion_deg: MAX_ANGLE_DEG - angle,
            load_n: query.load_n,
            // W: the wrist load alone that makes the same moment.
            wrist_equivalent_load_n: moment_nmm / per_newton_nmm,
            elbow_moment_nm: Some(moment_nmm / 1000.0),
            effort_n,
            ci95_n: [effort_n, effort_n],
            pi95_n: None,
            fmax_n,
            utilization: effort_n / fmax_n,
            method: query.method,
            sharing: query.sharing,
            activation: (query.sharing == Sharing::StaticOptimization).then_some(effort_n / fmax_n),
            without: query.without.muscles(),
            extrapolated: outside_angles,
            slack: effort_n <= 0.0,
            fit_error_n: None,
            note: None,
            units: UNITS,
        })
    }

    /// The largest wrist load at which lever `index`'s force stays at or under `limit_n` under
    /// a geometric sharing (and, for static optimisation, the group can still hold the moment
    /// at all), exactly: the demand is affine in the load, m(L) = d·(M₀ + L·M₁), and both
    /// criteria's forces are non-decreasing in m. `None` when even L = 0 is over; `+∞` when no
    /// load is.
    pub fn largest_load_shared(
        &self,
        levers: &[Lever],
        index: usize,
        limit_n: f64,
        angle_deg: f64,
        query: &EffortQuery,
    ) -> Option<f64> {
        let geometry = self.geometry.as_ref()?;
        let group = levers[index].muscle.group();
        let direction = direction_of(group);
        let mut demand = demand_reaching(query.sharing, levers, direction, index, limit_n)
            .unwrap_or(f64::INFINITY);
        if query.sharing == Sharing::StaticOptimization {
            demand = demand.min(super::sharing::optimization_capacity_nmm(levers, direction));
        }
        if demand.is_infinite() {
            return Some(f64::INFINITY);
        }
        // A non-positive demand (the forearm's weight against the group) leaves it slack.
        let load = load_at_demand(geometry, group, angle_deg, query, demand);
        (load >= 0.0).then_some(load)
    }
}

/// The wrist load L whose demand d·(M₀ + L·M₁) is `demand_nmm` at `angle_deg` (M₀ the forearm's
/// weight when the query includes it): the inverse of the affine demand.
fn load_at_demand(
    geometry: &Geometry,
    group: MuscleGroup,
    angle_deg: f64,
    query: &EffortQuery,
    demand_nmm: f64,
) -> f64 {
    let direction = direction_of(group);
    let unloaded =
        direction * geometry.external_moment_nmm(angle_deg, group, 0.0, query.include_forearm);
    let per_newton = direction * geometry.load_moment_nmm(angle_deg, group, 1.0);
    (demand_nmm - unloaded) / per_newton
}
