//! Airspeeds (eqs 1.75–1.79): equivalent and calibrated airspeed, impact pressure, pitot
//! stagnation pressure and temperature, and the inverse conversions used to set up a flight.
//!
//! Subsonic only (eq 1.78 is the isentropic pitot relation); callers keep M < 1.

use super::environment::{Atmosphere, GAMMA_AIR, P0_PA, R_AIR, T0_K};
use crate::maths::{self, lanes::LANES, pow_positive, Real};

/// γ/(γ − 1) = 3.5 for air.
const GAMMA_OVER_GM1: f64 = GAMMA_AIR / (GAMMA_AIR - 1.0);
/// (γ − 1)/2 = 0.2 for air.
const HALF_GM1: f64 = (GAMMA_AIR - 1.0) / 2.0;

/// Eq 1.75: equivalent airspeed V_EAS = V √σ, m/s.
#[inline(always)]
pub fn equivalent_airspeed_mps<R: Real>(true_airspeed_mps: R, atmosphere: &Atmosphere<R>) -> R {
    true_airspeed_mps * atmosphere.sigma_rel.sqrt()
}

/// Eq 1.79: stagnation temperature ratio T′/T = 1 + (γ−1)/2 M².
#[inline(always)]
pub fn stagnation_temperature_ratio<R: Real>(mach: R) -> R {
    // (M (γ−1)/2) M + 1: the bits of 1 + (γ−1)/2 M² written left to right (× and + commute exactly).
    mach * HALF_GM1 * mach + 1.0
}

/// Eq 1.78: stagnation (pitot) pressure ratio P′/P = (1 + (γ−1)/2 M²)^(γ/(γ−1)), subsonic.
#[inline(always)]
pub fn stagnation_pressure_ratio<R: Real>(mach: R) -> R {
    stagnation_temperature_ratio(mach).pow_positive(GAMMA_OVER_GM1)
}

/// Eq 1.77: impact pressure Q_c = P′ − P, Pa.
#[inline(always)]
pub fn impact_pressure_pa<R: Real>(mach: R, static_pressure_pa: R) -> R {
    static_pressure_pa * (stagnation_pressure_ratio(mach) - 1.0)
}

/// Eq 1.76 **as corrected** (SPEC_NOTES §0 #6): the "−1" inside the root is restored,
/// V_CAS = √( 2γ/(γ−1) · R T0 · [ (Q_c/P0 + 1)^((γ−1)/γ) − 1 ] ), m/s.
/// At sea level this returns V exactly; at Q_c = 0 it returns 0.
#[inline(always)]
pub fn calibrated_airspeed_from_impact_pressure_mps<R: Real>(impact_pressure_pa: R) -> R {
    let bracket = (impact_pressure_pa / P0_PA + 1.0).pow_positive(1.0 / GAMMA_OVER_GM1) - 1.0;
    (bracket * (2.0 * GAMMA_OVER_GM1 * R_AIR * T0_K)).sqrt()
}

/// Eq 1.76 exactly as printed (no "−1"; gives 760.92 m/s at V = 0). Kept only so the
/// misprint can be reproduced and compared; never used by the model.
pub fn calibrated_airspeed_as_printed_mps(impact_pressure_pa: f64) -> f64 {
    let bracket = (impact_pressure_pa / P0_PA + 1.0).powf(1.0 / GAMMA_OVER_GM1);
    (2.0 * GAMMA_OVER_GM1 * R_AIR * T0_K * bracket).sqrt()
}

/// All airspeeds and pitot quantities at one flight condition (one aircraft, or a batch in
/// lanes: [`crate::maths::F64s`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Airspeeds<R = f64> {
    pub true_airspeed_mps: R,
    pub mach: R,
    pub equivalent_airspeed_mps: R,
    pub calibrated_airspeed_mps: R,
    /// Dynamic pressure q̄ = ρV²/2, Pa (eq 1.38).
    pub dynamic_pressure_pa: R,
    pub impact_pressure_pa: R,
    pub stagnation_pressure_pa: R,
    pub stagnation_temperature_k: R,
}

crate::lane_accessor!(Airspeeds {
    true_airspeed_mps,
    mach,
    equivalent_airspeed_mps,
    calibrated_airspeed_mps,
    dynamic_pressure_pa,
    impact_pressure_pa,
    stagnation_pressure_pa,
    stagnation_temperature_k,
});

/// Eqs 1.75–1.79 at a true airspeed in a given atmosphere.
#[inline(always)]
pub fn airspeeds<R: Real>(true_airspeed_mps: R, atmosphere: &Atmosphere<R>) -> Airspeeds<R> {
    let mach = true_airspeed_mps / atmosphere.speed_of_sound_mps;
    let impact = impact_pressure_pa(mach, atmosphere.pressure_pa);
    Airspeeds {
        true_airspeed_mps,
        mach,
        equivalent_airspeed_mps: equivalent_airspeed_mps(true_airspeed_mps, atmosphere),
        calibrated_airspeed_mps: calibrated_airspeed_from_impact_pressure_mps(impact),
        dynamic_pressure_pa: atmosphere.density_kgpm3 * 0.5 * true_airspeed_mps * true_airspeed_mps,
        impact_pressure_pa: impact,
        stagnation_pressure_pa: atmosphere.pressure_pa + impact,
        stagnation_temperature_k: atmosphere.temperature_k * stagnation_temperature_ratio(mach),
    }
}

/// How a user states a speed when setting up a flight.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedSpec {
    /// True airspeed, m/s.
    Tas(f64),
    /// Equivalent airspeed, m/s.
    Eas(f64),
    /// Calibrated airspeed, m/s.
    Cas(f64),
    /// Mach number.
    Mach(f64),
}

/// Inverse of eq 1.76: impact pressure from a calibrated airspeed, Pa.
#[inline(always)]
pub fn impact_pressure_from_calibrated_pa(calibrated_airspeed_mps: f64) -> f64 {
    let bracket = calibrated_airspeed_mps * calibrated_airspeed_mps / (2.0 * GAMMA_OVER_GM1 * R_AIR * T0_K);
    P0_PA * (pow_positive(1.0 + bracket, GAMMA_OVER_GM1) - 1.0)
}

/// Inverse of eqs 1.77–1.78: Mach number from impact pressure and static pressure.
#[inline(always)]
pub fn mach_from_impact_pressure(impact_pressure_pa: f64, static_pressure_pa: f64) -> f64 {
    let ratio = pow_positive(impact_pressure_pa / static_pressure_pa + 1.0, 1.0 / GAMMA_OVER_GM1);
    ((ratio - 1.0) / HALF_GM1).sqrt()
}

/// Converts a speed given as TAS, EAS, CAS or Mach to true airspeed at an atmosphere, m/s.
/// Inverts eqs 1.75–1.78 in closed form.
pub fn true_airspeed_mps(speed: SpeedSpec, atmosphere: &Atmosphere) -> f64 {
    SpeedTarget::new(speed).true_airspeed_mps(atmosphere)
}

/// A speed to fly, with what does not depend on the atmosphere worked out once: a CAS
/// becomes its impact pressure (the inverse of eq 1.76), so each conversion to true
/// airspeed costs one power instead of two. Gives the same bits as [`true_airspeed_mps`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpeedTarget {
    Tas(f64),
    Eas(f64),
    Mach(f64),
    /// The impact pressure Q_c of the calibrated airspeed, Pa.
    ImpactPressure(f64),
}

impl SpeedTarget {
    pub fn new(speed: SpeedSpec) -> Self {
        match speed {
            SpeedSpec::Tas(tas) => SpeedTarget::Tas(tas),
            SpeedSpec::Eas(eas) => SpeedTarget::Eas(eas),
            SpeedSpec::Mach(mach) => SpeedTarget::Mach(mach),
            SpeedSpec::Cas(cas) => SpeedTarget::ImpactPressure(impact_pressure_from_calibrated_pa(cas)),
        }
    }

    /// True airspeed at an atmosphere, m/s (eqs 1.75–1.78 inverted).
    #[inline]
    pub fn true_airspeed_mps(self, atmosphere: &Atmosphere) -> f64 {
        match self {
            SpeedTarget::Tas(tas) => tas,
            SpeedTarget::Eas(eas) => eas / atmosphere.sigma_rel.sqrt(),
            SpeedTarget::Mach(mach) => mach * atmosphere.speed_of_sound_mps,
            SpeedTarget::ImpactPressure(qc) => mach_from_impact_pressure(qc, atmosphere.pressure_pa) * atmosphere.speed_of_sound_mps,
        }
    }
}

/// [`SpeedTarget::true_airspeed_mps`] of [`LANES`] targets at their atmospheres, lane by
/// lane bit-identical to it: the one power of the CAS lanes (eq 1.78 inverted) runs in
/// vector lanes; other lanes feed it a dummy 1 and keep their own conversion.
#[inline(always)]
pub fn true_airspeeds_lanes(targets: &[SpeedTarget; LANES], atmospheres: &[Atmosphere; LANES]) -> [f64; LANES] {
    let mut base = [1.0; LANES];
    for lane in 0..LANES {
        if let SpeedTarget::ImpactPressure(qc) = targets[lane] {
            base[lane] = qc / atmospheres[lane].pressure_pa + 1.0;
        }
    }
    let ln_base = maths::lanes::ln(&base);
    let exponent: [f64; LANES] = std::array::from_fn(|lane| (1.0 / GAMMA_OVER_GM1) * ln_base[lane]);
    let ratio = maths::lanes::exp(&exponent);
    std::array::from_fn(|lane| match targets[lane] {
        SpeedTarget::ImpactPressure(_) => ((ratio[lane] - 1.0) / HALF_GM1).sqrt() * atmospheres[lane].speed_of_sound_mps,
        other => other.true_airspeed_mps(&atmospheres[lane]),
    })
}
