//! Geometrically nonlinear statics (`fem::nonlinear`) against closed forms.
//!
//! - End-moment cantilever rolling up (Euler's elastica, pure bending: a circular arc of
//!   curvature κ = M/EI, so the tip turns by θ = ML/EI and sits at x = (L/θ) sin θ,
//!   y = (L/θ)(1 − cos θ); Timoshenko & Gere, *Theory of Elastic Stability*, 1961, §2.7, and
//!   the standard benchmark of Simo & Vu-Quoc, *Comput. Methods Appl. Mech. Eng.* 49, 1985) on a
//!   Tet10 beam with ν = 0 (EI exact, no constraint stress at the clamp or the tip spider).
//! - Quadratic convergence of Newton on that problem: r_{k+1} ≤ C r_k².
//! - A small load gives the linear solve's answer.
//! - The shallow two-bar (von Mises) truss: equilibrium P = k y (h² − y²)/L² of Green–Lagrange
//!   bars (derived in the test), and a rigid rotation of a rod tetrahedron gives zero force,
//!   which the linear rod does not.

use elbow_effort::fem::mesh::{Dof, DofSet, LoadCase, Model, RodSection};
use elbow_effort::fem::nonlinear::{NonlinearOptions, NonlinearSolution, NonlinearSolver};
use elbow_effort::fem::{
    generate, recover, Material, Rbe2Dofs, SolidBlock, SolidKind, SolverOptions, System,
};

const L: f64 = 100.0;
const SIDE: f64 = 2.0;
const E: f64 = 1000.0;

/// A clamped Tet10 beam along x, side × side, with a `123456` spider over the tip face; the
/// spider's node sits at the tip centroid. Returns the model and the spider node.
fn beam(n_along: usize, n_across: usize) -> (Model, usize) {
    let g = generate::box_mesh(
        SolidKind::Tet10,
        [L, SIDE, SIDE],
        [n_along, n_across, n_across],
    );
    let mut m = Model::new(g.nodes);
    let b = m.add_solid(SolidBlock {
        name: "beam".into(),
        body: 0,
        kind: SolidKind::Tet10,
        material: Material::new(E, 0.0, 0.0),
        connectivity: g.connectivity,
    });
    let nodes = m.block_nodes(b);
    let tip: Vec<usize> = nodes
        .iter()
        .copied()
        .filter(|&n| m.nodes[n][0] == L)
        .collect();
    for &n in &nodes {
        if m.nodes[n][0] == 0.0 {
            m.fix(n, DofSet::TRANSLATIONS);
        }
    }
    let spider = m.add_node([L, 0.5 * SIDE, 0.5 * SIDE]);
    m.add_rbe2("tip", spider, tip, Rbe2Dofs::All);
    // The tip turns about z only: a moment about a fixed axis is conservative (work M θ), where
    // a spatially fixed moment with free out-of-plane rotation is not (and has no symmetric
    // tangent).
    m.fix(spider, DofSet(0b011000));
    (m, spider)
}

fn second_moment() -> f64 {
    SIDE.powi(4) / 12.0
}

/// The beam rolled up by an end moment θ EI / L: the solution, the tip spider's displacement
/// and its rotation vector.
fn roll_up(theta: f64, n_along: usize, steps: usize) -> (NonlinearSolution, [f64; 3], [f64; 3]) {
    let (m, spider) = beam(n_along, 2);
    let moment = theta * E * second_moment() / L;
    let opts = NonlinearOptions {
        steps,
        tolerance: 1e-9,
        max_cutbacks: 0,
        ..NonlinearOptions::default()
    };
    let mut s = NonlinearSolver::new(&m, SolverOptions::default(), opts).unwrap();
    let load = LoadCase::named("end moment").with_moment(spider, [0.0, 0.0, moment]);
    let sol = s.solve(&load).unwrap();
    let r = s.system().dofs().rotation(spider, 0).unwrap();
    let rotation = [sol.u[r], sol.u[r + 1], sol.u[r + 2]];
    (sol.clone(), sol.displacement(spider), rotation)
}

/// Distance of the tip from the elastica's, relative to L.
fn tip_error(u: [f64; 3], theta: f64) -> f64 {
    let expected = [
        (L / theta) * theta.sin() - L,
        (L / theta) * (1.0 - theta.cos()),
    ];
    ((u[0] - expected[0]).powi(2) + (u[1] - expected[1]).powi(2) + u[2].powi(2)).sqrt() / L
}

/// Tolerance on the tip of a roll-up to θ, relative to L. The elastica takes M = EIκ; St
/// Venant–Kirchhoff departs from it at second order in the largest strain ε = θ t / (2L)
/// (ε = 0.016 at θ = π/2, 0.028 at 0.9π), and the 20-cell beam is within 2.4e-4 and 1.1e-3 of L
/// (measured; 40 cells give 3.6e-4 and 1.7e-3: the error is the material's, not the mesh's).
/// Tolerance: 5 ε².
fn tip_tolerance(theta: f64) -> f64 {
    5.0 * (theta * SIDE / (2.0 * L)).powi(2)
}

#[test]
fn end_moment_rolls_the_cantilever_into_the_elastica_arc() {
    for theta in [std::f64::consts::FRAC_PI_2, 0.9 * std::f64::consts::PI] {
        let (_, u, rot) = roll_up(theta, 20, 8);
        let err = tip_error(u, theta);
        assert!(
            err < tip_tolerance(theta),
            "θ = {theta}: tip off by {err:e} L (tolerance {:e})",
            tip_tolerance(theta)
        );
        // The tip section turns by θ = ML/EI (same tolerance, relative).
        assert!(
            (rot[2] - theta).abs() < tip_tolerance(theta) * theta,
            "θ = {theta}: tip turned by {}",
            rot[2]
        );
    }
}

#[test]
fn newton_converges_quadratically_on_the_roll_up() {
    // Each increment of the roll-up to 0.9π (eight increments of 20°): the last Newton step
    // whose result is still above the round-off floor (measured ≈ 2e-11; r_{k+1} ≥ 1e-9 counts)
    // must start in the asymptotic range, r_k ≤ 1e-2, and square the residual,
    // r_{k+1} ≤ C r_k² with C = 10 (measured ≤ 0.5). A tangent missing its geometric or
    // constraint part converges linearly, r_{k+1} ≈ ρ r_k (ρ ~ 0.3), which at r_k ≤ 1e-2 gives
    // r_{k+1}/r_k² ≥ 30 and fails.
    let (sol, _, _) = roll_up(0.9 * std::f64::consts::PI, 20, 8);
    assert_eq!(sol.increments.len(), 8, "no cutback expected");
    for inc in &sol.increments {
        let last = inc
            .residuals
            .windows(2)
            .rfind(|w| w[1] >= 1e-9)
            .unwrap_or_else(|| panic!("no step above the floor: {:?}", inc.residuals));
        let c = last[1] / (last[0] * last[0]);
        assert!(
            last[0] <= 1e-2 && c <= 10.0,
            "r_k = {:e} → r_k+1 = {:e}: ratio {c:e} ({:?})",
            last[0],
            last[1],
            inc.residuals
        );
        assert!(inc.residuals.len() <= 12, "{:?}", inc.residuals);
    }
}

#[test]
fn a_small_load_gives_the_linear_answer() {
    // θ = 1e-6: the nonlinear terms are O(θ) relative (the tip's shortening −Lθ²/6 against its
    // deflection Lθ/2), so the two answers agree to ~1e-6 of the deflection; tolerance 1e-5.
    let theta = 1e-6;
    let (m, spider) = beam(20, 2);
    let moment = theta * E * second_moment() / L;
    let load = LoadCase::named("end moment").with_moment(spider, [0.0, 0.0, moment]);
    let mut s =
        NonlinearSolver::new(&m, SolverOptions::default(), NonlinearOptions::default()).unwrap();
    let nl = s.solve(&load).unwrap();
    let mut sys = System::new(&m, SolverOptions::default()).unwrap();
    let lin = &sys.solve(&m, std::slice::from_ref(&load)).unwrap()[0];
    let n = m.nodes.len();
    let (mut diff, mut size) = (0.0_f64, 0.0_f64);
    for d in 0..3 * n {
        diff = diff.max((nl.u[d] - lin.u[d]).abs());
        size = size.max(lin.u[d].abs());
    }
    assert!(
        size > 0.0 && diff <= 1e-5 * size,
        "max |u_nl − u_lin| = {diff:e}, max |u| = {size:e}"
    );
}

fn section() -> RodSection {
    RodSection {
        youngs_modulus: 2000.0,
        area: 100.0,
        stiffness_length: None,
        tension_only: false,
    }
}

#[test]
fn von_mises_truss_sits_on_its_closed_form_equilibrium() {
    // Bars from (∓a, 0) to the apex (0, h), a vertical load P down at the apex. With apex height
    // y, each bar has e = (y² − h²)/(2L) and pulls the apex with (k e / L)(±a, y); vertical
    // balance 2 k e y / L = −P gives
    //     P(y) = k y (h² − y²) / L²,  k = EA/L, L² = a² + h²,
    // stable while y > h/√3 (the limit point, P_max = 2 k h³ / (3√3 L²)). At P = 0.8 P_max the
    // apex must sit where P(y) = P (root found by bisection on (h/√3, h)), to 1e-9 of h.
    let (a, h) = (100.0, 10.0);
    let mut m = Model::new(vec![[-a, 0.0, 0.0], [a, 0.0, 0.0], [0.0, h, 0.0]]);
    m.add_rod("left", [0, 2], section());
    m.add_rod("right", [1, 2], section());
    m.fix(0, DofSet::TRANSLATIONS);
    m.fix(1, DofSet::TRANSLATIONS);
    m.fix(2, DofSet::single(Dof::Uz));
    let l = (a * a + h * h).sqrt();
    let k = 2000.0 * 100.0 / l;
    let p_of = |y: f64| k * y * (h * h - y * y) / (l * l);
    let p_max = 2.0 * k * h.powi(3) / (3.0 * 3f64.sqrt() * l * l);
    let p = 0.8 * p_max;
    let (mut lo, mut hi) = (h / 3f64.sqrt(), h);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        // P(y) falls from P_max to 0 on this branch
        if p_of(mid) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let y = 0.5 * (lo + hi);
    let mut s =
        NonlinearSolver::new(&m, SolverOptions::default(), NonlinearOptions::default()).unwrap();
    let sol = s
        .solve(&LoadCase::named("P").with_force(2, [0.0, -p, 0.0]))
        .unwrap();
    let apex = sol.displacement(2);
    assert!(
        (h + apex[1] - y).abs() < 1e-9 * h,
        "apex at {}, closed form {y}",
        h + apex[1]
    );
    assert!(
        apex[0].abs() < 1e-9 * h,
        "apex moved sideways by {}",
        apex[0]
    );
    // Each bar's axial force N = k e l/L, compression: N = −P l / (2 y).
    let lc = (a * a + y * y).sqrt();
    for f in s.rod_forces() {
        let expected = -p * lc / (2.0 * y);
        assert!(
            (f - expected).abs() < 1e-8 * expected.abs(),
            "N = {f}, closed form {expected}"
        );
    }
    // The linear truss answers P/(2k (h/L)²) of deflection: the shallow truss softens, and the
    // true deflection is over 20 % larger.
    let lin = p / (2.0 * k * (h / l).powi(2));
    assert!(h - y > 1.2 * lin, "linear {lin}, nonlinear {}", h - y);
}

#[test]
fn a_rigid_rotation_strains_no_rod() {
    // A rod tetrahedron turned rigidly by 60° about (1, 1, 1)/√3: nodes 1 and 2 prescribed to
    // their turned positions, node 3 prescribed in x and y and free in z, node 0 fixed. Green–
    // Lagrange bars carry nothing (|N| ≤ 1e-9 EA) and node 3 reaches its turned position; the
    // linear rods, whose elongation n·(u₂ − u₁) a rotation does not keep at zero, carry forces
    // of order EA · θ²/2.
    let x = [
        [0.0, 0.0, 0.0],
        [50.0, 0.0, 0.0],
        [0.0, 40.0, 0.0],
        [10.0, 10.0, 30.0],
    ];
    let mut m = Model::new(x.to_vec());
    for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
        m.add_rod(&format!("{i}{j}"), [i, j], section());
    }
    m.fix(0, DofSet::TRANSLATIONS);
    m.fix(1, DofSet::TRANSLATIONS);
    m.fix(2, DofSet::TRANSLATIONS);
    m.fix(3, DofSet(0b011));
    let axis = nalgebra::Vector3::new(1.0, 1.0, 1.0).normalize();
    let rot = nalgebra::Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(axis),
        60f64.to_radians(),
    );
    let turned: Vec<[f64; 3]> = x
        .iter()
        .map(|p| {
            let q = rot * nalgebra::Vector3::from(*p);
            [q.x, q.y, q.z]
        })
        .collect();
    let mut load = LoadCase::named("turn");
    for n in 1..4 {
        let comps = if n == 3 { 2 } else { 3 };
        for c in 0..comps {
            load.prescribed
                .push((n, Dof::ALL[c], turned[n][c] - x[n][c]));
        }
    }
    let mut s =
        NonlinearSolver::new(&m, SolverOptions::default(), NonlinearOptions::default()).unwrap();
    let sol = s.solve(&load).unwrap();
    let ea = 2000.0 * 100.0;
    for f in s.rod_forces() {
        assert!(f.abs() <= 1e-9 * ea, "a rigidly turned rod carries {f} N");
    }
    let z3 = x[3][2] + sol.displacement(3)[2];
    assert!(
        (z3 - turned[3][2]).abs() < 1e-9,
        "node 3 at z = {z3}, turned {}",
        turned[3][2]
    );
    let mut sys = System::new(&m, SolverOptions::default()).unwrap();
    let lin = &sys.solve(&m, std::slice::from_ref(&load)).unwrap()[0];
    let largest = recover::rod_forces(&m, lin)
        .iter()
        .fold(0.0_f64, |a, r| a.max(r.force.abs()));
    assert!(largest > 1e-3 * ea, "linear rods carry at most {largest} N");
}
