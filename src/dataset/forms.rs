//! The effort's closed forms, for the questions that solve for an angle or a load rather than
//! evaluate at one.
//!
//! - At a fixed load the effort is, piece by piece, a polynomial in the angle: the curve method's
//!   F_g(α) + w·F_u(α) (Eq. 8), the surface's A(α) + W·B(α) (Eq. 12 at fixed W). Where it can
//!   equal a limit — or jump, or change form — are the real roots of polynomials, found by
//!   bracketing ([`crate::fit::Polynomial::real_roots_in`]): [`Dataset::crossing_candidates`].
//! - At a fixed angle the effort is affine in the load (Eq. 8; Eq. 12 has no w² term):
//!   [`Dataset::load_response`].
//!
//! - The `rigid` and `static_optimization` sharing criteria are computed from the geometry at
//!   each angle: no polynomial, so their crossings are found by sampling the range every
//!   [`SAMPLING_STEP_DEG`] and bisecting each sign change ([`Dataset::sampled_crossings`]).
//!
//! [`Dataset::effort`] stays the one evaluator: callers classify the pieces between candidates
//! with it ([`Dataset::exceeds`]), so a range or a capacity can never disagree with `/effort`.
//! Depends on: `fit` (the polynomials), `muscles` and the rest of `dataset`.

use super::query::{EffortQuery, Method, QueryError, PER_NEWTON_FLOOR};
use super::{Dataset, MuscleFit};
use crate::fit::{Polynomial, PolynomialSurface, ScaledAxis};
use crate::muscles::Muscle;

/// Every crossing angle is bracketed down to this width, degrees, before it is reported.
pub const CROSSING_TOLERANCE_DEG: f64 = 1e-9;

/// The sampling step of [`Dataset::sampled_crossings`], degrees: the forces of the geometric
/// criteria turn with the moment arms, over tens of degrees; a quarter degree resolves any
/// crossing pair that a person would act on.
pub const SAMPLING_STEP_DEG: f64 = 0.25;

/// The effort of one muscle at a fixed angle as a function of the wrist load L ≥ 0:
/// `max(0, offset_n + per_newton·L)`, except at loads up to `slack_up_to_n`, where the muscle is
/// slack (effort 0) whatever the affine form says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadResponse {
    pub offset_n: f64,
    pub per_newton: f64,
    /// The surface method's W ≤ 0: nothing to pull against (see [`Dataset::effort`]).
    pub slack_up_to_n: Option<f64>,
}

impl LoadResponse {
    /// The effort at `load_n` by the closed form.
    pub fn effort_n(&self, load_n: f64) -> f64 {
        if self.slack_up_to_n.is_some_and(|s| load_n <= s) {
            return 0.0;
        }
        (self.offset_n + self.per_newton * load_n).max(0.0)
    }
}

/// The question a crossing search answers: where, at this load, may the effort equal `limit_n`?
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossingQuestion {
    pub muscle: Muscle,
    pub load_n: f64,
    pub method: Method,
    pub include_forearm: bool,
    pub limit_n: f64,
    /// The angles searched, degrees, [lo, hi].
    pub range_deg: [f64; 2],
}

impl Dataset {
    /// Angles in the range, ascending, that split it into pieces on each of which the effort
    /// is continuous and either stays at or under the limit or stays over it: every root of
    /// effort − limit, and every angle where the effort's form changes (the surface's W = 0,
    /// where F_u vanishes). A superset is harmless (callers merge equal neighbours); a missing
    /// one is not, so every candidate polynomial of every form is included.
    pub fn crossing_candidates(&self, q: &CrossingQuestion) -> Result<Vec<f64>, QueryError> {
        let fit = self.fit_of(q.muscle)?;
        let axis = fit.response.axis;
        let gravity = fit.response.column_polynomial(0);
        let per_newton = fit.response.column_polynomial(1);
        let polynomials: Vec<Polynomial> = match q.method {
            // `fe` has no closed form here (the application root-finds on the FE itself); asked
            // of the dataset it is the curve it is compared with.
            Method::Curve | Method::Fe => {
                let weight = if q.include_forearm { 1.0 } else { 0.0 };
                vec![Polynomial::combine(weight, &gravity, q.load_n, &per_newton)
                    .add_constant(-q.limit_n)]
            }
            Method::Surface => self.surface_candidates(fit, q, &gravity, &per_newton),
        };
        let [lo, hi] = q.range_deg;
        let (x_lo, x_hi) = (axis.scale(lo), axis.scale(hi));
        let tolerance = CROSSING_TOLERANCE_DEG / axis.half_range;
        let mut angles: Vec<f64> = polynomials
            .iter()
            .flat_map(|p| p.real_roots_in(x_lo, x_hi, tolerance))
            .map(|x| (axis.centre + axis.half_range * x).clamp(lo, hi))
            .collect();
        angles.sort_by(f64::total_cmp);
        angles.dedup();
        Ok(angles)
    }

    /// Whether `muscle`'s effort for `query` is over `limit_n`. A load the sharing cannot hold
    /// at all (static optimisation beyond every Fmax) counts as over: the muscle would have to
    /// pull beyond its Fmax, which is at or above any limit that means something.
    pub fn exceeds(
        &self,
        muscle: Muscle,
        query: &EffortQuery,
        limit_n: f64,
    ) -> Result<bool, QueryError> {
        match self.effort(muscle, query) {
            Ok(effort) => Ok(effort.effort_n > limit_n),
            Err(QueryError::BeyondCapacity { .. }) => Ok(true),
            Err(other) => Err(other),
        }
    }

    /// The angles in `range_deg` where `muscle`'s effort for `query` (at every angle but its
    /// own) crosses `limit_n`: every sign change of [`Dataset::exceeds`] between samples
    /// [`SAMPLING_STEP_DEG`] apart, bisected to [`CROSSING_TOLERANCE_DEG`].
    pub fn sampled_crossings(
        &self,
        muscle: Muscle,
        query: &EffortQuery,
        limit_n: f64,
        range_deg: [f64; 2],
    ) -> Result<Vec<f64>, QueryError> {
        sampled_sign_changes(range_deg, |angle_deg| {
            self.exceeds(
                muscle,
                &EffortQuery {
                    angle_deg,
                    ..*query
                },
                limit_n,
            )
        })
    }

    /// The surface's candidate polynomials, in the curve family's scaled angle. Without the
    /// forearm W = load is constant: A + W·B − limit (none when W = 0: slack everywhere). With
    /// it, W(α) = load + F_g/F_u: the crossings are the roots of F_u·(A − limit) + (load·F_u +
    /// F_g)·B, W = 0 where load·F_u + F_g = 0, and the form changes where |F_u| reaches the floor
    /// below which W_s' is the load model's (whose own crossing polynomial is included too).
    fn surface_candidates(
        &self,
        fit: &MuscleFit,
        q: &CrossingQuestion,
        gravity: &Polynomial,
        per_newton: &Polynomial,
    ) -> Vec<Polynomial> {
        let Some((a, b)) = surface_in(&fit.surface, &fit.response.axis) else {
            return Vec::new();
        };
        let at_load = |w: f64| Polynomial::combine(1.0, &a, w, &b).add_constant(-q.limit_n);
        if !q.include_forearm {
            return if q.load_n > 0.0 {
                vec![at_load(q.load_n)]
            } else {
                Vec::new()
            };
        }
        let w_times_fu = Polynomial::combine(q.load_n, per_newton, 1.0, gravity);
        let crossing = Polynomial::combine(
            1.0,
            &per_newton.mul(&a.add_constant(-q.limit_n)),
            1.0,
            &w_times_fu.mul(&b),
        );
        let nominal = self.forearm_at_wrist_n(0.0, 0.0, q.muscle);
        vec![
            crossing,
            w_times_fu,
            per_newton.add_constant(-PER_NEWTON_FLOOR),
            per_newton.add_constant(PER_NEWTON_FLOOR),
            at_load(q.load_n + nominal),
        ]
    }

    /// The effort of `muscle` at `angle_deg` as an affine function of the load (see
    /// [`LoadResponse`]), by the same fits and load model as [`Dataset::effort`].
    pub fn load_response(
        &self,
        muscle: Muscle,
        angle_deg: f64,
        method: Method,
        include_forearm: bool,
    ) -> Result<LoadResponse, QueryError> {
        let fit = self.fit_of(muscle)?;
        let gravity = fit.response.column_value(angle_deg, 0);
        let per_newton = fit.response.column_value(angle_deg, 1);
        Ok(match method {
            // `fe`: see `crossing_candidates`.
            Method::Curve | Method::Fe => LoadResponse {
                offset_n: if include_forearm { gravity } else { 0.0 },
                per_newton,
                slack_up_to_n: None,
            },
            Method::Surface => {
                // W = L + s: s = W_s' with the forearm, 0 without; slack where W ≤ 0.
                let s = if include_forearm {
                    self.forearm_at_wrist_n(gravity, per_newton, muscle)
                } else {
                    0.0
                };
                let (a, b) = match fit.surface.affine_in_load() {
                    Some((a, b)) => {
                        let x = fit.surface.angle_axis.scale(angle_deg);
                        (a.eval(x), b.eval(x))
                    }
                    None => (f64::NAN, f64::NAN),
                };
                LoadResponse {
                    offset_n: a + s * b,
                    per_newton: b,
                    slack_up_to_n: Some(-s),
                }
            }
        })
    }
}

/// The surface's A and B (f = A + W·B) as polynomials in `axis`'s scaled angle.
fn surface_in(surface: &PolynomialSurface, axis: &ScaledAxis) -> Option<(Polynomial, Polynomial)> {
    let (a, b) = surface.affine_in_load()?;
    // x_surface = (α − c_s)/s_s with α = c + s·x.
    let own = surface.angle_axis;
    let offset = (axis.centre - own.centre) / own.half_range;
    let slope = axis.half_range / own.half_range;
    Some((
        a.substitute_affine(offset, slope),
        b.substitute_affine(offset, slope),
    ))
}

/// The angles in `range_deg` where the side `over` reports changes: `over` sampled every
/// [`SAMPLING_STEP_DEG`] (or finer, so the steps divide the range), each change bisected to
/// [`CROSSING_TOLERANCE_DEG`]. For efforts with no closed form in the angle (the geometric
/// sharing criteria, the FE itself); two changes closer together than one step can be missed.
pub fn sampled_sign_changes<E>(
    range_deg: [f64; 2],
    mut over: impl FnMut(f64) -> Result<bool, E>,
) -> Result<Vec<f64>, E> {
    let [lo, hi] = range_deg;
    let steps = ((hi - lo) / SAMPLING_STEP_DEG).ceil().max(1.0) as usize;
    let mut crossings = Vec::new();
    let mut previous = (lo, over(lo)?);
    for k in 1..=steps {
        let angle = (lo + (hi - lo) * k as f64 / steps as f64).min(hi);
        let side = over(angle)?;
        if side != previous.1 {
            let (mut a, mut b) = (previous.0, angle);
            while b - a > CROSSING_TOLERANCE_DEG {
                let mid = 0.5 * (a + b);
                if over(mid)? == previous.1 {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            crossings.push(0.5 * (a + b));
        }
        previous = (angle, side);
    }
    Ok(crossings)
}
