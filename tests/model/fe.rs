//! The elbow on the FE engine, checked against independent answers:
//! - the condensed and the fully assembled model give the same rod forces (Guyan is exact);
//! - every solve closes its statics about the elbow axis (docs/CONVENTIONS.md; acceptance: 0.5%);
//! - support reactions balance the applied loads, forces and moments;
//! - with near-rigid bones the hinge model reproduces the closed form of a rigid forearm on a
//!   pin: F_i = k_i·r_i·M / Σ_j k_j·r_j², k_i = EA/L_path,i, and the wrist turns beyond the
//!   rigid pose by M / Σ_j k_j·r_j² (rad);
//! - a muscle that would push is switched off and the statics still close;
//! - direct solves at other loads equal the split F_g + w·F_u of the 150 N solve, and the slack
//!   set a solve records holds over the loads it says.

use elbow_effort::fem::{self, SolverOptions};
use elbow_effort::model::fe::linearity::{load_linearity, LINEARITY_TOLERANCE};
use elbow_effort::model::fe::{load_direction, ElbowFe};
use elbow_effort::model::file::JointModel;
use elbow_effort::model::{ModelFile, MuscleGroup};

/// Coarse enough for quick tests; every check here is mesh-independent by construction.
const H_MM: f64 = 6.0;

fn elbow(file: &ModelFile) -> ElbowFe {
    ElbowFe::build(file, H_MM, JointModel::Hinge).expect("the default model builds")
}

#[test]
fn condensed_and_full_solves_give_the_same_forces() {
    let file = ModelFile::default_model();
    let elbow = elbow(&file);
    let condensed = elbow.condense(SolverOptions::default()).unwrap();
    for (angle, group) in [
        (74.0, MuscleGroup::Flexors),
        (124.0, MuscleGroup::Extensors),
    ] {
        let (fast, _) = condensed.solve(angle, group, 150.0).unwrap();
        let (full, _) = elbow
            .solve_full(angle, group, 150.0, SolverOptions::default())
            .unwrap();
        for (a, b) in fast.muscles.iter().zip(&full.muscles) {
            assert_eq!(a.muscle, b.muscle);
            let rel = (a.force_n - b.force_n).abs() / b.force_n.abs().max(1.0);
            // Both are direct solves of the same equations; the bound is round-off (residuals
            // ≈ 1e-10), far below any modelling effect.
            assert!(
                rel < 1e-7,
                "{angle}° {}: condensed {} vs full {}",
                a.muscle,
                a.force_n,
                b.force_n
            );
            assert!((a.per_newton - b.per_newton).abs() < 1e-7 * b.per_newton.abs().max(1e-3));
        }
        let (ua, ub) = (fast.wrist_displacement_mm, full.wrist_displacement_mm);
        for k in 0..3 {
            assert!(
                (ua[k] - ub[k]).abs() < 1e-6 * ub[k].abs().max(1.0),
                "wrist {ua:?} vs {ub:?}"
            );
        }
    }
}

#[test]
fn every_pose_closes_its_statics_about_the_elbow_axis() {
    let file = ModelFile::default_model();
    let elbow = elbow(&file);
    let condensed = elbow.condense(SolverOptions::default()).unwrap();
    for group in MuscleGroup::ALL {
        for angle in [44.0, 84.0, 124.0, 164.0] {
            let (s, _) = condensed.solve(angle, group, 150.0).unwrap();
            let b = s.balance;
            assert!(b.relative_error() < 0.005, "{angle}° {group}: {b:?}");
            // A hinge carries no moment about its own axis.
            assert!(
                b.joint_moment_nmm.abs() < 1e-6 * b.external_moment_nmm.abs(),
                "{b:?}"
            );
        }
    }
}

#[test]
fn support_reactions_balance_the_applied_loads() {
    let file = ModelFile::default_model();
    let elbow = elbow(&file);
    let full = elbow.full_model(94.0, MuscleGroup::Flexors);
    let load = fem::LoadCase::named("combined")
        .with_gravity(file.gravity_mm_s2)
        .with_force(full.wrist, {
            let d = load_direction(MuscleGroup::Flexors) * 150.0;
            [d.x, d.y, d.z]
        });
    let mut system = fem::System::new(&full.model, SolverOptions::default()).unwrap();
    let solution = system
        .solve(&full.model, std::slice::from_ref(&load))
        .unwrap()
        .remove(0);
    let r = fem::recover::residual_forces(&full.model, &system, &load, &solution).unwrap();
    let reactions = fem::recover::support_reactions(&full.model, &system, &r);
    let origin = [0.0; 3];
    let held = fem::recover::total_reaction(&full.model, &reactions, origin);
    let applied = fem::recover::applied_resultant(&full.model, &system, &load, origin).unwrap();
    let scale: f64 = applied.force.iter().map(|f| f * f).sum::<f64>().sqrt();
    let moment_scale: f64 = applied.moment.iter().map(|m| m * m).sum::<f64>().sqrt();
    for k in 0..3 {
        assert!(
            (held.force[k] + applied.force[k]).abs() < 1e-8 * scale,
            "force {held:?} vs {applied:?}"
        );
        assert!(
            (held.moment[k] + applied.moment[k]).abs() < 1e-8 * moment_scale,
            "moment"
        );
    }
    // 2.5 kg forearm + 4.3 kg upper arm + 150 N: the applied vertical force is exactly that.
    let expected = -(150.0 + 6.8e-3 * 9810.0);
    assert!(
        (applied.force[1] - expected).abs() < 1e-9 * expected.abs(),
        "{}",
        applied.force[1]
    );
}

#[test]
fn near_rigid_bones_reproduce_the_pin_joint_closed_form() {
    let mut file = ModelFile::default_model();
    // Bones 10⁴ times stiffer: the forearm is a rigid lever on the hinge, and the only
    // compliance left is the muscles'.
    file.materials.bone.young_mpa *= 1e4;
    let elbow = elbow(&file);
    let condensed = elbow.condense(SolverOptions::default()).unwrap();
    let ea = file.rod.young_mpa * file.rod.area_mm2;
    for (angle, group) in [
        (64.0, MuscleGroup::Flexors),
        (104.0, MuscleGroup::Flexors),
        (94.0, MuscleGroup::Extensors),
    ] {
        let (s, _) = condensed.solve(angle, group, 150.0).unwrap();
        let m = s.balance.external_moment_nmm;
        let sum_kr2: f64 = s
            .muscles
            .iter()
            .map(|f| ea / f.length_mm * f.moment_arm_mm.powi(2))
            .sum();
        // The lever turns by θ = M / Σ k r² (rad, opening the elbow for a flexing M): what the
        // wrist rotation beyond the rigid pose must be when only the muscles give. Tolerance
        // 0.5%: what the stiffened bones and the 8 MPa cartilage under the hinge spiders still
        // give (measured 0.15%, 0.14%, 0.04% for the three cases at h = 6 mm).
        let rotation_deg = (m / sum_kr2).to_degrees();
        assert!(
            (s.wrist_rotation_deg - rotation_deg).abs() < 5e-3 * rotation_deg.abs(),
            "{angle}° {group}: wrist rotation {}° vs rigid-lever {rotation_deg}°",
            s.wrist_rotation_deg
        );
        for f in &s.muscles {
            let closed_form = ea / f.length_mm * f.moment_arm_mm * m / sum_kr2;
            let rel = (f.force_n - closed_form).abs() / closed_form.abs();
            assert!(
                rel < 0.01,
                "{angle}° {}: FE {} vs rigid-lever {}",
                f.muscle,
                f.force_n,
                closed_form
            );
        }
    }
}

#[test]
fn a_muscle_that_would_push_is_switched_off_and_statics_still_close() {
    // Move the brachioradialis' humerus point behind and below the elbow: its line then passes
    // under the axis (an extensor's arm) while it sits in the flexor model, so under the
    // downward load it would be compressed — a rod may not push.
    let mut file = ModelFile::default_model();
    let brd = file
        .muscles
        .iter_mut()
        .find(|m| m.id == "brachioradialis")
        .unwrap();
    brd.points[0].at = [-60.0, -330.0, 2.2];
    let elbow = elbow(&file);
    let condensed = elbow.condense(SolverOptions::default()).unwrap();
    let (s, _) = condensed.solve(94.0, MuscleGroup::Flexors, 150.0).unwrap();
    let brd = s
        .muscles
        .iter()
        .find(|m| m.muscle == elbow_effort::muscles::Muscle::Brachioradialis)
        .unwrap();
    assert!(
        brd.moment_arm_mm < 0.0,
        "an extensor's arm: {}",
        brd.moment_arm_mm
    );
    assert!(brd.slack && brd.force_n == 0.0, "{brd:?}");
    assert!(s.muscles.iter().all(|m| m.force_n >= 0.0));
    assert!(s.balance.relative_error() < 0.005, "{:?}", s.balance);
    // The full model agrees on who is slack and on the forces of the others.
    let (full, _) = elbow
        .solve_full(94.0, MuscleGroup::Flexors, 150.0, SolverOptions::default())
        .unwrap();
    for (a, b) in s.muscles.iter().zip(&full.muscles) {
        assert_eq!(a.slack, b.slack);
        assert!((a.force_n - b.force_n).abs() < 1e-6 * b.force_n.abs().max(1.0));
    }
}

#[test]
fn a_load_case_with_every_muscle_slack_is_a_clear_error() {
    // 5 N upward is less than the forearm's weight at the wrist: the triceps would have to
    // push, every one is switched off, and nothing holds the forearm about the hinge.
    let file = ModelFile::default_model();
    let elbow = elbow(&file);
    let condensed = elbow.condense(SolverOptions::default()).unwrap();
    let err = condensed
        .solve(94.0, MuscleGroup::Extensors, 5.0)
        .unwrap_err();
    assert!(err.to_string().contains("mechanism"), "{err}");
}

#[test]
fn direct_solves_at_other_loads_equal_the_linear_split() {
    // The full model solved from scratch with gravity and w together (40 and 400 N) against
    // F_g + w·F_u of the condensed 150 N solve, for every muscle.
    let file = ModelFile::default_model();
    let elbow = elbow(&file);
    let condensed = elbow.condense(SolverOptions::default()).unwrap();
    for group in MuscleGroup::ALL {
        for angle in [44.0, 144.0] {
            let worst = load_linearity(&condensed, angle, group).unwrap();
            assert!(
                worst < LINEARITY_TOLERANCE,
                "{angle}° {group}: worst relative difference {worst:e}"
            );
        }
    }
}

#[test]
fn the_recorded_slack_set_holds_over_its_loads_and_changes_outside() {
    // The triceps hold the load against the forearm's weight: below about 13 N every one of
    // them would push (effort 0, a mechanism for the FE); from there up all pull. The solve at
    // 150 N records that range, and a solve just above its lower end finds the same set.
    let file = ModelFile::default_model();
    let elbow = elbow(&file);
    let condensed = elbow.condense(SolverOptions::default()).unwrap();
    let (s, _) = condensed
        .solve(94.0, MuscleGroup::Extensors, 150.0)
        .unwrap();
    let range = s.tension_only.valid_loads;
    assert!(s.tension_only.slack.is_empty(), "{:?}", s.tension_only);
    assert_eq!(range.to_n, None);
    // Where the split force of every triceps head crosses zero, −F_g/F_u.
    for m in &s.muscles {
        let zero = -m.gravity_n / m.per_newton;
        assert!(
            (zero - range.from_n).abs() < 1e-9 * range.from_n,
            "{}: zero at {zero} N, range from {} N",
            m.muscle,
            range.from_n
        );
    }
    assert!(range.from_n > 5.0 && range.from_n < 20.0, "{range:?}");
    let (above, _) = condensed
        .solve(94.0, MuscleGroup::Extensors, range.from_n * 1.01)
        .unwrap();
    assert!(above.tension_only.slack.is_empty());
    assert!(condensed
        .solve(94.0, MuscleGroup::Extensors, range.from_n * 0.99)
        .is_err());
    // The flexors pull from no load up: the forearm's weight alone needs them.
    let (f, _) = condensed.solve(94.0, MuscleGroup::Flexors, 150.0).unwrap();
    assert_eq!(
        f.tension_only.valid_loads.from_n, 0.0,
        "{:?}",
        f.tension_only
    );
    assert_eq!(f.tension_only.sets_solved, 1);
}

#[test]
fn the_wrist_rotation_of_a_rigid_aperture_change_is_that_change() {
    use elbow_effort::model::fe::wrist_rotation_deg;
    use elbow_effort::model::pose::{flexion_rad, Kinematics};
    use nalgebra::{Point3, Vector3};
    // Independent of the formula: pose the wrist at α and at α + δ and call the difference the
    // displacement; its rotation must be δ (to O(δ), δ = 1e-6° here: 1e-6 relative is far
    // above that and far below any sign or scale error). Sliding along the axis is no rotation.
    let file = ModelFile::default_model();
    let kin = Kinematics::new(&file);
    let wrist_f = Point3::from(file.wrist_f);
    let delta = 1e-6;
    for alpha in [44.0, 94.0, 144.0] {
        let at = kin.forearm_to_world(wrist_f, flexion_rad(alpha));
        let moved = kin.forearm_to_world(wrist_f, flexion_rad(alpha + delta));
        let axis = kin.axis.into_inner();
        let r = wrist_rotation_deg(axis, kin.centre.coords, at.coords, moved - at);
        assert!((r - delta).abs() < 1e-6 * delta, "{alpha}°: {r} vs {delta}");
        let along: Vector3<f64> = axis * 5.0;
        let r = wrist_rotation_deg(axis, kin.centre.coords, at.coords, along);
        assert!(r.abs() < 1e-12, "{alpha}°: {r}");
    }
}

#[test]
fn full_and_condensed_solves_report_the_same_stresses_per_tissue() {
    let file = ModelFile::default_model();
    let elbow = elbow(&file);
    let mut condensed = elbow.condense(SolverOptions::default()).unwrap();
    let (_, pose) = condensed
        .solve(94.0, MuscleGroup::Extensors, 150.0)
        .unwrap();
    let fast = condensed.recover_stresses(&[pose]).unwrap().remove(0);
    let (_, full_pose) = elbow
        .solve_full(
            94.0,
            MuscleGroup::Extensors,
            150.0,
            SolverOptions::default(),
        )
        .unwrap();
    let full = elbow.full_pose_stresses(&full_pose);
    // Same bodies and tissues, same peaks, same set of elements away from the spiders (both
    // measure from each segment's own spiders). Tolerance: the two direct solves' round-off
    // (forces agree to 1e-7), on the scale of the largest stress.
    let scale = full.iter().map(|s| s.max_von_mises_mpa).fold(0.0, f64::max);
    assert_eq!(
        full.len(),
        6,
        "humerus, ulna, radius × bone, cartilage: {full:?}"
    );
    for (a, b) in fast.iter().zip(&full) {
        assert_eq!((&a.body, a.tissue), (&b.body, b.tissue));
        assert!(
            (a.max_von_mises_mpa - b.max_von_mises_mpa).abs() < 1e-6 * scale,
            "{a:?} vs {b:?}"
        );
        match (
            a.max_von_mises_away_from_spiders_mpa,
            b.max_von_mises_away_from_spiders_mpa,
        ) {
            (Some(x), Some(y)) => assert!((x - y).abs() < 1e-6 * scale, "{a:?} vs {b:?}"),
            (None, None) => {}
            _ => panic!("{a:?} vs {b:?}"),
        }
    }
}
