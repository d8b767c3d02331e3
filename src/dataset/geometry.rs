//! The model geometry behind an FE dataset: the model file its sweep ran, the elbow's
//! kinematics, and the forearm's mass and centre of mass — what gives, at any angle and not
//! only at the sweep's, the external moment about the elbow axis that the muscles balance (and,
//! from the model file, each muscle's path and moment arm).
//!
//! The forearm's centre of mass is the meshed forearm's (it varies with the mesh size), and a sweep
//! stores only its mass and the projection a/b on the elbow–wrist line. The moment of its weight
//! about the elbow axis is a function of the two components of the centre of mass normal to the
//! axis alone, and is linear in them; every solve's balance row carries the external moment, whose
//! load part the geometry gives exactly. So those two components are recovered from the rows by
//! least squares (2 unknowns, one equation per solve: 26 for the built-in sweep) — and tests hold
//! every row, and the meshed model's own moment at other angles, to it.
//!
//! The same geometry gives the levers the `rigid` and `static_optimization` sharing criteria
//! work on: each muscle's moment arm and path length at the asked angle itself (from the model's
//! kinematics and wrap, as the FE poses them), its rod's stiffness E·A/L and its Fmax.
//! Depends on: `model` (the model file, posing, muscle paths, the load directions), `sweep` (the
//! result it reads), `muscles`, and beside it `dataset::sharing` and the cache's request type
//! (`dataset::segments_cache`).

use std::sync::Arc;

use nalgebra::{Point3, Vector3};

use super::segments_cache::SegmentsSpec;
use super::sharing::{Lever, MuscleMask};
use crate::model::fe::load_direction;
use crate::model::muscle::MuscleSet;
use crate::model::pose::{flexion_rad, Kinematics};
use crate::model::ModelFile;
use crate::muscles::MuscleGroup;
use crate::sweep::SweepResult;

/// What an FE dataset knows of its model beyond the sweep table.
#[derive(Debug, Clone)]
pub struct Geometry {
    /// The model file the sweep ran (its hash is the sweep's `model_hash`).
    pub model: Arc<ModelFile>,
    pub kinematics: Kinematics,
    /// Forearm mass, kg (the meshed forearm's, scaled to the model file's).
    pub forearm_mass_kg: f64,
    /// The forearm's centre of mass in frame F, mm, without its component along the elbow
    /// axis (which no moment about the axis depends on).
    pub forearm_com_f_mm: [f64; 3],
    /// The model, mesh size and joint the sweep ran, as the cache of condensed segments is
    /// asked for them (the FE answers of `method=fe`).
    pub segments: SegmentsSpec,
    /// The model's muscle paths (made from `model`, so not compared).
    muscle_paths: Arc<MuscleSet>,
}

/// Two geometries are equal when their model and what was recovered from the sweep are; the
/// muscle paths are a function of the model.
impl PartialEq for Geometry {
    fn eq(&self, other: &Self) -> bool {
        self.model == other.model
            && self.kinematics == other.kinematics
            && self.forearm_mass_kg == other.forearm_mass_kg
            && self.forearm_com_f_mm == other.forearm_com_f_mm
    }
}

impl Geometry {
    /// The geometry of `sweep`, if it ran `file` (same model hash) and has at least two solves
    /// at distinct angles to recover the forearm's centre of mass from.
    pub fn of_sweep(file: &ModelFile, sweep: &SweepResult) -> Option<Self> {
        if file.model_hash() != sweep.model_hash {
            return None;
        }
        let mut geometry = Self {
            model: Arc::new(file.clone()),
            kinematics: Kinematics::new(file),
            forearm_mass_kg: sweep.forearm_mass_kg,
            forearm_com_f_mm: [0.0; 3],
            muscle_paths: Arc::new(MuscleSet::new(file)),
            segments: SegmentsSpec::new(
                Arc::new(file.clone()),
                sweep.settings.h_mm,
                sweep.settings.joint,
                sweep.settings.solver,
            ),
        };
        let rows: Vec<(f64, f64)> = sweep
            .solves
            .iter()
            .map(|s| {
                let load =
                    geometry.load_moment_nmm(s.angle_deg, s.load_case, sweep.settings.load_n);
                (s.angle_deg, s.external_moment_nmm - load)
            })
            .collect();
        geometry.forearm_com_f_mm = geometry.centre_of_mass_from(&rows)?;
        Some(geometry)
    }

    /// The external moment about the elbow axis, N·mm, flexing positive: what the muscles must
    /// supply against a wrist load `load_n` in `group`'s direction (down for flexors, up for
    /// extensors) and, with `include_forearm`, the forearm's weight, at aperture `aperture_deg`.
    /// Without the forearm, `load_n` is the equivalent wrist load W and stands for both.
    pub fn external_moment_nmm(
        &self,
        aperture_deg: f64,
        group: MuscleGroup,
        load_n: f64,
        include_forearm: bool,
    ) -> f64 {
        let load = self.load_moment_nmm(aperture_deg, group, load_n);
        if include_forearm {
            load + self.weight_moment_nmm(aperture_deg)
        } else {
            load
        }
    }

    /// The levers of `group`'s muscles in the model at `aperture_deg`, but those in `without`:
    /// moment arm and path length as the FE poses them, the rod's E·A/L, Fmax. In the model
    /// file's muscle order.
    pub fn levers(&self, aperture_deg: f64, group: MuscleGroup, without: MuscleMask) -> Vec<Lever> {
        let rod = &self.model.rod;
        self.muscle_paths
            .ids()
            .into_iter()
            .filter(|m| m.group() == group && !without.contains(*m))
            .filter_map(|m| self.muscle_paths.path(m, aperture_deg))
            .map(|path| Lever {
                muscle: path.id,
                moment_arm_mm: path.moment_arm_mm,
                stiffness_n_mm: rod.young_mpa * rod.area_mm2 / path.length_mm,
                fmax_n: path.id.max_isometric_force_n(),
            })
            .collect()
    }

    /// −a·((wrist − c) × load): the wrist load's part of the external moment.
    pub fn load_moment_nmm(&self, aperture_deg: f64, group: MuscleGroup, load_n: f64) -> f64 {
        let kin = &self.kinematics;
        let wrist =
            kin.forearm_to_world(Point3::from(self.model.wrist_f), flexion_rad(aperture_deg));
        let arm = wrist - kin.centre;
        -kin.axis.dot(&arm.cross(&(load_direction(group) * load_n)))
    }

    /// −a·(R·p × weight) = p·u(θ) with u = −Rᵀ(weight × a): the forearm's weight's part.
    fn weight_moment_nmm(&self, aperture_deg: f64) -> f64 {
        Vector3::from(self.forearm_com_f_mm).dot(&self.weight_direction(aperture_deg))
    }

    /// u(θ) = −Rᵀ(θ)(weight × a), N: the weight moment per mm of centre-of-mass offset.
    fn weight_direction(&self, aperture_deg: f64) -> Vector3<f64> {
        let kin = &self.kinematics;
        // Gravity in mm/s² times the mass in t is a force in N (docs/CONVENTIONS.md, Units).
        let weight = Vector3::from(self.model.gravity_mm_s2) * (self.forearm_mass_kg * 1e-3);
        let rotation = kin.rotation(flexion_rad(aperture_deg));
        -(rotation.inverse() * weight.cross(&kin.axis.into_inner()))
    }

    /// The centre of mass normal to the axis that best explains the weight moments of `rows`
    /// (aperture, moment N·mm): least squares in a basis (e₁, e₂) of the plane normal to a.
    fn centre_of_mass_from(&self, rows: &[(f64, f64)]) -> Option<[f64; 3]> {
        let a = self.kinematics.axis.into_inner();
        let seed = if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = (seed - a * a.dot(&seed)).normalize();
        let e2 = a.cross(&e1);
        let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(angle, moment) in rows {
            let u = self.weight_direction(angle);
            let (u1, u2) = (u.dot(&e1), u.dot(&e2));
            s11 += u1 * u1;
            s12 += u1 * u2;
            s22 += u2 * u2;
            r1 += u1 * moment;
            r2 += u2 * moment;
        }
        // Two unknowns: the 2×2 normal equations are well conditioned when the angles spread
        // (u turns with θ); refuse them when they are not (a single angle, no weight).
        let det = s11 * s22 - s12 * s12;
        // NaN (no weight, a broken row) compares to nothing and is refused too.
        let conditioned = det.partial_cmp(&(1e-12 * (s11 * s22).max(f64::MIN_POSITIVE)));
        if conditioned != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let q1 = (s22 * r1 - s12 * r2) / det;
        let q2 = (s11 * r2 - s12 * r1) / det;
        let p = e1 * q1 + e2 * q2;
        Some([p.x, p.y, p.z])
    }
}
