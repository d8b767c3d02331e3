//! Stresses reported per block (one body, one material) and away from RBE2 patches, against
//! answers that do not come from the engine's recovery:
//! - two materials side by side in one bar (shared nodes on the interface) under a uniform
//!   axial strain: σ_xx = E_i·ε in each, exactly; an average across the interface would give
//!   the element-count-weighted mean of the two, computed here from the connectivity;
//! - a bar held and pulled through rigid spiders on its end faces: far from them the stress is
//!   F/A (Saint-Venant), near them the rigid patches raise it.

use elbow_effort::fem::element::face::traction_loads;
use elbow_effort::fem::{
    generate, recover, DofSet, LoadCase, Material, Model, Rbe2Dofs, SolidBlock, SolidKind,
    SolverOptions, System,
};

/// Cartilage and bone moduli of the paper's Table 1, MPa; one Poisson's ratio for both, so
/// that a uniform strain is the exact answer (equal lateral contraction, no interface stress).
const E_SOFT: f64 = 8.0;
const E_STIFF: f64 = 17_200.0;
const NU: f64 = 0.3;

#[test]
fn two_materials_sharing_interface_nodes_keep_their_own_nodal_stresses() {
    let (l, w, strain) = (40.0, 10.0, 1e-3);
    let g = generate::box_mesh(SolidKind::Tet10, [l, w, w], [4, 4, 2]);
    let mut m = Model::new(g.nodes.clone());
    // Elements with centroid y < w/2 are soft, the others stiff: the plane y = w/2 is a grid
    // plane, so the two blocks share its nodes.
    let (mut soft, mut stiff) = (Vec::new(), Vec::new());
    for e in g.connectivity.chunks_exact(10) {
        let y = e[..4].iter().map(|&n| g.nodes[n][1]).sum::<f64>() / 4.0;
        if y < w / 2.0 { &mut soft } else { &mut stiff }.extend_from_slice(e);
    }
    for (name, e, conn) in [("soft", E_SOFT, soft), ("stiff", E_STIFF, stiff)] {
        m.add_solid(SolidBlock {
            name: name.into(),
            body: 0,
            kind: SolidKind::Tet10,
            material: Material::new(e, NU, 0.0),
            connectivity: conn,
        });
    }
    // Symmetry planes x = 0, y = 0, z = 0; each block's end face pulled with its own E·ε.
    for n in 0..m.nodes.len() {
        let x = m.nodes[n];
        let bits = (x[0] == 0.0) as u8 | ((x[1] == 0.0) as u8) << 1 | ((x[2] == 0.0) as u8) << 2;
        if bits != 0 {
            m.fix(n, DofSet(bits));
        }
    }
    let mut lc = LoadCase::named("pull");
    for (block, e) in [(0, E_SOFT), (1, E_STIFF)] {
        let faces: Vec<_> = m
            .boundary_faces(block)
            .into_iter()
            .filter(|f| f.nodes.iter().all(|&n| m.nodes[n][0] == l))
            .collect();
        lc.nodal
            .extend(traction_loads(&m, &faces, &|_| [e * strain, 0.0, 0.0]));
    }
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let sol = s.solve(&m, &[lc]).unwrap().remove(0);
    let field = recover::stresses(&m, &sol);

    // Exact: uniaxial σ_xx = E_i ε in block i at every node, interface nodes included
    // (tolerance: round-off of a direct solve).
    let mut interface = Vec::new();
    for (block, e) in [(0, E_SOFT), (1, E_STIFF)] {
        let nodal = &field.block_nodal[block];
        for (&n, vm) in nodal.nodes.iter().zip(&nodal.von_mises) {
            assert!(
                (vm - e * strain).abs() < 1e-9 * E_STIFF * strain,
                "block {block} node {n}: {vm} vs {}",
                e * strain
            );
            if block == 0 && field.block_nodal[1].nodes.binary_search(&n).is_ok() {
                interface.push(n);
            }
        }
        let max = &field.block_max[block];
        assert!((max.max_nodal - e * strain).abs() < 1e-9 * E_STIFF * strain);
    }
    assert!(!interface.is_empty(), "the blocks share the y = w/2 plane");
    // What an average over every element at an interface node would have said: the mean of
    // the two stresses weighted by how many elements of each block touch the node. It is
    // neither material's stress (it would have been the soft block's peak).
    let touching = |block: usize, n: usize| {
        m.solids[block]
            .elements()
            .filter(|c| c.contains(&n))
            .count() as f64
    };
    for &n in &interface {
        let (a, b) = (touching(0, n), touching(1, n));
        let mixed = (a * E_SOFT + b * E_STIFF) * strain / (a + b);
        assert!(mixed > 10.0 * E_SOFT * strain && mixed < 0.9 * E_STIFF * strain);
        // The one-value-per-node field for plots shows the larger side, not the mixture.
        assert!((field.nodal_von_mises[n] - E_STIFF * strain).abs() < 1e-9 * E_STIFF * strain);
    }
}

/// A 10 × 10 × 100 mm bar: the x = 0 face on a `123456` spider whose independent node is
/// clamped, the x = L face on a `123` spider pulled along the axis by `F`.
fn bar_between_spiders(h: f64) -> (Model, LoadCase) {
    let (l, w) = (100.0, 10.0);
    let n = [
        (l / h).round() as usize,
        (w / h).round() as usize,
        (w / h).round() as usize,
    ];
    let g = generate::box_mesh(SolidKind::Tet10, [l, w, w], n);
    let mut m = Model::new(g.nodes);
    m.add_solid(SolidBlock {
        name: "bar".into(),
        body: 0,
        kind: SolidKind::Tet10,
        material: Material::new(E_STIFF, NU, 0.0),
        connectivity: g.connectivity,
    });
    let face = |m: &Model, x: f64| -> Vec<usize> {
        (0..m.nodes.len()).filter(|&i| m.nodes[i][0] == x).collect()
    };
    let (held, pulled) = (face(&m, 0.0), face(&m, l));
    let root = m.add_node([0.0, w / 2.0, w / 2.0]);
    m.add_rbe2("root", root, held, Rbe2Dofs::All);
    m.fix(root, DofSet::ALL);
    let tip = m.add_node([l, w / 2.0, w / 2.0]);
    m.add_rbe2("tip", tip, pulled, Rbe2Dofs::Translations);
    let lc = LoadCase::named("pull").with_force(tip, [FORCE_N, 0.0, 0.0]);
    (m, lc)
}

const FORCE_N: f64 = 1000.0;

#[test]
fn away_from_the_spiders_a_pulled_bar_carries_f_over_a() {
    let sigma = FORCE_N / (10.0 * 10.0);
    // Two elements across: 2h is one bar width, over which the end disturbance decays
    // (measured: away from the spiders 0.21% above F/A at the nodes, 0.07% at Gauss points;
    // at h = 2.5 mm, 2h = half a width, it is still 3.7% above).
    let h = 5.0;
    let (m, lc) = bar_between_spiders(h);
    let mut s = System::new(&m, SolverOptions::default()).unwrap();
    let sol = s.solve(&m, &[lc]).unwrap().remove(0);
    let field = recover::stresses(&m, &sol);
    let away = recover::nodes_away_from_rbe2(&m, 2.0 * h);
    // Every node within 2h of an end face is near a spider node, every other is not.
    for (i, p) in m.nodes.iter().enumerate().take(m.nodes.len() - 2) {
        let near_end = p[0] <= 2.0 * h || p[0] >= 100.0 - 2.0 * h;
        assert_eq!(away[i], !near_end, "node {i} at {p:?}");
    }
    let overall = &field.block_max[0];
    let far = recover::block_max_where(&m, &field, &away)[0]
        .clone()
        .expect("the bar's middle is far from both spiders");
    // The rigid faces stop the lateral contraction: a concentration at their edges.
    assert!(overall.max_nodal > 1.05 * sigma, "{}", overall.max_nodal);
    // Beyond 2h it has decayed (Saint-Venant): F/A within 1%.
    assert!(
        (far.max_nodal - sigma).abs() < 0.01 * sigma,
        "{}",
        far.max_nodal
    );
    assert!(
        (far.max_gauss - sigma).abs() < 0.01 * sigma,
        "{}",
        far.max_gauss
    );
}
