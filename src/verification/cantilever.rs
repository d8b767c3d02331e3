//! The slender Tet10 cylinder cantilever against the Saint-Venant flexure solution: the tip
//! deflection on one mesh, and its convergence rate over a mesh study.
//!
//! Depends on: [`crate::fem`], [`crate::verification::analytical`] and the report and support
//! files of this module (`super::report`, `super::support`).

use crate::fem::element::face;
use crate::fem::error::FemError;
use crate::fem::generate;
use crate::fem::mesh::{Dof, DofSet, LoadCase};
use crate::fem::reference::SolidKind;
use crate::fem::solve::System;
use crate::fem::Material;
use crate::verification::analytical::{self, SaintVenantCantilever};
use crate::verification::report::Case;
use crate::verification::support::{model_of, nodes_where, opts};

/// Tip deflection error of the Saint-Venant cantilever (r = 10, L = 200: L/r = 20, Tet10) on a
/// mesh with `n` cells across the diameter and `5n` along: the exact displacement imposed on the
/// root face, the exact shear traction on the tip face. Returns (h, computed, exact).
pub fn cantilever_run(n: usize) -> Result<(f64, f64, f64), FemError> {
    let sv = SaintVenantCantilever {
        a: 10.0,
        l: 200.0,
        e: 17_200.0,
        nu: 0.3,
        p: 100.0,
    };
    let mesh = generate::cylinder(SolidKind::Tet10, sv.a, sv.l, n, 5 * n);
    let mut m = model_of(
        mesh,
        "cylinder",
        Material {
            youngs_modulus: sv.e,
            poisson_ratio: sv.nu,
            density: 0.0,
        },
    );
    let root = nodes_where(&m, |x| x[2].abs() < 1e-9);
    let mut lc = LoadCase::named("tip shear");
    for &r in &root {
        m.fix(r, DofSet::TRANSLATIONS);
        let u = sv.displacement(m.nodes[r]);
        for (c, d) in [Dof::Ux, Dof::Uy, Dof::Uz].into_iter().enumerate() {
            lc.prescribed.push((r, d, u[c]));
        }
    }
    let faces: Vec<_> = m
        .boundary_faces(0)
        .into_iter()
        .filter(|f| f.nodes.iter().all(|&k| (m.nodes[k][2] - sv.l).abs() < 1e-9))
        .collect();
    lc.nodal = face::traction_loads(&m, &faces, &|p| sv.tip_traction(p));
    let tip = m
        .nearest_node(&(0..m.nodes.len()).collect::<Vec<_>>(), [0.0, 0.0, sv.l])
        .expect("nodes");
    let mut s = System::new(&m, opts())?;
    let sol = s.solve(&m, &[lc])?.remove(0);
    Ok((
        2.0 * sv.a / n as f64,
        sol.displacement(tip)[0],
        sv.tip_deflection(),
    ))
}

/// Slender cylinder cantilever (Tet10, L/r = 20) against Euler–Bernoulli PL³/(3EI), within 2%.
pub fn cantilever_tet10() -> Case {
    let what = "Tet10 cylinder r=10 L=200 (8 cells across, 40 along), tip shear: axis tip deflection vs PL³/(3EI)";
    match cantilever_run(8) {
        Ok((_, c, e)) => Case::new("cantilever_tet10", what, c, e, 0.02),
        Err(e) => Case::failed("cantilever_tet10", what, 0.0, 0.02, e),
    }
}

/// Mesh sizes of the convergence study (cells across the diameter).
pub const CANTILEVER_STUDY: [usize; 4] = [2, 3, 4, 6];

/// Convergence rate of the cantilever tip deflection: slope of the log–log least-squares line of
/// |error| against h over [`CANTILEVER_STUDY`]; Tet10 (quadratic) displacements converge as h³.
pub fn cantilever_tet10_rate() -> Case {
    let mut hs = Vec::new();
    let mut errs = Vec::new();
    for n in CANTILEVER_STUDY {
        match cantilever_run(n) {
            Ok((h, c, e)) => {
                hs.push(h);
                errs.push(((c - e) / e).abs());
            }
            Err(e) => {
                return Case::failed("cantilever_tet10_rate", "convergence study", 3.0, 0.2, e)
            }
        }
    }
    let slope = analytical::log_log_slope(&hs, &errs);
    let table: Vec<String> = hs
        .iter()
        .zip(&errs)
        .map(|(h, e)| format!("h={h:.2}: {e:.2e}"))
        .collect();
    let what = format!(
        "log–log slope of the tip-deflection error vs h (expected order 3): {}",
        table.join(", ")
    );
    Case::new("cantilever_tet10_rate", &what, slope, 3.0, 0.2)
}
