//! `app::limits` (`GET /limits`, `elbow-effort limits`): the paper's own example, and a
//! property test over seeded random muscles, loads, limits, datasets and methods checked
//! against `/effort`'s own evaluation.

use elbow_effort::app::limits::{limits, LimitsAnswer, LimitsInput};
use elbow_effort::dataset::{Method, MuscleMask, Sharing};
use elbow_effort::muscles::Muscle;

use crate::support::{effort_n, Seeded, Setting, DATASETS, METHODS, NO_FE, REGISTRY};

fn answer(input: LimitsInput) -> LimitsAnswer {
    limits(
        &REGISTRY,
        &NO_FE,
        &input.validate().expect("a valid question"),
    )
    .expect("an answer")
}

fn input<'a>(muscle: &'a str, load_n: f64, max_effort_n: f64, setting: Setting) -> LimitsInput<'a> {
    LimitsInput {
        muscle,
        load_n: Some(load_n),
        mass_kg: None,
        max_effort_n: Some(max_effort_n),
        max_utilization: None,
        dataset: Some(setting.dataset),
        method: setting.method,
        include_forearm: setting.include_forearm,
        extrapolate: false,
        sharing: Sharing::Fe,
        without: MuscleMask::EMPTY,
    }
}

/// The paper's example: the lateral triceps at W = 150 N (forearm included in the load) needs
/// more than 200 N between about 65° and 130°.
#[test]
fn the_papers_lateral_triceps_example_comes_out() {
    let setting = Setting {
        dataset: "paper",
        method: Method::Curve,
        include_forearm: false,
    };
    let a = answer(input("lateral_triceps", 150.0, 200.0, setting));
    assert_eq!(a.exceeded_deg.len(), 1, "{a:?}");
    let [lo, hi] = a.exceeded_deg[0];
    println!("paper example: exceeded over {lo:.4}°–{hi:.4}°");
    assert!(
        (lo - 65.0).abs() <= 5.0 && (hi - 130.0).abs() <= 5.0,
        "{lo}–{hi}"
    );
    assert_eq!(a.within_deg, vec![[44.0, lo], [hi, 164.0]]);
    for end in [lo, hi] {
        let e = effort_n(setting, "lateral_triceps", end, 150.0);
        assert!((e - 200.0).abs() <= 1e-6, "{end}°: {e} N");
    }
}

/// Checks one muscle's answer against `/effort`: at every interior end the effort equals the
/// limit to 0.1 N (or, where the effort jumps there — the surface method's W = 0, below which
/// the muscle is slack — the limit lies between the two sides), and at nine points inside every
/// interval it is on the stated side.
/// Answers the number of interior ends checked and the largest |effort − limit| at them.
fn check_muscle(a: &LimitsAnswer, setting: Setting, limit_n: f64) -> (usize, f64) {
    let muscle = a.muscle.as_str();
    let e = |angle: f64| effort_n(setting, muscle, angle, a.load_n);
    let [lo, hi] = a.angle_range_deg;
    let mut ends = 0;
    let mut worst: f64 = 0.0;
    for &[from, to] in a.within_deg.iter().chain(&a.exceeded_deg) {
        for end in [from, to] {
            if end == lo || end == hi {
                continue;
            }
            ends += 1;
            let (left, right) = (e(end - 1e-6), e(end + 1e-6));
            if (left - right).abs() > 0.1 {
                let (low, high) = (left.min(right), left.max(right));
                assert!(low <= limit_n && limit_n <= high, "{a:?}: jump at {end}°");
            } else {
                let at = e(end);
                worst = worst.max((at - limit_n).abs());
                assert!((at - limit_n).abs() <= 0.1, "{a:?}: {at} N at {end}°");
            }
        }
    }
    for (intervals, within) in [(&a.within_deg, true), (&a.exceeded_deg, false)] {
        for &[from, to] in intervals {
            for k in 1..10 {
                let angle = from + (to - from) * k as f64 / 10.0;
                let value = e(angle);
                assert_eq!(
                    value <= limit_n,
                    within,
                    "{a:?}: {value} N at {angle}° (limit {limit_n})"
                );
            }
        }
    }
    (ends, worst)
}

/// The two lists partition the range: ascending, disjoint, alternating, covering it.
fn check_partition(a: &LimitsAnswer) {
    let mut all: Vec<[f64; 2]> = a
        .within_deg
        .iter()
        .chain(&a.exceeded_deg)
        .copied()
        .collect();
    all.sort_by(|x, y| x[0].total_cmp(&y[0]));
    assert_eq!(
        all.first().map(|i| i[0]),
        Some(a.angle_range_deg[0]),
        "{a:?}"
    );
    assert_eq!(
        all.last().map(|i| i[1]),
        Some(a.angle_range_deg[1]),
        "{a:?}"
    );
    for pair in all.windows(2) {
        assert_eq!(pair[0][1], pair[1][0], "{a:?}");
        assert!(pair[0][0] < pair[0][1], "{a:?}");
    }
}

#[test]
fn interval_ends_meet_the_limit_and_every_interval_is_on_its_side() {
    let mut rng = Seeded::new(0x0011_A175);
    let (mut cases, mut ends, mut worst) = (0, 0, 0.0_f64);
    for _ in 0..400 {
        let muscle = rng.pick(&Muscle::ALL);
        let setting = Setting {
            dataset: rng.pick(&DATASETS),
            method: rng.pick(&METHODS),
            include_forearm: rng.pick(&[true, false]),
        };
        if !REGISTRY.get(setting.dataset).unwrap().has_muscle(muscle) {
            continue;
        }
        let choices = [0.0, 5.0, rng.uniform(0.0, 40.0), rng.uniform(0.0, 600.0)];
        let load_n = rng.pick(&choices);
        // A limit that cuts the effort curve somewhere: between its extremes over the range
        // (sampled here only to choose the limit, not to check anything).
        let samples: Vec<f64> = (0..=12)
            .map(|k| effort_n(setting, muscle.id(), 44.0 + 10.0 * k as f64, load_n))
            .collect();
        let (min, max) = samples
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
        let limit_n = rng.uniform(min.max(0.5), (max * 1.05).max(1.0));
        let a = answer(input(muscle.id(), load_n, limit_n, setting));
        check_partition(&a);
        let (checked, error) = check_muscle(&a, setting, limit_n);
        ends += checked;
        worst = worst.max(error);
        cases += 1;
    }
    println!("limits: {cases} cases, {ends} interior ends, worst |effort − limit| {worst:.3e} N");
    // The draw must exercise crossings, not only ranges wholly on one side.
    assert!(
        cases > 300 && ends > 300,
        "{cases} cases, {ends} interior ends"
    );
}

/// A group: within where every member is within its own limit (a fraction of its Fmax), and
/// each member's answer is the one asked alone.
#[test]
fn a_group_is_within_where_every_member_is() {
    let mut rng = Seeded::new(0x6A0_u64);
    for _ in 0..24 {
        let group = rng.pick(&["flexors", "extensors", "all"]);
        let setting = Setting {
            dataset: rng.pick(&DATASETS),
            method: rng.pick(&METHODS),
            include_forearm: rng.pick(&[true, false]),
        };
        let load_n = rng.uniform(20.0, 400.0);
        let u = rng.uniform(0.05, 0.6);
        let group_input = LimitsInput {
            max_effort_n: None,
            max_utilization: Some(u),
            ..input(group, load_n, 1.0, setting)
        };
        let a = answer(group_input);
        check_partition(&a);
        assert_eq!(a.limit_n, None);
        let members = a.by_muscle.as_ref().unwrap();
        for m in members {
            let alone = answer(LimitsInput {
                muscle: &m.muscle,
                ..group_input
            });
            assert_eq!(&alone, m);
        }
        let within_all = |angle: f64| {
            members.iter().all(|m| {
                let muscle: Muscle = m.muscle.parse().unwrap();
                effort_n(setting, &m.muscle, angle, load_n) <= u * muscle.max_isometric_force_n()
            })
        };
        for (intervals, within) in [(&a.within_deg, true), (&a.exceeded_deg, false)] {
            for &[from, to] in intervals {
                for k in 1..10 {
                    let angle = from + (to - from) * k as f64 / 10.0;
                    assert_eq!(within_all(angle), within, "{group} {a:?} at {angle}°");
                }
            }
        }
    }
}

#[test]
fn exactly_one_limit_is_required() {
    let setting = Setting {
        dataset: "paper",
        method: Method::Curve,
        include_forearm: true,
    };
    let both = LimitsInput {
        max_utilization: Some(0.5),
        ..input("brachialis", 100.0, 200.0, setting)
    };
    let err = both.validate().unwrap_err();
    assert_eq!(
        err.to_string(),
        "give either max_effort or max_utilization, not both"
    );
    let neither = LimitsInput {
        max_effort_n: None,
        ..input("brachialis", 100.0, 200.0, setting)
    };
    assert!(neither
        .validate()
        .unwrap_err()
        .to_string()
        .contains("is required"));
    for u in [0.0, 1.5, f64::NAN] {
        let bad = LimitsInput {
            max_effort_n: None,
            max_utilization: Some(u),
            ..input("brachialis", 100.0, 200.0, setting)
        };
        assert!(bad.validate().is_err(), "{u}");
    }
}
