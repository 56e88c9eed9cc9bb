//! Downwash at the tail (eqs 1.50–1.53).

/// Eq 1.52: aspect-ratio factor K_A = 1/A_W − 1/(1 + A_W^1.7).
#[inline]
pub fn aspect_ratio_factor(wing_aspect_ratio: f64) -> f64 {
    1.0 / wing_aspect_ratio - 1.0 / (1.0 + crate::maths::pow(wing_aspect_ratio, 1.7))
}

/// Eq 1.52: tail-position factor K_T = (1 − |h/b|) / (2 l/b)^(1/3), with l the wing-to-tail
/// quarter-chord distance, h the tail height above the wing chord plane, b the wing span.
#[inline]
pub fn tail_position_factor(tail_length_m: f64, tail_height_m: f64, wing_span_m: f64) -> f64 {
    (1.0 - (tail_height_m / wing_span_m).abs()) / crate::maths::cbrt(2.0 * tail_length_m / wing_span_m)
}

/// Eq 1.52, DATCOM downwash gradient ε_α = 4.44 (K_A K_T)^1.19 (unswept, untapered).
#[inline]
pub fn downwash_gradient(aspect_ratio_factor: f64, tail_position_factor: f64) -> f64 {
    4.44 * crate::maths::pow(aspect_ratio_factor * tail_position_factor, 1.19)
}
