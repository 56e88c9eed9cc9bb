//! Monte Carlo outcome tracking: each sample's [`OutcomeTracker`] follows its flight step by
//! step, and a [`FanRecorder`] samples altitude and airspeed of a few samples for the
//! trajectory fan. The trackers follow each chunk of samples inside the engine's Step pass,
//! right after the chunk's step: [`OutcomeTracker`] is the pass's `StepFollower` (a study's
//! fleet is `Fleet::followed_by::<OutcomeTracker>`), because a separate pass would read every
//! sample's state again from memory. The fan recorder runs in `FlightSet::Events` after
//! `collect_events` ([`MonteCarloPlugin`]).
//!
//! Every step (cheap): altitude extremes, distance flown ∫V dt (trapezoid), first times at
//! altitude, heading and airspeed targets, extremes of state variables. Every
//! `evaluate_every` steps and at the step an aircraft stops (one model evaluation G, eq 1.80):
//! load factor n = L/W, Mach number, fuel flow (integrated by the trapezoid rule for fuel
//! used) and the autopilot airspeed target in its own terms (CAS, TAS or Mach).

use bevy_ecs::prelude::*;
use smallvec::SmallVec;

use crate::pilot::autopilot::wrap_pi;
use crate::systems::events::collect_events;
use crate::systems::*;
use crate::model::airspeed::SpeedTarget;
use crate::maths::lanes::{InstructionSet, LANES, LaneKernel, run_on};
use crate::model::environment::Atmosphere;
use crate::model::{Controls, FlightModel, Physics, PhysicsLanes, State};
use crate::step::{FlightStatus, Health};

/// What a watch measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WatchKind {
    /// First time |h − value| ≤ tolerance, m.
    Altitude,
    /// First time |V − value| ≤ tolerance, m/s (true airspeed).
    Airspeed,
    /// First time |wrap(ψ − value)| ≤ tolerance, rad.
    Heading,
    /// First time the speed is within tolerance (m/s of true airspeed) of an autopilot
    /// airspeed target given as CAS, TAS, EAS or Mach (checked on evaluation steps; a CAS
    /// is inverted to its impact pressure once, when the watch is made).
    SpeedTarget(SpeedTarget),
    /// Largest value of x[index].
    Max(usize),
    /// Smallest value of x[index].
    Min(usize),
}

/// One measured quantity of a sample: a first time or an extreme.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Watch {
    pub kind: WatchKind,
    pub value: f64,
    pub tolerance: f64,
    /// Time from which a first time counts, s.
    pub after_s: f64,
    /// The outcome: time, s, or the extreme (NaN until found).
    pub result: f64,
}

impl Watch {
    /// A first-time watch.
    pub fn time_to(kind: WatchKind, value: f64, tolerance: f64, after_s: f64) -> Self {
        Watch { kind, value, tolerance, after_s, result: f64::NAN }
    }

    /// An extreme of a state variable.
    pub fn extreme(kind: WatchKind) -> Self {
        Watch { kind, value: 0.0, tolerance: 0.0, after_s: 0.0, result: f64::NAN }
    }

    #[inline(always)]
    fn update(&mut self, x: &State, time_s: f64) {
        let reached = |error: f64, watch: &Watch| watch.result.is_nan() && time_s >= watch.after_s && error.abs() <= watch.tolerance;
        match self.kind {
            WatchKind::Altitude if reached(x.altitude_m - self.value, self) => self.result = time_s,
            WatchKind::Airspeed if reached(x.airspeed_mps - self.value, self) => self.result = time_s,
            WatchKind::Heading if reached(wrap_pi(x.heading_rad - self.value), self) => self.result = time_s,
            WatchKind::Max(index) => self.result = self.result.max(x.to_array()[index]),
            WatchKind::Min(index) => self.result = self.result.min(x.to_array()[index]),
            _ => {}
        }
    }
}

/// Watches a tracker holds without a heap allocation: the three autopilot targets and one
/// declared outcome.
pub const INLINE_WATCHES: usize = 4;

/// A sample's outcomes so far (SI units, radians).
#[derive(Component, Clone, Debug, PartialEq)]
pub struct OutcomeTracker {
    pub min_altitude_m: f64,
    pub max_altitude_m: f64,
    /// n = L/(m g) extremes on evaluation steps.
    pub max_load_factor: f64,
    pub min_load_factor: f64,
    pub max_mach: f64,
    pub fuel_used_kg: f64,
    pub distance_m: f64,
    /// The sample's watches, inline up to [`INLINE_WATCHES`].
    pub watches: SmallVec<[Watch; INLINE_WATCHES]>,
    last_time_s: f64,
    last_airspeed_mps: f64,
    last_fuel_flow_kgps: f64,
    last_evaluated_s: f64,
    done: bool,
}

impl OutcomeTracker {
    /// A tracker started at the initial state x0 with u0 at t = 0.
    pub fn new(model: &FlightModel, x: &State, u: &Controls, watches: Vec<Watch>) -> Self {
        let mut tracker = OutcomeTracker {
            min_altitude_m: x.altitude_m,
            max_altitude_m: x.altitude_m,
            max_load_factor: f64::NAN,
            min_load_factor: f64::NAN,
            max_mach: f64::NAN,
            fuel_used_kg: 0.0,
            distance_m: 0.0,
            watches: watches.into_iter().collect(),
            last_time_s: 0.0,
            last_airspeed_mps: x.airspeed_mps,
            last_fuel_flow_kgps: f64::NAN,
            last_evaluated_s: 0.0,
            done: false,
        };
        tracker.watches.iter_mut().for_each(|w| w.update(x, 0.0));
        tracker.evaluate(model, x, u, 0.0);
        tracker
    }

    /// Follows one step: the state after it (`x`), the controls held during it, its health.
    pub fn update(&mut self, model: &FlightModel, x: &State, u: &Controls, health: &Health, step_end_s: f64, evaluate: bool) {
        if let Some(time_s) = self.follow_step(x, health, step_end_s, evaluate) {
            self.evaluate(model, x, u, time_s);
        }
    }

    /// The every-step part of [`Self::update`]; returns the time of the model evaluation
    /// the step calls for (an evaluation step, or the step the aircraft stopped), if any.
    fn follow_step(&mut self, x: &State, health: &Health, step_end_s: f64, evaluate: bool) -> Option<f64> {
        if self.done {
            return None;
        }
        let stopped = health.status != FlightStatus::Flying;
        let time_s = if stopped { health.status_time_s.min(step_end_s) } else { step_end_s };
        self.distance_m += 0.5 * (self.last_airspeed_mps + x.airspeed_mps) * (time_s - self.last_time_s);
        self.last_time_s = time_s;
        self.last_airspeed_mps = x.airspeed_mps;
        self.min_altitude_m = self.min_altitude_m.min(x.altitude_m);
        self.max_altitude_m = self.max_altitude_m.max(x.altitude_m);
        self.watches.iter_mut().for_each(|w| w.update(x, time_s));
        self.done = stopped;
        (evaluate || stopped).then_some(time_s)
    }

    /// One model evaluation.
    fn evaluate(&mut self, model: &FlightModel, x: &State, u: &Controls, time_s: f64) {
        self.record(x, &Evaluated::of(model, &model.physics(x, u)), time_s);
    }

    /// Takes in one model evaluation G at x: load factor, Mach, fuel flow and the airspeed
    /// target.
    fn record(&mut self, x: &State, evaluated: &Evaluated, time_s: f64) {
        let load_factor = evaluated.load_factor;
        self.max_load_factor = self.max_load_factor.max(load_factor);
        self.min_load_factor = self.min_load_factor.min(load_factor);
        self.max_mach = self.max_mach.max(evaluated.mach);
        let fuel_flow = evaluated.fuel_flow_kgps;
        if self.last_fuel_flow_kgps.is_finite() {
            self.fuel_used_kg += 0.5 * (self.last_fuel_flow_kgps + fuel_flow) * (time_s - self.last_evaluated_s);
        }
        self.last_fuel_flow_kgps = fuel_flow;
        self.last_evaluated_s = time_s;
        for watch in &mut self.watches {
            if let WatchKind::SpeedTarget(speed) = watch.kind
                && watch.result.is_nan()
                && time_s >= watch.after_s
            {
                let target = speed.true_airspeed_mps(&evaluated.atmosphere);
                if (x.airspeed_mps - target).abs() <= watch.tolerance {
                    watch.result = time_s;
                }
            }
        }
    }
}

/// How often trackers evaluate the model.
#[derive(Resource, Clone, Copy, Debug)]
pub struct TrackerSettings {
    pub evaluate_every: u64,
}

impl Default for TrackerSettings {
    fn default() -> Self {
        TrackerSettings { evaluate_every: 1 }
    }
}

/// One step as the trackers see it: when it ends, and whether it is an evaluation step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingStep {
    pub step_end_s: f64,
    pub evaluate: bool,
}

impl TrackingStep {
    /// The step the clock is about to take.
    pub fn at(clock: &SimClock, settings: &TrackerSettings) -> Self {
        let step = clock.step_index + 1;
        TrackingStep { step_end_s: step as f64 * clock.dt_s, evaluate: step.is_multiple_of(settings.evaluate_every.max(1)) }
    }

    /// Updates the trackers of a run of samples after their step, [`LANES`] at a time so
    /// that an evaluation step computes the eight model evaluations' terms in vector lanes.
    /// Every tracker ends with the bits [`OutcomeTracker::update`] gives it.
    pub fn follow(&self, rows: &SteppedRows<'_>, trackers: &mut [OutcomeTracker]) {
        let set = InstructionSet::detected();
        for (batch, trackers) in trackers.chunks_mut(LANES).enumerate() {
            let first = batch * LANES;
            let mut evaluations = [None; LANES];
            for (lane, tracker) in trackers.iter_mut().enumerate() {
                let (state, health) = (&rows.states[first + lane].0, &rows.statuses[first + lane].health);
                evaluations[lane] = tracker.follow_step(state, health, self.step_end_s, self.evaluate);
            }
            let due = evaluations.iter().enumerate().filter_map(|(lane, time)| Some((lane, (*time)?)));
            if trackers.len() < LANES {
                for (lane, time_s) in due {
                    trackers[lane].evaluate(rows.model(first + lane), rows.state(first + lane), rows.controls(first + lane), time_s);
                }
            } else if evaluations.iter().any(Option::is_some) {
                let evaluated = run_on(set, evaluation_lanes(rows, batch, first));
                for (lane, time_s) in due {
                    trackers[lane].record(rows.state(first + lane), &evaluated[lane], time_s);
                }
            }
        }
    }
}

impl StepFollower for OutcomeTracker {
    type Settings = TrackerSettings;

    fn follow(clock: &SimClock, settings: &TrackerSettings, rows: &SteppedRows<'_>, trackers: &mut [Self]) {
        TrackingStep::at(clock, settings).follow(rows, trackers);
    }
}

/// What a tracker reads of one model evaluation G (eq 1.80).
#[derive(Clone, Copy, Debug)]
struct Evaluated {
    /// n = L / (m g).
    load_factor: f64,
    mach: f64,
    fuel_flow_kgps: f64,
    /// The air at x, for an airspeed target given as CAS or Mach.
    atmosphere: Atmosphere,
}

impl Evaluated {
    /// From G's outputs (in lanes: lane `lane` of each), n for an aircraft of `model`.
    fn new(model: &FlightModel, lift_n: f64, gravity_mps2: f64, mach: f64, fuel_flow_kgps: f64, atmosphere: Atmosphere) -> Self {
        Evaluated { load_factor: lift_n / (model.motion.mass_kg * gravity_mps2), mach, fuel_flow_kgps, atmosphere }
    }

    fn of(model: &FlightModel, physics: &Physics) -> Self {
        let outputs = &physics.outputs;
        let environment = &outputs.environment;
        Self::new(model, outputs.aero.lift_n, environment.gravity_mps2, outputs.mach, outputs.propulsion.fuel_flow_total_kgps, environment.atmosphere)
    }
}

/// The model evaluations of rows `first..first + LANES` (batch `batch` of the rows), with
/// the constants the step kept for their batch if it did (a dispersed study's samples each
/// fly their own model).
fn evaluation_lanes<'a>(rows: &'a SteppedRows<'_>, batch: usize, first: usize) -> EvaluationLanes<'a> {
    let models: [&FlightModel; LANES] = std::array::from_fn(|lane| rows.model(first + lane));
    EvaluationLanes(PhysicsLanes {
        kept: rows.kept.get(batch).and_then(|slot| slot.kept(models)),
        models,
        states: std::array::from_fn(|lane| rows.state(first + lane)),
        controls: std::array::from_fn(|lane| rows.controls(first + lane)),
    })
}

/// [`PhysicsLanes`] taking out of the lanes only what the trackers read (copying 16 whole
/// `Physics` out was a few percent of a study); lane by lane bit-identical to
/// [`Evaluated::of`] of [`FlightModel::physics`].
struct EvaluationLanes<'a>(PhysicsLanes<'a>);

impl LaneKernel for EvaluationLanes<'_> {
    type Output = [Evaluated; LANES];
    #[inline(always)]
    fn run(self) -> [Evaluated; LANES] {
        let lanes = &self.0;
        let Some(physics) = lanes.in_lanes() else {
            return std::array::from_fn(|lane| Evaluated::of(lanes.models[lane], &lanes.one(lane)));
        };
        let outputs = &physics.outputs;
        let environment = &outputs.environment;
        std::array::from_fn(|lane| {
            let (lift_n, gravity_mps2) = (outputs.aero.lift_n.lane(lane), environment.gravity_mps2.lane(lane));
            let (mach, fuel_flow_kgps) = (outputs.mach.lane(lane), outputs.propulsion.fuel_flow_total_kgps.lane(lane));
            Evaluated::new(lanes.models[lane], lift_n, gravity_mps2, mach, fuel_flow_kgps, environment.atmosphere.lane(lane))
        })
    }
}

/// Altitude and airspeed of a few samples over time, for the trajectory fan.
#[derive(Resource, Clone, Debug, Default)]
pub struct FanRecorder {
    pub every_steps: u64,
    pub entities: Vec<Entity>,
    pub times_s: Vec<f64>,
    /// Row-major [time][slot].
    pub altitude_m: Vec<f32>,
    pub airspeed_mps: Vec<f32>,
}

/// Samples the fan's aircraft at the end of every `every_steps`-th step.
pub fn record_fan(clock: Res<SimClock>, mut fan: ResMut<FanRecorder>, query: Query<&FlightState>) {
    let step = clock.step_index + 1;
    if fan.every_steps == 0 || fan.entities.is_empty() || !step.is_multiple_of(fan.every_steps) {
        return;
    }
    let fan = &mut *fan;
    fan.times_s.push(step as f64 * clock.dt_s);
    for entity in &fan.entities {
        let state = query.get(*entity).map(|s| s.0).unwrap_or_default();
        fan.altitude_m.push(state.altitude_m as f32);
        fan.airspeed_mps.push(state.airspeed_mps as f32);
    }
}

/// Monte Carlo as an engine plugin: the trackers' settings and the fan recorder with its
/// system (the trackers themselves follow the Step pass: `Fleet::followed_by`).
pub struct MonteCarloPlugin {
    pub trackers: TrackerSettings,
    pub fan: FanRecorder,
}

impl FleetPlugin for MonteCarloPlugin {
    const NAME: &'static str = "Monte Carlo trackers";

    fn build(self, world: &mut World, schedule: &mut Schedule) {
        world.insert_resource(self.trackers);
        world.insert_resource(self.fan);
        schedule.add_systems(record_fan.in_set(FlightSet::Events).after(collect_events));
    }
}
