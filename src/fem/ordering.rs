//! Fill-reducing orderings for the sparse Cholesky factorization.
//!
//! Depends on: [`crate::fem::assembly`] (the pattern), [`crate::fem::error`] and metis-sys (METIS 5,
//! vendored C). faer offers AMD, identity or a custom permutation; on tet10 meshes METIS' nested
//! dissection passed as the custom permutation cuts factor fill and time by about a third to a half
//! (docs/DEPENDENCIES.md, our `benches/fem_cylinder.rs`). The graph METIS sees is the node graph
//! (the DOFs of a node share one vertex, weighted by their number); its permutation is expanded to
//! DOFs.

use crate::fem::assembly::Pattern;
use crate::fem::error::FemError;

/// Nested-dissection permutation (new → old DOF) of the reduced matrix with pattern `pat`,
/// whose DOF `r` belongs to vertex `group[r]` (< `n_groups`).
pub fn nested_dissection(
    pat: &Pattern,
    group: &[usize],
    n_groups: usize,
) -> Result<Vec<usize>, FemError> {
    // Compress to the groups that own free DOFs.
    let mut gid = vec![usize::MAX; n_groups];
    let mut members: Vec<Vec<usize>> = Vec::new();
    for (r, &g) in group.iter().enumerate() {
        if gid[g] == usize::MAX {
            gid[g] = members.len();
            members.push(Vec::new());
        }
        members[gid[g]].push(r);
    }
    let nv = members.len();
    if nv <= 1 {
        return Ok((0..pat.n).collect());
    }
    let mut adj: Vec<Vec<i32>> = vec![Vec::new(); nv];
    for j in 0..pat.n {
        let gj = gid[group[j]];
        for p in pat.col_ptr[j]..pat.col_ptr[j + 1] {
            let gi = gid[group[pat.row_idx[p]]];
            if gi != gj {
                adj[gi].push(gj as i32);
                adj[gj].push(gi as i32);
            }
        }
    }
    let mut xadj: Vec<i32> = Vec::with_capacity(nv + 1);
    let mut adjncy: Vec<i32> = Vec::new();
    xadj.push(0);
    for a in adj.iter_mut() {
        a.sort_unstable();
        a.dedup();
        adjncy.extend_from_slice(a);
        if adjncy.len() > i32::MAX as usize {
            return Err(FemError::Factorization(
                "graph too large for 32-bit METIS".into(),
            ));
        }
        xadj.push(adjncy.len() as i32);
    }
    drop(adj);
    let mut vwgt: Vec<i32> = members.iter().map(|m| m.len() as i32).collect();
    let mut nvtxs = nv as i32;
    let mut perm = vec![0i32; nv];
    let mut iperm = vec![0i32; nv];
    let mut options = [0i32; metis_sys::METIS_NOPTIONS as usize];
    // SAFETY: all arrays are sized as METIS_NodeND documents (xadj nv+1, adjncy xadj[nv],
    // vwgt/perm/iperm nv, options METIS_NOPTIONS) and outlive the calls.
    let status = unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
        options[metis_sys::moptions_et_METIS_OPTION_NUMBERING as usize] = 0;
        metis_sys::METIS_NodeND(
            &mut nvtxs,
            xadj.as_mut_ptr(),
            adjncy.as_mut_ptr(),
            vwgt.as_mut_ptr(),
            options.as_mut_ptr(),
            perm.as_mut_ptr(),
            iperm.as_mut_ptr(),
        )
    };
    if status != metis_sys::rstatus_et_METIS_OK {
        return Err(FemError::Factorization(format!(
            "METIS_NodeND returned {status}"
        )));
    }
    // METIS: row i of the permuted matrix is row perm[i] of the original (new → old).
    let mut out = Vec::with_capacity(pat.n);
    for &g in &perm {
        out.extend_from_slice(&members[g as usize]);
    }
    Ok(out)
}

/// Inverse of a permutation.
pub fn inverse(p: &[usize]) -> Vec<usize> {
    let mut inv = vec![0; p.len()];
    for (i, &v) in p.iter().enumerate() {
        inv[v] = i;
    }
    inv
}
