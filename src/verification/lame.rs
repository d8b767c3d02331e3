//! Lamé's thick-walled cylinder under internal pressure, in plane strain, against its closed
//! form: the radial displacement of the bore, which carries ν through (1 + ν)(1 − 2ν) — a wrong
//! λ shows here even when E is right — and the hoop stress through the wall, which is independent
//! of the material (it checks equilibrium and the stress recovery).
//!
//! Mesh study (quarter section, curved Tet10, one slice; cells through the wall × around):
//! bore displacement error 6.9e-3, 2.8e-3, 1.6e-3, 6.5e-4, 3.2e-4 and worst Gauss-point hoop
//! stress error (of the bore's) 3.3e-2, 1.8e-2, 1.1e-2, 5.6e-3, 3.4e-3 at 2×6, 3×8, 4×12,
//! 6×16, 8×24 — about h^2.2 and h^1.6 (`tests/fem/lame.rs` runs it). The cases use 8×24.
//!
//! Depends on: [`crate::fem`], [`crate::verification::analytical`] and the report and support
//! files of this module (`super::report`, `super::support`).

use std::f64::consts::FRAC_PI_2;

use crate::fem::element::{face, solid};
use crate::fem::error::FemError;
use crate::fem::generate;
use crate::fem::mesh::{DofSet, LoadCase, Model, Point};
use crate::fem::recover;
use crate::fem::reference::SolidKind;
use crate::fem::solve::{Solution, System};
use crate::verification::analytical::LameCylinder;
use crate::verification::report::Case;
use crate::verification::support::{model_of, nodes_where, opts, steel};

/// The cylinder: bore 10 mm, outside 20 mm, 100 MPa inside, steel.
fn cylinder() -> LameCylinder {
    let mat = steel();
    LameCylinder {
        a: 10.0,
        b: 20.0,
        p: 100.0,
        e: mat.youngs_modulus,
        nu: mat.poisson_ratio,
    }
}

/// Cells through the wall, around the quarter and along the axis (one layer: plane strain).
pub const LAME_CELLS: [usize; 3] = [8, 24, 1];
const CELLS: [usize; 3] = LAME_CELLS;

/// Accepted relative error of the bore's radial displacement at [`LAME_CELLS`]: measured
/// 3.2e-4; a Poisson's ratio of 0.25 instead of 0.3 with E kept moves it by 1.7%.
pub const LAME_DISPLACEMENT_TOLERANCE: f64 = 5e-4;

/// Accepted error of the hoop stress at [`LAME_CELLS`], relative to the bore's hoop stress:
/// measured 3.4e-3.
pub const LAME_HOOP_TOLERANCE: f64 = 5e-3;

/// Axial length of the slice, mm.
const LENGTH: f64 = 5.0;

/// A quarter of the cylinder's cross-section (0 ≤ θ ≤ 90°), one slice thick, curved Tet10s on
/// a polar grid; symmetry supports on the planes y = 0 (u_y) and x = 0 (u_x) and both end faces
/// held axially (u_z = 0: plane strain); the pressure as the traction p·r̂ on the bore.
fn solve(cells: [usize; 3]) -> Result<(Model, Solution), FemError> {
    let c = cylinder();
    let mesh = generate::grid(SolidKind::Tet10, cells, false, &|u| {
        let (r, theta) = (c.a + (c.b - c.a) * u[0], FRAC_PI_2 * u[1]);
        [r * theta.cos(), r * theta.sin(), LENGTH * u[2]]
    });
    let mut m = model_of(mesh, "cylinder", steel());
    for n in 0..m.nodes.len() {
        let x = m.nodes[n];
        let mut bits = 0u8;
        if x[0].abs() < 1e-9 {
            bits |= 1;
        }
        if x[1].abs() < 1e-9 {
            bits |= 2;
        }
        if x[2].abs() < 1e-9 || (x[2] - LENGTH).abs() < 1e-9 {
            bits |= 4;
        }
        if bits != 0 {
            m.fix(n, DofSet(bits));
        }
    }
    let bore: Vec<_> = m
        .boundary_faces(0)
        .into_iter()
        .filter(|f| {
            f.nodes
                .iter()
                .all(|&n| (radius(m.nodes[n]) - c.a).abs() < 1e-9)
        })
        .collect();
    let lc = LoadCase {
        name: "internal pressure".into(),
        nodal: face::traction_loads(&m, &bore, &|x| {
            let r = radius(x);
            [c.p * x[0] / r, c.p * x[1] / r, 0.0]
        }),
        ..LoadCase::default()
    };
    let sol = System::new(&m, opts())?.solve(&m, &[lc])?.remove(0);
    Ok((m, sol))
}

fn radius(x: Point) -> f64 {
    x[0].hypot(x[1])
}

/// The worst bore node's radial displacement u·r̂ on a mesh of `cells` (through the wall,
/// around the quarter, along the axis).
pub fn lame_bore_displacement(cells: [usize; 3]) -> Result<f64, FemError> {
    let c = cylinder();
    let expected = c.radial_displacement(c.a);
    let (m, sol) = solve(cells)?;
    Ok(nodes_where(&m, |x| (radius(x) - c.a).abs() < 1e-9)
        .into_iter()
        .map(|n| {
            let (x, u) = (m.nodes[n], sol.displacement(n));
            (u[0] * x[0] + u[1] * x[1]) / radius(x)
        })
        .max_by(|a, b| (a - expected).abs().total_cmp(&(b - expected).abs()))
        .unwrap_or(f64::NAN))
}

/// Radial displacement u·r̂ of every bore node against (1 + ν)/E ((1 − 2ν) A a + B/a);
/// `computed` = the worst bore node's value.
pub fn lame_cylinder_displacement() -> Case {
    let c = cylinder();
    let what = format!(
        "Tet10 quarter cylinder a=10 b=20, p=100 MPa, plane strain, {}×{}×{} cells: bore radial displacement vs Lamé",
        CELLS[0], CELLS[1], CELLS[2]
    );
    let expected = c.radial_displacement(c.a);
    let tolerance = LAME_DISPLACEMENT_TOLERANCE;
    match lame_bore_displacement(CELLS) {
        Ok(u) => Case::new("lame_cylinder_displacement", &what, u, expected, tolerance),
        Err(e) => Case::failed("lame_cylinder_displacement", &what, expected, tolerance, e),
    }
}

/// The Gauss point where the hoop stress σ_θθ is furthest from A + B/r² at its radius, on a
/// mesh of `cells`: (|error|, FE value, closed form there).
pub fn lame_worst_hoop_stress(cells: [usize; 3]) -> Result<(f64, f64, f64), FemError> {
    let c = cylinder();
    let (m, sol) = solve(cells)?;
    let field = recover::stresses(&m, &sol);
    let block = &m.solids[0];
    let rule = solid::stiffness_rule(block.kind);
    let mut worst = (0.0, f64::NAN, f64::NAN);
    for (e, stresses) in field.gauss[0].iter().enumerate() {
        let x = solid::element_coords(&m, block, e);
        for (q, s) in rule.iter().zip(stresses) {
            let g = solid::point_geometry(block.kind, &x[..10], q.xi);
            let mut p = [0.0; 3];
            for (a, xa) in x.iter().enumerate().take(10) {
                for k in 0..3 {
                    p[k] += g.n[a] * xa[k];
                }
            }
            let r = radius(p);
            let (cos, sin) = (p[0] / r, p[1] / r);
            let hoop = s[0] * sin * sin + s[1] * cos * cos - 2.0 * s[3] * sin * cos;
            let exact = c.hoop_stress(r);
            if (hoop - exact).abs() > worst.0 {
                worst = ((hoop - exact).abs(), hoop, exact);
            }
        }
    }
    Ok(worst)
}

/// Hoop stress σ_θθ at every Gauss point against A + B/r² at that point's radius; `computed` =
/// the FE hoop stress where the error is largest, `expected` = the closed form there, and the
/// relative error is taken against the bore's hoop stress (the largest) so points near the
/// outside are not judged on a smaller scale.
pub fn lame_cylinder_hoop_stress() -> Case {
    let c = cylinder();
    let what = format!(
        "Tet10 quarter cylinder a=10 b=20, p=100 MPa, plane strain, {}×{}×{} cells: hoop stress at every Gauss point vs Lamé",
        CELLS[0], CELLS[1], CELLS[2]
    );
    let scale = c.hoop_stress(c.a);
    let tolerance = LAME_HOOP_TOLERANCE;
    match lame_worst_hoop_stress(CELLS) {
        Ok((error, hoop, exact)) => {
            let mut case = Case::new("lame_cylinder_hoop_stress", &what, hoop, exact, tolerance);
            case.rel_error = error / scale;
            case.passed = case.rel_error <= tolerance;
            case
        }
        Err(e) => Case::failed("lame_cylinder_hoop_stress", &what, scale, tolerance, e),
    }
}
