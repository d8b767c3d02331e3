//! Tension only: a muscle pulls, it never pushes. Each rod of a pose is either active (it
//! carries EA/L times its elongation) or slack (it carries nothing), and the answer is the
//! slack set for which every active rod is in tension and every slack rod would be compressed —
//! shortened by the solved displacements — if it were switched back on. Those are the KKT
//! conditions of the pose's potential energy with tension-only rods, which is convex, so a set
//! that meets them is the solution, and there is only one answer for the forces.
//!
//! The search is an active set: solve with all rods on; while an active rod is compressed,
//! switch off the most compressed one; else, while a slack rod would be stretched, switch the
//! most stretched one back on. A set seen before (the greedy steps cycled) or a set that cannot
//! be solved (a mechanism) hands over to an exhaustive search over the sets not yet tried,
//! fewest slack rods first — finite, at most 2ⁿ solves for n rods (n ≤ 4 for the paper's load
//! cases). It ends only on a set that meets both conditions, or with an error when none does.
//!
//! The result records every set tried, the slack set in force and the loads over which that
//! set stays right: with the set fixed, every force is affine in the wrist load w,
//! F_i(w) = F_g,i + w·F_u,i, so the set holds exactly on the interval where every active rod
//! has F_i(w) ≥ 0 and every slack rod F_i(w) ≤ 0 — the range where the split
//! F = F_g + w·F_u of the table is the FE's answer.
//!
//! The one place of that rule for both solve strategies, which supply the solve itself
//! through [`RodSolve`]. Depends on: the model's errors (`model::error`) only.

use serde::{Deserialize, Serialize};

use crate::model::error::ModelError;

/// Relative tolerance of the exit conditions: an active rod counts as in tension when its force
/// is ≥ −tol, a slack rod as compressed when its would-be force is ≤ +tol, with
/// tol = `TENSION_TOLERANCE` × max(1 N, largest |rod force| of the solve). The solves' relative
/// residuals are ≤ 1e-10 (and measured ≈ 1e-12), so the forces carry round-off far below
/// this; a rod within it of zero sits at the switch point, where both choices give the same
/// forces to that accuracy.
pub const TENSION_TOLERANCE: f64 = 1e-9;

/// Most rods the exhaustive search takes on (2¹⁶ solves); the paper's load cases have 3 and 4.
const MAX_RODS_TO_SEARCH: usize = 16;

/// One linear solve of a pose as the tension-only search sees it: gravity and the unit wrist
/// load as two load cases, some rods switched off.
pub trait RodSolve {
    /// What a solve leaves for the caller (displacements, residuals…).
    type Solved;

    /// Solves the pose with the rods marked in `off` switched off (they carry nothing) and the
    /// others on (a rod switched off before may be switched on again).
    fn solve(&mut self, off: &[bool]) -> Result<Self::Solved, ModelError>;

    /// A rod's axial force in a solve — (gravity alone, per newton of wrist load), N — as
    /// EA/L times its elongation under the solved displacements: what it carries when active,
    /// what it would carry if switched on (without re-solving) when slack.
    fn rod_force(&self, solved: &Self::Solved, rod: usize) -> (f64, f64);
}

/// The loads over which a slack set stays right, N: `from_n` ≤ w ≤ `to_n` (`None`: no upper
/// end), within w ≥ 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LoadRange {
    pub from_n: f64,
    pub to_n: Option<f64>,
}

impl LoadRange {
    /// Whether `load_n` lies in the range, to a relative `tolerance` of its ends.
    pub fn contains(&self, load_n: f64, tolerance: f64) -> bool {
        let slack = |end: f64| tolerance * end.abs().max(1.0);
        load_n >= self.from_n - slack(self.from_n)
            && self.to_n.is_none_or(|to| load_n <= to + slack(to))
    }
}

/// A pose solved with tension-only rods.
pub struct TensionOnly<S> {
    /// The solve of the slack set in force.
    pub solved: S,
    /// The rods switched off, by rod index.
    pub slack: Vec<bool>,
    /// Every rod's force: (gravity alone, per newton of wrist load), N; (0, 0) when slack.
    pub forces: Vec<(f64, f64)>,
    /// Every slack set solved, in order (the last is `slack`).
    pub tried: Vec<Vec<bool>>,
    /// The wrist loads over which `slack` stays the right set.
    pub valid_loads: LoadRange,
}

/// How one solve meets the exit conditions at a load.
struct Verdict {
    /// The most compressed active rod, if any is compressed beyond the tolerance.
    compressed: Option<usize>,
    /// The most stretched slack rod, if any would be stretched beyond the tolerance.
    stretched: Option<usize>,
}

impl Verdict {
    fn of(slack: &[bool], forces: &[(f64, f64)], load_n: f64) -> Verdict {
        let combined: Vec<f64> = forces.iter().map(|&(g, u)| g + load_n * u).collect();
        let largest = combined.iter().fold(1.0_f64, |m, f| m.max(f.abs()));
        let tol = TENSION_TOLERANCE * largest;
        let pick = |want_slack: bool, sign: f64| {
            (0..slack.len())
                .filter(|&i| slack[i] == want_slack && sign * combined[i] > tol)
                .max_by(|&a, &b| (sign * combined[a]).total_cmp(&(sign * combined[b])))
        };
        Verdict {
            compressed: pick(false, -1.0),
            stretched: pick(true, 1.0),
        }
    }

    fn done(&self) -> bool {
        self.compressed.is_none() && self.stretched.is_none()
    }
}

/// One slack set solved: its solve, every rod's (gravity, per newton) force (would-be for the
/// slack ones) and the verdict at the load.
struct Attempt<S> {
    solved: S,
    forces: Vec<(f64, f64)>,
    verdict: Verdict,
}

fn attempt<R: RodSolve>(
    solver: &mut R,
    slack: &[bool],
    load_n: f64,
) -> Result<Attempt<R::Solved>, ModelError> {
    let solved = solver.solve(slack)?;
    let forces: Vec<(f64, f64)> = (0..slack.len())
        .map(|i| solver.rod_force(&solved, i))
        .collect();
    let verdict = Verdict::of(slack, &forces, load_n);
    Ok(Attempt {
        solved,
        forces,
        verdict,
    })
}

/// Solves a pose of `rods` tension-only rods under gravity and `load_n` times the unit wrist
/// load: the slack set where every active rod is in tension and every slack rod would be
/// compressed (see the module doc for the search and [`TENSION_TOLERANCE`]).
pub fn solve_tension_only<R: RodSolve>(
    solver: &mut R,
    rods: usize,
    load_n: f64,
) -> Result<TensionOnly<R::Solved>, ModelError> {
    solve_tension_only_from(solver, vec![false; rods], load_n)
}

/// [`solve_tension_only`] starting from the slack set `start` instead of every rod on (the
/// nonlinear re-solve starts from the linear solve's set, its likely answer); the same exit
/// conditions.
pub fn solve_tension_only_from<R: RodSolve>(
    solver: &mut R,
    start: Vec<bool>,
    load_n: f64,
) -> Result<TensionOnly<R::Solved>, ModelError> {
    let rods = start.len();
    let mut tried: Vec<Vec<bool>> = Vec::new();
    let mut slack = start;
    // Greedy steps while they lead to sets not seen before and those sets can be solved.
    let solve_error = loop {
        tried.push(slack.clone());
        let a = match attempt(solver, &slack, load_n) {
            Ok(a) => a,
            Err(e) => break Some(e),
        };
        let next = match (a.verdict.compressed, a.verdict.stretched) {
            (None, None) => return Ok(finish(a, slack, tried, load_n)),
            (Some(i), _) | (None, Some(i)) => i,
        };
        slack[next] = !slack[next];
        if tried.contains(&slack) {
            break None;
        }
    };
    exhaustive(solver, rods, load_n, tried).ok_or_else(|| {
        solve_error.unwrap_or_else(|| {
            ModelError::TensionOnly(format!(
                "no set of slack rods among {rods} leaves every active rod in tension and every slack one compressed"
            ))
        })
    })
}

/// Every slack set not yet tried, fewest slack rods first: the first that meets the exit
/// conditions (none: the pose has no tension-only equilibrium).
fn exhaustive<R: RodSolve>(
    solver: &mut R,
    rods: usize,
    load_n: f64,
    mut tried: Vec<Vec<bool>>,
) -> Option<TensionOnly<R::Solved>> {
    if rods > MAX_RODS_TO_SEARCH {
        return None;
    }
    let mut sets: Vec<Vec<bool>> = (0..1u32 << rods)
        .map(|bits| (0..rods).map(|i| bits >> i & 1 == 1).collect())
        .collect();
    sets.sort_by_key(|s| s.iter().filter(|&&off| off).count());
    for slack in sets {
        if tried.contains(&slack) {
            continue;
        }
        tried.push(slack.clone());
        if let Ok(a) = attempt(solver, &slack, load_n) {
            if a.verdict.done() {
                return Some(finish(a, slack, tried, load_n));
            }
        }
    }
    None
}

fn finish<S>(
    a: Attempt<S>,
    slack: Vec<bool>,
    tried: Vec<Vec<bool>>,
    load_n: f64,
) -> TensionOnly<S> {
    let valid_loads = valid_loads(&slack, &a.forces, load_n);
    let forces = a
        .forces
        .iter()
        .zip(&slack)
        .map(|(&f, &off)| if off { (0.0, 0.0) } else { f })
        .collect();
    TensionOnly {
        solved: a.solved,
        slack,
        forces,
        tried,
        valid_loads,
    }
}

/// The loads w ≥ 0 over which every active rod keeps F_g + w·F_u ≥ 0 and every slack rod
/// F_g + w·F_u ≤ 0 (exact ends −F_g/F_u); a rod with F_u = 0 bounds nothing. The set was
/// chosen at `load_n`, which lies inside up to the tolerance.
fn valid_loads(slack: &[bool], forces: &[(f64, f64)], load_n: f64) -> LoadRange {
    let (mut from_n, mut to_n) = (0.0_f64, None::<f64>);
    for (&(g, u), &off) in forces.iter().zip(slack) {
        // The rod's condition as s·(g + w·u) ≥ 0: s = +1 active, −1 slack.
        let s = if off { -1.0 } else { 1.0 };
        let (g, u) = (s * g, s * u);
        if u > 0.0 {
            from_n = from_n.max(-g / u);
        } else if u < 0.0 {
            let end = -g / u;
            to_n = Some(to_n.map_or(end, |t: f64| t.min(end)));
        }
    }
    // At the switch point itself both sets are right; keep the range around the load solved.
    let from_n = from_n.min(load_n);
    LoadRange {
        from_n,
        to_n: to_n.map(|t| t.max(load_n)),
    }
}
