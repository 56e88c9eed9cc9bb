//! Student's t quantile for the mean intervals of studies under 1000 samples, with the same
//! bits on every machine.
//!
//! This is statrs' `StudentsT::inverse_cdf` (statrs 0.19.1, MIT licence): t from the
//! inverse regularised incomplete beta function (`src/function/beta.rs`: AS 64 for the
//! start, AS 109 with remarks R19 and R83 for the Newton–Raphson iteration), the
//! regularised incomplete beta as its continued fraction and ln Γ by Lanczos' approximation
//! (`src/function/gamma.rs`). Unchanged but for its logarithms, exponentials and powers,
//! which here are the maths seam's ([`crate::maths`]) instead of the platform libm's:
//! glibc runs other code for them on a CPU with FMA than on one without, other libms round
//! differently again, and `summary.json` must not depend on the machine
//! (tests/suite/platform_maths.rs).

use crate::maths::{exp, ln, pow};

/// t_u of Student's t with `freedom` > 0 degrees of freedom at u in [0, 1] (NaN otherwise).
pub fn students_t_quantile(freedom: f64, u: f64) -> f64 {
    if !(freedom > 0.0 && (0.0..=1.0).contains(&u)) {
        return f64::NAN;
    }
    let tail = if u >= 0.5 { 1.0 - u } else { u };
    let y = inverse_beta_regularized(0.5 * freedom, 0.5, 2.0 * tail);
    let t = (freedom * (1.0 - y) / y).sqrt();
    if u >= 0.5 { t } else { -t }
}

/// Lanczos' coefficients (Pugh 2004, p. 116), as statrs writes them.
const GAMMA_DK: [f64; 11] = [
    2.48574089138753565546e-5,
    1.05142378581721974210,
    -3.45687097222016235469,
    4.51227709466894823700,
    -2.98285225323576655721,
    1.05639711577126713077,
    -1.95428773191645869583e-1,
    1.70970543404441224307e-2,
    -5.71926117404305781283e-4,
    4.63399473359905636708e-6,
    -2.71994908488607703910e-9,
];
const GAMMA_R: f64 = 10.900511;
/// ln(2 √(e/π)).
const LN_2_SQRT_E_OVER_PI: f64 = 0.6207822376352452223455184457816472122518527279025978;

/// ln Γ(x) for x ≥ 0.5 (the branch statrs takes there; the beta functions here never ask
/// for less: their parameters are ν/2 ≥ 0.5 and 1/2).
fn ln_gamma(x: f64) -> f64 {
    debug_assert!(x >= 0.5);
    let s = GAMMA_DK.iter().enumerate().skip(1).fold(GAMMA_DK[0], |s, (k, dk)| s + dk / (x + k as f64 - 1.0));
    ln(s) + LN_2_SQRT_E_OVER_PI + (x - 0.5) * ln((x - 0.5 + GAMMA_R) / std::f64::consts::E)
}

fn ln_beta(a: f64, b: f64) -> f64 {
    ln_gamma(a) + ln_gamma(b) - ln_gamma(a + b)
}

/// I_x(a, b), the regularised incomplete beta function, by its continued fraction (at most
/// 140 terms), for a, b > 0 and x in [0, 1].
fn beta_regularized(a: f64, b: f64, x: f64) -> f64 {
    // statrs: `x == 0 || ulps_eq!(x, 1, epsilon = 1e-15)`; below 1 the 5 ulp lie within 1e-15.
    let bt = if x == 0.0 || (x - 1.0).abs() <= 1e-15 {
        0.0
    } else {
        exp(ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * ln(x) + b * ln(1.0 - x))
    };
    let symmetric = x >= (a + 1.0) / (a + b + 2.0);
    let (a, b, x) = if symmetric { (b, a, 1.0 - x) } else { (a, b, x) };
    let eps = 0.00000000000000011102230246251565; // statrs' F64_PREC, 2⁻⁵³
    let fpmin = f64::MIN_POSITIVE / eps;
    let away_from_zero = |value: f64| if value.abs() < fpmin { fpmin } else { value };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / away_from_zero(1.0 - qab * x / qap);
    let mut h = d;
    let finish = |h: f64| if symmetric { 1.0 - bt * h / a } else { bt * h / a };
    for m in 1..141 {
        let m = f64::from(m);
        let m2 = m * 2.0;
        let even = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / away_from_zero(1.0 + even * d);
        c = away_from_zero(1.0 + even / c);
        h = h * d * c;
        let odd = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / away_from_zero(1.0 + odd * d);
        c = away_from_zero(1.0 + odd / c);
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() <= eps {
            return finish(h);
        }
    }
    finish(h)
}

/// x with I_x(a, b) = `target`, for a, b > 0 and `target` in [0, 1] (statrs' `inv_beta_reg`).
fn inverse_beta_regularized(mut a: f64, mut b: f64, mut target: f64) -> f64 {
    let ln_beta = ln_beta(a, b);
    // Remark AS R83: the smallest accuracy asked for, 10^SAE.
    const SAE: i32 = -30;
    const FPU: f64 = 1e-30;
    if target == 0.0 || target == 1.0 {
        return target;
    }
    let flip = 0.5 < target;
    if flip {
        (a, b, target) = (b, a, 1.0 - target);
    }
    // The start: Hastings' normal deviate, then Carter's approximation (AS R19, AS 109) for
    // a, b > 1, else AS 64's from Wilson and Hilferty's χ².
    let deviate = (-ln(target * target)).sqrt();
    let q = deviate - (2.30753 + 0.27061 * deviate) / (1.0 + (0.99229 + 0.04481 * deviate) * deviate);
    let mut p = if 1.0 < a && 1.0 < b {
        let r = (q * q - 3.0) / 6.0;
        let s = 1.0 / (2.0 * a - 1.0);
        let t = 1.0 / (2.0 * b - 1.0);
        let h = 2.0 / (s + t);
        let w = q * (h + r).sqrt() / h - (t - s) * (r + 5.0 / 6.0 - 2.0 / (3.0 * h));
        a / (a + b * exp(2.0 * w))
    } else {
        let t = 1.0 / (9.0 * b);
        let chi_square = 2.0 * b * pow(1.0 - t + q * t.sqrt(), 3.0);
        if chi_square <= 0.0 {
            1.0 - exp((ln((1.0 - target) * b) + ln_beta) / b)
        } else {
            let ratio = 2.0 * (2.0 * a + b - 1.0) / chi_square;
            if ratio <= 1.0 { exp((ln(target * a) + ln_beta) / a) } else { 1.0 - 2.0 / (ratio + 1.0) }
        }
    };
    p = p.clamp(0.0001, 0.9999);
    // Remark AS R83: the accuracy the iteration stops at.
    let e = (-5.0 / a / a - 1.0 / pow(target, 0.2) - 13.0) as i32;
    let accuracy = if e > SAE { f64::powi(10.0, e) } else { FPU };
    let (mut qprev, mut sq, mut prev) = (0.0, 1.0, 1.0);
    'outer: loop {
        // Newton–Raphson on I_p(a, b) − target (AS 109, remark R19).
        let mut q = beta_regularized(a, b, p);
        q = (q - target) * exp(ln_beta + (1.0 - a) * ln(p) + (1.0 - b) * ln(1.0 - p));
        if q * qprev <= 0.0 {
            prev = if sq > FPU { sq } else { FPU };
        }
        let mut g = 1.0;
        let next = loop {
            let next = loop {
                let adjustment = g * q;
                sq = adjustment * adjustment;
                if sq < prev {
                    let next = p - adjustment;
                    if (0.0..=1.0).contains(&next) {
                        break next;
                    }
                }
                g /= 3.0;
            };
            if prev <= accuracy || q * q <= accuracy {
                p = next;
                break 'outer;
            }
            if next != 0.0 && next != 1.0 {
                break next;
            }
            g /= 3.0;
        };
        if next == p {
            break;
        }
        p = next;
        qprev = q;
    }
    if flip { 1.0 - p } else { p }
}

#[cfg(test)]
mod tests {
    use super::*;
    use statrs::distribution::{ContinuousCDF, StudentsT};

    /// The port is statrs' function but for the rounding of its logarithms, exponentials
    /// and powers: over 1 to 999 degrees of freedom at the confidences a study asks for,
    /// most values have statrs' bits. Where a last bit of a logarithm differs, the Newton
    /// iteration stops elsewhere inside statrs' own accuracy (AS R83: about 1e-12 here).
    #[test]
    fn the_quantile_is_statrs_but_for_the_rounding_of_its_libm() {
        let (mut same, mut total, mut worst_relative) = (0, 0, 0.0f64);
        for freedom in 1..1000 {
            for u in [0.5, 0.75, 0.8, 0.9, 0.95, 0.975, 0.99, 0.995, 0.999, 0.05, 0.025, 0.005] {
                let statrs = StudentsT::new(0.0, 1.0, f64::from(freedom)).unwrap().inverse_cdf(u);
                let ours = students_t_quantile(f64::from(freedom), u);
                total += 1;
                same += usize::from(ours.to_bits() == statrs.to_bits());
                worst_relative = worst_relative.max((ours - statrs).abs() / statrs.abs().max(f64::MIN_POSITIVE));
            }
        }
        // Measured: 11432 of 11988 with statrs' bits, the others within 1.3e-12.
        assert!(worst_relative <= 1e-11, "{worst_relative:e}");
        assert!(same * 10 >= total * 9, "{same} of {total} with statrs' bits");
    }

    /// Table values (two-sided 95 %: t_0.975; 99 %: t_0.995) to the table's 3 decimals.
    #[test]
    fn the_quantile_matches_the_tables() {
        for (freedom, u, table) in [(1.0, 0.975, 12.706), (2.0, 0.975, 4.303), (5.0, 0.975, 2.571), (10.0, 0.975, 2.228), (30.0, 0.975, 2.042), (120.0, 0.975, 1.980), (10.0, 0.995, 3.169), (1.0, 0.995, 63.657)] {
            let t = students_t_quantile(freedom, u);
            assert!((t - table).abs() < 5e-4, "t({u}, {freedom}) = {t} against {table}");
            assert_eq!(students_t_quantile(freedom, 1.0 - u).to_bits(), (-t).to_bits(), "symmetric");
        }
        assert_eq!(students_t_quantile(7.0, 0.5), 0.0);
        assert!(students_t_quantile(0.0, 0.975).is_nan() && students_t_quantile(3.0, 1.5).is_nan());
    }
}
