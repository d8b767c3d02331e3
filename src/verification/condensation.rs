//! Static (Guyan) condensation against the full solve.
//!
//! Depends on: [`crate::fem`] and the report and support files of this module
//! (`super::report`, `super::support`).

use crate::fem::condense;
use crate::fem::error::FemError;
use crate::fem::generate;
use crate::fem::mesh::{DofSet, LoadCase};
use crate::fem::reference::SolidKind;
use crate::fem::solve::System;
use crate::fem::Material;
use crate::verification::report::Case;
use crate::verification::support::{model_of, nodes_where, opts};

/// Guyan condensation of a clamped Tet10 block onto its end-face nodes, then a small dense solve
/// with a load on those nodes and gravity: retained displacements against the full solve.
/// `computed` = max |u_condensed − u_full| / max |u_full|.
pub fn guyan_condensation() -> Case {
    let what = "Guyan condensation of a clamped block onto its end face: retained displacements vs the full solve (gravity + end load)";
    let mut m = model_of(
        generate::box_mesh(SolidKind::Tet10, [40.0, 10.0, 10.0], [4, 1, 1]),
        "block",
        Material::new(17_200.0, 0.41, 1790.0),
    );
    for n in nodes_where(&m, |x| x[0].abs() < 1e-9) {
        m.fix(n, DofSet::TRANSLATIONS);
    }
    let end = nodes_where(&m, |x| (x[0] - 40.0).abs() < 1e-9);
    let g = LoadCase::named("g").with_gravity([0.0, -9810.0, 0.0]);
    let run = || -> Result<Case, FemError> {
        let c = condense::condense(&m, &end, std::slice::from_ref(&g), opts())?;
        // end load: 10 N in −y on the first retained node, 5 N in z on the last
        let nr = c.retained.len();
        let mut f = c.loads[0].clone();
        f[1] -= 10.0;
        f[nr - 1] += 5.0;
        let k = nalgebra::DMatrix::from_row_slice(nr, nr, &c.stiffness);
        let ur = k
            .cholesky()
            .ok_or_else(|| FemError::InvalidModel("K* not SPD".into()))?
            .solve(&nalgebra::DVector::from_vec(f));
        let mut lc = g.clone();
        lc = lc
            .with_force(end[0], [0.0, -10.0, 0.0])
            .with_force(end[end.len() - 1], [0.0, 0.0, 5.0]);
        let mut s = System::new(&m, opts())?;
        let full = s.solve(&m, &[lc])?.remove(0);
        let mut err: f64 = 0.0;
        let mut mx: f64 = 0.0;
        for (i, &(n, d)) in c.retained.iter().enumerate() {
            let uf = full.u[3 * n + d.index()];
            err = err.max((ur[i] - uf).abs());
            mx = mx.max(uf.abs());
        }
        Ok(Case::new("guyan_condensation", what, err / mx, 0.0, 1e-9))
    };
    run().unwrap_or_else(|e| Case::failed("guyan_condensation", what, 0.0, 1e-9, e))
}
