//! skyfleet-systems: the engine. Aircraft are `bevy_ecs` entities; the fleet schedule
//! ([`schedule`]) runs named system sets in one declared order, each system data-parallel
//! over the fleet; the physics of every step runs in one fused pass ([`step_pass`]) that
//! calls the pure model of `skyfleet-model` (folder `src/model/`). Nothing here computes
//! physics itself, and nothing here knows about recording or Monte Carlo: those are
//! plugins ([`FleetPlugin`]) of the application crate.
//!
//! Modules, each depending only on those listed before it:
//! - [`components`]: what an aircraft entity carries, and the fleet's resources.
//! - [`pilots`]: the Pilots set (u_k from each aircraft's plan) and the pilot rows.
//! - [`observe`]: the Observe sets: Table 1.2's outputs at t_k, one bridge per block.
//! - [`step_pass`]: the Step set's fused pass, generic over a [`StepFollower`].
//! - [`events`]: the Events set: status and validity changes into the event log.
//! - [`schedule`]: the sets, chained once.
//! - [`fleet`]: [`Fleet`], the world and its schedule, and [`FleetPlugin`].
//! - [`spawn`]: a scene's fleet, the one way a scene becomes aircraft.
//! - [`plain_loop`]: the same step without the ECS, the baseline `skyfleet bench` measures
//!   the engine against.

pub mod components;
pub mod pilots;
pub mod observe;
pub mod step_pass;
pub mod events;
pub mod schedule;
pub mod fleet;
pub mod spawn;
pub mod plain_loop;

pub use components::*;
pub use events::{EventCounts, EventKind, EventLog, FleetEvent};
pub use fleet::{Fleet, FleetConfig, FleetError, FleetPlugin, Observation};
pub use schedule::{FlightSet, ObserveSet};
pub use step_pass::{NoFollower, StepFollower, SteppedRows};
