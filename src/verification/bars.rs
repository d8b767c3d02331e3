//! Bars and trusses: a solid Tet10 bar in uniaxial tension against PL/(EA) and against
//! ε_lat = −ν ε_axial, and the statically indeterminate 3-bar ROD truss (deflection and bar
//! forces) against its closed form.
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

/// The solid bar of [`bar_axial`] and [`bar_lateral_contraction`]: length, width (square
/// section), end force.
const BAR: (f64, f64, f64) = (100.0, 10.0, 1000.0);

/// Solid bar (Tet10, 100 × 10 × 10 mm) on symmetry supports (x = 0: ux, y = 0: uy, z = 0: uz)
/// pulled by a uniform traction P/A on its far end: a uniaxial stress state, which Tet10
/// reproduces exactly (its displacement field is linear).
fn solve_bar() -> Result<(Model, crate::fem::solve::Solution), FemError> {
    let (l, w, p) = BAR;
    let mut m = model_of(
        generate::box_mesh(SolidKind::Tet10, [l, w, w], [8, 2, 2]),
        "bar",
        steel(),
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
    let sol = System::new(&m, opts())?.solve(&m, &[lc])?.remove(0);
    Ok((m, sol))
}

/// The bar's tip displacement against PL/(EA): pins E (with the right ν, which a uniaxial
/// stress does not involve).
pub fn bar_axial() -> Case {
    let what = "Tet10 bar 100×10×10, end traction, symmetry supports: tip displacement vs PL/(EA)";
    let (l, w, p) = BAR;
    let expected = analytical::bar_elongation(p, l, steel().youngs_modulus, w * w);
    match solve_bar() {
        Ok((m, sol)) => {
            let tip = nodes_where(&m, |x| (x[0] - l).abs() < 1e-9);
            let worst = tip
                .iter()
                .map(|&n| sol.displacement(n)[0])
                .max_by(|a, b| (a - expected).abs().total_cmp(&(b - expected).abs()))
                .unwrap_or(f64::NAN);
            Case::new("bar_axial", what, worst, expected, 1e-9)
        }
        Err(e) => Case::failed("bar_axial", what, expected, 1e-9, e),
    }
}

/// The same bar's lateral contraction: ε_lat = −ν ε_axial under uniaxial stress, so
/// −ε_lat/ε_axial must be ν. `computed` is the worst ratio over the nodes of the two free
/// lateral faces (y = w: ε_yy = u_y/w; z = w: ε_zz = u_z/w), with ε_axial = u_x(tip)/L. This is
/// the case that pins Poisson's ratio: a λ that kept E but not ν passes `bar_axial`, not this.
pub fn bar_lateral_contraction() -> Case {
    let what = "Tet10 bar 100×10×10 in tension: −ε_lateral/ε_axial on both free faces vs ν";
    let (l, w, _) = BAR;
    let nu = steel().poisson_ratio;
    match solve_bar() {
        Ok((m, sol)) => {
            let tip = nodes_where(&m, |x| (x[0] - l).abs() < 1e-9);
            let axial = sol.displacement(tip[0])[0] / l;
            let ratios = [1, 2].into_iter().flat_map(|c| {
                nodes_where(&m, |x| (x[c] - w).abs() < 1e-9)
                    .into_iter()
                    .map(move |n| (n, c))
            });
            let worst = ratios
                .map(|(n, c)| -(sol.displacement(n)[c] / w) / axial)
                .max_by(|a, b| (a - nu).abs().total_cmp(&(b - nu).abs()))
                .unwrap_or(f64::NAN);
            Case::new("bar_lateral_contraction", what, worst, nu, 1e-9)
        }
        Err(e) => Case::failed("bar_lateral_contraction", what, nu, 1e-9, e),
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
