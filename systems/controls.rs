//! Controls set: each piloted aircraft's u(t) from its plan (scheduled signals on the base
//! controls) and autopilot, before any block runs.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::components::*;
use crate::controls::ControlPlan;
use crate::controls::AutopilotTargets;
use crate::controls::autopilot::{AutopilotMemory, ControlScaling, WantedAirspeeds};
use crate::maths::lanes::{InstructionSet, LANES, run_on};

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
    let context = PilotContext { time_s: clock.time_s(), dt_s: clock.dt_s, plans: &plans.0, set: InstructionSet::detected() };
    let tables = query.contiguous_iter_mut().expect("control components use table storage");
    for (mut pilots, states, mut controls) in tables {
        let (pilots, controls) = (pilots.bypass_change_detection(), controls.bypass_change_detection());
        match &workers.pool {
            Some(pool) if pilots.len() >= workers.parallel_threshold => pool.install(|| {
                let chunk = workers.chunk_for(pilots.len());
                (pilots.par_chunks_mut(chunk), states.par_chunks(chunk), controls.par_chunks_mut(chunk))
                    .into_par_iter()
                    .for_each(|(pilots, states, controls)| context.slice(pilots, states, controls))
            }),
            _ => context.slice(pilots, states, controls),
        }
    }
}

/// What every aircraft's controls need besides its own components.
struct PilotContext<'a> {
    time_s: f64,
    dt_s: f64,
    plans: &'a [PlanEntry],
    set: InstructionSet,
}

impl PilotContext<'_> {
    /// One contiguous run of aircraft: [`LANES`] at a time, the rest one by one.
    fn slice(&self, pilots: &mut [Piloting], states: &[FlightState], controls: &mut [ControlInputs]) {
        let mut pilot_chunks = pilots.chunks_exact_mut(LANES);
        let mut state_chunks = states.chunks_exact(LANES);
        let mut control_chunks = controls.chunks_exact_mut(LANES);
        for ((pilots, states), controls) in (&mut pilot_chunks).zip(&mut state_chunks).zip(&mut control_chunks) {
            self.batch(pilots, states, controls);
        }
        let rest = pilot_chunks.into_remainder().iter_mut().zip(state_chunks.remainder()).zip(control_chunks.into_remainder());
        for ((piloting, state), controls) in rest {
            let entry = &self.plans[piloting.plan as usize];
            let open_loop = entry.plan.open_loop(self.time_s);
            controls.0 = match &entry.plan.autopilot {
                Some(autopilot) => autopilot.command(self.time_s, self.dt_s, &state.0, &open_loop, &entry.scaling, &mut piloting.memory),
                None => open_loop,
            };
        }
    }

    /// [`LANES`] aircraft: their airspeed targets converted in vector lanes, then each
    /// autopilot's loops (the same bits as [`crate::controls::Autopilot::command`]).
    fn batch(&self, pilots: &mut [Piloting], states: &[FlightState], controls: &mut [ControlInputs]) {
        let mut targets = [AutopilotTargets::default(); LANES];
        let mut speed_targets = [None; LANES];
        for lane in 0..LANES {
            if let Some(autopilot) = &self.plans[pilots[lane].plan as usize].plan.autopilot {
                targets[lane] = autopilot.targets_at(self.time_s);
                speed_targets[lane] = autopilot.speed_target(&targets[lane], &mut pilots[lane].memory);
            }
        }
        let altitudes_m = std::array::from_fn(|lane| states[lane].0.altitude_m);
        let wanted_mps = run_on(self.set, WantedAirspeeds { targets: &speed_targets, altitudes_m: &altitudes_m });
        for lane in 0..LANES {
            let entry = &self.plans[pilots[lane].plan as usize];
            let open_loop = entry.plan.open_loop(self.time_s);
            controls[lane].0 = match &entry.plan.autopilot {
                Some(autopilot) => {
                    let wanted = speed_targets[lane].map(|_| wanted_mps[lane]);
                    let memory = &mut pilots[lane].memory;
                    autopilot.command_for(&targets[lane], wanted, self.dt_s, &states[lane].0, &open_loop, &entry.scaling, memory)
                }
                None => open_loop,
            };
        }
    }
}
