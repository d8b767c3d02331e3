//! Assembly of the reduced stiffness `K_r = T_fᵀ K T_f` straight from element matrices, into an
//! upper-triangular CSC matrix whose sparsity pattern is built once and whose values are refilled
//! whenever geometry or properties change (fenris' pattern-once, fill-many design).
//!
//! Depends on: [`crate::fem::element`], [`crate::fem::dofs`], [`crate::fem::constraint`],
//! [`crate::fem::mesh`]. Parallel fill: element matrices are computed in parallel batches (rayon)
//! and scattered in element order, so the parallel result is bitwise the serial one.

use crate::fem::constraint::Reduction;
use crate::fem::dofs::DofMap;
use crate::fem::element::{rod, solid, spring};
use crate::fem::mesh::{Model, Point};
use rayon::prelude::*;

/// One element of any kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElemRef {
    /// Element `e` of solid block `block`.
    Solid {
        /// Block index.
        block: u32,
        /// Element index within the block.
        e: u32,
    },
    /// Rod index.
    Rod(u32),
    /// Spring index.
    Spring(u32),
}

/// Every stiffness-bearing element of the model, in a fixed order.
pub fn elements(model: &Model) -> Vec<ElemRef> {
    let mut v = Vec::new();
    for (b, blk) in model.solids.iter().enumerate() {
        for e in 0..blk.len() {
            v.push(ElemRef::Solid {
                block: b as u32,
                e: e as u32,
            });
        }
    }
    v.extend((0..model.rods.len()).map(|i| ElemRef::Rod(i as u32)));
    v.extend((0..model.springs.len()).map(|i| ElemRef::Spring(i as u32)));
    v
}

/// Full DOFs of an element, in its local order, into `out`.
pub fn element_dofs(model: &Model, dofs: &DofMap, e: ElemRef, out: &mut Vec<usize>) {
    out.clear();
    let push_node = |n: usize, out: &mut Vec<usize>| {
        for c in 0..3 {
            out.push(dofs.translation(n, c));
        }
    };
    match e {
        ElemRef::Solid { block, e } => {
            for &n in model.solids[block as usize].element(e as usize) {
                push_node(n, out);
            }
        }
        ElemRef::Rod(i) => {
            let r = &model.rods[i as usize];
            push_node(r.nodes[0], out);
            push_node(r.nodes[1], out);
        }
        ElemRef::Spring(i) => {
            let s = &model.springs[i as usize];
            push_node(s.node, out);
            if let Some(o) = s.other {
                push_node(o, out);
            }
        }
    }
}

/// Element stiffness (row-major, size nd×nd with nd = number of element DOFs) into `k`;
/// returns nd and the smallest det J (∞ for non-solids).
pub fn element_matrix(model: &Model, e: ElemRef, k: &mut Vec<f64>) -> (usize, f64) {
    match e {
        ElemRef::Solid { block, e } => {
            let b = &model.solids[block as usize];
            let nd = 3 * b.kind.nodes_per_element();
            k.resize(nd * nd, 0.0);
            let x = solid::element_coords(model, b, e as usize);
            let d = solid::stiffness(b.kind, &x, &b.material, k);
            (nd, d)
        }
        ElemRef::Rod(i) => {
            let r = &model.rods[i as usize];
            k.resize(36, 0.0);
            if r.enabled {
                rod::stiffness(
                    model.nodes[r.nodes[0]],
                    model.nodes[r.nodes[1]],
                    &r.section,
                    k,
                );
            } else {
                k.fill(0.0);
            }
            (6, f64::INFINITY)
        }
        ElemRef::Spring(i) => {
            let s = &model.springs[i as usize];
            let nd = if s.other.is_some() { 6 } else { 3 };
            k.resize(nd * nd, 0.0);
            spring::stiffness(s.stiffness, s.other.is_none(), k);
            (nd, f64::INFINITY)
        }
    }
}

/// Upper-triangular CSC sparsity pattern of the reduced matrix (rows sorted in each column).
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// Dimension.
    pub n: usize,
    /// Column pointers (n + 1).
    pub col_ptr: Vec<usize>,
    /// Row indices.
    pub row_idx: Vec<usize>,
}

impl Pattern {
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }
    /// Position of entry (row, col), row ≤ col.
    #[inline]
    pub fn position(&self, row: usize, col: usize) -> usize {
        let s = self.col_ptr[col];
        let rows = &self.row_idx[s..self.col_ptr[col + 1]];
        s + rows.binary_search(&row).expect("entry in pattern")
    }
}

/// The group (node, or n_nodes + spider) a free unknown belongs to: the vertices of the graph a
/// nested-dissection ordering works on.
pub fn free_groups(dofs: &DofMap, red: &Reduction) -> (Vec<usize>, usize) {
    let nn = dofs.n_nodes();
    let g = red
        .free_to_full
        .iter()
        .map(|&d| match dofs.describe(d) {
            (Some(n), _) => n,
            (None, s) => nn + s,
        })
        .collect();
    (g, nn + dofs.spiders.len())
}

/// Free masters an element touches, sorted and unique.
fn element_masters(red: &Reduction, eds: &[usize], out: &mut Vec<usize>) {
    out.clear();
    for &d in eds {
        for (m, _) in red.row(d) {
            if m < red.n_free {
                out.push(m);
            }
        }
    }
    out.sort_unstable();
    out.dedup();
}

/// Build the pattern: node-level (group) adjacency first, then expanded to DOFs — a tet10 node
/// meets ~30 others, so this is far smaller than collecting DOF pairs.
pub fn build_pattern(model: &Model, dofs: &DofMap, red: &Reduction, elems: &[ElemRef]) -> Pattern {
    let n = red.n_free;
    let (group, ng) = free_groups(dofs, red);
    let mut group_dofs: Vec<Vec<usize>> = vec![Vec::new(); ng];
    for (r, &g) in group.iter().enumerate() {
        group_dofs[g].push(r);
    }
    let mut nbr: Vec<Vec<u32>> = vec![Vec::new(); ng];
    let mut eds = Vec::new();
    let mut ms = Vec::new();
    let mut gs: Vec<usize> = Vec::new();
    for &e in elems {
        element_dofs(model, dofs, e, &mut eds);
        element_masters(red, &eds, &mut ms);
        gs.clear();
        gs.extend(ms.iter().map(|&m| group[m]));
        gs.sort_unstable();
        gs.dedup();
        for &a in &gs {
            for &b in &gs {
                nbr[a].push(b as u32);
            }
        }
    }
    for (g, l) in nbr.iter_mut().enumerate() {
        l.push(g as u32);
        l.sort_unstable();
        l.dedup();
    }
    let mut col_ptr = Vec::with_capacity(n + 1);
    col_ptr.push(0);
    let mut row_idx = Vec::new();
    let mut rows = Vec::new();
    for j in 0..n {
        rows.clear();
        for &h in &nbr[group[j]] {
            rows.extend(group_dofs[h as usize].iter().copied().filter(|&i| i <= j));
        }
        rows.sort_unstable();
        row_idx.extend_from_slice(&rows);
        col_ptr.push(row_idx.len());
    }
    Pattern {
        n,
        col_ptr,
        row_idx,
    }
}

/// Scatter one element matrix (DOFs `eds`, row-major nd × nd) into the reduced values: T_eᵀ K T_e
/// over the element's free masters.
pub fn scatter(
    red: &Reduction,
    pat: &Pattern,
    eds: &[usize],
    nd: usize,
    k: &[f64],
    values: &mut [f64],
) {
    if eds.iter().all(|&d| red.is_identity_row(d)) {
        for (a, &da) in eds.iter().enumerate() {
            let ma = red.idx[red.ptr[da]];
            if ma >= red.n_free {
                continue;
            }
            for (b, &db) in eds.iter().enumerate() {
                let mb = red.idx[red.ptr[db]];
                if mb >= red.n_free || ma > mb {
                    continue;
                }
                let v = k[a * nd + b];
                if v != 0.0 {
                    values[pat.position(ma, mb)] += v;
                }
            }
        }
        return;
    }
    // General case: K_m = Tₑᵀ K Tₑ over the element's free masters.
    let mut ms: Vec<usize> = Vec::new();
    element_masters(red, eds, &mut ms);
    let nm = ms.len();
    let mut t = vec![0.0; nd * nm];
    for (a, &d) in eds.iter().enumerate() {
        for (m, c) in red.row(d) {
            if m < red.n_free {
                let p = ms.binary_search(&m).expect("master");
                t[a * nm + p] += c;
            }
        }
    }
    let mut kt = vec![0.0; nd * nm];
    for a in 0..nd {
        for b in 0..nd {
            let kab = k[a * nd + b];
            if kab == 0.0 {
                continue;
            }
            for p in 0..nm {
                kt[a * nm + p] += kab * t[b * nm + p];
            }
        }
    }
    for p in 0..nm {
        for q in p..nm {
            let mut v = 0.0;
            for a in 0..nd {
                v += t[a * nm + p] * kt[a * nm + q];
            }
            if v != 0.0 {
                let (r, c) = (ms[p], ms[q]);
                values[pat.position(r.min(c), r.max(c))] += v;
            }
        }
    }
}

/// Summary of one fill.
#[derive(Clone, Copy, Debug, Default)]
pub struct FillInfo {
    /// Smallest det J over all solid quadrature points (≤ 0: an inverted element).
    pub min_det_j: f64,
}

/// Fill `values` (length `pat.nnz()`) with K_r for the model's current geometry.
pub fn fill(
    model: &Model,
    dofs: &DofMap,
    red: &Reduction,
    elems: &[ElemRef],
    pat: &Pattern,
    values: &mut [f64],
    parallel: bool,
) -> FillInfo {
    values.fill(0.0);
    let mut min_det = f64::INFINITY;
    if !parallel {
        let mut eds = Vec::new();
        let mut k = Vec::new();
        for &e in elems {
            element_dofs(model, dofs, e, &mut eds);
            let (nd, d) = element_matrix(model, e, &mut k);
            min_det = min_det.min(d);
            scatter(red, pat, &eds, nd, &k, values);
        }
    } else {
        const BATCH: usize = 4096;
        for chunk in elems.chunks(BATCH) {
            let mats: Vec<(Vec<usize>, usize, Vec<f64>, f64)> = chunk
                .par_iter()
                .map(|&e| {
                    let mut eds = Vec::new();
                    let mut k = Vec::new();
                    element_dofs(model, dofs, e, &mut eds);
                    let (nd, d) = element_matrix(model, e, &mut k);
                    (eds, nd, k, d)
                })
                .collect();
            for (eds, nd, k, d) in &mats {
                min_det = min_det.min(*d);
                scatter(red, pat, eds, *nd, k, values);
            }
        }
    }
    FillInfo { min_det_j: min_det }
}

/// y = K_r x for the symmetric matrix stored as its upper triangle.
pub fn sym_matvec(pat: &Pattern, values: &[f64], x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    for j in 0..pat.n {
        for p in pat.col_ptr[j]..pat.col_ptr[j + 1] {
            let i = pat.row_idx[p];
            let v = values[p];
            y[i] += v * x[j];
            if i != j {
                y[j] += v * x[i];
            }
        }
    }
}

/// Full-space product K·u, element by element (no reduction): internal nodal forces.
pub fn apply_full(model: &Model, dofs: &DofMap, elems: &[ElemRef], u: &[f64]) -> Vec<f64> {
    let parts: Vec<Vec<(usize, f64)>> = elems
        .par_chunks(2048)
        .map(|chunk| {
            let mut out = Vec::new();
            let mut eds = Vec::new();
            let mut k = Vec::new();
            for &e in chunk {
                element_dofs(model, dofs, e, &mut eds);
                if eds.iter().all(|&d| u[d] == 0.0) {
                    continue;
                }
                let (nd, _) = element_matrix(model, e, &mut k);
                for a in 0..nd {
                    let s: f64 = (0..nd).map(|b| k[a * nd + b] * u[eds[b]]).sum();
                    out.push((eds[a], s));
                }
            }
            out
        })
        .collect();
    let mut f = vec![0.0; dofs.n_full()];
    for p in parts {
        for (d, v) in p {
            f[d] += v;
        }
    }
    f
}

/// Full-space load vector of a uniform acceleration `g` (mm/s²) on every solid block:
/// f = Σ_e ∫ Nᵀ ρ g dV.
pub fn gravity_full(model: &Model, dofs: &DofMap, g: Point) -> Vec<f64> {
    let mut f = vec![0.0; dofs.n_full()];
    for b in &model.solids {
        let rho = b.material.density;
        if rho == 0.0 {
            continue;
        }
        let bf = [rho * g[0], rho * g[1], rho * g[2]];
        let nn = b.kind.nodes_per_element();
        let parts: Vec<Vec<f64>> = (0..b.len())
            .into_par_iter()
            .map(|e| {
                let x = solid::element_coords(model, b, e);
                let mut fe = vec![0.0; 3 * nn];
                solid::body_force(b.kind, &x[..nn], bf, &mut fe);
                fe
            })
            .collect();
        for (e, fe) in parts.iter().enumerate() {
            for (a, &n) in b.element(e).iter().enumerate() {
                for c in 0..3 {
                    f[dofs.translation(n, c)] += fe[3 * a + c];
                }
            }
        }
    }
    f
}

/// Stiffness couplings with selected fixed DOFs: for every fixed DOF p with `wanted[p]`, the
/// entries K[m, p] of T_allᵀ K T_all, where m runs over free unknowns and fixed DOFs alike (master
/// indices, [`Reduction`]). Returned per wanted column as (master, value) lists, summed.
/// Elements that touch no wanted DOF are skipped before their matrix is computed.
pub fn fixed_coupling(
    model: &Model,
    dofs: &DofMap,
    red: &Reduction,
    elems: &[ElemRef],
    wanted: &[bool],
) -> std::collections::HashMap<usize, std::collections::HashMap<usize, f64>> {
    let nf = red.n_free;
    let mut out: std::collections::HashMap<usize, std::collections::HashMap<usize, f64>> =
        Default::default();
    let mut eds = Vec::new();
    let mut k = Vec::new();
    for &e in elems {
        element_dofs(model, dofs, e, &mut eds);
        let touches = eds
            .iter()
            .any(|&d| red.row(d).any(|(m, _)| m >= nf && wanted[m - nf]));
        if !touches {
            continue;
        }
        let (nd, _) = element_matrix(model, e, &mut k);
        let mut ms: Vec<usize> = eds
            .iter()
            .flat_map(|&d| red.row(d).map(|(m, _)| m))
            .collect();
        ms.sort_unstable();
        ms.dedup();
        let nm = ms.len();
        let mut t = vec![0.0; nd * nm];
        for (a, &d) in eds.iter().enumerate() {
            for (m, c) in red.row(d) {
                t[a * nm + ms.binary_search(&m).expect("master")] += c;
            }
        }
        for (q, &mq) in ms.iter().enumerate() {
            if mq < nf || !wanted[mq - nf] {
                continue;
            }
            // column q of Tᵀ K T
            let mut kt = vec![0.0; nd];
            for a in 0..nd {
                for b in 0..nd {
                    kt[a] += k[a * nd + b] * t[b * nm + q];
                }
            }
            let col = out.entry(mq - nf).or_default();
            for (p, &mp) in ms.iter().enumerate() {
                let v: f64 = (0..nd).map(|a| t[a * nm + p] * kt[a]).sum();
                if v != 0.0 {
                    *col.entry(mp).or_insert(0.0) += v;
                }
            }
        }
    }
    out
}
