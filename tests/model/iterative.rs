//! The elbow solved by the iterative method (PCG, two-level p-multigrid) against the direct
//! Cholesky solve of the same assembled pose: the muscle forces agree to 1e-6 relative (the
//! issue's acceptance), for the hinge joint and for the cartilage ties. PCG stops at a relative
//! residual of 1e-10 (the default); the force error is bounded by κ·1e-10 in energy terms and
//! is far below the 1e-6 asked.

use elbow_effort::model::fe::{ElbowFe, PoseSolution};
use elbow_effort::model::file::JointModel;
use elbow_effort::model::{ModelFile, MuscleGroup};
use elbow_effort::sweep::Solver;

/// Coarse enough for quick tests (the h-independence is tests/fem/iterative.rs' subject).
const H_MM: f64 = 8.0;

fn compare(joint: JointModel, angle: f64, group: MuscleGroup) {
    let file = ModelFile::default_model();
    let elbow = ElbowFe::build(&file, H_MM, joint).expect("the default model builds");
    let (direct, _) = elbow
        .solve_full(angle, group, 150.0, Solver::Direct.options())
        .unwrap();
    let (iterative, _) = elbow
        .solve_full(angle, group, 150.0, Solver::Iterative.options())
        .unwrap();
    eprintln!(
        "{joint:?} {angle}°: residual direct {:.2e}, iterative {:.2e}",
        direct.relative_residual, iterative.relative_residual
    );
    // The direct solve's own residual is the round-off floor of this system (≈ 1e-8 here: five
    // decades of stiffness between cartilage, bone and rods); PCG with its refinements on the
    // true residual gets within a decade of it.
    assert!(
        iterative.relative_residual <= 10.0 * direct.relative_residual.max(1e-10),
        "iterative {:.2e} vs direct {:.2e}",
        iterative.relative_residual,
        direct.relative_residual
    );
    assert_forces_agree(&iterative, &direct, &format!("{joint:?} {angle}°"));
}

/// Every muscle force of `iterative` within 1e-6 of the pose's largest force in `direct` (a
/// slack muscle's zero is so compared in newtons, not relative to itself), the same muscles
/// slack.
fn assert_forces_agree(iterative: &PoseSolution, direct: &PoseSolution, pose: &str) {
    let largest = direct
        .muscles
        .iter()
        .map(|m| m.force_n.abs())
        .fold(0.0, f64::max);
    assert!(largest > 1.0, "a loaded pose: {largest} N");
    for (a, b) in iterative.muscles.iter().zip(&direct.muscles) {
        assert_eq!(a.muscle, b.muscle);
        let rel = (a.force_n - b.force_n).abs() / largest;
        assert!(
            rel <= 1e-6,
            "{pose} {}: iterative {} N vs direct {} N ({rel:.1e} of the largest)",
            a.muscle,
            a.force_n,
            b.force_n
        );
    }
    assert_eq!(iterative.tension_only.slack, direct.tension_only.slack);
}

#[test]
fn hinge_forces_equal_the_direct_solve_to_1e_6() {
    compare(JointModel::Hinge, 94.0, MuscleGroup::Flexors);
    compare(JointModel::Hinge, 134.0, MuscleGroup::Extensors);
}

#[test]
fn cartilage_tie_forces_equal_the_direct_solve_to_1e_6() {
    compare(JointModel::CartilageTies, 94.0, MuscleGroup::Flexors);
}

#[test]
fn condensed_hinge_forces_equal_the_direct_condensation_to_1e_6() {
    // The sweep's hinge path: both segments condensed by PCG (block solves of all their
    // retained columns), then each pose a dense solve. The direct condensation is the reference.
    let file = ModelFile::default_model();
    let elbow = ElbowFe::build(&file, H_MM, JointModel::Hinge).expect("the default model builds");
    let direct = elbow.condense(Solver::Direct.options()).unwrap();
    let iterative = elbow.condense(Solver::Iterative.options()).unwrap();
    for (angle, group) in [
        (94.0, MuscleGroup::Flexors),
        (134.0, MuscleGroup::Extensors),
    ] {
        let (d, _) = direct.solve(angle, group, 150.0).unwrap();
        let (i, _) = iterative.solve(angle, group, 150.0).unwrap();
        assert_forces_agree(&i, &d, &format!("condensed {angle}°"));
    }
}
