//! Motion set: the fused integrator. One pass over contiguous component slices per step; every
//! RK4 stage of every aircraft calls the same model blocks in the same order
//! (`crate::step::advance`).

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
        let kernel = |(state, control, aircraft, status): (&mut FlightState, &ControlInputs, &Aircraft, &mut Status)| {
            let model = &self.models[aircraft.model.0 as usize];
            let time_s = self.clock.time_s();
            let change =
                step::advance(model, self.clock.integrator, self.clock.dt_s, time_s, &mut state.0, &control.0, &mut status.health);
            usize::from(change.any())
        };
        match &workers.pool {
            Some(pool) if states.len() >= workers.parallel_threshold => pool.install(|| {
                (states.par_iter_mut(), controls.par_iter(), aircraft.par_iter(), statuses.par_iter_mut())
                    .into_par_iter()
                    .with_min_len(workers.chunk_size)
                    .map(kernel)
                    .sum()
            }),
            _ => states.iter_mut().zip(controls).zip(aircraft).zip(statuses.iter_mut()).map(|(((s, c), r), h)| kernel((s, c, r, h))).sum(),
        }
    }
}
