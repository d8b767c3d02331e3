//! The `verify` report's JSON shape and table (the CLI prints these).

use elbow_effort::verification::{self, render_table, VerificationReport};

#[test]
fn report_serializes_to_the_documented_shape() {
    let r = VerificationReport {
        cases: vec![verification::truss_3bar(), verification::rigid_modes_tet4()],
    };
    let v = serde_json::to_value(&r).unwrap();
    let obj = v.as_object().unwrap();
    assert_eq!(obj.keys().collect::<Vec<_>>(), vec!["cases"]);
    for c in v["cases"].as_array().unwrap() {
        let mut keys: Vec<&str> = c.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        keys.sort_unstable();
        assert_eq!(
            keys,
            [
                "computed",
                "expected",
                "name",
                "passed",
                "rel_error",
                "tolerance"
            ]
        );
    }
    assert_eq!(v["cases"][0]["name"], "truss_3bar");
    assert_eq!(v["cases"][0]["passed"], true);
    let t = render_table(&r);
    assert!(
        t.contains("truss_3bar") && t.trim_end().ends_with("2 passed, 0 failed"),
        "{t}"
    );
}

#[test]
fn every_case_name_matches_its_function() {
    // names are the contract of `verify`: the registry and the case agree (cheap cases only)
    for (name, f) in verification::CASES {
        if name.starts_with("cantilever") {
            continue; // run in the `cantilever` module
        }
        assert_eq!(f().name, *name);
    }
}
