//! The preconditioners: point Jacobi (the baseline), a Chebyshev polynomial smoother on the
//! tet10 system, and the two-level p-multigrid that the iterative solve uses.
//!
//! Every preconditioner applies to a row-major block of k vectors at once (see
//! [`crate::fem::iterative::csr`]): the Chebyshev polynomial's coefficients are the same for
//! every vector, so the block shares every product with the matrix, and the coarse factor
//! solves the k columns in one pass.
//!
//! Two-level cycle (symmetric, so CG may use it): pre-smooth with the Chebyshev polynomial of
//! D⁻¹A, correct on the coarse space, post-smooth with the same polynomial. The coarse space is
//! the tet4 one on the corner nodes: every free unknown of the reduced system is coarse except a
//! midside node's translation, which the prolongation P interpolates linearly from its edge's
//! two corners (the tet4 shape functions). Linear fields, and so the six rigid-body modes of
//! every body, are in P's range exactly (up to curved edges): the near-nullspace is kept. RBE2
//! dependents and supports never appear as unknowns (the reduction eliminated them); where a
//! corner is an RBE2 dependent its row of T carries the interpolation on to the masters. The
//! coarse operator is the Galerkin product A_c = Pᵀ A P (the tet4 system of the corner nodes as
//! the tet10 stiffness sees it), ordered by METIS nested dissection and factored once with faer's
//! supernodal Cholesky; a re-assembly refactors it numerically on the same symbolic analysis.
//!
//! Chebyshev (Saad, *Iterative Methods for Sparse Linear Systems*, 2nd ed., Algorithm 12.1):
//! targets the upper part [λ_max/ratio, λ_max] of the spectrum of D⁻¹A, λ_max estimated by a
//! Lanczos run (its largest Ritz value is a lower bound, hence the 10 % margin).
//!
//! Depends on: [`crate::fem::iterative::csr`], [`crate::fem::iterative::pcg`] (the
//! preconditioner trait, vector operations), [`crate::fem::assembly`] (pattern, free groups),
//! [`crate::fem::constraint`], [`crate::fem::dofs`], [`crate::fem::mesh`],
//! [`crate::fem::reference`] (tet10 edges), [`crate::fem::ordering`], [`crate::fem::error`],
//! faer (symbolic and numeric Cholesky), nalgebra and rayon.

use crate::fem::assembly::{self, Pattern};
use crate::fem::constraint::{Reduction, Role};
use crate::fem::dofs::DofMap;
use crate::fem::error::FemError;
use crate::fem::iterative::csr::FullCsr;
use crate::fem::iterative::csr::MAX_BLOCK;
use crate::fem::iterative::pcg::{axpy, dot, Preconditioner, Workspace};
use crate::fem::mesh::Model;
use crate::fem::ordering;
use crate::fem::reference::{SolidKind, TET10_EDGES};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, Par, Side};
use rayon::prelude::*;

/// Lanczos steps for the λ_max estimate.
const LANCZOS_STEPS: usize = 30;
/// Safety factor on the Lanczos estimate of λ_max.
const LAMBDA_MARGIN: f64 = 1.1;
/// Columns of the coarse operator built by one rayon task.
const COARSE_COLUMNS_PER_TASK: usize = 2048;

/// Inverse of the diagonal; a zero or negative diagonal is an unknown without stiffness.
pub fn inverse_diagonal(a: &FullCsr) -> Result<Vec<f64>, Vec<usize>> {
    let d = a.diagonal();
    let bad: Vec<usize> = (0..d.len())
        .filter(|&i| d[i].is_nan() || d[i] <= 0.0)
        .collect();
    if bad.is_empty() {
        Ok(d.iter().map(|v| 1.0 / v).collect())
    } else {
        Err(bad)
    }
}

/// Point Jacobi: z = D⁻¹ r.
pub struct Jacobi {
    inv_diag: Vec<f64>,
}

impl Jacobi {
    /// From the inverse diagonal.
    pub fn new(inv_diag: Vec<f64>) -> Jacobi {
        Jacobi { inv_diag }
    }
}

/// Z = D⁻¹ R on a row-major block of `k` columns.
fn scale_rows(inv_diag: &[f64], r: &[f64], z: &mut [f64], k: usize, factor: f64) {
    z.par_chunks_mut(k)
        .zip(r.par_chunks(k).zip(inv_diag.par_iter()))
        .for_each(|(zr, (rr, di))| {
            for c in 0..k {
                zr[c] = factor * rr[c] * di;
            }
        });
}

impl Preconditioner for Jacobi {
    fn apply(&self, _a: &FullCsr, r: &[f64], z: &mut [f64], k: usize) {
        scale_rows(&self.inv_diag, r, z, k, 1.0);
    }
}

/// Chebyshev polynomial of D⁻¹A of a fixed degree, on [hi/ratio, hi].
pub struct Chebyshev {
    inv_diag: Vec<f64>,
    lo: f64,
    hi: f64,
    degree: usize,
    scratch: Workspace,
}

impl Chebyshev {
    /// The smoother for `a`: λ_max of D⁻¹A estimated by Lanczos, interval [λ/ratio, λ].
    pub fn new(a: &FullCsr, inv_diag: Vec<f64>, degree: usize, ratio: f64) -> Chebyshev {
        let hi = LAMBDA_MARGIN * lanczos_lambda_max(a, &inv_diag);
        Chebyshev {
            inv_diag,
            lo: hi / ratio,
            hi,
            degree: degree.max(1),
            scratch: Workspace::default(),
        }
    }

    /// X ≈ A⁻¹ R from X = 0 on a row-major block of `k` columns; when `residual` is given it
    /// receives R − A X (one more product).
    fn smooth(
        &self,
        a: &FullCsr,
        r: &[f64],
        x: &mut [f64],
        k: usize,
        residual: Option<&mut [f64]>,
    ) {
        let theta = 0.5 * (self.hi + self.lo);
        let delta = 0.5 * (self.hi - self.lo);
        let sigma = theta / delta;
        let mut rho = 1.0 / sigma;
        let mut res = self.scratch.take(r.len());
        res.copy_from_slice(r);
        let mut d = self.scratch.take(r.len());
        scale_rows(&self.inv_diag, r, &mut d, k, 1.0 / theta);
        let mut ad = self.scratch.take(r.len());
        x.copy_from_slice(&d);
        for step in 1..=self.degree {
            let last = step == self.degree;
            if last && residual.is_none() {
                break;
            }
            a.apply_block(&d, &mut ad, k);
            axpy(-1.0, &ad, &mut res);
            if last {
                break;
            }
            let rho_new = 1.0 / (2.0 * sigma - rho);
            let (c1, c2) = (rho_new * rho, 2.0 * rho_new / delta);
            d.par_chunks_mut(k)
                .zip(res.par_chunks(k).zip(self.inv_diag.par_iter()))
                .for_each(|(dr, (rr, inv))| {
                    for c in 0..k {
                        dr[c] = c1 * dr[c] + c2 * inv * rr[c];
                    }
                });
            axpy(1.0, &d, x);
            rho = rho_new;
        }
        if let Some(out) = residual {
            out.copy_from_slice(&res);
        }
        for v in [res, d, ad] {
            self.scratch.give(v);
        }
    }
}

impl Preconditioner for Chebyshev {
    fn apply(&self, a: &FullCsr, r: &[f64], z: &mut [f64], k: usize) {
        self.smooth(a, r, z, k, None);
    }
}

/// Largest Ritz value of D^{-1/2} A D^{-1/2} after [`LANCZOS_STEPS`] Lanczos steps from a fixed
/// start (deterministic: the same estimate, and so the same iterates, on every run).
fn lanczos_lambda_max(a: &FullCsr, inv_diag: &[f64]) -> f64 {
    let n = a.n;
    let s: Vec<f64> = inv_diag.iter().map(|d| d.sqrt()).collect();
    // A fixed, non-smooth start with a component along every eigenvector in practice.
    let mut v: Vec<f64> = (0..n)
        .map(|i| 1.0 + ((i as f64 * 0.618_033_988_75).fract() - 0.5))
        .collect();
    let nv = dot(&v, &v).sqrt();
    v.iter_mut().for_each(|x| *x /= nv);
    let mut v_prev = vec![0.0; n];
    let (mut alphas, mut betas) = (Vec::new(), Vec::new());
    let mut beta = 0.0;
    let mut w = vec![0.0; n];
    let mut t = vec![0.0; n];
    for _ in 0..LANCZOS_STEPS.min(n) {
        let sv: Vec<f64> = v.iter().zip(&s).map(|(x, y)| x * y).collect();
        a.apply(&sv, &mut t);
        for i in 0..n {
            w[i] = s[i] * t[i] - beta * v_prev[i];
        }
        let alpha = dot(&w, &v);
        axpy(-alpha, &v, &mut w);
        alphas.push(alpha);
        beta = dot(&w, &w).sqrt();
        if beta <= 1e-12 * alpha.abs() {
            break;
        }
        betas.push(beta);
        std::mem::swap(&mut v_prev, &mut v);
        for i in 0..n {
            v[i] = w[i] / beta;
        }
    }
    let m = alphas.len();
    let mut tri = nalgebra::DMatrix::<f64>::zeros(m, m);
    for i in 0..m {
        tri[(i, i)] = alphas[i];
        if i + 1 < m {
            tri[(i, i + 1)] = betas[i];
            tri[(i + 1, i)] = betas[i];
        }
    }
    tri.symmetric_eigenvalues().max()
}

/// The prolongation P from the coarse unknowns to the reduced (fine) ones, in both
/// compressions: rows for x_f = P x_c, columns for r_c = Pᵀ r_f.
pub struct Prolongation {
    /// Number of coarse unknowns.
    pub n_coarse: usize,
    row_ptr: Vec<usize>,
    row_col: Vec<u32>,
    row_val: Vec<f64>,
    col_ptr: Vec<usize>,
    col_row: Vec<u32>,
    col_val: Vec<f64>,
    /// Fine unknown of each coarse one (its identity row).
    pub coarse_to_fine: Vec<usize>,
}

/// The edge (two corner nodes) of each node that is a tet10 midside node and nowhere a corner.
fn midside_edges(model: &Model) -> Vec<Option<[usize; 2]>> {
    let n = model.nodes.len();
    let mut corner = vec![false; n];
    let mut edge: Vec<Option<[usize; 2]>> = vec![None; n];
    for b in &model.solids {
        for el in b.elements() {
            match b.kind {
                SolidKind::Tet10 => {
                    for &c in &el[..4] {
                        corner[c] = true;
                    }
                    for (k, &[p, q]) in TET10_EDGES.iter().enumerate() {
                        edge[el[4 + k]].get_or_insert([el[p], el[q]]);
                    }
                }
                SolidKind::Tet4 => el.iter().for_each(|&c| corner[c] = true),
            }
        }
    }
    for (e, c) in edge.iter_mut().zip(&corner) {
        if *c {
            *e = None;
        }
    }
    edge
}

impl Prolongation {
    /// P for the model's reduced system.
    pub fn new(model: &Model, dofs: &DofMap, red: &Reduction) -> Prolongation {
        let edges = midside_edges(model);
        let n_nodes = model.nodes.len();
        let nf = red.n_free;
        let midside_of = |r: usize| -> Option<([usize; 2], usize)> {
            let d = red.free_to_full[r];
            match dofs.describe(d) {
                (Some(node), c) if d < 3 * n_nodes => edges[node].map(|e| (e, c)),
                _ => None,
            }
        };
        let mut fine_to_coarse = vec![u32::MAX; nf];
        let mut coarse_to_fine = Vec::new();
        for (r, slot) in fine_to_coarse.iter_mut().enumerate() {
            if midside_of(r).is_none() {
                *slot = coarse_to_fine.len() as u32;
                coarse_to_fine.push(r);
            }
        }
        let mut row_ptr = vec![0usize];
        let (mut row_col, mut row_val) = (Vec::new(), Vec::new());
        let mut terms: Vec<(u32, f64)> = Vec::new();
        for r in 0..nf {
            terms.clear();
            interpolate(r, 1.0, 0, &midside_of, &fine_to_coarse, red, &mut terms);
            terms.sort_by_key(|t| t.0);
            let mut merged: Vec<(u32, f64)> = Vec::with_capacity(terms.len());
            for &(c, v) in &terms {
                match merged.last_mut() {
                    Some(last) if last.0 == c => last.1 += v,
                    _ => merged.push((c, v)),
                }
            }
            for (c, v) in merged {
                if v != 0.0 {
                    row_col.push(c);
                    row_val.push(v);
                }
            }
            row_ptr.push(row_col.len());
        }
        let nc = coarse_to_fine.len();
        let mut count = vec![0usize; nc + 1];
        for &c in &row_col {
            count[c as usize + 1] += 1;
        }
        for k in 0..nc {
            count[k + 1] += count[k];
        }
        let col_ptr = count.clone();
        let mut next = count;
        let mut col_row = vec![0u32; row_col.len()];
        let mut col_val = vec![0.0; row_col.len()];
        for r in 0..nf {
            for k in row_ptr[r]..row_ptr[r + 1] {
                let c = row_col[k] as usize;
                col_row[next[c]] = r as u32;
                col_val[next[c]] = row_val[k];
                next[c] += 1;
            }
        }
        Prolongation {
            n_coarse: nc,
            row_ptr,
            row_col,
            row_val,
            col_ptr,
            col_row,
            col_val,
            coarse_to_fine,
        }
    }

    /// X_f = P X_c on row-major blocks of `k` columns.
    pub fn prolong(&self, xc: &[f64], xf: &mut [f64], k: usize) {
        xf.par_chunks_mut(k).enumerate().for_each(|(r, out)| {
            let mut s = [0.0; MAX_BLOCK];
            for e in self.row_ptr[r]..self.row_ptr[r + 1] {
                let (v, at) = (self.row_val[e], self.row_col[e] as usize * k);
                for c in 0..k {
                    s[c] += v * xc[at + c];
                }
            }
            out.copy_from_slice(&s[..k]);
        });
    }

    /// R_c = Pᵀ R_f on row-major blocks of `k` columns.
    pub fn restrict(&self, rf: &[f64], rc: &mut [f64], k: usize) {
        rc.par_chunks_mut(k).enumerate().for_each(|(col, out)| {
            let mut s = [0.0; MAX_BLOCK];
            for e in self.col_ptr[col]..self.col_ptr[col + 1] {
                let (v, at) = (self.col_val[e], self.col_row[e] as usize * k);
                for c in 0..k {
                    s[c] += v * rf[at + c];
                }
            }
            out.copy_from_slice(&s[..k]);
        });
    }

    /// The Galerkin coarse operator Pᵀ A P, upper triangle (CSC, rows sorted, diagonal last).
    pub fn galerkin(&self, a: &FullCsr) -> (Pattern, Vec<f64>) {
        let nc = self.n_coarse;
        let starts: Vec<usize> = (0..nc).step_by(COARSE_COLUMNS_PER_TASK).collect();
        let parts: Vec<(Vec<usize>, Vec<usize>, Vec<f64>)> = starts
            .par_iter()
            .map(|&first| {
                let last = (first + COARSE_COLUMNS_PER_TASK).min(nc);
                let mut acc = vec![0.0; nc];
                let mut seen = vec![false; nc];
                let mut rows: Vec<usize> = Vec::new();
                let (mut lens, mut idx, mut val) = (Vec::new(), Vec::new(), Vec::new());
                for b in first..last {
                    rows.clear();
                    for kb in self.col_ptr[b]..self.col_ptr[b + 1] {
                        let (j, pjb) = (self.col_row[kb] as usize, self.col_val[kb]);
                        for (i, kij) in a.row(j) {
                            let w = kij * pjb;
                            for ka in self.row_ptr[i]..self.row_ptr[i + 1] {
                                let c = self.row_col[ka] as usize;
                                if c > b {
                                    continue;
                                }
                                if !seen[c] {
                                    seen[c] = true;
                                    rows.push(c);
                                }
                                acc[c] += self.row_val[ka] * w;
                            }
                        }
                    }
                    rows.sort_unstable();
                    lens.push(rows.len());
                    for &c in &rows {
                        idx.push(c);
                        val.push(acc[c]);
                        acc[c] = 0.0;
                        seen[c] = false;
                    }
                }
                (lens, idx, val)
            })
            .collect();
        let mut col_ptr = Vec::with_capacity(nc + 1);
        col_ptr.push(0);
        let (mut row_idx, mut values) = (Vec::new(), Vec::new());
        for (lens, idx, val) in parts {
            for l in lens {
                col_ptr.push(col_ptr.last().copied().unwrap_or(0) + l);
            }
            row_idx.extend(idx);
            values.extend(val);
        }
        (
            Pattern {
                n: nc,
                col_ptr,
                row_idx,
            },
            values,
        )
    }
}

/// Adds `weight` × (the coarse expression of fine unknown `r`) to `terms`: itself if coarse,
/// else half of each edge corner's translation, each corner through its row of T (free masters
/// only: a supported corner contributes nothing, an RBE2-dependent one its masters).
fn interpolate(
    r: usize,
    weight: f64,
    depth: usize,
    midside_of: &dyn Fn(usize) -> Option<([usize; 2], usize)>,
    fine_to_coarse: &[u32],
    red: &Reduction,
    terms: &mut Vec<(u32, f64)>,
) {
    if fine_to_coarse[r] != u32::MAX {
        terms.push((fine_to_coarse[r], weight));
        return;
    }
    // Chains of ties between midside nodes end here (they are at most a few links long); a
    // missing term only makes P poorer, never the solve wrong.
    if depth > 4 {
        return;
    }
    let Some((edge, c)) = midside_of(r) else {
        return;
    };
    for corner in edge {
        let d = 3 * corner + c;
        match red.roles[d] {
            Role::Free(m) => interpolate(
                m,
                0.5 * weight,
                depth + 1,
                midside_of,
                fine_to_coarse,
                red,
                terms,
            ),
            Role::Dependent => {
                for (m, coef) in red.row(d) {
                    if m < red.n_free {
                        interpolate(
                            m,
                            0.5 * weight * coef,
                            depth + 1,
                            midside_of,
                            fine_to_coarse,
                            red,
                            terms,
                        );
                    }
                }
            }
            Role::Fixed(_) | Role::Unused => {}
        }
    }
}

/// The coarse operator's Cholesky factor (METIS order, faer supernodal).
pub struct CoarseFactor {
    pattern: Pattern,
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
}

impl CoarseFactor {
    /// Orders (METIS on the coarse unknowns' nodes), analyses and factors `values`.
    pub fn new(
        pattern: Pattern,
        values: &[f64],
        groups: &[usize],
        n_groups: usize,
    ) -> Result<CoarseFactor, FemError> {
        let perm = ordering::nested_dissection(&pattern, groups, n_groups)?;
        let inv = ordering::inverse(&perm);
        let n = pattern.n;
        let symb =
            SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        let symbolic = factorize_symbolic_cholesky(
            symb,
            Side::Upper,
            SymmetricOrdering::Custom(PermRef::new_checked(&perm, &inv, n)),
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| FemError::Factorization(format!("coarse symbolic: {e:?}")))?;
        let mut f = CoarseFactor {
            pattern,
            symbolic,
            l_values: Vec::new(),
        };
        f.refactor(values)?;
        Ok(f)
    }

    /// Numeric factorization of new values on the same pattern.
    pub fn refactor(&mut self, values: &[f64]) -> Result<(), FemError> {
        let n = self.pattern.n;
        let symb = SymbolicSparseColMatRef::new_checked(
            n,
            n,
            &self.pattern.col_ptr,
            None,
            &self.pattern.row_idx,
        );
        let mat = SparseColMatRef::new(symb, values);
        let mut l = std::mem::take(&mut self.l_values);
        l.resize(self.symbolic.len_val(), 0.0);
        let par = Par::rayon(0);
        let req = self
            .symbolic
            .factorize_numeric_llt_scratch::<f64>(par, Default::default());
        let mut mem = MemBuffer::try_new(req).map_err(|_| {
            FemError::Factorization("out of memory for the coarse factorization".into())
        })?;
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut l,
                mat,
                Side::Upper,
                LltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| FemError::Factorization(format!("coarse operator: {e:?}")))?;
        self.l_values = l;
        Ok(())
    }

    /// Stored entries of the factor.
    pub fn nnz_l(&self) -> usize {
        self.symbolic.len_val()
    }

    /// X = A_c⁻¹ B in place, on a row-major block of `k` columns (one pass of the factor).
    fn solve_in_place(&self, x: &mut [f64], k: usize) {
        let n = x.len() / k;
        let mut m = Mat::<f64>::from_fn(n, k, |i, c| x[i * k + c]);
        let par = Par::rayon(0);
        let req = self.symbolic.solve_in_place_scratch::<f64>(k, par);
        let mut mem = MemBuffer::new(req);
        LltRef::<usize, f64>::new(&self.symbolic, &self.l_values).solve_in_place_with_conj(
            Conj::No,
            m.as_mut(),
            par,
            MemStack::new(&mut mem),
        );
        for (i, row) in x.chunks_exact_mut(k).enumerate() {
            for (c, xi) in row.iter_mut().enumerate() {
                *xi = m[(i, c)];
            }
        }
    }
}

/// The two-level p-multigrid cycle (see the module doc).
pub struct TwoLevel {
    smoother: Chebyshev,
    p: Prolongation,
    coarse: CoarseFactor,
    scratch: Workspace,
}

impl TwoLevel {
    /// Builds P, the Galerkin coarse operator and its factor, and the smoother.
    pub fn new(
        model: &Model,
        dofs: &DofMap,
        red: &Reduction,
        a: &FullCsr,
        inv_diag: Vec<f64>,
        degree: usize,
        ratio: f64,
    ) -> Result<TwoLevel, FemError> {
        let p = Prolongation::new(model, dofs, red);
        let (pattern, values) = p.galerkin(a);
        let (fine_groups, n_groups) = assembly::free_groups(dofs, red);
        let groups: Vec<usize> = p.coarse_to_fine.iter().map(|&r| fine_groups[r]).collect();
        let coarse = CoarseFactor::new(pattern, &values, &groups, n_groups)?;
        let smoother = Chebyshev::new(a, inv_diag, degree, ratio);
        Ok(TwoLevel {
            smoother,
            p,
            coarse,
            scratch: Workspace::default(),
        })
    }

    /// New values of A on the same pattern: new smoother bounds, coarse operator refactored.
    pub fn refresh(
        &mut self,
        a: &FullCsr,
        inv_diag: Vec<f64>,
        degree: usize,
        ratio: f64,
    ) -> Result<(), FemError> {
        let (_, values) = self.p.galerkin(a);
        self.coarse.refactor(&values)?;
        self.smoother = Chebyshev::new(a, inv_diag, degree, ratio);
        Ok(())
    }

    /// Number of coarse unknowns and stored entries of the coarse factor.
    pub fn coarse_size(&self) -> (usize, usize) {
        (self.p.n_coarse, self.coarse.nnz_l())
    }
}

impl Preconditioner for TwoLevel {
    fn apply(&self, a: &FullCsr, r: &[f64], z: &mut [f64], k: usize) {
        let len = r.len();
        let mut res = self.scratch.take(len);
        self.smoother.smooth(a, r, z, k, Some(&mut res));
        let mut rc = self.scratch.take(self.p.n_coarse * k);
        self.p.restrict(&res, &mut rc, k);
        self.coarse.solve_in_place(&mut rc, k);
        let mut ef = self.scratch.take(len);
        self.p.prolong(&rc, &mut ef, k);
        axpy(1.0, &ef, z);
        a.apply_block(z, &mut res, k);
        res.par_iter_mut()
            .zip(r.par_iter())
            .for_each(|(ri, bi)| *ri = bi - *ri);
        self.smoother.smooth(a, &res, &mut ef, k, None);
        axpy(1.0, &ef, z);
        for v in [res, rc, ef] {
            self.scratch.give(v);
        }
    }
}
