//! A small damped Newton solver for square nonlinear systems r(z) = 0: central-difference
//! Jacobian, step limits, box bounds by projection and a backtracking (Armijo) line search
//! on the merit ½‖r‖².

use nalgebra::{DMatrix, DVector};

/// Settings of one solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonSettings<const N: usize> {
    /// Central-difference step of each unknown, in its own unit.
    pub difference_steps: [f64; N],
    /// Largest change of each unknown in one iteration (the whole step is scaled down).
    pub max_steps: [f64; N],
    /// Lower and upper bounds of each unknown; iterates are projected into the box.
    pub lower_bounds: [f64; N],
    pub upper_bounds: [f64; N],
    /// Converged when ‖r‖₂ falls to this.
    pub residual_tolerance: f64,
    pub max_iterations: usize,
}

/// Why the iteration stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewtonStop {
    Converged,
    /// The Jacobian could not be factorised.
    SingularJacobian,
    /// The line search found no decrease.
    Stalled,
    IterationLimit,
    /// The residual function returned a non-finite value.
    NotFinite,
}

/// Result of a solve: the last iterate whatever the stop reason.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonResult<const N: usize> {
    pub unknowns: [f64; N],
    pub residuals: [f64; N],
    pub residual_norm: f64,
    pub iterations: usize,
    pub stop: NewtonStop,
}

fn norm<const N: usize>(values: &[f64; N]) -> f64 {
    values.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn is_finite<const N: usize>(values: &[f64; N]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// ∂r/∂z by central differences, column j with step h_j.
pub fn central_jacobian<const N: usize>(
    residual: &mut impl FnMut(&[f64; N]) -> [f64; N],
    z: &[f64; N],
    steps: &[f64; N],
) -> DMatrix<f64> {
    let mut jacobian = DMatrix::<f64>::zeros(N, N);
    for j in 0..N {
        let (mut plus, mut minus) = (*z, *z);
        plus[j] += steps[j];
        minus[j] -= steps[j];
        let (r_plus, r_minus) = (residual(&plus), residual(&minus));
        for i in 0..N {
            jacobian[(i, j)] = (r_plus[i] - r_minus[i]) / (2.0 * steps[j]);
        }
    }
    jacobian
}

/// z + t·Δ projected into the bounds.
fn trial_point<const N: usize>(z: &[f64; N], step: &DVector<f64>, t: f64, settings: &NewtonSettings<N>) -> [f64; N] {
    std::array::from_fn(|i| (z[i] + t * step[i]).clamp(settings.lower_bounds[i], settings.upper_bounds[i]))
}

/// Newton step −J⁻¹ r, scaled so that no unknown moves more than its max step.
fn limited_step<const N: usize>(
    jacobian: DMatrix<f64>,
    residuals: &[f64; N],
    settings: &NewtonSettings<N>,
) -> Option<DVector<f64>> {
    let rhs = -DVector::<f64>::from_column_slice(residuals);
    let step = jacobian.lu().solve(&rhs)?;
    if !step.iter().all(|v| v.is_finite()) {
        return None;
    }
    let ratio = (0..N).map(|i| step[i].abs() / settings.max_steps[i]).fold(1.0_f64, f64::max);
    Some(step / ratio)
}

/// Solves r(z) = 0 from `initial`.
pub fn solve<const N: usize>(
    mut residual: impl FnMut(&[f64; N]) -> [f64; N],
    initial: [f64; N],
    settings: &NewtonSettings<N>,
) -> NewtonResult<N> {
    let mut z = trial_point(&initial, &DVector::zeros(N), 0.0, settings);
    let mut r = residual(&z);
    let result = |z: [f64; N], r: [f64; N], iterations, stop| NewtonResult {
        unknowns: z,
        residuals: r,
        residual_norm: norm(&r),
        iterations,
        stop,
    };
    for iteration in 0..settings.max_iterations {
        if !is_finite(&r) {
            return result(z, r, iteration, NewtonStop::NotFinite);
        }
        let current = norm(&r);
        if current <= settings.residual_tolerance {
            return result(z, r, iteration, NewtonStop::Converged);
        }
        let jacobian = central_jacobian(&mut residual, &z, &settings.difference_steps);
        let Some(step) = limited_step(jacobian, &r, settings) else {
            return result(z, r, iteration, NewtonStop::SingularJacobian);
        };
        match line_search(&mut residual, &z, &step, current, settings) {
            Some((next_z, next_r)) => (z, r) = (next_z, next_r),
            None => return result(z, r, iteration + 1, NewtonStop::Stalled),
        }
    }
    let stop = if norm(&r) <= settings.residual_tolerance { NewtonStop::Converged } else { NewtonStop::IterationLimit };
    result(z, r, settings.max_iterations, stop)
}

/// Backtracking: halve t from 1 until ‖r(z + tΔ)‖ ≤ (1 − 10⁻⁴ t)‖r(z)‖ (at most 30 halvings).
fn line_search<const N: usize>(
    residual: &mut impl FnMut(&[f64; N]) -> [f64; N],
    z: &[f64; N],
    step: &DVector<f64>,
    current_norm: f64,
    settings: &NewtonSettings<N>,
) -> Option<([f64; N], [f64; N])> {
    let mut t = 1.0;
    for _ in 0..30 {
        let trial = trial_point(z, step, t, settings);
        let r = residual(&trial);
        let trial_norm = norm(&r);
        if is_finite(&r) && trial_norm <= (1.0 - 1e-4 * t) * current_norm {
            return Some((trial, r));
        }
        t *= 0.5;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_coupled_quadratic() {
        let settings = NewtonSettings {
            difference_steps: [1e-7; 2],
            max_steps: [1.0; 2],
            lower_bounds: [-10.0; 2],
            upper_bounds: [10.0; 2],
            residual_tolerance: 1e-12,
            max_iterations: 50,
        };
        let result = solve(|z| [z[0] * z[0] + z[1] - 3.0, z[0] - z[1] + 1.0], [5.0, -5.0], &settings);
        assert_eq!(result.stop, NewtonStop::Converged);
        assert!((result.unknowns[0] - 1.0).abs() < 1e-9 || (result.unknowns[0] + 2.0).abs() < 1e-9);
    }
}
