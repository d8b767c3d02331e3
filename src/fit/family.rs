//! A family of polynomial curves fitted on one design: every linear combination of the fitted
//! columns is itself a least-squares fit, with its own residual variance, known exactly.
//!
//! The FE model is linear, so a muscle's force is F(α, w) = F_g(α) + w·F_u(α): a gravity column
//! and a per-newton column. Fitting both once (one QR) gives, for any load w, the coefficients
//! β_g + w·β_u and the residual variance (r_g + w·r_u)²/(n − p) of the fit that direct fitting of
//! F(α, w) would have produced — so every load gets an exact band without refitting.
//! Depends on: the rest of `fit` only.

use serde::{Deserialize, Serialize};

use super::curve::{fill_powers, powers};
use super::lstsq::{self, quadratic_form};
use super::poly::Polynomial;
use super::stats::t_quantile_975;
use super::{check_finite, FitError, ScaledAxis};

/// Columns y_k(α) fitted with polynomials of one degree on the same angles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveFamily {
    pub degree: usize,
    pub axis: ScaledAxis,
    /// Scaled-basis coefficients per column.
    pub components: Vec<Vec<f64>>,
    /// (XᵀX)⁻¹ in the scaled basis.
    pub unscaled_covariance: Vec<Vec<f64>>,
    /// G[i][j] = r_i · r_j, the residual inner products of the columns.
    pub residual_gram: Vec<Vec<f64>>,
    pub n: usize,
    pub t95: f64,
}

impl CurveFamily {
    pub fn fit(angles: &[f64], columns: &[&[f64]], degree: usize) -> Result<Self, FitError> {
        check_finite("angles", angles)?;
        let axis = ScaledAxis::spanning(angles);
        let design: Vec<Vec<f64>> = angles
            .iter()
            .map(|&a| powers(axis.scale(a), degree))
            .collect();
        let fit = lstsq::fit_columns(&design, columns)?;
        let residual_gram = fit
            .residuals
            .iter()
            .map(|ri| {
                fit.residuals
                    .iter()
                    .map(|rj| ri.iter().zip(rj).map(|(a, b)| a * b).sum())
                    .collect()
            })
            .collect();
        let n = angles.len();
        Ok(Self {
            degree,
            axis,
            components: fit.betas,
            unscaled_covariance: fit.unscaled_covariance,
            residual_gram,
            n,
            t95: t_quantile_975(n - (degree + 1)),
        })
    }

    /// Column k as a polynomial in the scaled angle x = `axis.scale(α)`.
    pub fn column_polynomial(&self, column: usize) -> Polynomial {
        Polynomial::new(self.components[column].clone())
    }

    /// y_k(α) as fitted, for one column k.
    pub fn column_value(&self, angle: f64, column: usize) -> f64 {
        let x = self.axis.scale(angle);
        self.components[column]
            .iter()
            .rev()
            .fold(0.0, |acc, b| acc * x + b)
    }

    /// Σ_k w_k y_k(α) as fitted.
    pub fn value(&self, angle: f64, weights: &[f64]) -> f64 {
        let x = self.axis.scale(angle);
        self.components
            .iter()
            .zip(weights)
            .map(|(beta, w)| w * beta.iter().rev().fold(0.0, |acc, b| acc * x + b))
            .sum()
    }

    /// Residual variance of the combination's fit: wᵀGw / (n − p).
    pub fn residual_variance(&self, weights: &[f64]) -> f64 {
        let sse = quadratic_form(&self.residual_gram, weights);
        sse.max(0.0) / (self.n - (self.degree + 1)) as f64
    }

    /// Standard error of the fitted mean of the combination at α.
    pub fn standard_error(&self, angle: f64, weights: &[f64]) -> f64 {
        self.uncertainty(angle, weights).standard_error
    }

    /// The standard error and residual variance of the combination at α, from one evaluation of
    /// the basis (what both bands need; a query asks for both).
    pub fn uncertainty(&self, angle: f64, weights: &[f64]) -> Uncertainty {
        let residual_variance = self.residual_variance(weights);
        let x = self.axis.scale(angle);
        // The basis row on the stack for every degree a fit here uses (≤ 6); a Vec beyond.
        let mut stack = [0.0; 12];
        let leverage = if self.degree < stack.len() {
            let phi = &mut stack[..=self.degree];
            fill_powers(x, phi);
            quadratic_form(&self.unscaled_covariance, phi)
        } else {
            quadratic_form(&self.unscaled_covariance, &powers(x, self.degree))
        };
        Uncertainty {
            standard_error: (leverage.max(0.0) * residual_variance).sqrt(),
            residual_variance,
            t95: self.t95,
        }
    }

    /// 95% confidence band of the combination's fitted mean at α.
    pub fn confidence_band(&self, angle: f64, weights: &[f64]) -> [f64; 2] {
        let y = self.value(angle, weights);
        self.uncertainty(angle, weights).confidence_band(y)
    }

    /// 95% prediction band of the combination at α (a new observation).
    pub fn prediction_band(&self, angle: f64, weights: &[f64]) -> [f64; 2] {
        let y = self.value(angle, weights);
        self.uncertainty(angle, weights).prediction_band(y)
    }
}

/// The uncertainty of one combination at one angle ([`CurveFamily::uncertainty`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uncertainty {
    /// Standard error of the fitted mean.
    pub standard_error: f64,
    /// Residual variance of the combination's fit.
    pub residual_variance: f64,
    /// Student t at 97.5% for the fit's degrees of freedom.
    pub t95: f64,
}

impl Uncertainty {
    /// 95% confidence band around the fitted value `y`.
    pub fn confidence_band(&self, y: f64) -> [f64; 2] {
        let half = self.t95 * self.standard_error;
        [y - half, y + half]
    }

    /// 95% prediction band around the fitted value `y` (a new observation).
    pub fn prediction_band(&self, y: f64) -> [f64; 2] {
        let se = self.standard_error;
        let half = self.t95 * (se * se + self.residual_variance).sqrt();
        [y - half, y + half]
    }
}

/// `w·a + b` elementwise, for building combined observation columns.
pub fn combine_columns(columns: &[&[f64]], weights: &[f64]) -> Result<Vec<f64>, FitError> {
    let n = columns.first().map_or(0, |c| c.len());
    for c in columns {
        check_finite("columns", c)?;
    }
    Ok((0..n)
        .map(|i| columns.iter().zip(weights).map(|(c, w)| w * c[i]).sum())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::PolynomialCurve;

    /// Any combination of the family equals a direct fit of the combined data: same value,
    /// same band (the identity the family rests on).
    #[test]
    fn a_combination_equals_the_direct_fit_of_the_combined_data() {
        let angles: Vec<f64> = (0..13).map(|i| 44.0 + 10.0 * i as f64).collect();
        let gravity: Vec<f64> = angles
            .iter()
            .map(|a| 10.0 + 0.1 * a + (a * 0.37).sin())
            .collect();
        let unit: Vec<f64> = angles
            .iter()
            .map(|a| 2.0 - 0.004 * a + 0.05 * (a * 0.11).cos())
            .collect();
        let family = CurveFamily::fit(&angles, &[&gravity, &unit], 6).unwrap();
        for load in [0.0, 1.0, 150.0, 733.3] {
            let weights = [1.0, load];
            let data = combine_columns(&[&gravity, &unit], &weights).unwrap();
            let direct = PolynomialCurve::fit(&angles, &data, 6).unwrap();
            for angle in [44.0, 87.0, 119.0, 164.0] {
                let (a, b) = (family.value(angle, &weights), direct.evaluate(angle));
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                    "{load} N, {angle}°: {a} vs {b}"
                );
                let (a, b) = (
                    family.confidence_band(angle, &weights),
                    direct.confidence_band(angle),
                );
                for k in 0..2 {
                    assert!(
                        (a[k] - b[k]).abs() <= 1e-9 * b[k].abs().max(1.0),
                        "band {load} {angle}"
                    );
                }
            }
            let sse = family.residual_variance(&weights) * 6.0;
            assert!((sse - direct.statistics.sse).abs() <= 1e-9 * direct.statistics.sse.max(1e-12));
        }
    }
}
