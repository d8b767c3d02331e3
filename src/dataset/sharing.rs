//! How the external moment about the elbow axis is shared among the muscles of a group — the
//! sharing criterion every effort answer names:
//!
//! - `fe`: the FE rod forces of the dataset's sweep (the paper's method), read through its fits;
//! - `rigid`: the paper's rods on rigid bones. The forearm turns by a small angle θ about the
//!   axis, rod i stretches by r_i·θ and pulls F_i = k_i·r_i·θ with k_i = E·A/L_i; the balance
//!   Σ F_i·r_i = M gives F_i = k_i·r_i·M / Σ k_j·r_j². A rod that would be compressed
//!   (r_i of the wrong sign for M) is slack, as the FE's tension-only rods are;
//! - `static_optimization`: OpenSim's criterion, minimise Σ (F_i/Fmax_i)² subject to
//!   Σ F_i·r_i = M and 0 ≤ F_i ≤ Fmax_i, solved exactly (below), never by an iterative
//!   optimiser with a tolerance.
//!
//! Everything here works on the *demand* m = d·M, with d = ±1 the sign of the group's load
//! moment (+1 for the flexors' downward load), and on the levers' ρ_i = d·r_i: a muscle with
//! ρ_i > 0 helps hold the demand; m ≤ 0 leaves the whole group slack.
//!
//! **The exact static optimisation.** The problem is a strictly convex quadratic programme in
//! box constraints with one equality. Its KKT conditions give, with one multiplier ν ≥ 0
//! (λ = 2ν for the objective as written), F_i(ν) = min(ν·ρ_i·Fmax_i², Fmax_i) for ρ_i > 0 and
//! F_i = 0 otherwise. The moment g(ν) = Σ ρ_i·F_i(ν) is continuous, piecewise linear and
//! increasing, with breakpoints ν_i = 1/(ρ_i·Fmax_i) where muscle i saturates; walking the
//! breakpoints in order finds the segment holding m and solves one linear equation on it — at
//! most n steps, with rounding the only error. Beyond the capacity Σ ρ_i·Fmax_i there is no
//! solution. Depends on: `muscles`.

use serde::{Deserialize, Serialize};

use crate::muscles::{Muscle, MuscleGroup};

/// How a group's muscles share the moment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Sharing {
    /// The FE rod forces of the dataset's sweep (the paper's method), through its fits.
    #[default]
    Fe,
    /// The paper's rods on rigid bones: F_i = k_i·r_i·M / Σ k_j·r_j², k_i = E·A/L_i.
    Rigid,
    /// Minimise Σ (F_i/Fmax_i)² subject to the moment balance and 0 ≤ F_i ≤ Fmax_i.
    StaticOptimization,
}

impl Sharing {
    pub const NAMES: [&'static str; 3] = ["fe", "rigid", "static_optimization"];

    pub fn name(self) -> &'static str {
        match self {
            Self::Fe => "fe",
            Self::Rigid => "rigid",
            Self::StaticOptimization => "static_optimization",
        }
    }

    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "fe" => Some(Self::Fe),
            "rigid" => Some(Self::Rigid),
            "static_optimization" => Some(Self::StaticOptimization),
            _ => None,
        }
    }

    /// True for the criteria computed from the model's geometry at the asked angle (not from
    /// the sweep's fitted table).
    pub fn needs_geometry(self) -> bool {
        !matches!(self, Self::Fe)
    }
}

/// A set of muscles (the ones `without=` leaves out of the sharing), as a bit mask over
/// [`Muscle::ALL`]: small, `Copy`, and ordered like the muscle list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct MuscleMask(u16);

impl MuscleMask {
    pub const EMPTY: Self = Self(0);

    fn bit(muscle: Muscle) -> u16 {
        let index = Muscle::ALL
            .iter()
            .position(|m| *m == muscle)
            .expect("every muscle is in Muscle::ALL");
        1 << index
    }

    pub fn with(self, muscle: Muscle) -> Self {
        Self(self.0 | Self::bit(muscle))
    }

    pub fn contains(self, muscle: Muscle) -> bool {
        self.0 & Self::bit(muscle) != 0
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The muscles in the set, in [`Muscle::ALL`]'s order.
    pub fn muscles(self) -> Vec<Muscle> {
        Muscle::ALL
            .into_iter()
            .filter(|m| self.contains(*m))
            .collect()
    }

    /// Reads a comma-separated list of muscle ids or aliases (`brachioradialis,BRA`); empty
    /// text is the empty set. An unknown name is an error naming it.
    pub fn parse(text: &str) -> Result<Self, String> {
        text.split(',')
            .map(str::trim)
            .filter(|id| !id.is_empty())
            .try_fold(Self::EMPTY, |set, id| {
                Muscle::from_name(id)
                    .map(|m| set.with(m))
                    .ok_or_else(|| id.to_string())
            })
    }
}

/// One muscle as a lever about the elbow axis at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lever {
    pub muscle: Muscle,
    /// Moment arm r_i, mm, positive for a flexing moment.
    pub moment_arm_mm: f64,
    /// Axial stiffness of its rod, k_i = E·A/L_i, N/mm.
    pub stiffness_n_mm: f64,
    /// Fmax_i, N.
    pub fmax_n: f64,
}

impl Lever {
    /// ρ_i = d·r_i: the lever's arm for a demand in direction `direction` (±1).
    fn arm(&self, direction: f64) -> f64 {
        direction * self.moment_arm_mm
    }
}

/// Why a demand cannot be shared.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SharingError {
    /// The muscles at hand cannot develop the moment: `capacity_nmm` is the most they can
    /// (Σ ρ_i·Fmax_i for static optimisation; 0 when none has an arm that helps).
    #[error(
        "the muscles can hold at most {capacity_nmm:.1} N·mm, the demand is {demand_nmm:.1} N·mm"
    )]
    BeyondCapacity { demand_nmm: f64, capacity_nmm: f64 },
}

/// The sign of a demand's direction for `group`: +1 for the flexors (their load flexes the
/// elbow: a positive moment), −1 for the extensors.
pub fn direction_of(group: MuscleGroup) -> f64 {
    match group {
        MuscleGroup::Flexors => 1.0,
        MuscleGroup::Extensors => -1.0,
    }
}

/// `rigid`: F_i = k_i·ρ_i·m / Σ k_j·ρ_j² over the levers that help (ρ > 0); the others are slack.
/// A non-positive demand leaves every lever slack; a positive one that no lever helps with is
/// beyond capacity.
pub fn rigid_forces(
    levers: &[Lever],
    direction: f64,
    demand_nmm: f64,
) -> Result<Vec<f64>, SharingError> {
    if demand_nmm <= 0.0 {
        return Ok(vec![0.0; levers.len()]);
    }
    let stiffness = rigid_rotational_stiffness(levers, direction);
    if stiffness <= 0.0 {
        return Err(SharingError::BeyondCapacity {
            demand_nmm,
            capacity_nmm: 0.0,
        });
    }
    // The forearm's rotation θ = m / Σ kρ², and each rod's force k·ρ·θ.
    let rotation_rad = demand_nmm / stiffness;
    Ok(levers
        .iter()
        .map(|l| {
            let arm = l.arm(direction);
            if arm > 0.0 {
                l.stiffness_n_mm * arm * rotation_rad
            } else {
                0.0
            }
        })
        .collect())
}

/// Σ k_j·ρ_j² over the levers that help: the rotational stiffness of the rods on rigid bones,
/// N·mm per radian.
pub fn rigid_rotational_stiffness(levers: &[Lever], direction: f64) -> f64 {
    levers
        .iter()
        .map(|l| (l.stiffness_n_mm, l.arm(direction)))
        .filter(|&(_, arm)| arm > 0.0)
        .map(|(k, arm)| k * arm * arm)
        .sum()
}

/// The exact static optimisation and its multiplier.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimum {
    /// F_i per lever, N.
    pub forces_n: Vec<f64>,
    /// ν (N per N·mm per N²·… — see the module doc): F_i = min(ν·ρ_i·Fmax_i², Fmax_i); the
    /// moment balance's Lagrange multiplier for Σ (F_i/Fmax_i)² is λ = 2ν.
    pub multiplier: f64,
}

/// Σ ρ_i·Fmax_i over the levers that help: the largest demand static optimisation can meet.
pub fn optimization_capacity_nmm(levers: &[Lever], direction: f64) -> f64 {
    levers
        .iter()
        .map(|l| l.arm(direction) * l.fmax_n)
        .filter(|&m| m > 0.0)
        .sum()
}

/// `static_optimization`, solved exactly by walking the breakpoints of g(ν) (module doc).
pub fn optimal_forces(
    levers: &[Lever],
    direction: f64,
    demand_nmm: f64,
) -> Result<Optimum, SharingError> {
    if demand_nmm <= 0.0 {
        return Ok(Optimum {
            forces_n: vec![0.0; levers.len()],
            multiplier: 0.0,
        });
    }
    let capacity_nmm = optimization_capacity_nmm(levers, direction);
    if demand_nmm > capacity_nmm {
        return Err(SharingError::BeyondCapacity {
            demand_nmm,
            capacity_nmm,
        });
    }
    let multiplier = multiplier_for(levers, direction, demand_nmm);
    Ok(Optimum {
        forces_n: forces_at(levers, direction, multiplier),
        multiplier,
    })
}

/// F_i(ν) = min(ν·ρ_i·Fmax_i², Fmax_i) for the levers that help, 0 for the others.
fn forces_at(levers: &[Lever], direction: f64, multiplier: f64) -> Vec<f64> {
    levers
        .iter()
        .map(|l| {
            let arm = l.arm(direction);
            if arm > 0.0 {
                (multiplier * arm * l.fmax_n * l.fmax_n).min(l.fmax_n)
            } else {
                0.0
            }
        })
        .collect()
}

/// g(ν) = Σ ρ_i·F_i(ν): the moment the optimal forces at multiplier ν hold.
fn moment_at(levers: &[Lever], direction: f64, multiplier: f64) -> f64 {
    levers
        .iter()
        .zip(forces_at(levers, direction, multiplier))
        .map(|(l, f)| l.arm(direction) * f)
        .sum()
}

/// The ν with g(ν) = m, for 0 < m ≤ capacity: on the segment between the breakpoints that
/// bracket m, g is sat + ν·slope with `sat` the saturated levers' Σ ρ·Fmax and `slope` the
/// others' Σ ρ²·Fmax².
fn multiplier_for(levers: &[Lever], direction: f64, demand_nmm: f64) -> f64 {
    let mut helping: Vec<(f64, f64)> = levers
        .iter()
        .map(|l| (l.arm(direction), l.fmax_n))
        .filter(|&(arm, _)| arm > 0.0)
        .collect();
    // Breakpoints ν_i = 1/(ρ_i·Fmax_i), ascending: the strongest lever saturates first.
    helping.sort_by(|a, b| (b.0 * b.1).total_cmp(&(a.0 * a.1)));
    let mut last = 0.0;
    for (k, &(arm, fmax)) in helping.iter().enumerate() {
        let breakpoint = 1.0 / (arm * fmax);
        let saturated: f64 = helping[..k].iter().map(|(r, f)| r * f).sum();
        let slope: f64 = helping[k..].iter().map(|(r, f)| r * r * f * f).sum();
        if saturated + breakpoint * slope >= demand_nmm {
            return (demand_nmm - saturated) / slope;
        }
        last = breakpoint;
    }
    // m equals the capacity (up to rounding): every lever saturated.
    last
}

/// The demand m at which lever `index`'s force first reaches `limit_n` under `sharing` (rigid
/// or static optimisation), or `None` when it never does (a lever that does not help; under
/// static optimisation a limit at or above its Fmax, which its force never passes).
/// Both criteria's forces are continuous and non-decreasing in m, so every demand below the
/// answer keeps the force at or under the limit.
pub fn demand_reaching(
    sharing: Sharing,
    levers: &[Lever],
    direction: f64,
    index: usize,
    limit_n: f64,
) -> Option<f64> {
    let lever = levers[index];
    let arm = lever.arm(direction);
    if arm <= 0.0 {
        return None;
    }
    match sharing {
        Sharing::Rigid => {
            let stiffness = rigid_rotational_stiffness(levers, direction);
            Some(limit_n * stiffness / (lever.stiffness_n_mm * arm))
        }
        Sharing::StaticOptimization => {
            if limit_n >= lever.fmax_n {
                return None;
            }
            // F_i = ν·ρ_i·Fmax_i² below saturation: the ν where it is the limit, and g there.
            let multiplier = limit_n / (arm * lever.fmax_n * lever.fmax_n);
            Some(moment_at(levers, direction, multiplier))
        }
        Sharing::Fe => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lever(muscle: Muscle, r: f64, k: f64, fmax: f64) -> Lever {
        Lever {
            muscle,
            moment_arm_mm: r,
            stiffness_n_mm: k,
            fmax_n: fmax,
        }
    }

    #[test]
    fn the_mask_reads_ids_and_names_an_unknown_one() {
        let mask = MuscleMask::parse("brachioradialis, BRA").unwrap();
        assert_eq!(
            mask.muscles(),
            vec![Muscle::Brachialis, Muscle::Brachioradialis]
        );
        assert!(MuscleMask::parse("").unwrap().is_empty());
        assert_eq!(MuscleMask::parse("biceps,nope"), Err("biceps".to_string()));
    }

    #[test]
    fn two_unsaturated_levers_share_by_the_closed_form() {
        // Two levers, neither saturated: F_1 = m·r_1·Fmax_1² / (r_1²·Fmax_1² + r_2²·Fmax_2²),
        // written here independently of the breakpoint walk.
        let levers = [
            lever(Muscle::Brachialis, 20.0, 1.0, 1000.0),
            lever(Muscle::Brachioradialis, 50.0, 1.0, 300.0),
        ];
        let m = 5_000.0;
        let denominator = 20.0f64.powi(2) * 1e6 + 50.0f64.powi(2) * 9e4;
        let optimum = optimal_forces(&levers, 1.0, m).unwrap();
        let expected = [m * 20.0 * 1e6 / denominator, m * 50.0 * 9e4 / denominator];
        for (f, e) in optimum.forces_n.iter().zip(expected) {
            assert!((f - e).abs() < 1e-9 * e, "{f} vs {e}");
        }
    }

    #[test]
    fn a_rod_of_the_wrong_sign_is_slack_in_both_criteria() {
        let levers = [
            lever(Muscle::Brachialis, 20.0, 50.0, 1000.0),
            lever(Muscle::MedialTriceps, -10.0, 50.0, 350.0),
        ];
        let rigid = rigid_forces(&levers, 1.0, 1000.0).unwrap();
        assert_eq!(rigid[1], 0.0);
        assert!((rigid[0] * 20.0 - 1000.0).abs() < 1e-9);
        let optimum = optimal_forces(&levers, 1.0, 1000.0).unwrap();
        assert_eq!(optimum.forces_n[1], 0.0);
        // A negative demand leaves the group slack.
        assert_eq!(rigid_forces(&levers, 1.0, -5.0).unwrap(), vec![0.0, 0.0]);
    }

    #[test]
    fn the_demand_reaching_a_limit_gives_that_force_back() {
        let levers = [
            lever(Muscle::LongBiceps, 35.0, 40.0, 624.3),
            lever(Muscle::Brachialis, 20.0, 60.0, 987.3),
            lever(Muscle::Brachioradialis, 55.0, 20.0, 261.3),
        ];
        for sharing in [Sharing::Rigid, Sharing::StaticOptimization] {
            for index in 0..levers.len() {
                let limit = 0.6 * levers[index].fmax_n;
                let m = demand_reaching(sharing, &levers, 1.0, index, limit).unwrap();
                let forces = match sharing {
                    Sharing::Rigid => rigid_forces(&levers, 1.0, m).unwrap(),
                    _ => optimal_forces(&levers, 1.0, m).unwrap().forces_n,
                };
                assert!(
                    (forces[index] - limit).abs() < 1e-9 * limit,
                    "{sharing:?} {index}: {} vs {limit}",
                    forces[index]
                );
            }
        }
    }
}
