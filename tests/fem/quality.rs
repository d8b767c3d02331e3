//! Mesh quality: the paper's Jacobian criterion q = 1 − J_elem/J_ideal.

use elbow_effort::fem::quality::{scaled_jacobian_distortion, summary};
use elbow_effort::fem::reference::{SolidKind, TET10_EDGES};
use elbow_effort::fem::{generate, Material, Model, SolidBlock};

fn with_midnodes(c: &[[f64; 3]; 4], bump: f64) -> Vec<[f64; 3]> {
    let mut x = c.to_vec();
    for &[a, b] in &TET10_EDGES {
        x.push([
            0.5 * (c[a][0] + c[b][0]) + bump,
            0.5 * (c[a][1] + c[b][1]),
            0.5 * (c[a][2] + c[b][2]),
        ]);
    }
    x
}

const REGULAR: [[f64; 3]; 4] = [
    [1.0, 1.0, 1.0],
    [1.0, -1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
];

#[test]
fn a_regular_tetrahedron_is_perfect() {
    // orient positively
    let c = [REGULAR[0], REGULAR[2], REGULAR[1], REGULAR[3]];
    assert!(scaled_jacobian_distortion(SolidKind::Tet4, &c).abs() < 1e-12);
    assert!(scaled_jacobian_distortion(SolidKind::Tet10, &with_midnodes(&c, 0.0)).abs() < 1e-12);
}

#[test]
fn a_cube_corner_tetrahedron_scores_one_minus_its_scaled_jacobian() {
    // corner tet (0, e1, e2, e3): at the origin s = 1/(1·1·1); at e1 the edges are (−1,0,0),
    // (−1,1,0), (−1,0,1): det = 1, lengths 1·√2·√2 → s = 1/2. Normalised by √2/2:
    // J/J_ideal = (1/2)/(√2/2) = 1/√2, so q = 1 − 1/√2.
    let c = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let q = scaled_jacobian_distortion(SolidKind::Tet4, &c);
    assert!((q - (1.0 - 1.0 / 2f64.sqrt())).abs() < 1e-12, "q = {q}");
}

#[test]
fn inverted_and_curved_elements_score_worse() {
    let c = [REGULAR[0], REGULAR[2], REGULAR[1], REGULAR[3]];
    let inv = [c[0], c[2], c[1], c[3]];
    assert!(scaled_jacobian_distortion(SolidKind::Tet4, &inv) > 1.0);
    let curved = scaled_jacobian_distortion(SolidKind::Tet10, &with_midnodes(&c, 0.3));
    assert!(curved > 0.05 && curved < 1.0, "q = {curved}");
}

#[test]
fn summary_counts_elements_above_the_paper_limit() {
    let g = generate::box_mesh(SolidKind::Tet4, [1.0, 1.0, 1.0], [2, 2, 2]);
    let mut m = Model::new(g.nodes);
    m.add_solid(SolidBlock {
        name: "cube".into(),
        body: 0,
        kind: SolidKind::Tet4,
        material: Material::new(1.0, 0.3, 0.0),
        connectivity: g.connectivity,
    });
    let s = &summary(&m)[0];
    assert_eq!(s.elements, 48);
    // Kuhn tets of a cube: corner scaled Jacobians 1/√6 (at the path's end points), so
    // q = 1 − (1/√6)/(√2/2) = 1 − 1/√3 ≈ 0.42 for every element: none above 0.6.
    let q = 1.0 - 1.0 / 3f64.sqrt();
    assert!((s.worst - q).abs() < 1e-12, "worst {}", s.worst);
    assert!((s.mean - q).abs() < 1e-12);
    assert_eq!(s.above_limit, 0);
    assert_eq!(s.inverted, 0);
}
