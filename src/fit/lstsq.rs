//! Dense linear least squares by Householder QR (faer): coefficients, residuals and the
//! unscaled covariance (XᵀX)⁻¹ = R⁻¹R⁻ᵀ, computed from R without ever forming XᵀX.

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;

use super::{check_finite, FitError, FitStatistics};

/// The result of min ‖Xβ − y‖₂.
#[derive(Debug, Clone)]
pub(crate) struct LinearFit {
    pub beta: Vec<f64>,
    /// σ²·(XᵀX)⁻¹: the covariance of `beta`, row-major p × p.
    pub covariance: Vec<Vec<f64>>,
    pub statistics: FitStatistics,
}

/// Several right-hand sides fitted on one design: one QR, many solutions.
#[derive(Debug, Clone)]
pub(crate) struct MultiFit {
    /// β per column of observations.
    pub betas: Vec<Vec<f64>>,
    /// Residuals per column.
    pub residuals: Vec<Vec<f64>>,
    /// (XᵀX)⁻¹, row-major p × p.
    pub unscaled_covariance: Vec<Vec<f64>>,
}

/// Relative size under which a diagonal entry of R counts as zero (rank deficiency).
const RANK_TOLERANCE: f64 = 1e-12;

/// Fits y ≈ Xβ where `design` is row-major n × p.
pub(crate) fn fit(design: &[Vec<f64>], y: &[f64]) -> Result<LinearFit, FitError> {
    let multi = fit_columns(design, &[y])?;
    let p = multi.unscaled_covariance.len();
    let statistics = FitStatistics::from_residuals(y, &multi.residuals[0], p);
    let sigma2 = statistics.residual_variance();
    let covariance = multi
        .unscaled_covariance
        .iter()
        .map(|row| row.iter().map(|c| sigma2 * c).collect())
        .collect();
    Ok(LinearFit {
        beta: multi.betas.into_iter().next().unwrap_or_default(),
        covariance,
        statistics,
    })
}

/// Fits every column of `columns` on the same design with a single QR factorisation.
pub(crate) fn fit_columns(design: &[Vec<f64>], columns: &[&[f64]]) -> Result<MultiFit, FitError> {
    let n = design.len();
    let p = design.first().map_or(0, Vec::len);
    for column in columns {
        if column.len() != n {
            return Err(FitError::LengthMismatch {
                what: "observations",
                expected: n,
                got: column.len(),
            });
        }
        check_finite("observations", column)?;
    }
    if n < p + 1 {
        return Err(FitError::TooFewObservations {
            observations: n,
            unknowns: p,
            needed: p + 1,
        });
    }
    let x = Mat::from_fn(n, p, |i, j| design[i][j]);
    let rhs = Mat::from_fn(n, columns.len(), |i, k| columns[k][i]);
    let qr = x.qr();
    let r = qr.thin_R();
    check_rank(r)?;
    let solution = qr.solve_lstsq(&rhs);
    let betas: Vec<Vec<f64>> = (0..columns.len())
        .map(|k| (0..p).map(|j| solution[(j, k)]).collect())
        .collect();
    let residuals = columns
        .iter()
        .zip(&betas)
        .map(|(y, beta)| {
            (0..n)
                .map(|i| y[i] - (0..p).map(|j| design[i][j] * beta[j]).sum::<f64>())
                .collect()
        })
        .collect();

    // (XᵀX)⁻¹ = (RᵀR)⁻¹ = R⁻¹R⁻ᵀ.
    let mut r_inv = Mat::<f64>::identity(p, p);
    r.solve_upper_triangular_in_place(&mut r_inv);
    let unscaled_covariance = (0..p)
        .map(|i| {
            (0..p)
                .map(|j| (0..p).map(|k| r_inv[(i, k)] * r_inv[(j, k)]).sum::<f64>())
                .collect()
        })
        .collect();
    Ok(MultiFit {
        betas,
        residuals,
        unscaled_covariance,
    })
}

fn check_rank(r: faer::MatRef<'_, f64>) -> Result<(), FitError> {
    let largest = (0..r.ncols()).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
    for column in 0..r.ncols() {
        let pivot = r[(column, column)].abs() / largest.max(f64::MIN_POSITIVE);
        if pivot.is_nan() || pivot <= RANK_TOLERANCE {
            return Err(FitError::RankDeficient { column, pivot });
        }
    }
    Ok(())
}

/// xᵀ C x for a symmetric C.
pub(crate) fn quadratic_form(c: &[Vec<f64>], x: &[f64]) -> f64 {
    c.iter()
        .zip(x)
        .map(|(row, xi)| xi * row.iter().zip(x).map(|(cij, xj)| cij * xj).sum::<f64>())
        .sum()
}

/// M C Mᵀ: the covariance of M·β when β has covariance C.
pub(crate) fn transform_covariance(m: &[Vec<f64>], c: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mc: Vec<Vec<f64>> = m
        .iter()
        .map(|row| {
            (0..c.len())
                .map(|j| row.iter().zip(c).map(|(mik, ck)| mik * ck[j]).sum())
                .collect()
        })
        .collect();
    mc.iter()
        .map(|row| {
            m.iter()
                .map(|mrow| row.iter().zip(mrow).map(|(a, b)| a * b).sum())
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Straight line through noisy points against the closed-form simple-regression formulas:
    /// slope = Sxy/Sxx, var(slope) = σ²/Sxx, var(intercept) = σ²(1/n + x̄²/Sxx).
    #[test]
    fn straight_line_matches_closed_form_regression() {
        let xs = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let ys = [2.1, 3.9, 6.2, 7.8, 10.1, 12.2];
        let design: Vec<Vec<f64>> = xs.iter().map(|&x| vec![1.0, x]).collect();
        let fit = fit(&design, &ys).unwrap();
        let n = xs.len() as f64;
        let x_mean = xs.iter().sum::<f64>() / n;
        let y_mean = ys.iter().sum::<f64>() / n;
        let sxx: f64 = xs.iter().map(|x| (x - x_mean).powi(2)).sum();
        let sxy: f64 = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x - x_mean) * (y - y_mean))
            .sum();
        let slope = sxy / sxx;
        let intercept = y_mean - slope * x_mean;
        let sse: f64 = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (y - intercept - slope * x).powi(2))
            .sum();
        let sigma2 = sse / (n - 2.0);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
        assert!(close(fit.beta[1], slope));
        assert!(close(fit.beta[0], intercept));
        assert!(close(fit.statistics.sse, sse));
        assert!(close(fit.covariance[1][1], sigma2 / sxx));
        assert!(close(
            fit.covariance[0][0],
            sigma2 * (1.0 / n + x_mean * x_mean / sxx)
        ));
        assert!(close(fit.covariance[0][1], -sigma2 * x_mean / sxx));
    }

    #[test]
    fn repeated_abscissae_are_rank_deficient() {
        let design: Vec<Vec<f64>> = [2.0, 2.0, 2.0, 2.0]
            .iter()
            .map(|&x| vec![1.0, x, x * x])
            .collect();
        let err = fit(&design, &[1.0, 2.0, 3.0, 4.0]).unwrap_err();
        assert!(matches!(err, FitError::RankDeficient { .. }), "{err:?}");
    }

    #[test]
    fn too_few_observations_is_an_error() {
        let design = vec![vec![1.0, 0.0], vec![1.0, 1.0]];
        let err = fit(&design, &[0.0, 1.0]).unwrap_err();
        assert!(matches!(
            err,
            FitError::TooFewObservations { needed: 3, .. }
        ));
    }
}
