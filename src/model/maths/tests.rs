//! The pure-Rust functions against the platform libm (glibc, itself within 1 ulp): at most
//! 1 ulp apart over the model's ranges, and the same special values.

use super::exp_log::{exp, ln};
use super::trig::sin_cos;

/// Distance in units of the last place of the larger magnitude.
fn ulps(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let spacing = f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
    (a - b).abs() / spacing
}

/// Near a zero of sin or cos the relative measure is meaningless: compare absolutely there.
fn trig_error(ours: f64, reference: f64) -> f64 {
    if reference.abs() > 1e-3 { ulps(ours, reference) } else { (ours - reference).abs() / f64::EPSILON }
}

#[test]
fn sin_cos_within_one_ulp_of_libm_over_twenty_turns_each_way() {
    let mut worst: f64 = 0.0;
    for i in -400_000..=400_000 {
        let x = f64::from(i) * 1.0e-4 * std::f64::consts::PI + 1.0e-7;
        let (s, c) = sin_cos(x);
        worst = worst.max(trig_error(s, x.sin())).max(trig_error(c, x.cos()));
    }
    assert!(worst <= 1.0, "worst error {worst} ulp");
}

#[test]
fn sin_cos_quadrant_signs_at_the_axes_and_far_out() {
    use std::f64::consts::FRAC_PI_2;
    for n in -9..=9 {
        let x = f64::from(n) * FRAC_PI_2;
        let (s, c) = sin_cos(x);
        assert!((s - x.sin()).abs() < 1e-15 && (c - x.cos()).abs() < 1e-15, "n = {n}: ({s}, {c})");
    }
    for x in [1.0e3, -2.5e4, 7.77e5, 8.2e5] {
        let (s, c) = sin_cos(x);
        assert!(trig_error(s, x.sin()) <= 1.0 && trig_error(c, x.cos()) <= 1.0, "x = {x}");
    }
}

#[test]
fn sin_cos_special_values() {
    assert_eq!(sin_cos(0.0), (0.0, 1.0));
    assert_eq!(sin_cos(1e9), 1e9f64.sin_cos(), "beyond the reduction limit: libm");
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
}

#[test]
fn exp_within_one_ulp_of_libm_from_minus_708_to_709() {
    let mut worst: f64 = 0.0;
    for i in -708_000..=709_000 {
        let x = f64::from(i) * 1.0e-3 + 3.3e-7;
        worst = worst.max(ulps(exp(x), x.exp()));
    }
    for i in -100_000..=100_000 {
        let x = f64::from(i) * 1.0e-5;
        worst = worst.max(ulps(exp(x), x.exp()));
    }
    assert!(worst <= 1.0, "worst error {worst} ulp");
}

#[test]
fn exp_special_values() {
    assert_eq!(exp(0.0), 1.0);
    assert!(ulps(exp(1.0), std::f64::consts::E) <= 1.0);
    assert_eq!(exp(710.0), f64::INFINITY);
    assert_eq!(exp(f64::INFINITY), f64::INFINITY);
    assert_eq!(exp(f64::NEG_INFINITY), 0.0);
    assert_eq!(exp(-740.0), (-740.0f64).exp(), "subnormal result: libm");
    assert!(exp(f64::NAN).is_nan());
}

#[test]
fn ln_within_one_ulp_of_libm_near_one_and_over_the_exponent_range() {
    let mut worst: f64 = 0.0;
    for i in 1..=400_000 {
        let x = 0.5 + f64::from(i) * 5.0e-6;
        worst = worst.max(ulps(ln(x), x.ln()));
    }
    for i in -3000..=3000 {
        let x = 10f64.powf(f64::from(i) * 0.1) * 1.234_567;
        worst = worst.max(ulps(ln(x), x.ln()));
    }
    assert!(worst <= 1.0, "worst error {worst} ulp");
}

#[test]
fn ln_special_values() {
    assert_eq!(ln(1.0), 0.0);
    assert_eq!(ln(0.0), f64::NEG_INFINITY);
    assert_eq!(ln(f64::INFINITY), f64::INFINITY);
    assert!(ln(-1.0).is_nan() && ln(f64::NAN).is_nan());
    let subnormal = f64::MIN_POSITIVE / 8.0;
    assert_eq!(ln(subnormal), subnormal.ln());
    assert!(ulps(ln(f64::MIN_POSITIVE), f64::MIN_POSITIVE.ln()) <= 1.0);
    assert!(ulps(ln(f64::MAX), f64::MAX.ln()) <= 1.0);
}
