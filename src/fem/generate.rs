//! Structured tetrahedral meshes of a box and of a circular cylinder, Tet4 or Tet10, for the
//! verification cases, tests and benches (the elbow's bones are meshed elsewhere).
//!
//! Depends on: [`crate::fem::reference`] (element kinds, Tet10 edges) and the point type of
//! [`crate::fem::mesh`] only. A grid of hexahedral cells is cut into 6 tets each
//! (Kuhn/Freudenthal: one tet per axis permutation along the cell's main diagonal). Cells are
//! mirrored per quadrant about the grid's centre in x and y, which keeps faces conforming
//! (across a face normal to x only the x-mirroring changes, which leaves that face's diagonal
//! alone) and makes every xy-face diagonal point outward, so the corner cells of the
//! square-to-disk map are cut through their flattened corner instead of across it. Tet10
//! midnodes are the points of the twice-finer grid (edge midpoints, face and cell centres), so a
//! curved map gives curved (isoparametric) elements with boundary nodes on the exact surface.

use crate::fem::mesh::Point;
use crate::fem::reference::{SolidKind, TET10_EDGES};

/// A generated mesh.
#[derive(Clone, Debug)]
pub struct GridMesh {
    /// Node coordinates.
    pub nodes: Vec<Point>,
    /// Element kind.
    pub kind: SolidKind,
    /// Connectivity (flat).
    pub connectivity: Vec<usize>,
}

const PERMS: [[usize; 3]; 6] = [
    [0, 1, 2],
    [0, 2, 1],
    [1, 0, 2],
    [1, 2, 0],
    [2, 0, 1],
    [2, 1, 0],
];

fn vol6(a: Point, b: Point, c: Point, d: Point) -> f64 {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let w = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
    u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
        + u[2] * (v[0] * w[1] - v[1] * w[0])
}

/// Mesh the unit cube `[0, 1]³` with `n = [nx, ny, nz]` cells, then map every node through `map`.
/// `straight`: Tet10 midnodes at the midpoints of the mapped corners (straight edges) instead
/// of mapped finer-grid points (curved).
pub fn grid(
    kind: SolidKind,
    n: [usize; 3],
    straight: bool,
    map: &dyn Fn([f64; 3]) -> Point,
) -> GridMesh {
    let f = if kind == SolidKind::Tet10 { 2 } else { 1 };
    let dims = [f * n[0] + 1, f * n[1] + 1, f * n[2] + 1];
    let id = |g: [usize; 3]| (g[2] * dims[1] + g[1]) * dims[0] + g[0];
    let mut nodes = vec![[0.0; 3]; dims[0] * dims[1] * dims[2]];
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let u = [
                    i as f64 / (dims[0] - 1) as f64,
                    j as f64 / (dims[1] - 1) as f64,
                    k as f64 / (dims[2] - 1) as f64,
                ];
                nodes[id([i, j, k])] = map(u);
            }
        }
    }
    let mut conn = Vec::with_capacity(6 * n[0] * n[1] * n[2] * kind.nodes_per_element());
    for ck in 0..n[2] {
        for cj in 0..n[1] {
            for ci in 0..n[0] {
                let cell = [ci, cj, ck];
                // mirror in x and y on the lower half so diagonals point away from the centre
                let mirror = [2 * ci + 1 < n[0], 2 * cj + 1 < n[1], false];
                let corner = |d: [usize; 3]| -> [usize; 3] {
                    let mut g = [0; 3];
                    for a in 0..3 {
                        let dd = if mirror[a] { 1 - d[a] } else { d[a] };
                        g[a] = f * (cell[a] + dd);
                    }
                    g
                };
                for p in PERMS {
                    let mut d = [0usize; 3];
                    let mut path = vec![corner(d)];
                    for &ax in &p {
                        d[ax] = 1;
                        path.push(corner(d));
                    }
                    let x: Vec<Point> = path.iter().map(|&g| nodes[id(g)]).collect();
                    if vol6(x[0], x[1], x[2], x[3]) < 0.0 {
                        path.swap(1, 2);
                    }
                    for g in &path {
                        conn.push(id(*g));
                    }
                    if kind == SolidKind::Tet10 {
                        for &[a, b] in &TET10_EDGES {
                            let (ga, gb) = (path[a], path[b]);
                            conn.push(id([
                                (ga[0] + gb[0]) / 2,
                                (ga[1] + gb[1]) / 2,
                                (ga[2] + gb[2]) / 2,
                            ]));
                        }
                    }
                }
            }
        }
    }
    if kind == SolidKind::Tet10 && straight {
        for el in conn.chunks_exact(10) {
            for (k, &[a, b]) in TET10_EDGES.iter().enumerate() {
                let (xa, xb) = (nodes[el[a]], nodes[el[b]]);
                nodes[el[4 + k]] = [
                    0.5 * (xa[0] + xb[0]),
                    0.5 * (xa[1] + xb[1]),
                    0.5 * (xa[2] + xb[2]),
                ];
            }
        }
    }
    GridMesh {
        nodes,
        kind,
        connectivity: conn,
    }
}

/// A box [0, lx] × [0, ly] × [0, lz].
pub fn box_mesh(kind: SolidKind, size: Point, n: [usize; 3]) -> GridMesh {
    grid(kind, n, true, &|u| {
        [u[0] * size[0], u[1] * size[1], u[2] * size[2]]
    })
}

/// A box whose interior grid corners are moved by up to `amplitude`·cell size in each
/// direction (a deterministic pseudo-random pattern), with straight edges: an irregular mesh for
/// patch tests. Boundary nodes stay where they are.
pub fn perturbed_box(kind: SolidKind, size: Point, n: [usize; 3], amplitude: f64) -> GridMesh {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut m = box_mesh(SolidKind::Tet4, size, n);
    let h = [
        size[0] / n[0] as f64,
        size[1] / n[1] as f64,
        size[2] / n[2] as f64,
    ];
    for p in m.nodes.iter_mut() {
        let interior = (0..3).all(|a| p[a] > 1e-9 * size[a] && p[a] < size[a] * (1.0 - 1e-9));
        let d = [rnd(), rnd(), rnd()];
        if interior {
            for a in 0..3 {
                p[a] += amplitude * h[a] * d[a];
            }
        }
    }
    if kind == SolidKind::Tet4 {
        return m;
    }
    upgrade_to_tet10(&m)
}

/// Tet10 mesh from a Tet4 mesh: one new node at the midpoint of every edge.
pub fn upgrade_to_tet10(m: &GridMesh) -> GridMesh {
    let mut nodes = m.nodes.clone();
    let mut edges = std::collections::HashMap::new();
    let mut conn = Vec::with_capacity(m.connectivity.len() / 4 * 10);
    for el in m.connectivity.chunks_exact(4) {
        conn.extend_from_slice(el);
        for &[a, b] in &TET10_EDGES {
            let key = (el[a].min(el[b]), el[a].max(el[b]));
            let id = *edges.entry(key).or_insert_with(|| {
                let (xa, xb) = (m.nodes[key.0], m.nodes[key.1]);
                nodes.push([
                    0.5 * (xa[0] + xb[0]),
                    0.5 * (xa[1] + xb[1]),
                    0.5 * (xa[2] + xb[2]),
                ]);
                nodes.len() - 1
            });
            conn.push(id);
        }
    }
    GridMesh {
        nodes,
        kind: SolidKind::Tet10,
        connectivity: conn,
    }
}

/// Square [−1, 1]² to the unit disk: a point on the square ring of half-size ρ = max(|s|, |t|)
/// is blended from that square (weight 1 − ρ) to the circle of radius ρ (weight ρ), so the
/// centre stays square-gridded and the boundary lies on the circle.
pub fn square_to_disk(s: f64, t: f64) -> (f64, f64) {
    let rho = s.abs().max(t.abs());
    let len = (s * s + t * t).sqrt();
    if len == 0.0 {
        return (0.0, 0.0);
    }
    let f = (1.0 - rho) + rho * rho / len;
    (s * f, t * f)
}

/// A cylinder of radius `r` and length `l` along z (from z = 0), with `n_across` cells across the
/// diameter and `n_along` cells along the axis. Tet10 elements are curved (boundary nodes on the
/// circle).
pub fn cylinder(kind: SolidKind, r: f64, l: f64, n_across: usize, n_along: usize) -> GridMesh {
    grid(kind, [n_across, n_across, n_along], false, &|u| {
        let (x, y) = square_to_disk(2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
        [r * x, r * y, l * u[2]]
    })
}
