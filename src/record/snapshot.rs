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
    /// True when the snapshot is also drawn: `/fleet/poses` at its own, lower rate.
    pub has_poses: bool,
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
        self.has_poses = false;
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
    /// The fleet snapshot (`/fleet/state`) every this many steps.
    pub fleet_every_steps: u64,
    /// The fleet-wide 3D topic (`/fleet/poses`) every this many steps: a whole number of
    /// fleet intervals (its poses are drawn from the snapshot).
    pub pose_every_steps: u64,
    /// Watch-list topics every this many steps.
    pub watch_every_steps: u64,
    /// Close the chunk and flush the file every this many steps (at most 1 s of sim time).
    pub flush_every_steps: u64,
}

/// Tolerance on "the period is a whole number of steps" (relative).
const WHOLE_STEPS_TOLERANCE: f64 = 1e-6;

/// The fleet-wide 3D topic's rate when none is given, Hz (at most; see
/// [`RecordingPlan::new`]). Its poses are 69 bytes an aircraft, more than the snapshot's
/// 63: drawing the fleet twice a second instead of at the snapshot's 10 Hz makes a
/// recording about a third smaller and cheaper to write, and the 3D panel shows the fleet
/// as before (the watch list's frames move at the watch rate).
pub const DEFAULT_POSE_RATE_HZ: f64 = 2.0;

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
        let fleet_every_steps = steps_per_sample("fleet", fleet_rate_hz, dt_s)?;
        Ok(RecordingPlan {
            fleet_every_steps,
            pose_every_steps: default_pose_every_steps(fleet_every_steps, dt_s),
            watch_every_steps: steps_per_sample("watch", watch_rate_hz, dt_s)?,
            flush_every_steps: ((flush_interval_s / dt_s * (1.0 + WHOLE_STEPS_TOLERANCE)).floor() as u64).max(1),
        })
    }

    /// The plan with `/fleet/poses` at `pose_rate_hz` (0: off; `None`: the default of
    /// [`Self::new`]): 1/rate must be a whole number of fleet intervals.
    pub fn with_pose_rate(self, pose_rate_hz: Option<f64>, dt_s: f64) -> Result<Self, RecordError> {
        let Some(rate_hz) = pose_rate_hz else { return Ok(self) };
        let pose_every_steps = crate::scene::validate::pose_steps_per_sample(rate_hz, self.fleet_every_steps, dt_s).ok_or_else(|| {
            RecordError::Config(format!(
                "pose rate {rate_hz} Hz is not the fleet rate {} Hz divided by a whole number (the poses are drawn from the fleet snapshot)",
                rate_hz_of(self.fleet_every_steps, dt_s)
            ))
        })?;
        Ok(RecordingPlan { pose_every_steps, ..self })
    }

    /// The `/fleet/poses` rate of this plan, Hz (0: off).
    pub fn pose_rate_hz(&self, dt_s: f64) -> f64 {
        rate_hz_of(self.pose_every_steps, dt_s)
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

    /// True on the fleet ticks whose snapshot is also drawn (`/fleet/poses`).
    pub fn is_pose_tick(&self, step_index: u64) -> bool {
        is_multiple(step_index, self.pose_every_steps)
    }

    pub fn is_watch_tick(&self, step_index: u64) -> bool {
        is_multiple(step_index, self.watch_every_steps)
    }

    pub fn is_flush_tick(&self, step_index: u64) -> bool {
        step_index != 0 && is_multiple(step_index, self.flush_every_steps)
    }
}

/// The default pose interval: the whole number of fleet intervals closest to, and not
/// above, 1/[`DEFAULT_POSE_RATE_HZ`] (at least one: a fleet slower than that is drawn at
/// every snapshot).
fn default_pose_every_steps(fleet_every_steps: u64, dt_s: f64) -> u64 {
    let default_steps = 1.0 / (DEFAULT_POSE_RATE_HZ * dt_s);
    let fleet_intervals = (default_steps / fleet_every_steps.max(1) as f64 * (1.0 + WHOLE_STEPS_TOLERANCE)).floor() as u64;
    fleet_every_steps * fleet_intervals.max(1)
}

/// The rate of a topic logged every `every_steps` steps of `dt_s`, Hz (0: off).
fn rate_hz_of(every_steps: u64, dt_s: f64) -> f64 {
    if every_steps == 0 { 0.0 } else { 1.0 / (every_steps as f64 * dt_s) }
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

    #[test]
    fn poses_are_drawn_from_whole_numbers_of_snapshots() {
        let pose_steps = |dt_s: f64, fleet_hz: f64| RecordingPlan::new(dt_s, fleet_hz, 0.0, 1.0).unwrap().pose_every_steps;
        // Default: 2 Hz where the fleet rate allows it, else every snapshot.
        assert_eq!([pose_steps(0.01, 10.0), pose_steps(0.01, 50.0), pose_steps(0.01, 4.0), pose_steps(0.01, 1.0), pose_steps(0.01, 0.0)], [50, 50, 50, 100, 0]);
        assert_eq!([pose_steps(0.02, 5.0), pose_steps(0.02, 25.0), pose_steps(0.005, 20.0), pose_steps(0.001, 100.0)], [20, 24, 100, 500]);
        let plan = RecordingPlan::new(0.01, 10.0, 50.0, 1.0).unwrap();
        assert!(plan.is_pose_tick(0) && plan.is_pose_tick(50) && !plan.is_pose_tick(10) && !plan.is_pose_tick(25));
        assert_eq!(plan.pose_rate_hz(0.01), 2.0);
        // Given: a whole fraction of the fleet rate, or 0 (off).
        let with = |rate: f64| plan.with_pose_rate(Some(rate), 0.01).map(|p| p.pose_every_steps);
        assert_eq!([with(10.0).unwrap(), with(5.0).unwrap(), with(1.0).unwrap(), with(0.0).unwrap()], [10, 20, 100, 0]);
        for refused in [4.0, 20.0, 50.0, 3.0, -1.0, f64::NAN] {
            assert!(with(refused).is_err(), "{refused} Hz");
        }
        assert_eq!(plan.with_pose_rate(None, 0.01).unwrap(), plan);
        let no_fleet = RecordingPlan::new(0.01, 0.0, 50.0, 1.0).unwrap();
        assert!(no_fleet.with_pose_rate(Some(2.0), 0.01).is_err());
        assert_eq!(no_fleet.with_pose_rate(Some(0.0), 0.01).unwrap().pose_every_steps, 0);
    }
}
