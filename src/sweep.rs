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
//! Depends on: `model` (its FE model and file), `fem` directly (solver options, stress
//! recovery, mesh quality) and `crate::muscles`; never on HTTP, jobs or datasets.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::fem;
use crate::model::fe::{
    body_maxima, CondensedPose, ElbowFe, LoadRange, NonlinearRecord, PoseSolution, TissueStress,
    REFERENCE_LOAD_N,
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
        }
    }

    /// A hash of the model, these settings and the engine's sources: the key of cached
    /// results.
    pub fn cache_key(&self, file: &ModelFile) -> String {
        let mut hasher = Sha256::new();
        hasher.update(format!("engine {ENGINE_SOURCE_HASH}\n"));
        hasher.update(file.canonical_json());
        hasher.update(serde_json::to_string(self).expect("settings serialize"));
        hasher
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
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
    validate(settings)?;
    let start = Instant::now();
    let mut timings = SweepTimings::default();
    step(progress, "meshing", 0.0)?;
    let elbow = ElbowFe::build(file, settings.h_mm, settings.joint)?;
    timings.meshing_s = start.elapsed().as_secs_f64();
    let mesh = mesh_summary(&elbow);
    step(progress, "assembling", 0.05)?;
    let cases: Vec<(f64, MuscleGroup)> = settings
        .load_cases
        .iter()
        .flat_map(|&g| settings.angles_deg.iter().map(move |&a| (a, g)))
        .collect();
    let (solutions, stresses, field, nonlinear) = match (settings.geometry, settings.joint) {
        (Geometry::Nonlinear, _) => {
            solve_each_nonlinearly(&elbow, settings, &cases, progress, &mut timings)?
        }
        (Geometry::Linear, JointModel::Hinge) => with_no_record(solve_condensed(
            &elbow,
            settings,
            &cases,
            progress,
            &mut timings,
            vtu,
        )?),
        (Geometry::Linear, JointModel::CartilageTies) => with_no_record(solve_each_in_full(
            &elbow,
            settings,
            &cases,
            progress,
            &mut timings,
            vtu,
        )?),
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
        forearm_com_ratio: forearm_com_ratio(&elbow),
        rows,
        solves,
        timings,
    };
    Ok((result, field))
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

fn solve_condensed(
    elbow: &ElbowFe,
    settings: &SweepSettings,
    cases: &[(f64, MuscleGroup)],
    progress: &dyn Progress,
    timings: &mut SweepTimings,
    vtu: bool,
) -> Result<Solved, SweepError> {
    let t = Instant::now();
    step(progress, "factorizing", 0.1)?;
    let mut condensed = elbow.condense(fem::SolverOptions::default())?;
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
    let t = Instant::now();
    step(progress, "recovering", 0.7)?;
    let stresses = condensed.recover_stresses(&poses)?;
    let field = match vtu {
        true => Some(condensed.pose_vtu(&poses[0], &solutions[0])?),
        false => None,
    };
    timings.recovering_s = t.elapsed().as_secs_f64();
    Ok((solutions, stresses, field))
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
    for (i, &(angle, group)) in cases.iter().enumerate() {
        step(
            progress,
            "solving",
            0.1 + 0.9 * i as f64 / cases.len() as f64,
        )?;
        let (solution, pose) =
            elbow.solve_full(angle, group, settings.load_n, fem::SolverOptions::default())?;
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

fn mesh_summary(elbow: &ElbowFe) -> MeshSummary {
    let quality: Vec<_> = fem::quality::summary(&elbow.upper.fem)
        .into_iter()
        .chain(fem::quality::summary(&elbow.forearm.fem))
        .collect();
    MeshSummary {
        h_mm: elbow.meshes.h_mm,
        nodes: elbow.upper.mesh_nodes + elbow.forearm.mesh_nodes,
        tet10_elements: quality.iter().map(|q| q.elements).sum(),
        elements_over_quality_limit: quality.iter().map(|q| q.above_limit).sum(),
        worst_quality: quality.iter().map(|q| q.worst).fold(0.0, f64::max),
    }
}

/// a/b of the paper's Eq. 6: the forearm's centre of mass projected on the elbow–wrist line,
/// as a fraction of the elbow–wrist distance (forearm frame).
fn forearm_com_ratio(elbow: &ElbowFe) -> f64 {
    let wrist = nalgebra::Vector3::from(elbow.file.wrist_f);
    let com = elbow.forearm.centre_of_mass.coords;
    com.dot(&wrist) / wrist.norm_squared()
}
