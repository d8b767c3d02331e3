//! Shared by the verification-case tests of this binary: the assertion on one verification
//! case, which states the computed and independent values when it fails.

use elbow_effort::verification;

pub fn check(c: verification::Case) {
    assert!(
        c.passed,
        "{}: computed {:e}, expected {:e}, rel_error {:e} > {:e} ({})",
        c.name, c.computed, c.expected, c.rel_error, c.tolerance, c.what
    );
}
