//! Element matrices and vectors, one file per element family. Each function takes node
//! coordinates and properties — never a mesh — and cites the formula it implements.
//!
//! Depends on [`crate::fem::shape`], [`crate::fem::quadrature`], [`crate::fem::material`] and the
//! plain types of [`crate::fem::mesh`]; nothing here knows DOF numbers or constraints.

pub mod face;
pub mod rod;
pub mod solid;
pub mod spring;
