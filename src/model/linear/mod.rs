//! Linearisation about a trim (eqs 1.82–1.83, SPEC_NOTES §2.10, §7, §8-I16).
//!
//! Around an equilibrium (x*, u*, v*) with H(v*, x*) = 0 the chapter writes
//! Δẋ = A Δx + B Δv, Δy = C Δx + D Δu, Δv = E Δx + F Δu (eq 1.82), so that
//! ẋ = A′x + B′u with **A′ = A + B E** and **B′ = B F** (eq 1.83). Every block is a
//! central-difference Jacobian of the model's own G ([`FlightModel::physics`]) or H
//! ([`FlightModel::dynamics`]):
//!
//! | block | meaning | size |
//! |---|---|---|
//! | A | ∂H/∂x at fixed v | 11 × 11 |
//! | B | ∂H/∂v | 11 × 7 |
//! | C | ∂y/∂x | 14 × 11 |
//! | D | ∂y/∂u | 14 × 4 |
//! | E | ∂G_v/∂x | 7 × 11 |
//! | F | ∂G_v/∂u | 7 × 4 |
//!
//! v = [L, D, M, K, N, g, ω_demand] ([`INTERFACE_NAMES`]); the output vector y is
//! [`OUTPUT_NAMES`]: V, h, α, α̇, p, q, M_N, Q, L, D, M, K, N and the fuel flow.
//! The direct Jacobians ∂f/∂x and ∂f/∂u of [`FlightModel::derivative`] are kept alongside
//! as the check of I16 (A + BE and BF must equal them).

mod jacobian;
pub mod modes;

pub use jacobian::{RELATIVE_STEP, central_difference, difference_step};
pub use modes::{Mode, eigenvalues, modes};

use nalgebra::DMatrix;

pub use crate::motion::INTERFACE_NAMES;
use crate::motion::INTERFACE_COUNT;
use crate::fields::{CONTROL_FIELDS, STATE_FIELDS};
use crate::state::{CONTROL_COUNT, STATE_COUNT};
use crate::{Controls, FlightModel, Interface, Physics, State};
use crate::trim::TrimPoint;

/// Number of outputs in y.
pub const OUTPUT_COUNT: usize = 14;
/// Names of the outputs y, in the order of the rows of C and D.
pub const OUTPUT_NAMES: [&str; OUTPUT_COUNT] = [
    "airspeed_mps", "altitude_m", "alpha_rad", "alpha_dot_radps", "roll_rate_radps", "pitch_rate_radps", "mach",
    "qbar_pa", "L_n", "D_n", "M_nm", "K_nm", "N_n", "fuel_flow_kgps",
];

/// Indices of the longitudinal states x_lon = [V, γ2, q, α, h, ω] in x.
pub const LONGITUDINAL_STATES: [usize; 6] = [0, 2, 5, 6, 9, 10];
/// Indices of the longitudinal inputs [f, δ_T, δ_F] in u.
pub const LONGITUDINAL_INPUTS: [usize; 3] = [0, 1, 3];
/// Indices of the lateral states [p, γ1, γ3] in x.
pub const LATERAL_STATES: [usize; 3] = [4, 1, 3];
/// Index of the lateral input δ_A in u.
pub const LATERAL_INPUTS: [usize; 1] = [2];

/// Typical magnitudes for the difference steps of x (V m/s, angles rad, rates rad/s,
/// positions m, ω).
const STATE_TYPICAL: [f64; STATE_COUNT] = [100.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1000.0, 1000.0, 1000.0, 1.0];
/// Typical magnitudes of v (N, N, N·m, N·m, N, m/s², ω).
const INTERFACE_TYPICAL: [f64; INTERFACE_COUNT] = [1e4, 1e3, 1e4, 1e4, 1e3, 1.0, 1.0];
/// Typical magnitudes of u (f, rad, rad, rad).
const CONTROL_TYPICAL: [f64; CONTROL_COUNT] = [1.0; CONTROL_COUNT];

/// A linear system ẋ = A x + B u with named states and inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    pub states: Vec<&'static str>,
    pub inputs: Vec<&'static str>,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
}

impl StateSpace {
    /// The subsystem on the given state and input indices.
    pub fn subset(&self, states: &[usize], inputs: &[usize]) -> StateSpace {
        StateSpace {
            states: states.iter().map(|&i| self.states[i]).collect(),
            inputs: inputs.iter().map(|&j| self.inputs[j]).collect(),
            a: DMatrix::from_fn(states.len(), states.len(), |r, c| self.a[(states[r], states[c])]),
            b: DMatrix::from_fn(states.len(), inputs.len(), |r, c| self.b[(states[r], inputs[c])]),
        }
    }
}

/// The linearisation of eqs 1.82–1.83 at one trim.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearModel {
    pub trim: TrimPoint,
    /// A = ∂H/∂x at fixed v.
    pub a: DMatrix<f64>,
    /// B = ∂H/∂v.
    pub b: DMatrix<f64>,
    /// C = ∂y/∂x.
    pub c: DMatrix<f64>,
    /// D = ∂y/∂u.
    pub d: DMatrix<f64>,
    /// E = ∂G_v/∂x.
    pub e: DMatrix<f64>,
    /// F = ∂G_v/∂u.
    pub f: DMatrix<f64>,
    /// A′ = A + B E (eq 1.83).
    pub a_prime: DMatrix<f64>,
    /// B′ = B F (eq 1.83).
    pub b_prime: DMatrix<f64>,
    /// ∂f/∂x of the whole model, for the I16 check.
    pub a_direct: DMatrix<f64>,
    /// ∂f/∂u of the whole model, for the I16 check.
    pub b_direct: DMatrix<f64>,
}

impl LinearModel {
    /// The full 11-state system (A′, B′).
    pub fn full(&self) -> StateSpace {
        StateSpace {
            states: STATE_FIELDS.to_vec(),
            inputs: CONTROL_FIELDS.to_vec(),
            a: self.a_prime.clone(),
            b: self.b_prime.clone(),
        }
    }

    /// x_lon = [V, γ2, q, α, h, ω] with inputs [f, δ_T, δ_F].
    pub fn longitudinal(&self) -> StateSpace {
        self.full().subset(&LONGITUDINAL_STATES, &LONGITUDINAL_INPUTS)
    }

    /// [p, γ1, γ3] with input δ_A.
    pub fn lateral(&self) -> StateSpace {
        self.full().subset(&LATERAL_STATES, &LATERAL_INPUTS)
    }
}

/// The outputs y of one evaluation of G (order of [`OUTPUT_NAMES`]).
pub fn output_vector(x: &State, physics: &Physics) -> Vec<f64> {
    let v = &physics.interface;
    let o = &physics.outputs;
    vec![
        x.airspeed_mps,
        x.altitude_m,
        x.alpha_rad,
        o.alpha_dot_radps,
        x.roll_rate_radps,
        x.pitch_rate_radps,
        o.mach,
        o.dynamic_pressure_pa,
        v.lift_n,
        v.drag_n,
        v.pitching_moment_nm,
        v.rolling_moment_nm,
        v.thrust_n,
        o.propulsion.fuel_flow_total_kgps,
    ]
}

fn steps(values: &[f64], typical: &[f64]) -> Vec<f64> {
    values.iter().zip(typical).map(|(&value, &magnitude)| difference_step(value, magnitude)).collect()
}

fn state_of(values: &[f64]) -> State {
    State::from_array(std::array::from_fn(|i| values[i]))
}

fn controls_of(values: &[f64]) -> Controls {
    Controls::from_array(std::array::from_fn(|i| values[i]))
}

fn interface_of(values: &[f64]) -> Interface {
    Interface::from_array(std::array::from_fn(|i| values[i]))
}

/// Linearises `model` about `trim` by central differences (eqs 1.82–1.83).
pub fn linearize(model: &FlightModel, trim: &TrimPoint) -> LinearModel {
    let x0 = trim.state.to_array();
    let u0 = trim.controls.to_array();
    let v0 = model.physics(&trim.state, &trim.controls).interface.to_array();
    let (x_steps, u_steps, v_steps) = (steps(&x0, &STATE_TYPICAL), steps(&u0, &CONTROL_TYPICAL), steps(&v0, &INTERFACE_TYPICAL));
    let dynamics = |v: &[f64], x: &[f64]| model.dynamics(&interface_of(v), &state_of(x)).to_array().to_vec();
    let physics = |x: &[f64], u: &[f64]| model.physics(&state_of(x), &controls_of(u));
    let interface = |x: &[f64], u: &[f64]| physics(x, u).interface.to_array().to_vec();
    let outputs = |x: &[f64], u: &[f64]| output_vector(&state_of(x), &physics(x, u));
    let derivative = |x: &[f64], u: &[f64]| model.derivative(&state_of(x), &controls_of(u)).to_array().to_vec();
    let a = central_difference(|x| dynamics(&v0, x), &x0, &x_steps);
    let b = central_difference(|v| dynamics(v, &x0), &v0, &v_steps);
    let e = central_difference(|x| interface(x, &u0), &x0, &x_steps);
    let f = central_difference(|u| interface(&x0, u), &u0, &u_steps);
    LinearModel {
        trim: *trim,
        a_prime: &a + &b * &e,
        b_prime: &b * &f,
        c: central_difference(|x| outputs(x, &u0), &x0, &x_steps),
        d: central_difference(|u| outputs(&x0, u), &u0, &u_steps),
        a_direct: central_difference(|x| derivative(x, &u0), &x0, &x_steps),
        b_direct: central_difference(|u| derivative(&x0, u), &u0, &u_steps),
        a,
        b,
        e,
        f,
    }
}
