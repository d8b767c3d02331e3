//! Geometrically nonlinear statics: total Lagrangian, St Venant–Kirchhoff Tet4/Tet10 solids and
//! Green–Lagrange rods under large rotation with small strain, RBE2 spiders as exact rigid links,
//! Newton–Raphson with the consistent tangent (material + geometric stiffness + the spiders'
//! constraint stiffness) and load stepping with cutback.
//!
//! Depends on: [`crate::fem::solve`] (the linear system whose pattern, ordering and symbolic
//! Cholesky analysis every Newton step reuses — the sparsity does not change with the
//! geometry), [`crate::fem::assembly`], [`crate::fem::constraint`], [`crate::fem::dofs`],
//! [`crate::fem::element`], [`crate::fem::material`], [`crate::fem::reference`],
//! [`crate::fem::mesh`] and [`crate::fem::error`].
//!
//! - [`elements`] — the SVK solid and the Green–Lagrange rod: internal force and tangent.
//! - [`rigid`] — spider rotations, exact dependent positions, the constraint stiffness.
//!
//! What stays as in the linear solve, and why it is exact or bounded:
//!
//! - Loads are dead: gravity and nodal forces keep their direction and magnitude (a weight and
//!   a hanging load do); nodal moments are spatially fixed, conservative only for rotation about
//!   a fixed axis (the end-moment cantilever), which is where they are used.
//! - Supports hold translations at their prescribed values (ramped with the load). A supported
//!   rotation component holds that component of the spin at zero (exact for a fully clamped
//!   node; a nonzero prescribed rotation is refused).
//! - Springs stay linear (f = K u on global axes); the elbow has none.
//!
//! One [`NonlinearSolver::solve`] ramps the applied load linearly from the last equilibrium's to
//! the given case's in [`NonlinearOptions::steps`] equal increments; an increment whose Newton
//! iteration does not converge (or whose tangent is not positive definite, or which turns an
//! element inside out) is halved, up to [`NonlinearOptions::max_cutbacks`] times. Convergence:
//! ‖Tᵀ(f_int − f_ext)‖ ≤ tolerance · max(‖Tᵀ f_ext‖, ‖reactions‖), every residual recorded;
//! or, for a path driven by prescribed displacements alone that ends with no force at all (a
//! rigid motion), the last Newton correction ≤ tolerance · ‖u‖.

pub mod elements;
pub mod rigid;

use std::time::Instant;

use faer::Mat;
use rayon::prelude::*;
use serde::Serialize;

use crate::fem::assembly::{element_dofs, scatter, ElemRef, Pattern};
use crate::fem::constraint::{Reduction, Role};
use crate::fem::dofs::DofMap;
use crate::fem::element::spring;
use crate::fem::error::FemError;
use crate::fem::mesh::{Dof, LoadCase, Model, Point};
use crate::fem::solve::{load_vector_full, Solution, SolverOptions, System};
use rigid::{current_positions, RigidLinks};

/// Settings of the nonlinear solve.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct NonlinearOptions {
    /// Equal load increments per [`NonlinearSolver::solve`].
    pub steps: usize,
    /// Newton iterations allowed per increment.
    pub max_iterations: usize,
    /// Relative residual at which an increment has converged.
    pub tolerance: f64,
    /// How many times a failing increment may be halved.
    pub max_cutbacks: usize,
}

impl Default for NonlinearOptions {
    fn default() -> Self {
        NonlinearOptions {
            steps: 4,
            max_iterations: 25,
            tolerance: 1e-10,
            max_cutbacks: 6,
        }
    }
}

/// One converged load increment: the load factor reached (0‥1 along this solve's ramp) and the
/// relative residual before every Newton correction, ending with the converged one.
#[derive(Clone, Debug, Serialize)]
pub struct Increment {
    /// Load factor at the end of the increment.
    pub load_factor: f64,
    /// Relative residuals r₀, r₁, …, the last ≤ the tolerance.
    pub residuals: Vec<f64>,
}

/// A converged nonlinear solve.
#[derive(Clone, Debug)]
pub struct NonlinearSolution {
    /// Load case name.
    pub load_case: String,
    /// Full DOF vector: translations; rotation vectors at nodes with rotations and, for `123`
    /// spiders, the rotation vector's components on the reference axes.
    pub u: Vec<f64>,
    /// Final relative residual.
    pub relative_residual: f64,
    /// Every converged increment.
    pub increments: Vec<Increment>,
    /// Increments halved on the way.
    pub cutbacks: usize,
    /// Wall-clock seconds.
    pub seconds: f64,
}

impl NonlinearSolution {
    /// Displacement of node `n`, mm.
    pub fn displacement(&self, n: usize) -> Point {
        [self.u[3 * n], self.u[3 * n + 1], self.u[3 * n + 2]]
    }

    /// Newton iterations over all increments.
    pub fn iterations(&self) -> usize {
        self.increments
            .iter()
            .map(|i| i.residuals.len().saturating_sub(1))
            .sum()
    }

    /// The displacements as a [`Solution`] (for writers that take one).
    pub fn as_solution(&self) -> Solution {
        Solution {
            load_case: self.load_case.clone(),
            u: self.u.clone(),
            relative_residual: self.relative_residual,
        }
    }
}

/// The applied load at one point of the path: full external force and prescribed values.
#[derive(Clone, Debug)]
struct Applied {
    force: Vec<f64>,
    prescribed: Vec<f64>,
}

impl Applied {
    fn towards(&self, to: &Applied, t: f64) -> Applied {
        let mix = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect();
        Applied {
            force: mix(&self.force, &to.force),
            prescribed: mix(&self.prescribed, &to.prescribed),
        }
    }
}

/// The equilibrium state: displacements, spider rotations, the load it carries.
#[derive(Clone, Debug)]
struct State {
    u: Vec<f64>,
    links: RigidLinks,
    applied: Applied,
}

/// A nonlinear solver for one model: the linear system at the reference (its symbolic analysis
/// is reused by every Newton step) and the current equilibrium, which successive
/// [`solve`](Self::solve) calls continue from.
pub struct NonlinearSolver {
    system: System,
    reference: Model,
    current: Model,
    state: State,
    opts: NonlinearOptions,
}

/// What one assembly at the current state returns.
struct Assembled {
    dofs: DofMap,
    red: Reduction,
    values: Vec<f64>,
    residual: Vec<f64>,
    min_det_f: f64,
}

impl NonlinearSolver {
    /// Builds the linear system of `model` (numbering, constraints, restraint check, pattern,
    /// ordering, symbolic and numeric factorization) and the unloaded state.
    pub fn new(
        model: &Model,
        solver: SolverOptions,
        opts: NonlinearOptions,
    ) -> Result<NonlinearSolver, FemError> {
        if opts.steps == 0 || opts.max_iterations == 0 {
            return Err(FemError::InvalidModel(
                "the nonlinear solve needs at least one step and one iteration".into(),
            ));
        }
        let system = System::new(model, solver)?;
        let links = RigidLinks::new(model, system.dofs());
        let n_full = system.dofs().n_full();
        let n_fixed = system.reduction().n_fixed();
        Ok(NonlinearSolver {
            reference: model.clone(),
            current: model.clone(),
            state: State {
                u: vec![0.0; n_full],
                links,
                applied: Applied {
                    force: vec![0.0; n_full],
                    prescribed: vec![0.0; n_fixed],
                },
            },
            system,
            opts,
        })
    }

    /// The linear system at the reference configuration (factorized with the rods enabled as at
    /// construction).
    pub fn system(&self) -> &System {
        &self.system
    }

    /// The reference model.
    pub fn model(&self) -> &Model {
        &self.reference
    }

    /// Switches rod `rod` on or off (the pattern keeps it either way) and returns to the
    /// unloaded state.
    pub fn set_rod_enabled(&mut self, rod: usize, enabled: bool) {
        self.reference.rods[rod].enabled = enabled;
        self.current.rods[rod].enabled = enabled;
        self.reset();
    }

    /// Back to the unloaded reference state.
    pub fn reset(&mut self) {
        let n_full = self.state.u.len();
        self.state = State {
            u: vec![0.0; n_full],
            links: RigidLinks::new(&self.reference, self.system.dofs()),
            applied: Applied {
                force: vec![0.0; n_full],
                prescribed: vec![0.0; self.system.reduction().n_fixed()],
            },
        };
    }

    /// Axial force of every rod at the current state, N (tension positive; would-be for a
    /// disabled rod: what it would carry if it were on).
    pub fn rod_forces(&self) -> Vec<f64> {
        let m = &self.reference;
        m.rods
            .iter()
            .map(|r| {
                let [a, b] = r.nodes;
                let u = |n: usize| {
                    [
                        self.state.u[3 * n],
                        self.state.u[3 * n + 1],
                        self.state.u[3 * n + 2],
                    ]
                };
                elements::rod_state(m.nodes[a], m.nodes[b], &r.section, u(a), u(b)).axial_force
            })
            .collect()
    }

    /// The full residual f_int − f_ext at the current state: at a fixed DOF the support
    /// reaction, at an RBE2 dependent the force the spider applies to it (as
    /// [`crate::fem::recover::residual_forces`] for the linear solve), ≈ 0 elsewhere.
    pub fn residual_forces(&mut self) -> Result<Vec<f64>, FemError> {
        Ok(self.assemble()?.residual)
    }

    /// Node positions at the current state, mm.
    pub fn current_positions(&self) -> Vec<Point> {
        current_positions(&self.reference, &self.state.u)
    }

    /// Largest von Mises stress of the Cauchy stress σ = F S Fᵀ / det F over the quadrature
    /// points of each solid block, MPa (the linear strain of a rotated body is not zero, so the
    /// linear recovery does not apply to a nonlinear state).
    pub fn block_max_von_mises(&self) -> Vec<f64> {
        let m = &self.reference;
        m.solids
            .iter()
            .map(|b| {
                (0..b.len())
                    .into_par_iter()
                    .map(|e| {
                        let x = crate::fem::element::solid::element_coords(m, b, e);
                        let ue: Vec<f64> = b
                            .element(e)
                            .iter()
                            .flat_map(|&n| (0..3).map(move |c| self.state.u[3 * n + c]))
                            .collect();
                        elements::max_cauchy_von_mises(b.kind, &x, &ue, &b.material)
                    })
                    .reduce(|| 0.0, f64::max)
            })
            .collect()
    }

    /// Ramps the load from the current equilibrium's to `load`'s and returns the equilibrium
    /// reached (module doc: steps, cutbacks, convergence).
    pub fn solve(&mut self, load: &LoadCase) -> Result<NonlinearSolution, FemError> {
        let t0 = Instant::now();
        let target = self.applied(load)?;
        let start = self.state.applied.clone();
        let mut increments = Vec::new();
        let mut cutbacks = 0;
        let (mut reached, mut step) = (0.0_f64, 1.0 / self.opts.steps as f64);
        while reached < 1.0 {
            let next = (reached + step).min(1.0);
            let goal = start.towards(&target, next);
            let saved = self.state.clone();
            match self.increment(goal) {
                Ok(residuals) => {
                    increments.push(Increment {
                        load_factor: next,
                        residuals,
                    });
                    reached = next;
                }
                Err(e) => {
                    self.state = saved;
                    if cutbacks >= self.opts.max_cutbacks {
                        return Err(e);
                    }
                    cutbacks += 1;
                    step *= 0.5;
                }
            }
        }
        let mut u = self.state.u.clone();
        self.state
            .links
            .write_rotations(&self.reference, self.system.dofs(), &mut u);
        let relative_residual = increments
            .last()
            .and_then(|i: &Increment| i.residuals.last().copied())
            .unwrap_or(0.0);
        Ok(NonlinearSolution {
            load_case: load.name.clone(),
            u,
            relative_residual,
            increments,
            cutbacks,
            seconds: t0.elapsed().as_secs_f64(),
        })
    }

    /// The full external force and prescribed values of a load case.
    fn applied(&self, load: &LoadCase) -> Result<Applied, FemError> {
        let dofs = self.system.dofs();
        let red = self.system.reduction();
        let force = load_vector_full(&self.reference, dofs, load)?;
        let mut prescribed = vec![0.0; red.n_fixed()];
        for &(node, d, v) in &load.prescribed {
            let full = match d.index() {
                k @ 0..=2 => Some(dofs.translation(node, k)),
                k => dofs.rotation(node, k - 3),
            };
            match full.map(|x| red.roles[x]) {
                Some(Role::Fixed(p)) if d.index() < 3 || v == 0.0 => prescribed[p] = v,
                Some(Role::Fixed(_)) => {
                    return Err(FemError::InvalidModel(format!(
                        "load case {}: the nonlinear solve takes no nonzero prescribed rotation \
                         ({} at node {node})",
                        load.name,
                        Dof::label(d)
                    )))
                }
                _ => {
                    return Err(FemError::InvalidModel(format!(
                        "load case {}: prescribed {} at node {node} is not a supported DOF",
                        load.name,
                        d.label()
                    )))
                }
            }
        }
        Ok(Applied { force, prescribed })
    }

    /// Newton iterations to equilibrium under `goal`; the residual history on success.
    fn increment(&mut self, goal: Applied) -> Result<Vec<f64>, FemError> {
        let red0 = self.system.reduction().clone();
        for (p, &d) in red0.fixed_to_full.iter().enumerate() {
            if d < 3 * self.reference.nodes.len() {
                self.state.u[d] = goal.prescribed[p];
            }
        }
        self.state.applied = goal;
        self.state
            .links
            .place_dependents(&self.reference, &mut self.state.u);
        let mut residuals = Vec::new();
        let mut last_step = f64::INFINITY;
        for _ in 0..=self.opts.max_iterations {
            let mut a = self.assemble()?;
            let fr = a.red.restrict(&self.state.applied.force);
            let rr = a.red.restrict(&a.residual);
            let reactions: f64 = a
                .red
                .fixed_to_full
                .iter()
                .map(|&d| a.residual[d].powi(2))
                .sum::<f64>()
                .sqrt();
            let scale = norm(&fr).max(reactions);
            let res = if scale > 0.0 {
                norm(&rr) / scale
            } else {
                norm(&rr)
            };
            residuals.push(res);
            if !res.is_finite() {
                break;
            }
            if res <= self.opts.tolerance || last_step <= self.opts.tolerance * norm(&self.state.u)
            {
                return Ok(residuals);
            }
            if a.min_det_f <= 0.0 {
                return Err(FemError::InvalidModel(format!(
                    "an element turned inside out in the nonlinear solve (det F = {:.3e})",
                    a.min_det_f
                )));
            }
            if residuals.len() > 3 && res > 1e3 * residuals[0] {
                break;
            }
            self.state.links.add_constraint_stiffness(
                &self.current,
                &a.dofs,
                &a.red,
                self.pattern(),
                &a.residual,
                &mut a.values,
            );
            self.system.factorize_with(&self.reference, &a.values)?;
            let mut rhs = Mat::<f64>::zeros(rr.len(), 1);
            for (i, v) in rr.iter().enumerate() {
                rhs[(i, 0)] = -v;
            }
            self.system.solve_reduced_in_place(rhs.as_mut())?;
            let dq: Vec<f64> = (0..rr.len()).map(|i| rhs[(i, 0)]).collect();
            last_step = norm(&dq);
            let delta = a.red.expand(&dq, &vec![0.0; a.red.n_fixed()]);
            self.state.links.apply_increment(
                &self.reference,
                &a.dofs,
                &a.red,
                &delta,
                &mut self.state.u,
            );
        }
        Err(FemError::Inaccurate {
            residual: residuals.last().copied().unwrap_or(f64::NAN),
            limit: self.opts.tolerance,
        })
    }

    fn pattern(&self) -> &Pattern {
        self.system.matrix_parts().0
    }

    /// Tangent (reduced, on the current reduction) and full residual f_int − f_ext at the
    /// current state.
    fn assemble(&mut self) -> Result<Assembled, FemError> {
        self.current.nodes = current_positions(&self.reference, &self.state.u);
        let dofs = DofMap::new(&self.current);
        if dofs.n_full() != self.state.u.len() {
            return Err(FemError::StructureChanged(
                "a spider's rotation axes changed in number under the deformation".into(),
            ));
        }
        let red = Reduction::new(&self.current, &dofs)?;
        if !red.same_structure(self.system.reduction()) {
            return Err(FemError::StructureChanged(
                "the RBE2 reduction changed structure under the deformation".into(),
            ));
        }
        let pat = self.pattern();
        let mut values = vec![0.0; pat.nnz()];
        let mut f_int = vec![0.0; dofs.n_full()];
        let elems = self.system.elements();
        let mut min_det_f = f64::INFINITY;
        const BATCH: usize = 4096;
        for chunk in elems.chunks(BATCH) {
            let mats: Vec<ElementPart> = chunk
                .par_iter()
                .map(|&e| element_part(&self.reference, &dofs, e, &self.state.u))
                .collect();
            for m in &mats {
                if m.min_det_j <= 0.0 {
                    return Err(FemError::InvalidModel(format!(
                        "an element is inverted or degenerate (det J = {:.3e})",
                        m.min_det_j
                    )));
                }
                min_det_f = min_det_f.min(m.min_det_f);
                scatter(&red, pat, &m.dofs, m.dofs.len(), &m.k, &mut values);
                for (a, &d) in m.dofs.iter().enumerate() {
                    f_int[d] += m.f[a];
                }
            }
        }
        let residual = f_int
            .iter()
            .zip(&self.state.applied.force)
            .map(|(i, e)| i - e)
            .collect();
        Ok(Assembled {
            dofs,
            red,
            values,
            residual,
            min_det_f,
        })
    }
}

/// One element's internal force, tangent and DOFs.
struct ElementPart {
    dofs: Vec<usize>,
    f: Vec<f64>,
    k: Vec<f64>,
    min_det_j: f64,
    min_det_f: f64,
}

fn element_part(model: &Model, dofs: &DofMap, e: ElemRef, u: &[f64]) -> ElementPart {
    let mut eds = Vec::new();
    element_dofs(model, dofs, e, &mut eds);
    let nd = eds.len();
    let ue: Vec<f64> = eds.iter().map(|&d| u[d]).collect();
    let mut f = vec![0.0; nd];
    let mut k = vec![0.0; nd * nd];
    let (mut min_det_j, mut min_det_f) = (f64::INFINITY, f64::INFINITY);
    match e {
        ElemRef::Solid { block, e } => {
            let b = &model.solids[block as usize];
            let x = crate::fem::element::solid::element_coords(model, b, e as usize);
            (min_det_j, min_det_f) =
                elements::svk_solid(b.kind, &x, &ue, &b.material, &mut f, &mut k);
        }
        ElemRef::Rod(i) => {
            let r = &model.rods[i as usize];
            if r.enabled {
                let st = elements::rod_state(
                    model.nodes[r.nodes[0]],
                    model.nodes[r.nodes[1]],
                    &r.section,
                    [ue[0], ue[1], ue[2]],
                    [ue[3], ue[4], ue[5]],
                );
                elements::gl_rod(&st, &mut f, &mut k);
            }
        }
        ElemRef::Spring(i) => {
            let s = &model.springs[i as usize];
            spring::stiffness(s.stiffness, s.other.is_none(), &mut k);
            for a in 0..nd {
                f[a] = (0..nd).map(|b| k[a * nd + b] * ue[b]).sum();
            }
        }
    }
    ElementPart {
        dofs: eds,
        f,
        k,
        min_det_j,
        min_det_f,
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}
