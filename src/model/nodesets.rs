//! Node sets as geometric queries on meshes: surface nodes, insertion areas (RBE2 spiders),
//! cartilage contact pairs (the paper's cartilage-tie joint), hinge points and the support.
//!
//! All queries are pure functions of node coordinates, so they work in any frame as long as
//! the points asked about are in the same frame (use posed forearm nodes, or map the point to
//! the forearm frame). Depends on: the mesher's plain data (`super::mesher`) only.

use std::collections::HashMap;

use nalgebra::{Point3, Vector3};

use super::mesher::{Tet10Mesh, Tissue};

/// The VTK tet10 faces: corners opposite each corner, ordered so that the right-hand normal
/// points out of the element, with their three midside nodes.
const FACES: [([usize; 3], [usize; 3]); 4] = [
    ([1, 2, 3], [5, 9, 8]), // opposite 0
    ([0, 3, 2], [7, 9, 6]), // opposite 1
    ([0, 1, 3], [4, 8, 7]), // opposite 2
    ([0, 2, 1], [6, 5, 4]), // opposite 3
];

/// A boundary face of a tet10 mesh: 3 corners (outward right-hand order), 3 midside nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SurfaceFace {
    /// Corner nodes.
    pub corners: [usize; 3],
    /// Midside nodes of edges (c0,c1), (c1,c2), (c2,c0).
    pub midsides: [usize; 3],
    /// The element the face belongs to.
    pub tet: usize,
}

/// The boundary faces (faces of exactly one element) of a mesh. Faces between parts of one
/// mesh (bone–cartilage, ulna–radius) are interior and not listed.
pub fn surface_faces(mesh: &Tet10Mesh) -> Vec<SurfaceFace> {
    let mut all: Vec<([usize; 3], usize, usize)> = Vec::with_capacity(mesh.tets.len() * 4);
    for (e, t) in mesh.tets.iter().enumerate() {
        for (f, (c, _)) in FACES.iter().enumerate() {
            let mut key = c.map(|i| t[i]);
            key.sort_unstable();
            all.push((key, e, f));
        }
    }
    all.sort_unstable();
    let mut out = Vec::new();
    let mut i = 0;
    while i < all.len() {
        let mut j = i + 1;
        while j < all.len() && all[j].0 == all[i].0 {
            j += 1;
        }
        if j - i == 1 {
            let (_, e, f) = all[i];
            let t = &mesh.tets[e];
            let (c, m) = FACES[f];
            out.push(SurfaceFace {
                corners: c.map(|k| t[k]),
                midsides: m.map(|k| t[k]),
                tet: e,
            });
        }
        i = j;
    }
    out
}

/// Sorted, de-duplicated nodes (corners and midsides) of the given faces.
pub fn face_nodes<'a>(faces: impl IntoIterator<Item = &'a SurfaceFace>) -> Vec<usize> {
    let mut v: Vec<usize> = faces
        .into_iter()
        .flat_map(|f| f.corners.into_iter().chain(f.midsides))
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// Surface nodes of the elements whose part satisfies `part_filter` (e.g. one body, or the
/// cartilage of one body).
pub fn surface_nodes(
    mesh: &Tet10Mesh,
    faces: &[SurfaceFace],
    part_filter: impl Fn(usize) -> bool,
) -> Vec<usize> {
    face_nodes(faces.iter().filter(|f| part_filter(mesh.tet_part[f.tet])))
}

/// Part indices of a body (all its tissues).
pub fn body_parts(mesh: &Tet10Mesh, body: &str) -> Vec<usize> {
    (0..mesh.parts.len())
        .filter(|&p| mesh.parts[p].body == body)
        .collect()
}

/// Part index of a body's tissue, if present.
pub fn part_index(mesh: &Tet10Mesh, body: &str, tissue: Tissue) -> Option<usize> {
    (0..mesh.parts.len()).find(|&p| mesh.parts[p].body == body && mesh.parts[p].tissue == tissue)
}

/// Nodes among `candidates` within `radius` of `point` (coordinates from `nodes`).
pub fn nodes_within(
    nodes: &[[f64; 3]],
    candidates: &[usize],
    point: Point3<f64>,
    radius: f64,
) -> Vec<usize> {
    candidates
        .iter()
        .copied()
        .filter(|&n| (Point3::from(nodes[n]) - point).norm() <= radius)
        .collect()
}

/// The candidate node nearest to `point`, with its distance.
pub fn nearest_node(
    nodes: &[[f64; 3]],
    candidates: &[usize],
    point: Point3<f64>,
) -> Option<(usize, f64)> {
    candidates
        .iter()
        .map(|&n| (n, (Point3::from(nodes[n]) - point).norm()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// An insertion area: the surface nodes of a body within `radius` of `point`; if none is that
/// close (a point just off a coarse staircase surface), the nearest surface node alone.
pub fn insertion_area(
    nodes: &[[f64; 3]],
    body_surface: &[usize],
    point: Point3<f64>,
    radius: f64,
) -> Vec<usize> {
    let v = nodes_within(nodes, body_surface, point, radius);
    if v.is_empty() {
        nearest_node(nodes, body_surface, point)
            .map(|(n, _)| vec![n])
            .unwrap_or_default()
    } else {
        v
    }
}

/// A uniform bucket grid over points for radius queries.
struct Buckets {
    cell: f64,
    map: HashMap<[i64; 3], Vec<usize>>,
}

impl Buckets {
    fn new(points: &[[f64; 3]], ids: &[usize], cell: f64) -> Self {
        let mut map: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        for &i in ids {
            map.entry(Self::key(points[i], cell)).or_default().push(i);
        }
        Self { cell, map }
    }
    fn key(p: [f64; 3], cell: f64) -> [i64; 3] {
        p.map(|x| (x / cell).floor() as i64)
    }
    /// Nearest point within `cell` of `q` (searching the 27 neighbouring buckets).
    fn nearest(&self, points: &[[f64; 3]], q: [f64; 3]) -> Option<(usize, f64)> {
        let k = Self::key(q, self.cell);
        let mut best: Option<(usize, f64)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = self.map.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        for &i in v {
                            let d = (Vector3::from(points[i]) - Vector3::from(q)).norm();
                            if d <= self.cell && best.is_none_or(|(_, b)| d < b) {
                                best = Some((i, d));
                            }
                        }
                    }
                }
            }
        }
        best
    }
}

/// A cartilage tie: a forearm cartilage surface node and the humeral cartilage surface node
/// nearest to it (at the pose the forearm nodes were given in).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPair {
    /// Node of the humerus mesh (the tie's independent node).
    pub humerus_node: usize,
    /// Node of the forearm mesh (dependent: each forearm node appears at most once).
    pub forearm_node: usize,
    /// Distance between the two, mm.
    pub distance_mm: f64,
}

/// Cartilage contact pairs: every forearm cartilage surface node within `max_distance` of a
/// humeral cartilage surface node is paired with the nearest one. `forearm_nodes_world` are
/// the posed forearm nodes (same frame as the humerus nodes). A forearm node is dependent in
/// one pair only, so the pairs can be eliminated exactly as RBE2s.
pub fn contact_pairs(
    humerus_nodes: &[[f64; 3]],
    humerus_cartilage_surface: &[usize],
    forearm_nodes_world: &[[f64; 3]],
    forearm_cartilage_surface: &[usize],
    max_distance: f64,
) -> Vec<ContactPair> {
    let buckets = Buckets::new(humerus_nodes, humerus_cartilage_surface, max_distance);
    forearm_cartilage_surface
        .iter()
        .filter_map(|&f| {
            buckets
                .nearest(humerus_nodes, forearm_nodes_world[f])
                .map(|(h, d)| ContactPair {
                    humerus_node: h,
                    forearm_node: f,
                    distance_mm: d,
                })
        })
        .collect()
}

/// A hinge point on the elbow axis and the articular nodes of each side around it.
#[derive(Debug, Clone, PartialEq)]
pub struct HingePoint {
    /// "medial" or "lateral".
    pub name: &'static str,
    /// Position: elbow centre + offset · axis (world = H; the same point in F coordinates is
    /// offset · axis, and it does not move with the pose).
    pub world: Point3<f64>,
    /// Humerus bone nodes within the hinge radius.
    pub humerus_nodes: Vec<usize>,
    /// Forearm bone nodes within the hinge radius (forearm-frame coordinates:
    /// the distance to a point on the axis does not change with the pose).
    pub forearm_nodes: Vec<usize>,
}

/// Support nodes: nodes of the mesh with y ≥ `y_min` (humerus frame).
pub fn nodes_above_y(mesh: &Tet10Mesh, y_min: f64) -> Vec<usize> {
    (0..mesh.nodes.len())
        .filter(|&n| mesh.nodes[n][1] >= y_min)
        .collect()
}
