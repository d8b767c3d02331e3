//! Shortest path of a muscle segment over a cylinder (the obstacle-set method of Garner & Pandy,
//! Comput. Methods Biomech. Biomed. Eng. 3:1–30, 2000, single-cylinder case).
//!
//! Method. In cylinder coordinates (e1, e2 ⟂ axis n, z along n) project both ends P and S on
//! the plane normal to the axis. If the projected segment stays outside the circle of radius r,
//! or passes it beyond the cylinder's length, or an end lies inside the cylinder, the path is
//! straight. Otherwise the path leaves P along a tangent, follows the circle and leaves it along
//! the tangent through S. Of the two ways round the circle the shorter is taken (it is the side
//! the straight segment cuts less deeply, so the path changes continuously with the pose).
//! The tangent planes and the cylinder form a developable surface; unrolled, the shortest path
//! on it is a straight line, so z varies linearly with the planar arclength and the length is
//! exactly L = √(L_planar² + Δz²), with L_planar = √(|P′|² − r²) + r·Δφ + √(|S′|² − r²).
//!
//! Derivative. The wrapped path is a geodesic, so moving its end S by dS changes its length by
//! û·dS to first order, û the unit tangent at S (from the last tangent point T2 to S): the
//! motion of the tangent points contributes nothing (envelope theorem). The moment arm is
//! therefore that of the segment T2 → S, which is also the rod's line of action.
//!
//! Depends on: nothing in the crate (nalgebra only).

use nalgebra::{Point3, Unit, Vector3};

/// A cylinder in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapCylinder {
    /// Centre (mid-length on the axis).
    pub centre: Point3<f64>,
    /// Unit axis.
    pub axis: Unit<Vector3<f64>>,
    /// Radius, mm.
    pub radius: f64,
    /// Half of the length, mm.
    pub half_length: f64,
}

/// Which way round the axis the wrapped arc runs (seen with the axis pointing at the viewer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapSide {
    /// Counter-clockwise about +axis from P to S.
    Positive,
    /// Clockwise about +axis from P to S.
    Negative,
}

/// The wrapped part of a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrapped {
    /// Tangent point where the path from P meets the cylinder.
    pub t1: Point3<f64>,
    /// Tangent point where the path leaves the cylinder towards S.
    pub t2: Point3<f64>,
    /// Angle swept on the cylinder, rad (≥ 0).
    pub arc_angle: f64,
    /// Length of the helical arc T1 → T2, mm.
    pub arc_length: f64,
    /// Way round the axis.
    pub side: WrapSide,
    /// Whether both tangent points lie within the cylinder's length.
    pub within_length: bool,
}

/// The path P → S over a cylinder: straight or wrapped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapPath {
    /// Total length P → S, mm.
    pub length: f64,
    /// The wrap, if the straight segment would cut the cylinder.
    pub wrapped: Option<Wrapped>,
}

impl WrapPath {
    /// The point where the path last leaves P's body: T2 if wrapped, else P.
    pub fn last_fixed_point(&self, p: Point3<f64>) -> Point3<f64> {
        self.wrapped.map_or(p, |w| w.t2)
    }
}

impl WrapCylinder {
    fn basis(&self) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let n = self.axis.into_inner();
        // Any vector not parallel to n seeds the in-plane basis.
        let seed = if n.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = n.cross(&seed).normalize();
        let e2 = n.cross(&e1);
        (e1, e2, n)
    }

    /// Shortest path from `p` to `s` that does not enter the cylinder.
    pub fn path(&self, p: Point3<f64>, s: Point3<f64>) -> WrapPath {
        let straight = WrapPath {
            length: (s - p).norm(),
            wrapped: None,
        };
        let (e1, e2, n) = self.basis();
        let local = |q: Point3<f64>| {
            let d = q - self.centre;
            (d.dot(&e1), d.dot(&e2), d.dot(&n))
        };
        let (px, py, pz) = local(p);
        let (sx, sy, sz) = local(s);
        let r = self.radius;
        let dp = px.hypot(py);
        let ds = sx.hypot(sy);
        if dp <= r || ds <= r {
            // An end inside the cylinder: no tangent exists; the obstacle-set method does not
            // wrap (OpenSim does the same).
            return straight;
        }
        // Closest approach of the projected segment to the axis.
        let (dx, dy) = (sx - px, sy - py);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (-(px * dx + py * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (mx, my) = (px + t * dx, py + t * dy);
        let z_at = pz + t * (sz - pz);
        if mx.hypot(my) >= r || z_at.abs() > self.half_length {
            return straight;
        }
        let (phi_p, phi_s) = (py.atan2(px), sy.atan2(sx));
        let (beta_p, beta_s) = ((r / dp).acos(), (r / ds).acos());
        let (l1, l2) = ((dp * dp - r * r).sqrt(), (ds * ds - r * r).sqrt());
        let tau = std::f64::consts::TAU;
        // Counter-clockwise: arrive at φp + βp, leave at φs − βs; clockwise mirrored.
        let ccw = ((phi_s - beta_s) - (phi_p + beta_p)).rem_euclid(tau);
        let cw = ((phi_p - beta_p) - (phi_s + beta_s)).rem_euclid(tau);
        let (side, arc_angle, psi1, psi2) = if ccw <= cw {
            (WrapSide::Positive, ccw, phi_p + beta_p, phi_s - beta_s)
        } else {
            (WrapSide::Negative, cw, phi_p - beta_p, phi_s + beta_s)
        };
        let planar = l1 + r * arc_angle + l2;
        let dz = sz - pz;
        let z1 = pz + dz * l1 / planar;
        let z2 = pz + dz * (l1 + r * arc_angle) / planar;
        let at =
            |psi: f64, z: f64| self.centre + e1 * (r * psi.cos()) + e2 * (r * psi.sin()) + n * z;
        let length = planar.hypot(dz);
        let arc_length = (r * arc_angle).hypot(dz * r * arc_angle / planar);
        WrapPath {
            length,
            wrapped: Some(Wrapped {
                t1: at(psi1, z1),
                t2: at(psi2, z2),
                arc_angle,
                arc_length,
                side,
                within_length: z1.abs() <= self.half_length && z2.abs() <= self.half_length,
            }),
        }
    }

    /// Points along the helical arc of a wrap (for drawing), `n ≥ 2` of them from T1 to T2.
    pub fn arc_points(&self, w: &Wrapped, n: usize) -> Vec<Point3<f64>> {
        let (e1, e2, axis) = self.basis();
        let local = |q: Point3<f64>| {
            let d = q - self.centre;
            (d.dot(&e2).atan2(d.dot(&e1)), d.dot(&axis))
        };
        let (psi1, z1) = local(w.t1);
        let (_, z2) = local(w.t2);
        let sign = match w.side {
            WrapSide::Positive => 1.0,
            WrapSide::Negative => -1.0,
        };
        let n = n.max(2);
        (0..n)
            .map(|i| {
                let f = i as f64 / (n - 1) as f64;
                let psi = psi1 + sign * w.arc_angle * f;
                let z = z1 + (z2 - z1) * f;
                self.centre
                    + e1 * (self.radius * psi.cos())
                    + e2 * (self.radius * psi.sin())
                    + axis * z
            })
            .collect()
    }
}
