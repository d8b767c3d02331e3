//! Goodness-of-fit statistics as MATLAB's curve-fitting tool reports them, and the Student-t
//! quantile behind every 95% bound.
//!
//! Depends on: nothing in the crate (std, statrs and serde only).

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// SSE, R², adjusted R² and RMSE = sqrt(SSE/(n − p)) of a least-squares fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitStatistics {
    /// Number of observations.
    pub n: usize,
    /// Number of fitted coefficients.
    pub p: usize,
    /// Sum of squared residuals.
    pub sse: f64,
    /// 1 − SSE/SST.
    pub r2: f64,
    /// 1 − (SSE/(n − p)) / (SST/(n − 1)).
    pub adj_r2: f64,
    /// sqrt(SSE/(n − p)), the residual standard error.
    pub rmse: f64,
    /// Two-sided 95% Student-t quantile with n − p degrees of freedom.
    pub t95: f64,
}

impl FitStatistics {
    pub fn from_residuals(observed: &[f64], residuals: &[f64], p: usize) -> Self {
        let n = observed.len();
        let mean = observed.iter().sum::<f64>() / n as f64;
        let sst: f64 = observed.iter().map(|y| (y - mean).powi(2)).sum();
        let sse: f64 = residuals.iter().map(|r| r * r).sum();
        let dof = (n - p) as f64;
        // A constant response has SST = 0; a perfect fit of it is still a perfect fit.
        let (r2, adj_r2) = if sst > 0.0 {
            (
                1.0 - sse / sst,
                1.0 - (sse / dof) / (sst / (n as f64 - 1.0)),
            )
        } else {
            (1.0, 1.0)
        };
        Self {
            n,
            p,
            sse,
            r2,
            adj_r2,
            rmse: (sse / dof).sqrt(),
            t95: t_quantile_975(n - p),
        }
    }

    /// Residual variance σ² = SSE/(n − p).
    pub fn residual_variance(&self) -> f64 {
        self.rmse * self.rmse
    }
}

/// The 97.5% quantile of Student's t with `dof` degrees of freedom (two-sided 95%).
pub fn t_quantile_975(dof: usize) -> f64 {
    StudentsT::new(0.0, 1.0, dof as f64)
        .map(|t| t.inverse_cdf(0.975))
        .unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_printed_tables() {
        // Standard t-table values (e.g. NIST/SEMATECH e-Handbook, Table 1.3.6.7.2).
        for (dof, expected) in [
            (1, 12.706),
            (6, 2.447),
            (7, 2.365),
            (10, 2.228),
            (30, 2.042),
        ] {
            let t = t_quantile_975(dof);
            assert!((t - expected).abs() < 5e-4, "dof {dof}: {t} vs {expected}");
        }
    }
}
