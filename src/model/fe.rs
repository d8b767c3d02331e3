//! The elbow as a finite-element model: both segments' tet10 meshes with Table 1 materials,
//! RBE2 spiders at the insertions, the wrist and the joint, the muscles as RODs, the fixed
//! proximal humerus, gravity and the wrist load — posed at any aperture, in either of the
//! paper's two load cases (flexors with the load down, extensors with the load up).
//!
//! Two ways to solve one pose, one answer:
//!
//! - [`ElbowFe::solve_full`] assembles everything into one sparse model and solves it with
//!   [`fem::System`] — the reference, and the only way for the paper's cartilage-tie joint,
//!   whose tie pairs change with the pose.
//! - [`CondensedElbow`] (hinge joint) condenses each segment once, in its own frame, onto its
//!   interface nodes (hinge points, insertion spiders, wrist) — exact for linear statics (Guyan)
//!   — so that every pose is a rotation of the forearm's condensed matrix plus a dense solve of a
//!   few dozen unknowns. Full fields come back by [`CondensedElbow::recover_stresses`].
//!   A test holds the two to the same rod forces.
//!
//! Modelling choices (docs/MODEL.md says why): every bone spider is an RBE2 `123` (force
//! through the independent node, no moment, as the paper's); the humerus end of each ROD (where
//! the muscle leaves the humerus or its wrap cylinder) moves rigidly with a humerus frame node,
//! a `123456` spider on a shaft cross-section — so muscle and joint forces load the humerus as
//! a self-balanced pair instead of bending it as a cantilever; the ROD's stiffness uses the
//! whole path length, EA/L_path.
//!
//! Depends on `fem` and the rest of `model`; never on HTTP, jobs or datasets.

use std::collections::BTreeMap;

use nalgebra::{DMatrix, Point3, Rotation3, Vector3};
use serde::Serialize;

pub use super::elbow::HUMERUS_FRAME_BAND_MM;
use super::elbow::{ElbowMeshes, SegmentInterfaces, SegmentMesh};
use super::error::ModelError;
use super::file::{JointModel, ModelFile};
use super::mesher::Tissue;
use super::muscle::{Muscle, MuscleGroup, MusclePath, MuscleSet};
use super::pose::{flexion_rad, Kinematics};
use crate::fem::{self, Rbe2Dofs, RodSection};

/// A pivot L_ii² below this fraction of K_ii marks a mechanism (as in `fem::SolverOptions`).
const PIVOT_TOLERANCE: f64 = 1e-10;
/// A dense pose solve whose relative residual exceeds this is ill-posed (as in the fem solver).
const RESIDUAL_LIMIT: f64 = 1e-6;

/// Reference external load of the paper's design of experiment, N.
pub const REFERENCE_LOAD_N: f64 = 150.0;

/// Direction (world, unit) of the external wrist load in a load case: down for flexors.
pub fn load_direction(group: MuscleGroup) -> Vector3<f64> {
    match group {
        MuscleGroup::Flexors => Vector3::new(0.0, -1.0, 0.0),
        MuscleGroup::Extensors => Vector3::new(0.0, 1.0, 0.0),
    }
}

/// One segment's FE model in its own frame (H for the upper arm, F for the forearm).
#[derive(Debug, Clone)]
pub struct SegmentFe {
    pub fem: fem::Model,
    /// Body name of every solid block (blocks are per body and tissue).
    pub block_bodies: Vec<String>,
    /// Mass of the segment's solids, kg.
    pub mass_kg: f64,
    /// Centre of mass, segment frame, mm.
    pub centre_of_mass: Point3<f64>,
    /// Number of mesh nodes (the spider nodes come after them).
    pub mesh_nodes: usize,
}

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
    spiders: Spiders,
}

/// The independent nodes of the spiders that tie the segments to the rods, the load and the
/// joint (indices in the segments' own FE models).
#[derive(Debug, Clone)]
struct Spiders {
    /// Hinge spider nodes (medial, lateral) in the upper arm (hinge joint only).
    upper_hinges: Vec<usize>,
    /// Hinge spider nodes (medial, lateral) in the forearm (hinge joint only).
    forearm_hinges: Vec<usize>,
    /// Insertion spider node of every muscle in the forearm (shared by muscles that share
    /// an insertion point).
    insertion: BTreeMap<Muscle, usize>,
    /// Wrist spider node in the forearm (where the load goes).
    wrist: usize,
    /// The humerus frame node in the upper arm: independent node (with rotations) of a
    /// `123456` spider on a shaft cross-section; the humerus ends of the rods follow it rigidly.
    humerus_frame: usize,
}

impl Spiders {
    /// Fixes the support and adds every spider of the segments' interfaces, in their order:
    /// the humerus frame, the forearm attachments, then (hinge joint) each hinge point's upper
    /// and forearm spiders. A node is the dependent of one spider only: each spider takes the
    /// candidates that no earlier spider took.
    fn attach(
        upper: &mut fem::Model,
        forearm: &mut fem::Model,
        interfaces: &SegmentInterfaces,
        kin: &Kinematics,
        joint: JointModel,
    ) -> Result<Self, ModelError> {
        let mut upper_used = vec![false; upper.nodes.len()];
        let mut forearm_used = vec![false; forearm.nodes.len()];
        for &node in &interfaces.support_nodes {
            upper.fix(node, fem::DofSet::TRANSLATIONS);
        }
        let humerus_frame =
            add_humerus_frame(upper, &interfaces.humerus_frame_band, kin, &mut upper_used)?;

        let mut insertion = BTreeMap::new();
        let mut wrist = None;
        for (k, area) in interfaces.forearm_attachments.iter().enumerate() {
            let node = add_spider(
                forearm,
                &area.name,
                area.point_f,
                &area.nodes,
                &mut forearm_used,
            )?;
            for &m in &area.muscles {
                insertion.insert(m, node);
            }
            if k == interfaces.wrist {
                wrist = Some(node);
            }
        }
        let wrist = wrist.expect("the wrist is one of the forearm attachments");

        let (mut upper_hinges, mut forearm_hinges) = (Vec::new(), Vec::new());
        if joint == JointModel::Hinge {
            for hinge in &interfaces.hinge_points {
                let world = hinge.world;
                let in_f = world - kin.centre;
                let name = format!("hinge_{}", hinge.name);
                upper_hinges.push(add_spider(
                    upper,
                    &name,
                    [world.x, world.y, world.z],
                    &hinge.humerus_nodes,
                    &mut upper_used,
                )?);
                forearm_hinges.push(add_spider(
                    forearm,
                    &name,
                    [in_f.x, in_f.y, in_f.z],
                    &hinge.forearm_nodes,
                    &mut forearm_used,
                )?);
            }
        }
        Ok(Self {
            upper_hinges,
            forearm_hinges,
            insertion,
            wrist,
            humerus_frame,
        })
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
    /// Largest relative residual of the solves behind this result.
    pub relative_residual: f64,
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
    /// The muscle came out in compression and was switched off (force 0) and the pose re-solved.
    pub slack: bool,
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

fn p3(p: [f64; 3]) -> Point3<f64> {
    Point3::from(p)
}

fn arr(v: Vector3<f64>) -> [f64; 3] {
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
    fn rod_section(&self, path: &MusclePath) -> RodSection {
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
        let theta = flexion_rad(aperture_deg);
        let a = self.kin.axis.into_inner();
        let c = self.kin.centre;
        let wrist = self.kin.forearm_to_world(p3(self.file.wrist_f), theta);
        let com = self
            .kin
            .forearm_to_world(self.forearm.centre_of_mass, theta);
        let weight = self.gravity() * (self.forearm.mass_kg * 1e-3);
        let load = load_direction(group) * load_n;
        let moment = a.dot(&((wrist - c).cross(&load))) + a.dot(&((com - c).cross(&weight)));
        -moment
    }

    /// Solves one pose and load case on the whole assembled model (reference path; any joint).
    pub fn solve_full(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
        opts: fem::SolverOptions,
    ) -> Result<(PoseSolution, FullPose), ModelError> {
        let mut full = self.full_model(aperture_deg, group);
        let cases = [
            fem::LoadCase::named("gravity").with_gravity(self.file.gravity_mm_s2),
            fem::LoadCase::named("unit_wrist_load")
                .with_force(full.wrist, arr(load_direction(group))),
        ];
        let mut system = fem::System::new(&full.model, opts)?;
        let paths = self.paths(aperture_deg, group);
        let mut slack = vec![false; paths.len()];
        loop {
            let sols = system.solve(&full.model, &cases)?;
            let g = fem::recover::rod_forces(&full.model, &sols[0]);
            let u = fem::recover::rod_forces(&full.model, &sols[1]);
            let combined: Vec<f64> = (0..paths.len())
                .map(|i| g[i].force + load_n * u[i].force)
                .collect();
            // Tension only: switch the most compressed active muscle off and re-solve.
            let worst = (0..paths.len())
                .filter(|&i| !slack[i] && combined[i] < -1e-9)
                .min_by(|&a, &b| combined[a].total_cmp(&combined[b]));
            if let Some(i) = worst {
                slack[i] = true;
                full.model.rods[i].enabled = false;
                system.update(&full.model)?;
                continue;
            }
            let residual = sols.iter().map(|s| s.relative_residual).fold(0.0, f64::max);
            let combined_u: Vec<f64> = sols[0]
                .u
                .iter()
                .zip(&sols[1].u)
                .map(|(a, b)| a + load_n * b)
                .collect();
            let joint = self.full_joint_reaction(&full, &system, &cases, &sols, load_n)?;
            let muscles = muscle_forces(&paths, &slack, |i| (g[i].force, u[i].force), load_n);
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
            );
            let combined_solution = fem::Solution {
                load_case: format!("{group}_{load_n}N_and_gravity"),
                u: combined_u,
                relative_residual: residual,
            };
            return Ok((
                solution,
                FullPose {
                    model: full.model,
                    combined: combined_solution,
                    forearm_offset: full.forearm_offset,
                },
            ));
        }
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

    #[allow(clippy::too_many_arguments)]
    fn pose_solution(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
        muscles: Vec<MuscleForce>,
        joint: fem::recover::Wrench,
        wrist_displacement_mm: [f64; 3],
        relative_residual: f64,
    ) -> PoseSolution {
        let a = self.kin.axis.into_inner();
        let balance = Balance {
            external_moment_nmm: self.external_moment_nmm(aperture_deg, group, load_n),
            muscle_moment_nmm: muscles.iter().map(|m| m.force_n * m.moment_arm_mm).sum(),
            joint_moment_nmm: a.dot(&Vector3::from(joint.moment)),
        };
        PoseSolution {
            aperture_deg,
            load_case: group,
            load_n,
            muscles,
            balance,
            joint_reaction_n: joint.force,
            wrist_displacement_mm,
            relative_residual,
        }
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
        })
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

/// Both segments condensed onto their interfaces; each pose is a small dense solve.
pub struct CondensedElbow<'a> {
    pub elbow: &'a ElbowFe,
    upper: fem::condense::Condensed,
    forearm: fem::condense::Condensed,
    /// Forearm interface nodes (hinges first, in the order of `upper`'s retained hinges).
    interface: Vec<usize>,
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
        let rods: Vec<(Vec<(usize, f64)>, f64)> = paths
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
        let mut slack = vec![false; paths.len()];
        loop {
            let mut kk = k.clone();
            for ((c, s), off) in rods.iter().zip(&slack) {
                if *off {
                    continue;
                }
                for &(a, ca) in c {
                    for &(b, cb) in c {
                        kk[(a, b)] += s * ca * cb;
                    }
                }
            }
            let mechanism = || {
                ModelError::from(fem::FemError::InvalidModel(format!(
                    "the elbow at {aperture_deg}° is a mechanism: nothing holds the forearm about the hinge (every muscle of the {group} slack?)"
                )))
            };
            // The hinge leaves the rotation about its axis to the muscles alone.
            if slack.iter().all(|&off| off) {
                return Err(mechanism());
            }
            let chol = kk.clone().cholesky().ok_or_else(mechanism)?;
            // A pivot that lost all but 1e-10 of its diagonal is a zero-stiffness direction
            // left positive only by round-off (the fem solver's criterion too).
            let l = chol.l_dirty();
            if (0..n).any(|i| l[(i, i)] * l[(i, i)] < PIVOT_TOLERANCE * kk[(i, i)].abs()) {
                return Err(mechanism());
            }
            let u = chol.solve(&f);
            let residual = (&kk * &u - &f).norm() / f.norm().max(1e-300);
            if residual > RESIDUAL_LIMIT {
                return Err(mechanism());
            }
            let force = |i: usize, col: usize| -> f64 {
                if slack[i] {
                    return 0.0;
                }
                let (c, s) = &rods[i];
                s * c.iter().map(|&(a, ca)| ca * u[(a, col)]).sum::<f64>()
            };
            let combined: Vec<f64> = (0..paths.len())
                .map(|i| force(i, 0) + load_n * force(i, 1))
                .collect();
            // Tension only: switch the most compressed active muscle off and re-solve.
            let worst = (0..paths.len())
                .filter(|&i| !slack[i] && combined[i] < -1e-9)
                .min_by(|&a, &b| combined[a].total_cmp(&combined[b]));
            if let Some(i) = worst {
                slack[i] = true;
                continue;
            }
            let muscles = muscle_forces(&paths, &slack, |i| (force(i, 0), force(i, 1)), load_n);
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
            return Ok((solution, pose));
        }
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

    /// Full displacement fields of solved poses and the largest von Mises stress per body
    /// (bone and cartilage of a body together), MPa, per pose.
    pub fn recover_stresses(
        &mut self,
        poses: &[CondensedPose],
    ) -> Result<Vec<BTreeMap<String, f64>>, ModelError> {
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
        use rayon::prelude::*;
        let per_pose: Vec<BTreeMap<String, f64>> = upper
            .par_iter()
            .zip(forearm.par_iter())
            .map(|(su, sf)| {
                let mut out = BTreeMap::new();
                body_maxima(&elbow.upper, su, &mut out);
                body_maxima(&elbow.forearm, sf, &mut out);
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

fn vtu_bytes(
    model: &fem::Model,
    displacement: &[[f64; 3]],
    von_mises: &[f64],
    rod_force: &[f64],
) -> Vec<u8> {
    let mut out = Vec::new();
    fem::vtk::write_vtu(
        &mut out,
        model,
        fem::vtk::VtuFields {
            displacement: Some(displacement),
            von_mises: Some(von_mises),
            rod_force: Some(rod_force),
        },
    )
    .expect("writing to memory cannot fail");
    out
}

/// Largest nodal von Mises per body of a segment's solution, merged into `out`.
fn body_maxima(segment: &SegmentFe, solution: &fem::Solution, out: &mut BTreeMap<String, f64>) {
    let field = fem::recover::stresses(&segment.fem, solution);
    for (block, max) in field.block_max.iter().enumerate() {
        let body = &segment.block_bodies[block];
        let entry = out.entry(body.clone()).or_insert(0.0);
        *entry = entry.max(max.max_nodal);
    }
}

fn muscle_forces(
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

/// An RBE2 `123` spider at `point` over the not-yet-used `candidates`.
fn add_spider(
    model: &mut fem::Model,
    name: &str,
    point: [f64; 3],
    candidates: &[usize],
    used: &mut Vec<bool>,
) -> Result<usize, ModelError> {
    let dependents: Vec<usize> = candidates.iter().copied().filter(|&n| !used[n]).collect();
    if dependents.is_empty() {
        return Err(ModelError::EmptySpider {
            spider: name.to_string(),
            point,
        });
    }
    for &n in &dependents {
        used[n] = true;
    }
    let node = model.add_node(point);
    used.push(false);
    model.add_rbe2(name, node, dependents, Rbe2Dofs::Translations);
    Ok(node)
}

/// A segment mesh as an FE model: one block per part, Table 1 materials with densities scaled
/// to the segment mass.
fn segment_fe(file: &ModelFile, segment: &SegmentMesh) -> SegmentFe {
    let mesh = &segment.mesh;
    let mut model = fem::Model::new(mesh.nodes.clone());
    let mut block_bodies = Vec::new();
    let mut mass_t = 0.0;
    let mut moment = Vector3::zeros();
    for (p, part) in mesh.parts.iter().enumerate() {
        let spec = match part.tissue {
            Tissue::Bone => file.materials.bone,
            Tissue::Cartilage => file.materials.cartilage,
        };
        let density_t_mm3 = segment.mass.part_density_t_mm3[p];
        // fem::Material takes kg/m³ (1 kg/m³ = 1e-12 t/mm³).
        let material = fem::Material::new(spec.young_mpa, spec.poisson, density_t_mm3 / 1e-12);
        let connectivity: Vec<usize> = mesh
            .tets
            .iter()
            .zip(&mesh.tet_part)
            .filter(|(_, &tp)| tp == p)
            .flat_map(|(t, _)| t.iter().copied())
            .collect();
        if connectivity.is_empty() {
            continue;
        }
        for t in connectivity.chunks_exact(10) {
            let x: Vec<Vector3<f64>> = t[..4]
                .iter()
                .map(|&n| Vector3::from(mesh.nodes[n]))
                .collect();
            let volume = (x[1] - x[0]).dot(&(x[2] - x[0]).cross(&(x[3] - x[0]))) / 6.0;
            let centroid = (x[0] + x[1] + x[2] + x[3]) / 4.0;
            mass_t += density_t_mm3 * volume;
            moment += centroid * (density_t_mm3 * volume);
        }
        let tissue = match part.tissue {
            Tissue::Bone => "bone",
            Tissue::Cartilage => "cartilage",
        };
        model.add_solid(fem::SolidBlock {
            name: format!("{} {tissue}", part.body),
            body: block_bodies.len(),
            kind: fem::SolidKind::Tet10,
            material,
            connectivity,
        });
        block_bodies.push(part.body.clone());
    }
    SegmentFe {
        mesh_nodes: mesh.nodes.len(),
        fem: model,
        block_bodies,
        mass_kg: mass_t * 1e3,
        centre_of_mass: Point3::from(moment / mass_t),
    }
}

/// The humerus frame spider: a `123456` RBE2 whose independent node sits at the centroid of the
/// not-yet-used nodes of the humerus shaft band ([`HUMERUS_FRAME_BAND_MM`] above the elbow
/// centre).
fn add_humerus_frame(
    model: &mut fem::Model,
    band: &[usize],
    kin: &Kinematics,
    used: &mut Vec<bool>,
) -> Result<usize, ModelError> {
    let band: Vec<usize> = band.iter().copied().filter(|&n| !used[n]).collect();
    if band.is_empty() {
        let (lo, hi) = HUMERUS_FRAME_BAND_MM;
        return Err(ModelError::EmptySpider {
            spider: "humerus_frame".into(),
            point: [kin.centre.x, kin.centre.y + 0.5 * (lo + hi), kin.centre.z],
        });
    }
    let centroid = band
        .iter()
        .map(|&n| Vector3::from(model.nodes[n]))
        .sum::<Vector3<f64>>()
        / band.len() as f64;
    for &n in &band {
        used[n] = true;
    }
    let node = model.add_node(arr(centroid));
    used.push(false);
    model.add_rbe2("humerus_frame", node, band, Rbe2Dofs::All);
    Ok(node)
}
