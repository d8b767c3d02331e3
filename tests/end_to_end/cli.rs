//! The binary's offline subcommands, run as a user runs them.

use std::process::Command;

fn elbow_effort(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_elbow-effort"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn verify_passes_and_prints_the_report_shape() {
    let out = elbow_effort(&["verify", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cases = report["cases"].as_array().unwrap();
    assert!(cases.len() >= 10);
    // The cases that can fail on physics (ν, λ, the load split) are part of the report.
    let names: Vec<&str> = cases.iter().filter_map(|c| c["name"].as_str()).collect();
    for name in [
        "bar_lateral_contraction",
        "patch_traction_tet10",
        "lame_cylinder_displacement",
        "lame_cylinder_hoop_stress",
        "elbow_load_linearity_flexors",
        "elbow_load_linearity_extensors",
    ] {
        assert!(names.contains(&name), "{name} missing from {names:?}");
    }
    for case in cases {
        for key in [
            "name",
            "computed",
            "expected",
            "rel_error",
            "tolerance",
            "passed",
        ] {
            assert!(case.get(key).is_some(), "{key} missing in {case}");
        }
        assert_eq!(case["passed"], true, "{case}");
    }
}

#[test]
fn effort_cli_gives_the_api_answer() {
    let out = elbow_effort(&[
        "effort",
        "--muscle",
        "long_biceps",
        "--angle",
        "119",
        "--load",
        "235",
        "--dataset",
        "paper",
        "--json",
    ]);
    assert!(out.status.success());
    let body: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let effort = body["effort_n"].as_f64().unwrap();
    // The paper's worked example: 477 N.
    assert!((effort - 477.0).abs() / 477.0 < 0.03, "{effort}");
    let bad = elbow_effort(&[
        "effort", "--muscle", "biceps", "--angle", "119", "--load", "235",
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("unknown muscle 'biceps'"));
}

#[test]
fn fit_prints_table3_values() {
    let out = elbow_effort(&["fit", "--dataset", "paper"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    // Long triceps a0 and its bounds as Table 3 prints them.
    for printed in ["-1550", "(-3477, 377.3)", "Long triceps", "(-3730, -916.1)"] {
        assert!(text.contains(printed), "missing {printed} in\n{text}");
    }
}

#[test]
fn healthcheck_fails_when_nothing_listens() {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    drop(listener);
    let out = elbow_effort(&[
        "healthcheck",
        "--port",
        &port.to_string(),
        "--timeout-secs",
        "1",
    ]);
    assert!(!out.status.success());
}

/// Runs the binary with `stdin` as its standard input.
fn elbow_effort_with_input(args: &[&str], stdin: &str) -> std::process::Output {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_elbow-effort"))
        .args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

#[tokio::test]
async fn batch_cli_writes_the_csv_the_batch_route_answers() {
    let frames = "id,muscle,flexion_deg,mass_kg\n\
                  0.00,all,20,0\n\
                  0.50,flexors,75,5\n\
                  1.00,long_biceps,130,5\n\
                  1.50,biceps,75,5\n";
    let out = elbow_effort_with_input(&["batch", "--dataset", "paper"], frames);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let request = axum::http::Request::post("/effort/batch?dataset=paper")
        .header("content-type", "text/csv")
        .header("accept", "text/csv")
        .body(axum::body::Body::from(frames))
        .unwrap();
    let api = crate::common::send(&crate::common::app(), request).await;
    assert_eq!(api.status, axum::http::StatusCode::OK);
    // `main` ends its output with one line end, as the route's CSV does.
    assert_eq!(String::from_utf8_lossy(&out.stdout), api.text());
    // The paper's dataset has five muscles: `all` is 5 rows, `flexors` 2, then 1 and the error.
    assert_eq!(api.text().lines().count(), 1 + 5 + 2 + 1 + 1);
    assert!(api.text().contains("unknown muscle 'biceps'"));

    // JSON: the route's answer, a point's problem reduced to the fields that are not HTTP's.
    let json = elbow_effort_with_input(&["batch", "--dataset", "paper", "--json"], frames);
    assert!(
        json.status.success(),
        "{}",
        String::from_utf8_lossy(&json.stderr)
    );
    let cli: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let request = axum::http::Request::post("/effort/batch?dataset=paper")
        .header("content-type", "text/csv")
        .body(axum::body::Body::from(frames))
        .unwrap();
    let mut route = crate::common::send(&crate::common::app(), request)
        .await
        .json();
    for entry in route["results"].as_array_mut().unwrap() {
        if let Some(problem) = entry.get_mut("error").and_then(|e| e.as_object_mut()) {
            problem.retain(|key, _| ["parameter", "detail", "valid"].contains(&key.as_str()));
        }
    }
    assert_eq!(cli, route);
    let results = cli["results"].as_array().unwrap();
    assert_eq!(results.len(), 4);
    assert_eq!(results[2]["id"], "1.00");
    // flexion 130° is the aperture 180° − 130°.
    assert_eq!(results[2]["angle_deg"], 50.0);
    assert_eq!(results[3]["error"]["parameter"], "muscle");

    // A header without the columns it needs refuses the whole batch: exit 1.
    let bad = elbow_effort_with_input(&["batch"], "muscle,load\nBRA,5\n");
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("header"));
}

/// `limits` and `capacity` give the API's answers (`--json`), a table otherwise, and exit 2 on
/// a usage error and 1 on a refusal.
#[test]
fn limits_and_capacity_cli_give_the_api_answers() {
    let out = elbow_effort(&[
        "limits",
        "--muscle",
        "lateral_triceps",
        "--load",
        "150",
        "--no-forearm",
        "--max-effort",
        "200",
        "--dataset",
        "paper",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let body: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let exceeded = body["exceeded_deg"].as_array().unwrap();
    assert_eq!(exceeded.len(), 1, "{body}");
    let (lo, hi) = (
        exceeded[0][0].as_f64().unwrap(),
        exceeded[0][1].as_f64().unwrap(),
    );
    assert!(
        (lo - 65.0).abs() <= 5.0 && (hi - 130.0).abs() <= 5.0,
        "{lo}–{hi}"
    );
    let table = elbow_effort(&[
        "capacity",
        "--muscle",
        "flexors",
        "--flexion-deg",
        "86",
        "--dataset",
        "fe",
    ]);
    assert!(
        table.status.success(),
        "{}",
        String::from_utf8_lossy(&table.stderr)
    );
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains("max load N") && text.contains("limited by"),
        "{text}"
    );
    let usage = elbow_effort(&["capacity", "--angle", "94"]);
    assert_eq!(usage.status.code(), Some(2));
    let refused = elbow_effort(&[
        "capacity",
        "--muscle",
        "brachialis",
        "--angle",
        "94",
        "--flexion-deg",
        "86",
    ]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&refused.stderr)
        .contains("give either angle or flexion_deg, not both"));
}

/// The same question asked on the command line (`--json`) and of the route gets the same JSON,
/// number for number: both edges call `app::limits` / `app::capacity`.
#[tokio::test]
async fn limits_and_capacity_cli_print_the_routes_answers() {
    let app = crate::common::app();
    let questions: [(&[&str], &str); 4] = [
        (
            &[
                "limits", "--muscle", "lateral_triceps", "--load", "150", "--no-forearm",
                "--max-effort", "200", "--dataset", "paper",
            ],
            "/limits?muscle=lateral_triceps&load=150&include_forearm=false&max_effort=200&dataset=paper",
        ),
        (
            &[
                "limits", "--muscle", "flexors", "--mass-kg", "12", "--max-utilization", "0.3",
                "--method", "surface", "--dataset", "fe",
            ],
            "/limits?muscle=flexors&mass_kg=12&max_utilization=0.3&method=surface&dataset=fe",
        ),
        (
            &["capacity", "--muscle", "all", "--flexion-deg", "86", "--dataset", "fe"],
            "/capacity?muscle=all&flexion_deg=86&dataset=fe",
        ),
        (
            &[
                "capacity", "--muscle", "long_biceps", "--angle", "119", "--max-effort", "5",
                "--dataset", "paper",
            ],
            "/capacity?muscle=long_biceps&angle=119&max_effort=5&dataset=paper",
        ),
    ];
    for (args, uri) in questions {
        let out = elbow_effort(&[args, &["--json"]].concat());
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let reply = crate::common::get(&app, uri).await;
        assert_eq!(reply.status, 200, "{uri}: {}", reply.text());
        assert_eq!(printed, reply.json(), "{args:?} vs {uri}");
    }
}
