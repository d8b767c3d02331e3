//! Frames and posing: scapula (S), humerus (H = world) and forearm (F) frames, aperture angles.
//!
//! The humerus hangs vertical and is fixed, so its frame is the world frame: y up the humerus
//! (gravity is −y), x anterior, z lateral (right arm). S has its origin at
//! `frames.scapula_origin_h` and axes parallel to H. F has its origin at the elbow centre and
//! coincides in orientation with H at full extension (flexion 0).
//!
//! Angles: the aperture α (the paper's and the API's, degrees, 180 = fully extended) and the
//! flexion θ = 180° − α (OpenSim's). Posing rotates forearm points rigidly about the elbow
//! axis through the elbow centre by +θ (right-hand rule about the axis as given, which points
//! laterally): x_world = c + R(a, θ)·x_F. With the default geometry this brings the wrist
//! forward: at α = 90° the radial styloid is 243 mm anterior of the elbow and 2.6 mm below it.
//!
//! Depends on: nalgebra and the model file (`super::file`) only.

use nalgebra::{Point3, Rotation3, Unit, Vector3};

use super::file::{Frame, ModelFile};

/// Flexion angle (rad) of an aperture angle (degrees): θ = (180° − α) in radians.
pub fn flexion_rad(aperture_deg: f64) -> f64 {
    (180.0 - aperture_deg).to_radians()
}

/// Aperture angle (degrees) of a flexion angle (rad).
pub fn aperture_deg(flexion_rad: f64) -> f64 {
    180.0 - flexion_rad.to_degrees()
}

/// The rigid kinematics of the elbow: everything needed to map points to the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Elbow centre in H (= world), mm.
    pub centre: Point3<f64>,
    /// Unit elbow axis (same in H and F).
    pub axis: Unit<Vector3<f64>>,
    /// Origin of S in H, mm.
    pub scapula_origin: Vector3<f64>,
}

impl Kinematics {
    /// Reads the frames of a (validated) model.
    pub fn new(model: &ModelFile) -> Self {
        let f = &model.frames;
        Self {
            centre: Point3::from(f.elbow_centre_h),
            axis: Unit::new_normalize(Vector3::from(f.elbow_axis)),
            scapula_origin: Vector3::from(f.scapula_origin_h),
        }
    }

    /// Rotation of the forearm frame at flexion θ (rad) relative to H.
    pub fn rotation(&self, flexion_rad: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&self.axis, flexion_rad)
    }

    /// World position of a forearm-frame point at flexion θ.
    pub fn forearm_to_world(&self, p_f: Point3<f64>, flexion_rad: f64) -> Point3<f64> {
        self.centre + self.rotation(flexion_rad) * p_f.coords
    }

    /// Forearm-frame coordinates of a world point at flexion θ (inverse of
    /// [`Self::forearm_to_world`]).
    pub fn world_to_forearm(&self, p: Point3<f64>, flexion_rad: f64) -> Point3<f64> {
        Point3::from(self.rotation(flexion_rad).inverse() * (p - self.centre))
    }

    /// World position of a point given in `frame` at flexion θ (S and H points do not move).
    pub fn to_world(&self, frame: Frame, p: [f64; 3], flexion_rad: f64) -> Point3<f64> {
        let p = Point3::from(p);
        match frame {
            Frame::S => p + self.scapula_origin,
            Frame::H => p,
            Frame::F => self.forearm_to_world(p, flexion_rad),
        }
    }

    /// Poses forearm-frame nodes in place: x ← c + R(θ)·x.
    pub fn pose_nodes(&self, nodes_f: &[[f64; 3]], flexion_rad: f64) -> Vec<[f64; 3]> {
        let r = self.rotation(flexion_rad);
        nodes_f
            .iter()
            .map(|&p| {
                let w = self.centre + r * Vector3::from(p);
                [w.x, w.y, w.z]
            })
            .collect()
    }
}
