//! The state vector x and input vector u of the Simple Flight Model (eqs 1.1–1.9, 1.36).
//!
//! x = [V, γ1, γ2, γ3, p, q, α, e, n, h, ω], u = [f, δ_T, δ_A, δ_F]. SI units, radians.
//!
//! Both are generic over the number type ([`Real`]): `State` is one aircraft's x,
//! `State<F64s>` the x of a batch of [`LANES`] aircraft, one per lane.

use crate::maths::lanes::LANES;
use crate::maths::{F64s, Real};

/// Number of states in x.
pub const STATE_COUNT: usize = 11;
/// Number of inputs in u.
pub const CONTROL_COUNT: usize = 4;

// The names of x's and u's fields in outputs and inputs: `crate::fields`.

/// The state x. The same layout holds the derivative ẋ (each field then per second).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct State<R = f64> {
    /// V: true airspeed, m/s.
    pub airspeed_mps: R,
    /// γ1: bank angle about the velocity vector, rad (> 0 right wing down).
    pub bank_rad: R,
    /// γ2: flight-path angle, rad (> 0 climbing).
    pub flight_path_rad: R,
    /// γ3: heading (track) angle from North towards East, rad.
    pub heading_rad: R,
    /// p: roll rate about the velocity vector, rad/s.
    pub roll_rate_radps: R,
    /// q: pitch rate, rad/s.
    pub pitch_rate_radps: R,
    /// α: angle of attack, rad.
    pub alpha_rad: R,
    /// e: East position in the local flat-Earth frame, m.
    pub east_m: R,
    /// n: North position, m.
    pub north_m: R,
    /// h: geometric altitude, up, m.
    pub altitude_m: R,
    /// ω: referred engine speed, nondimensional (Ω/(Ω_max √θ)).
    pub engine_speed: R,
}

impl<R: Real> State<R> {
    /// Set where every component is finite in every type it is recorded as (the fleet
    /// snapshot's float32 columns among them): within ±3.4·10³⁸, and so not NaN or infinite.
    #[inline(always)]
    pub fn recordable(&self) -> R::Mask {
        let float32_max = R::splat(f64::from(f32::MAX));
        let all = self.airspeed_mps.abs().le(float32_max);
        self.fold_components(all, |all, value| all & value.abs().le(float32_max))
    }

    /// self + scale · rate, componentwise (one integrator stage).
    #[inline(always)]
    pub fn add_scaled(&self, rate: &Self, scale: f64) -> Self {
        self.zip_with(rate, |value, rate| value + rate * scale)
    }
}

/// The componentwise operations, written out field by field from the one list of the
/// fields in the chapter's order. Over arrays of components
/// (`to_array`, `array::from_fn`, or a loop over the components) the batch kernel ran them
/// out of line outside its instruction set, or LLVM vectorised across the components with
/// gathers instead of across the lanes: both several times slower.
macro_rules! componentwise {
    ($($field:ident),* $(,)?) => {
        impl<R: Copy> State<R> {
            /// x as an array in the chapter's order.
            #[inline(always)]
            pub fn to_array(&self) -> [R; STATE_COUNT] {
                [$(self.$field),*]
            }

            /// x from an array in the chapter's order.
            #[inline(always)]
            pub fn from_array(x: [R; STATE_COUNT]) -> Self {
                let [$($field),*] = x;
                State { $($field),* }
            }

            /// `f` of each component of `self` and `other`.
            #[inline(always)]
            pub fn zip_with(&self, other: &Self, f: impl Fn(R, R) -> R) -> Self {
                State { $($field: f(self.$field, other.$field)),* }
            }

            /// `f` of each component of `self` and four more states (the RK4 combination).
            #[inline(always)]
            pub fn zip5_with(&self, [a, b, c, d]: [&Self; 4], f: impl Fn(R, R, R, R, R) -> R) -> Self {
                State { $($field: f(self.$field, a.$field, b.$field, c.$field, d.$field)),* }
            }

            /// `f` folded over the components in the chapter's order, starting from `init`.
            #[inline(always)]
            pub fn fold_components<T>(&self, init: T, f: impl Fn(T, R) -> T) -> T {
                let folded = init;
                $(let folded = f(folded, self.$field);)*
                folded
            }
        }

        impl State<F64s> {
            /// The states of a batch, one per lane.
            #[inline(always)]
            pub fn gather(states: [&State; LANES]) -> Self {
                State { $($field: F64s::from_fn(|lane| states[lane].$field)),* }
            }

            /// The state of lane `lane`.
            #[inline(always)]
            pub fn lane(&self, lane: usize) -> State {
                State { $($field: self.$field.0[lane]),* }
            }
        }
    };
}

componentwise!(
    airspeed_mps,
    bank_rad,
    flight_path_rad,
    heading_rad,
    roll_rate_radps,
    pitch_rate_radps,
    alpha_rad,
    east_m,
    north_m,
    altitude_m,
    engine_speed,
);

impl State {

    /// True when every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }

    /// True when every component is finite in every type it is recorded as: [`State::recordable`].
    #[inline]
    pub fn is_recordable(&self) -> bool {
        self.recordable()
    }
}

/// The control inputs u (external to the model).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Controls<R = f64> {
    /// f: referred nondimensional fuel-flow demand (eq 1.36), clamped to [0.135, 1] inside.
    pub fuel_demand: R,
    /// δ_T: all-moving tail rotation, rad (> 0 trailing edge down, nose-down moment).
    pub tail_rad: R,
    /// δ_A: aileron deflection, rad (> 0 starboard TE down, rolls left).
    pub aileron_rad: R,
    /// δ_F: flap deflection, rad (> 0 TE down).
    pub flap_rad: R,
}

// The controls of a batch, one per lane.
crate::lane_gather!(Controls { fuel_demand, tail_rad, aileron_rad, flap_rad });

impl Controls {
    /// u as an array in the chapter's order.
    pub fn to_array(&self) -> [f64; CONTROL_COUNT] {
        [self.fuel_demand, self.tail_rad, self.aileron_rad, self.flap_rad]
    }

    /// u from an array in the chapter's order.
    pub fn from_array(u: [f64; CONTROL_COUNT]) -> Self {
        let [fuel_demand, tail_rad, aileron_rad, flap_rad] = u;
        Self { fuel_demand, tail_rad, aileron_rad, flap_rad }
    }
}
