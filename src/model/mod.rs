//! The Simple Flight Model of the seed chapter as pure Rust: one module per block of the
//! dataflow of Figure 1.17, no ECS type anywhere below this folder.
//!
//! | block | module | equations |
//! |---|---|---|
//! | Flight Environment | [`environment`] | 1.10–1.17 |
//! | Airspeeds | [`airspeed`] | 1.75–1.79 |
//! | Propulsion | [`propulsion`], [`thrust_lapse`] | 1.18–1.37 |
//! | Aerodynamics | [`aero`] | 1.38–1.74 |
//! | Motion | [`motion`] | 1.1–1.9 |
//! | executive (G and H) | [`flight_model`] | 1.80–1.81 |

pub mod aero;
pub mod aircraft;
pub mod airspeed;
pub mod environment;
pub mod flight_model;
pub mod motion;
pub mod propulsion;
pub mod state;
pub mod thrust_lapse;

pub use aircraft::{AircraftDefinition, AircraftError};
pub use flight_model::{Evaluation, FlightEnvironment, FlightModel, Outputs, Physics, PhysicsLanes, PreparedControls, StateTerms};
pub use motion::Interface;
pub use state::{Controls, State};
