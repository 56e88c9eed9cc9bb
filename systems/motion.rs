//! Motion set: the fused integrator. One pass over contiguous component slices per step; every
//! RK4 stage of every aircraft calls the same model blocks in the same order, eight aircraft
//! at a time so that the stages' transcendental functions run in vector lanes
//! (`crate::step::advance_all`). Monte Carlo samples' outcome trackers follow their step in
//! the same pass, while the chunk's data is still in cache (`super::montecarlo`).

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::components::*;
use super::montecarlo::{OutcomeTracker, TrackedRows, TrackerSettings, TrackingStep};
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
/// dense table slices, in parallel chunks above the pool's threshold. Aircraft with an
/// [`OutcomeTracker`] have it follow the step, chunk by chunk right after it.
pub fn integrate_fleet(
    clock: Res<SimClock>,
    models: Res<ModelTable>,
    workers: Res<WorkerPool>,
    tracker_settings: Option<Res<TrackerSettings>>,
    mut pending: ResMut<PendingChanges>,
    mut query: Query<(&mut FlightState, &ControlInputs, &Aircraft, &mut Status, Option<&mut OutcomeTracker>)>,
) {
    let settings = tracker_settings.map_or_else(TrackerSettings::default, |settings| *settings);
    let step = StepContext { clock: *clock, models: &models.0, tracking: TrackingStep::at(&clock, &settings) };
    // All these components use table storage, so the query is always dense.
    let tables = query.contiguous_iter_mut().expect("fleet components use table storage");
    for (mut states, controls, aircraft, mut statuses, trackers) in tables {
        let states = states.bypass_change_detection();
        let statuses = statuses.bypass_change_detection();
        let trackers = trackers.map(|trackers| bevy_ecs::change_detection::ContiguousMut::bypass_change_detection_split(trackers).0);
        pending.0 += step.table(&workers, Rows { states, controls, aircraft, statuses }, trackers);
    }
}

/// What every aircraft's step needs besides its own components.
struct StepContext<'a> {
    clock: SimClock,
    models: &'a [crate::model::FlightModel],
    tracking: TrackingStep,
}

/// One contiguous run of a table's rows.
struct Rows<'r> {
    states: &'r mut [FlightState],
    controls: &'r [ControlInputs],
    aircraft: &'r [Aircraft],
    statuses: &'r mut [Status],
}

impl StepContext<'_> {
    /// Steps one table (and follows its trackers); returns how many aircraft changed status
    /// or warnings.
    fn table(&self, workers: &WorkerPool, rows: Rows<'_>, trackers: Option<&mut [OutcomeTracker]>) -> usize {
        let parallel = workers.pool.as_ref().filter(|_| rows.states.len() >= workers.parallel_threshold);
        let Some(pool) = parallel else {
            return self.slice(rows, trackers);
        };
        let chunk = workers.chunk_for(rows.states.len());
        let Rows { states, controls, aircraft, statuses } = rows;
        let rows = (states.par_chunks_mut(chunk), controls.par_chunks(chunk), aircraft.par_chunks(chunk), statuses.par_chunks_mut(chunk));
        let run = |(states, controls, aircraft, statuses), trackers| self.slice(Rows { states, controls, aircraft, statuses }, trackers);
        pool.install(|| match trackers {
            Some(trackers) => (rows.into_par_iter(), trackers.par_chunks_mut(chunk)).into_par_iter().map(|(rows, trackers)| run(rows, Some(trackers))).sum(),
            None => rows.into_par_iter().map(|rows| run(rows, None)).sum(),
        })
    }

    /// Steps one contiguous run of aircraft through the batch kernel, then follows its
    /// trackers (if any) through the step.
    fn slice(&self, rows: Rows<'_>, trackers: Option<&mut [OutcomeTracker]>) -> usize {
        let Rows { states, controls, aircraft, statuses } = rows;
        let lanes = states.iter_mut().zip(controls).zip(aircraft).zip(statuses.iter_mut()).map(|(((state, control), aircraft), status)| {
            step::Lane {
                model: &self.models[aircraft.model.0 as usize],
                state: &mut state.0,
                controls: &control.0,
                health: &mut status.health,
            }
        });
        let changed = step::advance_all(self.clock.integrator, self.clock.dt_s, self.clock.time_s(), lanes);
        if let Some(trackers) = trackers {
            self.tracking.follow(&TrackedRows { models: self.models, states, controls, aircraft, statuses }, trackers);
        }
        changed
    }
}
