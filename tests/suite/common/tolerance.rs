//! Tolerances of the SPEC_NOTES tables.

/// |actual − expected| ≤ half a unit in the `digits`-th significant digit of `expected`.
#[track_caller]
pub fn sig(actual: f64, expected: f64, digits: i32, what: &str) {
    let half_unit = if expected == 0.0 {
        0.0
    } else {
        0.5 * 10f64.powi(expected.abs().log10().floor() as i32 - digits + 1)
    };
    let tol = half_unit * (1.0 + 1e-9) + 1e-13 * expected.abs() + 1e-300;
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: got {actual:.15e}, SPEC {expected:.12e}, |diff| {:.3e} > tol {tol:.3e}",
        (actual - expected).abs()
    );
}

/// Nine significant figures, the precision of the §5 tables.
#[track_caller]
pub fn sig9(actual: f64, expected: f64, what: &str) {
    sig(actual, expected, 9, what);
}
