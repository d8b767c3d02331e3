//! Assembly and solver plumbing: serial == parallel, pattern/symbolic reuse across geometry
//! changes, multiple right-hand sides, orderings.

use elbow_effort::fem::mesh::{DofSet, LoadCase, Rbe2Dofs};
use elbow_effort::fem::{generate, FemError, Material, Model, SolidBlock, SolidKind};
use elbow_effort::fem::{OrderingChoice, SolverOptions, System};

/// A clamped Tet10 block with an RBE2 and a rod: every assembly path (plain and T-expanded).
fn model() -> (Model, usize) {
    let g = generate::box_mesh(SolidKind::Tet10, [40.0, 10.0, 12.0], [4, 2, 2]);
    let mut m = Model::new(g.nodes);
    m.add_solid(SolidBlock {
        name: "b".into(),
        body: 0,
        kind: SolidKind::Tet10,
        material: Material::new(17_200.0, 0.41, 1790.0),
        connectivity: g.connectivity,
    });
    for i in 0..m.nodes.len() {
        if m.nodes[i][0].abs() < 1e-9 {
            m.fix(i, DofSet::TRANSLATIONS);
        }
    }
    let end: Vec<usize> = (0..m.nodes.len())
        .filter(|&i| (m.nodes[i][0] - 40.0).abs() < 1e-9)
        .collect();
    let hub = m.add_node([50.0, 5.0, 6.0]);
    m.add_rbe2("end", hub, end, Rbe2Dofs::Translations);
    let anchor = m.add_node([50.0, 60.0, 6.0]);
    m.fix(anchor, DofSet::TRANSLATIONS);
    m.add_rod(
        "m",
        [hub, anchor],
        elbow_effort::fem::RodSection {
            youngs_modulus: 2000.0,
            area: 100.0,
            stiffness_length: Some(300.0),
            tension_only: true,
        },
    );
    (m, hub)
}

fn opts(parallel: bool, ordering: OrderingChoice) -> SolverOptions {
    SolverOptions {
        parallel,
        ordering,
        ..SolverOptions::default()
    }
}

#[test]
fn parallel_assembly_equals_serial_bitwise() {
    let (m, _) = model();
    let a = System::new(&m, opts(false, OrderingChoice::NestedDissection)).unwrap();
    let b = System::new(&m, opts(true, OrderingChoice::NestedDissection)).unwrap();
    let (pa, va) = a.matrix_parts();
    let (pb, vb) = b.matrix_parts();
    assert_eq!(pa, pb);
    assert_eq!(va, vb);
}

#[test]
fn every_ordering_gives_the_same_solution() {
    let (m, hub) = model();
    let lc = LoadCase::named("F")
        .with_force(hub, [0.0, -150.0, 20.0])
        .with_gravity([0.0, -9810.0, 0.0]);
    let sols: Vec<_> = [
        OrderingChoice::NestedDissection,
        OrderingChoice::Amd,
        OrderingChoice::Identity,
    ]
    .into_iter()
    .map(|o| {
        let mut s = System::new(&m, opts(true, o)).unwrap();
        s.solve(&m, std::slice::from_ref(&lc)).unwrap().remove(0)
    })
    .collect();
    let scale = sols[0].u.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for s in &sols[1..] {
        for (x, y) in s.u.iter().zip(&sols[0].u) {
            assert!((x - y).abs() <= 1e-10 * scale);
        }
    }
    assert!(sols.iter().all(|s| s.relative_residual < 1e-10));
}

#[test]
fn several_load_cases_superpose() {
    let (m, hub) = model();
    let g = LoadCase::named("g").with_gravity([0.0, -9810.0, 0.0]);
    let unit = LoadCase::named("unit").with_force(hub, [0.0, -1.0, 0.0]);
    let both = LoadCase::named("both")
        .with_gravity([0.0, -9810.0, 0.0])
        .with_force(hub, [0.0, -150.0, 0.0]);
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let r = s.solve(&m, &[g, unit, both]).unwrap();
    let scale = r[2].u.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for k in 0..r[2].u.len() {
        let sup = r[0].u[k] + 150.0 * r[1].u[k];
        assert!((sup - r[2].u[k]).abs() <= 1e-10 * scale);
    }
}

fn rotate(p: [f64; 3], c: f64, s: f64) -> [f64; 3] {
    // rotation about z
    [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]
}

#[test]
fn a_rigidly_rotated_model_reuses_the_symbolic_factorization_and_rotates_the_answer() {
    let (m0, hub) = model();
    let f = [10.0, -150.0, 20.0];
    let mut s = System::new(&m0, SolverOptions::default()).unwrap();
    let u0 = s
        .solve(&m0, &[LoadCase::named("F").with_force(hub, f)])
        .unwrap()
        .remove(0);
    let (c, sn) = (0.6f64, 0.8f64);
    let mut m1 = m0.clone();
    for p in &mut m1.nodes {
        *p = rotate(*p, c, sn);
    }
    let twin = s.with_same_structure(&m1).unwrap();
    assert!(twin.shares_symbolic_with(&s));
    s.update(&m1).unwrap();
    assert!(twin.shares_symbolic_with(&s));
    let u1 = s
        .solve(
            &m1,
            &[LoadCase::named("F").with_force(hub, rotate(f, c, sn))],
        )
        .unwrap()
        .remove(0);
    let scale = u0.u.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for n in 0..m0.nodes.len() {
        let want = rotate(u0.displacement(n), c, sn);
        let got = u1.displacement(n);
        for k in 0..3 {
            assert!((want[k] - got[k]).abs() <= 1e-9 * scale, "node {n}");
        }
    }
}

#[test]
fn a_changed_connectivity_is_refused_by_update() {
    let (m0, _) = model();
    let mut s = System::new(&m0, SolverOptions::default()).unwrap();
    let mut m1 = m0.clone();
    m1.rbe2s[0].dependents.pop();
    assert!(matches!(s.update(&m1), Err(FemError::StructureChanged(_))));
}

#[test]
fn an_inverted_element_is_refused() {
    let (mut m, _) = model();
    let e = m.solids[0].element(0).to_vec();
    m.solids[0].connectivity.swap(1, 2); // corner order flipped: negative volume
    let _ = e;
    let r = System::new(&m, SolverOptions::default());
    assert!(matches!(r, Err(FemError::InvalidModel(_))), "{:?}", r.err());
}

#[test]
fn poses_solve_in_parallel_threads_with_one_shared_symbolic_factorization() {
    let (m0, hub) = model();
    let lc = LoadCase::named("F").with_force(hub, [0.0, -150.0, 0.0]);
    let base = System::new(&m0, SolverOptions::default()).unwrap();
    let poses: Vec<Model> = [0.3f64, 0.7]
        .iter()
        .map(|a| {
            let mut m = m0.clone();
            for p in &mut m.nodes {
                *p = rotate(*p, a.cos(), a.sin());
            }
            m
        })
        .collect();
    // serial reference
    let serial: Vec<Vec<f64>> = poses
        .iter()
        .map(|m| {
            let mut s = System::new(m, SolverOptions::default()).unwrap();
            s.solve(m, std::slice::from_ref(&lc)).unwrap().remove(0).u
        })
        .collect();
    let parallel: Vec<Vec<f64>> = std::thread::scope(|sc| {
        let hs: Vec<_> = poses
            .iter()
            .map(|m| {
                let base = &base;
                let lc = &lc;
                sc.spawn(move || {
                    let mut s = base.with_same_structure(m).unwrap();
                    assert!(s.shares_symbolic_with(base));
                    s.solve(m, std::slice::from_ref(lc)).unwrap().remove(0).u
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (a, b) in serial.iter().zip(&parallel) {
        let scale = a.iter().fold(0.0f64, |x, v| x.max(v.abs()));
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-10 * scale);
        }
    }
}
