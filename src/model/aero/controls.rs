//! Trailing-edge controls: plain flaps and ailerons (eqs 1.68–1.74).

use std::f64::consts::PI;

use crate::maths::Real;

/// Eq 1.70: hinge angle φ with cos φ = 2 c_F/c − 1, rad.
#[inline]
pub fn hinge_angle_rad(chord_ratio: f64) -> f64 {
    crate::maths::acos(2.0 * chord_ratio - 1.0)
}

/// Eq 1.70: thin-aerofoil flap effectiveness α_δ = 1 − (φ − sin φ)/π.
#[inline]
pub fn flap_effectiveness(chord_ratio: f64) -> f64 {
    let phi = hinge_angle_rad(chord_ratio);
    1.0 - (phi - crate::maths::sin_cos(phi).0) / PI
}

/// Eq 1.73: pitching-moment factor K_m = 0.3077 (0.805 − c_F/c) (ΔC_m = −K_m ΔC_l).
#[inline]
pub fn moment_factor(chord_ratio: f64) -> f64 {
    0.3077 * (0.805 - chord_ratio)
}

/// The exact thin-aerofoil ratio −Δc_m,c/4 / Δc_l = sin φ (1 − cos φ) / [4(π − φ + sin φ)],
/// which eq 1.73 fits linearly (SPEC_NOTES §2.8). For comparison and tests.
pub fn moment_factor_thin_aerofoil(chord_ratio: f64) -> f64 {
    let phi = hinge_angle_rad(chord_ratio);
    let (sin_phi, cos_phi) = crate::maths::sin_cos(phi);
    sin_phi * (1.0 - cos_phi) / (4.0 * (PI - phi + sin_phi))
}

/// Eq 1.72 as corrected (SPEC_NOTES §0 #5, slope a restored): symmetric flap lift
/// increment ΔC_L = a α_δ δ [I0(η_O) − I0(η_I)].
#[inline(always)]
pub fn flap_lift_increment<R: Real>(lift_slope_per_rad: R, effectiveness: R, deflection_rad: R, span_integral_i0: R) -> R {
    lift_slope_per_rad * effectiveness * deflection_rad * span_integral_i0
}

/// Eq 1.72 as corrected: antisymmetric aileron rolling-moment increment
/// ΔC_K = −a α_δ δ [I1(η_O) − I1(η_I)] (reference S·b/2). δ_A > 0 rolls left.
#[inline(always)]
pub fn aileron_roll_increment<R: Real>(lift_slope_per_rad: R, effectiveness: R, deflection_rad: R, span_integral_i1: R) -> R {
    -lift_slope_per_rad * effectiveness * deflection_rad * span_integral_i1
}

/// Eq 1.74 as corrected: flap pitching-moment increment about the wing quarter-chord
/// ΔC_M = −K_m ΔC_L (reference S_W c_W).
#[inline(always)]
pub fn flap_moment_increment<R: Real>(moment_factor: R, lift_increment: R) -> R {
    -moment_factor * lift_increment
}
