//! The geometrically nonlinear re-solve of the elbow (`model::fe::nonlinear`), on the real
//! model at a coarse mesh:
//! - at the paper's 150 N Newton converges quadratically on the assembled elbow.

use elbow_effort::fem::nonlinear::{NonlinearOptions, NonlinearSolver};
use elbow_effort::fem::{LoadCase, SolverOptions};
use elbow_effort::model::fe::{load_direction, ElbowFe};
use elbow_effort::model::file::JointModel;
use elbow_effort::model::{ModelFile, MuscleGroup};

/// Coarse enough for quick tests; both checks hold at any mesh.
const H_MM: f64 = 8.0;

#[test]
fn newton_converges_quadratically_on_the_elbow() {
    // The flexor pose at 94° under gravity and 150 N, ramped in 4 increments. Measured (h = 8
    // mm): 1, 560, 1.0, 0.092, 5.6e-6, 1.9e-10, floor ≈ 1.5e-10. Each increment must get from
    // its residual's last fall below 0.1 to ≤ 1e-9 in at most two Newton steps, and every such step above
    // the floor (r_{k+1} ≥ 1e-9) must satisfy r_{k+1} ≤ 10 r_k² (measured 6.6e-4). Linear
    // convergence at a rate ρ ≥ 0.1 would need at least 8 steps and fails both.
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
    for inc in &sol.increments {
        let r = &inc.residuals;
        // from the last residual above 0.1 on (an increment may start below it, then overshoot)
        let first = r.iter().rposition(|&x| x > 0.1).map_or(0, |k| k + 1);
        let done = r.iter().position(|&x| x <= 1e-9).expect("reaches 1e-9");
        assert!(done - first <= 2, "{r:?}");
        for w in r[first..].windows(2).filter(|w| w[1] >= 1e-9) {
            let c = w[1] / (w[0] * w[0]);
            assert!(
                c <= 10.0,
                "r_k = {:e} → r_k+1 = {:e}: ratio {c:e} ({r:?})",
                w[0],
                w[1]
            );
        }
    }
}
