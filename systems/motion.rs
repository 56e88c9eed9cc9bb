//! Motion set: the fused integrator. One pass over contiguous component slices per step;
//! piloted aircraft take u_k from their plan, then every RK4 stage of every aircraft calls
//! the same model blocks in the same order, eight aircraft at a time so that the stages'
//! transcendental functions run in vector lanes (`crate::step::advance_all`). Monte Carlo
//! samples' outcome trackers follow their step in the same pass, while the chunk's data is
//! still in cache (`super::montecarlo`).

use bevy_ecs::prelude::*;

use super::components::*;
use super::controls::{ControlPlans, EarlyControlReads, Piloting, controls_set_flies};
use super::montecarlo::{OutcomeTracker, TrackedRows, TrackerSettings, TrackingStep};
use crate::controls::PlanEntry;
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

/// What the pass reads and writes of each aircraft.
type StepRow = (
    &'static mut FlightState,
    &'static mut ControlInputs,
    &'static Aircraft,
    &'static mut Status,
    Option<&'static mut Piloting>,
    Option<&'static mut OutcomeTracker>,
);

/// Steps every flying aircraft by dt: the whole RK4 (or RK2, Euler) per aircraft, over the
/// dense table slices, in parallel chunks above the pool's threshold. Piloted aircraft get
/// their u_k from their plan first, in the same pass (unless the Controls set has set it
/// already: [`controls_set_flies`]). Aircraft with an [`OutcomeTracker`] have it follow the
/// step, chunk by chunk right after it.
pub fn integrate_fleet(
    clock: Res<SimClock>,
    models: Res<ModelTable>,
    plans: Res<ControlPlans>,
    early_reads: Option<Res<EarlyControlReads>>,
    workers: Res<WorkerPool>,
    tracker_settings: Option<Res<TrackerSettings>>,
    mut pending: ResMut<PendingChanges>,
    mut query: Query<StepRow>,
) {
    let settings = tracker_settings.map_or_else(TrackerSettings::default, |settings| *settings);
    let plans = (!controls_set_flies(&clock, early_reads.as_deref())).then_some(&plans.0[..]);
    let step = StepContext { clock: *clock, models: &models.0, plans, tracking: TrackingStep::at(&clock, &settings) };
    // All these components use table storage, so the query is always dense.
    let tables = query.contiguous_iter_mut().expect("fleet components use table storage");
    for (mut states, mut controls, aircraft, mut statuses, pilots, trackers) in tables {
        let rows = Rows {
            states: states.bypass_change_detection(),
            controls: controls.bypass_change_detection(),
            aircraft,
            statuses: statuses.bypass_change_detection(),
            pilots: pilots.map(|pilots| bevy_ecs::change_detection::ContiguousMut::bypass_change_detection_split(pilots).0),
            trackers: trackers.map(|trackers| bevy_ecs::change_detection::ContiguousMut::bypass_change_detection_split(trackers).0),
        };
        pending.0 += step.table(&workers, rows);
    }
}

/// What every aircraft's step needs besides its own components.
struct StepContext<'a> {
    clock: SimClock,
    models: &'a [crate::model::FlightModel],
    /// The plans that fly piloted aircraft in this pass (`None` when the Controls set did).
    plans: Option<&'a [PlanEntry]>,
    tracking: TrackingStep,
}

/// One contiguous run of a table's rows.
struct Rows<'r> {
    states: &'r mut [FlightState],
    controls: &'r mut [ControlInputs],
    aircraft: &'r [Aircraft],
    statuses: &'r mut [Status],
    pilots: Option<&'r mut [Piloting]>,
    trackers: Option<&'r mut [OutcomeTracker]>,
}

impl<'r> Rows<'r> {
    fn len(&self) -> usize {
        self.states.len()
    }

    /// Rows `..mid` and `mid..`.
    fn split_at(self, mid: usize) -> (Rows<'r>, Rows<'r>) {
        let (states, states_rest) = self.states.split_at_mut(mid);
        let (controls, controls_rest) = self.controls.split_at_mut(mid);
        let (aircraft, aircraft_rest) = self.aircraft.split_at(mid);
        let (statuses, statuses_rest) = self.statuses.split_at_mut(mid);
        let (pilots, pilots_rest) = split_optional(self.pilots, mid);
        let (trackers, trackers_rest) = split_optional(self.trackers, mid);
        (
            Rows { states, controls, aircraft, statuses, pilots, trackers },
            Rows { states: states_rest, controls: controls_rest, aircraft: aircraft_rest, statuses: statuses_rest, pilots: pilots_rest, trackers: trackers_rest },
        )
    }

    /// Two halves (the first a whole number of kernel batches) if longer than `chunk`.
    fn halve_above(self, chunk: usize) -> (Rows<'r>, Option<Rows<'r>>) {
        if self.len() <= chunk {
            return (self, None);
        }
        let mid = (self.len() / 2).next_multiple_of(crate::maths::lanes::LANES).min(self.len());
        let (head, tail) = self.split_at(mid);
        (head, Some(tail))
    }
}

fn split_optional<T>(rows: Option<&mut [T]>, mid: usize) -> (Option<&mut [T]>, Option<&mut [T]>) {
    match rows.map(|rows| rows.split_at_mut(mid)) {
        Some((head, tail)) => (Some(head), Some(tail)),
        None => (None, None),
    }
}

impl StepContext<'_> {
    /// Steps one table (and follows its trackers); returns how many aircraft changed status
    /// or warnings. Above the pool's threshold the rows are halved (at whole batches of the
    /// kernel) until no part is longer than the pool's chunk, the parts spread over the
    /// pool; results never depend on the split.
    fn table(&self, workers: &WorkerPool, rows: Rows<'_>) -> usize {
        let parallel = workers.pool.as_ref().filter(|_| rows.len() >= workers.parallel_threshold);
        let Some(pool) = parallel else {
            return self.slice(rows);
        };
        let chunk = workers.chunk_for(rows.len());
        pool.install(|| self.halves(rows, chunk))
    }

    /// [`Self::slice`] of `rows` in halves run by `rayon::join`, down to parts of at most
    /// `chunk` rows.
    fn halves(&self, rows: Rows<'_>, chunk: usize) -> usize {
        match rows.halve_above(chunk) {
            (rows, None) => self.slice(rows),
            (head, Some(tail)) => {
                let (head, tail) = rayon::join(|| self.halves(head, chunk), || self.halves(tail, chunk));
                head + tail
            }
        }
    }

    /// Steps one contiguous run of aircraft through the batch kernel, then follows its
    /// trackers (if any) through the step.
    fn slice(&self, rows: Rows<'_>) -> usize {
        let Rows { states, controls, aircraft, statuses, pilots, trackers } = rows;
        let changed = {
            let mut pilots = pilots.map(|pilots| pilots.iter_mut());
            let lanes = states.iter_mut().zip(controls.iter_mut()).zip(aircraft).zip(statuses.iter_mut()).map(
                |(((state, control), aircraft), status)| {
                    let piloting = pilots.as_mut().and_then(Iterator::next);
                    step::Lane {
                        model: &self.models[aircraft.model.0 as usize],
                        state: &mut state.0,
                        controls: &mut control.0,
                        pilot: self.plans.zip(piloting).and_then(|(plans, piloting)| piloting.pilot(plans, status)),
                        health: &mut status.health,
                    }
                },
            );
            step::advance_all(self.clock.integrator, self.clock.dt_s, self.clock.time_s(), lanes)
        };
        if let Some(trackers) = trackers {
            self.tracking.follow(&TrackedRows { models: self.models, states, controls, aircraft, statuses }, trackers);
        }
        changed
    }
}
