//! The verification manual: named cases, each comparing one computed number with an
//! independently derived answer ([`analytical`]) under a stated tolerance. The CLI's `verify`
//! and the integration tests (`tests/fem/`) call the same functions, so they cannot drift.
//!
//! Depends on: [`crate::fem`] only (plus nalgebra for two small dense checks and serde for the
//! report); it sits above the FE engine, which knows nothing of it. Inside, each file uses only
//! those before it in this list:
//!
//! - [`analytical`] — the closed forms (on nothing else).
//! - `report` — [`Case`], [`VerificationReport`], [`render_table`].
//! - `support` — the steel, the one-block models and the solver settings the cases share.
//! - the cases by topic: `patch` (patch tests, rigid modes), `bars` (bar, 3-bar truss),
//!   `lame` (thick-walled cylinder), `cantilever`, `rbe2`, `equilibrium`, `singular`,
//!   `condensation`.
//!
//! Which cases pin which constant: `bar_axial` pins E; `bar_lateral_contraction`,
//! `patch_traction_*` and `lame_cylinder_displacement` pin ν (equivalently λ given μ); the
//! displacement patch tests check the interpolation only (their displacements are prescribed),
//! and `lame_cylinder_hoop_stress` equilibrium and stress recovery (Lamé's stresses are
//! independent of the material).
//! - this file — the registry [`CASES`] and [`run_all`].

pub mod analytical;
mod bars;
mod cantilever;
mod condensation;
mod equilibrium;
mod lame;
mod patch;
mod rbe2;
mod report;
mod singular;
mod support;

pub use bars::{bar_axial, bar_lateral_contraction, truss_3bar, truss_3bar_forces};
pub use cantilever::{cantilever_run, cantilever_tet10, cantilever_tet10_rate, CANTILEVER_STUDY};
pub use condensation::guyan_condensation;
pub use equilibrium::{equilibrium_gravity, gravity_total_load, two_body_model};
pub use lame::{
    lame_bore_displacement, lame_cylinder_displacement, lame_cylinder_hoop_stress,
    lame_worst_hoop_stress, LAME_CELLS, LAME_DISPLACEMENT_TOLERANCE, LAME_HOOP_TOLERANCE,
};
pub use patch::{
    patch_tet10, patch_tet4, patch_traction_tet10, patch_traction_tet4, rigid_modes_tet10,
    rigid_modes_tet4, traction_patch_run, TractionPatch,
};
pub use rbe2::{rbe2_123456_moment, rbe2_123_transmits_no_moment, rbe2_offset_force};
pub use report::{render_table, Case, VerificationReport};
pub use singular::{singular_free_body, singular_mechanism};

/// A verification case function.
pub type CaseFn = fn() -> Case;

/// Every case: (name, function).
pub const CASES: &[(&str, CaseFn)] = &[
    ("patch_tet4", patch_tet4),
    ("patch_tet10", patch_tet10),
    ("patch_traction_tet4", patch_traction_tet4),
    ("patch_traction_tet10", patch_traction_tet10),
    ("rigid_modes_tet4", rigid_modes_tet4),
    ("rigid_modes_tet10", rigid_modes_tet10),
    ("bar_axial", bar_axial),
    ("bar_lateral_contraction", bar_lateral_contraction),
    ("truss_3bar", truss_3bar),
    ("truss_3bar_forces", truss_3bar_forces),
    ("lame_cylinder_displacement", lame_cylinder_displacement),
    ("lame_cylinder_hoop_stress", lame_cylinder_hoop_stress),
    ("cantilever_tet10", cantilever_tet10),
    ("cantilever_tet10_rate", cantilever_tet10_rate),
    ("rbe2_offset_force", rbe2_offset_force),
    ("rbe2_123_transmits_no_moment", rbe2_123_transmits_no_moment),
    ("rbe2_123456_moment", rbe2_123456_moment),
    ("equilibrium_gravity", equilibrium_gravity),
    ("gravity_total_load", gravity_total_load),
    ("singular_free_body", singular_free_body),
    ("singular_mechanism", singular_mechanism),
    ("guyan_condensation", guyan_condensation),
];

/// Run every case.
pub fn run_all() -> VerificationReport {
    VerificationReport {
        cases: CASES.iter().map(|(_, f)| f()).collect(),
    }
}
