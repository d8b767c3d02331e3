//! Lamé's thick-walled cylinder under internal pressure, plane strain.
//!
//! Reference: Timoshenko & Goodier, *Theory of Elasticity*, §28 (closed form in
//! `verification::analytical::LameCylinder`). Goal: the bore's radial displacement (which
//! depends on ν through (1 + ν)(1 − 2ν), so a wrong λ fails here) and the hoop stress through
//! the wall (which depends on no material constant) converge to the closed form.
//!
//! ```text
//!   quarter section 0 ≤ θ ≤ 90°, a = 10, b = 20 mm, one slice 5 mm thick (8 × 24 × 1 cells)
//!   p = 100 MPa on the bore; u_x = 0 on x = 0, u_y = 0 on y = 0, u_z = 0 on both faces
//! ```

use elbow_effort::verification::{self, analytical::LameCylinder};

use crate::support::check;

#[test]
fn the_bore_moves_out_as_lame_says() {
    check(verification::lame_cylinder_displacement());
}

#[test]
fn the_hoop_stress_through_the_wall_is_lames() {
    check(verification::lame_cylinder_hoop_stress());
}

#[test]
fn the_closed_form_satisfies_its_own_boundary_conditions() {
    // σ_rr(a) = −p, σ_rr(b) = 0, and ε_θθ = u_r/r agrees with Hooke's law in plane strain:
    // ε_θθ = ((1 − ν²)σ_θθ − ν(1 + ν)σ_rr)/E.
    let c = LameCylinder {
        a: 10.0,
        b: 20.0,
        p: 100.0,
        e: 210_000.0,
        nu: 0.3,
    };
    assert!((c.radial_stress(c.a) + c.p).abs() < 1e-12);
    assert!(c.radial_stress(c.b).abs() < 1e-12);
    for r in [10.0, 13.0, 20.0] {
        let hooke = ((1.0 - c.nu * c.nu) * c.hoop_stress(r)
            - c.nu * (1.0 + c.nu) * c.radial_stress(r))
            / c.e;
        let strain = c.radial_displacement(r) / r;
        assert!(
            (strain - hooke).abs() < 1e-12 * hooke.abs(),
            "r = {r}: {strain} vs {hooke}"
        );
    }
}

#[test]
fn both_errors_fall_as_the_mesh_is_refined() {
    // The module doc of `verification::lame` quotes this study (h^2.2 for the displacement,
    // h^1.6 for the worst Gauss-point stress); halving h must at least halve both errors.
    let c = LameCylinder {
        a: 10.0,
        b: 20.0,
        p: 100.0,
        e: 210_000.0,
        nu: 0.3,
    };
    let errors: Vec<(f64, f64)> = [[2, 6, 1], [4, 12, 1], [8, 24, 1]]
        .into_iter()
        .map(|cells| {
            let u = verification::lame_bore_displacement(cells).unwrap();
            let (hoop, _, _) = verification::lame_worst_hoop_stress(cells).unwrap();
            let exact = c.radial_displacement(c.a);
            ((u - exact).abs() / exact, hoop / c.hoop_stress(c.a))
        })
        .collect();
    for pair in errors.windows(2) {
        assert!(
            pair[1].0 < 0.5 * pair[0].0 && pair[1].1 < 0.5 * pair[0].1,
            "{errors:?}"
        );
    }
    assert_eq!(
        verification::LAME_CELLS,
        [8, 24, 1],
        "the study's finest mesh is the cases'"
    );
}
