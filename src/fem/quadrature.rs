//! Quadrature rules on the reference tetrahedron {ξ, η, ζ ≥ 0, ξ + η + ζ ≤ 1} (volume 1/6) and
//! the reference triangle {s, t ≥ 0, s + t ≤ 1} (area 1/2). Weights include the reference measure.
//!
//! Depends on: nothing in the crate. A rule of degree p integrates every polynomial of total degree ≤ p exactly.

/// A quadrature point: natural coordinates and weight.
#[derive(Clone, Copy, Debug)]
pub struct QPoint<const D: usize> {
    /// Natural coordinates.
    pub xi: [f64; D],
    /// Weight (the weights of a rule sum to the reference measure).
    pub w: f64,
}

/// Tetrahedron, 1 point at the centroid, degree 1 (Tet4 stiffness: constant integrand).
pub fn tet_1() -> Vec<QPoint<3>> {
    vec![QPoint {
        xi: [0.25; 3],
        w: 1.0 / 6.0,
    }]
}

/// Tetrahedron, 4 points, degree 2 (Zienkiewicz & Taylor vol. 1, Table 5.4):
/// a = (5 + 3√5)/20, b = (5 − √5)/20, w = 1/24. Exact for the Tet10 stiffness BᵀDB and the
/// consistent body force NᵀρG of a straight-edged element (both quadratic).
pub fn tet_4() -> Vec<QPoint<3>> {
    let a = (5.0 + 3.0 * 5f64.sqrt()) / 20.0;
    let b = (5.0 - 5f64.sqrt()) / 20.0;
    let w = 1.0 / 24.0;
    [[b, b, b], [a, b, b], [b, a, b], [b, b, a]]
        .into_iter()
        .map(|xi| QPoint { xi, w })
        .collect()
}

/// Gauss–Legendre points and weights on [0, 1], n = 1‥4.
fn gauss_01(n: usize) -> Vec<(f64, f64)> {
    let raw: Vec<(f64, f64)> = match n {
        1 => vec![(0.0, 2.0)],
        2 => {
            let a = 1.0 / 3f64.sqrt();
            vec![(-a, 1.0), (a, 1.0)]
        }
        3 => {
            let a = (3.0f64 / 5.0).sqrt();
            vec![(-a, 5.0 / 9.0), (0.0, 8.0 / 9.0), (a, 5.0 / 9.0)]
        }
        _ => {
            let s = (6.0f64 / 5.0).sqrt();
            let a = ((3.0 - 2.0 * s) / 7.0).sqrt();
            let b = ((3.0 + 2.0 * s) / 7.0).sqrt();
            let wa = (18.0 + 30f64.sqrt()) / 36.0;
            let wb = (18.0 - 30f64.sqrt()) / 36.0;
            vec![(-b, wb), (-a, wa), (a, wa), (b, wb)]
        }
    };
    raw.into_iter()
        .map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
        .collect()
}

/// Tetrahedron, conical (collapsed) product of n-point Gauss–Legendre rules, n = 1‥4
/// (Stroud, *Approximate Calculation of Multiple Integrals*, 1971, §2.7): ξ = u,
/// η = v(1 − u), ζ = w(1 − u)(1 − v), Jacobian (1 − u)²(1 − v). Exact to total degree 2n − 3
/// (n = 4: degree 5, enough for NᵀρG·det J of a curved Tet10, degree 2 + 3).
pub fn tet_conical(n: usize) -> Vec<QPoint<3>> {
    let g = gauss_01(n.clamp(1, 4));
    let mut v = Vec::with_capacity(g.len().pow(3));
    for &(u, wu) in &g {
        for &(s, ws) in &g {
            for &(t, wt) in &g {
                let xi = [u, s * (1.0 - u), t * (1.0 - u) * (1.0 - s)];
                let w = wu * ws * wt * (1.0 - u) * (1.0 - u) * (1.0 - s);
                v.push(QPoint { xi, w });
            }
        }
    }
    v
}

/// Triangle, 7 points, degree 5 (Dunavant 1985, rule 5). For face tractions on Tri6 faces.
pub fn tri_7() -> Vec<QPoint<2>> {
    let a1 = 0.059_715_871_789_770;
    let b1 = 0.470_142_064_105_115;
    let w1 = 0.132_394_152_788_506;
    let a2 = 0.797_426_985_353_087;
    let b2 = 0.101_286_507_323_456;
    let w2 = 0.125_939_180_544_827;
    let mut v = vec![QPoint {
        xi: [1.0 / 3.0, 1.0 / 3.0],
        w: 0.225 * 0.5,
    }];
    for (a, b, w) in [(a1, b1, w1), (a2, b2, w2)] {
        // barycentric (a, b, b) and its rotations; (s, t) = (L1, L2)
        for xi in [[b, b], [a, b], [b, a]] {
            v.push(QPoint { xi, w: w * 0.5 });
        }
    }
    v
}
