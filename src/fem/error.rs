//! Typed errors of the FE engine.
//!
//! Depends on: nothing in the crate. A singular or unrestrained model is always one of these
//! variants (never a NaN result): [`FemError::Unrestrained`] when a connected body has rigid-body
//! modes no support removes, [`FemError::Singular`] when the factorization meets a (numerically)
//! zero pivot — an internal mechanism — naming the DOFs and the blocks they belong to.

use std::fmt;

/// One DOF that the solver found free (no stiffness against it).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FreeDof {
    /// Node the DOF belongs to (`None` for the internal rotation of a `123` RBE2 spider).
    pub node: Option<usize>,
    /// Index of the RBE2 for an internal spider rotation.
    pub rbe2: Option<usize>,
    /// Component: "ux", "uy", "uz", "rx", "ry", "rz" (or "spider rotation k").
    pub component: String,
    /// Names of the solid blocks, rods or RBE2s the node belongs to.
    pub owners: Vec<String>,
}

impl fmt::Display for FreeDof {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.node, self.rbe2) {
            (Some(n), _) => write!(f, "node {n} {}", self.component)?,
            (None, Some(r)) => write!(f, "rbe2 #{r} {}", self.component)?,
            (None, None) => write!(f, "{}", self.component)?,
        }
        if !self.owners.is_empty() {
            write!(f, " [{}]", self.owners.join(", "))?;
        }
        Ok(())
    }
}

fn list<T: fmt::Display>(items: &[T], max: usize) -> String {
    let mut s: Vec<String> = items.iter().take(max).map(|d| d.to_string()).collect();
    if items.len() > max {
        s.push(format!("… {} more", items.len() - max));
    }
    s.join("; ")
}

/// Everything that can go wrong building, assembling or solving a model.
#[derive(Debug, thiserror::Error)]
pub enum FemError {
    /// The model is malformed (bad node index, bad material, conflicting constraints, …).
    #[error("invalid model: {0}")]
    InvalidModel(String),
    /// A connected body has rigid-body modes that no support or spring removes.
    #[error(
        "unrestrained body (blocks: {}): {} free rigid-body mode(s): {}",
        owners.join(", "), modes.len(), modes.join("; ")
    )]
    Unrestrained {
        /// Solid blocks, rods and RBE2s making up the free body.
        owners: Vec<String>,
        /// Lowest node index of the body (to locate it).
        first_node: usize,
        /// The free modes, in words (e.g. "translation along (1, 0, 0)").
        modes: Vec<String>,
    },
    /// The stiffness matrix is singular: these DOFs have no stiffness against them.
    #[error("singular stiffness: {} free DOF(s): {}", dofs.len(), list(dofs, 12))]
    Singular {
        /// The DOFs at which the Cholesky factorization met a zero pivot.
        dofs: Vec<FreeDof>,
    },
    /// A moment load or rotational support was put on a node without rotational DOFs.
    #[error("node {node} has no rotational DOFs (only the independent node of a 123456 RBE2 has)")]
    NoRotationalDof {
        /// The node.
        node: usize,
    },
    /// `System::update` was handed a model whose connectivity differs from the one it was built for.
    #[error("model structure changed since the system was built: {0}")]
    StructureChanged(String),
    /// The solve finished but its relative residual is above the accepted bound.
    #[error("inaccurate solve: relative residual {residual:.3e} exceeds {limit:.1e}")]
    Inaccurate {
        /// ‖K u − f‖ / ‖f‖.
        residual: f64,
        /// The accepted bound.
        limit: f64,
    },
    /// The sparse factorization could not be carried out (memory, index overflow).
    #[error("factorization failed: {0}")]
    Factorization(String),
    /// An iterative solve was stopped between iterations by its monitor (a cancelled job).
    #[error("solve interrupted: {0}")]
    Interrupted(String),
    /// `solve` was called before `factorize`.
    #[error("the system has not been factorized")]
    NotFactorized,
}
