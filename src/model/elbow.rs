//! The meshed elbow: both segments meshed from a model file, with the node sets the FE needs.
//!
//! Two meshes, each in its own frame: the upper arm (humerus + its cartilage, frame H = world,
//! fixed) and the forearm (ulna + radius + their cartilage, frame F, posed rigidly). Within a
//! segment all bodies share one grid and so share nodes where they touch: bone with its
//! cartilage, and the ulna with the radius at the proximal and distal radio-ulnar joints. The
//! two segments share nothing: the joint model (cartilage ties or hinge) connects them.
//!
//! The node sets the FE model attaches to — support, humerus frame band, insertion and wrist
//! areas, hinge points — are queried here, and [`ElbowMeshes::interfaces`] hands them over as
//! one value ([`SegmentInterfaces`]); the cartilage tie pairs, which change with the pose, are
//! asked for per pose ([`ElbowMeshes::contact_pairs`]).
//!
//! Depends on: the model file and its shape specs, the bone shapes, the mesher, node sets,
//! masses and posing (`super::file`, `super::shape_spec`, `super::bones`, `super::mesher`,
//! `super::nodesets`, `super::mass`, `super::pose`), the model's errors (`super::error`) and
//! the crate's muscle ids (`muscles`); not on the FE model built from it.

use std::time::Instant;

use nalgebra::Point3;

use super::bones::{union_sdf, BodyShape};
use super::error::ModelError;
use super::file::{check_h, ModelFile, SegmentId};
use super::mass::{scale_densities, MassScaling};
use super::mesher::{
    connected_components, mesh_bodies, CartilageLayer, Implicit, MeshBody, Tet10Mesh, Tissue,
};
use super::nodesets::{
    body_parts, contact_pairs, insertion_area, nodes_above_y, nodes_within, surface_faces,
    surface_nodes, ContactPair, HingePoint, SurfaceFace,
};
use super::pose::{flexion_rad, Kinematics};
use super::shape_spec::Primitive;
use crate::muscles::Muscle;

/// Union of region primitives as an implicit (cartilage regions).
struct Region<'a>(&'a [Primitive]);

impl Implicit for Region<'_> {
    fn sdf(&self, p: Point3<f64>) -> f64 {
        union_sdf(self.0, p)
    }
    fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        let mut lo = Point3::from([f64::INFINITY; 3]);
        let mut hi = Point3::from([f64::NEG_INFINITY; 3]);
        for q in self.0 {
            let (a, b) = q.bounds();
            lo = lo.inf(&a);
            hi = hi.sup(&b);
        }
        (lo, hi)
    }
}

/// One meshed segment with its surface and mass scaling.
#[derive(Debug, Clone)]
pub struct SegmentMesh {
    /// Which segment.
    pub segment: SegmentId,
    /// The mesh, in the segment's frame (H for the upper arm, F for the forearm).
    pub mesh: Tet10Mesh,
    /// Boundary faces of the mesh.
    pub surface: Vec<SurfaceFace>,
    /// Density scaling to the segment mass.
    pub mass: MassScaling,
    /// Wall-clock time of meshing (grid, tets, midside nodes), seconds.
    pub mesh_seconds: f64,
}

impl SegmentMesh {
    /// Surface nodes of one body (all its tissues).
    pub fn body_surface_nodes(&self, body: &str) -> Vec<usize> {
        let parts = body_parts(&self.mesh, body);
        surface_nodes(&self.mesh, &self.surface, |p| parts.contains(&p))
    }

    /// Surface nodes of one body's bone (its cartilage excluded): where tendons attach.
    pub fn bone_surface_nodes(&self, body: &str) -> Vec<usize> {
        let m = &self.mesh;
        surface_nodes(m, &self.surface, |p| {
            m.parts[p].body == body && m.parts[p].tissue == Tissue::Bone
        })
    }

    /// Every node of a bone element of the segment (surface and interior), sorted.
    pub fn bone_nodes(&self) -> Vec<usize> {
        let m = &self.mesh;
        let mut nodes: Vec<usize> = m
            .tets
            .iter()
            .zip(&m.tet_part)
            .filter(|(_, &p)| m.parts[p].tissue == Tissue::Bone)
            .flat_map(|(t, _)| t.iter().copied())
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        nodes
    }

    /// Surface nodes of the cartilage of one body (empty if it has none).
    pub fn cartilage_surface_nodes(&self, body: &str) -> Vec<usize> {
        let m = &self.mesh;
        surface_nodes(m, &self.surface, |p| {
            m.parts[p].body == body && m.parts[p].tissue == Tissue::Cartilage
        })
    }

    /// Surface nodes of every cartilage part of the segment.
    pub fn all_cartilage_surface_nodes(&self) -> Vec<usize> {
        let m = &self.mesh;
        surface_nodes(m, &self.surface, |p| m.parts[p].tissue == Tissue::Cartilage)
    }

    /// Number of node-connected components of the whole segment mesh.
    pub fn components(&self) -> usize {
        connected_components(&self.mesh, None)
    }
}

/// The humerus frame spider holds the shaft's bone nodes between these heights above the elbow
/// centre, mm: above the epiphysis, below the muscles' humerus points' mean height.
pub const HUMERUS_FRAME_BAND_MM: (f64, f64) = (80.0, 100.0);

/// A forearm point that gets an RBE2 spider (an insertion or the wrist) and its candidate nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct ForearmAttachment {
    /// Spider name: `<muscle>_insertion` after the first muscle inserting here, or `wrist`.
    pub name: String,
    /// The point, forearm frame, mm.
    pub point_f: [f64; 3],
    /// The muscles inserting here, in file order (none for a wrist that no muscle shares).
    pub muscles: Vec<Muscle>,
    /// Candidate dependents: the bone surface nodes around the point (see
    /// [`ElbowMeshes::insertion_nodes`] and [`ElbowMeshes::wrist_nodes`]).
    pub nodes: Vec<usize>,
}

/// Everything the FE model attaches to on the two meshed segments, gathered in one place: the
/// support, the humerus frame band, the forearm attachments and the hinge points. The FE builds
/// its spiders from this value in the order given here, which fixes its node numbering.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentInterfaces {
    /// Upper-arm nodes the support fixes ([`ElbowMeshes::support_nodes`]).
    pub support_nodes: Vec<usize>,
    /// Humerus bone nodes (sorted) in the shaft band [`HUMERUS_FRAME_BAND_MM`] above the elbow
    /// centre: the dependents of the humerus frame spider.
    pub humerus_frame_band: Vec<usize>,
    /// One attachment per distinct insertion point, in the file order of the first muscle
    /// inserting there; then the wrist's own, unless a muscle inserts at the wrist point.
    pub forearm_attachments: Vec<ForearmAttachment>,
    /// Index in `forearm_attachments` of the one the wrist load goes to.
    pub wrist: usize,
    /// The two hinge points (medial, lateral) with the bone nodes of each side; the hinge
    /// joint's spiders.
    pub hinge_points: [HingePoint; 2],
}

/// Both meshed segments of a model at mesh size h.
#[derive(Debug, Clone)]
pub struct ElbowMeshes {
    /// Mesh size, mm.
    pub h_mm: f64,
    /// Humerus and its cartilage, frame H.
    pub upper_arm: SegmentMesh,
    /// Ulna, radius and their cartilage, frame F.
    pub forearm: SegmentMesh,
    kin: Kinematics,
}

impl ElbowMeshes {
    /// Meshes both segments of a validated model at mesh size `h_mm`.
    pub fn build(model: &ModelFile, h_mm: f64) -> Result<Self, ModelError> {
        check_h(h_mm)?;
        let upper_arm = mesh_segment(model, SegmentId::UpperArm, h_mm)?;
        let forearm = mesh_segment(model, SegmentId::Forearm, h_mm)?;
        Ok(Self {
            h_mm,
            upper_arm,
            forearm,
            kin: Kinematics::new(model),
        })
    }

    /// Forearm nodes posed at aperture α (degrees), world frame.
    pub fn posed_forearm_nodes(&self, aperture_deg: f64) -> Vec<[f64; 3]> {
        self.kin
            .pose_nodes(&self.forearm.mesh.nodes, flexion_rad(aperture_deg))
    }

    /// The RBE2 spider of a muscle's insertion: forearm bone surface nodes of the insertion
    /// body within max(`rod.insertion_radius_mm`, 2h) of the insertion point (forearm frame, so
    /// the set is the same at every angle). Bone only: a tendon inserts into bone, and a spider
    /// on soft cartilage would carry the muscle force through an 8 MPa layer.
    pub fn insertion_nodes(&self, model: &ModelFile, muscle: Muscle) -> Vec<usize> {
        let Some(m) = model.muscle(muscle) else {
            return Vec::new();
        };
        let p = Point3::from(m.points.last().expect("validated path").at);
        let surface = self.forearm.bone_surface_nodes(&m.insertion_body);
        let r = model.rod.insertion_radius_mm.max(2.0 * self.h_mm);
        insertion_area(&self.forearm.mesh.nodes, &surface, p, r)
    }

    /// Humerus bone surface nodes within max(`rod.insertion_radius_mm`, 2h) of a humerus-frame
    /// point (the humerus end of a rod), or the nearest one if none is that close.
    pub fn humerus_nodes_near(&self, model: &ModelFile, point_h: Point3<f64>) -> Vec<usize> {
        let surface = self.upper_arm.bone_surface_nodes("humerus");
        let r = model.rod.insertion_radius_mm.max(2.0 * self.h_mm);
        insertion_area(&self.upper_arm.mesh.nodes, &surface, point_h, r)
    }

    /// Radius bone surface nodes around the wrist point (where the load goes), same radius rule.
    pub fn wrist_nodes(&self, model: &ModelFile) -> Vec<usize> {
        let surface = self.forearm.bone_surface_nodes("radius");
        let r = model.rod.insertion_radius_mm.max(2.0 * self.h_mm);
        insertion_area(
            &self.forearm.mesh.nodes,
            &surface,
            Point3::from(model.wrist_f),
            r,
        )
    }

    /// Cartilage tie pairs at aperture α: forearm cartilage surface nodes within
    /// `joint.tie_max_distance_mm` of the humeral cartilage surface, each with its nearest
    /// humeral cartilage node.
    pub fn contact_pairs(&self, model: &ModelFile, aperture_deg: f64) -> Vec<ContactPair> {
        let posed = self.posed_forearm_nodes(aperture_deg);
        contact_pairs(
            &self.upper_arm.mesh.nodes,
            &self.upper_arm.all_cartilage_surface_nodes(),
            &posed,
            &self.forearm.all_cartilage_surface_nodes(),
            model.joint.tie_max_distance_mm,
        )
    }

    /// The two hinge points (medial, lateral) on the elbow axis with the bone nodes of each
    /// side within `joint.hinge_radius_mm`. Bone, not cartilage: an ideal hinge joins the bones
    /// on the axis; spiders on the 8 MPa cartilage would make the "ideal" joint the softest part
    /// of the arm (measured: 23 mm of wrist travel under 150 N at 94°).
    pub fn hinge_points(&self, model: &ModelFile) -> [HingePoint; 2] {
        let j = &model.joint;
        let hum = self.upper_arm.bone_nodes();
        let fore = self.forearm.bone_nodes();
        let make = |name: &'static str, offset: f64| {
            let along = self.kin.axis.into_inner() * offset;
            let world = self.kin.centre + along;
            HingePoint {
                name,
                world,
                humerus_nodes: nodes_within(
                    &self.upper_arm.mesh.nodes,
                    &hum,
                    world,
                    j.hinge_radius_mm,
                ),
                forearm_nodes: nodes_within(
                    &self.forearm.mesh.nodes,
                    &fore,
                    Point3::from(along),
                    j.hinge_radius_mm,
                ),
            }
        };
        [
            make("medial", j.hinge_medial_offset_mm),
            make("lateral", j.hinge_lateral_offset_mm),
        ]
    }

    /// Fixed nodes of the support (humerus nodes at or above `support.fixed_above_y_mm`).
    pub fn support_nodes(&self, model: &ModelFile) -> Vec<usize> {
        nodes_above_y(&self.upper_arm.mesh, model.support.fixed_above_y_mm)
    }

    /// Humerus bone nodes (sorted) between the heights [`HUMERUS_FRAME_BAND_MM`] above the
    /// elbow centre: a cross-section of the shaft.
    pub fn humerus_frame_band(&self) -> Vec<usize> {
        let (lo, hi) = HUMERUS_FRAME_BAND_MM;
        let y_c = self.kin.centre.y;
        let nodes = &self.upper_arm.mesh.nodes;
        self.upper_arm
            .bone_nodes()
            .into_iter()
            .filter(|&n| (lo..=hi).contains(&(nodes[n][1] - y_c)))
            .collect()
    }

    /// The forearm attachments: one per distinct insertion point (file order), then the
    /// wrist's unless it sits on an insertion point; and the index of the wrist's.
    fn forearm_attachments(&self, model: &ModelFile) -> (Vec<ForearmAttachment>, usize) {
        let mut attachments: Vec<ForearmAttachment> = Vec::new();
        for spec in &model.muscles {
            let muscle = Muscle::from_id(&spec.id).expect("validated muscle id");
            let point_f = spec.points.last().expect("validated path").at;
            match attachments.iter_mut().find(|a| a.point_f == point_f) {
                Some(shared) => shared.muscles.push(muscle),
                None => attachments.push(ForearmAttachment {
                    name: format!("{muscle}_insertion"),
                    point_f,
                    muscles: vec![muscle],
                    nodes: self.insertion_nodes(model, muscle),
                }),
            }
        }
        let wrist = match attachments.iter().position(|a| a.point_f == model.wrist_f) {
            Some(shared) => shared,
            None => {
                attachments.push(ForearmAttachment {
                    name: "wrist".into(),
                    point_f: model.wrist_f,
                    muscles: Vec::new(),
                    nodes: self.wrist_nodes(model),
                });
                attachments.len() - 1
            }
        };
        (attachments, wrist)
    }

    /// Every node set the FE model attaches to, in one value (see [`SegmentInterfaces`]).
    pub fn interfaces(&self, model: &ModelFile) -> SegmentInterfaces {
        let (forearm_attachments, wrist) = self.forearm_attachments(model);
        SegmentInterfaces {
            support_nodes: self.support_nodes(model),
            humerus_frame_band: self.humerus_frame_band(),
            forearm_attachments,
            wrist,
            hinge_points: self.hinge_points(model),
        }
    }
}

/// Meshes the bodies of one segment of a validated model.
pub fn mesh_segment(
    model: &ModelFile,
    segment: SegmentId,
    h_mm: f64,
) -> Result<SegmentMesh, ModelError> {
    check_h(h_mm)?;
    let specs: Vec<_> = model
        .bodies
        .iter()
        .filter(|b| b.segment == segment)
        .collect();
    let shapes: Vec<BodyShape> = specs
        .iter()
        .map(|b| BodyShape::new(&b.shape, b.blend_mm))
        .collect();
    let regions: Vec<Option<Region>> = specs
        .iter()
        .map(|b| b.cartilage.as_ref().map(|c| Region(&c.regions)))
        .collect();
    let bodies: Vec<MeshBody> = specs
        .iter()
        .enumerate()
        .map(|(k, b)| MeshBody {
            name: &b.id,
            shape: &shapes[k],
            cartilage: b.cartilage.as_ref().map(|c| CartilageLayer {
                thickness_mm: c.thickness_mm,
                region: regions[k].as_ref().expect("region of a cartilage spec") as &dyn Implicit,
            }),
        })
        .collect();
    let start = Instant::now();
    let mesh = mesh_bodies(&bodies, h_mm);
    let mesh_seconds = start.elapsed().as_secs_f64();
    for b in &specs {
        let parts = body_parts(&mesh, &b.id);
        if !mesh.tet_part.iter().any(|p| parts.contains(p)) {
            return Err(ModelError::EmptyMesh {
                body: b.id.clone(),
                h_mm,
            });
        }
    }
    let components = connected_components(&mesh, None);
    if components != 1 {
        return Err(ModelError::Disconnected {
            segment: segment.as_str().into(),
            h_mm,
            components,
        });
    }
    let target = match segment {
        SegmentId::UpperArm => model.segments.upper_arm.mass_kg,
        SegmentId::Forearm => model.segments.forearm.mass_kg,
    };
    let mass = scale_densities(&mesh, &model.materials, target);
    let surface = surface_faces(&mesh);
    Ok(SegmentMesh {
        segment,
        mesh,
        surface,
        mass,
        mesh_seconds,
    })
}
