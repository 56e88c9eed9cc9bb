//! What drives the control inputs u: scheduled input signals and a simple autopilot.
//! Pure functions of time, state, the air the aircraft flies in and the controller's own
//! memory. The fleet applies them in the Step set's pass, just before each aircraft's
//! step (`crate::step::advance_all`), or, on observation ticks, in the Pilots set
//! (`systems/pilots.rs`) so that the observed blocks see u_k: the same functions, the
//! same bits.

pub mod autopilot;
pub mod signal;

pub use autopilot::{Autopilot, AutopilotMemory, AutopilotTargets, ControlScaling, TargetChange};
pub use signal::{ControlChannel, Shape, Signal};

use crate::maths::lanes::LANES;
use crate::environment::{self, AltitudeTerms, Atmosphere, EnvironmentOptions};
use crate::{Controls, FlightModel, State};

/// Everything that drives one aircraft's controls: the initial (usually trim) u, scheduled
/// signals added to it, and optionally an autopilot that overrides the channels it flies.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControlPlan {
    pub base: Controls,
    pub signals: Vec<Signal>,
    pub autopilot: Option<Autopilot>,
}

impl ControlPlan {
    /// u(t) from the base and the signals (before any autopilot), SI and radians.
    pub fn open_loop(&self, time_s: f64) -> Controls {
        let mut u = self.base;
        for signal in &self.signals {
            let value = signal.value(time_s);
            match signal.channel {
                ControlChannel::Fuel => u.fuel_demand += value,
                ControlChannel::Tail => u.tail_rad += value,
                ControlChannel::Aileron => u.aileron_rad += value,
                ControlChannel::Flap => u.flap_rad += value,
            }
        }
        u
    }
}

/// A control plan and the surface scaling its autopilot uses: what a piloted aircraft of the
/// fleet is flown by.
#[derive(Clone, Debug)]
pub struct PlanEntry {
    pub plan: ControlPlan,
    pub scaling: ControlScaling,
}

impl PlanEntry {
    /// u(t_k) of one aircraft at state x_k: the open-loop plan with the autopilot's channels
    /// replaced. `atmosphere` is the air at x_k (the model's environment block), from which
    /// the autopilot's air data turn an airspeed target into true airspeed.
    pub fn command(&self, time_s: f64, dt_s: f64, state: &State, atmosphere: &Atmosphere, memory: &mut AutopilotMemory) -> Controls {
        let open_loop = self.plan.open_loop(time_s);
        match &self.plan.autopilot {
            Some(autopilot) => autopilot.command(time_s, dt_s, state, atmosphere, &open_loop, &self.scaling, memory),
            None => open_loop,
        }
    }
}

/// One aircraft a plan flies, as the step sees it: its plan and its autopilot's memory.
#[derive(Debug)]
pub struct Pilot<'a> {
    pub plan: &'a PlanEntry,
    pub memory: &'a mut AutopilotMemory,
}

impl Pilot<'_> {
    /// u_k of an aircraft of `model` at x_k: [`PlanEntry::command`] with the air of the
    /// model's environment block at x_k.
    pub fn command(&mut self, model: &FlightModel, time_s: f64, dt_s: f64, state: &State) -> Controls {
        let atmosphere = environment::evaluate(state.altitude_m, &model.environment).atmosphere;
        self.plan.command(time_s, dt_s, state, &atmosphere, self.memory)
    }
}

/// [`Pilot::command`] of [`LANES`] aircraft at once, for the lanes that have a pilot (the
/// others are `None`), from their altitudes' terms (computed in lanes by the caller) and
/// their models' environment options (`model.environment`; a batch that shares them passes
/// one reference 16 times instead of reading 16 models): the airspeed targets' conversions
/// run in vector lanes
/// ([`crate::airspeed::true_airspeeds_lanes`]), then each autopilot's loops. Lane by
/// lane the bits of [`Pilot::command`].
#[inline(always)]
pub fn command_lanes(
    time_s: f64,
    dt_s: f64,
    mut pilots: [Option<&mut Pilot<'_>>; LANES],
    environments: &[&EnvironmentOptions; LANES],
    states: &[State; LANES],
    altitudes: &[AltitudeTerms; LANES],
) -> [Option<Controls>; LANES] {
    let atmospheres: [Atmosphere; LANES] = std::array::from_fn(|lane| {
        environment::evaluate_with(states[lane].altitude_m, &altitudes[lane], environments[lane]).atmosphere
    });
    let mut targets = [AutopilotTargets::default(); LANES];
    let mut speed_targets = [None; LANES];
    for (lane, pilot) in pilots.iter_mut().enumerate() {
        if let Some(pilot) = pilot.as_deref_mut()
            && let Some(autopilot) = &pilot.plan.plan.autopilot
        {
            targets[lane] = autopilot.targets_at(time_s);
            speed_targets[lane] = autopilot.speed_target(&targets[lane], pilot.memory);
        }
    }
    let wanted_mps = autopilot::true_airspeeds_of(&speed_targets, &atmospheres);
    let mut commands = [None; LANES];
    for (lane, pilot) in pilots.into_iter().enumerate() {
        let Some(Pilot { plan, memory }) = pilot else { continue };
        let open_loop = plan.plan.open_loop(time_s);
        commands[lane] = Some(match &plan.plan.autopilot {
            Some(autopilot) => {
                let wanted = speed_targets[lane].map(|_| wanted_mps[lane]);
                autopilot.command_for(&targets[lane], wanted, dt_s, &states[lane], &open_loop, &plan.scaling, memory)
            }
            None => open_loop,
        });
    }
    commands
}
