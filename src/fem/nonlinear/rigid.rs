//! RBE2 spiders as exact rigid links under large rotation: each spider carries a rotation
//! matrix R (a `123456` spider its independent node's, a `123` spider its own), the dependents
//! sit exactly at x_j = x_i + R (X_j − X_i), and a Newton step perturbs R by a spin,
//! R ← exp([δθ]×) R.
//!
//! Depends on: [`crate::fem::mesh`], [`crate::fem::dofs`], [`crate::fem::constraint`] and
//! [`crate::fem::assembly`] (to scatter the constraint's own stiffness through the current
//! reduction). No linearisation is kept: the positions are the nonlinear map itself, and the
//! Newton tangent of the map is the linear RBE2 reduction built on the *current* geometry —
//! u̇_j = u̇_i + δθ × (x_j − x_i), the rows [`crate::fem::constraint::rbe2`] writes for any
//! geometry — plus the map's second derivative contracted with the force the constraint
//! carries (Crisfield, *Non-linear Finite Element Analysis of Solids and Structures* vol. 2,
//! 1997, §17.2, for the spin update):
//!
//! ```text
//! ∂²x_j/∂θ_a∂θ_b |_{δθ=0} = ½ (E_a E_b + E_b E_a) o_j,  E_a = [e_a]×,  o_j = x_j − x_i
//! K_σ = Σ_j [ ½ (o_j r_jᵀ + r_j o_jᵀ) − (r_j·o_j) I ]     (r_j: residual force at dependent j)
//! ```
//!
//! projected on the spider's rotation axes. A dependent whose independent node is itself a
//! dependent (a chain) adds one such term for every link it hangs from. Spin increments make the
//! tangent exact at every iterate, so Newton keeps its quadratic convergence at any rotation.

use std::collections::HashMap;

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::fem::assembly::{scatter, Pattern};
use crate::fem::constraint::{Reduction, Role};
use crate::fem::dofs::DofMap;
use crate::fem::mesh::{Model, Point, Rbe2Dofs};

/// The rotation state of every spider and the dependency structure of the RBE2s.
#[derive(Clone, Debug)]
pub struct RigidLinks {
    /// The RBE2 each dependent node belongs to.
    owner: Vec<Option<usize>>,
    /// Rotation of each node with rotational DOFs that is not itself a rotation dependent.
    node_rotation: HashMap<usize, Matrix3<f64>>,
    /// Rotation of each `123` spider (identity for `123456` ones, which use their node's).
    spider_rotation: Vec<Matrix3<f64>>,
}

impl RigidLinks {
    /// Every spider at its reference orientation.
    pub fn new(model: &Model, dofs: &DofMap) -> RigidLinks {
        let mut owner = vec![None; model.nodes.len()];
        for (s, r) in model.rbe2s.iter().enumerate() {
            for &j in &r.dependents {
                owner[j] = Some(s);
            }
        }
        let node_rotation = (0..model.nodes.len())
            .filter(|&n| dofs.has_rotations(n))
            .map(|n| (n, Matrix3::identity()))
            .collect();
        RigidLinks {
            owner,
            node_rotation,
            spider_rotation: vec![Matrix3::identity(); model.rbe2s.len()],
        }
    }

    /// The rotation of node `n` (its own, or — for a rotation dependent of a `123456` spider —
    /// its independent node's).
    fn rotation_of_node(&self, model: &Model, n: usize) -> Matrix3<f64> {
        let mut node = n;
        for _ in 0..64 {
            match self.owner[node] {
                Some(s)
                    if model.rbe2s[s].dofs == Rbe2Dofs::All
                        && self.node_rotation.contains_key(&node) =>
                {
                    node = model.rbe2s[s].independent
                }
                _ => break,
            }
        }
        self.node_rotation
            .get(&node)
            .copied()
            .unwrap_or_else(Matrix3::identity)
    }

    /// The rotation a spider applies to its offsets.
    fn spider(&self, model: &Model, s: usize) -> Matrix3<f64> {
        let r = &model.rbe2s[s];
        match r.dofs {
            Rbe2Dofs::All => self.rotation_of_node(model, r.independent),
            Rbe2Dofs::Translations => self.spider_rotation[s],
        }
    }

    /// Sets the translations of every dependent in `u` (full vector, translations `3n + c`)
    /// from the independent nodes' and the spiders' rotations: x_j = x_i + R (X_j − X_i).
    pub fn place_dependents(&self, model: &Model, u: &mut [f64]) {
        let mut done = vec![false; model.nodes.len()];
        for n in 0..model.nodes.len() {
            if self.owner[n].is_some() {
                self.place(model, n, u, &mut done, 0);
            }
        }
    }

    fn place(&self, model: &Model, n: usize, u: &mut [f64], done: &mut [bool], depth: usize) {
        let Some(s) = self.owner[n] else { return };
        if done[n] || depth > 64 {
            return;
        }
        let i = model.rbe2s[s].independent;
        self.place(model, i, u, done, depth + 1);
        let r = self.spider(model, s);
        let (xi, xj) = (model.nodes[i], model.nodes[n]);
        let o = Vector3::new(xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]);
        // u_j = u_i + (R − I) o: displacements, not positions, so that no digit is lost to
        // the size of the coordinates (an absolute position of 100 mm would leave the
        // dependents' displacements only 1e-14 mm exact, a residual floor of ~1e-11 N).
        let moved = r * o - o;
        for c in 0..3 {
            u[3 * n + c] = u[3 * i + c] + moved[c];
        }
        done[n] = true;
    }

    /// Applies a Newton increment: `delta` is the full increment T·δq of the current reduction
    /// (translations of masters, spins of nodes with rotations, spider rotation coordinates on
    /// the current axes of `dofs`). Translations of free DOFs are added to `u`; rotations are
    /// composed, R ← exp([δθ]×) R; the dependents are then placed exactly.
    pub fn apply_increment(
        &mut self,
        model: &Model,
        dofs: &DofMap,
        red: &Reduction,
        delta: &[f64],
        u: &mut [f64],
    ) {
        for n in 0..model.nodes.len() {
            for c in 0..3 {
                let d = dofs.translation(n, c);
                if let Role::Free(_) = red.roles[d] {
                    u[d] += delta[d];
                }
            }
        }
        let nodes: Vec<usize> = self.node_rotation.keys().copied().collect();
        for n in nodes {
            let b = dofs.rotation(n, 0).expect("a node with rotations");
            if red.roles[b..b + 3].contains(&Role::Dependent) {
                continue;
            }
            let spin = Vector3::new(delta[b], delta[b + 1], delta[b + 2]);
            let r = self.node_rotation.get_mut(&n).expect("listed");
            *r = exp_spin(spin) * *r;
        }
        for (s, sp) in dofs.spiders.iter().enumerate() {
            let Some(sp) = sp else { continue };
            let mut spin = Vector3::zeros();
            for (k, a) in sp.axes.iter().enumerate() {
                spin += Vector3::from(*a) * delta[sp.base + k];
            }
            self.spider_rotation[s] = exp_spin(spin) * self.spider_rotation[s];
        }
        self.place_dependents(model, u);
    }

    /// Writes every rotation into `u` as its rotation vector (nodes with rotations: 3
    /// components; `123` spiders: the components along the reference axes of `dofs`).
    pub fn write_rotations(&self, model: &Model, dofs: &DofMap, u: &mut [f64]) {
        for n in 0..model.nodes.len() {
            if let Some(b) = dofs.rotation(n, 0) {
                let v = rotation_vector(&self.rotation_of_node(model, n));
                u[b..b + 3].copy_from_slice(&[v.x, v.y, v.z]);
            }
        }
        for (s, sp) in dofs.spiders.iter().enumerate() {
            let Some(sp) = sp else { continue };
            let v = rotation_vector(&self.spider_rotation[s]);
            for (k, a) in sp.axes.iter().enumerate() {
                u[sp.base + k] = v.dot(&Vector3::from(*a));
            }
        }
    }

    /// Adds the constraint stiffness K_σ (module doc) of every spider to the reduced values,
    /// from the full residual `r` (internal minus external force) at the dependents, on the
    /// current geometry `current` (nodes at their current positions).
    pub fn add_constraint_stiffness(
        &self,
        current: &Model,
        dofs: &DofMap,
        red: &Reduction,
        pat: &Pattern,
        r: &[f64],
        values: &mut [f64],
    ) {
        let mut h = vec![Matrix3::<f64>::zeros(); current.rbe2s.len()];
        for j in 0..current.nodes.len() {
            if self.owner[j].is_none() {
                continue;
            }
            let force = Vector3::new(r[3 * j], r[3 * j + 1], r[3 * j + 2]);
            if force == Vector3::zeros() {
                continue;
            }
            let mut n = j;
            for _ in 0..64 {
                let Some(s) = self.owner[n] else { break };
                let i = current.rbe2s[s].independent;
                let (xi, xn) = (current.nodes[i], current.nodes[n]);
                let o = Vector3::new(xn[0] - xi[0], xn[1] - xi[1], xn[2] - xi[2]);
                h[s] += 0.5 * (o * force.transpose() + force * o.transpose())
                    - Matrix3::identity() * force.dot(&o);
                n = i;
            }
        }
        let mut eds = Vec::new();
        let mut k = Vec::new();
        for (s, hs) in h.iter().enumerate() {
            if *hs == Matrix3::zeros() {
                continue;
            }
            let rbe2 = &current.rbe2s[s];
            let axes: Vec<(usize, Vector3<f64>)> = match (rbe2.dofs, &dofs.spiders[s]) {
                (Rbe2Dofs::All, _) => (0..3)
                    .map(|c| {
                        let d = dofs.rotation(rbe2.independent, c).expect("numbered");
                        (d, Vector3::ith(c, 1.0))
                    })
                    .collect(),
                (Rbe2Dofs::Translations, Some(sp)) => sp
                    .axes
                    .iter()
                    .enumerate()
                    .map(|(q, a)| (sp.base + q, Vector3::from(*a)))
                    .collect(),
                (Rbe2Dofs::Translations, None) => Vec::new(),
            };
            let m = axes.len();
            if m == 0 {
                continue;
            }
            eds.clear();
            eds.extend(axes.iter().map(|&(d, _)| d));
            k.clear();
            for (_, a) in &axes {
                for (_, b) in &axes {
                    k.push(a.dot(&(hs * b)));
                }
            }
            scatter(red, pat, &eds, m, &k, values);
        }
    }
}

/// exp([θ]×), Rodrigues' formula.
pub fn exp_spin(theta: Vector3<f64>) -> Matrix3<f64> {
    Rotation3::new(theta).into_inner()
}

/// The rotation vector of a rotation matrix (angle ≤ π).
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    Rotation3::from_matrix_unchecked(*r).scaled_axis()
}

/// The current position of every node: reference plus the translations of `u`.
pub fn current_positions(model: &Model, u: &[f64]) -> Vec<Point> {
    model
        .nodes
        .iter()
        .enumerate()
        .map(|(n, x)| [x[0] + u[3 * n], x[1] + u[3 * n + 1], x[2] + u[3 * n + 2]])
        .collect()
}
