//! `Fleet`: a `World` of aircraft entities with the fleet schedule, the engine's public face,
//! and [`FleetPlugin`], how recording and Monte Carlo extend it.

use std::sync::Arc;

use bevy_ecs::bundle::NoBundleEffect;
use bevy_ecs::prelude::*;

use crate::components::*;
use crate::pilots::{ControlPlans, Piloting};
use crate::events::{EventCounts, EventLog, FleetEvent};
use crate::schedule::build_schedule;
use crate::step_pass::{NoFollower, StepFollower};
use skyfleet_model::pilot::PlanEntry;
use skyfleet_model::integrator::Integrator;
use skyfleet_model::{Controls, FlightModel, State};
use skyfleet_model::step::Health;

/// How a fleet steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FleetConfig {
    /// Fixed step, s.
    pub dt_s: f64,
    pub integrator: Integrator,
    /// Worker threads for the fleet (1: everything on the calling thread).
    pub threads: usize,
    /// Observe the outputs every this many steps (0: never).
    pub observe_every: u64,
    /// Observation also computes the Aerodynamics block's outputs (true by default). A
    /// recorder, whose topics read the environment and propulsion outputs only, turns it
    /// off: its aircraft then carry no `AeroOut` and [`Observation::aero`] is `None`.
    pub observe_aerodynamics: bool,
    /// Fewest aircraft in a table for which stepping goes parallel (128 by default: a
    /// 200-sample study already spreads over the workers, in tasks of whole lane batches).
    pub parallel_threshold: usize,
    /// Aircraft per parallel task.
    pub chunk_size: usize,
}

impl Default for FleetConfig {
    fn default() -> Self {
        FleetConfig {
            dt_s: 0.01,
            integrator: Integrator::Rk4,
            threads: 1,
            observe_every: 0,
            observe_aerodynamics: true,
            parallel_threshold: 128,
            chunk_size: 512,
        }
    }
}

/// Why a fleet could not be built.
#[derive(Debug, thiserror::Error)]
pub enum FleetError {
    #[error("dt = {0} s must be finite and in (0, 1] s")]
    BadStep(f64),
    #[error("threads = {0} must be at least 1")]
    BadThreads(usize),
    #[error("cannot start {threads} worker threads: {reason}")]
    Pool { threads: usize, reason: String },
    #[error("the fleet schedule is not well ordered: {0}")]
    Schedule(String),
    #[error("the fleet schedule with the {plugin}: {message}")]
    Plugin { plugin: &'static str, message: String },
}

/// An extension of the engine (recording, Monte Carlo): it inserts its resources and adds
/// its systems to the fleet's sets ([`crate::FlightSet`]); [`Fleet::add_plugin`] then checks
/// that the schedule still builds, every order declared.
pub trait FleetPlugin {
    /// What the plugin is, for errors ("recorder").
    const NAME: &'static str;
    /// Inserts the plugin's resources into `world` and its systems into `schedule`.
    fn build(self, world: &mut World, schedule: &mut Schedule);
}

/// A fleet of aircraft entities and the schedule that steps them.
pub struct Fleet {
    world: World,
    schedule: Schedule,
    /// The workers of the fleet's `WorkerPool` resource (the same pool), which the ticks run on.
    pool: Option<Arc<rayon::ThreadPool>>,
    next_id: u32,
}

/// One aircraft's observed outputs (the last observation tick), for reports and recorders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    pub aircraft: AircraftId,
    pub state: State,
    pub controls: Controls,
    pub health: Health,
    pub environment: EnvironmentOut,
    pub propulsion: PropulsionOut,
    /// `None` for a fleet that does not observe the Aerodynamics block.
    pub aero: Option<AeroOut>,
}

impl Fleet {
    /// An empty fleet; fails on a bad config or an ambiguous schedule.
    pub fn new(config: FleetConfig) -> Result<Self, FleetError> {
        Self::followed_by::<NoFollower>(config)
    }

    /// An empty fleet whose Step pass has the `F` of each aircraft that carries one follow
    /// its step (Monte Carlo's outcome trackers).
    pub fn followed_by<F: StepFollower>(config: FleetConfig) -> Result<Self, FleetError> {
        if !(config.dt_s > 0.0 && config.dt_s <= 1.0) {
            return Err(FleetError::BadStep(config.dt_s));
        }
        if config.threads == 0 {
            return Err(FleetError::BadThreads(config.threads));
        }
        let mut world = World::new();
        world.insert_resource(SimClock {
            step_index: 0,
            dt_s: config.dt_s,
            integrator: config.integrator,
            observe_every: config.observe_every,
            observe_aerodynamics: config.observe_aerodynamics,
        });
        let workers = worker_pool(&config)?;
        let pool = workers.pool.clone();
        world.insert_resource(workers);
        world.init_resource::<ModelTable>();
        world.init_resource::<ControlPlans>();
        world.init_resource::<EventLog>();
        world.init_resource::<PendingChanges>();
        world.init_resource::<crate::step_pass::KeptLanes>();
        let mut schedule = build_schedule::<F>();
        schedule.initialize(&mut world).map_err(|error| FleetError::Schedule(error.to_string(schedule.graph(), &world)))?;
        Ok(Fleet { world, schedule, pool, next_id: 0 })
    }

    /// Adds an aircraft model; returns the reference aircraft spawn with.
    pub fn add_model(&mut self, model: FlightModel) -> ModelRef {
        let mut table = self.world.resource_mut::<ModelTable>();
        table.0.push(model);
        ModelRef((table.0.len() - 1) as u32)
    }

    /// Adds a control plan; aircraft spawned with it are flown by it.
    pub fn add_plan(&mut self, entry: PlanEntry) -> u32 {
        let mut plans = self.world.resource_mut::<ControlPlans>();
        plans.0.push(entry);
        (plans.0.len() - 1) as u32
    }

    /// Spawns aircraft (model, initial state, initial controls) that hold their controls;
    /// ids follow spawn order.
    pub fn spawn(&mut self, aircraft: impl IntoIterator<Item = (ModelRef, State, Controls)>) -> Vec<AircraftId> {
        self.spawn_planned(aircraft.into_iter().map(|(model, state, controls)| (model, state, controls, None)))
    }

    /// Spawns aircraft, each optionally flown by a plan (from [`Fleet::add_plan`]).
    /// Output components are attached only when the fleet observes its outputs: what nobody
    /// reads costs no memory.
    pub fn spawn_planned(&mut self, aircraft: impl IntoIterator<Item = (ModelRef, State, Controls, Option<u32>)>) -> Vec<AircraftId> {
        let first = self.next_id;
        let clock = *self.world.resource::<SimClock>();
        let observed = (clock.observe_every != 0).then_some(clock.observe_aerodynamics);
        let mut rows: Vec<_> = aircraft.into_iter().collect();
        let count = rows.len() as u32;
        let (planned, held): (Vec<_>, Vec<_>) =
            rows.drain(..).enumerate().map(|(offset, row)| (first + offset as u32, row)).partition(|(_, row)| row.3.is_some());
        match observed {
            Some(true) => spawn_rows(&mut self.world, held, planned, || (output_bundle(), AeroOut::default())),
            Some(false) => spawn_rows(&mut self.world, held, planned, output_bundle),
            None => spawn_rows(&mut self.world, held, planned, || ()),
        }
        self.next_id += count;
        (first..first + count).map(AircraftId).collect()
    }

    /// Runs one tick of the schedule (t_k → t_k + dt).
    pub fn step(&mut self) {
        self.run(1);
    }

    /// Runs `steps` ticks. With a pool, on one of its workers (the calling thread waits):
    /// the systems' parallel parts then fork inside the pool, instead of each waking the
    /// pool from outside and sleeping until it is done (a futex round trip per parallel
    /// system per tick, which a profile put at a tenth of a 1000-aircraft run's samples).
    pub fn run(&mut self, steps: u64) {
        self.run_while(steps, |_| true);
    }

    /// Runs up to `steps` ticks as [`Self::run`] does, asking `keep_going(ticks done)` before
    /// each (on the worker that runs the ticks); returns the ticks run.
    pub fn run_while(&mut self, steps: u64, mut keep_going: impl FnMut(u64) -> bool + Send) -> u64 {
        let Fleet { world, schedule, pool, .. } = self;
        let mut ticks = || {
            let mut done = 0;
            while done < steps && keep_going(done) {
                schedule.run(world);
                done += 1;
            }
            done
        };
        match pool {
            Some(pool) => pool.install(ticks),
            None => ticks(),
        }
    }

    /// Simulated time at the start of the next tick, s.
    pub fn time_s(&self) -> f64 {
        self.world.resource::<SimClock>().time_s()
    }

    /// Number of aircraft.
    pub fn len(&self) -> usize {
        self.next_id as usize
    }

    pub fn is_empty(&self) -> bool {
        self.next_id == 0
    }

    /// Every aircraft's current state and health, in id order.
    pub fn states(&mut self) -> Vec<(AircraftId, State, Health)> {
        let mut query = self.world.query::<(&Aircraft, &FlightState, &Status)>();
        let mut rows: Vec<_> =
            query.iter(&self.world).map(|(aircraft, state, status)| (aircraft.id, state.0, status.health)).collect();
        rows.sort_by_key(|row| row.0);
        rows
    }

    /// The current state and health of the given aircraft, in the order given (unknown ids
    /// are skipped).
    pub fn states_of(&mut self, ids: &[u32]) -> Vec<(AircraftId, State, Health)> {
        let mut query = self.world.query::<(&Aircraft, &FlightState, &Status)>();
        let mut found: Vec<_> = query
            .iter(&self.world)
            .filter(|(aircraft, _, _)| ids.contains(&aircraft.id.0))
            .map(|(aircraft, state, status)| (aircraft.id, state.0, status.health))
            .collect();
        found.sort_by_key(|row| ids.iter().position(|id| *id == row.0.0));
        found
    }

    /// Every aircraft's outputs at the last observation tick, in id order.
    pub fn observations(&mut self) -> Vec<Observation> {
        let mut query =
            self.world.query::<(&Aircraft, &MotionOutputs, &ControlInputs, &Status, &EnvironmentOut, &PropulsionOut, Option<&AeroOut>)>();
        let mut rows: Vec<Observation> = query
            .iter(&self.world)
            .map(|(aircraft, motion, controls, status, environment, propulsion, aero)| Observation {
                aircraft: aircraft.id,
                state: motion.0,
                controls: controls.0,
                health: status.health,
                environment: *environment,
                propulsion: *propulsion,
                aero: aero.copied(),
            })
            .collect();
        rows.sort_by_key(|row| row.aircraft);
        rows
    }

    /// The event log so far.
    pub fn events(&self) -> &[FleetEvent] {
        &self.world.resource::<EventLog>().events
    }

    /// Event counts with up to `first` aircraft ids per kind.
    pub fn event_counts(&self, first: usize) -> EventCounts {
        EventCounts::from_log(self.events(), first)
    }

    /// Adds a plugin's resources and systems; fails if the schedule then has an undeclared
    /// order (the plugin's systems are removed again only by dropping the fleet).
    pub fn add_plugin<P: FleetPlugin>(&mut self, plugin: P) -> Result<(), FleetError> {
        plugin.build(&mut self.world, &mut self.schedule);
        let Fleet { world, schedule, .. } = self;
        let built = schedule.initialize(world).map_err(|error| error.to_string(schedule.graph(), world));
        built.map(|_| ()).map_err(|message| FleetError::Plugin { plugin: P::NAME, message })
    }

    /// The world, for plugins, reports and tests that read or extend the fleet.
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }
}

fn worker_pool(config: &FleetConfig) -> Result<WorkerPool, FleetError> {
    let pool = if config.threads > 1 {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(config.threads)
            .thread_name(|index| format!("skyfleet-worker-{index}"))
            .build()
            .map_err(|error| FleetError::Pool { threads: config.threads, reason: error.to_string() })?;
        Some(Arc::new(pool))
    } else {
        None
    };
    Ok(WorkerPool { pool, parallel_threshold: config.parallel_threshold, chunk_size: config.chunk_size.max(1) })
}

/// One aircraft to spawn: its id and (model, x, u, plan).
type SpawnRow = (u32, (ModelRef, State, Controls, Option<u32>));

/// Spawns `held` and `planned` (with their `Piloting`) aircraft, each with [`hot_bundle`]
/// and `extra()`: the output components the fleet observes, or `()`.
fn spawn_rows<B: Bundle<Effect: NoBundleEffect>>(world: &mut World, held: Vec<SpawnRow>, planned: Vec<SpawnRow>, extra: impl Fn() -> B) {
    let hot = |(id, (model, state, controls, _)): SpawnRow| hot_bundle(id, model, state, controls);
    let pilot = |plan: Option<u32>| Piloting { plan: plan.unwrap_or_default(), ..Piloting::default() };
    world.spawn_batch(held.into_iter().map(|row| (hot(row), extra())));
    world.spawn_batch(planned.into_iter().map(|row| (pilot(row.1.3), hot(row), extra())));
}

/// The components every step reads and writes.
fn hot_bundle(id: u32, model: ModelRef, state: State, controls: Controls) -> (Aircraft, FlightState, ControlInputs, Status) {
    (Aircraft { id: AircraftId(id), model }, FlightState(state), ControlInputs(controls), Status::default())
}

/// The block output components but `AeroOut` (see [`FleetConfig::observe_aerodynamics`]),
/// filled on the first observation tick.
fn output_bundle() -> (MotionOutputs, EnvironmentOut, PropulsionOut) {
    let propulsion = skyfleet_model::propulsion::PropulsionOutputs { thrust_total_n: 0.0, fuel_flow_total_kgps: 0.0 };
    (MotionOutputs::default(), EnvironmentOut::default(), PropulsionOut(propulsion))
}
