//! Motion set: the fused integrator. One pass over contiguous component slices per step; every
//! RK4 stage of every aircraft calls the same model blocks in the same order, eight aircraft
//! at a time so that the stages' transcendental functions run in vector lanes
//! (`crate::step::advance_all`).

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::components::*;
use crate::step;

/// Aircraft whose status or warnings changed since the events set last looked.
#[derive(Resource, Default, Debug, Clone, Copy)]
pub struct PendingChanges(pub usize);

/// Captures x(t_k) as the Motion block's output before the step (observation ticks only).
pub fn observe_motion(mut query: Query<(&FlightState, &mut MotionOutputs)>) {
    for (state, mut output) in &mut query {
        output.0 = state.0;
    }
}

/// Steps every flying aircraft by dt: the whole RK4 (or RK2, Euler) per aircraft, over the
/// dense table slices, in parallel chunks above the pool's threshold.
pub fn integrate_fleet(
    clock: Res<SimClock>,
    models: Res<ModelTable>,
    workers: Res<WorkerPool>,
    mut pending: ResMut<PendingChanges>,
    mut query: Query<(&mut FlightState, &ControlInputs, &Aircraft, &mut Status)>,
) {
    let step = StepContext { clock: *clock, models: &models.0 };
    // All four components use table storage, so the query is always dense.
    let tables = query.contiguous_iter_mut().expect("fleet components use table storage");
    for (mut states, controls, aircraft, mut statuses) in tables {
        let states = states.bypass_change_detection();
        let statuses = statuses.bypass_change_detection();
        pending.0 += step.table(&workers, states, controls, aircraft, statuses);
    }
}

/// What every aircraft's step needs besides its own components.
struct StepContext<'a> {
    clock: SimClock,
    models: &'a [crate::model::FlightModel],
}

impl StepContext<'_> {
    /// Steps one table; returns how many aircraft changed status or warnings.
    fn table(
        &self,
        workers: &WorkerPool,
        states: &mut [FlightState],
        controls: &[ControlInputs],
        aircraft: &[Aircraft],
        statuses: &mut [Status],
    ) -> usize {
        match &workers.pool {
            Some(pool) if states.len() >= workers.parallel_threshold => pool.install(|| {
                let chunk = workers.chunk_for(states.len());
                (states.par_chunks_mut(chunk), controls.par_chunks(chunk), aircraft.par_chunks(chunk), statuses.par_chunks_mut(chunk))
                    .into_par_iter()
                    .map(|(states, controls, aircraft, statuses)| self.slice(states, controls, aircraft, statuses))
                    .sum()
            }),
            _ => self.slice(states, controls, aircraft, statuses),
        }
    }

    /// Steps one contiguous run of aircraft through the batch kernel.
    fn slice(&self, states: &mut [FlightState], controls: &[ControlInputs], aircraft: &[Aircraft], statuses: &mut [Status]) -> usize {
        let lanes = states.iter_mut().zip(controls).zip(aircraft).zip(statuses.iter_mut()).map(|(((state, control), aircraft), status)| {
            step::Lane {
                model: &self.models[aircraft.model.0 as usize],
                state: &mut state.0,
                controls: &control.0,
                health: &mut status.health,
            }
        });
        step::advance_all(self.clock.integrator, self.clock.dt_s, self.clock.time_s(), lanes)
    }
}
