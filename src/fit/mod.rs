//! Least-squares fits of muscle force: the paper's curves (Eq. 4) and surfaces (Eq. 12).
//!
//! Everything is fitted in a centred, scaled basis (x = (α − centre)/half_range) with a QR
//! factorisation — never the normal equations — and only then converted to plain monomial
//! coefficients of α in degrees, with their covariance carried through the same linear map.
//! Degree-6 monomials in α ≈ 160 are too ill-conditioned to fit directly (docs/CONVENTIONS.md, Fitting).
//!
//! Plain numerics: std, faer, statrs and serde only; no HTTP, no async, no I/O. Depends on:
//! nothing in the crate.

pub mod basis;
pub mod curve;
pub mod family;
mod lstsq;
pub mod poly;
pub mod stats;
pub mod surface;

pub use basis::ScaledAxis;
pub use curve::PolynomialCurve;
pub use family::CurveFamily;
pub use poly::Polynomial;
pub use stats::FitStatistics;
pub use surface::{PolynomialSurface, EQ12_TERMS};

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer observations than unknowns (plus one, so a residual variance exists).
    #[error("{observations} observations cannot fit {unknowns} coefficients with a residual (need at least {needed})")]
    TooFewObservations {
        observations: usize,
        unknowns: usize,
        needed: usize,
    },
    /// The inputs have different lengths.
    #[error("{what}: expected {expected} values, got {got}")]
    LengthMismatch {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// An input is NaN or infinite.
    #[error("{what} contains a non-finite value at index {index}")]
    NonFinite { what: &'static str, index: usize },
    /// The design matrix does not have full column rank (e.g. repeated abscissae).
    #[error("the design matrix is rank deficient (|R[{column}][{column}]| = {pivot:e} relative to the largest)")]
    RankDeficient { column: usize, pivot: f64 },
    /// A surface term set must be closed under lowering exponents for the monomial conversion.
    #[error("surface term set is not closed downward: it has {missing_parent} but not {missing}")]
    TermSetNotClosed {
        missing_parent: String,
        missing: String,
    },
}

pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<(), FitError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(FitError::NonFinite { what, index }),
        None => Ok(()),
    }
}
