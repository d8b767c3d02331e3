//! Frames and posing: rigid rotation about the elbow axis, the aperture ↔ flexion convention
//! and the direction of flexion (the wrist comes forward).

use elbow_effort::model::pose::{aperture_deg, flexion_rad};
use elbow_effort::model::{ElbowMeshes, Kinematics, ModelFile};
use nalgebra::{Point3, Vector3};

fn kin() -> (ModelFile, Kinematics) {
    let m = ModelFile::default_model();
    let k = Kinematics::new(&m);
    (m, k)
}

#[test]
fn aperture_and_flexion_convert_both_ways() {
    assert_eq!(flexion_rad(180.0), 0.0);
    assert!((flexion_rad(90.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    for a in [44.0, 90.0, 137.5, 164.0] {
        assert!((aperture_deg(flexion_rad(a)) - a).abs() < 1e-12);
    }
}

#[test]
fn wrist_is_253_8_mm_from_the_elbow_centre_at_every_angle() {
    let (m, k) = kin();
    for a in [44.0, 90.0, 180.0] {
        let w = k.to_world(
            elbow_effort::model::file::Frame::F,
            m.wrist_f,
            flexion_rad(a),
        );
        assert!(
            ((w - k.centre).norm() - 253.8).abs() < 0.05,
            "{}",
            (w - k.centre).norm()
        );
    }
}

#[test]
fn full_extension_is_the_identity_and_the_forearm_frame_sits_at_the_elbow() {
    let (m, k) = kin();
    let w = k.forearm_to_world(Point3::from(m.wrist_f), 0.0);
    let expected = k.centre + Vector3::from(m.wrist_f);
    assert!((w - expected).norm() < 1e-12);
    assert!((k.forearm_to_world(Point3::origin(), 1.3) - k.centre).norm() < 1e-12);
}

#[test]
fn flexion_brings_the_wrist_forward_to_elbow_height_at_90_degrees() {
    let (m, k) = kin();
    let w = k.forearm_to_world(Point3::from(m.wrist_f), flexion_rad(90.0)) - k.centre;
    // Anterior (+x) by most of the forearm length, roughly at the elbow's height.
    assert!(w.x > 230.0, "wrist x offset {}", w.x);
    assert!(w.y.abs() < 10.0, "wrist y offset {}", w.y);
    // Hanging (extended) the wrist is below the elbow.
    let hang = k.forearm_to_world(Point3::from(m.wrist_f), 0.0) - k.centre;
    assert!(hang.y < -230.0);
    // At 44° (strongly flexed) the wrist is above the elbow.
    let up = k.forearm_to_world(Point3::from(m.wrist_f), flexion_rad(44.0)) - k.centre;
    assert!(up.y > 150.0, "{}", up.y);
}

#[test]
fn points_on_the_axis_do_not_move_and_inverse_undoes_posing() {
    let (_, k) = kin();
    let on_axis = Point3::from(k.axis.into_inner() * 17.0);
    let p = Point3::new(-21.9, 10.5, -0.8);
    for a in [44.0, 100.0, 164.0] {
        let th = flexion_rad(a);
        let w = k.forearm_to_world(on_axis, th);
        assert!((w - (k.centre + on_axis.coords)).norm() < 1e-12);
        let back = k.world_to_forearm(k.forearm_to_world(p, th), th);
        assert!((back - p).norm() < 1e-12);
    }
}

#[test]
fn posing_preserves_distances_within_the_forearm_mesh() {
    let (m, _) = kin();
    let e = ElbowMeshes::build(&m, 4.0).unwrap();
    let rest = &e.forearm.mesh.nodes;
    let n = rest.len();
    for a in [44.0, 94.0, 164.0] {
        let posed = e.posed_forearm_nodes(a);
        // Pairs spread over the whole mesh (a stride through the node list).
        for i in (0..n).step_by(97) {
            for j in (i % 13..n).step_by(1009) {
                let d0 = (Vector3::from(rest[i]) - Vector3::from(rest[j])).norm();
                let d1 = (Vector3::from(posed[i]) - Vector3::from(posed[j])).norm();
                assert!((d0 - d1).abs() < 1e-9, "{i}-{j}: {d0} vs {d1}");
            }
        }
        // And the distance of every node to the elbow axis is unchanged.
        let (c, ax) = (Kinematics::new(&m).centre, Kinematics::new(&m).axis);
        for i in (0..n).step_by(31) {
            let r0 = Vector3::from(rest[i]).cross(&ax).norm();
            let r1 = (Vector3::from(posed[i]) - c.coords).cross(&ax).norm();
            assert!((r0 - r1).abs() < 1e-9);
        }
    }
}
