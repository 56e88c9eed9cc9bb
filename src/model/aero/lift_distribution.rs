//! Spanwise lift distribution and its integrals (eqs 1.54–1.67).
//!
//! The loading shape is ∂(η) = λ + (1 − λ) e(η) with e(η) = (4/π)√(1 − η²) (eqs 1.55–1.56),
//! η = 2y/b. I_N(η1) = ∫₀^η1 ∂(η) ηᴺ dη = λ C_N(η1) + (1 − λ) E_N(η1) (eqs 1.64–1.67).

use std::f64::consts::PI;

use crate::maths::Real;

/// Eq 1.56: elliptic loading e(η) = (4/π)√(1 − η²).
#[inline]
pub fn elliptic_loading(eta: f64) -> f64 {
    4.0 / PI * (1.0 - eta * eta).max(0.0).sqrt()
}

/// Eq 1.57 argument f = (2πA/a_2D)/14 = A/(14κ), clamped to [0, 1] where the polynomial is
/// meaningful (SPEC_NOTES §2.7 decision).
#[inline]
pub fn planform_parameter(aspect_ratio: f64, slope_ratio: f64) -> f64 {
    (aspect_ratio / (14.0 * slope_ratio)).clamp(0.0, 1.0)
}

/// Eq 1.57: uniform fraction of the loading λ = −0.1535f³ − 0.3121f² + 1.4647f.
#[inline]
pub fn uniform_fraction(planform_parameter: f64) -> f64 {
    let f = planform_parameter;
    ((-0.1535 * f - 0.3121) * f + 1.4647) * f
}

/// Eq 1.55: loading shape ∂(η) = λ + (1 − λ) e(η).
#[inline]
pub fn loading_shape(eta: f64, uniform_fraction: f64) -> f64 {
    uniform_fraction + (1.0 - uniform_fraction) * elliptic_loading(eta)
}

/// Eq 1.66: uniform-part integral C_N(η1) = η1^(N+1)/(N+1).
pub fn uniform_integral(order: u32, eta1: f64) -> f64 {
    eta1.powi(order as i32 + 1) / f64::from(order + 1)
}

/// Eq 1.67 closed forms of E_N(η1) = ∫₀^η1 e(η) ηᴺ dη for N = 0, 1, 2.
/// E2 uses the corrected closed form, so E2(1) = 1/4 (SPEC_NOTES §0 #4; printed 1/3).
pub fn elliptic_integral(order: u32, eta1: f64) -> f64 {
    let root = (1.0 - eta1 * eta1).max(0.0).sqrt();
    match order {
        0 => 2.0 / PI * (eta1 * root + crate::maths::asin(eta1)),
        1 => 4.0 / (3.0 * PI) * (1.0 - root * root * root),
        2 => (crate::maths::asin(eta1) - eta1 * root * (1.0 - 2.0 * eta1 * eta1)) / (2.0 * PI),
        _ => panic!("eq 1.67 defines E_N for N = 0, 1, 2 only (asked for {order})"),
    }
}

/// Eq 1.66: I_N(η1) = λ C_N(η1) + (1 − λ) E_N(η1).
pub fn lift_integral(order: u32, eta1: f64, uniform_fraction: f64) -> f64 {
    uniform_fraction * uniform_integral(order, eta1) + (1.0 - uniform_fraction) * elliptic_integral(order, eta1)
}

/// I_N(η_outer) − I_N(η_inner): the part of the integral a control surface spans.
pub fn lift_integral_span(order: u32, inner_eta: f64, outer_eta: f64, uniform_fraction: f64) -> f64 {
    lift_integral(order, outer_eta, uniform_fraction) - lift_integral(order, inner_eta, uniform_fraction)
}

/// Eq 1.65: spanwise centre of lift η_L = I1(1)/I0(1) and of the roll-damping load
/// η_K = I2(1)/I1(1).
pub fn load_centres(uniform_fraction: f64) -> (f64, f64) {
    let i0 = lift_integral(0, 1.0, uniform_fraction);
    let i1 = lift_integral(1, 1.0, uniform_fraction);
    let i2 = lift_integral(2, 1.0, uniform_fraction);
    (i1 / i0, i2 / i1)
}

/// Eq 1.63 as corrected (SPEC_NOTES §0 #3): the symmetric wing's rolling-moment
/// coefficient C_K = −a p′ I2(1) (reference S·b/2). The printed α I1(1) cross term comes
/// from integrating one half-wing only and cancels over the span.
#[inline(always)]
pub fn roll_damping_coefficient<R: Real>(lift_slope_per_rad: R, reduced_roll_rate: R, second_moment: R) -> R {
    -lift_slope_per_rad * reduced_roll_rate * second_moment
}
