//! Shape functions on reference elements, written from barycentric coordinates so they read like
//! the textbook (Zienkiewicz & Taylor vol. 1, §8.8, eqs. (8.38)–(8.40) for the quadratic
//! tetrahedron). A shape function never sees a mesh.
//!
//! Depends on: [`crate::fem::reference`] only (element kinds, the Tet10 edges). Reference
//! tetrahedron: L0 = 1 − ξ − η − ζ, L1 = ξ, L2 = η, L3 = ζ. Tet10 node order: corners 0‥3, then
//! midnodes of edges (0,1) (1,2) (2,0) (0,3) (1,3) (2,3) (VTK; drawn in
//! [`crate::fem::reference`]). Tri6: corners 0‥2, then (0,1) (1,2) (2,0).

use crate::fem::reference::{SolidKind, TET10_EDGES};

/// d L_k / d(ξ, η, ζ) of the barycentric coordinates.
const DL: [[f64; 3]; 4] = [
    [-1.0, -1.0, -1.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
];

/// Barycentric coordinates of a natural point.
fn bary(xi: [f64; 3]) -> [f64; 4] {
    [1.0 - xi[0] - xi[1] - xi[2], xi[0], xi[1], xi[2]]
}

/// Shape function values `n` and natural derivatives `dn` (dN_a/dξ_j) of a tet at `xi`.
/// Tet4: N_a = L_a. Tet10: corners N_a = L_a(2L_a − 1), midnode of edge (a, b): N = 4 L_a L_b.
pub fn tet(kind: SolidKind, xi: [f64; 3], n: &mut [f64], dn: &mut [[f64; 3]]) {
    let l = bary(xi);
    match kind {
        SolidKind::Tet4 => {
            n[..4].copy_from_slice(&l);
            dn[..4].copy_from_slice(&DL);
        }
        SolidKind::Tet10 => {
            for a in 0..4 {
                n[a] = l[a] * (2.0 * l[a] - 1.0);
                let f = 4.0 * l[a] - 1.0;
                dn[a] = [f * DL[a][0], f * DL[a][1], f * DL[a][2]];
            }
            for (k, &[a, b]) in TET10_EDGES.iter().enumerate() {
                n[4 + k] = 4.0 * l[a] * l[b];
                for j in 0..3 {
                    dn[4 + k][j] = 4.0 * (DL[a][j] * l[b] + l[a] * DL[b][j]);
                }
            }
        }
    }
}

/// Triangle shape functions (3 or 6 nodes) and natural derivatives at (s, t).
/// Tri3: N_a = L_a; Tri6: corners L_a(2L_a − 1), midnodes 4 L_a L_b.
pub fn tri(nodes: usize, st: [f64; 2], n: &mut [f64], dn: &mut [[f64; 2]]) {
    let l = [1.0 - st[0] - st[1], st[0], st[1]];
    let dl = [[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
    if nodes == 3 {
        n[..3].copy_from_slice(&l);
        dn[..3].copy_from_slice(&dl);
        return;
    }
    for a in 0..3 {
        n[a] = l[a] * (2.0 * l[a] - 1.0);
        let f = 4.0 * l[a] - 1.0;
        dn[a] = [f * dl[a][0], f * dl[a][1]];
    }
    for (k, (a, b)) in [(0, 1), (1, 2), (2, 0)].into_iter().enumerate() {
        n[3 + k] = 4.0 * l[a] * l[b];
        for j in 0..2 {
            dn[3 + k][j] = 4.0 * (dl[a][j] * l[b] + l[a] * dl[b][j]);
        }
    }
}
