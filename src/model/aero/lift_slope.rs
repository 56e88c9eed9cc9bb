//! Lift-curve slopes (eqs 1.39–1.41).

use std::f64::consts::PI;

use crate::maths::Real;

pub use crate::airfoil::{section_lift_slope_per_rad, section_slope_ratio};

/// Eq 1.41, DATCOM lift-curve slope of an unswept wing:
/// a = 2πA / (2 + √(4 + (A/κ)²(1 − M²))), per rad. Valid for M < 1 (callers guard).
#[inline]
pub fn wing_lift_slope_per_rad(aspect_ratio: f64, mach: f64, slope_ratio: f64) -> f64 {
    let a_over_kappa = aspect_ratio / slope_ratio;
    let beta_squared = 1.0 - mach * mach;
    2.0 * PI * aspect_ratio / (2.0 + (4.0 + a_over_kappa * a_over_kappa * beta_squared).sqrt())
}

/// The A-dependent parts of eq 1.41 for one surface, so a state evaluation needs one sqrt
/// and one division.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlopeConstants<R = f64> {
    /// 2πA.
    pub two_pi_aspect: R,
    /// (A/κ)².
    pub aspect_over_kappa_squared: R,
}

crate::lane_gather!(SlopeConstants { two_pi_aspect, aspect_over_kappa_squared });

impl<R: Real> SlopeConstants<R> {
    /// Eq 1.41 at Mach M, per rad: identical to [`wing_lift_slope_per_rad`].
    #[inline(always)]
    pub fn slope_per_rad(&self, mach: R) -> R {
        self.two_pi_aspect / ((self.aspect_over_kappa_squared * (R::splat(1.0) - mach * mach) + 4.0).sqrt() + 2.0)
    }
}

impl SlopeConstants {
    pub fn new(aspect_ratio: f64, slope_ratio: f64) -> Self {
        let a_over_kappa = aspect_ratio / slope_ratio;
        SlopeConstants { two_pi_aspect: 2.0 * PI * aspect_ratio, aspect_over_kappa_squared: a_over_kappa * a_over_kappa }
    }

}
