//! skyfleet-model: the seed chapter's Simple Flight Model as pure Rust, and everything that
//! uses it without an ECS. Nothing in this crate knows about `bevy_ecs`, recording or Monte
//! Carlo; the engine (`skyfleet-systems`, folder `systems/`) and the application (`skyfleet`)
//! depend on it, never the other way.
//!
//! **The blocks of Figure 1.17**, one module each, and the executive that calls them:
//!
//! | block | module | equations |
//! |---|---|---|
//! | Flight Environment | [`environment`] | 1.10–1.17 |
//! | Airspeeds | [`airspeed`] | 1.75–1.79 |
//! | Aerodynamics | [`aero`] (sections: [`airfoil`]) | 1.38–1.74 |
//! | Propulsion | [`propulsion`], [`thrust_lapse`] | 1.18–1.37 |
//! | Motion | [`motion`] | 1.1–1.9 |
//! | executive (G and H) | [`flight_model`] | 1.80–1.81 |
//!
//! One derivative evaluation is [`FlightModel::derivative`] (`flight_model.rs`): it calls the
//! blocks in the order of SPEC_NOTES §4. The aircraft's constants are [`aircraft`], x and u
//! are [`state`], their names in every output and input [`fields`].
//!
//! **Around the blocks**, each depending only on the modules listed before it:
//! - [`maths`]: the deterministic sin, cos, exp, ln and the vector-lane kernels.
//! - [`validity`]: the model's domain (V > 0, H ≤ 20 km, M < 1) and accuracy marks.
//! - [`integrator`]: fixed-step Euler, RK2 and RK4 over the derivative.
//! - [`pilot`]: what flies an aircraft: scheduled control signals and the autopilot.
//! - [`batch`]: runs of aircraft in batches of lanes, the models' constants gathered once.
//! - [`step`]: one aircraft's (or a batch's) step with validity and ground checks: the
//!   kernel every engine runs.
//! - [`trim`]: equilibria (the closed-form level trim and a general Newton trim).
//! - [`linear`]: linearisation about a trim (eqs 1.82–1.83), eigenvalues and modes.
//! - [`scene`]: scene files (TOML): format, validation with located errors, fleet setup.
//! - [`input_file`]: input files read whole, bounded in size (regular files only).
//! - [`utc`]: UTC instants as nanoseconds since 1970, read from and written as RFC 3339.

pub mod maths;

pub mod aero;
pub mod aircraft;
pub mod airfoil;
pub mod airspeed;
pub mod environment;
pub mod flight_model;
pub mod motion;
pub mod propulsion;
pub mod state;
pub mod fields;
pub mod thrust_lapse;

pub mod validity;

pub mod integrator;
pub mod pilot;
pub mod batch;
pub mod step;

pub mod linear;
pub mod trim;

pub mod input_file;
pub mod scene;
pub mod utc;

pub use aircraft::{AircraftDefinition, AircraftError};
pub use flight_model::{BatchKey, Evaluation, FlightEnvironment, FlightModel, Outputs, Physics, PhysicsLanes, PreparedControls, StateTerms};
pub use motion::Interface;
pub use state::{Controls, State};
