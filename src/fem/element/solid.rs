//! Isoparametric Tet4 and Tet10 solids, isotropic linear elastic: stiffness, consistent body
//! force, strains at points, volume, Jacobians.
//!
//! Depends on: [`crate::fem::reference`], [`crate::fem::shape`], [`crate::fem::quadrature`],
//! [`crate::fem::material`], and on [`crate::fem::mesh`] for the point type and for the two
//! helpers at the end that gather an element's coordinates from a model.
//!
//! Stiffness K = ∫ Bᵀ D B dV (Zienkiewicz & Taylor vol. 1, eq. (6.9)), computed node pair by
//! node pair in the equivalent isotropic form (Hughes, *The Finite Element Method*, 2000, §2.9):
//! `K_ab[i][j] = ∫ (λ g_a,i g_b,j + μ g_a,j g_b,i + μ δ_ij g_a·g_b) dV`, with g_a = ∇N_a.
//! Quadrature: Tet4 one point (constant integrand, exact); Tet10 four points (degree 2, exact for
//! straight edges, where the integrand is quadratic; the usual rule for curved ones).
//! Body force f_a = ∫ N_a ρ a dV (ibid. eq. (6.10)), exact for straight elements with the
//! 4-point rule and, for curved Tet10s, with the degree-5 conical rule.

use crate::fem::material::Material;
use crate::fem::mesh::{Model, Point, SolidBlock};
use crate::fem::quadrature::{tet_1, tet_4, tet_conical, QPoint};
use crate::fem::reference::{SolidKind, TET10_EDGES};
use crate::fem::shape;

/// Largest node count of a solid element.
pub const MAX_NODES: usize = 10;

/// Shape-function gradients and Jacobian determinant at one natural point.
#[derive(Clone, Copy, Debug)]
pub struct PointGeometry {
    /// Shape function values.
    pub n: [f64; MAX_NODES],
    /// ∇N_a in model coordinates.
    pub grad: [[f64; 3]; MAX_NODES],
    /// det ∂x/∂ξ.
    pub det: f64,
}

/// Shape functions, model-space gradients and det J of an element at `xi`.
/// J_ij = Σ_a x_a,i ∂N_a/∂ξ_j; ∇N_a = J⁻ᵀ ∂N_a/∂ξ.
pub fn point_geometry(kind: SolidKind, x: &[Point], xi: [f64; 3]) -> PointGeometry {
    let nn = kind.nodes_per_element();
    let mut n = [0.0; MAX_NODES];
    let mut dn = [[0.0; 3]; MAX_NODES];
    shape::tet(kind, xi, &mut n, &mut dn);
    let mut j = [[0.0; 3]; 3];
    for a in 0..nn {
        for r in 0..3 {
            for c in 0..3 {
                j[r][c] += x[a][r] * dn[a][c];
            }
        }
    }
    let det = j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1])
        - j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0])
        + j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0]);
    // inverse via the adjugate; grad_a = J^{-T} dn_a, i.e. grad_a[i] = Σ_j inv[j][i] dn_a[j]
    let inv_det = 1.0 / det;
    let inv = [
        [
            (j[1][1] * j[2][2] - j[1][2] * j[2][1]) * inv_det,
            (j[0][2] * j[2][1] - j[0][1] * j[2][2]) * inv_det,
            (j[0][1] * j[1][2] - j[0][2] * j[1][1]) * inv_det,
        ],
        [
            (j[1][2] * j[2][0] - j[1][0] * j[2][2]) * inv_det,
            (j[0][0] * j[2][2] - j[0][2] * j[2][0]) * inv_det,
            (j[0][2] * j[1][0] - j[0][0] * j[1][2]) * inv_det,
        ],
        [
            (j[1][0] * j[2][1] - j[1][1] * j[2][0]) * inv_det,
            (j[0][1] * j[2][0] - j[0][0] * j[2][1]) * inv_det,
            (j[0][0] * j[1][1] - j[0][1] * j[1][0]) * inv_det,
        ],
    ];
    let mut grad = [[0.0; 3]; MAX_NODES];
    for a in 0..nn {
        for i in 0..3 {
            grad[a][i] = inv[0][i] * dn[a][0] + inv[1][i] * dn[a][1] + inv[2][i] * dn[a][2];
        }
    }
    PointGeometry { n, grad, det }
}

/// The stiffness quadrature rule of a kind.
pub fn stiffness_rule(kind: SolidKind) -> Vec<QPoint<3>> {
    match kind {
        SolidKind::Tet4 => tet_1(),
        SolidKind::Tet10 => tet_4(),
    }
}

/// Whether a Tet10's midnodes sit at their edge midpoints (to 1e-9 of the edge length);
/// Tet4s are always straight.
pub fn is_straight(kind: SolidKind, x: &[Point]) -> bool {
    if kind == SolidKind::Tet4 {
        return true;
    }
    TET10_EDGES.iter().enumerate().all(|(k, &[a, b])| {
        let len2: f64 = (0..3).map(|i| (x[a][i] - x[b][i]).powi(2)).sum();
        let off2: f64 = (0..3)
            .map(|i| (x[4 + k][i] - 0.5 * (x[a][i] + x[b][i])).powi(2))
            .sum();
        off2 <= 1e-18 * len2
    })
}

/// Rule that integrates N·det J exactly: 4 points for straight elements, conical degree 5 for
/// curved Tet10s.
fn load_rule(kind: SolidKind, x: &[Point]) -> Vec<QPoint<3>> {
    if is_straight(kind, x) {
        tet_4()
    } else {
        tet_conical(4)
    }
}

/// Six times the signed volume of the corner tetrahedron, det[x₁ − x₀, x₂ − x₀, x₃ − x₀] (the
/// differences as columns): negative for corners numbered the wrong way round. Expanded along the
/// first row in the same order as det J in [`point_geometry`], so for a Tet4 the two agree to the
/// last bit.
pub fn corner_det(x: &[Point]) -> f64 {
    let a = [x[1][0] - x[0][0], x[1][1] - x[0][1], x[1][2] - x[0][2]];
    let b = [x[2][0] - x[0][0], x[2][1] - x[0][1], x[2][2] - x[0][2]];
    let c = [x[3][0] - x[0][0], x[3][1] - x[0][1], x[3][2] - x[0][2]];
    a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1])
        + c[0] * (a[1] * b[2] - a[2] * b[1])
}

/// Signed volume of the corner tetrahedron, [`corner_det`] / 6 (the volume of a straight-sided
/// element; negative when inverted).
pub fn corner_volume(x: &[Point]) -> f64 {
    corner_det(x) / 6.0
}

/// Element stiffness, row-major `(3n) × (3n)` into `k` (DOF order: node a, component i → 3a + i).
/// Returns the smallest of det J at the quadrature points and the corner tetrahedron's
/// [`corner_det`] (≤ 0 means an inverted or misnumbered element).
pub fn stiffness(kind: SolidKind, x: &[Point], mat: &Material, k: &mut [f64]) -> f64 {
    let nn = kind.nodes_per_element();
    let nd = 3 * nn;
    k[..nd * nd].fill(0.0);
    let (lam, mu) = (mat.lambda(), mat.mu());
    let mut min_det = corner_det(x);
    for q in stiffness_rule(kind) {
        let g = point_geometry(kind, x, q.xi);
        min_det = min_det.min(g.det);
        let w = q.w * g.det;
        for a in 0..nn {
            let ga = g.grad[a];
            for b in 0..nn {
                let gb = g.grad[b];
                let dot = ga[0] * gb[0] + ga[1] * gb[1] + ga[2] * gb[2];
                for i in 0..3 {
                    let row = (3 * a + i) * nd + 3 * b;
                    for j in 0..3 {
                        let mut v = lam * ga[i] * gb[j] + mu * ga[j] * gb[i];
                        if i == j {
                            v += mu * dot;
                        }
                        k[row + j] += w * v;
                    }
                }
            }
        }
    }
    min_det
}

/// Consistent body-force vector f_a = ∫ N_a b dV for a uniform body force `b` (N/mm³, e.g. ρ·g),
/// added into `f` (length 3n).
pub fn body_force(kind: SolidKind, x: &[Point], b: Point, f: &mut [f64]) {
    let nn = kind.nodes_per_element();
    for q in load_rule(kind, x) {
        let g = point_geometry(kind, x, q.xi);
        let w = q.w * g.det;
        for a in 0..nn {
            for i in 0..3 {
                f[3 * a + i] += w * g.n[a] * b[i];
            }
        }
    }
}

/// Element volume ∫ dV (exact for straight elements and for curved Tet10s).
pub fn volume(kind: SolidKind, x: &[Point]) -> f64 {
    load_rule(kind, x)
        .iter()
        .map(|q| q.w * point_geometry(kind, x, q.xi).det)
        .sum()
}

/// Strain (Voigt, engineering shear) at natural point `xi` from element displacements `u`
/// (length 3n): ε = B u.
pub fn strain_at(kind: SolidKind, x: &[Point], u: &[f64], xi: [f64; 3]) -> [f64; 6] {
    let g = point_geometry(kind, x, xi);
    let mut e = [0.0; 6];
    for a in 0..kind.nodes_per_element() {
        let (gx, gy, gz) = (g.grad[a][0], g.grad[a][1], g.grad[a][2]);
        let (ux, uy, uz) = (u[3 * a], u[3 * a + 1], u[3 * a + 2]);
        e[0] += gx * ux;
        e[1] += gy * uy;
        e[2] += gz * uz;
        e[3] += gy * ux + gx * uy;
        e[4] += gz * uy + gy * uz;
        e[5] += gz * ux + gx * uz;
    }
    e
}

/// Node coordinates of element `e` of `block`, gathered into a fixed array.
pub fn element_coords(model: &Model, block: &SolidBlock, e: usize) -> [Point; MAX_NODES] {
    let mut x = [[0.0; 3]; MAX_NODES];
    for (k, &n) in block.element(e).iter().enumerate() {
        x[k] = model.nodes[n];
    }
    x
}

/// Volume of a block, mm³.
pub fn block_volume(model: &Model, block: &SolidBlock) -> f64 {
    (0..block.len())
        .map(|e| volume(block.kind, &element_coords(model, block, e)))
        .sum()
}
