//! The linear static solve K·u = f: [`System`] owns the DOF map, the constraint reduction, the
//! sparsity pattern, the fill-reducing ordering and the symbolic Cholesky factorization (all
//! built once), and the numeric factor (rebuilt by [`System::update`] when geometry or
//! properties change but connectivity does not). [`System::solve`] takes any number of load
//! cases as one multi-column right-hand side and reports ‖K_r u_r − f_r‖/‖f_r‖ for each.
//!
//! Depends on: [`crate::fem::assembly`], [`crate::fem::constraint`], [`crate::fem::ordering`],
//! [`crate::fem::iterative`] (the PCG backend),
//! [`crate::fem::dofs`], [`crate::fem::mesh`], [`crate::fem::error`] and faer 0.24's supernodal
//! sparse Cholesky. It calls `factorize_symbolic_cholesky`, then `factorize_numeric_llt` into a
//! reused buffer.
//!
//! With [`SolverMethod::Iterative`] the same system is solved by preconditioned conjugate
//! gradients instead ([`crate::fem::iterative`]): no fine ordering, symbolic analysis or factor
//! is made; `update` refills the values and refreshes the preconditioner, and every solve
//! (`solve`, `solve_reduced_in_place`) runs PCG per right-hand side. A monitor handed to
//! [`System::solve_monitored`] hears its progress and may cancel it.
//!
//! Singularity: before factorizing, every body must be held ([`crate::fem::constraint::restraint`])
//! and every unknown must have stiffness (a zero diagonal is reported at once); after, every
//! pivot must satisfy L_kk² ≥ tol·K_kk, which catches mechanisms inside a held body. Each failure
//! is a typed [`FemError`] naming the DOFs, never a NaN result.

use crate::fem::assembly::{self, ElemRef, Pattern};
use crate::fem::constraint::{restraint, Reduction, Role};
use crate::fem::dofs::DofMap;
use crate::fem::error::{FemError, FreeDof};
use crate::fem::iterative::{IterationMonitor, Iterative, IterativeOptions};
use crate::fem::mesh::{Dof, LoadCase, Model, Point};
use crate::fem::ordering;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, supernodal::SupernodalLltRef, CholeskySymbolicParams, LltRef,
    SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, Par, Side};
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

/// Fill-reducing ordering.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum OrderingChoice {
    /// faer's approximate minimum degree.
    Amd,
    /// METIS nested dissection on the node graph (default: best on 3D meshes).
    NestedDissection,
    /// No reordering (tests only).
    Identity,
}

/// How the reduced system is solved.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum SolverMethod {
    /// Sparse Cholesky (the reference; memory grows faster than the mesh).
    Direct,
    /// PCG with a p-multigrid preconditioner ([`crate::fem::iterative`]).
    Iterative(IterativeOptions),
}

/// Solver settings.
#[derive(Clone, Copy, Debug)]
pub struct SolverOptions {
    /// Direct (default) or iterative solve.
    pub method: SolverMethod,
    /// Ordering.
    pub ordering: OrderingChoice,
    /// Parallel assembly and factorization (rayon).
    pub parallel: bool,
    /// A pivot with L_kk² < tol·K_kk marks the DOF as free (mechanism).
    pub pivot_tolerance: f64,
    /// A solve whose relative residual exceeds this is an error.
    pub residual_limit: f64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            method: SolverMethod::Direct,
            ordering: OrderingChoice::NestedDissection,
            parallel: true,
            pivot_tolerance: 1e-10,
            residual_limit: 1e-6,
        }
    }
}

/// Wall-clock seconds spent in each phase (the last time it ran).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Timings {
    /// DOF map, constraints, restraint check, pattern.
    pub setup_s: f64,
    /// Filling K_r's values.
    pub assembly_s: f64,
    /// Computing the fill-reducing ordering (METIS; AMD runs inside `symbolic_s`).
    pub ordering_s: f64,
    /// Symbolic factorization.
    pub symbolic_s: f64,
    /// Numeric factorization.
    pub numeric_s: f64,
    /// Last `solve` (all right-hand sides).
    pub solve_s: f64,
}

/// Size figures of a system.
#[derive(Clone, Debug, Serialize)]
pub struct SystemStats {
    /// Full DOFs (before constraints).
    pub n_full: usize,
    /// Free unknowns.
    pub n_free: usize,
    /// Fixed DOFs.
    pub n_fixed: usize,
    /// Stored entries of K_r's upper triangle.
    pub nnz_k: usize,
    /// Stored entries of the Cholesky factor L (iterative: of the coarse operator's factor).
    pub nnz_l: usize,
    /// Iterations of each right-hand side of the last solve (empty for the direct method).
    pub iterations: Vec<usize>,
    /// Smallest det J over the solid quadrature points at the last assembly.
    pub min_det_j: f64,
    /// Timings.
    pub timings: Timings,
}

/// The solution of one load case.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Load case name.
    pub load_case: String,
    /// Full DOF vector (translations `3n + c` first; see [`crate::fem::dofs`]).
    pub u: Vec<f64>,
    /// ‖K_r u_r − f_r‖ / ‖f_r‖ (absolute when f_r = 0).
    pub relative_residual: f64,
}

impl Solution {
    /// Displacement of node `n`, mm.
    pub fn displacement(&self, n: usize) -> Point {
        [self.u[3 * n], self.u[3 * n + 1], self.u[3 * n + 2]]
    }
}

/// A model's assembled, factorized system.
pub struct System {
    opts: SolverOptions,
    dofs: DofMap,
    red: Reduction,
    elems: Vec<ElemRef>,
    pat: Arc<Pattern>,
    values: Vec<f64>,
    /// The fine symbolic analysis (direct method only).
    symbolic: Option<Arc<SymbolicCholesky<usize>>>,
    l_values: Vec<f64>,
    /// The PCG backend (iterative method only; built at the first factorization).
    iterative: Option<Box<Iterative>>,
    factorized: bool,
    min_det_j: f64,
    timings: Timings,
}

impl System {
    /// Build everything for `model`: numbering, constraints, restraint check, pattern, ordering,
    /// symbolic and numeric factorization.
    pub fn new(model: &Model, opts: SolverOptions) -> Result<System, FemError> {
        let t0 = Instant::now();
        model.validate()?;
        let dofs = DofMap::new(model);
        let red = Reduction::new(model, &dofs)?;
        restraint::check(model, &dofs)?;
        let elems = assembly::elements(model);
        let pat = assembly::build_pattern(model, &dofs, &red, &elems);
        let setup_s = t0.elapsed().as_secs_f64();
        if pat.n == 0 {
            return Err(FemError::InvalidModel("the model has no free DOF".into()));
        }
        let t1 = Instant::now();
        let direct = opts.method == SolverMethod::Direct;
        let perm = match opts.ordering {
            _ if !direct => None,
            OrderingChoice::NestedDissection => {
                let (g, ng) = assembly::free_groups(&dofs, &red);
                Some(ordering::nested_dissection(&pat, &g, ng)?)
            }
            OrderingChoice::Identity => Some((0..pat.n).collect()),
            OrderingChoice::Amd => None,
        };
        let ordering_s = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let symbolic = match direct {
            true => Some(Arc::new(symbolic_factor(&pat, perm.as_deref())?)),
            false => None,
        };
        let symbolic_s = t2.elapsed().as_secs_f64();
        let mut sys = System {
            opts,
            dofs,
            red,
            elems,
            values: vec![0.0; pat.nnz()],
            pat: Arc::new(pat),
            l_values: Vec::new(),
            symbolic,
            iterative: None,
            factorized: false,
            min_det_j: f64::INFINITY,
            timings: Timings {
                setup_s,
                ordering_s,
                symbolic_s,
                ..Timings::default()
            },
        };
        sys.assemble_and_factorize(model)?;
        Ok(sys)
    }

    /// A system for `model` that shares this one's pattern and symbolic factorization (the
    /// connectivity must be the same; geometry and properties may differ). Cheap: no ordering,
    /// no symbolic analysis. Use one per thread to solve several poses in parallel.
    pub fn with_same_structure(&self, model: &Model) -> Result<System, FemError> {
        let mut s = System {
            opts: self.opts,
            dofs: self.dofs.clone(),
            red: self.red.clone(),
            elems: self.elems.clone(),
            pat: Arc::clone(&self.pat),
            values: vec![0.0; self.pat.nnz()],
            symbolic: self.symbolic.clone(),
            l_values: Vec::new(),
            iterative: None,
            factorized: false,
            min_det_j: f64::INFINITY,
            timings: self.timings,
        };
        s.update(model)?;
        Ok(s)
    }

    /// Re-assemble and refactorize for new geometry or properties, reusing the pattern and the
    /// symbolic factorization. Fails with [`FemError::StructureChanged`] if the connectivity
    /// (elements, constraints, spider ranks) differs.
    pub fn update(&mut self, model: &Model) -> Result<(), FemError> {
        model.validate()?;
        let dofs = DofMap::new(model);
        if dofs.n_full() != self.dofs.n_full() {
            return Err(FemError::StructureChanged(format!(
                "{} full DOFs, the system has {}",
                dofs.n_full(),
                self.dofs.n_full()
            )));
        }
        let red = Reduction::new(model, &dofs)?;
        // Cheap next to a factorization, and a disabled rod can set a body free.
        restraint::check(model, &dofs)?;
        if !red.same_structure(&self.red) || assembly::elements(model) != self.elems {
            return Err(FemError::StructureChanged(
                "elements or constraints differ".into(),
            ));
        }
        self.dofs = dofs;
        self.red = red;
        self.assemble_and_factorize(model)
    }

    fn assemble_and_factorize(&mut self, model: &Model) -> Result<(), FemError> {
        self.factorized = false;
        let t = Instant::now();
        let info = assembly::fill(
            model,
            &self.dofs,
            &self.red,
            &self.elems,
            &self.pat,
            &mut self.values,
            self.opts.parallel,
        );
        self.min_det_j = info.min_det_j;
        self.timings.assembly_s = t.elapsed().as_secs_f64();
        if info.min_det_j <= 0.0 {
            return Err(FemError::InvalidModel(format!(
                "an element is inverted or degenerate (det J = {:.3e})",
                info.min_det_j
            )));
        }
        self.refactorize_values(model)
    }

    /// The numeric factorization of the current values on the symbolic analysis: a zero or
    /// negative diagonal is a singularity naming its DOFs, before any pivot is tried.
    fn refactorize_values(&mut self, model: &Model) -> Result<(), FemError> {
        let diag = self.diagonal();
        let zero: Vec<usize> = (0..diag.len())
            .filter(|&r| diag[r].is_nan() || diag[r] <= 0.0)
            .collect();
        if !zero.is_empty() {
            return Err(FemError::Singular {
                dofs: self.free_dofs(model, &zero),
            });
        }
        let t = Instant::now();
        match self.opts.method {
            SolverMethod::Direct => self.numeric(model, &diag)?,
            SolverMethod::Iterative(it) => self.prepare_iterative(model, it)?,
        }
        self.timings.numeric_s = t.elapsed().as_secs_f64();
        self.factorized = true;
        Ok(())
    }

    /// Builds or refreshes the PCG backend for the current values (its coarse factor is the
    /// one factorization the iterative method makes).
    fn prepare_iterative(&mut self, model: &Model, opts: IterativeOptions) -> Result<(), FemError> {
        let bad = match self.iterative.as_mut() {
            Some(it) => it.refresh(&self.pat, &self.values)?.err(),
            None => {
                match Iterative::new(model, &self.dofs, &self.red, &self.pat, &self.values, opts)? {
                    Ok(it) => {
                        self.iterative = Some(Box::new(it));
                        None
                    }
                    Err(bad) => Some(bad),
                }
            }
        };
        match bad {
            Some(bad) => Err(FemError::Singular {
                dofs: self.free_dofs(model, &bad),
            }),
            None => Ok(()),
        }
    }

    /// The PCG backend, when the method is iterative.
    pub fn iterative(&self) -> Option<&Iterative> {
        self.iterative.as_deref()
    }

    /// Replaces K_r's values by `values` (same pattern — a tangent stiffness, say) and
    /// refactorizes numerically, reusing the symbolic analysis; the same zero-diagonal and pivot
    /// checks as [`System::update`]. `model` names the DOFs of a singularity.
    pub fn factorize_with(&mut self, model: &Model, values: &[f64]) -> Result<(), FemError> {
        if values.len() != self.values.len() {
            return Err(FemError::StructureChanged(format!(
                "{} matrix values, the pattern has {}",
                values.len(),
                self.values.len()
            )));
        }
        self.factorized = false;
        self.values.copy_from_slice(values);
        self.refactorize_values(model)
    }

    fn par(&self) -> Par {
        if self.opts.parallel {
            Par::rayon(0)
        } else {
            Par::Seq
        }
    }

    fn matrix(&self) -> SparseColMatRef<'_, usize, f64> {
        let n = self.pat.n;
        let symb =
            SymbolicSparseColMatRef::new_checked(n, n, &self.pat.col_ptr, None, &self.pat.row_idx);
        SparseColMatRef::new(symb, &self.values)
    }

    fn numeric(&mut self, model: &Model, diag: &[f64]) -> Result<(), FemError> {
        let sym = Arc::clone(
            self.symbolic
                .as_ref()
                .ok_or_else(|| FemError::Factorization("no symbolic analysis".into()))?,
        );
        let par = self.par();
        let mut l = std::mem::take(&mut self.l_values);
        l.resize(sym.len_val(), 0.0);
        let req = sym.factorize_numeric_llt_scratch::<f64>(par, Default::default());
        let mut mem = MemBuffer::try_new(req)
            .map_err(|_| FemError::Factorization("out of memory for the factorization".into()))?;
        let perm_fwd: Vec<usize> = match sym.perm() {
            Some(p) => p.arrays().0.to_vec(),
            None => (0..self.pat.n).collect(),
        };
        let res = sym.factorize_numeric_llt::<f64>(
            &mut l,
            self.matrix(),
            Side::Upper,
            LltRegularization::default(),
            par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if let Err(LltError::NonPositivePivot { index }) = res {
            let r = perm_fwd.get(index).copied().unwrap_or(0);
            return Err(FemError::Singular {
                dofs: self.free_dofs(model, &[r]),
            });
        }
        // Pivot check: L_kk² is the Schur-complement pivot; compared with K_kk it measures how
        // much stiffness the DOF keeps once everything before it is eliminated.
        let mut bad = Vec::new();
        if let SymbolicCholeskyRaw::Supernodal(s) = sym.raw() {
            let lr = SupernodalLltRef::<usize, f64>::new(s, &l);
            for sn in 0..s.n_supernodes() {
                let node = lr.supernode(sn);
                let v = node.val();
                for c in 0..v.ncols() {
                    let k = node.start() + c;
                    let piv = v[(c, c)] * v[(c, c)];
                    let orig = perm_fwd[k];
                    if piv.is_nan() || piv < self.opts.pivot_tolerance * diag[orig] {
                        bad.push(orig);
                    }
                }
            }
        }
        self.l_values = l;
        if !bad.is_empty() {
            bad.sort_unstable();
            return Err(FemError::Singular {
                dofs: self.free_dofs(model, &bad),
            });
        }
        Ok(())
    }

    /// Diagonal of K_r.
    fn diagonal(&self) -> Vec<f64> {
        (0..self.pat.n)
            .map(|j| {
                let e = self.pat.col_ptr[j + 1] - 1;
                if self.pat.row_idx[e] == j {
                    self.values[e]
                } else {
                    0.0
                }
            })
            .collect()
    }

    fn free_dofs(&self, model: &Model, reduced: &[usize]) -> Vec<FreeDof> {
        reduced
            .iter()
            .enumerate()
            .map(|(i, &r)| {
                let full = self.red.free_to_full[r];
                let (node, c) = self.dofs.describe(full);
                let owners = if i < 12 {
                    node.map(|n| model.owners_of(n)).unwrap_or_else(|| {
                        model
                            .rbe2s
                            .get(c)
                            .map(|s| vec![format!("rbe2 {}", s.name)])
                            .unwrap_or_default()
                    })
                } else {
                    Vec::new()
                };
                FreeDof {
                    node,
                    rbe2: if node.is_none() { Some(c) } else { None },
                    component: if node.is_some() {
                        Dof::ALL[c].label().to_string()
                    } else {
                        "spider rotation".to_string()
                    },
                    owners,
                }
            })
            .collect()
    }

    /// Full-space load vector of a load case (nodal forces and moments, gravity), without the
    /// prescribed-value lifting.
    pub fn load_vector(&self, model: &Model, load: &LoadCase) -> Result<Vec<f64>, FemError> {
        load_vector_full(model, &self.dofs, load)
    }

    /// Solve K_r X = B in place for reduced right-hand sides (columns of `rhs`, length
    /// `stats().n_free`), without lifting, expansion or residual check (for condensation and
    /// other block algorithms).
    pub fn solve_reduced_in_place(&self, rhs: faer::MatMut<'_, f64>) -> Result<(), FemError> {
        self.solve_reduced_monitored(rhs, None)
    }

    /// [`System::solve_reduced_in_place`] with a monitor for the iterative method (the direct
    /// one never calls it): it hears every block of iterations, and an error from it stops the
    /// solve there with [`FemError::Interrupted`].
    pub fn solve_reduced_monitored(
        &self,
        rhs: faer::MatMut<'_, f64>,
        monitor: Option<IterationMonitor<'_>>,
    ) -> Result<(), FemError> {
        if !self.factorized {
            return Err(FemError::NotFactorized);
        }
        let symbolic = match (&self.symbolic, &self.iterative) {
            (Some(s), _) => s,
            (None, Some(it)) => return it.solve_in_place(rhs, monitor),
            (None, None) => return Err(FemError::NotFactorized),
        };
        let par = self.par();
        let req = symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), par);
        let mut mem = MemBuffer::try_new(req)
            .map_err(|_| FemError::Factorization("out of memory for the solve".into()))?;
        LltRef::<usize, f64>::new(symbolic, &self.l_values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            par,
            MemStack::new(&mut mem),
        );
        Ok(())
    }

    /// Solve every load case; one multi-column right-hand side through the cached factor.
    pub fn solve(&mut self, model: &Model, loads: &[LoadCase]) -> Result<Vec<Solution>, FemError> {
        self.solve_monitored(model, loads, None)
    }

    /// [`System::solve`] with a monitor for the iterative method (see
    /// [`System::solve_reduced_monitored`]).
    pub fn solve_monitored(
        &mut self,
        model: &Model,
        loads: &[LoadCase],
        monitor: Option<IterationMonitor<'_>>,
    ) -> Result<Vec<Solution>, FemError> {
        if !self.factorized {
            return Err(FemError::NotFactorized);
        }
        let t = Instant::now();
        let n = self.pat.n;
        let nfix = self.red.n_fixed();
        let mut rhs = Mat::<f64>::zeros(n, loads.len());
        let mut ups = Vec::with_capacity(loads.len());
        for (c, lc) in loads.iter().enumerate() {
            let mut f = load_vector_full(model, &self.dofs, lc)?;
            let mut up = vec![0.0; nfix];
            for &(node, d, v) in &lc.prescribed {
                let full = match d.index() {
                    k @ 0..=2 => Some(self.dofs.translation(node, k)),
                    k => self.dofs.rotation(node, k - 3),
                };
                match full.map(|x| self.red.roles[x]) {
                    Some(Role::Fixed(p)) => up[p] = v,
                    _ => {
                        return Err(FemError::InvalidModel(format!(
                            "load case {}: prescribed {} at node {node} is not a supported DOF",
                            lc.name,
                            d.label()
                        )))
                    }
                }
            }
            if up.iter().any(|&v| v != 0.0) {
                let lift = self.red.expand(&vec![0.0; n], &up);
                let kl = assembly::apply_full(model, &self.dofs, &self.elems, &lift);
                for (fi, ki) in f.iter_mut().zip(&kl) {
                    *fi -= ki;
                }
            }
            let fr = self.red.restrict(&f);
            for (i, v) in fr.into_iter().enumerate() {
                rhs[(i, c)] = v;
            }
            ups.push(up);
        }
        let b = rhs.clone();
        self.solve_reduced_monitored(rhs.as_mut(), monitor)?;
        let mut out = Vec::with_capacity(loads.len());
        let mut ku = vec![0.0; n];
        for (c, lc) in loads.iter().enumerate() {
            let ur: Vec<f64> = (0..n).map(|i| rhs[(i, c)]).collect();
            if ur.iter().any(|v| !v.is_finite()) {
                return Err(FemError::Singular { dofs: Vec::new() });
            }
            let bc: Vec<f64> = (0..n).map(|i| b[(i, c)]).collect();
            // The iterative method's residual is formed as its refinement forms it, in
            // compensated arithmetic; the direct one's plainly, as before.
            let residual: Vec<f64> = match &self.iterative {
                Some(it) => {
                    it.matrix().residual_block_accurate(&bc, &ur, &mut ku, 1);
                    ku.clone()
                }
                None => {
                    assembly::sym_matvec(&self.pat, &self.values, &ur, &mut ku);
                    (0..n).map(|i| bc[i] - ku[i]).collect()
                }
            };
            let num: f64 = residual.iter().map(|v| v * v).sum();
            let den: f64 = bc.iter().map(|v| v * v).sum();
            let res = if den > 0.0 {
                (num / den).sqrt()
            } else {
                num.sqrt()
            };
            if res.is_nan() || res > self.opts.residual_limit {
                return Err(FemError::Inaccurate {
                    residual: res,
                    limit: self.opts.residual_limit,
                });
            }
            out.push(Solution {
                load_case: lc.name.clone(),
                u: self.red.expand(&ur, &ups[c]),
                relative_residual: res,
            });
        }
        self.timings.solve_s = t.elapsed().as_secs_f64();
        Ok(out)
    }

    /// Whether this system and `other` share one symbolic factorization (the same allocation):
    /// true for systems made by [`System::with_same_structure`] and after [`System::update`].
    pub fn shares_symbolic_with(&self, other: &System) -> bool {
        match (&self.symbolic, &other.symbolic) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }

    /// The DOF numbering.
    pub fn dofs(&self) -> &DofMap {
        &self.dofs
    }
    /// The constraint reduction.
    pub fn reduction(&self) -> &Reduction {
        &self.red
    }
    /// The element list (assembly order).
    pub fn elements(&self) -> &[ElemRef] {
        &self.elems
    }
    /// The reduced matrix' pattern and values (upper triangle, CSC).
    pub fn matrix_parts(&self) -> (&Pattern, &[f64]) {
        (&self.pat, &self.values)
    }
    /// Rotation of node `n` in a solution, if the node has rotational DOFs.
    pub fn rotation(&self, sol: &Solution, n: usize) -> Option<Point> {
        let b = self.dofs.rotation(n, 0)?;
        Some([sol.u[b], sol.u[b + 1], sol.u[b + 2]])
    }
    /// Sizes and timings.
    pub fn stats(&self) -> SystemStats {
        SystemStats {
            n_full: self.dofs.n_full(),
            n_free: self.red.n_free,
            n_fixed: self.red.n_fixed(),
            nnz_k: self.pat.nnz(),
            nnz_l: match (&self.symbolic, &self.iterative) {
                (Some(s), _) => s.len_val(),
                (None, Some(it)) => it.coarse_size().map_or(0, |c| c.1),
                (None, None) => 0,
            },
            iterations: self
                .iterative
                .as_ref()
                .map(|it| it.last_outcomes().iter().map(|o| o.iterations).collect())
                .unwrap_or_default(),
            min_det_j: self.min_det_j,
            timings: self.timings,
        }
    }
}

/// Symbolic supernodal Cholesky of the pattern with the given permutation (new → old) or AMD.
pub fn symbolic_factor(
    pat: &Pattern,
    perm: Option<&[usize]>,
) -> Result<SymbolicCholesky<usize>, FemError> {
    let n = pat.n;
    let symb = SymbolicSparseColMatRef::new_checked(n, n, &pat.col_ptr, None, &pat.row_idx);
    let params = CholeskySymbolicParams {
        // Supernodal always: its blocks are what the pivot check reads, and on 3D meshes it is
        // the faster variant anyway.
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    let inv;
    let ord = match perm {
        Some(p) => {
            inv = ordering::inverse(p);
            SymmetricOrdering::Custom(PermRef::new_checked(p, &inv, n))
        }
        None => SymmetricOrdering::Amd,
    };
    factorize_symbolic_cholesky(symb, Side::Upper, ord, params)
        .map_err(|e| FemError::Factorization(format!("symbolic: {e:?}")))
}

/// Full-space load vector: nodal forces on translations, moments on rotations, gravity.
pub fn load_vector_full(
    model: &Model,
    dofs: &DofMap,
    load: &LoadCase,
) -> Result<Vec<f64>, FemError> {
    let mut f = match load.gravity {
        Some(g) => assembly::gravity_full(model, dofs, g),
        None => vec![0.0; dofs.n_full()],
    };
    for nl in &load.nodal {
        if nl.node >= model.nodes.len() || !dofs.is_used(nl.node) {
            return Err(FemError::InvalidModel(format!(
                "load case {}: node {} carries a load but no element or constraint",
                load.name, nl.node
            )));
        }
        for c in 0..3 {
            f[dofs.translation(nl.node, c)] += nl.force[c];
        }
        if nl.moment.iter().any(|&m| m != 0.0) {
            for c in 0..3 {
                let d = dofs
                    .rotation(nl.node, c)
                    .ok_or(FemError::NoRotationalDof { node: nl.node })?;
                f[d] += nl.moment[c];
            }
        }
    }
    Ok(f)
}
