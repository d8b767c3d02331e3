//! The checks a model file's numbers go through: finite, positive, unit vectors, Poisson's
//! ratios. Each names the field at fault in its [`ModelError`].
//!
//! Shared by the model file ([`super::file`]) and the shape primitives it is made of
//! ([`super::shape_spec`]). Depends on: the model's errors (`super::error`) only.

use super::error::ModelError;

/// Tolerance on |axis| = 1 for direction vectors given in the file.
pub const UNIT_TOLERANCE: f64 = 1e-3;

/// The value is a finite number.
pub(crate) fn finite(field: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ModelError::OutOfRange {
            field: field.into(),
            detail: format!("{v} is not finite"),
        })
    }
}

/// Every component is a finite number.
pub(crate) fn finite3(field: &str, v: [f64; 3]) -> Result<(), ModelError> {
    v.iter().try_for_each(|&x| finite(field, x))
}

/// The value is finite and > 0.
pub(crate) fn positive(field: &str, v: f64) -> Result<(), ModelError> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(ModelError::NotPositive {
            field: field.into(),
            value: v,
        })
    }
}

/// The vector is finite and of length 1 within [`UNIT_TOLERANCE`].
pub(crate) fn unit3(field: &str, v: [f64; 3]) -> Result<(), ModelError> {
    finite3(field, v)?;
    let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if (norm - 1.0).abs() > UNIT_TOLERANCE {
        return Err(ModelError::BadAxis {
            field: field.into(),
            norm,
        });
    }
    Ok(())
}

/// A Poisson's ratio of an isotropic material: in (−1, 0.5).
pub(crate) fn poisson(field: &str, v: f64) -> Result<(), ModelError> {
    if v > -1.0 && v < 0.5 {
        Ok(())
    } else {
        Err(ModelError::OutOfRange {
            field: field.into(),
            detail: format!("Poisson's ratio {v} is not in (-1, 0.5)"),
        })
    }
}
