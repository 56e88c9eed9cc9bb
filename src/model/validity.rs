//! The Simple Flight Model's domain, as pure checks on one state: where its equations are
//! defined (leaving it stops the aircraft) and where the chapter claims accuracy (leaving it
//! is a warning, the flight goes on). `step::finish` calls them after every step; trim uses
//! the same angle-of-attack bound.
//!
//! Hard limits (SPEC_NOTES references):
//! - V > 0: eqs 1.7 divide by V (γ̇2, γ̇3) and eq 1.63 by 2V (p′ = b p / 2V); §2.1 on 1.7:
//!   "everything is singular at V → 0. Guard both."
//! - H ≤ 20 000 m geopotential: eq 1.10 defines the ISA to 20 km only; §2.2 on 1.10:
//!   "raise an error (or clamp, documented) for H > 20 000 m". We stop the aircraft.
//! - M < 1: eqs 1.41 (Prandtl–Glauert) and 1.78 (subsonic pitot) break at M = 1.
//!
//! Accuracy marks (warnings):
//! - M > 0.85: the chapter's target range (drag rise of eqs 1.44–1.45 beyond it).
//! - |α| > 0.3 rad: the lift is linear in α with no stall (§2.5: valid for |α| ≲ 10°);
//!   0.3 rad = 17° is the outer edge of plausibility, the bound trim accepts.
//! - ω below flight idle 0.325 (the engine model of eqs 1.18–1.31 is fitted above it).

use crate::State;
use crate::environment::{self, MAX_GEOPOTENTIAL_M};
use crate::propulsion::IDLE_SPEED;

/// Mach number above which the model's accuracy is questionable (chapter targets 0.85).
pub const MACH_WARNING: f64 = 0.85;
/// Mach number at which the model stops being defined (eqs 1.41, 1.78): a hard limit.
pub const MACH_LIMIT: f64 = 1.0;
/// Largest |α| at which the linear, stall-free lift is plausible, rad (SPEC_NOTES §2.5).
pub const MAX_ALPHA_RAD: f64 = 0.3;
/// The ceiling of eq 1.10 as a geometric height (eq 1.12 inverse of H = 20 000 m):
/// 20 063.1237 m.
pub fn ceiling_geometric_m() -> f64 {
    environment::geometric_from_geopotential_m(MAX_GEOPOTENTIAL_M)
}

/// Why an aircraft left the model's domain (beside Mach ≥ 1, which `step` handles).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DomainExit {
    /// V ≤ 0: eqs 1.7 and 1.63 divide by V.
    AirspeedNotPositive,
    /// H > 20 000 m: the atmosphere of eq 1.10 is undefined.
    AboveCeiling,
}

/// The first domain boundary that a step from `from` (inside the domain) to `to` crosses,
/// with the fraction of the step in [0, 1] at which it crosses (linear in the step), or
/// `None` when `to` is inside. `to_geopotential_m` is H of `to` (eq 1.12).
#[inline]
pub fn domain_exit(from: &State, to: &State, to_geopotential_m: f64) -> Option<(DomainExit, f64)> {
    let stalled = (to.airspeed_mps <= 0.0)
        .then(|| (DomainExit::AirspeedNotPositive, crossing_fraction(from.airspeed_mps, to.airspeed_mps, 0.0)));
    let above = (to_geopotential_m > MAX_GEOPOTENTIAL_M)
        .then(|| (DomainExit::AboveCeiling, crossing_fraction(from.altitude_m, to.altitude_m, ceiling_geometric_m())));
    match (stalled, above) {
        (Some(a), Some(b)) => Some(if b.1 < a.1 { b } else { a }),
        (a, b) => a.or(b),
    }
}

/// Fraction of a step at which a quantity going linearly from `from` to `to` reaches
/// `limit`, clamped to [0, 1] (1 when the step does not move it).
#[inline]
pub fn crossing_fraction(from: f64, to: f64, limit: f64) -> f64 {
    let fraction = (from - limit) / (from - to);
    if fraction.is_finite() { fraction.clamp(0.0, 1.0) } else { 1.0 }
}

/// True beyond the chapter's Mach accuracy mark (M > 0.85).
#[inline]
pub fn mach_beyond_accuracy(mach: f64) -> bool {
    mach > MACH_WARNING
}

/// True when |α| exceeds the plausible range of the linear lift (|α| > 0.3 rad).
#[inline]
pub fn alpha_beyond_validity(alpha_rad: f64) -> bool {
    alpha_rad.abs() > MAX_ALPHA_RAD
}

/// True when the engine runs below flight idle (ω < 0.325), where its model is not fitted.
#[inline]
pub fn engine_below_range(engine_speed: f64) -> bool {
    engine_speed < IDLE_SPEED - 1e-9
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ceiling_is_20_km_geopotential() {
        assert!((ceiling_geometric_m() - 20_063.1237).abs() < 1e-3, "{}", ceiling_geometric_m());
    }

    #[test]
    fn a_step_through_zero_airspeed_exits_where_v_crosses_zero() {
        let from = State { airspeed_mps: 0.3, altitude_m: 1000.0, ..State::default() };
        let to = State { airspeed_mps: -0.1, ..from };
        let (exit, fraction) = domain_exit(&from, &to, 1000.0).expect("V crossed 0");
        assert_eq!(exit, DomainExit::AirspeedNotPositive);
        assert!((fraction - 0.75).abs() < 1e-15, "{fraction}");
        assert_eq!(domain_exit(&from, &from, 1000.0), None);
    }

    #[test]
    fn the_earlier_of_two_crossings_is_the_exit() {
        let from = State { airspeed_mps: 1.0, altitude_m: 20_060.0, ..State::default() };
        let to = State { airspeed_mps: -1.0, altitude_m: 20_066.0, ..from };
        let h = environment::geopotential_from_geometric_m(to.altitude_m);
        let (exit, fraction) = domain_exit(&from, &to, h).expect("both crossed");
        assert_eq!(exit, DomainExit::AirspeedNotPositive);
        assert!((fraction - 0.5).abs() < 1e-12);
        let later_stall = State { airspeed_mps: -0.01, ..to };
        let (exit, fraction) = domain_exit(&from, &later_stall, h).expect("both crossed");
        assert_eq!(exit, DomainExit::AboveCeiling);
        assert!((fraction - 3.1237 / 6.0).abs() < 1e-3, "{fraction}");
    }
}
