//! Pilots set, on ticks where u_k is read before the step (observation ticks, the recorder's
//! watch ticks): each piloted aircraft's u_k from its plan (scheduled signals on the base
//! controls) and autopilot, before the observed blocks run, so that they see the u the step
//! will hold. On other ticks the Step set's pass flies the pilots itself, aircraft by
//! aircraft just before their step (`skyfleet_model::step::advance_all`), with the air its first
//! stage computes anyway: the same functions, the same bits.

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use crate::components::*;
use skyfleet_model::pilot::autopilot::AutopilotMemory;
use skyfleet_model::pilot::{self, Pilot, PlanEntry};
use skyfleet_model::maths::lanes::{InstructionSet, LANES, LaneKernel, run_on};
use skyfleet_model::environment::AltitudeTerms;
use skyfleet_model::{FlightModel, State};
use skyfleet_model::step::FlightStatus;

/// The fleet's control plans; [`Piloting::plan`] indexes it.
#[derive(Resource, Default)]
pub struct ControlPlans(pub Vec<PlanEntry>);

/// An aircraft flown by a plan, with its autopilot's memory. Aircraft without one hold
/// their controls. A plan flies its aircraft only while it is flying.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Piloting {
    pub plan: u32,
    pub memory: AutopilotMemory,
}

impl Piloting {
    /// The pilot of a flying aircraft, as the step takes it; `None` once it has stopped.
    pub fn pilot<'a>(&'a mut self, plans: &'a [PlanEntry], status: &Status) -> Option<Pilot<'a>> {
        (status.health.status == FlightStatus::Flying).then(|| Pilot { plan: &plans[self.plan as usize], memory: &mut self.memory })
    }
}

/// Steps between the ticks on which something besides the observation sets reads u_k
/// before the Step set runs: the recorder's watch samples (0: nothing does). On those ticks the
/// Pilots set flies the pilots too.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EarlyControlReads {
    pub every_steps: u64,
}

/// Whether the Pilots set flies the pilots this tick, because u_k is read before the step
/// (observation ticks and [`EarlyControlReads`] ticks); otherwise the Motion pass does.
pub fn controls_set_flies(clock: &SimClock, reads: Option<&EarlyControlReads>) -> bool {
    let early = reads.is_some_and(|reads| reads.every_steps != 0 && clock.step_index.is_multiple_of(reads.every_steps));
    clock.is_observation_tick() || early
}

/// Run condition of [`apply_control_plans`]: [`controls_set_flies`].
pub fn pilots_fly_in_controls(clock: Res<SimClock>, reads: Option<Res<EarlyControlReads>>) -> bool {
    controls_set_flies(&clock, reads.as_deref())
}

/// Writes every flying piloted aircraft's `ControlInputs` for the tick starting at t_k
/// (on the ticks [`controls_set_flies`] names: see the module documentation).
pub fn apply_control_plans(
    clock: Res<SimClock>,
    plans: Res<ControlPlans>,
    models: Res<ModelTable>,
    workers: Res<WorkerPool>,
    mut query: Query<(&mut Piloting, &FlightState, &Aircraft, &Status, &mut ControlInputs)>,
) {
    let context = PilotContext { time_s: clock.time_s(), dt_s: clock.dt_s, plans: &plans.0, models: &models.0, set: InstructionSet::detected() };
    let tables = query.contiguous_iter_mut().expect("control components use table storage");
    for (mut pilots, states, aircraft, statuses, mut controls) in tables {
        let (pilots, controls) = (pilots.bypass_change_detection(), controls.bypass_change_detection());
        match &workers.pool {
            Some(pool) if pilots.len() >= workers.parallel_threshold => pool.install(|| {
                let chunk = workers.chunk_for(pilots.len());
                let rows = (states.par_chunks(chunk), aircraft.par_chunks(chunk), statuses.par_chunks(chunk));
                (pilots.par_chunks_mut(chunk), rows, controls.par_chunks_mut(chunk))
                    .into_par_iter()
                    .for_each(|(pilots, (states, aircraft, statuses), controls)| {
                        context.slice(PilotRows { pilots, states, aircraft, statuses, controls })
                    })
            }),
            _ => context.slice(PilotRows { pilots, states, aircraft, statuses, controls }),
        }
    }
}

/// What every aircraft's controls need besides its own components.
struct PilotContext<'a> {
    time_s: f64,
    dt_s: f64,
    plans: &'a [PlanEntry],
    models: &'a [FlightModel],
    set: InstructionSet,
}

/// One contiguous run of a table's piloted aircraft.
struct PilotRows<'r> {
    pilots: &'r mut [Piloting],
    states: &'r [FlightState],
    aircraft: &'r [Aircraft],
    statuses: &'r [Status],
    controls: &'r mut [ControlInputs],
}

impl PilotContext<'_> {
    /// [`LANES`] aircraft at a time through [`PilotBatch`], the rest one by one.
    fn slice(&self, rows: PilotRows<'_>) {
        let PilotRows { pilots, states, aircraft, statuses, controls } = rows;
        let mut lanes = pilots.iter_mut().zip(states).zip(aircraft).zip(statuses).zip(controls.iter_mut()).map(
            |((((piloting, state), aircraft), status), controls)| PilotLane {
                pilot: piloting.pilot(self.plans, status),
                model: &self.models[aircraft.model.0 as usize],
                state: &state.0,
                controls: &mut controls.0,
            },
        );
        loop {
            let batch: [Option<PilotLane>; LANES] = std::array::from_fn(|_| lanes.next());
            if batch.iter().any(Option::is_none) {
                batch.into_iter().flatten().for_each(|lane| self.one(lane));
                return;
            }
            let batch = batch.map(|lane| lane.expect("checked: every lane is filled"));
            run_on(self.set, PilotBatch { time_s: self.time_s, dt_s: self.dt_s, batch });
        }
    }

    /// One aircraft: [`Pilot::command`].
    fn one(&self, lane: PilotLane<'_>) {
        if let Some(mut pilot) = lane.pilot {
            *lane.controls = pilot.command(lane.model, self.time_s, self.dt_s, lane.state);
        }
    }
}

/// One aircraft's row as the Pilots set flies it.
struct PilotLane<'a> {
    pilot: Option<Pilot<'a>>,
    model: &'a FlightModel,
    state: &'a State,
    controls: &'a mut skyfleet_model::Controls,
}

/// [`LANES`] aircraft's controls as a kernel compiled per instruction set: their altitudes'
/// terms in vector lanes (those the step's first stage computes), then
/// [`pilot::command_lanes`]. Lane by lane the bits of [`PilotContext::one`].
struct PilotBatch<'a> {
    time_s: f64,
    dt_s: f64,
    batch: [PilotLane<'a>; LANES],
}

impl LaneKernel for PilotBatch<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let PilotBatch { time_s, dt_s, mut batch } = self;
        let states: [State; LANES] = std::array::from_fn(|lane| *batch[lane].state);
        let altitudes = AltitudeTerms::for_lanes(&states.map(|state| state.altitude_m));
        let environments = batch.each_ref().map(|lane| &lane.model.environment);
        let commands = pilot::command_lanes(time_s, dt_s, batch.each_mut().map(|lane| lane.pilot.as_mut()), &environments, &states, &altitudes);
        for (lane, command) in batch.iter_mut().zip(commands) {
            if let Some(controls) = command {
                *lane.controls = controls;
            }
        }
    }
}
