//! eˣ and ln x in pure Rust: fdlibm's exp and musl's log, with the reductions done by bit
//! manipulation and the rounding by the shifter trick, so that the only branch is the rare
//! fallback outside the normal range (musl's, through the `libm` crate). Bit-identical on
//! every CPU.

// The constants are fdlibm's and musl's digits as published (more than f64 holds).
#![allow(clippy::excessive_precision)]

use super::trig::ROUNDING_SHIFTER;

const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// ln 2 split so that k·LN2_HI is exact for |k| < 2^11 (fdlibm ln2HI / ln2LO).
const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-01;
const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;

const P1: f64 = 1.666_666_666_666_660_190_37e-01;
const P2: f64 = -2.777_777_777_701_559_338_42e-03;
const P3: f64 = 6.613_756_321_437_934_361_17e-05;
const P4: f64 = -1.653_390_220_546_525_153_90e-06;
const P5: f64 = 4.138_136_797_057_238_460_39e-08;

/// Arguments whose eˣ is a normal number with 2^k representable (k ∈ [−1021, 1023]).
pub(super) const EXP_MIN: f64 = -708.0;
pub(super) const EXP_MAX: f64 = 709.0;

/// eˣ for x in [EXP_MIN, EXP_MAX]: k = round(x/ln 2), r = x − k ln 2 and fdlibm's
/// rational approximation of eʳ on |r| ≤ ln2/2, scaled by 2^k through the exponent bits.
#[inline(always)]
pub fn exp_in_range(x: f64) -> f64 {
    let shifted = x * LOG2_E + ROUNDING_SHIFTER;
    let k = shifted - ROUNDING_SHIFTER;
    let k_bits = shifted.to_bits().wrapping_sub(ROUNDING_SHIFTER.to_bits());
    let hi = x - k * LN2_HI;
    let lo = k * LN2_LO;
    let r = hi - lo;
    let t = r * r;
    let c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
    let exp_r = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    let scale = f64::from_bits(k_bits.wrapping_add(1023) << 52);
    exp_r * scale
}

/// eˣ within 1 ulp; musl's `exp` outside [−708, 709] and for NaN.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    if x >= EXP_MIN && x <= EXP_MAX { exp_in_range(x) } else { exp_outside_range(x) }
}

/// musl's eˣ (the `libm` crate; the platform's rounds differently on other CPUs), out of
/// line, so that the range check stays the only branch of the fast path.
#[cold]
#[inline(never)]
pub(super) fn exp_outside_range(x: f64) -> f64 {
    libm::exp(x)
}

const LG1: f64 = 6.666_666_666_666_735_130e-01;
const LG2: f64 = 3.999_999_999_940_941_908e-01;
const LG3: f64 = 2.857_142_874_366_239_149e-01;
const LG4: f64 = 2.222_219_843_214_978_396e-01;
const LG5: f64 = 1.818_357_216_161_805_012e-01;
const LG6: f64 = 1.531_383_769_920_937_332e-01;
const LG7: f64 = 1.479_819_860_511_658_591e-01;

/// High word of 1.0 minus high word of √2/2: shifts the mantissa range to [√2/2, √2).
const HIGH_WORD_OFFSET: u64 = 0x3ff0_0000 - 0x3fe6_a09e;

/// ln x for positive normal finite x: x = 2^k·m with m ∈ [√2/2, √2), f = m − 1,
/// s = f/(2 + f) and musl's polynomial in s².
#[inline(always)]
pub fn ln_normal(x: f64) -> f64 {
    let bits = x.to_bits();
    let high = (bits >> 32) + HIGH_WORD_OFFSET;
    // k = exponent − 1023 as a float through the shifter (exact; no integer conversion,
    // which AVX2 lacks for 64-bit lanes).
    let k = f64::from_bits(ROUNDING_SHIFTER.to_bits().wrapping_add(high >> 20)) - (ROUNDING_SHIFTER + 1023.0);
    let high = (high & 0x000f_ffff) + 0x3fe6_a09e;
    let m = f64::from_bits((high << 32) | (bits & 0xffff_ffff));
    let f = m - 1.0;
    let half_f_squared = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    s * (half_f_squared + r) + k * LN2_LO - half_f_squared + f + k * LN2_HI
}

/// ln x within 1 ulp; musl's `log` for zero, negative, subnormal, ∞ and NaN.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    if x >= f64::MIN_POSITIVE && x <= f64::MAX { ln_normal(x) } else { ln_outside_range(x) }
}

/// musl's ln x, out of line (see [`exp_outside_range`]).
#[cold]
#[inline(never)]
pub(super) fn ln_outside_range(x: f64) -> f64 {
    libm::log(x)
}
