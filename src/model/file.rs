//! The model file: the serde structs of `fixtures/models/*.json`, their validation and hash.
//!
//! Everything the elbow model is built from lives in one JSON document: the frames (elbow
//! centre and axis, scapula origin), the procedural bone shapes and their cartilage layers, the
//! materials (paper Table 1), the segment masses, the seven muscle paths (Holzbaur et al. 2005,
//! as docs/CONVENTIONS.md lists them), the wrap cylinder, the rod properties, the joint model, the support,
//! gravity, the mesh size and the sweep angles. `docs/MODEL.md` ("Model file") documents the
//! same fields for people who edit the file; the doc comments here are the reference.
//!
//! Units follow docs/CONVENTIONS.md: mm, N, MPa, kg for masses, kg/m³ for the densities a person reads
//! in Table 1 (the FE converts to t/mm³), degrees for angles in the file.
//!
//! Parsing is strict (`deny_unknown_fields`): a misspelt field is an error, not a silent default.
//! [`ModelFile::parse`] = parse + [`ModelFile::validate`]; a [`ModelFile`] obtained that way is
//! known to be usable by the rest of `model`.
//!
//! Depends on: the shape specs it is made of ([`super::shape_spec`]), the number checks
//! ([`super::validate`]), the compiled bone shapes ([`super::bones`], to check that attachments
//! lie on their bodies), the model's errors (`super::error`), and the crate's muscle ids
//! (`crate::muscles`).
//! Everything that interprets the file (posing, muscle paths, meshing, the FE) sits above it.

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::bones::BodyShape;
use super::error::ModelError;
use super::shape_spec::Primitive;
pub use super::shape_spec::ShapeSpec;
pub use super::validate::UNIT_TOLERANCE;
use super::validate::{finite, finite3, poisson, positive, unit3};
use crate::muscles::Muscle;

/// The format version this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;
/// Smallest mesh size the mesher accepts (mm). Below it the structured grid of the whole arm
/// would exceed tens of millions of cells.
pub const H_MIN_MM: f64 = 1.0;
/// Largest mesh size the mesher accepts (mm). Above it the shafts (≈ 13–20 mm thick) vanish.
pub const H_MAX_MM: f64 = 20.0;

/// The default model shipped with the crate (`fixtures/models/default.json`).
pub const DEFAULT_MODEL_JSON: &str = include_str!("../../fixtures/models/default.json");

/// A whole model file. Field order here is the canonical order used by [`ModelFile::model_hash`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Format version of the file; must equal [`FORMAT_VERSION`].
    pub format_version: u32,
    /// Short name of the model (free text, e.g. "default").
    pub name: String,
    /// Where the figures come from and what was approximated (free text).
    pub description: String,
    /// Frames: elbow centre and axis, scapula-frame origin.
    pub frames: Frames,
    /// Wrist point (load application, the radial styloid) in the forearm frame F, mm.
    pub wrist_f: [f64; 3],
    /// Forearm centre of mass as a fraction of the elbow–wrist distance (Dempster: 0.43).
    pub forearm_com_fraction: f64,
    /// Bone and cartilage materials (paper Table 1).
    pub materials: Materials,
    /// Segment masses (forearm = ulna + radius + their cartilage; upper arm = humerus + cartilage).
    pub segments: Segments,
    /// The procedural bodies: humerus, ulna and radius, each with its cartilage layer.
    pub bodies: Vec<BodySpec>,
    /// The muscle paths (point lists as OpenSim gives them) and maximum isometric forces.
    pub muscles: Vec<MuscleSpec>,
    /// The humerus-fixed wrap cylinder of the triceps and the brachialis.
    pub wrap_cylinder: WrapCylinderSpec,
    /// Properties of the ROD elements that stand for the muscles.
    pub rod: RodSpec,
    /// Joint model between the humerus and the forearm bones.
    pub joint: JointSpec,
    /// Boundary condition: which part of the humerus the scapula holds fixed.
    pub support: SupportSpec,
    /// Gravity vector in the humerus (world) frame, mm/s²; by default (0, −9810, 0) (docs/CONVENTIONS.md, Units).
    pub gravity_mm_s2: [f64; 3],
    /// Mesh settings.
    pub mesh: MeshSpec,
    /// Default sweep.
    pub sweep: SweepSpec,
    /// Largest allowed distance (mm) between a declared attachment (origin on a body,
    /// insertion) and the surface of its body; catches points put on the wrong body.
    pub attachment_tolerance_mm: f64,
}

/// Frames of the model (docs/CONVENTIONS.md, "Posture and frames").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frames {
    /// Elbow centre in the humerus frame H (mm). The forearm frame F has its origin here.
    pub elbow_centre_h: [f64; 3],
    /// Elbow (flexion) axis, a unit vector, the same in H and F; flexion is a right-hand
    /// rotation of the forearm about it.
    pub elbow_axis: [f64; 3],
    /// Origin of the scapula/thorax frame S in H (mm); S's axes are parallel to H's.
    pub scapula_origin_h: [f64; 3],
}

/// An isotropic linear elastic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus, MPa.
    pub young_mpa: f64,
    /// Poisson's ratio, in (−1, 0.5).
    pub poisson: f64,
    /// Tissue density, kg/m³ (before the segment mass scaling of [`super::mass`]).
    pub density_kg_m3: f64,
}

/// The two tissues of the model (paper Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Materials {
    /// Bone: E 17200 MPa, ν 0.41, ρ 1790 kg/m³.
    pub bone: Material,
    /// Cartilage: E 8 MPa, ν 0.49, ρ 1150 kg/m³.
    pub cartilage: Material,
}

/// Target mass of one segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Mass the segment's meshed bodies must weigh after density scaling, kg.
    pub mass_kg: f64,
}

/// The two rigid segments: the upper arm (humerus frame) and the forearm (forearm frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segments {
    /// Upper arm: 4.3 kg in the paper.
    pub upper_arm: SegmentSpec,
    /// Forearm: 2.5 kg in the paper (ulna + radius).
    pub forearm: SegmentSpec,
}

/// Which segment a body belongs to; it fixes the body's frame (H or F).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentId {
    /// Humerus and its cartilage; frame H; fixed.
    UpperArm,
    /// Ulna, radius and their cartilage; frame F; posed rigidly about the elbow axis.
    Forearm,
}

impl SegmentId {
    /// Name as written in the file.
    pub fn as_str(self) -> &'static str {
        match self {
            SegmentId::UpperArm => "upper_arm",
            SegmentId::Forearm => "forearm",
        }
    }
}

/// One procedural body: a bone shape and an optional cartilage layer on its joint surfaces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Body id: `humerus`, `ulna` or `radius`.
    pub id: String,
    /// Segment the body belongs to (its frame: upper_arm → H, forearm → F).
    pub segment: SegmentId,
    /// Smooth-union blend radius between the `add` primitives, mm (0 = sharp union).
    pub blend_mm: f64,
    /// The outer surface (bone + cartilage) as a union of primitives minus others.
    pub shape: ShapeSpec,
    /// Cartilage layer on the joint surfaces, if any.
    pub cartilage: Option<CartilageSpec>,
}

/// The cartilage layer of a body: the outermost part of the body inside the `regions`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartilageSpec {
    /// Nominal thickness, mm. The meshed layer is at least one element thick (see the mesher).
    pub thickness_mm: f64,
    /// Where the articular surface is: the layer lies inside the union of these primitives.
    pub regions: Vec<Primitive>,
}

/// Frame a muscle point is given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Frame {
    /// Scapula/thorax frame, fixed; origin at `frames.scapula_origin_h`, axes parallel to H.
    S,
    /// Humerus frame = world (the humerus hangs vertical and is fixed).
    H,
    /// Forearm frame: origin at the elbow centre, axes equal to H's at flexion 0.
    F,
}

impl Frame {
    /// One-letter name as written in the file.
    pub fn as_str(self) -> &'static str {
        match self {
            Frame::S => "S",
            Frame::H => "H",
            Frame::F => "F",
        }
    }
}

/// A point of a muscle path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathPoint {
    /// The frame the coordinates are in.
    pub frame: Frame,
    /// Coordinates, mm.
    pub at: [f64; 3],
}

/// One muscle: its path, what it attaches to and its maximum isometric force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// Muscle id (snake_case, one of the seven of docs/CONVENTIONS.md).
    pub id: String,
    /// Maximum isometric force, N (Holzbaur 2005).
    pub fmax_n: f64,
    /// Body of the origin: `scapula` (no mesh; first point in S) or a body of the upper arm
    /// (first point in H, checked to lie on that body's surface).
    pub origin_body: String,
    /// Body of the insertion: a forearm body; the last point (frame F) must lie on its surface.
    pub insertion_body: String,
    /// Whether the segment crossing the elbow wraps over the wrap cylinder.
    pub wraps: bool,
    /// Path points from origin to insertion: S points, then H points, then exactly one F
    /// point (the insertion). Via points need not lie on a bone.
    pub points: Vec<PathPoint>,
}

/// The wrap cylinder (OpenSim arm26 "TRI"), fixed on the humerus.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WrapCylinderSpec {
    /// Centre in H, mm.
    pub centre_h: [f64; 3],
    /// Unit axis in H.
    pub axis: [f64; 3],
    /// Radius, mm.
    pub radius_mm: f64,
    /// Length along the axis, mm (the wrap engages only within it).
    pub length_mm: f64,
}

/// ROD element properties (the paper §2.1.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RodSpec {
    /// Cross-section area, mm² (100).
    pub area_mm2: f64,
    /// Young's modulus, MPa (2000).
    pub young_mpa: f64,
    /// Poisson's ratio (0.43; unused by an axial rod, kept for the record).
    pub poisson: f64,
    /// Radius of the insertion area whose bone-surface nodes an RBE2 spider takes, mm; the
    /// node-set query uses max(this, 2h) so that coarse meshes still get a spider.
    pub insertion_radius_mm: f64,
}

/// Which joint model the FE uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointModel {
    /// The paper's: the two cartilage layers tied by translation-only RBE2s.
    CartilageTies,
    /// An ideal hinge: two ties on the elbow axis at its medial and lateral ends.
    Hinge,
}

/// Joint settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// The joint model.
    pub model: JointModel,
    /// Largest distance between a forearm cartilage surface node and the humeral cartilage
    /// surface node it is tied to, mm (the joint gap of the shapes is 1 mm; staircase surfaces
    /// add up to about one element).
    pub tie_max_distance_mm: f64,
    /// Signed offset along the elbow axis from the elbow centre of the medial hinge point, mm
    /// (negative: the axis points laterally).
    pub hinge_medial_offset_mm: f64,
    /// Offset along the elbow axis of the lateral hinge point, mm.
    pub hinge_lateral_offset_mm: f64,
    /// Radius around each hinge point within which articular surface nodes of each side are
    /// gathered for the hinge ties, mm.
    pub hinge_radius_mm: f64,
}

/// Support: nodes of a body above a horizontal plane are fixed (the scapula holds the
/// proximal humerus; the S-frame muscle ends are fixed points too).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportSpec {
    /// The fixed body (an upper-arm body).
    pub body: String,
    /// Nodes with y (H frame) at or above this are fixed, mm.
    pub fixed_above_y_mm: f64,
}

/// Mesh settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Element size h (grid spacing of the mesher), mm, in [`H_MIN_MM`, `H_MAX_MM`].
    pub h_mm: f64,
}

/// The default sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Aperture angles, degrees (180 = extended), strictly increasing, in (0, 180].
    pub angles_deg: Vec<f64>,
}

/// Id of the scapula, which has a frame but no mesh.
pub const SCAPULA: &str = "scapula";

impl ModelFile {
    /// Parses and validates a model file.
    pub fn parse(text: &str) -> Result<Self, ModelError> {
        let model: ModelFile = serde_json::from_str(text)?;
        model.validate()?;
        Ok(model)
    }

    /// Reads, parses and validates a model file from disk.
    pub fn load(path: &std::path::Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text)
    }

    /// The default model (`fixtures/models/default.json`, compiled in).
    pub fn default_model() -> Self {
        Self::parse(DEFAULT_MODEL_JSON).expect("the shipped default model is valid")
    }

    /// Pretty JSON of the model (what `fixtures/models/default.json` holds).
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("a model always serializes")
    }

    /// Upper-arm length (shoulder = humerus-frame origin → elbow centre), mm.
    pub fn upper_arm_length_mm(&self) -> f64 {
        let c = self.frames.elbow_centre_h;
        (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
    }

    /// Forearm length (elbow centre → wrist point), mm.
    pub fn forearm_length_mm(&self) -> f64 {
        let w = self.wrist_f;
        (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
    }

    /// The model with its segments scaled by geometric similarity about the elbow centre: every
    /// upper-arm (H and S frame) position, bone radius and wrap-cylinder size by `upper`, every
    /// forearm (F frame) one by `forearm`. The elbow centre, axis and the cartilage thickness
    /// stay; masses are not touched (give them separately). A scale of 1 changes nothing.
    pub fn with_scaled_segments(&self, upper: f64, forearm: f64) -> ModelFile {
        if upper == 1.0 && forearm == 1.0 {
            // Exactly the same model (and hash), not a round-off copy of it.
            return self.clone();
        }
        let mut m = self.clone();
        let c = m.frames.elbow_centre_h;
        let about = |p: [f64; 3], s: f64| {
            if s == 1.0 {
                return p;
            }
            [
                c[0] + s * (p[0] - c[0]),
                c[1] + s * (p[1] - c[1]),
                c[2] + s * (p[2] - c[2]),
            ]
        };
        m.frames.scapula_origin_h = about(m.frames.scapula_origin_h, upper);
        for body in &mut m.bodies {
            let (centre, s) = match body.segment {
                SegmentId::UpperArm => (c, upper),
                SegmentId::Forearm => ([0.0; 3], forearm),
            };
            for prim in body
                .shape
                .add
                .iter_mut()
                .chain(body.shape.subtract.iter_mut())
            {
                *prim = prim.scaled_about(centre, s);
            }
            if let Some(cart) = &mut body.cartilage {
                for prim in &mut cart.regions {
                    *prim = prim.scaled_about(centre, s);
                }
            }
            body.blend_mm *= s;
        }
        for muscle in &mut m.muscles {
            for point in &mut muscle.points {
                point.at = match point.frame {
                    Frame::H => about(point.at, upper),
                    Frame::S => point.at.map(|v| upper * v),
                    Frame::F => point.at.map(|v| forearm * v),
                };
            }
        }
        m.wrist_f = m.wrist_f.map(|v| forearm * v);
        m.wrap_cylinder.centre_h = about(m.wrap_cylinder.centre_h, upper);
        m.wrap_cylinder.radius_mm *= upper;
        m.wrap_cylinder.length_mm *= upper;
        if upper != 1.0 {
            m.support.fixed_above_y_mm = c[1] + upper * (m.support.fixed_above_y_mm - c[1]);
        }
        m.joint.hinge_medial_offset_mm *= upper;
        m.joint.hinge_lateral_offset_mm *= upper;
        m.joint.hinge_radius_mm *= upper;
        // An attachment's distance from its body's surface grows with the body: the tolerance
        // that catches points on the wrong body grows with the larger segment (it need not
        // shrink, since the distances do).
        m.attachment_tolerance_mm *= upper.max(forearm).max(1.0);
        m
    }

    /// Canonical serialization: compact JSON in struct field order. Parsing a file and
    /// re-serializing gives the same bytes whatever the file's whitespace or key order.
    pub fn canonical_json(&self) -> String {
        serde_json::to_string(self).expect("a model always serializes")
    }

    /// SHA-256 (hex) of [`Self::canonical_json`]: the key of caches derived from this model.
    pub fn model_hash(&self) -> String {
        let digest = Sha256::digest(self.canonical_json().as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The body spec with this id.
    pub fn body(&self, id: &str) -> Option<&BodySpec> {
        self.bodies.iter().find(|b| b.id == id)
    }

    /// The muscle spec with this id.
    pub fn muscle(&self, id: Muscle) -> Option<&MuscleSpec> {
        self.muscles.iter().find(|m| m.id == id.id())
    }

    /// Checks everything the rest of `model` relies on; the first problem found is returned.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.format_version != FORMAT_VERSION {
            return Err(ModelError::UnsupportedVersion {
                found: self.format_version,
                supported: FORMAT_VERSION,
            });
        }
        finite3("frames.elbow_centre_h", self.frames.elbow_centre_h)?;
        finite3("frames.scapula_origin_h", self.frames.scapula_origin_h)?;
        unit3("frames.elbow_axis", self.frames.elbow_axis)?;
        finite3("wrist_f", self.wrist_f)?;
        if !(self.forearm_com_fraction > 0.0 && self.forearm_com_fraction < 1.0) {
            return Err(ModelError::OutOfRange {
                field: "forearm_com_fraction".into(),
                detail: format!("{} is not in (0, 1)", self.forearm_com_fraction),
            });
        }
        material("materials.bone", &self.materials.bone)?;
        material("materials.cartilage", &self.materials.cartilage)?;
        positive(
            "segments.upper_arm.mass_kg",
            self.segments.upper_arm.mass_kg,
        )?;
        positive("segments.forearm.mass_kg", self.segments.forearm.mass_kg)?;
        self.validate_bodies()?;
        let shapes = self.compiled_shapes();
        self.validate_muscles(&shapes)?;
        let w = &self.wrap_cylinder;
        finite3("wrap_cylinder.centre_h", w.centre_h)?;
        unit3("wrap_cylinder.axis", w.axis)?;
        positive("wrap_cylinder.radius_mm", w.radius_mm)?;
        positive("wrap_cylinder.length_mm", w.length_mm)?;
        positive("rod.area_mm2", self.rod.area_mm2)?;
        positive("rod.young_mpa", self.rod.young_mpa)?;
        poisson("rod.poisson", self.rod.poisson)?;
        positive("rod.insertion_radius_mm", self.rod.insertion_radius_mm)?;
        let j = &self.joint;
        positive("joint.tie_max_distance_mm", j.tie_max_distance_mm)?;
        positive("joint.hinge_radius_mm", j.hinge_radius_mm)?;
        finite("joint.hinge_medial_offset_mm", j.hinge_medial_offset_mm)?;
        finite("joint.hinge_lateral_offset_mm", j.hinge_lateral_offset_mm)?;
        if j.hinge_medial_offset_mm >= j.hinge_lateral_offset_mm {
            return Err(ModelError::OutOfRange {
                field: "joint.hinge_medial_offset_mm".into(),
                detail: "the medial hinge point must lie medial of the lateral one".into(),
            });
        }
        match self.body(&self.support.body) {
            Some(b) if b.segment == SegmentId::UpperArm => {}
            _ => {
                return Err(ModelError::Body {
                    detail: format!(
                        "support.body {:?} is not an upper-arm body",
                        self.support.body
                    ),
                })
            }
        }
        finite("support.fixed_above_y_mm", self.support.fixed_above_y_mm)?;
        finite3("gravity_mm_s2", self.gravity_mm_s2)?;
        check_h(self.mesh.h_mm)?;
        self.validate_sweep()?;
        positive("attachment_tolerance_mm", self.attachment_tolerance_mm)?;
        Ok(())
    }

    /// The compiled shape of a body (its implicit function, body frame).
    pub fn body_shape(&self, id: &str) -> Option<BodyShape> {
        self.body(id).map(|b| BodyShape::new(&b.shape, b.blend_mm))
    }

    /// The compiled shape of every body, in the order of `bodies`.
    pub(crate) fn compiled_shapes(&self) -> Vec<BodyShape> {
        self.bodies
            .iter()
            .map(|b| BodyShape::new(&b.shape, b.blend_mm))
            .collect()
    }

    fn validate_bodies(&self) -> Result<(), ModelError> {
        let mut seen = BTreeSet::new();
        for b in &self.bodies {
            if !matches!(b.id.as_str(), "humerus" | "ulna" | "radius") {
                return Err(ModelError::Body {
                    detail: format!("unknown body id {:?} (humerus, ulna, radius)", b.id),
                });
            }
            if !seen.insert(b.id.as_str()) {
                return Err(ModelError::Body {
                    detail: format!("body {:?} is listed more than once", b.id),
                });
            }
            let expected = if b.id == "humerus" {
                SegmentId::UpperArm
            } else {
                SegmentId::Forearm
            };
            if b.segment != expected {
                return Err(ModelError::Body {
                    detail: format!("body {:?} must be in segment {}", b.id, expected.as_str()),
                });
            }
            if !(b.blend_mm >= 0.0 && b.blend_mm.is_finite()) {
                return Err(ModelError::OutOfRange {
                    field: format!("bodies[{}].blend_mm", b.id),
                    detail: format!("{} is not a finite value ≥ 0", b.blend_mm),
                });
            }
            if b.shape.add.is_empty() {
                return Err(ModelError::Body {
                    detail: format!("body {:?} has no `add` primitive", b.id),
                });
            }
            let prims = b.shape.add.iter().chain(&b.shape.subtract);
            for (i, p) in prims.enumerate() {
                p.validate(&format!("bodies[{}].shape primitive {i}", b.id))?;
            }
            if let Some(c) = &b.cartilage {
                positive(
                    &format!("bodies[{}].cartilage.thickness_mm", b.id),
                    c.thickness_mm,
                )?;
                if c.regions.is_empty() {
                    return Err(ModelError::Body {
                        detail: format!("body {:?}: cartilage without a region", b.id),
                    });
                }
                for (i, p) in c.regions.iter().enumerate() {
                    p.validate(&format!("bodies[{}].cartilage.regions[{i}]", b.id))?;
                }
            }
        }
        for needed in ["humerus", "ulna", "radius"] {
            if !seen.contains(needed) {
                return Err(ModelError::Body {
                    detail: format!("body {needed:?} is missing"),
                });
            }
        }
        Ok(())
    }

    fn validate_muscles(&self, shapes: &[BodyShape]) -> Result<(), ModelError> {
        if self.muscles.is_empty() {
            return Err(ModelError::Body {
                detail: "the model has no muscle".into(),
            });
        }
        let mut seen = BTreeSet::new();
        for m in &self.muscles {
            let id = Muscle::from_id(&m.id).ok_or_else(|| ModelError::UnknownMuscle {
                id: m.id.clone(),
                known: Muscle::ALL.map(|m| m.id()).join(", "),
            })?;
            if !seen.insert(id) {
                return Err(ModelError::DuplicateMuscle { id: m.id.clone() });
            }
            positive(&format!("muscles[{}].fmax_n", m.id), m.fmax_n)?;
            self.validate_path(m)?;
            // Attachments must sit on the surface of the body they are declared on.
            let tol = self.attachment_tolerance_mm;
            if m.origin_body != SCAPULA {
                let (k, _) = self.body_index(&m.origin_body, SegmentId::UpperArm, &m.id)?;
                let d = shapes[k].sdf(m.points[0].at.into());
                if d.abs() > tol {
                    return Err(ModelError::AttachmentOffBody {
                        muscle: m.id.clone(),
                        end: "origin",
                        body: m.origin_body.clone(),
                        distance_mm: d,
                        tolerance_mm: tol,
                    });
                }
            }
            let (k, _) = self.body_index(&m.insertion_body, SegmentId::Forearm, &m.id)?;
            let last = m.points.last().expect("validated: non-empty path");
            let d = shapes[k].sdf(last.at.into());
            if d.abs() > tol {
                return Err(ModelError::AttachmentOffBody {
                    muscle: m.id.clone(),
                    end: "insertion",
                    body: m.insertion_body.clone(),
                    distance_mm: d,
                    tolerance_mm: tol,
                });
            }
        }
        Ok(())
    }

    fn body_index(
        &self,
        id: &str,
        segment: SegmentId,
        muscle: &str,
    ) -> Result<(usize, &BodySpec), ModelError> {
        match self.bodies.iter().enumerate().find(|(_, b)| b.id == id) {
            Some((k, b)) if b.segment == segment => Ok((k, b)),
            Some(_) => Err(ModelError::Body {
                detail: format!(
                    "muscle {muscle:?}: body {id:?} is not in segment {}",
                    segment.as_str()
                ),
            }),
            None => Err(ModelError::Body {
                detail: format!("muscle {muscle:?}: unknown body {id:?}"),
            }),
        }
    }

    /// Paths run S* H* F (exactly one forearm point, last), start in the origin body's frame,
    /// and have at least one fixed point before the insertion.
    fn validate_path(&self, m: &MuscleSpec) -> Result<(), ModelError> {
        let n = m.points.len();
        if n < 2 {
            return Err(ModelError::PointFrame {
                muscle: m.id.clone(),
                index: n.saturating_sub(1),
                found: "-".into(),
                expected: "a path needs at least an origin and an insertion".into(),
            });
        }
        for (i, p) in m.points.iter().enumerate() {
            finite3(&format!("muscles[{}].points[{i}].at", m.id), p.at)?;
        }
        let first = m.points[0].frame;
        let origin_frame = if m.origin_body == SCAPULA {
            Frame::S
        } else {
            Frame::H
        };
        if first != origin_frame {
            return Err(ModelError::PointFrame {
                muscle: m.id.clone(),
                index: 0,
                found: first.as_str().into(),
                expected: format!(
                    "the origin on {:?} is given in frame {}",
                    m.origin_body,
                    origin_frame.as_str()
                ),
            });
        }
        let rank = |f: Frame| match f {
            Frame::S => 0,
            Frame::H => 1,
            Frame::F => 2,
        };
        for i in 1..n {
            let (a, b) = (m.points[i - 1].frame, m.points[i].frame);
            let last = i == n - 1;
            if (b == Frame::F) != last || rank(b) < rank(a) {
                return Err(ModelError::PointFrame {
                    muscle: m.id.clone(),
                    index: i,
                    found: b.as_str().into(),
                    expected: "frames run S…, H…, then exactly one F point (the insertion) last"
                        .into(),
                });
            }
        }
        Ok(())
    }

    fn validate_sweep(&self) -> Result<(), ModelError> {
        let a = &self.sweep.angles_deg;
        if a.is_empty() {
            return Err(ModelError::OutOfRange {
                field: "sweep.angles_deg".into(),
                detail: "no angle".into(),
            });
        }
        for (i, &x) in a.iter().enumerate() {
            if !(x > 0.0 && x <= 180.0) {
                return Err(ModelError::OutOfRange {
                    field: format!("sweep.angles_deg[{i}]"),
                    detail: format!("aperture {x}° is not in (0, 180]"),
                });
            }
            if i > 0 && x <= a[i - 1] {
                return Err(ModelError::OutOfRange {
                    field: format!("sweep.angles_deg[{i}]"),
                    detail: "angles must be strictly increasing".into(),
                });
            }
        }
        Ok(())
    }
}

/// Checks a mesh size against [`H_MIN_MM`]..=[`H_MAX_MM`].
pub fn check_h(h_mm: f64) -> Result<(), ModelError> {
    if !(H_MIN_MM..=H_MAX_MM).contains(&h_mm) {
        return Err(ModelError::MeshSizeOutOfRange {
            h_mm,
            min_mm: H_MIN_MM,
            max_mm: H_MAX_MM,
        });
    }
    Ok(())
}

fn material(field: &str, m: &Material) -> Result<(), ModelError> {
    positive(&format!("{field}.young_mpa"), m.young_mpa)?;
    poisson(&format!("{field}.poisson"), m.poisson)?;
    positive(&format!("{field}.density_kg_m3"), m.density_kg_m3)
}
