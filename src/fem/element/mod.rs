//! Element matrices and vectors, one file per element family: [`solid`] (Tet4, Tet10), [`face`]
//! (surface tractions), [`rod`], [`spring`]. The element functions take node coordinates and
//! properties — never a mesh — and cite the formula they implement; three helpers gather an
//! element's coordinates from a model for their callers ([`solid::element_coords`],
//! [`solid::block_volume`], [`face::traction_loads`]).
//!
//! Depends on: [`crate::fem::reference`], [`crate::fem::shape`], [`crate::fem::quadrature`],
//! [`crate::fem::material`] and [`crate::fem::mesh`] (its plain types, and node coordinates for
//! those helpers); nothing here knows DOF numbers or constraints.

pub mod face;
pub mod rod;
pub mod solid;
pub mod spring;
