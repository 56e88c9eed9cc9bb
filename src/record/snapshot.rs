//! What the simulation hands the writer thread: one compact [`Frame`] per tick that has
//! anything to log, and the [`RecordingPlan`] that says which ticks those are.
//!
//! Frames are recycled: the writer sends each one back after writing it, so in steady state
//! the simulation allocates nothing (every `Vec` keeps its capacity).

use super::RecordError;
use super::schema::{AircraftState, FleetState};
use crate::systems::{FleetConfig, FleetEvent};

/// One watched aircraft's sample and its position in the watch list.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WatchSample {
    /// Index into the watch list (selects the aircraft's channels).
    pub slot: u32,
    pub state: AircraftState,
}

/// Everything logged at one tick k (instant t_k), filled by the output systems.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    pub step_index: u64,
    pub time_s: f64,
    /// True when `fleet` holds this tick's fleet-wide snapshot.
    pub has_fleet: bool,
    pub fleet: FleetState,
    pub watch: Vec<WatchSample>,
    /// Events appended to the fleet's log during this tick.
    pub events: Vec<FleetEvent>,
    /// Close the open chunk and flush the file after this frame.
    pub flush: bool,
}

impl Frame {
    /// Empties the frame for tick `step_index`, keeping every buffer's capacity.
    pub fn reset(&mut self, step_index: u64, time_s: f64) {
        self.step_index = step_index;
        self.time_s = time_s;
        self.has_fleet = false;
        self.fleet.clear_arrays();
        self.watch.clear();
        self.events.clear();
        self.flush = false;
    }

    /// True when the frame carries something for the writer.
    pub fn is_worth_sending(&self) -> bool {
        self.has_fleet || !self.watch.is_empty() || !self.events.is_empty() || self.flush
    }
}

/// Which ticks log what, in whole steps of the fleet's dt. 0 means never.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordingPlan {
    /// Fleet-wide topics (`/fleet/state`, `/fleet/poses`) every this many steps.
    pub fleet_every_steps: u64,
    /// Watch-list topics every this many steps.
    pub watch_every_steps: u64,
    /// Close the chunk and flush the file every this many steps (at most 1 s of sim time).
    pub flush_every_steps: u64,
}

/// Tolerance on "the period is a whole number of steps" (relative).
const WHOLE_STEPS_TOLERANCE: f64 = 1e-6;

impl RecordingPlan {
    /// The plan for a fleet stepping at `dt_s`: each rate (Hz, 0 = topic off) must give a
    /// period of a whole number of steps; the file is flushed at least every `flush_interval_s`
    /// of simulated time.
    pub fn new(dt_s: f64, fleet_rate_hz: f64, watch_rate_hz: f64, flush_interval_s: f64) -> Result<Self, RecordError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(RecordError::Config(format!("dt = {dt_s} s must be positive")));
        }
        if !(flush_interval_s.is_finite() && flush_interval_s > 0.0) {
            return Err(RecordError::Config(format!("flush interval {flush_interval_s} s must be positive")));
        }
        Ok(RecordingPlan {
            fleet_every_steps: steps_per_sample("fleet", fleet_rate_hz, dt_s)?,
            watch_every_steps: steps_per_sample("watch", watch_rate_hz, dt_s)?,
            flush_every_steps: ((flush_interval_s / dt_s * (1.0 + WHOLE_STEPS_TOLERANCE)).floor() as u64).max(1),
        })
    }

    /// The `FleetConfig::observe_every` this plan needs: the fleet topic's period (its
    /// `FleetState` reads the observed Mach, CAS, thrust and fuel flow). The watch list
    /// computes its own block outputs, so it needs no observation. 0 when the fleet topic is off.
    pub fn observe_every(&self) -> u64 {
        self.fleet_every_steps
    }

    /// `config` observing what this plan's topics read: every [`Self::observe_every`] steps,
    /// without the Aerodynamics block (the fleet topic reads the environment and propulsion
    /// outputs; the watch list computes all of its own blocks).
    pub fn observing(&self, config: FleetConfig) -> FleetConfig {
        FleetConfig { observe_every: self.observe_every(), observe_aerodynamics: false, ..config }
    }

    /// True when a fleet observing every `observe_every` steps observes every fleet tick.
    pub fn accepts_observe_every(&self, observe_every: u64) -> bool {
        self.fleet_every_steps == 0 || (observe_every != 0 && self.fleet_every_steps.is_multiple_of(observe_every))
    }

    pub fn is_fleet_tick(&self, step_index: u64) -> bool {
        is_multiple(step_index, self.fleet_every_steps)
    }

    pub fn is_watch_tick(&self, step_index: u64) -> bool {
        is_multiple(step_index, self.watch_every_steps)
    }

    pub fn is_flush_tick(&self, step_index: u64) -> bool {
        step_index != 0 && is_multiple(step_index, self.flush_every_steps)
    }
}

fn is_multiple(step_index: u64, every: u64) -> bool {
    every != 0 && step_index.is_multiple_of(every)
}

/// Steps between samples of a topic at `rate_hz` (0 Hz: 0, off); an error unless 1/rate is a
/// whole number (≥ 1) of steps.
pub fn steps_per_sample(topic: &str, rate_hz: f64, dt_s: f64) -> Result<u64, RecordError> {
    if rate_hz == 0.0 {
        return Ok(0);
    }
    crate::scene::validate::steps_per_sample(rate_hz, dt_s).ok_or_else(|| RecordError::Rate { topic: topic.to_string(), rate_hz, dt_s })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_must_be_whole_steps() {
        let plan = RecordingPlan::new(0.01, 10.0, 50.0, 1.0).unwrap();
        assert_eq!((plan.fleet_every_steps, plan.watch_every_steps, plan.flush_every_steps), (10, 2, 100));
        assert_eq!(plan.observe_every(), 10);
        assert!(plan.accepts_observe_every(5) && plan.accepts_observe_every(10) && !plan.accepts_observe_every(3));
        assert!(RecordingPlan::new(0.01, 30.0, 50.0, 1.0).is_err());
        assert!(RecordingPlan::new(0.01, 200.0, 50.0, 1.0).is_err());
        assert!(RecordingPlan::new(0.01, -1.0, 50.0, 1.0).is_err());
        assert!(RecordingPlan::new(0.01, f64::NAN, 50.0, 1.0).is_err());
        assert_eq!(RecordingPlan::new(0.01, 0.0, 0.0, 1.0).unwrap().observe_every(), 0);
        assert_eq!(RecordingPlan::new(0.003, 0.0, 0.0, 1.0).unwrap().flush_every_steps, 333);
    }
}
