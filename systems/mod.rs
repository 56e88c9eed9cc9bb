//! The ECS side of skyfleet: aircraft as `bevy_ecs` entities, one thin system per block of
//! Figure 1.17 bridging the pure model (`crate::model`) to components, and the schedule that
//! chains them in one place ([`schedule::FlightSet`]).
//!
//! Nothing here computes physics itself: every system calls the model's block functions.

pub mod components;
pub mod controls;
pub mod events;
pub mod fleet;
pub mod montecarlo;
pub mod motion;
pub mod observe;
pub mod output;
pub mod schedule;

pub use components::*;
pub use events::{EventCounts, EventKind, EventLog, FleetEvent};
pub use fleet::{Fleet, FleetConfig, FleetError, Observation};
pub use schedule::FlightSet;
