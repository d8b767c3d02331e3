//! The geometrically nonlinear re-solve of one pose: the full strategy's assembled model
//! ([`ElbowFe::full_model`]) solved by [`fem::nonlinear`] — St Venant–Kirchhoff bones and
//! cartilage, Green–Lagrange rods, the spiders as exact rigid links under large rotation —
//! first under gravity alone, then with the wrist load ramped in on top, each in load steps.
//!
//! Depends on: the equipped elbow and the full strategy (`super::elbow_fe`, `super::full`), the
//! result types (`super::solution`), the tension-only search (`super::tension`), the model's
//! errors (`model::error`), the muscle groups (`muscles`) and `fem`.
//!
//! Tension only: the search of [`super::tension`] runs on nonlinear solves, *starting from the
//! linear solve's slack set* (its likely answer, so usually one nonlinear solve), and ends only
//! when every active rod is in tension and every slack rod would be compressed — its Green–
//! Lagrange elongation negative — at the nonlinear equilibrium. A rod's two parts are the
//! gravity-alone force F_g (from the first stage) and the secant per newton (F − F_g)/w, so
//! F_g + w·(per newton) is the nonlinear force at the load solved exactly, and only there
//! (the nonlinear answer is not affine in w; the record's `valid_loads` is the secant's).
//!
//! The statics (`balance`) keep the linear solve's reference geometry: moment arms and the
//! external moment of the rigid pose. The joint reaction is taken about the elbow centre at the
//! deformed positions of the joint spiders' dependents.

use serde::{Deserialize, Serialize};

use super::elbow_fe::{arr, ElbowFe};
use super::full::FullModel;
use super::solution::{load_direction, muscle_forces, tension_record, PoseSolution};
use super::tension::{solve_tension_only_from, RodSolve, TensionOnly};
use crate::fem::nonlinear::{NonlinearOptions, NonlinearSolution, NonlinearSolver};
use crate::fem::{self, Rbe2Dofs};
use crate::model::error::ModelError;
use crate::model::muscle::MuscleGroup;

/// How a nonlinear pose solve went, beside its [`PoseSolution`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NonlinearRecord {
    /// Rotation of the wrist spider (its rigid rotation), degrees.
    pub wrist_rotation_deg: f64,
    /// Newton iterations of the answer's two stages (gravity, then the wrist load).
    pub newton_iterations: usize,
    /// Load increments halved on the way.
    pub cutbacks: usize,
    /// Largest relative residual of the answer's two stages.
    pub relative_residual: f64,
    /// Largest Cauchy von Mises stress per solid block (quadrature points), MPa.
    pub block_max_von_mises_mpa: Vec<f64>,
    /// Wall-clock seconds of the nonlinear solves (all slack sets tried).
    pub seconds: f64,
}

impl ElbowFe {
    /// Solves one pose geometrically nonlinearly (module doc), after the linear full solve
    /// whose slack set it starts from. Returns the nonlinear pose solution, the linear one and
    /// the record.
    pub fn solve_full_nonlinear(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
        opts: fem::SolverOptions,
        nonlinear: NonlinearOptions,
    ) -> Result<(PoseSolution, PoseSolution, NonlinearRecord), ModelError> {
        let (linear, _) = self.solve_full(aperture_deg, group, load_n, opts)?;
        let full = self.full_model(aperture_deg, group);
        let paths = self.paths(aperture_deg, group);
        let start: Vec<bool> = linear.muscles.iter().map(|m| m.slack).collect();
        let mut rods = NonlinearRods {
            solver: NonlinearSolver::new(&full.model, opts, nonlinear)?,
            gravity: fem::LoadCase::named("gravity").with_gravity(self.file.gravity_mm_s2),
            combined: fem::LoadCase::named("gravity_and_wrist_load")
                .with_gravity(self.file.gravity_mm_s2)
                .with_force(full.wrist, arr(load_direction(group) * load_n)),
            load_n,
            seconds: 0.0,
        };
        let tension = solve_tension_only_from(&mut rods, start, load_n)?;
        let record = tension_record(&paths, &tension);
        let TensionOnly {
            solved,
            slack,
            forces,
            ..
        } = tension;
        // The solver's state is that of the last set solved; make it the answer's.
        if rods.last_slack() != slack {
            rods.solve(&slack)?;
        }
        let joint = self.nonlinear_joint_reaction(&full, &mut rods.solver)?;
        let muscles = muscle_forces(&paths, &slack, |i| forces[i], load_n);
        let residual = solved
            .gravity
            .relative_residual
            .max(solved.loaded.relative_residual);
        let wrist_u = solved.loaded.displacement(full.wrist);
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
        let nl = NonlinearRecord {
            wrist_rotation_deg: spider_rotation_deg(&rods.solver, &solved.loaded, &full),
            newton_iterations: solved.gravity.iterations() + solved.loaded.iterations(),
            cutbacks: solved.gravity.cutbacks + solved.loaded.cutbacks,
            relative_residual: residual,
            block_max_von_mises_mpa: rods.solver.block_max_von_mises(),
            seconds: rods.seconds,
        };
        Ok((solution, linear, nl))
    }

    /// Force and moment (about the elbow centre) the humerus applies to the forearm through the
    /// joint spiders at the nonlinear equilibrium.
    fn nonlinear_joint_reaction(
        &self,
        full: &FullModel,
        solver: &mut NonlinearSolver,
    ) -> Result<fem::recover::Wrench, ModelError> {
        let c = self.kin.centre;
        let r = solver.residual_forces()?;
        let x = solver.current_positions();
        let mut total = fem::recover::Wrench {
            about: [c.x, c.y, c.z],
            ..Default::default()
        };
        for rbe2 in &full.model.rbe2s {
            if !full.joint_rbe2s.contains(&rbe2.name) {
                continue;
            }
            for &j in &rbe2.dependents {
                total.add(x[j], [r[3 * j], r[3 * j + 1], r[3 * j + 2]], [0.0; 3]);
            }
        }
        Ok(total)
    }
}

/// The rotation angle of the wrist spider at a solution, degrees: the norm of its rotation
/// vector, whose components the solution holds on the spider's orthonormal reference axes.
fn spider_rotation_deg(solver: &NonlinearSolver, sol: &NonlinearSolution, full: &FullModel) -> f64 {
    let wrist = full
        .model
        .rbe2s
        .iter()
        .position(|r| r.independent == full.wrist && r.dofs == Rbe2Dofs::Translations);
    let dofs = solver.system().dofs();
    let Some(Some(sp)) = wrist.map(|s| &dofs.spiders[s]) else {
        return 0.0;
    };
    (0..sp.axes.len())
        .map(|k| sol.u[sp.base + k].powi(2))
        .sum::<f64>()
        .sqrt()
        .to_degrees()
}

/// The assembled pose solved nonlinearly, as the tension-only search sees it.
struct NonlinearRods {
    solver: NonlinearSolver,
    gravity: fem::LoadCase,
    combined: fem::LoadCase,
    load_n: f64,
    seconds: f64,
}

/// One nonlinear solve of a slack set: gravity alone, then gravity and the wrist load, and the
/// rod forces at each.
struct NonlinearSolved {
    gravity: NonlinearSolution,
    loaded: NonlinearSolution,
    gravity_forces: Vec<f64>,
    loaded_forces: Vec<f64>,
}

impl NonlinearRods {
    fn last_slack(&self) -> Vec<bool> {
        self.solver
            .model()
            .rods
            .iter()
            .map(|r| !r.enabled)
            .collect()
    }
}

impl RodSolve for NonlinearRods {
    type Solved = NonlinearSolved;

    fn solve(&mut self, off: &[bool]) -> Result<NonlinearSolved, ModelError> {
        for (rod, &off) in off.iter().enumerate() {
            self.solver.set_rod_enabled(rod, !off);
        }
        self.solver.reset();
        let gravity = self.solver.solve(&self.gravity)?;
        let gravity_forces = self.solver.rod_forces();
        let loaded = self.solver.solve(&self.combined)?;
        let loaded_forces = self.solver.rod_forces();
        self.seconds += gravity.seconds + loaded.seconds;
        Ok(NonlinearSolved {
            gravity,
            loaded,
            gravity_forces,
            loaded_forces,
        })
    }

    fn rod_force(&self, solved: &NonlinearSolved, rod: usize) -> (f64, f64) {
        let g = solved.gravity_forces[rod];
        let per_newton = if self.load_n > 0.0 {
            (solved.loaded_forces[rod] - g) / self.load_n
        } else {
            0.0
        };
        (g, per_newton)
    }
}
