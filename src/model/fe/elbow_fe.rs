//! The meshed, equipped elbow ([`ElbowFe`]): both segments as FE models with their spiders,
//! the muscle set and the kinematics, for one joint model. What a pose needs whichever way it
//! is solved: the muscles and paths of a load case, the rod sections, gravity, the external
//! moment, and the pose's result.
//!
//! Depends on: the rest of `model` (file, meshes, muscles, posing), the muscle ids
//! (`muscles`), the segment FE models, spiders and result types of this folder
//! (`super::segment`, `super::spiders`, `super::solution`) and `fem`; the solve strategies
//! build on it.

use nalgebra::{Point3, Vector3};

use super::segment::{segment_fe, SegmentFe};
use super::solution::{
    load_direction, wrist_rotation_deg, Balance, MuscleForce, PoseSolution, TensionRecord,
};
use super::spiders::Spiders;
use crate::fem::{self, RodSection};
use crate::model::elbow::ElbowMeshes;
use crate::model::error::ModelError;
use crate::model::file::{JointModel, ModelFile};
use crate::model::muscle::{Muscle, MuscleGroup, MusclePath, MuscleSet};
use crate::model::pose::{flexion_rad, Kinematics};

/// The meshed, equipped elbow for one joint model; poses are made from it.
#[derive(Debug, Clone)]
pub struct ElbowFe {
    pub file: ModelFile,
    pub meshes: ElbowMeshes,
    pub kin: Kinematics,
    pub muscles: MuscleSet,
    pub joint: JointModel,
    pub upper: SegmentFe,
    pub forearm: SegmentFe,
    /// The spiders' independent nodes in `upper.fem` and `forearm.fem`.
    pub(super) spiders: Spiders,
}

fn p3(p: [f64; 3]) -> Point3<f64> {
    Point3::from(p)
}

/// A vector as the `[f64; 3]` that `fem` takes.
pub(super) fn arr(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl ElbowFe {
    /// Meshes and equips the model at mesh size `h_mm` for `joint`.
    pub fn build(file: &ModelFile, h_mm: f64, joint: JointModel) -> Result<Self, ModelError> {
        let meshes = ElbowMeshes::build(file, h_mm)?;
        let kin = Kinematics::new(file);
        let muscles = MuscleSet::new(file);
        let mut upper = segment_fe(file, &meshes.upper_arm);
        let mut forearm = segment_fe(file, &meshes.forearm);
        let interfaces = meshes.interfaces(file);
        let spiders = Spiders::attach(&mut upper.fem, &mut forearm.fem, &interfaces, &kin, joint)?;
        Ok(Self {
            file: file.clone(),
            meshes,
            kin,
            muscles,
            joint,
            upper,
            forearm,
            spiders,
        })
    }

    /// The muscles of a load case that this model has.
    pub fn group_muscles(&self, group: MuscleGroup) -> Vec<Muscle> {
        self.muscles
            .ids()
            .into_iter()
            .filter(|m| m.group() == group)
            .collect()
    }

    /// Muscle paths at an aperture, for the muscles of `group`.
    pub fn paths(&self, aperture_deg: f64, group: MuscleGroup) -> Vec<MusclePath> {
        self.group_muscles(group)
            .into_iter()
            .filter_map(|m| self.muscles.path(m, aperture_deg))
            .collect()
    }

    /// ROD section of a muscle: E and A from the file, stiffness length = whole path length.
    pub(super) fn rod_section(&self, path: &MusclePath) -> RodSection {
        RodSection {
            youngs_modulus: self.file.rod.young_mpa,
            area: self.file.rod.area_mm2,
            stiffness_length: Some(path.length_mm),
            tension_only: true,
        }
    }

    /// World gravity vector, mm/s².
    pub fn gravity(&self) -> Vector3<f64> {
        Vector3::from(self.file.gravity_mm_s2)
    }

    /// The external moment (flexing positive, negated: what muscles and joint must supply) of
    /// a wrist load `load_n` in `group`'s direction plus the forearm's weight, at an aperture.
    pub fn external_moment_nmm(&self, aperture_deg: f64, group: MuscleGroup, load_n: f64) -> f64 {
        self.statics()
            .external_moment_nmm(aperture_deg, group, load_n)
    }

    /// What the statics of a pose need of this model (shared with the condensed segments,
    /// which keep it without the meshes).
    pub(super) fn statics(&self) -> Statics {
        Statics {
            kin: self.kin,
            wrist_f: p3(self.file.wrist_f),
            forearm_com_f: self.forearm.centre_of_mass,
            forearm_mass_kg: self.forearm.mass_kg,
            gravity: self.gravity(),
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn pose_solution(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
        muscles: Vec<MuscleForce>,
        joint: fem::recover::Wrench,
        wrist_displacement_mm: [f64; 3],
        relative_residual: f64,
        tension_only: TensionRecord,
    ) -> PoseSolution {
        self.statics().pose_solution(
            aperture_deg,
            group,
            load_n,
            muscles,
            joint,
            wrist_displacement_mm,
            relative_residual,
            tension_only,
        )
    }
}

/// The rigid-body statics of a pose: the kinematics, the wrist point and the forearm's mass and
/// centre of mass (frame F), and gravity — the external moment and the balance of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Statics {
    pub(super) kin: Kinematics,
    pub(super) wrist_f: Point3<f64>,
    pub(super) forearm_com_f: Point3<f64>,
    pub(super) forearm_mass_kg: f64,
    /// World gravity, mm/s².
    pub(super) gravity: Vector3<f64>,
}

impl Statics {
    /// The external moment (flexing positive, negated: what muscles and joint must supply) of
    /// a wrist load `load_n` in `group`'s direction plus the forearm's weight, at an aperture.
    pub(super) fn external_moment_nmm(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
    ) -> f64 {
        let theta = flexion_rad(aperture_deg);
        let a = self.kin.axis.into_inner();
        let c = self.kin.centre;
        let wrist = self.kin.forearm_to_world(self.wrist_f, theta);
        let com = self.kin.forearm_to_world(self.forearm_com_f, theta);
        let weight = self.gravity * (self.forearm_mass_kg * 1e-3);
        let load = load_direction(group) * load_n;
        let moment = a.dot(&((wrist - c).cross(&load))) + a.dot(&((com - c).cross(&weight)));
        -moment
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn pose_solution(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
        muscles: Vec<MuscleForce>,
        joint: fem::recover::Wrench,
        wrist_displacement_mm: [f64; 3],
        relative_residual: f64,
        tension_only: TensionRecord,
    ) -> PoseSolution {
        let a = self.kin.axis.into_inner();
        let balance = Balance {
            external_moment_nmm: self.external_moment_nmm(aperture_deg, group, load_n),
            muscle_moment_nmm: muscles.iter().map(|m| m.force_n * m.moment_arm_mm).sum(),
            joint_moment_nmm: a.dot(&Vector3::from(joint.moment)),
        };
        let wrist = self
            .kin
            .forearm_to_world(self.wrist_f, flexion_rad(aperture_deg));
        let wrist_rotation_deg = wrist_rotation_deg(
            a,
            self.kin.centre.coords,
            wrist.coords,
            Vector3::from(wrist_displacement_mm),
        );
        PoseSolution {
            aperture_deg,
            load_case: group,
            load_n,
            muscles,
            balance,
            joint_reaction_n: joint.force,
            wrist_displacement_mm,
            wrist_rotation_deg,
            relative_residual,
            tension_only,
        }
    }
}
