//! Constraints as a master–slave reduction of the full DOF vector:
//!
//! ```text
//! u = T_f · u_r + T_p · u_p
//! ```
//!
//! u_r are the free unknowns, u_p the fixed DOFs' prescribed values (zero unless a load case
//! says otherwise), and T holds identities for free and fixed DOFs and the RBE2 rows for
//! dependent ones (the shape of scikit-fem's `condense` + `mpc`). The reduced system is
//! `T_fᵀ K T_f u_r = T_fᵀ (f − K T_p u_p)`.
//!
//! Depends on: [`crate::fem::mesh`], [`crate::fem::dofs`], [`crate::fem::error`]. The
//! submodules [`fixed`], [`rbe2`] build the pieces, [`restraint`] checks that every body is held.

pub mod fixed;
pub mod rbe2;
pub mod restraint;

use crate::fem::dofs::DofMap;
use crate::fem::error::FemError;
use crate::fem::mesh::Model;
use std::collections::HashMap;

/// Role of a full DOF.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Unknown number r of the reduced system.
    Free(usize),
    /// Fixed DOF number p.
    Fixed(usize),
    /// Follows other DOFs through an RBE2.
    Dependent,
    /// Referenced by nothing: no equation, value 0.
    Unused,
}

/// The reduction u = T·(u_r, u_p). Master space: `0..n_free` are the free unknowns,
/// `n_free..n_free + n_fixed` the fixed DOFs.
#[derive(Clone, Debug, PartialEq)]
pub struct Reduction {
    /// Role of each full DOF.
    pub roles: Vec<Role>,
    /// CSR row pointers of T (one row per full DOF).
    pub ptr: Vec<usize>,
    /// Master index of each entry.
    pub idx: Vec<usize>,
    /// Coefficient of each entry.
    pub coef: Vec<f64>,
    /// Number of free unknowns.
    pub n_free: usize,
    /// Full DOF of each free unknown.
    pub free_to_full: Vec<usize>,
    /// Full DOF of each fixed DOF.
    pub fixed_to_full: Vec<usize>,
}

impl Reduction {
    /// Build T for the model's current geometry.
    pub fn new(model: &Model, dofs: &DofMap) -> Result<Reduction, FemError> {
        let nf = dofs.n_full();
        let fixed = fixed::fixed_dofs(model, dofs)?;
        let eqs = rbe2::equations(model, dofs)?;
        let mut dep: HashMap<usize, Vec<(usize, f64)>> = HashMap::with_capacity(eqs.len());
        for e in eqs {
            if fixed[e.dependent] {
                let (n, c) = dofs.describe(e.dependent);
                return Err(FemError::InvalidModel(format!(
                    "node {} component {c} is both an RBE2 dependent and supported; support the \
                     independent node instead",
                    n.unwrap_or(usize::MAX)
                )));
            }
            dep.insert(e.dependent, e.terms);
        }
        let mut roles = vec![Role::Unused; nf];
        let mut free_to_full = Vec::new();
        let mut fixed_to_full = Vec::new();
        for (d, role) in roles.iter_mut().enumerate() {
            let used = match dofs.describe(d) {
                (Some(n), _) => dofs.is_used(n) || fixed[d],
                (None, _) => true,
            };
            *role = if dep.contains_key(&d) {
                Role::Dependent
            } else if fixed[d] {
                fixed_to_full.push(d);
                Role::Fixed(fixed_to_full.len() - 1)
            } else if used {
                free_to_full.push(d);
                Role::Free(free_to_full.len() - 1)
            } else {
                Role::Unused
            };
        }
        let n_free = free_to_full.len();
        // Resolve each dependent row into masters, following chains (an independent node that
        // is itself dependent elsewhere), with a depth guard against cycles.
        fn expand(
            d: usize,
            roles: &[Role],
            n_free: usize,
            dep: &HashMap<usize, Vec<(usize, f64)>>,
            memo: &mut HashMap<usize, Vec<(usize, f64)>>,
            depth: usize,
        ) -> Result<Vec<(usize, f64)>, FemError> {
            match roles[d] {
                Role::Free(r) => return Ok(vec![(r, 1.0)]),
                Role::Fixed(p) => return Ok(vec![(n_free + p, 1.0)]),
                Role::Unused => return Ok(Vec::new()),
                Role::Dependent => {}
            }
            if let Some(v) = memo.get(&d) {
                return Ok(v.clone());
            }
            if depth > 64 {
                return Err(FemError::InvalidModel(
                    "RBE2s form a cycle (a node depends on itself)".into(),
                ));
            }
            let mut acc: Vec<(usize, f64)> = Vec::new();
            for &(t, c) in &dep[&d] {
                for (m, cm) in expand(t, roles, n_free, dep, memo, depth + 1)? {
                    match acc.iter_mut().find(|(k, _)| *k == m) {
                        Some(e) => e.1 += c * cm,
                        None => acc.push((m, c * cm)),
                    }
                }
            }
            acc.sort_by_key(|e| e.0);
            memo.insert(d, acc.clone());
            Ok(acc)
        }
        let mut memo = HashMap::new();
        let mut ptr = Vec::with_capacity(nf + 1);
        let mut idx = Vec::with_capacity(nf);
        let mut coef = Vec::with_capacity(nf);
        ptr.push(0);
        for d in 0..nf {
            for (m, c) in expand(d, &roles, n_free, &dep, &mut memo, 0)? {
                idx.push(m);
                coef.push(c);
            }
            ptr.push(idx.len());
        }
        Ok(Reduction {
            roles,
            ptr,
            idx,
            coef,
            n_free,
            free_to_full,
            fixed_to_full,
        })
    }

    /// Number of fixed DOFs.
    pub fn n_fixed(&self) -> usize {
        self.fixed_to_full.len()
    }

    /// Row `d` of T: (master, coefficient) pairs.
    pub fn row(&self, d: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        (self.ptr[d]..self.ptr[d + 1]).map(move |k| (self.idx[k], self.coef[k]))
    }

    /// Whether row `d` is a single unit entry (a free or fixed DOF, not an RBE2 dependent).
    pub fn is_identity_row(&self, d: usize) -> bool {
        self.ptr[d + 1] - self.ptr[d] == 1 && self.coef[self.ptr[d]] == 1.0
    }

    /// Same structure (roles and the master pattern of T) as `other`: then the sparsity pattern
    /// and symbolic factorization built for one serve the other.
    pub fn same_structure(&self, other: &Reduction) -> bool {
        self.roles == other.roles && self.ptr == other.ptr && self.idx == other.idx
    }

    /// Full vector u = T·(u_r, u_p).
    pub fn expand(&self, u_r: &[f64], u_p: &[f64]) -> Vec<f64> {
        (0..self.roles.len())
            .map(|d| {
                self.row(d)
                    .map(|(m, c)| {
                        c * if m < self.n_free {
                            u_r[m]
                        } else {
                            u_p[m - self.n_free]
                        }
                    })
                    .sum()
            })
            .collect()
    }

    /// Reduced vector g_r = T_fᵀ g (the fixed part of the product is dropped).
    pub fn restrict(&self, g: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.n_free];
        for (d, &gd) in g.iter().enumerate() {
            if gd == 0.0 {
                continue;
            }
            for (m, c) in self.row(d) {
                if m < self.n_free {
                    out[m] += c * gd;
                }
            }
        }
        out
    }
}
