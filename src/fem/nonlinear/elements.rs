//! Total-Lagrangian element kernels for large rotations with small strains: the St Venant–Kirchhoff
//! Tet4/Tet10 solid and the Green–Lagrange rod, each giving its internal force vector and its
//! consistent tangent (material plus geometric stiffness) from the reference coordinates and the
//! current displacements.
//!
//! Depends on: [`crate::fem::element`] (shape-function gradients on the reference element,
//! quadrature rule, rod stiffness), [`crate::fem::material`], [`crate::fem::mesh`] (point and
//! section types) and [`crate::fem::reference`].
//!
//! Solid (Bonet & Wood, *Nonlinear Continuum Mechanics for Finite Element Analysis*, 2nd ed.
//! 2008, §§8.3–8.6, written here in reference gradients g_a = ∇_X N_a):
//!
//! ```text
//! F = I + Σ_a u_a ⊗ g_a,   E = ½(FᵀF − I),   S = λ tr(E) I + 2μ E          (St Venant–Kirchhoff)
//! f_a,i      = ∫ (F S g_a)_i dV₀
//! K_ab,ij    = ∫ [ λ p_a,i p_b,j + μ ( b_ij (g_a·g_b) + p_b,i p_a,j ) + δ_ij (g_a·S g_b) ] dV₀
//! ```
//!
//! with p_a = F g_a and b = F Fᵀ. At F = I, S = 0 this is the linear stiffness of
//! [`crate::fem::element::solid::stiffness`] term by term. Quadrature: the same rule as the
//! linear stiffness (4 points for Tet10), so that a small load gives the linear answer.
//!
//! Rod: with reference length L = |X₂ − X₁|, current chord d = x₂ − x₁ and k = EA/L_s (L_s the
//! section's stiffness length, as in the linear rod), the Green–Lagrange elongation
//! e = (d·d − L²)/(2L) stores the energy ½ k e²; then f₂ = −f₁ = (k e / L) d and
//!
//! ```text
//! K₂₂ = (k/L²) d dᵀ + (k e / L) I,   K = [ K₂₂ −K₂₂ ; −K₂₂ K₂₂ ]
//! ```
//!
//! The axial force along the current chord is N = k e |d| / L (tension positive); a rigid
//! rotation leaves |d| = L, so e = 0 and N = 0 exactly, where the linear rod's n·(u₂ − u₁) is not
//! zero. For small strain e → ΔL and N → k ΔL, the linear rod.

use crate::fem::element::solid::{point_geometry, stiffness_rule, MAX_NODES};
use crate::fem::material::Material;
use crate::fem::mesh::{Point, RodSection};
use crate::fem::reference::SolidKind;

/// Internal force `f` (length 3n) and tangent `k` (row-major 3n × 3n) of a SVK solid with
/// reference coordinates `x` and nodal displacements `u` (length 3n). Returns the smallest
/// reference det J (≤ 0: an inverted reference element) and the smallest det F at the
/// quadrature points (≤ 0: the element has turned inside out).
pub fn svk_solid(
    kind: SolidKind,
    x: &[Point],
    u: &[f64],
    mat: &Material,
    f: &mut [f64],
    k: &mut [f64],
) -> (f64, f64) {
    let nn = kind.nodes_per_element();
    let nd = 3 * nn;
    f[..nd].fill(0.0);
    k[..nd * nd].fill(0.0);
    let (lam, mu) = (mat.lambda(), mat.mu());
    let (mut min_det, mut min_det_f) = (f64::INFINITY, f64::INFINITY);
    for q in stiffness_rule(kind) {
        let g = point_geometry(kind, x, q.xi);
        min_det = min_det.min(g.det);
        let w = q.w * g.det;
        let hgrad = displacement_gradient(&g.grad[..nn], u);
        let def = identity_plus(&hgrad);
        min_det_f = min_det_f.min(det3(&def));
        let s = svk_stress(&hgrad, lam, mu);
        let b = mul_abt(&def, &def);
        let mut p = [[0.0; 3]; MAX_NODES];
        let mut sg = [[0.0; 3]; MAX_NODES];
        for a in 0..nn {
            p[a] = mat_vec(&def, g.grad[a]);
            sg[a] = mat_vec(&s, g.grad[a]);
        }
        for a in 0..nn {
            let fs = mat_vec(&def, sg[a]);
            for i in 0..3 {
                f[3 * a + i] += w * fs[i];
            }
            for bn in 0..nn {
                let gg = dot(g.grad[a], g.grad[bn]);
                let geo = dot(g.grad[a], sg[bn]);
                for i in 0..3 {
                    let row = (3 * a + i) * nd + 3 * bn;
                    for j in 0..3 {
                        let mut v =
                            lam * p[a][i] * p[bn][j] + mu * (b[i][j] * gg + p[bn][i] * p[a][j]);
                        if i == j {
                            v += geo;
                        }
                        k[row + j] += w * v;
                    }
                }
            }
        }
    }
    (min_det, min_det_f)
}

/// Green–Lagrange strain E = ½(FᵀF − I) of a solid at natural point `xi` (full tensor).
pub fn green_lagrange_at(kind: SolidKind, x: &[Point], u: &[f64], xi: [f64; 3]) -> [[f64; 3]; 3] {
    let nn = kind.nodes_per_element();
    let g = point_geometry(kind, x, xi);
    green_lagrange(&displacement_gradient(&g.grad[..nn], u))
}

/// Largest von Mises stress of the Cauchy stress σ = F S Fᵀ / det F over the stiffness
/// quadrature points of a SVK solid, MPa.
pub fn max_cauchy_von_mises(kind: SolidKind, x: &[Point], u: &[f64], mat: &Material) -> f64 {
    let nn = kind.nodes_per_element();
    let (lam, mu) = (mat.lambda(), mat.mu());
    let mut max = 0.0_f64;
    for q in stiffness_rule(kind) {
        let g = point_geometry(kind, x, q.xi);
        let h = displacement_gradient(&g.grad[..nn], u);
        let def = identity_plus(&h);
        let s = svk_stress(&h, lam, mu);
        let fs = mul_ab(&def, &s);
        let j = det3(&def);
        let mut sig = mul_abt(&fs, &def);
        for row in sig.iter_mut() {
            for v in row.iter_mut() {
                *v /= j;
            }
        }
        max = max.max(crate::fem::material::von_mises(&[
            sig[0][0], sig[1][1], sig[2][2], sig[0][1], sig[1][2], sig[2][0],
        ]));
    }
    max
}

/// A B.
fn mul_ab(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// The displacement gradient H = Σ_a u_a ⊗ g_a (F = I + H). Kept apart from F: the strain
/// is computed from H, since F − I would leave a strain of 1e-8 only eight digits.
fn displacement_gradient(grad: &[[f64; 3]], u: &[f64]) -> [[f64; 3]; 3] {
    let mut h = [[0.0; 3]; 3];
    for (a, ga) in grad.iter().enumerate() {
        for i in 0..3 {
            for j in 0..3 {
                h[i][j] += u[3 * a + i] * ga[j];
            }
        }
    }
    h
}

fn identity_plus(h: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut f = *h;
    for (i, row) in f.iter_mut().enumerate() {
        row[i] += 1.0;
    }
    f
}

/// E = ½(H + Hᵀ + HᵀH) = ½(FᵀF − I).
fn green_lagrange(h: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let hth = mul_atb(h, h);
    let mut e = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            e[i][j] = 0.5 * (h[i][j] + h[j][i] + hth[i][j]);
        }
    }
    e
}

/// Second Piola–Kirchhoff stress S = λ tr(E) I + 2μ E, from the displacement gradient.
fn svk_stress(h: &[[f64; 3]; 3], lam: f64, mu: f64) -> [[f64; 3]; 3] {
    let e = green_lagrange(h);
    let tr = e[0][0] + e[1][1] + e[2][2];
    let mut s = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            s[i][j] = 2.0 * mu * e[i][j] + if i == j { lam * tr } else { 0.0 };
        }
    }
    s
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// A Bᵀ.
fn mul_abt(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = dot(a[i], b[j]);
        }
    }
    c
}

/// Aᵀ B.
fn mul_atb(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[k][i] * b[k][j]).sum();
        }
    }
    c
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// The Green–Lagrange state of a rod: e = (|d|² − L²)/(2L), the current chord d and the axial
/// force N = k e |d| / L (tension positive).
#[derive(Clone, Copy, Debug)]
pub struct RodState {
    /// Green–Lagrange elongation e, mm.
    pub elongation: f64,
    /// Current chord x₂ − x₁.
    pub chord: Point,
    /// Reference length L.
    pub reference_length: f64,
    /// k = EA/L_s.
    pub axial_stiffness: f64,
    /// N = k e |d| / L, N.
    pub axial_force: f64,
}

/// The state of a rod with reference ends `x1`, `x2` and end displacements `u1`, `u2`.
pub fn rod_state(x1: Point, x2: Point, s: &RodSection, u1: Point, u2: Point) -> RodState {
    let d0 = [x2[0] - x1[0], x2[1] - x1[1], x2[2] - x1[2]];
    let l0 = dot(d0, d0).sqrt();
    let d = [
        d0[0] + u2[0] - u1[0],
        d0[1] + u2[1] - u1[1],
        d0[2] + u2[2] - u1[2],
    ];
    let ka = crate::fem::element::rod::axial_stiffness(x1, x2, s);
    let e = (dot(d, d) - l0 * l0) / (2.0 * l0);
    RodState {
        elongation: e,
        chord: d,
        reference_length: l0,
        axial_stiffness: ka,
        axial_force: ka * e * dot(d, d).sqrt() / l0,
    }
}

/// Internal force `f` (6) and tangent `k` (row-major 6 × 6) of a Green–Lagrange rod.
pub fn gl_rod(state: &RodState, f: &mut [f64], k: &mut [f64]) {
    let (d, l0, ka, e) = (
        state.chord,
        state.reference_length,
        state.axial_stiffness,
        state.elongation,
    );
    for i in 0..3 {
        let fi = ka * e / l0 * d[i];
        f[i] = -fi;
        f[i + 3] = fi;
        for j in 0..3 {
            let mut v = ka / (l0 * l0) * d[i] * d[j];
            if i == j {
                v += ka * e / l0;
            }
            k[i * 6 + j] = v;
            k[(i + 3) * 6 + j + 3] = v;
            k[i * 6 + j + 3] = -v;
            k[(i + 3) * 6 + j] = -v;
        }
    }
}
