//! ParaView output of a solved pose: an assembled model with its displacement, nodal von Mises
//! and rod force fields as `.vtu` bytes.
//!
//! Depends on: `fem` only.

use crate::fem;

/// The `.vtu` of `model` with these fields, in memory.
pub(super) fn vtu_bytes(
    model: &fem::Model,
    displacement: &[[f64; 3]],
    von_mises: &[f64],
    rod_force: &[f64],
) -> Vec<u8> {
    let mut out = Vec::new();
    fem::vtk::write_vtu(
        &mut out,
        model,
        fem::vtk::VtuFields {
            displacement: Some(displacement),
            von_mises: Some(von_mises),
            rod_force: Some(rod_force),
        },
    )
    .expect("writing to memory cannot fail");
    out
}
