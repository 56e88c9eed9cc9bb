//! The seam for the transcendental functions where the step's time goes: per derivative
//! evaluation three sin/cos pairs (flight-path angles), one exp and one ln (the tropospheric
//! power law), and the square roots of the lift slopes and the speed of sound.
//!
//! The model calls only these. Today they forward to the platform libm, which measured
//! fastest on the 2-core machine (glibc's FMA-dispatched `sincos`, `exp`, `log`). The module
//! also holds [`portable_sin_cos`], a pure-Rust implementation (fdlibm's kernels with a
//! Cody–Waite reduction: branch-light, one reduction for both values, bit-identical on every
//! CPU), the starting point for a vectorised version selected by runtime CPU-feature
//! detection. Results are identical on every thread either way (no thread-dependent path).

/// (sin x, cos x).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    x.sin_cos()
}

/// eˣ.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    x.exp()
}

/// ln x.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    x.ln()
}

/// xʸ for x > 0, as exp(y ln x): within a few ulp of `powf` for the model's arguments
/// (bases near 1, small exponents) at about half its cost.
#[inline(always)]
pub fn pow_positive(x: f64, y: f64) -> f64 {
    exp(y * ln(x))
}

/// Largest |x| reduced here; beyond, the two-constant reduction loses accuracy.
const REDUCTION_LIMIT: f64 = 823_549.6;
/// 2/π.
const TWO_OVER_PI: f64 = 6.366_197_723_675_813_824_33e-1;
/// First 33 bits of π/2 (fdlibm pio2_1): n·PIO2_HI is exact for |n| < 2^20.
const PIO2_HI: f64 = 1.570_796_326_734_125_614_17;
/// π/2 − PIO2_HI (fdlibm pio2_1t).
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;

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

/// (sin x, cos x) from one range reduction, within 1 ulp of the correctly rounded values
/// for |x| < 2^19·π/2 (larger arguments fall back to the standard library).
#[inline(always)]
pub fn portable_sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() < REDUCTION_LIMIT) {
        return x.sin_cos();
    }
    let quadrant = (x * TWO_OVER_PI).round();
    let r = (x - quadrant * PIO2_HI) - quadrant * PIO2_LO;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    match (quadrant as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::portable_sin_cos as sin_cos;

    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        let spacing = f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        ((a - b).abs() / spacing).ceil() as u64
    }

    #[test]
    fn sin_cos_within_one_ulp_of_std_over_flight_angles() {
        let mut worst = 0;
        for i in -200_000..=200_000 {
            let x = f64::from(i) * 1.0e-4 * std::f64::consts::PI;
            let (s, c) = sin_cos(x);
            // Near zeros the relative measure is meaningless; compare absolutely there.
            let s_err = if x.sin().abs() > 1e-3 { ulps(s, x.sin()) } else { ((s - x.sin()).abs() / f64::EPSILON) as u64 };
            let c_err = if x.cos().abs() > 1e-3 { ulps(c, x.cos()) } else { ((c - x.cos()).abs() / f64::EPSILON) as u64 };
            worst = worst.max(s_err).max(c_err);
        }
        assert!(worst <= 1, "worst error {worst} ulp");
    }

    #[test]
    fn sin_cos_exact_at_zero_and_falls_back_for_huge_arguments() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(1e9), 1e9f64.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan());
    }
}
