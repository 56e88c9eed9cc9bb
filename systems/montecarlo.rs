//! Monte Carlo outcome tracking: each sample's [`OutcomeTracker`] follows its flight step by
//! step (after the events set has seen the step), and a [`FanRecorder`] samples altitude and
//! airspeed of a few samples for the trajectory fan. Both run in `FlightSet::Events` after
//! `collect_events` (which writes the `Status` they read).
//!
//! Every step (cheap): altitude extremes, distance flown ∫V dt (trapezoid), first times at
//! altitude, heading and airspeed targets, extremes of state variables. Every
//! `evaluate_every` steps and at the step an aircraft stops (one model evaluation G, eq 1.80):
//! load factor n = L/W, Mach number, fuel flow (integrated by the trapezoid rule for fuel
//! used) and the autopilot airspeed target in its own terms (CAS, TAS or Mach).

use bevy_ecs::prelude::*;
use rayon::prelude::*;

use super::components::*;
use super::events::collect_events;
use super::fleet::Fleet;
use super::schedule::FlightSet;
use crate::controls::autopilot::wrap_pi;
use crate::model::airspeed::SpeedTarget;
use crate::model::{Controls, FlightModel, State};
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
    pub watches: Vec<Watch>,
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
            watches,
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
        if self.done {
            return;
        }
        let stopped = health.status != FlightStatus::Flying;
        let time_s = if stopped { health.status_time_s.min(step_end_s) } else { step_end_s };
        self.distance_m += 0.5 * (self.last_airspeed_mps + x.airspeed_mps) * (time_s - self.last_time_s);
        self.last_time_s = time_s;
        self.last_airspeed_mps = x.airspeed_mps;
        self.min_altitude_m = self.min_altitude_m.min(x.altitude_m);
        self.max_altitude_m = self.max_altitude_m.max(x.altitude_m);
        self.watches.iter_mut().for_each(|w| w.update(x, time_s));
        if evaluate || stopped {
            self.evaluate(model, x, u, time_s);
        }
        self.done = stopped;
    }

    /// One model evaluation: load factor, Mach, fuel flow and the airspeed target.
    fn evaluate(&mut self, model: &FlightModel, x: &State, u: &Controls, time_s: f64) {
        let outputs = model.physics(x, u).outputs;
        let load_factor = outputs.aero.lift_n / (model.motion.mass_kg * outputs.environment.gravity_mps2);
        self.max_load_factor = self.max_load_factor.max(load_factor);
        self.min_load_factor = self.min_load_factor.min(load_factor);
        self.max_mach = self.max_mach.max(outputs.mach);
        let fuel_flow = outputs.propulsion.fuel_flow_total_kgps;
        if self.last_fuel_flow_kgps.is_finite() {
            self.fuel_used_kg += 0.5 * (self.last_fuel_flow_kgps + fuel_flow) * (time_s - self.last_evaluated_s);
        }
        self.last_fuel_flow_kgps = fuel_flow;
        self.last_evaluated_s = time_s;
        for watch in &mut self.watches {
            if let WatchKind::SpeedTarget(speed) = watch.kind {
                let target = speed.true_airspeed_mps(&outputs.environment.atmosphere);
                if watch.result.is_nan() && time_s >= watch.after_s && (x.airspeed_mps - target).abs() <= watch.tolerance {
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

/// Updates every sample's tracker after the step (parallel over the fleet's worker pool).
pub fn track_outcomes(
    clock: Res<SimClock>,
    models: Res<ModelTable>,
    workers: Res<WorkerPool>,
    settings: Res<TrackerSettings>,
    mut query: Query<(&FlightState, &ControlInputs, &Aircraft, &Status, &mut OutcomeTracker)>,
) {
    let step_end_s = (clock.step_index + 1) as f64 * clock.dt_s;
    let evaluate = (clock.step_index + 1).is_multiple_of(settings.evaluate_every.max(1));
    let kernel = |(state, controls, aircraft, status, tracker): (&FlightState, &ControlInputs, &Aircraft, &Status, &mut OutcomeTracker)| {
        let model = &models.0[aircraft.model.0 as usize];
        tracker.update(model, &state.0, &controls.0, &status.health, step_end_s, evaluate);
    };
    let tables = query.contiguous_iter_mut().expect("tracked components use table storage");
    for (states, controls, aircraft, statuses, mut trackers) in tables {
        let trackers = trackers.bypass_change_detection();
        match &workers.pool {
            Some(pool) if trackers.len() >= workers.parallel_threshold => pool.install(|| {
                (states.par_iter(), controls.par_iter(), aircraft.par_iter(), statuses.par_iter(), trackers.par_iter_mut())
                    .into_par_iter()
                    .with_min_len(workers.chunk_size)
                    .for_each(kernel)
            }),
            _ => states
                .iter()
                .zip(controls)
                .zip(aircraft)
                .zip(statuses)
                .zip(trackers.iter_mut())
                .for_each(|((((s, c), a), h), t)| kernel((s, c, a, h, t))),
        }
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

/// Adds the tracker and fan systems to a fleet's schedule (resources must be inserted) and
/// checks that the schedule still builds without ambiguity.
pub fn add_montecarlo_systems(fleet: &mut Fleet) -> Result<(), String> {
    let mut schedule = std::mem::take(fleet.schedule_mut());
    schedule.add_systems((track_outcomes, record_fan).in_set(FlightSet::Events).after(collect_events));
    let world = fleet.world_mut();
    let built = schedule.initialize(world).map_err(|e| e.to_string(schedule.graph(), world));
    *fleet.schedule_mut() = schedule;
    built.map(|_| ()).map_err(|message| format!("the fleet schedule with the Monte Carlo trackers: {message}"))
}
