//! Muscle paths at an aperture angle: world-space path, whole length, line of action on the
//! forearm and moment arm.
//!
//! A path is the polyline of its points in the world frame (S and H points fixed, the F
//! insertion posed, see [`super::pose`]); for the triceps and the brachialis the segment that
//! crosses the elbow (last humerus point P → insertion S) runs over the humerus-fixed wrap
//! cylinder when the straight segment would cut it ([`super::wrap`]).
//!
//! - Length L: the whole path, wrapped arc included (the paper's "whole muscle length").
//! - Line of action: from the point where the path leaves the humerus (P, or the tangent point
//!   T2 when wrapped) to the insertion. The ROD element spans it.
//! - Moment arm r = dL/dα in mm/rad, α the aperture. Since α = 180° − θ (θ the flexion),
//!   r = −dL/dθ, which is OpenSim's sign: positive for flexors (they shorten as the elbow
//!   flexes, i.e. lengthen as α grows). Computed analytically: moving the insertion by dS
//!   changes L by û·dS (û the unit line of action, pointing from its humerus end to S; for a
//!   wrapped path the envelope theorem, see [`super::wrap`]), and dS/dθ = a × (S − c), so
//!   r = −û·(a × (S − c)) = a · ((S − c) × f̂) with f̂ = −û: the moment about the elbow axis
//!   of a unit tensile force pulling the insertion along the line of action. A flexing moment
//!   is positive. [`MuscleSet::length_at`] lets tests check r against a central difference.
//!
//! [`Muscle`] and [`MuscleGroup`] are the crate's muscle ids (`crate::muscles`), re-exported here
//! beside the paths. Depends on: the model file, posing, wrapping (`super::file`,
//! `super::pose`, `super::wrap`) and those ids (`muscles`) only.

use nalgebra::{Point3, Unit, Vector3};

pub use crate::muscles::{Muscle, MuscleGroup};

use super::file::{Frame, ModelFile, MuscleSpec};
use super::pose::{flexion_rad, Kinematics};
use super::wrap::{WrapCylinder, WrapPath, Wrapped};

/// A muscle's geometry at one aperture angle (world frame = H, mm).
#[derive(Debug, Clone, PartialEq)]
pub struct MusclePath {
    /// The muscle.
    pub id: Muscle,
    /// Aperture angle, degrees.
    pub aperture_deg: f64,
    /// Path vertices in order: the fixed points, then T1 and T2 if wrapped, then the insertion.
    pub points: Vec<Point3<f64>>,
    /// Whole path length L, mm.
    pub length_mm: f64,
    /// Length of the fixed part (origin → last humerus point), mm; constant with the angle.
    pub fixed_length_mm: f64,
    /// Humerus-side end of the line of action (last humerus point, or T2 when wrapped).
    pub line_from: Point3<f64>,
    /// Forearm end of the line of action: the posed insertion.
    pub line_to: Point3<f64>,
    /// Moment arm dL/dα, mm/rad; positive for a flexing moment.
    pub moment_arm_mm: f64,
    /// The wrap over the cylinder, if engaged.
    pub wrap: Option<Wrapped>,
}

impl MusclePath {
    /// Unit direction of the muscle force on the forearm (from the insertion towards the
    /// humerus end of the line of action).
    pub fn force_direction(&self) -> Unit<Vector3<f64>> {
        Unit::new_normalize(self.line_from - self.line_to)
    }
}

/// The wrap cylinder of a model in world coordinates (it is humerus-fixed, H = world).
pub fn wrap_cylinder(model: &ModelFile) -> WrapCylinder {
    let w = &model.wrap_cylinder;
    WrapCylinder {
        centre: Point3::from(w.centre_h),
        axis: Unit::new_normalize(Vector3::from(w.axis)),
        radius: w.radius_mm,
        half_length: 0.5 * w.length_mm,
    }
}

/// Geometry of every muscle of a model at any angle; holds the fixed parts once.
#[derive(Debug, Clone)]
pub struct MuscleSet {
    kin: Kinematics,
    cylinder: WrapCylinder,
    muscles: Vec<Prepared>,
}

#[derive(Debug, Clone)]
struct Prepared {
    id: Muscle,
    fixed: Vec<Point3<f64>>,
    fixed_length: f64,
    insertion_f: Point3<f64>,
    wraps: bool,
}

impl MuscleSet {
    /// Prepares the muscles of a validated model.
    pub fn new(model: &ModelFile) -> Self {
        let kin = Kinematics::new(model);
        let muscles = model.muscles.iter().map(|m| prepare(&kin, m)).collect();
        Self {
            kin,
            cylinder: wrap_cylinder(model),
            muscles,
        }
    }

    /// Ids of the muscles in the model, in file order.
    pub fn ids(&self) -> Vec<Muscle> {
        self.muscles.iter().map(|m| m.id).collect()
    }

    /// The path of muscle `id` at aperture α (degrees); None if the model lacks the muscle.
    pub fn path(&self, id: Muscle, aperture_deg: f64) -> Option<MusclePath> {
        let m = self.muscles.iter().find(|m| m.id == id)?;
        Some(self.compute(m, aperture_deg))
    }

    /// Paths of all muscles at aperture α.
    pub fn paths(&self, aperture_deg: f64) -> Vec<MusclePath> {
        self.muscles
            .iter()
            .map(|m| self.compute(m, aperture_deg))
            .collect()
    }

    /// Whole length only (for finite-difference checks): L(α), mm.
    pub fn length_at(&self, id: Muscle, aperture_deg: f64) -> Option<f64> {
        self.path(id, aperture_deg).map(|p| p.length_mm)
    }

    fn compute(&self, m: &Prepared, aperture_deg: f64) -> MusclePath {
        let theta = flexion_rad(aperture_deg);
        let s = self.kin.forearm_to_world(m.insertion_f, theta);
        let p = *m.fixed.last().expect("a path has a fixed point");
        let crossing = if m.wraps {
            self.cylinder.path(p, s)
        } else {
            WrapPath {
                length: (s - p).norm(),
                wrapped: None,
            }
        };
        let from = crossing.last_fixed_point(p);
        let mut points = m.fixed.clone();
        if let Some(w) = crossing.wrapped {
            points.push(w.t1);
            points.push(w.t2);
        }
        points.push(s);
        let f_hat = (from - s).normalize();
        let lever = s - self.kin.centre;
        let moment_arm_mm = self.kin.axis.dot(&lever.cross(&f_hat));
        MusclePath {
            id: m.id,
            aperture_deg,
            points,
            length_mm: m.fixed_length + crossing.length,
            fixed_length_mm: m.fixed_length,
            line_from: from,
            line_to: s,
            moment_arm_mm,
            wrap: crossing.wrapped,
        }
    }
}

fn prepare(kin: &Kinematics, m: &MuscleSpec) -> Prepared {
    let id = Muscle::from_id(&m.id).expect("validated muscle id");
    let fixed: Vec<Point3<f64>> = m
        .points
        .iter()
        .filter(|p| p.frame != Frame::F)
        .map(|p| kin.to_world(p.frame, p.at, 0.0))
        .collect();
    let fixed_length = fixed.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let last = m.points.last().expect("validated: non-empty path");
    Prepared {
        id,
        fixed,
        fixed_length,
        insertion_f: Point3::from(last.at),
        wraps: m.wraps,
    }
}
