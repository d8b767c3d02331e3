//! The report of the verification cases: one [`Case`] per check, the whole
//! [`VerificationReport`] (what `verify --json` prints) and its human-readable table.
//!
//! Depends on: nothing in the crate. A case that could not run carries its error as text, so the
//! layers above (the elbow's own cases, in the model) make cases too.
//! `rel_error` is |computed − expected| / |expected|, or the absolute difference when the expected
//! value is 0 (cases that measure an error directly report it as `computed` with `expected` = 0).

use serde::Serialize;

/// One verification case.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    /// Name, after what it checks (`patch_tet10`, `bar_axial`, …).
    pub name: String,
    /// The FE value.
    pub computed: f64,
    /// The independent answer.
    pub expected: f64,
    /// |computed − expected| / |expected| (absolute when expected = 0).
    pub rel_error: f64,
    /// Accepted `rel_error`.
    pub tolerance: f64,
    /// `rel_error <= tolerance` (false for NaN).
    pub passed: bool,
    /// What is compared, in words (human table only).
    #[serde(skip)]
    pub what: String,
}

impl Case {
    /// A case from its values: `rel_error` and `passed` follow from them.
    pub fn new(name: &str, what: &str, computed: f64, expected: f64, tolerance: f64) -> Case {
        let rel_error = if expected != 0.0 {
            (computed - expected).abs() / expected.abs()
        } else {
            (computed - expected).abs()
        };
        Case {
            name: name.to_string(),
            computed,
            expected,
            rel_error,
            tolerance,
            passed: rel_error <= tolerance,
            what: what.to_string(),
        }
    }
    /// A case that could not be computed (it fails, carrying the reason).
    pub fn failed(
        name: &str,
        what: &str,
        expected: f64,
        tolerance: f64,
        err: impl std::fmt::Display,
    ) -> Case {
        let mut c = Case::new(name, what, f64::NAN, expected, tolerance);
        c.what = format!("{what} — error: {err}");
        c
    }
}

/// The whole report: `{"cases": [...]}`.
#[derive(Clone, Debug, Serialize)]
pub struct VerificationReport {
    /// Every case, in the order of the registry `CASES`.
    pub cases: Vec<Case>,
}

impl VerificationReport {
    /// Whether every case passed.
    pub fn all_passed(&self) -> bool {
        self.cases.iter().all(|c| c.passed)
    }
}

/// The report as a human-readable table.
pub fn render_table(r: &VerificationReport) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "{:<30} {:>15} {:>15} {:>10} {:>9}  {}\n",
        "case", "computed", "expected", "rel_error", "tolerance", "result"
    ));
    for c in &r.cases {
        s.push_str(&format!(
            "{:<30} {:>15.8e} {:>15.8e} {:>10.2e} {:>9.1e}  {}\n",
            c.name,
            c.computed,
            c.expected,
            c.rel_error,
            c.tolerance,
            if c.passed { "pass" } else { "FAIL" }
        ));
        s.push_str(&format!("    {}\n", c.what));
    }
    let failed = r.cases.iter().filter(|c| !c.passed).count();
    s.push_str(&format!(
        "{} passed, {} failed\n",
        r.cases.len() - failed,
        failed
    ));
    s
}
