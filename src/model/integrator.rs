//! Fixed-step integrators over the model derivative ẋ = f(x, u), u held over the step.
//!
//! Every stage calls the same model evaluation ([`FlightModel::derivative`], or for a batch
//! of aircraft [`FlightModel::derivative_with_terms`] with the terms computed in lanes), so
//! the blocks run in the same order at every stage (SPEC_NOTES §4).

use crate::maths::Real;
use crate::{Controls, FlightModel, State};

/// Which explicit integrator advances the state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Forward Euler, first order.
    Euler,
    /// Heun's method (explicit trapezoid), second order.
    Rk2,
    /// Classical Runge–Kutta, fourth order (default).
    #[default]
    Rk4,
}

impl Integrator {
    /// Number of derivative evaluations per step.
    pub fn stages(self) -> usize {
        match self {
            Integrator::Euler => 1,
            Integrator::Rk2 => 2,
            Integrator::Rk4 => 4,
        }
    }

    /// Advances `state` by `dt_s` with this method.
    #[inline]
    pub fn step(self, model: &FlightModel, state: &State, controls: &Controls, dt_s: f64) -> State {
        let prepared = model.prepare(controls);
        step_with(self, state, dt_s, |x: &State| model.derivative_prepared(x, &prepared))
    }
}

/// One step of `method` for any derivative function (also used on known solutions in tests).
#[inline]
pub fn step_with(method: Integrator, x: &State, dt: f64, rate: impl FnMut(&State) -> State) -> State {
    step_generic(method, x, dt, &mut Closure(rate))
}

/// The derivative of a state of any width: one stage of [`step_generic`]. A trait with an
/// always-inlined method rather than a closure, so that the stage's code is compiled into
/// the caller, with the caller's instruction set (the fleet kernel's vector lanes).
pub trait Rates<R: Real> {
    fn rates(&mut self, x: &State<R>) -> State<R>;
}

/// A derivative function as [`Rates`].
struct Closure<F>(F);

impl<R: Real, F: FnMut(&State<R>) -> State<R>> Rates<R> for Closure<F> {
    #[inline(always)]
    fn rates(&mut self, x: &State<R>) -> State<R> {
        (self.0)(x)
    }
}

/// One step of `method` over states of any width: one aircraft (`State`) or a batch in
/// vector lanes (`State<F64s>`), each lane with exactly the arithmetic of the one-aircraft
/// step.
#[inline(always)]
pub fn step_generic<R: Real>(method: Integrator, x: &State<R>, dt: f64, rate: &mut impl Rates<R>) -> State<R> {
    match method {
        Integrator::Euler => x.add_scaled(&rate.rates(x), dt),
        Integrator::Rk2 => {
            let k1 = rate.rates(x);
            let k2 = rate.rates(&x.add_scaled(&k1, dt));
            x.add_scaled(&k1, 0.5 * dt).add_scaled(&k2, 0.5 * dt)
        }
        Integrator::Rk4 => {
            let k1 = rate.rates(x);
            let k2 = rate.rates(&x.add_scaled(&k1, 0.5 * dt));
            let k3 = rate.rates(&x.add_scaled(&k2, 0.5 * dt));
            let k4 = rate.rates(&x.add_scaled(&k3, dt));
            rk4_combination(x, &k1, &k2, &k3, &k4, dt)
        }
    }
}

/// x + dt/6 (k1 + 2 (k2 + k3) + k4).
#[inline(always)]
fn rk4_combination<R: Real>(x: &State<R>, k1: &State<R>, k2: &State<R>, k3: &State<R>, k4: &State<R>, dt: f64) -> State<R> {
    x.zip5_with([k1, k2, k3, k4], |x, a, b, c, d| x + (a + (b + c) * 2.0 + d) * (dt / 6.0))
}
