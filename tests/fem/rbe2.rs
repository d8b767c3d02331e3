//! RBE2 rigid spiders, imposed by master–slave elimination.
//!
//! Goal: a spider carrying a force at an offset transmits force and moment to the structure
//! (clamp reactions); `123` transmits no moment of its own and refuses a moment load;
//! `123456` transmits a pure moment; dependents follow u_j = u_i + θ × (x_j − x_i) exactly.
//!
//! ```text
//!   clamp |===========|·········o  independent node, offset (40, 0, 20) from the face centre
//!   x = 0  60×10×10    end face = dependents
//! ```

use elbow_effort::fem::mesh::{DofSet, LoadCase, Model, Rbe2Dofs};
use elbow_effort::fem::{FemError, SolverOptions, System};
use elbow_effort::verification;

use crate::support::check;

#[test]
fn an_offset_force_reaches_the_clamp_as_force_and_moment() {
    check(verification::rbe2_offset_force());
}

#[test]
fn a_123_spider_transmits_no_moment_and_refuses_moment_loads() {
    check(verification::rbe2_123_transmits_no_moment());
}

#[test]
fn a_123456_spider_transmits_a_pure_moment() {
    check(verification::rbe2_123456_moment());
}

fn block(dofs: Rbe2Dofs) -> (Model, usize, Vec<usize>) {
    let g = elbow_effort::fem::generate::box_mesh(
        elbow_effort::fem::SolidKind::Tet10,
        [30.0, 10.0, 10.0],
        [3, 1, 1],
    );
    let mut m = Model::new(g.nodes);
    m.add_solid(elbow_effort::fem::SolidBlock {
        name: "b".into(),
        body: 0,
        kind: g.kind,
        material: elbow_effort::fem::Material::new(17_200.0, 0.41, 1790.0),
        connectivity: g.connectivity,
    });
    let n = m.nodes.len();
    for i in 0..n {
        if m.nodes[i][0].abs() < 1e-9 {
            m.fix(i, DofSet::TRANSLATIONS);
        }
    }
    let end: Vec<usize> = (0..n)
        .filter(|&i| (m.nodes[i][0] - 30.0).abs() < 1e-9)
        .collect();
    let ind = m.add_node([45.0, 5.0, 12.0]);
    m.add_rbe2("s", ind, end.clone(), dofs);
    (m, ind, end)
}

#[test]
fn dependents_follow_the_independent_node_rigidly() {
    let (m, ind, end) = block(Rbe2Dofs::All);
    let lc = LoadCase::named("F")
        .with_force(ind, [20.0, -100.0, 30.0])
        .with_moment(ind, [500.0, -200.0, 1000.0]);
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let sol = s.solve(&m, &[lc]).unwrap().remove(0);
    let ui = sol.displacement(ind);
    let th = s
        .rotation(&sol, ind)
        .expect("123456 independent has rotations");
    let xi = m.nodes[ind];
    let scale = end
        .iter()
        .map(|&j| {
            sol.displacement(j)
                .iter()
                .map(|v| v.abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    for &j in &end {
        let r = [
            m.nodes[j][0] - xi[0],
            m.nodes[j][1] - xi[1],
            m.nodes[j][2] - xi[2],
        ];
        let rigid = [
            ui[0] + th[1] * r[2] - th[2] * r[1],
            ui[1] + th[2] * r[0] - th[0] * r[2],
            ui[2] + th[0] * r[1] - th[1] * r[0],
        ];
        let uj = sol.displacement(j);
        for k in 0..3 {
            assert!(
                (uj[k] - rigid[k]).abs() <= 1e-12 * scale,
                "node {j} comp {k}: {} vs {}",
                uj[k],
                rigid[k]
            );
        }
    }
}

#[test]
fn a_single_dependent_123_tie_at_zero_offset_is_u_j_equals_u_i() {
    // two blocks side by side, tied at one pair of coincident nodes plus a clamp on the first
    let (mut m, _, _) = block(Rbe2Dofs::Translations);
    let extra = m.add_node([30.0, 0.0, 0.0]); // coincides with a node of the end face
    let corner = (0..m.nodes.len())
        .find(|&i| m.nodes[i] == [30.0, 0.0, 0.0] && i != extra)
        .unwrap();
    m.add_rbe2("tie", corner, vec![extra], Rbe2Dofs::Translations);
    m.springs.push(elbow_effort::fem::Spring {
        name: "k".into(),
        node: extra,
        other: None,
        stiffness: [10.0, 20.0, 30.0],
    });
    let lc = LoadCase::named("F").with_force(extra, [1.0, 2.0, 3.0]);
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let sol = s.solve(&m, &[lc]).unwrap().remove(0);
    assert_eq!(s.dofs().spiders[1].as_ref().unwrap().axes.len(), 0);
    assert_eq!(sol.displacement(extra), sol.displacement(corner));
}

#[test]
fn a_dependent_that_is_also_supported_is_a_modelling_error() {
    let (mut m, _, end) = block(Rbe2Dofs::Translations);
    m.fix(end[0], DofSet::TRANSLATIONS);
    assert!(matches!(
        System::new(&m, SolverOptions::default()),
        Err(FemError::InvalidModel(_))
    ));
}

#[test]
fn a_node_dependent_in_two_spiders_is_a_modelling_error() {
    let (mut m, _, end) = block(Rbe2Dofs::Translations);
    let other = m.add_node([50.0, 5.0, 5.0]);
    m.add_rbe2("second", other, vec![end[0]], Rbe2Dofs::Translations);
    match System::new(&m, SolverOptions::default()) {
        Err(FemError::InvalidModel(msg)) => assert!(msg.contains("second"), "{msg}"),
        other => panic!("expected InvalidModel, got {:?}", other.err()),
    }
}

#[test]
fn spider_forces_on_the_dependents_add_up_to_the_independent_load() {
    // the paper's eq. (1): Σ dependent reactions = F at the independent node; and, for `123`,
    // the resultant acts through x_i, so its moment about any p is (x_i − p) × F
    let (m, ind, _) = block(Rbe2Dofs::Translations);
    let f = [5.0, -80.0, 12.0];
    let lc = LoadCase::named("F").with_force(ind, f);
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let sol = s.solve(&m, std::slice::from_ref(&lc)).unwrap().remove(0);
    let r = elbow_effort::fem::recover::residual_forces(&m, &s, &lc, &sol).unwrap();
    let w = elbow_effort::fem::recover::rbe2_forces(&m, &r)[0].on_dependents;
    for (got, want) in w.force.iter().zip(&f) {
        assert!((got - want).abs() < 1e-9 * 80.0, "{:?}", w.force);
    }
    let p = [0.0, 5.0, 5.0];
    let wp = w.moved_to(p);
    let e = [
        m.nodes[ind][0] - p[0],
        m.nodes[ind][1] - p[1],
        m.nodes[ind][2] - p[2],
    ];
    let want = [
        e[1] * f[2] - e[2] * f[1],
        e[2] * f[0] - e[0] * f[2],
        e[0] * f[1] - e[1] * f[0],
    ];
    for (got, w) in wp.moment.iter().zip(&want) {
        assert!(
            (got - w).abs() < 1e-8 * 4000.0,
            "{:?} vs {want:?}",
            wp.moment
        );
    }
}
