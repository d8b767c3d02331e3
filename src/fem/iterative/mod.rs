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
//! Right-hand sides are solved side by side, up to [`MAX_BLOCK`] at a time (each column its own
//! CG, sharing the passes over the matrix: [`pcg::solve_block`]); a pose's two load cases, and
//! condensation's dozens of columns, cost far less than one solve after another.
//!
//! Memory (per free unknown, from the structures built here): the full CSR takes 12 bytes a
//! stored entry (both triangles, 32-bit columns), the Cholesky path's upper triangle 16; PCG and
//! the cycle hold about fifteen vectors of n_free f64 per column of the block.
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
use csr::{FullCsr, MAX_BLOCK};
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
    /// First right-hand side of the block being solved (0-based).
    pub column: usize,
    /// Right-hand sides in the block being solved (side by side, from `column` on).
    pub width: usize,
    /// Number of right-hand sides of this solve.
    pub columns: usize,
    /// Iterations so far on this block.
    pub iterations: usize,
    /// ‖r‖/‖f_r‖ so far, the largest over the block's columns.
    pub relative_residual: f64,
    /// The tolerance it is heading for.
    pub tolerance: f64,
}

impl IterationProgress {
    /// Fraction of this solve done, by right-hand sides and, within a block, by the decades of
    /// residual reduction achieved out of those asked for (CG reduces them at a steady rate).
    pub fn fraction(&self) -> f64 {
        let decades = (-self.tolerance.log10()).max(1.0);
        let within = (-self.relative_residual.max(1e-300).log10() / decades).clamp(0.0, 1.0);
        let done = self.column as f64 + self.width as f64 * within;
        (done / self.columns.max(1) as f64).clamp(0.0, 1.0)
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

    /// Solves every column of `rhs` in place (each from a zero start), [`MAX_BLOCK`] columns
    /// side by side at a time.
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
        let mut first = 0;
        while first < columns {
            let width = (columns - first).min(MAX_BLOCK);
            let mut b = vec![0.0; n * width];
            for (i, row) in b.chunks_exact_mut(width).enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = rhs[(i, first + c)];
                }
            }
            let mut x = vec![0.0; n * width];
            let block = self.solve_block(
                &b,
                &mut x,
                width,
                &settings,
                &mut |iterations, rel| match monitor {
                    Some(m) => m(IterationProgress {
                        column: first,
                        width,
                        columns,
                        iterations,
                        relative_residual: rel,
                        tolerance: settings.relative_tolerance,
                    }),
                    None => Ok(()),
                },
            )?;
            outcomes.extend_from_slice(&block);
            if let Some(bad) = block.iter().find(|o| !o.converged) {
                let residual = bad.relative_residual;
                if let Ok(mut last) = self.last.lock() {
                    *last = outcomes;
                }
                return Err(FemError::Inaccurate {
                    residual,
                    limit: settings.relative_tolerance,
                });
            }
            for (i, row) in x.chunks_exact(width).enumerate() {
                for (c, v) in row.iter().enumerate() {
                    rhs[(i, first + c)] = *v;
                }
            }
            first += width;
        }
        if let Ok(mut last) = self.last.lock() {
            *last = outcomes;
        }
        Ok(())
    }

    /// A row-major block of `k` right-hand sides, each to a true relative residual
    /// ‖b − A x‖/‖b‖ ≤ tol where it can be had: PCG, then, for each column whose true residual
    /// is above tol and falling (the recurrence residual drifts from it by round-off growing
    /// with κ — the elbow's rods, cartilage and bone span five decades of stiffness), PCG again
    /// on the residual equation A δ = b − A x, x ← x + δ (iterative refinement, with b − A x
    /// formed in compensated arithmetic so that it is the solution's error and not noise). A column that
    /// is done takes a zero right-hand side in later rounds, so it costs nothing but its share
    /// of the block's products. `report(iterations, worst relative residual)`.
    fn solve_block(
        &self,
        b: &[f64],
        x: &mut [f64],
        k: usize,
        settings: &PcgSettings,
        report: &mut dyn FnMut(usize, f64) -> Result<(), String>,
    ) -> Result<Vec<PcgOutcome>, FemError> {
        let b_norm: Vec<f64> = pcg::dots(b, b, k).iter().map(|v| v.sqrt()).collect();
        x.fill(0.0);
        let mut outcomes: Vec<PcgOutcome> = b_norm
            .iter()
            .map(|&bn| PcgOutcome {
                iterations: 0,
                relative_residual: if bn > 0.0 { 1.0 } else { 0.0 },
                converged: true,
            })
            .collect();
        let mut done: Vec<bool> = b_norm.iter().map(|&bn| bn == 0.0).collect();
        let mut r = b.to_vec();
        let mut delta = vec![0.0; b.len()];
        let mut spent = 0;
        for _ in 0..=REFINEMENTS {
            if done.iter().all(|&d| d) {
                break;
            }
            // This round's right-hand sides: the residuals of the columns still going.
            let r_norm: Vec<f64> = pcg::dots(&r, &r, k).iter().map(|v| v.sqrt()).collect();
            for row in r.chunks_exact_mut(k) {
                for c in 0..k {
                    if done[c] {
                        row[c] = 0.0;
                    }
                }
            }
            let tolerances: Vec<f64> = (0..k)
                .map(|c| match done[c] || r_norm[c] == 0.0 {
                    true => 1.0,
                    false => settings.relative_tolerance * b_norm[c] / r_norm[c],
                })
                .collect();
            let scale: Vec<f64> = (0..k)
                .map(|c| match done[c] || b_norm[c] == 0.0 {
                    true => 0.0,
                    false => r_norm[c] / b_norm[c],
                })
                .collect();
            let inner = PcgSettings {
                max_iterations: settings.max_iterations.saturating_sub(spent),
                ..*settings
            };
            let round = pcg::solve_block(
                &self.a,
                self.pre.as_dyn(),
                &r,
                &mut delta,
                &tolerances,
                &inner,
                &mut |it, rel| {
                    let worst = (0..k).map(|c| rel[c] * scale[c]).fold(0.0, f64::max);
                    report(spent + it, worst)
                },
            )
            .map_err(FemError::Interrupted)?;
            spent += round.iter().map(|o| o.iterations).max().unwrap_or(0);
            for c in 0..k {
                if !done[c] {
                    outcomes[c].iterations += round[c].iterations;
                }
            }
            pcg::axpy(1.0, &delta, x);
            // The true residual, formed accurately: what the next round solves for, and what
            // says whether this one helped (see FullCsr::residual_block_accurate).
            self.a.residual_block_accurate(b, x, &mut r, k);
            let true_norm = pcg::dots(&r, &r, k);
            for c in 0..k {
                if done[c] {
                    continue;
                }
                let before = outcomes[c].relative_residual;
                let rel = true_norm[c].sqrt() / b_norm[c];
                outcomes[c].relative_residual = rel;
                if !round[c].converged {
                    outcomes[c].converged = false;
                    done[c] = true;
                    continue;
                }
                // Done, or at the attainable accuracy (a refinement that no longer halves the
                // residual): the caller's residual bound judges what is left.
                if rel <= settings.relative_tolerance || rel > 0.5 * before {
                    done[c] = true;
                }
            }
        }
        Ok(outcomes)
    }
}
