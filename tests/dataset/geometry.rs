//! The datasets' model geometry: every effort answer's `elbow_moment_nm` is the external moment
//! of the FE solves at the sweep's angles, the meshed model's own external moment at any other
//! angle, affine in the load, and `null` where a dataset has no geometry (`paper`).

use elbow_effort::app::effort::{evaluate, EffortInput, EffortResponse};
use elbow_effort::dataset::fe::{FeFixture, FE_FIXTURE_JSON};
use elbow_effort::dataset::{Effort, Method, MuscleMask, Sharing};
use elbow_effort::model::fe::ElbowFe;
use elbow_effort::model::ModelFile;
use elbow_effort::muscles::MuscleGroup;

use crate::support::REGISTRY;

fn efforts(dataset: &str, angle_deg: f64, load_n: f64, include_forearm: bool) -> Vec<Effort> {
    let input = EffortInput {
        muscle: "all",
        angle_deg: Some(angle_deg),
        flexion_deg: None,
        load_n: Some(load_n),
        mass_kg: None,
        dataset: Some(dataset),
        method: Method::Curve,
        include_forearm,
        extrapolate: true,
        sharing: Sharing::Fe,
        without: MuscleMask::EMPTY,
    };
    match evaluate(&REGISTRY, &input.validate().unwrap()).unwrap() {
        EffortResponse::Group(g) => g.results,
        EffortResponse::One(one) => vec![one],
    }
}

/// The moment a group's answers carry at an angle and load.
fn moment_nm(angle_deg: f64, group: MuscleGroup, load_n: f64, include_forearm: bool) -> f64 {
    let all = efforts("fe", angle_deg, load_n, include_forearm);
    let moments: Vec<f64> = all
        .iter()
        .filter(|e| e.group == group)
        .map(|e| e.elbow_moment_nm.expect("the fe dataset has its geometry"))
        .collect();
    assert!(moments.windows(2).all(|w| w[0] == w[1]), "{moments:?}");
    moments[0]
}

/// At every solve of the sweep (13 angles × 2 load cases, 150 N with the forearm's weight) the
/// answer's moment is the solve's external moment, to 1e-6 N·m (the FE statics print 1e-9
/// relative; the geometry recovers the forearm's centre of mass from these rows by least
/// squares, 2 unknowns from 26 equations, so this holds only if the rows are rigid posing).
#[test]
fn the_moment_at_the_sweep_angles_is_the_solves_external_moment() {
    let fe = REGISTRY.get("fe").unwrap();
    let balance = fe.balance.as_ref().unwrap();
    assert_eq!(balance.len(), 26);
    let reference = fe.info.load_model.reference_load_n;
    for row in balance {
        let got = moment_nm(row.angle_deg, row.load_case, reference, true);
        let want = row.external_moment_nmm / 1000.0;
        assert!(
            (got - want).abs() <= 1e-6,
            "{} {}°: {got} vs {want}",
            row.load_case,
            row.angle_deg
        );
    }
}

/// At any angle the moment is affine in the load: equal steps of load, equal steps of moment;
/// the flexors' (load down) grows with the load and the extensors' (load up) falls.
#[test]
fn the_moment_is_affine_in_the_load_at_any_angle() {
    for angle in [30.0, 61.3, 99.9, 151.0, 175.0] {
        for group in [MuscleGroup::Flexors, MuscleGroup::Extensors] {
            let m: Vec<f64> = [0.0, 100.0, 200.0, 350.0]
                .iter()
                .map(|&load| moment_nm(angle, group, load, true))
                .collect();
            let slope = (m[1] - m[0]) / 100.0;
            for (k, load) in [100.0, 200.0, 350.0].into_iter().enumerate() {
                let predicted = m[0] + slope * load;
                assert!(
                    (m[k + 1] - predicted).abs() <= 1e-9,
                    "{angle}° {group}: {m:?}"
                );
            }
            match group {
                MuscleGroup::Flexors => assert!(slope > 0.0, "{angle}°"),
                MuscleGroup::Extensors => assert!(slope < 0.0, "{angle}°"),
            }
            // Without the forearm `load` is W itself: no load, no moment.
            assert_eq!(moment_nm(angle, group, 0.0, false), 0.0);
        }
    }
}

#[test]
fn the_papers_dataset_has_no_moment() {
    for e in efforts("paper", 94.0, 150.0, true) {
        assert_eq!(e.elbow_moment_nm, None, "{}", e.muscle);
        assert_eq!(e.flexion_deg, 86.0);
    }
}

/// Off the sweep's angles, against the meshed model itself: the FE engine's own external
/// moment (wrist load and the meshed forearm's weight at its true centre of mass, which the
/// dataset never sees — it recovers it from 26 balance rows) at the sweep's mesh size and joint.
/// Without the forearm, the moment is the load's part alone: ext(L) − ext(0). Tolerance 1e-6
/// N·m: both are closed forms of the same rigid posing; the recovered centre of mass carries
/// only the round-off of the rows it was fitted to (printed to 1e-9 relative).
#[test]
fn the_moment_at_any_angle_is_the_meshed_models() {
    let fixture: FeFixture = serde_json::from_str(FE_FIXTURE_JSON).unwrap();
    let settings = &fixture.sweep.settings;
    let file = ModelFile::default_model();
    let elbow = ElbowFe::build(&file, settings.h_mm, settings.joint).unwrap();
    let mut worst: f64 = 0.0;
    for angle in [44.0, 50.5, 61.3, 88.8, 99.9, 127.2, 151.0, 164.0] {
        for group in [MuscleGroup::Flexors, MuscleGroup::Extensors] {
            for load in [0.0, 35.0, 150.0, 480.0] {
                let with = elbow.external_moment_nmm(angle, group, load) / 1000.0;
                let without = with - elbow.external_moment_nmm(angle, group, 0.0) / 1000.0;
                for (include_forearm, want) in [(true, with), (false, without)] {
                    let got = moment_nm(angle, group, load, include_forearm);
                    worst = worst.max((got - want).abs());
                    assert!(
                        (got - want).abs() <= 1e-6,
                        "{group} {angle}° {load} N forearm={include_forearm}: {got} vs {want}"
                    );
                }
            }
        }
    }
    println!("elbow moment vs the meshed model: worst error {worst:.3e} N·m");
}
