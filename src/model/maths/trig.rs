//! sin and cos together from one Cody–Waite reduction and fdlibm's kernels, without a
//! branch on the quadrant: the quadrant's swap and signs are applied with bit masks, so the
//! same operations run for every argument (the shape a vectorised version needs), and the
//! result is bit-identical on every CPU (no FMA, no libm).

// The constants are fdlibm's digits as published (more than f64 holds).
#![allow(clippy::excessive_precision)]

/// Largest |x| reduced here; beyond, the two-constant reduction loses accuracy and the
/// standard library takes over.
pub(super) const REDUCTION_LIMIT: f64 = 823_549.6;
/// 2/π.
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// First 33 bits of π/2 (fdlibm pio2_1): n·PIO2_HI is exact for |n| < 2^20.
const PIO2_HI: f64 = 1.570_796_326_734_125_614_17;
/// π/2 − PIO2_HI (fdlibm pio2_1t).
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;
/// 1.5·2^52: adding and subtracting it rounds to the nearest integer, and the low bits of
/// the sum hold that integer (two's complement), without a call to `round`.
pub(super) const ROUNDING_SHIFTER: f64 = 6_755_399_441_055_744.0;

const S1: f64 = -1.666_666_666_666_663_243_48e-01;
const S2: f64 = 8.333_333_333_322_489_461_24e-03;
const S3: f64 = -1.984_126_982_985_794_931_34e-04;
const S4: f64 = 2.755_731_370_707_006_767_89e-06;
const S5: f64 = -2.505_076_025_340_686_341_95e-08;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-02;
const C2: f64 = -1.388_888_888_887_410_957_49e-03;
const C3: f64 = 2.480_158_728_947_672_941_78e-05;
const C4: f64 = -2.755_731_435_139_066_330_35e-07;
const C5: f64 = 2.087_572_321_298_174_827_90e-09;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

const SIGN_BIT: u64 = 1 << 63;

/// fdlibm __kernel_sin on |r| ≤ π/4.
#[inline(always)]
fn kernel_sin(r: f64) -> f64 {
    let z = r * r;
    let v = z * r;
    let poly = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    r + v * (S1 + z * poly)
}

/// fdlibm __kernel_cos on |r| ≤ π/4.
#[inline(always)]
fn kernel_cos(r: f64) -> f64 {
    let z = r * r;
    let poly = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let half_z = 0.5 * z;
    let w = 1.0 - half_z;
    w + (((1.0 - w) - half_z) + z * poly)
}

/// `a` where `mask` is all ones, `b` where it is zero.
#[inline(always)]
fn select(mask: u64, a: f64, b: f64) -> f64 {
    f64::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask))
}

/// (sin x, cos x) for |x| < REDUCTION_LIMIT, branch-free. Quadrant n = round(2x/π),
/// r = x − nπ/2: n mod 4 = 0 → (s, c), 1 → (c, −s), 2 → (−s, −c), 3 → (−c, s).
#[inline(always)]
pub fn sin_cos_reduced(x: f64) -> (f64, f64) {
    let shifted = x * TWO_OVER_PI + ROUNDING_SHIFTER;
    let quadrant = shifted - ROUNDING_SHIFTER;
    let n = shifted.to_bits();
    let r = (x - quadrant * PIO2_HI) - quadrant * PIO2_LO;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    let swap = 0u64.wrapping_sub(n & 1);
    let sin_sign = (n & 2) << 62;
    let cos_sign = (n.wrapping_add(1) & 2) << 62;
    let sin = f64::from_bits(select(swap, c, s).to_bits() ^ (sin_sign & SIGN_BIT));
    let cos = f64::from_bits(select(swap, s, c).to_bits() ^ (cos_sign & SIGN_BIT));
    (sin, cos)
}

/// (sin x, cos x), within 1 ulp of the correctly rounded values; NaN for NaN and ±∞.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < REDUCTION_LIMIT { sin_cos_reduced(x) } else { sin_cos_outside_range(x) }
}

/// musl's sin and cos (the `libm` crate: Payne–Hanek reduction, the same bits on every
/// CPU, unlike the platform's), out of line, for the rare argument beyond the reduction.
#[cold]
#[inline(never)]
pub(super) fn sin_cos_outside_range(x: f64) -> (f64, f64) {
    libm::sincos(x)
}
