//! Global equilibrium and gravity.
//!
//! Goal: reactions balance applied loads (forces and moments, gravity included) to 1e-8
//! relative on a two-body model with rods, an RBE2 and springs; the consistent gravity load adds
//! up to ρ g V; a straight Tet10's body-force vector has the textbook split (corners −1/20 of the
//! weight, midnodes 1/5: Zienkiewicz & Taylor vol. 1, §8.8).

use elbow_effort::fem::element::solid;
use elbow_effort::fem::reference::{SolidKind, TET10_EDGES};
use elbow_effort::verification;

use crate::support::check;

#[test]
fn reactions_balance_loads_and_gravity() {
    check(verification::equilibrium_gravity());
}

#[test]
fn gravity_adds_up_to_rho_g_v() {
    check(verification::gravity_total_load());
}

#[test]
fn straight_tet10_body_force_is_minus_one_twentieth_at_corners_and_one_fifth_at_midnodes() {
    let c = [
        [0.0, 0.0, 0.0],
        [2.0, 0.1, 0.0],
        [0.3, 1.5, 0.2],
        [0.1, 0.4, 1.7],
    ];
    let mut x = c.to_vec();
    for &[a, b] in &TET10_EDGES {
        x.push([
            0.5 * (c[a][0] + c[b][0]),
            0.5 * (c[a][1] + c[b][1]),
            0.5 * (c[a][2] + c[b][2]),
        ]);
    }
    let v = solid::volume(SolidKind::Tet10, &x);
    let v_exact = {
        let u = [c[1][0], c[1][1], c[1][2]];
        let w = [c[2][0], c[2][1], c[2][2]];
        let z = [c[3][0], c[3][1], c[3][2]];
        (u[0] * (w[1] * z[2] - w[2] * z[1]) - u[1] * (w[0] * z[2] - w[2] * z[0])
            + u[2] * (w[0] * z[1] - w[1] * z[0]))
            / 6.0
    };
    assert!((v - v_exact).abs() < 1e-14 * v_exact);
    let b = [0.0, -2.0, 0.0];
    let mut f = vec![0.0; 30];
    solid::body_force(SolidKind::Tet10, &x, b, &mut f);
    let w = -2.0 * v_exact;
    for a in 0..10 {
        let want = if a < 4 { -w / 20.0 } else { w / 5.0 };
        assert!(
            (f[3 * a + 1] - want).abs() < 1e-14,
            "node {a}: {} vs {want}",
            f[3 * a + 1]
        );
        assert_eq!(f[3 * a], 0.0);
    }
}
