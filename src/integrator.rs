//! Fixed-step integrators over the model derivative ẋ = f(x, u), u held over the step.
//!
//! Every stage calls the same [`FlightModel::derivative`], so the blocks run in the same
//! order at every stage (SPEC_NOTES §4).

use crate::model::{Controls, FlightModel, State};

/// Which explicit integrator advances the state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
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
pub fn step_with(method: Integrator, x: &State, dt: f64, mut rate: impl FnMut(&State) -> State) -> State {
    match method {
        Integrator::Euler => x.add_scaled(&rate(x), dt),
        Integrator::Rk2 => {
            let k1 = rate(x);
            let k2 = rate(&x.add_scaled(&k1, dt));
            x.add_scaled(&k1, 0.5 * dt).add_scaled(&k2, 0.5 * dt)
        }
        Integrator::Rk4 => {
            let k1 = rate(x);
            let k2 = rate(&x.add_scaled(&k1, 0.5 * dt));
            let k3 = rate(&x.add_scaled(&k2, 0.5 * dt));
            let k4 = rate(&x.add_scaled(&k3, dt));
            let (x0, a, b, c, d) = (x.to_array(), k1.to_array(), k2.to_array(), k3.to_array(), k4.to_array());
            State::from_array(std::array::from_fn(|i| x0[i] + dt / 6.0 * (a[i] + 2.0 * (b[i] + c[i]) + d[i])))
        }
    }
}
