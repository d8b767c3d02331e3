//! Consistent nodal forces of a surface traction on Tri3/Tri6 boundary faces:
//! f_a = ∫_face N_a t(x) dA (Zienkiewicz & Taylor vol. 1, eq. (6.10), surface term), with the
//! 7-point degree-5 triangle rule (exact for a quadratic traction on a straight Tri6 face).
//!
//! Depends on: [`crate::fem::shape`], [`crate::fem::quadrature`] and [`crate::fem::mesh`] (its
//! types). [`traction_loads`] reads the faces' node coordinates from a model.

use crate::fem::mesh::{Face, Model, NodalLoad, Point};
use crate::fem::quadrature::tri_7;
use crate::fem::shape;

/// Nodal forces of traction `t(x)` (N/mm²) on one face with node coordinates `x` (3 or 6),
/// added into `f` (3 per node).
pub fn face_forces(x: &[Point], t: &dyn Fn(Point) -> Point, f: &mut [f64]) {
    let nn = x.len();
    let mut n = [0.0; 6];
    let mut dn = [[0.0; 2]; 6];
    for q in tri_7() {
        shape::tri(nn, q.xi, &mut n, &mut dn);
        let mut p = [0.0; 3];
        let mut ds = [0.0; 3];
        let mut dt = [0.0; 3];
        for a in 0..nn {
            for k in 0..3 {
                p[k] += n[a] * x[a][k];
                ds[k] += dn[a][0] * x[a][k];
                dt[k] += dn[a][1] * x[a][k];
            }
        }
        let c = [
            ds[1] * dt[2] - ds[2] * dt[1],
            ds[2] * dt[0] - ds[0] * dt[2],
            ds[0] * dt[1] - ds[1] * dt[0],
        ];
        let jac = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        let tv = t(p);
        for a in 0..nn {
            for k in 0..3 {
                f[3 * a + k] += q.w * jac * n[a] * tv[k];
            }
        }
    }
}

/// Nodal loads of traction `t(x)` over `faces` (merged per node).
pub fn traction_loads(model: &Model, faces: &[Face], t: &dyn Fn(Point) -> Point) -> Vec<NodalLoad> {
    let mut acc: std::collections::BTreeMap<usize, Point> = Default::default();
    for face in faces {
        let x: Vec<Point> = face.nodes.iter().map(|&i| model.nodes[i]).collect();
        let mut f = vec![0.0; 3 * x.len()];
        face_forces(&x, t, &mut f);
        for (a, &node) in face.nodes.iter().enumerate() {
            let e = acc.entry(node).or_insert([0.0; 3]);
            for k in 0..3 {
                e[k] += f[3 * a + k];
            }
        }
    }
    acc.into_iter()
        .map(|(node, force)| NodalLoad {
            node,
            force,
            moment: [0.0; 3],
        })
        .collect()
}
