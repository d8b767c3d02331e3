//! Recovery from a solution: support reactions, forces through each RBE2, rod axial forces,
//! strains and stresses at Gauss points and averaged to nodes within each block, von Mises,
//! per-block maxima (overall and away from the RBE2 patches), and resultants (force and moment about a point) for equilibrium checks.
//!
//! Depends on: [`crate::fem::solve`], [`crate::fem::assembly`], [`crate::fem::constraint`],
//! [`crate::fem::element`], [`crate::fem::quadrature`], [`crate::fem::reference`],
//! [`crate::fem::material`], [`crate::fem::mesh`], [`crate::fem::error`].
//!
//! Reactions come from the full-space residual r = K·u − f evaluated element by element: at a
//! fixed DOF r is the support reaction; at an RBE2 dependent it is the force the spider applies
//! to that node (Lagrange multiplier of the eliminated constraint). Sign convention: a reaction
//! is the force the support (or spider) exerts on the structure.

use crate::fem::assembly;
use crate::fem::constraint::Role;
use crate::fem::element::{rod, solid};
use crate::fem::error::FemError;
use crate::fem::material::von_mises;
use crate::fem::mesh::{dist, LoadCase, Model, Point};
use crate::fem::quadrature::QPoint;
use crate::fem::reference::tet_node_coords;
use crate::fem::solve::{Solution, System};
use rayon::prelude::*;
use serde::Serialize;

/// Force and moment (about a stated point).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Wrench {
    /// Force, N.
    pub force: Point,
    /// Moment about `about`, N·mm.
    pub moment: Point,
    /// Reference point of the moment.
    pub about: Point,
}

impl Wrench {
    /// The same wrench with its moment taken about `p`: M_p = M + (about − p) × F.
    pub fn moved_to(&self, p: Point) -> Wrench {
        let d = [
            self.about[0] - p[0],
            self.about[1] - p[1],
            self.about[2] - p[2],
        ];
        let c = cross(d, self.force);
        Wrench {
            force: self.force,
            moment: [
                self.moment[0] + c[0],
                self.moment[1] + c[1],
                self.moment[2] + c[2],
            ],
            about: p,
        }
    }

    /// Add a force `f` acting at `x` (and a couple `m`).
    pub fn add(&mut self, x: Point, f: Point, m: Point) {
        let r = [
            x[0] - self.about[0],
            x[1] - self.about[1],
            x[2] - self.about[2],
        ];
        let c = cross(r, f);
        for k in 0..3 {
            self.force[k] += f[k];
            self.moment[k] += c[k] + m[k];
        }
    }
}

fn cross(a: Point, b: Point) -> Point {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Full-space residual r = K u − f of a solution (reactions at fixed DOFs and RBE2 dependents,
/// ≈ 0 elsewhere).
pub fn residual_forces(
    model: &Model,
    sys: &System,
    load: &LoadCase,
    sol: &Solution,
) -> Result<Vec<f64>, FemError> {
    let mut r = assembly::apply_full(model, sys.dofs(), sys.elements(), &sol.u);
    let f = sys.load_vector(model, load)?;
    for (ri, fi) in r.iter_mut().zip(&f) {
        *ri -= fi;
    }
    Ok(r)
}

/// Reaction at one supported node.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct SupportReaction {
    /// Node.
    pub node: usize,
    /// Reaction force (zero in free components), N.
    pub force: Point,
    /// Reaction moment (nodes with rotations), N·mm.
    pub moment: Point,
}

/// Reactions at every supported node, from the residual `r` ([`residual_forces`]).
pub fn support_reactions(model: &Model, sys: &System, r: &[f64]) -> Vec<SupportReaction> {
    let dofs = sys.dofs();
    let red = sys.reduction();
    let mut nodes: Vec<usize> = model.supports.iter().map(|s| s.node).collect();
    nodes.sort_unstable();
    nodes.dedup();
    nodes
        .into_iter()
        .map(|n| {
            let mut force = [0.0; 3];
            let mut moment = [0.0; 3];
            for c in 0..3 {
                let d = dofs.translation(n, c);
                if matches!(red.roles[d], Role::Fixed(_)) {
                    force[c] = r[d];
                }
                if let Some(d) = dofs.rotation(n, c) {
                    if matches!(red.roles[d], Role::Fixed(_)) {
                        moment[c] = r[d];
                    }
                }
            }
            SupportReaction {
                node: n,
                force,
                moment,
            }
        })
        .collect()
}

/// Resultant of all support reactions about `about`.
pub fn total_reaction(model: &Model, reactions: &[SupportReaction], about: Point) -> Wrench {
    let mut w = Wrench {
        about,
        ..Wrench::default()
    };
    for s in reactions {
        w.add(model.nodes[s.node], s.force, s.moment);
    }
    w
}

/// Resultant of the applied loads of a load case (nodal loads and gravity) about `about`,
/// computed from the consistent load vector so it is exactly what the solve saw.
pub fn applied_resultant(
    model: &Model,
    sys: &System,
    load: &LoadCase,
    about: Point,
) -> Result<Wrench, FemError> {
    let f = sys.load_vector(model, load)?;
    let dofs = sys.dofs();
    let mut w = Wrench {
        about,
        ..Wrench::default()
    };
    for n in 0..model.nodes.len() {
        let fv = [f[3 * n], f[3 * n + 1], f[3 * n + 2]];
        let m = match dofs.rotation(n, 0) {
            Some(b) => [f[b], f[b + 1], f[b + 2]],
            None => [0.0; 3],
        };
        if fv != [0.0; 3] || m != [0.0; 3] {
            w.add(model.nodes[n], fv, m);
        }
    }
    Ok(w)
}

/// What an RBE2 transmits to its dependent nodes (i.e. into the body they belong to).
#[derive(Clone, Debug, Serialize)]
pub struct Rbe2Force {
    /// RBE2 name.
    pub name: String,
    /// Resultant on the dependents, moment about the independent node.
    pub on_dependents: Wrench,
}

/// Forces each RBE2 applies to its dependents, from the residual `r`.
pub fn rbe2_forces(model: &Model, r: &[f64]) -> Vec<Rbe2Force> {
    model
        .rbe2s
        .iter()
        .map(|s| {
            let mut w = Wrench {
                about: model.nodes[s.independent],
                ..Wrench::default()
            };
            for &j in &s.dependents {
                w.add(
                    model.nodes[j],
                    [r[3 * j], r[3 * j + 1], r[3 * j + 2]],
                    [0.0; 3],
                );
            }
            Rbe2Force {
                name: s.name.clone(),
                on_dependents: w,
            }
        })
        .collect()
}

/// Axial force of one rod.
#[derive(Clone, Debug, Serialize)]
pub struct RodForce {
    /// Rod name.
    pub name: String,
    /// Axial force, N: positive = tension, negative = compression.
    pub force: f64,
    /// Current node distance, mm.
    pub length: f64,
    /// Elongation n·(u₂ − u₁), mm.
    pub elongation: f64,
    /// True for a tension-only rod in compression (the solve is linear: the caller decides
    /// whether to disable the rod and re-solve).
    pub violates_tension_only: bool,
}

/// Axial forces of all rods.
pub fn rod_forces(model: &Model, sol: &Solution) -> Vec<RodForce> {
    model
        .rods
        .iter()
        .map(|r| {
            let (x1, x2) = (model.nodes[r.nodes[0]], model.nodes[r.nodes[1]]);
            let (u1, u2) = (sol.displacement(r.nodes[0]), sol.displacement(r.nodes[1]));
            let (n, l) = rod::axis(x1, x2);
            let elong = (0..3).map(|k| (u2[k] - u1[k]) * n[k]).sum::<f64>();
            let force = if r.enabled {
                rod::axial_force(x1, x2, &r.section, u1, u2)
            } else {
                0.0
            };
            RodForce {
                name: r.name.clone(),
                force,
                length: l,
                elongation: elong,
                violates_tension_only: r.section.tension_only && force < 0.0,
            }
        })
        .collect()
}

/// Stresses of all solid blocks.
#[derive(Clone, Debug, Serialize)]
pub struct StressField {
    /// Per block, per element, per stiffness quadrature point: σ (Voigt, MPa).
    pub gauss: Vec<Vec<Vec<[f64; 6]>>>,
    /// Per block, per element, per stiffness quadrature point: ε (Voigt, engineering shear).
    pub gauss_strain: Vec<Vec<Vec<[f64; 6]>>>,
    /// Per block: σ averaged to the block's nodes over the block's own elements only. A node
    /// shared by two blocks (bone and cartilage, two bones meshed on one grid) has one value
    /// in each: stresses of different bodies or materials are never averaged together (the
    /// stress jumps across a material interface, and an average there is neither side's).
    pub block_nodal: Vec<BlockNodal>,
    /// Per node: the largest of the blocks' averaged von Mises at it (one value per node, for
    /// plots); zero at nodes outside every solid.
    pub nodal_von_mises: Vec<f64>,
    /// Per block maxima.
    pub block_max: Vec<BlockMax>,
}

/// σ at the nodes of one block, averaged over that block's elements (evaluated at the nodes,
/// then averaged).
#[derive(Clone, Debug, Serialize)]
pub struct BlockNodal {
    /// The block's nodes, ascending.
    pub nodes: Vec<usize>,
    /// σ (Voigt, MPa) at each of `nodes`.
    pub stress: Vec<[f64; 6]>,
    /// von Mises of `stress`, MPa.
    pub von_mises: Vec<f64>,
}

/// Maximum von Mises of a block.
#[derive(Clone, Debug, Serialize)]
pub struct BlockMax {
    /// Block name.
    pub name: String,
    /// Body id.
    pub body: usize,
    /// Largest von Mises over the block's Gauss points, MPa.
    pub max_gauss: f64,
    /// Largest of the block's own nodal averages ([`BlockNodal`]), MPa.
    pub max_nodal: f64,
    /// Node where `max_nodal` occurs.
    pub max_nodal_node: usize,
}

/// Strains and stresses at Gauss points, nodal averages per block and von Mises.
pub fn stresses(model: &Model, sol: &Solution) -> StressField {
    let nn = model.nodes.len();
    let mut gauss = Vec::with_capacity(model.solids.len());
    let mut gauss_strain = Vec::with_capacity(model.solids.len());
    let mut block_nodal = Vec::with_capacity(model.solids.len());
    let mut block_max = Vec::with_capacity(model.solids.len());
    let mut nodal_von_mises = vec![0.0_f64; nn];
    for b in &model.solids {
        let k = b.kind.nodes_per_element();
        let rule: Vec<QPoint<3>> = solid::stiffness_rule(b.kind);
        let node_xi = tet_node_coords(b.kind);
        // elements in parallel (each one's values depend on it alone), accumulated in order
        type ElementStress = (Vec<[f64; 6]>, Vec<[f64; 6]>, Vec<[f64; 6]>);
        let per: Vec<ElementStress> = (0..b.len())
            .into_par_iter()
            .map(|e| {
                let x = solid::element_coords(model, b, e);
                let conn = b.element(e);
                let mut u = [0.0; 30];
                for (a, &n) in conn.iter().enumerate() {
                    u[3 * a..3 * a + 3].copy_from_slice(&sol.displacement(n));
                }
                let eg: Vec<[f64; 6]> = rule
                    .iter()
                    .map(|q| solid::strain_at(b.kind, &x[..k], &u, q.xi))
                    .collect();
                let sg: Vec<[f64; 6]> = eg.iter().map(|e| b.material.stress(e)).collect();
                let sn: Vec<[f64; 6]> = node_xi
                    .iter()
                    .map(|&xi| {
                        b.material
                            .stress(&solid::strain_at(b.kind, &x[..k], &u, xi))
                    })
                    .collect();
                (eg, sg, sn)
            })
            .collect();
        let mut sum = vec![[0.0; 6]; nn];
        let mut count = vec![0u32; nn];
        let mut bg = Vec::with_capacity(b.len());
        let mut be = Vec::with_capacity(b.len());
        let mut max_gauss: f64 = 0.0;
        for (e, (eg, sg, sn)) in per.into_iter().enumerate() {
            for sv in &sg {
                max_gauss = max_gauss.max(von_mises(sv));
            }
            for (a, &n) in b.element(e).iter().enumerate() {
                for c in 0..6 {
                    sum[n][c] += sn[a][c];
                }
                count[n] += 1;
            }
            be.push(eg);
            bg.push(sg);
        }
        let nodal = average_at_nodes(&sum, &count);
        let mut max = BlockMax {
            name: b.name.clone(),
            body: b.body,
            max_gauss,
            max_nodal: 0.0,
            max_nodal_node: 0,
        };
        for (&n, &vm) in nodal.nodes.iter().zip(&nodal.von_mises) {
            nodal_von_mises[n] = nodal_von_mises[n].max(vm);
            if vm > max.max_nodal {
                max.max_nodal = vm;
                max.max_nodal_node = n;
            }
        }
        gauss.push(bg);
        gauss_strain.push(be);
        block_nodal.push(nodal);
        block_max.push(max);
    }
    StressField {
        gauss,
        gauss_strain,
        block_nodal,
        nodal_von_mises,
        block_max,
    }
}

/// One block's nodal averages from its per-node sums and element counts.
fn average_at_nodes(sum: &[[f64; 6]], count: &[u32]) -> BlockNodal {
    let nodes: Vec<usize> = (0..count.len()).filter(|&n| count[n] > 0).collect();
    let stress: Vec<[f64; 6]> = nodes
        .iter()
        .map(|&n| sum[n].map(|s| s / count[n] as f64))
        .collect();
    let von_mises = stress.iter().map(von_mises).collect();
    BlockNodal {
        nodes,
        stress,
        von_mises,
    }
}

/// Per node: `true` when it lies farther than `clearance` (mm) from every node of every RBE2
/// (independent and dependents) — outside the spider patches, where a rigid patch's stress
/// concentration has died down. A grid of cells of edge `clearance` finds the near ones. A
/// `clearance` that is not positive leaves out the RBE2 nodes themselves only.
pub fn nodes_away_from_rbe2(model: &Model, clearance: f64) -> Vec<bool> {
    use std::collections::HashMap;
    if clearance.is_nan() || clearance <= 0.0 {
        let mut away = vec![true; model.nodes.len()];
        for r in &model.rbe2s {
            for &n in std::iter::once(&r.independent).chain(&r.dependents) {
                away[n] = false;
            }
        }
        return away;
    }
    let cell = |p: &Point| p.map(|x| (x / clearance).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<Point>> = HashMap::new();
    for r in &model.rbe2s {
        for &n in std::iter::once(&r.independent).chain(&r.dependents) {
            let p = model.nodes[n];
            grid.entry(cell(&p)).or_default().push(p);
        }
    }
    let near = |p: &Point| {
        let c = cell(p);
        (-1..=1).any(|i| {
            (-1..=1).any(|j| {
                (-1..=1).any(|k| {
                    grid.get(&[c[0] + i, c[1] + j, c[2] + k])
                        .is_some_and(|ps| ps.iter().any(|q| dist(*p, *q) <= clearance))
                })
            })
        })
    };
    model.nodes.par_iter().map(|p| !near(p)).collect()
}

/// Per block, its maxima over the elements whose nodes are all `away` (e.g.
/// [`nodes_away_from_rbe2`]): Gauss points of those elements, and the block's nodal averages
/// at their nodes. `None` for a block with no such element.
pub fn block_max_where(model: &Model, field: &StressField, away: &[bool]) -> Vec<Option<BlockMax>> {
    model
        .solids
        .iter()
        .enumerate()
        .map(|(bi, b)| {
            let nodal = &field.block_nodal[bi];
            let mut found = false;
            let mut max = BlockMax {
                name: b.name.clone(),
                body: b.body,
                max_gauss: 0.0,
                max_nodal: 0.0,
                max_nodal_node: 0,
            };
            for (e, conn) in b.elements().enumerate() {
                if !conn.iter().all(|&n| away[n]) {
                    continue;
                }
                found = true;
                for s in &field.gauss[bi][e] {
                    max.max_gauss = max.max_gauss.max(von_mises(s));
                }
                for &n in conn {
                    let at = nodal.nodes.binary_search(&n).expect("a node of the block");
                    if nodal.von_mises[at] > max.max_nodal {
                        max.max_nodal = nodal.von_mises[at];
                        max.max_nodal_node = n;
                    }
                }
            }
            found.then_some(max)
        })
        .collect()
}
