//! Global equilibrium of a two-body model (solids, rods, an RBE2, springs, gravity and a nodal
//! load), and the consistent gravity load against Σ ρ g V.
//!
//! Depends on: [`crate::fem`] and the report and support files of this module
//! (`super::report`, `super::support`).

use crate::fem::error::FemError;
use crate::fem::generate;
use crate::fem::mesh::{DofSet, LoadCase, Model, Rbe2Dofs, RodSection, SolidBlock};
use crate::fem::recover;
use crate::fem::reference::SolidKind;
use crate::fem::solve::System;
use crate::fem::Material;
use crate::verification::report::Case;
use crate::verification::support::{nodes_where, opts};

/// Two bodies (a clamped Tet10 block, a second Tet10 block hanging from it by a ROD and an RBE2
/// spider, held laterally by soft springs), gravity on both, plus a nodal load.
pub fn two_body_model() -> (Model, LoadCase) {
    let bone = Material::new(17_200.0, 0.41, 1790.0);
    let soft = Material::new(8.0, 0.49, 1150.0);
    let a = generate::box_mesh(SolidKind::Tet10, [20.0, 60.0, 20.0], [2, 4, 2]);
    let mut m = Model::new(a.nodes);
    m.add_solid(SolidBlock {
        name: "upper".into(),
        body: 0,
        kind: SolidKind::Tet10,
        material: bone,
        connectivity: a.connectivity,
    });
    let b = generate::box_mesh(SolidKind::Tet10, [20.0, 40.0, 20.0], [2, 3, 2]);
    let off = m.nodes.len();
    for p in &b.nodes {
        m.nodes.push([p[0] + 40.0, p[1] - 50.0, p[2]]);
    }
    m.add_solid(SolidBlock {
        name: "lower".into(),
        body: 1,
        kind: SolidKind::Tet10,
        material: soft,
        connectivity: b.connectivity.iter().map(|&i| i + off).collect(),
    });
    for n in nodes_where(&m, |x| (x[1] - 60.0).abs() < 1e-9) {
        m.fix(n, DofSet::TRANSLATIONS);
    }
    // rod from a node at the upper block's side to the spider over the lower block's top face
    let top_lower: Vec<usize> = (off..m.nodes.len())
        .filter(|&i| (m.nodes[i][1] + 10.0).abs() < 1e-9)
        .collect();
    let hub = m.add_node([50.0, 0.0, 10.0]);
    m.add_rbe2("lower_top", hub, top_lower, Rbe2Dofs::Translations);
    let anchor = m
        .nearest_node(&m.block_nodes(0), [20.0, 30.0, 10.0])
        .expect("nodes");
    m.add_rod(
        "hanger",
        [anchor, hub],
        RodSection {
            youngs_modulus: 2000.0,
            area: 100.0,
            stiffness_length: Some(120.0),
            tension_only: true,
        },
    );
    // a second hanger straight above the spider carries the weight; springs hold it sideways
    let above = m
        .nearest_node(&m.block_nodes(0), [20.0, 60.0, 10.0])
        .expect("nodes");
    m.add_rod(
        "vertical",
        [above, hub],
        RodSection {
            youngs_modulus: 2000.0,
            area: 100.0,
            stiffness_length: None,
            tension_only: true,
        },
    );
    let corner = m
        .nearest_node(&m.block_nodes(1), [40.0, -50.0, 0.0])
        .expect("nodes");
    m.springs.push(crate::fem::mesh::Spring {
        name: "lateral".into(),
        node: corner,
        other: None,
        stiffness: [50.0, 50.0, 50.0],
    });
    let corner2 = m
        .nearest_node(&m.block_nodes(1), [60.0, -50.0, 20.0])
        .expect("nodes");
    m.springs.push(crate::fem::mesh::Spring {
        name: "lateral2".into(),
        node: corner2,
        other: None,
        stiffness: [50.0, 50.0, 50.0],
    });
    let tipn = m
        .nearest_node(&m.block_nodes(1), [60.0, -50.0, 10.0])
        .expect("nodes");
    let lc = LoadCase::named("gravity+load")
        .with_gravity([0.0, -9810.0, 0.0])
        .with_force(tipn, [3.0, -150.0, 1.0]);
    (m, lc)
}

/// Equilibrium: support and spring reactions balance the applied loads (gravity included), force
/// and moment, to 1e-8 relative.
pub fn equilibrium_gravity() -> Case {
    let what = "two bodies, rods, RBE2, springs, gravity + wrist-like load: |Σ reactions + Σ loads| / |Σ loads| (force and moment about the origin)";
    let (m, lc) = two_body_model();
    let run = || -> Result<Case, FemError> {
        let mut s = System::new(&m, opts())?;
        let sol = s.solve(&m, std::slice::from_ref(&lc))?.remove(0);
        let r = recover::residual_forces(&m, &s, &lc, &sol)?;
        let o = [0.0; 3];
        let mut tot = recover::total_reaction(&m, &recover::support_reactions(&m, &s, &r), o);
        // grounded springs are supports too: their force on the structure is −k u
        for sp in &m.springs {
            let u = sol.displacement(sp.node);
            let fs = [
                -sp.stiffness[0] * u[0],
                -sp.stiffness[1] * u[1],
                -sp.stiffness[2] * u[2],
            ];
            tot.add(m.nodes[sp.node], fs, [0.0; 3]);
        }
        let app = recover::applied_resultant(&m, &s, &lc, o)?;
        let nf = app.force.iter().map(|v| v * v).sum::<f64>().sqrt();
        let nm = app.moment.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut worst: f64 = 0.0;
        for k in 0..3 {
            worst = worst.max((tot.force[k] + app.force[k]).abs() / nf);
            worst = worst.max((tot.moment[k] + app.moment[k]).abs() / nm);
        }
        Ok(Case::new("equilibrium_gravity", what, worst, 0.0, 1e-8))
    };
    run().unwrap_or_else(|e| Case::failed("equilibrium_gravity", what, 0.0, 1e-8, e))
}

/// The consistent gravity load of the two-body model adds up to Σ ρ_b g V_b with the boxes'
/// volumes computed by hand (20·60·20 and 20·40·20 mm³).
pub fn gravity_total_load() -> Case {
    let what = "Σ consistent gravity load (y) vs Σ ρ g V of the two boxes";
    let (m, _) = two_body_model();
    let g = LoadCase::named("g").with_gravity([0.0, -9810.0, 0.0]);
    let expected = -9810.0 * (1790e-12 * 20.0 * 60.0 * 20.0 + 1150e-12 * 20.0 * 40.0 * 20.0);
    match System::new(&m, opts()).and_then(|s| recover::applied_resultant(&m, &s, &g, [0.0; 3])) {
        Ok(w) => Case::new("gravity_total_load", what, w.force[1], expected, 1e-12),
        Err(e) => Case::failed("gravity_total_load", what, expected, 1e-12, e),
    }
}
