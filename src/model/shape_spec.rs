//! The shapes of the model file as written: implicit primitives (`"kind": "sphere"`, …) and
//! a body's shape made of them, with their validation and their scaling by geometric
//! similarity. Plain data: what a primitive's implicit function is lives in [`super::bones`].
//!
//! Depends on: serde, the model's number checks ([`super::validate`]) and its errors
//! (`super::error`) only.

use serde::{Deserialize, Serialize};

use super::error::ModelError;
use super::validate::{finite3, positive, unit3};

/// One implicit primitive, as written in the model file (`"kind": "sphere"`, …). Lengths mm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Primitive {
    /// Ball of radius `radius_mm` about `centre`.
    Sphere {
        /// Centre.
        centre: [f64; 3],
        /// Radius.
        radius_mm: f64,
    },
    /// Tapered capsule: the set of balls whose centre runs from `a` to `b` with a radius
    /// varying linearly from `radius_a_mm` to `radius_b_mm` (a round cone; its implicit
    /// function is exact for equal radii and close to a distance for small tapers).
    Capsule {
        /// First end.
        a: [f64; 3],
        /// Second end.
        b: [f64; 3],
        /// Radius at `a`.
        radius_a_mm: f64,
        /// Radius at `b`.
        radius_b_mm: f64,
    },
    /// Finite circular cylinder with flat ends.
    Cylinder {
        /// Centre (mid-length on the axis).
        centre: [f64; 3],
        /// Unit axis.
        axis: [f64; 3],
        /// Radius.
        radius_mm: f64,
        /// Half of the length.
        half_length_mm: f64,
    },
    /// Axis-aligned ellipsoid (in the body frame).
    Ellipsoid {
        /// Centre.
        centre: [f64; 3],
        /// Semi-axes along x, y, z.
        radii_mm: [f64; 3],
    },
    /// Torus: a tube of radius `minor_radius_mm` around a circle of radius `major_radius_mm`
    /// centred at `centre`, in the plane normal to `axis`.
    Torus {
        /// Centre of the ring.
        centre: [f64; 3],
        /// Unit normal of the ring's plane.
        axis: [f64; 3],
        /// Ring radius.
        major_radius_mm: f64,
        /// Tube radius.
        minor_radius_mm: f64,
    },
}

impl Primitive {
    /// Checks finiteness, positive sizes and unit axes.
    pub fn validate(&self, field: &str) -> Result<(), ModelError> {
        match self {
            Primitive::Sphere { centre, radius_mm } => {
                finite3(&format!("{field}.centre"), *centre)?;
                positive(&format!("{field}.radius_mm"), *radius_mm)
            }
            Primitive::Capsule {
                a,
                b,
                radius_a_mm,
                radius_b_mm,
            } => {
                finite3(&format!("{field}.a"), *a)?;
                finite3(&format!("{field}.b"), *b)?;
                positive(&format!("{field}.radius_a_mm"), *radius_a_mm)?;
                positive(&format!("{field}.radius_b_mm"), *radius_b_mm)
            }
            Primitive::Cylinder {
                centre,
                axis,
                radius_mm,
                half_length_mm,
            } => {
                finite3(&format!("{field}.centre"), *centre)?;
                unit3(&format!("{field}.axis"), *axis)?;
                positive(&format!("{field}.radius_mm"), *radius_mm)?;
                positive(&format!("{field}.half_length_mm"), *half_length_mm)
            }
            Primitive::Ellipsoid { centre, radii_mm } => {
                finite3(&format!("{field}.centre"), *centre)?;
                radii_mm
                    .iter()
                    .try_for_each(|&r| positive(&format!("{field}.radii_mm"), r))
            }
            Primitive::Torus {
                centre,
                axis,
                major_radius_mm,
                minor_radius_mm,
            } => {
                finite3(&format!("{field}.centre"), *centre)?;
                unit3(&format!("{field}.axis"), *axis)?;
                positive(&format!("{field}.major_radius_mm"), *major_radius_mm)?;
                positive(&format!("{field}.minor_radius_mm"), *minor_radius_mm)
            }
        }
    }

    /// The primitive scaled by `s` about point `c`: positions move to c + s·(p − c), lengths
    /// and radii scale by s, axes stay (geometric similarity).
    pub fn scaled_about(&self, c: [f64; 3], s: f64) -> Primitive {
        if s == 1.0 {
            return self.clone();
        }
        let at = |p: [f64; 3]| {
            [
                c[0] + s * (p[0] - c[0]),
                c[1] + s * (p[1] - c[1]),
                c[2] + s * (p[2] - c[2]),
            ]
        };
        match *self {
            Primitive::Sphere { centre, radius_mm } => Primitive::Sphere {
                centre: at(centre),
                radius_mm: s * radius_mm,
            },
            Primitive::Capsule {
                a,
                b,
                radius_a_mm,
                radius_b_mm,
            } => Primitive::Capsule {
                a: at(a),
                b: at(b),
                radius_a_mm: s * radius_a_mm,
                radius_b_mm: s * radius_b_mm,
            },
            Primitive::Cylinder {
                centre,
                axis,
                radius_mm,
                half_length_mm,
            } => Primitive::Cylinder {
                centre: at(centre),
                axis,
                radius_mm: s * radius_mm,
                half_length_mm: s * half_length_mm,
            },
            Primitive::Ellipsoid { centre, radii_mm } => Primitive::Ellipsoid {
                centre: at(centre),
                radii_mm: radii_mm.map(|r| s * r),
            },
            Primitive::Torus {
                centre,
                axis,
                major_radius_mm,
                minor_radius_mm,
            } => Primitive::Torus {
                centre: at(centre),
                axis,
                major_radius_mm: s * major_radius_mm,
                minor_radius_mm: s * minor_radius_mm,
            },
        }
    }
}

/// A shape: union of `add` primitives (smoothly blended), minus the union of `subtract`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeSpec {
    /// Primitives whose union is the body (at least one).
    pub add: Vec<Primitive>,
    /// Primitives carved out afterwards (e.g. the ulna's trochlear notch), sharp.
    pub subtract: Vec<Primitive>,
}
