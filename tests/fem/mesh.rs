//! Mesh generation and topology queries.

use elbow_effort::fem::element::solid::block_volume;
use elbow_effort::fem::{generate, Material, Model, SolidBlock, SolidKind};

fn model(g: generate::GridMesh) -> Model {
    let mut m = Model::new(g.nodes);
    m.add_solid(SolidBlock {
        name: "b".into(),
        body: 0,
        kind: g.kind,
        material: Material::new(1.0, 0.3, 1e-9),
        connectivity: g.connectivity,
    });
    m
}

#[test]
fn a_box_has_two_triangles_per_boundary_square_and_the_expected_surface_nodes() {
    let (a, b, c) = (3usize, 2usize, 4usize);
    let m = model(generate::box_mesh(
        SolidKind::Tet10,
        [3.0, 2.0, 4.0],
        [a, b, c],
    ));
    assert_eq!(m.solids[0].len(), 6 * a * b * c);
    assert_eq!(m.boundary_faces(0).len(), 4 * (a * b + b * c + c * a));
    let fine = (2 * a + 1) * (2 * b + 1) * (2 * c + 1);
    let inner = (2 * a - 1) * (2 * b - 1) * (2 * c - 1);
    assert_eq!(m.nodes.len(), fine);
    assert_eq!(m.surface_nodes(0).len(), fine - inner);
    // every element is positive
    let v = block_volume(&m, &m.solids[0]);
    assert!((v - 24.0).abs() < 1e-12, "volume {v}");
}

#[test]
fn boundary_faces_point_outward() {
    let m = model(generate::box_mesh(
        SolidKind::Tet4,
        [1.0, 1.0, 1.0],
        [2, 2, 2],
    ));
    for f in m.boundary_faces(0) {
        let p: Vec<[f64; 3]> = f.nodes.iter().map(|&i| m.nodes[i]).collect();
        let u = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
        let w = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
        let n = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        let c = [
            (p[0][0] + p[1][0] + p[2][0]) / 3.0 - 0.5,
            (p[0][1] + p[1][1] + p[2][1]) / 3.0 - 0.5,
            (p[0][2] + p[1][2] + p[2][2]) / 3.0 - 0.5,
        ];
        assert!(n[0] * c[0] + n[1] * c[1] + n[2] * c[2] > 0.0);
    }
}

#[test]
fn curved_tet10_cylinder_volume_approaches_pi_r2_l() {
    let (r, l) = (10.0, 50.0);
    let m = model(generate::cylinder(SolidKind::Tet10, r, l, 8, 10));
    let v = block_volume(&m, &m.solids[0]);
    let exact = std::f64::consts::PI * r * r * l;
    // quadratic boundary: the area error of the isoparametric circle is O(h⁴)-small
    assert!(((v - exact) / exact).abs() < 2e-4, "{v} vs {exact}");
    // every surface node at z strictly inside lies on the circle or inside it
    for &n in &m.surface_nodes(0) {
        let p = m.nodes[n];
        let rr = (p[0] * p[0] + p[1] * p[1]).sqrt();
        assert!(rr <= r + 1e-9);
    }
}

#[test]
fn nodes_within_a_radius_are_found() {
    let m = model(generate::box_mesh(
        SolidKind::Tet4,
        [2.0, 2.0, 2.0],
        [2, 2, 2],
    ));
    let near = m.surface_nodes_within(0, [0.0, 0.0, 0.0], 1.0 + 1e-9);
    let mut near = near;
    near.sort_unstable();
    // the corner and its three neighbours along the axes
    assert_eq!(near.len(), 4, "{near:?}");
    assert_eq!(
        m.nearest_node(&m.block_nodes(0), [1.9, 2.1, 0.05]),
        (0..m.nodes.len()).find(|&i| m.nodes[i] == [2.0, 2.0, 0.0])
    );
}
