//! The numbers behind the service's plots: every muscle's effort against the angle at one load
//! (the sweep's own points, the fitted curve, its 95% band) and one muscle's Eq. 12 surface over
//! angle × equivalent wrist load with the contour where it reaches the muscle's Fmax. Both are
//! read from the dataset's fits through the effort use case's own validation and evaluation, so
//! a plot and an `/effort` answer for the same input cannot differ, and a bad input gets the
//! same refusal. Drawing is the edge's (`http` renders SVG from these values).
//!
//! With a limit to shade, the curves also carry the angle intervals where the effort exceeds it,
//! found by `app::limits` itself, so the shading and a `/limits` answer cannot differ.
//!
//! With `method=fe` the curve is the FE's own effort posed at each sample angle (`app::fe_effort`,
//! a pose solve per sample and load case: FE work, kept off the async runtime by the callers),
//! its band of zero width; the points are the sweep's rows as for the fits.
//!
//! Depends on: `dataset` (its fits and sweep rows, effort queries, the cache of condensed
//! segments), `muscles`, `app::effort` (the input, its validation, the muscle names),
//! `app::limits` (the intervals shaded), `app::fe_effort` (the FE's effort), `app::datasets`
//! (finding the dataset) and `app::error`.

use crate::app::datasets::dataset;
use crate::app::effort::{aperture_of, parse_selection, EffortInput, EffortRequest};
use crate::app::error::AppError;
use crate::app::fe_effort::{fe_model_for, FeModel};
use crate::app::limits::{limits, Limit, LimitsRequest, MAX_EFFORT_LIMIT_N};
use crate::dataset::{
    Dataset, DatasetRegistry, Effort, EffortQuery, Method, MuscleMask, SegmentsCache, Sharing,
};
use crate::muscles::{Muscle, MuscleSelection};

/// Points on each fitted curve: 121 over the built-in 44–164° range is one per degree, finer
/// than the curves' curvature (quartic at most) can show on a screen.
pub const CURVE_SAMPLES: usize = 121;
/// Heat-map cells of the surface plot along the angle and along the load (2° and 20 N cells
/// over the built-in ranges).
pub const SURFACE_ANGLE_CELLS: usize = 60;
pub const SURFACE_LOAD_CELLS: usize = 50;

/// A curves question as the edges read it: `/effort`'s parameters, with the muscle (default:
/// all) and the angle optional. An angle marks the answer at that angle on the plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvesInput<'a> {
    pub muscle: Option<&'a str>,
    /// The angle marked on the curves (aperture), or as OpenSim's flexion: at most one of them.
    pub angle_deg: Option<f64>,
    pub flexion_deg: Option<f64>,
    pub load_n: Option<f64>,
    pub mass_kg: Option<f64>,
    pub dataset: Option<&'a str>,
    pub method: Method,
    pub include_forearm: bool,
    pub extrapolate: bool,
    /// How the moment is shared (the curve is `/effort`'s answer at every angle).
    pub sharing: Sharing,
    pub without: MuscleMask,
    /// An effort limit in N: the angles where it is exceeded (by any drawn muscle) are shaded.
    pub shade_max_effort_n: Option<f64>,
}

/// The angles where the drawn muscles' effort exceeds a limit, as `/limits` answers them.
#[derive(Debug, Clone, PartialEq)]
pub struct Shading {
    pub limit_n: f64,
    /// `/limits`' `exceeded_deg` for the drawn selection at the plot's load.
    pub exceeded_deg: Vec<[f64; 2]>,
}

/// One point of a fitted curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveSample {
    pub angle_deg: f64,
    pub effort_n: f64,
    /// 95% confidence band of the fit, [lower, upper].
    pub band_n: [f64; 2],
}

/// A point of the sweep the fit was made on, at the plot's load: F_g + load·F_u of the sweep
/// row (F_g only with the forearm included), never below zero (muscles only pull).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    pub angle_deg: f64,
    pub effort_n: f64,
}

/// One muscle's curve.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleCurve {
    pub muscle: Muscle,
    pub fmax_n: f64,
    pub samples: Vec<CurveSample>,
    pub points: Vec<SweepPoint>,
}

/// Every selected muscle's effort against the angle at one load.
#[derive(Debug, Clone, PartialEq)]
pub struct Curves {
    pub dataset: String,
    /// The external wrist load in N as given (a mass converted).
    pub load_n: f64,
    pub method: Method,
    pub include_forearm: bool,
    /// The angles the curves span: the dataset's range, widened to a marked angle outside it.
    pub angle_range_deg: [f64; 2],
    pub curves: Vec<MuscleCurve>,
    /// The `/effort` answer at the marked angle, one per muscle, when an angle was given.
    pub answer: Option<Vec<Effort>>,
    /// The intervals over the limit, when a limit to shade was given.
    pub shading: Option<Shading>,
}

/// The muscles of `input`, their curves, and the answer at the marked angle — for `method=fe`
/// from the dataset's condensed segments in `cache` ([`AppError::Warming`] while they build).
pub fn curves(
    registry: &DatasetRegistry,
    cache: &SegmentsCache,
    input: &CurvesInput<'_>,
) -> Result<Curves, AppError> {
    // The marked angle, read by `/effort`'s own rule (exactly one of the two, when any).
    let marked = match (input.angle_deg, input.flexion_deg) {
        (None, None) => None,
        (angle, flexion) => Some(aperture_of(angle, flexion)?),
    };
    // Without an angle, the effort rules are checked at a physical angle that marks nothing.
    let probe_angle = marked.unwrap_or(90.0);
    let request = EffortInput {
        muscle: input.muscle.unwrap_or("all"),
        angle_deg: Some(probe_angle),
        flexion_deg: None,
        load_n: input.load_n,
        mass_kg: input.mass_kg,
        dataset: input.dataset,
        method: input.method,
        include_forearm: input.include_forearm,
        extrapolate: input.extrapolate,
        sharing: input.sharing,
        without: input.without,
    }
    .validate()?;
    let dataset = dataset(registry, request.dataset.as_deref())?;
    let fe = fe_model_for(request.query.method, &dataset, cache)?;
    let [lo, hi] = dataset.info.angle_range_deg;
    let answer = match (marked, &fe) {
        (Some(_), Some(fe)) => Some(fe.efforts(request.selection, &request.query)?),
        (Some(_), None) => Some(dataset.efforts(request.selection, &request.query)?),
        (None, _) => None,
    };
    // The muscles drawn: those of the selection the dataset has (the same refusal as /effort
    // when it has none), asked at an angle inside its range.
    let probe = EffortQuery {
        angle_deg: lo,
        ..request.query
    };
    let muscles: Vec<Muscle> = dataset
        .efforts(request.selection, &probe)?
        .iter()
        .map(|e| e.muscle)
        .collect();
    let range = match marked {
        Some(angle) => [lo.min(angle), hi.max(angle)],
        None => [lo, hi],
    };
    let curves = muscles
        .into_iter()
        .map(|muscle| muscle_curve(&dataset, fe.as_ref(), muscle, &request.query, range))
        .collect::<Result<_, _>>()?;
    let shading = match input.shade_max_effort_n {
        Some(limit_n) => Some(shading(
            registry,
            cache,
            &request,
            &dataset.info.id,
            limit_n,
        )?),
        None => None,
    };
    Ok(Curves {
        dataset: dataset.info.id.clone(),
        load_n: request.query.load_n,
        method: request.query.method,
        include_forearm: request.query.include_forearm || fe.is_some(),
        angle_range_deg: range,
        curves,
        answer,
        shading,
    })
}

/// `/limits`' answer for the plot's selection, load and method held to `limit_n`.
fn shading(
    registry: &DatasetRegistry,
    cache: &SegmentsCache,
    request: &EffortRequest,
    dataset_id: &str,
    limit_n: f64,
) -> Result<Shading, AppError> {
    if !(limit_n.is_finite() && limit_n > 0.0 && limit_n <= MAX_EFFORT_LIMIT_N) {
        return Err(AppError::out_of_range(
            "shade_max_effort",
            format!(
                "shade_max_effort must be a finite number of newtons above 0 and at most \
{MAX_EFFORT_LIMIT_N}, got {limit_n}"
            ),
        ));
    }
    let question = LimitsRequest {
        selection: request.selection,
        dataset: Some(dataset_id.to_string()),
        load_n: request.query.load_n,
        limit: Limit::Effort(limit_n),
        method: request.query.method,
        include_forearm: request.query.include_forearm,
        extrapolate: request.query.extrapolate,
        sharing: request.query.sharing,
        without: request.query.without,
    };
    let answer = limits(registry, cache, &question)?;
    Ok(Shading {
        limit_n,
        exceeded_deg: answer.exceeded_deg,
    })
}

fn muscle_curve(
    dataset: &Dataset,
    fe: Option<&FeModel>,
    muscle: Muscle,
    query: &EffortQuery,
    [lo, hi]: [f64; 2],
) -> Result<MuscleCurve, AppError> {
    let samples = (0..CURVE_SAMPLES)
        .map(|i| -> Result<CurveSample, AppError> {
            let angle_deg = lo + (hi - lo) * i as f64 / (CURVE_SAMPLES - 1) as f64;
            // The range is the dataset's, or widened to an angle the client chose to
            // extrapolate to (its answer above was already refused if it had not).
            let at = EffortQuery {
                angle_deg,
                extrapolate: true,
                ..*query
            };
            if let Some(fe) = fe {
                let effort_n = fe.effort_n(muscle, angle_deg, query.load_n)?;
                return Ok(CurveSample {
                    angle_deg,
                    effort_n,
                    band_n: [effort_n, effort_n],
                });
            }
            let effort = dataset.effort(muscle, &at)?;
            Ok(CurveSample {
                angle_deg,
                effort_n: effort.effort_n,
                band_n: effort.ci95_n,
            })
        })
        .collect::<Result<_, AppError>>()?;
    // The FE always has gravity on the meshed bodies: its points include F_g too.
    let forearm = if query.include_forearm || fe.is_some() {
        1.0
    } else {
        0.0
    };
    let points = dataset
        .rows
        .iter()
        .filter(|row| row.muscle == muscle)
        .map(|row| SweepPoint {
            angle_deg: row.angle_deg,
            effort_n: (forearm * row.gravity_n + query.load_n * row.per_newton).max(0.0),
        })
        .collect();
    Ok(MuscleCurve {
        muscle,
        fmax_n: muscle.max_isometric_force_n(),
        samples,
        points,
    })
}

/// A surface question: one muscle (an id or alias, not a group) and the dataset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceInput<'a> {
    pub muscle: &'a str,
    pub dataset: Option<&'a str>,
}

/// One muscle's Eq. 12 surface f(α, W) on a grid, W the equivalent wrist load (the forearm's
/// weight included in it).
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    pub dataset: String,
    pub muscle: Muscle,
    pub fmax_n: f64,
    pub angle_range_deg: [f64; 2],
    /// The range of W the surface was fitted over, N.
    pub load_range_n: [f64; 2],
    /// Cell centres along the angle and along W.
    pub cell_angles_deg: Vec<f64>,
    pub cell_loads_n: Vec<f64>,
    /// Effort at each cell centre, N: `effort_n[load][angle]`.
    pub effort_n: Vec<Vec<f64>>,
    /// The Fmax contour: at each of [`CURVE_SAMPLES`] angles, the W at which the surface equals
    /// Fmax, when that W lies in the fitted range.
    pub fmax_contour: Vec<(f64, Option<f64>)>,
}

/// The surface of `input`'s muscle on a grid, and its Fmax contour.
pub fn surface(registry: &DatasetRegistry, input: &SurfaceInput<'_>) -> Result<Surface, AppError> {
    let muscle = single_muscle(input.muscle)?;
    if let Some(id) = input.dataset {
        if id.is_empty() {
            return Err(AppError::malformed(
                "dataset",
                "query parameter 'dataset' is empty",
            ));
        }
    }
    let dataset = dataset(registry, input.dataset)?;
    let [lo, hi] = dataset.info.angle_range_deg;
    let [wlo, whi] = dataset.info.surface_load_range_n;
    let at = |angle_deg: f64, load_n: f64| -> Result<Effort, AppError> {
        let query = EffortQuery {
            angle_deg,
            load_n,
            method: Method::Surface,
            // The load axis is W itself.
            include_forearm: false,
            extrapolate: false,
            // Eq. 12 is fitted to the FE sweep.
            sharing: Sharing::Fe,
            without: MuscleMask::EMPTY,
        };
        Ok(dataset.effort(muscle, &query)?)
    };
    let centres = |from: f64, to: f64, cells: usize| -> Vec<f64> {
        (0..cells)
            .map(|i| from + (to - from) * (i as f64 + 0.5) / cells as f64)
            .collect()
    };
    let cell_angles_deg = centres(lo, hi, SURFACE_ANGLE_CELLS);
    let cell_loads_n = centres(wlo, whi, SURFACE_LOAD_CELLS);
    let effort_n = cell_loads_n
        .iter()
        .map(|&w| {
            cell_angles_deg
                .iter()
                .map(|&a| -> Result<f64, AppError> { Ok(at(a, w)?.effort_n) })
                .collect::<Result<Vec<_>, AppError>>()
        })
        .collect::<Result<_, _>>()?;
    let fmax_n = muscle.max_isometric_force_n();
    let fmax_contour = (0..CURVE_SAMPLES)
        .map(|i| -> Result<(f64, Option<f64>), AppError> {
            let angle = lo + (hi - lo) * i as f64 / (CURVE_SAMPLES - 1) as f64;
            Ok((angle, load_at_effort(&at, angle, fmax_n, [wlo, whi])?))
        })
        .collect::<Result<_, AppError>>()?;
    Ok(Surface {
        dataset: dataset.info.id.clone(),
        muscle,
        fmax_n,
        angle_range_deg: [lo, hi],
        load_range_n: [wlo, whi],
        cell_angles_deg,
        cell_loads_n,
        effort_n,
        fmax_contour,
    })
}

/// The W in `[wlo, whi]` at which the surface at `angle` equals `target`, found exactly: Eq. 12
/// has no W² term, so at a fixed angle the surface is a straight line in W, and two points where
/// the muscle pulls (not slack, so not clamped at zero) determine it.
fn load_at_effort(
    at: &impl Fn(f64, f64) -> Result<Effort, AppError>,
    angle: f64,
    target: f64,
    [wlo, whi]: [f64; 2],
) -> Result<Option<f64>, AppError> {
    let (w1, w2) = (0.5 * (wlo + whi), whi);
    let (e1, e2) = (at(angle, w1)?, at(angle, w2)?);
    if e1.slack || e2.slack || e2.effort_n == e1.effort_n {
        return Ok(None);
    }
    let slope = (e2.effort_n - e1.effort_n) / (w2 - w1);
    let w = w2 + (target - e2.effort_n) / slope;
    Ok((wlo..=whi).contains(&w).then_some(w))
}

/// `name` as one muscle: an unknown name is refused as `/effort` refuses it; a group is not one
/// muscle's surface.
fn single_muscle(name: &str) -> Result<Muscle, AppError> {
    if name.is_empty() {
        return Err(AppError::malformed(
            "muscle",
            "query parameter 'muscle' is empty",
        ));
    }
    match parse_selection(name)? {
        MuscleSelection::One(muscle) => Ok(muscle),
        group => Err(AppError::Malformed {
            parameter: "muscle".into(),
            detail: format!(
                "a surface is one muscle's: '{group}' is a group; name one of its muscles"
            ),
            valid: Some(group.muscles().iter().map(|m| m.id().to_string()).collect()),
        }),
    }
}

/// The ids and aliases that name one muscle (what a surface accepts).
pub fn single_muscle_names() -> Vec<&'static str> {
    Muscle::ALL
        .iter()
        .flat_map(|m| std::iter::once(m.id()).chain(m.aliases().iter().copied()))
        .collect()
}
