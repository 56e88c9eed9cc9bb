//! Central-difference Jacobians for the linearisation of eqs 1.82–1.83.

use nalgebra::DMatrix;

/// Relative step of every central difference: h_j = 10⁻⁶ · max(|x_j|, typical_j). With
/// double precision this balances truncation (∝ h²) and rounding (∝ ε/h) at about 1e-10
/// relative for the smooth functions of the model.
pub const RELATIVE_STEP: f64 = 1e-6;

/// The difference step for a value of a given typical magnitude.
#[inline]
pub fn difference_step(value: f64, typical_magnitude: f64) -> f64 {
    RELATIVE_STEP * value.abs().max(typical_magnitude)
}

/// ∂f/∂x at x0 by central differences: column j is (f(x0 + h_j e_j) − f(x0 − h_j e_j))/2h_j.
pub fn central_difference(f: impl Fn(&[f64]) -> Vec<f64>, x0: &[f64], steps: &[f64]) -> DMatrix<f64> {
    let rows = f(x0).len();
    let mut jacobian = DMatrix::zeros(rows, x0.len());
    for (j, step) in steps.iter().enumerate() {
        let (mut plus, mut minus) = (x0.to_vec(), x0.to_vec());
        plus[j] += step;
        minus[j] -= step;
        let (f_plus, f_minus) = (f(&plus), f(&minus));
        for i in 0..rows {
            jacobian[(i, j)] = (f_plus[i] - f_minus[i]) / (2.0 * step);
        }
    }
    jacobian
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differentiates_a_polynomial_map() {
        let jacobian = central_difference(|x| vec![x[0] * x[0] * x[1], x[1].sin()], &[2.0, 0.5], &[1e-6, 1e-6]);
        assert!((jacobian[(0, 0)] - 2.0).abs() < 1e-8);
        assert!((jacobian[(0, 1)] - 4.0).abs() < 1e-8);
        assert!((jacobian[(1, 1)] - 0.5f64.cos()).abs() < 1e-9);
        assert!(jacobian[(1, 0)].abs() < 1e-12);
    }
}
