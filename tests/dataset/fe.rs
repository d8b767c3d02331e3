//! The `fe` dataset the service starts from: the shipped fixture is current and is exactly what
//! the engine computes, its fits reproduce the sweep, and its statics close.

use elbow_effort::dataset::fe::{fe_dataset, matching_sweep, FeFixture, FE_FIXTURE_JSON};
use elbow_effort::fit::curve::evaluate_monomial;
use elbow_effort::model::ModelFile;
use elbow_effort::sweep::{self, SweepSettings};

fn fixture() -> FeFixture {
    serde_json::from_str(FE_FIXTURE_JSON).expect("fixtures/fe_sweep.json parses")
}

/// How to bring the fixture back in step after a change to the engine's sources.
const REGENERATE: &str =
    "regenerate it with `cargo run --release -- sweep --out fixtures/fe_sweep.json` \
     (about 20 s on 2 cores) and commit it: its key embeds the hash of the engine's sources (src/fem, \
     src/model, src/sweep.rs, src/muscles.rs — build.rs), so any edit there, even a comment, \
     makes the shipped sweep stale and the service would recompute it at start-up";

#[test]
fn the_shipped_fixture_is_keyed_to_the_current_model_and_engine() {
    let file = ModelFile::default_model();
    let key = SweepSettings::of_model(&file).cache_key(&file);
    assert!(
        matching_sweep(FE_FIXTURE_JSON, &key).is_some(),
        "fixtures/fe_sweep.json is stale (key {} ≠ {key}, engine source hash {}): {REGENERATE}",
        fixture().sweep.key,
        sweep::ENGINE_SOURCE_HASH
    );
}

/// |a − b| ≤ rel·scale, with the names of what is compared when not.
fn close(what: &str, a: f64, b: f64, scale: f64, rel: f64) {
    assert!(
        (a - b).abs() <= rel * scale,
        "{what}: fresh {a} vs shipped {b} (tolerance {rel:e} of {scale}); {REGENERATE}"
    );
}

fn norm(v: &[f64; 3]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

// Sequential runs are bit-identical; sweeps running concurrently in one process (as the tests
// here do) can get other METIS orderings and differ by round-off (seen: 4e-11). Everything
// computed is held to 1e-9 of its own scale; meshing and masses, which no solve touches, to
// 1e-12. Only the timings are not compared.
const SOLVED: f64 = 1e-9;
const GEOMETRY: f64 = 1e-12;

#[test]
fn the_fixture_is_what_the_engine_computes() {
    let file = ModelFile::default_model();
    let shipped = fixture().sweep;
    let fresh = sweep::run(&file, &SweepSettings::of_model(&file), &sweep::Silent).unwrap();
    assert_eq!(fresh.key, shipped.key, "{REGENERATE}");
    assert_eq!(
        (&fresh.model_name, &fresh.model_hash, &fresh.settings),
        (&shipped.model_name, &shipped.model_hash, &shipped.settings)
    );
    let (m, n) = (&fresh.mesh, &shipped.mesh);
    assert_eq!(
        (m.nodes, m.tet10_elements, m.elements_over_quality_limit),
        (n.nodes, n.tet10_elements, n.elements_over_quality_limit),
        "{REGENERATE}"
    );
    close("h", m.h_mm, n.h_mm, n.h_mm, GEOMETRY);
    close(
        "worst quality",
        m.worst_quality,
        n.worst_quality,
        1.0,
        GEOMETRY,
    );
    close(
        "forearm mass",
        fresh.forearm_mass_kg,
        shipped.forearm_mass_kg,
        1.0,
        GEOMETRY,
    );
    close(
        "forearm a/b",
        fresh.forearm_com_ratio,
        shipped.forearm_com_ratio,
        1.0,
        GEOMETRY,
    );
    assert_eq!(fresh.rows.len(), shipped.rows.len(), "{REGENERATE}");
    for (a, b) in fresh.rows.iter().zip(&shipped.rows) {
        let at = format!("{} {}° {}", b.muscle, b.angle_deg, b.load_case);
        assert_eq!(
            (a.angle_deg, a.muscle, a.load_case, a.slack),
            (b.angle_deg, b.muscle, b.load_case, b.slack),
            "{at}: {REGENERATE}"
        );
        let force_scale = b.force_n.abs().max(1.0);
        close(
            &format!("{at} force"),
            a.force_n,
            b.force_n,
            force_scale,
            SOLVED,
        );
        close(
            &format!("{at} gravity part"),
            a.gravity_n,
            b.gravity_n,
            force_scale,
            SOLVED,
        );
        let per_newton_scale = b.per_newton.abs().max(1e-3);
        close(
            &format!("{at} per newton"),
            a.per_newton,
            b.per_newton,
            per_newton_scale,
            SOLVED,
        );
        close(
            &format!("{at} length"),
            a.length_mm,
            b.length_mm,
            b.length_mm,
            GEOMETRY,
        );
        let arm_scale = b.moment_arm_mm.abs().max(1.0);
        close(
            &format!("{at} moment arm"),
            a.moment_arm_mm,
            b.moment_arm_mm,
            arm_scale,
            GEOMETRY,
        );
    }
    assert_eq!(fresh.solves.len(), shipped.solves.len(), "{REGENERATE}");
    for (a, b) in fresh.solves.iter().zip(&shipped.solves) {
        let at = format!("{}° {}", b.angle_deg, b.load_case);
        assert_eq!(
            (a.angle_deg, a.load_case, &a.slack, a.tension_sets_solved),
            (b.angle_deg, b.load_case, &b.slack, b.tension_sets_solved),
            "{at}: {REGENERATE}"
        );
        // Moments on the scale of what must be supplied (the joint's is round-off about 0).
        let moment = b.external_moment_nmm.abs();
        close(
            &format!("{at} external moment"),
            a.external_moment_nmm,
            b.external_moment_nmm,
            moment,
            SOLVED,
        );
        close(
            &format!("{at} muscle moment"),
            a.muscle_moment_nmm,
            b.muscle_moment_nmm,
            moment,
            SOLVED,
        );
        close(
            &format!("{at} joint moment"),
            a.joint_moment_nmm,
            b.joint_moment_nmm,
            moment,
            SOLVED,
        );
        for k in 0..3 {
            let (ra, rb) = (a.joint_reaction_n, b.joint_reaction_n);
            close(
                &format!("{at} joint reaction {k}"),
                ra[k],
                rb[k],
                norm(&rb),
                SOLVED,
            );
            let (ua, ub) = (a.wrist_displacement_mm, b.wrist_displacement_mm);
            close(
                &format!("{at} wrist displacement {k}"),
                ua[k],
                ub[k],
                norm(&ub),
                SOLVED,
            );
        }
        assert_eq!(
            a.max_von_mises_mpa.keys().collect::<Vec<_>>(),
            b.max_von_mises_mpa.keys().collect::<Vec<_>>()
        );
        for (body, shipped_stress) in &b.max_von_mises_mpa {
            let stress = a.max_von_mises_mpa[body];
            close(
                &format!("{at} {body} von Mises"),
                stress,
                *shipped_stress,
                *shipped_stress,
                SOLVED,
            );
        }
        // The rotation on the scale of the wrist displacement over the forearm (≥ 0.1°).
        let (ra, rb) = (a.wrist_rotation_deg.unwrap(), b.wrist_rotation_deg.unwrap());
        close(
            &format!("{at} wrist rotation"),
            ra,
            rb,
            rb.abs().max(0.1),
            SOLVED,
        );
        assert_eq!(a.stresses.len(), b.stresses.len(), "{at}: {REGENERATE}");
        for (x, y) in a.stresses.iter().zip(&b.stresses) {
            let what = format!("{at} {} {:?}", y.body, y.tissue);
            assert_eq!((&x.body, x.tissue), (&y.body, y.tissue), "{what}");
            // On the scale of the body's largest stress (cartilage peaks are round-off small
            // beside their bone's).
            let scale = b.max_von_mises_mpa[&y.body];
            close(
                &what,
                x.max_von_mises_mpa,
                y.max_von_mises_mpa,
                scale,
                SOLVED,
            );
            assert_eq!(
                x.max_von_mises_away_from_spiders_mpa.is_some(),
                y.max_von_mises_away_from_spiders_mpa.is_some(),
                "{what}: {REGENERATE}"
            );
            if let (Some(p), Some(q)) = (
                x.max_von_mises_away_from_spiders_mpa,
                y.max_von_mises_away_from_spiders_mpa,
            ) {
                close(&format!("{what} away from spiders"), p, q, scale, SOLVED);
            }
        }
        // Residuals are round-off themselves: both small, not equal.
        assert!(
            a.relative_residual < 1e-9 && b.relative_residual < 1e-9,
            "{at}"
        );
        let (ra, rb) = (
            a.split_valid_loads_n.unwrap(),
            b.split_valid_loads_n.unwrap(),
        );
        close(
            &format!("{at} split valid from"),
            ra.from_n,
            rb.from_n,
            rb.from_n.max(1.0),
            SOLVED,
        );
        assert_eq!(ra.to_n.is_some(), rb.to_n.is_some(), "{at}");
        if let (Some(x), Some(y)) = (ra.to_n, rb.to_n) {
            close(&format!("{at} split valid to"), x, y, y.max(1.0), SOLVED);
        }
    }
    // The fits stored beside the sweep are the ones the service makes from it.
    let shipped = fixture();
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
fn the_linear_split_holds_for_the_slack_set_at_every_load_the_dataset_uses() {
    // The dataset answers any load w ≥ 0 with F_g + w·F_u, clamped at 0 (slack). That is the
    // FE's answer where the solve's slack set holds (its recorded range) and, below that range,
    // only if every muscle of the solve is then at or below zero — the clamp's slack answer.
    // (Direct solves at 40 and 400 N against the split: `tests/model`, and `verify`.)
    let shipped = fixture().sweep;
    let load_n = shipped.settings.load_n;
    for s in &shipped.solves {
        let range = s.split_valid_loads_n.expect("recorded");
        assert!(range.contains(load_n, 1e-12), "{s:?}");
        assert_eq!(
            range.to_n, None,
            "{}° {}: the set changes above",
            s.angle_deg, s.load_case
        );
        let rows: Vec<_> = shipped
            .rows
            .iter()
            .filter(|r| r.angle_deg == s.angle_deg && r.load_case == s.load_case)
            .collect();
        // The table force is the split at the table load (its definition, kept true).
        for r in &rows {
            let rebuilt = r.gravity_n + load_n * r.per_newton;
            assert!(
                (rebuilt - r.force_n).abs() < 1e-9 * r.force_n.abs().max(1.0),
                "{r:?}"
            );
            assert_eq!(r.slack, s.slack.contains(&r.muscle), "{r:?}");
        }
        if range.from_n > 0.0 {
            // Affine in w: at or below zero at both ends of [0, from_n] means on all of it.
            for r in &rows {
                for w in [0.0, range.from_n] {
                    let split = r.gravity_n + w * r.per_newton;
                    assert!(
                        split <= 1e-9 * r.force_n.abs().max(1.0),
                        "{} {}° at {w} N: {split} N, yet the slack set of {load_n} N holds only from {} N",
                        r.muscle,
                        r.angle_deg,
                        range.from_n
                    );
                }
            }
        }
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
