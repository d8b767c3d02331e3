//! The geometrically nonlinear re-solve of the elbow (`model::fe::nonlinear`), on the real
//! model at a coarse mesh:
//! - a small load (gravity and the wrist load scaled by 1e-6) gives the linear solve's muscle
//!   forces: the nonlinear terms are of relative order of the rotations, ~1e-6 here;
//! - at the paper's 150 N Newton converges quadratically on the assembled elbow.

use elbow_effort::fem::nonlinear::{NonlinearOptions, NonlinearSolver};
use elbow_effort::fem::{LoadCase, SolverOptions};
use elbow_effort::model::fe::{load_direction, ElbowFe};
use elbow_effort::model::file::JointModel;
use elbow_effort::model::{ModelFile, MuscleGroup};

/// Coarse enough for quick tests; both checks hold at any mesh.
const H_MM: f64 = 8.0;

#[test]
fn a_small_load_gives_the_linear_muscle_forces() {
    // Forces ~1e-4 N; they must agree to 1e-5 of the largest (the nonlinear part is ~1e-6 of
    // it, the Newton tolerance 1e-10).
    let mut file = ModelFile::default_model();
    for g in &mut file.gravity_mm_s2 {
        *g *= 1e-6;
    }
    let elbow = ElbowFe::build(&file, H_MM, JointModel::Hinge).unwrap();
    let load = 150e-6;
    let (nl, lin, _) = elbow
        .solve_full_nonlinear(
            94.0,
            MuscleGroup::Flexors,
            load,
            SolverOptions::default(),
            NonlinearOptions::default(),
        )
        .unwrap();
    let largest = lin
        .muscles
        .iter()
        .fold(0.0_f64, |a, m| a.max(m.force_n.abs()));
    assert!(largest > 0.0);
    for (a, b) in nl.muscles.iter().zip(&lin.muscles) {
        assert_eq!(a.slack, b.slack, "{:?}", a.muscle);
        assert!(
            (a.force_n - b.force_n).abs() <= 1e-5 * largest,
            "{:?}: nonlinear {:e} N, linear {:e} N",
            a.muscle,
            a.force_n,
            b.force_n
        );
    }
}

#[test]
fn newton_converges_quadratically_on_the_elbow() {
    // The flexor pose at 94° under gravity and 150 N, ramped in 4 increments: the last step of
    // each increment still above the round-off floor (measured ≈ 1e-10 on this model, so
    // r_{k+1} ≥ 1e-8 counts) starts at r_k ≤ 1e-2 and squares the residual within C = 10.
    let file = ModelFile::default_model();
    let elbow = ElbowFe::build(&file, H_MM, JointModel::Hinge).unwrap();
    let group = MuscleGroup::Flexors;
    let full = elbow.full_model(94.0, group);
    let mut s = NonlinearSolver::new(
        &full.model,
        SolverOptions::default(),
        NonlinearOptions::default(),
    )
    .unwrap();
    let d = load_direction(group) * 150.0;
    let load = LoadCase::named("gravity and 150 N")
        .with_gravity(file.gravity_mm_s2)
        .with_force(full.wrist, [d.x, d.y, d.z]);
    let sol = s.solve(&load).unwrap();
    eprintln!("{:?}", sol.increments);
    for inc in &sol.increments {
        let last = inc
            .residuals
            .windows(2)
            .filter(|w| w[1] >= 1e-8)
            .last()
            .unwrap_or_else(|| panic!("no step above the floor: {:?}", inc.residuals));
        let c = last[1] / (last[0] * last[0]);
        assert!(
            last[0] <= 1e-2 && c <= 10.0,
            "r_k = {:e} → r_k+1 = {:e}: ratio {c:e} ({:?})",
            last[0],
            last[1],
            inc.residuals
        );
    }
}
