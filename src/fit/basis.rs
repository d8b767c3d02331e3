//! The centred, scaled abscissa used for every fit, and the map from scaled-basis polynomial
//! coefficients back to monomials of the raw variable.
//!
//! Depends on: nothing in the crate (std and serde only).

use serde::{Deserialize, Serialize};

/// x = (value − centre) / half_range: maps the data range onto [−1, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScaledAxis {
    pub centre: f64,
    pub half_range: f64,
}

impl ScaledAxis {
    /// The axis that maps [min(values), max(values)] onto [−1, 1]. A single distinct value gets a
    /// unit half-range so the map stays invertible.
    pub fn spanning(values: &[f64]) -> Self {
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let half_range = (hi - lo) / 2.0;
        Self {
            centre: (hi + lo) / 2.0,
            half_range: if half_range > 0.0 { half_range } else { 1.0 },
        }
    }

    pub fn scale(&self, value: f64) -> f64 {
        (value - self.centre) / self.half_range
    }

    /// Row `k` holds the monomial coefficients (of the raw variable t) of x^k, for k ≤ degree:
    /// x^k = ((t − c)/s)^k = Σ_j C(k, j) (−c)^(k−j) s^(−k) t^j.
    pub fn monomial_expansion(&self, degree: usize) -> Vec<Vec<f64>> {
        (0..=degree)
            .map(|k| {
                let scale = self.half_range.powi(-(k as i32));
                (0..=degree)
                    .map(|j| {
                        if j > k {
                            0.0
                        } else {
                            binomial(k, j) * (-self.centre).powi((k - j) as i32) * scale
                        }
                    })
                    .collect()
            })
            .collect()
    }
}

/// C(n, k) as f64, exact for the small n used here.
pub fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expansion_reproduces_the_scaled_power() {
        let axis = ScaledAxis {
            centre: 104.0,
            half_range: 60.0,
        };
        let rows = axis.monomial_expansion(6);
        for t in [44.0_f64, 97.5, 164.0] {
            for (k, row) in rows.iter().enumerate() {
                let monomial: f64 = row
                    .iter()
                    .enumerate()
                    .map(|(j, a)| a * t.powi(j as i32))
                    .sum();
                let direct = axis.scale(t).powi(k as i32);
                assert!(
                    (monomial - direct).abs() <= 1e-9 * (1.0 + direct.abs()),
                    "k={k} t={t}: {monomial} vs {direct}"
                );
            }
        }
    }

    #[test]
    fn binomials_match_pascal() {
        assert_eq!(binomial(6, 0), 1.0);
        assert_eq!(binomial(6, 2), 15.0);
        assert_eq!(binomial(6, 3), 20.0);
        assert_eq!(binomial(4, 4), 1.0);
    }
}
