//! The condensed strategy (hinge joint): each segment condensed once, in its own frame, onto
//! its interface nodes — hinge spiders, insertions, wrist, humerus frame — by Guyan
//! condensation, exact for linear statics. A pose is then a rotation of the forearm's condensed
//! matrix plus a dense solve of a few dozen unknowns; full fields, stresses and the ParaView
//! file come back from the retained displacements.
//!
//! Depends on: the equipped elbow (`super::elbow_fe`), the result types (`super::solution`),
//! the peak stresses (`super::stress`), the tension-only loop (`super::tension`), the ParaView
//! writer (`super::vtu`), the rest of `model` (file, errors, posing), the muscle ids
//! (`muscles`) and `fem`. The ParaView file is drawn on the full
//! strategy's assembled model ([`ElbowFe::full_model`]).

use nalgebra::{DMatrix, Rotation3, Vector3};

use super::elbow_fe::{arr, ElbowFe};
use super::solution::{load_direction, muscle_forces, tension_record, PoseSolution};
use super::stress::TissueStress;
use super::tension::{solve_tension_only, RodSolve, TensionOnly};
use super::vtu::vtu_bytes;
use crate::fem;
use crate::model::error::ModelError;
use crate::model::file::JointModel;
use crate::model::muscle::MuscleGroup;
use crate::model::pose::flexion_rad;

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
        if self.joint != JointModel::Hinge {
            return Err(ModelError::JointModel(
                "condensation needs the hinge joint: cartilage-tie pairs change with the pose"
                    .into(),
            ));
        }
        let g = self.gravity();
        let mut upper_retained = self.spiders.upper_hinges.clone();
        upper_retained.push(self.spiders.humerus_frame);
        let upper = fem::condense::condense(
            &self.upper.fem,
            &upper_retained,
            &[fem::LoadCase::named("gravity").with_gravity(arr(g))],
            opts,
        )?;
        let interface = self.forearm_interface();
        // Gravity in the forearm frame changes with the pose: condense one unit-direction case
        // per axis of magnitude |g| and combine them per pose.
        let unit_cases: Vec<fem::LoadCase> = (0..3)
            .map(|k| {
                let mut v = [0.0; 3];
                v[k] = g.norm();
                fem::LoadCase::named(&format!("gravity_{k}")).with_gravity(v)
            })
            .collect();
        let forearm = fem::condense::condense(&self.forearm.fem, &interface, &unit_cases, opts)?;
        Ok(CondensedElbow {
            elbow: self,
            upper,
            forearm,
            interface,
            options: opts,
        })
    }
}

/// A rod of the dense pose system: its coefficients over the unknowns (c, as (index, value))
/// and its axial stiffness EA/L_path.
type DenseRod = (Vec<(usize, f64)>, f64);

/// The dense pose system as the tension-only loop solves it: the segments' condensed stiffness
/// and loads without the rods, to which the active rods are added for each solve.
struct DensePose<'a> {
    k: &'a DMatrix<f64>,
    f: &'a DMatrix<f64>,
    rods: &'a [DenseRod],
    options: &'a fem::SolverOptions,
    aperture_deg: f64,
    group: MuscleGroup,
}

/// One dense solve: both load cases' unknowns (columns) and the relative residual.
struct DenseSolve {
    u: DMatrix<f64>,
    residual: f64,
}

impl RodSolve for DensePose<'_> {
    type Solved = DenseSolve;

    fn solve(&mut self, off: &[bool]) -> Result<DenseSolve, ModelError> {
        // Built afresh from the segments' matrix and the rods now on, so a rod can come back.
        let (k, f, n) = (self.k, self.f, self.k.nrows());
        let mut kk = k.clone();
        for ((c, s), off) in self.rods.iter().zip(off) {
            if *off {
                continue;
            }
            for &(a, ca) in c {
                for &(b, cb) in c {
                    kk[(a, b)] += s * ca * cb;
                }
            }
        }
        let (aperture_deg, group) = (self.aperture_deg, self.group);
        let mechanism = || {
            ModelError::from(fem::FemError::InvalidModel(format!(
                "the elbow at {aperture_deg}° is a mechanism: nothing holds the forearm about the hinge (every muscle of the {group} slack?)"
            )))
        };
        // The hinge leaves the rotation about its axis to the muscles alone.
        if off.iter().all(|&off| off) {
            return Err(mechanism());
        }
        let chol = kk.clone().cholesky().ok_or_else(mechanism)?;
        // A pivot that lost all but `pivot_tolerance` of its diagonal is a zero-stiffness
        // direction left positive only by round-off (the fem solver's criterion, and its value).
        let l = chol.l_dirty();
        let pivot_tolerance = self.options.pivot_tolerance;
        if (0..n).any(|i| l[(i, i)] * l[(i, i)] < pivot_tolerance * kk[(i, i)].abs()) {
            return Err(mechanism());
        }
        let u = chol.solve(f);
        let residual = (&kk * &u - f).norm() / f.norm().max(1e-300);
        if residual > self.options.residual_limit {
            return Err(mechanism());
        }
        Ok(DenseSolve { u, residual })
    }

    fn rod_force(&self, solved: &DenseSolve, rod: usize) -> (f64, f64) {
        let (c, s) = &self.rods[rod];
        let force = |col: usize| {
            s * c
                .iter()
                .map(|&(a, ca)| ca * solved.u[(a, col)])
                .sum::<f64>()
        };
        (force(0), force(1))
    }
}

/// Both segments condensed onto their interfaces; each pose is a small dense solve.
pub struct CondensedElbow<'a> {
    pub elbow: &'a ElbowFe,
    upper: fem::condense::Condensed,
    forearm: fem::condense::Condensed,
    /// Forearm interface nodes (hinges first, in the order of `upper`'s retained hinges).
    interface: Vec<usize>,
    /// The options the segments were condensed with; a pose's dense solve applies their
    /// mechanism and residual criteria too.
    options: fem::SolverOptions,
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
    /// Solves one pose and load case. Gravity and the unit wrist load are solved as two
    /// right-hand sides of one factorization; the combined case is their superposition.
    ///
    /// Unknowns: the forearm interface translations (hinge slots first, shared with the upper
    /// arm), then the humerus frame node's translation and rotation (6).
    pub fn solve(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
    ) -> Result<(PoseSolution, CondensedPose), ModelError> {
        let elbow = self.elbow;
        let rotation = elbow.kin.rotation(flexion_rad(aperture_deg));
        let n_f = self.interface.len();
        let frame = 3 * n_f;
        let n = frame + 6;
        let (mut k, mut f) = (DMatrix::<f64>::zeros(n, n), DMatrix::<f64>::zeros(n, 2));
        self.add_upper(&mut k, &mut f, frame);
        self.add_forearm(&mut k, &mut f, &rotation);
        let wrist_slot = self.slot(elbow.spiders.wrist);
        let direction = load_direction(group);
        for i in 0..3 {
            f[(3 * wrist_slot + i, 1)] += direction[i];
        }
        // A rod pulls its forearm spider B toward its humerus point A, which moves with the
        // humerus frame W: F = k·(e·u_B − e·u_A), u_A = u_W + θ_W × (A − x_W). As a vector c
        // over the unknowns: e at B, −e at u_W, e × (A − x_W) at θ_W; stiffness k·c·cᵀ.
        let x_w = Vector3::from(elbow.upper.fem.nodes[elbow.spiders.humerus_frame]);
        let paths = elbow.paths(aperture_deg, group);
        let rods: Vec<DenseRod> = paths
            .iter()
            .map(|p| {
                let b = self.slot(elbow.spiders.insertion[&p.id]);
                let e = (p.line_to - p.line_from).normalize();
                let arm = e.cross(&(p.line_from.coords - x_w));
                let mut c = Vec::with_capacity(9);
                for i in 0..3 {
                    c.push((3 * b + i, e[i]));
                    c.push((frame + i, -e[i]));
                    c.push((frame + 3 + i, arm[i]));
                }
                let stiffness = elbow.file.rod.young_mpa * elbow.file.rod.area_mm2 / p.length_mm;
                (c, stiffness)
            })
            .collect();
        let mut dense = DensePose {
            k: &k,
            f: &f,
            rods: &rods,
            options: &self.options,
            aperture_deg,
            group,
        };
        let tension = solve_tension_only(&mut dense, paths.len(), load_n)?;
        let record = tension_record(&paths, &tension);
        let TensionOnly {
            solved: DenseSolve { u, residual },
            slack,
            forces,
            ..
        } = tension;
        let muscles = muscle_forces(&paths, &slack, |i| forces[i], load_n);
        let uc: Vec<f64> = (0..n).map(|i| u[(i, 0)] + load_n * u[(i, 1)]).collect();
        let joint = self.hinge_reaction(&uc, &rotation);
        let wrist_u = [
            uc[3 * wrist_slot],
            uc[3 * wrist_slot + 1],
            uc[3 * wrist_slot + 2],
        ];
        let solution = elbow.pose_solution(
            aperture_deg,
            group,
            load_n,
            muscles,
            joint,
            wrist_u,
            residual,
            record,
        );
        let forearm_retained: Vec<f64> = (0..n_f)
            .flat_map(|a| {
                let local =
                    rotation.inverse() * Vector3::new(uc[3 * a], uc[3 * a + 1], uc[3 * a + 2]);
                [local.x, local.y, local.z]
            })
            .collect();
        let n_hinge = 3 * elbow.spiders.upper_hinges.len();
        let upper_retained = uc[..n_hinge].iter().chain(&uc[frame..]).copied().collect();
        let pose = CondensedPose {
            aperture_deg,
            load_case: group,
            load_n,
            upper_retained,
            forearm_retained,
        };
        Ok((solution, pose))
    }

    /// The upper arm's condensed stiffness and gravity (world frame): its hinge rows land on
    /// the shared hinge slots, its frame-node rows on the last six unknowns.
    fn add_upper(&self, k: &mut DMatrix<f64>, f: &mut DMatrix<f64>, frame: usize) {
        let n_hinge = 3 * self.elbow.spiders.upper_hinges.len();
        let nu = n_hinge + 6;
        let place = |i: usize| {
            if i < n_hinge {
                i
            } else {
                frame + (i - n_hinge)
            }
        };
        for i in 0..nu {
            for j in 0..nu {
                k[(place(i), place(j))] += self.upper.stiffness[i * nu + j];
            }
            f[(place(i), 0)] += self.upper.loads[0][i];
        }
    }

    /// The forearm's condensed stiffness rotated to the pose (K_world = R·K_F·Rᵀ per 3×3
    /// block) and its gravity, combined from the three unit-direction cases.
    fn add_forearm(&self, k: &mut DMatrix<f64>, f: &mut DMatrix<f64>, rotation: &Rotation3<f64>) {
        let elbow = self.elbow;
        let n_f = self.interface.len();
        let nf = 3 * n_f;
        let r = rotation.matrix();
        let g_f = rotation.inverse() * elbow.gravity();
        let g_norm = elbow.gravity().norm();
        for a in 0..n_f {
            for b in 0..n_f {
                let block = nalgebra::Matrix3::from_fn(|i, j| {
                    self.forearm.stiffness[(3 * a + i) * nf + 3 * b + j]
                });
                let world = r * block * r.transpose();
                for i in 0..3 {
                    for j in 0..3 {
                        k[(3 * a + i, 3 * b + j)] += world[(i, j)];
                    }
                }
            }
            let local = Vector3::from_fn(|i, _| {
                (0..3)
                    .map(|axis| g_f[axis] / g_norm * self.forearm.loads[axis][3 * a + i])
                    .sum()
            });
            let world = r * local;
            for i in 0..3 {
                f[(3 * a + i, 0)] += world[i];
            }
        }
    }

    fn slot(&self, forearm_node: usize) -> usize {
        self.interface
            .iter()
            .position(|&n| n == forearm_node)
            .expect("interface node")
    }

    /// Force and moment (about the elbow centre) that the humerus applies to the forearm at
    /// the hinge spiders: minus what the forearm's condensed equilibrium leaves there.
    fn hinge_reaction(&self, u_world: &[f64], rotation: &Rotation3<f64>) -> fem::recover::Wrench {
        let elbow = self.elbow;
        let n = 3 * self.interface.len();
        let r = rotation.matrix();
        let g_f = rotation.inverse() * elbow.gravity();
        let g_norm = elbow.gravity().norm();
        let u_f: Vec<f64> = (0..self.interface.len())
            .flat_map(|a| {
                let l = rotation.inverse()
                    * Vector3::new(u_world[3 * a], u_world[3 * a + 1], u_world[3 * a + 2]);
                [l.x, l.y, l.z]
            })
            .collect();
        let c = elbow.kin.centre;
        let mut w = fem::recover::Wrench {
            about: [c.x, c.y, c.z],
            ..Default::default()
        };
        for (slot, &node) in elbow.spiders.forearm_hinges.iter().enumerate() {
            debug_assert_eq!(self.interface[slot], node);
            // External force on the forearm at this node: K*u − f* (forearm frame), to world.
            let local = Vector3::from_fn(|i, _| {
                let row = 3 * slot + i;
                let ku: f64 = (0..n)
                    .map(|j| self.forearm.stiffness[row * n + j] * u_f[j])
                    .sum();
                let fg: f64 = (0..3)
                    .map(|axis| g_f[axis] / g_norm * self.forearm.loads[axis][row])
                    .sum();
                ku - fg
            });
            let force = r * local;
            let at = c + r * Vector3::from(elbow.forearm.fem.nodes[node]);
            w.add([at.x, at.y, at.z], arr(force), [0.0; 3]);
        }
        w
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
