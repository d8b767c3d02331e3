//! Procedural bone shapes: implicit (signed-distance-like) primitives and their combination.
//!
//! A body's outer surface (bone plus its cartilage) is the zero level set of φ(x): negative
//! inside, positive outside, |∇φ| ≈ 1 near the surface. φ is a smooth union of `add`
//! primitives minus a sharp union of `subtract` primitives, all in the body's own frame (H for
//! the humerus, F for the forearm bones). The default shapes are sized from docs/CONVENTIONS.md's
//! landmarks (elbow centre, axis, attachments, radial styloid); `docs/MODEL.md` says how.
//!
//! Only geometry lives here: no mesh, no muscles. Depends on nalgebra and serde only.

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::error::ModelError;
use super::file::{finite3, positive, unit3};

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

    /// The implicit function at `p`: < 0 inside, > 0 outside, ≈ distance near the surface.
    pub fn sdf(&self, p: Point3<f64>) -> f64 {
        match self {
            Primitive::Sphere { centre, radius_mm } => {
                (p - Point3::from(*centre)).norm() - radius_mm
            }
            Primitive::Capsule {
                a,
                b,
                radius_a_mm,
                radius_b_mm,
            } => {
                let (a, b) = (Point3::from(*a), Point3::from(*b));
                let ab = b - a;
                let len2 = ab.norm_squared();
                let t = if len2 > 0.0 {
                    ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (p - (a + ab * t)).norm() - (radius_a_mm + t * (radius_b_mm - radius_a_mm))
            }
            Primitive::Cylinder {
                centre,
                axis,
                radius_mm,
                half_length_mm,
            } => {
                let n = Vector3::from(*axis).normalize();
                let d = p - Point3::from(*centre);
                let z = d.dot(&n);
                let dr = (d - n * z).norm() - radius_mm;
                let dz = z.abs() - half_length_mm;
                dr.max(dz).min(0.0) + dr.max(0.0).hypot(dz.max(0.0))
            }
            Primitive::Ellipsoid { centre, radii_mm } => {
                let d = p - Point3::from(*centre);
                let r = Vector3::from(*radii_mm);
                let k0 = d.component_div(&r).norm();
                let k1 = d.component_div(&r.component_mul(&r)).norm();
                if k1 > 0.0 {
                    k0 * (k0 - 1.0) / k1
                } else {
                    -r.min()
                }
            }
            Primitive::Torus {
                centre,
                axis,
                major_radius_mm,
                minor_radius_mm,
            } => {
                let n = Vector3::from(*axis).normalize();
                let d = p - Point3::from(*centre);
                let z = d.dot(&n);
                let rho = (d - n * z).norm();
                (rho - major_radius_mm).hypot(z) - minor_radius_mm
            }
        }
    }

    /// An axis-aligned box that contains the primitive: (min, max).
    pub fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        let ball = |c: [f64; 3], r: f64| {
            let c = Point3::from(c);
            let e = Vector3::repeat(r);
            (c - e, c + e)
        };
        match self {
            Primitive::Sphere { centre, radius_mm } => ball(*centre, *radius_mm),
            Primitive::Capsule {
                a,
                b,
                radius_a_mm,
                radius_b_mm,
            } => {
                let (a0, a1) = ball(*a, *radius_a_mm);
                let (b0, b1) = ball(*b, *radius_b_mm);
                (a0.inf(&b0), a1.sup(&b1))
            }
            Primitive::Cylinder {
                centre,
                radius_mm,
                half_length_mm,
                ..
            } => ball(*centre, radius_mm.hypot(*half_length_mm)),
            Primitive::Ellipsoid { centre, radii_mm } => {
                let c = Point3::from(*centre);
                let r = Vector3::from(*radii_mm);
                (c - r, c + r)
            }
            Primitive::Torus {
                centre,
                major_radius_mm,
                minor_radius_mm,
                ..
            } => ball(*centre, major_radius_mm + minor_radius_mm),
        }
    }
}

/// Polynomial smooth minimum (Quílez): equals `min(a, b)` when |a − b| ≥ k and blends the two
/// surfaces with a fillet of about k/4 otherwise. k = 0 gives the sharp union.
pub fn smooth_min(a: f64, b: f64, k: f64) -> f64 {
    if k <= 0.0 {
        return a.min(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// A compiled body shape: φ = smooth-union(add) minus union(subtract).
#[derive(Debug, Clone)]
pub struct BodyShape {
    add: Vec<Primitive>,
    subtract: Vec<Primitive>,
    blend_mm: f64,
}

impl BodyShape {
    /// Compiles a shape spec.
    pub fn new(spec: &super::file::ShapeSpec, blend_mm: f64) -> Self {
        Self {
            add: spec.add.clone(),
            subtract: spec.subtract.clone(),
            blend_mm,
        }
    }

    /// The implicit function of the body at `p` (body frame): < 0 inside.
    pub fn sdf(&self, p: Point3<f64>) -> f64 {
        let mut phi = f64::INFINITY;
        for prim in &self.add {
            phi = smooth_min(phi, prim.sdf(p), self.blend_mm);
        }
        // Carved features (the trochlear notch, the radial fovea) stay sharp: their surface is
        // the joint surface and must be exactly where the spec puts it.
        for prim in &self.subtract {
            phi = phi.max(-prim.sdf(p));
        }
        phi
    }

    /// An axis-aligned box containing the body (union of the `add` bounds), body frame.
    pub fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        let mut lo = Point3::from([f64::INFINITY; 3]);
        let mut hi = Point3::from([f64::NEG_INFINITY; 3]);
        for p in &self.add {
            let (a, b) = p.bounds();
            lo = lo.inf(&a);
            hi = hi.sup(&b);
        }
        (lo, hi)
    }
}

/// φ of a union of region primitives (sharp), used for cartilage regions.
pub fn union_sdf(prims: &[Primitive], p: Point3<f64>) -> f64 {
    prims.iter().map(|q| q.sdf(p)).fold(f64::INFINITY, f64::min)
}

impl Primitive {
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
