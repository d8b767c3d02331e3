//! The body of `POST /solve` and `POST /sweeps` (and of the `solve` subcommand): its wire types,
//! their validation, the model overrides applied to the default model, and the [`Plan`] a valid
//! request runs — the one place these rules live, so both edges refuse the same requests with
//! the same messages.
//!
//! Depends on: `model` (the default model, its mesh-size rule), `sweep` (the settings a plan
//! runs), `muscles` and the memory estimate beside it (`super::estimate`). Never on the job
//! queue, HTTP or async.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::estimate::{estimate_bytes, estimate_iterative_bytes};
use crate::model::file::{check_h, JointModel};
use crate::model::ModelFile;
use crate::muscles::MuscleGroup;
use crate::sweep::{Geometry, Solver, SweepSettings};

/// Largest external load a job accepts, N (the effort API's limit).
pub const MAX_JOB_LOAD_N: f64 = 10_000.0;
/// Most angles one job may solve.
pub const MAX_ANGLES: usize = 37;
/// Largest aperture a job accepts, degrees (a straight arm).
pub const MAX_APERTURE_DEG: f64 = 180.0;
/// Fewest distinct angles a sweep needs (a curve with a residual).
pub const MIN_SWEEP_ANGLES: usize = 3;
/// Segment scale factors outside this range are refused (a child's arm to a giant's).
pub const SCALE_RANGE: (f64, f64) = (0.5, 2.0);

/// How a kind of job reads `angle` and `angles`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AngleRule {
    /// At least one angle must be given (a solve).
    Given,
    /// Defaults to the model's sweep angles, and needs [`MIN_SWEEP_ANGLES`] distinct ones to fit
    /// its curves (a sweep).
    Sweep,
}

/// Load direction(s) of a solve: the paper's two models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Flexor model, load downward.
    Down,
    /// Extensor model, load upward.
    Up,
    /// Both models.
    #[default]
    Both,
}

impl Direction {
    pub fn load_cases(self) -> Vec<MuscleGroup> {
        match self {
            Direction::Down => vec![MuscleGroup::Flexors],
            Direction::Up => vec![MuscleGroup::Extensors],
            Direction::Both => vec![MuscleGroup::Flexors, MuscleGroup::Extensors],
        }
    }
}

/// Joint model of an override.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum JointChoice {
    Hinge,
    CartilageTies,
}

/// Geometry of the solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum GeometryChoice {
    /// Small displacements (the paper's solve, and the datasets').
    #[default]
    Linear,
    /// Large rotation: each pose re-solved geometrically nonlinearly after the linear solve
    /// (total Lagrangian, St Venant–Kirchhoff bones, Green–Lagrange rods; slower, and no field
    /// file).
    Nonlinear,
}

/// The method of the sparse solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SolverChoice {
    /// Direct where its memory estimate fits this server's job limit, iterative otherwise
    /// (the nonlinear re-solve is always direct).
    #[default]
    Auto,
    /// Sparse Cholesky (hinge joint: on the condensed segments).
    Direct,
    /// Preconditioned conjugate gradients with a two-level p-multigrid preconditioner (hinge
    /// joint: both segments condensed by it, their columns solved side by side; cartilage ties:
    /// every pose on the whole model); memory grows like the mesh (linear geometry only).
    Iterative,
}

/// Changes to the default model. Every field is optional; lengths by scale factor or absolute
/// length (not both for one segment).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ModelOverrides {
    /// Upper-arm size relative to the default (geometric similarity about the elbow), 0.5–2.
    #[schema(minimum = 0.5, maximum = 2.0)]
    pub upper_arm_scale: Option<f64>,
    /// Forearm size relative to the default, 0.5–2.
    #[schema(minimum = 0.5, maximum = 2.0)]
    pub forearm_scale: Option<f64>,
    /// Shoulder–elbow distance, mm.
    #[schema(exclusive_minimum = 0.0)]
    pub upper_arm_length_mm: Option<f64>,
    /// Elbow–wrist distance, mm.
    #[schema(exclusive_minimum = 0.0)]
    pub forearm_length_mm: Option<f64>,
    /// Upper-arm mass, kg (default 4.3).
    #[schema(exclusive_minimum = 0.0, maximum = 50.0)]
    pub upper_arm_mass_kg: Option<f64>,
    /// Forearm mass (ulna, radius and soft tissue), kg (default 2.5).
    #[schema(exclusive_minimum = 0.0, maximum = 50.0)]
    pub forearm_mass_kg: Option<f64>,
    /// Muscle ROD Young's modulus, MPa (default 2000).
    #[schema(exclusive_minimum = 0.0, maximum = 1000000.0)]
    pub rod_young_mpa: Option<f64>,
    /// Muscle ROD cross-section, mm² (default 100).
    #[schema(exclusive_minimum = 0.0, maximum = 10000.0)]
    pub rod_area_mm2: Option<f64>,
    /// Cartilage Young's modulus, MPa (default 8).
    #[schema(exclusive_minimum = 0.0, maximum = 100000.0)]
    pub cartilage_young_mpa: Option<f64>,
    /// Bone Young's modulus, MPa (default 17200, the paper's Table 1).
    #[schema(exclusive_minimum = 0.0, maximum = 10000000.0)]
    pub bone_young_mpa: Option<f64>,
    /// Joint model (default hinge).
    pub joint: Option<JointChoice>,
}

/// The body of `POST /solve` and `POST /sweeps`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SolveRequest {
    /// One aperture, degrees (0–180). Give `angle` or `angles`, not both.
    #[schema(minimum = 0.0, maximum = 180.0, example = 94.0)]
    pub angle: Option<f64>,
    /// Several apertures, degrees (at most 37; a sweep needs 3 distinct ones and defaults to
    /// the paper's 44…164 every 10).
    pub angles: Option<Vec<f64>>,
    /// External vertical wrist load, N (default 150).
    #[schema(minimum = 0.0, maximum = 10000.0, example = 150.0)]
    pub load: Option<f64>,
    /// `down` (flexors), `up` (extensors) or `both` (default).
    pub direction: Option<Direction>,
    /// Mesh size, mm (default the model's 3.5; 1–20, and small enough sizes are refused when the
    /// solve would not fit in memory).
    #[schema(minimum = 1.0, maximum = 20.0, example = 4.0)]
    pub h: Option<f64>,
    /// Changes to the default model.
    pub model: Option<ModelOverrides>,
    /// `linear` (default) or `nonlinear` (large rotation; docs/MODEL.md says how much it
    /// changes the forces).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geometry: Option<GeometryChoice>,
    /// Recover the stress fields (peak von Mises per body, and a solve's `.vtu`); default true.
    /// With `false` a solve is forces, balance and statics only — and a `/solve` of a model
    /// whose condensed segments are cached (hinge joint) answers at once, 200, without a job.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fields: Option<bool>,
    /// `auto` (default: direct where it fits in memory, else iterative), `direct` or
    /// `iterative`. Both give the same forces to 1e-6 where both fit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverChoice>,
}

/// A request that is well-formed but cannot be run; names the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {detail}")]
pub struct RequestError {
    pub field: String,
    pub detail: String,
    /// Malformed (400) rather than out of range (422).
    pub malformed: bool,
}

fn out_of_range(field: &str, detail: impl Into<String>) -> RequestError {
    RequestError {
        field: field.to_string(),
        detail: detail.into(),
        malformed: false,
    }
}

fn malformed(field: &str, detail: impl Into<String>) -> RequestError {
    RequestError {
        field: field.to_string(),
        detail: detail.into(),
        malformed: true,
    }
}

/// Memory the engine may use for one job; requests estimated above it are refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JobLimits {
    pub memory_bytes: u64,
    /// The server setting that set `memory_bytes` (`--job-memory-gib`, or `--job-memory-budget`
    /// when the budget of all workers is the smaller), named in the refusal so an operator
    /// knows which one to raise.
    pub setting: &'static str,
}

impl Default for JobLimits {
    fn default() -> Self {
        Self {
            memory_bytes: 12 << 30,
            setting: "--job-memory-gib",
        }
    }
}

/// What a validated request runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub file: ModelFile,
    pub settings: SweepSettings,
    /// Estimated peak memory, bytes.
    pub estimated_bytes: u64,
}

impl SolveRequest {
    /// Checks the request and builds the model and settings it runs. `rule` decides the rules
    /// on angles (a solve needs some; a sweep defaults to the paper's).
    pub fn plan(&self, rule: AngleRule, limits: &JobLimits) -> Result<Plan, RequestError> {
        let base = ModelFile::default_model();
        let angles = self.angles(rule, &base)?;
        let load = self.load.unwrap_or(crate::model::fe::REFERENCE_LOAD_N);
        if !(load.is_finite() && (0.0..=MAX_JOB_LOAD_N).contains(&load)) {
            return Err(out_of_range(
                "load",
                format!("must be 0–{MAX_JOB_LOAD_N} N, got {load}"),
            ));
        }
        let file = self.model.clone().unwrap_or_default().apply(&base)?;
        let h_mm = self.h.unwrap_or(file.mesh.h_mm);
        check_h(h_mm).map_err(|e| out_of_range("h", e.to_string()))?;
        let settings = SweepSettings {
            angles_deg: angles,
            h_mm,
            joint: file.joint.model,
            load_n: load,
            load_cases: self.direction.unwrap_or_default().load_cases(),
            geometry: match self.geometry.unwrap_or_default() {
                GeometryChoice::Linear => Geometry::Linear,
                GeometryChoice::Nonlinear => Geometry::Nonlinear,
            },
            fields: self.fields.unwrap_or(true),
            solver: Solver::Direct,
        };
        let mut settings = settings;
        let choice = self.solver.unwrap_or_default();
        let linear = settings.geometry.is_linear();
        if choice == SolverChoice::Iterative && !linear {
            return Err(out_of_range(
                "solver",
                "the nonlinear re-solve is direct only; use solver auto or direct",
            ));
        }
        let joint = settings.joint;
        // The estimate of the method a choice runs at `h`.
        let estimate = |h: f64| -> (Solver, u64) {
            let direct = estimate_bytes(&file, h, joint);
            match choice {
                SolverChoice::Direct => (Solver::Direct, direct),
                SolverChoice::Iterative => (Solver::Iterative, estimate_iterative_bytes(&file, h)),
                SolverChoice::Auto if direct <= limits.memory_bytes || !linear => {
                    (Solver::Direct, direct)
                }
                SolverChoice::Auto => (Solver::Iterative, estimate_iterative_bytes(&file, h)),
            }
        };
        let (solver, estimated_bytes) = estimate(h_mm);
        settings.solver = solver;
        if estimated_bytes > limits.memory_bytes {
            let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
            let mut h_min = h_mm;
            while h_min < 20.0 && estimate(h_min).1 > limits.memory_bytes {
                h_min += 0.1;
            }
            return Err(out_of_range(
                "h",
                format!(
                    "h = {h_mm} mm needs about {:.1} GiB, above this server's {:.1} GiB job limit ({}); use h ≥ {:.1} mm",
                    gib(estimated_bytes),
                    gib(limits.memory_bytes),
                    limits.setting,
                    h_min
                ),
            ));
        }
        Ok(Plan {
            file,
            settings,
            estimated_bytes,
        })
    }

    fn angles(&self, rule: AngleRule, base: &ModelFile) -> Result<Vec<f64>, RequestError> {
        let angles = match (&self.angle, &self.angles) {
            (Some(_), Some(_)) => return Err(malformed("angle", "give angle or angles, not both")),
            (Some(a), None) => vec![*a],
            (None, Some(list)) => list.clone(),
            (None, None) if rule == AngleRule::Sweep => base.sweep.angles_deg.clone(),
            (None, None) => return Err(malformed("angle", "angle or angles is required")),
        };
        let field = if self.angle.is_some() {
            "angle"
        } else {
            "angles"
        };
        if angles.is_empty() {
            return Err(out_of_range(field, "no angle given"));
        }
        if angles.len() > MAX_ANGLES {
            return Err(out_of_range(
                field,
                format!("at most {MAX_ANGLES} angles per job, got {}", angles.len()),
            ));
        }
        if let Some(a) = angles
            .iter()
            .find(|a| !(a.is_finite() && (0.0..=MAX_APERTURE_DEG).contains(*a)))
        {
            return Err(out_of_range(
                field,
                format!("apertures are 0–{MAX_APERTURE_DEG}°, got {a}"),
            ));
        }
        let mut distinct = angles.clone();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        if distinct.len() != angles.len() {
            return Err(out_of_range(field, "angles repeat"));
        }
        if rule == AngleRule::Sweep && distinct.len() < MIN_SWEEP_ANGLES {
            return Err(out_of_range(
                field,
                format!(
                    "a sweep needs at least {MIN_SWEEP_ANGLES} distinct angles to fit its curves"
                ),
            ));
        }
        Ok(angles)
    }
}

impl ModelOverrides {
    /// The default model with these changes, validated.
    pub fn apply(&self, base: &ModelFile) -> Result<ModelFile, RequestError> {
        let upper = scale(
            self.upper_arm_scale,
            self.upper_arm_length_mm,
            base.upper_arm_length_mm(),
            "upper_arm",
        )?;
        let forearm = scale(
            self.forearm_scale,
            self.forearm_length_mm,
            base.forearm_length_mm(),
            "forearm",
        )?;
        let mut file = base.with_scaled_segments(upper, forearm);
        let positive =
            |field: &str, v: Option<f64>, max: f64| -> Result<Option<f64>, RequestError> {
                match v {
                    Some(x) if !(x.is_finite() && x > 0.0 && x <= max) => Err(out_of_range(
                        &format!("model.{field}"),
                        format!("must be in (0, {max}], got {x}"),
                    )),
                    other => Ok(other),
                }
            };
        if let Some(m) = positive("upper_arm_mass_kg", self.upper_arm_mass_kg, 50.0)? {
            file.segments.upper_arm.mass_kg = m;
        }
        if let Some(m) = positive("forearm_mass_kg", self.forearm_mass_kg, 50.0)? {
            file.segments.forearm.mass_kg = m;
        }
        if let Some(e) = positive("rod_young_mpa", self.rod_young_mpa, 1e6)? {
            file.rod.young_mpa = e;
        }
        if let Some(a) = positive("rod_area_mm2", self.rod_area_mm2, 1e4)? {
            file.rod.area_mm2 = a;
        }
        if let Some(e) = positive("cartilage_young_mpa", self.cartilage_young_mpa, 1e5)? {
            file.materials.cartilage.young_mpa = e;
        }
        if let Some(e) = positive("bone_young_mpa", self.bone_young_mpa, 1e7)? {
            file.materials.bone.young_mpa = e;
        }
        if let Some(joint) = self.joint {
            file.joint.model = match joint {
                JointChoice::Hinge => JointModel::Hinge,
                JointChoice::CartilageTies => JointModel::CartilageTies,
            };
        }
        file.validate()
            .map_err(|e| out_of_range("model", format!("the changed model is invalid: {e}")))?;
        Ok(file)
    }
}

/// A segment's scale from a factor or an absolute length (not both), in [`SCALE_RANGE`].
fn scale(
    factor: Option<f64>,
    length: Option<f64>,
    default_length: f64,
    segment: &str,
) -> Result<f64, RequestError> {
    let (lo, hi) = SCALE_RANGE;
    let (min_mm, max_mm) = length_range_mm(default_length);
    match (factor, length) {
        (Some(_), Some(_)) => Err(malformed(
            &format!("model.{segment}_scale"),
            format!("give {segment}_scale or {segment}_length_mm, not both"),
        )),
        (Some(f), None) if f.is_finite() && (lo..=hi).contains(&f) => Ok(f),
        (Some(f), None) => Err(out_of_range(
            &format!("model.{segment}_scale"),
            format!("the segment may be {lo}–{hi} times the default, got {f}"),
        )),
        // The bounds are compared as lengths, the numbers the API documents; the quotient is
        // then kept inside the scale range against the last bit of rounding.
        (None, Some(l)) if l.is_finite() && (min_mm..=max_mm).contains(&l) => {
            Ok((l / default_length).clamp(lo, hi))
        }
        (None, Some(l)) => Err(out_of_range(
            &format!("model.{segment}_length_mm"),
            format!("the segment may be {min_mm}–{max_mm} mm ({lo}–{hi} times the default {default_length:.1} mm), got {l}"),
        )),
        (None, None) => Ok(1.0),
    }
}

/// The absolute lengths a segment of `default_length` mm may be given: [`SCALE_RANGE`] times it.
pub fn length_range_mm(default_length: f64) -> (f64, f64) {
    (
        SCALE_RANGE.0 * default_length,
        SCALE_RANGE.1 * default_length,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan_with(model: ModelOverrides) -> Result<Plan, RequestError> {
        SolveRequest {
            angle: Some(94.0),
            model: Some(model),
            ..SolveRequest::default()
        }
        .plan(AngleRule::Given, &JobLimits::default())
    }

    #[test]
    fn bone_young_mpa_sets_the_bone_modulus_and_nothing_else() {
        let base = ModelFile::default_model();
        let plan = plan_with(ModelOverrides {
            bone_young_mpa: Some(34_400.0),
            ..ModelOverrides::default()
        })
        .unwrap();
        assert_eq!(plan.file.materials.bone.young_mpa, 34_400.0);
        let mut expected = base.clone();
        expected.materials.bone.young_mpa = 34_400.0;
        assert_eq!(plan.file, expected);
        // A different model: a different cached sweep.
        assert_ne!(
            plan.settings.cache_key(&plan.file),
            plan.settings.cache_key(&base)
        );
    }

    #[test]
    fn bone_young_mpa_out_of_range_is_refused_naming_the_field() {
        for e in [0.0, -1.0, 1.0e7 * (1.0 + 1e-12), f64::NAN, f64::INFINITY] {
            let err = plan_with(ModelOverrides {
                bone_young_mpa: Some(e),
                ..ModelOverrides::default()
            })
            .unwrap_err();
            assert_eq!(err.field, "model.bone_young_mpa", "{e}");
            assert!(!err.malformed, "{e}: out of range is a 422");
        }
        assert!(plan_with(ModelOverrides {
            bone_young_mpa: Some(1.0e7),
            ..ModelOverrides::default()
        })
        .is_ok());
    }
}
