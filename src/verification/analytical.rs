//! Closed-form answers the verification cases compare against, each derived independently of
//! the FE code (textbook formulas, with the derivation or reference beside it).
//!
//! Depends on: nothing in the crate (std only).

use std::f64::consts::PI;

/// Axial bar: tip displacement δ = P L / (E A).
pub fn bar_elongation(p: f64, l: f64, e: f64, a: f64) -> f64 {
    p * l / (e * a)
}

/// Second moment of area of a circle about a diameter, I = π r⁴ / 4.
pub fn circle_inertia(r: f64) -> f64 {
    PI * r.powi(4) / 4.0
}

/// Euler–Bernoulli cantilever with an end load: δ = P L³ / (3 E I).
pub fn cantilever_tip_deflection(p: f64, l: f64, e: f64, i: f64) -> f64 {
    p * l.powi(3) / (3.0 * e * i)
}

/// The planar statically indeterminate 3-bar truss (Timoshenko, *Strength of Materials* I,
/// §2.8): three bars of equal EA from supports at (−a, h), (0, h), (a, h) to a free node at the
/// origin, which carries a downward load P. With cos θ = h / √(a² + h²), compatibility of the
/// outer bars' elongation δ cos θ with the middle one's δ gives
/// N_mid = P / (1 + 2cos³θ), N_outer = P cos²θ / (1 + 2cos³θ), δ = N_mid h / (E A).
#[derive(Clone, Copy, Debug)]
pub struct ThreeBarTruss {
    /// Half-span of the supports, mm.
    pub a: f64,
    /// Height of the supports above the loaded node, mm.
    pub h: f64,
    /// Axial rigidity EA, N.
    pub ea: f64,
    /// Downward load, N.
    pub p: f64,
}

impl ThreeBarTruss {
    fn c(&self) -> f64 {
        self.h / (self.a * self.a + self.h * self.h).sqrt()
    }
    /// Middle bar force (tension), N.
    pub fn middle_force(&self) -> f64 {
        self.p / (1.0 + 2.0 * self.c().powi(3))
    }
    /// Outer bar force (tension), N.
    pub fn outer_force(&self) -> f64 {
        self.middle_force() * self.c().powi(2)
    }
    /// Downward displacement of the loaded node, mm.
    pub fn deflection(&self) -> f64 {
        self.middle_force() * self.h / self.ea
    }
}

/// Saint-Venant flexure of a circular cantilever (radius a, length L, clamped region at z = 0,
/// shear load P in +x at z = L), the exact 3D elasticity solution (Timoshenko & Goodier, *Theory
/// of Elasticity*, §120–124). Stresses: σ_zz = −P(L − z)x / I,
/// τ_xz = (3 + 2ν)P / (8(1 + ν)I) · (a² − x² − (1 − 2ν)/(3 + 2ν) y²),
/// τ_yz = −(1 + 2ν)P x y / (4(1 + ν)I), others zero. Integrating the strains with the axis
/// tangent fixed at the root (∂u/∂z = 0 at the origin, no twist) gives, with β = P/(EI),
///
/// ```text
/// u = (νβ/2)(L − z)(x² − y²) + β(L z²/2 − z³/6)
/// v = νβ (L − z) x y
/// w = −β(L z − z²/2) x + (τ₀/G)(a² x − x³/3 − k x y²) + (νβ/2)(x³/3 − x y²)
/// ```
///
/// (τ₀ = (3 + 2ν)P/(8(1 + ν)I), k = (1 − 2ν)/(3 + 2ν)), so the tip of the axis deflects by
/// exactly P L³/(3EI): with this root condition the shear deformation shows as the root section's
/// warping and tilt, not in the axis. A FE model that imposes this u on the root face and these
/// tractions on the tip face converges to the field, hence to the Euler–Bernoulli tip value.
#[derive(Clone, Copy, Debug)]
pub struct SaintVenantCantilever {
    /// Radius, mm.
    pub a: f64,
    /// Length, mm.
    pub l: f64,
    /// Young's modulus, MPa.
    pub e: f64,
    /// Poisson's ratio.
    pub nu: f64,
    /// Tip load (+x), N.
    pub p: f64,
}

impl SaintVenantCantilever {
    fn i(&self) -> f64 {
        circle_inertia(self.a)
    }
    fn tau0(&self) -> f64 {
        (3.0 + 2.0 * self.nu) * self.p / (8.0 * (1.0 + self.nu) * self.i())
    }
    fn k(&self) -> f64 {
        (1.0 - 2.0 * self.nu) / (3.0 + 2.0 * self.nu)
    }
    /// Exact displacement at (x, y, z).
    pub fn displacement(&self, p: [f64; 3]) -> [f64; 3] {
        let [x, y, z] = p;
        let (l, nu) = (self.l, self.nu);
        let beta = self.p / (self.e * self.i());
        let g = self.e / (2.0 * (1.0 + nu));
        let u = 0.5 * nu * beta * (l - z) * (x * x - y * y)
            + beta * (l * z * z / 2.0 - z.powi(3) / 6.0);
        let v = nu * beta * (l - z) * x * y;
        let w = -beta * (l * z - z * z / 2.0) * x
            + self.tau0() / g * (self.a * self.a * x - x.powi(3) / 3.0 - self.k() * x * y * y)
            + 0.5 * nu * beta * (x.powi(3) / 3.0 - x * y * y);
        [u, v, w]
    }
    /// Traction on the tip face (outward normal +z): (τ_xz, τ_yz, σ_zz = 0).
    pub fn tip_traction(&self, p: [f64; 3]) -> [f64; 3] {
        let [x, y, _] = p;
        let txz = self.tau0() * (self.a * self.a - x * x - self.k() * y * y);
        let tyz = -(1.0 + 2.0 * self.nu) * self.p * x * y / (4.0 * (1.0 + self.nu) * self.i());
        [txz, tyz, 0.0]
    }
    /// Tip deflection of the axis, P L³ / (3 E I).
    pub fn tip_deflection(&self) -> f64 {
        cantilever_tip_deflection(self.p, self.l, self.e, self.i())
    }
}

/// Slope of the least-squares line through (ln x, ln y).
pub fn log_log_slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// The isotropic elasticity matrix D(E, ν) in Voigt order `[xx, yy, zz, xy, yz, zx]` with
/// engineering shear strains, written out in E and ν as Timoshenko & Goodier, *Theory of
/// Elasticity*, §3 (Hooke's law solved for the stresses) give it:
///
/// ```text
///              E           ┌ 1−ν   ν    ν                        ┐
/// D = ─────────────────── ·│  ν   1−ν   ν                        │
///     (1 + ν)(1 − 2ν)      │  ν    ν   1−ν                       │
///                          │               (1−2ν)/2              │
///                          │                       (1−2ν)/2      │
///                          └                              (1−2ν)/2┘
/// ```
///
/// Deliberately not built from Lamé constants, so that it checks the engine's λ and μ.
pub fn isotropic_elasticity(e: f64, nu: f64) -> [[f64; 6]; 6] {
    let c = e / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let mut d = [[0.0; 6]; 6];
    for (i, row) in d.iter_mut().enumerate().take(3) {
        for (j, v) in row.iter_mut().enumerate().take(3) {
            *v = c * if i == j { 1.0 - nu } else { nu };
        }
    }
    for (k, row) in d.iter_mut().enumerate().skip(3) {
        row[k] = c * (1.0 - 2.0 * nu) / 2.0;
    }
    d
}

/// The strain of a stress under Hooke's law (Voigt, engineering shear):
/// ε_xx = (σ_xx − ν(σ_yy + σ_zz))/E, …, γ_xy = τ_xy/G with G = E/(2(1 + ν)).
pub fn isotropic_strain(e: f64, nu: f64, s: &[f64; 6]) -> [f64; 6] {
    let g = e / (2.0 * (1.0 + nu));
    [
        (s[0] - nu * (s[1] + s[2])) / e,
        (s[1] - nu * (s[2] + s[0])) / e,
        (s[2] - nu * (s[0] + s[1])) / e,
        s[3] / g,
        s[4] / g,
        s[5] / g,
    ]
}

/// Lamé's thick-walled cylinder (inner radius a, outer b) under internal pressure p, in plane
/// strain (ε_zz = 0: the ends held axially) — Timoshenko & Goodier, *Theory of Elasticity*,
/// §28. With A = p a²/(b² − a²) and B = p a² b²/(b² − a²):
/// σ_rr = A − B/r², σ_θθ = A + B/r², σ_zz = 2νA, and
/// u_r = (1 + ν)/E · ((1 − 2ν) A r + B/r).
/// The radial displacement carries ν through (1 + ν)(1 − 2ν): a wrong λ or ν moves it; the
/// stresses do not depend on the material.
#[derive(Clone, Copy, Debug)]
pub struct LameCylinder {
    /// Inner radius, mm.
    pub a: f64,
    /// Outer radius, mm.
    pub b: f64,
    /// Internal pressure, MPa.
    pub p: f64,
    /// Young's modulus, MPa.
    pub e: f64,
    /// Poisson's ratio.
    pub nu: f64,
}

impl LameCylinder {
    fn coefficients(&self) -> (f64, f64) {
        let d = self.b * self.b - self.a * self.a;
        (
            self.p * self.a * self.a / d,
            self.p * self.a * self.a * self.b * self.b / d,
        )
    }
    /// Radial displacement at radius r, mm.
    pub fn radial_displacement(&self, r: f64) -> f64 {
        let (a, b) = self.coefficients();
        (1.0 + self.nu) / self.e * ((1.0 - 2.0 * self.nu) * a * r + b / r)
    }
    /// Hoop stress at radius r, MPa.
    pub fn hoop_stress(&self, r: f64) -> f64 {
        let (a, b) = self.coefficients();
        a + b / (r * r)
    }
    /// Radial stress at radius r, MPa.
    pub fn radial_stress(&self, r: f64) -> f64 {
        let (a, b) = self.coefficients();
        a - b / (r * r)
    }
}
