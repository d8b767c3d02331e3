//! The reference tetrahedron: the solid element kinds, the Tet10 node ordering, its edges and
//! faces, and the natural coordinates of its nodes — the facts about the reference element that
//! the model description, the shape functions, the mesh generators and the mesher share.
//!
//! Depends on: nothing in the crate (serde derives only). Everything else in `fem` that speaks
//! of element nodes stands on it.
//!
//! # Tet10 node ordering (VTK's quadratic tetra, cell type 24)
//!
//! Corners 0‥3, then the edge midnodes. A positive element has
//! `(x1 − x0) × (x2 − x0) · (x3 − x0) > 0` (node 3 on the side the face 0‑1‑2 normal points to).
//!
//! ```text
//!                 3
//!                /|\
//!               / | \
//!              7  |  9
//!             /   8   \
//!            /    |    \
//!           0 ----6---- 2        edges:  4:(0,1)  5:(1,2)  6:(2,0)
//!            \    |    /                 7:(0,3)  8:(1,3)  9:(2,3)
//!             4   |   5
//!              \  |  /
//!               \ | /
//!                 1
//! ```
//!
//! Gmsh numbers node 8 on edge (2,3) and 9 on (1,3): swap them when reading Gmsh files. Nothing
//! inside `fem` ever permutes; the `.vtu` writer emits this order unchanged.
//!
//! Reference tetrahedron: natural coordinates (ξ, η, ζ) ≥ 0 with ξ + η + ζ ≤ 1; corner 0 at the
//! origin, corners 1, 2, 3 at the unit points of the ξ, η, ζ axes.

use serde::{Deserialize, Serialize};

/// Edge → (corner, corner) of the tet10 midnodes 4‥9, in the order drawn in the module doc.
pub const TET10_EDGES: [[usize; 2]; 6] = [[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]];

/// The four faces of a tet, each as (3 corners, 3 edge midnodes) local indices, ordered so the
/// right-hand normal points out of a positive element.
pub const TET10_FACES: [[usize; 6]; 4] = [
    [0, 2, 1, 6, 5, 4], // opposite node 3
    [0, 1, 3, 4, 8, 7], // opposite node 2
    [1, 2, 3, 5, 9, 8], // opposite node 0
    [0, 3, 2, 7, 9, 6], // opposite node 1
];

/// Solid element kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SolidKind {
    /// 4-node linear tetrahedron.
    Tet4,
    /// 10-node quadratic tetrahedron (VTK ordering, module doc).
    Tet10,
}

impl SolidKind {
    /// Nodes per element.
    pub fn nodes_per_element(self) -> usize {
        match self {
            SolidKind::Tet4 => 4,
            SolidKind::Tet10 => 10,
        }
    }
    /// Nodes per boundary face (3 or 6).
    pub fn nodes_per_face(self) -> usize {
        match self {
            SolidKind::Tet4 => 3,
            SolidKind::Tet10 => 6,
        }
    }
}

/// Natural coordinates of the nodes of a tet (for evaluating fields at nodes).
pub fn tet_node_coords(kind: SolidKind) -> Vec<[f64; 3]> {
    let corners = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let mut v = corners.to_vec();
    if kind == SolidKind::Tet10 {
        for &[a, b] in &TET10_EDGES {
            let c = corners;
            v.push([
                0.5 * (c[a][0] + c[b][0]),
                0.5 * (c[a][1] + c[b][1]),
                0.5 * (c[a][2] + c[b][2]),
            ]);
        }
    }
    v
}
