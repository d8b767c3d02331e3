//! RBE2 spiders on a clamped block: a `123` spider transmits an offset force (and its moment
//! about the clamp) but no moment of its own; a `123456` spider transmits a pure moment.
//!
//! Depends on: [`crate::fem`] and the report and support files of this module
//! (`super::report`, `super::support`).

use crate::fem::error::FemError;
use crate::fem::generate;
use crate::fem::mesh::{DofSet, LoadCase, Model, Point, Rbe2Dofs};
use crate::fem::recover;
use crate::fem::reference::SolidKind;
use crate::fem::solve::System;
use crate::verification::report::Case;
use crate::verification::support::{model_of, nodes_where, opts, steel};

/// A clamped Tet10 block 60×10×10 (clamp at x = 0) with an RBE2 from an offset independent node
/// to the end face nodes.
fn spider_block(dofs: Rbe2Dofs, offset: Point) -> (Model, usize, Point) {
    let mut m = model_of(
        generate::box_mesh(SolidKind::Tet10, [60.0, 10.0, 10.0], [6, 2, 2]),
        "block",
        steel(),
    );
    for n in nodes_where(&m, |x| x[0].abs() < 1e-9) {
        m.fix(n, DofSet::TRANSLATIONS);
    }
    let end = nodes_where(&m, |x| (x[0] - 60.0).abs() < 1e-9);
    let c = [60.0, 5.0, 5.0];
    let ind = m.add_node([c[0] + offset[0], c[1] + offset[1], c[2] + offset[2]]);
    m.add_rbe2("tip", ind, end, dofs);
    (m, ind, [0.0, 5.0, 5.0])
}

/// RBE2 carrying a force at an offset: the clamp reactions must be −F and −(x_i − p) × F about
/// the clamp centre p (force and moment transmitted). Worst relative error of the 6 components.
pub fn rbe2_offset_force() -> Case {
    let what = "RBE2 123 spider, force (0, −100, 50) N at offset (40, 0, 20) mm: clamp reaction moment |M| vs |e × F| (worst of force and moment components)";
    let (m, ind, p) = spider_block(Rbe2Dofs::Translations, [40.0, 0.0, 20.0]);
    let f = [0.0, -100.0, 50.0];
    let lc = LoadCase::named("F").with_force(ind, f);
    let run = || -> Result<Case, FemError> {
        let mut s = System::new(&m, opts())?;
        let sol = s.solve(&m, std::slice::from_ref(&lc))?.remove(0);
        let r = recover::residual_forces(&m, &s, &lc, &sol)?;
        let tot = recover::total_reaction(&m, &recover::support_reactions(&m, &s, &r), p);
        let xi = m.nodes[ind];
        let e = [xi[0] - p[0], xi[1] - p[1], xi[2] - p[2]];
        let mexp = [
            -(e[1] * f[2] - e[2] * f[1]),
            -(e[2] * f[0] - e[0] * f[2]),
            -(e[0] * f[1] - e[1] * f[0]),
        ];
        let scale_m = mexp.iter().map(|v| v * v).sum::<f64>().sqrt();
        let scale_f = f.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut worst: f64 = 0.0;
        for k in 0..3 {
            worst = worst.max((tot.force[k] + f[k]).abs() / scale_f);
            worst = worst.max((tot.moment[k] - mexp[k]).abs() / scale_m);
        }
        let mm = tot.moment.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut c = Case::new("rbe2_offset_force", what, mm, scale_m, 1e-8);
        c.rel_error = c.rel_error.max(worst);
        c.passed = c.rel_error <= c.tolerance;
        Ok(c)
    };
    run().unwrap_or_else(|e| Case::failed("rbe2_offset_force", what, 0.0, 1e-8, e))
}

/// `123`: the spider transmits the force at the independent node and no moment — the forces it
/// puts on the dependents have zero moment about x_i — and a moment load on its independent
/// node is refused with a typed error. `computed` = |M about x_i| / (|F|·offset), plus 1 if the
/// moment load was not refused.
pub fn rbe2_123_transmits_no_moment() -> Case {
    let what = "RBE2 123: moment of spider forces about the independent node / (|F|·|e|); a moment load must be refused";
    let (m, ind, _) = spider_block(Rbe2Dofs::Translations, [40.0, 0.0, 20.0]);
    let f = [0.0, -100.0, 50.0];
    let lc = LoadCase::named("F").with_force(ind, f);
    let run = || -> Result<Case, FemError> {
        let mut s = System::new(&m, opts())?;
        let sol = s.solve(&m, std::slice::from_ref(&lc))?.remove(0);
        let r = recover::residual_forces(&m, &s, &lc, &sol)?;
        let w = &recover::rbe2_forces(&m, &r)[0].on_dependents;
        let mm = w.moment.iter().map(|v| v * v).sum::<f64>().sqrt();
        let norm = |v: Point| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let scale = norm(f) * norm([40.0, 0.0, 20.0]);
        let refused = matches!(
            s.solve(
                &m,
                &[LoadCase::named("M").with_moment(ind, [0.0, 0.0, 1e3])]
            ),
            Err(FemError::NoRotationalDof { .. })
        );
        Ok(Case::new(
            "rbe2_123_transmits_no_moment",
            what,
            mm / scale + if refused { 0.0 } else { 1.0 },
            0.0,
            1e-8,
        ))
    };
    run().unwrap_or_else(|e| Case::failed("rbe2_123_transmits_no_moment", what, 0.0, 1e-8, e))
}

/// `123456`: a pure moment at the independent node is transmitted: the clamp reaction moment is
/// −M and the reaction force zero.
pub fn rbe2_123456_moment() -> Case {
    let what = "RBE2 123456, pure moment Mz = 2e4 N·mm at the independent node: clamp reaction −Mz (worst component error / |M|)";
    let (m, ind, p) = spider_block(Rbe2Dofs::All, [40.0, 0.0, 20.0]);
    let mz = 2.0e4;
    let lc = LoadCase::named("M").with_moment(ind, [0.0, 0.0, mz]);
    let run = || -> Result<Case, FemError> {
        let mut s = System::new(&m, opts())?;
        let sol = s.solve(&m, std::slice::from_ref(&lc))?.remove(0);
        let r = recover::residual_forces(&m, &s, &lc, &sol)?;
        let tot = recover::total_reaction(&m, &recover::support_reactions(&m, &s, &r), p);
        let mut worst: f64 = 0.0;
        for k in 0..3 {
            worst = worst.max(tot.force[k].abs() * 10.0 / mz);
            let e = if k == 2 { -mz } else { 0.0 };
            worst = worst.max((tot.moment[k] - e).abs() / mz);
        }
        let mut c = Case::new("rbe2_123456_moment", what, tot.moment[2], -mz, 1e-8);
        c.rel_error = c.rel_error.max(worst);
        c.passed = c.rel_error <= c.tolerance;
        Ok(c)
    };
    run().unwrap_or_else(|e| Case::failed("rbe2_123456_moment", what, -mz, 1e-8, e))
}
