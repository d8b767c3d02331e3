//! Mesh quality: the one Jacobian criterion of the crate, the paper's q = 1 − J_elem/J_ideal
//! (0 for a perfectly shaped element, → 1 as it degenerates, ≥ 1 inverted; the paper accepts
//! q ≤ 0.6, §2.1.4), per element and summarised per block. The sweep reports it, and the mesher
//! keeps every element it snaps within the limit by it.
//!
//! Depends on: [`crate::fem::element::solid`] (det J, element coordinates),
//! [`crate::fem::mesh`] and [`crate::fem::reference`].
//!
//! # Definition ([`scaled_jacobian_distortion`])
//!
//! The paper does not define J_ideal; we read J_elem/J_ideal as the scaled Jacobian of
//! pre-processors:
//!
//! - at each corner of the corner tetrahedron, det[e₁ e₂ e₃] of the three edges meeting there
//!   over |e₁||e₂||e₃|, divided by its value √2/2 for a regular tetrahedron — 1 for a regular
//!   tet, ≤ 0 for an inverted one; the minimum over the four corners (the shape of the element);
//! - for a Tet10 also min/max of det J over its ten nodes (−1 if the largest is ≤ 0): the
//!   distortion curved edges add, 1 for a straight-sided element.
//!
//! J_elem/J_ideal is the smaller of the two, capped at 1, and q = 1 − J_elem/J_ideal. A
//! straight-sided Tet10 therefore scores what its corner tetrahedron scores, to round-off (a
//! Kuhn tetrahedron of a cube: q = 0.42).

use crate::fem::element::solid::{element_coords, point_geometry};
use crate::fem::mesh::{Model, Point};
use crate::fem::reference::{tet_node_coords, SolidKind};
use serde::Serialize;

/// The largest q the paper accepts (§2.1.4).
pub const ACCEPTED_DISTORTION: f64 = 0.6;

fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn norm(a: Point) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn det3(a: Point, b: Point, c: Point) -> f64 {
    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
}

/// q = 1 − J_elem/J_ideal of one element with node coordinates `x` (module doc).
pub fn scaled_jacobian_distortion(kind: SolidKind, x: &[Point]) -> f64 {
    // corner scaled Jacobians of the straight (corner) tet
    let corners = [[0usize, 1, 2, 3], [1, 2, 0, 3], [2, 0, 1, 3], [3, 0, 2, 1]];
    let ideal = std::f64::consts::SQRT_2 / 2.0;
    let mut s_min = f64::INFINITY;
    for c in corners {
        let (a, b, d) = (
            sub(x[c[1]], x[c[0]]),
            sub(x[c[2]], x[c[0]]),
            sub(x[c[3]], x[c[0]]),
        );
        let s = det3(a, b, d) / (norm(a) * norm(b) * norm(d)) / ideal;
        s_min = s_min.min(s);
    }
    if kind == SolidKind::Tet10 {
        let dets: Vec<f64> = tet_node_coords(kind)
            .into_iter()
            .map(|xi| point_geometry(kind, x, xi).det)
            .collect();
        let mx = dets.iter().cloned().fold(f64::MIN, f64::max);
        let mn = dets.iter().cloned().fold(f64::MAX, f64::min);
        if mx > 0.0 {
            s_min = s_min.min(mn / mx);
        } else {
            s_min = s_min.min(-1.0);
        }
    }
    1.0 - s_min.min(1.0)
}

/// Quality summary of one block.
#[derive(Clone, Debug, Serialize)]
pub struct QualitySummary {
    /// Block name.
    pub block: String,
    /// Number of elements.
    pub elements: usize,
    /// Worst (largest) q.
    pub worst: f64,
    /// Mean q.
    pub mean: f64,
    /// Elements with q > [`ACCEPTED_DISTORTION`] (the paper's limit).
    pub above_limit: usize,
    /// Elements with q ≥ 1 (inverted or degenerate).
    pub inverted: usize,
}

/// Per-element q of a block.
pub fn block_quality(model: &Model, block: usize) -> Vec<f64> {
    let b = &model.solids[block];
    (0..b.len())
        .map(|e| {
            let x = element_coords(model, b, e);
            scaled_jacobian_distortion(b.kind, &x[..b.kind.nodes_per_element()])
        })
        .collect()
}

/// Summaries of every block.
pub fn summary(model: &Model) -> Vec<QualitySummary> {
    (0..model.solids.len())
        .map(|bi| {
            let q = block_quality(model, bi);
            let n = q.len().max(1) as f64;
            QualitySummary {
                block: model.solids[bi].name.clone(),
                elements: q.len(),
                worst: q.iter().cloned().fold(0.0, f64::max),
                mean: q.iter().sum::<f64>() / n,
                above_limit: q.iter().filter(|&&v| v > ACCEPTED_DISTORTION).count(),
                inverted: q.iter().filter(|&&v| v >= 1.0).count(),
            }
        })
        .collect()
}
