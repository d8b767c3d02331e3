//! Every route driven in-process with `tower::ServiceExt::oneshot`, checked against values derived
//! independently: the paper's Table 2, the load model's closed form, the shapes of docs/CONVENTIONS.md.

use axum::body::Body;
use axum::http::{Request, StatusCode};

use crate::common::{app, app_not_ready, get, send};

/// W_s' = 2.5 kg · 9.81 m/s² · 0.43 (Eq. 10).
const FOREARM_AT_WRIST_N: f64 = 2.5 * 9.81 * 0.43;

#[tokio::test]
async fn effort_reproduces_the_papers_worked_example_within_3_percent() {
    // The paper's §4: 235 N at the wrist, 119°: long biceps 477 N, short biceps 245 N.
    let app = app();
    for (muscle, paper) in [("long_biceps", 477.0), ("short_biceps", 245.0)] {
        let reply = get(
            &app,
            &format!("/effort?muscle={muscle}&angle=119&load=235&dataset=paper"),
        )
        .await;
        assert_eq!(reply.status, StatusCode::OK, "{}", reply.text());
        let body = reply.json();
        let effort = body["effort_n"].as_f64().unwrap();
        assert!(
            (effort - paper).abs() / paper < 0.03,
            "{muscle}: {effort} vs the paper's {paper}"
        );
        let w = body["wrist_equivalent_load_n"].as_f64().unwrap();
        assert!((w - (235.0 + FOREARM_AT_WRIST_N)).abs() < 1e-9, "W = {w}");
        let [lo, hi] = [
            body["ci95_n"][0].as_f64().unwrap(),
            body["ci95_n"][1].as_f64().unwrap(),
        ];
        assert!(
            lo < effort && effort < hi,
            "band [{lo}, {hi}] around {effort}"
        );
        assert_eq!(body["group"], "flexors");
        assert_eq!(body["method"], "curve");
        assert_eq!(body["extrapolated"], false);
    }
}

#[tokio::test]
async fn load_150_without_forearm_reproduces_table2_within_the_fit_rmse() {
    // include_forearm=false makes W = load, so 150 N is the table's own load case.
    let app = app();
    let table2_at_94 = [
        ("long_biceps", 333.0),
        ("short_biceps", 170.0),
        ("lateral_triceps", 263.0),
        ("medial_triceps", 186.0),
        ("long_triceps", 347.0),
    ];
    let coefficients = get(&app, "/datasets/paper/coefficients").await.json();
    for (muscle, force) in table2_at_94 {
        let body = get(
            &app,
            &format!(
                "/effort?muscle={muscle}&angle=94&load=150&include_forearm=false&dataset=paper"
            ),
        )
        .await
        .json();
        let rmse = coefficients["muscles"][muscle]["curve"]["rmse"]
            .as_f64()
            .unwrap();
        let effort = body["effort_n"].as_f64().unwrap();
        assert!(
            (effort - force).abs() < 2.0 * rmse,
            "{muscle}: {effort} vs Table 2's {force} (rmse {rmse})"
        );
        assert_eq!(body["wrist_equivalent_load_n"].as_f64().unwrap(), 150.0);
    }
}

#[tokio::test]
async fn efforts_scale_linearly_with_the_equivalent_wrist_load() {
    // Eq. 8: F(α, W) = F_150(α) · W / 150, so doubling W doubles the effort exactly.
    let app = app();
    let at = |load: f64| {
        let app = app.clone();
        async move {
            get(
                &app,
                &format!("/effort?muscle=TRIlong&angle=100&load={load}&include_forearm=false"),
            )
            .await
            .json()["effort_n"]
                .as_f64()
                .unwrap()
        }
    };
    let (a, b) = (at(100.0).await, at(200.0).await);
    assert!((b - 2.0 * a).abs() < 1e-9 * b, "{a} then {b}");
}

#[tokio::test]
async fn extensors_subtract_the_forearm_and_go_slack_under_it() {
    let app = app();
    let body = get(
        &app,
        "/effort?muscle=long_triceps&angle=100&load=5&dataset=paper",
    )
    .await
    .json();
    let w = body["wrist_equivalent_load_n"].as_f64().unwrap();
    assert!((w - (5.0 - FOREARM_AT_WRIST_N)).abs() < 1e-9);
    assert_eq!(body["slack"], true);
    assert_eq!(body["effort_n"].as_f64().unwrap(), 0.0);
}

#[tokio::test]
async fn mass_kg_is_the_load_times_g() {
    let app = app();
    let by_mass = get(&app, "/effort?muscle=short_biceps&angle=90&mass_kg=15")
        .await
        .json();
    let by_load = get(
        &app,
        &format!("/effort?muscle=short_biceps&angle=90&load={}", 15.0 * 9.81),
    )
    .await
    .json();
    assert_eq!(by_mass["effort_n"], by_load["effort_n"]);
    assert!((by_mass["load_n"].as_f64().unwrap() - 147.15).abs() < 1e-9);
}

#[tokio::test]
async fn groups_answer_every_member_the_dataset_has() {
    let app = app();
    let all = get(&app, "/effort?muscle=all&angle=119&load=235&dataset=paper")
        .await
        .json();
    let ids: Vec<&str> = all["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["muscle"].as_str().unwrap())
        .collect();
    assert_eq!(
        ids,
        [
            "long_biceps",
            "short_biceps",
            "long_triceps",
            "lateral_triceps",
            "medial_triceps"
        ]
    );
    let flexors = get(
        &app,
        "/effort?muscle=flexors&angle=119&load=235&dataset=paper",
    )
    .await
    .json();
    assert_eq!(flexors["results"].as_array().unwrap().len(), 2);
}

#[tokio::test]
async fn surface_method_agrees_with_the_curve_where_the_paper_data_lie() {
    // The Eq. 12 surface is a coarser model (quartic in α) than the curves; at the reference load
    // it must still sit within its own RMSE of Table 2 at a tabulated angle.
    let app = app();
    let coefficients = get(&app, "/datasets/paper/coefficients").await.json();
    let rmse = coefficients["muscles"]["long_biceps"]["surface"]["rmse"]
        .as_f64()
        .unwrap();
    let body = get(
        &app,
        "/effort?muscle=long_biceps&angle=84&load=150&include_forearm=false&method=surface&dataset=paper",
    )
    .await
    .json();
    let effort = body["effort_n"].as_f64().unwrap();
    assert!(
        (effort - 340.0).abs() < 2.0 * rmse,
        "{effort} vs Table 2's 340 (surface rmse {rmse})"
    );
    assert_eq!(body["method"], "surface");
}

#[tokio::test]
async fn extrapolate_evaluates_outside_the_range_and_says_so() {
    let app = app();
    let body = get(
        &app,
        "/effort?muscle=long_biceps&angle=170&load=100&extrapolate=true",
    )
    .await
    .json();
    assert_eq!(body["extrapolated"], true);
}

#[tokio::test]
async fn muscles_lists_all_seven_with_fmax_and_datasets() {
    let body = get(&app(), "/muscles").await.json();
    let muscles = body["muscles"].as_array().unwrap();
    assert_eq!(muscles.len(), 7);
    let biceps = &muscles[0];
    assert_eq!(biceps["id"], "long_biceps");
    assert_eq!(biceps["fmax_n"].as_f64().unwrap(), 624.3);
    assert_eq!(biceps["datasets"], serde_json::json!(["fe", "paper"]));
    let brachialis = muscles.iter().find(|m| m["id"] == "brachialis").unwrap();
    assert_eq!(
        brachialis["datasets"],
        serde_json::json!(["fe"]),
        "the paper has no brachialis"
    );
}

#[tokio::test]
async fn datasets_list_and_detail() {
    let app = app();
    let list = get(&app, "/datasets").await.json();
    // The FE sweep is the best dataset, so it is the default.
    assert_eq!(list["default"], "fe");
    let datasets = list["datasets"].as_array().unwrap();
    let paper = datasets.iter().find(|d| d["id"] == "paper").unwrap();
    assert_eq!(paper["angle_range_deg"][0].as_f64().unwrap(), 44.0);
    let detail = get(&app, "/datasets/paper").await.json();
    assert_eq!(detail["curve_degrees"]["long_biceps"], 5);
    assert_eq!(detail["curve_degrees"]["long_triceps"], 6);
    assert_eq!(detail["rows"], 65);
}

#[tokio::test]
async fn sweep_json_holds_table2_and_no_balance_for_the_paper() {
    let body = get(&app(), "/datasets/paper/sweep").await.json();
    let rows = body["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 13 * 5);
    let row = rows
        .iter()
        .find(|r| r["muscle"] == "long_triceps" && r["angle_deg"].as_f64() == Some(44.0))
        .unwrap();
    assert_eq!(row["force_n"].as_f64().unwrap(), 269.0);
    assert_eq!(row["length_mm"].as_f64().unwrap(), 284.0);
    assert_eq!(row["load_case"], "extensors");
    assert!(body.get("balance").is_none());
}

#[tokio::test]
async fn sweep_csv_by_accept_header_and_by_format() {
    let app = app();
    let by_header = send(
        &app,
        Request::get("/datasets/paper/sweep")
            .header("accept", "text/csv")
            .body(Body::empty())
            .unwrap(),
    )
    .await;
    let by_format = get(&app, "/datasets/paper/sweep?format=csv").await;
    assert_eq!(by_header.status, StatusCode::OK);
    assert!(by_header.content_type.starts_with("text/csv"));
    assert_eq!(by_header.body, by_format.body);
    let text = by_format.text();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "angle_deg,load_case,muscle,force_n,length_mm,moment_arm_mm,gravity_n,per_newton"
    );
    assert_eq!(lines.len(), 1 + 65);
    let row = lines
        .iter()
        .find(|l| l.starts_with("44,flexors,long_biceps,244,373,,"))
        .expect("Table 2's first row");
    // Eq. 8 and 10: F_u = 244/150 N/N, F_g = W_s'·F_u with W_s' = 2.5·9.81·0.43 N.
    let cells: Vec<f64> = row.split(',').skip(6).map(|c| c.parse().unwrap()).collect();
    assert!((cells[1] - 244.0 / 150.0).abs() < 1e-12);
    assert!(
        (cells[0] - 2.5 * 9.81 * 0.43 * 244.0 / 150.0).abs() < 1e-9,
        "{}",
        lines[1]
    );
}

#[tokio::test]
async fn coefficients_have_designs_shape_and_full_precision() {
    let body = get(&app(), "/datasets/paper/coefficients").await.json();
    let curve = &body["muscles"]["long_triceps"]["curve"];
    assert_eq!(curve["degree"], 6);
    assert_eq!(curve["n"], 13);
    let a0 = curve["coefficients"][0].as_f64().unwrap();
    assert!((a0 - -1550.0).abs() < 0.5, "a0 = {a0}");
    assert!(a0.fract() != 0.0, "full precision, not rounded: {a0}");
    assert_eq!(curve["ci95"].as_array().unwrap().len(), 7);
    for key in ["sse", "r2", "adj_r2", "rmse"] {
        assert!(curve[key].is_number(), "{key}");
    }
    let surface = &body["muscles"]["long_triceps"]["surface"];
    let terms: Vec<&str> = surface["terms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap())
        .collect();
    assert_eq!(
        terms,
        ["p00", "p10", "p01", "p11", "p20", "p21", "p30", "p31", "p40"]
    );
    assert_eq!(surface["n"], 13 * 21);
}

#[tokio::test]
async fn health_readiness_and_the_spec() {
    let app = app();
    assert_eq!(get(&app, "/healthz").await.json()["status"], "ok");
    let ready = get(&app, "/readyz").await;
    assert_eq!(ready.status, StatusCode::OK);
    assert_eq!(ready.json()["datasets"], serde_json::json!(["fe", "paper"]));
    let spec = get(&app, "/openapi.yaml").await;
    assert_eq!(spec.content_type, "application/yaml");
    assert!(spec.text().starts_with("openapi: 3.1"));
    // The same text as text/plain when asked for, for clients that read only text types.
    let request = Request::get("/openapi.yaml")
        .header("accept", "text/plain")
        .body(Body::empty())
        .unwrap();
    let as_text = send(&app, request).await;
    assert_eq!(as_text.content_type, "text/plain; charset=utf-8");
    assert_eq!(as_text.body, spec.body);

    let starting = app_not_ready();
    let not_ready = get(&starting, "/readyz").await;
    assert_eq!(not_ready.status, StatusCode::SERVICE_UNAVAILABLE);
    assert_eq!(not_ready.content_type, "application/problem+json");
    let effort = get(&starting, "/effort?muscle=long_biceps&angle=90&load=10").await;
    assert_eq!(effort.status, StatusCode::SERVICE_UNAVAILABLE);
}
