//! The wing and tail sections (eq 1.40): properties of the airfoil alone, used by the
//! aerodynamics block (eq 1.41) and by the aircraft definition's checks (A ≤ 14κ for eq
//! 1.57), so neither of those needs the other.

use std::f64::consts::PI;

/// Eq 1.40: incompressible section lift-curve slope a_2D = 2π + 4.9 (t/c), per rad.
/// (SPEC_NOTES §0 #16: no Mach number here; compressibility enters only via eq 1.41.)
#[inline]
pub fn section_lift_slope_per_rad(thickness_ratio: f64) -> f64 {
    2.0 * PI + 4.9 * thickness_ratio
}

/// κ = a_2D / 2π, the section-slope ratio of eq 1.41.
#[inline]
pub fn section_slope_ratio(thickness_ratio: f64) -> f64 {
    section_lift_slope_per_rad(thickness_ratio) / (2.0 * PI)
}
