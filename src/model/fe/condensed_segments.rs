//! The condensed segments of a hinge elbow as plain, owned data ([`CondensedSegments`]):
//! both segments' Guyan-condensed stiffness and gravity vectors on their interfaces, where the
//! rods, the wrist load and the hinge attach, the rigid-body statics and the mesh's summary —
//! everything a pose solve needs and nothing it does not (no meshes, no factorisation). A pose
//! is the forearm's condensed matrix rotated to the pose, the rods of the load case added, and
//! a dense solve of a few dozen unknowns with the tension-only search: the same arithmetic, in
//! the same order, as [`CondensedElbow::solve`](super::CondensedElbow::solve), which runs it
//! through this type. So the segments can be cached, persisted (serde: they hold the model
//! file and the numbers, and rebuild the kinematics and muscle paths from the file) and shared
//! between threads, and a pose solved from them is the condensed strategy's answer exactly.
//!
//! Depends on: the statics of the equipped elbow (`super::elbow_fe`), the result types
//! (`super::solution`), the tension-only loop (`super::tension`), the rest of `model` (file,
//! errors, muscles, posing), the muscle ids (`muscles`) and `fem` (the solver's criteria and
//! the wrench of the hinge reaction).

use std::collections::BTreeMap;

use nalgebra::{DMatrix, Point3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use super::elbow_fe::Statics;
use super::solution::{load_direction, muscle_forces, tension_record, PoseSolution};
use super::tension::{solve_tension_only, RodSolve, TensionOnly};
use crate::fem;
use crate::model::error::ModelError;
use crate::model::file::ModelFile;
use crate::model::muscle::{MuscleGroup, MusclePath, MuscleSet};
use crate::model::pose::{flexion_rad, Kinematics};
use crate::muscles::Muscle;

/// Size and quality of the mesh the segments were condensed from (a sweep reports it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeshFacts {
    pub h_mm: f64,
    pub nodes: usize,
    pub tet10_elements: usize,
    /// Elements over the paper's Jacobian limit 1 − J/J_ideal > 0.6.
    pub elements_over_quality_limit: usize,
    pub worst_quality: f64,
}

/// The numbers of the condensed segments, as they are stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentsData {
    /// The model file the segments were meshed from.
    pub file: ModelFile,
    pub mesh: MeshFacts,
    /// Upper arm: K* (row-major) over its hinge translations, then the humerus frame node's
    /// translation and rotation (6); world frame.
    upper_stiffness: Vec<f64>,
    /// Upper arm: f* of gravity, same order.
    upper_gravity: Vec<f64>,
    /// Number of hinge translation DOFs of the upper arm (3 per hinge spider).
    upper_hinge_dofs: usize,
    /// Forearm: K* (row-major) over the interface translations (hinges first, then insertions
    /// and the wrist), forearm frame.
    forearm_stiffness: Vec<f64>,
    /// Forearm: f* of gravity of magnitude |g| along each axis of frame F.
    forearm_gravity: [Vec<f64>; 3],
    /// Forearm-frame position of each forearm hinge spider (interface slots 0..), mm.
    forearm_hinge_points_f: Vec<[f64; 3]>,
    /// Interface slot of each muscle's insertion spider.
    insertion_slot: BTreeMap<Muscle, usize>,
    /// Interface slot of the wrist spider.
    wrist_slot: usize,
    /// Number of forearm interface nodes.
    interface_nodes: usize,
    /// World position of the humerus frame node, mm.
    humerus_frame: [f64; 3],
    /// The meshed forearm's mass (kg) and centre of mass (frame F, mm).
    pub forearm_mass_kg: f64,
    pub forearm_com_f: [f64; 3],
    /// The solver criteria of the dense solves (those the segments were condensed with).
    pivot_tolerance: f64,
    residual_limit: f64,
}

/// The condensed segments, ready to solve poses: the stored numbers with the kinematics and
/// muscle paths of their model file.
#[derive(Debug, Clone)]
pub struct CondensedSegments {
    data: SegmentsData,
    muscles: MuscleSet,
    statics: Statics,
}

/// What [`super::CondensedElbow`] hands over when it condenses: the pieces of [`SegmentsData`]
/// it computed.
pub(super) struct SegmentParts {
    pub(super) file: ModelFile,
    pub(super) mesh: MeshFacts,
    pub(super) upper: (Vec<f64>, Vec<f64>, usize),
    pub(super) forearm: (Vec<f64>, [Vec<f64>; 3]),
    pub(super) forearm_hinge_points_f: Vec<[f64; 3]>,
    pub(super) insertion_slot: BTreeMap<Muscle, usize>,
    pub(super) wrist_slot: usize,
    pub(super) interface_nodes: usize,
    pub(super) humerus_frame: [f64; 3],
    pub(super) statics: Statics,
    pub(super) options: fem::SolverOptions,
}

/// A solved pose's retained translations (combined case), for recovering full fields.
pub(super) struct Retained {
    /// Upper arm: hinge translations then the frame node's six, world frame.
    pub(super) upper: Vec<f64>,
    /// Forearm interface translations, forearm frame.
    pub(super) forearm: Vec<f64>,
}

impl CondensedSegments {
    pub(super) fn from_parts(parts: SegmentParts) -> Self {
        let SegmentParts {
            file,
            mesh,
            upper,
            forearm,
            forearm_hinge_points_f,
            insertion_slot,
            wrist_slot,
            interface_nodes,
            humerus_frame,
            statics,
            options,
        } = parts;
        let muscles = MuscleSet::new(&file);
        let c = statics.forearm_com_f;
        Self {
            data: SegmentsData {
                file,
                mesh,
                upper_stiffness: upper.0,
                upper_gravity: upper.1,
                upper_hinge_dofs: upper.2,
                forearm_stiffness: forearm.0,
                forearm_gravity: forearm.1,
                forearm_hinge_points_f,
                insertion_slot,
                wrist_slot,
                interface_nodes,
                humerus_frame,
                forearm_mass_kg: statics.forearm_mass_kg,
                forearm_com_f: [c.x, c.y, c.z],
                pivot_tolerance: options.pivot_tolerance,
                residual_limit: options.residual_limit,
            },
            muscles,
            statics,
        }
    }

    /// The segments of stored numbers (their kinematics and muscle paths rebuilt from the
    /// model file they carry).
    pub fn from_data(data: SegmentsData) -> Self {
        let muscles = MuscleSet::new(&data.file);
        let statics = Statics {
            kin: Kinematics::new(&data.file),
            wrist_f: Point3::from(data.file.wrist_f),
            forearm_com_f: Point3::from(data.forearm_com_f),
            forearm_mass_kg: data.forearm_mass_kg,
            gravity: Vector3::from(data.file.gravity_mm_s2),
        };
        Self {
            data,
            muscles,
            statics,
        }
    }

    /// The stored numbers.
    pub fn data(&self) -> &SegmentsData {
        &self.data
    }

    /// Approximate heap size, bytes: the dense matrices and vectors (what dominates).
    pub fn size_bytes(&self) -> usize {
        let d = &self.data;
        let floats = d.upper_stiffness.len()
            + d.upper_gravity.len()
            + d.forearm_stiffness.len()
            + d.forearm_gravity.iter().map(Vec::len).sum::<usize>();
        8 * floats + std::mem::size_of::<Self>()
    }

    /// The muscles of a load case that the model has.
    fn paths(&self, aperture_deg: f64, group: MuscleGroup) -> Vec<MusclePath> {
        self.muscles
            .ids()
            .into_iter()
            .filter(|m| m.group() == group)
            .filter_map(|m| self.muscles.path(m, aperture_deg))
            .collect()
    }

    /// Solves one pose and load case: forces, statics, the joint reaction and the wrist
    /// displacement. Gravity and the unit wrist load are two right-hand sides of one
    /// factorisation; the combined case is their superposition.
    ///
    /// Unknowns: the forearm interface translations (hinge slots first, shared with the upper
    /// arm), then the humerus frame node's translation and rotation (6).
    pub fn solve(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
    ) -> Result<PoseSolution, ModelError> {
        self.solve_retained(aperture_deg, group, load_n)
            .map(|(solution, _)| solution)
    }

    pub(super) fn solve_retained(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
    ) -> Result<(PoseSolution, Retained), ModelError> {
        let d = &self.data;
        let rotation = self.statics.kin.rotation(flexion_rad(aperture_deg));
        let n_f = d.interface_nodes;
        let frame = 3 * n_f;
        let n = frame + 6;
        let (mut k, mut f) = (DMatrix::<f64>::zeros(n, n), DMatrix::<f64>::zeros(n, 2));
        self.add_upper(&mut k, &mut f, frame);
        self.add_forearm(&mut k, &mut f, &rotation);
        let wrist_slot = d.wrist_slot;
        let direction = load_direction(group);
        for i in 0..3 {
            f[(3 * wrist_slot + i, 1)] += direction[i];
        }
        // A rod pulls its forearm spider B toward its humerus point A, which moves with the
        // humerus frame W: F = k·(e·u_B − e·u_A), u_A = u_W + θ_W × (A − x_W). As a vector c
        // over the unknowns: e at B, −e at u_W, e × (A − x_W) at θ_W; stiffness k·c·cᵀ.
        let x_w = Vector3::from(d.humerus_frame);
        let paths = self.paths(aperture_deg, group);
        let rods: Vec<DenseRod> = paths
            .iter()
            .map(|p| {
                let b = d.insertion_slot[&p.id];
                let e = (p.line_to - p.line_from).normalize();
                let arm = e.cross(&(p.line_from.coords - x_w));
                let mut c = Vec::with_capacity(9);
                for i in 0..3 {
                    c.push((3 * b + i, e[i]));
                    c.push((frame + i, -e[i]));
                    c.push((frame + 3 + i, arm[i]));
                }
                let stiffness = d.file.rod.young_mpa * d.file.rod.area_mm2 / p.length_mm;
                (c, stiffness)
            })
            .collect();
        let mut dense = DensePose {
            k: &k,
            f: &f,
            rods: &rods,
            pivot_tolerance: d.pivot_tolerance,
            residual_limit: d.residual_limit,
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
        let solution = self.statics.pose_solution(
            aperture_deg,
            group,
            load_n,
            muscles,
            joint,
            wrist_u,
            residual,
            record,
        );
        let forearm: Vec<f64> = (0..n_f)
            .flat_map(|a| {
                let local =
                    rotation.inverse() * Vector3::new(uc[3 * a], uc[3 * a + 1], uc[3 * a + 2]);
                [local.x, local.y, local.z]
            })
            .collect();
        let upper = uc[..d.upper_hinge_dofs]
            .iter()
            .chain(&uc[frame..])
            .copied()
            .collect();
        Ok((solution, Retained { upper, forearm }))
    }

    /// The upper arm's condensed stiffness and gravity (world frame): its hinge rows land on
    /// the shared hinge slots, its frame-node rows on the last six unknowns.
    fn add_upper(&self, k: &mut DMatrix<f64>, f: &mut DMatrix<f64>, frame: usize) {
        let d = &self.data;
        let n_hinge = d.upper_hinge_dofs;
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
                k[(place(i), place(j))] += d.upper_stiffness[i * nu + j];
            }
            f[(place(i), 0)] += d.upper_gravity[i];
        }
    }

    /// The forearm's condensed stiffness rotated to the pose (K_world = R·K_F·Rᵀ per 3×3
    /// block) and its gravity, combined from the three unit-direction cases.
    fn add_forearm(&self, k: &mut DMatrix<f64>, f: &mut DMatrix<f64>, rotation: &Rotation3<f64>) {
        let d = &self.data;
        let n_f = d.interface_nodes;
        let nf = 3 * n_f;
        let r = rotation.matrix();
        let g = self.statics.gravity;
        let g_f = rotation.inverse() * g;
        let g_norm = g.norm();
        for a in 0..n_f {
            for b in 0..n_f {
                let block = nalgebra::Matrix3::from_fn(|i, j| {
                    d.forearm_stiffness[(3 * a + i) * nf + 3 * b + j]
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
                    .map(|axis| g_f[axis] / g_norm * d.forearm_gravity[axis][3 * a + i])
                    .sum()
            });
            let world = r * local;
            for i in 0..3 {
                f[(3 * a + i, 0)] += world[i];
            }
        }
    }

    /// Force and moment (about the elbow centre) that the humerus applies to the forearm at
    /// the hinge spiders: minus what the forearm's condensed equilibrium leaves there.
    fn hinge_reaction(&self, u_world: &[f64], rotation: &Rotation3<f64>) -> fem::recover::Wrench {
        let d = &self.data;
        let n = 3 * d.interface_nodes;
        let r = rotation.matrix();
        let g = self.statics.gravity;
        let g_f = rotation.inverse() * g;
        let g_norm = g.norm();
        let u_f: Vec<f64> = (0..d.interface_nodes)
            .flat_map(|a| {
                let l = rotation.inverse()
                    * Vector3::new(u_world[3 * a], u_world[3 * a + 1], u_world[3 * a + 2]);
                [l.x, l.y, l.z]
            })
            .collect();
        let c = self.statics.kin.centre;
        let mut w = fem::recover::Wrench {
            about: [c.x, c.y, c.z],
            ..Default::default()
        };
        for (slot, point_f) in d.forearm_hinge_points_f.iter().enumerate() {
            // External force on the forearm at this node: K*u − f* (forearm frame), to world.
            let local = Vector3::from_fn(|i, _| {
                let row = 3 * slot + i;
                let ku: f64 = (0..n)
                    .map(|j| d.forearm_stiffness[row * n + j] * u_f[j])
                    .sum();
                let fg: f64 = (0..3)
                    .map(|axis| g_f[axis] / g_norm * d.forearm_gravity[axis][row])
                    .sum();
                ku - fg
            });
            let force = r * local;
            let at = c + r * Vector3::from(*point_f);
            w.add([at.x, at.y, at.z], [force.x, force.y, force.z], [0.0; 3]);
        }
        w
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
    pivot_tolerance: f64,
    residual_limit: f64,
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
        if (0..n).any(|i| l[(i, i)] * l[(i, i)] < self.pivot_tolerance * kk[(i, i)].abs()) {
            return Err(mechanism());
        }
        let u = chol.solve(f);
        let residual = (&kk * &u - f).norm() / f.norm().max(1e-300);
        if residual > self.residual_limit {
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
