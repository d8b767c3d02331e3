//! Segment masses: density scaling so that the meshed bodies weigh what the model says.
//!
//! The procedural bones are bones only, while the paper's segment masses (forearm 2.5 kg,
//! upper arm 4.3 kg) include muscles and soft tissue. As the paper does, the whole segment mass
//! is carried by the meshed bodies: each segment's tissue densities (Table 1) are multiplied by
//! one factor so that Σ ρ·V over its parts equals the segment mass. Bone and cartilage keep
//! their ratio, so the mass distribution follows the tissue.
//!
//! Depends on: the model file's materials (`super::file`) and the mesher's plain data
//! (`super::mesher`) only.

use super::file::Materials;
use super::mesher::{part_volumes, Tet10Mesh, Tissue};

/// 1 kg/m³ in t/mm³ (the FE's density unit with mm, N, s).
pub const KG_M3_TO_T_MM3: f64 = 1e-12;

/// Mass scaling of one segment mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct MassScaling {
    /// Target segment mass, kg.
    pub target_kg: f64,
    /// Mass with Table 1 densities, kg.
    pub unscaled_kg: f64,
    /// Density factor applied to every part (target / unscaled).
    pub factor: f64,
    /// Volume of each part of the mesh, mm³ (index = part).
    pub part_volume_mm3: Vec<f64>,
    /// Scaled density of each part, t/mm³ (what the FE uses for gravity).
    pub part_density_t_mm3: Vec<f64>,
}

impl MassScaling {
    /// Scaled mass of each part, kg.
    pub fn part_mass_kg(&self) -> Vec<f64> {
        self.part_volume_mm3
            .iter()
            .zip(&self.part_density_t_mm3)
            .map(|(v, rho)| v * rho * 1e3)
            .collect()
    }
}

/// Density scaling of a segment mesh to `target_kg`.
pub fn scale_densities(mesh: &Tet10Mesh, materials: &Materials, target_kg: f64) -> MassScaling {
    let vol = part_volumes(mesh);
    let rho: Vec<f64> = mesh
        .parts
        .iter()
        .map(|p| match p.tissue {
            Tissue::Bone => materials.bone.density_kg_m3,
            Tissue::Cartilage => materials.cartilage.density_kg_m3,
        })
        .collect();
    // kg/m³ · mm³ = 1e-9 kg.
    let unscaled_kg: f64 = vol.iter().zip(&rho).map(|(v, r)| v * r * 1e-9).sum();
    let factor = target_kg / unscaled_kg;
    MassScaling {
        target_kg,
        unscaled_kg,
        factor,
        part_volume_mm3: vol,
        part_density_t_mm3: rho.iter().map(|r| r * factor * KG_M3_TO_T_MM3).collect(),
    }
}
