//! The Step set: the physics of a fleet step, in one pass over contiguous component slices.
//! Piloted aircraft take u_k from their plan, then every RK4 stage of every aircraft calls
//! [`FlightModel::derivative`](skyfleet_model::FlightModel) (the blocks of Figure 1.17 in
//! the order of SPEC_NOTES §4), 16 aircraft at a time in vector lanes
//! ([`skyfleet_model::step::advance_all_kept`], which keeps the constants of batches that
//! mix models in [`KeptLanes`]); then the validity and ground checks.
//!
//! A plugin can follow each run of rows right after its step, while its data is still in
//! cache, through a [`StepFollower`] component (Monte Carlo's outcome trackers do): the pass
//! is generic over the follower and knows nothing of what it computes. A fleet without one
//! runs the pass with [`NoFollower`].

use bevy_ecs::component::Mutable;
use bevy_ecs::prelude::*;

use crate::components::*;
use crate::pilots::{ControlPlans, EarlyControlReads, Piloting, controls_set_flies};
use skyfleet_model::pilot::PlanEntry;
use skyfleet_model::maths::lanes::{InstructionSet, LANES};
use skyfleet_model::step::{self, LaneSlot};
use skyfleet_model::FlightModel;

/// What follows the step of the aircraft it is attached to, inside the pass.
pub trait StepFollower: Component<Mutability = Mutable> + Sized {
    /// What the follower reads of the world once per tick: a resource its plugin inserts
    /// (its default when absent).
    type Settings: Resource + Default + Clone;

    /// Follows one run of rows through the step the clock is taking (the clock still reads
    /// t_k); `followers[i]` follows `rows` row i.
    fn follow(clock: &SimClock, settings: &Self::Settings, rows: &SteppedRows<'_>, followers: &mut [Self]);
}

/// The follower of a fleet that has none: never attached, never called.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct NoFollower;

/// [`NoFollower`]'s settings: none.
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct NoSettings;

impl StepFollower for NoFollower {
    type Settings = NoSettings;
    fn follow(_: &SimClock, _: &NoSettings, _: &SteppedRows<'_>, _: &mut [Self]) {}
}

/// The rows of one table a run of followers follows, after their step: index by index the
/// same aircraft.
pub struct SteppedRows<'a> {
    pub models: &'a [FlightModel],
    /// The constants the step kept for these rows' batches that mix models (slot `k` for
    /// the `k`-th batch of the rows that flew; see [`LaneSlot::kept`]); may be empty.
    pub kept: &'a [LaneSlot],
    pub states: &'a [FlightState],
    pub controls: &'a [ControlInputs],
    pub aircraft: &'a [Aircraft],
    pub statuses: &'a [Status],
}

impl SteppedRows<'_> {
    /// The model row `row` flies.
    pub fn model(&self, row: usize) -> &FlightModel {
        &self.models[self.aircraft[row].model.0 as usize]
    }

    /// x after the step.
    pub fn state(&self, row: usize) -> &skyfleet_model::State {
        &self.states[row].0
    }

    /// u held during the step.
    pub fn controls(&self, row: usize) -> &skyfleet_model::Controls {
        &self.controls[row].0
    }
}

/// What the pass reads and writes of each aircraft.
type StepRow<F> = (
    &'static mut FlightState,
    &'static mut ControlInputs,
    &'static Aircraft,
    &'static mut Status,
    Option<&'static mut Piloting>,
    Option<&'static mut F>,
);

/// Steps every flying aircraft by dt: the whole RK4 (or RK2, Euler) per aircraft, over the
/// dense table slices, in parallel chunks above the pool's threshold. Piloted aircraft get
/// their u_k from their plan first, in the same pass (unless the Pilots set has set it
/// already: [`controls_set_flies`]). Aircraft with a follower `F` have it follow the step,
/// chunk by chunk right after it.
pub fn integrate_fleet<F: StepFollower>(
    clock: Res<SimClock>,
    models: Res<ModelTable>,
    plans: Res<ControlPlans>,
    early_reads: Option<Res<EarlyControlReads>>,
    workers: Res<WorkerPool>,
    follower_settings: Option<Res<F::Settings>>,
    mut pending: ResMut<PendingChanges>,
    mut kept: ResMut<KeptLanes>,
    mut query: Query<StepRow<F>>,
) {
    if models.is_changed() {
        kept.tables.clear();
    }
    let settings = follower_settings.map_or_else(F::Settings::default, |settings| settings.clone());
    let plans = (!controls_set_flies(&clock, early_reads.as_deref())).then_some(&plans.0[..]);
    let step = StepContext { clock: *clock, models: &models.0, plans, settings: &settings };
    // All these components use table storage, so the query is always dense.
    let tables = query.contiguous_iter_mut().expect("fleet components use table storage");
    for (table, (mut states, mut controls, aircraft, mut statuses, pilots, followers)) in tables.enumerate() {
        let slots = kept.of_table(table, states.len());
        let rows = Rows {
            slots,
            states: states.bypass_change_detection(),
            controls: controls.bypass_change_detection(),
            aircraft,
            statuses: statuses.bypass_change_detection(),
            pilots: pilots.map(|pilots| bevy_ecs::change_detection::ContiguousMut::bypass_change_detection_split(pilots).0),
            followers: followers.map(|followers| bevy_ecs::change_detection::ContiguousMut::bypass_change_detection_split(followers).0),
        };
        pending.0 += step.table(&workers, rows);
    }
}

/// The constants of the Step pass's batches that mix models, kept from tick to tick
/// ([`LaneSlot`]): one slot per batch of each table, cleared whenever the [`ModelTable`]
/// changes (the slots know their models by address). Only the Step pass uses it (and hands
/// its followers the slots of the rows they follow).
#[derive(Resource, Default)]
pub struct KeptLanes {
    tables: Vec<Vec<LaneSlot>>,
}

impl KeptLanes {
    /// Table `table`'s slots, one per batch of its `rows` rows.
    fn of_table(&mut self, table: usize, rows: usize) -> &mut [LaneSlot] {
        if self.tables.len() <= table {
            self.tables.resize_with(table + 1, Vec::new);
        }
        let slots = &mut self.tables[table];
        slots.resize_with(rows.div_ceil(LANES), LaneSlot::default);
        slots
    }
}

/// What every aircraft's step needs besides its own components.
struct StepContext<'a, F: StepFollower> {
    clock: SimClock,
    models: &'a [FlightModel],
    /// The plans that fly piloted aircraft in this pass (`None` when the Pilots set did).
    plans: Option<&'a [PlanEntry]>,
    settings: &'a F::Settings,
}

/// One contiguous run of a table's rows.
struct Rows<'r, F> {
    /// The kept constants of its batches (it starts at a whole batch of the table).
    slots: &'r mut [LaneSlot],
    states: &'r mut [FlightState],
    controls: &'r mut [ControlInputs],
    aircraft: &'r [Aircraft],
    statuses: &'r mut [Status],
    pilots: Option<&'r mut [Piloting]>,
    followers: Option<&'r mut [F]>,
}

impl<'r, F> Rows<'r, F> {
    fn len(&self) -> usize {
        self.states.len()
    }

    /// Rows `..mid` and `mid..`.
    fn split_at(self, mid: usize) -> (Rows<'r, F>, Rows<'r, F>) {
        let (states, states_rest) = self.states.split_at_mut(mid);
        let (controls, controls_rest) = self.controls.split_at_mut(mid);
        let (aircraft, aircraft_rest) = self.aircraft.split_at(mid);
        let (statuses, statuses_rest) = self.statuses.split_at_mut(mid);
        let (pilots, pilots_rest) = split_optional(self.pilots, mid);
        let (followers, followers_rest) = split_optional(self.followers, mid);
        let (slots, slots_rest) = self.slots.split_at_mut((mid / LANES).min(self.slots.len()));
        (
            Rows { slots, states, controls, aircraft, statuses, pilots, followers },
            Rows { slots: slots_rest, states: states_rest, controls: controls_rest, aircraft: aircraft_rest, statuses: statuses_rest, pilots: pilots_rest, followers: followers_rest },
        )
    }

    /// Two halves (the first a whole number of kernel batches) if longer than `chunk` and
    /// than one batch: a part of one batch or less is never split (its "half" rounded up to
    /// a whole batch would be the part itself, and the halving would never end).
    fn halve_above(self, chunk: usize) -> (Rows<'r, F>, Option<Rows<'r, F>>) {
        let batch = skyfleet_model::maths::lanes::LANES;
        if self.len() <= chunk.max(batch) {
            return (self, None);
        }
        let mid = (self.len() / 2).next_multiple_of(batch);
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

impl<F: StepFollower> StepContext<'_, F> {
    /// Steps one table (and has its followers follow); returns how many aircraft changed status
    /// or warnings. Above the pool's threshold the rows are halved (at whole batches of the
    /// kernel) until no part is longer than the pool's chunk, the parts spread over the
    /// pool; results never depend on the split.
    fn table(&self, workers: &WorkerPool, rows: Rows<'_, F>) -> usize {
        let parallel = workers.pool.as_ref().filter(|_| rows.len() >= workers.parallel_threshold);
        let Some(pool) = parallel else {
            return self.slice(rows);
        };
        let chunk = workers.chunk_for(rows.len());
        pool.install(|| self.halves(rows, chunk))
    }

    /// [`Self::slice`] of `rows` in halves run by `rayon::join`, down to parts of at most
    /// `chunk` rows.
    fn halves(&self, rows: Rows<'_, F>, chunk: usize) -> usize {
        match rows.halve_above(chunk) {
            (rows, None) => self.slice(rows),
            (head, Some(tail)) => {
                let (head, tail) = rayon::join(|| self.halves(head, chunk), || self.halves(tail, chunk));
                head + tail
            }
        }
    }

    /// Steps one contiguous run of aircraft through the batch kernel, then has its
    /// followers (if any) follow the step.
    fn slice(&self, rows: Rows<'_, F>) -> usize {
        let Rows { slots, states, controls, aircraft, statuses, pilots, followers } = rows;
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
            step::advance_all_kept(InstructionSet::detected(), self.clock.integrator, self.clock.dt_s, self.clock.time_s(), lanes, &mut *slots)
        };
        if let Some(followers) = followers {
            let rows = SteppedRows { models: self.models, kept: slots, states, controls, aircraft, statuses };
            F::follow(&self.clock, self.settings, &rows, followers);
        }
        changed
    }
}
