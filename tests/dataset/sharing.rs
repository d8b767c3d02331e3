//! The sharing criteria (`src/dataset/sharing.rs`) on the real model geometry:
//!
//! - `static_optimization` is checked by its optimality conditions, not by its algorithm: the
//!   problem is a strictly convex quadratic programme, so forces that satisfy the KKT
//!   conditions (primal feasibility, stationarity with one multiplier for the moment balance,
//!   complementary slackness on both bounds) are *the* optimum, whatever produced them. A wrong
//!   breakpoint walk, a wrong sign of an arm or a muscle missing from the balance fails them.
//! - `rigid` is checked against the FE itself in its own limit: with rods 100× softer than
//!   the model's, the bones are rigid next to them and the FE's rod forces must tend to
//!   k_i·r_i·M / Σ k_j·r_j². This catches a wrong stiffness (E·A/L with the wrong L), a wrong
//!   moment arm or a wrong external moment, which the FE computes independently.

use elbow_effort::app::effort::{evaluate, EffortInput, EffortResponse};
use elbow_effort::app::error::AppError;
use elbow_effort::dataset::fe::dataset_from_sweep;
use elbow_effort::dataset::sharing::direction_of;
use elbow_effort::dataset::{DatasetKind, EffortQuery, Method, MuscleMask, QueryError, Sharing};
use elbow_effort::model::ModelFile;
use elbow_effort::muscles::{Muscle, MuscleGroup, MuscleSelection};
use elbow_effort::sweep::{self, SweepSettings};

use crate::support::REGISTRY;

fn query(angle_deg: f64, load_n: f64, sharing: Sharing, without: MuscleMask) -> EffortQuery {
    EffortQuery {
        angle_deg,
        load_n,
        method: Method::Curve,
        include_forearm: true,
        extrapolate: false,
        sharing,
        without,
    }
}

/// The KKT conditions of min Σ (F_i/Fmax_i)² s.t. Σ F_i·r_i = M, 0 ≤ F_i ≤ Fmax_i, for the
/// `fe` dataset's geometry at `angle_deg` and `load_n`; returns how many muscles are at Fmax.
fn assert_kkt(group: MuscleGroup, angle_deg: f64, load_n: f64, without: MuscleMask) -> usize {
    let dataset = REGISTRY.get("fe").unwrap();
    let q = query(angle_deg, load_n, Sharing::StaticOptimization, without);
    let answers = dataset.efforts(MuscleSelection::Group(group), &q).unwrap();
    let (levers, _) = dataset
        .levers_for(answers[0].muscle, angle_deg, &q)
        .unwrap();
    assert_eq!(levers.len(), answers.len(), "one answer per lever");
    // The answers in the levers' order.
    let efforts: Vec<_> = levers
        .iter()
        .map(|l| {
            answers
                .iter()
                .find(|e| e.muscle == l.muscle)
                .unwrap()
                .clone()
        })
        .collect();
    let geometry = dataset.geometry.as_ref().unwrap();
    let moment = geometry.external_moment_nmm(angle_deg, group, load_n, true);
    let d = direction_of(group);
    if d * moment <= 0.0 {
        // The moment is the other group's to hold: this one is slack, every muscle at 0.
        assert!(
            efforts.iter().all(|e| e.effort_n == 0.0 && e.slack),
            "{efforts:?}"
        );
        return 0;
    }
    // Primal feasibility: the bounds exactly, the balance to 1e-9 of the moment.
    let mut held = 0.0;
    for (lever, e) in levers.iter().zip(&efforts) {
        assert_eq!(lever.muscle, e.muscle);
        assert!(e.effort_n >= 0.0 && e.effort_n <= lever.fmax_n, "{e:?}");
        assert_eq!(e.activation, Some(e.effort_n / lever.fmax_n));
        held += e.effort_n * lever.moment_arm_mm;
    }
    assert!(
        (held - moment).abs() <= 1e-9 * moment.abs(),
        "{group} {angle_deg}° {load_n} N: Σ F·r = {held} vs M = {moment}"
    );
    // Stationarity: 2F_i/Fmax_i² = λ·ρ_i + μ_lo,i − μ_hi,i with μ ≥ 0 and complementary
    // slackness; λ from the muscles strictly between their bounds.
    let gradient = |f: f64, fmax: f64| 2.0 * f / (fmax * fmax);
    let interior: Vec<f64> = levers
        .iter()
        .zip(&efforts)
        .filter(|(l, e)| e.effort_n > 0.0 && e.effort_n < l.fmax_n)
        .map(|(l, e)| gradient(e.effort_n, l.fmax_n) / (d * l.moment_arm_mm))
        .collect();
    let mut saturated = 0;
    if let Some(&lambda) = interior.first() {
        for other in &interior {
            assert!(
                (other - lambda).abs() <= 1e-9 * lambda,
                "one multiplier: {interior:?}"
            );
        }
        for (l, e) in levers.iter().zip(&efforts) {
            let arm = d * l.moment_arm_mm;
            if e.effort_n == 0.0 {
                // At the lower bound: μ_lo = ∇ − λρ = −λρ ≥ 0.
                assert!(-lambda * arm >= 0.0, "{e:?} at 0 with arm {arm}");
            } else if e.effort_n == l.fmax_n {
                // At the upper bound: μ_hi = λρ − ∇ ≥ 0.
                let mu = lambda * arm - gradient(l.fmax_n, l.fmax_n);
                assert!(mu >= -1e-9 * lambda * arm, "{e:?}: μ_hi = {mu}");
                saturated += 1;
            }
        }
    } else {
        saturated = efforts.iter().filter(|e| e.effort_n == e.fmax_n).count();
    }
    saturated
}

#[test]
fn static_optimization_meets_its_optimality_conditions_over_angles_loads_and_muscle_sets() {
    let mut saturated_cases = 0;
    let mut cases = 0;
    let arm26 = MuscleMask::parse("brachioradialis").unwrap();
    let no_lateral = MuscleMask::parse("lateral_triceps").unwrap();
    for angle in [44.0, 64.0, 94.0, 119.0, 144.0, 164.0] {
        for load in [0.0, 20.0, 60.0, 120.0, 150.0] {
            for (group, without) in [
                (MuscleGroup::Flexors, MuscleMask::EMPTY),
                (MuscleGroup::Flexors, arm26),
                (MuscleGroup::Extensors, MuscleMask::EMPTY),
                (MuscleGroup::Extensors, no_lateral),
            ] {
                let dataset = REGISTRY.get("fe").unwrap();
                let q = query(angle, load, Sharing::StaticOptimization, without);
                let probe = group.muscles().find(|m| !without.contains(*m)).unwrap();
                match dataset.effort(probe, &q) {
                    Ok(_) => {
                        if assert_kkt(group, angle, load, without) > 0 {
                            saturated_cases += 1;
                        }
                        cases += 1;
                    }
                    // Beyond capacity is its own test; here it must at least be a real limit.
                    Err(QueryError::BeyondCapacity { max_load_n, .. }) => {
                        assert!(max_load_n < load, "{max_load_n} ≥ {load}")
                    }
                    Err(other) => panic!("{other}"),
                }
            }
        }
    }
    assert!(cases >= 100, "{cases} cases");
    assert!(saturated_cases > 0, "no case reached a bound at Fmax");
}

#[test]
fn a_muscle_saturates_at_fmax_and_a_load_beyond_the_group_answers_the_largest_it_can_hold() {
    let dataset = REGISTRY.get("fe").unwrap();
    let arm26 = MuscleMask::parse("brachioradialis").unwrap();
    let angle = 94.0;
    // The largest load the arm26 flexors can hold at Fmax, from the error itself…
    let too_much = query(angle, 1000.0, Sharing::StaticOptimization, arm26);
    let Err(QueryError::BeyondCapacity { max_load_n, .. }) =
        dataset.effort(Muscle::Brachialis, &too_much)
    else {
        panic!("1000 N at the wrist is beyond three flexors at Fmax")
    };
    // … is the load at which Σ Fmax_i·r_i equals the moment, computed here from the levers.
    let geometry = dataset.geometry.as_ref().unwrap();
    let (levers, _) = dataset
        .levers_for(Muscle::Brachialis, angle, &too_much)
        .unwrap();
    let capacity: f64 = levers
        .iter()
        .map(|l| l.fmax_n * l.moment_arm_mm.max(0.0))
        .sum();
    let per_newton = geometry.load_moment_nmm(angle, MuscleGroup::Flexors, 1.0);
    let forearm = geometry.external_moment_nmm(angle, MuscleGroup::Flexors, 0.0, true);
    let expected = (capacity - forearm) / per_newton;
    assert!(
        (max_load_n - expected).abs() < 1e-9 * expected,
        "{max_load_n} vs {expected}"
    );
    // Just under it, every muscle is at (or next to) Fmax; well under it, the strongest lever
    // (largest r·Fmax) saturates first while the others are still inside their bounds.
    let near = query(
        angle,
        max_load_n * (1.0 - 1e-12),
        Sharing::StaticOptimization,
        arm26,
    );
    for e in dataset
        .efforts(MuscleSelection::Group(MuscleGroup::Flexors), &near)
        .unwrap()
    {
        assert!((e.effort_n - e.fmax_n).abs() < 1e-6 * e.fmax_n, "{e:?}");
    }
    let saturating = (1..200)
        .map(|k| max_load_n * k as f64 / 200.0)
        .find(|&load| assert_kkt(MuscleGroup::Flexors, angle, load, arm26) == 1)
        .expect("a load with exactly one muscle at Fmax");
    let strongest = levers
        .iter()
        .max_by(|a, b| (a.fmax_n * a.moment_arm_mm).total_cmp(&(b.fmax_n * b.moment_arm_mm)))
        .unwrap()
        .muscle;
    let q = query(angle, saturating, Sharing::StaticOptimization, arm26);
    let at = dataset.effort(strongest, &q).unwrap();
    assert_eq!(
        at.effort_n, at.fmax_n,
        "{strongest} saturates first: {at:?}"
    );
    assert_eq!(at.activation, Some(1.0));
}

#[test]
fn rigid_is_the_fe_in_the_rigid_limit_within_three_percent() {
    let mut file = ModelFile::default_model();
    // Rods 100× softer: next to them the bones are rigid (issue 11's limit).
    file.rod.young_mpa *= 0.01;
    let settings = SweepSettings {
        angles_deg: vec![44.0, 94.0, 144.0],
        ..SweepSettings::of_model(&file)
    };
    let result = sweep::run(&file, &settings, &sweep::Silent).unwrap();
    let dataset = dataset_from_sweep(
        "soft-rods",
        "rods ×0.01",
        DatasetKind::Job,
        &result,
        Some(&file),
    )
    .unwrap();
    let mut compared = 0;
    let mut worst = 0.0_f64;
    for row in &result.rows {
        if row.force_n <= 20.0 {
            continue;
        }
        let q = query(
            row.angle_deg,
            settings.load_n,
            Sharing::Rigid,
            MuscleMask::EMPTY,
        );
        let rigid = dataset.effort(row.muscle, &q).unwrap().effort_n;
        let rel = (rigid - row.force_n).abs() / row.force_n;
        assert!(
            rel < 0.03,
            "{} at {}°: rigid {rigid:.2} N vs FE {:.2} N ({:.2}%)",
            row.muscle,
            row.angle_deg,
            row.force_n,
            100.0 * rel
        );
        compared += 1;
        worst = worst.max(rel);
    }
    eprintln!(
        "rigid vs FE with rods ×0.01: {compared} forces over 20 N, worst {:.3}%",
        100.0 * worst
    );
    assert!(compared >= 15, "{compared} muscles over 20 N");
}

fn effort_input(
    muscle: &str,
    sharing: Sharing,
    without: &str,
    dataset: &str,
) -> EffortInput<'static> {
    EffortInput {
        muscle: Box::leak(muscle.to_string().into_boxed_str()),
        angle_deg: Some(94.0),
        flexion_deg: None,
        load_n: Some(150.0),
        mass_kg: None,
        dataset: Some(Box::leak(dataset.to_string().into_boxed_str())),
        method: Method::Curve,
        include_forearm: true,
        extrapolate: false,
        sharing,
        without: MuscleMask::parse(without).unwrap(),
    }
}

fn refusal(input: EffortInput<'_>) -> (String, String) {
    let err = input
        .validate()
        .and_then(|request| evaluate(&REGISTRY, &request))
        .expect_err("refused");
    match err {
        AppError::OutOfRange { parameter, detail }
        | AppError::Malformed {
            parameter, detail, ..
        }
        | AppError::NotFound {
            parameter, detail, ..
        } => (parameter, detail),
        other => panic!("{other:?}"),
    }
}

#[test]
fn every_answer_names_its_sharing_and_the_refusals_say_why() {
    for sharing in [Sharing::Fe, Sharing::Rigid, Sharing::StaticOptimization] {
        let request = effort_input("all", sharing, "", "fe").validate().unwrap();
        let EffortResponse::Group(group) = evaluate(&REGISTRY, &request).unwrap() else {
            panic!("a group")
        };
        assert_eq!(group.results.len(), 7);
        assert!(group.results.iter().all(|e| e.sharing == sharing));
    }
    // Left out: omitted from a group, and named.
    let request = effort_input("flexors", Sharing::Rigid, "BRD", "fe")
        .validate()
        .unwrap();
    let EffortResponse::Group(group) = evaluate(&REGISTRY, &request).unwrap() else {
        panic!("a group")
    };
    assert_eq!(group.results.len(), 3);
    assert!(group
        .results
        .iter()
        .all(|e| e.muscle != Muscle::Brachioradialis && e.without == [Muscle::Brachioradialis]));
    let (parameter, detail) = refusal(effort_input("flexors", Sharing::Rigid, "", "paper"));
    assert_eq!(parameter, "sharing");
    assert!(detail.contains("has none"), "{detail}");
    let (parameter, _) = refusal(effort_input("flexors", Sharing::Fe, "brachialis", "fe"));
    assert_eq!(parameter, "without");
    let (parameter, _) = refusal(effort_input(
        "brachialis",
        Sharing::StaticOptimization,
        "brachialis",
        "fe",
    ));
    assert_eq!(parameter, "muscle");
    let (parameter, detail) = refusal(effort_input(
        "flexors",
        Sharing::StaticOptimization,
        "long_biceps,short_biceps,brachioradialis",
        "fe",
    ));
    assert_eq!(parameter, "load");
    assert!(
        detail.contains("the largest load they can hold there is"),
        "{detail}"
    );
}
