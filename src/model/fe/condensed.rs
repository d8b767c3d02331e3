//! The condensed strategy (hinge joint): each segment condensed once, in its own frame, onto
//! its interface nodes — hinge spiders, insertions, wrist, humerus frame — by Guyan
//! condensation, exact for linear statics. A pose is then a rotation of the forearm's condensed
//! matrix plus a dense solve of a few dozen unknowns; full fields, stresses and the ParaView
//! file come back from the retained displacements.
//!
//! The pose solve itself is the condensed segments' ([`CondensedSegments`], plain data that can
//! be cached and persisted): this type adds the segments' factorisations, to recover fields.
//!
//! Depends on: the equipped elbow (`super::elbow_fe`), the condensed segments
//! (`super::condensed_segments`), the result types
//! (`super::solution`), the peak stresses (`super::stress`), the ParaView writer (`super::vtu`), the rest of `model` (file, errors,
//! muscles, posing), the muscle groups (`muscles`) and `fem`. The ParaView file is drawn on
//! the full strategy's assembled model ([`ElbowFe::full_model`]).

use nalgebra::Vector3;

use super::condensed_segments::{CondensedSegments, MeshFacts, SegmentParts};
use super::elbow_fe::{arr, ElbowFe};
use super::solution::PoseSolution;
use super::stress::TissueStress;
use super::vtu::vtu_bytes;
use crate::fem;
use crate::model::error::ModelError;
use crate::model::file::JointModel;
use crate::model::muscle::MuscleGroup;
use crate::model::pose::flexion_rad;

/// The iterative method's tolerance for the condensation's solves. K* is a Schur complement of
/// stiff bone seen through soft rods: an error ε in a column of K_CC⁻¹ K_CR comes back in the
/// rod forces multiplied by about the ratio of the two stiffnesses. At h = 8 mm, condensing with
/// PCG to 1e-10 moved the forces by 5e-6 of the largest (against the direct condensation), to
/// 1e-12 by 2e-8 (tests/model/iterative.rs holds 1e-6). The segments alone (bone, no rods or
/// cartilage) are well enough conditioned that 1e-12 is reached.
pub const CONDENSATION_TOLERANCE: f64 = 1e-12;

/// `opts` with an iterative tolerance no looser than [`CONDENSATION_TOLERANCE`].
fn condensation_options(mut opts: fem::SolverOptions) -> fem::SolverOptions {
    if let fem::SolverMethod::Iterative(it) = &mut opts.method {
        it.relative_tolerance = it.relative_tolerance.min(CONDENSATION_TOLERANCE);
    }
    opts
}

impl ElbowFe {
    /// Spider nodes of the hinge (forearm model), insertions and wrist: the forearm's interface.
    fn forearm_interface(&self) -> Vec<usize> {
        let mut nodes: Vec<usize> = self.spiders.forearm_hinges.clone();
        for &n in self.spiders.insertion.values() {
            if !nodes.contains(&n) {
                nodes.push(n);
            }
        }
        if !nodes.contains(&self.spiders.wrist) {
            nodes.push(self.spiders.wrist);
        }
        nodes
    }

    /// Condenses both segments onto their interfaces (hinge joint only).
    pub fn condense(&self, opts: fem::SolverOptions) -> Result<CondensedElbow<'_>, ModelError> {
        self.condense_monitored(opts, None)
    }

    /// [`ElbowFe::condense`] with a monitor for the iterative method: `monitor(fraction)` hears
    /// the condensation's progress from 0 to 1 (the upper arm's columns, then the forearm's, in
    /// proportion to their counts), and an error from it stops the condensation there.
    pub fn condense_monitored(
        &self,
        opts: fem::SolverOptions,
        monitor: Option<&(dyn Fn(f64) -> Result<(), String> + Sync)>,
    ) -> Result<CondensedElbow<'_>, ModelError> {
        let opts = condensation_options(opts);
        if self.joint != JointModel::Hinge {
            return Err(ModelError::JointModel(
                "condensation needs the hinge joint: cartilage-tie pairs change with the pose"
                    .into(),
            ));
        }
        let g = self.gravity();
        let mut upper_retained = self.spiders.upper_hinges.clone();
        upper_retained.push(self.spiders.humerus_frame);
        let interface = self.forearm_interface();
        // Columns of each condensation (retained DOFs and load cases), to share the fraction.
        let columns = |nodes: &[usize], model: &fem::Model, cases: usize| {
            let dofs = fem::dofs::DofMap::new(model);
            let per_node = |&n: &usize| if dofs.has_rotations(n) { 6 } else { 3 };
            (nodes.iter().map(per_node).sum::<usize>() + cases) as f64
        };
        let upper_columns = columns(&upper_retained, &self.upper.fem, 1);
        let forearm_columns = columns(&interface, &self.forearm.fem, 3);
        let upper_share = upper_columns / (upper_columns + forearm_columns);
        let part = |offset: f64, share: f64| {
            move |p: fem::IterationProgress| match monitor {
                Some(m) => m(offset + share * p.fraction()),
                None => Ok(()),
            }
        };
        let upper_part = part(0.0, upper_share);
        let upper = fem::condense::condense_monitored(
            &self.upper.fem,
            &upper_retained,
            &[fem::LoadCase::named("gravity").with_gravity(arr(g))],
            opts,
            Some(&upper_part),
        )?;
        // Gravity in the forearm frame changes with the pose: condense one unit-direction case
        // per axis of magnitude |g| and combine them per pose.
        let unit_cases: Vec<fem::LoadCase> = (0..3)
            .map(|k| {
                let mut v = [0.0; 3];
                v[k] = g.norm();
                fem::LoadCase::named(&format!("gravity_{k}")).with_gravity(v)
            })
            .collect();
        let forearm_part = part(upper_share, 1.0 - upper_share);
        let forearm = fem::condense::condense_monitored(
            &self.forearm.fem,
            &interface,
            &unit_cases,
            opts,
            Some(&forearm_part),
        )?;
        let slot = |node: usize| {
            interface
                .iter()
                .position(|&n| n == node)
                .expect("interface node")
        };
        let segments = CondensedSegments::from_parts(SegmentParts {
            file: self.file.clone(),
            mesh: self.mesh_facts(),
            upper: (
                upper.stiffness.clone(),
                upper.loads[0].clone(),
                3 * self.spiders.upper_hinges.len(),
            ),
            forearm: (
                forearm.stiffness.clone(),
                [0, 1, 2].map(|k| forearm.loads[k].clone()),
            ),
            forearm_hinge_points_f: self
                .spiders
                .forearm_hinges
                .iter()
                .enumerate()
                .map(|(s, &node)| {
                    debug_assert_eq!(interface[s], node);
                    self.forearm.fem.nodes[node]
                })
                .collect(),
            insertion_slot: self
                .spiders
                .insertion
                .iter()
                .map(|(&m, &node)| (m, slot(node)))
                .collect(),
            wrist_slot: slot(self.spiders.wrist),
            interface_nodes: interface.len(),
            humerus_frame: self.upper.fem.nodes[self.spiders.humerus_frame],
            statics: self.statics(),
            options: opts,
        });
        Ok(CondensedElbow {
            elbow: self,
            segments,
            upper,
            forearm,
        })
    }

    /// Size and quality of the two segments' meshes.
    pub fn mesh_facts(&self) -> MeshFacts {
        let quality: Vec<_> = fem::quality::summary(&self.upper.fem)
            .into_iter()
            .chain(fem::quality::summary(&self.forearm.fem))
            .collect();
        MeshFacts {
            h_mm: self.meshes.h_mm,
            nodes: self.upper.mesh_nodes + self.forearm.mesh_nodes,
            tet10_elements: quality.iter().map(|q| q.elements).sum(),
            elements_over_quality_limit: quality.iter().map(|q| q.above_limit).sum(),
            worst_quality: quality.iter().map(|q| q.worst).fold(0.0, f64::max),
        }
    }
}

/// Both segments condensed onto their interfaces; each pose is a small dense solve.
pub struct CondensedElbow<'a> {
    pub elbow: &'a ElbowFe,
    /// The condensed matrices and loads a pose solve needs, as owned data.
    segments: CondensedSegments,
    /// The segments' condensations with their factorisations, to recover full fields.
    upper: fem::condense::Condensed,
    forearm: fem::condense::Condensed,
}

/// Displacements of a solved condensed pose, for recovering full fields.
#[derive(Debug, Clone)]
pub struct CondensedPose {
    pub aperture_deg: f64,
    pub load_case: MuscleGroup,
    pub load_n: f64,
    /// Upper-arm retained translations (world), combined case.
    pub upper_retained: Vec<f64>,
    /// Forearm retained translations in the forearm frame, combined case.
    pub forearm_retained: Vec<f64>,
}

impl CondensedElbow<'_> {
    /// The condensed segments: what a pose solve needs, owned (to cache or persist).
    pub fn segments(&self) -> &CondensedSegments {
        &self.segments
    }

    /// The condensed segments, without the factorisations (which only field recovery needs).
    pub fn into_segments(self) -> CondensedSegments {
        self.segments
    }

    /// Solves one pose and load case ([`CondensedSegments::solve`]), keeping the retained
    /// displacements for recovering fields.
    pub fn solve(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
    ) -> Result<(PoseSolution, CondensedPose), ModelError> {
        let (solution, retained) = self.segments.solve_retained(aperture_deg, group, load_n)?;
        let pose = CondensedPose {
            aperture_deg,
            load_case: group,
            load_n,
            upper_retained: retained.upper,
            forearm_retained: retained.forearm,
        };
        Ok((solution, pose))
    }

    /// Full displacement fields of solved poses and their peak von Mises stresses per body and
    /// tissue ([`TissueStress`]), per pose.
    pub fn recover_stresses(
        &mut self,
        poses: &[CondensedPose],
    ) -> Result<Vec<Vec<TissueStress>>, ModelError> {
        let elbow = self.elbow;
        let g = elbow.gravity();
        let upper_cases: Vec<(Vec<f64>, fem::LoadCase)> = poses
            .iter()
            .map(|p| {
                (
                    p.upper_retained.clone(),
                    fem::LoadCase::named("combined").with_gravity(arr(g)),
                )
            })
            .collect();
        let forearm_cases: Vec<(Vec<f64>, fem::LoadCase)> = poses
            .iter()
            .map(|p| {
                let g_f = elbow.kin.rotation(flexion_rad(p.aperture_deg)).inverse() * g;
                (
                    p.forearm_retained.clone(),
                    fem::LoadCase::named("combined").with_gravity(arr(g_f)),
                )
            })
            .collect();
        let upper = self.upper.recover_many(&upper_cases)?;
        let forearm = self.forearm.recover_many(&forearm_cases)?;
        let h = elbow.meshes.h_mm;
        let (upper_away, forearm_away) = (
            elbow.upper.away_from_spiders(h),
            elbow.forearm.away_from_spiders(h),
        );
        use rayon::prelude::*;
        let per_pose: Vec<Vec<TissueStress>> = upper
            .par_iter()
            .zip(forearm.par_iter())
            .map(|(su, sf)| {
                let mut out = elbow.upper.tissue_stresses(su, &upper_away);
                out.extend(elbow.forearm.tissue_stresses(sf, &forearm_away));
                out
            })
            .collect();
        Ok(per_pose)
    }

    /// The full forearm and upper-arm fields of one pose (for VTK output).
    pub fn recover_fields(
        &mut self,
        pose: &CondensedPose,
    ) -> Result<(fem::Solution, fem::Solution), ModelError> {
        let elbow = self.elbow;
        let g = elbow.gravity();
        let g_f = elbow.kin.rotation(flexion_rad(pose.aperture_deg)).inverse() * g;
        let su = self.upper.recover(
            &pose.upper_retained,
            &fem::LoadCase::named("combined").with_gravity(arr(g)),
        )?;
        let sf = self.forearm.recover(
            &pose.forearm_retained,
            &fem::LoadCase::named("combined").with_gravity(arr(g_f)),
        )?;
        Ok((su, sf))
    }
}

impl CondensedElbow<'_> {
    /// A ParaView `.vtu` of one solved pose: both segments in place (the forearm posed), the
    /// rods, the combined displacement field, nodal von Mises and rod forces.
    pub fn pose_vtu(
        &mut self,
        pose: &CondensedPose,
        solution: &PoseSolution,
    ) -> Result<Vec<u8>, ModelError> {
        let elbow = self.elbow;
        let full = elbow.full_model(pose.aperture_deg, pose.load_case);
        let (su, sf) = self.recover_fields(pose)?;
        let rotation = elbow.kin.rotation(flexion_rad(pose.aperture_deg));
        let n = full.model.nodes.len();
        let mut displacement = vec![[0.0; 3]; n];
        let mut von_mises = vec![0.0; n];
        let n_upper = elbow.upper.fem.nodes.len();
        let upper_vm = fem::recover::stresses(&elbow.upper.fem, &su).nodal_von_mises;
        for i in 0..n_upper {
            displacement[i] = su.displacement(i);
            von_mises[i] = upper_vm[i];
        }
        let forearm_vm = fem::recover::stresses(&elbow.forearm.fem, &sf).nodal_von_mises;
        for i in 0..elbow.forearm.fem.nodes.len() {
            let local = Vector3::from(sf.displacement(i));
            displacement[full.forearm_offset + i] = arr(rotation * local);
            von_mises[full.forearm_offset + i] = forearm_vm[i];
        }
        // Rod origins move rigidly with the humerus frame node: u + θ × (x − x_W).
        let k = pose.upper_retained.len() - 6;
        let u_w = Vector3::from_column_slice(&pose.upper_retained[k..k + 3]);
        let theta = Vector3::from_column_slice(&pose.upper_retained[k + 3..k + 6]);
        let x_w = Vector3::from(elbow.upper.fem.nodes[elbow.spiders.humerus_frame]);
        for &(_, rod) in &full.rods {
            let origin = full.model.rods[rod].nodes[0];
            let x = Vector3::from(full.model.nodes[origin]);
            displacement[origin] = arr(u_w + theta.cross(&(x - x_w)));
        }
        let rod_force: Vec<f64> = solution.muscles.iter().map(|m| m.force_n).collect();
        Ok(vtu_bytes(
            &full.model,
            &displacement,
            &von_mises,
            &rod_force,
        ))
    }
}
