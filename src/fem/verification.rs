//! The verification manual: named cases, each comparing one computed number with an
//! independently derived answer ([`crate::fem::analytical`]) under a stated tolerance. The CLI's
//! `verify` and the integration tests (`tests/fem_*.rs`) call the same functions, so they cannot
//! drift.
//!
//! Depends on everything else in `fem` (it is the top of the tree). `rel_error` is
//! |computed − expected| / |expected|, or the absolute difference when the expected value is 0
//! (cases that measure an error directly report it as `computed` with `expected` = 0).

use crate::fem::analytical::{self, SaintVenantCantilever, ThreeBarTruss};
use crate::fem::condense;
use crate::fem::element::{face, solid};
use crate::fem::error::FemError;
use crate::fem::generate::{self, GridMesh};
use crate::fem::mesh::{Dof, DofSet, LoadCase, Model, Point, Rbe2Dofs, RodSection, SolidBlock};
use crate::fem::recover;
use crate::fem::reference::SolidKind;
use crate::fem::solve::{SolverOptions, System};
use crate::fem::Material;
use serde::Serialize;

/// One verification case.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    /// Name, after what it checks (`patch_tet10`, `bar_axial`, …).
    pub name: String,
    /// The FE value.
    pub computed: f64,
    /// The independent answer.
    pub expected: f64,
    /// |computed − expected| / |expected| (absolute when expected = 0).
    pub rel_error: f64,
    /// Accepted `rel_error`.
    pub tolerance: f64,
    /// `rel_error <= tolerance` (false for NaN).
    pub passed: bool,
    /// What is compared, in words (human table only).
    #[serde(skip)]
    pub what: String,
}

impl Case {
    fn new(name: &str, what: &str, computed: f64, expected: f64, tolerance: f64) -> Case {
        let rel_error = if expected != 0.0 {
            (computed - expected).abs() / expected.abs()
        } else {
            (computed - expected).abs()
        };
        Case {
            name: name.to_string(),
            computed,
            expected,
            rel_error,
            tolerance,
            passed: rel_error <= tolerance,
            what: what.to_string(),
        }
    }
    fn failed(name: &str, what: &str, expected: f64, tolerance: f64, err: FemError) -> Case {
        let mut c = Case::new(name, what, f64::NAN, expected, tolerance);
        c.what = format!("{what} — error: {err}");
        c
    }
}

/// The whole report: `{"cases": [...]}`.
#[derive(Clone, Debug, Serialize)]
pub struct VerificationReport {
    /// Every case, in the order of [`CASES`].
    pub cases: Vec<Case>,
}

impl VerificationReport {
    /// Whether every case passed.
    pub fn all_passed(&self) -> bool {
        self.cases.iter().all(|c| c.passed)
    }
}

/// A verification case function.
pub type CaseFn = fn() -> Case;

/// Every case: (name, function).
pub const CASES: &[(&str, CaseFn)] = &[
    ("patch_tet4", patch_tet4),
    ("patch_tet10", patch_tet10),
    ("rigid_modes_tet4", rigid_modes_tet4),
    ("rigid_modes_tet10", rigid_modes_tet10),
    ("bar_axial", bar_axial),
    ("truss_3bar", truss_3bar),
    ("truss_3bar_forces", truss_3bar_forces),
    ("cantilever_tet10", cantilever_tet10),
    ("cantilever_tet10_rate", cantilever_tet10_rate),
    ("rbe2_offset_force", rbe2_offset_force),
    ("rbe2_123_transmits_no_moment", rbe2_123_transmits_no_moment),
    ("rbe2_123456_moment", rbe2_123456_moment),
    ("equilibrium_gravity", equilibrium_gravity),
    ("gravity_total_load", gravity_total_load),
    ("singular_free_body", singular_free_body),
    ("singular_mechanism", singular_mechanism),
    ("guyan_condensation", guyan_condensation),
];

/// Run every case.
pub fn run_all() -> VerificationReport {
    VerificationReport {
        cases: CASES.iter().map(|(_, f)| f()).collect(),
    }
}

/// The report as a human-readable table.
pub fn render_table(r: &VerificationReport) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "{:<30} {:>15} {:>15} {:>10} {:>9}  {}\n",
        "case", "computed", "expected", "rel_error", "tolerance", "result"
    ));
    for c in &r.cases {
        s.push_str(&format!(
            "{:<30} {:>15.8e} {:>15.8e} {:>10.2e} {:>9.1e}  {}\n",
            c.name,
            c.computed,
            c.expected,
            c.rel_error,
            c.tolerance,
            if c.passed { "pass" } else { "FAIL" }
        ));
        s.push_str(&format!("    {}\n", c.what));
    }
    let failed = r.cases.iter().filter(|c| !c.passed).count();
    s.push_str(&format!(
        "{} passed, {} failed\n",
        r.cases.len() - failed,
        failed
    ));
    s
}

fn steel() -> Material {
    Material {
        youngs_modulus: 210_000.0,
        poisson_ratio: 0.3,
        density: 7.85e-9,
    }
}

fn model_of(mesh: GridMesh, name: &str, mat: Material) -> Model {
    let mut m = Model::new(mesh.nodes);
    m.add_solid(SolidBlock {
        name: name.to_string(),
        body: 0,
        kind: mesh.kind,
        material: mat,
        connectivity: mesh.connectivity,
    });
    m
}

fn nodes_where(m: &Model, f: impl Fn(Point) -> bool) -> Vec<usize> {
    (0..m.nodes.len()).filter(|&i| f(m.nodes[i])).collect()
}

fn opts() -> SolverOptions {
    SolverOptions::default()
}

// ---------------------------------------------------------------------------------------------
// Patch tests

/// Patch test: on an irregular mesh of a box, prescribe the linear field u = a + B x on the
/// boundary; every interior node must reproduce it and every Gauss-point strain and stress must
/// equal ε(B) and D·ε(B). `computed` = worst relative error (displacements over max|u|, strains
/// over max|ε|, stresses over max|σ|).
fn patch(kind: SolidKind, name: &str) -> Case {
    let what = format!(
        "{kind:?} patch: irregular box, linear u prescribed on the boundary; worst interior error"
    );
    let mesh = generate::perturbed_box(kind, [2.0, 1.5, 1.0], [3, 3, 3], 0.25);
    let mat = steel();
    let mut m = model_of(mesh, "patch", mat);
    let a = [1e-3, -2e-3, 0.5e-3];
    let b = [
        [1e-3, 2e-4, -3e-4],
        [-1e-4, -5e-4, 4e-4],
        [3e-4, 1e-4, 2e-3],
    ];
    let exact = |p: Point| -> Point {
        let mut u = a;
        for i in 0..3 {
            for j in 0..3 {
                u[i] += b[i][j] * p[j];
            }
        }
        u
    };
    let surface = m.surface_nodes(0);
    let mut lc = LoadCase::named("patch");
    for &n in &surface {
        m.fix(n, DofSet::TRANSLATIONS);
        let u = exact(m.nodes[n]);
        for (c, d) in [Dof::Ux, Dof::Uy, Dof::Uz].into_iter().enumerate() {
            lc.prescribed.push((n, d, u[c]));
        }
    }
    let res = System::new(&m, opts()).and_then(|mut s| s.solve(&m, &[lc]));
    let sol = match res {
        Ok(mut v) => v.remove(0),
        Err(e) => return Case::failed(name, &what, 0.0, 1e-10, e),
    };
    let mut umax: f64 = 0.0;
    let mut uerr: f64 = 0.0;
    for n in 0..m.nodes.len() {
        let ue = exact(m.nodes[n]);
        let uh = sol.displacement(n);
        for c in 0..3 {
            umax = umax.max(ue[c].abs());
            uerr = uerr.max((uh[c] - ue[c]).abs());
        }
    }
    let eps = [
        b[0][0],
        b[1][1],
        b[2][2],
        b[0][1] + b[1][0],
        b[1][2] + b[2][1],
        b[0][2] + b[2][0],
    ];
    let se = mat.stress(&eps);
    let smax = se.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let st = recover::stresses(&m, &sol);
    let emax = eps.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut serr: f64 = 0.0;
    for (el, el_eps) in st.gauss[0].iter().zip(&st.gauss_strain[0]) {
        for (s, e) in el.iter().zip(el_eps) {
            for c in 0..6 {
                serr = serr.max((s[c] - se[c]).abs() / smax);
                serr = serr.max((e[c] - eps[c]).abs() / emax);
            }
        }
    }
    let interior = m.nodes.len() - surface.len();
    let what = format!("{what} ({interior} interior nodes)");
    Case::new(name, &what, (uerr / umax).max(serr), 0.0, 1e-10)
}

/// Tet4 patch test.
pub fn patch_tet4() -> Case {
    patch(SolidKind::Tet4, "patch_tet4")
}

/// Tet10 patch test.
pub fn patch_tet10() -> Case {
    patch(SolidKind::Tet10, "patch_tet10")
}

/// Null space of one distorted element's stiffness: exactly 6 zero eigenvalues (the rigid-body
/// modes), and the 6 rigid modes give zero strain energy. `computed` = number of eigenvalues
/// below 1e-10·λ_max, plus the largest relative rigid-mode energy (which must be < 1e-12).
fn rigid_modes(kind: SolidKind, name: &str) -> Case {
    let what = format!(
        "{kind:?} element: eigenvalues < 1e-10·λmax of K_e (rigid modes), energy of the 6 rigid modes"
    );
    let corners: [Point; 4] = [
        [0.1, -0.2, 0.05],
        [1.3, 0.1, -0.1],
        [0.2, 1.1, 0.15],
        [0.3, 0.25, 0.9],
    ];
    let mut x = corners.to_vec();
    if kind == SolidKind::Tet10 {
        for &[a, b] in &crate::fem::reference::TET10_EDGES {
            x.push([
                0.5 * (corners[a][0] + corners[b][0]) + 0.03,
                0.5 * (corners[a][1] + corners[b][1]) - 0.02,
                0.5 * (corners[a][2] + corners[b][2]) + 0.01,
            ]);
        }
    }
    let nd = 3 * x.len();
    let mut k = vec![0.0; nd * nd];
    solid::stiffness(kind, &x, &steel(), &mut k);
    let km = nalgebra::DMatrix::from_row_slice(nd, nd, &k);
    let eig = nalgebra::SymmetricEigen::new(km.clone());
    let lmax = eig.eigenvalues.max();
    let zeros = eig
        .eigenvalues
        .iter()
        .filter(|&&l| l.abs() < 1e-10 * lmax)
        .count();
    let mut worst: f64 = 0.0;
    for mode in 0..6 {
        let v = nalgebra::DVector::from_fn(nd, |i, _| {
            let (a, c) = (i / 3, i % 3);
            let p = x[a];
            if mode < 3 {
                if c == mode {
                    1.0
                } else {
                    0.0
                }
            } else {
                let mut w = [0.0; 3];
                w[mode - 3] = 1.0;
                let r = [
                    w[1] * p[2] - w[2] * p[1],
                    w[2] * p[0] - w[0] * p[2],
                    w[0] * p[1] - w[1] * p[0],
                ];
                r[c]
            }
        });
        let e = (v.transpose() * &km * &v)[(0, 0)].abs() / (lmax * v.norm_squared());
        worst = worst.max(e);
    }
    let computed = zeros as f64 + if worst < 1e-12 { 0.0 } else { 1.0 };
    Case::new(
        name,
        &format!("{what}; worst mode energy {worst:.1e}"),
        computed,
        6.0,
        0.0,
    )
}

/// Tet4 rigid modes.
pub fn rigid_modes_tet4() -> Case {
    rigid_modes(SolidKind::Tet4, "rigid_modes_tet4")
}

/// Tet10 rigid modes.
pub fn rigid_modes_tet10() -> Case {
    rigid_modes(SolidKind::Tet10, "rigid_modes_tet10")
}

// ---------------------------------------------------------------------------------------------
// Bars and trusses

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

// ---------------------------------------------------------------------------------------------
// Cantilever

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

// ---------------------------------------------------------------------------------------------
// RBE2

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

// ---------------------------------------------------------------------------------------------
// Equilibrium

/// Two bodies (a clamped Tet10 block, a second Tet10 block hanging from it by a ROD and an RBE2
/// spider, held laterally by soft springs), gravity on both, plus a nodal load.
pub fn two_body_model() -> (Model, LoadCase) {
    let bone = Material::new(17_200.0, 0.41, 1790.0);
    let soft = Material::new(8.0, 0.49, 1150.0);
    let a = generate::box_mesh(SolidKind::Tet10, [20.0, 60.0, 20.0], [2, 4, 2]);
    let mut m = Model::new(a.nodes);
    m.add_solid(SolidBlock {
        name: "upper".into(),
        body: 0,
        kind: SolidKind::Tet10,
        material: bone,
        connectivity: a.connectivity,
    });
    let b = generate::box_mesh(SolidKind::Tet10, [20.0, 40.0, 20.0], [2, 3, 2]);
    let off = m.nodes.len();
    for p in &b.nodes {
        m.nodes.push([p[0] + 40.0, p[1] - 50.0, p[2]]);
    }
    m.add_solid(SolidBlock {
        name: "lower".into(),
        body: 1,
        kind: SolidKind::Tet10,
        material: soft,
        connectivity: b.connectivity.iter().map(|&i| i + off).collect(),
    });
    for n in nodes_where(&m, |x| (x[1] - 60.0).abs() < 1e-9) {
        m.fix(n, DofSet::TRANSLATIONS);
    }
    // rod from a node at the upper block's side to the spider over the lower block's top face
    let top_lower: Vec<usize> = (off..m.nodes.len())
        .filter(|&i| (m.nodes[i][1] + 10.0).abs() < 1e-9)
        .collect();
    let hub = m.add_node([50.0, 0.0, 10.0]);
    m.add_rbe2("lower_top", hub, top_lower, Rbe2Dofs::Translations);
    let anchor = m
        .nearest_node(&m.block_nodes(0), [20.0, 30.0, 10.0])
        .expect("nodes");
    m.add_rod(
        "hanger",
        [anchor, hub],
        RodSection {
            youngs_modulus: 2000.0,
            area: 100.0,
            stiffness_length: Some(120.0),
            tension_only: true,
        },
    );
    // a second hanger straight above the spider carries the weight; springs hold it sideways
    let above = m
        .nearest_node(&m.block_nodes(0), [20.0, 60.0, 10.0])
        .expect("nodes");
    m.add_rod(
        "vertical",
        [above, hub],
        RodSection {
            youngs_modulus: 2000.0,
            area: 100.0,
            stiffness_length: None,
            tension_only: true,
        },
    );
    let corner = m
        .nearest_node(&m.block_nodes(1), [40.0, -50.0, 0.0])
        .expect("nodes");
    m.springs.push(crate::fem::mesh::Spring {
        name: "lateral".into(),
        node: corner,
        other: None,
        stiffness: [50.0, 50.0, 50.0],
    });
    let corner2 = m
        .nearest_node(&m.block_nodes(1), [60.0, -50.0, 20.0])
        .expect("nodes");
    m.springs.push(crate::fem::mesh::Spring {
        name: "lateral2".into(),
        node: corner2,
        other: None,
        stiffness: [50.0, 50.0, 50.0],
    });
    let tipn = m
        .nearest_node(&m.block_nodes(1), [60.0, -50.0, 10.0])
        .expect("nodes");
    let lc = LoadCase::named("gravity+load")
        .with_gravity([0.0, -9810.0, 0.0])
        .with_force(tipn, [3.0, -150.0, 1.0]);
    (m, lc)
}

/// Equilibrium: support and spring reactions balance the applied loads (gravity included), force
/// and moment, to 1e-8 relative.
pub fn equilibrium_gravity() -> Case {
    let what = "two bodies, rods, RBE2, springs, gravity + wrist-like load: |Σ reactions + Σ loads| / |Σ loads| (force and moment about the origin)";
    let (m, lc) = two_body_model();
    let run = || -> Result<Case, FemError> {
        let mut s = System::new(&m, opts())?;
        let sol = s.solve(&m, std::slice::from_ref(&lc))?.remove(0);
        let r = recover::residual_forces(&m, &s, &lc, &sol)?;
        let o = [0.0; 3];
        let mut tot = recover::total_reaction(&m, &recover::support_reactions(&m, &s, &r), o);
        // grounded springs are supports too: their force on the structure is −k u
        for sp in &m.springs {
            let u = sol.displacement(sp.node);
            let fs = [
                -sp.stiffness[0] * u[0],
                -sp.stiffness[1] * u[1],
                -sp.stiffness[2] * u[2],
            ];
            tot.add(m.nodes[sp.node], fs, [0.0; 3]);
        }
        let app = recover::applied_resultant(&m, &s, &lc, o)?;
        let nf = app.force.iter().map(|v| v * v).sum::<f64>().sqrt();
        let nm = app.moment.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut worst: f64 = 0.0;
        for k in 0..3 {
            worst = worst.max((tot.force[k] + app.force[k]).abs() / nf);
            worst = worst.max((tot.moment[k] + app.moment[k]).abs() / nm);
        }
        Ok(Case::new("equilibrium_gravity", what, worst, 0.0, 1e-8))
    };
    run().unwrap_or_else(|e| Case::failed("equilibrium_gravity", what, 0.0, 1e-8, e))
}

/// The consistent gravity load of the two-body model adds up to Σ ρ_b g V_b with the boxes'
/// volumes computed by hand (20·60·20 and 20·40·20 mm³).
pub fn gravity_total_load() -> Case {
    let what = "Σ consistent gravity load (y) vs Σ ρ g V of the two boxes";
    let (m, _) = two_body_model();
    let g = LoadCase::named("g").with_gravity([0.0, -9810.0, 0.0]);
    let expected = -9810.0 * (1790e-12 * 20.0 * 60.0 * 20.0 + 1150e-12 * 20.0 * 40.0 * 20.0);
    match System::new(&m, opts()).and_then(|s| recover::applied_resultant(&m, &s, &g, [0.0; 3])) {
        Ok(w) => Case::new("gravity_total_load", what, w.force[1], expected, 1e-12),
        Err(e) => Case::failed("gravity_total_load", what, expected, 1e-12, e),
    }
}

// ---------------------------------------------------------------------------------------------
// Singular models

/// A second body with no support: the solver must return `Unrestrained` naming it (computed = 1
/// when it does, 0 otherwise).
pub fn singular_free_body() -> Case {
    let what =
        "clamped block plus an unsupported block: typed Unrestrained error naming \"floating\"";
    let a = generate::box_mesh(SolidKind::Tet10, [10.0, 10.0, 10.0], [1, 1, 1]);
    let mut m = model_of(a, "held", steel());
    for n in nodes_where(&m, |x| x[0].abs() < 1e-9) {
        m.fix(n, DofSet::TRANSLATIONS);
    }
    let b = generate::box_mesh(SolidKind::Tet10, [10.0, 10.0, 10.0], [1, 1, 1]);
    let off = m.nodes.len();
    m.nodes
        .extend(b.nodes.iter().map(|p| [p[0] + 30.0, p[1], p[2]]));
    m.add_solid(SolidBlock {
        name: "floating".into(),
        body: 1,
        kind: SolidKind::Tet10,
        material: steel(),
        connectivity: b.connectivity.iter().map(|&i| i + off).collect(),
    });
    let ok = match System::new(&m, opts()) {
        Err(FemError::Unrestrained { owners, modes, .. }) => {
            owners.iter().any(|o| o == "floating") && modes.len() == 6
        }
        _ => false,
    };
    Case::new(
        "singular_free_body",
        what,
        if ok { 1.0 } else { 0.0 },
        1.0,
        0.0,
    )
}

/// A held body with a rod hanging off it whose free end has no transverse stiffness: the solver
/// must return `Singular` naming the rod's end node (computed = 1 when it does).
pub fn singular_mechanism() -> Case {
    let what = "clamped block with a rod whose far end is free sideways: typed Singular error naming that node";
    let a = generate::box_mesh(SolidKind::Tet10, [10.0, 10.0, 10.0], [1, 1, 1]);
    let mut m = model_of(a, "held", steel());
    for n in nodes_where(&m, |x| x[0].abs() < 1e-9) {
        m.fix(n, DofSet::TRANSLATIONS);
    }
    let end = m.add_node([30.0, 5.0, 5.0]);
    let near = m
        .nearest_node(&m.block_nodes(0), [10.0, 5.0, 5.0])
        .expect("nodes");
    m.add_rod(
        "dangling",
        [near, end],
        RodSection {
            youngs_modulus: 2000.0,
            area: 100.0,
            stiffness_length: None,
            tension_only: false,
        },
    );
    let ok = match System::new(&m, opts()) {
        Err(FemError::Singular { dofs }) => {
            !dofs.is_empty() && dofs.iter().all(|d| d.node == Some(end))
        }
        _ => false,
    };
    Case::new(
        "singular_mechanism",
        what,
        if ok { 1.0 } else { 0.0 },
        1.0,
        0.0,
    )
}

// ---------------------------------------------------------------------------------------------
// Condensation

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
