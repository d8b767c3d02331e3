//! The model description: nodes, solid element blocks, rods, springs, RBE2 rigid spiders,
//! supports and load cases, plus topology queries (boundary faces, surface nodes, nodes near a
//! point) that a model builder needs to place insertions and ties.
//!
//! Depends on: [`crate::fem::reference`] (element kinds, tet faces), [`crate::fem::material`] and
//! [`crate::fem::error`]. It knows nothing of element matrices, DOF numbering, assembly or
//! solving; it is plain data that the rest of `fem` reads. The Tet10 node ordering that
//! connectivities follow is drawn in [`crate::fem::reference`].

use crate::fem::error::FemError;
use crate::fem::material::Material;
use crate::fem::reference::{SolidKind, TET10_FACES};
use serde::{Deserialize, Serialize};

/// A point or vector in model space, mm.
pub type Point = [f64; 3];

/// A block of solid elements of one kind and one material, belonging to one body.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SolidBlock {
    /// Human-readable name ("humerus", "ulna_cartilage", …); errors quote it.
    pub name: String,
    /// Body id: blocks that are one physical body share it (reports group by it).
    pub body: usize,
    /// Element kind.
    pub kind: SolidKind,
    /// Material of every element in the block.
    pub material: Material,
    /// Connectivity, `kind.nodes_per_element()` node indices per element, flat.
    pub connectivity: Vec<usize>,
}

impl SolidBlock {
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.connectivity.len() / self.kind.nodes_per_element()
    }
    /// True when the block has no element.
    pub fn is_empty(&self) -> bool {
        self.connectivity.is_empty()
    }
    /// Node indices of element `e`.
    pub fn element(&self, e: usize) -> &[usize] {
        let n = self.kind.nodes_per_element();
        &self.connectivity[e * n..(e + 1) * n]
    }
    /// Iterator over the elements' node lists.
    pub fn elements(&self) -> impl Iterator<Item = &[usize]> {
        self.connectivity
            .chunks_exact(self.kind.nodes_per_element())
    }
}

/// Cross-section and material of a ROD: axial stiffness only, no torsion (K_T = 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RodSection {
    /// Young's modulus, MPa.
    pub youngs_modulus: f64,
    /// Cross-section area, mm².
    pub area: f64,
    /// Length used in the stiffness EA/L, mm; `None` = the current distance of its nodes.
    /// (A muscle uses its whole path length: docs/CONVENTIONS.md.)
    pub stiffness_length: Option<f64>,
    /// Tension-only: a linear solve cannot enforce it, so recovery flags a rod that comes out in
    /// compression ([`crate::fem::recover::RodForce::violates_tension_only`]).
    pub tension_only: bool,
}

/// A 2-node axial bar (ROD).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Rod {
    /// Name ("long_biceps", …).
    pub name: String,
    /// End nodes.
    pub nodes: [usize; 2],
    /// Section and material.
    pub section: RodSection,
    /// A disabled rod contributes zero stiffness but keeps its place in the sparsity pattern,
    /// so switching a compressed muscle off re-solves with the cached symbolic factorization.
    pub enabled: bool,
}

/// A linear spring with stiffness per global axis between two nodes, or from a node to ground.
/// Not rotation invariant unless `kx = ky = kz` or the nodes coincide; meant for tests and soft
/// supports.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Spring {
    /// Name.
    pub name: String,
    /// First node.
    pub node: usize,
    /// Second node; `None` = ground.
    pub other: Option<usize>,
    /// Stiffness along x, y, z, N/mm.
    pub stiffness: [f64; 3],
}

/// Which DOFs an RBE2 ties.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Rbe2Dofs {
    /// `123`: dependent translations follow the independent node rigidly,
    /// `u_j = u_i + θ × (x_j − x_i)`, where θ is the spider's own rotation — an internal unknown
    /// with no load, support or stiffness of its own. The spider therefore transmits the force at
    /// the independent node and no moment (the paper's "rotations released"). Directions of θ
    /// that the dependents cannot sense (one dependent, or all on a line through `x_i`) are
    /// dropped, so a single-dependent `123` RBE2 at zero offset is a plain tie `u_j = u_i` and at
    /// an offset a rigid pinned link.
    Translations,
    /// `123456`: the independent node carries 3 rotational DOFs θ_i that loads, supports and
    /// other RBE2s see; `u_j = u_i + θ_i × (x_j − x_i)` and, for dependents that have
    /// rotations, `θ_j = θ_i`. It transmits force and moment.
    All,
}

/// An RBE2 rigid element: one independent node, many dependent nodes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Rbe2 {
    /// Name ("biceps_insertion", …).
    pub name: String,
    /// Independent node.
    pub independent: usize,
    /// Dependent nodes (a node may be dependent in at most one RBE2).
    pub dependents: Vec<usize>,
    /// Component set.
    pub dofs: Rbe2Dofs,
}

/// A DOF component at a node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Dof {
    /// Translation x.
    Ux,
    /// Translation y.
    Uy,
    /// Translation z.
    Uz,
    /// Rotation about x.
    Rx,
    /// Rotation about y.
    Ry,
    /// Rotation about z.
    Rz,
}

impl Dof {
    /// All six in order.
    pub const ALL: [Dof; 6] = [Dof::Ux, Dof::Uy, Dof::Uz, Dof::Rx, Dof::Ry, Dof::Rz];
    /// 0‥5.
    pub fn index(self) -> usize {
        self as usize
    }
    /// "ux" … "rz".
    pub fn label(self) -> &'static str {
        ["ux", "uy", "uz", "rx", "ry", "rz"][self as usize]
    }
}

/// A set of DOF components, Nastran style (`"123"`, `"123456"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct DofSet(pub u8);

impl DofSet {
    /// Translations 1, 2, 3.
    pub const TRANSLATIONS: DofSet = DofSet(0b000111);
    /// All six.
    pub const ALL: DofSet = DofSet(0b111111);
    /// Parse "123", "13", "123456"…; `None` on any other character.
    pub fn from_nastran(s: &str) -> Option<DofSet> {
        let mut bits = 0u8;
        for c in s.chars() {
            let d = c.to_digit(10)?;
            if !(1..=6).contains(&d) {
                return None;
            }
            bits |= 1 << (d - 1);
        }
        Some(DofSet(bits))
    }
    /// Set containing one component.
    pub fn single(d: Dof) -> DofSet {
        DofSet(1 << d.index())
    }
    /// Whether `d` is in the set.
    pub fn contains(self, d: Dof) -> bool {
        self.0 & (1 << d.index()) != 0
    }
    /// Whether any rotation is in the set.
    pub fn has_rotations(self) -> bool {
        self.0 & 0b111000 != 0
    }
}

/// Fixed DOFs at a node (value zero unless a load case prescribes one).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Support {
    /// Node.
    pub node: usize,
    /// Fixed components.
    pub dofs: DofSet,
}

/// A force (and, at a node with rotations, a moment) applied at a node.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct NodalLoad {
    /// Node.
    pub node: usize,
    /// Force, N.
    pub force: Point,
    /// Moment, N·mm (only at nodes with rotational DOFs).
    pub moment: Point,
}

/// One right-hand side: nodal loads, gravity and prescribed support values. Load cases are
/// separate from the model so that the same factorization solves many of them, and superpose.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct LoadCase {
    /// Name ("gravity", "unit_wrist_load", …).
    pub name: String,
    /// Nodal forces and moments.
    pub nodal: Vec<NodalLoad>,
    /// Acceleration of gravity as a vector, mm/s² (e.g. `[0, −9810, 0]`); each solid block is
    /// loaded with its density times this (a consistent body-force vector).
    pub gravity: Option<Point>,
    /// Non-zero values of supported DOFs: (node, component, value). Unlisted supported DOFs are 0.
    pub prescribed: Vec<(usize, Dof, f64)>,
}

impl LoadCase {
    /// An empty load case with a name.
    pub fn named(name: &str) -> LoadCase {
        LoadCase {
            name: name.to_string(),
            ..LoadCase::default()
        }
    }
    /// Add a nodal force (builder style).
    pub fn with_force(mut self, node: usize, force: Point) -> LoadCase {
        self.nodal.push(NodalLoad {
            node,
            force,
            moment: [0.0; 3],
        });
        self
    }
    /// Add a nodal moment (builder style).
    pub fn with_moment(mut self, node: usize, moment: Point) -> LoadCase {
        self.nodal.push(NodalLoad {
            node,
            force: [0.0; 3],
            moment,
        });
        self
    }
    /// Set gravity (builder style).
    pub fn with_gravity(mut self, g: Point) -> LoadCase {
        self.gravity = Some(g);
        self
    }
}

/// A whole FE model: geometry, elements, constraints. Loads come separately ([`LoadCase`]).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Model {
    /// Node coordinates, mm.
    pub nodes: Vec<Point>,
    /// Solid element blocks.
    pub solids: Vec<SolidBlock>,
    /// ROD elements.
    pub rods: Vec<Rod>,
    /// Springs.
    pub springs: Vec<Spring>,
    /// RBE2 rigid elements.
    pub rbe2s: Vec<Rbe2>,
    /// Supports (fixed DOFs).
    pub supports: Vec<Support>,
}

/// A boundary face of a solid block: its nodes (3 or 6, corners first, outward normal).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Face {
    /// Element index within the block.
    pub element: usize,
    /// Local face number 0‥3 ([`TET10_FACES`]).
    pub local: usize,
    /// Global node indices.
    pub nodes: Vec<usize>,
}

impl Model {
    /// A model with these nodes and nothing else.
    pub fn new(nodes: Vec<Point>) -> Model {
        Model {
            nodes,
            ..Model::default()
        }
    }

    /// Add a solid block; returns its index.
    pub fn add_solid(&mut self, block: SolidBlock) -> usize {
        self.solids.push(block);
        self.solids.len() - 1
    }

    /// Add a rod (enabled); returns its index.
    pub fn add_rod(&mut self, name: &str, nodes: [usize; 2], section: RodSection) -> usize {
        self.rods.push(Rod {
            name: name.to_string(),
            nodes,
            section,
            enabled: true,
        });
        self.rods.len() - 1
    }

    /// Add an RBE2; returns its index.
    pub fn add_rbe2(
        &mut self,
        name: &str,
        independent: usize,
        dependents: Vec<usize>,
        dofs: Rbe2Dofs,
    ) -> usize {
        self.rbe2s.push(Rbe2 {
            name: name.to_string(),
            independent,
            dependents,
            dofs,
        });
        self.rbe2s.len() - 1
    }

    /// Fix components `dofs` of `node`.
    pub fn fix(&mut self, node: usize, dofs: DofSet) {
        self.supports.push(Support { node, dofs });
    }

    /// Add a node; returns its index.
    pub fn add_node(&mut self, p: Point) -> usize {
        self.nodes.push(p);
        self.nodes.len() - 1
    }

    /// Check indices, materials and sections; every later stage may assume a valid model.
    pub fn validate(&self) -> Result<(), FemError> {
        let n = self.nodes.len();
        let bad = |what: &str, i: usize| {
            FemError::InvalidModel(format!("{what} refers to node {i}, but the model has {n}"))
        };
        if let Some(i) = self
            .nodes
            .iter()
            .position(|p| p.iter().any(|c| !c.is_finite()))
        {
            return Err(FemError::InvalidModel(format!(
                "node {i} has a non-finite coordinate"
            )));
        }
        for b in &self.solids {
            b.material
                .validate()
                .map_err(|e| FemError::InvalidModel(format!("block {}: {e}", b.name)))?;
            if b.connectivity.len() % b.kind.nodes_per_element() != 0 {
                return Err(FemError::InvalidModel(format!(
                    "block {}: connectivity length {} is not a multiple of {}",
                    b.name,
                    b.connectivity.len(),
                    b.kind.nodes_per_element()
                )));
            }
            if let Some(&i) = b.connectivity.iter().find(|&&i| i >= n) {
                return Err(bad(&format!("block {}", b.name), i));
            }
        }
        for r in &self.rods {
            for &i in &r.nodes {
                if i >= n {
                    return Err(bad(&format!("rod {}", r.name), i));
                }
            }
            let s = r.section;
            let len_ok = s.stiffness_length.is_none_or(|l| l > 0.0 && l.is_finite());
            if !(s.youngs_modulus > 0.0 && s.area > 0.0 && len_ok) {
                return Err(FemError::InvalidModel(format!(
                    "rod {}: E, A and stiffness length must be positive",
                    r.name
                )));
            }
            if dist(self.nodes[r.nodes[0]], self.nodes[r.nodes[1]]) == 0.0 {
                // its axis — the direction of its force — would be undefined
                return Err(FemError::InvalidModel(format!(
                    "rod {}: its end nodes {} and {} coincide",
                    r.name, r.nodes[0], r.nodes[1]
                )));
            }
        }
        for s in &self.springs {
            if s.node >= n || s.other.is_some_and(|o| o >= n) {
                return Err(bad(&format!("spring {}", s.name), s.node));
            }
            if s.stiffness.iter().any(|k| !(k.is_finite() && *k >= 0.0)) {
                return Err(FemError::InvalidModel(format!(
                    "spring {}: stiffness must be finite and ≥ 0",
                    s.name
                )));
            }
        }
        for r in &self.rbe2s {
            if r.independent >= n {
                return Err(bad(&format!("rbe2 {}", r.name), r.independent));
            }
            if r.dependents.is_empty() {
                return Err(FemError::InvalidModel(format!(
                    "rbe2 {}: no dependent nodes",
                    r.name
                )));
            }
            for &j in &r.dependents {
                if j >= n {
                    return Err(bad(&format!("rbe2 {}", r.name), j));
                }
                if j == r.independent {
                    return Err(FemError::InvalidModel(format!(
                        "rbe2 {}: node {j} is both independent and dependent",
                        r.name
                    )));
                }
            }
        }
        for s in &self.supports {
            if s.node >= n {
                return Err(bad("support", s.node));
            }
        }
        Ok(())
    }

    /// Boundary faces of solid block `block`: faces that belong to exactly one of its elements
    /// (faces shared with another block are still boundary faces of this one).
    pub fn boundary_faces(&self, block: usize) -> Vec<Face> {
        let b = &self.solids[block];
        let nf = b.kind.nodes_per_face();
        let mut keyed: Vec<([usize; 3], usize, usize)> = Vec::with_capacity(4 * b.len());
        for (e, conn) in b.elements().enumerate() {
            for (lf, f) in TET10_FACES.iter().enumerate() {
                let mut key = [conn[f[0]], conn[f[1]], conn[f[2]]];
                key.sort_unstable();
                keyed.push((key, e, lf));
            }
        }
        keyed.sort_unstable();
        let mut out = Vec::new();
        let mut i = 0;
        while i < keyed.len() {
            let mut j = i + 1;
            while j < keyed.len() && keyed[j].0 == keyed[i].0 {
                j += 1;
            }
            if j - i == 1 {
                let (_, e, lf) = keyed[i];
                let conn = b.element(e);
                let nodes = TET10_FACES[lf][..nf].iter().map(|&l| conn[l]).collect();
                out.push(Face {
                    element: e,
                    local: lf,
                    nodes,
                });
            }
            i = j;
        }
        out
    }

    /// Sorted, unique nodes on the boundary surface of solid block `block`.
    pub fn surface_nodes(&self, block: usize) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .boundary_faces(block)
            .into_iter()
            .flat_map(|f| f.nodes)
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Sorted, unique nodes of solid block `block`.
    pub fn block_nodes(&self, block: usize) -> Vec<usize> {
        let mut v = self.solids[block].connectivity.clone();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Those of `candidates` within distance `radius` of `center` (inclusive).
    pub fn nodes_within(&self, candidates: &[usize], center: Point, radius: f64) -> Vec<usize> {
        candidates
            .iter()
            .copied()
            .filter(|&i| dist(self.nodes[i], center) <= radius)
            .collect()
    }

    /// Surface nodes of `block` within `radius` of `center` — an insertion area.
    pub fn surface_nodes_within(&self, block: usize, center: Point, radius: f64) -> Vec<usize> {
        self.nodes_within(&self.surface_nodes(block), center, radius)
    }

    /// The node of `candidates` closest to `p` (`None` if empty).
    pub fn nearest_node(&self, candidates: &[usize], p: Point) -> Option<usize> {
        candidates
            .iter()
            .copied()
            .min_by(|&a, &b| dist(self.nodes[a], p).total_cmp(&dist(self.nodes[b], p)))
    }

    /// Names of every block, rod, spring and RBE2 that references `node`.
    pub fn owners_of(&self, node: usize) -> Vec<String> {
        let mut out = Vec::new();
        for b in &self.solids {
            if b.connectivity.contains(&node) {
                out.push(b.name.clone());
            }
        }
        for r in &self.rods {
            if r.nodes.contains(&node) {
                out.push(format!("rod {}", r.name));
            }
        }
        for s in &self.springs {
            if s.node == node || s.other == Some(node) {
                out.push(format!("spring {}", s.name));
            }
        }
        for r in &self.rbe2s {
            if r.independent == node || r.dependents.contains(&node) {
                out.push(format!("rbe2 {}", r.name));
            }
        }
        out
    }

    /// Names of every block, rod, spring and RBE2 that references a node with `mask[node]`
    /// (one pass over the model).
    pub fn owners_of_nodes(&self, mask: &[bool]) -> Vec<String> {
        let mut out = Vec::new();
        for b in &self.solids {
            if b.connectivity.iter().any(|&i| mask[i]) {
                out.push(b.name.clone());
            }
        }
        for r in &self.rods {
            if r.nodes.iter().any(|&i| mask[i]) {
                out.push(format!("rod {}", r.name));
            }
        }
        for s in &self.springs {
            if mask[s.node] || s.other.is_some_and(|o| mask[o]) {
                out.push(format!("spring {}", s.name));
            }
        }
        for r in &self.rbe2s {
            if mask[r.independent] || r.dependents.iter().any(|&j| mask[j]) {
                out.push(format!("rbe2 {}", r.name));
            }
        }
        out
    }
}

/// Euclidean distance.
pub fn dist(a: Point, b: Point) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}
