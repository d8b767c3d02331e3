//! ROD: 2-node axial bar in 3D, axial force only, no torsion (the paper's eq. (2) with K_T = 0).
//!
//! Depends on: [`crate::fem::mesh`] only, for the point type and the [rod section](RodSection).
//! Stiffness of the space truss element (Przemieniecki,
//! *Theory of Matrix Structural Analysis*, 1968, §5.4; Bhatti, *Fundamental Finite Element
//! Analysis*, 2005, eq. (1.22)): with unit axis n = (x₂ − x₁)/|x₂ − x₁| and k = EA/L,
//!
//! ```text
//! K = k [  n nᵀ  −n nᵀ ]
//!       [ −n nᵀ   n nᵀ ]
//! ```
//!
//! Axial force N = k · n·(u₂ − u₁), positive in tension.

use crate::fem::mesh::{Point, RodSection};

/// Unit axis and current length of a rod.
pub fn axis(x1: Point, x2: Point) -> (Point, f64) {
    let d = [x2[0] - x1[0], x2[1] - x1[1], x2[2] - x1[2]];
    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    ([d[0] / l, d[1] / l, d[2] / l], l)
}

/// Axial stiffness EA/L (L = the section's stiffness length, or the node distance).
pub fn axial_stiffness(x1: Point, x2: Point, s: &RodSection) -> f64 {
    let (_, l) = axis(x1, x2);
    s.youngs_modulus * s.area / s.stiffness_length.unwrap_or(l)
}

/// Element stiffness, row-major 6×6 into `k`.
pub fn stiffness(x1: Point, x2: Point, s: &RodSection, k: &mut [f64]) {
    let (n, _) = axis(x1, x2);
    let ka = axial_stiffness(x1, x2, s);
    for i in 0..3 {
        for j in 0..3 {
            let v = ka * n[i] * n[j];
            k[i * 6 + j] = v;
            k[(i + 3) * 6 + j + 3] = v;
            k[i * 6 + j + 3] = -v;
            k[(i + 3) * 6 + j] = -v;
        }
    }
}

/// Axial force from end displacements, N (positive = tension).
pub fn axial_force(x1: Point, x2: Point, s: &RodSection, u1: Point, u2: Point) -> f64 {
    let (n, _) = axis(x1, x2);
    let ka = axial_stiffness(x1, x2, s);
    ka * ((u2[0] - u1[0]) * n[0] + (u2[1] - u1[1]) * n[1] + (u2[2] - u1[2]) * n[2])
}
