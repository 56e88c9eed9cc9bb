//! Fixed-step integrators over the model derivative ẋ = f(x, u), u held over the step.
//!
//! Every stage calls the same model evaluation ([`FlightModel::derivative`], or for a batch
//! of aircraft [`FlightModel::derivative_with_terms`] with the terms computed in lanes), so
//! the blocks run in the same order at every stage (SPEC_NOTES §4).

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
        step_with(self, state, dt_s, |x| model.derivative_prepared(x, &prepared))
    }
}

/// One step of `method` for any derivative function (also used on known solutions in tests).
#[inline]
pub fn step_with(method: Integrator, x: &State, dt: f64, rate: impl FnMut(&State) -> State) -> State {
    let [next] = step_lanes(method, &[*x], dt, &mut OneLane(rate));
    next
}

/// The derivatives of `N` independent states: one stage of [`step_lanes`]. A trait with an
/// always-inlined method rather than a closure, so that the stage's code is compiled into
/// the caller, with the caller's instruction set (the fleet kernel's vector lanes).
pub trait LaneRates<const N: usize> {
    fn rates(&mut self, x: &[State; N]) -> [State; N];
}

/// A scalar derivative function as a one-lane [`LaneRates`].
struct OneLane<F>(F);

impl<F: FnMut(&State) -> State> LaneRates<1> for OneLane<F> {
    #[inline(always)]
    fn rates(&mut self, x: &[State; 1]) -> [State; 1] {
        [(self.0)(&x[0])]
    }
}

/// One step of `method` for `N` independent states at once, each lane with exactly the
/// arithmetic of [`step_with`] (which is this with one lane): the fleet kernel evaluates
/// every stage for a batch, so the stage's transcendental functions run in vector lanes.
#[inline(always)]
pub fn step_lanes<const N: usize>(method: Integrator, x: &[State; N], dt: f64, rate: &mut impl LaneRates<N>) -> [State; N] {
    match method {
        Integrator::Euler => combine(x, &rate.rates(x), dt),
        Integrator::Rk2 => {
            let k1 = rate.rates(x);
            let k2 = rate.rates(&combine(x, &k1, dt));
            combine(&combine(x, &k1, 0.5 * dt), &k2, 0.5 * dt)
        }
        Integrator::Rk4 => {
            let k1 = rate.rates(x);
            let k2 = rate.rates(&combine(x, &k1, 0.5 * dt));
            let k3 = rate.rates(&combine(x, &k2, 0.5 * dt));
            let k4 = rate.rates(&combine(x, &k3, dt));
            let mut next = *x;
            for lane in 0..N {
                next[lane] = rk4_combination(&x[lane], &k1[lane], &k2[lane], &k3[lane], &k4[lane], dt);
            }
            next
        }
    }
}

/// x + h k, lane by lane.
#[inline(always)]
fn combine<const N: usize>(x: &[State; N], k: &[State; N], h: f64) -> [State; N] {
    let mut out = *x;
    for lane in 0..N {
        out[lane] = x[lane].add_scaled(&k[lane], h);
    }
    out
}

/// x + dt/6 (k1 + 2 (k2 + k3) + k4).
#[inline(always)]
fn rk4_combination(x: &State, k1: &State, k2: &State, k3: &State, k4: &State, dt: f64) -> State {
    let (x0, a, b, c, d) = (x.to_array(), k1.to_array(), k2.to_array(), k3.to_array(), k4.to_array());
    State::from_array(std::array::from_fn(|i| x0[i] + dt / 6.0 * (a[i] + 2.0 * (b[i] + c[i]) + d[i])))
}
