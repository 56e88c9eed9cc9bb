//! Flight Environment block: the ISA atmosphere to 20 km and gravity (eqs 1.10–1.17,
//! Table 1.1).
//!
//! Pure functions of altitude; no ECS type lives here. Inputs are SI (metres), outputs SI.
//! The state integrates *geometric* altitude h (eq 1.9); every atmosphere call converts it
//! to *geopotential* H first (eq 1.12, SPEC_NOTES §0 #11).

use crate::maths::{F64s, Real, lanes::LANES};

/// Table 1.1: ISA nominal Earth radius for the geopotential conversion, m.
/// (This is the ISA's 6 356 766 m, not the mean radius the text mentions.)
pub const EARTH_RADIUS_M: f64 = 6_356_766.0;
/// Table 1.1: standard gravitational acceleration, m/s².
pub const G0_MPS2: f64 = 9.806_65;
/// Table 1.1: specific gas constant of air, J/(kg·K).
pub const R_AIR: f64 = 287.052_87;
/// Table 1.1: ratio of specific heats of air (the chapter's γ, not a flight-path angle).
pub const GAMMA_AIR: f64 = 1.4;
/// Table 1.1: sea-level pressure, Pa.
pub const P0_PA: f64 = 101_325.0;
/// Table 1.1: tropopause pressure as printed, Pa.
pub const P1_PA: f64 = 22_632.0;
/// Table 1.1: sea-level temperature, K.
pub const T0_K: f64 = 288.15;
/// Table 1.1: tropopause (stratosphere) temperature, K.
pub const T1_K: f64 = 216.65;
/// Table 1.1: tropospheric lapse rate L01, K/m.
pub const LAPSE_K_PER_M: f64 = -0.0065;
/// Tropopause geopotential altitude, m: (T1 − T0)/L01 = 11 000 exactly.
pub const TROPOPAUSE_M: f64 = 11_000.0;
/// L01/T0, per metre: θ = 1 + (L01/T0) H in the troposphere (a multiply, not a divide).
const LAPSE_OVER_T0_PER_M: f64 = LAPSE_K_PER_M / T0_K;
/// 1/T0 and 1/P0, so θ and δ are multiplies in the hot path.
const INVERSE_T0: f64 = 1.0 / T0_K;
const INVERSE_P0: f64 = 1.0 / P0_PA;
const INVERSE_RHO0: f64 = R_AIR * T0_K / P0_PA;
/// Upper limit of the model (eq 1.10 is defined to H = 20 km), geopotential m.
pub const MAX_GEOPOTENTIAL_M: f64 = 20_000.0;
/// Sea-level density derived as P0/(R T0) = 1.225 000 02 kg/m³ (Table 1.1 rounds to 1.225).
pub const RHO0_KGPM3: f64 = P0_PA / (R_AIR * T0_K);
/// Eq 1.14a exponent −g0/(R L01) = 5.255 879 81.
pub const TROPO_EXPONENT: f64 = -G0_MPS2 / (R_AIR * LAPSE_K_PER_M);
/// Eq 1.14b scale g0/(R T1) = 1.576 885 24e-4 per metre.
pub const STRATO_SCALE_PER_M: f64 = G0_MPS2 / (R_AIR * T1_K);

/// Sea-level speed of sound a0 = √(γ R T0) = 340.293 988 m/s (eq 1.15 at T0). A literal
/// because `sqrt` is not `const`; a unit test checks it against √(γ R T0) bit for bit.
pub const A0_MPS: f64 = 340.293_988_026_089;

/// How gravity varies with height (SPEC_NOTES §0 #12, §3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GravityModel {
    /// g = g0 everywhere (default).
    #[default]
    Constant,
    /// g = g0 (r0/(r0 + h))², consistent with eq 1.12: V²/2 + g0 H is then the exact energy.
    InverseSquare,
}

/// Which tropopause pressure feeds eq 1.14b (SPEC_NOTES §2.2, §5.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TropopausePressure {
    /// P1 = 22 632 Pa as printed in Table 1.1 (a −0.0401 Pa step at 11 km). Default.
    #[default]
    Printed,
    /// P1 = P0 (T1/T0)^5.2559 = 22 632.0401 Pa: pressure continuous at 11 km.
    Derived,
}

/// Options of the environment block.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvironmentOptions {
    pub gravity: GravityModel,
    pub tropopause_pressure: TropopausePressure,
}

/// The static air at one altitude with the referred ratios of eqs 1.16–1.17.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Atmosphere<R = f64> {
    /// Geopotential altitude H the state was evaluated at, m.
    pub geopotential_altitude_m: R,
    /// Static temperature T, K (eq 1.10).
    pub temperature_k: R,
    /// Static pressure P, Pa (eq 1.14).
    pub pressure_pa: R,
    /// Density ρ = P/(R T), kg/m³ (eq 1.13).
    pub density_kgpm3: R,
    /// Speed of sound a = √(γ R T), m/s (eq 1.15).
    pub speed_of_sound_mps: R,
    /// Relative pressure δ = P/P0 (eq 1.16).
    pub delta_rel: R,
    /// Relative temperature θ = T/T0 (eq 1.16).
    pub theta_rel: R,
    /// Relative density σ = ρ/ρ0 = δ/θ (eq 1.17).
    pub sigma_rel: R,
}

/// Outputs of the Flight Environment block (Table 1.2: δ, θ, ρ, g).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnvironmentOutputs<R = f64> {
    pub atmosphere: Atmosphere<R>,
    /// Gravitational acceleration g used in eq 1.7, m/s².
    pub gravity_mps2: R,
}

crate::lane_struct!(Atmosphere {
    geopotential_altitude_m,
    temperature_k,
    pressure_pa,
    density_kgpm3,
    speed_of_sound_mps,
    delta_rel,
    theta_rel,
    sigma_rel,
});
crate::lane_struct!(EnvironmentOutputs { atmosphere, gravity_mps2 });

/// Eq 1.12: geopotential altitude H = r0 h/(r0 + h) from geometric h, both in m.
#[inline(always)]
pub fn geopotential_from_geometric_m<R: Real>(geometric_m: R) -> R {
    geometric_m * EARTH_RADIUS_M / (geometric_m + EARTH_RADIUS_M)
}

/// Eq 1.12 inverse: geometric altitude h = r0 H/(r0 − H) from geopotential H, both in m.
#[inline]
pub fn geometric_from_geopotential_m(geopotential_m: f64) -> f64 {
    EARTH_RADIUS_M * geopotential_m / (EARTH_RADIUS_M - geopotential_m)
}

/// Gravity at geometric height h for the chosen model, m/s² (SPEC_NOTES §3).
#[inline(always)]
pub fn gravity_mps2<R: Real>(geometric_m: R, model: GravityModel) -> R {
    match model {
        GravityModel::Constant => R::splat(G0_MPS2),
        GravityModel::InverseSquare => {
            let ratio = R::splat(EARTH_RADIUS_M) / (geometric_m + EARTH_RADIUS_M);
            ratio * G0_MPS2 * ratio
        }
    }
}

/// Eq 1.10: ISA temperature at geopotential H, K: max(T0 + L01 H, T1).
#[inline(always)]
pub fn temperature_k<R: Real>(geopotential_m: R) -> R {
    (geopotential_m * LAPSE_K_PER_M + T0_K).max(R::splat(T1_K))
}

/// Eq 1.14's transcendental factor at geopotential H: θ^5.2559 in the troposphere
/// (H ≤ 11 km, as exp(5.2559 ln θ): the same value to a few ulp at half the cost of powf),
/// exp[−g0 (H − 11 000)/(R T1)] in the stratosphere. P = P0·factor, respectively P1·factor.
/// The layer is a select between the two arguments of one exp (ln 1 = 0 above 11 km).
#[inline(always)]
pub fn pressure_factor<R: Real>(geopotential_m: R) -> R {
    let troposphere = geopotential_m.le(R::splat(TROPOPAUSE_M));
    let theta = R::select(troposphere, geopotential_m * LAPSE_OVER_T0_PER_M + 1.0, R::splat(1.0));
    let stratosphere_exponent = (geopotential_m - TROPOPAUSE_M) * -STRATO_SCALE_PER_M;
    R::select(troposphere, theta.ln() * TROPO_EXPONENT, stratosphere_exponent).exp()
}

/// Eq 1.14: ISA pressure at geopotential H from its [`pressure_factor`], Pa.
#[inline(always)]
pub fn pressure_from_factor_pa<R: Real>(geopotential_m: R, tropopause: TropopausePressure, factor: R) -> R {
    let p1 = match tropopause {
        TropopausePressure::Printed => P1_PA,
        TropopausePressure::Derived => derived_tropopause_pressure_pa(),
    };
    R::select(geopotential_m.le(R::splat(TROPOPAUSE_M)), factor * P0_PA, factor * p1)
}

/// Eq 1.14: ISA pressure at geopotential H, Pa. Troposphere (H ≤ 11 km):
/// P0 (T/T0)^(−g0/(R L01)); stratosphere: P1 exp[−g0 (H − 11 000)/(R T1)].
#[inline(always)]
pub fn pressure_pa<R: Real>(geopotential_m: R, tropopause: TropopausePressure) -> R {
    pressure_from_factor_pa(geopotential_m, tropopause, pressure_factor(geopotential_m))
}

/// What the Flight Environment block needs of the altitude before it runs: the geopotential
/// H (eq 1.12) and the transcendental pressure factor (eq 1.14). Computed ahead of the
/// blocks so that a batch of aircraft can evaluate it in vector lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AltitudeTerms<R = f64> {
    pub geopotential_m: R,
    pub pressure_factor: R,
}

impl<R: Real> AltitudeTerms<R> {
    #[inline(always)]
    pub fn new(geometric_m: R) -> Self {
        let geopotential_m = geopotential_from_geometric_m(geometric_m);
        AltitudeTerms { geopotential_m, pressure_factor: pressure_factor(geopotential_m) }
    }
}

impl AltitudeTerms<F64s> {
    /// The terms of lane `lane`.
    #[inline(always)]
    pub fn lane(&self, lane: usize) -> AltitudeTerms {
        AltitudeTerms { geopotential_m: self.geopotential_m.lane(lane), pressure_factor: self.pressure_factor.lane(lane) }
    }

    /// The terms of [`LANES`] altitudes, lane by lane bit-identical to [`AltitudeTerms::new`].
    #[inline(always)]
    pub fn for_lanes(geometric_m: &[f64; LANES]) -> [AltitudeTerms; LANES] {
        let terms = AltitudeTerms::new(F64s(*geometric_m));
        std::array::from_fn(|lane| terms.lane(lane))
    }
}

/// P1 derived from eq 1.14a at 11 km: P0 (T1/T0)^5.2559 = 22 632.0401 Pa.
pub fn derived_tropopause_pressure_pa() -> f64 {
    P0_PA * crate::maths::pow(T1_K / T0_K, TROPO_EXPONENT)
}

/// Eqs 1.10–1.17 at a geopotential altitude. The caller guarantees 0 ≤ H ≤ 20 km; outside,
/// the formulas are evaluated as they stand (the engine flags validity separately).
#[inline(always)]
pub fn atmosphere_at_geopotential<R: Real>(geopotential_m: R, tropopause: TropopausePressure) -> Atmosphere<R> {
    atmosphere_with_factor(geopotential_m, tropopause, pressure_factor(geopotential_m))
}

/// [`atmosphere_at_geopotential`] with eq 1.14's factor already evaluated.
#[inline(always)]
pub fn atmosphere_with_factor<R: Real>(geopotential_m: R, tropopause: TropopausePressure, pressure_factor: R) -> Atmosphere<R> {
    let temperature_k = temperature_k(geopotential_m);
    let pressure_pa = pressure_from_factor_pa(geopotential_m, tropopause, pressure_factor);
    let density_kgpm3 = pressure_pa / (temperature_k * R_AIR);
    let theta_rel = relative_temperature(temperature_k);
    let delta_rel = relative_pressure(pressure_pa);
    Atmosphere {
        geopotential_altitude_m: geopotential_m,
        temperature_k,
        pressure_pa,
        density_kgpm3,
        speed_of_sound_mps: speed_of_sound_mps(temperature_k),
        delta_rel,
        theta_rel,
        sigma_rel: relative_density(density_kgpm3),
    }
}

/// Eq 1.15: speed of sound a = √(γ R T), m/s.
#[inline(always)]
pub fn speed_of_sound_mps<R: Real>(temperature_k: R) -> R {
    (temperature_k * (GAMMA_AIR * R_AIR)).sqrt()
}

/// Eq 1.16: θ = T/T0 (a multiply by 1/T0).
#[inline(always)]
pub fn relative_temperature<R: Real>(temperature_k: R) -> R {
    temperature_k * INVERSE_T0
}

/// Eq 1.16: δ = P/P0 (a multiply by 1/P0).
#[inline(always)]
pub fn relative_pressure<R: Real>(pressure_pa: R) -> R {
    pressure_pa * INVERSE_P0
}

/// Eq 1.17: σ = ρ/ρ0, equal to δ/θ with ρ0 = P0/(R T0); a multiply, not a divide.
#[inline(always)]
pub fn relative_density<R: Real>(density_kgpm3: R) -> R {
    density_kgpm3 * INVERSE_RHO0
}

/// The Flight Environment block: geometric altitude h (the state) → atmosphere and g.
/// SPEC_NOTES §4 step 1.
#[inline(always)]
pub fn evaluate<R: Real>(geometric_m: R, options: &EnvironmentOptions) -> EnvironmentOutputs<R> {
    evaluate_with(geometric_m, &AltitudeTerms::new(geometric_m), options)
}

/// [`evaluate`] with the altitude's terms already computed.
#[inline(always)]
pub fn evaluate_with<R: Real>(geometric_m: R, terms: &AltitudeTerms<R>, options: &EnvironmentOptions) -> EnvironmentOutputs<R> {
    EnvironmentOutputs {
        atmosphere: atmosphere_with_factor(terms.geopotential_m, options.tropopause_pressure, terms.pressure_factor),
        gravity_mps2: gravity_mps2(geometric_m, options.gravity),
    }
}

/// Eq 1.15: Mach number M_N = V/a.
#[inline(always)]
pub fn mach_number<R: Real>(true_airspeed_mps: R, speed_of_sound_mps: R) -> R {
    true_airspeed_mps / speed_of_sound_mps
}
