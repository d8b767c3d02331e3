//! The design of experiment: a list of apertures × the paper's two load cases → a table of
//! muscle forces (with gravity and per-newton parts), lengths and moment arms, plus the statics,
//! joint reaction, wrist displacement and rotation, and peak von Mises stresses (per body and
//! tissue, overall and away from the spider patches) of every solve.
//!
//! With the hinge joint each segment is condensed once ([`crate::model::fe::CondensedElbow`])
//! and every pose is then a small dense solve; the full stress fields of all poses come back in
//! one multi-column solve per segment. With the paper's cartilage-tie joint every pose is a
//! full sparse solve (the tie pairs change with the pose). Long work reports progress through
//! [`Progress`], which may also stop it. With [`Geometry::Nonlinear`] every pose is instead a
//! full linear solve followed by the geometrically nonlinear re-solve
//! ([`crate::model::fe::nonlinear`]), whose forces the table then holds (no field file; the
//! stresses are the Cauchy stresses' largest von Mises at the quadrature points).
//!
//! The condensed segments ([`CondensedSegments`]) are what the service caches, under
//! [`segments_key`]: a hinge sweep that asks for no fields ([`SweepSettings::fields`] false)
//! runs on them alone ([`run_on_segments`]: no meshing, no factorisation, no stress
//! recovery), and a sweep that computes them hands them back ([`run_keeping_segments`]).
//!
//! [`SweepSettings::solver`] picks the method of the sparse solves: [`Solver::Direct`] (sparse
//! Cholesky, the default) or [`Solver::Iterative`] (PCG with the two-level p-multigrid
//! preconditioner, [`crate::fem::iterative`]), whose memory grows like the mesh and not like the
//! factor's fill. The hinge joint's condensation then solves its columns (one per retained DOF
//! and load case, a few dozen a segment) side by side in blocks, to the tighter tolerance the
//! condensation needs ([`crate::model::fe::CONDENSATION_TOLERANCE`]); the cartilage-tie joint
//! solves every pose in full. The nonlinear re-solve stays direct: its tangent changes every
//! Newton step. Progress comes per block of iterations (the condensation's inside its
//! "factorizing" stage), and a stop from [`Progress`] lands between two of them.
//!
//! Depends on: `model` (its FE model and file), `fem` directly (solver options, stress
//! recovery, mesh quality) and `crate::muscles`; never on HTTP, jobs or datasets.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::fem;
use crate::model::fe::{
    body_maxima, CondensedPose, CondensedSegments, ElbowFe, LoadRange, MeshFacts, NonlinearRecord,
    PoseSolution, TissueStress, REFERENCE_LOAD_N,
};
use crate::model::file::JointModel;
use crate::model::mesher::Tissue;
use crate::model::{ModelError, ModelFile, MuscleGroup};
use crate::muscles::Muscle;

/// SHA-256 of the engine's sources — `src/fem/`, `src/model/`, `src/sweep.rs`,
/// `src/muscles.rs` — computed by `build.rs` at build time (docs/MODEL.md, "Cached sweeps and
/// the engine hash", says which files and why). Part of [`SweepSettings::cache_key`], so a
/// change to the code that computes a sweep invalidates every cached sweep and the shipped
/// fixture, without anyone remembering to bump a number.
pub const ENGINE_SOURCE_HASH: &str = env!("ELBOW_EFFORT_ENGINE_SOURCE_HASH");

/// How the solves treat geometry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Geometry {
    /// Small displacements, the paper's (and the shipped datasets') solve.
    #[default]
    Linear,
    /// Large rotation: the linear solve, then the nonlinear re-solve of the full model.
    Nonlinear,
}

impl Geometry {
    /// Whether this is the linear default (left out of the settings' serialisation, so the
    /// cache keys of linear sweeps stay what they were).
    pub fn is_linear(&self) -> bool {
        *self == Geometry::Linear
    }
}

/// The method of the sparse solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Solver {
    /// Sparse Cholesky (hinge joint: on the condensed segments).
    #[default]
    Direct,
    /// PCG with the two-level p-multigrid preconditioner, every pose in full.
    Iterative,
}

impl Solver {
    /// Whether this is the direct default (left out of the settings' serialisation, so the
    /// cache keys of direct sweeps stay what they were).
    pub fn is_direct(&self) -> bool {
        *self == Solver::Direct
    }

    /// The FE solver options of this method (the iterative one at its default tolerance,
    /// relative residual 1e-10).
    pub fn options(self) -> fem::SolverOptions {
        match self {
            Solver::Direct => fem::SolverOptions::default(),
            Solver::Iterative => fem::SolverOptions {
                method: fem::SolverMethod::Iterative(fem::IterativeOptions::default()),
                ..fem::SolverOptions::default()
            },
        }
    }
}

/// What to sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSettings {
    /// Apertures, degrees.
    pub angles_deg: Vec<f64>,
    /// Mesh size, mm.
    pub h_mm: f64,
    /// Joint model.
    pub joint: JointModel,
    /// External wrist load of the table's forces, N (the paper: 150).
    pub load_n: f64,
    /// Load cases to run.
    pub load_cases: Vec<MuscleGroup>,
    /// Linear (default) or geometrically nonlinear solves.
    #[serde(default, skip_serializing_if = "Geometry::is_linear")]
    pub geometry: Geometry,
    /// Recover the stress fields (each solve's peak von Mises) and, where asked, the ParaView
    /// file; without, a hinge sweep is forces and statics only. Absent in older settings, which
    /// all recovered them; left out of the serialised form when true, so their keys stay.
    #[serde(default = "recover_fields", skip_serializing_if = "is_true")]
    pub fields: bool,
    /// Direct (default) or iterative sparse solves; left out of the serialised form when
    /// direct, so the keys of older settings stay.
    #[serde(default, skip_serializing_if = "Solver::is_direct")]
    pub solver: Solver,
}

fn recover_fields() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

/// The key of a model's condensed segments: the engine's sources, the model file, the mesh
/// size, the joint and the solver (what the condensation depends on, and nothing else). The
/// direct solver adds nothing, so the keys of segments cached before the choice existed stay.
/// Segments condensed by either solver give forces within 1e-6 of each other
/// (tests/model/iterative.rs), but an answer says which made it, so they are kept apart.
pub fn segments_key(file: &ModelFile, h_mm: f64, joint: JointModel, solver: Solver) -> String {
    let mut hasher = Sha256::new();
    hasher.update(format!("condensed segments, engine {ENGINE_SOURCE_HASH}\n"));
    hasher.update(file.canonical_json());
    hasher.update(format!("\nh {h_mm:?} joint {joint:?}"));
    if !solver.is_direct() {
        hasher.update(format!(" solver {solver:?}"));
    }
    hex(&hasher.finalize())
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Held by every meshing and factorisation of this process, so they run one at a time:
/// sequential runs are bit-identical, but concurrent ones in one process can get other METIS
/// orderings (tests/dataset/fe.rs) — seen to move forces by 1.8e-9 relative when the start-up
/// condensation of the cache overlapped a solve job. One at a time, every result is a
/// sequential run's to the last bit.
static FE_BUILD: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn one_build_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    FE_BUILD.lock().unwrap_or_else(|e| e.into_inner())
}

/// Meshes and condenses `file` at `h_mm` (hinge joint) with `solver`: the condensed segments a
/// pose solve needs, without the factorisations.
pub fn condensed_segments(
    file: &ModelFile,
    h_mm: f64,
    solver: Solver,
) -> Result<CondensedSegments, SweepError> {
    let _alone = one_build_at_a_time();
    let elbow = ElbowFe::build(file, h_mm, JointModel::Hinge)?;
    Ok(elbow.condense(solver.options())?.into_segments())
}

impl SweepSettings {
    /// The model file's own sweep: its angles, mesh size and joint, both load cases, 150 N.
    pub fn of_model(file: &ModelFile) -> Self {
        Self {
            angles_deg: file.sweep.angles_deg.clone(),
            h_mm: file.mesh.h_mm,
            joint: file.joint.model,
            load_n: REFERENCE_LOAD_N,
            load_cases: vec![MuscleGroup::Flexors, MuscleGroup::Extensors],
            geometry: Geometry::Linear,
            fields: true,
            solver: Solver::Direct,
        }
    }

    /// A hash of the model, these settings and the engine's sources: the key of cached
    /// results.
    pub fn cache_key(&self, file: &ModelFile) -> String {
        let mut hasher = Sha256::new();
        hasher.update(format!("engine {ENGINE_SOURCE_HASH}\n"));
        hasher.update(file.canonical_json());
        hasher.update(serde_json::to_string(self).expect("settings serialize"));
        hex(&hasher.finalize())
    }
}

/// Why a sweep stopped.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("stopped during {stage}: {reason}")]
    Interrupted { stage: String, reason: String },
    #[error("invalid sweep settings: {0}")]
    Settings(String),
}

/// Progress sink: called with a stage name and the overall fraction done (0–1); an error stops
/// the sweep at that point.
pub trait Progress: Sync {
    fn report(&self, stage: &str, fraction: f64) -> Result<(), String>;
}

/// A progress sink that never stops anything.
pub struct Silent;

impl Progress for Silent {
    fn report(&self, _stage: &str, _fraction: f64) -> Result<(), String> {
        Ok(())
    }
}

impl<F: Fn(&str, f64) -> Result<(), String> + Sync> Progress for F {
    fn report(&self, stage: &str, fraction: f64) -> Result<(), String> {
        self(stage, fraction)
    }
}

fn step(progress: &dyn Progress, stage: &str, fraction: f64) -> Result<(), SweepError> {
    progress
        .report(stage, fraction.clamp(0.0, 1.0))
        .map_err(|reason| SweepError::Interrupted {
            stage: stage.to_string(),
            reason,
        })
}

/// One row of the table: one muscle at one angle in one load case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    pub angle_deg: f64,
    pub load_case: MuscleGroup,
    pub muscle: Muscle,
    /// Force with the reference load and gravity, N.
    pub force_n: f64,
    /// Force from gravity alone, N.
    pub gravity_n: f64,
    /// Force per newton of wrist load, N/N.
    pub per_newton: f64,
    pub length_mm: f64,
    pub moment_arm_mm: f64,
    /// Switched off in compression (tension only).
    pub slack: bool,
}

/// Statics and field results of one solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolveRecord {
    pub angle_deg: f64,
    pub load_case: MuscleGroup,
    pub external_moment_nmm: f64,
    pub muscle_moment_nmm: f64,
    pub joint_moment_nmm: f64,
    pub joint_reaction_n: [f64; 3],
    pub wrist_displacement_mm: [f64; 3],
    /// The wrist's rotation about the elbow axis beyond the rigid pose, degrees, positive when
    /// the deformation opens the elbow ([`crate::model::fe::wrist_rotation_deg`]; `None` only in
    /// results of older engines).
    #[serde(default)]
    pub wrist_rotation_deg: Option<f64>,
    /// Largest nodal von Mises stress per body, MPa: the larger of its bone's and its
    /// cartilage's, each averaged over its own elements (`stresses` has both).
    pub max_von_mises_mpa: BTreeMap<String, f64>,
    /// Peak von Mises stresses per body and tissue, overall and away from the spider patches
    /// (empty only in results of older engines).
    #[serde(default)]
    pub stresses: Vec<TissueStress>,
    pub relative_residual: f64,
    /// The slack set in force: the muscles switched off by the tension-only search.
    #[serde(default)]
    pub slack: Vec<Muscle>,
    /// Slack sets the tension-only search solved to find it.
    #[serde(default)]
    pub tension_sets_solved: usize,
    /// The wrist loads, N, over which that slack set — hence the rows' split
    /// F = F_g + w·F_u — is the FE's answer (`None` only in results of older engines).
    #[serde(default)]
    pub split_valid_loads_n: Option<LoadRange>,
    /// The nonlinear re-solve's record (nonlinear sweeps only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nonlinear: Option<NonlinearRecord>,
}

/// Size and quality of the mesh a sweep ran on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshSummary {
    pub h_mm: f64,
    pub nodes: usize,
    pub tet10_elements: usize,
    /// Elements over the paper's Jacobian limit 1 − J/J_ideal > 0.6.
    pub elements_over_quality_limit: usize,
    pub worst_quality: f64,
}

/// Wall-clock seconds per stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SweepTimings {
    pub meshing_s: f64,
    pub factorizing_s: f64,
    pub solving_s: f64,
    pub recovering_s: f64,
    pub total_s: f64,
}

/// A finished sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    /// [`SweepSettings::cache_key`] of the inputs.
    pub key: String,
    pub model_name: String,
    pub model_hash: String,
    pub settings: SweepSettings,
    pub mesh: MeshSummary,
    /// Forearm mass (kg) and its centre of mass as a fraction of the elbow–wrist distance.
    pub forearm_mass_kg: f64,
    pub forearm_com_ratio: f64,
    pub rows: Vec<SweepRow>,
    pub solves: Vec<SolveRecord>,
    pub timings: SweepTimings,
}

/// Runs the sweep of `settings` on `file`.
pub fn run(
    file: &ModelFile,
    settings: &SweepSettings,
    progress: &dyn Progress,
) -> Result<SweepResult, SweepError> {
    run_with_field(file, settings, progress, false).map(|(result, _)| result)
}

/// [`run`], and with `vtu` also the ParaView `.vtu` of the first configuration solved (the first
/// angle of the first load case): displacement, von Mises, rod forces.
pub fn run_with_field(
    file: &ModelFile,
    settings: &SweepSettings,
    progress: &dyn Progress,
    vtu: bool,
) -> Result<(SweepResult, Option<Vec<u8>>), SweepError> {
    run_keeping_segments(file, settings, progress, vtu).map(|(result, field, _)| (result, field))
}

/// A sweep's result, its ParaView file (when asked) and its condensed segments (hinge joint).
pub type SweepWithSegments = (SweepResult, Option<Vec<u8>>, Option<CondensedSegments>);

/// [`run_with_field`], handing back the condensed segments it made (hinge joint), for a cache.
/// Without [`SweepSettings::fields`] neither stresses nor the `.vtu` are recovered.
pub fn run_keeping_segments(
    file: &ModelFile,
    settings: &SweepSettings,
    progress: &dyn Progress,
    vtu: bool,
) -> Result<SweepWithSegments, SweepError> {
    validate(settings)?;
    let _alone = one_build_at_a_time();
    let start = Instant::now();
    let mut timings = SweepTimings::default();
    step(progress, "meshing", 0.0)?;
    let elbow = ElbowFe::build(file, settings.h_mm, settings.joint)?;
    timings.meshing_s = start.elapsed().as_secs_f64();
    let mesh = mesh_summary(&elbow.mesh_facts());
    step(progress, "assembling", 0.05)?;
    let cases = cases_of(settings);
    let (solutions, stresses, field, nonlinear, segments) =
        match (settings.geometry, settings.joint) {
            (Geometry::Nonlinear, _) => {
                let (solutions, stresses, field, nonlinear) =
                    solve_each_nonlinearly(&elbow, settings, &cases, progress, &mut timings)?;
                (solutions, stresses, field, nonlinear, None)
            }
            (Geometry::Linear, JointModel::Hinge) => {
                let (solutions, stresses, field, segments) =
                    solve_condensed(&elbow, settings, &cases, progress, &mut timings, vtu)?;
                let (solutions, stresses, field, nonlinear) =
                    with_no_record((solutions, stresses, field));
                (solutions, stresses, field, nonlinear, segments)
            }
            (Geometry::Linear, _) => {
                let (solutions, stresses, field, nonlinear) = with_no_record(solve_each_in_full(
                    &elbow,
                    settings,
                    &cases,
                    progress,
                    &mut timings,
                    vtu,
                )?);
                (solutions, stresses, field, nonlinear, None)
            }
        };
    let (rows, solves) = tabulate(&solutions, stresses, nonlinear);
    timings.total_s = start.elapsed().as_secs_f64();
    step(progress, "done", 1.0)?;
    let result = SweepResult {
        key: settings.cache_key(file),
        model_name: file.name.clone(),
        model_hash: file.model_hash(),
        settings: settings.clone(),
        mesh,
        forearm_mass_kg: elbow.forearm.mass_kg,
        forearm_com_ratio: forearm_com_ratio(&elbow.file, elbow.forearm.centre_of_mass.coords),
        rows,
        solves,
        timings,
    };
    Ok((result, field, segments))
}

/// A hinge sweep without fields on condensed segments already made (`segments` of `file` at
/// `settings.h_mm`, e.g. from a cache): every pose a dense solve, nothing meshed, factorised or
/// recovered. The result is [`run`]'s for the same settings, to the last bit.
pub fn run_on_segments(
    file: &ModelFile,
    segments: &CondensedSegments,
    settings: &SweepSettings,
    progress: &dyn Progress,
) -> Result<SweepResult, SweepError> {
    validate(settings)?;
    if settings.joint != JointModel::Hinge || settings.fields || !settings.geometry.is_linear() {
        return Err(SweepError::Settings(
            "only a linear hinge sweep without fields runs on condensed segments".into(),
        ));
    }
    let data = segments.data();
    if data.file.model_hash() != file.model_hash() || data.mesh.h_mm != settings.h_mm {
        return Err(SweepError::Settings(
            "the condensed segments are of another model or mesh size".into(),
        ));
    }
    let start = Instant::now();
    let cases = cases_of(settings);
    let mut solutions = Vec::with_capacity(cases.len());
    for (i, &(angle, group)) in cases.iter().enumerate() {
        step(progress, "solving", i as f64 / cases.len() as f64)?;
        solutions.push(segments.solve(angle, group, settings.load_n)?);
    }
    let stresses = vec![Vec::new(); solutions.len()];
    let nonlinear = vec![None; solutions.len()];
    let (rows, solves) = tabulate(&solutions, stresses, nonlinear);
    let total_s = start.elapsed().as_secs_f64();
    step(progress, "done", 1.0)?;
    Ok(SweepResult {
        key: settings.cache_key(file),
        model_name: file.name.clone(),
        model_hash: file.model_hash(),
        settings: settings.clone(),
        mesh: mesh_summary(&data.mesh),
        forearm_mass_kg: data.forearm_mass_kg,
        forearm_com_ratio: forearm_com_ratio(file, nalgebra::Vector3::from(data.forearm_com_f)),
        rows,
        solves,
        timings: SweepTimings {
            solving_s: total_s,
            total_s,
            ..SweepTimings::default()
        },
    })
}

/// Every (angle, load case) of a sweep, load case by load case.
fn cases_of(settings: &SweepSettings) -> Vec<(f64, MuscleGroup)> {
    settings
        .load_cases
        .iter()
        .flat_map(|&g| settings.angles_deg.iter().map(move |&a| (a, g)))
        .collect()
}

fn validate(settings: &SweepSettings) -> Result<(), SweepError> {
    if settings.angles_deg.is_empty() {
        return Err(SweepError::Settings("no angles".into()));
    }
    if let Some(a) = settings
        .angles_deg
        .iter()
        .find(|a| !(a.is_finite() && (0.0..=180.0).contains(*a)))
    {
        return Err(SweepError::Settings(format!(
            "angle {a} is not an aperture in 0–180°"
        )));
    }
    if settings.load_cases.is_empty() {
        return Err(SweepError::Settings("no load case".into()));
    }
    if !(settings.load_n.is_finite() && settings.load_n >= 0.0) {
        return Err(SweepError::Settings(format!(
            "load {} N is not a load",
            settings.load_n
        )));
    }
    Ok(())
}

type Solved = (Vec<PoseSolution>, Vec<Vec<TissueStress>>, Option<Vec<u8>>);

type SolvedCondensed = (
    Vec<PoseSolution>,
    Vec<Vec<TissueStress>>,
    Option<Vec<u8>>,
    Option<CondensedSegments>,
);

fn solve_condensed(
    elbow: &ElbowFe,
    settings: &SweepSettings,
    cases: &[(f64, MuscleGroup)],
    progress: &dyn Progress,
    timings: &mut SweepTimings,
    vtu: bool,
) -> Result<SolvedCondensed, SweepError> {
    let t = Instant::now();
    step(progress, "factorizing", 0.1)?;
    // The iterative method's block solves of the condensation report inside 0.1–0.6.
    let monitor = |fraction: f64| progress.report("factorizing", 0.1 + 0.5 * fraction);
    let mut condensed = elbow
        .condense_monitored(settings.solver.options(), Some(&monitor))
        .map_err(|e| interrupted_or(e, "factorizing"))?;
    timings.factorizing_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut solutions = Vec::with_capacity(cases.len());
    let mut poses: Vec<CondensedPose> = Vec::with_capacity(cases.len());
    for (i, &(angle, group)) in cases.iter().enumerate() {
        step(
            progress,
            "solving",
            0.6 + 0.1 * i as f64 / cases.len() as f64,
        )?;
        let (solution, pose) = condensed.solve(angle, group, settings.load_n)?;
        solutions.push(solution);
        poses.push(pose);
    }
    timings.solving_s = t.elapsed().as_secs_f64();
    if !settings.fields {
        let stresses = vec![Vec::new(); solutions.len()];
        return Ok((solutions, stresses, None, Some(condensed.into_segments())));
    }
    let t = Instant::now();
    step(progress, "recovering", 0.7)?;
    let stresses = condensed.recover_stresses(&poses)?;
    let field = match vtu {
        true => Some(condensed.pose_vtu(&poses[0], &solutions[0])?),
        false => None,
    };
    timings.recovering_s = t.elapsed().as_secs_f64();
    Ok((solutions, stresses, field, Some(condensed.into_segments())))
}

fn solve_each_in_full(
    elbow: &ElbowFe,
    settings: &SweepSettings,
    cases: &[(f64, MuscleGroup)],
    progress: &dyn Progress,
    timings: &mut SweepTimings,
    vtu: bool,
) -> Result<Solved, SweepError> {
    let t = Instant::now();
    let mut solutions = Vec::with_capacity(cases.len());
    let mut stresses = Vec::with_capacity(cases.len());
    let mut field = None;
    let share = 0.9 / cases.len() as f64;
    for (i, &(angle, group)) in cases.iter().enumerate() {
        let start = 0.1 + share * i as f64;
        step(progress, "solving", start)?;
        // Each block of iterations reports inside this pose's share (the tension-only loop's
        // repeated solves each sweep it again; the fraction never passes the next pose's).
        let monitor = |p: fem::IterationProgress| {
            progress.report("solving", (start + share * p.fraction()).clamp(0.0, 1.0))
        };
        let (solution, pose) = elbow
            .solve_full_monitored(
                angle,
                group,
                settings.load_n,
                settings.solver.options(),
                Some(&monitor),
            )
            .map_err(|e| interrupted_or(e, "solving"))?;
        let maxima = elbow.full_pose_stresses(&pose);
        if vtu && field.is_none() {
            field = Some(elbow.full_pose_vtu(&pose, &solution));
        }
        solutions.push(solution);
        stresses.push(maxima);
    }
    timings.solving_s = t.elapsed().as_secs_f64();
    Ok((solutions, stresses, field))
}

/// A stop the progress sink asked for in the middle of an iterative solve is the sweep's
/// interruption, as between two poses; every other error stays what it is.
fn interrupted_or(e: ModelError, stage: &str) -> SweepError {
    match e {
        ModelError::Fem(fem::FemError::Interrupted(reason)) => SweepError::Interrupted {
            stage: stage.to_string(),
            reason,
        },
        other => SweepError::Model(other),
    }
}

/// A linear strategy's result with no nonlinear record per pose.
fn with_no_record((solutions, stresses, field): Solved) -> SolvedWithRecords {
    let none = vec![None; solutions.len()];
    (solutions, stresses, field, none)
}

type SolvedWithRecords = (
    Vec<PoseSolution>,
    Vec<Vec<TissueStress>>,
    Option<Vec<u8>>,
    Vec<Option<NonlinearRecord>>,
);

/// Every pose solved linearly in full, then re-solved geometrically nonlinearly; the table
/// holds the nonlinear forces.
fn solve_each_nonlinearly(
    elbow: &ElbowFe,
    settings: &SweepSettings,
    cases: &[(f64, MuscleGroup)],
    progress: &dyn Progress,
    timings: &mut SweepTimings,
) -> Result<SolvedWithRecords, SweepError> {
    let t = Instant::now();
    // The solid blocks of both segments, in the order the nonlinear record lists them.
    let parts: Vec<(&String, Tissue)> = [&elbow.upper, &elbow.forearm]
        .into_iter()
        .flat_map(|segment| {
            segment
                .block_bodies
                .iter()
                .zip(segment.block_tissues.iter().copied())
        })
        .collect();
    let (mut solutions, mut stresses, mut records) = (Vec::new(), Vec::new(), Vec::new());
    for (i, &(angle, group)) in cases.iter().enumerate() {
        step(
            progress,
            "solving",
            0.1 + 0.9 * i as f64 / cases.len() as f64,
        )?;
        let (solution, _linear, record) = elbow.solve_full_nonlinear(
            angle,
            group,
            settings.load_n,
            fem::SolverOptions::default(),
            fem::nonlinear::NonlinearOptions::default(),
        )?;
        solutions.push(solution);
        stresses.push(nonlinear_tissue_stresses(&parts, &record));
        records.push(Some(record));
    }
    timings.solving_s = t.elapsed().as_secs_f64();
    Ok((solutions, stresses, None, records))
}

/// The nonlinear record's peak Cauchy von Mises per solid block, as peaks per body and tissue
/// (the larger of a body's blocks of one tissue). The maximum away from the spiders is not
/// computed on the nonlinear path: `None`.
fn nonlinear_tissue_stresses(
    parts: &[(&String, Tissue)],
    record: &NonlinearRecord,
) -> Vec<TissueStress> {
    let mut peaks: Vec<TissueStress> = Vec::new();
    for (&(body, tissue), &max) in parts.iter().zip(&record.block_max_von_mises_mpa) {
        match peaks
            .iter_mut()
            .find(|p| p.body == *body && p.tissue == tissue)
        {
            Some(peak) => peak.max_von_mises_mpa = peak.max_von_mises_mpa.max(max),
            None => peaks.push(TissueStress {
                body: body.clone(),
                tissue,
                max_von_mises_mpa: max,
                max_von_mises_away_from_spiders_mpa: None,
            }),
        }
    }
    peaks
}

fn tabulate(
    solutions: &[PoseSolution],
    stresses: Vec<Vec<TissueStress>>,
    nonlinear: Vec<Option<NonlinearRecord>>,
) -> (Vec<SweepRow>, Vec<SolveRecord>) {
    let mut rows = Vec::new();
    let mut solves = Vec::new();
    for ((s, stresses), nonlinear) in solutions.iter().zip(stresses).zip(nonlinear) {
        for m in &s.muscles {
            rows.push(SweepRow {
                angle_deg: s.aperture_deg,
                load_case: s.load_case,
                muscle: m.muscle,
                force_n: m.force_n,
                gravity_n: m.gravity_n,
                per_newton: m.per_newton,
                length_mm: m.length_mm,
                moment_arm_mm: m.moment_arm_mm,
                slack: m.slack,
            });
        }
        solves.push(SolveRecord {
            angle_deg: s.aperture_deg,
            load_case: s.load_case,
            external_moment_nmm: s.balance.external_moment_nmm,
            muscle_moment_nmm: s.balance.muscle_moment_nmm,
            joint_moment_nmm: s.balance.joint_moment_nmm,
            joint_reaction_n: s.joint_reaction_n,
            wrist_displacement_mm: s.wrist_displacement_mm,
            wrist_rotation_deg: Some(s.wrist_rotation_deg),
            max_von_mises_mpa: body_maxima(&stresses),
            stresses,
            relative_residual: s.relative_residual,
            slack: s.tension_only.slack.clone(),
            tension_sets_solved: s.tension_only.sets_solved,
            split_valid_loads_n: Some(s.tension_only.valid_loads),
            nonlinear,
        });
    }
    (rows, solves)
}

fn mesh_summary(mesh: &MeshFacts) -> MeshSummary {
    MeshSummary {
        h_mm: mesh.h_mm,
        nodes: mesh.nodes,
        tet10_elements: mesh.tet10_elements,
        elements_over_quality_limit: mesh.elements_over_quality_limit,
        worst_quality: mesh.worst_quality,
    }
}

/// a/b of the paper's Eq. 6: the forearm's centre of mass (frame F) projected on the
/// elbow–wrist line, as a fraction of the elbow–wrist distance.
fn forearm_com_ratio(file: &ModelFile, com_f: nalgebra::Vector3<f64>) -> f64 {
    let wrist = nalgebra::Vector3::from(file.wrist_f);
    com_f.dot(&wrist) / wrist.norm_squared()
}
