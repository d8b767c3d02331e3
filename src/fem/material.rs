//! Isotropic linear elasticity: Lamé constants, the constitutive law σ = D(E, ν) ε in Voigt
//! notation, and the von Mises equivalent stress.
//!
//! Depends on: nothing in the crate. Voigt order everywhere in `fem`:
//! `[xx, yy, zz, xy, yz, zx]`, with engineering shear strains (γ = 2ε).

use serde::{Deserialize, Serialize};

/// Isotropic linear-elastic material. Units: MPa, t/mm³ (1 kg/m³ = 1e-12 t/mm³).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Young's modulus E, MPa.
    pub youngs_modulus: f64,
    /// Poisson's ratio ν, in (−1, 0.5).
    pub poisson_ratio: f64,
    /// Density ρ, t/mm³.
    pub density: f64,
}

impl Material {
    /// Material from E (MPa), ν and ρ in kg/m³ (converted to t/mm³).
    pub fn new(youngs_modulus: f64, poisson_ratio: f64, density_kg_m3: f64) -> Material {
        Material {
            youngs_modulus,
            poisson_ratio,
            density: density_kg_m3 * 1e-12,
        }
    }

    /// Check E > 0, −1 < ν < 0.5, ρ ≥ 0.
    pub fn validate(&self) -> Result<(), String> {
        let Material {
            youngs_modulus: e,
            poisson_ratio: nu,
            density: rho,
        } = *self;
        if !(e.is_finite() && e > 0.0) {
            return Err(format!("Young's modulus must be > 0, got {e}"));
        }
        if !(nu > -1.0 && nu < 0.5) {
            return Err(format!("Poisson's ratio must lie in (-1, 0.5), got {nu}"));
        }
        if !(rho.is_finite() && rho >= 0.0) {
            return Err(format!("density must be ≥ 0, got {rho}"));
        }
        Ok(())
    }

    /// Lamé's first parameter λ = Eν / ((1 + ν)(1 − 2ν)).
    pub fn lambda(&self) -> f64 {
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    }

    /// Shear modulus μ = G = E / (2(1 + ν)).
    pub fn mu(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Stress from strain (Voigt): σ = D ε = λ tr(ε) I + 2μ ε (shear: τ = μ γ), with D as
    /// printed in Zienkiewicz & Taylor, *The Finite Element Method* vol. 1, eq. (6.14): λ + 2μ on
    /// the normal diagonal, λ off it, μ on the shear diagonal.
    pub fn stress(&self, eps: &[f64; 6]) -> [f64; 6] {
        let (l, m) = (self.lambda(), self.mu());
        let tr = eps[0] + eps[1] + eps[2];
        [
            l * tr + 2.0 * m * eps[0],
            l * tr + 2.0 * m * eps[1],
            l * tr + 2.0 * m * eps[2],
            m * eps[3],
            m * eps[4],
            m * eps[5],
        ]
    }
}

/// von Mises equivalent stress of a Voigt stress vector:
/// √(½[(σx−σy)² + (σy−σz)² + (σz−σx)²] + 3(τxy² + τyz² + τzx²)).
pub fn von_mises(s: &[f64; 6]) -> f64 {
    let a = (s[0] - s[1]).powi(2) + (s[1] - s[2]).powi(2) + (s[2] - s[0]).powi(2);
    (0.5 * a + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5])).sqrt()
}
