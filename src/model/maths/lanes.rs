//! The seam's functions over [`LANES`] independent arguments at once, for the fleet kernel.
//!
//! Each lane runs exactly the scalar function's operations, written as a loop over a
//! fixed-size array without branches, so that the compiler turns it into vector
//! instructions when the caller is compiled for a wider instruction set (see
//! [`InstructionSet`]). IEEE addition, multiplication and division round the same in a
//! vector lane as in a scalar register, so every lane is bit-identical to the scalar
//! function whatever the instruction set: lanes outside a function's fast range (rare:
//! NaN, huge angles, extreme exponents) are redone by the scalar function.

use super::exp_log::{exp_in_range, exp_outside_range, ln_normal, ln_outside_range, EXP_MAX, EXP_MIN};
use super::trig::{sin_cos_outside_range, sin_cos_reduced, REDUCTION_LIMIT};

/// Arguments per batch: two AVX-512 registers of f64 (four AVX2, eight SSE2 registers).
///
/// Chosen by measurement (README, "Throughput"), interleaved runs of `skyfleet bench`:
/// against 8 lanes, 16 gave 1.15x on one thread and 1.07x on two with AVX-512 (probably
/// because two independent operations per value hide the latency of the divisions and
/// roots), the same with AVX2, 0.86x on the SSE2 baseline (too few registers), 1.10x on
/// the piloted climb fleet. Results never depend on it: every lane has the scalar path's
/// bits.
pub const LANES: usize = 16;

/// (sin x, cos x) of every lane; identical to [`super::sin_cos`] lane by lane (with the
/// `libm-maths` feature, both call the platform libm).
#[inline(always)]
pub fn sin_cos(x: &[f64; LANES]) -> ([f64; LANES], [f64; LANES]) {
    let (mut sin, mut cos) = ([0.0; LANES], [0.0; LANES]);
    if cfg!(feature = "libm-maths") {
        for lane in 0..LANES {
            (sin[lane], cos[lane]) = super::sin_cos(x[lane]);
        }
        return (sin, cos);
    }
    for lane in 0..LANES {
        (sin[lane], cos[lane]) = sin_cos_reduced(x[lane]);
    }
    if any_lane(x, |x| !(x.abs() < REDUCTION_LIMIT)) {
        for lane in 0..LANES {
            if !(x[lane].abs() < REDUCTION_LIMIT) {
                (sin[lane], cos[lane]) = sin_cos_outside_range(x[lane]);
            }
        }
    }
    (sin, cos)
}

/// eˣ of every lane; identical to [`super::exp`] lane by lane.
#[inline(always)]
pub fn exp(x: &[f64; LANES]) -> [f64; LANES] {
    if cfg!(feature = "libm-maths") {
        return x.map(super::exp);
    }
    lanewise(x, exp_in_range, |x| (x >= EXP_MIN) & (x <= EXP_MAX), exp_outside_range)
}

/// ln x of every lane; identical to [`super::ln`] lane by lane.
#[inline(always)]
pub fn ln(x: &[f64; LANES]) -> [f64; LANES] {
    if cfg!(feature = "libm-maths") {
        return x.map(super::ln);
    }
    lanewise(x, ln_normal, |x| (x >= f64::MIN_POSITIVE) & (x <= f64::MAX), ln_outside_range)
}

/// `fast` on every lane (the vectorised loop), then `fallback` on the lanes outside its range.
#[inline(always)]
fn lanewise(x: &[f64; LANES], fast: impl Fn(f64) -> f64, in_range: impl Fn(f64) -> bool, fallback: fn(f64) -> f64) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    for lane in 0..LANES {
        out[lane] = fast(x[lane]);
    }
    if any_lane(x, |x| !in_range(x)) {
        for lane in 0..LANES {
            if !in_range(x[lane]) {
                out[lane] = fallback(x[lane]);
            }
        }
    }
    out
}

/// True when `test` holds for any lane: one vector comparison and a mask test, so the
/// common case (every lane in range) costs no branch per lane.
#[inline(always)]
fn any_lane(x: &[f64; LANES], test: impl Fn(f64) -> bool) -> bool {
    x.iter().fold(false, |any, &x| any | test(x))
}

/// The instruction sets the fleet kernel is compiled for, one chosen per process at run
/// time ([`InstructionSet::detected`]). Only speed depends on the choice, never a result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum InstructionSet {
    /// The build's baseline (SSE2 on x86-64; whatever the target has elsewhere).
    Baseline,
    /// AVX2: four f64 lanes per register.
    Avx2,
    /// AVX-512F: eight f64 lanes per register.
    Avx512,
}

impl InstructionSet {
    /// The instruction set the fleet kernel runs on: the widest the CPU has (AVX-512, else
    /// AVX2, else the baseline). `SKYFLEET_SIMD=baseline|avx2|avx512` caps it (a set the CPU
    /// lacks falls back to the best available below it). With only the transcendental
    /// functions in lanes, AVX-512 had measured slower than AVX2 on the 2-core Xeon (Sapphire
    /// Rapids) this project benchmarks on (5.6 against 6.7 M aircraft-steps/s); with the
    /// whole derivative in lanes, a batch takes half as many registers and it measured
    /// faster (README, "Throughput"), so it is the default now.
    pub fn detected() -> Self {
        static DETECTED: std::sync::OnceLock<InstructionSet> = std::sync::OnceLock::new();
        *DETECTED.get_or_init(|| Self::chosen(std::env::var("SKYFLEET_SIMD").ok().as_deref()))
    }

    /// The set for a `SKYFLEET_SIMD` value on this CPU. A value [`Self::requested`] does not
    /// know counts as none (the widest set); the CLI and the Python module refuse it before
    /// this is called ([`Self::check_environment`]).
    pub fn chosen(request: Option<&str>) -> Self {
        let wanted = Self::requested(request).ok().flatten().unwrap_or(InstructionSet::Avx512);
        Self::ALL.into_iter().rev().find(|set| *set <= wanted && set.is_available()).unwrap_or(InstructionSet::Baseline)
    }

    /// The cap a `SKYFLEET_SIMD` value asks for: `None` for no value, an error naming the
    /// value and the allowed ones for any other than `baseline`, `avx2` or `avx512`.
    pub fn requested(request: Option<&str>) -> Result<Option<Self>, String> {
        match request {
            None => Ok(None),
            Some(name) => Self::ALL
                .into_iter()
                .find(|set| set.name() == name)
                .map(Some)
                .ok_or_else(|| format!("SKYFLEET_SIMD='{name}' is not an instruction set: use baseline, avx2 or avx512 (or leave it unset for the widest the CPU has)")),
        }
    }

    /// Refuses a `SKYFLEET_SIMD` in the environment that [`Self::requested`] does not know
    /// (or that is not UTF-8), so that a typo never flies the default set unnoticed. The
    /// CLI and the Python module call it before any work.
    pub fn check_environment() -> Result<(), String> {
        let value = std::env::var_os("SKYFLEET_SIMD");
        Self::requested(value.as_deref().map(|value| value.to_string_lossy()).as_deref()).map(drop)
    }

    /// Every set the kernel is compiled for, narrowest first.
    pub const ALL: [InstructionSet; 3] = [InstructionSet::Baseline, InstructionSet::Avx2, InstructionSet::Avx512];

    /// True when this CPU can run the set (detection is cached by the standard library).
    pub fn is_available(self) -> bool {
        match self {
            InstructionSet::Baseline => true,
            InstructionSet::Avx2 => Self::cpu_has_avx2(),
            InstructionSet::Avx512 => Self::cpu_has_avx512(),
        }
    }

    fn cpu_has_avx512() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512dq")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    fn cpu_has_avx2() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::arch::is_x86_feature_detected!("avx2")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    /// Lower-case name for reports (`baseline`, `avx2`, `avx512`).
    pub fn name(self) -> &'static str {
        match self {
            InstructionSet::Baseline => "baseline",
            InstructionSet::Avx2 => "avx2",
            InstructionSet::Avx512 => "avx512",
        }
    }
}

/// Work over lanes to compile for the instruction set chosen at run time: `run` is
/// always inlined into [`run_on`]'s copy for that set, so its lane loops vectorise there.
pub trait LaneKernel {
    type Output;
    fn run(self) -> Self::Output;
}

/// Runs `kernel` compiled for `set`, or for the baseline when the CPU lacks `set`.
#[inline]
pub fn run_on<K: LaneKernel>(set: InstructionSet, kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if set.is_available() {
        match set {
            // SAFETY: the CPU has the features (checked just above).
            InstructionSet::Avx512 => return unsafe { run_avx512(kernel) },
            InstructionSet::Avx2 => return unsafe { run_avx2(kernel) },
            InstructionSet::Baseline => {}
        }
    }
    let _ = set;
    kernel.run()
}

/// `kernel` compiled for AVX-512F (no FMA contraction: Rust never emits it unasked).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx2")]
fn run_avx512<K: LaneKernel>(kernel: K) -> K::Output {
    kernel.run()
}

/// `kernel` compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_avx2<K: LaneKernel>(kernel: K) -> K::Output {
    kernel.run()
}
