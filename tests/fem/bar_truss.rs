//! Axial members: a solid bar and ROD trusses.
//!
//! Reference: PL/(EA) and ε_lat = −ν ε_axial (uniaxial stress); Timoshenko, *Strength of Materials* I, §2.8 (the statically
//! indeterminate 3-bar truss; closed form in `verification::analytical::ThreeBarTruss`).
//!
//! ```text
//!   (−a, h) o        o (0, h)       o (a, h)     supports (fixed)
//!            \       |            /
//!             \      |  middle   /
//!         left \     |          / right
//!               \    |         /
//!                \   |        /
//!                  \ |      /
//!                    o (0, 0)   ↓ P = 150 N     free node (uz held: planar)
//! ```

use elbow_effort::fem::mesh::{DofSet, LoadCase, Model, RodSection};
use elbow_effort::fem::recover;
use elbow_effort::fem::{SolverOptions, System};
use elbow_effort::verification;

use crate::support::check;

#[test]
fn solid_bar_stretches_by_pl_over_ea() {
    check(verification::bar_axial());
}

#[test]
fn solid_bar_contracts_laterally_by_poissons_ratio() {
    // ε_lat = −ν ε_axial: the case that pins ν (bar_axial pins E only).
    check(verification::bar_lateral_contraction());
}

#[test]
fn three_bar_truss_deflects_as_hand_solved() {
    check(verification::truss_3bar());
}

#[test]
fn three_bar_truss_bar_forces_match_compatibility_solution() {
    check(verification::truss_3bar_forces());
}

fn single_rod(stiffness_length: Option<f64>, tension_only: bool) -> Model {
    let mut m = Model::new(vec![[0.0, 0.0, 0.0], [30.0, 40.0, 0.0]]);
    m.add_rod(
        "r",
        [0, 1],
        RodSection {
            youngs_modulus: 2000.0,
            area: 100.0,
            stiffness_length,
            tension_only,
        },
    );
    m.fix(0, DofSet::TRANSLATIONS);
    // The free end is held across the rod by a perpendicular "guide" rod and in z by a support,
    // so the rod alone resists motion along its axis.
    m.nodes.push([30.0 + 40.0, 40.0 - 30.0, 0.0]);
    m.add_rod(
        "guide",
        [1, 2],
        RodSection {
            youngs_modulus: 2000.0,
            area: 100.0,
            stiffness_length: None,
            tension_only: false,
        },
    );
    m.fix(2, DofSet::TRANSLATIONS);
    m.fix(1, DofSet::from_nastran("3").unwrap());
    m
}

#[test]
fn rod_stiffness_uses_the_path_length_when_given() {
    // Axial load P along the rod (unit axis (0.6, 0.8)): the guide rod is perpendicular, so it
    // carries nothing and the elongation is P·L_s/(EA) with L_s = 120 (not the 50 mm chord).
    let m = single_rod(Some(120.0), true);
    let p = 300.0;
    let lc = LoadCase::named("P").with_force(1, [0.6 * p, 0.8 * p, 0.0]);
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let sol = s.solve(&m, &[lc]).unwrap().remove(0);
    let f = recover::rod_forces(&m, &sol);
    assert!((f[0].force - p).abs() < 1e-9 * p, "force {}", f[0].force);
    let expected = p * 120.0 / (2000.0 * 100.0);
    assert!(
        (f[0].elongation - expected).abs() < 1e-12,
        "elongation {} vs {expected}",
        f[0].elongation
    );
    assert!(f[1].force.abs() < 1e-9, "guide carries {}", f[1].force);
    assert!(!f[0].violates_tension_only);
}

#[test]
fn a_tension_only_rod_in_compression_is_flagged_and_a_disabled_rod_carries_nothing() {
    let mut m = single_rod(None, true);
    let p = -300.0;
    let lc = LoadCase::named("push").with_force(1, [0.6 * p, 0.8 * p, 0.0]);
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let sol = s.solve(&m, std::slice::from_ref(&lc)).unwrap().remove(0);
    let f = recover::rod_forces(&m, &sol);
    assert!((f[0].force - p).abs() < 1e-9 * p.abs());
    assert!(f[0].violates_tension_only, "compression must be flagged");
    // Disabling it keeps the pattern (same structure); the guide rod alone then swings about
    // its fixed end (a rigid rotation about z): a typed error naming it, not NaN.
    m.rods[0].enabled = false;
    match s.update(&m) {
        Err(elbow_effort::fem::FemError::Unrestrained { owners, modes, .. }) => {
            assert!(owners.contains(&"rod guide".to_string()), "{owners:?}");
            assert_eq!(modes.len(), 1, "{modes:?}");
        }
        other => panic!("expected Unrestrained, got {:?}", other.err()),
    }
}

#[test]
fn a_uniaxial_bar_has_sigma_p_over_a_everywhere_and_von_mises_equal_to_it() {
    use elbow_effort::fem::element::face::traction_loads;
    use elbow_effort::fem::{generate, Material, SolidBlock, SolidKind};
    let (l, w, p) = (50.0, 10.0, 2000.0);
    let g = generate::box_mesh(SolidKind::Tet10, [l, w, w], [5, 2, 2]);
    let mut m = Model::new(g.nodes);
    m.add_solid(SolidBlock {
        name: "bar".into(),
        body: 0,
        kind: SolidKind::Tet10,
        material: Material::new(17_200.0, 0.41, 0.0),
        connectivity: g.connectivity,
    });
    for n in 0..m.nodes.len() {
        let x = m.nodes[n];
        let bits = (x[0] == 0.0) as u8 | ((x[1] == 0.0) as u8) << 1 | ((x[2] == 0.0) as u8) << 2;
        if bits != 0 {
            m.fix(n, DofSet(bits));
        }
    }
    let faces: Vec<_> = m
        .boundary_faces(0)
        .into_iter()
        .filter(|f| f.nodes.iter().all(|&n| m.nodes[n][0] == l))
        .collect();
    let sigma = p / (w * w);
    let lc = LoadCase {
        name: "pull".into(),
        nodal: traction_loads(&m, &faces, &|_| [sigma, 0.0, 0.0]),
        ..LoadCase::default()
    };
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let sol = s.solve(&m, &[lc]).unwrap().remove(0);
    let st = recover::stresses(&m, &sol);
    for el in &st.gauss[0] {
        for sg in el {
            assert!((sg[0] - sigma).abs() < 1e-9 * sigma, "σxx {}", sg[0]);
            for (c, v) in sg.iter().enumerate().skip(1) {
                assert!(v.abs() < 1e-9 * sigma, "σ[{c}] = {v}");
            }
        }
    }
    for vm in &st.nodal_von_mises {
        assert!((vm - sigma).abs() < 1e-9 * sigma);
    }
    let bm = &st.block_max[0];
    assert!((bm.max_gauss - sigma).abs() < 1e-9 * sigma);
    assert!((bm.max_nodal - sigma).abs() < 1e-9 * sigma);
    assert_eq!(bm.name, "bar");
}
