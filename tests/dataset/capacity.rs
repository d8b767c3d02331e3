//! `app::capacity` (`GET /capacity`, `elbow-effort capacity`): the largest load against the
//! paper's own curve, and a property test over seeded random muscles, angles, limits, datasets
//! and methods checked against `/effort`'s own evaluation.

use elbow_effort::app::capacity::{capacity, CapacityAnswer, CapacityInput};
use elbow_effort::dataset::query::MAX_LOAD_N;
use elbow_effort::dataset::{Method, MuscleMask, Sharing};
use elbow_effort::muscles::Muscle;

use crate::support::{effort_n, Seeded, Setting, DATASETS, METHODS, NO_FE, REGISTRY};

fn input<'a>(muscle: &'a str, angle_deg: f64, setting: Setting) -> CapacityInput<'a> {
    CapacityInput {
        muscle,
        angle_deg: Some(angle_deg),
        flexion_deg: None,
        max_effort_n: None,
        max_utilization: None,
        dataset: Some(setting.dataset),
        method: setting.method,
        include_forearm: setting.include_forearm,
        extrapolate: false,
        sharing: Sharing::Fe,
        without: MuscleMask::EMPTY,
    }
}

fn answer(input: CapacityInput) -> CapacityAnswer {
    capacity(
        &REGISTRY,
        &NO_FE,
        &input.validate().expect("a valid question"),
    )
    .expect("an answer")
}

/// On the paper's dataset without the forearm the effort is W·F₁₅₀(α)/150 (Eq. 8), so the
/// largest load at Fmax is 150·Fmax/F₁₅₀(α), with F₁₅₀ the Eq. 4 curve of Table 2's forces.
#[test]
fn the_largest_load_on_the_papers_curve_is_150_fmax_over_the_curve() {
    let paper = REGISTRY.get("paper").unwrap();
    let setting = Setting {
        dataset: "paper",
        method: Method::Curve,
        include_forearm: false,
    };
    for (muscle, fit) in &paper.fits {
        for angle in [44.0, 77.7, 119.0, 164.0] {
            let expected = 150.0 * muscle.max_isometric_force_n() / fit.curve.evaluate(angle);
            let a = answer(input(muscle.id(), angle, setting));
            assert!(a.feasible);
            let rel = (a.max_load_n - expected.min(MAX_LOAD_N)).abs() / expected;
            assert!(
                rel < 1e-9,
                "{muscle} {angle}°: {} vs {expected}",
                a.max_load_n
            );
            assert!((a.max_mass_kg - a.max_load_n / 9.81).abs() < 1e-12);
        }
    }
}

#[test]
fn the_effort_at_the_largest_load_is_the_limit() {
    let mut rng = Seeded::new(0x0CA9_AC17);
    let (mut exact, mut infeasible, mut jumps, mut worst) = (0, 0, 0, 0.0_f64);
    for _ in 0..600 {
        let muscle = rng.pick(&Muscle::ALL);
        let setting = Setting {
            dataset: rng.pick(&DATASETS),
            method: rng.pick(&METHODS),
            include_forearm: rng.pick(&[true, true, false]),
        };
        if !REGISTRY.get(setting.dataset).unwrap().has_muscle(muscle) {
            continue;
        }
        let angle = rng.uniform(44.0, 164.0);
        // Limits from a few newtons (below the forearm's own weight for some) to Fmax.
        let (max_effort_n, max_utilization) = if rng.pick(&[true, false]) {
            let choices = [rng.uniform(0.5, 15.0), rng.uniform(15.0, 1000.0)];
            (Some(rng.pick(&choices)), None)
        } else {
            (None, Some(rng.uniform(0.001, 1.0)))
        };
        let a = answer(CapacityInput {
            max_effort_n,
            max_utilization,
            ..input(muscle.id(), angle, setting)
        });
        let limit_n = a.limit_n.unwrap();
        assert_eq!(
            limit_n,
            max_effort_n
                .unwrap_or_else(|| max_utilization.unwrap() * muscle.max_isometric_force_n())
        );
        let e = |load: f64| effort_n(setting, muscle.id(), angle, load);
        assert!(a.max_load_n >= 0.0 && a.max_load_n <= MAX_LOAD_N, "{a:?}");
        if !a.feasible {
            assert_eq!(a.max_load_n, 0.0);
            assert!(e(0.0) > limit_n, "{a:?}: {} N at no load", e(0.0));
            assert!(a.reason.is_some());
            infeasible += 1;
        } else if a.max_load_n == MAX_LOAD_N {
            assert!(e(MAX_LOAD_N) <= limit_n + 0.01, "{a:?}");
        } else {
            let at = e(a.max_load_n);
            if at == 0.0 && e(a.max_load_n + 1e-6) > limit_n {
                // The surface method's slack boundary W = 0, where the effort jumps from 0 to
                // the surface's W-independent term: the largest load within is the boundary.
                jumps += 1;
            } else {
                assert!((at - limit_n).abs() <= 0.01, "{a:?}: {at} N");
                worst = worst.max((at - limit_n).abs());
                exact += 1;
            }
            // And it is the largest: a newton more is over the limit.
            assert!(e(a.max_load_n + 1.0) > limit_n, "{a:?}");
        }
    }
    println!(
        "capacity: {exact} exact, {infeasible} infeasible, {jumps} at a slack boundary; worst |effort − limit| {worst:.3e} N"
    );
    assert!(
        exact > 300 && infeasible > 5 && jumps < exact / 10,
        "{exact} exact, {infeasible} infeasible, {jumps} at a slack boundary"
    );
}

/// A group's capacity is its weakest member's, and that member is named.
#[test]
fn a_group_is_limited_by_its_weakest_member() {
    let setting = Setting {
        dataset: "fe",
        method: Method::Curve,
        include_forearm: true,
    };
    for group in ["flexors", "extensors", "all"] {
        let a = answer(input(group, 94.0, setting));
        let members = a.by_muscle.as_ref().unwrap();
        let weakest = members
            .iter()
            .min_by(|x, y| x.max_load_n.total_cmp(&y.max_load_n))
            .unwrap();
        assert_eq!(a.max_load_n, weakest.max_load_n);
        assert_eq!(a.limiting_muscle, weakest.limiting_muscle);
        assert_eq!(a.muscle, group);
        for m in members {
            assert_eq!(m, &answer(input(&m.muscle, 94.0, setting)));
        }
    }
}

/// `flexion_deg` is the same angle as `angle = 180 − flexion`; both at once is refused.
#[test]
fn flexion_is_the_angle_from_the_other_side() {
    let setting = Setting {
        dataset: "fe",
        method: Method::Surface,
        include_forearm: true,
    };
    let by_aperture = answer(input("brachialis", 119.0, setting));
    let by_flexion = answer(CapacityInput {
        angle_deg: None,
        flexion_deg: Some(61.0),
        ..input("brachialis", 0.0, setting)
    });
    assert_eq!(by_aperture, by_flexion);
    assert_eq!(by_flexion.flexion_deg, 61.0);
    let both = CapacityInput {
        flexion_deg: Some(61.0),
        ..input("brachialis", 119.0, setting)
    };
    assert_eq!(
        both.validate().unwrap_err().to_string(),
        "give either angle or flexion_deg, not both"
    );
}
