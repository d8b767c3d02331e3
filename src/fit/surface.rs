//! Eq. 12 of the paper: muscle force as a polynomial surface in the elbow angle α and the wrist
//! load w, f(α, w) = p00 + p10 α + p01 w + p11 wα + p20 α² + p21 wα² + p30 α³ + p31 wα³ + p40 α⁴.
//!
//! Like the curves, fitted in scaled variables (x = (α − c)/s, v = (w − d)/t) by QR and converted
//! to monomial coefficients of α (degrees) and w (N). The conversion maps every term x^i v^j onto
//! terms α^i' w^j' with i' ≤ i, j' ≤ j, so the term set must be closed under lowering exponents
//! (Eq. 12's is). Depends on: the rest of `fit` only.

use serde::{Deserialize, Serialize};

use super::basis::binomial;
use super::lstsq::{self, quadratic_form, transform_covariance};
use super::poly::Polynomial;
use super::{check_finite, FitError, FitStatistics, ScaledAxis};

/// Eq. 12's nine terms as (power of α, power of w), in the paper's order.
pub const EQ12_TERMS: [(usize, usize); 9] = [
    (0, 0),
    (1, 0),
    (0, 1),
    (1, 1),
    (2, 0),
    (2, 1),
    (3, 0),
    (3, 1),
    (4, 0),
];

/// A fitted polynomial surface f(α, w) over a set of terms α^i w^j.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolynomialSurface {
    /// (power of α, power of w) per coefficient.
    pub exponents: Vec<(usize, usize)>,
    pub angle_axis: ScaledAxis,
    pub load_axis: ScaledAxis,
    /// Coefficients of x^i v^j in the scaled variables, the basis the fit was made in.
    pub scaled_coefficients: Vec<f64>,
    pub scaled_covariance: Vec<Vec<f64>>,
    /// Coefficients of α^i w^j (α in degrees, w in N), in the order of `exponents`.
    pub coefficients: Vec<f64>,
    pub ci95: Vec<[f64; 2]>,
    pub statistics: FitStatistics,
}

impl PolynomialSurface {
    /// The paper's names of the terms: "p00", "p10", "p01", …
    pub fn term_names(&self) -> Vec<String> {
        self.exponents
            .iter()
            .map(|&(i, j)| term_name(i, j))
            .collect()
    }

    /// Least-squares fit of `values[k] ≈ f(angles[k], loads[k])` over `exponents`.
    pub fn fit(
        angles: &[f64],
        loads: &[f64],
        values: &[f64],
        exponents: &[(usize, usize)],
    ) -> Result<Self, FitError> {
        for (what, got) in [("loads", loads.len()), ("values", values.len())] {
            if got != angles.len() {
                return Err(FitError::LengthMismatch {
                    what,
                    expected: angles.len(),
                    got,
                });
            }
        }
        check_finite("angles", angles)?;
        check_finite("loads", loads)?;
        check_closed_downward(exponents)?;
        let angle_axis = ScaledAxis::spanning(angles);
        let load_axis = ScaledAxis::spanning(loads);
        let design: Vec<Vec<f64>> = angles
            .iter()
            .zip(loads)
            .map(|(&a, &w)| basis_row(exponents, angle_axis.scale(a), load_axis.scale(w)))
            .collect();
        let fit = lstsq::fit(&design, values)?;

        let to_monomial = monomial_map(exponents, &angle_axis, &load_axis);
        let coefficients: Vec<f64> = to_monomial
            .iter()
            .map(|row| row.iter().zip(&fit.beta).map(|(m, b)| m * b).sum())
            .collect();
        let covariance = transform_covariance(&to_monomial, &fit.covariance);
        let t = fit.statistics.t95;
        let ci95 = coefficients
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let half = t * covariance[i][i].sqrt();
                [c - half, c + half]
            })
            .collect();
        Ok(Self {
            exponents: exponents.to_vec(),
            angle_axis,
            load_axis,
            scaled_coefficients: fit.beta,
            scaled_covariance: fit.covariance,
            coefficients,
            ci95,
            statistics: fit.statistics,
        })
    }

    pub fn evaluate(&self, angle: f64, load: f64) -> f64 {
        let row = self.row(angle, load);
        row.iter()
            .zip(&self.scaled_coefficients)
            .map(|(r, b)| r * b)
            .sum()
    }

    /// 95% confidence band of the fitted surface at (α, w).
    pub fn confidence_band(&self, angle: f64, load: f64) -> [f64; 2] {
        self.evaluate_with_band(angle, load).1
    }

    /// The fitted value and its 95% confidence band at (α, w), from one basis row.
    pub fn evaluate_with_band(&self, angle: f64, load: f64) -> (f64, [f64; 2]) {
        let row = self.row(angle, load);
        let y: f64 = row
            .iter()
            .zip(&self.scaled_coefficients)
            .map(|(r, b)| r * b)
            .sum();
        let se = quadratic_form(&self.scaled_covariance, &row)
            .max(0.0)
            .sqrt();
        let half = self.statistics.t95 * se;
        (y, [y - half, y + half])
    }

    /// The surface split as f(α, w) = A(x) + w·B(x), with A and B
    /// polynomials in the surface's scaled angle x (its `angle_axis`): Eq. 12 has no w² term, so
    /// the surface is affine in the load at every angle. `None` for a term set with a power of
    /// w above 1.
    pub fn affine_in_load(&self) -> Option<(Polynomial, Polynomial)> {
        let degree = self.exponents.iter().map(|&(i, _)| i).max().unwrap_or(0);
        let mut constant = vec![0.0; degree + 1];
        let mut slope = vec![0.0; degree + 1];
        // v = (w − d)/t, so b·x^i·v = −(d/t)·b·x^i + (b/t)·x^i·w.
        let (d, t) = (self.load_axis.centre, self.load_axis.half_range);
        for (&(i, j), &b) in self.exponents.iter().zip(&self.scaled_coefficients) {
            match j {
                0 => constant[i] += b,
                1 => {
                    constant[i] -= b * d / t;
                    slope[i] += b / t;
                }
                _ => return None,
            }
        }
        Some((Polynomial::new(constant), Polynomial::new(slope)))
    }

    fn row(&self, angle: f64, load: f64) -> Vec<f64> {
        basis_row(
            &self.exponents,
            self.angle_axis.scale(angle),
            self.load_axis.scale(load),
        )
    }
}

/// Evaluates monomial surface coefficients Σ c_k α^i w^j directly (for checks).
pub fn evaluate_monomial_surface(
    exponents: &[(usize, usize)],
    coefficients: &[f64],
    angle: f64,
    load: f64,
) -> f64 {
    exponents
        .iter()
        .zip(coefficients)
        .map(|(&(i, j), c)| c * angle.powi(i as i32) * load.powi(j as i32))
        .sum()
}

fn term_name(i: usize, j: usize) -> String {
    format!("p{i}{j}")
}

fn basis_row(exponents: &[(usize, usize)], x: f64, v: f64) -> Vec<f64> {
    exponents
        .iter()
        .map(|&(i, j)| x.powi(i as i32) * v.powi(j as i32))
        .collect()
}

fn check_closed_downward(exponents: &[(usize, usize)]) -> Result<(), FitError> {
    for &(i, j) in exponents {
        let lower = [(i.wrapping_sub(1), j), (i, j.wrapping_sub(1))];
        for (li, lj) in lower {
            if li != usize::MAX && lj != usize::MAX && !exponents.contains(&(li, lj)) {
                return Err(FitError::TermSetNotClosed {
                    missing_parent: term_name(i, j),
                    missing: term_name(li, lj),
                });
            }
        }
    }
    Ok(())
}

/// M with monomial = M · scaled: entry [target][source] is the coefficient of α^i' w^j' in
/// x^i v^j = ((α − c)/s)^i ((w − d)/t)^j.
fn monomial_map(
    exponents: &[(usize, usize)],
    angle_axis: &ScaledAxis,
    load_axis: &ScaledAxis,
) -> Vec<Vec<f64>> {
    let expand = |axis: &ScaledAxis, power: usize, target: usize| -> f64 {
        if target > power {
            return 0.0;
        }
        binomial(power, target)
            * (-axis.centre).powi((power - target) as i32)
            * axis.half_range.powi(-(power as i32))
    };
    exponents
        .iter()
        .map(|&(ti, tj)| {
            exponents
                .iter()
                .map(|&(si, sj)| expand(angle_axis, si, ti) * expand(load_axis, sj, tj))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> (Vec<f64>, Vec<f64>) {
        let mut angles = Vec::new();
        let mut loads = Vec::new();
        for i in 0..13 {
            for j in 0..=20 {
                angles.push(44.0 + 10.0 * i as f64);
                loads.push(50.0 * j as f64);
            }
        }
        (angles, loads)
    }

    /// Data generated by an Eq. 12 polynomial is recovered coefficient for coefficient.
    #[test]
    fn exact_eq12_data_is_recovered() {
        let truth = [
            -40.0, 3.0, 1.5, -0.02, -0.03, 2.0e-4, 1.0e-4, -6.0e-7, -1.5e-7,
        ];
        let (angles, loads) = grid();
        let values: Vec<f64> = angles
            .iter()
            .zip(&loads)
            .map(|(&a, &w)| evaluate_monomial_surface(&EQ12_TERMS, &truth, a, w))
            .collect();
        let surface = PolynomialSurface::fit(&angles, &loads, &values, &EQ12_TERMS).unwrap();
        for (k, (got, want)) in surface.coefficients.iter().zip(truth).enumerate() {
            assert!(
                (got - want).abs() <= 1e-8 * want.abs(),
                "{}: {got} vs {want}",
                surface.term_names()[k]
            );
        }
        let (a, w) = (119.0, 235.0);
        let direct = evaluate_monomial_surface(&EQ12_TERMS, &truth, a, w);
        assert!((surface.evaluate(a, w) - direct).abs() < 1e-9 * direct.abs());
    }

    #[test]
    fn a_term_set_with_gaps_is_refused() {
        let (angles, loads) = grid();
        let values = vec![1.0; angles.len()];
        let err = PolynomialSurface::fit(&angles, &loads, &values, &[(0, 0), (2, 0)]).unwrap_err();
        assert!(matches!(err, FitError::TermSetNotClosed { .. }), "{err:?}");
    }

    /// The affine split in the load evaluates to the surface itself.
    #[test]
    fn the_affine_split_in_the_load_is_the_surface() {
        let truth = [
            -40.0, 3.0, 1.5, -0.02, -0.03, 2.0e-4, 1.0e-4, -6.0e-7, -1.5e-7,
        ];
        let (angles, loads) = grid();
        let values: Vec<f64> = angles
            .iter()
            .zip(&loads)
            .map(|(&a, &w)| evaluate_monomial_surface(&EQ12_TERMS, &truth, a, w))
            .collect();
        let surface = PolynomialSurface::fit(&angles, &loads, &values, &EQ12_TERMS).unwrap();
        let (a, b) = surface.affine_in_load().unwrap();
        for (angle, w) in [(44.0, 0.0), (97.0, 235.0), (164.0, 1000.0), (120.0, -30.0)] {
            let x = surface.angle_axis.scale(angle);
            let split = a.eval(x) + w * b.eval(x);
            let direct = surface.evaluate(angle, w);
            assert!(
                (split - direct).abs() <= 1e-9 * direct.abs().max(1.0),
                "{split} vs {direct}"
            );
        }
    }
}
