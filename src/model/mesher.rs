//! A structured-grid tet10 mesher for implicit bodies, with cartilage layers and shared nodes.
//!
//! Method (robust by construction, no surface mesher needed):
//! 1. A grid of cubes of edge h covers the bounding box of all bodies of a segment; the grid is
//!    aligned to multiples of h in the segment's frame, so meshes are reproducible.
//! 2. A cube belongs to the body whose implicit function is most negative at the cube centre
//!    (none if all are ≥ 0). Per body only the largest face-connected set of cubes is kept, so
//!    a body never has loose islands (at coarse h a thin tip may be lost; it is reported).
//! 3. Cartilage: a cube of a body that has a cartilage layer, whose centre is inside one of the
//!    layer's regions, becomes cartilage if its centre is less than the nominal thickness deep
//!    or if it is on the body's boundary (a face neighbour is empty). So the layer is the
//!    outermost part of the body's outer surface in the region, at least one element thick,
//!    and converges to the nominal thickness once h is smaller than it; the joint surfaces
//!    themselves do not move with h.
//! 4. Each cube is split into the 6 Kuhn (Freudenthal) tetrahedra along its main diagonal;
//!    this split is conforming across the whole grid, so all bodies and tissues of a segment
//!    share nodes wherever their cubes touch (bone–cartilage, ulna–radius): the paper's
//!    coincident nodes, without any tie. Then (4b) every corner node on the outer surface is
//!    snapped onto the implicit surface, each move kept only as far as every tet around it stays
//!    within the paper's limit of the one Jacobian criterion,
//!    [`crate::fem::quality::scaled_jacobian_distortion`] (unsnapped Kuhn tets score 0.42).
//! 5. Midside nodes are added once per edge, at its midpoint → tet10 (straight-sided).
//!
//! Tet10 node order: VTK's quadratic tetra ([`crate::fem::reference`] draws it), positive
//! orientation det[p1−p0, p2−p0, p3−p0] > 0.
//!
//! Depends on: `crate::fem` for the reference element (the Tet10 edges), the corner-tet volume
//! and the quality criterion, and the bone shapes and primitives ([`super::bones`],
//! [`super::shape_spec`]). It implements [`Implicit`] for them; otherwise it is plain numerics
//! (std, nalgebra and rayon) and knows nothing of muscles or files.

use crate::fem::element::solid::{corner_det, corner_volume};
use crate::fem::quality::{scaled_jacobian_distortion, ACCEPTED_DISTORTION};
use crate::fem::reference::{SolidKind, TET10_EDGES};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

/// Something with an implicit function (< 0 inside) and a bounding box.
pub trait Implicit: Sync {
    /// The implicit function at `p`.
    fn sdf(&self, p: Point3<f64>) -> f64;
    /// A box containing the shape: (min, max).
    fn bounds(&self) -> (Point3<f64>, Point3<f64>);
}

impl Implicit for super::bones::BodyShape {
    fn sdf(&self, p: Point3<f64>) -> f64 {
        super::bones::BodyShape::sdf(self, p)
    }
    fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        super::bones::BodyShape::bounds(self)
    }
}

impl Implicit for super::bones::Primitive {
    fn sdf(&self, p: Point3<f64>) -> f64 {
        super::bones::Primitive::sdf(self, p)
    }
    fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        super::bones::Primitive::bounds(self)
    }
}

/// Tissue of an element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tissue {
    /// Bone (Table 1: E 17200 MPa).
    Bone,
    /// Cartilage (Table 1: E 8 MPa).
    Cartilage,
}

/// A cartilage layer to mesh on a body.
#[derive(Clone, Copy)]
pub struct CartilageLayer<'a> {
    /// Nominal thickness, mm.
    pub thickness_mm: f64,
    /// The articular region: the layer lies where this is < 0.
    pub region: &'a dyn Implicit,
}

/// One body to mesh.
#[derive(Clone, Copy)]
pub struct MeshBody<'a> {
    /// Body name (e.g. "ulna").
    pub name: &'a str,
    /// Outer surface of the body (bone + cartilage).
    pub shape: &'a dyn Implicit,
    /// Cartilage layer, if any.
    pub cartilage: Option<CartilageLayer<'a>>,
}

/// A group of elements of one body and one tissue.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Part {
    /// Body name.
    pub body: String,
    /// Tissue.
    pub tissue: Tissue,
}

/// A tet10 mesh of one segment (one or more bodies sharing nodes), in the segment's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Tet10Mesh {
    /// Grid spacing h used, mm.
    pub h_mm: f64,
    /// Node coordinates, mm.
    pub nodes: Vec<[f64; 3]>,
    /// Elements, VTK tet10 order (see the module doc).
    pub tets: Vec<[usize; 10]>,
    /// Part (index into `parts`) of each element.
    pub tet_part: Vec<usize>,
    /// Parts: for each body, its bone part then (if any) its cartilage part.
    pub parts: Vec<Part>,
    /// Cubes dropped per body because they were not connected to the body's main piece.
    pub dropped_cells: Vec<usize>,
    /// Number of corner nodes: indices `0..corners` are corners, the rest midside nodes.
    pub corners: usize,
}

struct Grid {
    origin: Point3<f64>,
    h: f64,
    n: [usize; 3], // cells per axis
}

impl Grid {
    fn cell_ijk(&self, c: usize) -> [usize; 3] {
        let i = c % self.n[0];
        let j = (c / self.n[0]) % self.n[1];
        let k = c / (self.n[0] * self.n[1]);
        [i, j, k]
    }
    fn centre(&self, [i, j, k]: [usize; 3]) -> Point3<f64> {
        self.origin + Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * self.h
    }
    fn vertex_index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * (self.n[1] + 1) + j) * (self.n[0] + 1) + i
    }
    fn vertex_count(&self) -> usize {
        (self.n[0] + 1) * (self.n[1] + 1) * (self.n[2] + 1)
    }
    fn cell_count(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }
    /// Face neighbours of cell c (fewer at the grid boundary).
    fn neighbours(&self, c: usize, out: &mut Vec<usize>) {
        out.clear();
        let [i, j, k] = self.cell_ijk(c);
        if i > 0 {
            out.push(c - 1);
        }
        if i + 1 < self.n[0] {
            out.push(c + 1);
        }
        let sy = self.n[0];
        if j > 0 {
            out.push(c - sy);
        }
        if j + 1 < self.n[1] {
            out.push(c + sy);
        }
        let sz = self.n[0] * self.n[1];
        if k > 0 {
            out.push(c - sz);
        }
        if k + 1 < self.n[2] {
            out.push(c + sz);
        }
    }
}

/// The six Kuhn tetrahedra of a cube, as corner bit codes (bit 0 = +x, 1 = +y, 2 = +z): each is
/// the path 0 → e_a → e_a + e_b → 7 for a permutation (a, b, c) of the axes.
const KUHN: [[u8; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 1, 5, 7],
    [0, 2, 3, 7],
    [0, 2, 6, 7],
    [0, 4, 5, 7],
    [0, 4, 6, 7],
];

/// Meshes bodies that share one grid (one segment). `h` in mm, > 0.
pub fn mesh_bodies(bodies: &[MeshBody<'_>], h: f64) -> Tet10Mesh {
    assert!(h > 0.0 && h.is_finite(), "mesh size must be positive");
    assert!(!bodies.is_empty() && bodies.len() < 255);
    let (mut lo, mut hi) = bodies[0].shape.bounds();
    for b in &bodies[1..] {
        let (a, c) = b.shape.bounds();
        lo = lo.inf(&a);
        hi = hi.sup(&c);
    }
    let origin = Point3::from((lo.coords / h).map(|x| x.floor() - 1.0) * h);
    let n = [0, 1, 2].map(|d| (((hi[d] - origin[d]) / h).ceil() as usize + 1).max(1));
    let grid = Grid { origin, h, n };

    // 1–2. Classify cube centres: label 0 = empty, k + 1 = body k; keep the depth φ.
    let slab = n[0] * n[1];
    let mut label = vec![0u8; grid.cell_count()];
    let mut depth = vec![0.0f64; grid.cell_count()];
    label
        .par_chunks_mut(slab)
        .zip(depth.par_chunks_mut(slab))
        .enumerate()
        .for_each(|(k, (lab, dep))| {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let x = grid.centre([i, j, k]);
                    let mut best = (0u8, 0.0f64);
                    for (b, body) in bodies.iter().enumerate() {
                        let phi = body.shape.sdf(x);
                        if phi < 0.0 && (best.0 == 0 || phi < best.1) {
                            best = ((b + 1) as u8, phi);
                        }
                    }
                    lab[j * n[0] + i] = best.0;
                    dep[j * n[0] + i] = best.1;
                }
            }
        });

    // Largest face-connected piece per body.
    let mut dropped_cells = vec![0usize; bodies.len()];
    keep_largest_pieces(&grid, &mut label, &mut dropped_cells);

    // 3. Parts and cartilage.
    let mut parts = Vec::new();
    let mut bone_part = Vec::new();
    let mut cart_part = Vec::new();
    for b in bodies {
        bone_part.push(parts.len());
        parts.push(Part {
            body: b.name.to_string(),
            tissue: Tissue::Bone,
        });
        if b.cartilage.is_some() {
            cart_part.push(Some(parts.len()));
            parts.push(Part {
                body: b.name.to_string(),
                tissue: Tissue::Cartilage,
            });
        } else {
            cart_part.push(None);
        }
    }
    let cell_part: Vec<usize> = (0..grid.cell_count())
        .into_par_iter()
        .map_init(Vec::new, |nb, c| {
            let l = label[c];
            if l == 0 {
                return usize::MAX;
            }
            let b = (l - 1) as usize;
            if let (Some(layer), Some(cp)) = (bodies[b].cartilage, cart_part[b]) {
                let x = grid.centre(grid.cell_ijk(c));
                if layer.region.sdf(x) < 0.0 {
                    if depth[c] > -layer.thickness_mm {
                        return cp;
                    }
                    grid.neighbours(c, nb);
                    if nb.len() < 6 || nb.iter().any(|&m| label[m] == 0) {
                        return cp;
                    }
                }
            }
            bone_part[b]
        })
        .collect();

    // 4. Corner nodes and Kuhn tets.
    let mut vmap = vec![u32::MAX; grid.vertex_count()];
    let mut nodes: Vec<[f64; 3]> = Vec::new();
    let mut corner_tets: Vec<([usize; 4], [u8; 4], usize)> = Vec::new();
    let mut tet_part = Vec::new();
    for (c, &part) in cell_part.iter().enumerate() {
        if part == usize::MAX {
            continue;
        }
        let [i, j, k] = grid.cell_ijk(c);
        let mut cv = [0usize; 8];
        for (bits, slot) in cv.iter_mut().enumerate() {
            let (di, dj, dk) = (bits & 1, (bits >> 1) & 1, (bits >> 2) & 1);
            let g = grid.vertex_index(i + di, j + dj, k + dk);
            if vmap[g] == u32::MAX {
                vmap[g] = nodes.len() as u32;
                let p = grid.origin
                    + Vector3::new((i + di) as f64, (j + dj) as f64, (k + dk) as f64) * h;
                nodes.push([p.x, p.y, p.z]);
            }
            *slot = vmap[g] as usize;
        }
        let base = grid.vertex_index(i, j, k);
        for kt in KUHN {
            let mut codes = kt;
            // Kuhn tets of odd permutations come out negatively oriented: swap 1 and 2.
            let unit_cube_corner =
                |b: u8| [(b & 1) as f64, ((b >> 1) & 1) as f64, ((b >> 2) & 1) as f64];
            if corner_det(&codes.map(unit_cube_corner)) < 0.0 {
                codes.swap(1, 2);
            }
            let corners = codes.map(|b| cv[b as usize]);
            corner_tets.push((corners, codes, base));
            tet_part.push(part);
        }
    }
    let corners = nodes.len();

    // 4b. Snap the outer surface onto the bodies: staircase faces are an O(h) error in the
    // bones' cross-sections (and so in their bending stiffness); moving each boundary corner
    // to the zero level set makes it O(h²).
    snap_boundary(&grid, &cell_part, &vmap, bodies, &mut nodes, &corner_tets);

    // 5. Midside nodes, one per grid edge: a Kuhn edge joins corner codes a ⊂ b of one cube,
    // so (grid vertex of a, b ^ a) names it uniquely across the grid.
    let gx = grid.n[0] + 1;
    let gxy = gx * (grid.n[1] + 1);
    let vertex_of = |base: usize, code: u8| {
        base + (code & 1) as usize
            + ((code >> 1) & 1) as usize * gx
            + ((code >> 2) & 1) as usize * gxy
    };
    let mut emap = vec![u32::MAX; grid.vertex_count() * 7];
    let mut tets = Vec::with_capacity(corner_tets.len());
    for (cn, codes, base) in &corner_tets {
        let mut t = [0usize; 10];
        t[..4].copy_from_slice(cn);
        for (e, [a, b]) in TET10_EDGES.iter().enumerate() {
            let (ca, cb) = (codes[*a], codes[*b]);
            let (low, high, na, nb) = if ca & cb == ca {
                (ca, cb, cn[*a], cn[*b])
            } else {
                (cb, ca, cn[*b], cn[*a])
            };
            let key = vertex_of(*base, low) * 7 + (high ^ low) as usize - 1;
            if emap[key] == u32::MAX {
                emap[key] = nodes.len() as u32;
                let (pa, pb) = (nodes[na], nodes[nb]);
                nodes.push([
                    0.5 * (pa[0] + pb[0]),
                    0.5 * (pa[1] + pb[1]),
                    0.5 * (pa[2] + pb[2]),
                ]);
            }
            t[4 + e] = emap[key] as usize;
        }
        tets.push(t);
    }

    Tet10Mesh {
        h_mm: h,
        nodes,
        tets,
        tet_part,
        parts,
        dropped_cells,
        corners,
    }
}

fn keep_largest_pieces(grid: &Grid, label: &mut [u8], dropped: &mut [usize]) {
    let mut comp = vec![u32::MAX; label.len()];
    let mut sizes: Vec<(u8, usize)> = Vec::new();
    let mut stack = Vec::new();
    let mut nb = Vec::new();
    for start in 0..label.len() {
        if label[start] == 0 || comp[start] != u32::MAX {
            continue;
        }
        let id = sizes.len() as u32;
        let l = label[start];
        let mut size = 0;
        comp[start] = id;
        stack.push(start);
        while let Some(c) = stack.pop() {
            size += 1;
            grid.neighbours(c, &mut nb);
            for &m in &nb {
                if label[m] == l && comp[m] == u32::MAX {
                    comp[m] = id;
                    stack.push(m);
                }
            }
        }
        sizes.push((l, size));
    }
    // The largest piece of each label survives.
    let mut best: Vec<Option<(u32, usize)>> = vec![None; 256];
    for (id, &(l, size)) in sizes.iter().enumerate() {
        if best[l as usize].is_none_or(|(_, s)| size > s) {
            best[l as usize] = Some((id as u32, size));
        }
    }
    for (c, l) in label.iter_mut().enumerate() {
        if *l == 0 {
            continue;
        }
        let keep = best[*l as usize].map(|(id, _)| id);
        if Some(comp[c]) != keep {
            dropped[(*l - 1) as usize] += 1;
            *l = 0;
        }
    }
}

/// Largest snap move, as a fraction of h: beyond half a cell a corner would cross its
/// neighbours.
const SNAP_LIMIT: f64 = 0.5;

/// Moves every corner node on the segment's outer surface (a grid vertex with an empty cell
/// around it) to the nearest point of the union of the bodies, φ = min_b sdf_b = 0, by one
/// Newton step p − φ∇φ/|∇φ|² capped at [`SNAP_LIMIT`]·h. Moves that would invert a tet or
/// push it past the paper's quality limit (q ≤ [`ACCEPTED_DISTORTION`] of
/// [`scaled_jacobian_distortion`]; an unsnapped Kuhn tet has 0.42) are halved until they do not
/// (or undone), so the mesh keeps every element within the limit.
fn snap_boundary(
    grid: &Grid,
    cell_part: &[usize],
    vmap: &[u32],
    bodies: &[MeshBody<'_>],
    nodes: &mut [[f64; 3]],
    corner_tets: &[([usize; 4], [u8; 4], usize)],
) {
    let h = grid.h;
    let [nx, ny, nz] = grid.n;
    let cell_kept = |i: isize, j: isize, k: isize| -> bool {
        if i < 0 || j < 0 || k < 0 || i >= nx as isize || j >= ny as isize || k >= nz as isize {
            return false;
        }
        let c = (k as usize * ny + j as usize) * nx + i as usize;
        cell_part[c] != usize::MAX
    };
    let phi = |p: Point3<f64>| {
        bodies
            .iter()
            .map(|b| b.shape.sdf(p))
            .fold(f64::INFINITY, f64::min)
    };
    // Boundary corners and their proposed moves.
    let mut moves: Vec<(usize, Vector3<f64>)> = Vec::new();
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                let g = grid.vertex_index(i, j, k);
                if vmap[g] == u32::MAX {
                    continue;
                }
                let (i, j, k) = (i as isize, j as isize, k as isize);
                let on_surface = (0..8).any(|b| {
                    !cell_kept(
                        i - 1 + (b & 1),
                        j - 1 + ((b >> 1) & 1),
                        k - 1 + ((b >> 2) & 1),
                    )
                });
                if !on_surface {
                    continue;
                }
                let n = vmap[g] as usize;
                let p = Point3::from(nodes[n]);
                let d = 1e-3 * h;
                let grad = Vector3::from_fn(|axis, _| {
                    let mut e = Vector3::zeros();
                    e[axis] = d;
                    (phi(p + e) - phi(p - e)) / (2.0 * d)
                });
                let g2 = grad.norm_squared();
                if g2 < 1e-12 {
                    continue;
                }
                let mut step = -grad * (phi(p) / g2);
                if step.norm() > SNAP_LIMIT * h {
                    step *= SNAP_LIMIT * h / step.norm();
                }
                moves.push((n, step));
            }
        }
    }
    let mut node_tets: std::collections::BTreeMap<usize, Vec<usize>> =
        moves.iter().map(|&(n, _)| (n, Vec::new())).collect();
    for (t, (cn, _, _)) in corner_tets.iter().enumerate() {
        for n in cn {
            if let Some(list) = node_tets.get_mut(n) {
                list.push(t);
            }
        }
    }
    let original: Vec<[f64; 3]> = moves.iter().map(|&(n, _)| nodes[n]).collect();
    let mut scale = vec![1.0_f64; moves.len()];
    let index: std::collections::BTreeMap<usize, usize> = moves
        .iter()
        .enumerate()
        .map(|(m, &(n, _))| (n, m))
        .collect();
    let apply = |nodes: &mut [[f64; 3]], scale: &[f64]| {
        for (m, &(n, step)) in moves.iter().enumerate() {
            let p = Vector3::from(original[m]) + step * scale[m];
            nodes[n] = [p.x, p.y, p.z];
        }
    };
    let violators = |nodes: &[[f64; 3]]| {
        let mut bad = std::collections::BTreeSet::new();
        for list in node_tets.values() {
            for &t in list {
                let cn = corner_tets[t].0;
                let x = cn.map(|c| nodes[c]);
                let q = scaled_jacobian_distortion(SolidKind::Tet4, &x);
                if corner_volume(&x) <= 0.0 || q > ACCEPTED_DISTORTION {
                    bad.extend(cn.iter().filter_map(|c| index.get(c).copied()));
                }
            }
        }
        bad
    };
    // Halve the moves around offending tets a few times, then undo what still offends — until
    // nothing does (undoing all of a tet's moves restores a Kuhn tet, so this ends).
    for round in 0.. {
        apply(nodes, &scale);
        let bad = violators(nodes);
        if bad.is_empty() {
            return;
        }
        for m in bad {
            scale[m] = if round < 6 { scale[m] * 0.5 } else { 0.0 };
        }
    }
}

/// Mean-ratio shape quality of the corner tet: 12 (3V)^{2/3} / Σ edge², 1 for the regular
/// tetrahedron, 0 for a flat one (a Kuhn tet scores 0.76).
pub fn mean_ratio(p: [[f64; 3]; 4]) -> f64 {
    let v = corner_volume(&p);
    let mut sum = 0.0;
    for a in 0..4 {
        for b in a + 1..4 {
            sum += (Vector3::from(p[a]) - Vector3::from(p[b])).norm_squared();
        }
    }
    12.0 * (3.0 * v.abs()).powf(2.0 / 3.0) / sum * v.signum()
}

/// Summary of element quality over a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualitySummary {
    /// Number of elements.
    pub elements: usize,
    /// Smallest corner-tet volume, mm³ (must be > 0).
    pub min_volume_mm3: f64,
    /// Largest q of the Jacobian criterion, [`scaled_jacobian_distortion`] (the measure behind
    /// the sweep's `mesh.worst_quality`).
    pub worst_distortion: f64,
    /// Elements whose q exceeds [`ACCEPTED_DISTORTION`] = 0.6 (the paper's limit).
    pub above_0_6: usize,
    /// Smallest mean ratio.
    pub min_mean_ratio: f64,
}

/// Element quality of a mesh.
pub fn quality(mesh: &Tet10Mesh) -> QualitySummary {
    let per: Vec<(f64, f64, f64)> = mesh
        .tets
        .par_iter()
        .map(|t| {
            let x: [[f64; 3]; 10] = t.map(|i| mesh.nodes[i]);
            let c = [x[0], x[1], x[2], x[3]];
            (
                corner_volume(&c),
                scaled_jacobian_distortion(SolidKind::Tet10, &x),
                mean_ratio(c),
            )
        })
        .collect();
    QualitySummary {
        elements: per.len(),
        min_volume_mm3: per.iter().map(|q| q.0).fold(f64::INFINITY, f64::min),
        worst_distortion: per.iter().map(|q| q.1).fold(f64::NEG_INFINITY, f64::max),
        above_0_6: per.iter().filter(|q| q.1 > ACCEPTED_DISTORTION).count(),
        min_mean_ratio: per.iter().map(|q| q.2).fold(f64::INFINITY, f64::min),
    }
}

/// Volume of each part of a mesh, mm³ (straight-sided elements: corner-tet volumes).
pub fn part_volumes(mesh: &Tet10Mesh) -> Vec<f64> {
    let mut v = vec![0.0; mesh.parts.len()];
    for (t, &p) in mesh.tets.iter().zip(&mesh.tet_part) {
        v[p] += corner_volume(&[t[0], t[1], t[2], t[3]].map(|i| mesh.nodes[i]));
    }
    v
}

/// Number of node-connected components of the elements selected by `keep` (all if None).
pub fn connected_components(mesh: &Tet10Mesh, keep: Option<&dyn Fn(usize) -> bool>) -> usize {
    let mut parent: Vec<usize> = (0..mesh.nodes.len()).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    let mut used = vec![false; mesh.nodes.len()];
    for (e, t) in mesh.tets.iter().enumerate() {
        if keep.is_some_and(|k| !k(e)) {
            continue;
        }
        let r0 = find(&mut parent, t[0]);
        used[t[0]] = true;
        for &n in &t[1..] {
            used[n] = true;
            let r = find(&mut parent, n);
            if r != r0 {
                parent[r] = r0;
            }
        }
    }
    let mut roots = std::collections::BTreeSet::new();
    for (n, &u) in used.iter().enumerate() {
        if u {
            roots.insert(find(&mut parent, n));
        }
    }
    roots.len()
}
