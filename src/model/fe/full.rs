//! The full strategy: one pose assembled into one sparse FE model — upper arm, posed forearm,
//! the load case's rods and the joint (hinge spiders or cartilage ties) — and solved with
//! [`fem::System`] — by its direct (Cholesky) or iterative (PCG, p-multigrid) method, as the
//! options say. The reference, and the only way for the cartilage-tie joint, whose tie
//! pairs change with the pose, and for any iterative solve. Also the pose's joint reaction and its ParaView file.
//!
//! Depends on: the equipped elbow (`super::elbow_fe`), the result types (`super::solution`),
//! the tension-only loop (`super::tension`), the ParaView writer (`super::vtu`), the rest of
//! `model` (file, errors, posing), the muscle ids (`muscles`) and `fem`.

use super::elbow_fe::{arr, ElbowFe};
use super::solution::{load_direction, muscle_forces, tension_record, PoseSolution};
use super::tension::{solve_tension_only, RodSolve, TensionOnly};
use super::vtu::vtu_bytes;
use crate::fem::{self, Rbe2Dofs};
use crate::model::error::ModelError;
use crate::model::file::JointModel;
use crate::model::muscle::{Muscle, MuscleGroup};
use crate::model::pose::flexion_rad;

impl ElbowFe {
    /// Solves one pose and load case on the whole assembled model (reference path; any joint).
    pub fn solve_full(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
        opts: fem::SolverOptions,
    ) -> Result<(PoseSolution, FullPose), ModelError> {
        self.solve_full_monitored(aperture_deg, group, load_n, opts, None)
    }

    /// [`ElbowFe::solve_full`] with a monitor for an iterative method
    /// ([`fem::SolverMethod::Iterative`]): it hears every block of iterations of every solve of
    /// the tension-only loop, and an error from it stops the pose there.
    pub fn solve_full_monitored(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
        opts: fem::SolverOptions,
        monitor: Option<fem::IterationMonitor<'_>>,
    ) -> Result<(PoseSolution, FullPose), ModelError> {
        let mut full = self.full_model(aperture_deg, group);
        let cases = [
            fem::LoadCase::named("gravity").with_gravity(self.file.gravity_mm_s2),
            fem::LoadCase::named("unit_wrist_load")
                .with_force(full.wrist, arr(load_direction(group))),
        ];
        let mut system = fem::System::new(&full.model, opts)?;
        let paths = self.paths(aperture_deg, group);
        let mut assembled = AssembledRods {
            model: &mut full.model,
            system: &mut system,
            cases: &cases,
            monitor,
        };
        let tension = solve_tension_only(&mut assembled, paths.len(), load_n)?;
        let record = tension_record(&paths, &tension);
        let TensionOnly {
            solved: AssembledSolve { sols, .. },
            slack,
            forces,
            ..
        } = tension;
        let residual = sols.iter().map(|s| s.relative_residual).fold(0.0, f64::max);
        let combined_u: Vec<f64> = sols[0]
            .u
            .iter()
            .zip(&sols[1].u)
            .map(|(a, b)| a + load_n * b)
            .collect();
        let joint = self.full_joint_reaction(&full, &system, &cases, &sols, load_n)?;
        let muscles = muscle_forces(&paths, &slack, |i| forces[i], load_n);
        let wrist_u = [
            combined_u[3 * full.wrist],
            combined_u[3 * full.wrist + 1],
            combined_u[3 * full.wrist + 2],
        ];
        let solution = self.pose_solution(
            aperture_deg,
            group,
            load_n,
            muscles,
            joint,
            wrist_u,
            residual,
            record,
        );
        let combined_solution = fem::Solution {
            load_case: format!("{group}_{load_n}N_and_gravity"),
            u: combined_u,
            relative_residual: residual,
        };
        Ok((
            solution,
            FullPose {
                model: full.model,
                combined: combined_solution,
                forearm_offset: full.forearm_offset,
            },
        ))
    }

    /// Force and moment (about the elbow centre) the humerus applies to the forearm through
    /// the joint, in the combined case, from the joint RBE2s' reactions.
    fn full_joint_reaction(
        &self,
        full: &FullModel,
        system: &fem::System,
        cases: &[fem::LoadCase; 2],
        sols: &[fem::Solution],
        load_n: f64,
    ) -> Result<fem::recover::Wrench, ModelError> {
        let c = self.kin.centre;
        let mut total = fem::recover::Wrench {
            about: [c.x, c.y, c.z],
            ..Default::default()
        };
        for (k, scale) in [(0usize, 1.0), (1, load_n)] {
            let r = fem::recover::residual_forces(&full.model, system, &cases[k], &sols[k])?;
            for (force, rbe2) in fem::recover::rbe2_forces(&full.model, &r)
                .iter()
                .zip(&full.model.rbe2s)
            {
                if !full.joint_rbe2s.contains(&rbe2.name) {
                    continue;
                }
                // The residual at a dependent is the force the constraint applies to it; these
                // dependents are forearm nodes, so this is the joint's action on the forearm.
                let w = force.on_dependents.moved_to([c.x, c.y, c.z]);
                for i in 0..3 {
                    total.force[i] += scale * w.force[i];
                    total.moment[i] += scale * w.moment[i];
                }
            }
        }
        Ok(total)
    }

    /// The whole elbow at one pose as one FE model: upper-arm nodes, posed forearm nodes, the
    /// group's rods (humerus ends on the humerus frame node), and the joint.
    pub fn full_model(&self, aperture_deg: f64, group: MuscleGroup) -> FullModel {
        let theta = flexion_rad(aperture_deg);
        let mut model = self.upper.fem.clone();
        let offset = model.nodes.len();
        let posed = self.kin.pose_nodes(&self.forearm.fem.nodes, theta);
        model.nodes.extend(posed);
        for block in &self.forearm.fem.solids {
            let mut b = block.clone();
            for n in &mut b.connectivity {
                *n += offset;
            }
            model.add_solid(b);
        }
        let mut joint_rbe2s = Vec::new();
        for r in &self.forearm.fem.rbe2s {
            let deps = r.dependents.iter().map(|d| d + offset).collect();
            // A forearm hinge spider hangs on the humerus hinge node itself: both sides share
            // one independent node, which makes a ball joint at each hinge point.
            match self
                .spiders
                .forearm_hinges
                .iter()
                .position(|&h| h == r.independent)
            {
                Some(i) => {
                    let name = format!("forearm_{}", r.name);
                    model.add_rbe2(&name, self.spiders.upper_hinges[i], deps, r.dofs);
                    joint_rbe2s.push(name);
                }
                None => {
                    model.add_rbe2(&r.name, r.independent + offset, deps, r.dofs);
                }
            }
        }
        if self.joint == JointModel::CartilageTies {
            let taken: std::collections::HashSet<usize> = model
                .rbe2s
                .iter()
                .flat_map(|r| r.dependents.iter().copied())
                .collect();
            for (k, pair) in self
                .meshes
                .contact_pairs(&self.file, aperture_deg)
                .iter()
                .enumerate()
            {
                let dependent = pair.forearm_node + offset;
                if taken.contains(&dependent) {
                    continue;
                }
                let name = format!("tie_{k}");
                model.add_rbe2(
                    &name,
                    pair.humerus_node,
                    vec![dependent],
                    Rbe2Dofs::Translations,
                );
                joint_rbe2s.push(name);
            }
        }
        let mut rods = Vec::new();
        let mut origins = Vec::new();
        for path in self.paths(aperture_deg, group) {
            let origin = model.add_node(arr(path.line_from.coords));
            origins.push(origin);
            let spider = self.spiders.insertion[&path.id] + offset;
            let rod = model.add_rod(path.id.id(), [origin, spider], self.rod_section(&path));
            rods.push((path.id, rod));
        }
        // The humerus ends of the rods move rigidly with the humerus frame node.
        if !origins.is_empty() {
            model.add_rbe2(
                "muscle_origins",
                self.spiders.humerus_frame,
                origins,
                Rbe2Dofs::All,
            );
        }
        FullModel {
            model,
            rods,
            wrist: self.spiders.wrist + offset,
            forearm_offset: offset,
            joint_rbe2s,
        }
    }
}

impl ElbowFe {
    /// A ParaView `.vtu` of a pose solved on the full model.
    pub fn full_pose_vtu(&self, pose: &FullPose, solution: &PoseSolution) -> Vec<u8> {
        let n = pose.model.nodes.len();
        let displacement: Vec<[f64; 3]> = (0..n).map(|i| pose.combined.displacement(i)).collect();
        let von_mises = fem::recover::stresses(&pose.model, &pose.combined).nodal_von_mises;
        let rod_force: Vec<f64> = solution.muscles.iter().map(|m| m.force_n).collect();
        vtu_bytes(&pose.model, &displacement, &von_mises, &rod_force)
    }
}

/// The assembled pose as the tension-only search solves it: each rod is enabled or disabled
/// in the model as the slack set asks, and the system refactorized when that changed.
struct AssembledRods<'a> {
    model: &'a mut fem::Model,
    system: &'a mut fem::System,
    cases: &'a [fem::LoadCase; 2],
    monitor: Option<fem::IterationMonitor<'a>>,
}

/// One solve of the assembled pose: both load cases and every rod's axial force as
/// EA/L·elongation (would-be for the disabled ones).
struct AssembledSolve {
    sols: Vec<fem::Solution>,
    gravity: Vec<f64>,
    unit: Vec<f64>,
}

impl RodSolve for AssembledRods<'_> {
    type Solved = AssembledSolve;

    fn solve(&mut self, off: &[bool]) -> Result<AssembledSolve, ModelError> {
        let mut switched = false;
        for (rod, &off) in off.iter().enumerate() {
            if self.model.rods[rod].enabled == off {
                self.model.rods[rod].enabled = !off;
                switched = true;
            }
        }
        if switched {
            self.system.update(self.model)?;
        }
        let sols = self
            .system
            .solve_monitored(self.model, self.cases, self.monitor)?;
        let model = &*self.model;
        let axial = |sol: &fem::Solution| -> Vec<f64> {
            fem::recover::rod_forces(model, sol)
                .iter()
                .zip(&model.rods)
                .map(|(f, r)| {
                    let (a, b) = (model.nodes[r.nodes[0]], model.nodes[r.nodes[1]]);
                    fem::element::rod::axial_stiffness(a, b, &r.section) * f.elongation
                })
                .collect()
        };
        Ok(AssembledSolve {
            gravity: axial(&sols[0]),
            unit: axial(&sols[1]),
            sols,
        })
    }

    fn rod_force(&self, solved: &AssembledSolve, rod: usize) -> (f64, f64) {
        (solved.gravity[rod], solved.unit[rod])
    }
}

/// A pose assembled into one model (see [`ElbowFe::full_model`]).
pub struct FullModel {
    pub model: fem::Model,
    /// Rod index of each muscle of the load case, in the order of [`ElbowFe::paths`].
    pub rods: Vec<(Muscle, usize)>,
    /// Wrist spider node.
    pub wrist: usize,
    /// Index of the first forearm node.
    pub forearm_offset: usize,
    /// Names of the RBE2s that make up the joint.
    pub joint_rbe2s: Vec<String>,
}

/// A solved full pose: the model and the combined displacement field (for stresses and VTK).
pub struct FullPose {
    pub model: fem::Model,
    pub combined: fem::Solution,
    pub forearm_offset: usize,
}
