//! The seam for the transcendental functions where the step's time goes: per derivative
//! evaluation three sin/cos pairs (flight-path angles), one exp and one ln (the tropospheric
//! power law), and the square roots of the lift slopes and the speed of sound (hardware).
//!
//! The model calls only these. They are pure Rust ([`trig`]: fdlibm's kernels behind a
//! branch-free Cody–Waite reduction; [`exp_log`]: fdlibm's exp and musl's log with bit
//! reductions), within 1 ulp, built from IEEE additions, multiplications and divisions only
//! (Rust never contracts them into FMA), so every CPU and every thread gets the same bits.
//! That is also what lets a vectorised version run the same operations lane-wise and give
//! the identical result. The functions no vector lane needs (asin, and the few that only
//! build constants and trims) come from the `libm` crate, musl's fdlibm ports in Rust,
//! under the same rule. Nothing that reaches a result calls the platform libm: glibc picks
//! its code by CPU (FMA code where the CPU has FMA) and that code gives other bits for about
//! one argument in a thousand (tests/suite/platform_maths.rs). With the `libm-maths`
//! feature the seam forwards to the platform libm instead (glibc here), for comparison.

pub mod exp_log;
pub mod lanes;
pub mod real;
pub mod trig;

pub use real::{F64s, Flags, Gather, Mask, Real};

/// (sin x, cos x).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if cfg!(feature = "libm-maths") { x.sin_cos() } else { trig::sin_cos(x) }
}

/// eˣ.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    if cfg!(feature = "libm-maths") { x.exp() } else { exp_log::exp(x) }
}

/// ln x.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    if cfg!(feature = "libm-maths") { x.ln() } else { exp_log::ln(x) }
}

/// arcsin x, rad, in [−π/2, π/2] (NaN outside [−1, 1]): fdlibm's `e_asin.c`.
#[inline]
pub fn asin(x: f64) -> f64 {
    if cfg!(feature = "libm-maths") { x.asin() } else { libm::asin(x) }
}

/// arccos x, rad, in [0, π] (NaN outside [−1, 1]): fdlibm's `e_acos.c`.
#[inline]
pub fn acos(x: f64) -> f64 {
    if cfg!(feature = "libm-maths") { x.acos() } else { libm::acos(x) }
}

/// arctan x, rad, in (−π/2, π/2): fdlibm's `s_atan.c`.
#[inline]
pub fn atan(x: f64) -> f64 {
    if cfg!(feature = "libm-maths") { x.atan() } else { libm::atan(x) }
}

/// ∛x: fdlibm's `s_cbrt.c`.
#[inline]
pub fn cbrt(x: f64) -> f64 {
    if cfg!(feature = "libm-maths") { x.cbrt() } else { libm::cbrt(x) }
}

/// xʸ, any real x and y (C99 `pow`): musl's `pow.c`. For the constants a model is built
/// with; the step's powers are [`pow_positive`].
#[inline]
pub fn pow(x: f64, y: f64) -> f64 {
    if cfg!(feature = "libm-maths") { x.powf(y) } else { libm::pow(x, y) }
}

/// xʸ for x > 0, as exp(y ln x): within a few ulp of `powf` for the model's arguments
/// (bases near 1, small exponents) at about half its cost.
#[inline(always)]
pub fn pow_positive(x: f64, y: f64) -> f64 {
    exp(y * ln(x))
}

#[cfg(test)]
mod tests;
