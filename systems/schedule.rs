//! The fleet step as a schedule: the blocks of Figure 1.17 as named system sets, chained
//! once, here, with ambiguity detection raised to an error so the order is declared.

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, SingleThreadedExecutor};

use super::{controls, events, motion, observe};
use super::components::SimClock;

/// The stages of one fleet step, in dataflow order (Figure 1.17). Each runs after the one
/// before it; what each reads and writes:
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FlightSet {
    /// Control inputs u_k of piloted aircraft, on ticks where u_k is read before Motion
    /// (observation and watch ticks; on other ticks the Motion pass flies the pilots
    /// itself). Reads `FlightState`, `Status`, `ModelRef`, `ControlPlans`,
    /// `EarlyControlReads`, `SimClock`; writes `ControlInputs`, `Piloting`.
    Controls,
    /// Flight Environment block, on observation ticks. Reads `FlightState`; writes
    /// `EnvironmentOut`, `AirDataOut`.
    Environment,
    /// Propulsion block physics, on observation ticks. Reads `FlightState`,
    /// `EnvironmentOut`, `AirDataOut`; writes `PropulsionOut`.
    Propulsion,
    /// Aerodynamics block, on observation ticks. Reads `FlightState`, `ControlInputs`,
    /// `EnvironmentOut`, `AirDataOut`; writes `AeroOut`.
    Aerodynamics,
    /// Motion: captures `MotionOutputs` on observation ticks, then the fused pass: piloted
    /// aircraft take u_k from their plans (unless the Controls set did), the integrator steps
    /// every flying aircraft (all blocks, every stage) and Monte Carlo samples' trackers
    /// follow the step, one pass over the data. Reads `ModelRef`, `ControlPlans`; writes
    /// `ControlInputs`, `Piloting`, `FlightState`, `Status`, `PendingChanges`,
    /// `OutcomeTracker`.
    Motion,
    /// Turns status and validity changes into `EventLog` entries. Reads `Status`,
    /// `FlightState`; writes `ReportedHealth`, `EventLog`.
    Events,
    /// Hands the observed instant to a recorder (if any), then advances `SimClock`.
    Output,
}

/// Run condition: the tick's starting instant is observed.
pub fn observation_tick(clock: Res<SimClock>) -> bool {
    clock.is_observation_tick()
}

/// Advances the clock by one step; the last system of every tick.
pub fn advance_clock(mut clock: ResMut<SimClock>) {
    clock.step_index += 1;
}

/// Builds the fleet schedule. Systems run on the calling thread in the declared order;
/// data parallelism over the fleet lives inside the systems (the `WorkerPool`).
pub fn build_schedule() -> Schedule {
    let mut schedule = Schedule::default();
    schedule.set_build_settings(ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    });
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.configure_sets(
        (
            FlightSet::Controls,
            FlightSet::Environment,
            FlightSet::Propulsion,
            FlightSet::Aerodynamics,
            FlightSet::Motion,
            FlightSet::Events,
            FlightSet::Output,
        )
            .chain(),
    );
    schedule.add_systems(controls::apply_control_plans.in_set(FlightSet::Controls).run_if(controls::pilots_fly_in_controls));
    schedule.add_systems(observe::observe_environment.in_set(FlightSet::Environment).run_if(observation_tick));
    schedule.add_systems(observe::observe_propulsion.in_set(FlightSet::Propulsion).run_if(observation_tick));
    schedule.add_systems(observe::observe_aerodynamics.in_set(FlightSet::Aerodynamics).run_if(observation_tick));
    schedule.add_systems(
        (motion::observe_motion.run_if(observation_tick), motion::integrate_fleet).chain().in_set(FlightSet::Motion),
    );
    schedule.add_systems(events::collect_events.in_set(FlightSet::Events));
    schedule.add_systems(advance_clock.in_set(FlightSet::Output));
    schedule
}
