//! Muscle paths: the cylinder wrap is the shortest path, the analytic moment arm equals the
//! numerical dL/dα and the moment of a unit force about the elbow axis, signs follow OpenSim.

use elbow_effort::model::file::Frame;
use elbow_effort::model::muscle::wrap_cylinder;
use elbow_effort::model::pose::flexion_rad;
use elbow_effort::model::wrap::WrapCylinder;
use elbow_effort::model::{Kinematics, ModelFile, Muscle, MuscleGroup, MuscleSet};
use nalgebra::{Point3, Unit, Vector3};

fn sweep_and_more() -> Vec<f64> {
    let mut a: Vec<f64> = (0..13).map(|i| 44.0 + 10.0 * i as f64).collect();
    a.extend([47.3, 90.0, 139.9, 171.0, 178.0]);
    a
}

fn unit_z_cylinder() -> WrapCylinder {
    WrapCylinder {
        centre: Point3::origin(),
        axis: Unit::new_normalize(Vector3::z()),
        radius: 1.0,
        half_length: 10.0,
    }
}

#[test]
fn wrap_matches_the_closed_form_of_a_symmetric_case() {
    // P and S at distance d = 2 on opposite sides, 2 apart along the axis:
    // planar = 2√(d² − r²) + r(π − 2 acos(r/d)), L = √(planar² + Δz²).
    let c = unit_z_cylinder();
    let p = Point3::new(-2.0, 0.0, -1.0);
    let s = Point3::new(2.0, 0.0, 1.0);
    let w = c.path(p, s);
    let planar = 2.0 * 3f64.sqrt() + (std::f64::consts::PI - 2.0 * (0.5f64).acos());
    assert!((w.length - planar.hypot(2.0)).abs() < 1e-12, "{}", w.length);
    let wr = w.wrapped.unwrap();
    for t in [wr.t1, wr.t2] {
        assert!((t.x.hypot(t.y) - 1.0).abs() < 1e-12);
    }
    // z grows linearly with the planar arclength: z(T1) = −1 + 2·√3/planar.
    assert!((wr.t1.z - (-1.0 + 2.0 * 3f64.sqrt() / planar)).abs() < 1e-12);
    assert!((wr.t2.z + wr.t1.z).abs() < 1e-12, "symmetric");
}

#[test]
fn straight_segment_clear_of_the_cylinder_does_not_wrap() {
    let c = unit_z_cylinder();
    let w = c.path(Point3::new(-2.0, 1.5, 0.0), Point3::new(2.0, 1.2, 0.3));
    assert!(w.wrapped.is_none());
    assert!((w.length - Vector3::new(4.0f64, -0.3, 0.3).norm()).abs() < 1e-12);
    // Beyond the cylinder's length: no wrap either.
    let w = c.path(Point3::new(-2.0, 0.0, 12.0), Point3::new(2.0, 0.0, 12.0));
    assert!(w.wrapped.is_none());
}

/// Length of P → T1 → helix → T2 → S for tangent points given in cylinder coordinates.
fn trial_length(
    c: &WrapCylinder,
    p: Point3<f64>,
    s: Point3<f64>,
    t1: (f64, f64),
    t2: (f64, f64),
) -> f64 {
    let at = |(psi, z): (f64, f64)| Point3::new(psi.cos(), psi.sin(), z) * c.radius;
    let helix = (c.radius * (t2.0 - t1.0)).hypot(t2.1 - t1.1);
    (at(t1) - p).norm() + helix + (s - at(t2)).norm()
}

#[test]
fn wrapped_path_is_the_shortest_over_perturbed_tangent_points() {
    let c = unit_z_cylinder();
    let p = Point3::new(-3.0, 0.4, -0.7);
    let s = Point3::new(1.8, 0.9, 1.6);
    let w = c.path(p, s);
    let wr = w.wrapped.expect("this segment cuts the cylinder");
    let loc = |t: Point3<f64>| (t.y.atan2(t.x), t.z);
    let a = loc(wr.t1);
    let mut b = loc(wr.t2);
    // Unwrap T2's angle so that the helix sweeps exactly the wrap's arc (either way round).
    let tau = std::f64::consts::TAU;
    b.0 = [b.0 - tau, b.0, b.0 + tau]
        .into_iter()
        .min_by(|x, y| {
            ((x - a.0).abs() - wr.arc_angle)
                .abs()
                .total_cmp(&((y - a.0).abs() - wr.arc_angle).abs())
        })
        .unwrap();
    let best = trial_length(&c, p, s, a, b);
    assert!((best - w.length).abs() < 1e-9, "{best} vs {}", w.length);
    for k in 0..200 {
        let e = 1e-3 * ((k % 7) as f64 - 3.0);
        let f = 1e-3 * ((k % 5) as f64 - 2.0);
        let g = 1e-3 * ((k % 3) as f64 - 1.0);
        let trial = trial_length(&c, p, s, (a.0 + e, a.1 + g), (b.0 + f, b.1 - e));
        assert!(trial >= w.length - 1e-12, "perturbation {k} is shorter");
    }
}

#[test]
fn moment_arm_equals_central_difference_of_length() {
    let m = ModelFile::default_model();
    let set = MuscleSet::new(&m);
    let d_rad: f64 = 1e-5;
    let d_deg = d_rad.to_degrees();
    for id in Muscle::ALL {
        for a in sweep_and_more() {
            let r = set.path(id, a).unwrap().moment_arm_mm;
            let l = |x: f64| set.length_at(id, x).unwrap();
            let numeric = (l(a + d_deg) - l(a - d_deg)) / (2.0 * d_rad);
            assert!(
                (r - numeric).abs() < 1e-6,
                "{id:?} at {a}°: {r} vs {numeric}"
            );
        }
    }
}

#[test]
fn straight_moment_arm_is_the_moment_of_a_unit_force_about_the_axis() {
    let m = ModelFile::default_model();
    let set = MuscleSet::new(&m);
    let k = Kinematics::new(&m);
    let e = k.axis.into_inner();
    let mut checked = 0;
    for spec in &m.muscles {
        let id = Muscle::from_id(&spec.id).unwrap();
        let p_fixed = {
            let q = &spec.points[spec.points.len() - 2];
            k.to_world(q.frame, q.at, 0.0)
        };
        let ins = spec.points.last().unwrap();
        assert_eq!(ins.frame, Frame::F);
        for a in sweep_and_more() {
            let path = set.path(id, a).unwrap();
            if path.wrap.is_some() {
                continue;
            }
            let p = k.to_world(Frame::F, ins.at, flexion_rad(a));
            let d = (p_fixed - p).normalize();
            let independent = (e.cross(&(p - k.centre))).dot(&d).abs();
            assert!(
                (path.moment_arm_mm.abs() - independent).abs() < 1e-6,
                "{id:?} at {a}°: {} vs {independent}",
                path.moment_arm_mm
            );
            checked += 1;
        }
    }
    assert!(checked > 60, "{checked}");
}

#[test]
fn flexors_have_positive_and_extensors_negative_moment_arms_over_the_sweep() {
    let m = ModelFile::default_model();
    let set = MuscleSet::new(&m);
    for &a in &m.sweep.angles_deg {
        for p in set.paths(a) {
            match p.id.group() {
                MuscleGroup::Flexors => assert!(p.moment_arm_mm > 0.0, "{:?} {a}", p.id),
                MuscleGroup::Extensors => assert!(p.moment_arm_mm < 0.0, "{:?} {a}", p.id),
            }
        }
    }
    // Consistently, flexors lengthen and extensors shorten as the elbow opens.
    let l = |id, a| set.length_at(id, a).unwrap();
    assert!(l(Muscle::LongBiceps, 164.0) > l(Muscle::LongBiceps, 44.0) + 50.0);
    assert!(l(Muscle::LateralTriceps, 164.0) < l(Muscle::LateralTriceps, 44.0) - 30.0);
}

#[test]
fn wraps_lie_on_the_cylinder_within_its_length_and_never_cut_it() {
    let m = ModelFile::default_model();
    let set = MuscleSet::new(&m);
    let cyl = wrap_cylinder(&m);
    let n = cyl.axis.into_inner();
    let radial = |q: Point3<f64>| {
        let d = q - cyl.centre;
        (d - n * d.dot(&n)).norm()
    };
    let mut wraps = 0;
    for a in (44..=180).map(f64::from) {
        for p in set.paths(a) {
            let Some(w) = p.wrap else { continue };
            wraps += 1;
            assert!(w.within_length, "{:?} at {a}°", p.id);
            assert!((radial(w.t1) - cyl.radius).abs() < 1e-9);
            assert!((radial(w.t2) - cyl.radius).abs() < 1e-9);
            assert_eq!(
                p.line_from, w.t2,
                "the rod starts where the path leaves the cylinder"
            );
            // The straight pieces stay outside the cylinder.
            let k = p.points.len();
            for (a0, b0) in [(p.points[k - 4], w.t1), (w.t2, p.points[k - 1])] {
                for i in 0..=50 {
                    let q = a0 + (b0 - a0) * (i as f64 / 50.0);
                    assert!(radial(q) >= cyl.radius - 1e-9);
                }
            }
            let arc = cyl.arc_points(&w, 9);
            assert!((arc[0] - w.t1).norm() < 1e-9 && (arc[8] - w.t2).norm() < 1e-9);
        }
    }
    // Triceps wrap when flexed, the brachialis when extended (docs/CONVENTIONS.md).
    assert!(set
        .path(Muscle::LateralTriceps, 44.0)
        .unwrap()
        .wrap
        .is_some());
    assert!(set
        .path(Muscle::LateralTriceps, 164.0)
        .unwrap()
        .wrap
        .is_none());
    assert!(set.path(Muscle::Brachialis, 164.0).unwrap().wrap.is_some());
    assert!(set.path(Muscle::Brachialis, 44.0).unwrap().wrap.is_none());
    assert!(wraps > 100);
}

#[test]
fn length_is_continuous_through_wrap_onset() {
    let m = ModelFile::default_model();
    let set = MuscleSet::new(&m);
    let step = 0.01;
    for id in [Muscle::Brachialis, Muscle::MedialTriceps] {
        let mut prev = set.path(id, 44.0).unwrap();
        let mut onsets = 0;
        let mut a = 44.0 + step;
        while a <= 180.0 {
            let cur = set.path(id, a).unwrap();
            let bound =
                1.01 * prev.moment_arm_mm.abs().max(cur.moment_arm_mm.abs()) * step.to_radians();
            assert!(
                (cur.length_mm - prev.length_mm).abs() <= bound + 1e-9,
                "{id:?} at {a}°"
            );
            assert!(
                (cur.moment_arm_mm - prev.moment_arm_mm).abs() < 0.05,
                "{id:?} r jumps at {a}°"
            );
            if cur.wrap.is_some() != prev.wrap.is_some() {
                onsets += 1;
            }
            prev = cur;
            a += step;
        }
        assert_eq!(onsets, 1, "{id:?}");
    }
}
