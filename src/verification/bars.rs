//! Bars and trusses: a solid Tet10 bar in uniaxial tension against PL/(EA), and the statically
//! indeterminate 3-bar ROD truss (deflection and bar forces) against its closed form.
//!
//! Depends on: [`crate::fem`], [`crate::verification::analytical`] and the report and support
//! files of this module (`super::report`, `super::support`).

use crate::fem::element::face;
use crate::fem::error::FemError;
use crate::fem::generate;
use crate::fem::mesh::{Dof, DofSet, LoadCase, Model, RodSection};
use crate::fem::recover;
use crate::fem::reference::SolidKind;
use crate::fem::solve::System;
use crate::verification::analytical::{self, ThreeBarTruss};
use crate::verification::report::Case;
use crate::verification::support::{model_of, nodes_where, opts, steel};

/// Solid bar (Tet10, 100 × 10 × 10 mm) on symmetry supports (x = 0: ux, y = 0: uy, z = 0: uz)
/// pulled by a uniform traction P/A on its far end: uniaxial stress, tip displacement PL/(EA).
pub fn bar_axial() -> Case {
    let what = "Tet10 bar 100×10×10, end traction, symmetry supports: tip displacement vs PL/(EA)";
    let (l, w, p) = (100.0, 10.0, 1000.0);
    let mat = steel();
    let mut m = model_of(
        generate::box_mesh(SolidKind::Tet10, [l, w, w], [8, 2, 2]),
        "bar",
        mat,
    );
    for n in 0..m.nodes.len() {
        let x = m.nodes[n];
        let mut bits = 0u8;
        if x[0].abs() < 1e-9 {
            bits |= 1;
        }
        if x[1].abs() < 1e-9 {
            bits |= 2;
        }
        if x[2].abs() < 1e-9 {
            bits |= 4;
        }
        if bits != 0 {
            m.fix(n, DofSet(bits));
        }
    }
    let faces: Vec<_> = m
        .boundary_faces(0)
        .into_iter()
        .filter(|f| f.nodes.iter().all(|&n| (m.nodes[n][0] - l).abs() < 1e-9))
        .collect();
    let t = p / (w * w);
    let lc = LoadCase {
        name: "pull".into(),
        nodal: face::traction_loads(&m, &faces, &|_| [t, 0.0, 0.0]),
        ..LoadCase::default()
    };
    let expected = analytical::bar_elongation(p, l, mat.youngs_modulus, w * w);
    match System::new(&m, opts()).and_then(|mut s| s.solve(&m, &[lc])) {
        Ok(sol) => {
            let tip = nodes_where(&m, |x| (x[0] - l).abs() < 1e-9);
            let worst = tip
                .iter()
                .map(|&n| sol[0].displacement(n)[0])
                .max_by(|a, b| (a - expected).abs().total_cmp(&(b - expected).abs()))
                .unwrap_or(f64::NAN);
            Case::new("bar_axial", what, worst, expected, 1e-9)
        }
        Err(e) => Case::failed("bar_axial", what, expected, 1e-9, e),
    }
}

fn truss() -> (Model, ThreeBarTruss) {
    let t = ThreeBarTruss {
        a: 800.0,
        h: 600.0,
        ea: 2000.0 * 100.0,
        p: 150.0,
    };
    let mut m = Model::new(vec![
        [0.0, 0.0, 0.0],
        [-t.a, t.h, 0.0],
        [0.0, t.h, 0.0],
        [t.a, t.h, 0.0],
    ]);
    let sec = RodSection {
        youngs_modulus: 2000.0,
        area: 100.0,
        stiffness_length: None,
        tension_only: true,
    };
    for (i, name) in [(1, "left"), (2, "middle"), (3, "right")] {
        m.add_rod(name, [0, i], sec);
        m.fix(i, DofSet::TRANSLATIONS);
    }
    // planar truss: the loaded node's out-of-plane DOF is held
    m.fix(0, DofSet::single(Dof::Uz));
    (m, t)
}

fn solve_truss() -> Result<(Model, ThreeBarTruss, crate::fem::solve::Solution), FemError> {
    let (m, t) = truss();
    let mut s = System::new(&m, opts())?;
    let lc = LoadCase::named("P").with_force(0, [0.0, -t.p, 0.0]);
    let sol = s.solve(&m, &[lc])?.remove(0);
    Ok((m, t, sol))
}

/// Statically indeterminate 3-bar ROD truss: deflection of the loaded node.
pub fn truss_3bar() -> Case {
    let what = "3-bar ROD truss (a = 800, h = 600, EA = 2e5, P = 150): downward deflection";
    match solve_truss() {
        Ok((_, t, sol)) => Case::new(
            "truss_3bar",
            what,
            -sol.displacement(0)[1],
            t.deflection(),
            1e-9,
        ),
        Err(e) => Case::failed("truss_3bar", what, 0.0, 1e-9, e),
    }
}

/// 3-bar truss: bar forces (worst of middle and outer).
pub fn truss_3bar_forces() -> Case {
    let what = "3-bar ROD truss: middle bar force (worst relative error of all three bars)";
    match solve_truss() {
        Ok((m, t, sol)) => {
            let f = recover::rod_forces(&m, &sol);
            let exp = [t.outer_force(), t.middle_force(), t.outer_force()];
            let worst = (0..3)
                .map(|i| (f[i].force - exp[i]).abs() / exp[i])
                .fold(0.0, f64::max);
            let mut c = Case::new("truss_3bar_forces", what, f[1].force, exp[1], 1e-9);
            c.rel_error = c.rel_error.max(worst);
            c.passed = c.rel_error <= c.tolerance;
            c
        }
        Err(e) => Case::failed("truss_3bar_forces", what, 0.0, 1e-9, e),
    }
}
