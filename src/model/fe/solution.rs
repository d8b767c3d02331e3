//! What a solved pose reports: the muscle forces (gravity and per-newton parts), the statics
//! about the elbow axis, the joint reaction and the wrist displacement; the reference load and
//! the load direction of the paper's two load cases.
//!
//! Plain results shared by both solve strategies. Depends on: the muscle ids and paths
//! (`muscles`, `model::muscle`) and the tension-only search's result (`super::tension`).

use nalgebra::Vector3;
use serde::Serialize;

use super::tension::{LoadRange, TensionOnly};
use crate::model::muscle::{Muscle, MuscleGroup, MusclePath};

/// Reference external load of the paper's design of experiment, N.
pub const REFERENCE_LOAD_N: f64 = 150.0;

/// Direction (world, unit) of the external wrist load in a load case: down for flexors.
pub fn load_direction(group: MuscleGroup) -> Vector3<f64> {
    match group {
        MuscleGroup::Flexors => Vector3::new(0.0, -1.0, 0.0),
        MuscleGroup::Extensors => Vector3::new(0.0, 1.0, 0.0),
    }
}

/// Forces and statics of one solved pose and load case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseSolution {
    pub aperture_deg: f64,
    pub load_case: MuscleGroup,
    /// External wrist load of the `combined` case, N.
    pub load_n: f64,
    pub muscles: Vec<MuscleForce>,
    /// Statics of the combined case (load + gravity).
    pub balance: Balance,
    /// Force the humerus applies to the forearm through the joint, world frame, N.
    pub joint_reaction_n: [f64; 3],
    /// Displacement of the wrist point, world frame, mm.
    pub wrist_displacement_mm: [f64; 3],
    /// The wrist's rotation about the elbow axis beyond the rigid pose, degrees, positive when
    /// the deformation opens the elbow (raises the aperture): the wrist point's displacement
    /// along the direction the rigid pose would move it as α grows, over its distance from the
    /// axis ([`wrist_rotation_deg`]).
    pub wrist_rotation_deg: f64,
    /// Largest relative residual of the solves behind this result.
    pub relative_residual: f64,
    /// How the tension-only search ended.
    pub tension_only: TensionRecord,
}

/// The tension-only search of one pose: the slack set in force, how many sets it solved to
/// find it, and the wrist loads over which that set — hence the split F = F_g + w·F_u of
/// [`MuscleForce`] — is the FE's answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TensionRecord {
    /// The muscles switched off (slack) in the answer.
    pub slack: Vec<Muscle>,
    /// Slack sets solved, the answer's included (1: every rod in tension at the first solve).
    pub sets_solved: usize,
    /// Where the slack set stays right, N of wrist load.
    pub valid_loads: LoadRange,
}

/// The record of a tension-only search whose rod i is `paths[i]`.
pub(super) fn tension_record<S>(paths: &[MusclePath], t: &TensionOnly<S>) -> TensionRecord {
    TensionRecord {
        slack: paths
            .iter()
            .zip(&t.slack)
            .filter(|(_, &off)| off)
            .map(|(p, _)| p.id)
            .collect(),
        sets_solved: t.tried.len(),
        valid_loads: t.valid_loads,
    }
}

/// One muscle's result in a pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MuscleForce {
    pub muscle: Muscle,
    /// Force with the load and gravity together, N (tension positive).
    pub force_n: f64,
    /// Force from gravity alone, N.
    pub gravity_n: f64,
    /// Force per newton of external wrist load, N/N.
    pub per_newton: f64,
    /// Whole path length, mm.
    pub length_mm: f64,
    /// dL/dα, mm per rad (positive for flexors).
    pub moment_arm_mm: f64,
    /// Switched off (force 0): in compression with it on, and compressed — not stretched — by
    /// the displacements of the answer (tension only).
    pub slack: bool,
}

/// The rotation about the elbow axis (unit `axis` through `centre`) that a displacement `u` of
/// the posed wrist point `wrist` amounts to, degrees, positive when it opens the elbow. A
/// growing aperture α moves the wrist along ∂x/∂α = −a × r (r = wrist − centre; posing turns
/// the forearm by +θ = 180° − α about a), so Δα = −(a × r)·u / |a × r|², |a × r| being the
/// wrist's distance from the axis. Exact for a rigid rotation of the forearm about the axis
/// (to first order, as the linear solve is); the part of `u` along the axis or towards it is
/// not a rotation about it and does not count.
pub fn wrist_rotation_deg(
    axis: Vector3<f64>,
    centre: Vector3<f64>,
    wrist: Vector3<f64>,
    u: Vector3<f64>,
) -> f64 {
    let opening = -axis.cross(&(wrist - centre));
    (opening.dot(&u) / opening.norm_squared()).to_degrees()
}

/// Moments about the elbow axis (flexing positive), N·mm: the muscles and the joint together
/// must supply what the load and gravity demand.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Balance {
    /// −(moment of the wrist load and the forearm's weight): what must be supplied.
    pub external_moment_nmm: f64,
    /// Σ F_i·r_i.
    pub muscle_moment_nmm: f64,
    /// Moment of the joint reaction.
    pub joint_moment_nmm: f64,
}

impl Balance {
    /// |muscle + joint − external| / |external|.
    pub fn relative_error(&self) -> f64 {
        let supplied = self.muscle_moment_nmm + self.joint_moment_nmm;
        (supplied - self.external_moment_nmm).abs() / self.external_moment_nmm.abs().max(1e-12)
    }

    /// Share of the external moment the muscles carry.
    pub fn muscle_share(&self) -> f64 {
        self.muscle_moment_nmm / self.external_moment_nmm
    }
}

/// The muscles' results from per-rod (gravity, per newton) forces, rod i being `paths[i]`.
pub(super) fn muscle_forces(
    paths: &[MusclePath],
    slack: &[bool],
    forces: impl Fn(usize) -> (f64, f64),
    load_n: f64,
) -> Vec<MuscleForce> {
    paths
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let (gravity_n, per_newton) = forces(i);
            MuscleForce {
                muscle: p.id,
                force_n: gravity_n + load_n * per_newton,
                gravity_n,
                per_newton,
                length_mm: p.length_mm,
                moment_arm_mm: p.moment_arm_mm,
                slack: slack[i],
            }
        })
        .collect()
}
