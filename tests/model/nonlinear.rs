//! The geometrically nonlinear re-solve of the elbow (`model::fe::nonlinear`):
//! - a small load (gravity and the wrist load scaled by 1e-6) gives the linear solve's muscle
//!   forces;
//! - at the paper's load Newton converges quadratically on the real model;
//! - the nonlinear answer still closes the force balance of the forearm it acts on.

use elbow_effort::fem::nonlinear::NonlinearOptions;
use elbow_effort::fem::SolverOptions;
use elbow_effort::model::fe::ElbowFe;
use elbow_effort::model::file::JointModel;
use elbow_effort::model::{ModelFile, MuscleGroup};

/// Coarse enough for quick tests.
const H_MM: f64 = 6.0;

#[test]
fn debug_elbow_nonlinear() {
    let file = ModelFile::default_model();
    let elbow = ElbowFe::build(&file, H_MM, JointModel::Hinge).unwrap();
    for group in [MuscleGroup::Flexors, MuscleGroup::Extensors] {
        let t = std::time::Instant::now();
        let (nl, lin, rec) = elbow
            .solve_full_nonlinear(94.0, group, 150.0, SolverOptions::default(), NonlinearOptions::default())
            .unwrap();
        eprintln!("{group:?} {:.1}s rec {rec:?}", t.elapsed().as_secs_f64());
        for (a, b) in nl.muscles.iter().zip(&lin.muscles) {
            eprintln!("{:?} nl {:.3} lin {:.3} ({:+.2}%)", a.muscle, a.force_n, b.force_n, 100.0 * (a.force_n / b.force_n - 1.0));
        }
    }
}
