//! The small pieces the verification cases share: a steel, a one-block model of a generated
//! mesh, node selection by position and the solver settings every case uses.
//!
//! Depends on: [`crate::fem`] only.

use crate::fem::generate::GridMesh;
use crate::fem::mesh::{Model, Point, SolidBlock};
use crate::fem::{Material, SolverOptions};

/// Structural steel (E 210 GPa, ν 0.3, ρ 7850 kg/m³), the material of most cases.
pub(super) fn steel() -> Material {
    Material {
        youngs_modulus: 210_000.0,
        poisson_ratio: 0.3,
        density: 7.85e-9,
    }
}

/// A model of one solid block (body 0) made of a generated mesh.
pub(super) fn model_of(mesh: GridMesh, name: &str, mat: Material) -> Model {
    let mut m = Model::new(mesh.nodes);
    m.add_solid(SolidBlock {
        name: name.to_string(),
        body: 0,
        kind: mesh.kind,
        material: mat,
        connectivity: mesh.connectivity,
    });
    m
}

/// The nodes whose position satisfies `f`.
pub(super) fn nodes_where(m: &Model, f: impl Fn(Point) -> bool) -> Vec<usize> {
    (0..m.nodes.len()).filter(|&i| f(m.nodes[i])).collect()
}

/// The solver settings of every case: the defaults.
pub(super) fn opts() -> SolverOptions {
    SolverOptions::default()
}
