//! Finite elements for linear statics (and, in `nonlinear`, geometrically nonlinear statics):
//! tet4/tet10 solids, rods, springs, RBE2 rigid spiders, supports, nodal and gravity loads, a
//! sparse Cholesky solve (faer, with AMD or METIS nested dissection), recovery of reactions,
//! rod forces and stresses, mesh quality and VTK output.
//!
//! Plain numerics: this tree may use std, faer, nalgebra, rayon, serde derives, thiserror and
//! metis-sys (no web service, no runtime, no I/O beyond what a caller hands it — `vtk` writes
//! into any `std::io::Write`). Depends on: nothing in the crate. The names of those layers'
//! crates do not appear in its code (`tests/architecture` checks).
//!
//! Layering inside the module, each using only what is above it (the verification cases that
//! exercise all of it live outside, in `crate::verification`):
//!
//! - [`reference`](mod@reference) — the reference tetrahedron: element kinds, Tet10 node order,
//!   edges, faces.
//! - [`error`] — the typed errors.
//! - [`material`] — isotropic linear elasticity (Lamé constants, σ = D ε), von Mises.
//! - [`mesh`] — nodes, element blocks, rods, springs, RBE2s, supports, load cases; topology queries.
//! - [`generate`] — structured box and cylinder meshes (tests, verification, benches).
//! - [`quadrature`], [`shape`] — reference-element rules and shape functions (no mesh in sight).
//! - [`element`] — element matrices: [`element::solid`] (tet4, tet10), [`element::face`]
//!   (tractions), [`element::rod`], [`element::spring`].
//! - [`quality`] — the Jacobian quality criterion q = 1 − J_elem/J_ideal (defined there).
//! - [`dofs`] — node → DOF numbering (3 translations, 3 rotations where an RBE2 needs them).
//! - [`constraint`] — fixed DOFs and RBE2 as a master–slave reduction `u = T·u_r + g`.
//! - [`assembly`] — sparsity pattern built once, values refilled; serial or parallel.
//! - [`ordering`] — fill-reducing orderings (METIS nested dissection).
//! - [`iterative`] — PCG with a two-level p-multigrid preconditioner (the iterative method of
//!   [`solve::System`]).
//! - [`solve`] — [`solve::System`]: cached symbolic Cholesky, refactorization, many RHS.
//! - [`recover`] — displacements, reactions, RBE2 forces, rod forces, stresses, von Mises.
//! - [`condense`] — static (Guyan) condensation onto retained nodes.
//! - [`nonlinear`] — geometrically nonlinear statics (total Lagrangian, St Venant–Kirchhoff
//!   solids, Green–Lagrange rods, exact rigid spiders, Newton with load stepping) on the
//!   pattern and symbolic factorization of [`solve::System`].
//! - [`vtk`] — VTK XML `.vtu` writer.

//! # A model builder's round trip
//!
//! ```
//! use elbow_effort::fem::{generate, recover, DofSet, LoadCase, Material, Model, Rbe2Dofs};
//! use elbow_effort::fem::{RodSection, SolidBlock, SolidKind, SolverOptions, System};
//!
//! // a Tet10 bone, clamped at z = 0
//! let g = generate::cylinder(SolidKind::Tet10, 10.0, 100.0, 4, 10);
//! let mut m = Model::new(g.nodes);
//! let bone = m.add_solid(SolidBlock {
//!     name: "bone".into(),
//!     body: 0,
//!     kind: SolidKind::Tet10,
//!     material: Material::new(17_200.0, 0.41, 1790.0),
//!     connectivity: g.connectivity,
//! });
//! for n in m.block_nodes(bone) {
//!     if m.nodes[n][2] == 0.0 {
//!         m.fix(n, DofSet::TRANSLATIONS);
//!     }
//! }
//! // a muscle: rod from a fixed origin to an RBE2 spider on the bone surface near z = 90
//! let area = m.surface_nodes_within(bone, [10.0, 0.0, 90.0], 4.0);
//! let insertion = m.add_node([12.0, 0.0, 90.0]);
//! m.add_rbe2("insertion", insertion, area, Rbe2Dofs::Translations);
//! let origin = m.add_node([40.0, 0.0, 150.0]);
//! m.fix(origin, DofSet::TRANSLATIONS);
//! let section = RodSection { youngs_modulus: 2000.0, area: 100.0,
//!                            stiffness_length: Some(250.0), tension_only: true };
//! m.add_rod("muscle", [insertion, origin], section);
//!
//! let tip = m.nearest_node(&m.block_nodes(bone), [0.0, 0.0, 100.0]).unwrap();
//! let mut sys = System::new(&m, SolverOptions::default())?;   // pattern, ordering, factor
//! let cases = [
//!     LoadCase::named("gravity").with_gravity([0.0, -9810.0, 0.0]),
//!     LoadCase::named("unit").with_force(tip, [0.0, -1.0, 0.0]),
//! ];
//! let sols = sys.solve(&m, &cases)?;                            // one multi-column solve
//! let rods = recover::rod_forces(&m, &sols[1]);
//! assert!(sols[1].relative_residual < 1e-8 && rods[0].force.is_finite());
//!
//! // a new pose: same connectivity, nodes moved — pattern and symbolic factorization reused
//! for p in &mut m.nodes { p[0] += 1e-3 * p[2]; }
//! sys.update(&m)?;
//! # Ok::<(), elbow_effort::fem::FemError>(())
//! ```

// Index loops over i, j, a, b mirror the formulas they implement (K_ab[i][j], B_a, …); iterator
// rewrites would hide that correspondence.
#![allow(clippy::needless_range_loop)]

pub mod assembly;
pub mod condense;
pub mod constraint;
pub mod dofs;
pub mod element;
pub mod error;
pub mod generate;
pub mod iterative;
pub mod material;
pub mod mesh;
pub mod nonlinear;
pub mod ordering;
pub mod quadrature;
pub mod quality;
pub mod recover;
pub mod reference;
pub mod shape;
pub mod solve;
pub mod vtk;

pub use error::{FemError, FreeDof};
pub use generate::GridMesh;
pub use iterative::{IterationMonitor, IterationProgress, IterativeOptions, Preconditioning};
pub use material::Material;
pub use mesh::{
    Dof, DofSet, LoadCase, Model, NodalLoad, Point, Rbe2, Rbe2Dofs, Rod, RodSection, SolidBlock,
    Spring, Support,
};
pub use reference::SolidKind;
pub use solve::{OrderingChoice, Solution, SolverMethod, SolverOptions, System};
