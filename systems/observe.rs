//! The per-block output systems (Table 1.2's visible outputs), run only on observation ticks:
//! each calls its block of the model on the state at the start of the tick.

use bevy_ecs::prelude::*;

use super::components::*;
use crate::model::airspeed;
use crate::model::flight_model::FlightEnvironment;
use crate::model::motion::FlightPathTrig;

/// Flight Environment block: atmosphere and g at h, then the air data at V.
pub fn observe_environment(
    models: Res<ModelTable>,
    mut query: Query<(&FlightState, &Aircraft, &mut EnvironmentOut)>,
) {
    for (state, aircraft, mut environment) in &mut query {
        let block = models.0[aircraft.model.0 as usize].environment_block(&state.0);
        let speeds = airspeed::airspeeds(state.0.airspeed_mps, &block.outputs.atmosphere);
        *environment = EnvironmentOut::new(&block.outputs, &speeds);
    }
}

/// The environment as the other blocks read it, rebuilt from the environment components.
fn flight_environment(environment: &EnvironmentOut) -> FlightEnvironment {
    FlightEnvironment {
        outputs: environment.to_outputs(),
        mach: environment.mach,
        dynamic_pressure_pa: environment.dynamic_pressure_pa,
    }
}

/// Propulsion block physics: nett thrust and fuel flow from ω and the environment.
pub fn observe_propulsion(
    models: Res<ModelTable>,
    mut query: Query<(&FlightState, &Aircraft, &EnvironmentOut, &mut PropulsionOut)>,
) {
    for (state, aircraft, environment, mut propulsion) in &mut query {
        let environment = flight_environment(environment);
        propulsion.0 = models.0[aircraft.model.0 as usize].propulsion_block(&state.0, &environment);
    }
}

/// Aerodynamics block: forces, moments and α̇ (closed-form loop) from the state and u.
pub fn observe_aerodynamics(
    models: Res<ModelTable>,
    mut query: Query<(&FlightState, &ControlInputs, &Aircraft, &EnvironmentOut, &mut AeroOut)>,
) {
    for (state, controls, aircraft, environment, mut aero) in &mut query {
        let model = &models.0[aircraft.model.0 as usize];
        let environment = flight_environment(environment);
        let prepared = model.prepare(&controls.0);
        let trig = FlightPathTrig::new(&state.0);
        let (outputs, alpha_dot_radps) = model.aerodynamics_block(&state.0, &prepared, &environment, &trig);
        *aero = AeroOut {
            lift_n: outputs.lift_n,
            drag_n: outputs.drag_n,
            pitching_moment_nm: outputs.pitching_moment_nm,
            rolling_moment_nm: outputs.rolling_moment_nm,
            lift_coefficient: outputs.lift_coefficient,
            alpha_dot_radps,
        };
    }
}
