//! The `fe` dataset the service starts from: the shipped fixture is current and is exactly what
//! the engine computes, its fits reproduce the sweep, and its statics close.

use elbow_effort::dataset::fe::{fe_dataset, matching_sweep, FeFixture, FE_FIXTURE_JSON};
use elbow_effort::fit::curve::evaluate_monomial;
use elbow_effort::model::ModelFile;
use elbow_effort::sweep::{self, SweepSettings};

fn fixture() -> FeFixture {
    serde_json::from_str(FE_FIXTURE_JSON).expect("fixtures/fe_sweep.json parses")
}

#[test]
fn the_shipped_fixture_is_keyed_to_the_current_model_and_engine() {
    let file = ModelFile::default_model();
    let key = SweepSettings::of_model(&file).cache_key(&file);
    assert!(
        matching_sweep(FE_FIXTURE_JSON, &key).is_some(),
        "fixtures/fe_sweep.json is stale (key {} ≠ {key}): regenerate it with \
         `cargo run --release -- sweep --out fixtures/fe_sweep.json`",
        fixture().sweep.key
    );
}

#[test]
fn the_fixture_is_what_the_engine_computes() {
    let file = ModelFile::default_model();
    let shipped = fixture();
    let fresh = sweep::run(&file, &SweepSettings::of_model(&file), &sweep::Silent).unwrap();
    assert_eq!(fresh.rows.len(), shipped.sweep.rows.len());
    for (a, b) in fresh.rows.iter().zip(&shipped.sweep.rows) {
        assert_eq!(
            (a.angle_deg, a.muscle, a.load_case),
            (b.angle_deg, b.muscle, b.load_case)
        );
        // Sequential runs are bit-identical; sweeps running concurrently in one process (as the
        // tests here do) can get other METIS orderings and differ by round-off (seen: 4e-11).
        let rel = (a.force_n - b.force_n).abs() / b.force_n.abs().max(1.0);
        assert!(
            rel < 1e-9,
            "{} {}°: {} vs shipped {}",
            a.muscle,
            a.angle_deg,
            a.force_n,
            b.force_n
        );
        assert!((a.per_newton - b.per_newton).abs() < 1e-9 * b.per_newton.abs().max(1e-3));
    }
    // The fits stored beside the sweep are the ones the service makes from it.
    let refit = fe_dataset(&shipped.sweep).unwrap().fits;
    for (muscle, fit) in &shipped.fits {
        let ours = &refit[muscle];
        for (a, b) in fit.curve.coefficients.iter().zip(&ours.curve.coefficients) {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1e-12),
                "{muscle}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn published_coefficients_reproduce_the_sweep_within_the_fit_residual() {
    let shipped = fixture();
    let dataset = fe_dataset(&shipped.sweep).unwrap();
    for (muscle, fit) in &dataset.fits {
        let c = &fit.curve;
        let rows: Vec<_> = dataset
            .rows
            .iter()
            .filter(|r| r.muscle == *muscle)
            .collect();
        assert_eq!(rows.len(), 13);
        // Each residual is at most sqrt(SSE); the monomials in α (degrees) are evaluated plainly,
        // so this also checks the conversion from the scaled basis.
        for r in &rows {
            let value = evaluate_monomial(&c.coefficients, r.angle_deg);
            let residual = (value - r.force_n).abs();
            assert!(
                residual <= c.statistics.sse.sqrt() + 1e-6 * r.force_n.abs(),
                "{muscle} {}°: {value} vs {}",
                r.angle_deg,
                r.force_n
            );
        }
        // Smooth curves fit well; the brachialis' has a kink where its path starts to wrap
        // (α ≈ 135°), which a degree-6 polynomial rounds off (measured RMSE 2.7% of its peak).
        let peak = rows.iter().map(|r| r.force_n).fold(0.0, f64::max);
        assert!(
            c.statistics.rmse < 0.05 * peak,
            "{muscle}: RMSE {} of peak {peak}",
            c.statistics.rmse
        );
    }
}

#[test]
fn every_shipped_solve_closes_its_statics() {
    for s in &fixture().sweep.solves {
        let supplied = s.muscle_moment_nmm + s.joint_moment_nmm;
        let rel = (supplied - s.external_moment_nmm).abs() / s.external_moment_nmm.abs();
        assert!(rel < 0.005, "{}° {}: {s:?}", s.angle_deg, s.load_case);
    }
}

#[test]
fn the_linear_split_rebuilds_the_table_forces() {
    // F(150 N) = F_gravity + 150·F_per_newton, exactly (the model is linear).
    let shipped = fixture();
    for r in &shipped.sweep.rows {
        let rebuilt = r.gravity_n + shipped.sweep.settings.load_n * r.per_newton;
        assert!(
            (rebuilt - r.force_n).abs() < 1e-9 * r.force_n.abs().max(1.0),
            "{r:?}"
        );
    }
}

#[test]
fn a_stale_fixture_is_recomputed_then_cached_and_reused() {
    use elbow_effort::dataset::fe::{sweep_from_fixture_cache_or_engine, FeOrigin};
    let file = ModelFile::default_model();
    // Another mesh size, two angles: the shipped fixture's key cannot match.
    let settings = SweepSettings {
        h_mm: 8.0,
        angles_deg: vec![60.0, 120.0],
        ..SweepSettings::of_model(&file)
    };
    let dir = tempfile::tempdir().unwrap();
    let stages = std::sync::Mutex::new(Vec::<String>::new());
    let record = |stage: &str, _fraction: f64| -> Result<(), String> {
        stages.lock().unwrap().push(stage.to_string());
        Ok(())
    };
    let (first, origin) =
        sweep_from_fixture_cache_or_engine(&file, &settings, FE_FIXTURE_JSON, dir.path(), &record)
            .unwrap();
    let FeOrigin::Computed(path) = origin else {
        panic!("expected a computation, got {origin:?}")
    };
    assert!(
        path.exists(),
        "the computed sweep is cached at {}",
        path.display()
    );
    assert!(
        stages.lock().unwrap().iter().any(|s| s == "factorizing"),
        "progress was reported"
    );
    let (second, origin) = sweep_from_fixture_cache_or_engine(
        &file,
        &settings,
        FE_FIXTURE_JSON,
        dir.path(),
        &sweep::Silent,
    )
    .unwrap();
    assert_eq!(origin, FeOrigin::Cache(path));
    assert_eq!(first.rows, second.rows);
    assert_eq!(first.rows.len(), 2 * 7);
}
