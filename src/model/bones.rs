//! Procedural bone shapes: implicit (signed-distance-like) primitives and their combination.
//!
//! A body's outer surface (bone plus its cartilage) is the zero level set of φ(x): negative
//! inside, positive outside, |∇φ| ≈ 1 near the surface. φ is a smooth union of `add`
//! primitives minus a sharp union of `subtract` primitives, all in the body's own frame (H for
//! the humerus, F for the forearm bones). The default shapes are sized from docs/CONVENTIONS.md's
//! landmarks (elbow centre, axis, attachments, radial styloid); `docs/MODEL.md` says how.
//!
//! The primitives and shapes themselves are the model file's data ([`super::shape_spec`]); here
//! is what they mean as geometry: each primitive's implicit function and bounds, and a body's
//! compiled shape. [`Primitive`] is re-exported so that its type and its geometry are found in
//! one place.
//!
//! Only geometry lives here: no mesh, no muscles. Depends on: nalgebra and the shape specs
//! (`super::shape_spec`) only.

use nalgebra::{Point3, Vector3};

pub use super::shape_spec::Primitive;
use super::shape_spec::ShapeSpec;

// The implicit function of a file primitive: the one place the spec's numbers become geometry.

impl Primitive {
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
    pub fn new(spec: &ShapeSpec, blend_mm: f64) -> Self {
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
