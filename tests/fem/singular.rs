//! Singular models give typed errors that name the free body or DOFs — never NaN.

use elbow_effort::fem::mesh::{DofSet, LoadCase};
use elbow_effort::fem::{generate, FemError, Material, Model, SolidBlock, SolidKind};
use elbow_effort::fem::{SolverOptions, System};
use elbow_effort::verification;

use crate::support::check;

#[test]
fn an_unsupported_body_is_reported_by_name() {
    check(verification::singular_free_body());
}

#[test]
fn an_internal_mechanism_is_reported_by_dof() {
    check(verification::singular_mechanism());
}

fn cube() -> Model {
    let g = generate::box_mesh(SolidKind::Tet4, [1.0, 1.0, 1.0], [1, 1, 1]);
    let mut m = Model::new(g.nodes);
    m.add_solid(SolidBlock {
        name: "cube".into(),
        body: 0,
        kind: SolidKind::Tet4,
        material: Material::new(1000.0, 0.3, 0.0),
        connectivity: g.connectivity,
    });
    m
}

#[test]
fn a_body_held_at_one_point_keeps_three_rotations_free() {
    let mut m = cube();
    m.fix(0, DofSet::TRANSLATIONS);
    match System::new(&m, SolverOptions::default()) {
        Err(FemError::Unrestrained { owners, modes, .. }) => {
            assert_eq!(owners, vec!["cube".to_string()]);
            assert_eq!(modes.len(), 3, "{modes:?}");
            assert!(modes.iter().all(|s| s.starts_with("rotation")), "{modes:?}");
            let msg = FemError::Unrestrained {
                owners,
                first_node: 0,
                modes,
            }
            .to_string();
            assert!(msg.contains("cube"), "{msg}");
        }
        other => panic!("expected Unrestrained, got {:?}", other.err()),
    }
}

#[test]
fn a_body_held_on_a_line_keeps_the_rotation_about_it_free() {
    let mut m = cube();
    for i in 0..m.nodes.len() {
        let p = m.nodes[i];
        if p[1] == 0.0 && p[2] == 0.0 {
            m.fix(i, DofSet::TRANSLATIONS);
        }
    }
    match System::new(&m, SolverOptions::default()) {
        Err(FemError::Unrestrained { modes, .. }) => {
            assert_eq!(modes.len(), 1, "{modes:?}");
            assert!(
                modes[0].starts_with("rotation about (1.000")
                    || modes[0].starts_with("rotation about (-1.000"),
                "{modes:?}"
            );
        }
        other => panic!("expected Unrestrained, got {:?}", other.err()),
    }
}

#[test]
fn a_load_on_a_node_nothing_uses_is_refused() {
    let mut m = cube();
    for i in 0..4 {
        m.fix(i, DofSet::TRANSLATIONS);
    }
    let orphan = m.add_node([5.0, 5.0, 5.0]);
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let lc = LoadCase::named("x").with_force(orphan, [1.0, 0.0, 0.0]);
    assert!(matches!(s.solve(&m, &[lc]), Err(FemError::InvalidModel(_))));
}

#[test]
fn a_rod_between_coincident_nodes_is_refused() {
    let mut m = cube();
    for i in 0..4 {
        m.fix(i, DofSet::TRANSLATIONS);
    }
    let twin = m.add_node(m.nodes[5]);
    m.add_rod(
        "zero",
        [5, twin],
        elbow_effort::fem::RodSection {
            youngs_modulus: 1.0,
            area: 1.0,
            stiffness_length: Some(10.0),
            tension_only: false,
        },
    );
    match System::new(&m, SolverOptions::default()) {
        Err(FemError::InvalidModel(msg)) => assert!(msg.contains("zero"), "{msg}"),
        other => panic!("expected InvalidModel, got {:?}", other.err()),
    }
}
