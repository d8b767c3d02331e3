//! Polynomials in one variable and their real roots on an interval, found exactly by
//! bracketing: the real critical points (the roots of the derivative, found the same way,
//! recursively) split the interval into pieces on which the polynomial is monotone, so each
//! piece holds at most one root, and a piece whose ends differ in sign is bisected down to the
//! caller's tolerance. No starting guess, no iteration that may fail to converge, no root missed
//! where the polynomial changes sign.
//!
//! The fits evaluate in a centred, scaled variable x (docs/CONVENTIONS.md, Fitting), and so do
//! these polynomials: [`Polynomial::substitute_affine`] moves one to another scaled variable.
//! Depends on: nothing in the crate.

/// p(x) = Σ c_k x^k, coefficients from the constant term up.
#[derive(Debug, Clone, PartialEq)]
pub struct Polynomial {
    pub coefficients: Vec<f64>,
}

impl Polynomial {
    pub fn new(coefficients: Vec<f64>) -> Self {
        Self { coefficients }
    }

    pub fn constant(value: f64) -> Self {
        Self::new(vec![value])
    }

    /// p(x) by Horner's rule.
    pub fn eval(&self, x: f64) -> f64 {
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * x + c)
    }

    /// The degree once trailing zero coefficients are dropped (0 for a constant or zero).
    pub fn degree(&self) -> usize {
        self.coefficients
            .iter()
            .rposition(|c| *c != 0.0)
            .unwrap_or(0)
    }

    pub fn derivative(&self) -> Self {
        Self::new(
            self.coefficients
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, c)| k as f64 * c)
                .collect(),
        )
    }

    /// a·p + b·q.
    pub fn combine(a: f64, p: &Self, b: f64, q: &Self) -> Self {
        let n = p.coefficients.len().max(q.coefficients.len());
        let at = |poly: &Self, k: usize| poly.coefficients.get(k).copied().unwrap_or(0.0);
        Self::new((0..n).map(|k| a * at(p, k) + b * at(q, k)).collect())
    }

    pub fn add_constant(&self, value: f64) -> Self {
        Self::combine(1.0, self, 1.0, &Self::constant(value))
    }

    pub fn mul(&self, other: &Self) -> Self {
        if self.coefficients.is_empty() || other.coefficients.is_empty() {
            return Self::new(Vec::new());
        }
        let mut out = vec![0.0; self.coefficients.len() + other.coefficients.len() - 1];
        for (i, a) in self.coefficients.iter().enumerate() {
            for (j, b) in other.coefficients.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        Self::new(out)
    }

    /// q(y) = p(offset + slope·y): the same function in another affine variable.
    pub fn substitute_affine(&self, offset: f64, slope: f64) -> Self {
        let inner = Self::new(vec![offset, slope]);
        self.coefficients
            .iter()
            .rev()
            .fold(Self::new(Vec::new()), |acc, c| {
                acc.mul(&inner).add_constant(*c)
            })
    }

    /// Every real root in [lo, hi] where p changes sign or vanishes exactly, ascending, each
    /// within `tolerance` of a true root (the bracket it was bisected down to is that narrow).
    /// Roots of even multiplicity where p touches zero without reaching it in floating point are
    /// not sign changes and are not reported; the zero polynomial has no roots reported.
    pub fn real_roots_in(&self, lo: f64, hi: f64, tolerance: f64) -> Vec<f64> {
        // An empty or NaN interval has no roots.
        if lo.partial_cmp(&hi).is_none_or(|order| order.is_gt()) {
            return Vec::new();
        }
        let degree = self.degree();
        if degree == 0 {
            return Vec::new();
        }
        // The monotone pieces: split at the critical points inside (lo, hi).
        let mut ends = vec![lo];
        if degree >= 2 {
            let critical = self.derivative().real_roots_in(lo, hi, tolerance);
            ends.extend(critical.into_iter().filter(|&c| c > lo && c < hi));
        }
        ends.push(hi);
        let mut roots: Vec<f64> = Vec::new();
        for piece in ends.windows(2) {
            let (a, b) = (piece[0], piece[1]);
            let (fa, fb) = (self.eval(a), self.eval(b));
            let root = if fa == 0.0 {
                Some(a)
            } else if fb == 0.0 {
                Some(b)
            } else if fa.signum() != fb.signum() {
                Some(self.bisect(a, b, fa, tolerance))
            } else {
                None
            };
            if let Some(r) = root {
                if roots.last().is_none_or(|last| r - last > tolerance) {
                    roots.push(r);
                }
            }
        }
        roots
    }

    /// The root in [a, b], given p(a) = fa and a sign change across the bracket: halves the
    /// bracket, keeping the change inside, until it is at most `tolerance` wide (or cannot be
    /// split further in f64), then answers its midpoint.
    fn bisect(&self, mut a: f64, mut b: f64, fa: f64, tolerance: f64) -> f64 {
        let sign_a = fa.signum();
        while b - a > tolerance {
            let mid = 0.5 * (a + b);
            if mid <= a || mid >= b {
                break;
            }
            let fm = self.eval(mid);
            if fm == 0.0 {
                return mid;
            }
            if fm.signum() == sign_a {
                a = mid;
            } else {
                b = mid;
            }
        }
        0.5 * (a + b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (x − r₁)(x − r₂)… expanded.
    fn from_roots(roots: &[f64]) -> Polynomial {
        roots.iter().fold(Polynomial::constant(1.0), |p, r| {
            p.mul(&Polynomial::new(vec![-r, 1.0]))
        })
    }

    #[test]
    fn the_roots_of_a_product_of_factors_are_found_to_the_tolerance() {
        let truth = [-0.93, -0.41, -0.4, 0.02, 0.5, 0.77];
        let p = from_roots(&truth).combine_scaled(3.7);
        let roots = p.real_roots_in(-1.0, 1.0, 1e-12);
        assert_eq!(roots.len(), truth.len(), "{roots:?}");
        for (got, want) in roots.iter().zip(truth) {
            assert!((got - want).abs() <= 1e-11, "{got} vs {want}");
        }
    }

    #[test]
    fn roots_outside_the_interval_and_complex_pairs_are_not_reported() {
        // (x² + 1)(x − 3)(x + 0.25): one real root inside [−1, 1].
        let p = from_roots(&[3.0, -0.25]).mul(&Polynomial::new(vec![1.0, 0.0, 1.0]));
        let roots = p.real_roots_in(-1.0, 1.0, 1e-12);
        assert_eq!(roots.len(), 1);
        assert!((roots[0] + 0.25).abs() <= 1e-11);
    }

    #[test]
    fn an_affine_substitution_is_the_same_function() {
        let p = Polynomial::new(vec![0.3, -1.2, 0.7, 2.5, -0.4]);
        let q = p.substitute_affine(0.25, -1.5);
        for y in [-1.0, -0.2, 0.0, 0.6, 1.3] {
            let (a, b) = (q.eval(y), p.eval(0.25 - 1.5 * y));
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
    }

    impl Polynomial {
        fn combine_scaled(&self, k: f64) -> Self {
            Self::combine(k, self, 0.0, self)
        }
    }
}
