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
    /// Largest value of x\[index\].
    Max(usize),
    /// Smallest value of x\[index\].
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

    /// Takes in the state at `time_s` (every step). Returns whether a later step can still
    /// change the watch: an extreme always can; a first time until it is found, and never
    /// without a target (NaN: |x − NaN| ≤ tolerance never holds); an airspeed-target time
    /// never here (it is checked on evaluation steps: [`Self::record_speed_target`]).
    #[inline(always)]
    fn update(&mut self, x: &State, time_s: f64) -> bool {
        let error = match self.kind {
            WatchKind::Altitude => Probed::Altitude.error(x, self.value),
            WatchKind::Airspeed => Probed::Airspeed.error(x, self.value),
            WatchKind::Heading => Probed::Heading.error(x, self.value),
            WatchKind::Max(index) => {
                self.result = self.result.max(x.to_array()[index]);
                return true;
            }
            WatchKind::Min(index) => {
                self.result = self.result.min(x.to_array()[index]);
                return true;
            }
            WatchKind::SpeedTarget(_) => return false,
        };
        if self.result.is_nan() && Probed::reached(time_s, self.after_s, || error, self.tolerance) {
            self.result = time_s;
        }
        self.result.is_nan() && !self.value.is_nan()
    }

    /// Takes in an evaluation of the model at `time_s` (an airspeed target needs the air).
    /// Returns whether a later evaluation can still change the watch (only an airspeed
    /// target's time not yet found can).
    fn record_speed_target(&mut self, x: &State, atmosphere: &Atmosphere, time_s: f64) -> bool {
        let WatchKind::SpeedTarget(speed) = self.kind else {
            return false;
        };
        if self.result.is_nan() && time_s >= self.after_s {
            let target = speed.true_airspeed_mps(atmosphere);
            if (x.airspeed_mps - target).abs() <= self.tolerance {
                self.result = time_s;
            }
        }
        self.result.is_nan()
    }
}

/// Watches a tracker still updates, a bit per watch (watch i: bit i), for the first
/// [`MASKED_WATCHES`]; any further watches are updated at every step or evaluation.
type OpenWatches = u32;
const MASKED_WATCHES: usize = OpenWatches::BITS as usize;

/// The indices of the set bits of `bits`, lowest first.
fn set_bits(mut bits: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        let index = bits.trailing_zeros() as usize;
        bits &= bits.wrapping_sub(1);
        (index < 32).then_some(index)
    })
}

/// How many open first-time watches a tracker tests from its first two cache lines
/// ([`Probe`]): a study's altitude target and one declared first time; any others it tests
/// through [`OutcomeTracker::watches`].
const PROBES: usize = 2;

/// What a step tests of an open first-time watch (altitude, airspeed or heading), kept
/// beside the tracker's every-step fields, so that a step does not read the watch itself
/// until it finds it: the watch's test, and its index in the tracker's watches (below
/// [`MASKED_WATCHES`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Probe {
    value: f64,
    tolerance: f64,
    after_s: f64,
    probed: Probed,
    watch: u8,
}

/// The quantity a first-time watch compares with its value.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(u8)]
enum Probed {
    Altitude,
    Airspeed,
    Heading,
}

impl Probed {
    fn of(kind: WatchKind) -> Option<Self> {
        match kind {
            WatchKind::Altitude => Some(Probed::Altitude),
            WatchKind::Airspeed => Some(Probed::Airspeed),
            WatchKind::Heading => Some(Probed::Heading),
            _ => None,
        }
    }

    /// The test of a first-time watch (or its [`Probe`]) at `time_s`: at or after its start,
    /// with its error within its tolerance (the error worked out only after the start).
    #[inline(always)]
    fn reached(time_s: f64, after_s: f64, error: impl FnOnce() -> f64, tolerance: f64) -> bool {
        time_s >= after_s && error().abs() <= tolerance
    }

    /// The error a first-time watch (or its [`Probe`]) tests for this quantity.
    #[inline(always)]
    fn error(self, x: &State, value: f64) -> f64 {
        match self {
            Probed::Altitude => x.altitude_m - value,
            Probed::Airspeed => x.airspeed_mps - value,
            Probed::Heading => wrap_pi(x.heading_rad - value),
        }
    }
}

/// A sample's outcomes so far (SI units, radians).
///
/// Laid out for the step, in three cache lines: what every step reads and writes comes
/// first, in the first two, the open first-time watches as probes included; then what
/// only evaluation steps touch. The watches themselves are on the heap, read when a probe
/// finds its time, for extremes, and for first times beyond the probes. A study's trackers
/// are a column as long as its fleet, streamed at every step beside the fleet's state. With
/// the watches inline a tracker took five cache lines, all of them read at every step, and
/// the study ran slower in 12 of 18 rounds (docs/montecarlo.md, "Throughput").
#[derive(Component, Clone, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct OutcomeTracker {
    pub min_altitude_m: f64,
    pub max_altitude_m: f64,
    pub distance_m: f64,
    last_time_s: f64,
    last_airspeed_mps: f64,
    /// Which watches a step still updates through [`Self::watches`] (extremes, and first
    /// times not yet found that have no probe): a found one is neither read nor tested
    /// again.
    open_every_step: OpenWatches,
    done: bool,
    /// Which probes are live (bit i: probe i).
    live_probes: u8,
    probes: [Probe; PROBES],
    /// The sample's watches: the three autopilot targets, then the declared outcomes.
    pub watches: Box<[Watch]>,
    /// n = L/(m g) extremes on evaluation steps.
    pub max_load_factor: f64,
    pub min_load_factor: f64,
    pub max_mach: f64,
    pub fuel_used_kg: f64,
    last_fuel_flow_kgps: f64,
    last_evaluated_s: f64,
    /// Which watches an evaluation still tests (airspeed-target times not yet found).
    open_on_evaluation: OpenWatches,
}

const _: () = assert!(LANES <= 32, "a batch's due evaluations are a u32 bit mask");
// A step reads the first two cache lines of a tracker (and only its open watches beyond them).
const _: () = assert!(std::mem::offset_of!(OutcomeTracker, probes) + std::mem::size_of::<[Probe; PROBES]>() <= 128);
const _: () = assert!(std::mem::size_of::<OutcomeTracker>() == 192);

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
            watches: watches.into_boxed_slice(),
            open_every_step: 0,
            live_probes: 0,
            probes: [Probe { value: f64::NAN, tolerance: f64::NAN, after_s: f64::NAN, probed: Probed::Altitude, watch: 0 }; PROBES],
            open_on_evaluation: 0,
            last_time_s: 0.0,
            last_airspeed_mps: x.airspeed_mps,
            last_fuel_flow_kgps: f64::NAN,
            last_evaluated_s: 0.0,
            done: false,
        };
        for index in 0..tracker.watches.len() {
            let every_step = tracker.watches[index].update(x, 0.0);
            let on_evaluation = matches!(tracker.watches[index].kind, WatchKind::SpeedTarget(_));
            if index < MASKED_WATCHES && !(every_step && tracker.probe(index)) {
                tracker.open_every_step |= OpenWatches::from(every_step) << index;
                tracker.open_on_evaluation |= OpenWatches::from(on_evaluation) << index;
            }
        }
        tracker.evaluate(model, x, u, 0.0);
        tracker
    }

    /// Gives open watch `index` (below [`MASKED_WATCHES`]) a free probe, if it is a first
    /// time and a probe is free.
    fn probe(&mut self, index: usize) -> bool {
        let watch = &self.watches[index];
        let free = self.live_probes.trailing_ones() as usize;
        let Some(probed) = Probed::of(watch.kind).filter(|_| free < PROBES) else {
            return false;
        };
        self.probes[free] = Probe { value: watch.value, tolerance: watch.tolerance, after_s: watch.after_s, probed, watch: index as u8 };
        self.live_probes |= 1 << free;
        true
    }

    /// Follows one step: the state after it (`x`), the controls held during it, its health.
    pub fn update(&mut self, model: &FlightModel, x: &State, u: &Controls, health: &Health, step_end_s: f64, evaluate: bool) {
        if self.follow_step(x, health, step_end_s, evaluate) {
            self.evaluate(model, x, u, self.last_time_s);
        }
    }

    /// The every-step part of [`Self::update`]; returns whether the step calls for a model
    /// evaluation (an evaluation step, or the step the aircraft stopped), which is then at
    /// `self.last_time_s`.
    #[inline(always)]
    fn follow_step(&mut self, x: &State, health: &Health, step_end_s: f64, evaluate: bool) -> bool {
        if self.done {
            return false;
        }
        let stopped = health.status != FlightStatus::Flying;
        let time_s = if stopped { health.status_time_s.min(step_end_s) } else { step_end_s };
        self.distance_m += 0.5 * (self.last_airspeed_mps + x.airspeed_mps) * (time_s - self.last_time_s);
        self.last_time_s = time_s;
        self.last_airspeed_mps = x.airspeed_mps;
        self.min_altitude_m = self.min_altitude_m.min(x.altitude_m);
        self.max_altitude_m = self.max_altitude_m.max(x.altitude_m);
        if self.live_probes != 0 {
            self.test_probes(x, time_s);
        }
        if self.open_every_step != 0 {
            self.update_open_watches(x, time_s);
        }
        if self.watches.len() > MASKED_WATCHES {
            self.watches[MASKED_WATCHES..].iter_mut().for_each(|w| _ = w.update(x, time_s));
        }
        self.done = stopped;
        evaluate || stopped
    }

    /// [`Watch::update`] of the probed watches, from their probes: a found one writes its
    /// watch's time and its probe dies.
    #[inline(always)]
    fn test_probes(&mut self, x: &State, time_s: f64) {
        for (index, probe) in self.probes.iter().enumerate() {
            if self.live_probes & (1 << index) != 0 && Probed::reached(time_s, probe.after_s, || probe.probed.error(x, probe.value), probe.tolerance) {
                self.watches[usize::from(probe.watch)].result = time_s;
                self.live_probes &= !(1 << index);
            }
        }
    }

    /// [`Watch::update`] of the open watches; the ones that can no longer change leave
    /// the set.
    #[inline(always)]
    fn update_open_watches(&mut self, x: &State, time_s: f64) {
        for index in set_bits(self.open_every_step) {
            if !self.watches[index].update(x, time_s) {
                self.open_every_step &= !(1 << index);
            }
        }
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
        for index in set_bits(self.open_on_evaluation) {
            if !self.watches[index].record_speed_target(x, &evaluated.atmosphere, time_s) {
                self.open_on_evaluation &= !(1 << index);
            }
        }
        if self.watches.len() > MASKED_WATCHES {
            self.watches[MASKED_WATCHES..].iter_mut().for_each(|w| _ = w.record_speed_target(x, &evaluated.atmosphere, time_s));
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
            let due = self.follow_batch(trackers, &rows.states[first..], &rows.statuses[first..]);
            if due != 0 {
                evaluate_due(set, rows, batch, trackers, due);
            }
        }
    }

    /// The every-step part for one batch of trackers (`states[i]` and `statuses[i]` are
    /// tracker i's); returns the lanes whose model evaluation is due, a bit per lane.
    #[inline(always)]
    fn follow_batch(&self, trackers: &mut [OutcomeTracker], states: &[FlightState], statuses: &[Status]) -> u32 {
        let mut due = 0;
        for (lane, ((tracker, state), status)) in trackers.iter_mut().zip(states).zip(statuses).enumerate() {
            due |= u32::from(tracker.follow_step(&state.0, &status.health, self.step_end_s, self.evaluate)) << lane;
        }
        due
    }
}

/// The model evaluations due in one batch of trackers (`due`: a bit per lane), at each
/// tracker's last time: in vector lanes for a whole batch. Out of line, so that the
/// every-step loop keeps its registers.
#[inline(never)]
fn evaluate_due(set: InstructionSet, rows: &SteppedRows<'_>, batch: usize, trackers: &mut [OutcomeTracker], due: u32) {
    let first = batch * LANES;
    if trackers.len() < LANES {
        for lane in set_bits(due) {
            let tracker = &mut trackers[lane];
            tracker.evaluate(rows.model(first + lane), rows.state(first + lane), rows.controls(first + lane), tracker.last_time_s);
        }
    } else {
        let evaluated = run_on(set, evaluation_lanes(rows, batch, first));
        for lane in set_bits(due) {
            let tracker = &mut trackers[lane];
            tracker.record(rows.state(first + lane), &evaluated[lane], tracker.last_time_s);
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
    /// Row-major \[time\]\[slot\].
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
