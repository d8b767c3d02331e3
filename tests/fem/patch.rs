//! Patch tests and reference-element checks.
//!
//! Reference: Zienkiewicz & Taylor, *The Finite Element Method* vol. 1, §9 (the patch test);
//! Stroud (1971) for the exact integrals of monomials over the tetrahedron.
//! Goal: a uniform strain field is reproduced exactly on an irregular mesh — prescribed on the
//! boundary, and as the response to the tractions of a uniform stress (then the strain must be
//! Hooke's, which pins E and ν); rigid-body motions give zero strain energy; shape functions and
//! quadrature are what they claim.
//!
//! ```text
//!   irregular box 2 × 1.5 × 1, 3×3×3 cells, 6 tets per cell, interior corners moved ±25 %:
//!   u = a + B·x prescribed on every boundary node; interior nodes free
//! ```

use elbow_effort::fem::quadrature::{tet_1, tet_4, tet_conical, tri_7};
use elbow_effort::fem::reference::{self, SolidKind};
use elbow_effort::fem::shape;
use elbow_effort::verification;

use crate::support::check;

#[test]
fn tet4_reproduces_a_uniform_strain_on_an_irregular_mesh() {
    check(verification::patch_tet4());
}

#[test]
fn tet10_reproduces_a_uniform_strain_on_an_irregular_mesh() {
    check(verification::patch_tet10());
}

#[test]
fn tet4_under_uniform_stress_tractions_recovers_that_stress() {
    check(verification::patch_traction_tet4());
}

#[test]
fn tet10_under_uniform_stress_tractions_recovers_that_stress() {
    check(verification::patch_traction_tet10());
}

/// Hooke's law for an isotropic solid written out here, in E and ν (Timoshenko & Goodier §3),
/// independently of the engine and of `verification::analytical`: σ = D ε, Voigt order
/// xx, yy, zz, xy, yz, zx with engineering shears.
fn hooke(e: f64, nu: f64, eps: &[f64; 6]) -> [f64; 6] {
    let c = e / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let normal = |i: usize| c * ((1.0 - nu) * eps[i] + nu * (eps[(i + 1) % 3] + eps[(i + 2) % 3]));
    let shear = |i: usize| c * (1.0 - 2.0 * nu) / 2.0 * eps[i];
    [
        normal(0),
        normal(1),
        normal(2),
        shear(3),
        shear(4),
        shear(5),
    ]
}

#[test]
fn uniform_stress_tractions_give_the_strain_of_hookes_law_written_here() {
    for kind in [SolidKind::Tet4, SolidKind::Tet10] {
        let run = verification::traction_patch_run(kind).unwrap();
        let (e, nu) = (run.material.youngs_modulus, run.material.poisson_ratio);
        let scale = run.applied.iter().fold(0.0_f64, |m, s| m.max(s.abs()));
        assert!(!run.strains.is_empty());
        for eps in &run.strains {
            let sigma = hooke(e, nu, eps);
            for (c, (computed, applied)) in sigma.iter().zip(&run.applied).enumerate() {
                // Exact up to round-off: the uniform strain is in both elements' spaces.
                assert!(
                    (computed - applied).abs() < 1e-9 * scale,
                    "{kind:?} component {c}: D·ε = {computed} vs applied {applied}"
                );
            }
        }
    }
}

#[test]
fn tet4_has_exactly_the_six_rigid_modes_in_its_null_space() {
    check(verification::rigid_modes_tet4());
}

#[test]
fn tet10_has_exactly_the_six_rigid_modes_in_its_null_space() {
    check(verification::rigid_modes_tet10());
}

#[test]
fn tet10_shape_functions_are_nodal_and_sum_to_one() {
    let nodes = reference::tet_node_coords(SolidKind::Tet10);
    let mut n = [0.0; 10];
    let mut dn = [[0.0; 3]; 10];
    for (a, &xi) in nodes.iter().enumerate() {
        shape::tet(SolidKind::Tet10, xi, &mut n, &mut dn);
        for (b, nb) in n.iter().enumerate() {
            let want = if a == b { 1.0 } else { 0.0 };
            assert!((nb - want).abs() < 1e-15, "N_{b} at node {a} = {nb}");
        }
    }
    // partition of unity and zero derivative sum at an arbitrary point
    shape::tet(SolidKind::Tet10, [0.17, 0.31, 0.23], &mut n, &mut dn);
    assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    for j in 0..3 {
        let s: f64 = dn.iter().map(|d| d[j]).sum();
        assert!(s.abs() < 1e-14, "Σ dN/dξ_{j} = {s}");
    }
}

#[test]
fn tet10_derivatives_match_finite_differences() {
    let xi = [0.21, 0.13, 0.37];
    let (mut n0, mut n1) = ([0.0; 10], [0.0; 10]);
    let mut dn = [[0.0; 3]; 10];
    let mut scratch = [[0.0; 3]; 10];
    shape::tet(SolidKind::Tet10, xi, &mut n0, &mut dn);
    let h = 1e-6;
    for j in 0..3 {
        let (mut xp, mut xm) = (xi, xi);
        xp[j] += h;
        xm[j] -= h;
        shape::tet(SolidKind::Tet10, xp, &mut n1, &mut scratch);
        let np = n1;
        shape::tet(SolidKind::Tet10, xm, &mut n1, &mut scratch);
        for a in 0..10 {
            let fd = (np[a] - n1[a]) / (2.0 * h);
            assert!(
                (fd - dn[a][j]).abs() < 1e-8,
                "dN_{a}/dξ_{j}: {fd} vs {}",
                dn[a][j]
            );
        }
    }
}

fn factorial(n: u32) -> f64 {
    (1..=n).map(f64::from).product()
}

/// ∫_T ξ^a η^b ζ^c = a! b! c! / (a + b + c + 3)!
fn exact_monomial(a: u32, b: u32, c: u32) -> f64 {
    factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + 3)
}

#[test]
fn tetrahedron_rules_integrate_their_degree_exactly() {
    let rules: [(&str, Vec<_>, u32); 4] = [
        ("tet_1", tet_1(), 1),
        ("tet_4", tet_4(), 2),
        ("tet_conical(3)", tet_conical(3), 3),
        ("tet_conical(4)", tet_conical(4), 5),
    ];
    for (name, rule, deg) in rules {
        for a in 0..=deg {
            for b in 0..=deg - a {
                for c in 0..=deg - a - b {
                    let q: f64 = rule
                        .iter()
                        .map(|p| {
                            p.w * p.xi[0].powi(a as i32)
                                * p.xi[1].powi(b as i32)
                                * p.xi[2].powi(c as i32)
                        })
                        .sum();
                    let e = exact_monomial(a, b, c);
                    assert!(
                        ((q - e) / e).abs() < 1e-12,
                        "{name}: ξ^{a}η^{b}ζ^{c}: {q} vs {e}"
                    );
                }
            }
        }
    }
}

#[test]
fn triangle_rule_integrates_degree_five_exactly() {
    // ∫ s^a t^b over the unit triangle = a! b! / (a + b + 2)!
    for a in 0..=5u32 {
        for b in 0..=5 - a {
            let q: f64 = tri_7()
                .iter()
                .map(|p| p.w * p.xi[0].powi(a as i32) * p.xi[1].powi(b as i32))
                .sum();
            let e = factorial(a) * factorial(b) / factorial(a + b + 2);
            assert!(((q - e) / e).abs() < 1e-12, "s^{a} t^{b}: {q} vs {e}");
        }
    }
}
