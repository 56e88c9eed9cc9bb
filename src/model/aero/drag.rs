//! Drag build-up (eqs 1.42–1.45) and the control-surface drag increment (eq 1.68).

use crate::maths::Real;

/// Lock's drag-divergence offset as printed in eq 1.45 (exactly (0.1/80)^(1/3) = 0.107722;
/// SPEC_NOTES §0 #15 keeps 0.1078 for conformance).
pub const LOCK_OFFSET: f64 = 0.1078;

/// Eq 1.45: critical Mach number M_crit = k_T − t/c − 0.1 |C_L| − 0.1078.
/// |C_L| so that negative lift does not raise M_crit (SPEC_NOTES §2.5 decision).
#[inline(always)]
pub fn critical_mach<R: Real>(korn_factor: R, thickness_ratio: R, lift_coefficient: R) -> R {
    korn_factor - thickness_ratio - lift_coefficient.abs() * 0.1 - LOCK_OFFSET
}

/// Eq 1.44 as corrected (SPEC_NOTES §0 #8): C_Dw = 20 · max(0, M − M_crit)⁴.
#[inline(always)]
pub fn wave_drag_coefficient<R: Real>(mach: R, critical_mach: R) -> R {
    let excess = (mach - critical_mach).max(R::splat(0.0));
    let squared = excess * excess;
    squared * 20.0 * squared
}

/// Eq 1.44 exactly as printed: 20 (M − M_crit)⁴, positive below M_crit too. Comparison only.
pub fn wave_drag_coefficient_as_printed(mach: f64, critical_mach: f64) -> f64 {
    20.0 * (mach - critical_mach).powi(4)
}

/// Eq 1.43 factor 1/(π e A), with the product πe given directly (computed once per aircraft).
#[inline]
pub fn induced_drag_factor(pi_e: f64, aspect_ratio: f64) -> f64 {
    1.0 / (pi_e * aspect_ratio)
}

/// Eq 1.43: induced drag C_Di = C_L² / (π e A), with the factor from [`induced_drag_factor`].
#[inline(always)]
pub fn induced_drag_coefficient<R: Real>(lift_coefficient: R, induced_drag_factor: R) -> R {
    lift_coefficient * lift_coefficient * induced_drag_factor
}

/// Eq 1.68 factor 1.7 (c_F/c)^1.38 (S_F/S); multiply by sin²δ for ΔC_D.
#[inline]
pub fn control_drag_factor(chord_ratio: f64, span_fraction: f64) -> f64 {
    1.7 * crate::maths::pow(chord_ratio, 1.38) * span_fraction
}

/// Eq 1.68: ΔC_D = 1.7 (c_F/c)^1.38 (S_F/S) sin²δ, with the factor from
/// [`control_drag_factor`]. Even in δ. The sine comes from the maths seam, so a batch of
/// aircraft can take it in vector lanes ([`control_drag_from_sine`]) with the same bits.
#[inline]
pub fn control_drag_coefficient(drag_factor: f64, deflection_rad: f64) -> f64 {
    control_drag_from_sine(drag_factor, crate::maths::sin_cos(deflection_rad).0)
}

/// Eq 1.68 with sin δ given.
#[inline(always)]
pub fn control_drag_from_sine<R: Real>(drag_factor: R, deflection_sine: R) -> R {
    drag_factor * deflection_sine * deflection_sine
}
