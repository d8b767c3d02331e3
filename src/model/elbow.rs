//! The meshed elbow: both segments meshed from a model file, with the node sets the FE needs.
//!
//! Two meshes, each in its own frame: the upper arm (humerus + its cartilage, frame H = world,
//! fixed) and the forearm (ulna + radius + their cartilage, frame F, posed rigidly). Within a
//! segment all bodies share one grid and so share nodes where they touch: bone with its
//! cartilage, and the ulna with the radius at the proximal and distal radio-ulnar joints. The
//! two segments share nothing: the joint model (cartilage ties or hinge) connects them.
//!
//! Depends on the model file, shapes, mesher, node sets and masses.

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
