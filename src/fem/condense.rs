//! Static (Guyan) condensation of a model onto retained nodes — exact for linear statics:
//!
//! ```text
//! K* = K_RR − K_RC K_CC⁻¹ K_CR,    f* = f_R − K_RC K_CC⁻¹ f_C
//! ```
//!
//! Depends on: [`crate::fem::solve`], [`crate::fem::iterative`] (the monitor of its block
//! solves), [`crate::fem::assembly`], [`crate::fem::constraint`],
//! [`crate::fem::dofs`], [`crate::fem::mesh`], [`crate::fem::error`]. The
//! retained translations are made supports of a copy of the model, so the solver's reduced
//! matrix is K_CC (factorized once); the couplings K_CR and K_RR come from one pass over the
//! elements that touch retained nodes; K_CC⁻¹ [K_CR | f_C] is one multi-column solve, done in
//! column blocks to bound memory. [`Condensed::recover`] re-solves with the retained
//! displacements prescribed to get the whole field back. Use: a bone that only moves rigidly
//! between poses is condensed once in its own frame; each pose is then a small dense solve.

use crate::fem::assembly;
use crate::fem::constraint::Role;
use crate::fem::error::FemError;
use crate::fem::iterative::{IterationMonitor, IterationProgress};
use crate::fem::mesh::{Dof, DofSet, LoadCase, Model};
use crate::fem::solve::{load_vector_full, Solution, SolverOptions, System};
use faer::Mat;

/// A condensed model.
pub struct Condensed {
    /// Retained DOFs, in the order of `stiffness`'s rows: (node, component).
    pub retained: Vec<(usize, Dof)>,
    /// Dense condensed stiffness K*, row-major (n × n, n = `retained.len()`), symmetric.
    pub stiffness: Vec<f64>,
    /// Condensed load vectors f*, one per load case given to [`condense`].
    pub loads: Vec<Vec<f64>>,
    model: Model,
    system: System,
}

/// Condense `model` onto the translations of the `retained` nodes — and their rotations too,
/// for retained nodes that carry rotational DOFs (independent nodes of `123456` RBE2s), so a
/// rigid frame node keeps all six. The model's own supports stay (a free body is fine: then K*
/// is singular with its rigid modes, as it should be).
/// Retained nodes must not be supported already nor be RBE2 dependents; load cases must not
/// prescribe support values.
pub fn condense(
    model: &Model,
    retained: &[usize],
    loads: &[LoadCase],
    opts: SolverOptions,
) -> Result<Condensed, FemError> {
    condense_monitored(model, retained, loads, opts, None)
}

/// [`condense`] with a monitor for the iterative method: it hears the block solves of
/// K_CC⁻¹ [K_CR | f_C] as one solve of all its columns (so its fraction runs from 0 to 1 over
/// the whole condensation), and an error from it stops the condensation there
/// ([`FemError::Interrupted`]).
pub fn condense_monitored(
    model: &Model,
    retained: &[usize],
    loads: &[LoadCase],
    opts: SolverOptions,
    monitor: Option<IterationMonitor<'_>>,
) -> Result<Condensed, FemError> {
    let mut m = model.clone();
    let numbering = crate::fem::dofs::DofMap::new(model);
    for &n in retained {
        if model.supports.iter().any(|s| s.node == n) {
            return Err(FemError::InvalidModel(format!(
                "retained node {n} is already supported"
            )));
        }
        let fixed = if numbering.has_rotations(n) {
            DofSet::ALL
        } else {
            DofSet::TRANSLATIONS
        };
        m.fix(n, fixed);
    }
    if loads.iter().any(|l| !l.prescribed.is_empty()) {
        return Err(FemError::InvalidModel(
            "condense: load cases may not prescribe support values".into(),
        ));
    }
    let system = System::new(&m, opts)?;
    let dofs = system.dofs();
    let red = system.reduction();
    let nf = red.n_free;
    let rdofs: Vec<(usize, Dof)> = retained
        .iter()
        .flat_map(|&n| {
            let mut v = vec![(n, Dof::Ux), (n, Dof::Uy), (n, Dof::Uz)];
            if dofs.has_rotations(n) {
                v.extend([(n, Dof::Rx), (n, Dof::Ry), (n, Dof::Rz)]);
            }
            v
        })
        .collect();
    let nr = rdofs.len();
    // fixed index of each retained DOF, and the reverse map
    let mut col_of_fixed = vec![usize::MAX; red.n_fixed()];
    let mut wanted = vec![false; red.n_fixed()];
    for (j, &(n, d)) in rdofs.iter().enumerate() {
        let full = match d.index() {
            k @ 0..=2 => dofs.translation(n, k),
            k => dofs.rotation(n, k - 3).expect("listed only where present"),
        };
        match red.roles[full] {
            Role::Fixed(p) => {
                wanted[p] = true;
                col_of_fixed[p] = j;
            }
            _ => {
                return Err(FemError::InvalidModel(format!(
                    "retained node {n} is an RBE2 dependent"
                )))
            }
        }
    }
    let coupling = assembly::fixed_coupling(&m, dofs, red, system.elements(), &wanted);
    // K_CR as per-column sparse lists over free unknowns; K_RR dense
    let mut kcr: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nr];
    let mut k = vec![0.0; nr * nr];
    for (p, col) in &coupling {
        let j = col_of_fixed[*p];
        for (&mrow, &v) in col {
            if mrow < nf {
                kcr[j].push((mrow, v));
            } else if col_of_fixed[mrow - nf] != usize::MAX {
                k[col_of_fixed[mrow - nf] * nr + j] += v;
            }
        }
    }
    // The coupling comes out of hash maps; fix the summation order so that condensing the
    // same model twice gives bit-identical K* (a free body's K* is nearly singular, and
    // reordered round-off would show up as 1e-9 differences in its solutions).
    for col in &mut kcr {
        col.sort_unstable_by_key(|&(row, _)| row);
    }
    // loads: f_C = T_fᵀ f, f_R = T_Rᵀ f
    let mut f_c = Vec::with_capacity(loads.len());
    let mut f_r = Vec::with_capacity(loads.len());
    for lc in loads {
        let f = load_vector_full(&m, dofs, lc)?;
        let mut fr = vec![0.0; nr];
        for (d, &fd) in f.iter().enumerate() {
            if fd == 0.0 {
                continue;
            }
            for (mm, c) in red.row(d) {
                if mm >= nf && col_of_fixed[mm - nf] != usize::MAX {
                    fr[col_of_fixed[mm - nf]] += c * fd;
                }
            }
        }
        f_c.push(red.restrict(&f));
        f_r.push(fr);
    }
    // Y = K_CC⁻¹ [K_CR | f_C], column blocks of ≈ 64 M entries; then subtract K_RC·Y.
    let ncol = nr + loads.len();
    let block = (64_000_000 / nf.max(1)).clamp(1, ncol.max(1));
    let mut fl: Vec<Vec<f64>> = f_r.clone();
    let mut start = 0;
    while start < ncol {
        let end = (start + block).min(ncol);
        let mut y = Mat::<f64>::zeros(nf, end - start);
        for c in start..end {
            if c < nr {
                for &(r, v) in &kcr[c] {
                    y[(r, c - start)] = v;
                }
            } else {
                for (r, &v) in f_c[c - nr].iter().enumerate() {
                    y[(r, c - start)] = v;
                }
            }
        }
        let first = start;
        let of_all = |p: IterationProgress| match monitor {
            Some(m) => m(IterationProgress {
                column: first + p.column,
                columns: ncol,
                ..p
            }),
            None => Ok(()),
        };
        system.solve_reduced_monitored(y.as_mut(), Some(&of_all))?;
        for c in start..end {
            for (i, col) in kcr.iter().enumerate() {
                let s: f64 = col.iter().map(|&(r, v)| v * y[(r, c - start)]).sum();
                if c < nr {
                    k[i * nr + c] -= s;
                } else {
                    fl[c - nr][i] -= s;
                }
            }
        }
        start = end;
    }
    // symmetrize the round-off
    for p in 0..nr {
        for q in p + 1..nr {
            let s = 0.5 * (k[p * nr + q] + k[q * nr + p]);
            k[p * nr + q] = s;
            k[q * nr + p] = s;
        }
    }
    Ok(Condensed {
        retained: rdofs,
        stiffness: k,
        loads: fl,
        model: m,
        system,
    })
}

impl Condensed {
    /// Full solution of the original model for retained displacements `u_retained` (ordered as
    /// `retained`) under load case `load`.
    pub fn recover(&mut self, u_retained: &[f64], load: &LoadCase) -> Result<Solution, FemError> {
        let mut lc = load.clone();
        lc.prescribed.extend(
            self.retained
                .iter()
                .zip(u_retained)
                .map(|(&(n, d), &v)| (n, d, v)),
        );
        let mut s = self.system.solve(&self.model, &[lc])?;
        Ok(s.remove(0))
    }

    /// [`Self::recover`] for many (retained displacements, load case) pairs at once: one
    /// multi-column solve with the one factorization, much cheaper than one solve each.
    pub fn recover_many(
        &mut self,
        cases: &[(Vec<f64>, LoadCase)],
    ) -> Result<Vec<Solution>, FemError> {
        let lcs: Vec<LoadCase> = cases
            .iter()
            .map(|(u_retained, load)| {
                let mut lc = load.clone();
                lc.prescribed.extend(
                    self.retained
                        .iter()
                        .zip(u_retained)
                        .map(|(&(n, d), &v)| (n, d, v)),
                );
                lc
            })
            .collect();
        if lcs.is_empty() {
            return Ok(Vec::new());
        }
        self.system.solve(&self.model, &lcs)
    }
}
