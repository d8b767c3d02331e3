//! The iterative solve of the reduced system K_r u_r = f_r: preconditioned conjugate gradients
//! ([`pcg`]) with a two-level p-multigrid preconditioner ([`pmg`]: Chebyshev smoothing on the
//! tet10 system, a coarse correction on the tet4 system of the corner nodes factored once with
//! faer's Cholesky in METIS order), or the point-Jacobi or smoother-only preconditioners it is
//! measured against. It works on the reduced system the direct path factors — RBE2 dependents
//! and supports eliminated exactly by the constraint reduction — and holds, besides it, only
//! the matrix in full CSR ([`csr`]) and the coarse factor, not the fine factor whose fill grows
//! faster than the mesh. [`crate::fem::System`] owns one when its options ask for
//! [`crate::fem::SolverMethod::Iterative`]; every caller of the system (the tension-only loop,
//! condensation's block solves, recovery) then solves iteratively without knowing it.
//!
//! Memory (per free unknown, from the structures built here): the full CSR takes 12 bytes a
//! stored entry (both triangles, 32-bit columns), the Cholesky path's upper triangle 16; PCG and
//! the cycle hold about a dozen vectors of n_free f64.
//!
//! Depends on: [`crate::fem::assembly`], [`crate::fem::constraint`], [`crate::fem::dofs`],
//! [`crate::fem::mesh`], [`crate::fem::error`], and through the submodules on
//! [`crate::fem::reference`], [`crate::fem::ordering`], faer, nalgebra and rayon.

pub mod csr;
pub mod pcg;
pub mod pmg;

use crate::fem::assembly::Pattern;
use crate::fem::constraint::Reduction;
use crate::fem::dofs::DofMap;
use crate::fem::error::FemError;
use crate::fem::mesh::Model;
use csr::FullCsr;
use pcg::{PcgOutcome, PcgSettings, Preconditioner};
use pmg::{inverse_diagonal, Chebyshev, Jacobi, TwoLevel};
use serde::Serialize;
use std::sync::Mutex;

/// Restarts on the true residual after the first PCG run (see `Iterative::solve_one`).
const REFINEMENTS: usize = 4;

/// Which preconditioner PCG uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Preconditioning {
    /// Two-level p-multigrid: Chebyshev smoothing and the tet4 coarse correction (the default).
    TwoLevel,
    /// The Chebyshev smoother alone (no coarse correction): what the coarse level buys.
    SmootherOnly,
    /// Point Jacobi: the baseline.
    Jacobi,
}

/// Settings of the iterative solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct IterativeOptions {
    /// Preconditioner.
    pub preconditioner: Preconditioning,
    /// Stop when ‖r‖ ≤ tol·‖f_r‖ (per right-hand side).
    pub relative_tolerance: f64,
    /// An unconverged solve after this many iterations is an error.
    pub max_iterations: usize,
    /// Degree of the Chebyshev smoother (products with K_r per smoothing).
    pub smoother_degree: usize,
    /// The smoother targets [λ_max/ratio, λ_max] of D⁻¹K_r.
    pub smoother_ratio: f64,
    /// Iterations between two reports to the monitor (and chances to cancel).
    pub report_every: usize,
}

impl Default for IterativeOptions {
    fn default() -> Self {
        IterativeOptions {
            preconditioner: Preconditioning::TwoLevel,
            // Tight enough that muscle forces match the direct solve to 1e-6 (tests/model).
            relative_tolerance: 1e-10,
            max_iterations: 50_000,
            smoother_degree: 3,
            smoother_ratio: 15.0,
            report_every: 10,
        }
    }
}

/// Where an iterative solve is, as the monitor hears it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationProgress {
    /// Right-hand side being solved (0-based) and how many there are.
    pub column: usize,
    /// Number of right-hand sides of this solve.
    pub columns: usize,
    /// Iterations so far on this right-hand side.
    pub iterations: usize,
    /// ‖r‖/‖f_r‖ so far.
    pub relative_residual: f64,
    /// The tolerance it is heading for.
    pub tolerance: f64,
}

impl IterationProgress {
    /// Fraction of this solve done, by right-hand sides and, within one, by the decades of
    /// residual reduction achieved out of those asked for (CG reduces them at a steady rate).
    pub fn fraction(&self) -> f64 {
        let decades = (-self.tolerance.log10()).max(1.0);
        let within = (-self.relative_residual.max(1e-300).log10() / decades).clamp(0.0, 1.0);
        ((self.column as f64 + within) / self.columns.max(1) as f64).clamp(0.0, 1.0)
    }
}

/// Called every [`IterativeOptions::report_every`] iterations; an error cancels the solve
/// ([`FemError::Interrupted`]) with that reason.
pub type IterationMonitor<'a> = &'a (dyn Fn(IterationProgress) -> Result<(), String> + Sync);

/// The iterative backend of a [`crate::fem::System`].
pub struct Iterative {
    opts: IterativeOptions,
    a: FullCsr,
    pre: Pre,
    last: Mutex<Vec<PcgOutcome>>,
}

/// The preconditioner in use.
enum Pre {
    Jacobi(Jacobi),
    SmootherOnly(Chebyshev),
    TwoLevel(Box<TwoLevel>),
}

impl Pre {
    fn as_dyn(&self) -> &dyn Preconditioner {
        match self {
            Pre::Jacobi(p) => p,
            Pre::SmootherOnly(p) => p,
            Pre::TwoLevel(p) => &**p,
        }
    }
}

impl Iterative {
    /// Builds the full CSR and the preconditioner for the reduced matrix (`pat`, `values`).
    /// Unknowns with a zero or negative diagonal are returned as an error list (reduced indices).
    pub fn new(
        model: &Model,
        dofs: &DofMap,
        red: &Reduction,
        pat: &Pattern,
        values: &[f64],
        opts: IterativeOptions,
    ) -> Result<Result<Iterative, Vec<usize>>, FemError> {
        let a = FullCsr::from_upper(pat, values);
        let inv_diag = match inverse_diagonal(&a) {
            Ok(d) => d,
            Err(bad) => return Ok(Err(bad)),
        };
        let (degree, ratio) = (opts.smoother_degree, opts.smoother_ratio);
        let pre = match opts.preconditioner {
            Preconditioning::Jacobi => Pre::Jacobi(Jacobi::new(inv_diag)),
            Preconditioning::SmootherOnly => {
                Pre::SmootherOnly(Chebyshev::new(&a, inv_diag, degree, ratio))
            }
            Preconditioning::TwoLevel => Pre::TwoLevel(Box::new(TwoLevel::new(
                model, dofs, red, &a, inv_diag, degree, ratio,
            )?)),
        };
        Ok(Ok(Iterative {
            opts,
            a,
            pre,
            last: Mutex::new(Vec::new()),
        }))
    }

    /// New values on the same pattern (a re-assembly): the smoother's bounds are re-estimated
    /// and the coarse operator refactored numerically on its symbolic analysis. Unknowns with a
    /// zero or negative diagonal are returned as an error list.
    pub fn refresh(
        &mut self,
        pat: &Pattern,
        values: &[f64],
    ) -> Result<Result<(), Vec<usize>>, FemError> {
        self.a.refill_from_upper(pat, values);
        let inv_diag = match inverse_diagonal(&self.a) {
            Ok(d) => d,
            Err(bad) => return Ok(Err(bad)),
        };
        let (degree, ratio) = (self.opts.smoother_degree, self.opts.smoother_ratio);
        match &mut self.pre {
            Pre::Jacobi(p) => *p = Jacobi::new(inv_diag),
            Pre::SmootherOnly(p) => *p = Chebyshev::new(&self.a, inv_diag, degree, ratio),
            Pre::TwoLevel(p) => p.refresh(&self.a, inv_diag, degree, ratio)?,
        }
        Ok(Ok(()))
    }

    /// Coarse unknowns and stored entries of the coarse factor (two-level only).
    pub fn coarse_size(&self) -> Option<(usize, usize)> {
        match &self.pre {
            Pre::TwoLevel(p) => Some(p.coarse_size()),
            _ => None,
        }
    }

    /// The matrix the solves use.
    pub fn matrix(&self) -> &FullCsr {
        &self.a
    }

    /// Iterations and final residual of each right-hand side of the last solve.
    pub fn last_outcomes(&self) -> Vec<PcgOutcome> {
        self.last.lock().map(|v| v.clone()).unwrap_or_default()
    }

    /// Solves every column of `rhs` in place (each from a zero start).
    pub fn solve_in_place(
        &self,
        mut rhs: faer::MatMut<'_, f64>,
        monitor: Option<IterationMonitor<'_>>,
    ) -> Result<(), FemError> {
        let n = self.a.n;
        let columns = rhs.ncols();
        let settings = PcgSettings {
            relative_tolerance: self.opts.relative_tolerance,
            max_iterations: self.opts.max_iterations,
            block: self.opts.report_every,
        };
        let mut outcomes = Vec::with_capacity(columns);
        let mut x = vec![0.0; n];
        for column in 0..columns {
            let b: Vec<f64> = (0..n).map(|i| rhs[(i, column)]).collect();
            let outcome =
                self.solve_one(
                    &b,
                    &mut x,
                    &settings,
                    &mut |iterations, rel| match monitor {
                        Some(m) => m(IterationProgress {
                            column,
                            columns,
                            iterations,
                            relative_residual: rel,
                            tolerance: settings.relative_tolerance,
                        }),
                        None => Ok(()),
                    },
                )?;
            outcomes.push(outcome);
            if !outcome.converged {
                if let Ok(mut last) = self.last.lock() {
                    *last = outcomes;
                }
                return Err(FemError::Inaccurate {
                    residual: outcome.relative_residual,
                    limit: settings.relative_tolerance,
                });
            }
            for (i, xi) in x.iter().enumerate() {
                rhs[(i, column)] = *xi;
            }
        }
        if let Ok(mut last) = self.last.lock() {
            *last = outcomes;
        }
        Ok(())
    }

    /// One right-hand side to a true relative residual ‖b − A x‖/‖b‖ ≤ tol where it can be
    /// had: PCG, then, while the true residual is above tol and falling (the recurrence residual drifts from it by round-off
    /// growing with κ — the elbow's rods, cartilage and bone span five decades of stiffness),
    /// PCG again on the residual equation A δ = b − A x, x ← x + δ (iterative refinement).
    fn solve_one(
        &self,
        b: &[f64],
        x: &mut [f64],
        settings: &PcgSettings,
        report: &mut dyn FnMut(usize, f64) -> Result<(), String>,
    ) -> Result<PcgOutcome, FemError> {
        let n = b.len();
        let b_norm = pcg::dot(b, b).sqrt();
        x.fill(0.0);
        if b_norm == 0.0 {
            return Ok(PcgOutcome {
                iterations: 0,
                relative_residual: 0.0,
                converged: true,
            });
        }
        let mut r = b.to_vec();
        let mut delta = vec![0.0; n];
        let mut ax = vec![0.0; n];
        let mut total = 0;
        let mut rel = 1.0;
        for _ in 0..=REFINEMENTS {
            let r_norm = pcg::dot(&r, &r).sqrt();
            let inner = PcgSettings {
                relative_tolerance: settings.relative_tolerance * b_norm / r_norm,
                max_iterations: settings.max_iterations.saturating_sub(total),
                ..*settings
            };
            let scale = r_norm / b_norm;
            let outcome = pcg::solve(
                &self.a,
                self.pre.as_dyn(),
                &r,
                &mut delta,
                &inner,
                &mut |k, q| report(total + k, q * scale),
            )
            .map_err(FemError::Interrupted)?;
            total += outcome.iterations;
            pcg::axpy(1.0, &delta, x);
            self.a.apply(x, &mut ax);
            for i in 0..n {
                r[i] = b[i] - ax[i];
            }
            let before = rel;
            rel = pcg::dot(&r, &r).sqrt() / b_norm;
            if !outcome.converged {
                return Ok(PcgOutcome {
                    iterations: total,
                    relative_residual: rel,
                    converged: false,
                });
            }
            // Done, or at the attainable accuracy (a refinement that no longer halves the
            // residual): the caller's residual bound judges what is left.
            if rel <= settings.relative_tolerance || rel > 0.5 * before {
                break;
            }
        }
        Ok(PcgOutcome {
            iterations: total,
            relative_residual: rel,
            converged: true,
        })
    }
}
