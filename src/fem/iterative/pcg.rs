//! Preconditioned conjugate gradients (Hestenes–Stiefel, as in Saad, *Iterative Methods for
//! Sparse Linear Systems*, 2nd ed., Algorithm 9.1) for a block of k right-hand sides solved side
//! by side, each from a zero start, stopping on its recurrence residual ‖r_k‖ ≤ tol·‖b‖. Each
//! column is its own CG (its own step lengths): the block only shares the passes over the
//! matrix and through the preconditioner, which is where the time goes (see
//! [`crate::fem::iterative::csr`]); column c's iterates are those of a solve of column c alone.
//! A column that has converged is frozen (step length 0) while the others go on. A monitor is
//! called after every block of iterations with the count and each column's relative residual;
//! an error from it stops the solve there (a job's cancellation), and is handed back.
//!
//! Depends on: [`crate::fem::iterative::csr`] (the operator) and rayon (vector operations).

use crate::fem::iterative::csr::FullCsr;
use rayon::prelude::*;

/// Vector entries handed to one rayon task.
const CHUNK: usize = 1 << 14;

/// An approximate inverse z ≈ A⁻¹ r that is symmetric positive definite (what CG needs).
pub trait Preconditioner: Sync {
    /// Z = M⁻¹ R for the operator `a` (a smoother applies it), on a row-major block of `k`
    /// vectors; column c of Z depends on column c of R only.
    fn apply(&self, a: &FullCsr, r: &[f64], z: &mut [f64], k: usize);
}

/// Stopping rule and reporting cadence.
#[derive(Clone, Copy, Debug)]
pub struct PcgSettings {
    /// Stop when ‖r‖ ≤ relative_tolerance·‖b‖ ([`solve`]; [`solve_block`] takes one per column).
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

/// Vectors lent out and taken back, so that a preconditioner applied every iteration does not
/// allocate its temporaries anew each time: a block of vectors at the paper's mesh size is tens
/// of megabytes, which the allocator maps fresh from the kernel (and the first touch of every
/// page faults) each time — 91 of 513 CPU-seconds of a 1.4 mm sweep were system time before.
#[derive(Default)]
pub struct Workspace {
    free: std::sync::Mutex<Vec<Vec<f64>>>,
}

impl Workspace {
    /// A vector of `len` entries, contents unspecified (callers overwrite it whole).
    pub fn take(&self, len: usize) -> Vec<f64> {
        let reused = self.free.lock().ok().and_then(|mut free| {
            let at = free.iter().position(|v| v.capacity() >= len)?;
            Some(free.swap_remove(at))
        });
        let mut v = reused.unwrap_or_default();
        v.resize(len, 0.0);
        v
    }

    /// Gives a vector back for a later [`Workspace::take`].
    pub fn give(&self, v: Vec<f64>) {
        if let Ok(mut free) = self.free.lock() {
            free.push(v);
        }
    }
}

/// Per-column Σ aᵢbᵢ of two row-major blocks of `k` columns, in parallel chunks summed in
/// chunk order (the same result on any thread count; for k = 1 the same as [`dot`]).
pub fn dots(a: &[f64], b: &[f64], k: usize) -> Vec<f64> {
    let parts: Vec<Vec<f64>> = a
        .par_chunks(CHUNK * k)
        .zip(b.par_chunks(CHUNK * k))
        .map(|(x, y)| {
            let mut s = vec![0.0; k];
            for (xr, yr) in x.chunks_exact(k).zip(y.chunks_exact(k)) {
                for c in 0..k {
                    s[c] += xr[c] * yr[c];
                }
            }
            s
        })
        .collect();
    let mut total = vec![0.0; k];
    for part in parts {
        for c in 0..k {
            total[c] += part[c];
        }
    }
    total
}

/// Y ← Y + diag(α) X column by column (row-major blocks of α.len() columns).
pub fn axpy_columns(alpha: &[f64], x: &[f64], y: &mut [f64]) {
    let k = alpha.len();
    y.par_chunks_mut(CHUNK * k)
        .zip(x.par_chunks(CHUNK * k))
        .for_each(|(ys, xs)| {
            for (yr, xr) in ys.chunks_exact_mut(k).zip(xs.chunks_exact(k)) {
                for c in 0..k {
                    yr[c] += alpha[c] * xr[c];
                }
            }
        });
}

/// Solves A x = b from x = 0 into `x` (one right-hand side). `monitor(iterations,
/// relative_residual)` runs every `settings.block` iterations; its error stops the solve and is
/// returned.
pub fn solve(
    a: &FullCsr,
    m: &dyn Preconditioner,
    b: &[f64],
    x: &mut [f64],
    settings: &PcgSettings,
    monitor: &mut dyn FnMut(usize, f64) -> Result<(), String>,
) -> Result<PcgOutcome, String> {
    let tolerance = [settings.relative_tolerance];
    let outcomes = solve_block(a, m, b, x, &tolerance, settings, &mut |k, rel| {
        monitor(k, rel[0])
    })?;
    Ok(outcomes[0])
}

/// Hears (iterations, each column's relative residual) of a block solve; an error stops it.
pub type BlockMonitor<'a> = dyn FnMut(usize, &[f64]) -> Result<(), String> + 'a;

/// Solves A X = B from X = 0 into `x` for a row-major block of `tolerances.len()` columns,
/// column c to ‖r_c‖ ≤ tolerances[c]·‖b_c‖ (a zero column is solved at once by x_c = 0).
/// `monitor(iterations, relative_residuals)` runs every `settings.block` iterations and when the
/// last column converges; its error stops the solve and is returned.
pub fn solve_block(
    a: &FullCsr,
    m: &dyn Preconditioner,
    b: &[f64],
    x: &mut [f64],
    tolerances: &[f64],
    settings: &PcgSettings,
    monitor: &mut BlockMonitor<'_>,
) -> Result<Vec<PcgOutcome>, String> {
    let k = tolerances.len();
    let n = a.n;
    x.fill(0.0);
    let b_norm: Vec<f64> = dots(b, b, k).iter().map(|v| v.sqrt()).collect();
    let mut active: Vec<bool> = b_norm.iter().map(|&v| v > 0.0).collect();
    let mut outcomes: Vec<PcgOutcome> = active
        .iter()
        .map(|&on| PcgOutcome {
            iterations: 0,
            relative_residual: if on { 1.0 } else { 0.0 },
            converged: !on,
        })
        .collect();
    if !active.iter().any(|&on| on) {
        return Ok(outcomes);
    }
    let mut r = b.to_vec();
    let mut z = vec![0.0; n * k];
    m.apply(a, &r, &mut z, k);
    let mut p = z.clone();
    let mut q = vec![0.0; n * k];
    let mut rz = dots(&r, &z, k);
    let mut alpha = vec![0.0; k];
    let mut beta = vec![0.0; k];
    let mut rel: Vec<f64> = outcomes.iter().map(|o| o.relative_residual).collect();
    for it in 1..=settings.max_iterations {
        a.apply_block(&p, &mut q, k);
        let pq = dots(&p, &q, k);
        for c in 0..k {
            alpha[c] = 0.0;
            if !active[c] {
                continue;
            }
            if pq[c].is_nan() || pq[c] <= 0.0 {
                // A non-positive curvature: the matrix or the preconditioner is not SPD.
                active[c] = false;
                outcomes[c] = PcgOutcome {
                    iterations: it,
                    relative_residual: rel[c],
                    converged: false,
                };
                continue;
            }
            alpha[c] = rz[c] / pq[c];
        }
        axpy_columns(&alpha, &p, x);
        let minus: Vec<f64> = alpha.iter().map(|v| -v).collect();
        axpy_columns(&minus, &q, &mut r);
        let rr = dots(&r, &r, k);
        for c in 0..k {
            if !active[c] {
                continue;
            }
            rel[c] = rr[c].sqrt() / b_norm[c];
            if rel[c] <= tolerances[c] {
                active[c] = false;
                outcomes[c] = PcgOutcome {
                    iterations: it,
                    relative_residual: rel[c],
                    converged: true,
                };
            }
        }
        if !active.iter().any(|&on| on) {
            monitor(it, &rel)?;
            return Ok(outcomes);
        }
        if it % settings.block.max(1) == 0 {
            monitor(it, &rel)?;
        }
        m.apply(a, &r, &mut z, k);
        let rz_new = dots(&r, &z, k);
        for c in 0..k {
            beta[c] = if active[c] { rz_new[c] / rz[c] } else { 0.0 };
        }
        rz = rz_new;
        p.par_chunks_mut(CHUNK * k)
            .zip(z.par_chunks(CHUNK * k))
            .for_each(|(ps, zs)| {
                for (pr, zr) in ps.chunks_exact_mut(k).zip(zs.chunks_exact(k)) {
                    for c in 0..k {
                        pr[c] = zr[c] + beta[c] * pr[c];
                    }
                }
            });
    }
    for c in 0..k {
        if active[c] {
            outcomes[c] = PcgOutcome {
                iterations: settings.max_iterations,
                relative_residual: rel[c],
                converged: false,
            };
        }
    }
    Ok(outcomes)
}
