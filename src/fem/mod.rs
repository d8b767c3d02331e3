//! Finite elements for linear statics: tet4/tet10 solids, rods, springs, RBE2 rigid spiders,
//! supports, nodal and gravity loads, a sparse Cholesky solve (faer, with AMD or METIS nested
//! dissection), recovery of reactions, rod forces and stresses, mesh quality and VTK output.
//!
//! Plain numerics: this tree may use std, faer, nalgebra, rayon, serde derives, thiserror and
//! metis-sys, and nothing else of the crate (no HTTP, no async, no I/O beyond what a caller hands
//! it — `vtk` writes into any `std::io::Write`).
//!
//! Layering inside the module, each using only what is above it:
//!
//! - [`error`] — the typed errors.
//! - [`mesh`] — nodes, element blocks, rods, springs, RBE2s, supports, load cases; topology queries.
//! - [`generate`] — structured box and cylinder meshes (tests, verification, benches).
//! - [`quadrature`], [`shape`] — reference-element rules and shape functions (no mesh in sight).
//! - [`material`] — isotropic linear elasticity `D(E, ν)`, von Mises.
//! - [`element`] — element matrices: [`element::solid`] (tet4, tet10), [`element::rod`],
//!   [`element::spring`].
//! - [`dofs`] — node → DOF numbering (3 translations, 3 rotations where an RBE2 needs them).
//! - [`constraint`] — fixed DOFs and RBE2 as a master–slave reduction `u = T·u_r + g`.
//! - [`assembly`] — sparsity pattern built once, values refilled; serial or parallel.
//! - [`ordering`] — fill-reducing orderings (METIS nested dissection).
//! - [`solve`] — [`solve::System`]: cached symbolic Cholesky, refactorization, many RHS.
//! - [`recover`] — displacements, reactions, RBE2 forces, rod forces, stresses, von Mises.
//! - [`condense`] — static (Guyan) condensation onto retained nodes.
//! - [`quality`] — the Jacobian quality criterion 1 − J_elem/J_ideal.
//! - [`vtk`] — VTK XML `.vtu` writer.
//! - [`analytical`] — closed-form answers the verification cases compare against.
//! - [`verification`] — the named verification cases shared by `verify` and the tests.

// Index loops over i, j, a, b mirror the formulas they implement (K_ab[i][j], B_a, …); iterator
// rewrites would hide that correspondence.
#![allow(clippy::needless_range_loop)]

pub mod analytical;
pub mod assembly;
pub mod condense;
pub mod constraint;
pub mod dofs;
pub mod element;
pub mod error;
pub mod generate;
pub mod material;
pub mod mesh;
pub mod ordering;
pub mod quadrature;
pub mod quality;
pub mod recover;
pub mod shape;
pub mod solve;
pub mod verification;
pub mod vtk;

pub use error::{FemError, FreeDof};
pub use material::Material;
pub use mesh::{
    Dof, DofSet, LoadCase, Model, NodalLoad, Point, Rbe2, Rbe2Dofs, Rod, RodSection, SolidBlock,
    SolidKind, Spring, Support,
};
pub use solve::{OrderingChoice, Solution, SolverOptions, System};
