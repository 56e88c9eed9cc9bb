//! What drives the control inputs u: scheduled input signals and a simple autopilot.
//! Pure functions of time, state and the controller's own memory; the ECS systems in
//! `systems/controls.rs` apply them in the Controls set.

pub mod autopilot;
pub mod signal;

pub use autopilot::{Autopilot, AutopilotMemory, AutopilotTargets, TargetChange};
pub use signal::{ControlChannel, Shape, Signal};

use crate::model::Controls;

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
