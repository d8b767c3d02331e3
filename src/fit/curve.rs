//! Eq. 4 of the paper: muscle force at the reference load as a polynomial in the elbow angle,
//! F(α) = Σ a_i α^i, with MATLAB-style statistics and 95% coefficient bounds.
//!
//! Fitted and evaluated in the scaled basis x = (α − c)/s; the monomial coefficients in α
//! (degrees) are derived, at full f64 precision, for publication and for clients. Depends on:
//! the rest of `fit` only.

use serde::{Deserialize, Serialize};

use super::lstsq::{self, quadratic_form, transform_covariance};
use super::{check_finite, FitError, FitStatistics, ScaledAxis};

/// A fitted polynomial curve y(α) with everything needed to evaluate it and its uncertainty.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolynomialCurve {
    pub degree: usize,
    pub axis: ScaledAxis,
    /// Coefficients b_k of x^k, the basis the fit was made in.
    pub scaled_coefficients: Vec<f64>,
    /// Covariance of `scaled_coefficients` (σ²(XᵀX)⁻¹).
    pub scaled_covariance: Vec<Vec<f64>>,
    /// Coefficients a_i of α^i (α in degrees).
    pub coefficients: Vec<f64>,
    /// 95% bounds [a_i − t·se_i, a_i + t·se_i] of every monomial coefficient.
    pub ci95: Vec<[f64; 2]>,
    pub statistics: FitStatistics,
}

impl PolynomialCurve {
    /// Least-squares fit of a polynomial of `degree` to (angles, values).
    pub fn fit(angles: &[f64], values: &[f64], degree: usize) -> Result<Self, FitError> {
        if angles.len() != values.len() {
            return Err(FitError::LengthMismatch {
                what: "values",
                expected: angles.len(),
                got: values.len(),
            });
        }
        check_finite("angles", angles)?;
        let axis = ScaledAxis::spanning(angles);
        let design: Vec<Vec<f64>> = angles
            .iter()
            .map(|&a| powers(axis.scale(a), degree))
            .collect();
        let fit = lstsq::fit(&design, values)?;

        // a = Mᵀ-style map: a_j = Σ_k b_k E[k][j], where E[k] expands x^k in monomials of α.
        let expansion = axis.monomial_expansion(degree);
        let to_monomial: Vec<Vec<f64>> = (0..=degree)
            .map(|j| (0..=degree).map(|k| expansion[k][j]).collect())
            .collect();
        let coefficients: Vec<f64> = to_monomial
            .iter()
            .map(|row| row.iter().zip(&fit.beta).map(|(m, b)| m * b).sum())
            .collect();
        let monomial_covariance = transform_covariance(&to_monomial, &fit.covariance);
        let t = fit.statistics.t95;
        let ci95 = coefficients
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let half = t * monomial_covariance[i][i].sqrt();
                [a - half, a + half]
            })
            .collect();
        Ok(Self {
            degree,
            axis,
            scaled_coefficients: fit.beta,
            scaled_covariance: fit.covariance,
            coefficients,
            ci95,
            statistics: fit.statistics,
        })
    }

    /// y(α), evaluated in the scaled basis (Horner), which stays accurate far from α = 0.
    pub fn evaluate(&self, angle: f64) -> f64 {
        let x = self.axis.scale(angle);
        self.scaled_coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, b| acc * x + b)
    }

    /// Standard error of the fitted mean at α: sqrt(φᵀ C φ), φ = (1, x, …, x^d).
    pub fn standard_error(&self, angle: f64) -> f64 {
        let phi = powers(self.axis.scale(angle), self.degree);
        quadratic_form(&self.scaled_covariance, &phi)
            .max(0.0)
            .sqrt()
    }

    /// 95% confidence band of the fitted curve at α (the mean response).
    pub fn confidence_band(&self, angle: f64) -> [f64; 2] {
        let y = self.evaluate(angle);
        let half = self.statistics.t95 * self.standard_error(angle);
        [y - half, y + half]
    }

    /// 95% prediction band at α: where a new observation (another FE solve) would fall.
    pub fn prediction_band(&self, angle: f64) -> [f64; 2] {
        let y = self.evaluate(angle);
        let se = self.standard_error(angle);
        let half = self.statistics.t95 * (se * se + self.statistics.residual_variance()).sqrt();
        [y - half, y + half]
    }
}

/// (1, x, x², …, x^degree).
/// 1, x, x², … into `out` (its length is the degree + 1).
pub(crate) fn fill_powers(x: f64, out: &mut [f64]) {
    let mut p = 1.0;
    for slot in out {
        *slot = p;
        p *= x;
    }
}

pub(crate) fn powers(x: f64, degree: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(degree + 1);
    let mut p = 1.0;
    for _ in 0..=degree {
        out.push(p);
        p *= x;
    }
    out
}

/// Evaluates monomial coefficients Σ a_i α^i (for checks against published tables).
pub fn evaluate_monomial(coefficients: &[f64], angle: f64) -> f64 {
    coefficients
        .iter()
        .rev()
        .fold(0.0, |acc, a| acc * angle + a)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic sampled exactly is recovered exactly, and its residuals vanish.
    #[test]
    fn exact_polynomial_data_is_recovered() {
        let truth = [5.0, -0.3, 2.0e-3, -4.0e-6];
        let angles: Vec<f64> = (0..13).map(|i| 44.0 + 10.0 * i as f64).collect();
        let values: Vec<f64> = angles
            .iter()
            .map(|&a| evaluate_monomial(&truth, a))
            .collect();
        let curve = PolynomialCurve::fit(&angles, &values, 3).unwrap();
        for (got, want) in curve.coefficients.iter().zip(truth) {
            assert!((got - want).abs() <= 1e-9 * want.abs(), "{got} vs {want}");
        }
        assert!(curve.statistics.sse < 1e-18, "sse {}", curve.statistics.sse);
        for &a in &angles {
            assert!((curve.evaluate(a) - evaluate_monomial(&truth, a)).abs() < 1e-10);
        }
    }

    /// The band of the mean at a data point of a straight-line fit matches the textbook
    /// formula se(ŷ₀) = σ·sqrt(1/n + (x₀ − x̄)²/Sxx).
    #[test]
    fn band_matches_simple_regression_formula() {
        let angles = [40.0, 60.0, 80.0, 100.0, 120.0];
        let values = [10.0, 14.0, 17.0, 23.0, 25.0];
        let curve = PolynomialCurve::fit(&angles, &values, 1).unwrap();
        let n = 5.0;
        let mean = 80.0;
        let sxx: f64 = angles.iter().map(|a| (a - mean).powi(2)).sum();
        let sigma = curve.statistics.rmse;
        for a0 in [40.0, 95.0, 130.0] {
            let expected = sigma * (1.0 / n + (a0 - mean).powi(2) / sxx).sqrt();
            let got = curve.standard_error(a0);
            assert!(
                (got - expected).abs() < 1e-12 * expected,
                "{got} vs {expected}"
            );
        }
    }
}
