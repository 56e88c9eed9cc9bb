//! The number type the blocks are written over: [`f64`] for one aircraft, [`F64s`] for a
//! batch of [`LANES`] aircraft in vector lanes. One source, two widths.
//!
//! Every operation of [`Real`] is, lane by lane, the scalar `f64` operation (IEEE +, −, ×,
//! ÷, √ and the seam's sin, cos, exp, ln, which are built from those only), so a block
//! evaluated over [`F64s`] gives in each lane exactly the bits it gives over `f64`, on every
//! instruction set. Branches on the state become [`Real::select`] on a mask; branches on an
//! aircraft's options stay branches, since a batch shares its options (see
//! `crate::step`).

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

use super::lanes::{self, LANES};

/// A comparison's result: `bool` for one aircraft, one flag per lane for a batch.
pub trait Mask: Copy + std::ops::BitAnd<Output = Self> {
    /// True when any lane is set (a batch-level test, never a per-lane branch).
    fn any(self) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
}

/// The arithmetic a block may use on a state-dependent quantity.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + std::fmt::Debug
    + PartialEq
    + Default
{
    type Mask: Mask;
    /// Every lane `value`.
    fn splat(value: f64) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// `f64::max` lane by lane (a NaN argument yields the other).
    fn max(self, other: Self) -> Self;
    /// `f64::min` lane by lane.
    fn min(self, other: Self) -> Self;
    /// `f64::clamp` lane by lane for `low ≤ high` (never panics).
    #[inline(always)]
    fn clamp(self, low: Self, high: Self) -> Self {
        let above_low = Self::select(self.lt(low), low, self);
        Self::select(above_low.gt(high), high, above_low)
    }
    fn lt(self, other: Self) -> Self::Mask;
    fn le(self, other: Self) -> Self::Mask;
    fn gt(self, other: Self) -> Self::Mask;
    /// `when_true` where `mask` is set, else `when_false`.
    fn select(mask: Self::Mask, when_true: Self, when_false: Self) -> Self;
    /// The seam's (sin, cos) ([`super::sin_cos`]).
    fn sin_cos(self) -> (Self, Self);
    /// The seam's eˣ ([`super::exp`]).
    fn exp(self) -> Self;
    /// The seam's ln x ([`super::ln`]).
    fn ln(self) -> Self;
    /// xʸ for x > 0 as exp(y ln x) ([`super::pow_positive`]).
    #[inline(always)]
    fn pow_positive(self, exponent: f64) -> Self {
        (self.ln() * exponent).exp()
    }
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(value: f64) -> Self {
        value
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn select(mask: bool, when_true: Self, when_false: Self) -> Self {
        if mask { when_true } else { when_false }
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        super::sin_cos(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        super::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        super::ln(self)
    }
}

/// [`LANES`] independent `f64`, one per aircraft of a batch. Plain arrays whose loops LLVM
/// turns into vector instructions of the instruction set the kernel is compiled for
/// ([`super::lanes::run_on`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(transparent)]
pub struct F64s(pub [f64; LANES]);

/// One flag per lane of an [`F64s`] comparison.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(transparent)]
pub struct Flags(pub [bool; LANES]);

impl std::ops::BitAnd for Flags {
    type Output = Flags;
    #[inline(always)]
    fn bitand(self, other: Flags) -> Flags {
        let mut both = self;
        for (flag, other) in both.0.iter_mut().zip(other.0) {
            *flag &= other;
        }
        both
    }
}

impl Mask for Flags {
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().fold(false, |any, &flag| any | flag)
    }
}

impl F64s {
    /// Lane `lane`.
    #[inline(always)]
    pub fn lane(self, lane: usize) -> f64 {
        self.0[lane]
    }

    /// `value(lane)` in each lane.
    #[inline(always)]
    pub fn from_fn(mut value: impl FnMut(usize) -> f64) -> Self {
        let mut lanes = [0.0; LANES];
        for (lane, slot) in lanes.iter_mut().enumerate() {
            *slot = value(lane);
        }
        F64s(lanes)
    }

    // The lane loops below are plain `for` loops over arrays, not `array::map` or
    // `array::from_fn`: those ran out of line in the kernel, compiled for the baseline
    // instead of the kernel's instruction set, with every value copied through memory.

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut out = self;
        for value in &mut out.0 {
            *value = f(*value);
        }
        out
    }

    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = self;
        for (value, other) in out.0.iter_mut().zip(other.0) {
            *value = f(*value, other);
        }
        out
    }

    #[inline(always)]
    fn compare(self, other: Self, f: impl Fn(f64, f64) -> bool) -> Flags {
        let mut flags = Flags::default();
        for lane in 0..LANES {
            flags.0[lane] = f(self.0[lane], other.0[lane]);
        }
        flags
    }
}

macro_rules! lane_operator {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for F64s {
            type Output = F64s;
            #[inline(always)]
            fn $method(self, other: F64s) -> F64s {
                self.zip(other, |a, b| a $op b)
            }
        }
        impl $trait<f64> for F64s {
            type Output = F64s;
            #[inline(always)]
            fn $method(self, other: f64) -> F64s {
                self.map(|a| a $op other)
            }
        }
        impl $trait<F64s> for f64 {
            type Output = F64s;
            #[inline(always)]
            fn $method(self, other: F64s) -> F64s {
                other.map(|b| self $op b)
            }
        }
    };
}

lane_operator!(Add, add, +);
lane_operator!(Sub, sub, -);
lane_operator!(Mul, mul, *);
lane_operator!(Div, div, /);

impl Neg for F64s {
    type Output = F64s;
    #[inline(always)]
    fn neg(self) -> F64s {
        self.map(|a| -a)
    }
}

impl AddAssign for F64s {
    #[inline(always)]
    fn add_assign(&mut self, other: F64s) {
        *self = *self + other;
    }
}

impl Real for F64s {
    type Mask = Flags;
    #[inline(always)]
    fn splat(value: f64) -> Self {
        F64s([value; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        self.zip(other, f64::max)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        self.zip(other, f64::min)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> Flags {
        self.compare(other, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, other: Self) -> Flags {
        self.compare(other, |a, b| a <= b)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> Flags {
        self.compare(other, |a, b| a > b)
    }
    #[inline(always)]
    fn select(mask: Flags, when_true: Self, when_false: Self) -> Self {
        let mut out = when_false;
        for lane in 0..LANES {
            if mask.0[lane] {
                out.0[lane] = when_true.0[lane];
            }
        }
        out
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (sin, cos) = lanes::sin_cos(&self.0);
        (F64s(sin), F64s(cos))
    }
    #[inline(always)]
    fn exp(self) -> Self {
        F64s(lanes::exp(&self.0))
    }
    #[inline(always)]
    fn ln(self) -> Self {
        F64s(lanes::ln(&self.0))
    }
}

/// `impl Name<F64s> { fn lane(&self, lane) -> Name }` for a struct whose listed fields are
/// all [`F64s`] or structs with such a `lane` accessor: one aircraft's values out of a batch.
#[macro_export]
macro_rules! lane_accessor {
    ($name:ident { $($field:ident),* $(,)? }) => {
        impl $name<$crate::maths::F64s> {
            /// The values of lane `lane`.
            #[inline(always)]
            pub fn lane(&self, lane: usize) -> $name {
                $name { $($field: self.$field.lane(lane)),* }
            }
        }
    };
}

/// [`lane_accessor!`] and [`lane_gather!`] of the same fields: a struct that goes into lanes
/// and comes back out of them.
#[macro_export]
macro_rules! lane_struct {
    ($name:ident { $($field:ident),* $(,)? }) => {
        $crate::lane_accessor!($name { $($field),* });
        $crate::lane_gather!($name { $($field),* });
    };
}

/// A batch's values gathered from one value per aircraft: [`F64s`] from `f64`, and each
/// struct of constants over [`F64s`] from the same struct over `f64` ([`lane_gather!`]).
pub trait Gather: Sized {
    /// One aircraft's value.
    type One;
    /// The batch of `items`, aircraft `lane` in lane `lane`.
    fn gather(items: [&Self::One; LANES]) -> Self;
}

impl Gather for F64s {
    type One = f64;
    #[inline(always)]
    fn gather(items: [&f64; LANES]) -> Self {
        F64s::from_fn(|lane| *items[lane])
    }
}

/// `impl Gather for Name<F64s>`: each listed field gathered lane by lane (an `f64`, or a
/// struct that is itself [`Gather`]), and each `shared` field (an option a batch shares, see
/// `FlightModel::batch_key`) taken from the first aircraft.
#[macro_export]
macro_rules! lane_gather {
    ($name:ident { $($field:ident),* $(,)? } $(shared { $($shared:ident),* $(,)? })?) => {
        impl $crate::maths::Gather for $name<$crate::maths::F64s> {
            type One = $name;
            #[inline(always)]
            fn gather(items: [&$name; $crate::maths::lanes::LANES]) -> Self {
                $name {
                    $($field: $crate::maths::Gather::gather(items.map(|item| &item.$field)),)*
                    $($($shared: items[0].$shared,)*)?
                }
            }
        }
    };
}
