//! Fixed DOFs: which full DOFs the supports remove (their values come from the load case).
//!
//! Depends on: [`crate::fem::mesh`], [`crate::fem::dofs`] and [`crate::fem::error`]. Elimination,
//! not penalty: a fixed DOF leaves the unknowns; its prescribed value moves to the right-hand side
//! (lifting).

use crate::fem::dofs::DofMap;
use crate::fem::error::FemError;
use crate::fem::mesh::{Dof, Model};

/// `fixed[d]` is true for every full DOF `d` a support fixes.
pub fn fixed_dofs(model: &Model, dofs: &DofMap) -> Result<Vec<bool>, FemError> {
    let mut fixed = vec![false; dofs.n_full()];
    for s in &model.supports {
        for d in Dof::ALL {
            if !s.dofs.contains(d) {
                continue;
            }
            let c = d.index();
            let full = if c < 3 {
                dofs.translation(s.node, c)
            } else {
                dofs.rotation(s.node, c - 3)
                    .ok_or(FemError::NoRotationalDof { node: s.node })?
            };
            fixed[full] = true;
        }
    }
    Ok(fixed)
}
