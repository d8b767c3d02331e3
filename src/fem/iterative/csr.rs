//! The reduced stiffness in both triangles, row-compressed with 32-bit column indices, for the
//! products an iterative solve makes (many per iteration): each row is independent, so the
//! product runs in parallel (rayon) and is bitwise the same on any number of threads, which the
//! upper-triangle storage the Cholesky path keeps ([`crate::fem::assembly::sym_matvec`]) cannot
//! give, since it scatters into rows.
//!
//! Products with a block of k vectors at once ([`FullCsr::apply_block`]) read the matrix once
//! for all k: on this machine a product is bound by memory traffic, and the matrix (12 bytes an
//! entry) is most of it, so k right-hand sides solved side by side cost far less than k solves.
//! A block is stored row-major (entry (i, c) at `i·k + c`), so the k values a matrix entry
//! multiplies are adjacent. Each column's sums are made in the same order as a single product's:
//! column c of a block product equals the product with column c alone, to the bit.
//!
//! Depends on: [`crate::fem::assembly`] (the upper-triangle pattern it is built from) and rayon.

use crate::fem::assembly::Pattern;
use rayon::prelude::*;

/// Rows handed to one rayon task: large enough that scheduling costs nothing next to the work.
const ROWS_PER_TASK: usize = 4096;

/// The widest block of vectors the product kernels are specialised for.
pub const MAX_BLOCK: usize = 8;

/// A symmetric matrix stored in full (both triangles), CSR.
#[derive(Clone, Debug)]
pub struct FullCsr {
    /// Dimension.
    pub n: usize,
    /// Row pointers (n + 1).
    pub row_ptr: Vec<usize>,
    /// Column of each entry, sorted within a row.
    pub col: Vec<u32>,
    /// Value of each entry.
    pub val: Vec<f64>,
}

impl FullCsr {
    /// The full matrix from its upper triangle (CSC `pat`, `values`). Column j of the upper
    /// triangle is row j's part right of the diagonal; its mirror fills the left part.
    pub fn from_upper(pat: &Pattern, values: &[f64]) -> FullCsr {
        let n = pat.n;
        assert!(
            n < u32::MAX as usize,
            "dimension fits 32-bit column indices"
        );
        let mut count = vec![0usize; n];
        for j in 0..n {
            for p in pat.col_ptr[j]..pat.col_ptr[j + 1] {
                let i = pat.row_idx[p];
                count[i] += 1;
                if i != j {
                    count[j] += 1;
                }
            }
        }
        let mut row_ptr = Vec::with_capacity(n + 1);
        row_ptr.push(0);
        for c in &count {
            row_ptr.push(row_ptr.last().copied().unwrap_or(0) + c);
        }
        let nnz = row_ptr[n];
        let mut col = vec![0u32; nnz];
        let mut val = vec![0.0; nnz];
        let mut next: Vec<usize> = row_ptr[..n].to_vec();
        // Columns in increasing order: each row receives its entries with increasing column
        // (the left part from earlier columns, then the diagonal and the right part from column
        // j itself, whose rows are sorted) — so no sort is needed.
        for j in 0..n {
            for p in pat.col_ptr[j]..pat.col_ptr[j + 1] {
                let i = pat.row_idx[p];
                let v = values[p];
                col[next[i]] = j as u32;
                val[next[i]] = v;
                next[i] += 1;
                if i != j {
                    col[next[j]] = i as u32;
                    val[next[j]] = v;
                    next[j] += 1;
                }
            }
        }
        FullCsr {
            n,
            row_ptr,
            col,
            val,
        }
    }

    /// Refill the values from the upper triangle on the same pattern (after a re-assembly).
    pub fn refill_from_upper(&mut self, pat: &Pattern, values: &[f64]) {
        let mut next: Vec<usize> = self.row_ptr[..self.n].to_vec();
        for j in 0..pat.n {
            for p in pat.col_ptr[j]..pat.col_ptr[j + 1] {
                let i = pat.row_idx[p];
                self.val[next[i]] = values[p];
                next[i] += 1;
                if i != j {
                    self.val[next[j]] = values[p];
                    next[j] += 1;
                }
            }
        }
    }

    /// Stored entries (both triangles).
    pub fn nnz(&self) -> usize {
        self.val.len()
    }

    /// Row `i`: (column, value) pairs.
    pub fn row(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (s, e) = (self.row_ptr[i], self.row_ptr[i + 1]);
        self.col[s..e]
            .iter()
            .zip(&self.val[s..e])
            .map(|(&c, &v)| (c as usize, v))
    }

    /// The diagonal.
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n)
            .map(|i| self.row(i).find(|&(c, _)| c == i).map_or(0.0, |(_, v)| v))
            .collect()
    }

    /// y = A x, rows in parallel.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.apply_k::<1>(x, y);
    }

    /// Y = A X for a row-major block of `k` vectors (1 ≤ k ≤ [`MAX_BLOCK`]).
    pub fn apply_block(&self, x: &[f64], y: &mut [f64], k: usize) {
        match k {
            1 => self.apply_k::<1>(x, y),
            2 => self.apply_k::<2>(x, y),
            3 => self.apply_k::<3>(x, y),
            4 => self.apply_k::<4>(x, y),
            5 => self.apply_k::<5>(x, y),
            6 => self.apply_k::<6>(x, y),
            7 => self.apply_k::<7>(x, y),
            8 => self.apply_k::<8>(x, y),
            _ => panic!("a block of {k} vectors: the kernels take 1 to {MAX_BLOCK}"),
        }
    }

    /// R = B − A X for a row-major block of `k` vectors, each row's sum formed in compensated
    /// arithmetic (Ogita, Rump and Oishi's Dot2: every product's rounding error recovered
    /// exactly by a fused multiply-add, every addition's by Knuth's TwoSum, the errors summed
    /// apart), as accurate as if formed in twice the precision and then rounded. Formed plainly,
    /// b − A x carries an error of about ε‖|A||x|‖, which on the elbow (bone five decades
    /// stiffer than the rods) is 1e-8 to 1e-7 of ‖b‖: the refinement could not tell its
    /// progress from that noise. About three plain products' work; made once a refinement round.
    pub fn residual_block_accurate(&self, b: &[f64], x: &[f64], r: &mut [f64], k: usize) {
        r.par_chunks_mut(ROWS_PER_TASK * k)
            .enumerate()
            .for_each(|(chunk, rs)| {
                let first = chunk * ROWS_PER_TASK;
                for (row, ri) in rs.chunks_exact_mut(k).enumerate() {
                    let i = first + row;
                    let (s, e) = (self.row_ptr[i], self.row_ptr[i + 1]);
                    for (c, out) in ri.iter_mut().enumerate() {
                        let (mut sum, mut err) = (b[i * k + c], 0.0);
                        for (col, v) in self.col[s..e].iter().zip(&self.val[s..e]) {
                            let xv = x[*col as usize * k + c];
                            let p = -v * xv;
                            let p_err = (-v).mul_add(xv, -p);
                            let t = sum + p;
                            let z = t - sum;
                            err += ((sum - (t - z)) + (p - z)) + p_err;
                            sum = t;
                        }
                        *out = sum + err;
                    }
                }
            });
    }

    /// The product kernel for blocks of exactly `K` vectors (K known at compile time, so the
    /// inner loop is unrolled and the accumulators stay in registers).
    fn apply_k<const K: usize>(&self, x: &[f64], y: &mut [f64]) {
        debug_assert_eq!(x.len(), self.n * K);
        debug_assert_eq!(y.len(), self.n * K);
        y.par_chunks_mut(ROWS_PER_TASK * K)
            .enumerate()
            .for_each(|(chunk, ys)| {
                let first = chunk * ROWS_PER_TASK;
                for (k, yi) in ys.chunks_exact_mut(K).enumerate() {
                    let i = first + k;
                    let (s, e) = (self.row_ptr[i], self.row_ptr[i + 1]);
                    let mut acc = [0.0; K];
                    for (c, v) in self.col[s..e].iter().zip(&self.val[s..e]) {
                        let at = *c as usize * K;
                        let xs = &x[at..at + K];
                        for j in 0..K {
                            acc[j] += v * xs[j];
                        }
                    }
                    yi.copy_from_slice(&acc);
                }
            });
    }
}
