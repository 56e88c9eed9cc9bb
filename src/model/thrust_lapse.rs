//! The "better" engine of the chapter: Bartel–Young maximum-thrust lapse (eqs 1.32–1.34)
//! and Howe's TSFC (eq 1.35).

use crate::maths::{Real, pow_positive};

/// Which form of eq 1.33 to use (SPEC_NOTES §0 #7).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LapseVariant {
    /// G0 = 0.0606λ + 0.6337, k2 = 0.23 + 0.19√λ: the form of the public Bartel–Young
    /// implementations. Default.
    #[default]
    BartelYoung,
    /// Eq 1.33 as printed: G = 0.06√λ + 0.64, k2 = 0.19λ + 0.23 (thrust rises with Mach at
    /// high bypass; kept for comparison only).
    Printed,
}

/// Eq 1.33 coefficients of the lapse polynomial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LapseCoefficients {
    /// Gas-generator function G.
    pub gas_generator: f64,
    pub k1: f64,
    pub k2: f64,
}

/// Eq 1.33: G, k1 = 0.377(1+λ)/√((1+0.82λ)G), k2 for bypass ratio λ.
pub fn lapse_coefficients(bypass_ratio: f64, variant: LapseVariant) -> LapseCoefficients {
    let sqrt_bpr = bypass_ratio.sqrt();
    // SPEC_NOTES §0 #7: the printed G and k2 appear to have swapped the square root.
    let (gas_generator, k2) = match variant {
        LapseVariant::BartelYoung => (0.0606 * bypass_ratio + 0.6337, 0.23 + 0.19 * sqrt_bpr),
        LapseVariant::Printed => (0.06 * sqrt_bpr + 0.64, 0.19 * bypass_ratio + 0.23),
    };
    let k1 = 0.377 * (1.0 + bypass_ratio) / ((1.0 + 0.82 * bypass_ratio) * gas_generator).sqrt();
    LapseCoefficients { gas_generator, k1, k2 }
}

/// Eq 1.34 altitude polynomials (A0, A1, A2) in relative pressure δ.
#[inline(always)]
pub fn altitude_polynomials<R: Real>(delta_rel: R) -> [R; 3] {
    let d = delta_rel;
    [
        d * -0.4327 * d + d * 1.3855 + 0.0472,
        ((d * 0.9106 - 1.7736) * d + 1.8697) * d,
        ((d * 0.1377 - 0.4374) * d + 1.3003) * d,
    ]
}

/// Eq 1.32: sea-level thrust lapse N/N_TO = 1 − k1 M + k2 M².
pub fn sea_level_thrust_ratio(bypass_ratio: f64, mach: f64, variant: LapseVariant) -> f64 {
    let c = lapse_coefficients(bypass_ratio, variant);
    1.0 - c.k1 * mach + c.k2 * mach * mach
}

/// Eq 1.34: maximum nett thrust ratio N/N_TO = A0 − A1 k1 M + A2 k2 M² at relative pressure δ.
pub fn thrust_ratio(bypass_ratio: f64, mach: f64, delta_rel: f64, variant: LapseVariant) -> f64 {
    let c = lapse_coefficients(bypass_ratio, variant);
    thrust_ratio_with(c.k1, c.k2, mach, delta_rel)
}

/// Eq 1.34 with eq 1.33's k1 and k2 given.
#[inline(always)]
pub fn thrust_ratio_with<R: Real>(k1: R, k2: R, mach: R, delta_rel: R) -> R {
    let [a0, a1, a2] = altitude_polynomials(delta_rel);
    a0 - a1 * k1 * mach + a2 * k2 * mach * mach
}

/// Howe's base TSFC c2 in mg/(N·s): 24 for low bypass (λ < 4), 20 for high bypass
/// (SPEC_NOTES §2.4: threshold not stated in the chapter; public codes use λ < 4).
pub fn howe_base_tsfc_mg_per_ns(bypass_ratio: f64) -> f64 {
    if bypass_ratio < 4.0 { 24.0 } else { 20.0 }
}

/// Eq 1.35: c = c2 (1 − 0.15λ^0.65)(1 + 0.28(1 + 0.063λ²)M) σ^0.08, in mg/(N·s).
pub fn howe_tsfc_mg_per_ns(bypass_ratio: f64, mach: f64, sigma_rel: f64) -> f64 {
    HoweConstants::new(bypass_ratio).tsfc_mg_per_ns(mach, sigma_rel)
}

/// The parts of eq 1.35 that depend on the bypass ratio λ alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoweConstants<R = f64> {
    /// c2 (1 − 0.15λ^0.65), mg/(N·s).
    pub base_mg_per_ns: R,
    /// 0.28 (1 + 0.063λ²).
    pub mach_factor: R,
}

impl HoweConstants {
    pub fn new(bypass_ratio: f64) -> Self {
        let bpr = bypass_ratio;
        HoweConstants {
            base_mg_per_ns: howe_base_tsfc_mg_per_ns(bpr) * (1.0 - 0.15 * pow_positive(bpr, 0.65)),
            mach_factor: 0.28 * (1.0 + 0.063 * bpr * bpr),
        }
    }
}

impl<R: Real> HoweConstants<R> {
    /// Eq 1.35 at Mach M and relative density σ, mg/(N·s).
    #[inline(always)]
    pub fn tsfc_mg_per_ns(&self, mach: R, sigma_rel: R) -> R {
        self.base_mg_per_ns * (self.mach_factor * mach + 1.0) * sigma_rel.pow_positive(0.08)
    }
}

/// Eq 1.35 in SI: kg/(N·s).
pub fn howe_tsfc_kg_per_ns(bypass_ratio: f64, mach: f64, sigma_rel: f64) -> f64 {
    howe_tsfc_mg_per_ns(bypass_ratio, mach, sigma_rel) * 1e-6
}

/// mg/(N·s) → (kg/h)/kN: × 3.6 (SPEC_NOTES §2.4).
pub fn mg_per_ns_to_kg_per_h_per_kn(tsfc_mg_per_ns: f64) -> f64 {
    tsfc_mg_per_ns * 3.6
}
