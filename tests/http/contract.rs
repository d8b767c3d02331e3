//! Regressions for what API fuzzing (schemathesis, `scripts/schemathesis.sh`) found: requests the
//! OpenAPI document calls valid must be answered, and requests it calls invalid refused with a
//! 4xx problem. Each test names the finding it pins.

use axum::http::StatusCode;

use elbow_effort::dataset::query::BUILT_IN_ANGLE_RANGE_DEG;

use crate::common::{app, get};

/// Found: `method=surface` refused loads whose equivalent wrist load W left the surface's fitted
/// 0–1000 N (422), though the spec allows loads up to 10 000 N and the curve method answers them.
/// Eq. 12 is affine in W, so the surface now answers and flags the answer as extrapolated.
#[tokio::test]
async fn surface_answers_heavy_loads_and_says_they_are_outside_its_fit() {
    let app = app();
    let surface = get(
        &app,
        "/effort?muscle=long_biceps&angle=84&load=2000&include_forearm=false&method=surface",
    )
    .await;
    assert_eq!(surface.status, StatusCode::OK, "{}", surface.text());
    let surface = surface.json();
    assert_eq!(surface["extrapolated"], true);
    assert_eq!(surface["wrist_equivalent_load_n"].as_f64(), Some(2000.0));
    // Eq. 12 is affine in W, so past the fitted range it continues the same straight line:
    // equal steps of W inside and outside the range change the effort equally.
    let surface_at = |load: f64| {
        let app = app.clone();
        async move {
            let uri = format!(
                "/effort?muscle=long_biceps&angle=84&load={load}&include_forearm=false&method=surface"
            );
            get(&app, &uri).await.json()["effort_n"].as_f64().unwrap()
        }
    };
    let (inside, edge, outside) = (
        surface_at(500.0).await,
        surface_at(1000.0).await,
        surface_at(1500.0).await,
    );
    let step = edge - inside;
    assert!(
        ((outside - edge) - step).abs() < 1e-9 * step.abs(),
        "{inside}, {edge}, {outside}"
    );
    let effort = surface["effort_n"].as_f64().unwrap();
    let curve = get(
        &app,
        "/effort?muscle=long_biceps&angle=84&load=2000&include_forearm=false",
    )
    .await
    .json()["effort_n"]
        .as_f64()
        .unwrap();
    assert!((effort - curve).abs() < 0.05 * curve, "{effort} vs {curve}");
}

/// Found with it: an upward load lighter than the forearm gives an extensor W < 0, which the
/// surface refused as "outside its fitted range"; the muscle is simply slack (as with the curve).
#[tokio::test]
async fn surface_leaves_extensors_slack_under_the_forearms_weight() {
    let app = app();
    for method in ["curve", "surface"] {
        let reply = get(
            &app,
            &format!("/effort?muscle=long_triceps&angle=100&load=5&method={method}"),
        )
        .await;
        assert_eq!(reply.status, StatusCode::OK, "{method}: {}", reply.text());
        let body = reply.json();
        assert_eq!(body["slack"], true, "{method}");
        assert_eq!(body["effort_n"].as_f64(), Some(0.0), "{method}");
        assert_eq!(body["extrapolated"], false, "{method}");
        assert!(body["wrist_equivalent_load_n"].as_f64().unwrap() < 0.0);
    }
}

/// The spec's rules for `/effort`, evaluated by hand on a grid of requests (schemathesis'
/// positive- and negative-data checks, made deterministic): each parameter's range, and the two
/// rules the operation's description states because no parameter's schema can — exactly one of
/// `load` and `mass_kg`; without `extrapolate=true`, the angle in the built-in datasets' range.
/// Every request the spec allows is a 200 and every other one a 400 or 422 problem. (The fuzzer
/// cannot know the two rules, so `scripts/schemathesis.toml` lets it meet their 400 and 422.)
#[tokio::test]
async fn effort_answers_exactly_the_requests_its_spec_allows() {
    let app = app();
    let [lo, hi] = BUILT_IN_ANGLE_RANGE_DEG;
    let angles = [0.0, lo - 0.5, lo, 119.0, hi, hi + 0.5, 180.0];
    let loads: [(&str, bool); 7] = [
        ("", false),
        ("load=0", true),
        ("load=5", true),
        ("load=995", true),
        ("load=10000", true),
        ("mass_kg=1000", true),
        ("load=10&mass_kg=1", false),
    ];
    let extrapolates = [
        ("", false),
        ("&extrapolate=false", false),
        ("&extrapolate=true", true),
    ];
    let methods = ["", "&method=curve", "&method=surface"];
    let mut failures = Vec::new();
    for muscle in ["long_biceps", "lateral_triceps", "all"] {
        for angle in angles {
            for (load, one_load) in loads {
                for (extrapolate, extrapolating) in extrapolates {
                    for method in methods {
                        let valid = one_load && (extrapolating || (lo..=hi).contains(&angle));
                        let uri = format!(
                            "/effort?muscle={muscle}&angle={angle}&{load}{extrapolate}{method}"
                        );
                        let reply = get(&app, &uri).await;
                        let ok = if valid {
                            reply.status == StatusCode::OK
                        } else {
                            matches!(reply.status.as_u16(), 400 | 422)
                                && reply.content_type == "application/problem+json"
                        };
                        if !ok {
                            failures.push(format!(
                                "{uri}: spec says {}, got {} {}",
                                if valid { "valid" } else { "invalid" },
                                reply.status,
                                reply.text()
                            ));
                        }
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
