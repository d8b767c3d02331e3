//! Static (Guyan) condensation onto retained nodes, checked against the full solve.

use elbow_effort::fem::condense::condense;
use elbow_effort::fem::mesh::{DofSet, LoadCase};
use elbow_effort::fem::{generate, Material, Model, SolidBlock, SolidKind, SolverOptions, System};
use elbow_effort::verification;

#[test]
fn condensed_stiffness_and_loads_reproduce_the_full_solve() {
    let c = verification::guyan_condensation();
    assert!(c.passed, "{c:?}");
}

#[test]
fn a_free_body_condenses_to_a_symmetric_matrix_with_six_rigid_modes_and_recovers_the_field() {
    // An unsupported block condensed onto four corner nodes of its ends: K* (12×12) must be
    // symmetric with exactly 6 zero eigenvalues (rigid modes pass through exactly), and
    // recover() must reproduce the full solve of the same block once the corners are supported.
    let g = generate::box_mesh(SolidKind::Tet10, [30.0, 10.0, 10.0], [3, 1, 1]);
    let mut m = Model::new(g.nodes);
    m.add_solid(SolidBlock {
        name: "bone".into(),
        body: 0,
        kind: SolidKind::Tet10,
        material: Material::new(17_200.0, 0.41, 1790.0),
        connectivity: g.connectivity,
    });
    let find = |m: &Model, p: [f64; 3]| (0..m.nodes.len()).find(|&i| m.nodes[i] == p).unwrap();
    let keep = vec![
        find(&m, [0.0, 0.0, 0.0]),
        find(&m, [0.0, 10.0, 10.0]),
        find(&m, [30.0, 0.0, 10.0]),
        find(&m, [30.0, 10.0, 0.0]),
    ];
    let g_load = LoadCase::named("g").with_gravity([0.0, -9810.0, 0.0]);
    let mut c = condense(
        &m,
        &keep,
        std::slice::from_ref(&g_load),
        SolverOptions::default(),
    )
    .unwrap();
    let n = c.stiffness.len();
    let nr = (n as f64).sqrt() as usize;
    let k = nalgebra::DMatrix::from_row_slice(nr, nr, &c.stiffness);
    let eig = nalgebra::SymmetricEigen::new(k.clone());
    let lmax = eig.eigenvalues.max();
    let zeros = eig
        .eigenvalues
        .iter()
        .filter(|l| l.abs() < 1e-9 * lmax)
        .count();
    assert_eq!(zeros, 6, "eigenvalues {:?}", eig.eigenvalues);
    // the condensed gravity load carries the body's whole weight
    let fy: f64 = (0..nr).filter(|i| i % 3 == 1).map(|i| c.loads[0][i]).sum();
    let w = -9810.0 * 1790e-12 * 3000.0;
    assert!((fy - w).abs() < 1e-10 * w.abs(), "{fy} vs {w}");
    // recover with prescribed retained displacements = full solve with the same supports
    let ur: Vec<f64> = (0..nr).map(|i| 1e-3 * ((i * 7 % 5) as f64 - 2.0)).collect();
    let rec = c.recover(&ur, &g_load).unwrap();
    let mut full = m.clone();
    let mut lc = g_load.clone();
    for (i, &(node, d)) in c.retained.iter().enumerate() {
        if i % 3 == 0 {
            full.fix(node, DofSet::TRANSLATIONS);
        }
        lc.prescribed.push((node, d, ur[i]));
    }
    let mut s = System::new(&full, SolverOptions::default()).unwrap();
    let u = s.solve(&full, &[lc]).unwrap().remove(0);
    let scale = u.u.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for (a, b) in rec.u.iter().zip(&u.u) {
        assert!((a - b).abs() <= 1e-9 * scale);
    }
}
