//! Controls set: each piloted aircraft's u(t) from its plan (scheduled signals on the base
//! controls) and autopilot, before any block runs.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::components::*;
use crate::controls::ControlPlan;
use crate::controls::autopilot::{AutopilotMemory, ControlScaling};

/// A control plan and the surface scaling its autopilot uses.
#[derive(Clone, Debug)]
pub struct PlanEntry {
    pub plan: ControlPlan,
    pub scaling: ControlScaling,
}

/// The fleet's control plans; [`Piloting::plan`] indexes it.
#[derive(Resource, Default)]
pub struct ControlPlans(pub Vec<PlanEntry>);

/// An aircraft flown by a plan, with its autopilot's memory. Aircraft without one hold
/// their controls.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Piloting {
    pub plan: u32,
    pub memory: AutopilotMemory,
}

/// Writes every piloted aircraft's `ControlInputs` for the tick starting at t_k.
pub fn apply_control_plans(
    clock: Res<SimClock>,
    plans: Res<ControlPlans>,
    workers: Res<WorkerPool>,
    mut query: Query<(&mut Piloting, &FlightState, &mut ControlInputs)>,
) {
    let (time_s, dt_s) = (clock.time_s(), clock.dt_s);
    let kernel = |(piloting, state, controls): (&mut Piloting, &FlightState, &mut ControlInputs)| {
        let entry = &plans.0[piloting.plan as usize];
        let open_loop = entry.plan.open_loop(time_s);
        controls.0 = match &entry.plan.autopilot {
            Some(autopilot) => autopilot.command(time_s, dt_s, &state.0, &open_loop, &entry.scaling, &mut piloting.memory),
            None => open_loop,
        };
    };
    let tables = query.contiguous_iter_mut().expect("control components use table storage");
    for (mut pilots, states, mut controls) in tables {
        let (pilots, controls) = (pilots.bypass_change_detection(), controls.bypass_change_detection());
        match &workers.pool {
            Some(pool) if pilots.len() >= workers.parallel_threshold => pool.install(|| {
                (pilots.par_iter_mut(), states.par_iter(), controls.par_iter_mut())
                    .into_par_iter()
                    .with_min_len(workers.chunk_size)
                    .for_each(kernel)
            }),
            _ => pilots.iter_mut().zip(states).zip(controls.iter_mut()).for_each(|((p, s), c)| kernel((p, s, c))),
        }
    }
}
