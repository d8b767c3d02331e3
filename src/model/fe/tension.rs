//! Tension only: a muscle pulls, it never pushes. A pose is solved with all rods on; while an
//! active rod comes out in compression, the most compressed one is switched off (`slack`) and
//! the pose re-solved. The one place of that rule for both solve strategies, which supply the
//! solve itself through `RodSolve`.
//!
//! Depends on: the model's errors (`model::error`) only.

use crate::model::error::ModelError;

/// A rod whose combined force (gravity + load) is below this, N, is in compression.
const COMPRESSION_LIMIT_N: f64 = -1e-9;

/// One linear solve of a pose as the tension-only loop sees it: gravity and the unit wrist
/// load as two load cases, some rods switched off.
pub(super) trait RodSolve {
    /// What a solve leaves for the caller (displacements, residuals…).
    type Solved;

    /// Solves the pose with the rods marked in `off` switched off (they carry nothing).
    fn solve(&mut self, off: &[bool]) -> Result<Self::Solved, ModelError>;

    /// Force of an active rod in a solve: (gravity alone, per newton of wrist load), N.
    fn rod_force(&self, solved: &Self::Solved, rod: usize) -> (f64, f64);
}

/// A pose solved with every rod left on in tension.
pub(super) struct TensionOnly<S> {
    /// The last solve.
    pub solved: S,
    /// The rods switched off, by rod index.
    pub slack: Vec<bool>,
    /// Every rod's force: (gravity alone, per newton of wrist load), N; (0, 0) when slack.
    pub forces: Vec<(f64, f64)>,
}

/// Solves a pose of `rods` tension-only rods under gravity and `load_n` times the unit wrist
/// load, switching off the most compressed active rod and re-solving until none is compressed.
pub(super) fn solve_tension_only<R: RodSolve>(
    solver: &mut R,
    rods: usize,
    load_n: f64,
) -> Result<TensionOnly<R::Solved>, ModelError> {
    let mut slack = vec![false; rods];
    loop {
        let solved = solver.solve(&slack)?;
        let forces: Vec<(f64, f64)> = (0..rods)
            .map(|i| match slack[i] {
                true => (0.0, 0.0),
                false => solver.rod_force(&solved, i),
            })
            .collect();
        let combined: Vec<f64> = forces.iter().map(|&(g, u)| g + load_n * u).collect();
        let worst = (0..rods)
            .filter(|&i| !slack[i] && combined[i] < COMPRESSION_LIMIT_N)
            .min_by(|&a, &b| combined[a].total_cmp(&combined[b]));
        match worst {
            Some(i) => slack[i] = true,
            None => {
                return Ok(TensionOnly {
                    solved,
                    slack,
                    forces,
                })
            }
        }
    }
}
