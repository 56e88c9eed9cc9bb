//! The Observe sets: the visible outputs of Table 1.2 at t_k, on observation ticks only.
//! Each block's bridge calls that block of the model on the state (and u) at the start of
//! the tick, in the executive's order (SPEC_NOTES §4: environment, aerodynamics,
//! propulsion); [`block_outputs`] chains the same bridges for one aircraft, for the
//! recorder's watch samples. These outputs are for observers only: the step itself
//! computes every block at every stage inside `FlightModel::derivative`.

use bevy_ecs::prelude::*;

use crate::components::*;
use skyfleet_model::airspeed;
use skyfleet_model::flight_model::FlightEnvironment;
use skyfleet_model::motion::FlightPathTrig;
use skyfleet_model::{Controls, FlightModel, State};

/// Flight Environment block (eqs 1.10–1.17): atmosphere and g at h, then the air data at V
/// (eqs 1.75–1.79).
pub fn environment_outputs(model: &FlightModel, x: &State) -> EnvironmentOut {
    let block = model.environment_block(x);
    let speeds = airspeed::airspeeds(x.airspeed_mps, &block.outputs.atmosphere);
    EnvironmentOut::new(&block.outputs, &speeds)
}

/// The environment as the other blocks read it, rebuilt from its outputs.
fn flight_environment(environment: &EnvironmentOut) -> FlightEnvironment {
    FlightEnvironment {
        outputs: environment.to_outputs(),
        mach: environment.mach,
        dynamic_pressure_pa: environment.dynamic_pressure_pa,
    }
}

/// Aerodynamics block (eqs 1.38–1.74): forces, moments and α̇ (closed-form loop) from x, u
/// and the environment.
pub fn aerodynamics_outputs(model: &FlightModel, x: &State, u: &Controls, environment: &EnvironmentOut) -> AeroOut {
    let prepared = model.prepare(u);
    let (outputs, alpha_dot_radps) = model.aerodynamics_block(x, &prepared, &flight_environment(environment), &FlightPathTrig::new(x));
    AeroOut {
        lift_n: outputs.lift_n,
        drag_n: outputs.drag_n,
        pitching_moment_nm: outputs.pitching_moment_nm,
        rolling_moment_nm: outputs.rolling_moment_nm,
        lift_coefficient: outputs.lift_coefficient,
        alpha_dot_radps,
    }
}

/// Propulsion block (eqs 1.18–1.37): nett thrust and fuel flow from ω and the environment.
pub fn propulsion_outputs(model: &FlightModel, x: &State, environment: &EnvironmentOut) -> PropulsionOut {
    PropulsionOut(model.propulsion_block(x, &flight_environment(environment)))
}

/// One aircraft's observed block outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockOutputs {
    pub environment: EnvironmentOut,
    pub aero: AeroOut,
    pub propulsion: PropulsionOut,
}

/// Every block's outputs for one aircraft, through the same bridges as the Observe sets.
pub fn block_outputs(model: &FlightModel, x: &State, u: &Controls) -> BlockOutputs {
    let environment = environment_outputs(model, x);
    BlockOutputs {
        aero: aerodynamics_outputs(model, x, u, &environment),
        propulsion: propulsion_outputs(model, x, &environment),
        environment,
    }
}

/// [`ObserveSet::Environment`](crate::schedule::ObserveSet).
pub fn observe_environment(models: Res<ModelTable>, mut query: Query<(&FlightState, &Aircraft, &mut EnvironmentOut)>) {
    for (state, aircraft, mut environment) in &mut query {
        *environment = environment_outputs(&models.0[aircraft.model.0 as usize], &state.0);
    }
}

/// [`ObserveSet::Aerodynamics`](crate::schedule::ObserveSet).
pub fn observe_aerodynamics(
    models: Res<ModelTable>,
    mut query: Query<(&FlightState, &ControlInputs, &Aircraft, &EnvironmentOut, &mut AeroOut)>,
) {
    for (state, controls, aircraft, environment, mut aero) in &mut query {
        *aero = aerodynamics_outputs(&models.0[aircraft.model.0 as usize], &state.0, &controls.0, environment);
    }
}

/// [`ObserveSet::Propulsion`](crate::schedule::ObserveSet).
pub fn observe_propulsion(models: Res<ModelTable>, mut query: Query<(&FlightState, &Aircraft, &EnvironmentOut, &mut PropulsionOut)>) {
    for (state, aircraft, environment, mut propulsion) in &mut query {
        *propulsion = propulsion_outputs(&models.0[aircraft.model.0 as usize], &state.0, environment);
    }
}

/// [`ObserveSet::Motion`](crate::schedule::ObserveSet): x(t_k), captured before the step.
pub fn observe_motion(mut query: Query<(&FlightState, &mut MotionOutputs)>) {
    for (state, mut output) in &mut query {
        output.0 = state.0;
    }
}
