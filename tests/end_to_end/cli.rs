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
