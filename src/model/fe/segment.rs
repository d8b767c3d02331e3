//! One meshed segment as an FE model in its own frame: one solid block per body and tissue,
//! Table 1 materials with the densities scaled to the segment mass, its mass and centre of mass.
//!
//! Depends on: the meshed segments (`model::elbow`, `model::mesher`), the model file's
//! materials (`model::file`) and `fem`.

use nalgebra::{Point3, Vector3};

use crate::fem;
use crate::model::elbow::SegmentMesh;
use crate::model::file::ModelFile;
use crate::model::mesher::Tissue;

/// One segment's FE model in its own frame (H for the upper arm, F for the forearm).
#[derive(Debug, Clone)]
pub struct SegmentFe {
    pub fem: fem::Model,
    /// Body name of every solid block (blocks are per body and tissue).
    pub block_bodies: Vec<String>,
    /// Tissue of every solid block.
    pub block_tissues: Vec<Tissue>,
    /// Mass of the segment's solids, kg.
    pub mass_kg: f64,
    /// Centre of mass, segment frame, mm.
    pub centre_of_mass: Point3<f64>,
    /// Number of mesh nodes (the spider nodes come after them).
    pub mesh_nodes: usize,
}

/// A segment mesh as an FE model: one block per part, Table 1 materials with densities scaled
/// to the segment mass.
pub(super) fn segment_fe(file: &ModelFile, segment: &SegmentMesh) -> SegmentFe {
    let mesh = &segment.mesh;
    let mut model = fem::Model::new(mesh.nodes.clone());
    let mut block_bodies = Vec::new();
    let mut block_tissues = Vec::new();
    let mut mass_t = 0.0;
    let mut moment = Vector3::zeros();
    for (p, part) in mesh.parts.iter().enumerate() {
        let spec = match part.tissue {
            Tissue::Bone => file.materials.bone,
            Tissue::Cartilage => file.materials.cartilage,
        };
        let density_t_mm3 = segment.mass.part_density_t_mm3[p];
        // fem::Material takes kg/m³ (1 kg/m³ = 1e-12 t/mm³).
        let material = fem::Material::new(spec.young_mpa, spec.poisson, density_t_mm3 / 1e-12);
        let connectivity: Vec<usize> = mesh
            .tets
            .iter()
            .zip(&mesh.tet_part)
            .filter(|(_, &tp)| tp == p)
            .flat_map(|(t, _)| t.iter().copied())
            .collect();
        if connectivity.is_empty() {
            continue;
        }
        for t in connectivity.chunks_exact(10) {
            let x: Vec<Vector3<f64>> = t[..4]
                .iter()
                .map(|&n| Vector3::from(mesh.nodes[n]))
                .collect();
            let volume = (x[1] - x[0]).dot(&(x[2] - x[0]).cross(&(x[3] - x[0]))) / 6.0;
            let centroid = (x[0] + x[1] + x[2] + x[3]) / 4.0;
            mass_t += density_t_mm3 * volume;
            moment += centroid * (density_t_mm3 * volume);
        }
        let tissue = match part.tissue {
            Tissue::Bone => "bone",
            Tissue::Cartilage => "cartilage",
        };
        model.add_solid(fem::SolidBlock {
            name: format!("{} {tissue}", part.body),
            body: block_bodies.len(),
            kind: fem::SolidKind::Tet10,
            material,
            connectivity,
        });
        block_bodies.push(part.body.clone());
        block_tissues.push(part.tissue);
    }
    SegmentFe {
        mesh_nodes: mesh.nodes.len(),
        fem: model,
        block_bodies,
        block_tissues,
        mass_kg: mass_t * 1e3,
        centre_of_mass: Point3::from(moment / mass_t),
    }
}
