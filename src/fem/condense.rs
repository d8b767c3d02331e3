//! Static (Guyan) condensation of a model onto retained nodes — exact for linear statics:
//!
//! ```text
//! K* = K_RR − K_RC K_CC⁻¹ K_CR,    f* = f_R − K_RC K_CC⁻¹ f_C
//! ```
//!
//! Depends on [`crate::fem::solve`], [`crate::fem::recover`], [`crate::fem::mesh`]. Computed
//! with the solver itself: the retained translations are made supports, so K_CC is the reduced
//! matrix; a unit prescribed value on retained DOF q gives, as support reactions, column q of K*;
//! a load case with retained DOFs held at zero gives reactions −f*. One factorization, one
//! multi-column solve. [`Condensed::recover`] re-solves with the retained displacements
//! prescribed to get the full field back.

use crate::fem::error::FemError;
use crate::fem::mesh::{Dof, DofSet, LoadCase, Model};
use crate::fem::recover;
use crate::fem::solve::{Solution, SolverOptions, System};

/// A condensed model.
pub struct Condensed {
    /// Retained DOFs, in the order of `stiffness`'s rows: (node, component).
    pub retained: Vec<(usize, Dof)>,
    /// Dense condensed stiffness K*, row-major (n × n, n = `retained.len()`).
    pub stiffness: Vec<f64>,
    /// Condensed load vectors f*, one per load case given to [`condense`].
    pub loads: Vec<Vec<f64>>,
    model: Model,
    system: System,
}

/// Condense `model` onto the translations of `retained` nodes. The model's own supports stay
/// (a body may also be free: then K* is singular, as it should be). Retained nodes must not be
/// supported or RBE2 dependents.
pub fn condense(
    model: &Model,
    retained: &[usize],
    loads: &[LoadCase],
    opts: SolverOptions,
) -> Result<Condensed, FemError> {
    let mut m = model.clone();
    for &n in retained {
        if model.supports.iter().any(|s| s.node == n) {
            return Err(FemError::InvalidModel(format!(
                "retained node {n} is already supported"
            )));
        }
        m.fix(n, DofSet::TRANSLATIONS);
    }
    let mut system = System::new(&m, opts)?;
    let rdofs: Vec<(usize, Dof)> = retained
        .iter()
        .flat_map(|&n| [(n, Dof::Ux), (n, Dof::Uy), (n, Dof::Uz)])
        .collect();
    let nr = rdofs.len();
    let mut cases: Vec<LoadCase> = rdofs
        .iter()
        .map(|&(n, d)| LoadCase {
            name: format!("unit {n} {}", d.label()),
            prescribed: vec![(n, d, 1.0)],
            ..LoadCase::default()
        })
        .collect();
    cases.extend(loads.iter().cloned());
    let sols = system.solve(&m, &cases)?;
    let column = |sol: &Solution, lc: &LoadCase| -> Result<Vec<f64>, FemError> {
        let r = recover::residual_forces(&m, &system, lc, sol)?;
        Ok(rdofs.iter().map(|&(n, d)| r[3 * n + d.index()]).collect())
    };
    let mut k = vec![0.0; nr * nr];
    for q in 0..nr {
        let col = column(&sols[q], &cases[q])?;
        for p in 0..nr {
            k[p * nr + q] = col[p];
        }
    }
    // symmetrize the round-off
    for p in 0..nr {
        for q in p + 1..nr {
            let s = 0.5 * (k[p * nr + q] + k[q * nr + p]);
            k[p * nr + q] = s;
            k[q * nr + p] = s;
        }
    }
    let mut fl = Vec::with_capacity(loads.len());
    for (i, lc) in loads.iter().enumerate() {
        let col = column(&sols[nr + i], lc)?;
        fl.push(col.into_iter().map(|v| -v).collect());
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
}
