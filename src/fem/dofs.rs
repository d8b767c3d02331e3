//! Node → DOF numbering of the full (unconstrained) system.
//!
//! Depends on: [`crate::fem::mesh`] only. Layout of the full DOF vector:
//!
//! 1. three translations per node: node `n`, component `c` → `3n + c` (every node, used or not;
//!    nodes nothing references are marked unused and get no equation);
//! 2. three rotations for each node that is the independent node of a `123456` RBE2 (the only
//!    elements here with rotational DOFs), in node order;
//! 3. the internal rotation unknowns of each `123` RBE2 spider (0‥3 of them: as many as the
//!    dependents' geometry can sense, see [`crate::fem::mesh::Rbe2Dofs::Translations`]).

use crate::fem::mesh::{Model, Point, Rbe2Dofs};
use nalgebra::{Matrix3, SymmetricEigen};

/// Marker for "no rotational DOFs".
const NONE: usize = usize::MAX;

/// The internal rotation basis of a `123` spider.
#[derive(Clone, Debug, PartialEq)]
pub struct SpiderRotations {
    /// First full DOF index.
    pub base: usize,
    /// Unit rotation axes e_k; the spider's rotation is θ = Σ φ_k e_k.
    pub axes: Vec<Point>,
}

/// The full DOF numbering.
#[derive(Clone, Debug)]
pub struct DofMap {
    n_nodes: usize,
    rot_base: Vec<usize>,
    /// Per RBE2: its internal rotations (`None` for `123456` spiders).
    pub spiders: Vec<Option<SpiderRotations>>,
    n_full: usize,
    used: Vec<bool>,
}

/// Rotation axes a set of offsets r_j can sense: eigenvectors of Σ (|r|² I − r rᵀ) whose
/// eigenvalue is not negligible (all three unless the r_j are collinear or zero).
pub fn sensed_rotation_axes(offsets: &[Point]) -> Vec<Point> {
    let mut s = Matrix3::<f64>::zeros();
    let mut scale = 0.0;
    for r in offsets {
        let v = nalgebra::Vector3::new(r[0], r[1], r[2]);
        let r2 = v.norm_squared();
        scale += r2;
        s += Matrix3::identity() * r2 - v * v.transpose();
    }
    if scale == 0.0 {
        return Vec::new();
    }
    let eig = SymmetricEigen::new(s);
    let mut axes = Vec::new();
    for k in 0..3 {
        if eig.eigenvalues[k] > 1e-9 * scale {
            let e = eig.eigenvectors.column(k);
            axes.push([e[0], e[1], e[2]]);
        }
    }
    axes
}

impl DofMap {
    /// Number the DOFs of `model` (geometry enters only through the `123` spiders' axes).
    pub fn new(model: &Model) -> DofMap {
        let n = model.nodes.len();
        let mut used = vec![false; n];
        for b in &model.solids {
            for &i in &b.connectivity {
                used[i] = true;
            }
        }
        for r in &model.rods {
            used[r.nodes[0]] = true;
            used[r.nodes[1]] = true;
        }
        for s in &model.springs {
            used[s.node] = true;
            if let Some(o) = s.other {
                used[o] = true;
            }
        }
        let mut rot = vec![false; n];
        for r in &model.rbe2s {
            used[r.independent] = true;
            for &j in &r.dependents {
                used[j] = true;
            }
            if r.dofs == Rbe2Dofs::All {
                rot[r.independent] = true;
            }
        }
        let mut next = 3 * n;
        let mut rot_base = vec![NONE; n];
        for i in 0..n {
            if rot[i] {
                rot_base[i] = next;
                next += 3;
            }
        }
        let mut spiders = Vec::with_capacity(model.rbe2s.len());
        for r in &model.rbe2s {
            if r.dofs == Rbe2Dofs::Translations {
                let axes = sensed_rotation_axes(&spider_offsets(model, r));
                let base = next;
                next += axes.len();
                spiders.push(Some(SpiderRotations { base, axes }));
            } else {
                spiders.push(None);
            }
        }
        DofMap {
            n_nodes: n,
            rot_base,
            spiders,
            n_full: next,
            used,
        }
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.n_nodes
    }
    /// Length of the full DOF vector.
    pub fn n_full(&self) -> usize {
        self.n_full
    }
    /// Whether anything references node `n`.
    pub fn is_used(&self, n: usize) -> bool {
        self.used[n]
    }
    /// Full index of translation `c` (0‥2) of node `n`.
    pub fn translation(&self, n: usize, c: usize) -> usize {
        3 * n + c
    }
    /// Full index of rotation `c` (0‥2) of node `n`, if it has rotations.
    pub fn rotation(&self, n: usize, c: usize) -> Option<usize> {
        let b = self.rot_base[n];
        (b != NONE).then_some(b + c)
    }
    /// Whether node `n` carries rotational DOFs.
    pub fn has_rotations(&self, n: usize) -> bool {
        self.rot_base[n] != NONE
    }
    /// What a full DOF is: `(Some(node), component 0‥5)` or `(None, spider index)` for a
    /// spider rotation.
    pub fn describe(&self, dof: usize) -> (Option<usize>, usize) {
        if dof < 3 * self.n_nodes {
            return (Some(dof / 3), dof % 3);
        }
        if let Some(n) = self
            .rot_base
            .iter()
            .position(|&b| b != NONE && dof >= b && dof < b + 3)
        {
            return (Some(n), 3 + dof - self.rot_base[n]);
        }
        let s = self
            .spiders
            .iter()
            .position(|s| {
                s.as_ref()
                    .is_some_and(|s| dof >= s.base && dof < s.base + s.axes.len())
            })
            .unwrap_or(usize::MAX);
        (None, s)
    }
}

/// Offsets x_j − x_i of an RBE2's dependents from its independent node.
pub fn spider_offsets(model: &Model, r: &crate::fem::mesh::Rbe2) -> Vec<Point> {
    let xi = model.nodes[r.independent];
    r.dependents
        .iter()
        .map(|&j| {
            let xj = model.nodes[j];
            [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]]
        })
        .collect()
}
