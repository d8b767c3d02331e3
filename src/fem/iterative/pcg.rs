//! Preconditioned conjugate gradients (Hestenes–Stiefel, as in Saad, *Iterative Methods for
//! Sparse Linear Systems*, 2nd ed., Algorithm 9.1) for one right-hand side, from a zero start,
//! stopping on the recurrence residual ‖r_k‖ ≤ tol·‖b‖. A monitor is called after every block of
//! iterations with the count and the relative residual so far; an error from it stops the solve
//! there (a job's cancellation), and is handed back.
//!
//! Depends on: [`crate::fem::iterative::csr`] (the operator) and rayon (vector operations).

use crate::fem::iterative::csr::FullCsr;
use rayon::prelude::*;

/// Vector entries handed to one rayon task.
const CHUNK: usize = 1 << 14;

/// An approximate inverse z ≈ A⁻¹ r that is symmetric positive definite (what CG needs).
pub trait Preconditioner: Sync {
    /// z = M⁻¹ r for the operator `a` (a smoother applies it).
    fn apply(&self, a: &FullCsr, r: &[f64], z: &mut [f64]);
}

/// Stopping rule and reporting cadence.
#[derive(Clone, Copy, Debug)]
pub struct PcgSettings {
    /// Stop when ‖r‖ ≤ relative_tolerance·‖b‖.
    pub relative_tolerance: f64,
    /// Give up (not converged) after this many iterations.
    pub max_iterations: usize,
    /// Call the monitor every this many iterations.
    pub block: usize,
}

/// How one solve ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PcgOutcome {
    /// Iterations made.
    pub iterations: usize,
    /// ‖r‖/‖b‖ of the recurrence residual at the end.
    pub relative_residual: f64,
    /// Whether the tolerance was met.
    pub converged: bool,
}

/// Σ aᵢbᵢ in parallel chunks, summed in chunk order (the same result on any thread count).
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let parts: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .collect();
    parts.iter().sum()
}

/// y ← y + α x.
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    y.par_chunks_mut(CHUNK)
        .zip(x.par_chunks(CHUNK))
        .for_each(|(ys, xs)| {
            for (yi, xi) in ys.iter_mut().zip(xs) {
                *yi += alpha * xi;
            }
        });
}

/// Solves A x = b from x = 0 into `x`. `monitor(iterations, relative_residual)` runs every
/// `settings.block` iterations; its error stops the solve and is returned.
pub fn solve(
    a: &FullCsr,
    m: &dyn Preconditioner,
    b: &[f64],
    x: &mut [f64],
    settings: &PcgSettings,
    monitor: &mut dyn FnMut(usize, f64) -> Result<(), String>,
) -> Result<PcgOutcome, String> {
    let n = a.n;
    x.fill(0.0);
    let b_norm = dot(b, b).sqrt();
    if b_norm == 0.0 {
        return Ok(PcgOutcome {
            iterations: 0,
            relative_residual: 0.0,
            converged: true,
        });
    }
    let mut r = b.to_vec();
    let mut z = vec![0.0; n];
    m.apply(a, &r, &mut z);
    let mut p = z.clone();
    let mut q = vec![0.0; n];
    let mut rz = dot(&r, &z);
    let mut rel = 1.0;
    for k in 1..=settings.max_iterations {
        a.apply(&p, &mut q);
        let pq = dot(&p, &q);
        if pq.is_nan() || pq <= 0.0 {
            // A non-positive curvature: the matrix or the preconditioner is not SPD.
            return Ok(PcgOutcome {
                iterations: k,
                relative_residual: rel,
                converged: false,
            });
        }
        let alpha = rz / pq;
        axpy(alpha, &p, x);
        axpy(-alpha, &q, &mut r);
        rel = dot(&r, &r).sqrt() / b_norm;
        if rel <= settings.relative_tolerance {
            monitor(k, rel)?;
            return Ok(PcgOutcome {
                iterations: k,
                relative_residual: rel,
                converged: true,
            });
        }
        if k % settings.block.max(1) == 0 {
            monitor(k, rel)?;
        }
        m.apply(a, &r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        p.par_chunks_mut(CHUNK)
            .zip(z.par_chunks(CHUNK))
            .for_each(|(ps, zs)| {
                for (pi, zi) in ps.iter_mut().zip(zs) {
                    *pi = zi + beta * *pi;
                }
            });
    }
    Ok(PcgOutcome {
        iterations: settings.max_iterations,
        relative_residual: rel,
        converged: false,
    })
}
