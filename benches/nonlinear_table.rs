//! How much the muscle forces move when the pose is re-solved geometrically nonlinearly
//! (`model::fe::nonlinear`) instead of linearly, at the paper's 150 N: one Markdown row per
//! muscle, at 44°, 94° and 144° in both load cases, on the default model — the table of
//! docs/MODEL.md. Also the wrist's rotation, Newton iterations and the time of each pose.
//!
//! ```text
//! cargo bench --locked --bench nonlinear_table            # the default model's h
//! cargo bench --locked --bench nonlinear_table -- 6       # h = 6 mm
//! ```

use elbow_effort::fem::nonlinear::NonlinearOptions;
use elbow_effort::fem::SolverOptions;
use elbow_effort::model::fe::{ElbowFe, REFERENCE_LOAD_N};
use elbow_effort::model::{ModelFile, MuscleGroup};
use std::time::Instant;

fn main() {
    let file = ModelFile::default_model();
    let h = std::env::args()
        .skip(1)
        .find_map(|a| a.parse::<f64>().ok())
        .unwrap_or(file.mesh.h_mm);
    let t = Instant::now();
    let elbow = ElbowFe::build(&file, h, file.joint.model).expect("the default model builds");
    println!(
        "h = {h} mm, joint {:?}, {} N; meshing {:.1} s\n",
        file.joint.model,
        REFERENCE_LOAD_N,
        t.elapsed().as_secs_f64()
    );
    println!("| load case | aperture | muscle | linear, N | nonlinear, N | change | wrist rotation (nonlinear) | Newton iterations | time |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for group in [MuscleGroup::Flexors, MuscleGroup::Extensors] {
        for angle in [44.0, 94.0, 144.0] {
            let t = Instant::now();
            let (nl, lin, rec) = elbow
                .solve_full_nonlinear(
                    angle,
                    group,
                    REFERENCE_LOAD_N,
                    SolverOptions::default(),
                    NonlinearOptions::default(),
                )
                .expect("the pose solves");
            let secs = t.elapsed().as_secs_f64();
            for (a, b) in nl.muscles.iter().zip(&lin.muscles) {
                let change = if b.force_n.abs() > 1e-9 {
                    format!("{:+.2} %", 100.0 * (a.force_n / b.force_n - 1.0))
                } else {
                    format!("{:+.2} N", a.force_n - b.force_n)
                };
                println!(
                    "| {group} | {angle}° | {} | {:.1} | {:.1} | {change} | {:.2}° | {} | {secs:.0} s |",
                    a.muscle.id(),
                    b.force_n,
                    a.force_n,
                    rec.wrist_rotation_deg,
                    rec.newton_iterations,
                );
            }
        }
    }
}
