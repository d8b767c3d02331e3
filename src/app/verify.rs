//! The FE verification manual — `elbow-effort verify`: every case against its closed-form
//! answer, and the report as a table. The one place the application reaches the verification
//! cases.
//!
//! Depends on: `verification`.

pub use crate::verification::VerificationReport;

/// Runs every verification case.
pub fn run_verification() -> VerificationReport {
    crate::verification::run_all()
}

/// The report as the table `verify` prints.
pub fn render_report(report: &VerificationReport) -> String {
    crate::verification::render_table(report)
}
