//! The fleet tick as a schedule: named system sets, chained once, here, with ambiguity
//! detection raised to an error so that every order is declared.
//!
//! ```text
//! Pilots ─▶ Observe ─────────────────────────────────────────▶ Step ─▶ Events ─▶ Output
//!           Environment ▶ Aerodynamics ▶ Propulsion ▶ Motion    │
//!           (observation ticks only: Table 1.2's outputs)      └ per aircraft, per RK stage:
//!                                                                FlightModel::derivative
//!                                                                = Environment ▶ Aerodynamics
//!                                                                  ▶ Propulsion ▶ Motion
//! ```
//!
//! **Where the physics runs.** All of it runs in [`FlightSet::Step`]: one system
//! (`step_pass::integrate_fleet`) makes one pass over the fleet, and for every aircraft and
//! every integrator stage calls `FlightModel::derivative` (`src/model/flight_model.rs`),
//! which calls the blocks of Figure 1.17 in the order of SPEC_NOTES §4. The
//! [`ObserveSet`]s compute the same blocks' visible outputs once at t_k, on observation
//! ticks only, for reports and recorders (`observe.rs`); they never feed the step.
//!
//! **Where work runs.** The systems run one after the other on one thread, in this order:
//! with a pool, on one of its workers (`Fleet::run` hands the pool all its ticks at once,
//! `Fleet::step` one tick); without, on the calling thread. The Pilots, Observe and Step
//! systems are data-parallel over the fleet on the fleet's `WorkerPool` (rayon), forking
//! from that worker (Observe and Step in batches of vector lanes); Events and Output run on
//! it alone.
//! Plugins (recording, Monte Carlo) add their systems to these sets (`Fleet::add_plugin`).

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, SingleThreadedExecutor};

use crate::components::SimClock;
use crate::step_pass::StepFollower;
use crate::{events, observe, pilots, step_pass};

/// The stages of one fleet tick (t_k → t_k + dt), in order. What each reads and writes:
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FlightSet {
    /// Control inputs u_k of piloted aircraft, on ticks where u_k is read before the step
    /// (observation ticks, a recorder's watch ticks: `pilots::controls_set_flies`); on
    /// other ticks the Step pass flies the pilots itself, with the same functions and bits.
    /// Reads `FlightState`, `Status`, `Aircraft`, `ControlPlans`, `EarlyControlReads`,
    /// `SimClock`; writes `ControlInputs`, `Piloting`.
    Pilots,
    /// The blocks' visible outputs at t_k ([`ObserveSet`], observation ticks only), and
    /// plugins' samples of t_k (the recorder's watch list). Reads `FlightState`,
    /// `ControlInputs`, `Aircraft`, `ModelTable`; writes the output components.
    Observe,
    /// The physics of the step: pilots (unless `Pilots` flew them), every integrator stage
    /// of every flying aircraft through all the blocks, the validity and ground checks, and
    /// the plugin's `StepFollower`s, one pass over the data. Reads `ModelTable`,
    /// `ControlPlans`, `SimClock`; writes `FlightState`, `ControlInputs`, `Piloting`,
    /// `Status`, `PendingChanges` and the follower component.
    Step,
    /// Status and validity changes become `EventLog` entries. Reads `Status`,
    /// `FlightState`, `PendingChanges`; writes `Status` (what was reported), `EventLog`.
    Events,
    /// Plugins hand the tick to their outputs (a recorder), then the clock advances.
    /// Writes `SimClock`.
    Output,
}

/// The blocks of Figure 1.17 inside [`FlightSet::Observe`], in the executive's order
/// (SPEC_NOTES §4); each writes its block's output component.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObserveSet {
    /// Flight Environment block and air data: writes `EnvironmentOut`.
    Environment,
    /// Aerodynamics block: reads `EnvironmentOut`, `ControlInputs`; writes `AeroOut` (unless
    /// the fleet does not observe it: `FleetConfig::observe_aerodynamics`).
    Aerodynamics,
    /// Propulsion block: reads `EnvironmentOut`; writes `PropulsionOut`.
    Propulsion,
    /// Motion block output: x(t_k) into `MotionOutputs`.
    Motion,
}

/// Run condition: the tick's starting instant is observed.
pub fn observation_tick(clock: Res<SimClock>) -> bool {
    clock.is_observation_tick()
}

/// Run condition: the tick's starting instant is observed, the Aerodynamics block with it.
pub fn aerodynamics_observation_tick(clock: Res<SimClock>) -> bool {
    clock.is_aerodynamics_observation_tick()
}

/// Advances the clock by one step; the last system of every tick.
pub fn advance_clock(mut clock: ResMut<SimClock>) {
    clock.step_index += 1;
}

/// Builds the fleet schedule, its Step pass followed by `F` ([`step_pass::NoFollower`]:
/// nothing).
pub fn build_schedule<F: StepFollower>() -> Schedule {
    let mut schedule = Schedule::default();
    schedule.set_build_settings(ScheduleBuildSettings { ambiguity_detection: LogLevel::Error, ..Default::default() });
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.configure_sets((FlightSet::Pilots, FlightSet::Observe, FlightSet::Step, FlightSet::Events, FlightSet::Output).chain());
    schedule.configure_sets(
        (ObserveSet::Environment, ObserveSet::Aerodynamics, ObserveSet::Propulsion, ObserveSet::Motion)
            .chain()
            .in_set(FlightSet::Observe)
            .run_if(observation_tick),
    );
    schedule.add_systems(pilots::apply_control_plans.in_set(FlightSet::Pilots).run_if(pilots::pilots_fly_in_controls));
    schedule.add_systems(observe::observe_environment.in_set(ObserveSet::Environment));
    schedule.add_systems(observe::observe_aerodynamics.in_set(ObserveSet::Aerodynamics).run_if(aerodynamics_observation_tick));
    schedule.add_systems(observe::observe_propulsion.in_set(ObserveSet::Propulsion));
    schedule.add_systems(observe::observe_motion.in_set(ObserveSet::Motion));
    schedule.add_systems(step_pass::integrate_fleet::<F>.in_set(FlightSet::Step));
    schedule.add_systems(events::collect_events.in_set(FlightSet::Events));
    schedule.add_systems(advance_clock.in_set(FlightSet::Output));
    schedule
}
