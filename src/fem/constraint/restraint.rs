//! Structural check that every connected body is held: no rigid-body mode may survive the
//! supports (and grounded springs). Runs before any factorization so that an unsupported body is
//! reported by name ([`FemError::Unrestrained`]) instead of as an anonymous zero pivot.
//!
//! Depends on: [`crate::fem::mesh`], [`crate::fem::dofs`] and [`crate::fem::error`]. Method: bodies
//! are the connected components of the node graph (solid elements, enabled rods, springs, RBE2s).
//! For a body with centroid c and size ℓ, rigid motions are u(x) = a + (ψ/ℓ) × (x − c). Each fixed
//! translation (node p, axis k) imposes e_kᵀ[I | −[(x_p − c)/ℓ]×]·(a, ψ) = 0, a fixed rotation
//! e_kᵀ[0 | I]. Only motions that move some DOF count (a line of nodes cannot spin about itself),
//! so the check works in the range of the body's Gram matrix Σ R_pᵀ R_p.

use crate::fem::dofs::DofMap;
use crate::fem::error::FemError;
use crate::fem::mesh::Model;
use nalgebra::{DMatrix, Matrix6, SymmetricEigen};

fn find(p: &mut [usize], mut i: usize) -> usize {
    while p[i] != i {
        p[i] = p[p[i]];
        i = p[i];
    }
    i
}

fn union(p: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(p, a), find(p, b));
    if ra != rb {
        p[ra.max(rb)] = ra.min(rb);
    }
}

/// The 3×6 rigid-motion map of a translation at offset `y` (scaled): [I | −[y]×].
fn rigid_rows(y: [f64; 3]) -> [[f64; 6]; 3] {
    [
        [1.0, 0.0, 0.0, 0.0, y[2], -y[1]],
        [0.0, 1.0, 0.0, -y[2], 0.0, y[0]],
        [0.0, 0.0, 1.0, y[1], -y[0], 0.0],
    ]
}

/// Check every body; `Err(Unrestrained)` names the first free body found and its free modes.
pub fn check(model: &Model, dofs: &DofMap) -> Result<(), FemError> {
    let n = model.nodes.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for b in &model.solids {
        for el in b.elements() {
            for &k in &el[1..] {
                union(&mut parent, el[0], k);
            }
        }
    }
    for r in model.rods.iter().filter(|r| r.enabled) {
        union(&mut parent, r.nodes[0], r.nodes[1]);
    }
    for s in &model.springs {
        if let Some(o) = s.other {
            union(&mut parent, s.node, o);
        }
    }
    for r in &model.rbe2s {
        for &j in &r.dependents {
            union(&mut parent, r.independent, j);
        }
    }
    let mut comps: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for i in 0..n {
        if dofs.is_used(i) {
            let root = find(&mut parent, i);
            comps.entry(root).or_default().push(i);
        }
    }
    let mut fixed_at: Vec<u8> = vec![0; n];
    for s in &model.supports {
        fixed_at[s.node] |= s.dofs.0;
    }
    for s in &model.springs {
        if s.other.is_none() {
            for k in 0..3 {
                if s.stiffness[k] > 0.0 {
                    fixed_at[s.node] |= 1 << k;
                }
            }
        }
    }
    for nodes in comps.values() {
        let m = nodes.len() as f64;
        let mut c = [0.0; 3];
        for &i in nodes {
            for k in 0..3 {
                c[k] += model.nodes[i][k] / m;
            }
        }
        let mut l2 = 0.0;
        for &i in nodes {
            l2 += (0..3)
                .map(|k| (model.nodes[i][k] - c[k]).powi(2))
                .sum::<f64>()
                / m;
        }
        let ell = if l2 > 0.0 { l2.sqrt() } else { 1.0 };
        let y = |i: usize| {
            let p = model.nodes[i];
            [
                (p[0] - c[0]) / ell,
                (p[1] - c[1]) / ell,
                (p[2] - c[2]) / ell,
            ]
        };
        let mut gram = Matrix6::<f64>::zeros();
        let mut rows: Vec<[f64; 6]> = Vec::new();
        for &i in nodes {
            let rr = rigid_rows(y(i));
            for (k, row) in rr.iter().enumerate() {
                let v = nalgebra::Vector6::from_row_slice(row);
                gram += v * v.transpose();
                if fixed_at[i] & (1 << k) != 0 {
                    rows.push(*row);
                }
            }
            if dofs.has_rotations(i) {
                for k in 0..3 {
                    let mut row = [0.0; 6];
                    row[3 + k] = 1.0;
                    let v = nalgebra::Vector6::from_row_slice(&row);
                    gram += v * v.transpose();
                    if fixed_at[i] & (1 << (3 + k)) != 0 {
                        rows.push(row);
                    }
                }
            }
        }
        // Spider rotations of 123 RBE2s are internal: they do not move with a rigid mode's
        // DOFs in a way supports could see, so they add nothing here.
        let ge = SymmetricEigen::new(gram);
        let gmax = ge.eigenvalues.max();
        let basis: Vec<usize> = (0..6)
            .filter(|&k| ge.eigenvalues[k] > 1e-9 * gmax)
            .collect();
        let q = DMatrix::from_fn(6, basis.len(), |r, cidx| ge.eigenvectors[(r, basis[cidx])]);
        let a = DMatrix::from_fn(rows.len(), 6, |r, cc| rows[r][cc]);
        let b = &a * &q;
        let btb = b.transpose() * &b;
        let be = SymmetricEigen::new(btb);
        let bmax = be.eigenvalues.iter().cloned().fold(0.0, f64::max);
        let mut modes = Vec::new();
        for k in 0..basis.len() {
            if be.eigenvalues[k] <= 1e-10 * bmax.max(1.0) {
                let v = &q * be.eigenvectors.column(k);
                modes.push(describe_mode(&v, c, ell));
            }
        }
        if !modes.is_empty() {
            let mut mask = vec![false; n];
            for &i in nodes {
                mask[i] = true;
            }
            let mut owners = model.owners_of_nodes(&mask);
            if owners.is_empty() {
                owners.push(format!("node {}", nodes[0]));
            }
            return Err(FemError::Unrestrained {
                owners,
                first_node: nodes[0],
                modes,
            });
        }
    }
    Ok(())
}

fn describe_mode(v: &nalgebra::DVector<f64>, c: [f64; 3], ell: f64) -> String {
    let a = [v[0], v[1], v[2]];
    let w = [v[3] / ell, v[4] / ell, v[5] / ell];
    let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let nw2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    let nw = nw2.sqrt();
    if nw * ell < 1e-6 * na {
        return format!(
            "translation along ({:.3}, {:.3}, {:.3})",
            a[0] / na,
            a[1] / na,
            a[2] / na
        );
    }
    // u = a + ω × (x − c): the screw axis passes through c + ω × a / |ω|².
    let p = [
        c[0] + (w[1] * a[2] - w[2] * a[1]) / nw2,
        c[1] + (w[2] * a[0] - w[0] * a[2]) / nw2,
        c[2] + (w[0] * a[1] - w[1] * a[0]) / nw2,
    ];
    format!(
        "rotation about ({:.3}, {:.3}, {:.3}) through ({:.2}, {:.2}, {:.2})",
        w[0] / nw,
        w[1] / nw,
        w[2] / nw,
        p[0],
        p[1],
        p[2]
    )
}
