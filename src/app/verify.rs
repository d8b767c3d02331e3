//! The FE verification manual — `elbow-effort verify`: every case of the engine against its
//! closed-form answer, then the elbow model's own cases (linearity in the load), and the report
//! as a table. The one place the application reaches the verification cases.
//!
//! Depends on: `verification` and `model` (the elbow's cases).

pub use crate::verification::VerificationReport;

/// Runs every verification case: the engine's, then the elbow's.
pub fn run_verification() -> VerificationReport {
    let mut report = crate::verification::run_all();
    report
        .cases
        .extend(crate::model::fe::linearity::load_linearity_cases());
    report
}

/// The report as the table `verify` prints.
pub fn render_report(report: &VerificationReport) -> String {
    crate::verification::render_table(report)
}
