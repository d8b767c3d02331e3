//! Singular models: an unsupported body and an internal mechanism must each come back as the
//! engine's typed error, naming what is loose.
//!
//! Depends on: [`crate::fem`] and the report and support files of this module
//! (`super::report`, `super::support`).

use crate::fem::error::FemError;
use crate::fem::generate;
use crate::fem::mesh::{DofSet, RodSection, SolidBlock};
use crate::fem::reference::SolidKind;
use crate::fem::solve::System;
use crate::verification::report::Case;
use crate::verification::support::{model_of, nodes_where, opts, steel};

/// A second body with no support: the solver must return `Unrestrained` naming it (computed = 1
/// when it does, 0 otherwise).
pub fn singular_free_body() -> Case {
    let what =
        "clamped block plus an unsupported block: typed Unrestrained error naming \"floating\"";
    let a = generate::box_mesh(SolidKind::Tet10, [10.0, 10.0, 10.0], [1, 1, 1]);
    let mut m = model_of(a, "held", steel());
    for n in nodes_where(&m, |x| x[0].abs() < 1e-9) {
        m.fix(n, DofSet::TRANSLATIONS);
    }
    let b = generate::box_mesh(SolidKind::Tet10, [10.0, 10.0, 10.0], [1, 1, 1]);
    let off = m.nodes.len();
    m.nodes
        .extend(b.nodes.iter().map(|p| [p[0] + 30.0, p[1], p[2]]));
    m.add_solid(SolidBlock {
        name: "floating".into(),
        body: 1,
        kind: SolidKind::Tet10,
        material: steel(),
        connectivity: b.connectivity.iter().map(|&i| i + off).collect(),
    });
    let ok = match System::new(&m, opts()) {
        Err(FemError::Unrestrained { owners, modes, .. }) => {
            owners.iter().any(|o| o == "floating") && modes.len() == 6
        }
        _ => false,
    };
    Case::new(
        "singular_free_body",
        what,
        if ok { 1.0 } else { 0.0 },
        1.0,
        0.0,
    )
}

/// A held body with a rod hanging off it whose free end has no transverse stiffness: the solver
/// must return `Singular` naming the rod's end node (computed = 1 when it does).
pub fn singular_mechanism() -> Case {
    let what = "clamped block with a rod whose far end is free sideways: typed Singular error naming that node";
    let a = generate::box_mesh(SolidKind::Tet10, [10.0, 10.0, 10.0], [1, 1, 1]);
    let mut m = model_of(a, "held", steel());
    for n in nodes_where(&m, |x| x[0].abs() < 1e-9) {
        m.fix(n, DofSet::TRANSLATIONS);
    }
    let end = m.add_node([30.0, 5.0, 5.0]);
    let near = m
        .nearest_node(&m.block_nodes(0), [10.0, 5.0, 5.0])
        .expect("nodes");
    m.add_rod(
        "dangling",
        [near, end],
        RodSection {
            youngs_modulus: 2000.0,
            area: 100.0,
            stiffness_length: None,
            tension_only: false,
        },
    );
    let ok = match System::new(&m, opts()) {
        Err(FemError::Singular { dofs }) => {
            !dofs.is_empty() && dofs.iter().all(|d| d.node == Some(end))
        }
        _ => false,
    };
    Case::new(
        "singular_mechanism",
        what,
        if ok { 1.0 } else { 0.0 },
        1.0,
        0.0,
    )
}
