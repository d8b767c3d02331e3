//! The tension-only search (`model::fe::tension`) on a system built to need re-activation, and
//! its exit conditions checked against a closed form written here.
//!
//! ```text
//!            rod 1 (e_y, k = 2)
//!                  |
//!   rod 0 ── node ─┘      node: held in the plane by a weak spring 0.2 N/mm in x and y;
//!   (e_x, k = 4)  \       loads: G = (0.5, 0) N always, plus w·U, U = (−0.1, 0.3)
//!                  \
//!                 rod 2 (d = (−1, −2)/√5, k = 4)
//! ```
//!
//! Each rod runs from a fixed support at −L·d to the node, so its force is k·d·u. At w = 50 N
//! all three rods on leave rod 2 the most compressed; off it goes, then rod 0 — and with both
//! off, rod 2 would be stretched: it must come back. A loop that only ever switches rods off
//! stops at {0, 2} slack with rod 2 being stretched. The answer is {0} slack, with rods 1 and 2
//! in tension, from w = 11 N up (below, rod 2 goes slack again).

use elbow_effort::fem::mesh::{Dof, DofSet, LoadCase, Model, RodSection, Spring};
use elbow_effort::fem::{recover, SolverOptions, System};
use elbow_effort::model::fe::{solve_tension_only, RodSolve, TensionOnly, TENSION_TOLERANCE};
use elbow_effort::model::ModelError;

const L: f64 = 100.0;
const G: [f64; 3] = [0.5, 0.0, 0.0];
const U: [f64; 3] = [-0.1, 0.3, 0.0];
const BASE: f64 = 0.2;

fn directions() -> [([f64; 2], f64); 3] {
    let s5 = 5.0_f64.sqrt();
    [
        ([1.0, 0.0], 4.0),
        ([0.0, 1.0], 2.0),
        ([-1.0 / s5, -2.0 / s5], 4.0),
    ]
}

/// The system as an FE model: node 0 free in the plane, one support node per rod.
fn model() -> Model {
    let mut m = Model::new(vec![[0.0; 3]]);
    for (i, (d, k)) in directions().into_iter().enumerate() {
        let support = m.add_node([-L * d[0], -L * d[1], 0.0]);
        let section = RodSection {
            youngs_modulus: k * L,
            area: 1.0,
            stiffness_length: None,
            tension_only: true,
        };
        m.add_rod(&format!("rod{i}"), [support, 0], section);
        m.fix(support, DofSet::TRANSLATIONS);
    }
    m.springs.push(Spring {
        name: "base".into(),
        node: 0,
        other: None,
        stiffness: [BASE, BASE, 0.0],
    });
    m.fix(0, DofSet::single(Dof::Uz));
    m
}

/// The FE model as the tension-only search solves it (what the elbow's full strategy does).
struct Cables {
    model: Model,
}

impl RodSolve for Cables {
    type Solved = Vec<elbow_effort::fem::Solution>;

    fn solve(&mut self, off: &[bool]) -> Result<Self::Solved, ModelError> {
        for (rod, &off) in self.model.rods.iter_mut().zip(off) {
            rod.enabled = !off;
        }
        let cases = [
            LoadCase::named("G").with_force(0, G),
            LoadCase::named("U").with_force(0, U),
        ];
        Ok(System::new(&self.model, SolverOptions::default())?.solve(&self.model, &cases)?)
    }

    fn rod_force(&self, solved: &Self::Solved, rod: usize) -> (f64, f64) {
        // k·elongation whether the rod is on or not (recovery reports 0 for a disabled rod).
        let k = self.model.rods[rod].section.youngs_modulus / L;
        let force = |s| recover::rod_forces(&self.model, s)[rod].elongation * k;
        (force(&solved[0]), force(&solved[1]))
    }
}

fn solve_at(w: f64) -> TensionOnly<Vec<elbow_effort::fem::Solution>> {
    solve_tension_only(&mut Cables { model: model() }, 3, w).unwrap()
}

/// Rod forces of the slack set {0} with rods 1 and 2 on, from the 2×2 stiffness written out:
/// K = 0.2·I + 2·e_y e_yᵀ + 4·d dᵀ, u = K⁻¹(G + wU), F_i = k_i d_i·u.
fn closed_form(w: f64) -> [f64; 3] {
    let [(_, _), (d1, k1), (d2, k2)] = directions();
    let kxx = BASE + k1 * d1[0] * d1[0] + k2 * d2[0] * d2[0];
    let kxy = k1 * d1[0] * d1[1] + k2 * d2[0] * d2[1];
    let kyy = BASE + k1 * d1[1] * d1[1] + k2 * d2[1] * d2[1];
    let (px, py) = (G[0] + w * U[0], G[1] + w * U[1]);
    let det = kxx * kyy - kxy * kxy;
    let u = [(kyy * px - kxy * py) / det, (kxx * py - kxy * px) / det];
    let force = |(d, k): ([f64; 2], f64)| k * (d[0] * u[0] + d[1] * u[1]);
    let dirs = directions();
    [force(dirs[0]), force(dirs[1]), force(dirs[2])]
}

#[test]
fn a_rod_switched_off_early_is_switched_back_on() {
    let t = solve_at(50.0);
    let (on, off) = (false, true);
    assert_eq!(
        t.tried,
        vec![
            vec![on, on, on],
            vec![on, on, off],  // rod 2, the most compressed, off
            vec![off, on, off], // rod 0 compressed now, off
            vec![off, on, on],  // rod 2 would be stretched: back on
        ],
        "the sets solved"
    );
    assert_eq!(t.slack, vec![true, false, false]);
}

#[test]
fn the_answer_meets_both_exit_conditions_and_the_closed_form() {
    let w = 50.0;
    let t = solve_at(w);
    let exact = closed_form(w);
    let tol = TENSION_TOLERANCE * exact.iter().fold(1.0_f64, |m, f| m.max(f.abs()));
    // Rod 0 is slack: the closed form's k·d·u for it is its would-be force, which must be
    // compressive; rods 1 and 2 carry what the closed form says, in tension.
    assert!(
        exact[0] < -tol,
        "slack rod would be compressed: {}",
        exact[0]
    );
    assert_eq!(t.forces[0], (0.0, 0.0), "a slack rod carries nothing");
    for rod in [1, 2] {
        let (g, u) = t.forces[rod];
        let force = g + w * u;
        assert!(force > tol, "rod {rod} in tension: {force}");
        // Direct solves of a 3-DOF system: round-off bound.
        assert!(
            (force - exact[rod]).abs() < 1e-12 * exact[rod].abs().max(1.0),
            "rod {rod}: {force} vs closed form {}",
            exact[rod]
        );
    }
    // The set a switch-off-only loop would end on, {0, 2} slack, stretches rod 2.
    let mut cables = Cables { model: model() };
    let stopped = cables.solve(&[true, false, true]).unwrap();
    let (g, u) = cables.rod_force(&stopped, 2);
    assert!(
        g + w * u > tol,
        "rod 2 stretched in {{0, 2}} slack: {}",
        g + w * u
    );
}

#[test]
fn the_slack_set_holds_exactly_over_the_loads_it_records() {
    let t = solve_at(50.0);
    // Rod 2's force in the answer, F_g + w·F_u, crosses zero at w = 11 N (closed form: the
    // answer's set is right where rod 2 pulls; rods 0 and 1 change sign lower, at 2.65 and
    // 1.74 N); no upper end.
    assert!(
        closed_form(11.0)[2].abs() < 1e-12,
        "{}",
        closed_form(11.0)[2]
    );
    assert!(
        (t.valid_loads.from_n - 11.0).abs() < 1e-9,
        "{:?}",
        t.valid_loads
    );
    assert_eq!(t.valid_loads.to_n, None);
    // Just inside, the search lands on the same set; just outside, on another.
    assert_eq!(solve_at(11.0 + 1e-6).slack, t.slack);
    assert_ne!(solve_at(11.0 - 1e-6).slack, t.slack);
}
