//! The elbow's own verification cases: linearity in the load. The sweep solves gravity and a
//! unit wrist load apart (condensed strategy) and its table rebuilds any load as
//! F(w) = F_g + w·F_u. Here the same pose is solved again, from scratch, on the full assembled
//! model with gravity and the whole load w applied together, at loads other than the table's
//! 150 N, and each muscle's force is compared with F_g + w·F_u. This fails if superposition
//! breaks (a load-dependent term, a wrong gravity split), if the slack set of 150 N is wrong at
//! w (the direct solve checks it: every active rod in tension, every slack one compressed), or
//! if the condensed and full strategies disagree.
//!
//! Depends on: the equipped elbow and the condensed strategy (`super::elbow_fe`,
//! `super::condensed`; the full model is built through the elbow), the load directions
//! (`super::solution`), the tension-only tolerance (`super::tension`), the rest of `model`
//! (file, errors), `crate::muscles` (the muscle groups), `fem` and the case type of
//! `verification`.

use super::condensed::CondensedElbow;
use super::elbow_fe::{arr, ElbowFe};
use super::solution::load_direction;
use super::tension::TENSION_TOLERANCE;
use crate::fem::{self, SolverOptions};
use crate::model::error::ModelError;
use crate::model::file::{JointModel, ModelFile};
use crate::model::muscle::MuscleGroup;
use crate::verification::Case;

/// Mesh size of the check, mm: linearity does not depend on the mesh, so a coarse one (the
/// model tests' 6 mm) keeps `elbow-effort verify` quick.
pub const LINEARITY_H_MM: f64 = 6.0;

/// The loads solved directly, N: well below and well above the table's 150 N (and above the
/// ≈ 13 N under which the forearm's weight leaves every extensor slack).
pub const LINEARITY_LOADS_N: [f64; 2] = [40.0, 400.0];

/// The poses checked: one per load case, mid-range.
pub const LINEARITY_POSES: [(f64, MuscleGroup); 2] =
    [(94.0, MuscleGroup::Flexors), (94.0, MuscleGroup::Extensors)];

/// Tolerance on |F_direct − (F_g + w·F_u)| / max(|F_g + w·F_u|, 1 N): both are direct solves of
/// the same equations, by two strategies (condensed vs full), so the bound is round-off — the
/// one `tests/model` holds the two strategies to.
pub const LINEARITY_TOLERANCE: f64 = 1e-7;

/// The worst relative difference, over the muscles of a pose and [`LINEARITY_LOADS_N`],
/// between a direct solve at w and the split F_g + w·F_u of the 150 N solve; 1 (a failure)
/// when the 150 N slack set is not right at w.
pub fn load_linearity(
    condensed: &CondensedElbow<'_>,
    aperture_deg: f64,
    group: MuscleGroup,
) -> Result<f64, ModelError> {
    let elbow = condensed.elbow;
    let (table, _) = condensed.solve(aperture_deg, group, 150.0)?;
    let mut full = elbow.full_model(aperture_deg, group);
    for (force, &(_, rod)) in table.muscles.iter().zip(&full.rods) {
        full.model.rods[rod].enabled = !force.slack;
    }
    let cases: Vec<fem::LoadCase> = LINEARITY_LOADS_N
        .iter()
        .map(|&w| {
            fem::LoadCase::named(&format!("{w} N and gravity"))
                .with_gravity(elbow.file.gravity_mm_s2)
                .with_force(full.wrist, arr(load_direction(group) * w))
        })
        .collect();
    let solutions =
        fem::System::new(&full.model, SolverOptions::default())?.solve(&full.model, &cases)?;
    let mut worst: f64 = 0.0;
    for (&w, solution) in LINEARITY_LOADS_N.iter().zip(&solutions) {
        let rods = fem::recover::rod_forces(&full.model, solution);
        let axial = |rod: usize| {
            let r = &full.model.rods[rod];
            let (a, b) = (full.model.nodes[r.nodes[0]], full.model.nodes[r.nodes[1]]);
            fem::element::rod::axial_stiffness(a, b, &r.section) * rods[rod].elongation
        };
        let largest = full
            .rods
            .iter()
            .fold(1.0_f64, |m, &(_, r)| m.max(axial(r).abs()));
        for (force, &(_, rod)) in table.muscles.iter().zip(&full.rods) {
            let direct = axial(rod);
            if force.slack {
                // Slack at 150 N: it must still be compressed at w, and carry nothing.
                if direct > TENSION_TOLERANCE * largest {
                    worst = 1.0;
                }
                continue;
            }
            let split = force.gravity_n + w * force.per_newton;
            if direct < -TENSION_TOLERANCE * largest {
                worst = 1.0;
            }
            worst = worst.max((direct - split).abs() / split.abs().max(1.0));
        }
    }
    Ok(worst)
}

/// One case per pose of [`LINEARITY_POSES`] on the default model at [`LINEARITY_H_MM`].
pub fn load_linearity_cases() -> Vec<Case> {
    let file = ModelFile::default_model();
    let elbow = ElbowFe::build(&file, LINEARITY_H_MM, JointModel::Hinge);
    let condensed = elbow.as_ref().map_err(|e| e.to_string()).and_then(|elbow| {
        elbow
            .condense(SolverOptions::default())
            .map_err(|e| e.to_string())
    });
    LINEARITY_POSES
        .iter()
        .map(|&(angle, group)| {
            let name = format!("elbow_load_linearity_{group}");
            let what = format!(
                "default elbow, h = {LINEARITY_H_MM} mm, {angle}° {group}: full-model solves at {} N vs F_g + w·F_u of the condensed 150 N solve (worst muscle)",
                LINEARITY_LOADS_N.map(|w| w.to_string()).join(" and ")
            );
            match condensed.as_ref().map_err(Clone::clone).and_then(|condensed| {
                load_linearity(condensed, angle, group).map_err(|e| e.to_string())
            }) {
                Ok(worst) => Case::new(&name, &what, worst, 0.0, LINEARITY_TOLERANCE),
                Err(e) => Case::failed(&name, &what, 0.0, LINEARITY_TOLERANCE, e),
            }
        })
        .collect()
}
