//! RBE2 constraint equations, imposed exactly by master–slave elimination.
//!
//! Depends on: [`crate::fem::mesh`], [`crate::fem::dofs`] and [`crate::fem::error`]. For a dependent
//! node j of an RBE2 with independent node i and offset r = x_j − x_i (small rotations):
//!
//! ```text
//! u_j = u_i + θ × r,   i.e.  u_j,c = u_i,c + Σ_m (e_m × r)_c θ_m
//! ```
//!
//! with θ the independent node's rotation DOFs (`123456`; then also θ_j = θ_i where j has
//! rotations) or the spider's internal rotation θ = Σ_k φ_k e_k (`123`). These rows make up
//! T in u = T·u_r; nothing here is a penalty spring.

use crate::fem::dofs::DofMap;
use crate::fem::error::FemError;
use crate::fem::mesh::{Model, Rbe2Dofs};

/// One constraint row: dependent full DOF = Σ coef · full DOF (the right side may itself be
/// dependent on another RBE2; [`super::Reduction`] resolves chains).
#[derive(Clone, Debug)]
pub struct Equation {
    /// The dependent full DOF.
    pub dependent: usize,
    /// (full DOF, coefficient) terms.
    pub terms: Vec<(usize, f64)>,
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The constraint equations of every RBE2, from the current geometry. Errors if a node is
/// dependent in two RBE2s.
pub fn equations(model: &Model, dofs: &DofMap) -> Result<Vec<Equation>, FemError> {
    let mut owner = vec![usize::MAX; model.nodes.len()];
    let mut out = Vec::new();
    for (ri, r) in model.rbe2s.iter().enumerate() {
        let xi = model.nodes[r.independent];
        for &j in &r.dependents {
            if owner[j] != usize::MAX {
                return Err(FemError::InvalidModel(format!(
                    "node {j} is dependent in both rbe2 {} and rbe2 {}",
                    model.rbe2s[owner[j]].name, r.name
                )));
            }
            owner[j] = ri;
            let xj = model.nodes[j];
            let off = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
            // rotation unknowns: (full dof, axis)
            let rots: Vec<(usize, [f64; 3])> = match r.dofs {
                Rbe2Dofs::All => (0..3)
                    .map(|m| {
                        let mut e = [0.0; 3];
                        e[m] = 1.0;
                        (dofs.rotation(r.independent, m).expect("numbered"), e)
                    })
                    .collect(),
                Rbe2Dofs::Translations => {
                    let s = dofs.spiders[ri].as_ref().expect("numbered");
                    s.axes
                        .iter()
                        .enumerate()
                        .map(|(k, &e)| (s.base + k, e))
                        .collect()
                }
            };
            let arms: Vec<(usize, [f64; 3])> =
                rots.iter().map(|&(d, e)| (d, cross(e, off))).collect();
            for c in 0..3 {
                let mut terms = vec![(dofs.translation(r.independent, c), 1.0)];
                // zero arms are kept: the structure of T must not depend on the pose
                for &(d, a) in &arms {
                    terms.push((d, a[c]));
                }
                out.push(Equation {
                    dependent: dofs.translation(j, c),
                    terms,
                });
            }
            if r.dofs == Rbe2Dofs::All && dofs.has_rotations(j) {
                for c in 0..3 {
                    out.push(Equation {
                        dependent: dofs.rotation(j, c).expect("has rotations"),
                        terms: vec![(dofs.rotation(r.independent, c).expect("numbered"), 1.0)],
                    });
                }
            }
        }
    }
    Ok(out)
}
